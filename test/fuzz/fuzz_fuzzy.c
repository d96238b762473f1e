/*
 * libFuzzer harness for the fuzzy engine (src/fuzzy), built with ASan and UBSan.
 *
 * Input byte 0 selects the mode:
 *  even: the paper's system at any d, α (int16, anything) and side byte: θ must lie in
 *        ±90°, the flags and fired list must be consistent, symmetry must hold;
 *  odd:  a random table built from the bytes: fuzzy_init() either rejects it or every
 *        evaluation on it stays within the output universe, without undefined behaviour.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "fuzzy.h"

static void require(int cond)
{
	if (!cond)
		abort();
}

static fuzzy_engine_t paper;

static int16_t take16(const uint8_t **p, size_t *n)
{
	int16_t v = 0;
	if (*n >= 2) {
		v = (int16_t)((*p)[0] | ((*p)[1] << 8));
		*p += 2;
		*n -= 2;
	}
	return v;
}

static uint8_t take8(const uint8_t **p, size_t *n)
{
	uint8_t v = 0;
	if (*n >= 1) {
		v = (*p)[0];
		*p += 1;
		*n -= 1;
	}
	return v;
}

static void paper_system(const uint8_t *p, size_t n)
{
	if (!paper.sys)
		require(fuzzy_init(&paper, &fuzzy_obstacle_system) == FUZZY_OK);
	while (n >= 5) {
		int16_t d = take16(&p, &n), a = take16(&p, &n);
		uint8_t side = take8(&p, &n);
		fuzzy_result_t r, m;
		fuzzy_eval(&paper, d, a, side, &r);
		require(r.out >= -9000 && r.out <= 9000);
		require(r.n_fired <= FUZZY_MAX_FIRED);
		require(!(r.flags & FUZZY_FLAG_NONE_FIRED)); /* the paper's table covers everything */
		for (uint8_t i = 0; i < r.n_fired; i++)
			require(r.fired[i].strength > 0 && r.fired[i].strength <= FUZZY_ONE &&
			        r.fired[i].number >= 1 && r.fired[i].number <= 21);
		if (a != INT16_MIN) { /* -α exists: the mirror image must be exact */
			fuzzy_eval(&paper, d, (int16_t)-a, r.side == FUZZY_SIDE_L ? FUZZY_SIDE_R : FUZZY_SIDE_L,
			           &m);
			require(m.out == -r.out);
		}
	}
}

static void random_system(const uint8_t *p, size_t n)
{
	static fuzzy_in_term_t in[2][FUZZY_MAX_TERMS];
	static fuzzy_out_term_t out[FUZZY_MAX_TERMS];
	static fuzzy_rule_t rules[FUZZY_MAX_TERMS * FUZZY_MAX_TERMS];
	fuzzy_system_t sys;
	memset(&sys, 0, sizeof sys);
	uint8_t n_in[2], n_out;
	for (int v = 0; v < 2; v++) {
		n_in[v] = (uint8_t)(1 + take8(&p, &n) % FUZZY_MAX_TERMS);
		int16_t x = (int16_t)(take16(&p, &n) % 1000);
		sys.in[v].min = x;
		for (int i = 0; i < n_in[v]; i++) {
			int16_t a = x, b = (int16_t)(a + take8(&p, &n) % 64),
					c = (int16_t)(b + take8(&p, &n) % 64);
			int16_t d = (int16_t)(c + take8(&p, &n) % 64);
			fuzzy_in_term_t t = FUZZY_IN_TERM(a, b, c, d);
			in[v][i] = t;
			x = (int16_t)(a + take8(&p, &n) % 64);
		}
		sys.in[v].max = (int16_t)(x + 200);
		sys.in[v].terms = in[v];
		sys.in[v].n_terms = n_in[v];
	}
	n_out = (uint8_t)(1 + take8(&p, &n) % FUZZY_MAX_TERMS);
	int8_t x = (int8_t)(-90 + take8(&p, &n) % 40);
	for (int i = 0; i < n_out; i++) {
		int a = x, b = a + take8(&p, &n) % 16, c = b + take8(&p, &n) % 16,
			d = c + take8(&p, &n) % 16;
		if (d > 90)
			d = 90;
		if (c > d)
			c = d;
		if (b > c)
			b = c;
		fuzzy_out_term_t t = FUZZY_OUT_TERM((int8_t)a, (int8_t)b, (int8_t)c, (int8_t)d);
		out[i] = t;
		x = (int8_t)(a + take8(&p, &n) % 24 > 90 ? 90 : a + take8(&p, &n) % 24);
	}
	sys.out.terms = out;
	sys.out.n_terms = n_out;
	sys.out.min = -90;
	sys.out.max = 90;
	sys.out.scale = (uint16_t)(1 + take8(&p, &n) % FUZZY_OUT_SCALE_MAX);
	sys.out.mamdani_only = (uint8_t)(take8(&p, &n) % 3); /* 2: refused */
	for (int i = 0; i < n_in[0] * n_in[1]; i++) {
		uint8_t k = take8(&p, &n);
		rules[i].out[0] = (k & 0x80) ? FUZZY_NO_TERM : (uint8_t)(k % (n_out + 1));
		rules[i].out[1] = (k & 0x80) ? FUZZY_NO_TERM : (uint8_t)((k >> 3) % (n_out + 1));
		rules[i].number = (uint8_t)(i + 1);
	}
	sys.rules = rules;

	fuzzy_engine_t e;
	if (fuzzy_init(&e, &sys) != FUZZY_OK)
		return;
	while (n >= 5) {
		int16_t d = take16(&p, &n), a = take16(&p, &n);
		uint8_t side = take8(&p, &n);
		fuzzy_result_t r;
		fuzzy_eval(&e, d, a, side, &r);
		require(r.out >= sys.out.min * sys.out.scale && r.out <= sys.out.max * sys.out.scale);
		require(r.n_fired <= FUZZY_MAX_FIRED);
	}
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	if (size == 0)
		return 0;
	if (data[0] & 1)
		random_system(data + 1, size - 1);
	else
		paper_system(data + 1, size - 1);
	return 0;
}
