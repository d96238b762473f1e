/*
 * robotsim: runs the robot's real firmware ELF in simavr against a world file (README: the simulator).
 *
 *   build/sim/robotsim [options] WORLD        (build/sim/robotsim --help for the options)
 *
 * The simulated robot mirrors the real one part for part, all on simavr cycle timers:
 * five HC-SR04s behind a 74HC151 (sim/sonar_rig.h), two L298N channels with their gear
 * motors (sim/parts/motor_hbridge.h), two quadrature encoders (sim/parts/wheel_encoder.h),
 * and the USART link. A physics step every millisecond advances the motors and the body,
 * feeds the encoders, checks the body against the world (collision ends the run) and the
 * goal (reached ends the run). Movers (world_mover.h) are where they are at each step, for
 * the body and for every ping; a mover that runs into a robot not moving toward it ends the
 * run with result=hit_while_stopped. How honest the world is depends on --profile
 * (docs/simulator.md): `ideal` gives each sensor the world's exact cone range at the moment
 * it pings and moves the body by the wheels' kinematics; `real` (the default) and `harsh`
 * send every ping through the acoustic medium (sim/physics/acoustics.h: beam, specular and
 * rough surfaces, corners, multipath, crosstalk) and drive the wheels through the drive
 * train (sim/physics/drive.h: this robot's motors and wheels, battery, bridge, grip).
 * The infrared rangers (sim/ir_rig.h; --ir off leaves them out) measure their narrow beams
 * against the world's optics (sim/world/world_optics.h) every period of theirs.
 *
 * The goal reaches the firmware as on a real robot: after the boot banner robotsim sends
 * `pose X Y H`, `goal X Y TOL` and `go` on the command link, then the lines of --uart FILE
 * (a line "@T text" is sent at simulated time T seconds instead).
 *
 * --eeprom FILE keeps the MCU's EEPROM (the robot's saved settings) in FILE: loaded before
 * the firmware starts, written back when the run ends, whatever the result; simavr's EEPROM
 * survives the MCU's resets within a run, as the chip's does.
 *
 * Outputs: --svg picture, --csv per control step (from the firmware's robot_snapshot,
 * include/snapshot.h), --uart-log (everything the robot sent), --vcd pin trace. Before the
 * last line a "stats:" line gives the simulation speed, the firmware's CPU load (share of
 * cycles awake) and its stack peak (painted stack). Last line of stdout: the summary.
 * Exit 0 reached, 1 collision, 2 timeout, 3 bad input, 4 unreachable (ev=unreachable from
 * the firmware), 5 stopped (ev=fault or ev=blocked, then no motion for 5 s), 130 Ctrl-C.
 *
 * At the desk (sim/desk/): --pty puts the link on a pseudo-terminal in real time, --gdb
 * holds the MCU for avr-gdb, --html writes a replay page.
 */
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include <sim_cycle_timers.h>
#include <sim_vcd_file.h>

#include "cpu_tasks.h"
#include "drive_rig.h"
#include "eeprom_file.h"
#include "parts/motor_hbridge.h"
#include "parts/wheel_encoder.h"
#include "desk/desk.h"
#include "desk/replay.h"
#include "ir.h"
#include "ir_rig.h"
#include "nav.h"
#include "physics/acoustics.h"
#include "physics/drive.h"
#include "board.h"
#include "robot.h"
#include "simboard.h"
#include "snapshot.h"
#include "sonar_config.h"
#include "sonar_rig.h"
#include "world/csv.h"
#include "world/path.h"
#include "world/svg.h"
#include "world/world.h"
#include "world/world_cli.h"
#include "world/world_mover.h"
#include "world/world_optics.h"
#include "world/world_query.h"

#define PHYS_DT_S       0.001 /* physics step */
#define TRAJ_EVERY_S    0.02  /* trajectory sample for the picture */
#define MAX_TRAJ        200000
#define MAX_HITS        60000
#define BOOT_WAIT_S     3.0 /* no boot banner by then: the firmware is not running */
#define PI              3.14159265358979323846
/* A fault stop is for good when nothing moved for this long after ev=fault / ev=blocked;
 * below these speeds the body is at rest (a braked robot rolls out within half a second). */
#define STOPPED_AFTER_S 5.0
#define REST_CM_S       0.5
#define REST_DEG_S      2.0

typedef struct {
	world_cli_t opt;
	world_t *world;
	path_result_t shortest;
	simboard_t board;
	sonar_rig_t sonar;
	motor_hbridge_t motor[2]; /* 0 = left, 1 = right */
	wheel_encoder_t enc[2];
	avr_vcd_t vcd;
	int vcd_on;
	/* Physics beyond `ideal` (--profile): the drive train and its state. */
	drive_params_t drive;
	drive_state_t drive_state;

	/* True state of the body. */
	double x, y, heading_rad; /* cm, cm, rad */
	double path_cm, min_clear_cm;
	double odo_error_cm; /* the firmware's last published pose from the true one; < 0: none yet */
	double clear_cm;     /* clearance after the last physics step */
	int done;
	world_result_t result;
	double t_end;

	/* Firmware state, read from its robot_snapshot. */
	long snap_addr;
	uint16_t snap_seq;
	int snap_seen;

	/* Recording. */
	svg_pose_t *traj;
	int n_traj;
	double next_traj_s;
	geom_vec_t *hits;
	int n_hits;
	csv_writer_t csv;
	int csv_on;
	FILE *uart_log;
	FILE *svg;      /* --svg, opened before the run, written after it */
	FILE *csv_file; /* --csv */
	eeprom_file_format_t eeprom_format;

	/* Command link. */
	int booted;
	world_uart_script_t script; /* --uart */
	size_t next_line;
	double script_due_s; /* when the script's last line was due (sent, or its wait over) */
	int script_heard;    /* the line an "@when" line awaits has come */
	int script_done;     /* every line was due (--uart-end ends the run then) */

	/* Early ends: the firmware's own verdicts on the link. */
	int stop_armed;       /* the last event was ev=fault or ev=blocked */
	char last_event[16];  /* the state of the firmware's last ev= line ("none": none) */
	double stop_event_s;  /* ... sent at this time */
	double last_motion_s; /* the body last moved at this time */

	/* The infrared rangers (ir_on 0: none fitted, as with --ir off). */
	ir_rig_t ir;
	int ir_on;

	/* The desk: pseudo-terminal, debugger, replay page. */
	desk_t desk;
	int fw_has_goal; /* the goal the firmware acknowledged ("ok goal x= y=") */
	double fw_goal_x, fw_goal_y;
} sim_t;

static sim_t sim;

static double now_s(void)
{
	return simboard_time_s(&sim.board);
}

/* ---- the firmware's snapshot ------------------------------------------------------ */

static uint16_t rd16(long a)
{
	return (uint16_t)simboard_peek(&sim.board, a, 2);
}

/* Reads the snapshot field by field (the AVR's layout, include/snapshot.h). Returns 1 when a
 * new complete control step is there. */
static int read_snapshot(robot_snapshot_t *s)
{
	if (sim.snap_addr < 0)
		return 0;
	long a = sim.snap_addr;
	uint16_t seq = rd16(a + offsetof(robot_snapshot_t, seq));
	/* Odd: being written; 0: not written since the (last) reset; the same: no new step. */
	if ((seq & 1) || seq == 0 || (sim.snap_seen && seq == sim.snap_seq))
		return 0;
	sim.snap_seq = seq;
	sim.snap_seen = 1;
	uint8_t *d = sim.board.avr->data;
	s->seq = seq;
	s->state = d[a + offsetof(robot_snapshot_t, state)];
	s->side = d[a + offsetof(robot_snapshot_t, side)];
	s->odo_x_mm = (int32_t)simboard_peek(&sim.board, a + offsetof(robot_snapshot_t, odo_x_mm), 4);
	s->odo_y_mm = (int32_t)simboard_peek(&sim.board, a + offsetof(robot_snapshot_t, odo_y_mm), 4);
	s->odo_heading_cdeg = (int16_t)rd16(a + offsetof(robot_snapshot_t, odo_heading_cdeg));
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++)
		s->sonar_cm[i] = rd16(a + offsetof(robot_snapshot_t, sonar_cm) + 2 * i);
	s->fault_mask = d[a + offsetof(robot_snapshot_t, fault_mask)];
	s->has_p = d[a + offsetof(robot_snapshot_t, has_p)];
	s->d_mm = rd16(a + offsetof(robot_snapshot_t, d_mm));
	s->alpha_cdeg = (int16_t)rd16(a + offsetof(robot_snapshot_t, alpha_cdeg));
	s->theta_cdeg = (int16_t)rd16(a + offsetof(robot_snapshot_t, theta_cdeg));
	s->left_cmd_mm_s = (int16_t)rd16(a + offsetof(robot_snapshot_t, left_cmd_mm_s));
	s->right_cmd_mm_s = (int16_t)rd16(a + offsetof(robot_snapshot_t, right_cmd_mm_s));
	s->v_cmd_mm_s = (int16_t)rd16(a + offsetof(robot_snapshot_t, v_cmd_mm_s));
	s->omega_cmd_cdeg_s = (int16_t)rd16(a + offsetof(robot_snapshot_t, omega_cmd_cdeg_s));
	s->why = rd16(a + offsetof(robot_snapshot_t, why));
	s->heading_cmd_cdeg = (int16_t)rd16(a + offsetof(robot_snapshot_t, heading_cmd_cdeg));
	for (int k = 0; k < SNAPSHOT_IRS; k++)
		s->ir_cm[k] = d[a + offsetof(robot_snapshot_t, ir_cm) + k];
	s->ir_flags = d[a + offsetof(robot_snapshot_t, ir_flags)];
	return 1;
}

/* ---- the infrared rangers ----------------------------------------------------------- */

#define IR_BEAM_REACH_CM 150.0 /* farther, the part's output is at its floor anyway */

/* The true distance ranger k's beam measures now (cm), or NAN when no light returns. */
static double ir_true_cm(int k)
{
	double dir = sim.heading_rad * 180.0 / PI + ir_rig_bearing_deg(k), d;
	double sx = sim.x + sim.world->body_r * cos(dir * PI / 180.0);
	double sy = sim.y + sim.world->body_r * sin(dir * PI / 180.0);
	if (!world_ir_beam_at(sim.world, now_s(), sx, sy, dir, IR_BEAM_HALF_DEG, IR_BEAM_REACH_CM, &d))
		return NAN;
	return d;
}

/* The GP2Y0A21 asks at each of its measurements. */
static double ir_range(void *ctx, const gp2y0a21_t *part)
{
	(void)ctx;
	double d = ir_true_cm(part->index);
	return isnan(d) ? GP2Y0A21_NO_TARGET : d;
}

/* The CSV's infrared columns: ir0.. (the firmware's ranges: IR_NEAR_CM means nearer than
 * 10 cm; empty: nothing within 80 cm, faulty, or no rangers), true_ir0.., fused0..4 (the
 * picture the navigation used, fused again from the snapshot as the firmware fused it:
 * fusion.h), ir_fault (hex; empty without rangers). */
#define IR_CSV_COLUMNS (2 * IR_COUNT + ROBOT_SONAR_COUNT + 1)
static const char *const ir_csv_names[] = {
	"ir0",    "ir1",    "ir2",    "true_ir0", "true_ir1", "true_ir2",
	"fused0", "fused1", "fused2", "fused3",   "fused4",   "ir_fault",
};

static const char *csv_number(char *buf, size_t size, double v)
{
	if (isnan(v))
		return NULL;
	snprintf(buf, size, "%.6g", v);
	return buf;
}

static void ir_csv_fields(const robot_snapshot_t *s, const uint16_t max_cm[ROBOT_SONAR_COUNT],
                          char text[IR_CSV_COLUMNS][16], const char *field[IR_CSV_COLUMNS])
{
	int c = 0;
	for (int k = 0; k < IR_COUNT; k++, c++) {
		uint8_t cm = s->ir_cm[k];
		field[c] = (cm == IR_CM_UNUSABLE || cm == IR_CM_FAR)
		                   ? NULL
		                   : csv_number(text[c], sizeof text[c], cm);
	}
	for (int k = 0; k < IR_COUNT; k++, c++)
		field[c] = sim.ir_on ? csv_number(text[c], sizeof text[c], ir_true_cm(k)) : NULL;
	nav_sonar_t p;
	ir_rig_fused(s, &p);
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++, c++) {
		int unknown = ((p.fault_mask & ~p.partial_mask) >> i) & 1;
		int no_echo = p.range_cm[i] == s->sonar_cm[i] && s->sonar_cm[i] >= max_cm[i];
		field[c] = (unknown || no_echo) ? NULL : csv_number(text[c], sizeof text[c], p.range_cm[i]);
	}
	snprintf(text[c], sizeof text[c], "%02x", s->ir_flags & 0x07);
	field[c] = (s->ir_flags >> SNAPSHOT_IR_VERDICT_SHIFT) == IR_BANK_PRESENT ? text[c] : NULL;
}

static void write_csv_row(const robot_snapshot_t *s)
{
	csv_row_t r;
	double range[ROBOT_SONAR_COUNT];
	world_sonar_ranges_at(sim.world, now_s(), sim.x, sim.y, sim.heading_rad * 180.0 / PI, range,
	                      NULL);
	r.t_s = now_s();
	r.x_cm = sim.x;
	r.y_cm = sim.y;
	r.heading_deg = remainder(sim.heading_rad * 180.0 / PI, 360.0);
	r.odo_x_cm = s->odo_x_mm / 10.0;
	r.odo_y_cm = s->odo_y_mm / 10.0;
	r.odo_heading_deg = s->odo_heading_cdeg / 100.0;
	/* As telemetry's s=: a faulty sensor's range and no echo (the reading is the sensor's
	 * range) are empty fields. */
	static const uint16_t max_cm[ROBOT_SONAR_COUNT] = { SONAR_MAX_CM_EACH };
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++) {
		r.true_cm[i] = range[i];
		int unusable = ((s->fault_mask >> i) & 1) || s->sonar_cm[i] >= max_cm[i] ||
		               s->sonar_cm[i] < ROBOT_SONAR_MIN_CM;
		r.sonar_cm[i] = unusable ? NAN : (double)s->sonar_cm[i];
	}
	r.side = s->has_p ? (s->side ? 'R' : 'L') : 0;
	r.d_cm = s->has_p ? s->d_mm / 10.0 : NAN;
	r.alpha_deg = s->has_p ? s->alpha_cdeg / 100.0 : NAN;
	r.theta_deg = s->has_p ? s->theta_cdeg / 100.0 : NAN;
	r.left_cmd = s->left_cmd_mm_s / 10.0; /* cm/s */
	r.right_cmd = s->right_cmd_mm_s / 10.0;
	/* The state by name and the masks in hex, as the link shows them. */
	char v[16], w[16], fm[8], why[8], cl[24];
	snprintf(v, sizeof v, "%.6g", s->v_cmd_mm_s / 10.0);
	snprintf(w, sizeof w, "%.6g", s->omega_cmd_cdeg_s / 100.0);
	snprintf(fm, sizeof fm, "%02x", s->fault_mask);
	snprintf(why, sizeof why, "%04x", s->why);
	snprintf(cl, sizeof cl, "%.2f", sim.clear_cm);
	const char *extra[6 + IR_CSV_COLUMNS] = { v, w, nav_state_name(s->state), fm, why, cl };
	char ir_text[IR_CSV_COLUMNS][16];
	ir_csv_fields(s, max_cm, ir_text, extra + 6);
	csv_row_text(&sim.csv, &r, extra);
}

/* ---- the world, as the parts see it ---------------------------------------------- */

/* The HC-SR04 asks at its burst: the exact range of its cone from where it sits now, the
 * movers where they are now. */
static double sonar_range(void *ctx, const struct hcsr04 *part)
{
	(void)ctx;
	double sx, sy, dir, range;
	geom_vec_t hit;
	world_sonar_pose(sim.x, sim.y, sim.heading_rad * 180.0 / PI, part->index, sim.world->body_r,
	                 &sx, &sy, &dir);
	if (!world_sonar_range_at(sim.world, now_s(), sx, sy, dir, WORLD_SONAR_HALF_DEG,
	                          WORLD_SONAR_MAX_CM, &range, &hit))
		return HCSR04_NO_TARGET;
	if (sim.n_hits < MAX_HITS)
		sim.hits[sim.n_hits++] = hit;
	return range;
}

/* The acoustic medium asks where sensor i is now. */
static acoustic_xdcr_t sonar_pose(void *ctx, int i)
{
	(void)ctx;
	acoustic_xdcr_t x;
	world_sonar_pose(sim.x, sim.y, sim.heading_rad * 180.0 / PI, i, sim.world->body_r, &x.x, &x.y,
	                 &x.dir_deg);
	return x;
}

/* An echo ended a sensor's pulse: where it came from, for the picture. */
static void sonar_hit(void *ctx, int i, double x, double y, int foreign)
{
	(void)ctx;
	(void)i;
	(void)foreign;
	if (sim.n_hits < MAX_HITS)
		sim.hits[sim.n_hits++] = geom_v(x, y);
}

/* Set by finish() and by Ctrl-C: simboard_run() returns at the next instruction. */
static volatile int stop_run;
static volatile sig_atomic_t got_signal;

static void on_signal(int signo)
{
	got_signal = signo;
	stop_run = 1;
}

static void finish(world_result_t result)
{
	if (sim.done)
		return;
	sim.done = 1;
	stop_run = 1;
	sim.result = result;
	sim.t_end = now_s();
}

/* The body touches mover k: the robot's doing (a collision) when it was moving toward the
 * mover, else the mover ran into it (world_mover.h). v: the body's velocity (cm/s). */
static world_result_t mover_contact(int k, geom_vec_t v, double t)
{
	const world_mover_t *m = &sim.world->movers[k];
	geom_vec_t c = world_mover_position(m, t);
	geom_vec_t mv = world_mover_velocity(m, t);
	double toward = world_closing_speed(sim.x, sim.y, v.x, v.y, c);
	double mover_speed = world_closing_speed(c.x, c.y, mv.x, mv.y, geom_v(sim.x, sim.y));
	int robots = toward > WORLD_TOWARD_CM_S;
	fprintf(stderr,
	        "robotsim: at t=%.3f s %s the mover of line %d (the robot at %.1f cm/s toward it, "
	        "the mover at %.1f cm/s toward the robot)\n",
	        t, robots ? "the robot drove into" : "the robot was hit by", m->line, toward,
	        mover_speed);
	return robots ? WORLD_RESULT_COLLISION : WORLD_RESULT_HIT_WHILE_STOPPED;
}

/* Every PHYS_DT_S: motors, kinematics, encoders, world, recording. */
static avr_cycle_count_t physics_step(avr_t *avr, avr_cycle_count_t when, void *param)
{
	(void)param;
	if (sim.done)
		return 0;
	double travel_mm[2], ds_cm, dth;
	if (sim.opt.profile == WORLD_PROFILE_IDEAL) {
		for (int i = 0; i < 2; i++) {
			double v0 = sim.motor[i].speed_mm_s;
			double v1 = motor_hbridge_step(&sim.motor[i], PHYS_DT_S);
			travel_mm[i] = 0.5 * (v0 + v1) * PHYS_DT_S;
			wheel_encoder_move(&sim.enc[i], travel_mm[i], PHYS_DT_S);
		}
		/* Differential drive, exact for a constant arc over the step (midpoint heading). */
		ds_cm = 0.5 * (travel_mm[0] + travel_mm[1]) / 10.0;
		dth = (travel_mm[1] - travel_mm[0]) / ROBOT_TRACK_MM;
	} else {
		/* Supply, motors, currents, grip; the encoders see the wheels' true rotation, the
		 * body moves over the ground. */
		motor_hbridge_t *const m[2] = { &sim.motor[0], &sim.motor[1] };
		drive_step(&sim.drive, &sim.drive_state, m, PHYS_DT_S, travel_mm, &ds_cm, &dth);
		for (int i = 0; i < 2; i++)
			wheel_encoder_move(&sim.enc[i], travel_mm[i], PHYS_DT_S);
	}
	if (sim.opt.lifted)
		ds_cm = dth = 0.0; /* on a box: the wheels turn, the robot stays where it is */
	double mid = sim.heading_rad + 0.5 * dth;
	sim.x += ds_cm * cos(mid);
	sim.y += ds_cm * sin(mid);
	sim.heading_rad = remainder(sim.heading_rad + dth, 2.0 * PI);
	sim.path_cm += fabs(ds_cm);

	if (fabs(ds_cm) > REST_CM_S * PHYS_DT_S || fabs(dth) > REST_DEG_S * PI / 180.0 * PHYS_DT_S)
		sim.last_motion_s = now_s();

	double t = now_s();
	int mover;
	double fixed = world_clearance(sim.world, sim.x, sim.y, sim.world->body_r, NULL);
	double moving = world_movers_clearance(sim.world, t, sim.x, sim.y, sim.world->body_r, &mover);
	double clear = fmin(fixed, moving);
	sim.clear_cm = clear;
	if (clear < sim.min_clear_cm)
		sim.min_clear_cm = clear;
	if (t >= sim.next_traj_s && sim.n_traj < MAX_TRAJ) {
		sim.traj[sim.n_traj++] = (svg_pose_t){ t, sim.x, sim.y, sim.heading_rad * 180.0 / PI };
		sim.next_traj_s = t + TRAJ_EVERY_S;
	}
	robot_snapshot_t snap;
	if (read_snapshot(&snap)) {
		/* Driving on again: the stop was not for good. */
		if (snap.state == NAV_DRIVING || snap.state == NAV_AVOIDING)
			sim.stop_armed = 0;
		sim.odo_error_cm = hypot(snap.odo_x_mm / 10.0 - sim.x, snap.odo_y_mm / 10.0 - sim.y);
		if (sim.csv_on)
			write_csv_row(&snap);
		desk_record(&sim.desk, &snap, t, sim.x, sim.y, sim.heading_rad * 180.0 / PI, sim.clear_cm);
	}

	if (fixed < 0.0)
		finish(WORLD_RESULT_COLLISION);
	else if (moving < 0.0)
		finish(mover_contact(
				mover, geom_v(ds_cm / PHYS_DT_S * cos(mid), ds_cm / PHYS_DT_S * sin(mid)), t));
	else if (hypot(sim.world->goal_x - sim.x, sim.world->goal_y - sim.y) <= sim.world->goal_tol)
		finish(WORLD_RESULT_REACHED);
	else if (sim.stop_armed && t - fmax(sim.stop_event_s, sim.last_motion_s) >= STOPPED_AFTER_S)
		finish(WORLD_RESULT_STOPPED);
	else if (t >= sim.opt.timeout_s)
		finish(WORLD_RESULT_TIMEOUT);
	else if (sim.opt.uart_end && sim.script_done && simboard_uart_queued(&sim.board) == 0)
		finish(WORLD_RESULT_INTERRUPTED); /* the script has said all it had to say */
	return sim.done ? 0 : when + (avr_cycle_count_t)(PHYS_DT_S * avr->frequency);
}

/* ---- the command link ------------------------------------------------------------ */

/* Queues a line and its "\n", whole: simboard paces them as the USART takes them. */
static void send_line(const char *text, size_t len)
{
	if (simboard_uart_send(&sim.board, text, len) != 0 ||
	    simboard_uart_send(&sim.board, "\n", 1) != 0) {
		fprintf(stderr, "robotsim: the command link's send queue ran out of memory\n");
		exit(WORLD_EXIT_USAGE);
	}
}

static void send_text(const char *text)
{
	send_line(text, strlen(text));
}

static avr_cycle_count_t script_timer(avr_t *avr, avr_cycle_count_t when, void *param);

/* The --uart script from where it stands: sends, in order, every line that is due now
 * (an "@T" line at its time, an "@+S" line S s after the line before it, an "@when" line
 * once its line has come from the robot; an untimed line at once) and stops at the first
 * that must wait. Returns the cycle at which that one is due, or 0 (none, or it awaits a
 * line from the robot). */
static avr_cycle_count_t script_run(void)
{
	const world_uart_script_t *sc = &sim.script;
	avr_t *avr = sim.board.avr;
	double t = now_s();
	while (sim.next_line < sc->n && !sim.done) {
		const world_uart_line_t *l = &sc->lines[sim.next_line];
		if (l->when == WORLD_UART_WHEN && !sim.script_heard)
			return 0;
		double due = l->when == WORLD_UART_AFTER ? sim.script_due_s + l->at_s
		             : l->when == WORLD_UART_AT  ? l->at_s
		                                         : t;
		if (due > t)
			return avr->cycle + (avr_cycle_count_t)((due - t) * avr->frequency) + 1;
		if (!l->wait_only)
			send_line(l->text, l->len);
		sim.script_due_s = t;
		sim.script_heard = 0;
		sim.next_line++;
	}
	sim.script_done = 1;
	return 0;
}

/* The script's next line is due at a time. */
static avr_cycle_count_t script_timer(avr_t *avr, avr_cycle_count_t when, void *param)
{
	(void)avr;
	(void)when;
	(void)param;
	return script_run();
}

/* Runs the script on, and arms its timer for the line that waits for its time. */
static void script_resume(void)
{
	avr_cycle_count_t at = script_run();
	if (at)
		avr_cycle_timer_register(sim.board.avr, at - sim.board.avr->cycle, script_timer, NULL);
}

/* An event line "ev=STATE ..." from the firmware: the verdicts that end a run early. */
static void on_event(const char *state)
{
	size_t n = strcspn(state, " ");
	/* Only a known word (the firmware's NAV states are short lowercase words): a garbled line
	 * must not put spaces or an unbounded string into the stats line. */
	size_t w = 0;
	while (w < n && w < sizeof sim.last_event - 1 && state[w] >= 'a' && state[w] <= 'z')
		w++;
	if (w == n && n > 0) {
		memcpy(sim.last_event, state, n);
		sim.last_event[n] = '\0';
	}
	if (n == 11 && strncmp(state, "unreachable", n) == 0) {
		finish(WORLD_RESULT_UNREACHABLE);
	} else if ((n == 5 && strncmp(state, "fault", n) == 0) ||
	           (n == 7 && strncmp(state, "blocked", n) == 0)) {
		sim.stop_armed = 1;
		sim.stop_event_s = now_s();
	} else {
		sim.stop_armed = 0;
	}
}

static void on_uart_line(void *ctx, const char *line)
{
	(void)ctx;
	if (sim.uart_log)
		fprintf(sim.uart_log, "%.3f %s\n", now_s(), line);
	if (strncmp(line, "ev=", 3) == 0)
		on_event(line + 3);
	/* The builder's tape measure: where the robot truly is when it says where it believes
	 * it is. */
	if (sim.uart_log && strncmp(line, "ok status", 9) == 0)
		fprintf(sim.uart_log, "%.3f # robotsim: true pose x=%.2f y=%.2f h=%.2f\n", now_s(), sim.x,
		        sim.y, remainder(sim.heading_rad * 180.0 / PI, 360.0));
	/* A line an "@when" line of the script awaits. */
	if (sim.booted && sim.next_line < sim.script.n) {
		const world_uart_line_t *l = &sim.script.lines[sim.next_line];
		if (l->when == WORLD_UART_WHEN && strncmp(line, l->awaits, strlen(l->awaits)) == 0) {
			sim.script_heard = 1;
			script_resume();
		}
	}
	if (strncmp(line, "ok goal ", 8) == 0 &&
	    sscanf(line + 8, "x=%lf y=%lf", &sim.fw_goal_x, &sim.fw_goal_y) == 2)
		sim.fw_has_goal = 1; /* the replay page draws P from the firmware's own goal */
	if (sim.booted || strncmp(line, "boot", 4) != 0)
		return;
	sim.booted = 1;
	if (sim.opt.pty)
		return; /* at the desk the user sets the pose and the goal, as on the bench */
	/* The banner: the robot listens now. Set its pose and goal, start it, as a builder would. */
	char buf[128];
	snprintf(buf, sizeof buf, "pose %.1f %.1f %.1f", sim.world->x, sim.world->y,
	         remainder(sim.world->heading_deg, 360.0));
	send_text(buf);
	snprintf(buf, sizeof buf, "goal %.1f %.1f %.1f", sim.world->goal_x, sim.world->goal_y,
	         sim.world->goal_tol);
	send_text(buf);
	send_text("go");
	script_resume();
}

/* ---- set-up ---------------------------------------------------------------------- */

static void on_mcu_reset(void *ctx);

/* The --dead and --stuck sensors fail now (at the start, or at --fail-at). */
static avr_cycle_count_t fail_sensors(avr_t *avr, avr_cycle_count_t when, void *param)
{
	(void)avr;
	(void)when;
	(void)param;
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++) {
		if ((sim.opt.stuck_mask >> i) & 1)
			hcsr04_set_mode(&sim.sonar.sensor[i], HCSR04_STUCK);
		else if ((sim.opt.dead_mask >> i) & 1)
			hcsr04_set_mode(&sim.sonar.sensor[i], HCSR04_DEAD);
	}
	if (sim.uart_log && (sim.opt.stuck_mask | sim.opt.dead_mask))
		fprintf(sim.uart_log, "%.3f # robotsim: sensors failed (dead %02x, stuck %02x)\n", now_s(),
		        sim.opt.dead_mask, sim.opt.stuck_mask);
	for (int k = 0; sim.ir_on && k < IR_COUNT; k++) {
		if ((sim.opt.ir_stuck_mask >> k) & 1)
			gp2y0a21_set_mode(&sim.ir.part[k], GP2Y0A21_STUCK);
		else if ((sim.opt.ir_dead_mask >> k) & 1)
			gp2y0a21_set_mode(&sim.ir.part[k], GP2Y0A21_UNPLUGGED);
	}
	if (sim.uart_log && (sim.opt.ir_stuck_mask | sim.opt.ir_dead_mask))
		fprintf(sim.uart_log, "%.3f # robotsim: rangers failed (unplugged %02x, stuck %02x)\n",
		        now_s(), sim.opt.ir_dead_mask, sim.opt.ir_stuck_mask);
	return 0;
}

/* The infrared rangers on the ADC: fitted with --ir on, or by default when the firmware has
 * them (its ir_rangers); left out, the ADC inputs read 0 V as on a board without them. */
static void wire_ir(void)
{
	sim.ir_on = sim.opt.ir >= 0 ? sim.opt.ir : simboard_symbol(&sim.board, "ir_rangers") >= 0;
	if (!sim.ir_on)
		return;
	ir_rig_init(&sim.ir, sim.board.avr, sim.opt.seed + 1000u);
	ir_rig_set_range_fn(&sim.ir, ir_range, NULL);
	/* Typical parts with their supply capacitor: 8 mV of noise a measurement, a 100-200 mV
	 * spike on one conversion in a hundred. */
	ir_rig_set_parts(&sim.ir, 0.0, 8.0, 0.01, 200.0);
}

static void wire_parts(void)
{
	avr_t *avr = sim.board.avr;
	wire_ir();
	sonar_rig_init(&sim.sonar, avr);
	sonar_rig_set_range_fn(&sim.sonar, sonar_range, NULL);
	sonar_rig_set_noise(&sim.sonar, sim.opt.noise_cm, sim.opt.dropout, sim.opt.seed);
	if (sim.opt.profile != WORLD_PROFILE_IDEAL) {
		acoustic_params_t ap;
		hcsr04_module_t mod = hcsr04_module_default();
		acoustic_params_real(&ap);
		if (sim.opt.profile == WORLD_PROFILE_HARSH) {
			acoustic_params_harsh(&ap);
			mod.noise_cm *= 2.0; /* twice the module's noise */
			mod.noise_frac *= 2.0;
		}
		sonar_rig_set_acoustics(&sim.sonar, sim.world, &ap, &mod, sim.opt.temp_c, sonar_pose, NULL,
		                        sonar_hit, NULL);
	}
	if (sim.opt.fail_at_s > 0)
		avr_cycle_timer_register(avr, (avr_cycle_count_t)(sim.opt.fail_at_s * avr->frequency),
		                         fail_sensors, NULL);
	else
		fail_sensors(avr, 0, NULL);
	drive_rig_motors(avr, sim.motor);
	if (sim.opt.profile != WORLD_PROFILE_IDEAL)
		for (int i = 0; i < 2; i++)
			drive_setup_motor(&sim.drive, i, &sim.motor[i]);
	drive_rig_encoders(avr, sim.enc);
	simboard_uart_listen(&sim.board, on_uart_line, NULL);
	simboard_on_reset(&sim.board, on_mcu_reset, NULL);
	avr_cycle_timer_register(avr, (avr_cycle_count_t)(PHYS_DT_S * avr->frequency), physics_step,
	                         NULL);
}

/* --cpu-tasks: every step of the core counted where it ran. */
static cpu_tasks_t cpu_tasks;

static void count_cpu_step(void *ctx, uint32_t pc, uint64_t awake, uint64_t asleep)
{
	cpu_tasks_count(ctx, pc, awake, asleep);
}

/* A reset of the MCU (the watchdog) also wiped simavr's cycle timers. The world goes on:
 * re-arm the physics and the pending link lines and failures; a ping in flight is lost, as
 * it would be if the module missed it. The robot is not sent its goal again: after a reset
 * it stays where it is, stopped, until told otherwise, as on the real board. */
static void on_mcu_reset(void *ctx)
{
	(void)ctx;
	avr_t *avr = sim.board.avr;
	if (sim.uart_log)
		fprintf(sim.uart_log, "%.3f # robotsim: MCU reset\n", now_s());
	sim.stop_armed = 0; /* a reset is no fault report: the robot waits for a new go */
	avr_cycle_timer_register(avr, 1, physics_step, NULL);
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++)
		hcsr04_set_mode(&sim.sonar.sensor[i], sim.sonar.sensor[i].mode);
	if (sim.ir_on)
		ir_rig_restart(&sim.ir);
	if (sim.booted && sim.next_line < sim.script.n)
		script_resume();
	if (sim.opt.fail_at_s > now_s())
		avr_cycle_timer_register(
				avr, (avr_cycle_count_t)((sim.opt.fail_at_s - now_s()) * avr->frequency),
				fail_sensors, NULL);
}

/* One pin of the board as a one-bit VCD signal. */
static void vcd_add_pin(char port, int bit, const char *name)
{
	avr_vcd_add_signal(&sim.vcd, simboard_pin(&sim.board, port, bit), 1, name);
}

/* Trigger, echo and PWM pins for gtkwave. */
static int start_vcd(const char *path)
{
	avr_t *avr = sim.board.avr;
	if (avr_vcd_init(avr, path, &sim.vcd, 1000) != 0)
		return -1;
	char name[32];
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++) {
		snprintf(name, sizeof name, "trig%d", i);
		vcd_add_pin(BOARD_PORT_CHAR(PIN_SONAR_TRIG_PORT), PIN_SONAR_TRIG_BIT0 + i, name);
	}
	vcd_add_pin(BOARD_PORT_CHAR(PIN_ECHO_PORT), PIN_ECHO_BIT, "echo");
	vcd_add_pin(BOARD_PORT_CHAR(PIN_MOTOR_L_EN_PORT), PIN_MOTOR_L_EN_BIT, "pwm_left");
	vcd_add_pin(BOARD_PORT_CHAR(PIN_MOTOR_R_EN_PORT), PIN_MOTOR_R_EN_BIT, "pwm_right");
	vcd_add_pin(BOARD_PORT_CHAR(PIN_ENC_L_A_PORT), PIN_ENC_L_A_BIT, "enc_left_a");
	vcd_add_pin(BOARD_PORT_CHAR(PIN_ENC_R_A_PORT), PIN_ENC_R_A_BIT, "enc_right_a");
	if (avr_vcd_start(&sim.vcd) != 0)
		return -1;
	sim.vcd_on = 1;
	return 0;
}

/* ---- the files robotsim reads and writes, checked before the run -------------------- */

/* An input that is missing or a directory (which fopen takes on Linux) gets its message. */
static int check_input(const char *opt, const char *path)
{
	struct stat st;
	if (stat(path, &st) != 0) {
		fprintf(stderr, "robotsim: %s %s: %s\n", opt, path, strerror(errno));
		return -1;
	}
	if (S_ISDIR(st.st_mode)) {
		fprintf(stderr, "robotsim: %s %s: is a directory, not a file\n", opt, path);
		return -1;
	}
	return 0;
}

/* --eeprom: the file into the MCU's EEPROM before the run, and back after it. */
static int load_eeprom(void)
{
	char err[512];
	size_t size;
	uint8_t *ee = eeprom_file_mcu(sim.board.avr, &size);
	if (!ee) {
		fprintf(stderr, "robotsim: the simulated MCU has no EEPROM\n");
		return -1;
	}
	if (eeprom_file_load(sim.opt.eeprom, ee, size, &sim.eeprom_format, err, sizeof err) != 0) {
		fprintf(stderr, "robotsim: --eeprom %s\n", err);
		return -1;
	}
	/* Created now if missing, so that a path that cannot be written fails before the run. */
	FILE *f = fopen(sim.opt.eeprom, "ab");
	if (!f || fclose(f) != 0) {
		fprintf(stderr, "robotsim: --eeprom %s: %s\n", sim.opt.eeprom, strerror(errno));
		return -1;
	}
	return 0;
}

/* The same regular file, or the same path to a file not made yet (an input overwritten
 * by an output, two outputs in one file); /dev/null twice is fine. */
static int same_file(const char *a, const char *b)
{
	struct stat sa, sb;
	if (stat(a, &sa) != 0)
		return strcmp(a, b) == 0;
	return S_ISREG(sa.st_mode) && stat(b, &sb) == 0 && sa.st_dev == sb.st_dev &&
	       sa.st_ino == sb.st_ino;
}

typedef struct {
	const char *opt, *path;
} named_file_t;

/* Checks every output path against the inputs and each other, then opens the outputs
 * robotsim writes itself (--vcd is simavr's: tried here, opened when its trace starts;
 * --html is opened with the desk). Before the run, so that a mistyped path costs nothing. */
static int open_outputs(const char *fw)
{
	const named_file_t in[] = { { "WORLD", sim.opt.world },
		                        { "--uart", sim.opt.uart },
		                        { "--firmware", fw } };
	const named_file_t out[] = { { "--svg", sim.opt.svg },
		                         { "--csv", sim.opt.csv },
		                         { "--uart-log", sim.opt.uart_log },
		                         { "--vcd", sim.opt.vcd },
		                         { "--html", sim.opt.html } };
	const int n_in = (int)(sizeof in / sizeof in[0]), n_out = (int)(sizeof out / sizeof out[0]);
	for (int i = 0; i < n_out; i++) {
		if (!out[i].path)
			continue;
		struct stat st;
		if (stat(out[i].path, &st) == 0 && S_ISDIR(st.st_mode)) {
			fprintf(stderr, "robotsim: %s %s: is a directory, not a file\n", out[i].opt,
			        out[i].path);
			return -1;
		}
		for (int k = 0; k < n_in; k++)
			if (in[k].path && same_file(out[i].path, in[k].path)) {
				fprintf(stderr, "robotsim: %s %s would overwrite the %s file\n", out[i].opt,
				        out[i].path, in[k].opt);
				return -1;
			}
		for (int k = 0; k < i; k++)
			if (out[k].path && same_file(out[i].path, out[k].path)) {
				fprintf(stderr, "robotsim: %s and %s both write %s\n", out[k].opt, out[i].opt,
				        out[i].path);
				return -1;
			}
	}
	FILE *vcd_probe = NULL;
	/* --html: the desk's */
	FILE **files[] = { &sim.svg, &sim.csv_file, &sim.uart_log, &vcd_probe };
	for (int i = 0; i < (int)(sizeof files / sizeof files[0]); i++) {
		if (out[i].path && !(*files[i] = fopen(out[i].path, "w"))) {
			fprintf(stderr, "robotsim: %s %s: %s\n", out[i].opt, out[i].path, strerror(errno));
			return -1;
		}
	}
	if (vcd_probe)
		fclose(vcd_probe); /* writable: simavr opens it again when the trace starts */
	if (sim.csv_file) {
		const char *extra[6 + IR_CSV_COLUMNS] = { "v_cmd", "omega_cmd_deg_s", "state", "fault_mask",
			                                      "why",   "clearance_cm" };
		for (int k = 0; k < IR_COUNT; k++) {
			extra[6 + k] = ir_csv_names[k];
			extra[6 + IR_COUNT + k] = ir_csv_names[3 + k];
		}
		for (int c = 2 * IR_COUNT; c < IR_CSV_COLUMNS; c++)
			extra[6 + c] = ir_csv_names[6 + c - 2 * IR_COUNT];
		if (csv_begin(&sim.csv, sim.csv_file, extra, 6 + IR_CSV_COLUMNS) != 0) {
			fprintf(stderr, "robotsim: --csv %s: %s\n", sim.opt.csv, strerror(errno));
			return -1;
		}
		sim.csv_on = 1;
	}
	return 0;
}

/* Closes an output, saying so when any write to it failed. */
static int close_output(const char *opt, const char *path, FILE *f)
{
	errno = 0;
	int bad = fflush(f) != 0 || ferror(f);
	int e = errno;
	if (fclose(f) != 0 && !bad) {
		bad = 1;
		e = errno;
	}
	if (bad)
		fprintf(stderr, "robotsim: %s %s: write error: %s\n", opt, path, strerror(e ? e : EIO));
	return bad ? -1 : 0;
}

static int save_eeprom(void)
{
	char err[512];
	size_t size;
	uint8_t *ee = eeprom_file_mcu(sim.board.avr, &size);
	if (ee &&
	    eeprom_file_save(sim.opt.eeprom, ee, 0, size, sim.eeprom_format, err, sizeof err) == 0)
		return 0;
	fprintf(stderr, "robotsim: --eeprom %s\n", ee ? err : "the simulated MCU has no EEPROM");
	return -1;
}

static int write_outputs(const char *summary)
{
	int status = 0;
	if (sim.opt.svg) {
		int hit = sim.result == WORLD_RESULT_COLLISION ||
		          sim.result == WORLD_RESULT_HIT_WHILE_STOPPED;
		svg_end_t end = sim.result == WORLD_RESULT_REACHED ? SVG_END_REACHED
		                : hit                              ? SVG_END_COLLISION
		                                                   : SVG_END_TIMEOUT;
		svg_run_t run = {
			.title = summary,
			.traj = sim.traj,
			.n_traj = sim.n_traj,
			.hits = sim.hits,
			.n_hits = sim.n_hits,
			.shortest = sim.shortest.status == PATH_OK ? sim.shortest.points : NULL,
			.n_shortest = sim.shortest.status == PATH_OK ? sim.shortest.n_points : 0,
			.outline_every_s = 1.0,
			.end = end,
		};
		int bad = svg_write(sim.svg, sim.world, &run) != 0;
		if (close_output("--svg", sim.opt.svg, sim.svg) != 0)
			status = -1;
		else if (bad) {
			fprintf(stderr, "robotsim: --svg %s: the picture could not be drawn\n", sim.opt.svg);
			status = -1;
		}
	}
	if (sim.csv_on && close_output("--csv", sim.opt.csv, sim.csv_file) != 0)
		status = -1; /* csv_begin() left the file to us: closing it is all */
	if (sim.uart_log && close_output("--uart-log", sim.opt.uart_log, sim.uart_log) != 0)
		status = -1;
	if (sim.vcd_on) {
		/* simavr closes the trace without a look at its errors: look first. */
		errno = 0;
		if (fflush(sim.vcd.output) != 0 || ferror(sim.vcd.output)) {
			fprintf(stderr, "robotsim: --vcd %s: write error: %s\n", sim.opt.vcd,
			        strerror(errno ? errno : EIO));
			status = -1;
		}
		avr_vcd_stop(&sim.vcd);
	}
	if (sim.opt.html) {
		replay_run_t run = {
			.title = summary,
			.frames = sim.desk.frames,
			.n_frames = sim.desk.n_frames,
			.truth = 1,
			.hits = sim.hits,
			.n_hits = sim.n_hits,
			.shortest = sim.shortest.status == PATH_OK ? sim.shortest.points : NULL,
			.n_shortest = sim.shortest.status == PATH_OK ? sim.shortest.n_points : 0,
			.has_goal = sim.fw_has_goal,
			.goal_x = sim.fw_goal_x,
			.goal_y = sim.fw_goal_y,
		};
		if (replay_save_html(sim.opt.html, sim.world, &run) != 0) {
			fprintf(stderr, "robotsim: cannot write %s\n", sim.opt.html);
			status = -1;
		}
	}
	if (sim.opt.eeprom && save_eeprom() != 0)
		status = -1;
	return status;
}

/* The desk options: the link on a pseudo-terminal, the debugger, the replay's recording;
 * Ctrl-C and SIGTERM end any run with its summary. */
static int start_desk(const char *fw)
{
	struct sigaction sa;
	memset(&sa, 0, sizeof sa);
	sa.sa_handler = on_signal;
	sigemptyset(&sa.sa_mask);
	sigaction(SIGINT, &sa, NULL);
	sigaction(SIGTERM, &sa, NULL);
	desk_init(&sim.desk);
	if (sim.opt.html) {
		FILE *f = fopen(sim.opt.html, "w"); /* refused now, not after the run */
		if (!f || fclose(f) != 0) {
			fprintf(stderr, "robotsim: --html: cannot write %s: %s\n", sim.opt.html,
			        strerror(errno));
			return -1;
		}
		desk_start_recording(&sim.desk);
	}
	if (sim.opt.pty) {
		if (desk_open_pty(&sim.desk, &sim.board, stdout) != 0)
			return -1;
		fprintf(stderr,
		        "robotsim: the robot's link is on %s (38400 8N1), e.g. picocom %s;\n"
		        "  the robot stands at the world's start: pose %.1f %.1f %.1f, goal %.1f %.1f %.1f, go\n",
		        sim.desk.pty_path, sim.desk.pty_path, sim.world->x, sim.world->y,
		        remainder(sim.world->heading_deg, 360.0), sim.world->goal_x, sim.world->goal_y,
		        sim.world->goal_tol);
	}
	if (sim.opt.gdb_port) {
		if (desk_gdb_listen(&sim.desk, &sim.board, sim.opt.gdb_port) != 0)
			return -1;
		printf("gdb: port %u\n", sim.opt.gdb_port);
		fflush(stdout);
		fprintf(stderr,
		        "robotsim: the firmware waits for avr-gdb: avr-gdb %s -ex 'target remote :%u'\n",
		        fw, sim.opt.gdb_port);
	}
	return 0;
}

/* The options robotsim refuses together, once world_cli_parse() took each alone; --pty's
 * own default timeout. 0, or -1 after the message. */
static int check_run_options(void)
{
	if (sim.opt.pty && !sim.opt.timeout_given)
		sim.opt.timeout_s = WORLD_CLI_PTY_TIMEOUT_DEFAULT_S;
	if (sim.opt.pty && sim.opt.uart) {
		fprintf(stderr, "robotsim: --pty and --uart both feed the command link: give one\n");
		return -1;
	}
	if (sim.opt.uart_end && !sim.opt.uart) {
		fprintf(stderr, "robotsim: --uart-end ends the run with the --uart script: give one\n");
		return -1;
	}
	return 0;
}

/* The world, checked against the link, and the --uart script. 0, or -1 after the message. */
static int load_world_and_script(void)
{
	char err[WORLD_ERR_MAX];
	sim.world = calloc(1, sizeof *sim.world);
	sim.traj = calloc(MAX_TRAJ, sizeof *sim.traj);
	sim.hits = calloc(MAX_HITS, sizeof *sim.hits);
	if (!sim.world || !sim.traj || !sim.hits) {
		fprintf(stderr, "robotsim: out of memory\n");
		return -1;
	}
	if (world_load(sim.world, sim.opt.world, err, sizeof err) != 0) {
		fprintf(stderr, "%s\n", err);
		return -1;
	}
	/* Every input and output checked before anything runs. */
	if (world_cli_check_link(sim.world, err, sizeof err) != 0) {
		fprintf(stderr, "%s\n", err);
		return -1;
	}
	if (sim.opt.uart && world_uart_load(&sim.script, sim.opt.uart, err, sizeof err) != 0) {
		fprintf(stderr, "robotsim: --uart %s\n", err);
		return -1;
	}
	return 0;
}

/* The firmware into the simulated board, with its EEPROM; the stack painted. 0 or -1. */
static int load_firmware(const char *fw)
{
	if (check_input("--firmware", fw) != 0 || open_outputs(fw) != 0)
		return -1;
	path_shortest(sim.world, &sim.shortest);
	if (simboard_load(&sim.board, fw) != 0)
		return -1;
	if (sim.opt.eeprom && load_eeprom() != 0)
		return -1;
	simboard_paint_stack(&sim.board);
	sim.snap_addr = simboard_symbol(&sim.board, "robot_snapshot");
	if (sim.snap_addr < 0 && sim.opt.csv)
		fprintf(stderr, "robotsim: %s has no robot_snapshot: the CSV stays empty\n", fw);
	return 0;
}

/* The robot at the world's start, with its drive (the profile's motors, lifted or not). */
static void place_robot(void)
{
	sim.x = sim.world->x;
	sim.y = sim.world->y;
	sim.heading_rad = remainder(sim.world->heading_deg, 360.0) * PI / 180.0;
	sim.min_clear_cm = world_clearance_at(sim.world, 0.0, sim.x, sim.y, sim.world->body_r, NULL);
	sim.odo_error_cm = -1.0;
	strcpy(sim.last_event, "none");
	drive_params_robot(&sim.drive, sim.opt.profile == WORLD_PROFILE_HARSH, sim.opt.robot_seed);
	if (sim.opt.lifted)
		sim.drive.traction_n = 1e-9; /* wheels off the ground: no grip, no load */
	drive_state_init(&sim.drive, &sim.drive_state);
}

/* --robot-info: the simulated robot's true parameters. */
static void print_robot_info(void)
{
	char info[1024];
	if (sim.opt.profile == WORLD_PROFILE_IDEAL)
		snprintf(info, sizeof info,
		         "identical motors full_mm_s=%d deadband=0.100 tau_s=0.100 wheel_mm=%.3f",
		         ROBOT_MAX_WHEEL_SPEED_MM_S, ROBOT_WHEEL_DIAMETER_UM / 1000.0);
	else
		drive_describe(&sim.drive, info, sizeof info);
	printf("robot: profile=%s robot_seed=%llu %s\n", world_profile_name(sim.opt.profile),
	       (unsigned long long)sim.opt.robot_seed, info);
}

/* What watches the run: the CPU task sampler, the VCD trace, the desk. 0 or -1. */
static int start_watchers(const char *fw)
{
	if (sim.opt.cpu_tasks) {
		if (cpu_tasks_load(&cpu_tasks, fw) != 0)
			return -1;
		simboard_on_step(&sim.board, count_cpu_step, &cpu_tasks);
	}
	if (sim.opt.vcd && start_vcd(sim.opt.vcd) != 0) {
		fprintf(stderr, "robotsim: --vcd %s: %s\n", sim.opt.vcd, strerror(errno));
		return -1;
	}
	if (start_desk(fw) != 0)
		return -1;
	return 0;
}

/* Runs the firmware and the world until the run ends: a result, a signal, the firmware
 * stopped, the physics stalled or no boot banner. */
static void run_until_done(const char *fw)
{
	int state = cpu_Running;
	/* Paced runs go in short slices, so that typed commands and Ctrl-C act at once. */
	double slice_s = sim.desk.paced ? 0.005 : 0.1;
	while (!sim.done) {
		state = simboard_run(&sim.board, slice_s, &stop_run);
		if (got_signal && !sim.done) {
			fprintf(stderr, "robotsim: %s at t=%.3f s\n",
			        got_signal == SIGINT ? "Ctrl-C" : "terminated", now_s());
			finish(WORLD_RESULT_INTERRUPTED);
		} else if (state == cpu_Stopped && sim.desk.gdb) {
			desk_gdb_wait(&sim.desk, 50); /* avr-gdb holds the MCU, and the world with it */
			continue;
		}
		desk_pace(&sim.desk, now_s());
		if (sim.done)
			break;
		if (state == cpu_Done || state == cpu_Crashed) {
			fprintf(stderr, "robotsim: the firmware %s at t=%.3f s\n",
			        state == cpu_Crashed ? "crashed" : "stopped", now_s());
			finish(WORLD_RESULT_TIMEOUT);
		} else if (now_s() > sim.opt.timeout_s + 1.0) {
			fprintf(stderr, "robotsim: the physics stopped at t=%.3f s\n", now_s());
			finish(WORLD_RESULT_TIMEOUT); /* never hang, whatever happened to the timers */
		} else if (!sim.booted && now_s() > BOOT_WAIT_S) {
			fprintf(stderr, "robotsim: no boot banner from %s within %.0f s\n", fw, BOOT_WAIT_S);
			finish(WORLD_RESULT_TIMEOUT);
		}
	}
}

/* Figures for make bench, key=value like the summary: the CPU's tasks (--cpu-tasks) and
 * the stats line; wall is the run's CPU time in seconds. */
static void print_stats(double wall)
{
	uint64_t cycles = sim.board.avr->cycle;
	unsigned ghosts = 0; /* pings ended by another sensor's echo (crosstalk) */
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++)
		ghosts += sim.sonar.sensor[i].foreign_echoes;
	if (sim.opt.cpu_tasks && cpu_tasks.total) {
		printf("cpu_tasks:");
		for (int t = 0; t < CPU_TASK_COUNT; t++)
			printf(" %s_pct=%.2f", cpu_tasks_name((cpu_task_t)t),
			       100.0 * (double)cpu_tasks.cycles[t] / (double)cpu_tasks.total);
		printf(" idle_pct=%.2f cycles=%llu\n",
		       100.0 * (double)cpu_tasks.asleep / (double)cpu_tasks.total,
		       (unsigned long long)cpu_tasks.total);
		cpu_tasks_free(&cpu_tasks);
	}
	/* The odometry's error at the end: why a robot that stopped "at the goal" is not there. */
	char odo_error[32] = "none";
	if (sim.odo_error_cm >= 0.0)
		snprintf(odo_error, sizeof odo_error, "%.1f", sim.odo_error_cm);
	printf("stats: profile=%s sim_s=%.2f wall_s=%.2f speed_x=%.1f cpu_load_pct=%.2f stack_peak_bytes=%u "
	       "ram_static_bytes=%u ghost_echoes=%u odo_error_cm=%s last_event=%s\n",
	       world_profile_name(sim.opt.profile), sim.t_end, wall, wall > 0 ? sim.t_end / wall : 0.0,
	       cycles ? 100.0 * (double)(cycles - sim.board.sleep_cycles) / (double)cycles : 0.0,
	       simboard_stack_peak(&sim.board), (unsigned)(sim.board.data_end - BOARD_SRAM_START),
	       ghosts, odo_error, sim.last_event);
}

int main(int argc, char **argv)
{
	char err[WORLD_ERR_MAX];
	if (world_cli_parse(&sim.opt, argc, argv, err, sizeof err) != 0) {
		fprintf(stderr, "%s\n", err);
		return WORLD_EXIT_USAGE;
	}
	if (sim.opt.help) {
		world_cli_usage(stdout, argv[0]);
		return 0;
	}
	if (check_run_options() != 0 || load_world_and_script() != 0)
		return WORLD_EXIT_USAGE;
	char fw_buf[4096];
	const char *fw = sim.opt.firmware ? sim.opt.firmware
	                                  : world_cli_default_firmware(argv[0], fw_buf, sizeof fw_buf);
	if (load_firmware(fw) != 0)
		return WORLD_EXIT_USAGE;
	place_robot();
	if (sim.opt.robot_info)
		print_robot_info();
	wire_parts();
	if (start_watchers(fw) != 0)
		return WORLD_EXIT_USAGE;

	clock_t wall0 = clock();
	run_until_done(fw);
	print_stats((double)(clock() - wall0) / CLOCKS_PER_SEC);

	world_summary_t run_summary = { sim.result, sim.t_end, sim.path_cm,
		                            sim.shortest.status == PATH_OK ? sim.shortest.length_cm
		                                                           : INFINITY,
		                            sim.min_clear_cm };
	char summary[256];
	world_summary_format(summary, sizeof summary, &run_summary);
	int outputs_rc = write_outputs(summary);
	desk_close(&sim.desk);
	printf("%s\n", summary);
	fflush(stdout);
	if (outputs_rc != 0)
		return WORLD_EXIT_USAGE;
	return world_result_exit(sim.result);
}
