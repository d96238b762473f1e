/*
 * nav.c: the navigation step of nav.h.
 *
 * Geometry in a frame (the navigation line's for P, the robot heading's for the swept path):
 * sensor i sits at S = ROBOT_BODY_RADIUS_MM · e(ψ), ψ its axis angle in that frame; a
 * return of range r lies on the arc S + r · e(ψ + φ), |φ| <= cone. Each arc is examined at
 * 2·NAV_ARC_HALF_SAMPLES + 1 evenly spaced points (the two ends included), at its exact
 * crossings with the horizontal lines that matter (y = 0 for P, y = ±half width for the
 * swept path), each crossing one integer square root, and (for P) at its extreme y, where it
 * runs parallel to the line. Those candidates make both searches exact where it counts: the
 * smallest |y| of an arc is 0 at a crossing, or at an end, or at that extreme; the smallest x
 * within a strip is at an end or at a strip edge. Where the search radius or the goal cuts
 * an arc, the cut is resolved to the sample spacing (5°: 9 cm at 1 m, well inside the
 * sensor's own ±15° uncertainty). An arc whose two ends lie beyond the same edge of the
 * region, and which cannot bulge back into it, is dropped after those two points.
 *
 * Formats: frame coordinates in mm as int16 (arcs reach 4.2 m); unit vectors in Q15;
 * angles in cdeg; squared lengths in int32 (< 2^26). Products of a length and a Q15 factor
 * are 16 x 16 -> 32-bit multiplies, which the AVR does in a few dozen cycles.
 */
#include "nav.h"

#include <stddef.h>

#include "fixmath.h"
#include "pins.h"

_Static_assert(SONAR_COUNT == NAV_SONAR_COUNT, "nav.h and pins.h disagree on the sonar count");

static const FLASH int8_t bearing_deg[] = ROBOT_SONAR_BEARINGS_DEG;
_Static_assert(sizeof bearing_deg == NAV_SONAR_COUNT, "robot.h must give one bearing per sonar");

#define CONE_CDEG     ((int16_t)(ROBOT_SONAR_CONE_HALF_DEG * 100))
#define ALL_SENSORS   ((uint8_t)((1u << NAV_SONAR_COUNT) - 1u))
#define CENTRE_SENSOR (NAV_SONAR_COUNT / 2)
#define R_BODY        ((int16_t)ROBOT_BODY_RADIUS_MM)

enum { MODE_IDLE, MODE_RUN, MODE_REACHED };

/* ---- Small fixed-point helpers ---------------------------------------------------------- */

/* a · q (Q15), for |a| < 2^15, rounded to nearest: a 16 x 16 multiply. The high word of
 * the doubled product is (a·q) >> 15 without the AVR's 15-step shift loop (|a·q| < 2^30,
 * so doubling and rounding cannot overflow). Out of line: it is used 30 times. */
static __attribute__((noinline)) int16_t mq(int16_t a, int16_t q)
{
	return (int16_t)((((int32_t)a * q) * 2 + 0x8000) >> 16);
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

/* Half width of the ZE band, read from the fuzzy tables (|α| below it: ZE fires). */
static int16_t ze_band_cdeg(void)
{
	return fuzzy_obstacle_system.in[1].terms[FUZZY_ZE].d;
}

/* ---- Arcs ----------------------------------------------------------------------------------- */

typedef struct {
	int16_t c, s;     /* axis direction in the frame, Q15 */
	int16_t sx, sy;   /* sensor position in the frame, mm */
	int16_t r;        /* range, mm */
	int16_t rc, rs;   /* r·c, r·s */
} arc_t;

static void arc_make(arc_t *a, int16_t c, int16_t s, int16_t r)
{
	a->c = c;
	a->s = s;
	a->sx = mq(R_BODY, c);
	a->sy = mq(R_BODY, s);
	a->r = r;
	a->rc = mq(r, c);
	a->rs = mq(r, s);
}

/* Arc point k (-NAV_ARC_HALF_SAMPLES..NAV_ARC_HALF_SAMPLES; k < 0 is clockwise of the axis). */
static void arc_point(const nav_t *n, const arc_t *a, int8_t k, int16_t *x, int16_t *y)
{
	uint8_t m = (uint8_t)(k < 0 ? -k : k);
	int16_t cp = n->arc_cos[m], sp = (k < 0) ? (int16_t)-n->arc_sin[m] : n->arc_sin[m];
	*x = (int16_t)(a->sx + mq(a->rc, cp) - mq(a->rs, sp));
	*y = (int16_t)(a->sy + mq(a->rs, cp) + mq(a->rc, sp));
}

/* The arc's crossings with the line y = y0: up to two x values, returns how many. A circle
 * point S + w (|w| = r) is on the arc when w · e(ψ) >= r · cos(cone). The half chord q is
 * taken in quarter millimetres: whole ones would misjudge the cone's edge by up to 0.6° on
 * a 10 cm return. Magnitudes: 16 r² < 2^28; each product < 2^29. */
static __attribute__((noinline)) uint8_t arc_cross_y(const nav_t *n, const arc_t *a, int16_t y0,
                                                     int16_t xs[2])
{
	int32_t dy = (int32_t)y0 - a->sy;
	if (abs32(dy) > a->r)
		return 0;
	int16_t q4 = (int16_t)fx_isqrt32((uint32_t)((int32_t)a->r * a->r - dy * dy) << 4);
	int32_t lim = 4 * (int32_t)a->r * n->arc_cos[NAV_ARC_HALF_SAMPLES];
	int32_t dys = 4 * dy * a->s, qc = (int32_t)q4 * a->c;
	int16_t q = (int16_t)((q4 + 2) >> 2);
	uint8_t count = 0;
	if (qc + dys >= lim)
		xs[count++] = (int16_t)(a->sx + q);
	if (q4 != 0 && -qc + dys >= lim)
		xs[count++] = (int16_t)(a->sx - q);
	return count;
}

/* ---- Searching the arcs -------------------------------------------------------------------- */

typedef struct {
	uint8_t found, sensor;
	int16_t x, y;      /* in the search's frame, mm */
	int32_t d2;        /* x² + y² */
} point_t;

/* Where a search looks, and what it prefers. */
typedef struct {
	int16_t half_width;  /* |y| <= half_width */
	int16_t x_max;       /* 0 <= x <= x_max */
	int32_t r2;          /* x² + y² <= r2 */
	uint8_t near_line;   /* 1: the point nearest y = 0, then nearest the origin (P);
	                        0: the point of smallest x (the swept path) */
} region_t;

/* Keeps (x, y) in *best when it is inside the region and preferred to what *best holds. */
static __attribute__((noinline)) void region_try(const region_t *g, point_t *best, int16_t x,
                                                 int16_t y)
{
	if (x < 0 || x > g->x_max || y > g->half_width || y < -g->half_width)
		return;
	int32_t d2 = (int32_t)x * x + (int32_t)y * y;
	if (d2 > g->r2)
		return;
	if (best->found) {
		if (g->near_line) {
			int16_t ay = (int16_t)(y < 0 ? -y : y), by = (int16_t)(best->y < 0 ? -best->y : best->y);
			if (ay > by || (ay == by && d2 >= best->d2))
				return;
		} else if (x >= best->x) {
			return;
		}
	}
	best->found = 1;
	best->x = x;
	best->y = y;
	best->d2 = d2;
}

/* Offers every candidate point of arc a to the region (see the top of the file). */
static __attribute__((noinline)) void scan_arc(const nav_t *n, const arc_t *a, const region_t *g,
                                               point_t *best)
{
	/* Along an arc, y = sy + r sin t has its only extreme at t = ±90°. Unless the arc
	 * contains the direction that would bring it back (-90° when beyond +hw, +90° when
	 * beyond -hw), both ends beyond the same edge put the whole arc outside: most side arcs
	 * end here, two points into the search. */
	int16_t xa, ya, xb, yb, hw = g->half_width, edge = n->arc_cos[NAV_ARC_HALF_SAMPLES];
	arc_point(n, a, -NAV_ARC_HALF_SAMPLES, &xa, &ya);
	arc_point(n, a, NAV_ARC_HALF_SAMPLES, &xb, &yb);
	if ((ya > hw && yb > hw && a->s > -edge) || (ya < -hw && yb < -hw && a->s < edge))
		return;
	region_try(g, best, xa, ya);
	region_try(g, best, xb, yb);
	for (int8_t j = -NAV_ARC_HALF_SAMPLES + 1; j < NAV_ARC_HALF_SAMPLES; j++) {
		int16_t x, y;
		arc_point(n, a, j, &x, &y);
		region_try(g, best, x, y);
	}
	/* Crossings: the line itself for P, the strip's edges for the swept path. */
	for (int8_t e = g->near_line ? 0 : -1; e <= (g->near_line ? 0 : 1); e += 2) {
		int16_t xs[2], y0 = (int16_t)(e * g->half_width);
		uint8_t m = arc_cross_y(n, a, y0, xs);
		for (uint8_t j = 0; j < m; j++)
			region_try(g, best, xs[j], y0);
	}
	/* The arc's extreme y, where it runs parallel to the line: there |y| is flat, and the
	 * samples would resolve its place along x poorly. */
	if (g->near_line && (a->s >= edge || -a->s >= edge))
		region_try(g, best, a->sx, (int16_t)(a->sy + (a->s > 0 ? a->r : -a->r)));
}

/* The search over the working sensors' arcs, the frame rotated by gamma from the robot's
 * heading frame (cg, sg: its cosine and sine). For P: the nearest sensor's best point. */
static __attribute__((noinline)) void search(const nav_t *n, const nav_sonar_t *s, uint8_t faulty,
                                             int16_t cg, int16_t sg, const region_t *g, point_t *p)
{
	*p = (point_t){ 0, 0, 0, 0, 0 };
	for (uint8_t i = 0; i < NAV_SONAR_COUNT; i++) {
		int16_t r = range_mm(s->range_cm[i]);
		if ((faulty & (1u << i)) || r == 0)
			continue;
		arc_t a;
		arc_make(&a, unit_sum(mq(n->axis_cos[i], cg), (int16_t)-mq(n->axis_sin[i], sg)),
		         unit_sum(mq(n->axis_sin[i], cg), mq(n->axis_cos[i], sg)), r);
		if (g->near_line) {
			point_t best = { 0, i, 0, 0, 0 };
			scan_arc(n, &a, g, &best);
			if (best.found && (!p->found || best.d2 < p->d2)) {
				*p = best;
				p->sensor = i;
			}
		} else {
			scan_arc(n, &a, g, p); /* one strip for all: the smallest x of any arc */
		}
	}
}

/* P per nav.h, in the navigation-line frame; gamma = heading - β. */
static void find_p(const nav_t *n, const nav_sonar_t *s, uint8_t faulty, int16_t gamma,
                   uint32_t goal_dist, point_t *p)
{
	const nav_params_t *pr = &n->params;
	region_t g;
	g.half_width = (int16_t)(R_BODY + pr->corridor_margin_mm);
	g.x_max = (int16_t)(goal_dist > 0x7FFF ? 0x7FFF : goal_dist);
	g.r2 = (int32_t)pr->search_radius_mm * pr->search_radius_mm;
	g.near_line = 1;
	search(n, s, faulty, fx_cos_q15(gamma), fx_sin_q15(gamma), &g, p);
}

/* Distance ahead (mm, along the heading) of the nearest return inside the strip of half
 * width hw around the heading, or NAV_PATH_CLEAR. */
static uint16_t path_clear_mm(const nav_t *n, const nav_sonar_t *s, uint8_t faulty, int16_t hw)
{
	region_t g = { hw, 0x7FFF, 0x7FFFFFFFL, 0 };
	point_t p;
	search(n, s, faulty, FX_Q15_ONE, 0, &g, &p);
	return p.found ? (uint16_t)p.x : NAV_PATH_CLEAR;
}

/* ---- The side σ ------------------------------------------------------------------------- */

/* The freer side of P: rel0 = heading - bearing(P). Sensors whose axis points more than a
 * cone left of P count for the left, more than a cone right for the right; the side's
 * clearance is its smallest range (faulty: 0; no echo: beyond the rated range; no sensor
 * on that side: 0). Returns `tie` unless one side is side_margin_cm freer. */
static __attribute__((noinline)) uint8_t freer_side(const nav_t *n, const nav_sonar_t *s,
                                                    uint8_t faulty, int16_t rel0, uint8_t tie)
{
	uint16_t left = 0xFFFF, right = 0xFFFF;
	uint8_t have_left = 0, have_right = 0;
	for (uint8_t i = 0; i < NAV_SONAR_COUNT; i++) {
		int16_t rel = fx_wrap_cdeg((int32_t)rel0 + (int32_t)bearing_deg[i] * 100);
		uint16_t f;
		if (faulty & (1u << i))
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
	uint16_t margin = n->params.side_margin_cm;
	if ((uint32_t)left >= (uint32_t)right + margin)
		return FUZZY_SIDE_L;
	if ((uint32_t)right >= (uint32_t)left + margin)
		return FUZZY_SIDE_R;
	return tie;
}

/* SPEC §2's σ policy (nav.h, step 2). p in the line frame; beta = bearing of the line.
 * One obstacle is tracked (its world position and when it was last seen as P): outside the
 * band σ = -sign(α); a newly tracked obstacle in the band gets σ chosen; a tracked one that
 * comes back into the band keeps the σ it has. So an obstacle flips σ at most once (when it
 * leaves the band on the side opposite to its choice), never back and forth. */
static __attribute__((noinline)) void side_update(nav_t *n, const nav_pose_t *pose,
                                                  const nav_sonar_t *s, uint8_t faulty,
                                                  const point_t *p, int16_t alpha, int16_t beta,
                                                  uint32_t now_ms, uint16_t *why)
{
	const nav_params_t *pr = &n->params;
	if (n->side_hold && (uint32_t)(now_ms - n->band_ms) > pr->side_release_ms)
		n->side_hold = 0;
	if (!p->found)
		return;
	int16_t cb = fx_cos_q15(beta), sb = fx_sin_q15(beta);
	int32_t wx = pose->x_mm + mq(p->x, cb) - mq(p->y, sb);
	int32_t wy = pose->y_mm + mq(p->x, sb) + mq(p->y, cb);
	/* "Moved less than side_same_mm + d/2": a return's nearest-the-line point shifts by up to
	 * r·sin 15° when it moves to a neighbouring cone, so the allowance grows with d. */
	uint8_t same = 0;
	if (n->side_hold) {
		int32_t dx = wx - n->band_x_mm, dy = wy - n->band_y_mm;
		int32_t lim = (int32_t)pr->side_same_mm + (int32_t)(fx_isqrt32((uint32_t)p->d2) / 2u);
		same = abs32(dx) < lim && abs32(dy) < lim && fx_hypot(dx, dy) < (uint32_t)lim;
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
		n->side = (alpha < NAV_SIDE_FREE_CDEG && alpha > -NAV_SIDE_FREE_CDEG) ?
		          freer_side(n, s, faulty, rel0, away) : away;
		*why |= NAV_WHY_SIDE_CHOSEN;
	}
	n->side_hold = 1;
	n->band_x_mm = wx;
	n->band_y_mm = wy;
	n->band_ms = now_ms;
}

/* ---- Speed schedule ---------------------------------------------------------------------- */

/* v_min at or below lo, v_max at or above hi, linear between (0 <= lo < hi < 2^15). */
static __attribute__((noinline)) int16_t ramp(const nav_params_t *pr, uint16_t x, uint16_t lo,
                                              uint16_t hi)
{
	if (x <= lo)
		return (int16_t)pr->v_min_mm_s;
	if (x >= hi)
		return (int16_t)pr->v_max_mm_s;
	return (int16_t)(pr->v_min_mm_s +
	                 (uint16_t)(((uint32_t)(pr->v_max_mm_s - pr->v_min_mm_s) * (x - lo)) / (hi - lo)));
}

/* ---- Public -------------------------------------------------------------------------------- */

static const FLASH nav_params_t defaults = {
	.search_radius_mm = NAV_SEARCH_RADIUS_MM,
	.corridor_margin_mm = NAV_CORRIDOR_MARGIN_MM,
	.v_max_mm_s = NAV_V_MAX_MM_S,
	.v_min_mm_s = NAV_V_MIN_MM_S,
	.v_fault_mm_s = NAV_V_FAULT_MM_S,
	.slow_mm = NAV_SLOW_MM,
	.stop_mm = NAV_STOP_MM,
	.path_margin_mm = NAV_PATH_MARGIN_MM,
	.goal_slow_mm = NAV_GOAL_SLOW_MM,
	.goal_tol_mm = NAV_GOAL_TOL_MM,
	.reflex_cm = NAV_REFLEX_CM,
	.kp_q8 = NAV_HEADING_KP_Q8,
	.omega_max_cdeg_s = NAV_OMEGA_MAX_CDEG_S,
	.omega_escape_cdeg_s = NAV_OMEGA_ESCAPE_CDEG_S,
	.turn_in_place_cdeg = NAV_TURN_IN_PLACE_CDEG,
	.stale_ms = NAV_STALE_MS,
	.side_margin_cm = NAV_SIDE_MARGIN_CM,
	.side_same_mm = NAV_SIDE_SAME_MM,
	.side_release_ms = NAV_SIDE_RELEASE_MS,
};

void nav_params_default(nav_params_t *p)
{
	*p = defaults;
}

uint8_t nav_params_check(const nav_params_t *p)
{
	return p->v_min_mm_s <= p->v_max_mm_s && p->v_max_mm_s <= ROBOT_MAX_WHEEL_SPEED_MM_S &&
	       p->v_fault_mm_s >= p->v_min_mm_s && p->stop_mm < p->slow_mm && p->slow_mm <= 30000 &&
	       p->search_radius_mm >= 200 && p->search_radius_mm <= 4100 &&
	       p->corridor_margin_mm <= 1000 && p->path_margin_mm <= 1000 &&
	       p->goal_slow_mm >= 1 && p->goal_slow_mm <= 30000 && p->goal_tol_mm >= 1 &&
	       p->kp_q8 <= 20 * 256 && p->turn_in_place_cdeg >= 500 && p->turn_in_place_cdeg <= 9000 &&
	       p->omega_max_cdeg_s <= 30000 && p->omega_escape_cdeg_s <= 30000 &&
	       p->side_same_mm <= 30000;
}

fuzzy_status_t nav_init(nav_t *n)
{
	uint8_t *b = (uint8_t *)n;
	for (size_t i = 0; i < sizeof *n; i++)
		b[i] = 0;
	nav_params_default(&n->params);
	n->side = FUZZY_SIDE_L;
	for (uint8_t i = 0; i < NAV_SONAR_COUNT; i++) {
		n->axis_cos[i] = fx_cos_q15((int32_t)bearing_deg[i] * 100);
		n->axis_sin[i] = fx_sin_q15((int32_t)bearing_deg[i] * 100);
	}
	for (uint8_t k = 0; k <= NAV_ARC_HALF_SAMPLES; k++) {
		int32_t phi = (int32_t)CONE_CDEG * k / NAV_ARC_HALF_SAMPLES;
		n->arc_cos[k] = fx_cos_q15(phi);
		n->arc_sin[k] = fx_sin_q15(phi);
	}
	return fuzzy_init(&n->engine, &fuzzy_obstacle_system);
}

void nav_set_goal(nav_t *n, int32_t x_mm, int32_t y_mm, uint16_t tol_mm)
{
	n->goal_x_mm = x_mm;
	n->goal_y_mm = y_mm;
	n->goal_tol_mm = tol_mm ? tol_mm : n->params.goal_tol_mm;
	n->has_goal = 1;
	n->side_hold = 0;
	if (n->mode == MODE_REACHED)
		n->mode = MODE_IDLE;
}

uint8_t nav_go(nav_t *n)
{
	if (!n->has_goal) {
		n->mode = MODE_IDLE;
		return 0;
	}
	n->mode = MODE_RUN;
	n->side_hold = 0;
	n->turn_dir = 0;
	n->escape = 0;
	n->escape_last = 0;
	return 1;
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

/* Working values of one step, handed from phase to phase. */
typedef struct {
	uint32_t now_ms;
	uint8_t faulty;        /* sensors treated as faulty (faulty or stale) */
	int16_t heading;       /* wrapped pose heading */
	int16_t beta;          /* bearing of the navigation line */
	int16_t hw_path;       /* half width of the swept path */
	uint32_t goal_dist;
	point_t p;
} step_t;

/* Records fresh sensors; returns the stale ones (never fresh, or not within stale_ms). */
static __attribute__((noinline)) uint8_t stale_sensors(nav_t *n, const nav_sonar_t *s, uint32_t now_ms)
{
	uint8_t stale = 0;
	for (uint8_t i = 0; i < NAV_SONAR_COUNT; i++) {
		uint8_t bit = (uint8_t)(1u << i);
		if (s->fresh_mask & bit) {
			n->fresh_ms[i] = now_ms;
			n->seen_mask |= bit;
		} else if (!(n->seen_mask & bit) ||
		           (uint32_t)(now_ms - n->fresh_ms[i]) > n->params.stale_ms) {
			stale |= bit;
		}
	}
	return stale;
}

/* Steps 1-3 of nav.h: P, d, α, σ, θ and the heading command. */
static __attribute__((noinline)) void perceive(nav_t *n, const nav_pose_t *pose, const nav_sonar_t *s, uint32_t now_ms,
                     step_t *st, nav_output_t *out)
{
	point_t *p = &st->p;
	find_p(n, s, st->faulty, fx_wrap_cdeg((int32_t)st->heading - st->beta), st->goal_dist, p);
	int16_t alpha = 0;
	if (p->found) {
		alpha = fx_atan2_cdeg(p->y, p->x); /* bearing(P) - β: P is in the line frame */
		out->has_p = 1;
		out->p_sensor = p->sensor;
		out->d_mm = fx_isqrt32((uint32_t)p->d2);
		out->alpha_cdeg = alpha;
	}
	side_update(n, pose, s, st->faulty, p, alpha, st->beta, now_ms, &out->why);
	out->side = n->side;
	if (!p->found)
		return;
	fuzzy_result_t r;
	uint16_t d_cm = (uint16_t)((out->d_mm + 5u) / 10u);
	fuzzy_eval(&n->engine, (int16_t)(d_cm > 400 ? 400 : d_cm), alpha, n->side, &r);
	out->theta_cdeg = r.out;
	/* Never aim the swept path at P: |θ| >= asin(hw / d). */
	int16_t need = 9000, th = r.out, hw = st->hw_path;
	if (out->d_mm > (uint16_t)hw) {
		uint32_t dd = (uint32_t)out->d_mm * out->d_mm - (uint32_t)((int32_t)hw * hw);
		need = fx_atan2_cdeg(hw, fx_isqrt32(dd));
	}
	if (th < need && th > -need) {
		th = (th > 0 || (th == 0 && n->side == FUZZY_SIDE_L)) ? need : (int16_t)-need;
		out->why |= NAV_WHY_CLAMP;
	}
	out->heading_cmd_cdeg = fx_wrap_cdeg((int32_t)st->beta + alpha + th);
}

/* Steps 4-6 of nav.h: ω, v and the stops, while driving. */
static __attribute__((noinline)) void control(nav_t *n, const nav_sonar_t *s, const step_t *st,
                                              nav_output_t *out)
{
	const nav_params_t *pr = &n->params;
	uint8_t faulty = st->faulty;
	uint16_t why = out->why;

	if (faulty == ALL_SENSORS)
		why |= NAV_WHY_ALL_BLIND;
	if ((faulty & NAV_FRONT_NEED_MASK) ||
	    (NAV_FRONT_ANY_MASK != 0 && (faulty & NAV_FRONT_ANY_MASK) == NAV_FRONT_ANY_MASK))
		why |= NAV_WHY_FRONT_BLIND;
	if (why & (NAV_WHY_ALL_BLIND | NAV_WHY_FRONT_BLIND)) {
		out->state = NAV_FAULT;
		out->why = why;
		return;
	}

	/* What holds forward motion: a return in the swept path within the stopping distance,
	 * and the reflex, which looks at raw front ranges only, not at P or the fuzzy path. */
	uint8_t path_stop = out->path_mm < pr->stop_mm;
	if (path_stop)
		why |= NAV_WHY_STOP_DIST;
	int8_t close = -1;
	uint16_t close_cm = pr->reflex_cm;
	for (uint8_t i = 0; i < NAV_SONAR_COUNT; i++) {
		if ((NAV_REFLEX_MASK & ~faulty & (1u << i)) && s->range_cm[i] < close_cm) {
			close_cm = s->range_cm[i];
			close = (int8_t)i;
		}
	}
	uint8_t held = path_stop || close >= 0;

	/* An escape turn that has found a way hands over to the escape drive: hold the heading
	 * found for a while, so that a command pointing back into the obstacle does not turn
	 * the robot straight back. */
	if (!held && n->escape != 0) {
		n->escape_last = n->escape;
		n->escape = 0;
		n->escape_heading = st->heading;
		n->escape_ms = st->now_ms;
	}
	if (!held && n->escape_last != 0 &&
	    (uint32_t)(st->now_ms - n->escape_ms) < NAV_ESCAPE_DRIVE_MS) {
		out->heading_cmd_cdeg = n->escape_heading;
		why |= NAV_WHY_ESCAPE_DRIVE;
	}

	/* Heading controller. Near ±180° the turn keeps its direction. e: cdeg, |e| < 19000. */
	int16_t err = fx_wrap_cdeg((int32_t)out->heading_cmd_cdeg - st->heading);
	int16_t e = err;
	if (e > NAV_TURN_KEEP_CDEG && n->turn_dir < 0)
		e = (int16_t)(e - 36000);
	else if (e < -NAV_TURN_KEEP_CDEG && n->turn_dir > 0)
		e = (int16_t)(e + 36000);
	if (e != 0)
		n->turn_dir = (e > 0) ? 1 : -1;
	int32_t w32 = ((int32_t)e * pr->kp_q8) / 256;
	int16_t w_max = (int16_t)pr->omega_max_cdeg_s;
	int16_t w = (w32 > w_max) ? w_max : (w32 < -w_max) ? (int16_t)-w_max : (int16_t)w32;

	/* Speed schedule: the smallest of the limits. */
	int16_t v = (int16_t)pr->v_max_mm_s, lim;
	uint16_t obst = out->path_mm;
	if (st->p.found && out->d_mm < obst)
		obst = out->d_mm;
	if (obst < pr->slow_mm && (lim = ramp(pr, obst, pr->stop_mm, pr->slow_mm)) < v) {
		v = lim;
		why |= NAV_WHY_SLOW_OBST;
	}
	uint32_t beyond = st->goal_dist - n->goal_tol_mm; /* > 0: not reached */
	if (beyond < pr->goal_slow_mm &&
	    (lim = ramp(pr, (uint16_t)beyond, 0, pr->goal_slow_mm)) < v) {
		v = lim;
		why |= NAV_WHY_SLOW_GOAL;
	}
	if (faulty) {
		why |= NAV_WHY_SLOW_FAULT;
		if (v > (int16_t)pr->v_fault_mm_s)
			v = (int16_t)pr->v_fault_mm_s;
	}
	uint8_t hold = 0;
	if (err > (int16_t)pr->turn_in_place_cdeg || err < -(int16_t)pr->turn_in_place_cdeg) {
		hold = 1;
		why |= NAV_WHY_HEADING;
	} else {
		v = (int16_t)(v - mq(v, (int16_t)(FX_Q15_ONE - fx_cos_q15(err)))); /* v·cos, exact at 0 */
	}

	/* Forward motion held by an obstacle: turn in place, one way, until the way is clear
	 * (an escape turn). The way: the last escape's if it was recent (repeated escapes go
	 * round the obstacle), else the controller's if it is turning hard, else away from the
	 * reflex's return, else toward σ. Kept while held, whatever the controller says next:
	 * with obstacles on both sides its command can flip every step. Turning in place is
	 * always safe for a round body. */
	if (held) {
		int16_t esc = (int16_t)pr->omega_escape_cdeg_s;
		if (n->escape == 0) {
			if (n->escape_last != 0 &&
			    (uint32_t)(st->now_ms - n->escape_ms) < NAV_ESCAPE_MEMORY_MS)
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
		why |= NAV_WHY_ESCAPE;
		hold = 1;
	}
	if (close >= 0) {
		why |= NAV_WHY_REFLEX;
		out->state = NAV_BLOCKED;
	} else {
		out->state = hold ? NAV_TURNING : st->p.found ? NAV_AVOIDING : NAV_DRIVING;
	}
	out->v_mm_s = (hold || v < 0) ? 0 : v;
	out->omega_cdeg_s = w;
	out->why = why;
}

void nav_step(nav_t *n, const nav_pose_t *pose, const nav_sonar_t *s, uint32_t now_ms,
              nav_output_t *out)
{
	step_t st;
	st.now_ms = now_ms;
	uint8_t stale = stale_sensors(n, s, now_ms);
	st.faulty = (uint8_t)((s->fault_mask | stale) & ALL_SENSORS);
	st.heading = fx_wrap_cdeg(pose->heading_cdeg);
	st.hw_path = (int16_t)(R_BODY + n->params.path_margin_mm);
	st.p.found = 0;

	uint8_t *o = (uint8_t *)out;
	for (uint8_t i = 0; i < sizeof *out; i++)
		o[i] = 0;
	out->state = (n->mode == MODE_REACHED) ? NAV_REACHED : NAV_IDLE;
	out->why = stale ? NAV_WHY_STALE : 0;
	out->side = n->side;
	out->heading_cmd_cdeg = st.heading;
	out->path_mm = path_clear_mm(n, s, st.faulty, st.hw_path);
	out->blind_mask = st.faulty;

	if (!n->has_goal) {
		out->why |= NAV_WHY_NO_GOAL;
		return;
	}
	/* Perception runs while idle too, so that telemetry shows what the robot would do. */
	int32_t gdx = n->goal_x_mm - pose->x_mm, gdy = n->goal_y_mm - pose->y_mm;
	st.goal_dist = fx_hypot(gdx, gdy);
	st.beta = fx_atan2_cdeg(gdy, gdx);
	out->goal_dist_mm = st.goal_dist;
	out->heading_cmd_cdeg = st.beta;
	if (n->mode == MODE_RUN && st.goal_dist <= n->goal_tol_mm) {
		n->mode = MODE_REACHED;
		out->state = NAV_REACHED;
	}
	if (n->mode == MODE_REACHED)
		out->why |= NAV_WHY_REACHED;
	perceive(n, pose, s, now_ms, &st, out);
	if (n->mode == MODE_RUN)
		control(n, s, &st, out);
}

static const FLASH char name_idle[] = "idle";
static const FLASH char name_drive[] = "drive";
static const FLASH char name_avoid[] = "avoid";
static const FLASH char name_turn[] = "turn";
static const FLASH char name_reached[] = "reached";
static const FLASH char name_blocked[] = "blocked";
static const FLASH char name_fault[] = "fault";
static const FLASH char name_unknown[] = "?";
static const FLASH char *const FLASH state_names[NAV_STATE_COUNT] = {
	[NAV_IDLE] = name_idle,       [NAV_DRIVING] = name_drive, [NAV_AVOIDING] = name_avoid,
	[NAV_TURNING] = name_turn,    [NAV_REACHED] = name_reached,
	[NAV_BLOCKED] = name_blocked, [NAV_FAULT] = name_fault,
};

const FLASH char *nav_state_name(uint8_t state)
{
	return state < NAV_STATE_COUNT ? state_names[state] : name_unknown;
}
