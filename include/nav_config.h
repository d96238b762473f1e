/*
 * nav_config.h: every tunable of the navigation (src/nav/), with its unit and default.
 *
 * Override any of them on the compiler command line (-DNAV_V_MAX_MM_S=200) or by defining
 * them before this header is included. nav_params_default() copies those the command link
 * can change (`set NAME VALUE`, settings.h) and a few the tests vary into a runtime
 * nav_params_t; the others (the fault cap, the escape turn rate, the turn-in-place angle,
 * the masks and the σ policy) are compile-time only. The #error checks at the end refuse values
 * the code cannot work with.
 *
 * Distances are from the robot's centre unless the name says otherwise; sonar ranges are from
 * the sensor, which sits on the body rim (include/robot.h). Speeds are forward speeds of the
 * body centre.
 */
#ifndef NAV_CONFIG_H
#define NAV_CONFIG_H

#include "robot.h"

/* ---- Obstacle search (docs/design.md §5) ----------------------------------------------- */

/* Search radius R: a return farther than this from the robot's centre is not a collision
 * point. Default 150 cm. */
#ifndef NAV_SEARCH_RADIUS_MM
#define NAV_SEARCH_RADIUS_MM 1500
#endif

/* The corridor around the navigation line is ROBOT_BODY_RADIUS_MM + this on each side. */
#ifndef NAV_CORRIDOR_MARGIN_MM
#define NAV_CORRIDOR_MARGIN_MM 50
#endif

/* How P is placed on a return's arc: the part of each sonar cone (half angle, cdeg,
 * 0..ROBOT_SONAR_CONE_HALF_DEG·100) whose points may be the collision point; P is that
 * part's point nearest the line. 0 (the default) puts P on the sensor's axis, where an
 * echo most likely comes from. The whole cone (1500) is the worst case: a wall seen
 * obliquely at one cone edge then becomes a phantom P on the line at the other edge, and
 * in clutter every return near the corridor does; in a closed-loop check (scenario worlds
 * and 24 random worlds) 1500 timed out in clutter, corridor_posts and demo where 0 reached
 * them all. Safety does not rest on it: the swept path and its stop use the whole cone. */
#ifndef NAV_P_CONE_CDEG
#define NAV_P_CONE_CDEG 0
#endif

/* ---- Speed schedule --------------------------------------------------------------------- */

/* Forward speed with nothing near: half the wheels' full-duty speed, leaving headroom for
 * turning while driving (ROBOT_MAX_WHEEL_SPEED_MM_S = 500). */
#ifndef NAV_V_MAX_MM_S
#define NAV_V_MAX_MM_S 250
#endif

/* Slowest forward speed the schedule asks for while it still wants to move (above the
 * motors' ~10 % duty dead band, about 50 mm/s). 90 mm/s still stops within ~1.5 cm (0.1 s
 * motor lag + a sonar cycle) of where the stopping distance or the reflex trips; 60 mm/s
 * made the clutter world take 60 s, most of it creeping past posts. */
#ifndef NAV_V_MIN_MM_S
#define NAV_V_MIN_MM_S 90
#endif

/* Speed cap while any sensor is faulty or stale: its cone is unknown, never free. */
#ifndef NAV_V_FAULT_MM_S
#define NAV_V_FAULT_MM_S 120
#endif

/* Obstacle ramp: the speed falls linearly from NAV_V_MAX_MM_S at this distance to
 * NAV_V_MIN_MM_S at NAV_STOP_MM. Applies to d = |P - robot| and to the nearest return in
 * the body's swept path ahead (which is looked for up to here, no farther). 60 cm is the
 * peak of the fuzzy MIDDLE; with 100 cm (where d leaves FAR) nearly every step in clutter
 * was on the ramp: clutter 41 s instead of 60, demo 32 s instead of 47, with 90 mm/s. */
#ifndef NAV_SLOW_MM
#define NAV_SLOW_MM 600
#endif

/* Stopping distance: a return in the body's swept path ahead, nearer than this (measured
 * along the heading from the centre), stops forward motion; the robot turns in place (a
 * round body turning about its centre sweeps no new ground). 180 mm leaves 8 cm in front
 * of the rim, 1.3 s at the ramp's slowest speed; 250 mm stopped the robot in every
 * clutter gap and cost 10-20 s on the clutter and demo worlds. */
#ifndef NAV_STOP_MM
#define NAV_STOP_MM 180
#endif

/* The swept path ahead is ROBOT_BODY_RADIUS_MM + this on each side. */
#ifndef NAV_PATH_MARGIN_MM
#define NAV_PATH_MARGIN_MM 20
#endif

/* Near returns, the swept path takes from a wider cone: an HC-SR04 hears a small post
 * within about ±20-25° of its axis at 20-50 cm (±15° at a metre, docs/simulator.md), so a
 * return this near may come from up to NAV_NEAR_CONE_HALF_DEG off the axis. With the
 * nominal ±15° cone everywhere a robot following a wall a few cm off grazed a point of it
 * outside those 15°. */
#ifndef NAV_NEAR_CONE_MM
#define NAV_NEAR_CONE_MM 400
#endif
#define NAV_NEAR_CONE_HALF_DEG 22

/* Goal approach: the speed falls from NAV_V_MAX_MM_S at this distance beyond the goal
 * tolerance to NAV_V_MIN_MM_S at the tolerance, so that the robot does not overshoot. */
#ifndef NAV_GOAL_SLOW_MM
#define NAV_GOAL_SLOW_MM 300
#endif

/* The goal is reached at its centre, not at its tolerance's edge (odometry error in the
 * wrong direction then still lands inside): within this share of the tolerance (Q8:
 * 64/256 = a quarter), or, once inside the tolerance, when the distance has grown again by
 * NAV_GOAL_PASS_MM (mm: the robot is passing the centre by). The goal approach ramps the
 * speed down to that inner circle. */
#ifndef NAV_GOAL_INNER_Q8
#define NAV_GOAL_INNER_Q8 64
#endif
#ifndef NAV_GOAL_PASS_MM
#define NAV_GOAL_PASS_MM 10
#endif

/* Default goal tolerance (10 cm); a goal may carry its own. */
#ifndef NAV_GOAL_TOL_MM
#define NAV_GOAL_TOL_MM 100
#endif

/* ---- Safety reflex (independent of the fuzzy path) ---------------------------------- */

/* A raw range below this on any sensor of NAV_REFLEX_MASK stops forward motion, whatever
 * the fuzzy path says (cm from the sensor). 10 cm leaves room to stop from full speed:
 * 250 mm/s x (0.1 s motor lag + ~0.1 s sensor latency) = 5 cm. */
#ifndef NAV_REFLEX_CM
#define NAV_REFLEX_CM 10
#endif

/* Sensors the reflex watches: the three front ones (bearings -30, 0, +30). */
#ifndef NAV_REFLEX_MASK
#define NAV_REFLEX_MASK 0x0E
#endif

/* Least turn rate of the escape turn (cdeg/s): while forward motion is held (stopping
 * distance or reflex) the robot turns in place one way at least this fast (nav.h step 5). */
#ifndef NAV_OMEGA_ESCAPE_CDEG_S
#define NAV_OMEGA_ESCAPE_CDEG_S 6000
#endif

/* After an escape turn has cleared the swept path, the robot holds the heading it found and
 * drives on it this long (ms; anything in the way ends it early), before the fuzzy path
 * takes over again: otherwise a command that points back into the obstacle turns the robot
 * straight back, and it never leaves the spot. */
#ifndef NAV_ESCAPE_DRIVE_MS
#define NAV_ESCAPE_DRIVE_MS 1500
#endif

/* The escape turn's way, first rule: away from the return that stops the robot when it
 * lies more than this (mm) to one side of the swept path's centre line. Turning toward it
 * keeps it in the path: in clutter that spun the robot round until it faced backwards and
 * the escape drive took it back the way it came (clutter, corridor_posts: timeouts). */
#ifndef NAV_ESCAPE_SIDE_MM
#define NAV_ESCAPE_SIDE_MM 30
#endif

/* An escape turn starting within this long (ms) of the last one turns the same way, so
 * that repeated escapes go round an obstacle instead of dithering between its sides. */
#ifndef NAV_ESCAPE_MEMORY_MS
#define NAV_ESCAPE_MEMORY_MS 4000
#endif

/* Turning toward a blind edge cone (sensor 0, right, or 4, left): at most this many cdeg/s
 * per mm/s of forward speed (nav.c, blind_edge_turn()). Nothing looks beyond the edge
 * cones; turning toward a blind edge sweeps what lies beside the body into the front
 * unseen, while driving forward carries what the front cones saw back past the side: a
 * point 15 cm from the centre near the edge cone's bearing moves back about 4° per cm
 * driven. 40 (0.4°/mm, 4°/cm) keeps the inflow at zero; in place (v = 0) the robot turns the
 * other way round. */
#ifndef NAV_BLIND_TURN_CDEG_PER_MM
#define NAV_BLIND_TURN_CDEG_PER_MM 40
#endif

/* Looking round a blind front cone (sensor 1, 2 or 3; all three blind is a fault stop):
 * the heading command swings by a triangle of ±NAV_LOOK_CDEG (cdeg) over
 * NAV_LOOK_PERIOD_MS (ms, a power of 2), so that the working neighbours sweep the
 * direction the blind cone would have seen. Why: a post straight ahead lies 30° off both
 * neighbours' axes, outside their beams beyond half a metre, and a smooth wall faces a
 * sensor only within about 20° of its normal, so with a front cone blind some posts and
 * walls in the path are seen by no sensor at all while the robot drives straight; swung by
 * 25°, a neighbour looks within 5° of the course, and what it sees there stays in the
 * memory. */
#ifndef NAV_LOOK_CDEG
#define NAV_LOOK_CDEG 2500
#endif
#ifndef NAV_LOOK_PERIOD_MS
#define NAV_LOOK_PERIOD_MS 2048
#endif

/* A hold by an obstacle that turning in place cannot resolve ends in a stop, state
 * blocked (latched until the next nav_go()): the robot turned a full circle held, or could
 * not turn at all for this long (ms). */
#ifndef NAV_BLOCKED_MS
#define NAV_BLOCKED_MS 3000
#endif

/* ---- Blindness -------------------------------------------------------------------------
 * Forward motion needs every sensor of NAV_FRONT_NEED_MASK and at least NAV_FRONT_ANY_MIN
 * of NAV_FRONT_ANY_MASK (when that mask is not empty); otherwise the front is blind and the
 * robot stops (state fault, a reason on the link). Default: two of the three front
 * sensors (1, 2, 3). Why two: each front cone covers only part of the swept path near the
 * robot (a ±15° cone is 13 cm wide at 25 cm, the path 36 cm), smooth walls answer only
 * near their normal, and the look (NAV_LOOK_CDEG) lets one working neighbour cover one
 * blind cone's part of the course, not two: with two front cones blind, posts and walls in
 * the path are seen by no sensor until they are too close to stop for. A sensor whose data
 * is older than NAV_STALE_MS counts as faulty. */
#ifndef NAV_FRONT_NEED_MASK
#define NAV_FRONT_NEED_MASK 0x00
#endif
#ifndef NAV_FRONT_ANY_MASK
#define NAV_FRONT_ANY_MASK 0x0E
#endif
#ifndef NAV_FRONT_ANY_MIN
#define NAV_FRONT_ANY_MIN 2
#endif

/* A sensor not fresh for this long (ms) is treated as faulty. A full scan of five
 * sensors takes at most 5 x ~40 ms when nothing echoes. */
#ifndef NAV_STALE_MS
#define NAV_STALE_MS 600
#endif

/* ---- Memory: unknown is never free --------------------------------------------------------
 * Each sensor's last reading shorter than NAV_MEMORY_RANGE_CM is kept as a point in the
 * world (its axis point, in the odometry's frame). While the sensor reads it, the swept path
 * uses the live reading; when the sensor stops reading it (no echo, a long echo, a faulty or
 * stale sensor), the point stays where it was and the swept path treats it as an obstacle,
 * until the same sensor reads something short again (nearer, or the same obstacle, while
 * the point is within NAV_MEMORY_NEAR_MM), a working sensor's echo comes from beyond it
 * (seen past, below) or the robot is NAV_MEMORY_KEEP_MM away. So a lost echo after short
 * readings is a possible obstacle below the minimum range or a wall turned to a grazing
 * angle, never open space; a sensor that dies keeps what it last saw near; and an obstacle
 * passing from a working sensor's cone into a dead one's stays known. */
/* readings remembered: shorter than this (cm, <= 255); beyond it the swept path (NAV_SLOW_MM)
 * has room */
#ifndef NAV_MEMORY_RANGE_CM
#define NAV_MEMORY_RANGE_CM 70
#endif
/* + 1/8 of the range: a new reading this near the kept point is the same obstacle seen again
 * (mm) */
#ifndef NAV_MEMORY_SAME_MM
#define NAV_MEMORY_SAME_MM 60
#endif
/* a kept point this near the robot's centre gives way only to a nearer reading (or the same
 * obstacle) */
#ifndef NAV_MEMORY_NEAR_MM
#define NAV_MEMORY_NEAR_MM 400
#endif
/* a point this far from the robot's centre, along x or y, is dropped (< 32768) */
#ifndef NAV_MEMORY_KEEP_MM
#define NAV_MEMORY_KEEP_MM 1000
#endif
/* Seen past: a remembered point is forgotten when a working sensor's fresh echo comes from
 * more than NAV_MEMORY_PAST_MM (mm) beyond it while the point lies in that sensor's cone,
 * its direction from the sensor within the angle whose tangent is NAV_MEMORY_SEEN_TAN_Q15
 * (Q15; 8780 = tan 15°, the whole cone: a reflector anywhere in it would have answered
 * first), at least NAV_MEMORY_BLIND_MM from the sensor (nearer, the sonar may not hear it,
 * below its 2 cm minimum, and near the rim the cones leave gaps between them where what a
 * point stood for may sit unseen), and seen from within the angle whose cosine is
 * NAV_MEMORY_VIEW_COS_Q15 (Q15; 30792 = cos 20°) of the direction it was first seen in: a
 * wall answers only near square to the beam, so from elsewhere it may be silent and still
 * there. */
#ifndef NAV_MEMORY_PAST_MM
#define NAV_MEMORY_PAST_MM 100
#endif
#ifndef NAV_MEMORY_SEEN_TAN_Q15
#define NAV_MEMORY_SEEN_TAN_Q15 8780
#endif
#ifndef NAV_MEMORY_BLIND_MM
#define NAV_MEMORY_BLIND_MM 150
#endif
#ifndef NAV_MEMORY_VIEW_COS_Q15
#define NAV_MEMORY_VIEW_COS_Q15 30792
#endif

/* ---- Heading controller ----------------------------------------------------------------- */

/* ω = Kp · heading error: Kp in 1/s, Q8 (768 = 3.0 /s: a 30° error turns at 90°/s). */
#ifndef NAV_HEADING_KP_Q8
#define NAV_HEADING_KP_Q8 768
#endif

/* |ω| limit (cdeg/s). 120°/s turning in place is 157 mm/s at each wheel (track 150 mm). */
#ifndef NAV_OMEGA_MAX_CDEG_S
#define NAV_OMEGA_MAX_CDEG_S 12000
#endif

/* Beyond this heading error (cdeg) the robot turns in place; below it the forward speed is
 * scaled by cos(error). */
#ifndef NAV_TURN_IN_PLACE_CDEG
#define NAV_TURN_IN_PLACE_CDEG 6000
#endif

/* Beyond this |heading error| (cdeg) the turn keeps its previous direction, so that an
 * error near ±180° (goal straight behind) does not flip the turn on noise. */
#ifndef NAV_TURN_KEEP_CDEG
#define NAV_TURN_KEEP_CDEG 17000
#endif

/* ---- The side σ (docs/design.md §4) ---------------------------------------------------------- */

/* At entry into the ZE band the freer side decides only for a P this near the line (|α|,
 * cdeg); nearer the band's edge σ = -sign(α). Why: just outside the band the rule table
 * gives θ = -sign(α) whatever σ is, so a freer side chosen against -sign(α) near the edge
 * would flip θ each time α crosses it (α jumps as the return moves between cones while
 * the robot turns), and the robot would swing in place. An obstacle on the line, the case
 * the side rule is for, has α = 0. */
#ifndef NAV_SIDE_FREE_CDEG
#define NAV_SIDE_FREE_CDEG 1000
#endif

/* ... and then only when it is this much freer (cm); otherwise σ = -sign(α), and with P
 * exactly on the line σ keeps its current value. */
#ifndef NAV_SIDE_MARGIN_CM
#define NAV_SIDE_MARGIN_CM 20
#endif

/* "That obstacle": P moved less than this + d/2 (mm, world frame) since it was last seen.
 * A larger jump is a new obstacle, and σ is chosen again. (d/2: a return's point nearest
 * the line shifts by up to r·sin 15° when the return moves to a neighbouring cone.) */
#ifndef NAV_SIDE_SAME_MM
#define NAV_SIDE_SAME_MM 250
#endif

/* The hold on σ ends when the band has been empty this long (ms): a scan or two of
 * dropouts, or P leaving the band for a moment, does not re-open the choice. */
#ifndef NAV_SIDE_RELEASE_MS
#define NAV_SIDE_RELEASE_MS 1000
#endif

/* ---- The APF baseline (nav_apf.c, make bench's "apf" controller) ------------------------ */

/* 1: the firmware steers by the artificial potential field instead of the fuzzy law (the
 * Makefile builds robot_apf.elf so). Everything else stays the fuzzy controller's. */
#ifndef NAV_CONTROLLER_APF
#define NAV_CONTROLLER_APF 0
#endif

/* Influence distance ρ0 (cm from the body): returns farther than this do not repel. */
#ifndef NAV_APF_INFLUENCE_CM
#define NAV_APF_INFLUENCE_CM 100
#endif

/* Repulsion gain G (cm³): a return at ρ pushes G·(1/ρ - 1/ρ0)/ρ² times the attraction. */
#ifndef NAV_APF_GAIN_CM3
#define NAV_APF_GAIN_CM3 5000
#endif

/* ---- Checks --------------------------------------------------------------------------- */
#if NAV_V_MIN_MM_S > NAV_V_MAX_MM_S || NAV_V_MAX_MM_S > ROBOT_MAX_WHEEL_SPEED_MM_S
#error "nav_config.h: need NAV_V_MIN_MM_S <= NAV_V_MAX_MM_S <= ROBOT_MAX_WHEEL_SPEED_MM_S"
#endif
#if NAV_STOP_MM >= NAV_SLOW_MM
#error "nav_config.h: NAV_STOP_MM must be below NAV_SLOW_MM"
#endif
#if NAV_SEARCH_RADIUS_MM > 4100 || NAV_SEARCH_RADIUS_MM < 200
#error "nav_config.h: NAV_SEARCH_RADIUS_MM must be 200..4100 (sonar range + body radius)"
#endif
#if NAV_TURN_IN_PLACE_CDEG > 9000 || NAV_TURN_IN_PLACE_CDEG < 500
#error "nav_config.h: NAV_TURN_IN_PLACE_CDEG must be 500..9000"
#endif
#if NAV_SIDE_FREE_CDEG > 2000
#error "nav_config.h: NAV_SIDE_FREE_CDEG must lie within the ZE band (2000 cdeg)"
#endif
#if NAV_FRONT_ANY_MIN < 1 || NAV_FRONT_ANY_MIN > 5
#error "nav_config.h: NAV_FRONT_ANY_MIN must be 1..5"
#endif
#if (NAV_REFLEX_MASK | NAV_FRONT_NEED_MASK | NAV_FRONT_ANY_MASK) > 0x1F
#error "nav_config.h: sensor masks have one bit per sensor 0..4"
#endif
#if NAV_MEMORY_RANGE_CM > 255 || NAV_MEMORY_KEEP_MM > 30000
#error "nav_config.h: NAV_MEMORY_RANGE_CM must be <= 255 (a byte), NAV_MEMORY_KEEP_MM <= 30000"
#endif
#if NAV_MEMORY_PAST_MM < 0 || NAV_MEMORY_PAST_MM > 1000 || NAV_MEMORY_SEEN_TAN_Q15 < 0 ||          \
		NAV_MEMORY_SEEN_TAN_Q15 > 8780 || NAV_MEMORY_BLIND_MM < 0 || NAV_MEMORY_BLIND_MM > 1000 || \
		NAV_MEMORY_VIEW_COS_Q15 < 0 || NAV_MEMORY_VIEW_COS_Q15 > 32767
#error "nav_config.h: NAV_MEMORY_PAST_MM and NAV_MEMORY_BLIND_MM must be 0..1000 mm, NAV_MEMORY_SEEN_TAN_Q15 0..8780 (the cone), NAV_MEMORY_VIEW_COS_Q15 0..32767"
#endif
#if (NAV_LOOK_PERIOD_MS & (NAV_LOOK_PERIOD_MS - 1)) != 0 || NAV_LOOK_PERIOD_MS < 256 || \
		NAV_LOOK_PERIOD_MS > 16384 || NAV_LOOK_CDEG > 4500
#error "nav_config.h: NAV_LOOK_PERIOD_MS must be a power of 2, 256..16384, NAV_LOOK_CDEG <= 4500"
#endif
#if NAV_APF_INFLUENCE_CM < 3 || NAV_APF_INFLUENCE_CM > 200 || NAV_APF_GAIN_CM3 > 65535
#error "nav_config.h: NAV_APF_INFLUENCE_CM must be 3..200 cm, NAV_APF_GAIN_CM3 below 65536"
#endif

#endif
