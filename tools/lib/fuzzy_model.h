/*
 * fuzzy_model.h: a Mamdani controller as a designer's file describes it (fuzzylite's FLL,
 * MATLAB's FIS, IEC 61131-7 FCL), and its exact translation to the engine's tables
 * (fuzzy.h). Host only: the tools (fuzzy_tool, fuzzy_eval --system), their tests and fuzzers.
 *
 * What the engine takes, and so what a file may hold (anything else is refused, with the
 * file, the line and the reason, never approximated):
 *  - two inputs and one output, Mamdani: AND = min, implication = min, aggregation = max,
 *    defuzzification = centroid; every rule "if IN0 is A and IN1 is B then OUT is C", one
 *    rule a cell, weight 1, no hedges, no "or", no "not";
 *  - triangles, trapezoids, rectangles and ramps (shoulders), at most FUZZY_MAX_TERMS a
 *    variable, at most two terms of an input active at once, output neighbours overlapping
 *    only between one's falling and the next one's rising edge, no output term named by a
 *    rule across 0 (when the output keeps its own zero);
 *  - breakpoints that are exact in the engine's integer units (chosen per variable, or
 *    given).
 * The paper's side rule: a file with two outputs of identical terms is read as one output
 * θ with the side rule, the first output for σ = L, the second for σ = R (export writes the
 * built-in system so). A file with one output is plain Mamdani (out.mamdani_only = 1).
 */
#ifndef FUZZY_MODEL_H
#define FUZZY_MODEL_H

#include <stdio.h>

#include "compiler.h"
#include "fuzzy.h"

#define FZM_NAME_MAX  48
#define FZM_ERROR_MAX 400

typedef enum { FZM_FLL, FZM_FIS, FZM_FCL } fzm_format_t;

/* A term, as a trapezoid a <= b <= c <= d in the file's units. */
typedef struct {
	char name[FZM_NAME_MAX];
	double a, b, c, d;
	int line;
} fzm_term_t;

typedef struct {
	char name[FZM_NAME_MAX];
	double min, max;
	int n_terms;
	fzm_term_t terms[FUZZY_MAX_TERMS];
	int line;
} fzm_var_t;

/* One rule cell: IF in0 IS row AND in1 IS column THEN out IS term[σ]. */
typedef struct {
	int used;
	int term[2]; /* output term for σ = L and σ = R (equal: one-sided) */
	int number;  /* 1.. in file order */
	int line;
} fzm_cell_t;

typedef struct {
	char name[FZM_NAME_MAX];
	char file[256]; /* where it came from, for messages */
	fzm_var_t in[2];
	fzm_var_t out;
	int side_rule;      /* 1: the paper's side rule (two outputs in the file) */
	double out_default; /* the file's value when no rule fires (NAN: none) */
	fzm_cell_t cell[FUZZY_MAX_TERMS][FUZZY_MAX_TERMS];
	int n_rules;
} fzm_model_t;

/* The engine's units for a model: input counts per file unit; output engine units
 * u = (value - out_offset) · out_unit, whole, within ±FUZZY_OUT_UNIT_LIMIT; out_scale
 * result counts per engine unit. */
typedef struct {
	double in_scale[2];
	double out_offset, out_unit;
	unsigned out_scale;
} fzm_units_t;

/* Engine tables built from a model, in plain memory (host). */
typedef struct {
	fuzzy_in_term_t in_terms[2][FUZZY_MAX_TERMS];
	fuzzy_out_term_t out_terms[FUZZY_MAX_TERMS];
	fuzzy_rule_t rules[FUZZY_MAX_TERMS * FUZZY_MAX_TERMS];
	fuzzy_system_t sys;
	fzm_units_t units;
} fzm_tables_t;

/* A refusal or error: "file:line: reason" (or "file: reason"). */
typedef struct {
	char msg[FZM_ERROR_MAX];
} fzm_error_t;

/* Records "file:line: reason" in err (line 0: none) and returns -1. */
int fzm_fail(fzm_error_t *err, const char *file, int line, const char *fmt, ...) PRINTF_LIKE(4, 5);

/* Reads a model from the text in a file format; file names it in messages. 0 or -1. */
int fzm_read(fzm_model_t *m, fzm_format_t fmt, const char *text, const char *file,
             fzm_error_t *err);

/* Reads the file at path, its format from the extension (.fll, .fis, .fcl). 0 or -1. */
int fzm_read_file(fzm_model_t *m, const char *path, fzm_error_t *err);

/* The format a path's extension names; -1 if none. */
int fzm_format_of(const char *path);

/* The defuzzifier resolution written into exported files (fuzzylite samples the output
 * this often; the engine integrates exactly and ignores it). Default 1000. */
extern int fzm_fll_resolution;

/* The rules of m in number order: the row and column of each; returns their count. */
int fzm_rule_order(const fzm_model_t *m, int rows[], int cols[]);

/* Writes m in a file format. 0, or -1 if the stream failed. */
int fzm_write(const fzm_model_t *m, fzm_format_t fmt, FILE *out);

/* The engine's units for m: the finest that keep every breakpoint exact (powers of 2 and 5
 * times a power of ten), unless given in *fixed (any field 0: chosen). 0 or -1. */
int fzm_choose_units(const fzm_model_t *m, const fzm_units_t *fixed, fzm_units_t *u,
                     fzm_error_t *err);

/* Builds engine tables for m in units u and checks them with fuzzy_init(); a refusal
 * names the term or rule at fault. 0 or -1. */
int fzm_to_tables(const fzm_model_t *m, const fzm_units_t *u, fzm_tables_t *t, fzm_error_t *err);

/* A model of engine tables in units u, names from names (terms in order; NULL: T0, T1..).
 * names: in[0], in[1], out variable names and their term names. */
typedef struct {
	const char *var[3];
	const char *const *terms[3];
} fzm_names_t;
void fzm_from_tables(fzm_model_t *m, const fuzzy_system_t *sys, const fzm_units_t *u,
                     const fzm_names_t *names, const char *system_name);

/* The paper's controller as a model (fuzzy_obstacle_system with its names and units:
 * d in cm, α and θ in degrees), and those units. */
void fzm_paper_model(fzm_model_t *m);
extern const fzm_units_t fzm_paper_units;

/* Writes tables t as C source defining `const FLASH fuzzy_system_t symbol`, with m's names
 * in comments. 0, or -1 if the stream failed. */
int fzm_write_c(const fzm_model_t *m, const fzm_tables_t *t, const char *symbol, FILE *out);

/* x clamped to [lo, hi], in units of 1/scale, rounded to nearest. */
int16_t fzm_quantise(double x, double lo, double hi, double scale);

/* Evaluates t at file-unit inputs (rounded to the engine's units) and returns θ in the
 * file's units (the file's default when nothing fires); *r gets the engine's result. */
double fzm_eval(const fzm_tables_t *t, const fzm_model_t *m, double x0, double x1, int side,
                fuzzy_result_t *r);

#endif
