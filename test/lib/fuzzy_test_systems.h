/*
 * fuzzy_test_systems: made-up fuzzy systems that more than one test runs through the engine,
 * so that the host test (test/host/test_fuzzy.c, against the double reference) and the
 * simavr test (test/sim/fuzzy_avr, the AVR build against the host build) check the very
 * same tables. In flash on the AVR (FLASH), plain const on the host.
 *
 * Only the systems both tests use live here: a test's own systems stay in the test, so
 * that every includer uses every table here (no unused static tables).
 */
#ifndef FUZZY_TEST_SYSTEMS_H
#define FUZZY_TEST_SYSTEMS_H

#include "fuzzy.h"

/* The "other" table: a rule base unlike the paper's, 2 x 3 inputs, asymmetric output
 * terms, an empty cell (nothing fires), scale 10. */
static const FLASH fuzzy_in_term_t fuzzy_test_other_in0[2] = { FUZZY_IN_TERM(0, 0, 10, 50),
	                                                           FUZZY_IN_TERM(10, 50, 100, 100) };
static const FLASH fuzzy_in_term_t fuzzy_test_other_in1[3] = { FUZZY_IN_TERM(-100, -100, -50, 0),
	                                                           FUZZY_IN_TERM(-50, 0, 0, 30),
	                                                           FUZZY_IN_TERM(0, 30, 100, 100) };
static const FLASH fuzzy_out_term_t fuzzy_test_other_out[4] = { FUZZY_OUT_TERM(-80, -70, -50, -10),
	                                                            FUZZY_OUT_TERM(-30, -5, -5, 0),
	                                                            FUZZY_OUT_TERM(0, 10, 10, 25),
	                                                            FUZZY_OUT_TERM(15, 40, 80, 90) };
static const FLASH fuzzy_rule_t fuzzy_test_other_rules[6] = {
	{ { 3, 3 }, 1 },
	{ { 3, 0 }, 2 },
	{ { 0, 0 }, 3 },
	{ { 2, 2 }, 4 },
	{ { FUZZY_NO_TERM, FUZZY_NO_TERM }, 0 },
	{ { 1, 1 }, 6 },
};
static const FLASH fuzzy_system_t fuzzy_test_other = {
	.in = { { fuzzy_test_other_in0, 2, 0, 100 }, { fuzzy_test_other_in1, 3, -100, 100 } },
	.out = { fuzzy_test_other_out, 4, -80, 90, 10 },
	.rules = fuzzy_test_other_rules,
};

/* The extremes of the pieces' constants (fuzzy.c, fuzzy_init: |k2| <= 3·10125 for
 * breakpoints on one side of 0): on each side a term falling over the whole side
 * (d·sf = 90·90) and one rising from 45 (a·sr = 45·45) that crosses it at height 1/3, so
 * that their overlap on its own, (d_i, c_i, b_j, a_j), has k2 = -3·10125 (and its mirror
 * +3·10125); 2 x 2 inputs whose memberships run over every pair of clip heights, a
 * two-sided cell, scale 360. */
static const FLASH fuzzy_in_term_t fuzzy_test_extreme_in0[2] = { FUZZY_IN_TERM(0, 0, 0, 100),
	                                                             FUZZY_IN_TERM(1, 100, 100, 100) };
static const FLASH fuzzy_in_term_t fuzzy_test_extreme_in1[2] = {
	FUZZY_IN_TERM(-100, -100, -100, 100), FUZZY_IN_TERM(-99, 100, 100, 100)
};
static const FLASH fuzzy_out_term_t fuzzy_test_extreme_out[4] = {
	FUZZY_OUT_TERM(-90, -90, -90, -45), FUZZY_OUT_TERM(-90, 0, 0, 0), FUZZY_OUT_TERM(0, 0, 0, 90),
	FUZZY_OUT_TERM(45, 90, 90, 90)
};
static const FLASH fuzzy_rule_t fuzzy_test_extreme_rules[4] = {
	{ { 2, 2 }, 1 }, { { 3, 3 }, 2 }, { { 2, 1 }, 3 }, { { 0, 0 }, 4 }
};
static const FLASH fuzzy_system_t fuzzy_test_extreme = {
	.in = { { fuzzy_test_extreme_in0, 2, 0, 100 }, { fuzzy_test_extreme_in1, 2, -100, 100 } },
	.out = { fuzzy_test_extreme_out, 4, -90, 90, 360 },
	.rules = fuzzy_test_extreme_rules,
};

#endif
