/*
 * clock.h: the firmware's millisecond time base (Timer0, compare match at 1 kHz).
 *
 * Portable logic never calls this: it takes "now" in milliseconds as an argument, so that
 * host tests drive time themselves. Drivers and the main loop read clock_ms().
 */
#ifndef CLOCK_H
#define CLOCK_H

#include <stdint.h>

#define CLOCK_TICK_HZ 1000u

/* Starts Timer0 in CTC mode at CLOCK_TICK_HZ with its compare interrupt (needs sei()). */
void clock_init(void);
/* Milliseconds since clock_init(); wraps after 49.7 days. Safe to call with interrupts on. */
uint32_t clock_ms(void);
/* The low byte of clock_ms(): one byte read, atomic without disabling interrupts. For a
 * loop that sleeps until the next tick (it changes every millisecond). */
uint8_t clock_ms8(void);

#endif
