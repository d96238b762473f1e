/*
 * sonar.c: the portable core of sonar.h (conversion, filter, faults, schedule checks).
 *
 * Conversion. The echo is high for SONAR_US_PER_CM_X100 / 100 us per cm at SONAR_TEMP_REF_DC
 * (the datasheet's 58 us/cm at 20 °C). The speed of sound in air grows as sqrt(T) in kelvin,
 * so at temperature T one tick of echo is worth
 *
 *     cm/tick(T) = s(T) / ticks_per_cm_ref,   s(T) = sqrt(T_K / T_ref_K)
 *
 * computed once per temperature: s in Q15 by an integer square root of the exact ratio of
 * the two temperatures (in 0.05 K, so 273.15 K is exact), then cm/tick in Q22 (cm_q22).
 * A reading is then one 32-bit multiply and a shift: cm = (ticks * cm_q22 + 2^21) >> 22.
 * Magnitudes: ticks <= 65535 and cm_q22 <= 40000 (85 °C), so the product stays below 2^32;
 * cm_q22 is exact to 0.5 / 36158 (1.4e-5), under 0.01 cm at 400 cm. (The linear rule often
 * quoted, 331.3 + 0.606 T m/s, agrees with sqrt(T) within 0.2 % over 0..40 °C.)
 *
 * Echo windows. A sensor listens for max_cm + 0.5 cm after the rise (so that an echo of
 * exactly max_cm is not cut at the timeout). sonar_config.h checks, at the reference
 * temperature, that the slot holds trigger + rise timeout + that window + guard. In colder
 * air the window grows (3.6 % at 0 °C); the driver then ends it at the slot's guard
 * instead, which only matters for a sensor that rises late, and the "nothing within range"
 * reading says how far it did listen (NO_ECHO: the window's range rounded down).
 *
 * Faults. DEAD (no rise) and STUCK (high when due) set the state at once: a sensor that does
 * not answer must never read as open space. The median window is emptied, so the first
 * reading published after a fault is a median of filter_len readings taken after it.
 *
 * Filter. A lost echo is not a range: the same silence comes from open space, from a smooth
 * wall met at a grazing angle, from a target closer than the module can range and from a
 * ping that simply got lost. So the window keeps each result with its kind, and the
 * published range is the median of the echoes in it; only a window without any echo reads
 * "no echo" (no_echo bit set, cm = how far it listened). Two lost echoes thus never hide a
 * wall that the third reading saw, and a change still needs two readings of three to show
 * (a single ghost or spike among echoes is outvoted as before). An echo shorter than the
 * module's minimum range is something at the sensor: it reads as SONAR_MIN_CM (counted in
 * too_close), never as nothing.
 */
#include "sonar.h"

#include <stddef.h>
#include <string.h>

#include "fixmath.h"
#include "compiler.h"

#define Q15_ONE      32768UL
#define CM_SHIFT     22
/* A window entry of a result without an echo: the flag and how far it listened (cm). */
#define WIN_NO_ECHO  0x8000u
/* Temperatures in 0.05 K: T2 = 2 * dC + 5463 (2 x 273.15 K in tenths). */
#define T2_OF_DC(dc) ((uint32_t)(2L * (dc) + 5463L))

/* In flash on the AVR: read once, by sonar_params_default(). */
static const FLASH uint8_t default_order[] = SONAR_ORDER;

void sonar_params_default(sonar_params_t *p)
{
	memset(p, 0, sizeof *p);
	/* Constants: the loops unroll into plain stores, and the lists take no RAM. */
	static const uint16_t max_cm[ROBOT_SONAR_COUNT] = { SONAR_MAX_CM_EACH };
	static const uint16_t slot_us[ROBOT_SONAR_COUNT] = { SONAR_SLOT_US_EACH };
	for (uint8_t i = 0; i < ROBOT_SONAR_COUNT; i++)
		p->max_cm[i] = max_cm[i];
	for (uint8_t i = 0; i < ROBOT_SONAR_COUNT; i++)
		p->slot_us[i] = slot_us[i];
	/* An over-long SONAR_ORDER leaves order_len 0, which sonar_bank_init() refuses. */
	if (sizeof default_order <= SONAR_ORDER_MAX) {
		for (uint8_t k = 0; k < sizeof default_order; k++)
			p->order[k] = default_order[k];
		p->order_len = (uint8_t)sizeof default_order;
	}
	p->trig_us = SONAR_TRIG_US;
	p->rise_timeout_us = SONAR_RISE_TIMEOUT_US;
	p->filter_len = SONAR_FILTER_LEN;
	p->temperature_dC = SONAR_TEMP_DEFAULT_DC;
}

/* sqrt(x) rounded to the nearest integer (fixmath's floor root, then the rounding). */
static uint16_t isqrt32_round(uint32_t x)
{
	uint16_t root = fx_isqrt32(x);
	/* x - root^2 > root: sqrt(x) > root + 0.5 - eps, so round up. */
	if (x - (uint32_t)root * root > root)
		root++;
	return root;
}

/* s(T) = sqrt(T / T_ref) in Q15, for T within SONAR_TEMP_MIN_DC..MAX_DC. */
static uint16_t speed_ratio_q15(int16_t dc)
{
	uint32_t t2 = T2_OF_DC(dc), ref2 = T2_OF_DC(SONAR_TEMP_REF_DC);
	/* t2 <= 7163: t2 << 18 < 2^31; the ratio in Q18 (<= 1.23 x 2^18) << 12 stays < 2^31. */
	uint32_t ratio_q18 = ((t2 << 18) + ref2 / 2) / ref2;
	return isqrt32_round(ratio_q18 << 12);
}

sonar_err_t sonar_bank_timing(const sonar_bank_t *b, int16_t dc, uint32_t *cm_q22,
                              uint16_t echo_ticks[ROBOT_SONAR_COUNT])
{
	if (dc < SONAR_TEMP_MIN_DC || dc > SONAR_TEMP_MAX_DC)
		return SONAR_ERR_TEMPERATURE;
	uint32_t s = speed_ratio_q15(dc);
	/* cm/tick in Q22 = s / 2^15 * 2^22 / (US_PER_CM_X100 * TICKS_PER_US / 100). */
	const uint32_t den = (uint32_t)SONAR_US_PER_CM_X100 * SONAR_TICKS_PER_US;
	*cm_q22 = (s * ((1UL << (CM_SHIFT - 15)) * 100UL) + den / 2) / den;
	for (uint8_t i = 0; i < ROBOT_SONAR_COUNT; i++) {
		/* Window at T_ref (max_cm + 0.5 cm), then stretched by 1 / s(T), rounded up. */
		uint32_t ref = SONAR_ECHO_US(2UL * b->p.max_cm[i] + 1UL) * SONAR_TICKS_PER_US;
		uint32_t t = (ref * Q15_ONE + s - 1) / s;
		echo_ticks[i] = (uint16_t)(t > 0xFFFFu ? 0xFFFFu : t);
	}
	return SONAR_OK;
}

sonar_err_t sonar_bank_set_temperature(sonar_bank_t *b, int16_t dc)
{
	sonar_err_t err = sonar_bank_timing(b, dc, &b->cm_q22, b->echo_ticks);
	if (err == SONAR_OK)
		b->p.temperature_dC = dc;
	return err;
}

static sonar_err_t check_params(const sonar_params_t *p)
{
	if ((p->filter_len != 1 && p->filter_len != 3 && p->filter_len != 5) ||
	    p->filter_len > SONAR_FILTER_LEN)
		return SONAR_ERR_FILTER;
	if (p->trig_us < 10 || p->trig_us > 100 || p->rise_timeout_us < SONAR_RISE_TIMEOUT_US_MIN ||
	    p->rise_timeout_us > SONAR_RISE_TIMEOUT_US_MAX)
		return SONAR_ERR_TIMING;
	for (uint8_t i = 0; i < ROBOT_SONAR_COUNT; i++)
		if (p->max_cm[i] <= SONAR_MIN_CM || p->max_cm[i] > SONAR_MAX_CM_LIMIT)
			return SONAR_ERR_RANGE;
	for (uint8_t i = 0; i < ROBOT_SONAR_COUNT; i++)
		if (p->slot_us[i] < SONAR_SLOT_US_MIN || p->slot_us[i] > SONAR_SLOT_US_LIMIT ||
		    SONAR_SLOT_NEED_US(p->max_cm[i], p->trig_us, p->rise_timeout_us) > p->slot_us[i])
			return SONAR_ERR_SLOT;
	if (p->order_len == 0 || p->order_len > SONAR_ORDER_MAX)
		return SONAR_ERR_ORDER;
	uint8_t seen = 0;
	for (uint8_t k = 0; k < p->order_len; k++) {
		if (p->order[k] >= ROBOT_SONAR_COUNT)
			return SONAR_ERR_ORDER;
		seen |= (uint8_t)(1u << p->order[k]);
	}
	if (seen != (uint8_t)((1u << ROBOT_SONAR_COUNT) - 1))
		return SONAR_ERR_ORDER;
	/* From each trigger to the same sensor's next one (cyclically): the slots between. */
	for (uint8_t k = 0; k < p->order_len; k++) {
		uint32_t us = 0;
		uint8_t m = k;
		do {
			us += p->slot_us[p->order[m]];
			m = (uint8_t)((m + 1) % p->order_len);
		} while (p->order[m] != p->order[k]);
		if (us < SONAR_REVISIT_MIN_US)
			return SONAR_ERR_REVISIT;
	}
	if (p->temperature_dC < SONAR_TEMP_MIN_DC || p->temperature_dC > SONAR_TEMP_MAX_DC)
		return SONAR_ERR_TEMPERATURE;
	return SONAR_OK;
}

sonar_err_t sonar_bank_init(sonar_bank_t *b, const sonar_params_t *p)
{
	sonar_err_t err = check_params(p);
	if (err != SONAR_OK)
		return err;
	memset(b, 0, sizeof *b);
	b->p = *p;
	return sonar_bank_set_temperature(b, p->temperature_dC);
}

uint16_t sonar_cm_from_ticks(const sonar_bank_t *b, uint16_t ticks)
{
	return (uint16_t)(((uint32_t)ticks * b->cm_q22 + (1UL << (CM_SHIFT - 1))) >> CM_SHIFT);
}

uint16_t sonar_median(const uint16_t *v, uint8_t n)
{
	uint16_t s[SONAR_FILTER_MAX];
	if (n == 0)
		return 0;
	if (n > SONAR_FILTER_MAX)
		n = SONAR_FILTER_MAX;
	/* Insertion sort of at most 5 values: at most 10 compares. */
	for (uint8_t i = 0; i < n; i++) {
		uint16_t x = v[i];
		uint8_t j = i;
		while (j > 0 && s[j - 1] > x) {
			s[j] = s[j - 1];
			j--;
		}
		s[j] = x;
	}
	return s[(n - 1) / 2];
}

/* The published value of a window of n entries (see the top: the median of the echoes,
 * else no echo with the median of how far each listened). 1 when it is an echo. */
static uint8_t window_reading(const uint16_t *win, uint8_t n, uint16_t *cm)
{
	uint16_t echo[SONAR_FILTER_MAX], quiet[SONAR_FILTER_MAX];
	uint8_t ne = 0, nq = 0;
	for (uint8_t k = 0; k < n; k++) {
		if (win[k] & WIN_NO_ECHO)
			quiet[nq++] = (uint16_t)(win[k] & (uint16_t)~WIN_NO_ECHO);
		else
			echo[ne++] = win[k];
	}
	if (ne) {
		*cm = sonar_median(echo, ne);
		return 1;
	}
	*cm = sonar_median(quiet, nq);
	return 0;
}

uint8_t sonar_bank_feed(sonar_bank_t *b, const sonar_raw_t *r)
{
	uint8_t i = r->sensor;
	if (i >= ROBOT_SONAR_COUNT)
		return 0;
	uint8_t bit = (uint8_t)(1u << i);
	sonar_reading_t *rd = &b->r[i];
	uint16_t max = b->p.max_cm[i], cm;

	rd->last = r->kind;
	if (r->pos == b->p.order_len - 1)
		b->scans++;

	switch (r->kind) {
	case SONAR_RAW_ECHO:
		cm = sonar_cm_from_ticks(b, r->ticks);
		b->raw_cm[i] = cm;
		if (cm < SONAR_MIN_CM) {
			/* Closer than the module can range: something at the sensor. */
			b->too_close = fx_sat_inc_u16(b->too_close);
			cm = SONAR_MIN_CM;
		}
		if (cm > max)
			cm = max; /* an echo that ended right at the timeout */
		break;
	case SONAR_RAW_NO_ECHO:
		/* Nothing heard out to where the window ended (max_cm + 0.5 cm, or less if cut). */
		cm = (uint16_t)(((uint32_t)r->ticks * b->cm_q22) >> CM_SHIFT);
		if (cm > max)
			cm = max;
		b->raw_cm[i] = cm;
		cm |= WIN_NO_ECHO;
		break;
	case SONAR_RAW_STUCK:
	case SONAR_RAW_DEAD:
	default: /* an unknown kind is treated as the safe one: the sensor did not answer */
		rd->state = (r->kind == SONAR_RAW_STUCK) ? SONAR_STATE_STUCK : SONAR_STATE_DEAD;
		b->win_n[i] = 0;
		b->win_head[i] = 0;
		b->faults[i] = fx_sat_inc_u16(b->faults[i]);
		return bit;
	}

	uint8_t len = b->p.filter_len;
	b->win[i][b->win_head[i]] = cm;
	if (++b->win_head[i] >= len) /* a compare, not a modulo: no division on the AVR */
		b->win_head[i] = 0;
	if (b->win_n[i] < len)
		b->win_n[i]++;
	if (b->win_n[i] >= len) {
		if (window_reading(b->win[i], len, &rd->cm))
			b->no_echo &= (uint8_t)~bit;
		else
			b->no_echo |= bit;
		rd->t_ms = r->t_ms;
		rd->state = SONAR_STATE_OK;
	}
	return bit;
}

uint32_t sonar_age_ms(const sonar_bank_t *b, uint8_t i, uint32_t now_ms)
{
	if (i >= ROBOT_SONAR_COUNT || b->r[i].cm == 0)
		return UINT32_MAX;
	return now_ms - b->r[i].t_ms;
}

uint16_t sonar_recent_cm(const sonar_bank_t *b, uint8_t i, uint8_t k)
{
	if (i >= ROBOT_SONAR_COUNT || k >= b->win_n[i])
		return 0;
	/* win_head is where the next reading goes: the newest is just before it. */
	uint8_t len = b->p.filter_len, at = b->win_head[i];
	at = (uint8_t)(at > k ? at - 1 - k : at + len - 1 - k);
	return (uint16_t)(b->win[i][at] & (uint16_t)~WIN_NO_ECHO);
}

uint32_t sonar_scan_us(const sonar_bank_t *b)
{
	uint32_t us = 0;
	for (uint8_t k = 0; k < b->p.order_len; k++)
		us += b->p.slot_us[b->p.order[k]];
	return us;
}
