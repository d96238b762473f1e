/* Host tests of the fusion of sonar and infrared ranges (src/fusion/fusion.c): which cones
 * a ranger feeds, the nearest return kept, "nothing" from infrared never clearing a sonar
 * return, faulty sonar cones with an infrared return (partial), the fold-back hint. */
#include <string.h>

#include "fusion.h"
#include "testlib.h"

static const int sonar_bearing[ROBOT_SONAR_COUNT] = ROBOT_SONAR_BEARINGS_DEG;
static const int8_t B[ROBOT_SONAR_COUNT] = ROBOT_SONAR_BEARINGS_DEG; /* the navigation's */
#define CONES(k) fusion_ir_cones(B, (uint8_t)(k))
static uint8_t ALL_CONES[IR_COUNT]; /* every ranger's cones, by fill_cones() */

static void fill_cones(void)
{
	for (int k = 0; k < IR_COUNT; k++)
		ALL_CONES[k] = CONES(k);
}
static const int ir_bearing[IR_COUNT] = IR_BEARINGS_DEG;

/* A picture: every sonar working and fresh, reading r cm. */
static nav_sonar_t picture(uint16_t r)
{
	nav_sonar_t s;
	memset(&s, 0, sizeof s);
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++)
		s.range_cm[i] = r;
	s.fresh_mask = 0x1F;
	return s;
}

/* The first cone ranger k feeds (the first test checks that there is one). */
static int cone_of(int k)
{
	uint8_t m = fusion_ir_cones(B, (uint8_t)k);
	return m ? __builtin_ctz(m) : 0;
}

TEST(test_fusion_each_ranger_feeds_the_cones_that_hold_it)
{
	for (int k = 0; k < IR_COUNT; k++) {
		uint8_t m = fusion_ir_cones(B, (uint8_t)k);
		CHECK(m != 0); /* every ranger lies in some cone */
		for (int i = 0; i < ROBOT_SONAR_COUNT; i++) {
			int d = ir_bearing[k] - sonar_bearing[i];
			CHECK_EQ((m >> i) & 1,
			         d <= ROBOT_SONAR_CONE_HALF_DEG && d >= -ROBOT_SONAR_CONE_HALF_DEG);
		}
	}
	CHECK_EQ(fusion_ir_cones(B, IR_COUNT), 0);
}

TEST(test_fusion_nearest_return_wins)
{
	for (int k = 0; k < IR_COUNT; k++) {
		int i = cone_of(k);
		nav_sonar_t s = picture(200);
		fusion_add_ir(&s, CONES(k), 40); /* an oblique wall the sonar missed */
		CHECK_EQ(s.range_cm[i], 40);
		for (int j = 0; j < ROBOT_SONAR_COUNT; j++)
			if (!((fusion_ir_cones(B, (uint8_t)k) >> j) & 1))
				CHECK_EQ(s.range_cm[j], 200); /* other cones untouched */
		CHECK_EQ(s.partial_mask, 0);
		CHECK_EQ(s.fault_mask, 0);
		s = picture(30);
		fusion_add_ir(&s, CONES(k), 40); /* the sonar's nearer return stays */
		CHECK_EQ(s.range_cm[i], 30);
		s = picture(NAV_RANGE_NONE);
		fusion_add_ir(&s, CONES(k), IR_NEAR_CM); /* no echo, but something very near */
		CHECK_EQ(s.range_cm[i], IR_NEAR_CM);
	}
}

TEST(test_fusion_infrared_nothing_never_clears_a_sonar_return)
{
	/* Glass or a dark surface: the sonar hears it, the infrared sees nothing. */
	for (int k = 0; k < IR_COUNT; k++) {
		nav_sonar_t s = picture(35), before = s;
		fusion_add_ir(&s, CONES(k), IR_CM_FAR);
		CHECK(memcmp(&s, &before, sizeof s) == 0);
		fusion_add_ir(&s, CONES(k), IR_CM_UNUSABLE); /* faulty or not fitted */
		CHECK(memcmp(&s, &before, sizeof s) == 0);
	}
}

TEST(test_fusion_faulty_sonar_cone_with_an_infrared_return)
{
	int k = IR_COUNT / 2, i = cone_of(k);
	nav_sonar_t s = picture(200);
	s.fault_mask = (uint8_t)(1u << i);
	s.fresh_mask = (uint8_t)(0x1F & ~(1u << i));
	s.range_cm[i] = 20; /* its last good reading, stale */
	nav_sonar_t before = s;
	fusion_add_ir(&s, CONES(k), IR_CM_FAR);
	CHECK(memcmp(&s, &before, sizeof s) == 0); /* unknown stays unknown */
	fusion_add_ir(&s, CONES(k), 60);
	CHECK_EQ(s.range_cm[i], 60); /* not the stale 20: the fresh return */
	CHECK_EQ(s.partial_mask, 1u << i);
	CHECK_EQ(s.fault_mask, 1u << i); /* the cone is still faulty */
	/* Several rangers in that cone: the nearest return. */
	fusion_add_ir(&s, CONES(k), 70);
	CHECK_EQ(s.range_cm[i], 60);
	fusion_add_ir(&s, CONES(k), 45);
	CHECK_EQ(s.range_cm[i], 45);
}

TEST(test_fusion_fold_back_hint_from_the_sonar)
{
	fill_cones();
	for (int k = 0; k < IR_COUNT; k++) {
		int i = cone_of(k);
		nav_sonar_t s = picture(200);
		CHECK_EQ(fusion_fold_hint(&s, ALL_CONES, 0), 0);
		s.range_cm[i] = IR_FOLD_SONAR_CM - 1;
		CHECK(fusion_fold_hint(&s, ALL_CONES, 0) & (1u << k));
		s.range_cm[i] = IR_FOLD_SONAR_CM;
		CHECK(!(fusion_fold_hint(&s, ALL_CONES, 0) & (1u << k)));
		s.range_cm[i] = 3;
		s.fault_mask = (uint8_t)(1u << i); /* a faulty sonar says nothing */
		CHECK(!(fusion_fold_hint(&s, ALL_CONES, 0) & (1u << k)));
	}
}

TEST(test_fusion_follows_the_navigations_bearings)
{
	/* The sonars moved by the settings (bearing0..4): the cones each ranger feeds follow. */
	static const int8_t moved[ROBOT_SONAR_COUNT] = { -80, -50, -20, 10, 40 };
	for (int k = 0; k < IR_COUNT; k++) {
		uint8_t m = fusion_ir_cones(moved, (uint8_t)k);
		for (int i = 0; i < ROBOT_SONAR_COUNT; i++) {
			int d = ir_bearing[k] - moved[i];
			CHECK_EQ((m >> i) & 1,
			         d <= ROBOT_SONAR_CONE_HALF_DEG && d >= -ROBOT_SONAR_CONE_HALF_DEG);
		}
	}
	/* A ranger outside every cone feeds none: its returns are lost, never misplaced. */
	static const int8_t far_away[ROBOT_SONAR_COUNT] = { -90, -89, -88, -87, -86 };
	nav_sonar_t s = picture(200), before = s;
	for (int k = 0; k < IR_COUNT; k++)
		if (ir_bearing[k] > -60)
			fusion_add_ir(&s, fusion_ir_cones(far_away, (uint8_t)k), 30);
	CHECK(memcmp(&s, &before, sizeof s) == 0);
}

TEST(test_fusion_clear_hint_for_latched_rangers)
{
	fill_cones();
	for (int k = 0; k < IR_COUNT; k++) {
		int i = cone_of(k);
		nav_sonar_t s = picture(IR_FOLD_CLEAR_CM);
		uint8_t all = (uint8_t)((1u << IR_COUNT) - 1);
		CHECK_EQ(fusion_fold_hint(&s, ALL_CONES, 0), 0); /* asked only for latched rangers */
		CHECK(fusion_fold_hint(&s, ALL_CONES, all) & IR_HINT_CLEAR(k));
		s.range_cm[i] = IR_FOLD_CLEAR_CM - 1;
		CHECK(!(fusion_fold_hint(&s, ALL_CONES, all) & IR_HINT_CLEAR(k)));
		s.range_cm[i] = 200;
		s.fault_mask = (uint8_t)(1u << i); /* a faulty sonar clears nothing */
		CHECK(!(fusion_fold_hint(&s, ALL_CONES, all) & IR_HINT_CLEAR(k)));
	}
}
