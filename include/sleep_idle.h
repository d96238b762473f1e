/*
 * sleep_idle.h: the main loop's idle sleep, one interrupt at a time (AVR only).
 *
 * A loop that waits for something an interrupt brings tests its condition with interrupts
 * off and sleeps only while it holds. sei() takes effect one instruction late, after the
 * sleep instruction has begun, so an interrupt that ends the wait cannot slip in between
 * the test and the sleep and leave the CPU asleep with the work pending (avr-libc's
 * <avr/sleep.h> gives this sequence). The sleep mode is set once (set_sleep_mode()).
 */
#ifndef SLEEP_IDLE_H
#define SLEEP_IDLE_H

#include <avr/interrupt.h>
#include <avr/sleep.h>

/* Entered and left with interrupts off: sleeps until the next interrupt has run. */
static inline void sleep_idle_once(void)
{
	sleep_enable();
	sei();
	sleep_cpu();
	sleep_disable();
	cli();
}

#endif
