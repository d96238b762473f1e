/* clock_avr.c: Timer0 as a 1 kHz tick (see clock.h). ISR cost: about 30 cycles a tick. */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <util/atomic.h>

#include "clock.h"
#include "pins_avr.h"

#if F_CPU % (64UL * CLOCK_TICK_HZ) != 0 || F_CPU / (64UL * CLOCK_TICK_HZ) > 256
#error "clock_avr.c: F_CPU must be a multiple of 64 kHz and at most 16.384 MHz"
#endif

static volatile uint32_t ticks_ms;

void clock_init(void)
{
	/* ATmega128 Timer0: CTC (WGM01), prescaler 64 (CS02 on this timer), TOP = 249. */
	TCCR0 = (1 << WGM01) | (1 << CS02);
	OCR0 = (uint8_t)(F_CPU / (64UL * CLOCK_TICK_HZ) - 1);
	TIMSK |= (1 << OCIE0);
}

uint32_t clock_ms(void)
{
	uint32_t t;
	ATOMIC_BLOCK(ATOMIC_RESTORESTATE) { t = ticks_ms; }
	return t;
}

ISR(TICK_vect)
{
	ticks_ms++;
}
