/*
 * ir.c: the portable core of ir.h (curve, calibration, filter, fold-back, faults).
 *
 * Filter. The part's output is a held voltage, renewed every 38 ± 10 ms, with spikes on it
 * (its LED draws pulses of some 100 mA: the datasheet asks for a 10 µF capacitor at its
 * supply, and the spikes that get through land on single conversions). Each step reads
 * every ranger once, so a window of three samples spans about one output value: its median
 * drops a single spiked conversion and lags the part by one step at most.
 *
 * Curve. The window's median, mapped onto the typical part by the ranger's calibration, is
 * looked up in the breakpoint table of ir_config.h at the middle of its code (the ADC
 * truncates) and interpolated linearly. The division
 * of the interpolation is a bounded subtraction loop: its quotient is at most the segment's
 * span in cm (10), so it costs less than a general 16-bit division on the AVR.
 *
 * Sweep points. The stuck check and the fold-back latch need to know that the beam has
 * moved. The bank keeps one heading (1/256 turn); each time the robot has turned
 * IR_SWEEP_BIN away from it, either way, a sweep point is passed and the heading is taken
 * anew. One byte for every ranger, instead of a heading each.
 */
#include "ir.h"

#include <string.h>

#include "compiler.h"

ir_bank_t ir_rangers;

static const FLASH uint8_t curve_code[] = IR_CURVE_CODES;
static const FLASH uint8_t curve_cm[] = IR_CURVE_CM;
_Static_assert(sizeof curve_code == IR_CURVE_POINTS && sizeof curve_cm == IR_CURVE_POINTS,
               "ir_config.h: IR_CURVE_CODES and IR_CURVE_CM need IR_CURVE_POINTS entries each");

uint8_t ir_median3(uint8_t a, uint8_t b, uint8_t c)
{
	if (a > b) {
		uint8_t t = a;
		a = b;
		b = t;
	}
	/* a <= b: the median is b unless c lies below it */
	if (c < b)
		b = (c > a) ? c : a;
	return b;
}

uint8_t ir_bank_median(const ir_bank_t *b, uint8_t k)
{
	if (k >= IR_COUNT)
		return 0;
	return ir_median3(b->win[k][0], b->win[k][1], b->win[k][2]);
}

uint8_t ir_cm_from_code(uint8_t code)
{
	/* A code c stands for the inputs c..c+1 (the ADC truncates): it is read at its middle,
	 * c + 1/2, so that readings are not biased toward "farther". In half codes everything
	 * stays within 8 x 8 and 16 bits. */
	if (code >= curve_code[0])
		return IR_NEAR_CM;
	if (code < curve_code[IR_CURVE_POINTS - 1])
		return IR_CM_FAR;
	/* curve_code[k] > code >= curve_code[k + 1]: the codes fall along the table */
	uint8_t k = 0;
	while (code < curve_code[k + 1])
		k++;
	uint8_t ck = curve_code[k];
	uint8_t dc = (uint8_t)(ck - curve_code[k + 1]);
	uint8_t dcm = (uint8_t)(curve_cm[k + 1] - curve_cm[k]);
	/* (ck - (code + 1/2)) / dc of the segment's span, rounded: in half codes,
	 * ((2 (ck - code) - 1) dcm + dc) / (2 dc) */
	uint16_t num = (uint16_t)((uint8_t)(2u * (uint8_t)(ck - code) - 1u) * dcm + dc);
	uint16_t dc2 = (uint16_t)(2u * dc);
	uint8_t q = 0;
	while (num >= dc2 && q < dcm) {
		num = (uint16_t)(num - dc2);
		q++;
	}
	return (uint8_t)(curve_cm[k] + q);
}

uint8_t ir_code_calibrated(uint8_t code, uint8_t cal_v80, uint8_t cal_gain)
{
	/* typical 80 cm code + (code - v80) * gain, rounded: an 8 x 8 multiply */
	uint8_t typ80 = curve_code[IR_CURVE_POINTS - 1];
	if (code >= cal_v80) {
		uint16_t up = (uint16_t)((uint16_t)(uint8_t)(code - cal_v80) * cal_gain + 64u) >> 7;
		return (uint8_t)(up + typ80 > 255u ? 255u : up + typ80);
	}
	uint16_t down = (uint16_t)((uint16_t)(uint8_t)(cal_v80 - code) * cal_gain + 64u) >> 7;
	return (uint8_t)(down >= typ80 ? 0u : (unsigned)(typ80 - down));
}

void ir_bank_init(ir_bank_t *b)
{
	memset(b, 0, sizeof *b);
	for (uint8_t k = 0; k < IR_COUNT; k++) {
		b->s[k].cal_v80 = IR_CAL_V80_DEFAULT;
		b->s[k].cal_gain = IR_CAL_GAIN_DEFAULT;
	}
}

uint8_t ir_bank_calibrate(ir_bank_t *b, uint8_t k, uint8_t cal_v80, uint8_t cal_gain)
{
	if (k >= IR_COUNT || cal_v80 < IR_CAL_V80_MIN || cal_v80 > IR_CAL_V80_MAX ||
	    cal_gain < IR_CAL_GAIN_MIN || cal_gain > IR_CAL_GAIN_MAX)
		return 0;
	b->s[k].cal_v80 = cal_v80;
	b->s[k].cal_gain = cal_gain;
	return 1;
}

uint8_t ir_bank_calibrate_at(ir_bank_t *b, uint8_t k, uint8_t cm)
{
	if (k >= IR_COUNT || b->s[k].state != IR_STATE_OK)
		return 0;
	uint8_t m = ir_bank_median(b, k);
	ir_sensor_t *s = &b->s[k];
	if (cm == IR_MAX_CM)
		return ir_bank_calibrate(b, k, m, s->cal_gain);
	for (uint8_t j = 0; j + 1 < IR_CURVE_POINTS; j++) {
		if (curve_cm[j] != cm)
			continue;
		if (m <= s->cal_v80)
			return 0;
		uint16_t swing = (uint16_t)(curve_code[j] - curve_code[IR_CURVE_POINTS - 1]);
		uint16_t part = (uint16_t)(m - s->cal_v80);
		uint32_t gain = ((uint32_t)swing * 128u + part / 2u) / part;
		return gain <= 255u && ir_bank_calibrate(b, k, s->cal_v80, (uint8_t)gain);
	}
	return 0;
}

uint8_t ir_bank_latched(const ir_bank_t *b)
{
	uint8_t m = 0;
	for (uint8_t k = 0; k < IR_COUNT; k++)
		if (b->s[k].fold)
			m |= (uint8_t)(1u << k);
	return m;
}

uint8_t ir_bank_fault_mask(const ir_bank_t *b)
{
	uint8_t m = 0;
	if (b->verdict != IR_BANK_PRESENT)
		return 0;
	for (uint8_t k = 0; k < IR_COUNT; k++)
		if (b->s[k].state == IR_STATE_UNPLUGGED || b->s[k].state == IR_STATE_STUCK)
			m |= (uint8_t)(1u << k);
	return m;
}

/* A heading in 1/256 turns (466 / 65536 = 256 / 36000 within 0.01 %; the shift by 16 is
 * a choice of bytes on the AVR, not a loop). */
static uint8_t turn256(int16_t cdeg)
{
	return (uint8_t)(((int32_t)cdeg * 466 + 32768) >> 16);
}

/* One ranger's step: median m of its window; sweep: a sweep point is passed now; hint: a
 * sonar says its direction is nearer than IR_FOLD_SONAR_CM; clear: the sonar says it is
 * free to IR_FOLD_CLEAR_CM. */
static void update_one(ir_sensor_t *s, uint8_t m, uint8_t sweep, uint8_t hint, uint8_t clear)
{
	if (m < IR_FLOOR_CODE) {
		s->state = IR_STATE_UNPLUGGED;
		s->fold = 0;
		s->still = 0;
		s->ref = m;
		s->cm = IR_CM_UNUSABLE;
		return;
	}
	uint8_t raw = ir_cm_from_code(ir_code_calibrated(m, s->cal_v80, s->cal_gain));
	uint8_t diff = (uint8_t)(m > s->ref ? m - s->ref : s->ref - m);
	uint8_t moved = diff > IR_STILL_CODES;
	if (sweep) {
		/* Unchanged since the last sweep point: one more toward "stuck" (but a reading of
		 * open space proves nothing). */
		if (!moved && raw != IR_CM_FAR) {
			if (s->still < 7)
				s->still++;
		} else {
			s->still = 0;
		}
		s->ref = m;
		if (s->fold)
			s->fold++;
	} else if (moved) {
		s->still = 0; /* it changed: not stuck (a stuck one recovers) */
	}
	if (s->fold > IR_FOLD_SWEEPS || (raw == IR_CM_FAR && clear))
		s->fold = 0; /* turned far enough, or it has left the beam */
	if (raw == IR_NEAR_CM || hint)
		s->fold = 1; /* near now: (re)start the latch */
	if (s->still >= IR_STUCK_SWEEPS) {
		s->state = IR_STATE_STUCK;
		s->cm = IR_CM_UNUSABLE;
		return;
	}
	s->state = IR_STATE_OK;
	s->cm = s->fold ? IR_NEAR_CM : raw;
}

void ir_bank_update(ir_bank_t *b, int16_t heading_cdeg, uint8_t hints)
{
	if (!(b->fill & IR_FILL_FULL) || b->verdict == IR_BANK_ABSENT)
		return;
	uint8_t h = turn256(heading_cdeg);
	if (b->verdict == IR_BANK_WAIT) {
		uint8_t fitted = 0;
		for (uint8_t k = 0; k < IR_COUNT; k++) {
			uint8_t m = ir_bank_median(b, k);
			b->s[k].ref = m;
			if (m >= IR_FLOOR_CODE)
				fitted = 1;
		}
		if (!fitted) {
			b->verdict = IR_BANK_ABSENT; /* no rangers: a sonar-only robot, no faults */
			return;
		}
		b->verdict = IR_BANK_PRESENT;
		b->sweep_ref = h;
	}
	int8_t turned = (int8_t)(uint8_t)(h - b->sweep_ref);
	uint8_t sweep = turned >= IR_SWEEP_BIN || turned <= -IR_SWEEP_BIN;
	if (sweep)
		b->sweep_ref = h;
	for (uint8_t k = 0; k < IR_COUNT; k++)
		update_one(&b->s[k], ir_bank_median(b, k), sweep, (uint8_t)((hints >> k) & 1u),
		           (uint8_t)((hints >> (k + 4)) & 1u));
}
