/* umbmark: see umbmark.h. */
#include "calib/umbmark.h"

#include <math.h>

#define PI                3.14159265358979323846
/* Beyond this the first-order formulas mean nothing (and a robot this far off has a
 * fault, not a calibration error). */
#define UMB_ANGLE_MAX_RAD (20.0 * PI / 180.0)

umb_error_t umb_return_error(umb_pose_t true_start, umb_pose_t true_end, umb_pose_t odo_end)
{
	double h = true_start.heading_deg * PI / 180.0;
	double dx = true_end.x_cm - true_start.x_cm, dy = true_end.y_cm - true_start.y_cm;
	umb_error_t e;
	e.x_cm = cos(h) * dx + sin(h) * dy - odo_end.x_cm;
	e.y_cm = -sin(h) * dx + cos(h) * dy - odo_end.y_cm;
	return e;
}

umb_error_t umb_centre(const umb_error_t *e, int n)
{
	umb_error_t c = { 0.0, 0.0 };
	for (int i = 0; i < n; i++) {
		c.x_cm += e[i].x_cm / n;
		c.y_cm += e[i].y_cm / n;
	}
	return c;
}

double umb_emax(umb_error_t cg_cw, umb_error_t cg_ccw)
{
	return fmax(hypot(cg_cw.x_cm, cg_cw.y_cm), hypot(cg_ccw.x_cm, cg_ccw.y_cm));
}

int umb_fit(umb_error_t cg_cw, umb_error_t cg_ccw, double side_cm, double track_mm, umb_fit_t *f)
{
	double l4 = 4.0 * side_cm;
	/* Each from x and from y (umbmark.h); their mean halves the odd terms of second order
	 * that the two axes see with opposite signs. */
	double alpha_x = -(cg_cw.x_cm + cg_ccw.x_cm) / l4, alpha_y = (cg_ccw.y_cm - cg_cw.y_cm) / l4;
	double beta_x = -(cg_cw.x_cm - cg_ccw.x_cm) / l4, beta_y = -(cg_cw.y_cm + cg_ccw.y_cm) / l4;
	f->alpha_rad = 0.5 * (alpha_x + alpha_y);
	f->beta_rad = 0.5 * (beta_x + beta_y);
	if (!(fabs(f->alpha_rad) <= UMB_ANGLE_MAX_RAD && fabs(f->beta_rad) <= UMB_ANGLE_MAX_RAD))
		return -1;
	f->e_b = (PI / 2.0) / (PI / 2.0 - f->alpha_rad);
	/* The radius with the corrected track (the paper's b is the true one). */
	double half_track_cm = 0.5 * f->e_b * track_mm / 10.0;
	if (f->beta_rad == 0.0) {
		f->radius_cm = INFINITY;
		f->e_d = 1.0;
	} else {
		f->radius_cm = (side_cm / 2.0) / sin(f->beta_rad / 2.0);
		f->e_d = (f->radius_cm + half_track_cm) / (f->radius_cm - half_track_cm);
	}
	return 0;
}

void umb_correct(const umb_fit_t *f, double *wheel_l_mm, double *wheel_r_mm, double *track_mm)
{
	*track_mm *= f->e_b;
	/* The ratio times E_d, the sum kept: with equal wheels, the paper's 2 / (E_d + 1) and
	 * 2 E_d / (E_d + 1); after a first round they differ, and the sum stays exact. */
	double sum = *wheel_l_mm + *wheel_r_mm, ratio = f->e_d * *wheel_r_mm / *wheel_l_mm;
	*wheel_l_mm = sum / (1.0 + ratio);
	*wheel_r_mm = sum - *wheel_l_mm;
}
