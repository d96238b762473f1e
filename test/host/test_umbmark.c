/*
 * Host tests of sim/calib/umbmark.c (the UMBmark arithmetic of build/sim/calibrate):
 * return errors in a turned start frame, and the whole method on a kinematic robot whose
 * true track and wheel diameters differ from its settings. That robot drives the square
 * exactly by its own odometry (straight legs, turns in place), so its return errors are
 * the two systematic errors alone: the fit must name them to first order, and one
 * correction must shrink the errors by far more than the paper's factor of ten.
 */
#include <math.h>

#include "calib/umbmark.h"
#include "testlib.h"

#define PI      3.14159265358979323846
#define SIDE_CM 100.0

TEST(test_umbmark_return_error_in_the_start_frame)
{
	/* Started at (50, 20) facing +y; truly ended 3 cm ahead of it and 1 cm to its right,
	 * while the odometry says (1, 0.5). */
	umb_pose_t start = { 50.0, 20.0, 90.0 }, end = { 51.0, 23.0, 95.0 }, odo = { 1.0, 0.5, 4.0 };
	umb_error_t e = umb_return_error(start, end, odo);
	CHECK_NEAR(e.x_cm, 3.0 - 1.0, 1e-9);
	CHECK_NEAR(e.y_cm, -1.0 - 0.5, 1e-9);
	umb_error_t v[3] = { { 1, 2 }, { 3, -4 }, { 2, 5 } };
	umb_error_t c = umb_centre(v, 3);
	CHECK_NEAR(c.x_cm, 2.0, 1e-12);
	CHECK_NEAR(c.y_cm, 1.0, 1e-12);
	CHECK_NEAR(umb_emax((umb_error_t){ 3, 4 }, (umb_error_t){ 1, 1 }), 5.0, 1e-12);
}

/* A robot whose true geometry differs from the settings its odometry uses. */
typedef struct {
	double wheel_l, wheel_r, track; /* true (mm) */
	double set_l, set_r, set_track; /* the odometry's (mm) */
} robot_t;

/* Moves the true pose by the wheels' true travels sl, sr (mm): an exact arc. */
static void move(umb_pose_t *p, double sl, double sr, double track)
{
	double h = p->heading_deg * PI / 180.0, ds = 0.5 * (sl + sr) / 10.0, dh = (sr - sl) / track;
	if (fabs(dh) < 1e-12) {
		p->x_cm += ds * cos(h);
		p->y_cm += ds * sin(h);
	} else {
		double r = ds / dh;
		p->x_cm += r * (sin(h + dh) - sin(h));
		p->y_cm -= r * (cos(h + dh) - cos(h));
	}
	p->heading_deg += dh * 180.0 / PI;
}

/* The return error of one square, driven exactly by the odometry: each leg SIDE_CM by
 * both wheels' counts, each turn 90 degrees by the counts' difference (left = +1). */
static umb_error_t square(const robot_t *r, int left)
{
	umb_pose_t p = { 0.0, 0.0, 0.0 }, start = p, odo_end = { 0.0, 0.0, 0.0 };
	for (int leg = 0; leg < 4; leg++) {
		double odo_mm = SIDE_CM * 10.0; /* what both wheels' counts say */
		move(&p, odo_mm * r->wheel_l / r->set_l, odo_mm * r->wheel_r / r->set_r, r->track);
		/* each wheel's share of 90 deg */
		double turn_mm = (left ? 1.0 : -1.0) * 0.5 * r->set_track * PI / 2.0;
		if (leg < 3)
			move(&p, -turn_mm * r->wheel_l / r->set_l, turn_mm * r->wheel_r / r->set_r, r->track);
	}
	return umb_return_error(start, p, odo_end);
}

static double emax_of(const robot_t *r, umb_error_t *cw, umb_error_t *ccw)
{
	*cw = square(r, 0);
	*ccw = square(r, 1);
	return umb_emax(*cw, *ccw);
}

TEST(test_umbmark_recovers_track_and_diameter_ratio_of_a_kinematic_robot)
{
	/* Track 2 % longer than set (slip and scrub in turns make it so), wheels 0.7 % and
	 * 0.3 % apart, either way round; the set diameters are the true mean, as the distance
	 * run before the square leaves them (a wrong mean would scale the turns too, and the
	 * track would take that up). */
	static const robot_t robots[] = {
		{ 64.93, 65.38, 153.0, 65.155, 65.155, 150.0 },
		{ 65.20, 64.80, 148.0, 65.0, 65.0, 150.0 },
		{ 65.00, 65.20, 150.0, 65.1, 65.1, 150.0 },
	};
	for (unsigned i = 0; i < sizeof robots / sizeof robots[0]; i++) {
		robot_t r = robots[i];
		umb_error_t cw, ccw;
		double before = emax_of(&r, &cw, &ccw);
		umb_fit_t f;
		CHECK(umb_fit(cw, ccw, SIDE_CM, r.set_track, &f) == 0);
		double want_eb = r.track / r.set_track;
		double want_ed = (r.wheel_r / r.set_r) / (r.wheel_l / r.set_l);
		/* First order: within a tenth of each error's size, plus the second-order terms of
		 * the other (alpha and beta of 0.02 rad: 4e-4 squared, halved). */
		CHECK_NEAR(f.e_b, want_eb, 0.1 * fabs(want_eb - 1.0) + 2e-4);
		CHECK_NEAR(f.e_d, want_ed, 0.1 * fabs(want_ed - 1.0) + 2e-5);
		umb_correct(&f, &r.set_l, &r.set_r, &r.set_track);
		CHECK_NEAR(0.5 * (r.set_l + r.set_r), 0.5 * (robots[i].set_l + robots[i].set_r), 1e-9);
		double after = emax_of(&r, &cw, &ccw);
		printf("  robot %u: E_max %.2f cm -> %.3f cm (track %.2f mm, wheels %.3f / %.3f mm)\n", i,
		       before, after, r.set_track, r.set_l, r.set_r);
		CHECK_MSG(after < before / 10.0, "robot %u: %.3f cm after, %.3f before", i, after, before);
		/* The settings are now the true geometry but for the mean diameter, which a
		 * square cannot see (the distance run's). */
		CHECK_NEAR(r.set_track, r.track, 0.002 * r.track);
		CHECK_NEAR(r.set_r / r.set_l, r.wheel_r / r.wheel_l, 2e-4);
	}
}

TEST(test_umbmark_refuses_errors_beyond_its_formulas)
{
	umb_fit_t f;
	/* alpha of about 30 degrees: the robot turns a third short, not a calibration. */
	umb_error_t cw = { -105.0, -105.0 }, ccw = { -105.0, 105.0 };
	CHECK(umb_fit(cw, ccw, SIDE_CM, 150.0, &f) == -1);
	umb_error_t zero = { 0.0, 0.0 };
	CHECK(umb_fit(zero, zero, SIDE_CM, 150.0, &f) == 0);
	CHECK(f.e_b == 1.0 && f.e_d == 1.0 && isinf(f.radius_cm));
}
