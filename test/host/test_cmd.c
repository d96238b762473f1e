/*
 * Host tests of the command parser (src/link/cmd.c, README: command link): every good form with its exact
 * answer and effect; every malformed form refused with its reason and nothing changed (the
 * whole command state, the navigation and the settings compared); byte-level framing; the
 * lines that follow `get` and `help`.
 */
#include <stdlib.h>
#include <string.h>

#include "cmd.h"
#include "motor.h"
#include "settings.h"
#include "testlib.h"

typedef struct {
	cmd_t cmd;
	nav_t nav;
	cmd_status_t status;
	char reply[CMD_REPLY_MAX];
} fx_t;

/* The fixture whose status `status` and `link` report (one test at a time). */
static const fx_t *fx_reporting;

static void fx_report(cmd_status_t *s)
{
	*s = fx_reporting->status;
}

/* What `pose` set last (set_pose), and how many times it was called. */
static struct {
	int32_t x_mm, y_mm;
	int16_t h_cdeg;
	unsigned calls;
} fx_pose;

static void fx_set_pose(int32_t x_mm, int32_t y_mm, int16_t h_cdeg)
{
	fx_pose.x_mm = x_mm;
	fx_pose.y_mm = y_mm;
	fx_pose.h_cdeg = h_cdeg;
	fx_pose.calls++;
}

static const cmd_hooks_t fx_hooks = { fx_report, fx_set_pose };

static void fx_init(fx_t *f)
{
	memset(f, 0, sizeof *f);
	nav_init(&f->nav);
	settings_init(&settings, &f->nav);
	cmd_init(&f->cmd, &fx_hooks);
	fx_reporting = f;
	memset(&fx_pose, 0, sizeof fx_pose);
}

/* Everything a command may change, for "nothing changed" checks. */
typedef struct {
	cmd_state_t st;
	int32_t pose[3];
	unsigned pose_calls;
	nav_t nav;
	settings_t settings;
	motor_cal_t cal;
	uint8_t ir_cal[IR_COUNT][2];
} snap_t;

static void snap(const fx_t *f, snap_t *s)
{
	memset(s, 0, sizeof *s);
	memcpy(&s->st, &f->cmd.st, sizeof s->st);
	s->pose[0] = fx_pose.x_mm;
	s->pose[1] = fx_pose.y_mm;
	s->pose[2] = fx_pose.h_cdeg;
	s->pose_calls = fx_pose.calls;
	memcpy(&s->nav, &f->nav, sizeof s->nav);
	memcpy(&s->settings, &settings, sizeof s->settings);
	memcpy(&s->cal, &motor_cal, sizeof s->cal);
	for (int k = 0; k < IR_COUNT; k++) {
		s->ir_cal[k][0] = ir_rangers.s[k].cal_v80;
		s->ir_cal[k][1] = ir_rangers.s[k].cal_gain;
	}
}

static int same(const fx_t *f, const snap_t *s0)
{
	snap_t s;
	snap(f, &s);
	return memcmp(&s, s0, sizeof s) == 0;
}

/* The lines owed after the last answer (get, help), as the main loop would send them. */
static int more_lines(fx_t *f, char lines[][CMD_REPLY_MAX], int max)
{
	int n = 0;
	for (;;) {
		char buf[CMD_REPLY_MAX];
		link_text_t t;
		link_text_init(&t, buf, sizeof buf);
		if (!cmd_more_put(&f->cmd, &t))
			return n;
		CHECK(!t.overflow);
		if (n < max)
			snprintf(lines[n], CMD_REPLY_MAX, "%s", buf);
		n++;
		cmd_more_sent(&f->cmd);
		if (n > 100)
			return n;
	}
}

/* Feeds every byte of s; returns the last answer's length and leaves it in f->reply. */
static int feed(fx_t *f, const char *s, size_t len)
{
	int got = 0;
	f->reply[0] = '\0';
	char tmp[CMD_REPLY_MAX];
	for (size_t i = 0; i < len; i++) {
		uint8_t n = cmd_feed(&f->cmd, (uint8_t)s[i], tmp, sizeof tmp);
		if (n) {
			got = n;
			memcpy(f->reply, tmp, sizeof tmp);
		}
	}
	return got;
}

static int line(fx_t *f, const char *s)
{
	char buf[256];
	snprintf(buf, sizeof buf, "%.250s\n", s);
	return feed(f, buf, strlen(buf));
}

/* Sends a line and checks the exact answer. */
#define EXPECT(f, in, want)                                                                        \
	do {                                                                                           \
		line(f, in);                                                                               \
		CHECK_MSG(strcmp((f)->reply, want) == 0, "'%s' -> '%s', want '%s'", in, (f)->reply, want); \
	} while (0)

TEST(test_cmd_good_forms)
{
	fx_t f;
	fx_init(&f);
	CHECK_EQ(settings.telemetry_hz, TELEMETRY_DEFAULT_HZ);
	CHECK_EQ(f.cmd.st.events, 0);

	EXPECT(&f, "pose 12.5 -30 90", "ok pose x=12.5 y=-30.0 h=90.0");
	CHECK_EQ(fx_pose.x_mm, 125);
	CHECK_EQ(fx_pose.y_mm, -300);
	CHECK_EQ(fx_pose.h_cdeg, 9000);
	CHECK_EQ(fx_pose.calls, 1);
	CHECK_EQ(f.cmd.st.events, 0);
	EXPECT(&f, "pose -0.04 +0.05 -270", "ok pose x=0.0 y=0.1 h=90.0"); /* wrapped heading */
	CHECK_EQ(fx_pose.x_mm, 0);
	CHECK_EQ(fx_pose.y_mm, 1);
	CHECK_EQ(fx_pose.h_cdeg, 9000);
	EXPECT(&f, "pose 0 0 -180", "ok pose x=0.0 y=0.0 h=180.0");
	EXPECT(&f, "pose 10000 -10000 360", "ok pose x=10000.0 y=-10000.0 h=0.0");
	EXPECT(&f, "pose 1.234 2.345 3.456", "ok pose x=1.2 y=2.3 h=3.5");
	CHECK_EQ(fx_pose.h_cdeg, 346);
	CHECK_EQ(fx_pose.y_mm, 23); /* 23.45 mm: rounded once */
	EXPECT(&f, "pose 0.0049999 -0.00051 0.0049999", "ok pose x=0.0 y=0.0 h=0.0");
	EXPECT(&f, "pose 00000000000000000001 0 0", "ok pose x=1.0 y=0.0 h=0.0");

	EXPECT(&f, "go", "err no-goal");
	EXPECT(&f, "goal 100 50", "ok goal x=100.0 y=50.0 tol=10.0");
	CHECK_EQ(f.nav.goal_x_mm, 1000);
	CHECK_EQ(f.nav.goal_y_mm, 500);
	CHECK_EQ(f.nav.goal_tol_mm, NAV_GOAL_TOL_MM);
	CHECK_EQ(f.nav.has_goal, 1);
	EXPECT(&f, "goal -250.5 .5 2.5", "ok goal x=-250.5 y=0.5 tol=2.5");
	CHECK_EQ(f.nav.goal_tol_mm, 25);
	EXPECT(&f, "goal 0 0 1", "ok goal x=0.0 y=0.0 tol=1.0");
	EXPECT(&f, "goal 0 0 200", "ok goal x=0.0 y=0.0 tol=200.0");

	f.cmd.st.events = 0;
	EXPECT(&f, "go", "ok go");
	CHECK_EQ(f.cmd.st.run, 1);
	CHECK_EQ(f.cmd.st.events, CMD_EV_RUN);
	EXPECT(&f, "stop", "ok stop");
	CHECK_EQ(f.cmd.st.run, 0);

	EXPECT(&f, "telemetry 5", "ok telemetry 5");
	CHECK_EQ(settings.telemetry_hz, 5);
	CHECK(f.cmd.st.events & CMD_EV_TELEMETRY);
	EXPECT(&f, "telemetry 0", "ok telemetry 0");
	EXPECT(&f, "telemetry 10.00", "ok telemetry 10");
	EXPECT(&f, "get telemetry", "ok get telemetry=10");
	CHECK_EQ(f.cmd.st.telemetry_plot, 0);
	EXPECT(&f, "telemetry 10 PLOT", "ok telemetry 10 plot");
	CHECK_EQ(f.cmd.st.telemetry_plot, 1);
	EXPECT(&f, "telemetry 2 graph", "err unknown-name"); /* refused: nothing changes */
	CHECK_EQ(f.cmd.st.telemetry_plot, 1);
	CHECK_EQ(settings.telemetry_hz, 10);
	EXPECT(&f, "telemetry 3", "ok telemetry 3");
	CHECK_EQ(f.cmd.st.telemetry_plot, 0);

	EXPECT(&f, "help", "ok help n=14");
	char lines[64][CMD_REPLY_MAX];
	CHECK_EQ(more_lines(&f, lines, 64), 14);
	CHECK(strcmp(lines[0], "help: pose X Y H: set the odometry (cm, cm, deg)") == 0);
	CHECK(strcmp(lines[13], "help: help: this list") == 0);
	CHECK_EQ(more_lines(&f, lines, 64), 0);
	EXPECT(&f, "get vmax", "ok get vmax=25.0");
	EXPECT(&f, "get radius", "ok get radius=150.0");
	EXPECT(&f, "get reflex", "ok get reflex=10");
	EXPECT(&f, "get kp", "ok get kp=3.00");
	EXPECT(&f, "get wmax", "ok get wmax=120.0");
	f.cmd.st.events = 0;
	EXPECT(&f, "set vmax 20", "ok set vmax=20.0");
	CHECK_EQ(f.nav.params.v_max_mm_s, 200);
	CHECK_EQ(f.cmd.st.events, CMD_EV_SETTINGS);
	EXPECT(&f, "set radius 100.04", "ok set radius=100.0");
	CHECK_EQ(f.nav.params.search_radius_mm, 1000);
	EXPECT(&f, "set kp 2.5", "ok set kp=2.50");
	CHECK_EQ(f.nav.params.kp_q8, 640);
	EXPECT(&f, "set wmax 90", "ok set wmax=90.0");
	CHECK_EQ(f.nav.params.omega_max_cdeg_s, 9000);
	EXPECT(&f, "set reflex 0", "ok set reflex=0");
	EXPECT(&f, "set tol 5", "ok set tol=5.0");
	EXPECT(&f, "goal 1 2", "ok goal x=1.0 y=2.0 tol=5.0"); /* default tolerance follows */

	f.cmd.st.events = 0;
	EXPECT(&f, "selftest watchdog", "ok selftest watchdog");
	CHECK_EQ(f.cmd.st.events, CMD_EV_SELFTEST_WATCHDOG);

	/* Case, blanks and tabs. */
	EXPECT(&f, "  GoAl\t3   4  ", "ok goal x=3.0 y=4.0 tol=5.0");
	EXPECT(&f, "SET VMAX 30", "ok set vmax=30.0");
}

TEST(test_cmd_status_and_link)
{
	fx_t f;
	fx_init(&f);
	EXPECT(&f, "status", "ok status st=idle x=0.0 y=0.0 h=0.0 gx=- gy=- why=0000");
	f.status.pose.x_mm = -12345;
	f.status.pose.y_mm = 67;
	f.status.pose.heading_cdeg = -17995;
	f.status.nav_state = NAV_AVOIDING;
	f.status.nav_why = NAV_WHY_SIDE_CHOSEN | NAV_WHY_SLOW_OBST;
	line(&f, "goal 10 20");
	EXPECT(&f, "status", "ok status st=avoid x=-1234.5 y=6.7 h=-180.0 gx=10.0 gy=20.0 why=2004");
	f.status.tx_dropped = 3;
	f.status.rx_lost = 70;
	line(&f, "bogus");
	EXPECT(&f, "link", "ok link txdrop=3 rxlost=70 bad=1");
	/* The widest status answer fits in a reply buffer. */
	f.status.pose.x_mm = -100000;
	f.status.pose.y_mm = -100000;
	f.status.pose.heading_cdeg = -17999;
	f.status.nav_state = NAV_REACHED;
	f.status.nav_why = 0xFFFF;
	line(&f, "goal -10000 -10000");
	EXPECT(&f, "status",
	       "ok status st=reached x=-10000.0 y=-10000.0 h=-180.0 gx=-10000.0 gy=-10000.0 why=ffff");
}

/* Every malformed form: the reason, and nothing changed. */
TEST(test_cmd_malformed_lines_change_nothing)
{
	static const struct {
		const char *line, *reason;
	} bad[] = {
		{ "fly", "unknown-command" },
		{ "gox", "unknown-command" },
		{ "pose", "missing-argument" },
		{ "pose 1 2", "missing-argument" },
		{ "pose 1 2 3 4", "extra-argument" },
		{ "pose 1 2 3 4 5 6 7", "extra-argument" },
		{ "goal 1", "missing-argument" },
		{ "goal 1 2 3 4", "extra-argument" },
		{ "go now", "extra-argument" },
		{ "stop 1", "extra-argument" },
		{ "status x", "extra-argument" },
		{ "help me", "extra-argument" },
		{ "telemetry", "missing-argument" },
		{ "telemetry 1 plot 2", "extra-argument" },
		{ "telemetry 1 2", "unknown-name" },
		{ "telemetry 1 graph", "unknown-name" },
		{ "set vmax", "missing-argument" },
		{ "set", "missing-argument" },
		{ "set vmax 1 2", "extra-argument" },
		{ "get vmax x", "extra-argument" },
		{ "pose a 2 3", "bad-number" },
		{ "pose 1 2 3x", "bad-number" },
		{ "pose 1e3 2 3", "bad-number" },
		{ "pose 1..2 2 3", "bad-number" },
		{ "pose 1.2.3 2 3", "bad-number" },
		{ "pose - 2 3", "bad-number" },
		{ "pose + 2 3", "bad-number" },
		{ "pose . 2 3", "bad-number" },
		{ "pose --1 2 3", "bad-number" },
		{ "pose 0x10 2 3", "bad-number" },
		{ "pose 1,5 2 3", "bad-number" },
		{ "goal 1 2 a", "bad-number" },
		{ "telemetry 2.5", "bad-number" },
		{ "set vmax fast", "bad-number" },
		{ "pose 99999999999999999999 0 0", "out-of-range" },
		{ "pose 1000001 0 0", "out-of-range" },
		{ "pose 0 -99999999999999999999.5 0", "out-of-range" },
		{ "pose 10000.01 0 0", "out-of-range" },
		{ "pose 0 -10000.1 0", "out-of-range" },
		{ "pose 0 0 360.01", "out-of-range" },
		{ "pose 0 0 -361", "out-of-range" },
		{ "goal 10001 0", "out-of-range" },
		{ "goal 0 0 0", "out-of-range" },
		{ "goal 0 0 0.99", "out-of-range" },
		{ "goal 0 0 200.01", "out-of-range" },
		{ "goal 0 0 -5", "out-of-range" },
		{ "telemetry 11", "out-of-range" },
		{ "telemetry -1", "out-of-range" },
		{ "set vmax 51", "out-of-range" },
		{ "set vmax 4", "out-of-range" },
		{ "set vmax -20", "out-of-range" },
		{ "set vmin 30", "out-of-range" }, /* above the fault cap (12 cm/s) */
		{ "set vmin 12.1", "out-of-range" },
		{ "set counts 360.5", "bad-number" },
		{ "set bearing2 91", "out-of-range" },
		{ "set temp -40.1", "out-of-range" },
		{ "set wheel_l 9.99", "out-of-range" },
		{ "set deadband_r 50.1", "out-of-range" },
		{ "set ff_l 4.9", "out-of-range" },
		{ "set track 650.01", "out-of-range" },
		{ "save now", "extra-argument" },
		{ "defaults 1", "extra-argument" },
		{ "calibrate", "missing-argument" },
		{ "calibrate wheels", "unknown-name" },
		{ "set stop 100.5", "out-of-range" },
		{ "set kp 0", "out-of-range" },
		{ "set kp 20.01", "out-of-range" },
		{ "set wmax 301", "out-of-range" },
		{ "set radius 99999999", "out-of-range" },
		{ "set speed 3", "unknown-name" },
		{ "get speed", "unknown-name" },
		{ "set v 3", "unknown-name" },
		{ "selftest", "missing-argument" },
		{ "selftest motors", "unknown-name" },
		{ "selftest watchdog now", "extra-argument" },
	};
	fx_t f;
	fx_init(&f);
	line(&f, "pose 1 2 3");
	line(&f, "goal 4 5 6");
	line(&f, "telemetry 2");
	f.cmd.st.events = 0;
	snap_t s0;
	snap(&f, &s0);
	for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
		char want[64];
		snprintf(want, sizeof want, "err %s", bad[i].reason);
		uint16_t bad_before = f.cmd.bad_lines;
		line(&f, bad[i].line);
		CHECK_MSG(strcmp(f.reply, want) == 0, "'%s' -> '%s', want '%s'", bad[i].line, f.reply,
		          want);
		CHECK_MSG(same(&f, &s0), "'%s' changed something", bad[i].line);
		CHECK_EQ(f.cmd.bad_lines, bad_before + 1);
	}
	/* Each within its own range, but against the rules between settings: refused with the
	 * rule's name, whatever the defaults are. */
	static const struct {
		const char *first, *bad, *reason;
	} rule[] = {
		{ "set stop 50", "set slow 50", "stop-not-below-slow" },
		{ "set slow 60", "set stop 60", "stop-not-below-slow" },
		{ "set vmax 10", "set vmin 11", "vmin-above-vmax" },
		{ "set vmin 8", "set vmax 7.9", "vmin-above-vmax" },
		{ "set bearing1 -30", "set bearing1 -60", "bearings-out-of-order" },
		{ "set bearing3 30", "set bearing2 30", "bearings-out-of-order" },
		{ "set wheel_r 65", "set counts 99", "encoder-too-coarse" },
		{ "set counts 120", "set wheel_l 80", "encoder-too-coarse" },
	};
	for (size_t i = 0; i < sizeof rule / sizeof rule[0]; i++) {
		line(&f, rule[i].first);
		CHECK_MSG(strncmp(f.reply, "ok set ", 7) == 0, "'%s' -> '%s'", rule[i].first, f.reply);
		f.cmd.st.events = 0;
		snap(&f, &s0);
		char want[64];
		snprintf(want, sizeof want, "err %s", rule[i].reason);
		line(&f, rule[i].bad);
		CHECK_MSG(strcmp(f.reply, want) == 0, "'%s' -> '%s', want '%s'", rule[i].bad, f.reply,
		          want);
		CHECK_MSG(same(&f, &s0), "'%s' changed something", rule[i].bad);
	}
	/* Without a navigation bound, get/set have no names at all. */
	settings.nav = NULL;
	snap(&f, &s0);
	EXPECT(&f, "get vmax", "err unknown-name");
	EXPECT(&f, "goal 1 2", "err no-goal");
	CHECK(same(&f, &s0));
}

/* get without a name: every setting as the line that sets it; replayed, they restore the
 * settings exactly, whatever they were. */
TEST(test_cmd_get_dump_replays)
{
	fx_t f;
	fx_init(&f);
	static const char *const changes[] = {
		"set vmax 31.3",       "set vmin 4.4",         "set radius 123.4", "set margin 7.7",
		"set slow 77.7",       "set stop 22.2",        "set reflex 12",    "set kp 2.34",
		"set wmax 99.9",       "set tol 3.3",          "telemetry 4",      "set temp -12.5",
		"set wheel_l 64.37",   "set wheel_r 66.01",    "set track 151.23", "set counts 512",
		"set deadband_l 9.96", "set deadband_r 13.38", "set ff_l 47.3",    "set ff_r 150.7",
		"set bearing0 -70",    "set bearing1 -35",     "set bearing2 5",   "set bearing3 40",
		"set bearing4 88",     "set ir0_v80 350",      "set ir0_gain 1.1",
	};
	for (size_t i = 0; i < sizeof changes / sizeof changes[0]; i++) {
		line(&f, changes[i]);
		CHECK_MSG(strncmp(f.reply, "ok ", 3) == 0, "'%s' -> '%s'", changes[i], f.reply);
	}
	char want_n[32];
	snprintf(want_n, sizeof want_n, "ok get n=%d", SETTINGS_COUNT);
	EXPECT(&f, "get", want_n);
	char lines[64][CMD_REPLY_MAX];
	int n = more_lines(&f, lines, 64);
	CHECK_EQ(n, SETTINGS_COUNT);
	CHECK(strcmp(lines[0], "set vmax 31.3") == 0);
	CHECK(strcmp(lines[SET_TEMP], "set temp -12.5") == 0);
	CHECK(strcmp(lines[SET_DEADBAND_L], "set deadband_l 9.96") == 0);
	CHECK(strcmp(lines[SET_FF_R], "set ff_r 150.7") == 0);
	CHECK(strcmp(lines[SET_IR0_V80], "set ir0_v80 350") == 0);
	CHECK(strcmp(lines[SET_IR0_GAIN], "set ir0_gain 1.10") == 0);
	snap_t s0;
	snap(&f, &s0);
	EXPECT(&f, "defaults", "ok defaults");
	CHECK_EQ(f.nav.params.v_max_mm_s, NAV_V_MAX_MM_S);
	CHECK(!same(&f, &s0));
	for (int i = 0; i < n && i < 64; i++) {
		lines[i][CMD_LINE_MAX] = '\0';
		line(&f, lines[i]);
		CHECK_MSG(strncmp(f.reply, "ok set ", 7) == 0, "'%s' -> '%s'", lines[i], f.reply);
	}
	/* Everything back: the dump has every setting to its full resolution. (defaults set the
	 * drop-tail flag, which the comparison leaves out.) */
	settings.flags &= (uint8_t)~SETTINGS_F_DROP_TAIL;
	f.cmd.st.events = s0.st.events;
	CHECK(same(&f, &s0));
	/* A second get restarts the lines; a command between lines is answered as usual. */
	EXPECT(&f, "get", want_n);
	more_lines(&f, lines, 1);
	EXPECT(&f, "get vmin", "ok get vmin=4.4");
}

/* While a save or a calibration runs no setting changes and the robot does not start;
 * stop and the rest still work. */
TEST(test_cmd_busy)
{
	fx_t f;
	fx_init(&f);
	line(&f, "goal 100 0");
	EXPECT(&f, "save", "ok save");
	CHECK(settings_busy(&settings));
	snap_t s0;
	snap(&f, &s0);
	static const char *const refused[] = { "set vmax 20", "defaults",         "save",
		                                   "telemetry 2", "calibrate motors", "go" };
	for (size_t i = 0; i < sizeof refused / sizeof refused[0]; i++) {
		line(&f, refused[i]);
		CHECK_MSG(strcmp(f.reply, "err busy") == 0, "'%s' -> '%s'", refused[i], f.reply);
		CHECK(same(&f, &s0));
	}
	EXPECT(&f, "get vmax", "ok get vmax=25.0");
	EXPECT(&f, "stop", "ok stop");
	settings.save_pos = 0; /* as when the save has ended */
	EXPECT(&f, "calibrate motors", "ok calibrate motors");
	CHECK(f.cmd.st.events & CMD_EV_CALIBRATE);
	CHECK(settings.flags & SETTINGS_F_CALIBRATING);
	EXPECT(&f, "set ff_l 40", "err busy");
	EXPECT(&f, "go", "err busy");
	settings.flags &= (uint8_t)~SETTINGS_F_CALIBRATING;
	EXPECT(&f, "go", "ok go");
	nav_go(&f.nav); /* as the main loop does on go */
	EXPECT(&f, "calibrate motors", "err driving");
}

/* Framing: "\r" anywhere, empty and blank lines, over-long lines, garbage bytes, losses. */
TEST(test_cmd_line_framing)
{
	fx_t f;
	fx_init(&f);
	/* "\r" is ignored, wherever it is. */
	CHECK(feed(&f, "g\ro\r\n", 5) > 0);
	CHECK(strcmp(f.reply, "err no-goal") == 0);
	CHECK(feed(&f, "\r\r\rstop\r\r\n", 10) > 0);
	CHECK(strcmp(f.reply, "ok stop") == 0);
	/* Empty and blank lines: no answer, nothing changes, nothing counted. */
	snap_t st0;
	snap(&f, &st0);
	uint16_t bad0 = f.cmd.bad_lines;
	CHECK_EQ(feed(&f, "\n", 1), 0);
	CHECK_EQ(feed(&f, "\r\n", 2), 0);
	CHECK_EQ(feed(&f, "   \t  \n", 7), 0);
	CHECK(same(&f, &st0));
	CHECK_EQ(f.cmd.bad_lines, bad0);

	/* Exactly CMD_LINE_MAX characters is accepted; one more is refused whole, and the
	 * next line is read normally. */
	char ok_line[CMD_LINE_MAX + 2], long_line[CMD_LINE_MAX + 3];
	memset(ok_line, ' ', sizeof ok_line);
	memcpy(ok_line + CMD_LINE_MAX - 4, "stop\n", 5);
	CHECK(feed(&f, ok_line, CMD_LINE_MAX + 1) > 0);
	CHECK(strcmp(f.reply, "ok stop") == 0);
	memset(long_line, ' ', sizeof long_line);
	memcpy(long_line + CMD_LINE_MAX - 3, "stop\n", 5);
	CHECK(feed(&f, long_line, CMD_LINE_MAX + 2) > 0);
	CHECK(strcmp(f.reply, "err line-too-long") == 0);
	char huge[1000];
	memset(huge, 'x', sizeof huge);
	memcpy(huge + sizeof huge - 9, "\nstatus\n", 8);
	feed(&f, huge, sizeof huge - 1);
	CHECK(strncmp(f.reply, "ok status", 9) == 0);
	/* A good command at the end of an over-long line is not executed. */
	fx_init(&f);
	snap(&f, &st0);
	memset(huge, 'x', sizeof huge);
	memcpy(huge + 200, " goal 1 2\n", 10);
	feed(&f, huge, 210);
	CHECK(strcmp(f.reply, "err line-too-long") == 0);
	CHECK(same(&f, &st0));

	/* Non-printable bytes refuse the line; the next one is fine. */
	static const uint8_t garbage[] = { 0x00, 0x01, 0x07, 0x1B, 0x7F, 0x80, 0xC3, 0xFF };
	for (size_t i = 0; i < sizeof garbage; i++) {
		char l[16] = "goal 1 2";
		l[4] = (char)garbage[i];
		l[8] = '\n';
		feed(&f, l, 9);
		CHECK_MSG(strcmp(f.reply, "err bad-byte") == 0, "byte %02x -> '%s'", garbage[i], f.reply);
		CHECK(same(&f, &st0));
	}
	CHECK(feed(&f, "goal 1 2\n", 9) > 0);
	CHECK(strncmp(f.reply, "ok goal", 7) == 0);

	/* Input lost in a line, up to its end (the receiver's CMD_LOST): the line is refused at
	 * once, and the next one is parsed afresh. */
	fx_init(&f);
	snap(&f, &st0);
	feed(&f, "goal 1", 6);
	CHECK(cmd_feed(&f.cmd, CMD_LOST, f.reply, sizeof f.reply) > 0);
	CHECK(strcmp(f.reply, "err overrun") == 0);
	CHECK(same(&f, &st0));
	CHECK(feed(&f, "status\n", 7) > 0);
	CHECK(strncmp(f.reply, "ok status", 9) == 0);
	CHECK(cmd_feed(&f.cmd, CMD_LOST, f.reply, sizeof f.reply) > 0); /* at a line start too */
	CHECK(strcmp(f.reply, "err overrun") == 0);

	/* A stop line the receiver saw but could not keep (CMD_STOP), after the start of it that
	 * it did keep: one stop, answered as usual. */
	line(&f, "goal 1 2");
	line(&f, "go");
	CHECK_EQ(f.cmd.st.run, 1);
	f.cmd.st.events = 0;
	feed(&f, "st", 2);
	CHECK(cmd_feed(&f.cmd, CMD_STOP, f.reply, sizeof f.reply) > 0);
	CHECK(strcmp(f.reply, "ok stop") == 0);
	CHECK_EQ(f.cmd.st.run, 0);
	CHECK_EQ(f.cmd.st.events, CMD_EV_RUN);
	CHECK(line(&f, "status") > 0);
	CHECK(strncmp(f.reply, "ok status", 9) == 0);
	/* Any other negative value is no byte and no event: nothing happens. */
	snap(&f, &st0);
	feed(&f, "go", 2);
	CHECK_EQ(cmd_feed(&f.cmd, -1, f.reply, sizeof f.reply), 0);
	CHECK_EQ(cmd_feed(&f.cmd, -4, f.reply, sizeof f.reply), 0);
	CHECK(same(&f, &st0));
	CHECK(line(&f, "") > 0);
	CHECK(strcmp(f.reply, "ok go") == 0);
}

/* A flood of random bytes never crashes, never produces an answer that is neither "ok ..."
 * nor "err ...", never an answer longer than the buffer, and leaves the parser in sync. */
TEST(test_cmd_random_flood_stays_in_sync)
{
	fx_t f;
	fx_init(&f);
	srand(31337);
	int answers = 0;
	for (int i = 0; i < 200000; i++) {
		int r = rand() % 40;
		uint8_t b = (r == 0)   ? '\n'
		            : (r < 20) ? (uint8_t)(' ' + rand() % 95)
		                       : (uint8_t)(rand() % 256);
		char rep[CMD_REPLY_MAX];
		uint8_t n = cmd_feed(&f.cmd, b, rep, sizeof rep);
		if (n) {
			answers++;
			CHECK(n < CMD_REPLY_MAX && strlen(rep) == n);
			CHECK(strncmp(rep, "ok ", 3) == 0 || strncmp(rep, "err ", 4) == 0);
		}
	}
	CHECK(answers > 1000);
	CHECK(feed(&f, "\nstatus\n", 8) > 0);
	CHECK(strncmp(f.reply, "ok status", 9) == 0);
}

/* cmd_execute() is cmd_feed() over a line; a small reply buffer cuts, never overruns. */
TEST(test_cmd_execute_and_small_buffer)
{
	fx_t f;
	fx_init(&f);
	char rep[CMD_REPLY_MAX];
	CHECK(cmd_execute(&f.cmd, "goal 3 4", rep, sizeof rep) > 0);
	CHECK(strcmp(rep, "ok goal x=3.0 y=4.0 tol=10.0") == 0);
	CHECK_EQ(cmd_execute(&f.cmd, "", rep, sizeof rep), 0);
	char tiny[8];
	memset(tiny, 'Z', sizeof tiny);
	uint8_t n = cmd_execute(&f.cmd, "help", tiny, 6);
	CHECK_EQ(n, 5);
	CHECK(strcmp(tiny, "ok he") == 0);
	f.cmd.more = 0;
	CHECK(tiny[6] == 'Z' && tiny[7] == 'Z');
}

/* Every infrared ranger reads code for a whole window (three bursts, each filtered). */
static void ir_reads(uint8_t code)
{
	for (int i = 0; i < IR_FILTER_LEN; i++) {
		for (int k = 0; k < IR_COUNT; k++)
			ir_bank_store(&ir_rangers, (uint8_t)k, code);
		ir_bank_burst_done(&ir_rangers);
		ir_bank_update(&ir_rangers, 0, 0);
	}
}

/* calibrate irK CM: ranger K's reading now calibrates it; the answer is its settings. */
TEST(test_cmd_calibrate_infrared)
{
	fx_t f;
	fx_init(&f);
	ir_bank_init(&ir_rangers);
	EXPECT(&f, "calibrate ir0 80", "err out-of-range"); /* no reading yet */
	/* Ranger 0 reads 35 (0.35 V) at 80 cm, then 120 at 20 cm. */
	ir_reads(35);
	EXPECT(&f, "calibrate ir0 80", "ok calibrate ir0 ir0_v80=350 ir0_gain=1.00");
	ir_reads(120);
	EXPECT(&f, "CALIBRATE IR0 20", "ok calibrate IR0 ir0_v80=350 ir0_gain=1.06");
	CHECK_EQ(ir_rangers.s[0].cal_gain, 136); /* 128 x 90 / 85, rounded */
	EXPECT(&f, "get ir0_gain", "ok get ir0_gain=1.06");
	/* Refused, nothing changed. */
	snap_t s0;
	snap(&f, &s0);
	static const struct {
		const char *line, *reason;
	} bad[] = {
		{ "calibrate ir0", "missing-argument" },   { "calibrate ir0 20.5", "bad-number" },
		{ "calibrate ir0 33", "out-of-range" },    { "calibrate ir0 -20", "out-of-range" },
		{ "calibrate ir9 80", "unknown-name" },    { "calibrate irx 80", "unknown-name" },
		{ "calibrate ir00 80", "unknown-name" },   { "calibrate motors 5", "extra-argument" },
		{ "calibrate wheels 80", "unknown-name" },
	};
	for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
		char want[64];
		snprintf(want, sizeof want, "err %s", bad[i].reason);
		line(&f, bad[i].line);
		CHECK_MSG(strcmp(f.reply, want) == 0, "'%s' -> '%s', want '%s'", bad[i].line, f.reply,
		          want);
		CHECK_MSG(same(&f, &s0), "'%s' changed something", bad[i].line);
	}
}
