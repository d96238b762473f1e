/*
 * settings.c: the settings table, the rules between settings and the EEPROM record of
 * settings.h (portable: the host tests run exactly this code against an array).
 *
 * Each setting has a stored unit (what the firmware computes with: mm, cdeg, Q8, 0.01 mm,
 * duty of 1024, 0.1 degC, degrees) and a link unit (cm, degrees, cm/s, mm, %); the record
 * keeps the stored unit as 16 bits, so a record means the same to every firmware version.
 * The one exception is the feed-forward: it lives as the duty per mm/s the speed loop
 * multiplies by (motor_cal.ff_q11) and is stored and shown as the wheel's speed at full
 * duty.
 */
#include "settings.h"

#include <stddef.h>

#include "compiler.h"
#include "link_config.h"
#include "motor.h"
#include "sonar_config.h"

#if defined(__AVR__)
#include <util/crc16.h>
#endif

settings_t settings;

/* How a setting is stored (first) and shown on the link (second). */
enum {
	K_MM,   /* mm (or mm/s), shown cm (cm/s) with 1 decimal */
	K_CM,   /* cm, shown cm */
	K_Q8,   /* 1/s x 256, shown 1/s with 2 decimals */
	K_CDEG, /* cdeg/s, shown deg/s with 1 decimal */
	K_INT,  /* a whole number, shown as it is (a fraction is refused) */
	K_DC,   /* 0.1 degC, shown degC with 1 decimal */
	K_10UM, /* 0.01 mm, shown mm with 2 decimals */
	K_Q15,  /* x 32768 (signed), shown % with 2 decimals */
	K_DUTY, /* duty of 1024, shown % with 2 decimals */
	K_10MV, /* an ADC code of 10 mV, shown mV */
	K_Q7    /* x 128, shown with 2 decimals */
};

/* Where it lives. */
enum {
	W_NAV,         /* a uint16_t of nav_t.params, at offset `at` */
	W_MOTOR,       /* a uint16_t of motor_cal, at offset `at` */
	W_FF,          /* motor_cal.ff_q11[at], as the full-duty speed in mm/s */
	W_BEARING,     /* nav_t.bearing_deg[at] */
	W_TELEMETRY,   /* settings_t.telemetry_hz */
	W_TEMPERATURE, /* settings_t.temperature_dC */
	W_IR_V80,      /* ir_rangers.s[at].cal_v80 */
	W_IR_GAIN      /* ir_rangers.s[at].cal_gain */
};

typedef struct {
	const FLASH char *name;
	uint8_t kind, where, at;
	int32_t min, max; /* stored units */
} setting_t;

static const FLASH char n_vmax[] = "vmax", n_vmin[] = "vmin", n_radius[] = "radius",
						n_margin[] = "margin", n_slow[] = "slow", n_stop[] = "stop",
						n_reflex[] = "reflex", n_kp[] = "kp", n_wmax[] = "wmax", n_tol[] = "tol",
						n_telemetry[] = "telemetry", n_temp[] = "temp", n_wheel_l[] = "wheel_l",
						n_wheel_r[] = "wheel_r", n_track[] = "track", n_counts[] = "counts",
						n_deadband_l[] = "deadband_l", n_deadband_r[] = "deadband_r",
						n_ff_l[] = "ff_l", n_ff_r[] = "ff_r", n_bearing0[] = "bearing0",
						n_bearing1[] = "bearing1", n_bearing2[] = "bearing2",
						n_bearing3[] = "bearing3", n_bearing4[] = "bearing4",
						n_ir0_v80[] = "ir0_v80", n_ir0_gain[] = "ir0_gain", n_spin[] = "spin",
						n_arc[] = "arc";
#if IR_COUNT > 1
static const FLASH char n_ir1_v80[] = "ir1_v80", n_ir1_gain[] = "ir1_gain";
#endif
#if IR_COUNT > 2
static const FLASH char n_ir2_v80[] = "ir2_v80", n_ir2_gain[] = "ir2_gain";
#endif
#if SETTINGS_TEST_NEWER
static const FLASH char n_stale[] = "stale", n_goal_slow[] = "goalslow";
#endif

/* Braced initialisers: clang-format would lay their braces out as a block. */
/* clang-format off */
#define NAV(name, field, kind, lo, hi) { name, kind, W_NAV, offsetof(nav_params_t, field), lo, hi }
#define MOT(name, field, kind, lo, hi) { name, kind, W_MOTOR, offsetof(motor_cal_t, field), lo, hi }
#define BEARING(name, i) { name, K_INT, W_BEARING, i, -NAV_BEARING_MAX_DEG, NAV_BEARING_MAX_DEG }
#define FF(name, side) { name, K_MM, W_FF, side, MOTOR_CAL_FF_MIN_MM_S, MOTOR_CAL_FF_MAX_MM_S }
#define IR_V80(name, k) { name, K_10MV, W_IR_V80, k, IR_CAL_V80_MIN, IR_CAL_V80_MAX }
#define IR_GAIN(name, k) { name, K_Q7, W_IR_GAIN, k, IR_CAL_GAIN_MIN, IR_CAL_GAIN_MAX }
/* clang-format on */

static const FLASH setting_t table[SETTINGS_COUNT] = {
	[SET_VMAX] = NAV(n_vmax, v_max_mm_s, K_MM, 50, /* 5..50 cm/s */
	                 ROBOT_MAX_WHEEL_SPEED_MM_S < 500 ? ROBOT_MAX_WHEEL_SPEED_MM_S : 500),
	[SET_VMIN] = NAV(n_vmin, v_min_mm_s, K_MM, 0, NAV_V_FAULT_MM_S), /* 0..the fault cap */
	[SET_RADIUS] = NAV(n_radius, search_radius_mm, K_MM, 200, 4100), /* 20..410 cm */
	[SET_MARGIN] = NAV(n_margin, corridor_margin_mm, K_MM, 0, 500),  /* 0..50 cm */
	[SET_SLOW] = NAV(n_slow, slow_mm, K_MM, 200, 3000),              /* 20..300 cm */
	[SET_STOP] = NAV(n_stop, stop_mm, K_MM, 100, 1000),              /* 10..100 cm */
	[SET_REFLEX] = NAV(n_reflex, reflex_cm, K_CM, 0, 50),            /* 0 (off)..50 cm */
	[SET_KP] = NAV(n_kp, kp_q8, K_Q8, 26, 5120),                     /* 0.1..20 /s */
	[SET_WMAX] = NAV(n_wmax, omega_max_cdeg_s, K_CDEG, 1000, 30000), /* 10..300 deg/s */
	[SET_TOL] = NAV(n_tol, goal_tol_mm, K_MM, 10, 2000),             /* 1..200 cm */
	[SET_TELEMETRY] = { n_telemetry, K_INT, W_TELEMETRY, 0, 0, TELEMETRY_MAX_HZ },
	[SET_TEMP] = { n_temp, K_DC, W_TEMPERATURE, 0, SONAR_TEMP_MIN_DC, SONAR_TEMP_MAX_DC },
	[SET_WHEEL_L] = MOT(n_wheel_l, wheel_10um[MOTOR_LEFT], K_10UM, MOTOR_CAL_WHEEL_MIN,
	                    MOTOR_CAL_WHEEL_MAX),
	[SET_WHEEL_R] = MOT(n_wheel_r, wheel_10um[MOTOR_RIGHT], K_10UM, MOTOR_CAL_WHEEL_MIN,
	                    MOTOR_CAL_WHEEL_MAX),
	[SET_TRACK] = MOT(n_track, track_10um, K_10UM, MOTOR_CAL_TRACK_MIN, MOTOR_CAL_TRACK_MAX),
	[SET_COUNTS] = MOT(n_counts, counts_per_rev, K_INT, MOTOR_CAL_COUNTS_MIN, MOTOR_CAL_COUNTS_MAX),
	[SET_DEADBAND_L] = MOT(n_deadband_l, deadband[MOTOR_LEFT], K_DUTY, 0, MOTOR_CAL_DEADBAND_MAX),
	[SET_DEADBAND_R] = MOT(n_deadband_r, deadband[MOTOR_RIGHT], K_DUTY, 0, MOTOR_CAL_DEADBAND_MAX),
	[SET_FF_L] = FF(n_ff_l, MOTOR_LEFT),
	[SET_FF_R] = FF(n_ff_r, MOTOR_RIGHT),
	[SET_BEARING0] = BEARING(n_bearing0, 0),
	[SET_BEARING0 + 1] = BEARING(n_bearing1, 1),
	[SET_BEARING0 + 2] = BEARING(n_bearing2, 2),
	[SET_BEARING0 + 3] = BEARING(n_bearing3, 3),
	[SET_BEARING4] = BEARING(n_bearing4, 4),
	[SET_IR0_V80] = IR_V80(n_ir0_v80, 0),    /* code at 80 cm: 200..700 mV */
	[SET_IR0_GAIN] = IR_GAIN(n_ir0_gain, 0), /* against the typical: 0.75..1.50 */
#if IR_COUNT > 1
	[SET_IR0_V80 + 2] = IR_V80(n_ir1_v80, 1),
	[SET_IR0_GAIN + 2] = IR_GAIN(n_ir1_gain, 1),
#endif
#if IR_COUNT > 2
	[SET_IR0_V80 + 4] = IR_V80(n_ir2_v80, 2),
	[SET_IR0_GAIN + 4] = IR_GAIN(n_ir2_gain, 2),
#endif
	[SET_SPIN] = MOT(n_spin, spin_q15, K_Q15, -MOTOR_CAL_TURN_MAX_Q15, MOTOR_CAL_TURN_MAX_Q15),
	[SET_ARC] = MOT(n_arc, arc_q15, K_Q15, -MOTOR_CAL_TURN_MAX_Q15, MOTOR_CAL_TURN_MAX_Q15),
#if SETTINGS_TEST_NEWER
	[SET_STALE] = NAV(n_stale, stale_ms, K_INT, 100, 10000),          /* ms */
	[SET_GOAL_SLOW] = NAV(n_goal_slow, goal_slow_mm, K_MM, 10, 3000), /* 1..300 cm */
#endif
};
_Static_assert(ROBOT_SONAR_COUNT == 5 && SET_BEARING4 - SET_BEARING0 == ROBOT_SONAR_COUNT - 1,
               "one bearing setting per sonar");
_Static_assert(SETTINGS_COUNT <= SETTINGS_FIELDS_MAX, "the record must fit its bank");

/* ---- Where the values live ------------------------------------------------------------ */

static int32_t live_get(const settings_t *s, const FLASH setting_t *e)
{
	switch (e->where) {
	case W_NAV:
		return *(const uint16_t *)(const void *)((const uint8_t *)&s->nav->params + e->at);
	case W_MOTOR: /* uint16_t, or int16_t for a signed setting */
		if (e->min < 0)
			return *(const int16_t *)(const void *)((const uint8_t *)&motor_cal + e->at);
		return *(const uint16_t *)(const void *)((const uint8_t *)&motor_cal + e->at);
	case W_FF:
		return motor_cal_full_mm_s(motor_cal.ff_q11[e->at]);
	case W_BEARING:
		return s->nav->bearing_deg[e->at];
	case W_TELEMETRY:
		return s->telemetry_hz;
	case W_IR_V80:
		return ir_rangers.s[e->at].cal_v80;
	case W_IR_GAIN:
		return ir_rangers.s[e->at].cal_gain;
	default:
		return s->temperature_dC;
	}
}

/* Stores v (within the setting's range) where it lives; the derived values follow in
 * apply_derived(). */
static void live_put(settings_t *s, const FLASH setting_t *e, int32_t v)
{
	switch (e->where) {
	case W_NAV:
		*(uint16_t *)(void *)((uint8_t *)&s->nav->params + e->at) = (uint16_t)v;
		break;
	case W_MOTOR:
		*(uint16_t *)(void *)((uint8_t *)&motor_cal + e->at) = (uint16_t)v;
		break;
	case W_FF:
		motor_cal.ff_q11[e->at] = motor_cal_ff_q11((uint16_t)v);
		break;
	case W_BEARING:
		s->nav->bearing_deg[e->at] = (int8_t)v;
		break;
	case W_TELEMETRY:
		s->telemetry_hz = (uint8_t)v;
		break;
	case W_IR_V80:
		ir_rangers.s[e->at].cal_v80 = (uint8_t)v;
		break;
	case W_IR_GAIN:
		ir_rangers.s[e->at].cal_gain = (uint8_t)v;
		break;
	default:
		s->temperature_dC = (int16_t)v;
		break;
	}
}

/* The values the modules derive from the settings: the sensors' axes, the motors'
 * fixed-point geometry. */
static void apply_derived(settings_t *s)
{
	nav_set_bearings(s->nav, s->nav->bearing_deg);
	motor_cal_update(&motor_cal);
}

/* Setting j's value, with setting id (-1: none) taken as v. */
static int32_t value_with(const settings_t *s, uint8_t j, int8_t id, int32_t v)
{
	return (int8_t)j == id ? v : live_get(s, &table[j]);
}

/* The rules between settings, with setting id taken as v (id -1: as they are). */
static settings_err_t rules(const settings_t *s, int8_t id, int32_t v)
{
	if (value_with(s, SET_VMIN, id, v) > value_with(s, SET_VMAX, id, v))
		return SETTINGS_ERR_VMIN_VMAX;
	if (value_with(s, SET_STOP, id, v) >= value_with(s, SET_SLOW, id, v))
		return SETTINGS_ERR_STOP_SLOW;
	for (uint8_t i = 1; i < ROBOT_SONAR_COUNT; i++)
		if (value_with(s, SET_BEARING0 + i, id, v) <= value_with(s, SET_BEARING0 + i - 1, id, v))
			return SETTINGS_ERR_BEARINGS;
	uint16_t counts = (uint16_t)value_with(s, SET_COUNTS, id, v);
	for (uint8_t i = 0; i < MOTOR_SIDES; i++)
		if (motor_cal_um_per_count_q8((uint16_t)value_with(s, SET_WHEEL_L + i, id, v), counts) >
		    MOTOR_CAL_UM_PER_COUNT_Q8_MAX)
			return SETTINGS_ERR_ENCODER;
	return SETTINGS_OK;
}

/* ---- Defaults, names, values ------------------------------------------------------------ */

static uint8_t defaults_apply(settings_t *s)
{
	nav_params_default(&s->nav->params);
	nav_default_bearings(s->nav->bearing_deg);
	motor_cal_default(&motor_cal);
	s->telemetry_hz = TELEMETRY_DEFAULT_HZ;
	s->temperature_dC = SONAR_TEMP_DEFAULT_DC;
	for (uint8_t k = 0; k < IR_COUNT; k++)
		ir_bank_calibrate(&ir_rangers, k, IR_CAL_V80_DEFAULT, IR_CAL_GAIN_DEFAULT);
	apply_derived(s);
	return SETTINGS_EFFECT_TELEMETRY | SETTINGS_EFFECT_TEMPERATURE;
}

uint8_t settings_init(settings_t *s, nav_t *nav)
{
	s->nav = nav;
	s->flags = 0;
	s->save_pos = 0;
	s->save_crc = 0;
	return defaults_apply(s);
}

uint8_t settings_busy(const settings_t *s)
{
	return s->save_pos != 0 || (s->flags & SETTINGS_F_CALIBRATING);
}

settings_err_t settings_defaults(settings_t *s, uint8_t *effects)
{
	*effects = 0;
	if (settings_busy(s))
		return SETTINGS_ERR_BUSY;
	*effects = defaults_apply(s);
	s->flags |= SETTINGS_F_DROP_TAIL;
	return SETTINGS_OK;
}

const FLASH char *settings_name(uint8_t id)
{
	return table[id].name;
}

void settings_put_name(link_text_t *t, uint8_t id)
{
	link_text_str(t, table[id].name);
}

/* m / d rounded half away from zero (d > 0). */
static int32_t round_div(int32_t m, int32_t d)
{
	return (m >= 0) ? (m + d / 2) / d : -((-m + d / 2) / d);
}

void settings_put_value(link_text_t *t, const settings_t *s, uint8_t id)
{
	const FLASH setting_t *e = &table[id];
	int32_t v = live_get(s, e);
	switch (e->kind) {
	case K_MM:
	case K_DC:
		link_text_fixed(t, v, 1);
		break;
	case K_Q8:
		link_text_fixed(t, round_div(v * 100, 256), 2);
		break;
	case K_CDEG:
		link_text_fixed(t, round_div(v, 10), 1);
		break;
	case K_10UM:
		link_text_fixed(t, v, 2);
		break;
	case K_Q15:
		link_text_fixed(t, round_div(v * 10000, 32768), 2);
		break;
	case K_DUTY:
		link_text_fixed(t, round_div(v * 10000, 1024), 2);
		break;
	case K_10MV:
		link_text_int(t, v * 10);
		break;
	case K_Q7:
		link_text_fixed(t, round_div(v * 100, 128), 2);
		break;
	default: /* K_CM, K_INT */
		link_text_int(t, v);
		break;
	}
}

/* Thousandths of the link unit (|m| <= 10^7) -> the stored unit. */
static settings_err_t from_milli(uint8_t kind, int32_t m, int32_t *out)
{
	switch (kind) {
	case K_MM:
	case K_DC:
		*out = round_div(m, 100);
		break;
	case K_CM:
		*out = round_div(m, 1000);
		break;
	case K_Q8:
		*out = round_div(m * 32, 125); /* x 256 / 1000 */
		break;
	case K_CDEG:
	case K_10UM:
		*out = round_div(m, 10);
		break;
	case K_DUTY:
		*out = round_div(m * 128, 12500); /* % -> of 1024: x 1024 / 100000 */
		break;
	case K_10MV:
		*out = round_div(m, 10000); /* mV -> codes of 10 mV */
		break;
	case K_Q7:
		*out = round_div(m * 16, 125); /* x 128 / 1000 */
		break;
	case K_Q15: /* % -> x 32768: x 32768 / 100000 = x 1024 / 3125, in 32 bits to 1000 % */
		if (m > 1000000L || m < -1000000L)
			return SETTINGS_ERR_RANGE;
		*out = round_div(m * 1024, 3125);
		break;
	default: /* K_INT */
		if (m % 1000)
			return SETTINGS_ERR_BAD_NUMBER;
		*out = m / 1000;
		break;
	}
	return SETTINGS_OK;
}

settings_err_t settings_set_milli(settings_t *s, uint8_t id, int32_t milli, uint8_t *effects)
{
	*effects = 0;
	if (id >= SETTINGS_COUNT || milli > 10000000L || milli < -10000000L)
		return SETTINGS_ERR_RANGE;
	const FLASH setting_t *e = &table[id];
	int32_t v;
	settings_err_t err = from_milli(e->kind, milli, &v);
	if (err != SETTINGS_OK)
		return err;
	if (v < e->min || v > e->max)
		return SETTINGS_ERR_RANGE;
	if (settings_busy(s))
		return SETTINGS_ERR_BUSY;
	err = rules(s, (int8_t)id, v);
	if (err != SETTINGS_OK)
		return err;
	live_put(s, e, v);
	if (e->where == W_BEARING || e->where == W_MOTOR || e->where == W_FF)
		apply_derived(s);
	else if (e->where == W_TELEMETRY)
		*effects = SETTINGS_EFFECT_TELEMETRY;
	else if (e->where == W_TEMPERATURE)
		*effects = SETTINGS_EFFECT_TEMPERATURE;
	return SETTINGS_OK;
}

/* ---- The record --------------------------------------------------------------------------- */

uint16_t settings_crc_update(uint16_t crc, uint8_t byte)
{
#if defined(__AVR__)
	return _crc_ccitt_update(crc, byte);
#else
	/* avr-libc's documented C equivalent of _crc_ccitt_update. */
	byte ^= (uint8_t)crc;
	byte ^= (uint8_t)(byte << 4);
	return (uint16_t)((((uint16_t)byte << 8) | (crc >> 8)) ^ (uint8_t)(byte >> 4) ^
	                  ((uint16_t)byte << 3));
#endif
}

static uint16_t bank_base(uint8_t bank)
{
	return (uint16_t)(SETTINGS_BANK0 + bank * SETTINGS_BANK_BYTES);
}

static uint16_t read16(settings_read_fn rd, uint16_t addr)
{
	return (uint16_t)(rd(addr) | (uint16_t)rd((uint16_t)(addr + 1)) << 8);
}

/* 1 when the bank holds a complete record of this format, its CRC right; *seq its seq. */
static uint8_t bank_valid(settings_read_fn rd, uint8_t bank, uint16_t *seq)
{
	uint16_t base = bank_base(bank);
	uint8_t n = rd((uint16_t)(base + 2));
	if (rd(base) != SETTINGS_COMMIT || rd((uint16_t)(base + 1)) != SETTINGS_FORMAT || n == 0 ||
	    n > SETTINGS_FIELDS_MAX)
		return 0;
	uint8_t end = (uint8_t)(SETTINGS_HEADER + 2u * n);
	uint16_t crc = 0xFFFF;
	for (uint8_t o = 1; o < end; o++)
		crc = settings_crc_update(crc, rd((uint16_t)(base + o)));
	if (crc != read16(rd, (uint16_t)(base + end)))
		return 0;
	*seq = read16(rd, (uint16_t)(base + 3));
	return 1;
}

int8_t settings_newest(settings_read_fn rd, uint16_t *seq)
{
	uint16_t s0, s1;
	uint8_t v0 = bank_valid(rd, 0, &s0), v1 = bank_valid(rd, 1, &s1);
	/* Sequence numbers wrap: the newer is the one ahead by less than half the circle. */
	if (v1 && (!v0 || (int16_t)(s1 - s0) > 0)) {
		*seq = s1;
		return 1;
	}
	if (v0) {
		*seq = s0;
		return 0;
	}
	return -1;
}

const FLASH char *settings_boot_name(uint8_t boot)
{
	return boot == SETTINGS_BOOT_EEPROM     ? LINK_STR("eeprom")
	       : boot == SETTINGS_BOOT_MIGRATED ? LINK_STR("migrated")
	                                        : LINK_STR("defaults");
}

settings_boot_t settings_load(settings_t *s, settings_read_fn rd, uint8_t *effects)
{
	*effects = defaults_apply(s);
	s->flags &= (uint8_t)~SETTINGS_F_DROP_TAIL;
	uint16_t seq;
	int8_t bank = settings_newest(rd, &seq);
	if (bank < 0)
		return SETTINGS_BOOT_DEFAULTS;
	uint16_t base = bank_base((uint8_t)bank);
	uint8_t n = rd((uint16_t)(base + 2));
	settings_boot_t boot = n == SETTINGS_COUNT ? SETTINGS_BOOT_EEPROM : SETTINGS_BOOT_MIGRATED;
	for (uint8_t i = 0; i < SETTINGS_COUNT && i < n; i++) {
		const FLASH setting_t *e = &table[i];
		uint16_t raw = read16(rd, (uint16_t)(base + SETTINGS_HEADER + 2u * i));
		int32_t v = e->min < 0 ? (int32_t)(int16_t)raw : (int32_t)raw;
		if (v < e->min || v > e->max) {
			boot = SETTINGS_BOOT_MIGRATED; /* this one keeps its default */
			continue;
		}
		live_put(s, e, v);
	}
	if (rules(s, -1, 0) != SETTINGS_OK) {
		defaults_apply(s);
		return SETTINGS_BOOT_DEFAULTS;
	}
	apply_derived(s);
	return boot;
}

settings_err_t settings_save_start(settings_t *s)
{
	if (settings_busy(s))
		return SETTINGS_ERR_BUSY;
	s->save_pos = 1;
	s->save_crc = 0xFFFF;
	return SETTINGS_OK;
}

uint8_t settings_save_next(settings_t *s, settings_read_fn rd, uint16_t *addr, uint8_t *value)
{
	if (s->save_pos == 0)
		return 0;
	if (s->save_pos == 1) {
		/* The first byte: which bank to write, the one without the newest record. */
		uint16_t seq;
		int8_t src = settings_newest(rd, &seq);
		s->flags &= (uint8_t) ~(SETTINGS_F_BANK | SETTINGS_F_SOURCE);
		if (src >= 0)
			s->flags |= (uint8_t)(SETTINGS_F_SOURCE | (src ? 0 : SETTINGS_F_BANK));
	}
	uint8_t o = (uint8_t)(s->save_pos - 1), bank = s->flags & SETTINGS_F_BANK;
	uint8_t has_src = (s->flags & SETTINGS_F_SOURCE) != 0;
	uint16_t base = bank_base(bank), src = bank_base((uint8_t)(bank ^ 1u));
	/* A newer firmware's record in the source bank: its fields beyond ours go along. */
	uint8_t n = SETTINGS_COUNT;
	if (has_src && !(s->flags & SETTINGS_F_DROP_TAIL) && rd((uint16_t)(src + 2)) > n)
		n = rd((uint16_t)(src + 2));
	uint8_t end = (uint8_t)(SETTINGS_HEADER + 2u * n), v;
	*addr = (uint16_t)(base + o);
	if (o == 0) {
		v = 0xFF; /* not valid from now until the commit */
	} else if (o < end) {
		if (o == 1) {
			v = SETTINGS_FORMAT;
		} else if (o == 2) {
			v = n;
		} else if (o < SETTINGS_HEADER) {
			uint16_t seq = has_src ? (uint16_t)(read16(rd, (uint16_t)(src + 3)) + 1u) : 1u;
			v = (uint8_t)(o == 3 ? seq : seq >> 8);
		} else {
			uint8_t f = (uint8_t)((o - SETTINGS_HEADER) / 2u);
			if (f < SETTINGS_COUNT) {
				uint16_t raw = (uint16_t)live_get(s, &table[f]);
				v = (uint8_t)(((o - SETTINGS_HEADER) & 1u) ? raw >> 8 : raw);
			} else {
				v = rd((uint16_t)(src + o));
			}
		}
		s->save_crc = settings_crc_update(s->save_crc, v);
	} else if (o == end) {
		v = (uint8_t)s->save_crc;
	} else if (o == end + 1) {
		v = (uint8_t)(s->save_crc >> 8);
	} else if (o == end + 2) {
		*addr = base;
		v = SETTINGS_COMMIT; /* last: the record counts from here on */
	} else {
		s->save_pos = 0;
		return 0;
	}
	s->save_pos++;
	*value = v;
	return 1;
}
