/*
 * motor_ctl.c: the speed loop, mixing, dead band, slew limit and safety logic of motor.h
 * (portable: the host tests run exactly this code).
 *
 * Why this structure. The plant is a DC gear motor seen through the dead-band compensation:
 * nearly linear, wheel speed = K x drive with a first-order lag tau (docs/design.md §10: K = 500 mm/s at
 * full drive, tau = 0.1 s), and K falls with the battery. The encoders give one count per
 * 0.567 mm, so a speed measured over one 10 ms period is quantised to 57 mm/s.
 *  - Feed-forward drive = v_cmd / K_nominal does most of the work at once.
 *  - A plain PI on (v_cmd - v) would then overshoot: its integral keeps the area the wheel
 *    lagged behind during the rise and gives it back afterwards, although the feed-forward
 *    already holds the right speed (about 13 % for K Kp = 1). So the PI acts on the error
 *    against a reference model instead: vm follows v_cmd with the motor's own lag
 *    (MOTOR_REF_TAU_MS), the path a nominal wheel takes under the feed-forward alone. On a
 *    nominal wheel the error stays ~0; on a weak battery or a slower motor it is what the
 *    feed-forward got wrong, and only that is corrected.
 *  - The integral of the speed error is the travel error: e = (reference travel) - counts x
 *    0.567 mm. Summing travel, not quantised speeds, keeps the integral exact to one count,
 *    and the wheels keep their distances: the robot drives straight even with unequal motors.
 *  - Gains in the feed-forward's units (motor_config.h): KP 100 % means K Kp = 1. With the
 *    plant tau v' + v = K u the error obeys tau e'' + (1 + K Kp) e' + K Ki e = disturbance:
 *    KP 50 %, KI 1500 %/s give w0 = 12 rad/s, damping 0.61 (70 % battery: 10 rad/s, 0.66).
 *    KP is kept low because the P term sees the encoder's 57 mm/s quantisation steps; the
 *    integral of travel does not.
 *  - Anti-windup: at full duty the reference model waits (a reference governor): the error
 *    that would wind the integral up is never created, and the model stays at the speed the
 *    wheel can reach. The lag the slew limit causes is not integrated, and the travel error
 *    is clamped where the integral term alone is full duty (a blocked wheel).
 *
 * Fixed-point ranges (checked by the clamps below): speeds |v| <= 2000 mm/s; model mm/s x 256
 * (|.| <= 2^19); travel um x 256 per step (|.| <= 2^29); counts per step |d| <= 8191;
 * dt <= 100 ms. Each product is noted where it is formed.
 */
#include "motor.h"

#include "fixmath.h"
#include "compiler.h"
#include "motor_geometry.h"

#define FULL MOTOR_DUTY_FULL

/* Proportional gain: duty per mm/s of speed error, x 256. */
#define KP_Q8                                                                     \
	((int32_t)(((int64_t)FULL * 256 * MOTOR_KP_PCT + 50L * MOTOR_FF_SPEED_MM_S) / \
	           (100L * MOTOR_FF_SPEED_MM_S)))
/* Integral gain: duty per um of travel error, x 2^20. */
#define KI_Q20                                                                                    \
	((int32_t)(((int64_t)FULL * (1L << 20) * MOTOR_KI_PCT_PER_S + 50000L * MOTOR_FF_SPEED_MM_S) / \
	           (100000L * MOTOR_FF_SPEED_MM_S)))
/* Travel error (um x 256) at which the integral term alone is full duty; capped at 2^30. */
#define ERR_MAX_UM ((((int64_t)FULL << 20) + KI_Q20 - 1) / KI_Q20)
#define ERR_MAX    ((int32_t)(ERR_MAX_UM * 256 < (1L << 30) ? ERR_MAX_UM * 256 : (1L << 30)))

#define SPEED_MAX  2000 /* |speed| the arithmetic carries, mm/s */
_Static_assert(KP_Q8 < 32768, "KP_Q8 must fit 16 bits (a 16 x 16 multiply)");
/* |counts| per step accepted: 2047 x MOTOR_CAL_UM_PER_COUNT_Q8_MAX < 2^30. (At the
 * reference robot's 0.567 mm a count, 2000 mm/s for 100 ms is 353 counts.) */
#define COUNTS_MAX 2047
_Static_assert((int64_t)COUNTS_MAX *MOTOR_CAL_UM_PER_COUNT_Q8_MAX <= (1L << 30),
               "a step's travel must fit 2^30 um x 256");
#define DE_MAX         (1L << 29) /* |travel error| of one step, um x 256 */

/* ---- Calibration values ---------------------------------------------------------------- */

/* The defaults' feed-forward: 1024 x 2048 / MOTOR_FF_SPEED_MM_S, rounded. */
#define FF_Q11_DEFAULT ((uint16_t)((2097152UL + MOTOR_FF_SPEED_MM_S / 2) / MOTOR_FF_SPEED_MM_S))

_Static_assert(ROBOT_WHEEL_DIAMETER_UM % 10 == 0,
               "robot.h: the wheel diameter is set in 10 um steps");
_Static_assert(ROBOT_WHEEL_DIAMETER_UM / 10 >= MOTOR_CAL_WHEEL_MIN &&
                       ROBOT_WHEEL_DIAMETER_UM / 10 <= MOTOR_CAL_WHEEL_MAX,
               "robot.h: wheel diameter out of range");
_Static_assert(ROBOT_TRACK_MM * 100L >= MOTOR_CAL_TRACK_MIN &&
                       ROBOT_TRACK_MM * 100L <= MOTOR_CAL_TRACK_MAX,
               "robot.h: track out of range (50..650 mm)");
_Static_assert(MOTOR_UM_PER_COUNT_Q8 <= MOTOR_CAL_UM_PER_COUNT_Q8_MAX,
               "robot.h: more than 2.048 mm of wheel travel per encoder count");
_Static_assert(MOTOR_DEADBAND_DUTY <= MOTOR_CAL_DEADBAND_MAX, "MOTOR_DEADBAND_DUTY out of range");

/* The compile-time geometry of motor_geometry.h is the defaults' derived part, so that the
 * defaults need no computation at boot; motor_cal_update() gives the same values (the host
 * tests check it). */
#define MOTOR_CAL_DEFAULTS                                                              \
	{                                                                                   \
		.wheel_10um = { ROBOT_WHEEL_DIAMETER_UM / 10, ROBOT_WHEEL_DIAMETER_UM / 10 },   \
		.track_10um = ROBOT_TRACK_MM * 100, .counts_per_rev = ROBOT_ENC_COUNTS_PER_REV, \
		.deadband = { MOTOR_DEADBAND_DUTY, MOTOR_DEADBAND_DUTY },                       \
		.ff_q11 = { FF_Q11_DEFAULT, FF_Q11_DEFAULT },                                   \
		.um_per_count_q8 = { MOTOR_UM_PER_COUNT_Q8, MOTOR_UM_PER_COUNT_Q8 },            \
		.bam_per_count = { ODOMETRY_BAM_PER_COUNT, ODOMETRY_BAM_PER_COUNT },            \
		.mm_s_per_cdeg_s_q20 = MOTOR_MM_S_PER_CDEG_S_Q20,                               \
	}

motor_cal_t motor_cal = MOTOR_CAL_DEFAULTS;
static const FLASH motor_cal_t cal_defaults = MOTOR_CAL_DEFAULTS;

void motor_cal_default(motor_cal_t *c)
{
	*c = cal_defaults;
}

/* round(a x 2^shift / den) in 32 bits, for den < 2^31 and a result below 2^32: the
 * integer part by one division, the rest bit by bit (shift-and-subtract). */
static uint32_t scale_pow2(uint32_t a, uint8_t shift, uint32_t den)
{
	uint32_t q = a / den, r = a % den;
	for (uint8_t i = 0; i < shift; i++) {
		q <<= 1;
		r <<= 1; /* r < den < 2^31 */
		if (r >= den) {
			r -= den;
			q |= 1;
		}
	}
	if (r >= den - r) /* 2r >= den: round half up */
		q++;
	return q;
}

/* Wheel travel of one count, um x 256: D x pi x 256 / counts with pi = 355/113, in 0.01 mm
 * (D_um = 10 D). Same rational, same rounding as MOTOR_UM_PER_COUNT_Q8. */
uint32_t motor_cal_um_per_count_q8(uint16_t wheel_10um, uint16_t counts)
{
	return scale_pow2((uint32_t)wheel_10um * 10u * MOTOR_PI_NUM, 8,
	                  (uint32_t)MOTOR_PI_DEN * counts);
}

int8_t motor_cal_check(const motor_cal_t *c)
{
	if (c->track_10um < MOTOR_CAL_TRACK_MIN || c->track_10um > MOTOR_CAL_TRACK_MAX ||
	    c->counts_per_rev < MOTOR_CAL_COUNTS_MIN || c->counts_per_rev > MOTOR_CAL_COUNTS_MAX ||
	    c->spin_q15 > MOTOR_CAL_TURN_MAX_Q15 || c->spin_q15 < -MOTOR_CAL_TURN_MAX_Q15 ||
	    c->arc_q15 > MOTOR_CAL_TURN_MAX_Q15 || c->arc_q15 < -MOTOR_CAL_TURN_MAX_Q15)
		return MOTOR_CAL_ERR_RANGE;
	for (uint8_t i = 0; i < MOTOR_SIDES; i++) {
		uint16_t ff_min = motor_cal_ff_q11(MOTOR_CAL_FF_MAX_MM_S);
		if (c->wheel_10um[i] < MOTOR_CAL_WHEEL_MIN || c->wheel_10um[i] > MOTOR_CAL_WHEEL_MAX ||
		    c->deadband[i] > MOTOR_CAL_DEADBAND_MAX || c->ff_q11[i] < ff_min ||
		    c->ff_q11[i] > motor_cal_ff_q11(MOTOR_CAL_FF_MIN_MM_S))
			return MOTOR_CAL_ERR_RANGE;
		if (motor_cal_um_per_count_q8(c->wheel_10um[i], c->counts_per_rev) >
		    MOTOR_CAL_UM_PER_COUNT_Q8_MAX)
			return MOTOR_CAL_ERR_RESOLUTION;
	}
	return MOTOR_CAL_OK;
}

void motor_cal_update(motor_cal_t *c)
{
	uint32_t den = (uint32_t)c->counts_per_rev * c->track_10um; /* < 2^28 */
	for (uint8_t i = 0; i < MOTOR_SIDES; i++) {
		c->um_per_count_q8[i] =
				(int32_t)motor_cal_um_per_count_q8(c->wheel_10um[i], c->counts_per_rev);
		/* D x 2^31 / (counts x track): the units cancel; even, so that its half is exact.
		 * D < counts x track (D <= 300 mm, counts x track >= 800 mm): the quotient < 2^30. */
		c->bam_per_count[i] = (int32_t)(2u * scale_pow2(c->wheel_10um[i], 30, den));
	}
	/* track/2 x pi/18000 x 2^20 = track_10um x 355 x 2^20 / (113 x 3 600 000). */
	c->mm_s_per_cdeg_s_q20 = (uint16_t)scale_pow2((uint32_t)c->track_10um * MOTOR_PI_NUM, 20,
	                                              MOTOR_PI_DEN * 3600000UL);
}

uint16_t motor_cal_ff_q11(uint16_t full_mm_s)
{
	if (full_mm_s == 0)
		return 0xFFFFu;
	uint32_t q = (2097152UL + full_mm_s / 2u) / full_mm_s;
	return (uint16_t)(q > 0xFFFFu ? 0xFFFFu : q);
}

uint16_t motor_cal_full_mm_s(uint16_t ff_q11)
{
	if (ff_q11 == 0)
		return 0xFFFFu;
	uint32_t v = (2097152UL + ff_q11 / 2u) / ff_q11;
	return (uint16_t)(v > 0xFFFFu ? 0xFFFFu : v);
}

/* The reference model's step factor 2dt / (2 tau + dt) (<= 1), x 2^15, and 1/dt x 2^16:
 * compile-time constants at the nominal period, so that a normal step divides nothing
 * (a 32-bit division costs ~600 cycles on the AVR). */
#define ALPHA_Q15(dt) \
	((int32_t)((65536L * (dt) + MOTOR_REF_TAU_MS + (dt) / 2) / (2L * MOTOR_REF_TAU_MS + (dt))))
#define INV_DT_Q16(dt) ((int32_t)((65536L + (dt) / 2) / (dt)))

typedef struct {
	uint16_t dt;    /* ms */
	int32_t alpha;  /* ALPHA_Q15(dt), <= 32768 */
	int32_t inv_dt; /* INV_DT_Q16(dt) */
} step_k_t;

static step_k_t step_constants(uint16_t dt)
{
	step_k_t k;
	k.dt = dt;
	if (dt == MOTOR_PERIOD_MS) {
		k.alpha = ALPHA_Q15(MOTOR_PERIOD_MS);
		k.inv_dt = INV_DT_Q16(MOTOR_PERIOD_MS);
	} else {
		k.alpha = ALPHA_Q15(dt);
		k.inv_dt = INV_DT_Q16(dt);
	}
	if (k.alpha > 32768)
		k.alpha = 32768; /* dt > 2 tau: the model jumps to the command */
	return k;
}

/* Travel in dt (um x 256, |.| <= 2^30) -> mm/s, rounded to nearest, clamped to +-lim:
 * (um x 2^16/dt) >> 16; |um| <= lim x dt keeps the product below 2^31 for lim <= 4000
 * (dt x 2^16/dt < 2^16 x 1.01). */
static int32_t per_dt(int32_t travel, const step_k_t *k, int16_t lim)
{
	int32_t um = (travel + 128) >> 8;
	int32_t bound = (int32_t)lim * k->dt;
	if (um > bound)
		um = bound;
	if (um < -bound)
		um = -bound;
	return (um * k->inv_dt + 32768) >> 16;
}

/* x >> (8 + m): a whole-byte move, then m single shifts. avr-gcc -Os emits an (8 + m)-pass
 * loop for the plain shift (~6 cycles a pass); the empty asm keeps it from merging the two
 * shifts again. Same result as x >> (8 + m) (arithmetic, rounding toward -inf). */
static inline int32_t asr8_then(int32_t x, uint8_t m)
{
	x >>= 8;
#if defined(__AVR__)
	__asm__("" : "+r"(x));
#endif
	return x >> m;
}

static int32_t clamp32(int32_t v, int32_t lo, int32_t hi)
{
	return v < lo ? lo : (v > hi ? hi : v);
}

uint8_t motor_mix(int16_t v_mm_s, int16_t w_cdeg_s, int16_t limit_mm_s, int16_t *left,
                  int16_t *right)
{
	/* |w| <= 32768 cdeg/s x 59480 (Q20, a 650 mm track) < 2^31: half the speed difference,
	 * rounded. */
	int32_t half = ((int32_t)w_cdeg_s * motor_cal.mm_s_per_cdeg_s_q20 + (1L << 19)) >> 20;
	int32_t l = (int32_t)v_mm_s - half, r = (int32_t)v_mm_s + half;
	int32_t lim = clamp32(limit_mm_s, 1, SPEED_MAX);
	int32_t al = l < 0 ? -l : l, ar = r < 0 ? -r : r;
	int32_t m = al > ar ? al : ar;
	uint8_t scaled = 0;
	if (m > lim) {
		/* Same factor lim/m for both wheels (|l| x lim <= 2^16 x 2000): the ratio l/r, and so
		 * the path's curvature, is kept to the rounding of one mm/s. */
		l = (l * lim) / m;
		r = (r * lim) / m;
		scaled = 1;
	}
	*left = (int16_t)l;
	*right = (int16_t)r;
	return scaled;
}

int16_t motor_deadband(int16_t drive, uint16_t deadband)
{
	int32_t d = clamp32(drive, -FULL, FULL);
	if (d == 0)
		return 0;
	int32_t mag = d < 0 ? -d : d;
	int32_t db = deadband > MOTOR_CAL_DEADBAND_MAX ? MOTOR_CAL_DEADBAND_MAX : deadband;
	/* 1..1024 -> deadband..1024, rounded to nearest; 1024 stays 1024. (An unsigned 16 x 16
	 * multiply, <= 2^20, and the shift by 10 as a byte move and two shifts.) */
	uint32_t p = (uint32_t)(uint16_t)mag * (uint16_t)(FULL - db) + FULL / 2;
	int32_t duty = db + asr8_then((int32_t)p, 2);
	if (duty > FULL)
		duty = FULL;
	return (int16_t)(d < 0 ? -duty : duty);
}

int16_t motor_slew(int16_t from, int16_t to, uint16_t dt_ms)
{
	int32_t step = (int32_t)MOTOR_SLEW_PER_MS * dt_ms;
	int32_t diff = (int32_t)to - from;
	if (diff > step)
		return (int16_t)(from + step);
	if (diff < -step)
		return (int16_t)(from - step);
	return to;
}

static void wheel_reset(motor_wheel_t *w, int16_t speed_now)
{
	/* (the target stays: a reset restarts the loop, not the command) */
	w->model = (int32_t)speed_now * 256;
	w->err = 0;
	w->drive = 0;
	w->stall_ms = 0;
}

void motor_ctl_init(motor_ctl_t *c)
{
	for (uint8_t i = 0; i < MOTOR_SIDES; i++) {
		motor_wheel_t *w = &c->w[i];
		w->target = 0;
		w->speed = 0;
		w->still_ms = 0;
		wheel_reset(w, 0);
		w->out.mode = MOTOR_COAST;
		w->out.duty = 0;
	}
	c->last_step_ms = 0;
	c->last_cmd_ms = 0;
	c->phase_ms = 0;
	c->state = MOTOR_STATE_OFF;
	c->faults = 0;
	c->stepped = 0;
	c->cal_phase = 0;
	c->cal_result = MOTOR_CAL_NONE;
}

/* A calibration under way is abandoned by whatever takes the motors over. */
static void end_calibration(motor_ctl_t *c)
{
	if (c->state == MOTOR_STATE_CALIBRATE)
		c->cal_result = MOTOR_CAL_STOPPED;
}

uint8_t motor_ctl_set(motor_ctl_t *c, int16_t left, int16_t right, uint32_t now_ms)
{
	int16_t t[MOTOR_SIDES] = { left, right };
	uint8_t clamped = 0;
	end_calibration(c);
	c->faults = 0;
	for (uint8_t i = 0; i < MOTOR_SIDES; i++) {
		int32_t v = clamp32(t[i], -MOTOR_SPEED_LIMIT_MM_S, MOTOR_SPEED_LIMIT_MM_S);
		if (v != t[i])
			clamped = 1;
		c->w[i].target = (int16_t)v;
		/* Starting (or restarting from a stop): the model takes over from the wheel's
		 * measured speed, so that a rolling wheel is not first pulled to 0. */
		if (c->state != MOTOR_STATE_RUN)
			wheel_reset(&c->w[i], c->w[i].speed);
	}
	if (clamped)
		c->faults |= MOTOR_FAULT_CLAMPED;
	c->state = MOTOR_STATE_RUN;
	c->last_cmd_ms = (uint16_t)now_ms;
	return clamped;
}

/* Both wheels: no target, loop state cleared, the bridge told `mode` (brake or coast). */
static void halt_wheels(motor_ctl_t *c, uint8_t mode)
{
	for (uint8_t i = 0; i < MOTOR_SIDES; i++) {
		wheel_reset(&c->w[i], 0);
		c->w[i].target = 0;
		c->w[i].out.mode = mode;
		c->w[i].out.duty = 0;
	}
}

void motor_ctl_stop(motor_ctl_t *c, uint32_t now_ms)
{
	if (c->state == MOTOR_STATE_OFF)
		return;
	end_calibration(c);
	if (c->state != MOTOR_STATE_STOPPING)
		c->phase_ms = (uint16_t)now_ms;
	c->state = MOTOR_STATE_STOPPING;
	halt_wheels(c, MOTOR_BRAKE);
}

void motor_ctl_off(motor_ctl_t *c)
{
	end_calibration(c);
	c->state = MOTOR_STATE_OFF;
	halt_wheels(c, MOTOR_COAST);
}

uint8_t motor_ctl_due(const motor_ctl_t *c, uint32_t now_ms)
{
	return !c->stepped || (uint16_t)((uint16_t)now_ms - c->last_step_ms) >= MOTOR_PERIOD_MS;
}

/* One wheel's speed loop in RUN. travel: measured travel this step, um x 256. */
static void wheel_step(motor_ctl_t *c, uint8_t side, const step_k_t *k, int32_t travel)
{
	motor_wheel_t *w = &c->w[side];
	if (w->target == 0) {
		/* A zero command holds the wheel with the brake: no dithering across the dead band
		 * around zero speed. */
		wheel_reset(w, 0);
		w->out.mode = MOTOR_BRAKE;
		w->out.duty = 0;
		return;
	}

	/* Reference model, first order: vm += (v - vm) x 2dt / (2 tau + dt) (the bilinear form
	 * of 1 - e^(-dt/tau), within 0.1 % of it for dt <= tau / 2). |diff| <= 2^20: its top
	 * 15 bits x alpha (<= 2^15) < 2^30; the model settles within 1/8 mm/s of the command. */
	int32_t prev = w->model;
	int32_t diff = (int32_t)w->target * 256 - prev;
	/* (diff >> 5) x alpha >> 10, with |diff >> 5| < 2^15 and alpha <= 2^15 as a 16 x 16
	 * multiply; diff >> 5 as (diff x 8) >> 8, since whole-byte shifts are register moves
	 * on the AVR and other shifts are loops. A multiply, not << 3: diff is often negative,
	 * and shifting a negative value left is undefined in C (|diff| x 8 < 2^24 fits). */
	int16_t d5 = (int16_t)((diff * 8) >> 8);
	w->model = prev + asr8_then(fx_mul16su(d5, (uint16_t)k->alpha), 2);

	/* Travel error of this step: the model's travel (trapezoid, mm/s x 256 x ms = um x 256,
	 * |prev + model| x dt <= 2^21 x 100) minus the measured one. (A shift, not / 2: a signed
	 * 32-bit division is a ~600-cycle library call on the AVR.) */
	int32_t ref = ((prev + w->model) * (int32_t)k->dt) >> 1;
	int32_t de = clamp32(ref - travel, -DE_MAX, DE_MAX);

	/* Speed error over the step, mm/s (the P term's input). */
	int32_t ev = per_dt(de, k, 2 * SPEED_MAX);

	/* Feed-forward drive, rounded: |target x ff_q11| <= 2000 x 41943 < 2^27; a 16 x 16
	 * multiply, where target x 1024 / full speed would be a ~600-cycle division on the AVR.
	 * Beyond 2 x full it saturates anyway. */
	int32_t u_ff = clamp32(asr8_then((int32_t)w->target * motor_cal.ff_q11[side] + 1024, 3),
	                       -2 * FULL, 2 * FULL);
	int32_t u_p = fx_mul16((int16_t)ev, (int16_t)KP_Q8) >> 8; /* <= 4000 x 2^16 */
	int32_t err = clamp32(w->err + de, -ERR_MAX, ERR_MAX);    /* <= 2^30 + 2^29 */
	int32_t i_q20 = (err >> 8) * KI_Q20;                      /* <= 2^30 */
	int32_t u_i = (int16_t)(i_q20 >> 16) >> 4;                /* = i_q20 >> 20 */
	/* feed-forward + integral: the saturation tests leave out the P term's quantisation noise */
	int32_t u_fi = u_ff + u_i;
	int32_t u = u_fi + u_p;
	if (u_fi >= FULL || u_fi <= -FULL)
		c->faults |= MOTOR_FAULT_SATURATED;
	/* Anti-windup 1: at full duty the reference model waits where it is instead of running
	 * ahead of a wheel that cannot follow. The model then stays at the speed the wheel can
	 * reach, the travel error stops growing, and a lower command is followed at once. */
	if (((u > FULL || u_fi >= FULL) && diff > 0) || ((u < -FULL || u_fi <= -FULL) && diff < 0))
		w->model = prev;
	int16_t want = (int16_t)clamp32(u, -FULL, FULL);
	int16_t drive = motor_slew(w->drive, want, k->dt);

	/* Anti-windup 2: while the slew limit holds the drive back, the lag it causes is not
	 * integrated (it is not the plant's fault). Anti-windup 3: the clamp of err above. */
	if (!((de > 0 && drive < want) || (de < 0 && drive > want)))
		w->err = err;
	w->drive = drive;
	w->out.mode = MOTOR_DRIVE;
	w->out.duty = motor_deadband(drive, motor_cal.deadband[side]);
}

/* ---- Motor calibration ------------------------------------------------------------------
 * Ten phases, each wheel open loop: settle at the low duty, count, settle at the high duty,
 * count, brake; then the same with both directions swapped. Left and right always turn
 * opposite ways. The counts at each duty, both ways summed, lie on the plant's line
 * counts = k (duty - dead band) (the dead-band compensation assumes that line), so
 *     dead band = lo - c_lo (hi - lo) / (c_hi - c_lo),  full speed = k (1024 - dead band).
 * Settling takes 6 motor lags; a count lasts 2 s: the encoder's whole counts leave the dead
 * band within about 1 % of full duty (about 1 200 counts at the low duty on the reference
 * robot), the full speed within 0.5 %. A dead band wider than the low duty cannot be
 * measured (MOTOR_CAL_NO_MOTION). */
#define CAL_DUTY_LO    410 /* 40 % duty */
#define CAL_DUTY_HI    922 /* 90 % duty */
#define CAL_SETTLE_MS  600
#define CAL_COUNT_MS   2000
#define CAL_BRAKE_MS   600
#define CAL_PHASES     10
#define CAL_MIN_COUNTS 40 /* a wheel that turns less at the low duty in 2 s "did not turn" */

/* The drive of a wheel in a phase, signed (0: braked). */
static int16_t cal_drive(uint8_t phase, uint8_t side)
{
	uint8_t sub = phase % 5;
	if (sub == 4)
		return 0;
	int16_t duty = sub < 2 ? CAL_DUTY_LO : CAL_DUTY_HI;
	return ((phase < 5) == (side == MOTOR_LEFT)) ? duty : (int16_t)-duty;
}

static uint16_t cal_phase_length(uint8_t phase)
{
	uint8_t sub = phase % 5;
	return sub == 4 ? CAL_BRAKE_MS : (sub & 1) ? CAL_COUNT_MS : CAL_SETTLE_MS;
}

static void cal_outputs(motor_ctl_t *c)
{
	for (uint8_t i = 0; i < MOTOR_SIDES; i++) {
		motor_wheel_t *w = &c->w[i];
		int16_t d = cal_drive(c->cal_phase, i);
		w->drive = d; /* the stall check reads it */
		w->out.mode = d ? MOTOR_DRIVE : MOTOR_BRAKE;
		w->out.duty = d;
	}
}

void motor_ctl_calibrate(motor_ctl_t *c, uint32_t now_ms)
{
	end_calibration(c);
	c->faults = 0;
	c->state = MOTOR_STATE_CALIBRATE;
	c->cal_phase = 0;
	c->cal_result = MOTOR_CAL_NONE;
	c->phase_ms = (uint16_t)now_ms;
	for (uint8_t i = 0; i < MOTOR_SIDES; i++) {
		motor_wheel_t *w = &c->w[i];
		w->target = 0;
		w->cal_counts[0] = 0;
		w->cal_counts[1] = 0;
		w->stall_ms = 0;
	}
	cal_outputs(c);
}

/* A wheel's dead band and feed-forward from its counts; 0, or MOTOR_CAL_OUT_OF_RANGE. */
static NOINLINE uint8_t cal_figures(uint8_t side, const motor_wheel_t *w, uint16_t *deadband,
                                    uint16_t *ff)
{
	int32_t lo = w->cal_counts[0], hi = w->cal_counts[1], rise = hi - lo;
	if (lo < CAL_MIN_COUNTS || rise < CAL_MIN_COUNTS)
		return MOTOR_CAL_OUT_OF_RANGE;
	/* lo x 512 < 2^31 for lo < 4 million counts (far beyond any wheel in 4 s) */
	int32_t db = CAL_DUTY_LO - (lo * (CAL_DUTY_HI - CAL_DUTY_LO) + rise / 2) / rise;
	if (db < 0)
		db = 0; /* no dead band to speak of */
	if (db > (int32_t)MOTOR_CAL_DEADBAND_MAX)
		return MOTOR_CAL_OUT_OF_RANGE;
	/* Counts at full duty in the 4 s counted, then mm/s: counts x um_q8 / (256 x 1000 x 4). */
	uint32_t full = (uint32_t)((rise * (FULL - db) + (CAL_DUTY_HI - CAL_DUTY_LO) / 2) /
	                           (CAL_DUTY_HI - CAL_DUTY_LO));
	uint32_t um4 = (uint32_t)motor_cal.um_per_count_q8[side] >> 2;
	if (um4 == 0 || full > 0xFFFFFFFFu / um4)
		return MOTOR_CAL_OUT_OF_RANGE;
	uint32_t mm_s = (full * um4 + 128000u) / 256000u;
	if (mm_s < MOTOR_CAL_FF_MIN_MM_S || mm_s > MOTOR_CAL_FF_MAX_MM_S)
		return MOTOR_CAL_OUT_OF_RANGE;
	*deadband = (uint16_t)db;
	*ff = motor_cal_ff_q11((uint16_t)mm_s);
	return 0;
}

/* Ends the calibration with `result`: both wheels braked to rest, then off. */
static void cal_finish(motor_ctl_t *c, uint8_t result, uint32_t now_ms)
{
	c->cal_result = result;
	c->state = MOTOR_STATE_STOPPING;
	c->phase_ms = (uint16_t)now_ms;
	halt_wheels(c, MOTOR_BRAKE);
}

/* One step of the calibration with the step's counts n. Out of line, so that the speed
 * loop's step keeps few registers to save. */
static NOINLINE void cal_step(motor_ctl_t *c, uint32_t now_ms, const int16_t n[MOTOR_SIDES])
{
	uint8_t sub = c->cal_phase % 5;
	if (sub & 1) {
		for (uint8_t i = 0; i < MOTOR_SIDES; i++)
			c->w[i].cal_counts[sub == 3] += cal_drive(c->cal_phase, i) > 0 ? n[i] : -n[i];
	}
	if ((uint16_t)((uint16_t)now_ms - c->phase_ms) < cal_phase_length(c->cal_phase))
		return;
	if (c->cal_phase == 1) {
		/* The first count, one way only: each wheel must have turned the way it was driven. */
		for (uint8_t i = 0; i < MOTOR_SIDES; i++) {
			int32_t k = c->w[i].cal_counts[0];
			if (k < CAL_MIN_COUNTS) {
				cal_finish(c, k <= -CAL_MIN_COUNTS ? MOTOR_CAL_REVERSED : MOTOR_CAL_NO_MOTION,
				           now_ms);
				return;
			}
		}
	}
	if (++c->cal_phase < CAL_PHASES) {
		c->phase_ms = (uint16_t)now_ms;
		cal_outputs(c);
		return;
	}
	uint16_t db[MOTOR_SIDES], ff[MOTOR_SIDES];
	for (uint8_t i = 0; i < MOTOR_SIDES; i++) {
		if (cal_figures(i, &c->w[i], &db[i], &ff[i])) {
			cal_finish(c, MOTOR_CAL_OUT_OF_RANGE, now_ms);
			return;
		}
	}
	for (uint8_t i = 0; i < MOTOR_SIDES; i++) {
		motor_cal.deadband[i] = db[i];
		motor_cal.ff_q11[i] = ff[i];
	}
	cal_finish(c, MOTOR_CAL_DONE, now_ms);
}

void motor_ctl_step(motor_ctl_t *c, uint32_t now_ms, int16_t dl, int16_t dr,
                    motor_output_t out[MOTOR_SIDES])
{
	uint16_t elapsed_ms = (uint16_t)((uint16_t)now_ms - c->last_step_ms);
	uint16_t dt_ms = MOTOR_PERIOD_MS;
	if (c->stepped)
		dt_ms = (uint16_t)(elapsed_ms < 1
		                           ? 1
		                           : (elapsed_ms > MOTOR_DT_MAX_MS ? MOTOR_DT_MAX_MS : elapsed_ms));
	c->stepped = 1;
	c->last_step_ms = (uint16_t)now_ms;
	step_k_t k = step_constants(dt_ms);
	int16_t counts[MOTOR_SIDES] = { dl, dr };
	int32_t travel[MOTOR_SIDES];
	uint8_t still = 1; /* both wheels still for MOTOR_STILL_MS */
	for (uint8_t i = 0; i < MOTOR_SIDES; i++) {
		motor_wheel_t *wheel = &c->w[i];
		counts[i] = (int16_t)clamp32(counts[i], -COUNTS_MAX, COUNTS_MAX);
		travel[i] = counts[i] * motor_cal.um_per_count_q8[i]; /* <= 2^30 */
		wheel->speed = (int16_t)per_dt(travel[i], &k, 4000);
		/* A wheel driven above MOTOR_STALL_DRIVE over the interval that counts nothing is
		 * stalling. */
		int16_t drive_mag = wheel->drive < 0 ? (int16_t)-wheel->drive : wheel->drive;
		if (counts[i] != 0)
			wheel->still_ms = 0;
		else if (wheel->still_ms < 60000u)
			wheel->still_ms = (uint16_t)(wheel->still_ms + dt_ms);
		if (counts[i] != 0 || drive_mag < MOTOR_STALL_DRIVE)
			wheel->stall_ms = 0;
		else if (wheel->stall_ms < 60000u)
			wheel->stall_ms = (uint16_t)(wheel->stall_ms + dt_ms);
		if (wheel->still_ms < MOTOR_STILL_MS)
			still = 0;
	}
	if (c->state == MOTOR_STATE_RUN &&
	    (uint16_t)((uint16_t)now_ms - c->last_cmd_ms) >= MOTOR_CMD_TIMEOUT_MS) {
		c->faults |= MOTOR_FAULT_TIMEOUT;
		motor_ctl_stop(c, now_ms);
	} else if (c->state == MOTOR_STATE_RUN || c->state == MOTOR_STATE_CALIBRATE) {
		for (uint8_t i = 0; i < MOTOR_SIDES; i++)
			if (c->w[i].stall_ms >= MOTOR_STALL_MS)
				c->faults |= MOTOR_FAULT_STALL;
		if ((c->faults & MOTOR_FAULT_STALL) && c->state == MOTOR_STATE_CALIBRATE)
			cal_finish(c, MOTOR_CAL_STALLED, now_ms);
		else if (c->faults & MOTOR_FAULT_STALL)
			motor_ctl_stop(c, now_ms);
	}

	switch (c->state) {
	case MOTOR_STATE_RUN:
		for (uint8_t i = 0; i < MOTOR_SIDES; i++)
			wheel_step(c, i, &k, travel[i]);
		break;
	case MOTOR_STATE_CALIBRATE:
		cal_step(c, now_ms, counts);
		break;
	case MOTOR_STATE_STOPPING:
		if (still || (uint16_t)((uint16_t)now_ms - c->phase_ms) >= MOTOR_BRAKE_MAX_MS)
			motor_ctl_off(c);
		break;
	default:
		motor_ctl_off(c);
		break;
	}
	for (uint8_t i = 0; i < MOTOR_SIDES; i++)
		out[i] = c->w[i].out;
}

void motor_ctl_status(const motor_ctl_t *c, motor_status_t *s)
{
	for (uint8_t i = 0; i < MOTOR_SIDES; i++) {
		s->target[i] = c->w[i].target;
		s->speed[i] = c->w[i].speed;
		s->duty[i] = c->w[i].out.mode == MOTOR_DRIVE ? c->w[i].out.duty : 0;
		s->mode[i] = c->w[i].out.mode;
	}
	s->state = c->state;
	s->faults = c->faults;
}
