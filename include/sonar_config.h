/*
 * sonar_config.h: the tunables of the sonar bank (sonar.h), each with its unit.
 *
 * Every value is a default: override it with -D on the compiler line or edit it here. At run
 * time sonar_params_default() copies these into a sonar_params_t, which a program may change
 * before sonar_init() (sonar_bank_init() then checks it as the checks below check these).
 *
 * A slot is the fixed time one sensor owns the echo line (one sensor at a time: docs/design.md
 * §10):
 *
 *   slot start   trigger      echo must rise        echo high: 58 us per cm    guard  next slot
 *   |-- trig --|------ within RISE_TIMEOUT ------|---- up to (max + 0.5 cm) ----|------|
 *
 * so a slot must hold TRIG + 1 + RISE_TIMEOUT + echo(max_cm + 0.5 cm) + GUARD microseconds
 * (checked below for the defaults). Slot timing never depends on what the sensors do: a dead,
 * stuck or silent sensor uses its slot and the others keep their period.
 */
#ifndef SONAR_CONFIG_H
#define SONAR_CONFIG_H

#include "robot.h"

/* ---- Speed of sound: the one place it is written --------------------------------------
 * The HC-SR04 datasheet's figure: 58 us of echo per cm of range (there and back) at 20 °C.
 * Other air temperatures scale it by sqrt(T_ref / T) in kelvin (ideal gas), so no second
 * speed constant exists anywhere (sonar.c, "Conversion"). */
#ifndef SONAR_US_PER_CM_X100
#define SONAR_US_PER_CM_X100 5800 /* echo microseconds per cm, x100, at SONAR_TEMP_REF_DC */
#endif
#ifndef SONAR_TEMP_REF_DC
#define SONAR_TEMP_REF_DC 200 /* temperature of that figure, 0.1 °C (20.0 °C) */
#endif
#ifndef SONAR_TEMP_DEFAULT_DC
#define SONAR_TEMP_DEFAULT_DC SONAR_TEMP_REF_DC /* air temperature assumed at boot, 0.1 °C */
#endif
#define SONAR_TEMP_MIN_DC     (-400) /* sonar_set_temperature_dC() accepts -40.0 .. */
#define SONAR_TEMP_MAX_DC     850    /* .. +85.0 °C (the module's rated range) */

/* ---- Timebase: Timer3 (ICP3 = PE7) at F_CPU / 8 ------------------------------------- */
#define SONAR_TIMER_PRESCALER 8
#define SONAR_TICKS_PER_US    2 /* 16 MHz / 8: 0.5 us a tick, 0.0086 cm of range */

/* ---- Ranges (cm) ------------------------------------------------------------------- */
#define SONAR_MIN_CM          ROBOT_SONAR_MIN_CM /* shorter echoes are rejected (2 cm) */
#define SONAR_MAX_CM_LIMIT    ROBOT_SONAR_MAX_CM /* largest max range accepted (400 cm) */
#ifndef SONAR_MAX_CM
#define SONAR_MAX_CM 300 /* default max range; beyond it = "nothing within" */
#endif
/* Per sensor (index 0..4 = bearing -60..+60°): one max range each, as a list that
 * initialises an array ({ SONAR_MAX_CM_EACH }); default SONAR_MAX_CM for all, e.g.
 * -D'SONAR_MAX_CM_EACH=300,300,200,300,300' for a shorter centre sensor. */
#ifndef SONAR_MAX_CM_EACH
#define SONAR_MAX_CM_EACH SONAR_MAX_CM, SONAR_MAX_CM, SONAR_MAX_CM, SONAR_MAX_CM, SONAR_MAX_CM
#endif

/* ---- Slots and timing (us) ---------------------------------------------------------- */
#ifndef SONAR_SLOT_US
#define SONAR_SLOT_US 20000 /* default slot: 5 x 20 ms = a full scan in 100 ms */
#endif
/* Per sensor, as SONAR_MAX_CM_EACH: the slot of each (default SONAR_SLOT_US for all). */
#ifndef SONAR_SLOT_US_EACH
#define SONAR_SLOT_US_EACH SONAR_SLOT_US, SONAR_SLOT_US, SONAR_SLOT_US, SONAR_SLOT_US, SONAR_SLOT_US
#endif
#define SONAR_SLOT_US_MIN   1000  /* accepted slot lengths; the upper bound keeps one */
#define SONAR_SLOT_US_LIMIT 32000 /* slot within one 16-bit Timer3 period (32.77 ms) */
#ifndef SONAR_TRIG_US
#define SONAR_TRIG_US 12 /* trigger pulse; the module needs >= 10 us */
#endif
/* echo must rise this soon after the trigger, else the sensor is dead. Genuine HC-SR04s rise
 * ~0.45 ms after the trigger, some clones ~2.3 ms. */
#ifndef SONAR_RISE_TIMEOUT_US
#define SONAR_RISE_TIMEOUT_US 2400
#endif
#define SONAR_RISE_TIMEOUT_US_MIN 500 /* accepted rise timeouts */
#define SONAR_RISE_TIMEOUT_US_MAX 10000
/* end of the echo window to the next slot: room for the ISRs that close one slot and open the
 * next */
#ifndef SONAR_GUARD_US
#define SONAR_GUARD_US 100
#endif
/* least time between two triggers of one sensor: an HC-SR04 that hears nothing holds its echo
 * high for about 38 ms and would read as stuck */
#ifndef SONAR_REVISIT_MIN_US
#define SONAR_REVISIT_MIN_US 40000
#endif

/* ---- Firing order ----------------------------------------------------------------------
 * Sensor indices in firing order, repeated forever; one pass is one scan (sonar_bank_t.scans).
 * Every sensor must appear. Plain round robin by default. A front-weighted order such as
 * { 2, 1, 0, 2, 3, 4 } fires the centre sensor every 3 slots (60 ms) and the others every 6
 * (120 ms); { 0, 2, 4, 1, 3 } never fires neighbours back to back (less crosstalk between
 * overlapping cones). Keep the default until navigation shows that an order helps. */
#ifndef SONAR_ORDER
/* Braced initialiser: clang-format would lay its braces out as a block. */
/* clang-format off */
#define SONAR_ORDER { 0, 1, 2, 3, 4 }
/* clang-format on */
#endif
/* longest order accepted: the centre every other slot ({ 2, 0, 2, 1, 2, 3, 2, 4 }) fits; 1 byte
 * of RAM each */
#define SONAR_ORDER_MAX 8

/* ---- Filter and mailbox ---------------------------------------------------------------- */
/* median window (1, 3 or 5 readings); also the run of good readings a sensor needs to be OK
 * again. The windows are sized for it (2 bytes of RAM per sensor and reading): a run-time
 * filter_len may be shorter, never longer */
#ifndef SONAR_FILTER_LEN
#define SONAR_FILTER_LEN 3
#endif
#define SONAR_FILTER_MAX 5 /* the longest median the core computes */
/* raw results the ISRs can hold for sonar_poll(): a power of 2; 4 slots = 80 ms of slack at
 * defaults, 16 times the main loop's longest pass (5 bytes of RAM each) */
#ifndef SONAR_MAILBOX_LEN
#define SONAR_MAILBOX_LEN 4
#endif

/* ---- Checks ---------------------------------------------------------------------------- */
/* Microseconds a slot needs for a sensor of max range cm (see the top); sonar.c uses the
 * same expression at run time, so the defaults pass here iff they pass there. Echo time of
 * cm_x2 half-centimetres, rounded up; no casts, so that #if can evaluate them. */
#define SONAR_ECHO_US(cm_x2) ((1UL * SONAR_US_PER_CM_X100 * (cm_x2) + 199UL) / 200UL)
#define SONAR_SLOT_NEED_US(max_cm, trig_us, rise_us) \
	(1UL * (trig_us) + 1UL + (rise_us) + SONAR_ECHO_US(2UL * (max_cm) + 1UL) + SONAR_GUARD_US)

#if ROBOT_SONAR_COUNT != 5
#error "sonar_config.h: the per-sensor lists (SONAR_MAX_CM_EACH, SONAR_SLOT_US_EACH) are written for five sensors"
#endif
#if SONAR_TRIG_US < 10 || SONAR_TRIG_US > 100
#error "sonar_config.h: SONAR_TRIG_US must be 10..100 us (the HC-SR04 needs >= 10 us)"
#endif
#if SONAR_RISE_TIMEOUT_US < SONAR_RISE_TIMEOUT_US_MIN || \
		SONAR_RISE_TIMEOUT_US > SONAR_RISE_TIMEOUT_US_MAX
#error "sonar_config.h: SONAR_RISE_TIMEOUT_US out of range"
#endif
#if SONAR_FILTER_LEN != 1 && SONAR_FILTER_LEN != 3 && SONAR_FILTER_LEN != 5
#error "sonar_config.h: SONAR_FILTER_LEN must be 1, 3 or 5"
#endif
#if (SONAR_MAILBOX_LEN & (SONAR_MAILBOX_LEN - 1)) != 0 || SONAR_MAILBOX_LEN < 2 || \
		SONAR_MAILBOX_LEN > 128
#error "sonar_config.h: SONAR_MAILBOX_LEN must be a power of 2, 2..128"
#endif
#if SONAR_TEMP_DEFAULT_DC < SONAR_TEMP_MIN_DC || SONAR_TEMP_DEFAULT_DC > SONAR_TEMP_MAX_DC
#error "sonar_config.h: SONAR_TEMP_DEFAULT_DC out of range"
#endif
/* The per-sensor lists, checked item by item: f(x), or f(x, y) for a max range and its
 * slot, true for each of the five sensors. */
#define SONAR_EACH5_(f, a0, a1, a2, a3, a4) (f(a0) && f(a1) && f(a2) && f(a3) && f(a4))
#define SONAR_EACH(f, list)                 SONAR_EACH5_(f, list)
#define SONAR_PAIRS5_(f, a0, a1, a2, a3, a4, b0, b1, b2, b3, b4) \
	(f(a0, b0) && f(a1, b1) && f(a2, b2) && f(a3, b3) && f(a4, b4))
#define SONAR_PAIRS(f, list_a, list_b) SONAR_PAIRS5_(f, list_a, list_b)
#define SONAR_MAX_CM_OK_(cm)           ((cm) > SONAR_MIN_CM && (cm) <= SONAR_MAX_CM_LIMIT)
#define SONAR_SLOT_US_OK_(us)          ((us) <= SONAR_SLOT_US_LIMIT)
#define SONAR_SLOT_HOLDS_(cm, us) \
	(SONAR_SLOT_NEED_US(cm, SONAR_TRIG_US, SONAR_RISE_TIMEOUT_US) <= (us))
#if !SONAR_EACH(SONAR_MAX_CM_OK_, SONAR_MAX_CM_EACH)
#error "sonar_config.h: a max range (SONAR_MAX_CM_EACH) is outside SONAR_MIN_CM+1 .. SONAR_MAX_CM_LIMIT"
#endif
#if !SONAR_EACH(SONAR_SLOT_US_OK_, SONAR_SLOT_US_EACH)
#error "sonar_config.h: a slot (SONAR_SLOT_US_EACH) is longer than SONAR_SLOT_US_LIMIT (one Timer3 period)"
#endif
#if !SONAR_PAIRS(SONAR_SLOT_HOLDS_, SONAR_MAX_CM_EACH, SONAR_SLOT_US_EACH)
#error "sonar_config.h: a sensor's slot cannot hold its max-range echo: lengthen its SONAR_SLOT_US_EACH or shorten its SONAR_MAX_CM_EACH / SONAR_RISE_TIMEOUT_US"
#endif

#endif
