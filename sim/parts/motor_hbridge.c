/* motor_hbridge: see motor_hbridge.h. */
#include "motor_hbridge.h"

#include <math.h>
#include <string.h>

#include <avr_ioport.h>

static int bridge_state(const motor_hbridge_t *m)
{
	if (!m->en)
		return MOTOR_HBRIDGE_COAST;
	if (m->in1 == m->in2)
		return MOTOR_HBRIDGE_BRAKE;
	return m->in1 ? MOTOR_HBRIDGE_FORWARD : MOTOR_HBRIDGE_REVERSE;
}

/* Books the time since the last change to the state the bridge was in. */
static void account(motor_hbridge_t *m)
{
	avr_cycle_count_t now = m->avr->cycle;
	if (now > m->t_change)
		m->in_state[bridge_state(m)] += now - m->t_change;
	m->t_change = now;
}

static void on_input(struct avr_irq_t *irq, uint32_t value, void *param)
{
	motor_hbridge_t *m = param;
	uint8_t v = value ? 1 : 0;
	uint8_t *level = irq == m->irq + MOTOR_HBRIDGE_IRQ_EN    ? &m->en
	                 : irq == m->irq + MOTOR_HBRIDGE_IRQ_IN1 ? &m->in1
	                                                         : &m->in2;
	if (*level == v)
		return;
	account(m);
	*level = v;
	if (level == &m->en && v)
		m->en_rises++;
}

void motor_hbridge_init(struct avr_t *avr, motor_hbridge_t *m, const char *name)
{
	static const char *irq_names[MOTOR_HBRIDGE_IRQ_COUNT] = { "<en", "<in1", "<in2" };
	(void)name;
	memset(m, 0, sizeof *m);
	m->avr = avr;
	m->full_speed_mm_s = 500.0;
	m->battery = 1.0;
	m->tau_s = 0.1;
	m->deadband = 0.10;
	m->tau_brake_s = 0.02;
	m->tau_coast_s = 0.4;
	m->irq = avr_alloc_irq(&avr->irq_pool, 0, MOTOR_HBRIDGE_IRQ_COUNT, irq_names);
	for (int i = 0; i < MOTOR_HBRIDGE_IRQ_COUNT; i++)
		avr_irq_register_notify(m->irq + i, on_input, m);
	m->t_change = m->t_step = avr->cycle;
}

void motor_hbridge_connect(motor_hbridge_t *m, char en_port, int en_bit, char dir_port, int in1_bit,
                           int in2_bit)
{
	avr_irq_t *en = avr_io_getirq(m->avr, AVR_IOCTL_IOPORT_GETIRQ(en_port), en_bit);
	avr_irq_t *in1 = avr_io_getirq(m->avr, AVR_IOCTL_IOPORT_GETIRQ(dir_port), in1_bit);
	avr_irq_t *in2 = avr_io_getirq(m->avr, AVR_IOCTL_IOPORT_GETIRQ(dir_port), in2_bit);
	account(m);
	m->en = en->value ? 1 : 0;
	m->in1 = in1->value ? 1 : 0;
	m->in2 = in2->value ? 1 : 0;
	avr_connect_irq(en, m->irq + MOTOR_HBRIDGE_IRQ_EN);
	avr_connect_irq(in1, m->irq + MOTOR_HBRIDGE_IRQ_IN1);
	avr_connect_irq(in2, m->irq + MOTOR_HBRIDGE_IRQ_IN2);
}

/* Speed gain of a mean drive d: the dead band, then linear to 1 at full drive. */
static double gain(const motor_hbridge_t *m, double d)
{
	double a = fabs(d);
	if (a <= m->deadband || m->deadband >= 1.0)
		return 0.0;
	double g = (a - m->deadband) / (1.0 - m->deadband);
	return d < 0 ? -g : g;
}

double motor_hbridge_step(motor_hbridge_t *m, double dt_s)
{
	account(m);
	avr_cycle_count_t total = m->avr->cycle - m->t_step;
	m->t_step = m->avr->cycle;
	for (int s = 0; s < MOTOR_HBRIDGE_STATES; s++) {
		m->share[s] =
				total ? (double)m->in_state[s] / (double)total : (s == bridge_state(m) ? 1.0 : 0.0);
		m->in_state[s] = 0;
	}
	m->last_en_rises = m->en_rises;
	m->en_rises_total += m->en_rises;
	m->en_rises = 0;
	double fwd = m->share[MOTOR_HBRIDGE_FORWARD], rev = m->share[MOTOR_HBRIDGE_REVERSE];
	double brk = m->share[MOTOR_HBRIDGE_BRAKE], cst = m->share[MOTOR_HBRIDGE_COAST];
	m->duty = fwd + rev + brk;
	m->drive = fwd - rev;
	if (dt_s <= 0)
		return m->speed_mm_s;

	/* dv/dt = a - b v, solved exactly over dt. */
	double a, b;
	if (fwd + rev > 0) {
		double full = m->drive < 0 && m->full_speed_rev_mm_s > 0 ? m->full_speed_rev_mm_s
		                                                         : m->full_speed_mm_s;
		a = full * m->battery * gain(m, m->drive) / m->tau_s;
		b = 1.0 / m->tau_s + brk / m->tau_brake_s;
	} else {
		a = 0.0;
		b = brk / m->tau_brake_s + cst / m->tau_coast_s;
	}
	double v = m->speed_mm_s;
	if (b > 0) {
		double v_inf = a / b;
		v = v_inf + (v - v_inf) * exp(-b * dt_s);
	}
	m->speed_mm_s = v;
	return v;
}
