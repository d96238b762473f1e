/*
 * simavr test of `stop` on the robot's real firmware (build/avr/robot.elf): the sonar bank
 * sees open space, the motors and encoders are wired with the wheels lifted (they turn, the
 * robot goes nowhere), and the command link is driven as a builder's program would. What
 * must hold, whatever is in front of the stop on the link (bursts of 100 lines whose
 * answers take seconds, telemetry at 10 Hz, floods of garbage, receive overruns):
 *  - the bridge stops driving (all four direction inputs low: brake, then coast) within one
 *    control step (20 ms) of the stop's '\n' reaching the USART, and stays so;
 *  - a `go` read after the stop had arrived, but sent before it, does not restart it;
 *  - every line the robot kept is answered in order, lost ones cost one `err overrun`,
 *    the stop is answered `ok stop`, and the next line after an overrun is clean.
 *
 *   test_link_stop BUILD/avr/robot.elf
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <avr_uart.h>

#include "link_config.h"
#include "link_flood.h"
#include "parts/motor_hbridge.h"
#include "parts/wheel_encoder.h"
#include "board.h"
#include "drive_rig.h"
#include "harness.h"
#include "simboard.h"
#include "sonar_rig.h"
#include "testlib.h"

#define MAX_LINES      4000
#define STEP_S         0.001
#define CONTROL_STEP_S 0.020

typedef struct {
	simboard_t b;
	sonar_rig_t rig;
	motor_hbridge_t motor[2];
	wheel_encoder_t enc[2];
	char lines[MAX_LINES][SIMBOARD_UART_LINE_MAX];
	double line_t[MAX_LINES];
	int n;
	/* The bridge's direction inputs (IN1, IN2 of each motor): high = driven. */
	uint8_t in_level[4];
	double drive_on_s;  /* last time an input went high (-1: never) */
	double drive_off_s; /* last time the last high input went low */
	/* Bytes handed to the USART, and the time the marked one (the stop's '\n') was. */
	uint64_t bytes_in, mark_at;
	double mark_s;
} run_t;

static run_t run;

static double now_s(run_t *r)
{
	return simboard_time_s(&r->b);
}

static void on_line(void *ctx, const char *line)
{
	run_t *r = ctx;
	if (r->n < MAX_LINES) {
		r->line_t[r->n] = now_s(r);
		snprintf(r->lines[r->n++], SIMBOARD_UART_LINE_MAX, "%s", line);
	}
}

static void on_uart_in(struct avr_irq_t *irq, uint32_t value, void *param)
{
	(void)irq;
	(void)value;
	run_t *r = param;
	if (++r->bytes_in == r->mark_at)
		r->mark_s = now_s(r);
}

static void on_direction(struct avr_irq_t *irq, uint32_t value, void *param)
{
	run_t *r = param;
	static const int bits[4] = { PIN_MOTOR_L_IN1_BIT, PIN_MOTOR_L_IN2_BIT, PIN_MOTOR_R_IN1_BIT,
		                         PIN_MOTOR_R_IN2_BIT };
	int any_before = 0, any_after = 0;
	for (int i = 0; i < 4; i++) {
		any_before |= r->in_level[i];
		if (irq == simboard_pin(&r->b, BOARD_PORT_CHAR(PIN_MOTOR_DIR_PORT), bits[i]))
			r->in_level[i] = value ? 1 : 0;
		any_after |= r->in_level[i];
	}
	if (any_after && !any_before)
		r->drive_on_s = now_s(r);
	if (!any_after && any_before)
		r->drive_off_s = now_s(r);
}

/* Wheels lifted: each motor turns its wheel and encoder, nothing else moves. */
static avr_cycle_count_t wheels(avr_t *avr, avr_cycle_count_t when, void *param)
{
	run_t *r = param;
	for (int i = 0; i < 2; i++) {
		double v0 = r->motor[i].speed_mm_s;
		double v1 = motor_hbridge_step(&r->motor[i], STEP_S);
		wheel_encoder_move(&r->enc[i], 0.5 * (v0 + v1) * STEP_S, STEP_S);
	}
	return when + (avr_cycle_count_t)(STEP_S * avr->frequency);
}

static void send(run_t *r, const char *s)
{
	simboard_uart_send(&r->b, s, strlen(s));
}

static int run_for(run_t *r, double seconds)
{
	int st = simboard_run(&r->b, seconds, NULL);
	return st != cpu_Crashed && st != cpu_Done;
}

/* Boots the firmware with open space all around, the wheels lifted; with drive, sets a
 * goal far ahead and drives for a second. */
static run_t *start(int drive)
{
	run_t *r = &run;
	memset(r, 0, sizeof *r);
	r->drive_on_s = -1;
	const char *elf = harness_firmware("build/avr/robot.elf");
	if (simboard_load(&r->b, elf) != 0)
		return NULL;
	avr_t *avr = r->b.avr;
	sonar_rig_init(&r->rig, avr);
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++)
		r->rig.sensor[i].range_cm = 250.0;
	drive_rig_motors(avr, r->motor);
	drive_rig_encoders(avr, r->enc);
	static const int bits[4] = { PIN_MOTOR_L_IN1_BIT, PIN_MOTOR_L_IN2_BIT, PIN_MOTOR_R_IN1_BIT,
		                         PIN_MOTOR_R_IN2_BIT };
	for (int i = 0; i < 4; i++)
		avr_irq_register_notify(simboard_pin(&r->b, BOARD_PORT_CHAR(PIN_MOTOR_DIR_PORT), bits[i]),
		                        on_direction, r);
	avr_irq_register_notify(
			avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0' + LINK_USART_NUM), UART_IRQ_INPUT),
			on_uart_in, r);
	simboard_uart_listen(&r->b, on_line, r);
	avr_cycle_timer_register(avr, (avr_cycle_count_t)(STEP_S * avr->frequency), wheels, r);
	for (int i = 0; i < 100 && r->n == 0; i++)
		simboard_run(&r->b, 0.001, NULL);
	if (r->n == 0 || strncmp(r->lines[0], "boot ", 5) != 0)
		return NULL;
	send(r, drive ? "pose 0 0 0\ngoal 5000 0\ngo\n" : "pose 0 0 0\ngoal 5000 0\n");
	if (!run_for(r, 1.0))
		return NULL;
	return r;
}

static int driving(const run_t *r)
{
	return r->in_level[0] | r->in_level[1] | r->in_level[2] | r->in_level[3];
}

/* Sends `stop` now (behind whatever is queued), marking its '\n'. */
static void send_stop(run_t *r)
{
	r->mark_at = r->bytes_in + simboard_uart_queued(&r->b) + 5;
	r->mark_s = -1;
	send(r, "stop\n");
}

/* The bridge stopped driving within one control step of the stop's '\n', and stayed so. */
static void check_stopped(const run_t *r, const char *what)
{
	CHECK_MSG(r->mark_s > 0, "%s: the stop never reached the USART", what);
	CHECK_MSG(!driving(r), "%s: still driving", what);
	double late = r->drive_off_s - r->mark_s;
	printf("  %s: bridge off %.1f ms after the stop's line end\n", what, late * 1e3);
	CHECK_MSG(late >= 0 && late <= CONTROL_STEP_S, "%s: stopped %.1f ms after the stop", what,
	          late * 1e3);
	CHECK_MSG(r->drive_on_s < r->mark_s, "%s: driven again at %.3f s after the stop at %.3f s",
	          what, r->drive_on_s, r->mark_s);
}

/* Counts the answers from line `from`: status answers, overruns, and others (not telemetry). */
static void count_answers(const run_t *r, int from, int *status, int *overrun, int *other)
{
	*status = *overrun = *other = 0;
	for (int i = from; i < r->n; i++) {
		if (strncmp(r->lines[i], "ok status ", 10) == 0)
			(*status)++;
		else if (strcmp(r->lines[i], "err overrun") == 0)
			(*overrun)++;
		else if (strncmp(r->lines[i], "t=", 2) != 0)
			(*other)++;
	}
}

/* The last answer that is not telemetry. */
static const char *last_answer(const run_t *r)
{
	for (int i = r->n - 1; i >= 0; i--)
		if (strncmp(r->lines[i], "t=", 2) != 0)
			return r->lines[i];
	return "";
}

/* The case: 20 short commands in a burst (the receive ring overflows behind their
 * paced answers), then a lone `stop` seconds later: answered `ok stop`, and obeyed. */
TEST(test_link_stop_lone_stop_seconds_after_a_burst)
{
	run_t *r = start(1);
	CHECK(r != NULL);
	if (!r)
		return;
	CHECK(driving(r));
	int from = r->n;
	for (int i = 0; i < 20; i++)
		send(r, "status\n");
	CHECK(run_for(r, 3.0));
	int status, overrun, other;
	count_answers(r, from, &status, &overrun, &other);
	printf("  burst of 20: %d answered, %d overrun, %d other\n", status, overrun, other);
	/* The lines the receive ring held are answered; each stretch of lost input costs one
	 * overrun: no more answers than lines. */
	CHECK(status >= (UART_RX_SIZE - 1) / 7 && status < 20);
	CHECK(overrun >= 1 && status + overrun <= 20);
	CHECK_EQ(other, 0);
	CHECK(driving(r));
	send_stop(r);
	CHECK(run_for(r, 0.2));
	CHECK(strcmp(last_answer(r), "ok stop") == 0);
	check_stopped(r, "lone stop");
	/* The link is clean after it: the next command drives again. */
	send(r, "go\n");
	CHECK(run_for(r, 0.3));
	CHECK(strcmp(last_answer(r), "ok go") == 0);
	CHECK(driving(r));
}

/* 100 lines and a stop right behind them: the answers take seconds, the stop does not. */
static void burst_then_stop(const char *what, int telemetry)
{
	run_t *r = start(1);
	CHECK(r != NULL);
	if (!r)
		return;
	if (telemetry) {
		send(r, "telemetry 10\n");
		CHECK(run_for(r, 0.5));
	}
	CHECK(driving(r));
	int from = r->n;
	for (int i = 0; i < 100; i++)
		send(r, "status\n");
	send_stop(r);
	CHECK(run_for(r, 0.5));
	check_stopped(r, what);
	CHECK(run_for(r, 4.0));
	int status, overrun, other;
	count_answers(r, from, &status, &overrun, &other);
	printf("  %s: %d status answers, %d overrun, last '%s'\n", what, status, overrun,
	       last_answer(r));
	CHECK(status >= (UART_RX_SIZE - 1) / 7);
	CHECK(overrun >= 1 && status + overrun <= 100);
	CHECK_EQ(other, 1);
	CHECK(strcmp(last_answer(r), "ok stop") == 0);
	CHECK(!driving(r));
	if (telemetry) {
		int tele = 0;
		for (int i = from; i < r->n; i++)
			tele += strncmp(r->lines[i], "t=", 2) == 0;
		CHECK(tele >= 20);
	}
}

TEST(test_link_stop_behind_a_burst_of_100_lines)
{
	burst_then_stop("burst of 100", 0);
}

TEST(test_link_stop_behind_a_burst_with_telemetry_at_10hz)
{
	burst_then_stop("burst of 100, telemetry 10 Hz", 1);
}

/* A flood of random bytes (control and 8-bit ones, line ends now and then), and a stop. */
TEST(test_link_stop_after_a_flood_of_garbage)
{
	run_t *r = start(1);
	CHECK(r != NULL);
	if (!r)
		return;
	static char flood[4000];
	link_flood_fill(flood, sizeof flood, 77);
	/* At the line's byte rate, the way simboard paces it. */
	simboard_uart_send(&r->b, flood, sizeof flood);
	send(r, "\n");
	CHECK(run_for(r, 0.5));
	CHECK(driving(r));
	send_stop(r);
	CHECK(run_for(r, 1.5));
	check_stopped(r, "garbage flood");
	CHECK(strcmp(last_answer(r), "ok stop") == 0);
}

/* A `go` queued behind paced answers, then a stop: the stop has arrived by the time the go
 * is read, so the robot, standing still, never starts. */
TEST(test_link_stop_go_read_after_the_stop_arrived_stays_still)
{
	run_t *r = start(0);
	CHECK(r != NULL);
	if (!r)
		return;
	CHECK(!driving(r));
	int from = r->n;
	send(r, "status\nstatus\nstatus\ngo\nstatus\nstatus\nstatus\nstatus\n");
	send_stop(r);
	CHECK(run_for(r, 1.0));
	CHECK_MSG(r->drive_on_s < 0, "driven at %.3f s (the stop arrived at %.3f s)", r->drive_on_s,
	          r->mark_s);
	int status, overrun, other;
	count_answers(r, from, &status, &overrun, &other);
	CHECK_EQ(status, 7);
	CHECK_EQ(overrun, 0);
	CHECK_EQ(other, 2);
	int go = -1, stop = -1;
	for (int i = from; i < r->n; i++) {
		if (strcmp(r->lines[i], "ok go") == 0)
			go = i;
		if (strcmp(r->lines[i], "ok stop") == 0)
			stop = i;
	}
	CHECK(go > from && stop > go);
	if (go > 0)
		printf("  'ok go' at %.3f s, the stop's line end at %.3f s: not driven\n", r->line_t[go],
		       r->mark_s);
	CHECK(go > 0 && r->line_t[go] > r->mark_s); /* the go was indeed read after it */
}
