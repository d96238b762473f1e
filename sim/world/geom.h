/*
 * geom.h: exact plane geometry for the simulator's world (host C, double precision):
 * points, segments, circles, convex polygons, rays, sonar sectors and circular arcs.
 *
 * Conventions: lengths in cm, angles in radians here (the world-level API in
 * world_query.h speaks degrees), counter-clockwise positive, angle 0 = +x, y up.
 * Convex polygons are given counter-clockwise, without repeating the first vertex.
 *
 * Every function is exact up to floating-point rounding: no sampling, no iteration.
 * Distances between shapes are 0 when they touch or overlap; "signed" distances are
 * negative inside (minus the depth to the nearest boundary point).
 */
#ifndef GEOM_H
#define GEOM_H

#include <math.h>

#define GEOM_PI  3.14159265358979323846
#define GEOM_DEG (GEOM_PI / 180.0) /* radians per degree */

typedef struct {
	double x, y;
} geom_vec_t;

/* Hand layout: the vector operations one a line (clang-format: four lines each). */
/* clang-format off */
static inline geom_vec_t geom_v(double x, double y) { geom_vec_t r = { x, y }; return r; }
static inline geom_vec_t geom_add(geom_vec_t a, geom_vec_t b) { return geom_v(a.x + b.x, a.y + b.y); }
static inline geom_vec_t geom_sub(geom_vec_t a, geom_vec_t b) { return geom_v(a.x - b.x, a.y - b.y); }
static inline geom_vec_t geom_scale(geom_vec_t a, double k) { return geom_v(a.x * k, a.y * k); }
static inline double geom_dot(geom_vec_t a, geom_vec_t b) { return a.x * b.x + a.y * b.y; }
static inline double geom_cross(geom_vec_t a, geom_vec_t b) { return a.x * b.y - a.y * b.x; }
static inline double geom_len(geom_vec_t a) { return hypot(a.x, a.y); }
static inline double geom_dist(geom_vec_t a, geom_vec_t b) { return hypot(a.x - b.x, a.y - b.y); }
/* Unit vector at angle a (radians). */
static inline geom_vec_t geom_dir(double a) { return geom_v(cos(a), sin(a)); }
/* clang-format on */

/* Angle a reduced to [0, 2π). */
double geom_wrap_2pi(double a);
/* Angle a reduced to (-π, π]. */
double geom_wrap_pi(double a);

/* Distance from p to segment ab (a == b allowed); *closest (may be NULL) gets the point. */
double geom_point_seg_dist(geom_vec_t p, geom_vec_t a, geom_vec_t b, geom_vec_t *closest);
/* True when closed segments ab and cd share a point. */
int geom_segs_intersect(geom_vec_t a, geom_vec_t b, geom_vec_t c, geom_vec_t d);
/* Distance between segments ab and cd (0 when they intersect). */
double geom_seg_seg_dist(geom_vec_t a, geom_vec_t b, geom_vec_t c, geom_vec_t d);

/* True when p is inside or on the convex CCW polygon v[0..n-1]. */
int geom_poly_contains(const geom_vec_t *v, int n, geom_vec_t p);
/* Signed distance from p to the convex polygon's boundary (negative inside); *closest (may
 * be NULL) gets the nearest boundary point. */
double geom_poly_sdist(const geom_vec_t *v, int n, geom_vec_t p, geom_vec_t *closest);
/* Distance from segment ab to the convex polygon (0 when they touch or overlap). */
double geom_seg_poly_dist(geom_vec_t a, geom_vec_t b, const geom_vec_t *v, int n);
/* True when that distance is less than d (the same answer, without square roots). */
int geom_seg_poly_closer(geom_vec_t a, geom_vec_t b, const geom_vec_t *v, int n, double d);

/* First point of the ray o + t·u (u a unit vector, t >= 0) in the closed disc (c, r):
 * returns 1 and *t (0 when o is inside), or 0 when the ray misses. */
int geom_ray_circle(geom_vec_t o, geom_vec_t u, geom_vec_t c, double r, double *t);
/* The same for a convex CCW polygon. */
int geom_ray_poly(geom_vec_t o, geom_vec_t u, const geom_vec_t *v, int n, double *t);

/* A sonar sector: apex o, axis angle dir, half-angle half (0 < half < π/2), unbounded. */
typedef struct {
	geom_vec_t o;
	geom_vec_t axis, edge_l, edge_r; /* unit vectors: axis, and the two edge rays */
	double cos_half;
} geom_sector_t;

/* Builds a sector from apex, axis angle and half-angle (radians). */
geom_sector_t geom_sector(geom_vec_t o, double dir, double half);
/* True when p lies in the closed sector (the apex itself included). */
int geom_sector_contains(const geom_sector_t *s, geom_vec_t p);
/* Nearest point of the closed disc (c, r) inside the sector: returns 1 with its distance
 * from the apex in *d and the point in *pt (either may be NULL), or 0 when the disc does not
 * meet the sector. Exact: the nearest point of a convex set within a convex sector is the
 * set's own nearest point when that lies in the sector, else the first hit of an edge ray. */
int geom_sector_circle(const geom_sector_t *s, geom_vec_t c, double r, double *d, geom_vec_t *pt);
/* The same for a convex CCW polygon. */
int geom_sector_poly(const geom_sector_t *s, const geom_vec_t *v, int n, double *d, geom_vec_t *pt);

/* A circular arc: centre c, radius r > 0, from angle a0 sweeping sweep >= 0 radians CCW. */
typedef struct {
	geom_vec_t c;
	double r, a0, sweep;
} geom_arc_t;

/* True when angle a (any value) lies on the arc's angular range. */
int geom_arc_has_angle(const geom_arc_t *arc, double a);
/* Distance from p to the arc. */
double geom_arc_point_dist(const geom_arc_t *arc, geom_vec_t p);
/* Distance from segment ab to the arc (0 when they cross or touch). */
double geom_arc_seg_dist(const geom_arc_t *arc, geom_vec_t a, geom_vec_t b);
/* Distance from the arc to the convex CCW polygon (0 when they touch or overlap). */
double geom_arc_poly_dist(const geom_arc_t *arc, const geom_vec_t *v, int n);

#endif
