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

/* θ in output units (degrees for the paper's system) for integer inputs in the tables'
 * units; applies the side rule exactly as SPEC §2 states it. Returns 0 when nothing fires. */
double fuzzy_ref_eval(const fuzzy_system_t *sys, int in0, int in1, int side);

#endif
