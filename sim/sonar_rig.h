/*
 * sonar_rig: the robot's sonar hardware for simavr, wired as pins.h says: five HC-SR04s
 * (sim/parts/hcsr04.h) and a 74HC151 (sim/parts/mux151.h).
 *
 *   PA0..PA4 --> TRIG of sensor 0..4
 *   ECHO of sensor i --> mux D[MUX_CHANNEL_OF_SONAR(i)]   (D5..D7 stay low: tied to GND)
 *   PC0..PC2 --> mux S0..S2,  /E low
 *   mux Y --> PE7 (ICP3)
 *
 * A harness or the simulator creates one, then gives the sensors their ranges: fixed ones
 * (hcsr04_set_range) or a callback (sonar_rig_set_range_fn: the world's ray casts).
 */
#ifndef SONAR_RIG_H
#define SONAR_RIG_H

#include <sim_avr.h>

#include "parts/hcsr04.h"
#include "parts/mux151.h"
#include "pins.h"

typedef struct sonar_rig {
	hcsr04_t sensor[SONAR_COUNT];   /* index = sonar index (bearing -60..+60 deg) */
	mux151_t mux;
} sonar_rig_t;

/* Creates the parts (named "sonar0".."sonar4", "echo_mux") and wires them to avr's pins. */
void sonar_rig_init(sonar_rig_t *rig, avr_t *avr);
/* The same range source for every sensor; fn tells them apart by part->index. */
void sonar_rig_set_range_fn(sonar_rig_t *rig, hcsr04_range_fn fn, void *ctx);
/* The same noise and dropout for every sensor, each with its own stream (seed + index). */
void sonar_rig_set_noise(sonar_rig_t *rig, double noise_cm, double dropout, uint64_t seed);

#endif
