/*
 * Host tests of the simulated GP2Y0A21YK0F (sim/parts/gp2y0a21.c) against the datasheet:
 * its curve, fold-back and floor, its measurement period, its noise and spikes, power-on
 * and faults; and the firmware's table (src/ir/ir.c) reading the part through simavr's ADC
 * scaling. No firmware runs: the test starts conversions at the ADC's trigger IRQ and reads
 * what the part drives on the channel's input IRQ, moving time through the cycle timers.
 */
#include <math.h>
#include <string.h>

#include <avr_adc.h>
#include <sim_avr.h>
#include <sim_cycle_timers.h>

#include "ir.h"
#include "parts/gp2y0a21.h"
#include "simboard.h"
#include "testlib.h"

#define F     16000000u
#define MS(x) ((avr_cycle_count_t)llround((x) * (F / 1e3)))

typedef struct {
	avr_t *avr;
	gp2y0a21_t part;
	double range_cm;  /* what the part's beam sees */
	uint32_t last_mv; /* what the last conversion read */
	int reads;
} bench_t;

static double fixed_range(void *ctx, const gp2y0a21_t *part)
{
	(void)part;
	return ((bench_t *)ctx)->range_cm;
}

static void on_input(struct avr_irq_t *irq, uint32_t value, void *param)
{
	(void)irq;
	bench_t *b = param;
	b->last_mv = value;
	b->reads++;
}

static bench_t *bench(int channel, uint64_t seed)
{
	static bench_t b;
	static avr_t *avr;
	if (!avr) {
		avr = simboard_bare_mcu();
	}
	avr_cycle_timer_reset(avr);
	avr->cycle = 1000;
	/* A fresh IRQ chain each time: drop the notifies of the previous bench's part. */
	for (int i = 0; i < ADC_IRQ_COUNT; i++) {
		avr_irq_t *q = avr_io_getirq(avr, AVR_IOCTL_ADC_GETIRQ, i);
		avr_irq_unregister_notify(q, on_input, &b);
	}
	memset(&b, 0, sizeof b);
	b.avr = avr;
	b.range_cm = GP2Y0A21_NO_TARGET;
	gp2y0a21_init(avr, &b.part, 0, channel, seed);
	gp2y0a21_set_range_fn(&b.part, fixed_range, &b);
	avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_ADC_GETIRQ, ADC_IRQ_ADC0 + channel),
	                        on_input, &b);
	return &b;
}

static void run_ms(bench_t *b, double ms)
{
	simboard_advance_timers(b->avr, b->avr->cycle + MS(ms));
}

/* One conversion of channel ch starts now, as ADSC would start it: returns the mV read. */
static int convert(bench_t *b, int ch)
{
	union {
		avr_adc_mux_t mux;
		uint32_t v;
	} e = { .mux = { .kind = ADC_MUX_SINGLE, .src = (unsigned)ch } };
	int before = b->reads;
	avr_raise_irq(avr_io_getirq(b->avr, AVR_IOCTL_ADC_GETIRQ, ADC_IRQ_OUT_TRIGGER), e.v);
	return b->reads > before ? (int)b->last_mv : -1;
}

/* The 8-bit code the firmware reads for mV, as simavr 1.6's ADC computes it (10 bits of
 * mV * 1023 / Vref, internal 2.56 V, left-adjusted, ADCH). */
static uint8_t simavr_code(uint32_t mv)
{
	uint32_t r = mv * 0x3ffu / 2560u;
	return (uint8_t)((r > 0x3ffu ? 0x3ffu : r) >> 2);
}

TEST(test_gp2y0a21_curve_matches_the_datasheet)
{
	/* The datasheet: 0.4 V (0.25-0.55) at 80 cm, 1.9 V (1.65-2.15) more at 10 cm; its
	 * figure: about 1.3 V at 20 cm and 0.9 V at 30 cm, a peak a little above 3 V near 6 cm. */
	CHECK_NEAR(gp2y0a21_curve_mv(80), 400, 5);
	CHECK_NEAR(gp2y0a21_curve_mv(10) - gp2y0a21_curve_mv(80), 1900, 10);
	CHECK_NEAR(gp2y0a21_curve_mv(20), 1300, 10);
	CHECK_NEAR(gp2y0a21_curve_mv(30), 920, 10);
	CHECK_NEAR(gp2y0a21_curve_mv(GP2Y0A21_PEAK_CM), 3180, 10);
	/* Falling from the peak to the floor; rising from contact to the peak (fold-back). */
	for (double d = GP2Y0A21_PEAK_CM; d < 300; d += 0.5)
		CHECK(gp2y0a21_curve_mv(d + 0.5) <= gp2y0a21_curve_mv(d));
	for (double d = 0; d < GP2Y0A21_PEAK_CM; d += 0.5)
		CHECK(gp2y0a21_curve_mv(d + 0.5) > gp2y0a21_curve_mv(d));
	CHECK_NEAR(gp2y0a21_curve_mv(0), GP2Y0A21_CONTACT_MV, 1);
	/* Fold-back: 2 cm reads like 15-30 cm, 1 cm like 30-50 cm. */
	CHECK(gp2y0a21_curve_mv(2) > gp2y0a21_curve_mv(30) &&
	      gp2y0a21_curve_mv(2) < gp2y0a21_curve_mv(15));
	CHECK(gp2y0a21_curve_mv(1) > gp2y0a21_curve_mv(50) &&
	      gp2y0a21_curve_mv(1) < gp2y0a21_curve_mv(30));
	/* Nothing in the beam, or far: the floor, above the firmware's "unplugged" level. */
	CHECK_EQ(gp2y0a21_curve_mv(GP2Y0A21_NO_TARGET), GP2Y0A21_FLOOR_MV);
	CHECK_EQ(gp2y0a21_curve_mv(500), GP2Y0A21_FLOOR_MV);
	CHECK(simavr_code((uint32_t)GP2Y0A21_FLOOR_MV) > IR_FLOOR_CODE);
}

TEST(test_gp2y0a21_firmware_table_reads_the_part)
{
	/* The typical part through simavr's ADC and the firmware's default table: every
	 * distance of the rated range within 2 cm (one code is up to 1.7 cm at 80 cm), beyond
	 * 80 cm "nothing", nearer than 10 cm "near". */
	for (double d = IR_MIN_CM; d <= IR_MAX_CM; d += 0.5) {
		uint8_t cm = ir_cm_from_code(simavr_code((uint32_t)lround(gp2y0a21_curve_mv(d))));
		CHECK_MSG(fabs(cm - d) <= 2.0 || (d > 79 && cm == IR_CM_FAR), "%.1f cm reads %u", d, cm);
	}
	for (double d = 85; d <= 400; d += 5)
		CHECK_EQ(ir_cm_from_code(simavr_code((uint32_t)lround(gp2y0a21_curve_mv(d)))), IR_CM_FAR);
	for (double d = 7; d < 9.5; d += 0.5)
		CHECK_EQ(ir_cm_from_code(simavr_code((uint32_t)lround(gp2y0a21_curve_mv(d)))), IR_NEAR_CM);
}

TEST(test_gp2y0a21_calibrated_part_reads_true)
{
	/* A part at the datasheet's limits: calibrated from its codes at 80 and 20 cm (the
	 * README's procedure), the firmware reads it within 2.5 cm over 15..70 cm. */
	static const double v80[] = { 250, 550, 320, 480 }, gain[] = { 0.87, 1.13, 1.13, 0.87 };
	for (int k = 0; k < 4; k++) {
		bench_t *b = bench(1, 7);
		gp2y0a21_set_spread(&b->part, v80[k], gain[k], GP2Y0A21_PERIOD_MS);
		uint8_t c[2];
		const double at[2] = { 80, 20 };
		for (int j = 0; j < 2; j++) {
			b->range_cm = at[j];
			run_ms(b, 50);
			c[j] = simavr_code((uint32_t)convert(b, 1));
		}
		uint8_t cal_v80 = c[0];
		/* gain: the typical swing from 80 to 20 cm (codes 40 to 130) over this part's */
		long g = lround(128.0 * (130 - 40) / (double)(c[1] - c[0]));
		CHECK(g >= IR_CAL_GAIN_MIN && g <= IR_CAL_GAIN_MAX);
		for (double d = 15; d <= 70; d += 5) {
			b->range_cm = d;
			run_ms(b, 50);
			uint8_t code = simavr_code((uint32_t)convert(b, 1));
			uint8_t cm = ir_cm_from_code(ir_code_calibrated(code, cal_v80, (uint8_t)g));
			CHECK_MSG(fabs(cm - d) <= 2.5, "part %d: %.0f cm reads %u", k, d, cm);
		}
	}
}

TEST(test_gp2y0a21_measures_once_a_period_and_holds)
{
	bench_t *b = bench(2, 1);
	CHECK_EQ(convert(b, 2), 0);  /* power-on: no value yet */
	CHECK_EQ(convert(b, 3), -1); /* another channel: not this part */
	b->range_cm = 30;
	run_ms(b, GP2Y0A21_PERIOD_MS + 1);
	CHECK_EQ(b->part.measurements, 1);
	CHECK_NEAR(convert(b, 2), gp2y0a21_curve_mv(30), 1);
	/* The object moves: the output holds until the next measurement. */
	b->range_cm = 60;
	run_ms(b, 10);
	CHECK_NEAR(convert(b, 2), gp2y0a21_curve_mv(30), 1);
	run_ms(b, GP2Y0A21_PERIOD_MS);
	CHECK_NEAR(convert(b, 2), gp2y0a21_curve_mv(60), 1);
	/* Over ten seconds: one measurement each 38.3 ms (± the jitter). */
	unsigned m0 = b->part.measurements;
	avr_cycle_count_t c0 = b->part.last_measure_cycle;
	run_ms(b, 10000);
	unsigned n = b->part.measurements - m0;
	double mean_ms = (double)(b->part.last_measure_cycle - c0) / (F / 1e3) / n;
	CHECK_NEAR(mean_ms, GP2Y0A21_PERIOD_MS, 0.1);
}

TEST(test_gp2y0a21_periods_spread_as_the_datasheet)
{
	double lo = 1e9, hi = 0;
	for (uint64_t seed = 1; seed <= 200; seed++) {
		bench_t *b = bench(0, seed);
		gp2y0a21_draw_spread(&b->part, 1.0);
		const gp2y0a21_t *p = &b->part;
		CHECK(p->period_ms >= GP2Y0A21_PERIOD_MS - GP2Y0A21_PERIOD_SPREAD_MS &&
		      p->period_ms <= GP2Y0A21_PERIOD_MS + GP2Y0A21_PERIOD_SPREAD_MS);
		CHECK(p->v80_mv >= 250 && p->v80_mv <= 550);
		double swing = (gp2y0a21_curve_mv(10) - GP2Y0A21_V80_MV) * p->gain;
		CHECK(swing >= 1650 - 1 && swing <= 2150 + 1);
		lo = fmin(lo, p->period_ms);
		hi = fmax(hi, p->period_ms);
	}
	CHECK(lo < 31 && hi > 45); /* the whole spread is used */
}

TEST(test_gp2y0a21_noise_and_spikes)
{
	bench_t *b = bench(0, 3);
	gp2y0a21_set_noise(&b->part, 10.0, 0.05, 300.0);
	b->range_cm = 40;
	double mean = gp2y0a21_curve_mv(40), s = 0, s2 = 0;
	int n = 0, spiked = 0, conv = 0;
	for (int i = 0; i < 3000; i++) {
		run_ms(b, GP2Y0A21_PERIOD_MS);
		unsigned sp = b->part.spikes;
		double v = convert(b, 0);
		conv++;
		if (b->part.spikes != sp) {
			spiked++;
			double dv = fabs(v - b->part.out_mv);
			CHECK(dv >= 0.25 * 300.0 - 1 && dv <= 300.0 + 1);
			continue;
		}
		s += v - mean;
		s2 += (v - mean) * (v - mean);
		n++;
	}
	double m = s / n, sd = sqrt(s2 / n - m * m);
	CHECK_NEAR(m, 0, 1.0);
	CHECK_NEAR(sd, 10.0, 1.0);
	CHECK_NEAR((double)spiked / conv, 0.05, 0.015);
}

TEST(test_gp2y0a21_faults)
{
	bench_t *b = bench(0, 5);
	b->range_cm = 25;
	run_ms(b, 100);
	double v = convert(b, 0);
	CHECK_NEAR(v, gp2y0a21_curve_mv(25), 1);
	gp2y0a21_set_mode(&b->part, GP2Y0A21_STUCK);
	b->range_cm = 70;
	run_ms(b, 500);
	CHECK_EQ(convert(b, 0), v); /* frozen */
	gp2y0a21_set_mode(&b->part, GP2Y0A21_UNPLUGGED);
	CHECK_EQ(convert(b, 0), 0);
	gp2y0a21_set_mode(&b->part, GP2Y0A21_NORMAL);
	run_ms(b, 100);
	CHECK_NEAR(convert(b, 0), gp2y0a21_curve_mv(70), 1);
	/* After an MCU reset (every cycle timer dropped) the part measures again once re-armed. */
	avr_cycle_timer_reset(b->avr);
	unsigned m = b->part.measurements;
	run_ms(b, 200);
	CHECK_EQ(b->part.measurements, m);
	gp2y0a21_restart(&b->part);
	run_ms(b, 200);
	CHECK(b->part.measurements >= m + 4);
}
