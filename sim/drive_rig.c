/* drive_rig: see drive_rig.h. */
#include "drive_rig.h"

#include "board.h"

void drive_rig_motors(avr_t *avr, motor_hbridge_t motor[2])
{
	motor_hbridge_init(avr, &motor[0], "motor.left");
	motor_hbridge_connect(&motor[0], BOARD_PORT_CHAR(PIN_MOTOR_L_EN_PORT), PIN_MOTOR_L_EN_BIT,
	                      BOARD_PORT_CHAR(PIN_MOTOR_DIR_PORT), PIN_MOTOR_L_IN1_BIT,
	                      PIN_MOTOR_L_IN2_BIT);
	motor_hbridge_init(avr, &motor[1], "motor.right");
	motor_hbridge_connect(&motor[1], BOARD_PORT_CHAR(PIN_MOTOR_R_EN_PORT), PIN_MOTOR_R_EN_BIT,
	                      BOARD_PORT_CHAR(PIN_MOTOR_DIR_PORT), PIN_MOTOR_R_IN1_BIT,
	                      PIN_MOTOR_R_IN2_BIT);
}

void drive_rig_encoders(avr_t *avr, wheel_encoder_t enc[2])
{
	wheel_encoder_init(avr, &enc[0], "encoder.left");
	wheel_encoder_connect(&enc[0], BOARD_PORT_CHAR(PIN_ENC_L_A_PORT), PIN_ENC_L_A_BIT,
	                      BOARD_PORT_CHAR(PIN_ENC_L_B_PORT), PIN_ENC_L_B_BIT);
	wheel_encoder_init(avr, &enc[1], "encoder.right");
	wheel_encoder_connect(&enc[1], BOARD_PORT_CHAR(PIN_ENC_R_A_PORT), PIN_ENC_R_A_BIT,
	                      BOARD_PORT_CHAR(PIN_ENC_R_B_PORT), PIN_ENC_R_B_BIT);
}
