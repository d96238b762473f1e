/*
 * world_query.c: body and sensor queries of world_query.h, one obstacle at a time with the
 * exact primitives of geom.h, over the candidates the spatial index gives (world_index.h).
 *
 * A nearest-thing query (clearance, sonar range) asks for the obstacles near the place
 * within a reach that grows (REACH0_CM, then 4 times more each round) until the best answer
 * found lies within the reach: any obstacle nearer than that has its bounding box within the
 * reach too, so it was among the candidates, and the answer is exact. Its cost follows the
 * obstacles near the robot, not the size of the world.
 */
#include "world/world_query.h"

#include "world/world_index.h"
#include "world/world_mover.h"

#define REACH0_CM    50.0 /* first reach of a nearest-thing query */
#define REACH_GROWTH 4.0

static const double sonar_bearing_deg[ROBOT_SONAR_COUNT] = ROBOT_SONAR_BEARINGS_DEG;

double world_obstacle_sdist(const world_obstacle_t *o, double x, double y)
{
	geom_vec_t p = geom_v(x, y);
	if (o->kind == WORLD_CIRCLE)
		return geom_dist(p, geom_v(o->cx, o->cy)) - o->r;
	return geom_poly_sdist(o->v, o->n, p, NULL);
}

double world_obstacle_distance(const world_obstacle_t *a, const world_obstacle_t *b)
{
	if (a->kind == WORLD_CIRCLE && b->kind == WORLD_CIRCLE)
		return fmax(0.0, geom_dist(geom_v(a->cx, a->cy), geom_v(b->cx, b->cy)) - a->r - b->r);
	if (a->kind == WORLD_CIRCLE || b->kind == WORLD_CIRCLE) {
		const world_obstacle_t *c = a->kind == WORLD_CIRCLE ? a : b;
		const world_obstacle_t *p = a->kind == WORLD_CIRCLE ? b : a;
		return fmax(0.0, geom_poly_sdist(p->v, p->n, geom_v(c->cx, c->cy), NULL) - c->r);
	}
	/* Two convex polygons: 0 if one holds a vertex of the other or edges cross, else the
	 * nearest pair of edges. */
	if (geom_poly_contains(a->v, a->n, b->v[0]) || geom_poly_contains(b->v, b->n, a->v[0]))
		return 0.0;
	double best = INFINITY;
	for (int i = 0; i < a->n; i++)
		best = fmin(best, geom_seg_poly_dist(a->v[i], a->v[(i + 1) % a->n], b->v, b->n));
	return best;
}

typedef struct {
	const world_t *w;
	double x, y;
	double best;
	int who;
} nearest_t;

static int visit_clearance(void *ctx, int i)
{
	nearest_t *c = ctx;
	double d = world_obstacle_sdist(&c->w->obs[i], c->x, c->y);
	/* Ties go to the lowest index, whatever order the candidates come in. */
	if (d < c->best || (d == c->best && i < c->who)) {
		c->best = d;
		c->who = i;
	}
	return 0;
}

/* Does the square of half-side reach around (x, y) hold every obstacle's box? */
static int reach_covers_all(const world_t *w, double x, double y, double reach)
{
	double bb[4];
	world_index_bounds(w->index, bb);
	int n = w->index ? w->n_indexed : 0;
	if (n == 0)
		bb[0] = bb[1] = INFINITY, bb[2] = bb[3] = -INFINITY;
	for (int i = n; i < w->n_obstacles; i++) {
		bb[0] = fmin(bb[0], w->obs[i].bb[0]);
		bb[1] = fmin(bb[1], w->obs[i].bb[1]);
		bb[2] = fmax(bb[2], w->obs[i].bb[2]);
		bb[3] = fmax(bb[3], w->obs[i].bb[3]);
	}
	return x - reach <= bb[0] && y - reach <= bb[1] && x + reach >= bb[2] && y + reach >= bb[3];
}

double world_clearance(const world_t *w, double x, double y, double r, int *nearest)
{
	nearest_t c = { w, x, y, INFINITY, -1 };
	for (double reach = REACH0_CM; w->n_obstacles > 0; reach *= REACH_GROWTH) {
		world_region_t rg = world_region_around(x, y, reach);
		world_near(w, &rg, visit_clearance, &c);
		if (c.best <= reach || reach_covers_all(w, x, y, reach))
			break;
	}
	if (nearest)
		*nearest = c.who;
	return c.best - r;
}

int world_collides(const world_t *w, double x, double y, double r)
{
	return world_clearance(w, x, y, r, NULL) < 0.0;
}

typedef struct {
	const world_t *w;
	const geom_sector_t *s; /* sonar cone, or NULL for a ray */
	geom_vec_t o, u;        /* ray origin and unit direction */
	double best;
	geom_vec_t best_pt;
} hit_t;

static int visit_sector(void *ctx, int i)
{
	hit_t *c = ctx;
	const world_obstacle_t *o = &c->w->obs[i];
	double d;
	geom_vec_t pt;
	int found = o->kind == WORLD_CIRCLE
	                    ? geom_sector_circle(c->s, geom_v(o->cx, o->cy), o->r, &d, &pt)
	                    : geom_sector_poly(c->s, o->v, o->n, &d, &pt);
	if (found && d < c->best) {
		c->best = d;
		c->best_pt = pt;
	}
	return 0;
}

int world_sonar_range(const world_t *w, double sx, double sy, double dir_deg, double half_deg,
                      double max_cm, double *range, geom_vec_t *hit)
{
	geom_sector_t s = geom_sector(geom_v(sx, sy), dir_deg * GEOM_DEG, half_deg * GEOM_DEG);
	hit_t c = { w, &s, s.o, s.o, INFINITY, s.o };
	for (double reach = fmin(REACH0_CM, max_cm); w->n_obstacles > 0; reach *= REACH_GROWTH) {
		reach = fmin(reach, max_cm);
		world_region_t rg =
				world_region_sector(s.o, dir_deg * GEOM_DEG, half_deg * GEOM_DEG, reach);
		world_near(w, &rg, visit_sector, &c);
		if (c.best <= reach || !(reach < max_cm) || reach_covers_all(w, sx, sy, reach))
			break;
	}
	if (!(c.best <= max_cm))
		return 0;
	if (range)
		*range = c.best;
	if (hit)
		*hit = c.best_pt;
	return 1;
}

static int visit_ray(void *ctx, int i)
{
	hit_t *c = ctx;
	const world_obstacle_t *ob = &c->w->obs[i];
	double t;
	int found = ob->kind == WORLD_CIRCLE
	                    ? geom_ray_circle(c->o, c->u, geom_v(ob->cx, ob->cy), ob->r, &t)
	                    : geom_ray_poly(c->o, c->u, ob->v, ob->n, &t);
	if (found && t < c->best)
		c->best = t;
	return 0;
}

int world_ray_hit(const world_t *w, double sx, double sy, double dir_deg, double max_cm,
                  double *dist, geom_vec_t *hit)
{
	geom_vec_t o = geom_v(sx, sy), u = geom_dir(dir_deg * GEOM_DEG);
	hit_t c = { w, NULL, o, u, INFINITY, o };
	if (max_cm >= 0.0) {
		world_region_t rg =
				isfinite(max_cm) ? world_region_segment(o, geom_add(o, geom_scale(u, max_cm)), 0.0)
								 : world_region_box(-INFINITY, -INFINITY, INFINITY, INFINITY);
		world_near(w, &rg, visit_ray, &c);
	}
	if (!(c.best <= max_cm))
		return 0;
	if (dist)
		*dist = c.best;
	if (hit)
		*hit = geom_add(o, geom_scale(u, c.best));
	return 1;
}

void world_sonar_pose(double x, double y, double heading_deg, int i, double body_r, double *sx,
                      double *sy, double *dir_deg)
{
	double dir = heading_deg + (i >= 0 && i < ROBOT_SONAR_COUNT ? sonar_bearing_deg[i] : 0.0);
	*sx = x + body_r * cos(dir * GEOM_DEG);
	*sy = y + body_r * sin(dir * GEOM_DEG);
	*dir_deg = dir;
}

/* The five ranges, of the static world alone (movers 0) or of the world at t_s. */
static void sonar_ranges(const world_t *w, int movers, double t_s, double x, double y,
                         double heading_deg, double range[ROBOT_SONAR_COUNT],
                         geom_vec_t hit[ROBOT_SONAR_COUNT])
{
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++) {
		double sx, sy, dir, r;
		geom_vec_t pt;
		world_sonar_pose(x, y, heading_deg, i, w->body_r, &sx, &sy, &dir);
		if (movers ? world_sonar_range_at(w, t_s, sx, sy, dir, WORLD_SONAR_HALF_DEG,
		                                  WORLD_SONAR_MAX_CM, &r, &pt)
		           : world_sonar_range(w, sx, sy, dir, WORLD_SONAR_HALF_DEG, WORLD_SONAR_MAX_CM, &r,
		                               &pt)) {
			range[i] = r;
		} else {
			range[i] = NAN;
			pt = geom_v(NAN, NAN);
		}
		if (hit)
			hit[i] = pt;
	}
}

void world_sonar_ranges(const world_t *w, double x, double y, double heading_deg,
                        double range[ROBOT_SONAR_COUNT], geom_vec_t hit[ROBOT_SONAR_COUNT])
{
	sonar_ranges(w, 0, 0.0, x, y, heading_deg, range, hit);
}

void world_sonar_ranges_at(const world_t *w, double t_s, double x, double y, double heading_deg,
                           double range[ROBOT_SONAR_COUNT], geom_vec_t hit[ROBOT_SONAR_COUNT])
{
	sonar_ranges(w, 1, t_s, x, y, heading_deg, range, hit);
}
