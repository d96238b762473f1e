/*
 * ir_avr.c: the infrared rangers' driver (ir.h) on the ATmega128's ADC.
 *
 * The ATmega128's ADC has a free-running mode but no auto-trigger sources, and the rangers
 * need a sample about once per output value of theirs (IR_SAMPLE_MS): ir_start(), called
 * by each control step, begins a burst at channel PIN_IR_ADC_CH0 when that much time has
 * passed, and the conversion-complete interrupt stores each code straight in the bank's
 * window slot, selects the next channel and starts it, until every ranger has one sample.
 * ir_poll() filters only after a burst. No busy wait anywhere; the ADC is idle between
 * bursts, and stays so on a board without rangers.
 *
 * ADC set-up: internal 2.56 V reference (REFS1:0 = 11; AREF gets only its 100 nF to GND),
 * result left-adjusted (ADLAR) so that ADCH alone is the 8-bit code, 10 mV a code; clock
 * F_CPU / 128 = 125 kHz (within the 50-200 kHz the datasheet asks for full resolution), a
 * conversion in 13 ADC clocks (104 µs; the first after ADEN, 25). A burst of three takes
 * about 0.35 ms. The input pins are plain inputs without pull-ups: each has an external
 * 100 kΩ pull-down, so that an unplugged part reads 0 V (ir.h: unplugged).
 *
 * The ISR runs IR_COUNT times a burst, once a conversion (test_ir_avr measures it).
 */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <util/atomic.h>

#include "clock.h"
#include "ir.h"
#include "board.h"

#if PIN_IR_ADC_CH0 + IR_COUNT > IR_ADC_CHANNEL_LAST + 1
#error "ir_avr.c: the rangers need more ADC channels than the board leaves them"
#endif

#define ADMUX_BASE  ((uint8_t)(IR_ADC_REFERENCE_2V56 | IR_ADC_LEFT_ADJUST))
#define ADCSRA_RUN  ((uint8_t)(IR_ADC_ENABLE | IR_ADC_INT_ENABLE | IR_ADC_CLOCK_DIV128))
#define IR_PIN_MASK ((uint8_t)(((1u << IR_COUNT) - 1u) << PIN_IR_ADC_CH0))

/* The bank is ir_rangers (ir.h): main-loop context, except win[] and fill, which the
 * interrupt writes during a burst. */
static uint8_t last_start_ms; /* clock_ms8() when the last burst began */

void ir_init(void)
{
	IR_ADC_CONTROL = 0;
	ir_bank_init(&ir_rangers);
	DDR_REG(PIN_IR_PORT) &= (uint8_t)~IR_PIN_MASK;
	PORT_REG(PIN_IR_PORT) &= (uint8_t)~IR_PIN_MASK;
	IR_ADC_MUX = (uint8_t)(ADMUX_BASE | PIN_IR_ADC_CH0);
	IR_ADC_CONTROL = ADCSRA_RUN;
}

void ir_start(void)
{
	/* IR_FILL_BUSY: set here, cleared by the interrupt after the last channel. */
	uint8_t now = clock_ms8();
	if ((ir_rangers.fill & IR_FILL_BUSY) || ir_rangers.verdict == IR_BANK_ABSENT ||
	    (uint8_t)(now - last_start_ms) < IR_SAMPLE_MS)
		return;
	last_start_ms = now;
	ir_rangers.fill |= IR_FILL_BUSY; /* the interrupt is idle: no race on fill */
	IR_ADC_MUX = (uint8_t)(ADMUX_BASE | PIN_IR_ADC_CH0);
	IR_ADC_CONTROL = (uint8_t)(ADCSRA_RUN | IR_ADC_START);
}

ISR(IR_ADC_vect)
{
	uint8_t ch = (uint8_t)(IR_ADC_MUX & IR_ADC_MUX_CHANNEL_MASK);
	uint8_t k = (uint8_t)(ch - PIN_IR_ADC_CH0);
	ir_bank_store(&ir_rangers, k, IR_ADC_RESULT_HIGH);
	if (k + 1u < IR_COUNT) {
		IR_ADC_MUX = (uint8_t)(ADMUX_BASE | (ch + 1u));
		IR_ADC_CONTROL = (uint8_t)(ADCSRA_RUN | IR_ADC_START);
	} else {
		ir_rangers.fill &= (uint8_t)~IR_FILL_BUSY;
		ir_bank_burst_done(&ir_rangers);
	}
}

void ir_poll(int16_t heading_cdeg, uint8_t hints)
{
	uint8_t fresh;
	ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
		fresh = ir_rangers.fill & IR_FILL_NEW;
		ir_rangers.fill &= (uint8_t)~IR_FILL_NEW;
	}
	if (fresh)
		ir_bank_update(&ir_rangers, heading_cdeg, hints);
}

const ir_bank_t *ir_bank(void)
{
	return &ir_rangers;
}
