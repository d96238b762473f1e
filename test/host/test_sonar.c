/* Host tests of the sonar core (src/sonar/sonar.c): conversion with temperature, filter,
 * fault state machine, firing order and configuration checks. */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "sonar.h"
#include "testlib.h"

/* 58 us/cm at 0.5 us a tick: 116 ticks a cm at the reference temperature. */
#define TICKS_PER_CM_REF (SONAR_US_PER_CM_X100 * SONAR_TICKS_PER_US / 100.0)

static sonar_bank_t *fresh_bank(const sonar_params_t *p)
{
	static sonar_bank_t b;
	sonar_params_t def;
	if (!p) {
		sonar_params_default(&def);
		p = &def;
	}
	CHECK_EQ(sonar_bank_init(&b, p), SONAR_OK);
	return &b;
}

/* The independent model: cm of an echo `ticks` wide in air at dc tenths of °C. */
static double model_cm(double ticks, int dc)
{
	return ticks / TICKS_PER_CM_REF *
	       sqrt((dc / 10.0 + 273.15) / (SONAR_TEMP_REF_DC / 10.0 + 273.15));
}

static uint8_t feed(sonar_bank_t *b, uint8_t sensor, uint8_t kind, uint16_t ticks, uint32_t t_ms)
{
	sonar_raw_t r = { .t_ms = t_ms, .ticks = ticks, .sensor = sensor, .pos = 0, .kind = kind };
	/* pos: the sensor's first position in the order (scan counting is tested apart). */
	for (uint8_t k = 0; k < b->p.order_len; k++)
		if (b->p.order[k] == sensor) {
			r.pos = k;
			break;
		}
	if (r.pos == b->p.order_len - 1)
		r.pos = 0xFE; /* keep feed() from counting scans here */
	return sonar_bank_feed(b, &r);
}

static uint16_t ticks_of_cm(double cm)
{
	return (uint16_t)lround(cm * TICKS_PER_CM_REF);
}

TEST(test_sonar_defaults_are_valid_and_as_documented)
{
	sonar_params_t p;
	sonar_params_default(&p);
	sonar_bank_t *b = fresh_bank(&p);
	CHECK_EQ(p.order_len, 5);
	for (uint8_t k = 0; k < 5; k++)
		CHECK_EQ(p.order[k], k); /* plain round robin */
	for (uint8_t i = 0; i < ROBOT_SONAR_COUNT; i++) {
		CHECK_EQ(p.max_cm[i], 300);
		CHECK_EQ(p.slot_us[i], 20000);
		CHECK_EQ(b->r[i].state, SONAR_STATE_NO_DATA);
		CHECK(SONAR_SLOT_NEED_US(p.max_cm[i], p.trig_us, p.rise_timeout_us) <= p.slot_us[i]);
	}
	CHECK_EQ(sonar_scan_us(b), 100000); /* a full scan in 100 ms */
	CHECK(p.trig_us >= 10);
	CHECK_EQ(p.filter_len, 3);
	CHECK_EQ(p.temperature_dC, 200);
	CHECK_EQ(SONAR_US_TO_TICKS(b->p.trig_us), p.trig_us * 2);
	CHECK_EQ(SONAR_US_TO_TICKS(b->p.slot_us[0]), 40000);
}

TEST(test_sonar_slot_need_is_exact_at_the_boundary)
{
	/* trig 12 + 1 + rise 2400 + echo(300.5 cm = 17429 us) + guard 100 */
	CHECK_EQ(SONAR_SLOT_NEED_US(300, 12, 2400), 19942);
	sonar_params_t p;
	sonar_params_default(&p);
	p.slot_us[3] = (uint16_t)SONAR_SLOT_NEED_US(300, 12, 2400);
	sonar_bank_t b;
	CHECK_EQ(sonar_bank_init(&b, &p), SONAR_OK);
	p.slot_us[3]--;
	CHECK_EQ(sonar_bank_init(&b, &p), SONAR_ERR_SLOT);
}

TEST(test_sonar_conversion_exact_at_reference_temperature)
{
	sonar_bank_t *b = fresh_bank(NULL);
	/* Whole centimetres: exactly 116 ticks each, over the whole 16-bit range. */
	for (uint32_t cm = 0; cm * 116 <= 0xFFFF; cm++)
		CHECK_EQ(sonar_cm_from_ticks(b, (uint16_t)(cm * 116)), cm);
	/* Any width: the rounded model, within 0.5 cm + 0.01 cm of fixed-point error. */
	double worst = 0;
	for (uint32_t t = 0; t <= 0xFFFF; t += 7) {
		double err = fabs(sonar_cm_from_ticks(b, (uint16_t)t) - model_cm(t, SONAR_TEMP_REF_DC));
		if (err > worst)
			worst = err;
	}
	CHECK(worst <= 0.51);
}

TEST(test_sonar_conversion_follows_temperature)
{
	sonar_bank_t *b = fresh_bank(NULL);
	double worst = 0;
	for (int dc = SONAR_TEMP_MIN_DC; dc <= SONAR_TEMP_MAX_DC; dc += 5) {
		CHECK_EQ(sonar_bank_set_temperature(b, (int16_t)dc), SONAR_OK);
		CHECK_EQ(b->p.temperature_dC, dc);
		for (uint32_t t = 0; t <= 0xFFFF; t += 97) {
			double err = fabs(sonar_cm_from_ticks(b, (uint16_t)t) - model_cm(t, dc));
			if (err > worst)
				worst = err;
		}
	}
	CHECK_MSG(worst <= 0.52, "worst conversion error %.4f cm", worst);
	/* Known points: 11600 us of echo (200 cm at 20 °C) at 30 °C and at 0 °C. */
	CHECK_EQ(sonar_bank_set_temperature(b, 300), SONAR_OK);
	CHECK_EQ(sonar_cm_from_ticks(b, 23200), 203); /* 200 x sqrt(303.15/293.15) = 203.38 */
	CHECK_EQ(sonar_bank_set_temperature(b, 0), SONAR_OK);
	CHECK_EQ(sonar_cm_from_ticks(b, 23200), 193); /* 200 x sqrt(273.15/293.15) = 193.06 */
	/* Warmer air, faster sound: the same echo means farther, monotonically. */
	uint16_t prev = 0;
	for (int dc = SONAR_TEMP_MIN_DC; dc <= SONAR_TEMP_MAX_DC; dc += 50) {
		sonar_bank_set_temperature(b, (int16_t)dc);
		uint16_t cm = sonar_cm_from_ticks(b, 46400);
		CHECK(cm >= prev);
		prev = cm;
	}
}

TEST(test_sonar_temperature_out_of_range_changes_nothing)
{
	sonar_bank_t *b = fresh_bank(NULL);
	uint32_t q = b->cm_q22;
	uint16_t w = b->echo_ticks[0];
	CHECK_EQ(sonar_bank_set_temperature(b, SONAR_TEMP_MIN_DC - 1), SONAR_ERR_TEMPERATURE);
	CHECK_EQ(sonar_bank_set_temperature(b, SONAR_TEMP_MAX_DC + 1), SONAR_ERR_TEMPERATURE);
	CHECK_EQ(b->cm_q22, q);
	CHECK_EQ(b->echo_ticks[0], w);
	CHECK_EQ(b->p.temperature_dC, SONAR_TEMP_REF_DC);
}

TEST(test_sonar_echo_window_is_max_range_plus_half_cm)
{
	sonar_bank_t *b = fresh_bank(NULL);
	for (uint8_t i = 0; i < ROBOT_SONAR_COUNT; i++) {
		CHECK_NEAR(b->echo_ticks[i], 300.5 * TICKS_PER_CM_REF, 1);
		/* The full window reads as exactly max range. */
		CHECK_EQ(feed(b, i, SONAR_RAW_NO_ECHO, b->echo_ticks[i], 0), 1u << i);
		CHECK_EQ(b->raw_cm[i], 300);
	}
	/* Cold air: slower sound, a longer window for the same range. */
	CHECK_EQ(sonar_bank_set_temperature(b, -100), SONAR_OK);
	CHECK_NEAR(b->echo_ticks[2], 300.5 * TICKS_PER_CM_REF * sqrt(293.15 / 263.15), 1);
	feed(b, 2, SONAR_RAW_NO_ECHO, b->echo_ticks[2], 0);
	CHECK_EQ(b->raw_cm[2], 300); /* the same range as in warm air */
}

TEST(test_sonar_median_of_every_order)
{
	static const uint16_t three[][3] = { { 1, 2, 3 }, { 1, 3, 2 }, { 2, 1, 3 },
		                                 { 2, 3, 1 }, { 3, 1, 2 }, { 3, 2, 1 } };
	for (size_t k = 0; k < 6; k++)
		CHECK_EQ(sonar_median(three[k], 3), 2);
	uint16_t v[5];
	/* All 120 orders of 10, 20, 30, 40, 50 (Heap's algorithm would do; nested loops read). */
	int n = 0;
	for (int a = 0; a < 5; a++)
		for (int b = 0; b < 5; b++)
			for (int c = 0; c < 5; c++)
				for (int d = 0; d < 5; d++)
					for (int e = 0; e < 5; e++) {
						if (a == b || a == c || a == d || a == e || b == c || b == d || b == e ||
						    c == d || c == e || d == e)
							continue;
						v[0] = (uint16_t)(10 * (a + 1));
						v[1] = (uint16_t)(10 * (b + 1));
						v[2] = (uint16_t)(10 * (c + 1));
						v[3] = (uint16_t)(10 * (d + 1));
						v[4] = (uint16_t)(10 * (e + 1));
						CHECK_EQ(sonar_median(v, 5), 30);
						n++;
					}
	CHECK_EQ(n, 120);
	uint16_t two[2] = { 90, 40 };
	CHECK_EQ(sonar_median(two, 2), 40); /* even: the nearer */
	uint16_t dup[3] = { 7, 7, 300 };
	CHECK_EQ(sonar_median(dup, 3), 7);
	CHECK_EQ(sonar_median(dup, 1), 7);
}

TEST(test_sonar_window_fills_before_first_reading)
{
	sonar_bank_t *b = fresh_bank(NULL);
	CHECK_EQ(sonar_age_ms(b, 1, 1000), UINT32_MAX);
	feed(b, 1, SONAR_RAW_ECHO, ticks_of_cm(100), 10);
	CHECK_EQ(b->r[1].state, SONAR_STATE_NO_DATA);
	CHECK_EQ(b->raw_cm[1], 100);
	feed(b, 1, SONAR_RAW_ECHO, ticks_of_cm(104), 110);
	CHECK_EQ(b->r[1].state, SONAR_STATE_NO_DATA);
	CHECK_EQ(b->r[1].cm, 0);
	feed(b, 1, SONAR_RAW_ECHO, ticks_of_cm(102), 210);
	CHECK_EQ(b->r[1].state, SONAR_STATE_OK);
	CHECK_EQ(b->r[1].cm, 102);
	CHECK_EQ(b->r[1].t_ms, 210); /* the newest ping's time */
	CHECK_EQ(b->r[1].last, SONAR_RAW_ECHO);
	CHECK_EQ(sonar_age_ms(b, 1, 260), 50);
	/* Other sensors untouched. */
	CHECK_EQ(b->r[0].state, SONAR_STATE_NO_DATA);
	CHECK_EQ(b->r[2].state, SONAR_STATE_NO_DATA);
}

TEST(test_sonar_filter_rejects_single_spikes)
{
	sonar_bank_t *b = fresh_bank(NULL);
	for (int k = 0; k < 3; k++)
		feed(b, 2, SONAR_RAW_ECHO, ticks_of_cm(80), (uint32_t)k * 100);
	CHECK_EQ(b->r[2].cm, 80);
	/* A lost echo (not a range): no effect; a ghost (crosstalk) among three echoes: none. */
	feed(b, 2, SONAR_RAW_NO_ECHO, b->echo_ticks[2], 300);
	CHECK_EQ(b->r[2].cm, 80);
	feed(b, 2, SONAR_RAW_ECHO, ticks_of_cm(80), 400);
	feed(b, 2, SONAR_RAW_ECHO, ticks_of_cm(80), 500);
	feed(b, 2, SONAR_RAW_ECHO, ticks_of_cm(12), 550);
	CHECK_EQ(b->r[2].cm, 80);
	CHECK_EQ(b->raw_cm[2], 12);
	/* Beside a lost echo two echoes are left, and the nearer one is the reading: the safe
	 * side, as a near one may be real. */
	feed(b, 2, SONAR_RAW_NO_ECHO, b->echo_ticks[2], 560);
	CHECK_EQ(b->r[2].cm, 12);
	/* A real change shows at its second reading, not at its first. */
	feed(b, 2, SONAR_RAW_ECHO, ticks_of_cm(80), 600);
	feed(b, 2, SONAR_RAW_ECHO, ticks_of_cm(80), 700);
	feed(b, 2, SONAR_RAW_ECHO, ticks_of_cm(40), 800);
	CHECK_EQ(b->r[2].cm, 80);
	feed(b, 2, SONAR_RAW_ECHO, ticks_of_cm(40), 900);
	CHECK_EQ(b->r[2].cm, 40);
	CHECK_EQ(b->r[2].t_ms, 900);
	CHECK_EQ(b->r[2].state, SONAR_STATE_OK);
}

TEST(test_sonar_filter_length_one_and_at_most_the_windows)
{
	sonar_params_t p;
	sonar_params_default(&p);
	p.filter_len = 1;
	sonar_bank_t *b = fresh_bank(&p);
	feed(b, 0, SONAR_RAW_ECHO, ticks_of_cm(55), 1);
	CHECK_EQ(b->r[0].state, SONAR_STATE_OK);
	CHECK_EQ(b->r[0].cm, 55);
	/* The windows hold SONAR_FILTER_LEN readings: a longer filter is refused, and changes
	 * nothing. (Five is tested with windows of five in test_sonar_filter5.c.) */
	p.filter_len = 5;
	uint16_t before = b->r[0].cm;
	CHECK_EQ(sonar_bank_init(b, &p), SONAR_FILTER_LEN >= 5 ? SONAR_OK : SONAR_ERR_FILTER);
	if (SONAR_FILTER_LEN < 5)
		CHECK_EQ(b->r[0].cm, before);
	CHECK_EQ(sizeof b->win[0], SONAR_FILTER_LEN * sizeof(uint16_t));
}

TEST(test_sonar_nothing_within_range_reads_no_echo_and_max)
{
	sonar_bank_t *b = fresh_bank(NULL);
	for (int k = 0; k < 3; k++)
		feed(b, 4, SONAR_RAW_NO_ECHO, b->echo_ticks[4], (uint32_t)k);
	CHECK_EQ(b->r[4].state, SONAR_STATE_OK);
	CHECK_EQ(b->no_echo, 1u << 4);
	CHECK_EQ(b->r[4].cm, 300);
	CHECK_EQ(b->r[4].last, SONAR_RAW_NO_ECHO);
	/* A window cut short (late rise in cold air) says how far it listened: 290.9 -> 290. */
	feed(b, 4, SONAR_RAW_NO_ECHO, ticks_of_cm(290.9), 3);
	CHECK_EQ(b->raw_cm[4], 290);
	/* An echo ending right at the timeout is clamped to max range. */
	feed(b, 3, SONAR_RAW_ECHO, ticks_of_cm(300.7), 0);
	CHECK_EQ(b->raw_cm[3], 301);
	feed(b, 3, SONAR_RAW_ECHO, ticks_of_cm(300.7), 1);
	feed(b, 3, SONAR_RAW_ECHO, ticks_of_cm(300.7), 2);
	CHECK_EQ(b->r[3].cm, 300);
	CHECK_EQ(b->no_echo, 1u << 4); /* an echo, however far */
}

TEST(test_sonar_echoes_under_2_cm_read_as_2_cm)
{
	sonar_bank_t *b = fresh_bank(NULL);
	for (int k = 0; k < 3; k++)
		feed(b, 0, SONAR_RAW_ECHO, ticks_of_cm(30), (uint32_t)k);
	CHECK_EQ(b->r[0].cm, 30);
	/* Closer than the module ranges: something at the sensor, not nothing. One such echo
	 * is outvoted like any spike; two of three are the reading. */
	CHECK_EQ(feed(b, 0, SONAR_RAW_ECHO, ticks_of_cm(1.4), 9), 1); /* rounds to 1 cm */
	CHECK_EQ(b->too_close, 1);
	CHECK_EQ(b->r[0].cm, 30);
	CHECK_EQ(feed(b, 0, SONAR_RAW_ECHO, 0, 10), 1);
	CHECK_EQ(b->too_close, 2);
	CHECK_EQ(b->r[0].cm, SONAR_MIN_CM);
	CHECK_EQ(b->r[0].t_ms, 10);
	CHECK_EQ(b->r[0].state, SONAR_STATE_OK);
	CHECK_EQ(b->no_echo, 0);
	/* 1.6 cm rounds to 2: an ordinary echo. */
	feed(b, 0, SONAR_RAW_ECHO, ticks_of_cm(1.6), 11);
	CHECK_EQ(b->too_close, 2);
	CHECK_EQ(b->raw_cm[0], 2);
}

/* The case: a wall 3-8 cm away, two lost echoes of three. The old median (lost echoes
 * as max range) read 300 cm; the median of the echoes reads the wall. */
TEST(test_sonar_lost_echoes_never_hide_a_wall)
{
	sonar_bank_t *b = fresh_bank(NULL);
	static const double wall_cm[] = { 8, 7, 6, 5, 4, 3 };
	/* lost, lost, echo, lost, lost, echo ... */
	for (int k = 0; k < 6; k++) {
		if (k % 3 == 2)
			feed(b, 2, SONAR_RAW_ECHO, ticks_of_cm(wall_cm[k]), (uint32_t)k * 100);
		else
			feed(b, 2, SONAR_RAW_NO_ECHO, b->echo_ticks[2], (uint32_t)k * 100);
		if (k >= 2) {
			CHECK_EQ(b->r[2].state, SONAR_STATE_OK);
			CHECK_MSG(!(b->no_echo & 0x04), "reading %d: the wall is hidden", k);
			CHECK_MSG(b->r[2].cm <= 6, "reading %d: %u cm", k, b->r[2].cm);
		}
	}
	/* Only a window without any echo reads no echo, with how far it listened. */
	for (int k = 0; k < 3; k++)
		feed(b, 2, SONAR_RAW_NO_ECHO, b->echo_ticks[2], 600u + 100u * (uint32_t)k);
	CHECK(b->no_echo & 0x04);
	CHECK_EQ(b->r[2].cm, 300);
	/* Two echoes of three: the nearer one (the window's lower middle). */
	feed(b, 2, SONAR_RAW_ECHO, ticks_of_cm(90), 900);
	feed(b, 2, SONAR_RAW_ECHO, ticks_of_cm(80), 1000);
	CHECK(!(b->no_echo & 0x04));
	CHECK_EQ(b->r[2].cm, 80);
	CHECK_EQ(b->no_echo, 0);
}

TEST(test_sonar_dead_sensor_is_never_open_space)
{
	sonar_bank_t *b = fresh_bank(NULL);
	/* Dead from boot: a fault at once, no range, no age. */
	CHECK_EQ(feed(b, 3, SONAR_RAW_DEAD, 0, 5), 1u << 3);
	CHECK_EQ(b->r[3].state, SONAR_STATE_DEAD);
	CHECK_EQ(b->r[3].cm, 0);
	CHECK_EQ(b->r[3].last, SONAR_RAW_DEAD);
	CHECK_EQ(sonar_age_ms(b, 3, 100), UINT32_MAX);
	CHECK_EQ(b->faults[3], 1);
	/* Retried each scan: stays dead. */
	for (int k = 0; k < 10; k++)
		feed(b, 3, SONAR_RAW_DEAD, 0, 105 + 100u * (uint32_t)k);
	CHECK_EQ(b->r[3].state, SONAR_STATE_DEAD);
	CHECK_EQ(b->faults[3], 11);
}

TEST(test_sonar_fault_then_recovery_needs_a_full_window)
{
	sonar_bank_t *b = fresh_bank(NULL);
	for (int k = 0; k < 3; k++)
		feed(b, 1, SONAR_RAW_ECHO, ticks_of_cm(120), (uint32_t)k * 100);
	CHECK_EQ(b->r[1].state, SONAR_STATE_OK);
	/* Unplugged: DEAD at the first missed rise; the last range is kept, ageing. */
	feed(b, 1, SONAR_RAW_DEAD, 0, 300);
	CHECK_EQ(b->r[1].state, SONAR_STATE_DEAD);
	CHECK_EQ(b->r[1].cm, 120);
	CHECK_EQ(b->r[1].t_ms, 200);
	/* Plugged back: two good readings are not enough, the third publishes their median. */
	feed(b, 1, SONAR_RAW_ECHO, ticks_of_cm(60), 400);
	feed(b, 1, SONAR_RAW_ECHO, ticks_of_cm(61), 500);
	CHECK_EQ(b->r[1].state, SONAR_STATE_DEAD);
	CHECK_EQ(b->r[1].cm, 120);
	feed(b, 1, SONAR_RAW_ECHO, ticks_of_cm(59), 600);
	CHECK_EQ(b->r[1].state, SONAR_STATE_OK);
	CHECK_EQ(b->r[1].cm, 60); /* no pre-fault value in the median */
	CHECK_EQ(b->r[1].t_ms, 600);
	/* Stuck: the same, with its own state; a fault in mid-recovery restarts the count. */
	feed(b, 1, SONAR_RAW_STUCK, 0, 700);
	CHECK_EQ(b->r[1].state, SONAR_STATE_STUCK);
	CHECK_EQ(b->r[1].last, SONAR_RAW_STUCK);
	feed(b, 1, SONAR_RAW_ECHO, ticks_of_cm(60), 800);
	feed(b, 1, SONAR_RAW_ECHO, ticks_of_cm(60), 900);
	feed(b, 1, SONAR_RAW_STUCK, 0, 1000);
	feed(b, 1, SONAR_RAW_ECHO, ticks_of_cm(60), 1100);
	feed(b, 1, SONAR_RAW_ECHO, ticks_of_cm(60), 1200);
	CHECK_EQ(b->r[1].state, SONAR_STATE_STUCK);
	feed(b, 1, SONAR_RAW_ECHO, ticks_of_cm(60), 1300);
	CHECK_EQ(b->r[1].state, SONAR_STATE_OK);
	CHECK_EQ(b->faults[1], 3);
	/* A too-short echo and a lost one are results of a working sensor: they count. */
	feed(b, 1, SONAR_RAW_DEAD, 0, 1400);
	feed(b, 1, SONAR_RAW_ECHO, ticks_of_cm(60), 1500);
	feed(b, 1, SONAR_RAW_ECHO, 10, 1600);
	CHECK_EQ(b->r[1].state, SONAR_STATE_DEAD);
	feed(b, 1, SONAR_RAW_NO_ECHO, b->echo_ticks[1], 1700);
	CHECK_EQ(b->r[1].state, SONAR_STATE_OK);
	CHECK_EQ(b->r[1].cm, SONAR_MIN_CM); /* echoes 60 and 2: the nearer */
}

TEST(test_sonar_unknown_results_are_safe)
{
	sonar_bank_t *b = fresh_bank(NULL);
	for (int k = 0; k < 3; k++)
		feed(b, 0, SONAR_RAW_ECHO, ticks_of_cm(70), (uint32_t)k);
	CHECK_EQ(feed(b, 0, 9, 1234, 4), 1); /* unknown kind: as dead */
	CHECK_EQ(b->r[0].state, SONAR_STATE_DEAD);
	sonar_raw_t r = { .t_ms = 0, .ticks = 100, .sensor = ROBOT_SONAR_COUNT, .pos = 0, .kind = 0 };
	CHECK_EQ(sonar_bank_feed(b, &r), 0); /* no such sensor: ignored */
	CHECK_EQ(sonar_age_ms(b, ROBOT_SONAR_COUNT, 0), UINT32_MAX);
	r.sensor = 255;
	CHECK_EQ(sonar_bank_feed(b, &r), 0);
}

TEST(test_sonar_counts_scans_at_the_end_of_the_order)
{
	sonar_params_t p;
	sonar_params_default(&p);
	static const uint8_t front[] = { 2, 1, 0, 2, 3, 4 };
	memcpy(p.order, front, sizeof front);
	p.order_len = sizeof front;
	sonar_bank_t *b = fresh_bank(&p);
	CHECK_EQ(sonar_scan_us(b), 120000);
	for (int scan = 0; scan < 3; scan++)
		for (uint8_t k = 0; k < p.order_len; k++) {
			CHECK_EQ(b->scans, scan);
			sonar_raw_t r = {
				.t_ms = 0, .ticks = 2000, .sensor = front[k], .pos = k, .kind = SONAR_RAW_ECHO
			};
			sonar_bank_feed(b, &r);
		}
	CHECK_EQ(b->scans, 3);
	/* Sensor 2 twice a scan: its window filled first. */
	CHECK_EQ(b->r[2].state, SONAR_STATE_OK);
}

TEST(test_sonar_age_survives_clock_wrap)
{
	sonar_bank_t *b = fresh_bank(NULL);
	for (int k = 0; k < 3; k++)
		feed(b, 2, SONAR_RAW_ECHO, ticks_of_cm(90), UINT32_MAX - 5);
	CHECK_EQ(sonar_age_ms(b, 2, 10), 16);
}

static sonar_err_t init_with(void (*edit)(sonar_params_t *))
{
	sonar_params_t p;
	sonar_bank_t b;
	sonar_params_default(&p);
	edit(&p);
	return sonar_bank_init(&b, &p);
}

/* Hand layout: one edit a line, named for the rule it breaks (clang-format: four lines each). */
/* clang-format off */
static void order_missing(sonar_params_t *p) { p->order[4] = 3; }
static void order_bad_index(sonar_params_t *p) { p->order[0] = ROBOT_SONAR_COUNT; }
static void order_empty(sonar_params_t *p) { p->order_len = 0; }
static void order_too_long(sonar_params_t *p) { p->order_len = SONAR_ORDER_MAX + 1; }
static void range_too_short(sonar_params_t *p) { p->max_cm[1] = SONAR_MIN_CM; }
static void range_too_long(sonar_params_t *p) { p->max_cm[1] = SONAR_MAX_CM_LIMIT + 1; }
static void slot_too_short(sonar_params_t *p) { p->slot_us[2] = 19000; }
static void slot_too_long(sonar_params_t *p) { p->slot_us[2] = SONAR_SLOT_US_LIMIT + 1; }
static void trig_too_short(sonar_params_t *p) { p->trig_us = 9; }
static void rise_too_short(sonar_params_t *p) { p->rise_timeout_us = SONAR_RISE_TIMEOUT_US_MIN - 1; }
static void filter_even(sonar_params_t *p) { p->filter_len = 2; }
static void too_cold(sonar_params_t *p) { p->temperature_dC = SONAR_TEMP_MIN_DC - 1; }
/* clang-format on */
/* Short slots and short ranges: a 25 ms scan would retrigger a sensor within its 38 ms
 * no-echo hold. */
static void revisit_too_soon(sonar_params_t *p)
{
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++) {
		p->max_cm[i] = 30;
		p->slot_us[i] = 5000;
	}
}
/* Centre sensor every other slot of 20 ms: 40 ms between its triggers, just allowed. */
static void front_every_other(sonar_params_t *p)
{
	static const uint8_t o[] = { 2, 0, 2, 1, 2, 3, 2, 4 };
	memcpy(p->order, o, sizeof o);
	p->order_len = sizeof o;
}
static void front_every_other_fast(sonar_params_t *p)
{
	front_every_other(p);
	p->slot_us[0] = p->slot_us[1] = p->slot_us[3] = p->slot_us[4] = 19000;
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++)
		p->max_cm[i] = 250;
}
static void per_sensor_ranges(sonar_params_t *p)
{
	/* Flanks to 150 cm in 12 ms slots, front three to 300 cm: a 84 ms scan. */
	p->max_cm[0] = p->max_cm[4] = 150;
	p->slot_us[0] = p->slot_us[4] = 12000;
	p->slot_us[2] = 20000;
	p->slot_us[1] = p->slot_us[3] = 20000;
}

TEST(test_sonar_params_are_checked)
{
	CHECK_EQ(init_with(order_missing), SONAR_ERR_ORDER);
	CHECK_EQ(init_with(order_bad_index), SONAR_ERR_ORDER);
	CHECK_EQ(init_with(order_empty), SONAR_ERR_ORDER);
	CHECK_EQ(init_with(order_too_long), SONAR_ERR_ORDER);
	CHECK_EQ(init_with(range_too_short), SONAR_ERR_RANGE);
	CHECK_EQ(init_with(range_too_long), SONAR_ERR_RANGE);
	CHECK_EQ(init_with(slot_too_short), SONAR_ERR_SLOT);
	CHECK_EQ(init_with(slot_too_long), SONAR_ERR_SLOT);
	CHECK_EQ(init_with(trig_too_short), SONAR_ERR_TIMING);
	CHECK_EQ(init_with(rise_too_short), SONAR_ERR_TIMING);
	CHECK_EQ(init_with(filter_even), SONAR_ERR_FILTER);
	CHECK_EQ(init_with(too_cold), SONAR_ERR_TEMPERATURE);
	CHECK_EQ(init_with(revisit_too_soon), SONAR_ERR_REVISIT);
	CHECK_EQ(init_with(front_every_other), SONAR_OK);
	CHECK_EQ(init_with(front_every_other_fast), SONAR_ERR_REVISIT); /* 2 x 19 ms < 40 */
	CHECK_EQ(init_with(per_sensor_ranges), SONAR_OK);
	sonar_params_t p;
	sonar_params_default(&p);
	per_sensor_ranges(&p);
	sonar_bank_t *b = fresh_bank(&p);
	CHECK_EQ(sonar_scan_us(b), 84000);
	CHECK_NEAR(b->echo_ticks[0], 150.5 * TICKS_PER_CM_REF, 1);
}

TEST(test_sonar_bank_init_resets_everything)
{
	sonar_bank_t *b = fresh_bank(NULL);
	for (int k = 0; k < 3; k++)
		feed(b, 0, SONAR_RAW_ECHO, ticks_of_cm(70), (uint32_t)k);
	feed(b, 1, SONAR_RAW_DEAD, 0, 0);
	b = fresh_bank(NULL);
	for (uint8_t i = 0; i < ROBOT_SONAR_COUNT; i++) {
		CHECK_EQ(b->r[i].state, SONAR_STATE_NO_DATA);
		CHECK_EQ(b->r[i].cm, 0);
		CHECK_EQ(b->faults[i], 0);
		CHECK_EQ(b->win_n[i], 0);
	}
	CHECK_EQ(b->scans, 0);
}

/* The readings a mover watch compares (sonar_recent_cm(): approach.h), newest first. */
TEST(test_sonar_recent_readings_newest_first)
{
	sonar_bank_t *b = fresh_bank(NULL);
	CHECK_EQ(sonar_recent_cm(b, 2, 0), 0);
	static const uint16_t cm[] = { 150, 144, 139, 133, 128 };
	for (int k = 0; k < 5; k++) {
		feed(b, 2, SONAR_RAW_ECHO, ticks_of_cm(cm[k]), 10 + 100u * (uint32_t)k);
		/* The newest is cm[k], the one before cm[k - 1], ... as far as the window holds. */
		for (int j = 0; j < SONAR_FILTER_LEN; j++)
			CHECK_EQ(sonar_recent_cm(b, 2, (uint8_t)j),
			         j <= k && j < b->p.filter_len ? cm[k - j] : 0);
	}
	/* An echo under the minimum reads as the minimum (something at the sensor, not nothing);
	 * a lost echo is the range listened to. */
	feed(b, 2, SONAR_RAW_ECHO, ticks_of_cm(1), 510);
	CHECK_EQ(sonar_recent_cm(b, 2, 0), SONAR_MIN_CM);
	CHECK_EQ(sonar_recent_cm(b, 2, 1), 128);
	feed(b, 2, SONAR_RAW_NO_ECHO, ticks_of_cm(SONAR_MAX_CM + 0.5), 610);
	CHECK_EQ(sonar_recent_cm(b, 2, 0), SONAR_MAX_CM);
	CHECK_EQ(sonar_recent_cm(b, 2, 1), SONAR_MIN_CM);
	/* A fault empties the window; other sensors and bad indices have nothing. */
	feed(b, 2, SONAR_RAW_DEAD, 0, 710);
	CHECK_EQ(sonar_recent_cm(b, 2, 0), 0);
	CHECK_EQ(sonar_recent_cm(b, 1, 0), 0);
	CHECK_EQ(sonar_recent_cm(b, ROBOT_SONAR_COUNT, 0), 0);
	CHECK_EQ(sonar_recent_cm(b, 2, 200), 0);
}
