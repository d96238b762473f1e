/*
 * umbmark: the arithmetic of Borenstein and Feng's UMBmark test (the University of
 * Michigan Benchmark for odometry), for build/sim/calibrate and its tests.
 *
 * The robot drives a square of side L by its own odometry, counter-clockwise and
 * clockwise, n times each, from a start mark where it is told `pose 0 0 0`. Each run's
 * return error is where the robot truly stopped minus where its odometry says it stopped,
 * in the start's frame (x along the first leg, y to its left). Two systematic errors
 * explain the two directions' mean errors (their centres of gravity):
 *
 *   type A, the effective track differs from the set one: each 90-degree turn (by
 *     odometry) is truly 90 - alpha, the same sign both ways round;
 *   type B, the wheels' diameter ratio differs from the set one: each straight leg (by
 *     odometry) is truly an arc that turns by beta, to the same side both ways round.
 *
 * For our square (first leg along +x; counter-clockwise turns left, clockwise right), to
 * first order in alpha and beta:
 *
 *   x_ccw =  2L (beta - alpha)     y_ccw = -2L (beta - alpha)
 *   x_cw  = -2L (beta + alpha)     y_cw  = -2L (beta + alpha)
 *
 * so alpha = -(x_cw + x_ccw) / 4L = (y_ccw - y_cw) / 4L, beta = -(x_cw - x_ccw) / 4L =
 * -(y_cw + y_ccw) / 4L (the paper's formulas for this orientation; umb_fit() averages the
 * x and y estimates). Then the paper's corrections: the leg's radius R = (L/2) / sin(beta/2),
 * the diameter ratio E_d = (R + b/2) / (R - b/2), the track factor E_b = 90 / (90 - alpha).
 * Units: cm for positions, mm for the track and wheels (the robot's settings), radians.
 */
#ifndef UMBMARK_H
#define UMBMARK_H

/* A pose as the robot reports it (`status`) or as robotsim notes the truth. */
typedef struct {
	double x_cm, y_cm, heading_deg;
} umb_pose_t;

/* A return error, or the mean of several (a centre of gravity), in the start's frame. */
typedef struct {
	double x_cm, y_cm;
} umb_error_t;

/* What a pair of centres of gravity says, and the corrections it asks for. */
typedef struct {
	double alpha_rad; /* type A: each 90-degree turn is short by alpha */
	double beta_rad;  /* type B: each leg turns by beta (left positive) */
	double radius_cm; /* the legs' radius of curvature (INFINITY for beta = 0) */
	double e_b;       /* effective track / set track */
	double e_d;       /* effective right / left diameter over the set ratio */
} umb_fit_t;

/* One run's return error: the true end (true_end) seen from the true start (true_start),
 * minus the end the odometry reports (odo_end, the odometry having been set to 0 0 0 at
 * the start). */
umb_error_t umb_return_error(umb_pose_t true_start, umb_pose_t true_end, umb_pose_t odo_end);

/* The mean of n errors (n >= 1). */
umb_error_t umb_centre(const umb_error_t *e, int n);

/* UMBmark's measure of a robot's systematic odometry error: the larger of the two
 * centres of gravity's distances from the origin (cm). */
double umb_emax(umb_error_t cg_cw, umb_error_t cg_ccw);

/* alpha, beta and the corrections from the centres of gravity of a square of side_cm,
 * driven with the set track track_mm. Returns 0, or -1 when the errors are too large for
 * the formulas (|alpha| or |beta| beyond 20 degrees: wiring, counts or settings are
 * wrong, not merely uncalibrated). */
int umb_fit(umb_error_t cg_cw, umb_error_t cg_ccw, double side_cm, double track_mm, umb_fit_t *f);

/* Applies a fit to the settings: the track times E_b; the wheels' ratio (right / left)
 * times E_d with their mean kept (for equal wheels: left x 2 / (E_d + 1), right
 * x 2 E_d / (E_d + 1), the paper's). */
void umb_correct(const umb_fit_t *f, double *wheel_l_mm, double *wheel_r_mm, double *track_mm);

#endif
