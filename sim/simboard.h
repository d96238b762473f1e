/*
 * simboard: the board's MCU (board.h: an ATmega128 or, BOARD=mega2560, an ATmega2560) in
 * simavr 1.6, set up the way every harness of this project needs it: 16 MHz, no wall-clock sleeping, no UART throttling,
 * no level-triggered external-interrupt polling, and lookup of the firmware's symbols.
 *
 * A harness loads the ELF, wires its parts to the pins (board.h), then runs to a deadline.
 */
#ifndef SIMBOARD_H
#define SIMBOARD_H

#include <stdint.h>
#include <stddef.h>
#include <sim_avr.h>
#include <sim_irq.h>

#define SIMBOARD_F_CPU         16000000u
#define SIMBOARD_UART_LINE_MAX 256

typedef void (*simboard_line_fn)(void *ctx, const char *line);
typedef void (*simboard_reset_fn)(void *ctx);
/* One step of the core: the awake cycles it ran at flash byte address pc and the cycles it
 * slept. */
typedef void (*simboard_step_fn)(void *ctx, uint32_t pc, uint64_t awake, uint64_t asleep);

typedef struct simboard {
	avr_t *avr;
	uint32_t data_end;     /* end of .data, .bss and .noinit in SRAM (first free byte) */
	uint64_t sleep_cycles; /* cycles the MCU spent asleep (CPU load = 1 - sleep/total) */
	/* Bytes the firmware sent on the link USART, assembled into lines. */
	char uart_line[SIMBOARD_UART_LINE_MAX];
	size_t uart_len;
	simboard_line_fn on_line; /* called for each complete line (without "\r\n") */
	void *on_line_ctx;
	/* Bytes queued for the firmware's link USART, sent at the line's byte rate: a FIFO of
	 * any length (tx_queue[tx_tail..tx_head), grown as needed, compacted when drained). */
	uint8_t *tx_queue;
	size_t tx_head, tx_tail, tx_cap;
	int tx_timer_armed;
	void *symbols_elf; /* private: the ELF kept for symbol lookup */
	/* MCU resets (watchdog, ...) seen while running. simavr's avr_reset() also clears every
	 * cycle timer, the parts' too: on_reset lets the harness re-arm its own. */
	unsigned resets;
	simboard_reset_fn on_reset;
	void *on_reset_ctx;
	uint64_t sentinel_cycle; /* private: last tick of the reset detector's timer */
	/* private: flash byte addresses run one instruction at a time (simboard_run): the
	 * interrupt vectors [0, vectors_end) and avr-libc's __bad_interrupt (0: none). */
	uint32_t vectors_end, bad_interrupt;
	simboard_step_fn on_step;
	void *on_step_ctx;
} simboard_t;

/* Loads ELF into a fresh MCU of the board; returns 0, or -1 with a message on stderr (also
 * for an ELF built for the other board: its AVR architecture, in e_flags, differs). */
int simboard_load(simboard_t *b, const char *elf_path);
/* Frees the simulated MCU. */
void simboard_free(simboard_t *b);
/* SRAM address of a firmware variable by its symbol name, or -1 when absent. */
long simboard_symbol(const simboard_t *b, const char *name);
/* Fills the free SRAM between the firmware's data and the stack's top with a pattern;
 * call after simboard_load() and before running. */
void simboard_paint_stack(simboard_t *b);
/* Deepest stack use since simboard_paint_stack(), in bytes (the unpainted top of SRAM). */
unsigned simboard_stack_peak(const simboard_t *b);
/* The n-byte (1..4) little-endian value at SRAM address addr, as the AVR stores it. */
uint32_t simboard_peek(const simboard_t *b, long addr, int n);
/* Stores v's low n bytes (1..4) at SRAM address addr, little-endian. */
void simboard_poke(simboard_t *b, long addr, uint32_t v, int n);
/* Simulated time in seconds / cycles. */
double simboard_time_s(const simboard_t *b);
/* The IRQ of a port pin, e.g. simboard_pin(b, BOARD_PORT_CHAR(PIN_ECHO_PORT), PIN_ECHO_BIT). */
avr_irq_t *simboard_pin(simboard_t *b, char port, int bit);
/* Drives an input pin to 0/1 now. */
void simboard_set_pin(simboard_t *b, char port, int bit, int level);
/* Reads a pin's current output/input level as the MCU sees it. */
int simboard_get_pin(simboard_t *b, char port, int bit);
/* Listens to the link USART (board.h LINK_USART_NUM): fn is called for each line. */
void simboard_uart_listen(simboard_t *b, simboard_line_fn fn, void *ctx);
/* Queues bytes to the firmware's link USART, all of them, whatever their number, sent one
 * every 11 bit times at LINK_BAUD: what simavr 1.6's receiver takes without overflowing.
 * Returns 0, or -1 (nothing queued, a message on stderr) when memory runs out. */
int simboard_uart_send(simboard_t *b, const char *bytes, size_t len);
/* Bytes queued and not yet handed to the USART. */
size_t simboard_uart_queued(const simboard_t *b);
/* Calls fn after each MCU reset simboard_run() sees (a watchdog reset, a reset by
 * avr_reset(), a stray interrupt's jump to 0 through avr-libc's __bad_interrupt), once
 * simboard's own timers (UART pacing) are re-armed: re-register the harness's cycle timers
 * there, since simavr's reset drops them all. */
void simboard_on_reset(simboard_t *b, simboard_reset_fn fn, void *ctx);
/* Calls fn after every step of the core in simboard_run(): one instruction (with the entry
 * of an interrupt taken after it) or one sleep up to the next cycle timer, so that the
 * cycles of the run are each counted once (their sum is the run's). Stepping one
 * instruction at a time is slower, but the firmware sees every cycle as it would without
 * fn (no timer is armed: docs/simavr.md, trap 20). NULL: batches again. */
void simboard_on_step(simboard_t *b, simboard_step_fn fn, void *ctx);
/* Runs until the firmware finishes (cli; sleep), crashes, or `seconds` of simulated time
 * pass, or *stop becomes non-zero (stop may be NULL; set by a cycle timer or by a line's
 * callback, it stops the run after the instruction in progress), or a debugger halts the
 * MCU (cpu_Stopped). Returns the final cpu state. */
int simboard_run(simboard_t *b, double seconds, const volatile int *stop);

/* For parts tested without a firmware: a fresh MCU of the board with no program, at
 * SIMBOARD_F_CPU, logging errors only (the caller keeps it; avr_terminate() frees it). */
avr_t *simboard_bare_mcu(void);
/* For parts tested without a firmware: moves avr's time to the cycle `target`, firing every
 * cycle timer due on the way (no instruction runs). */
void simboard_advance_timers(avr_t *avr, avr_cycle_count_t target);

#endif
