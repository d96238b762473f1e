/*
 * Host tests of the navigation's geometry (src/nav, docs/design.md §5): the collision point P, d and α,
 * the heading command. Expected values come from the double reference in nav_fixture.c or
 * from the geometry worked out beside each test.
 *
 * Layout reminder: sensor i sits 100 mm from the centre at bearing -60, -30, 0, 30, 60°;
 * sensor 3 at (86.6, 50) mm. Its arc's clockwise end points at +15°, so with the line along
 * the heading that end is at lateral 50 + r·sin 15° = 50 + 0.2588 r: inside the 150 mm
 * corridor for r <= 386 mm.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fixmath.h"
#include "nav_fixture.h"
#include "testlib.h"

static double deg(int16_t cdeg)
{
	return cdeg / 100.0;
}

TEST(test_nav_no_obstacle_heads_for_goal)
{
	navfx_t f;
	navfx_init(&f);
	navfx_goal(&f, 1000, 1000, 0); /* bearing 45° */
	f.pose.heading_cdeg = 4500;
	navfx_step(&f, 50);
	CHECK_EQ(f.out.has_p, 0);
	CHECK_EQ(f.out.state, NAV_DRIVING);
	CHECK_NEAR(deg(f.out.heading_cmd_cdeg), 45.0, 0.05);
	CHECK_EQ(f.out.omega_cdeg_s, 0);
	CHECK_EQ(f.out.v_mm_s, NAV_V_MAX_MM_S);
	CHECK_EQ(f.out.path_mm, NAV_PATH_CLEAR);
	CHECK_NEAR(f.out.goal_dist_mm, 1414, 1);
}

TEST(test_nav_p_on_the_line_from_front_sensor)
{
	navfx_t f;
	navfx_init(&f);
	f.sonar.range_cm[2] = 80; /* the front arc crosses the line at 100 + 800 mm */
	navfx_step(&f, 50);
	CHECK_EQ(f.out.has_p, 1);
	CHECK_EQ(f.out.p_sensor, 2);
	CHECK_NEAR(f.out.d_mm, 900, 1);
	CHECK_EQ(f.out.alpha_cdeg, 0);
	CHECK_EQ(f.out.state, NAV_AVOIDING);
}

TEST(test_nav_corridor_edge)
{
	navfx_t f;
	navfx_init(&f);
	/* Sensor 3 at 37 cm: its arc's end is at lateral 145.8 mm, inside the 150 mm corridor. */
	f.sonar.range_cm[3] = 37;
	navfx_step(&f, 50);
	CHECK_EQ(f.out.has_p, 1);
	CHECK_EQ(f.out.p_sensor, 3);
	/* P is that end: (86.6 + 370 cos 15°, 145.8) = (444.0, 145.8): d 467.3, α 18.18°. */
	CHECK_NEAR(f.out.d_mm, 467.3, 2);
	CHECK_NEAR(deg(f.out.alpha_cdeg), 18.18, 0.2);
	/* 40 cm: the end is at 153.5 mm, outside. */
	f.sonar.range_cm[3] = 40;
	navfx_step(&f, 50);
	CHECK_EQ(f.out.has_p, 0);
	/* A narrower corridor (margin 40: 140 mm) drops the 37 cm return too. */
	f.nav.params.corridor_margin_mm = 40;
	f.sonar.range_cm[3] = 37;
	navfx_step(&f, 50);
	CHECK_EQ(f.out.has_p, 0);
	/* Mirrored on the right: sensor 1, α negative. */
	f.nav.params.corridor_margin_mm = NAV_CORRIDOR_MARGIN_MM;
	navfx_clear(&f);
	f.sonar.range_cm[1] = 37;
	navfx_step(&f, 50);
	CHECK_EQ(f.out.has_p, 1);
	CHECK_EQ(f.out.p_sensor, 1);
	CHECK_NEAR(deg(f.out.alpha_cdeg), -18.18, 0.2);
}

TEST(test_nav_nearest_return_wins)
{
	navfx_t f;
	navfx_init(&f);
	f.sonar.range_cm[2] = 80; /* on the line, d = 900 */
	f.sonar.range_cm[3] = 37; /* corridor edge, d = 467 */
	navfx_step(&f, 50);
	CHECK_EQ(f.out.p_sensor, 3);
	CHECK_NEAR(f.out.d_mm, 467.3, 2);
	/* A nearer return outside the corridor does not count: sensor 4 at 20 cm ends at
	 * lateral 86.6 + 200 sin 45° = 228 mm. */
	navfx_clear(&f);
	f.sonar.range_cm[2] = 80;
	f.sonar.range_cm[4] = 20;
	navfx_step(&f, 50);
	CHECK_EQ(f.out.has_p, 1);
	CHECK_EQ(f.out.p_sensor, 2);
	CHECK_NEAR(f.out.d_mm, 900, 1);
}

TEST(test_nav_search_radius_and_goal_limit_p)
{
	navfx_t f;
	navfx_init(&f);
	f.sonar.range_cm[2] = 135; /* d = 1450 < R = 1500 */
	navfx_step(&f, 50);
	CHECK_EQ(f.out.has_p, 1);
	f.sonar.range_cm[2] = 145; /* d = 1550 (ends 1500.5) > R */
	navfx_step(&f, 50);
	CHECK_EQ(f.out.has_p, 0);
	f.nav.params.search_radius_mm = 1000; /* R is a runtime parameter */
	f.sonar.range_cm[2] = 135;
	navfx_step(&f, 50);
	CHECK_EQ(f.out.has_p, 0);
	f.nav.params.search_radius_mm = NAV_SEARCH_RADIUS_MM;

	/* Goal 1 m ahead: a wall at 105 cm (range 95) is beyond it, even at the arc's ends
	 * (x = 100 + 950 cos 15° = 1017.6); one at 95 cm (range 85) is not. */
	navfx_goal(&f, 1000, 0, 0);
	f.sonar.range_cm[2] = 95;
	navfx_step(&f, 50);
	CHECK_EQ(f.out.has_p, 0);
	f.sonar.range_cm[2] = 85;
	navfx_step(&f, 50);
	CHECK_EQ(f.out.has_p, 1);
	CHECK_NEAR(f.out.d_mm, 950, 1);
}

TEST(test_nav_faulty_and_silent_sensors_give_no_p)
{
	navfx_t f;
	navfx_init(&f);
	f.sonar.range_cm[3] = 37;
	f.sonar.fault_mask = 1u << 3;
	navfx_step(&f, 50);
	CHECK_EQ(f.out.has_p, 0);
	CHECK_EQ(f.out.blind_mask, 1u << 3);
	/* Readings beyond the rated range are "no echo". */
	f.sonar.fault_mask = 0;
	f.sonar.range_cm[3] = ROBOT_SONAR_MAX_CM + 1;
	navfx_step(&f, 50);
	CHECK_EQ(f.out.has_p, 0);
	/* Readings below the minimum count as the minimum, never as "nothing". */
	f.sonar.range_cm[3] = 0;
	navfx_step(&f, 50);
	CHECK_EQ(f.out.has_p, 1);
	CHECK_NEAR(f.out.d_mm, hypot(86.6 + 20 * cos(15 * M_PI / 180), 50 + 20 * sin(15 * M_PI / 180)),
	           2);
}

/* The goal behind the robot, across ±180°: the heading is -160°, the line's bearing 170°,
 * so the robot faces 30° left of the line and its front sensor plays sensor 3's part in
 * test_nav_corridor_edge. Unwrapped, bearing(P) - β would be -172° - 170° = -342°. */
TEST(test_nav_alpha_wraps_when_goal_is_behind)
{
	navfx_t f;
	navfx_init(&f);
	f.pose.heading_cdeg = -16000;
	navfx_goal(&f, (int32_t)lround(2000 * cos(170 * M_PI / 180)),
	           (int32_t)lround(2000 * sin(170 * M_PI / 180)), 0);
	f.sonar.range_cm[2] = 37;
	navfx_step(&f, 50);
	CHECK_EQ(f.out.has_p, 1);
	CHECK_NEAR(deg(f.out.alpha_cdeg), 18.18, 0.2);
	CHECK_NEAR(f.out.d_mm, 467.3, 2);
	/* The command is wrapped too: 170 + 18.2 + θ (θ < 0 here) stays in (-180, 180]. */
	double want = navref_wrap_deg(170.0 + deg(f.out.alpha_cdeg) + deg(f.out.theta_cdeg));
	CHECK_NEAR(deg(f.out.heading_cmd_cdeg), want, 0.05);
	CHECK(f.out.heading_cmd_cdeg > -18000 && f.out.heading_cmd_cdeg <= 18000);
	/* And the same on the other side of the wrap: goal at -170°, heading 160°. */
	f.pose.heading_cdeg = 16000;
	navfx_goal(&f, (int32_t)lround(2000 * cos(-170 * M_PI / 180)),
	           (int32_t)lround(2000 * sin(-170 * M_PI / 180)), 0);
	navfx_step(&f, 50);
	CHECK_EQ(f.out.has_p, 1);
	CHECK_NEAR(deg(f.out.alpha_cdeg), -18.18, 0.2);
	/* A goal straight behind with nothing in the corridor (the sensors look away). */
	navfx_clear(&f);
	f.pose.heading_cdeg = 0;
	navfx_goal(&f, -2000, 0, 0);
	f.sonar.range_cm[2] = 30;
	navfx_step(&f, 50);
	CHECK_EQ(f.out.has_p, 0);
	CHECK_EQ(f.out.heading_cmd_cdeg, 18000);
	CHECK_EQ(f.out.state, NAV_TURNING);
}

/* Random scenes against the double reference: P's sensor, position, d and α, with P on
 * the whole arc (the worst case) and with the default (NAV_P_CONE_CDEG). */
static void p_matches_reference(int16_t p_cone_cdeg)
{
	navfx_t f;
	navfx_init(&f);
	nav_set_p_cone(&f.nav, p_cone_cdeg);
	srand(12345);
	int compared = 0, found = 0, worst_i = -1;
	double worst = 0;
	for (int i = 0; i < 20000; i++) {
		navfx_clear(&f);
		f.pose.x_mm = rand() % 4001 - 2000;
		f.pose.y_mm = rand() % 4001 - 2000;
		f.pose.heading_cdeg = (int16_t)(rand() % 36000 - 17999);
		int32_t gx = rand() % 6001 - 3000, gy = rand() % 6001 - 3000;
		int tol = 100;
		if (hypot(gx - f.pose.x_mm, gy - f.pose.y_mm) <= tol + 10)
			continue;
		for (int k = 0; k < ROBOT_SONAR_COUNT; k++)
			f.sonar.range_cm[k] = (rand() % 3) ? (uint16_t)(rand() % 200) : NAV_RANGE_NONE;
		f.sonar.fault_mask = (rand() % 4 == 0) ? (uint8_t)(1u << (rand() % 5)) : 0;
		nav_set_goal(&f.nav, gx, gy, (uint16_t)tol);
		navfx_step(&f, 50);
		navref_p_t ref;
		navref_find_p(&f.nav, f.pose.x_mm, f.pose.y_mm, f.pose.heading_cdeg / 100.0, gx, gy,
		              f.sonar.range_cm, f.sonar.fault_mask, &ref);
		/* Skip decisions the firmware makes at its documented resolution: constraint cuts
		 * (5° samples), within 3 mm of the corridor's edge or of the goal and radius
		 * bounds, near-ties between sensors. */
		if (ref.cut || ref.edge_margin < 3.0 || ref.runner_up_d - ref.d < 6.0 ||
		    (ref.found && ref.bound_margin < 3.0))
			continue;
		compared++;
		CHECK_MSG(f.out.has_p == ref.found, "scene %d: has_p %d, reference %d", i, f.out.has_p,
		          ref.found);
		if (!ref.found || !f.out.has_p)
			continue;
		found++;
		CHECK_MSG(f.out.p_sensor == ref.sensor, "scene %d: sensor %d, reference %d", i,
		          f.out.p_sensor, ref.sensor);
		double err = fabs(f.out.d_mm - ref.d);
		CHECK_MSG(err <= 3.0, "scene %d: d %u, reference %.1f", i, f.out.d_mm, ref.d);
		/* An equally good P: on the arc, as near the line as the best point (where |y| is
		 * flat along the arc, points 1 mm apart in |y| can be several mm apart in x). */
		double a = f.out.alpha_cdeg / 100.0 * M_PI / 180.0;
		double px = f.out.d_mm * cos(a), py = f.out.d_mm * sin(a);
		double off =
				navref_arc_distance(ref.sensor, ref.psi0, f.sonar.range_cm[ref.sensor], px, py);
		CHECK_MSG(off <= 3.0, "scene %d: P (%.1f, %.1f) is %.1f mm off the arc", i, px, py, off);
		CHECK_MSG(fabs(fabs(py) - fabs(ref.y)) <= 2.5, "scene %d: |y| %.1f, reference %.1f", i,
		          fabs(py), fabs(ref.y));
		CHECK_MSG(py * ref.y >= 0 || fabs(ref.y) < 2.5, "scene %d: y %.1f, reference %.1f", i, py,
		          ref.y);
		if (err > worst) {
			worst = err;
			worst_i = i;
		}
	}
	printf("  %d scenes compared, %d with a collision point; worst |d - reference| %.2f mm (scene %d)\n",
	       compared, found, worst, worst_i);
	CHECK(compared > 10000);
	CHECK(found > 1000);
}

TEST(test_nav_p_matches_reference_on_random_scenes)
{
	p_matches_reference(ROBOT_SONAR_CONE_HALF_DEG * 100);
	p_matches_reference(NAV_P_CONE_CDEG);
	p_matches_reference(700);
}

/* The default P: on the return's axis (NAV_P_CONE_CDEG = 0). Sensor 3 at 37 cm puts its
 * axis point at (86.6 + 320.4, 50 + 185) = (407.0, 235.0): outside the corridor, though
 * the cone's edge is inside (test_nav_corridor_edge). Sensor 2 at 80 cm: (900, 0). */
TEST(test_nav_default_p_is_on_the_axis)
{
	navfx_t f;
	navfx_init(&f);
	nav_set_p_cone(&f.nav, NAV_P_CONE_CDEG);
	CHECK_EQ(f.nav.p_cone_cdeg, 0);
	f.sonar.range_cm[3] = 37;
	navfx_step(&f, 50);
	CHECK_EQ(f.out.has_p, 0);
	f.sonar.range_cm[2] = 80;
	navfx_step(&f, 50);
	CHECK_EQ(f.out.has_p, 1);
	CHECK_EQ(f.out.p_sensor, 2);
	CHECK_NEAR(f.out.d_mm, 900, 1);
	CHECK_EQ(f.out.alpha_cdeg, 0);
	/* Goal 30° left: the centre sensor's axis point is at α = -30°, d = 900. */
	navfx_goal(&f, (int32_t)lround(3000 * cos(M_PI / 6)), (int32_t)lround(3000 * sin(M_PI / 6)), 0);
	f.sonar.range_cm[2] = NAV_RANGE_NONE;
	f.sonar.range_cm[3] = NAV_RANGE_NONE;
	f.sonar.range_cm[1] = NAV_RANGE_NONE;
	f.sonar.range_cm[2] = 30; /* (400, 0): lateral 400 sin 30° = 200 mm: outside */
	navfx_step(&f, 50);
	CHECK_EQ(f.out.has_p, 0);
	f.sonar.range_cm[2] = 15; /* (250, 0): lateral 125 mm: inside, α = -30° */
	navfx_step(&f, 50);
	CHECK_EQ(f.out.has_p, 1);
	CHECK_NEAR(f.out.d_mm, 250, 1);
	CHECK_NEAR(deg(f.out.alpha_cdeg), -30.0, 0.1);
	/* Out-of-range cone parts are clamped. */
	nav_set_p_cone(&f.nav, 5000);
	CHECK_EQ(f.nav.p_cone_cdeg, ROBOT_SONAR_CONE_HALF_DEG * 100);
	nav_set_p_cone(&f.nav, -5);
	CHECK_EQ(f.nav.p_cone_cdeg, 0);
}

TEST(test_nav_path_matches_reference)
{
	navfx_t f;
	navfx_init(&f);
	srand(777);
	int with_path = 0;
	for (int i = 0; i < 5000; i++) {
		navfx_clear(&f);
		nav_forget(&f.nav); /* the live returns alone: the memory is tested apart */
		for (int k = 0; k < ROBOT_SONAR_COUNT; k++)
			f.sonar.range_cm[k] = (rand() % 2) ? (uint16_t)(2 + rand() % 120) : NAV_RANGE_NONE;
		navfx_step(&f, 50);
		double ref = navref_path_mm(&f.nav.params, f.sonar.range_cm, 0);
		/* Skip scenes decided within 2 mm of the strip's edges. */
		nav_params_t wide = f.nav.params, narrow = f.nav.params;
		wide.path_margin_mm += 2;
		narrow.path_margin_mm -= 2;
		double rw = navref_path_mm(&wide, f.sonar.range_cm, 0);
		double rn = navref_path_mm(&narrow, f.sonar.range_cm, 0);
		if ((rw < 0) != (rn < 0) || fabs(rw - rn) > 3.0)
			continue;
		if (ref < 0) {
			CHECK_MSG(f.out.path_mm == NAV_PATH_CLEAR, "scene %d: path %u, reference none", i,
			          f.out.path_mm);
			continue;
		}
		with_path++;
		CHECK_MSG(f.out.path_mm != NAV_PATH_CLEAR && fabs(f.out.path_mm - ref) <= 3.0,
		          "scene %d: path %u, reference %.1f", i, f.out.path_mm, ref);
	}
	CHECK(with_path > 1000);
}

/* θ comes from the fuzzy engine with (d, α, σ), and the command is β + α + θ, for
 * obstacles in each row of the rule table and on both sides. */
TEST(test_nav_heading_command_in_each_rule_region)
{
	static const struct {
		uint8_t sensor;
		uint16_t range_cm;
		int16_t heading_cdeg; /* robot heading relative to the line */
		const char *what;
	} cases[] = {
		{ 2, 130, 0, "FAR, on the line (ZE)" },
		{ 2, 110, 1200, "FAR, line at the cone's edge" },
		{ 2, 60, 0, "MIDDLE, on the line" },
		{ 3, 30, 0, "NEAR/MIDDLE, left of the line (PS)" },
		{ 1, 30, 0, "NEAR/MIDDLE, right of the line (NS)" },
		{ 3, 10, 0, "NEAR, left (PM/PB)" },
		{ 1, 10, 0, "NEAR, right (NM/NB)" },
		{ 4, 5, 0, "NEAR, far left (PB)" },
		{ 0, 5, 0, "NEAR, far right (NB)" },
	};
	fuzzy_engine_t eng;
	CHECK_EQ(fuzzy_init(&eng, &fuzzy_obstacle_system), FUZZY_OK);
	for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
		navfx_t f;
		navfx_init(&f);
		navfx_goal(&f, 0, 3000, 0); /* β = 90° */
		f.pose.heading_cdeg = (int16_t)(9000 + cases[c].heading_cdeg);
		f.sonar.range_cm[cases[c].sensor] = cases[c].range_cm;
		navfx_step(&f, 50);
		CHECK_MSG(f.out.has_p, "%s: no P", cases[c].what);
		if (!f.out.has_p)
			continue;
		fuzzy_result_t r;
		fuzzy_eval(&eng, fuzzy_d_from_mm(f.out.d_mm), f.out.alpha_cdeg, f.out.side, &r);
		CHECK_MSG(f.out.theta_cdeg == r.out, "%s: θ %d, engine %d", cases[c].what, f.out.theta_cdeg,
		          r.out);
		double want = 90.0 + deg(f.out.alpha_cdeg) + deg(f.out.theta_cdeg);
		if (f.out.why & NAV_WHY_CLAMP) {
			/* The clamp only widens θ, on θ's side. */
			double got =
					navref_wrap_deg(deg(f.out.heading_cmd_cdeg) - 90.0 - deg(f.out.alpha_cdeg));
			CHECK_MSG(fabs(got) >= fabs(deg(f.out.theta_cdeg)) && got * f.out.theta_cdeg >= 0,
			          "%s: clamp %.2f vs θ %.2f", cases[c].what, got, deg(f.out.theta_cdeg));
		} else {
			CHECK_MSG(fabs(navref_wrap_deg(deg(f.out.heading_cmd_cdeg) - want)) < 0.02,
			          "%s: command %.2f, β + α + θ = %.2f", cases[c].what,
			          deg(f.out.heading_cmd_cdeg), want);
		}
		/* The law of the table: outside ZE θ is opposite to α; in ZE it is on σ's side. */
		if (abs(f.out.alpha_cdeg) >= 2000)
			CHECK_MSG((f.out.alpha_cdeg > 0) == (f.out.theta_cdeg < 0), "%s: α %d θ %d",
			          cases[c].what, f.out.alpha_cdeg, f.out.theta_cdeg);
		else if (f.out.alpha_cdeg == 0)
			CHECK_MSG((f.out.side == FUZZY_SIDE_L) == (f.out.theta_cdeg > 0), "%s: σ %d θ %d",
			          cases[c].what, f.out.side, f.out.theta_cdeg);
		printf("  %-38s d %4u mm  α %7.2f°  θ %7.2f°  σ %c  command %7.2f°%s\n", cases[c].what,
		       f.out.d_mm, deg(f.out.alpha_cdeg), deg(f.out.theta_cdeg),
		       f.out.side == FUZZY_SIDE_L ? 'L' : 'R', deg(f.out.heading_cmd_cdeg),
		       (f.out.why & NAV_WHY_CLAMP) ? " (clamped)" : "");
	}
}

/* The clamp: P right in front of the rim, θ from the fuzzy path too small to clear it. */
TEST(test_nav_clamp_keeps_swept_path_off_p)
{
	navfx_t f;
	navfx_init(&f);
	f.sonar.range_cm[2] = 2; /* P at 120 mm: the body would need 90° */
	navfx_step(&f, 50);
	CHECK_EQ(f.out.has_p, 1);
	CHECK(f.out.why & NAV_WHY_CLAMP);
	int16_t off = fx_wrap_cdeg((int32_t)f.out.heading_cmd_cdeg - 0);
	CHECK_EQ(abs(off), 9000);
	CHECK_EQ(f.out.v_mm_s, 0);
}

TEST(test_nav_idle_until_go_and_no_goal)
{
	navfx_t f;
	memset(&f, 0, sizeof f);
	CHECK_EQ(nav_init(&f.nav), FUZZY_OK);
	navfx_clear(&f);
	navfx_step(&f, 50);
	CHECK_EQ(f.out.state, NAV_IDLE);
	CHECK(f.out.why & NAV_WHY_NO_GOAL);
	CHECK_EQ(nav_go(&f.nav), 0);
	navfx_step(&f, 50);
	CHECK_EQ(f.out.state, NAV_IDLE);
	CHECK_EQ(f.out.v_mm_s, 0);
	/* A goal alone does not start; perception runs and shows P meanwhile. */
	nav_set_goal(&f.nav, 2000, 0, 0);
	f.sonar.range_cm[2] = 50;
	navfx_step(&f, 50);
	CHECK_EQ(f.out.state, NAV_IDLE);
	CHECK_EQ(f.out.has_p, 1);
	CHECK_EQ(f.out.v_mm_s, 0);
	CHECK_EQ(f.out.omega_cdeg_s, 0);
	CHECK_EQ(nav_go(&f.nav), 1);
	CHECK(nav_running(&f.nav));
	navfx_step(&f, 50);
	CHECK_EQ(f.out.state, NAV_AVOIDING);
	nav_stop(&f.nav);
	navfx_step(&f, 50);
	CHECK_EQ(f.out.state, NAV_IDLE);
	CHECK_EQ(f.out.v_mm_s, 0);
	CHECK_EQ(f.out.omega_cdeg_s, 0);
}

TEST(test_nav_state_names)
{
	static const char *want[] = { "idle",    "drive", "avoid", "turn",   "reached",
		                          "blocked", "fault", "yield", "follow", "unreachable" };
	_Static_assert(sizeof want / sizeof want[0] == NAV_STATE_COUNT, "a name for every state");
	for (int i = 0; i < NAV_STATE_COUNT; i++)
		CHECK_MSG(strcmp(nav_state_name((uint8_t)i), want[i]) == 0, "state %d: %s", i,
		          nav_state_name((uint8_t)i));
	CHECK(strcmp(nav_state_name(NAV_STATE_COUNT), "?") == 0);
}

TEST(test_nav_bearings_at_run_time)
{
	/* A sensor mounted elsewhere: its bearing set at run time moves P's azimuth with it. */
	navfx_t f;
	navfx_init(&f);
	nav_set_p_cone(&f.nav, 0); /* P on the axis: alpha = the bearing */
	f.sonar.range_cm[3] = 10;  /* its axis point is 10 cm off the line */
	navfx_step(&f, 50);
	CHECK_EQ(f.out.has_p, 1);
	CHECK_EQ(f.out.p_sensor, 3);
	CHECK_EQ(f.out.alpha_cdeg, 3000);
	int8_t b[ROBOT_SONAR_COUNT];
	nav_default_bearings(b);
	b[3] = 20;
	CHECK_EQ(nav_set_bearings(&f.nav, b), 1);
	CHECK_EQ(f.nav.bearing_deg[3], 20);
	navfx_step(&f, 50);
	CHECK_EQ(f.out.has_p, 1);
	CHECK_EQ(f.out.p_sensor, 3);
	CHECK_EQ(f.out.alpha_cdeg, 2000);
	/* Refused: out of order (right to left), beyond +-90; nothing changes. */
	int8_t bad[ROBOT_SONAR_COUNT] = { -60, -30, 0, 0, 60 };
	CHECK_EQ(nav_set_bearings(&f.nav, bad), 0);
	bad[3] = 91;
	bad[4] = 92;
	CHECK_EQ(nav_bearings_check(bad), 0);
	CHECK_EQ(nav_set_bearings(&f.nav, bad), 0);
	CHECK_EQ(f.nav.bearing_deg[3], 20);
	CHECK_EQ(f.nav.sensor[3].ax, fx_cos_q15(2000));
}

TEST(test_nav_cone_constants)
{
	/* nav.c keeps the cone's cos and sin as constants: they must be fixmath's values. */
	CHECK_EQ(fx_cos_q15(ROBOT_SONAR_CONE_HALF_DEG * 100), 31651);
	CHECK_EQ(fx_sin_q15(ROBOT_SONAR_CONE_HALF_DEG * 100), 8481);
	/* and the near returns' wider cone's */
	CHECK_EQ(fx_cos_q15(NAV_NEAR_CONE_HALF_DEG * 100), 30382);
	CHECK_EQ(fx_sin_q15(NAV_NEAR_CONE_HALF_DEG * 100), 12275);
}
