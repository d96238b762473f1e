/* Host tests of the sonar core (src/sonar/sonar.c) built with SONAR_FILTER_LEN 5: windows of
 * five readings, which the default build (windows of three, sized by SONAR_FILTER_LEN) cannot
 * hold. The core is compiled into this test with that setting, so its symbols replace the
 * library's; every other test uses the library's default build. */
#define SONAR_FILTER_LEN 5
#include "../../src/sonar/sonar.c"

#include <math.h>

#include "testlib.h"

#define TICKS_PER_CM_REF (SONAR_US_PER_CM_X100 * SONAR_TICKS_PER_US / 100.0)

static uint16_t ticks_of_cm(double cm)
{
	return (uint16_t)lround(cm * TICKS_PER_CM_REF);
}

static void feed_echo(sonar_bank_t *b, uint8_t sensor, double cm, uint32_t t_ms)
{
	/* pos 0xFE: no position in the order (scans are not counted here) */
	sonar_raw_t r = { .t_ms = t_ms,
		              .ticks = ticks_of_cm(cm),
		              .sensor = sensor,
		              .pos = 0xFE,
		              .kind = SONAR_RAW_ECHO };
	sonar_bank_feed(b, &r);
}

TEST(test_sonar_filter5_median_of_five_rejects_two_spikes)
{
	static sonar_bank_t b;
	sonar_params_t p;
	sonar_params_default(&p);
	CHECK_EQ(p.filter_len, 5);
	CHECK_EQ(sonar_bank_init(&b, &p), SONAR_OK);
	static const int seq[] = { 50, 250, 52, 3, 51 };
	for (int k = 0; k < 5; k++) {
		CHECK_EQ(b.r[0].state, SONAR_STATE_NO_DATA);
		feed_echo(&b, 0, seq[k], (uint32_t)k);
	}
	CHECK_EQ(b.r[0].state, SONAR_STATE_OK);
	CHECK_EQ(b.r[0].cm, 51); /* two spikes of five rejected */
	CHECK_EQ(b.r[0].t_ms, 4);
	/* The window slides: the oldest reading (50) gives way to the newest. */
	feed_echo(&b, 0, 200, 5); /* 250, 52, 3, 51, 200 */
	CHECK_EQ(b.r[0].cm, 52);
	feed_echo(&b, 0, 210, 6); /* 52, 3, 51, 200, 210 */
	CHECK_EQ(b.r[0].cm, 52);
	feed_echo(&b, 0, 220, 7); /* 3, 51, 200, 210, 220 */
	CHECK_EQ(b.r[0].cm, 200);
	/* A fault empties the window: five good readings in a row before OK again. */
	sonar_raw_t dead = { .t_ms = 8, .ticks = 0, .sensor = 0, .pos = 0xFE, .kind = SONAR_RAW_DEAD };
	sonar_bank_feed(&b, &dead);
	CHECK_EQ(b.r[0].state, SONAR_STATE_DEAD);
	for (int k = 0; k < 4; k++) {
		feed_echo(&b, 0, 80, (uint32_t)(9 + k));
		CHECK_EQ(b.r[0].state, SONAR_STATE_DEAD);
	}
	feed_echo(&b, 0, 80, 13);
	CHECK_EQ(b.r[0].state, SONAR_STATE_OK);
	CHECK_EQ(b.r[0].cm, 80);
}

TEST(test_sonar_filter5_shorter_filters_fit_the_windows)
{
	static sonar_bank_t b;
	sonar_params_t p;
	sonar_params_default(&p);
	p.filter_len = 3;
	CHECK_EQ(sonar_bank_init(&b, &p), SONAR_OK);
	feed_echo(&b, 1, 100, 0);
	feed_echo(&b, 1, 300, 1);
	CHECK_EQ(b.r[1].state, SONAR_STATE_NO_DATA);
	feed_echo(&b, 1, 102, 2);
	CHECK_EQ(b.r[1].state, SONAR_STATE_OK);
	CHECK_EQ(b.r[1].cm, 102);
	p.filter_len = 4;
	CHECK_EQ(sonar_bank_init(&b, &p), SONAR_ERR_FILTER);
}
