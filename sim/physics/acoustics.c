/*
 * acoustics.c: the ping paths of acoustics.h.
 *
 * Levels are intensities in dB. Spreading factors S (1/cm^2), monostatic forms first:
 *   flat face, image source      S = f / p^2            p = r1 + r2 (= 2r): 1 / (4 r^2)
 *   post of radius a             S = rho / (r1 (rho + r2)) / (r1 + r2),
 *                                rho = 1 / (1/r1 + 2 / (a cos i))        -> a / (4 r^2 (a + r))
 *   convex corner (as a thin post of radius a_v)  S = a_v / (2 r1 r2 (r1 + r2))  -> a_v / (4 r^3)
 *   rough surface (facets of RMS slope s)  S = a_d exp(-tan^2 g / (2 s^2)) / (2 r1 r2 (r1 + r2))
 * with f the share of the first Fresnel zone that the face covers (a strip narrower than
 * the zone reflects as its width squared), i the incidence and g the angle between the
 * surface normal and the bisector of the directions to the two transducers. The level is
 * 10 log10(S) - absorption - (pattern(tx) + pattern(rx)) / 2 - losses - ref, with ref the
 * level of a 1 cm post on axis at 170 cm (the model's yardstick: small targets vanish
 * there).
 */
#include "physics/acoustics.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "world/world_index.h"
#include "world/world_mover.h"
#include "world/world_query.h"

#define YARDSTICK_POST_CM  1.0   /* the smallest target the calibration names */
#define YARDSTICK_RANGE_CM 170.0 /* where it vanishes on axis */
#define MAX_MIRRORS        8     /* mirror faces kept per transducer, the strongest */
#define EPS_CM             1e-6
/* Points this close to a surface count as on it: where obstacles meet (the apex of a room
 * corner made of two walls) the scattering point lies on both. */
#define EPS_TOUCH_CM       0.5

/* Two-way beam pattern of the module: loss (dB) at an off-axis angle, a fit to the
 * published beam-width measurements (docs/simulator.md). Linear between the points. */
static const double pattern_deg[] = { 0, 5, 10, 13, 15, 17, 20, 22, 24, 26, 30, 45, 90, 180 };
static const double pattern_db[] = {
	0, 0.5, 2.0, 5.0, 8.7, 12.5, 19, 26, 35, 45, 60, 80, 100, 100
};
#define PATTERN_POINTS ((int)(sizeof pattern_deg / sizeof pattern_deg[0]))

void acoustic_params_real(acoustic_params_t *p)
{
	memset(p, 0, sizeof *p);
	p->sensitivity_db = 0.0;
	p->specular_loss_db = 0.0;
	p->specular_angle_scale = 1.0;
	p->vertex_radius_cm = 1.0;
	p->rough_slope = 0.23;
	p->rough_radius_cm = 34.0;
	p->rough_specular_db = 6.0;
	p->absorption_db_m = 1.32;
	p->max_path_cm = 900.0;
	p->mirrors = 1;
	p->fan_half_deg = 30.0;
	p->fan_step_deg = 1.0;
}

void acoustic_params_harsh(acoustic_params_t *p)
{
	acoustic_params_real(p);
	p->specular_loss_db = 3.0;
	p->specular_angle_scale = 1.45;
	p->sensitivity_db = 3.0;
}

double acoustic_pattern_db(double off_axis_deg)
{
	double a = fabs(off_axis_deg);
	for (int i = 1; i < PATTERN_POINTS; i++)
		if (a <= pattern_deg[i])
			return pattern_db[i - 1] + (pattern_db[i] - pattern_db[i - 1]) *
			                                   (a - pattern_deg[i - 1]) /
			                                   (pattern_deg[i] - pattern_deg[i - 1]);
	return pattern_db[PATTERN_POINTS - 1];
}

static double post_spreading(double a, double r)
{
	return a / (4.0 * r * r * (a + r));
}

/* The level of the yardstick where it vanishes: the detection threshold. */
static double reference_db(const acoustic_params_t *p)
{
	return 10.0 * log10(post_spreading(YARDSTICK_POST_CM, YARDSTICK_RANGE_CM)) -
	       p->absorption_db_m * 2.0 * YARDSTICK_RANGE_CM / 100.0;
}

double acoustic_post_level_db(const acoustic_params_t *p, double a_cm, double r_cm)
{
	return 10.0 * log10(post_spreading(a_cm, r_cm)) - p->absorption_db_m * 2.0 * r_cm / 100.0 -
	       reference_db(p) + p->sensitivity_db;
}

/* ---- the search ------------------------------------------------------------------ */

/* Cheap lower bounds of the beam pattern's loss, for rejecting candidates before the exact
 * test: at an off-axis angle beyond BOUND_DEG[j] the loss is at least acoustic_pattern_db()
 * of it (the pattern never falls as the angle grows). The steps are points of the pattern's
 * table, where its value is exact. */
#define BOUND_STEPS 5
static const double BOUND_DEG[BOUND_STEPS] = { 10, 20, 30, 45, 90 };
/* The bounds are used only when they hold by far more than the rounding of the exact test:
 * angles by this much (degrees), distances by this share. */
#define BOUND_MARGIN_DEG 1e-6
#define BOUND_MARGIN     1e-9

static int use_bounds = 1;

void acoustic_use_bounds(int on)
{
	use_bounds = on;
}

/* A transducer as a path sees it: real, or its mirror image across one face. */
typedef struct {
	geom_vec_t p, axis; /* position and unit axis (mirrored with it) */
	geom_vec_t real;    /* the real transducer */
	int mirrored;
	int m_obs; /* mirror face: obstacle, ends (-1 when not mirrored) */
	int m_edge;
	geom_vec_t ma, mb;
	/* What through_mirror() needs of the mirror alone, set by set_wedge(): the edges of the
	 * wedge from the image through the mirror's ends (in turning order) and their lengths,
	 * the mirror, its length and the real transducer's side of it. */
	geom_vec_t e1, e2, m;
	double e1_len, e2_len, m_len, side_real;
} vx_t;

typedef struct {
	const world_t *w;
	const acoustic_params_t *p;
	double ref;
	/* Candidate obstacles near the transducers, as world_near() gave them (index and
	 * pointer: nothing here depends on how the world stores its obstacles). */
	struct cand {
		int i;
		const world_obstacle_t *o;
		geom_vec_t c; /* bounding circle of the obstacle */
		double rad;
	} * cand;
	int n_cand, cap;
	int *pick; /* candidates one mirror's paths may reach (pick_through()) */
	int n_pick, cap_pick;
	acoustic_echo_t *out;
	int n_out, max_out;
	int any_rough;
	double far_cm;   /* farthest flat face heard on both axes (path length) */
	double reach_cm; /* no path searched is longer than this (max_path_cm, a margin) */
	/* beam_far_cm[j][k]: farthest flat face heard with the patterns' losses at least the
	 * BOUND_DEG[j] and BOUND_DEG[k] steps at the two ends (a margin farther). */
	double beam_far_cm[BOUND_STEPS + 1][BOUND_STEPS + 1];
} search_t;

/* Adds obstacle o, numbered i, to the candidates; 1 when out of memory. */
static int add_cand(search_t *s, int i, const world_obstacle_t *o)
{
	if (s->n_cand == s->cap) {
		int cap = s->cap ? 2 * s->cap : 64;
		struct cand *n = realloc(s->cand, (size_t)cap * sizeof *n);
		if (!n)
			return 1;
		s->cand = n;
		s->cap = cap;
	}
	struct cand *c = &s->cand[s->n_cand++];
	c->i = i;
	c->o = o;
	c->c = geom_v(0.5 * (o->bb[0] + o->bb[2]), 0.5 * (o->bb[1] + o->bb[3]));
	c->rad = 0.5 * sqrt((o->bb[2] - o->bb[0]) * (o->bb[2] - o->bb[0]) +
	                    (o->bb[3] - o->bb[1]) * (o->bb[3] - o->bb[1]));
	return 0;
}

static int collect(void *ctx, int i)
{
	search_t *s = ctx;
	return add_cand(s, i, &s->w->obs[i]);
}

/* The movers where they are at t_s, as posts numbered after the obstacles, among the
 * candidates when their discs meet the region: tested directly, not through the index
 * (they are few, and they move). 1 when out of memory. */
static int collect_movers(search_t *s, double t_s, const world_region_t *r)
{
	static world_obstacle_t *disc; /* kept between calls, as the candidates */
	static int cap;
	const world_t *w = s->w;
	if (w->n_movers > cap) {
		world_obstacle_t *d = realloc(disc, (size_t)w->n_movers * sizeof *d);
		if (!d)
			return 1;
		disc = d;
		cap = w->n_movers;
	}
	for (int k = 0; k < w->n_movers; k++) {
		world_mover_disc(&w->movers[k], t_s, &disc[k]);
		if (world_region_meets(r, disc[k].bb) && add_cand(s, w->n_obstacles + k, &disc[k]))
			return 1;
	}
	return 0;
}

static geom_vec_t unit(geom_vec_t v)
{
	double l = geom_len(v);
	return l > 0 ? geom_scale(v, 1.0 / l) : geom_v(0, 0);
}

/* Angle (degrees, 0..180) between unit axis and the direction from a to b. */
static double off_axis_deg(geom_vec_t axis, geom_vec_t a, geom_vec_t b)
{
	geom_vec_t d = geom_sub(b, a);
	return fabs(atan2(geom_cross(axis, d), geom_dot(axis, d))) / GEOM_DEG;
}

static geom_vec_t reflect_point(geom_vec_t p, geom_vec_t a, geom_vec_t u)
{
	geom_vec_t d = geom_sub(p, a);
	return geom_add(a, geom_sub(geom_scale(u, 2.0 * geom_dot(d, u)), d));
}

static geom_vec_t reflect_dir(geom_vec_t v, geom_vec_t u)
{
	return geom_sub(geom_scale(u, 2.0 * geom_dot(v, u)), v);
}

/* Does anything block the segment p -> q (obstacles skip1, skip2 excepted: the ones the
 * segment starts or ends on)? Starting inside another obstacle counts as blocked. */
static int blocked(const search_t *s, geom_vec_t p, geom_vec_t q, int skip1, int skip2)
{
	geom_vec_t d = geom_sub(q, p);
	double len = geom_len(d);
	if (len < EPS_CM)
		return 0;
	geom_vec_t u = geom_scale(d, 1.0 / len);
	for (int k = 0; k < s->n_cand; k++) {
		int i = s->cand[k].i;
		if (i == skip1 || i == skip2)
			continue;
		const world_obstacle_t *o = s->cand[k].o;
		if (fmax(p.x, q.x) < o->bb[0] || fmin(p.x, q.x) > o->bb[2] || fmax(p.y, q.y) < o->bb[1] ||
		    fmin(p.y, q.y) > o->bb[3])
			continue;
		double t;
		int hit = o->kind == WORLD_CIRCLE ? geom_ray_circle(p, u, geom_v(o->cx, o->cy), o->r, &t)
		                                  : geom_ray_poly(p, u, o->v, o->n, &t);
		if (hit && t < len - 1e-4)
			return 1;
	}
	return 0;
}

/* Where the segment a -> b crosses the face fa-fb (within it): 1 and *q, else 0. */
static int crosses_face(geom_vec_t a, geom_vec_t b, geom_vec_t fa, geom_vec_t fb, geom_vec_t *q)
{
	geom_vec_t r = geom_sub(b, a), e = geom_sub(fb, fa);
	double den = geom_cross(r, e);
	if (fabs(den) < 1e-12)
		return 0;
	geom_vec_t af = geom_sub(fa, a);
	double t = geom_cross(af, e) / den, u = geom_cross(af, r) / den;
	if (t < -1e-9 || t > 1.0 + 1e-9 || u < -1e-9 || u > 1.0 + 1e-9)
		return 0;
	*q = geom_add(a, geom_scale(r, t));
	return 1;
}

/* The leg between a real transducer and the scattering point P (on obstacle obs), through
 * the mirror when the transducer is seen as an image: clear and on the right side? */
static int leg_ok(const search_t *s, const vx_t *v, geom_vec_t P, int obs)
{
	if (!v->mirrored)
		return !blocked(s, v->real, P, obs, -1);
	geom_vec_t q;
	if (!crosses_face(v->p, P, v->ma, v->mb, &q))
		return 0;
	/* P must not lie behind the mirror (on it is fine: the apex of a concave corner). */
	geom_vec_t e = unit(geom_sub(v->mb, v->ma));
	double side_p = geom_cross(e, geom_sub(P, v->ma)),
		   side_x = geom_cross(e, geom_sub(v->real, v->ma));
	if (side_p * (side_x > 0 ? 1.0 : -1.0) < -EPS_TOUCH_CM)
		return 0;
	return !blocked(s, v->real, q, v->m_obs, -1) && !blocked(s, q, P, v->m_obs, obs);
}

static void add_echo(search_t *s, const acoustic_echo_t *e)
{
	int pos = s->n_out;
	if (pos == s->max_out) {
		if (s->max_out == 0 || e->path_cm >= s->out[pos - 1].path_cm)
			return;
		pos--; /* drop the longest */
	} else {
		s->n_out++;
	}
	while (pos > 0 && s->out[pos - 1].path_cm > e->path_cm) {
		s->out[pos] = s->out[pos - 1];
		pos--;
	}
	s->out[pos] = *e;
}

static int inside_another(const search_t *s, geom_vec_t P, int own)
{
	for (int k = 0; k < s->n_cand; k++) {
		const world_obstacle_t *o = s->cand[k].o;
		/* Outside its box P is outside the obstacle (the distance is not negative). */
		if (use_bounds && (P.x < o->bb[0] || P.x > o->bb[2] || P.y < o->bb[1] || P.y > o->bb[3]))
			continue;
		if (s->cand[k].i != own && world_obstacle_sdist(o, P.x, P.y) < -EPS_TOUCH_CM)
			return 1;
	}
	return 0;
}

/* One scattering at P between t and r, spreading S, surface loss in dB; r1 and r2 are
 * geom_dist(t->p, P) and geom_dist(P, r->p), which the caller has. */
static void consider(search_t *s, const vx_t *t, const vx_t *r, geom_vec_t P, double r1, double r2,
                     int obs, acoustic_kind_t kind, double S, double loss_db, int check_inside)
{
	if (!(S > 0.0))
		return;
	double path = r1 + r2;
	if (path > s->p->max_path_cm)
		return;
	double k = kind == ACOUSTIC_FACE ? s->p->specular_angle_scale : 1.0;
	double level = 10.0 * log10(S) - s->p->absorption_db_m * path / 100.0 -
	               0.5 * (acoustic_pattern_db(k * off_axis_deg(t->axis, t->p, P)) +
	                      acoustic_pattern_db(k * off_axis_deg(r->axis, r->p, P))) -
	               loss_db - s->ref + s->p->sensitivity_db;
	if (level < 0.0)
		return;
	if (check_inside && inside_another(s, P, obs))
		return;
	if (!leg_ok(s, t, P, obs))
		return;
	/* The same module: a direct return retraces the way out. */
	int same = !t->mirrored && !r->mirrored && geom_dist(t->real, r->real) < EPS_CM;
	if (!same && !leg_ok(s, r, P, obs))
		return;
	acoustic_echo_t e = { path, level, kind, obs, t->mirrored + r->mirrored, P.x, P.y };
	add_echo(s, &e);
}

static double fast_dist(geom_vec_t a, geom_vec_t b)
{
	double dx = a.x - b.x, dy = a.y - b.y;
	return sqrt(dx * dx + dy * dy);
}

/* The mirror's share of through_mirror(), once per image (v mirrored, p, ma, mb set). */
static void set_wedge(vx_t *v)
{
	geom_vec_t e1 = geom_sub(v->ma, v->p), e2 = geom_sub(v->mb, v->p);
	if (geom_cross(e1, e2) < 0.0) {
		geom_vec_t t = e1;
		e1 = e2;
		e2 = t;
	}
	v->e1 = e1;
	v->e2 = e2;
	v->e1_len = sqrt(geom_dot(e1, e1));
	v->e2_len = sqrt(geom_dot(e2, e2));
	v->m = geom_sub(v->mb, v->ma);
	v->m_len = sqrt(geom_dot(v->m, v->m));
	v->side_real = geom_cross(v->m, geom_sub(v->real, v->ma));
}

/* Can a path through v's mirror reach the circle (c, rad)? It must lie in the wedge from
 * the image through the mirror's ends, in front of the mirror (conservative). */
static int through_mirror(const vx_t *v, geom_vec_t c, double rad)
{
	if (!v->mirrored)
		return 1;
	geom_vec_t d = geom_sub(c, v->p);
	if (geom_cross(v->e1, d) < -rad * v->e1_len || geom_cross(d, v->e2) < -rad * v->e2_len)
		return 0;
	/* In front: on the real transducer's side of the mirror line. */
	double slack = rad * v->m_len;
	double side_c = geom_cross(v->m, geom_sub(c, v->ma));
	return v->side_real > 0.0 ? side_c > -slack : side_c < slack;
}

/* How many BOUND_DEG steps the circle (c, rad) at distance d from x lies beyond x's axis by
 * (off_axis_deg() of its centre less the circle's half-width asin(rad / d), as
 * may_be_heard() has it), from cosines alone: the angle to the centre is beyond step + half
 * + margin when its cosine is below that sum's (in 0..180 degrees the cosine falls). */
static int beam_steps(const vx_t *x, geom_vec_t c, double rad, double d)
{
	static double cos_step[BOUND_STEPS], sin_step[BOUND_STEPS];
	if (sin_step[0] == 0.0)
		for (int j = 0; j < BOUND_STEPS; j++) {
			cos_step[j] = cos((BOUND_DEG[j] + BOUND_MARGIN_DEG) * GEOM_DEG);
			sin_step[j] = sin((BOUND_DEG[j] + BOUND_MARGIN_DEG) * GEOM_DEG);
		}
	double cos_a = geom_dot(x->axis, geom_sub(c, x->p)) / d;
	double sin_h = rad / d, cos_h = sqrt(1.0 - sin_h * sin_h);
	/* Steps up to 90 degrees, half-widths under 90 (x is outside the circle): the sums stay
	 * within 0..180 degrees. */
	for (int j = BOUND_STEPS - 1; j >= 0; j--) {
		double cos_x = cos_step[j] * cos_h - sin_step[j] * sin_h;
		if (cos_a < cos_x - BOUND_MARGIN)
			return j + 1;
	}
	return 0;
}

/* Is either end within rad + EPS_CM of c (fast_dist() of it, compared as may_be_heard()
 * does)? Far ones are told by their squares, with a margin over the rounding. */
static int holds_either(const vx_t *t, const vx_t *r, geom_vec_t c, double rad)
{
	double near = (rad + EPS_CM) * (rad + EPS_CM) * (1.0 + BOUND_MARGIN);
	const vx_t *ends[2] = { t, r };
	for (int e = 0; e < 2; e++) {
		geom_vec_t d = geom_sub(ends[e]->p, c);
		if (geom_dot(d, d) <= near && fast_dist(ends[e]->p, c) <= rad + EPS_CM)
			return 1;
	}
	return 0;
}

/* Upper bound of any level off candidate k between t and r: the strongest spreading (a
 * flat face) at the nearest distances and the smallest pattern losses. */
static int may_be_heard(const search_t *s, const vx_t *t, const vx_t *r, const struct cand *k)
{
	geom_vec_t c = k->c;
	double rad = k->rad;
	if (use_bounds && (!through_mirror(t, c, rad) || !through_mirror(r, c, rad)))
		return holds_either(t, r, c, rad); /* as the test in full below: the mirror is its last */
	double dt = fast_dist(t->p, c), dr = fast_dist(r->p, c);
	if (dt <= rad + EPS_CM || dr <= rad + EPS_CM)
		return 1;
	double dist = dt + dr - 2.0 * rad;
	if (dist > s->far_cm)
		return 0; /* too far even for a perfect mirror on both axes */
	/* Every point of the candidate lies within its circle: each of its paths is at least
	 * dist long, and consider() drops the paths longer than max_path_cm. */
	if (use_bounds && dist > s->reach_cm)
		return 0;
	/* The test below with the pattern's losses bounded from below by steps, and the level's
	 * 20 log10 as a distance: it rejects only what the test rejects. */
	if (use_bounds) {
		int jt = beam_steps(t, c, rad, dt);
		if (dist > s->beam_far_cm[jt][0])
			return 0;
		/* A monostatic ping: the same end twice, the same steps. */
		int same_end = r->p.x == t->p.x && r->p.y == t->p.y && r->axis.x == t->axis.x &&
		               r->axis.y == t->axis.y;
		if (dist > s->beam_far_cm[jt][same_end ? jt : beam_steps(r, c, rad, dr)])
			return 0;
	}
	double budget = -20.0 * log10(dist) - s->ref + s->p->sensitivity_db; /* before patterns */
	if (!use_bounds && (!through_mirror(t, c, rad) || !through_mirror(r, c, rad)))
		return 0;
	double loss = 0.0;
	const vx_t *ends[2] = { t, r };
	const double d[2] = { dt, dr };
	for (int e = 0; e < 2; e++) {
		double half = asin(rad / d[e]) / GEOM_DEG;
		double off = off_axis_deg(ends[e]->axis, ends[e]->p, c) - half;
		loss += 0.5 * acoustic_pattern_db(off > 0.0 ? off : 0.0);
	}
	return budget - loss >= 0.0;
}

static int is_rough(const world_obstacle_t *o)
{
	return (o->surface & WORLD_SURF_ROUGH) != 0;
}

static double face_loss(const search_t *s, const world_obstacle_t *o)
{
	return is_rough(o) ? s->p->rough_specular_db : s->p->specular_loss_db;
}

static void scatter_faces(search_t *s, const vx_t *t, const vx_t *r, int i,
                          const world_obstacle_t *o)
{
	for (int k = 0; k < o->n; k++) {
		if ((t->mirrored && t->m_obs == i && t->m_edge == k) ||
		    (r->mirrored && r->m_obs == i && r->m_edge == k))
			continue;
		geom_vec_t a = o->v[k], b = o->v[(k + 1) % o->n], e = geom_sub(b, a);
		double len = geom_len(e);
		if (len < EPS_CM)
			continue;
		geom_vec_t u = geom_scale(e, 1.0 / len), n = geom_v(u.y, -u.x); /* outward */
		double d1 = geom_dot(geom_sub(t->p, a), n), d2 = geom_dot(geom_sub(r->p, a), n);
		if (d1 <= EPS_CM || d2 <= EPS_CM)
			continue;
		double xt = geom_dot(geom_sub(t->p, a), u), xr = geom_dot(geom_sub(r->p, a), u);
		double x = xt + (xr - xt) * d1 / (d1 + d2);
		if (x < 0.0 || x > len)
			continue;
		geom_vec_t P = geom_add(a, geom_scale(u, x));
		double r1 = geom_dist(t->p, P), r2 = geom_dist(P, r->p);
		double cos_i = d1 / r1;
		double zone = sqrt(ACOUSTIC_WAVELENGTH_CM / (1.0 / r1 + 1.0 / r2)) / cos_i;
		double cover = (fmin(x, 0.5 * zone) + fmin(len - x, 0.5 * zone)) / zone;
		consider(s, t, r, P, r1, r2, i, ACOUSTIC_FACE, cover * cover / ((r1 + r2) * (r1 + r2)),
		         face_loss(s, o), 1);
	}
}

static void scatter_rim(search_t *s, const vx_t *t, const vx_t *r, int i, const world_obstacle_t *o)
{
	geom_vec_t c = geom_v(o->cx, o->cy);
	if (geom_dist(t->p, c) <= o->r || geom_dist(r->p, c) <= o->r)
		return;
	geom_vec_t n = unit(geom_add(unit(geom_sub(t->p, c)), unit(geom_sub(r->p, c))));
	if (geom_len(n) < 0.5)
		return; /* transducers on opposite sides: no specular point */
	geom_vec_t P = geom_add(c, geom_scale(n, o->r));
	double r1 = geom_dist(t->p, P), r2 = geom_dist(P, r->p);
	double cos_i = geom_dot(n, unit(geom_sub(t->p, P)));
	if (cos_i <= 1e-6)
		return;
	double rho = 1.0 / (1.0 / r1 + 2.0 / (o->r * cos_i));
	double S = rho / (r1 * (rho + r2)) / (r1 + r2);
	consider(s, t, r, P, r1, r2, i, ACOUSTIC_RIM, S, is_rough(o) ? s->p->rough_specular_db : 0.0,
	         1);
}

static void scatter_vertices(search_t *s, const vx_t *t, const vx_t *r, int i,
                             const world_obstacle_t *o)
{
	for (int k = 0; k < o->n; k++) {
		geom_vec_t v = o->v[k], prev = o->v[(k + o->n - 1) % o->n], next = o->v[(k + 1) % o->n];
		/* Seen from X when X is outside either edge that meets at the corner. */
		geom_vec_t e_in = geom_sub(v, prev), e_out = geom_sub(next, v);
		int t_sees = geom_cross(e_in, geom_sub(t->p, prev)) < 0.0 ||
		             geom_cross(e_out, geom_sub(t->p, v)) < 0.0;
		int r_sees = geom_cross(e_in, geom_sub(r->p, prev)) < 0.0 ||
		             geom_cross(e_out, geom_sub(r->p, v)) < 0.0;
		if (!t_sees || !r_sees)
			continue;
		double r1 = geom_dist(t->p, v), r2 = geom_dist(v, r->p);
		if (r1 < EPS_CM || r2 < EPS_CM)
			continue;
		double S = s->p->vertex_radius_cm / (2.0 * r1 * r2 * (r1 + r2));
		consider(s, t, r, v, r1, r2, i, ACOUSTIC_VERTEX, S, 0.0, 1);
	}
}

/* Outward normal of obstacle o at its boundary point P. */
static geom_vec_t normal_at(const world_obstacle_t *o, geom_vec_t P)
{
	if (o->kind == WORLD_CIRCLE)
		return unit(geom_sub(P, geom_v(o->cx, o->cy)));
	int best = 0;
	double bd = INFINITY;
	for (int k = 0; k < o->n; k++) {
		double d = geom_point_seg_dist(P, o->v[k], o->v[(k + 1) % o->n], NULL);
		if (d < bd) {
			bd = d;
			best = k;
		}
	}
	geom_vec_t u = unit(geom_sub(o->v[(best + 1) % o->n], o->v[best]));
	return geom_v(u.y, -u.x);
}

/* Rough surfaces: a fan of rays over the transmitter's beam, each scattering diffusely
 * where it first meets something rough. */
static void scatter_diffuse(search_t *s, const vx_t *t, const vx_t *r)
{
	const acoustic_params_t *p = s->p;
	double dir0 = atan2(t->axis.y, t->axis.x);
	int rays = (int)floor(2.0 * p->fan_half_deg / p->fan_step_deg + 0.5) + 1;
	for (int k = 0; k < rays; k++) {
		double off = -p->fan_half_deg + k * p->fan_step_deg;
		geom_vec_t u = geom_dir(dir0 + off * GEOM_DEG);
		double best = INFINITY;
		int who = -1;
		const world_obstacle_t *o = NULL;
		for (int c = 0; c < s->n_cand; c++) {
			const world_obstacle_t *oc = s->cand[c].o;
			double tt;
			int hit = oc->kind == WORLD_CIRCLE
			                  ? geom_ray_circle(t->p, u, geom_v(oc->cx, oc->cy), oc->r, &tt)
			                  : geom_ray_poly(t->p, u, oc->v, oc->n, &tt);
			if (hit && tt < best) {
				best = tt;
				who = s->cand[c].i;
				o = oc;
			}
		}
		if (!o || !is_rough(o) || best < EPS_CM)
			continue;
		geom_vec_t P = geom_add(t->p, geom_scale(u, best));
		double r1 = best, r2 = geom_dist(P, r->p);
		if (r2 < EPS_CM)
			continue;
		geom_vec_t n = normal_at(o, P);
		geom_vec_t bis = unit(geom_add(unit(geom_sub(t->p, P)), unit(geom_sub(r->p, P))));
		double cg = geom_dot(bis, n);
		if (cg <= 1e-6)
			continue;
		double tan2 = (1.0 - cg * cg) / (cg * cg);
		double S = p->rough_radius_cm * exp(-tan2 / (2.0 * p->rough_slope * p->rough_slope)) /
		           (2.0 * r1 * r2 * (r1 + r2));
		/* The way out is the ray itself (its first hit): only the way back needs a check. */
		double path = r1 + r2;
		if (path > p->max_path_cm)
			continue;
		double level = 10.0 * log10(S) - p->absorption_db_m * path / 100.0 -
		               0.5 * (acoustic_pattern_db(off) +
		                      acoustic_pattern_db(off_axis_deg(r->axis, r->p, P))) -
		               s->ref + p->sensitivity_db;
		if (level < 0.0)
			continue;
		if (geom_dist(t->real, r->real) > EPS_CM && blocked(s, P, r->p, who, -1))
			continue;
		acoustic_echo_t e = { path, level, ACOUSTIC_DIFFUSE, who, 0, P.x, P.y };
		add_echo(s, &e);
	}
}

/* All single scatterings between t and r, off the candidates pick[0..n_pick-1] (in their
 * order) or, pick NULL, off all of them. */
static void scatter_all(search_t *s, const vx_t *t, const vx_t *r, int diffuse, const int *pick,
                        int n_pick)
{
	int n = pick ? n_pick : s->n_cand;
	for (int j = 0; j < n; j++) {
		int k = pick ? pick[j] : j;
		int i = s->cand[k].i;
		if ((t->mirrored && t->m_obs == i) || (r->mirrored && r->m_obs == i))
			continue; /* a convex obstacle cannot be met again after itself */
		const world_obstacle_t *o = s->cand[k].o;
		if (!may_be_heard(s, t, r, &s->cand[k]))
			continue;
		if (o->kind == WORLD_CIRCLE) {
			scatter_rim(s, t, r, i, o);
		} else {
			scatter_faces(s, t, r, i, o);
			scatter_vertices(s, t, r, i, o);
		}
	}
	if (diffuse && s->any_rough)
		scatter_diffuse(s, t, r);
}

/* Is p within the circle (c, rad) grown by EPS_CM (and a margin)? */
static int near_circle(geom_vec_t p, geom_vec_t c, double rad)
{
	geom_vec_t d = geom_sub(p, c);
	return geom_dot(d, d) <= (rad + EPS_CM) * (rad + EPS_CM) * (1.0 + BOUND_MARGIN);
}

/* The candidates that may_be_heard() may pass for the pairs of mirror image m with a or b
 * (b may be NULL), into s->pick in their order: those m's wedge reaches, and those that
 * hold an end (may_be_heard() passes them whatever the wedge). Returns the list, or NULL
 * (all candidates) without the bounds or memory. */
static const int *pick_through(search_t *s, const vx_t *m, const vx_t *a, const vx_t *b)
{
	if (!use_bounds)
		return NULL;
	if (s->cap_pick < s->n_cand) {
		int *np = realloc(s->pick, (size_t)s->n_cand * sizeof *np);
		if (!np)
			return NULL;
		s->pick = np;
		s->cap_pick = s->n_cand;
	}
	s->n_pick = 0;
	for (int k = 0; k < s->n_cand; k++) {
		geom_vec_t c = s->cand[k].c;
		double rad = s->cand[k].rad;
		if (through_mirror(m, c, rad) || near_circle(m->p, c, rad) || near_circle(a->p, c, rad) ||
		    (b && near_circle(b->p, c, rad)))
			s->pick[s->n_pick++] = k;
	}
	return s->pick;
}

static vx_t real_vx(const acoustic_xdcr_t *x)
{
	vx_t v;
	memset(&v, 0, sizeof v);
	v.p = v.real = geom_v(x->x, x->y);
	v.axis = geom_dir(x->dir_deg * GEOM_DEG);
	v.m_obs = v.m_edge = -1;
	return v;
}

/* Can any face of candidate k pass the bound of mirrors_of() below? Its faces lie within
 * the candidate's circle, grown here by far more than crosses_face()'s tolerances: each face
 * is at least as near as the circle, and when the whole circle lies beyond a step off x's
 * axis the axis crosses no face and both ends of each are beyond the step. Rejects only
 * what the bound rejects. */
static int mirror_may_be_heard(const search_t *s, const vx_t *x, const struct cand *k)
{
	double rad = k->rad * (1.0 + 1e-8) + EPS_CM;
	double dc = fast_dist(x->p, k->c);
	if (dc <= rad + EPS_CM)
		return 1;
	double near2 = 2.0 * (dc - rad);
	if (near2 > s->reach_cm)
		return 0;
	return near2 + EPS_CM <= s->beam_far_cm[beam_steps(x, k->c, rad, dc)][0];
}

/* The smooth faces a transducer can bounce a ping off, as mirror images of it: those whose
 * bound (the nearest point of the face at the smallest angle, then a perfect return from
 * there at twice the distance) may be heard, the MAX_MIRRORS strongest; returns how many. */
static int mirrors_of(const search_t *s, const vx_t *x, vx_t *out)
{
	double bound_of[MAX_MIRRORS];
	int n = 0;
	for (int k = 0; k < s->n_cand; k++) {
		int i = s->cand[k].i;
		const world_obstacle_t *o = s->cand[k].o;
		if (o->kind == WORLD_CIRCLE || is_rough(o))
			continue;
		if (use_bounds && !mirror_may_be_heard(s, x, &s->cand[k]))
			continue;
		for (int j = 0; j < o->n; j++) {
			geom_vec_t a = o->v[j], b = o->v[(j + 1) % o->n], e = geom_sub(b, a);
			/* A face x is behind (d below, <= 0) needs no length: with the face 1 cm long
			 * or more the sign of the cross product is that of d, far above the rounding. */
			if (use_bounds && (fabs(e.x) >= 1.0 || fabs(e.y) >= 1.0) &&
			    geom_cross(e, geom_sub(x->p, a)) >= 0.0)
				continue;
			double len = geom_len(e);
			if (len < EPS_CM)
				continue;
			geom_vec_t u = geom_scale(e, 1.0 / len), nrm = geom_v(u.y, -u.x);
			double d = geom_dot(geom_sub(x->p, a), nrm);
			if (d <= EPS_CM)
				continue;
			double near = geom_point_seg_dist(x->p, a, b, NULL);
			if (2.0 * near > s->p->max_path_cm)
				continue;
			geom_vec_t q;
			geom_vec_t beam_end = geom_add(x->p, geom_scale(x->axis, s->p->max_path_cm));
			double off = 0.0;
			if (!crosses_face(x->p, beam_end, a, b, &q))
				off = fmin(off_axis_deg(x->axis, x->p, a), off_axis_deg(x->axis, x->p, b));
			double bound = -20.0 * log10(2.0 * near + EPS_CM) - 0.5 * acoustic_pattern_db(off) -
			               s->ref + s->p->sensitivity_db;
			if (bound < 0.0)
				continue;
			/* Keep the strongest: insert by bound, dropping the weakest when full. */
			int pos;
			if (n < MAX_MIRRORS)
				pos = n++;
			else if (bound > bound_of[MAX_MIRRORS - 1])
				pos = MAX_MIRRORS - 1;
			else
				continue;
			while (pos > 0 && bound_of[pos - 1] < bound) {
				bound_of[pos] = bound_of[pos - 1];
				out[pos] = out[pos - 1];
				pos--;
			}
			vx_t *m = &out[pos];
			bound_of[pos] = bound;
			*m = *x;
			m->p = reflect_point(x->p, a, u);
			m->axis = reflect_dir(x->axis, u);
			m->mirrored = 1;
			m->m_obs = i;
			m->m_edge = j;
			m->ma = a;
			m->mb = b;
			set_wedge(m);
		}
	}
	return n;
}

int acoustic_echoes(const world_t *w, const acoustic_params_t *p, const acoustic_xdcr_t *tx,
                    const acoustic_xdcr_t *rx, acoustic_echo_t *out, int max)
{
	return acoustic_echoes_at(w, p, 0.0, tx, rx, out, max);
}

int acoustic_echoes_at(const world_t *w, const acoustic_params_t *p, double t_s,
                       const acoustic_xdcr_t *tx, const acoustic_xdcr_t *rx, acoustic_echo_t *out,
                       int max)
{
	static search_t s; /* keeps its candidate buffer between calls */
	s.w = w;
	s.p = p;
	s.ref = reference_db(p);
	s.far_cm = pow(10.0, (p->sensitivity_db - s.ref) / 20.0);
	s.reach_cm = p->max_path_cm * (1.0 + BOUND_MARGIN) + EPS_CM;
	for (int j = 0; j <= BOUND_STEPS; j++)
		for (int k = 0; k <= BOUND_STEPS; k++) {
			double loss = 0.5 * ((j ? acoustic_pattern_db(BOUND_DEG[j - 1]) : 0.0) +
			                     (k ? acoustic_pattern_db(BOUND_DEG[k - 1]) : 0.0));
			s.beam_far_cm[j][k] =
					pow(10.0, (p->sensitivity_db - s.ref - loss) / 20.0) * (1.0 + BOUND_MARGIN);
		}
	s.n_cand = 0;
	s.out = out;
	s.n_out = 0;
	s.max_out = max > 0 ? max : 0;
	s.any_rough = 0;
	double sep = hypot(tx->x - rx->x, tx->y - rx->y);
	double reach = 0.5 * p->max_path_cm + sep;
	world_region_t around =
			world_region_box(fmin(tx->x, rx->x) - reach, fmin(tx->y, rx->y) - reach,
	                         fmax(tx->x, rx->x) + reach, fmax(tx->y, rx->y) + reach);
	if (world_near(w, &around, collect, &s) != 0 || collect_movers(&s, t_s, &around) != 0)
		return 0; /* out of memory: hear nothing rather than half */
	for (int k = 0; k < s.n_cand; k++) {
		const world_obstacle_t *o = s.cand[k].o;
		if ((fast_dist(s.cand[k].c, geom_v(tx->x, tx->y)) <= s.cand[k].rad &&
		     world_obstacle_sdist(o, tx->x, tx->y) < 0.0) ||
		    (fast_dist(s.cand[k].c, geom_v(rx->x, rx->y)) <= s.cand[k].rad &&
		     world_obstacle_sdist(o, rx->x, rx->y) < 0.0))
			return 0;
		s.any_rough |= is_rough(o);
	}
	vx_t t = real_vx(tx), r = real_vx(rx);
	int same = sep < EPS_CM;
	scatter_all(&s, &t, &r, 1, NULL, 0);
	if (p->mirrors) {
		static vx_t tm[MAX_MIRRORS], rm[MAX_MIRRORS];
		int nt = mirrors_of(&s, &t, tm);
		int nr = same ? 0 : mirrors_of(&s, &r, rm);
		for (int k = 0; k < nt; k++) {
			/* Out and back by the same mirror. */
			vx_t back = r;
			back.p = reflect_point(r.p, tm[k].ma, unit(geom_sub(tm[k].mb, tm[k].ma)));
			back.axis = reflect_dir(r.axis, unit(geom_sub(tm[k].mb, tm[k].ma)));
			back.mirrored = 1;
			back.m_obs = tm[k].m_obs;
			back.m_edge = tm[k].m_edge;
			back.ma = tm[k].ma;
			back.mb = tm[k].mb;
			set_wedge(&back);
			const int *pick = pick_through(&s, &tm[k], &r, &back);
			scatter_all(&s, &tm[k], &r, 0, pick, s.n_pick);
			if (geom_dot(geom_sub(r.p, tm[k].ma),
			             geom_v(tm[k].mb.y - tm[k].ma.y, tm[k].ma.x - tm[k].mb.x)) > 0.0)
				scatter_all(&s, &tm[k], &back, 0, pick, s.n_pick);
		}
		for (int k = 0; k < nr; k++) {
			const int *pick = pick_through(&s, &rm[k], &t, NULL);
			scatter_all(&s, &t, &rm[k], 0, pick, s.n_pick);
		}
	}
	return s.n_out;
}
