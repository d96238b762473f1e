/*
 * fuzzy_eval_avr.S: fuzzy_eval() of fuzzy.h for the AVR, the same steps as the C in fuzzy.c
 * and bit for bit the same results (test/sim/fuzzy_avr compares the two builds point by
 * point over six systems). The C is the reference and the host build; fuzzy.c explains
 * the method. avr-gcc 5.4 compiled that C to twice the cycles and more: it keeps pointers
 * to RAM in X, which has no displacement, while Z reads flash, and it spills to the stack
 * what this routine keeps in registers.
 *
 * Calling convention (avr-gcc): e in r24:25, in0 r22:23, in1 r20:21, side r18, r r16:17;
 * r2..r17 and Y (r28:29) are saved; r0 is scratch; r1 is 0 on return. Stack: 18 saved
 * registers, a 33-byte frame (Y+1..), 2 more bytes in step 3 and 7 + 2 for an overlap
 * piece of its own, and fuzzy_membership()'s own use.
 *
 * On the ATmega2560 (a 3-byte program counter) the same code holds: every frame access is
 * from Y, set after the pushes, so no offset counts a return address; rcall pushes 3 bytes
 * there instead of 2 (the stack figure above grows by 1 byte a call level); there is no
 * icall (EIND unused); lpm reads the low 64 KB of flash, where the linker puts .progmem
 * (the tables, right after the vectors) and where a 16-bit data pointer to flash can only
 * point anyway.
 *
 * Table and struct offsets come from fuzzy_layout.h, which fuzzy.c checks against the C
 * structs. Subroutines (local labels): .Lfuzzify (one input), .Lfire_row and .Lfire_cell
 * (the rule cells), .Ladd_piece (area and moment of one piece), .Lquotient_digit (one
 * digit of the centroid's division).
 */
#include <avr/io.h>

#include "fuzzy_layout.h"

/* ---- The frame (Y+1..): memberships, first terms, clip heights, saved arguments ----- */
#define FRAME_MU00      1   /* in0's first active term's membership (2 bytes) */
#define FRAME_MU01      3   /* in0's next term's */
#define FRAME_MU10      5   /* in1's first active term's */
#define FRAME_MU11      7   /* in1's next term's */
#define FRAME_FIRST0    9   /* index of in0's first active term */
#define FRAME_FIRST1    10  /* (in1's index stays in FIRST) */
#define FRAME_HEIGHT    11  /* height[FZL_MAX_TERMS]: clip height of each fired term */
#define FRAME_E         27  /* the arguments e, r, side and in1 */
#define FRAME_R         29
#define FRAME_SIDE      31
#define FRAME_IN1       32
#define FRAME_SIZE      33
/* From a term's constants (after its a..d) to the next term's a. */
#define NEXT_TERM       (FZL_OUT_TERM_SIZE - FZL_OUT_TERM_L6)

/* ---- Registers by step (r0, r1: MUL's product; r1 = 0 outside it) ------------------- */
/* Pointers, as avr-libc names them. */
#define XL r26
#define XH r27
#define YL r28
#define YH r29
#define ZL r30
#define ZH r31
/* Steps 0-2 (fuzzify, fire, the side rule). */
#define MU_FIRST_L  r2      /* .Lfuzzify's results: the first active term's membership */
#define MU_FIRST_H  r3
#define MU_NEXT_L   r4      /* ... and the next term's */
#define MU_NEXT_H   r5
#define TERM_L      r6      /* .Lfuzzify: the term at hand (flash) */
#define TERM_H      r7
#define INPUT_L     r8      /* .Lfuzzify: x, clamped to the universe */
#define INPUT_H     r9
#define FIRST       r10     /* .Lfuzzify: the first active term's index */
#define AFTER       r11     /* .Lfuzzify: terms after the one at hand */
#define SYS_L       r12     /* e->sys (flash) */
#define SYS_H       r13
#define LAST        r14     /* .Lfuzzify: n_terms - 1 */
#define BOUND_L     r24     /* .Lfuzzify: min, max, a term's d */
#define BOUND_H     r25
#define C_L         r22     /* .Lfuzzify: a term's c */
#define C_H         r23
#define MASK        r2      /* fired output terms, a bit each */
#define N_FIRED     r4      /* fired rules */
#define SIDE        r5      /* σ: 0 = L, 1 = R; T = a two-sided cell fired */
#define N_COLS      r6      /* in[1].n_terms */
#define ROW_BYTES   r7      /* 3·n_cols: from a cell to the one below */
#define ROW2_L      r8      /* the second row's first cell */
#define ROW2_H      r9
#define CELL_L      r14     /* .Lfire_cell: Z saved */
#define CELL_H      r15
#define M0_L        r16     /* the row's membership */
#define M0_H        r17
#define M1_L        r18     /* the column's */
#define M1_H        r19
#define CELL        r20     /* the first cell's offset in the matrix */
#define W_L         r20     /* w = min(m0, m1) */
#define W_H         r21
#define TERM_SL     r22     /* a cell's consequents for σ = L and σ = R, then scratch */
#define TERM_SR     r23
#define NUMBER      r24     /* the cell's rule number */
#define CONSEQ      r25     /* k = out[σ] */
#define RULES_L     r24     /* sys->rules (flash) */
#define RULES_H     r25
#define LEFT        r24     /* the fired terms on the left (θ >= 0) */
/* Steps 3-4 (area and moment, the centroid). */
#define AREA0       r2      /* 6·area, Q15, modulo 2^32 */
#define AREA1       r3
#define AREA2       r4
#define AREA3       r5
#define MOM0        r6      /* 6·moment, Q15, modulo 2^32 */
#define MOM1        r7
#define MOM2        r8
#define MOM3        r9
#define ZERO        r10     /* 0 */
#define PENDING        r11     /* the fired terms from k on, a bit each */
#define FLAGS       r12     /* FUZZY_FLAG_* */
#define OWN         r13     /* 1: the piece is term k itself (its constants in flash) */
#define X0          r14     /* the piece: x0, x1, x2, x3 (see fuzzy.c) */
#define X1          r15
#define X2          r24
#define X3          r25
#define K           r16     /* the first fired term's index */
#define TERM_BYTES  r17
#define K_L         r16     /* .Ladd_piece: the constant at hand */
#define K_H         r17
#define HN_L        r18     /* h of term k+1 */
#define HN_H        r19
#define H2_L        r18     /* .Ladd_piece: h² (Q15) */
#define H2_H        r19
#define HV_L        r20     /* min(h, h_next, pair_peak[k]) */
#define HV_H        r21
#define H3_L        r20     /* .Ladd_piece: h³ (Q15) */
#define H3_H        r21
#define H_L         r22     /* the piece's clip height h */
#define H_H         r23
#define NUM0        r16     /* moment·scale */
#define NUM1        r17
#define NUM2        r18
#define NUM3        r19
#define SCALE_L     r20     /* out.scale */
#define SCALE_H     r21
#define Q_L         r24     /* the quotient */
#define Q_H         r25
#define DIV_L       r3      /* .Lquotient_digit: the area, normalised (top bit set) */
#define DIV_H       r4
#define U0          r17     /* .Lquotient_digit: the dividend U, then the remainder */
#define U1          r18
#define U2          r19
#define U3          r21     /* its sign */
#define RCP         r20     /* floor(65535 / DIV_H) - 256 */
#define EST         r22
#define DIGIT       r24

/* acc(a0..a3) += k(kl:kh, signed) · h(hl:hh, unsigned), modulo 2^32: four byte products;
 * MULSU makes the high byte of k signed and leaves the product's sign in the carry, which
 * SBC turns into the sign extension of the top byte. 22 cycles. */
.macro FZ_MAC a0, a1, a2, a3, kl, kh, hl, hh
        mulsu \kh, \hl
        sbc   \a3, ZERO
        add   \a1, r0
        adc   \a2, r1
        adc   \a3, ZERO
        mulsu \kh, \hh
        add   \a2, r0
        adc   \a3, r1
        mul   \kl, \hh
        add   \a1, r0
        adc   \a2, r1
        adc   \a3, ZERO
        mul   \kl, \hl
        add   \a0, r0
        adc   \a1, r1
        adc   \a2, ZERO
        adc   \a3, ZERO
.endm
/* K *= 3 (r0:1 as scratch). */
.macro FZ_TIMES3
        movw  r0, K_L
        lsl   r0
        rol   r1
        add   K_L, r0
        adc   K_H, r1
.endm
/* K = the signed byte x; K += or -= the signed byte x: the byte with carry, then the high
 * byte corrected for x's sign extension (-256 when x < 0). */
.macro FZ_SETX x
        mov   K_L, \x
        clr   K_H
        sbrc  K_L, 7
        com   K_H
.endm
.macro FZ_ADDX x
        add   K_L, \x
        adc   K_H, ZERO
        sbrc  \x, 7
        dec   K_H
.endm
.macro FZ_SUBX x
        sub   K_L, \x
        sbc   K_H, ZERO
        sbrc  \x, 7
        inc   K_H
.endm
/* K = the next constant of term k from flash (Z+), negated when neg = 1. */
.macro FZ_LPMK neg
        lpm   K_L, Z+
        lpm   K_H, Z+
.if \neg
        com   K_H
        neg   K_L
        sbci  K_H, 0xFF
.endif
.endm

        .section .text.fuzzy_eval,"ax",@progbits
        .global fuzzy_eval
        .type fuzzy_eval, @function

fuzzy_eval:
        push  r2
        push  r3
        push  r4
        push  r5
        push  r6
        push  r7
        push  r8
        push  r9
        push  r10
        push  r11
        push  r12
        push  r13
        push  r14
        push  r15
        push  r16
        push  r17
        push  r28
        push  r29
        in    YL, _SFR_IO_ADDR(SPL)
        in    YH, _SFR_IO_ADDR(SPH)
        sbiw  YL, FRAME_SIZE
        in    r0, _SFR_IO_ADDR(SREG)
        cli
        out   _SFR_IO_ADDR(SPH), YH
        out   _SFR_IO_ADDR(SREG), r0
        out   _SFR_IO_ADDR(SPL), YL
        std   Y+FRAME_E, r24
        std   Y+FRAME_E+1, r25
        std   Y+FRAME_R, r16
        std   Y+FRAME_R+1, r17
        std   Y+FRAME_IN1, r20
        std   Y+FRAME_IN1+1, r21
        clr   SIDE                      /* σ = R iff side == FUZZY_SIDE_R, else L */
        cpi   r18, FZL_SIDE_R
        brne  .Lside_chosen
        inc   SIDE
.Lside_chosen:
        std   Y+FRAME_SIDE, SIDE
        movw  ZL, r16
        std   Z+FZL_RESULT_SIDE, SIDE   /* r->side */

/* ---- 0. Fuzzify both inputs; sys stays in SYS. */
        movw  XL, r24
        ld    SYS_L, X+
        ld    SYS_H, X
        movw  ZL, SYS_L                 /* &sys->in[0] */
        movw  INPUT_L, r22
        rcall .Lfuzzify
        std   Y+FRAME_MU00, MU_FIRST_L
        std   Y+FRAME_MU00+1, MU_FIRST_H
        std   Y+FRAME_MU01, MU_NEXT_L
        std   Y+FRAME_MU01+1, MU_NEXT_H
        std   Y+FRAME_FIRST0, FIRST
        movw  ZL, SYS_L
        adiw  ZL, FZL_SYS_IN1
        ldd   INPUT_L, Y+FRAME_IN1
        ldd   INPUT_H, Y+FRAME_IN1+1
        rcall .Lfuzzify
        std   Y+FRAME_MU10, MU_FIRST_L
        std   Y+FRAME_MU10+1, MU_FIRST_H
        std   Y+FRAME_MU11, MU_NEXT_L
        std   Y+FRAME_MU11+1, MU_NEXT_H

/* ---- 1. Fire the cells: Z = &rules[first0·n_cols + first1], 3 bytes a cell; the
 * second row 3·n_cols on (ROW2). */
        movw  ZL, SYS_L
        adiw  ZL, FZL_SYS_IN1_N_TERMS
        lpm   N_COLS, Z                 /* n_cols */
        adiw  ZL, FZL_SYS_RULES-FZL_SYS_IN1_N_TERMS
        lpm   RULES_L, Z+
        lpm   RULES_H, Z
        ldd   CELL, Y+FRAME_FIRST0
        mul   CELL, N_COLS
        add   r0, FIRST                 /* + first1 (from .Lfuzzify): < 64 cells */
        clr   r1
        mov   CELL, r0
        lsl   CELL
        add   CELL, r0                  /* FZL_RULE_SIZE = 3 bytes a cell: < 192 */
        movw  ZL, RULES_L
        add   ZL, CELL
        adc   ZH, r1
        mov   ROW_BYTES, N_COLS
        lsl   ROW_BYTES
        add   ROW_BYTES, N_COLS
        movw  ROW2_L, ZL
        add   ROW2_L, ROW_BYTES
        adc   ROW2_H, r1
        ldd   XL, Y+FRAME_R             /* X = r->fired */
        ldd   XH, Y+FRAME_R+1
        adiw  XL, FZL_RESULT_FIRED
        ldd   SIDE, Y+FRAME_SIDE
        clr   MASK
        clr   N_FIRED
        clt
        ldd   M0_L, Y+FRAME_MU00
        ldd   M0_H, Y+FRAME_MU00+1
        rcall .Lfire_row
        movw  ZL, ROW2_L
        ldd   M0_L, Y+FRAME_MU01
        ldd   M0_H, Y+FRAME_MU01+1
        rcall .Lfire_row
        ldd   ZL, Y+FRAME_R
        ldd   ZH, Y+FRAME_R+1
        std   Z+FZL_RESULT_N_FIRED, N_FIRED

/* ---- 2. The side rule: fired terms on both sides of 0 -> the σ side only. */
        clr   FLAGS
        bld   FLAGS, 1                  /* FZL_FLAG_TWO_SIDED = bit 1 */
        ldd   XL, Y+FRAME_E
        ldd   XH, Y+FRAME_E+1
        ld    ZL, X+                    /* Z = sys, X = e->pair_peak */
        ld    ZH, X+
        adiw  XL, FZL_ENGINE_LEFT_TERMS-FZL_ENGINE_PAIR_PEAK
        ld    LEFT, X
        sbiw  XL, FZL_ENGINE_LEFT_TERMS-FZL_ENGINE_PAIR_PEAK
        and   LEFT, MASK
        breq  .Lside_done               /* nothing on the left */
        cp    LEFT, MASK
        breq  .Lside_done               /* everything on the left */
        adiw  ZL, FZL_SYS_OUT_MAMDANI
        lpm   r25, Z
        sbiw  ZL, FZL_SYS_OUT_MAMDANI
        tst   r25
        brne  .Lside_done               /* a plain Mamdani system: no side rule */
        ldi   r25, FZL_FLAG_SPLIT
        or    FLAGS, r25
        sbrc  SIDE, 0
        eor   LEFT, MASK                /* σ = R: the right-hand terms */
        mov   MASK, LEFT
.Lside_done:
        mov   PENDING, MASK

/* ---- 3. Area and moment, term by term. First skip to the first fired term: its
 * index K (the mask is never empty: every fired rule has a term). */
        adiw  ZL, FZL_SYS_OUT_TERMS
        lpm   r24, Z+
        lpm   r25, Z
        movw  ZL, r24                   /* Z = terms */
        push  YL                        /* the frame, for step 4 */
        push  YH
        movw  r24, YL                   /* X = &height[0], Y = pair_peak */
        movw  YL, XL
        movw  XL, r24
        adiw  XL, FRAME_HEIGHT
        clr   ZERO
        clr   AREA0
        clr   AREA1
        movw  AREA2, AREA0
        movw  MOM0, AREA0
        movw  MOM2, AREA0
        tst   PENDING
        brne  .Lsum_first
        rjmp  .Lcentroid                /* nothing fired */
.Lsum_first:
        clr   K
        rjmp  .Lfind_first
.Lfind_first_next:
        lsr   PENDING
        inc   K
.Lfind_first:
        sbrs  PENDING, 0
        rjmp  .Lfind_first_next
        ldi   TERM_BYTES, FZL_OUT_TERM_SIZE /* Z += 14k, X += 2k, Y += 2k */
        mul   K, TERM_BYTES
        add   ZL, r0
        adc   ZH, r1
        lsl   K
        add   XL, K
        adc   XH, ZERO
        add   YL, K
        adc   YH, ZERO
        clt
.Lnext_term:
        lsr   PENDING                      /* C = term k fired; bit 0 now: term k+1 fired */
        brcs  .Lterm_fired
        adiw  XL, 2
        adiw  YL, 2
        adiw  ZL, FZL_OUT_TERM_SIZE
        rjmp  .Lnext_term
.Lterm_fired:
        ld    H_L, X+                   /* h = height[k] */
        ld    H_H, X+
        clr   OWN
        brts  .Lleft_edge_carried
        inc   OWN                       /* own left edge: term k's piece, unless folded right */
        lpm   X0, Z+                    /* x0 = a, x1 = b */
        lpm   X1, Z+
        rjmp  .Lright_edge
.Lleft_edge_carried:
        adiw  ZL, 2                     /* left edge carried in */
.Lright_edge:
        lpm   X2, Z+                    /* x2 = c, x3 = d */
        lpm   X3, Z+
        clt                             /* Z = &terms[k].l6; terms[k+1] at Z + NEXT_TERM */
        sbrs  PENDING, 0
        rjmp  .Ladd_term_piece          /* no fired neighbour on the right */
        ld    HN_L, X+                  /* h_next = height[k+1] */
        ld    HN_H, X
        sbiw  XL, 1
        ldd   HV_L, Y+0                 /* hv = min(h, h_next, pair_peak[k]) */
        ldd   HV_H, Y+1
        cp    H_L, HV_L
        cpc   H_H, HV_H
        brcc  .Lhv_min_next
        movw  HV_L, H_L
.Lhv_min_next:
        cp    HN_L, HV_L
        cpc   HN_H, HV_H
        brcc  .Lhv_known
        movw  HV_L, HN_L
.Lhv_known:
        cp    HV_L, HN_L
        cpc   HV_H, HN_H
        brne  .Lhv_not_next
        set                             /* hv = h_next: the overlap goes with k+1 */
        cp    H_L, HN_L
        cpc   H_H, HN_H
        brne  .Ladd_term_piece
        rjmp  .Lterm_done               /* h = h_next: one piece with k+1 (x0, x1 kept) */
.Lhv_not_next:
        cp    HV_L, H_L
        cpc   HV_H, H_H
        brne  .Lhv_is_peak
        clr   OWN                       /* hv = h: right edge = k+1's rising one, run back */
        adiw  ZL, NEXT_TERM             /* k+1's a and b */
        lpm   X3, Z+
        lpm   X2, Z
        sbiw  ZL, NEXT_TERM + 1
        rjmp  .Ladd_term_piece
.Lhv_is_peak:
        cp    HV_L, ZERO                /* hv = peak: the overlap on its own (none if 0) */
        cpc   HV_H, ZERO
        breq  .Ladd_term_piece
        push  OWN
        push  X0
        push  X1
        push  X2
        push  X3
        push  H_L
        push  H_H
        clr   OWN
        mov   X0, X3                    /* (d, c, b', a') at hv */
        mov   X1, X2
        adiw  ZL, NEXT_TERM             /* k+1's a and b */
        lpm   X3, Z+
        lpm   X2, Z
        sbiw  ZL, NEXT_TERM + 1
        movw  H_L, HV_L
        rcall .Ladd_piece
        pop   H_H
        pop   H_L
        pop   X3
        pop   X2
        pop   X1
        pop   X0
        pop   OWN
.Ladd_term_piece:
        rcall .Ladd_piece               /* term k's piece at h */
        brtc  .Lterm_done
        mov   X0, X3                    /* k+1's left edge: k's falling edge, run back */
        mov   X1, X2
.Lterm_done:
        tst   PENDING
        breq  .Lcentroid                /* no fired term left */
        adiw  YL, 2
        adiw  ZL, NEXT_TERM
        rjmp  .Lnext_term
/* ---- 4. The centroid: round(moment·scale / area), saturated to ±0x7FFF. */
.Lcentroid:
        pop   YH                        /* Y = the frame; Z = sys; X = r */
        pop   YL
        ldd   XL, Y+FRAME_E
        ldd   XH, Y+FRAME_E+1
        ld    ZL, X+
        ld    ZH, X
        ldd   XL, Y+FRAME_R
        ldd   XH, Y+FRAME_R+1
        mov   r0, AREA0                 /* (int32) area <= 0: nothing fired */
        or    r0, AREA1
        or    r0, AREA2
        or    r0, AREA3
        breq  .Larea_not_positive
        sbrs  AREA3, 7
        rjmp  .Larea_positive
.Larea_not_positive:
        rjmp  .Lnone_fired
.Larea_positive:
        adiw  XL, FZL_RESULT_FLAGS
        st    X, FLAGS
        sbiw  XL, FZL_RESULT_FLAGS
        clt                             /* T = moment < 0; moment = |moment| */
        sbrs  MOM3, 7
        rjmp  .Larea_normalise
        set
        com   MOM0
        com   MOM1
        com   MOM2
        com   MOM3
        sec
        adc   MOM0, ZERO
        adc   MOM1, ZERO
        adc   MOM2, ZERO
        adc   MOM3, ZERO
/* Area to 16 significant bits (AREA2:1), moment along (MOM3:2:1): usually the area has
 * 17..24 bits; then shift both up until bit 23 is set and drop the low byte (the
 * moment, under 2^7 times the area, cannot overflow). The same quotient as shifting
 * down, as the C does. */
.Larea_normalise:
        tst   AREA3
        breq  .Larea_below_2_24
        rjmp  .Lshift_down_test         /* 25..27 bits: AREA3:2:1 is the area a byte down, MOM3:2:1
	                                       the moment; then bits down */
.Lshift_down:
        lsr   AREA3
        ror   AREA2
        ror   AREA1
        lsr   MOM3
        ror   MOM2
        ror   MOM1
.Lshift_down_test:
        tst   AREA3
        brne  .Lshift_down
        rjmp  .Lscale_moment
.Larea_below_2_24:
        tst   AREA2
        brne  .Lshift_up_test
        mov   AREA2, AREA1              /* under 2^16: as it is */
        mov   AREA1, AREA0
        mov   MOM3, MOM2
        mov   MOM2, MOM1
        mov   MOM1, MOM0
        rjmp  .Lscale_moment
.Lshift_up:
        lsl   AREA0                     /* 17..24 bits: up until bit 23, then a byte down */
        rol   AREA1
        rol   AREA2
        lsl   MOM0
        rol   MOM1
        rol   MOM2
        rol   MOM3
.Lshift_up_test:
        sbrs  AREA2, 7
        rjmp  .Lshift_up
/* NUM = moment (MOM3:2:1, < 2^23) · scale */
.Lscale_moment:
        adiw  ZL, FZL_SYS_OUT_SCALE
        lpm   SCALE_L, Z+
        lpm   SCALE_H, Z
        mul   MOM1, SCALE_L
        movw  NUM0, r0
        mul   MOM2, SCALE_H
        movw  NUM2, r0
        mul   MOM1, SCALE_H
        add   NUM1, r0
        adc   NUM2, r1
        adc   NUM3, ZERO
        mul   MOM2, SCALE_L
        add   NUM1, r0
        adc   NUM2, r1
        adc   NUM3, ZERO
        mul   MOM3, SCALE_L
        add   NUM2, r0
        adc   NUM3, r1
        mul   MOM3, SCALE_H
        add   NUM3, r0
/* q = round(num / area) half up = (floor(2·num / area) + 1) / 2, saturated to
 * 0x7FFF: 2·num < area·2^16, or else beyond ±90 units x scale (not for a valid
 * table). The 16-bit quotient of 2·num by the area in two base-256 digits (Knuth's
 * algorithm D), each estimated from a reciprocal of the area's high byte and
 * corrected by at most two steps either way (.Lquotient_digit): Q_H, then Q_L. */
        lsl   NUM0
        rol   NUM1
        rol   NUM2
        rol   NUM3
        brcs  .Lsaturate
        cp    NUM2, AREA1
        cpc   NUM3, AREA2
        brcc  .Lsaturate
        rjmp  .Lnormalise_test
.Lnormalise_divisor:
        lsl   AREA1                     /* an area under 2^15: normalise (both scaled alike,
	                                       2·num stays under area·2^16) */
        rol   AREA2
        lsl   NUM0
        rol   NUM1
        rol   NUM2
        rol   NUM3
.Lnormalise_test:
        sbrs  AREA2, 7
        rjmp  .Lnormalise_divisor
        ldi   ZL, lo8(fuzzy_rcp - 128)  /* RCP = floor(65535 / DIV_H) - 256 */
        ldi   ZH, hi8(fuzzy_rcp - 128)
        add   ZL, AREA2
        adc   ZH, ZERO
        lpm   SCALE_L, Z
        rcall .Lquotient_digit          /* the high digit, from NUM3:2:1 */
        mov   Q_H, Q_L
        mov   NUM3, NUM2                /* the low digit, from remainder:NUM0 */
        mov   NUM2, NUM1
        mov   NUM1, NUM0
        rcall .Lquotient_digit
        movw  NUM0, Q_L
        movw  Q_L, NUM0
        adiw  Q_L, 1
        ror   Q_H                       /* the 17-bit sum halved */
        ror   Q_L
        sbrc  Q_H, 7                    /* 2^15: saturated */
        sbiw  Q_L, 1
.Lapply_sign:
        brtc  .Lstore_out
        com   Q_H                       /* negative moment */
        neg   Q_L
        sbci  Q_H, 0xFF
        rjmp  .Lstore_out
.Lsaturate:
        ldi   Q_L, 0xFF
        ldi   Q_H, 0x7F
        rjmp  .Lapply_sign
.Lnone_fired:
        ldi   Q_L, FZL_FLAG_NONE_FIRED
        or    FLAGS, Q_L
        adiw  XL, FZL_RESULT_FLAGS
        st    X, FLAGS
        sbiw  XL, FZL_RESULT_FLAGS
        clr   Q_L
        clr   Q_H
.Lstore_out:
        st    X+, Q_L                   /* r->out */
        st    X, Q_H
        clr   r1
        adiw  YL, FRAME_SIZE
        in    r0, _SFR_IO_ADDR(SREG)
        cli
        out   _SFR_IO_ADDR(SPH), YH
        out   _SFR_IO_ADDR(SREG), r0
        out   _SFR_IO_ADDR(SPL), YL
        pop   r29
        pop   r28
        pop   r17
        pop   r16
        pop   r15
        pop   r14
        pop   r13
        pop   r12
        pop   r11
        pop   r10
        pop   r9
        pop   r8
        pop   r7
        pop   r6
        pop   r5
        pop   r4
        pop   r3
        pop   r2
        ret

/* One quotient digit: DIGIT = floor(U / D) for U = U2:1:0 < D·256, D = DIV_H:L with its
 * top bit set, RCP = floor(65535 / DIV_H) - 256. Returns the remainder in U1:0 (U2 = 0).
 * The estimate q = floor((U2:1)·(256 + RCP) / 65536) is at most two off
 * floor((U2:1) / DIV_H), which is at most two above the digit (Knuth, normalised
 * divisor), so the correction loops turn at most twice each. */
.Lquotient_digit:
        mul   U1, RCP
        mov   EST, r1
        mul   U2, RCP
        add   EST, r0
        mov   DIGIT, r1
        adc   DIGIT, ZERO
        add   EST, U1                   /* + (U2:1)·256 */
        adc   DIGIT, U2
        brcc  .Ldigit_estimated
        ldi   DIGIT, 0xFF               /* 256 or more: the digit is at most 255 */
.Ldigit_estimated:
        clr   U3                        /* U3:2:1:0 = U - q·D, signed */
        mul   DIGIT, DIV_L
        sub   U0, r0
        sbc   U1, r1
        sbc   U2, ZERO
        sbc   U3, ZERO
        mul   DIGIT, DIV_H
        sub   U1, r0
        sbc   U2, r1
        sbc   U3, ZERO
.Ldigit_too_large:
        sbrs  U3, 7                     /* q too large: one less */
        rjmp  .Ldigit_too_small
        dec   DIGIT
        add   U0, DIV_L
        adc   U1, DIV_H
        adc   U2, ZERO
        adc   U3, ZERO
        rjmp  .Ldigit_too_large
.Ldigit_too_small:
        tst   U2                        /* q too small: one more */
        brne  .Ldigit_one_more
        cp    U0, DIV_L
        cpc   U1, DIV_H
        brcs  .Ldigit_done
.Ldigit_one_more:
        inc   DIGIT
        sub   U0, DIV_L
        sbc   U1, DIV_H
        sbc   U2, ZERO
        rjmp  .Ldigit_too_small
.Ldigit_done:
        ret

/* Fire a row: Z = its first cell of the block, M0 = its membership. */
.Lfire_row:
        cp    M0_L, r1
        cpc   M0_H, r1
        breq  .Lcell_done               /* 0: no cell of the row fires (a missing last row
	                                       is never read) */
        ldd   M1_L, Y+FRAME_MU10
        ldd   M1_H, Y+FRAME_MU10+1
        rcall .Lfire_cell
        ldd   M1_L, Y+FRAME_MU11
        ldd   M1_H, Y+FRAME_MU11+1
/* Fire a cell: Z = the cell, M0 = m0, M1 = m1; returns with Z at the next. */
.Lfire_cell:
        movw  W_L, M0_L                 /* w = min(m0, m1) */
        cp    M1_L, M0_L
        cpc   M1_H, M0_H
        brcc  .Lw_is_min
        movw  W_L, M1_L
.Lw_is_min:
        cp    W_L, r1
        cpc   W_H, r1
        breq  .Lcell_skip               /* w = 0: the cell does not fire */
        lpm   TERM_SL, Z+               /* out[L] */
        lpm   TERM_SR, Z+               /* out[R] */
        lpm   NUMBER, Z+                /* number */
        mov   CONSEQ, TERM_SL           /* k = out[σ] */
        sbrc  SIDE, 0
        mov   CONSEQ, TERM_SR
        cpi   CONSEQ, FZL_NO_TERM
        breq  .Lcell_done               /* an empty cell */
        cpse  TERM_SL, TERM_SR
        set                             /* a two-sided cell */
        st    X+, NUMBER                /* fired[n] = { number, w } */
        st    X+, W_L
        st    X+, W_H
        inc   N_FIRED
        ldi   TERM_SL, 1                /* TERM_SL = 1 << k, k = 4·k2 + 2·k1 + k0 < 8 */
        sbrc  CONSEQ, 1
        ldi   TERM_SL, 4
        sbrc  CONSEQ, 0
        lsl   TERM_SL
        sbrc  CONSEQ, 2
        swap  TERM_SL
        movw  CELL_L, ZL                /* Z = c + 2k (height[k] at Z+FRAME_HEIGHT) */
        movw  ZL, YL
        add   ZL, CONSEQ
        adc   ZH, r1
        add   ZL, CONSEQ
        adc   ZH, r1
        mov   TERM_SR, TERM_SL
        and   TERM_SR, MASK
        breq  .Lset_height              /* the term's first rule: height w */
        ldd   TERM_SR, Z+FRAME_HEIGHT
        cp    TERM_SR, W_L
        ldd   TERM_SR, Z+FRAME_HEIGHT+1
        cpc   TERM_SR, W_H
        brcc  .Lheight_done             /* already at least w */
.Lset_height:
        std   Z+FRAME_HEIGHT, W_L
        std   Z+FRAME_HEIGHT+1, W_H
.Lheight_done:
        or    MASK, TERM_SL
        movw  ZL, CELL_L
        ret
.Lcell_skip:
        adiw  ZL, FZL_RULE_SIZE
.Lcell_done:
        ret

/* Fuzzify one input: Z = &sys->in[v] (flash), INPUT = x. Returns the memberships of its
 * first active term and the next in MU_FIRST and MU_NEXT, the first's index in FIRST; as
 * fuzzify(): clamp x, skip the terms wholly left of x, fuzzy_membership() of the two.
 * Keeps SYS and Y; TERM = the term, AFTER = terms after it, LAST = n_terms - 1. */
.Lfuzzify:
        lpm   TERM_L, Z+                /* terms */
        lpm   TERM_H, Z+
        lpm   LAST, Z+                  /* n_terms */
        lpm   BOUND_L, Z+               /* x = max(x, min) */
        lpm   BOUND_H, Z+
        cp    INPUT_L, BOUND_L
        cpc   INPUT_H, BOUND_H
        brge  .Lclamp_high
        movw  INPUT_L, BOUND_L
.Lclamp_high:
        lpm   BOUND_L, Z+               /* x = min(x, max) */
        lpm   BOUND_H, Z
        cp    BOUND_L, INPUT_L
        cpc   BOUND_H, INPUT_H
        brge  .Lclamped
        movw  INPUT_L, BOUND_L
.Lclamped:
        dec   LAST
        mov   AFTER, LAST
        movw  ZL, TERM_L                /* Z = &t->d */
        adiw  ZL, FZL_IN_TERM_D
        tst   AFTER
        breq  .Lfound_term
.Lscan_term:
        lpm   BOUND_L, Z+               /* d */
        lpm   BOUND_H, Z
        cp    INPUT_L, BOUND_L
        cpc   INPUT_H, BOUND_H
        brlt  .Lfound_before_d          /* x < d: t is the first active term */
        brne  .Lterm_left_of_x          /* x > d: t is left of x */
        sbiw  ZL, FZL_IN_TERM_D - FZL_IN_TERM_C + 1 /* x = d: active if its falling edge is vertical */
        lpm   C_L, Z+                   /* c */
        lpm   C_H, Z+
        cp    C_L, BOUND_L
        cpc   C_H, BOUND_H
        breq  .Lfound_term
        adiw  ZL, 1
.Lterm_left_of_x:
        adiw  ZL, FZL_IN_TERM_SIZE - 1  /* the next term's d */
        dec   AFTER
        brne  .Lscan_term
        rjmp  .Lfound_term
.Lfound_before_d:
        sbiw  ZL, 1
.Lfound_term:
        sbiw  ZL, FZL_IN_TERM_D         /* Z = t */
        movw  TERM_L, ZL
        mov   FIRST, LAST               /* first = n_terms - 1 - terms after it */
        sub   FIRST, AFTER
        movw  r24, ZL                   /* fuzzy_membership(t, x) */
        movw  r22, INPUT_L
        call  fuzzy_membership
        movw  MU_FIRST_L, r24
        clr   MU_NEXT_L
        clr   MU_NEXT_H
        tst   AFTER
        breq  .Lfuzzify_done            /* t is the last term */
        movw  r24, TERM_L               /* fuzzy_membership(t + 1, x) */
        adiw  r24, FZL_IN_TERM_SIZE
        movw  r22, INPUT_L
        call  fuzzy_membership
        movw  MU_NEXT_L, r24
.Lfuzzify_done:
        ret

/* Add the piece (X0, X1, X2, X3) clipped at H to the sums; with OWN = 1 it is term k
 * itself, Z = &terms[k].l6, and its constants come from flash instead. Keeps X0..X3, H,
 * Z and T; uses OWN, K, H2, H3 (r13, r16..21). */
.Ladd_piece:
        mul   H_L, H_L                  /* h² = (h·h) >> 15 (h <= 2^15: h·h < 2^31) */
        mov   K_L, r1
        mul   H_H, H_H
        movw  H2_L, r0
        mul   H_L, H_H                  /* the cross product, twice */
        add   K_L, r0
        adc   H2_L, r1
        adc   H2_H, ZERO
        add   K_L, r0
        adc   H2_L, r1
        adc   H2_H, ZERO
        lsl   K_L
        rol   H2_L
        rol   H2_H
/* 6·area += h·6(x3 - x0) - h²·3(e0 + e3) */
        sbrs  OWN, 0
        rjmp  .Lpiece_l6
        FZ_LPMK 0                       /* l6 */
        rjmp  .Lpiece_area_h
.Lpiece_l6:
        FZ_SETX X3
        FZ_SUBX X0
        FZ_TIMES3
        lsl   K_L
        rol   K_H
.Lpiece_area_h:
        FZ_MAC AREA0, AREA1, AREA2, AREA3, K_L, K_H, H_L, H_H
        sbrs  OWN, 0
        rjmp  .Lpiece_w3
        FZ_LPMK 1                       /* -w3 */
        rjmp  .Lpiece_area_h2
.Lpiece_w3:
        FZ_SETX X0                      /* -(e0 + e3) = (x0 + x2) - (x1 + x3) */
        FZ_ADDX X2
        FZ_SUBX X1
        FZ_SUBX X3
        FZ_TIMES3
.Lpiece_area_h2:
        FZ_MAC AREA0, AREA1, AREA2, AREA3, K_L, K_H, H2_L, H2_H
/* 6·moment += h·k1 - h²·k2 + h³·k3 */
        sbrs  OWN, 0
        rjmp  .Lpiece_k1
        FZ_LPMK 0                       /* k1 */
        rjmp  .Lpiece_moment_h
.Lpiece_k1:
        mov   H3_L, X3                  /* k1 = 3(x3² - x0²) */
        muls  H3_L, H3_L
        movw  K_L, r0
        mov   H3_L, X0
        muls  H3_L, H3_L
        sub   K_L, r0
        sbc   K_H, r1
        FZ_TIMES3
.Lpiece_moment_h:
        FZ_MAC MOM0, MOM1, MOM2, MOM3, K_L, K_H, H_L, H_H
        sbrs  OWN, 0
        rjmp  .Lpiece_k2
        FZ_LPMK 1                       /* -k2 */
        rjmp  .Lpiece_moment_h2
.Lpiece_k2:
        mov   H3_L, X0                  /* k2 = 3(x0·e0 + x3·e3) = k1 + 3(x0·x1 - x2·x3) */
        mov   H3_H, X1
        muls  H3_L, H3_H
        add   K_L, r0
        adc   K_H, r1
        add   K_L, r0
        adc   K_H, r1
        add   K_L, r0
        adc   K_H, r1
        mov   H3_L, X2
        mov   H3_H, X3
        muls  H3_L, H3_H
        sub   K_L, r0
        sbc   K_H, r1
        sub   K_L, r0
        sbc   K_H, r1
        sub   K_L, r0
        sbc   K_H, r1
        com   K_H
        neg   K_L
        sbci  K_H, 0xFF
.Lpiece_moment_h2:
        FZ_MAC MOM0, MOM1, MOM2, MOM3, K_L, K_H, H2_L, H2_H
        sbrs  OWN, 0
        rjmp  .Lpiece_k3
        FZ_LPMK 0                       /* k3 */
        sbiw  ZL, FZL_OUT_TERM_K3 + 2 - FZL_OUT_TERM_L6 /* Z back at the term's constants */
        rjmp  .Lpiece_k3_ready
/* k3 = e3² - e0², from |e| < 256 (an edge spans at most 180 units): the byte
 * difference is exact modulo 256, and its sign is the signed comparison's. */
.Lpiece_k3:
        mov   H3_L, X3
        sub   H3_L, X2
        brge  .Le3_abs
        neg   H3_L
.Le3_abs:
        mul   H3_L, H3_L
        movw  K_L, r0
        mov   H3_L, X1
        sub   H3_L, X0
        brge  .Le0_abs
        neg   H3_L
.Le0_abs:
        mul   H3_L, H3_L
        sub   K_L, r0
        sbc   K_H, r1
.Lpiece_k3_ready:
        mov   r0, K_L
        or    r0, K_H
        breq  .Lpiece_done              /* edges of equal width: no h³ term */
        mul   H2_L, H_L                 /* h³ = (h²·h) >> 15; OWN no longer needed */
        mov   OWN, r1
        mul   H2_H, H_H
        movw  H3_L, r0
        mul   H2_L, H_H
        add   OWN, r0
        adc   H3_L, r1
        adc   H3_H, ZERO
        mul   H2_H, H_L
        add   OWN, r0
        adc   H3_L, r1
        adc   H3_H, ZERO
        lsl   OWN
        rol   H3_L
        rol   H3_H
        FZ_MAC MOM0, MOM1, MOM2, MOM3, K_L, K_H, H3_L, H3_H
.Lpiece_done:
        ret
.size fuzzy_eval, .-fuzzy_eval


/* ---- fuzzy_membership(t, x): t in r24:25 (flash), x in r22:23; μ (Q15) in r24:25 --------
 * The C in fuzzy.c, for the AVR: 0 at or left of a and at or right of d (but at a shoulder),
 * 1 on the plateau, else (diff · inv) >> 16 on an edge, with diff = x - a and inv = rise_inv
 * or diff = d - x and inv = fall_inv (diff · inv < 2^32). Uses r18..r27 and Z; T and
 * r2..r17 stay untouched (.Lfuzzify relies on that). */
#define MX_L        r22     /* x, then the offset into the edge */
#define MX_H        r23
#define BP_L        r18     /* the breakpoint at hand, then μ */
#define BP_H        r19
#define MU_LOW      r20     /* the byte below μ */
#define MU_ZERO     r21
#define INV0        r24     /* the edge's 2^31 / width */
#define INV1        r25
#define INV2        r26
#define INV3        r27

        .section .text.fuzzy_membership,"ax",@progbits
        .global fuzzy_membership
        .type fuzzy_membership, @function
fuzzy_membership:
        movw  ZL, r24
        lpm   MU_LOW, Z+                /* a */
        lpm   MU_ZERO, Z+
        lpm   BP_L, Z+                  /* b */
        lpm   BP_H, Z+
        cp    MX_L, BP_L
        cpc   MX_H, BP_H
        brge  .Lmu_from_b               /* x >= b: plateau or falling edge */
        cp    MU_LOW, MX_L
        cpc   MU_ZERO, MX_H
        brge  .Lmu_zero                 /* x <= a */
        sub   MX_L, MU_LOW              /* x - a */
        sbc   MX_H, MU_ZERO
        adiw  ZL, FZL_IN_TERM_RISE_INV - FZL_IN_TERM_C
        rjmp  .Lmu_edge
.Lmu_from_b:
        lpm   BP_L, Z+                  /* c */
        lpm   BP_H, Z+
        cp    BP_L, MX_L
        cpc   BP_H, MX_H
        brge  .Lmu_one                  /* x <= c */
        lpm   BP_L, Z+                  /* d */
        lpm   BP_H, Z+
        cp    MX_L, BP_L
        cpc   MX_H, BP_H
        brge  .Lmu_zero                 /* x >= d */
        sub   BP_L, MX_L                /* d - x */
        sbc   BP_H, MX_H
        movw  MX_L, BP_L
        adiw  ZL, FZL_IN_TERM_FALL_INV - FZL_IN_TERM_RISE_INV
.Lmu_edge:
        lpm   INV0, Z+
        lpm   INV1, Z+
        lpm   INV2, Z+
        lpm   INV3, Z+
        /* Seven byte products summed into the bytes that matter; the eighth, at bit 32, is
         * zero because the product fits 32 bits. */
        clr   MU_ZERO
        mul   MX_L, INV0                /* bit 0: only its high byte counts */
        mov   MU_LOW, r1
        mul   MX_L, INV2                /* bit 16 */
        movw  BP_L, r0
        mul   MX_L, INV1                /* bit 8 */
        add   MU_LOW, r0
        adc   BP_L, r1
        adc   BP_H, MU_ZERO
        mul   MX_H, INV0                /* bit 8 */
        add   MU_LOW, r0
        adc   BP_L, r1
        adc   BP_H, MU_ZERO
        mul   MX_H, INV1                /* bit 16 */
        add   BP_L, r0
        adc   BP_H, r1
        mul   MX_L, INV3                /* bit 24 */
        add   BP_H, r0
        mul   MX_H, INV2                /* bit 24 */
        add   BP_H, r0
        clr   r1
        movw  r24, BP_L
        ret
.Lmu_one:
        ldi   r24, lo8(32768)
        ldi   r25, hi8(32768)
        ret
.Lmu_zero:
        ldi   r24, 0
        ldi   r25, 0
        ret
        .size fuzzy_membership, .-fuzzy_membership

/* floor(65535 / d) - 256 for d = 128..255 (the high byte of a normalised divisor): the
 * reciprocal .Lquotient_digit estimates its digits from, computed here by the assembler. */
        .section .progmem.data.fuzzy_rcp,"a",@progbits
        .type fuzzy_rcp, @object
fuzzy_rcp:
        .Ldivisor = 128
        .rept 128
        .byte (65535 / .Ldivisor) - 256
        .Ldivisor = .Ldivisor + 1
        .endr
        .size fuzzy_rcp, 128
