/*
 * Test firmware: the fuzzy engine compiled for the ATmega128, driven by the simavr harness
 * (harness.c) through a mailbox in SRAM and two pins on port G:
 *   PG0 high: "give me the next inputs" (the harness writes mb_* or sets mb_done);
 *   PG0 low:  "the result is in mb_out/mb_flags/mb_fired";
 *   PG1 high .. low brackets exactly one fuzzy_eval() call, for cycle counting. The first
 *   bracket is empty: it measures the bracket's own cost.
 */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>

#include "fuzzy.h"

volatile int16_t mb_d, mb_alpha;
volatile uint8_t mb_side, mb_done;
volatile int16_t mb_out;
volatile uint8_t mb_flags, mb_fired;
volatile int8_t mb_init_status;
volatile uint8_t mb_engine_size;

static fuzzy_engine_t engine;

int main(void)
{
	DDRG = (1 << PG0) | (1 << PG1);
	mb_engine_size = sizeof(fuzzy_engine_t);
	mb_init_status = (int8_t)fuzzy_init(&engine, &fuzzy_obstacle_system);

	PORTG |= (1 << PG1);
	PORTG &= (uint8_t)~(1 << PG1);
	for (;;) {
		PORTG |= (1 << PG0);
		if (mb_done)
			break;
		int16_t d = mb_d, alpha = mb_alpha;
		uint8_t side = mb_side;
		fuzzy_result_t r;
		PORTG |= (1 << PG1);
		fuzzy_eval(&engine, d, alpha, side, &r);
		PORTG &= (uint8_t)~(1 << PG1);
		mb_out = r.out;
		mb_flags = r.flags;
		mb_fired = r.n_fired;
		PORTG &= (uint8_t)~(1 << PG0);
	}
	cli();
	sleep_cpu();
	for (;;)
		;
}
