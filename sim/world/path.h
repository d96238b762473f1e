/*
 * path.h: the shortest collision-free path of the robot's body (a disc of radius body_r)
 * through a world, from the start to the goal point itself (not to the tolerance circle:
 * the figure is a property of the world alone, and robotsim's ratio = path_cm / shortest_cm
 * can therefore dip below 1 by at most goal_tol / shortest_cm).
 *
 * Method: exact tangent visibility graph + Dijkstra. The body is shrunk to a point and
 * every obstacle grown by body_r: a circle (c, r) becomes the disc (c, r + body_r); a
 * box or wall (a convex polygon) becomes its Minkowski sum with a disc, whose boundary is
 * the polygon's edges pushed out by body_r joined by arcs of radius body_r around its
 * vertices. A shortest path in the plane minus such shapes is made of straight segments
 * tangent to those discs and arcs along them, so the graph holds:
 *   - the segment start-goal, if free;
 *   - the tangents from start and goal to every disc;
 *   - the four common tangents of every pair of discs of different obstacles;
 *   - the pushed-out edges of every polygon;
 *   - the arcs between neighbouring tangent points on each disc (for a vertex disc only
 *     within the vertex's outward cone, where the disc is the grown polygon's boundary);
 * each kept only when it stays clear of every grown obstacle (distance >= its growth
 * minus PATH_EPS_CM, computed exactly in geom.h), so obstacles may overlap freely.
 * The length is exact up to rounding (tested against closed forms to 1e-6 cm); there is
 * no polygonisation error. The polyline returned for drawing follows arcs in steps of at
 * most PATH_ARC_STEP_DEG by circumscribed pieces, each tangent to its disc: it never cuts
 * into a grown obstacle, and is longer than the true path by at most 0.07 %.
 *
 * Cost: D discs (one per circle, four per box or wall) give O(D²) tangents, each checked
 * against the obstacles near it (world_index.h): 10 obstacles take 1 ms on a PC, 100 take
 * 45 ms, 300 a third of a second, 1,000 five seconds.
 *
 * Big worlds (more than PATH_EXACT_MAX_OBSTACLES) use the corridor method, still exact:
 *   1. an occupancy grid (path_grid.h) of cells of about half the body radius, where a cell
 *      is blocked only when it lies wholly inside a grown obstacle: a relaxation, so when it
 *      has no route from start to goal there is no path (PATH_NONE is exact);
 *   2. its A* route, pulled taut, picks the obstacles within PATH_CORRIDOR_CM of it;
 *   3. the exact planner runs over those obstacles alone. Leaving obstacles out can only
 *      shorten the shortest path, so when that path is also clear of every obstacle of the
 *      world it is the world's shortest path. Otherwise the obstacles near each piece that
 *      is not clear join the set and step 3 runs again.
 * When that takes more than max_rounds rounds or the set more than max_obstacles obstacles
 * (pathological worlds; not seen in the generated ones nor in maps), the result is a route
 * through the grid's free cells pulled taut against the real obstacles: collision-free, at
 * least the true length, with lower_cm (the last round's length) below it, so the error is
 * bounded by length_cm - lower_cm, and method says which it is.
 */
#ifndef PATH_H
#define PATH_H

#include "world/world.h"

#define PATH_EPS_CM                 1e-6  /* contact tolerance: a path may touch a grown obstacle */
#define PATH_ARC_STEP_DEG           5.0   /* arc sampling of the drawing polyline */
#define PATH_MIN_BODY_CM            1e-3  /* smaller bodies (a point robot) are planned as this */
#define PATH_EXACT_MAX_OBSTACLES    100   /* more: the corridor method (faster from here on) */
#define PATH_CORRIDOR_CM            100.0 /* obstacles this near the route are planned over */
#define PATH_CORRIDOR_MAX_ROUNDS    16
#define PATH_CORRIDOR_MAX_OBSTACLES 3000
#define PATH_GRID_MAX_CELLS         4000000L /* the grid's cells grow past body_r/2 beyond this */

typedef enum {
	PATH_OK = 0,
	PATH_NONE = 1,          /* start and goal are clear, but nothing joins them */
	PATH_START_BLOCKED = 2, /* the body overlaps an obstacle at the start */
	PATH_GOAL_BLOCKED = 3,  /* ... at the goal */
	PATH_NO_MEMORY = 4
} path_status_t;

typedef enum {
	PATH_METHOD_AUTO = 0, /* options: exact up to PATH_EXACT_MAX_OBSTACLES, else corridor */
	PATH_METHOD_EXACT,    /* the tangent graph over every obstacle */
	PATH_METHOD_CORRIDOR, /* the tangent graph over the obstacles near a grid route (exact) */
	PATH_METHOD_GRID      /* a collision-free grid route: an upper bound (see lower_cm) */
} path_method_t;

typedef struct {
	path_method_t method; /* AUTO; EXACT, CORRIDOR or GRID to force one (tests) */
	int max_rounds;       /* corridor rounds before the grid route is used */
	int max_obstacles;    /* corridor set size before the grid route is used */
} path_options_t;

typedef struct {
	path_status_t status;
	double length_cm;   /* PATH_OK: the shortest length; otherwise INFINITY */
	geom_vec_t *points; /* PATH_OK: the path as a polyline (malloc'd; path_free()) */
	int n_points;
	int n_nodes, n_edges; /* size of the (last) graph searched (for the curious) */
	path_method_t method; /* the method that gave the result */
	/* the shortest path is at least this long (= length_cm unless method is PATH_METHOD_GRID) */
	double lower_cm;
	int rounds;       /* corridor rounds run */
	int n_considered; /* obstacles the last exact plan looked at */
	double grid_cm;   /* cell side of the grid, when one was used */
} path_result_t;

/* Shortest path of the body (radius w->body_r) from w's start to its goal; fills *out
 * (release it with path_free()) and returns out->status. */
path_status_t path_shortest(const world_t *w, path_result_t *out);
/* The same between any two points for a body of radius body_r (at least PATH_MIN_BODY_CM). */
path_status_t path_between(const world_t *w, geom_vec_t from, geom_vec_t to, double body_r,
                           path_result_t *out);
/* As path_between() with options (NULL: the defaults). */
path_status_t path_plan(const world_t *w, geom_vec_t from, geom_vec_t to, double body_r,
                        const path_options_t *opt, path_result_t *out);
/* The default options: AUTO, PATH_CORRIDOR_MAX_ROUNDS, PATH_CORRIDOR_MAX_OBSTACLES. */
void path_default_options(path_options_t *opt);
/* "exact", "corridor", "grid" ("auto" for the option). */
const char *path_method_name(path_method_t m);
/* Frees the polyline of r (safe on a zeroed or already freed result). */
void path_free(path_result_t *r);
/* "ok", "no path", "start blocked", "goal blocked", "out of memory". */
const char *path_status_name(path_status_t s);

#endif
