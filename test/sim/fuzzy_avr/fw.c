/*
 * Test firmware: the fuzzy engine compiled for the ATmega128, driven by the simavr harness
 * (harness.c) through a mailbox in SRAM and two pins on port G (test/lib/fw_mailbox.h):
 * each request gives the inputs in mb_x0/mb_x1/mb_side/mb_table, each answer the result in
 * mb_out/mb_flags/mb_fired/mb_fired_sum, and the bracket holds exactly one fuzzy_eval()
 * call. mb_table picks the system (tables.h): the engine is set up again when it changes,
 * and mb_init_status tells how that went.
 */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>

/* by its path: the test firmware's build searches include/ only */
#include "../../lib/fw_mailbox.h"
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
	fw_mailbox_init();
	mb_engine_size = sizeof(fuzzy_engine_t);
	mb_init_status = (int8_t)fuzzy_init(&engine, systems[0]);

	fw_mailbox_calibrate();
	while (!fw_mailbox_next(&mb_done)) {
		if (mb_table != table && mb_table < sizeof systems / sizeof systems[0]) {
			table = mb_table;
			mb_init_status = (int8_t)fuzzy_init(&engine, systems[table]);
		}
		int16_t x0 = mb_x0, x1 = mb_x1;
		uint8_t side = mb_side;
		fuzzy_result_t r;
		fw_mailbox_bracket_open();
		fuzzy_eval(&engine, x0, x1, side, &r);
		fw_mailbox_bracket_close();
		uint16_t sum = 0;
		for (uint8_t i = 0; i < r.n_fired && i < FUZZY_MAX_FIRED; i++)
			sum = (uint16_t)(sum * 31u + r.fired[i].number * 7u + r.fired[i].strength);
		mb_out = r.out;
		mb_flags = r.flags;
		mb_fired = r.n_fired;
		mb_fired_sum = sum;
		fw_mailbox_answered();
	}
	cli();
	sleep_cpu();
	for (;;)
		;
}
