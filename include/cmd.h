/*
 * cmd.h: the command link's line parser and executor (README: command link). Portable, never blocks.
 *
 * Bytes go in one at a time (cmd_feed); a complete line is executed at once and its answer
 * comes back in the caller's buffer: "ok ..." or "err <reason>" (no line end: the caller
 * appends "\r\n"). Commands change a plain cmd_state_t, which the main loop applies
 * (cmd_state_t.events says what changed), the settings (settings.h: set, defaults, save,
 * telemetry), the navigation's goal (goal, through settings.nav) and, through the
 * application's hooks (cmd_hooks_t), the odometry's pose; `status` and `link` ask the hooks
 * for what they show. `get` without a name
 * and `help` answer with one line, then more lines that the main loop sends when the
 * transmit ring has room (cmd_more_put()).
 *
 * Lines: ASCII; "\r" is ignored anywhere; a line ends at "\n"; words are separated by spaces
 * or tabs; keywords are case-insensitive; empty and blank lines are ignored (no answer).
 * Numbers: optional sign, digits, optional point and digits ("12", "-0.5", "+3.", ".25");
 * kept to 0.001 (rounded half away from zero); magnitude at most 1e6. A line that is refused
 * changes nothing. Reasons:
 *   unknown-command   first word is not a command
 *   missing-argument  too few words;        extra-argument  too many
 *   bad-number        not a number (or a fraction where an integer is required)
 *   out-of-range      a number beyond its field's range, or too large to represent
 *   line-too-long     more than CMD_LINE_MAX characters (the whole line is dropped)
 *   bad-byte          a byte outside printable ASCII (0x20..0x7e) or tab
 *   overrun           input was lost by the receiver here, up to a line end (CMD_LOST)
 *   no-goal           go before any goal;   unknown-name  get/set/selftest of an unknown name,
 *                     or a telemetry mode other than plot
 *   busy              a save or a motor calibration is under way: settings stay as they are
 *                     and the robot does not start (a stop is always obeyed)
 *   driving           calibrate while driving to a goal: stop first
 *   vmin-above-vmax   set vmin above vmax, or vmax below vmin
 *   stop-not-below-slow  set stop at or above slow, or slow at or below stop
 *   bearings-out-of-order  a bearing not between its neighbours' (sensor 0 right .. 4 left)
 *   encoder-too-coarse  a wheel would travel more than 2.048 mm per encoder count
 *                     (wheel diameter x pi / counts)
 *
 * Commands (units of the link: cm, degrees, cm/s, degrees/s):
 *   pose X Y H        set odometry: X, Y in cm (|X|, |Y| <= 10000), H in degrees (-360..360)
 *   goal X Y [TOL]    set the goal (cm, |X|, |Y| <= 10000) and tolerance (1..200 cm; default:
 *                     parameter tol); does not start or stop driving
 *   go                drive to the goal          stop      stop driving
 *   status            ok st=STATE x= y= h= gx= gy= why=   (gx=- gy=- without a goal)
 *   link              ok txdrop= rxlost= bad=   (counters of the link)
 *   telemetry HZ [plot]  telemetry lines per second, 0 (off) .. TELEMETRY_MAX_HZ (the setting
 *                     `telemetry`: a save keeps it for the next boot); with plot as Teleplot
 *                     ">name:value" lines (telemetry.h; not saved)
 *   get NAME          ok get NAME=VALUE, in the link's units (settings.c has the table)
 *   get               ok get n=N, then N lines "set NAME VALUE": every setting, so that the
 *                     lines sent back restore them
 *   set NAME VALUE    change a setting, in RAM (ok set NAME=VALUE)
 *   save              write the settings to EEPROM (ok save at once; "saved bank=B seq=S"
 *                     when done, about half a second later)
 *   defaults          the built-in settings, in RAM only
 *   calibrate motors  wheels off the ground: measure each motor's dead band and full-duty
 *                     speed (ok at once; "calibrated ..." about 12 s later)
 *   calibrate irK CM  infrared ranger K (0..IR_COUNT-1) reads a flat white target at CM cm
 *                     now: at 80 its code there, at another distance of the curve's table
 *                     (20 is best) its gain; answers irK_v80= irK_gain= (settings: save)
 *   selftest watchdog ask the main loop to stall, so that the watchdog resets the robot
 *   help              ok help n=N, then N lines "help: COMMAND ARGUMENTS"
 */
#ifndef CMD_H
#define CMD_H

#include <stdint.h>

#include "link_config.h"
#include "link_text.h"
#include "nav.h"
#include "settings.h"

/* cmd_feed() values besides bytes, as the receiver reports them (uart.h), each a line end:
 * CMD_LOST: input was lost here up to a line end: the line so far is refused (overrun);
 * CMD_STOP: a `stop` line that arrived whole but was not kept: the line so far (the
 * start of that same line) is dropped and `stop` runs, answered as usual. */
#define CMD_LOST (-2)
#define CMD_STOP (-3)

/* cmd_state_t.events: what commands changed since the main loop last cleared them. */
enum {
	CMD_EV_CALIBRATE = 1u << 1,         /* calibrate motors: start it (settings is busy already) */
	CMD_EV_RUN = 1u << 2,               /* run: go (1) or stop (0), the last one given */
	CMD_EV_TELEMETRY = 1u << 3,         /* settings.telemetry_hz changed */
	CMD_EV_SETTINGS = 1u << 4,          /* a setting changed (already written) */
	CMD_EV_SELFTEST_WATCHDOG = 1u << 5, /* selftest watchdog: stall the main loop on purpose */
	CMD_EV_TEMPERATURE = 1u << 6        /* settings.temperature_dC changed: tell the sonar */
};

/* The robot command state: written by commands, applied by the main loop; then clear
 * events. (A goal goes to the navigation at once, a pose to cmd_hooks_t.set_pose.) */
typedef struct {
	uint8_t events;         /* CMD_EV_* */
	uint8_t run;            /* 1 after go, 0 after stop */
	uint8_t telemetry_plot; /* 1: Teleplot lines (telemetry_put_plot), 0: key=value */
} cmd_state_t;

/* What `status` and `link` report: asked for when one of them runs (cmd_report_fn), so
 * that nobody keeps a copy of the robot's state for them. */
typedef struct {
	nav_pose_t pose;     /* odometry */
	uint8_t nav_state;   /* nav_state_t */
	uint16_t nav_why;    /* NAV_WHY_* */
	uint16_t tx_dropped; /* lines the UART dropped (uart_tx_dropped()) */
	uint16_t rx_lost;    /* bytes the UART lost (uart_rx_lost()) */
} cmd_status_t;

/* What the parser asks of the application, at once (nothing is kept for it meanwhile). */
typedef struct {
	/* Fills *s with the robot's state now (odometry, navigation, link): `status`, `link`. */
	void (*report)(cmd_status_t *s);
	/* `pose X Y H`: set the odometry to x, y (mm, |.| <= LINK_COORD_MAX_CM x 10) and h
	 * (cdeg, wrapped to (-18000, 18000]). */
	void (*set_pose)(int32_t x_mm, int32_t y_mm, int16_t h_cdeg);
} cmd_hooks_t;

/* The parser: the line being received. */
typedef struct {
	char line[CMD_LINE_MAX + 1];
	uint8_t len;
	uint8_t flags;                  /* private: what is wrong with the line so far */
	uint16_t bad_lines;             /* lines refused so far (any reason) */
	uint8_t more;                   /* lines still to send after an answer (cmd_more_put()) */
	cmd_state_t st;                 /* what the commands changed, for the main loop */
	const FLASH cmd_hooks_t *hooks; /* in program memory on the AVR; neither of them NULL */
} cmd_t;

/* Prepares the parser and the state: stopped, no events; hooks are the application's. The
 * settings (settings.h's `settings`, bound to the navigation by settings_init()) are the
 * commands' other state; without a navigation bound, get and set know no names and goal,
 * go and calibrate answer no-goal. */
void cmd_init(cmd_t *c, const FLASH cmd_hooks_t *hooks);

/* Feeds one received byte (0..255, CMD_LOST or CMD_STOP).
 * When it completes a non-blank line, executes it, writes the answer (NUL-terminated, at
 * most size - 1 characters; size >= CMD_REPLY_MAX is never cut) and returns its length;
 * else returns 0. */
uint8_t cmd_feed(cmd_t *c, int16_t byte, char *reply, uint8_t size);

/* cmd_feed() with the answer appended to t (e.g. straight in the UART's ring,
 * uart_text_begin()); t is used only when byte ends a line ('\n', CMD_LOST, CMD_STOP; it
 * may be NULL otherwise). */
uint8_t cmd_feed_text(cmd_t *c, int16_t byte, link_text_t *t);

/* Executes one line (without its "\n") as cmd_feed() would; for tests and tools. */
uint8_t cmd_execute(cmd_t *c, const char *line, char *reply, uint8_t size);

/* The next line still owed after an answer (`get`, `help`), built in t (without its line
 * end); returns its length, or 0 when none is owed. Call cmd_more_sent() once the line has
 * gone out whole; until then the same line is built again. */
uint8_t cmd_more_put(const cmd_t *c, link_text_t *t);
void cmd_more_sent(cmd_t *c);

#endif
