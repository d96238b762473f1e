/* fuzzy_parse: see fuzzy_parse.h. */
#include "fuzzy_parse.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

void fzp_begin(fzp_t *p, fzm_model_t *m, const char *file, fzm_error_t *err)
{
	memset(p, 0, sizeof *p);
	memset(m, 0, sizeof *m);
	m->out_default = NAN;
	snprintf(m->file, sizeof m->file, "%s", file);
	p->m = m;
	p->file = file;
	p->err = err;
}

int fzp_fail(fzp_t *p, int line, const char *fmt, ...)
{
	char why[FZM_ERROR_MAX / 2];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(why, sizeof why, fmt, ap);
	va_end(ap);
	return fzm_fail(p->err, p->file, line, "%s", why);
}

int fzp_is(const char *word, size_t len, const char *keyword)
{
	return strlen(keyword) == len && strncasecmp(word, keyword, len) == 0;
}

/* Hedges the formats know (the engine has none: a rule naming one is refused). */
static const char *const hedge_words[] = { "very", "somewhat",     "extremely", "seldom", "any",
	                                       "not",  "more_or_less", "slightly",  "indeed" };

/* Words a rule reads as its own, besides the hedges. No name may be one of either list: a
 * term named like a hedge would be read back as that hedge from an exported rule. */
static const char *const rule_words[] = { "if", "is", "and", "or", "then", "with" };

static int in_list(const char *w, size_t n, const char *const *list, size_t count)
{
	for (size_t i = 0; i < count; i++)
		if (fzp_is(w, n, list[i]))
			return 1;
	return 0;
}

#define IN_LIST(w, n, list) in_list((w), (n), (list), sizeof(list) / sizeof(list)[0])

int fzp_name(fzp_t *p, char *dst, const char *src, size_t len, int line)
{
	if (len == 0)
		return fzp_fail(p, line, "a name is missing");
	if (len >= FZM_NAME_MAX)
		return fzp_fail(p, line, "name '%.*s...' longer than %d characters", 20, src,
		                FZM_NAME_MAX - 1);
	for (size_t i = 0; i < len; i++)
		if (!(isalpha((unsigned char)src[i]) || src[i] == '_' ||
		      (i && isdigit((unsigned char)src[i]))))
			return fzp_fail(p, line,
			                "name '%.*s': letters, digits and '_' only, not starting with "
			                "a digit (the name every format can carry)",
			                (int)len, src);
	if (IN_LIST(src, len, rule_words) || IN_LIST(src, len, hedge_words))
		return fzp_fail(p, line, "name '%.*s' is a word of the rules", (int)len, src);
	memcpy(dst, src, len);
	dst[len] = '\0';
	return 0;
}

void fzp_system_name(fzp_t *p, const char *src)
{
	char *dst = p->m->name;
	size_t n = 0;
	for (; src[n] && n + 1 < sizeof p->m->name; n++)
		dst[n] = (isalnum((unsigned char)src[n]) || src[n] == '_') ? src[n] : '_';
	dst[n] = '\0';
	if (n == 0)
		snprintf(dst, sizeof p->m->name, "controller");
}

char *fzp_next_line(fzp_t *p, const char **s, char buf[FZP_LINE_MAX], int *line,
                    const char *comment, int *rc)
{
	if (!**s)
		return NULL;
	++*line;
	size_t len = strcspn(*s, "\n");
	if (len >= FZP_LINE_MAX) {
		*rc = fzp_fail(p, *line, "line longer than %d characters", FZP_LINE_MAX - 1);
		return NULL;
	}
	memcpy(buf, *s, len);
	buf[len] = '\0';
	*s += len + ((*s)[len] == '\n');
	if (comment)
		buf[strcspn(buf, comment)] = '\0';
	size_t n = strlen(buf);
	while (n && isspace((unsigned char)buf[n - 1]))
		buf[--n] = '\0';
	return buf + strspn(buf, " \t");
}

int fzp_number(const char **s, double *v, const char *seps)
{
	const char *q = *s;
	while (*q == ' ' || *q == '\t')
		q++;
	char *end;
	errno = 0;
	*v = strtod(q, &end);
	if (end == q || errno == ERANGE || !isfinite(*v))
		return -1;
	if (*end && !isspace((unsigned char)*end) && !strchr(seps, *end))
		return -1;
	*s = end;
	return 0;
}

fzm_var_t *fzp_add_var(fzp_t *p, int output, const char *name, int line)
{
	fzm_var_t *v;
	int out_idx = 0, in_idx = 0;
	if (name[0] && fzp_find_var(p, name, &out_idx, &in_idx)) {
		fzp_fail(p, line, "a second variable named '%s'", name);
		return NULL;
	}
	if (output) {
		if (p->n_out == 2) {
			fzp_fail(p, line,
			         "a third output: the engine has one output (two outputs with "
			         "identical terms are read as the side pair σ = L, σ = R)");
			return NULL;
		}
		p->out_line[p->n_out] = line;
		v = &p->out[p->n_out++];
	} else {
		if (p->n_in == 2) {
			fzp_fail(p, line, "a third input: the engine takes two inputs");
			return NULL;
		}
		v = &p->m->in[p->n_in++];
	}
	memset(v, 0, sizeof *v);
	snprintf(v->name, sizeof v->name, "%s", name);
	v->line = line;
	v->min = NAN;
	v->max = NAN;
	return v;
}

fzm_var_t *fzp_find_var(fzp_t *p, const char *name, int *output, int *idx)
{
	if (!name[0])
		return NULL;
	for (int i = 0; i < p->n_in; i++)
		if (strcmp(p->m->in[i].name, name) == 0) {
			*output = 0;
			*idx = i;
			return &p->m->in[i];
		}
	for (int i = 0; i < p->n_out; i++)
		if (strcmp(p->out[i].name, name) == 0) {
			*output = 1;
			*idx = i;
			return &p->out[i];
		}
	return NULL;
}

int fzp_find_term(const fzm_var_t *v, const char *name)
{
	for (int i = 0; i < v->n_terms; i++)
		if (strcmp(v->terms[i].name, name) == 0)
			return i;
	return -1;
}

static int add_trapezoid(fzp_t *p, fzm_var_t *v, const char *name, double a, double b, double c,
                         double d, int line)
{
	if (v->n_terms == FUZZY_MAX_TERMS)
		return fzp_fail(p, line, "variable '%s' has more than %d terms, the engine's limit",
		                v->name, FUZZY_MAX_TERMS);
	if (fzp_find_term(v, name) >= 0)
		return fzp_fail(p, line, "a second term named '%s' in '%s'", name, v->name);
	if (!(a <= b && b <= c && c <= d) || !(a < d))
		return fzp_fail(p, line,
		                "term '%s': breakpoints %g %g %g %g are not a <= b <= c <= d "
		                "with a < d",
		                name, a, b, c, d);
	fzm_term_t *t = &v->terms[v->n_terms++];
	snprintf(t->name, sizeof t->name, "%s", name);
	t->a = a;
	t->b = b;
	t->c = c;
	t->d = d;
	t->line = line;
	return 0;
}

int fzp_add_shape(fzp_t *p, fzm_var_t *v, const char *name, const char *shape, const double *q,
                  int n, int line)
{
	int want;
	if (!strcasecmp(shape, "Triangle") || !strcasecmp(shape, "trimf"))
		want = 3;
	else if (!strcasecmp(shape, "Trapezoid") || !strcasecmp(shape, "trapmf"))
		want = 4;
	else if (!strcasecmp(shape, "Rectangle") || !strcasecmp(shape, "Ramp"))
		want = 2;
	else
		return fzp_fail(p, line,
		                "term '%s' is a %s: the engine takes triangles, trapezoids, "
		                "rectangles and ramps, exactly; other shapes are not piecewise "
		                "linear or not convex",
		                name, shape);
	if (n != want && n != want + 1)
		return fzp_fail(p, line, "term '%s': a %s takes %d numbers, not %d", name, shape, want, n);
	if (n == want + 1 && q[want] != 1.0)
		return fzp_fail(p, line, "term '%s' has height %g: the engine's terms reach 1", name,
		                q[want]);
	if (want == 3)
		return add_trapezoid(p, v, name, q[0], q[1], q[1], q[2], line);
	if (want == 4)
		return add_trapezoid(p, v, name, q[0], q[1], q[2], q[3], line);
	if (!strcasecmp(shape, "Rectangle"))
		return add_trapezoid(p, v, name, q[0], q[0], q[1], q[1], line);
	/* A ramp: a shoulder to the range's end (rising) or from its start (falling). */
	if (isnan(v->min))
		return fzp_fail(p, line, "ramp '%s' before the variable's range", name);
	if (q[1] > v->max || q[1] < v->min)
		return fzp_fail(p, line,
		                "ramp '%s' reaches 1 only outside the range %g..%g: not a "
		                "trapezoid on it",
		                name, v->min, v->max);
	if (q[0] < q[1])
		return add_trapezoid(p, v, name, q[0], q[1], v->max, v->max, line);
	return add_trapezoid(p, v, name, v->min, v->min, q[1], q[0], line);
}

int fzp_add_shape_text(fzp_t *p, fzm_var_t *v, const char *name, const char *shape, const char *s,
                       int line)
{
	double q[8];
	int k = 0;
	for (;;) {
		s += strspn(s, " \t");
		if (!*s)
			break;
		if (k == 8 || fzp_number(&s, &q[k], ""))
			return fzp_fail(p, line, "term '%s': expected numbers after the shape", name);
		k++;
	}
	return fzp_add_shape(p, v, name, shape, q, k, line);
}

int fzp_add_points(fzp_t *p, fzm_var_t *v, const char *name, const double *x, const double *y,
                   int n, int line)
{
	/* Drop repeated points, then read the pattern of 0s and 1s. */
	double px[16], py[16];
	int m = 0;
	for (int i = 0; i < n; i++) {
		if (y[i] != 0.0 && y[i] != 1.0)
			return fzp_fail(p, line,
			                "term '%s': membership %g at %g: the engine's terms are 0 "
			                "or 1 at their breakpoints",
			                name, y[i], x[i]);
		if (i > 0 && x[i] < x[i - 1])
			return fzp_fail(p, line, "term '%s': points not in ascending order", name);
		if (m > 0 && px[m - 1] == x[i] && py[m - 1] == y[i])
			continue;
		if (m == 16)
			return fzp_fail(p, line, "term '%s': too many points", name);
		px[m] = x[i];
		py[m] = y[i];
		m++;
	}
	char pat[17];
	for (int i = 0; i < m; i++)
		pat[i] = py[i] ? '1' : '0';
	pat[m] = '\0';
	if (!strcmp(pat, "0110"))
		return add_trapezoid(p, v, name, px[0], px[1], px[2], px[3], line);
	if (!strcmp(pat, "010"))
		return add_trapezoid(p, v, name, px[0], px[1], px[1], px[2], line);
	if (!strcmp(pat, "110") || !strcmp(pat, "10")) { /* left shoulder */
		if (isnan(v->min))
			return fzp_fail(p, line, "term '%s' before the variable's range", name);
		double c = m == 3 ? px[1] : px[0];
		return add_trapezoid(p, v, name, v->min, v->min, c, px[m - 1], line);
	}
	if (!strcmp(pat, "11") || !strcmp(pat, "1")) { /* the whole range */
		if (isnan(v->min))
			return fzp_fail(p, line, "term '%s' before the variable's range", name);
		return add_trapezoid(p, v, name, v->min, v->min, v->max, v->max, line);
	}
	if (!strcmp(pat, "011") || !strcmp(pat, "01")) { /* right shoulder */
		if (isnan(v->max))
			return fzp_fail(p, line, "term '%s' before the variable's range", name);
		return add_trapezoid(p, v, name, px[0], px[1], v->max, v->max, line);
	}
	return fzp_fail(p, line,
	                "term '%s': its points do not trace a triangle, a trapezoid or a "
	                "shoulder (0-1-1-0, 0-1-0, 1-1-0, 0-1-1)",
	                name);
}

/* The next word of s (up to a space), or len 0 at the end. */
static const char *word(const char **s, size_t *len)
{
	const char *q = *s;
	while (*q && isspace((unsigned char)*q))
		q++;
	const char *w = q;
	while (*q && !isspace((unsigned char)*q))
		q++;
	*len = (size_t)(q - w);
	*s = q;
	return w;
}

int fzp_rule_text(fzp_t *p, const char *text, int line)
{
	char buf[512];
	size_t tl = strlen(text);
	if (tl >= sizeof buf)
		return fzp_fail(p, line, "rule longer than %zu characters", sizeof buf - 1);
	memcpy(buf, text, tl + 1);
	while (tl && (isspace((unsigned char)buf[tl - 1]) || buf[tl - 1] == ';'))
		buf[--tl] = '\0';
	if (strpbrk(buf, "()"))
		return fzp_fail(p, line,
		                "parentheses in a rule: the engine's rules are "
		                "\"if A is X and B is Y then C is Z\"");
	int in_term[2] = { -1, -1 }, out_term[2] = { -1, -1 };
	double weight = 1.0;
	const char *s = buf;
	size_t n;
	const char *w = word(&s, &n);
	if (!fzp_is(w, n, "if"))
		return fzp_fail(p, line, "a rule starts with 'if'");
	int consequent = 0;
	for (;;) {
		char vname[FZM_NAME_MAX], tname[FZM_NAME_MAX];
		w = word(&s, &n);
		if (fzp_name(p, vname, w, n, line))
			return -1;
		w = word(&s, &n);
		if (!fzp_is(w, n, "is"))
			return fzp_fail(p, line, "expected 'is' after '%s'", vname);
		w = word(&s, &n);
		if (IN_LIST(w, n, hedge_words))
			return fzp_fail(p, line,
			                "hedge '%.*s': the engine has no hedges (\"very\" squares a "
			                "membership, which is not piecewise linear)",
			                (int)n, w);
		if (fzp_name(p, tname, w, n, line))
			return -1;
		int output, idx;
		fzm_var_t *v = fzp_find_var(p, vname, &output, &idx);
		if (!v)
			return fzp_fail(p, line, "no variable '%s'", vname);
		if (output != consequent)
			return fzp_fail(p, line, "'%s' is an %s: it belongs %s 'then'", vname,
			                output ? "output" : "input", output ? "after" : "before");
		int k = fzp_find_term(v, tname);
		if (k < 0)
			return fzp_fail(p, line, "'%s' has no term '%s'", vname, tname);
		int *slot = output ? &out_term[idx] : &in_term[idx];
		if (*slot >= 0)
			return fzp_fail(p, line, "'%s' appears twice in one rule", vname);
		*slot = k;
		w = word(&s, &n);
		if (n == 0) {
			if (!consequent)
				return fzp_fail(p, line, "a rule without 'then'");
			break;
		}
		if (fzp_is(w, n, "and"))
			continue;
		if (fzp_is(w, n, "or"))
			return fzp_fail(p, line,
			                "'or': the engine's rules join their two inputs with 'and' "
			                "(minimum)");
		if (fzp_is(w, n, "then") && !consequent) {
			consequent = 1;
			continue;
		}
		if (fzp_is(w, n, "with") && consequent) {
			const char *q = s;
			if (fzp_number(&q, &weight, "") != 0)
				return fzp_fail(p, line, "expected a weight after 'with'");
			w = word(&q, &n);
			if (n)
				return fzp_fail(p, line, "'%.*s' after the rule's weight", (int)n, w);
			break;
		}
		return fzp_fail(p, line, "unexpected '%.*s' in a rule", (int)n, w);
	}
	return fzp_add_rule(p, in_term, out_term, weight, line);
}

int fzp_add_rule(fzp_t *p, const int in_term[2], const int out_term[2], double weight, int line)
{
	if (weight != 1.0)
		return fzp_fail(p, line, "rule weight %g: the engine's rules all weigh 1", weight);
	if (p->n_in < 2)
		return fzp_fail(p, line, "a rule before both inputs are declared");
	if (in_term[0] < 0 || in_term[1] < 0)
		return fzp_fail(p, line,
		                "a rule on one input: the engine's rules name a term of each "
		                "input (a one-input rule is not a cell of its rule matrix)");
	for (int j = 0; j < p->n_out; j++)
		if (out_term[j] < 0)
			return fzp_fail(p, line, "a rule without a term for output '%s'", p->out[j].name);
	if (p->n_out == 0)
		return fzp_fail(p, line, "a rule before the output is declared");
	if (p->n_rules == FUZZY_MAX_TERMS * FUZZY_MAX_TERMS)
		return fzp_fail(p, line, "more rules than cells of the rule matrix");
	for (int i = 0; i < p->n_rules; i++)
		if (p->rules[i].in_term[0] == in_term[0] && p->rules[i].in_term[1] == in_term[1])
			return fzp_fail(p, line,
			                "a second rule for the cell of line %d (same terms of both "
			                "inputs): the engine takes one rule a cell",
			                p->rules[i].line);
	p->rules[p->n_rules].in_term[0] = in_term[0];
	p->rules[p->n_rules].in_term[1] = in_term[1];
	p->rules[p->n_rules].out_term[0] = out_term[0];
	p->rules[p->n_rules].out_term[1] = p->n_out == 2 ? out_term[1] : out_term[0];
	p->rules[p->n_rules].line = line;
	p->n_rules++;
	return 0;
}

static int check_range(fzp_t *p, const fzm_var_t *v)
{
	if (!v->name[0])
		return fzp_fail(p, v->line, "a variable without a name");
	if (isnan(v->min) || isnan(v->max))
		return fzp_fail(p, v->line, "variable '%s' has no range", v->name);
	if (!(v->min < v->max))
		return fzp_fail(p, v->line, "variable '%s': range %g..%g is empty", v->name, v->min,
		                v->max);
	if (v->n_terms == 0)
		return fzp_fail(p, v->line, "variable '%s' has no terms", v->name);
	for (int i = 0; i < v->n_terms; i++) {
		const fzm_term_t *t = &v->terms[i];
		if (t->a < v->min || t->d > v->max)
			return fzp_fail(p, t->line,
			                "term '%s' (%g..%g) reaches outside the range of '%s' "
			                "(%g..%g)",
			                t->name, t->a, t->d, v->name, v->min, v->max);
	}
	return 0;
}

int fzp_finish(fzp_t *p)
{
	fzm_model_t *m = p->m;
	if (p->n_in < 2)
		return fzp_fail(p, 0, "%d input%s: the engine takes two", p->n_in, p->n_in == 1 ? "" : "s");
	if (p->n_out == 0)
		return fzp_fail(p, 0, "no output");
	for (int i = 0; i < 2; i++)
		if (check_range(p, &m->in[i]))
			return -1;
	for (int j = 0; j < p->n_out; j++)
		if (check_range(p, &p->out[j]))
			return -1;
	if (p->n_out == 2) {
		const fzm_var_t *l = &p->out[0], *r = &p->out[1];
		int same = l->n_terms == r->n_terms && l->min == r->min && l->max == r->max;
		for (int i = 0; same && i < l->n_terms; i++)
			same = !strcmp(l->terms[i].name, r->terms[i].name) && l->terms[i].a == r->terms[i].a &&
			       l->terms[i].b == r->terms[i].b && l->terms[i].c == r->terms[i].c &&
			       l->terms[i].d == r->terms[i].d;
		if (!same)
			return fzp_fail(p, p->out_line[1],
			                "two outputs with different terms or ranges: the "
			                "engine has one output (two with identical terms are "
			                "its side pair)");
		m->side_rule = 1;
	}
	m->out = p->out[0];
	if (m->side_rule) { /* the pair's common name: the first's, less a "_L" */
		size_t n = strlen(m->out.name);
		if (n > 2 && !strcmp(m->out.name + n - 2, "_L"))
			m->out.name[n - 2] = '\0';
	}
	if (p->n_rules == 0)
		return fzp_fail(p, 0, "no rules");
	for (int i = 0; i < p->n_rules; i++) {
		fzm_cell_t *c = &m->cell[p->rules[i].in_term[0]][p->rules[i].in_term[1]];
		c->used = 1;
		c->term[FUZZY_SIDE_L] = p->rules[i].out_term[0];
		c->term[FUZZY_SIDE_R] = p->rules[i].out_term[1];
		c->number = i + 1;
		c->line = p->rules[i].line;
	}
	m->n_rules = p->n_rules;
	return 0;
}
