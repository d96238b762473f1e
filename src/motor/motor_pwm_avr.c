/*
 * motor_pwm_avr.c: the H-bridge driver of motor.h (AVR only). Timer1 is this module's.
 *
 * Timer1 runs fast PWM 10-bit (WGM1 = 7, TOP = 0x3FF) from the 16 MHz clock undivided:
 * 16 MHz / 1024 = 15.625 kHz, above the audible band of most people and fast enough for the
 * L298N. Mode 14 (TOP = ICR1) would allow other frequencies but simavr 1.6 ignores OCR
 * writes in it (docs/simavr.md, trap 1). OC1A (PB5) drives the left EN, OC1B (PB6) the
 * right EN, non-inverting: high for OCR1x + 1 of 1024 timer clocks.
 *
 * Duty 1..1023 uses the compare output with OCR1x = duty - 1, so the high time is exactly
 * duty/1024. Duty 0 and 1024 disconnect the compare output and hold EN with PORTB: a clean
 * steady level (a non-inverting OCR = 0 would still leave a one-clock spike, and simavr 1.6
 * drives the pin low all period for OCR = TOP). Brake = EN high with IN1 = IN2 = 0; coast =
 * EN low and IN low. Direction changes switch EN off before the IN pins move.
 *
 * PORTB and PORTC are shared (LED, mux select): every read-modify-write happens with
 * interrupts off, for a few cycles. Registers are written only when their value changes:
 * a steady state costs no port write (and simavr 1.6, which re-drives every output pin of a
 * port from PORTx on each write, sees no glitch on the other channel's PWM). Leaving the
 * PWM writes EN's port bit before and after disconnecting the compare output: on the chip
 * the pin goes straight to the port's level; simavr 1.6 only moves it on the second write.
 * A new OCR1x whose low byte equals the old one's is written twice, first with its lowest
 * bit flipped: simavr 1.6 takes a fast-PWM OCR change only when the 16-bit value it reads
 * at the low byte's write (the high byte already new) differs from before, so a change of
 * the high byte alone (410 to 922 duty, say) would be lost. On the chip OCR1x is double
 * buffered in PWM modes and the second write simply wins.
 */
#include <avr/io.h>
#include <util/atomic.h>

#include "motor.h"
#include "board.h"

#define EN_PORT PIN_MOTOR_L_EN_PORT /* both compare outputs on one port (board.h checks it) */
#define EN_L    (1u << PIN_MOTOR_L_EN_BIT)
#define EN_R    (1u << PIN_MOTOR_R_EN_BIT)
#define L_IN1   (1u << PIN_MOTOR_L_IN1_BIT)
#define L_IN2   (1u << PIN_MOTOR_L_IN2_BIT)
#define R_IN1   (1u << PIN_MOTOR_R_IN1_BIT)
#define R_IN2   (1u << PIN_MOTOR_R_IN2_BIT)
#define DIR_ALL (L_IN1 | L_IN2 | R_IN1 | R_IN2)

/* EN's port bit (interrupts off). */
static void set_en(uint8_t en, uint8_t level)
{
	if (level)
		PORT_REG(EN_PORT) |= en;
	else
		PORT_REG(EN_PORT) &= (uint8_t)~en;
}

void motor_pwm_init(void)
{
	ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
		/* Levels low before the pins become outputs: EN never drives high at start-up. */
		PWM_TIMER_CONTROL_A = 0; /* compare outputs disconnected */
		PORT_REG(PIN_MOTOR_L_EN_PORT) &= (uint8_t)~EN_L;
		PORT_REG(PIN_MOTOR_R_EN_PORT) &= (uint8_t)~EN_R;
		DDR_REG(PIN_MOTOR_L_EN_PORT) |= EN_L;
		DDR_REG(PIN_MOTOR_R_EN_PORT) |= EN_R;
		PORT_REG(PIN_MOTOR_DIR_PORT) &= (uint8_t)~DIR_ALL;
		DDR_REG(PIN_MOTOR_DIR_PORT) |= DIR_ALL;
		PWM_LEFT_OCR = 0;
		PWM_RIGHT_OCR = 0;
		/* Fast PWM 10-bit, clock = F_CPU / 1. */
		PWM_TIMER_CONTROL_A = PWM_TIMER_MODE_A;
		PWM_TIMER_CONTROL_B = PWM_TIMER_MODE_B | PWM_TIMER_CLOCK_DIV1;
	}
}

void motor_pwm_set(uint8_t side, uint8_t mode, int16_t duty)
{
	uint8_t right = side == MOTOR_RIGHT;
	uint8_t in1 = right ? R_IN1 : L_IN1, in2 = right ? R_IN2 : L_IN2;
	uint8_t com = right ? PWM_RIGHT_CONNECT : PWM_LEFT_CONNECT; /* non-inverting PWM */
	uint8_t reverse = right ? MOTOR_R_REVERSE : MOTOR_L_REVERSE;
	uint8_t dir = 0, level = 0, pwm = 0;
	uint16_t ocr = 0;

	if (mode == MOTOR_DRIVE) {
		int16_t d = duty > MOTOR_DUTY_FULL ? MOTOR_DUTY_FULL
		                                   : (duty < -MOTOR_DUTY_FULL ? -MOTOR_DUTY_FULL : duty);
		uint16_t mag = (uint16_t)(d < 0 ? -d : d);
		dir = ((d < 0) != (reverse != 0)) ? in2 : in1;
		if (mag >= MOTOR_DUTY_FULL) {
			level = 1;
		} else if (mag > 0) {
			pwm = 1;
			ocr = (uint16_t)(mag - 1u);
		}
		if (mag == 0)
			dir = PORT_REG(PIN_MOTOR_DIR_PORT) & (in1 | in2); /* EN low: keep the IN pins */
	} else if (mode == MOTOR_BRAKE) {
		level = 1; /* IN1 = IN2 = 0, EN high */
	}              /* else COAST: all low */

	ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
		uint8_t en = right ? EN_R : EN_L;
		if ((PORT_REG(PIN_MOTOR_DIR_PORT) & (in1 | in2)) != dir) {
			set_en(en, 0); /* EN off before IN moves */
			PWM_TIMER_CONTROL_A &= (uint8_t)~com;
			set_en(en, 0); /* (see below) */
			PORT_REG(PIN_MOTOR_DIR_PORT) =
					(uint8_t)((PORT_REG(PIN_MOTOR_DIR_PORT) & (uint8_t) ~(in1 | in2)) | dir);
		}
		if (pwm) {
			/* The OCR reads back its buffer, the value last written: no copy in RAM. */
			volatile uint16_t *reg = right ? &PWM_RIGHT_OCR : &PWM_LEFT_OCR;
			uint16_t old = *reg;
			if (old != ocr) {
				if ((uint8_t)old == (uint8_t)ocr)
					*reg = ocr ^ 1u; /* see the top: simavr 1.6 */
				*reg = ocr;
			}
			if (!(PWM_TIMER_CONTROL_A & com))
				PWM_TIMER_CONTROL_A |= com;
		} else {
			uint8_t connected = (PWM_TIMER_CONTROL_A & com) != 0;
			uint8_t high = (PORT_REG(EN_PORT) & en) != 0;
			if (connected || level != high)
				set_en(en, level); /* the level first: no glitch at disconnect */
			if (connected) {
				PWM_TIMER_CONTROL_A &= (uint8_t)~com;
				/* Again, now that the pin is the port's: a no-op on the chip, but simavr
				 * 1.6 moves a pin only on a port write and would leave EN where the PWM
				 * last drove it. */
				set_en(en, level);
			}
		}
	}
}
