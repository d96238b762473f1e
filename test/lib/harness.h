/*
 * harness: what the simavr test harnesses (test/sim/<name>/harness.c) share on top of
 * simboard: the firmware to run, the firmware's symbols, 16-bit reads of its RAM, and the
 * bracket pin that times a piece of firmware code in cycles and measures its stack.
 *
 * A bracket: the test firmware raises a pin just before the code it measures and lowers it
 * just after; the harness feeds the pin's level changes to harness_bracket_edge():
 *     static void on_bracket(struct avr_irq_t *irq, uint32_t value, void *param)
 *     {
 *         uint64_t cycles;
 *         if (harness_bracket_edge(&r->bracket, &r->board, value, &cycles) == HARNESS_BRACKET_CLOSED)
 *             record(cycles);
 *     }
 */
#ifndef HARNESS_H
#define HARNESS_H

#include <stddef.h>
#include <stdint.h>

#include "simboard.h"

/* The firmware a harness runs: its first positional argument (tools/run-tests.sh gives it),
 * or fallback (e.g. "build/avr/robot.elf") when it was started without one. */
const char *harness_firmware(const char *fallback);

/* One firmware variable a harness reads or writes: its symbol and where its SRAM address
 * goes. */
typedef struct {
	const char *name;
	long *addr;
} harness_symbol_t;

/* Looks up every symbol's SRAM address in the loaded firmware. Returns 0, or -1 with
 * "<who>: symbol <name> missing in <elf>" on stderr for the first one absent. */
int harness_symbols(const simboard_t *b, const harness_symbol_t *syms, size_t n, const char *who,
                    const char *elf);

/* The 16-bit little-endian value at SRAM address addr. */
uint16_t harness_peek16(const simboard_t *b, long addr);

/* 1 when a pin's new level (value) differs from *level, which then takes it; 0 for the
 * same level again (simavr notifies every write of the port, changed pins or not). */
int harness_level_changed(int *level, uint32_t value);

/* The stack pointer now (SPH:SPL, the next free byte). */
uint32_t harness_sp(const simboard_t *b);

typedef enum {
	HARNESS_BRACKET_NONE,       /* the pin's level did not change (port writes re-raise it) */
	HARNESS_BRACKET_OPENED,     /* the pin rose: the measured code starts */
	HARNESS_BRACKET_CALIBRATED, /* the first bracket closed: its cycles are the bracket's own */
	HARNESS_BRACKET_CLOSED      /* a bracket closed: *cycles is the code's cost */
} harness_bracket_event_t;

typedef struct {
	/* Set before the run: */
	/* 1: the firmware's first bracket is empty; its cycles (the pin writes' own) are taken off
	 * every later bracket */
	int calibrate;
	/* 1: at the first bracket's start, the free SRAM below the stack pointer is painted
	 * (harness_bracket_stack()) */
	int paint_stack;
	/* Kept by harness_bracket_edge(): */
	int level;
	uint64_t start, overhead;
	int calibrated;
	uint32_t sp_at_open; /* the stack pointer at the painted bracket's start */
} harness_bracket_t;

/* A level change of the bracket pin (value) as simavr reports it. On a rise notes the
 * cycle; on a fall gives the cycles since, less the calibration, in *cycles. */
harness_bracket_event_t harness_bracket_edge(harness_bracket_t *k, simboard_t *b, uint32_t value,
                                             uint64_t *cycles);
/* With paint_stack: the deepest stack the code used below the stack pointer it was called
 * with, in bytes, over every bracket since the painting. */
unsigned harness_bracket_stack(const harness_bracket_t *k, const simboard_t *b);

/* The cost of an interrupt handler, from its vector to reti, over every run. */
typedef struct {
	simboard_t *board;
	int running;                /* inside the handler now */
	uint64_t start;             /* cycle of the current run's entry */
	uint64_t entries;           /* runs begun (the last may still be under way) */
	uint64_t count, total, max; /* runs completed, their cycles together, the longest */
} harness_isr_t;

/* Starts timing the handler of avr-libc's vector number `vector` (board.h:
 * BOARD_VECTOR_*) into *t, which must outlive the run. The counts add to those already in
 * *t (zero it for a fresh count; keep it to sum over several runs). */
void harness_time_isr(simboard_t *b, int vector, harness_isr_t *t);

#endif
