/*
 * snapshot.h: the firmware's state after each control step, in RAM, for a debugger or the
 * simulator to read (robotsim's --csv columns come from here), never for control.
 *
 * The firmware publishes one robot_snapshot_t under the symbol `robot_snapshot`. The layout
 * is fixed and identical on the AVR and the host (checked below: no padding on either),
 * little-endian, so a reader that knows the symbol's address decodes it field by field.
 *
 * Consistency: `seq` is odd while the firmware writes the snapshot and even afterwards. A
 * reader that samples between instructions and finds an even seq that differs from the last
 * one it saw has a complete new step.
 */
#ifndef SNAPSHOT_H
#define SNAPSHOT_H

#include <stddef.h>
#include <stdint.h>

#include "robot.h"

#define SNAPSHOT_IRS              3 /* room for the infrared rangers (ir_config.h: IR_COUNT <= 3) */
#define SNAPSHOT_IR_VERDICT_SHIFT 6

typedef struct {
	uint16_t seq;               /* even: consistent; +2 per control step */
	uint8_t state;              /* nav_state_t */
	uint8_t side;               /* σ: 0 = L, 1 = R (valid when has_p) */
	int32_t odo_x_mm, odo_y_mm; /* the firmware's own pose */
	int16_t odo_heading_cdeg;
	/* the sonar's filtered ranges; the navigation used these fused with ir_cm (fusion.h) */
	uint16_t sonar_cm[ROBOT_SONAR_COUNT];
	uint8_t fault_mask;                    /* bit i: sensor i faulty (dead, stuck, no data) */
	uint8_t has_p;                         /* a collision point was found */
	uint16_t d_mm;                         /* |P - robot| */
	int16_t alpha_cdeg;                    /* azimuth of P from the navigation line */
	int16_t theta_cdeg;                    /* fuzzy deflection */
	int16_t left_cmd_mm_s, right_cmd_mm_s; /* wheel speed commands */
	int16_t v_cmd_mm_s, omega_cmd_cdeg_s;  /* body command from the navigation */
	uint16_t why;                          /* NAV_WHY_* bits */
	int16_t heading_cmd_cdeg;              /* commanded heading (world frame of the odometry) */
	uint8_t ir_cm[SNAPSHOT_IRS];           /* infrared ranges, cm, as ir.h codes them */
	/* bits 0-2: ranger k faulty; bits 6-7: the bank's verdict (IR_BANK_*: fitted or not) */
	uint8_t ir_flags;
} robot_snapshot_t;

#define SNAPSHOT_CHECK_(cond, name) typedef char snapshot_layout_##name[(cond) ? 1 : -1]
SNAPSHOT_CHECK_(offsetof(robot_snapshot_t, odo_x_mm) == 4, odo_x);
SNAPSHOT_CHECK_(offsetof(robot_snapshot_t, odo_heading_cdeg) == 12, heading);
SNAPSHOT_CHECK_(offsetof(robot_snapshot_t, sonar_cm) == 14, sonar);
SNAPSHOT_CHECK_(offsetof(robot_snapshot_t, fault_mask) == 24, faults);
SNAPSHOT_CHECK_(offsetof(robot_snapshot_t, d_mm) == 26, d);
SNAPSHOT_CHECK_(offsetof(robot_snapshot_t, why) == 40, why);
SNAPSHOT_CHECK_(offsetof(robot_snapshot_t, heading_cmd_cdeg) == 42, heading_cmd);
SNAPSHOT_CHECK_(offsetof(robot_snapshot_t, ir_cm) == 44, ir);
SNAPSHOT_CHECK_(sizeof(robot_snapshot_t) == 48, size);

#endif
