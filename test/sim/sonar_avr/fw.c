/*
 * Test firmware: the sonar driver (src/sonar/sonar_avr.c) as navigation would use it, with
 * its configuration taken from the harness (harness.c) and its readings reported to it
 * through SRAM symbols and port G:
 *   PG1 rising: "configure me now": the harness writes cfg_* (zero = default) before the
 *               firmware reads them, since .bss is cleared before main();
 *   PG0 pulse:  after every sonar_poll(), rep_* hold the bank's state; then the firmware
 *               runs the command the harness may have left in cmd (cmd_result answers);
 *   PG2 high .. low brackets each sonar_poll(), for cycle counting.
 */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>

#include "clock.h"
#include "sonar.h"

enum { CMD_NONE, CMD_SET_TEMPERATURE, CMD_STOP };

volatile uint16_t cfg_max_cm[ROBOT_SONAR_COUNT], cfg_slot_us[ROBOT_SONAR_COUNT];
volatile uint8_t cfg_order[SONAR_ORDER_MAX], cfg_order_len;
volatile int16_t cfg_temp_dC;
volatile uint8_t cfg_temp_set;
volatile int8_t init_status;

volatile uint8_t cmd;
volatile int16_t cmd_arg;
volatile int8_t cmd_result;

volatile uint16_t rep_cm[ROBOT_SONAR_COUNT], rep_raw[ROBOT_SONAR_COUNT],
		rep_faults[ROBOT_SONAR_COUNT];
volatile uint8_t rep_state[ROBOT_SONAR_COUNT], rep_last[ROBOT_SONAR_COUNT];
volatile uint32_t rep_t_ms[ROBOT_SONAR_COUNT];
volatile uint16_t rep_scans, rep_lost, rep_late, rep_too_close, rep_polls;
volatile uint8_t rep_updated;
volatile uint32_t rep_now_ms;

static void report(void)
{
	const sonar_bank_t *b = sonar_bank();
	for (uint8_t i = 0; i < ROBOT_SONAR_COUNT; i++) {
		rep_cm[i] = b->r[i].cm;
		rep_state[i] = b->r[i].state;
		rep_last[i] = b->r[i].last;
		rep_t_ms[i] = b->r[i].t_ms;
		rep_raw[i] = b->raw_cm[i];
		rep_faults[i] = b->faults[i];
	}
	rep_scans = b->scans;
	rep_lost = sonar_lost();
	rep_late = sonar_late();
	rep_too_close = b->too_close;
	rep_updated = b->updated;
	rep_now_ms = clock_ms();
	rep_polls++;
}

/* The end of a run: simavr returns cpu_Done for a sleep with interrupts off. */
static void halt(void)
{
	cli();
	sleep_enable();
	sleep_cpu();
	for (;;)
		;
}

int main(void)
{
	DDRG = (1 << PG0) | (1 << PG1) | (1 << PG2);
	PORTG |= (1 << PG1);

	sonar_params_t p;
	sonar_params_default(&p);
	for (uint8_t i = 0; i < ROBOT_SONAR_COUNT; i++) {
		if (cfg_max_cm[i])
			p.max_cm[i] = cfg_max_cm[i];
		if (cfg_slot_us[i])
			p.slot_us[i] = cfg_slot_us[i];
	}
	if (cfg_order_len) {
		p.order_len = cfg_order_len;
		for (uint8_t k = 0; k < cfg_order_len && k < SONAR_ORDER_MAX; k++)
			p.order[k] = cfg_order[k];
	}
	if (cfg_temp_set)
		p.temperature_dC = cfg_temp_dC;

	clock_init();
	init_status = (int8_t)sonar_init(&p);
	sei();
	if (init_status != SONAR_OK)
		halt();
	for (;;) {
		sonar_sleep_until_fresh();
		PORTG |= (1 << PG2);
		sonar_poll();
		PORTG &= (uint8_t) ~(1 << PG2);
		report();
		PORTG |= (1 << PG0);
		PORTG &= (uint8_t) ~(1 << PG0);
		switch (cmd) {
		case CMD_SET_TEMPERATURE:
			cmd_result = (int8_t)sonar_set_temperature_dC(cmd_arg);
			break;
		case CMD_STOP:
			sonar_stop();
			halt();
			break;
		default:
			break;
		}
		cmd = CMD_NONE;
	}
}
