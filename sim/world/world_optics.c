/* world_optics: see world_optics.h. */
#include "world/world_optics.h"

#include <math.h>

#include "world/world_index.h"
#include "world/world_mover.h"

typedef struct {
	const world_t *w;
	geom_vec_t o, u;
	double best;          /* nearest surface that is not glass */
	world_obstacle_t hit; /* what it belongs to (a copy: a mover's disc is made on the fly) */
} light_t;

static void consider(light_t *c, const world_obstacle_t *ob)
{
	double t;
	if (ob->surface & WORLD_SURF_GLASS)
		return; /* transparent: the light goes through */
	int found = ob->kind == WORLD_CIRCLE
	                    ? geom_ray_circle(c->o, c->u, geom_v(ob->cx, ob->cy), ob->r, &t)
	                    : geom_ray_poly(c->o, c->u, ob->v, ob->n, &t);
	if (found && t < c->best) {
		c->best = t;
		c->hit = *ob;
	}
}

static int visit_light(void *ctx, int i)
{
	light_t *c = ctx;
	consider(c, &c->w->obs[i]);
	return 0;
}

/* Outward unit normal of obstacle ob at its boundary point p. */
static geom_vec_t normal_at(const world_obstacle_t *ob, geom_vec_t p)
{
	if (ob->kind == WORLD_CIRCLE) {
		geom_vec_t d = geom_sub(p, geom_v(ob->cx, ob->cy));
		double len = geom_len(d);
		return len > 0 ? geom_scale(d, 1.0 / len) : geom_v(1, 0);
	}
	/* The edge p lies on (the nearest one); a CCW polygon's outward normal is the edge
	 * turned clockwise. */
	int best = 0;
	double best_d = INFINITY;
	for (int j = 0; j < ob->n; j++) {
		double d = geom_point_seg_dist(p, ob->v[j], ob->v[(j + 1) % ob->n], NULL);
		if (d < best_d) {
			best_d = d;
			best = j;
		}
	}
	geom_vec_t e = geom_sub(ob->v[(best + 1) % ob->n], ob->v[best]);
	double len = geom_len(e);
	return len > 0 ? geom_v(e.y / len, -e.x / len) : geom_v(1, 0);
}

/* The ray against the static world and, when t_s is given, the movers where they are then. */
static int ray(const world_t *w, const double *t_s, double sx, double sy, double dir_deg,
               double max_cm, double *dist)
{
	light_t c = { w, geom_v(sx, sy), geom_dir(dir_deg * GEOM_DEG), INFINITY, { 0 } };
	int movers = t_s && w->n_movers > 0;
	if (!(max_cm >= 0.0) || !isfinite(max_cm) || (w->n_obstacles == 0 && !movers))
		return 0;
	if (w->n_obstacles > 0) {
		world_region_t rg = world_region_segment(c.o, geom_add(c.o, geom_scale(c.u, max_cm)), 0.0);
		world_near(w, &rg, visit_light, &c);
	}
	for (int k = 0; movers && k < w->n_movers; k++) {
		world_obstacle_t disc;
		world_mover_disc(&w->movers[k], *t_s, &disc);
		consider(&c, &disc);
	}
	if (!(c.best <= max_cm))
		return 0;
	const world_obstacle_t *ob = &c.hit;
	if (ob->surface & WORLD_SURF_DARK)
		return 0; /* absorbed */
	if (c.best > 0) {
		geom_vec_t n = normal_at(ob, geom_add(c.o, geom_scale(c.u, c.best)));
		if (-geom_dot(c.u, n) < cos(WORLD_IR_MAX_INCIDENCE_DEG * GEOM_DEG))
			return 0; /* grazing */
	}
	*dist = c.best;
	return 1;
}

int world_ir_ray(const world_t *w, double sx, double sy, double dir_deg, double max_cm,
                 double *dist)
{
	return ray(w, NULL, sx, sy, dir_deg, max_cm, dist);
}

static int beam(const world_t *w, const double *t_s, double sx, double sy, double dir_deg,
                double half_deg, double max_cm, double *dist)
{
	double inv = 0.0;
	int n = 0;
	for (int j = -1; j <= 1; j++) {
		double d;
		if (!ray(w, t_s, sx, sy, dir_deg + j * half_deg, max_cm, &d))
			continue;
		if (d <= 0.0) { /* touching: the spot is at the lens */
			*dist = 0.0;
			return 1;
		}
		inv += 1.0 / d;
		n++;
	}
	if (n == 0)
		return 0;
	*dist = n / inv;
	return 1;
}

int world_ir_beam(const world_t *w, double sx, double sy, double dir_deg, double half_deg,
                  double max_cm, double *dist)
{
	return beam(w, NULL, sx, sy, dir_deg, half_deg, max_cm, dist);
}

int world_ir_beam_at(const world_t *w, double t_s, double sx, double sy, double dir_deg,
                     double half_deg, double max_cm, double *dist)
{
	return beam(w, &t_s, sx, sy, dir_deg, half_deg, max_cm, dist);
}
