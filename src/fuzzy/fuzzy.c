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
 * Two builds of fuzzy_eval(), bit-identical (the simavr test compares them point by point
 * over four systems): the C below, the reference and the host build, and for the AVR the
 * same steps in one assembly routine. Compiled by avr-gcc 5.4, the first engine's C took
 * 1750..3400 cycles an inference, and no arrangement of it got the worst case under ~2900
 * (pointers to RAM end up in X, which has no displacement, while Z reads flash; values
 * spill to the stack); the assembly keeps the whole inference in registers and takes
 * 1124..1910 (make bench-fuzzy).
 */
#include "fuzzy.h"

#include <stddef.h>

#define HOT static inline __attribute__((always_inline))

/* (diff·inv) >> 16 for diff·inv < 2^32: a membership on an edge (30 cycles). Seven byte
 * products summed into the bytes that matter; the eighth, at bit 32, is zero because the
 * product fits 32 bits. */
HOT fuzzy_mu_t edge(uint16_t diff, uint32_t inv)
{
#if defined(__AVR__)
	uint16_t mu;
	uint8_t lo, zero;
	__asm__("clr  %2          \n\t"
	        "mul  %A3, %A4    \n\t" /* bit 0: only its high byte counts */
	        "mov  %1, r1      \n\t"
	        "mul  %A3, %C4    \n\t" /* bit 16 */
	        "movw %A0, r0     \n\t"
	        "mul  %A3, %B4    \n\t" /* bit 8 */
	        "add  %1, r0      \n\t"
	        "adc  %A0, r1     \n\t"
	        "adc  %B0, %2     \n\t"
	        "mul  %B3, %A4    \n\t" /* bit 8 */
	        "add  %1, r0      \n\t"
	        "adc  %A0, r1     \n\t"
	        "adc  %B0, %2     \n\t"
	        "mul  %B3, %B4    \n\t" /* bit 16 */
	        "add  %A0, r0     \n\t"
	        "adc  %B0, r1     \n\t"
	        "mul  %A3, %D4    \n\t" /* bit 24 */
	        "add  %B0, r0     \n\t"
	        "mul  %B3, %C4    \n\t" /* bit 24 */
	        "add  %B0, r0     \n\t"
	        "clr  __zero_reg__\n\t"
	        : "=&r"(mu), "=&r"(lo), "=&r"(zero)
	        : "r"(diff), "r"(inv));
	return mu;
#else
	return (fuzzy_mu_t)(((uint64_t)diff * inv) >> 16);
#endif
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
 * In five steps. The C below is the reference and the host build; the AVR build runs the
 * same steps in assembly, bit for bit (further down).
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

#if !defined(__AVR__)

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
	return neg ? (int16_t)-(int16_t)q : (int16_t)q;
}

void fuzzy_eval(const fuzzy_engine_t *e, int16_t in0, int16_t in1, uint8_t side,
                fuzzy_result_t *r)
{
	const fuzzy_system_t *sys = e->sys;
	fuzzy_mu_t mu[2][2], height[FUZZY_MAX_TERMS];

	side = r->side = (side == FUZZY_SIDE_R) ? FUZZY_SIDE_R : FUZZY_SIDE_L;

	/* 0. Fuzzify. */
	uint8_t first0 = fuzzify(mu[0], &sys->in[0], in0);
	uint8_t first1 = fuzzify(mu[1], &sys->in[1], in1);

	/* 1. Fire. */
	uint8_t n_cols = sys->in[1].n_terms, mask = 0, flags = 0, n = 0;
	for (uint8_t i = 0; i < 2; i++) {
		if (!mu[0][i])
			continue; /* also keeps a missing last row unread */
		const fuzzy_rule_t *cell = &sys->rules[(first0 + i) * n_cols + first1];
		for (uint8_t j = 0; j < 2; j++, cell++) {
			fuzzy_mu_t w = mu[0][i] < mu[1][j] ? mu[0][i] : mu[1][j];
			if (!w)
				continue;
			uint8_t k = cell->out[side];
			if (k == FUZZY_NO_TERM)
				continue;
			if (cell->out[FUZZY_SIDE_L] != cell->out[FUZZY_SIDE_R])
				flags |= FUZZY_FLAG_TWO_SIDED;
			r->fired[n].number = cell->number;
			r->fired[n].strength = w;
			n++;
			uint8_t bit = (uint8_t)(1u << k);
			if (!(mask & bit) || w > height[k])
				height[k] = w;
			mask |= bit;
		}
	}
	r->n_fired = n;

	/* 2. The side rule. */
	uint8_t left = mask & e->left_terms;
	if (left && left != mask) {
		flags |= FUZZY_FLAG_SPLIT;
		mask = side ? (uint8_t)(mask ^ left) : left;
	}

	/* 3. Area and moment. */
	sums_t s = { 0, 0 };
	const fuzzy_out_term_t *t = sys->out.terms;
	uint8_t carried = 0; /* p's left edge came from term k-1 */
	piece_t p = { 0, 0, 0, 0 };
	for (uint8_t k = 0; mask; k++, t++, mask >>= 1) {
		if (!(mask & 1))
			continue;
		uint16_t h = height[k];
		if (!carried) {
			p.x0 = t->a;
			p.x1 = t->b;
		}
		p.x2 = t->c;
		p.x3 = t->d;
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
				p.x2 = t[1].b;
				p.x3 = t[1].a;
			} else if (hv) {
				piece_t v = { t->d, t->c, t[1].b, t[1].a };
				add_piece(&s, hv, v);
			}
		}
		add_piece(&s, h, p);
		if (carried) {
			p.x0 = t->d;
			p.x1 = t->c;
		}
	}

	/* 4. The centroid. */
	if ((int32_t)s.area6 <= 0) {
		r->flags = flags | FUZZY_FLAG_NONE_FIRED;
		r->out = 0;
		return;
	}
	r->flags = flags;
	r->out = centroid((int32_t)s.moment6, s.area6, sys->out.scale);
}

#endif

#if defined(__AVR__)

/* ---- The AVR build: fuzzy_eval() in assembly -------------------------------------------
 *
 * The C fuzzy_eval() above, step for step and bit for bit (the simavr test compares the two
 * builds point by point). avr-gcc 5.4's code for that C took twice the cycles and more:
 * it keeps pointers to RAM in X, which has no displacement, while Z reads flash, and it
 * spills to the stack what this routine keeps in registers.
 *
 * Calling convention (avr-gcc): e in r24:25, in0 r22:23, in1 r20:21, side r18, r r16:17;
 * r2..r17 and Y (r28:29) saved; r0 scratch; r1 = 0 on return. Stack: 18 saved registers,
 * a 27-byte frame (Y+1..), 2 more bytes in step 3 and 6 + 2 for an own-piece overlap, and
 * fuzzy_membership()'s own use.
 *
 * Registers by step:
 *  0 (fuzzify, subroutine 90): Z = the input (flash), r8:9 = x, r6:7 = the term,
 *    r11 = terms after it, r14 = n_terms - 1; results r2:3, r4:5 (memberships), r10 (first).
 *  1 (fire, subroutines 10 and 11): Z = the cell (flash), X = the next fired[] slot,
 *    r2 = fired terms (mask), r4 = fired rules, r5 = σ, T = a two-sided cell fired;
 *    r16:17 the row's membership m0, r18:19 the column's m1, r20:21 w = min(m0, m1);
 *    r1 = 0 (no multiplication in this step).
 *  3 (integrate): X = &height[k], Y = &pair_peak[k], Z = &terms[k] (flash);
 *    r2..5 the sum of 6·area, r6..9 of 6·moment (modulo 2^32); r10 = 0; r11 = the fired
 *    terms from k on; r12 = flags; the piece: r14, r15 = x0, x1, r24, r25 = x2, x3 and
 *    r22:23 = its height h; r13 = 1 when it is term k itself (constants from flash);
 *    T = x0, x1 came from term k-1 (its falling edge, run back).
 *    Piece subroutine 50: r18:19 = h², r20:21 = h³, r16:17 the constant at hand.
 *  4 (centroid): the area brought to 16 significant bits in r4:3, the moment along in
 *    r9:8:7, num = moment·scale in r19..16, the quotient in r25:24. */

_Static_assert(sizeof(fuzzy_input_t) == 7 && offsetof(fuzzy_input_t, n_terms) == 2 &&
               offsetof(fuzzy_input_t, min) == 3 && offsetof(fuzzy_input_t, max) == 5 &&
               sizeof(fuzzy_in_term_t) == 16 && offsetof(fuzzy_in_term_t, c) == 4 &&
               offsetof(fuzzy_in_term_t, d) == 6 && sizeof(fuzzy_out_term_t) == 14 &&
               offsetof(fuzzy_out_term_t, l6) == 4 && offsetof(fuzzy_out_term_t, k3) == 12 &&
               sizeof(fuzzy_rule_t) == 3, "table layouts changed: update fuzzy_eval's assembly");
_Static_assert(offsetof(fuzzy_system_t, in[1]) == 7 && offsetof(fuzzy_system_t, in[1].n_terms) == 9 &&
               offsetof(fuzzy_system_t, out.terms) == 14 && offsetof(fuzzy_system_t, out.scale) == 19 &&
               offsetof(fuzzy_system_t, rules) == 21, "fuzzy_system_t changed: update fuzzy_eval's assembly");
_Static_assert(offsetof(fuzzy_engine_t, sys) == 0 && offsetof(fuzzy_engine_t, pair_peak) == 2 &&
               offsetof(fuzzy_engine_t, left_terms) == 16, "fuzzy_engine_t changed: update fuzzy_eval's assembly");
_Static_assert(offsetof(fuzzy_result_t, out) == 0 && offsetof(fuzzy_result_t, side) == 2 &&
               offsetof(fuzzy_result_t, flags) == 3 && offsetof(fuzzy_result_t, n_fired) == 4 &&
               offsetof(fuzzy_result_t, fired) == 5 && sizeof(((fuzzy_result_t *)0)->fired[0]) == 3,
               "fuzzy_result_t changed: update fuzzy_eval's assembly");
_Static_assert(FUZZY_FLAG_NONE_FIRED == 1 && FUZZY_FLAG_TWO_SIDED == 2 && FUZZY_FLAG_SPLIT == 4 &&
               FUZZY_NO_TERM == 0xFF && FUZZY_SIDE_R == 1 && FUZZY_MAX_TERMS == 8,
               "constants changed: update fuzzy_eval's assembly");

/* floor(65535 / d) - 256 for d = 128..255 (the high byte of a normalised divisor): the
 * reciprocal the assembly's division estimates its quotient digits from. */
static const FLASH uint8_t fuzzy_rcp_[128] __attribute__((used)) = {
	255, 252, 248, 244, 240, 236, 233, 229, 225, 222, 218, 215, 212, 208, 205, 202,
	199, 195, 192, 189, 186, 183, 180, 178, 175, 172, 169, 166, 164, 161, 158, 156,
	153, 151, 148, 146, 143, 141, 138, 136, 134, 131, 129, 127, 125, 122, 120, 118,
	116, 114, 112, 110, 108, 106, 104, 102, 100,  98,  96,  94,  92,  90,  88,  87,
	 85,  83,  81,  80,  78,  76,  74,  73,  71,  70,  68,  66,  65,  63,  62,  60,
	 59,  57,  56,  54,  53,  51,  50,  48,  47,  46,  44,  43,  41,  40,  39,  37,
	 36,  35,  33,  32,  31,  30,  28,  27,  26,  25,  24,  22,  21,  20,  19,  18,
	 17,  15,  14,  13,  12,  11,  10,   9,   8,   7,   6,   5,   4,   3,   2,   1,
};

__asm__(
	".pushsection .text.fuzzy_eval,\"ax\",@progbits \n"
	".global fuzzy_eval \n"
	".type fuzzy_eval, @function \n"
	/* The frame (Y+1..): the memberships, first terms, clip heights, saved arguments. */
	".equ FZ_MU00, 1 \n .equ FZ_MU01, 3 \n .equ FZ_MU10, 5 \n .equ FZ_MU11, 7 \n"
	".equ FZ_FIRST0, 9 \n .equ FZ_FIRST1, 10 \n .equ FZ_HEIGHT, 11 \n"
	".equ FZ_E, 27 \n .equ FZ_R, 29 \n .equ FZ_SIDE, 31 \n .equ FZ_X1, 32 \n .equ FZ_FRAME, 33 \n"
	".equ FZE_PEAK, 2 \n .equ FZE_LEFT, 16 \n"
	".equ FZS_IN1, 7 \n .equ FZS_NCOLS, 9 \n .equ FZS_TERMS, 14 \n .equ FZS_SCALE, 19 \n"
	".equ FZS_RULES, 21 \n"
	".equ FZR_SIDE, 2 \n .equ FZR_FLAGS, 3 \n .equ FZR_NFIRED, 4 \n .equ FZR_FIRED, 5 \n"

	/* acc(a0..a3) += k(kl:kh, signed) · h(hl:hh, unsigned), modulo 2^32: four byte
	 * products; MULSU makes the high byte of k signed and leaves the product's sign in the
	 * carry, which SBC turns into the sign extension of the top byte. r10 = 0. 22 cycles. */
	".macro FZ_MAC a0, a1, a2, a3, kl, kh, hl, hh \n"
	"	mulsu \\kh, \\hl  \n"
	"	sbc   \\a3, r10   \n"
	"	add   \\a1, r0    \n"
	"	adc   \\a2, r1    \n"
	"	adc   \\a3, r10   \n"
	"	mulsu \\kh, \\hh  \n"
	"	add   \\a2, r0    \n"
	"	adc   \\a3, r1    \n"
	"	mul   \\kl, \\hh  \n"
	"	add   \\a1, r0    \n"
	"	adc   \\a2, r1    \n"
	"	adc   \\a3, r10   \n"
	"	mul   \\kl, \\hl  \n"
	"	add   \\a0, r0    \n"
	"	adc   \\a1, r1    \n"
	"	adc   \\a2, r10   \n"
	"	adc   \\a3, r10   \n"
	".endm \n"
	/* r16:17 *= 3 (r0:1 as scratch). */
	".macro FZ_TIMES3 \n"
	"	movw  r0, r16     \n"
	"	lsl   r0          \n"
	"	rol   r1          \n"
	"	add   r16, r0     \n"
	"	adc   r17, r1     \n"
	".endm \n"
	/* r16:17 = the signed byte x; r16:17 += or -= the signed byte x: the byte with carry,
	 * then the high byte corrected for x's sign extension (-256 when x < 0). r10 = 0. */
	".macro FZ_SETX x \n"
	"	mov   r16, \\x    \n"
	"	clr   r17         \n"
	"	sbrc  r16, 7      \n"
	"	com   r17         \n"
	".endm \n"
	".macro FZ_ADDX x \n"
	"	add   r16, \\x    \n"
	"	adc   r17, r10    \n"
	"	sbrc  \\x, 7      \n"
	"	dec   r17         \n"
	".endm \n"
	".macro FZ_SUBX x \n"
	"	sub   r16, \\x    \n"
	"	sbc   r17, r10    \n"
	"	sbrc  \\x, 7      \n"
	"	inc   r17         \n"
	".endm \n"
	/* r16:17 = the next constant of term k from flash (Z+), negated when neg = 1. */
	".macro FZ_LPMK neg \n"
	"	lpm   r16, Z+     \n"
	"	lpm   r17, Z+     \n"
	".if \\neg \n"
	"	com   r17         \n"
	"	neg   r16         \n"
	"	sbci  r17, 0xFF   \n"
	".endif \n"
	".endm \n"

"fuzzy_eval: \n"
	"	push  r2  \n	push  r3  \n	push  r4  \n	push  r5  \n	push  r6  \n	push  r7  \n"
	"	push  r8  \n	push  r9  \n	push  r10 \n	push  r11 \n	push  r12 \n	push  r13 \n"
	"	push  r14 \n	push  r15 \n	push  r16 \n	push  r17 \n	push  r28 \n	push  r29 \n"
	"	in    r28, __SP_L__         \n"
	"	in    r29, __SP_H__         \n"
	"	sbiw  r28, FZ_FRAME         \n"
	"	in    r0, __SREG__          \n"
	"	cli                         \n"
	"	out   __SP_H__, r29         \n"
	"	out   __SREG__, r0          \n"
	"	out   __SP_L__, r28         \n"
	"	std   Y+FZ_E, r24           \n"
	"	std   Y+FZ_E+1, r25         \n"
	"	std   Y+FZ_R, r16           \n"
	"	std   Y+FZ_R+1, r17         \n"
	"	std   Y+FZ_X1, r20          \n"
	"	std   Y+FZ_X1+1, r21        \n"
	"	clr   r5                    \n" /* σ = R iff side == FUZZY_SIDE_R, else L */
	"	cpi   r18, 1                \n"
	"	brne  1f                    \n"
	"	inc   r5                    \n"
"1:	std   Y+FZ_SIDE, r5         \n"
	"	movw  r30, r16              \n"
	"	std   Z+FZR_SIDE, r5        \n" /* r->side */

	/* ---- 0. Fuzzify both inputs; sys stays in r12:13. */
	"	movw  r26, r24              \n"
	"	ld    r12, X+               \n"
	"	ld    r13, X                \n"
	"	movw  r30, r12              \n" /* &sys->in[0] */
	"	movw  r8, r22               \n"
	"	rcall 90f                   \n"
	"	std   Y+FZ_MU00, r2         \n"
	"	std   Y+FZ_MU00+1, r3       \n"
	"	std   Y+FZ_MU01, r4         \n"
	"	std   Y+FZ_MU01+1, r5       \n"
	"	std   Y+FZ_FIRST0, r10      \n"
	"	movw  r30, r12              \n"
	"	adiw  r30, FZS_IN1          \n"
	"	ldd   r8, Y+FZ_X1           \n"
	"	ldd   r9, Y+FZ_X1+1         \n"
	"	rcall 90f                   \n"
	"	std   Y+FZ_MU10, r2         \n"
	"	std   Y+FZ_MU10+1, r3       \n"
	"	std   Y+FZ_MU11, r4         \n"
	"	std   Y+FZ_MU11+1, r5       \n"

	/* ---- 1. Fire the cells: Z = &rules[first0·n_cols + first1], 3 bytes a cell; the
	 * second row 3·n_cols on (r8:9). */
	"	movw  r30, r12              \n"
	"	adiw  r30, FZS_NCOLS        \n"
	"	lpm   r6, Z                 \n" /* n_cols */
	"	adiw  r30, FZS_RULES-FZS_NCOLS \n"
	"	lpm   r24, Z+               \n"
	"	lpm   r25, Z                \n"
	"	ldd   r20, Y+FZ_FIRST0      \n"
	"	mul   r20, r6               \n"
	"	add   r0, r10               \n" /* + first1 (r10 from subroutine 90): < 64 cells */
	"	clr   r1                    \n"
	"	mov   r20, r0               \n"
	"	lsl   r20                   \n"
	"	add   r20, r0               \n" /* 3 bytes a cell: < 192 */
	"	movw  r30, r24              \n"
	"	add   r30, r20              \n"
	"	adc   r31, r1               \n"
	"	mov   r7, r6                \n"
	"	lsl   r7                    \n"
	"	add   r7, r6                \n"
	"	movw  r8, r30               \n"
	"	add   r8, r7                \n"
	"	adc   r9, r1                \n"
	"	ldd   r26, Y+FZ_R           \n" /* X = r->fired */
	"	ldd   r27, Y+FZ_R+1         \n"
	"	adiw  r26, FZR_FIRED        \n"
	"	ldd   r5, Y+FZ_SIDE         \n"
	"	clr   r2                    \n"
	"	clr   r4                    \n"
	"	clt                         \n"
	"	ldd   r16, Y+FZ_MU00        \n"
	"	ldd   r17, Y+FZ_MU00+1      \n"
	"	rcall 10f                   \n"
	"	movw  r30, r8               \n"
	"	ldd   r16, Y+FZ_MU01        \n"
	"	ldd   r17, Y+FZ_MU01+1      \n"
	"	rcall 10f                   \n"
	"	ldd   r30, Y+FZ_R           \n"
	"	ldd   r31, Y+FZ_R+1         \n"
	"	std   Z+FZR_NFIRED, r4      \n"

	/* ---- 2. The side rule: fired terms on both sides of 0 -> the σ side only. */
	"	clr   r12                   \n" /* flags */
	"	bld   r12, 1                \n" /* FUZZY_FLAG_TWO_SIDED */
	"	ldd   r26, Y+FZ_E           \n"
	"	ldd   r27, Y+FZ_E+1         \n"
	"	ld    r30, X+               \n" /* Z = sys, X = e->pair_peak */
	"	ld    r31, X+               \n"
	"	adiw  r26, FZE_LEFT-FZE_PEAK \n"
	"	ld    r24, X                \n"
	"	sbiw  r26, FZE_LEFT-FZE_PEAK \n"
	"	and   r24, r2               \n"
	"	breq  20f                   \n" /* nothing on the left */
	"	cp    r24, r2               \n"
	"	breq  20f                   \n" /* everything on the left */
	"	ldi   r25, 4                \n" /* FUZZY_FLAG_SPLIT */
	"	or    r12, r25              \n"
	"	sbrc  r5, 0                 \n"
	"	eor   r24, r2               \n" /* σ = R: the right-hand terms */
	"	mov   r2, r24               \n"
"20:	mov   r11, r2               \n"

	/* ---- 3. Area and moment, term by term. First skip to the first fired term: its
	 * index k in r16 (the mask is never empty: every fired rule has a term). */
	"	adiw  r30, FZS_TERMS        \n"
	"	lpm   r24, Z+               \n"
	"	lpm   r25, Z                \n"
	"	movw  r30, r24              \n" /* Z = terms */
	"	push  r28                   \n" /* the frame, for step 4 */
	"	push  r29                   \n"
	"	movw  r24, r28              \n" /* X = &height[0], Y = pair_peak */
	"	movw  r28, r26              \n"
	"	movw  r26, r24              \n"
	"	adiw  r26, FZ_HEIGHT        \n"
	"	clr   r10                   \n"
	"	clr   r2                    \n"
	"	clr   r3                    \n"
	"	movw  r4, r2                \n"
	"	movw  r6, r2                \n"
	"	movw  r8, r2                \n"
	"	tst   r11                   \n"
	"	brne  21f                   \n"
	"	rjmp  39f                   \n" /* nothing fired */
"21:	clr   r16                   \n"
	"	rjmp  23f                   \n"
"22:	lsr   r11                   \n"
	"	inc   r16                   \n"
"23:	sbrs  r11, 0                \n"
	"	rjmp  22b                   \n"
	"	ldi   r17, 14               \n" /* Z += 14k, X += 2k, Y += 2k */
	"	mul   r16, r17              \n"
	"	add   r30, r0               \n"
	"	adc   r31, r1               \n"
	"	lsl   r16                   \n"
	"	add   r26, r16              \n"
	"	adc   r27, r10              \n"
	"	add   r28, r16              \n"
	"	adc   r29, r10              \n"
	"	clt                         \n"
"30:	lsr   r11                   \n" /* C = term k fired; bit 0 now: term k+1 fired */
	"	brcs  31f                   \n"
	"	adiw  r26, 2                \n"
	"	adiw  r28, 2                \n"
	"	adiw  r30, 14               \n"
	"	rjmp  30b                   \n"
"31:	ld    r22, X+               \n" /* h = height[k] */
	"	ld    r23, X+               \n"
	"	clr   r13                   \n"
	"	brts  32f                   \n"
	"	inc   r13                   \n" /* own left edge: term k's piece, unless folded right */
	"	lpm   r14, Z+               \n" /* x0 = a, x1 = b */
	"	lpm   r15, Z+               \n"
	"	rjmp  33f                   \n"
"32:	adiw  r30, 2                \n" /* left edge carried in */
"33:	lpm   r24, Z+               \n" /* x2 = c, x3 = d */
	"	lpm   r25, Z+               \n"
	"	clt                         \n" /* Z = &terms[k].l6; terms[k+1] at Z+10 */
	"	sbrs  r11, 0                \n"
	"	rjmp  38f                   \n" /* no fired neighbour on the right */
	"	ld    r18, X+               \n" /* h_next = height[k+1] */
	"	ld    r19, X                \n"
	"	sbiw  r26, 1                \n"
	"	ldd   r20, Y+0              \n" /* hv = min(h, h_next, pair_peak[k]) */
	"	ldd   r21, Y+1              \n"
	"	cp    r22, r20              \n"
	"	cpc   r23, r21              \n"
	"	brcc  34f                   \n"
	"	movw  r20, r22              \n"
"34:	cp    r18, r20              \n"
	"	cpc   r19, r21              \n"
	"	brcc  35f                   \n"
	"	movw  r20, r18              \n"
"35:	cp    r20, r18              \n"
	"	cpc   r21, r19              \n"
	"	brne  36f                   \n"
	"	set                         \n" /* hv = h_next: the overlap goes with k+1 */
	"	cp    r22, r18              \n"
	"	cpc   r23, r19              \n"
	"	brne  38f                   \n"
	"	rjmp  37f                   \n" /* h = h_next: one piece with k+1 (x0, x1 kept) */
"36:	cp    r20, r22              \n"
	"	cpc   r21, r23              \n"
	"	brne  40f                   \n"
	"	clr   r13                   \n" /* hv = h: right edge = k+1's rising one, run back */
	"	adiw  r30, 10               \n"
	"	lpm   r25, Z+               \n"
	"	lpm   r24, Z                \n"
	"	sbiw  r30, 11               \n"
	"	rjmp  38f                   \n"
"40:	cp    r20, r10              \n" /* hv = peak: the overlap on its own (none if 0) */
	"	cpc   r21, r10              \n"
	"	breq  38f                   \n"
	"	push  r13                   \n"
	"	push  r14                   \n"
	"	push  r15                   \n"
	"	push  r24                   \n"
	"	push  r25                   \n"
	"	push  r22                   \n"
	"	push  r23                   \n"
	"	clr   r13                   \n"
	"	mov   r14, r25              \n" /* (d, c, b', a') at hv */
	"	mov   r15, r24              \n"
	"	adiw  r30, 10               \n"
	"	lpm   r25, Z+               \n"
	"	lpm   r24, Z                \n"
	"	sbiw  r30, 11               \n"
	"	movw  r22, r20              \n"
	"	rcall 50f                   \n"
	"	pop   r23                   \n"
	"	pop   r22                   \n"
	"	pop   r25                   \n"
	"	pop   r24                   \n"
	"	pop   r15                   \n"
	"	pop   r14                   \n"
	"	pop   r13                   \n"
"38:	rcall 50f                   \n" /* term k's piece at h */
	"	brtc  37f                   \n"
	"	mov   r14, r25              \n" /* k+1's left edge: k's falling edge, run back */
	"	mov   r15, r24              \n"
"37:	tst   r11                   \n"
	"	breq  39f                   \n" /* no fired term left */
	"	adiw  r28, 2                \n"
	"	adiw  r30, 10               \n"
	"	rjmp  30b                   \n"
	/* ---- 4. The centroid: round(moment·scale / area), saturated to ±0x7FFF. */
"39:	pop   r29                   \n" /* Y = the frame; Z = sys; X = r */
	"	pop   r28                   \n"
	"	ldd   r26, Y+FZ_E           \n"
	"	ldd   r27, Y+FZ_E+1         \n"
	"	ld    r30, X+               \n"
	"	ld    r31, X                \n"
	"	ldd   r26, Y+FZ_R           \n"
	"	ldd   r27, Y+FZ_R+1         \n"
	"	mov   r0, r2                \n" /* (int32) area <= 0: nothing fired */
	"	or    r0, r3                \n"
	"	or    r0, r4                \n"
	"	or    r0, r5                \n"
	"	breq  76f                   \n"
	"	sbrs  r5, 7                 \n"
	"	rjmp  77f                   \n"
"76:	rjmp  60f                   \n"
"77:                                \n"
	"	adiw  r26, FZR_FLAGS        \n"
	"	st    X, r12                \n"
	"	sbiw  r26, FZR_FLAGS        \n"
	"	clt                         \n" /* T = moment < 0; moment = |moment| */
	"	sbrs  r9, 7                 \n"
	"	rjmp  61f                   \n"
	"	set                         \n"
	"	com   r6                    \n"
	"	com   r7                    \n"
	"	com   r8                    \n"
	"	com   r9                    \n"
	"	sec                         \n"
	"	adc   r6, r10               \n"
	"	adc   r7, r10               \n"
	"	adc   r8, r10               \n"
	"	adc   r9, r10               \n"
	/* Area to 16 significant bits (r4:3), moment along (r9:8:7): usually the area has
	 * 17..24 bits; then shift both up until bit 23 is set and drop the low byte (the
	 * moment, under 2^7 times the area, cannot overflow). The same quotient as shifting
	 * down, as the C does. */
"61:	tst   r5                    \n"
	"	breq  63f                   \n"
	"	rjmp  64f                   \n" /* 25..27 bits: r5:4:3 is the area a byte down, r9:8:7
	                                       the moment; then bits down */
"62:	lsr   r5                    \n"
	"	ror   r4                    \n"
	"	ror   r3                    \n"
	"	lsr   r9                    \n"
	"	ror   r8                    \n"
	"	ror   r7                    \n"
"64:	tst   r5                    \n"
	"	brne  62b                   \n"
	"	rjmp  67f                   \n"
"63:	tst   r4                    \n"
	"	brne  65f                   \n"
	"	mov   r4, r3                \n" /* under 2^16: as it is */
	"	mov   r3, r2                \n"
	"	mov   r9, r8                \n"
	"	mov   r8, r7                \n"
	"	mov   r7, r6                \n"
	"	rjmp  67f                   \n"
"66:	lsl   r2                    \n" /* 17..24 bits: up until bit 23, then a byte down */
	"	rol   r3                    \n"
	"	rol   r4                    \n"
	"	lsl   r6                    \n"
	"	rol   r7                    \n"
	"	rol   r8                    \n"
	"	rol   r9                    \n"
"65:	sbrs  r4, 7                 \n"
	"	rjmp  66b                   \n"
	/* num (r19..16) = moment (r9:8:7, < 2^23) · scale (r21:20) */
"67:	adiw  r30, FZS_SCALE        \n"
	"	lpm   r20, Z+               \n"
	"	lpm   r21, Z                \n"
	"	mul   r7, r20               \n"
	"	movw  r16, r0               \n"
	"	mul   r8, r21               \n"
	"	movw  r18, r0               \n"
	"	mul   r7, r21               \n"
	"	add   r17, r0               \n"
	"	adc   r18, r1               \n"
	"	adc   r19, r10              \n"
	"	mul   r8, r20               \n"
	"	add   r17, r0               \n"
	"	adc   r18, r1               \n"
	"	adc   r19, r10              \n"
	"	mul   r9, r20               \n"
	"	add   r18, r0               \n"
	"	adc   r19, r1               \n"
	"	mul   r9, r21               \n"
	"	add   r19, r0               \n"
	/* q = round(num / area) half up = (floor(2·num / area) + 1) / 2, saturated to
	 * 0x7FFF: 2·num < area·2^16, or else beyond ±90 units x scale (not for a valid
	 * table). The 16-bit quotient of 2·num by the area in two base-256 digits (Knuth's
	 * algorithm D), each estimated from a reciprocal of the area's high byte and
	 * corrected by at most two steps either way (subroutine 76): r25 and r24. */
	"	lsl   r16                   \n"
	"	rol   r17                   \n"
	"	rol   r18                   \n"
	"	rol   r19                   \n"
	"	brcs  69f                   \n"
	"	cp    r18, r3               \n"
	"	cpc   r19, r4               \n"
	"	brcc  69f                   \n"
	"	rjmp  71f                   \n"
"70:	lsl   r3                    \n" /* an area under 2^15: normalise (both scaled alike,
	                                       2·num stays under area·2^16) */
	"	rol   r4                    \n"
	"	lsl   r16                   \n"
	"	rol   r17                   \n"
	"	rol   r18                   \n"
	"	rol   r19                   \n"
"71:	sbrs  r4, 7                 \n"
	"	rjmp  70b                   \n"
	"	ldi   r30, lo8(fuzzy_rcp_-128) \n" /* r20 = floor(65535 / area_high) - 256 */
	"	ldi   r31, hi8(fuzzy_rcp_-128) \n"
	"	add   r30, r4               \n"
	"	adc   r31, r10              \n"
	"	lpm   r20, Z                \n"
	"	rcall 176f                  \n" /* the high digit, from r19:18:17 */
	"	mov   r25, r24              \n"
	"	mov   r19, r18              \n" /* the low digit, from remainder:r16 */
	"	mov   r18, r17              \n"
	"	mov   r17, r16              \n"
	"	rcall 176f                  \n"
	"	movw  r16, r24              \n"
	"	movw  r24, r16              \n"
	"	adiw  r24, 1                \n"
	"	ror   r25                   \n" /* the 17-bit sum halved */
	"	ror   r24                   \n"
	"	sbrc  r25, 7                \n" /* 2^15: saturated */
	"	sbiw  r24, 1                \n"
"74:	brtc  75f                   \n"
	"	com   r25                   \n" /* negative moment */
	"	neg   r24                   \n"
	"	sbci  r25, 0xFF             \n"
	"	rjmp  75f                   \n"
"69:	ldi   r24, 0xFF             \n"
	"	ldi   r25, 0x7F             \n"
	"	rjmp  74b                   \n"
"60:	ldi   r24, 1                \n" /* FUZZY_FLAG_NONE_FIRED */
	"	or    r12, r24              \n"
	"	adiw  r26, FZR_FLAGS        \n"
	"	st    X, r12                \n"
	"	sbiw  r26, FZR_FLAGS        \n"
	"	clr   r24                   \n"
	"	clr   r25                   \n"
"75:	st    X+, r24               \n" /* r->out */
	"	st    X, r25                \n"
	"	clr   r1                    \n"
	"	adiw  r28, FZ_FRAME         \n"
	"	in    r0, __SREG__          \n"
	"	cli                         \n"
	"	out   __SP_H__, r29         \n"
	"	out   __SREG__, r0          \n"
	"	out   __SP_L__, r28         \n"
	"	pop   r29 \n	pop   r28 \n	pop   r17 \n	pop   r16 \n	pop   r15 \n	pop   r14 \n"
	"	pop   r13 \n	pop   r12 \n	pop   r11 \n	pop   r10 \n	pop   r9  \n	pop   r8  \n"
	"	pop   r7  \n	pop   r6  \n	pop   r5  \n	pop   r4  \n	pop   r3  \n	pop   r2  \n"
	"	ret                         \n"

	/* One quotient digit: r24 = floor(U / D) for U = r19:18:17 < D·256, D = r4:3 with its
	 * top bit set, r20 = floor(65535 / r4) - 256. Returns the remainder in r18:17
	 * (r19 = 0). The estimate q = floor((r19:18)·(256 + r20) / 65536) is at most two off
	 * floor((r19:18) / r4), which is at most two above the digit (Knuth, normalised
	 * divisor), so the correction loops turn at most twice each. */
"176:	mul   r18, r20              \n"
	"	mov   r22, r1               \n"
	"	mul   r19, r20              \n"
	"	add   r22, r0               \n"
	"	mov   r24, r1               \n"
	"	adc   r24, r10              \n"
	"	add   r22, r18              \n" /* + (r19:18)·256 */
	"	adc   r24, r19              \n"
	"	brcc  177f                  \n"
	"	ldi   r24, 0xFF             \n" /* 256 or more: the digit is at most 255 */
"177:	clr   r21                   \n" /* r21:19:18:17 = U - q·D, signed */
	"	mul   r24, r3               \n"
	"	sub   r17, r0               \n"
	"	sbc   r18, r1               \n"
	"	sbc   r19, r10              \n"
	"	sbc   r21, r10              \n"
	"	mul   r24, r4               \n"
	"	sub   r18, r0               \n"
	"	sbc   r19, r1               \n"
	"	sbc   r21, r10              \n"
"178:	sbrs  r21, 7                \n" /* q too large: one less */
	"	rjmp  179f                  \n"
	"	dec   r24                   \n"
	"	add   r17, r3               \n"
	"	adc   r18, r4               \n"
	"	adc   r19, r10              \n"
	"	adc   r21, r10              \n"
	"	rjmp  178b                  \n"
"179:	tst   r19                   \n" /* q too small: one more */
	"	brne  180f                  \n"
	"	cp    r17, r3               \n"
	"	cpc   r18, r4               \n"
	"	brcs  181f                  \n"
"180:	inc   r24                   \n"
	"	sub   r17, r3               \n"
	"	sbc   r18, r4               \n"
	"	sbc   r19, r10              \n"
	"	rjmp  179b                  \n"
"181:	ret                         \n"

	/* Fire a row: Z = its first cell of the block, r16:17 = its membership. */
"10:	cp    r16, r1               \n"
	"	cpc   r17, r1               \n"
	"	breq  19f                   \n" /* 0: no cell of the row fires (a missing last row
	                                       is never read) */
	"	ldd   r18, Y+FZ_MU10        \n"
	"	ldd   r19, Y+FZ_MU10+1      \n"
	"	rcall 11f                   \n"
	"	ldd   r18, Y+FZ_MU11        \n"
	"	ldd   r19, Y+FZ_MU11+1      \n"
	/* Fire a cell: Z = the cell, r16:17 = m0, r18:19 = m1; returns with Z at the next. */
"11:	movw  r20, r16              \n" /* w = min(m0, m1) */
	"	cp    r18, r16              \n"
	"	cpc   r19, r17              \n"
	"	brcc  12f                   \n"
	"	movw  r20, r18              \n"
"12:	cp    r20, r1               \n"
	"	cpc   r21, r1               \n"
	"	breq  18f                   \n" /* w = 0: the cell does not fire */
	"	lpm   r22, Z+               \n" /* out[L] */
	"	lpm   r23, Z+               \n" /* out[R] */
	"	lpm   r24, Z+               \n" /* number */
	"	mov   r25, r22              \n" /* k = out[σ] */
	"	sbrc  r5, 0                 \n"
	"	mov   r25, r23              \n"
	"	cpi   r25, 0xFF             \n"
	"	breq  19f                   \n" /* an empty cell */
	"	cpse  r22, r23              \n"
	"	set                         \n" /* a two-sided cell */
	"	st    X+, r24               \n" /* fired[n] = { number, w } */
	"	st    X+, r20               \n"
	"	st    X+, r21               \n"
	"	inc   r4                    \n"
	"	ldi   r22, 1                \n" /* r22 = 1 << k, k = 4·k2 + 2·k1 + k0 < 8 */
	"	sbrc  r25, 1                \n"
	"	ldi   r22, 4                \n"
	"	sbrc  r25, 0                \n"
	"	lsl   r22                   \n"
	"	sbrc  r25, 2                \n"
	"	swap  r22                   \n"
	"	movw  r14, r30              \n" /* Z = c + 2k (height[k] at Z+FZ_HEIGHT) */
	"	movw  r30, r28              \n"
	"	add   r30, r25              \n"
	"	adc   r31, r1               \n"
	"	add   r30, r25              \n"
	"	adc   r31, r1               \n"
	"	mov   r23, r22              \n"
	"	and   r23, r2               \n"
	"	breq  15f                   \n" /* the term's first rule: height w */
	"	ldd   r23, Z+FZ_HEIGHT      \n"
	"	cp    r23, r20              \n"
	"	ldd   r23, Z+FZ_HEIGHT+1    \n"
	"	cpc   r23, r21              \n"
	"	brcc  16f                   \n" /* already at least w */
"15:	std   Z+FZ_HEIGHT, r20      \n"
	"	std   Z+FZ_HEIGHT+1, r21    \n"
"16:	or    r2, r22               \n"
	"	movw  r30, r14              \n"
	"	ret                         \n"
"18:	adiw  r30, 3                \n"
"19:	ret                         \n"

	/* Fuzzify one input: Z = &sys->in[v] (flash), r8:9 = x. Returns the memberships of its
	 * first active term and the next in r2:3 and r4:5, the first's index in r10; as
	 * fuzzify(): clamp x, skip the terms wholly left of x, fuzzy_membership() of the two.
	 * Keeps r12:13 and Y; r6:7 = the term, r11 = terms after it, r14 = n_terms - 1. */
"90:	lpm   r6, Z+                \n" /* terms */
	"	lpm   r7, Z+                \n"
	"	lpm   r14, Z+               \n" /* n_terms */
	"	lpm   r24, Z+               \n" /* x = max(x, min) */
	"	lpm   r25, Z+               \n"
	"	cp    r8, r24               \n"
	"	cpc   r9, r25               \n"
	"	brge  91f                   \n"
	"	movw  r8, r24               \n"
"91:	lpm   r24, Z+               \n" /* x = min(x, max) */
	"	lpm   r25, Z                \n"
	"	cp    r24, r8               \n"
	"	cpc   r25, r9               \n"
	"	brge  92f                   \n"
	"	movw  r8, r24               \n"
"92:	dec   r14                   \n"
	"	mov   r11, r14              \n"
	"	movw  r30, r6               \n" /* Z = &t->d */
	"	adiw  r30, 6                \n"
	"	tst   r11                   \n"
	"	breq  96f                   \n"
"93:	lpm   r24, Z+               \n" /* d */
	"	lpm   r25, Z                \n"
	"	cp    r8, r24               \n"
	"	cpc   r9, r25               \n"
	"	brlt  95f                   \n" /* x < d: t is the first active term */
	"	brne  94f                   \n" /* x > d: t is left of x */
	"	sbiw  r30, 3                \n" /* x = d: active if its falling edge is vertical */
	"	lpm   r22, Z+               \n" /* c */
	"	lpm   r23, Z+               \n"
	"	cp    r22, r24              \n"
	"	cpc   r23, r25              \n"
	"	breq  96f                   \n"
	"	adiw  r30, 1                \n"
"94:	adiw  r30, 15               \n" /* the next term's d */
	"	dec   r11                   \n"
	"	brne  93b                   \n"
	"	rjmp  96f                   \n"
"95:	sbiw  r30, 1                \n"
"96:	sbiw  r30, 6                \n" /* Z = t */
	"	movw  r6, r30               \n"
	"	mov   r10, r14              \n" /* first = n_terms - 1 - terms after it */
	"	sub   r10, r11              \n"
	"	movw  r24, r30              \n"
	"	movw  r22, r8               \n"
	"	call  fuzzy_membership      \n"
	"	movw  r2, r24               \n"
	"	clr   r4                    \n"
	"	clr   r5                    \n"
	"	tst   r11                   \n"
	"	breq  97f                   \n" /* t is the last term */
	"	movw  r24, r6               \n"
	"	adiw  r24, 16               \n"
	"	movw  r22, r8               \n"
	"	call  fuzzy_membership      \n"
	"	movw  r4, r24               \n"
"97:	ret                         \n"

	/* Add the piece (x0 = r14, x1 = r15, x2 = r24, x3 = r25) clipped at h = r22:23 to the
	 * sums; with r13 = 1 it is term k itself, Z = &terms[k].l6, and its constants come
	 * from flash instead. Keeps r14, r15, r22..25, Z and T; uses r13, r16..21. */
"50:	mul   r22, r22              \n" /* h² = (h·h) >> 15 (h <= 2^15: h·h < 2^31) */
	"	mov   r16, r1               \n"
	"	mul   r23, r23              \n"
	"	movw  r18, r0               \n"
	"	mul   r22, r23              \n" /* the cross product, twice */
	"	add   r16, r0               \n"
	"	adc   r18, r1               \n"
	"	adc   r19, r10              \n"
	"	add   r16, r0               \n"
	"	adc   r18, r1               \n"
	"	adc   r19, r10              \n"
	"	lsl   r16                   \n"
	"	rol   r18                   \n"
	"	rol   r19                   \n"
	/* 6·area += h·6(x3 - x0) - h²·3(e0 + e3) */
	"	sbrs  r13, 0                \n"
	"	rjmp  54f                   \n"
	"	FZ_LPMK 0                   \n" /* l6 */
	"	rjmp  55f                   \n"
"54:	FZ_SETX r25                 \n"
	"	FZ_SUBX r14                 \n"
	"	FZ_TIMES3                   \n"
	"	lsl   r16                   \n"
	"	rol   r17                   \n"
"55:	FZ_MAC r2, r3, r4, r5, r16, r17, r22, r23 \n"
	"	sbrs  r13, 0                \n"
	"	rjmp  56f                   \n"
	"	FZ_LPMK 1                   \n" /* -w3 */
	"	rjmp  57f                   \n"
"56:	FZ_SETX r14                 \n" /* -(e0 + e3) = (x0 + x2) - (x1 + x3) */
	"	FZ_ADDX r24                 \n"
	"	FZ_SUBX r15                 \n"
	"	FZ_SUBX r25                 \n"
	"	FZ_TIMES3                   \n"
"57:	FZ_MAC r2, r3, r4, r5, r16, r17, r18, r19 \n"
	/* 6·moment += h·k1 - h²·k2 + h³·k3 */
	"	sbrs  r13, 0                \n"
	"	rjmp  58f                   \n"
	"	FZ_LPMK 0                   \n" /* k1 */
	"	rjmp  59f                   \n"
"58:	mov   r20, r25              \n" /* k1 = 3(x3² - x0²) */
	"	muls  r20, r20              \n"
	"	movw  r16, r0               \n"
	"	mov   r20, r14              \n"
	"	muls  r20, r20              \n"
	"	sub   r16, r0               \n"
	"	sbc   r17, r1               \n"
	"	FZ_TIMES3                   \n"
"59:	FZ_MAC r6, r7, r8, r9, r16, r17, r22, r23 \n"
	"	sbrs  r13, 0                \n"
	"	rjmp  80f                   \n"
	"	FZ_LPMK 1                   \n" /* -k2 */
	"	rjmp  81f                   \n"
"80:	mov   r20, r14              \n" /* k2 = 3(x0·e0 + x3·e3) = k1 + 3(x0·x1 - x2·x3) */
	"	mov   r21, r15              \n"
	"	muls  r20, r21              \n"
	"	add   r16, r0               \n"
	"	adc   r17, r1               \n"
	"	add   r16, r0               \n"
	"	adc   r17, r1               \n"
	"	add   r16, r0               \n"
	"	adc   r17, r1               \n"
	"	mov   r20, r24              \n"
	"	mov   r21, r25              \n"
	"	muls  r20, r21              \n"
	"	sub   r16, r0               \n"
	"	sbc   r17, r1               \n"
	"	sub   r16, r0               \n"
	"	sbc   r17, r1               \n"
	"	sub   r16, r0               \n"
	"	sbc   r17, r1               \n"
	"	com   r17                   \n"
	"	neg   r16                   \n"
	"	sbci  r17, 0xFF             \n"
"81:	FZ_MAC r6, r7, r8, r9, r16, r17, r18, r19 \n"
	"	sbrs  r13, 0                \n"
	"	rjmp  82f                   \n"
	"	FZ_LPMK 0                   \n" /* k3 */
	"	sbiw  r30, 10               \n" /* Z back at the term's constants */
	"	rjmp  83f                   \n"
	/* k3 = e3² - e0², from |e| < 256 (an edge spans at most 180 units): the byte
	 * difference is exact modulo 256, and its sign is the signed comparison's. */
"82:	mov   r20, r25              \n"
	"	sub   r20, r24              \n"
	"	brge  84f                   \n"
	"	neg   r20                   \n"
"84:	mul   r20, r20              \n"
	"	movw  r16, r0               \n"
	"	mov   r20, r15              \n"
	"	sub   r20, r14              \n"
	"	brge  85f                   \n"
	"	neg   r20                   \n"
"85:	mul   r20, r20              \n"
	"	sub   r16, r0               \n"
	"	sbc   r17, r1               \n"
"83:	mov   r0, r16               \n"
	"	or    r0, r17               \n"
	"	breq  53f                   \n" /* edges of equal width: no h³ term */
	"	mul   r18, r22              \n" /* h³ = (h²·h) >> 15; r13 no longer needed */
	"	mov   r13, r1               \n"
	"	mul   r19, r23              \n"
	"	movw  r20, r0               \n"
	"	mul   r18, r23              \n"
	"	add   r13, r0               \n"
	"	adc   r20, r1               \n"
	"	adc   r21, r10              \n"
	"	mul   r19, r22              \n"
	"	add   r13, r0               \n"
	"	adc   r20, r1               \n"
	"	adc   r21, r10              \n"
	"	lsl   r13                   \n"
	"	rol   r20                   \n"
	"	rol   r21                   \n"
	"	FZ_MAC r6, r7, r8, r9, r16, r17, r20, r21 \n"
"53:	ret                         \n"
	".size fuzzy_eval, .-fuzzy_eval \n"
	".purgem FZ_MAC \n .purgem FZ_TIMES3 \n .purgem FZ_SETX \n .purgem FZ_ADDX \n"
	".purgem FZ_SUBX \n .purgem FZ_LPMK \n"
	".popsection \n");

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
static __attribute__((noinline)) int16_t bp(const FLASH void *terms, uint8_t i, uint8_t k, uint8_t out)
{
	if (out)
		return (&((const FLASH fuzzy_out_term_t *)terms)[i].a)[k];
	return (&((const FLASH fuzzy_in_term_t *)terms)[i].a)[k];
}

/* FUZZY_INV_(w), as a function: one copy of the 32-bit division. */
static __attribute__((noinline)) uint32_t inv_of(uint16_t w)
{
	return FUZZY_INV_(w);
}

/* A variable's terms: count, shape, universe, derived constants, order, overlaps; for the
 * output also the engine's left_terms and pair_peak. */
static fuzzy_status_t check_terms(fuzzy_engine_t *e, const FLASH void *terms, uint8_t n,
                                  int16_t lo, int16_t hi, uint8_t out)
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
		if (a < pa || d < pd || (a == pa && d == pd))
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
	for (uint8_t i = 0; i < sizeof *e; i++)
		((uint8_t *)e)[i] = 0; /* e->sys = NULL: unusable until the end */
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
	    o->scale > FUZZY_OUT_SCALE_MAX)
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
		if (l != r && (out[l].a < 0 || out[r].d > 0))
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
