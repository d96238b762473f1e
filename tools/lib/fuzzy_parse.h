/*
 * fuzzy_parse.h: what the three readers (fuzzy_fll.c, fuzzy_fis.c, fuzzy_fcl.c) share:
 * collecting variables and terms with their lines, shapes to trapezoids, rule text, and the
 * final checks that turn the collected pieces into a fzm_model_t. Internal to tools/lib.
 */
#ifndef FUZZY_PARSE_H
#define FUZZY_PARSE_H

#include "fuzzy_model.h"

/* A reader's state: the model being filled, where it is, and up to two outputs (a side
 * pair) until fzp_finish() merges them. */
typedef struct {
	fzm_model_t *m;
	const char *file;
	fzm_error_t *err;
	int n_in, n_out;
	fzm_var_t out[2];
	int out_line[2];
	/* Rules as read: antecedent terms (-1: none) and a consequent per output. */
	struct {
		int in_term[2];
		int out_term[2];
		int line;
	} rules[FUZZY_MAX_TERMS * FUZZY_MAX_TERMS];
	int n_rules;
} fzp_t;

/* Starts reading into m (cleared). */
void fzp_begin(fzp_t *p, fzm_model_t *m, const char *file, fzm_error_t *err);

/* Fails at line with a reason: -1. */
int fzp_fail(fzp_t *p, int line, const char *fmt, ...) PRINTF_LIKE(3, 4);

/* A new input (output = 0) or output (1) variable; refuses a third input or output.
 * Returns the variable, or NULL (error set). */
fzm_var_t *fzp_add_var(fzp_t *p, int output, const char *name, int line);

/* The variable named name: its index in *idx and whether it is an output; NULL if none
 * (a variable not yet named never matches). */
fzm_var_t *fzp_find_var(fzp_t *p, const char *name, int *output, int *idx);

/* The index of the term named name in v, or -1. */
int fzp_find_term(const fzm_var_t *v, const char *name);

/* Adds a term to v from a shape name (fuzzylite's Triangle, Trapezoid, Rectangle, Ramp;
 * MATLAB's trimf, trapmf; case ignored) and its parameters; refuses other shapes and a
 * height other than 1 with the reason. 0 or -1. */
int fzp_add_shape(fzp_t *p, fzm_var_t *v, const char *name, const char *shape, const double *param,
                  int n_param, int line);

/* fzp_add_shape() with the parameters as text: numbers separated by spaces. */
int fzp_add_shape_text(fzp_t *p, fzm_var_t *v, const char *name, const char *shape, const char *s,
                       int line);

/* Adds a term to v from points (x, μ) of a piecewise-linear membership (FCL, Discrete):
 * accepted when they trace a trapezoid, a triangle or a shoulder. 0 or -1. */
int fzp_add_points(fzp_t *p, fzm_var_t *v, const char *name, const double *x, const double *y,
                   int n, int line);

/* Reads a rule "if V is T and V is T then O is T [and O is T] [with W]" (words in any
 * case, trailing ';' ignored). 0 or -1. */
int fzp_rule_text(fzp_t *p, const char *text, int line);

/* Records a rule by term indices: in_term[i] for input i (-1: absent), out_term[j] per
 * output (-1: absent), weight; refuses what the engine cannot do. 0 or -1. */
int fzp_add_rule(fzp_t *p, const int in_term[2], const int out_term[2], double weight, int line);

/* Checks what the file declared as a whole and fills the model's output and cells. */
int fzp_finish(fzp_t *p);

#define FZP_LINE_MAX 600

/* The next line of the text at *s into buf, cut at the first of the comment characters
 * (NULL: none) and of trailing spaces; *line counts. Returns a pointer to its first
 * non-space character (possibly the empty end), or NULL at the end of the text or (rc = -1,
 * error set) for a line of FZP_LINE_MAX characters or more. */
char *fzp_next_line(fzp_t *p, const char **s, char buf[FZP_LINE_MAX], int *line,
                    const char *comment, int *rc);

/* Parses a number (C syntax, as strtod) that ends at a space, a separator from seps, or the
 * end; advances *s past it. 0 or -1. */
int fzp_number(const char **s, double *v, const char *seps);

/* Copies a name of at most FZM_NAME_MAX - 1 letters, digits and '_' (not first), not a word
 * of the rules; refuses others. 0 or -1. */
int fzp_name(fzp_t *p, char *dst, const char *src, size_t len, int line);

/* Sets the model's name from free text: other characters than letters, digits and '_'
 * become '_' (the system's name is only a label), cut to fit. */
void fzp_system_name(fzp_t *p, const char *src);

/* Case-insensitive equality of a word and a keyword. */
int fzp_is(const char *word, size_t len, const char *keyword);

#endif
