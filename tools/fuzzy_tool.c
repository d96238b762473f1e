/*
 * fuzzy_tool: a fuzzy designer's files to the engine's flash tables and back, and pictures.
 *
 *   fuzzy_tool import FILE.fll|.fis|.fcl -o FILE.c [--name SYMBOL] [--firmware]
 *                     [--in-scale S0,S1] [--out-unit K] [--out-scale N]
 *       writes the engine's tables as C (checked by fuzzy_init(), here and at boot). Anything
 *       the engine cannot do exactly is refused with FILE:LINE and the reason. --firmware: the
 *       robot's units (d in cm to 1/8 mm, α in degrees to 0.01°, θ in degrees to 0.01°, the
 *       symbol fuzzy_obstacle_system), as `make FUZZY_SYSTEM=FILE` builds it.
 *   fuzzy_tool export --fll|--fis|--fcl [FILE] [--system IN] [--resolution N]
 *       writes the built-in controller (or the one imported from IN) in a designer's format,
 *       to FILE or stdout. The side rule becomes two outputs, NAME_L and NAME_R.
 *   fuzzy_tool plot --svg FILE [--system IN] [--only membership|surface]
 *       membership functions and control surfaces as one SVG picture.
 * Exit status: 0 done, 1 refused or failed (the reason on stderr), 2 usage.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fuzzy_model.h"
#include "fuzzy_plot.h"

static int usage(void)
{
	fprintf(stderr,
	        "usage: fuzzy_tool import FILE.fll|.fis|.fcl -o FILE.c [--name SYMBOL] [--firmware]\n"
	        "                         [--in-scale S0,S1] [--out-unit K] [--out-scale N]\n"
	        "       fuzzy_tool export --fll|--fis|--fcl [FILE] [--system IN] [--resolution N]\n"
	        "       fuzzy_tool plot --svg FILE [--system IN] [--only membership|surface]\n");
	return 2;
}

/* A positive number from an option's argument; 0 on error. */
static double positive(const char *s)
{
	char *end;
	double v = strtod(s, &end);
	return (end != s && *end == '\0' && v > 0 && v < 1e9) ? v : 0;
}

/* The robot's units, and the navigation's expectations of the α input. */
static int check_firmware_model(const fzm_model_t *m, const fzm_tables_t *t, fzm_error_t *err)
{
	const fuzzy_input_t *a = &t->sys.in[1];
	if (a->n_terms <= FUZZY_ZE)
		return fzm_fail(err, m->file, m->in[1].line,
		                "input '%s' has %d terms: the navigation "
		                "reads the ZE band from the azimuth's term %d (NB NM NS ZE ...)",
		                m->in[1].name, a->n_terms, FUZZY_ZE + 1);
	const fuzzy_in_term_t *ze = &a->terms[FUZZY_ZE];
	if (!(ze->a < 0 && ze->b <= 0 && ze->c >= 0 && ze->d > 0))
		return fzm_fail(err, m->file, m->in[1].line,
		                "input '%s': its term %d must contain 0 "
		                "inside its core (the navigation's ZE band)",
		                m->in[1].name, FUZZY_ZE + 1);
	return 0;
}

static int do_import(int argc, char **argv)
{
	const char *in = NULL, *out_path = NULL, *symbol = "fuzzy_imported_system";
	fzm_units_t fixed = { { 0, 0 }, 0, 0, 0 };
	int firmware = 0;
	for (int i = 0; i < argc; i++) {
		if (!strcmp(argv[i], "-o") && i + 1 < argc)
			out_path = argv[++i];
		else if (!strcmp(argv[i], "--name") && i + 1 < argc)
			symbol = argv[++i];
		else if (!strcmp(argv[i], "--firmware"))
			firmware = 1;
		else if (!strcmp(argv[i], "--in-scale") && i + 1 < argc) {
			char *comma = strchr(argv[++i], ',');
			if (!comma)
				return usage();
			*comma = '\0';
			fixed.in_scale[0] = positive(argv[i]);
			fixed.in_scale[1] = positive(comma + 1);
			if (!fixed.in_scale[0] || !fixed.in_scale[1])
				return usage();
		} else if (!strcmp(argv[i], "--out-unit") && i + 1 < argc) {
			if (!(fixed.out_unit = positive(argv[++i])))
				return usage();
		} else if (!strcmp(argv[i], "--out-scale") && i + 1 < argc) {
			double s = positive(argv[++i]);
			if (!s || s != (unsigned)s)
				return usage();
			fixed.out_scale = (unsigned)s;
		} else if (argv[i][0] != '-' && !in)
			in = argv[i];
		else
			return usage();
	}
	if (!in || !out_path)
		return usage();
	if (firmware) {
		fixed = fzm_paper_units;
		symbol = "fuzzy_obstacle_system";
	}
	static fzm_model_t m;
	static fzm_tables_t t;
	fzm_error_t err;
	fzm_units_t u;
	if (fzm_read_file(&m, in, &err) || fzm_choose_units(&m, &fixed, &u, &err) ||
	    fzm_to_tables(&m, &u, &t, &err) || (firmware && check_firmware_model(&m, &t, &err))) {
		fprintf(stderr, "fuzzy_tool: %s\n", err.msg);
		return 1;
	}
	FILE *f = fopen(out_path, "w");
	if (!f) {
		fprintf(stderr, "fuzzy_tool: cannot write %s\n", out_path);
		return 1;
	}
	int rc = fzm_write_c(&m, &t, symbol, f);
	if (fclose(f) || rc) {
		fprintf(stderr, "fuzzy_tool: write error on %s\n", out_path);
		remove(out_path);
		return 1;
	}
	return 0;
}

/* The built-in model, or the one read from path; with its tables. */
static int load(const char *path, fzm_model_t *m, fzm_tables_t *t)
{
	fzm_error_t err;
	fzm_units_t u;
	if (!path) {
		fzm_paper_model(m);
		u = fzm_paper_units;
	} else if (fzm_read_file(m, path, &err) || fzm_choose_units(m, NULL, &u, &err)) {
		fprintf(stderr, "fuzzy_tool: %s\n", err.msg);
		return -1;
	}
	if (fzm_to_tables(m, &u, t, &err)) {
		fprintf(stderr, "fuzzy_tool: %s\n", err.msg);
		return -1;
	}
	return 0;
}

static int do_export(int argc, char **argv)
{
	int fmt = -1;
	const char *out_path = NULL, *system = NULL;
	for (int i = 0; i < argc; i++) {
		if (!strcmp(argv[i], "--fll"))
			fmt = FZM_FLL;
		else if (!strcmp(argv[i], "--fis"))
			fmt = FZM_FIS;
		else if (!strcmp(argv[i], "--fcl"))
			fmt = FZM_FCL;
		else if (!strcmp(argv[i], "--system") && i + 1 < argc)
			system = argv[++i];
		else if (!strcmp(argv[i], "--resolution") && i + 1 < argc) {
			double r = positive(argv[++i]);
			if (!r || r != (int)r)
				return usage();
			fzm_fll_resolution = (int)r;
		} else if (argv[i][0] != '-' && !out_path)
			out_path = argv[i];
		else
			return usage();
	}
	if (fmt < 0)
		return usage();
	static fzm_model_t m;
	static fzm_tables_t t;
	if (load(system, &m, &t))
		return 1;
	FILE *f = out_path ? fopen(out_path, "w") : stdout;
	if (!f) {
		fprintf(stderr, "fuzzy_tool: cannot write %s\n", out_path);
		return 1;
	}
	int rc = fzm_write(&m, (fzm_format_t)fmt, f);
	if ((out_path && fclose(f)) || rc) {
		fprintf(stderr, "fuzzy_tool: write error\n");
		return 1;
	}
	return 0;
}

static int do_plot(int argc, char **argv)
{
	const char *out_path = NULL, *system = NULL;
	int parts = FZM_PLOT_ALL;
	for (int i = 0; i < argc; i++) {
		if (!strcmp(argv[i], "--svg") && i + 1 < argc)
			out_path = argv[++i];
		else if (!strcmp(argv[i], "--system") && i + 1 < argc)
			system = argv[++i];
		else if (!strcmp(argv[i], "--only") && i + 1 < argc) {
			i++;
			if (!strcmp(argv[i], "membership"))
				parts = FZM_PLOT_MEMBERSHIP;
			else if (!strcmp(argv[i], "surface"))
				parts = FZM_PLOT_SURFACE;
			else
				return usage();
		} else
			return usage();
	}
	if (!out_path)
		return usage();
	static fzm_model_t m;
	static fzm_tables_t t;
	if (load(system, &m, &t))
		return 1;
	FILE *f = fopen(out_path, "w");
	if (!f) {
		fprintf(stderr, "fuzzy_tool: cannot write %s\n", out_path);
		return 1;
	}
	int rc = fzm_plot_svg(&m, &t, parts, f);
	if (fclose(f) || rc) {
		fprintf(stderr, "fuzzy_tool: write error on %s\n", out_path);
		return 1;
	}
	return 0;
}

int main(int argc, char **argv)
{
	if (argc < 2)
		return usage();
	if (!strcmp(argv[1], "import"))
		return do_import(argc - 2, argv + 2);
	if (!strcmp(argv[1], "export"))
		return do_export(argc - 2, argv + 2);
	if (!strcmp(argv[1], "plot"))
		return do_plot(argc - 2, argv + 2);
	return usage();
}
