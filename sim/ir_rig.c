/* ir_rig: see ir_rig.h. */
#include "ir_rig.h"

#include <string.h>

#include "fusion.h"

static const int bearing_deg[IR_COUNT] = IR_BEARINGS_DEG;

void ir_rig_init(ir_rig_t *rig, avr_t *avr, uint64_t seed)
{
	for (int k = 0; k < IR_COUNT; k++)
		gp2y0a21_init(avr, &rig->part[k], k, PIN_IR_ADC_CH0 + k, seed + (uint64_t)k);
}

void ir_rig_set_range_fn(ir_rig_t *rig, gp2y0a21_range_fn fn, void *ctx)
{
	for (int k = 0; k < IR_COUNT; k++)
		gp2y0a21_set_range_fn(&rig->part[k], fn, ctx);
}

void ir_rig_set_parts(ir_rig_t *rig, double spread, double noise_mv, double spike_p,
                      double spike_mv)
{
	for (int k = 0; k < IR_COUNT; k++) {
		gp2y0a21_draw_spread(&rig->part[k], spread);
		gp2y0a21_set_noise(&rig->part[k], noise_mv, spike_p, spike_mv);
	}
}

void ir_rig_restart(ir_rig_t *rig)
{
	for (int k = 0; k < IR_COUNT; k++)
		gp2y0a21_restart(&rig->part[k]);
}

double ir_rig_bearing_deg(int k)
{
	return (k >= 0 && k < IR_COUNT) ? bearing_deg[k] : 0.0;
}

void ir_rig_fused(const robot_snapshot_t *s, nav_sonar_t *p)
{
	int8_t sonar_deg[ROBOT_SONAR_COUNT];
	nav_default_bearings(sonar_deg); /* where the simulated sonars sit */
	memset(p, 0, sizeof *p);
	memcpy(p->range_cm, s->sonar_cm, sizeof p->range_cm);
	p->fault_mask = s->fault_mask;
	for (int k = 0; k < IR_COUNT; k++)
		fusion_add_ir(p, fusion_ir_cones(sonar_deg, (uint8_t)k), s->ir_cm[k]);
}
