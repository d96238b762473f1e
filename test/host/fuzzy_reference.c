/* fuzzy_reference: see fuzzy_reference.h. */
#include "fuzzy_reference.h"

#include <math.h>
#include <stdlib.h>

double fuzzy_ref_membership(double a, double b, double c, double d, double x)
{
	if (x < a || x > d)
		return 0.0;
	if (x < b)
		return (x - a) / (b - a);
	if (x <= c)
		return 1.0;
	if (x < d)
		return (d - x) / (d - c);
	return (c == d) ? 1.0 : 0.0; /* x == d */
}

typedef struct {
	double a, b, c, d, h;
} clipped_t;

static double aggregated(const clipped_t *t, int n, double x)
{
	double m = 0.0;
	for (int i = 0; i < n; i++) {
		double v = fuzzy_ref_membership(t[i].a, t[i].b, t[i].c, t[i].d, x);
		if (v > t[i].h)
			v = t[i].h;
		if (v > m)
			m = v;
	}
	return m;
}

static int cmp_double(const void *p, const void *q)
{
	double x = *(const double *)p, y = *(const double *)q;
	return (x > y) - (x < y);
}

/* A linear piece y = s·x + k on [x0, x1]. */
typedef struct {
	double s, k, x0, x1;
} line_t;

static int pieces_of(const clipped_t *t, line_t out[4])
{
	int n = 0;
	if (t->b > t->a)
		out[n++] = (line_t){ 1.0 / (t->b - t->a), -t->a / (t->b - t->a), t->a, t->b };
	if (t->d > t->c)
		out[n++] = (line_t){ -1.0 / (t->d - t->c), t->d / (t->d - t->c), t->c, t->d };
	out[n++] = (line_t){ 0.0, t->h, t->a, t->d }; /* clip level */
	out[n++] = (line_t){ 0.0, 1.0, t->b, t->c };  /* plateau */
	return n;
}

static double centroid(const clipped_t *t, int n, double lo, double hi, double *area_out)
{
	double xs[1024];
	int nx = 0;
	xs[nx++] = lo;
	xs[nx++] = hi;
	line_t lines[4 * FUZZY_MAX_TERMS];
	int nl = 0;
	for (int i = 0; i < n; i++) {
		xs[nx++] = t[i].a;
		xs[nx++] = t[i].b;
		xs[nx++] = t[i].c;
		xs[nx++] = t[i].d;
		nl += pieces_of(&t[i], &lines[nl]);
	}
	for (int i = 0; i < nl; i++)
		for (int j = i + 1; j < nl; j++) {
			double ds = lines[i].s - lines[j].s;
			if (ds == 0.0)
				continue;
			double x = (lines[j].k - lines[i].k) / ds;
			if (x > lo && x < hi && nx < 1024)
				xs[nx++] = x;
		}
	qsort(xs, (size_t)nx, sizeof xs[0], cmp_double);

	double area = 0.0, moment = 0.0;
	for (int i = 0; i + 1 < nx; i++) {
		double x0 = xs[i], x1 = xs[i + 1];
		if (x0 < lo || x1 > hi || x1 - x0 <= 0.0)
			continue;
		/* Linear on [x0, x1]: sample just inside both ends, extrapolate to the ends. */
		double e = (x1 - x0) * 1e-9;
		double y0 = aggregated(t, n, x0 + e), y1 = aggregated(t, n, x1 - e);
		double slope = (y1 - y0) / ((x1 - e) - (x0 + e));
		y0 -= slope * e;
		y1 += slope * e;
		double w = x1 - x0;
		area += w * (y0 + y1) / 2.0;
		/* ∫ x·y over the piece, y linear: w/6 · (x0(2y0 + y1) + x1(y0 + 2y1)) */
		moment += w / 6.0 * (x0 * (2 * y0 + y1) + x1 * (y0 + 2 * y1));
	}
	*area_out = area;
	return area > 0.0 ? moment / area : 0.0;
}

double fuzzy_ref_eval(const fuzzy_system_t *sys, int in0, int in1, int side)
{
	return fuzzy_ref_eval_at(sys, in0, in1, side, NULL);
}

double fuzzy_ref_eval_at(const fuzzy_system_t *sys, double in0, double in1, int side,
                         fuzzy_ref_info_t *info)
{
	const fuzzy_input_t *v0 = &sys->in[0], *v1 = &sys->in[1];
	double x0 = in0 < v0->min ? v0->min : in0 > v0->max ? v0->max : in0;
	double x1 = in1 < v1->min ? v1->min : in1 > v1->max ? v1->max : in1;
	double h[FUZZY_MAX_TERMS] = { 0 };
	for (int i = 0; i < v0->n_terms; i++) {
		const fuzzy_in_term_t *p = &v0->terms[i];
		double m0 = fuzzy_ref_membership(p->a, p->b, p->c, p->d, x0);
		for (int j = 0; j < v1->n_terms; j++) {
			const fuzzy_in_term_t *q = &v1->terms[j];
			double m1 = fuzzy_ref_membership(q->a, q->b, q->c, q->d, x1);
			const fuzzy_rule_t *cell = &sys->rules[i * v1->n_terms + j];
			int k = cell->out[side];
			double w = m0 < m1 ? m0 : m1;
			if (k != FUZZY_NO_TERM && w > h[k])
				h[k] = w;
		}
	}
	clipped_t all[FUZZY_MAX_TERMS], left[FUZZY_MAX_TERMS], right[FUZZY_MAX_TERMS];
	int n_all = 0, n_left = 0, n_right = 0;
	for (int k = 0; k < sys->out.n_terms; k++) {
		if (h[k] <= 0.0)
			continue;
		const fuzzy_out_term_t *o = &sys->out.terms[k];
		clipped_t c = { o->a, o->b, o->c, o->d, h[k] };
		all[n_all++] = c;
		if (o->a >= 0)
			left[n_left++] = c;
		else
			right[n_right++] = c;
	}
	double area;
	if (info) {
		const clipped_t *kept = all;
		int n_kept = n_all;
		if (n_left && n_right && !sys->out.mamdani_only) {
			kept = side == FUZZY_SIDE_L ? left : right;
			n_kept = side == FUZZY_SIDE_L ? n_left : n_right;
		}
		info->split = n_left && n_right && !sys->out.mamdani_only;
		info->kept_height = 0;
		for (int i = 0; i < n_kept; i++)
			info->kept_height = kept[i].h > info->kept_height ? kept[i].h : info->kept_height;
	}
	if (sys->out.mamdani_only)
		n_left = n_right = 0; /* no side rule: plain Mamdani */
	double theta;
	if (n_left && n_right) /* mass on both sides: only the σ side */
		theta = side == FUZZY_SIDE_L ? centroid(left, n_left, 0, sys->out.max, &area)
		                             : centroid(right, n_right, sys->out.min, 0, &area);
	else
		theta = centroid(all, n_all, sys->out.min, sys->out.max, &area);
	if (info)
		info->area = area;
	return theta;
}
