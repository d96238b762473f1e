/* Host tests of the infrared core (src/ir/ir.c): the curve and its calibration, the median
 * filter, the fitted/absent verdict, unplugged and stuck rangers, the fold-back latch. */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "ir.h"
#include "testlib.h"

static const uint8_t curve_code[] = IR_CURVE_CODES;
static const uint8_t curve_cm[] = IR_CURVE_CM;

/* The datasheet's typical curve as the inverse law of ir_config.h, in codes (10 mV). */
static double law_code(double cm)
{
	return 100.0 * (27.79 / (cm + 2.42) + 0.063);
}

static double law_cm(double code)
{
	return 27.79 / (code / 100.0 - 0.063) - 2.42;
}

/* One burst: every ranger sampled once, the same code for all (or codes[] when given). */
static void burst(ir_bank_t *b, const uint8_t *codes, uint8_t same)
{
	for (uint8_t k = 0; k < IR_COUNT; k++)
		ir_bank_store(b, k, codes ? codes[k] : same);
	ir_bank_burst_done(b);
}

/* n steps of the main loop: a burst, then the update at the heading. */
static void steps(ir_bank_t *b, int n, uint8_t code, int16_t heading, uint8_t near_mask)
{
	for (int i = 0; i < n; i++) {
		burst(b, NULL, code);
		ir_bank_update(b, heading, near_mask);
	}
}

static ir_bank_t *fitted_bank(uint8_t code)
{
	static ir_bank_t b;
	ir_bank_init(&b);
	steps(&b, 3, code, 0, 0);
	CHECK_EQ(b.verdict, IR_BANK_PRESENT);
	return &b;
}

TEST(test_ir_curve_table_is_usable)
{
	CHECK_EQ(sizeof curve_code, IR_CURVE_POINTS);
	CHECK_EQ(curve_cm[0], IR_MIN_CM);
	CHECK_EQ(curve_cm[IR_CURVE_POINTS - 1], IR_MAX_CM);
	CHECK_EQ(curve_code[IR_CURVE_POINTS - 1], IR_CAL_V80_DEFAULT);
	for (int k = 0; k + 1 < IR_CURVE_POINTS; k++) {
		CHECK(curve_code[k] > curve_code[k + 1]);
		CHECK(curve_cm[k] < curve_cm[k + 1]);
	}
	/* The points are the law's, within 1 code (10 mV). */
	for (int k = 0; k < IR_CURVE_POINTS; k++)
		CHECK_NEAR(curve_code[k], law_code(curve_cm[k]), 1.0);
	/* The datasheet's own figures: 0.4 V at 80 cm, 1.9 V more at 10 cm, 1.3 V at 20 cm. */
	CHECK_NEAR(law_code(80), 40, 0.5);
	CHECK_NEAR(law_code(10) - law_code(80), 190, 1.0);
	CHECK_NEAR(law_code(20), 130, 1.0);
}

TEST(test_ir_cm_from_code_follows_the_curve)
{
	/* A code is read at its middle (the ADC truncates): code c stands for c + 0.5. */
	for (int k = 1; k < IR_CURVE_POINTS; k++)
		CHECK(ir_cm_from_code(curve_code[k]) <= curve_cm[k] &&
		      ir_cm_from_code(curve_code[k]) >= curve_cm[k] - 1);
	uint8_t last = IR_NEAR_CM;
	for (int code = 255; code >= 0; code--) {
		uint8_t cm = ir_cm_from_code((uint8_t)code);
		if (code >= curve_code[0]) {
			CHECK_EQ(cm, IR_NEAR_CM);
		} else if (code < curve_code[IR_CURVE_POINTS - 1]) {
			CHECK_EQ(cm, IR_CM_FAR);
		} else {
			CHECK(cm >= IR_MIN_CM && cm <= IR_MAX_CM);
			/* within 1.3 cm of the law (0.8 of interpolation, 0.5 of rounding) */
			CHECK_NEAR(cm, law_cm(code + 0.5), 1.3);
		}
		CHECK(cm >= last); /* falling codes: never nearer */
		last = cm;
	}
}

TEST(test_ir_calibration_maps_a_part_onto_the_typical_curve)
{
	/* Defaults: the identity. */
	for (int c = 0; c < 256; c++)
		CHECK_EQ(ir_code_calibrated((uint8_t)c, IR_CAL_V80_DEFAULT, IR_CAL_GAIN_DEFAULT), c);
	/* A part at the datasheet's low end: 0.25 V at 80 cm and 1.65 V more at 10 cm. Its
	 * calibration: v80 = 25, gain = 190 / 165 (Q7: 147). Its 10, 20 and 80 cm codes read
	 * those distances. */
	uint8_t v80 = 25, gain = 147;
	uint8_t c80 = 25, c10 = 25 + 165;
	uint8_t c20 = (uint8_t)lround(25 + 165.0 * (law_code(20) - 40) / 190.0);
	CHECK_NEAR(ir_cm_from_code(ir_code_calibrated(c80, v80, gain)), 80, 1);
	CHECK_NEAR(ir_cm_from_code(ir_code_calibrated(c10, v80, gain)), 10, 1);
	CHECK_NEAR(ir_cm_from_code(ir_code_calibrated(c20, v80, gain)), 20, 1);
	/* Uncalibrated, the same part reads 20 cm as farther, and 80 cm as nothing. */
	CHECK(ir_cm_from_code(c20) > 21);
	CHECK_EQ(ir_cm_from_code(c80), IR_CM_FAR);
	/* Saturation at both ends. */
	CHECK_EQ(ir_code_calibrated(0, 70, 192), 0);
	CHECK_EQ(ir_code_calibrated(255, 20, 192), 255);

	static ir_bank_t b;
	ir_bank_init(&b);
	CHECK_EQ(ir_bank_calibrate(&b, 0, v80, gain), 1);
	CHECK_EQ(b.s[0].cal_v80, v80);
	CHECK_EQ(b.s[0].cal_gain, gain);
	CHECK_EQ(ir_bank_calibrate(&b, IR_COUNT, 40, 128), 0);
	CHECK_EQ(ir_bank_calibrate(&b, 0, IR_CAL_V80_MIN - 1, 128), 0);
	CHECK_EQ(ir_bank_calibrate(&b, 0, IR_CAL_V80_MAX + 1, 128), 0);
	CHECK_EQ(ir_bank_calibrate(&b, 0, 40, IR_CAL_GAIN_MIN - 1), 0);
	CHECK_EQ(ir_bank_calibrate(&b, 0, 40, IR_CAL_GAIN_MAX + 1), 0);
	CHECK_EQ(b.s[0].cal_v80, v80); /* refused: unchanged */
	/* The calibration applies to the bank's readings. */
	steps(&b, 3, c20, 0, 0);
	CHECK_NEAR(b.s[0].cm, 20, 1);
	if (IR_COUNT > 1)
		CHECK(b.s[1].cm > 21);
}

TEST(test_ir_median_of_three_every_order)
{
	static const uint8_t v[3][3] = { { 1, 2, 3 }, { 7, 7, 9 }, { 4, 9, 9 } };
	static const uint8_t med[3] = { 2, 7, 9 };
	static const int perm[6][3] = { { 0, 1, 2 }, { 0, 2, 1 }, { 1, 0, 2 },
		                            { 1, 2, 0 }, { 2, 0, 1 }, { 2, 1, 0 } };
	for (int s = 0; s < 3; s++)
		for (int p = 0; p < 6; p++)
			CHECK_EQ(ir_median3(v[s][perm[p][0]], v[s][perm[p][1]], v[s][perm[p][2]]), med[s]);
}

TEST(test_ir_no_reading_until_the_windows_are_full)
{
	static ir_bank_t b;
	ir_bank_init(&b);
	for (int i = 0; i < 2; i++) {
		burst(&b, NULL, 130);
		ir_bank_update(&b, 0, 0);
		CHECK_EQ(b.verdict, IR_BANK_WAIT);
		for (int k = 0; k < IR_COUNT; k++) {
			CHECK_EQ(b.s[k].state, IR_STATE_NO_DATA);
			CHECK_EQ(b.s[k].cm, IR_CM_UNUSABLE);
		}
	}
	burst(&b, NULL, 130);
	ir_bank_update(&b, 0, 0);
	CHECK_EQ(b.verdict, IR_BANK_PRESENT);
	for (int k = 0; k < IR_COUNT; k++) {
		CHECK_EQ(b.s[k].state, IR_STATE_OK);
		CHECK_EQ(b.s[k].cm, 20);
	}
	CHECK_EQ(ir_bank_fault_mask(&b), 0);
}

TEST(test_ir_median_rejects_a_single_spike)
{
	ir_bank_t *b = fitted_bank(72); /* 40 cm */
	for (int k = 0; k < IR_COUNT; k++)
		CHECK_EQ(b->s[k].cm, 40);
	/* One spiked conversion each way: no change. */
	steps(b, 1, 200, 0, 0);
	for (int k = 0; k < IR_COUNT; k++)
		CHECK_EQ(b->s[k].cm, 40);
	steps(b, 1, 72, 0, 0);
	steps(b, 1, 15, 0, 0); /* a dip toward the floor */
	for (int k = 0; k < IR_COUNT; k++) {
		CHECK_EQ(b->s[k].cm, 40);
		CHECK_EQ(b->s[k].state, IR_STATE_OK);
	}
	/* A real change (two samples of three) is taken. */
	steps(b, 2, 92, 0, 0);
	for (int k = 0; k < IR_COUNT; k++)
		CHECK_EQ(b->s[k].cm, 30);
}

TEST(test_ir_far_and_near_readings)
{
	ir_bank_t *b = fitted_bank(30); /* 0.30 V: nothing within 80 cm */
	for (int k = 0; k < IR_COUNT; k++) {
		CHECK_EQ(b->s[k].state, IR_STATE_OK);
		CHECK_EQ(b->s[k].cm, IR_CM_FAR);
	}
	CHECK_EQ(ir_bank_fault_mask(b), 0);
	steps(b, 3, 255, 0, 0); /* clipped: nearer than 10 cm */
	for (int k = 0; k < IR_COUNT; k++)
		CHECK_EQ(b->s[k].cm, IR_NEAR_CM);
}

TEST(test_ir_absent_bank_is_a_sonar_only_robot)
{
	static ir_bank_t b;
	ir_bank_init(&b);
	steps(&b, 3, 0, 0, 0);
	CHECK_EQ(b.verdict, IR_BANK_ABSENT);
	CHECK_EQ(ir_bank_fault_mask(&b), 0);
	/* It stays so (a floating or noisy input later is not taken for a ranger), and it never
	 * reports a reading or a fault, whatever the robot does. */
	for (int i = 0; i < 200; i++) {
		burst(&b, NULL, (uint8_t)(i & 7));
		ir_bank_update(&b, (int16_t)(i * 500), (uint8_t)i);
		CHECK_EQ(ir_bank_fault_mask(&b), 0);
		for (int k = 0; k < IR_COUNT; k++)
			CHECK_EQ(b.s[k].cm, IR_CM_UNUSABLE);
	}
	steps(&b, 3, 130, 0, 0);
	CHECK_EQ(b.verdict, IR_BANK_ABSENT);
}

TEST(test_ir_unplugged_ranger_is_a_fault_and_recovers)
{
	static ir_bank_t b;
	ir_bank_init(&b);
	uint8_t codes[IR_COUNT];
	memset(codes, 130, sizeof codes);
	codes[0] = 0; /* one input not driven at boot */
	for (int i = 0; i < 3; i++) {
		burst(&b, codes, 0);
		ir_bank_update(&b, 0, 0);
	}
	CHECK_EQ(b.verdict, IR_BANK_PRESENT);
	CHECK_EQ(b.s[0].state, IR_STATE_UNPLUGGED);
	CHECK_EQ(b.s[0].cm, IR_CM_UNUSABLE);
	CHECK_EQ(ir_bank_fault_mask(&b), 1);
	/* Plugged in: after two good samples of three it reads again. */
	codes[0] = 72;
	burst(&b, codes, 0);
	ir_bank_update(&b, 0, 0);
	CHECK_EQ(ir_bank_fault_mask(&b), 1);
	burst(&b, codes, 0);
	ir_bank_update(&b, 0, 0);
	CHECK_EQ(ir_bank_fault_mask(&b), 0);
	CHECK_EQ(b.s[0].cm, 40);
	/* Unplugged while running (input below 0.1 V): a fault at once after two samples. */
	if (IR_COUNT > 1) {
		codes[IR_COUNT - 1] = IR_FLOOR_CODE - 1;
		for (int i = 0; i < 2; i++) {
			burst(&b, codes, 0);
			ir_bank_update(&b, 0, 0);
		}
		CHECK_EQ(ir_bank_fault_mask(&b), 1u << (IR_COUNT - 1));
		CHECK_EQ(b.s[IR_COUNT - 1].cm, IR_CM_UNUSABLE);
	}
}

TEST(test_ir_stuck_output_is_found_while_turning)
{
	ir_bank_t *b = fitted_bank(92); /* 30 cm */
	/* Driving straight, a constant reading is legitimate (a wall beside the path): no
	 * verdict however long. */
	for (int i = 0; i < 2000; i++) {
		burst(b, NULL, 92);
		ir_bank_update(b, (int16_t)(i & 1 ? 100 : -100), 0);
	}
	CHECK_EQ(ir_bank_fault_mask(b), 0);
	/* Turning in place, the output does not change: stuck after 90 degrees, not before. */
	int16_t h = 0;
	int turned = 0;
	while (ir_bank_fault_mask(b) == 0 && turned < 36000) {
		h = (int16_t)(h + 200);
		turned += 200;
		burst(b, NULL, 92);
		ir_bank_update(b, h, 0);
	}
	CHECK_MSG(turned >= 9000 && turned <= 9000 + 2250 + 200, "stuck after %d cdeg", turned);
	CHECK_EQ(ir_bank_fault_mask(b), (1u << IR_COUNT) - 1);
	for (int k = 0; k < IR_COUNT; k++) {
		CHECK_EQ(b->s[k].state, IR_STATE_STUCK);
		CHECK_EQ(b->s[k].cm, IR_CM_UNUSABLE);
	}
	/* It moves again: a reading once more. */
	steps(b, 2, 130, h, 0);
	CHECK_EQ(ir_bank_fault_mask(b), 0);
	CHECK_EQ(b->s[0].cm, 20);
	/* Changing readings while turning are never stuck. */
	for (int i = 0; i < 500; i++) {
		h = (int16_t)(h + 300);
		burst(b, NULL, (uint8_t)(60 + (i % 40)));
		ir_bank_update(b, h, 0);
		CHECK_EQ(ir_bank_fault_mask(b), 0);
	}
	/* Nor is open space ("nothing within 80 cm") while turning. */
	for (int i = 0; i < 500; i++) {
		h = (int16_t)(h - 300);
		burst(b, NULL, 30);
		ir_bank_update(b, h, 0);
		CHECK_EQ(ir_bank_fault_mask(b), 0);
	}
}

TEST(test_ir_stuck_high_reading_near_is_found)
{
	ir_bank_t *b = fitted_bank(255); /* output railed high: "near" */
	CHECK_EQ(b->s[0].cm, IR_NEAR_CM);
	int16_t h = 0;
	for (int i = 0; i < 60; i++) { /* 120 degrees */
		h = (int16_t)(h - 200);
		burst(b, NULL, 255);
		ir_bank_update(b, h, 0);
	}
	CHECK_EQ(b->s[0].state, IR_STATE_STUCK);
}

TEST(test_ir_fold_back_keeps_a_near_object_near)
{
	ir_bank_t *b = fitted_bank(166); /* 15 cm */
	CHECK_EQ(b->s[0].cm, 15);
	steps(b, 2, 240, 0, 0); /* nearer than 10 cm */
	CHECK_EQ(b->s[0].cm, IR_NEAR_CM);
	/* Nearer still, the output folds back and looks like 20 cm, then nothing (contact): it
	 * stays near while the robot does not turn, however long. */
	steps(b, 2, 130, 0, 0);
	CHECK_EQ(b->s[0].cm, IR_NEAR_CM);
	steps(b, 500, 30, 100, 0);
	CHECK_EQ(b->s[0].cm, IR_NEAR_CM);
	CHECK_EQ(b->s[0].state, IR_STATE_OK);
	/* Turning 22.5..45 degrees releases it (two sweep points). */
	int16_t h = 100;
	int turned = 0;
	while (b->s[0].cm == IR_NEAR_CM && turned < 18000) {
		h = (int16_t)(h + 100);
		turned += 100;
		burst(b, NULL, 30);
		ir_bank_update(b, h, 0);
	}
	CHECK(turned >= 2250 && turned <= 4500 + 100);
	CHECK_EQ(b->s[0].cm, IR_CM_FAR);
}

TEST(test_ir_fold_back_from_the_sonar_hint)
{
	ir_bank_t *b = fitted_bank(72); /* reads 40 cm ... */
	CHECK_EQ(b->s[0].cm, 40);
	steps(b, 1, 72, 0, 1); /* ... while the sonar says near */
	CHECK_EQ(b->s[0].cm, IR_NEAR_CM);
	if (IR_COUNT > 1)
		CHECK_EQ(b->s[1].cm, 40); /* the hint is per ranger */
	steps(b, 50, 72, 0, 0);       /* the hint gone: still latched */
	CHECK_EQ(b->s[0].cm, IR_NEAR_CM);
	steps(b, 1, 72, 2300, 0);
	steps(b, 1, 72, 4600, 0);
	CHECK_EQ(b->s[0].cm, 40);
}

TEST(test_ir_heading_wraps_for_the_sweep)
{
	/* Turning through +-180 degrees counts as turning, not as a jump. */
	ir_bank_t *b = fitted_bank(92);
	int16_t h = 17000;
	for (int i = 0; i < 60; i++) {
		h = (int16_t)(h + 200);
		if (h > 18000)
			h = (int16_t)(h - 36000);
		burst(b, NULL, 92);
		ir_bank_update(b, h, 0);
	}
	CHECK_EQ(b->s[0].state, IR_STATE_STUCK); /* 120 degrees unchanged */
}

TEST(test_ir_calibrate_from_readings_of_a_white_target)
{
	/* A part at the datasheet's low end (0.25 V at 80 cm, 1.65 V of swing): its codes at 80
	 * and 20 cm. Calibrated there, it reads 20, 40 and 80 cm right. */
	uint8_t c80 = 25, c20 = (uint8_t)lround(25 + 165.0 * (law_code(20) - 40) / 190.0);
	uint8_t c40 = (uint8_t)lround(25 + 165.0 * (law_code(40) - 40) / 190.0);
	static ir_bank_t b;
	ir_bank_init(&b);
	CHECK_EQ(ir_bank_calibrate_at(&b, 0, 80), 0); /* no reading yet */
	steps(&b, 3, c80, 0, 0);
	CHECK_EQ(ir_bank_calibrate_at(&b, 0, 80), 1);
	CHECK_EQ(b.s[0].cal_v80, c80);
	CHECK_EQ(b.s[0].cal_gain, IR_CAL_GAIN_DEFAULT); /* the gain is the 20 cm reading's */
	steps(&b, 3, c20, 0, 0);
	CHECK_EQ(ir_bank_calibrate_at(&b, 0, 20), 1);
	CHECK_NEAR(b.s[0].cal_gain, 128.0 * 190 / 165, 2);
	steps(&b, 1, c20, 0, 0); /* applied at the next update */
	CHECK_NEAR(b.s[0].cm, 20, 1);
	steps(&b, 3, c40, 0, 0);
	CHECK_NEAR(b.s[0].cm, 40, 1.5);
	/* Refused, nothing changed: a distance not in the table, a reading at or below the
	 * 80 cm code, a gain out of range, an unplugged ranger, no such ranger. */
	uint8_t v80 = b.s[0].cal_v80, gain = b.s[0].cal_gain;
	CHECK_EQ(ir_bank_calibrate_at(&b, 0, 33), 0);
	steps(&b, 3, (uint8_t)(v80 - 1), 0, 0);
	CHECK_EQ(ir_bank_calibrate_at(&b, 0, 20), 0);
	steps(&b, 3, 250, 0, 0); /* 20 cm at 2.5 V: gain 0.5 */
	CHECK_EQ(ir_bank_calibrate_at(&b, 0, 20), 0);
	steps(&b, 3, 0, 0, 0);
	CHECK_EQ(ir_bank_calibrate_at(&b, 0, 80), 0);
	CHECK_EQ(ir_bank_calibrate_at(&b, IR_COUNT, 80), 0);
	CHECK_EQ(b.s[0].cal_v80, v80);
	CHECK_EQ(b.s[0].cal_gain, gain);
}

TEST(test_ir_fold_back_released_when_the_object_has_left_the_beam)
{
	ir_bank_t *b = fitted_bank(240); /* latched near */
	CHECK_EQ(b->s[0].cm, IR_NEAR_CM);
	CHECK_EQ(ir_bank_latched(b), (1u << IR_COUNT) - 1);
	/* Reading nothing: latched while the sonar does not say its direction is clear ... */
	steps(b, 5, 30, 0, 0);
	CHECK_EQ(b->s[0].cm, IR_NEAR_CM);
	/* ... released once it does (a post passed the beam). */
	steps(b, 1, 30, 0, (uint8_t)IR_HINT_CLEAR(0));
	CHECK_EQ(b->s[0].cm, IR_CM_FAR);
	CHECK(!(ir_bank_latched(b) & 1u));
	if (IR_COUNT > 1)
		CHECK_EQ(b->s[1].cm, IR_NEAR_CM); /* per ranger */
	/* A folded-back reading (a valid-looking 20 cm) stays latched even with the sonar's
	 * clear: only "nothing" is a beam that has left the object. */
	steps(b, 3, 240, 0, 0);
	steps(b, 3, 130, 0, (uint8_t)IR_HINT_CLEAR(0));
	CHECK_EQ(b->s[0].cm, IR_NEAR_CM);
}
