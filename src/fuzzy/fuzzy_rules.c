/*
 * fuzzy_rules.c: the paper's obstacle-avoidance controller as engine tables (its sets and
 * rules as the project reads them: docs/design.md, sections 1-4).
 * This is the one place the membership functions and the 21 rules are written down; edit
 * here to tune, and fuzzy_init() (run at boot and by the tests) checks the result.
 *
 *   d (cm, 0..400):     NEAR 0 0 20 60 · MIDDLE 20 60 60 100 · FAR 60 100 400 400
 *   α, θ (deg, ±90):    NB -90 -90 -60 -40 · NM -60 -40 -40 -20 · NS -40 -20 -20 0 ·
 *                       ZE -20 0 0 20 · PS 0 20 20 40 · PM 20 40 40 60 · PB 40 60 90 90
 *   d is given to the engine in eighths of a millimetre, α in centidegrees (fuzzy.h);
 *   θ is defined in degrees and returned in centidegrees (scale 100).
 */
#include "fuzzy.h"

#define CD(deg) (FUZZY_ALPHA_PER_DEG * (deg)) /* degrees -> centidegrees, for α */
#define CM(cm)  (FUZZY_D_PER_CM * (cm))       /* cm -> eighths of a mm, for d */

static const FLASH fuzzy_in_term_t distance_terms[FUZZY_D_TERMS] = {
	[FUZZY_D_NEAR] = FUZZY_IN_TERM(CM(0), CM(0), CM(20), CM(60)),
	[FUZZY_D_MIDDLE] = FUZZY_IN_TERM(CM(20), CM(60), CM(60), CM(100)),
	[FUZZY_D_FAR] = FUZZY_IN_TERM(CM(60), CM(100), CM(400), CM(400)),
};

static const FLASH fuzzy_in_term_t azimuth_terms[FUZZY_A_TERMS] = {
	[FUZZY_NB] = FUZZY_IN_TERM(CD(-90), CD(-90), CD(-60), CD(-40)),
	[FUZZY_NM] = FUZZY_IN_TERM(CD(-60), CD(-40), CD(-40), CD(-20)),
	[FUZZY_NS] = FUZZY_IN_TERM(CD(-40), CD(-20), CD(-20), CD(0)),
	[FUZZY_ZE] = FUZZY_IN_TERM(CD(-20), CD(0), CD(0), CD(20)),
	[FUZZY_PS] = FUZZY_IN_TERM(CD(0), CD(20), CD(20), CD(40)),
	[FUZZY_PM] = FUZZY_IN_TERM(CD(20), CD(40), CD(40), CD(60)),
	[FUZZY_PB] = FUZZY_IN_TERM(CD(40), CD(60), CD(90), CD(90)),
};

static const FLASH fuzzy_out_term_t deflection_terms[FUZZY_A_TERMS] = {
	[FUZZY_NB] = FUZZY_OUT_TERM(-90, -90, -60, -40),
	[FUZZY_NM] = FUZZY_OUT_TERM(-60, -40, -40, -20),
	[FUZZY_NS] = FUZZY_OUT_TERM(-40, -20, -20, 0),
	[FUZZY_ZE] = FUZZY_OUT_TERM(-20, 0, 0, 20),
	[FUZZY_PS] = FUZZY_OUT_TERM(0, 20, 20, 40),
	[FUZZY_PM] = FUZZY_OUT_TERM(20, 40, 40, 60),
	[FUZZY_PB] = FUZZY_OUT_TERM(40, 60, 90, 90),
};

/* IF d IS row AND α IS column THEN θ IS cell. R(n, term): rule n; ZE cells name the
 * σ = L and σ = R terms ("θ IS PS OR θ IS NS"). The law behind the table, which fills the
 * paper's six given rules out to 21:
 * θ = -sign(α) · max(|α|, clearance(d)), clearance FAR = S, MIDDLE = M, NEAR = B.
 * Numbering follows the paper: within a row PS, PM, PB, ZE, NS, NM, NB. */
/* Hand layout: the rule matrix, one row per d term, a column per α term (clang-format keeps it). */
/* clang-format off */
#define R(n, t)         { { (t), (t) }, (n) }
#define R2(n, tl, tr)   { { (tl), (tr) }, (n) }

static const FLASH fuzzy_rule_t obstacle_rules[FUZZY_D_TERMS * FUZZY_A_TERMS] = {
	/*            NB             NM             NS             ZE                       PS             PM             PB */
	/* NEAR   */ R(21, FUZZY_PB), R(20, FUZZY_PB), R(19, FUZZY_PB), R2(18, FUZZY_PB, FUZZY_NB), R(15, FUZZY_NB), R(16, FUZZY_NB), R(17, FUZZY_NB),
	/* MIDDLE */ R(14, FUZZY_PB), R(13, FUZZY_PM), R(12, FUZZY_PM), R2(11, FUZZY_PM, FUZZY_NM), R(8, FUZZY_NM),  R(9, FUZZY_NM),  R(10, FUZZY_NB),
	/* FAR    */ R(7, FUZZY_PB),  R(6, FUZZY_PM),  R(5, FUZZY_PS),  R2(4, FUZZY_PS, FUZZY_NS),  R(1, FUZZY_NS),  R(2, FUZZY_NM),  R(3, FUZZY_NB),
};
/* clang-format on */

const FLASH fuzzy_system_t fuzzy_obstacle_system = {
	.in = {
		{ distance_terms, FUZZY_D_TERMS, CM(0), CM(400) },
		{ azimuth_terms, FUZZY_A_TERMS, CD(-90), CD(90) },
	},
	.out = { deflection_terms, FUZZY_A_TERMS, -90, 90, 100, 0 }, /* 0: with the side rule */
	.rules = obstacle_rules,
};

/* ---- The supervisor's boundary-following rule base (supervisor.h) ---------------------
 * Inputs in mm from the robot's centre: the wall side's lateral clearance (across the
 * heading) and the front clearance (along it). Output: the turn from the current heading
 * toward the wall (degrees, + toward it), on θ's own seven terms, so that the paper's
 * engine runs it with the tables it already derived (sup_check()). Plain Mamdani: every
 * cell names one term, and the two sides of a desired distance (NEAR and WIDE cross at
 * 220 mm: 12 cm from the rim, so that the robot also keeps it in a 60 cm corridor)
 * balance to no turn. The supervisor mirrors the output for a wall on the right. */
static const FLASH fuzzy_in_term_t lateral_terms[FUZZY_LAT_TERMS] = {
	[FUZZY_LAT_TIGHT] = FUZZY_IN_TERM(0, 0, 120, 180),
	[FUZZY_LAT_NEAR] = FUZZY_IN_TERM(120, 180, 180, 260),
	[FUZZY_LAT_WIDE] = FUZZY_IN_TERM(180, 260, 260, 400),
	[FUZZY_LAT_LOST] = FUZZY_IN_TERM(260, 400, 2000, 2000),
};

static const FLASH fuzzy_in_term_t front_terms[FUZZY_FRONT_TERMS] = {
	[FUZZY_FRONT_BLOCKED] = FUZZY_IN_TERM(0, 0, 250, 400),
	[FUZZY_FRONT_CLOSE] = FUZZY_IN_TERM(250, 400, 400, 600),
	[FUZZY_FRONT_FREE] = FUZZY_IN_TERM(400, 600, 2000, 2000),
};

/* IF lateral IS row AND front IS column THEN turn IS cell: away from the wall when it is
 * near or something is ahead, toward it when it falls behind or is lost (round a corner). */
static const FLASH fuzzy_rule_t boundary_rules[FUZZY_LAT_TERMS * FUZZY_FRONT_TERMS] = {
	/*           BLOCKED         CLOSE           FREE */
	/* TIGHT */ R(1, FUZZY_NB),  R(2, FUZZY_NB),  R(3, FUZZY_NM),
	/* NEAR  */ R(4, FUZZY_NB),  R(5, FUZZY_NM),  R(6, FUZZY_NS),
	/* WIDE  */ R(7, FUZZY_NM),  R(8, FUZZY_NS),  R(9, FUZZY_PS),
	/* LOST  */ R(10, FUZZY_NM), R(11, FUZZY_NS), R(12, FUZZY_PS),
};

const FLASH fuzzy_system_t fuzzy_boundary_system = {
	.in = {
		{ lateral_terms, FUZZY_LAT_TERMS, 0, 2000 },
		{ front_terms, FUZZY_FRONT_TERMS, 0, 2000 },
	},
	.out = { deflection_terms, FUZZY_A_TERMS, -90, 90, 100, 1 }, /* 1: plain Mamdani */
	.rules = boundary_rules,
};
