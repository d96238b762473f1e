/*
 * motor_config.h: every tunable of the motion module (speed loop, H-bridge driver, encoders,
 * odometry), with its unit and default. Override any of them on the compiler command line
 * (-DMOTOR_KP_PCT=80) or by editing the default here; the checks at the end refuse values the
 * fixed-point code was not sized for.
 *
 * The geometry (wheel diameter, track, counts per revolution, nominal wheel speed) is not
 * here: it lives in robot.h, once, for the firmware and the simulator alike.
 *
 * Tuning the speed loop (README "Motors"): measure the wheel speed at full duty on a fresh
 * battery (MOTOR_FF_SPEED_MM_S), the duty at which a wheel starts to turn
 * (MOTOR_DEADBAND_DUTY) and the time a wheel takes to reach 63 % of a step (MOTOR_REF_TAU_MS);
 * then the default gains (MOTOR_KP_PCT, MOTOR_KI_PCT_PER_S) need no change.
 */
#ifndef MOTOR_CONFIG_H
#define MOTOR_CONFIG_H

#include "robot.h"

/* ---- Speed loop ------------------------------------------------------------------------ */

/* Control period, ms. 10 ms = a tenth of the motor's lag, so the loop delay is small against
 * the plant; one encoder count is then 57 mm/s of speed, which the motor's own lag smooths
 * to a ripple of a few mm/s (make bench prints the speed loop's share of the CPU). */
#ifndef MOTOR_PERIOD_MS
#define MOTOR_PERIOD_MS 10
#endif

/* Longest interval one control step accepts, ms: a main loop that stalls longer has the
 * excess ignored (the step is computed as if this much time had passed). */
#ifndef MOTOR_DT_MAX_MS
#define MOTOR_DT_MAX_MS 50
#endif

/* Wheel speed at full duty on a nominal battery, mm/s: the feed-forward's slope. */
#ifndef MOTOR_FF_SPEED_MM_S
#define MOTOR_FF_SPEED_MM_S ROBOT_MAX_WHEEL_SPEED_MM_S
#endif

/* Time constant of the reference model, ms: the speed a wheel is asked to follow rises
 * toward a new command along exp(-t/tau). Set it to the motor's own lag, so that the
 * feed-forward alone moves a nominal wheel along the model and the PI only corrects what
 * the feed-forward gets wrong (battery, load, motor spread), without integral overshoot. */
#ifndef MOTOR_REF_TAU_MS
#define MOTOR_REF_TAU_MS 100
#endif

/* Proportional gain, % of the feed-forward slope: at 100 a speed error of X mm/s adds the
 * duty that drives X mm/s on a nominal battery. The speed ripple that the encoder's
 * quantisation causes grows with it: about 3 mm/s peak-to-peak at 50, 6 at 100. */
#ifndef MOTOR_KP_PCT
#define MOTOR_KP_PCT 50
#endif

/* Integral gain, % of the feed-forward slope per second: the integral term adds
 * KI/100 x (duty for 1 mm/s) for every mm the wheel is behind its reference travel.
 * With KP = 50 the error a weak battery leaves behind the feed-forward then decays with
 * natural frequency 12 rad/s and damping 0.6 (10 rad/s, 0.66 at 70 % battery): a step is
 * met within 5 % in 0.3 s. Raising KI speeds this up and lowers the damping. */
#ifndef MOTOR_KI_PCT_PER_S
#define MOTOR_KI_PCT_PER_S 1500
#endif

/* Wheel speed limit, mm/s: commands are clamped to it and motor_drive() scales both wheels
 * into it (keeping the turn ratio). Leave headroom below MOTOR_FF_SPEED_MM_S for the PI to
 * make up a weak battery. */
#ifndef MOTOR_SPEED_LIMIT_MM_S
#define MOTOR_SPEED_LIMIT_MM_S 400
#endif

/* ---- H-bridge drive -------------------------------------------------------------------- */

/* Duty (of MOTOR_DUTY_FULL = 1024) below which a wheel does not turn: the controller's drive
 * 1..1024 is mapped onto DEADBAND..1024 so that the loop sees a linear plant. */
#ifndef MOTOR_DEADBAND_DUTY
#define MOTOR_DEADBAND_DUTY 102
#endif

/* Slew limit of the drive, duty counts per ms (1024 / 20 = full scale in 51 ms): limits the
 * current surge of a step and wheel slip. It applies to the drive before the dead-band
 * mapping, so a reversal jumps the dead band (no torque there) instead of crawling through
 * it. */
#ifndef MOTOR_SLEW_PER_MS
#define MOTOR_SLEW_PER_MS 20
#endif

/* Motor direction: 1 swaps forward and reverse on that side in software (the same as
 * swapping the motor's two leads on the L298N outputs). */
#ifndef MOTOR_L_REVERSE
#define MOTOR_L_REVERSE 0
#endif
#ifndef MOTOR_R_REVERSE
#define MOTOR_R_REVERSE 0
#endif

/* ---- Safety ---------------------------------------------------------------------------- */

/* Command timeout, ms: with no motor_set_wheels()/motor_drive() for this long the wheels are
 * braked to rest and the bridge switched off. Send commands at least every 100-200 ms. */
#ifndef MOTOR_CMD_TIMEOUT_MS
#define MOTOR_CMD_TIMEOUT_MS 300
#endif

/* While stopping: brake until both wheels have shown no encoder count for this long, ms
 * (50 ms: below 11 mm/s)... */
#ifndef MOTOR_STILL_MS
#define MOTOR_STILL_MS 50
#endif
/* ...or at most this long, ms; then the bridge is switched off (coast, EN low). */
#ifndef MOTOR_BRAKE_MAX_MS
#define MOTOR_BRAKE_MAX_MS 500
#endif

/* Stall: a wheel driven with at least this drive (of 1024) that shows no encoder count for
 * MOTOR_STALL_MS is blocked or has lost its encoder; both wheels are then stopped and
 * MOTOR_FAULT_STALL is set until the next command. Without it a dead encoder would let the
 * integrator run the motor at full duty. */
#ifndef MOTOR_STALL_DRIVE
#define MOTOR_STALL_DRIVE 410
#endif
#ifndef MOTOR_STALL_MS
#define MOTOR_STALL_MS 500
#endif

/* ---- Encoders -------------------------------------------------------------------------- */

/* Count direction: 1 negates that wheel's counts (the same as swapping its A and B wires).
 * Convention at the MCU's pins (README "Encoders"): wheel forward = A leads B by a quarter
 * cycle, so A changes to the level opposite B's; counts then increase. */
#ifndef MOTOR_ENC_L_REVERSE
#define MOTOR_ENC_L_REVERSE 0
#endif
#ifndef MOTOR_ENC_R_REVERSE
#define MOTOR_ENC_R_REVERSE 0
#endif

/* ---- Odometry -------------------------------------------------------------------------- */

/* odometry_update() integrates at most this many counts per wheel per sub-step (larger
 * deltas are split), which bounds the midpoint rule's error per sub-step (heading change
 * <= 2 x 16 x 0.217 deg = 6.9 deg: length error < 0.07 %). Normal updates (every control
 * period, <= 9 counts) are one sub-step. */
#ifndef ODOMETRY_SUBSTEP_COUNTS
#define ODOMETRY_SUBSTEP_COUNTS 16
#endif

/* ---- Checks: the ranges the fixed-point arithmetic was sized for ----------------------- */
#if MOTOR_PERIOD_MS < 2 || MOTOR_PERIOD_MS > 50
#error "MOTOR_PERIOD_MS must be 2..50"
#endif
#if MOTOR_DT_MAX_MS < MOTOR_PERIOD_MS || MOTOR_DT_MAX_MS > 100
#error "MOTOR_DT_MAX_MS must be MOTOR_PERIOD_MS..100"
#endif
#if MOTOR_FF_SPEED_MM_S < 50 || MOTOR_FF_SPEED_MM_S > 2000
#error "MOTOR_FF_SPEED_MM_S must be 50..2000"
#endif
#if MOTOR_SPEED_LIMIT_MM_S < 1 || MOTOR_SPEED_LIMIT_MM_S > 2000
#error "MOTOR_SPEED_LIMIT_MM_S must be 1..2000"
#endif
#if MOTOR_REF_TAU_MS < 5 || MOTOR_REF_TAU_MS > 2000
#error "MOTOR_REF_TAU_MS must be 5..2000"
#endif
#if MOTOR_KP_PCT < 0 || MOTOR_KP_PCT > 1000
#error "MOTOR_KP_PCT must be 0..1000"
#endif
#if MOTOR_KI_PCT_PER_S < 1 || MOTOR_KI_PCT_PER_S > 5000
#error "MOTOR_KI_PCT_PER_S must be 1..5000 (the integral gain's fixed point is sized for it)"
#endif
#if MOTOR_DEADBAND_DUTY < 0 || MOTOR_DEADBAND_DUTY > 512
#error "MOTOR_DEADBAND_DUTY must be 0..512 (of 1024)"
#endif
#if MOTOR_SLEW_PER_MS < 1 || MOTOR_SLEW_PER_MS > 1024
#error "MOTOR_SLEW_PER_MS must be 1..1024"
#endif
#if MOTOR_CMD_TIMEOUT_MS < 2 * MOTOR_PERIOD_MS || MOTOR_CMD_TIMEOUT_MS > 10000
#error "MOTOR_CMD_TIMEOUT_MS must be 2 x MOTOR_PERIOD_MS..10000"
#endif
#if MOTOR_STILL_MS < MOTOR_PERIOD_MS || MOTOR_BRAKE_MAX_MS < MOTOR_STILL_MS || \
		MOTOR_BRAKE_MAX_MS > 10000
#error "need MOTOR_PERIOD_MS <= MOTOR_STILL_MS <= MOTOR_BRAKE_MAX_MS <= 10000"
#endif
#if MOTOR_STALL_DRIVE < 1 || MOTOR_STALL_DRIVE > 1024 || MOTOR_STALL_MS < 50 || \
		MOTOR_STALL_MS > 10000
#error "MOTOR_STALL_DRIVE must be 1..1024 and MOTOR_STALL_MS 50..10000"
#endif
#if ODOMETRY_SUBSTEP_COUNTS < 1 || ODOMETRY_SUBSTEP_COUNTS > 64
#error "ODOMETRY_SUBSTEP_COUNTS must be 1..64"
#endif

#endif
