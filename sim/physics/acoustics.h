/*
 * acoustics: what a 40 kHz ultrasonic ping meets in a world, for the `real` and `harsh`
 * profiles of the simulated HC-SR04 (docs/simulator.md has the model, its numbers and
 * where they come from).
 *
 * Geometric acoustics in the plane, obstacles being vertical prisms (posts, walls, boxes):
 * a ping leaves a transmitter and reaches a receiver (the same module, or a neighbour:
 * crosstalk) along paths that scatter once, off
 *   - a smooth face, specularly (the image-source path; a face narrower than the Fresnel
 *     zone returns less),
 *   - the rim of a post (a convex mirror: weaker than a flat face, falling as 1/r^3),
 *   - a convex corner of a box or a wall (edge diffraction: "always returns", like a thin
 *     post, whatever the incidence),
 *   - a rough surface, diffusely (a fan of rays over the beam; facet-slope law: strong near
 *     the normal, gone beyond about 45 degrees at 1 m),
 * optionally after or before one specular bounce off a smooth face (multipath: a mirror
 * image of the transmitter or the receiver), which arrives late. Each path's echo level is
 * the two-way beam pattern at its departure and arrival angles, the spreading of its
 * geometry, air absorption and surface losses, in dB above the module's detection
 * threshold: a path is heard when its level is >= 0. Nothing here is random.
 *
 * Lengths in cm, angles in degrees. Every obstacle is reached through world_near()
 * (world_index.h), the simulator's one way to enumerate candidate obstacles. Movers
 * (world_mover.h) are posts where they are at the ping's time, of their own surface,
 * tested directly: they block, mirror and scatter like any post.
 */
#ifndef ACOUSTICS_H
#define ACOUSTICS_H

#include "world/world.h"

#define ACOUSTIC_WAVELENGTH_CM 0.8575 /* 40 kHz at 343 m/s */

typedef enum {
	ACOUSTIC_FACE = 0, /* specular reflection off a flat face */
	ACOUSTIC_RIM,      /* specular reflection off a post */
	ACOUSTIC_VERTEX,   /* diffraction at a convex corner */
	ACOUSTIC_DIFFUSE   /* diffuse scattering off a rough surface */
} acoustic_kind_t;

/* A transducer (the HC-SR04's transmitter or receiver): where it is, where it looks. */
typedef struct {
	double x, y, dir_deg;
} acoustic_xdcr_t;

typedef struct {
	double path_cm;       /* transmitter -> ... -> receiver */
	double level_db;      /* above the detection threshold (heard: >= 0) */
	acoustic_kind_t kind; /* what scattered it */
	int obstacle;         /* index of the scattering obstacle (n_obstacles + k: mover k) */
	int bounces;          /* specular bounces besides the scattering (0 or 1) */
	double x, y;          /* the scattering point */
} acoustic_echo_t;

typedef struct {
	double sensitivity_db;   /* added to every level (> 0: a more sensitive module) */
	double specular_loss_db; /* loss of a smooth face's specular return to a receiver */
	/* a face's return sees the beam at this times its angle (1: flat faces; > 1: uneven walls
	 * scatter off-normal reflections away sooner) */
	double specular_angle_scale;
	double vertex_radius_cm;  /* a convex corner scatters like a post of this radius */
	double rough_slope;       /* RMS facet slope of rough surfaces (tan) */
	double rough_radius_cm;   /* strength of diffuse scattering (post-equivalent radius) */
	double rough_specular_db; /* loss of a rough surface's specular part */
	double absorption_db_m;   /* air absorption at 40 kHz, dB per metre of path */
	double max_path_cm;       /* longest path searched */
	int mirrors;              /* 1: also paths with one specular bounce */
	double fan_half_deg;      /* rough surfaces: the fan of rays over the beam */
	double fan_step_deg;
} acoustic_params_t;

/* The calibrated HC-SR04 (profile `real`). */
void acoustic_params_real(acoustic_params_t *p);
/* The worst plausible room and module (profile `harsh`): smooth walls return within about
 * 15 degrees, a more sensitive receiver hears more crosstalk. */
void acoustic_params_harsh(acoustic_params_t *p);
/* Two-way beam-pattern loss (dB, >= 0) of a module at off_axis_deg from its axis; a
 * bistatic path takes half of each end's. */
double acoustic_pattern_db(double off_axis_deg);
/* Level (dB above threshold) of an on-axis monostatic echo off a post of radius a_cm at
 * range r_cm, the model's yardstick (a 1 cm post vanishes at 170 cm). */
double acoustic_post_level_db(const acoustic_params_t *p, double a_cm, double r_cm);

/* Every path of a ping sent at t_s (s) from tx to rx that is heard (level >= 0), shortest
 * first, at most max of them (the shortest kept); returns how many. tx and rx may be the
 * same module. A transducer inside an obstacle hears nothing. The movers are where they
 * are at t_s: sound crosses a few metres in a few ms, in which a walking person moves a
 * few mm. */
int acoustic_echoes_at(const world_t *w, const acoustic_params_t *p, double t_s,
                       const acoustic_xdcr_t *tx, const acoustic_xdcr_t *rx, acoustic_echo_t *out,
                       int max);
/* The search rejects most candidates by cheap bounds before its full test, bounds that
 * reject only what the full test would (default 1). For tests: 0 runs the full test on
 * every candidate, the reference the bounds must agree with to the bit. */
void acoustic_use_bounds(int on);
/* acoustic_echoes_at() at t = 0 (the movers at their first points). */
int acoustic_echoes(const world_t *w, const acoustic_params_t *p, const acoustic_xdcr_t *tx,
                    const acoustic_xdcr_t *rx, acoustic_echo_t *out, int max);

#endif
