/*
 * simavr test of the infrared rangers in the robot's firmware (firmware/main.c, src/ir,
 * src/fusion) on the real ELF: the sonar bank (sim/sonar_rig.h) and the rangers
 * (sim/ir_rig.h) wired to fixed ranges, the command link; no motors or world: the robot
 * stands still, its perception runs all the same. What must hold:
 *  - the snapshot shows the rangers' ranges and the sonar's own, and the picture the
 *    navigation uses (the firmware's nav input, read from its RAM) is exactly their fusion
 *    as robotsim recomputes it for the CSV, at every control step;
 *  - the fusion's cases in the firmware: a wall the sonar misses, glass the infrared misses,
 *    a dead sonar with a ranger in its cone (partial);
 *  - without rangers (robotsim --ir off) the robot is a sonar-only one: no fault, no
 *    infrared line, its picture the sonar's own;
 *  - an unplugged ranger is reported (snapshot, telemetry) and changes nothing else;
 *  - telemetry's second line matches the snapshot.
 *
 *   test_ir_firmware BUILD/avr/robot.elf
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fusion.h"
#include "ir_rig.h"
#include "nav.h"
#include "harness.h"
#include "simboard.h"
#include "snapshot.h"
#include "sonar_config.h"
#include "sonar_rig.h"
#include "testlib.h"

#define MAX_LINES 400

typedef struct {
	simboard_t b;
	sonar_rig_t sonar;
	ir_rig_t ir;
	int wired;
	double sonar_cm[ROBOT_SONAR_COUNT], ir_cm[IR_COUNT];
	long a_snap, a_nav_in;
	uint16_t last_seq;
	unsigned steps, mismatches;
	robot_snapshot_t snap; /* the last complete step */
	nav_sonar_t nav_in;    /* the firmware's nav input at that step */
	char lines[MAX_LINES][SIMBOARD_UART_LINE_MAX];
	int n;
} run_t;

static double sonar_range(void *ctx, const struct hcsr04 *part)
{
	return ((run_t *)ctx)->sonar_cm[part->index];
}

static double ir_range(void *ctx, const gp2y0a21_t *part)
{
	return ((run_t *)ctx)->ir_cm[part->index];
}

static void on_line(void *ctx, const char *line)
{
	run_t *r = ctx;
	if (r->n < MAX_LINES)
		snprintf(r->lines[r->n++], SIMBOARD_UART_LINE_MAX, "%s", line);
}

static uint32_t peek(run_t *r, long a, int n)
{
	return simboard_peek(&r->b, a, n);
}

/* Every 1 ms: a new control step? Then its snapshot and the nav input, and the check that
 * the input is the fusion of what the snapshot shows. */
static avr_cycle_count_t watch(avr_t *avr, avr_cycle_count_t when, void *param)
{
	run_t *r = param;
	long a = r->a_snap;
	uint16_t seq = (uint16_t)peek(r, a + offsetof(robot_snapshot_t, seq), 2);
	if (seq && !(seq & 1) && seq != r->last_seq) {
		r->last_seq = seq;
		robot_snapshot_t *s = &r->snap;
		for (int i = 0; i < ROBOT_SONAR_COUNT; i++)
			s->sonar_cm[i] = (uint16_t)peek(r, a + offsetof(robot_snapshot_t, sonar_cm) + 2 * i, 2);
		s->fault_mask = (uint8_t)peek(r, a + offsetof(robot_snapshot_t, fault_mask), 1);
		for (int k = 0; k < SNAPSHOT_IRS; k++)
			s->ir_cm[k] = (uint8_t)peek(r, a + offsetof(robot_snapshot_t, ir_cm) + k, 1);
		s->ir_flags = (uint8_t)peek(r, a + offsetof(robot_snapshot_t, ir_flags), 1);
		long n = r->a_nav_in;
		for (int i = 0; i < ROBOT_SONAR_COUNT; i++)
			r->nav_in.range_cm[i] =
					(uint16_t)peek(r, n + offsetof(nav_sonar_t, range_cm) + 2 * i, 2);
		r->nav_in.fault_mask = (uint8_t)peek(r, n + offsetof(nav_sonar_t, fault_mask), 1);
		r->nav_in.partial_mask = (uint8_t)peek(r, n + offsetof(nav_sonar_t, partial_mask), 1);
		/* robotsim's recomputation (its CSV's fused columns), with what the firmware hands
		 * the navigation for a lost echo: no range (NAV_RANGE_NONE), where the snapshot
		 * keeps the sonar's own reading (the range it listened to). */
		robot_snapshot_t heard = *s;
		for (int i = 0; i < ROBOT_SONAR_COUNT; i++)
			if (r->sonar_cm[i] < 0 && heard.sonar_cm[i] >= SONAR_MAX_CM)
				heard.sonar_cm[i] = NAV_RANGE_NONE;
		nav_sonar_t p;
		ir_rig_fused(&heard, &p);
		if (memcmp(p.range_cm, r->nav_in.range_cm, sizeof p.range_cm) != 0 ||
		    p.fault_mask != r->nav_in.fault_mask || p.partial_mask != r->nav_in.partial_mask)
			r->mismatches++;
		r->steps++;
	}
	return when + avr->frequency / 1000;
}

static int run_open(run_t *r, int wired)
{
	memset(r, 0, sizeof *r);
	const char *elf = harness_firmware("build/avr/robot.elf");
	if (simboard_load(&r->b, elf) != 0)
		return -1;
	r->a_snap = simboard_symbol(&r->b, "robot_snapshot");
	r->a_nav_in = simboard_symbol(&r->b, "sonar");
	if (r->a_snap < 0 || r->a_nav_in < 0 || simboard_symbol(&r->b, "ir_rangers") < 0) {
		fprintf(stderr, "test_ir_firmware: %s lacks robot_snapshot, sonar or ir_rangers\n", elf);
		return -1;
	}
	sonar_rig_init(&r->sonar, r->b.avr);
	sonar_rig_set_range_fn(&r->sonar, sonar_range, r);
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++)
		r->sonar_cm[i] = HCSR04_NO_TARGET;
	for (int k = 0; k < IR_COUNT; k++)
		r->ir_cm[k] = GP2Y0A21_NO_TARGET;
	r->wired = wired;
	if (wired) {
		ir_rig_init(&r->ir, r->b.avr, 5);
		ir_rig_set_range_fn(&r->ir, ir_range, r);
	}
	simboard_uart_listen(&r->b, on_line, r);
	avr_cycle_timer_register(r->b.avr, r->b.avr->frequency / 1000, watch, r);
	return 0;
}

static void run_for(run_t *r, double s)
{
	simboard_run(&r->b, s, NULL);
}

static const int8_t B[ROBOT_SONAR_COUNT] = ROBOT_SONAR_BEARINGS_DEG;

/* The first cone ranger k feeds (every ranger feeds one at least: test_fusion). */
static int cone_of(int k)
{
	return __builtin_ctz(fusion_ir_cones(B, (uint8_t)k));
}

TEST(test_ir_firmware_fuses_what_each_kind_sees)
{
	static run_t r;
	CHECK_EQ(run_open(&r, 1), 0);
	int k = IR_COUNT / 2, c = cone_of(k);
	/* Ranger k sees a wall at 40 cm its cone's sonar misses (a smooth wall met at a grazing
	 * angle); the others see nothing; sonar 0 hears glass at 35 cm that no ranger sees. */
	r.ir_cm[k] = 40;
	r.sonar_cm[0] = 35;
	run_for(&r, 2.0);
	CHECK(r.steps > 40); /* 2 s of control steps, 25 a second */
	CHECK_EQ(r.mismatches, 0);
	CHECK_EQ(r.snap.ir_flags >> SNAPSHOT_IR_VERDICT_SHIFT, IR_BANK_PRESENT);
	CHECK_EQ(r.snap.ir_flags & 7, 0);
	CHECK_NEAR(r.snap.ir_cm[k], 40, 2);
	CHECK_EQ(r.snap.sonar_cm[c], NAV_RANGE_NONE); /* the sonar's own: no echo, no range */
	CHECK_NEAR(r.nav_in.range_cm[c], 40, 2);      /* what the navigation sees */
	CHECK_NEAR(r.nav_in.range_cm[0], 35, 1);      /* the glass: the sonar's */
	if (c != 0)
		CHECK_NEAR(r.snap.sonar_cm[0], 35, 1);
	/* The centre sonar dies: its cone is unknown, the ranger's return still an obstacle. */
	hcsr04_set_mode(&r.sonar.sensor[c], HCSR04_DEAD);
	run_for(&r, 1.0);
	CHECK(r.nav_in.fault_mask & (1u << c));
	CHECK(r.nav_in.partial_mask & (1u << c));
	CHECK_NEAR(r.nav_in.range_cm[c], 40, 2);
	/* The ranger sees nothing any more: the cone is unknown, nothing kept. */
	r.ir_cm[k] = GP2Y0A21_NO_TARGET;
	run_for(&r, 0.3);
	CHECK(!(r.nav_in.partial_mask & (1u << c)));
	CHECK_EQ(r.snap.ir_cm[k], IR_CM_FAR);
	CHECK_EQ(r.mismatches, 0);
	simboard_free(&r.b);
}

TEST(test_ir_firmware_without_rangers_is_sonar_only)
{
	static run_t r;
	CHECK_EQ(run_open(&r, 0), 0);
	r.sonar_cm[2] = 50;
	run_for(&r, 0.2); /* the banner: the link listens */
	simboard_uart_send(&r.b, "telemetry 10\n", 13);
	run_for(&r, 2.8);
	CHECK(r.steps > 55); /* 2.8 s of them */
	CHECK_EQ(r.mismatches, 0);
	CHECK_EQ(r.snap.ir_flags >> SNAPSHOT_IR_VERDICT_SHIFT, IR_BANK_ABSENT);
	CHECK_EQ(r.snap.ir_flags & 7, 0);
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++) /* the sonar's own; a lost echo is no range */
		CHECK_EQ(r.nav_in.range_cm[i], r.sonar_cm[i] < 0 ? NAV_RANGE_NONE : r.snap.sonar_cm[i]);
	CHECK_EQ(r.nav_in.partial_mask, 0);
	CHECK_EQ(r.nav_in.fault_mask, 0);
	int telemetry = 0, ir_lines = 0, faults = 0;
	for (int i = 0; i < r.n; i++) {
		telemetry += strncmp(r.lines[i], "t=", 2) == 0;
		ir_lines += strncmp(r.lines[i], "ir=", 3) == 0;
		faults += strstr(r.lines[i], "ev=fault") != NULL;
	}
	CHECK(telemetry >= 25);
	CHECK_EQ(ir_lines, 0);
	CHECK_EQ(faults, 0);
	simboard_free(&r.b);
}

TEST(test_ir_firmware_unplugged_ranger_and_telemetry)
{
	static run_t r;
	CHECK_EQ(run_open(&r, 1), 0);
	for (int k = 0; k < IR_COUNT; k++)
		r.ir_cm[k] = 20 + 15 * k;
	run_for(&r, 0.2);
	simboard_uart_send(&r.b, "telemetry 10\n", 13);
	run_for(&r, 1.3);
	gp2y0a21_set_mode(&r.ir.part[0], GP2Y0A21_UNPLUGGED);
	run_for(&r, 0.5);
	CHECK_EQ(r.snap.ir_flags & 7, 1);
	CHECK_EQ(r.snap.ir_cm[0], IR_CM_UNUSABLE);
	CHECK_EQ(r.mismatches, 0);
	/* The last frame's second line: the snapshot's values. */
	const char *last = NULL;
	for (int i = 0; i < r.n; i++)
		if (strncmp(r.lines[i], "ir=", 3) == 0)
			last = r.lines[i];
	CHECK(last != NULL);
	if (last) {
		char want[64];
		int o = snprintf(want, sizeof want, "ir=x");
		for (int k = 1; k < IR_COUNT; k++)
			o += snprintf(want + o, sizeof want - (size_t)o, ",%u", r.snap.ir_cm[k]);
		CHECK_MSG(strncmp(last, want, strlen(want)) == 0 && strstr(last, " r=-,"),
		          "'%s' (want '%s ...')", last, want);
	}
	int faults = 0;
	for (int i = 0; i < r.n; i++)
		faults += strstr(r.lines[i], "ev=fault") != NULL;
	CHECK_EQ(faults, 0); /* a ranger's fault is no stop */
	simboard_free(&r.b);
}
