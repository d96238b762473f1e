/*
 * board.h: the robot's board, the one place for its pins, registers and interrupt vectors.
 *
 * Include this, never a file under board/ directly. It picks the board file of the MCU being
 * built for (the Makefile's MCU), as grbl's cpu_map.h does:
 *   - every signal is a port letter (a bare token, A..G) and a bit, readable by the firmware
 *     and by the simulator alike; the board file says which ones the chip fixes (a
 *     peripheral's pin: input capture, compare outputs, INTn, the USART, the ADC) and which
 *     are free GPIO that a builder may move;
 *   - for the AVR build, the peripherals by role: the drivers write SONAR_TIMER_CAPTURE,
 *     LINK_UDR or PWM_LEFT_OCR and ISR(LINK_RX_vect), never a register's own name, so that
 *     another chip needs another board file and no driver edit;
 *   - the interrupt vectors' numbers by role (BOARD_VECTOR_*), for the simulator's CPU
 *     accounting, checked against avr-libc's in the AVR build.
 * The simulator (a host build, no MCU macro) reads the board the firmware is built for: the
 * Makefile's BOARD gives it -DBOARD_MEGA2560 for the Arduino Mega 2560, nothing for the
 * ATmega128.
 */
#ifndef BOARD_H
#define BOARD_H

/* Port letter token -> character, for the simulator: BOARD_PORT_CHAR(E) == 'E'. */
#define BOARD_STR_(x)         #x
#define BOARD_STR(x)          BOARD_STR_(x)
#define BOARD_PORT_CHAR(port) (BOARD_STR(port)[0])

#if defined(__AVR_ATmega2560__) || (!defined(__AVR__) && defined(BOARD_MEGA2560))
#include "board/mega2560.h"
#elif defined(__AVR_ATmega128__) || (!defined(__AVR__) && !defined(BOARD_MEGA2560))
#include "board/atmega128.h"
#else
#error "board.h: no board file for this MCU (include/board/<board>.h)"
#endif

#ifdef __AVR__
/* The vectors every board here names alike, their numbers against avr-libc's (only where
 * avr-libc's header was read: a static checker may not read it). */
#if defined(INT4_vect_num) &&                                                                 \
		(INT4_vect_num != BOARD_VECTOR_ENC_L || INT5_vect_num != BOARD_VECTOR_ENC_R ||        \
         ADC_vect_num != BOARD_VECTOR_IR_ADC || USART1_RX_vect_num != BOARD_VECTOR_LINK_RX || \
         USART1_UDRE_vect_num != BOARD_VECTOR_LINK_UDRE)
#error "board.h: a shared BOARD_VECTOR_* number (INT4, INT5, ADC, USART1) disagrees with its vector"
#endif
/* (the ATmega128's avr-libc header has no EE_READY_vect_num) */
#if defined(EE_READY_vect_num) && EE_READY_vect_num != BOARD_VECTOR_EEPROM_READY
#error "board.h: BOARD_VECTOR_EEPROM_READY disagrees with EE_READY_vect"
#endif

/* A port letter turned into its registers: PORT_REG(PIN_ECHO_PORT) is PORTE. */
#define BOARD_CAT_(a, b) a##b
#define BOARD_CAT(a, b)  BOARD_CAT_(a, b)
#define PORT_REG(port)   BOARD_CAT(PORT, port)
#define DDR_REG(port)    BOARD_CAT(DDR, port)
#define PIN_REG(port)    BOARD_CAT(PIN, port)
#endif

#endif
