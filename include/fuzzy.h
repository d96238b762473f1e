/*
 * fuzzy.h: a fixed-point Mamdani max-min engine with exact centroid defuzzification, for
 * rule bases of two inputs and one output (the paper's: d and α in, θ out; docs/fuzzy.md).
 *
 * The engine is generic over const tables (fuzzy_rules.c holds the paper's): triangles and
 * trapezoids, up to FUZZY_MAX_TERMS terms a variable, a full rule matrix (one cell per pair
 * of input terms, which may be empty). Change the tables, not the engine; fuzzy_init()
 * rejects a table the engine cannot evaluate exactly.
 *
 * Formats
 *  - Inputs: int16 in the variable's own unit (d: 1/8 mm; α: centidegrees), clamped to
 *    the variable's universe [min, max].
 *  - Membership and firing strength: fuzzy_mu_t, Q15, 0..FUZZY_ONE (32768 = 1.0).
 *  - Output breakpoints: whole "units" (θ: degrees) within ±FUZZY_OUT_UNIT_LIMIT; the result
 *    is in units × out.scale (θ: scale 100, centidegrees), rounded to nearest, saturated.
 *  - Arithmetic: int32/uint32, no float, no heap, no recursion.
 *
 * Inference: AND = min, implication = min (clip), aggregation = max, defuzzification = the
 * true centroid of the aggregated piecewise-linear set. Because terms of a variable overlap
 * only their neighbours (checked), max(a, b) = a + b - min(a, b) and the centroid has a closed
 * form: per fired term, the area and moment of the clipped trapezoid (polynomials in the clip
 * height), minus those of each overlap of fired neighbours. See fuzzy.c for the derivation.
 *
 * The side rule (the paper's ZE rules, "θ IS PS OR θ IS NS"): a cell may name two
 * consequents, one per side σ (L: θ > 0, R: θ < 0); the engine takes the σ one. When the
 * aggregated set has mass on both sides of 0, only the σ side is defuzzified; otherwise the
 * result is plain Mamdani. A system with out.mamdani_only = 1 (an imported plain Mamdani
 * controller) has no side rule: always plain Mamdani.
 *
 * Worst-case time: two scans of at most FUZZY_MAX_TERMS input terms, at most 4 fired rules,
 * at most 4 fired output terms with 3 overlaps (at most 7 pieces, see fuzzy.c), one 32/16-bit
 * division. No step depends on data beyond those bounds. On the AVR, fuzzy_eval() and
 * fuzzy_membership() are assembly (src/fuzzy/fuzzy_eval_avr.S), bit-identical to the C
 * (host) build; make bench-fuzzy measures their cycles and stack.
 */
#ifndef FUZZY_H
#define FUZZY_H

#include <stdint.h>
#include "compiler.h"

#define FUZZY_MAX_TERMS      8      /* terms per variable */
#define FUZZY_MAX_FIRED      4      /* rules that can fire at once (2 active terms per input) */
#define FUZZY_ONE            32768u /* membership 1.0 in Q15 */
#define FUZZY_OUT_UNIT_LIMIT 90     /* |output breakpoint| limit, in output units */
#define FUZZY_OUT_SCALE_MAX  360    /* largest out.scale: ±90 units x 360 fits int16 */
#define FUZZY_NO_TERM        0xFF   /* empty rule cell / no consequent */

typedef uint16_t fuzzy_mu_t;

enum fuzzy_side { FUZZY_SIDE_L = 0, FUZZY_SIDE_R = 1 };

/* An input term: trapezoid a <= b <= c <= d (a triangle has b == c; a shoulder a == b or
 * c == d). rise_inv/fall_inv are derived (FUZZY_IN_TERM computes them): 2^31 / edge width,
 * rounded up, so that membership needs a multiply, not a divide. */
typedef struct {
	int16_t a, b, c, d;
	uint32_t rise_inv, fall_inv;
} fuzzy_in_term_t;

#define FUZZY_INV_(w) \
	((w) > 0 ? (uint32_t)((0x80000000UL - 1u + (uint32_t)(w)) / (uint32_t)((w) > 0 ? (w) : 1)) : 0u)
/* Braced initialiser: clang-format would lay its braces out as a block. */
/* clang-format off */
#define FUZZY_IN_TERM(a, b, c, d) { (a), (b), (c), (d), FUZZY_INV_((b) - (a)), FUZZY_INV_((d) - (c)) }
/* clang-format on */

/* An output term: trapezoid in whole output units, with the constants of its clipped area
 * and moment (derived; FUZZY_OUT_TERM computes them, fuzzy_init() checks them):
 * l6 = 6(d-a), w3 = 3(sr+sf), k1 = 3(d²-a²), k2 = 3(a·sr + d·sf), k3 = sf² - sr², where
 * sr = b-a and sf = d-c. A table whose constants overflow int16 does not compile. */
typedef struct {
	int8_t a, b, c, d;
	int16_t l6, w3, k1, k2, k3;
} fuzzy_out_term_t;

/* Braced initialiser: clang-format would lay its braces out as a block. */
/* clang-format off */
#define FUZZY_OUT_TERM(a, b, c, d) {                                          \
	(a), (b), (c), (d), 6 * ((d) - (a)), 3 * (((b) - (a)) + ((d) - (c))),     \
	3 * ((d) * (d) - (a) * (a)), 3 * ((a) * ((b) - (a)) + (d) * ((d) - (c))), \
	((d) - (c)) * ((d) - (c)) - ((b) - (a)) * ((b) - (a)) }
/* clang-format on */

typedef struct {
	const FLASH fuzzy_in_term_t *terms;
	uint8_t n_terms;
	int16_t min, max; /* universe; inputs are clamped to it */
} fuzzy_input_t;

typedef struct {
	const FLASH fuzzy_out_term_t *terms;
	uint8_t n_terms;
	int8_t min, max; /* universe, in units */
	uint16_t scale;  /* result counts per unit (θ: 100 = centidegrees) */
	/* 1: plain Mamdani, no side rule (and no two-sided cells); 0: the side rule, as for the
	 * paper's θ */
	uint8_t mamdani_only;
} fuzzy_output_t;

/* A rule cell: IF in0 IS row AND in1 IS column THEN out IS out[σ]. Cells with the same
 * consequent for both sides are ordinary rules; number is the rule's name (1..255). */
typedef struct {
	uint8_t out[2]; /* [FUZZY_SIDE_L], [FUZZY_SIDE_R]; FUZZY_NO_TERM = empty */
	uint8_t number;
} fuzzy_rule_t;

typedef struct {
	fuzzy_input_t in[2];
	fuzzy_output_t out;
	const FLASH fuzzy_rule_t *rules; /* in[0].n_terms rows x in[1].n_terms columns */
} fuzzy_system_t;

/* Why fuzzy_init() refused a table (0 = accepted). */
typedef enum {
	FUZZY_OK = 0,
	FUZZY_ERR_TERM_COUNT = -1, /* no terms, or more than FUZZY_MAX_TERMS */
	/* breakpoints not a <= b <= c <= d, zero width, or outside the universe */
	FUZZY_ERR_TERM_SHAPE = -2,
	FUZZY_ERR_UNSORTED = -3, /* terms not in ascending order (of a, then d, then b) */
	/* a term overlaps beyond its neighbours, or (output) neighbours overlap outside their facing
	 * edges */
	FUZZY_ERR_OVERLAP = -4,
	FUZZY_ERR_DERIVED = -5,   /* rise_inv/fall_inv disagree with the breakpoints */
	FUZZY_ERR_RULE_TERM = -6, /* a rule names a term the output does not have */
	/* a consequent straddles 0, or a two-sided cell's L term is not on the left (θ > 0) side or
	 * R not right, or a two-sided cell in a mamdani_only system */
	FUZZY_ERR_RULE_SIDE = -7,
	FUZZY_ERR_RULE_NUMBER = -8, /* rule number 0 or used twice */
	/* output breakpoints or scale beyond the limits, or mamdani_only neither 0 nor 1 */
	FUZZY_ERR_OUTPUT_RANGE = -9
} fuzzy_status_t;

/* Engine state derived from a validated system (RAM: 17 bytes). */
typedef struct {
	const FLASH fuzzy_system_t *sys;
	uint16_t pair_peak[FUZZY_MAX_TERMS - 1]; /* Q15 height where out terms i and i+1 cross */
	uint8_t left_terms;                      /* bit k: output term k lies in θ >= 0 */
} fuzzy_engine_t;

/* Outcome of one inference, with what tests and telemetry need to see why. */
enum {
	FUZZY_FLAG_NONE_FIRED = 1 << 0, /* no rule fired: out = 0 */
	FUZZY_FLAG_TWO_SIDED = 1 << 1,  /* a two-sided (ZE) cell fired; its σ term was taken */
	FUZZY_FLAG_SPLIT = 1 << 2       /* mass on both sides; only the σ side defuzzified */
};

typedef struct {
	int16_t out;   /* defuzzified output, units x scale (θ: centidegrees) */
	uint8_t side;  /* σ the inference was run with */
	uint8_t flags; /* FUZZY_FLAG_* */
	uint8_t n_fired;
	struct {
		uint8_t number;       /* rule number (cell's name) */
		fuzzy_mu_t strength;  /* firing strength, Q15 */
	} fired[FUZZY_MAX_FIRED]; /* rules with non-zero strength, in matrix order */
} fuzzy_result_t;

/* Validates sys and prepares e; returns FUZZY_OK, or the first fuzzy_status_t that applies
 * (e is then unusable). */
fuzzy_status_t fuzzy_init(fuzzy_engine_t *e, const FLASH fuzzy_system_t *sys);

/* Membership of x in input term t, Q15 (exposed for tests and telemetry). */
fuzzy_mu_t fuzzy_membership(const FLASH fuzzy_in_term_t *t, int16_t x);

/* Runs one inference on an initialised engine: in0, in1 clamped to their universes,
 * side = FUZZY_SIDE_L or FUZZY_SIDE_R. Fills *r. */
void fuzzy_eval(const fuzzy_engine_t *e, int16_t in0, int16_t in1, uint8_t side, fuzzy_result_t *r);

/* Firing strength of the rule numbered `number` in a result (0 when it did not fire). */
fuzzy_mu_t fuzzy_rule_strength(const fuzzy_result_t *r, uint8_t number);

/* ---- The paper's controller (fuzzy_rules.c) ------------------------------------------- */
enum { FUZZY_D_NEAR, FUZZY_D_MIDDLE, FUZZY_D_FAR, FUZZY_D_TERMS };
enum { FUZZY_NB, FUZZY_NM, FUZZY_NS, FUZZY_ZE, FUZZY_PS, FUZZY_PM, FUZZY_PB, FUZZY_A_TERMS };

/* Units: d in eighths of a millimetre (FUZZY_D_PER_CM = 80 a cm, 0..32000 for 0..400 cm),
 * α and θ in centidegrees (-9000..9000). The resolution keeps the engine within 0.1° of
 * the exact continuous θ wherever θ is continuous (test_fuzzy.c checks it on fractional
 * inputs): where the surface is steepest, whole centimetres alone cost degrees. Eighths of
 * a millimetre take a distance in mm exactly and 400 cm still fits int16. */
#define FUZZY_D_PER_CM      80
#define FUZZY_D_PER_MM      8
#define FUZZY_ALPHA_PER_DEG 100
extern const FLASH fuzzy_system_t fuzzy_obstacle_system;

/* The supervisor's boundary-following rule base (supervisor.h): lateral and front
 * clearance in mm (0..2000), the turn toward the wall out, in cdeg; plain Mamdani on θ's
 * output terms. */
enum { FUZZY_LAT_TIGHT, FUZZY_LAT_NEAR, FUZZY_LAT_WIDE, FUZZY_LAT_LOST, FUZZY_LAT_TERMS };
enum { FUZZY_FRONT_BLOCKED, FUZZY_FRONT_CLOSE, FUZZY_FRONT_FREE, FUZZY_FRONT_TERMS };
extern const FLASH fuzzy_system_t fuzzy_boundary_system;

/* A distance in mm as the engine's d, saturated at 400 cm (the universe's end). */
static inline int16_t fuzzy_d_from_mm(uint16_t d_mm)
{
	return (int16_t)(d_mm >= 400u * 10u ? 400 * FUZZY_D_PER_CM : d_mm * FUZZY_D_PER_MM);
}

#endif
