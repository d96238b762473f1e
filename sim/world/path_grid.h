/*
 * path_grid.h: the occupancy grid the shortest-path planner (path.h) uses on big worlds:
 * square cells of side h over the world, each marked by how the body's centre fares there.
 *
 *   PATH_CELL_INSIDE  every point of the cell is inside a grown obstacle (the body would
 *                     overlap it wherever its centre is in the cell): no free path crosses;
 *   PATH_CELL_NEAR    some point of the cell may be too close to an obstacle;
 *   PATH_CELL_FREE    the body clears everything (by at least h/√2) at the cell's centre,
 *                     so the segment between two neighbouring free centres is free.
 *
 * A route through cells that are not INSIDE is a relaxation of the real problem: every
 * collision-free path of the body crosses only such cells, so "no route" proves "no path".
 * A route through FREE cells (centre to centre) is a collision-free path.
 */
#ifndef PATH_GRID_H
#define PATH_GRID_H

#include "world/world.h"

enum { PATH_CELL_FREE = 0, PATH_CELL_NEAR = 1, PATH_CELL_INSIDE = 2 };

typedef struct {
	double x0, y0, h; /* cell (i, j) is [x0 + i h, x0 + (i+1) h] x [y0 + j h, ...] */
	int nx, ny;
	unsigned char *state; /* nx * ny cells, row j at state[j * nx] */
} path_grid_t;

/* Builds the grid of w for a body of radius body_r over the world's bounds, from and to,
 * with cells of side max(body_r / 2, just enough to stay within max_cells). A cell counts as
 * INSIDE only when it lies inside a grown obstacle by more than eps_cm. Returns 0, or -1
 * when out of memory. */
int path_grid_build(path_grid_t *g, const world_t *w, double body_r, double eps_cm, geom_vec_t from,
                    geom_vec_t to, long max_cells);
/* A grid over the same cells as like, of w's obstacles. Returns 0, or -1 (no memory). */
int path_grid_build_like(path_grid_t *g, const path_grid_t *like, const world_t *w, double body_r,
                         double eps_cm);
/* Frees the cells (safe on a zeroed grid). */
void path_grid_free(path_grid_t *g);

/* Shortest 8-connected route (no corner cutting) over cells whose state is below limit
 * (PATH_CELL_INSIDE: the relaxation, PATH_CELL_NEAR: free cells only), from the cell of
 * `from` to the cell of `to` (both always allowed). On success *pts (malloc'd) holds from,
 * the centres of the cells between, and to; returns their count. Returns 0 when no route
 * exists, -1 when out of memory. */
int path_grid_route(const path_grid_t *g, int limit, geom_vec_t from, geom_vec_t to,
                    geom_vec_t **pts);

/* Is every cell the segment pq crosses below limit? */
int path_grid_visible(const path_grid_t *g, int limit, geom_vec_t p, geom_vec_t q);

#endif
