/*
 * Host tests of src/settings/settings.c: the CRC, the record's round trip, a power loss at
 * every byte of a save (old or new settings, never a mix), corrupt and blank records, the
 * sequence numbers' wrap, migrations across record versions (fewer and more fields, a
 * newer firmware's fields kept by an older firmware's save), values outside this
 * firmware's ranges, and the ranges against the navigation's own checks.
 *
 * The EEPROM is an array; settings_save_next() gives the bytes the AVR driver would write.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "motor.h"
#include "settings.h"
#include "testlib.h"

static uint8_t ee[4096];

static uint8_t ee_read(uint16_t addr)
{
	return addr < sizeof ee ? ee[addr] : 0xFF;
}

static nav_t nav;

/* A field-by-field copy with the padding zeroed, for memcmp. */
static void cal_copy(motor_cal_t *dst, const motor_cal_t *src)
{
	motor_cal_t c;
	memset(&c, 0, sizeof c);
	for (int i = 0; i < MOTOR_SIDES; i++) {
		c.wheel_10um[i] = src->wheel_10um[i];
		c.deadband[i] = src->deadband[i];
		c.ff_q11[i] = src->ff_q11[i];
		c.um_per_count_q8[i] = src->um_per_count_q8[i];
		c.bam_per_count[i] = src->bam_per_count[i];
	}
	c.track_10um = src->track_10um;
	c.counts_per_rev = src->counts_per_rev;
	c.mm_s_per_cdeg_s_q20 = src->mm_s_per_cdeg_s_q20;
	memcpy(dst, &c, sizeof c);
}

/* Everything the settings reach, for comparisons. */
typedef struct {
	nav_params_t params;
	int8_t bearing[ROBOT_SONAR_COUNT];
	nav_sensor_t axes[ROBOT_SONAR_COUNT];
	motor_cal_t cal;
	uint8_t telemetry_hz;
	int16_t temperature_dC;
	uint8_t ir_cal[IR_COUNT][2];
} live_t;

static void live(live_t *l)
{
	memset(l, 0, sizeof *l);
	l->params = nav.params;
	memcpy(l->bearing, nav.bearing_deg, sizeof l->bearing);
	memcpy(l->axes, nav.sensor, sizeof l->axes);
	cal_copy(&l->cal, &motor_cal);
	l->telemetry_hz = settings.telemetry_hz;
	l->temperature_dC = settings.temperature_dC;
	for (int k = 0; k < IR_COUNT; k++) {
		l->ir_cal[k][0] = ir_rangers.s[k].cal_v80;
		l->ir_cal[k][1] = ir_rangers.s[k].cal_gain;
	}
}

static int live_is(const live_t *want)
{
	live_t l;
	live(&l);
	return memcmp(&l, want, sizeof l) == 0;
}

static void fresh(void)
{
	memset(ee, 0xFF, sizeof ee);
	nav_init(&nav);
	settings_init(&settings, &nav);
}

/* Sets a setting by name as the link would (value in link units). */
static void set(const char *name, double value)
{
	for (uint8_t i = 0; i < SETTINGS_COUNT; i++) {
		char buf[32];
		link_text_t t;
		link_text_init(&t, buf, sizeof buf);
		settings_put_name(&t, i);
		if (strcmp(buf, name) == 0) {
			uint8_t eff;
			long milli = (long)(value * 1000.0 + (value < 0 ? -0.5 : 0.5));
			settings_err_t e = settings_set_milli(&settings, i, (int32_t)milli, &eff);
			CHECK_MSG(e == SETTINGS_OK, "set %s %g: error %d", name, value, e);
			return;
		}
	}
	CHECK_MSG(0, "no setting %s", name);
}

/* Infrared ranger k's calibration by its settings (mV at 80 cm, gain). */
static void set_ir(int k, double v80_mv, double gain)
{
	char name[16];
	snprintf(name, sizeof name, "ir%d_v80", k);
	set(name, v80_mv);
	snprintf(name, sizeof name, "ir%d_gain", k);
	set(name, gain);
}

/* A save, whole: returns the bytes written. */
static int save_all(void)
{
	CHECK_EQ(settings_save_start(&settings), SETTINGS_OK);
	uint16_t a;
	uint8_t v;
	int n = 0;
	while (settings_save_next(&settings, ee_read, &a, &v)) {
		CHECK(a >= SETTINGS_BANK0 && a < SETTINGS_END);
		ee[a] = v;
		n++;
	}
	CHECK(!settings_busy(&settings));
	return n;
}

static settings_boot_t reboot(void)
{
	nav_init(&nav);
	settings_init(&settings, &nav);
	uint8_t eff;
	return settings_load(&settings, ee_read, &eff);
}

/* Settings A, B and C: three different sets (every field differs between them). */
static void settings_a(void)
{
	set("vmax", 30);
	set("vmin", 5);
	set("radius", 120);
	set("slow", 70);
	set("stop", 20);
	set("kp", 2.5);
	set("telemetry", 2);
	set("temp", 31.5);
	set("wheel_l", 64.2);
	set("wheel_r", 65.9);
	set("track", 148.75);
	set("counts", 720);
	set("deadband_l", 8.5);
	set("ff_l", 47);
	set("ff_r", 52.5);
	set("bearing0", -70);
	set("bearing4", 75);
	set_ir(0, 350, 1.1);
	set_ir(IR_COUNT - 1, 450, 0.9);
}

static void settings_b(void)
{
	set("vmax", 40);
	set("vmin", 9);
	set("radius", 200);
	set("slow", 90);
	set("stop", 30);
	set("kp", 4);
	set("telemetry", 5);
	set("temp", -5);
	set("wheel_l", 66.6);
	set("wheel_r", 63.3);
	set("track", 152.5);
	set("counts", 360);
	set("deadband_l", 12.25);
	set("ff_l", 55);
	set("ff_r", 44.5);
	set("bearing0", -55);
	set("bearing4", 65);
	set("margin", 12);
	set("reflex", 15);
	set("wmax", 150);
	set("tol", 15);
	set("deadband_r", 14);
	set("bearing1", -25);
	set("bearing2", 3);
	set("bearing3", 33);
	for (int k = 0; k < IR_COUNT; k++)
		set_ir(k, 300 + 60 * k, 0.95 + 0.15 * k);
}

static void settings_c(void)
{
	set("vmax", 20);
	set("vmin", 3);
	set("radius", 100);
	set("slow", 50);
	set("stop", 15);
	set("telemetry", 1);
	set("temp", 10);
	set("counts", 500);
	set("ff_l", 60);
}

TEST(test_settings_crc_is_avr_libc_ccitt)
{
	/* CRC-16/MCRF4XX, the parameters of _crc_ccitt_update from 0xFFFF: check value 0x6F91. */
	uint16_t crc = 0xFFFF;
	for (const char *p = "123456789"; *p; p++)
		crc = settings_crc_update(crc, (uint8_t)*p);
	CHECK_EQ(crc, 0x6F91);
}

TEST(test_settings_blank_eeprom_boots_on_defaults)
{
	fresh();
	live_t d;
	live(&d);
	set("vmax", 33);
	CHECK_EQ(reboot(), SETTINGS_BOOT_DEFAULTS);
	CHECK(live_is(&d));
	/* All zeros is no better. */
	memset(ee, 0, sizeof ee);
	CHECK_EQ(reboot(), SETTINGS_BOOT_DEFAULTS);
	CHECK(live_is(&d));
}

TEST(test_settings_save_and_load_round_trip)
{
	fresh();
	settings_a();
	live_t a;
	live(&a);
	int n = save_all();
	printf("  a save writes %d bytes (%d settings)\n", n, SETTINGS_COUNT);
	/* invalidate, format .. last field, CRC, commit */
	CHECK_EQ(n, 1 + (SETTINGS_HEADER - 1 + 2 * SETTINGS_COUNT) + 2 + 1);
	uint16_t seq;
	CHECK_EQ(settings_newest(ee_read, &seq), 0);
	CHECK_EQ(seq, 1);
	CHECK_EQ(reboot(), SETTINGS_BOOT_EEPROM);
	CHECK(live_is(&a));
	/* Saves alternate between the banks, the seq counting up. */
	settings_b();
	save_all();
	CHECK_EQ(settings_newest(ee_read, &seq), 1);
	CHECK_EQ(seq, 2);
	save_all();
	CHECK_EQ(settings_newest(ee_read, &seq), 0);
	CHECK_EQ(seq, 3);
	live_t b;
	live(&b);
	CHECK_EQ(reboot(), SETTINGS_BOOT_EEPROM);
	CHECK(live_is(&b));
	/* Defaults are RAM only: the record stays until a save. */
	uint8_t eff;
	CHECK_EQ(settings_defaults(&settings, &eff), SETTINGS_OK);
	CHECK(!live_is(&b));
	CHECK_EQ(reboot(), SETTINGS_BOOT_EEPROM);
	CHECK(live_is(&b));
}

/* A power loss after `k` bytes of a save of B over a bank that holds C, with A the newest
 * record; `torn`: the k-th byte is garbled (the write was cut), else it was written whole.
 * The settings after a reboot must be A's or B's, whole. */
TEST(test_settings_power_loss_at_every_byte)
{
	fresh();
	settings_c();
	save_all(); /* C in bank 0 */
	reboot();
	settings_a();
	live_t a;
	live(&a);
	save_all(); /* A in bank 1 */
	static uint8_t base[sizeof ee];
	memcpy(base, ee, sizeof ee);
	reboot();
	settings_b();
	live_t b;
	live(&b);
	int total = (int)(SETTINGS_HEADER + 2 * SETTINGS_COUNT + 3), old = 0, new_ = 0;
	for (int torn = 0; torn <= 2; torn++) {
		for (int k = 0; k <= total; k++) {
			memcpy(ee, base, sizeof ee);
			nav_init(&nav);
			settings_init(&settings, &nav);
			uint8_t eff;
			settings_load(&settings, ee_read, &eff);
			settings_b();
			CHECK_EQ(settings_save_start(&settings), SETTINGS_OK);
			uint16_t addr;
			uint8_t v;
			for (int i = 0; i < k && settings_save_next(&settings, ee_read, &addr, &v); i++) {
				ee[addr] = v;
				if (i == k - 1 && torn == 1)
					ee[addr] = (uint8_t)(v ^ 0x5A); /* a garbled cell */
				if (i == k - 1 && torn == 2)
					ee[addr] = (uint8_t)(v & 0x0F); /* half programmed */
			}
			settings_boot_t boot = reboot();
			CHECK_MSG(boot == SETTINGS_BOOT_EEPROM, "torn %d, %d bytes: boot %d", torn, k, boot);
			int is_a = live_is(&a), is_b = live_is(&b);
			CHECK_MSG(is_a || is_b, "torn %d, after %d of %d bytes: a mix", torn, k, total);
			/* Only the commit byte, written last and whole, makes B the settings. */
			CHECK_MSG(is_b == (k == total && torn == 0), "torn %d, %d bytes: %s", torn, k,
			          is_b ? "new too early" : "old");
			old += is_a;
			new_ += is_b;
		}
	}
	printf("  %d cut saves: %d came back with the old settings, %d with the new\n", 3 * (total + 1),
	       old, new_);
	CHECK_EQ(new_, 1);
}

TEST(test_settings_corrupt_record_falls_back)
{
	fresh();
	settings_a();
	live_t a;
	live(&a);
	save_all(); /* bank 0, seq 1 */
	settings_b();
	live_t b;
	live(&b);
	save_all(); /* bank 1, seq 2 */
	/* One bit of B's record flipped anywhere: A, from the other bank. */
	static uint8_t good[sizeof ee];
	memcpy(good, ee, sizeof ee);
	uint16_t b1 = SETTINGS_BANK0 + SETTINGS_BANK_BYTES;
	for (int o = 0; o < (int)(SETTINGS_HEADER + 2 * SETTINGS_COUNT + 2); o++) {
		for (int bit = 0; bit < 8; bit++) {
			memcpy(ee, good, sizeof ee);
			ee[b1 + o] ^= (uint8_t)(1u << bit);
			settings_boot_t boot = reboot();
			/* (A flipped length byte may still name a valid-looking record: never.) */
			CHECK_MSG(boot == SETTINGS_BOOT_EEPROM && live_is(&a), "byte %d bit %d", o, bit);
		}
	}
	/* Both corrupt: defaults. */
	memcpy(ee, good, sizeof ee);
	ee[b1 + 10] ^= 1;
	ee[SETTINGS_BANK0 + 10] ^= 1;
	live_t d;
	nav_init(&nav);
	settings_init(&settings, &nav);
	live(&d);
	CHECK_EQ(reboot(), SETTINGS_BOOT_DEFAULTS);
	CHECK(live_is(&d));
	/* An unknown format: defaults too. */
	memcpy(ee, good, sizeof ee);
	ee[b1 + 1] = SETTINGS_FORMAT + 1;
	ee[SETTINGS_BANK0 + 1] = SETTINGS_FORMAT + 1;
	CHECK_EQ(reboot(), SETTINGS_BOOT_DEFAULTS);
}

/* Writes a record by hand: n fields from vals (2 bytes each), seq, in bank. */
static void write_record(uint8_t bank, uint16_t seq, uint8_t n, const uint16_t *vals)
{
	uint16_t base = (uint16_t)(SETTINGS_BANK0 + bank * SETTINGS_BANK_BYTES);
	ee[base] = SETTINGS_COMMIT;
	ee[base + 1] = SETTINGS_FORMAT;
	ee[base + 2] = n;
	ee[base + 3] = (uint8_t)seq;
	ee[base + 4] = (uint8_t)(seq >> 8);
	for (uint8_t i = 0; i < n; i++) {
		ee[base + 5 + 2 * i] = (uint8_t)vals[i];
		ee[base + 6 + 2 * i] = (uint8_t)(vals[i] >> 8);
	}
	uint16_t crc = 0xFFFF;
	for (int o = 1; o < 5 + 2 * n; o++)
		crc = settings_crc_update(crc, ee[base + o]);
	ee[base + 5 + 2 * n] = (uint8_t)crc;
	ee[base + 6 + 2 * n] = (uint8_t)(crc >> 8);
}

/* The record of the live settings, read back from a save into a scratch EEPROM. */
static void record_fields(uint16_t *vals)
{
	static uint8_t keep[sizeof ee];
	memcpy(keep, ee, sizeof ee);
	memset(ee, 0xFF, sizeof ee);
	save_all();
	for (int i = 0; i < SETTINGS_COUNT; i++)
		vals[i] = (uint16_t)(ee[SETTINGS_BANK0 + 5 + 2 * i] | ee[SETTINGS_BANK0 + 6 + 2 * i] << 8);
	memcpy(ee, keep, sizeof ee);
}

/* A fresh robot with settings A: their record's fields in v, the live values in a. */
static void start_with_a(uint16_t *v, live_t *a)
{
	fresh();
	settings_a();
	record_fields(v);
	live(a);
}

TEST(test_settings_sequence_wraps)
{
	fresh();
	settings_a();
	uint16_t va[SETTINGS_FIELDS_MAX];
	record_fields(va);
	settings_b();
	uint16_t vb[SETTINGS_FIELDS_MAX];
	record_fields(vb);
	live_t b;
	live(&b);
	write_record(0, 0xFFFF, SETTINGS_COUNT, va);
	write_record(1, 0x0000, SETTINGS_COUNT, vb); /* one after 0xFFFF */
	uint16_t seq;
	CHECK_EQ(settings_newest(ee_read, &seq), 1);
	CHECK_EQ(reboot(), SETTINGS_BOOT_EEPROM);
	CHECK(live_is(&b));
	save_all(); /* next: bank 0, seq 1 */
	CHECK_EQ(settings_newest(ee_read, &seq), 0);
	CHECK_EQ(seq, 1);
}

TEST(test_settings_migrate_from_an_older_record)
{
	/* An older firmware's record: the first 12 settings only. They are kept; the rest (the
	 * calibration, the bearings) get their defaults. */
	fresh();
	settings_b();
	uint16_t vb[SETTINGS_FIELDS_MAX];
	record_fields(vb);
	live_t b;
	live(&b);
	write_record(0, 7, 12, vb);
	CHECK_EQ(reboot(), SETTINGS_BOOT_MIGRATED);
	CHECK_EQ(nav.params.v_max_mm_s, b.params.v_max_mm_s);
	CHECK_EQ(settings.temperature_dC, b.temperature_dC); /* field 11: the last kept */
	motor_cal_t d, c;
	motor_cal_default(&d);
	cal_copy(&d, &d);
	cal_copy(&c, &motor_cal);
	CHECK(memcmp(&c, &d, sizeof d) == 0);
	CHECK_EQ(nav.bearing_deg[0], -60);
	/* Saved again, it is this firmware's record. */
	save_all();
	CHECK_EQ(reboot(), SETTINGS_BOOT_EEPROM);
	CHECK_EQ(settings.temperature_dC, b.temperature_dC);
}

TEST(test_settings_newer_record_keeps_what_it_knows_and_the_rest)
{
	/* A newer firmware's record: two more fields. This firmware uses its own, and a save
	 * copies the two over, so that the newer firmware finds them again. */
	uint16_t v[SETTINGS_FIELDS_MAX];
	live_t a;
	start_with_a(v, &a);
	v[SETTINGS_COUNT] = 0x1234;
	v[SETTINGS_COUNT + 1] = 0xBEEF;
	write_record(1, 40, SETTINGS_COUNT + 2, v);
	CHECK_EQ(reboot(), SETTINGS_BOOT_MIGRATED);
	CHECK(live_is(&a));
	set("vmax", 44);
	save_all(); /* bank 0, seq 41 */
	uint16_t seq;
	CHECK_EQ(settings_newest(ee_read, &seq), 0);
	CHECK_EQ(seq, 41);
	uint16_t b0 = SETTINGS_BANK0;
	CHECK_EQ(ee[b0 + 2], SETTINGS_COUNT + 2);
	CHECK_EQ(ee[b0 + 5 + 2 * SETTINGS_COUNT] | ee[b0 + 6 + 2 * SETTINGS_COUNT] << 8, 0x1234);
	CHECK_EQ(ee[b0 + 7 + 2 * SETTINGS_COUNT] | ee[b0 + 8 + 2 * SETTINGS_COUNT] << 8, 0xBEEF);
	CHECK_EQ(reboot(), SETTINGS_BOOT_MIGRATED);
	CHECK_EQ(nav.params.v_max_mm_s, 440);
	/* After defaults, a save is this firmware's record alone. */
	uint8_t eff;
	settings_defaults(&settings, &eff);
	save_all();
	CHECK_EQ(settings_newest(ee_read, &seq), 1);
	CHECK_EQ(ee[b0 + SETTINGS_BANK_BYTES + 2], SETTINGS_COUNT);
	CHECK_EQ(reboot(), SETTINGS_BOOT_EEPROM);
}

TEST(test_settings_values_this_firmware_refuses)
{
	uint16_t v[SETTINGS_FIELDS_MAX];
	live_t a;
	start_with_a(v, &a);
	/* One field beyond this firmware's range (a newer one may allow more): that field takes
	 * its default, the others are used. */
	v[SET_RADIUS] = 9999;
	write_record(0, 3, SETTINGS_COUNT, v);
	CHECK_EQ(reboot(), SETTINGS_BOOT_MIGRATED);
	CHECK_EQ(nav.params.search_radius_mm, NAV_SEARCH_RADIUS_MM);
	CHECK_EQ(nav.params.v_max_mm_s, a.params.v_max_mm_s);
	CHECK_EQ(settings.temperature_dC, a.temperature_dC);
	/* Values each in range but against the rules (stop not below slow): defaults. */
	record_fields(v);
	v[SET_STOP] = 600;
	v[SET_SLOW] = 500;
	write_record(0, 3, SETTINGS_COUNT, v);
	CHECK_EQ(reboot(), SETTINGS_BOOT_DEFAULTS);
	CHECK_EQ(nav.params.stop_mm, NAV_STOP_MM);
}

TEST(test_settings_ranges_satisfy_the_modules)
{
	/* Every setting at each end of its range (the others at their defaults): accepted
	 * unless a rule between settings says no, and then the modules' own checks hold. */
	static const struct {
		const char *name;
		double lo, hi;
	} r[] = {
		{ "vmax", 5, 50 },       { "vmin", 0, 12 },      { "radius", 20, 410 },
		{ "margin", 0, 50 },     { "slow", 20, 300 },    { "stop", 10, 100 },
		{ "reflex", 0, 50 },     { "kp", 0.1, 20 },      { "wmax", 10, 300 },
		{ "tol", 1, 200 },       { "telemetry", 0, 10 }, { "temp", -40, 85 },
		{ "wheel_l", 10, 300 },  { "track", 50, 650 },   { "counts", 16, 4096 },
		{ "deadband_l", 0, 50 }, { "ff_r", 5, 200 },     { "bearing0", -90, -31 },
		{ "bearing4", 31, 90 },
	};
	for (size_t i = 0; i < sizeof r / sizeof r[0]; i++) {
		for (int end = 0; end < 2; end++) {
			fresh();
			double x = end ? r[i].hi : r[i].lo;
			for (uint8_t id = 0; id < SETTINGS_COUNT; id++) {
				char buf[32];
				link_text_t t;
				link_text_init(&t, buf, sizeof buf);
				settings_put_name(&t, id);
				if (strcmp(buf, r[i].name) != 0)
					continue;
				uint8_t eff;
				settings_err_t e = settings_set_milli(
						&settings, id, (int32_t)(x * 1000.0 + 0.5 * (x < 0 ? -1 : 1)), &eff);
				CHECK_MSG(e == SETTINGS_OK || e >= SETTINGS_ERR_VMIN_VMAX, "%s %g: %d", r[i].name,
				          x, e);
				CHECK_MSG(nav_params_check(&nav.params), "%s %g", r[i].name, x);
				CHECK_MSG(motor_cal_check(&motor_cal) == MOTOR_CAL_OK, "%s %g", r[i].name, x);
				CHECK(nav_bearings_check(nav.bearing_deg));
				/* ... and the record brings it back. */
				save_all();
				live_t l;
				live(&l);
				CHECK_MSG(reboot() == SETTINGS_BOOT_EEPROM && live_is(&l), "%s %g", r[i].name, x);
			}
		}
	}
}

TEST(test_settings_turn_corrections_are_signed_and_survive_the_record)
{
	fresh();
	CHECK_EQ(motor_cal.spin_q15, 0);
	CHECK_EQ(motor_cal.arc_q15, 0);
	uint8_t eff;
	char buf[32];
	link_text_t t;
	/* % with 2 decimals, stored x 32768; negative values too. */
	CHECK_EQ(settings_set_milli(&settings, SET_SPIN, -440, &eff), SETTINGS_OK);
	CHECK_EQ(motor_cal.spin_q15, -144); /* -0.0044 x 32768 = -144.2 */
	link_text_init(&t, buf, sizeof buf);
	settings_put_value(&t, &settings, SET_SPIN);
	CHECK(strcmp(buf, "-0.44") == 0);
	CHECK_EQ(settings_set_milli(&settings, SET_ARC, 500, &eff), SETTINGS_OK);
	CHECK_EQ(motor_cal.arc_q15, 164);
	/* Every value of the link's step shows as it was set. */
	for (int32_t m = -5000; m <= 5000; m += 10) {
		CHECK_EQ(settings_set_milli(&settings, SET_ARC, m, &eff), SETTINGS_OK);
		link_text_init(&t, buf, sizeof buf);
		settings_put_value(&t, &settings, SET_ARC);
		char want[16];
		snprintf(want, sizeof want, "%s%ld.%02ld", m < 0 ? "-" : "", labs(m) / 1000,
		         (labs(m) % 1000) / 10);
		CHECK_MSG(strcmp(buf, want) == 0, "set arc %ld milli-%%: shown %s", (long)m, buf);
	}
	/* The range: -5.00 .. 5.00 %, and no overflow far beyond. */
	CHECK_EQ(settings_set_milli(&settings, SET_SPIN, 5010, &eff), SETTINGS_ERR_RANGE);
	CHECK_EQ(settings_set_milli(&settings, SET_SPIN, -5010, &eff), SETTINGS_ERR_RANGE);
	CHECK_EQ(settings_set_milli(&settings, SET_SPIN, 10000000, &eff), SETTINGS_ERR_RANGE);
	CHECK_EQ(settings_set_milli(&settings, SET_ARC, -10000000, &eff), SETTINGS_ERR_RANGE);
	CHECK_EQ(motor_cal.spin_q15, -144);
	/* Through the record and back, the sign kept. */
	CHECK_EQ(settings_set_milli(&settings, SET_SPIN, -1230, &eff), SETTINGS_OK);
	CHECK_EQ(settings_set_milli(&settings, SET_ARC, -480, &eff), SETTINGS_OK);
	save_all();
	CHECK_EQ(reboot(), SETTINGS_BOOT_EEPROM);
	CHECK_EQ(motor_cal.spin_q15, -403);
	CHECK_EQ(motor_cal.arc_q15, -157);
	link_text_init(&t, buf, sizeof buf);
	settings_put_value(&t, &settings, SET_SPIN);
	CHECK(strcmp(buf, "-1.23") == 0);
	CHECK_EQ(settings_defaults(&settings, &eff), SETTINGS_OK);
	CHECK_EQ(motor_cal.spin_q15, 0);
	CHECK_EQ(motor_cal.arc_q15, 0);
}

TEST(test_settings_infrared_calibration)
{
	fresh();
	for (int k = 0; k < IR_COUNT; k++) {
		CHECK_EQ(ir_rangers.s[k].cal_v80, IR_CAL_V80_DEFAULT);
		CHECK_EQ(ir_rangers.s[k].cal_gain, IR_CAL_GAIN_DEFAULT);
	}
	/* Link units: mV at 80 cm (a code is 10 mV), the gain with 2 decimals (x 128 stored). */
	set_ir(0, 455, 1.25);
	CHECK_EQ(ir_rangers.s[0].cal_v80, 46); /* 455 mV rounds to 46 codes */
	CHECK_EQ(ir_rangers.s[0].cal_gain, 160);
	char buf[32];
	link_text_t t;
	link_text_init(&t, buf, sizeof buf);
	settings_put_value(&t, &settings, SET_IR0_V80);
	CHECK(strcmp(buf, "460") == 0);
	link_text_init(&t, buf, sizeof buf);
	settings_put_value(&t, &settings, SET_IR0_GAIN);
	CHECK(strcmp(buf, "1.25") == 0);
	/* The accepted range: 200..700 mV, 0.75..1.50. */
	uint8_t eff;
	CHECK_EQ(settings_set_milli(&settings, SET_IR0_V80, 190000, &eff), SETTINGS_ERR_RANGE);
	CHECK_EQ(settings_set_milli(&settings, SET_IR0_V80, 710000, &eff), SETTINGS_ERR_RANGE);
	CHECK_EQ(settings_set_milli(&settings, SET_IR0_GAIN, 700, &eff), SETTINGS_ERR_RANGE);
	CHECK_EQ(settings_set_milli(&settings, SET_IR0_GAIN, 1600, &eff), SETTINGS_ERR_RANGE);
	CHECK_EQ(ir_rangers.s[0].cal_v80, 46);
	/* Saved and back; defaults give the typical part again. */
	save_all();
	CHECK_EQ(reboot(), SETTINGS_BOOT_EEPROM);
	CHECK_EQ(ir_rangers.s[0].cal_v80, 46);
	CHECK_EQ(ir_rangers.s[0].cal_gain, 160);
	CHECK_EQ(settings_defaults(&settings, &eff), SETTINGS_OK);
	CHECK_EQ(ir_rangers.s[0].cal_v80, IR_CAL_V80_DEFAULT);
	CHECK_EQ(ir_rangers.s[0].cal_gain, IR_CAL_GAIN_DEFAULT);
}
