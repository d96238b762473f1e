/*
 * motor_encoder_avr.c: the wheel encoders of motor.h (AVR only).
 *
 * 2x decoding: channel A of each wheel interrupts on both edges (INT4/INT5, EICRB mode 01
 * "any logical change"), channel B is read as a level. 180 lines per revolution give 360
 * counts (robot.h).
 *
 * Phase convention (the simulator's wheel_encoder part follows it): at the MCU's pins,
 * forward wheel motion makes A lead B by a quarter cycle,
 *     forward:  AB = 00 -> 10 -> 11 -> 01 -> 00      (A changes first)
 * so after an A edge, A != B means forward (+1) and A == B reverse (-1). A wheel that
 * counts backwards: swap its A and B wires, or set MOTOR_ENC_x_REVERSE.
 *
 * Two A edges close together (a glitch, or a wheel rocking on an edge) may raise only one
 * interrupt. The ISR therefore remembers the last A level it saw and counts only a real
 * change of A: an even number of edges between two runs adds 0, as it should.
 *
 * Inputs have their pull-ups off (PORT bit 0): the encoder drives them (use modules with
 * push-pull outputs or their own pull-up resistors), and in simavr 1.6 a pull-up would
 * override the simulated encoder (docs/simavr.md, trap 7).
 *
 * External interrupt bits: this module sets ISC41:40 = 01 and ISC51:50 = 01 in EICRB,
 * INT4 and INT5 in EIMSK, and clears INTF4/INTF5 in EIFR; it leaves INT6/INT7 alone (INT7
 * shares PE7 with the sonar's ICP3 and is the sonar's).
 */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <util/atomic.h>

#include "motor.h"
#include "board.h"


#define L_A             (1u << PIN_ENC_L_A_BIT)
#define L_B             (1u << PIN_ENC_L_B_BIT)
#define R_A             (1u << PIN_ENC_R_A_BIT)
#define R_B             (1u << PIN_ENC_R_B_BIT)
#define ISC_SHIFT(n)    ENC_INT_SENSE_SHIFT(n)
#define ISC_MASK(n)     (3u << ISC_SHIFT(n))
#define ISC_ANY_EDGE(n) (1u << ISC_SHIFT(n))
#define INT_BITS        ((1u << ENC_L_INT_NUM) | (1u << ENC_R_INT_NUM))
#define L_STEP          (MOTOR_ENC_L_REVERSE ? -1 : 1)
#define R_STEP          (MOTOR_ENC_R_REVERSE ? -1 : 1)

static volatile int16_t count_l, count_r;
static uint8_t last_a_l, last_a_r; /* A level last counted; ISR-owned after init */

void motor_encoder_init(void)
{
	ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
		/* Datasheet order: mask, change the sense, clear the flag, unmask. */
		ENC_INT_MASK &= (uint8_t)~INT_BITS;
		DDR_REG(PIN_ENC_L_A_PORT) &= (uint8_t)~L_A;
		PORT_REG(PIN_ENC_L_A_PORT) &= (uint8_t)~L_A;
		DDR_REG(PIN_ENC_L_B_PORT) &= (uint8_t)~L_B;
		PORT_REG(PIN_ENC_L_B_PORT) &= (uint8_t)~L_B;
		DDR_REG(PIN_ENC_R_A_PORT) &= (uint8_t)~R_A;
		PORT_REG(PIN_ENC_R_A_PORT) &= (uint8_t)~R_A;
		DDR_REG(PIN_ENC_R_B_PORT) &= (uint8_t)~R_B;
		PORT_REG(PIN_ENC_R_B_PORT) &= (uint8_t)~R_B;
		ENC_INT_SENSE =
				(uint8_t)((ENC_INT_SENSE & ~(ISC_MASK(ENC_L_INT_NUM) | ISC_MASK(ENC_R_INT_NUM))) |
		                  ISC_ANY_EDGE(ENC_L_INT_NUM) | ISC_ANY_EDGE(ENC_R_INT_NUM));
		ENC_INT_FLAGS = INT_BITS; /* write-one-to-clear: a plain write clears only these two */
		last_a_l = (PIN_REG(PIN_ENC_L_A_PORT) & L_A) != 0;
		last_a_r = (PIN_REG(PIN_ENC_R_A_PORT) & R_A) != 0;
		count_l = 0;
		count_r = 0;
		ENC_INT_MASK |= INT_BITS;
	}
}

void motor_encoder_read(int16_t *left, int16_t *right)
{
	ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
		*left = count_l;
		*right = count_r;
	}
}

/* Short, as they run on every edge of A (881 a second per wheel at 500 mm/s; test_motor_encoder
 * measures them). Latency tolerance: the ISR must run before A changes again (1.1 ms at
 * 500 mm/s). */
ISR(ENC_L_vect)
{
	uint8_t a = (PIN_REG(PIN_ENC_L_A_PORT) & L_A) != 0;
	uint8_t b = (PIN_REG(PIN_ENC_L_B_PORT) & L_B) != 0;
	if (a == last_a_l)
		return;
	last_a_l = a;
	count_l += (a != b) ? L_STEP : -L_STEP;
}

ISR(ENC_R_vect)
{
	uint8_t a = (PIN_REG(PIN_ENC_R_A_PORT) & R_A) != 0;
	uint8_t b = (PIN_REG(PIN_ENC_R_B_PORT) & R_B) != 0;
	if (a == last_a_r)
		return;
	last_a_r = a;
	count_r += (a != b) ? R_STEP : -R_STEP;
}
