/*
 * approach.h: giving way to moving obstacles (people, pets, other robots).
 *
 * A static obstacle comes nearer only as fast as the robot drives toward it: seen from a
 * robot driving straight, any point in a sonar's cone closes at most at the robot's own
 * speed (at v·cos of the angle between the heading and the direction to it). A return whose
 * range falls faster than that, over two scans in a row, is something coming toward the
 * robot: it approaches. The robot then gives way (state NAV_YIELD, `yield` on the link):
 *  - seen by a side or an oblique sensor (a walker crossing ahead): it waits, stopped and
 *    still, and drives on when nothing has approached for APPROACH_WAIT_STEPS steps;
 *  - seen by the centre sensor (something coming straight at it, which would run into a
 *    robot that waits): it steps aside first, a quarter turn toward the freer side and a
 *    short drive that way (approach_config.h), then waits as above.
 *
 * Why wait rather than swerve on: the sonars give a range per cone, not where a walker is
 * heading. Standing still, the robot runs into nothing (a contact is then the walker's
 * doing, and a person, unlike the simulator's blind movers, steps round a robot that
 * stands still); a walker crossing in front passes in front, where driving on could meet
 * it where its way crosses the robot's. While the robot waits its cones stay where they
 * are, which is also what lets it see the walker come and go: comparing ranges means
 * nothing while the robot turns (the cones sweep across the room, and a wall seen at a
 * slant then seems to come nearer), so ranges are compared only while the robot has not
 * been turning (APPROACH_TURN_QUIET_DEG_S).
 *
 * The robot's own motion, as bounds that fall more slowly than the wheels can stop (the
 * test errs toward "explained by the robot's own motion"): its speed as it was told to
 * drive, its turning as the odometry measured it from step to step. Not the turn it was
 * told: weaving past an obstacle, the navigation's turn command flips sign from one step
 * to the next while the wheels follow a fraction of it, and a bound on the commands then
 * kept the test shut for seconds while the heading barely moved; what sweeps the cones is
 * the turn made. The
 * readings are the sonar bank's last three of each sensor (its filter window, before the
 * median: the median would hide a steady fall for a scan): each fall between two of them
 * must exceed the robot's own travel in a scan by APPROACH_MIN_CM_S worth of closing, and
 * stay under APPROACH_JUMP_CM (a bigger fall is something new in the cone), all within
 * APPROACH_RANGE_CM. A lost echo reads as far, a ghost as one short reading between two
 * longer ones: neither is a steady fall.
 *
 * Portable, fixed point, no division, a few dozen operations a step; 8 bytes of state.
 * It runs after nav_step() and replaces the navigation's (v, ω) only while it gives way;
 * it leaves a fault stop as it is, and stepping aside stops short of what the swept path
 * sees (out->path_mm).
 */
#ifndef APPROACH_H
#define APPROACH_H

#include <stdint.h>

#include "approach_config.h"
#include "nav.h"

#define APPROACH_READINGS 3 /* readings of a sensor the test needs: two scans */

/* What the robot does about an approach (approach_t.phase). */
enum {
	APPROACH_NONE = 0, /* nothing: the navigation drives */
	APPROACH_TURN,     /* stepping aside: the quarter turn */
	APPROACH_ASIDE,    /* stepping aside: the drive */
	APPROACH_WAIT      /* waiting, stopped */
};

typedef struct {
	uint8_t v_q2;         /* bound of the robot's forward speed, mm/s / 4 */
	uint8_t turn_q7;      /* bound of its turn rate, cdeg/s / 128 */
	uint8_t phase;        /* APPROACH_* */
	uint8_t steps;        /* control steps left in the phase */
	int16_t aside_cdeg;   /* the heading it steps aside on */
	int16_t heading_cdeg; /* the last step's heading: the turn made since is measured from it */
} approach_t;

/* What one step looks at (filled from the sonar bank: sonar_recent_cm()). */
typedef struct {
	/* the last readings of the sensors in look_mask, newest first, cm (no echo: its range) */
	uint16_t cm[ROBOT_SONAR_COUNT][APPROACH_READINGS];
	/* bit i: cm[i] holds readings of consecutive scans of a working sensor since its last fault,
	 * the newest one new since the last step */
	uint8_t look_mask;
	uint32_t scan_us;       /* time between two readings of one sensor */
	const nav_sonar_t *now; /* the ranges the navigation steps with (the freer side) */
} approach_input_t;

/* Not waiting, the robot at rest, heading 0 (as the odometry starts). */
void approach_init(approach_t *a);

/* One control step (every 40 ms or more), after nav_step() has filled *out for a robot
 * whose heading (odometry) is heading_cdeg: looks for approaching returns among the fresh
 * readings, gives way (steps aside, waits: state NAV_YIELD and its own v and ω in *out)
 * while the robot is driving (running, and not stopped by a fault), and keeps the bounds of
 * what the robot does.
 * Returns the sensors whose return approached this step (bit i: sensor i). */
uint8_t approach_step(approach_t *a, const approach_input_t *in, uint8_t running,
                      int16_t heading_cdeg, nav_output_t *out);

#endif
