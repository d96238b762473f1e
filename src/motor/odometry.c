/*
 * odometry.c: the dead reckoning of odometry.h.
 *
 * One sub-step with dl, dr counts (|dl|, |dr| <= ODOMETRY_SUBSTEP_COUNTS), each wheel with
 * its own calibration (motor_cal, motor.h: the wheels' diameters may differ):
 *   2 ds  = dl x um_per_count_l + dr x um_per_count_r     -> ds in um x 512, |.| < 2^25
 *   dh    = dr x bam_per_count_r - dl x bam_per_count_l   -> binary angle, |.| < 2^31
 *   dh   += dh x spin_q15 while the wheels turn opposite ways, dh x arc_q15 while both turn
 *           the same way (a curve; a pivot on one still wheel takes neither)
 *   mid   = h + dh / 2                                     (exact: the constant is even)
 *   x    += ds cos(mid), y += ds sin(mid)                  (Q15, fx_mul_q15)
 *   h    += dh                                             (modulo 2^32: the heading wraps)
 * and the um x 512 results are added to (x_um, x_frac) exactly, so that no rounding
 * accumulates however many steps are taken.
 *
 * Cost on the AVR: a few 32-bit multiplies and a sine and cosine from fixmath's tables per
 * sub-step; divisions only when an update is split (more counts than one sub-step takes).
 */
#include "odometry.h"

#include "fixmath.h"
#include "motor.h"
#include "motor_geometry.h"

#define FRAC_BITS 9 /* x_frac, y_frac: um x 512 */
#define FRAC_MASK ((1u << FRAC_BITS) - 1u)

/* The largest heading change of one count the calibration allows: the most travel per
 * count over the narrowest track, um_q8 x 2^23 / (pi x track_um) (bam = D 2^31 / (counts
 * track), um_q8 = D pi 256 / counts). Each sub-step's dh must stay below 2^31. */
#define BAM_PER_COUNT_MAX                                                \
	((int64_t)MOTOR_CAL_UM_PER_COUNT_Q8_MAX * 8388608LL * MOTOR_PI_DEN / \
	 ((int64_t)MOTOR_PI_NUM * MOTOR_CAL_TRACK_MIN * 10))
_Static_assert(ODOMETRY_BAM_PER_COUNT % 2 == 0,
               "ODOMETRY_BAM_PER_COUNT must be even (its half is used for the midpoint)");
_Static_assert(BAM_PER_COUNT_MAX * 2 * ODOMETRY_SUBSTEP_COUNTS * (32768 + MOTOR_CAL_TURN_MAX_Q15) /
                               32768 <
                       (1LL << 31),
               "one sub-step's heading change (a spin's correction included) can overflow: lower "
               "ODOMETRY_SUBSTEP_COUNTS");

void odometry_init(odometry_t *o)
{
	o->x_um = 0;
	o->y_um = 0;
	o->x_frac = 0;
	o->y_frac = 0;
	o->heading = 0;
}

/* cdeg (any int32) -> binary angle: cdeg x 2^32 / 36000, as 2^32 / 36000 = 119304.6471 =
 * 119304 + 42409 / 65536 (error 1e-6 per cdeg: < 0.0001 cdeg over the circle). */
static uint32_t cdeg_to_bam(int32_t cdeg)
{
	int32_t w = fx_wrap_cdeg(cdeg);                 /* (-18000, 18000] */
	uint32_t u = (uint32_t)(w < 0 ? w + 36000 : w); /* 0..35999 */
	return u * 119304u + ((u * 42409u + 32768u) >> 16);
}

/* Binary angle -> cdeg 0..35999 (rounded; 36000 folds to 0). */
static int32_t bam_to_cdeg(uint32_t bam)
{
	uint32_t c =
			((bam >> 16) * 36000u + ((((bam & 0xFFFFu) * 36000u) + 0x8000u) >> 16) + 0x8000u) >> 16;
	return c >= 36000u ? 0 : (int32_t)c;
}

int8_t odometry_set(odometry_t *o, int32_t x_mm, int32_t y_mm, int32_t heading_cdeg)
{
	if (x_mm > ODOMETRY_XY_LIMIT_MM || x_mm < -ODOMETRY_XY_LIMIT_MM ||
	    y_mm > ODOMETRY_XY_LIMIT_MM || y_mm < -ODOMETRY_XY_LIMIT_MM)
		return -1;
	o->x_um = x_mm * 1000;
	o->y_um = y_mm * 1000;
	o->x_frac = 0;
	o->y_frac = 0;
	o->heading = cdeg_to_bam(heading_cdeg);
	return 0;
}

/* Adds v (um x 512) to the pair (whole um, fraction). */
static void add_q9(int32_t *whole, uint16_t *frac, int32_t v)
{
	int32_t sum = (int32_t)*frac + v;
	*whole += sum >> FRAC_BITS; /* arithmetic shift: floor */
	*frac = (uint16_t)((uint32_t)sum & FRAC_MASK);
}

static void substep(odometry_t *o, int16_t dl, int16_t dr)
{
	const motor_cal_t *c = &motor_cal;
	int32_t ds = dl * c->um_per_count_q8[MOTOR_LEFT] +
	             dr * c->um_per_count_q8[MOTOR_RIGHT]; /* um x 512 */
	/* |dl|, |dr| <= ODOMETRY_SUBSTEP_COUNTS: |dh| < 2^31 (asserted above); even (both
	 * factors are), so its half is exact. */
	int32_t dh = dr * c->bam_per_count[MOTOR_RIGHT] - dl * c->bam_per_count[MOTOR_LEFT];
	/* The turn's own slip: a spin's (wheels opposite), a curve's (both one way); kept even. */
	int16_t turn_q15 = 0;
	if ((dl < 0 && dr > 0) || (dl > 0 && dr < 0))
		turn_q15 = c->spin_q15;
	else if (dl != 0 && dr != 0)
		turn_q15 = c->arc_q15;
	if (turn_q15)
		dh += fx_mul_q15(dh, turn_q15) & ~(int32_t)1;
	uint32_t half = (uint32_t)(dh >> 1);
	if (ds != 0) {
		int32_t mid = bam_to_cdeg(o->heading + half);
		if (mid > 18000)
			mid -= 36000; /* (-18000, 18000]: fixmath's cheap range */
		add_q9(&o->x_um, &o->x_frac, fx_mul_q15(ds, fx_cos_q15(mid)));
		add_q9(&o->y_um, &o->y_frac, fx_mul_q15(ds, fx_sin_q15(mid)));
	}
	o->heading += (uint32_t)dh; /* modulo 2^32: the wrap of the heading */
}

void odometry_update(odometry_t *o, int16_t dl, int16_t dr)
{
	int32_t al = dl < 0 ? -(int32_t)dl : dl, ar = dr < 0 ? -(int32_t)dr : dr;
	int32_t m = al > ar ? al : ar;
	if (m <= ODOMETRY_SUBSTEP_COUNTS) {
		substep(o, dl, dr);
		return;
	}
	/* Split into n equal sub-steps; the i-th takes the counts between i/n and (i+1)/n of
	 * the way, so that the parts add up exactly to (dl, dr). */
	int32_t n = (m + ODOMETRY_SUBSTEP_COUNTS - 1) / ODOMETRY_SUBSTEP_COUNTS; /* <= 2048 */
	int32_t done_l = 0, done_r = 0;
	for (int32_t i = 1; i <= n; i++) {
		int32_t to_l = (int32_t)dl * i / n, to_r = (int32_t)dr * i / n;
		substep(o, (int16_t)(to_l - done_l), (int16_t)(to_r - done_r));
		done_l = to_l;
		done_r = to_r;
	}
}

int16_t odometry_heading_cdeg(const odometry_t *o)
{
	return fx_wrap_cdeg(bam_to_cdeg(o->heading));
}

/* x / 1000 for 0 <= x < 2^31 + 1000, without a division (a 32-bit division is a ~600-cycle
 * library loop on the AVR): x / 1000 = (x / 8) / 125, and with n = x / 8 = nh 2^16 + nl and
 * 2^16 = 125 x 524 + 36, n / 125 = 524 nh + (36 nh + nl) / 125, the last (< 2^18) by a
 * reciprocal multiply that is low by at most one, then corrected. Checked exhaustively to
 * 3e6 and at 3e6 random points against a division. */
static uint32_t div1000(uint32_t x)
{
	uint32_t n = x >> 3;
	uint16_t nh = (uint16_t)(n >> 16);
	uint32_t r = (uint32_t)nh * 36u + (uint16_t)n;                /* < 2^18 */
	uint16_t q = (uint16_t)((uint16_t)((r * 16777u) >> 16) >> 5); /* (r x 16777) >> 21 */
	if (r - (uint32_t)q * 125u >= 125u)
		q++;
	return (uint32_t)nh * 524u + q;
}

/* um -> mm, rounded to nearest: floor((um + 500) / 1000), also for negatives. */
static int32_t um_to_mm(int32_t um)
{
	int32_t v = um + 500;
	if (v >= 0)
		return (int32_t)div1000((uint32_t)v);
	return -(int32_t)div1000(0u - (uint32_t)v + 999u); /* floor = -ceil(-v / 1000) */
}

void odometry_get(const odometry_t *o, odometry_pose_t *p)
{
	p->x_mm = um_to_mm(o->x_um);
	p->y_mm = um_to_mm(o->y_um);
	p->heading_cdeg = odometry_heading_cdeg(o);
}
