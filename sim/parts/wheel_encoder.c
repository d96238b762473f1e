/* wheel_encoder: see wheel_encoder.h. */
#include "wheel_encoder.h"

#include <math.h>
#include <string.h>

#include <avr_ioport.h>
#include <sim_cycle_timers.h>

#include "robot.h"

#define MAX_EDGES_AT_ONCE 64 /* edges due in the same cycle (absurd speeds only) */

/* Pin levels of quarter q mod 4: forward = 00, 10, 11, 01 (A leads). */
static const uint8_t a_of[4] = { 0, 1, 1, 0 };
static const uint8_t b_of[4] = { 0, 0, 1, 1 };

static int quad(int64_t q)
{
	return (int)(((q % 4) + 4) % 4);
}

static double pos_at(const wheel_encoder_t *e, avr_cycle_count_t c)
{
	if (c >= e->c_end || e->c_end == e->c_start)
		return e->q_end;
	if (c <= e->c_start)
		return e->q_start;
	return e->q_start +
	       (e->q_end - e->q_start) * (double)(c - e->c_start) / (double)(e->c_end - e->c_start);
}

/* The next edge of the window, if any: its cycle and direction. The pins show `quarter`;
 * forward the next boundary is quarter + 1, backward it is quarter (left below). */
static int next_edge(const wheel_encoder_t *e, avr_cycle_count_t *when, int *dir)
{
	double b;
	if (e->q_end >= (double)(e->quarter + 1)) {
		b = (double)(e->quarter + 1);
		*dir = 1;
	} else if (e->q_end < (double)e->quarter) {
		b = (double)e->quarter;
		*dir = -1;
	} else {
		return 0;
	}
	double span = e->q_end - e->q_start, f = 1.0;
	if (span != 0.0)
		f = (b - e->q_start) / span;
	if (f < 0.0)
		f = 0.0; /* the pins lag the window's start: catch up at once */
	if (f > 1.0)
		f = 1.0;
	*when = e->c_start + (avr_cycle_count_t)ceil(f * (double)(e->c_end - e->c_start));
	return 1;
}

static void show(wheel_encoder_t *e, int dir)
{
	int64_t from = e->quarter, to = from + dir;
	int lower = quad(dir > 0 ? from : to); /* the transition lower..lower+1 */
	int q = quad(to);
	e->quarter = to;
	e->edges++;
	if (lower == 0 || lower == 2) { /* 0<->1 and 2<->3 move A */
		e->count += dir;
		avr_raise_irq(e->irq + WHEEL_ENCODER_IRQ_A, a_of[q]);
	} else { /* 1<->2 and 3<->0 move B */
		avr_raise_irq(e->irq + WHEEL_ENCODER_IRQ_B, b_of[q]);
	}
}

static avr_cycle_count_t on_edge(struct avr_t *avr, avr_cycle_count_t when, void *param)
{
	(void)avr;
	wheel_encoder_t *e = param;
	avr_cycle_count_t t;
	int dir;
	for (int k = 0; k < MAX_EDGES_AT_ONCE; k++) {
		if (!next_edge(e, &t, &dir))
			return 0;
		if (t > when)
			return t;
		show(e, dir);
	}
	return when + 1;
}

static void schedule(wheel_encoder_t *e)
{
	avr_cycle_count_t t, now = e->avr->cycle;
	int dir;
	avr_cycle_timer_cancel(e->avr, on_edge, e);
	if (next_edge(e, &t, &dir))
		avr_cycle_timer_register(e->avr, t > now ? t - now : 0, on_edge, e);
}

void wheel_encoder_init(struct avr_t *avr, wheel_encoder_t *e, const char *name)
{
	static const char *irq_names[WHEEL_ENCODER_IRQ_COUNT] = { ">a", ">b" };
	(void)name;
	memset(e, 0, sizeof *e);
	e->avr = avr;
	e->mm_per_rev = M_PI * ROBOT_WHEEL_DIAMETER_UM / 1000.0;
	e->lines = ROBOT_ENC_LINES_PER_REV;
	e->quarter = 0;
	e->q_start = e->q_end = 0.5;
	e->c_start = e->c_end = avr->cycle;
	e->irq = avr_alloc_irq(&avr->irq_pool, 0, WHEEL_ENCODER_IRQ_COUNT, irq_names);
}

void wheel_encoder_connect(wheel_encoder_t *e, char a_port, int a_bit, char b_port, int b_bit)
{
	avr_irq_t *a = avr_io_getirq(e->avr, AVR_IOCTL_IOPORT_GETIRQ(a_port), a_bit);
	avr_irq_t *b = avr_io_getirq(e->avr, AVR_IOCTL_IOPORT_GETIRQ(b_port), b_bit);
	avr_connect_irq(e->irq + WHEEL_ENCODER_IRQ_A, a);
	avr_connect_irq(e->irq + WHEEL_ENCODER_IRQ_B, b);
	int q = quad(e->quarter);
	avr_raise_irq(e->irq + WHEEL_ENCODER_IRQ_A, a_of[q]);
	avr_raise_irq(e->irq + WHEEL_ENCODER_IRQ_B, b_of[q]);
}

void wheel_encoder_move(wheel_encoder_t *e, double travel_mm, double dt_s)
{
	avr_cycle_count_t now = e->avr->cycle;
	double q_now = pos_at(e, now);
	double dq = e->mm_per_rev > 0 ? travel_mm / e->mm_per_rev * 4.0 * e->lines : 0.0;
	e->q_end += dq; /* an unfinished window's rest is carried over */
	e->q_start = q_now;
	e->c_start = now;
	e->c_end = now + (avr_cycle_count_t)llround((dt_s > 0 ? dt_s : 0) * e->avr->frequency);
	schedule(e);
}

int64_t wheel_encoder_count(const wheel_encoder_t *e)
{
	return e->count;
}

double wheel_encoder_position(const wheel_encoder_t *e)
{
	return (pos_at(e, e->avr->cycle) - 0.5) / 2.0;
}
