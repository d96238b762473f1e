/*
 * cmd.c: the command parser and executor of cmd.h.
 *
 * A line is split into at most CMD_WORDS words in place; each command checks its word count,
 * parses every number into locals, checks every range, and only then writes the state, so
 * that a refused line changes nothing. Numbers are parsed into thousandths of the link's
 * unit (int32, |value| <= 1e9), then rounded once to the firmware's units (mm, cdeg, Q8);
 * settings (get/set) are converted, checked and stored by settings.c. Tables and strings
 * live in program memory on the AVR.
 */
#include "cmd.h"

#include <stddef.h>

#include "compiler.h"
#include "fixmath.h"
#include "link_text.h"

#define CMD_WORDS     4           /* the longest commands: pose X Y H, goal X Y TOL */
#define NUM_MAX_MILLI 1000000000L /* |number| <= 1e6 units, in thousandths */

enum { LINE_LONG = 1, LINE_BAD_BYTE = 2 };

/* ---- Words and numbers -------------------------------------------------------------------- */

typedef struct {
	char *w[CMD_WORDS];
	uint8_t n;
	uint8_t extra; /* more words than CMD_WORDS */
} words_t;

static uint8_t is_space(char c)
{
	return c == ' ' || c == '\t';
}

static void split(char *s, words_t *w)
{
	w->n = 0;
	w->extra = 0;
	for (;;) {
		while (is_space(*s))
			s++;
		if (*s == '\0')
			return;
		if (w->n == CMD_WORDS) {
			w->extra = 1;
			return;
		}
		w->w[w->n++] = s;
		while (*s != '\0' && !is_space(*s))
			s++;
		if (*s == '\0')
			return;
		*s++ = '\0';
	}
}

/* Case-insensitive equality of a word and a lower-case keyword in program memory. */
static uint8_t word_is(const char *w, const FLASH char *k)
{
	for (;; w++, k++) {
		char c = *w;
		if (c >= 'A' && c <= 'Z')
			c = (char)(c + ('a' - 'A'));
		if (c != *k)
			return 0;
		if (c == '\0')
			return 1;
	}
}

typedef enum { NUM_OK = 0, NUM_BAD, NUM_RANGE } num_status_t;

/* Parses [+-]digits[.digits] into thousandths ("milli"), rounded half away from zero at
 * the fourth decimal. One rounding here and one to the stored unit (mm, cdeg) never round
 * twice at the stored unit's resolution. */
static NOINLINE num_status_t parse_milli(const char *s, int32_t *out)
{
	uint8_t neg = 0, digits = 0, big = 0;
	int32_t v = 0;
	if (*s == '+' || *s == '-')
		neg = (*s++ == '-');
	for (; *s >= '0' && *s <= '9'; s++, digits++) {
		if (v > NUM_MAX_MILLI / 10)
			big = 1;
		else
			v = v * 10 + (*s - '0');
	}
	if (v > NUM_MAX_MILLI / 1000)
		big = 1;
	else
		v *= 1000;
	if (*s == '.') {
		s++;
		int16_t place = 100; /* weight of the next decimal; 0: the rounding digit */
		for (; *s >= '0' && *s <= '9'; s++, digits++) {
			uint8_t d = (uint8_t)(*s - '0');
			if (place > 0)
				v += place * d;
			else if (place == 0 && d >= 5)
				v += 1;
			place = (place > 1) ? (int16_t)(place / 10) : (int16_t)(place - 1);
		}
	}
	if (*s != '\0' || digits == 0)
		return NUM_BAD;
	if (big || v > NUM_MAX_MILLI)
		return NUM_RANGE;
	*out = neg ? -v : v;
	return NUM_OK;
}

/* m / d rounded half away from zero (d > 0). */
static NOINLINE int32_t round_div(int32_t m, int32_t d)
{
	return (m >= 0) ? (m + d / 2) / d : -((-m + d / 2) / d);
}

/* ---- Replies -------------------------------------------------------------------------------- */

typedef enum {
	E_UNKNOWN_COMMAND,
	E_MISSING,
	E_EXTRA,
	E_BAD_NUMBER,
	E_RANGE,
	E_LONG,
	E_BAD_BYTE,
	E_OVERRUN,
	E_NO_GOAL,
	E_UNKNOWN_NAME,
	/* settings_err_t's, in its order from SETTINGS_ERR_VMIN_VMAX (see settings_error()) */
	E_VMIN_VMAX,
	E_STOP_SLOW,
	E_BEARINGS,
	E_ENCODER,
	E_BUSY,
	E_DRIVING,
	E_COUNT
} err_t;

static const FLASH char e_unknown_command[] = "unknown-command";
static const FLASH char e_missing[] = "missing-argument";
static const FLASH char e_extra[] = "extra-argument";
static const FLASH char e_bad_number[] = "bad-number";
static const FLASH char e_range[] = "out-of-range";
static const FLASH char e_long[] = "line-too-long";
static const FLASH char e_bad_byte[] = "bad-byte";
static const FLASH char e_overrun[] = "overrun";
static const FLASH char e_no_goal[] = "no-goal";
static const FLASH char e_unknown_name[] = "unknown-name";
static const FLASH char e_vmin_vmax[] = "vmin-above-vmax";
static const FLASH char e_stop_slow[] = "stop-not-below-slow";
static const FLASH char e_bearings[] = "bearings-out-of-order";
static const FLASH char e_encoder[] = "encoder-too-coarse";
static const FLASH char e_busy[] = "busy";
static const FLASH char e_driving[] = "driving";
static const FLASH char *const FLASH err_names[E_COUNT] = {
	e_unknown_command, e_missing, e_extra,   e_bad_number,   e_range,     e_long,
	e_bad_byte,        e_overrun, e_no_goal, e_unknown_name, e_vmin_vmax, e_stop_slow,
	e_bearings,        e_encoder, e_busy,    e_driving,
};
_Static_assert(SETTINGS_ERR_BUSY - SETTINGS_ERR_VMIN_VMAX == E_BUSY - E_VMIN_VMAX,
               "settings_err_t and err_t list the rules in the same order");

static uint8_t reply_err(cmd_t *c, link_text_t *t, err_t e)
{
	c->bad_lines++;
	link_text_reset(t);
	link_text_str(t, LINK_STR("err "));
	link_text_str(t, err_names[e]);
	return t->len;
}

/* The link's reason for a settings_err_t (not SETTINGS_OK). */
static err_t settings_error(settings_err_t e)
{
	if (e == SETTINGS_ERR_RANGE)
		return E_RANGE;
	if (e == SETTINGS_ERR_BAD_NUMBER)
		return E_BAD_NUMBER;
	return (err_t)(E_VMIN_VMAX + (e - SETTINGS_ERR_VMIN_VMAX));
}

/* The setting called w, or -1 (none without a navigation bound). */
static NOINLINE int8_t find_setting(const char *w)
{
	if (!settings.nav)
		return -1;
	for (uint8_t i = 0; i < SETTINGS_COUNT; i++)
		if (word_is(w, settings_name(i)))
			return (int8_t)i;
	return -1;
}

/* The events a settings change asks the main loop for. */
static uint8_t settings_events(uint8_t effects)
{
	return (uint8_t)(CMD_EV_SETTINGS |
	                 ((effects & SETTINGS_EFFECT_TELEMETRY) ? CMD_EV_TELEMETRY : 0) |
	                 ((effects & SETTINGS_EFFECT_TEMPERATURE) ? CMD_EV_TEMPERATURE : 0));
}

/* ---- Commands ------------------------------------------------------------------------------- */

/* Kinds of argument: range in thousandths of the link's unit, and the divisor to the stored
 * unit (negative: the value must be a whole number of link units). */
enum { A_XY, A_DEG, A_TOL, A_HZ, A_VALUE, A_NAME };
typedef struct {
	int32_t lo, hi;
	int16_t div;
} kind_t;
static const FLASH kind_t kinds[A_NAME] = {
	[A_XY] = { -LINK_COORD_MAX_CM * 1000L, LINK_COORD_MAX_CM * 1000L, 100 }, /* cm -> mm */
	[A_DEG] = { -360000L, 360000L, 10 }, /* |deg| <= 360 -> cdeg */
	[A_TOL] = { LINK_GOAL_TOL_MIN_CM * 1000L, LINK_GOAL_TOL_MAX_CM * 1000L, 100 }, /* cm -> mm */
	[A_HZ] = { 0, TELEMETRY_MAX_HZ * 1000L, -1000 }, /* whole lines/s */
	[A_VALUE] = { -10000000L, 10000000L, 1 },        /* a setting: |.| <= 1e4, see set */
};

enum {
	C_POSE,
	C_GOAL,
	C_GO,
	C_STOP,
	C_STATUS,
	C_LINK,
	C_TELEMETRY,
	C_GET,
	C_SET,
	C_SAVE,
	C_DEFAULTS,
	C_CALIBRATE,
	C_SELFTEST,
	C_HELP,
	C_COUNT
};

typedef struct {
	const FLASH char *name;
	uint8_t min, max;        /* words after the command */
	uint8_t kind[3];         /* of each argument */
	const FLASH char *usage; /* its arguments and what it does, for help */
} command_t;

static const FLASH char c_pose[] = "pose", c_goal[] = "goal", c_go[] = "go", c_stop[] = "stop",
						c_status[] = "status", c_link[] = "link", c_telemetry[] = "telemetry",
						c_get[] = "get", c_set[] = "set", c_save[] = "save",
						c_defaults[] = "defaults", c_calibrate[] = "calibrate",
						c_selftest[] = "selftest", c_help[] = "help";
static const FLASH char u_pose[] = " X Y H: set the odometry (cm, cm, deg)";
static const FLASH char u_goal[] = " X Y [TOL]: set the goal (cm)";
static const FLASH char u_go[] = ": drive to the goal";
static const FLASH char u_stop[] = ": stop now";
static const FLASH char u_status[] = ": state, pose, goal";
static const FLASH char u_link[] = ": the link's counters";
static const FLASH char u_telemetry[] = " HZ [plot]: telemetry lines a second (0-10)";
static const FLASH char u_get[] = " [NAME]: a setting; all of them as set lines";
static const FLASH char u_set[] = " NAME VALUE: change a setting (RAM)";
static const FLASH char u_save[] = ": settings to EEPROM";
static const FLASH char u_defaults[] = ": built-in settings (RAM)";
static const FLASH char u_calibrate[] =
		" motors | irK CM: motors (wheels up); ranger K, white target at CM";
static const FLASH char u_selftest[] = " watchdog: stall; expect a reset";
static const FLASH char u_help[] = ": this list";
static const FLASH command_t commands[C_COUNT] = {
	[C_POSE] = { c_pose, 3, 3, { A_XY, A_XY, A_DEG }, u_pose },
	[C_GOAL] = { c_goal, 2, 3, { A_XY, A_XY, A_TOL }, u_goal },
	[C_GO] = { c_go, 0, 0, { 0 }, u_go },
	[C_STOP] = { c_stop, 0, 0, { 0 }, u_stop },
	[C_STATUS] = { c_status, 0, 0, { 0 }, u_status },
	[C_LINK] = { c_link, 0, 0, { 0 }, u_link },
	[C_TELEMETRY] = { c_telemetry, 1, 2, { A_HZ, A_NAME }, u_telemetry }, /* telemetry HZ [plot] */
	[C_GET] = { c_get, 0, 1, { A_NAME }, u_get },
	[C_SET] = { c_set, 2, 2, { A_NAME, A_VALUE }, u_set },
	[C_SAVE] = { c_save, 0, 0, { 0 }, u_save },
	[C_DEFAULTS] = { c_defaults, 0, 0, { 0 }, u_defaults },
	[C_CALIBRATE] = { c_calibrate, 1, 2, { A_NAME, A_VALUE }, u_calibrate },
	[C_SELFTEST] = { c_selftest, 1, 1, { A_NAME }, u_selftest },
	[C_HELP] = { c_help, 0, 0, { 0 }, u_help },
};

static const FLASH char k_x[] = "x", k_y[] = "y", k_h[] = "h", k_tol[] = "tol",
						k_watchdog[] = "watchdog", k_motors[] = "motors", k_plot[] = "plot";

/* cmd_t.more: 0 nothing owed; 1..SETTINGS_COUNT the next `get` line is setting more - 1;
 * MORE_HELP + k the next `help` line is command k. */
#define MORE_HELP 0x80u

/* " n=N": how many lines follow an answer. */
static void put_count(link_text_t *t, uint8_t n)
{
	link_text_key(t, LINK_STR("n"));
	link_text_uint(t, n);
}

/* calibrate irK CM (w->w[1] is not "motors"): infrared ranger K's reading now, of a white
 * target at CM, calibrates it (ir_bank_calibrate_at); the answer shows its calibration as
 * the settings do. cm_milli: CM in thousandths. */
static NOINLINE uint8_t calibrate_ir(cmd_t *c, const words_t *w, int32_t cm_milli, link_text_t *t)
{
	const char *name = w->w[1];
	if ((name[0] | 0x20) != 'i' || (name[1] | 0x20) != 'r' || name[2] < '0' ||
	    name[2] >= '0' + IR_COUNT || name[3] != '\0')
		return reply_err(c, t, E_UNKNOWN_NAME);
	if (w->n < 3)
		return reply_err(c, t, E_MISSING);
	if (cm_milli % 1000)
		return reply_err(c, t, E_BAD_NUMBER);
	if (settings_busy(&settings))
		return reply_err(c, t, E_BUSY);
	uint8_t k = (uint8_t)(name[2] - '0');
	if (cm_milli < 0 || cm_milli > 255000L ||
	    !ir_bank_calibrate_at(&ir_rangers, k, (uint8_t)(cm_milli / 1000)))
		return reply_err(c, t, E_RANGE);
	link_text_char(t, ' ');
	link_text_str(t, name);
	for (uint8_t i = 0; i < 2; i++) {
		uint8_t id = (uint8_t)(SET_IR0_V80 + 2 * k + i);
		link_text_char(t, ' ');
		settings_put_name(t, id);
		link_text_char(t, '=');
		settings_put_value(t, &settings, id);
	}
	return t->len;
}

/* The command a line's first word names, or C_COUNT. */
static uint8_t find_command(const char *word)
{
	uint8_t cmd = 0;
	while (cmd < C_COUNT && !word_is(word, commands[cmd].name))
		cmd++;
	return cmd;
}

/* The word count and every number of command d, into v[] in the firmware's units; E_COUNT
 * when all are good, else the reason to refuse the line (which then changes nothing). */
static err_t parse_args(const FLASH command_t *d, const words_t *w, int32_t v[3])
{
	uint8_t args = (uint8_t)(w->n - 1);
	if (args < d->min)
		return E_MISSING;
	if (w->extra || args > d->max)
		return E_EXTRA;
	for (uint8_t i = 0; i < args; i++) {
		uint8_t k = d->kind[i];
		if (k == A_NAME)
			continue;
		const FLASH kind_t *kd = &kinds[k];
		int16_t div = kd->div;
		num_status_t ns = parse_milli(w->w[i + 1], &v[i]);
		if (ns != NUM_OK)
			return ns == NUM_BAD ? E_BAD_NUMBER : E_RANGE;
		if (v[i] < kd->lo || v[i] > kd->hi)
			return E_RANGE;
		if (div < 0) {
			div = (int16_t)-div;
			if (v[i] % div)
				return E_BAD_NUMBER;
		}
		v[i] = round_div(v[i], div);
	}
	return E_COUNT;
}

/* Each command's work after "ok NAME", given its checked numbers v[]: the answer's length,
 * or reply_err()'s. */

static uint8_t do_pose(cmd_t *c, const int32_t v[3], link_text_t *t)
{
	int16_t h = fx_wrap_cdeg(v[2]);
	c->hooks->set_pose(v[0], v[1], h);
	link_text_mm(t, k_x, v[0]);
	link_text_mm(t, k_y, v[1]);
	link_text_cdeg(t, k_h, h);
	return t->len;
}

static uint8_t do_goal(cmd_t *c, nav_t *nav, const int32_t v[3], link_text_t *t)
{
	if (!nav)
		return reply_err(c, t, E_NO_GOAL);
	nav_set_goal(nav, v[0], v[1], (uint16_t)v[2]);
	link_text_mm(t, k_x, v[0]);
	link_text_mm(t, k_y, v[1]);
	link_text_mm(t, k_tol, nav->goal_tol_mm);
	return t->len;
}

/* go (run = 1) or stop: the main loop starts or stops the robot (CMD_EV_RUN). */
static uint8_t do_run(cmd_t *c, nav_t *nav, uint8_t run, link_text_t *t)
{
	if (run && (!nav || !nav->has_goal))
		return reply_err(c, t, E_NO_GOAL);
	if (run && settings_busy(&settings))
		return reply_err(c, t, E_BUSY);
	c->st.run = run;
	c->st.events |= CMD_EV_RUN;
	return t->len;
}

/* link: the link's counters. */
static uint8_t do_link(cmd_t *c, const cmd_status_t *s, link_text_t *t)
{
	link_text_key(t, LINK_STR("txdrop"));
	link_text_uint(t, s->tx_dropped);
	link_text_key(t, LINK_STR("rxlost"));
	link_text_uint(t, s->rx_lost);
	link_text_key(t, LINK_STR("bad"));
	link_text_uint(t, c->bad_lines);
	return t->len;
}

/* status: state, pose and goal. */
static uint8_t do_status(const nav_t *nav, const cmd_status_t *s, link_text_t *t)
{
	link_text_key(t, LINK_STR("st"));
	link_text_str(t, nav_state_name(s->nav_state));
	link_text_mm(t, k_x, s->pose.x_mm);
	link_text_mm(t, k_y, s->pose.y_mm);
	link_text_cdeg(t, k_h, s->pose.heading_cdeg);
	if (nav && nav->has_goal) {
		link_text_mm(t, LINK_STR("gx"), nav->goal_x_mm);
		link_text_mm(t, LINK_STR("gy"), nav->goal_y_mm);
	} else {
		link_text_str(t, LINK_STR(" gx=- gy=-"));
	}
	link_text_key(t, LINK_STR("why"));
	link_text_hex(t, s->nav_why, 4);
	return t->len;
}

/* status and link take the robot's figures when they run (the hooks' report). */
static uint8_t do_report(cmd_t *c, nav_t *nav, uint8_t cmd, link_text_t *t)
{
	cmd_status_t s;
	c->hooks->report(&s);
	return cmd == C_LINK ? do_link(c, &s, t) : do_status(nav, &s, t);
}

/* telemetry HZ [plot]: the rate is a setting (saved by save); plot is for this run only. */
static uint8_t do_telemetry(cmd_t *c, const words_t *w, const int32_t v[3], link_text_t *t)
{
	uint8_t plot = (uint8_t)(w->n == 3);
	if (plot && !word_is(w->w[2], k_plot))
		return reply_err(c, t, E_UNKNOWN_NAME);
	uint8_t effects;
	settings_err_t e = settings_set_milli(&settings, SET_TELEMETRY, v[0] * 1000, &effects);
	if (e != SETTINGS_OK)
		return reply_err(c, t, settings_error(e));
	c->st.telemetry_plot = plot;
	c->st.events |= settings_events(effects);
	link_text_char(t, ' ');
	link_text_uint(t, settings.telemetry_hz);
	if (plot) {
		link_text_char(t, ' ');
		link_text_str(t, k_plot);
	}
	return t->len;
}

/* get [NAME] and set NAME VALUE: the setting as `NAME=VALUE`; get alone owes every setting
 * as the line that would set it (cmd_more_put()). */
static uint8_t do_setting(cmd_t *c, uint8_t cmd, const words_t *w, const int32_t v[3],
                          link_text_t *t)
{
	if (w->n == 1) {
		put_count(t, SETTINGS_COUNT);
		c->more = 1;
		return t->len;
	}
	int8_t id = find_setting(w->w[1]);
	if (id < 0)
		return reply_err(c, t, E_UNKNOWN_NAME);
	if (cmd == C_SET) {
		uint8_t effects;
		settings_err_t e = settings_set_milli(&settings, (uint8_t)id, v[1], &effects);
		if (e != SETTINGS_OK)
			return reply_err(c, t, settings_error(e));
		c->st.events |= settings_events(effects);
	}
	link_text_char(t, ' ');
	settings_put_name(t, (uint8_t)id);
	link_text_char(t, '=');
	settings_put_value(t, &settings, (uint8_t)id);
	return t->len;
}

static uint8_t do_save(cmd_t *c, const nav_t *nav, link_text_t *t)
{
	if (!nav || settings_save_start(&settings) != SETTINGS_OK)
		return reply_err(c, t, E_BUSY);
	return t->len;
}

static uint8_t do_defaults(cmd_t *c, const nav_t *nav, link_text_t *t)
{
	uint8_t effects;
	if (!nav || settings_defaults(&settings, &effects) != SETTINGS_OK)
		return reply_err(c, t, E_BUSY);
	c->st.events |= settings_events(effects);
	return t->len;
}

/* calibrate motors (wheels lifted, the robot at rest) or calibrate irK CM. */
static uint8_t do_calibrate(cmd_t *c, const nav_t *nav, const words_t *w, const int32_t v[3],
                            link_text_t *t)
{
	if (!word_is(w->w[1], k_motors))
		return calibrate_ir(c, w, v[1], t);
	if (w->n > 2)
		return reply_err(c, t, E_EXTRA);
	if (!nav || settings_busy(&settings))
		return reply_err(c, t, E_BUSY);
	if (nav_running(nav))
		return reply_err(c, t, E_DRIVING);
	settings.flags |= SETTINGS_F_CALIBRATING; /* busy from now on */
	c->st.events |= CMD_EV_CALIBRATE;
	link_text_char(t, ' ');
	link_text_str(t, k_motors);
	return t->len;
}

static uint8_t do_selftest(cmd_t *c, const words_t *w, link_text_t *t)
{
	if (!word_is(w->w[1], k_watchdog))
		return reply_err(c, t, E_UNKNOWN_NAME);
	c->st.events |= CMD_EV_SELFTEST_WATCHDOG;
	link_text_char(t, ' ');
	link_text_str(t, k_watchdog);
	return t->len;
}

/* One command line, split into words: find the command, check its words and numbers, then
 * answer "ok NAME ..." and do it. */
static NOINLINE uint8_t run(cmd_t *c, words_t *w, link_text_t *t)
{
	nav_t *nav = settings.nav;
	uint8_t cmd = find_command(w->w[0]);
	if (cmd == C_COUNT)
		return reply_err(c, t, E_UNKNOWN_COMMAND);
	const FLASH command_t *d = &commands[cmd];
	int32_t v[3] = { 0, 0, 0 };
	err_t e = parse_args(d, w, v);
	if (e != E_COUNT)
		return reply_err(c, t, e);

	link_text_str(t, LINK_STR("ok "));
	link_text_str(t, d->name);
	switch (cmd) {
	case C_POSE:
		return do_pose(c, v, t);
	case C_GOAL:
		return do_goal(c, nav, v, t);
	case C_GO:
	case C_STOP:
		return do_run(c, nav, (uint8_t)(cmd == C_GO), t);
	case C_STATUS:
	case C_LINK:
		return do_report(c, nav, cmd, t);
	case C_TELEMETRY:
		return do_telemetry(c, w, v, t);
	case C_GET:
	case C_SET:
		return do_setting(c, cmd, w, v, t);
	case C_SAVE:
		return do_save(c, nav, t);
	case C_DEFAULTS:
		return do_defaults(c, nav, t);
	case C_CALIBRATE:
		return do_calibrate(c, nav, w, v, t);
	case C_SELFTEST:
		return do_selftest(c, w, t);
	default: /* C_HELP */
		put_count(t, C_COUNT);
		c->more = MORE_HELP;
		return t->len;
	}
}

uint8_t cmd_more_put(const cmd_t *c, link_text_t *t)
{
	uint8_t m = c->more;
	if (m == 0)
		return 0;
	if (m >= MORE_HELP) {
		const FLASH command_t *d = &commands[m - MORE_HELP];
		link_text_str(t, LINK_STR("help: "));
		link_text_str(t, d->name);
		link_text_str(t, d->usage);
	} else {
		link_text_str(t, LINK_STR("set "));
		settings_put_name(t, (uint8_t)(m - 1));
		link_text_char(t, ' ');
		settings_put_value(t, &settings, (uint8_t)(m - 1));
	}
	return t->len;
}

void cmd_more_sent(cmd_t *c)
{
	uint8_t m = c->more;
	if (m == 0)
		return;
	m++;
	if (m == MORE_HELP + C_COUNT || m == SETTINGS_COUNT + 1)
		m = 0;
	c->more = m;
}

/* ---- Lines ---------------------------------------------------------------------------------- */

void cmd_init(cmd_t *c, const FLASH cmd_hooks_t *hooks)
{
	c->st.events = 0;
	c->st.run = 0;
	c->st.telemetry_plot = 0;
	c->len = 0;
	c->flags = 0;
	c->bad_lines = 0;
	c->more = 0;
	c->line[0] = '\0';
	c->hooks = hooks;
}

/* Executes c->line (len characters) with what is known about it (flags); the answer goes
 * to t. */
static uint8_t finish_line(cmd_t *c, link_text_t *t)
{
	uint8_t flags = c->flags;
	c->line[c->len] = '\0';
	c->len = 0;
	c->flags = 0;
	if (flags & LINE_LONG)
		return reply_err(c, t, E_LONG);
	if (flags & LINE_BAD_BYTE)
		return reply_err(c, t, E_BAD_BYTE);
	words_t w;
	split(c->line, &w);
	if (w.n == 0)
		return 0; /* blank line: nothing to answer */
	return run(c, &w, t);
}

/* The receiver's events: each ends the line. What came of the line before the event is
 * part of what it reports, so it is dropped. */
static uint8_t receiver_event(cmd_t *c, int16_t event, link_text_t *t)
{
	if (event != CMD_LOST && event != CMD_STOP)
		return 0; /* not a byte, not an event: nothing received */
	c->len = 0;
	c->flags = 0;
	if (event == CMD_LOST)
		return reply_err(c, t, E_OVERRUN);
	const FLASH char *s = LINK_STR("stop");
	while ((c->line[c->len] = *s++) != '\0')
		c->len++;
	return finish_line(c, t);
}

uint8_t cmd_feed_text(cmd_t *c, int16_t byte, link_text_t *t)
{
	if (byte < 0)
		return receiver_event(c, byte, t);
	if (byte == '\r')
		return 0;
	if (byte == '\n')
		return finish_line(c, t);
	if ((byte < 0x20 && byte != '\t') || byte > 0x7E) {
		c->flags |= LINE_BAD_BYTE;
		return 0;
	}
	if (c->len >= CMD_LINE_MAX) {
		c->flags |= LINE_LONG;
		return 0;
	}
	c->line[c->len++] = (char)byte;
	return 0;
}

uint8_t cmd_feed(cmd_t *c, int16_t byte, char *reply, uint8_t size)
{
	if (byte != '\n' && byte >= 0)
		return cmd_feed_text(c, byte, NULL); /* no answer before the line's end */
	link_text_t t;
	link_text_init(&t, reply, size);
	return cmd_feed_text(c, byte, &t);
}

uint8_t cmd_execute(cmd_t *c, const char *line, char *reply, uint8_t size)
{
	c->len = 0;
	c->flags = 0;
	for (; *line != '\0'; line++)
		cmd_feed(c, (uint8_t)*line, reply, size);
	return cmd_feed(c, '\n', reply, size);
}
