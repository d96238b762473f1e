/* harness: see harness.h. */
#include "harness.h"

#include <stdio.h>

#include <sim_interrupts.h>

#include "testlib.h"

/* The stack pointer in data space (SPL, SPH: 0x5D on the ATmega128 and the ATmega2560) and the
 * painting pattern. */
#define SP_ADDR 0x5D
#define PAINT   0xA5

const char *harness_firmware(const char *fallback)
{
	return testlib_arg(0) ? testlib_arg(0) : fallback;
}

int harness_symbols(const simboard_t *b, const harness_symbol_t *syms, size_t n, const char *who,
                    const char *elf)
{
	for (size_t i = 0; i < n; i++) {
		*syms[i].addr = simboard_symbol(b, syms[i].name);
		if (*syms[i].addr < 0) {
			fprintf(stderr, "%s: symbol %s missing in %s\n", who, syms[i].name, elf);
			return -1;
		}
	}
	return 0;
}

uint16_t harness_peek16(const simboard_t *b, long addr)
{
	return (uint16_t)simboard_peek(b, addr, 2);
}

int harness_level_changed(int *level, uint32_t value)
{
	if ((int)value == *level)
		return 0;
	*level = (int)value;
	return 1;
}

uint32_t harness_sp(const simboard_t *b)
{
	return simboard_peek(b, SP_ADDR, 2);
}

harness_bracket_event_t harness_bracket_edge(harness_bracket_t *k, simboard_t *b, uint32_t value,
                                             uint64_t *cycles)
{
	avr_t *avr = b->avr;
	if (!harness_level_changed(&k->level, value))
		return HARNESS_BRACKET_NONE;
	if (value) {
		k->start = avr->cycle;
		if (k->paint_stack && !k->sp_at_open) {
			k->sp_at_open = harness_sp(b);
			for (uint32_t a = b->data_end; a <= k->sp_at_open; a++)
				avr->data[a] = PAINT;
		}
		return HARNESS_BRACKET_OPENED;
	}
	uint64_t dt = avr->cycle - k->start;
	if (k->calibrate && !k->calibrated) {
		k->overhead = dt;
		k->calibrated = 1;
		return HARNESS_BRACKET_CALIBRATED;
	}
	*cycles = dt - k->overhead;
	return HARNESS_BRACKET_CLOSED;
}

unsigned harness_bracket_stack(const harness_bracket_t *k, const simboard_t *b)
{
	if (!k->sp_at_open)
		return 0;
	uint32_t a = b->data_end;
	while (a <= k->sp_at_open && b->avr->data[a] == PAINT)
		a++;
	return (unsigned)(k->sp_at_open + 1 - a);
}

static void on_isr_running(struct avr_irq_t *irq, uint32_t value, void *param)
{
	(void)irq;
	harness_isr_t *t = param;
	uint64_t now = t->board->avr->cycle;
	if (value) {
		t->start = now;
		t->running = 1;
		t->entries++;
		return;
	}
	if (!t->running)
		return;
	t->running = 0;
	uint64_t d = now - t->start;
	t->count++;
	t->total += d;
	if (d > t->max)
		t->max = d;
}

void harness_time_isr(simboard_t *b, int vector, harness_isr_t *t)
{
	t->board = b;
	t->running = 0;
	avr_irq_register_notify(avr_get_interrupt_irq(b->avr, (uint8_t)vector) + AVR_INT_IRQ_RUNNING,
	                        on_isr_running, t);
}
