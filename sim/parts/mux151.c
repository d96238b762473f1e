/* mux151: see mux151.h. */
#include "mux151.h"

#include <stdio.h>
#include <string.h>

static void evaluate(mux151_t *m)
{
	int y = m->e_n ? 0 : (m->d >> m->sel) & 1;
	if (y == m->y)
		return;
	m->y = y;
	m->y_edges++;
	avr_raise_irq(m->irq + MUX151_IRQ_Y, (uint32_t)y);
	avr_raise_irq(m->irq + MUX151_IRQ_W_N, (uint32_t)!y);
}

static void on_input(struct avr_irq_t *irq, uint32_t value, void *param)
{
	mux151_t *m = param;
	/* irq->irq is the input's number within the part (the base given to avr_alloc_irq is 0). */
	unsigned n = irq->irq;
	uint8_t bit;
	if (n < MUX151_IRQ_S0) {
		bit = (uint8_t)(1u << n);
		m->d = value ? (uint8_t)(m->d | bit) : (uint8_t)(m->d & ~bit);
	} else if (n < MUX151_IRQ_E_N) {
		bit = (uint8_t)(1u << (n - MUX151_IRQ_S0));
		m->sel = value ? (uint8_t)(m->sel | bit) : (uint8_t)(m->sel & ~bit);
	} else {
		m->e_n = value != 0;
	}
	evaluate(m);
}

void mux151_init(avr_t *avr, mux151_t *m, const char *name)
{
	/* Hand layout: the data inputs on one line, the selects, enable and outputs on the next. */
	/* clang-format off */
	static const char *const pins[MUX151_IRQ_COUNT] = {
		"<d0", "<d1", "<d2", "<d3", "<d4", "<d5", "<d6", "<d7",
		"<s0", "<s1", "<s2", "<e_n", ">y", ">w_n"
	};
	/* clang-format on */
	char buf[MUX151_IRQ_COUNT][48];
	const char *names[MUX151_IRQ_COUNT];
	for (int i = 0; i < MUX151_IRQ_COUNT; i++) {
		/* simavr's convention: the direction mark first, then part.pin. */
		snprintf(buf[i], sizeof buf[i], "%c%s.%s", pins[i][0], name ? name : "mux151", pins[i] + 1);
		names[i] = buf[i];
	}
	memset(m, 0, sizeof *m);
	m->irq = avr_alloc_irq(&avr->irq_pool, 0, MUX151_IRQ_COUNT, names);
	for (int i = MUX151_IRQ_D0; i <= MUX151_IRQ_E_N; i++)
		avr_irq_register_notify(m->irq + i, on_input, m);
	/* Outputs start at Y = 0, /W = 1, matching the inputs. */
	avr_raise_irq(m->irq + MUX151_IRQ_W_N, 1);
}
