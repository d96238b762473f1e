/*
 * fuzzy_eval: the firmware's own fuzzy engine on the host (an interface outside tools rely on).
 *
 *   fuzzy_eval            reads lines "D ALPHA SIDE" (cm, degrees, L or R) on stdin and
 *                         prints θ in degrees, one line each. A line it cannot read prints
 *                         "nan" (so outputs stay aligned with inputs), is named on stderr,
 *                         and makes the exit status 1.
 *   fuzzy_eval --surface  prints the control surface θ(d, α) for both sides.
 *   fuzzy_eval --rules    also prints, per input line, the fired rules and their strengths.
 *   fuzzy_eval --system FILE.fll|.fis|.fcl
 *                         the controller imported from FILE (as fuzzy_tool import reads it)
 *                         instead of the built-in one: lines "IN0 IN1 SIDE" in the file's
 *                         units, the output in its units ("nan" where no rule fires and the
 *                         file has no default). SIDE matters only to a side pair.
 *
 * Inputs are quantised to the engine's units: for the built-in controller d to 1/8 mm and α
 * to centidegrees; for an imported one, the units fuzzy_tool import chooses.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fuzzy.h"
#include "fuzzy_model.h"

static fuzzy_engine_t engine;
static fzm_model_t model; /* with --system */
static fzm_tables_t tables;
static int imported, decimals = 2;

static int parse_line(const char *line, double *d, double *alpha, int *side)
{
	char *end;
	errno = 0;
	*d = strtod(line, &end);
	if (end == line || errno == ERANGE || !isfinite(*d))
		return -1;
	line = end;
	*alpha = strtod(line, &end);
	if (end == line || errno == ERANGE || !isfinite(*alpha))
		return -1;
	line = end + strspn(end, " \t");
	if ((line[0] == 'L' || line[0] == 'l'))
		*side = FUZZY_SIDE_L;
	else if (line[0] == 'R' || line[0] == 'r')
		*side = FUZZY_SIDE_R;
	else
		return -1;
	line += 1 + strspn(line + 1, " \t\r\n");
	return *line == '\0' ? 0 : -1;
}

static void print_surface(void)
{
	static const int ds[] = { 0, 10, 20, 30, 40, 50, 60, 70, 80, 90, 100, 150, 200, 300, 400 };
	for (int side = FUZZY_SIDE_L; side <= FUZZY_SIDE_R; side++) {
		printf("θ (degrees) for side σ = %s: rows d (cm), columns α (degrees)\n",
		       side == FUZZY_SIDE_L ? "L (pass with θ > 0)" : "R (pass with θ < 0)");
		printf("  d\\α ");
		for (int a = -90; a <= 90; a += 10)
			printf("%6d", a);
		printf("\n");
		for (size_t i = 0; i < sizeof ds / sizeof ds[0]; i++) {
			printf("%5d ", ds[i]);
			for (int a = -90; a <= 90; a += 10) {
				fuzzy_result_t r;
				fuzzy_eval(&engine, (int16_t)(ds[i] * FUZZY_D_PER_CM), (int16_t)(a * 100),
				           (uint8_t)side, &r);
				printf("%6.1f", r.out / 100.0);
			}
			printf("\n");
		}
		printf("\n");
	}
}

/* Reads the controller of --system: its tables, and the decimals its resolution needs. */
static int import_system(const char *path)
{
	fzm_error_t err;
	fzm_units_t u;
	if (fzm_read_file(&model, path, &err) || fzm_choose_units(&model, NULL, &u, &err) ||
	    fzm_to_tables(&model, &u, &tables, &err)) {
		fprintf(stderr, "fuzzy_eval: %s\n", err.msg);
		return -1;
	}
	double step = 1.0 / (u.out_unit * u.out_scale);
	for (decimals = 0; decimals < 9 && step < 0.99 * pow(10, -decimals); decimals++)
		;
	imported = 1;
	return 0;
}

int main(int argc, char **argv)
{
	int show_rules = 0, surface = 0;
	fuzzy_status_t st = fuzzy_init(&engine, &fuzzy_obstacle_system);
	if (st != FUZZY_OK) {
		fprintf(stderr, "fuzzy_eval: the rule tables are malformed (fuzzy_status %d)\n", st);
		return 2;
	}
	for (int i = 1; i < argc; i++) {
		if (strcmp(argv[i], "--surface") == 0) {
			surface = 1;
		} else if (strcmp(argv[i], "--rules") == 0) {
			show_rules = 1;
		} else if (strcmp(argv[i], "--system") == 0 && i + 1 < argc && !imported) {
			if (import_system(argv[++i]))
				return 2;
		} else {
			fprintf(stderr,
			        "usage: fuzzy_eval [--surface | --rules] [--system FILE] < lines of \"D ALPHA SIDE\"\n");
			return 2;
		}
	}
	if (surface && imported) {
		fprintf(stderr,
		        "fuzzy_eval: --surface is for the built-in controller (fuzzy_tool plot draws any)\n");
		return 2;
	}
	if (surface) {
		print_surface();
		return 0;
	}

	char line[256];
	int status = 0;
	long lineno = 0;
	while (fgets(line, sizeof line, stdin)) {
		lineno++;
		size_t len = strlen(line);
		if (len == sizeof line - 1 && line[len - 1] != '\n') {
			int c;
			while ((c = getchar()) != '\n' && c != EOF)
				; /* discard the rest of an over-long line */
			fprintf(stderr, "fuzzy_eval: line %ld: too long\n", lineno);
			puts("nan");
			status = 1;
			continue;
		}
		double d, alpha;
		int side;
		if (parse_line(line, &d, &alpha, &side) != 0) {
			fprintf(stderr, "fuzzy_eval: line %ld: expected \"D ALPHA SIDE\" (SIDE L or R)\n",
			        lineno);
			puts("nan");
			status = 1;
			continue;
		}
		fuzzy_result_t r;
		double out;
		if (imported) {
			out = fzm_eval(&tables, &model, d, alpha, side, &r);
		} else {
			fuzzy_eval(&engine, fzm_quantise(d, 0, 400, FUZZY_D_PER_CM),
			           fzm_quantise(alpha, -90, 90, 100), (uint8_t)side, &r);
			out = r.out / 100.0;
		}
		if (isnan(out))
			printf("nan");
		else
			printf("%.*f", decimals, out);
		if (show_rules) {
			for (int i = 0; i < r.n_fired; i++)
				printf(" r%d=%.4f", r.fired[i].number, r.fired[i].strength / 32768.0);
			printf("%s", (r.flags & FUZZY_FLAG_SPLIT) ? " split" : "");
		}
		printf("\n");
	}
	return status;
}
