/*
 * main.c: the robot's firmware: init, then one main loop that sleeps when idle.
 *
 *   reset --> motors safe (bridge off) --> clock, navigation, settings from EEPROM, sonar,
 *         USART --> watchdog on --> boot banner with the reset cause and the settings' origin
 *         --> loop:
 *             watchdog kick
 *             command link: a stop line that has arrived stops the robot at once;
 *                           received bytes -> parser -> answers; apply its events
 *             motion: the wheel-speed loop every 10 ms (motor_update), odometry with it
 *             sonar: results -> filtered ranges; a control step once a fresh reading
 *                    is in and CONTROL_MIN_PERIOD_MS have passed (infrared and sonar
 *                    fused -> navigation -> wheel commands, snapshot, the infrared's next
 *                    samples), and at least every 60 ms, once every sensor has given its
 *                    first verdict
 *             event lines on reached / blocked / fault, telemetry at the configured rate
 *             the settings: a save's next EEPROM byte, the lines after get and help, the
 *             end of a save or of a motor calibration
 *             sleep until the next tick, sonar result or received byte
 *
 * Interrupts only timestamp and queue (sonar Timer3, encoders INT4/5, USART1, 1 kHz tick,
 * the ADC's conversions of the infrared rangers);
 * all the work is here. The robot waits for `go` (or a default goal built in with
 * -DDEFAULT_GOAL_X_CM=... -DDEFAULT_GOAL_Y_CM=...: it then starts by itself).
 * A stalled loop is reset by the watchdog within WATCHDOG_TIMEOUT, and every reset starts
 * with the motors off.
 *
 * The link needs no line buffer: answers, events and telemetry are formatted straight into
 * the UART's transmit ring (uart_text_begin), and only when they fit whole. A command line
 * is executed once the ring has room for its widest answer (CMD_REPLY_MAX); until then it
 * waits in the receive ring with the input after it, so no answer is ever dropped.
 * Telemetry keeps that much room free, so a single command is never held back. An event
 * line waits (pending) until it fits. A `stop` does not wait: the receiver recognises it
 * as it arrives (uart_rx_poll), the robot stops then, and a `go` read before it does
 * not restart the robot (uart_stop_ahead); its answer comes in its turn.
 *
 * Cost: the loop body runs when work is due (the next motor step, control step or telemetry
 * line: every 10 ms at most), on a sonar result or a received byte; other interrupts (tick,
 * encoders, the UART sender) wake the CPU for a three-test check only (make bench prints
 * each task's share). Stack: no buffer on it; the two deepest chains are main ->
 * control_step -> the navigation (down through the supervisor's boundary following), and
 * main -> send_telemetry (the pose, the last step's output rebuilt from the snapshot, the
 * sonar's ranges) -> the formatting, with an ISR on top. The step's pose and output are
 * static (on that chain they would take the stack past its budget); `status`, `link` and
 * telemetry take the pose and the counters when they run (report_status, read_pose) and the
 * step's results from the snapshot, so no other copy of them is kept.
 */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>
#include <avr/wdt.h>

#include "approach.h"
#include "board.h"
#include "clock.h"
#include "cmd.h"
#include "compiler.h"
#include "firmware.h"
#include "fusion.h"
#include "ir.h"
#include "motor.h"
#include "nav.h"
#include "settings.h"
#include "sleep_idle.h"
#include "snapshot.h"
#include "sonar.h"
#include "telemetry.h"
#include "uart.h"

/* approach_config.h counts its waits and decays in control steps of about 40 ms (a second's
 * wait is APPROACH_WAIT_STEPS): a change of the control period must change them with it. */
_Static_assert(CONTROL_MIN_PERIOD_MS == 40,
               "approach_config.h's step counts assume 40 ms control steps");

/* ---- state of the robot (all in the main loop's context) ---------------------------- */
/* What a debugger or the simulator reads (include/snapshot.h). Read back here only for the
 * last step's state and, in telemetry, the sonar's ranges it shows: no copies of those. */
volatile robot_snapshot_t robot_snapshot;
static nav_t nav;
static odometry_t odo;
static cmd_t cmd;
static nav_sonar_t sonar; /* what the navigation sees: sonar and infrared fused */
/* What telemetry shows of the last step besides what the snapshot holds (the rest of the
 * step's nav_output_t, a local of control_step, is not needed after the step). */
static struct {
	uint32_t goal_dist_mm;
	uint8_t blind_mask;
} last_step;
static approach_t approach; /* giving way to movers (approach.h) */
/* The loop's yes/no state, one bit each in one byte (all main-loop context). */
static struct {
	uint8_t nav_ok : 1;      /* the fuzzy tables passed fuzzy_init() */
	uint8_t sonar_ready : 1; /* every sensor has had a verdict (or the wait ran out) */
	uint8_t link_wait : 1;   /* a command waits for room for its answer */
	/* the frame's second part is due (plot mode, or the infrared ranges line) */
	uint8_t plot_rest : 1;
} loop;
static uint8_t fresh_acc; /* sensors updated since the last control step */
/* The state of the last step is the snapshot's (robot_snapshot.state, NAV_IDLE = 0 before
 * the first step): no copy of it here. */
#define last_state (robot_snapshot.state)
static uint8_t event_state; /* an event line to send (NAV_*), 0: none */
static uint16_t event_why;
static uint8_t settings_note; /* a settings line to send (NOTE_*), 0: none */
/* Times of the last control step and telemetry line, low 16 bits of clock_ms(): both recur
 * within a second (steps every CONTROL_MAX_PERIOD_MS once the sonar is ready; telemetry,
 * while on, every period, and it restarts from now when switched on), so their ages never
 * wrap. */
static uint16_t last_step_ms, last_telemetry_ms;

/* The telemetry period (ms, 0: off) of the rate setting, 1000 / Hz: a table, not a byte of
 * RAM or a division per pass. */
static const FLASH uint16_t telemetry_periods[] = {
	0, 1000, 500, 333, 250, 200, 166, 142, 125, 111, 100,
};
_Static_assert(sizeof telemetry_periods / sizeof telemetry_periods[0] == TELEMETRY_MAX_HZ + 1,
               "one period per telemetry rate");
#define telemetry_period_ms (telemetry_periods[settings.telemetry_hz])


/* Reset cause, from RESET_CAUSE (board.h) before anything clears it; in .noinit, or the C runtime would
 * zero it after early_init() has read it. */
static uint8_t reset_flags NOINIT;

/* One line of program-memory text, queued whole if it fits: for the rare messages (fuzzy
 * tables refused, watchdog self-test), sent when the ring is nearly empty. */
static NOINLINE void send_text(const FLASH char *s)
{
	link_text_t t;
	uart_text_begin(&t, 0);
	link_text_str(&t, s);
	if (link_text_line(&t))
		uart_text_send(&t);
}

static void boot_banner(uint8_t settings_boot)
{
	/* PORF first: only a power-on sets it, and a cold start with the brown-out detector on
	 * can set BORF too (the power-on reset ends, clearing the other flags, at 1.4-2.3 V,
	 * while the supply is still under the 4.0 V brown-out level). BORF alone is a supply
	 * that sagged; early_init() clears every flag, so a later reset shows its own. */
	const FLASH char *cause = (reset_flags & (1 << RESET_POWER_ON))    ? LINK_STR("power")
	                          : (reset_flags & (1 << RESET_WATCHDOG))  ? LINK_STR("watchdog")
	                          : (reset_flags & (1 << RESET_BROWN_OUT)) ? LINK_STR("brownout")
	                          : (reset_flags & (1 << RESET_EXTERNAL))  ? LINK_STR("external")
	                          : (reset_flags & (1 << RESET_JTAG))      ? LINK_STR("jtag")
	                                                                   : LINK_STR("unknown");
	link_text_t t;
	uart_text_begin(&t, 0);
	link_text_str(&t, LINK_STR("boot reset="));
	link_text_str(&t, cause);
	link_text_str(&t, LINK_STR(" fw=" FIRMWARE_VERSION " settings="));
	link_text_str(&t, settings_boot_name(settings_boot));
	if (link_text_line(&t))
		uart_text_send(&t);
	if (!loop.nav_ok)
		send_text(LINK_STR("err fuzzy-tables: rejected by fuzzy_init, robot stays still"));
}

/* The sonar bank's readings as the navigation wants them: unknown is never free, and no
 * echo is no range (NAV_RANGE_NONE), not an echo at the max range. */
static void sonar_picture(nav_sonar_t *p, uint8_t updated)
{
	const sonar_bank_t *b = sonar_bank();
	uint8_t faults = 0;
	for (uint8_t i = 0; i < ROBOT_SONAR_COUNT; i++) {
		p->range_cm[i] = (b->no_echo & (1u << i)) ? NAV_RANGE_NONE : b->r[i].cm;
		if (b->r[i].state != SONAR_STATE_OK)
			faults |= (uint8_t)(1u << i);
	}
	p->fault_mask = faults;
	p->fresh_mask = (uint8_t)(updated & (uint8_t)~faults);
	p->partial_mask = 0;
}

/* The infrared rangers' last samples filtered (with the sonar's fold-back hints, taken
 * before fusing) and fused into the navigation's picture (fusion.h). */
static NOINLINE void fuse_ir(int16_t heading_cdeg)
{
	const ir_bank_t *ib = ir_bank();
	if (ib->verdict == IR_BANK_ABSENT)
		return;              /* none fitted: the sonar's picture as it is */
	uint8_t cones[IR_COUNT]; /* the bearings are settings: asked each step */
	for (uint8_t k = 0; k < IR_COUNT; k++)
		cones[k] = fusion_ir_cones(nav.bearing_deg, k);
	ir_poll(heading_cdeg, fusion_fold_hint(&sonar, cones, ir_bank_latched(ib)));
	for (uint8_t k = 0; k < IR_COUNT; k++)
		fusion_add_ir(&sonar, cones[k], ib->s[k].cm);
}

/* 1 once every sensor has given its first verdict (a reading, dead or stuck), or when
 * SONAR_FIRST_VERDICT_MS have passed since boot: until then the navigation would see the
 * sensors as unknown, report a fault and refuse to drive, for no fault at all. */
static uint8_t sonar_has_verdicts(uint32_t now)
{
	const sonar_bank_t *b = sonar_bank();
	for (uint8_t i = 0; i < ROBOT_SONAR_COUNT; i++)
		if (b->r[i].state == SONAR_STATE_NO_DATA)
			return now >= SONAR_FIRST_VERDICT_MS;
	return 1;
}

/* The odometry's pose now, in the navigation's form. */
static NOINLINE void read_pose(nav_pose_t *pose)
{
	odometry_pose_t p;
	odometry_get(&odo, &p);
	pose->x_mm = p.x_mm;
	pose->y_mm = p.y_mm;
	pose->heading_cdeg = p.heading_cdeg;
}

/* What `status` and `link` show (cmd_report_fn): the pose now, the last step's state, the
 * link's counters. Asked for when they run, so that no copy of them is kept. */
static void report_status(cmd_status_t *s)
{
	read_pose(&s->pose);
	s->nav_state = robot_snapshot.state; /* the last step's */
	s->nav_why = robot_snapshot.why;
	s->tx_dropped = uart_tx_dropped();
	s->rx_lost = uart_rx_lost();
}

/* `pose X Y H`, at once: the odometry is the main loop's, as the parser is (within the
 * range odometry_set() accepts: the link's coordinates are far smaller). */
static void set_pose(int32_t x_mm, int32_t y_mm, int16_t h_cdeg)
{
	odometry_set(&odo, x_mm, y_mm, h_cdeg);
	nav_forget(&nav); /* its points are in the old frame */
}

static const FLASH cmd_hooks_t cmd_hooks = { report_status, set_pose };

/* Through a pointer (noclone: gcc would propagate the constant address back in): Z-relative
 * stores are half the size of absolute ones. */
static NOINLINE NOCLONE void publish_snapshot(volatile robot_snapshot_t *s, const nav_pose_t *pose,
                                              const nav_output_t *out)
{
	s->seq++; /* odd: being written */
	s->state = out->state;
	s->side = out->side;
	s->odo_x_mm = pose->x_mm;
	s->odo_y_mm = pose->y_mm;
	s->odo_heading_cdeg = pose->heading_cdeg;
	const sonar_bank_t *b = sonar_bank();
	/* The sonar's own, as the navigation reads it; the fused picture is these and ir_cm,
	 * fused again (fusion.h). */
	for (uint8_t i = 0; i < ROBOT_SONAR_COUNT; i++)
		s->sonar_cm[i] = (b->no_echo & (1u << i)) ? NAV_RANGE_NONE : b->r[i].cm;
	s->fault_mask = sonar.fault_mask;
	const ir_bank_t *ib = ir_bank();
	for (uint8_t k = 0; k < IR_COUNT; k++)
		s->ir_cm[k] = ib->s[k].cm;
	s->ir_flags = (uint8_t)(ir_bank_fault_mask(ib) | (ib->verdict << SNAPSHOT_IR_VERDICT_SHIFT));
	s->has_p = out->has_p;
	s->d_mm = out->d_mm;
	s->alpha_cdeg = out->alpha_cdeg;
	s->theta_cdeg = out->theta_cdeg;
	s->left_cmd_mm_s = motor_target(MOTOR_LEFT);
	s->right_cmd_mm_s = motor_target(MOTOR_RIGHT);
	s->v_cmd_mm_s = out->v_mm_s;
	s->omega_cmd_cdeg_s = out->omega_cdeg_s;
	s->why = out->why;
	s->heading_cmd_cdeg = out->heading_cmd_cdeg;
	s->seq++; /* even: complete */
}

/* What follows a navigation step: the event to send, the snapshot, `status`. Out of line,
 * so that its locals are not on the stack under the navigation's (the deepest chain). */
static NOINLINE void after_step(const nav_pose_t *pose, const nav_output_t *out)
{
	if (out->state != last_state && (out->state == NAV_REACHED || out->state == NAV_BLOCKED ||
	                                 out->state == NAV_FAULT || out->state == NAV_UNREACHABLE)) {
		event_state = out->state; /* sent by send_event(), as soon as it fits */
		event_why = out->why;
	}
	publish_snapshot(&robot_snapshot, pose, out);
	last_step.goal_dist_mm = out->goal_dist_mm;
	last_step.blind_mask = out->blind_mask;
}

/* Movers: the robot waits while something comes nearer faster than its own motion explains
 * (approach.h), from the sonar bank's last readings of each sensor. Out of line, so that
 * its readings are not on the stack under the navigation's. */
static NOINLINE void give_way(int16_t heading_cdeg, nav_output_t *out)
{
	const sonar_bank_t *b = sonar_bank();
	approach_input_t in;
	/* Only the fresh readings are looked at (one sensor's in most steps), and only those
	 * whose newest is within the watched range. */
	uint8_t fresh = (uint8_t)(sonar.fresh_mask & ~sonar.fault_mask);
	in.look_mask = 0;
	in.scan_us = 0;
	in.now = &sonar;
	for (uint8_t i = 0, bit = 1; fresh && i < ROBOT_SONAR_COUNT; i++, bit = (uint8_t)(bit << 1)) {
		if (!(fresh & bit) || (in.cm[i][0] = sonar_recent_cm(b, i, 0)) >= APPROACH_RANGE_CM)
			continue;
		for (uint8_t k = 1; k < APPROACH_READINGS; k++)
			in.cm[i][k] = sonar_recent_cm(b, i, k);
		if (in.cm[i][APPROACH_READINGS - 1] != 0)
			in.look_mask |= bit;
	}
	if (in.look_mask)
		in.scan_us = sonar_scan_us(b);
	approach_step(&approach, &in, nav_running(&nav), heading_cdeg, out);
}

/* One control step: pose and ranges in, wheel commands out. The pose is the step's own;
 * the snapshot keeps what telemetry, `status`, the debugger and the simulator read. The
 * pose and the navigation's output are static, not locals: nav_step() (its scratch on the
 * stack) is the deepest call chain (down through the supervisor's boundary following, with
 * a sonar interrupt on top), and their bytes there would take the stack past its budget. */
static NOINLINE void control_step(uint32_t now, uint8_t updated)
{
	static nav_pose_t pose;
	static nav_output_t out;
	sonar_picture(&sonar, updated);
	read_pose(&pose);
	fuse_ir(pose.heading_cdeg);
	nav_step(&nav, &pose, &sonar, now, &out);
	give_way(pose.heading_cdeg, &out);
	if (nav_running(&nav))
		motor_drive(out.v_mm_s, out.omega_cdeg_s, now);
	else if ((last_state != out.state || out.state != NAV_IDLE) && !motor_calibrating())
		motor_stop(now); /* reached, fault, idle: brake to rest, bridge off */
	after_step(&pose, &out);
	ir_start(); /* the infrared's samples for the next step */
}

/* The pending event line, if the ring has room for it now; else it stays pending. Its t=
 * is the time it is sent: the step's own time unless the ring was full. */
static NOINLINE void send_event(uint32_t now)
{
	link_text_t t;
	uart_text_begin(&t, 0);
	if (telemetry_put_event(&t, now, event_state, event_why) && uart_text_send(&t))
		event_state = 0;
}

/* Stops driving: the navigation idle, the wheels braked to rest. */
static NOINLINE void stop_robot(uint32_t now)
{
	nav_stop(&nav);
	motor_stop(now);
}

/* Applies what the commands changed (a pose and a goal are set at once). */
static NOINLINE void apply_commands(uint32_t now)
{
	uint8_t ev = cmd.st.events;
	cmd.st.events = 0;
	if (ev & CMD_EV_RUN) {
		/* A `go` read before a stop line that has already arrived waits for it. */
		if (cmd.st.run && loop.nav_ok && !uart_stop_ahead())
			nav_go(&nav);
		else
			stop_robot(now);
	}
	if (ev & CMD_EV_TELEMETRY) {
		last_telemetry_ms = (uint16_t)((uint16_t)now - telemetry_period_ms); /* first line now */
	}
	if (ev & CMD_EV_TEMPERATURE)
		sonar_set_temperature_dC(settings.temperature_dC);
	if (ev & CMD_EV_CALIBRATE)
		motor_calibrate(now); /* the command checked that nothing drives */
	if (ev & CMD_EV_SELFTEST_WATCHDOG) {
		/* The builder asked to check the watchdog: stall here, as a hung loop would. The
		 * motors are stopped first so that the test is safe on the bench. */
		motor_off();
		send_text(LINK_STR("selftest: main loop stalled, expect boot reset=watchdog"));
		for (;;)
			;
	}
}

/* Feeds the received bytes to the parser. A line's end ('\n', or the receiver's UART_LOST
 * and UART_STOP) is taken only when the TX ring has room for its widest answer; until then
 * it stays in the RX ring (loop.link_wait), and so does everything after it. Bounded: at most
 * the RX ring's content a call. */
static NOINLINE void poll_link(void)
{
	int16_t c;
	loop.link_wait = 0;
	while ((c = uart_peek()) != UART_NONE) {
		link_text_t t;
		if (c == '\n' || c < 0) {
			if (uart_tx_free() < CMD_REPLY_MAX) {
				loop.link_wait = 1;
				return;
			}
			uart_text_begin(&t, 0);
		}
		uart_getc();
		if (cmd_feed_text(&cmd, c, &t) && link_text_line(&t))
			uart_text_send(&t);
	}
}

/* The command link, when uart_rx_poll() has news: a stop line acts as soon as it has
 * arrived, however many answers in front of it wait for room; then the lines that can be
 * answered now. */
static NOINLINE void service_link(uint32_t now, uint8_t rx)
{
	if (rx & UART_RX_STOP)
		stop_robot(now);
	if (rx & UART_RX_INPUT)
		poll_link();
}

/* ---- settings: a save's bytes, the lines after get / help, the ends of save and calibrate */

enum { NOTE_SAVED = 1, NOTE_SAVE_FAILED, NOTE_CALIBRATED }; /* then NOTE_CALIBRATED + failure */

/* Why a calibration failed, by motor_cal_result_t from MOTOR_CAL_STOPPED on. */
static const FLASH char cf_stopped[] = "stopped";
static const FLASH char cf_stalled[] = "stalled (a wheel did not turn: blocked? encoder wired?)";
static const FLASH char cf_no_motion[] = "no-motion (a wheel barely turned at 40 % duty)";
static const FLASH char cf_reversed[] =
		"reversed (a wheel counted backwards: swap its encoder A/B)";
static const FLASH char cf_range[] = "out-of-range (figures the settings do not accept)";
static const FLASH char *const FLASH calibrate_failures[] = {
	cf_stopped, cf_stalled, cf_no_motion, cf_reversed, cf_range,
};
_Static_assert(MOTOR_CAL_OUT_OF_RANGE - MOTOR_CAL_STOPPED + 1 ==
                       sizeof calibrate_failures / sizeof calibrate_failures[0],
               "one text per failure");

/* The pending settings line, if it fits now (leaving room for a command's answer). */
static NOINLINE void send_settings_note(void)
{
	link_text_t t;
	uart_text_begin(&t, CMD_REPLY_MAX);
	uint8_t n = settings_note;
	if (n == NOTE_SAVED) {
		uint16_t seq;
		int8_t bank = settings_newest(settings_ee_read, &seq);
		link_text_str(&t, LINK_STR("saved bank="));
		link_text_uint(&t, (uint8_t)bank);
		link_text_key(&t, LINK_STR("seq"));
		link_text_uint(&t, seq);
	} else if (n == NOTE_SAVE_FAILED) {
		link_text_str(&t, LINK_STR("save failed: the record does not read back (EEPROM worn?)"));
	} else if (n == NOTE_CALIBRATED) {
		static const FLASH uint8_t ids[] = { SET_DEADBAND_L, SET_DEADBAND_R, SET_FF_L, SET_FF_R };
		link_text_str(&t, LINK_STR("calibrated"));
		for (uint8_t i = 0; i < sizeof ids; i++) {
			link_text_char(&t, ' ');
			settings_put_name(&t, ids[i]);
			link_text_char(&t, '=');
			settings_put_value(&t, &settings, ids[i]);
		}
	} else {
		link_text_str(&t, LINK_STR("calibrate failed: "));
		link_text_str(&t, calibrate_failures[n - NOTE_CALIBRATED - 1]);
	}
	if (link_text_line(&t) && uart_text_send(&t))
		settings_note = 0;
}

/* A save's next byte, the end of a save or of a calibration, the next line after get /
 * help: each at most once a pass. */
static NOINLINE void poll_settings(void)
{
	uint8_t r = settings_poll(&settings);
	if (r == SETTINGS_POLL_SAVED || r == SETTINGS_POLL_FAILED)
		settings_note = r == SETTINGS_POLL_SAVED ? NOTE_SAVED : NOTE_SAVE_FAILED;
	if (settings.flags & SETTINGS_F_CALIBRATING) {
		uint8_t c = motor_calibration_take();
		if (c != MOTOR_CAL_NONE) {
			settings.flags &= (uint8_t)~SETTINGS_F_CALIBRATING;
			settings_note = (uint8_t)(NOTE_CALIBRATED + (c - MOTOR_CAL_DONE));
		}
	}
	if (settings_note)
		send_settings_note();
	if (cmd.more) {
		link_text_t t;
		uart_text_begin(&t, CMD_REPLY_MAX);
		if (cmd_more_put(&cmd, &t) && link_text_line(&t) && uart_text_send(&t))
			cmd_more_sent(&cmd);
	}
}

/* The last step's navigation output, as telemetry shows it: from the snapshot and
 * last_step (p_sensor and path_mm, which telemetry does not show, are not kept). */
static NOINLINE void last_output(nav_output_t *o)
{
	volatile const robot_snapshot_t *s = &robot_snapshot;
	o->v_mm_s = s->v_cmd_mm_s;
	o->omega_cdeg_s = s->omega_cmd_cdeg_s;
	o->state = s->state;
	o->why = s->why;
	o->has_p = s->has_p;
	o->p_sensor = 0;
	o->d_mm = s->d_mm;
	o->alpha_cdeg = s->alpha_cdeg;
	o->theta_cdeg = s->theta_cdeg;
	o->side = s->side;
	o->heading_cmd_cdeg = s->heading_cmd_cdeg;
	o->goal_dist_mm = last_step.goal_dist_mm;
	o->path_mm = NAV_PATH_CLEAR;
	o->blind_mask = last_step.blind_mask;
}

/* 1 when infrared rangers are fitted (the bank's verdict). */
static uint8_t ir_fitted(void)
{
	return ir_bank()->verdict == IR_BANK_PRESENT;
}

/* One part of a telemetry frame (0, then 1 once it fits): the key=value line and, with
 * infrared rangers, the ranges line; in plot mode the two parts of it. 1 when sent. */
static NOINLINE uint8_t send_telemetry(uint32_t now, uint8_t part)
{
	uint8_t far = sonar_bank()->no_echo; /* the sonar's no echo (not a range) */
	nav_sonar_t own;                     /* s=: the sonar's own ranges at the last step */
	for (uint8_t i = 0; i < ROBOT_SONAR_COUNT; i++)
		own.range_cm[i] = robot_snapshot.sonar_cm[i];
	own.fault_mask = sonar.fault_mask;
	nav_pose_t pose; /* x= y= h=: the odometry's now */
	read_pose(&pose);
	nav_output_t last; /* the last step's output */
	last_output(&last);
	telemetry_frame_t f = {
		.t_ms = now,
		.pose = &pose,
		.sonar = &own,
		.nav = &last,
		.has_goal = nav.has_goal,
		.wheel_l_mm_s = motor_target(MOTOR_LEFT),
		.wheel_r_mm_s = motor_target(MOTOR_RIGHT),
		.no_echo_mask = far,
		.fused = &sonar,
		.ir = ir_fitted() ? ir_bank() : NULL,
	};
	/* Leave room for a command's answer: telemetry is the first thing to give way. A line
	 * that does not fit is not sent (and not counted: the next one comes soon). */
	link_text_t t;
	uart_text_begin(&t, CMD_REPLY_MAX);
	uint8_t n = cmd.st.telemetry_plot ? telemetry_put_plot(&t, &f, part)
	            : part                ? telemetry_put_ranges(&t, &f)
	                                  : telemetry_put(&t, &f);
	return n && uart_text_send(&t);
}

/* Milliseconds since `last` (16 bits: see last_step_ms). */
static uint16_t ms_since(uint32_t now, uint16_t last)
{
	return (uint16_t)((uint16_t)now - last);
}

/* Milliseconds from `now` until the next period after `last` ends (0: ended). */
static uint8_t ms_left(uint32_t now, uint16_t last, uint16_t period)
{
	uint16_t el = ms_since(now, last);
	if (el >= period)
		return 0;
	el = period - el;
	return el > 255u ? 255u : (uint8_t)el;
}

/* How long the loop may sleep (ms, >= 1): until the next motor step, control step or
 * telemetry line; one tick while an event line or a command waits for room in the ring. */
static NOINLINE uint8_t sleep_ms(uint32_t now)
{
	uint8_t w = motor_idle_ms(now);
	if (loop.nav_ok && loop.sonar_ready) {
		uint8_t c = ms_left(now, last_step_ms,
		                    fresh_acc ? CONTROL_MIN_PERIOD_MS : CONTROL_MAX_PERIOD_MS);
		if (c < w)
			w = c;
	}
	if (telemetry_period_ms) {
		uint8_t t = ms_left(now, last_telemetry_ms, telemetry_period_ms);
		if (t < w)
			w = t;
	}
	if (event_state || loop.link_wait || !loop.sonar_ready || loop.plot_rest || settings_note ||
	    cmd.more || settings.save_pos)
		w = 1;
	return w ? w : 1;
}

/* Clears the watchdog before anything else can hang: after a watchdog reset some AVRs
 * keep it running at its shortest period. Runs from .init3, before the C runtime's setup. */
NAKED USED SECTION(".init3") static void early_init(void)
{
	reset_flags = RESET_CAUSE;
	RESET_CAUSE = 0;
	wdt_disable();
}

/* Everything up: the bridge off first, then the settings (the infrared calibration and the
 * navigation's tuning live there), the link and the interrupts; the banner says what loaded. */
static void boot(void)
{
	motor_init(); /* bridge off first: before anything can go wrong */
	odometry_init(&odo);
	clock_init();
	ir_init(); /* before the settings: they hold its calibration */
	loop.nav_ok = (nav_init(&nav) == FUZZY_OK);
	settings_init(&settings, &nav);
	uint8_t effects;
	uint8_t settings_boot = settings_load(&settings, settings_ee_read, &effects);
	cmd_init(&cmd, &cmd_hooks);
	cmd.st.events = CMD_EV_TELEMETRY; /* the saved rate, from the first pass on */
	sonar_init(NULL);
	sonar_set_temperature_dC(settings.temperature_dC);
	uart_init();
	set_sleep_mode(SLEEP_MODE_IDLE);
	sei();
	wdt_enable(WATCHDOG_TIMEOUT);
	boot_banner(settings_boot);
#if defined(DEFAULT_GOAL_X_CM) && defined(DEFAULT_GOAL_Y_CM)
	nav_set_goal(&nav, 10 * (int32_t)(DEFAULT_GOAL_X_CM), 10 * (int32_t)(DEFAULT_GOAL_Y_CM), 0);
	if (loop.nav_ok)
		nav_go(&nav);
#endif
}

/* A control step when a sonar result came in and CONTROL_MIN_PERIOD_MS passed, or when
 * CONTROL_MAX_PERIOD_MS passed without one (a robot whose sensors fall silent still stops). */
static void step_when_due(uint32_t now)
{
	if (sonar_fresh())
		fresh_acc |= sonar_poll();
	if (!loop.sonar_ready)
		loop.sonar_ready = sonar_has_verdicts(now);
	uint16_t since_step = ms_since(now, last_step_ms);
	if (loop.nav_ok && loop.sonar_ready &&
	    ((fresh_acc && since_step >= CONTROL_MIN_PERIOD_MS) ||
	     since_step >= CONTROL_MAX_PERIOD_MS)) {
		last_step_ms = (uint16_t)now;
		control_step(now, fresh_acc);
		fresh_acc = 0;
	}
}

/* A telemetry line on its period; a line in two parts sends its second part on a later
 * pass, when the transmitter has room. */
static void telemetry_when_due(uint32_t now)
{
	if (telemetry_period_ms && ms_since(now, last_telemetry_ms) >= telemetry_period_ms) {
		last_telemetry_ms = (uint16_t)now;
		send_telemetry(now, 0);
		loop.plot_rest = cmd.st.telemetry_plot || ir_fitted(); /* its second part */
	} else if (loop.plot_rest && send_telemetry(now, 1)) {
		loop.plot_rest = 0;
	}
}

/* Sleep until the next piece of work is due (the next motor step, control step or telemetry
 * line), unless a sonar result or a byte (one that can be taken now) is already waiting.
 * Tested with interrupts off, so none slips in between; other interrupts (the tick,
 * encoders, the UART sender) wake the CPU for these tests only. */
static void sleep_until_due(uint32_t now)
{
	uint8_t wait = sleep_ms(now);
	uint8_t tick = (uint8_t)now;
	cli();
	while ((uint8_t)(clock_ms8() - tick) < wait && !sonar_fresh() &&
	       (loop.link_wait || !uart_rx_pending()))
		sleep_idle_once();
	sei();
}

int main(void)
{
	boot();
	for (;;) {
		wdt_reset();
		uint32_t now = clock_ms();
		uint8_t rx = uart_rx_poll((uint8_t)now);
		if (rx)
			service_link(now, rx);
		if (cmd.st.events)
			apply_commands(now);
		motor_update(now, &odo);
		step_when_due(now);
		if (event_state)
			send_event(now);
		poll_settings();
		telemetry_when_due(now);
		sleep_until_due(now);
	}
}
