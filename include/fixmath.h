/*
 * fixmath.h: fixed-point trigonometry and geometry for the firmware (portable, no float).
 *
 * Angle format: centidegrees (cdeg), 0.01°, CCW positive; a wrapped heading is an int16 in
 * (-18000, 18000]. Trig results: Q15 (32767 ≈ 1.0, saturated; -32767 ≈ -1.0).
 * Accuracy (tested against libm): sin/cos within 2 Q15 steps, atan2 within 0.02°, hypot
 * within 1 unit. Worst-case time on the AVR: sin/cos a table lookup and one multiply;
 * atan2 one 32-bit division; hypot a 16-step integer square root.
 */
#ifndef FIXMATH_H
#define FIXMATH_H

#include <stdint.h>

#include "compiler.h"

#define FX_DEG(d)  (100 * (int32_t)(d)) /* degrees -> centidegrees */
#define FX_Q15_ONE 32767

/* A count that stops at its largest value instead of wrapping to 0 (losses, faults, late
 * slots): n + 1, or n once n is 0xFFFF. Inline (ISRs count with it, and call nothing). */
static ALWAYS_INLINE uint16_t fx_sat_inc_u16(uint16_t n)
{
	return n != 0xFFFFu ? (uint16_t)(n + 1u) : n;
}

/* Wraps any angle in cdeg into (-18000, 18000]. */
int16_t fx_wrap_cdeg(int32_t cdeg);
/* sin of an angle in cdeg (any int32), Q15. */
int16_t fx_sin_q15(int32_t cdeg);
/* cos of an angle in cdeg (any int32), Q15. */
int16_t fx_cos_q15(int32_t cdeg);
/* Angle of the vector (x, y) in cdeg, (-18000, 18000]; 0 for (0, 0). */
int16_t fx_atan2_cdeg(int32_t y, int32_t x);
/* Floor of the square root. */
uint16_t fx_isqrt32(uint32_t v);
/* Length of (dx, dy), rounded down, for |dx|, |dy| < 2^30. */
uint32_t fx_hypot(int32_t dx, int32_t dy);
/* (v · q15) >> 15, rounded toward -inf: v scaled by a Q15 factor, e.g. a length by a cosine. */
int32_t fx_mul_q15(int32_t v, int16_t q15);

/* The AVR's multiplies (src/math/fixmath_mul_avr.S, a calling convention of their own:
 * a in r19:18, b in r21:20, the product in r25:22, only r0 and r26 clobbered). */
#if defined(__AVR__)
#define FX_MUL16_CALL(routine, a, b)                                                     \
	__extension__({                                                                      \
		register int16_t fx_a_ __asm__("r18") = (a);                                     \
		register int16_t fx_b_ __asm__("r20") = (int16_t)(b);                            \
		register int32_t fx_p_ __asm__("r22");                                           \
		__asm__("%~call " routine : "=r"(fx_p_) : "r"(fx_a_), "r"(fx_b_) : "r0", "r26"); \
		fx_p_;                                                                           \
	})
#endif

/* a · b, signed 16 x signed 16 -> signed 32 bits. On the AVR four hardware MULs in a routine
 * of their own: avr-gcc 5.4 -Os often widens both factors and calls its 32 x 32 multiply
 * (three times the cycles) when the factors come from wider values. */
static inline int32_t fx_mul16(int16_t a, int16_t b)
{
#if defined(__AVR__)
	return FX_MUL16_CALL("fx_mul16_avr", a, b);
#else
	return (int32_t)a * b;
#endif
}

/* a · b, signed 16 x unsigned 16 -> signed 32 bits (on the AVR as fx_mul16). */
static inline int32_t fx_mul16su(int16_t a, uint16_t b)
{
#if defined(__AVR__)
	return FX_MUL16_CALL("fx_mul16su_avr", a, b);
#else
	return (int32_t)a * b;
#endif
}

#endif
