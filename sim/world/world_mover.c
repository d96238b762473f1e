/* world_mover: see world_mover.h. */
#include "world/world_mover.h"

#include <stdlib.h>
#include <string.h>

int world_add_mover(world_t *w, double r, double speed, const geom_vec_t *pts, int n)
{
	if (!(r > 0.0 && r <= WORLD_SIZE_LIMIT_CM) ||
	    !(speed > 0.0 && speed <= WORLD_MOVER_SPEED_LIMIT_CM_S) || n < 2 ||
	    n > WORLD_MOVER_MAX_POINTS || w->n_movers < 0 || w->n_movers >= WORLD_MAX_MOVERS)
		return -1;
	for (int k = 0; k < n; k++) {
		if (!(fabs(pts[k].x) <= WORLD_COORD_LIMIT_CM) || !(fabs(pts[k].y) <= WORLD_COORD_LIMIT_CM))
			return -1;
		if (k > 0 && pts[k].x == pts[k - 1].x && pts[k].y == pts[k - 1].y)
			return -1;
	}
	if (w->n_movers == w->cap_movers) {
		int cap = w->cap_movers ? 2 * w->cap_movers : 4;
		if (cap > WORLD_MAX_MOVERS)
			cap = WORLD_MAX_MOVERS;
		world_mover_t *grown = realloc(w->movers, (size_t)cap * sizeof *grown);
		if (!grown)
			return -1;
		w->movers = grown;
		w->cap_movers = cap;
	}
	world_mover_t *m = &w->movers[w->n_movers];
	memset(m, 0, sizeof *m);
	m->r = r;
	m->speed = speed;
	m->n = n;
	m->bb[0] = m->bb[1] = INFINITY;
	m->bb[2] = m->bb[3] = -INFINITY;
	for (int k = 0; k < n; k++) {
		m->p[k] = pts[k];
		m->at[k] = k ? m->at[k - 1] + geom_dist(pts[k - 1], pts[k]) : 0.0;
		m->bb[0] = fmin(m->bb[0], pts[k].x - r);
		m->bb[1] = fmin(m->bb[1], pts[k].y - r);
		m->bb[2] = fmax(m->bb[2], pts[k].x + r);
		m->bb[3] = fmax(m->bb[3], pts[k].y + r);
	}
	return w->n_movers++;
}

double world_mover_length(const world_mover_t *m)
{
	return m->at[m->n - 1];
}

/* Where on the track m is at t_s: segment *seg (p[seg] -> p[seg + 1]), fraction *f along
 * it, and *dir = +1 going out (toward the last point) or -1 coming back. At a point where
 * it changes segment or turns round it is already on the way it leaves by. */
static void track_place(const world_mover_t *m, double t_s, int *seg, double *f, int *dir)
{
	double len = world_mover_length(m);
	double s = t_s > 0.0 ? fmod(m->speed * t_s, 2.0 * len) : 0.0;
	int k;
	if (s < len) {
		*dir = 1;
		for (k = 0; k < m->n - 2 && m->at[k + 1] <= s; k++)
			;
	} else {
		*dir = -1;
		s = 2.0 * len - s;
		for (k = m->n - 2; k > 0 && m->at[k] >= s; k--)
			;
	}
	*seg = k;
	*f = fmin(1.0, fmax(0.0, (s - m->at[k]) / (m->at[k + 1] - m->at[k])));
}

geom_vec_t world_mover_position(const world_mover_t *m, double t_s)
{
	int k, dir;
	double f;
	track_place(m, t_s, &k, &f, &dir);
	return geom_add(m->p[k], geom_scale(geom_sub(m->p[k + 1], m->p[k]), f));
}

geom_vec_t world_mover_velocity(const world_mover_t *m, double t_s)
{
	if (!(t_s >= 0.0))
		return geom_v(0.0, 0.0);
	int k, dir;
	double f;
	track_place(m, t_s, &k, &f, &dir);
	geom_vec_t e = geom_sub(m->p[k + 1], m->p[k]);
	return geom_scale(e, dir * m->speed / geom_len(e));
}

void world_mover_disc(const world_mover_t *m, double t_s, world_obstacle_t *o)
{
	geom_vec_t c = world_mover_position(m, t_s);
	memset(o, 0, sizeof *o);
	o->kind = WORLD_CIRCLE;
	o->line = m->line;
	o->surface = m->surface;
	o->cx = c.x;
	o->cy = c.y;
	o->r = m->r;
	o->bb[0] = c.x - m->r;
	o->bb[1] = c.y - m->r;
	o->bb[2] = c.x + m->r;
	o->bb[3] = c.y + m->r;
}

double world_movers_clearance(const world_t *w, double t_s, double x, double y, double r,
                              int *nearest)
{
	double best = INFINITY;
	int who = -1;
	for (int k = 0; k < w->n_movers; k++) {
		const world_mover_t *m = &w->movers[k];
		double d = geom_dist(geom_v(x, y), world_mover_position(m, t_s)) - m->r - r;
		if (d < best) {
			best = d;
			who = k;
		}
	}
	if (nearest)
		*nearest = who;
	return best;
}

double world_clearance_at(const world_t *w, double t_s, double x, double y, double r, int *mover)
{
	int k;
	double fixed = world_clearance(w, x, y, r, NULL);
	double moving = world_movers_clearance(w, t_s, x, y, r, &k);
	if (mover)
		*mover = moving < fixed ? k : -1;
	return fmin(fixed, moving);
}

int world_sonar_range_at(const world_t *w, double t_s, double sx, double sy, double dir_deg,
                         double half_deg, double max_cm, double *range, geom_vec_t *hit)
{
	double best = INFINITY;
	geom_vec_t best_pt = geom_v(NAN, NAN);
	if (world_sonar_range(w, sx, sy, dir_deg, half_deg, max_cm, &best, &best_pt) == 0)
		best = INFINITY;
	if (w->n_movers > 0) {
		geom_sector_t s = geom_sector(geom_v(sx, sy), dir_deg * GEOM_DEG, half_deg * GEOM_DEG);
		for (int k = 0; k < w->n_movers; k++) {
			double d;
			geom_vec_t pt;
			const world_mover_t *m = &w->movers[k];
			if (geom_sector_circle(&s, world_mover_position(m, t_s), m->r, &d, &pt) && d < best) {
				best = d;
				best_pt = pt;
			}
		}
	}
	if (!(best <= max_cm))
		return 0;
	if (range)
		*range = best;
	if (hit)
		*hit = best_pt;
	return 1;
}

double world_closing_speed(double x, double y, double vx, double vy, geom_vec_t c)
{
	geom_vec_t d = geom_sub(c, geom_v(x, y));
	double len = geom_len(d);
	if (!(len > 0.0))
		return 0.0;
	return (vx * d.x + vy * d.y) / len;
}
