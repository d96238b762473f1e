/*
 * csv.h: robotsim's per-step log (`--csv`): a header row, then one row per
 * control step. The first columns are exactly CSV_HEADER, in that order; a caller may
 * append extra columns of its own after them.
 *
 * Fields: comma-separated, no quoting needed (numbers and L/R only), "\n" line ends.
 * Numbers are fixed-point decimal (t_s 3 decimals, lengths and angles 2, commands and
 * extras up to 6 significant digits). A NAN value is written as an empty field; so are
 * d_cm, alpha_deg, theta_deg and side together when side is 0 (no collision point).
 */
#ifndef CSV_H
#define CSV_H

#include <stdio.h>

#define CSV_HEADER                                                      \
	"t_s,x_cm,y_cm,heading_deg,odo_x_cm,odo_y_cm,odo_heading_deg,"      \
	"true0,true1,true2,true3,true4,sonar0,sonar1,sonar2,sonar3,sonar4," \
	"d_cm,alpha_deg,theta_deg,side,left_cmd,right_cmd"
#define CSV_COLUMNS   23
#define CSV_MAX_EXTRA 32 /* extra columns a writer may carry */

typedef struct {
	double t_s;                                 /* simulated time, s */
	double x_cm, y_cm, heading_deg;             /* true pose */
	double odo_x_cm, odo_y_cm, odo_heading_deg; /* the firmware's own pose */
	double true_cm[5];                          /* true range of each sonar's cone; NAN = no echo */
	double sonar_cm[5];                         /* the firmware's filtered ranges; NAN = none */
	double d_cm, alpha_deg, theta_deg;          /* collision point and deflection */
	char side;                                  /* 'L' or 'R'; 0 = no collision point */
	double left_cmd, right_cmd;                 /* wheel commands, the firmware's units */
} csv_row_t;

typedef struct {
	FILE *f;
	int n_extra;
	int own; /* 1: csv_close() closes f */
} csv_writer_t;

/* Starts a log on an open stream: writes the header, then ",name" per extra column.
 * Extra names must be non-empty [A-Za-z0-9_.-]+, at most CSV_MAX_EXTRA of them. Returns 0,
 * or -1 (bad names: nothing written; or a write error). */
int csv_begin(csv_writer_t *c, FILE *f, const char *const *extra, int n_extra);
/* As csv_begin() on a file created (or truncated) at path; -1 when it cannot be opened. */
int csv_open(csv_writer_t *c, const char *path, const char *const *extra, int n_extra);
/* Writes one row; extra holds n_extra values (NULL when n_extra is 0). Returns 0 or -1. */
int csv_row(csv_writer_t *c, const csv_row_t *r, const double *extra);
/* As csv_row() with the extra columns as text (names, hex masks): each written as given,
 * NULL as an empty field; -1 (and the row is not written) when one holds a comma, a quote,
 * a control character or a line end. */
int csv_row_text(csv_writer_t *c, const csv_row_t *r, const char *const *extra);
/* Flushes, and closes the file csv_open() opened. Returns 0, or -1 on a write error. */
int csv_close(csv_writer_t *c);

#endif
