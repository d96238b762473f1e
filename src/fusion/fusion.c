/* fusion.c: see fusion.h. */
#include "fusion.h"

#include "compiler.h"

static const FLASH int8_t ir_bearing[IR_COUNT] = IR_BEARINGS_DEG;
_Static_assert(sizeof ir_bearing == IR_COUNT, "ir_config.h: one bearing per ranger");

uint8_t fusion_ir_cones(const int8_t sonar_deg[ROBOT_SONAR_COUNT], uint8_t k)
{
	if (k >= IR_COUNT)
		return 0;
	uint8_t m = 0;
	int8_t b = ir_bearing[k];
	/* The navigation keeps the bearings increasing from sensor 0 to 4: past the ranger's
	 * bearing by more than a cone, no later sonar holds it. Bearings lie within ±90°, so
	 * their differences fit 16 bits. */
	for (uint8_t i = 0, bit = 1; i < ROBOT_SONAR_COUNT; i++, bit = (uint8_t)(bit << 1)) {
		int16_t d = (int16_t)(b - sonar_deg[i]);
		if (d < -ROBOT_SONAR_CONE_HALF_DEG)
			break;
		if (d <= ROBOT_SONAR_CONE_HALF_DEG)
			m |= bit;
	}
	return m;
}

void fusion_add_ir(nav_sonar_t *s, uint8_t cones, uint8_t cm)
{
	if (cm == IR_CM_UNUSABLE || cm == IR_CM_FAR)
		return;
	for (uint8_t i = 0, bit = 1; cones >= bit && i < ROBOT_SONAR_COUNT;
	     i++, bit = (uint8_t)(bit << 1)) {
		if (!(cones & bit))
			continue;
		if (s->fault_mask & bit) {
			/* The cone is unknown; the beam's return is one obstacle in it. */
			if (!(s->partial_mask & bit) || cm < s->range_cm[i])
				s->range_cm[i] = cm;
			s->partial_mask |= bit;
		} else if (cm < s->range_cm[i]) {
			s->range_cm[i] = cm;
		}
	}
}

uint8_t fusion_fold_hint(const nav_sonar_t *s, const uint8_t cones[IR_COUNT], uint8_t latched)
{
	uint8_t near = 0, clear = 0;
	for (uint8_t i = 0, bit = 1; i < ROBOT_SONAR_COUNT; i++, bit = (uint8_t)(bit << 1)) {
		uint16_t r = s->range_cm[i];
		if (r < IR_FOLD_SONAR_CM)
			near |= bit;
		else if (r >= IR_FOLD_CLEAR_CM)
			clear |= bit;
	}
	near &= (uint8_t)~s->fault_mask; /* a faulty sonar says nothing */
	clear &= (uint8_t)~s->fault_mask;
	uint8_t hints = 0;
	for (uint8_t k = 0, bit = 1; k < IR_COUNT; k++, bit = (uint8_t)(bit << 1)) {
		if (cones[k] & near)
			hints |= bit; /* IR_HINT_NEAR(k) */
		if ((latched & bit) && cones[k] && (cones[k] & clear) == cones[k])
			hints |= (uint8_t)(bit << 4); /* IR_HINT_CLEAR(k) */
	}
	return hints;
}
