/*
 * supervisor.c: the supervisor of supervisor.h.
 *
 * Positions and distances are kept in 8 mm units (a shift of the navigation's mm, where a
 * division would cost hundreds of cycles on the AVR): int16 reaches ±262 m, uint16 524 m.
 * Angles in cdeg; the goal bearing's turning since the hit point in 1/256 turn, summed as
 * differences of the quantised bearing, so that the sum telescopes and quantisation never
 * accumulates.
 * Times in 32 ms units, 8 bits: every span the supervisor times is below 8 s.
 */
#include "supervisor.h"

#include "fixmath.h"
#include "robot.h"

/* flags */
#define F_MODE            0x03u
#define F_WALL_L          0x04u /* the wall is on the left (else on the right) */
#define F_LEFT_H          0x08u /* has been more than 2 SUP_LOOP_MM from H since the hit */
#define F_PENDING         0x10u /* left the boundary; the leave not yet confirmed by progress */
#define F_TURNED_BACK     0x20u /* closed a loop not round the goal: follows the other way */
#define F_ALIGNED         0x40u /* the look faces the goal; mark_ms is when it began to */
#define F_HALF            0x80u /* one progress quantum since the leave (two confirm it) */

#define U8MM(mm)          ((mm) >> 3)
#define STEP_U            ((uint16_t)U8MM(SUP_STEP_MM))
#define PROG_U            ((uint16_t)U8MM(SUP_PROGRESS_MM))
#define LOOP_U            ((int32_t)U8MM(SUP_LOOP_MM))
#define R_BODY            ((uint16_t)ROBOT_BODY_RADIUS_MM)
#define CONE_CDEG         ((int16_t)(ROBOT_SONAR_CONE_HALF_DEG * 100))

/* Beyond this bearing from the heading (cdeg), on the open side, the goal has passed out of
 * the sonars' view (their cones end at ±75°): a look may start. */
#define PASSED_CDEG       8000

/* Half width of the strip ahead whose returns count as the front clearance (mm): the body
 * and 5 cm. */
#define SUP_FRONT_HALF_MM (ROBOT_BODY_RADIUS_MM + 50)

_Static_assert(2 * SUP_PROGRESS_MM >= SUP_STEP_MM, "two progress quanta confirm a leave");
#define TICKS(ms) ((uint8_t)((ms) >> 5))
/* FOLLOW keeps in mark d_min as it was at the last look, in 128 mm units (LOOK_NONE: no
 * look yet; distances from 32 m on saturate below it, and look no more): a new look needs
 * a new d_min a unit below it, so that looks are finitely many per boundary and a robot
 * dithering in a dead end does not look again and again. */
#define LOOK_NONE 255u
static uint8_t look_level(uint16_t d_u8mm)
{
	uint16_t l = d_u8mm >> 4;
	return (uint8_t)(l > LOOK_NONE - 1u ? LOOK_NONE - 1u : l);
}
#define WIND_MIN       ((int16_t)(SUP_WIND_MIN_DEG * 256L / 360))
#define TURN_BACK_WIND ((int16_t)(SUP_TURN_BACK_WIND_DEG * 256L / 360))
#define WIND_CAP       (4 * 256) /* four turns: far beyond any verdict, far below int16's range */
_Static_assert(SUP_TURN_BACK_WIND_DEG > 0 && SUP_TURN_BACK_WIND_DEG <= SUP_WIND_MIN_DEG,
               "a turn back is for a loop that went round the goal neither way");
_Static_assert(SUP_HIT_MS < 8000 && SUP_LOOK_MAX_MS < 8000 && SUP_LOOK_SETTLE_MS < 8000,
               "times are kept in 8 bits of 32 ms");

static uint16_t sat_u8mm(uint32_t mm)
{
	uint32_t u = mm >> 3;
	return (uint16_t)(u > 0xFFFEu ? 0xFFFEu : u);
}

static int16_t abs16(int16_t v)
{
	return (int16_t)(v < 0 ? -v : v);
}

static void set_mode(sup_t *s, uint8_t mode)
{
	s->flags = (uint8_t)((s->flags & ~F_MODE) | mode);
}

void sup_reset(sup_t *s)
{
	s->flags = SUP_GOAL;
	s->bearing = 0;
	s->mark = 0;
	s->far = 0;
	s->hit_x = s->hit_y = 0;
	s->dmin = 0xFFFFu;
	s->wind = 0;
}

uint8_t sup_mode(const sup_t *s)
{
	return (uint8_t)(s->flags & F_MODE);
}

int8_t sup_wall_side(const sup_t *s)
{
	return (s->flags & F_WALL_L) ? 1 : -1;
}

fuzzy_status_t sup_check(const fuzzy_engine_t *paper)
{
	fuzzy_engine_t e;
	fuzzy_status_t st = fuzzy_init(&e, &fuzzy_boundary_system);
	if (st != FUZZY_OK)
		return st;
	if (e.left_terms != paper->left_terms ||
	    fuzzy_boundary_system.out.terms != paper->sys->out.terms)
		return FUZZY_ERR_DERIVED;
	for (uint8_t k = 0; k < FUZZY_MAX_TERMS - 1; k++)
		if (e.pair_peak[k] != paper->pair_peak[k])
			return FUZZY_ERR_DERIVED;
	return FUZZY_OK;
}

/* (R_body + r) · q (Q15), saturated at SUP_FAR_MM. */
static uint16_t clear_mm(uint16_t range_cm, int16_t q)
{
	uint32_t v = ((uint32_t)(R_BODY + range_cm * 10u) * (uint16_t)q) >> 15;
	return (uint16_t)(v > SUP_FAR_MM ? SUP_FAR_MM : v);
}

void sup_boundary_inputs(const sup_view_t *v, int8_t wall, uint16_t *lateral_mm, uint16_t *front_mm)
{
	uint16_t lat = SUP_FAR_MM, front = SUP_FAR_MM;
	for (uint8_t i = 0, bit = 1; i < 5; i++, bit = (uint8_t)(bit << 1)) {
		uint16_t r = v->range_cm[i];
		int8_t b = v->bearing_deg[i];
		if ((v->blind & bit) || r > ROBOT_SONAR_MAX_CM)
			continue;
		if (r < ROBOT_SONAR_MIN_CM)
			r = ROBOT_SONAR_MIN_CM;
		int16_t bc = (int16_t)(b * 100);
		uint16_t across = clear_mm(r, abs16(fx_sin_q15(bc)));
		/* Lateral: the wall side's sensors (the open side's do not see this wall). */
		if (b != 0 && (b > 0) == (wall > 0) && across < lat)
			lat = across;
		/* Front: the centre's return, and the wall side's forward one when it lies in the
		 * strip ahead of the body (beside it, it is the wall being followed). The open
		 * side's are left to the swept path's stop: read as "blocked ahead", they would
		 * turn the robot away from its wall, toward them. */
		if (b >= -45 && b <= 45 && (b == 0 || (b > 0) == (wall > 0)) &&
		    across <= SUP_FRONT_HALF_MM) {
			uint16_t f = clear_mm(r, fx_cos_q15(bc));
			if (f < front)
				front = f;
		}
	}
	/* What the sonars no longer see is still there: a smooth wall beside the robot falls
	 * silent, and read as lost it would turn the robot into it. */
	if (v->mem_lateral_mm && v->mem_lateral_mm < lat)
		lat = v->mem_lateral_mm;
	if (v->mem_front_mm && v->mem_front_mm < front)
		front = v->mem_front_mm;
	*lateral_mm = lat;
	*front_mm = front;
}

uint16_t sup_free_mm(const sup_view_t *v)
{
	int16_t rel = fx_wrap_cdeg((int32_t)v->beta_cdeg - v->heading_cdeg);
	uint8_t seen = 0;
	uint32_t open = v->goal_mm < v->radius_mm ? v->goal_mm : v->radius_mm;
	uint32_t f = v->has_p && v->p_mm < open ? v->p_mm : open;
	for (uint8_t i = 0, bit = 1; i < 5; i++, bit = (uint8_t)(bit << 1)) {
		int16_t off = (int16_t)(rel - v->bearing_deg[i] * 100);
		if ((v->blind & bit) || abs16(off) > CONE_CDEG)
			continue;
		seen = 1;
		/* A return is the nearest thing anywhere in its cone, and the line to the goal
		 * crosses the cone: the thing may lie on the line, as near as the return. */
		uint16_t r = v->range_cm[i];
		if (r <= ROBOT_SONAR_MAX_CM && R_BODY + (uint32_t)r * 10u < f)
			f = R_BODY + (uint32_t)r * 10u;
	}
	if (!seen)
		return 0;
	/* The robot stops short of what it sees (stopping distance, following distance): the
	 * progress a return promises is what is left of F after that. */
	if (v->has_p || f < open)
		return f > SUP_APPROACH_MM ? (uint16_t)(f - SUP_APPROACH_MM) : 0;
	return (uint16_t)f;
}

/* DistBug's range rule: d - F <= d_min - Step, with F seen now. */
static uint8_t may_leave(const sup_t *s, const sup_view_t *v)
{
	uint16_t f = sup_free_mm(v);
	if (f == 0)
		return 0; /* nothing seen toward the goal, or nothing to gain there */
	uint32_t d = v->goal_mm > f ? v->goal_mm - f : 0;
	return s->dmin >= STEP_U && sat_u8mm(d) <= (uint16_t)(s->dmin - STEP_U);
}

static void leave(sup_t *s, const sup_view_t *v)
{
	s->flags = (uint8_t)((s->flags & ~(F_MODE | F_HALF | F_ALIGNED)) | F_PENDING | SUP_GOAL);
	s->mark = TICKS(v->now_ms);
}

/* An angle in 1/256 turn: cdeg · 256 / 36000 as a multiply and a shift (466 = 2^16 · 256 /
 * 36000, rounded); only its consistency matters, not its rounding. */
static int8_t angle_256(int16_t cdeg)
{
	return (int8_t)(((int32_t)cdeg * 466) >> 16);
}

/* The goal-seeking phase: watches d_min; no progress for SUP_HIT_MS makes a hit. */
static void seek(sup_t *s, const sup_view_t *v, uint16_t d)
{
	if (s->dmin == 0xFFFFu || (uint16_t)(d + PROG_U) <= s->dmin) {
		s->dmin = d;
		s->mark = TICKS(v->now_ms);
		if (s->flags & F_PENDING)
			s->flags = (s->flags & F_HALF) ? (uint8_t)(s->flags & ~(F_PENDING | F_HALF))
			                               : (uint8_t)(s->flags | F_HALF);
		return;
	}
	if ((uint8_t)(TICKS(v->now_ms) - s->mark) < TICKS(SUP_HIT_MS))
		return;
	/* A hit. After a leave that made no progress: the same boundary, side and H. */
	if (!(s->flags & F_PENDING)) {
		s->hit_x = (int16_t)(v->x_mm >> 3);
		s->hit_y = (int16_t)(v->y_mm >> 3);
		s->wind = 0;
		s->far = 0;
		/* σ = L passes with the obstacle on the right: the wall is followed there; but not
		 * on the side whose outer sensor is blind while the other's works (unknown is not
		 * free, and the boundary rule base reads a wall it cannot see as lost and turns
		 * toward it). */
		uint8_t wall_left = v->sigma != FUZZY_SIDE_L;
		uint8_t blind_r = v->blind & 1u, blind_l = v->blind & (1u << (ROBOT_SONAR_COUNT - 1));
		if (wall_left ? (blind_l && !blind_r) : (blind_r && !blind_l))
			wall_left = !wall_left;
		s->flags = wall_left ? F_WALL_L : 0;
	}
	s->flags = (uint8_t)((s->flags & ~(F_PENDING | F_HALF | F_ALIGNED | F_MODE)) | SUP_FOLLOW);
	s->mark = LOOK_NONE;
}

/* Back near H after having been away, the goal's bearing turned by (about) a full turn: the
 * path since H went round the goal, and no leave on the way paid. "Near": SUP_LOOP_MM plus
 * half the farthest distance from H, which covers a position drift of 15 % of a round
 * loop's length (its length is about π times that distance; the uncalibrated robot drifts
 * about 10 %, docs/design.md). Distances in 8 mm units; |dx|, |dy| are capped at 2^14 first
 * so that the squares fit. Returns 1 for that closure; back near H with the goal's bearing
 * turned neither way, it turns the robot back instead (the wall side, once per hit) and
 * returns 0, as it does whenever the loop is still open. */
static uint8_t loop_closed(sup_t *s, const sup_view_t *v)
{
	int32_t dx = (int32_t)(v->x_mm >> 3) - s->hit_x, dy = (int32_t)(v->y_mm >> 3) - s->hit_y;
	if (dx < 0)
		dx = -dx;
	if (dy < 0)
		dy = -dy;
	if (dx > 16383)
		dx = 16383;
	if (dy > 16383)
		dy = 16383;
	uint32_t r2 = (uint32_t)(dx * dx + dy * dy);
	uint16_t r = fx_isqrt32(r2);       /* 8 mm units */
	uint16_t far = (uint16_t)(r >> 3); /* 64 mm units */
	if (far > s->far)
		s->far = (uint8_t)(far > 255 ? 255 : far);
	if (r > 2 * LOOP_U)
		s->flags |= F_LEFT_H;
	if (!(s->flags & F_LEFT_H))
		return 0;
	/* far·64 mm / 2 = far·4 in 8 mm units */
	if (r > LOOP_U + 4u * s->far)
		return 0;
	/* Round a goal kept on the left (inside an obstacle on the left) its bearing turns
	 * counter-clockwise: +1 turn for a wall on the left, -1 for one on the right. */
	int16_t w = sup_wall_side(s) > 0 ? s->wind : (int16_t)-s->wind;
	if (w >= WIND_MIN)
		return 1;
	/* Back at H without having gone round the goal (nor the other way round it): what was
	 * followed is not the boundary between the robot and the goal (the follower joined
	 * several obstacles into one loop), and following it the same way again cannot end
	 * differently. Once per hit, it follows on from here with the wall on the other side:
	 * round the near obstacle the other way, past the leave points the loop did not reach.
	 * H and the count of turns stay: the path since H goes on, and a loop round the goal
	 * the other way still closes at H. */
	if (!(s->flags & F_TURNED_BACK) && w < TURN_BACK_WIND && w > -TURN_BACK_WIND)
		s->flags = (uint8_t)(((s->flags ^ F_WALL_L) | F_TURNED_BACK) & ~F_LEFT_H);
	return 0;
}

static void follow(sup_t *s, const sup_view_t *v, uint16_t d, sup_scratch_t *w, sup_cmd_t *cmd)
{
	if (d < s->dmin)
		s->dmin = d;
	if (loop_closed(s, v)) {
		set_mode(s, SUP_UNREACHABLE);
		cmd->mode = SUP_UNREACHABLE;
		cmd->hold = 1;
		return;
	}
	if (may_leave(s, v)) {
		leave(s, v);
		return;
	}
	int8_t wall = sup_wall_side(s);
	int16_t rel = fx_wrap_cdeg((int32_t)v->beta_cdeg - v->heading_cdeg);
	int16_t arel = abs16(rel);
	/* The goal is out of view on the open side, d has fallen since the last look, and a
	 * leave could still pay (F at most the search radius): look. */
	if (arel >= PASSED_CDEG && ((rel > 0) != (wall > 0)) && look_level(d) < s->mark &&
	    v->radius_mm > SUP_STEP_MM &&
	    (uint32_t)d <= (uint32_t)s->dmin + U8MM(v->radius_mm - SUP_STEP_MM)) {
		s->flags = (uint8_t)((s->flags & ~(F_ALIGNED | F_MODE)) | SUP_LOOK);
		s->mark = TICKS(v->now_ms);
		cmd->mode = SUP_LOOK;
		cmd->hold = 1;
		cmd->heading_cdeg = v->beta_cdeg;
		return;
	}
	sup_boundary_inputs(v, wall, &w->lateral_mm, &w->front_mm);
	w->wall = wall;
	cmd->mode = SUP_FOLLOW;
}

void sup_follow_turn(const fuzzy_engine_t *paper, sup_scratch_t *w, sup_cmd_t *cmd)
{
	if (w->wall == 0)
		return;
	fuzzy_engine_t e = *paper; /* the paper's derived tables serve both (sup_check()) */
	e.sys = &fuzzy_boundary_system;
	fuzzy_eval(&e, (int16_t)w->lateral_mm, (int16_t)w->front_mm, FUZZY_SIDE_L, &w->result);
	int16_t turn = w->result.out;
	cmd->heading_cdeg = fx_wrap_cdeg((int32_t)cmd->heading_cdeg + (w->wall > 0 ? turn : -turn));
}

static void look(sup_t *s, const sup_view_t *v, sup_cmd_t *cmd)
{
	cmd->mode = SUP_LOOK;
	cmd->hold = 1;
	cmd->heading_cdeg = v->beta_cdeg;
	uint8_t since = (uint8_t)(TICKS(v->now_ms) - s->mark);
	if (!(s->flags & F_ALIGNED)) {
		if (abs16(fx_wrap_cdeg((int32_t)v->beta_cdeg - v->heading_cdeg)) <= SUP_LOOK_ALIGN_CDEG) {
			s->flags |= F_ALIGNED;
			s->mark = TICKS(v->now_ms);
		} else if (since >= TICKS(SUP_LOOK_MAX_MS)) {
			set_mode(s, SUP_FOLLOW); /* cannot face the goal: follow on */
			s->mark = look_level(s->dmin);
		}
		return;
	}
	if (since < TICKS(SUP_LOOK_SETTLE_MS))
		return;
	if (may_leave(s, v)) {
		leave(s, v);
		cmd->mode = SUP_GOAL;
		cmd->hold = 0;
	} else {
		s->flags &= (uint8_t)~F_ALIGNED;
		set_mode(s, SUP_FOLLOW);
		s->mark = look_level(s->dmin);
	}
}

void sup_step(sup_t *s, const sup_view_t *v, const fuzzy_engine_t *paper, sup_scratch_t *w,
              sup_cmd_t *cmd)
{
	sup_decide(s, v, w, cmd);
	sup_follow_turn(paper, w, cmd);
}

void sup_decide(sup_t *s, const sup_view_t *v, sup_scratch_t *w, sup_cmd_t *cmd)
{
	uint16_t d = sat_u8mm(v->goal_mm);
	int8_t b = angle_256(v->beta_cdeg);
	/* The goal bearing's turning since H, excursions after a leave that did not pay
	 * included: they are part of the way round (a new H starts it again). A step moves the
	 * robot a centimetre or two, far from the goal while it follows: a step's change is
	 * well within half a turn. */
	int16_t wind = (int16_t)(s->wind + (int8_t)(b - s->bearing));
	if (wind > WIND_CAP)
		wind = WIND_CAP;
	else if (wind < -WIND_CAP)
		wind = -WIND_CAP;
	s->wind = wind;
	s->bearing = b;
	cmd->mode = SUP_GOAL;
	cmd->hold = 0;
	cmd->heading_cdeg = v->heading_cdeg;
	w->wall = 0;
	switch (sup_mode(s)) {
	case SUP_GOAL:
		seek(s, v, d);
		if (sup_mode(s) == SUP_FOLLOW)
			follow(s, v, d, w, cmd);
		break;
	case SUP_FOLLOW:
		follow(s, v, d, w, cmd);
		break;
	case SUP_LOOK:
		look(s, v, cmd);
		break;
	default:
		cmd->mode = SUP_UNREACHABLE;
		cmd->hold = 1;
		break;
	}
}
