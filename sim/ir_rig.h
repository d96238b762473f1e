/*
 * ir_rig: the robot's infrared rangers for simavr, wired as board.h and ir_config.h say:
 * IR_COUNT GP2Y0A21s (sim/parts/gp2y0a21.h), ranger k's output on ADC channel
 * PIN_IR_ADC_CH0 + k (PF0..), at bearing IR_BEARINGS_DEG[k] on the body rim.
 *
 * A robot built without them (robotsim --ir off) has no rig: its ADC inputs stay at 0 V,
 * which is what the board's pull-downs give with nothing plugged in.
 */
#ifndef IR_RIG_H
#define IR_RIG_H

#include <sim_avr.h>

#include "ir_config.h"
#include "nav.h"
#include "parts/gp2y0a21.h"
#include "board.h"
#include "snapshot.h"

typedef struct ir_rig {
	gp2y0a21_t part[IR_COUNT]; /* index = ranger index (right to left) */
} ir_rig_t;

/* Creates the parts on their ADC channels, each with its own PRNG stream (seed + index):
 * typical parts, no noise. */
void ir_rig_init(ir_rig_t *rig, avr_t *avr, uint64_t seed);
/* The same range source for every ranger; fn tells them apart by part->index. */
void ir_rig_set_range_fn(ir_rig_t *rig, gp2y0a21_range_fn fn, void *ctx);
/* Every ranger drawn within `spread` of the datasheet's part spread (gp2y0a21_draw_spread),
 * with measurement noise and conversion spikes (gp2y0a21_set_noise). */
void ir_rig_set_parts(ir_rig_t *rig, double spread, double noise_mv, double spike_p,
                      double spike_mv);
/* Re-arms every part after an MCU reset. */
void ir_rig_restart(ir_rig_t *rig);
/* Bearing of ranger k on the rim (degrees, CCW from the heading). */
double ir_rig_bearing_deg(int k);
/* The picture the firmware's navigation used at the step of snapshot s: the sonar's ranges
 * and faults fused with the rangers' as the firmware fuses them (fusion.h), with the sonars
 * where the simulator mounts them (robot.h's bearings; a firmware set to other bearings
 * fuses by those); fresh_mask 0. */
void ir_rig_fused(const robot_snapshot_t *s, nav_sonar_t *p);

#endif
