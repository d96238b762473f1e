/*
 * nav.h: goal-seeking navigation with the paper's fuzzy obstacle avoidance (docs/design.md §4-§8).
 *
 * Portable (no hardware): the main loop calls nav_step() once per control step with plain
 * structs (pose from odometry, ranges from the sonar driver, the time) and gets back the
 * body's (v, ω) command plus everything telemetry shows. Fixed point, no heap, no recursion;
 * a step's time is bounded (5 sensors x at most 5 candidate points and 2 crossings per
 * search, two searches, one fuzzy inference).
 *
 * Frames and units
 *  - World: x, y in mm, heading in centidegrees (cdeg), CCW positive, 0 = +x. Angles
 *    are wrapped into (-18000, 18000].
 *  - Navigation line: from the robot's centre to the goal; bearing β = atan2(yd - y0, xd - x0).
 *    Its frame has x along the line and y to its left.
 *  - Sonar i (0..4, right to left) sits on the body rim at bearing nav_t.bearing_deg[i]
 *    (ROBOT_SONAR_BEARINGS_DEG by default; nav_set_bearings() at run time);
 *    its range is measured from the sensor; its return lies somewhere on the arc of that
 *    radius spanning the cone (±ROBOT_SONAR_CONE_HALF_DEG).
 *
 * One step (docs/design.md §5, §8)
 *  1. Collision point P: among the returns of the working sensors (and the narrow-beam
 *     returns inside faulty cones, nav_sonar_t.partial_mask), the nearest one whose
 *     point lies in the corridor (ROBOT_BODY_RADIUS_MM + corridor margin each side of the
 *     line), within the search radius R of the robot and not beyond the goal along the line.
 *     A return's point is, by default (NAV_P_CONE_CDEG = 0), on its sensor's axis: the
 *     centre of the cone, where an echo most likely comes from; then α = γ + the sensor's
 *     bearing (γ = heading - β) and d = R_body + range, exactly. With NAV_P_CONE_CDEG > 0
 *     (nav_set_p_cone()), P may be anywhere on the part of the return's arc within that
 *     angle of the axis, and is that part's point nearest the line (up to the whole cone:
 *     the worst case, where a wall seen obliquely at one edge of a cone becomes a phantom
 *     on the line at the other; nav_config.h says why the default is the axis). Safety does
 *     not depend on this choice: the swept path (step 4) always uses the whole cone.
 *     d = |P - robot|, α = bearing(P) - β (wrapped): the paper's formulas.
 *  2. σ (docs/design.md §4): while |α| >= 20°, σ = -sign(α) (pass on the side away from P). When an
 *     obstacle enters the ZE band (|α| < 20°) σ is chosen toward the freer side: the smaller
 *     of the ranges of the working sensors whose axes point left of P, against those right
 *     of it (a faulty sensor counts 0: unknown is never free), when P is within
 *     NAV_SIDE_FREE_CDEG of the line and one side is NAV_SIDE_MARGIN_CM freer; else
 *     σ = -sign(α), and with P exactly on the line σ stays. The choice is held while that
 *     obstacle stays in the band. "That obstacle": P has moved less than NAV_SIDE_SAME_MM
 *     + d/2 (world frame) since it was last seen, and was seen within NAV_SIDE_RELEASE_MS
 *     (a dropout or two do not end it). If it leaves the band, σ = -sign(α) as above, and
 *     that σ is kept if it comes back: an obstacle flips σ at most once, never back and
 *     forth. Why the two refinements: outside the band the rule table gives θ = -sign(α)
 *     whatever σ is, and α jumps as the return moves between cones while the robot turns;
 *     a choice against -sign(α) near the band's edge, or one restored at every re-entry,
 *     would swing the command ~100° at each crossing and leave the robot turning in place.
 *  3. θ = fuzzy(d, α, σ) (fuzzy.h), measured from the bearing of P: heading command
 *     = β + α + θ. No P: heading command = β. Safety clamp: the command never aims the
 *     body's swept path at P (|θ| >= asin(path half width / d)), which changes θ only when P
 *     is within a few cm of the rim.
 *  4. ω = Kp · (heading command - heading), saturated. v = v_max limited by: the obstacle ramp
 *     on d and on the nearest return in the swept path ahead (the body's width + a margin,
 *     along the heading, every point of each cone; looked for up to NAV_SLOW_MM, the ramp's
 *     start); the goal approach; a cap while any sensor is faulty or stale; and
 *     cos(heading error), 0 beyond NAV_TURN_IN_PLACE_CDEG (turn in place).
 *  5. Forward motion stops (the robot turns in place, which a round body can always do) when
 *     a return lies in the swept path nearer than the stopping distance, and (the reflex,
 *     which looks only at raw ranges, not at P or the fuzzy path) when a front sensor reads
 *     below NAV_REFLEX_CM. The robot then turns in place one way until forward motion is
 *     free again (the escape turn). Its way, decided once when it starts: away from the
 *     return that stops it when that lies more than NAV_ESCAPE_SIDE_MM to one side of the
 *     path (turning toward it keeps it in the path), else the same way as the last escape
 *     if that was recent (repeated escapes go round an obstacle), else the heading
 *     controller's way if it is turning hard, else away from the reflex's return, else
 *     toward σ. Then it holds the heading it found and drives on it for
 *     NAV_ESCAPE_DRIVE_MS (or until something is in the way again) before the fuzzy path
 *     takes over.
 *  6. Blind front (see nav_config.h) or every sensor faulty: stop (v = ω = 0), state fault.
 *     Within the goal tolerance: stop, state reached (latched until the next nav_go()).
 *  7. The supervisor (supervisor.h), between 3 and 4 while driving: when progress toward the
 *     goal stops it replaces the heading command by its boundary following (state follow)
 *     or a look toward the goal (turning in place), and back; when the boundary closes on
 *     itself it stops the run, state unreachable (latched like reached). While following,
 *     P does not slow the robot and the escape turn goes away from the wall.
 */
#ifndef NAV_H
#define NAV_H

#include <stdint.h>

#include "compiler.h"
#include "fuzzy.h"
#include "nav_config.h"
#include "robot.h"
#include "supervisor.h"

#define NAV_RANGE_NONE 0xFFFFu /* range_cm value for "no echo" (so is anything > 400 cm) */
#define NAV_PATH_CLEAR 0xFFFFu /* nav_output_t.path_mm when nothing is in the swept path */

/* Odometry pose: position in mm (|x|, |y| < 10^8), heading in cdeg (any value; wrapped). */
typedef struct {
	int32_t x_mm, y_mm;
	int16_t heading_cdeg;
} nav_pose_t;

/* What the robot sees, one range per direction: the five sonar cones (their bearings and
 * half angle), each range the nearest return of the rangers that look there (the sonar, and
 * the infrared rangers whose beams lie in that cone: fusion.h). */
typedef struct {
	/* from the sensor; below ROBOT_SONAR_MIN_CM reads as that; > ROBOT_SONAR_MAX_CM or
	 * NAV_RANGE_NONE: no echo */
	uint16_t range_cm[ROBOT_SONAR_COUNT];
	/* bit i: cone i is not known as a whole (its sonar is faulty: dead, stuck, ...): never free */
	uint8_t fault_mask;
	uint8_t fresh_mask; /* bit i: range_cm[i] measured since the last step */
	/* bit i: cone i is faulty, but range_cm[i] is a fresh return of a narrow beam inside it: an
	 * obstacle, used as such; the cone stays faulty for everything else */
	uint8_t partial_mask;
} nav_sonar_t;

/* Runtime tunables (the settings, settings.h, and what tests vary); nav_params_default()
 * fills them from nav_config.h (units as there). The other tunables there are constants. */
typedef struct {
	uint16_t search_radius_mm, corridor_margin_mm;
	uint16_t v_max_mm_s, v_min_mm_s;
	uint16_t slow_mm, stop_mm, path_margin_mm;
	uint16_t goal_slow_mm, goal_tol_mm;
	uint16_t reflex_cm;
	uint16_t kp_q8;
	uint16_t omega_max_cdeg_s;
	uint16_t stale_ms;
} nav_params_t;

/* What the robot is doing (nav_output_t.state). */
typedef enum {
	NAV_IDLE = 0,    /* not driving: no goal, or stopped by nav_stop() */
	NAV_DRIVING,     /* heading for the goal, no collision point */
	NAV_AVOIDING,    /* driving, deflected by θ around the collision point P */
	NAV_TURNING,     /* forward motion held at 0 (heading error, stopping distance) */
	NAV_REACHED,     /* within the goal tolerance: stopped until the next nav_go() */
	NAV_BLOCKED,     /* the reflex holds forward motion: a front return is too close */
	NAV_FAULT,       /* stopped: the front (or every sensor) is blind */
	NAV_YIELD,       /* waiting: something moving comes nearer (approach.h) */
	NAV_FOLLOWING,   /* the supervisor follows an obstacle's boundary (supervisor.h) */
	NAV_UNREACHABLE, /* stopped: the supervisor proved the goal unreachable (latched) */
	NAV_STATE_COUNT
} nav_state_t;

/* Why the output is what it is (nav_output_t.why, bits). */
enum {
	NAV_WHY_NO_GOAL = 1u << 0,      /* nav_go() without a goal: idle */
	NAV_WHY_REACHED = 1u << 1,      /* within the goal tolerance */
	NAV_WHY_SLOW_OBST = 1u << 2,    /* v limited by the obstacle ramp (d or swept path) */
	NAV_WHY_SLOW_GOAL = 1u << 3,    /* v limited by the goal approach */
	NAV_WHY_SLOW_FAULT = 1u << 4,   /* v capped: a sensor is faulty or stale */
	NAV_WHY_HEADING = 1u << 5,      /* v = 0: heading error beyond turn-in-place */
	NAV_WHY_STOP_DIST = 1u << 6,    /* v = 0: a return in the swept path within stop distance */
	NAV_WHY_REFLEX = 1u << 7,       /* v = 0: the reflex (raw front range below NAV_REFLEX_CM) */
	NAV_WHY_ESCAPE = 1u << 8,       /* ω set by the escape turn (forward motion held) */
	NAV_WHY_CLAMP = 1u << 9,        /* θ widened so the swept path clears P */
	NAV_WHY_FRONT_BLIND = 1u << 10, /* stopped: front sensors faulty (nav_config.h) */
	NAV_WHY_ALL_BLIND = 1u << 11,   /* stopped: every sensor faulty */
	NAV_WHY_STALE = 1u << 12,       /* some sensor's data is older than stale_ms */
	NAV_WHY_SIDE_CHOSEN = 1u << 13, /* σ chosen toward the freer side this step (band entry) */
	NAV_WHY_SIDE_HELD = 1u << 14,   /* σ held: the same obstacle is still in the ZE band */
	NAV_WHY_ESCAPE_DRIVE = 1u << 15 /* heading held on the way an escape turn found */
};

/* One step's result. d, α, θ are valid only when has_p. */
typedef struct {
	int16_t v_mm_s;           /* forward speed command, >= 0 (never backwards: no rear sensors) */
	int16_t omega_cdeg_s;     /* turn rate command, CCW positive */
	uint8_t state;            /* nav_state_t */
	uint16_t why;             /* NAV_WHY_* */
	uint8_t has_p;            /* a collision point was found */
	uint8_t p_sensor;         /* the sensor whose return P is */
	uint16_t d_mm;            /* |P - robot centre| */
	int16_t alpha_cdeg;       /* bearing(P) - bearing(goal), -9000..9000 */
	int16_t theta_cdeg;       /* fuzzy deflection from the bearing of P (before the clamp) */
	uint8_t side;             /* σ: FUZZY_SIDE_L (pass with θ > 0) or FUZZY_SIDE_R */
	int16_t heading_cmd_cdeg; /* commanded heading, world frame */
	uint32_t goal_dist_mm;    /* |goal - robot centre| (0 without a goal) */
	uint16_t path_mm;         /* nearest return in the swept path ahead, or NAV_PATH_CLEAR */
	uint8_t blind_mask;       /* sensors treated as faulty this step (faulty or stale) */
} nav_output_t;

/* A sensor's axis in the robot's frame (heading along +x), Q15, computed by nav_init().
 * Everything else about its geometry is derived from it when needed, at a few multiplies
 * (nav.c): its place on the rim, R_body · axis; its cone's ends, the axis turned by ∓ the
 * cone's half angle; the ends of P's part of the cone, from the bearing. */
typedef struct {
	int16_t ax, ay;
} nav_sensor_t;

/* Private to nav.c: one step's working values. They live on nav_step()'s stack, not in
 * nav_t: static RAM is the firmware's tightest budget, and the stack has room for one
 * step's scratch (nav_step's painted peak in test_nav_avr); what the step's nav_output_t
 * holds already (the faulty mask, the goal distance) is read there, not copied here. */
typedef struct {
	uint8_t found, sensor;
	uint8_t on_axis; /* the point is on the sensor's axis (P's default) */
	int16_t x, y;    /* in a search's frame, mm */
	int32_t d2;      /* x² + y² */
} nav_point_t;

typedef struct {        /* a return's arc S + r·e(t) in a search's frame */
	int16_t sx, sy;     /* sensor position, mm */
	int16_t c, s;       /* axis direction, Q15 */
	int16_t r;          /* range, mm */
	int16_t cos_half;   /* cos of the arc's half angle, Q15 */
	int16_t x[2], y[2]; /* its two ends, mm */
} nav_arc_t;

typedef struct {               /* where P may be: |y| <= half_width, 0 <= x <= x_max, */
	int16_t half_width, x_max; /* x² + y² <= r2 (line frame, mm, mm²) */
	int32_t r2;
} nav_region_t;

typedef struct {
	int16_t heading;     /* wrapped pose heading */
	int16_t beta;        /* bearing of the navigation line */
	int16_t cb, sb;      /* its cosine and sine, Q15 */
	int16_t cg, sg;      /* cosine and sine of γ = heading - β, Q15 */
	int16_t path_y;      /* lateral place of the swept path's nearest return */
	int16_t ch, sh;      /* cosine and sine of the heading, Q15 */
	nav_point_t p;       /* P (line frame), from locate_p to the end */
	nav_region_t region; /* where P may be (find_p) */
	/* Two phases' temporaries, dead outside them, share their bytes: the swept path's and
	 * find_p()'s arc, and the fuzzy inference's result (deflect()). find_p()'s candidate
	 * lives on find_p()'s own stack. */
	union {
		nav_arc_t arc;
		fuzzy_result_t fz;
		sup_scratch_t sup; /* the supervisor's inference (after deflect()) */
	};
} nav_work_t;

/* A remembered return (nav.h, "Memory"): the axis point of a short sonar reading, in the
 * odometry's world frame, kept modulo 2^16 mm (exact within 32 m of the robot), and the
 * range it was read at, which sets how far around that point the echo may have come from. */
typedef struct {
	uint16_t x, y; /* world mm, modulo 2^16 */
	uint8_t r_cm;  /* the reading, cm from the sensor */
	uint8_t view;  /* the direction it was seen in (the sensor's axis then), 1/256 turn */
} nav_memory_t;

/* Navigation state; one per robot, initialised by nav_init() (test_nav_avr prints its size on
 * the AVR). The small fields come first: the AVR addresses the first 64 bytes of a struct in
 * one instruction. */
typedef struct {
	uint8_t mode; /* private: idle / run / reached */
	uint8_t has_goal;
	uint8_t side, side_hold; /* σ; an obstacle is tracked (band_*) */
	int8_t turn_dir;         /* last turn direction, for errors near ±180° */
	int8_t escape;           /* escape turn under way: +1 left, -1 right, 0 none */
	int8_t escape_last;      /* direction of the last escape turn (0: none yet) */
	int16_t escape_heading;  /* heading held by the escape drive */
	int16_t held_heading;    /* heading at the last step held by an obstacle */
	uint16_t held_cdeg;      /* turned in place while held (boxed_in()), cdeg */
	uint16_t held_ms;        /* when held last turned (or was not held), 16 bits */
	uint16_t goal_best_mm;   /* nearest to the goal inside its tolerance so far */
	uint16_t escape_ms;      /* when the last escape turn ended, low 16 bits */
	uint8_t seen_mask;       /* sensors fresh, and not stale since (fresh_ms valid) */
	uint16_t goal_tol_mm;
	int32_t goal_x_mm, goal_y_mm;
	nav_params_t params; /* may be changed between steps (command link) */
	/* the tracked obstacle: P when last seen (world mm, modulo 2^16 like the memory: exact
	 * within 32 m) */
	uint16_t band_x_mm, band_y_mm;
	uint16_t band_ms;                     /* ... and when, low 16 bits */
	uint16_t fresh_ms[ROBOT_SONAR_COUNT]; /* last time each sensor was fresh, low 16 bits */
	int16_t p_cone_cdeg;                  /* P's part of each cone (nav_set_p_cone()) */
	uint8_t mem_used;                     /* bit i: mem[i] holds sensor i's last short reading */
	uint8_t mem_live;                     /* bit i: ... and it is sensor i's current reading */
	nav_memory_t mem[ROBOT_SONAR_COUNT];
	nav_sensor_t sensor[ROBOT_SONAR_COUNT];
	int8_t bearing_deg[ROBOT_SONAR_COUNT]; /* each sensor's bearing (its axis is sensor[]) */
	fuzzy_engine_t engine;
	sup_t sup; /* the supervisor's memory (supervisor.h) */
} nav_t;

/* Fills p with the defaults of nav_config.h. */
void nav_params_default(nav_params_t *p);

/* 1 when p is usable: v_min <= v_max <= ROBOT_MAX_WHEEL_SPEED_MM_S, v_min <=
 * NAV_V_FAULT_MM_S, stop < slow <= 30000, 200 <= search radius <= 4100, margins <= 1000,
 * goal tolerance >= 1, kp <= 20 /s, ω limit <= 30000 cdeg/s, stale_ms <= 30000. */
uint8_t nav_params_check(const nav_params_t *p);

/* Prepares n: default parameters, no goal, idle, σ = L. Returns the fuzzy engine's
 * fuzzy_init() status; anything but FUZZY_OK leaves n unusable (do not drive). */
fuzzy_status_t nav_init(nav_t *n);

/* Bearings the sensors may have: within +-NAV_BEARING_MAX_DEG of the heading (the
 * navigation looks forward only: it never drives backwards), in increasing order from
 * sensor 0 (right) to sensor 4 (left), which the side rules and the reflex assume. */
#define NAV_BEARING_MAX_DEG 90

/* The robot.h bearings. */
void nav_default_bearings(int8_t deg[ROBOT_SONAR_COUNT]);

/* 1 when deg are usable bearings (see NAV_BEARING_MAX_DEG), else 0. */
uint8_t nav_bearings_check(const int8_t deg[ROBOT_SONAR_COUNT]);

/* Sets the sensors' bearings (degrees, CCW from the heading) and their axes; returns 1, or
 * 0 (nothing changed) when nav_bearings_check() refuses them. */
uint8_t nav_set_bearings(nav_t *n, const int8_t deg[ROBOT_SONAR_COUNT]);

/* Sets the part of each sonar cone (half angle, cdeg, clamped to 0..the cone) whose points
 * may be P; nav_init() sets NAV_P_CONE_CDEG. For tests and experiments: not a link
 * parameter. */
void nav_set_p_cone(nav_t *n, int16_t half_cdeg);

/* Sets the goal (world, mm) and its tolerance (mm; 0 = params.goal_tol_mm). Does not start
 * or stop driving; a reached goal becomes idle until nav_go(). */
void nav_set_goal(nav_t *n, int32_t x_mm, int32_t y_mm, uint16_t tol_mm);

/* Starts driving to the goal; returns 0 (and stays idle) when there is no goal. */
uint8_t nav_go(nav_t *n);

/* Forgets every remembered return (nav_go() does too): call it when the odometry's frame
 * jumps (a new pose), since the memory is kept in that frame. */
void nav_forget(nav_t *n);

/* Stops driving: the next steps output v = ω = 0, state idle. */
void nav_stop(nav_t *n);

/* 1 while driving to the goal (after nav_go(), until reached or nav_stop()). */
uint8_t nav_running(const nav_t *n);

/* One control step at time now_ms (any monotonic ms clock; wraps are fine): reads the pose
 * and the latest sonar snapshot (fresh_mask: what changed since the last call), fills *out.
 * Call at a steady rate, e.g. every 50 ms, and at least once a minute (the sensors' ages are
 * kept in 16 bits: steps must be less than 65536 - stale_ms ms apart); P is re-derived from
 * the current pose each time. Bounded time and stack (five sensors, a few candidate points
 * each, one fuzzy inference; the step's scratch nav_work_t on the stack): make bench
 * prints its cycles and stack on the ATmega128 (test_nav_avr --bench). */
void nav_step(nav_t *n, const nav_pose_t *pose, const nav_sonar_t *sonar, uint32_t now_ms,
              nav_output_t *out);

/* ---- The APF baseline (nav_apf.c; the firmware uses it when NAV_CONTROLLER_APF = 1) ----
 * The classic comparison for the fuzzy law: an artificial potential field on the same
 * sensors, plant and loop. Only the deflection law differs: the heading command is the
 * direction of the field's force instead of β + α + θ; P, σ, the safety clamp, the speed
 * schedule, the stops, the reflex and the escape turn are the fuzzy controller's. */

/* The field's force in the robot's frame (x along the heading), Q15 units (1.0 = the
 * attraction). */
typedef struct {
	int32_t x, y;
} nav_apf_force_t;

/* Khatib's repulsion of one return at rho_cm from the body: G·(1/ρ - 1/ρ0)/ρ² in Q15
 * units, 0 at and beyond ρ0 = NAV_APF_INFLUENCE_CM, saturated near the body. */
uint32_t nav_apf_repulsion(uint16_t rho_cm);

/* Direction (cdeg, robot frame, (-18000, 18000]) of attraction toward the goal, whose
 * direction in the robot frame is (goal_c, goal_s) (Q15 unit vector), plus the repulsion
 * of every working sensor's return along minus its axis. Fills *f when f is not NULL. */
int16_t nav_apf_direction(const nav_t *n, const nav_sonar_t *s, uint8_t faulty, int16_t goal_c,
                          int16_t goal_s, nav_apf_force_t *f);

/* Short lower-case name of a nav_state_t ("idle", "drive", "avoid", "turn", "reached",
 * "blocked", "fault", "yield", "follow", "unreachable"); "?" for anything else. */
const FLASH char *nav_state_name(uint8_t state);

#endif
