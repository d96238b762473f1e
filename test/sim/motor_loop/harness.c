/*
 * simavr test of the closed speed loop (fw.c runs the real motion module) on the simulated
 * robot: two motor_hbridge parts on the PWM and direction pins, two wheel_encoder parts on
 * the encoder pins, and the physics in between: every 1 ms each motor is stepped, its
 * wheel's travel fed to its encoder and to the true pose (exact arcs, robot.h geometry).
 *
 * Run 1, nominal battery: a 300 mm/s step, a spin in place, an arc; then the commands stop.
 * Run 2, 70 % battery: the same step.
 * Checked: step response (time to within 5 %, overshoot, no sustained oscillation) of the
 * true wheel speed; the firmware's duty is the duty at the pins; encoder counts equal the
 * wheels' travel; the firmware's odometry follows the true pose; the command timeout brakes
 * the wheels to rest and leaves the bridge off (EN low, IN low).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <sim_cycle_timers.h>

#include "motor.h"
#include "odometry.h"
#include "parts/motor_hbridge.h"
#include "parts/wheel_encoder.h"
#include "board.h"
#include "robot.h"
#include "drive_rig.h"
#include "harness.h"
#include "simboard.h"
#include "testlib.h"

/* The mailbox structs are read byte for byte: their AVR layout (no padding) must equal the
 * host's, which holds because every field is naturally aligned. */
_Static_assert(sizeof(motor_status_t) == 16, "motor_status_t layout");
_Static_assert(sizeof(odometry_t) == 16, "odometry_t layout");

#define MM_PER_COUNT (M_PI * ROBOT_WHEEL_DIAMETER_UM / 1000.0 / ROBOT_ENC_COUNTS_PER_REV)
#define MAX_MS       4000

typedef struct {
	simboard_t board;
	motor_hbridge_t motor[2];
	wheel_encoder_t enc[2];
	long a_left, a_right, a_seq, a_keep, a_done, a_status, a_odo, a_enc_l, a_enc_r, a_now,
			a_last_cmd;
	/* physics */
	double travel[2];       /* mm */
	double x, y, h;         /* true pose, mm, mm, rad */
	int ms;                 /* physics steps so far */
	double v[MAX_MS][2];    /* wheel speed after each ms */
	double duty[MAX_MS][2]; /* part's measured signed drive over each ms */
	/* firmware samples, at each control step */
	int steps;
	double fw_duty_sum[2];
	int fw_duty_n;
	int duty_window; /* 1 while the duty comparison accumulates */
	double part_duty_sum[2];
	int part_duty_n;
	int count_mismatch; /* |firmware counts - pins| > 1 at a step */
	int marker;
	motor_status_t status;
	odometry_t odo;
	uint32_t now_ms, last_cmd_ms;
	int timeout_ms; /* physics ms when TIMEOUT was first seen */
	int off_ms;     /* ... and state OFF after it */
	/* cost of motor_update(): PG1 high while it runs */
	harness_bracket_t bracket;
	uint64_t upd_max, upd_sum;
	unsigned upd_long; /* calls that ran a step (> 500 cycles) */
} run_t;

static run_t run;

static void peek(long addr, void *dst, size_t n)
{
	memcpy(dst, run.board.avr->data + addr, n);
}

static avr_cycle_count_t on_physics(struct avr_t *avr, avr_cycle_count_t when, void *param)
{
	(void)param;
	const double dt = 1e-3;
	double d[2];
	for (int s = 0; s < 2; s++) {
		double v0 = run.motor[s].speed_mm_s;
		double v1 = motor_hbridge_step(&run.motor[s], dt);
		d[s] = (v0 + v1) / 2 * dt;
		wheel_encoder_move(&run.enc[s], d[s], dt);
		run.travel[s] += d[s];
		if (run.ms < MAX_MS) {
			run.v[run.ms][s] = v1;
			run.duty[run.ms][s] = run.motor[s].drive;
		}
		if (run.duty_window) {
			run.part_duty_sum[s] += run.motor[s].drive;
			if (s == 1)
				run.part_duty_n++;
		}
	}
	double ds = (d[0] + d[1]) / 2, dh = (d[1] - d[0]) / ROBOT_TRACK_MM;
	if (fabs(dh) < 1e-12) {
		run.x += ds * cos(run.h);
		run.y += ds * sin(run.h);
	} else {
		double r = ds / dh;
		run.x += r * (sin(run.h + dh) - sin(run.h));
		run.y -= r * (cos(run.h + dh) - cos(run.h));
	}
	run.h += dh;
	run.ms++;
	return when + avr->frequency / 1000;
}

static void on_step(struct avr_irq_t *irq, uint32_t value, void *param)
{
	(void)irq;
	(void)param;
	if ((int)value == run.marker)
		return;
	run.marker = (int)value;
	run.steps++;
	peek(run.a_status, &run.status, sizeof run.status);
	peek(run.a_odo, &run.odo, sizeof run.odo);
	peek(run.a_now, &run.now_ms, 4);
	peek(run.a_last_cmd, &run.last_cmd_ms, 4);
	int16_t enc[2];
	peek(run.a_enc_l, &enc[0], 2);
	peek(run.a_enc_r, &enc[1], 2);
	for (int s = 0; s < 2; s++)
		if (abs(enc[s] - (int16_t)wheel_encoder_count(&run.enc[s])) > 1)
			run.count_mismatch++;
	if (run.duty_window) {
		for (int s = 0; s < 2; s++)
			run.fw_duty_sum[s] += run.status.duty[s] / 1024.0;
		run.fw_duty_n++;
	}
	if ((run.status.faults & MOTOR_FAULT_TIMEOUT) && !run.timeout_ms)
		run.timeout_ms = run.ms;
	if (run.timeout_ms && run.status.state == MOTOR_STATE_OFF && !run.off_ms)
		run.off_ms = run.ms;
}

static void on_bracket(struct avr_irq_t *irq, uint32_t value, void *param)
{
	(void)irq;
	(void)param;
	uint64_t c;
	if (harness_bracket_edge(&run.bracket, &run.board, value, &c) != HARNESS_BRACKET_CLOSED)
		return;
	if (c > run.upd_max)
		run.upd_max = c;
	if (c > 500) {
		run.upd_sum += c;
		run.upd_long++;
	}
}

static int load(double battery)
{
	const char *elf = harness_firmware("build/avr/test_motor_loop.elf");
	memset(&run, 0, sizeof run);
	if (simboard_load(&run.board, elf) != 0)
		return -1;
	simboard_t *b = &run.board;
	const harness_symbol_t syms[] = {
		{ "mb_left", &run.a_left },
		{ "mb_right", &run.a_right },
		{ "mb_cmd_seq", &run.a_seq },
		{ "mb_keepalive", &run.a_keep },
		{ "mb_done", &run.a_done },
		{ "mb_status", &run.a_status },
		{ "mb_odo", &run.a_odo },
		{ "mb_enc_l", &run.a_enc_l },
		{ "mb_enc_r", &run.a_enc_r },
		{ "mb_now_ms", &run.a_now },
		{ "mb_last_cmd_ms", &run.a_last_cmd },
	};
	if (harness_symbols(b, syms, sizeof syms / sizeof syms[0], "test_motor_loop", elf) != 0)
		return -1;
	drive_rig_motors(b->avr, run.motor);
	run.motor[0].battery = run.motor[1].battery = battery;
	drive_rig_encoders(b->avr, run.enc);
	avr_irq_register_notify(simboard_pin(b, 'G', 0), on_step, NULL);
	avr_irq_register_notify(simboard_pin(b, 'G', 1), on_bracket, NULL);
	simboard_paint_stack(b);
	avr_cycle_timer_register(b->avr, b->avr->frequency / 1000, on_physics, NULL);
	return 0;
}

static void command(int16_t left, int16_t right, int keepalive)
{
	uint8_t *d = run.board.avr->data;
	d[run.a_left] = (uint8_t)left;
	d[run.a_left + 1] = (uint8_t)((uint16_t)left >> 8);
	d[run.a_right] = (uint8_t)right;
	d[run.a_right + 1] = (uint8_t)((uint16_t)right >> 8);
	d[run.a_keep] = (uint8_t)keepalive;
	d[run.a_seq]++;
}

/* Runs until the physics has stepped t_ms times (the deadline may fall just before a
 * step's timer: go on until it has run). */
static void run_to(int t_ms)
{
	while (run.ms < t_ms)
		simboard_run(&run.board, (t_ms - run.ms) / 1000.0 + 1e-5, NULL);
}

typedef struct {
	double t95, over, mean, ptp;
} step_fig_t;

/* Step figures of wheel s commanded to cmd at ms t0, over [t0, t1) ms: t95 = time after
 * which the speed stays within 5 % (at least 5 mm/s); overshoot = the largest excursion
 * past cmd in the direction of the step; mean and peak-to-peak over the last 300 ms. */
static step_fig_t figures(int s, double cmd, int t0, int t1)
{
	step_fig_t f = { -1, 0, 0, 0 };
	double sign = cmd < 0 ? -1 : 1, c = fabs(cmd), lo = 1e9, hi = -1e9, sum = 0;
	double up = run.v[t0][s] * sign < c ? 1.0 : -1.0; /* the step's direction */
	int n = 0, in_since = -1;
	for (int k = t0; k < t1; k++) {
		double v = run.v[k][s] * sign;
		f.over = fmax(f.over, (v - c) * up);
		if (fabs(v - c) <= fmax(0.05 * c, 5.0)) {
			if (in_since < 0)
				in_since = k;
		} else {
			in_since = -1;
		}
		if (k >= t1 - 300) {
			sum += v;
			n++;
			lo = v < lo ? v : lo;
			hi = v > hi ? v : hi;
		}
	}
	f.t95 = in_since < 0 ? -1 : (in_since - t0) / 1000.0;
	f.mean = n ? sum / n : 0;
	f.ptp = hi - lo;
	return f;
}

static void check_step(const char *what, int s, double cmd, int t0, int t1)
{
	step_fig_t f = figures(s, cmd, t0, t1);
	double c = fabs(cmd);
	printf("  %-28s %s %5.0f mm/s: t95 %.3f s, overshoot %.1f, mean %.1f, ripple %.1f p-p\n", what,
	       s ? "R" : "L", cmd, f.t95, f.over, f.mean, f.ptp);
	CHECK_MSG(f.t95 >= 0 && f.t95 <= 0.5, "%s: t95 %.3f s", what, f.t95);
	CHECK_MSG(f.over <= 0.05 * c + 3, "%s: overshoot %.1f mm/s", what, f.over);
	CHECK_MSG(fabs(f.mean - c) <= 0.02 * c + 1, "%s: mean %.1f", what, f.mean);
	CHECK_MSG(f.ptp <= 0.04 * c + 6, "%s: ripple %.1f p-p", what, f.ptp);
}

/* The firmware's mean duty against the part's (the pins') over [t0, t1) ms. */
static void check_duty(const char *what, int t0, int t1)
{
	run_to(t0);
	memset(run.fw_duty_sum, 0, sizeof run.fw_duty_sum);
	memset(run.part_duty_sum, 0, sizeof run.part_duty_sum);
	run.fw_duty_n = run.part_duty_n = 0;
	run.duty_window = 1;
	run_to(t1);
	run.duty_window = 0;
	for (int s = 0; s < 2; s++) {
		double fw = run.fw_duty_sum[s] / run.fw_duty_n,
			   pins = run.part_duty_sum[s] / run.part_duty_n;
		printf("  %-28s %s duty: firmware %.4f, at the pins %.4f\n", what, s ? "R" : "L", fw, pins);
		CHECK_MSG(fabs(fw - pins) <= 0.01, "%s: duty %.4f vs pins %.4f", what, fw, pins);
	}
}

TEST(test_motor_loop_nominal_battery)
{
	if (load(1.0) != 0) {
		CHECK_MSG(0, "cannot load the firmware");
		return;
	}
	run_to(50);
	CHECK_EQ(run.status.state, MOTOR_STATE_OFF);
	CHECK(run.motor[0].share[MOTOR_HBRIDGE_COAST] > 0.999); /* off after reset */
	command(300, 300, 1);
	check_duty("step 300", 650, 1050);
	check_step("step 300/300", 0, 300, 50, 1050);
	check_step("step 300/300", 1, 300, 50, 1050);

	command(-200, 200, 1);
	check_duty("spin -200/200", 1450, 1850);
	check_step("spin -200/200", 0, -200, 1050, 1850);
	check_step("spin -200/200", 1, 200, 1050, 1850);

	command(250, 150, 1);
	run_to(2650);
	check_step("arc 250/150", 0, 250, 1850, 2650);
	check_step("arc 250/150", 1, 150, 1850, 2650);

	/* Odometry: the firmware's pose against the true one. */
	double ox = run.odo.x_um / 1000.0, oy = run.odo.y_um / 1000.0;
	double oh = run.odo.heading * (360.0 / 4294967296.0);
	double th = fmod(run.h * 180 / M_PI + 720.0, 360.0);
	double dh = fabs(fmod(oh - th + 540.0, 360.0) - 180.0);
	printf("  pose after 2.6 s: firmware (%.1f, %.1f, %.2f deg), true (%.1f, %.1f, %.2f deg)\n", ox,
	       oy, oh, run.x, run.y, th);
	CHECK(hypot(ox - run.x, oy - run.y) <= 3.0);
	CHECK(dh <= 0.5);

	/* Encoders: the firmware's counters at every step equal what the pins showed (to the
	 * edge that may have come since); the pins equal the travel. */
	CHECK_EQ(run.count_mismatch, 0);
	for (int s = 0; s < 2; s++)
		CHECK_NEAR((double)wheel_encoder_count(&run.enc[s]), run.travel[s] / MM_PER_COUNT, 1.0);

	/* Timeout: no more commands. */
	run.board.avr->data[run.a_keep] = 0;
	run_to(3400);
	int last_cmd = (int)run.last_cmd_ms;
	printf("  last command at %d ms, timeout seen at %d ms, off at %d ms\n", last_cmd,
	       run.timeout_ms, run.off_ms);
	CHECK(run.timeout_ms >= last_cmd + MOTOR_CMD_TIMEOUT_MS);
	CHECK(run.timeout_ms <= last_cmd + MOTOR_CMD_TIMEOUT_MS + MOTOR_PERIOD_MS + 2);
	/* Braked: well below a coasting wheel's speed 100 ms later. */
	double v100 = fmax(fabs(run.v[run.timeout_ms + 100][0]), fabs(run.v[run.timeout_ms + 100][1]));
	CHECK_MSG(v100 <= 15, "100 ms after the timeout: %.1f mm/s", v100);
	CHECK(run.off_ms > run.timeout_ms && run.off_ms <= run.timeout_ms + 250);
	CHECK_EQ(run.status.state, MOTOR_STATE_OFF);
	for (int s = 0; s < 2; s++) {
		CHECK(fabs(run.motor[s].speed_mm_s) < 5);
		CHECK(run.motor[s].share[MOTOR_HBRIDGE_COAST] > 0.999);
		CHECK(!run.motor[s].en && !run.motor[s].in1 && !run.motor[s].in2);
	}
	printf("  motor_update() with a step: mean %.0f, max %llu cycles (%.0f us), %u steps; "
	       "CPU %.2f %%; stack peak %u B\n",
	       run.upd_long ? (double)run.upd_sum / run.upd_long : 0, (unsigned long long)run.upd_max,
	       run.upd_max / 16.0, run.upd_long, 100.0 * run.upd_sum / (double)run.board.avr->cycle,
	       simboard_stack_peak(&run.board));
	CHECK(run.upd_long >= 300);
	CHECK(run.upd_max < 16000); /* a step takes well under 1 ms */
	run.board.avr->data[run.a_done] = 1;
	CHECK_EQ(simboard_run(&run.board, 0.01, NULL), cpu_Done);
	simboard_free(&run.board);
}

TEST(test_motor_loop_weak_battery)
{
	if (load(0.7) != 0) {
		CHECK_MSG(0, "cannot load the firmware");
		return;
	}
	run_to(50);
	command(300, -250, 1);
	run_to(1250);
	check_step("70 % battery 300/-250", 0, 300, 50, 1250);
	check_step("70 % battery 300/-250", 1, -250, 50, 1250);
	CHECK_EQ(run.count_mismatch, 0);
	CHECK_EQ(run.status.faults & MOTOR_FAULT_SATURATED, 0);
	run.board.avr->data[run.a_done] = 1;
	CHECK_EQ(simboard_run(&run.board, 0.01, NULL), cpu_Done);
	simboard_free(&run.board);
}
