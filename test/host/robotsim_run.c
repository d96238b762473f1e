/* robotsim_run: see robotsim_run.h. */
#include "robotsim_run.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "board.h"
#include "testlib.h"

static char fw[512], sim[600];

/* ---- known limits ------------------------------------------------------------------
 * The firmware's failures, one entry per test and profile (mostly `real`; a few slow runs
 * in `ideal` too), with the reason. The navigation work that follows fixes them; an entry that starts passing fails
 * its test until it is removed here (and from the README's known limits). */
static const struct {
	const char *name, *profile, *reason;
} known_limits[] = {
/* Slow: the run is still under way at the scenario's limit, its odometry within a few cm
	 * (robotsim's odo_error_cm), in ideal as in real. */
#define SLOW                                                                                       \
	"timeout, slow: returns remembered near the robot still hold forward motion at times "         \
	"(escape turns in place) and the supervisor, seeing 5 s without progress, follows a boundary " \
	"a freer way did not need; the robot is still driving at the limit, its odometry within a few cm"
	{ "test_scenario_clutter", "ideal", SLOW },
	{ "test_scenario_clutter", "real", SLOW },
	{ "test_scenario_clutter_noise_dropout", "ideal", SLOW },
	{ "test_scenario_clutter_noise_dropout", "real", SLOW },
	{ "test_scenario_bottle", "ideal", SLOW },
	{ "test_scenario_bottle", "real", SLOW },
	{ "test_scenario_cul_de_sac", "ideal", SLOW },
	{ "test_scenario_room_door_behind", "ideal", SLOW },
	{ "test_scenario_room_door_behind", "real", SLOW },
	{ "test_scenario_long_oblique_wall", "ideal", SLOW },
	{ "test_worlds_flat_map_is_reached", "ideal", SLOW " (still driving at 95 s)" },
	{ "test_movers_corridor_walker_is_passed_and_reached", "ideal",
	  SLOW " (30.5 s for a 30 s limit: the walker's remembered returns hold it)" },
#undef SLOW
	{ "test_movers_never_the_robots_doing_with_noise", "real",
	  "one contact of 14 counted as the robot's: the walker crossing at 100 cm/s (cross_100_up_600, "
	  "noise 1 cm, dropouts 2 %, seed 3) comes into sonar 3's view 45 cm away; the robot stops "
	  "(yield) from 25 cm/s at once, and is still coasting at 0.6 cm/s toward it when the walker "
	  "arrives 0.4 s later" },
	{ NULL, NULL, NULL }
};

/* ---- the other board's ------------------------------------------------------------
 * The list above is the ATmega128's. Another board runs the same firmware with another
 * code layout and 3-byte calls, so its closed-loop runs take other ways through the same
 * worlds (a path is chaotic: a few cycles move a turn, the turn the rest). There the runs
 * the ATmega128 lists are not made at all (robotsim_begin() returns 0): every run left
 * must reach, and the board's own failures, looked at one by one, are listed here. */
static const struct {
	const char *name, *profile, *reason;
} board_limits[] = {
#ifdef BOARD_MEGA2560
#define MEGA_SLOW                                                                   \
	"timeout, slow (mega2560 only; a path as the ATmega128's slow ones): the same " \
	"escape turns and boundary following, here in this world; the robot is still driving at the limit"
	{ "test_scenario_corridor_posts", "ideal", MEGA_SLOW },
	{ "test_scenario_demo", "real", MEGA_SLOW " (still driving at the 60 s limit)" },
	{ "test_scenario_u_trap", "real", MEGA_SLOW " (still driving at 95 s for a 90 s limit)" },
	{ "test_ir_scenario_rangers_failing_mid_run", "real",
	  MEGA_SLOW " (clutter, two rangers failing; still driving at 120 s)" },
#undef MEGA_SLOW
#endif
	{ NULL, NULL, NULL }
};
/* The ATmega128 is the board the known limits above are kept for. */
#define ON_REFERENCE_BOARD (strcmp(BOARD_NAME, "atmega128") == 0)

static const char *profile_now; /* the profile of the runs under way, NULL: default */
static const char *limit_now;   /* its known-limit reason, NULL when none */
static const char *name_now;
static int soft_failures;
static char first_soft[512];

static void locate(void)
{
	if (sim[0])
		return;
	const char *elf = testlib_arg(0) ? testlib_arg(0) : "build/avr/robot.elf";
	snprintf(fw, sizeof fw, "%s", elf);
	/* BUILD/avr/robot.elf -> BUILD/sim/robotsim */
	char dir[512];
	snprintf(dir, sizeof dir, "%s", elf);
	char *slash = strrchr(dir, '/');
	if (slash)
		*slash = '\0';
	slash = strrchr(dir, '/');
	if (slash) {
		slash[1] = '\0';
		snprintf(sim, sizeof sim, "%ssim/robotsim", dir);
	} else {
		snprintf(sim, sizeof sim, "../sim/robotsim");
	}
}

const char *robotsim_firmware(void)
{
	locate();
	return fw;
}

const char *robotsim_path(void)
{
	locate();
	return sim;
}

const char *robotsim_build_dir(void)
{
	static char build[sizeof sim];
	locate();
	snprintf(build, sizeof build, "%s", sim);
	char *cut = strstr(build, "/sim/robotsim");
	if (cut)
		*cut = '\0';
	return build;
}

static double summary_value(const char *line, const char *key)
{
	char pat[40];
	snprintf(pat, sizeof pat, " %s=", key);
	const char *p = strstr(line, pat);
	if (!p)
		return NAN;
	p += strlen(pat);
	if (strncmp(p, "none", 4) == 0)
		return NAN;
	if (strncmp(p, "inf", 3) == 0)
		return INFINITY;
	char *end;
	double v = strtod(p, &end);
	return end == p ? NAN : v;
}

int robotsim_parse_summary(const char *line, robotsim_result_t *r)
{
	r->result[0] = '\0';
	if (sscanf(line, "result=%23s", r->result) != 1)
		return -1;
	r->time_s = summary_value(line, "time_s");
	r->path_cm = summary_value(line, "path_cm");
	r->shortest_cm = summary_value(line, "shortest_cm");
	r->ratio = summary_value(line, "ratio");
	r->min_clearance_cm = summary_value(line, "min_clearance_cm");
	return 0;
}

int robotsim_run(const char *world, const char *options, robotsim_result_t *r)
{
	locate();
	return robotsim_run_firmware(fw, world, options, r);
}

/* In `real` and `harsh` the runs of a profile drive robot seed 1 as a builder would,
 * calibrated: each run gets its own copy of BUILD/calib/robot-1-PROFILE.eep (make
 * calibrate's image; robotsim writes an EEPROM back after the run), unless its options
 * name another robot or an EEPROM. Returns the copy's path in buf, "" for none, NULL when
 * the image is missing. */
static const char *calibrated_copy(const char *options, char *buf, size_t size)
{
	buf[0] = '\0';
	if (!profile_now || strcmp(profile_now, "ideal") == 0 ||
	    (options && (strstr(options, "--eeprom") || strstr(options, "--robot-seed"))))
		return buf;
	char image[600];
	snprintf(image, sizeof image, "%.*scalib/robot-1-%s.eep",
	         (int)(strlen(sim) - strlen("sim/robotsim")), sim, profile_now);
	FILE *in = fopen(image, "rb");
	if (!in) {
		testlib_fail(__FILE__, __LINE__,
		             "no calibrated robot %s (make calibrate PROFILE=%s builds it)", image,
		             profile_now);
		return NULL;
	}
	static unsigned serial;
	snprintf(buf, size, "%.*scalib/run-%d-%u.eep", (int)(strlen(sim) - strlen("sim/robotsim")), sim,
	         (int)getpid(), serial++);
	FILE *out = fopen(buf, "wb");
	char block[4096];
	size_t n;
	int bad = !out;
	while (!bad && (n = fread(block, 1, sizeof block, in)) > 0)
		bad = fwrite(block, 1, n, out) != n;
	fclose(in);
	if (out && fclose(out) != 0)
		bad = 1;
	if (bad) {
		testlib_fail(__FILE__, __LINE__, "cannot copy %s to %s", image, buf);
		return NULL;
	}
	return buf;
}

int robotsim_run_firmware(const char *elf, const char *world, const char *options,
                          robotsim_result_t *r)
{
	locate();
	memset(r, 0, sizeof *r);
	r->exit_code = -1;
	char cmdline[2048], prof[700] = "", copy[600];
	if (!calibrated_copy(options, copy, sizeof copy))
		return -1;
	if (profile_now)
		snprintf(prof, sizeof prof, "--profile %s %s%s ", profile_now, copy[0] ? "--eeprom " : "",
		         copy);
	snprintf(cmdline, sizeof cmdline, "%s --firmware %s %s%s %s 2>&1", sim, elf, prof,
	         options ? options : "", world);
	FILE *p = popen(cmdline, "r");
	if (!p)
		return -1;
	char line[1024]; /* the longest: --robot-info's line */
	while (fgets(line, sizeof line, p)) {
		line[strcspn(line, "\n")] = '\0';
		if (strncmp(line, "result=", 7) == 0)
			snprintf(r->summary, sizeof r->summary, "%s", line);
		else if (strncmp(line, "stats:", 6) == 0)
			snprintf(r->stats, sizeof r->stats, "%s", line);
		else if (strlen(r->messages) + strlen(line) + 2 < sizeof r->messages)
			strcat(strcat(r->messages, line), "\n");
	}
	int status = pclose(p);
	if (copy[0])
		remove(copy);
	r->exit_code = (status >= 0 && (status & 0x7f) == 0) ? (status >> 8) & 0xff : -1;
	printf("  %-26s %-34s %s\n", strrchr(world, '/') ? strrchr(world, '/') + 1 : world,
	       options ? options : "", r->summary[0] ? r->summary : "(no summary line)");
	return robotsim_parse_summary(r->summary, r);
}

double robotsim_stat(const robotsim_result_t *r, const char *key)
{
	char pat[64];
	snprintf(pat, sizeof pat, " %s=", key);
	const char *p = strstr(r->stats, pat);
	return p ? atof(p + strlen(pat)) : -1.0;
}

int robotsim_begin(const char *name, const char *profile)
{
	name_now = name;
	profile_now = profile;
	limit_now = NULL;
	soft_failures = 0;
	first_soft[0] = '\0';
	for (size_t i = 0; known_limits[i].name; i++)
		if (strcmp(known_limits[i].name, name) == 0 &&
		    strcmp(known_limits[i].profile, profile) == 0)
			limit_now = known_limits[i].reason;
	if (limit_now && !ON_REFERENCE_BOARD) {
		printf("  -- %s (%s): not run on %s, a known limit on the atmega128\n", name, profile,
		       BOARD_NAME);
		profile_now = NULL;
		limit_now = NULL;
		name_now = NULL;
		return 0;
	}
	for (size_t i = 0; board_limits[i].name; i++)
		if (strcmp(board_limits[i].name, name) == 0 &&
		    strcmp(board_limits[i].profile, profile) == 0)
			limit_now = board_limits[i].reason;
	printf("  -- %s (%s)%s\n", name, profile, limit_now ? ", a known limit" : "");
	return 1;
}

int robotsim_ran(const robotsim_result_t *r)
{
	int e = r->exit_code;
	return r->summary[0] && (e == 0 || e == 1 || e == 2 || e == 4 || e == 5);
}

void robotsim_end(void)
{
	if (limit_now) {
		if (soft_failures == 0)
			testlib_fail(__FILE__, __LINE__,
			             "%s (%s) is listed as a known limit but passes on %s: remove it "
			             "from the list (test/host/robotsim_run.c) and the README",
			             name_now, profile_now, BOARD_NAME);
		else
			printf("known limit: %s (%s): %s [%s]\n", name_now, profile_now, limit_now, first_soft);
	}
	profile_now = NULL;
	limit_now = NULL;
	name_now = NULL;
}

void robotsim_in_profiles(const char *name, void (*body)(void))
{
	if (robotsim_begin(name, "ideal")) {
		body();
		robotsim_end();
	}
	if (robotsim_begin(name, "real")) {
		body();
		robotsim_end();
	}
}

void robotsim_expect_failed(const char *file, int line, const char *fmt, ...)
{
	char msg[512];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(msg, sizeof msg, fmt, ap);
	va_end(ap);
	if (limit_now) {
		if (soft_failures++ == 0)
			snprintf(first_soft, sizeof first_soft, "%s", msg);
		return;
	}
	testlib_fail(file, line, "%s%s%s%s", profile_now ? "[" : "", profile_now ? profile_now : "",
	             profile_now ? "] " : "", msg);
}

int robotsim_write_file(const char *path, const char *text)
{
	char dir[512];
	snprintf(dir, sizeof dir, "%s", path);
	char *slash = strrchr(dir, '/');
	if (slash) {
		*slash = '\0';
		char cmd[600];
		snprintf(cmd, sizeof cmd, "mkdir -p '%s'", dir);
		if (system(cmd) != 0) {
			CHECK_MSG(0, "cannot make %s", dir);
			return -1;
		}
	}
	FILE *f = fopen(path, "w");
	CHECK_MSG(f != NULL, "cannot write %s", path);
	if (!f)
		return -1;
	fputs(text, f);
	return fclose(f) == 0 ? 0 : -1;
}

const char *robotsim_slurp(const char *path)
{
	static char buf[1 << 21];
	buf[0] = '\0';
	FILE *f = fopen(path, "r");
	if (!f)
		return buf;
	size_t n = fread(buf, 1, sizeof buf - 1, f);
	buf[n] = '\0';
	fclose(f);
	return buf;
}

int robotsim_count(const char *hay, const char *needle)
{
	int n = 0;
	for (const char *p = hay; (p = strstr(p, needle)); p++)
		n++;
	return n;
}
