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

#define PLACE_TRIES       200
#define FIELD_PLACE_TRIES 20000 /* a field holds exactly its number of obstacles */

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

static const level_t levels[WORLD_GEN_LEVEL_RANDOM_MAX] = {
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
	world_region_t r = world_region_box(o->bb[0] - lv->gap, o->bb[1] - lv->gap, o->bb[2] + lv->gap,
	                                    o->bb[3] + lv->gap);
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
			geom_vec_t c =
					geom_v(world_rng_uniform(r, -half, half), world_rng_uniform(r, -half, half));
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

/* ---- Levels 4-8: worlds built from a plan, with random sizes, places and angles ------- */

static void add_wall(world_t *w, double x0, double y0, double x1, double y1, double t)
{
	world_add_wall(w, q(x0), q(y0), q(x1), q(y1), q(t));
}

/* A local frame: origin o, axis u (unit), v = u turned left; local (a, b) -> world. */
typedef struct {
	geom_vec_t o, u, v;
} frame_t;

static frame_t frame(double ox, double oy, double angle_deg)
{
	frame_t f;
	f.o = geom_v(ox, oy);
	f.u = geom_dir(angle_deg * GEOM_DEG);
	f.v = geom_v(-f.u.y, f.u.x);
	return f;
}

static geom_vec_t at(const frame_t *f, double a, double b)
{
	return geom_add(f->o, geom_add(geom_scale(f->u, a), geom_scale(f->v, b)));
}

static void fwall(world_t *w, const frame_t *f, double a0, double b0, double a1, double b1,
                  double t)
{
	geom_vec_t p = at(f, a0, b0), e = at(f, a1, b1);
	add_wall(w, p.x, p.y, e.x, e.y, t);
}

/* Start on the left heading roughly at the goal on the right. */
static void start_goal(world_t *w, world_rng_t *r, double sx, double sy, double gx, double gy)
{
	double bearing = atan2(gy - sy, gx - sx) / GEOM_DEG;
	world_set_start(w, q(sx), q(sy), round(bearing + world_rng_uniform(r, -20, 20)));
	world_set_goal(w, q(gx), q(gy), WORLD_GOAL_TOL_DEFAULT_CM);
}

/* Level 4: posts and crates on staggered rows, every gap 24.5..31.5 cm (1.2-1.6 body
 * diameters), between a clear start zone and a clear goal zone. */
static void draw_dense(world_t *w, world_rng_t *r)
{
	double h = 300;
	start_goal(w, r, 30, world_rng_uniform(r, 110, 190), 400, world_rng_uniform(r, 110, 190));
	double row_pitch = world_rng_uniform(r, 47, 50);
	int row = 0;
	for (double y = world_rng_uniform(r, 0, 20); y < h; y += row_pitch, row++) {
		double x = 95 + (row & 1) * 24 + world_rng_uniform(r, -4, 4), prev_half = 0;
		for (;;) {
			double size = world_rng_uniform(r, 16, 24);
			x += prev_half + world_rng_uniform(r, 24.5, 31.5) + size / 2;
			if (x + size / 2 > 335)
				break;
			prev_half = size / 2;
			double cy = y + world_rng_uniform(r, -3, 3);
			int idx = world_rng_uniform(r, 0, 1) < 0.5
			                  ? world_add_circle(w, q(x), q(cy), q(size / 2))
			                  : world_add_box(w, q(x - size / 2), q(cy - size / 2), q(x + size / 2),
			                                  q(cy + size / 2));
			level_t lv = { 440, h + 30, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 24.5 };
			if (idx >= 0 && !fits(w, idx, &lv, -10, -10))
				w->n_obstacles--;
		}
	}
}

/* Level 5: one or two long walls across the line at 20-50° from square to it, each with
 * an opening 55-75 cm wide 100-170 cm off the line. */
static void draw_walls(world_t *w, world_rng_t *r)
{
	double gy = world_rng_uniform(r, 150, 250);
	start_goal(w, r, 40, world_rng_uniform(r, 150, 250), 470, gy);
	int n = world_rng_int(r, 1, 2);
	for (int i = 0; i < n; i++) {
		double cx = n == 1 ? world_rng_uniform(r, 220, 280)
		                   : 170 + 160 * i + world_rng_uniform(r, -15, 15);
		double tilt = world_rng_uniform(r, 20, 50) * (world_rng_int(r, 0, 1) ? 1 : -1);
		frame_t f = frame(cx, 200, 90 + tilt); /* a along the wall, b across it */
		double off = world_rng_uniform(r, 100, 170) * (world_rng_int(r, 0, 1) ? 1 : -1);
		double half = world_rng_uniform(r, 55, 75) / 2, len = 320, t = world_rng_uniform(r, 2, 5);
		fwall(w, &f, -len, 0, off - half, 0, t);
		fwall(w, &f, off + half, 0, len, 0, t);
	}
}

/* Level 6: a concave trap on the line, opening toward the start, the goal behind it: U, V,
 * bottle, cul-de-sac or horseshoe, turned up to 15° and shifted up to 20 cm off the line. */
static void draw_trap(world_t *w, world_rng_t *r)
{
	start_goal(w, r, 40, 200, 430, world_rng_uniform(r, 180, 220));
	frame_t f = frame(world_rng_uniform(r, 250, 280), 200 + world_rng_uniform(r, -20, 20),
	                  world_rng_uniform(r, -15, 15)); /* a toward the goal, b to its left */
	double t = world_rng_uniform(r, 2, 5);
	double depth = world_rng_uniform(r, 70, 110), hw = world_rng_uniform(r, 55, 90);
	switch (world_rng_int(r, 0, 4)) {
	case 0: /* U */
		fwall(w, &f, 0, -hw, 0, hw, t);
		fwall(w, &f, -depth, hw, 0, hw, t);
		fwall(w, &f, -depth, -hw, 0, -hw, t);
		break;
	case 1: /* V: apex toward the goal */
		fwall(w, &f, -depth, hw, 0, 0, t);
		fwall(w, &f, -depth, -hw, 0, 0, t);
		break;
	case 2: { /* bottle: a U whose mouth narrows to a neck */
		double neck = world_rng_uniform(r, 40, 55) / 2;
		fwall(w, &f, 0, -hw, 0, hw, t);
		fwall(w, &f, -depth, hw, 0, hw, t);
		fwall(w, &f, -depth, -hw, 0, -hw, t);
		fwall(w, &f, -depth, hw, -depth - 25, neck, t);
		fwall(w, &f, -depth, -hw, -depth - 25, -neck, t);
		break;
	}
	case 3: { /* cul-de-sac: a long corridor closed at the far end */
		double half = world_rng_uniform(r, 50, 70) / 2, len = world_rng_uniform(r, 120, 180);
		fwall(w, &f, 0, -half - t, 0, half + t, t);
		fwall(w, &f, -len, half, 0, half, t);
		fwall(w, &f, -len, -half, 0, -half, t);
		break;
	}
	default: { /* horseshoe: an arc of 10 walls, open toward the start */
		double rad = world_rng_uniform(r, 60, 90), span = world_rng_uniform(r, 110, 140);
		for (int k = 0; k < 10; k++) {
			double a0 = (-span + 2 * span * k / 10) * GEOM_DEG,
				   a1 = (-span + 2 * span * (k + 1) / 10) * GEOM_DEG;
			fwall(w, &f, rad * cos(a0) - rad, rad * sin(a0), rad * cos(a1) - rad, rad * sin(a1), t);
		}
		break;
	}
	}
}

/* Level 7: a room whose door is behind the start (the goal is outside, ahead), or a small
 * maze of 4 x 3 cells of 75-85 cm (a random spanning tree: every cell reached one way). */
static void draw_rooms(world_t *w, world_rng_t *r)
{
	double t = world_rng_uniform(r, 2, 5);
	if (world_rng_int(r, 0, 1) == 0) {
		double x0 = 100, x1 = x0 + world_rng_uniform(r, 180, 240);
		double y0 = 100, y1 = y0 + world_rng_uniform(r, 160, 220), yc = (y0 + y1) / 2;
		double door = world_rng_uniform(r, 60, 80) / 2, dy = yc + world_rng_uniform(r, -30, 30);
		start_goal(w, r, x1 - 50, yc + world_rng_uniform(r, -30, 30),
		           x1 + world_rng_uniform(r, 70, 110), yc + world_rng_uniform(r, -40, 40));
		add_wall(w, x1, y0, x1, y1, t); /* the front wall, toward the goal */
		add_wall(w, x0, y1, x1, y1, t);
		add_wall(w, x0, y0, x1, y0, t);
		add_wall(w, x0, y0, x0, dy - door, t); /* the back wall, with the door */
		add_wall(w, x0, dy + door, x0, y1, t);
		return;
	}
	enum { NX = 4, NY = 3 };
	double cell = world_rng_uniform(r, 75, 85);
	/* open[k]: bit 0 the wall to the right of cell k is open, bit 1 the wall above it. */
	unsigned char open[NX * NY] = { 0 }, seen[NX * NY] = { 0 };
	int stack[NX * NY], top = 0;
	stack[top++] = 0;
	seen[0] = 1;
	while (top > 0) {
		int k = stack[top - 1], cx = k % NX, cy = k / NX, nb[4], nn = 0;
		if (cx > 0 && !seen[k - 1])
			nb[nn++] = k - 1;
		if (cx < NX - 1 && !seen[k + 1])
			nb[nn++] = k + 1;
		if (cy > 0 && !seen[k - NX])
			nb[nn++] = k - NX;
		if (cy < NY - 1 && !seen[k + NX])
			nb[nn++] = k + NX;
		if (nn == 0) {
			top--;
			continue;
		}
		int m = nb[world_rng_int(r, 0, nn - 1)];
		int lo = m < k ? m : k;
		open[lo] |= (m - k == 1 || k - m == 1) ? 1 : 2;
		seen[m] = 1;
		stack[top++] = m;
	}
	double ox = 40, oy = 60;
	for (int k = 0; k < NX * NY; k++) {
		int cx = k % NX, cy = k / NX;
		double x = ox + cx * cell, y = oy + cy * cell;
		if (cx < NX - 1 && !(open[k] & 1))
			add_wall(w, x + cell, y, x + cell, y + cell, t);
		if (cy < NY - 1 && !(open[k] & 2))
			add_wall(w, x, y + cell, x + cell, y + cell, t);
	}
	add_wall(w, ox, oy, ox + NX * cell, oy, t);
	add_wall(w, ox, oy + NY * cell, ox + NX * cell, oy + NY * cell, t);
	add_wall(w, ox, oy, ox, oy + NY * cell, t);
	add_wall(w, ox + NX * cell, oy, ox + NX * cell, oy + NY * cell, t);
	int sy = world_rng_int(r, 0, NY - 1), gyc = world_rng_int(r, 0, NY - 1);
	start_goal(w, r, ox + cell / 2, oy + (sy + 0.5) * cell, ox + (NX - 0.5) * cell,
	           oy + (gyc + 0.5) * cell);
}

/* Level 8: no path: the goal inside a closed ring (four walls, or posts closer than the
 * body), a few obstacles of level 2 on the way. */
static void draw_enclosed(world_t *w, world_rng_t *r)
{
	double gx = world_rng_uniform(r, 320, 360), gy = world_rng_uniform(r, 120, 180);
	start_goal(w, r, 40, world_rng_uniform(r, 100, 200), gx, gy);
	double half = world_rng_uniform(r, 40, 70), t = world_rng_uniform(r, 2, 5);
	if (world_rng_int(r, 0, 1) == 0) {
		frame_t f = frame(gx, gy, world_rng_uniform(r, 0, 90));
		fwall(w, &f, -half, -half, half, -half, t);
		fwall(w, &f, half, -half, half, half, t);
		fwall(w, &f, half, half, -half, half, t);
		fwall(w, &f, -half, half, -half, -half, t);
	} else {
		double pr = world_rng_uniform(r, 6, 10);
		int n = (int)ceil(2 * GEOM_PI * half / (2 * pr + 15)); /* gaps below 15 cm */
		for (int k = 0; k < n; k++) {
			double a = 2 * GEOM_PI * k / n;
			world_add_circle(w, q(gx + half * cos(a)), q(gy + half * sin(a)), q(pr));
		}
	}
	int extra = world_rng_int(r, 2, 4);
	for (int k = 0; k < extra; k++) {
		double cx = world_rng_uniform(r, 120, 250), cy = world_rng_uniform(r, 60, 240);
		int idx = world_add_circle(w, q(cx), q(cy), q(world_rng_uniform(r, 10, 25)));
		level_t lv = { 420, 300, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 45 };
		if (idx >= 0 && !fits(w, idx, &lv, -10, -10))
			w->n_obstacles--;
	}
}

static void draw_structured(world_t *w, world_rng_t *r, int level)
{
	w->n_obstacles = 0;
	switch (level) {
	case 4:
		draw_dense(w, r);
		break;
	case 5:
		draw_walls(w, r);
		break;
	case 6:
		draw_trap(w, r);
		break;
	case 7:
		draw_rooms(w, r);
		break;
	default:
		draw_enclosed(w, r);
		break;
	}
}

/* Fills w, named name, with the first world drawn from the stream of stream_seed that has a
 * path (and start and goal clear); field: a field, else a level's world. Level 4-8 worlds
 * (lv NULL, structured > 0) are built by draw_structured(); level 8 wants no path. */
static int generate_structured(world_t *w, const char *name, uint64_t stream_seed, int level)
{
	world_free(w);
	world_init(w, name);
	world_rng_t r;
	world_rng_seed(&r, stream_seed);
	for (int attempt = 0; attempt < WORLD_GEN_ATTEMPTS; attempt++) {
		draw_structured(w, &r, level);
		world_reindex(w);
		path_result_t p;
		path_status_t st = path_shortest(w, &p);
		path_free(&p);
		if (st == (level == WORLD_GEN_LEVEL_NO_PATH ? PATH_NONE : PATH_OK) &&
		    world_check(w, NULL, 0) == 0)
			return 0;
	}
	return -1;
}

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
	level_t lv = levels[WORLD_GEN_LEVEL_RANDOM_MAX - 1];
	lv.w = lv.h = round(100.0 * sqrt((double)n));
	lv.n_min = lv.n_max = n;
	lv.on_line = 0;
	char name[64];
	snprintf(name, sizeof name, "gen-F%d-s%llu", n, (unsigned long long)seed);
	if (generate(w, name, seed ^ (0x9E6C63D0676A9A99ull * (uint64_t)n), &lv, 1) == 0)
		return 0;
	return world_errorf(err, errlen, "world_generate_field", 0,
	                    "no feasible field for seed %llu, %d obstacles", (unsigned long long)seed,
	                    n);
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
	uint64_t stream = seed ^ (0xD1B54A32D192ED03ull * (uint64_t)level);
	if (level > WORLD_GEN_LEVEL_RANDOM_MAX ? generate_structured(w, name, stream, level) == 0
	                                       : generate(w, name, stream, &levels[level - 1], 0) == 0)
		return 0;
	return world_errorf(err, errlen, "world_generate", 0,
	                    "no feasible world for seed %llu level %d", (unsigned long long)seed,
	                    level);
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

static const level_t movers_room = {
	500, 400, 6, 10, 2, 0.60, 0.40, 10, 30, 15, 60, 0, 0, 0, 0, 45
};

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
	double d = o->kind == WORLD_CIRCLE
	                   ? geom_point_seg_dist(geom_v(o->cx, o->cy), c->a, c->b, NULL) - o->r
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
				p[0] = geom_v(world_rng_uniform(r, 0, movers_room.w),
				              world_rng_uniform(r, 0, movers_room.h));
				p[1] = geom_add(p[0], geom_scale(geom_dir(world_rng_uniform(r, 0, 2 * GEOM_PI)),
				                                 world_rng_uniform(r, 100, 300)));
			}
			if (world_rng_uniform(r, 0, 1) < 0.3) {
				geom_vec_t d = geom_sub(p[1], p[0]);
				double bend = atan2(d.y, d.x) + world_rng_uniform(r, -60, 60) * GEOM_DEG;
				p[2] = geom_add(p[1], geom_scale(geom_dir(bend), world_rng_uniform(r, 50, 150)));
				np = 3;
			}
			if (world_rng_uniform(r, 0, 1) < 0.5) { /* either end may be where it starts */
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
	return world_errorf(err, errlen, "world_generate", 0,
	                    "no feasible world for seed %llu level %d", (unsigned long long)seed,
	                    WORLD_GEN_LEVEL_MOVERS);
}
