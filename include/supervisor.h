/*
 * supervisor.h: the navigation's supervisor, which makes the paper's reactive controller
 * complete in static worlds (docs/design.md, "Supervisor").
 *
 * The paper's fuzzy controller is memoryless, and a memoryless controller can be trapped (a
 * U-shaped pocket facing the goal holds it for ever). The supervisor watches the distance to
 * the goal and, when progress stops, switches the navigation from seeking the goal to
 * following the boundary of what is in the way, and back, by a Bug-family rule with a proof:
 *
 *  - GOAL: the paper's controller drives. d_min is the closest distance to the goal so far.
 *    No new d_min (by SUP_PROGRESS_MM) for SUP_HIT_MS: a hit point H (the pose there).
 *  - FOLLOW: the boundary on one side (the wall side, opposite the side σ the fuzzy
 *    controller was passing on, unless that side's outer sensor is blind and the other's
 *    works: it is chosen, not fixed) is followed by a second rule base
 *    through the same fuzzy engine (fuzzy_boundary_system: lateral and front clearance in,
 *    a turn out). d_min keeps falling with the goal distance d. It leaves (DistBug's range
 *    rule) where d - F <= d_min - SUP_STEP_MM, F being the free range the sonars see
 *    toward the goal (the nearest of the collision point's d and the returns of the cones
 *    the line crosses, or the search radius or the goal when there is none) while a
 *    working sensor looks along that line.
 *  - LOOK: the sonars see ±75° only; at the points that matter most (where the goal is
 *    square to the boundary) it is out of view. Where d is near its minimum and the goal
 *    has passed behind the open side, the robot turns in place to face the goal, reads a
 *    fresh scan and leaves or follows on (WedgeBug's answer to a limited field of view).
 *  - A leave that does not bring d_min down by SUP_STEP_MM before the next hit does not
 *    count: that hit resumes the same boundary, same side, same H.
 *  - TURN BACK: back near H (as for UNREACHABLE below) with the goal's bearing turned by
 *    less than SUP_TURN_BACK_WIND_DEG either way, the loop did not go round the goal: the
 *    follower joined obstacles into one loop and passed the leave point it could not see.
 *    Once per hit, the wall side flips (round the near obstacle the other way); H and
 *    the count of turns stay.
 *  - UNREACHABLE: the path since H has gone round the goal (the goal's bearing, summed
 *    since H, has turned by at least SUP_WIND_MIN_DEG, counter-clockwise with the wall on
 *    the left, clockwise with it on the right: the goal lies on the wall's side, inside
 *    the loop) and the robot is back within SUP_LOOP_MM + half its farthest distance
 *    from H (odometry drift) of H, after having been more than twice SUP_LOOP_MM away:
 *    the boundary closed on itself round the goal with no leave point that paid, so the
 *    goal is enclosed. The navigation stops and reports it. The heading's turning would
 *    not do: any closed path turns a full turn, round the goal or not (out of a V by its
 *    mouth and in again), and a turn in place adds a turn without going anywhere; the
 *    bearing's turning changes only by going round the goal. A robot enclosed with the
 *    goal outside goes round it zero times: it is not reported.
 *
 * Portable, fixed point, no heap, no recursion; one step is a few comparisons, two table
 * sines per wall-side sensor and at most one fuzzy inference. State: 12 bytes.
 */
#ifndef SUPERVISOR_H
#define SUPERVISOR_H

#include <stdint.h>

#include "fuzzy.h"

/* ---- Tunables (build time; docs/design.md says why each is what it is) --------------- */

/* No new closest distance to the goal for this long (ms): progress has stopped, a hit. */
#ifndef SUP_HIT_MS
#define SUP_HIT_MS 5000
#endif
/* What counts as progress: the goal distance falling this much (mm) below d_min. */
#ifndef SUP_PROGRESS_MM
#define SUP_PROGRESS_MM 50
#endif
/* DistBug's Step (mm): a leave point must promise at least this much progress. */
#ifndef SUP_STEP_MM
#define SUP_STEP_MM 100
#endif
/* What a return seen toward the goal promises is its distance less this (mm): the robot
 * stops or turns that far short of it (stopping distance, following distance). */
#ifndef SUP_APPROACH_MM
#define SUP_APPROACH_MM 300
#endif
/* Loop closure: back within this (mm, plus half the farthest distance from H, for
 * the odometry's drift) of the hit point, having been twice as far, with the goal's
 * bearing turned by at least SUP_WIND_MIN_DEG (a full turn less what the gap left at H
 * subtends at the goal). */
#ifndef SUP_LOOP_MM
#define SUP_LOOP_MM 300
#endif
#ifndef SUP_WIND_MIN_DEG
#define SUP_WIND_MIN_DEG 270
#endif
/* A loop back to H along which the goal's bearing turned by less than this (either way)
 * did not go round the goal: the robot turns back (once per hit, supervisor.c). */
#ifndef SUP_TURN_BACK_WIND_DEG
#define SUP_TURN_BACK_WIND_DEG 90
#endif
/* A look ends when the heading is within this (cdeg) of the goal and a full scan has
 * been read since (SUP_LOOK_SETTLE_MS); one not aligned within SUP_LOOK_MAX_MS gives up. */
#ifndef SUP_LOOK_ALIGN_CDEG
#define SUP_LOOK_ALIGN_CDEG 800
#endif
#ifndef SUP_LOOK_SETTLE_MS
#define SUP_LOOK_SETTLE_MS 250
#endif
#ifndef SUP_LOOK_MAX_MS
#define SUP_LOOK_MAX_MS 4000
#endif

/* Supervisor modes (sup_mode()). */
enum { SUP_GOAL = 0, SUP_FOLLOW = 1, SUP_LOOK = 2, SUP_UNREACHABLE = 3 };

/* State, one per navigation (nav_t.sup); sup_reset() prepares it. */
typedef struct {
	/* mode (2 bits), wall side, left H, leave pending, turned back, look aligned, progress
	 * since the leave (supervisor.c) */
	uint8_t flags;
	int8_t bearing; /* the last step's goal bearing, 1/256 turn (for wind) */
	/* GOAL: when d_min last fell; LOOK: when the look began or aligned (32 ms units, ms clock >>
	 * 5, low 8 bits); FOLLOW: the goal distance at the last look (128 mm units) */
	uint8_t mark;
	uint8_t far;          /* farthest distance from H so far, 64 mm units, saturated */
	int16_t hit_x, hit_y; /* H in the odometry frame, 8 mm units (a shift, no division) */
	/* closest goal distance so far (DistBug's d_min), 8 mm units; 0xFFFF: none yet */
	uint16_t dmin;
	int16_t wind; /* the goal bearing's turning since H, 1/256 turn, saturated at ±4 turns */
} sup_t;

/* What one step sees, in the navigation's units (nav.h). */
typedef struct {
	int32_t x_mm, y_mm;        /* odometry pose */
	int16_t heading_cdeg;      /* wrapped */
	int16_t beta_cdeg;         /* bearing of the goal */
	uint32_t goal_mm;          /* distance to the goal */
	uint8_t has_p;             /* a collision point on the line to the goal ... */
	uint16_t p_mm;             /* ... at this distance from the centre */
	uint16_t radius_mm;        /* the collision point's search radius */
	const uint16_t *range_cm;  /* the five sonar ranges (nav_sonar_t.range_cm) */
	const int8_t *bearing_deg; /* their bearings, right to left */
	uint8_t blind;             /* sensors to ignore (faulty or stale) */
	uint8_t sigma;             /* the fuzzy controller's side σ (FUZZY_SIDE_L/R) */
	uint16_t now_ms;           /* low 16 bits of the ms clock */
	/* Returns the sonars no longer see but the navigation remembers (a wall met at a
	 * grazing angle falls silent): the wall side's nearest across the heading and ahead
	 * in the strip of the body, mm from the centre; 0: none. */
	uint16_t mem_lateral_mm, mem_front_mm;
} sup_view_t;

/* What the step decides: in GOAL the navigation's own command stands; otherwise it steers
 * by heading_cdeg, and hold asks it to keep forward motion at 0 (turn in place). */
typedef struct {
	uint8_t mode;
	uint8_t hold;
	int16_t heading_cdeg;
} sup_cmd_t;

/* Scratch for the boundary rule base's inference (the navigation's step scratch holds it):
 * sup_decide() leaves the inputs and the wall side here, sup_follow_turn() infers. */
typedef struct {
	fuzzy_result_t result;
	uint16_t lateral_mm, front_mm;
	int8_t wall; /* 0: no inference due; else the wall side, +1 left */
} sup_scratch_t;

/* Forgets everything: GOAL, no hit point, d_min unknown. Call on a new goal or a new go. */
void sup_reset(sup_t *s);

/* Checks that the boundary rule base can run on an engine prepared for the paper's rule
 * base (same output terms); returns fuzzy_init()'s status for it, or FUZZY_ERR_DERIVED when
 * the two engines would differ. paper: an engine fuzzy_init() accepted. */
fuzzy_status_t sup_check(const fuzzy_engine_t *paper);

/* One control step, while driving: updates s from v and fills *cmd. paper: the paper's
 * engine (its derived tables serve the boundary rule base, sup_check()). It is
 * sup_decide(), then sup_follow_turn() when w->wall says an inference is due. */
void sup_step(sup_t *s, const sup_view_t *v, const fuzzy_engine_t *paper, sup_scratch_t *w,
              sup_cmd_t *cmd);

/* sup_step() less the boundary rule base's inference: when following asks for one it
 * leaves its inputs in w (w->wall != 0) and cmd->heading_cdeg at the current heading.
 * For a caller that runs the inference from a shallower stack (the navigation's step). */
void sup_decide(sup_t *s, const sup_view_t *v, sup_scratch_t *w, sup_cmd_t *cmd);

/* The inference sup_decide() left due in w (nothing when w->wall is 0): the boundary rule
 * base's turn, added to cmd->heading_cdeg toward or away from the wall. */
void sup_follow_turn(const fuzzy_engine_t *paper, sup_scratch_t *w, sup_cmd_t *cmd);

/* The current mode (SUP_*). */
uint8_t sup_mode(const sup_t *s);

/* The wall side while following: +1 left, -1 right. */
int8_t sup_wall_side(const sup_t *s);

/* The boundary rule base's inputs for the wall on side wall (+1 left, -1 right): the
 * nearest wall-side return across the heading (lateral), and the nearest return along it
 * within the body's width + 5 cm (front: the forward sensors), mm from the centre, from
 * every working sensor with an echo and the remembered returns (v's mem_*); SUP_FAR_MM
 * when none. */
#define SUP_FAR_MM 2000
void sup_boundary_inputs(const sup_view_t *v, int8_t wall, uint16_t *lateral_mm,
                         uint16_t *front_mm);

/* DistBug's range rule: the free range F toward the goal, less SUP_APPROACH_MM where
 * something limits it (the collision point, or the return of a sensor whose cone the line
 * crosses), when a working sensor looks along the line to it, else 0 (unknown is never
 * free). */
uint16_t sup_free_mm(const sup_view_t *v);

#endif
