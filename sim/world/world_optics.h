/*
 * world_optics.h: what an infrared ranger's light meets in a world (the simulated GP2Y0A21's
 * beam, sim/ir_rig.h).
 *
 * Light, unlike sound, scatters back from painted walls, boxes and furniture at almost any
 * angle (diffuse reflection): a ray returns from the first surface it meets unless
 *  - the surface is `glass`: the light passes through, and the ray goes on to what lies
 *    behind (the sonar, in contrast, hears glass like any smooth surface);
 *  - the surface is `dark`: it absorbs the light, and nothing behind it is seen either;
 *  - the ray grazes the surface, beyond WORLD_IR_MAX_INCIDENCE_DEG from its normal: too
 *    little light comes back to the detector.
 * Lengths in cm, angles in degrees, CCW positive (world_query.h).
 */
#ifndef WORLD_OPTICS_H
#define WORLD_OPTICS_H

#include "world/world.h"

#define WORLD_IR_MAX_INCIDENCE_DEG 80.0

/* The ray from (sx, sy) along dir_deg, up to max_cm: returns 1 with the distance of the
 * surface that sends its light back in *dist (0 when the ray starts inside an obstacle), or
 * 0 when none does (nothing, dark, grazing). */
int world_ir_ray(const world_t *w, double sx, double sy, double dir_deg, double max_cm,
                 double *dist);

/* A narrow beam of half angle half_deg: rays at -half, 0 and +half. The ranger measures
 * where the returning light falls on its detector, which goes as 1 / distance, so a spot
 * split between two surfaces reads between them: the reading is 1 / mean(1 / d) over the
 * rays that return. Returns 1 with it in *dist, or 0 when no ray returns. */
int world_ir_beam(const world_t *w, double sx, double sy, double dir_deg, double half_deg,
                  double max_cm, double *dist);
/* world_ir_beam() in the world at t_s: the movers (world_mover.h) where they are then too,
 * each a disc with its own surface. */
int world_ir_beam_at(const world_t *w, double t_s, double sx, double sy, double dir_deg,
                     double half_deg, double max_cm, double *dist);

#endif
