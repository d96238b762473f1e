/*
 * main.c: the robot's firmware: init, then one main loop that sleeps when idle.
 *
 *   reset --> motors safe (bridge off) --> clock, sonar, USART, navigation --> watchdog on
 *         --> boot banner with the reset cause --> loop:
 *             watchdog kick
 *             command link: received bytes -> parser -> answers; apply its events
 *             motion: the wheel-speed loop every 10 ms (motor_update), odometry with it
 *             sonar: results -> filtered ranges; a control step per fresh reading
 *                    (navigation -> wheel commands, snapshot), and at least every 60 ms
 *             telemetry at the configured rate, event lines on reached / blocked / fault
 *             sleep until the next interrupt when nothing is pending
 *
 * Interrupts only timestamp and queue (sonar Timer3, encoders INT4/5, USART1, 1 kHz tick);
 * all the work is here. The robot waits for `go` (or a default goal built in with
 * -DDEFAULT_GOAL_X_CM=... -DDEFAULT_GOAL_Y_CM=...: it then starts by itself).
 * A stalled loop is reset by the watchdog within WATCHDOG_TIMEOUT, and every reset starts
 * with the motors off.
 */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>
#include <avr/wdt.h>
#include <util/atomic.h>

#include "clock.h"
#include "cmd.h"
#include "firmware.h"
#include "motor.h"
#include "nav.h"
#include "pins_avr.h"
#include "snapshot.h"
#include "sonar.h"
#include "telemetry.h"
#include "uart.h"

/* ---- state of the robot (all in the main loop's context) ---------------------------- */
static nav_t nav;
static odometry_t odo;
static cmd_t cmd;
static cmd_state_t cmd_state;
static cmd_status_t cmd_status;
static nav_sonar_t sonar;
static nav_output_t out;
static nav_pose_t pose;
static uint8_t nav_ok;                   /* the fuzzy tables passed fuzzy_init() */
static uint8_t last_state = NAV_IDLE;
static uint32_t last_step_ms, last_telemetry_ms;
static uint16_t telemetry_period_ms;     /* 0: off */

/* What a debugger or the simulator reads (include/snapshot.h); never read back here. */
volatile robot_snapshot_t robot_snapshot;

/* Reset cause, from MCUCSR before anything clears it; in .noinit, or the C runtime would
 * zero it after early_init() has read it. */
static uint8_t reset_flags __attribute__((section(".noinit")));

static void send_line(const char *s, uint8_t len)
{
	uart_write(s, len);                  /* drops (and counts) a line when the ring is full */
}

static void send_text(const FLASH char *s)
{
	char buf[CMD_REPLY_MAX];
	uint8_t n = 0;
	while (n < sizeof buf - 3 && s[n]) {
		buf[n] = s[n];
		n++;
	}
	buf[n++] = '\r';
	buf[n++] = '\n';
	send_line(buf, n);
}

static void boot_banner(void)
{
	static const FLASH char power[] = "boot reset=power fw=" FIRMWARE_VERSION;
	static const FLASH char external[] = "boot reset=external fw=" FIRMWARE_VERSION;
	static const FLASH char brownout[] = "boot reset=brownout fw=" FIRMWARE_VERSION;
	static const FLASH char watchdog[] = "boot reset=watchdog fw=" FIRMWARE_VERSION;
	static const FLASH char jtag[] = "boot reset=jtag fw=" FIRMWARE_VERSION;
	static const FLASH char other[] = "boot reset=unknown fw=" FIRMWARE_VERSION;
	/* Power-on sets the other flags too on some parts: the most telling cause first. */
	send_text((reset_flags & (1 << WDRF)) ? watchdog
	          : (reset_flags & (1 << BORF)) ? brownout
	          : (reset_flags & (1 << PORF)) ? power
	          : (reset_flags & (1 << EXTRF)) ? external
	          : (reset_flags & (1 << JTRF)) ? jtag : other);
	if (!nav_ok) {
		static const FLASH char bad[] = "err fuzzy-tables: rejected by fuzzy_init, robot stays still";
		send_text(bad);
	}
}

/* The sonar bank's readings as the navigation wants them: unknown is never free. */
static void read_sonar(uint8_t updated)
{
	const sonar_bank_t *b = sonar_bank();
	uint8_t faults = 0;
	for (uint8_t i = 0; i < SONAR_COUNT; i++) {
		sonar.range_cm[i] = b->r[i].cm;
		if (b->r[i].state != SONAR_STATE_OK)
			faults |= (uint8_t)(1u << i);
	}
	sonar.fault_mask = faults;
	sonar.fresh_mask = (uint8_t)(updated & (uint8_t)~faults);
}

static void read_pose(void)
{
	odometry_pose_t p;
	odometry_get(&odo, &p);
	pose.x_mm = p.x_mm;
	pose.y_mm = p.y_mm;
	pose.heading_cdeg = p.heading_cdeg;
}

static void publish_snapshot(const motor_status_t *ms)
{
	robot_snapshot.seq++;                /* odd: being written */
	robot_snapshot.state = out.state;
	robot_snapshot.side = out.side;
	robot_snapshot.odo_x_mm = pose.x_mm;
	robot_snapshot.odo_y_mm = pose.y_mm;
	robot_snapshot.odo_heading_cdeg = pose.heading_cdeg;
	for (uint8_t i = 0; i < SNAPSHOT_SONARS; i++)
		robot_snapshot.sonar_cm[i] = sonar.range_cm[i];
	robot_snapshot.fault_mask = sonar.fault_mask;
	robot_snapshot.has_p = out.has_p;
	robot_snapshot.d_mm = out.d_mm;
	robot_snapshot.alpha_cdeg = out.alpha_cdeg;
	robot_snapshot.theta_cdeg = out.theta_cdeg;
	robot_snapshot.left_cmd_mm_s = ms->target[0];
	robot_snapshot.right_cmd_mm_s = ms->target[1];
	robot_snapshot.v_cmd_mm_s = out.v_mm_s;
	robot_snapshot.omega_cmd_cdeg_s = out.omega_cdeg_s;
	robot_snapshot.why = out.why;
	robot_snapshot.seq++;                /* even: complete */
}

/* One control step: pose and ranges in, wheel commands out. */
static void control_step(uint32_t now, uint8_t updated)
{
	read_sonar(updated);
	read_pose();
	nav_step(&nav, &pose, &sonar, now, &out);
	uint8_t running = nav_running(&nav);
	if (running)
		motor_drive(out.v_mm_s, out.omega_cdeg_s, now);
	else if (last_state != out.state || out.state != NAV_IDLE)
		motor_stop(now);                 /* reached, fault, idle: brake to rest, bridge off */
	if (out.state != last_state &&
	    (out.state == NAV_REACHED || out.state == NAV_BLOCKED || out.state == NAV_FAULT)) {
		char buf[48];
		uint8_t n = telemetry_format_event(buf, sizeof buf, now, out.state, out.why);
		if (n)
			send_line(buf, n);
	}
	last_state = out.state;
	motor_status_t ms;
	motor_get_status(&ms);
	publish_snapshot(&ms);
	cmd_status.pose = pose;
	cmd_status.nav_state = out.state;
	cmd_status.nav_why = out.why;
}

/* Applies what the commands changed, in the order cmd.h asks: pose, goal, run. */
static void apply_commands(uint32_t now)
{
	uint8_t ev = cmd_state.events;
	if (!ev)
		return;
	cmd_state.events = 0;
	if (ev & CMD_EV_POSE) {
		odometry_set(&odo, cmd_state.pose_x_mm, cmd_state.pose_y_mm, cmd_state.pose_h_cdeg);
		read_pose();
		cmd_status.pose = pose;
	}
	if (ev & CMD_EV_GOAL)
		nav_set_goal(&nav, cmd_state.goal_x_mm, cmd_state.goal_y_mm, cmd_state.goal_tol_mm);
	if (ev & CMD_EV_RUN) {
		if (cmd_state.run && nav_ok) {
			nav_go(&nav);
		} else {
			nav_stop(&nav);
			motor_stop(now);
		}
	}
	if (ev & CMD_EV_TELEMETRY)
		telemetry_period_ms = cmd_state.telemetry_hz ? (uint16_t)(1000u / cmd_state.telemetry_hz) : 0;
	if (ev & CMD_EV_SELFTEST_WATCHDOG) {
		/* The builder asked to check the watchdog: stall here, as a hung loop would. The
		 * motors are stopped first so that the test is safe on the bench. */
		motor_off();
		static const FLASH char msg[] = "selftest: main loop stalled, expect boot reset=watchdog";
		send_text(msg);
		for (;;)
			;
	}
}

static void poll_link(void)
{
	char reply[CMD_REPLY_MAX];
	int16_t c;
	cmd_status.tx_dropped = uart_tx_dropped();
	cmd_status.rx_lost = uart_rx_lost();
	while ((c = uart_getc()) != UART_NONE) {
		uint8_t n = cmd_feed(&cmd, c, reply, sizeof reply - 2);
		if (n) {
			reply[n++] = '\r';
			reply[n++] = '\n';
			send_line(reply, n);
		}
	}
}

static void send_telemetry(uint32_t now)
{
	char buf[TELEMETRY_LINE_MAX];
	motor_status_t ms;
	motor_get_status(&ms);
	telemetry_frame_t f = { now, &pose, &sonar, &out, nav.has_goal, ms.target[0], ms.target[1] };
	uint8_t n = telemetry_format(buf, sizeof buf, &f);
	/* Leave room for a command's answer: telemetry is the first thing to give way. */
	if (n && uart_tx_free() >= (uint16_t)n + CMD_REPLY_MAX)
		send_line(buf, n);
}

/* Clears the watchdog before anything else can hang: after a watchdog reset some AVRs
 * keep it running at its shortest period. Runs from .init3, before the C runtime's setup. */
__attribute__((naked, used, section(".init3"))) static void early_init(void)
{
	reset_flags = MCUCSR;
	MCUCSR = 0;
	wdt_disable();
}

int main(void)
{
	motor_init();                        /* bridge off first: before anything can go wrong */
	odometry_init(&odo);
	clock_init();
	nav_ok = (nav_init(&nav) == FUZZY_OK);
	cmd_init(&cmd, &cmd_state, &nav.params, &cmd_status);
	sonar_init(NULL);
	uart_init();
	set_sleep_mode(SLEEP_MODE_IDLE);
	sei();
	wdt_enable(WATCHDOG_TIMEOUT);
	boot_banner();
#if defined(DEFAULT_GOAL_X_CM) && defined(DEFAULT_GOAL_Y_CM)
	nav_set_goal(&nav, (int32_t)(DEFAULT_GOAL_X_CM) * 10, (int32_t)(DEFAULT_GOAL_Y_CM) * 10, 0);
	cmd_state.has_goal = 1;
	if (nav_ok)
		nav_go(&nav);
#endif

	for (;;) {
		wdt_reset();
		uint32_t now = clock_ms();
		poll_link();
		apply_commands(now);
		motor_update(now, &odo);
		uint8_t updated = sonar_poll();
		if (nav_ok && (updated || (uint32_t)(now - last_step_ms) >= CONTROL_MAX_PERIOD_MS)) {
			last_step_ms = now;
			control_step(now, updated);
		}
		if (telemetry_period_ms && (uint32_t)(now - last_telemetry_ms) >= telemetry_period_ms) {
			last_telemetry_ms = now;
			send_telemetry(now);
		}
		/* Sleep until the next interrupt (the 1 kHz tick at the latest) unless a result or
		 * a byte is already waiting: checked with interrupts off, so none slips in between. */
		cli();
		if (!sonar_fresh() && !uart_rx_pending()) {
			sleep_enable();
			sei();
			sleep_cpu();
			sleep_disable();
		}
		sei();
	}
}
