/* Host tests of moving obstacles (sim/world/world_mover.c, the `mover` line of world.c). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "testlib.h"
#include "world_text.h"
#include "world/path.h"
#include "world/world.h"
#include "world/world_mover.h"
#include "world/world_query.h"

static world_t w;
static char err[WORLD_ERR_MAX];

static int parse(const char *text)
{
	return world_text_parse(&w, text, err, sizeof err);
}

TEST(test_world_mover_parse_accepts_all_forms)
{
	const char *text = "start 0 0 0\n"
					   "goal 300 0\n"
					   "mover 10 60 150 -100 150 100   # a person crossing\n"
					   "circle 50 50 5\n"
					   "mover 12.5 .5 0 200 100 200 100 300 -50 250 rough dark\n"
					   "mover\t8\t1e2\t-10\t-200\t-10\t-300\tglass\r\n";
	CHECK_MSG(parse(text) == 0, "%s", err);
	CHECK_EQ(w.n_obstacles, 1);
	CHECK_EQ(w.n_movers, 3);
	const world_mover_t *m = &w.movers[0];
	CHECK_EQ(m->line, 3);
	CHECK_NEAR(m->r, 10, 0);
	CHECK_NEAR(m->speed, 60, 0);
	CHECK_EQ(m->n, 2);
	CHECK_NEAR(m->p[0].x, 150, 0);
	CHECK_NEAR(m->p[0].y, -100, 0);
	CHECK_NEAR(m->p[1].y, 100, 0);
	CHECK_EQ(m->surface, 0);
	CHECK_NEAR(world_mover_length(m), 200, 1e-12);
	CHECK_NEAR(m->bb[0], 140, 0);
	CHECK_NEAR(m->bb[1], -110, 0);
	CHECK_NEAR(m->bb[2], 160, 0);
	CHECK_NEAR(m->bb[3], 110, 0);
	m = &w.movers[1];
	CHECK_EQ(m->line, 5);
	CHECK_NEAR(m->speed, 0.5, 0);
	CHECK_EQ(m->n, 4);
	CHECK_EQ(m->surface, WORLD_SURF_ROUGH | WORLD_SURF_DARK);
	CHECK_NEAR(world_mover_length(m), 100 + 100 + hypot(150, 50), 1e-9);
	m = &w.movers[2];
	CHECK_NEAR(m->speed, 100, 0);
	CHECK_EQ(m->surface, WORLD_SURF_GLASS);
}

TEST(test_world_mover_longest_track_and_line)
{
	char text[WORLD_MAX_LINE * 2];
	int o = snprintf(text, sizeof text, "start 0 0 0\ngoal 500 0\nmover 5 20");
	for (int k = 0; k < WORLD_MOVER_MAX_POINTS; k++)
		o += snprintf(text + o, sizeof text - (size_t)o, " %d %d", 100 + k, 100 + (k % 2));
	snprintf(text + o, sizeof text - (size_t)o, " rough\n");
	CHECK_MSG(parse(text) == 0, "%s", err);
	CHECK_EQ(w.n_movers, 1);
	CHECK_EQ(w.movers[0].n, WORLD_MOVER_MAX_POINTS);
	/* One point more is refused. */
	o = snprintf(text, sizeof text, "start 0 0 0\ngoal 500 0\nmover 5 20");
	for (int k = 0; k <= WORLD_MOVER_MAX_POINTS; k++)
		o += snprintf(text + o, sizeof text - (size_t)o, " %d %d", 100 + k, 100 + (k % 2));
	snprintf(text + o, sizeof text - (size_t)o, "\n");
	CHECK(parse(text) != 0);
	CHECK_MSG(strstr(err, "t.world:3: mover: more than 32 points") != NULL, "%s", err);
}

static const struct {
	const char *line;
	const char *want;
} bad[] = {
	{ "mover", "t.world:3: mover: missing field R (usage: mover R SPEED X0 Y0 X1 Y1" },
	{ "mover 10", "t.world:3: mover: missing field SPEED" },
	{ "mover 10 50 0 100", "t.world:3: mover: missing field X1" },
	{ "mover 10 50 0 100 40", "t.world:3: mover: missing field Y1" },
	{ "mover 10 50 0 100 40 100 7", "t.world:3: mover: X2 '7' has no Y2" },
	{ "mover 10 50 0 100 rough", "t.world:3: mover: X1 'rough' is not a number" },
	{ "mover 0 50 0 100 40 100", "t.world:3: mover: R must be > 0" },
	{ "mover -3 50 0 100 40 100", "t.world:3: mover: R -3 is negative" },
	{ "mover 10 0 0 100 40 100", "t.world:3: mover: SPEED must be > 0 (cm/s)" },
	{ "mover 10 -5 0 100 40 100", "t.world:3: mover: SPEED must be > 0" },
	{ "mover 10 1001 0 100 40 100", "t.world:3: mover: SPEED 1001 is above 1000 cm/s" },
	{ "mover 10 nan 0 100 40 100", "t.world:3: mover: SPEED 'nan' is not a finite number" },
	{ "mover 10 50 0 100 40 1e9", "t.world:3: mover: Y1 1e+09 is beyond the world's limit" },
	{ "mover 10 50 0 100 x 100", "t.world:3: mover: X1 'x' is not a number" },
	{ "mover 10 50 0 100 0 100", "t.world:3: mover: X1 Y1 (0, 100) repeats the point before it" },
	{ "mover 10 50 0 100 40 100 40 100", "t.world:3: mover: X2 Y2 (40, 100) repeats the point" },
	{ "mover 10 50 0 100 40 100 shiny", "t.world:3: mover: unknown surface word 'shiny'" },
	{ "mover 10 50 0 100 40 100 rough smooth", "t.world:3: mover: 'smooth' after 'rough'" },
	{ "mover 10 50 0 100 40 100 rough 5", "t.world:3: mover: unknown surface word '5'" },
	/* The robot stands at the start at t = 0: a mover there is refused, with the depth. */
	{ "mover 10 50 15 0 15 100",
	  "t.world:1: start (0, 0): the robot's body (radius 10 cm) would overlap "
	  "the mover of line 3 at t = 0 by 5.00 cm" },
	{ "movers 10 50 0 100 40 100",
	  "t.world:3: unknown keyword 'movers' (expected start, goal, circle, box, "
	  "wall, map or mover)" },
};

TEST(test_world_mover_parse_refusals_name_file_and_line)
{
	for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
		char text[512];
		snprintf(text, sizeof text, "start 0 0 0\ngoal 300 0\n%s\n", bad[i].line);
		CHECK_MSG(parse(text) != 0, "accepted: %s", bad[i].line);
		CHECK_MSG(strstr(err, bad[i].want) != NULL, "%s\n  gave: %s\n  want: %s", bad[i].line, err,
		          bad[i].want);
	}
}

TEST(test_world_mover_start_checked_at_t0_goal_not)
{
	/* Its track crosses the start and ends on the goal: only where it is at t = 0 counts. */
	CHECK_MSG(parse("start 0 0 0\ngoal 300 0\nmover 10 50 0 100 0 -100 300 0\n") == 0, "%s", err);
	CHECK_EQ(w.n_movers, 1);
}

TEST(test_world_mover_write_reads_back_the_same)
{
	const char *text = "start 1 2 3\ngoal 300 0 12\nbox 100 -10 120 10\n"
					   "mover 10.25 66.6 150 -100 150 100.125 rough\n"
					   "mover 0.3 999.999 -1 -20 -3 -40 -5 -60.0001 dark\n";
	CHECK_MSG(parse(text) == 0, "%s", err);
	char *out = world_text_write(&w, "round trip");
	CHECK(out != NULL);
	if (!out)
		return;
	static world_t back;
	CHECK_MSG(world_text_parse(&back, out, err, sizeof err) == 0, "%s\n%s", err, out);
	CHECK_EQ(back.n_movers, w.n_movers);
	for (int i = 0; i < w.n_movers && i < back.n_movers; i++) {
		const world_mover_t *a = &w.movers[i], *b = &back.movers[i];
		CHECK(a->r == b->r && a->speed == b->speed && a->n == b->n && a->surface == b->surface);
		for (int k = 0; k < a->n && k < b->n; k++)
			CHECK(a->p[k].x == b->p[k].x && a->p[k].y == b->p[k].y);
	}
	CHECK_MSG(strstr(out, "mover 10.25 66.6 150 -100 150 100.125 rough\n") != NULL, "%s", out);
	free(out);
	world_free(&back);
}

TEST(test_world_mover_motion_back_and_forth)
{
	/* An L: 300 cm along +x, then 100 cm along +y, at 50 cm/s: out in 8 s, back in 8 s. */
	CHECK_MSG(parse("start 0 0 0\ngoal 500 500\nmover 5 50 0 100 300 100 300 200\n") == 0, "%s",
	          err);
	const world_mover_t *m = &w.movers[0];
	static const struct {
		double t, x, y, vx, vy;
	} at[] = {
		{ -1.0, 0, 100, 0, 0 }, /* waits at the first point before t = 0 */
		{ 0.0, 0, 100, 50, 0 },
		{ 2.0, 100, 100, 50, 0 },
		{ 6.0, 300, 100, 0, 50 }, /* the corner: leaves it along the next segment */
		{ 7.0, 300, 150, 0, 50 },
		{ 8.0, 300, 200, 0, -50 }, /* the end: turns round at once */
		{ 9.0, 300, 150, 0, -50 },
		{ 10.0, 300, 100, -50, 0 }, /* the corner on the way back */
		{ 15.0, 50, 100, -50, 0 },
		{ 16.0, 0, 100, 50, 0 },               /* back at the start: the next round */
		{ 16.0 * 225 + 3.0, 150, 100, 50, 0 }, /* an hour on, the same rounds */
	};
	for (size_t i = 0; i < sizeof at / sizeof at[0]; i++) {
		geom_vec_t p = world_mover_position(m, at[i].t), v = world_mover_velocity(m, at[i].t);
		CHECK_MSG(fabs(p.x - at[i].x) < 1e-9 && fabs(p.y - at[i].y) < 1e-9,
		          "t=%g: (%g, %g), want (%g, %g)", at[i].t, p.x, p.y, at[i].x, at[i].y);
		CHECK_MSG(fabs(v.x - at[i].vx) < 1e-9 && fabs(v.y - at[i].vy) < 1e-9,
		          "t=%g: v (%g, %g), want (%g, %g)", at[i].t, v.x, v.y, at[i].vx, at[i].vy);
	}
	/* Always on the track, never faster than its speed. */
	geom_vec_t prev = world_mover_position(m, 0.0);
	for (double t = 0.001; t < 40.0; t += 0.001) {
		geom_vec_t p = world_mover_position(m, t);
		CHECK(geom_dist(p, prev) <= 50.0 * 0.001 + 1e-9);
		CHECK((fabs(p.y - 100.0) < 1e-9 && p.x >= -1e-9 && p.x <= 300.0 + 1e-9) ||
		      (fabs(p.x - 300.0) < 1e-9 && p.y >= 100.0 - 1e-9 && p.y <= 200.0 + 1e-9));
		prev = p;
	}
	world_obstacle_t disc;
	world_mover_disc(m, 7.0, &disc);
	CHECK_EQ(disc.kind, WORLD_CIRCLE);
	CHECK_NEAR(disc.cx, 300, 1e-9);
	CHECK_NEAR(disc.cy, 150, 1e-9);
	CHECK_NEAR(disc.r, 5, 0);
	CHECK_NEAR(disc.bb[3], 155, 1e-9);
	CHECK_EQ(disc.line, 3);
}

TEST(test_world_mover_queries_at_a_time)
{
	/* A disc of radius 10 crossing x = 100 from y = -100 to y = 100 at 100 cm/s: on the
	 * robot's line (y = 0) at t = 1 s. */
	CHECK_MSG(parse("start 0 0 0\ngoal 300 0\nmover 10 100 100 -100 100 100\n") == 0, "%s", err);
	/* The static queries never see it. */
	CHECK(isinf(world_clearance(&w, 100, 0, 10, NULL)));
	double range;
	CHECK_EQ(world_sonar_range(&w, 10, 0, 0, 15, 400, &range, NULL), 0);
	int who = -2;
	CHECK_NEAR(world_movers_clearance(&w, 1.0, 100, 0, 10, &who), -20, 1e-9);
	CHECK_EQ(who, 0);
	CHECK_NEAR(world_movers_clearance(&w, 0.0, 100, 0, 10, &who), 80, 1e-9);
	CHECK_NEAR(world_clearance_at(&w, 1.0, 70, 0, 10, &who), 10, 1e-9);
	CHECK_EQ(who, 0);
	/* The centre sonar of a robot at the origin heading +x: the disc's near rim at t = 1. */
	geom_vec_t hit;
	CHECK_EQ(world_sonar_range_at(&w, 1.0, 10, 0, 0, 15, 400, &range, &hit), 1);
	CHECK_NEAR(range, 80, 1e-9);
	CHECK_NEAR(hit.x, 90, 1e-9);
	CHECK_NEAR(hit.y, 0, 1e-9);
	/* At t = 0 it is at (100, -100): 45 deg off the axis, outside the 15 deg cone. */
	CHECK_EQ(world_sonar_range_at(&w, 0.0, 10, 0, 0, 15, 400, &range, NULL), 0);
	double r5[ROBOT_SONAR_COUNT];
	world_sonar_ranges_at(&w, 1.0, 0, 0, 0, r5, NULL);
	CHECK_NEAR(r5[2], 80, 1e-9);
	CHECK(isnan(r5[0]) && isnan(r5[4]));
	world_sonar_ranges(&w, 0, 0, 0, r5, NULL);
	CHECK(isnan(r5[2]));
	/* With a box nearer than the mover, the box; with the box farther, the mover. */
	CHECK_MSG(parse("start 0 0 0\ngoal 300 0\n"
	                "box 50 -5 60 5\nmover 10 100 100 -100 100 100\n") == 0,
	          "%s", err);
	CHECK_EQ(world_sonar_range_at(&w, 1.0, 10, 0, 0, 15, 400, &range, NULL), 1);
	CHECK_NEAR(range, 40, 1e-9);
	CHECK_NEAR(world_clearance_at(&w, 1.0, 30, 0, 10, &who), 10, 1e-9);
	CHECK_EQ(who, -1);
	CHECK_MSG(parse("start 0 0 0\ngoal 300 0\n"
	                "box 200 -5 210 5\nmover 10 100 100 -100 100 100\n") == 0,
	          "%s", err);
	CHECK_EQ(world_sonar_range_at(&w, 1.0, 10, 0, 0, 15, 400, &range, NULL), 1);
	CHECK_NEAR(range, 80, 1e-9);
}

TEST(test_world_mover_shortest_path_ignores_movers)
{
	path_result_t a, b;
	CHECK_MSG(parse("start 0 0 0\ngoal 300 0\ncircle 150 0 20\n") == 0, "%s", err);
	CHECK_EQ(path_shortest(&w, &a), PATH_OK);
	/* A mover parked across the way, slowly: the yardstick stays the static world's. */
	CHECK_MSG(parse("start 0 0 0\ngoal 300 0\ncircle 150 0 20\nmover 40 0.1 75 0 75 10\n") == 0,
	          "%s", err);
	CHECK_EQ(path_shortest(&w, &b), PATH_OK);
	CHECK_NEAR(a.length_cm, b.length_cm, 0);
	path_free(&a);
	path_free(&b);
}

TEST(test_world_mover_copy_is_independent)
{
	CHECK_MSG(parse("start 0 0 0\ngoal 300 0\n"
	                "mover 10 100 100 -100 100 100\nmover 5 10 0 50 10 50\n") == 0,
	          "%s", err);
	static world_t c;
	CHECK_EQ(world_copy(&c, &w), 0);
	CHECK_EQ(c.n_movers, 2);
	CHECK(c.movers != w.movers);
	CHECK_NEAR(c.movers[1].r, 5, 0);
	world_free(&w);
	CHECK_EQ(c.n_movers, 2);
	CHECK_NEAR(world_mover_position(&c.movers[0], 1.0).y, 0, 1e-9);
	world_free(&c);
	CHECK_EQ(c.n_movers, 0);
	CHECK(c.movers == NULL);
}

TEST(test_world_mover_add_refuses_what_the_parser_refuses)
{
	world_init(&w, "p");
	geom_vec_t pts[WORLD_MOVER_MAX_POINTS + 1] = { { 0, 0 }, { 10, 0 }, { 10, 0 } };
	CHECK_EQ(world_add_mover(&w, 5, 10, pts, 2), 0);
	CHECK_EQ(world_add_mover(&w, 5, 10, pts, 3), -1); /* repeated point */
	CHECK_EQ(world_add_mover(&w, 5, 10, pts, 1), -1); /* one point */
	CHECK_EQ(world_add_mover(&w, 0, 10, pts, 2), -1);
	CHECK_EQ(world_add_mover(&w, 5, 0, pts, 2), -1);
	CHECK_EQ(world_add_mover(&w, 5, NAN, pts, 2), -1);
	CHECK_EQ(world_add_mover(&w, 5, WORLD_MOVER_SPEED_LIMIT_CM_S * 2, pts, 2), -1);
	for (int k = 0; k <= WORLD_MOVER_MAX_POINTS; k++)
		pts[k] = geom_v(k, k % 2);
	CHECK_EQ(world_add_mover(&w, 5, 10, pts, WORLD_MOVER_MAX_POINTS + 1), -1);
	pts[1].x = INFINITY;
	CHECK_EQ(world_add_mover(&w, 5, 10, pts, 2), -1);
	CHECK_EQ(w.n_movers, 1);
	for (int k = 1; k < WORLD_MAX_MOVERS; k++)
		CHECK_EQ(world_add_mover(&w, 1, 1, (const geom_vec_t[]){ { 0, 0 }, { 1, 1 } }, 2), k);
	CHECK_EQ(world_add_mover(&w, 1, 1, (const geom_vec_t[]){ { 0, 0 }, { 1, 1 } }, 2), -1);
	CHECK_EQ(w.n_movers, WORLD_MAX_MOVERS);
	world_free(&w);
}

TEST(test_world_mover_closing_speed)
{
	/* Moving at 20 cm/s along +x: toward a point ahead at full speed, a point at 60 deg at
	 * half, one beside not at all, one behind away. */
	CHECK_NEAR(world_closing_speed(0, 0, 20, 0, geom_v(50, 0)), 20, 1e-12);
	CHECK_NEAR(world_closing_speed(0, 0, 20, 0, geom_v(1, sqrt(3.0))), 10, 1e-12);
	CHECK_NEAR(world_closing_speed(0, 0, 20, 0, geom_v(0, 30)), 0, 1e-12);
	CHECK_NEAR(world_closing_speed(0, 0, 20, 0, geom_v(-5, 0)), -20, 1e-12);
	CHECK_NEAR(world_closing_speed(3, 4, 20, 0, geom_v(3, 4)), 0, 0);
}
