/*
 * calibrate: the calibration a builder gives a new robot (README, "Calibrating"), done on
 * the simulated robot with the real firmware: robotsim runs it on an empty floor with
 * --eeprom FILE, and this tool types what the builder would type on the command link and
 * reads what the builder would measure.
 *
 *   build/sim/calibrate [options] --eeprom FILE
 *
 * 1. Motors, wheels lifted (robotsim --lifted): `calibrate motors`, then `save`.
 * 2. Distance: n straight runs of --straight cm (`pose 0 0 0`, `goal D 0 1`, `go`, wait
 *    for ev=reached and for the robot to come to rest, `status`); the true distance over
 *    the odometry's scales both wheel diameters.
 * 3. UMBmark (Borenstein and Feng): n squares of side --side counter-clockwise and n
 *    clockwise, each corner a goal sent on ev=reached; the return errors' centres of
 *    gravity give the track and the diameter ratio (sim/calib/umbmark.h). The corrected
 *    settings are measured again by the same squares; while the return errors have not
 *    shrunk ten times (the paper's "at least one order of magnitude"), the measurement
 *    corrects again, up to --rounds corrections (none once E_max is within the
 *    measurement's own spread, 0.5 cm).
 * 4. Diameter ratio: n straight runs again with the squares' settings; the heading they
 *    truly gain beyond the odometry's sets the wheels' ratio (the squares' type B error also
 *    holds the difference between left and right corners), n more report what is left.
 * 5. Turns: n spins each way (`pose 0 0 0`, a goal behind, `go`, `stop` after --spin-s
 *    seconds: a turn from rest to the turn rate and back to rest, as the navigation makes
 *    them) and n arcs each way (`wmax` held to the boundary following's 60°/s, a goal 80 cm
 *    ahead and 80 cm to the side, reached on a steady curve); the true turn over the odometry's gives `spin` and `arc`, the shares by
 *    which the robot turns farther than the wheels' counts say (the track fitted on squares
 *    holds neither a spin's start and stop nor a curve's scrub). Measured again with them
 *    set, and the squares once more, so that the figures reported are those of what is
 *    saved.
 * 6. The last measured settings are `set` and `save`d in FILE.
 *
 * The tape measure is robotsim's note of the true pose under each `ok status` answer
 * (--uart-log); it is all this tool reads of the truth. --robot-info prints robotsim's true
 * drive parameters beside the results, for comparison only: nothing here uses them.
 * Measurement runs use a copy of FILE (they change settings with `set` and never save), so
 * FILE changes only by the two saves. FILE missing: an erased EEPROM (the built-in
 * settings); an existing FILE is calibrated from its settings, as a robot is.
 *
 * Each robotsim run's script, its link log and its output are kept in --logs DIR (default:
 * FILE without its extension, then "-logs"). Prints the figures as it goes and ends with
 * key=value lines (calib_*). Exit 0; 1 when a step fails (said why, with the log to read);
 * 3 for bad arguments.
 */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include "calib/umbmark.h"
#include "compiler.h"
#include "robot.h"

#define TOOL           "calibrate"
#define EXIT_FAILED    1
#define EXIT_USAGE     3
#define RUNS_MAX       20
#define ROUNDS_MAX     5
#define REST_S         1.0 /* after ev=reached, before `status`: the robot has braked to rest */
/* the corners' and the distance run's tolerance: the least the link takes */
#define GOAL_TOL_CM    1
#define SHRINK_WANTED  10.0 /* UMBmark's improvement, "at least one order of magnitude" */
#define LEG_SPEED_CM_S 8.0  /* below the robot's slowest cruise: a run's time limit from it */
/* E_max this small is the measurement's own spread (status reports 0.1 cm; runs differ
 * by up to 0.3 cm): nothing left to correct. */
#define EMAX_FLOOR_CM  0.5
/* A spin's goal: this far behind the mark, 1 cm to the side that picks the direction. */
#define SPIN_GOAL_CM   100
/* An arc: the turn rate held to the boundary following's (`set wmax`, in the measurement's
 * copy only), a goal 45° off the heading: a steady curve of about 25 cm radius into the
 * leg, as the navigation drives round obstacles. */
#define ARC_WMAX_DEG_S 60
#define ARC_GOAL_CM    80

typedef struct {
	const char *robotsim, *firmware, *eeprom, *logs, *profile, *robot_seed;
	int runs, rounds, robot_info;
	double side_cm, straight_cm, spin_s;
	char robotsim_buf[4096], logs_buf[4096], world[4200], work_eeprom[4200];
	int step; /* robotsim runs so far (their files are numbered) */
} calib_t;

/* ---- small helpers ------------------------------------------------------------------- */

static void fail(const char *fmt, ...) PRINTF_LIKE(1, 2) NORETURN;
static void fail(const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	fprintf(stderr, TOOL ": ");
	vfprintf(stderr, fmt, ap);
	fprintf(stderr, "\n");
	va_end(ap);
	exit(EXIT_FAILED);
}

/* A text that grows (scripts, logs). */
typedef struct {
	char *s;
	size_t len, cap;
} text_t;

static void text_add(text_t *t, const char *fmt, ...) PRINTF_LIKE(2, 3);
static void text_add(text_t *t, const char *fmt, ...)
{
	for (;;) {
		va_list ap;
		va_start(ap, fmt);
		int n = vsnprintf(t->s ? t->s + t->len : NULL, t->s ? t->cap - t->len : 0, fmt, ap);
		va_end(ap);
		if (n < 0)
			fail("out of memory");
		if (t->s && t->len + (size_t)n < t->cap) {
			t->len += (size_t)n;
			return;
		}
		size_t cap = (t->cap ? 2 * t->cap : 4096) + (size_t)n;
		char *s = realloc(t->s, cap);
		if (!s)
			fail("out of memory");
		t->s = s;
		t->cap = cap;
	}
}

static void write_file(const char *path, const char *text, size_t len)
{
	FILE *f = fopen(path, "wb");
	if (!f || fwrite(text, 1, len, f) != len || fclose(f) != 0)
		fail("%s: %s", path, strerror(errno));
}

static text_t read_file(const char *path)
{
	text_t t = { NULL, 0, 0 };
	FILE *f = fopen(path, "rb");
	if (!f)
		fail("%s: %s", path, strerror(errno));
	char buf[8192];
	size_t n;
	text_add(&t, "%s", "");
	while ((n = fread(buf, 1, sizeof buf, f)) > 0)
		text_add(&t, "%.*s", (int)n, buf);
	fclose(f);
	return t;
}

/* FILE copied to the measurement runs' own EEPROM (a missing FILE: none, erased). */
static void copy_eeprom(const char *from, const char *to)
{
	struct stat st;
	unlink(to);
	if (stat(from, &st) != 0)
		return;
	text_t t = read_file(from);
	write_file(to, t.s, t.len);
	free(t.s);
}

/* ---- robotsim runs ------------------------------------------------------------------- */

typedef struct {
	text_t log; /* the robot's link, with robotsim's notes */
	int exit_code;
	char out_path[4300], log_path[4300];
} run_t;

/* Runs robotsim on the empty floor with the script, its EEPROM in eeprom, for at most
 * timeout_s simulated seconds; the script's end ends it (--uart-end: exit 130). */
static run_t run_robotsim(calib_t *c, const char *name, const text_t *script, const char *eeprom,
                          int lifted, double timeout_s)
{
	run_t r;
	memset(&r, 0, sizeof r);
	c->step++;
	char script_path[4300];
	snprintf(script_path, sizeof script_path, "%s/%02d-%s.txt", c->logs, c->step, name);
	snprintf(r.log_path, sizeof r.log_path, "%s/%02d-%s.log", c->logs, c->step, name);
	snprintf(r.out_path, sizeof r.out_path, "%s/%02d-%s.out", c->logs, c->step, name);
	write_file(script_path, script->s, script->len);
	unlink(r.log_path);
	char timeout[32];
	snprintf(timeout, sizeof timeout, "%.0f", fmin(ceil(timeout_s), 3600.0));
	const char *argv[32];
	int n = 0;
	argv[n++] = c->robotsim;
	if (c->firmware) {
		argv[n++] = "--firmware";
		argv[n++] = c->firmware;
	}
	argv[n++] = "--profile";
	argv[n++] = c->profile;
	argv[n++] = "--robot-seed";
	argv[n++] = c->robot_seed;
	argv[n++] = "--eeprom";
	argv[n++] = eeprom;
	argv[n++] = "--uart";
	argv[n++] = script_path;
	argv[n++] = "--uart-log";
	argv[n++] = r.log_path;
	argv[n++] = "--uart-end";
	argv[n++] = "--timeout";
	argv[n++] = timeout;
	if (lifted)
		argv[n++] = "--lifted";
	argv[n++] = c->world;
	argv[n] = NULL;
	fflush(stdout);
	pid_t pid = fork();
	if (pid < 0)
		fail("cannot start robotsim: %s", strerror(errno));
	if (pid == 0) {
		if (!freopen(r.out_path, "w", stdout) || dup2(STDOUT_FILENO, STDERR_FILENO) < 0)
			_exit(127);
		execv(c->robotsim, (char *const *)argv);
		fprintf(stderr, "%s: %s\n", c->robotsim, strerror(errno));
		_exit(127);
	}
	int status;
	while (waitpid(pid, &status, 0) < 0)
		if (errno != EINTR)
			fail("waiting for robotsim: %s", strerror(errno));
	r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
	struct stat st;
	if (stat(r.log_path, &st) == 0)
		r.log = read_file(r.log_path);
	else
		text_add(&r.log, "%s", "");
	return r;
}

/* Fails unless the run came to its script's end; says how it ended instead (the robot
 * never sent what the script waited for: the time limit; robotsim refused its input;
 * a collision). */
static void expect_end(calib_t *c, const run_t *r, const char *what)
{
	if (r->exit_code == 130)
		return;
	text_t out = read_file(r->out_path);
	fail("step %d (%s): robotsim exited %d before the script's end:\n%s(link log %s)", c->step,
	     what, r->exit_code, out.s, r->log_path);
}

/* The first line of the log that begins (after its time) with prefix, from *from on
 * (updated past it), or NULL. */
static const char *find_line(const run_t *r, const char *prefix, const char **from)
{
	size_t n = strlen(prefix);
	for (const char *p = from && *from ? *from : r->log.s; *p;) {
		const char *sp = strchr(p, ' '), *eol = strchr(p, '\n');
		if (!eol)
			eol = p + strlen(p);
		if (sp && sp < eol && strncmp(sp + 1, prefix, n) == 0) {
			if (from)
				*from = *eol ? eol + 1 : eol;
			return sp + 1;
		}
		p = *eol ? eol + 1 : eol;
	}
	return NULL;
}

/* Fails when the robot refused any line of the script. */
static void check_no_refusal(calib_t *c, const run_t *r)
{
	const char *e = find_line(r, "err ", NULL);
	if (e)
		fail("step %d: the robot refused a line: %.*s (link log %s)", c->step,
		     (int)strcspn(e, "\n"), e, r->log_path);
}

/* Fails unless the run did all it was asked: no line of the robot's beginning with
 * `failure` (its own report of a failed step; NULL: none to look for), the script's end
 * reached, no line refused. */
static void expect_done(calib_t *c, const run_t *r, const char *failure, const char *what)
{
	const char *failed = failure ? find_line(r, failure, NULL) : NULL;
	if (failed)
		fail("step %d: %.*s (link log %s)", c->step, (int)strcspn(failed, "\n"), failed,
		     r->log_path);
	expect_end(c, r, what);
	check_no_refusal(c, r);
}

/* The poses at each `ok status` of the run: the odometry's and robotsim's note of the truth. */
typedef struct {
	umb_pose_t odo, truth;
} rest_t;

static int rests(calib_t *c, const run_t *r, rest_t *out, int max)
{
	int n = 0;
	const char *from = NULL, *line;
	while ((line = find_line(r, "ok status ", &from)) != NULL) {
		const char *note = find_line(r, "# robotsim: true pose ", &from);
		if (n == max || !note)
			fail("step %d: %s in %s", c->step,
			     n == max ? "more status answers than asked for"
			              : "an ok status without robotsim's note",
			     r->log_path);
		const char *x = strstr(line, " x="), *nl = strchr(line, '\n');
		rest_t *p = &out[n++];
		if (!x || (nl && x > nl) ||
		    sscanf(x, " x=%lf y=%lf h=%lf", &p->odo.x_cm, &p->odo.y_cm, &p->odo.heading_deg) != 3 ||
		    sscanf(note, "# robotsim: true pose x=%lf y=%lf h=%lf", &p->truth.x_cm, &p->truth.y_cm,
		           &p->truth.heading_deg) != 3)
			fail("step %d: cannot read a status or its note in %s", c->step, r->log_path);
	}
	return n;
}

/* A setting's value from the robot's `ok get NAME=VALUE` answer. */
static double got_setting(calib_t *c, const run_t *r, const char *name)
{
	char prefix[64];
	snprintf(prefix, sizeof prefix, "ok get %s=", name);
	const char *line = find_line(r, prefix, NULL);
	if (!line)
		fail("step %d: no answer to get %s in %s", c->step, name, r->log_path);
	return atof(line + strlen(prefix));
}

/* ---- the scripts ----------------------------------------------------------------------- */

/* robotsim sends the floor's far goal and go after the boot banner; the first line stops
 * the robot before it moves (it waits for its sonar's first verdicts, 0.3 s). */
static text_t script_begin(void)
{
	text_t t = { NULL, 0, 0 };
	text_add(&t, "stop\n");
	return t;
}

/* `status` once the robot is at rest, and its answer. */
static void script_rest(text_t *t)
{
	text_add(t, "@+%.1f status\n@when \"ok status\"\n", REST_S);
}

typedef struct {
	double wheel_l, wheel_r, track; /* mm */
	double spin_pct, arc_pct;       /* the turn corrections (in place, on a curve), % */
} geometry_t;

/* Sets the odometry settings, each answer awaited. */
static void script_set(text_t *t, const geometry_t *g)
{
	text_add(t, "@+0 set wheel_l %.2f\n@when \"ok set wheel_l\"\n", g->wheel_l);
	text_add(t, "@+0 set wheel_r %.2f\n@when \"ok set wheel_r\"\n", g->wheel_r);
	text_add(t, "@+0 set track %.2f\n@when \"ok set track\"\n", g->track);
	text_add(t, "@+0 set spin %.2f\n@when \"ok set spin\"\n", g->spin_pct);
	text_add(t, "@+0 set arc %.2f\n@when \"ok set arc\"\n", g->arc_pct);
}

/* Drives from the mark the odometry is set to (0, 0, 0) through the corners to the last,
 * each goal sent on the last one's ev=reached, then waits for rest and asks `status`. */
static void script_path(text_t *t, const double (*corner)[2], int n)
{
	text_add(t, "@+0 pose 0 0 0\n");
	for (int i = 0; i < n; i++)
		text_add(t, "%s goal %.0f %.0f %d\n@+0 go\n", i ? "@when ev=reached" : "@+0", corner[i][0],
		         corner[i][1], GOAL_TOL_CM);
	text_add(t, "@when ev=reached\n");
	script_rest(t);
}

/* ---- the steps ------------------------------------------------------------------------- */

/* 1: motors, wheels lifted; saved. Returns the odometry settings the robot has. */
static geometry_t step_motors(calib_t *c)
{
	text_t s = script_begin();
	/* Saved only on success: after "calibrate failed: why" the script waits on, and the
	 * time limit (30 s; it takes 12) ends the run. */
	text_add(&s, "calibrate motors\n@when calibrated save\n@when saved\n");
	text_add(
			&s,
			"@+0 get wheel_l\n@when \"ok get wheel_l\"\n@+0 get wheel_r\n@when \"ok get wheel_r\"\n"
			"@+0 get track\n@when \"ok get track\"\n@+0 get spin\n@when \"ok get spin\"\n"
			"@+0 get arc\n@when \"ok get arc\"\n");
	run_t r = run_robotsim(c, "motors", &s, c->eeprom, 1, 30.0);
	expect_done(c, &r, "calibrate failed", "calibrate motors");
	const char *line = find_line(&r, "calibrated ", NULL);
	printf("motors (wheels lifted): %.*s\n", (int)strcspn(line, "\n"), line);
	geometry_t g = { got_setting(c, &r, "wheel_l"), got_setting(c, &r, "wheel_r"),
		             got_setting(c, &r, "track"), got_setting(c, &r, "spin"),
		             got_setting(c, &r, "arc") };
	printf("odometry settings: wheel_l %.2f wheel_r %.2f track %.2f mm, spin %.2f %%, arc %.2f %%\n",
	       g.wheel_l, g.wheel_r, g.track, g.spin_pct, g.arc_pct);
	free(s.s);
	free(r.log.s);
	return g;
}

/* 2 and 4: n straight runs of --straight cm with g set: the true distance over the odometry's, and
 * the heading the robot truly gained beyond its odometry's (the odometry set to 0 at the
 * start of each run), both the runs' means. */
typedef struct {
	double scale;
	double true_cm;   /* the distance truly driven */
	double drift_deg; /* left positive */
} straight_t;

static straight_t step_straight(calib_t *c, const geometry_t *g, const char *name)
{
	text_t s = script_begin();
	script_set(&s, g);
	script_rest(&s);
	const double goal[1][2] = { { c->straight_cm, 0.0 } };
	for (int k = 0; k < c->runs; k++)
		script_path(&s, goal, 1);
	copy_eeprom(c->eeprom, c->work_eeprom);
	double limit = c->runs * (c->straight_cm / LEG_SPEED_CM_S + 10.0) + 10.0;
	run_t r = run_robotsim(c, name, &s, c->work_eeprom, 0, limit);
	expect_done(c, &r, NULL, "straight runs");
	rest_t p[RUNS_MAX + 1];
	if (rests(c, &r, p, RUNS_MAX + 1) != c->runs + 1)
		fail("step %d: %d runs asked, other status answers in %s", c->step, c->runs, r.log_path);
	straight_t m = { 0.0, 0.0, 0.0 };
	printf("%s: %d runs of %.0f cm, true / odometry cm (heading gained beyond the odometry's):",
	       name, c->runs, c->straight_cm);
	for (int k = 0; k < c->runs; k++) {
		double truth =
				hypot(p[k + 1].truth.x_cm - p[k].truth.x_cm, p[k + 1].truth.y_cm - p[k].truth.y_cm);
		double odo = hypot(p[k + 1].odo.x_cm, p[k + 1].odo.y_cm);
		if (odo < 0.5 * c->straight_cm)
			fail("step %d: run %d went %.1f cm by odometry, not %.0f (%s)", c->step, k + 1, odo,
			     c->straight_cm, r.log_path);
		double drift = remainder(p[k + 1].truth.heading_deg - p[k].truth.heading_deg, 360.0) -
		               p[k + 1].odo.heading_deg;
		printf(" %.1f/%.1f (%+.2f)", truth, odo, drift);
		m.scale += truth / odo / c->runs;
		m.true_cm += truth / c->runs;
		m.drift_deg += drift / c->runs;
	}
	printf(": scale %.5f, %+.3f deg\n", m.scale, m.drift_deg);
	free(s.s);
	free(r.log.s);
	return m;
}

/* The wheel settings (0.01 mm steps, as the robot keeps them) nearest the ratio right /
 * left `ratio` with the mean `mean_mm`: the ratio first, since a straight leg's heading
 * drifts by the ratio's error times the leg over the track, while the mean's error is
 * only the distance's; the mean within half a step. */
static void wheels_for_ratio(double ratio, double mean_mm, double *wheel_l, double *wheel_r)
{
	long sum = lround(200.0 * mean_mm);
	double best = INFINITY;
	for (long sum_k = sum - 1; sum_k <= sum + 1; sum_k++) {
		long l0 = lround((double)sum_k / (1.0 + ratio));
		for (long l = l0 - 1; l <= l0 + 1; l++) {
			double err = fabs((double)(sum_k - l) / (double)l / ratio - 1.0) +
			             1e-9 * labs(sum_k - sum); /* a tie: the nearer mean */
			if (err < best) {
				best = err;
				*wheel_l = (double)l / 100.0;
				*wheel_r = (double)(sum_k - l) / 100.0;
			}
		}
	}
}

/* 4: the diameter ratio from straight runs with the squares' settings. A leg driven
 * straight by odometry truly turns by the ratio's error times the leg over the track
 * (the drawn one, robot.h: a gentle curve scrubs little, unlike the spins the squares'
 * track absorbs). The squares' type B error mixes the corners' difference between turns
 * left and right (each motor's own start and stop) into the ratio; a straight run holds
 * no turn. Returns the correction, right / left over the set ratio. */
static double correct_ratio(calib_t *c, geometry_t *g, straight_t *before, straight_t *after)
{
	*before = step_straight(c, g, "straight");
	double e_d =
			1.0 + (before->drift_deg * M_PI / 180.0) * (ROBOT_TRACK_MM / 10.0) / before->true_cm;
	if (fabs(e_d - 1.0) > 0.02)
		fail("step %d: straight runs that turned %+.2f deg beyond the odometry's ask for a 2 %% "
		     "change of the wheels' ratio after the squares: check the wheels and encoders",
		     c->step, before->drift_deg);
	double ratio = g->wheel_r / g->wheel_l * e_d;
	wheels_for_ratio(ratio, 0.5 * (g->wheel_l + g->wheel_r), &g->wheel_l, &g->wheel_r);
	printf("diameter ratio from the straight runs: x %.5f -> wheel_l %.2f wheel_r %.2f mm\n", e_d,
	       g->wheel_l, g->wheel_r);
	*after = step_straight(c, g, "straight-set");
	return e_d;
}

/* One UMBmark measurement: n squares each way with geometry g set (not saved). */
typedef struct {
	umb_error_t cw[RUNS_MAX], ccw[RUNS_MAX];
	umb_error_t cg_cw, cg_ccw;
	double emax;
} square_t;

static void step_squares(calib_t *c, const geometry_t *g, const char *name, square_t *q)
{
	const double l = c->side_cm;
	const double ccw[4][2] = { { l, 0 }, { l, l }, { 0, l }, { 0, 0 } };
	const double cw[4][2] = { { l, 0 }, { l, -l }, { 0, -l }, { 0, 0 } };
	text_t s = script_begin();
	script_set(&s, g);
	script_rest(&s);
	for (int k = 0; k < 2 * c->runs; k++)
		script_path(&s, k < c->runs ? ccw : cw, 4);
	copy_eeprom(c->eeprom, c->work_eeprom);
	double limit = 2 * c->runs * (4 * (l / LEG_SPEED_CM_S + 4.0) + 2 * REST_S) + 10.0;
	run_t r = run_robotsim(c, name, &s, c->work_eeprom, 0, limit);
	expect_done(c, &r, NULL, "UMBmark squares");
	rest_t p[2 * RUNS_MAX + 1];
	if (rests(c, &r, p, 2 * RUNS_MAX + 1) != 2 * c->runs + 1)
		fail("step %d: %d squares asked, other status answers in %s", c->step, 2 * c->runs,
		     r.log_path);
	for (int k = 0; k < 2 * c->runs; k++) {
		umb_error_t e = umb_return_error(p[k].truth, p[k + 1].truth, p[k + 1].odo);
		if (k < c->runs)
			q->ccw[k] = e;
		else
			q->cw[k - c->runs] = e;
	}
	q->cg_ccw = umb_centre(q->ccw, c->runs);
	q->cg_cw = umb_centre(q->cw, c->runs);
	q->emax = umb_emax(q->cg_cw, q->cg_ccw);
	free(s.s);
	free(r.log.s);
}

static void print_squares(const calib_t *c, const char *title, const geometry_t *g,
                          const square_t *q)
{
	printf("%s: wheel_l %.2f wheel_r %.2f track %.2f mm\n", title, g->wheel_l, g->wheel_r,
	       g->track);
	for (int dir = 0; dir < 2; dir++) {
		const umb_error_t *e = dir ? q->cw : q->ccw;
		umb_error_t cg = dir ? q->cg_cw : q->cg_ccw;
		printf("  %-3s return errors (x, y) cm:", dir ? "cw" : "ccw");
		for (int k = 0; k < c->runs; k++)
			printf(" (%.1f, %.1f)", e[k].x_cm, e[k].y_cm);
		printf("; centre (%.2f, %.2f), %.2f cm off\n", cg.x_cm, cg.y_cm, hypot(cg.x_cm, cg.y_cm));
	}
	printf("  E_max %.2f cm\n", q->emax);
}

/* 5: n turns of a kind each way with geometry g set (not saved): how much farther the robot
 * turned than its odometry says, % of the odometry's turn. */
typedef enum { TURN_SPIN, TURN_ARC } turn_kind_t;

static double step_turns(calib_t *c, const geometry_t *g, turn_kind_t kind, const char *name)
{
	const char *what = kind == TURN_SPIN ? "spins" : "arcs";
	text_t s = script_begin();
	script_set(&s, g);
	if (kind == TURN_ARC)
		text_add(&s, "@+0 set wmax %d\n@when \"ok set wmax\"\n", ARC_WMAX_DEG_S);
	script_rest(&s);
	for (int k = 0; k < 2 * c->runs; k++) {
		int side = k % 2 ? -1 : 1;
		if (kind == TURN_SPIN)
			text_add(&s, "@+0 pose 0 0 0\n@+0 goal -%d %d %d\n@+0 go\n@+%.2f stop\n", SPIN_GOAL_CM,
			         side, GOAL_TOL_CM, c->spin_s);
		else
			text_add(&s, "@+0 pose 0 0 0\n@+0 goal %d %d %d\n@+0 go\n@when ev=reached\n",
			         ARC_GOAL_CM, side * ARC_GOAL_CM, GOAL_TOL_CM);
		script_rest(&s);
	}
	copy_eeprom(c->eeprom, c->work_eeprom);
	double each_s = kind == TURN_SPIN ? c->spin_s : 2.0 * ARC_GOAL_CM / LEG_SPEED_CM_S;
	double limit = 2 * c->runs * (each_s + 2 * REST_S) + 10.0;
	run_t r = run_robotsim(c, name, &s, c->work_eeprom, 0, limit);
	expect_done(c, &r, NULL, what);
	rest_t p[2 * RUNS_MAX + 1];
	if (rests(c, &r, p, 2 * RUNS_MAX + 1) != 2 * c->runs + 1)
		fail("step %d: %d %s asked, other status answers in %s", c->step, 2 * c->runs, what,
		     r.log_path);
	double odo_sum = 0.0, extra_sum = 0.0;
	printf("%s: %d each way, true / odometry deg:", what, c->runs);
	for (int k = 0; k < 2 * c->runs; k++) {
		double odo = p[k + 1].odo.heading_deg;
		double truth = remainder(p[k + 1].truth.heading_deg - p[k].truth.heading_deg, 360.0);
		if (fabs(odo) < 20.0 || fabs(truth - odo) > 20.0)
			fail("step %d: %s %d turned %.1f deg by odometry and %.1f in truth: check the "
			     "encoders' wiring and the track (%s)",
			     c->step, what, k + 1, odo, truth, r.log_path);
		printf(" %.1f/%.1f", truth, odo);
		odo_sum += fabs(odo);
		extra_sum += odo > 0 ? truth - odo : odo - truth;
	}
	double pct = 100.0 * extra_sum / odo_sum;
	printf(": %+.2f %%\n", pct);
	free(s.s);
	free(r.log.s);
	return pct;
}

/* The correction a measurement asks for, on top of the one set: (1 + set)(1 + measured) - 1,
 * as the link keeps it (2 decimals); fails beyond the setting's 5 %. */
static double corrected_pct(double set_pct, double measured_pct, const char *name)
{
	double pct = 100.0 * ((1.0 + set_pct / 100.0) * (1.0 + measured_pct / 100.0) - 1.0);
	if (fabs(pct) > 5.0)
		fail("%s: the robot turns %.2f %% farther than its odometry says, beyond the setting's "
		     "5 %%: check the track and the wheel settings",
		     name, pct);
	return round(pct * 100.0) / 100.0;
}

/* 6: the settings into FILE. */
static void step_save(calib_t *c, const geometry_t *g)
{
	text_t s = script_begin();
	script_set(&s, g);
	text_add(&s, "@+0 save\n@when saved\n");
	run_t r = run_robotsim(c, "save", &s, c->eeprom, 0, 20.0);
	expect_done(c, &r, "save failed", "save");
	free(s.s);
	free(r.log.s);
}

/* --robot-info: robotsim's line of the true parameters, printed as it is. */
static void print_truth(calib_t *c)
{
	char out[4300];
	snprintf(out, sizeof out, "%s/robot-info.out", c->logs);
	const char *argv[] = { c->robotsim,    "--profile", c->profile, "--robot-seed", c->robot_seed,
		                   "--robot-info", "--timeout", "0.001",    c->world,       NULL };
	fflush(stdout);
	pid_t pid = fork();
	if (pid == 0) {
		if (!freopen(out, "w", stdout))
			_exit(127);
		execv(c->robotsim, (char *const *)argv);
		_exit(127);
	}
	int status;
	if (pid < 0 || waitpid(pid, &status, 0) < 0)
		fail("cannot run robotsim --robot-info");
	text_t t = read_file(out);
	const char *line = strstr(t.s, "robot: ");
	if (line)
		printf("for comparison only (robotsim --robot-info, not used above):\n  %.*s\n",
		       (int)strcspn(line, "\n"), line);
	free(t.s);
}

/* ---- the command line -------------------------------------------------------------------- */

static int usage(const char *msg)
{
	if (msg)
		fprintf(stderr, TOOL ": %s\n", msg);
	fprintf(stderr,
	        "usage: calibrate [options] --eeprom FILE\n"
	        "  --eeprom FILE     the robot's EEPROM (robotsim --eeprom), calibrated and saved\n"
	        "  --profile P       real (default), harsh or ideal\n"
	        "  --robot-seed N    the simulated robot (default 1)\n"
	        "  --runs N          runs of each kind: straight, squares, spins and arcs each way\n"
	        "                    (default 5, 1..%d)\n"
	        "  --rounds N        most corrections of the square (default 3, 1..%d)\n"
	        "  --side CM         the square's side (default 100, 50..300)\n"
	        "  --straight CM     the distance and ratio runs (default 200, 50..500)\n"
	        "  --spin-s S        each spin's time (default 1.0, 0.3..2.0; under 2 s the turn\n"
	        "                    toward a goal behind stays a turn in place)\n"
	        "  --logs DIR        scripts and logs of each run (default: FILE's name + -logs)\n"
	        "  --robotsim PATH   (default: robotsim beside this tool)\n"
	        "  --firmware ELF    (default: robotsim's)\n"
	        "  --robot-info      print the simulated robot's true parameters, for comparison\n",
	        RUNS_MAX, ROUNDS_MAX);
	return EXIT_USAGE;
}

static int parse_int(const char *v, int lo, int hi, int *out)
{
	char *end;
	long x = strtol(v, &end, 10);
	if (end == v || *end || x < lo || x > hi)
		return -1;
	*out = (int)x;
	return 0;
}

/* A number in lo..hi (a length in cm, a time in s) into *out: 0, or -1 for anything else. */
static int parse_real(const char *v, double lo, double hi, double *out)
{
	char *end;
	double x = strtod(v, &end);
	if (end == v || *end || !(x >= lo && x <= hi))
		return -1;
	*out = x;
	return 0;
}

/* Reads the command line into c; returns -1 to go on, or the exit code (0 after --help). */
static int parse_options(calib_t *c, int argc, char **argv)
{
	c->profile = "real";
	c->robot_seed = "1";
	c->runs = 5;
	c->rounds = 3;
	c->side_cm = 100.0;
	c->straight_cm = 200.0;
	c->spin_s = 1.0;
	for (int i = 1; i < argc; i++) {
		const char *arg = argv[i], *value = i + 1 < argc ? argv[i + 1] : NULL;
		if (strcmp(arg, "--robot-info") == 0) {
			c->robot_info = 1;
			continue;
		}
		if (strcmp(arg, "--help") == 0 || strcmp(arg, "-h") == 0)
			return usage(NULL), 0;
		if (!value)
			return usage("every option but --robot-info takes a value");
		i++;
		char *end;
		if (strcmp(arg, "--eeprom") == 0)
			c->eeprom = value;
		else if (strcmp(arg, "--profile") == 0 &&
		         (!strcmp(value, "real") || !strcmp(value, "harsh") || !strcmp(value, "ideal")))
			c->profile = value;
		else if (strcmp(arg, "--robot-seed") == 0 && value[0] >= '0' && value[0] <= '9' &&
		         (strtoull(value, &end, 10), !*end))
			c->robot_seed = value;
		else if (strcmp(arg, "--runs") == 0 && parse_int(value, 1, RUNS_MAX, &c->runs) == 0)
			;
		else if (strcmp(arg, "--rounds") == 0 && parse_int(value, 1, ROUNDS_MAX, &c->rounds) == 0)
			;
		else if (strcmp(arg, "--side") == 0 && parse_real(value, 50.0, 300.0, &c->side_cm) == 0)
			;
		else if (strcmp(arg, "--straight") == 0 &&
		         parse_real(value, 50.0, 500.0, &c->straight_cm) == 0)
			;
		else if (strcmp(arg, "--spin-s") == 0 && parse_real(value, 0.3, 2.0, &c->spin_s) == 0)
			;
		else if (strcmp(arg, "--logs") == 0)
			c->logs = value;
		else if (strcmp(arg, "--robotsim") == 0)
			c->robotsim = value;
		else if (strcmp(arg, "--firmware") == 0)
			c->firmware = value;
		else {
			char msg[256];
			snprintf(msg, sizeof msg, "bad option or value: %s %s", arg, value);
			return usage(msg);
		}
	}
	if (!c->eeprom)
		return usage("--eeprom FILE is required");
	return -1;
}

/* Finds robotsim (beside this tool unless given), makes the logs directory (FILE's name +
 * -logs unless given) and writes the empty floor's world there; returns -1 to go on, or the
 * exit code. */
static int prepare_files(calib_t *c, const char *argv0)
{
	if (!c->robotsim) {
		const char *slash = strrchr(argv0, '/');
		snprintf(c->robotsim_buf, sizeof c->robotsim_buf, "%.*srobotsim",
		         slash ? (int)(slash - argv0 + 1) : 0, argv0);
		c->robotsim = c->robotsim_buf;
	}
	if (access(c->robotsim, X_OK) != 0) {
		fprintf(stderr, TOOL ": %s: %s (build it: make)\n", c->robotsim, strerror(errno));
		return EXIT_USAGE;
	}
	if (!c->logs) {
		const char *base = strrchr(c->eeprom, '/'), *dot = strrchr(c->eeprom, '.');
		int len = (dot && (!base || dot > base)) ? (int)(dot - c->eeprom) : (int)strlen(c->eeprom);
		snprintf(c->logs_buf, sizeof c->logs_buf, "%.*s-logs", len, c->eeprom);
		c->logs = c->logs_buf;
	}
	if (mkdir(c->logs, 0777) != 0 && errno != EEXIST) {
		fprintf(stderr, TOOL ": --logs %s: %s\n", c->logs, strerror(errno));
		return EXIT_USAGE;
	}
	snprintf(c->world, sizeof c->world, "%s/floor.world", c->logs);
	snprintf(c->work_eeprom, sizeof c->work_eeprom, "%s/measure.eep", c->logs);
	static const char floor[] =
			"# An empty floor for build/sim/calibrate. robotsim sends this far goal and go after the\n"
			"# boot banner; the script stops the robot before it moves and drives its own goals.\n"
			"start 0 0 0\ngoal 0 -9000 10\n";
	write_file(c->world, floor, sizeof floor - 1);
	return -1;
}

/* UMBmark's corrections, one round after another, until the rounds run out, E_max is
 * within the measurement's spread or it shrank enough; last is the last round's squares.
 * Returns the number of corrections made. */
static int correct_squares(calib_t *c, geometry_t *g, const square_t *first, square_t *last)
{
	*last = *first;
	int round = 0;
	while (round < c->rounds && last->emax > EMAX_FLOOR_CM &&
	       !(round > 0 && last->emax <= first->emax / SHRINK_WANTED)) {
		umb_fit_t fit;
		if (umb_fit(last->cg_cw, last->cg_ccw, c->side_cm, g->track, &fit) != 0)
			fail("the square's errors are too large for UMBmark's formulas (alpha %.1f, beta %.1f deg): "
			     "check the encoders' wiring, counts and the wheel settings",
			     fit.alpha_rad * 180.0 / M_PI, fit.beta_rad * 180.0 / M_PI);
		umb_correct(&fit, &g->wheel_l, &g->wheel_r, &g->track);
		round++;
		printf("correction %d: alpha %.3f deg, beta %.3f deg, R %.0f cm -> E_b %.5f, E_d %.5f\n",
		       round, fit.alpha_rad * 180.0 / M_PI, fit.beta_rad * 180.0 / M_PI, fit.radius_cm,
		       fit.e_b, fit.e_d);
		char name[32];
		snprintf(name, sizeof name, "square-%d", round);
		step_squares(c, g, name, last);
		int done = round == c->rounds || last->emax <= EMAX_FLOOR_CM ||
		           last->emax <= first->emax / SHRINK_WANTED;
		print_squares(c, done ? "after" : "measured", g, last);
	}
	if (round == 0)
		printf("nothing to correct: E_max is within the measurement's spread (%.1f cm)\n",
		       EMAX_FLOOR_CM);
	return round;
}

int main(int argc, char **argv)
{
	static calib_t c;
	int rc = parse_options(&c, argc, argv);
	if (rc < 0)
		rc = prepare_files(&c, argv[0]);
	if (rc >= 0)
		return rc;

	printf("calibrate: robot seed %s, profile %s, into %s (logs in %s)\n", c.robot_seed, c.profile,
	       c.eeprom, c.logs);
	geometry_t g = step_motors(&c);
	double scale = step_straight(&c, &g, "distance").scale;
	g.wheel_l *= scale;
	g.wheel_r *= scale;
	square_t first, last;
	step_squares(&c, &g, "square-0", &first);
	printf("UMBmark, a %.0f cm square, %d runs each way:\n", c.side_cm, c.runs);
	print_squares(&c, "before", &g, &first);
	int corrections = correct_squares(&c, &g, &first, &last);
	straight_t straight_before, straight_after;
	double ratio_fix = correct_ratio(&c, &g, &straight_before, &straight_after);
	double spin_before = step_turns(&c, &g, TURN_SPIN, "spins");
	double arc_before = step_turns(&c, &g, TURN_ARC, "arcs");
	g.spin_pct = corrected_pct(g.spin_pct, spin_before, "spins");
	g.arc_pct = corrected_pct(g.arc_pct, arc_before, "arcs");
	double spin_after = step_turns(&c, &g, TURN_SPIN, "spins-set");
	double arc_after = step_turns(&c, &g, TURN_ARC, "arcs-set");
	step_squares(&c, &g, "square-turns", &last);
	print_squares(&c, "with spin and arc set", &g, &last);
	step_save(&c, &g);
	unlink(c.work_eeprom);
	printf("saved: set wheel_l %.2f, set wheel_r %.2f, set track %.2f, set spin %.2f, set arc %.2f\n",
	       g.wheel_l, g.wheel_r, g.track, g.spin_pct, g.arc_pct);
	printf("spins: %+.2f %% before, %+.2f %% after; arcs: %+.2f %% before, %+.2f %% after\n",
	       spin_before, spin_after, arc_before, arc_after);
	printf("straight runs: %+.3f deg beyond the odometry's before the ratio's correction, %+.3f "
	       "after\n",
	       straight_before.drift_deg, straight_after.drift_deg);
	printf("E_max %.2f cm before, %.2f cm after: %.1f times smaller (UMBmark reports at least 10)\n",
	       first.emax, last.emax, first.emax / last.emax);
	if (c.robot_info)
		print_truth(&c);
	printf("calib_robot_seed=%s\ncalib_profile=%s\ncalib_distance_scale=%.5f\ncalib_corrections=%d\n"
	       "calib_emax_before_cm=%.2f\ncalib_emax_after_cm=%.2f\ncalib_shrink=%.1f\n"
	       "calib_wheel_l_mm=%.2f\ncalib_wheel_r_mm=%.2f\ncalib_track_mm=%.2f\n"
	       "calib_spin_pct=%.2f\ncalib_spin_before_pct=%.2f\ncalib_spin_after_pct=%.2f\n"
	       "calib_arc_pct=%.2f\ncalib_arc_before_pct=%.2f\ncalib_arc_after_pct=%.2f\n"
	       "calib_ratio_fix=%.5f\ncalib_straight_drift_before_deg=%.3f\n"
	       "calib_straight_drift_after_deg=%.3f\n",
	       c.robot_seed, c.profile, scale, corrections, first.emax, last.emax,
	       first.emax / last.emax, g.wheel_l, g.wheel_r, g.track, g.spin_pct, spin_before,
	       spin_after, g.arc_pct, arc_before, arc_after, ratio_fix, straight_before.drift_deg,
	       straight_after.drift_deg);
	return 0;
}
