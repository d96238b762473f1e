/*
 * libFuzzer harness for the fuzzy designer's file readers (tools/lib: FLL, FIS, FCL), built
 * with ASan and UBSan. Byte 0 picks the format, the rest is the file's text. Whatever the
 * text, a reader either refuses it with a message or gives a model whose tables, when the
 * engine takes them, pass fuzzy_init(), evaluate within the output's range, and come back
 * identical through each format (export then import).
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fuzzy_model.h"

static void require(int cond)
{
	if (!cond)
		abort();
}

static int same(const fuzzy_system_t *a, const fuzzy_system_t *b)
{
	for (int v = 0; v < 2; v++)
		if (a->in[v].n_terms != b->in[v].n_terms || a->in[v].min != b->in[v].min ||
		    a->in[v].max != b->in[v].max ||
		    memcmp(a->in[v].terms, b->in[v].terms, a->in[v].n_terms * sizeof *a->in[v].terms))
			return 0;
	return a->out.n_terms == b->out.n_terms && a->out.min == b->out.min &&
	       a->out.max == b->out.max && a->out.scale == b->out.scale &&
	       a->out.mamdani_only == b->out.mamdani_only &&
	       !memcmp(a->out.terms, b->out.terms, a->out.n_terms * sizeof *a->out.terms) &&
	       !memcmp(a->rules, b->rules,
	               (size_t)a->in[0].n_terms * a->in[1].n_terms * sizeof *a->rules);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	static fzm_model_t m, back;
	static fzm_tables_t t, t2;
	if (size == 0 || size > 65536)
		return 0;
	char *text = malloc(size);
	require(text != NULL);
	memcpy(text, data + 1, size - 1);
	text[size - 1] = '\0';
	fzm_error_t err;
	fzm_units_t u, u2;
	fzm_format_t fmt = (fzm_format_t)(data[0] % 3);
	if (fzm_read(&m, fmt, text, "fuzz", &err) != 0) {
		require(err.msg[0] != '\0');
		free(text);
		return 0;
	}
	free(text);
	if (fzm_choose_units(&m, NULL, &u, &err) || fzm_to_tables(&m, &u, &t, &err))
		return 0;
	fuzzy_engine_t e;
	require(fuzzy_init(&e, &t.sys) == FUZZY_OK);
	for (int i = 0; i <= 4; i++) {
		fuzzy_result_t r;
		double x0 = m.in[0].min + (m.in[0].max - m.in[0].min) * i / 4;
		double x1 = m.in[1].max - (m.in[1].max - m.in[1].min) * i / 4;
		double y = fzm_eval(&t, &m, x0, x1, i & 1, &r);
		require(isnan(y) || (r.flags & FUZZY_FLAG_NONE_FIRED) ||
		        (y >= m.out.min - 1e-6 * (m.out.max - m.out.min) &&
		         y <= m.out.max + 1e-6 * (m.out.max - m.out.min)));
	}
	for (int f = 0; f < 3; f++) {
		char *out = NULL;
		size_t len = 0;
		FILE *s = open_memstream(&out, &len);
		require(s && fzm_write(&m, (fzm_format_t)f, s) == 0);
		fclose(s);
		require(fzm_read(&back, (fzm_format_t)f, out, "again", &err) == 0);
		free(out);
		require(fzm_choose_units(&back, NULL, &u2, &err) == 0 &&
		        fzm_to_tables(&back, &u2, &t2, &err) == 0);
		require(same(&t.sys, &t2.sys));
	}
	return 0;
}
