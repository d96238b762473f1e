/*
 * robot.h: the reference robot's geometry (docs/design.md §10), shared by the firmware (odometry,
 * sonar geometry, navigation) and the simulator's plant. Lengths in mm, angles in degrees.
 *
 * Change these to match your robot; the firmware's odometry and the simulator both follow.
 */
#ifndef ROBOT_H
#define ROBOT_H

#define ROBOT_BODY_RADIUS_MM       100   /* body is a circle of this radius */
#define ROBOT_WHEEL_DIAMETER_UM    65000 /* wheel diameter, micrometres (65 mm) */
#define ROBOT_TRACK_MM             150   /* distance between the wheels' contact points */
#define ROBOT_ENC_COUNTS_PER_REV   360   /* decoded encoder counts per wheel revolution */
#define ROBOT_ENC_LINES_PER_REV    180   /* quadrature cycles per revolution (2x decoding) */
#define ROBOT_MAX_WHEEL_SPEED_MM_S 500   /* wheel speed at full duty (no load, nominal battery) */

/* The robot's sonars, the one count of them that the firmware and the simulator read. Sonar
 * i (0..ROBOT_SONAR_COUNT-1, right to left) sits on the body rim at bearing i of this list
 * (degrees, CCW from the heading). */
#define ROBOT_SONAR_COUNT          5
#define ROBOT_SONAR_CONE_HALF_DEG  15 /* half-angle of a sensor's beam */
#define ROBOT_SONAR_MIN_CM         2
#define ROBOT_SONAR_MAX_CM         400 /* the HC-SR04's rated range */
/* Braced initialiser: clang-format would lay its braces out as a block. */
/* clang-format off */
#define ROBOT_SONAR_BEARINGS_DEG   { -60, -30, 0, 30, 60 }
/* clang-format on */

#endif
