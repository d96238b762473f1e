/*
 * geom.c: the primitives of geom.h.
 *
 * Polygons are convex and CCW, so "inside" is "left of (or on) every edge" and the outward
 * normal of edge a->b is (e.y, -e.x) with e = b - a. Ray clipping against a polygon is
 * Cyrus-Beck (one half-plane per edge). Nearest-point-in-sector is exact by convexity (see
 * geom_sector_circle() in geom.h). Arc distances enumerate the few places a minimum can be
 * (endpoints of either shape, the foot of the perpendicular from the centre, crossings).
 */
#include "world/geom.h"

#include <stddef.h>

#define TWO_PI    (2.0 * GEOM_PI)
/* Angular slack (radians) when testing whether an angle lies on an arc. */
#define ANGLE_EPS 1e-12

double geom_wrap_2pi(double a)
{
	double r = fmod(a, TWO_PI);
	if (r < 0.0)
		r += TWO_PI;
	if (r >= TWO_PI) /* fmod of a tiny negative number rounds up to 2π */
		r = 0.0;
	return r;
}

double geom_wrap_pi(double a)
{
	double r = geom_wrap_2pi(a);
	return r > GEOM_PI ? r - TWO_PI : r;
}

double geom_point_seg_dist(geom_vec_t p, geom_vec_t a, geom_vec_t b, geom_vec_t *closest)
{
	geom_vec_t e = geom_sub(b, a);
	double ee = geom_dot(e, e);
	double t = ee > 0.0 ? geom_dot(geom_sub(p, a), e) / ee : 0.0;
	if (t < 0.0)
		t = 0.0;
	else if (t > 1.0)
		t = 1.0;
	geom_vec_t q = geom_add(a, geom_scale(e, t));
	if (closest)
		*closest = q;
	return geom_dist(p, q);
}

/* Sign of the turn a->b->c: +1 left, -1 right, 0 collinear. */
static int orient(geom_vec_t a, geom_vec_t b, geom_vec_t c)
{
	double k = geom_cross(geom_sub(b, a), geom_sub(c, a));
	return (k > 0.0) - (k < 0.0);
}

/* For collinear a, b, p: is p within the bounding box of ab? */
static int on_span(geom_vec_t a, geom_vec_t b, geom_vec_t p)
{
	return fmin(a.x, b.x) <= p.x && p.x <= fmax(a.x, b.x) && fmin(a.y, b.y) <= p.y &&
	       p.y <= fmax(a.y, b.y);
}

int geom_segs_intersect(geom_vec_t a, geom_vec_t b, geom_vec_t c, geom_vec_t d)
{
	int o1 = orient(a, b, c), o2 = orient(a, b, d);
	int o3 = orient(c, d, a), o4 = orient(c, d, b);
	if (o1 != o2 && o3 != o4)
		return 1;
	return (o1 == 0 && on_span(a, b, c)) || (o2 == 0 && on_span(a, b, d)) ||
	       (o3 == 0 && on_span(c, d, a)) || (o4 == 0 && on_span(c, d, b));
}

double geom_seg_seg_dist(geom_vec_t a, geom_vec_t b, geom_vec_t c, geom_vec_t d)
{
	if (geom_segs_intersect(a, b, c, d))
		return 0.0;
	double m = geom_point_seg_dist(a, c, d, NULL);
	m = fmin(m, geom_point_seg_dist(b, c, d, NULL));
	m = fmin(m, geom_point_seg_dist(c, a, b, NULL));
	return fmin(m, geom_point_seg_dist(d, a, b, NULL));
}

int geom_poly_contains(const geom_vec_t *v, int n, geom_vec_t p)
{
	for (int i = 0; i < n; i++) {
		geom_vec_t a = v[i], b = v[(i + 1) % n];
		if (geom_cross(geom_sub(b, a), geom_sub(p, a)) < 0.0)
			return 0;
	}
	return n > 0;
}

double geom_poly_sdist(const geom_vec_t *v, int n, geom_vec_t p, geom_vec_t *closest)
{
	double best = INFINITY;
	for (int i = 0; i < n; i++) {
		geom_vec_t q;
		double d = geom_point_seg_dist(p, v[i], v[(i + 1) % n], &q);
		if (d < best) {
			best = d;
			if (closest)
				*closest = q;
		}
	}
	return geom_poly_contains(v, n, p) ? -best : best;
}

double geom_seg_poly_dist(geom_vec_t a, geom_vec_t b, const geom_vec_t *v, int n)
{
	if (geom_poly_contains(v, n, a) || geom_poly_contains(v, n, b))
		return 0.0;
	double best = INFINITY;
	for (int i = 0; i < n && best > 0.0; i++)
		best = fmin(best, geom_seg_seg_dist(a, b, v[i], v[(i + 1) % n]));
	return best;
}

/* Squared distance from p to segment ab. */
static double point_seg_dist2(geom_vec_t p, geom_vec_t a, geom_vec_t b)
{
	geom_vec_t e = geom_sub(b, a), w = geom_sub(p, a);
	double ee = geom_dot(e, e), t = ee > 0.0 ? geom_dot(w, e) / ee : 0.0;
	t = t < 0.0 ? 0.0 : t > 1.0 ? 1.0 : t;
	geom_vec_t q = geom_sub(w, geom_scale(e, t));
	return geom_dot(q, q);
}

int geom_seg_poly_closer(geom_vec_t a, geom_vec_t b, const geom_vec_t *v, int n, double d)
{
	if (!(d > 0.0))
		return 0;
	if (geom_poly_contains(v, n, a) || geom_poly_contains(v, n, b))
		return 1;
	double d2 = d * d;
	for (int i = 0; i < n; i++) {
		geom_vec_t c = v[i], e = v[(i + 1) % n];
		if (geom_segs_intersect(a, b, c, e) || point_seg_dist2(a, c, e) < d2 ||
		    point_seg_dist2(b, c, e) < d2 || point_seg_dist2(c, a, b) < d2)
			return 1;
	}
	return 0;
}

int geom_ray_circle(geom_vec_t o, geom_vec_t u, geom_vec_t c, double r, double *t)
{
	geom_vec_t w = geom_sub(o, c);
	double cc = geom_dot(w, w) - r * r;
	if (cc <= 0.0) {
		*t = 0.0;
		return 1;
	}
	double b = geom_dot(u, w);
	double disc = b * b - cc;
	if (disc < 0.0 || b > 0.0) /* misses, or the disc is behind the apex */
		return 0;
	/* The nearer root, written to avoid cancellation: t = cc / (-b + sqrt(disc)). */
	*t = cc / (-b + sqrt(disc));
	return 1;
}

int geom_ray_poly(geom_vec_t o, geom_vec_t u, const geom_vec_t *v, int n, double *t)
{
	double t_in = 0.0, t_out = INFINITY;
	for (int i = 0; i < n; i++) {
		geom_vec_t a = v[i], e = geom_sub(v[(i + 1) % n], a);
		geom_vec_t nrm = geom_v(e.y, -e.x);         /* outward normal */
		double num = geom_dot(nrm, geom_sub(o, a)); /* > 0: o outside this edge */
		double den = geom_dot(nrm, u);
		if (den == 0.0) {
			if (num > 0.0)
				return 0;
		} else if (den < 0.0) {
			t_in = fmax(t_in, -num / den);
		} else {
			t_out = fmin(t_out, -num / den);
		}
		if (t_in > t_out)
			return 0;
	}
	*t = t_in;
	return n > 0;
}

geom_sector_t geom_sector(geom_vec_t o, double dir, double half)
{
	geom_sector_t s;
	s.o = o;
	s.axis = geom_dir(dir);
	s.edge_l = geom_dir(dir + half);
	s.edge_r = geom_dir(dir - half);
	s.cos_half = cos(half);
	return s;
}

int geom_sector_contains(const geom_sector_t *s, geom_vec_t p)
{
	geom_vec_t w = geom_sub(p, s->o);
	double l = geom_len(w);
	/* Relative slack so that a point computed on an edge ray counts as inside. */
	return l == 0.0 || geom_dot(w, s->axis) >= l * (s->cos_half - 1e-12);
}

/* Keeps the nearer of a candidate hit at distance t along unit ray u. */
static void keep_edge_hit(const geom_sector_t *s, geom_vec_t u, int hit, double t, double *best,
                          geom_vec_t *best_pt)
{
	if (hit && t < *best) {
		*best = t;
		*best_pt = geom_add(s->o, geom_scale(u, t));
	}
}

static int sector_result(double best, geom_vec_t pt, double *d, geom_vec_t *out)
{
	if (!isfinite(best))
		return 0;
	if (d)
		*d = best;
	if (out)
		*out = pt;
	return 1;
}

int geom_sector_circle(const geom_sector_t *s, geom_vec_t c, double r, double *d, geom_vec_t *pt)
{
	geom_vec_t oc = geom_sub(c, s->o);
	double l = geom_len(oc);
	if (l <= r)
		return sector_result(0.0, s->o, d, pt);
	/* The disc's nearest point lies on the line to its centre. */
	geom_vec_t near = geom_add(s->o, geom_scale(oc, (l - r) / l));
	if (geom_sector_contains(s, c))
		return sector_result(l - r, near, d, pt);
	double best = INFINITY, t;
	geom_vec_t best_pt = s->o;
	int hit = geom_ray_circle(s->o, s->edge_l, c, r, &t);
	keep_edge_hit(s, s->edge_l, hit, t, &best, &best_pt);
	hit = geom_ray_circle(s->o, s->edge_r, c, r, &t);
	keep_edge_hit(s, s->edge_r, hit, t, &best, &best_pt);
	return sector_result(best, best_pt, d, pt);
}

int geom_sector_poly(const geom_sector_t *s, const geom_vec_t *v, int n, double *d, geom_vec_t *pt)
{
	geom_vec_t near;
	double sd = geom_poly_sdist(v, n, s->o, &near);
	if (sd <= 0.0)
		return sector_result(0.0, s->o, d, pt);
	if (geom_sector_contains(s, near))
		return sector_result(sd, near, d, pt);
	double best = INFINITY, t;
	geom_vec_t best_pt = s->o;
	int hit = geom_ray_poly(s->o, s->edge_l, v, n, &t);
	keep_edge_hit(s, s->edge_l, hit, t, &best, &best_pt);
	hit = geom_ray_poly(s->o, s->edge_r, v, n, &t);
	keep_edge_hit(s, s->edge_r, hit, t, &best, &best_pt);
	return sector_result(best, best_pt, d, pt);
}

int geom_arc_has_angle(const geom_arc_t *arc, double a)
{
	double off = geom_wrap_2pi(a - arc->a0);
	return off <= arc->sweep + ANGLE_EPS || off >= TWO_PI - ANGLE_EPS;
}

static geom_vec_t arc_point(const geom_arc_t *arc, double a)
{
	return geom_add(arc->c, geom_scale(geom_dir(a), arc->r));
}

double geom_arc_point_dist(const geom_arc_t *arc, geom_vec_t p)
{
	geom_vec_t w = geom_sub(p, arc->c);
	double l = geom_len(w);
	if (l == 0.0)
		return arc->r;
	if (geom_arc_has_angle(arc, atan2(w.y, w.x)))
		return fabs(l - arc->r);
	return fmin(geom_dist(p, arc_point(arc, arc->a0)),
	            geom_dist(p, arc_point(arc, arc->a0 + arc->sweep)));
}

double geom_arc_seg_dist(const geom_arc_t *arc, geom_vec_t a, geom_vec_t b)
{
	/* Every candidate is the distance of a real pair of points, and the minimum is one of
	 * them: an endpoint of either shape, the arc point on the perpendicular from the centre
	 * to the segment's line, or a crossing (distance 0). */
	double best = geom_point_seg_dist(arc_point(arc, arc->a0), a, b, NULL);
	best = fmin(best, geom_point_seg_dist(arc_point(arc, arc->a0 + arc->sweep), a, b, NULL));
	best = fmin(best, geom_arc_point_dist(arc, a));
	best = fmin(best, geom_arc_point_dist(arc, b));
	geom_vec_t e = geom_sub(b, a);
	double len = geom_len(e);
	if (len == 0.0)
		return best;
	geom_vec_t u = geom_scale(e, 1.0 / len);
	double t0 = geom_dot(geom_sub(arc->c, a), u);
	geom_vec_t foot = geom_add(a, geom_scale(u, t0));
	geom_vec_t cf = geom_sub(foot, arc->c);
	double h = geom_len(cf);
	if (t0 >= 0.0 && t0 <= len && h > 0.0 && geom_arc_has_angle(arc, atan2(cf.y, cf.x)))
		best = fmin(best, fabs(h - arc->r));
	if (h < arc->r) {
		double s = sqrt(arc->r * arc->r - h * h);
		for (int k = -1; k <= 1; k += 2) {
			double t = t0 + k * s;
			if (t < 0.0 || t > len)
				continue;
			geom_vec_t q = geom_sub(geom_add(a, geom_scale(u, t)), arc->c);
			if (geom_arc_has_angle(arc, atan2(q.y, q.x)))
				return 0.0;
		}
	}
	return best;
}

double geom_arc_poly_dist(const geom_arc_t *arc, const geom_vec_t *v, int n)
{
	if (geom_poly_contains(v, n, arc_point(arc, arc->a0)))
		return 0.0;
	double best = INFINITY;
	for (int i = 0; i < n && best > 0.0; i++)
		best = fmin(best, geom_arc_seg_dist(arc, v[i], v[(i + 1) % n]));
	return best;
}
