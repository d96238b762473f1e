/*
 * simavr test of the infrared rangers: the real driver (fw.c + src/ir) on a simulated
 * ATmega128 whose ADC channels are wired to simulated GP2Y0A21s (sim/ir_rig.h), or to
 * nothing (a robot without rangers).
 *
 * Every run watches the ADC: each conversion starts only when the previous one is over
 * (13 ADC clocks apart at least), a burst converts the rangers' channels in order, once
 * each, and the interrupt stays within its cycle budget; between bursts the MCU sleeps.
 * The tests check the readings against the ranges the parts were given, the median against
 * spikes, the verdict without rangers, and the unplugged and stuck faults.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include <avr_adc.h>

#include "board.h"
#include "harness.h"
#include "ir.h"
#include "ir_rig.h"
#include "simboard.h"
#include "testlib.h"

#define ISR_BUDGET    110 /* cycles, from the vector to reti (ir_avr.c: about 95) */
#define ADC_CLOCK_CYC 128 /* F_CPU / 128 */

typedef struct {
	simboard_t board;
	ir_rig_t rig;
	int wired;
	double range_cm[IR_COUNT];
	long a_heading, a_near, a_cm, a_state, a_median, a_verdict, a_fault, a_steps;
	/* what the ADC did */
	uint64_t conv_at, conv_min_gap;
	harness_isr_t isr;                /* the ADC interrupt */
	uint64_t burst_at, burst_min_gap; /* starts of the bursts (channel 0) */
	int last_ch, conv, out_of_order;
	/* the last report */
	uint8_t cm[IR_COUNT], state[IR_COUNT], median[IR_COUNT], verdict, fault;
	unsigned reports;
	harness_bracket_t poll; /* ir_poll(), bracketed by PG0 */
	uint64_t poll_max, poll_sum;
	unsigned polls;
	void (*on_report)(void *s);
} sim_t;

static uint64_t sleep_cycles;

static void count_sleep(avr_t *avr, avr_cycle_count_t how_long)
{
	(void)avr;
	sleep_cycles += how_long;
}

static double fixed_range(void *ctx, const gp2y0a21_t *part)
{
	return ((sim_t *)ctx)->range_cm[part->index];
}

static uint32_t peek(sim_t *s, long a, int n)
{
	return simboard_peek(&s->board, a, n);
}

static void on_adc_start(struct avr_irq_t *irq, uint32_t value, void *param)
{
	(void)irq;
	sim_t *s = param;
	uint64_t now = s->board.avr->cycle;
	if (s->conv && now - s->conv_at < s->conv_min_gap)
		s->conv_min_gap = now - s->conv_at;
	int ch = gp2y0a21_adc_channel(value);
	/* A burst: channel 0 after the last, or the next one. */
	int expect = (s->last_ch < 0 || s->last_ch == PIN_IR_ADC_CH0 + IR_COUNT - 1) ? PIN_IR_ADC_CH0
	                                                                             : s->last_ch + 1;
	if (ch != expect)
		s->out_of_order++;
	if (ch == PIN_IR_ADC_CH0) {
		if (s->burst_at && now - s->burst_at < s->burst_min_gap)
			s->burst_min_gap = now - s->burst_at;
		s->burst_at = now;
	}
	s->last_ch = ch;
	s->conv_at = now;
	s->conv++;
}

static void on_poll(struct avr_irq_t *irq, uint32_t value, void *param)
{
	(void)irq;
	sim_t *s = param;
	uint64_t d;
	if (harness_bracket_edge(&s->poll, &s->board, value, &d) != HARNESS_BRACKET_CLOSED)
		return;
	s->poll_sum += d;
	s->polls++;
	if (d > s->poll_max)
		s->poll_max = d;
}

static void on_report(struct avr_irq_t *irq, uint32_t value, void *param)
{
	(void)irq;
	sim_t *s = param;
	if (!value)
		return;
	for (int k = 0; k < IR_COUNT; k++) {
		s->cm[k] = (uint8_t)peek(s, s->a_cm + k, 1);
		s->state[k] = (uint8_t)peek(s, s->a_state + k, 1);
		s->median[k] = (uint8_t)peek(s, s->a_median + k, 1);
	}
	s->verdict = (uint8_t)peek(s, s->a_verdict, 1);
	s->fault = (uint8_t)peek(s, s->a_fault, 1);
	s->reports++;
	if (s->on_report)
		s->on_report(s);
}

static const char *firmware(void)
{
	return harness_firmware("build/avr/test_ir_avr.elf");
}

/* A board with the firmware and, when wired, the rangers (typical parts, no noise). */
static int sim_open(sim_t *s, int wired)
{
	memset(s, 0, sizeof *s);
	s->last_ch = -1;
	s->conv_min_gap = UINT64_MAX;
	s->burst_min_gap = UINT64_MAX;
	if (simboard_load(&s->board, firmware()) != 0)
		return -1;
	const harness_symbol_t syms[] = {
		{ "cfg_heading", &s->a_heading }, { "cfg_near", &s->a_near },
		{ "rep_cm", &s->a_cm },           { "rep_state", &s->a_state },
		{ "rep_median", &s->a_median },   { "rep_verdict", &s->a_verdict },
		{ "rep_fault", &s->a_fault },     { "rep_steps", &s->a_steps },
	};
	size_t n_syms = sizeof syms / sizeof syms[0];
	if (harness_symbols(&s->board, syms, n_syms, "test_ir_avr", firmware()) != 0)
		return -1;
	s->wired = wired;
	if (wired) {
		ir_rig_init(&s->rig, s->board.avr, 11);
		ir_rig_set_range_fn(&s->rig, fixed_range, s);
	}
	for (int k = 0; k < IR_COUNT; k++)
		s->range_cm[k] = GP2Y0A21_NO_TARGET;
	avr_irq_register_notify(avr_io_getirq(s->board.avr, AVR_IOCTL_ADC_GETIRQ, ADC_IRQ_OUT_TRIGGER),
	                        on_adc_start, s);
	harness_time_isr(&s->board, BOARD_VECTOR_IR_ADC, &s->isr);
	avr_irq_register_notify(simboard_pin(&s->board, 'G', 0), on_poll, s);
	avr_irq_register_notify(simboard_pin(&s->board, 'G', 1), on_report, s);
	s->board.avr->sleep = count_sleep;
	sleep_cycles = 0;
	return 0;
}

static void sim_run(sim_t *s, double seconds)
{
	simboard_run(&s->board, seconds, NULL);
}

/* What every run must show of the driver. */
static void check_adc_discipline(const sim_t *s)
{
	CHECK(s->conv > 0);
	CHECK_EQ(s->out_of_order, 0);
	CHECK(s->conv_min_gap >= 13u * ADC_CLOCK_CYC); /* never a start during a conversion */
	/* Bursts at least IR_SAMPLE_MS apart (the tick's resolution: 1 ms). */
	CHECK(s->burst_min_gap == UINT64_MAX ||
	      s->burst_min_gap >= (uint64_t)(IR_SAMPLE_MS - 1) * (SIMBOARD_F_CPU / 1000u));
	/* the last may be under way */
	CHECK(s->isr.entries == (uint64_t)s->conv || s->isr.entries == (uint64_t)s->conv - 1);
	CHECK_MSG(s->isr.max <= ISR_BUDGET, "ADC ISR %llu cycles", (unsigned long long)s->isr.max);
	uint64_t total = s->board.avr->cycle;
	CHECK_MSG(sleep_cycles > total * 95 / 100, "awake %.2f %%",
	          100.0 * (double)(total - sleep_cycles) / (double)total);
}

TEST(test_ir_avr_reads_each_ranger_on_its_channel)
{
	static sim_t s;
	CHECK_EQ(sim_open(&s, 1), 0);
	static const double at[4] = { 15, 30, 60, 45 };
	for (int k = 0; k < IR_COUNT; k++)
		s.range_cm[k] = at[k];
	sim_run(&s, 2.0);
	CHECK(s.reports >= 95);
	CHECK_EQ(s.verdict, IR_BANK_PRESENT);
	CHECK_EQ(s.fault, 0);
	for (int k = 0; k < IR_COUNT; k++) {
		CHECK_EQ(s.state[k], IR_STATE_OK);
		CHECK_MSG(fabs(s.cm[k] - at[k]) <= 2.0, "ranger %d at %.0f cm reads %u", k, at[k], s.cm[k]);
	}
	/* A burst every other step (IR_SAMPLE_MS), converting every ranger once. */
	CHECK(s.conv >= (int)(s.reports / 2) * IR_COUNT - IR_COUNT);
	CHECK(s.conv <= (int)(s.reports / 2 + 1) * IR_COUNT);
	check_adc_discipline(&s);
	printf("ir_avr: %d conversions, ISR max %llu cycles, ir_poll %llu cycles mean, %llu max, "
	       "awake %.2f %%\n",
	       s.conv, (unsigned long long)s.isr.max,
	       (unsigned long long)(s.poll_sum / (s.polls ? s.polls : 1)),
	       (unsigned long long)s.poll_max,
	       100.0 * (double)(s.board.avr->cycle - sleep_cycles) / (double)s.board.avr->cycle);
	simboard_free(&s.board);
}

static void absent_every_report(void *p)
{
	sim_t *s = p;
	CHECK_EQ(s->fault, 0);
	for (int k = 0; k < IR_COUNT; k++)
		CHECK_EQ(s->cm[k], IR_CM_UNUSABLE);
}

TEST(test_ir_avr_without_rangers_reports_no_fault)
{
	static sim_t s;
	CHECK_EQ(sim_open(&s, 0), 0);
	s.on_report = absent_every_report;
	sim_run(&s, 3.0);
	CHECK_EQ(s.verdict, IR_BANK_ABSENT);
	CHECK(s.reports >= 140);
	CHECK_EQ(s.conv, IR_FILTER_LEN * IR_COUNT); /* the verdict's bursts, then none */
	check_adc_discipline(&s);
	simboard_free(&s.board);
}

static unsigned windows, bad_windows;

static void spiked_report(void *p)
{
	sim_t *s = p;
	if (s->reports < 10)
		return;
	for (int k = 0; k < IR_COUNT; k++) {
		windows++;
		if (fabs(s->cm[k] - s->range_cm[k]) > 2.0)
			bad_windows++;
	}
}

TEST(test_ir_avr_median_rejects_the_parts_spikes)
{
	static sim_t s;
	CHECK_EQ(sim_open(&s, 1), 0);
	/* One conversion in twenty spiked by 100-400 mV (10-25 cm at 30 cm): a part without its
	 * supply capacitor. A window of three gets through only with two spikes the same way,
	 * 3 p^2 / 2 = 0.4 % of the windows. */
	ir_rig_set_parts(&s.rig, 0.0, 5.0, 0.05, 400.0);
	for (int k = 0; k < IR_COUNT; k++)
		s.range_cm[k] = 30;
	windows = bad_windows = 0;
	s.on_report = spiked_report;
	sim_run(&s, 10.0);
	unsigned spikes = 0, conversions = 0;
	for (int k = 0; k < IR_COUNT; k++) {
		spikes += s.rig.part[k].spikes;
		conversions += s.rig.part[k].conversions;
	}
	double spike_rate = (double)spikes / conversions, bad_rate = (double)bad_windows / windows;
	CHECK_NEAR(spike_rate, 0.05, 0.015);
	CHECK_MSG(bad_rate <= 0.015,
	          "%u of %u windows off by more than 2 cm (%u spikes in %u conversions)", bad_windows,
	          windows, spikes, conversions);
	printf("ir_avr: spikes in %.1f %% of the conversions, %.2f %% of the windows off\n",
	       100.0 * spike_rate, 100.0 * bad_rate);
	check_adc_discipline(&s);
	simboard_free(&s.board);
}

static double turn_rate_cdeg_s;

static void turn(void *p)
{
	sim_t *s = p;
	double t = simboard_time_s(&s->board);
	long h = lround(fmod(t * turn_rate_cdeg_s, 36000.0));
	if (h > 18000)
		h -= 36000;
	simboard_poke(&s->board, s->a_heading, (uint32_t)(uint16_t)(int16_t)h, 2);
}

TEST(test_ir_avr_unplugged_and_stuck_rangers)
{
	static sim_t s;
	CHECK_EQ(sim_open(&s, 1), 0);
	for (int k = 0; k < IR_COUNT; k++)
		s.range_cm[k] = 40;
	sim_run(&s, 1.0);
	CHECK_EQ(s.fault, 0);
	gp2y0a21_set_mode(&s.rig.part[0], GP2Y0A21_UNPLUGGED);
	sim_run(&s, 0.1);
	CHECK_EQ(s.fault, 1);
	CHECK_EQ(s.state[0], IR_STATE_UNPLUGGED);
	CHECK_EQ(s.cm[0], IR_CM_UNUSABLE);
	gp2y0a21_set_mode(&s.rig.part[0], GP2Y0A21_NORMAL);
	sim_run(&s, 0.2);
	CHECK_EQ(s.fault, 0);
	CHECK_NEAR(s.cm[0], 40, 2);
	/* Stuck while the robot turns at 90 deg/s: found within 2 s; the others, whose
	 * readings the harness changes with the turn, are not. */
	gp2y0a21_set_mode(&s.rig.part[IR_COUNT - 1], GP2Y0A21_STUCK);
	turn_rate_cdeg_s = 9000;
	s.on_report = turn;
	for (int i = 0; i < 20 && !(s.fault & (1u << (IR_COUNT - 1))); i++) {
		for (int k = 0; k < IR_COUNT; k++)
			s.range_cm[k] = 20 + 4 * i;
		sim_run(&s, 0.1);
	}
	CHECK_EQ(s.fault, 1u << (IR_COUNT - 1));
	CHECK_EQ(s.state[IR_COUNT - 1], IR_STATE_STUCK);
	double t = simboard_time_s(&s.board);
	CHECK(t > 2.0 && t < 3.3);
	check_adc_discipline(&s);
	simboard_free(&s.board);
}
