/*
 * fuzzy_reference: a double-precision Mamdani max-min engine for the tests, written to share
 * nothing with the firmware's method. It integrates the aggregated set exactly by cutting the
 * output universe at every point where its shape can change (breakpoints, clip points, and
 * every crossing of two pieces), then integrating each linear piece in closed form.
 * It reads the same tables (fuzzy_obstacle_system or a test's own).
 */
#ifndef FUZZY_REFERENCE_H
#define FUZZY_REFERENCE_H

#include "fuzzy.h"

/* Membership of x in a trapezoid, exact. */
double fuzzy_ref_membership(double a, double b, double c, double d, double x);

/* What fuzzy_ref_eval_at() found besides θ. */
typedef struct {
	int split;          /* mass on both sides of 0: only the σ side was defuzzified */
	double kept_height; /* the largest clip height among the terms defuzzified */
	double area;        /* the area of the set defuzzified (output units x membership) */
} fuzzy_ref_info_t;

/* θ in output units (degrees for the paper's system) for inputs in the tables' units, any
 * real value; applies the side rule exactly as the project reads the paper: with mass on
 * both sides of 0 only the σ side is defuzzified. Returns 0 when nothing fires. info may be
 * NULL. */
double fuzzy_ref_eval_at(const fuzzy_system_t *sys, double in0, double in1, int side,
                         fuzzy_ref_info_t *info);

/* fuzzy_ref_eval_at() for integer inputs. */
double fuzzy_ref_eval(const fuzzy_system_t *sys, int in0, int in1, int side);

#endif
