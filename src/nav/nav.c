/*
 * nav.c: the navigation step of nav.h.
 *
 * Geometry in a frame (the navigation line's for P, the robot heading's for the swept path):
 * sensor i sits at S = ROBOT_BODY_RADIUS_MM · e(ψ), ψ its axis angle in that frame; a
 * return of range r lies on the arc S + r · e(ψ + φ), |φ| <= cone. Nothing is sampled: each
 * search offers an arc's few candidate points, where its optimum must be. For P (smallest
 * |y|, then nearest): the arc's two ends, its crossing of y = 0 (one integer square root,
 * only when the ends lie on opposite sides or the arc has an extreme) and its extreme y;
 * by default the arc is the single axis point (R_body + r)·e(ψ). For the swept path
 * (smallest x within |y| <= half width): the ends and the crossings of the strip's edges.
 * Cuts by the search radius are exact to 4 mm (an arc's points are all within
 * R_body·(1 - cos 15°) of one distance); cuts by x >= 0 and by the goal are resolved to the
 * arc's candidate points (the sensor's own ±15° is far coarser). Cheap rejections come
 * first (a range beyond R, an arc's ends beyond the same edge of the region), so that a
 * return far from the corridor costs a handful of multiplies. Only every sensor's axis, a
 * robot-frame unit vector, is kept (nav_init()); the rest is derived where it is used,
 * cheaper in cycles than in RAM: the swept path turns the axis by ∓ the cone's half angle
 * for the cone's ends (4 multiplies, for a return near the path only), the search for P
 * rotates it by γ = heading - β.
 *
 * Formats: frame coordinates in mm as int16 (arcs reach 4.2 m); unit vectors in Q15;
 * angles in cdeg; squared lengths in int32 (< 2^26). Products of a length and a Q15 factor
 * are 16 x 16 -> 32-bit multiplies (fx_mul16: MULS/MULSU on the AVR).
 *
 * Compiled for speed on the AVR (-O2 below; the rest of the firmware is -Os): this file runs
 * at every control step, and -O2 trades about 1 KB of flash for a tenth of its time
 * (make bench: nav_step's cycles).
 */
#if defined(__AVR__)
#pragma GCC optimize("O2")
#endif
#include "nav.h"

#include <stddef.h>
#include <string.h>

#include "fixmath.h"

static const FLASH int8_t default_bearing_deg[] = ROBOT_SONAR_BEARINGS_DEG;
_Static_assert(sizeof default_bearing_deg == ROBOT_SONAR_COUNT,
               "robot.h must give one bearing per sonar");

#define CONE_CDEG ((int16_t)(ROBOT_SONAR_CONE_HALF_DEG * 100))
/* cos and sin of the cone's half angle in Q15, as fx_cos_q15()/fx_sin_q15() give them (the
 * host test test_nav_cone_constants checks it): constants, not RAM. */
#if ROBOT_SONAR_CONE_HALF_DEG == 15
#define COS_HALF 31651
#define SIN_HALF 8481
#else
#error "nav.c: give COS_HALF and SIN_HALF for this ROBOT_SONAR_CONE_HALF_DEG (fx_cos_q15, fx_sin_q15)"
#endif
/* The same for the near returns' wider cone (nav_config.h, NAV_NEAR_CONE_MM). */
#if NAV_NEAR_CONE_HALF_DEG == 22
#define COS_NEAR 30382
#define SIN_NEAR 12275
#else
#error "nav.c: give COS_NEAR and SIN_NEAR for this NAV_NEAR_CONE_HALF_DEG (fx_cos_q15, fx_sin_q15)"
#endif
#define ALL_SENSORS   ((uint8_t)((1u << ROBOT_SONAR_COUNT) - 1u))
#define CENTRE_SENSOR (ROBOT_SONAR_COUNT / 2)
#define R_BODY        ((int16_t)ROBOT_BODY_RADIUS_MM)

enum { MODE_IDLE, MODE_RUN, MODE_REACHED, MODE_BLOCKED, MODE_UNREACHABLE };

/* After this long (ms) the last escape turn matters no more (its drive and its memory). */
#define ESCAPE_FORGET_MS \
	(NAV_ESCAPE_MEMORY_MS > NAV_ESCAPE_DRIVE_MS ? NAV_ESCAPE_MEMORY_MS : NAV_ESCAPE_DRIVE_MS)
_Static_assert(ESCAPE_FORGET_MS < 30000, "the escape's times are kept in 16 bits");

/* ---- Small fixed-point helpers ---------------------------------------------------------- */

/* a · q (Q15), for |a| < 2^15, rounded to nearest: a 16 x 16 multiply. The high word of
 * the doubled product is (a·q) >> 15 without the AVR's 15-step shift loop (|a·q| < 2^30,
 * so doubling and rounding cannot overflow). Inline: a call costs a third of it, and a
 * step makes dozens. */
static inline int16_t mq(int16_t a, int16_t q)
{
	return (int16_t)((fx_mul16(a, q) * 2 + 0x8000) >> 16);
}

/* One component of a rotated unit vector, a·b + c·d (Q15), saturated to ±FX_Q15_ONE:
 * rounding can otherwise reach 32768, which int16 cannot hold. */
static int16_t unit_sum(int16_t ab, int16_t cd)
{
	int16_t lim = FX_Q15_ONE;
	int32_t v = (int32_t)ab + cd;
	return (int16_t)(v > lim ? lim : v < -lim ? -lim : v);
}

static inline int32_t abs32(int32_t v)
{
	return v < 0 ? -v : v;
}

/* A sensor's range in mm, or 0 for "no echo". */
static int16_t range_mm(uint16_t cm)
{
	if (cm > ROBOT_SONAR_MAX_CM)
		return 0;
	if (cm < ROBOT_SONAR_MIN_CM)
		cm = ROBOT_SONAR_MIN_CM;
	return (int16_t)(cm * 10u);
}

/* Which edge cones are blind: sensor 0 (the right edge) and sensor 4 (the left). */
enum { EDGE_NONE = 0, EDGE_RIGHT = 1, EDGE_LEFT = 2, EDGE_BOTH = 3 };

static uint8_t edges_blind(uint8_t faulty)
{
	return (uint8_t)(((faulty & 0x01) ? EDGE_RIGHT : 0) |
	                 ((faulty & (1u << (ROBOT_SONAR_COUNT - 1))) ? EDGE_LEFT : 0));
}

/* The distance from the goal at which it is reached for sure: NAV_GOAL_INNER_Q8/256 of
 * the tolerance, at least 1 mm. */
static uint16_t goal_inner(const nav_t *n)
{
	uint16_t in = (uint16_t)(((uint32_t)n->goal_tol_mm * NAV_GOAL_INNER_Q8) >> 8);
	return in ? in : 1;
}

/* The sensors whose ranges a step ignores: the faulty or stale ones, except a faulty cone
 * with a narrow beam's return in it (nav_sonar_t.partial_mask), which is an obstacle. */
static uint8_t ignored(uint8_t faulty, const nav_sonar_t *s)
{
	return (uint8_t)(faulty & (uint8_t)~s->partial_mask);
}

/* Half width of the ZE band, read from the fuzzy tables (|α| below it: ZE fires). */
static int16_t ze_band_cdeg(void)
{
	return fuzzy_obstacle_system.in[1].terms[FUZZY_ZE].d;
}

/* ---- Arcs ----------------------------------------------------------------------------------- */

/* Rotates the robot-frame vector (x, y) by (cg, sg) (Q15 cosine and sine): x or y part. */
static int16_t rot_x(int16_t x, int16_t y, int16_t cg, int16_t sg)
{
	return unit_sum(mq(x, cg), (int16_t)-mq(y, sg));
}

static int16_t rot_y(int16_t x, int16_t y, int16_t cg, int16_t sg)
{
	return unit_sum(mq(x, sg), mq(y, cg));
}

typedef nav_arc_t arc_t;

/* The arc's crossings with the line y = y0: up to two x values, returns how many. A circle
 * point S + w (|w| = r) is on the arc when w · e(axis) >= r · cos(half). The half chord q is
 * taken in quarter millimetres: whole ones would misjudge the cone's edge by up to 0.6° on
 * a 10 cm return. Magnitudes: 16 r² < 2^28; each product < 2^29. */
static NOINLINE uint8_t arc_cross_y(const arc_t *a, int16_t y0, int16_t xs[2])
{
	int32_t dy = (int32_t)y0 - a->sy;
	if (abs32(dy) > a->r)
		return 0;
	int16_t q4 = (int16_t)fx_isqrt32((uint32_t)((int32_t)a->r * a->r - dy * dy) << 4);
	int32_t lim = 4 * (int32_t)a->r * a->cos_half;
	int32_t dys = 4 * dy * a->s, qc = (int32_t)q4 * a->c;
	int16_t q = (int16_t)((q4 + 2) >> 2);
	uint8_t count = 0;
	if (qc + dys >= lim)
		xs[count++] = (int16_t)(a->sx + q);
	if (q4 != 0 && -qc + dys >= lim)
		xs[count++] = (int16_t)(a->sx - q);
	return count;
}

/* y of both ends (the cheap half of an arc: 2 multiplies), from the ends' unit vectors. */
static void arc_ends_y(arc_t *a, int16_t s0, int16_t s1)
{
	a->y[0] = (int16_t)(a->sy + mq(a->r, s0));
	a->y[1] = (int16_t)(a->sy + mq(a->r, s1));
}

static void arc_ends_x(arc_t *a, int16_t c0, int16_t c1)
{
	a->x[0] = (int16_t)(a->sx + mq(a->r, c0));
	a->x[1] = (int16_t)(a->sx + mq(a->r, c1));
}

/* The whole cone's arc around the axis (a->c, a->s), from the sensor on the rim, in the
 * robot's frame: its sensor's place and its ends, the axis turned by -half (clockwise) and
 * +half, e(ψ -+ h) = (c·ch ± s·sh, s·ch -+ c·sh), ch = a->cos_half, sh = sin_half. The y
 * parts (the cheap rejection needs only them), then the x parts. Computed, not stored: a
 * few multiplies per sensor near the path, against 12 bytes of RAM per sensor. Out of line,
 * so that path_clear_mm() keeps few values live (the stack frame). */
static NOINLINE void arc_cone_y(arc_t *a, int16_t sin_half)
{
	int16_t sch = mq(a->s, a->cos_half), csh = mq(a->c, sin_half);
	a->sy = mq(R_BODY, a->s);
	arc_ends_y(a, unit_sum(sch, (int16_t)-csh), unit_sum(sch, csh));
}

static NOINLINE void arc_cone_x(arc_t *a, int16_t sin_half)
{
	int16_t cch = mq(a->c, a->cos_half), ssh = mq(a->s, sin_half);
	a->sx = mq(R_BODY, a->c);
	arc_ends_x(a, unit_sum(cch, ssh), unit_sum(cch, (int16_t)-ssh));
}

/* 1 when the whole arc lies beyond one edge of the strip |y| <= hw. Along an arc,
 * y = sy + r sin t has its only extreme at t = ±90°; unless the arc contains the direction
 * that would bring it back (-90° when beyond +hw, +90° when beyond -hw), both ends beyond
 * the same edge put the whole arc there. */
static uint8_t arc_outside(const arc_t *a, int16_t hw)
{
	return (a->y[0] > hw && a->y[1] > hw && a->s > -a->cos_half) ||
	       (a->y[0] < -hw && a->y[1] < -hw && a->s < a->cos_half);
}

/* 1 when the arc contains the direction ±90° (where y is extreme). */
static uint8_t arc_has_extreme(const arc_t *a)
{
	return a->s >= a->cos_half || -a->s >= a->cos_half;
}

/* ---- Searching the arcs -------------------------------------------------------------------- */

typedef nav_point_t point_t;

typedef nav_work_t step_t;

typedef nav_region_t region_t;

/* P's preference: inside the region, nearest the line, then nearest the robot. */
static NOINLINE void p_try(const region_t *g, point_t *best, int16_t x, int16_t y)
{
	int16_t ay = (int16_t)(y < 0 ? -y : y);
	if (x < 0 || x > g->x_max || ay > g->half_width)
		return;
	int32_t d2 = (int32_t)x * x + (int32_t)y * y;
	if (d2 > g->r2)
		return;
	if (best->found) {
		int16_t by = (int16_t)(best->y < 0 ? -best->y : best->y);
		if (ay > by || (ay == by && d2 >= best->d2))
			return;
	}
	best->found = 1;
	best->x = x;
	best->y = y;
	best->d2 = d2;
}

/* P per nav.h, in the navigation-line frame (rotated by gamma = heading - β from the robot's
 * frame). Each working sensor's arc (the part within NAV_P_CONE_CDEG of its axis) is
 * offered to the region at its candidate points: its two ends, its crossing of the line
 * and its extreme y; the smallest |y| of an arc is at one of them. Cheap rejections first:
 * a range whose every point is beyond R (d >= r + R_body·cos(half)), then an arc wholly
 * beside the corridor (its ends' y, 2 multiplies after the rotation's y parts). */
/* cos of the half angle of P's part of the cone, Q15 (a table look-up only off the
 * default, P on the axis). */
static int16_t p_cos_half(const nav_t *n)
{
	return n->p_cone_cdeg ? fx_cos_q15(n->p_cone_cdeg) : (int16_t)FX_Q15_ONE;
}

/* One sensor's candidates for P when P may lie on a part of the arc (p_cone_cdeg > 0):
 * the arc's ends, its crossing of the line and its extreme y; the smallest |y| of an arc is
 * at one of them. Fills *best. Out of find_p's loop, so that the loop keeps few
 * values live (the stack frame). */
static NOINLINE void p_arc(const nav_t *n, nav_work_t *w, uint8_t i, int16_t r, const region_t *g,
                           point_t *best)
{
	arc_t *a = &w->arc;
	const nav_sensor_t *k = &n->sensor[i];
	int16_t cg = w->cg, sg = w->sg;
	a->r = r;
	a->cos_half = p_cos_half(n);
	a->s = rot_y(k->ax, k->ay, cg, sg);
	a->c = rot_x(k->ax, k->ay, cg, sg);
	a->sy = mq(R_BODY, a->s);
	a->sx = mq(R_BODY, a->c);
	/* The part's ends, clockwise first, from the bearing: table look-ups (this is the
	 * experiments' mode; the default, P on the axis, never comes here). */
	int32_t bb = (int32_t)n->bearing_deg[i] * 100;
	for (uint8_t j = 0; j < 2; j++) {
		int32_t q = j ? bb + n->p_cone_cdeg : bb - n->p_cone_cdeg;
		int16_t c = fx_cos_q15(q), sn = fx_sin_q15(q);
		a->x[j] = (int16_t)(a->sx + mq(r, rot_x(c, sn, cg, sg)));
		a->y[j] = (int16_t)(a->sy + mq(r, rot_y(c, sn, cg, sg)));
	}
	if (arc_outside(a, g->half_width))
		return;
	p_try(g, best, a->x[0], a->y[0]);
	p_try(g, best, a->x[1], a->y[1]);
	uint8_t ext = arc_has_extreme(a);
	/* y is monotonic along an arc without an extreme: it crosses y = 0 only when its ends
	 * lie on opposite sides. */
	if (ext || (a->y[0] < 0) != (a->y[1] < 0)) {
		int16_t xs[2];
		uint8_t m = arc_cross_y(a, 0, xs);
		for (uint8_t j = 0; j < m; j++)
			p_try(g, best, xs[j], 0);
	}
	if (ext)
		p_try(g, best, a->sx, (int16_t)(a->sy + (a->s > 0 ? a->r : -a->r)));
}

static NOINLINE void find_p(nav_t *n, nav_work_t *w, const nav_sonar_t *s, uint8_t faulty,
                            uint32_t goal_dist)
{
	const nav_params_t *pr = &n->params;
	region_t *g = &w->region;
	point_t candidate, *p = &w->p, *best = &candidate;
	int16_t hw = (int16_t)(R_BODY + pr->corridor_margin_mm);
	g->half_width = hw;
	g->x_max = (int16_t)(goal_dist > 0x7FFF ? 0x7FFF : goal_dist);
	g->r2 = (int32_t)pr->search_radius_mm * pr->search_radius_mm;
	int16_t r_max = (int16_t)(pr->search_radius_mm - mq(R_BODY, p_cos_half(n)));
	p->found = 0;
	for (uint8_t i = 0, bit = 1; i < ROBOT_SONAR_COUNT; i++, bit = (uint8_t)(bit << 1)) {
		int16_t r = range_mm(s->range_cm[i]);
		if ((faulty & bit) || r == 0 || r > r_max)
			continue;
		best->found = 0;
		best->sensor = i;
		best->on_axis = 1;
		if (n->p_cone_cdeg == 0) {
			/* P on the axis (the default): the point (R_body + r)·axis, 6 multiplies. */
			const nav_sensor_t *k = &n->sensor[i];
			int16_t rr = (int16_t)(R_BODY + r);
			int16_t y = mq(rr, rot_y(k->ax, k->ay, w->cg, w->sg));
			if (y > hw || y < -hw)
				continue;
			p_try(g, best, mq(rr, rot_x(k->ax, k->ay, w->cg, w->sg)), y);
		} else {
			best->on_axis = 0;
			p_arc(n, w, i, r, g, best);
		}
		if (best->found && (!p->found || best->d2 < p->d2))
			*p = *best;
	}
}

/* Distance ahead (mm, along the heading) of the nearest return inside the strip of half
 * width hw around the heading, or NAV_PATH_CLEAR when there is none nearer than look_mm
 * (the speed schedule looks no farther). In the robot's frame, so the arcs' directions are
 * the constants of nav_init(). Along a forward arc x = sx + r cos t falls as |t| grows,
 * so the smallest x inside the strip is at an arc end or at a crossing of the strip's
 * edges: exact. A return every strip point of which is beyond look_mm is skipped first
 * (a strip point's x >= sqrt((r + R_body·cos 15°)² - hw²)). */
static NOINLINE uint16_t path_clear_mm(const nav_t *n, nav_work_t *w, const nav_sonar_t *s,
                                       uint8_t faulty, int16_t hw, uint16_t look_mm, int16_t *y_out)
{
	int16_t best = 0x7FFF, best_y = 0;
	uint8_t found = 0;
	int16_t look = (int16_t)(look_mm > 0x7FFF ? 0x7FFF : look_mm);
	int32_t far2 = fx_mul16(look, look) + fx_mul16(hw, hw);
	int16_t rb = mq(R_BODY, COS_NEAR); /* the wider cone's: never skips more */
	for (uint8_t i = 0, bit = 1; i < ROBOT_SONAR_COUNT; i++, bit = (uint8_t)(bit << 1)) {
		int16_t r = range_mm(s->range_cm[i]);
		if ((faulty & bit) || r == 0)
			continue;
		int16_t near = (int16_t)(r + rb); /* < 4200 */
		if (fx_mul16(near, near) > far2)
			continue;
		const nav_sensor_t *k = &n->sensor[i];
		arc_t *a = &w->arc;
		uint8_t wide = r < NAV_NEAR_CONE_MM;
		int16_t sin_half = wide ? SIN_NEAR : SIN_HALF;
		a->r = r;
		a->cos_half = wide ? COS_NEAR : COS_HALF;
		a->c = k->ax;
		a->s = k->ay;
		arc_cone_y(a, sin_half);
		if (arc_outside(a, hw))
			continue;
		arc_cone_x(a, sin_half);
		for (uint8_t j = 0; j < 2; j++) {
			if (a->y[j] <= hw && a->y[j] >= -hw && a->x[j] >= 0 && a->x[j] < best) {
				best = a->x[j];
				best_y = a->y[j];
				found = 1;
			}
		}
		/* An end outside the strip (or an extreme): the arc meets the strip at its edge.
		 * Along a forward arc x falls as it turns away from the heading, so a crossing
		 * (between the ends) is no nearer than the nearer end: skip it when that end is
		 * no nearer than the best so far (saves a square root per arc). */
		if (k->ax > 0 && a->x[0] >= best && a->x[1] >= best)
			continue;
		for (int8_t e = -1; e <= 1; e += 2) {
			int16_t y0 = (int16_t)(e * hw);
			if ((e > 0 ? (a->y[0] > hw || a->y[1] > hw) : (a->y[0] < -hw || a->y[1] < -hw)) ||
			    arc_has_extreme(a)) {
				int16_t xs[2];
				uint8_t m = arc_cross_y(a, y0, xs);
				for (uint8_t j = 0; j < m; j++) {
					if (xs[j] >= 0 && xs[j] < best) {
						best = xs[j];
						best_y = y0;
						found = 1;
					}
				}
			}
		}
	}
	*y_out = best_y;
	return (found && best < (int16_t)look_mm) ? (uint16_t)best : NAV_PATH_CLEAR;
}

/* ---- Memory (nav_config.h, "Memory") --------------------------------------------------------- */

/* a - b for world coordinates kept modulo 2^16 mm (nav_memory_t). */
static int16_t wdiff(uint16_t a, int32_t b)
{
	return (int16_t)(uint16_t)(a - (uint16_t)b);
}

/* 1 when a new short reading (axis point (px, py), rr from the robot's centre, cm from the
 * sensor) may take the place of the sensor's kept point m: when it is the same obstacle
 * seen again (within NAV_MEMORY_SAME_MM + r/8), or when m is no nearer than it or farther
 * than NAV_MEMORY_NEAR_MM from the robot. So a near point seen from another angle before
 * (the robot has turned: it may now lie in a dead sensor's cone) is not given up for a
 * farther one. */
static uint8_t memory_replaces(const nav_memory_t *m, const nav_pose_t *pose, int32_t px,
                               int32_t py, int16_t rr, uint16_t cm)
{
	int16_t same = (int16_t)(NAV_MEMORY_SAME_MM + (int16_t)((10 * cm) >> 3));
	int16_t sx = wdiff(m->x, px), sy = wdiff(m->y, py);
	if (sx < same && sx > -same && sy < same && sy > -same &&
	    fx_mul16(sx, sx) + fx_mul16(sy, sy) < fx_mul16(same, same))
		return 1;
	int16_t dx = wdiff(m->x, pose->x_mm), dy = wdiff(m->y, pose->y_mm);
	if (dx >= NAV_MEMORY_NEAR_MM || dx <= -NAV_MEMORY_NEAR_MM || dy >= NAV_MEMORY_NEAR_MM ||
	    dy <= -NAV_MEMORY_NEAR_MM)
		return 1;
	return fx_mul16(dx, dx) + fx_mul16(dy, dy) >= fx_mul16(rr, rr);
}

/* A world direction, heading + a sensor's bearing, in 1/256 turn: cdeg x 256 / 36000 as a
 * multiply and a shift (466 = 2^16 x 256 / 36000, rounded). The sum needs no wrapping: |it|
 * < 27000 cdeg, and the byte wraps as the angle does. */
static uint8_t view_256(int16_t heading_cdeg, int8_t bearing_deg)
{
	int16_t d = (int16_t)(heading_cdeg + bearing_deg * 100);
	return (uint8_t)(fx_mul16(d, 466) >> 16);
}

/* Keeps the memory, one point per sensor: a fresh short reading of a working sensor is its
 * point (seen live: the swept path reads the sensor's arc itself); a fresh reading that is
 * no echo or long, or a faulty or stale sensor, leaves the last short one remembered, where
 * it was in the world. A point NAV_MEMORY_KEEP_MM or more from the robot (along x or y) is
 * dropped. Cost: a few compares per sensor, and 6 multiplies per fresh short reading. */
static NOINLINE void memory_update(nav_t *n, const nav_pose_t *pose, const nav_sonar_t *s,
                                   uint8_t faulty, const step_t *st)
{
	/* At most two new points a step (the firmware steps at every second sensor result: two);
	 * a reading left out keeps the sensor's old point remembered, the safe side. */
	uint8_t budget = 2;
	for (uint8_t i = 0, bit = 1; i < ROBOT_SONAR_COUNT; i++, bit = (uint8_t)(bit << 1)) {
		nav_memory_t *m = &n->mem[i];
		if (faulty & bit) {
			n->mem_live &= (uint8_t)~bit;
		} else if (s->fresh_mask & bit) {
			uint16_t cm = s->range_cm[i];
			n->mem_live &= (uint8_t)~bit;
			if (cm < NAV_MEMORY_RANGE_CM && budget) {
				budget--;
				if (cm < ROBOT_SONAR_MIN_CM)
					cm = ROBOT_SONAR_MIN_CM;
				/* The axis point: the rim plus the range, along the sensor's world axis. */
				const nav_sensor_t *k = &n->sensor[i];
				int16_t rr = (int16_t)(R_BODY + 10 * cm);
				int32_t px = pose->x_mm + mq(rr, rot_x(k->ax, k->ay, st->ch, st->sh));
				int32_t py = pose->y_mm + mq(rr, rot_y(k->ax, k->ay, st->ch, st->sh));
				if (!(n->mem_used & bit) || memory_replaces(m, pose, px, py, rr, cm)) {
					m->x = (uint16_t)px;
					m->y = (uint16_t)py;
					m->r_cm = (uint8_t)cm;
					m->view = view_256(st->heading, n->bearing_deg[i]);
					n->mem_used |= bit;
					n->mem_live |= bit;
				}
			}
		}
		int16_t dx = wdiff(m->x, pose->x_mm), dy = wdiff(m->y, pose->y_mm);
		if (dx >= NAV_MEMORY_KEEP_MM || dx <= -NAV_MEMORY_KEEP_MM || dy >= NAV_MEMORY_KEEP_MM ||
		    dy <= -NAV_MEMORY_KEEP_MM)
			n->mem_used &= (uint8_t)~bit;
	}
}

/* The swept path's nearest return, path_mm (path_clear_mm()'s), or the nearest remembered
 * point (one no longer seen live) when that is nearer (st->path_y then its side). A point
 * stands for its reading's whole arc: a disc of radius r·sin 15° around it, in the strip
 * when it reaches |y| <= hw, at its nearest x (0 when it reaches beside the body). */
/* Remembered point i from the robot (world frame, mm); returns the radius of the disc it
 * stands for (its reading's arc, r·sin 15°). robot_x()/robot_y() turn (dx, dy) into the
 * robot's frame (x ahead, y to the left), each only when needed: two multiplies each. */
static int16_t memory_offset(const nav_t *n, uint8_t i, const nav_pose_t *pose, int16_t *dx,
                             int16_t *dy)
{
	const nav_memory_t *m = &n->mem[i];
	*dx = wdiff(m->x, pose->x_mm);
	*dy = wdiff(m->y, pose->y_mm);
	return mq((int16_t)(10 * m->r_cm), SIN_HALF);
}

static int16_t robot_y(const step_t *st, int16_t dx, int16_t dy)
{
	return (int16_t)(mq(dy, st->ch) - mq(dx, st->sh));
}

static int16_t robot_x(const step_t *st, int16_t dx, int16_t dy)
{
	return (int16_t)(mq(dx, st->ch) + mq(dy, st->sh));
}

/* Forgets the remembered points that a fresh echo has seen past (nav_config.h, "Seen
 * past"). A point is its reading's axis point, and the echo may have come from anywhere in
 * that cone (a box's corner at its edge): kept where nothing is, it holds the swept path
 * shut, and the robot turns to and fro before a free way. No echo says nothing (unknown is
 * never free), and a point that no working sensor looks at stays. Cost: per remembered
 * point ahead, 4 multiplies, 2-11 for each of the step's first two echoes, and a sine and
 * cosine when one may drop it. */
static NOINLINE void memory_seen_past(nav_t *n, const nav_pose_t *pose, const nav_sonar_t *s,
                                      uint8_t faulty, const step_t *st)
{
	uint8_t remembered = (uint8_t)(n->mem_used & ~n->mem_live);
	if (!remembered)
		return;
	/* The step's first two echoes from beyond the near zone (memory_update() takes two
	 * readings a step: the firmware steps at every second sensor result): a bound on the
	 * step's time. */
	uint8_t sensor[2], echoes = 0;
	int16_t range[2];
	for (uint8_t j = 0, bj = 1; j < ROBOT_SONAR_COUNT && echoes < 2; j++, bj = (uint8_t)(bj << 1)) {
		int16_t r = range_mm(s->range_cm[j]);
		if ((s->fresh_mask & ~faulty & bj) && r > NAV_MEMORY_BLIND_MM + NAV_MEMORY_PAST_MM) {
			sensor[echoes] = j;
			range[echoes++] = r;
		}
	}
	if (!echoes)
		return;
	/* In the robot's frame, where each sensor's axis and place on the rim are constants. */
	uint8_t heading = view_256(st->heading, 0);
	for (uint8_t i = 0, bi = 1; i < ROBOT_SONAR_COUNT; i++, bi = (uint8_t)(bi << 1)) {
		if (!(remembered & bi))
			continue;
		int16_t dx = wdiff(n->mem[i].x, pose->x_mm), dy = wdiff(n->mem[i].y, pose->y_mm);
		int16_t x = robot_x(st, dx, dy);
		if (x <= 0)
			continue; /* beside or behind the centre: in no cone */
		int16_t y = robot_y(st, dx, dy);
		int16_t uc = 0, us = 0; /* its first direction in the robot's frame, when needed */
		for (uint8_t q = 0; q < echoes; q++) {
			int16_t r = range[q];
			const nav_sensor_t *k = &n->sensor[sensor[q]];
			/* from the sensor (R_body along its axis): along and across its axis */
			int16_t along = (int16_t)(mq(x, k->ax) + mq(y, k->ay) - R_BODY);
			if (along < NAV_MEMORY_BLIND_MM || r <= along + NAV_MEMORY_PAST_MM)
				continue;
			int16_t across = (int16_t)(mq(y, k->ax) - mq(x, k->ay));
			if ((across < 0 ? -across : across) > mq(along, NAV_MEMORY_SEEN_TAN_Q15))
				continue;
			/* ... seen from about where it was seen: a wall sends its echo back only near
			 * square to the beam, and one seen from elsewhere may be silent, not gone. The
			 * first direction in the robot's frame, in whole degrees (b x 1.40625), where
			 * the sine table needs no interpolation. */
			if (uc == 0 && us == 0) {
				uint8_t b = (uint8_t)(n->mem[i].view - heading);
				int32_t view = (int32_t)(uint16_t)((((uint16_t)b * 45u) >> 5) * 100u); /* cdeg */
				uc = fx_cos_q15(view);
				us = fx_sin_q15(view);
			}
			int16_t rx = (int16_t)(x - mq(R_BODY, k->ax)), ry = (int16_t)(y - mq(R_BODY, k->ay));
			if (mq(rx, uc) + mq(ry, us) >= mq(along, NAV_MEMORY_VIEW_COS_Q15)) {
				n->mem_used &= (uint8_t)~bi;
				break;
			}
		}
	}
}

static NOINLINE uint16_t memory_path_mm(const nav_t *n, const nav_pose_t *pose, step_t *st,
                                        int16_t hw, uint16_t path_mm)
{
	uint8_t remembered = (uint8_t)(n->mem_used & ~n->mem_live);
	int16_t best = (int16_t)(path_mm > 0x7FFF ? 0x7FFF : path_mm);
	for (uint8_t i = 0, bit = 1; i < ROBOT_SONAR_COUNT; i++, bit = (uint8_t)(bit << 1)) {
		if (!(remembered & bit))
			continue;
		int16_t dx, dy;
		int16_t rho = memory_offset(n, i, pose, &dx, &dy);
		int16_t y = robot_y(st, dx, dy);
		if (y > hw + rho || y < -hw - rho)
			continue;
		int16_t x = robot_x(st, dx, dy);
		if (x + rho < 0)
			continue;
		int16_t xn = (int16_t)(x - rho < 0 ? 0 : x - rho);
		if (xn < best) {
			best = xn;
			st->path_y = y;
		}
	}
	return (uint16_t)best < path_mm && best < 0x7FFF ? (uint16_t)best : path_mm;
}

/* ---- The side σ ------------------------------------------------------------------------- */

/* The freer side of P: rel0 = heading - bearing(P). Sensors whose axis points more than a
 * cone left of P count for the left, more than a cone right for the right; the side's
 * clearance is its smallest range (faulty: 0; no echo: beyond the rated range; no sensor
 * on that side: 0). Returns `tie` unless one side is NAV_SIDE_MARGIN_CM freer. */
static NOINLINE uint8_t freer_side(const nav_t *n, const nav_sonar_t *s, uint8_t faulty,
                                   int16_t rel0, uint8_t tie)
{
	uint16_t left = 0xFFFF, right = 0xFFFF;
	uint8_t have_left = 0, have_right = 0;
	for (uint8_t i = 0, bit = 1; i < ROBOT_SONAR_COUNT; i++, bit = (uint8_t)(bit << 1)) {
		int16_t rel = fx_wrap_cdeg((int32_t)rel0 + (int32_t)n->bearing_deg[i] * 100);
		uint16_t f;
		if (faulty & bit)
			f = 0;
		else if (s->range_cm[i] > ROBOT_SONAR_MAX_CM)
			f = ROBOT_SONAR_MAX_CM + 1;
		else
			f = s->range_cm[i];
		if (rel >= CONE_CDEG) {
			have_left = 1;
			if (f < left)
				left = f;
		} else if (rel <= -CONE_CDEG) {
			have_right = 1;
			if (f < right)
				right = f;
		}
	}
	if (!have_left)
		left = 0;
	if (!have_right)
		right = 0;
	uint16_t margin = NAV_SIDE_MARGIN_CM;
	if ((uint32_t)left >= (uint32_t)right + margin)
		return FUZZY_SIDE_L;
	if ((uint32_t)right >= (uint32_t)left + margin)
		return FUZZY_SIDE_R;
	return tie;
}

/* The σ policy (docs/design.md §4; nav.h, step 2). p in the line frame; beta = bearing of the line.
 * One obstacle is tracked (its world position and when it was last seen as P): outside the
 * band σ = -sign(α); a newly tracked obstacle in the band gets σ chosen; a tracked one that
 * comes back into the band keeps the σ it has. So an obstacle flips σ at most once (when it
 * leaves the band on the side opposite to its choice), never back and forth. */
static NOINLINE void side_update(nav_t *n, const nav_pose_t *pose, const nav_sonar_t *s,
                                 uint8_t faulty, const point_t *p, int16_t beta, int16_t cb,
                                 int16_t sb, uint32_t now_ms, nav_output_t *out)
{
	int16_t alpha = out->alpha_cdeg;
	uint16_t d_mm = out->d_mm;
	uint16_t *why = &out->why;
	if (n->side_hold && (uint16_t)((uint16_t)now_ms - n->band_ms) > NAV_SIDE_RELEASE_MS)
		n->side_hold = 0;
	if (!p->found)
		return;
	int32_t wx = pose->x_mm + mq(p->x, cb) - mq(p->y, sb);
	int32_t wy = pose->y_mm + mq(p->x, sb) + mq(p->y, cb);
	/* "Moved less than NAV_SIDE_SAME_MM + d/2": a return's nearest-the-line point shifts by up to
	 * r·sin 15° when it moves to a neighbouring cone, so the allowance grows with d. */
	uint8_t same = 0;
	if (n->side_hold) {
		int32_t dx = -(int32_t)wdiff(n->band_x_mm, wx), dy = -(int32_t)wdiff(n->band_y_mm, wy);
		int32_t lim = (int32_t)NAV_SIDE_SAME_MM + (int32_t)(d_mm / 2u);
		same = abs32(dx) < lim && abs32(dy) < lim && dx * dx + dy * dy < lim * lim; /* < 2^31 */
	}
	int16_t band = ze_band_cdeg();
	uint8_t away = (alpha > 0) ? FUZZY_SIDE_R : (alpha < 0) ? FUZZY_SIDE_L : n->side;
	if (alpha >= band || alpha <= -band) {
		n->side = away;
	} else if (same) {
		*why |= NAV_WHY_SIDE_HELD;
	} else {
		/* Away from P's side of the line, unless P is near it and one side is clearly
		 * freer; P exactly on the line and no side clearly freer: σ stays. */
		int16_t rel0 = fx_wrap_cdeg((int32_t)pose->heading_cdeg - beta - alpha);
		n->side = (alpha < NAV_SIDE_FREE_CDEG && alpha > -NAV_SIDE_FREE_CDEG)
		                  ? freer_side(n, s, faulty, rel0, away)
		                  : away;
		*why |= NAV_WHY_SIDE_CHOSEN;
	}
	n->side_hold = 1;
	n->band_x_mm = (uint16_t)wx;
	n->band_y_mm = (uint16_t)wy;
	n->band_ms = (uint16_t)now_ms;
}

/* ---- Speed schedule ---------------------------------------------------------------------- */

/* v_min at or below lo, v_max at or above hi, linear between (0 <= lo < hi < 2^15). */
static NOINLINE int16_t ramp(const nav_params_t *pr, uint16_t x, uint16_t lo, uint16_t hi)
{
	if (x <= lo)
		return (int16_t)pr->v_min_mm_s;
	if (x >= hi)
		return (int16_t)pr->v_max_mm_s;
	/* The same quotient in 16 bits when the product fits (a 16-bit division is ~200
	 * cycles on the AVR, a 32-bit one ~600). */
	uint32_t num = (uint32_t)(pr->v_max_mm_s - pr->v_min_mm_s) * (x - lo);
	uint16_t q = (num <= 0xFFFFu) ? (uint16_t)((uint16_t)num / (uint16_t)(hi - lo))
	                              : (uint16_t)(num / (hi - lo));
	return (int16_t)(pr->v_min_mm_s + q);
}

/* ---- Public -------------------------------------------------------------------------------- */

static const FLASH nav_params_t defaults = {
	.search_radius_mm = NAV_SEARCH_RADIUS_MM,
	.corridor_margin_mm = NAV_CORRIDOR_MARGIN_MM,
	.v_max_mm_s = NAV_V_MAX_MM_S,
	.v_min_mm_s = NAV_V_MIN_MM_S,
	.slow_mm = NAV_SLOW_MM,
	.stop_mm = NAV_STOP_MM,
	.path_margin_mm = NAV_PATH_MARGIN_MM,
	.goal_slow_mm = NAV_GOAL_SLOW_MM,
	.goal_tol_mm = NAV_GOAL_TOL_MM,
	.reflex_cm = NAV_REFLEX_CM,
	.kp_q8 = NAV_HEADING_KP_Q8,
	.omega_max_cdeg_s = NAV_OMEGA_MAX_CDEG_S,
	.stale_ms = NAV_STALE_MS,
};

void nav_params_default(nav_params_t *p)
{
	*p = defaults;
}

uint8_t nav_params_check(const nav_params_t *p)
{
	return p->v_min_mm_s <= p->v_max_mm_s && p->v_max_mm_s <= ROBOT_MAX_WHEEL_SPEED_MM_S &&
	       NAV_V_FAULT_MM_S >= p->v_min_mm_s && p->stop_mm < p->slow_mm && p->slow_mm <= 30000 &&
	       p->search_radius_mm >= 200 && p->search_radius_mm <= 4100 &&
	       p->corridor_margin_mm <= 1000 && p->path_margin_mm <= 1000 && p->goal_slow_mm >= 1 &&
	       p->goal_slow_mm <= 30000 && p->goal_tol_mm >= 1 && p->kp_q8 <= 20 * 256 &&
	       p->omega_max_cdeg_s <= 30000 && p->stale_ms <= 30000;
}

fuzzy_status_t nav_init(nav_t *n)
{
	memset(n, 0, sizeof *n);
	nav_params_default(&n->params);
	n->side = FUZZY_SIDE_L;
	int8_t deg[ROBOT_SONAR_COUNT];
	nav_default_bearings(deg);
	nav_set_bearings(n, deg);
	nav_set_p_cone(n, NAV_P_CONE_CDEG);
	nav_forget(n);
	sup_reset(&n->sup);
	fuzzy_status_t st = fuzzy_init(&n->engine, &fuzzy_obstacle_system);
	return st != FUZZY_OK ? st : sup_check(&n->engine);
}

void nav_default_bearings(int8_t deg[ROBOT_SONAR_COUNT])
{
	for (uint8_t i = 0; i < ROBOT_SONAR_COUNT; i++)
		deg[i] = default_bearing_deg[i];
}

uint8_t nav_bearings_check(const int8_t deg[ROBOT_SONAR_COUNT])
{
	for (uint8_t i = 0; i < ROBOT_SONAR_COUNT; i++) {
		if (deg[i] < -NAV_BEARING_MAX_DEG || deg[i] > NAV_BEARING_MAX_DEG)
			return 0;
		if (i > 0 && deg[i] <= deg[i - 1])
			return 0;
	}
	return 1;
}

uint8_t nav_set_bearings(nav_t *n, const int8_t deg[ROBOT_SONAR_COUNT])
{
	if (!nav_bearings_check(deg))
		return 0;
	for (uint8_t i = 0; i < ROBOT_SONAR_COUNT; i++) {
		int32_t bb = (int32_t)deg[i] * 100;
		n->bearing_deg[i] = deg[i];
		n->sensor[i].ax = fx_cos_q15(bb);
		n->sensor[i].ay = fx_sin_q15(bb);
	}
	return 1;
}

void nav_set_p_cone(nav_t *n, int16_t half_cdeg)
{
	if (half_cdeg < 0)
		half_cdeg = 0;
	if (half_cdeg > CONE_CDEG)
		half_cdeg = CONE_CDEG;
	n->p_cone_cdeg = half_cdeg;
}

void nav_set_goal(nav_t *n, int32_t x_mm, int32_t y_mm, uint16_t tol_mm)
{
	n->goal_x_mm = x_mm;
	n->goal_y_mm = y_mm;
	n->goal_tol_mm = tol_mm ? tol_mm : n->params.goal_tol_mm;
	n->has_goal = 1;
	n->side_hold = 0;
	n->goal_best_mm = 0xFFFF;
	sup_reset(&n->sup);
	if (n->mode == MODE_REACHED || n->mode == MODE_BLOCKED || n->mode == MODE_UNREACHABLE)
		n->mode = MODE_IDLE;
}

uint8_t nav_go(nav_t *n)
{
	if (!n->has_goal) {
		n->mode = MODE_IDLE;
		return 0;
	}
	n->mode = MODE_RUN;
	nav_forget(n);
	n->held_cdeg = 0;
	n->held_ms = 0;
	n->goal_best_mm = 0xFFFF;
	n->side_hold = 0;
	n->turn_dir = 0;
	n->escape = 0;
	n->escape_last = 0;
	sup_reset(&n->sup);
	return 1;
}

void nav_forget(nav_t *n)
{
	n->mem_used = 0;
	n->mem_live = 0;
}

void nav_stop(nav_t *n)
{
	n->mode = MODE_IDLE;
}

uint8_t nav_running(const nav_t *n)
{
	return n->mode == MODE_RUN;
}

/* ---- The step, in three phases ------------------------------------------------------------ */


/* Records fresh sensors; returns the stale ones (not fresh within stale_ms, or never). The
 * times are kept in 16 bits (ages below 65 s): a sensor found stale loses its seen bit
 * and stays stale until it is fresh again, so its age is never read once it could have
 * wrapped, as long as steps are less than 65536 - stale_ms ms apart (nav_step()). */
static NOINLINE uint8_t stale_sensors(nav_t *n, const nav_sonar_t *s, uint32_t now_ms)
{
	uint8_t stale = 0;
	uint16_t now = (uint16_t)now_ms;
	for (uint8_t i = 0, bit = 1; i < ROBOT_SONAR_COUNT; i++, bit = (uint8_t)(bit << 1)) {
		if (s->fresh_mask & bit) {
			n->fresh_ms[i] = now;
			n->seen_mask |= bit;
		} else if (!(n->seen_mask & bit) || (uint16_t)(now - n->fresh_ms[i]) > n->params.stale_ms) {
			stale |= bit;
		}
	}
	n->seen_mask &= (uint8_t)~stale;
	return stale;
}

/* Step 1 of nav.h: P, d and α. γ = heading - β, its cosine and sine kept in st. */
static NOINLINE void locate_p(nav_t *n, const nav_sonar_t *s, step_t *st, nav_output_t *out)
{
	point_t *p = &st->p;
	int16_t gamma = fx_wrap_cdeg((int32_t)st->heading - st->beta);
	st->cg = fx_cos_q15(gamma);
	st->sg = fx_sin_q15(gamma);
	find_p(n, st, s, ignored(out->blind_mask, s), out->goal_dist_mm);
	if (!p->found)
		return;
	out->has_p = 1;
	out->p_sensor = p->sensor;
	if (p->on_axis) {
		/* P on the sensor's axis: its bearing in the line frame is γ + the sensor's
		 * bearing, and d = R_body + r, both exact: no arctangent, no square root. */
		out->alpha_cdeg = fx_wrap_cdeg((int32_t)gamma + (int32_t)n->bearing_deg[p->sensor] * 100);
		out->d_mm = (uint16_t)(R_BODY + range_mm(s->range_cm[p->sensor]));
	} else {
		out->alpha_cdeg = fx_atan2_cdeg(p->y, p->x); /* bearing(P) - β: P is in the line frame */
		out->d_mm = fx_isqrt32((uint32_t)p->d2);
	}
}

/* Step 3 of nav.h: θ and the heading command (σ is already set). */
static NOINLINE void deflect(nav_t *n, const nav_sonar_t *s, step_t *st, nav_output_t *out)
{
	int16_t alpha = out->alpha_cdeg;
#if NAV_CONTROLLER_APF
	/* The baseline: the field's direction is the command; with a P it is also read as a
	 * θ from P's bearing, so that the clamp below applies to it as to the fuzzy θ. The
	 * goal's direction in the robot's frame is -γ. */
	uint8_t ignore = ignored(out->blind_mask, s);
	int16_t cmd = fx_wrap_cdeg((int32_t)st->heading +
	                           nav_apf_direction(n, s, ignore, st->cg, (int16_t)-st->sg, NULL));
	out->heading_cmd_cdeg = cmd;
	if (!st->p.found)
		return;
	int16_t th = fx_wrap_cdeg((int32_t)cmd - st->beta - alpha);
	out->theta_cdeg = th;
#else
	(void)s;
	if (!st->p.found)
		return;
	fuzzy_eval(&n->engine, fuzzy_d_from_mm(out->d_mm), alpha, n->side, &st->fz);
	int16_t th = st->fz.out;
	out->theta_cdeg = th;
#endif
	/* Never aim the swept path at P: |θ| >= asin(hw / d). asin(1/3) = 19.47°, so with
	 * |θ| >= 19.5° (every rule's output but a clipped sliver of PS/NS) and d >= 3 hw the
	 * bound holds already, and its arctangent and square root are skipped. */
	int16_t hw = (int16_t)(R_BODY + n->params.path_margin_mm);
	uint16_t ath = (uint16_t)(th < 0 ? -th : th);
	if (ath < 1950 || out->d_mm < 3u * (uint16_t)hw) {
		int16_t need = 9000;
		if (out->d_mm > (uint16_t)hw) {
			uint32_t dd = (uint32_t)out->d_mm * out->d_mm - (uint32_t)((int32_t)hw * hw);
			need = fx_atan2_cdeg(hw, fx_isqrt32(dd));
		}
		if ((int16_t)ath < need) {
			th = (th > 0 || (th == 0 && n->side == FUZZY_SIDE_L)) ? need : (int16_t)-need;
			out->why |= NAV_WHY_CLAMP;
		}
	}
	out->heading_cmd_cdeg = fx_wrap_cdeg((int32_t)st->beta + alpha + th);
}

/* ---- The supervisor's hook ---------------------------------------------------------------- */

/* What supervise() tells control(): the supervisor's mode, SUP_HOLD to turn in place, and
 * SUP_WALL_LEFT when the boundary followed is on the left. */
#define SUP_HOLD      0x80u
#define SUP_WALL_LEFT 0x40u
#define SUP_MODE_BITS 0x03u

/* The remembered returns (memory_path_mm()'s: no longer seen live) on the wall side of v:
 * the nearest across the heading beside or just ahead of the body, and the nearest ahead in
 * the strip of the body + 5 cm, mm from the centre (each point's disc, as memory_path_mm()
 * reads it), 0 for none. */
static NOINLINE void remembered_wall(const nav_t *n, const nav_pose_t *pose, const step_t *st,
                                     sup_view_t *v)
{
	int8_t wall = sup_wall_side(&n->sup);
	uint8_t remembered = (uint8_t)(n->mem_used & ~n->mem_live);
	uint16_t lat = 0, front = 0;
	for (uint8_t i = 0, bit = 1; i < ROBOT_SONAR_COUNT; i++, bit = (uint8_t)(bit << 1)) {
		if (!(remembered & bit))
			continue;
		int16_t dx, dy;
		int16_t rho = memory_offset(n, i, pose, &dx, &dy);
		int16_t y = robot_y(st, dx, dy), x = robot_x(st, dx, dy);
		int16_t ay = (int16_t)((y < 0 ? -y : y) - rho);
		if (ay < 0)
			ay = 0;
		if ((y > 0) == (wall > 0) && x >= -R_BODY && x <= 4 * R_BODY &&
		    (lat == 0 || (uint16_t)ay < lat))
			lat = (uint16_t)(ay ? ay : 1);
		int16_t ax = (int16_t)(x - rho);
		if (ax > 0 && ay <= R_BODY + 50 && (front == 0 || (uint16_t)ax < front))
			front = (uint16_t)ax;
	}
	v->mem_lateral_mm = lat;
	v->mem_front_mm = front;
}

/* The supervisor (supervisor.h), while driving: it may replace the heading command (boundary
 * following, a look toward the goal) or stop the run (goal unreachable). Its view is built
 * here, in a frame of its own that lives only for this call; the boundary rule base's
 * inference, when due, is left in st->sup for follow_turn(), called from nav_step() so
 * that the engine's frame does not stack on this one. Returns its mode | SUP_HOLD. */
static NOINLINE uint8_t supervise(nav_t *n, const nav_pose_t *pose, const nav_sonar_t *s,
                                  step_t *st, uint32_t now_ms, nav_output_t *out)
{
	sup_view_t v;
	sup_cmd_t c;
	v.x_mm = pose->x_mm;
	v.y_mm = pose->y_mm;
	v.heading_cdeg = st->heading;
	v.beta_cdeg = st->beta;
	v.goal_mm = out->goal_dist_mm;
	v.has_p = out->has_p;
	v.p_mm = out->d_mm;
	v.radius_mm = n->params.search_radius_mm;
	v.range_cm = s->range_cm;
	v.bearing_deg = n->bearing_deg;
	v.blind = out->blind_mask;
	v.sigma = n->side;
	v.now_ms = (uint16_t)now_ms;
	v.mem_lateral_mm = v.mem_front_mm = 0;
	if (sup_mode(&n->sup) == SUP_FOLLOW) /* only following reads them */
		remembered_wall(n, pose, st, &v);
	sup_decide(&n->sup, &v, &st->sup, &c);
	if (c.mode == SUP_UNREACHABLE) {
		n->mode = MODE_UNREACHABLE;
		out->state = NAV_UNREACHABLE;
		return SUP_UNREACHABLE;
	}
	if (c.mode != SUP_GOAL)
		out->heading_cmd_cdeg = c.heading_cdeg;
	return (uint8_t)(c.mode | (c.hold ? SUP_HOLD : 0) |
	                 (sup_wall_side(&n->sup) > 0 ? SUP_WALL_LEFT : 0));
}

/* The boundary rule base's turn that supervise() left due, onto the heading command. */
static NOINLINE void follow_turn(const nav_t *n, step_t *st, nav_output_t *out)
{
	sup_cmd_t c;
	c.heading_cdeg = out->heading_cmd_cdeg;
	sup_follow_turn(&n->engine, &st->sup, &c);
	out->heading_cmd_cdeg = c.heading_cdeg;
}

/* ---- Control: steps 4-6 of nav.h, while driving ------------------------------------------- */

/* Step 6's stop: the front blind (nav_config.h's masks) or every sensor blind. Sets the
 * reason bits; 1 when the robot must stop (state fault). */
static uint8_t blind_stop(uint8_t faulty, uint16_t *why)
{
	if (faulty == ALL_SENSORS)
		*why |= NAV_WHY_ALL_BLIND;
	uint8_t working = 0;
	for (uint8_t w = (uint8_t)(NAV_FRONT_ANY_MASK & ~faulty); w; w = (uint8_t)(w & (w - 1)))
		working++;
	if ((faulty & NAV_FRONT_NEED_MASK) || (NAV_FRONT_ANY_MASK != 0 && working < NAV_FRONT_ANY_MIN))
		*why |= NAV_WHY_FRONT_BLIND;
	return (*why & (NAV_WHY_ALL_BLIND | NAV_WHY_FRONT_BLIND)) != 0;
}

/* The reflex: the working front sensor (NAV_REFLEX_MASK) with the nearest raw range below
 * reflex_cm, or -1. It looks at raw ranges only, not at P or the fuzzy path. */
static int8_t reflex_sensor(const nav_t *n, const nav_sonar_t *s, uint8_t faulty)
{
	int8_t close = -1;
	uint16_t close_cm = n->params.reflex_cm;
	for (uint8_t i = 0, bit = 1; i < ROBOT_SONAR_COUNT; i++, bit = (uint8_t)(bit << 1)) {
		if ((NAV_REFLEX_MASK & ~ignored(faulty, s) & bit) && s->range_cm[i] < close_cm) {
			close_cm = s->range_cm[i];
			close = (int8_t)i;
		}
	}
	return close;
}

/* The escape drive (nav.h step 5): an escape turn that has found a way hands over to it,
 * which holds the heading found for a while, so that a command pointing back into the
 * obstacle does not turn the robot straight back. The last escape is forgotten once
 * neither its drive nor its memory reads it: its time is kept in 16 bits. Following a
 * boundary (not seeking), the supervisor's heading is not overridden. */
static void escape_drive(nav_t *n, const step_t *st, uint8_t held, uint8_t seeking, uint32_t now_ms,
                         nav_output_t *out, uint16_t *why)
{
	if (n->escape_last != 0 && (uint16_t)((uint16_t)now_ms - n->escape_ms) >= ESCAPE_FORGET_MS)
		n->escape_last = 0;
	if (!held && n->escape != 0) {
		n->escape_last = n->escape;
		n->escape = 0;
		n->escape_heading = st->heading;
		n->escape_ms = (uint16_t)now_ms;
	}
	if (!held && seeking && n->escape_last != 0 &&
	    (uint16_t)((uint16_t)now_ms - n->escape_ms) < NAV_ESCAPE_DRIVE_MS) {
		out->heading_cmd_cdeg = n->escape_heading;
		*why |= NAV_WHY_ESCAPE_DRIVE;
	}
}

/* Heading controller: ω = Kp · (heading command - heading), saturated; near ±180° the turn
 * keeps its direction. *err gets the wrapped heading error (cdeg, |err| < 18000). */
static int16_t heading_rate(nav_t *n, const step_t *st, int16_t heading_cmd, int16_t *err)
{
	const nav_params_t *pr = &n->params;
	int16_t e = fx_wrap_cdeg((int32_t)heading_cmd - st->heading);
	*err = e;
	if (e > NAV_TURN_KEEP_CDEG && n->turn_dir < 0)
		e = (int16_t)(e - 36000);
	else if (e < -NAV_TURN_KEEP_CDEG && n->turn_dir > 0)
		e = (int16_t)(e + 36000);
	if (e != 0)
		n->turn_dir = (e > 0) ? 1 : -1;
	/* e·kp / 256 rounded toward 0, as a shift of |e|·kp: a signed 32-bit division costs
	 * ~600 cycles on the AVR. |e| < 19000, kp <= 5120: the product fits 27 bits. */
	uint16_t ae = (uint16_t)(e < 0 ? -e : e);
	int32_t w32 = (int32_t)(((uint32_t)ae * pr->kp_q8) >> 8);
	if (e < 0)
		w32 = -w32;
	int16_t w_max = (int16_t)pr->omega_max_cdeg_s;
	return (w32 > w_max) ? w_max : (w32 < -w_max) ? (int16_t)-w_max : (int16_t)w32;
}

/* Speed schedule (nav.h step 4): the smallest of the limits, then v·cos(heading error), or
 * *hold = 1 (turn in place) beyond NAV_TURN_IN_PLACE_CDEG. Following a boundary, P (on the
 * line to the goal) is the wall being followed: the swept path alone slows the robot. */
static int16_t speed_limit(const nav_t *n, const step_t *st, const nav_output_t *out,
                           uint8_t seeking, int16_t err, uint8_t *hold, uint16_t *why)
{
	const nav_params_t *pr = &n->params;
	int16_t v = (int16_t)pr->v_max_mm_s, lim;
	uint16_t obst = out->path_mm;
	if (seeking && st->p.found && out->d_mm < obst)
		obst = out->d_mm;
	if (obst < pr->slow_mm && (lim = ramp(pr, obst, pr->stop_mm, pr->slow_mm)) < v) {
		v = lim;
		*why |= NAV_WHY_SLOW_OBST;
	}
	uint32_t beyond = out->goal_dist_mm - goal_inner(n); /* > 0: not reached */
	if (beyond < pr->goal_slow_mm && (lim = ramp(pr, (uint16_t)beyond, 0, pr->goal_slow_mm)) < v) {
		v = lim;
		*why |= NAV_WHY_SLOW_GOAL;
	}
	if (out->blind_mask) {
		*why |= NAV_WHY_SLOW_FAULT;
		if (v > (int16_t)NAV_V_FAULT_MM_S)
			v = (int16_t)NAV_V_FAULT_MM_S;
	}
	if (err > (int16_t)NAV_TURN_IN_PLACE_CDEG || err < -(int16_t)NAV_TURN_IN_PLACE_CDEG) {
		*hold = 1;
		*why |= NAV_WHY_HEADING;
	} else {
		v = (int16_t)(v - mq(v, (int16_t)(FX_Q15_ONE - fx_cos_q15(err)))); /* v·cos, exact at 0 */
	}
	return v;
}

/* Forward motion held by an obstacle: turn in place, one way, until the way is clear (an
 * escape turn, nav.h step 5). The way: away from the return that stops the robot when it
 * is clearly to one side of the path (turning toward it keeps it in the path), else the
 * last escape's if it was recent (repeated escapes go round the obstacle), else the
 * controller's if it is turning hard, else away from the reflex's return, else toward σ.
 * Kept while held, whatever the controller says next: with obstacles on both sides its
 * command can flip every step. Following a boundary (sup, what supervise() said), the way
 * is away from the wall followed. Turning in place is always safe for a round body. Returns
 * the turn rate. */
static int16_t escape_turn(nav_t *n, const step_t *st, uint8_t faulty, uint8_t path_stop,
                           int8_t close, int16_t w, uint8_t sup, uint32_t now_ms)
{
	int16_t esc = (int16_t)NAV_OMEGA_ESCAPE_CDEG_S;
	uint8_t edge = edges_blind(faulty);
	if (edge == EDGE_RIGHT)
		n->escape = 1; /* never toward a blind edge (blind_edge_turn()) */
	else if (edge == EDGE_LEFT)
		n->escape = -1;
	if (n->escape == 0) {
		int16_t py = st->path_y;
		if ((sup & SUP_MODE_BITS) != SUP_GOAL) /* following: away from the wall, round it */
			n->escape = (sup & SUP_WALL_LEFT) ? -1 : 1;
		else if (path_stop && (py > NAV_ESCAPE_SIDE_MM || py < -NAV_ESCAPE_SIDE_MM))
			n->escape = (py > 0) ? -1 : 1;
		else if (n->escape_last != 0 &&
		         (uint16_t)((uint16_t)now_ms - n->escape_ms) < NAV_ESCAPE_MEMORY_MS)
			n->escape = n->escape_last;
		else if (w >= esc || w <= -esc)
			n->escape = (w > 0) ? 1 : -1;
		else if (close < 0 || close == CENTRE_SENSOR)
			n->escape = (n->side == FUZZY_SIDE_L) ? 1 : -1;
		else
			n->escape = (close < CENTRE_SENSOR) ? 1 : -1;
	}
	if ((n->escape > 0) ? (w < esc) : (w > -esc))
		w = (n->escape > 0) ? esc : (int16_t)-esc;
	return w;
}

/* Turning toward a blind edge cone (nav_config.h, NAV_BLIND_TURN_CDEG_PER_MM): no sensor
 * looks beside the robot, and turning toward the blind edge brings what is there into the
 * front without any sensor seeing it, while driving forward carries what the front cones
 * saw back along the side. So the robot turns toward a blind edge only while driving, no
 * faster than NAV_BLIND_TURN_CDEG_PER_MM per mm/s of forward speed; a turn in place toward
 * it goes the other way round instead, and with both edges blind the robot arcs forward
 * at the slowest speed unless something holds it. Returns ω; may raise *v. */
static int16_t blind_edge_turn(const nav_t *n, uint8_t faulty, uint8_t held, int16_t w, int16_t *v,
                               uint16_t *why)
{
	uint8_t edge = edges_blind(faulty);
	uint8_t toward = (w < 0) ? EDGE_RIGHT : (w > 0) ? EDGE_LEFT : EDGE_NONE;
	if (!(edge & toward))
		return w;
	/* With the edge's front neighbour blind too, nothing clears that side ahead either: no
	 * turn toward it at all, only the other way round. */
	uint8_t side_blind =
			(uint8_t)(faulty & ((toward == EDGE_RIGHT) ? 0x02 : (1u << (ROBOT_SONAR_COUNT - 2))));
	int32_t lim = side_blind ? 0 : (int32_t)*v * NAV_BLIND_TURN_CDEG_PER_MM;
	int16_t aw = (int16_t)(w < 0 ? -w : w);
	if (aw <= lim)
		return w;
	*why |= NAV_WHY_SLOW_FAULT;
	if (*v == 0 && edge != EDGE_BOTH) { /* in place: the other way round */
		if (aw < (int16_t)NAV_OMEGA_ESCAPE_CDEG_S)
			aw = (int16_t)NAV_OMEGA_ESCAPE_CDEG_S;
		return (int16_t)(w < 0 ? aw : -aw);
	}
	if (*v == 0 && !held && !side_blind) { /* both edges blind: an arc, at the slowest speed */
		*v = (int16_t)n->params.v_min_mm_s;
		lim = (int32_t)*v * NAV_BLIND_TURN_CDEG_PER_MM;
	}
	return (int16_t)(w < 0 ? -lim : lim);
}

/* A hold that turning cannot resolve (nav.h step 5): forward motion held by an obstacle
 * while the robot has turned a full circle in place without finding a way, or could not
 * turn at all for NAV_BLOCKED_MS. Returns 1 when the robot is boxed in. */
static uint8_t boxed_in(nav_t *n, const step_t *st, uint8_t held, int16_t w, uint32_t now_ms)
{
	if (!held) {
		n->held_cdeg = 0;
		n->held_ms = (uint16_t)now_ms;
		n->held_heading = st->heading;
		return 0;
	}
	int16_t turned = fx_wrap_cdeg((int32_t)st->heading - n->held_heading);
	n->held_heading = st->heading;
	uint16_t at = (uint16_t)(turned < 0 ? -turned : turned);
	n->held_cdeg = (uint16_t)(n->held_cdeg + at > 36000u ? 36000u : n->held_cdeg + at);
	if (w != 0)
		n->held_ms = (uint16_t)now_ms;
	return n->held_cdeg >= 36000u || (uint16_t)((uint16_t)now_ms - n->held_ms) >= NAV_BLOCKED_MS;
}

/* Looking round a blind front cone (nav_config.h, NAV_LOOK_CDEG): the heading command
 * swings by a triangle of ±NAV_LOOK_CDEG over NAV_LOOK_PERIOD_MS while a front cone is
 * blind, so that its neighbours sweep the direction it would have seen. Only while driving
 * freely (control()): not with a collision point P, where the swing could aim the swept
 * path at P, and not in the goal approach, where the speed falls to the goal and a swing
 * would make the robot circle the goal instead of reaching its centre. */
static int16_t look_offset(uint8_t faulty, uint32_t now_ms)
{
	if (!(faulty & NAV_REFLEX_MASK))
		return 0;
	uint16_t ph = (uint16_t)((uint16_t)now_ms & (NAV_LOOK_PERIOD_MS - 1));
	uint16_t q = NAV_LOOK_PERIOD_MS / 4;
	/* 0 at ph = 0, +A at a quarter, 0 at a half, -A at three quarters. */
	int32_t t = (ph < q) ? ph : (ph < 3 * q) ? (int32_t)(2 * q) - ph : (int32_t)ph - 4 * q;
	return (int16_t)(t * NAV_LOOK_CDEG / q);
}

/* Steps 4-6 of nav.h: ω, v and the stops, while driving; sup: what supervise() said. */
static NOINLINE void control(nav_t *n, const nav_sonar_t *s, const step_t *st, uint32_t now_ms,
                             uint8_t sup, nav_output_t *out)
{
	uint8_t seeking = (sup & SUP_MODE_BITS) == SUP_GOAL;
	uint16_t why = out->why;
	if (blind_stop(out->blind_mask, &why)) {
		out->state = NAV_FAULT;
		out->why = why;
		return;
	}

	/* What holds forward motion: a return in the swept path within the stopping distance,
	 * and the reflex. */
	uint8_t path_stop = out->path_mm < n->params.stop_mm;
	if (path_stop)
		why |= NAV_WHY_STOP_DIST;
	int8_t close = reflex_sensor(n, s, out->blind_mask);
	uint8_t held = path_stop || close >= 0;

	escape_drive(n, st, held, seeking, now_ms, out, &why);
	if (!held && !st->p.found && !(why & NAV_WHY_ESCAPE_DRIVE) &&
	    out->goal_dist_mm > n->params.goal_slow_mm)
		out->heading_cmd_cdeg =
				fx_wrap_cdeg((int32_t)out->heading_cmd_cdeg + look_offset(out->blind_mask, now_ms));
	int16_t err;
	int16_t w = heading_rate(n, st, out->heading_cmd_cdeg, &err);
	uint8_t hold = (sup & SUP_HOLD) != 0;
	int16_t v = speed_limit(n, st, out, seeking, err, &hold, &why);
	if (held) {
		w = escape_turn(n, st, out->blind_mask, path_stop, close, w, sup, now_ms);
		why |= NAV_WHY_ESCAPE;
		hold = 1;
	}
	if (close >= 0)
		why |= NAV_WHY_REFLEX;
	if (hold || v < 0)
		v = 0;
	w = blind_edge_turn(n, out->blind_mask, held, w, &v, &why);
	if (boxed_in(n, st, held, w, now_ms)) {
		n->mode = MODE_BLOCKED;
		out->state = NAV_BLOCKED;
		out->why = why;
		return;
	}
	out->state = v == 0        ? NAV_TURNING
	             : !seeking    ? NAV_FOLLOWING
	             : st->p.found ? NAV_AVOIDING
	                           : NAV_DRIVING;
	out->v_mm_s = v;
	out->omega_cdeg_s = w;
	out->why = why;
}

/* ---- The step ------------------------------------------------------------------------------ */

/* The output before any phase: zeroed, the latched state, the sensors' health (perception
 * runs while idle too, so that telemetry shows what the robot would do). */
static NOINLINE void perceive(nav_t *n, const nav_sonar_t *s, uint32_t now_ms, step_t *st,
                              nav_output_t *out)
{
	uint8_t stale = stale_sensors(n, s, now_ms);
	uint8_t faulty = (uint8_t)((s->fault_mask | stale) & ALL_SENSORS);
	st->p.found = 0;
	st->path_y = 0;
	memset(out, 0, sizeof *out);
	out->state = (n->mode == MODE_REACHED)       ? NAV_REACHED
	             : (n->mode == MODE_BLOCKED)     ? NAV_BLOCKED
	             : (n->mode == MODE_UNREACHABLE) ? NAV_UNREACHABLE
	                                             : NAV_IDLE;
	out->why = stale ? NAV_WHY_STALE : 0;
	out->side = n->side;
	out->heading_cmd_cdeg = st->heading;
	out->blind_mask = faulty;
}

/* The navigation line (nav.h, step 1's frame): β, its cosine and sine, and the goal
 * distance; within the goal tolerance the run ends (reached, latched until nav_go()). */
static NOINLINE void goal_line(nav_t *n, const nav_pose_t *pose, step_t *st, nav_output_t *out)
{
	int32_t gdx = n->goal_x_mm - pose->x_mm, gdy = n->goal_y_mm - pose->y_mm;
	/* β, then |goal - robot| as the goal vector's projection on e(β): two sines and two
	 * multiplies, where a square root costs ~1000 cycles on the AVR; e(β) is needed anyway
	 * to place P in the world (side_update). The two products round down, each by < 1
	 * (hence + 1), and FX_Q15_ONE is 32767, not 32768 (hence + 2·(gd >> 16), a whole-word
	 * shift). Error: within 2 mm up to 30 m (the tables' sines are within 2 Q15 steps,
	 * atan2 within 0.02°). */
	st->beta = fx_atan2_cdeg(gdy, gdx);
	st->cb = fx_cos_q15(st->beta);
	st->sb = fx_sin_q15(st->beta);
	int32_t gd = fx_mul_q15(gdx, st->cb) + fx_mul_q15(gdy, st->sb) + 1;
	gd += (gd >> 16) * 2;
	out->goal_dist_mm = (uint32_t)(gd < 0 ? 0 : gd);
	out->heading_cmd_cdeg = st->beta;
	/* Reached at the goal's centre, not at the tolerance's edge (where any odometry error
	 * in the wrong direction fails it): within goal_inner(), or inside the tolerance once
	 * the distance grows again by NAV_GOAL_PASS_MM (the robot is passing by). */
	uint32_t gd_mm = out->goal_dist_mm;
	if (n->mode == MODE_RUN && gd_mm <= n->goal_tol_mm) {
		if (gd_mm < n->goal_best_mm)
			n->goal_best_mm = (uint16_t)gd_mm;
		if (gd_mm <= goal_inner(n) || gd_mm > (uint32_t)n->goal_best_mm + NAV_GOAL_PASS_MM) {
			n->mode = MODE_REACHED;
			out->state = NAV_REACHED;
		}
	}
	if (n->mode == MODE_REACHED)
		out->why |= NAV_WHY_REACHED;
}

void nav_step(nav_t *n, const nav_pose_t *pose, const nav_sonar_t *s, uint32_t now_ms,
              nav_output_t *out)
{
	/* One phase after another, each called from here, so that the stack holds one phase's
	 * frame at a time. */
	step_t work, *st = &work;
	st->heading = fx_wrap_cdeg(pose->heading_cdeg);
	perceive(n, s, now_ms, st, out);
	int16_t hw = (int16_t)(R_BODY + n->params.path_margin_mm);
	out->path_mm = path_clear_mm(n, st, s, ignored(out->blind_mask, s), hw, n->params.slow_mm,
	                             &st->path_y);
	if (n->has_goal) {
		goal_line(n, pose, st, out);
		locate_p(n, s, st, out);
		/* The heading's cosine and sine from β and γ = heading - β: 4 multiplies, where
		 * two sines cost 10 times that. */
		st->ch = unit_sum(mq(st->cb, st->cg), (int16_t)-mq(st->sb, st->sg));
		st->sh = unit_sum(mq(st->sb, st->cg), mq(st->cb, st->sg));
	} else {
		st->ch = fx_cos_q15(st->heading);
		st->sh = fx_sin_q15(st->heading);
	}
	/* The memory, and the remembered returns in the swept path. */
	memory_update(n, pose, s, ignored(out->blind_mask, s), st);
	memory_seen_past(n, pose, s, out->blind_mask, st);
	out->path_mm = memory_path_mm(n, pose, st, hw, out->path_mm);
	if (!n->has_goal) {
		out->why |= NAV_WHY_NO_GOAL;
		return;
	}
	side_update(n, pose, s, out->blind_mask, &st->p, st->beta, st->cb, st->sb, now_ms, out);
	out->side = n->side;
	deflect(n, s, st, out);
	if (n->mode != MODE_RUN)
		return;
	uint8_t sup = supervise(n, pose, s, st, now_ms, out);
	if (n->mode != MODE_RUN)
		return;
	if (st->sup.wall != 0)
		follow_turn(n, st, out);
	control(n, s, st, now_ms, sup, out);
}

static const FLASH char name_idle[] = "idle";
static const FLASH char name_drive[] = "drive";
static const FLASH char name_avoid[] = "avoid";
static const FLASH char name_turn[] = "turn";
static const FLASH char name_reached[] = "reached";
static const FLASH char name_blocked[] = "blocked";
static const FLASH char name_fault[] = "fault";
static const FLASH char name_yield[] = "yield";
static const FLASH char name_follow[] = "follow";
static const FLASH char name_unreachable[] = "unreachable";
static const FLASH char name_unknown[] = "?";
static const FLASH char *const FLASH state_names[NAV_STATE_COUNT] = {
	[NAV_IDLE] = name_idle,        [NAV_DRIVING] = name_drive,
	[NAV_AVOIDING] = name_avoid,   [NAV_TURNING] = name_turn,
	[NAV_REACHED] = name_reached,  [NAV_BLOCKED] = name_blocked,
	[NAV_FAULT] = name_fault,      [NAV_YIELD] = name_yield,
	[NAV_FOLLOWING] = name_follow, [NAV_UNREACHABLE] = name_unreachable,
};

const FLASH char *nav_state_name(uint8_t state)
{
	return state < NAV_STATE_COUNT ? state_names[state] : name_unknown;
}
