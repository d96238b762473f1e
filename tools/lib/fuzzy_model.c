/* fuzzy_model: see fuzzy_model.h. */
#include "fuzzy_model.h"

#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

int fzm_fail(fzm_error_t *err, const char *file, int line, const char *fmt, ...)
{
	char why[FZM_ERROR_MAX / 2];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(why, sizeof why, fmt, ap);
	va_end(ap);
	if (line > 0)
		snprintf(err->msg, sizeof err->msg, "%.150s:%d: %s", file, line, why);
	else
		snprintf(err->msg, sizeof err->msg, "%.150s: %s", file, why);
	return -1;
}

int fzm_fll_read(fzm_model_t *m, const char *text, const char *file, fzm_error_t *err);
int fzm_fis_read(fzm_model_t *m, const char *text, const char *file, fzm_error_t *err);
int fzm_fcl_read(fzm_model_t *m, const char *text, const char *file, fzm_error_t *err);
int fzm_fll_write(const fzm_model_t *m, FILE *out);
int fzm_fis_write(const fzm_model_t *m, FILE *out);
int fzm_fcl_write(const fzm_model_t *m, FILE *out);

int fzm_read(fzm_model_t *m, fzm_format_t fmt, const char *text, const char *file, fzm_error_t *err)
{
	switch (fmt) {
	case FZM_FLL:
		return fzm_fll_read(m, text, file, err);
	case FZM_FIS:
		return fzm_fis_read(m, text, file, err);
	case FZM_FCL:
		return fzm_fcl_read(m, text, file, err);
	}
	return fzm_fail(err, file, 0, "unknown format");
}

int fzm_write(const fzm_model_t *m, fzm_format_t fmt, FILE *out)
{
	int rc = -1;
	switch (fmt) {
	case FZM_FLL:
		rc = fzm_fll_write(m, out);
		break;
	case FZM_FIS:
		rc = fzm_fis_write(m, out);
		break;
	case FZM_FCL:
		rc = fzm_fcl_write(m, out);
		break;
	}
	return rc || ferror(out) ? -1 : 0;
}

int fzm_format_of(const char *path)
{
	const char *dot = strrchr(path, '.');
	if (!dot)
		return -1;
	if (!strcasecmp(dot, ".fll"))
		return FZM_FLL;
	if (!strcasecmp(dot, ".fis"))
		return FZM_FIS;
	if (!strcasecmp(dot, ".fcl"))
		return FZM_FCL;
	return -1;
}

/* A designer's file is small: anything beyond this is not one. */
#define FZM_FILE_MAX (1L << 20)

int fzm_read_file(fzm_model_t *m, const char *path, fzm_error_t *err)
{
	int fmt = fzm_format_of(path);
	if (fmt < 0)
		return fzm_fail(err, path, 0, "unknown format: name the file .fll, .fis or .fcl");
	FILE *f = fopen(path, "rb");
	if (!f)
		return fzm_fail(err, path, 0, "cannot open it");
	char *text = malloc(FZM_FILE_MAX + 1);
	if (!text) {
		fclose(f);
		return fzm_fail(err, path, 0, "out of memory");
	}
	size_t n = fread(text, 1, FZM_FILE_MAX + 1, f);
	int bad = ferror(f);
	fclose(f);
	int rc;
	if (bad)
		rc = fzm_fail(err, path, 0, "read error");
	else if (n > FZM_FILE_MAX)
		rc = fzm_fail(err, path, 0, "larger than %ld bytes: not a controller", FZM_FILE_MAX);
	else if (memchr(text, '\0', n))
		rc = fzm_fail(err, path, 0, "a NUL byte: not a text file");
	else {
		text[n] = '\0';
		rc = fzm_read(m, (fzm_format_t)fmt, text, path, err);
	}
	free(text);
	return rc;
}

/* ---- Units ------------------------------------------------------------------------------ */

/* Scales tried, finest first: 2^i 5^j times powers of ten, so that decimal breakpoints come
 * out whole. */
static const double candidates[] = {
	10000, 8000, 5000,  4000, 3200, 2500,  2000,  1600,   1250,  1000,  800,  640, 500,
	400,   320,  250,   200,  160,  128,   125,   100,    80,    64,    50,   40,  32,
	25,    20,   16,    10,   8,    5,     4,     2,      1,     0.5,   0.25, 0.2, 0.1,
	0.05,  0.04, 0.025, 0.02, 0.01, 0.005, 0.004, 0.0025, 0.002, 0.001,
};

/* x in units of 1/scale, if whole (within rounding of the decimal text). */
static int whole(double x, double scale, long *out)
{
	double v = x * scale;
	if (!(fabs(v) < 1e9))
		return 0; /* far beyond any limit (and not a long) */
	double r = nearbyint(v);
	if (fabs(v - r) > 1e-9 * (fabs(v) > 1 ? fabs(v) : 1))
		return 0;
	*out = (long)r;
	return 1;
}

static int var_whole(const fzm_var_t *v, double scale, double offset, long limit)
{
	long w;
	double vals[2] = { v->min, v->max };
	for (int i = 0; i < 2; i++)
		if (!whole(vals[i] - offset, scale, &w) || labs(w) > limit)
			return 0;
	for (int i = 0; i < v->n_terms; i++) {
		const fzm_term_t *t = &v->terms[i];
		double p[4] = { t->a, t->b, t->c, t->d };
		for (int k = 0; k < 4; k++)
			if (!whole(p[k] - offset, scale, &w) || labs(w) > limit)
				return 0;
	}
	return 1;
}

/* The largest candidate scale that keeps v whole within ±limit, or 0. */
static double finest(const fzm_var_t *v, double offset, long limit)
{
	for (size_t i = 0; i < sizeof candidates / sizeof candidates[0]; i++)
		if (var_whole(v, candidates[i], offset, limit))
			return candidates[i];
	return 0;
}

/* Whether a rule names an output term that reaches across 0 (relative to offset). */
static const fzm_term_t *named_across_zero(const fzm_model_t *m, double offset)
{
	for (int i = 0; i < m->in[0].n_terms; i++)
		for (int j = 0; j < m->in[1].n_terms; j++) {
			const fzm_cell_t *c = &m->cell[i][j];
			for (int s = 0; c->used && s < 2; s++) {
				const fzm_term_t *t = &m->out.terms[c->term[s]];
				if (t->a - offset < 0 && t->d - offset > 0)
					return t;
			}
		}
	return NULL;
}

int fzm_choose_units(const fzm_model_t *m, const fzm_units_t *fixed, fzm_units_t *u,
                     fzm_error_t *err)
{
	fzm_units_t none = { { 0, 0 }, 0, 0, 0 };
	if (!fixed)
		fixed = &none;
	*u = *fixed;
	for (int i = 0; i < 2; i++) {
		const fzm_var_t *v = &m->in[i];
		if (u->in_scale[i] == 0) {
			u->in_scale[i] = finest(v, 0, 32767);
			if (u->in_scale[i] == 0)
				return fzm_fail(err, m->file, v->line,
				                "input '%s': no scale makes its range and "
				                "breakpoints whole numbers within ±32767",
				                v->name);
		} else if (!var_whole(v, u->in_scale[i], 0, 32767)) {
			return fzm_fail(err, m->file, v->line,
			                "input '%s': at %g counts per unit its range "
			                "or breakpoints are not whole numbers within ±32767",
			                v->name, u->in_scale[i]);
		}
	}
	const fzm_var_t *o = &m->out;
	if (fixed->out_unit == 0) {
		/* The side rule splits at the file's 0, and so does a term-free zero; otherwise the
		 * output is shifted to start at 0, which keeps the centroid exact (it moves with
		 * the set) and no term across 0. */
		u->out_offset = (m->side_rule || !named_across_zero(m, 0)) ? 0 : o->min;
		u->out_unit = finest(o, u->out_offset, FUZZY_OUT_UNIT_LIMIT);
		if (u->out_unit == 0)
			return fzm_fail(err, m->file, o->line,
			                "output '%s': no unit makes its range and "
			                "breakpoints whole numbers within ±%d",
			                o->name, FUZZY_OUT_UNIT_LIMIT);
	} else if (!var_whole(o, u->out_unit, u->out_offset, FUZZY_OUT_UNIT_LIMIT)) {
		return fzm_fail(err, m->file, o->line,
		                "output '%s': at %g units per file unit its range "
		                "or breakpoints are not whole numbers within ±%d",
		                o->name, u->out_unit, FUZZY_OUT_UNIT_LIMIT);
	}
	if (u->out_scale == 0)
		u->out_scale = FUZZY_OUT_SCALE_MAX;
	if (u->out_scale > FUZZY_OUT_SCALE_MAX)
		return fzm_fail(err, m->file, 0, "output scale %u beyond the engine's %d", u->out_scale,
		                FUZZY_OUT_SCALE_MAX);
	return 0;
}

/* ---- To the engine's tables -------------------------------------------------------------- */

/* order[k] = the file's index of the engine's k-th term: sorted by a, then d, then b. */
static void sort_terms(const fzm_var_t *v, int order[FUZZY_MAX_TERMS])
{
	for (int i = 0; i < v->n_terms; i++)
		order[i] = i;
	for (int i = 1; i < v->n_terms; i++)
		for (int j = i; j > 0; j--) {
			const fzm_term_t *x = &v->terms[order[j - 1]], *y = &v->terms[order[j]];
			if (x->a < y->a || (x->a == y->a && (x->d < y->d || (x->d == y->d && x->b <= y->b))))
				break;
			int t = order[j];
			order[j] = order[j - 1];
			order[j - 1] = t;
		}
}

static long units_of(double x, double scale, double offset)
{
	long w = 0;
	whole(x - offset, scale, &w);
	return w;
}

static const char *status_reason(fuzzy_status_t s, int output)
{
	switch (s) {
	case FUZZY_ERR_TERM_COUNT:
		return "too many terms, or none";
	case FUZZY_ERR_TERM_SHAPE:
		return "breakpoints out of order or outside the range";
	case FUZZY_ERR_UNSORTED:
		return "the same shape as another term";
	case FUZZY_ERR_OVERLAP:
		return output ? "overlaps its neighbour beyond one's falling and the other's rising edge, "
		                "or overlaps a term beyond its neighbours"
		              : "overlaps a term beyond its neighbours: at most two terms of an input may "
		                "be active at once";
	case FUZZY_ERR_OUTPUT_RANGE:
		return "beyond the engine's output range";
	default:
		return "refused by the engine";
	}
}

/* The input variables' terms in engine units, in order of position. */
static void build_input_tables(const fzm_model_t *m, const fzm_units_t *u, fzm_tables_t *t,
                               int order[3][FUZZY_MAX_TERMS])
{
	for (int v = 0; v < 2; v++) {
		const fzm_var_t *var = &m->in[v];
		double scale = u->in_scale[v];
		for (int k = 0; k < var->n_terms; k++) {
			const fzm_term_t *file_term = &var->terms[order[v][k]];
			int16_t a = (int16_t)units_of(file_term->a, scale, 0),
					b = (int16_t)units_of(file_term->b, scale, 0);
			int16_t c = (int16_t)units_of(file_term->c, scale, 0),
					d = (int16_t)units_of(file_term->d, scale, 0);
			fuzzy_in_term_t term = FUZZY_IN_TERM(a, b, c, d);
			t->in_terms[v][k] = term;
		}
		t->sys.in[v].terms = t->in_terms[v];
		t->sys.in[v].n_terms = (uint8_t)var->n_terms;
		t->sys.in[v].min = (int16_t)units_of(var->min, scale, 0);
		t->sys.in[v].max = (int16_t)units_of(var->max, scale, 0);
	}
}

/* The output variable's terms in engine units, in order of position, and its range. */
static void build_output_table(const fzm_model_t *m, const fzm_units_t *u, fzm_tables_t *t,
                               int order[3][FUZZY_MAX_TERMS])
{
	for (int k = 0; k < m->out.n_terms; k++) {
		const fzm_term_t *file_term = &m->out.terms[order[2][k]];
		int8_t a = (int8_t)units_of(file_term->a, u->out_unit, u->out_offset);
		int8_t b = (int8_t)units_of(file_term->b, u->out_unit, u->out_offset);
		int8_t c = (int8_t)units_of(file_term->c, u->out_unit, u->out_offset);
		int8_t d = (int8_t)units_of(file_term->d, u->out_unit, u->out_offset);
		fuzzy_out_term_t term = FUZZY_OUT_TERM(a, b, c, d);
		t->out_terms[k] = term;
	}
	t->sys.out.terms = t->out_terms;
	t->sys.out.n_terms = (uint8_t)m->out.n_terms;
	t->sys.out.min = (int8_t)units_of(m->out.min, u->out_unit, u->out_offset);
	t->sys.out.max = (int8_t)units_of(m->out.max, u->out_unit, u->out_offset);
	t->sys.out.scale = (uint16_t)u->out_scale;
	t->sys.out.mamdani_only = !m->side_rule;
}

/* The rule table, by the terms' ranks; refuses consequents the side rule cannot split. */
static int build_rule_table(const fzm_model_t *m, const fzm_units_t *u, fzm_tables_t *t,
                            int rank[3][FUZZY_MAX_TERMS], fzm_error_t *err)
{
	int cols = m->in[1].n_terms;
	for (int i = 0; i < m->in[0].n_terms * cols; i++)
		t->rules[i] = (fuzzy_rule_t){ { FUZZY_NO_TERM, FUZZY_NO_TERM }, 0 };
	for (int i = 0; i < m->in[0].n_terms; i++)
		for (int j = 0; j < cols; j++) {
			const fzm_cell_t *cell = &m->cell[i][j];
			if (!cell->used)
				continue;
			fuzzy_rule_t *rule = &t->rules[rank[0][i] * cols + rank[1][j]];
			for (int side = 0; side < 2; side++) {
				const fzm_term_t *out_term = &m->out.terms[cell->term[side]];
				double a = out_term->a - u->out_offset, d = out_term->d - u->out_offset;
				if (a < 0 && d > 0)
					return fzm_fail(err, m->file, cell->line,
					                "output term '%s' reaches across 0 "
					                "(%g..%g): the engine's consequents lie on one side of 0, "
					                "where the side rule splits",
					                out_term->name, out_term->a, out_term->d);
				rule->out[side] = (uint8_t)rank[2][cell->term[side]];
			}
			if (cell->term[0] != cell->term[1] && (m->out.terms[cell->term[0]].a < u->out_offset ||
			                                       m->out.terms[cell->term[1]].d > u->out_offset))
				return fzm_fail(err, m->file, cell->line,
				                "the σ = L consequent must lie at or above "
				                "0 and the σ = R one at or below");
			rule->number = (uint8_t)cell->number;
		}
	t->sys.rules = t->rules;
	return 0;
}

/* After fuzzy_init() refused t (status st), names the term at fault: the engine checks each
 * variable's first k terms alone, beside stand-ins for the others and no rules. */
static int explain_refusal(const fzm_model_t *m, const fzm_tables_t *t,
                           int order[3][FUZZY_MAX_TERMS], fuzzy_status_t status, fzm_error_t *err)
{
	const fzm_var_t *vars[3] = { &m->in[0], &m->in[1], &m->out };
	static const fuzzy_in_term_t stand_in[1] = { FUZZY_IN_TERM(0, 0, 1, 1) };
	static const fuzzy_out_term_t stand_out[1] = { FUZZY_OUT_TERM(0, 0, 1, 1) };
	static fuzzy_rule_t no_rules[FUZZY_MAX_TERMS * FUZZY_MAX_TERMS];
	for (int i = 0; i < FUZZY_MAX_TERMS * FUZZY_MAX_TERMS; i++)
		no_rules[i] = (fuzzy_rule_t){ { FUZZY_NO_TERM, FUZZY_NO_TERM }, 0 };
	fuzzy_engine_t engine;
	for (int v = 0; v < 3; v++)
		for (int k = 1; k <= vars[v]->n_terms; k++) {
			fuzzy_system_t probe = t->sys;
			probe.rules = no_rules;
			for (int w = 0; w < 2; w++)
				if (w != v)
					probe.in[w] = (fuzzy_input_t){ stand_in, 1, 0, 1 };
			if (v != 2)
				probe.out = (fuzzy_output_t){ stand_out, 1, -90, 90, 100, 1 };
			if (v < 2)
				probe.in[v].n_terms = (uint8_t)k;
			else
				probe.out.n_terms = (uint8_t)k;
			fuzzy_status_t probe_status = fuzzy_init(&engine, &probe);
			if (probe_status != FUZZY_OK) {
				const fzm_term_t *file_term = &vars[v]->terms[order[v][k - 1]];
				return fzm_fail(err, m->file, file_term->line, "term '%s' of '%s': %s",
				                file_term->name, vars[v]->name,
				                status_reason(probe_status, v == 2));
			}
		}
	return fzm_fail(err, m->file, 0, "refused by the engine (fuzzy_init status %d)", status);
}

int fzm_to_tables(const fzm_model_t *m, const fzm_units_t *u, fzm_tables_t *t, fzm_error_t *err)
{
	memset(t, 0, sizeof *t);
	t->units = *u;
	/* order[v][k]: the term of variable v at position k; rank[v][term]: its position. */
	int order[3][FUZZY_MAX_TERMS], rank[3][FUZZY_MAX_TERMS];
	const fzm_var_t *vars[3] = { &m->in[0], &m->in[1], &m->out };
	for (int v = 0; v < 3; v++) {
		sort_terms(vars[v], order[v]);
		for (int k = 0; k < vars[v]->n_terms; k++)
			rank[v][order[v][k]] = k;
	}
	build_input_tables(m, u, t, order);
	build_output_table(m, u, t, order);
	if (build_rule_table(m, u, t, rank, err))
		return -1;
	fuzzy_engine_t engine;
	fuzzy_status_t status = fuzzy_init(&engine, &t->sys);
	if (status == FUZZY_OK)
		return 0;
	return explain_refusal(m, t, order, status, err);
}

/* ---- From the engine's tables ------------------------------------------------------------ */

void fzm_from_tables(fzm_model_t *m, const fuzzy_system_t *sys, const fzm_units_t *u,
                     const fzm_names_t *names, const char *system_name)
{
	memset(m, 0, sizeof *m);
	snprintf(m->name, sizeof m->name, "%s", system_name);
	snprintf(m->file, sizeof m->file, "%s", system_name);
	m->out_default = NAN;
	for (int v = 0; v < 3; v++) {
		fzm_var_t *var = v < 2 ? &m->in[v] : &m->out;
		snprintf(var->name, sizeof var->name, "%s", names ? names->var[v] : v < 2 ? "in" : "out");
		if (!names)
			var->name[v < 2 ? 2 : 3] = '\0';
		int n = v < 2 ? sys->in[v].n_terms : sys->out.n_terms;
		var->n_terms = n;
		for (int k = 0; k < n; k++) {
			fzm_term_t *t = &var->terms[k];
			if (names)
				snprintf(t->name, sizeof t->name, "%s", names->terms[v][k]);
			else
				snprintf(t->name, sizeof t->name, "T%d", k);
			if (v < 2) {
				const fuzzy_in_term_t *e = &sys->in[v].terms[k];
				double s = u->in_scale[v];
				t->a = e->a / s, t->b = e->b / s, t->c = e->c / s, t->d = e->d / s;
			} else {
				const fuzzy_out_term_t *e = &sys->out.terms[k];
				double s = u->out_unit, o = u->out_offset;
				t->a = e->a / s + o, t->b = e->b / s + o, t->c = e->c / s + o, t->d = e->d / s + o;
			}
		}
		if (v < 2) {
			var->min = sys->in[v].min / u->in_scale[v];
			var->max = sys->in[v].max / u->in_scale[v];
		} else {
			var->min = sys->out.min / u->out_unit + u->out_offset;
			var->max = sys->out.max / u->out_unit + u->out_offset;
		}
	}
	m->side_rule = !sys->out.mamdani_only;
	int cols = sys->in[1].n_terms;
	for (int i = 0; i < sys->in[0].n_terms; i++)
		for (int j = 0; j < cols; j++) {
			const fuzzy_rule_t *r = &sys->rules[i * cols + j];
			if (r->out[0] == FUZZY_NO_TERM)
				continue;
			fzm_cell_t *c = &m->cell[i][j];
			c->used = 1;
			c->term[0] = r->out[0];
			c->term[1] = r->out[1];
			c->number = r->number;
			m->n_rules++;
		}
}

static const char *const paper_d_terms[] = { "NEAR", "MIDDLE", "FAR" };
static const char *const paper_a_terms[] = { "NB", "NM", "NS", "ZE", "PS", "PM", "PB" };
static const fzm_names_t paper_names = {
	{ "distance", "azimuth", "deflection" },
	{ paper_d_terms, paper_a_terms, paper_a_terms },
};
const fzm_units_t fzm_paper_units = { { FUZZY_D_PER_CM, FUZZY_ALPHA_PER_DEG }, 0, 1, 100 };

void fzm_paper_model(fzm_model_t *m)
{
	fzm_from_tables(m, &fuzzy_obstacle_system, &fzm_paper_units, &paper_names,
	                "obstacle_avoidance");
}

/* ---- C source ----------------------------------------------------------------------------- */

int fzm_write_c(const fzm_model_t *m, const fzm_tables_t *t, const char *symbol, FILE *out)
{
	const fuzzy_system_t *s = &t->sys;
	const fzm_units_t *u = &t->units;
	const fzm_var_t *vars[3] = { &m->in[0], &m->in[1], &m->out };
	int order[3][FUZZY_MAX_TERMS];
	for (int v = 0; v < 3; v++)
		sort_terms(vars[v], order[v]);
	fprintf(out,
	        "/*\n * %s: the fuzzy controller '%s' as the engine's tables\n"
	        " * (fuzzy.h), written by fuzzy_tool import from %s:\n"
	        " * edit that file and import it again.\n",
	        symbol, m->name, m->file);
	for (int v = 0; v < 2; v++)
		fprintf(out, " * in%d: %s, %g..%g, %g counts a unit\n", v, vars[v]->name, vars[v]->min,
		        vars[v]->max, u->in_scale[v]);
	fprintf(out, " * out: %s, %g..%g, unit = (value - %g) x %g, %u counts a unit;\n * %s\n */\n",
	        m->out.name, m->out.min, m->out.max, u->out_offset, u->out_unit, u->out_scale,
	        m->side_rule ? "with the side rule (two-sided cells: sigma = L, sigma = R)"
	                     : "plain Mamdani (no side rule)");
	fprintf(out, "#include \"fuzzy.h\"\n\n");
	for (int v = 0; v < 2; v++) {
		fprintf(out, "static const FLASH fuzzy_in_term_t %s_in%d[%d] = {\n", symbol, v,
		        s->in[v].n_terms);
		for (int k = 0; k < s->in[v].n_terms; k++) {
			const fuzzy_in_term_t *e = &s->in[v].terms[k];
			fprintf(out, "\tFUZZY_IN_TERM(%d, %d, %d, %d), /* %s */\n", e->a, e->b, e->c, e->d,
			        vars[v]->terms[order[v][k]].name);
		}
		fprintf(out, "};\n\n");
	}
	fprintf(out, "static const FLASH fuzzy_out_term_t %s_out[%d] = {\n", symbol, s->out.n_terms);
	for (int k = 0; k < s->out.n_terms; k++) {
		const fuzzy_out_term_t *e = &s->out.terms[k];
		fprintf(out, "\tFUZZY_OUT_TERM(%d, %d, %d, %d), /* %s */\n", e->a, e->b, e->c, e->d,
		        m->out.terms[order[2][k]].name);
	}
	fprintf(out, "};\n\n");
	int cells = s->in[0].n_terms * s->in[1].n_terms;
	fprintf(out,
	        "/* IF in0 IS row AND in1 IS column THEN out IS { sigma = L, sigma = R }, rule number */\n");
	fprintf(out, "static const FLASH fuzzy_rule_t %s_rules[%d] = {\n", symbol, cells);
	for (int i = 0; i < s->in[0].n_terms; i++) {
		fprintf(out, "\t");
		for (int j = 0; j < s->in[1].n_terms; j++) {
			const fuzzy_rule_t *r = &s->rules[i * s->in[1].n_terms + j];
			if (r->out[0] == FUZZY_NO_TERM)
				fprintf(out, "{ { FUZZY_NO_TERM, FUZZY_NO_TERM }, 0 },%s",
				        j + 1 < s->in[1].n_terms ? " " : "");
			else
				fprintf(out, "{ { %u, %u }, %u },%s", r->out[0], r->out[1], r->number,
				        j + 1 < s->in[1].n_terms ? " " : "");
		}
		fprintf(out, " /* %s */\n", vars[0]->terms[order[0][i]].name);
	}
	fprintf(out, "};\n\n");
	fprintf(out, "const FLASH fuzzy_system_t %s = {\n", symbol);
	fprintf(out, "\t.in = {\n");
	for (int v = 0; v < 2; v++)
		fprintf(out, "\t\t{ %s_in%d, %d, %d, %d },\n", symbol, v, s->in[v].n_terms, s->in[v].min,
		        s->in[v].max);
	fprintf(out, "\t},\n\t.out = { %s_out, %d, %d, %d, %u, %u },\n", symbol, s->out.n_terms,
	        s->out.min, s->out.max, s->out.scale, s->out.mamdani_only);
	fprintf(out, "\t.rules = %s_rules,\n};\n", symbol);
	return ferror(out) ? -1 : 0;
}

/* ---- Evaluation --------------------------------------------------------------------------- */

int16_t fzm_quantise(double x, double lo, double hi, double scale)
{
	if (x < lo)
		x = lo;
	if (x > hi)
		x = hi;
	return (int16_t)lround(x * scale);
}

double fzm_eval(const fzm_tables_t *t, const fzm_model_t *m, double x0, double x1, int side,
                fuzzy_result_t *r)
{
	fuzzy_engine_t e;
	fuzzy_init(&e, &t->sys);
	fuzzy_eval(&e, fzm_quantise(x0, m->in[0].min, m->in[0].max, t->units.in_scale[0]),
	           fzm_quantise(x1, m->in[1].min, m->in[1].max, t->units.in_scale[1]), (uint8_t)side,
	           r);
	if (r->flags & FUZZY_FLAG_NONE_FIRED)
		return m->out_default;
	return r->out / (t->units.out_unit * t->units.out_scale) + t->units.out_offset;
}
