/*
 * Tests of the calibrated robots that make builds with build/sim/calibrate (make
 * calibrate; BUILD/calib/robot-SEED-real.eep), for robot seeds 1 and 2, with the real
 * firmware in robotsim. The tool never reads the simulator's truth but through the notes
 * under `ok status`; this test reads --robot-info and compares:
 *
 *  - the image holds the settings (the firmware boots on them, settings=eeprom);
 *  - the wheels' diameter ratio moved to the true one, within what the square can resolve:
 *    a residual beta of at most E_max / 2L bends a leg by b E_max / 2L^2 of ratio (0.14 %
 *    at E_max 1.7 cm), plus 0.1 % for the two wheels' unequal slip;
 *  - the mean diameter lies between the true mean and 1 % under it: the body never goes
 *    farther than the rims, and a 2 m run with its start and stop slips less than 1 %
 *    (test_drive: hard starts peak at a slip ratio of a few %, cruising under 1 %);
 *  - the track is at least the true 150 mm (slip in a turn only ever makes the body turn
 *    less than the wheels say) and at most 5 % more (test_drive: turns in place slip 1-3 %
 *    at any rate; the firmware's turns start and stop, which slips more);
 *  - UMBmark's E_max, measured here anew (one square each way, robot out of the box
 *    against the calibrated one), shrinks at least ten times: Borenstein and Feng report
 *    "at least one order of magnitude" on their robots;
 *  - turns, measured anew (four 1 s spins in place and four 45° driven arcs at 60°/s each
 *    way): with the calibrated `spin` the odometry's turn is within 0.2 % of the true one
 *    and at least twice closer than with `spin 0`; with the calibrated `arc` within 0.3 %
 *    and at least 0.2 % closer than with `arc 0` (a count is 0.22° of heading, and an arc's
 *    end varies by some tenths of a degree from run to run).
 *
 *   test_calibrate BUILD/avr/robot.elf     (robotsim and the images are found beside it)
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "calib/umbmark.h"
#include "robotsim_run.h"
#include "testlib.h"

#define TMP           "build/test-calibrate"
#define SIDE_CM       100.0
#define TRUE_TRACK_MM 150.0 /* the simulator's track: robot.h's ROBOT_TRACK_MM */

static char image_dir[600];

static void write_text(const char *path, const char *text)
{
	CHECK(robotsim_write_file(path, text) == 0);
}

/* A copy of an image (or an erased EEPROM for NULL) that a run may write back into. */
static void copy_image(const char *from, const char *to)
{
	char cmd[1400];
	if (from)
		snprintf(cmd, sizeof cmd, "cp '%s' '%s'", from, to);
	else
		snprintf(cmd, sizeof cmd, "rm -f '%s'", to);
	CHECK(system(cmd) == 0);
}

/* The robot's true wheels from --robot-info. */
static int truth(int seed, double wheel[2])
{
	char opt[64];
	snprintf(opt, sizeof opt, "--robot-info --robot-seed %d --timeout 0.001", seed);
	robotsim_result_t r;
	robotsim_run(TMP "/floor.world", opt, &r);
	const char *l = strstr(r.messages, "left_wheel_mm="),
			   *rr = strstr(r.messages, "right_wheel_mm=");
	if (!l || !rr)
		return -1;
	wheel[0] = atof(l + strlen("left_wheel_mm="));
	wheel[1] = atof(rr + strlen("right_wheel_mm="));
	return 0;
}

/* Runs a script on robot seed with EEPROM eeprom; the link log is read into a static
 * buffer (robotsim_slurp) and returned. */
static const char *run_script(int seed, const char *eeprom, const char *name, const char *script,
                              double limit_s)
{
	char path[256], log[256], opt[900];
	snprintf(path, sizeof path, TMP "/%s-%d.txt", name, seed);
	snprintf(log, sizeof log, TMP "/%s-%d.log", name, seed);
	write_text(path, script);
	snprintf(opt, sizeof opt,
	         "--robot-seed %d --eeprom %s --uart-end --timeout %.0f --uart %s --uart-log %s", seed,
	         eeprom, limit_s, path, log);
	robotsim_result_t r;
	robotsim_run(TMP "/floor.world", opt, &r);
	CHECK_MSG(r.exit_code == 130, "%s, robot %d: robotsim exit %d (%s)", name, seed, r.exit_code,
	          r.summary);
	return robotsim_slurp(log);
}

/* A setting's value from "ok get NAME=VALUE" in log. */
static double got(const char *log, const char *name)
{
	char pat[64];
	snprintf(pat, sizeof pat, " ok get %s=", name);
	const char *p = strstr(log, pat);
	return p ? atof(p + strlen(pat)) : NAN;
}

/* The poses (odometry, truth) at the k-th `ok status` of log. */
static int rest(const char *log, int k, umb_pose_t *odo, umb_pose_t *tru)
{
	const char *p = log;
	for (int i = 0; p && i <= k; i++)
		if ((p = strstr(p, " ok status ")) != NULL && i < k)
			p++;
	if (!p)
		return -1;
	const char *x = strstr(p, " x="), *note = strstr(p, "# robotsim: true pose ");
	if (!x || !note ||
	    sscanf(x, " x=%lf y=%lf h=%lf", &odo->x_cm, &odo->y_cm, &odo->heading_deg) != 3 ||
	    sscanf(note, "# robotsim: true pose x=%lf y=%lf h=%lf", &tru->x_cm, &tru->y_cm,
	           &tru->heading_deg) != 3)
		return -1;
	return 0;
}

/* One square counter-clockwise then one clockwise (the corners sent on ev=reached), and
 * UMBmark's E_max of the two return errors; -1 when the runs did not come to their end. */
static double emax_of(int seed, const char *eeprom, const char *name)
{
	char script[4096];
	size_t n = (size_t)snprintf(script, sizeof script, "stop\n@+1 status\n@when \"ok status\"\n");
	for (int dir = 1; dir >= -1; dir -= 2) {
		const double c[4][2] = {
			{ SIDE_CM, 0 }, { SIDE_CM, dir * SIDE_CM }, { 0, dir * SIDE_CM }, { 0, 0 }
		};
		n += (size_t)snprintf(script + n, sizeof script - n, "@+0 pose 0 0 0\n");
		for (int i = 0; i < 4; i++)
			n += (size_t)snprintf(script + n, sizeof script - n, "%s goal %.0f %.0f 1\n@+0 go\n",
			                      i ? "@when ev=reached" : "@+0", c[i][0], c[i][1]);
		n += (size_t)snprintf(script + n, sizeof script - n,
		                      "@when ev=reached\n@+1 status\n@when \"ok status\"\n");
	}
	const char *log = run_script(seed, eeprom, name, script, 200.0);
	umb_pose_t o[3], t[3];
	for (int k = 0; k < 3; k++)
		if (rest(log, k, &o[k], &t[k]) != 0)
			return -1.0;
	umb_error_t ccw = umb_return_error(t[0], t[1], o[1]), cw = umb_return_error(t[1], t[2], o[2]);
	printf("  robot %d, %s: ccw (%.2f, %.2f) cm, cw (%.2f, %.2f) cm\n", seed, name, ccw.x_cm,
	       ccw.y_cm, cw.x_cm, cw.y_cm);
	return umb_emax(cw, ccw);
}

#define TURNS 8 /* of each kind, half each way */

/* TURNS turns of a kind, alternating the way: spins (a goal behind, `stop` after 1 s) or arcs (a goal
 * 80 cm ahead and to the side at `wmax 60`), with `set NAME 0` first when zero is set. How much farther
 * the robot truly turned than its odometry says, % of the odometry's turn; NAN when the
 * runs did not come to their end. */
static double turn_error_pct(int seed, const char *eeprom, const char *name, int arcs, int zero)
{
	char script[4096];
	size_t n = (size_t)snprintf(script, sizeof script, "stop\n");
	if (zero)
		n += (size_t)snprintf(script + n, sizeof script - n, "@+0 set %s 0\n@when \"ok set\"\n",
		                      arcs ? "arc" : "spin");
	if (arcs) /* the tool's arcs: the turn rate held to 60°/s, a steady curve */
		n += (size_t)snprintf(script + n, sizeof script - n, "@+0 set wmax 60\n@when \"ok set\"\n");
	n += (size_t)snprintf(script + n, sizeof script - n, "@+1 status\n@when \"ok status\"\n");
	for (int k = 0; k < TURNS; k++) {
		int side = k % 2 ? -1 : 1;
		if (arcs)
			n += (size_t)snprintf(script + n, sizeof script - n,
			                      "@+0 pose 0 0 0\n@+0 goal 80 %d 1\n@+0 go\n@when ev=reached\n",
			                      80 * side);
		else
			n += (size_t)snprintf(script + n, sizeof script - n,
			                      "@+0 pose 0 0 0\n@+0 goal -100 %d 1\n@+0 go\n@+1 stop\n", side);
		n += (size_t)snprintf(script + n, sizeof script - n, "@+1 status\n@when \"ok status\"\n");
	}
	const char *log = run_script(seed, eeprom, name, script, 150.0);
	double odo_sum = 0.0, extra = 0.0;
	umb_pose_t o0, t0;
	if (rest(log, 0, &o0, &t0) != 0)
		return NAN;
	for (int k = 1; k <= TURNS; k++) {
		umb_pose_t o, t;
		if (rest(log, k, &o, &t) != 0)
			return NAN;
		double truth = remainder(t.heading_deg - t0.heading_deg, 360.0);
		odo_sum += fabs(o.heading_deg);
		extra += o.heading_deg > 0 ? truth - o.heading_deg : o.heading_deg - truth;
		t0 = t;
	}
	double pct = 100.0 * extra / odo_sum;
	printf("  robot %d, %s: %.0f deg turned by odometry, truly %+.2f %% more\n", seed, name,
	       odo_sum, pct);
	return pct;
}

static void check_robot(int seed)
{
	/* BUILD/avr/robot.elf -> BUILD/calib/; robotsim sends the floor's far goal and go
	 * after boot, and each script's first line stops the robot before it moves. */
	const char *elf = robotsim_firmware(), *slash = strrchr(elf, '/');
	snprintf(image_dir, sizeof image_dir, "%.*s/../calib/", slash ? (int)(slash - elf) : 1,
	         slash ? elf : ".");
	write_text(TMP "/floor.world", "# an empty floor\nstart 0 0 0\ngoal 0 -9000 10\n");
	char image[700], copy[256];
	snprintf(image, sizeof image, "%srobot-%d-real.eep", image_dir, seed);
	snprintf(copy, sizeof copy, TMP "/robot-%d.eep", seed);
	FILE *f = fopen(image, "r");
	CHECK_MSG(f != NULL, "no %s: make calibrate ROBOT_SEED=%d builds it", image, seed);
	if (!f)
		return;
	fclose(f);
	double wheel[2] = { NAN, NAN };
	CHECK(truth(seed, wheel) == 0);

	/* The settings, as the firmware reads them from the image. */
	copy_image(image, copy);
	const char *log =
			run_script(seed, copy, "settings",
	                   "stop\n@+0.1 get wheel_l\n@when \"ok get\"\n"
	                   "@+0 get wheel_r\n@when \"ok get\"\n@+0 get track\n@when \"ok get\"\n",
	                   10.0);
	CHECK(strstr(log, " settings=eeprom") != NULL);
	double wl = got(log, "wheel_l"), wr = got(log, "wheel_r"), track = got(log, "track");
	printf("  robot %d: calibrated wheels %.2f / %.2f mm, track %.2f mm; true wheels %.3f / %.3f mm, track %.0f mm\n",
	       seed, wl, wr, track, wheel[0], wheel[1], TRUE_TRACK_MM);

	/* E_max anew: out of the box (an erased EEPROM: the built-in settings), then calibrated. */
	copy_image(NULL, copy);
	double before = emax_of(seed, copy, "uncalibrated");
	copy_image(image, copy);
	double after = emax_of(seed, copy, "calibrated");
	printf("  robot %d: E_max %.2f cm out of the box, %.2f cm calibrated (%.1f times smaller)\n",
	       seed, before, after, before / after);
	CHECK_MSG(before > 0 && after > 0 && after <= before / 10.0, "robot %d: E_max %.2f -> %.2f cm",
	          seed, before, after);

	/* The ratio comes from straight runs (the heading a leg gains): within the setting's
	 * step (0.01 mm of one wheel, 0.015 %: the best pair is within half of it) and the
	 * odometry's heading as `status` reports it (0.1 deg over the 200 cm run: 0.007 %). The
	 * squares' type B error alone left it 0.04-0.06 % off. */
	double ratio_true = wheel[1] / wheel[0], ratio = wr / wl;
	CHECK_MSG(fabs(ratio / ratio_true - 1.0) <= 0.0002, "robot %d: ratio %.5f, true %.5f", seed,
	          ratio, ratio_true);
	/* closer than the defaults */
	CHECK(fabs(ratio / ratio_true - 1.0) < fabs(1.0 / ratio_true - 1.0));
	double mean_true = 0.5 * (wheel[0] + wheel[1]), mean = 0.5 * (wl + wr);
	CHECK_MSG(mean <= mean_true * 1.0005 && mean >= mean_true * 0.99,
	          "robot %d: mean %.3f, true %.3f", seed, mean, mean_true);
	CHECK_MSG(track >= TRUE_TRACK_MM && track <= 1.05 * TRUE_TRACK_MM, "robot %d: track %.2f", seed,
	          track);

	/* Spins and arcs anew: the calibrated image, then the same with the correction 0. */
	for (int arcs = 0; arcs <= 1; arcs++) {
		const char *what = arcs ? "arcs" : "spins";
		char name[64];
		copy_image(image, copy);
		snprintf(name, sizeof name, "%s-calibrated", what);
		double set = turn_error_pct(seed, copy, name, arcs, 0);
		copy_image(image, copy);
		snprintf(name, sizeof name, "%s-correction-0", what);
		double off = turn_error_pct(seed, copy, name, arcs, 1);
		CHECK_MSG(fabs(set) <= (arcs ? 0.3 : 0.2), "robot %d: %s %+.2f %% off calibrated", seed,
		          what, set);
		CHECK_MSG(arcs ? fabs(off) >= fabs(set) + 0.2 : fabs(off) >= 2.0 * fabs(set),
		          "robot %d: %s %+.2f %% off uncorrected, %+.2f %% corrected", seed, what, off,
		          set);
	}
}

TEST(test_calibrate_robot_1_moves_to_its_geometry_and_squares_close)
{
	check_robot(1);
}

TEST(test_calibrate_robot_2_moves_to_its_geometry_and_squares_close)
{
	check_robot(2);
}
