/*
 * fuzzy_layout.h: where the fields of fuzzy.h's tables, engine and result lie on the AVR
 * (avr-gcc: 2-byte pointers, no padding), for fuzzy_eval_avr.S, which reads them by offset.
 * Plain numbers, so that the assembler can use them; fuzzy.c checks every one of them
 * against offsetof() and sizeof() when it is compiled for the AVR, so a change to a struct
 * that is not made here too stops the build.
 */
#ifndef FUZZY_LAYOUT_H
#define FUZZY_LAYOUT_H

/* fuzzy_in_term_t: a, b, c, d (int16), rise_inv, fall_inv (uint32) */
#define FZL_IN_TERM_B         2
#define FZL_IN_TERM_C         4
#define FZL_IN_TERM_D         6
#define FZL_IN_TERM_RISE_INV  8
#define FZL_IN_TERM_FALL_INV  12
#define FZL_IN_TERM_SIZE      16

/* fuzzy_out_term_t: a, b, c, d (int8), then the constants l6, w3, k1, k2, k3 (int16) */
#define FZL_OUT_TERM_L6       4
#define FZL_OUT_TERM_K3       12
#define FZL_OUT_TERM_SIZE     14

/* fuzzy_input_t: terms, n_terms, min, max */
#define FZL_INPUT_N_TERMS     2
#define FZL_INPUT_MIN         3
#define FZL_INPUT_MAX         5
#define FZL_INPUT_SIZE        7

/* fuzzy_system_t */
#define FZL_SYS_IN1           7  /* in[1] */
#define FZL_SYS_IN1_N_TERMS   9  /* in[1].n_terms: the rule matrix's columns */
#define FZL_SYS_OUT_TERMS     14 /* out.terms */
#define FZL_SYS_OUT_SCALE     19 /* out.scale */
#define FZL_SYS_OUT_MAMDANI   21 /* out.mamdani_only */
#define FZL_SYS_RULES         22 /* rules */

/* fuzzy_rule_t: out[L], out[R], number */
#define FZL_RULE_SIZE         3

/* fuzzy_engine_t */
#define FZL_ENGINE_SYS        0
#define FZL_ENGINE_PAIR_PEAK  2
#define FZL_ENGINE_LEFT_TERMS 16

/* fuzzy_result_t */
#define FZL_RESULT_OUT        0
#define FZL_RESULT_SIDE       2
#define FZL_RESULT_FLAGS      3
#define FZL_RESULT_N_FIRED    4
#define FZL_RESULT_FIRED      5
#define FZL_RESULT_FIRED_SIZE 3

/* Constants of fuzzy.h the assembly uses. */
#define FZL_FLAG_NONE_FIRED   1
#define FZL_FLAG_TWO_SIDED    2
#define FZL_FLAG_SPLIT        4
#define FZL_NO_TERM           0xFF
#define FZL_SIDE_R            1
#define FZL_MAX_TERMS         8

#endif
