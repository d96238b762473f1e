/*
 * fixmath_mul_avr.S: the two 16 x 16 -> 32-bit multiplies of fixmath.h for the AVR,
 * fx_mul16() (signed x signed) and fx_mul16su() (signed x unsigned), after Atmel's
 * application note AVR201 (four hardware MULs, the partial products summed with the
 * signs carried).
 *
 * Why not C: avr-gcc 5.4 -Os often widens both factors and calls its 32 x 32 multiply
 * when the factors come from wider values, three times the cycles; the navigation step
 * multiplies in its inner loops.
 *
 * Calling convention (its own, small, so that a call clobbers almost nothing; fixmath.h's
 * inline stubs bind the operands to these registers): a in r19:18, b in r21:20, the product
 * in r25:r22; r0 and r26 are scratch; everything else, the factors included, is kept, and
 * r1 is 0 on return. No RAM, no stack but the return address.
 */

/* The factors (kept). */
#define A_LO    r18
#define A_HI    r19
#define B_LO    r20
#define B_HI    r21
/* The product, least significant byte first. */
#define P0      r22
#define P1      r23
#define P2      r24
#define P3      r25
/* Scratch: a 0 for the carries (r1 holds MUL's high byte). */
#define ZERO    r26
/* MUL's product. */
#define PROD_LO r0
#define PROD_HI r1

/* Both in one section: they share their last cross product. */
	.section .text.fx_mul16_avr, "ax", @progbits

	.global fx_mul16su_avr
	.type   fx_mul16su_avr, @function
/* P = A · B, A signed, B unsigned. */
fx_mul16su_avr:
	clr     ZERO
	mulsu   A_HI, B_HI      /* signed high x unsigned high: bytes 2-3 */
	movw    P2, PROD_LO
	mul     A_LO, B_LO      /* low x low: bytes 0-1 */
	movw    P0, PROD_LO
	mul     A_LO, B_HI      /* unsigned low x unsigned high: no sign */
	add     P1, PROD_LO
	adc     P2, PROD_HI
	adc     P3, ZERO
	rjmp    .Lcross_a_hi    /* the other cross product is fx_mul16's */
	.size   fx_mul16su_avr, . - fx_mul16su_avr

	.global fx_mul16_avr
	.type   fx_mul16_avr, @function
/* P = A · B, both signed (the navigation's multiply: no jump). */
fx_mul16_avr:
	clr     ZERO
	muls    A_HI, B_HI      /* high x high, signed: bytes 2-3 */
	movw    P2, PROD_LO
	mul     A_LO, B_LO      /* low x low: bytes 0-1 */
	movw    P0, PROD_LO
	mulsu   B_HI, A_LO      /* signed high x low: bytes 1-2, the sign into byte 3 */
	sbc     P3, ZERO
	add     P1, PROD_LO
	adc     P2, PROD_HI
	adc     P3, ZERO
.Lcross_a_hi:                   /* A's signed high byte x B's low byte, in both */
	mulsu   A_HI, B_LO      /* bytes 1-2, the sign into byte 3 */
	sbc     P3, ZERO
	add     P1, PROD_LO
	adc     P2, PROD_HI
	adc     P3, ZERO
	clr     r1
	ret
	.size   fx_mul16_avr, . - fx_mul16_avr
