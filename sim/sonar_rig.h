/*
 * sonar_rig: the robot's sonar hardware for simavr, wired as board.h says: five HC-SR04s
 * (sim/parts/hcsr04.h) and a 74HC151 (sim/parts/mux151.h).
 *
 *   PA0..PA4 --> TRIG of sensor 0..4
 *   ECHO of sensor i --> mux D[MUX_CHANNEL_OF_SONAR(i)]   (D5..D7 stay low: tied to GND)
 *   PC0..PC2 --> mux S0..S2,  /E low
 *   mux Y --> PE7 (ICP3)
 *
 * A harness or the simulator creates one, then gives the sensors their ranges: fixed ones
 * (hcsr04_set_range) or a callback (sonar_rig_set_range_fn: the world's exact cones), or
 * the acoustic medium (sonar_rig_set_acoustics: the `real` and `harsh` profiles). In the
 * medium every burst is a ping into the world: the module that sent it hears its echoes,
 * and so does any other module still listening (crosstalk), each along its own paths
 * (sim/physics/acoustics.h), at the flight time of sound at the air temperature.
 */
#ifndef SONAR_RIG_H
#define SONAR_RIG_H

#include <sim_avr.h>

#include "parts/hcsr04.h"
#include "parts/mux151.h"
#include "physics/acoustics.h"
#include "board.h"

#define SONAR_RIG_PINGS 8 /* recent pings kept for late listeners */

/* Where sensor i is now (world frame). */
typedef acoustic_xdcr_t (*sonar_rig_pose_fn)(void *ctx, int i);
/* An echo ended sensor i's pulse, scattered at (x, y) (for pictures). */
typedef void (*sonar_rig_hit_fn)(void *ctx, int i, double x, double y, int foreign);

typedef struct {
	avr_cycle_count_t at; /* burst cycle */
	int sensor;
	acoustic_xdcr_t tx; /* the transmitter then */
} sonar_rig_ping_t;

typedef struct sonar_rig {
	hcsr04_t sensor[ROBOT_SONAR_COUNT]; /* index = sonar index (bearing -60..+60 deg) */
	mux151_t mux;
	/* The acoustic medium (NULL world: off). */
	const world_t *world;
	acoustic_params_t acoustics;
	sonar_rig_pose_fn pose_fn;
	void *pose_ctx;
	sonar_rig_hit_fn hit_fn;
	void *hit_ctx;
	double us_per_cm; /* echo time per cm of range at the air temperature */
	sonar_rig_ping_t ping[SONAR_RIG_PINGS];
	unsigned n_pings; /* since set-up (ring index: n_pings % SONAR_RIG_PINGS) */
} sonar_rig_t;

/* Creates the parts (named "sonar0".."sonar4", "echo_mux") and wires them to avr's pins. */
void sonar_rig_init(sonar_rig_t *rig, avr_t *avr);
/* The same range source for every sensor; fn tells them apart by part->index. */
void sonar_rig_set_range_fn(sonar_rig_t *rig, hcsr04_range_fn fn, void *ctx);
/* The same noise and dropout for every sensor, each with its own stream (seed + index). */
void sonar_rig_set_noise(sonar_rig_t *rig, double noise_cm, double dropout, uint64_t seed);
/* Echoes from the acoustic medium from now on: world w (kept by pointer), model p, the
 * sensors' poses from pose_fn, air at temp_c (speed of sound: 0.17 % per degree about the
 * modules' 58 us/cm at 20 C), module receiver m; hit_fn (may be NULL) hears of each echo. */
void sonar_rig_set_acoustics(sonar_rig_t *rig, const world_t *w, const acoustic_params_t *p,
                             const hcsr04_module_t *m, double temp_c, sonar_rig_pose_fn pose_fn,
                             void *pose_ctx, sonar_rig_hit_fn hit_fn, void *hit_ctx);
/* Echo microseconds per cm of range in air at temp_c (58 at 20 C). */
double sonar_rig_us_per_cm(double temp_c);

#endif
