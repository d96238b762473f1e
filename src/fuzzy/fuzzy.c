/*
 * fuzzy.c: the engine of fuzzy.h.
 *
 * Exact centroid in closed form. A trapezoid (a, b, c, d) clipped at height h (0 < h <= 1)
 * has, with rise width sr = b - a, fall width sf = d - c and L = d - a:
 *
 *     2·area   = 2hL - h²(sr + sf)
 *     2·moment = h(d² - a²) - h²(a·sr + d·sf) + h³(sf² - sr²)/3
 *
 * (integrate x·min(h, μ(x)) over the rising edge, the clipped plateau and the falling edge).
 * The aggregated set is max over fired terms of min(h_k, μ_k). Terms of a validated output
 * overlap only their neighbours, and only where the left one falls and the right one rises,
 * so at any x at most two terms are non-zero and max(p, q) = p + q - min(p, q). The overlap
 * min(h_i, h_j, μ_i, μ_j) is itself a clipped trapezoid: (a_j, b_j, c_i, d_i), its edges
 * crossing at height pair_peak; clipped at min(h_i, h_j, pair_peak) the same two polynomials
 * give its area and moment. Summing terms and subtracting overlaps gives the aggregated set's
 * area and moment exactly, up to the Q15 rounding of h² and h³; one division gives θ.
 *
 * Magnitudes (|breakpoints| <= 90 units, h in Q15): every product fits int32; sums of terms
 * before the overlaps are subtracted may not, so they accumulate in uint32 (modular), and the
 * final sums, bounded by the aggregated set itself (2·area <= 2·180·2^15, |2·moment| <=
 * 2·4050·2^15), are exact.
 */
#include "fuzzy.h"

#include <stddef.h>

#define Q15_SHIFT 15
#define ONE_THIRD_Q16 21846u /* ceil(2^16 / 3) */

static const FLASH uint8_t bit_of[8] = { 1, 2, 4, 8, 16, 32, 64, 128 };

fuzzy_mu_t fuzzy_membership(const FLASH fuzzy_in_term_t *t, int16_t x)
{
	/* Differences in uint16: exact for any edge narrower than 65536 units, no int overflow. */
	if (x < t->b) {
		if (x <= t->a)
			return 0;
		return (fuzzy_mu_t)(((uint32_t)(uint16_t)((uint16_t)x - (uint16_t)t->a) * t->rise_inv) >> 16);
	}
	if (x <= t->c)
		return FUZZY_ONE;
	if (x >= t->d)
		return 0;
	return (fuzzy_mu_t)(((uint32_t)(uint16_t)((uint16_t)t->d - (uint16_t)x) * t->fall_inv) >> 16);
}

/* The active terms of an input at x: at most two, and adjacent (validated), so they are
 * described by the first one's index and both memberships (either may be 0). */
typedef struct {
	uint8_t first;
	fuzzy_mu_t mu0, mu1;
} active_t;

static active_t fuzzify(const FLASH fuzzy_input_t *v, int16_t x)
{
	const FLASH fuzzy_in_term_t *t = v->terms;
	uint8_t last = (uint8_t)(v->n_terms - 1);
	active_t act;
	if (x < v->min)
		x = v->min;
	if (x > v->max)
		x = v->max;
	/* Skip the terms wholly left of x: membership 0 at x (x beyond d, or at d where the
	 * falling edge ends). Sorted terms mean the first one left over and its successor are
	 * the only ones that can be non-zero. */
	uint8_t i = 0;
	while (i < last && (x > t->d || (x == t->d && t->c != t->d))) {
		t++;
		i++;
	}
	act.first = i;
	act.mu0 = fuzzy_membership(t, x);
	act.mu1 = (i < last) ? fuzzy_membership(t + 1, x) : 0;
	return act;
}

/* Running sums of 2·area and 2·moment, scaled by 2^15 (see the top of the file). They
 * accumulate modulo 2^32: partial sums may overflow, the final ones fit int32. */
typedef struct {
	uint32_t area2, moment2;
} sums_t;

/* (a·b) >> 15 for Q15 factors up to 1.0: the high word of the doubled product, which the
 * AVR gets with a 4-instruction shift instead of a 15-step loop. */
static inline uint16_t mul_q15(uint16_t a, uint16_t b)
{
	return (uint16_t)((((uint32_t)a * b) << 1) >> 16);
}

/* Adds (subtract = 0) or subtracts the clipped trapezoid (a, b, c, d) at height h (Q15) to
 * the sums. For an overlap b may exceed c; h never exceeds the edges' crossing. Five 16x16
 * multiplies, three more for unequal slopes. Kept out of line: in the caller's frame its
 * 32-bit temporaries would spill. */
static __attribute__((noinline)) void add_clipped(sums_t *s, int8_t a, int8_t b, int8_t c,
                                                   int8_t d, uint16_t h, uint8_t subtract)
{
	uint8_t sr = (uint8_t)(b - a), sf = (uint8_t)(d - c);
	uint16_t h2 = mul_q15(h, h);
	uint32_t area2 = (uint32_t)h * (uint16_t)(2 * (uint8_t)(d - a)) -
	                 (uint32_t)h2 * (uint16_t)(sr + sf);
	int16_t k1 = (int16_t)((int16_t)d * d - (int16_t)a * a);
	int16_t k2 = (int16_t)((int16_t)a * sr + (int16_t)d * sf);
	int16_t k3 = (int16_t)((uint16_t)sf * sf - (uint16_t)sr * sr);
	int32_t moment2 = (int32_t)h * k1 - (int32_t)h2 * k2;
	if (k3) { /* zero for equal slopes: most terms skip the cubic */
		uint16_t h_third = (uint16_t)(((uint32_t)h * ONE_THIRD_Q16) >> 16);
		moment2 += (int32_t)mul_q15(h2, h_third) * k3;
	}
	if (subtract) {
		s->area2 -= area2;
		s->moment2 -= (uint32_t)moment2;
	} else {
		s->area2 += area2;
		s->moment2 += (uint32_t)moment2;
	}
}

/* num / den and its remainder, for num < den·2^16 (the quotient fits 16 bits). On the AVR
 * a 16-step restoring division in assembly (about 180 cycles; libgcc's general 32-bit
 * division needs over 600); on the host plain C. Both are exact, so both builds agree. */
static inline uint16_t div_u32_u16(uint32_t num, uint16_t den, uint16_t *rem)
{
#if defined(__AVR__)
	uint16_t q = (uint16_t)num, r = (uint16_t)(num >> 16);
	uint8_t n = 16;
	__asm__(
		"1:  lsl  %A0        \n\t" /* (r:q) <<= 1; the bit shifted out of r is in carry */
		"    rol  %B0        \n\t"
		"    rol  %A1        \n\t"
		"    rol  %B1        \n\t"
		"    brcs 2f         \n\t" /* 17-bit remainder: certainly >= den */
		"    cp   %A1, %A3   \n\t"
		"    cpc  %B1, %B3   \n\t"
		"    brcs 3f         \n\t"
		"2:  sub  %A1, %A3   \n\t"
		"    sbc  %B1, %B3   \n\t"
		"    ori  %A0, 1     \n\t"
		"3:  dec  %2         \n\t"
		"    brne 1b         \n\t"
		: "+d"(q), "+r"(r), "+r"(n)
		: "r"(den));
	*rem = r;
	return q;
#else
	*rem = (uint16_t)(num % den);
	return (uint16_t)(num / den);
#endif
}

/* round(moment·scale / area), saturated to 0x7FFF, for a positive area below 2^24. */
static __attribute__((noinline)) uint16_t centroid(uint32_t moment_abs, uint32_t area, uint16_t scale)
{
	/* Scale both to a 16-bit area (at most 8 bits off: the area keeps 16 significant
	 * bits), then one 32/16 division. */
	uint8_t high = (uint8_t)(area >> 16);
	while (high) {
		high >>= 1;
		area >>= 1;
		moment_abs >>= 1;
	}
	uint32_t num = moment_abs * scale;
	uint16_t den = (uint16_t)area;
	if ((uint16_t)(num >> 16) >= den)
		return 0x7FFF; /* beyond ±90 units x scale: cannot happen for a validated table */
	uint16_t rem;
	uint16_t q = div_u32_u16(num, den, &rem);
	if (rem >= (uint16_t)(den - rem))
		q++; /* round half up */
	return q > 0x7FFF ? 0x7FFF : q;
}

static inline uint16_t min_u16(uint16_t x, uint16_t y) { return x < y ? x : y; }

void fuzzy_eval(const fuzzy_engine_t *e, int16_t in0, int16_t in1, uint8_t side,
                fuzzy_result_t *r)
{
	const FLASH fuzzy_system_t *sys = e->sys;
	const FLASH fuzzy_out_term_t *out_terms = sys->out.terms;
	fuzzy_mu_t height[FUZZY_MAX_TERMS];
	uint8_t fired_mask = 0, left_mask = 0, flags = 0, n_fired = 0;

	side = (side == FUZZY_SIDE_R) ? FUZZY_SIDE_R : FUZZY_SIDE_L;

	/* Fuzzify, then fire the (at most 2 x 2) rules whose cells both inputs reach. */
	active_t act0 = fuzzify(&sys->in[0], in0);
	active_t act1 = fuzzify(&sys->in[1], in1);
	uint8_t n_cols = sys->in[1].n_terms;
	const FLASH fuzzy_rule_t *row = &sys->rules[act0.first * n_cols + act1.first];
	for (uint8_t i = 0; i < 2; i++, row += n_cols) {
		fuzzy_mu_t m0 = i ? act0.mu1 : act0.mu0;
		if (!m0)
			continue;
		for (uint8_t j = 0; j < 2; j++) {
			fuzzy_mu_t m1 = j ? act1.mu1 : act1.mu0;
			if (!m1)
				continue;
			const FLASH fuzzy_rule_t *cell = row + j;
			uint8_t k = cell->out[side];
			if (k == FUZZY_NO_TERM)
				continue;
			fuzzy_mu_t w = min_u16(m0, m1);
			r->fired[n_fired].number = cell->number;
			r->fired[n_fired].strength = w;
			n_fired++;
			if (cell->out[FUZZY_SIDE_L] != cell->out[FUZZY_SIDE_R])
				flags |= FUZZY_FLAG_TWO_SIDED;
			uint8_t bit = bit_of[k];
			if (!(fired_mask & bit)) {
				fired_mask |= bit;
				height[k] = w;
				/* Consequents are one-sided (validated): left (θ > 0) iff a >= 0. */
				if (out_terms[k].a >= 0)
					left_mask |= bit;
			} else if (w > height[k]) {
				height[k] = w;
			}
		}
	}
	r->side = side;
	r->n_fired = n_fired;

	/* The side rule: mass on both sides of 0 -> keep the σ side only. */
	if (left_mask && left_mask != fired_mask) {
		flags |= FUZZY_FLAG_SPLIT;
		fired_mask = (side == FUZZY_SIDE_L) ? left_mask : (uint8_t)(fired_mask ^ left_mask);
	}

	/* Area and moment of the aggregated set: fired terms, minus fired neighbours' overlaps. */
	sums_t sums = { 0, 0 };
	const FLASH fuzzy_out_term_t *t = out_terms;
	uint8_t k = 0;
	while (!(fired_mask & 1)) { /* fired_mask != 0: some rule always fires, or see below */
		if (!fired_mask)
			break;
		fired_mask >>= 1;
		t++;
		k++;
	}
	for (; fired_mask & 1; k++, t++, fired_mask >>= 1) {
		uint16_t h = height[k];
		int8_t a = t->a, b = t->b;
		add_clipped(&sums, a, b, t->c, t->d, h, 0);
		/* The next term fired too and overlaps this one: subtract the overlap. */
		if ((fired_mask & 2) && t[1].a < t->d) {
			uint16_t hv = min_u16(min_u16(h, height[k + 1]), e->pair_peak[k]);
			add_clipped(&sums, t[1].a, t[1].b, t->c, t->d, hv, 1);
		}
		if (!(fired_mask & 2)) { /* skip to the next fired term, if any */
			while (fired_mask && !(fired_mask & 2)) {
				fired_mask >>= 1;
				t++;
				k++;
			}
		}
	}

	if ((int32_t)sums.area2 <= 0) {
		r->flags = flags | FUZZY_FLAG_NONE_FIRED;
		r->out = 0;
		return;
	}
	int32_t m = (int32_t)sums.moment2;
	uint16_t q = centroid(m < 0 ? (uint32_t)-m : (uint32_t)m, sums.area2, sys->out.scale);
	r->out = m < 0 ? (int16_t)-(int16_t)q : (int16_t)q;
	r->flags = flags;
}

fuzzy_mu_t fuzzy_rule_strength(const fuzzy_result_t *r, uint8_t number)
{
	for (uint8_t i = 0; i < r->n_fired; i++)
		if (r->fired[i].number == number)
			return r->fired[i].strength;
	return 0;
}

/* ---- Validation -------------------------------------------------------------------- */

static fuzzy_status_t check_input(const FLASH fuzzy_input_t *v)
{
	uint8_t n = v->n_terms;
	if (n == 0 || n > FUZZY_MAX_TERMS || v->min >= v->max)
		return FUZZY_ERR_TERM_COUNT;
	for (uint8_t i = 0; i < n; i++) {
		const FLASH fuzzy_in_term_t *t = &v->terms[i];
		if (!(t->a <= t->b && t->b <= t->c && t->c <= t->d && t->a < t->d))
			return FUZZY_ERR_TERM_SHAPE;
		if (t->a < v->min || t->d > v->max)
			return FUZZY_ERR_TERM_SHAPE;
		uint16_t rise = (uint16_t)((uint16_t)t->b - (uint16_t)t->a);
		uint16_t fall = (uint16_t)((uint16_t)t->d - (uint16_t)t->c);
		if (t->rise_inv != FUZZY_INV_(rise) || t->fall_inv != FUZZY_INV_(fall))
			return FUZZY_ERR_DERIVED;
		if (i > 0) {
			const FLASH fuzzy_in_term_t *p = &v->terms[i - 1];
			if (t->a < p->a || t->d < p->d || (t->a == p->a && t->d == p->d))
				return FUZZY_ERR_UNSORTED;
		}
		if (i > 1 && t->a < v->terms[i - 2].d)
			return FUZZY_ERR_OVERLAP; /* three terms would be active at once */
	}
	return FUZZY_OK;
}

static fuzzy_status_t check_output(const FLASH fuzzy_output_t *v)
{
	uint8_t n = v->n_terms;
	if (n == 0 || n > FUZZY_MAX_TERMS || v->min >= v->max)
		return FUZZY_ERR_TERM_COUNT;
	if (v->min < -FUZZY_OUT_UNIT_LIMIT || v->max > FUZZY_OUT_UNIT_LIMIT ||
	    v->scale == 0 || v->scale > FUZZY_OUT_SCALE_MAX)
		return FUZZY_ERR_OUTPUT_RANGE;
	for (uint8_t i = 0; i < n; i++) {
		const FLASH fuzzy_out_term_t *t = &v->terms[i];
		if (!(t->a <= t->b && t->b <= t->c && t->c <= t->d && t->a < t->d))
			return FUZZY_ERR_TERM_SHAPE;
		if (t->a < v->min || t->d > v->max)
			return FUZZY_ERR_TERM_SHAPE;
		if (i > 0) {
			const FLASH fuzzy_out_term_t *p = &v->terms[i - 1];
			if (t->a < p->a || t->d < p->d || (t->a == p->a && t->d == p->d))
				return FUZZY_ERR_UNSORTED;
			/* Neighbours may overlap only between p's falling and t's rising edge. */
			if (t->a < p->d && (t->a < p->c || p->d > t->b))
				return FUZZY_ERR_OVERLAP;
		}
		if (i > 1 && t->a < v->terms[i - 2].d)
			return FUZZY_ERR_OVERLAP;
	}
	return FUZZY_OK;
}

fuzzy_status_t fuzzy_init(fuzzy_engine_t *e, const FLASH fuzzy_system_t *sys)
{
	fuzzy_status_t s;
	e->sys = NULL;
	if ((s = check_input(&sys->in[0])) != FUZZY_OK)
		return s;
	if ((s = check_input(&sys->in[1])) != FUZZY_OK)
		return s;
	if ((s = check_output(&sys->out)) != FUZZY_OK)
		return s;

	const FLASH fuzzy_out_term_t *out = sys->out.terms;
	uint8_t n_out = sys->out.n_terms;
	uint16_t n_cells = (uint16_t)(sys->in[0].n_terms * sys->in[1].n_terms);
	for (uint16_t i = 0; i < n_cells; i++) {
		const FLASH fuzzy_rule_t *cell = &sys->rules[i];
		uint8_t l = cell->out[FUZZY_SIDE_L], r = cell->out[FUZZY_SIDE_R];
		if ((l == FUZZY_NO_TERM) != (r == FUZZY_NO_TERM))
			return FUZZY_ERR_RULE_TERM;
		if (l == FUZZY_NO_TERM)
			continue;
		if (l >= n_out || r >= n_out)
			return FUZZY_ERR_RULE_TERM;
		/* One-sided consequents: the side rule splits the output at 0. */
		if ((out[l].a < 0 && out[l].d > 0) || (out[r].a < 0 && out[r].d > 0))
			return FUZZY_ERR_RULE_SIDE;
		if (l != r && (out[l].a < 0 || out[r].d > 0))
			return FUZZY_ERR_RULE_SIDE;
		if (cell->number == 0)
			return FUZZY_ERR_RULE_NUMBER;
		for (uint16_t j = 0; j < i; j++)
			if (sys->rules[j].out[0] != FUZZY_NO_TERM && sys->rules[j].number == cell->number)
				return FUZZY_ERR_RULE_NUMBER;
	}

	/* Height where neighbours' facing edges cross: (d_i - a_j) / (sr_j + sf_i). */
	for (uint8_t i = 0; i + 1 < FUZZY_MAX_TERMS; i++) {
		e->pair_peak[i] = 0;
		if (i + 1 >= n_out || out[i + 1].a >= out[i].d)
			continue;
		uint16_t rise = (uint16_t)(out[i + 1].b - out[i + 1].a);
		uint16_t fall = (uint16_t)(out[i].d - out[i].c);
		uint16_t gap = (uint16_t)(out[i].d - out[i + 1].a);
		e->pair_peak[i] = (uint16_t)(((uint32_t)gap << Q15_SHIFT) / (uint16_t)(rise + fall));
	}
	e->sys = sys;
	return FUZZY_OK;
}
