/*
 * Test firmware: the fuzzy engine compiled for the ATmega128, driven by the simavr harness
 * (harness.c) through a mailbox in SRAM and two pins on port G:
 *   PG0 high: "give me the next inputs" (the harness writes mb_* or sets mb_done);
 *   PG0 low:  "the result is in mb_out/mb_flags/mb_fired/mb_fired_sum";
 *   PG1 high .. low brackets exactly one fuzzy_eval() call, for cycle counting. The first
 *   bracket is empty: it measures the bracket's own cost.
 * mb_table picks the system (tables.h): the engine is set up again when it changes, and
 * mb_init_status tells how that went.
 */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>

#include "fuzzy.h"
#include "tables.h"

volatile int16_t mb_x0, mb_x1;
volatile uint8_t mb_side, mb_table, mb_done;
volatile int16_t mb_out;
volatile uint8_t mb_flags, mb_fired;
volatile uint16_t mb_fired_sum; /* of the fired rules' numbers and strengths */
volatile int8_t mb_init_status;
volatile uint8_t mb_engine_size;

static const FLASH fuzzy_system_t *const FLASH systems[] = {
	&fuzzy_obstacle_system, &fuzzy_test_other, &fuzzy_avr_stress,
	&fuzzy_test_extreme,    &fuzzy_avr_plain,  &fuzzy_avr_ramps,
};

static fuzzy_engine_t engine;

int main(void)
{
	uint8_t table = 0;
	DDRG = (1 << PG0) | (1 << PG1);
	mb_engine_size = sizeof(fuzzy_engine_t);
	mb_init_status = (int8_t)fuzzy_init(&engine, systems[0]);

	PORTG |= (1 << PG1);
	PORTG &= (uint8_t) ~(1 << PG1);
	for (;;) {
		PORTG |= (1 << PG0);
		if (mb_done)
			break;
		if (mb_table != table && mb_table < sizeof systems / sizeof systems[0]) {
			table = mb_table;
			mb_init_status = (int8_t)fuzzy_init(&engine, systems[table]);
		}
		int16_t x0 = mb_x0, x1 = mb_x1;
		uint8_t side = mb_side;
		fuzzy_result_t r;
		PORTG |= (1 << PG1);
		fuzzy_eval(&engine, x0, x1, side, &r);
		PORTG &= (uint8_t) ~(1 << PG1);
		uint16_t sum = 0;
		for (uint8_t i = 0; i < r.n_fired && i < FUZZY_MAX_FIRED; i++)
			sum = (uint16_t)(sum * 31u + r.fired[i].number * 7u + r.fired[i].strength);
		mb_out = r.out;
		mb_flags = r.flags;
		mb_fired = r.n_fired;
		mb_fired_sum = sum;
		PORTG &= (uint8_t) ~(1 << PG0);
	}
	cli();
	sleep_cpu();
	for (;;)
		;
}
