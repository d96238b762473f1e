/* nav_fixture: see nav_fixture.h. */
#include "nav_fixture.h"

#include <math.h>
#include <string.h>

#include "robot.h"

#define PI 3.14159265358979323846

void navfx_clear(navfx_t *f)
{
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++)
		f->sonar.range_cm[i] = NAV_RANGE_NONE;
	f->sonar.fault_mask = 0;
	f->sonar.fresh_mask = 0x1F;
}

void navfx_goal(navfx_t *f, int32_t x_mm, int32_t y_mm, uint16_t tol_mm)
{
	nav_set_goal(&f->nav, x_mm, y_mm, tol_mm);
	nav_go(&f->nav);
}

void navfx_init(navfx_t *f)
{
	memset(f, 0, sizeof *f);
	nav_init(&f->nav);
	/* The scenes of the tests are worked out with P anywhere on a return's arc. */
	nav_set_p_cone(&f->nav, ROBOT_SONAR_CONE_HALF_DEG * 100);
	navfx_clear(f);
	f->now_ms = 1000;
	navfx_goal(f, 3000, 0, 0);
}

void navfx_step(navfx_t *f, uint32_t dt_ms)
{
	f->now_ms += dt_ms;
	nav_step(&f->nav, &f->pose, &f->sonar, f->now_ms, &f->out);
}

double navref_wrap_deg(double a)
{
	a = fmod(a, 360.0);
	if (a > 180.0)
		a -= 360.0;
	if (a <= -180.0)
		a += 360.0;
	return a;
}

static const int bearings[ROBOT_SONAR_COUNT] = ROBOT_SONAR_BEARINGS_DEG;

/* cos and sin of the cone offsets -15.00°..15.00° in 0.01° steps, computed once; and of the
 * near returns' wider cone (nav_config.h, NAV_NEAR_CONE_MM), -22.00°..22.00°. */
#define STEPS      3001
#define NEAR_STEPS (200 * NAV_NEAR_CONE_HALF_DEG + 1)
static double phi_cos[STEPS], phi_sin[STEPS], near_cos[NEAR_STEPS], near_sin[NEAR_STEPS];

static void phi_table(void)
{
	if (phi_cos[0] != 0.0)
		return;
	for (int k = 0; k < STEPS; k++) {
		double phi = (k - 1500) / 100.0 * PI / 180.0;
		phi_cos[k] = cos(phi);
		phi_sin[k] = sin(phi);
	}
	for (int k = 0; k < NEAR_STEPS; k++) {
		double phi = (k - 100 * NAV_NEAR_CONE_HALF_DEG) / 100.0 * PI / 180.0;
		near_cos[k] = cos(phi);
		near_sin[k] = sin(phi);
	}
}

/* The arc of sensor i, range r_mm, in a frame where the robot's heading is at angle psi0
 * (deg): its points are (sx + r cos(axis + phi), sy + r sin(axis + phi)). */
typedef struct {
	double sx, sy, rc, rs;
} ref_arc_t;

static ref_arc_t ref_arc(int i, double psi0, double r_mm)
{
	double axis = (psi0 + bearings[i]) * PI / 180.0;
	ref_arc_t a = { ROBOT_BODY_RADIUS_MM * cos(axis), ROBOT_BODY_RADIUS_MM * sin(axis),
		            r_mm * cos(axis), r_mm * sin(axis) };
	phi_table();
	return a;
}

/* Point k (0..STEPS-1: offset (k - 1500) / 100 degrees). */
static void arc_pt(const ref_arc_t *a, int k, double *x, double *y)
{
	*x = a->sx + a->rc * phi_cos[k] - a->rs * phi_sin[k];
	*y = a->sy + a->rs * phi_cos[k] + a->rc * phi_sin[k];
}

static double range_mm(uint16_t cm)
{
	if (cm > ROBOT_SONAR_MAX_CM)
		return 0;
	if (cm < ROBOT_SONAR_MIN_CM)
		cm = ROBOT_SONAR_MIN_CM;
	return cm * 10.0;
}

void navref_find_p(const nav_t *n, double x0, double y0, double heading_deg, double gx, double gy,
                   const uint16_t range_cm[ROBOT_SONAR_COUNT], uint8_t faulty, navref_p_t *out)
{
	const nav_params_t *p = &n->params;
	double hw = ROBOT_BODY_RADIUS_MM + p->corridor_margin_mm, R = p->search_radius_mm;
	double goal_dist = hypot(gx - x0, gy - y0);
	double beta = atan2(gy - y0, gx - x0) * 180.0 / PI;
	double psi0 = navref_wrap_deg(heading_deg - beta);
	memset(out, 0, sizeof *out);
	out->psi0 = psi0;
	out->runner_up_d = 1e9;
	out->edge_margin = 1e9;
	double best_d = 1e9;
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++) {
		double r = range_mm(range_cm[i]);
		if ((faulty >> i) & 1 || r == 0)
			continue;
		int found = 0, in_corridor = 0, cut = 0;
		double bx = 0, by = 0, bd = 0, min_ay = 1e9;
		ref_arc_t a = ref_arc(i, psi0, r);
		/* P's part of the cone: p_cone_cdeg each side of the axis (k in 0.01° steps). */
		for (int k = 1500 - n->p_cone_cdeg; k <= 1500 + n->p_cone_cdeg; k++) {
			double x, y;
			arc_pt(&a, k, &x, &y);
			if (x >= 0 && fabs(y) < min_ay)
				min_ay = fabs(y);
			if (fabs(y) > hw)
				continue;
			in_corridor = 1;
			double d = hypot(x, y);
			if (x < 0 || x > goal_dist || d > R) {
				cut = 1;
				continue;
			}
			if (!found || fabs(y) < fabs(by) || (fabs(y) == fabs(by) && d < bd)) {
				found = 1;
				bx = x;
				by = y;
				bd = d;
			}
		}
		if (in_corridor && cut)
			out->cut = 1;
		/* How near the corridor's edge this arc's decision is (inside or outside). */
		double m = fabs(hw - (found ? fabs(by) : min_ay));
		if (m < out->edge_margin)
			out->edge_margin = m;
		if (!found)
			continue;
		if (bd < best_d) {
			if (out->found)
				out->runner_up_d = best_d;
			best_d = bd;
			out->found = 1;
			out->sensor = i;
			out->x = bx;
			out->y = by;
			out->d = bd;
			out->alpha_deg = atan2(by, bx) * 180.0 / PI;
			out->bound_margin = fmin(goal_dist - bx, R - bd);
		} else if (bd < out->runner_up_d) {
			out->runner_up_d = bd;
		}
	}
}

double navref_arc_distance(int i, double psi0, uint16_t r_cm, double x, double y)
{
	double best = 1e9;
	ref_arc_t a = ref_arc(i, psi0, range_mm(r_cm));
	for (int k = 0; k < STEPS; k++) {
		double ax, ay;
		arc_pt(&a, k, &ax, &ay);
		double dd = hypot(ax - x, ay - y);
		if (dd < best)
			best = dd;
	}
	return best;
}

double navref_path_mm(const nav_params_t *p, const uint16_t range_cm[ROBOT_SONAR_COUNT],
                      uint8_t faulty)
{
	double hw = ROBOT_BODY_RADIUS_MM + p->path_margin_mm, best = -1;
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++) {
		double r = range_mm(range_cm[i]);
		if ((faulty >> i) & 1 || r == 0)
			continue;
		ref_arc_t a = ref_arc(i, 0.0, r);
		int wide = r < NAV_NEAR_CONE_MM; /* the firmware's wider cone for near returns */
		for (int k = 0; k < (wide ? NEAR_STEPS : STEPS); k++) {
			double x, y;
			if (wide) {
				x = a.sx + a.rc * near_cos[k] - a.rs * near_sin[k];
				y = a.sy + a.rs * near_cos[k] + a.rc * near_sin[k];
			} else {
				arc_pt(&a, k, &x, &y);
			}
			if (x >= 0 && fabs(y) <= hw && (best < 0 || x < best))
				best = x;
		}
	}
	/* The firmware looks no farther than the obstacle ramp's start. */
	return best >= p->slow_mm ? -1 : best;
}
