/*
 * Host tests of src/motor/odometry.c: known motions (1 m straight, a spin in place, arcs)
 * against exact geometry, heading wrap, set/get, large deltas.
 *
 * The reference is the exact pose of a differential drive whose wheels move continuously;
 * the odometry gets what the encoders would report: the whole counts of each wheel's travel,
 * every 10 ms. So the figures include the encoders' own quantisation (0.567 mm, 0.217 deg).
 */
#include <math.h>
#include <stdlib.h>

#include "motor.h"
#include "motor_geometry.h"
#include "odometry.h"
#include "testlib.h"

#define MM_PER_COUNT (M_PI * ROBOT_WHEEL_DIAMETER_UM / 1000.0 / ROBOT_ENC_COUNTS_PER_REV)
#define TRACK        ((double)ROBOT_TRACK_MM)

typedef struct {
	double x, y, h; /* exact pose: mm, mm, rad */
	double sl, sr;  /* exact wheel travel, mm */
	long cl, cr;    /* counts reported so far */
	odometry_t o;
} motion_t;

static void motion_init(motion_t *m, double x, double y, double h_deg)
{
	m->x = x;
	m->y = y;
	m->h = h_deg * M_PI / 180.0;
	m->sl = m->sr = 0;
	m->cl = m->cr = 0;
	odometry_init(&m->o);
	CHECK_EQ(odometry_set(&m->o, (int32_t)lround(x), (int32_t)lround(y),
	                      (int32_t)lround(h_deg * 100)),
	         0);
}

/* Drives both wheels at vl, vr (mm/s) for t seconds, the odometry updated every 10 ms. The
 * exact pose is integrated in 0.1 ms steps with the exact arc. */
static void motion_drive(motion_t *m, double vl, double vr, double t)
{
	int steps = (int)lround(t / 0.01);
	for (int k = 0; k < steps; k++) {
		for (int j = 0; j < 100; j++) {
			double dt = 1e-4, dl = vl * dt, dr = vr * dt;
			double ds = (dl + dr) / 2, dh = (dr - dl) / TRACK;
			if (fabs(dh) < 1e-12) {
				m->x += ds * cos(m->h);
				m->y += ds * sin(m->h);
			} else {
				double r = ds / dh;
				m->x += r * (sin(m->h + dh) - sin(m->h));
				m->y -= r * (cos(m->h + dh) - cos(m->h));
			}
			m->h += dh;
			m->sl += dl;
			m->sr += dr;
		}
		long cl = (long)floor(m->sl / MM_PER_COUNT), cr = (long)floor(m->sr / MM_PER_COUNT);
		odometry_update(&m->o, (int16_t)(cl - m->cl), (int16_t)(cr - m->cr));
		m->cl = cl;
		m->cr = cr;
	}
}

static double pos_err(const motion_t *m)
{
	odometry_pose_t p;
	odometry_get(&m->o, &p);
	/* Use the micrometre state, not the rounded mm, to see the arithmetic. */
	double x = m->o.x_um / 1000.0, y = m->o.y_um / 1000.0;
	(void)p;
	return hypot(x - m->x, y - m->y);
}

static double head_err_deg(const motion_t *m)
{
	double h = odometry_heading_cdeg(&m->o) / 100.0;
	double want = fmod(m->h * 180.0 / M_PI, 360.0);
	double e = fmod(h - want + 540.0, 360.0) - 180.0;
	return fabs(e);
}

TEST(test_odometry_geometry_constants)
{
	/* The rounded constants against their exact values. */
	CHECK_NEAR(MOTOR_UM_PER_COUNT_Q8 / 256.0, MM_PER_COUNT * 1000.0, 0.004);
	double bam = MM_PER_COUNT / TRACK / (2 * M_PI) * 4294967296.0;
	CHECK_NEAR(ODOMETRY_BAM_PER_COUNT, bam, 1.0);
	CHECK_NEAR(MOTOR_MM_S_PER_CDEG_S_Q20 / 1048576.0, TRACK / 2 * M_PI / 18000.0, 1e-6);
	printf("  %.4f um/count (Q8 %ld), %.5f deg per count of difference\n",
	       MOTOR_UM_PER_COUNT_Q8 / 256.0, (long)MOTOR_UM_PER_COUNT_Q8,
	       ODOMETRY_BAM_PER_COUNT * 360.0 / 4294967296.0);
}

TEST(test_odometry_straight_metre)
{
	static const double headings[] = { 0, 90, -45, 180, 33.3 };
	for (size_t i = 0; i < sizeof headings / sizeof headings[0]; i++) {
		motion_t m;
		motion_init(&m, 100, -200, headings[i]);
		motion_drive(&m, 250, 250, 4.0); /* 1 m */
		odometry_pose_t p;
		odometry_get(&m.o, &p);
		double travelled = hypot(p.x_mm - 100, p.y_mm + 200);
		printf("  1 m at %5.1f deg: position error %.3f mm, heading error %.3f deg\n", headings[i],
		       pos_err(&m), head_err_deg(&m));
		CHECK(pos_err(&m) <= 1.0); /* brief: <= 10 mm; quantisation 0.57 */
		CHECK(head_err_deg(&m) <= 0.01);
		CHECK_NEAR(travelled, 1000, 1.5);
	}
}

TEST(test_odometry_spin_in_place)
{
	motion_t m;
	motion_init(&m, 0, 0, 0);
	/* One full turn: each wheel pi x 150 / 2 = 235.6 mm in opposite directions. */
	double s = M_PI * TRACK;
	motion_drive(&m, -s / 2 / 2.0, s / 2 / 2.0, 2.0);
	printf("  360 deg spin: heading error %.3f deg, drift %.3f mm\n", head_err_deg(&m),
	       pos_err(&m));
	CHECK(head_err_deg(&m) <= 0.25); /* brief: <= 2 deg; one count 0.217 */
	CHECK(pos_err(&m) <= 0.5);
	/* Five turns the other way. */
	motion_drive(&m, s / 2 / 2.0, -s / 2 / 2.0, 10.0);
	CHECK(head_err_deg(&m) <= 0.25);
	CHECK(pos_err(&m) <= 0.5);
}

/* Total heading change of a wheel motion given as counts per 10 ms update (binary angle
 * summed without wrap, in degrees). */
static double turned_deg(int16_t dl, int16_t dr, int updates)
{
	odometry_t o;
	odometry_init(&o);
	double sum = 0.0;
	for (int k = 0; k < updates; k++) {
		uint32_t before = o.heading;
		odometry_update(&o, dl, dr);
		sum += (int32_t)(o.heading - before) * (360.0 / 4294967296.0);
	}
	return sum;
}

TEST(test_odometry_turn_corrections_by_the_kind_of_motion)
{
	/* `spin 0.44` and `arc -0.50`: x 32768 / 100 */
	const int16_t spin_q15 = 144, arc_q15 = -164;
	static const int16_t moves[][2] = { { -7, 7 },  { 7, -7 }, { -2, 9 }, { 5, 9 },
		                                { -9, -4 }, { 0, 9 },  { 9, 0 },  { 6, 6 } };
	for (size_t i = 0; i < sizeof moves / sizeof moves[0]; i++) {
		int16_t dl = moves[i][0], dr = moves[i][1];
		motor_cal_default(&motor_cal);
		double plain = turned_deg(dl, dr, 500);
		motor_cal.spin_q15 = spin_q15;
		motor_cal.arc_q15 = arc_q15;
		CHECK_EQ(motor_cal_check(&motor_cal), MOTOR_CAL_OK);
		motor_cal_update(&motor_cal);
		double corrected = turned_deg(dl, dr, 500);
		int opposite = (dl < 0 && dr > 0) || (dl > 0 && dr < 0), pivot = dl == 0 || dr == 0;
		double want = pivot ? plain : plain * (1.0 + (opposite ? spin_q15 : arc_q15) / 32768.0);
		printf("  counts (%d, %d) x 500: %.3f deg, corrected %.3f deg\n", dl, dr, plain, corrected);
		/* within a binary-angle unit a step of the exact product */
		CHECK_NEAR(corrected, want, fabs(plain) * 2e-5 + 1e-6);
		if (pivot)
			CHECK(corrected == plain);
	}
	/* The extremes of both settings on the largest sub-step: no overflow, the sign kept. */
	for (int s = -MOTOR_CAL_TURN_MAX_Q15; s <= MOTOR_CAL_TURN_MAX_Q15;
	     s += 2 * MOTOR_CAL_TURN_MAX_Q15) {
		motor_cal_default(&motor_cal);
		motor_cal.track_10um = MOTOR_CAL_TRACK_MIN;
		motor_cal.wheel_10um[MOTOR_LEFT] = motor_cal.wheel_10um[MOTOR_RIGHT] = 22900;
		motor_cal.counts_per_rev = 360;
		motor_cal.spin_q15 = motor_cal.arc_q15 = (int16_t)s;
		CHECK_EQ(motor_cal_check(&motor_cal), MOTOR_CAL_OK);
		motor_cal_update(&motor_cal);
		double per_count = (double)motor_cal.bam_per_count[MOTOR_LEFT] * (360.0 / 4294967296.0);
		double got = turned_deg(-ODOMETRY_SUBSTEP_COUNTS, ODOMETRY_SUBSTEP_COUNTS, 1);
		CHECK_NEAR(got, 2 * ODOMETRY_SUBSTEP_COUNTS * per_count * (1.0 + s / 32768.0), 1e-3);
		CHECK(turned_deg(ODOMETRY_SUBSTEP_COUNTS, -ODOMETRY_SUBSTEP_COUNTS, 1) < 0);
		got = turned_deg(1, ODOMETRY_SUBSTEP_COUNTS, 1);
		CHECK_NEAR(got, (ODOMETRY_SUBSTEP_COUNTS - 1) * per_count * (1.0 + s / 32768.0), 1e-3);
	}
	motor_cal_default(&motor_cal);
	motor_cal.spin_q15 = MOTOR_CAL_TURN_MAX_Q15 + 1;
	CHECK_EQ(motor_cal_check(&motor_cal), MOTOR_CAL_ERR_RANGE);
	motor_cal_default(&motor_cal);
	motor_cal.arc_q15 = -MOTOR_CAL_TURN_MAX_Q15 - 1;
	CHECK_EQ(motor_cal_check(&motor_cal), MOTOR_CAL_ERR_RANGE);
	motor_cal_default(&motor_cal);
}

TEST(test_odometry_arcs)
{
	/* Quarter circle of radius 500 mm, a full circle of radius 200, an S-curve. */
	motion_t m;
	motion_init(&m, 0, 0, 0);
	double r = 500, w = 0.5; /* rad/s */
	motion_drive(&m, w * (r - TRACK / 2), w * (r + TRACK / 2), M_PI / 2 / w);
	printf("  quarter arc R 500: at (%.1f, %.1f) want (%.1f, %.1f), error %.3f mm, %.3f deg\n",
	       m.o.x_um / 1000.0, m.o.y_um / 1000.0, m.x, m.y, pos_err(&m), head_err_deg(&m));
	CHECK_NEAR(m.x, 500, 1.0); /* the reference itself is on the circle */
	CHECK_NEAR(m.y, 500, 1.0);
	CHECK(pos_err(&m) <= 1.0);
	CHECK(head_err_deg(&m) <= 0.25);

	motion_init(&m, 50, 50, 45);
	r = 200;
	w = 1.0;
	motion_drive(&m, -w * (r - TRACK / 2), -w * (r + TRACK / 2), 2 * M_PI / w); /* backwards */
	printf("  full circle R 200 backwards: error %.3f mm, %.3f deg\n", pos_err(&m),
	       head_err_deg(&m));
	CHECK(pos_err(&m) <= 1.0);
	CHECK(head_err_deg(&m) <= 0.25);

	motion_init(&m, 0, 0, 0);
	for (int k = 0; k < 4; k++) {
		motion_drive(&m, 300, 200, 1.0);
		motion_drive(&m, 200, 300, 1.0);
	}
	printf("  S-curves 8 s: error %.3f mm, %.3f deg\n", pos_err(&m), head_err_deg(&m));
	CHECK(pos_err(&m) <= 1.5);
	CHECK(head_err_deg(&m) <= 0.25);
}

TEST(test_odometry_long_run_no_drift)
{
	/* A 40 s tour of mixed motions (10 m): the arithmetic adds nothing that grows. */
	motion_t m;
	motion_init(&m, -1000, 2000, -90);
	for (int k = 0; k < 10; k++) {
		motion_drive(&m, 300, 300, 2.0);
		motion_drive(&m, 150, -150, 0.7);
		motion_drive(&m, 250, 180, 1.3);
	}
	printf("  10 m tour: error %.3f mm, %.3f deg\n", pos_err(&m), head_err_deg(&m));
	CHECK(pos_err(&m) <= 3.0);
	CHECK(head_err_deg(&m) <= 0.25);
}

TEST(test_odometry_heading_wrap)
{
	odometry_t o;
	odometry_init(&o);
	CHECK_EQ(odometry_set(&o, 0, 0, 17900), 0);
	CHECK_EQ(odometry_heading_cdeg(&o), 17900);
	/* Turn left through +180: 10 counts of difference = 2.17 deg. */
	odometry_update(&o, -5, 5);
	int16_t h = odometry_heading_cdeg(&o);
	CHECK(h < 0);
	CHECK_NEAR(h, 17900 + 10 * 21.666 - 36000, 2);
	odometry_update(&o, 5, -5);
	CHECK_NEAR(odometry_heading_cdeg(&o), 17900, 1);
	/* Set wraps any angle; 180 is +18000, never -18000. */
	odometry_set(&o, 0, 0, -18000);
	CHECK_EQ(odometry_heading_cdeg(&o), 18000);
	odometry_set(&o, 0, 0, 36000 * 5 + 12345);
	CHECK_EQ(odometry_heading_cdeg(&o), 12345);
	odometry_set(&o, 0, 0, -27000);
	CHECK_EQ(odometry_heading_cdeg(&o), 9000);
	/* Every cdeg survives set/get. */
	int bad = 0;
	for (int32_t c = -17999; c <= 18000; c++) {
		odometry_set(&o, 0, 0, c);
		if (odometry_heading_cdeg(&o) != c)
			bad++;
	}
	CHECK_EQ(bad, 0);
	/* Driving straight at 180 deg goes to -x. */
	odometry_set(&o, 0, 0, 18000);
	odometry_update(&o, 10, 10);
	odometry_pose_t p;
	odometry_get(&o, &p);
	CHECK_EQ(p.x_mm, -6);
	CHECK_EQ(p.y_mm, 0);
}

TEST(test_odometry_set_get)
{
	odometry_t o;
	odometry_pose_t p;
	odometry_init(&o);
	odometry_get(&o, &p);
	CHECK(p.x_mm == 0 && p.y_mm == 0 && p.heading_cdeg == 0);
	CHECK_EQ(odometry_set(&o, 1234, -5678, 4500), 0);
	odometry_get(&o, &p);
	CHECK_EQ(p.x_mm, 1234);
	CHECK_EQ(p.y_mm, -5678);
	CHECK_EQ(p.heading_cdeg, 4500);
	/* Out of range: refused, pose unchanged. */
	CHECK_EQ(odometry_set(&o, ODOMETRY_XY_LIMIT_MM + 1, 0, 0), -1);
	CHECK_EQ(odometry_set(&o, 0, -ODOMETRY_XY_LIMIT_MM - 1, 0), -1);
	odometry_get(&o, &p);
	CHECK_EQ(p.x_mm, 1234);
	CHECK_EQ(p.heading_cdeg, 4500);
	CHECK_EQ(odometry_set(&o, -ODOMETRY_XY_LIMIT_MM, ODOMETRY_XY_LIMIT_MM, 0), 0);
	odometry_get(&o, &p);
	CHECK_EQ(p.x_mm, -ODOMETRY_XY_LIMIT_MM);
	/* Rounding of negative positions: -0.4 mm -> 0, -0.6 -> -1. */
	odometry_set(&o, 0, 0, 18000);
	odometry_update(&o, 1, 0); /* ds = 0.284 mm backwards along -x... */
	odometry_get(&o, &p);
	CHECK_EQ(p.x_mm, 0);
	odometry_set(&o, 0, 0, 18000);
	odometry_update(&o, 1, 1); /* 0.567 mm toward -x */
	odometry_get(&o, &p);
	CHECK_EQ(p.x_mm, -1);
}

/* The mm a pose reports: the nearest mm, halves up, for every micrometre value (odometry.c
 * divides by 1000 without a division: this pins it against floor((um + 500) / 1000)). */
TEST(test_odometry_get_rounds_every_um)
{
	odometry_t o;
	odometry_pose_t p;
	odometry_init(&o);
	long bad = 0;
	for (int64_t um = -3000000; um <= 3000000; um += 1) {
		o.x_um = (int32_t)um;
		o.y_um = (int32_t)-um;
		odometry_get(&o, &p);
		int64_t want_x = (um + 500 >= 0) ? (um + 500) / 1000 : -((-(um + 500) + 999) / 1000);
		int64_t want_y = (-um + 500 >= 0) ? (-um + 500) / 1000 : -((-(-um + 500) + 999) / 1000);
		if (p.x_mm != want_x || p.y_mm != want_y) {
			if (bad++ < 5)
				CHECK_MSG(0, "%lld um -> %d / %d mm, want %lld / %lld", (long long)um, p.x_mm,
				          p.y_mm, (long long)want_x, (long long)want_y);
		}
	}
	static const int32_t far[] = {
		2000000000, -2000000000,     2000000499,    -2000000500,
		1999999999, INT32_MAX - 500, INT32_MIN + 1,
	};
	for (size_t i = 0; i < sizeof far / sizeof far[0]; i++) {
		o.x_um = far[i];
		odometry_get(&o, &p);
		int64_t v = (int64_t)far[i] + 500;
		int64_t want = v >= 0 ? v / 1000 : -((-v + 999) / 1000);
		CHECK_MSG(p.x_mm == want, "%d um -> %d mm, want %lld", far[i], p.x_mm, (long long)want);
	}
	CHECK_EQ(bad, 0);
}

TEST(test_odometry_large_deltas)
{
	/* One update with many counts is split into sub-steps: close to the exact arc, as many
	 * small updates are. (Splitting rounds counts into the sub-steps: within a count.) */
	odometry_t a, b;
	odometry_init(&a);
	odometry_init(&b);
	odometry_update(&a, 1000, 1400);
	for (int k = 0; k < 100; k++)
		odometry_update(&b, 10, 14);
	double c = MM_PER_COUNT, dh = 400 * c / TRACK, rad = 1200 * c / dh;
	double ex = rad * sin(dh), ey = rad * (1 - cos(dh));
	printf("  1000/1400 counts at once: error %.3f mm; as 100 x 10/14: %.3f mm\n",
	       hypot(a.x_um / 1000.0 - ex, a.y_um / 1000.0 - ey),
	       hypot(b.x_um / 1000.0 - ex, b.y_um / 1000.0 - ey));
	CHECK(hypot(a.x_um / 1000.0 - ex, a.y_um / 1000.0 - ey) <= 1.0);
	CHECK(hypot(b.x_um / 1000.0 - ex, b.y_um / 1000.0 - ey) <= 0.2);
	CHECK_EQ(odometry_heading_cdeg(&a), odometry_heading_cdeg(&b));
	/* Extremes: bounded, no overflow. */
	odometry_init(&a);
	odometry_update(&a, 32767, -32768);
	odometry_update(&a, -32768, 32767);
	CHECK(labs((long)a.x_um) < 1000000 && labs((long)a.y_um) < 1000000);
	odometry_update(&a, 32767, 32767); /* 18.6 m straight */
	odometry_pose_t p;
	odometry_get(&a, &p);
	CHECK_NEAR(hypot(p.x_mm, p.y_mm), 32767 * MM_PER_COUNT, 300);
}

TEST(test_odometry_per_wheel_calibration)
{
	/* Wheels of 64.5 and 65.5 mm roll 1 m straight: the left encoder counts 1.5 % more. With
	 * the diameters calibrated the odometry sees a straight metre; with the defaults it sees
	 * a curve. */
	const double dl_mm = 64.5, dr_mm = 65.5;
	for (int calibrated = 0; calibrated <= 1; calibrated++) {
		motor_cal_default(&motor_cal);
		if (calibrated) {
			motor_cal.wheel_10um[MOTOR_LEFT] = 6450;
			motor_cal.wheel_10um[MOTOR_RIGHT] = 6550;
			CHECK_EQ(motor_cal_check(&motor_cal), MOTOR_CAL_OK);
			motor_cal_update(&motor_cal);
		}
		odometry_t o;
		odometry_init(&o);
		long cl = 0, cr = 0;
		for (int k = 1; k <= 400; k++) { /* 2.5 mm a step, 250 mm/s at 100 Hz */
			double s = 2.5 * k;
			long nl = (long)floor(s / (M_PI * dl_mm / ROBOT_ENC_COUNTS_PER_REV));
			long nr = (long)floor(s / (M_PI * dr_mm / ROBOT_ENC_COUNTS_PER_REV));
			odometry_update(&o, (int16_t)(nl - cl), (int16_t)(nr - cr));
			cl = nl;
			cr = nr;
		}
		odometry_pose_t p;
		odometry_get(&o, &p);
		printf("  %s: x %ld mm, y %ld mm, heading %.2f deg\n",
		       calibrated ? "calibrated" : "defaults", (long)p.x_mm, (long)p.y_mm,
		       p.heading_cdeg / 100.0);
		if (calibrated) {
			CHECK(labs((long)p.x_mm - 1000) <= 2);
			CHECK(labs((long)p.y_mm) <= 3);
			CHECK(abs(p.heading_cdeg) <= 30);
		} else {
			CHECK(abs(p.heading_cdeg) >= 300);
		}
	}
	motor_cal_default(&motor_cal);
}
