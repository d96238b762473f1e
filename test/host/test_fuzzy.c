/* Host tests of the fuzzy engine (src/fuzzy) against the paper's sets and rules as the
 * project reads them (docs/design.md) and a double reference. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fuzzy.h"
#include "fuzzy_reference.h"
#include "fuzzy_test_systems.h"
#include "testlib.h"

static const fuzzy_system_t *const sys = &fuzzy_obstacle_system;

static fuzzy_engine_t *engine(void)
{
	static fuzzy_engine_t e;
	static int ready;
	if (!ready) {
		CHECK_EQ(fuzzy_init(&e, sys), FUZZY_OK);
		ready = 1;
	}
	return &e;
}

#define CM FUZZY_D_PER_CM /* d's units in a cm */

/* θ in degrees from the engine, d and α in the engine's units. */
static double theta_raw(int d, int alpha_cdeg, int side)
{
	fuzzy_result_t r;
	fuzzy_eval(engine(), (int16_t)d, (int16_t)alpha_cdeg, (uint8_t)side, &r);
	return r.out / 100.0;
}

/* θ in degrees from the engine, d in whole cm. */
static double theta(int d_cm, int alpha_cdeg, int side)
{
	return theta_raw(d_cm * CM, alpha_cdeg, side);
}

TEST(test_fuzzy_init_accepts_paper_tables)
{
	fuzzy_engine_t e;
	CHECK_EQ(fuzzy_init(&e, sys), FUZZY_OK);
	/* Neighbouring θ terms of the symmetric partition cross at height 0.5. */
	for (int i = 0; i < FUZZY_A_TERMS - 1; i++)
		CHECK_EQ(e.pair_peak[i], FUZZY_ONE / 2);
}

TEST(test_fuzzy_matches_reference_on_dense_grid)
{
	double worst = 0.0;
	int worst_d = 0, worst_a = 0, worst_s = 0;
	long points = 0;
	for (int side = FUZZY_SIDE_L; side <= FUZZY_SIDE_R; side++)
		for (int d = 0; d <= 400; d++)
			for (int a = -9000; a <= 9000; a += 50) {
				double got = theta(d, a, side);
				double want = fuzzy_ref_eval(sys, d * CM, a, side);
				double err = fabs(got - want);
				points++;
				if (err > worst) {
					worst = err;
					worst_d = d;
					worst_a = a;
					worst_s = side;
				}
			}
	printf("  dense grid: %ld points, worst |θ - reference| = %.4f° at d=%d α=%.2f σ=%c\n", points,
	       worst, worst_d, worst_a / 100.0, worst_s == FUZZY_SIDE_L ? 'L' : 'R');
	CHECK_EQ(points, 2L * 401 * 361);
	CHECK_MSG(worst <= 0.25, "worst error %.4f° exceeds 0.25°", worst);
}

/* A deterministic uniform draw in [lo, hi). */
static double uniform(uint64_t *state, double lo, double hi)
{
	*state = *state * 6364136223846793005ULL + 1442695040888963407ULL;
	return lo + (hi - lo) * (double)(*state >> 11) / 9007199254740992.0;
}

/* Near the points where the foot of a d term meets the edge of ZE (d = 20, 60 or 100 cm,
 * |α| = 20°), the split leaves on the σ side two rules clipped at two vanishing heights
 * (one set by d, one by α), and θ is their ratio: it has no limit at the corner itself
 * (test_fuzzy_corners_have_no_limit) and no input resolution bounds its error near it.
 * Within 1.5 cm and 1.5° of those corners. */
static int near_corner(double d_cm, double a_deg)
{
	static const double feet[] = { 20, 60, 100 };
	double off = fabs(fabs(a_deg) - 20);
	for (int i = 0; i < 3; i++)
		if (fabs(d_cm - feet[i]) <= 1.5 && off <= 1.5)
			return 1;
	return 0;
}

/* The inputs' resolution: θ from the engine at a real (d, α) quantised to its units (d to
 * 1/8 mm, α to 0.01°) within 0.1° of the exact θ at (d, α) itself, over 1,000,000 random
 * points per side, 3/4 of them where d's terms change (d < 110 cm), half of them
 * along the edges of ZE, where the surface is steepest. Not comparable, and counted apart:
 * points whose quantised input lies across one of θ's jumps (where the side rule starts
 * or stops splitting) from the real one, and the neighbourhoods of the corners above.
 * Whole centimetres, as the engine once took d, are measured alongside. */
TEST(test_fuzzy_within_0_1_deg_of_continuous_result)
{
	uint64_t rng = 12345;
	double worst = 0, worst_corner = 0, worst_cm = 0, wd = 0, wa = 0;
	long points = 0, at_jumps = 0, at_corners = 0;
	for (int side = FUZZY_SIDE_L; side <= FUZZY_SIDE_R; side++)
		for (long i = 0; i < 1000000; i++) {
			double d = i % 4 ? uniform(&rng, 0, 110) : uniform(&rng, 0, 400);
			double a = uniform(&rng, -90, 90);
			if (i % 2) /* along an edge of ZE */
				a = (i % 4 == 1 ? 20 : -20) + uniform(&rng, -2, 2);
			int qd = (int)lround(d * CM), qa = (int)lround(a * 100);
			fuzzy_ref_info_t exact, quantised;
			double want = fuzzy_ref_eval_at(sys, d * CM, a * 100, side, &exact);
			fuzzy_ref_eval_at(sys, qd, qa, side, &quantised);
			if (exact.split != quantised.split) {
				at_jumps++;
				continue;
			}
			double err = fabs(theta_raw(qd, qa, side) - want);
			if (near_corner(d, a)) {
				at_corners++;
				worst_corner = err > worst_corner ? err : worst_corner;
				continue;
			}
			points++;
			if (err > worst) {
				worst = err;
				wd = d;
				wa = a;
			}
			fuzzy_ref_info_t cm;
			fuzzy_ref_eval_at(sys, lround(d) * CM, qa, side, &cm);
			if (cm.split == exact.split) {
				double err_cm = fabs(theta(lround(d), qa, side) - want);
				worst_cm = err_cm > worst_cm ? err_cm : worst_cm;
			}
		}
	printf("  fractional inputs: %ld points, worst |θ - exact| = %.4f° at d=%.4f cm α=%.4f°;"
	       " with d in whole cm: %.3f°\n",
	       points, worst, wd, wa, worst_cm);
	printf("  apart: %ld across a jump of the side rule, %ld near a corner (worst there %.3f°)\n",
	       at_jumps, at_corners, worst_corner);
	CHECK_MSG(worst <= 0.1, "worst error %.4f° exceeds 0.1°", worst);
	CHECK(at_jumps + at_corners < points / 20); /* the exclusions stay small */
	/* The example, where the surface is steep. */
	double want = fuzzy_ref_eval_at(sys, 58.5 * CM, -1900, FUZZY_SIDE_L, NULL);
	double got = theta_raw((int)lround(58.5 * CM), -1900, FUZZY_SIDE_L);
	CHECK_NEAR(got, want, 0.1);
	printf("  d=58.5 cm α=-19°: exact %.4f°, engine %.4f°; whole cm 58: %.2f°, 59: %.2f°\n", want,
	       got, theta(58, -1900, FUZZY_SIDE_L), theta(59, -1900, FUZZY_SIDE_L));
}

/* θ near a corner of near_corner() depends on the direction it is approached from. */
TEST(test_fuzzy_corners_have_no_limit)
{
	/* Towards (60 cm, 20°) with NEAR's height t/40 and ZE's t/20 (ratio 1/2), or NEAR's
	 * 2t/40 and ZE's t/40 (NEAR above ZE: only ZE's height counts). */
	for (double t = 0.1; t >= 0.0001; t /= 10) {
		double a = fuzzy_ref_eval_at(sys, (60 - t) * CM, (20 - t) * 100, FUZZY_SIDE_L, NULL);
		double b = fuzzy_ref_eval_at(sys, (60 - t) * CM, (20 - t / 2) * 100, FUZZY_SIDE_L, NULL);
		CHECK_MSG(fabs(a - b) > 5, "t=%g: %.3f° vs %.3f°", t, a, b);
	}
}

TEST(test_fuzzy_reference_is_independent_of_engine_shape_trick)
{
	/* Known closed-form values: PB clipped at 1 has centroid 2783.33/40; PS unclipped 20. */
	CHECK_NEAR(fuzzy_ref_eval(sys, 0, -9000, FUZZY_SIDE_L),
	           (8000.0 / 3 + 8000 + 2250 * 20) / 20 / 40, 1e-6);
	CHECK_NEAR(fuzzy_ref_eval(sys, 300 * CM, -2000, FUZZY_SIDE_L), 20.0, 1e-9);
	CHECK_NEAR(theta(0, -9000, FUZZY_SIDE_L), 69.58, 0.01);
}

static void check_term_breakpoints(const fuzzy_input_t *v, const char *name)
{
	for (int i = 0; i < v->n_terms; i++) {
		const fuzzy_in_term_t *t = &v->terms[i];
		/* Feet are 0 except at a shoulder, the core is 1. */
		CHECK_MSG(fuzzy_membership(t, t->a) == (t->a == t->b ? FUZZY_ONE : 0), "%s term %d at a",
		          name, i);
		CHECK_MSG(fuzzy_membership(t, t->b) == FUZZY_ONE, "%s term %d at b", name, i);
		CHECK_MSG(fuzzy_membership(t, t->c) == FUZZY_ONE, "%s term %d at c", name, i);
		CHECK_MSG(fuzzy_membership(t, t->d) == (t->c == t->d ? FUZZY_ONE : 0), "%s term %d at d",
		          name, i);
		/* Edge midpoints are 0.5 within one Q15 step; just outside the feet, 0. */
		if (t->b > t->a && (t->b - t->a) % 2 == 0)
			CHECK_NEAR(fuzzy_membership(t, (int16_t)((t->a + t->b) / 2)), FUZZY_ONE / 2, 1);
		if (t->d > t->c && (t->d - t->c) % 2 == 0)
			CHECK_NEAR(fuzzy_membership(t, (int16_t)((t->c + t->d) / 2)), FUZZY_ONE / 2, 1);
		if (t->a > v->min)
			CHECK_EQ(fuzzy_membership(t, (int16_t)(t->a - 1)), 0);
		if (t->d < v->max)
			CHECK_EQ(fuzzy_membership(t, (int16_t)(t->d + 1)), 0);
	}
}

TEST(test_fuzzy_membership_at_every_breakpoint)
{
	check_term_breakpoints(&sys->in[0], "d");
	check_term_breakpoints(&sys->in[1], "alpha");
	/* The sets' numbers, spot-checked against the text rather than the table. */
	CHECK_EQ(fuzzy_membership(&sys->in[0].terms[FUZZY_D_NEAR], 40 * CM), FUZZY_ONE / 2);
	CHECK_EQ(fuzzy_membership(&sys->in[0].terms[FUZZY_D_FAR], 400 * CM), FUZZY_ONE);
	CHECK_EQ(fuzzy_membership(&sys->in[1].terms[FUZZY_PB], 9000), FUZZY_ONE);
	CHECK_EQ(fuzzy_membership(&sys->in[1].terms[FUZZY_NB], -6000), FUZZY_ONE);
}

TEST(test_fuzzy_membership_is_accurate_everywhere)
{
	for (int v = 0; v < 2; v++) {
		const fuzzy_input_t *in = &sys->in[v];
		for (int i = 0; i < in->n_terms; i++) {
			const fuzzy_in_term_t *t = &in->terms[i];
			for (int x = in->min; x <= in->max; x++) {
				double want = fuzzy_ref_membership(t->a, t->b, t->c, t->d, x) * FUZZY_ONE;
				double got = fuzzy_membership(t, (int16_t)x);
				if (fabs(got - want) > 1.0) {
					CHECK_MSG(0, "var %d term %d x=%d: %f vs %f", v, i, x, got, want);
					break;
				}
			}
		}
	}
}

/* The rule table, written out independently of fuzzy_rules.c. */
static const char *const spec_table[3][7] = {
	/* NB    NM    NS    ZE       PS    PM    PB */
	{ "PB", "PB", "PB", "PB/NB", "NB", "NB", "NB" }, /* NEAR */
	{ "PB", "PM", "PM", "PM/NM", "NM", "NM", "NB" }, /* MIDDLE */
	{ "PB", "PM", "PS", "PS/NS", "NS", "NM", "NB" }, /* FAR */
};
static const int spec_numbers[3][7] = {
	{ 21, 20, 19, 18, 15, 16, 17 },
	{ 14, 13, 12, 11, 8, 9, 10 },
	{ 7, 6, 5, 4, 1, 2, 3 },
};
static const char *const term_names[7] = { "NB", "NM", "NS", "ZE", "PS", "PM", "PB" };

static int term_index(const char *name)
{
	for (int i = 0; i < 7; i++)
		if (strncmp(name, term_names[i], 2) == 0)
			return i;
	return -1;
}

/* Centroid of an unclipped θ term, from the reference. */
static double term_centroid(int k)
{
	const fuzzy_out_term_t *o = &sys->out.terms[k];
	double area = 0, moment = 0;
	for (double x = o->a; x < o->d; x += 0.001) {
		double m = fuzzy_ref_membership(o->a, o->b, o->c, o->d, x + 0.0005);
		area += m;
		moment += m * (x + 0.0005);
	}
	return moment / area;
}

TEST(test_fuzzy_each_rule_fires_where_it_should)
{
	/* Core points of each term: there exactly one rule fires, with strength 1. */
	static const int d_core[3] = { 10, 60, 250 };
	static const int a_core[7] = { -7500, -4000, -2000, 0, 2000, 4000, 7500 };
	for (int i = 0; i < 3; i++)
		for (int j = 0; j < 7; j++)
			for (int side = FUZZY_SIDE_L; side <= FUZZY_SIDE_R; side++) {
				fuzzy_result_t r;
				fuzzy_eval(engine(), (int16_t)(d_core[i] * CM), (int16_t)a_core[j], (uint8_t)side,
				           &r);
				CHECK_EQ(r.n_fired, 1);
				CHECK_EQ(r.fired[0].number, spec_numbers[i][j]);
				CHECK_EQ(r.fired[0].strength, FUZZY_ONE);
				CHECK_EQ(fuzzy_rule_strength(&r, (uint8_t)spec_numbers[i][j]), FUZZY_ONE);
				const char *cell = spec_table[i][j];
				int k = term_index(side == FUZZY_SIDE_R && cell[2] == '/' ? cell + 3 : cell);
				CHECK_MSG(fabs(r.out / 100.0 - term_centroid(k)) <= 0.05,
				          "rule %d side %d: θ %.2f, want centroid of %s %.2f", spec_numbers[i][j],
				          side, r.out / 100.0, term_names[k], term_centroid(k));
				CHECK_EQ(!!(r.flags & FUZZY_FLAG_TWO_SIDED), j == FUZZY_ZE);
			}
}

TEST(test_fuzzy_rule_strengths_are_min_of_memberships)
{
	/* d = 40: NEAR 0.5, MIDDLE 0.5; α = 10°: ZE 0.5, PS 0.5 -> rules 18, 15, 11, 8 at 0.5. */
	fuzzy_result_t r;
	fuzzy_eval(engine(), 40 * CM, 1000, FUZZY_SIDE_R, &r);
	CHECK_EQ(r.n_fired, 4);
	CHECK_EQ(fuzzy_rule_strength(&r, 18), FUZZY_ONE / 2);
	CHECK_EQ(fuzzy_rule_strength(&r, 15), FUZZY_ONE / 2);
	CHECK_EQ(fuzzy_rule_strength(&r, 11), FUZZY_ONE / 2);
	CHECK_EQ(fuzzy_rule_strength(&r, 8), FUZZY_ONE / 2);
	CHECK_EQ(fuzzy_rule_strength(&r, 1), 0);
	/* d = 30: NEAR 0.75, MIDDLE 0.25; α = -45°: NB 0.25, NM 0.75. */
	fuzzy_eval(engine(), 30 * CM, -4500, FUZZY_SIDE_L, &r);
	CHECK_EQ(fuzzy_rule_strength(&r, 21), FUZZY_ONE / 4);
	CHECK_EQ(fuzzy_rule_strength(&r, 20), FUZZY_ONE * 3 / 4);
	CHECK_EQ(fuzzy_rule_strength(&r, 14), FUZZY_ONE / 4);
	CHECK_EQ(fuzzy_rule_strength(&r, 13), FUZZY_ONE / 4);
}

TEST(test_fuzzy_side_rule)
{
	fuzzy_result_t r;
	/* Obstacle dead ahead: the two alternatives must not cancel out. */
	for (int d = 0; d <= 400; d += 5) {
		fuzzy_eval(engine(), (int16_t)(d * CM), 0, FUZZY_SIDE_L, &r);
		CHECK(r.out >= 2000);
		fuzzy_eval(engine(), (int16_t)(d * CM), 0, FUZZY_SIDE_R, &r);
		CHECK(r.out <= -2000);
	}
	/* α = 10° far away: ZE (σ term) and PS (-> NS) both fire: split, σ side only. */
	fuzzy_eval(engine(), 200 * CM, 1000, FUZZY_SIDE_L, &r);
	CHECK(r.flags & FUZZY_FLAG_SPLIT);
	CHECK_NEAR(r.out, 2000, 1);
	fuzzy_eval(engine(), 200 * CM, 1000, FUZZY_SIDE_R, &r);
	CHECK(!(r.flags & FUZZY_FLAG_SPLIT)); /* both rules say NS: one side, plain Mamdani */
	CHECK_NEAR(r.out, -2000, 1);
	CHECK_EQ(r.side, FUZZY_SIDE_R);
	/* Off the ZE band the side is irrelevant: plain Mamdani, identical for L and R. */
	for (int d = 0; d <= 400; d += 7)
		for (int a = -9000; a <= 9000; a += 125) {
			if (a > -2000 && a < 2000)
				continue;
			CHECK_EQ(theta(d, a, FUZZY_SIDE_L) * 100, theta(d, a, FUZZY_SIDE_R) * 100);
		}
}

TEST(test_fuzzy_symmetry)
{
	for (int d = 0; d <= 400; d++)
		for (int a = -9000; a <= 9000; a += 25) {
			double l = theta(d, a, FUZZY_SIDE_L), rr = theta(d, -a, FUZZY_SIDE_R);
			if (l != -rr) {
				CHECK_MSG(0, "θ(%d, %d, L) = %.2f but θ(%d, %d, R) = %.2f", d, a, l, d, -a, rr);
				return;
			}
		}
}

/* Largest shift of a single θ term's centroid as its clip height varies: the ripple that
 * Mamdani clipping adds where every fired rule names the same term (see the next test). */
static double clip_ripple(void)
{
	double worst = 0;
	for (int k = 0; k < sys->out.n_terms; k++) {
		const fuzzy_out_term_t *o = &sys->out.terms[k];
		double lo = 1e9, hi = -1e9;
		for (double h = 0.01; h <= 1.0; h += 0.01) {
			double area = 0, moment = 0;
			for (double x = o->a; x < o->d; x += 0.01) {
				double m = fuzzy_ref_membership(o->a, o->b, o->c, o->d, x + 0.005);
				if (m > h)
					m = h;
				area += m;
				moment += m * (x + 0.005);
			}
			double c = fabs(moment / area);
			lo = c < lo ? c : lo;
			hi = c > hi ? c : hi;
		}
		worst = hi - lo > worst ? hi - lo : worst;
	}
	return worst;
}

TEST(test_fuzzy_deflection_falls_with_distance_off_ze_band)
{
	/* "The nearer the obstacle, the larger θ": from each term's core to the next, |θ| never
	 * grows. Between cores, clipping moves a lone term's centroid with its height (e.g.
	 * α = -60°: d = 40 gives 67.4°, d = 50 gives 68.5°, both from PB alone), so along d the
	 * rise is bounded by that ripple, computed from the table, not exceeded. */
	double ripple = clip_ripple() + 0.02;
	static const int cores[] = { 0, 20, 60, 100, 250, 400 };
	for (int a = -9000; a <= 9000; a += 50) {
		if (a > -2000 && a < 2000)
			continue;
		for (size_t i = 1; i < sizeof cores / sizeof cores[0]; i++)
			CHECK_MSG(fabs(theta(cores[i], a, FUZZY_SIDE_L)) <=
			                  fabs(theta(cores[i - 1], a, FUZZY_SIDE_L)) + 0.01,
			          "α=%d: |θ(d=%d)| > |θ(d=%d)|", a, cores[i], cores[i - 1]);
		double peak_far = 0;
		for (int d = 400; d >= 0; d--) {
			double t = fabs(theta(d, a, FUZZY_SIDE_L));
			CHECK_MSG(t + ripple >= peak_far,
			          "α=%d d=%d: |θ|=%.2f below farther %.2f by more than the ripple %.2f", a, d,
			          t, peak_far, ripple);
			peak_far = t > peak_far ? t : peak_far;
		}
	}
	printf("  clip ripple of a lone term: %.2f°\n", ripple);
	CHECK(ripple < 5.0);
}

TEST(test_fuzzy_never_near_zero_for_near_or_middle_in_ze_band)
{
	for (int d = 0; d < 100; d++)
		for (int a = -1950; a <= 1950; a += 50)
			for (int side = FUZZY_SIDE_L; side <= FUZZY_SIDE_R; side++) {
				double t = theta(d, a, side);
				double sign = side == FUZZY_SIDE_L ? 1.0 : -1.0;
				CHECK_MSG(t * sign >= 20.0, "d=%d α=%.1f σ=%d: θ=%.2f", d, a / 100.0, side, t);
			}
}

TEST(test_fuzzy_clamps_out_of_range_inputs)
{
	for (int side = FUZZY_SIDE_L; side <= FUZZY_SIDE_R; side++) {
		CHECK_EQ(theta_raw(-1, 3000, side), theta(0, 3000, side));
		CHECK_EQ(theta_raw(-32768, 3000, side), theta(0, 3000, side));
		CHECK_EQ(theta_raw(400 * CM + 1, -500, side), theta(400, -500, side));
		CHECK_EQ(theta_raw(32767, -500, side), theta(400, -500, side));
		CHECK_EQ(theta(50, 9001, side), theta(50, 9000, side));
		CHECK_EQ(theta(50, 32767, side), theta(50, 9000, side));
		CHECK_EQ(theta(50, -32768, side), theta(50, -9000, side));
	}
	/* Any side byte other than R is L. */
	CHECK_EQ(theta(50, 0, 7), theta(50, 0, FUZZY_SIDE_L));
	/* Output always within ±90°. */
	for (int d = -32768; d <= 32767; d += 211)
		for (int a = -20000; a <= 20000; a += 97) {
			double t = theta_raw(d, a, FUZZY_SIDE_L);
			CHECK(t >= -90.0 && t <= 90.0);
		}
}

/* ---- Malformed tables ------------------------------------------------------------- */

static fuzzy_in_term_t bad_in[2][FUZZY_MAX_TERMS];
static fuzzy_out_term_t bad_out[FUZZY_MAX_TERMS];
static fuzzy_rule_t bad_rules[FUZZY_MAX_TERMS * FUZZY_MAX_TERMS];
static fuzzy_system_t bad;

/* A writable copy of the paper's system, to break one thing at a time. */
static void copy_paper_system(void)
{
	memcpy(bad_in[0], sys->in[0].terms, sizeof(fuzzy_in_term_t) * sys->in[0].n_terms);
	memcpy(bad_in[1], sys->in[1].terms, sizeof(fuzzy_in_term_t) * sys->in[1].n_terms);
	memcpy(bad_out, sys->out.terms, sizeof(fuzzy_out_term_t) * sys->out.n_terms);
	memcpy(bad_rules, sys->rules, sizeof(fuzzy_rule_t) * sys->in[0].n_terms * sys->in[1].n_terms);
	bad = *sys;
	bad.in[0].terms = bad_in[0];
	bad.in[1].terms = bad_in[1];
	bad.out.terms = bad_out;
	bad.rules = bad_rules;
}

static void set_in_term(fuzzy_in_term_t *t, int a, int b, int c, int d)
{
	fuzzy_in_term_t n = FUZZY_IN_TERM(a, b, c, d);
	*t = n;
}

TEST(test_fuzzy_rejects_malformed_tables)
{
	fuzzy_engine_t e;
	copy_paper_system();
	CHECK_EQ(fuzzy_init(&e, &bad), FUZZY_OK);

	copy_paper_system(); /* unsorted breakpoints inside a term */
	set_in_term(&bad_in[0][1], 60 * CM, 20 * CM, 60 * CM, 100 * CM);
	CHECK_EQ(fuzzy_init(&e, &bad), FUZZY_ERR_TERM_SHAPE);
	CHECK(e.sys == NULL);

	copy_paper_system(); /* terms out of order */
	set_in_term(&bad_in[1][3], -4000, -2000, -2000, 0);
	set_in_term(&bad_in[1][2], -2000, 0, 0, 2000);
	CHECK_EQ(fuzzy_init(&e, &bad), FUZZY_ERR_UNSORTED);

	copy_paper_system(); /* three terms active at once */
	set_in_term(&bad_in[1][2], -4000, -2000, -2000, 500);
	CHECK_EQ(fuzzy_init(&e, &bad), FUZZY_ERR_OVERLAP);

	copy_paper_system(); /* hand-edited breakpoints that no longer match the derived slopes */
	bad_in[0][0].d = 70 * CM;
	CHECK_EQ(fuzzy_init(&e, &bad), FUZZY_ERR_DERIVED);

	copy_paper_system(); /* outside the universe */
	set_in_term(&bad_in[0][2], 60 * CM, 100 * CM, 400 * CM, 400 * CM + 1);
	CHECK_EQ(fuzzy_init(&e, &bad), FUZZY_ERR_TERM_SHAPE);

	copy_paper_system(); /* a rule naming a missing term */
	bad_rules[5].out[0] = bad_rules[5].out[1] = 7;
	CHECK_EQ(fuzzy_init(&e, &bad), FUZZY_ERR_RULE_TERM);

	copy_paper_system(); /* a half-empty cell */
	bad_rules[5].out[1] = FUZZY_NO_TERM;
	CHECK_EQ(fuzzy_init(&e, &bad), FUZZY_ERR_RULE_TERM);

	copy_paper_system(); /* a consequent straddling 0 (ZE) */
	bad_rules[0].out[0] = bad_rules[0].out[1] = FUZZY_ZE;
	CHECK_EQ(fuzzy_init(&e, &bad), FUZZY_ERR_RULE_SIDE);

	copy_paper_system(); /* a two-sided cell with its sides swapped */
	bad_rules[3].out[0] = FUZZY_NB;
	bad_rules[3].out[1] = FUZZY_PB;
	CHECK_EQ(fuzzy_init(&e, &bad), FUZZY_ERR_RULE_SIDE);

	copy_paper_system(); /* two rules with one number */
	bad_rules[1].number = bad_rules[0].number;
	CHECK_EQ(fuzzy_init(&e, &bad), FUZZY_ERR_RULE_NUMBER);

	copy_paper_system(); /* output neighbours overlapping across a plateau */
	bad_out[5] = (fuzzy_out_term_t)FUZZY_OUT_TERM(20, 40, 45, 65);
	CHECK_EQ(fuzzy_init(&e, &bad), FUZZY_ERR_OVERLAP);

	copy_paper_system(); /* an output term edited without its derived constants */
	bad_out[4].c = 25;
	CHECK_EQ(fuzzy_init(&e, &bad), FUZZY_ERR_DERIVED);

	copy_paper_system(); /* output universe beyond the engine's int16 constants */
	bad.out.min = -100;
	CHECK_EQ(fuzzy_init(&e, &bad), FUZZY_ERR_OUTPUT_RANGE);
	copy_paper_system();
	bad.out.scale = 0;
	CHECK_EQ(fuzzy_init(&e, &bad), FUZZY_ERR_OUTPUT_RANGE);

	copy_paper_system(); /* a two-sided cell without the side rule */
	bad.out.mamdani_only = 1;
	CHECK_EQ(fuzzy_init(&e, &bad), FUZZY_ERR_RULE_SIDE);
	copy_paper_system();
	bad.out.mamdani_only = 2;
	CHECK_EQ(fuzzy_init(&e, &bad), FUZZY_ERR_OUTPUT_RANGE);

	copy_paper_system(); /* too many / no terms */
	bad.in[1].n_terms = FUZZY_MAX_TERMS + 1;
	CHECK_EQ(fuzzy_init(&e, &bad), FUZZY_ERR_TERM_COUNT);
	copy_paper_system();
	bad.out.n_terms = 0;
	CHECK_EQ(fuzzy_init(&e, &bad), FUZZY_ERR_TERM_COUNT);
}

TEST(test_fuzzy_engine_is_generic_over_tables)
{
	/* A different rule base through the same engine: 2 x 3 terms, asymmetric output terms,
	 * an empty cell, a scale of 10 (test/lib/fuzzy_test_systems.h; test/sim/fuzzy_avr runs it
	 * on the AVR build). Compared with the reference on a grid. */
	const fuzzy_system_t *other = &fuzzy_test_other;
	fuzzy_engine_t e;
	CHECK_EQ(fuzzy_init(&e, other), FUZZY_OK);
	double worst = 0;
	for (int side = 0; side < 2; side++)
		for (int x0 = 0; x0 <= 100; x0++)
			for (int x1 = -100; x1 <= 100; x1++) {
				fuzzy_result_t r;
				fuzzy_eval(&e, (int16_t)x0, (int16_t)x1, (uint8_t)side, &r);
				double want = fuzzy_ref_eval(other, x0, x1, side);
				double err = fabs(r.out / 10.0 - want);
				worst = err > worst ? err : worst;
			}
	printf("  other table: worst error %.4f units (result resolution 0.1)\n", worst);
	CHECK(worst <= 0.1);
}

/* The largest constants the engine's pieces can have (fuzzy.c, fuzzy_init: |k2| <= 3·10125
 * for breakpoints on one side of 0): on each side a term falling over the whole side and
 * one rising from ±45 that crosses it at height 1/3, whose overlap clipped at that peak is a
 * piece with k2 = ∓30375. A constant beyond int16 would put θ tens of units off; the bar is
 * the engine's first accuracy target, 0.25 unit (where the split leaves one term clipped at
 * 1/200, h² is 0 or 1 in Q15: 0.11 unit). test/sim/fuzzy_avr runs the same system on the AVR build. */
TEST(test_fuzzy_exact_at_the_largest_piece_constants)
{
	const fuzzy_system_t *extreme = &fuzzy_test_extreme;
	fuzzy_engine_t e;
	CHECK_EQ(fuzzy_init(&e, extreme), FUZZY_OK);
	double worst = 0, worst_big = 0; /* all points; those with every clip height >= 0.05 */
	for (int side = 0; side < 2; side++)
		for (int x0 = 0; x0 <= 100; x0++)
			for (int x1 = -100; x1 <= 100; x1++) {
				fuzzy_result_t r;
				fuzzy_eval(&e, (int16_t)x0, (int16_t)x1, (uint8_t)side, &r);
				double err = fabs(r.out / 360.0 - fuzzy_ref_eval(extreme, x0, x1, side));
				worst = err > worst ? err : worst;
				uint8_t big = 1;
				for (uint8_t i = 0; i < r.n_fired; i++)
					big &= r.fired[i].strength >= FUZZY_ONE / 20;
				if (big && err > worst_big)
					worst_big = err;
			}
	printf("  largest piece constants: worst error %.4f units, %.4f where every rule fires >= 0.05\n",
	       worst, worst_big);
	CHECK(worst <= 0.25);
	CHECK(worst_big <= 0.02);
}

/* A term that no rule names may span 0 (as the stress system's in test/sim/fuzzy_avr), and
 * then its constants with its neighbour's may exceed int16: here the unnamed term minus its
 * overlap with the neighbour would have k2 = 3(-90·120 - 30·60) = -37800. The engine never
 * forms a piece of an unfired term, so fuzzy_init() accepts the table (the first engine
 * refused it with FUZZY_ERR_OUTPUT_RANGE), and θ is exact. */
TEST(test_fuzzy_accepts_wide_constants_of_an_unnamed_term)
{
	static const fuzzy_in_term_t in[2] = { FUZZY_IN_TERM(0, 0, 0, 10),
		                                   FUZZY_IN_TERM(0, 10, 10, 11) };
	static const fuzzy_out_term_t out[2] = { FUZZY_OUT_TERM(-90, 30, 30, 31),
		                                     FUZZY_OUT_TERM(30, 90, 90, 90) };
	static const fuzzy_rule_t rules[4] = {
		{ { 1, 1 }, 1 }, { { 1, 1 }, 2 }, { { 1, 1 }, 3 }, { { 1, 1 }, 4 }
	};
	static const fuzzy_system_t wide = {
		.in = { { in, 2, 0, 11 }, { in, 2, 0, 11 } },
		.out = { out, 2, -90, 90, 100 },
		.rules = rules,
	};
	fuzzy_engine_t e;
	CHECK_EQ(fuzzy_init(&e, &wide), FUZZY_OK);
	double worst = 0;
	for (int x0 = 0; x0 <= 11; x0++)
		for (int x1 = 0; x1 <= 11; x1++) {
			fuzzy_result_t r;
			fuzzy_eval(&e, (int16_t)x0, (int16_t)x1, FUZZY_SIDE_R, &r);
			double err = fabs(r.out / 100.0 - fuzzy_ref_eval(&wide, x0, x1, FUZZY_SIDE_R));
			worst = err > worst ? err : worst;
		}
	CHECK(worst <= 0.01);
}

/* Without the side rule (mamdani_only = 1) the engine is plain Mamdani even where terms on
 * both sides of 0 fire: here the paper's table with its ZE cells made one-sided (PS or NS
 * by σ = L, so that both sides fire at α = ±10°), against the reference's plain Mamdani. */
TEST(test_fuzzy_plain_mamdani_has_no_side_rule)
{
	copy_paper_system();
	for (int i = 0; i < 3; i++)
		bad_rules[i * 7 + FUZZY_ZE].out[FUZZY_SIDE_R] =
				bad_rules[i * 7 + FUZZY_ZE].out[FUZZY_SIDE_L];
	bad.out.mamdani_only = 1;
	fuzzy_engine_t e;
	CHECK_EQ(fuzzy_init(&e, &bad), FUZZY_OK);
	double worst = 0;
	long both_sides = 0;
	for (int side = FUZZY_SIDE_L; side <= FUZZY_SIDE_R; side++)
		for (int d = 0; d <= 400 * CM; d += 97)
			for (int a = -9000; a <= 9000; a += 37) {
				fuzzy_result_t r;
				fuzzy_eval(&e, (int16_t)d, (int16_t)a, (uint8_t)side, &r);
				CHECK(!(r.flags & (FUZZY_FLAG_SPLIT | FUZZY_FLAG_TWO_SIDED)));
				double err = fabs(r.out / 100.0 - fuzzy_ref_eval(&bad, d, a, side));
				worst = err > worst ? err : worst;
				fuzzy_result_t with_rule;
				fuzzy_eval(engine(), (int16_t)d, (int16_t)a, FUZZY_SIDE_L, &with_rule);
				both_sides += (with_rule.flags & FUZZY_FLAG_SPLIT) != 0;
			}
	printf("  plain Mamdani: worst error %.4f°, %ld points where the side rule would split\n",
	       worst, both_sides);
	CHECK(worst <= 0.02);
	CHECK(both_sides > 1000);
}
