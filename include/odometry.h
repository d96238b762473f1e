/*
 * odometry.h: dead reckoning of a differential-drive robot from its wheel encoder counts
 * (portable). The geometry is the run-time calibration motor_cal (motor.h: each wheel's
 * diameter, the track, the counts per revolution), robot.h's reference robot by default.
 *
 * Frame (docs/design.md, conventions): x, y in mm, y up; heading 0 = +x, counter-clockwise positive, in centidegrees
 * wrapped to (-18000, 18000]. Forward wheel motion = positive counts.
 *
 * Formats (internal)
 *  - x, y: int32 micrometres plus a 1/512 um fraction (exact sums: no rounding drift);
 *    range +-2147 m, far beyond any arena (odometry_set() accepts +-2000 m).
 *  - heading: uint32 binary angle, 2^32 = one turn (8.4e-8 deg per unit): wraps by itself.
 *  - one count of one wheel turns the robot by that wheel's bam_per_count (0.1083 deg on
 *    the reference robot, 0.2167 deg for one count of difference) and moves it by half that
 *    wheel's um_per_count_q8 (0.567 mm a count).
 *
 * Integration: the midpoint rule per sub-step, x += ds cos(h + dh/2), y += ds sin(h + dh/2),
 * with ds = (dl + dr)/2 and dh = (dr - dl) in counts; fixmath.h's sin/cos (Q15) at 0.01 deg.
 * Deltas larger than ODOMETRY_SUBSTEP_COUNTS are split into equal sub-steps.
 *
 * Accuracy (test_odometry measures these against exact arcs):
 *  - the encoders' own quantisation: position +-0.57 mm, heading steps of 0.217 deg;
 *  - arithmetic, per metre travelled: constants 3 um, sin/cos and the 0.01 deg angle used
 *    for them < 0.2 mm; per turn: constants 0.0001 deg, none from the integration (the
 *    heading is a plain sum of count differences, exact in the binary angle);
 *  - midpoint rule: length error ds x dh^2/24 per sub-step, < 1e-5 of the distance at the
 *    control period's sub-steps.
 * Real robots are limited by wheel diameter and track tolerances and slip (1 % of track
 * error = 3.6 deg per turn): calibrate them at run time (README "Calibration"). A turn in
 * place and a driven curve slip otherwise than the squares the track is fitted on: the heading
 * change takes the calibration's own correction for each (motor_cal.spin_q15, arc_q15).
 *
 * Time: odometry_update() is one sub-step (two sin/cos, a few 32-bit multiplies) per
 * ODOMETRY_SUBSTEP_COUNTS counts of the larger delta: one for every normal update; at most
 * 2048 for int16 extremes.
 */
#ifndef ODOMETRY_H
#define ODOMETRY_H

#include <stdint.h>

#define ODOMETRY_XY_LIMIT_MM 2000000L /* |x|, |y| accepted by odometry_set(), mm */

typedef struct {
	int32_t x_um, y_um;      /* position, micrometres */
	uint16_t x_frac, y_frac; /* fraction of a micrometre, 1/512 um (0..511) */
	uint32_t heading;        /* binary angle, 2^32 = one turn, CCW from +x */
} odometry_t;

/* The pose in the link's units (cm, degrees: README, command link). */
typedef struct {
	int32_t x_mm, y_mm;   /* rounded to the nearest mm */
	int16_t heading_cdeg; /* (-18000, 18000] */
} odometry_pose_t;

/* Sets the pose to (0, 0, 0). */
void odometry_init(odometry_t *o);

/* Sets the pose (the link's `pose X Y H`): x, y in mm (|x|, |y| <= ODOMETRY_XY_LIMIT_MM),
 * heading in cdeg (any value, wrapped). Returns 0, or -1 (pose unchanged) when out of range. */
int8_t odometry_set(odometry_t *o, int32_t x_mm, int32_t y_mm, int32_t heading_cdeg);

/* Adds the wheels' motion since the last update: dl, dr in encoder counts, forward
 * positive. Call it with every new pair of deltas (motor_update() does, every control
 * period). */
void odometry_update(odometry_t *o, int16_t dl, int16_t dr);

/* The pose in mm and cdeg. */
void odometry_get(const odometry_t *o, odometry_pose_t *p);

/* Heading in cdeg, (-18000, 18000]. */
int16_t odometry_heading_cdeg(const odometry_t *o);

#endif
