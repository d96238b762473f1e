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

typedef enum {
	S_TOP,
	S_BLOCK,
	S_VAR_IN,
	S_VAR_OUT,
	S_FUZZIFY,
	S_DEFUZZIFY,
	S_RULES,
	S_END
} section_t;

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
		return fzp_fail(p, line, "term '%s' is a singleton: the engine's terms are trapezoids",
		                name);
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

static int method_is(fzp_t *p, const char *s, size_t kw, const char *want, const char *why,
                     int line)
{
	const char *v = setting_value(s, kw);
	if (strcasecmp(v, want))
		return fzp_fail(p, line, "%.*s %s: %s", (int)kw, s, v, why);
	return 0;
}

#define FCL_DECL_MAX 8 /* declarations a file may hold */

/* The reader's state across the lines of one file. */
typedef struct {
	fzp_t *parser;
	fzm_model_t *model;
	decl_t *decl; /* FCL_DECL_MAX entries */
	int n_decl;
	section_t sec;
	fzm_var_t *var; /* the variable of the open FUZZIFY/DEFUZZIFY block */
	int line;
} fcl_reader_t;

/* A refusal at the reader's line. */
#define fcl_fail(reader, ...) fzp_fail((reader)->parser, (reader)->line, __VA_ARGS__)

/* Removes comments from the line in place: (* ... *) across lines (in_comment carries the
 * state to the next line), // to the end. */
static void strip_comments(char *buf, int *in_comment)
{
	char *kept = buf;
	for (char *from = buf; *from;) {
		if (*in_comment) {
			if (from[0] == '*' && from[1] == ')') {
				*in_comment = 0;
				from += 2;
			} else {
				from++;
			}
		} else if (from[0] == '(' && from[1] == '*') {
			*in_comment = 1;
			from += 2;
		} else if (from[0] == '/' && from[1] == '/') {
			break;
		} else {
			*kept++ = *from++;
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
static int read_declaration(fcl_reader_t *reader, const char *stmt)
{
	if (starts(stmt, "END_VAR")) {
		reader->sec = S_BLOCK;
		return 0;
	}
	size_t name_len = strcspn(stmt, " \t:");
	const char *type = skip(stmt + name_len);
	if (*type != ':' || !starts(skip(type + 1), "REAL"))
		return fcl_fail(reader, "expected 'NAME : REAL;'");
	if (reader->n_decl == FCL_DECL_MAX)
		return fcl_fail(
				reader,
				"more than %d variables declared (the engine takes two inputs and two outputs)",
				FCL_DECL_MAX);
	decl_t *decl = &reader->decl[reader->n_decl];
	if (fzp_name(reader->parser, decl->name, stmt, name_len, reader->line))
		return -1;
	decl->output = reader->sec == S_VAR_OUT;
	decl->line = reader->line;
	reader->n_decl++;
	return 0;
}

/* FUZZIFY NAME or DEFUZZIFY NAME: the declared variable's block opens. Variables are added
 * in the declarations' order, whatever the order of the blocks. */
static int open_variable_block(fcl_reader_t *reader, const char *stmt)
{
	int output = starts(stmt, "DEFUZZIFY");
	const char *name = skip(stmt + (output ? 9 : 7));
	int i;
	for (i = 0; i < reader->n_decl && strcmp(reader->decl[i].name, name); i++)
		;
	if (i == reader->n_decl)
		return fcl_fail(reader, "'%s' is not declared in VAR_%s", name,
		                output ? "OUTPUT" : "INPUT");
	if (reader->decl[i].output != output)
		return fcl_fail(reader, "'%s' is declared as an %s", name, output ? "input" : "output");
	int rc = 0;
	for (int j = 0; j < reader->n_decl && rc == 0; j++) {
		int is_output, var_index;
		const decl_t *decl = &reader->decl[j];
		if (decl->output == output &&
		    !fzp_find_var(reader->parser, decl->name, &is_output, &var_index) &&
		    !fzp_add_var(reader->parser, output, decl->name, decl->line))
			rc = -1;
	}
	int is_output, var_index;
	reader->var = rc ? NULL : fzp_find_var(reader->parser, name, &is_output, &var_index);
	reader->sec = output ? S_DEFUZZIFY : S_FUZZIFY;
	return rc;
}

/* A statement of the function block itself: a section opens, or the block ends. */
static int read_block_statement(fcl_reader_t *reader, const char *stmt)
{
	if (starts(stmt, "VAR_INPUT") || starts(stmt, "VAR_OUTPUT"))
		reader->sec = starts(stmt, "VAR_INPUT") ? S_VAR_IN : S_VAR_OUT;
	else if (starts(stmt, "FUZZIFY") || starts(stmt, "DEFUZZIFY"))
		return open_variable_block(reader, stmt);
	else if (starts(stmt, "RULEBLOCK"))
		reader->sec = S_RULES;
	else if (starts(stmt, "END_FUNCTION_BLOCK"))
		reader->sec = S_END;
	else
		return fcl_fail(reader, "unexpected '%s'", stmt);
	return 0;
}

/* "RANGE := (MIN .. MAX)" of the open variable. */
static int read_range(fcl_reader_t *reader, const char *stmt)
{
	const char *at = setting_value(stmt, 5);
	if (*at++ != '(' || fzp_number(&at, &reader->var->min, ".") ||
	    strncmp(at = skip(at), "..", 2) || (at += 2, fzp_number(&at, &reader->var->max, ")")) ||
	    *skip(at) != ')')
		return fcl_fail(reader, "expected 'RANGE := (MIN .. MAX);'");
	return 0;
}

/* "DEFAULT := VALUE" of the output (nan or NC: no value). */
static int read_default(fcl_reader_t *reader, const char *stmt)
{
	const char *at = setting_value(stmt, 7);
	if (!strcasecmp(at, "nan") || !strcasecmp(at, "NC"))
		reader->model->out_default = NAN;
	else if (fzp_number(&at, &reader->model->out_default, "") || *skip(at))
		return fcl_fail(reader, "expected 'DEFAULT := VALUE;'");
	return 0;
}

/* A statement inside FUZZIFY or DEFUZZIFY: terms, the range, the output's methods. */
static int read_variable_statement(fcl_reader_t *reader, const char *stmt)
{
	int output = reader->sec == S_DEFUZZIFY;
	if (starts(stmt, output ? "END_DEFUZZIFY" : "END_FUZZIFY")) {
		reader->sec = S_BLOCK;
		return 0;
	}
	if (starts(stmt, "TERM"))
		return read_term(reader->parser, reader->var, stmt, reader->line);
	if (starts(stmt, "RANGE"))
		return read_range(reader, stmt);
	if (output && starts(stmt, "METHOD"))
		return method_is(reader->parser, stmt, 6, "COG",
		                 "the engine's defuzzifier is the centre of gravity", reader->line);
	if (output && starts(stmt, "ACCU"))
		return method_is(reader->parser, stmt, 4, "MAX", "the engine aggregates by the maximum",
		                 reader->line);
	if (output && starts(stmt, "DEFAULT"))
		return read_default(reader, stmt);
	if (output && starts(stmt, "LOCK"))
		return fcl_fail(reader, "LOCK: the engine keeps no previous output");
	return fcl_fail(reader, "unexpected '%s'", stmt);
}

/* A statement inside RULEBLOCK: a rule or one of the block's methods. */
static int read_rules_statement(fcl_reader_t *reader, const char *stmt)
{
	if (starts(stmt, "END_RULEBLOCK")) {
		reader->sec = S_BLOCK;
		return 0;
	}
	if (starts(stmt, "RULE")) {
		const char *at = strchr(stmt, ':');
		if (!at)
			return fcl_fail(reader, "expected 'RULE N : IF ...;'");
		return fzp_rule_text(reader->parser, skip(at + 1), reader->line);
	}
	if (starts(stmt, "AND"))
		return method_is(reader->parser, stmt, 3, "MIN", "the engine's AND is the minimum",
		                 reader->line);
	if (starts(stmt, "ACT"))
		return method_is(reader->parser, stmt, 3, "MIN", "the engine clips (minimum)",
		                 reader->line);
	if (starts(stmt, "ACCU"))
		return method_is(reader->parser, stmt, 4, "MAX", "the engine aggregates by the maximum",
		                 reader->line);
	if (starts(stmt, "OR"))
		return 0; /* no rule may use OR */
	return fcl_fail(reader, "unexpected '%s'", stmt);
}

/* One statement (comments and the ';' removed), read in the section it belongs to. */
static int read_statement(fcl_reader_t *reader, const char *stmt)
{
	switch (reader->sec) {
	case S_END:
		return fcl_fail(reader, "text after END_FUNCTION_BLOCK");
	case S_TOP:
		if (!starts(stmt, "FUNCTION_BLOCK"))
			return fcl_fail(reader, "expected FUNCTION_BLOCK");
		fzp_system_name(reader->parser, skip(stmt + 14));
		reader->sec = S_BLOCK;
		return 0;
	case S_VAR_IN:
	case S_VAR_OUT:
		return read_declaration(reader, stmt);
	case S_BLOCK:
		return read_block_statement(reader, stmt);
	case S_FUZZIFY:
	case S_DEFUZZIFY:
		return read_variable_statement(reader, stmt);
	case S_RULES:
		return read_rules_statement(reader, stmt);
	}
	return 0;
}

/* Every declared variable got its FUZZIFY or DEFUZZIFY block. */
static int check_declared_have_blocks(const fcl_reader_t *reader)
{
	for (int i = 0; i < reader->n_decl; i++) {
		int is_output, var_index;
		if (!fzp_find_var(reader->parser, reader->decl[i].name, &is_output, &var_index))
			return fzp_fail(reader->parser, reader->decl[i].line, "'%s' has no %s block",
			                reader->decl[i].name, reader->decl[i].output ? "DEFUZZIFY" : "FUZZIFY");
	}
	return 0;
}

int fzm_fcl_read(fzm_model_t *m, const char *text, const char *file, fzm_error_t *err)
{
	fcl_reader_t reader = { .parser = calloc(1, sizeof *reader.parser),
		                    .model = m,
		                    .decl = calloc(FCL_DECL_MAX, sizeof *reader.decl),
		                    .sec = S_TOP };
	if (!reader.parser || !reader.decl) {
		free(reader.parser);
		free(reader.decl);
		return fzm_fail(err, file, 0, "out of memory");
	}
	fzp_begin(reader.parser, m, file, err);
	int rc = 0, in_comment = 0;
	const char *cursor = text;
	char buf[FZP_LINE_MAX];
	while (rc == 0 && fzp_next_line(reader.parser, &cursor, buf, &reader.line, NULL, &rc)) {
		strip_comments(buf, &in_comment);
		trim_statement(buf);
		const char *stmt = skip(buf);
		if (*stmt)
			rc = read_statement(&reader, stmt);
	}
	if (rc == 0 && in_comment)
		rc = fzp_fail(reader.parser, reader.line, "unterminated (* comment");
	if (rc == 0 && reader.sec != S_END)
		rc = fzp_fail(reader.parser, reader.line, "no END_FUNCTION_BLOCK");
	if (rc == 0)
		rc = check_declared_have_blocks(&reader);
	if (rc == 0)
		rc = fzp_finish(reader.parser);
	free(reader.decl);
	free(reader.parser);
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
	fprintf(out, "DEFUZZIFY %s%s\n    RANGE := (%.10g .. %.10g);\n", m->out.name, suffix,
	        m->out.min, m->out.max);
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
		fprintf(out,
		        "// The side rule: %s_L is the output for side sigma = L, %s_R for sigma = R.\n"
		        "// With mass on both sides of 0 the robot defuzzifies only the sigma side.\n",
		        m->out.name, m->out.name);
	fprintf(out,
	        "FUNCTION_BLOCK %s\n\nVAR_INPUT\n    %s : REAL;\n    %s : REAL;\nEND_VAR\n\n"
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
