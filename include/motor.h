/*
 * motor.h: the robot's legs. Two DC gear motors on an L298N-style H-bridge (one PWM enable
 * and two direction inputs each), quadrature encoders on both wheels, a closed speed loop
 * per wheel and the differential-drive mixing (docs/design.md §10; pins in board.h, tunables in
 * motor_config.h, geometry in robot.h).
 *
 * Three layers:
 *  1. The robot API (AVR, motor_avr.c): motor_init(), motor_drive() / motor_set_wheels(),
 *     motor_update() from the main loop, motor_stop(), motor_get_status().
 *  2. The controller (portable, motor_ctl.c): PI speed loop with feed-forward, reference
 *     model, anti-windup, dead-band compensation, slew limit, command timeout, stall
 *     detection, mixing. Pure functions on a motor_ctl_t: the host tests drive it.
 *  3. The drivers (AVR): Timer1 PWM and direction pins (motor_pwm_avr.c), encoder
 *     interrupts (motor_encoder_avr.c).
 *
 * Main loop use (units: mm/s, cdeg/s, ms):
 *     motor_init();                       once, before sei(): bridge off, encoders armed
 *     for (;;) {
 *         uint32_t now = clock_ms();
 *         motor_update(now, &odo);        every pass, at least every MOTOR_PERIOD_MS
 *         ...
 *         motor_drive(v, w, now);         at least every MOTOR_CMD_TIMEOUT_MS / 2
 *     }
 *
 * Speed loop, per wheel, every MOTOR_PERIOD_MS (motor_ctl.c has the derivation):
 *     reference model   vm += (v_cmd - vm) x (1 - e^(-dt/tau))      tau = MOTOR_REF_TAU_MS
 *     travel error      e  += vm dt - counts x um_per_count          (= integral of speed error)
 *     drive             u   = FF x v_cmd + KP x (speed error) + KI x e
 *     duty              slew-limited u mapped over the dead band, 10-bit PWM
 * A zero command brakes the wheel; a stop or a command timeout brakes both to rest, then
 * switches the bridge off (EN low, IN low: the reset state).
 *
 * Formats: wheel speeds int16 mm/s (forward positive); turn rate int16 cdeg/s (CCW
 * positive); drive and duty int16, +-MOTOR_DUTY_FULL = +-100 % (sign = direction); the
 * travel error int32 um x 256; the model speed int32 mm/s x 256.
 */
#ifndef MOTOR_H
#define MOTOR_H

#include <stdint.h>

#include "motor_config.h"
#include "odometry.h"

#define MOTOR_DUTY_FULL 1024 /* 100 % duty; the PWM has 1024 steps (10-bit, TOP = 1023) */

enum { MOTOR_LEFT = 0, MOTOR_RIGHT = 1, MOTOR_SIDES = 2 };

/* What the bridge does with one motor. */
typedef enum {
	MOTOR_COAST = 0, /* EN low, IN1 = IN2 = 0: motor disconnected, wheel rolls to a halt */
	MOTOR_DRIVE = 1, /* EN = PWM at |duty|, IN1/IN2 = direction of the duty's sign */
	MOTOR_BRAKE = 2  /* EN high, IN1 = IN2 = 0: motor shorted, fast stop and hold */
} motor_mode_t;

/* Controller state. */
typedef enum {
	MOTOR_STATE_OFF = 0,      /* bridge off (coast): at reset, after a stop has completed */
	MOTOR_STATE_RUN = 1,      /* following wheel-speed commands */
	MOTOR_STATE_STOPPING = 2, /* braking both wheels to rest, then OFF */
	MOTOR_STATE_CALIBRATE = 3 /* open loop: measuring the dead band and speed per duty */
} motor_state_t;

/* How a motor calibration ended (motor_ctl_t.cal_result). */
typedef enum {
	MOTOR_CAL_NONE = 0,    /* none has ended since the result was last taken */
	MOTOR_CAL_DONE,        /* measured and stored in motor_cal */
	MOTOR_CAL_STOPPED,     /* abandoned: a stop, an off or a wheel command came first */
	MOTOR_CAL_STALLED,     /* a driven wheel did not turn (blocked, encoder lost) */
	MOTOR_CAL_NO_MOTION,   /* a wheel barely turned at the low duty: dead band too wide */
	MOTOR_CAL_REVERSED,    /* a wheel counted backwards: motor or encoder wired reversed */
	MOTOR_CAL_OUT_OF_RANGE /* the figures fall outside what the settings accept */
} motor_cal_result_t;

/* Faults, latched until the next command (motor_set_wheels / motor_drive). */
enum {
	MOTOR_FAULT_TIMEOUT = 1 << 0,   /* no command for MOTOR_CMD_TIMEOUT_MS: stopped */
	MOTOR_FAULT_STALL = 1 << 1,     /* a driven wheel showed no count for MOTOR_STALL_MS */
	MOTOR_FAULT_SATURATED = 1 << 2, /* a wheel needed more than full duty (weak battery?) */
	MOTOR_FAULT_CLAMPED = 1 << 3    /* a command exceeded MOTOR_SPEED_LIMIT_MM_S: clamped */
};

typedef struct {
	uint8_t mode; /* motor_mode_t */
	int16_t duty; /* DRIVE: -1024..1024, sign = direction; else 0 */
} motor_output_t;

/* One wheel's loop state. */
typedef struct {
	int16_t target; /* commanded speed, mm/s */
	int16_t speed;  /* measured over the last step, mm/s */
	union {
		struct {           /* RUN: the speed loop */
			int32_t model; /* reference model speed, mm/s x 256 */
			int32_t err;   /* reference travel - measured travel, um x 256 (the integral) */
		};
		int32_t cal_counts[2]; /* CALIBRATE: counts at the low and the high duty, both ways */
	};
	int16_t drive;      /* slew-limited drive before the dead band, -1024..1024 */
	uint16_t still_ms;  /* time since this wheel's last encoder count (saturates) */
	uint16_t stall_ms;  /* time driven with >= MOTOR_STALL_DRIVE and no count */
	motor_output_t out; /* what the bridge was last told */
} motor_wheel_t;

/* Times are the low 16 bits of the ms clock: every interval the controller measures is
 * shorter than a minute while it is in a state that reads it (the steps come every
 * MOTOR_PERIOD_MS, commands within MOTOR_CMD_TIMEOUT_MS, a stop or a calibration phase
 * within a few seconds). */
typedef struct {
	motor_wheel_t w[MOTOR_SIDES];
	uint16_t last_step_ms; /* time of the last motor_ctl_step() */
	uint16_t last_cmd_ms;  /* time of the last command */
	uint16_t phase_ms;     /* time STOPPING, or the calibration's current phase, began */
	uint8_t state;         /* motor_state_t */
	uint8_t faults;        /* MOTOR_FAULT_* */
	uint8_t stepped;       /* 0 until the first step (no dt yet) */
	uint8_t cal_phase;     /* CALIBRATE: the phase under way (motor_ctl.c) */
	uint8_t cal_result;    /* motor_cal_result_t of the last calibration, until taken */
} motor_ctl_t;

/* ---- Calibration: the robot's geometry and each motor's figures, set at run time ------
 * The settings (settings.h) change the first group and call motor_cal_update(), which
 * derives the second; the speed loop, the mixing and the odometry read only those. One
 * instance, motor_cal, starts with the defaults of robot.h and motor_config.h. */
typedef struct {
	/* As set (units of the settings) */
	uint16_t wheel_10um[MOTOR_SIDES]; /* wheel diameter, 0.01 mm */
	uint16_t track_10um;              /* distance between the wheels' contact points, 0.01 mm */
	uint16_t counts_per_rev;          /* decoded encoder counts per wheel revolution */
	uint16_t deadband[MOTOR_SIDES];   /* duty (of 1024) below which the wheel does not turn */
	/* feed-forward, duty per mm/s x 2048: 1024 x 2048 / the wheel's speed at full duty */
	uint16_t ff_q11[MOTOR_SIDES];
	/* How much farther the body turns than the counts say (Q15, 32768 = 100 %): while the
	 * wheels turn opposite ways (turning in place) and while both turn the same way with
	 * different speeds (a driven curve). A spin's start and stop and a curve's scrub slip
	 * otherwise than the squares the track is fitted on (README, Calibrating). */
	int16_t spin_q15;
	int16_t arc_q15;
	/* Derived (motor_cal_update) */
	int32_t um_per_count_q8[MOTOR_SIDES]; /* wheel travel of one count, um x 256 */
	/* heading change of one count of that wheel, binary angle (2^32 = a turn), even */
	int32_t bam_per_count[MOTOR_SIDES];
	uint16_t mm_s_per_cdeg_s_q20; /* half the wheel speed difference per cdeg/s, x 2^20 */
} motor_cal_t;

/* What motor_cal_check() finds wrong (0: nothing). */
enum {
	MOTOR_CAL_OK = 0,
	MOTOR_CAL_ERR_RANGE = -1, /* a value outside MOTOR_CAL_*_MIN..MAX */
	/* a wheel travels more than MOTOR_CAL_MM_PER_COUNT_MAX per count */
	MOTOR_CAL_ERR_RESOLUTION = -2
};

/* Accepted ranges (the settings' units). */
#define MOTOR_CAL_WHEEL_MIN           1000u  /* 10 mm */
#define MOTOR_CAL_WHEEL_MAX           30000u /* 300 mm */
#define MOTOR_CAL_TRACK_MIN           5000u  /* 50 mm */
#define MOTOR_CAL_TRACK_MAX           65000u /* 650 mm */
#define MOTOR_CAL_COUNTS_MIN          16u
#define MOTOR_CAL_COUNTS_MAX          4096u
#define MOTOR_CAL_DEADBAND_MAX        512u /* 50 % duty */
#define MOTOR_CAL_FF_MIN_MM_S         50u  /* full-duty wheel speed */
#define MOTOR_CAL_FF_MAX_MM_S         2000u
#define MOTOR_CAL_TURN_MAX_Q15        1638 /* |spin_q15|, |arc_q15|: 5 % */
/* The speed loop's and the odometry's fixed point is sized for at most this much wheel
 * travel per count (um x 256): 2.048 mm, e.g. a 229 mm wheel at 360 counts. */
#define MOTOR_CAL_UM_PER_COUNT_Q8_MAX 524288L

extern motor_cal_t motor_cal;

/* Fills c with the defaults (robot.h, motor_config.h), derived values included. */
void motor_cal_default(motor_cal_t *c);

/* MOTOR_CAL_OK when c's settings are within range and give a usable resolution, else the
 * reason; reads only the settings. */
int8_t motor_cal_check(const motor_cal_t *c);

/* A wheel's travel per count, um x 256 (rounded), for a diameter in 0.01 mm and a count
 * per revolution (counts >= 1). */
uint32_t motor_cal_um_per_count_q8(uint16_t wheel_10um, uint16_t counts);

/* Derives c's values from its settings (which must pass motor_cal_check()). Bounded
 * time: a few 32-bit divisions and about 50 shift-and-subtract steps. */
void motor_cal_update(motor_cal_t *c);

/* ff_q11 for a wheel speed at full duty, mm/s (MOTOR_CAL_FF_MIN..MAX_MM_S), and back:
 * exact both ways up to 1448 mm/s (the Q11 step is finer than 1 mm/s there); above, a speed
 * may come back 1 mm/s off, and that one then gives the same ff_q11 again. */
uint16_t motor_cal_ff_q11(uint16_t full_mm_s);
uint16_t motor_cal_full_mm_s(uint16_t ff_q11);

/* A snapshot for telemetry and tests. */
typedef struct {
	int16_t target[MOTOR_SIDES]; /* commanded wheel speed, mm/s */
	int16_t speed[MOTOR_SIDES];  /* measured wheel speed, mm/s (one count = 57 mm/s at 10 ms) */
	int16_t duty[MOTOR_SIDES];   /* applied duty, -1024..1024 (brake and coast: 0) */
	uint8_t mode[MOTOR_SIDES];   /* motor_mode_t */
	uint8_t state;               /* motor_state_t */
	uint8_t faults;              /* MOTOR_FAULT_* */
} motor_status_t;

/* ---- 1. Robot API (AVR; motor_avr.c) ------------------------------------------------- */

/* Bridge off (EN low, IN low), Timer1 PWM and the encoder interrupts set up, counts 0.
 * Call once before sei(). */
void motor_init(void);

/* Commands the robot: v forward speed, mm/s; w turn rate, cdeg/s (CCW positive). Wheel
 * speeds are scaled together into MOTOR_SPEED_LIMIT_MM_S, keeping the turn ratio.
 * now_ms: the time of the command (clock_ms()); re-send before MOTOR_CMD_TIMEOUT_MS. */
void motor_drive(int16_t v_mm_s, int16_t w_cdeg_s, uint32_t now_ms);

/* Commands the wheel speeds directly, mm/s (each clamped to MOTOR_SPEED_LIMIT_MM_S);
 * 0 brakes that wheel. Same timeout as motor_drive(). */
void motor_set_wheels(int16_t left_mm_s, int16_t right_mm_s, uint32_t now_ms);

/* Brakes both wheels now, to rest, then switches the bridge off. Until the next command. */
void motor_stop(uint32_t now_ms);

/* Switches the bridge off now (coast: EN low, IN low), e.g. on a fatal error. */
void motor_off(void);

/* Starts the motor calibration (motor_ctl_calibrate(): wheels off the ground); it runs in
 * motor_update() and ends by itself, or at the next command, motor_stop() or motor_off(). */
void motor_calibrate(uint32_t now_ms);

/* 1 while a calibration runs. */
uint8_t motor_calibrating(void);

/* How the last calibration ended (motor_cal_result_t), once; MOTOR_CAL_NONE until the next
 * one ends. */
uint8_t motor_calibration_take(void);

/* Runs the speed loop when a period is due (now_ms - last step >= MOTOR_PERIOD_MS): reads
 * the encoders, adds the travel to *odo (NULL: none), updates the PWM. Call every main-loop
 * pass. Returns 1 when a step ran, else 0 (cost then: a compare). */
uint8_t motor_update(uint32_t now_ms, odometry_t *odo);

/* Milliseconds until motor_update() has a step to run (0: one is due now), so that the main
 * loop may sleep until then. */
uint8_t motor_idle_ms(uint32_t now_ms);

/* The controller's state. */
void motor_get_status(motor_status_t *s);

/* One wheel's commanded speed (MOTOR_LEFT/RIGHT), mm/s: motor_get_status()'s target alone,
 * for callers that want no motor_status_t on their stack. */
int16_t motor_target(uint8_t side);

/* ---- 2. Controller (portable; motor_ctl.c) -------------------------------------------- */

/* Wheel speeds for a forward speed (mm/s) and turn rate (cdeg/s): left = v - w T/2,
 * right = v + w T/2 (T = robot.h track). When a wheel would exceed limit_mm_s (1..2000)
 * both are scaled by the same factor, so the ratio left/right (the turn radius) is kept.
 * Returns 1 when scaled, else 0. */
uint8_t motor_mix(int16_t v_mm_s, int16_t w_cdeg_s, int16_t limit_mm_s, int16_t *left,
                  int16_t *right);

/* The duty for a drive (-1024..1024, clamped): 0 stays 0, others are mapped linearly onto
 * +-(deadband..1024), deadband 0..MOTOR_CAL_DEADBAND_MAX. */
int16_t motor_deadband(int16_t drive, uint16_t deadband);

/* One slew-limited step from `from` toward `to`: the change is at most
 * MOTOR_SLEW_PER_MS x dt_ms. */
int16_t motor_slew(int16_t from, int16_t to, uint16_t dt_ms);

/* Controller at rest: state OFF, bridge coasting, no faults. */
void motor_ctl_init(motor_ctl_t *c);

/* New wheel-speed command (mm/s, clamped to MOTOR_SPEED_LIMIT_MM_S) at now_ms: enters RUN,
 * clears the faults, restarts the timeout. Returns 1 when a speed was clamped, else 0. */
uint8_t motor_ctl_set(motor_ctl_t *c, int16_t left, int16_t right, uint32_t now_ms);

/* Stop at now_ms: brake both wheels until they rest, then OFF. A stop while OFF stays OFF. */
void motor_ctl_stop(motor_ctl_t *c, uint32_t now_ms);

/* Switches off now: OFF, both outputs COAST. */
void motor_ctl_off(motor_ctl_t *c);

/* Starts the motor calibration at now_ms (the wheels must be off the ground): open loop,
 * the two wheels turning opposite ways (a robot left on the floor only spins on the spot),
 * each at a low and a high duty in both directions, then braked; about 12 s. The counts at
 * each duty give the line speed = k (duty - dead band): the dead band and the full-duty
 * speed of each motor, stored in motor_cal on success. Any command, stop or off ends it
 * (MOTOR_CAL_STOPPED); a stall ends it too. The outcome is in cal_result. */
void motor_ctl_calibrate(motor_ctl_t *c, uint32_t now_ms);

/* 1 when a control step is due at now_ms (MOTOR_PERIOD_MS after the last one), else 0. */
uint8_t motor_ctl_due(const motor_ctl_t *c, uint32_t now_ms);

/* One control step at now_ms with the encoder counts since the last step (dl, dr, forward
 * positive). dt = now_ms - last step, clamped to 1..MOTOR_DT_MAX_MS (MOTOR_PERIOD_MS for
 * the first step). Fills out[MOTOR_LEFT], out[MOTOR_RIGHT] with what the bridge must do.
 * Time: no division when dt = MOTOR_PERIOD_MS, two otherwise (32-bit library divisions on
 * the AVR). */
void motor_ctl_step(motor_ctl_t *c, uint32_t now_ms, int16_t dl, int16_t dr,
                    motor_output_t out[MOTOR_SIDES]);

/* The controller's state as a snapshot. */
void motor_ctl_status(const motor_ctl_t *c, motor_status_t *s);

/* ---- 3. Drivers (AVR) ----------------------------------------------------------------- */

/* Timer1 fast PWM 10-bit at 15.625 kHz on OC1A (left EN) and OC1B (right EN); direction
 * pins as outputs; both motors COAST (EN low, IN low). */
void motor_pwm_init(void);

/* Puts one motor (MOTOR_LEFT/RIGHT) in a mode; DRIVE takes duty -1024..1024 (clamped),
 * sign = direction (MOTOR_x_REVERSE applied here). High time at the pin = |duty|/1024
 * exactly; 0 and 1024 are steady levels. Safe with interrupts on. */
void motor_pwm_set(uint8_t side, uint8_t mode, int16_t duty);

/* Encoder inputs (no pull-ups), INT4/INT5 on any edge of A; counts 0. Touches only the
 * INT4/INT5 bits of EICRB, EIMSK and EIFR. */
void motor_encoder_init(void);

/* The two counters, read together with interrupts briefly off. They wrap modulo 2^16:
 * subtract successive readings (as int16) for the motion between them. */
void motor_encoder_read(int16_t *left, int16_t *right);

#endif
