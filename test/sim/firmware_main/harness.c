/*
 * simavr test of the robot's main program (firmware/main.c) on the real firmware ELF, with
 * the sonar bank wired (sim/sonar_rig.h) and the command link; no motors or world: the
 * wheels stay still. What must hold:
 *  - boot: a `go` sent right after the banner does not drive, and no "ev=fault" is sent,
 *    before every sensor has given its first verdict; the first control step sees every
 *    sensor working;
 *  - a real fault at boot (the front sensors dead) is still reported, and never driven on;
 *  - answers are never dropped: a burst of commands while telemetry fills the TX ring gets
 *    every answer, in order, and the link counts no dropped line.
 *
 *   test_firmware_main BUILD/avr/robot.elf
 */
#include <stdio.h>
#include <string.h>

#include "nav.h"
#include "board.h"
#include "harness.h"
#include "simboard.h"
#include "snapshot.h"
#include "sonar_rig.h"
#include "testlib.h"

#define MAX_LINES 2000

typedef struct {
	simboard_t b;
	sonar_rig_t rig;
	char lines[MAX_LINES][SIMBOARD_UART_LINE_MAX];
	double line_t[MAX_LINES];
	int n;
	long a_snap;
	/* first time a bridge direction input went high (-1: never): a motor is driven only then (EN
	 * alone high is the brake) */
	double in_high_s;
	double first_step_s;       /* first control step seen in robot_snapshot (-1: none) */
	uint8_t first_step_faults; /* its fault mask */
	uint8_t max_state;         /* highest nav state seen while polling */
	int drove;                 /* a snapshot with a wheel command != 0 */
} run_t;

static void on_line(void *ctx, const char *line)
{
	run_t *r = ctx;
	if (r->n < MAX_LINES) {
		r->line_t[r->n] = simboard_time_s(&r->b);
		snprintf(r->lines[r->n++], SIMBOARD_UART_LINE_MAX, "%s", line);
	}
}

static void on_direction(struct avr_irq_t *irq, uint32_t value, void *param)
{
	(void)irq;
	run_t *r = param;
	if (value && r->in_high_s < 0)
		r->in_high_s = simboard_time_s(&r->b);
}

/* Every 1 ms: the firmware's snapshot (the first control step, and whether it drives). */
static avr_cycle_count_t watch_snapshot(avr_t *avr, avr_cycle_count_t when, void *param)
{
	(void)avr;
	run_t *r = param;
	long a = r->a_snap;
	uint16_t seq = harness_peek16(&r->b, a + offsetof(robot_snapshot_t, seq));
	if (seq && !(seq & 1)) {
		if (r->first_step_s < 0) {
			r->first_step_s = simboard_time_s(&r->b);
			r->first_step_faults = r->b.avr->data[a + offsetof(robot_snapshot_t, fault_mask)];
		}
		uint8_t st = r->b.avr->data[a + offsetof(robot_snapshot_t, state)];
		if (st > r->max_state && st < NAV_STATE_COUNT)
			r->max_state = st;
		if (harness_peek16(&r->b, a + offsetof(robot_snapshot_t, left_cmd_mm_s)) ||
		    harness_peek16(&r->b, a + offsetof(robot_snapshot_t, right_cmd_mm_s)))
			r->drove = 1;
	}
	return when + SIMBOARD_F_CPU / 1000;
}

/* Loads the firmware with every sensor seeing `range_cm` (the sensors of dead_mask never
 * echo), and runs it to its banner. */
static run_t *start(double range_cm, unsigned dead_mask)
{
	static run_t run;
	run_t *r = &run;
	memset(r, 0, sizeof *r);
	r->in_high_s = -1;
	r->first_step_s = -1;
	const char *elf = harness_firmware("build/avr/robot.elf");
	if (simboard_load(&r->b, elf) != 0)
		return NULL;
	r->a_snap = simboard_symbol(&r->b, "robot_snapshot");
	if (r->a_snap < 0) {
		fprintf(stderr, "test_firmware_main: no robot_snapshot in %s\n", elf);
		return NULL;
	}
	sonar_rig_init(&r->rig, r->b.avr);
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++) {
		r->rig.sensor[i].range_cm = range_cm;
		if ((dead_mask >> i) & 1u)
			hcsr04_set_mode(&r->rig.sensor[i], HCSR04_DEAD);
	}
	simboard_uart_listen(&r->b, on_line, r);
	static const int dir_bits[] = { PIN_MOTOR_L_IN1_BIT, PIN_MOTOR_L_IN2_BIT, PIN_MOTOR_R_IN1_BIT,
		                            PIN_MOTOR_R_IN2_BIT };
	for (int i = 0; i < 4; i++)
		avr_irq_register_notify(
				simboard_pin(&r->b, BOARD_PORT_CHAR(PIN_MOTOR_DIR_PORT), dir_bits[i]), on_direction,
				r);
	avr_cycle_timer_register(r->b.avr, SIMBOARD_F_CPU / 1000, watch_snapshot, r);
	for (int i = 0; i < 100 && r->n == 0; i++)
		simboard_run(&r->b, 0.001, NULL);
	return r->n ? r : NULL;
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

static int find(const run_t *r, const char *prefix)
{
	for (int i = 0; i < r->n; i++)
		if (strncmp(r->lines[i], prefix, strlen(prefix)) == 0)
			return i;
	return -1;
}

TEST(test_firmware_main_boot_waits_for_every_sensor)
{
	run_t *r = start(250.0, 0);
	CHECK(r != NULL);
	if (!r)
		return;
	CHECK(strncmp(r->lines[0], "boot reset=", 11) == 0);
	/* As robotsim and a builder's script do: the goal and go at once (straight ahead). */
	send(r, "pose 0 0 0\ngoal 500 0\ngo\n");
	CHECK(run_for(r, 1.0));
	CHECK(find(r, "ok go") >= 0);
	CHECK_MSG(find(r, "ev=") < 0, "event at boot: '%s'",
	          find(r, "ev=") >= 0 ? r->lines[find(r, "ev=")] : "");
	/* The first control step comes once the median windows are full (3 scans of 100 ms),
	 * and sees every sensor working. */
	printf("  first control step at %.3f s, fault mask %02x; first bridge input high at %.3f s\n",
	       r->first_step_s, r->first_step_faults, r->in_high_s);
	CHECK(r->first_step_s >= 0.25 && r->first_step_s <= 0.5);
	CHECK_EQ(r->first_step_faults, 0);
	/* Nothing drove before it; then the robot drives toward the free goal. */
	CHECK(r->in_high_s >= r->first_step_s);
	CHECK(r->drove);
	CHECK_EQ(r->max_state, NAV_DRIVING);
}

TEST(test_firmware_main_boot_fault_is_still_reported)
{
	/* The three front sensors are dead from the start: the front is blind (nav_config.h). */
	run_t *r = start(250.0, 0x0E);
	CHECK(r != NULL);
	if (!r)
		return;
	send(r, "pose 0 0 0\ngoal 500 0\ngo\n");
	CHECK(run_for(r, 1.0));
	int ev = find(r, "ev=fault");
	CHECK_MSG(ev >= 0, "no ev=fault with the front sensors dead");
	if (ev >= 0) {
		printf("  %.3f s: %s\n", r->line_t[ev], r->lines[ev]);
		CHECK(r->line_t[ev] <= 0.6);
	}
	CHECK_EQ(r->first_step_faults, 0x0E);
	CHECK(!r->drove);
	CHECK(r->in_high_s < 0);
}

/* Telemetry at 10 Hz (~170-byte lines) and eight `status` at once: their answers (~70 bytes
 * each) and the telemetry need ~1.1 KB on the wire, four TX rings' worth. Each command waits
 * in the RX ring until its answer fits; none is dropped. */
TEST(test_firmware_main_answers_wait_for_room_never_dropped)
{
	run_t *r = start(250.0, 0);
	CHECK(r != NULL);
	if (!r)
		return;
	send(r, "telemetry 10\n");
	CHECK(run_for(r, 0.45));
	int first = r->n;
	for (int i = 0; i < 8; i++)
		send(r, "status\n");
	send(r, "link\n");
	CHECK(run_for(r, 1.0));
	int status = 0, tele = 0, link = -1;
	for (int i = first; i < r->n; i++) {
		if (strncmp(r->lines[i], "ok status st=", 13) == 0)
			status++;
		else if (strncmp(r->lines[i], "t=", 2) == 0)
			tele++;
		else if (strncmp(r->lines[i], "ok link ", 8) == 0)
			link = i;
		else
			CHECK_MSG(0, "unexpected line %d: '%s'", i, r->lines[i]);
	}
	printf("  %d status answers, %d telemetry lines; %s\n", status, tele,
	       link >= 0 ? r->lines[link] : "no link answer");
	CHECK_EQ(status, 8);
	CHECK(tele >= 8);
	CHECK(link >= 0);
	if (link >= 0)
		CHECK(strncmp(r->lines[link], "ok link txdrop=0 rxlost=0 ", 26) == 0);
}
