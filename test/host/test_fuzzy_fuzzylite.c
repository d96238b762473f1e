/*
 * Conformance with fuzzylite 6 (Debian's fuzzylite, installed by make test): the paper's
 * controller and three other systems (test/host/fuzzy_systems: FLL, FIS and FCL, plain
 * Mamdani, of other shapes: ramps, a term across 0 on a shifted output, low crossings, empty
 * cells), each exported by fuzzy_tool in FLL with the defuzzifier's resolution pinned at
 * RESOLUTION, evaluated by fuzzylite over a grid (its FLD output), and by fuzzy_eval --system
 * on the same file. For the non-FLL systems fuzzylite's own reading of the original file is
 * compared as well, on a coarser grid.
 *
 * fuzzylite's centroid samples the output at RESOLUTION midpoints: exact for the linear
 * pieces of the aggregated set, off by at most |Δs|·dx²/8 in area (and |x| times that in
 * moment) at each of its kinks, dx the step and Δs the change of slope there: per point the
 * bound fl_bound() below, from the exact area of the set. Checked at every point:
 *  - fuzzylite within that bound of the exact result (test/host/fuzzy_reference, on the
 *    tables fuzzy_tool read from the same file): fuzzylite reads the file as we do and its
 *    Mamdani is ours;
 *  - fuzzy_eval --system within ENGINE_TOLERANCE of the output's span of the exact result
 *    (input rounding to the engine's units, the Q15 arithmetic, the output's rounding);
 *  - so |fuzzylite - fuzzy_eval| within the sum, reported.
 * Where the side rule splits (the paper's ZE band) fuzzylite's plain Mamdani is not the
 * paper's controller: those points are counted apart. Where no rule fires both give the
 * file's default.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fuzzy_model.h"
#include "fuzzy_reference.h"
#include "testlib.h"

#define RESOLUTION       20000
#define ENGINE_TOLERANCE 5e-4
#define MAX_POINTS       2000

static char bin_dir[512]; /* where this test and the tools are (build/host) */
static char tmp_dir[600];

static int setup(void)
{
	if (bin_dir[0])
		return 0;
	ssize_t n = readlink("/proc/self/exe", bin_dir, sizeof bin_dir - 1);
	if (n <= 0)
		return -1;
	bin_dir[n] = '\0';
	char *slash = strrchr(bin_dir, '/');
	if (!slash)
		return -1;
	*slash = '\0';
	snprintf(tmp_dir, sizeof tmp_dir, "%s/fuzzylite-test", bin_dir);
	char cmd[700];
	snprintf(cmd, sizeof cmd, "mkdir -p '%s'", tmp_dir);
	return system(cmd) == 0 ? 0 : -1;
}

static int run(const char *cmd)
{
	int rc = system(cmd);
	if (rc != 0)
		printf("  command failed (%d): %s\n", rc, cmd);
	return rc;
}

typedef struct {
	double x0, x1;
	double fl[2];   /* fuzzylite: σ = L and σ = R outputs (one output: both) */
	double ours[2]; /* fuzzy_eval --system */
	int split[2];
} point_t;

static point_t pts[MAX_POINTS];

/* Reads n lines of "X0 X1 Y [Y2]" from fuzzylite's FLD output into pts[].fl. */
static int read_fld(const char *path, int n, int two)
{
	FILE *f = fopen(path, "r");
	if (!f)
		return -1;
	char line[512];
	int i = 0;
	while (i < n && fgets(line, sizeof line, f)) {
		double a, b, y0, y1 = NAN;
		char s0[64], s1[64] = "nan";
		int k = sscanf(line, "%lf %lf %63s %63s", &a, &b, s0, s1);
		if (k < 3)
			continue; /* a header */
		y0 = strtod(s0, NULL);
		y1 = two ? strtod(s1, NULL) : y0;
		if (fabs(a - pts[i].x0) > 1e-6 || fabs(b - pts[i].x1) > 1e-6)
			break;
		pts[i].fl[0] = y0;
		pts[i].fl[1] = y1;
		i++;
	}
	fclose(f);
	return i == n ? 0 : -1;
}

/* fuzzy_eval --system FILE --rules on the grid, both sides, into pts[].ours and .split. */
static int run_ours(const char *file, int n)
{
	char in[700], out[700], cmd[3000];
	snprintf(in, sizeof in, "%s/ours.in", tmp_dir);
	snprintf(out, sizeof out, "%s/ours.out", tmp_dir);
	FILE *f = fopen(in, "w");
	if (!f)
		return -1;
	for (int i = 0; i < n; i++)
		fprintf(f, "%.9g %.9g L\n%.9g %.9g R\n", pts[i].x0, pts[i].x1, pts[i].x0, pts[i].x1);
	fclose(f);
	snprintf(cmd, sizeof cmd, "'%s/fuzzy_eval' --system '%s' --rules < '%s' > '%s'", bin_dir, file,
	         in, out);
	if (run(cmd))
		return -1;
	f = fopen(out, "r");
	if (!f)
		return -1;
	char line[512];
	int k = 0;
	while (k < 2 * n && fgets(line, sizeof line, f)) {
		point_t *p = &pts[k / 2];
		p->ours[k % 2] = strtod(line, NULL);
		p->split[k % 2] = strstr(line, " split") != NULL;
		k++;
	}
	fclose(f);
	return k == 2 * n ? 0 : -1;
}

/* fuzzylite's discretisation bound at one point: kinks of the aggregated set at most
 * 4 a term plus 2 a pair of neighbours, each changing the slope by at most twice the
 * steepest edge's; area A, centroid c, over [lo, hi]. */
static double fl_bound(const fzm_model_t *m, double area, double c)
{
	double lo = m->out.min, hi = m->out.max, dx = (hi - lo) / RESOLUTION, slope = 0;
	for (int i = 0; i < m->out.n_terms; i++) {
		const fzm_term_t *t = &m->out.terms[i];
		if (t->b > t->a)
			slope = fmax(slope, 1 / (t->b - t->a));
		if (t->d > t->c)
			slope = fmax(slope, 1 / (t->d - t->c));
	}
	double kinks = 6.0 * m->out.n_terms, e_area = kinks * 2 * slope * dx * dx / 8;
	double reach = fmax(fabs(lo), fabs(hi)) + dx + fabs(c);
	if (area <= e_area)
		return INFINITY;
	return e_area * reach / (area - e_area);
}

typedef struct {
	double worst, worst_bound, worst_fl, worst_engine;
	long compared, split, nothing, fl_beyond, engine_beyond;
} result_t;

/* Compares pts[] for system m (tables t): fuzzylite and ours against the exact result. */
static result_t compare(const fzm_model_t *m, const fzm_tables_t *t, int n)
{
	result_t r = { 0, 0, 0, 0, 0, 0, 0, 0, 0 };
	double span = m->out.max - m->out.min;
	for (int i = 0; i < n; i++)
		for (int s = 0; s < 2; s++) {
			point_t *p = &pts[i];
			if (p->split[s]) {
				r.split++;
				continue;
			}
			fuzzy_ref_info_t info;
			double x0 = fmin(fmax(p->x0, m->in[0].min), m->in[0].max) * t->units.in_scale[0];
			double x1 = fmin(fmax(p->x1, m->in[1].min), m->in[1].max) * t->units.in_scale[1];
			double exact = fuzzy_ref_eval_at(&t->sys, x0, x1, s, &info);
			if (info.area <= 0) { /* nothing fires: the default */
				int same = (isnan(p->fl[s]) && isnan(p->ours[s]) && isnan(m->out_default)) ||
				           (p->fl[s] == m->out_default && p->ours[s] == m->out_default);
				CHECK_MSG(same, "%s at (%g, %g): no rule fires, fuzzylite %g, ours %g, default %g",
				          m->name, p->x0, p->x1, p->fl[s], p->ours[s], m->out_default);
				r.nothing++;
				continue;
			}
			exact = exact / t->units.out_unit + t->units.out_offset;
			double bound = fl_bound(m, info.area / t->units.out_unit, exact) + 1e-9 * span;
			double e_fl = fabs(p->fl[s] - exact), e_ours = fabs(p->ours[s] - exact);
			r.compared++;
			r.worst = fmax(r.worst, fabs(p->fl[s] - p->ours[s]));
			r.worst_bound = fmax(r.worst_bound, bound);
			r.worst_fl = fmax(r.worst_fl, e_fl);
			r.worst_engine = fmax(r.worst_engine, e_ours);
			static int shown;
			if ((e_fl > bound || e_ours > ENGINE_TOLERANCE * span) && shown++ < 5)
				printf("  %s at (%g, %g) σ=%c: exact %.6f, fuzzylite %.6f (bound %.6f), ours %.6f\n",
				       m->name, p->x0, p->x1, s ? 'R' : 'L', exact, p->fl[s], bound, p->ours[s]);
			r.fl_beyond += e_fl > bound;
			r.engine_beyond += e_ours > ENGINE_TOLERANCE * span;
		}
	return r;
}

/* The grid: n0 x n1 points over the inputs' ranges, off the breakpoints' round numbers. */
static int make_grid(const fzm_model_t *m, int n0, int n1, const char *fld)
{
	FILE *f = fopen(fld, "w");
	if (!f)
		return -1;
	fprintf(f, "%s %s\n", m->in[0].name, m->in[1].name);
	int n = 0;
	for (int i = 0; i < n0; i++)
		for (int j = 0; j < n1; j++) {
			point_t *p = &pts[n++];
			p->x0 = m->in[0].min +
			        (m->in[0].max - m->in[0].min) * (i + 0.37 * (i % 3) / 3.0) / (n0 - 1);
			p->x1 = m->in[1].min +
			        (m->in[1].max - m->in[1].min) * (j + 0.29 * (j % 4) / 4.0) / (n1 - 1);
			p->x0 = fmin(p->x0, m->in[0].max);
			p->x1 = fmin(p->x1, m->in[1].max);
			fprintf(f, "%.9g %.9g\n", p->x0, p->x1);
		}
	fclose(f);
	return n;
}

/* One system: `file` is what fuzzy_eval reads, `fl_file` what fuzzylite reads (its format
 * fl_fmt); patch: set fuzzylite's resolution in its FLL conversion of fl_file. */
static result_t conform(const fzm_model_t *m, const char *file, const char *fl_file,
                        const char *fl_fmt, int n0, int n1)
{
	result_t none = { 0, 0, 0, 0, 0, 0, 0, 0, 0 };
	int failures = testlib_current_failures();
	char fld[700], fll[700], out[700], cmd[6000];
	snprintf(fld, sizeof fld, "%s/grid.fld", tmp_dir);
	snprintf(fll, sizeof fll, "%s/fuzzylite.fll", tmp_dir);
	snprintf(out, sizeof out, "%s/fuzzylite.fld", tmp_dir);
	int n = make_grid(m, n0, n1, fld);
	/* fuzzylite reads the file, writes it as FLL; its centroid's resolution pinned. */
	snprintf(cmd, sizeof cmd,
	         "fuzzylite -i '%s' -if %s -of fll -o '%s' && sed -i 's/defuzzifier: Centroid [0-9]*/"
	         "defuzzifier: Centroid %d/' '%s' && fuzzylite -i '%s' -if fll -of fld -d '%s' -o '%s' "
	         "-decimals 9 -dheader false",
	         fl_file, fl_fmt, fll, RESOLUTION, fll, fll, fld, out);
	if (n < 0 || run(cmd))
		return none;
	CHECK(read_fld(out, n, m->side_rule) == 0);
	CHECK(run_ours(file, n) == 0);
	if (testlib_current_failures() > failures)
		return none;
	fzm_units_t u;
	fzm_tables_t *t = malloc(sizeof *t);
	fzm_error_t err;
	CHECK(t && fzm_choose_units(m, NULL, &u, &err) == 0 && fzm_to_tables(m, &u, t, &err) == 0);
	result_t r = none;
	if (t && testlib_current_failures() == failures)
		r = compare(m, t, n);
	free(t);
	return r;
}

static void report(const char *what, const result_t *r)
{
	printf("  %-26s %4ld points: |fuzzylite - fuzzy_eval| <= %.6f; vs exact: fuzzylite %.6f "
	       "(its bound up to %.6f), fuzzy_eval %.6f; %ld split, %ld no rule\n",
	       what, r->compared, r->worst, r->worst_fl, r->worst_bound, r->worst_engine, r->split,
	       r->nothing);
	CHECK_MSG(r->fl_beyond == 0, "%s: fuzzylite beyond its discretisation bound at %ld points",
	          what, r->fl_beyond);
	CHECK_MSG(r->engine_beyond == 0, "%s: the engine beyond %g of the span at %ld points", what,
	          ENGINE_TOLERANCE, r->engine_beyond);
	CHECK(r->compared > 500);
}

TEST(test_fuzzy_fuzzylite_is_installed)
{
	CHECK_MSG(system("fuzzylite > /dev/null 2>&1; command -v fuzzylite > /dev/null") == 0,
	          "fuzzylite not found: make test installs it (tools/ensure-deps.sh --with-fuzz)");
	CHECK(setup() == 0);
}

TEST(test_fuzzy_fuzzylite_paper)
{
	if (setup())
		return;
	static fzm_model_t m;
	fzm_paper_model(&m);
	char file[700];
	snprintf(file, sizeof file, "%s/paper.fll", tmp_dir);
	FILE *f = fopen(file, "w");
	CHECK(f && fzm_write(&m, FZM_FLL, f) == 0);
	if (f)
		fclose(f);
	result_t r = conform(&m, file, file, "fll", 41, 37);
	report("paper (exported FLL)", &r);
	CHECK(r.split > 0);
}

static void sample(const char *name, const char *fmt)
{
	if (setup())
		return;
	char orig[700], file[700];
	snprintf(orig, sizeof orig, "test/host/fuzzy_systems/%s.%s", name, fmt);
	static fzm_model_t m;
	fzm_error_t err;
	CHECK_MSG(fzm_read_file(&m, orig, &err) == 0, "%s", err.msg);
	if (testlib_current_failures())
		return;
	snprintf(file, sizeof file, "%s/%s.fll", tmp_dir, name);
	FILE *f = fopen(file, "w");
	CHECK(f && fzm_write(&m, FZM_FLL, f) == 0);
	if (f)
		fclose(f);
	char what[100];
	snprintf(what, sizeof what, "%s (exported FLL)", name);
	result_t r = conform(&m, file, file, "fll", 37, 35);
	report(what, &r);
	snprintf(what, sizeof what, "%s (its %s, as read)", name, fmt);
	r = conform(&m, orig, orig, fmt, 23, 21);
	report(what, &r);
}

TEST(test_fuzzy_fuzzylite_dimmer_fll)
{
	sample("dimmer", "fll");
}

TEST(test_fuzzy_fuzzylite_heater_fis)
{
	sample("heater", "fis");
}

TEST(test_fuzzy_fuzzylite_speed_fcl)
{
	sample("speed", "fcl");
}
