/*
 * Host tests of the designer's workflow (tools/lib, tools/fuzzy_tool, fuzzy_eval --system):
 * export then import gives the identical tables in every format; the generated C compiles
 * to them; what the engine cannot do is refused with file:line and the reason; the
 * committed pictures are what the tool draws today.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fuzzy_model.h"
#include "fuzzy_plot.h"
#include "testlib.h"

static const char *const samples[] = {
	"test/host/fuzzy_systems/dimmer.fll",
	"test/host/fuzzy_systems/heater.fis",
	"test/host/fuzzy_systems/speed.fcl",
};
static const char *const format_names[] = { "FLL", "FIS", "FCL" };

/* Field by field: the two systems' tables are identical. */
static int same_tables(const fuzzy_system_t *a, const fuzzy_system_t *b)
{
	for (int v = 0; v < 2; v++) {
		if (a->in[v].n_terms != b->in[v].n_terms || a->in[v].min != b->in[v].min ||
		    a->in[v].max != b->in[v].max ||
		    memcmp(a->in[v].terms, b->in[v].terms, a->in[v].n_terms * sizeof a->in[v].terms[0]))
			return 0;
	}
	if (a->out.n_terms != b->out.n_terms || a->out.min != b->out.min || a->out.max != b->out.max ||
	    a->out.scale != b->out.scale || a->out.mamdani_only != b->out.mamdani_only ||
	    memcmp(a->out.terms, b->out.terms, a->out.n_terms * sizeof a->out.terms[0]))
		return 0;
	return memcmp(a->rules, b->rules,
	              (size_t)a->in[0].n_terms * a->in[1].n_terms * sizeof a->rules[0]) == 0;
}

/* m written in fmt and read back into *back. 0 or -1. */
static int through(const fzm_model_t *m, fzm_format_t fmt, fzm_model_t *back, fzm_error_t *err)
{
	char *text = NULL;
	size_t len = 0;
	FILE *f = open_memstream(&text, &len);
	if (!f || fzm_write(m, fmt, f)) {
		if (f)
			fclose(f);
		free(text);
		return fzm_fail(err, "memory", 0, "write failed");
	}
	fclose(f);
	int rc = fzm_read(back, fmt, text, "exported", err);
	free(text);
	return rc;
}

TEST(test_fuzzy_tool_round_trip_of_the_paper)
{
	static fzm_model_t m, back;
	static fzm_tables_t t;
	fzm_paper_model(&m);
	for (int fmt = 0; fmt < 3; fmt++) {
		fzm_error_t err;
		CHECK_MSG(through(&m, (fzm_format_t)fmt, &back, &err) == 0, "%s: %s", format_names[fmt],
		          err.msg);
		CHECK_MSG(fzm_to_tables(&back, &fzm_paper_units, &t, &err) == 0, "%s: %s",
		          format_names[fmt], err.msg);
		if (testlib_current_failures())
			return;
		CHECK_MSG(same_tables(&t.sys, &fuzzy_obstacle_system), "%s: tables differ",
		          format_names[fmt]);
		CHECK(back.side_rule == 1 && back.n_rules == 21);
		CHECK(!strcmp(back.out.name, "deflection") && !strcmp(back.in[0].terms[1].name, "MIDDLE"));
		/* Rule numbers survive: the paper's rule 18 is NEAR x ZE, PB for L, NB for R. */
		CHECK(back.cell[FUZZY_D_NEAR][FUZZY_ZE].number == 18);
		CHECK(back.cell[FUZZY_D_NEAR][FUZZY_ZE].term[FUZZY_SIDE_L] == FUZZY_PB);
		CHECK(back.cell[FUZZY_D_NEAR][FUZZY_ZE].term[FUZZY_SIDE_R] == FUZZY_NB);
	}
}

TEST(test_fuzzy_tool_round_trip_of_other_systems)
{
	static fzm_model_t m, back;
	static fzm_tables_t t1, t2;
	for (size_t i = 0; i < sizeof samples / sizeof samples[0]; i++) {
		fzm_error_t err;
		fzm_units_t u1, u2;
		CHECK_MSG(fzm_read_file(&m, samples[i], &err) == 0 &&
		                  fzm_choose_units(&m, NULL, &u1, &err) == 0 &&
		                  fzm_to_tables(&m, &u1, &t1, &err) == 0,
		          "%s", err.msg);
		if (testlib_current_failures())
			return;
		CHECK(m.side_rule == 0 && t1.sys.out.mamdani_only == 1);
		for (int fmt = 0; fmt < 3; fmt++) {
			CHECK_MSG(through(&m, (fzm_format_t)fmt, &back, &err) == 0 &&
			                  fzm_choose_units(&back, NULL, &u2, &err) == 0 &&
			                  fzm_to_tables(&back, &u2, &t2, &err) == 0,
			          "%s as %s: %s", samples[i], format_names[fmt], err.msg);
			CHECK_MSG(same_tables(&t1.sys, &t2.sys) && !memcmp(&u1, &u2, sizeof u1),
			          "%s as %s: tables differ", samples[i], format_names[fmt]);
		}
	}
}

/* The C that fuzzy_tool import writes, compiled with the host compiler beside a checker
 * that compares it with the built-in tables (linked from this build's librobot.a). */
TEST(test_fuzzy_tool_generated_c_is_the_builtin_system)
{
	char dir[512];
	ssize_t n = readlink("/proc/self/exe", dir, sizeof dir - 1);
	CHECK(n > 0);
	if (n <= 0)
		return;
	dir[n] = '\0';
	*strrchr(dir, '/') = '\0';
	char c_path[600], main_path[600], exe[600], cmd[3000];
	snprintf(c_path, sizeof c_path, "%s/fuzzy-tool-test-system.c", dir);
	snprintf(main_path, sizeof main_path, "%s/fuzzy-tool-test-main.c", dir);
	snprintf(exe, sizeof exe, "%s/fuzzy-tool-test-check", dir);
	static fzm_model_t m;
	static fzm_tables_t t;
	fzm_error_t err;
	fzm_paper_model(&m);
	CHECK(fzm_to_tables(&m, &fzm_paper_units, &t, &err) == 0);
	FILE *f = fopen(c_path, "w");
	CHECK(f && fzm_write_c(&m, &t, "fuzzy_check_system", f) == 0);
	if (f)
		fclose(f);
	f = fopen(main_path, "w");
	CHECK(f != NULL);
	if (!f)
		return;
	fputs("#include <string.h>\n#include \"fuzzy.h\"\nextern const fuzzy_system_t fuzzy_check_system;\n"
	      "int main(void)\n{\n\tconst fuzzy_system_t *a = &fuzzy_check_system, *b = &fuzzy_obstacle_system;\n"
	      "\tfuzzy_engine_t e;\n\tif (fuzzy_init(&e, a) != FUZZY_OK) return 3;\n"
	      "\tfor (int v = 0; v < 2; v++)\n"
	      "\t\tif (a->in[v].n_terms != b->in[v].n_terms || a->in[v].min != b->in[v].min ||\n"
	      "\t\t    a->in[v].max != b->in[v].max || memcmp(a->in[v].terms, b->in[v].terms,\n"
	      "\t\t    a->in[v].n_terms * sizeof *a->in[v].terms)) return 1;\n"
	      "\tif (memcmp(&a->out.n_terms, &b->out.n_terms, 1) || a->out.min != b->out.min ||\n"
	      "\t    a->out.max != b->out.max || a->out.scale != b->out.scale ||\n"
	      "\t    a->out.mamdani_only != b->out.mamdani_only ||\n"
	      "\t    memcmp(a->out.terms, b->out.terms, a->out.n_terms * sizeof *a->out.terms) ||\n"
	      "\t    memcmp(a->rules, b->rules, 21 * sizeof *a->rules)) return 2;\n\treturn 0;\n}\n",
	      f);
	fclose(f);
	snprintf(
			cmd, sizeof cmd,
			"cc -std=gnu99 -Wall -Wextra -Werror -Iinclude '%s' '%s' '%s/librobot.a' -o '%s' && '%s'",
			c_path, main_path, dir, exe, exe);
	CHECK_MSG(system(cmd) == 0, "the generated C does not compile to the built-in tables: %s", cmd);
	/* And for the AVR, where its tables go to flash (make FUZZY_SYSTEM=...). */
	snprintf(
			cmd, sizeof cmd,
			"avr-gcc -mmcu=atmega128 -std=gnu99 -Os -Wall -Wextra -Werror -Iinclude -c '%s' -o '%s.avr.o'",
			c_path, exe);
	CHECK_MSG(system(cmd) == 0, "the generated C does not compile for the AVR: %s", cmd);
}

/* ---- Refusals: file:line and the reason ---------------------------------------------- */

static const char fll_head[] =
		"Engine: e\n"                                                     /* 1 */
		"InputVariable: x\n  range: 0 10\n"                               /* 2-3 */
		"  term: LO Triangle 0 0 5\n  term: HI Triangle 5 10 10\n"        /* 4-5 */
		"InputVariable: y\n  range: 0 10\n"                               /* 6-7 */
		"  term: LO Triangle 0 0 8\n  term: HI Triangle 2 10 10\n"        /* 8-9 */
		"OutputVariable: z\n  range: 0 10\n  defuzzifier: Centroid 100\n" /* 10-12 */
		"  term: A Triangle 0 0 6\n  term: B Triangle 4 10 10\n"          /* 13-14 */
		"RuleBlock: r\n  conjunction: Minimum\n  implication: Minimum\n"; /* 15-17 */

typedef struct {
	fzm_format_t fmt;
	const char *text; /* appended to fll_head for FLL when head = 1 */
	int head;
	int line;        /* expected in the message (0: none) */
	const char *why; /* expected substring */
} refusal_t;

static const refusal_t refusals[] = {
	{ FZM_FLL, "  rule: if x is LO or y is HI then z is A\n", 1, 18, "'or'" },
	{ FZM_FLL, "  rule: if x is very LO and y is HI then z is A\n", 1, 18, "hedge 'very'" },
	{ FZM_FLL, "  rule: if x is LO and y is HI then z is A with 0.5\n", 1, 18, "weight 0.5" },
	{ FZM_FLL, "  rule: if x is LO then z is A\n", 1, 18, "one input" },
	{ FZM_FLL, "  rule: if x is LO and y is MID then z is A\n", 1, 18, "no term 'MID'" },
	{ FZM_FLL,
	  "  rule: if x is LO and y is HI then z is A\n  rule: if y is HI and x is LO then z is B\n", 1,
	  19, "a second rule for the cell of line 18" },
	{ FZM_FLL, "  activation: Highest\n", 1, 18, "activation Highest" },
	{ FZM_FLL, "  conjunction: AlgebraicProduct\n", 1, 18, "conjunction AlgebraicProduct" },
	{ FZM_FLL, "InputVariable: w\n", 1, 18, "a third input" },
	{ FZM_FLL, "Engine: e\nInputVariable: x\n  range: 0 10\n  term: G Gaussian 5 1\n", 0, 4,
	  "Gaussian" },
	{ FZM_FLL, "Engine: e\nInputVariable: x\n  range: 0 10\n  term: T Triangle 0 5 10 0.5\n", 0, 4,
	  "height 0.5" },
	{ FZM_FLL,
	  "Engine: e\nInputVariable: x\n  range: 0 10\n  term: A Triangle 0 2 6\n  term: B Triangle 1 4 8\n"
	  "  term: C Triangle 3 6 9\nInputVariable: y\n  range: 0 1\n  term: Y Triangle 0 0 1\n"
	  "OutputVariable: z\n  range: 0 10\n  term: Z Triangle 0 5 10\nRuleBlock:\n"
	  "  rule: if x is A and y is Y then z is Z\n",
	  0, 6, "beyond its neighbours" },
	{ FZM_FLL,
	  "Engine: e\nInputVariable: x\n  range: 0 10\n  term: A Triangle 0 0 10\nInputVariable: y\n"
	  "  range: 0 1\n  term: Y Triangle 0 0 1\nOutputVariable: z\n  range: -1 1\n"
	  "  defuzzifier: Bisector 100\n",
	  0, 10, "defuzzifier Bisector" },
	{ FZM_FLL,
	  "Engine: e\nInputVariable: x\n  range: 0 10\n  term: A Triangle 0 0 10\nInputVariable: y\n"
	  "  range: 0 1\n  term: Y Triangle 0 0 1\nOutputVariable: z\n  range: -1 1\n  term: N Triangle -1 -1 0\n"
	  "  term: P Triangle 0 1 1\nOutputVariable: z2\n  range: -1 1\n  term: N Triangle -1 -1 0\n",
	  0, 12, "different terms" },
	{ FZM_FLL,
	  "Engine: e\nInputVariable: x\n  range: 0 10\n  term: A Triangle 0 0 10\nInputVariable: y\n"
	  "  range: 0 1\n  term: Y Triangle 0 0 1\nOutputVariable: z_L\n  range: -1 1\n"
	  "  term: ZE Triangle -0.5 0 0.5\nOutputVariable: z_R\n  range: -1 1\n  term: ZE Triangle -0.5 0 0.5\n"
	  "RuleBlock:\n  rule: if x is A and y is Y then z_L is ZE and z_R is ZE\n",
	  0, 15, "across 0" },
	{ FZM_FLL,
	  "Engine: e\nInputVariable: x\n  range: 0 10\n  term: A Triangle 0 0 10\nInputVariable: y\n"
	  "  range: 0 1\n  term: Y Triangle 0 0 1\nOutputVariable: z\n  range: 0 1000\n"
	  "  term: Z Triangle 0 0.3 1000\nRuleBlock:\n  rule: if x is A and y is Y then z is Z\n",
	  0, 8, "no unit makes" },
	{ FZM_FLL,
	  "Engine: e\nInputVariable: x\n  range: 0 10\n  term: A Triangle 0 0 20\n"
	  "InputVariable: y\n  range: 0 1\n  term: Y Triangle 0 0 1\nOutputVariable: z\n  range: 0 1\n"
	  "  term: Z Triangle 0 0 1\nRuleBlock:\n  rule: if x is A and y is Y then z is Z\n",
	  0, 4, "outside the range" },
	{ FZM_FLL, "Engine: e\ngarbage\n", 0, 2, "expected 'key: value'" },
	{ FZM_FLL,
	  "Engine: e\nInputVariable: x\n  range: 0 10\n  term: A Triangle 0 5 10\n"
	  "  term: B Triangle 0 5 10\nInputVariable: y\n  range: 0 1\n  term: Y Triangle 0 0 1\n"
	  "OutputVariable: z\n  range: 0 1\n  term: Z Triangle 0 0 1\nRuleBlock:\n"
	  "  rule: if x is A and y is Y then z is Z\n",
	  0, 5, "the same shape" },
	{ FZM_FIS, "[System]\nType='sugeno'\n", 0, 2, "the engine is Mamdani" },
	{ FZM_FIS,
	  "[System]\nType='mamdani'\n[Input1]\nName='x'\nRange=[0 1]\nMF1='A':'gaussmf',[0.1 0.5]\n", 0,
	  6, "gaussmf" },
	{ FZM_FIS,
	  "[System]\n[Input1]\nName='x'\nRange=[0 1]\nMF1='A':'trimf',[0 0 1]\n[Input2]\nName='y'\n"
	  "Range=[0 1]\nMF1='B':'trimf',[0 0 1]\n[Output1]\nName='z'\nRange=[0 1]\nMF1='C':'trimf',[0 0 1]\n"
	  "[Rules]\n1 1, 1 (1) : 2\n",
	  0, 15, "connective 2" },
	{ FZM_FIS,
	  "[System]\n[Input1]\nName='x'\nRange=[0 1]\nMF1='A':'trimf',[0 0 1]\n[Input2]\nName='y'\n"
	  "Range=[0 1]\nMF1='B':'trimf',[0 0 1]\n[Output1]\nName='z'\nRange=[0 1]\nMF1='C':'trimf',[0 0 1]\n"
	  "[Rules]\n-1 1, 1 (1) : 1\n",
	  0, 15, "'not'" },
	{ FZM_FIS, "[System]\n[Input1]\nName='x'\nRange=[0 1]\nMF1='indeed':'trimf',[0 0 1]\n", 0, 5,
	  "name 'indeed' is a word of the rules" },
	{ FZM_FCL,
	  "FUNCTION_BLOCK f\nVAR_INPUT\n x : REAL;\nEND_VAR\nFUZZIFY x\n RANGE := (0 .. 1);\n"
	  " TERM S := 0.5;\n",
	  0, 7, "singleton" },
	{ FZM_FCL, "FUNCTION_BLOCK f\nVAR_OUTPUT\n z : REAL;\nEND_VAR\nDEFUZZIFY z\n METHOD : COA;\n",
	  0, 6, "COA" },
	{ FZM_FCL, "FUNCTION_BLOCK f\nRULEBLOCK r\n AND : PROD;\n", 0, 3, "PROD" },
	{ FZM_FCL, "FUNCTION_BLOCK f\n(* open comment\n", 0, 2, "unterminated" },
	{ FZM_FCL,
	  "FUNCTION_BLOCK f\nVAR_INPUT\n a : REAL;\n b : REAL;\n c : REAL;\n d : REAL;\n e : REAL;\n"
	  " f : REAL;\n g : REAL;\n h : REAL;\n i : REAL;\n",
	  0, 11, "more than 8 variables declared" },
};

TEST(test_fuzzy_tool_refuses_with_file_line_and_reason)
{
	static fzm_model_t m;
	static fzm_tables_t t;
	for (size_t i = 0; i < sizeof refusals / sizeof refusals[0]; i++) {
		const refusal_t *r = &refusals[i];
		char text[4096];
		snprintf(text, sizeof text, "%s%s", r->head ? fll_head : "", r->text);
		fzm_error_t err = { "" };
		fzm_units_t u;
		int rc = fzm_read(&m, r->fmt, text, "bad.txt", &err);
		if (rc == 0)
			rc = fzm_choose_units(&m, NULL, &u, &err);
		if (rc == 0)
			rc = fzm_to_tables(&m, &u, &t, &err);
		char where[32];
		snprintf(where, sizeof where, "bad.txt:%d: ", r->line);
		CHECK_MSG(rc != 0 && strstr(err.msg, r->why) &&
		                  (r->line == 0 || strncmp(err.msg, where, strlen(where)) == 0),
		          "case %zu: want '%s%s', got '%s'", i, where, r->why, rc ? err.msg : "(accepted)");
	}
	/* The valid head with one rule is accepted. */
	char text[4096];
	snprintf(text, sizeof text, "%s  rule: if x is LO and y is HI then z is A\n", fll_head);
	fzm_error_t err;
	fzm_units_t u;
	CHECK_MSG(fzm_read(&m, FZM_FLL, text, "ok.fll", &err) == 0 &&
	                  fzm_choose_units(&m, NULL, &u, &err) == 0 &&
	                  fzm_to_tables(&m, &u, &t, &err) == 0,
	          "%s", err.msg);
}

/* ---- Pictures ------------------------------------------------------------------------ */

static const struct {
	const char *path;
	int parts;
} pictures[] = {
	{ "docs/img/fuzzy_membership.svg", FZM_PLOT_MEMBERSHIP },
	{ "docs/img/fuzzy_surface.svg", FZM_PLOT_SURFACE },
};

TEST(test_fuzzy_tool_committed_pictures_are_current)
{
	static fzm_model_t m;
	static fzm_tables_t t;
	fzm_error_t err;
	fzm_paper_model(&m);
	CHECK(fzm_to_tables(&m, &fzm_paper_units, &t, &err) == 0);
	for (size_t i = 0; i < sizeof pictures / sizeof pictures[0]; i++) {
		char *now = NULL;
		size_t len = 0;
		FILE *f = open_memstream(&now, &len);
		CHECK(f && fzm_plot_svg(&m, &t, pictures[i].parts, f) == 0);
		if (f)
			fclose(f);
		FILE *c = fopen(pictures[i].path, "rb");
		CHECK_MSG(c != NULL, "%s missing: make fuzzy-plots", pictures[i].path);
		if (c) {
			char *old = malloc(len + 2);
			size_t got = old ? fread(old, 1, len + 1, c) : 0;
			CHECK_MSG(old && got == len && memcmp(old, now, len) == 0,
			          "%s is not what fuzzy_tool plot draws today: make fuzzy-plots",
			          pictures[i].path);
			free(old);
			fclose(c);
		}
		free(now);
	}
}
