/*
 * world_query.h: what the simulated robot's body and sensors meet in a world: signed
 * distances, body collision and clearance, sonar cone ranges and single-ray hits.
 *
 * All exact (geom.h): the range of a sonar is the distance from the sensor to the nearest
 * obstacle point inside its closed cone (±half-angle around its axis), found analytically
 * per obstacle, not by casting rays. Lengths in cm, angles in degrees, CCW positive.
 *
 * Everything here is the static world: obstacles, not movers (world_mover.h).
 *
 * Sonar i (0..ROBOT_SONAR_COUNT-1, right to left) sits on the body rim at the bearing
 * robot.h gives (ROBOT_SONAR_BEARINGS_DEG), looking outward along that bearing.
 */
#ifndef WORLD_QUERY_H
#define WORLD_QUERY_H

#include "world/world.h"

#define WORLD_SONAR_HALF_DEG ((double)ROBOT_SONAR_CONE_HALF_DEG)
#define WORLD_SONAR_MAX_CM   ((double)ROBOT_SONAR_MAX_CM)

/* Signed distance from (x, y) to the obstacle's surface: > 0 outside, < 0 inside. */
double world_obstacle_sdist(const world_obstacle_t *o, double x, double y);
/* Distance between two obstacles' surfaces (0 when they touch or overlap). */
double world_obstacle_distance(const world_obstacle_t *a, const world_obstacle_t *b);
/* Clearance of a body circle (centre x, y, radius r): the least distance from its rim to
 * any obstacle, negative when it overlaps one (minus the depth); +INFINITY when the world
 * has no obstacle. *nearest (may be NULL) gets the obstacle's index, or -1. */
double world_clearance(const world_t *w, double x, double y, double r, int *nearest);
/* True when the body circle overlaps an obstacle (clearance < 0; touching is not). */
int world_collides(const world_t *w, double x, double y, double r);

/* Range of a sonar at (sx, sy) looking along dir_deg with a ±half_deg cone: returns 1 with
 * the distance to the nearest obstacle point in the cone in *range (0 when the sensor is
 * inside an obstacle) and that point in *hit (either may be NULL), or 0 ("no echo") when
 * nothing lies in the cone within max_cm. */
int world_sonar_range(const world_t *w, double sx, double sy, double dir_deg, double half_deg,
                      double max_cm, double *range, geom_vec_t *hit);
/* The first obstacle point on the ray from (sx, sy) along dir_deg within max_cm: returns 1
 * with its distance and the point (either may be NULL), or 0. */
int world_ray_hit(const world_t *w, double sx, double sy, double dir_deg, double max_cm,
                  double *dist, geom_vec_t *hit);

/* Pose of sonar i (0..4) of a robot at (x, y, heading_deg) with body radius body_r: the
 * sensor's position on the rim and its axis direction (degrees). */
void world_sonar_pose(double x, double y, double heading_deg, int i, double body_r, double *sx,
                      double *sy, double *dir_deg);
/* True ranges of the five sonars of a robot at (x, y, heading_deg) in w's static obstacles
 * (world_mover.h: world_sonar_ranges_at() adds the movers) (cone
 * WORLD_SONAR_HALF_DEG, up to WORLD_SONAR_MAX_CM): range[i] in cm, NAN for "no echo";
 * hit[i] (hit may be NULL) gets the nearest point (NAN, NAN without echo). */
void world_sonar_ranges(const world_t *w, double x, double y, double heading_deg,
                        double range[ROBOT_SONAR_COUNT], geom_vec_t hit[ROBOT_SONAR_COUNT]);

#endif
