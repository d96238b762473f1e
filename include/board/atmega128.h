/*
 * board/atmega128.h: the robot on an ATmega128 (TQFP-64) at 16 MHz. Included by board.h only.
 *
 * Three parts: the builder's pins (free GPIO: move any of them to another free pin here, and
 * the firmware and the simulator follow); the pins the chip fixes (each is a peripheral's
 * own pin: choosing another means another timer, interrupt or USART, i.e. the peripheral
 * part below and a driver check); the peripherals by role (AVR build only).
 *
 * Why these peripherals:
 *  - Input capture exists only on ICP1 (PD4) and ICP3 (PE7). The echo mux feeds ICP3, so
 *    Timer3 is the sonar's timebase and Timer1 is free for the motor PWM (OC1A/OC1B).
 *  - Only INT4..INT7 (PE4..PE7) can interrupt on any edge; INT7 shares PE7 with ICP3, so the
 *    encoders' A channels use INT4/INT5 and are decoded 2x (both edges of A, B read as level).
 *  - ISP programming uses PE0/PE1, which are also USART0, so the command link is on USART1
 *    (PD2/PD3) and a Bluetooth module can stay connected while the board is programmed.
 *  - JTAG is fused off (README, "Fuses"), which frees PORTF for expansion (ADC inputs).
 *  - Timer0 is the 1 kHz system tick.
 *
 * Wiring table (README.md has the same table for builders):
 *   signal              pin   ATmega128 function   connects to
 *   sonar trigger 0..4  PA0-4 GPIO out             HC-SR04 TRIG of sensor 0..4 (right..left)
 *   echo mux select A   PC0   GPIO out             74HC151 S0
 *   echo mux select B   PC1   GPIO out             74HC151 S1
 *   echo mux select C   PC2   GPIO out             74HC151 S2
 *   echo (mux Y)        PE7   ICP3 (chip)          74HC151 Y; D0..D4 = ECHO of sensor 0..4
 *   left  motor enable  PB5   OC1A (chip, PWM)     L298N ENA
 *   left  motor IN1/IN2 PC4/5 GPIO out             L298N IN1 / IN2
 *   right motor enable  PB6   OC1B (chip, PWM)     L298N ENB
 *   right motor IN3/IN4 PC6/7 GPIO out             L298N IN3 / IN4
 *   left  encoder A / B PE4 / PD6  INT4 (chip) / GPIO in  left wheel encoder channel A / B
 *   right encoder A / B PE5 / PD7  INT5 (chip) / GPIO in  right wheel encoder channel A / B
 *   link RX / TX        PD2 / PD3  USART1 (chip)   serial or Bluetooth module TX / RX
 *   status LED          PB0   GPIO out             LED + resistor to GND
 *   infrared 0..2       PF0-2 ADC0-2 (chip)        Sharp GP2Y0A21 Vo of ranger 0..2 (right..left)
 */
#ifndef BOARD_H
#error "include board.h, not board/atmega128.h"
#endif
#ifndef BOARD_ATMEGA128_H
#define BOARD_ATMEGA128_H

#define BOARD_NAME              "atmega128"
/* For the simulator: simavr's core, the ELF's AVR architecture (e_flags), SRAM's start. */
#define BOARD_SIM_MCU           "atmega128"
#define BOARD_ELF_ARCH          51 /* avr51: 128 KB of flash, 2-byte program counter */
#define BOARD_SRAM_START        0x100

/* ==== The builder's pins: free GPIO, move them here ===================================== */

/* Sonar: ROBOT_SONAR_COUNT HC-SR04s (robot.h), index 0..4 = bearing -60 .. +60 degrees. */
#define PIN_SONAR_TRIG_PORT     A /* trigger of sensor i on bit PIN_SONAR_TRIG_BIT0 + i */
#define PIN_SONAR_TRIG_BIT0     0
#define PIN_MUX_SEL_PORT        C /* 74HC151 select S0..S2 on bits PIN_MUX_SEL_BIT0 + 0..2 */
#define PIN_MUX_SEL_BIT0        0
#define MUX_CHANNEL_OF_SONAR(i) (i) /* mux input D<n> wired to sensor i's ECHO */

/* Motors: the L298N's direction inputs, two a side, on one port. */
#define PIN_MOTOR_DIR_PORT      C /* IN1, IN2 (left), IN3, IN4 (right) */
#define PIN_MOTOR_L_IN1_BIT     4
#define PIN_MOTOR_L_IN2_BIT     5
#define PIN_MOTOR_R_IN1_BIT     6 /* L298N IN3 */
#define PIN_MOTOR_R_IN2_BIT     7 /* L298N IN4 */

/* Wheel encoders: channel B, read as a level in the A channel's interrupt. */
#define PIN_ENC_L_B_PORT        D
#define PIN_ENC_L_B_BIT         6
#define PIN_ENC_R_B_PORT        D
#define PIN_ENC_R_B_BIT         7

/* Status LED. */
#define PIN_LED_PORT            B
#define PIN_LED_BIT             0

/* ==== Pins the chip fixes: each is its peripheral's own pin ============================= */

/* The echo (the mux's output Y): ICP3, Timer3's input capture. */
#define PIN_ECHO_PORT           E
#define PIN_ECHO_BIT            7

/* Motor enables (OC1A/OC1B), encoder A channels (INT4/INT5), command link (USART1). */
#include "board/megaavr_shared.h"

/* Infrared rangers: Sharp GP2Y0A21 outputs on ADC inputs (ir_config.h: how many). Ranger k's
 * output on PF(PIN_IR_ADC_CH0 + k), ADC channel PIN_IR_ADC_CH0 + k (ADCn is PFn); PF0-PF3
 * are free whatever the JTAG fuse (JTAG uses PF4-PF7). */
#define PIN_IR_PORT         F
#define PIN_IR_ADC_CH0      0
#define IR_ADC_CHANNEL_LAST 3 /* the last ADC channel the rangers may use (PF3) */

/* These are the chip's: another pin means another peripheral (and its part below). */
#if PIN_ECHO_BIT != 7
#error "board/atmega128.h: the echo is ICP3 = PE7"
#endif

/* ==== Interrupt vectors by role: avr-libc's __vector_N numbers ========================== */
#define BOARD_VECTOR_ENC_L         5  /* INT4 */
#define BOARD_VECTOR_ENC_R         6  /* INT5 */
#define BOARD_VECTOR_TICK          15 /* TIMER0_COMP */
#define BOARD_VECTOR_IR_ADC        21 /* ADC */
#define BOARD_VECTOR_EEPROM_READY  22 /* EE_READY */
#define BOARD_VECTOR_SONAR_CAPTURE 25 /* TIMER3_CAPT */
#define BOARD_VECTOR_SONAR_COMPARE 26 /* TIMER3_COMPA */
#define BOARD_VECTOR_LINK_RX       30 /* USART1_RX */
#define BOARD_VECTOR_LINK_UDRE     31 /* USART1_UDRE */

/* ==== Peripherals by role (AVR build) ==================================================== */
#ifdef __AVR__
#include <avr/io.h>

/* Sonar: Timer3, normal mode at F_CPU / 8; input capture on ICP3 timestamps the echo's
 * edges, compare A is the slots' one-shot alarm. */
#define SONAR_TIMER_COUNT          TCNT3
#define SONAR_TIMER_COMPARE        OCR3A
#define SONAR_TIMER_CAPTURE        ICR3
#define SONAR_TIMER_CONTROL_A      TCCR3A
#define SONAR_TIMER_CONTROL_B      TCCR3B
#define SONAR_TIMER_CONTROL_C      TCCR3C
#define SONAR_TIMER_INT_MASK       ETIMSK
#define SONAR_TIMER_INT_FLAGS      ETIFR
#define SONAR_TIMER_CAPTURE_IE     TICIE3 /* in SONAR_TIMER_INT_MASK */
#define SONAR_TIMER_COMPARE_IE     OCIE3A
#define SONAR_TIMER_CAPTURE_FLAG   ICF3 /* in SONAR_TIMER_INT_FLAGS */
#define SONAR_TIMER_COMPARE_FLAG   OCF3A
#define SONAR_TIMER_CAPTURE_RISING ICES3       /* in SONAR_TIMER_CONTROL_B: edge select */
#define SONAR_TIMER_NOISE_CANCEL   ICNC3       /* in SONAR_TIMER_CONTROL_B */
#define SONAR_TIMER_CLOCK_DIV8     (1 << CS31) /* SONAR_TIMER_CONTROL_B's clock select */
#define SONAR_TIMER_CAPTURE_vect   TIMER3_CAPT_vect
#define SONAR_TIMER_COMPARE_vect   TIMER3_COMPA_vect
/* The echo pin's external interrupt (INT7 shares PE7 with ICP3): its sense bits, set to an
 * edge mode (falling) and left disabled by the sonar driver. */
#define SONAR_ECHO_INT_SENSE       EICRB
#define SONAR_ECHO_INT_SENSE_0     ISC70
#define SONAR_ECHO_INT_SENSE_1     ISC71
#define SONAR_ECHO_INT_EDGE_MODE()                                                         \
	(SONAR_ECHO_INT_SENSE =                                                                \
	         (uint8_t)((SONAR_ECHO_INT_SENSE & (uint8_t) ~(3 << SONAR_ECHO_INT_SENSE_0)) | \
	                   (1 << SONAR_ECHO_INT_SENSE_1)))

/* Motor PWM (Timer1), encoders (INT4/INT5), command link (USART1), infrared (the ADC):
 * board/megaavr_shared.h, included above. */

/* System tick: Timer0 in CTC mode (TOP = OCR0), F_CPU / 64 (CS02 alone on this timer); the
 * mode and the clock share TCCR0, one write. */
#define TICK_TIMER_CONTROL           TCCR0
#define TICK_TIMER_CTC               (1 << WGM01)
#define TICK_TIMER_CLOCK_DIV64       (1 << CS02)
#define TICK_TIMER_START_CTC_DIV64() (TICK_TIMER_CONTROL = TICK_TIMER_CTC | TICK_TIMER_CLOCK_DIV64)
#define TICK_TIMER_COMPARE           OCR0
#define TICK_TIMER_INT_MASK          TIMSK
#define TICK_TIMER_COMPARE_IE        OCIE0 /* in TICK_TIMER_INT_MASK */
#define TICK_vect                    TIMER0_COMP_vect

/* Settings: the EEPROM's control register and its ready interrupt. */
#define EEPROM_CONTROL               EECR
#define EEPROM_READY_IE              EERIE /* in EEPROM_CONTROL */
#define EEPROM_WRITING               EEWE  /* in EEPROM_CONTROL: a write is in progress */
#define EEPROM_READY_vect            EE_READY_vect

/* Reset cause: the MCU control and status register's flags. */
#define RESET_CAUSE                  MCUCSR
#define RESET_POWER_ON               PORF
#define RESET_WATCHDOG               WDRF
#define RESET_BROWN_OUT              BORF
#define RESET_EXTERNAL               EXTRF
#define RESET_JTAG                   JTRF

/* This chip's own vectors' numbers against avr-libc's (board.h checks the shared ones), only
 * where avr-libc's header was read (a static checker may not read it). */
#if defined(TIMER0_COMP_vect_num) && (TIMER0_COMP_vect_num != BOARD_VECTOR_TICK ||          \
                                      TIMER3_CAPT_vect_num != BOARD_VECTOR_SONAR_CAPTURE || \
                                      TIMER3_COMPA_vect_num != BOARD_VECTOR_SONAR_COMPARE)
#error "board/atmega128.h: a BOARD_VECTOR_* number disagrees with its vector"
#endif
#endif /* __AVR__ */

#endif
