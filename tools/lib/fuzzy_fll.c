/*
 * fuzzy_fll: fuzzylite's FLL (QtFuzzyLite's files), read and written.
 *
 *   Engine: NAME
 *   InputVariable: NAME            (then, indented: enabled, range, lock-range, term)
 *   OutputVariable: NAME           (enabled, range, lock-range, aggregation, defuzzifier,
 *                                   default, lock-previous, term)
 *   RuleBlock: NAME                (enabled, conjunction, disjunction, implication,
 *                                   activation, rule)
 * One "key: value" a line, '#' starts a comment.
 */
#include <ctype.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "fuzzy_parse.h"

int fzm_fll_resolution = 1000;

typedef enum { IN_NONE, IN_ENGINE, IN_INPUT, IN_OUTPUT, IN_RULES } section_t;

/* Value of a setting, compared without case. */
static int value_is(const char *v, const char *want)
{
	return strcasecmp(v, want) == 0;
}

static int read_term(fzp_t *p, fzm_var_t *v, const char *val, int line)
{
	char name[FZM_NAME_MAX], shape[FZM_NAME_MAX];
	const char *s = val;
	size_t n = strcspn(s, " \t");
	if (fzp_name(p, name, s, n, line))
		return -1;
	s += n;
	s += strspn(s, " \t");
	n = strcspn(s, " \t");
	if (fzp_name(p, shape, s, n, line))
		return -1;
	s += n;
	if (!strcasecmp(shape, "Discrete")) {
		double x[16], y[16];
		int k = 0;
		for (;;) {
			s += strspn(s, " \t");
			if (!*s)
				break;
			if (k == 16 || fzp_number(&s, &x[k], "") || fzp_number(&s, &y[k], ""))
				return fzp_fail(p, line, "term '%s': expected pairs of numbers (at most 16)", name);
			k++;
		}
		return fzp_add_points(p, v, name, x, y, k, line);
	}
	return fzp_add_shape_text(p, v, name, shape, s, line);
}

static int read_range(fzp_t *p, fzm_var_t *v, const char *val, int line)
{
	const char *s = val;
	if (fzp_number(&s, &v->min, "") || fzp_number(&s, &v->max, ""))
		return fzp_fail(p, line, "expected 'range: MIN MAX'");
	s += strspn(s, " \t");
	if (*s)
		return fzp_fail(p, line, "extra text after the range");
	return 0;
}

/* One "key: value" of the section at hand. */
static int setting(fzp_t *p, section_t sec, fzm_var_t *v, const char *key, const char *val,
                   int line)
{
	if (!strcasecmp(key, "description"))
		return 0;
	if (sec == IN_ENGINE)
		return fzp_fail(p, line, "unknown Engine setting '%s'", key);
	if (!strcasecmp(key, "enabled")) {
		if (!value_is(val, "true"))
			return fzp_fail(p, line, "a disabled %s: the engine has no off switch",
			                sec == IN_RULES ? "rule block" : "variable");
		return 0;
	}
	if (sec == IN_RULES) {
		if (!strcasecmp(key, "conjunction"))
			return value_is(val, "Minimum")
			               ? 0
			               : fzp_fail(p, line, "conjunction %s: the engine's AND is the minimum",
			                          val);
		if (!strcasecmp(key, "disjunction"))
			return 0; /* no rule may use 'or' */
		if (!strcasecmp(key, "implication"))
			return value_is(val, "Minimum")
			               ? 0
			               : fzp_fail(p, line, "implication %s: the engine clips (minimum)", val);
		if (!strcasecmp(key, "activation"))
			return value_is(val, "General")
			               ? 0
			               : fzp_fail(p, line,
			                          "activation %s: the engine fires every rule (General)", val);
		if (!strcasecmp(key, "rule"))
			return fzp_rule_text(p, val, line);
		return fzp_fail(p, line, "unknown RuleBlock setting '%s'", key);
	}
	if (!strcasecmp(key, "range"))
		return read_range(p, v, val, line);
	if (!strcasecmp(key, "lock-range"))
		return 0; /* the engine clamps inputs; a centroid lies within the range anyway */
	if (!strcasecmp(key, "term"))
		return read_term(p, v, val, line);
	if (sec == IN_OUTPUT) {
		if (!strcasecmp(key, "aggregation"))
			return value_is(val, "Maximum")
			               ? 0
			               : fzp_fail(p, line,
			                          "aggregation %s: the engine aggregates by the maximum", val);
		if (!strcasecmp(key, "accumulation")) /* fuzzylite 5's name */
			return value_is(val, "Maximum")
			               ? 0
			               : fzp_fail(p, line,
			                          "accumulation %s: the engine aggregates by the maximum", val);
		if (!strcasecmp(key, "defuzzifier")) {
			size_t n = strcspn(val, " \t");
			return fzp_is(val, n, "Centroid")
			               ? 0
			               : fzp_fail(p, line, "defuzzifier %.*s: the engine's is the centroid",
			                          (int)n, val);
		}
		if (!strcasecmp(key, "default")) {
			const char *s = val;
			if (value_is(val, "nan"))
				p->m->out_default = NAN;
			else if (fzp_number(&s, &p->m->out_default, ""))
				return fzp_fail(p, line, "expected a number or nan");
			return 0;
		}
		if (!strcasecmp(key, "lock-previous") || !strcasecmp(key, "lock-valid"))
			return value_is(val, "false")
			               ? 0
			               : fzp_fail(p, line, "%s: the engine keeps no previous output", key);
	}
	return fzp_fail(p, line, "unknown %s setting '%s'",
	                sec == IN_OUTPUT ? "OutputVariable" : "InputVariable", key);
}

int fzm_fll_read(fzm_model_t *m, const char *text, const char *file, fzm_error_t *err)
{
	fzp_t *p = calloc(1, sizeof *p);
	if (!p)
		return fzm_fail(err, file, 0, "out of memory");
	fzp_begin(p, m, file, err);
	section_t sec = IN_NONE;
	fzm_var_t *v = NULL;
	int line = 0, rc = 0;
	const char *s = text;
	char buf[FZP_LINE_MAX], *k;
	while (rc == 0 && (k = fzp_next_line(p, &s, buf, &line, "#", &rc))) {
		if (!*k)
			continue;
		char *colon = strchr(k, ':');
		if (!colon) {
			rc = fzp_fail(p, line, "expected 'key: value'");
			break;
		}
		*colon = '\0';
		char *val = colon + 1;
		val += strspn(val, " \t");
		for (char *e = colon; e > k && isspace((unsigned char)e[-1]); e--)
			e[-1] = '\0';
		if (!strcasecmp(k, "Engine")) {
			if (sec != IN_NONE)
				rc = fzp_fail(p, line, "a second Engine: one controller a file");
			else
				fzp_system_name(p, val);
			sec = IN_ENGINE;
		} else if (!strcasecmp(k, "InputVariable") || !strcasecmp(k, "OutputVariable")) {
			int output = k[0] == 'O' || k[0] == 'o';
			char name[FZM_NAME_MAX];
			if (fzp_name(p, name, val, strlen(val), line)) {
				rc = -1;
				break;
			}
			v = fzp_add_var(p, output, name, line);
			rc = v ? 0 : -1;
			sec = output ? IN_OUTPUT : IN_INPUT;
		} else if (!strcasecmp(k, "RuleBlock")) {
			if (sec == IN_RULES)
				rc = fzp_fail(p, line, "a second RuleBlock: the engine has one rule matrix");
			sec = IN_RULES;
		} else if (sec == IN_NONE) {
			rc = fzp_fail(p, line, "'%s' before 'Engine:'", k);
		} else {
			rc = setting(p, sec, v, k, val, line);
		}
	}
	if (rc == 0)
		rc = fzp_finish(p);
	free(p);
	return rc;
}

static void write_terms(const fzm_var_t *v, FILE *out)
{
	for (int i = 0; i < v->n_terms; i++) {
		const fzm_term_t *t = &v->terms[i];
		if (t->b == t->c)
			fprintf(out, "  term: %s Triangle %.10g %.10g %.10g\n", t->name, t->a, t->b, t->d);
		else
			fprintf(out, "  term: %s Trapezoid %.10g %.10g %.10g %.10g\n", t->name, t->a, t->b,
			        t->c, t->d);
	}
}

static void write_output(const fzm_model_t *m, const char *suffix, FILE *out)
{
	fprintf(out,
	        "OutputVariable: %s%s\n  enabled: true\n  range: %.10g %.10g\n  lock-range: false\n",
	        m->out.name, suffix, m->out.min, m->out.max);
	fprintf(out, "  aggregation: Maximum\n  defuzzifier: Centroid %d\n", fzm_fll_resolution);
	if (isnan(m->out_default))
		fprintf(out, "  default: nan\n");
	else
		fprintf(out, "  default: %.10g\n", m->out_default);
	fprintf(out, "  lock-previous: false\n");
	write_terms(&m->out, out);
}

int fzm_rule_order(const fzm_model_t *m, int rows[], int cols[])
{
	int n = 0;
	for (int num = 1; num <= 255 && n < m->n_rules; num++)
		for (int i = 0; i < m->in[0].n_terms; i++)
			for (int j = 0; j < m->in[1].n_terms; j++)
				if (m->cell[i][j].used && m->cell[i][j].number == num) {
					rows[n] = i;
					cols[n] = j;
					n++;
				}
	return n;
}

int fzm_fll_write(const fzm_model_t *m, FILE *out)
{
	fprintf(out, "# %s, written by fuzzy_tool export.\n", m->name);
	if (m->side_rule)
		fprintf(out,
		        "# The side rule: %s_L is the output for side sigma = L (pass with %s > 0),\n"
		        "# %s_R for sigma = R; they differ only where a rule offers both sides. When the\n"
		        "# aggregated set has mass on both sides of 0, the robot's engine defuzzifies only\n"
		        "# the sigma side; elsewhere either output is the plain Mamdani result.\n",
		        m->out.name, m->out.name, m->out.name);
	fprintf(out, "Engine: %s\n", m->name);
	for (int v = 0; v < 2; v++) {
		fprintf(out,
		        "InputVariable: %s\n  enabled: true\n  range: %.10g %.10g\n  lock-range: false\n",
		        m->in[v].name, m->in[v].min, m->in[v].max);
		write_terms(&m->in[v], out);
	}
	write_output(m, m->side_rule ? "_L" : "", out);
	if (m->side_rule)
		write_output(m, "_R", out);
	fprintf(out,
	        "RuleBlock: rules\n  enabled: true\n  conjunction: Minimum\n  disjunction: Maximum\n"
	        "  implication: Minimum\n  activation: General\n");
	int rows[FUZZY_MAX_TERMS * FUZZY_MAX_TERMS], cols[FUZZY_MAX_TERMS * FUZZY_MAX_TERMS];
	int n = fzm_rule_order(m, rows, cols);
	for (int r = 0; r < n; r++) {
		const fzm_cell_t *c = &m->cell[rows[r]][cols[r]];
		fprintf(out, "  rule: if %s is %s and %s is %s then ", m->in[0].name,
		        m->in[0].terms[rows[r]].name, m->in[1].name, m->in[1].terms[cols[r]].name);
		if (m->side_rule)
			fprintf(out, "%s_L is %s and %s_R is %s\n", m->out.name, m->out.terms[c->term[0]].name,
			        m->out.name, m->out.terms[c->term[1]].name);
		else
			fprintf(out, "%s is %s\n", m->out.name, m->out.terms[c->term[0]].name);
	}
	return ferror(out) ? -1 : 0;
}
