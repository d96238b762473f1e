/*
 * board/mega2560.h: the robot on an Arduino Mega 2560 (ATmega2560 at 16 MHz). Included by
 * board.h only (avr-gcc -mmcu=atmega2560, or a host build with -DBOARD_MEGA2560).
 *
 * The same three parts as board/atmega128.h: the builder's pins (free GPIO on the Mega's
 * headers: move them here), the pins the chip fixes, the peripherals by role.
 *
 * Why these peripherals:
 *  - Input capture: ICP1 (PD4) and ICP3 (PE7) are not on the Mega's headers; ICP4 (PL0 =
 *    D49) and ICP5 (PL1 = D48) are. The echo mux feeds ICP4, so Timer4 is the sonar's
 *    timebase; Timer1 drives the motor PWM on OC1A/OC1B (D11/D12) as on the ATmega128.
 *  - The encoders' A channels use the any-edge interrupts INT4/INT5 (PE4/PE5 = D2/D3);
 *    their B channels are plain inputs next to them on the header (D4, D5).
 *  - USART0 (D0/D1) is the USB serial of the bootloader (the board's ATmega16U2): the
 *    command link is on USART1 (RX1/TX1 = D19/D18), so a Bluetooth module can stay
 *    connected while the board is programmed over USB.
 *  - The Mega's fuses leave JTAG off, so every PORTF pin is an ADC input (A0..A7).
 *  - Timer0 is the 1 kHz system tick; its OC0A pin is PB7, the on-board LED (D13), which the
 *    firmware drives as GPIO: the tick runs with its compare outputs disconnected.
 *
 * Wiring table by Arduino pin (README.md has the same table for builders):
 *   signal              Mega pin    ATmega2560 function  connects to
 *   sonar trigger 0..4  D22-D26     PA0-4 GPIO out       HC-SR04 TRIG of sensor 0..4 (right..left)
 *   echo mux select A   D37         PC0 GPIO out         74HC151 S0
 *   echo mux select B   D36         PC1 GPIO out         74HC151 S1
 *   echo mux select C   D35         PC2 GPIO out         74HC151 S2
 *   echo (mux Y)        D49         PL0 ICP4 (chip)      74HC151 Y; D0..D4 = ECHO of sensor 0..4
 *   left  motor enable  D11         PB5 OC1A (chip, PWM) L298N ENA
 *   left  motor IN1/IN2 D33 / D32   PC4 / PC5 GPIO out   L298N IN1 / IN2
 *   right motor enable  D12         PB6 OC1B (chip, PWM) L298N ENB
 *   right motor IN3/IN4 D31 / D30   PC6 / PC7 GPIO out   L298N IN3 / IN4
 *   left  encoder A / B D2 / D4     PE4 INT4 (chip) / PG5 GPIO in   left wheel encoder A / B
 *   right encoder A / B D3 / D5     PE5 INT5 (chip) / PE3 GPIO in   right wheel encoder A / B
 *   link RX / TX        D19 / D18   PD2 / PD3 USART1 (chip)  serial or Bluetooth module TX / RX
 *   status LED          D13         PB7 GPIO out         the on-board LED "L"
 *   infrared 0..2       A0-A2       PF0-2 ADC0-2 (chip)  Sharp GP2Y0A21 Vo of ranger 0..2 (right..left)
 */
#ifndef BOARD_H
#error "include board.h, not board/mega2560.h"
#endif
#ifndef BOARD_MEGA2560_H
#define BOARD_MEGA2560_H

#define BOARD_NAME              "mega2560"
/* For the simulator: simavr's core, the ELF's AVR architecture (e_flags), SRAM's start. */
#define BOARD_SIM_MCU           "atmega2560"
#define BOARD_ELF_ARCH          6 /* avr6: 3-byte program counter */
#define BOARD_SRAM_START        0x200

/* ==== The builder's pins: free GPIO, move them here ===================================== */

/* Sonar: ROBOT_SONAR_COUNT HC-SR04s (robot.h), index 0..4 = bearing -60 .. +60 degrees. */
#define PIN_SONAR_TRIG_PORT     A /* D22.. : trigger of sensor i on bit PIN_SONAR_TRIG_BIT0 + i */
#define PIN_SONAR_TRIG_BIT0     0
#define PIN_MUX_SEL_PORT        C /* D37, D36, D35: 74HC151 S0..S2 on bits PIN_MUX_SEL_BIT0 + 0..2 */
#define PIN_MUX_SEL_BIT0        0
#define MUX_CHANNEL_OF_SONAR(i) (i) /* mux input D<n> wired to sensor i's ECHO */

/* Motors: the L298N's direction inputs, two a side, on one port. */
#define PIN_MOTOR_DIR_PORT      C /* IN1, IN2 (left), IN3, IN4 (right): D33, D32, D31, D30 */
#define PIN_MOTOR_L_IN1_BIT     4
#define PIN_MOTOR_L_IN2_BIT     5
#define PIN_MOTOR_R_IN1_BIT     6 /* L298N IN3 */
#define PIN_MOTOR_R_IN2_BIT     7 /* L298N IN4 */

/* Wheel encoders: channel B, read as a level in the A channel's interrupt. */
#define PIN_ENC_L_B_PORT        G /* D4 */
#define PIN_ENC_L_B_BIT         5
#define PIN_ENC_R_B_PORT        E /* D5 */
#define PIN_ENC_R_B_BIT         3

/* Status LED: the board's own, D13. */
#define PIN_LED_PORT            B
#define PIN_LED_BIT             7

/* ==== Pins the chip fixes: each is its peripheral's own pin ============================= */

/* The echo (the mux's output Y): ICP4 = PL0 (D49), Timer4's input capture. */
#define PIN_ECHO_PORT           L
#define PIN_ECHO_BIT            0

/* Motor enables (OC1A/OC1B), encoder A channels (INT4/INT5), command link (USART1). */
#include "board/megaavr_shared.h"

/* Infrared rangers: Sharp GP2Y0A21 outputs on A0.. (ir_config.h: how many). Ranger k's
 * output on PF(PIN_IR_ADC_CH0 + k), ADC channel PIN_IR_ADC_CH0 + k (An is PFn = ADCn). */
#define PIN_IR_PORT         F
#define PIN_IR_ADC_CH0      0
#define IR_ADC_CHANNEL_LAST 7 /* A7: ADMUX alone reaches ADC0..ADC7 (MUX5 = 0) */

/* These are the chip's: another pin means another peripheral (and its part below). */
#if PIN_ECHO_BIT != 0
#error "board/mega2560.h: the echo is ICP4 = PL0 (D49)"
#endif
#if ENC_L_INT_NUM < 4 || ENC_L_INT_NUM > 5 || ENC_R_INT_NUM < 4 || ENC_R_INT_NUM > 5
#error "board/mega2560.h: the encoder A channels need any-edge interrupts on the headers: INT4, INT5 (INT6/INT7 are not broken out)"
#endif

/* ==== Interrupt vectors by role: avr-libc's __vector_N numbers ========================== */
#define BOARD_VECTOR_ENC_L         5  /* INT4 */
#define BOARD_VECTOR_ENC_R         6  /* INT5 */
#define BOARD_VECTOR_TICK          21 /* TIMER0_COMPA */
#define BOARD_VECTOR_IR_ADC        29 /* ADC */
#define BOARD_VECTOR_EEPROM_READY  30 /* EE_READY */
#define BOARD_VECTOR_SONAR_CAPTURE 41 /* TIMER4_CAPT */
#define BOARD_VECTOR_SONAR_COMPARE 42 /* TIMER4_COMPA */
#define BOARD_VECTOR_LINK_RX       36 /* USART1_RX */
#define BOARD_VECTOR_LINK_UDRE     37 /* USART1_UDRE */

/* ==== Peripherals by role (AVR build) ==================================================== */
#ifdef __AVR__
#include <avr/io.h>

/* Sonar: Timer4, normal mode at F_CPU / 8; input capture on ICP4 timestamps the echo's
 * edges, compare A is the slots' one-shot alarm. */
#define SONAR_TIMER_COUNT          TCNT4
#define SONAR_TIMER_COMPARE        OCR4A
#define SONAR_TIMER_CAPTURE        ICR4
#define SONAR_TIMER_CONTROL_A      TCCR4A
#define SONAR_TIMER_CONTROL_B      TCCR4B
#define SONAR_TIMER_CONTROL_C      TCCR4C
#define SONAR_TIMER_INT_MASK       TIMSK4
#define SONAR_TIMER_INT_FLAGS      TIFR4
#define SONAR_TIMER_CAPTURE_IE     ICIE4 /* in SONAR_TIMER_INT_MASK */
#define SONAR_TIMER_COMPARE_IE     OCIE4A
#define SONAR_TIMER_CAPTURE_FLAG   ICF4 /* in SONAR_TIMER_INT_FLAGS */
#define SONAR_TIMER_COMPARE_FLAG   OCF4A
#define SONAR_TIMER_CAPTURE_RISING ICES4       /* in SONAR_TIMER_CONTROL_B: edge select */
#define SONAR_TIMER_NOISE_CANCEL   ICNC4       /* in SONAR_TIMER_CONTROL_B */
#define SONAR_TIMER_CLOCK_DIV8     (1 << CS41) /* SONAR_TIMER_CONTROL_B's clock select */
#define SONAR_TIMER_CAPTURE_vect   TIMER4_CAPT_vect
#define SONAR_TIMER_COMPARE_vect   TIMER4_COMPA_vect
/* The echo pin's external interrupt: PL0 has none (nor a pin-change interrupt). */
#define SONAR_ECHO_INT_EDGE_MODE() ((void)0)

/* Motor PWM (Timer1), encoders (INT4/INT5), command link (USART1), infrared (the ADC):
 * board/megaavr_shared.h, included above. */

/* System tick: Timer0 in CTC mode (TOP = OCR0A), F_CPU / 64. The mode (WGM01) is in
 * TCCR0A, the clock select (CS01 | CS00 for 64 on this timer) in TCCR0B: mode first, then
 * the clock, which starts the timer. */
#define TICK_TIMER_START_CTC_DIV64()        \
	do {                                    \
		TCCR0A = (1 << WGM01);              \
		TCCR0B = (1 << CS01) | (1 << CS00); \
	} while (0)
#define TICK_TIMER_COMPARE    OCR0A
#define TICK_TIMER_INT_MASK   TIMSK0
#define TICK_TIMER_COMPARE_IE OCIE0A /* in TICK_TIMER_INT_MASK */
#define TICK_vect             TIMER0_COMPA_vect

/* Settings: the EEPROM's control register and its ready interrupt. */
#define EEPROM_CONTROL        EECR
#define EEPROM_READY_IE       EERIE /* in EEPROM_CONTROL */
#define EEPROM_WRITING        EEPE  /* in EEPROM_CONTROL: a write is in progress */
#define EEPROM_READY_vect     EE_READY_vect

/* Reset cause: the MCU status register's flags (MCUSR on this chip). */
#define RESET_CAUSE           MCUSR
#define RESET_POWER_ON        PORF
#define RESET_WATCHDOG        WDRF
#define RESET_BROWN_OUT       BORF
#define RESET_EXTERNAL        EXTRF
#define RESET_JTAG            JTRF

/* This chip's own vectors' numbers against avr-libc's (board.h checks the shared ones), only
 * where avr-libc's header was read (a static checker may not read it). */
#if defined(TIMER0_COMPA_vect_num) && (TIMER0_COMPA_vect_num != BOARD_VECTOR_TICK ||         \
                                       TIMER4_CAPT_vect_num != BOARD_VECTOR_SONAR_CAPTURE || \
                                       TIMER4_COMPA_vect_num != BOARD_VECTOR_SONAR_COMPARE)
#error "board/mega2560.h: a BOARD_VECTOR_* number disagrees with its vector"
#endif
#endif /* __AVR__ */

#endif
