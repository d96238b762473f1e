/* Host tests of the simulated 74HC151 (sim/parts/mux151.c): selection, enable, edges only on
 * real changes. Inputs are driven by raising the part's IRQs directly; no firmware runs. */
#include <sim_avr.h>

#include "parts/mux151.h"
#include "simboard.h"
#include "testlib.h"

typedef struct {
	int y, w_n;
	int y_raises;
} out_t;

static void on_y(struct avr_irq_t *irq, uint32_t value, void *param)
{
	(void)irq;
	out_t *o = param;
	o->y = (int)value;
	o->y_raises++;
}

static void on_w(struct avr_irq_t *irq, uint32_t value, void *param)
{
	(void)irq;
	((out_t *)param)->w_n = (int)value;
}

static mux151_t *fresh(out_t *o)
{
	static mux151_t m;
	static avr_t *avr;
	if (!avr) {
		avr = simboard_bare_mcu();
	}
	mux151_init(avr, &m, "mux");
	o->y = 0;
	o->w_n = 1;
	o->y_raises = 0;
	avr_irq_register_notify(m.irq + MUX151_IRQ_Y, on_y, o);
	avr_irq_register_notify(m.irq + MUX151_IRQ_W_N, on_w, o);
	return &m;
}

static void set(mux151_t *m, int irq, int v)
{
	avr_raise_irq(m->irq + irq, (uint32_t)v);
}

static void select_ch(mux151_t *m, int ch)
{
	for (int s = 0; s < 3; s++)
		set(m, MUX151_IRQ_S0 + s, (ch >> s) & 1);
}

TEST(test_mux151_selects_each_channel)
{
	out_t o;
	mux151_t *m = fresh(&o);
	CHECK_EQ(m->y, 0);
	for (int ch = 0; ch < 8; ch++) {
		select_ch(m, ch);
		for (int d = 0; d < 8; d++) {
			/* Only the selected input reaches Y; /W is always its inverse. */
			set(m, MUX151_IRQ_D0 + d, 1);
			CHECK_EQ(o.y, d == ch);
			CHECK_EQ(o.w_n, !o.y);
			set(m, MUX151_IRQ_D0 + d, 0);
			CHECK_EQ(o.y, 0);
		}
	}
}

TEST(test_mux151_select_change_switches_output)
{
	out_t o;
	mux151_t *m = fresh(&o);
	set(m, MUX151_IRQ_D0 + 5, 1); /* a high input on D5 */
	CHECK_EQ(o.y, 0);
	select_ch(m, 5);
	CHECK_EQ(o.y, 1);
	CHECK_EQ(m->sel, 5);
	select_ch(m, 4);
	CHECK_EQ(o.y, 0);
}

TEST(test_mux151_enable_is_active_low)
{
	out_t o;
	mux151_t *m = fresh(&o);
	set(m, MUX151_IRQ_D0, 1);
	CHECK_EQ(o.y, 1);
	set(m, MUX151_IRQ_E_N, 1);
	CHECK_EQ(o.y, 0);
	CHECK_EQ(o.w_n, 1);
	set(m, MUX151_IRQ_D0, 0);
	set(m, MUX151_IRQ_D0, 1);
	CHECK_EQ(o.y, 0);
	set(m, MUX151_IRQ_E_N, 0);
	CHECK_EQ(o.y, 1);
}

TEST(test_mux151_raises_only_real_edges)
{
	out_t o;
	mux151_t *m = fresh(&o);
	set(m, MUX151_IRQ_D0 + 2, 1);
	select_ch(m, 2); /* one edge */
	select_ch(m, 2); /* rewrites of the same select: none */
	set(m, MUX151_IRQ_D0 + 2, 1);
	set(m, MUX151_IRQ_D0 + 3, 1); /* an unselected input: none */
	set(m, MUX151_IRQ_D0 + 3, 0);
	CHECK_EQ(o.y_raises, 1);
	CHECK_EQ(m->y_edges, 1);
	set(m, MUX151_IRQ_D0 + 2, 0);
	CHECK_EQ(o.y_raises, 2);
}
