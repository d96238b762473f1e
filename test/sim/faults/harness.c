/*
 * Fault tests (issue 7): the real firmware in robotsim with broken sensors, a noisy link and
 * a watchdog reset. What must hold: no collision ever; the robot reaches the goal where the
 * fault leaves it enough to see with; it stops and says so where it does not. Each runs in
 * the `ideal` and the `real` profile (known limits in `real`: robotsim_run.c).
 *
 *   test_faults BUILD/avr/robot.elf      (robotsim is found beside it: BUILD/sim/robotsim)
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "robotsim_run.h"
#include "testlib.h"

#define TMP "build/test-faults"

static void no_collision(const robotsim_result_t *r, const char *what)
{
	/* 0 reached, 2 timeout, 5 stopped safely on a fault (robotsim ends such a run early). */
	CHECK_MSG(robotsim_ran(r), "%s: robotsim failed, exit %d", what, r->exit_code);
	ROBOTSIM_EXPECT(r->exit_code == 0 || r->exit_code == 2 || r->exit_code == 5, "%s: exit %d (%s)",
	                what, r->exit_code, r->summary);
	ROBOTSIM_EXPECT(strcmp(r->result, "collision") != 0 && r->min_clearance_cm >= 0.0,
	                "%s: collision (%s)", what, r->summary);
}

static void reached(const robotsim_result_t *r, const char *what)
{
	CHECK_MSG(robotsim_ran(r), "%s: robotsim failed, exit %d", what, r->exit_code);
	ROBOTSIM_EXPECT(r->exit_code == 0 && strcmp(r->result, "reached") == 0, "%s: %s", what,
	                r->summary);
	ROBOTSIM_EXPECT(r->min_clearance_cm >= 0.0, "%s: collision (%s)", what, r->summary);
}

static void write_file(const char *path, const char *text)
{
	robotsim_write_file(path, text);
}

static const char *slurp(const char *path)
{
	return robotsim_slurp(path);
}

static int count(const char *hay, const char *needle)
{
	return robotsim_count(hay, needle);
}

/* The true speed (cm/s) over [t0, t1] from robotsim's CSV (t_s, x_cm, y_cm first). */
static double true_speed(const char *csv_path, double t0, double t1)
{
	FILE *f = fopen(csv_path, "r");
	if (!f)
		return NAN;
	char line[1024];
	double ta = NAN, xa = 0, ya = 0, tb = NAN, xb = 0, yb = 0;
	if (!fgets(line, sizeof line, f)) { /* header */
		fclose(f);
		return NAN;
	}
	while (fgets(line, sizeof line, f)) {
		double t, x, y;
		if (sscanf(line, "%lf,%lf,%lf", &t, &x, &y) != 3)
			continue;
		if (t >= t0 && isnan(ta)) {
			ta = t;
			xa = x;
			ya = y;
		}
		if (t <= t1) {
			tb = t;
			xb = x;
			yb = y;
		}
	}
	fclose(f);
	if (isnan(ta) || isnan(tb) || tb <= ta)
		return NAN;
	return hypot(xb - xa, yb - ya) / (tb - ta);
}

static void test_fault_one_side_sensor_dead_still_reaches_body(void)
{
	static const char *const worlds[] = { "worlds/open_field.world", "worlds/dead_ahead.world",
		                                  "worlds/offset.world" };
	static const char *const dead[] = { "--dead 0", "--dead 4", "--dead 1", "--dead 3" };
	for (size_t w = 0; w < sizeof worlds / sizeof worlds[0]; w++)
		for (size_t d = 0; d < sizeof dead / sizeof dead[0]; d++) {
			robotsim_result_t r;
			char opts[64];
			/* 90 s: with a sensor dead the robot creeps (NAV_V_FAULT_MM_S) and looks round. */
			snprintf(opts, sizeof opts, "%s --timeout 90", dead[d]);
			CHECK(robotsim_run(worlds[w], opts, &r) == 0);
			reached(&r, worlds[w]);
		}
}

TEST(test_fault_one_side_sensor_dead_still_reaches)
{
	robotsim_in_profiles("test_fault_one_side_sensor_dead_still_reaches",
	                     test_fault_one_side_sensor_dead_still_reaches_body);
}

static void test_fault_front_sensor_stuck_no_collision_and_reported_body(void)
{
	write_file(TMP "/telemetry.txt", "telemetry 5\n");
	static const char *const worlds[] = { "worlds/dead_ahead.world", "worlds/staggered.world" };
	for (size_t w = 0; w < 2; w++) {
		robotsim_result_t r;
		CHECK(robotsim_run(worlds[w],
		                   "--stuck 2 --timeout 60 --uart " TMP "/telemetry.txt --uart-log " TMP
		                   "/stuck.log",
		                   &r) == 0);
		no_collision(&r, worlds[w]);
		/* Telemetry names the stuck sensor: its bit (0x04) in the faulty mask f=. */
		const char *log = slurp(TMP "/stuck.log");
		int flagged = 0;
		for (const char *p = log; (p = strstr(p, " f=")); p += 3)
			if (strtol(p + 3, NULL, 16) & 0x04)
				flagged++;
		ROBOTSIM_EXPECT(flagged > 0, "%s: no telemetry line flags sensor 2", worlds[w]);
	}
}

TEST(test_fault_front_sensor_stuck_no_collision_and_reported)
{
	robotsim_in_profiles("test_fault_front_sensor_stuck_no_collision_and_reported",
	                     test_fault_front_sensor_stuck_no_collision_and_reported_body);
}

static void test_fault_all_sensors_dead_stops_within_200ms_body(void)
{
	robotsim_result_t r;
	CHECK(robotsim_run("worlds/open_field.world",
	                   "--dead 0,1,2,3,4 --fail-at 4 --timeout 6 --csv " TMP
	                   "/alldead.csv --uart-log " TMP "/alldead.log",
	                   &r) == 0);
	no_collision(&r, "all dead");
	double before = true_speed(TMP "/alldead.csv", 3.0, 4.0);
	double after = true_speed(TMP "/alldead.csv", 4.2, 6.0);
	printf("  speed before the failure %.1f cm/s, from 200 ms after it %.2f cm/s\n", before, after);
	ROBOTSIM_EXPECT(before > 5.0, "the robot was not driving before the failure (%.1f cm/s)",
	                before);
	ROBOTSIM_EXPECT(after < 0.5, "still moving 200 ms after every sensor died (%.2f cm/s)", after);
	const char *log = slurp(TMP "/alldead.log");
	const char *fail = strstr(log, "sensors failed");
	ROBOTSIM_EXPECT(fail && strstr(fail, "ev=fault"), "no ev=fault on the link after the failure");
}

TEST(test_fault_all_sensors_dead_stops_within_200ms)
{
	robotsim_in_profiles("test_fault_all_sensors_dead_stops_within_200ms",
	                     test_fault_all_sensors_dead_stops_within_200ms_body);
}

static void test_fault_dropouts_10pct_never_collide_body(void)
{
	static const char *const worlds[] = { "open_field", "dead_ahead",     "offset",  "staggered",
		                                  "wall_door",  "corridor_posts", "clutter", "goal_behind",
		                                  "demo",       "u_trap" };
	for (size_t w = 0; w < sizeof worlds / sizeof worlds[0]; w++) {
		char path[128];
		snprintf(path, sizeof path, "worlds/%s.world", worlds[w]);
		robotsim_result_t r;
		CHECK(robotsim_run(path, "--dropout 0.1 --noise 1 --seed 3 --timeout 90", &r) == 0);
		no_collision(&r, worlds[w]);
	}
}

TEST(test_fault_dropouts_10pct_never_collide)
{
	robotsim_in_profiles("test_fault_dropouts_10pct_never_collide",
	                     test_fault_dropouts_10pct_never_collide_body);
}

static void test_fault_garbage_on_link_during_run_body(void)
{
	/* Timed lines (@seconds): garbage bytes, an over-long line, out-of-range and malformed
	 * commands while the robot drives. Each must get an err and change nothing. */
	write_file(TMP "/garbage.txt",
	           "@2 \x01\x02\x7f\xfe\xff\n"
	           "@2.5 xyzzy plugh\n"
	           "@3 goal 12 abc\n"
	           "@3.5 set vmax 999\n"
	           "@4 pose 1e9 0 0\n"
	           "@4.5 aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa\n"
	           "@5 goal 1 2 3 4\n"
	           "@5.5 telemetry 99999999999999999999\n");
	robotsim_result_t r;
	CHECK(robotsim_run("worlds/staggered.world",
	                   "--uart " TMP "/garbage.txt --uart-log " TMP "/garbage.log", &r) == 0);
	reached(&r, "garbage on the link");
	int errs = count(slurp(TMP "/garbage.log"), " err ");
	printf("  %d err answers to 8 bad lines\n", errs);
	ROBOTSIM_EXPECT(errs == 8, "%d err answers to 8 bad lines", errs);
}

TEST(test_fault_garbage_on_link_during_run)
{
	robotsim_in_profiles("test_fault_garbage_on_link_during_run",
	                     test_fault_garbage_on_link_during_run_body);
}

static void test_fault_watchdog_reset_mid_run_ends_safely_body(void)
{
	write_file(TMP "/stall.txt", "@3 selftest watchdog\n");
	robotsim_result_t r;
	CHECK(robotsim_run("worlds/open_field.world",
	                   "--uart " TMP "/stall.txt --timeout 8 --csv " TMP
	                   "/stall.csv --uart-log " TMP "/stall.log",
	                   &r) == 0);
	no_collision(&r, "watchdog reset");
	const char *log = slurp(TMP "/stall.log");
	ROBOTSIM_EXPECT(strstr(log, "boot reset=watchdog") != NULL,
	                "no watchdog reset reported on the link");
	/* The stall and the reset leave the bridge off (coast): the robot rolls out within a
	 * second or so (coast time constant 0.4 s), then stays put, as a real one would. */
	double before = true_speed(TMP "/stall.csv", 2.0, 3.0);
	double after = true_speed(TMP "/stall.csv", 5.0, 8.0);
	printf("  speed before the stall %.1f cm/s, from 2 s after it %.2f cm/s\n", before, after);
	ROBOTSIM_EXPECT(before > 5.0, "not driving before the stall (%.1f cm/s)", before);
	ROBOTSIM_EXPECT(after < 0.5, "moving after the watchdog reset (%.2f cm/s)", after);
}

TEST(test_fault_watchdog_reset_mid_run_ends_safely)
{
	robotsim_in_profiles("test_fault_watchdog_reset_mid_run_ends_safely",
	                     test_fault_watchdog_reset_mid_run_ends_safely_body);
}

/* A sample of the fault matrix (tools/fault-matrix.sh, more of it in make bench): each of
 * its cells (every sensor dead or stuck from boot and mid-run, every pair dead, the three
 * front ones dead, dropouts, noise, both) on one scenario world, the cells taking turns
 * through worlds/, 60 s each, robot 1 calibrated. No run may collide (a mover running into
 * the stopped robot, result=hit_while_stopped, is the mover's doing); each ends reached,
 * stopped safely, timed out or with the goal proved unreachable where the world has no
 * path (never where it has one). */
static void fault_matrix_sample(const char *profile)
{
	char build[512], cmd[2600];
	snprintf(build, sizeof build, "%s", robotsim_build_dir());
	/* The robot as the other closed-loop tests drive it: robot 1, calibrated (make calibrate). */
	char image[600];
	snprintf(image, sizeof image, "%s/calib/robot-1-%s.eep", build, profile);
	FILE *img = fopen(image, "rb");
	CHECK_MSG(img != NULL, "no calibrated robot %s (make calibrate PROFILE=%s builds it)", image,
	          profile);
	if (!img)
		return;
	fclose(img);
	snprintf(cmd, sizeof cmd,
	         "FAULT_OUT=%s/test-faults/matrix FAULT_WORLDS_PER_CELL=1 FAULT_TIMEOUT_S=60 "
	         "FAULT_EEPROM=%s tools/fault-matrix.sh %s %s %s 0 2>&1",
	         build, image, build, robotsim_firmware(), profile);
	FILE *p = popen(cmd, "r");
	CHECK_MSG(p != NULL, "cannot run %s", cmd);
	if (!p)
		return;
	char line[256];
	int runs = -1, collisions = -1, cells = 0;
	while (fgets(line, sizeof line, p)) {
		line[strcspn(line, "\n")] = '\0';
		char cell[64];
		int v;
		if (sscanf(line, "faults_%*[a-z]_%63[a-z0-9_]=%d", cell, &v) != 2)
			continue;
		size_t len = strlen(cell);
		if (strcmp(cell, "runs") == 0)
			runs = v;
		else if (strcmp(cell, "collisions") == 0)
			collisions = v;
		else if (len > 5 && strcmp(cell + len - 5, "_runs") == 0)
			cells++;
		else if (len > 6 && strcmp(cell + len - 6, "_other") == 0)
			ROBOTSIM_EXPECT(v == 0, "%s: %d runs did not end reached, stopped or timed out", cell,
			                v);
		else if (len > 18 && strcmp(cell + len - 18, "_false_unreachable") == 0)
			ROBOTSIM_EXPECT(v == 0, "%s: %d runs proved a goal with a path unreachable", cell, v);
	}
	int status = pclose(p);
	CHECK_MSG(status == 0, "tools/fault-matrix.sh failed (exit status %d)", status);
	printf("  %s: %d cells, %d runs, %d collisions\n", profile, cells, runs, collisions);
	CHECK_MSG(cells >= 38 && runs == cells, "%s: %d cells, %d runs: the matrix did not run whole",
	          profile, cells, runs);
	/* The collided runs, named, from the matrix's run list. */
	snprintf(cmd, sizeof cmd, "%s/test-faults/matrix/%s.txt", build, profile);
	FILE *f = fopen(cmd, "r");
	while (f && fgets(line, sizeof line, f)) {
		line[strcspn(line, "\n")] = '\0';
		/* result=hit_while_stopped (a mover ran into the stopped robot) is not a collision. */
		ROBOTSIM_EXPECT(!strstr(line, "result=collision"), "%s", line);
	}
	if (f)
		fclose(f);
	ROBOTSIM_EXPECT(collisions == 0, "%s: %d collisions in the fault matrix's sample", profile,
	                collisions);
}

TEST(test_fault_matrix_sample_never_collides)
{
	static const char *const profiles[] = { "real", "harsh" };
	for (size_t i = 0; i < 2; i++) {
		if (!robotsim_begin("test_fault_matrix_sample_never_collides", profiles[i]))
			continue;
		fault_matrix_sample(profiles[i]);
		robotsim_end();
	}
}
