/*
 * approach_config.h: the tunables of the robot's way of giving way to moving obstacles
 * (approach.h), with their units and defaults. Override any of them on the compiler's
 * command line (-DAPPROACH_WAIT_MS=1500); the #error checks refuse values the code cannot
 * work with.
 */
#ifndef APPROACH_CONFIG_H
#define APPROACH_CONFIG_H

/* A return approaches when, over each of two sonar scans in a row, its range falls by this
 * much more than the robot's own motion explains (cm/s). A person walks at 60-150 cm/s; a
 * static return seen from a robot driving straight never closes faster than the robot
 * itself, and the sonar's noise (about 1 cm at 1.5 m, a difference of two readings 1.4 cm)
 * exceeds 3 cm a scan twice in a row about once a minute of driving at something. */
#ifndef APPROACH_MIN_CM_S
#define APPROACH_MIN_CM_S 30
#endif

/* Returns farther than this (cm, from the sensor) are not watched: what comes from there
 * has time to be seen again nearer. */
#ifndef APPROACH_RANGE_CM
#define APPROACH_RANGE_CM 200
#endif

/* A range that falls by more than this in one scan (cm) is something new in the cone (the
 * cone has swept onto it, or it stepped in from the side), not one thing coming nearer:
 * 30 cm a scan is 300 cm/s, faster than anyone walks. */
#ifndef APPROACH_JUMP_CM
#define APPROACH_JUMP_CM 30
#endif

/* Ranges are compared only while the robot has not been turning faster than this
 * (deg/s): a turn sweeps the cones across the room, and a wall seen at a slant then
 * seems to come nearer at the range times the turn rate times the slant's tangent. Below
 * it, the test allows for a slant of up to 45 deg (approach.c). */
#ifndef APPROACH_TURN_QUIET_DEG_S
#define APPROACH_TURN_QUIET_DEG_S 60
#endif

/* The steepest slant (from the beam's normal) at which a flat surface still sends an echo
 * back, as its tangent in 1/256: a turn then makes it seem to close at the range times
 * the turn rate times this. Smooth walls go silent beyond about 20 deg, rough ones beyond
 * about 45 deg within a metre; posts and corners do not seem to move as the robot turns.
 * 148 (30 deg) errs toward smooth rooms: a rough wall seen at 30-45 deg while turning can
 * then look like a walker, and the robot waits a second for nothing. */
#ifndef APPROACH_SLANT_TAN_Q8
#define APPROACH_SLANT_TAN_Q8 148
#endif

/* How fast the bounds of the robot's own speed and turn rate fall after the commands drop
 * (per control step of about 40 ms): slower than the wheels can stop (a 0.1 s lag), so
 * that the bounds stay above what the robot really does. */
#ifndef APPROACH_V_DECAY_CM_S
#define APPROACH_V_DECAY_CM_S 4
#endif
#ifndef APPROACH_TURN_DECAY_DEG_S
#define APPROACH_TURN_DECAY_DEG_S 10
#endif

/* The robot waits this many control steps (about 40 ms each: a second) from the last approach it
 * saw (or from the end of stepping aside): a walker that has passed in front is gone by
 * then, and one still coming is seen coming again within two scans. */
#ifndef APPROACH_WAIT_STEPS
#define APPROACH_WAIT_STEPS 25
#endif

/* Something coming straight at the robot (its return approaches in the centre sensor) would
 * run into it as it waits: the robot first steps aside, a quarter turn toward the freer
 * side (the side sensors' ranges), then drives that way at APPROACH_ASIDE_MM_S for up to
 * APPROACH_ASIDE_STEPS control steps (about 30 cm: out of the way of a walker of its own
 * size in a corridor), stopping sooner when its swept path has a return within
 * APPROACH_ASIDE_CLEAR_MM (the wall it drives to); then it waits. It turns at up to
 * APPROACH_ASIDE_TURN_CDEG_S, for at most APPROACH_ASIDE_STEPS steps too. */
#ifndef APPROACH_ASIDE_MM_S
#define APPROACH_ASIDE_MM_S 150
#endif
#ifndef APPROACH_ASIDE_STEPS
#define APPROACH_ASIDE_STEPS 50
#endif
#ifndef APPROACH_ASIDE_CLEAR_MM
#define APPROACH_ASIDE_CLEAR_MM 250
#endif
#ifndef APPROACH_ASIDE_TURN_CDEG_S
#define APPROACH_ASIDE_TURN_CDEG_S 9000
#endif

#if APPROACH_MIN_CM_S < 1 || APPROACH_MIN_CM_S > 250
#error "APPROACH_MIN_CM_S must be 1..250"
#endif
#if APPROACH_RANGE_CM < 10 || APPROACH_RANGE_CM > 400
#error "APPROACH_RANGE_CM must be 10..400"
#endif
#if APPROACH_JUMP_CM < 1 || APPROACH_JUMP_CM > 200
#error "APPROACH_JUMP_CM must be 1..200"
#endif
#if APPROACH_TURN_QUIET_DEG_S < 1 || APPROACH_TURN_QUIET_DEG_S > 300
#error "APPROACH_TURN_QUIET_DEG_S must be 1..300"
#endif
#if APPROACH_SLANT_TAN_Q8 < 0 || APPROACH_SLANT_TAN_Q8 > 256
#error "APPROACH_SLANT_TAN_Q8 must be 0..256 (a slant of 0..45 deg)"
#endif
#if APPROACH_V_DECAY_CM_S < 1 || APPROACH_TURN_DECAY_DEG_S < 1
#error "the decays must be at least 1 a step"
#endif
#if APPROACH_WAIT_STEPS < 1 || APPROACH_WAIT_STEPS > 255 || APPROACH_ASIDE_STEPS < 1 || \
		APPROACH_ASIDE_STEPS > 255
#error "APPROACH_WAIT_STEPS and APPROACH_ASIDE_STEPS must be 1..255"
#endif
#if APPROACH_ASIDE_MM_S < 0 || APPROACH_ASIDE_MM_S > 500 || APPROACH_ASIDE_TURN_CDEG_S < 1000 || \
		APPROACH_ASIDE_TURN_CDEG_S > 30000
#error "APPROACH_ASIDE_MM_S must be 0..500, APPROACH_ASIDE_TURN_CDEG_S 1000..30000"
#endif

#endif
