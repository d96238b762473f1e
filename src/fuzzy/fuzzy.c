/*
 * fuzzy.c: the engine of fuzzy.h.
 *
 * Exact centroid in closed form. A trapezoid (a, b, c, d) clipped at height h (0 < h <= 1)
 * has, with rise width sr = b - a, fall width sf = d - c and L = d - a:
 *
 *     6·area   = 6hL - 3h²(sr + sf)
 *     6·moment = 3h(d² - a²) - 3h²(a·sr + d·sf) + h³(sf² - sr²)
 *
 * (integrate x·min(h, μ(x)) over the rising edge, the clipped plateau and the falling edge;
 * the factor 6 keeps every coefficient an integer: the l6, w3, k1, k2, k3 of an output term).
 * The aggregated set is max over fired terms of min(h_k, μ_k). Terms of a validated output
 * overlap only their neighbours, and only where the left one falls and the right one rises,
 * so at any x at most two terms are non-zero and max(p, q) = p + q - min(p, q). The overlap
 * min(h_i, h_j, μ_i, μ_j) is itself a clipped trapezoid: (a_j, b_j, c_i, d_i), its edges
 * crossing at height pair_peak; clipped at min(h_i, h_j, pair_peak) the same polynomials give
 * its area and moment. Summing terms and subtracting overlaps gives the aggregated set's area
 * and moment exactly, up to the Q15 rounding of h² and h³; one division gives θ.
 *
 * Magnitudes (|breakpoints| <= 90 units, h in Q15): every product fits int32; sums of terms
 * before the overlaps are subtracted may not, so they accumulate in uint32 (modular), and the
 * final sums, bounded by the aggregated set itself (6·area <= 6·180·2^15, |6·moment| <=
 * 6·4050·2^15), are exact.
 */
#include "fuzzy.h"

#include <stddef.h>

#define Q15_SHIFT 15

static const FLASH uint8_t bit_of[8] = { 1, 2, 4, 8, 16, 32, 64, 128 };

#define HOT static inline __attribute__((always_inline))

/* ---- Exact integer primitives: inline assembly on the AVR (libgcc's calls pin operands to
 * fixed registers and cost half as much again), plain C on the host. The bit-identical
 * simavr test holds the two to the same results. ---------------------------------------- */

/* a·b, unsigned 16 x 16 -> 32 bits (18 cycles). */
HOT uint32_t umul16(uint16_t a, uint16_t b)
{
#if defined(__AVR__)
	uint32_t p;
	__asm__("mul  %A1, %A2          \n\t"
	        "movw %A0, r0           \n\t"
	        "mul  %B1, %B2          \n\t"
	        "movw %C0, r0           \n\t"
	        "mul  %A1, %B2          \n\t"
	        "add  %B0, r0           \n\t"
	        "adc  %C0, r1           \n\t"
	        "clr  __zero_reg__      \n\t"
	        "adc  %D0, __zero_reg__ \n\t"
	        "mul  %B1, %A2          \n\t"
	        "add  %B0, r0           \n\t"
	        "adc  %C0, r1           \n\t"
	        "clr  __zero_reg__      \n\t"
	        "adc  %D0, __zero_reg__ \n\t"
	        : "=&r"(p)
	        : "r"(a), "r"(b));
	return p;
#else
	return (uint32_t)a * b;
#endif
}

/* k·h, signed 16 x unsigned 16 -> signed 32 bits (19 cycles; AVR201's scheme: MULSU for
 * the signed high byte, its sign folded into the top byte through the carry). */
HOT int32_t smul16(int16_t k, uint16_t h)
{
#if defined(__AVR__)
	int32_t p;
	uint8_t zero;
	__asm__("clr   %1               \n\t"
	        "mulsu %B2, %B3         \n\t"
	        "movw  %C0, r0          \n\t"
	        "mul   %A2, %A3         \n\t"
	        "movw  %A0, r0          \n\t"
	        "mulsu %B2, %A3         \n\t"
	        "sbc   %D0, %1          \n\t"
	        "add   %B0, r0          \n\t"
	        "adc   %C0, r1          \n\t"
	        "adc   %D0, %1          \n\t"
	        "mul   %A2, %B3         \n\t"
	        "add   %B0, r0          \n\t"
	        "adc   %C0, r1          \n\t"
	        "adc   %D0, %1          \n\t"
	        "clr   __zero_reg__     \n\t"
	        : "=&r"(p), "=&r"(zero)
	        : "a"(k), "a"(h));
	return p;
#else
	return (int32_t)k * h;
#endif
}

/* (a·b) >> 15 for Q15 factors up to 1.0: the high word of the doubled product (a shift by
 * 15 would be a 15-step loop on the AVR). */
HOT uint16_t mul_q15(uint16_t a, uint16_t b)
{
	return (uint16_t)((umul16(a, b) << 1) >> 16);
}

/* (diff·inv) >> 16 for diff <= the edge width: a membership on an edge, from two 16-bit
 * halves of the 32-bit reciprocal, exactly. */
HOT fuzzy_mu_t edge(uint16_t diff, uint32_t inv)
{
	return (fuzzy_mu_t)(umul16(diff, (uint16_t)(inv >> 16)) +
	                    (umul16(diff, (uint16_t)inv) >> 16));
}

/* Membership of x in t; inlined into the engine, exported as fuzzy_membership(). */
HOT fuzzy_mu_t membership(const FLASH fuzzy_in_term_t *t, int16_t x)
{
	/* Differences in uint16: exact for any edge narrower than 65536 units, no int overflow. */
	int16_t b = t->b;
	if (x < b) {
		int16_t a = t->a;
		if (x <= a)
			return 0;
		return edge((uint16_t)((uint16_t)x - (uint16_t)a), t->rise_inv);
	}
	if (x <= t->c)
		return FUZZY_ONE;
	int16_t d = t->d;
	if (x >= d)
		return 0;
	return edge((uint16_t)((uint16_t)d - (uint16_t)x), t->fall_inv);
}

fuzzy_mu_t fuzzy_membership(const FLASH fuzzy_in_term_t *t, int16_t x)
{
	return membership(t, x);
}

/* The active terms of an input at x: at most two, and adjacent (validated), so they are
 * described by the first one's index and both memberships (either may be 0). */
typedef struct {
	uint8_t first;
	fuzzy_mu_t mu0, mu1;
} active_t;

HOT void fuzzify(const FLASH fuzzy_input_t *v, int16_t x, active_t *act)
{
	const FLASH fuzzy_in_term_t *t = v->terms;
	uint8_t n = v->n_terms;
	int16_t lo = v->min, hi = v->max;
	if (x < lo)
		x = lo;
	if (x > hi)
		x = hi;
	/* Skip the terms wholly left of x (x past d, or at d where a falling edge ends): with
	 * sorted terms, the first one left and its successor are the only ones that can be
	 * non-zero. */
	uint8_t i = 0;
	for (; i + 1 < n; i++, t++) {
		int16_t d = t->d;
		if (x < d || (x == d && t->c == d))
			break;
	}
	act->first = i;
	act->mu0 = membership(t, x);
	act->mu1 = (i + 1 < n) ? membership(t + 1, x) : 0;
}

/* The constants of one piece (a term, an overlap, or a term with an overlap folded in). */
typedef struct {
	int16_t l6, w3, k1, k2, k3;
} piece_t;

/* Running sums of 6·area and 6·moment in Q15, accumulated modulo 2^32 (partial sums may
 * overflow, the final ones fit int32). */
typedef struct {
	uint32_t area6, moment6;
} sums_t;

/* Adds (sub = 0) or subtracts a piece clipped at h (Q15):
 *   6·area = h·l6 - h²·w3,   6·moment = h·k1 - h²·k2 + h³·k3.
 * Five or seven 16x16 products (h³ only for unequal slopes), summed in 32 bits without any
 * shift: exact but for the Q15 rounding of h² and h³, and mirror-symmetric. */
static void add_piece(sums_t *s, const piece_t *p, uint16_t h, uint8_t sub)
{
	uint16_t h2 = mul_q15(h, h);
	uint32_t area = umul16(h, (uint16_t)p->l6) - (uint32_t)smul16(p->w3, h2);
	uint32_t moment = (uint32_t)smul16(p->k1, h) - (uint32_t)smul16(p->k2, h2);
	if (p->k3)
		moment += (uint32_t)smul16(p->k3, mul_q15(h2, h));
	if (sub) {
		s->area6 -= area;
		s->moment6 -= moment;
	} else {
		s->area6 += area;
		s->moment6 += moment;
	}
}

/* num / den and its remainder, for num < den·2^16 (the quotient fits 16 bits). On the AVR
 * a 16-step restoring division in assembly (about 180 cycles; libgcc's general 32-bit
 * division needs over 600); on the host plain C. Both are exact, so both builds agree. */
HOT uint16_t div_u32_u16(uint32_t num, uint16_t den, uint16_t *rem)
{
#if defined(__AVR__)
	uint16_t q = (uint16_t)num, r = (uint16_t)(num >> 16);
	uint8_t n = 16;
	__asm__("1:  lsl  %A0        \n\t" /* (r:q) <<= 1; the bit shifted out of r is in carry */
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

/* round(|moment|·scale / area), saturated to 0x7FFF, for a positive area below 2^26. */
static uint16_t centroid(uint32_t moment_abs, uint32_t area, uint16_t scale)
{
	/* Bring the area to 16 bits and the moment along (the area keeps 16 significant bits),
	 * then one 32/16 division. Whole bytes where possible: a byte move is cheaper than
	 * eight shifts. */
	if (area >> 24) {
		area >>= 8;
		moment_abs >>= 8;
	}
	uint8_t high = (uint8_t)(area >> 16);
	while (high) {
		high >>= 1;
		area >>= 1;
		moment_abs >>= 1;
	}
	uint32_t num = umul16((uint16_t)moment_abs, scale) + (umul16((uint16_t)(moment_abs >> 16), scale) << 16);
	uint16_t den = (uint16_t)area;
	if (den == 0 || (uint16_t)(num >> 16) >= den)
		return 0x7FFF; /* beyond ±90 units x scale: cannot happen for a validated table */
	uint16_t rem;
	uint16_t q = div_u32_u16(num, den, &rem);
	if (rem >= (uint16_t)(den - rem))
		q++; /* round half up */
	return q > 0x7FFF ? 0x7FFF : q;
}

/* p -= q, constant by constant: folds an overlap into a term clipped at the same height. */
static void piece_sub(piece_t *p, const piece_t *q)
{
	p->l6 = (int16_t)(p->l6 - q->l6);
	p->w3 = (int16_t)(p->w3 - q->w3);
	p->k1 = (int16_t)(p->k1 - q->k1);
	p->k2 = (int16_t)(p->k2 - q->k2);
	p->k3 = (int16_t)(p->k3 - q->k3);
}

/* The overlap of fired neighbours i (left) and j = i + 1: trapezoid (a_j, b_j, c_i, d_i). */
static void overlap_piece(piece_t *p, const FLASH fuzzy_out_term_t *ti)
{
	int8_t a = ti[1].a, c = ti->c, d = ti->d;
	uint8_t sr = (uint8_t)(ti[1].b - a), sf = (uint8_t)(d - c);
	p->l6 = (int16_t)(6 * (uint8_t)(d - a));
	p->w3 = (int16_t)(3 * (sr + sf));
	p->k1 = (int16_t)(3 * ((int16_t)d * d - (int16_t)a * a));
	p->k2 = (int16_t)(3 * ((int16_t)a * sr + (int16_t)d * sf));
	p->k3 = (int16_t)((uint16_t)sf * sf - (uint16_t)sr * sr);
}

static void load_piece(piece_t *p, const FLASH fuzzy_out_term_t *t)
{
	p->l6 = t->l6;
	p->w3 = t->w3;
	p->k1 = t->k1;
	p->k2 = t->k2;
	p->k3 = t->k3;
}

static inline uint16_t min_u16(uint16_t x, uint16_t y) { return x < y ? x : y; }

void fuzzy_eval(const fuzzy_engine_t *e, int16_t in0, int16_t in1, uint8_t side,
                fuzzy_result_t *r)
{
	const FLASH fuzzy_system_t *sys = e->sys;
	const FLASH fuzzy_out_term_t *out_terms = sys->out.terms;
	fuzzy_mu_t height[FUZZY_MAX_TERMS];
	uint8_t fired_mask = 0, flags = 0, n_fired = 0;
	active_t act0, act1;

	side = (side == FUZZY_SIDE_R) ? FUZZY_SIDE_R : FUZZY_SIDE_L;

	/* Fuzzify, then fire the (at most 2 x 2) rules whose cells both inputs reach. */
	fuzzify(&sys->in[0], in0, &act0);
	fuzzify(&sys->in[1], in1, &act1);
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
			} else if (w > height[k]) {
				height[k] = w;
			}
		}
	}
	r->side = side;
	r->n_fired = n_fired;

	/* The side rule: mass on both sides of 0 -> keep the σ side only. */
	uint8_t left_mask = fired_mask & e->left_terms;
	if (left_mask && left_mask != fired_mask) {
		flags |= FUZZY_FLAG_SPLIT;
		fired_mask = (side == FUZZY_SIDE_L) ? left_mask : (uint8_t)(fired_mask ^ left_mask);
	}

	/* Area and moment of the aggregated set: fired terms, minus fired neighbours' overlaps.
	 * An overlap is clipped at the lower of its two terms' heights (or at its peak): at the
	 * same height its constants fold into that term's, so it costs no multiplies of its own
	 * (fuzzy_init() checks that folded constants fit). */
	sums_t sums = { 0, 0 };
	piece_t prev, cur, v;
	uint16_t prev_h = 0; /* 0: no pending piece */
	for (uint8_t k = 0; fired_mask; k++, fired_mask >>= 1) {
		if (!(fired_mask & 1))
			continue;
		const FLASH fuzzy_out_term_t *t = &out_terms[k];
		load_piece(&cur, t);
		uint16_t h = height[k];
		if (prev_h && t[-1].d > t->a) { /* the previous term fired and overlaps this one */
			overlap_piece(&v, t - 1);
			uint16_t hv = min_u16(min_u16(prev_h, h), e->pair_peak[k - 1]);
			if (hv == h)
				piece_sub(&cur, &v);
			else if (hv == prev_h)
				piece_sub(&prev, &v);
			else
				add_piece(&sums, &v, hv, 1);
		}
		if (prev_h)
			add_piece(&sums, &prev, prev_h, 0);
		if (fired_mask & 2) { /* the next term fired: it may overlap, keep this one pending */
			prev = cur;
			prev_h = h;
		} else {
			add_piece(&sums, &cur, h, 0);
			prev_h = 0;
		}
	}

	if ((int32_t)sums.area6 <= 0) {
		r->flags = flags | FUZZY_FLAG_NONE_FIRED;
		r->out = 0;
		return;
	}
	int32_t m = (int32_t)sums.moment6;
	uint16_t q = centroid(m < 0 ? (uint32_t)-m : (uint32_t)m, sums.area6, sys->out.scale);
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

static uint8_t fits16(int32_t v)
{
	return v >= -INT16_MAX && v <= INT16_MAX;
}

/* A piece's three moment constants all fit int16. */
static uint8_t fits16x3(int32_t k1, int32_t k2, int32_t k3)
{
	return fits16(k1) && fits16(k2) && fits16(k3);
}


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
		int32_t sr = t->b - t->a, sf = t->d - t->c;
		if (t->l6 != 6 * (t->d - t->a) || t->w3 != 3 * (sr + sf) ||
		    t->k1 != 3 * ((int32_t)t->d * t->d - (int32_t)t->a * t->a) ||
		    t->k2 != 3 * ((int32_t)t->a * sr + (int32_t)t->d * sf) || t->k3 != sf * sf - sr * sr)
			return FUZZY_ERR_DERIVED;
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

	/* Consequents are one-sided (checked above): a term is on the left (θ > 0) iff a >= 0. */
	e->left_terms = 0;
	for (uint8_t i = 0; i < n_out; i++)
		if (out[i].a >= 0)
			e->left_terms |= (uint8_t)(1u << i);

	/* Height where neighbours' facing edges cross: (d_i - a_j) / (sr_j + sf_i). */
	for (uint8_t i = 0; i + 1 < FUZZY_MAX_TERMS; i++) {
		e->pair_peak[i] = 0;
		if (i + 1 >= n_out || out[i + 1].a >= out[i].d)
			continue;
		uint16_t rise = (uint16_t)(out[i + 1].b - out[i + 1].a);
		uint16_t fall = (uint16_t)(out[i].d - out[i].c);
		uint16_t gap = (uint16_t)(out[i].d - out[i + 1].a);
		e->pair_peak[i] = (uint16_t)(((uint32_t)gap << Q15_SHIFT) / (uint16_t)(rise + fall));
		/* The overlap's constants are computed in int16 at run time, and folded into either
		 * neighbour's: all of them must fit. */
		const FLASH fuzzy_out_term_t *l = &out[i], *rt = &out[i + 1];
		int32_t v_k1 = 3 * ((int32_t)l->d * l->d - (int32_t)rt->a * rt->a);
		int32_t v_k2 = 3 * ((int32_t)rt->a * rise + (int32_t)l->d * fall);
		int32_t v_k3 = (int32_t)fall * fall - (int32_t)rise * rise;
		if (!fits16x3(v_k1, v_k2, v_k3) || !fits16x3(l->k1 - v_k1, l->k2 - v_k2, l->k3 - v_k3) ||
		    !fits16x3(rt->k1 - v_k1, rt->k2 - v_k2, rt->k3 - v_k3))
			return FUZZY_ERR_OUTPUT_RANGE;
	}
	e->sys = sys;
	return FUZZY_OK;
}
