/* Host tests of the fusion with rangers on the sonar cones' edges: the fusion is compiled
 * into this test with two rangers at -15 and +15 degrees, so its symbols replace the
 * library's (which has the default bearings). A beam on the edge between two cones feeds
 * both. */
#define IR_COUNT 2
/* Braced initialiser: clang-format would lay its braces out as a block. */
/* clang-format off */
#define IR_BEARINGS_DEG { -15, 15 }
/* clang-format on */
#include "../../src/fusion/fusion.c"

#include <string.h>

#include "testlib.h"

static const int8_t B[ROBOT_SONAR_COUNT] = ROBOT_SONAR_BEARINGS_DEG;
#define CONES(k) fusion_ir_cones(B, (uint8_t)(k))

TEST(test_fusion_edges_a_beam_on_an_edge_feeds_both_cones)
{
	CHECK_EQ(fusion_ir_cones(B, 0), (1u << 1) | (1u << 2));
	CHECK_EQ(fusion_ir_cones(B, 1), (1u << 2) | (1u << 3));
	nav_sonar_t s;
	memset(&s, 0, sizeof s);
	for (int i = 0; i < ROBOT_SONAR_COUNT; i++)
		s.range_cm[i] = 250;
	fusion_add_ir(&s, CONES(0), 50);
	fusion_add_ir(&s, CONES(1), 60);
	CHECK_EQ(s.range_cm[0], 250);
	CHECK_EQ(s.range_cm[1], 50);
	CHECK_EQ(s.range_cm[2], 50); /* the centre: the nearer of both */
	CHECK_EQ(s.range_cm[3], 60);
	CHECK_EQ(s.range_cm[4], 250);
	s.range_cm[2] = 6;
	uint8_t cones[2] = { CONES(0), CONES(1) };
	CHECK_EQ(fusion_fold_hint(&s, cones, 0), 3); /* the centre sonar near: both beams */
}
