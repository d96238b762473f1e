/*
 * Host tests of the APF baseline's law (src/nav/nav_apf.c): Khatib's repulsion against a
 * double evaluation of G·(1/ρ - 1/ρ0)/ρ², the force's components and direction for
 * returns on each side, cancellation, faulty and silent sensors, and the direction's wrap
 * for goals all round (including straight behind).
 */
#include <math.h>

#include "fixmath.h"
#include "nav.h"
#include "testlib.h"

#define Q15 32767.0

static double rep_ref(double rho)
{
	double rho0 = NAV_APF_INFLUENCE_CM;
	if (rho >= rho0)
		return 0;
	if (rho < ROBOT_SONAR_MIN_CM)
		rho = ROBOT_SONAR_MIN_CM;
	return Q15 * NAV_APF_GAIN_CM3 * (1.0 / rho - 1.0 / rho0) / (rho * rho);
}

static void clear(nav_sonar_t *s)
{
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++)
		s->range_cm[i] = NAV_RANGE_NONE;
	s->fault_mask = 0;
	s->fresh_mask = 0x1F;
}

static int16_t goal_dir(const nav_t *n, const nav_sonar_t *s, double goal_deg, nav_apf_force_t *f)
{
	int16_t c = fx_cos_q15(lround(goal_deg * 100)), sn = fx_sin_q15(lround(goal_deg * 100));
	return nav_apf_direction(n, s, s->fault_mask, c, sn, f);
}

TEST(test_nav_apf_repulsion_follows_khatib)
{
	for (uint16_t rho = 0; rho <= NAV_APF_INFLUENCE_CM + 20; rho++) {
		double want = rep_ref(rho);
		uint32_t got = nav_apf_repulsion(rho);
		if (want > 512.0 * Q15) {
			CHECK_MSG(got == 512u * 32767u, "rho %u: %lu, want the saturation", rho,
			          (unsigned long)got);
			continue;
		}
		/* Q16 quotient then a division: within 0.2 % + 2 units. */
		CHECK_MSG(fabs(got - want) <= 0.002 * want + 2.0, "rho %u: %lu, want %.1f", rho,
		          (unsigned long)got, want);
		if (rho > ROBOT_SONAR_MIN_CM && rho < NAV_APF_INFLUENCE_CM)
			CHECK_MSG(got <= nav_apf_repulsion((uint16_t)(rho - 1)), "rho %u: not decreasing", rho);
	}
	CHECK_EQ(nav_apf_repulsion(NAV_APF_INFLUENCE_CM), 0);
	CHECK_EQ(nav_apf_repulsion(400), 0);
	CHECK(nav_apf_repulsion(NAV_APF_INFLUENCE_CM - 1) > 0);
}

TEST(test_nav_apf_no_return_heads_for_the_goal_all_round)
{
	static nav_t n;
	nav_sonar_t s;
	CHECK_EQ(nav_init(&n), FUZZY_OK);
	clear(&s);
	for (int g = -179; g <= 180; g += 7) {
		nav_apf_force_t f;
		int16_t d = goal_dir(&n, &s, g, &f);
		double err = fabs((double)fx_wrap_cdeg((int32_t)d - g * 100)) / 100.0;
		CHECK_MSG(err <= 0.1, "goal at %d°: direction %.2f°", g, d / 100.0);
		CHECK_NEAR(hypot((double)f.x, (double)f.y), Q15, 4);
	}
	/* Straight behind: (-1, 0) is 180°, never -180° (wrapped into (-180, 180]). */
	CHECK_EQ(goal_dir(&n, &s, 180.0, NULL), 18000);
}

TEST(test_nav_apf_force_components)
{
	static nav_t n;
	nav_sonar_t s;
	nav_init(&n);
	const int bearings[ROBOT_SONAR_COUNT] = ROBOT_SONAR_BEARINGS_DEG;
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++) {
		for (uint16_t rho = 5; rho < NAV_APF_INFLUENCE_CM; rho += 9) {
			clear(&s);
			s.range_cm[i] = rho;
			nav_apf_force_t f;
			goal_dir(&n, &s, 0.0, &f);
			double m = nav_apf_repulsion(rho), b = bearings[i] * M_PI / 180.0;
			double wx = Q15 - m * cos(b), wy = -m * sin(b);
			CHECK_MSG(fabs(f.x - wx) <= 2 + 1e-4 * m && fabs(f.y - wy) <= 2 + 1e-4 * m,
			          "sensor %d at %u cm: (%ld, %ld), want (%.0f, %.0f)", i, rho, (long)f.x,
			          (long)f.y, wx, wy);
		}
	}
}

TEST(test_nav_apf_directions_push_away)
{
	static nav_t n;
	nav_sonar_t s;
	nav_init(&n);
	/* Front-left return: the robot is pushed right (negative); front-right: left. */
	clear(&s);
	s.range_cm[3] = 30;
	int16_t left = goal_dir(&n, &s, 0.0, NULL);
	CHECK(left < 0 && left > -9000);
	clear(&s);
	s.range_cm[1] = 30;
	CHECK_EQ(goal_dir(&n, &s, 0.0, NULL), -left);
	/* Both at once: the lateral parts cancel, straight on (or straight back). */
	s.range_cm[3] = 30;
	int16_t both = goal_dir(&n, &s, 0.0, NULL);
	CHECK(both == 0 || both == 18000);
	/* Dead ahead: weaker than the pull far off (straight on), stronger near (back). */
	clear(&s);
	s.range_cm[2] = NAV_APF_INFLUENCE_CM - 2;
	CHECK_EQ(goal_dir(&n, &s, 0.0, NULL), 0);
	s.range_cm[2] = 3;
	CHECK_EQ(goal_dir(&n, &s, 0.0, NULL), 18000);
	/* A side return turns a sideways goal further away from it: goal 90° left, return on
	 * the left sensor (pushing along -60°, weaker than the pull at 40 cm): the command
	 * swings past 90°, less than 180°. */
	clear(&s);
	s.range_cm[4] = 40;
	int16_t side = goal_dir(&n, &s, 90.0, NULL);
	CHECK(side > 9000 && side < 18000);
}

TEST(test_nav_apf_ignores_faulty_and_silent_sensors)
{
	static nav_t n;
	nav_sonar_t s;
	nav_init(&n);
	clear(&s);
	s.range_cm[3] = 20;
	s.fault_mask = 1u << 3;
	CHECK_EQ(goal_dir(&n, &s, 30.0, NULL), 3000);
	s.fault_mask = 0;
	s.range_cm[3] = ROBOT_SONAR_MAX_CM + 1;
	CHECK_EQ(goal_dir(&n, &s, 30.0, NULL), 3000);
	s.range_cm[3] = NAV_APF_INFLUENCE_CM; /* at ρ0: no push */
	CHECK_EQ(goal_dir(&n, &s, 30.0, NULL), 3000);
	s.range_cm[3] = 0; /* below the minimum: as the minimum, saturated */
	nav_apf_force_t f;
	goal_dir(&n, &s, 30.0, &f);
	CHECK(f.x < 0 && f.y < 0);
}
