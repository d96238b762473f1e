/*
 * nav_fixture: a navigation scenario for the host tests (test_nav*.c), and an independent
 * double-precision reference of the collision point and of the swept path, computed by
 * sampling each sonar arc every 0.01° (no shared code with src/nav).
 */
#ifndef NAV_FIXTURE_H
#define NAV_FIXTURE_H

#include <stdint.h>

#include "nav.h"

typedef struct {
	nav_t nav;
	nav_pose_t pose;
	nav_sonar_t sonar;
	uint32_t now_ms;
	nav_output_t out;
} navfx_t;

/* Robot at (0, 0) heading 0, goal 3 m ahead (default tolerance), driving; every sensor
 * fresh with no echo; time 1000 ms. P may lie anywhere on a return's arc (nav_set_p_cone
 * with the whole cone): the tests' geometry is worked out so; test_nav covers the default. */
void navfx_init(navfx_t *f);
/* Sets the goal (mm) and starts driving. */
void navfx_goal(navfx_t *f, int32_t x_mm, int32_t y_mm, uint16_t tol_mm);
/* All sensors: no echo. */
void navfx_clear(navfx_t *f);
/* Advances time by dt_ms and runs one nav_step() into f->out. */
void navfx_step(navfx_t *f, uint32_t dt_ms);

/* The reference's answer. */
typedef struct {
	int found, sensor;
	double x, y; /* line frame, mm */
	double d, alpha_deg;
	double runner_up_d; /* d of the next-nearest sensor's candidate (1e9: none) */
	/* a constraint other than the corridor (R, goal, x >= 0) cuts an arc of a corridor-meeting
	 * sensor: the firmware resolves such cuts only to its 5° sample spacing */
	int cut;
	double bound_margin; /* how far P is inside the goal and search-radius bounds (mm) */
	double psi0;         /* the robot's heading in the line frame (deg) */
	/* how near the corridor's edge any sensor's decision is: the smallest | |y| - half width |
	 * of the arcs' best (or, outside, nearest-the-line) points ahead of the robot */
	double edge_margin;
} navref_p_t;

/* P per nav.h (on the part of each arc within n's p_cone_cdeg of its axis), for the given pose (mm, degrees), goal (mm), ranges (cm) and faulty mask. */
void navref_find_p(const nav_t *n, double x0, double y0, double heading_deg, double gx, double gy,
                   const uint16_t range_cm[ROBOT_SONAR_COUNT], uint8_t faulty, navref_p_t *out);

/* Distance (mm) from the line-frame point (x, y) to sensor i's arc of range r_cm, for a
 * robot heading psi0 (deg) in that frame. */
double navref_arc_distance(int i, double psi0, uint16_t r_cm, double x, double y);

/* Nearest return inside the swept path ahead (mm along the heading; the whole cone), or -1
 * for none nearer than the look-ahead (params' slow_mm). */
double navref_path_mm(const nav_params_t *p, const uint16_t range_cm[ROBOT_SONAR_COUNT],
                      uint8_t faulty);

/* Wraps degrees into (-180, 180]. */
double navref_wrap_deg(double a);

#endif
