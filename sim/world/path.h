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
 * against the N obstacles (bounding boxes first): 60 mixed obstacles take ~15 ms on a PC
 * (test_world_path prints the figure).
 */
#ifndef PATH_H
#define PATH_H

#include "world/world.h"

#define PATH_EPS_CM       1e-6   /* contact tolerance: a path may touch a grown obstacle */
#define PATH_ARC_STEP_DEG 5.0    /* arc sampling of the drawing polyline */
#define PATH_MIN_BODY_CM  1e-3   /* smaller bodies (a point robot) are planned as this */

typedef enum {
	PATH_OK = 0,
	PATH_NONE = 1,            /* start and goal are clear, but nothing joins them */
	PATH_START_BLOCKED = 2,   /* the body overlaps an obstacle at the start */
	PATH_GOAL_BLOCKED = 3,    /* ... at the goal */
	PATH_NO_MEMORY = 4
} path_status_t;

typedef struct {
	path_status_t status;
	double length_cm;         /* PATH_OK: the shortest length; otherwise INFINITY */
	geom_vec_t *points;       /* PATH_OK: the path as a polyline (malloc'd; path_free()) */
	int n_points;
	int n_nodes, n_edges;     /* size of the graph searched (for the curious) */
} path_result_t;

/* Shortest path of the body (radius w->body_r) from w's start to its goal; fills *out
 * (release it with path_free()) and returns out->status. */
path_status_t path_shortest(const world_t *w, path_result_t *out);
/* The same between any two points for a body of radius body_r (at least PATH_MIN_BODY_CM). */
path_status_t path_between(const world_t *w, geom_vec_t from, geom_vec_t to, double body_r,
                           path_result_t *out);
/* Frees the polyline of r (safe on a zeroed or already freed result). */
void path_free(path_result_t *r);
/* "ok", "no path", "start blocked", "goal blocked", "out of memory". */
const char *path_status_name(path_status_t s);

#endif
