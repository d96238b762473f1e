/* clock_avr.c: the board's tick timer (Timer0 on both boards) as a 1 kHz tick (see clock.h).
 * The ISR only counts (the carry into the upper bytes every 256 ticks is its longest path):
 * make bench prints the tick's share of the CPU. */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <util/atomic.h>

#include "clock.h"
#include "board.h"

#if F_CPU % (64UL * CLOCK_TICK_HZ) != 0 || F_CPU / (64UL * CLOCK_TICK_HZ) > 256
#error "clock_avr.c: F_CPU must be a multiple of 64 kHz and at most 16.384 MHz"
#endif

/* The count as bytes too: the tick increments the low byte alone and carries only when it
 * wraps, where a plain 32-bit increment loads, adds and stores all four bytes. */
static volatile union {
	uint32_t ms;
	uint8_t b[4]; /* little-endian: b[0] is the low byte */
} ticks;

void clock_init(void)
{
	/* The tick timer (board.h): CTC, prescaler 64, TOP = 249. */
	TICK_TIMER_START_CTC_DIV64();
	TICK_TIMER_COMPARE = (uint8_t)(F_CPU / (64UL * CLOCK_TICK_HZ) - 1);
	TICK_TIMER_INT_MASK |= (1 << TICK_TIMER_COMPARE_IE);
}

uint32_t clock_ms(void)
{
	uint32_t t;
	ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
		t = ticks.ms;
	}
	return t;
}

uint8_t clock_ms8(void)
{
	return ticks.b[0];
}

ISR(TICK_vect)
{
	if (++ticks.b[0] == 0 && ++ticks.b[1] == 0 && ++ticks.b[2] == 0)
		++ticks.b[3];
}
