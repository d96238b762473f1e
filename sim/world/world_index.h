/*
 * world_index.h: which obstacles of a world may matter at a place, without looking at every
 * obstacle: the one way the simulator's queries (body clearance, sonar cones, rays, the
 * planner's segments and arcs) enumerate candidate obstacles.
 *
 *   world_region_t r = world_region_sector(apex, dir, half, 400.0);
 *   world_near(w, &r, visit, &ctx);     // visit(ctx, i) for each candidate obstacle i
 *
 * A candidate is an obstacle whose bounding box (world_obstacle_t.bb) meets the region: a
 * superset of the obstacles whose shape meets it, so a query stays exact when it tests the
 * candidates' shapes itself. Every obstacle whose box meets the region is visited exactly
 * once, in no particular order; the visit function may stop the enumeration.
 *
 * Behind it is a bounding-volume hierarchy over the obstacles' boxes (docs/worlds.md says
 * why not a uniform grid): a query costs about log2(N) box tests plus the candidates near
 * the region, whatever the size of the world. world.c keeps a world's index up to date as
 * obstacles are added; obstacles added since the last rebuild are checked one by one.
 */
#ifndef WORLD_INDEX_H
#define WORLD_INDEX_H

#include "world/world.h"

/* A region to find obstacles near. Build one with the world_region_*() functions. */
typedef struct {
	int segment;   /* 1: the segment a-b grown by grow; 0: the box only */
	double box[4]; /* min x, min y, max x, max y (for a segment: its grown box) */
	geom_vec_t a, b;
	double grow;
} world_region_t;

/* Called for each candidate obstacle (its index in w->obs); nonzero stops the enumeration. */
typedef int (*world_near_fn)(void *ctx, int i);

/* The box [x0, x1] x [y0, y1] (corners in any order). */
world_region_t world_region_box(double x0, double y0, double x1, double y1);
/* The square of half-side reach around (x, y): holds every point within reach of it. */
world_region_t world_region_around(double x, double y, double reach);
/* The points within grow of segment ab (a == b allowed): boxes are tested against the
 * segment itself, not only against its bounding box. */
world_region_t world_region_segment(geom_vec_t a, geom_vec_t b, double grow);
/* The ray from o along angle dir (radians) up to length len, grown by grow. */
world_region_t world_region_ray(geom_vec_t o, double dir, double len, double grow);
/* The bounding box of the circular sector of apex o, axis angle dir, half-angle half
 * (radians, 0..π) and radius reach: holds every point of the cone within reach of o. */
world_region_t world_region_sector(geom_vec_t o, double dir, double half, double reach);

/* Visits every obstacle of w whose bounding box meets the region (see the top). Returns 1
 * when fn stopped the enumeration, else 0. */
int world_near(const world_t *w, const world_region_t *r, world_near_fn fn, void *ctx);
/* True when obstacle o's bounding box meets the region. */
int world_region_meets(const world_region_t *r, const double bb[4]);

/* ---- the index itself (world.c keeps one per world; the planner builds its own) ---- */

typedef struct world_index world_index_t;

/* Builds an index over the bounding boxes of obs[0..n-1]; NULL when out of memory. */
world_index_t *world_index_build(const world_obstacle_t *obs, int n);
/* Frees it (NULL is fine). */
void world_index_free(world_index_t *ix);
/* Visits the indexed obstacles whose boxes meet r, as world_near(); returns 1 if stopped. */
int world_index_query(const world_index_t *ix, const world_region_t *r, world_near_fn fn,
                      void *ctx);
/* Bounding box of everything indexed (all zero when empty). */
void world_index_bounds(const world_index_t *ix, double bb[4]);
/* Bytes the index holds, for the curious. */
size_t world_index_bytes(const world_index_t *ix);

#endif
