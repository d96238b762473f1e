/*
 * Tables for the simavr test of the fuzzy engine, compiled into both the test firmware
 * (fw.c, in flash) and the harness (harness.c, for the host build of the same engine).
 * Besides the paper's controller, made-up systems that drive the engine where the
 * paper's table never goes: output neighbours that cross low (an overlap clipped at its
 * peak, a piece of its own), runs of equal heights (one piece across several terms),
 * vertical edges, a gap between terms, edges of unequal width (h³), empty cells (nothing
 * fires), areas small enough to need normalising before the division, the largest scale;
 * one whose pieces' constants reach the bounds fuzzy.c proves (k2 = ±3·10125); and a plain
 * Mamdani one (no side rule); complementary ramps of one support. Two of them, the "other"
 * table and the extreme constants, test/host/test_fuzzy.c runs too: they are
 * test/lib/fuzzy_test_systems.h's.
 */
#ifndef FUZZY_AVR_TABLES_H
#define FUZZY_AVR_TABLES_H

#include "fuzzy.h"
/* by its path: the test firmware's build (fw.c) searches include/ only */
#include "../../lib/fuzzy_test_systems.h"

/* A stress system: 3 x 8 inputs (in0 with a gap where nothing fires and a long edge whose
 * first steps give tiny clip heights; in1 with vertical and uneven edges), 8 output terms whose
 * neighbours cross at heights 0.2, 0.17, 0.5, 0.29, 0.2 (two strong rules on neighbours give an
 * overlap of its own), a term spanning 0 that no rule names, vertical edges, a gap, scale
 * 360. */
static const FLASH fuzzy_in_term_t fuzzy_avr_stress_in0[3] = {
	FUZZY_IN_TERM(0, 0, 200, 600),
	FUZZY_IN_TERM(200, 600, 600, 1000),
	FUZZY_IN_TERM(1100, 1990, 2000, 2000),
};
static const FLASH fuzzy_in_term_t fuzzy_avr_stress_in1[8] = {
	FUZZY_IN_TERM(-100, -100, -100, -70), FUZZY_IN_TERM(-100, -70, -70, -45),
	FUZZY_IN_TERM(-70, -45, -45, -20),    FUZZY_IN_TERM(-45, -20, 0, 0),
	FUZZY_IN_TERM(-20, 0, 0, 25),         FUZZY_IN_TERM(0, 25, 25, 60),
	FUZZY_IN_TERM(25, 60, 60, 100),       FUZZY_IN_TERM(60, 100, 100, 100),
};
static const FLASH fuzzy_out_term_t fuzzy_avr_stress_out[8] = {
	FUZZY_OUT_TERM(-90, -90, -80, -50), FUZZY_OUT_TERM(-60, -40, -35, -20),
	FUZZY_OUT_TERM(-25, -10, -10, 0),   FUZZY_OUT_TERM(-5, 0, 0, 5),
	FUZZY_OUT_TERM(0, 5, 10, 30),       FUZZY_OUT_TERM(20, 35, 40, 55),
	FUZZY_OUT_TERM(50, 60, 60, 75),     FUZZY_OUT_TERM(80, 80, 90, 90),
};
/* Hand layout: a rule matrix, one row per in0 term (clang-format keeps it). */
/* clang-format off */
#define FZ_R(n, t)       { { (t), (t) }, (n) }
#define FZ_R2(n, tl, tr) { { (tl), (tr) }, (n) }
#define FZ_EMPTY         { { FUZZY_NO_TERM, FUZZY_NO_TERM }, 0 }
static const FLASH fuzzy_rule_t fuzzy_avr_stress_rules[24] = {
	FZ_R(1, 0), FZ_R(2, 1), FZ_R(3, 1), FZ_R(4, 2), FZ_R2(5, 4, 2), FZ_R(6, 4), FZ_R(7, 5), FZ_R(8, 6),
	FZ_R(9, 1), FZ_R(10, 0), FZ_R(11, 2), FZ_R(12, 1), FZ_R2(13, 5, 1), FZ_R(14, 5), FZ_R(15, 4), FZ_R(16, 7),
	FZ_R(17, 2), FZ_R(18, 2), FZ_R(19, 1), FZ_EMPTY, FZ_R2(21, 6, 0), FZ_R(22, 6), FZ_R(23, 5), FZ_R(24, 4),
};
/* clang-format on */
static const FLASH fuzzy_system_t fuzzy_avr_stress = {
	.in = { { fuzzy_avr_stress_in0, 3, 0, 2000 }, { fuzzy_avr_stress_in1, 8, -100, 100 } },
	.out = { fuzzy_avr_stress_out, 8, -90, 90, 360 },
	.rules = fuzzy_avr_stress_rules,
};

/* A plain Mamdani system (mamdani_only = 1): 3 x 3 inputs whose rules fire terms on both
 * sides of 0 at once, where the side rule would split; overlapping neighbours on each side,
 * a shoulder, scale 100. */
static const FLASH fuzzy_in_term_t fuzzy_avr_plain_in0[3] = {
	FUZZY_IN_TERM(0, 0, 20, 50),
	FUZZY_IN_TERM(20, 50, 50, 80),
	FUZZY_IN_TERM(50, 80, 100, 100),
};
static const FLASH fuzzy_in_term_t fuzzy_avr_plain_in1[3] = {
	FUZZY_IN_TERM(-100, -100, -40, 0),
	FUZZY_IN_TERM(-40, 0, 0, 40),
	FUZZY_IN_TERM(0, 40, 100, 100),
};
static const FLASH fuzzy_out_term_t fuzzy_avr_plain_out[5] = {
	FUZZY_OUT_TERM(-90, -90, -60, -20), FUZZY_OUT_TERM(-50, -20, -20, 0),
	FUZZY_OUT_TERM(0, 10, 30, 45),      FUZZY_OUT_TERM(30, 60, 60, 90),
	FUZZY_OUT_TERM(70, 90, 90, 90),
};
static const FLASH fuzzy_rule_t fuzzy_avr_plain_rules[9] = {
	FZ_R(1, 4), FZ_R(2, 1), FZ_R(3, 0), FZ_R(4, 3), FZ_R(5, 2),
	FZ_R(6, 1), FZ_R(7, 2), FZ_R(8, 0), FZ_R(9, 3),
};
static const FLASH fuzzy_system_t fuzzy_avr_plain = {
	.in = { { fuzzy_avr_plain_in0, 3, 0, 100 }, { fuzzy_avr_plain_in1, 3, -100, 100 } },
	.out = { fuzzy_avr_plain_out, 5, -90, 90, 100, 1 },
	.rules = fuzzy_avr_plain_rules,
};

/* Two complementary ramps across the whole range on each variable (terms of one support,
 * ordered by b), plain Mamdani. */
static const FLASH fuzzy_in_term_t fuzzy_avr_ramps_in[2] = {
	FUZZY_IN_TERM(0, 0, 0, 100),
	FUZZY_IN_TERM(0, 100, 100, 100),
};
static const FLASH fuzzy_out_term_t fuzzy_avr_ramps_out[2] = {
	FUZZY_OUT_TERM(0, 0, 0, 90),
	FUZZY_OUT_TERM(0, 90, 90, 90),
};
static const FLASH fuzzy_rule_t fuzzy_avr_ramps_rules[4] = { FZ_R(1, 0), FZ_R(2, 1), FZ_R(3, 1),
	                                                         FZ_R(4, 0) };
static const FLASH fuzzy_system_t fuzzy_avr_ramps = {
	.in = { { fuzzy_avr_ramps_in, 2, 0, 100 }, { fuzzy_avr_ramps_in, 2, 0, 100 } },
	.out = { fuzzy_avr_ramps_out, 2, 0, 90, 360, 1 },
	.rules = fuzzy_avr_ramps_rules,
};

#endif
