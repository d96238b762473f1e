/*
 * simavr tests of the settings in the real firmware (build/avr/robot.elf) and its EEPROM:
 *  - save, MCU reset, read back: the banner says settings=eeprom and `get` gives every
 *    setting as it was saved; `defaults` is RAM only;
 *  - a reset at every byte a save writes (the write completed, or garbled as by a
 *    brown-out): the robot then boots on the old settings or on the new, never a mix;
 *  - a corrupt record: the other bank's older record, or the defaults, and the banner says so;
 *  - a migration across two record versions: robot_settings_next.elf (the same firmware
 *    with two settings more) and robot.elf each read the other's record, keep what they
 *    know, and a save by the older one keeps the newer one's settings;
 *  - calibrate motors, wheels lifted, against simulated motors of different gains and dead
 *    bands: the stored figures within 5 % of the motors';
 *  - robotsim --eeprom: a robot that remembers across runs, raw and Intel HEX files, and a
 *    clear error (exit 3, before the run) for a bad file.
 *
 *   test_settings BUILD/avr/robot.elf        (robot_settings_next.elf is found beside it)
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

#include "eeprom_file.h"
#include "motor.h"
#include "parts/motor_hbridge.h"
#include "parts/wheel_encoder.h"
#include "board.h"
#include "robotsim_run.h"
#include "settings.h"
#include "drive_rig.h"
#include "harness.h"
#include "simboard.h"
#include "testlib.h"

#define MAX_LINES 400
#define EE_SIZE   4096

typedef struct {
	simboard_t b;
	char lines[MAX_LINES][SIMBOARD_UART_LINE_MAX];
	int n;
	uint8_t *ee;
	/* EEPROM write watch: the bytes of the settings area as last seen */
	uint8_t shadow[SETTINGS_END];
	int writes, stop_after; /* writes seen; stop the run at this many (0: never) */
	int garble;             /* garble the byte of the stopping write (a brown-out) */
	volatile int stop;
	/* motors, for calibrate */
	int motors;
	motor_hbridge_t motor[2];
	wheel_encoder_t enc[2];
} rig_t;

static rig_t rig;

static void on_line(void *ctx, const char *line)
{
	rig_t *r = ctx;
	if (r->n < MAX_LINES)
		snprintf(r->lines[r->n++], SIMBOARD_UART_LINE_MAX, "%s", line);
}

/* Every 50 us of simulated time: which settings bytes changed (writes come >= 3.4 ms apart:
 * each is seen on its own). */
static avr_cycle_count_t watch_eeprom(avr_t *avr, avr_cycle_count_t when, void *param)
{
	(void)avr;
	rig_t *r = param;
	for (unsigned a = SETTINGS_BANK0; a < SETTINGS_END; a++) {
		if (r->ee[a] == r->shadow[a])
			continue;
		r->writes++;
		if (r->stop_after && r->writes == r->stop_after) {
			if (r->garble)
				r->ee[a] ^= 0x5A;
			r->stop = 1;
		}
		r->shadow[a] = r->ee[a];
	}
	return when + SIMBOARD_F_CPU / 20000;
}

/* Every ms: the lifted wheels (motor -> encoder; the body does not move). */
static avr_cycle_count_t wheels(avr_t *avr, avr_cycle_count_t when, void *param)
{
	(void)avr;
	rig_t *r = param;
	for (int i = 0; i < 2; i++) {
		double v0 = r->motor[i].speed_mm_s;
		double v1 = motor_hbridge_step(&r->motor[i], 0.001);
		wheel_encoder_move(&r->enc[i], 0.5 * (v0 + v1) * 0.001, 0.001);
	}
	return when + SIMBOARD_F_CPU / 1000;
}

static void arm(void *ctx)
{
	rig_t *r = ctx;
	avr_cycle_timer_register(r->b.avr, SIMBOARD_F_CPU / 20000, watch_eeprom, r);
	if (r->motors)
		avr_cycle_timer_register(r->b.avr, SIMBOARD_F_CPU / 1000, wheels, r);
}

static const char *firmware(int next)
{
	static char path[600];
	const char *elf = harness_firmware("build/avr/robot.elf");
	if (!next)
		return elf;
	snprintf(path, sizeof path, "%s", elf);
	char *slash = strrchr(path, '/');
	snprintf(slash ? slash + 1 : path, sizeof path - (size_t)(slash ? slash + 1 - path : 0),
	         "robot_settings_next.elf");
	return path;
}

/* Runs until `prefix` appears from line `from` on, or `seconds` pass; its index, or -1. */
static int wait_for(rig_t *r, int from, const char *prefix, double seconds)
{
	double end = simboard_time_s(&r->b) + seconds;
	size_t n = strlen(prefix);
	for (;;) {
		for (int i = from; i < r->n; i++)
			if (strncmp(r->lines[i], prefix, n) == 0)
				return i;
		if (simboard_time_s(&r->b) >= end || r->stop)
			return -1;
		int st = simboard_run(&r->b, 0.005, &r->stop);
		if (st == cpu_Crashed || st == cpu_Done)
			return -1;
	}
}

/* A fresh MCU (a power cycle) with the EEPROM image `ee` (NULL: erased), run to its
 * banner; the banner's index, or -1. */
static int power_on(rig_t *r, int next, const uint8_t *ee)
{
	if (r->b.avr)
		simboard_free(&r->b);
	int motors = r->motors;
	memset(r, 0, sizeof *r);
	r->motors = motors;
	if (simboard_load(&r->b, firmware(next)) != 0) {
		/* Every test here needs its firmware: stop with the reason, not later on a null MCU. */
		fprintf(stderr, "test_settings: cannot run %s (make tests builds it)\n", firmware(next));
		exit(1);
	}
	size_t size;
	r->ee = eeprom_file_mcu(r->b.avr, &size);
	if (!r->ee || size != EE_SIZE)
		return -1;
	if (ee)
		memcpy(r->ee, ee, EE_SIZE);
	memcpy(r->shadow, r->ee, sizeof r->shadow);
	simboard_uart_listen(&r->b, on_line, r);
	simboard_on_reset(&r->b, arm, r);
	if (r->motors) {
		avr_t *avr = r->b.avr;
		drive_rig_motors(avr, r->motor);
		drive_rig_encoders(avr, r->enc);
	}
	arm(r);
	return wait_for(r, 0, "boot ", 0.2);
}

static void send(rig_t *r, const char *s)
{
	simboard_uart_send(&r->b, s, strlen(s));
}

/* Sends lines (each ending in "\n") and waits for as many answers (ok/err) as lines. */
static int command(rig_t *r, const char *text)
{
	int lines = 0;
	for (const char *p = text; *p; p++)
		lines += *p == '\n';
	int from = r->n, got = 0;
	send(r, text);
	double end = simboard_time_s(&r->b) + 0.05 + lines * 0.01;
	while (simboard_time_s(&r->b) < end) {
		simboard_run(&r->b, 0.005, NULL);
		got = 0;
		for (int i = from; i < r->n; i++)
			got += strncmp(r->lines[i], "ok ", 3) == 0 || strncmp(r->lines[i], "err ", 4) == 0;
		if (got >= lines)
			break;
	}
	for (int i = from; i < r->n; i++)
		CHECK_MSG(strncmp(r->lines[i], "err ", 4) != 0, "refused: '%s'", r->lines[i]);
	return got == lines;
}

/* Every setting, from `get`: the "set NAME VALUE" lines joined by "\n" into out. */
static int dump(rig_t *r, char *out, size_t size)
{
	int from = r->n;
	send(r, "get\n");
	int ok = wait_for(r, from, "ok get n=", 0.1);
	if (ok < 0)
		return -1;
	int want = atoi(r->lines[ok] + 9), got = 0;
	out[0] = '\0';
	double end = simboard_time_s(&r->b) + 0.5;
	for (int i = ok + 1;; i++) {
		while (i >= r->n && simboard_time_s(&r->b) < end)
			simboard_run(&r->b, 0.005, NULL);
		if (i >= r->n)
			return -1;
		if (strncmp(r->lines[i], "set ", 4) != 0)
			continue; /* telemetry or a note may come in between */
		strncat(out, r->lines[i], size - strlen(out) - 2);
		strcat(out, "\n");
		if (++got == want)
			return want;
	}
}

static const char settings_a[] =
		"set vmax 30\nset vmin 5\nset radius 120\nset slow 70\nset stop 20\nset kp 2.5\n"
		"set temp 31.5\nset wheel_l 64.2\nset wheel_r 65.9\nset track 148.75\nset counts 720\n"
		"set deadband_l 8.5\nset ff_l 47\nset ff_r 52.5\nset bearing0 -70\nset bearing4 75\n";
static const char settings_b[] =
		"set vmax 40\nset vmin 9\nset radius 200\nset slow 90\nset stop 30\nset kp 4\n"
		"set temp -5\nset wheel_l 66.6\nset wheel_r 63.3\nset track 152.5\nset counts 360\n"
		"set deadband_l 12.25\nset ff_l 55\nset ff_r 44.5\nset bearing0 -55\nset bearing4 65\n"
		"set margin 12\nset reflex 15\nset wmax 150\nset tol 15\nset deadband_r 14\n"
		"set bearing1 -25\nset bearing2 3\nset bearing3 33\ntelemetry 0\n";

/* Saves and waits for its end; the "saved ..." line's index, or -1. */
static int save(rig_t *r)
{
	int from = r->n;
	send(r, "save\n");
	return wait_for(r, from, "saved ", 2.0);
}

static int banner_is(const rig_t *r, int i, const char *origin)
{
	char want[64];
	snprintf(want, sizeof want, " settings=%s", origin);
	return i >= 0 && strstr(r->lines[i], want) != NULL;
}

TEST(test_settings_save_reset_read_back)
{
	rig_t *r = &rig;
	r->motors = 0;
	int b = power_on(r, 0, NULL);
	CHECK_MSG(banner_is(r, b, "defaults"), "banner: '%s'", b >= 0 ? r->lines[b] : "none");
	static char d0[4096], da[4096], back[4096];
	CHECK(dump(r, d0, sizeof d0) == SETTINGS_COUNT);
	CHECK(command(r, settings_a));
	CHECK(dump(r, da, sizeof da) == SETTINGS_COUNT);
	CHECK(strcmp(d0, da) != 0);
	double t0 = simboard_time_s(&r->b);
	uint64_t wake0 = r->b.avr->cycle - r->b.sleep_cycles;
	int s = save(r);
	CHECK(s >= 0);
	double took = simboard_time_s(&r->b) - t0;
	printf("  %s after %.3f s, %d EEPROM writes, CPU %.1f %% meanwhile\n",
	       s >= 0 ? r->lines[s] : "no save", took, r->writes,
	       100.0 * (double)(r->b.avr->cycle - r->b.sleep_cycles - wake0) / (took * SIMBOARD_F_CPU));
	CHECK(strncmp(r->lines[s >= 0 ? s : 0], "saved bank=0 seq=1", 18) == 0);
	/* Defaults: RAM only. */
	CHECK(command(r, "defaults\n"));
	CHECK(dump(r, back, sizeof back) == SETTINGS_COUNT && strcmp(back, d0) == 0);
	/* The MCU's reset (the watchdog's, here) keeps the EEPROM; the saved settings come back. */
	int from = r->n;
	send(r, "selftest watchdog\n");
	int boot = wait_for(r, from, "boot ", 1.0);
	CHECK_MSG(banner_is(r, boot, "eeprom"), "banner after reset: '%s'",
	          boot >= 0 ? r->lines[boot] : "none");
	CHECK(boot >= 0 && strstr(r->lines[boot], "reset=watchdog") != NULL);
	CHECK(dump(r, back, sizeof back) == SETTINGS_COUNT);
	CHECK_MSG(strcmp(back, da) == 0, "read back:\n%s\nsaved:\n%s", back, da);
	/* And after a power cycle. */
	static uint8_t img[EE_SIZE];
	memcpy(img, r->ee, EE_SIZE);
	CHECK(banner_is(r, power_on(r, 0, img), "eeprom"));
	CHECK(dump(r, back, sizeof back) == SETTINGS_COUNT && strcmp(back, da) == 0);
	/* A second save goes to the other bank. */
	s = save(r);
	CHECK(s >= 0 && strncmp(r->lines[s], "saved bank=1 seq=2", 18) == 0);
}

/* The EEPROM with A saved over C (so a save of B goes over an older, valid record), and the
 * dumps of A and B. */
static void prepare_a_over_c(uint8_t *img, char *da, char *db, size_t size)
{
	rig_t *r = &rig;
	r->motors = 0;
	power_on(r, 0, NULL);
	command(r, "set vmax 20\nset counts 500\nset ff_l 60\nset temp 10\n"); /* C */
	save(r);
	command(r, settings_a);
	save(r);
	dump(r, da, size);
	command(r, settings_b);
	dump(r, db, size);
	memcpy(img, r->ee, EE_SIZE);
	/* img has B's values in RAM only: A is the newest record. */
}

TEST(test_settings_reset_at_every_byte_of_a_save)
{
	static uint8_t img[EE_SIZE];
	static char da[4096], db[4096], got[4096];
	prepare_a_over_c(img, da, db, sizeof da);
	rig_t *r = &rig;
	/* How many bytes a save of B over C writes. */
	power_on(r, 0, img);
	command(r, settings_b);
	int w0 = r->writes;
	CHECK(save(r) >= 0);
	int total = r->writes - w0;
	printf("  a save of B over C writes %d bytes (unchanged ones are skipped)\n", total);
	CHECK(total > 30);
	int old = 0, new_ = 0, bad = 0;
	for (int garble = 0; garble <= 1; garble++) {
		for (int k = 1; k <= total; k++) {
			power_on(r, 0, img);
			command(r, settings_b);
			r->stop_after = r->writes + k;
			r->garble = garble;
			send(r, "save\n");
			wait_for(r, r->n, "saved ", 2.0); /* stops at the k-th write */
			CHECK_MSG(r->stop, "write %d of %d never came", k, total);
			/* The reset (a brown-out when garbled): a fresh MCU, the EEPROM as it was. */
			static uint8_t cut[EE_SIZE];
			memcpy(cut, r->ee, EE_SIZE);
			int boot = power_on(r, 0, cut);
			int is_eeprom = banner_is(r, boot, "eeprom");
			if (dump(r, got, sizeof got) != SETTINGS_COUNT)
				got[0] = '\0';
			int is_a = strcmp(got, da) == 0, is_b = strcmp(got, db) == 0;
			old += is_a;
			new_ += is_b;
			if (!is_eeprom || !(is_a || is_b) || (is_b && k < total) ||
			    (is_a && k == total && !garble)) {
				bad++;
				CHECK_MSG(0, "reset at write %d of %d%s: %s, %s", k, total,
				          garble ? " (garbled)" : "", is_eeprom ? "eeprom" : "not eeprom",
				          is_a   ? "old"
				          : is_b ? "new"
				                 : "a mix");
			}
		}
	}
	printf("  %d resets, one at each write of the save, whole and garbled: %d old settings, "
	       "%d new, %d otherwise\n",
	       2 * total, old, new_, bad);
}

TEST(test_settings_corrupt_record)
{
	static uint8_t img[EE_SIZE];
	static char da[4096], db[4096], got[4096], d0[4096];
	rig_t *r = &rig;
	r->motors = 0;
	power_on(r, 0, NULL);
	dump(r, d0, sizeof d0);
	command(r, settings_a);
	save(r); /* A: bank 0 */
	dump(r, da, sizeof da);
	command(r, settings_b);
	save(r); /* B: bank 1, newest */
	dump(r, db, sizeof db);
	memcpy(img, r->ee, EE_SIZE);
	/* B's record with one byte flipped: the robot boots on A, from the other bank. */
	img[SETTINGS_BANK0 + SETTINGS_BANK_BYTES + 20] ^= 0x04;
	CHECK(banner_is(r, power_on(r, 0, img), "eeprom"));
	CHECK(dump(r, got, sizeof got) == SETTINGS_COUNT && strcmp(got, da) == 0);
	/* Both records corrupt: the defaults, and the banner says so. */
	img[SETTINGS_BANK0 + 7] ^= 0x80;
	int boot = power_on(r, 0, img);
	CHECK_MSG(banner_is(r, boot, "defaults"), "banner: '%s'", boot >= 0 ? r->lines[boot] : "none");
	CHECK(dump(r, got, sizeof got) == SETTINGS_COUNT && strcmp(got, d0) == 0);
	/* Garbage everywhere: defaults too. */
	for (int i = 0; i < EE_SIZE; i++)
		img[i] = (uint8_t)(i * 37 + 11);
	CHECK(banner_is(r, power_on(r, 0, img), "defaults"));
}

/* The value a dump gives a setting ("" if absent). */
static const char *value_of(const char *dump_text, const char *name)
{
	static char v[32];
	char key[40];
	snprintf(key, sizeof key, "set %s ", name);
	const char *p = strstr(dump_text, key);
	v[0] = '\0';
	if (p)
		sscanf(p + strlen(key), "%31s", v);
	return v;
}

TEST(test_settings_migration_across_record_versions)
{
	static uint8_t img[EE_SIZE];
	static char got[4096];
	rig_t *r = &rig;
	r->motors = 0;
	/* The older firmware's record, read by the newer one: kept, its two new settings at
	 * their defaults. */
	power_on(r, 0, NULL);
	command(r, settings_a);
	save(r);
	memcpy(img, r->ee, EE_SIZE);
	int boot = power_on(r, 1, img);
	CHECK_MSG(banner_is(r, boot, "migrated"), "newer firmware on an older record: '%s'",
	          boot >= 0 ? r->lines[boot] : "none");
	int n = dump(r, got, sizeof got);
	printf("  newer firmware on the older record: %d settings, vmax %s,", n, value_of(got, "vmax"));
	printf(" stale %s,", value_of(got, "stale"));
	printf(" goalslow %s\n", value_of(got, "goalslow"));
	CHECK_EQ(n, SETTINGS_COUNT + 2);
	CHECK(strcmp(value_of(got, "vmax"), "30.0") == 0);
	CHECK(strcmp(value_of(got, "ff_r"), "52.5") == 0);
	CHECK(strcmp(value_of(got, "stale"), "600") == 0);
	CHECK(strcmp(value_of(got, "goalslow"), "30.0") == 0);
	/* The newer firmware sets and saves its new settings. */
	command(r, "set stale 900\nset goalslow 45\nset vmax 35\n");
	CHECK(save(r) >= 0);
	memcpy(img, r->ee, EE_SIZE);
	CHECK(banner_is(r, power_on(r, 1, img), "eeprom"));
	/* The older firmware on the newer record: keeps what it knows. */
	boot = power_on(r, 0, img);
	CHECK_MSG(banner_is(r, boot, "migrated"), "older firmware on a newer record: '%s'",
	          boot >= 0 ? r->lines[boot] : "none");
	n = dump(r, got, sizeof got);
	CHECK_EQ(n, SETTINGS_COUNT);
	CHECK(strcmp(value_of(got, "vmax"), "35.0") == 0);
	CHECK(strcmp(value_of(got, "bearing4"), "75") == 0);
	/* ... and its own save keeps the newer firmware's settings for it. */
	command(r, "set vmax 25.5\n");
	CHECK(save(r) >= 0);
	memcpy(img, r->ee, EE_SIZE);
	boot = power_on(r, 1, img);
	CHECK_MSG(banner_is(r, boot, "eeprom"), "newer firmware after the older one's save: '%s'",
	          boot >= 0 ? r->lines[boot] : "none");
	dump(r, got, sizeof got);
	CHECK(strcmp(value_of(got, "vmax"), "25.5") == 0);
	CHECK(strcmp(value_of(got, "stale"), "900") == 0);
	CHECK(strcmp(value_of(got, "goalslow"), "45.0") == 0);
}

TEST(test_settings_calibrate_motors_lifted)
{
	/* Two motors unlike each other and unlike the defaults (500 mm/s, 10 %). */
	static const struct {
		double full[2], db[2];
	} cases[] = {
		{ { 460.0, 540.0 }, { 0.08, 0.13 } },
		{ { 520.0, 430.0 }, { 0.15, 0.06 } },
	};
	rig_t *r = &rig;
	for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
		r->motors = 1;
		power_on(r, 0, NULL);
		for (int i = 0; i < 2; i++) {
			r->motor[i].full_speed_mm_s = cases[c].full[i];
			r->motor[i].deadband = cases[c].db[i];
		}
		int from = r->n;
		send(r, "calibrate motors\n");
		CHECK(wait_for(r, from, "ok calibrate motors", 0.1) >= 0);
		/* While it runs nothing may change the settings or start the robot. */
		send(r, "set vmax 20\ngoal 100 0\ngo\n");
		CHECK(wait_for(r, from, "err busy", 0.1) >= 0);
		int done = wait_for(r, from, "calibrated ", 20.0);
		CHECK_MSG(done >= 0, "no calibrated line (%s)", r->n ? r->lines[r->n - 1] : "");
		if (done < 0)
			continue;
		printf("  motors %.0f/%.0f mm/s, dead band %.0f/%.0f %%: %s\n", cases[c].full[0],
		       cases[c].full[1], 100 * cases[c].db[0], 100 * cases[c].db[1], r->lines[done]);
		double db_l, db_r, ff_l, ff_r;
		CHECK(sscanf(r->lines[done], "calibrated deadband_l=%lf deadband_r=%lf ff_l=%lf ff_r=%lf",
		             &db_l, &db_r, &ff_l, &ff_r) == 4);
		double got_db[2] = { db_l / 100.0, db_r / 100.0 }, got_ff[2] = { ff_l * 10.0, ff_r * 10.0 };
		for (int i = 0; i < 2; i++) {
			CHECK_MSG(fabs(got_db[i] - cases[c].db[i]) <= 0.05 * cases[c].db[i],
			          "%s dead band %.4f, motor's %.4f", i ? "right" : "left", got_db[i],
			          cases[c].db[i]);
			CHECK_MSG(fabs(got_ff[i] - cases[c].full[i]) <= 0.05 * cases[c].full[i],
			          "%s full speed %.1f, motor's %.1f", i ? "right" : "left", got_ff[i],
			          cases[c].full[i]);
		}
		/* They are the settings now (saved only by save), and the motors are off. */
		char got[4096];
		dump(r, got, sizeof got);
		CHECK(strstr(got, "set deadband_l ") &&
		      strstr(r->lines[done], value_of(got, "deadband_l")));
		CHECK(fabs(r->motor[0].speed_mm_s) < 1.0 && fabs(r->motor[1].speed_mm_s) < 1.0);
		CHECK(command(r, "set vmax 20\n"));
	}
	/* stop ends a calibration at once. */
	power_on(r, 0, NULL);
	int from = r->n;
	send(r, "calibrate motors\n");
	wait_for(r, from, "ok calibrate", 0.1);
	simboard_run(&r->b, 1.0, NULL);
	send(r, "stop\n");
	int failed = wait_for(r, from, "calibrate failed: stopped", 0.2);
	CHECK(failed >= 0);
	simboard_run(&r->b, 0.6, NULL);
	CHECK(fabs(r->motor[0].speed_mm_s) < 1.0 && fabs(r->motor[1].speed_mm_s) < 1.0);
	r->motors = 0;
}

/* ---- robotsim --eeprom ------------------------------------------------------------------ */

#define TMP "build/test-settings"

/* Runs robotsim with `args`; its exit status, everything it printed in out. */
static int robotsim(const char *args, char *out, size_t size)
{
	char cmd[2048];
	snprintf(cmd, sizeof cmd, "%s --firmware %s %s 2>&1", robotsim_path(), robotsim_firmware(),
	         args);
	FILE *p = popen(cmd, "r");
	if (!p)
		return -1;
	size_t n = fread(out, 1, size - 1, p);
	out[n] = '\0';
	int st = pclose(p);
	return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static void write_text(const char *path, const char *text)
{
	FILE *f = fopen(path, "w");
	CHECK(f != NULL);
	if (f) {
		fputs(text, f);
		fclose(f);
	}
}

static long file_size(const char *path)
{
	FILE *f = fopen(path, "rb");
	if (!f)
		return -1;
	fseek(f, 0, SEEK_END);
	long n = ftell(f);
	fclose(f);
	return n;
}

TEST(test_settings_robotsim_eeprom_file)
{
	static char out[1 << 16];
	CHECK(system("rm -rf " TMP " && mkdir -p " TMP "/dir") == 0);
	/* Missing: created; the robot saves into it ... */
	write_text(TMP "/save.uart", "set vmax 31\nset bearing4 70\nsave\n@1 get vmax\n");
	int rc =
			robotsim("--eeprom " TMP "/robot.bin --uart " TMP "/save.uart --uart-log " TMP "/1.log "
	                 "--timeout 1.5 worlds/open_field.world",
	                 out, sizeof out);
	CHECK_MSG(rc == 2, "first run: exit %d\n%s", rc, out);
	CHECK_EQ(file_size(TMP "/robot.bin"), 4096);
	/* ... and remembers it in the next run, as a real robot would. */
	write_text(TMP "/get.uart", "@0.5 get vmax\n@0.6 get bearing4\n");
	rc = robotsim("--eeprom " TMP "/robot.bin --uart " TMP "/get.uart --uart-log " TMP "/2.log "
	              "--timeout 1 worlds/open_field.world",
	              out, sizeof out);
	CHECK_EQ(rc, 2);
	char log[8192] = "";
	FILE *f = fopen(TMP "/2.log", "r");
	if (f) {
		log[fread(log, 1, sizeof log - 1, f)] = '\0';
		fclose(f);
	}
	CHECK_MSG(strstr(log, "settings=eeprom") && strstr(log, "ok get vmax=31.0") &&
	                  strstr(log, "ok get bearing4=70"),
	          "second run's link:\n%s", log);
	/* The same as Intel HEX (.eep): written back in that format. */
	rc = robotsim("--eeprom " TMP "/robot.eep --uart " TMP "/save.uart --timeout 1.5 "
	              "worlds/open_field.world",
	              out, sizeof out);
	CHECK_EQ(rc, 2);
	f = fopen(TMP "/robot.eep", "r");
	char first[64] = "";
	if (f) {
		CHECK(fgets(first, sizeof first, f) != NULL);
		fclose(f);
	}
	CHECK_MSG(first[0] == ':', "robot.eep starts '%s'", first);
	/* Bad files: a clear error, exit 3, before the run. */
	static const struct {
		const char *file, *content, *want;
	} bad[] = {
		{ TMP "/dir", NULL, "is a directory" },
		{ TMP "/short.bin", "0123456789", "exactly 4096 bytes" },
		{ TMP "/sum.eep", ":10000000FFFFFFFFFFFFFFFFFFFFFFFFFFFFFFFF01\n:00000001FF\n",
		  "sum.eep:1: bad checksum" },
		{ TMP "/far.eep", ":02100000AABB89\n:00000001FF\n",
		  "far.eep:1: address 0x1000..0x1001 beyond" },
		{ TMP "/cut.eep", ":02000000AABB99\n", "no end record" },
		{ TMP "/junk.eep", ":0200000AABB99\n:00000001FF\n", "junk.eep:1:" },
	};
	for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
		if (bad[i].content)
			write_text(bad[i].file, bad[i].content);
		char args[512];
		snprintf(args, sizeof args, "--eeprom %s worlds/open_field.world", bad[i].file);
		rc = robotsim(args, out, sizeof out);
		CHECK_MSG(rc == 3 && strstr(out, bad[i].want), "%s: exit %d, '%s'", bad[i].file, rc, out);
		CHECK_MSG(!strstr(out, "result="), "%s: ran anyway", bad[i].file);
	}
}
