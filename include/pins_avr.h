/*
 * pins_avr.h: pins.h turned into ATmega128 registers and interrupt vectors (AVR only).
 *
 * Drivers write PORT_REG(PIN_ECHO_PORT) and never name a port directly, so pins.h stays the
 * one place a pin is chosen. Interrupt vectors are aliased by role, as pins.h fixes them.
 */
#ifndef PINS_AVR_H
#define PINS_AVR_H

#ifndef __AVR__
#error "pins_avr.h is for the AVR build only; portable code includes pins.h"
#endif

#include <avr/io.h>
#include "pins.h"

#define PINS_CAT_(a, b) a##b
#define PINS_CAT(a, b) PINS_CAT_(a, b)
#define PORT_REG(port) PINS_CAT(PORT, port)
#define DDR_REG(port)  PINS_CAT(DDR, port)
#define PIN_REG(port)  PINS_CAT(PIN, port)

/* Sonar: Timer3 input capture on ICP3 = PE7, compare A as the sonar's one-shot timer. */
#define SONAR_CAPT_vect    TIMER3_CAPT_vect
#define SONAR_COMPARE_vect TIMER3_COMPA_vect

/* Encoders: A channels on INT4/INT5. */
#define ENC_L_vect         INT4_vect
#define ENC_R_vect         INT5_vect

/* Command link on USART1. */
#define LINK_RX_vect       USART1_RX_vect
#define LINK_UDRE_vect     USART1_UDRE_vect

/* Infrared rangers: the ADC's conversion-complete interrupt. */
#define IR_ADC_vect        ADC_vect

/* System tick: Timer0 compare match. */
#define TICK_vect          TIMER0_COMP_vect

#endif
