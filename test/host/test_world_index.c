/* Host tests of the spatial index (sim/world/world_index.c) and of the queries that use it
 * (sim/world/world_query.c): every answer against a plain scan of all obstacles. */
#include <stdlib.h>
#include <string.h>

#include "testlib.h"
#include "world/world_gen.h"
#include "world/world_index.h"
#include "world/world_query.h"

static world_t w;

/* A world of n obstacles of every kind and scale: posts, boxes, short walls, a few walls
 * across the whole field, overlaps, and rows of equal centres. */
static void mixed_world(int n, uint64_t seed)
{
	world_free(&w);
	world_init(&w, "mixed");
	world_rng_t r;
	world_rng_seed(&r, seed);
	double side = 100.0 * sqrt((double)n);
	while (w.n_obstacles < n) {
		double x = world_rng_uniform(&r, 0, side), y = world_rng_uniform(&r, 0, side);
		int k = world_rng_int(&r, 0, 19);
		if (k < 7)
			world_add_circle(&w, x, y, world_rng_uniform(&r, 1, 30));
		else if (k < 13)
			world_add_box(&w, x, y, x + world_rng_uniform(&r, 1, 80),
			              y + world_rng_uniform(&r, 1, 80));
		else if (k < 18)
			world_add_wall(&w, x, y, x + world_rng_uniform(&r, -100, 100),
			               y + world_rng_uniform(&r, -100, 100), world_rng_uniform(&r, 1, 5));
		else if (k == 18)
			world_add_wall(&w, 0, y, side, world_rng_uniform(&r, 0, side), 3);
		else
			world_add_circle(&w, 50.0 * world_rng_int(&r, 0, 3), y, 5); /* equal x centres */
	}
}

typedef struct {
	int n;
	unsigned char *seen;
	int twice;
} collect_t;

static int collect(void *ctx, int i)
{
	collect_t *c = ctx;
	if (c->seen[i])
		c->twice++;
	c->seen[i] = 1;
	c->n++;
	return 0;
}

static world_region_t random_region(world_rng_t *r, double side, int kind)
{
	double x = world_rng_uniform(r, -100, side + 100), y = world_rng_uniform(r, -100, side + 100);
	switch (kind) {
	case 0:
		return world_region_box(x, y, x + world_rng_uniform(r, 0, 300),
		                        y - world_rng_uniform(r, 0, 300));
	case 1:
		return world_region_around(x, y, world_rng_uniform(r, 0, 400));
	case 2:
		return world_region_segment(
				geom_v(x, y), geom_v(world_rng_uniform(r, 0, side), world_rng_uniform(r, 0, side)),
				world_rng_uniform(r, 0, 20));
	case 3:
		return world_region_ray(geom_v(x, y), world_rng_uniform(r, -4, 4),
		                        world_rng_uniform(r, 0, 500), 0);
	default:
		return world_region_sector(geom_v(x, y), world_rng_uniform(r, -7, 7),
		                           world_rng_uniform(r, 0, 1.5), world_rng_uniform(r, 0, 400));
	}
}

/* world_near() visits exactly the obstacles whose boxes meet the region, each once. */
static void check_near_matches_scan(int queries, world_rng_t *r, double side)
{
	unsigned char *seen = calloc((size_t)w.n_obstacles + 1, 1);
	CHECK(seen != NULL);
	if (!seen)
		return;
	int wrong = 0;
	for (int q = 0; q < queries && wrong < 5; q++) {
		world_region_t rg = random_region(r, side, q % 5);
		memset(seen, 0, (size_t)w.n_obstacles);
		collect_t c = { 0, seen, 0 };
		CHECK_EQ(world_near(&w, &rg, collect, &c), 0);
		CHECK_EQ(c.twice, 0);
		for (int i = 0; i < w.n_obstacles; i++)
			if (seen[i] != world_region_meets(&rg, w.obs[i].bb)) {
				wrong++;
				testlib_fail(__FILE__, __LINE__, "query %d (kind %d): obstacle %d %s", q, q % 5, i,
				             seen[i] ? "visited but its box misses" : "missed");
				break;
			}
	}
	free(seen);
}

TEST(test_world_index_visits_exactly_the_boxes_that_meet)
{
	world_rng_t r;
	world_rng_seed(&r, 3);
	const int sizes[] = { 0, 1, 3, 4, 5, 17, 200, 3000 };
	for (size_t k = 0; k < sizeof sizes / sizeof sizes[0]; k++) {
		mixed_world(sizes[k], 100 + k);
		check_near_matches_scan(400, &r, 100.0 * sqrt((double)sizes[k]));
	}
}

TEST(test_world_index_follows_added_and_removed_obstacles)
{
	/* Obstacles added after the last build, removed from the end, and added again: the
	 * answers still match a scan at every step. */
	world_rng_t r;
	world_rng_seed(&r, 4);
	mixed_world(500, 9);
	for (int step = 0; step < 60; step++) {
		int k = world_rng_int(&r, 0, 2);
		if (k == 0 && w.n_obstacles > 0)
			w.n_obstacles -= world_rng_int(&r, 1, w.n_obstacles < 80 ? w.n_obstacles : 80);
		else
			for (int i = world_rng_int(&r, 1, 90); i > 0; i--)
				world_add_circle(&w, world_rng_uniform(&r, 0, 2200), world_rng_uniform(&r, 0, 2200),
				                 world_rng_uniform(&r, 1, 40));
		check_near_matches_scan(40, &r, 2200);
	}
	CHECK(w.index != NULL);
}

static int stop_at_seven(void *ctx, int i)
{
	(void)i;
	return ++*(int *)ctx == 7;
}

TEST(test_world_index_visits_all_and_stops_when_asked)
{
	mixed_world(1000, 5);
	world_region_t all = world_region_box(-1e9, -1e9, 1e9, 1e9);
	collect_t c = { 0, calloc((size_t)w.n_obstacles, 1), 0 };
	CHECK(c.seen != NULL);
	if (!c.seen)
		return;
	CHECK_EQ(world_near(&w, &all, collect, &c), 0);
	CHECK_EQ(c.n, w.n_obstacles);
	free(c.seen);
	int seen = 0;
	CHECK_EQ(world_near(&w, &all, stop_at_seven, &seen), 1);
	CHECK_EQ(seen, 7);
}

TEST(test_world_index_regions)
{
	/* A sector's box holds the apex, both edge ends and the arc's extreme points. */
	world_region_t s = world_region_sector(geom_v(10, 20), 0.0, 15 * GEOM_DEG, 100);
	CHECK_NEAR(s.box[0], 10, 1e-12);
	CHECK_NEAR(s.box[2], 110, 1e-12); /* the arc crosses +x */
	CHECK_NEAR(s.box[3], 20 + 100 * sin(15 * GEOM_DEG), 1e-9);
	CHECK_NEAR(s.box[1], 20 - 100 * sin(15 * GEOM_DEG), 1e-9);
	s = world_region_sector(geom_v(0, 0), 0.5 * GEOM_PI, 0.1, 50);
	CHECK_NEAR(s.box[3], 50, 1e-12);
	CHECK_NEAR(s.box[1], 0, 1e-12);
	/* Segments are tested against boxes themselves, not their bounding boxes. */
	world_region_t d = world_region_segment(geom_v(0, 0), geom_v(100, 100), 1);
	double off[4] = { 80, 0, 90, 10 }, on[4] = { 45, 45, 46, 46 }, near[4] = { 52, 40, 60, 50 };
	CHECK(!world_region_meets(&d, off));
	CHECK(world_region_meets(&d, on));
	CHECK(world_region_meets(&d, near)); /* within the growth of 1 cm: (51, 49) */
	double bb[4];
	world_free(&w);
	world_init(&w, "e");
	world_index_bounds(w.index, bb);
	CHECK(bb[0] == 0 && bb[2] == 0);
}

/* ---------------------------------------------------------------- the queries */

static double scan_clearance(double x, double y, double r, int *who)
{
	double best = INFINITY;
	*who = -1;
	for (int i = 0; i < w.n_obstacles; i++) {
		double d = world_obstacle_sdist(&w.obs[i], x, y);
		if (d < best) {
			best = d;
			*who = i;
		}
	}
	return best - r;
}

static int scan_sonar(double sx, double sy, double dir, double half, double max, double *range)
{
	geom_sector_t s = geom_sector(geom_v(sx, sy), dir * GEOM_DEG, half * GEOM_DEG);
	double best = INFINITY;
	for (int i = 0; i < w.n_obstacles; i++) {
		const world_obstacle_t *o = &w.obs[i];
		double d;
		int found = o->kind == WORLD_CIRCLE
		                    ? geom_sector_circle(&s, geom_v(o->cx, o->cy), o->r, &d, NULL)
		                    : geom_sector_poly(&s, o->v, o->n, &d, NULL);
		if (found && d < best)
			best = d;
	}
	*range = best;
	return best <= max;
}

static int scan_ray(double sx, double sy, double dir, double max, double *dist)
{
	geom_vec_t o = geom_v(sx, sy), u = geom_dir(dir * GEOM_DEG);
	double best = INFINITY;
	for (int i = 0; i < w.n_obstacles; i++) {
		const world_obstacle_t *ob = &w.obs[i];
		double t;
		int found = ob->kind == WORLD_CIRCLE
		                    ? geom_ray_circle(o, u, geom_v(ob->cx, ob->cy), ob->r, &t)
		                    : geom_ray_poly(o, u, ob->v, ob->n, &t);
		if (found && t < best)
			best = t;
	}
	*dist = best;
	return best <= max;
}

TEST(test_world_queries_equal_a_scan_of_every_obstacle)
{
	world_rng_t r;
	world_rng_seed(&r, 11);
	const int sizes[] = { 0, 1, 12, 300, 4000 };
	int bad = 0;
	for (size_t k = 0; k < sizeof sizes / sizeof sizes[0]; k++) {
		mixed_world(sizes[k], 40 + k);
		double side = 100.0 * sqrt((double)sizes[k]) + 1;
		int queries = sizes[k] > 1000 ? 300 : 2000;
		for (int q = 0; q < queries && bad < 8; q++) {
			/* Some points far outside the field: the reach must grow to find anything. */
			double span = q % 10 == 0 ? 20 * side : side;
			double x = world_rng_uniform(&r, -span, span), y = world_rng_uniform(&r, -span, span);
			int who, who2;
			double c = world_clearance(&w, x, y, 10, &who), c2 = scan_clearance(x, y, 10, &who2);
			if (!(c == c2 && who == who2)) {
				bad++;
				testlib_fail(__FILE__, __LINE__,
				             "clearance at (%g, %g): %.9g (obstacle %d), scan %.9g (%d)", x, y, c,
				             who, c2, who2);
			}
			double dir = world_rng_uniform(&r, -180, 180), half = world_rng_uniform(&r, 1, 40);
			double max = q % 7 == 0 ? INFINITY : world_rng_uniform(&r, 0, 500), a = NAN, b;
			int f = world_sonar_range(&w, x, y, dir, half, max, &a, NULL),
				f2 = scan_sonar(x, y, dir, half, max, &b);
			if (f != f2 || (f && a != b)) {
				bad++;
				testlib_fail(__FILE__, __LINE__,
				             "sonar at (%g, %g) dir %g half %g max %g: %d %.9g, scan %d %.9g", x, y,
				             dir, half, max, f, a, f2, b);
			}
			f = world_ray_hit(&w, x, y, dir, max, &a, NULL);
			f2 = scan_ray(x, y, dir, max, &b);
			if (f != f2 || (f && a != b)) {
				bad++;
				testlib_fail(__FILE__, __LINE__,
				             "ray at (%g, %g) dir %g max %g: %d %.9g, scan %d %.9g", x, y, dir, max,
				             f, a, f2, b);
			}
		}
	}
	world_free(&w);
}
