/* sonar_rig: see sonar_rig.h. */
#include "sonar_rig.h"

#include <stdio.h>

#include <avr_ioport.h>

static avr_irq_t *pin(avr_t *avr, char port, int bit)
{
	return avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ(port), bit);
}

void sonar_rig_init(sonar_rig_t *rig, avr_t *avr)
{
	mux151_init(avr, &rig->mux, "echo_mux");
	for (int i = 0; i < SONAR_COUNT; i++) {
		char name[16];
		snprintf(name, sizeof name, "sonar%d", i);
		hcsr04_init(avr, &rig->sensor[i], name, i);
		avr_connect_irq(pin(avr, PINS_PORT_CHAR(PIN_SONAR_TRIG_PORT), PIN_SONAR_TRIG_BIT0 + i),
		                rig->sensor[i].irq + HCSR04_IRQ_TRIG);
		avr_connect_irq(rig->sensor[i].irq + HCSR04_IRQ_ECHO,
		                rig->mux.irq + MUX151_IRQ_D0 + MUX_CHANNEL_OF_SONAR(i));
	}
	for (int s = 0; s < 3; s++)
		avr_connect_irq(pin(avr, PINS_PORT_CHAR(PIN_MUX_SEL_PORT), PIN_MUX_SEL_BIT0 + s),
		                rig->mux.irq + MUX151_IRQ_S0 + s);
	avr_connect_irq(rig->mux.irq + MUX151_IRQ_Y,
	                pin(avr, PINS_PORT_CHAR(PIN_ECHO_PORT), PIN_ECHO_BIT));
}

void sonar_rig_set_range_fn(sonar_rig_t *rig, hcsr04_range_fn fn, void *ctx)
{
	for (int i = 0; i < SONAR_COUNT; i++)
		hcsr04_set_range_fn(&rig->sensor[i], fn, ctx);
}

void sonar_rig_set_noise(sonar_rig_t *rig, double noise_cm, double dropout, uint64_t seed)
{
	for (int i = 0; i < SONAR_COUNT; i++)
		hcsr04_set_noise(&rig->sensor[i], noise_cm, dropout, seed + (uint64_t)i);
}
