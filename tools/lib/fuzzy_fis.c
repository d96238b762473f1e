/*
 * fuzzy_fis: MATLAB's Fuzzy Logic Designer files (.fis), read and written.
 *
 *   [System]   Name='..' Type='mamdani' NumInputs=2 NumOutputs=1 NumRules=.. AndMethod='min'
 *              OrMethod='max' ImpMethod='min' AggMethod='max' DefuzzMethod='centroid'
 *   [Input1]   Name='..' Range=[MIN MAX] NumMFs=N MF1='NAME':'trimf',[A B C] ...
 *   [Output1]  the same
 *   [Rules]    "I1 I2, O1 (WEIGHT) : CONNECTIVE" by term numbers (1 = AND)
 * '%' starts a comment.
 */
#include <ctype.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "fuzzy_parse.h"

typedef enum { SEC_NONE, SEC_SYSTEM, SEC_INPUT, SEC_OUTPUT, SEC_RULES } section_t;

/* The text between quotes of val into dst. 0 or -1. */
static int quoted(fzp_t *p, const char *val, char *dst, size_t cap, int line)
{
	if (val[0] != '\'')
		return fzp_fail(p, line, "expected a quoted value");
	const char *end = strchr(val + 1, '\'');
	if (!end)
		return fzp_fail(p, line, "unterminated quote");
	size_t n = (size_t)(end - val - 1);
	if (n >= cap)
		return fzp_fail(p, line, "value longer than %zu characters", cap - 1);
	memcpy(dst, val + 1, n);
	dst[n] = '\0';
	return 0;
}

static int system_key(fzp_t *p, const char *key, const char *val, int line)
{
	char q[FZM_NAME_MAX];
	static const struct {
		const char *key, *want, *why;
	} methods[] = {
		{ "Type", "mamdani", "the engine is Mamdani" },
		{ "AndMethod", "min", "the engine's AND is the minimum" },
		{ "ImpMethod", "min", "the engine clips (minimum)" },
		{ "AggMethod", "max", "the engine aggregates by the maximum" },
		{ "DefuzzMethod", "centroid", "the engine's defuzzifier is the centroid" },
	};
	for (size_t i = 0; i < sizeof methods / sizeof methods[0]; i++)
		if (!strcasecmp(key, methods[i].key)) {
			if (quoted(p, val, q, sizeof q, line))
				return -1;
			return strcasecmp(q, methods[i].want)
			               ? fzp_fail(p, line, "%s '%s': %s", key, q, methods[i].why)
			               : 0;
		}
	if (!strcasecmp(key, "Name")) {
		char name[FZM_NAME_MAX * 2];
		if (quoted(p, val, name, sizeof name, line))
			return -1;
		fzp_system_name(p, name);
		return 0;
	}
	if (!strcasecmp(key, "OrMethod") || !strcasecmp(key, "Version") ||
	    !strcasecmp(key, "NumInputs") || !strcasecmp(key, "NumOutputs") ||
	    !strcasecmp(key, "NumRules"))
		return 0; /* the sections and rules themselves are counted */
	return fzp_fail(p, line, "unknown [System] key '%s'", key);
}

static int var_key(fzp_t *p, fzm_var_t *v, int output, const char *key, const char *val, int line)
{
	if (!strcasecmp(key, "Name")) {
		char name[FZM_NAME_MAX];
		if (quoted(p, val, name, sizeof name, line) || fzp_name(p, name, name, strlen(name), line))
			return -1;
		int o, i;
		if (fzp_find_var(p, name, &o, &i))
			return fzp_fail(p, line, "a second variable named '%s'", name);
		snprintf(v->name, sizeof v->name, "%s", name);
		return 0;
	}
	if (!strcasecmp(key, "Range")) {
		const char *s = val;
		if (*s++ != '[' || fzp_number(&s, &v->min, "]") || fzp_number(&s, &v->max, "]"))
			return fzp_fail(p, line, "expected Range=[MIN MAX]");
		s += strspn(s, " \t");
		if (*s != ']')
			return fzp_fail(p, line, "expected Range=[MIN MAX]");
		return 0;
	}
	if (!strcasecmp(key, "NumMFs"))
		return 0;
	if (!strncasecmp(key, "MF", 2) && isdigit((unsigned char)key[2])) {
		char name[FZM_NAME_MAX], shape[FZM_NAME_MAX];
		if (quoted(p, val, name, sizeof name, line) || fzp_name(p, name, name, strlen(name), line))
			return -1;
		const char *s = strchr(val + 1, '\'') + 1;
		if (*s++ != ':' || quoted(p, s, shape, sizeof shape, line))
			return fzp_fail(p, line, "expected MFk='NAME':'SHAPE',[PARAMS]");
		s = strchr(s + 1, '\'') + 1;
		if (*s++ != ',' || *s++ != '[')
			return fzp_fail(p, line, "expected MFk='NAME':'SHAPE',[PARAMS]");
		double q[8];
		int n = 0;
		for (;;) {
			s += strspn(s, " \t");
			if (*s == ']')
				break;
			if (n == 8 || fzp_number(&s, &q[n], "]"))
				return fzp_fail(p, line, "term '%s': expected numbers in [ ]", name);
			n++;
		}
		if (!strcasecmp(shape, "rampmf"))
			snprintf(shape, sizeof shape, "Ramp");
		else if (!strcasecmp(shape, "rectmf"))
			snprintf(shape, sizeof shape, "Rectangle");
		return fzp_add_shape(p, v, name, shape, q, n, line);
	}
	return fzp_fail(p, line, "unknown [%s] key '%s'", output ? "Output" : "Input", key);
}

/* "1 3, 2 (1) : 1": term numbers of the inputs, then of the outputs, weight, connective. */
static int rule_line(fzp_t *p, const char *s, int line)
{
	double v[4];
	int n_in = 0, n_out = 0;
	for (;;) {
		s += strspn(s, " \t");
		if (*s == ',' || *s == '(' || !*s)
			break;
		if (n_in == 4 || fzp_number(&s, &v[n_in], ",("))
			return fzp_fail(p, line, "expected \"IN1 IN2, OUT (WEIGHT) : 1\"");
		n_in++;
	}
	if (*s == ',')
		s++;
	double w[2];
	for (;;) {
		s += strspn(s, " \t");
		if (*s == '(' || !*s)
			break;
		if (n_out == 2 || fzp_number(&s, &w[n_out], "("))
			return fzp_fail(p, line, "expected \"IN1 IN2, OUT (WEIGHT) : 1\"");
		n_out++;
	}
	double weight = 1, conn = 1;
	if (*s == '(') {
		s++;
		if (fzp_number(&s, &weight, ")"))
			return fzp_fail(p, line, "expected a weight in ( )");
		s += strspn(s, " \t");
		if (*s++ != ')')
			return fzp_fail(p, line, "expected ')'");
	}
	s += strspn(s, " \t");
	if (*s == ':') {
		s++;
		if (fzp_number(&s, &conn, ""))
			return fzp_fail(p, line, "expected the connective (1 = and, 2 = or)");
	}
	s += strspn(s, " \t");
	if (*s)
		return fzp_fail(p, line, "extra text after the rule");
	if (n_in != p->n_in || n_out != p->n_out)
		return fzp_fail(p, line,
		                "a rule with %d input and %d output numbers, for %d inputs and "
		                "%d outputs",
		                n_in, n_out, p->n_in, p->n_out);
	if (conn != 1)
		return fzp_fail(p, line, "connective %g: the engine's rules join their inputs with 'and'",
		                conn);
	int in_term[2] = { -1, -1 }, out_term[2] = { -1, -1 };
	for (int i = 0; i < n_in + n_out; i++) {
		double x = i < n_in ? v[i] : w[i - n_in];
		const fzm_var_t *var = i < n_in ? &p->m->in[i] : &p->out[i - n_in];
		if (x < 0)
			return fzp_fail(p, line, "a negated term ('not'): the engine has no 'not'");
		if (x != floor(x) || x > var->n_terms)
			return fzp_fail(p, line, "term number %g: '%s' has terms 1..%d", x, var->name,
			                var->n_terms);
		int *slot = i < n_in ? &in_term[i] : &out_term[i - n_in];
		*slot = (int)x - 1; /* 0 (none) becomes -1 */
	}
	return fzp_add_rule(p, in_term, out_term, weight, line);
}

int fzm_fis_read(fzm_model_t *m, const char *text, const char *file, fzm_error_t *err)
{
	fzp_t *p = calloc(1, sizeof *p);
	if (!p)
		return fzm_fail(err, file, 0, "out of memory");
	fzp_begin(p, m, file, err);
	section_t sec = SEC_NONE;
	fzm_var_t *v = NULL;
	int line = 0, rc = 0, seen_system = 0;
	const char *s = text;
	char buf[FZP_LINE_MAX], *k;
	while (rc == 0 && (k = fzp_next_line(p, &s, buf, &line, "%", &rc))) {
		if (!*k)
			continue;
		if (*k == '[') {
			if (!strcasecmp(k, "[System]")) {
				sec = SEC_SYSTEM;
				seen_system = 1;
			} else if (!strncasecmp(k, "[Input", 6) || !strncasecmp(k, "[Output", 7)) {
				int output = k[1] == 'O' || k[1] == 'o';
				v = fzp_add_var(p, output, "", line); /* named by its Name= */
				rc = v ? 0 : -1;
				sec = output ? SEC_OUTPUT : SEC_INPUT;
			} else if (!strcasecmp(k, "[Rules]")) {
				sec = SEC_RULES;
			} else {
				rc = fzp_fail(p, line, "unknown section %s", k);
			}
			continue;
		}
		if (sec == SEC_RULES) {
			rc = rule_line(p, k, line);
			continue;
		}
		char *eq = strchr(k, '=');
		if (!eq || sec == SEC_NONE) {
			rc = fzp_fail(p, line, sec == SEC_NONE ? "text before [System]" : "expected KEY=VALUE");
			break;
		}
		*eq = '\0';
		for (char *e = eq; e > k && isspace((unsigned char)e[-1]); e--)
			e[-1] = '\0';
		char *val = eq + 1;
		val += strspn(val, " \t");
		rc = sec == SEC_SYSTEM ? system_key(p, k, val, line)
		                       : var_key(p, v, sec == SEC_OUTPUT, k, val, line);
	}
	if (rc == 0 && !seen_system)
		rc = fzp_fail(p, 0, "no [System] section");
	if (rc == 0)
		rc = fzp_finish(p);
	free(p);
	return rc;
}

static void write_var(const fzm_var_t *v, const char *section, const char *suffix, FILE *out)
{
	fprintf(out, "\n[%s]\nName='%s%s'\nRange=[%.10g %.10g]\nNumMFs=%d\n", section, v->name, suffix,
	        v->min, v->max, v->n_terms);
	for (int i = 0; i < v->n_terms; i++) {
		const fzm_term_t *t = &v->terms[i];
		if (t->b == t->c)
			fprintf(out, "MF%d='%s':'trimf',[%.10g %.10g %.10g]\n", i + 1, t->name, t->a, t->b,
			        t->d);
		else
			fprintf(out, "MF%d='%s':'trapmf',[%.10g %.10g %.10g %.10g]\n", i + 1, t->name, t->a,
			        t->b, t->c, t->d);
	}
}

int fzm_fis_write(const fzm_model_t *m, FILE *out)
{
	fprintf(out, "%% %s, written by fuzzy_tool export.\n", m->name);
	if (m->side_rule)
		fprintf(out,
		        "%% The side rule: output 1 (%s_L) is for side sigma = L, output 2 (%s_R) for\n"
		        "%% sigma = R. With mass on both sides of 0 the robot defuzzifies only the sigma side.\n",
		        m->out.name, m->out.name);
	fprintf(out,
	        "[System]\nName='%s'\nType='mamdani'\nVersion=2.0\nNumInputs=2\nNumOutputs=%d\n"
	        "NumRules=%d\nAndMethod='min'\nOrMethod='max'\nImpMethod='min'\nAggMethod='max'\n"
	        "DefuzzMethod='centroid'\n",
	        m->name, m->side_rule ? 2 : 1, m->n_rules);
	write_var(&m->in[0], "Input1", "", out);
	write_var(&m->in[1], "Input2", "", out);
	write_var(&m->out, "Output1", m->side_rule ? "_L" : "", out);
	if (m->side_rule)
		write_var(&m->out, "Output2", "_R", out);
	fprintf(out, "\n[Rules]\n");
	int rows[FUZZY_MAX_TERMS * FUZZY_MAX_TERMS], cols[FUZZY_MAX_TERMS * FUZZY_MAX_TERMS];
	int n = fzm_rule_order(m, rows, cols);
	for (int r = 0; r < n; r++) {
		const fzm_cell_t *c = &m->cell[rows[r]][cols[r]];
		fprintf(out, "%d %d, %d", rows[r] + 1, cols[r] + 1, c->term[0] + 1);
		if (m->side_rule)
			fprintf(out, " %d", c->term[1] + 1);
		fprintf(out, " (1) : 1\n");
	}
	return ferror(out) ? -1 : 0;
}
