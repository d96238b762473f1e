/*
 * Test firmware: the infrared driver (src/ir/ir_avr.c) as the main loop uses it, a step every
 * 20 ms (ir_poll, then ir_start), reporting the bank to the harness (harness.c) through SRAM
 * symbols; the harness sets the heading (cfg_heading) and the sonar's fold-back hint
 * (cfg_near). PG0 is high while ir_poll() runs, PG1 pulses after each report.
 */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>

#include "clock.h"
#include "ir.h"
#include "sleep_idle.h"

#define STEP_MS 20u

volatile int16_t cfg_heading;
volatile uint8_t cfg_near;

volatile uint8_t rep_cm[IR_COUNT], rep_state[IR_COUNT], rep_median[IR_COUNT];
volatile uint8_t rep_verdict, rep_fault;
volatile uint16_t rep_steps;

static void report(void)
{
	const ir_bank_t *b = ir_bank();
	for (uint8_t k = 0; k < IR_COUNT; k++) {
		rep_cm[k] = b->s[k].cm;
		rep_state[k] = b->s[k].state;
		rep_median[k] = ir_bank_median(b, k);
	}
	rep_verdict = b->verdict;
	rep_fault = ir_bank_fault_mask(b);
	rep_steps++;
}

int main(void)
{
	DDRG = (1 << PG0) | (1 << PG1);
	clock_init();
	ir_init();
	set_sleep_mode(SLEEP_MODE_IDLE);
	sei();
	uint8_t last = clock_ms8();
	for (;;) {
		cli();
		while ((uint8_t)(clock_ms8() - last) < STEP_MS)
			sleep_idle_once();
		sei();
		last = (uint8_t)(last + STEP_MS);
		PORTG |= (1 << PG0);
		ir_poll(cfg_heading, cfg_near);
		PORTG &= (uint8_t) ~(1 << PG0);
		report();
		PORTG |= (1 << PG1);
		PORTG &= (uint8_t) ~(1 << PG1);
		ir_start();
	}
}
