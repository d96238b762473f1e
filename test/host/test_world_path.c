/* Host tests of the shortest-path planner (sim/world/path.c) and of the shipped worlds
 * (the .world files in worlds/): closed-form lengths, no-path cases, a collision-free polyline, and
 * every world feasible. Run from the repository root (make test does). */
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "testlib.h"
#include "world/path.h"
#include "world/world_gen.h"
#include "world/world_query.h"

static world_t w;

static void world2(double sx, double sy, double gx, double gy)
{
	world_init(&w, "path");
	world_set_start(&w, sx, sy, 0);
	world_set_goal(&w, gx, gy, 10);
}

/* The returned polyline starts at the start, ends at the goal, keeps the body clear of
 * every obstacle (checked every 0.5 cm), and is no shorter than the reported length (arcs
 * are drawn circumscribed) nor longer by more than tan(2.5°)/2.5° - 1 = 0.064 %. */
static void check_polyline(const path_result_t *p, geom_vec_t from, geom_vec_t to, double body_r)
{
	CHECK(p->n_points >= 2);
	if (p->n_points < 2)
		return;
	CHECK_NEAR(p->points[0].x, from.x, 1e-9);
	CHECK_NEAR(p->points[0].y, from.y, 1e-9);
	CHECK_NEAR(p->points[p->n_points - 1].x, to.x, 1e-9);
	CHECK_NEAR(p->points[p->n_points - 1].y, to.y, 1e-9);
	double len = 0.0, worst = INFINITY;
	for (int i = 1; i < p->n_points; i++) {
		geom_vec_t a = p->points[i - 1], b = p->points[i];
		double l = geom_dist(a, b);
		len += l;
		int steps = (int)ceil(l / 0.5) + 1;
		for (int k = 0; k <= steps; k++) {
			geom_vec_t q = geom_add(a, geom_scale(geom_sub(b, a), (double)k / steps));
			worst = fmin(worst, world_clearance(&w, q.x, q.y, body_r, NULL));
		}
	}
	CHECK_MSG(worst >= -1e-6, "path enters an obstacle by %.6f cm", -worst);
	CHECK_MSG(len >= p->length_cm - 1e-9, "polyline %.9f shorter than the path %.9f", len,
	          p->length_cm);
	CHECK_MSG(len <= p->length_cm * (1 + 6.4e-4), "polyline %.6f, path %.6f", len, p->length_cm);
}

/* The big-world methods on the same world: the corridor method gives the exact answer, the
 * grid route a collision-free path no shorter, with a lower bound no longer. */
static void check_big_methods(path_status_t st, double exact)
{
	geom_vec_t from = geom_v(w.x, w.y), to = geom_v(w.goal_x, w.goal_y);
	path_options_t opt;
	path_default_options(&opt);
	opt.method = PATH_METHOD_CORRIDOR;
	path_result_t c, g;
	CHECK_EQ(path_plan(&w, from, to, w.body_r, &opt, &c), st);
	if (st == PATH_OK && c.status == PATH_OK) {
		CHECK_EQ(c.method, PATH_METHOD_CORRIDOR);
		CHECK_NEAR(c.length_cm, exact, 1e-6);
		CHECK_NEAR(c.lower_cm, c.length_cm, 0);
		check_polyline(&c, from, to, w.body_r);
	}
	path_free(&c);
	opt.method = PATH_METHOD_GRID;
	path_status_t sg = path_plan(&w, from, to, w.body_r, &opt, &g);
	/* A door the grid's cells cannot see through is planned exactly instead: still found. */
	CHECK_EQ(sg, st);
	if (st == PATH_OK && sg == PATH_OK) {
		CHECK(g.length_cm >= exact - 1e-6);
		CHECK(g.lower_cm <= exact + 1e-6);
		check_polyline(&g, from, to, w.body_r);
	}
	path_free(&g);
}

static double shortest(void)
{
	path_result_t p;
	path_status_t st = path_shortest(&w, &p);
	if (st == PATH_OK)
		check_polyline(&p, geom_v(w.x, w.y), geom_v(w.goal_x, w.goal_y), w.body_r);
	double l = p.length_cm;
	path_free(&p);
	if (st == PATH_OK || st == PATH_NONE)
		check_big_methods(st, l);
	return st == PATH_OK ? l : -(double)st;
}

TEST(test_world_path_open_field_is_the_straight_line)
{
	world2(0, 0, 300, 40);
	path_result_t p;
	CHECK_EQ(path_shortest(&w, &p), PATH_OK);
	CHECK_NEAR(p.length_cm, hypot(300, 40), 1e-9);
	CHECK_EQ(p.n_points, 2);
	path_free(&p);
	CHECK(p.points == NULL);
	/* Start at the goal: length 0. */
	world2(5, 5, 5, 5);
	CHECK_NEAR(shortest(), 0, 0);
	/* A circle off the line changes nothing. */
	world2(0, 0, 300, 0);
	world_add_circle(&w, 150, 50, 20); /* grown radius 30 < 50 */
	CHECK_NEAR(shortest(), 300, 1e-9);
}

/* Around one grown circle (radius rho) midway between two points 2D apart:
 * two tangents of sqrt(D² - rho²) and an arc of rho (π - 2 acos(rho / D)). */
static double around_circle(double d, double rho)
{
	return 2 * sqrt(d * d - rho * rho) + rho * (GEOM_PI - 2 * acos(rho / d));
}

TEST(test_world_path_around_one_circle_is_tangent_arc_tangent)
{
	world2(0, 0, 200, 0);
	world_add_circle(&w, 100, 0, 20);
	CHECK_NEAR(shortest(), around_circle(100, 30), 1e-6);
	/* Off-centre but still blocking: the arc is asymmetric. Tangents from each end, plus
	 * the arc between the tangent points (on the side the circle leaves more room). */
	world2(0, 0, 300, 0);
	world_add_circle(&w, 100, 10, 25); /* grown 35, centre 10 above the line */
	double rho = 35, d1 = hypot(100, 10), d2 = hypot(200, 10);
	double a1 = atan2(-10, -100), a2 = atan2(-10, 200); /* from the centre to each end */
	/* Passing below: tangent points at a1 + acos(rho/d1) and a2 - acos(rho/d2). */
	double t1 = geom_wrap_2pi(a1 + acos(rho / d1)), t2 = geom_wrap_2pi(a2 - acos(rho / d2));
	double want = sqrt(d1 * d1 - rho * rho) + sqrt(d2 * d2 - rho * rho) + rho * (t2 - t1);
	CHECK_NEAR(shortest(), want, 1e-6);
}

TEST(test_world_path_around_a_box_and_a_wall)
{
	/* Box 80..120 x -20..30 across the line: below is shorter (20 < 30). The path: tangent
	 * to the grown corner (80, -20), along the pushed-out bottom edge, tangent from the
	 * corner (120, -20) to the goal; by symmetry twice (tangent + arc) plus the edge. */
	world2(0, 0, 200, 0);
	world_add_box(&w, 80, -20, 120, 30);
	double d = hypot(80, 20), tang = sqrt(d * d - 100);
	double toward = atan2(20, -80);    /* from the corner to the start */
	double tp = toward + acos(10 / d); /* lower tangent point's angle */
	double arc = 10 * (geom_wrap_2pi(-GEOM_PI / 2 - tp));
	CHECK_NEAR(shortest(), 2 * (tang + arc) + 40, 1e-6);

	/* A thin wall across the line: around its end, at 2 cm + 10 cm clearance. */
	world2(0, 0, 200, 0);
	world_add_wall(&w, 100, -30, 100, 100, 2); /* lower end at y = -30 */
	/* The grown end is a stadium end: corners (99, -30), (101, -30), radius 10. */
	double dc = hypot(99, 30), t = sqrt(dc * dc - 100);
	double ang_s = atan2(30, -99) + acos(10 / dc); /* tangent point from the start side */
	double ang_g = atan2(30, 99) - acos(10 / dc);  /* from the goal side, mirrored */
	double arcs = 10 * (geom_wrap_2pi(-GEOM_PI / 2 - ang_s) + geom_wrap_2pi(ang_g + GEOM_PI / 2));
	CHECK_NEAR(shortest(), 2 * t + arcs + 2, 1e-6);
}

TEST(test_world_path_reports_no_path)
{
	/* A closed room of four walls around the start. */
	world2(0, 0, 300, 0);
	world_add_wall(&w, -50, -50, 50, -50, 4);
	world_add_wall(&w, 50, -50, 50, 50, 4);
	world_add_wall(&w, 50, 50, -50, 50, 4);
	world_add_wall(&w, -50, 50, -50, -50, 4);
	path_result_t p;
	CHECK_EQ(path_shortest(&w, &p), PATH_NONE);
	CHECK(isinf(p.length_cm));
	CHECK(p.points == NULL && p.n_points == 0);
	CHECK(strcmp(path_status_name(p.status), "no path") == 0);
	path_free(&p);

	/* The same room with a door in its right wall: 19.9 cm is too narrow for the 20 cm
	 * body, 20.1 cm lets it out straight along the line. */
	for (int k = 0; k < 2; k++) {
		double door = k ? 20.1 : 19.9;
		world2(0, 0, 300, 0);
		world_add_wall(&w, -50, -50, 50, -50, 4);
		world_add_wall(&w, 50, -50, 50, -door / 2, 4);
		world_add_wall(&w, 50, door / 2, 50, 50, 4);
		world_add_wall(&w, 50, 50, -50, 50, 4);
		world_add_wall(&w, -50, 50, -50, -50, 4);
		if (k == 0)
			CHECK_NEAR(shortest(), -PATH_NONE, 0);
		else
			CHECK_NEAR(shortest(), 300, 1e-9);
	}

	/* Blocked ends (only programmatic worlds can have them: the parser refuses them). */
	world2(0, 0, 300, 0);
	world_add_circle(&w, 5, 0, 3);
	CHECK_EQ(path_shortest(&w, &p), PATH_START_BLOCKED);
	path_free(&p);
	world2(0, 0, 300, 0);
	world_add_circle(&w, 300, 12, 3);
	CHECK_EQ(path_shortest(&w, &p), PATH_GOAL_BLOCKED);
	path_free(&p);
}

TEST(test_world_path_overlapping_obstacles)
{
	/* Two overlapping circles form one blob; a box overlapping both. The path must go
	 * round the union, never through the seams. */
	world2(0, 0, 300, 0);
	world_add_circle(&w, 140, 0, 30);
	world_add_circle(&w, 170, 20, 30);
	world_add_box(&w, 150, -50, 175, 10);
	double l = shortest();
	CHECK(l > 300);
	/* The same from the other end: the same length. */
	world_set_start(&w, 300, 0, 0);
	world_set_goal(&w, 0, 0, 10);
	CHECK_NEAR(shortest(), l, 1e-6);
}

TEST(test_world_path_arcs_do_not_cross_other_obstacles)
{
	/* Start and goal close to a big post (grown radius 40), the way under it walled off:
	 * the path hugs the post's top along an 84° arc. A small post (grown radius 14) on
	 * that arc, clear of both tangent points, must push the path outward. */
	world2(0, 0, 120, 0);
	world_add_circle(&w, 60, 0, 30);
	world_add_wall(&w, 60, -30, 60, -500, 4);
	double without = shortest();
	double arc = 40 * (GEOM_PI - 2 * acos(40.0 / 60)), tangents = 2 * sqrt(60 * 60 - 40 * 40);
	CHECK_NEAR(without, tangents + arc, 1e-6);
	world_add_circle(&w, 60, 45, 4);
	double with_small = shortest(); /* check_polyline() runs inside */
	CHECK(with_small > without + 1.0);
}

/* A field of n posts, boxes and walls on side x side cm (about one per square metre),
 * start at the left edge, goal at the right; optionally a room of 4 walls around the goal
 * with a door of the given width (0: none, < 0: no room). */
static void big_field(int n, double door)
{
	double side = 100.0 * sqrt((double)n);
	world2(-30, side / 2, side + 30, side / 2);
	world_rng_t r;
	world_rng_seed(&r, (uint64_t)n);
	geom_vec_t g = geom_v(side + 30, side / 2);
	if (door >= 0.0) {
		world_add_wall(&w, g.x - 60, g.y - 60, g.x + 60, g.y - 60, 4);
		world_add_wall(&w, g.x + 60, g.y - 60, g.x + 60, g.y + 60, 4);
		world_add_wall(&w, g.x + 60, g.y + 60, g.x - 60, g.y + 60, 4);
		if (door > 0.0) {
			world_add_wall(&w, g.x - 60, g.y + 60, g.x - 60, g.y + door / 2, 4);
			world_add_wall(&w, g.x - 60, g.y - door / 2, g.x - 60, g.y - 60, 4);
		} else {
			world_add_wall(&w, g.x - 60, g.y + 60, g.x - 60, g.y - 60, 4);
		}
	}
	while (w.n_obstacles < n) {
		double x = world_rng_uniform(&r, 0, side), y = world_rng_uniform(&r, 0, side);
		int k = world_rng_int(&r, 0, 2), ok;
		if (k == 0)
			ok = world_add_circle(&w, x, y, world_rng_uniform(&r, 8, 30));
		else if (k == 1)
			ok = world_add_box(&w, x, y, x + world_rng_uniform(&r, 15, 60),
			                   y + world_rng_uniform(&r, 15, 60));
		else
			ok = world_add_wall(&w, x, y, x + world_rng_uniform(&r, -60, 60),
			                    y + world_rng_uniform(&r, -60, 60), 3);
		if (ok >= 0 && (world_clearance(&w, w.x, w.y, 10, NULL) < 5 ||
		                world_obstacle_sdist(&w.obs[ok], g.x, g.y) < 90))
			w.n_obstacles--; /* keep start and the goal's room clear */
	}
}

TEST(test_world_path_big_worlds)
{
	/* 2000 obstacles: the corridor method, exact by construction; the grid route is no
	 * shorter and its lower bound no longer. */
	big_field(2000, -1);
	path_result_t p, g;
	clock_t c0 = clock();
	CHECK_EQ(path_shortest(&w, &p), PATH_OK);
	double ms = (double)(clock() - c0) * 1000.0 / CLOCKS_PER_SEC;
	CHECK_EQ(p.method, PATH_METHOD_CORRIDOR);
	check_polyline(&p, geom_v(w.x, w.y), geom_v(w.goal_x, w.goal_y), w.body_r);
	path_options_t opt;
	path_default_options(&opt);
	opt.method = PATH_METHOD_GRID;
	CHECK_EQ(path_plan(&w, geom_v(w.x, w.y), geom_v(w.goal_x, w.goal_y), w.body_r, &opt, &g),
	         PATH_OK);
	CHECK(g.length_cm >= p.length_cm - 1e-6 && g.lower_cm <= p.length_cm + 1e-6);
	printf("  %d obstacles: corridor %.1f cm in %.0f ms (%d rounds over %d obstacles), grid route %.1f cm\n",
	       w.n_obstacles, p.length_cm, ms, p.rounds, p.n_considered, g.length_cm);
	path_free(&p);
	path_free(&g);

	/* The goal shut in a room: no path, and the corridor method proves it. A door just
	 * wide enough for the body (20.1 cm) is found; 19.9 cm is not a way. */
	const double doors[3] = { 0, 19.9, 20.1 };
	for (int k = 0; k < 3; k++) {
		big_field(600, doors[k]);
		path_status_t st = path_shortest(&w, &p);
		CHECK_MSG(st == (k < 2 ? PATH_NONE : PATH_OK), "door %.1f: %s", doors[k],
		          path_status_name(st));
		if (st == PATH_OK) {
			CHECK_EQ(p.method, PATH_METHOD_CORRIDOR);
			check_polyline(&p, geom_v(w.x, w.y), geom_v(w.goal_x, w.goal_y), w.body_r);
		}
		path_free(&p);
	}
}

TEST(test_world_path_point_robot)
{
	/* body_r 0 is planned as PATH_MIN_BODY_CM: round a box's corners, never through it. */
	world2(0, 0, 200, 0);
	world_add_box(&w, 80, -20, 120, 30);
	path_result_t p;
	CHECK_EQ(path_between(&w, geom_v(0, 0), geom_v(200, 0), 0.0, &p), PATH_OK);
	CHECK_NEAR(p.length_cm, 2 * hypot(80, 20) + 40, 0.01);
	path_free(&p);
}

/* Random worlds: the path is collision-free (check_polyline), symmetric, and never
 * shorter than the straight line; 60 obstacles take well under 50 ms. */
TEST(test_world_path_random_worlds_and_speed)
{
	world_rng_t rng;
	world_rng_seed(&rng, 99);
	double worst_ms = 0.0, total_ms = 0.0;
	int found = 0, runs = 0;
	for (int k = 0; k < 20; k++) {
		world2(0, 200, 600, 200);
		while (w.n_obstacles < 60) {
			double x = world_rng_uniform(&rng, 40, 560), y = world_rng_uniform(&rng, 0, 400);
			int ok;
			switch (w.n_obstacles % 3) {
			case 0:
				ok = world_add_box(&w, x, y, x + world_rng_uniform(&rng, 5, 40),
				                   y + world_rng_uniform(&rng, 5, 40));
				break;
			case 1:
				ok = world_add_wall(&w, x, y, x + world_rng_uniform(&rng, -60, 60),
				                    y + world_rng_uniform(&rng, -60, 60), 3);
				break;
			default:
				ok = world_add_circle(&w, x, y, world_rng_uniform(&rng, 4, 20));
				break;
			}
			if (ok >= 0 && (world_clearance(&w, 0, 200, 10, NULL) < 0 ||
			                world_clearance(&w, 600, 200, 10, NULL) < 0))
				w.n_obstacles--; /* keep start and goal clear */
		}
		path_result_t p, q;
		clock_t c0 = clock();
		path_status_t st = path_shortest(&w, &p);
		double ms = (double)(clock() - c0) * 1000.0 / CLOCKS_PER_SEC;
		worst_ms = fmax(worst_ms, ms);
		total_ms += ms;
		runs++;
		path_status_t st2 = path_between(&w, geom_v(600, 200), geom_v(0, 200), 10, &q);
		CHECK_EQ(st, st2);
		check_big_methods(st, p.length_cm);
		if (st == PATH_OK) {
			found++;
			check_polyline(&p, geom_v(0, 200), geom_v(600, 200), 10);
			CHECK(p.length_cm >= 600 - 1e-9);
			CHECK_NEAR(p.length_cm, q.length_cm, 1e-6);
		}
		path_free(&p);
		path_free(&q);
	}
	printf("  60 obstacles: %d/%d worlds with a path, planner %.2f ms mean, %.2f ms worst\n", found,
	       runs, total_ms / runs, worst_ms);
	CHECK(found >= 10);
}

/* ---------------------------------------------------------------- an independent reference
 * Every grown obstacle replaced by a circumscribed polygon (a circle's grown disc by a
 * REF_N-gon; a box or wall by the hull of its corners plus REF_N-gons of the body radius),
 * which contains it, then the classic polygon visibility graph + O(V²) Dijkstra. Its paths
 * are collision-free for the true obstacles, so the exact planner may never be longer; and
 * it converges to the truth from above as REF_N grows. */
#define REF_N       48
#define REF_MAX_OBS 6
#define REF_MAX_V   (REF_MAX_OBS * (4 * REF_N) + 2)

typedef struct {
	geom_vec_t v[4 * REF_N];
	int n;
} ref_poly_t;

static double cross3(geom_vec_t o, geom_vec_t a, geom_vec_t b)
{
	return geom_cross(geom_sub(a, o), geom_sub(b, o));
}

static int cmp_xy(const void *pa, const void *pb)
{
	const geom_vec_t *a = pa, *b = pb;
	if (a->x != b->x)
		return a->x < b->x ? -1 : 1;
	return (a->y > b->y) - (a->y < b->y);
}

/* Convex hull, CCW (Andrew's monotone chain). */
static int hull(geom_vec_t *p, int n, geom_vec_t *out)
{
	qsort(p, (size_t)n, sizeof *p, cmp_xy);
	int k = 0;
	for (int i = 0; i < n; i++) {
		while (k >= 2 && cross3(out[k - 2], out[k - 1], p[i]) <= 0)
			k--;
		out[k++] = p[i];
	}
	for (int i = n - 2, t = k + 1; i >= 0; i--) {
		while (k >= t && cross3(out[k - 2], out[k - 1], p[i]) <= 0)
			k--;
		out[k++] = p[i];
	}
	return k - 1;
}

static void ref_polys(ref_poly_t *poly, double body_r)
{
	double R = 1.0 / cos(GEOM_PI / REF_N);
	for (int i = 0; i < w.n_obstacles; i++) {
		const world_obstacle_t *o = &w.obs[i];
		geom_vec_t pts[4 * REF_N] = { { 0, 0 } };
		int n = 0;
		int corners = o->kind == WORLD_CIRCLE ? 1 : o->n;
		for (int c = 0; c < corners; c++) {
			geom_vec_t centre = o->kind == WORLD_CIRCLE ? geom_v(o->cx, o->cy) : o->v[c];
			double rho = (o->kind == WORLD_CIRCLE ? o->r + body_r : body_r) * R;
			for (int k = 0; k < REF_N; k++)
				pts[n++] = geom_add(centre,
				                    geom_scale(geom_dir(2 * GEOM_PI * (k + 0.5) / REF_N), rho));
		}
		poly[i].n = hull(pts, n, poly[i].v);
	}
}

/* Does segment ab pass through the interior of polygon p? */
static int ref_blocked(const ref_poly_t *p, geom_vec_t a, geom_vec_t b)
{
	geom_vec_t u = geom_sub(b, a);
	double t_in = 0, t_out = 1;
	for (int i = 0; i < p->n; i++) {
		geom_vec_t e = geom_sub(p->v[(i + 1) % p->n], p->v[i]), nrm = geom_v(e.y, -e.x);
		double num = geom_dot(nrm, geom_sub(a, p->v[i])), den = geom_dot(nrm, u);
		if (den == 0) {
			if (num > 0)
				return 0;
		} else if (den < 0) {
			t_in = fmax(t_in, -num / den);
		} else {
			t_out = fmin(t_out, -num / den);
		}
	}
	if (t_out - t_in <= 1e-9)
		return 0;
	geom_vec_t mid = geom_add(a, geom_scale(u, 0.5 * (t_in + t_out)));
	return geom_poly_sdist(p->v, p->n, mid, NULL) < -1e-7;
}

static double ref_shortest(double body_r)
{
	static ref_poly_t poly[REF_MAX_OBS];
	static geom_vec_t v[REF_MAX_V];
	static double dist[REF_MAX_V];
	static int done[REF_MAX_V];
	ref_polys(poly, body_r);
	int nv = 0;
	v[nv++] = geom_v(w.x, w.y);
	v[nv++] = geom_v(w.goal_x, w.goal_y);
	for (int i = 0; i < w.n_obstacles; i++)
		for (int k = 0; k < poly[i].n; k++) {
			geom_vec_t q = poly[i].v[k];
			int inside = 0;
			for (int j = 0; j < w.n_obstacles && !inside; j++)
				inside = j != i && geom_poly_sdist(poly[j].v, poly[j].n, q, NULL) < -1e-7;
			if (!inside)
				v[nv++] = q;
		}
	for (int i = 0; i < nv; i++) {
		dist[i] = INFINITY;
		done[i] = 0;
	}
	dist[0] = 0;
	for (;;) {
		int u = -1;
		for (int i = 0; i < nv; i++)
			if (!done[i] && (u < 0 || dist[i] < dist[u]))
				u = i;
		if (u < 0 || !isfinite(dist[u]) || u == 1)
			break;
		done[u] = 1;
		for (int i = 0; i < nv; i++) {
			double d = dist[u] + geom_dist(v[u], v[i]);
			if (done[i] || d >= dist[i])
				continue;
			int blocked = 0;
			for (int j = 0; j < w.n_obstacles && !blocked; j++)
				blocked = ref_blocked(&poly[j], v[u], v[i]);
			if (!blocked)
				dist[i] = d;
		}
	}
	return dist[1];
}

TEST(test_world_path_never_longer_than_a_polygon_reference)
{
	world_rng_t rng;
	world_rng_seed(&rng, 2024);
	double worst_excess = 0.0;
	int compared = 0;
	for (int k = 0; k < 30; k++) {
		world2(0, 0, 300, 0);
		while (w.n_obstacles < 4) {
			double x = world_rng_uniform(&rng, 60, 240), y = world_rng_uniform(&rng, -70, 70);
			int kind = world_rng_int(&rng, 0, 2), ok;
			if (kind == 0)
				ok = world_add_circle(&w, x, y, world_rng_uniform(&rng, 5, 35));
			else if (kind == 1)
				ok = world_add_box(&w, x, y, x + world_rng_uniform(&rng, 5, 60),
				                   y + world_rng_uniform(&rng, 5, 60));
			else
				ok = world_add_wall(&w, x, y, x + world_rng_uniform(&rng, -80, 80),
				                    y + world_rng_uniform(&rng, -80, 80),
				                    world_rng_uniform(&rng, 1, 5));
			if (ok >= 0 && (world_clearance(&w, 0, 0, 10, NULL) < 1 ||
			                world_clearance(&w, 300, 0, 10, NULL) < 1))
				w.n_obstacles--;
		}
		double exact = shortest(), ref = ref_shortest(w.body_r);
		if (exact < 0) {
			CHECK_MSG(!isfinite(ref), "world %d: no exact path, reference %.3f", k, ref);
			continue;
		}
		compared++;
		CHECK_MSG(exact <= ref + 1e-6, "world %d: exact %.6f longer than reference %.6f", k, exact,
		          ref);
		/* A 48-gon's perimeter exceeds its circle's by 0.14 %; the path by less. */
		CHECK_MSG(ref <= exact * 1.0015 + 1e-6, "world %d: reference %.6f far above exact %.6f", k,
		          ref, exact);
		worst_excess = fmax(worst_excess, (ref - exact) / exact);
	}
	printf("  %d worlds compared, reference at most %.4f %% longer\n", compared,
	       100 * worst_excess);
	CHECK(compared >= 20);
}

/* ---------------------------------------------------------------- shipped worlds */

static const struct {
	const char *file;
	double min_ratio, max_ratio; /* shortest / straight distance */
} shipped[] = {
	{ "worlds/demo.world", 1.01, 1.20 },
	{ "worlds/open_field.world", 1.0, 1.0 },
	{ "worlds/dead_ahead.world", 1.01, 1.05 },
	{ "worlds/offset.world", 1.001, 1.05 },
	{ "worlds/staggered.world", 1.005, 1.05 },
	{ "worlds/wall_door.world", 1.001, 1.05 },
	{ "worlds/corridor_posts.world", 1.001, 1.05 },
	{ "worlds/clutter.world", 1.005, 1.20 },
	{ "worlds/goal_behind.world", 1.01, 1.05 },
	{ "worlds/u_trap.world", 1.10, 1.30 },
};

TEST(test_world_path_shipped_worlds_are_feasible)
{
	char err[WORLD_ERR_MAX];
	for (size_t i = 0; i < sizeof shipped / sizeof shipped[0]; i++) {
		if (world_load(&w, shipped[i].file, err, sizeof err) < 0) {
			testlib_fail(__FILE__, __LINE__, "%s", err);
			continue;
		}
		path_result_t p;
		path_status_t st = path_shortest(&w, &p);
		CHECK_MSG(st == PATH_OK, "%s: %s", shipped[i].file, path_status_name(st));
		if (st != PATH_OK)
			continue;
		check_polyline(&p, geom_v(w.x, w.y), geom_v(w.goal_x, w.goal_y), w.body_r);
		double ratio = p.length_cm / hypot(w.goal_x - w.x, w.goal_y - w.y);
		printf("  %-28s %2d obstacles, shortest %.1f cm, %.3f x straight\n", shipped[i].file,
		       w.n_obstacles, p.length_cm, ratio);
		CHECK_MSG(ratio >= shipped[i].min_ratio - 1e-12 && ratio <= shipped[i].max_ratio + 1e-12,
		          "%s: ratio %.4f outside %.3f..%.3f", shipped[i].file, ratio, shipped[i].min_ratio,
		          shipped[i].max_ratio);
		path_free(&p);
	}
}

TEST(test_world_path_shipped_worlds_say_what_they_claim)
{
	char err[WORLD_ERR_MAX];
	/* dead_ahead: the closed form in its comment. */
	if (world_load(&w, "worlds/dead_ahead.world", err, sizeof err) == 0)
		CHECK_NEAR(shortest(), around_circle(150, 30), 1e-6);
	else
		testlib_fail(__FILE__, __LINE__, "%s", err);
	/* wall_door: the path crosses x = 150 through the door (y 10..90). */
	if (world_load(&w, "worlds/wall_door.world", err, sizeof err) == 0) {
		path_result_t p;
		CHECK_EQ(path_shortest(&w, &p), PATH_OK);
		for (int i = 1; i < p.n_points; i++) {
			geom_vec_t a = p.points[i - 1], b = p.points[i];
			if ((a.x - 150) * (b.x - 150) <= 0 && a.x != b.x) {
				double y = a.y + (b.y - a.y) * (150 - a.x) / (b.x - a.x);
				CHECK_MSG(y >= 20 && y <= 80, "crosses the wall at y = %.2f", y);
			}
		}
		path_free(&p);
	} else {
		testlib_fail(__FILE__, __LINE__, "%s", err);
	}
	/* u_trap: the straight line is blocked, the way round an arm is long. */
	if (world_load(&w, "worlds/u_trap.world", err, sizeof err) == 0) {
		CHECK(world_collides(&w, 220, 0, 0)); /* the back wall is at x = 218..222 */
		CHECK(!world_collides(&w, 217.9, 0, 0));
		CHECK(shortest() > 350 + 40);
	} else {
		testlib_fail(__FILE__, __LINE__, "%s", err);
	}
	/* The demo field is roughly 4 m x 3 m. */
	if (world_load(&w, "worlds/demo.world", err, sizeof err) == 0) {
		double bb[4];
		world_bounds(&w, bb);
		CHECK(bb[2] - bb[0] >= 350 && bb[2] - bb[0] <= 450);
		CHECK(bb[3] - bb[1] >= 250 && bb[3] - bb[1] <= 350);
		CHECK(w.n_obstacles >= 10);
	} else {
		testlib_fail(__FILE__, __LINE__, "%s", err);
	}
}
