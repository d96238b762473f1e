/*
 * Host tests of the navigation's speed schedule and safety (nav.h steps 4-6): ramps, turn in
 * place, stopping distance, the reflex and its escape turn, faults, blindness, staleness,
 * goal reached; and invariants over random scenes.
 */
#include <math.h>
#include <stdlib.h>

#include "fixmath.h"
#include "nav_fixture.h"
#include "testlib.h"

/* The schedule's ramp, in double. */
static double ramp(double x, double lo, double hi)
{
	if (x <= lo)
		return NAV_V_MIN_MM_S;
	if (x >= hi)
		return NAV_V_MAX_MM_S;
	return NAV_V_MIN_MM_S + (NAV_V_MAX_MM_S - NAV_V_MIN_MM_S) * (x - lo) / (hi - lo);
}

TEST(test_nav_speed_heading_error)
{
	navfx_t f;
	navfx_init(&f);
	navfx_goal(&f, 2598, 1500, 0); /* bearing 30° */
	navfx_step(&f, 50);
	CHECK_EQ(f.out.state, NAV_DRIVING);
	CHECK_NEAR(f.out.v_mm_s, NAV_V_MAX_MM_S * cos(M_PI / 6), 1.5);
	CHECK_NEAR(f.out.omega_cdeg_s, 3000.0 * NAV_HEADING_KP_Q8 / 256, 20);
	navfx_goal(&f, 0, 3000, 0); /* 90°: beyond the turn-in-place limit */
	navfx_step(&f, 50);
	CHECK_EQ(f.out.state, NAV_TURNING);
	CHECK(f.out.why & NAV_WHY_HEADING);
	CHECK_EQ(f.out.v_mm_s, 0);
	CHECK_EQ(f.out.omega_cdeg_s, NAV_OMEGA_MAX_CDEG_S);
	navfx_goal(&f, 0, -3000, 0);
	navfx_step(&f, 50);
	CHECK_EQ(f.out.omega_cdeg_s, -NAV_OMEGA_MAX_CDEG_S);
}

/* The goal straight behind: heading noise flips the error between +179.5° and -179.5°;
 * the turn keeps its direction. */
TEST(test_nav_turn_direction_kept_near_180)
{
	navfx_t f;
	navfx_init(&f);
	navfx_goal(&f, -3000, 0, 0);
	f.pose.heading_cdeg = 50;
	navfx_step(&f, 50);
	CHECK(f.out.omega_cdeg_s > 0);
	for (int i = 0; i < 10; i++) {
		f.pose.heading_cdeg = (i % 2) ? 50 : -50;
		navfx_step(&f, 50);
		CHECK(f.out.omega_cdeg_s > 0);
	}
	/* Once the error is clearly on the other side, the turn follows it. */
	f.pose.heading_cdeg = -2000;
	navfx_step(&f, 50);
	CHECK(f.out.omega_cdeg_s < 0);
}

TEST(test_nav_speed_falls_with_obstacle_distance)
{
	navfx_t f;
	navfx_init(&f);
	/* P at the corridor's edge (sensor 3, 37 cm: d = 467 mm). The return is nearer than
	 * NAV_NEAR_CONE_MM: its wider cone reaches into the swept path (at 450 mm), and the
	 * speed follows the nearer of the two. */
	f.sonar.range_cm[3] = 37;
	navfx_step(&f, 50);
	CHECK_EQ(f.out.has_p, 1);
	CHECK_MSG(f.out.path_mm > 400 && f.out.path_mm < f.out.d_mm, "path %u, d %u", f.out.path_mm,
	          f.out.d_mm);
	CHECK(f.out.why & NAV_WHY_SLOW_OBST);
	double err = (f.out.heading_cmd_cdeg - f.pose.heading_cdeg) / 100.0;
	CHECK_NEAR(f.out.v_mm_s, ramp(f.out.path_mm, NAV_STOP_MM, NAV_SLOW_MM) * cos(err * M_PI / 180),
	           1.5);

	/* An obstacle on the line coming nearer: v never rises, and stops inside the
	 * stopping distance (the return is in the swept path). The robot faces the
	 * command each time, so that only distance matters. */
	int last = NAV_V_MAX_MM_S + 1;
	for (uint16_t cm = 140; cm >= 11; cm -= 3) {
		navfx_clear(&f);
		f.sonar.range_cm[2] = cm;
		f.pose.heading_cdeg = 0;
		navfx_step(&f, 50);
		double want = ramp(fmin(f.out.d_mm, f.out.path_mm), NAV_STOP_MM, NAV_SLOW_MM);
		double e = (f.out.heading_cmd_cdeg - f.pose.heading_cdeg) / 100.0;
		if (f.out.path_mm < NAV_STOP_MM) {
			CHECK_EQ(f.out.v_mm_s, 0);
			CHECK_EQ(f.out.state, NAV_TURNING);
			CHECK(f.out.why & NAV_WHY_STOP_DIST);
		} else if (fabs(e) <= 60) {
			CHECK_NEAR(f.out.v_mm_s, want * cos(e * M_PI / 180), 1.5);
		}
		CHECK_MSG(f.out.v_mm_s <= last, "range %u: v %d after %d", cm, f.out.v_mm_s, last);
		last = f.out.v_mm_s;
	}
	CHECK_EQ(last, 0);
}

TEST(test_nav_speed_goal_approach_and_fault_cap)
{
	navfx_t f;
	navfx_init(&f);
	navfx_goal(&f, 300, 0, 100); /* 275 mm beyond the inner circle (a quarter of 100 mm) */
	navfx_step(&f, 50);
	CHECK(f.out.why & NAV_WHY_SLOW_GOAL);
	CHECK_NEAR(f.out.v_mm_s, ramp(300 - 100 * NAV_GOAL_INNER_Q8 / 256, 0, NAV_GOAL_SLOW_MM), 1);
	navfx_goal(&f, 3000, 0, 0);
	f.sonar.fault_mask = 1u << 0; /* the far-right sensor: not a front one */
	navfx_step(&f, 50);
	CHECK_EQ(f.out.state, NAV_DRIVING);
	CHECK(f.out.why & NAV_WHY_SLOW_FAULT);
	CHECK_EQ(f.out.v_mm_s, NAV_V_FAULT_MM_S);
	CHECK_EQ(f.out.blind_mask, 1u << 0);
}

/* The reflex looks at raw front ranges only: with the fuzzy path unable to see anything (no
 * collision point: R below any return) and the stopping distance out of play, a front return
 * under NAV_REFLEX_CM still stops forward motion. */
TEST(test_nav_reflex_is_independent_of_fuzzy_path)
{
	navfx_t f;
	navfx_init(&f);
	f.nav.params.search_radius_mm = 50;
	f.nav.params.stop_mm = 1;
	f.sonar.range_cm[2] = NAV_REFLEX_CM - 1;
	navfx_step(&f, 50);
	CHECK_EQ(f.out.has_p, 0);
	CHECK(!(f.out.why & NAV_WHY_STOP_DIST));
	CHECK_EQ(f.out.state, NAV_TURNING); /* held, turning: not boxed in */
	CHECK(f.out.why & NAV_WHY_REFLEX);
	CHECK_EQ(f.out.v_mm_s, 0);
	/* At the threshold: no reflex. */
	f.sonar.range_cm[2] = NAV_REFLEX_CM;
	navfx_step(&f, 50);
	CHECK(!(f.out.why & NAV_WHY_REFLEX));
	CHECK(f.out.v_mm_s > 0);
	/* Each front sensor triggers it; the side ones do not. */
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++) {
		navfx_clear(&f);
		f.sonar.range_cm[i] = 3;
		navfx_step(&f, 50);
		int front = (NAV_REFLEX_MASK >> i) & 1;
		CHECK_MSG(!!(f.out.why & NAV_WHY_REFLEX) == front, "sensor %d", i);
	}
	/* A faulty sensor's reading means nothing. */
	navfx_clear(&f);
	f.sonar.range_cm[1] = 3;
	f.sonar.fault_mask = 1u << 1;
	navfx_step(&f, 50);
	CHECK(!(f.out.why & NAV_WHY_REFLEX));
}

/* Forward motion held and nothing left to turn: the escape turn, away from the reflex's
 * return, kept until forward motion is free again. */
TEST(test_nav_reflex_escape_turn)
{
	navfx_t f;
	navfx_init(&f);
	f.nav.params.search_radius_mm = 50; /* keep P out of it: the command stays at 0° */
	f.sonar.range_cm[1] = 5;            /* front-right */
	navfx_step(&f, 50);
	CHECK_EQ(f.out.state, NAV_TURNING);
	CHECK(f.out.why & NAV_WHY_ESCAPE);
	CHECK_EQ(f.out.omega_cdeg_s, NAV_OMEGA_ESCAPE_CDEG_S);
	/* Turned 30° left: the controller now pulls right harder than the escape rate (a
	 * fresh decision would follow it); the escape under way holds. */
	f.pose.heading_cdeg = 3000;
	navfx_step(&f, 50);
	CHECK_EQ(f.out.omega_cdeg_s, NAV_OMEGA_ESCAPE_CDEG_S);
	CHECK_EQ(f.out.v_mm_s, 0);
	/* Front clear: the escape drive holds the heading found (30°) for NAV_ESCAPE_DRIVE_MS,
	 * then the controller takes over again. (Without the memory, which would keep the
	 * return seen at 5 cm in the path: tested apart.) */
	navfx_clear(&f);
	nav_forget(&f.nav);
	navfx_step(&f, 50);
	CHECK(!(f.out.why & NAV_WHY_ESCAPE));
	CHECK(f.out.why & NAV_WHY_ESCAPE_DRIVE);
	CHECK_EQ(f.out.heading_cmd_cdeg, 3000);
	CHECK_EQ(f.out.omega_cdeg_s, 0);
	CHECK(f.out.v_mm_s > 0);
	navfx_step(&f, NAV_ESCAPE_DRIVE_MS);
	CHECK(!(f.out.why & NAV_WHY_ESCAPE_DRIVE));
	CHECK(f.out.omega_cdeg_s < 0);
	CHECK(f.out.v_mm_s > 0);
	/* Front-left soon after: away from the return in the swept path (right), whatever
	 * the last escape was: turning toward it keeps it in the path. */
	f.pose.heading_cdeg = 0;
	f.sonar.range_cm[3] = 5;
	navfx_step(&f, 50);
	CHECK_EQ(f.out.omega_cdeg_s, -NAV_OMEGA_ESCAPE_CDEG_S);
	/* Dead ahead soon after that one: no side to turn away from, so the same way as the
	 * last escape (right), so that repeated escapes go round an obstacle... */
	navfx_clear(&f);
	nav_forget(&f.nav);
	navfx_step(&f, 50);
	f.sonar.range_cm[2] = 5;
	navfx_step(&f, 50);
	CHECK_EQ(f.out.omega_cdeg_s, -NAV_OMEGA_ESCAPE_CDEG_S);
	/* ... and, once that is long ago, toward σ (L: nothing has set it yet). Meanwhile the
	 * robot drives on toward the goal: standing still for seconds would be a hit point,
	 * and the supervisor's boundary following would choose the way (tested apart). */
	navfx_clear(&f);
	nav_forget(&f.nav);
	navfx_step(&f, 50);
	f.pose.x_mm += 300;
	navfx_step(&f, NAV_ESCAPE_MEMORY_MS);
	f.sonar.range_cm[2] = 5;
	navfx_step(&f, 50);
	CHECK_EQ(f.out.omega_cdeg_s, NAV_OMEGA_ESCAPE_CDEG_S);
	/* A controller already turning hard sets the way and keeps its own rate. */
	navfx_clear(&f);
	nav_forget(&f.nav);
	navfx_step(&f, 50);
	navfx_step(&f, NAV_ESCAPE_MEMORY_MS);
	navfx_goal(&f, -3000, -100, 0); /* behind, a little right: turn right at full rate */
	f.sonar.range_cm[2] = 5;        /* dead ahead: σ's rule alone would turn left */
	navfx_step(&f, 50);
	CHECK(f.out.why & NAV_WHY_ESCAPE);
	CHECK_EQ(f.out.omega_cdeg_s, -NAV_OMEGA_MAX_CDEG_S);
	/* Latched: turned to 100°, the controller now wants left, the escape keeps right. */
	f.pose.heading_cdeg = 10000;
	navfx_step(&f, 50);
	CHECK_EQ(f.out.omega_cdeg_s, -NAV_OMEGA_ESCAPE_CDEG_S);
}

TEST(test_nav_blind_front_stops)
{
	/* Default (nav_config.h): blind when two of the front sensors 1, 2 and 3 are faulty. */
	static const struct {
		uint8_t faults;
		int fault_state;
	} cases[] = {
		{ 0x0E, 1 }, /* the three front ones */
		{ 0x0E | 1u << 0, 1 },
		{ 1u << 2, 0 },               /* the centre alone: slow, not blind */
		{ (1u << 1) | (1u << 3), 1 }, /* both neighbours */
		{ (1u << 1) | (1u << 2), 1 },
		{ (1u << 2) | (1u << 3) | (1u << 4), 1 },
		{ 1u << 1, 0 },
		{ (1u << 3) | (1u << 0), 0 }, /* one front, one side */
		{ (1u << 0) | (1u << 4), 0 }, /* the side ones */
		{ 0x1F, 1 },                  /* everything */
	};
	for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
		navfx_t f;
		navfx_init(&f);
		f.sonar.fault_mask = cases[c].faults;
		navfx_step(&f, 50);
		if (cases[c].fault_state) {
			CHECK_MSG(f.out.state == NAV_FAULT, "faults %02x: state %d", cases[c].faults,
			          f.out.state);
			CHECK(f.out.why & NAV_WHY_FRONT_BLIND);
			CHECK_EQ(f.out.v_mm_s, 0);
			CHECK_EQ(f.out.omega_cdeg_s, 0);
		} else {
			CHECK_MSG(f.out.state == NAV_DRIVING, "faults %02x: state %d", cases[c].faults,
			          f.out.state);
			CHECK(f.out.why & NAV_WHY_SLOW_FAULT);
			CHECK(f.out.v_mm_s > 0 && f.out.v_mm_s <= NAV_V_FAULT_MM_S);
		}
		CHECK_EQ(!!(f.out.why & NAV_WHY_ALL_BLIND), cases[c].faults == 0x1F);
		/* The fault clears: driving again. */
		f.sonar.fault_mask = 0;
		navfx_step(&f, 50);
		CHECK_EQ(f.out.state, NAV_DRIVING);
	}
}

TEST(test_nav_stale_sensors_count_as_faulty)
{
	navfx_t f;
	navfx_init(&f);
	navfx_step(&f, 50);
	CHECK_EQ(f.out.state, NAV_DRIVING);
	/* The sonar driver stops updating the three front sensors. */
	f.sonar.fresh_mask = 0x1F & ~0x0E;
	navfx_step(&f, NAV_STALE_MS);
	CHECK_EQ(f.out.state, NAV_DRIVING);
	CHECK(!(f.out.why & NAV_WHY_STALE));
	navfx_step(&f, 1);
	CHECK_EQ(f.out.state, NAV_FAULT);
	CHECK(f.out.why & NAV_WHY_STALE);
	CHECK_EQ(f.out.blind_mask, 0x0E);
	f.sonar.fresh_mask = 0x1F;
	navfx_step(&f, 50);
	CHECK_EQ(f.out.state, NAV_DRIVING);
	/* A sensor never heard from is stale from the start. */
	navfx_t g;
	navfx_init(&g);
	g.sonar.fresh_mask = 0;
	navfx_step(&g, 1);
	CHECK_EQ(g.out.state, NAV_FAULT);
	CHECK_EQ(g.out.blind_mask, 0x1F);
	/* Time wraps: fresh at 2^32 - 512 ms, still fresh 100 ms later (fresh + stale_ms has
	 * wrapped by then) and just after the clock wraps; stale once stale_ms have passed
	 * (every sensor stale: blind). */
	navfx_init(&g);
	g.now_ms = 0xFFFFFE00u;
	navfx_step(&g, 0);
	g.sonar.fresh_mask = 0;
	navfx_step(&g, 100);
	CHECK_EQ(g.out.state, NAV_DRIVING);
	navfx_step(&g, 450);
	CHECK(g.now_ms < 0x100u);
	CHECK_EQ(g.out.state, NAV_DRIVING);
	navfx_step(&g, 51);
	CHECK_EQ(g.out.state, NAV_FAULT);
	/* Ages are kept in 16 bits: a sensor silent for longer than 65.5 s (steps every 50 ms)
	 * stays stale, never fresh again when its age wraps; fresh again, it counts at once. */
	navfx_init(&g);
	navfx_step(&g, 50);
	g.sonar.fresh_mask = 0x1F & ~0x04;
	int wrong = 0;
	for (int k = 0; k < 1500; k++) { /* 75 s */
		navfx_step(&g, 50);
		uint8_t want = (k >= 12) ? 0x04 : 0; /* stale once 600 ms have passed */
		if ((g.out.blind_mask & 0x04) != want)
			wrong++;
	}
	CHECK_EQ(wrong, 0);
	g.sonar.fresh_mask = 0x1F;
	navfx_step(&g, 50);
	CHECK_EQ(g.out.blind_mask, 0);
}

/* The goal is reached at its centre (within a quarter of the tolerance), or inside the
 * tolerance once the distance grows again (passing by), not at the tolerance's edge. */
TEST(test_nav_goal_reached_stops_and_latches)
{
	navfx_t f;
	navfx_init(&f);
	navfx_goal(&f, 3000, 0, 100);
	f.pose.x_mm = 2899;
	navfx_step(&f, 50);
	CHECK_EQ(f.out.state, NAV_DRIVING);
	f.pose.x_mm = 2901; /* inside the tolerance: drives on to the centre */
	navfx_step(&f, 50);
	CHECK_EQ(f.out.state, NAV_DRIVING);
	CHECK(f.out.v_mm_s > 0);
	f.pose.x_mm = 2974; /* 26 mm: still on */
	navfx_step(&f, 50);
	CHECK_EQ(f.out.state, NAV_DRIVING);
	f.pose.x_mm = 2975; /* 25 mm: a quarter of the tolerance */
	navfx_step(&f, 50);
	CHECK_EQ(f.out.state, NAV_REACHED);
	CHECK(f.out.why & NAV_WHY_REACHED);
	CHECK_EQ(f.out.v_mm_s, 0);
	CHECK_EQ(f.out.omega_cdeg_s, 0);
	CHECK(!nav_running(&f.nav));
	/* Pushed away: still reached, no restart on its own. */
	f.pose.x_mm = 2000;
	navfx_step(&f, 50);
	CHECK_EQ(f.out.state, NAV_REACHED);
	CHECK_EQ(f.out.v_mm_s, 0);
	/* go restarts it. */
	nav_go(&f.nav);
	navfx_step(&f, 50);
	CHECK_EQ(f.out.state, NAV_DRIVING);
	/* Passing the goal by inside the tolerance: reached once the distance has grown by
	 * NAV_GOAL_PASS_MM from the nearest. */
	f.pose.x_mm = 2950;
	f.pose.y_mm = 60; /* 78 mm */
	navfx_step(&f, 50);
	CHECK_EQ(f.out.state, NAV_DRIVING);
	f.pose.x_mm = 3000; /* 60 mm, the nearest (the goal now beside) */
	navfx_step(&f, 50);
	CHECK(f.out.state != NAV_REACHED && nav_running(&f.nav));
	f.pose.x_mm = 3030; /* 67 mm: not yet 10 more */
	navfx_step(&f, 50);
	CHECK(f.out.state != NAV_REACHED && nav_running(&f.nav));
	f.pose.x_mm = 3040; /* 72 mm */
	navfx_step(&f, 50);
	CHECK_EQ(f.out.state, NAV_REACHED);
	/* A new goal after reaching one: idle until go. */
	nav_set_goal(&f.nav, 0, 0, 0);
	navfx_step(&f, 50);
	CHECK_EQ(f.out.state, NAV_IDLE);
	/* Tolerance 0 means the default, NAV_GOAL_TOL_MM. */
	f.pose.x_mm = 2950;
	f.pose.y_mm = 0;
	navfx_goal(&f, 2950 + NAV_GOAL_TOL_MM + 5, 0, 0);
	navfx_step(&f, 50);
	CHECK_EQ(f.out.state, NAV_DRIVING);
	f.pose.x_mm = 2950 + NAV_GOAL_TOL_MM + 5 - NAV_GOAL_TOL_MM * NAV_GOAL_INNER_Q8 / 256;
	navfx_step(&f, 50);
	CHECK_EQ(f.out.state, NAV_REACHED);
}

/* Invariants over random scenes and states. */
TEST(test_nav_safety_invariants_on_random_scenes)
{
	navfx_t f;
	navfx_init(&f);
	srand(4242);
	int blocked = 0, faults = 0, moving = 0;
	for (int i = 0; i < 20000; i++) {
		navfx_clear(&f);
		f.pose.x_mm = rand() % 2001 - 1000;
		f.pose.y_mm = rand() % 2001 - 1000;
		f.pose.heading_cdeg = (int16_t)(rand() % 36000 - 17999);
		if (i % 50 == 0)
			navfx_goal(&f, rand() % 6001 - 3000, rand() % 6001 - 3000, 0);
		for (int k = 0; k < ROBOT_SONAR_COUNT; k++)
			f.sonar.range_cm[k] = (rand() % 3) ? (uint16_t)(rand() % 150) : NAV_RANGE_NONE;
		f.sonar.fault_mask = (rand() % 5 == 0) ? (uint8_t)(rand() & 0x1F) : 0;
		navfx_step(&f, 50);
		const nav_output_t *o = &f.out;
		CHECK(o->v_mm_s >= 0 && o->v_mm_s <= NAV_V_MAX_MM_S);
		CHECK(o->omega_cdeg_s >= -NAV_OMEGA_MAX_CDEG_S && o->omega_cdeg_s <= NAV_OMEGA_MAX_CDEG_S);
		CHECK(o->heading_cmd_cdeg > -18000 && o->heading_cmd_cdeg <= 18000);
		if (o->state == NAV_REACHED || o->state == NAV_BLOCKED) {
			nav_go(&f.nav);
			continue;
		}
		uint8_t bad = f.sonar.fault_mask;
		int reflex = 0;
		for (int k = 0; k < ROBOT_SONAR_COUNT; k++)
			if (((NAV_REFLEX_MASK & ~bad) >> k) & 1 && f.sonar.range_cm[k] < NAV_REFLEX_CM)
				reflex = 1;
		int front_working = __builtin_popcount(NAV_FRONT_ANY_MASK & ~bad);
		int blind = (bad & NAV_FRONT_NEED_MASK) ||
		            (NAV_FRONT_ANY_MASK && front_working < NAV_FRONT_ANY_MIN);
		if (blind) {
			faults++;
			CHECK_MSG(o->state == NAV_FAULT && o->v_mm_s == 0 && o->omega_cdeg_s == 0,
			          "scene %d: blind but state %d v %d", i, o->state, o->v_mm_s);
			continue;
		}
		if (reflex) {
			blocked++;
			CHECK_MSG(o->v_mm_s == 0 && o->state == NAV_TURNING, "scene %d: reflex but v %d", i,
			          o->v_mm_s);
		}
		if (o->path_mm < NAV_STOP_MM)
			CHECK_MSG(o->v_mm_s == 0, "scene %d: path %u but v %d", i, o->path_mm, o->v_mm_s);
		if (bad)
			CHECK(o->v_mm_s <= NAV_V_FAULT_MM_S);
		/* Moving forward: nothing in the swept path within the stopping distance, and the
		 * fuzzy path's command does not aim the body at P (the escape drive's heading is
		 * the escape turn's, kept safe by the swept path alone). */
		if (o->v_mm_s > 0) {
			moving++;
			CHECK(o->path_mm >= NAV_STOP_MM);
			if (o->has_p && !(o->why & NAV_WHY_ESCAPE_DRIVE)) {
				double rel = (o->heading_cmd_cdeg / 100.0) -
				             (atan2(f.nav.goal_y_mm - f.pose.y_mm, f.nav.goal_x_mm - f.pose.x_mm) *
				                      180 / M_PI +
				              o->alpha_cdeg / 100.0);
				double lateral = o->d_mm * fabs(sin(rel * M_PI / 180));
				CHECK_MSG(lateral >= ROBOT_BODY_RADIUS_MM + NAV_PATH_MARGIN_MM - 2 ||
				                  cos(rel * M_PI / 180) < 0,
				          "scene %d: command passes P at %.0f mm", i, lateral);
			}
		}
	}
	printf("  %d blind, %d reflex, %d moving\n", faults, blocked, moving);
	CHECK(faults > 500 && blocked > 1000 && moving > 1000);
}

/* A faulty cone with a narrow beam's return in it (nav_sonar_t.partial_mask, the infrared
 * ranger of fusion.h): the return is an obstacle (P, the swept path, the reflex), while the
 * cone stays faulty for the speed cap and the blind rules. */
TEST(test_nav_partial_cone_return_is_an_obstacle)
{
	navfx_t f;
	navfx_init(&f);
	f.sonar.fault_mask = 1u << 2; /* the centre sonar is stuck */
	f.sonar.range_cm[2] = 30;     /* an infrared return dead ahead */
	navfx_step(&f, 50);
	CHECK(f.out.blind_mask & (1u << 2));
	CHECK(!f.out.has_p); /* ignored: the cone is faulty */
	CHECK_EQ(f.out.path_mm, NAV_PATH_CLEAR);
	f.sonar.partial_mask = 1u << 2;
	navfx_step(&f, 50);
	CHECK(f.out.blind_mask & (1u << 2)); /* still faulty ... */
	CHECK(f.out.why & NAV_WHY_SLOW_FAULT);
	CHECK(f.out.has_p); /* ... but the return is an obstacle */
	CHECK_EQ(f.out.p_sensor, 2);
	CHECK(f.out.path_mm < 450);
	CHECK(f.out.v_mm_s <= NAV_V_FAULT_MM_S);
	/* Nearer than the reflex distance: held, an escape turn in place (the reflex is a turn,
	 * state turn; blocked is for a hold that turning cannot resolve). */
	f.sonar.range_cm[2] = 5;
	navfx_step(&f, 50);
	CHECK_EQ(f.out.state, NAV_TURNING);
	CHECK(f.out.why & NAV_WHY_REFLEX);
	CHECK_EQ(f.out.v_mm_s, 0);
	/* The front is blind when all three front cones are faulty, partial or not. */
	f.sonar.fault_mask = 0x0E;
	f.sonar.partial_mask = 0x0E;
	f.sonar.range_cm[1] = f.sonar.range_cm[3] = 40;
	navfx_step(&f, 50);
	CHECK_EQ(f.out.state, NAV_FAULT);
}
