/*
 * simavr test of the sonar bank: the real driver (fw.c + src/sonar) on a simulated ATmega128
 * wired to five simulated HC-SR04s through a simulated 74HC151 (sim/sonar_rig.h).
 *
 * Every run watches the pins: trigger pulses (width, one at a time, mux channel selected
 * when the trigger rises) and the slot grid (each trigger where the configured order and
 * slots put it, from the first one on). The firmware reports the bank after each poll (PG0);
 * each test checks the readings and faults against what the simulated sensors were given.
 * Every run also checks the ISRs' cycle budgets (sonar_avr.c) and prints its figures: ISR
 * and poll cycles, trigger widths, slot-grid jitter, CPU time awake, stack.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <sim_cycle_timers.h>

#include "board.h"
#include "harness.h"
#include "simboard.h"
#include "sonar.h"
#include "sonar_rig.h"
#include "testlib.h"

#define CYC_PER_US   (SIMBOARD_F_CPU / 1000000u)
#define MAX_TRIGS    4096
#define GRID_TOL_US  20.0 /* trigger vs its slot grid: ISR latency jitter allowed */
#define CAPT_BUDGET  340  /* ISR cycles, vector to reti (sonar_avr.c) */
#define COMPA_BUDGET 340

typedef struct {
	uint16_t cm[ROBOT_SONAR_COUNT], raw[ROBOT_SONAR_COUNT], faults[ROBOT_SONAR_COUNT];
	uint8_t state[ROBOT_SONAR_COUNT], last[ROBOT_SONAR_COUNT];
	uint32_t t_ms[ROBOT_SONAR_COUNT];
	uint16_t scans, lost, late, too_close, polls;
	uint8_t updated;
	uint32_t now_ms;
} report_t;

typedef struct sim sim_t;
typedef void (*report_fn)(sim_t *s);

typedef struct {
	sim_t *s;
	int i;
} pin_ctx_t;

struct sim {
	simboard_t board;
	sonar_rig_t rig;
	/* Configuration, written at PG1 (0 = the firmware's default). */
	uint16_t max_cm[ROBOT_SONAR_COUNT], slot_us[ROBOT_SONAR_COUNT];
	uint8_t order[SONAR_ORDER_MAX], order_len;
	int16_t temp_dC;
	int temp_set;
	/* Firmware symbols. */
	long a_cfg_max, a_cfg_slot, a_cfg_order, a_cfg_order_len, a_cfg_temp, a_cfg_temp_set;
	long a_status, a_cmd, a_cmd_arg, a_cmd_result;
	long a_cm, a_raw, a_faults, a_state, a_last, a_t_ms, a_scans, a_lost, a_late, a_too_close,
			a_polls, a_updated, a_now;
	/* Pins. */
	pin_ctx_t pctx[ROBOT_SONAR_COUNT];
	int trig_level[ROBOT_SONAR_COUNT];
	uint64_t trig_rise_at[ROBOT_SONAR_COUNT];
	struct {
		uint64_t at;
		uint8_t sensor;
	} trig[MAX_TRIGS];
	int n_trig;
	unsigned trig_short, trig_long, trig_overlap, trig_mux_wrong;
	double trig_min_us, trig_max_us;
	int pg0, pg1, pg2;
	harness_bracket_t poll; /* PG2: sonar_poll() */
	uint64_t poll_max;
	harness_isr_t isr[2]; /* the ISRs: [0] capture, [1] compare */
	/* The test's view. */
	report_t rep;
	report_fn on_report;
	void *ctx;
	unsigned reports;
	uint64_t start_cycle;
};

static uint64_t sleep_cycles; /* simavr's sleep hook has no context pointer */

static void count_sleep(avr_t *avr, avr_cycle_count_t how_long)
{
	(void)avr;
	sleep_cycles += how_long;
}

static uint32_t peek(const sim_t *s, long addr, int n)
{
	return simboard_peek(&s->board, addr, n);
}

static void poke(sim_t *s, long addr, uint32_t v, int n)
{
	simboard_poke(&s->board, addr, v, n);
}

static double sim_ms(const sim_t *s)
{
	return (double)(s->board.avr->cycle - s->start_cycle) / (CYC_PER_US * 1000.0);
}

static void read_report(sim_t *s)
{
	report_t *r = &s->rep;
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++) {
		r->cm[i] = (uint16_t)peek(s, s->a_cm + 2 * i, 2);
		r->raw[i] = (uint16_t)peek(s, s->a_raw + 2 * i, 2);
		r->faults[i] = (uint16_t)peek(s, s->a_faults + 2 * i, 2);
		r->state[i] = (uint8_t)peek(s, s->a_state + i, 1);
		r->last[i] = (uint8_t)peek(s, s->a_last + i, 1);
		r->t_ms[i] = peek(s, s->a_t_ms + 4 * i, 4);
	}
	r->scans = (uint16_t)peek(s, s->a_scans, 2);
	r->lost = (uint16_t)peek(s, s->a_lost, 2);
	r->late = (uint16_t)peek(s, s->a_late, 2);
	r->too_close = (uint16_t)peek(s, s->a_too_close, 2);
	r->polls = (uint16_t)peek(s, s->a_polls, 2);
	r->updated = (uint8_t)peek(s, s->a_updated, 1);
	r->now_ms = peek(s, s->a_now, 4);
}

static void on_pg(struct avr_irq_t *irq, uint32_t value, void *param)
{
	sim_t *s = param;
	int bit = (int)(irq - simboard_pin(&s->board, 'G', 0));
	int *level = bit == 0 ? &s->pg0 : bit == 1 ? &s->pg1 : &s->pg2;
	if ((int)value == *level)
		return; /* port writes re-raise unchanged pins */
	*level = (int)value;
	if (bit == 1 && value) { /* configure */
		for (int i = 0; i < ROBOT_SONAR_COUNT; i++) {
			poke(s, s->a_cfg_max + 2 * i, s->max_cm[i], 2);
			poke(s, s->a_cfg_slot + 2 * i, s->slot_us[i], 2);
		}
		for (int k = 0; k < s->order_len; k++)
			poke(s, s->a_cfg_order + k, s->order[k], 1);
		poke(s, s->a_cfg_order_len, s->order_len, 1);
		poke(s, s->a_cfg_temp, (uint16_t)s->temp_dC, 2);
		poke(s, s->a_cfg_temp_set, (uint32_t)s->temp_set, 1);
	} else if (bit == 0 && value) { /* a report */
		read_report(s);
		s->reports++;
		if (s->on_report)
			s->on_report(s);
	} else if (bit == 2) { /* bracket of sonar_poll() */
		uint64_t d;
		if (harness_bracket_edge(&s->poll, &s->board, value, &d) == HARNESS_BRACKET_CLOSED &&
		    d > s->poll_max)
			s->poll_max = d;
	}
}

static void on_trig(struct avr_irq_t *irq, uint32_t value, void *param)
{
	(void)irq;
	pin_ctx_t *c = param;
	sim_t *s = c->s;
	int i = c->i, level = value != 0;
	if (level == s->trig_level[i])
		return;
	s->trig_level[i] = level;
	uint64_t now = s->board.avr->cycle;
	if (level) {
		s->trig_rise_at[i] = now;
		for (int j = 0; j < ROBOT_SONAR_COUNT; j++)
			if (j != i && s->trig_level[j])
				s->trig_overlap++;
		if (s->rig.mux.sel != MUX_CHANNEL_OF_SONAR(i))
			s->trig_mux_wrong++;
		if (s->n_trig < MAX_TRIGS) {
			s->trig[s->n_trig].at = now;
			s->trig[s->n_trig].sensor = (uint8_t)i;
			s->n_trig++;
		}
		return;
	}
	double us = (double)(now - s->trig_rise_at[i]) / CYC_PER_US;
	if (us < 10)
		s->trig_short++;
	if (us > 30)
		s->trig_long++;
	if (s->trig_min_us == 0 || us < s->trig_min_us)
		s->trig_min_us = us;
	if (us > s->trig_max_us)
		s->trig_max_us = us;
}

static const char *firmware(void)
{
	return harness_firmware("build/avr/test_sonar_avr.elf");
}

/* A fresh board with the firmware, the sonar rig and every observer; configuration in s
 * (set before sim_run). Returns 0 or -1. */
static int sim_open(sim_t *s)
{
	memset(s, 0, sizeof *s);
	if (simboard_load(&s->board, firmware()) != 0)
		return -1;
	sonar_rig_init(&s->rig, s->board.avr);
	const harness_symbol_t syms[] = {
		{ "cfg_max_cm", &s->a_cfg_max },
		{ "cfg_slot_us", &s->a_cfg_slot },
		{ "cfg_order", &s->a_cfg_order },
		{ "cfg_order_len", &s->a_cfg_order_len },
		{ "cfg_temp_dC", &s->a_cfg_temp },
		{ "cfg_temp_set", &s->a_cfg_temp_set },
		{ "init_status", &s->a_status },
		{ "cmd", &s->a_cmd },
		{ "cmd_arg", &s->a_cmd_arg },
		{ "cmd_result", &s->a_cmd_result },
		{ "rep_cm", &s->a_cm },
		{ "rep_raw", &s->a_raw },
		{ "rep_faults", &s->a_faults },
		{ "rep_state", &s->a_state },
		{ "rep_last", &s->a_last },
		{ "rep_t_ms", &s->a_t_ms },
		{ "rep_scans", &s->a_scans },
		{ "rep_lost", &s->a_lost },
		{ "rep_late", &s->a_late },
		{ "rep_too_close", &s->a_too_close },
		{ "rep_polls", &s->a_polls },
		{ "rep_updated", &s->a_updated },
		{ "rep_now_ms", &s->a_now },
	};
	if (harness_symbols(&s->board, syms, sizeof syms / sizeof syms[0], "test_sonar_avr",
	                    firmware()) != 0)
		return -1;
	for (int b = 0; b < 3; b++)
		avr_irq_register_notify(simboard_pin(&s->board, 'G', b), on_pg, s);
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++) {
		s->pctx[i].s = s;
		s->pctx[i].i = i;
		avr_irq_register_notify(simboard_pin(&s->board, BOARD_PORT_CHAR(PIN_SONAR_TRIG_PORT),
		                                     PIN_SONAR_TRIG_BIT0 + i),
		                        on_trig, &s->pctx[i]);
	}
	harness_time_isr(&s->board, BOARD_VECTOR_SONAR_CAPTURE, &s->isr[0]);
	harness_time_isr(&s->board, BOARD_VECTOR_SONAR_COMPARE, &s->isr[1]);
	s->board.avr->sleep = count_sleep;
	sleep_cycles = 0;
	simboard_paint_stack(&s->board);
	return 0;
}

static int sim_run(sim_t *s, double seconds)
{
	return simboard_run(&s->board, seconds, NULL);
}

/* Calls fn(ctx) at simulated time t_ms (from the start). */
typedef void (*at_fn)(sim_t *s, int arg);
typedef struct {
	sim_t *s;
	at_fn fn;
	int arg;
} at_t;

static avr_cycle_count_t at_fire(avr_t *avr, avr_cycle_count_t when, void *param)
{
	(void)avr;
	(void)when;
	at_t *a = param;
	a->fn(a->s, a->arg);
	return 0;
}

static void sim_at(sim_t *s, at_t *a, double t_ms, at_fn fn, int arg)
{
	a->s = s;
	a->fn = fn;
	a->arg = arg;
	avr_cycle_timer_register(s->board.avr, (avr_cycle_count_t)(t_ms * 1000.0 * CYC_PER_US), at_fire,
	                         a);
}

/* The order and slots the firmware runs with (the harness's config over the defaults). */
static void effective(const sim_t *s, uint8_t *order, int *len, uint16_t *slot_us)
{
	sonar_params_t p;
	sonar_params_default(&p);
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++)
		slot_us[i] = s->slot_us[i] ? s->slot_us[i] : p.slot_us[i];
	*len = s->order_len ? s->order_len : p.order_len;
	memcpy(order, s->order_len ? s->order : p.order, (size_t)*len);
}

/* Every trigger sits on the slot grid the configuration defines, anchored at the first
 * trigger, and is the sensor the order names for that slot (a stuck sensor's slot has no
 * trigger; the grid goes on). Returns the worst deviation in us; counts triggers per sensor. */
static double check_grid(sim_t *s, unsigned *per_sensor)
{
	uint8_t order[SONAR_ORDER_MAX];
	uint16_t slot_us[ROBOT_SONAR_COUNT];
	int len;
	effective(s, order, &len, slot_us);
	memset(per_sensor, 0, sizeof(unsigned) * ROBOT_SONAR_COUNT);
	CHECK(s->n_trig > 0);
	CHECK(s->n_trig < MAX_TRIGS);
	if (s->n_trig == 0)
		return 0;
	/* The first slot may belong to a stuck sensor: anchor on the first trigger's slot. */
	int n = 0;
	while (n < len && order[n] != s->trig[0].sensor)
		n++;
	CHECK(n < len);
	uint64_t grid = s->trig[0].at;
	double worst = 0;
	for (int k = 0; k < s->n_trig; k++) {
		uint64_t t = s->trig[k].at;
		while (t > grid + (uint64_t)slot_us[order[n % len]] * CYC_PER_US / 2) {
			grid += (uint64_t)slot_us[order[n % len]] * CYC_PER_US;
			n++;
		}
		double dev = ((double)t - (double)grid) / CYC_PER_US;
		if (fabs(dev) > worst)
			worst = fabs(dev);
		CHECK_MSG(s->trig[k].sensor == order[n % len], "trigger %d: sensor %d in the slot of %d", k,
		          s->trig[k].sensor, order[n % len]);
		per_sensor[s->trig[k].sensor]++;
	}
	CHECK_MSG(worst <= GRID_TOL_US, "trigger off its slot grid by %.1f us", worst);
	return worst;
}

/* Pin-level checks common to every run. */
static void check_pins(sim_t *s)
{
	CHECK_EQ(s->trig_short, 0);
	CHECK_EQ(s->trig_long, 0);
	CHECK_EQ(s->trig_overlap, 0);
	CHECK_EQ(s->trig_mux_wrong, 0);
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++) {
		CHECK_EQ(s->rig.sensor[i].short_triggers, 0);
		CHECK_EQ(s->rig.sensor[i].busy_triggers, 0);
	}
}

/* Checks the ISR budgets and prints the run's figures. */
static void print_figures(sim_t *s, const char *name, double grid_us)
{
	CHECK(s->isr[0].max <= CAPT_BUDGET);
	CHECK(s->isr[1].max > 0 && s->isr[1].max <= COMPA_BUDGET);
	double awake = 1.0 - (double)sleep_cycles / (double)(s->board.avr->cycle - s->start_cycle);
	printf("  %s: %.2f s simulated, %d triggers (%.1f..%.1f us), grid jitter %.1f us, "
	       "ISR max capture %llu / compare %llu cycles, poll max %llu cycles, "
	       "CPU awake %.2f %%, stack %u B\n",
	       name, sim_ms(s) / 1000, s->n_trig, s->trig_min_us, s->trig_max_us, grid_us,
	       (unsigned long long)s->isr[0].max, (unsigned long long)s->isr[1].max,
	       (unsigned long long)s->poll_max, 100 * awake, simboard_stack_peak(&s->board));
}

/* ---- Defaults: timing, order, readings ------------------------------------------------ */

static void set_ranges(sim_t *s, const double *cm)
{
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++)
		hcsr04_set_range(&s->rig.sensor[i], cm[i]);
}

TEST(test_sonar_avr_defaults_scan_in_100_ms_and_read_fixed_ranges)
{
	static sim_t s;
	if (sim_open(&s) != 0) {
		CHECK(0);
		return;
	}
	/* 350 cm is beyond the default 300 cm: the window closes first, as for no target. */
	static const double cm[ROBOT_SONAR_COUNT] = { 25, 120.4, 299, 350, HCSR04_NO_TARGET };
	set_ranges(&s, cm);
	sim_run(&s, 1.25);
	CHECK_EQ((int8_t)peek(&s, s.a_status, 1), SONAR_OK);
	check_pins(&s);
	unsigned per[ROBOT_SONAR_COUNT];
	double jitter = check_grid(&s, per);
	/* 20 ms slots, plain round robin: 5 triggers a scan, each sensor every 100 ms. */
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++)
		CHECK(per[i] >= 12 && per[i] <= 13);
	for (int k = 1; k < s.n_trig; k++)
		CHECK_NEAR((double)(s.trig[k].at - s.trig[k - 1].at) / CYC_PER_US, 20000, GRID_TOL_US);
	static const uint16_t want[ROBOT_SONAR_COUNT] = { 25, 120, 299, 300, 300 };
	static const uint8_t kind[ROBOT_SONAR_COUNT] = { SONAR_RAW_ECHO, SONAR_RAW_ECHO, SONAR_RAW_ECHO,
		                                             SONAR_RAW_NO_ECHO, SONAR_RAW_NO_ECHO };
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++) {
		CHECK_EQ(s.rep.state[i], SONAR_STATE_OK);
		CHECK_EQ(s.rep.cm[i], want[i]);
		CHECK_EQ(s.rep.last[i], kind[i]);
		CHECK_EQ(s.rep.faults[i], 0);
		/* Fresh: pinged within the last scan. */
		CHECK(s.rep.now_ms - s.rep.t_ms[i] <= 100);
	}
	CHECK(s.rep.scans >= 11 && s.rep.scans <= 12);
	CHECK_EQ(s.rep.lost, 0);
	CHECK_EQ(s.rep.late, 0);
	CHECK_EQ(s.rep.too_close, 0);
	/* Sleeping between results: one poll per slot, not a busy loop. */
	CHECK(s.rep.polls >= s.n_trig - 1 && s.rep.polls <= s.n_trig + 1);
	CHECK(s.isr[0].entries > 0 && s.isr[1].entries > 0);
	print_figures(&s, "defaults", jitter);
	simboard_free(&s.board);
}

/* ---- Every sensor across 2..400 cm --------------------------------------------------- */

typedef struct {
	int pings[ROBOT_SONAR_COUNT];
	int checked[ROBOT_SONAR_COUNT], beyond[ROBOT_SONAR_COUNT];
	double worst;
	int hold;
} sweep_t;

#define SWEEP_PINGS 80

/* Ping k of sensor i: 2 + i + 5k cm (together the five cover every cm 2..401), offset by a
 * fraction that cycles through -0.45..+0.45; then fixed ranges for the filter. */
static double sweep_range(void *ctx, const hcsr04_t *part)
{
	static const double frac[5] = { 0, 0.25, 0.45, -0.45, -0.25 };
	static const double hold[ROBOT_SONAR_COUNT] = { 2.0, 123.4, 250, 399.6, HCSR04_NO_TARGET };
	sweep_t *w = ctx;
	int i = part->index, k = w->pings[i]++;
	if (k >= SWEEP_PINGS)
		return hold[i];
	double r = 2 + i + 5 * k + (k > 0 ? frac[(k + i) % 5] : 0);
	return r;
}

static void sweep_report(sim_t *s)
{
	sweep_t *w = s->ctx;
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++) {
		if (!(s->rep.updated & (1u << i)))
			continue;
		double truth = s->rig.sensor[i].last_range_cm; /* the ping this result came from */
		if (truth < 0 || truth > 400) {
			CHECK_EQ(s->rep.last[i], SONAR_RAW_NO_ECHO);
			CHECK_EQ(s->rep.raw[i], 400);
			w->beyond[i]++;
		} else {
			CHECK_EQ(s->rep.last[i], SONAR_RAW_ECHO);
			double err = fabs(s->rep.raw[i] - truth);
			CHECK_MSG(err <= 1.0, "sensor %d: %.2f cm read as %u", i, truth, s->rep.raw[i]);
			if (err > w->worst)
				w->worst = err;
		}
		w->checked[i]++;
	}
}

TEST(test_sonar_avr_every_sensor_reads_2_to_400_cm_within_1_cm)
{
	static sim_t s;
	static sweep_t w;
	memset(&w, 0, sizeof w);
	if (sim_open(&s) != 0) {
		CHECK(0);
		return;
	}
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++) {
		s.max_cm[i] = 400;
		s.slot_us[i] = 26000; /* SONAR_SLOT_NEED_US(400, 12, 2400) = 25743 */
	}
	sonar_rig_set_range_fn(&s.rig, sweep_range, &w);
	s.on_report = sweep_report;
	s.ctx = &w;
	sim_run(&s, (SWEEP_PINGS + 4) * 0.130 + 0.05);
	CHECK_EQ((int8_t)peek(&s, s.a_status, 1), SONAR_OK);
	check_pins(&s);
	unsigned per[ROBOT_SONAR_COUNT];
	double jitter = check_grid(&s, per);
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++)
		CHECK(w.checked[i] >= SWEEP_PINGS + 3);
	CHECK(w.beyond[3] >= 1 && w.beyond[4] >= 4); /* 400.45, 400.55 cm, the held "no target" */
	/* Filtered readings of the held ranges. */
	static const uint16_t want[ROBOT_SONAR_COUNT] = { 2, 123, 250, 400, 400 };
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++) {
		CHECK_EQ(s.rep.state[i], SONAR_STATE_OK);
		CHECK_EQ(s.rep.cm[i], want[i]);
	}
	CHECK_EQ(s.rep.too_close, 0);
	CHECK_EQ(s.rep.lost, 0);
	CHECK_EQ(s.rep.late, 0);
	printf("  sweep: %d readings, worst error %.3f cm\n",
	       w.checked[0] + w.checked[1] + w.checked[2] + w.checked[3] + w.checked[4], w.worst);
	print_figures(&s, "sweep", jitter);
	simboard_free(&s.board);
}

/* ---- Dead sensors -------------------------------------------------------------------- */

typedef struct {
	double first_dead0_ms; /* first report of sensor 0 DEAD after it died */
	double ok2_ms;         /* first report of sensor 2 OK after its revival */
	int open_space_while_dead;
} dead_t;

static void set_mode(sim_t *s, int arg)
{
	hcsr04_set_mode(&s->rig.sensor[arg & 7], (hcsr04_mode_t)(arg >> 3));
}

static void dead_report(sim_t *s)
{
	dead_t *d = s->ctx;
	double t = sim_ms(s);
	if (s->rep.state[2] == SONAR_STATE_OK && d->ok2_ms == 0 && t > 1000)
		d->ok2_ms = t;
	if (s->rep.state[0] == SONAR_STATE_DEAD && d->first_dead0_ms == 0 && t > 600)
		d->first_dead0_ms = t;
	/* Before its revival sensor 2 never shows a range (or "open space"). */
	if (t < 1000 && (s->rep.state[2] != SONAR_STATE_DEAD || s->rep.cm[2] != 0) && s->reports > 3)
		d->open_space_while_dead++;
}

TEST(test_sonar_avr_dead_sensors_are_flagged_and_do_not_stall_the_scan)
{
	static sim_t s;
	static dead_t d;
	static at_t die0, revive2;
	memset(&d, 0, sizeof d);
	if (sim_open(&s) != 0) {
		CHECK(0);
		return;
	}
	static const double cm[ROBOT_SONAR_COUNT] = { 60, 150, 80, 200, 40 };
	set_ranges(&s, cm);
	hcsr04_set_mode(&s.rig.sensor[2], HCSR04_DEAD); /* dead from power-up */
	s.rig.sensor[1].burst_delay_us = 2300;          /* a late clone: still alive */
	s.rig.sensor[4].burst_delay_us = 2600;          /* past the rise timeout: dead */
	sim_at(&s, &die0, 600, set_mode, 0 | (HCSR04_DEAD << 3));
	sim_at(&s, &revive2, 1000, set_mode, 2 | (HCSR04_NORMAL << 3));
	s.on_report = dead_report;
	s.ctx = &d;

	sim_run(&s, 0.55);
	CHECK_EQ(s.rep.state[2], SONAR_STATE_DEAD);
	CHECK_EQ(s.rep.cm[2], 0); /* never read as open space */
	CHECK_EQ(s.rep.last[2], SONAR_RAW_DEAD);
	CHECK_EQ(s.rep.state[4], SONAR_STATE_DEAD);
	CHECK_EQ(s.rep.state[1], SONAR_STATE_OK);
	CHECK_EQ(s.rep.cm[1], 150);
	CHECK_EQ(s.rep.state[0], SONAR_STATE_OK);
	CHECK_EQ(s.rep.cm[0], 60);
	CHECK_EQ(s.rep.cm[3], 200);

	sim_run(&s, 1.0);
	/* Sensor 0 died at 600 ms: flagged at its next slot, its last range kept but ageing. */
	CHECK(d.first_dead0_ms > 600 && d.first_dead0_ms < 600 + 100 + 20);
	CHECK_EQ(s.rep.state[0], SONAR_STATE_DEAD);
	CHECK_EQ(s.rep.cm[0], 60);
	CHECK(s.rep.now_ms - s.rep.t_ms[0] > 800);
	/* Sensor 2 revived at 1000 ms: OK after a full median window (3 scans). */
	CHECK(d.ok2_ms > 1000 && d.ok2_ms < 1000 + 400 + 20);
	CHECK_EQ(s.rep.state[2], SONAR_STATE_OK);
	CHECK_EQ(s.rep.cm[2], 80);
	CHECK_EQ(d.open_space_while_dead, 0);
	/* Dead sensors keep their slots and are retried every scan; the others keep 100 ms. */
	check_pins(&s);
	unsigned per[ROBOT_SONAR_COUNT];
	double jitter = check_grid(&s, per);
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++)
		CHECK(per[i] >= 15 && per[i] <= 16);
	CHECK(s.rig.sensor[0].dead_triggers >= 9);
	CHECK(s.rig.sensor[2].dead_triggers >= 9);
	CHECK(s.rep.faults[4] >= 15);
	CHECK_EQ(s.rep.late, 0);
	CHECK_EQ(s.rep.lost, 0);
	print_figures(&s, "dead", jitter);
	simboard_free(&s.board);
}

/* ---- A stuck sensor ------------------------------------------------------------------ */

typedef struct {
	double first_stuck_ms, ok_again_ms;
	uint64_t stuck_from, stuck_to; /* cycles */
} stuck_t;

static void stuck_report(sim_t *s)
{
	stuck_t *st = s->ctx;
	double t = sim_ms(s);
	if (s->rep.state[3] == SONAR_STATE_STUCK && st->first_stuck_ms == 0)
		st->first_stuck_ms = t;
	if (s->rep.state[3] == SONAR_STATE_OK && st->first_stuck_ms > 0 && st->ok_again_ms == 0)
		st->ok_again_ms = t;
}

TEST(test_sonar_avr_stuck_sensor_is_flagged_and_the_others_keep_their_period)
{
	static sim_t s;
	static stuck_t st;
	static at_t on, off;
	memset(&st, 0, sizeof st);
	if (sim_open(&s) != 0) {
		CHECK(0);
		return;
	}
	static const double cm[ROBOT_SONAR_COUNT] = { 70, 90, 110, 130, 150 };
	set_ranges(&s, cm);
	sim_at(&s, &on, 405, set_mode, 3 | (HCSR04_STUCK << 3));
	sim_at(&s, &off, 1005, set_mode, 3 | (HCSR04_NORMAL << 3));
	s.on_report = stuck_report;
	s.ctx = &st;
	sim_run(&s, 1.6);
	/* Stuck at 405 ms; due next around 460 ms: flagged then, not triggered while stuck. */
	CHECK(st.first_stuck_ms > 405 && st.first_stuck_ms < 405 + 100 + 20);
	CHECK(st.ok_again_ms > 1005 && st.ok_again_ms < 1005 + 400 + 20);
	int triggers_while_stuck = 0;
	for (int k = 0; k < s.n_trig; k++) {
		double t = (double)(s.trig[k].at - s.start_cycle) / (CYC_PER_US * 1000.0);
		if (s.trig[k].sensor == 3 && t > 405 && t < 1005)
			triggers_while_stuck++;
	}
	CHECK_EQ(triggers_while_stuck, 0);
	CHECK_EQ(s.rig.sensor[3].dead_triggers, 0);
	check_pins(&s);
	unsigned per[ROBOT_SONAR_COUNT];
	double jitter = check_grid(&s, per); /* the others stay on their 20 ms grid */
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++) {
		if (i != 3)
			CHECK(per[i] >= 16 && per[i] <= 17);
		CHECK_EQ(s.rep.state[i], SONAR_STATE_OK);
		CHECK_EQ(s.rep.cm[i], (uint16_t)cm[i]);
	}
	CHECK(per[3] >= 9 && per[3] <= 11);
	CHECK(s.rep.faults[3] >= 5 && s.rep.faults[3] <= 6);
	CHECK_EQ(s.rep.late, 0);
	print_figures(&s, "stuck", jitter);
	simboard_free(&s.board);
}

/* ---- Temperature ----------------------------------------------------------------------- */

/* The simulated air: the part's echo time per cm at dc tenths of °C. */
static double us_per_cm_at(int dc)
{
	return 58.0 * sqrt((20.0 + 273.15) / (dc / 10.0 + 273.15));
}

static void set_air(sim_t *s, int dc)
{
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++)
		s->rig.sensor[i].us_per_cm = us_per_cm_at(dc);
}

static void command(sim_t *s, uint8_t c, int16_t arg)
{
	poke(s, s->a_cmd_arg, (uint16_t)arg, 2);
	poke(s, s->a_cmd, c, 1);
}

TEST(test_sonar_avr_temperature_correction)
{
	static sim_t s;
	if (sim_open(&s) != 0) {
		CHECK(0);
		return;
	}
	static const double cm[ROBOT_SONAR_COUNT] = { 30, 100, 200, 280, HCSR04_NO_TARGET };
	set_ranges(&s, cm);
	s.temp_dC = 350; /* 35 °C air, told at init */
	s.temp_set = 1;
	set_air(&s, 350);
	sim_run(&s, 0.45);
	for (int i = 0; i < 4; i++)
		CHECK_NEAR(s.rep.cm[i], cm[i], 1);
	CHECK_EQ(s.rep.cm[4], 300);
	/* The air cools to 0 °C: uncorrected, an echo from 200 cm now reads about 207 cm. */
	set_air(&s, 0);
	sim_run(&s, 0.45);
	CHECK_NEAR(s.rep.cm[2], 200 * sqrt((35 + 273.15) / 273.15), 1);
	command(&s, 1, 0);
	sim_run(&s, 0.45);
	CHECK_EQ((int8_t)peek(&s, s.a_cmd_result, 1), SONAR_OK);
	for (int i = 0; i < 4; i++)
		CHECK_NEAR(s.rep.cm[i], cm[i], 1);
	CHECK_EQ(s.rep.cm[4], 300);
	/* -40 °C: the 300.5 cm window (19.5 ms) no longer fits a 20 ms slot after a 0.45 ms
	 * rise; it is cut at the guard, "nothing within" says how far it listened, and the slot
	 * grid does not move. */
	set_air(&s, -400);
	command(&s, 1, -400);
	sim_run(&s, 0.45);
	for (int i = 0; i < 4; i++)
		CHECK_NEAR(s.rep.cm[i], cm[i], 1);
	CHECK(s.rep.cm[4] >= 295 && s.rep.cm[4] < 300);
	command(&s, 1, 900); /* out of range: refused, nothing changes */
	sim_run(&s, 0.1);
	CHECK_EQ((int8_t)peek(&s, s.a_cmd_result, 1), SONAR_ERR_TEMPERATURE);
	sim_run(&s, 0.3);
	for (int i = 0; i < 4; i++)
		CHECK_NEAR(s.rep.cm[i], cm[i], 1);
	check_pins(&s);
	unsigned per[ROBOT_SONAR_COUNT];
	double jitter = check_grid(&s, per);
	CHECK_EQ(s.rep.late, 0);
	print_figures(&s, "temperature", jitter);
	printf("  -40 °C: nothing within %u cm (window cut at the slot's guard)\n", s.rep.cm[4]);
	simboard_free(&s.board);
}

/* ---- Noise and dropouts ---------------------------------------------------------------- */

typedef struct {
	int raw_dropouts, filtered_at_max, filtered, worst_err_x10;
} noise_t;

static const double noise_cm_of[ROBOT_SONAR_COUNT] = { 40, 90, 150, 220, 280 };

static void noise_report(sim_t *s)
{
	noise_t *n = s->ctx;
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++) {
		if (!(s->rep.updated & (1u << i)))
			continue;
		if (s->rep.last[i] == SONAR_RAW_NO_ECHO)
			n->raw_dropouts++;
		if (s->rep.state[i] != SONAR_STATE_OK)
			continue;
		n->filtered++;
		if (s->rep.cm[i] == 300) {
			n->filtered_at_max++;
			continue;
		}
		int err = (int)lround(10 * fabs(s->rep.cm[i] - noise_cm_of[i]));
		if (err > n->worst_err_x10)
			n->worst_err_x10 = err;
	}
}

TEST(test_sonar_avr_median_filter_against_noise_and_dropouts)
{
	static sim_t s;
	static noise_t n;
	memset(&n, 0, sizeof n);
	if (sim_open(&s) != 0) {
		CHECK(0);
		return;
	}
	set_ranges(&s, noise_cm_of);
	sonar_rig_set_noise(&s.rig, 1.5, 0.10, 1234);
	s.on_report = noise_report;
	s.ctx = &n;
	sim_run(&s, 6.0);
	CHECK(n.filtered >= 280);
	CHECK(n.raw_dropouts >= 15); /* about 10 % of 300 pings */
	/* A median of 3 reads "open space" only when 2 of its 3 pings dropped out:
	 * 3p^2(1 - p) + p^3 = 2.8 % at p = 10 %. */
	CHECK(n.filtered_at_max * 2 <= n.raw_dropouts);
	/* 1.5 cm noise: within 4 sigma (a window holding a dropout takes the larger of the
	 * other two, so up to 3 sigma + 0.5 cm of rounding is expected). */
	CHECK(n.worst_err_x10 <= 60);
	printf("  noise 1.5 cm, dropout 10 %%: %d raw dropouts, %d of %d filtered readings at max, "
	       "worst filtered error %.1f cm\n",
	       n.raw_dropouts, n.filtered_at_max, n.filtered, n.worst_err_x10 / 10.0);
	check_pins(&s);
	unsigned per[ROBOT_SONAR_COUNT];
	print_figures(&s, "noise", check_grid(&s, per));
	simboard_free(&s.board);
}

/* ---- Custom order and per-sensor slots ------------------------------------------------- */

TEST(test_sonar_avr_custom_order_and_slots_set_the_scan_period)
{
	static sim_t s;
	if (sim_open(&s) != 0) {
		CHECK(0);
		return;
	}
	static const uint8_t front[] = { 2, 1, 0, 2, 3, 4 };
	memcpy(s.order, front, sizeof front);
	s.order_len = sizeof front;
	s.max_cm[0] = s.max_cm[4] = 150; /* the flanks look less far, in 12 ms slots */
	s.slot_us[0] = s.slot_us[4] = 12000;
	static const double cm[ROBOT_SONAR_COUNT] = { 160, 90, 100, 110, 140 };
	set_ranges(&s, cm);
	sim_run(&s, 1.1);
	CHECK_EQ((int8_t)peek(&s, s.a_status, 1), SONAR_OK);
	check_pins(&s);
	unsigned per[ROBOT_SONAR_COUNT];
	double jitter = check_grid(&s, per);
	/* A scan: 20 + 20 + 12 + 20 + 20 + 12 = 104 ms; the centre twice a scan. */
	double last2 = 0;
	int n2 = 0;
	for (int k = 0; k < s.n_trig; k++)
		if (s.trig[k].sensor == 0) {
			double t = (double)s.trig[k].at / CYC_PER_US;
			if (n2++ > 0)
				CHECK_NEAR(t - last2, 104000, GRID_TOL_US);
			last2 = t;
		}
	CHECK(per[2] >= 2 * per[1] - 1 && per[2] <= 2 * per[1] + 1);
	CHECK_EQ(s.rep.cm[0], 150); /* 160 cm is beyond its 150 cm */
	CHECK_EQ(s.rep.last[0], SONAR_RAW_NO_ECHO);
	for (int i = 1; i < ROBOT_SONAR_COUNT; i++)
		CHECK_EQ(s.rep.cm[i], (uint16_t)cm[i]);
	CHECK(s.rep.scans >= 9 && s.rep.scans <= 11);
	print_figures(&s, "custom order", jitter);
	simboard_free(&s.board);
}

TEST(test_sonar_avr_refuses_a_slot_too_short_for_its_range)
{
	static sim_t s;
	if (sim_open(&s) != 0) {
		CHECK(0);
		return;
	}
	s.slot_us[1] = 15000; /* 300 cm needs 19.9 ms */
	int state = sim_run(&s, 0.3);
	CHECK_EQ(state, cpu_Done); /* the test firmware halts on an init error */
	CHECK_EQ((int8_t)peek(&s, s.a_status, 1), SONAR_ERR_SLOT);
	CHECK_EQ(s.n_trig, 0); /* and the sonar never started */
	simboard_free(&s.board);
}

/* ---- Contact range --------------------------------------------------------------------- */

TEST(test_sonar_avr_contact_range_reads_as_the_minimum_never_open_space)
{
	static sim_t s;
	if (sim_open(&s) != 0) {
		CHECK(0);
		return;
	}
	/* 0.05 cm: a 2.9 us echo that ends before the capture ISR can switch edges;
	 * 1 cm: a 58 us echo, measured as under 2 cm: both read as something at the sensor. */
	static const double cm[ROBOT_SONAR_COUNT] = { 0.05, 1.0, 50, 50, 50 };
	set_ranges(&s, cm);
	sim_run(&s, 0.65);
	for (int i = 0; i < 2; i++) {
		CHECK_EQ(s.rep.state[i], SONAR_STATE_OK);
		CHECK_EQ(s.rep.cm[i], SONAR_MIN_CM);
		CHECK_EQ(s.rep.last[i], SONAR_RAW_ECHO);
	}
	CHECK_EQ(s.rep.raw[0], 0);
	CHECK_EQ(s.rep.raw[1], 1);
	CHECK(s.rep.too_close >= 12);
	CHECK_EQ(s.rep.cm[2], 50);
	check_pins(&s);
	unsigned per[ROBOT_SONAR_COUNT];
	print_figures(&s, "contact", check_grid(&s, per));
	simboard_free(&s.board);
}
