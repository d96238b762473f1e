/*
 * mux151: a simulated 74HC151 8-to-1 multiplexer for simavr.
 *
 *   D0..D7 (inputs) --+
 *   S0, S1, S2 (in) --+--> Y  = D[S2 S1 S0] while /E is low, else 0
 *   /E (input) -------+    /W = not Y
 *
 * Combinational: the outputs are re-evaluated whenever any input changes and raised only when
 * they change (the port pin they drive then sees real edges only). Propagation delay (~20 ns)
 * is below one CPU cycle and not modelled. /E starts low (enabled), as on a board that ties
 * it to ground; all other inputs start low.
 *
 * Wiring (simavr): avr_connect_irq(select pin IRQs, mux.irq + MUX151_IRQ_S0..S2), the data
 * sources to MUX151_IRQ_D0..D7, and avr_connect_irq(mux.irq + MUX151_IRQ_Y, input pin IRQ).
 */
#ifndef MUX151_H
#define MUX151_H

#include <stdint.h>
#include <sim_avr.h>
#include <sim_irq.h>

enum {
	MUX151_IRQ_D0 = 0,   /* inputs D0..D7 are MUX151_IRQ_D0 + n */
	MUX151_IRQ_S0 = 8,   /* select inputs S0..S2 are MUX151_IRQ_S0 + n (S0 = LSB) */
	MUX151_IRQ_E_N = 11, /* enable input, active low */
	MUX151_IRQ_Y = 12,   /* output */
	MUX151_IRQ_W_N = 13, /* inverted output */
	MUX151_IRQ_COUNT
};

typedef struct mux151 {
	avr_irq_t *irq;   /* MUX151_IRQ_COUNT IRQs */
	uint8_t d;        /* data inputs, bit n = Dn */
	uint8_t sel;      /* 0..7 */
	uint8_t e_n;      /* 1 = disabled */
	int y;            /* current output */
	unsigned y_edges; /* output changes, for tests */
} mux151_t;

/* Sets up a multiplexer (all inputs low: Y follows D0); name (e.g. "mux") names its IRQs. */
void mux151_init(avr_t *avr, mux151_t *m, const char *name);

#endif
