/*
 * ir_config.h: the tunables of the infrared rangers (ir.h), each with its unit and default.
 *
 * Override any of them on the compiler command line (-DIR_COUNT=2) or edit them here. The
 * simulator reads the same header: the parts it wires and their bearings follow it.
 *
 * The parts: Sharp GP2Y0A21YK0F-class analog rangers, 10-80 cm, one new output value every
 * 38.3 ± 9.6 ms (datasheet), a narrow beam. Each is read on its own ADC channel (board.h) with
 * the ATmega128's internal 2.56 V reference and 8 bits (ADLAR, ADCH only): one code is
 * 10 mV, so the whole table below reads as hundredths of a volt. The part's output never
 * exceeds about 3.2 V; everything above 2.55 V reads 255, which is "nearer than 10 cm"
 * anyway.
 */
#ifndef IR_CONFIG_H
#define IR_CONFIG_H

#include "robot.h"

/* ---- Mounting ------------------------------------------------------------------------- */

/* Number of rangers fitted (1..3, ADC channels PIN_IR_ADC_CH0 .. + IR_COUNT - 1). */
#ifndef IR_COUNT
#define IR_COUNT 3
#endif

/* Bearing of each ranger on the body rim (degrees, CCW from the heading, right to left),
 * looking radially outward like the sonars. Each must lie within a sonar's cone: its
 * readings are fused into every sonar direction whose cone holds its axis (fusion.h).
 * Why these: docs/ir.md ("Where the rangers look"). */
#ifndef IR_BEARINGS_DEG
/* Braced initialiser: clang-format would lay its braces out as a block. */
/* clang-format off */
#define IR_BEARINGS_DEG { -30, 0, 30 }
/* clang-format on */
#endif

/* Half angle of a ranger's beam (degrees): the simulator's beam; the firmware places a
 * reading on its axis. The GP2Y0A21's spot is a few cm wide at 80 cm. */
#ifndef IR_BEAM_HALF_DEG
#define IR_BEAM_HALF_DEG 2
#endif

/* The rangers are sampled at most this often (ms): about the part's own period, so that
 * each sample is mostly a new output value and the median of three spans three of them
 * (with control steps at least 40 ms apart, every step). */
#ifndef IR_SAMPLE_MS
#define IR_SAMPLE_MS 36
#endif

/* ---- Ranges (cm, from the sensor) ------------------------------------------------------ */
#define IR_MIN_CM 10 /* the part's rated range ... */
#define IR_MAX_CM 80 /* ... */
/* What a reading nearer than IR_MIN_CM is reported as: something is there, at most
 * IR_MIN_CM away; the middle of that band. */
#ifndef IR_NEAR_CM
#define IR_NEAR_CM 5
#endif

/* ---- The voltage-to-distance curve ----------------------------------------------------
 * The datasheet's typical curve (white paper, 90 % reflectance): 0.40 V at 80 cm, 1.9 V
 * more at 10 cm (its table), 1.3 V at 20 cm and 0.92 V at 30 cm (its figure). The points
 * below follow the inverse law V = 27.79 / (d + 2.42) + 0.063 V that passes through those
 * four values, within 0.01 V. ADC codes (10 mV) falling from 10 cm to 80 cm; the firmware
 * interpolates linearly between points (within 0.8 cm of the law). A builder who measured
 * his own parts may put his points here, as long as codes fall and cm rise. */
/* Hand layout: each code above its distance (clang-format keeps it). */
/* clang-format off */
#ifndef IR_CURVE_CODES
#define IR_CURVE_CODES   { 230, 199, 166, 130, 108, 92, 72, 59, 51, 45, 40 }
#endif
#ifndef IR_CURVE_CM
#define IR_CURVE_CM      {  10,  12,  15,  20,  25, 30, 40, 50, 60, 70, 80 }
#endif
#define IR_CURVE_POINTS  11
/* clang-format on */

/* Per-part calibration (ir_bank_calibrate): the code a part reads at 80 cm, and its gain
 * against the typical curve, Q7 (128 = 1.0). The datasheet's spread is 0.25-0.55 V at
 * 80 cm and 1.65-2.15 V from 80 to 10 cm. The defaults are the typical part. */
#define IR_CAL_V80_DEFAULT  40
#define IR_CAL_GAIN_DEFAULT 128
#define IR_CAL_V80_MIN      20 /* accepted: 0.20 .. 0.70 V at 80 cm, */
#define IR_CAL_V80_MAX      70
#define IR_CAL_GAIN_MIN     96 /* gain 0.75 .. 1.5 */
#define IR_CAL_GAIN_MAX     192

/* ---- Faults ----------------------------------------------------------------------------- */

/* A working part never outputs less than about 0.25 V, even with nothing in front (its
 * output flattens there beyond 1.5 m). Below this code (0.10 V) the input is not driven:
 * the part is unplugged (a 100 kΩ pull-down holds the pin at 0 V, README wiring). */
#ifndef IR_FLOOR_CODE
#define IR_FLOOR_CODE 10
#endif

/* Stuck output: a reading within IR_STILL_CODES of the one taken at the last sweep point,
 * through IR_STUCK_SWEEPS sweep points in a row, while the robot turned (a narrow beam
 * swept through 90° sees a change unless the output is stuck). A reading beyond 80 cm
 * ("nothing") is not judged: open space legitimately reads so. */
#ifndef IR_STILL_CODES
#define IR_STILL_CODES 3
#endif
#ifndef IR_STUCK_SWEEPS
#define IR_STUCK_SWEEPS 4
#endif

/* A sweep point is passed each time the heading has turned this far (1/256 turn, 16 =
 * 22.5°) since the last one, either way. */
#ifndef IR_SWEEP_BIN
#define IR_SWEEP_BIN 16
#endif

/* ---- Fold-back ---------------------------------------------------------------------------
 * Nearer than about 7 cm the output falls again (to the floor at contact), so a very near
 * object reads as farther. A ranger that has read nearer than IR_MIN_CM, or whose direction
 * a sonar reads nearer than IR_FOLD_SONAR_CM, keeps reporting IR_NEAR_CM (latched) until
 * - the robot has turned through IR_FOLD_SWEEPS sweep points (22.5-45°): by then the beam
 *   has left the object, or reads it anew (the robot never drives backwards, so only a turn
 *   or the object moving takes an object away from the front); or
 * - it reads nothing within 80 cm while every sonar whose cone holds its beam reads at least
 *   IR_FOLD_CLEAR_CM: the object has left the beam (a post passed). A folded-back object
 *   reads nothing only at contact; nearer than 7 cm it reads 15-30 cm and stays latched. */
#ifndef IR_FOLD_SONAR_CM
#define IR_FOLD_SONAR_CM 10
#endif
#ifndef IR_FOLD_CLEAR_CM
#define IR_FOLD_CLEAR_CM 20
#endif
#ifndef IR_FOLD_SWEEPS
#define IR_FOLD_SWEEPS 2
#endif

/* ---- Checks ----------------------------------------------------------------------------- */
#if IR_COUNT < 1 || IR_COUNT > 3
#error "ir_config.h: IR_COUNT must be 1..3 (ADC channels on PF0-PF2; the snapshot and telemetry show three)"
#endif
#if IR_NEAR_CM < 1 || IR_NEAR_CM >= IR_MIN_CM
#error "ir_config.h: IR_NEAR_CM must be 1..IR_MIN_CM-1"
#endif
#if IR_FLOOR_CODE < 1 || IR_FLOOR_CODE >= IR_CAL_V80_MIN
#error "ir_config.h: IR_FLOOR_CODE must lie below any part's 80 cm output"
#endif
#if IR_STUCK_SWEEPS < 2 || IR_STUCK_SWEEPS > 7 || IR_FOLD_SWEEPS < 1 || IR_FOLD_SWEEPS > 6
#error "ir_config.h: IR_STUCK_SWEEPS must be 2..7 and IR_FOLD_SWEEPS 1..6"
#endif
#if IR_SAMPLE_MS < 1 || IR_SAMPLE_MS > 200
#error "ir_config.h: IR_SAMPLE_MS must be 1..200"
#endif
#if IR_SWEEP_BIN < 4 || IR_SWEEP_BIN > 64
#error "ir_config.h: IR_SWEEP_BIN must be 4..64 (5.6..90 degrees)"
#endif

#endif
