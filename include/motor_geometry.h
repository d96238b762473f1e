/*
 * motor_geometry.h: the wheel and encoder geometry of robot.h as the fixed-point constants
 * the speed loop and the odometry use. Nothing here is a tunable: change robot.h.
 *
 * Every constant is rounded once, at compile time (64-bit constant expressions; no 64-bit
 * code is generated). pi is taken as 355/113 (relative error 8.5e-8). For the reference
 * robot (wheel 65 mm, track 150 mm, 360 counts/rev):
 *
 *   MOTOR_UM_PER_COUNT_Q8    145211  = 567.232 um per count x 256       (error 2.8e-6)
 *   ODOMETRY_BAM_PER_COUNT   2584928 = heading change of one count of    (error 1.6e-7)
 *                                      difference, 2^32 = one turn (0.2167 deg)
 *   MOTOR_MM_S_PER_CDEG_S_Q20 13726  = wheel speed difference / 2 per     (error 8.6e-6)
 *                                      cdeg/s of turn rate, x 2^20
 */
#ifndef MOTOR_GEOMETRY_H
#define MOTOR_GEOMETRY_H

#include <stdint.h>

#include "robot.h"

#if ROBOT_WHEEL_DIAMETER_UM < 10000 || ROBOT_WHEEL_DIAMETER_UM > 300000
#error "robot.h: ROBOT_WHEEL_DIAMETER_UM must be 10..300 mm"
#endif
#if ROBOT_TRACK_MM < 50 || ROBOT_TRACK_MM > 1000
#error "robot.h: ROBOT_TRACK_MM must be 50..1000"
#endif
#if ROBOT_ENC_COUNTS_PER_REV < 16 || ROBOT_ENC_COUNTS_PER_REV > 4096
#error "robot.h: ROBOT_ENC_COUNTS_PER_REV must be 16..4096"
#endif
#if ROBOT_ENC_COUNTS_PER_REV != 2 * ROBOT_ENC_LINES_PER_REV
#error "robot.h: the encoders are decoded 2x (both edges of A): counts = 2 x lines"
#endif

#define MOTOR_PI_NUM 355u
#define MOTOR_PI_DEN 113u

/* Wheel travel of one encoder count, micrometres x 256. */
#define MOTOR_UM_PER_COUNT_Q8                                             \
	((int32_t)(((uint64_t)ROBOT_WHEEL_DIAMETER_UM * MOTOR_PI_NUM * 256u + \
	            (uint64_t)MOTOR_PI_DEN * ROBOT_ENC_COUNTS_PER_REV / 2u) / \
	           ((uint64_t)MOTOR_PI_DEN * ROBOT_ENC_COUNTS_PER_REV)))

/* Heading change (binary angle, 2^32 = one turn) when the right wheel moves one count more
 * than the left: (pi D / counts) / track / (2 pi) x 2^32 = D x 2^31 / (counts x track);
 * pi cancels. Rounded to an even number so that half of it is exact. */
#define ODOMETRY_BAM_PER_COUNT                                                            \
	((int32_t)(2u * ((((uint64_t)ROBOT_WHEEL_DIAMETER_UM << 30) +                         \
	                  (uint64_t)ROBOT_ENC_COUNTS_PER_REV * ROBOT_TRACK_MM * 1000u / 2u) / \
	                 ((uint64_t)ROBOT_ENC_COUNTS_PER_REV * ROBOT_TRACK_MM * 1000u))))

/* Half the wheel speed difference for a turn rate: mm/s per cdeg/s, x 2^20
 * (track/2 x pi/18000). */
#define MOTOR_MM_S_PER_CDEG_S_Q20                                       \
	((int32_t)(((uint64_t)ROBOT_TRACK_MM * MOTOR_PI_NUM * (1ul << 20) + \
	            (uint64_t)MOTOR_PI_DEN * 36000u / 2u) /                 \
	           ((uint64_t)MOTOR_PI_DEN * 36000u)))

#endif
