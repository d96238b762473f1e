/*
 * fuzzy_fcl: IEC 61131-7 Fuzzy Control Language (.fcl), read and written.
 *
 *   FUNCTION_BLOCK name
 *   VAR_INPUT d : REAL; ... END_VAR        VAR_OUTPUT theta : REAL; END_VAR
 *   FUZZIFY d  RANGE := (0 .. 400); TERM NEAR := (0, 1) (20, 1) (60, 0); ... END_FUZZIFY
 *   DEFUZZIFY theta  RANGE := (..); TERM ...; METHOD : COG; ACCU : MAX; DEFAULT := 0;
 *   END_DEFUZZIFY
 *   RULEBLOCK name  AND : MIN; ACT : MIN; ACCU : MAX;
 *     RULE 1 : IF d IS NEAR AND a IS NB THEN theta IS PB; ... END_RULEBLOCK
 *   END_FUNCTION_BLOCK
 * One statement a line; terms as points (the standard) or as fuzzylite writes them
 * ("Triangle 0 20 40"); comments (* ... *) and //. Keywords in any case.
 */
#include <ctype.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "fuzzy_parse.h"

typedef enum { S_TOP, S_BLOCK, S_VAR_IN, S_VAR_OUT, S_FUZZIFY, S_DEFUZZIFY, S_RULES, S_END } section_t;

/* Declared names, kept until FUZZIFY/DEFUZZIFY makes them variables (in declaration
 * order, so that the first input is in[0]). */
typedef struct {
	char name[FZM_NAME_MAX];
	int output, line;
} decl_t;

static const char *skip(const char *s)
{
	return s + strspn(s, " \t");
}

/* s starts with the keyword (any case) followed by a non-name character. */
static int starts(const char *s, const char *kw)
{
	size_t n = strlen(kw);
	return strncasecmp(s, kw, n) == 0 && !(isalnum((unsigned char)s[n]) || s[n] == '_');
}

static int read_points(fzp_t *p, fzm_var_t *v, const char *name, const char *s, int line)
{
	double x[16], y[16];
	int n = 0;
	for (;;) {
		s = skip(s);
		if (!*s)
			break;
		if (n == 16 || *s++ != '(' || fzp_number(&s, &x[n], ",") || *(s = skip(s)) != ',')
			return fzp_fail(p, line, "term '%s': expected points (X, MU)", name);
		s++;
		if (fzp_number(&s, &y[n], ")") || *(s = skip(s)) != ')')
			return fzp_fail(p, line, "term '%s': expected points (X, MU)", name);
		s++;
		n++;
	}
	return fzp_add_points(p, v, name, x, y, n, line);
}

static int read_term(fzp_t *p, fzm_var_t *v, const char *s, int line)
{
	s = skip(s + 4);
	size_t n = strcspn(s, " \t:");
	char name[FZM_NAME_MAX];
	if (fzp_name(p, name, s, n, line))
		return -1;
	s = skip(s + n);
	if (strncmp(s, ":=", 2) != 0)
		return fzp_fail(p, line, "expected 'TERM NAME := ...;'");
	s = skip(s + 2);
	if (*s == '(')
		return read_points(p, v, name, s, line);
	n = strcspn(s, " \t");
	if (isdigit((unsigned char)s[0]) || s[0] == '-' || s[0] == '.')
		return fzp_fail(p, line, "term '%s' is a singleton: the engine's terms are trapezoids", name);
	char shape[FZM_NAME_MAX];
	if (fzp_name(p, shape, s, n, line))
		return -1;
	return fzp_add_shape_text(p, v, name, shape, s + n, line);
}

/* "KEY : VALUE" or "KEY := VALUE": the value (upper case compared by the caller). */
static const char *setting_value(const char *s, size_t kw)
{
	s = skip(s + kw);
	if (*s == ':')
		s++;
	if (*s == '=')
		s++;
	return skip(s);
}

static int method_is(fzp_t *p, const char *s, size_t kw, const char *want, const char *why, int line)
{
	const char *v = setting_value(s, kw);
	if (strcasecmp(v, want))
		return fzp_fail(p, line, "%.*s %s: %s", (int)kw, s, v, why);
	return 0;
}

#define FCL_DECL_MAX 8 /* declarations a file may hold */

/* The reader's state across the lines of one file. */
typedef struct {
	fzp_t *p;
	fzm_model_t *model;
	decl_t *decl; /* FCL_DECL_MAX entries */
	int n_decl;
	section_t sec;
	fzm_var_t *var; /* the variable of the open FUZZIFY/DEFUZZIFY block */
	int line;
} fcl_reader_t;

/* Removes comments from the line in place: (* ... *) across lines (in_comment carries the
 * state to the next line), // to the end. */
static void strip_comments(char *buf, int *in_comment)
{
	char *kept = buf;
	for (char *r = buf; *r;) {
		if (*in_comment) {
			if (r[0] == '*' && r[1] == ')') {
				*in_comment = 0;
				r += 2;
			} else {
				r++;
			}
		} else if (r[0] == '(' && r[1] == '*') {
			*in_comment = 1;
			r += 2;
		} else if (r[0] == '/' && r[1] == '/') {
			break;
		} else {
			*kept++ = *r++;
		}
	}
	*kept = '\0';
}

/* Drops trailing blanks and the statement's ';'. */
static void trim_statement(char *buf)
{
	size_t n = strlen(buf);
	while (n && (isspace((unsigned char)buf[n - 1]) || buf[n - 1] == ';'))
		buf[--n] = '\0';
}

/* "NAME : REAL" inside VAR_INPUT or VAR_OUTPUT, or the END_VAR that closes it. */
static int read_declaration(fcl_reader_t *r, const char *k)
{
	if (starts(k, "END_VAR")) {
		r->sec = S_BLOCK;
		return 0;
	}
	size_t nl = strcspn(k, " \t:");
	const char *type = skip(k + nl);
	if (*type != ':' || !starts(skip(type + 1), "REAL"))
		return fzp_fail(r->p, r->line, "expected 'NAME : REAL;'");
	if (r->n_decl == FCL_DECL_MAX)
		return fzp_fail(r->p, r->line, "more than two inputs and two outputs");
	decl_t *d = &r->decl[r->n_decl];
	if (fzp_name(r->p, d->name, k, nl, r->line))
		return -1;
	d->output = r->sec == S_VAR_OUT;
	d->line = r->line;
	r->n_decl++;
	return 0;
}

/* FUZZIFY NAME or DEFUZZIFY NAME: the declared variable's block opens. Variables are added
 * in the declarations' order, whatever the order of the blocks. */
static int open_variable_block(fcl_reader_t *r, const char *k)
{
	int output = starts(k, "DEFUZZIFY");
	const char *name = skip(k + (output ? 9 : 7));
	int i;
	for (i = 0; i < r->n_decl && strcmp(r->decl[i].name, name); i++)
		;
	if (i == r->n_decl)
		return fzp_fail(r->p, r->line, "'%s' is not declared in VAR_%s", name, output ? "OUTPUT" : "INPUT");
	if (r->decl[i].output != output)
		return fzp_fail(r->p, r->line, "'%s' is declared as an %s", name, output ? "input" : "output");
	int rc = 0;
	for (int j = 0; j < r->n_decl && rc == 0; j++) {
		int o, idx;
		if (r->decl[j].output == output && !fzp_find_var(r->p, r->decl[j].name, &o, &idx) &&
		    !fzp_add_var(r->p, output, r->decl[j].name, r->decl[j].line))
			rc = -1;
	}
	int o, idx;
	r->var = rc ? NULL : fzp_find_var(r->p, name, &o, &idx);
	r->sec = output ? S_DEFUZZIFY : S_FUZZIFY;
	return rc;
}

/* A statement of the function block itself: a section opens, or the block ends. */
static int read_block_statement(fcl_reader_t *r, const char *k)
{
	if (starts(k, "VAR_INPUT") || starts(k, "VAR_OUTPUT"))
		r->sec = starts(k, "VAR_INPUT") ? S_VAR_IN : S_VAR_OUT;
	else if (starts(k, "FUZZIFY") || starts(k, "DEFUZZIFY"))
		return open_variable_block(r, k);
	else if (starts(k, "RULEBLOCK"))
		r->sec = S_RULES;
	else if (starts(k, "END_FUNCTION_BLOCK"))
		r->sec = S_END;
	else
		return fzp_fail(r->p, r->line, "unexpected '%s'", k);
	return 0;
}

/* "RANGE := (MIN .. MAX)" of the open variable. */
static int read_range(fcl_reader_t *r, const char *k)
{
	const char *q = setting_value(k, 5);
	if (*q++ != '(' || fzp_number(&q, &r->var->min, ".") || strncmp(q = skip(q), "..", 2) ||
	    (q += 2, fzp_number(&q, &r->var->max, ")")) || *skip(q) != ')')
		return fzp_fail(r->p, r->line, "expected 'RANGE := (MIN .. MAX);'");
	return 0;
}

/* "DEFAULT := VALUE" of the output (nan or NC: no value). */
static int read_default(fcl_reader_t *r, const char *k)
{
	const char *q = setting_value(k, 7);
	if (!strcasecmp(q, "nan") || !strcasecmp(q, "NC"))
		r->model->out_default = NAN;
	else if (fzp_number(&q, &r->model->out_default, "") || *skip(q))
		return fzp_fail(r->p, r->line, "expected 'DEFAULT := VALUE;'");
	return 0;
}

/* A statement inside FUZZIFY or DEFUZZIFY: terms, the range, the output's methods. */
static int read_variable_statement(fcl_reader_t *r, const char *k)
{
	int output = r->sec == S_DEFUZZIFY;
	if (starts(k, output ? "END_DEFUZZIFY" : "END_FUZZIFY")) {
		r->sec = S_BLOCK;
		return 0;
	}
	if (starts(k, "TERM"))
		return read_term(r->p, r->var, k, r->line);
	if (starts(k, "RANGE"))
		return read_range(r, k);
	if (output && starts(k, "METHOD"))
		return method_is(r->p, k, 6, "COG", "the engine's defuzzifier is the centre of gravity", r->line);
	if (output && starts(k, "ACCU"))
		return method_is(r->p, k, 4, "MAX", "the engine aggregates by the maximum", r->line);
	if (output && starts(k, "DEFAULT"))
		return read_default(r, k);
	if (output && starts(k, "LOCK"))
		return fzp_fail(r->p, r->line, "LOCK: the engine keeps no previous output");
	return fzp_fail(r->p, r->line, "unexpected '%s'", k);
}

/* A statement inside RULEBLOCK: a rule or one of the block's methods. */
static int read_rules_statement(fcl_reader_t *r, const char *k)
{
	if (starts(k, "END_RULEBLOCK")) {
		r->sec = S_BLOCK;
		return 0;
	}
	if (starts(k, "RULE")) {
		const char *q = strchr(k, ':');
		if (!q)
			return fzp_fail(r->p, r->line, "expected 'RULE N : IF ...;'");
		return fzp_rule_text(r->p, skip(q + 1), r->line);
	}
	if (starts(k, "AND"))
		return method_is(r->p, k, 3, "MIN", "the engine's AND is the minimum", r->line);
	if (starts(k, "ACT"))
		return method_is(r->p, k, 3, "MIN", "the engine clips (minimum)", r->line);
	if (starts(k, "ACCU"))
		return method_is(r->p, k, 4, "MAX", "the engine aggregates by the maximum", r->line);
	if (starts(k, "OR"))
		return 0; /* no rule may use OR */
	return fzp_fail(r->p, r->line, "unexpected '%s'", k);
}

/* One statement (comments and the ';' removed), read in the section it belongs to. */
static int read_statement(fcl_reader_t *r, const char *k)
{
	switch (r->sec) {
	case S_END:
		return fzp_fail(r->p, r->line, "text after END_FUNCTION_BLOCK");
	case S_TOP:
		if (!starts(k, "FUNCTION_BLOCK"))
			return fzp_fail(r->p, r->line, "expected FUNCTION_BLOCK");
		fzp_system_name(r->p, skip(k + 14));
		r->sec = S_BLOCK;
		return 0;
	case S_VAR_IN:
	case S_VAR_OUT:
		return read_declaration(r, k);
	case S_BLOCK:
		return read_block_statement(r, k);
	case S_FUZZIFY:
	case S_DEFUZZIFY:
		return read_variable_statement(r, k);
	case S_RULES:
		return read_rules_statement(r, k);
	}
	return 0;
}

/* Every declared variable got its FUZZIFY or DEFUZZIFY block. */
static int check_declared_have_blocks(const fcl_reader_t *r)
{
	for (int i = 0; i < r->n_decl; i++) {
		int o, idx;
		if (!fzp_find_var(r->p, r->decl[i].name, &o, &idx))
			return fzp_fail(r->p, r->decl[i].line, "'%s' has no %s block", r->decl[i].name,
			                r->decl[i].output ? "DEFUZZIFY" : "FUZZIFY");
	}
	return 0;
}

int fzm_fcl_read(fzm_model_t *m, const char *text, const char *file, fzm_error_t *err)
{
	fcl_reader_t r = { .p = calloc(1, sizeof *r.p), .model = m, .decl = calloc(FCL_DECL_MAX, sizeof *r.decl),
	                   .sec = S_TOP };
	if (!r.p || !r.decl) {
		free(r.p);
		free(r.decl);
		return fzm_fail(err, file, 0, "out of memory");
	}
	fzp_begin(r.p, m, file, err);
	int rc = 0, in_comment = 0;
	const char *s = text;
	char buf[FZP_LINE_MAX];
	while (rc == 0 && fzp_next_line(r.p, &s, buf, &r.line, NULL, &rc)) {
		strip_comments(buf, &in_comment);
		trim_statement(buf);
		const char *k = skip(buf);
		if (*k)
			rc = read_statement(&r, k);
	}
	if (rc == 0 && in_comment)
		rc = fzp_fail(r.p, r.line, "unterminated (* comment");
	if (rc == 0 && r.sec != S_END)
		rc = fzp_fail(r.p, r.line, "no END_FUNCTION_BLOCK");
	if (rc == 0)
		rc = check_declared_have_blocks(&r);
	if (rc == 0)
		rc = fzp_finish(r.p);
	free(r.decl);
	free(r.p);
	return rc;
}

static void write_points(const fzm_var_t *v, FILE *out)
{
	for (int i = 0; i < v->n_terms; i++) {
		const fzm_term_t *t = &v->terms[i];
		fprintf(out, "    TERM %s :=", t->name);
		if (t->a == t->b && t->a == v->min)
			fprintf(out, " (%.10g, 1)", t->a);
		else
			fprintf(out, " (%.10g, 0) (%.10g, 1)", t->a, t->b);
		if (t->c == t->d && t->d == v->max)
			fprintf(out, " (%.10g, 1);\n", t->d);
		else if (t->c == t->b && !(t->a == t->b && t->a == v->min))
			fprintf(out, " (%.10g, 0);\n", t->d);
		else
			fprintf(out, " (%.10g, 1) (%.10g, 0);\n", t->c, t->d);
	}
}

static void write_defuzzify(const fzm_model_t *m, const char *suffix, FILE *out)
{
	fprintf(out, "DEFUZZIFY %s%s\n    RANGE := (%.10g .. %.10g);\n", m->out.name, suffix, m->out.min,
	        m->out.max);
	write_points(&m->out, out);
	fprintf(out, "    METHOD : COG;\n    ACCU : MAX;\n");
	if (isnan(m->out_default))
		fprintf(out, "    DEFAULT := nan;\n"); /* as fuzzylite writes "no value" */
	else
		fprintf(out, "    DEFAULT := %.10g;\n", m->out_default);
	fprintf(out, "END_DEFUZZIFY\n\n");
}

int fzm_fcl_write(const fzm_model_t *m, FILE *out)
{
	fprintf(out, "// %s, written by fuzzy_tool export.\n", m->name);
	if (m->side_rule)
		fprintf(out, "// The side rule: %s_L is the output for side sigma = L, %s_R for sigma = R.\n"
		             "// With mass on both sides of 0 the robot defuzzifies only the sigma side.\n",
		        m->out.name, m->out.name);
	fprintf(out, "FUNCTION_BLOCK %s\n\nVAR_INPUT\n    %s : REAL;\n    %s : REAL;\nEND_VAR\n\n"
	             "VAR_OUTPUT\n",
	        m->name, m->in[0].name, m->in[1].name);
	if (m->side_rule)
		fprintf(out, "    %s_L : REAL;\n    %s_R : REAL;\n", m->out.name, m->out.name);
	else
		fprintf(out, "    %s : REAL;\n", m->out.name);
	fprintf(out, "END_VAR\n\n");
	for (int i = 0; i < 2; i++) {
		fprintf(out, "FUZZIFY %s\n    RANGE := (%.10g .. %.10g);\n", m->in[i].name, m->in[i].min,
		        m->in[i].max);
		write_points(&m->in[i], out);
		fprintf(out, "END_FUZZIFY\n\n");
	}
	write_defuzzify(m, m->side_rule ? "_L" : "", out);
	if (m->side_rule)
		write_defuzzify(m, "_R", out);
	fprintf(out, "RULEBLOCK rules\n    AND : MIN;\n    ACT : MIN;\n");
	int rows[FUZZY_MAX_TERMS * FUZZY_MAX_TERMS], cols[FUZZY_MAX_TERMS * FUZZY_MAX_TERMS];
	int n = fzm_rule_order(m, rows, cols);
	for (int r = 0; r < n; r++) {
		const fzm_cell_t *c = &m->cell[rows[r]][cols[r]];
		/* Keywords are case-insensitive; fuzzylite's reader wants them in lower case. */
		fprintf(out, "    RULE %d : if %s is %s and %s is %s then ", c->number, m->in[0].name,
		        m->in[0].terms[rows[r]].name, m->in[1].name, m->in[1].terms[cols[r]].name);
		if (m->side_rule)
			fprintf(out, "%s_L is %s and %s_R is %s;\n", m->out.name, m->out.terms[c->term[0]].name,
			        m->out.name, m->out.terms[c->term[1]].name);
		else
			fprintf(out, "%s is %s;\n", m->out.name, m->out.terms[c->term[0]].name);
	}
	fprintf(out, "END_RULEBLOCK\n\nEND_FUNCTION_BLOCK\n");
	return ferror(out) ? -1 : 0;
}
