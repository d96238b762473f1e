/*
 * approach.c: giving way to moving obstacles (approach.h).
 *
 * Units: ranges in cm as the sonar gives them, falls compared in mm. The scan time is taken
 * as a Q16 fraction of a second (scan_us × 4295 >> 16: 65536 / 10^6 to 10^-5), and a
 * distance per scan is then speed (mm/s) × that >> 16: 16 × 16-bit multiplies, no
 * division, for scans up to 0.5 s (a scan is 0.1-0.2 s: longer ones are taken as 0.5 s,
 * which only makes the test stricter).
 */
#include "approach.h"

#include "fixmath.h"

/* The bounds' units: mm/s in steps of 4, cdeg/s in steps of 128, saturated at 255. */
#define V_SHIFT    2
#define TURN_SHIFT 7
#define TURN_QUIET_Q7 \
	((uint8_t)((APPROACH_TURN_QUIET_DEG_S * 100 + (1 << TURN_SHIFT) - 1) >> TURN_SHIFT))
#define V_DECAY_Q2 ((uint8_t)((APPROACH_V_DECAY_CM_S * 10 + (1 << V_SHIFT) - 1) >> V_SHIFT))
#define TURN_DECAY_Q7 \
	((uint8_t)((APPROACH_TURN_DECAY_DEG_S * 100 + (1 << TURN_SHIFT) - 1) >> TURN_SHIFT))

#define STEPS_PER_S 25 /* control steps of 40 ms (firmware/main.c checks the period) */
#define CENTRE_BIT  ((uint8_t)(1u << (ROBOT_SONAR_COUNT / 2)))
#define ALIGN_CDEG  2000 /* the quarter turn is done within 20 deg */

_Static_assert(TURN_QUIET_Q7 >= 1, "the quiet turn rate must be at least one unit of the bound");

void approach_init(approach_t *a)
{
	a->v_q2 = 0;
	a->turn_q7 = 0;
	a->phase = APPROACH_NONE;
	a->steps = 0;
	a->aside_cdeg = 0;
	a->heading_cdeg = 0;
}

/* A scan's duration, Q16 seconds. */
static uint16_t scan_q16(uint32_t scan_us)
{
	if (scan_us > 500000u)
		scan_us = 500000u;
	return (uint16_t)((scan_us * 4295u) >> 16);
}

/* Distance (mm) covered in one scan (scan_q16) at v_mm_s. */
static uint16_t per_scan_mm(uint16_t v_mm_s, uint16_t scan)
{
	return (uint16_t)(((uint32_t)v_mm_s * scan) >> 16);
}

/* The new bound: what is asked now if more, else the old one a step lower. Rounded up. */
static uint8_t bound(uint8_t old, uint16_t now, uint8_t shift, uint8_t decay)
{
	uint16_t q = (uint16_t)((now + (1u << shift) - 1u) >> shift);
	uint8_t fell = old > decay ? (uint8_t)(old - decay) : 0;
	if (q > 255)
		q = 255;
	return (uint8_t)q > fell ? (uint8_t)q : fell;
}

/* What a turn at the bound's rate can make a static return at r_cm seem to close in one
 * scan (mm): r · ω · tan(slant), the slant of a surface from the beam being at most what
 * still sends an echo back (APPROACH_SLANT_TAN_Q8). ω (rad/s) = q7 · 128 / 100 · π / 180,
 * so r (cm) · ω · scan (s) · 10 mm = (r · q7 · scan_q16 >> 16) · 229 / 1024 (0.1 % short),
 * times the slant's tangent: in 32 bits for any r <= 400 cm, q7 and scan. */
static uint16_t turn_scan_mm(uint16_t r_cm, uint8_t turn_q7, uint16_t scan)
{
	uint32_t rs = ((uint32_t)r_cm * turn_q7 * scan) >> 16;
	return (uint16_t)((rs * 229u * APPROACH_SLANT_TAN_Q8) >> 18);
}

/* The sensors whose return approaches (see approach.h). */
static uint8_t approaching(const approach_t *a, const approach_input_t *in)
{
	uint8_t seen = 0;
	uint8_t look = in->look_mask;
	if (!look || a->turn_q7 >= TURN_QUIET_Q7)
		return 0;
	uint16_t scan = 0, need = 0;
	for (uint8_t i = 0, bit = 1; i < ROBOT_SONAR_COUNT; i++, bit = (uint8_t)(bit << 1)) {
		if (!(look & bit))
			continue;
		const uint16_t *r = in->cm[i];
		/* Oldest within range, each reading nearer than the one before, the two falls
		 * under a jump and within a factor of two of each other (a walker closes at a
		 * steady pace; a post entering a cone's edge falls steeply, then less). */
		if (r[2] > APPROACH_RANGE_CM || r[1] >= r[2] || r[0] >= r[1])
			continue;
		uint16_t f1 = (uint16_t)(r[2] - r[1]), f0 = (uint16_t)(r[1] - r[0]);
		if (f1 > APPROACH_JUMP_CM || f0 > APPROACH_JUMP_CM || f0 > 2u * f1 || f1 > 2u * f0)
			continue;
		/* Each fall must exceed the robot's own travel in a scan by the closing asked
		 * for, and what its turning explains. */
		if (!scan) {
			scan = scan_q16(in->scan_us);
			need = per_scan_mm((uint16_t)(((uint16_t)a->v_q2 << V_SHIFT) + APPROACH_MIN_CM_S * 10u),
			                   scan);
		}
		uint16_t n = need;
		if (a->turn_q7)
			n = (uint16_t)(n + turn_scan_mm(r[2], a->turn_q7, scan));
		if (f1 * 10u >= n && f0 * 10u >= n)
			seen |= bit;
	}
	return seen;
}

/* How free one side is: the nearer range of its two sensors (a faulty sensor counts 0:
 * unknown is not free). */
static uint16_t side_free_cm(const nav_sonar_t *s, uint8_t side, uint8_t oblique)
{
	uint16_t a = (s->fault_mask & (1u << side)) ? 0 : s->range_cm[side];
	uint16_t b = (s->fault_mask & (1u << oblique)) ? 0 : s->range_cm[oblique];
	return a < b ? a : b;
}

/* Turn rate toward a heading error: 3 /s, saturated. */
static int16_t turn_toward(int16_t err_cdeg)
{
	int32_t w = 3 * (int32_t)err_cdeg;
	if (w > APPROACH_ASIDE_TURN_CDEG_S)
		w = APPROACH_ASIDE_TURN_CDEG_S;
	if (w < -APPROACH_ASIDE_TURN_CDEG_S)
		w = -APPROACH_ASIDE_TURN_CDEG_S;
	return (int16_t)w;
}

/* Starts a phase of n steps. */
static void enter(approach_t *a, uint8_t phase, uint8_t n)
{
	a->phase = phase;
	a->steps = n;
}

/* The step's (v, ω) while the robot gives way; returns 0 when it no longer does. */
static uint8_t give_way(approach_t *a, int16_t heading_cdeg, const nav_output_t *out, int16_t *v,
                        int16_t *w)
{
	int16_t err = fx_wrap_cdeg((int32_t)a->aside_cdeg - heading_cdeg);
	*v = 0;
	*w = 0;
	switch (a->phase) {
	case APPROACH_TURN:
		*w = turn_toward(err);
		if (err < ALIGN_CDEG && err > -ALIGN_CDEG)
			enter(a, APPROACH_ASIDE, APPROACH_ASIDE_STEPS);
		else if (--a->steps == 0)
			enter(a, APPROACH_WAIT, APPROACH_WAIT_STEPS);
		return 1;
	case APPROACH_ASIDE:
		if (out->path_mm < APPROACH_ASIDE_CLEAR_MM || --a->steps == 0) {
			enter(a, APPROACH_WAIT, APPROACH_WAIT_STEPS);
		} else {
			*v = APPROACH_ASIDE_MM_S;
			*w = turn_toward(err);
		}
		return 1;
	case APPROACH_WAIT:
		if (a->steps == 0) {
			a->phase = APPROACH_NONE;
			return 0;
		}
		a->steps--;
		return 1;
	default:
		return 0;
	}
}

uint8_t approach_step(approach_t *a, const approach_input_t *in, uint8_t running,
                      int16_t heading_cdeg, nav_output_t *out)
{
	/* The turn rate made since the last step, in the bound before this step's test: the
	 * fresh readings came in while it turned. A step is 40 ms or longer, so the change
	 * times 25 is the rate or more; a pose set by the link reads as one fast turn (the
	 * bound saturates), which only keeps the test shut for a second. */
	int32_t turned = fx_wrap_cdeg((int32_t)heading_cdeg - a->heading_cdeg);
	a->heading_cdeg = heading_cdeg;
	turned = (turned < 0 ? -turned : turned) * STEPS_PER_S;
	a->turn_q7 = bound(a->turn_q7, (uint16_t)(turned > 32767 ? 32767 : turned), TURN_SHIFT,
	                   TURN_DECAY_Q7);
	uint8_t seen = approaching(a, in);
	if (!running || out->state == NAV_FAULT) {
		a->phase = APPROACH_NONE;
	} else {
		uint8_t stepping = a->phase == APPROACH_TURN || a->phase == APPROACH_ASIDE;
		if ((seen & CENTRE_BIT) && !stepping) {
			/* Coming straight at it: aside, to the freer side, the side whose nearer return
			 * (front-oblique and side sensor) is farther: away from where the walker
			 * leans, and from a near wall. */
			uint16_t right = side_free_cm(in->now, 0, 1);
			uint16_t left = side_free_cm(in->now, ROBOT_SONAR_COUNT - 1, ROBOT_SONAR_COUNT - 2);
			a->aside_cdeg = fx_wrap_cdeg((int32_t)heading_cdeg + (left > right ? 9000 : -9000));
			enter(a, APPROACH_TURN, APPROACH_ASIDE_STEPS);
		} else if (seen && !stepping) {
			enter(a, APPROACH_WAIT, APPROACH_WAIT_STEPS);
		}
		int16_t v, w;
		if (give_way(a, heading_cdeg, out, &v, &w)) {
			out->v_mm_s = v;
			out->omega_cdeg_s = w;
			out->state = NAV_YIELD;
		}
	}
	/* The speed it is told from now, as the bound for the next steps' tests. */
	a->v_q2 = bound(a->v_q2, (uint16_t)(out->v_mm_s > 0 ? out->v_mm_s : 0), V_SHIFT, V_DECAY_Q2);
	return seen;
}
