/*
 * path_grid.c: the planner's occupancy grid, its A* route and line of sight (path_grid.h).
 *
 * Marking: each obstacle visits only the cells near it, row by row within the x-range its
 * grown shape can reach on that row, so a long slanted wall costs its area, not its bounding
 * box's. A cell is INSIDE when its centre is deeper than h/√2 (its half diagonal) inside one
 * grown obstacle: the distance to an obstacle changes by at most the distance moved, so then
 * every point of the cell is inside. Likewise a centre that clears everything by h/√2 makes
 * the cell FREE. Cells covered only by the union of several obstacles stay NEAR: the grid
 * never claims more than it knows.
 */
#include "world/path_grid.h"

#include <stdlib.h>
#include <string.h>

#include "world/world_query.h"

#define SQRT_HALF   0.70710678118654752440
#define CELL_MIN_CM 0.5 /* finer cells than this are pointless for a route */

void path_grid_free(path_grid_t *g)
{
	free(g->state);
	memset(g, 0, sizeof *g);
}

static int clampi(long v, int lo, int hi)
{
	return v < lo ? lo : v > hi ? hi : (int)v;
}

static int cell_x(const path_grid_t *g, double x)
{
	return clampi((long)floor((x - g->x0) / g->h), 0, g->nx - 1);
}

static int cell_y(const path_grid_t *g, double y)
{
	return clampi((long)floor((y - g->y0) / g->h), 0, g->ny - 1);
}

/* The x-range of the convex polygon v[0..n-1] within the strip ylo <= y <= yhi; 0 if none. */
static int poly_strip(const geom_vec_t *v, int n, double ylo, double yhi, double *xlo, double *xhi)
{
	double lo = INFINITY, hi = -INFINITY;
	for (int k = 0; k < n; k++) {
		geom_vec_t a = v[k], b = v[(k + 1) % n];
		if (a.y >= ylo && a.y <= yhi) {
			lo = fmin(lo, a.x);
			hi = fmax(hi, a.x);
		}
		double ys[2] = { ylo, yhi };
		for (int s = 0; s < 2; s++)
			if ((a.y - ys[s]) * (b.y - ys[s]) < 0.0) {
				double x = a.x + (b.x - a.x) * (ys[s] - a.y) / (b.y - a.y);
				lo = fmin(lo, x);
				hi = fmax(hi, x);
			}
	}
	*xlo = lo;
	*xhi = hi;
	return lo <= hi;
}

static void mark_obstacle(path_grid_t *g, const world_obstacle_t *o, double body_r, double eps)
{
	double reach = body_r + g->h, half_diag = g->h * SQRT_HALF;
	int j0 = cell_y(g, o->bb[1] - reach), j1 = cell_y(g, o->bb[3] + reach);
	for (int j = j0; j <= j1; j++) {
		double yc = g->y0 + (j + 0.5) * g->h, xlo, xhi;
		if (o->kind == WORLD_CIRCLE) {
			double dy = fabs(yc - o->cy), rr = o->r + reach;
			if (dy > rr)
				continue;
			double half = sqrt(rr * rr - dy * dy);
			xlo = o->cx - half;
			xhi = o->cx + half;
		} else {
			if (!poly_strip(o->v, o->n, yc - reach, yc + reach, &xlo, &xhi))
				continue;
			xlo -= reach;
			xhi += reach;
		}
		unsigned char *row = g->state + (size_t)j * (size_t)g->nx;
		for (int i = cell_x(g, xlo), i1 = cell_x(g, xhi); i <= i1; i++) {
			if (row[i] == PATH_CELL_INSIDE)
				continue;
			double s = world_obstacle_sdist(o, g->x0 + (i + 0.5) * g->h, yc);
			if (s + half_diag < body_r - eps)
				row[i] = PATH_CELL_INSIDE;
			else if (s < body_r + half_diag)
				row[i] = PATH_CELL_NEAR;
		}
	}
}

int path_grid_build(path_grid_t *g, const world_t *w, double body_r, double eps_cm, geom_vec_t from,
                    geom_vec_t to, long max_cells)
{
	memset(g, 0, sizeof *g);
	double bb[4];
	world_bounds(w, bb);
	bb[0] = fmin(bb[0], fmin(from.x, to.x));
	bb[1] = fmin(bb[1], fmin(from.y, to.y));
	bb[2] = fmax(bb[2], fmax(from.x, to.x));
	bb[3] = fmax(bb[3], fmax(from.y, to.y));
	/* A margin of body_r + 2 cells: the shortest path never needs to go further out (the
	 * band just outside the obstacles' bounds grown by body_r is free). */
	double h = fmax(0.5 * body_r, CELL_MIN_CM);
	for (;;) {
		double m = body_r + 2.0 * h;
		double cw = bb[2] - bb[0] + 2.0 * m, ch = bb[3] - bb[1] + 2.0 * m;
		double cells = ceil(cw / h) * ceil(ch / h);
		if (cells <= (double)max_cells) {
			g->h = h;
			g->x0 = bb[0] - m;
			g->y0 = bb[1] - m;
			g->nx = (int)ceil(cw / h);
			g->ny = (int)ceil(ch / h);
			break;
		}
		h = fmax(h * 1.01, sqrt(cw * ch / (double)max_cells));
	}
	return path_grid_build_like(g, g, w, body_r, eps_cm);
}

int path_grid_build_like(path_grid_t *g, const path_grid_t *like, const world_t *w, double body_r,
                         double eps_cm)
{
	path_grid_t cells = *like;
	cells.state = calloc((size_t)cells.nx * (size_t)cells.ny, 1);
	*g = cells;
	if (!g->state)
		return -1;
	for (int i = 0; i < w->n_obstacles; i++)
		mark_obstacle(g, &w->obs[i], body_r, eps_cm);
	return 0;
}

/* ---------------------------------------------------------------- A* */

typedef struct {
	float f;
	int cell;
} open_t;

typedef struct {
	open_t *a;
	size_t n, cap;
} heap_t;

static int heap_push(heap_t *h, open_t it)
{
	if (h->n == h->cap) {
		size_t cap = h->cap ? 2 * h->cap : 4096;
		open_t *a = realloc(h->a, cap * sizeof *a);
		if (!a)
			return -1;
		h->a = a;
		h->cap = cap;
	}
	size_t i = h->n++;
	while (i > 0) {
		size_t p = (i - 1) / 2;
		if (h->a[p].f <= it.f)
			break;
		h->a[i] = h->a[p];
		i = p;
	}
	h->a[i] = it;
	return 0;
}

static open_t heap_pop(heap_t *h)
{
	open_t top = h->a[0], last = h->a[--h->n];
	size_t i = 0;
	for (;;) {
		size_t c = 2 * i + 1;
		if (c >= h->n)
			break;
		if (c + 1 < h->n && h->a[c + 1].f < h->a[c].f)
			c++;
		if (last.f <= h->a[c].f)
			break;
		h->a[i] = h->a[c];
		i = c;
	}
	if (h->n > 0)
		h->a[i] = last;
	return top;
}

/* Octile distance in cells, a little inflated so that ties go towards the goal. */
static float octile(int dx, int dy)
{
	dx = abs(dx);
	dy = abs(dy);
	int lo = dx < dy ? dx : dy, hi = dx < dy ? dy : dx;
	return (float)((hi - lo + 1.41421356 * lo) * (1.0 + 1.0 / 1024.0));
}

/* A* over the grid's cells: the goal, the arrays per cell and the open list. */
typedef struct {
	const path_grid_t *g;
	int limit;           /* cells of this state or above are closed */
	int goal, tx, ty;    /* the goal's cell, and its column and row */
	float *cost;         /* the cost so far of each cell (INFINITY: not reached) */
	int *parent;         /* the cell each was reached from (-1: the start) */
	unsigned char *done; /* settled */
	heap_t open;
} astar_t;

/* Opens the neighbours of cell c that a cheaper way reaches (8 of them, no corner
 * cutting). 0, or -1 out of memory. */
static int expand_cell(astar_t *astar, int cell)
{
	static const int dx[8] = { 1, -1, 0, 0, 1, 1, -1, -1 }, dy[8] = { 0, 0, 1, -1, 1, -1, 1, -1 };
	const path_grid_t *g = astar->g;
	int cx = cell % g->nx, cy = cell / g->nx;
	int ok[4] = { 0, 0, 0, 0 };
	for (int k = 0; k < 8; k++) {
		int x = cx + dx[k], y = cy + dy[k];
		int next = y * g->nx + x;
		int allowed = x >= 0 && y >= 0 && x < g->nx && y < g->ny &&
		              (g->state[next] < astar->limit || next == astar->goal);
		if (k < 4) {
			ok[k] = allowed;
		} else if (!(ok[dx[k] > 0 ? 0 : 1] && ok[dy[k] > 0 ? 2 : 3])) {
			continue; /* no corner cutting: both straight neighbours must be open */
		}
		if (!allowed || astar->done[next])
			continue;
		float next_cost = astar->cost[cell] + (k < 4 ? 1.0f : 1.41421356f);
		if (next_cost < astar->cost[next]) {
			astar->cost[next] = next_cost;
			astar->parent[next] = cell;
			if (heap_push(&astar->open,
			              (open_t){ next_cost + octile(astar->tx - x, astar->ty - y), next }) < 0)
				return -1;
		}
	}
	return 0;
}

/* A* from the start cell (column sx, row sy) until the goal is settled: 1 found, 0 no
 * route, -1 out of memory. */
static int find_route(astar_t *astar, int start, int sx, int sy)
{
	size_t n = (size_t)astar->g->nx * (size_t)astar->g->ny;
	for (size_t i = 0; i < n; i++)
		astar->cost[i] = INFINITY;
	astar->cost[start] = 0.0f;
	astar->parent[start] = -1;
	if (heap_push(&astar->open, (open_t){ octile(astar->tx - sx, astar->ty - sy), start }) < 0)
		return -1;
	while (astar->open.n > 0) {
		int cell = heap_pop(&astar->open).cell;
		if (astar->done[cell])
			continue;
		astar->done[cell] = 1;
		if (cell == astar->goal)
			return 1;
		if (expand_cell(astar, cell) < 0)
			return -1;
	}
	return 0;
}

/* The route's points into *pts: from, the centres of the cells strictly between, to.
 * Returns their count, or -1 out of memory. */
static int route_points(const astar_t *astar, int start, geom_vec_t from, geom_vec_t to,
                        geom_vec_t **pts)
{
	const path_grid_t *g = astar->g;
	int count = 1;
	for (int c = astar->goal; c != start; c = astar->parent[c])
		count++;
	geom_vec_t *points = malloc((size_t)(count + 1) * sizeof *points);
	if (!points)
		return -1;
	int k = count;
	points[k] = to;
	for (int c = astar->parent[astar->goal]; k > 1 && c != start && c >= 0; c = astar->parent[c])
		points[--k] = geom_v(g->x0 + (c % g->nx + 0.5) * g->h, g->y0 + (c / g->nx + 0.5) * g->h);
	points[--k] = from;
	/* k is 0 now unless start == goal (count 1): then the route is from, to. */
	if (k > 0)
		memmove(points, points + k, (size_t)(count + 1 - k) * sizeof *points);
	*pts = points;
	return count + 1 - k;
}

int path_grid_route(const path_grid_t *g, int limit, geom_vec_t from, geom_vec_t to,
                    geom_vec_t **pts)
{
	*pts = NULL;
	size_t n = (size_t)g->nx * (size_t)g->ny;
	int sx = cell_x(g, from.x), sy = cell_y(g, from.y), tx = cell_x(g, to.x), ty = cell_y(g, to.y);
	int start = sy * g->nx + sx;
	astar_t astar = {
		.g = g,
		.limit = limit,
		.goal = ty * g->nx + tx,
		.tx = tx,
		.ty = ty,
		.cost = malloc(n * sizeof(float)),
		.parent = malloc(n * sizeof(int)),
		.done = calloc(n, 1),
		.open = { NULL, 0, 0 },
	};
	int rc = -1;
	if (astar.cost && astar.parent && astar.done) {
		int found = find_route(&astar, start, sx, sy);
		if (found == 0)
			rc = 0;
		else if (found > 0)
			rc = route_points(&astar, start, from, to, pts);
	}
	free(astar.cost);
	free(astar.parent);
	free(astar.done);
	free(astar.open.a);
	return rc;
}

int path_grid_visible(const path_grid_t *g, int limit, geom_vec_t p, geom_vec_t q)
{
	/* Every cell the segment touches (a supercover walk: at an exact corner both cells
	 * beside it count). */
	int x = cell_x(g, p.x), y = cell_y(g, p.y), x1 = cell_x(g, q.x), y1 = cell_y(g, q.y);
	double ddx = q.x - p.x, ddy = q.y - p.y;
	int stx = ddx > 0 ? 1 : -1, sty = ddy > 0 ? 1 : -1;
	double tdx = ddx != 0.0 ? g->h / fabs(ddx) : INFINITY,
		   tdy = ddy != 0.0 ? g->h / fabs(ddy) : INFINITY;
	double bx = g->x0 + (x + (stx > 0)) * g->h, by = g->y0 + (y + (sty > 0)) * g->h;
	double tmx = ddx != 0.0 ? (bx - p.x) / ddx : INFINITY,
		   tmy = ddy != 0.0 ? (by - p.y) / ddy : INFINITY;
	int steps = abs(x1 - x) + abs(y1 - y);
	for (int s = 0; s <= steps + 1; s++) {
		if (g->state[(size_t)y * (size_t)g->nx + (size_t)x] >= limit)
			return 0;
		if (x == x1 && y == y1)
			return 1;
		if (tmx < tmy) {
			x += stx;
			tmx += tdx;
		} else if (tmy < tmx) {
			y += sty;
			tmy += tdy;
		} else {
			int xa = clampi(x + stx, 0, g->nx - 1), ya = clampi(y + sty, 0, g->ny - 1);
			if (g->state[(size_t)y * (size_t)g->nx + (size_t)xa] >= limit ||
			    g->state[(size_t)ya * (size_t)g->nx + (size_t)x] >= limit)
				return 0;
			x = xa;
			y = ya;
			tmx += tdx;
			tmy += tdy;
			s++;
		}
		x = clampi(x, 0, g->nx - 1);
		y = clampi(y, 0, g->ny - 1);
	}
	return x == x1 && y == y1 && g->state[(size_t)y * (size_t)g->nx + (size_t)x] < limit;
}
