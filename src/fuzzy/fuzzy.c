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
 * The formulas hold as well for a "trapezoid" with an edge run backwards (b < a or d < c):
 * that takes away what the edge run forwards adds, which is how overlaps are subtracted
 * (see the inference below). The aggregated set is max over fired terms of min(h_k, μ_k);
 * its area and moment come out exact up to the Q15 rounding of h² and h³, and one division
 * gives θ.
 *
 * Magnitudes (|breakpoints| <= 90 units, h in Q15): every product fits int32; partial sums
 * may not, so they accumulate in uint32 (modular), and the final sums, bounded by the
 * aggregated set itself (6·area <= 6·180·2^15, |6·moment| <= 6·4050·2^15), are exact.
 *
 * Two builds of fuzzy_eval() and fuzzy_membership(), bit-identical (the simavr test compares
 * them point by point over six systems): the C below, the reference and the host build,
 * and for the AVR the same steps in assembly, fuzzy_eval_avr.S. avr-gcc 5.4's code for
 * this C took well over the cycle budget (pointers to RAM end up in X, which has no
 * displacement, while Z reads flash; values spill to the stack); the assembly keeps the
 * whole inference in registers (make bench-fuzzy measures it).
 */
#include "fuzzy.h"

#include <stddef.h>
#include <string.h>

#include "fuzzy_layout.h"

#if !defined(__AVR__)

/* (diff·inv) >> 16 for diff·inv < 2^32: a membership on an edge. */
static fuzzy_mu_t edge(uint16_t diff, uint32_t inv)
{
	return (fuzzy_mu_t)(((uint64_t)diff * inv) >> 16);
}

fuzzy_mu_t fuzzy_membership(const FLASH fuzzy_in_term_t *t, int16_t x)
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

/* ---- The inference ---------------------------------------------------------------------
 *
 * In five steps. The C below is the reference and the host build; fuzzy_eval_avr.S runs
 * the same steps on the AVR, bit for bit.
 *
 * 0. Fuzzify each input: clamp it, skip the terms wholly left of it; its first term not
 *    left of it and the next are the only ones that can be active (validated).
 * 1. Fire the (at most 2 x 2) rule cells the active terms reach, row by row: strength
 *    w = min of the two memberships; every non-empty cell with w > 0 is recorded in
 *    fired[], and its consequent k = out[σ] gets clip height h_k = max(w) over its rules.
 * 2. The side rule: fired terms on both sides of 0 -> keep the σ side only.
 * 3. Area and moment of the aggregated set max_k min(h_k, μ_k). Terms of a validated output
 *    overlap only their neighbours, between i's falling and j = i+1's rising edge, so
 *    max(p, q) = p + q - min(p, q): every fired term, minus every fired neighbours'
 *    overlap (the trapezoid (a_j, b_j, c_i, d_i)) clipped at hv = min(h_i, h_j, peak).
 *    Term and overlap share an edge, so when hv is one of the two heights their
 *    difference is one piece at that height (see add_piece for edges run backwards):
 *      hv = h_j: j minus the overlap is (d_i, c_i, c_j, d_j): i's falling edge, run back;
 *      hv = h_i: i minus the overlap is (a_i, b_i, b_j, a_j): j's rising edge, run back;
 *      else (the peak, below both): the overlap is a piece of its own, (d_i, c_i, b_j, a_j).
 *    When h_i = h_j = hv the two pieces meet on i's falling edge, once each way: they are
 *    one piece, from i's rising to j's falling edge. A term can lose an overlap on both
 *    sides, and a piece that is a term as it stands uses the term's constants.
 * 4. The centroid, moment / area, in output counts. */

/* A piece of the aggregated set: the shape whose left edge runs from height 0 at x0 to 1
 * at x1 and whose right edge from 1 at x2 to 0 at x3. Ordered, it is the trapezoid
 * (x0, x1, x2, x3); with an edge run backwards it takes away what that edge, run forwards,
 * added. */
typedef struct {
	int8_t x0, x1, x2, x3;
} piece_t;

/* 6·area and 6·moment, Q15, modulo 2^32 (partial sums may overflow, the final ones fit). */
typedef struct {
	uint32_t area6, moment6;
} sums_t;

static uint32_t mac(uint32_t acc, int16_t k, uint16_t h)
{
	return acc + (uint32_t)((int32_t)k * (int32_t)h);
}

/* (a·b) >> 15 for Q15 factors up to 1.0. */
static uint16_t mul_q15(uint16_t a, uint16_t b)
{
	return (uint16_t)(((uint32_t)a * b) >> 15);
}

/* Step 0 for one input: returns the first active term's index, its and the next term's
 * memberships in mu[] (either may be 0). */
static uint8_t fuzzify(fuzzy_mu_t mu[2], const fuzzy_input_t *v, int16_t x)
{
	const fuzzy_in_term_t *t = v->terms;
	uint8_t left = (uint8_t)(v->n_terms - 1); /* terms after t */
	if (x < v->min)
		x = v->min;
	if (x > v->max)
		x = v->max;
	/* Wholly left of x: x past d, or at d where a falling edge ends. */
	for (; left; left--, t++)
		if (x < t->d || (x == t->d && t->c == t->d))
			break;
	mu[0] = fuzzy_membership(t, x);
	mu[1] = left ? fuzzy_membership(t + 1, x) : 0;
	return (uint8_t)(v->n_terms - 1 - left);
}

/* Adds the piece p clipped at h (Q15) to the sums. With e0 = x1 - x0 and e3 = x3 - x2:
 *   6·area   = h·6(x3 - x0) - h²·3(e0 + e3)
 *   6·moment = h·3(x3² - x0²) - h²·3(x0·e0 + x3·e3) + h³(e3² - e0²),
 * the constants of FUZZY_OUT_TERM (a term's own piece takes them from the table). Five or
 * six 16x16 products (h³ only for unequal edges), summed modulo 2^32 without any shift:
 * exact but for the Q15 rounding of h² and h³, and mirror-symmetric. fuzzy_init() checks
 * that every piece's constants fit int16. */
static void add_piece(sums_t *s, uint16_t h, piece_t p)
{
	int16_t x0 = p.x0, x3 = p.x3;
	int16_t e0 = (int16_t)(p.x1 - x0), e3 = (int16_t)(x3 - p.x2);
	uint16_t h2 = mul_q15(h, h);
	s->area6 = mac(mac(s->area6, (int16_t)(6 * (x3 - x0)), h), (int16_t)(-3 * (e0 + e3)), h2);
	uint32_t m = mac(s->moment6, (int16_t)(3 * (x3 * x3 - x0 * x0)), h);
	m = mac(m, (int16_t)(-3 * (x0 * e0 + x3 * e3)), h2);
	int16_t k3 = (int16_t)(e3 * e3 - e0 * e0);
	if (k3)
		m = mac(m, k3, mul_q15(h2, h));
	s->moment6 = m;
}

/* Step 4: round(moment·scale / area), saturated to ±0x7FFF, for 0 < area < 2^27 and
 * |moment| < 2^7·area (a centroid within ±90 units, as for every validated table). The
 * area keeps 16 significant bits, the moment follows (then below 2^23): one 32/16 division.
 * (The assembly shifts an area of 17..24 bits up until bit 23 is set and drops the low
 * byte, a byte move instead of up to eight shifts: the same quotient.) */
static int16_t centroid(int32_t moment, uint32_t area, uint16_t scale)
{
	uint8_t neg = moment < 0;
	uint32_t m = neg ? -(uint32_t)moment : (uint32_t)moment;
	while (area >> 16) {
		area >>= 1;
		m >>= 1;
	}
	uint32_t num = m * scale;
	uint16_t q = 0x7FFF;
	if (num < area << 15) { /* else beyond ±90 units x scale: not for a valid table */
		q = (uint16_t)(num / area);
		if (2 * (num % area) >= area && q < 0x7FFF)
			q++; /* round half up */
	}
	return neg ? (int16_t)(-(int16_t)q) : (int16_t)q;
}

/* Step 1 for the (up to) 2 x 2 rules the active terms select: each rule's strength (the min
 * of its two memberships) into r->fired, the highest strength per output term into height[]
 * (a bit per term in the returned mask), FUZZY_FLAG_TWO_SIDED in *flags when a fired rule's
 * output depends on the side. */
static uint8_t fire_rules(const fuzzy_system_t *sys, fuzzy_mu_t mu[2][2], uint8_t first0,
                          uint8_t first1, uint8_t side, fuzzy_mu_t height[FUZZY_MAX_TERMS],
                          uint8_t *flags, fuzzy_result_t *r)
{
	uint8_t n_cols = sys->in[1].n_terms, mask = 0, n_fired = 0;
	for (uint8_t i = 0; i < 2; i++) {
		if (!mu[0][i])
			continue; /* also keeps a missing last row unread */
		const fuzzy_rule_t *cell = &sys->rules[(first0 + i) * n_cols + first1];
		for (uint8_t j = 0; j < 2; j++, cell++) {
			fuzzy_mu_t strength = mu[0][i] < mu[1][j] ? mu[0][i] : mu[1][j];
			if (!strength)
				continue;
			uint8_t term = cell->out[side];
			if (term == FUZZY_NO_TERM)
				continue;
			if (cell->out[FUZZY_SIDE_L] != cell->out[FUZZY_SIDE_R])
				*flags |= FUZZY_FLAG_TWO_SIDED;
			r->fired[n_fired].number = cell->number;
			r->fired[n_fired].strength = strength;
			n_fired++;
			uint8_t bit = (uint8_t)(1u << term);
			if (!(mask & bit) || strength > height[term])
				height[term] = strength;
			mask |= bit;
		}
	}
	r->n_fired = n_fired;
	return mask;
}

/* Step 3: 6·area and 6·moment of the aggregated set of the terms in mask, piece by piece as
 * described above: each fired term, less its overlap with a fired right neighbour clipped at
 * hv = min(h_k, h_k+1, pair_peak[k]). */
static sums_t aggregate(const fuzzy_engine_t *e, uint8_t mask,
                        const fuzzy_mu_t height[FUZZY_MAX_TERMS])
{
	sums_t sums = { 0, 0 };
	const fuzzy_out_term_t *t = e->sys->out.terms;
	uint8_t carried = 0; /* piece's left edge came from term k-1 */
	piece_t piece = { 0, 0, 0, 0 };
	for (uint8_t k = 0; mask; k++, t++, mask >>= 1) {
		if (!(mask & 1))
			continue;
		uint16_t h = height[k];
		if (!carried) {
			piece.x0 = t->a;
			piece.x1 = t->b;
		}
		piece.x2 = t->c;
		piece.x3 = t->d;
		carried = 0;
		if (mask & 2) {
			uint16_t h_next = height[k + 1], hv = e->pair_peak[k];
			if (h < hv)
				hv = h;
			if (h_next < hv)
				hv = h_next;
			if (hv == h_next) {
				carried = 1; /* the overlap goes with k+1: its left edge is k's falling one */
				if (h == h_next)
					continue; /* one piece with k+1 */
			} else if (hv == h) {
				piece.x2 = t[1].b;
				piece.x3 = t[1].a;
			} else if (hv) {
				piece_t valley = { t->d, t->c, t[1].b, t[1].a };
				add_piece(&sums, hv, valley);
			}
		}
		add_piece(&sums, h, piece);
		if (carried) {
			piece.x0 = t->d;
			piece.x1 = t->c;
		}
	}
	return sums;
}

void fuzzy_eval(const fuzzy_engine_t *e, int16_t in0, int16_t in1, uint8_t side, fuzzy_result_t *r)
{
	const fuzzy_system_t *sys = e->sys;
	fuzzy_mu_t mu[2][2], height[FUZZY_MAX_TERMS];

	side = r->side = (side == FUZZY_SIDE_R) ? FUZZY_SIDE_R : FUZZY_SIDE_L;

	/* 0. Fuzzify; 1. fire. */
	uint8_t first0 = fuzzify(mu[0], &sys->in[0], in0);
	uint8_t first1 = fuzzify(mu[1], &sys->in[1], in1);
	uint8_t flags = 0;
	uint8_t mask = fire_rules(sys, mu, first0, first1, side, height, &flags, r);

	/* 2. The side rule: of a set with terms on both sides, only the robot's side's terms. */
	uint8_t left = mask & e->left_terms;
	if (left && left != mask && !sys->out.mamdani_only) {
		flags |= FUZZY_FLAG_SPLIT;
		mask = side ? (uint8_t)(mask ^ left) : left;
	}

	/* 3. Area and moment; 4. the centroid. */
	sums_t sums = aggregate(e, mask, height);
	if ((int32_t)sums.area6 <= 0) {
		r->flags = flags | FUZZY_FLAG_NONE_FIRED;
		r->out = 0;
		return;
	}
	r->flags = flags;
	r->out = centroid((int32_t)sums.moment6, sums.area6, sys->out.scale);
}

#endif

#if defined(__AVR__)

/* fuzzy_eval_avr.S reads the tables, the engine and the result by the offsets of
 * fuzzy_layout.h: they must be those of the structs above. */
#define FZL_CHECK(cond) _Static_assert(cond, #cond ": update fuzzy_layout.h")
FZL_CHECK(offsetof(fuzzy_in_term_t, b) == FZL_IN_TERM_B);
FZL_CHECK(offsetof(fuzzy_in_term_t, c) == FZL_IN_TERM_C);
FZL_CHECK(offsetof(fuzzy_in_term_t, d) == FZL_IN_TERM_D);
FZL_CHECK(offsetof(fuzzy_in_term_t, rise_inv) == FZL_IN_TERM_RISE_INV);
FZL_CHECK(offsetof(fuzzy_in_term_t, fall_inv) == FZL_IN_TERM_FALL_INV);
FZL_CHECK(sizeof(fuzzy_in_term_t) == FZL_IN_TERM_SIZE);
FZL_CHECK(offsetof(fuzzy_out_term_t, l6) == FZL_OUT_TERM_L6);
FZL_CHECK(offsetof(fuzzy_out_term_t, k3) == FZL_OUT_TERM_K3);
FZL_CHECK(sizeof(fuzzy_out_term_t) == FZL_OUT_TERM_SIZE);
FZL_CHECK(offsetof(fuzzy_input_t, n_terms) == FZL_INPUT_N_TERMS);
FZL_CHECK(offsetof(fuzzy_input_t, min) == FZL_INPUT_MIN);
FZL_CHECK(offsetof(fuzzy_input_t, max) == FZL_INPUT_MAX);
FZL_CHECK(sizeof(fuzzy_input_t) == FZL_INPUT_SIZE);
FZL_CHECK(offsetof(fuzzy_system_t, in[1]) == FZL_SYS_IN1);
FZL_CHECK(offsetof(fuzzy_system_t, in[1].n_terms) == FZL_SYS_IN1_N_TERMS);
FZL_CHECK(offsetof(fuzzy_system_t, out.terms) == FZL_SYS_OUT_TERMS);
FZL_CHECK(offsetof(fuzzy_system_t, out.scale) == FZL_SYS_OUT_SCALE);
FZL_CHECK(offsetof(fuzzy_system_t, out.mamdani_only) == FZL_SYS_OUT_MAMDANI);
FZL_CHECK(offsetof(fuzzy_system_t, rules) == FZL_SYS_RULES);
FZL_CHECK(sizeof(fuzzy_rule_t) == FZL_RULE_SIZE);
FZL_CHECK(offsetof(fuzzy_engine_t, sys) == FZL_ENGINE_SYS);
FZL_CHECK(offsetof(fuzzy_engine_t, pair_peak) == FZL_ENGINE_PAIR_PEAK);
FZL_CHECK(offsetof(fuzzy_engine_t, left_terms) == FZL_ENGINE_LEFT_TERMS);
FZL_CHECK(offsetof(fuzzy_result_t, out) == FZL_RESULT_OUT);
FZL_CHECK(offsetof(fuzzy_result_t, side) == FZL_RESULT_SIDE);
FZL_CHECK(offsetof(fuzzy_result_t, flags) == FZL_RESULT_FLAGS);
FZL_CHECK(offsetof(fuzzy_result_t, n_fired) == FZL_RESULT_N_FIRED);
FZL_CHECK(offsetof(fuzzy_result_t, fired) == FZL_RESULT_FIRED);
FZL_CHECK(sizeof(((fuzzy_result_t *)0)->fired[0]) == FZL_RESULT_FIRED_SIZE);
FZL_CHECK(FUZZY_FLAG_NONE_FIRED == FZL_FLAG_NONE_FIRED &&
          FUZZY_FLAG_TWO_SIDED == FZL_FLAG_TWO_SIDED && FUZZY_FLAG_SPLIT == FZL_FLAG_SPLIT &&
          FUZZY_NO_TERM == FZL_NO_TERM && FUZZY_SIDE_R == FZL_SIDE_R &&
          FUZZY_MAX_TERMS == FZL_MAX_TERMS);

#endif

fuzzy_mu_t fuzzy_rule_strength(const fuzzy_result_t *r, uint8_t number)
{
	for (uint8_t i = 0; i < r->n_fired; i++)
		if (r->fired[i].number == number)
			return r->fired[i].strength;
	return 0;
}

/* ---- Validation -------------------------------------------------------------------------
 * Run once, at boot: written for size rather than speed (avr-gcc makes big code of many
 * values live at once, so every breakpoint is fetched from flash where it is needed). */

/* Breakpoint k (0..3: a, b, c, d) of term i of an input's (out = 0) or the output's
 * (out = 1) table. */
static NOINLINE int16_t bp(const FLASH void *terms, uint8_t i, uint8_t k, uint8_t out)
{
	if (out)
		return (&((const FLASH fuzzy_out_term_t *)terms)[i].a)[k];
	return (&((const FLASH fuzzy_in_term_t *)terms)[i].a)[k];
}

/* FUZZY_INV_(w), as a function: one copy of the 32-bit division. */
static NOINLINE uint32_t inv_of(uint16_t w)
{
	return FUZZY_INV_(w);
}

/* A variable's terms: count, shape, universe, derived constants, order, overlaps; for the
 * output also the engine's left_terms and pair_peak. */
static fuzzy_status_t check_terms(fuzzy_engine_t *e, const FLASH void *terms, uint8_t n, int16_t lo,
                                  int16_t hi, uint8_t out)
{
	if (n == 0 || n > FUZZY_MAX_TERMS || lo >= hi)
		return FUZZY_ERR_TERM_COUNT;
	for (uint8_t i = 0; i < n; i++) {
		int16_t a = bp(terms, i, 0, out), b = bp(terms, i, 1, out);
		int16_t c = bp(terms, i, 2, out), d = bp(terms, i, 3, out);
		if (!(a <= b && b <= c && c <= d && a < d) || a < lo || d > hi)
			return FUZZY_ERR_TERM_SHAPE;
		/* Edge widths in uint16: exact for inputs; outputs are now within ±90. */
		uint16_t sr = (uint16_t)(b - a), sf = (uint16_t)(d - c);
		if (out) {
			const FLASH fuzzy_out_term_t *t = (const FLASH fuzzy_out_term_t *)terms + i;
			if (t->l6 != 6 * (d - a) || t->w3 != (int16_t)(3 * (sr + sf)) ||
			    t->k1 != 3 * (d * d - a * a) || t->k2 != 3 * ((int32_t)a * sr + (int32_t)d * sf) ||
			    t->k3 != (int16_t)(sf * sf - sr * sr))
				return FUZZY_ERR_DERIVED;
			if (a >= 0)
				e->left_terms |= (uint8_t)(1u << i);
		} else {
			const FLASH fuzzy_in_term_t *t = (const FLASH fuzzy_in_term_t *)terms + i;
			if (t->rise_inv != inv_of(sr) || t->fall_inv != inv_of(sf))
				return FUZZY_ERR_DERIVED;
		}
		if (i == 0)
			continue;
		int16_t pa = bp(terms, i - 1, 0, out), pc = bp(terms, i - 1, 2, out);
		int16_t pd = bp(terms, i - 1, 3, out);
		/* Terms of one support (a rising and a falling ramp across it) order by b. */
		if (a < pa || d < pd || (a == pa && d == pd && b <= bp(terms, i - 1, 1, out)))
			return FUZZY_ERR_UNSORTED;
		if (out && a < pd) {
			/* Output neighbours may overlap only between p's falling and t's rising edge,
			 * and there cross at height (d_i - a_j) / (sr_j + sf_i). */
			if (a < pc || pd > b)
				return FUZZY_ERR_OVERLAP;
			e->pair_peak[i - 1] = (uint16_t)(((uint32_t)(pd - a) << 15) / (uint16_t)(sr + pd - pc));
		}
		if (i > 1 && a < bp(terms, i - 2, 3, out))
			return FUZZY_ERR_OVERLAP; /* three terms would be active at once */
	}
	return FUZZY_OK;
}

fuzzy_status_t fuzzy_init(fuzzy_engine_t *e, const FLASH fuzzy_system_t *sys)
{
	fuzzy_status_t s;
	memset(e, 0, sizeof *e); /* e->sys = NULL: unusable until the end */
	for (uint8_t v = 0; v < 2; v++)
		if ((s = check_terms(e, sys->in[v].terms, sys->in[v].n_terms, sys->in[v].min,
		                     sys->in[v].max, 0)) != FUZZY_OK)
			return s;
	const FLASH fuzzy_output_t *o = &sys->out;
	const FLASH fuzzy_out_term_t *out = o->terms;
	uint8_t n = o->n_terms;
	if (n == 0 || n > FUZZY_MAX_TERMS || o->min >= o->max)
		return FUZZY_ERR_TERM_COUNT;
	if (o->min < -FUZZY_OUT_UNIT_LIMIT || o->max > FUZZY_OUT_UNIT_LIMIT || o->scale == 0 ||
	    o->scale > FUZZY_OUT_SCALE_MAX || o->mamdani_only > 1)
		return FUZZY_ERR_OUTPUT_RANGE;
	if ((s = check_terms(e, out, n, o->min, o->max, 1)) != FUZZY_OK)
		return s;

	uint8_t seen[32] = { 0 }; /* rule numbers used, a bit each */
	uint8_t n_cells = (uint8_t)(sys->in[0].n_terms * sys->in[1].n_terms);
	for (uint8_t i = 0; i < n_cells; i++) {
		const FLASH fuzzy_rule_t *cell = &sys->rules[i];
		uint8_t l = cell->out[FUZZY_SIDE_L], r = cell->out[FUZZY_SIDE_R], num = cell->number;
		if ((l == FUZZY_NO_TERM) != (r == FUZZY_NO_TERM))
			return FUZZY_ERR_RULE_TERM;
		if (l == FUZZY_NO_TERM)
			continue;
		if (l >= n || r >= n)
			return FUZZY_ERR_RULE_TERM;
		/* One-sided consequents: the side rule splits the output at 0 (and that keeps
		 * fuzzy_eval()'s constants within int16, see below). */
		if ((out[l].a < 0 && out[l].d > 0) || (out[r].a < 0 && out[r].d > 0))
			return FUZZY_ERR_RULE_SIDE;
		if (l != r && (out[l].a < 0 || out[r].d > 0 || o->mamdani_only))
			return FUZZY_ERR_RULE_SIDE;
		uint8_t bit = (uint8_t)(1u << (num & 7));
		if (num == 0 || (seen[num >> 3] & bit))
			return FUZZY_ERR_RULE_NUMBER;
		seen[num >> 3] |= bit;
	}

	/* No check of the pieces' constants is needed: fuzzy_eval() forms pieces only from
	 * fired terms, all on one side of 0 (the checks above and the side rule), and for
	 * breakpoints within [0, 90] (or, mirrored, [-90, 0]) they all fit int16: |l6| and
	 * |w3| <= 540, |k1| <= 3·8100, |k3| <= 8100, and k2 = 3(x0·e0 + x3·e3), where x0·e0
	 * is a_i·sr_i (0..45·45, as a_i + sr_i <= 90) or -d·sf of the term overlapping on the
	 * left (-90·90..0), and x3·e3 is d_j·sf_j (0..90·90) or -a·sr of the one overlapping on
	 * the right (-45·45..0): |k2| <= 3·10125 < 2^15 (test_fuzzy.c and test/sim/fuzzy_avr
	 * run a system that reaches it). The first engine checked such sums for every pair of
	 * neighbours, and so refused tables with a wide term that no rule names. */
	e->sys = sys;
	return FUZZY_OK;
}
