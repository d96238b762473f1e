/*
 * world_gen.c: the random worlds of world_gen.h.
 *
 * One world is drawn as: start and goal, then obstacles one at a time, each redrawn up to
 * PLACE_TRIES times until it keeps the level's gap from every obstacle so far and leaves
 * the body WORLD_GEN_START_CLEAR_CM of clearance at start and goal. A drawn world is kept
 * when path.h finds a path; otherwise the next draw continues from the same PRNG stream,
 * so the result depends on (seed, level) alone.
 */
#include "world/world_gen.h"

#include <string.h>

#include "world/path.h"
#include "world/world_index.h"
#include "world/world_mover.h"
#include "world/world_query.h"

#define PLACE_TRIES 200
#define FIELD_PLACE_TRIES 20000   /* a field holds exactly its number of obstacles */

typedef struct {
	double w, h;                 /* field size, cm */
	int n_min, n_max;            /* obstacles */
	int on_line;                 /* of which this many near the start-goal line */
	double p_circle, p_box;      /* kind probabilities; walls take the rest */
	double r_min, r_max;         /* circle radius */
	double side_min, side_max;   /* box side */
	double wall_min, wall_max;   /* wall length */
	double thick_min, thick_max; /* wall thickness */
	double gap;                  /* least distance between obstacles */
} level_t;

static const level_t levels[WORLD_GEN_LEVEL_MAX] = {
	{ 400, 300, 3, 5, 1, 1.00, 0.00, 10, 25, 0, 0, 0, 0, 0, 0, 60 },
	{ 400, 300, 6, 10, 2, 0.60, 0.40, 10, 30, 15, 60, 0, 0, 0, 0, 45 },
	{ 500, 400, 14, 22, 3, 0.40, 0.35, 8, 30, 15, 60, 40, 120, 2, 5, 35 },
};

void world_rng_seed(world_rng_t *r, uint64_t seed)
{
	r->state = seed;
}

uint64_t world_rng_next(world_rng_t *r)
{
	uint64_t z = (r->state += 0x9E3779B97F4A7C15ull);
	z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
	z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
	return z ^ (z >> 31);
}

double world_rng_uniform(world_rng_t *r, double lo, double hi)
{
	/* 53 random bits: a double in [0, 1) with every value equally likely. */
	return lo + (hi - lo) * ((double)(world_rng_next(r) >> 11) * 0x1.0p-53);
}

int world_rng_int(world_rng_t *r, int lo, int hi)
{
	uint64_t span = (uint64_t)((int64_t)hi - lo) + 1u;
	return (int)((int64_t)lo + (int64_t)(world_rng_next(r) % span)); /* bias < 2^-32 */
}

/* v rounded to 0.1 cm, as the world file will hold it. */
static double q(double v)
{
	return round(v * 10.0) / 10.0;
}

/* Appends one random obstacle centred near c to w; returns its index, or -1. */
static int draw_obstacle(world_t *w, world_rng_t *r, const level_t *lv, geom_vec_t c)
{
	double u = world_rng_uniform(r, 0.0, 1.0);
	if (u < lv->p_circle)
		return world_add_circle(w, q(c.x), q(c.y), q(world_rng_uniform(r, lv->r_min, lv->r_max)));
	if (u < lv->p_circle + lv->p_box) {
		double hw = 0.5 * world_rng_uniform(r, lv->side_min, lv->side_max);
		double hh = 0.5 * world_rng_uniform(r, lv->side_min, lv->side_max);
		return world_add_box(w, q(c.x - hw), q(c.y - hh), q(c.x + hw), q(c.y + hh));
	}
	double len = world_rng_uniform(r, lv->wall_min, lv->wall_max);
	geom_vec_t h = geom_scale(geom_dir(world_rng_uniform(r, 0.0, GEOM_PI)), 0.5 * len);
	return world_add_wall(w, q(c.x - h.x), q(c.y - h.y), q(c.x + h.x), q(c.y + h.y),
	                      q(world_rng_uniform(r, lv->thick_min, lv->thick_max)));
}

/* Distance from obstacle o to the straight line from start to goal. */
static double line_distance(const world_t *w, const world_obstacle_t *o)
{
	geom_vec_t s = geom_v(w->x, w->y), g = geom_v(w->goal_x, w->goal_y);
	if (o->kind == WORLD_CIRCLE)
		return geom_point_seg_dist(geom_v(o->cx, o->cy), s, g, NULL) - o->r;
	return geom_seg_poly_dist(s, g, o->v, o->n);
}

typedef struct {
	const world_t *w;
	int k;
	double gap;
} gap_ctx_t;

/* Stops at an obstacle before k that comes nearer to k than the gap. */
static int visit_too_near(void *ctx, int i)
{
	const gap_ctx_t *c = ctx;
	return i < c->k && world_obstacle_distance(&c->w->obs[c->k], &c->w->obs[i]) < c->gap;
}

/* Does obstacle k keep its distances to start, goal and the obstacles before it (and,
 * when it is one of the on-line ones, block the straight way for the body)? The field is
 * [x0, x0 + lv->w] x [y0, y0 + lv->h]. */
static int fits(const world_t *w, int k, const level_t *lv, double x0, double y0)
{
	const world_obstacle_t *o = &w->obs[k];
	if (k < lv->on_line && line_distance(w, o) >= w->body_r)
		return 0;
	double need = w->body_r + WORLD_GEN_START_CLEAR_CM;
	if (world_obstacle_sdist(o, w->x, w->y) < need ||
	    world_obstacle_sdist(o, w->goal_x, w->goal_y) < need)
		return 0;
	/* Inside the field, so that the picture stays the field's. */
	if (o->bb[0] < x0 || o->bb[1] < y0 || o->bb[2] > x0 + lv->w || o->bb[3] > y0 + lv->h)
		return 0;
	/* Only obstacles whose boxes come within the gap can be nearer than it. */
	gap_ctx_t c = { w, k, lv->gap };
	world_region_t r = world_region_box(o->bb[0] - lv->gap, o->bb[1] - lv->gap,
	                                    o->bb[2] + lv->gap, o->bb[3] + lv->gap);
	return !world_near(w, &r, visit_too_near, &c);
}

static void draw_world(world_t *w, world_rng_t *r, const level_t *lv)
{
	w->n_obstacles = 0;
	double sx = q(world_rng_uniform(r, 30, 60)), sy = q(world_rng_uniform(r, 40, lv->h - 40));
	double gx = q(world_rng_uniform(r, lv->w - 60, lv->w - 30));
	double gy = q(world_rng_uniform(r, 40, lv->h - 40));
	double bearing = atan2(gy - sy, gx - sx) / GEOM_DEG;
	world_set_start(w, sx, sy, round(bearing + world_rng_uniform(r, -30, 30)));
	world_set_goal(w, gx, gy, WORLD_GOAL_TOL_DEFAULT_CM);

	int n = world_rng_int(r, lv->n_min, lv->n_max);
	geom_vec_t s = geom_v(sx, sy), along = geom_sub(geom_v(gx, gy), s);
	geom_vec_t side = geom_scale(geom_v(-along.y, along.x), 1.0 / geom_len(along));
	for (int k = 0; k < n; k++) {
		for (int t = 0; t < PLACE_TRIES; t++) {
			geom_vec_t c;
			if (k < lv->on_line) {
				/* Spread the on-line obstacles over 30..70 % of the way, ±15 cm aside. */
				double f0 = 0.3 + 0.4 * k / lv->on_line, f1 = 0.3 + 0.4 * (k + 1) / lv->on_line;
				c = geom_add(geom_add(s, geom_scale(along, world_rng_uniform(r, f0, f1))),
				             geom_scale(side, world_rng_uniform(r, -15, 15)));
			} else {
				c = geom_v(world_rng_uniform(r, 0, lv->w), world_rng_uniform(r, 0, lv->h));
			}
			int idx = draw_obstacle(w, r, lv, c);
			if (idx >= 0 && fits(w, idx, lv, 0.0, 0.0))
				break;
			if (idx >= 0)
				w->n_obstacles--; /* take the misfit back out */
		}
	}
}

/* The field of n obstacles: level 3's obstacles on a square centred on the origin. */
static void draw_field(world_t *w, world_rng_t *r, const level_t *lv)
{
	w->n_obstacles = 0;
	double half = 0.5 * lv->w;
	world_set_start(w, q(-half + 30), 0.0, 0.0);
	world_set_goal(w, q(half - 30), 0.0, WORLD_GOAL_TOL_DEFAULT_CM);
	for (int k = 0; k < lv->n_min; k++)
		for (int t = 0; t < FIELD_PLACE_TRIES; t++) {
			geom_vec_t c = geom_v(world_rng_uniform(r, -half, half), world_rng_uniform(r, -half, half));
			int idx = draw_obstacle(w, r, lv, c);
			if (idx >= 0 && fits(w, idx, lv, -half, -half))
				break;
			if (idx >= 0)
				w->n_obstacles--;
		}
}

/* Does w have a path, and start and goal clear (its index up to date)? */
static int feasible(world_t *w)
{
	path_result_t p;
	path_status_t st = path_shortest(w, &p);
	path_free(&p);
	return st == PATH_OK && world_check(w, NULL, 0) == 0;
}

/* Fills w, named name, with the first world drawn from the stream of stream_seed that has a
 * path (and start and goal clear); field: a field, else a level's world. */
static int generate(world_t *w, const char *name, uint64_t stream_seed, const level_t *lv,
                    int field)
{
	world_free(w);
	world_init(w, name);
	world_rng_t r;
	world_rng_seed(&r, stream_seed);
	for (int attempt = 0; attempt < WORLD_GEN_ATTEMPTS; attempt++) {
		if (field)
			draw_field(w, &r, lv);
		else
			draw_world(w, &r, lv);
		world_reindex(w);
		if (field && w->n_obstacles != lv->n_min)
			continue;
		if (feasible(w))
			return 0;
	}
	return -1;
}

int world_generate_field(world_t *w, uint64_t seed, int n, char *err, size_t errlen)
{
	if (n < 1 || n > WORLD_GEN_FIELD_MAX)
		return world_errorf(err, errlen, "world_generate_field", 0, "%d obstacles outside 1..%d", n,
		                    WORLD_GEN_FIELD_MAX);
	level_t lv = levels[WORLD_GEN_LEVEL_MAX - 1];
	lv.w = lv.h = round(100.0 * sqrt((double)n));
	lv.n_min = lv.n_max = n;
	lv.on_line = 0;
	char name[64];
	snprintf(name, sizeof name, "gen-F%d-s%llu", n, (unsigned long long)seed);
	if (generate(w, name, seed ^ (0x9E6C63D0676A9A99ull * (uint64_t)n), &lv, 1) == 0)
		return 0;
	return world_errorf(err, errlen, "world_generate_field", 0, "no feasible field for seed %llu, %d obstacles",
	                    (unsigned long long)seed, n);
}

static int generate_movers(world_t *w, uint64_t seed, char *err, size_t errlen);

int world_generate(world_t *w, uint64_t seed, int level, char *err, size_t errlen)
{
	if (level == WORLD_GEN_LEVEL_MOVERS)
		return generate_movers(w, seed, err, errlen);
	if (level < WORLD_GEN_LEVEL_MIN || level > WORLD_GEN_LEVEL_MAX)
		return world_errorf(err, errlen, "world_generate", 0, "level %d outside %d..%d", level,
		                    WORLD_GEN_LEVEL_MIN, WORLD_GEN_LEVEL_MAX);
	char name[64];
	snprintf(name, sizeof name, "gen-L%d-s%llu", level, (unsigned long long)seed);
	/* Different levels of one seed are different worlds. */
	if (generate(w, name, seed ^ (0xD1B54A32D192ED03ull * (uint64_t)level), &levels[level - 1], 0) == 0)
		return 0;
	return world_errorf(err, errlen, "world_generate", 0, "no feasible world for seed %llu level %d",
	                    (unsigned long long)seed, level);
}

/* ---- level 9: movers -------------------------------------------------------------------
 * Level 2's furniture (6-10 circles and boxes, gaps >= 45 cm, two of them on the line) in
 * a 500 x 400 cm room, and 1-5 movers: discs of radius 8-20 cm at 20-100 cm/s, the first
 * (and each other with a chance of 3 in 5) walking to and fro across the line to the goal
 * at 30-70 % of the way, within 30 deg of square to it, on a track of 1.6-4.4 m, sometimes
 * with a bend; the others anywhere in the room. A track keeps 2 cm from the furniture (a
 * walker goes round it), and the body's room at the start and the goal (the robot stands
 * at the start first, and must be able to stop at the goal): its disc never comes within
 * 30 cm of the body at the start, 15 cm at the goal. */

static const level_t movers_room = { 500, 400, 6, 10, 2, 0.60, 0.40, 10, 30, 15, 60, 0, 0, 0, 0, 45 };

typedef struct {
	const world_t *w;
	geom_vec_t a, b;
	double clear;
} track_ctx_t;

/* Stops at an obstacle within clear of the segment ab. */
static int visit_near_track(void *ctx, int i)
{
	const track_ctx_t *c = ctx;
	const world_obstacle_t *o = &c->w->obs[i];
	double d = o->kind == WORLD_CIRCLE ? geom_point_seg_dist(geom_v(o->cx, o->cy), c->a, c->b, NULL) - o->r
	                                   : geom_seg_poly_dist(c->a, c->b, o->v, o->n);
	return d < c->clear;
}

/* Is a disc of radius r on the track p[0..n-1] clear of the furniture, of the body at the
 * start and the goal, and inside the room? */
static int track_fits(const world_t *w, const geom_vec_t *p, int n, double r)
{
	geom_vec_t start = geom_v(w->x, w->y), goal = geom_v(w->goal_x, w->goal_y);
	for (int k = 0; k < n; k++)
		if (p[k].x < r || p[k].y < r || p[k].x > movers_room.w - r || p[k].y > movers_room.h - r)
			return 0;
	for (int k = 0; k + 1 < n; k++) {
		if (geom_point_seg_dist(start, p[k], p[k + 1], NULL) < w->body_r + r + 30.0 ||
		    geom_point_seg_dist(goal, p[k], p[k + 1], NULL) < w->body_r + r + 15.0)
			return 0;
		track_ctx_t c = { w, p[k], p[k + 1], r + 2.0 };
		world_region_t rg = world_region_segment(p[k], p[k + 1], r + 2.0);
		if (world_near(w, &rg, visit_near_track, &c))
			return 0;
	}
	return 1;
}

/* Adds 1-5 movers to w (its furniture drawn); returns 0 when the first one, across the
 * line, found no room (the world is drawn again). */
static int draw_movers(world_t *w, world_rng_t *r)
{
	geom_vec_t s = geom_v(w->x, w->y), along = geom_sub(geom_v(w->goal_x, w->goal_y), s);
	double line = atan2(along.y, along.x);
	int n = world_rng_int(r, 1, 5);
	for (int k = 0; k < n; k++) {
		for (int t = 0; t < PLACE_TRIES; t++) {
			double rad = q(world_rng_uniform(r, 8, 20)), speed = q(world_rng_uniform(r, 20, 100));
			geom_vec_t p[3];
			int np = 2;
			if (k == 0 || world_rng_uniform(r, 0, 1) < 0.6) {
				geom_vec_t c = geom_add(s, geom_scale(along, world_rng_uniform(r, 0.3, 0.7)));
				geom_vec_t d = geom_dir(line + (90.0 + world_rng_uniform(r, -30, 30)) * GEOM_DEG);
				double half = world_rng_uniform(r, 80, 220);
				p[0] = geom_sub(c, geom_scale(d, half));
				p[1] = geom_add(c, geom_scale(d, half));
			} else {
				p[0] = geom_v(world_rng_uniform(r, 0, movers_room.w), world_rng_uniform(r, 0, movers_room.h));
				p[1] = geom_add(p[0], geom_scale(geom_dir(world_rng_uniform(r, 0, 2 * GEOM_PI)),
				                                 world_rng_uniform(r, 100, 300)));
			}
			if (world_rng_uniform(r, 0, 1) < 0.3) {
				geom_vec_t d = geom_sub(p[1], p[0]);
				double bend = atan2(d.y, d.x) + world_rng_uniform(r, -60, 60) * GEOM_DEG;
				p[2] = geom_add(p[1], geom_scale(geom_dir(bend), world_rng_uniform(r, 50, 150)));
				np = 3;
			}
			if (world_rng_uniform(r, 0, 1) < 0.5) {  /* either end may be where it starts */
				geom_vec_t e = p[0];
				p[0] = p[np - 1];
				p[np - 1] = e;
			}
			for (int j = 0; j < np; j++)
				p[j] = geom_v(q(p[j].x), q(p[j].y));
			if (track_fits(w, p, np, rad) && world_add_mover(w, rad, speed, p, np) >= 0)
				break;
		}
		if (w->n_movers == 0)
			return 0;
	}
	return 1;
}

static int generate_movers(world_t *w, uint64_t seed, char *err, size_t errlen)
{
	char name[64];
	snprintf(name, sizeof name, "gen-L%d-s%llu", WORLD_GEN_LEVEL_MOVERS, (unsigned long long)seed);
	world_free(w);
	world_init(w, name);
	world_rng_t r;
	world_rng_seed(&r, seed ^ (0xD1B54A32D192ED03ull * (uint64_t)WORLD_GEN_LEVEL_MOVERS));
	for (int attempt = 0; attempt < WORLD_GEN_ATTEMPTS; attempt++) {
		world_free(w);
		world_init(w, name);
		draw_world(w, &r, &movers_room);
		world_reindex(w);
		if (draw_movers(w, &r) && feasible(w))
			return 0;
	}
	return world_errorf(err, errlen, "world_generate", 0, "no feasible world for seed %llu level %d",
	                    (unsigned long long)seed, WORLD_GEN_LEVEL_MOVERS);
}
