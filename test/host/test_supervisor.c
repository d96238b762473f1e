/* Host tests of the supervisor (src/nav/supervisor.c): the hit on lost progress, the side
 * it follows, DistBug's range rule, the look, the boundary rule base's turns, the loop
 * closure that proves the goal unreachable, and what must not close a loop. */
#include <string.h>

#include "fixmath.h"
#include "nav.h"
#include "supervisor.h"
#include "testlib.h"

static nav_t nav; /* for the paper's engine and the sensors' bearings */
static sup_t sup;
static sup_scratch_t scratch;
static uint16_t ranges[5];
static sup_view_t view;
static sup_cmd_t cmd;

static void setup(void)
{
	CHECK_EQ(nav_init(&nav), FUZZY_OK);
	sup_reset(&sup);
	for (int i = 0; i < 5; i++)
		ranges[i] = NAV_RANGE_NONE;
	memset(&view, 0, sizeof view);
	view.range_cm = ranges;
	view.bearing_deg = nav.bearing_deg;
	view.radius_mm = 1500;
	view.sigma = FUZZY_SIDE_L;
}

/* The robot at (x, y) mm heading h cdeg, the goal at (gx, gy) mm, at time t ms. */
static void at(int32_t x, int32_t y, int16_t h, int32_t gx, int32_t gy, uint16_t t)
{
	view.x_mm = x;
	view.y_mm = y;
	view.heading_cdeg = fx_wrap_cdeg(h);
	view.beta_cdeg = fx_atan2_cdeg(gy - y, gx - x);
	view.goal_mm = fx_isqrt32((uint32_t)((gx - x) * (gx - x) + (gy - y) * (gy - y)));
	view.now_ms = t;
	sup_step(&sup, &view, &nav.engine, &scratch, &cmd);
}

TEST(test_supervisor_checks_its_rule_base)
{
	setup();
	CHECK_EQ(sup_check(&nav.engine), FUZZY_OK);
	CHECK_EQ(sizeof(sup_t), 12u);
}

TEST(test_supervisor_hit_after_no_progress_follows_the_side_sigma_passes)
{
	setup();
	uint16_t t = 0;
	/* Progress: 10 cm a second toward the goal at (5 m, 0): no hit. */
	for (int k = 0; k < 100; k++, t += 100)
		at(k * 10, 0, 0, 5000, 0, t);
	CHECK_EQ(sup_mode(&sup), SUP_GOAL);
	CHECK_EQ(cmd.mode, SUP_GOAL);
	/* Stuck at 1 m for SUP_HIT_MS, something on the line ahead: a hit, following with the
	 * wall on the right (σ = L). */
	view.has_p = 1;
	view.p_mm = 200;
	int k;
	for (k = 0; k < 400 && sup_mode(&sup) == SUP_GOAL; k++, t += 20)
		at(1000, 0, 0, 5000, 0, t);
	CHECK_EQ(sup_mode(&sup), SUP_FOLLOW);
	/* The last progress was at most half a second (one quantum) before it stopped. */
	CHECK_MSG(k * 20 >= SUP_HIT_MS - 600 && k * 20 <= SUP_HIT_MS + 60, "hit after %d ms", k * 20);
	CHECK_EQ(sup_wall_side(&sup), -1);
	/* σ = R: the wall on the left. */
	setup();
	view.sigma = FUZZY_SIDE_R;
	view.has_p = 1;
	view.p_mm = 200;
	for (t = 0, k = 0; k < 400 && sup_mode(&sup) == SUP_GOAL; k++, t += 20)
		at(1000, 0, 0, 5000, 0, t);
	CHECK_EQ(sup_mode(&sup), SUP_FOLLOW);
	CHECK_EQ(sup_wall_side(&sup), 1);
}

/* The side σ passes would put the wall on a side whose outer sensor is blind: the wall is
 * followed on the other side, where the outer sensor works; with both outer sensors blind
 * (or neither) σ decides. */
static int8_t hit_side(uint8_t sigma, uint8_t blind)
{
	setup();
	view.sigma = sigma;
	view.blind = blind;
	view.has_p = 1;
	view.p_mm = 200;
	uint16_t t = 0;
	for (int k = 0; k < 400 && sup_mode(&sup) == SUP_GOAL; k++, t += 20)
		at(1000, 0, 0, 5000, 0, t);
	CHECK_EQ(sup_mode(&sup), SUP_FOLLOW);
	return sup_wall_side(&sup);
}

TEST(test_supervisor_hit_keeps_the_wall_off_a_blind_outer_sensor)
{
	CHECK_EQ(hit_side(FUZZY_SIDE_L, 0x01), 1);  /* right outer blind: wall on the left */
	CHECK_EQ(hit_side(FUZZY_SIDE_R, 0x10), -1); /* left outer blind: wall on the right */
	CHECK_EQ(hit_side(FUZZY_SIDE_L, 0x10), -1); /* the blind side is not the wall's */
	CHECK_EQ(hit_side(FUZZY_SIDE_R, 0x01), 1);
	CHECK_EQ(hit_side(FUZZY_SIDE_L, 0x11), -1); /* both blind: σ's */
	CHECK_EQ(hit_side(FUZZY_SIDE_R, 0x02), 1);  /* an inner sensor blind: σ's */
}

/* Brings the supervisor into FOLLOW at (x, y) heading h, goal (gx, gy); returns the time. */
static uint16_t hit_at(int32_t x, int32_t y, int16_t h, int32_t gx, int32_t gy, uint8_t sigma)
{
	setup();
	view.sigma = sigma;
	ranges[2] = 20; /* something ahead, on the line to the goal: the range rule cannot leave */
	view.has_p = 1;
	view.p_mm = 200;
	uint16_t t = 0;
	while (sup_mode(&sup) == SUP_GOAL && t < 20000) {
		at(x, y, h, gx, gy, t);
		t += 20;
	}
	CHECK(sup_mode(&sup) == SUP_FOLLOW || sup_mode(&sup) == SUP_LOOK);
	return t;
}

TEST(test_supervisor_boundary_rule_base_turns)
{
	uint16_t t = hit_at(0, 0, 0, 5000, 0, FUZZY_SIDE_R); /* wall on the left */
	CHECK_EQ(sup_wall_side(&sup), 1);
	uint16_t lat, front;
	/* A wall close on the left (sensor 4 at 60°, 5 cm), nothing ahead: turn right. */
	for (int i = 0; i < 5; i++)
		ranges[i] = NAV_RANGE_NONE;
	ranges[4] = 5;
	sup_boundary_inputs(&view, 1, &lat, &front);
	CHECK(lat > 120 && lat < 140); /* (100 + 50) sin 60° = 130 mm */
	CHECK_EQ(front, SUP_FAR_MM);
	view.goal_mm = 5000;
	view.beta_cdeg = 0;
	at(0, 0, 0, 5000, 0, t += 20);
	CHECK_EQ(cmd.mode, SUP_FOLLOW);
	CHECK_MSG(cmd.heading_cdeg < -1500, "turn %d", cmd.heading_cdeg);
	/* The wall at the following distance: about straight on. */
	ranges[4] = 15; /* (100 + 150) sin 60° = 217 mm */
	at(0, 0, 0, 5000, 0, t += 20);
	CHECK_MSG(cmd.heading_cdeg > -600 && cmd.heading_cdeg < 600, "turn %d", cmd.heading_cdeg);
	/* Lost: turn toward it (left). */
	ranges[4] = NAV_RANGE_NONE;
	at(0, 0, 0, 5000, 0, t += 20);
	CHECK_MSG(cmd.heading_cdeg > 1000, "turn %d", cmd.heading_cdeg);
	/* Something ahead: away from the wall, hard. */
	ranges[2] = 15;
	at(0, 0, 0, 5000, 0, t += 20);
	CHECK_MSG(cmd.heading_cdeg <= -3500, "turn %d", cmd.heading_cdeg);
	/* The same, mirrored, for a wall on the right. */
	t = hit_at(0, 0, 0, 5000, 0, FUZZY_SIDE_L);
	for (int i = 0; i < 5; i++)
		ranges[i] = NAV_RANGE_NONE;
	ranges[0] = 5;
	ranges[2] = 100;
	at(0, 0, 0, 5000, 0, t += 20);
	CHECK_MSG(cmd.heading_cdeg > 1500, "turn %d", cmd.heading_cdeg);
	/* A blind sensor is not a wall. */
	view.blind = 0x01;
	sup_boundary_inputs(&view, -1, &lat, &front);
	CHECK_EQ(lat, SUP_FAR_MM);
}

/* sup_decide() then sup_follow_turn() is sup_step(): the navigation runs the inference from
 * its own frame. Following, the inference is left due (wall side, inputs) and the heading
 * at the current one until the turn is added; in the other modes nothing is due. */
TEST(test_supervisor_decide_then_turn_is_the_step)
{
	uint16_t t = hit_at(0, 0, 0, 5000, 0, FUZZY_SIDE_R);
	for (int i = 0; i < 5; i++)
		ranges[i] = NAV_RANGE_NONE;
	ranges[4] = 5;
	sup_t before = sup;
	at(0, 0, 0, 5000, 0, t += 20); /* sup_step() */
	sup_cmd_t whole = cmd;
	sup_t after = sup;
	sup = before;
	sup_cmd_t split;
	sup_decide(&sup, &view, &scratch, &split);
	CHECK_EQ(split.mode, SUP_FOLLOW);
	CHECK_EQ(scratch.wall, 1);
	CHECK_EQ(split.heading_cdeg, view.heading_cdeg);
	sup_follow_turn(&nav.engine, &scratch, &split);
	CHECK_EQ(split.mode, whole.mode);
	CHECK_EQ(split.hold, whole.hold);
	CHECK_EQ(split.heading_cdeg, whole.heading_cdeg);
	CHECK(memcmp(&sup, &after, sizeof sup) == 0);
	/* Seeking the goal: nothing due, and sup_follow_turn() leaves the command alone. */
	setup();
	at(0, 0, 0, 5000, 0, 20);
	sup_decide(&sup, &view, &scratch, &split);
	CHECK_EQ(split.mode, SUP_GOAL);
	CHECK_EQ(scratch.wall, 0);
	int16_t h = split.heading_cdeg;
	sup_follow_turn(&nav.engine, &scratch, &split);
	CHECK_EQ(split.heading_cdeg, h);
}

TEST(test_supervisor_range_rule_leaves_only_for_progress)
{
	uint16_t t = hit_at(0, 0, 0, 3000, 0, FUZZY_SIDE_L); /* d_min = 3 m */
	for (int i = 0; i < 5; i++)
		ranges[i] = NAV_RANGE_NONE;
	/* Moved aside to (0, 500), facing the goal; a return 40 cm ahead on the line: F = 10 cm
	 * after the approach, d = 3.04 m, d - F > d_min - Step: stay. */
	view.has_p = 1;
	view.p_mm = 400;
	ranges[2] = 30;
	at(0, 500, fx_atan2_cdeg(-500, 3000), 3000, 0, t += 20);
	CHECK_EQ(sup_mode(&sup), SUP_FOLLOW);
	/* The line free for the search radius: F = 1.5 m, d - F < d_min - Step: leave. */
	view.has_p = 0;
	ranges[2] = NAV_RANGE_NONE;
	at(0, 500, fx_atan2_cdeg(-500, 3000), 3000, 0, t += 20);
	CHECK_EQ(sup_mode(&sup), SUP_GOAL);
	CHECK_EQ(cmd.mode, SUP_GOAL);
	/* A return in the cone that the line crosses may lie on the line: F ends there, less
	 * the approach (the return 40 cm off the rim: 500 - 300 mm). */
	ranges[2] = 40;
	view.heading_cdeg = view.beta_cdeg;
	CHECK_EQ(sup_free_mm(&view), 200);
	ranges[2] = NAV_RANGE_NONE;
	/* Unknown is never free: with the sensors that look along the line blind, F = 0. */
	view.blind = 0x1F;
	CHECK_EQ(sup_free_mm(&view), 0);
	view.blind = 0;
	CHECK_EQ(sup_free_mm(&view), 1500);
	/* The goal behind the robot: no sensor looks there. */
	view.heading_cdeg = 18000;
	CHECK_EQ(sup_free_mm(&view), 0);
}

TEST(test_supervisor_a_leave_without_progress_resumes_the_same_boundary)
{
	uint16_t t = hit_at(0, 0, 0, 3000, 0, FUZZY_SIDE_R);
	CHECK_EQ(sup_wall_side(&sup), 1);
	for (int i = 0; i < 5; i++)
		ranges[i] = NAV_RANGE_NONE;
	view.has_p = 0;
	at(0, 500, fx_atan2_cdeg(-500, 3000), 3000, 0, t += 20); /* leaves */
	CHECK_EQ(sup_mode(&sup), SUP_GOAL);
	/* No progress: the next hit follows the same wall side from the same H, even though σ
	 * now says the other side. */
	view.sigma = FUZZY_SIDE_L;
	ranges[2] = 20;
	view.has_p = 1;
	int k;
	for (k = 0; k < 400 && sup_mode(&sup) == SUP_GOAL; k++)
		at(0, 500, 0, 3000, 0, t += 20);
	CHECK_EQ(sup_mode(&sup), SUP_FOLLOW);
	CHECK_EQ(sup_wall_side(&sup), 1);
	CHECK_EQ(sup.hit_x, 0);
	CHECK_EQ(sup.hit_y, 0);
}

/* Drives round a circle of radius r mm about (cx, cy), counter-clockwise when dir > 0,
 * starting at angle a0 (cdeg), in steps of 2°, heading along the circle; stops when the
 * supervisor leaves FOLLOW. Returns the number of steps taken. */
static int circle(int32_t cx, int32_t cy, int32_t r, int dir, int32_t a0, int steps, uint16_t *t,
                  int32_t gx, int32_t gy)
{
	int k;
	for (k = 0; k < steps; k++) {
		int32_t a = a0 + dir * 200 * k;
		int32_t x = cx + fx_mul_q15(r, fx_cos_q15(a)), y = cy + fx_mul_q15(r, fx_sin_q15(a));
		at(x, y, (int16_t)fx_wrap_cdeg(a + dir * 9000), gx, gy, *t += 100);
		if (sup_mode(&sup) == SUP_GOAL || sup_mode(&sup) == SUP_UNREACHABLE)
			break;
	}
	return k;
}

TEST(test_supervisor_closed_boundary_proves_the_goal_unreachable)
{
	/* The goal at the centre of a ring of radius 60 cm; the robot follows its outside at
	 * 90 cm, the ring on its left (counter-clockwise), nothing ever free toward the goal. */
	uint16_t t = hit_at(-900, 0, -9000, 0, 0, FUZZY_SIDE_R);
	CHECK_EQ(sup_wall_side(&sup), 1);
	ranges[2] = NAV_RANGE_NONE;
	ranges[4] = 15;  /* the ring, on the left, at the following distance */
	view.p_mm = 150; /* the goal's line meets the ring a hand's breadth away */
	/* Counter-clockwise round the centre, heading = angle + 90°: the ring on the left. */
	int k = circle(0, 0, 900, 1, 18000, 200, &t, 0, 0);
	CHECK_EQ(sup_mode(&sup), SUP_UNREACHABLE);
	CHECK_EQ(cmd.mode, SUP_UNREACHABLE);
	CHECK(cmd.hold);
	CHECK_MSG(k > 130 && k < 190, "closed after %d of 180 steps", k);
	/* It stays so. */
	at(0, 900, 0, 0, 0, t += 100);
	CHECK_EQ(cmd.mode, SUP_UNREACHABLE);
}

TEST(test_supervisor_no_false_closure)
{
	/* Spinning in place at H never closes a loop (never away from H). */
	uint16_t t = hit_at(0, 0, 0, 3000, 0, FUZZY_SIDE_R);
	ranges[2] = 20;
	for (int k = 0; k < 400; k++)
		at(0, 0, (int16_t)fx_wrap_cdeg(k * 500), 3000, 0, t += 20);
	CHECK(sup_mode(&sup) != SUP_UNREACHABLE);
	/* Round a circle the wrong way for the wall side (the wall on the left, going
	 * clockwise: round free space, not round the wall) does not close either. */
	t = hit_at(-900, 0, 9000, 0, 0, FUZZY_SIDE_R);
	ranges[2] = 20;
	int k = circle(0, 0, 900, -1, 18000, 200, &t, 0, -3000);
	CHECK_EQ(k, 200);
	CHECK(sup_mode(&sup) == SUP_FOLLOW || sup_mode(&sup) == SUP_LOOK);
	/* Out and back along a line (the other side of a thin wall): half a turn, no closure. */
	t = hit_at(0, 0, 0, 0, 3000, FUZZY_SIDE_R);
	ranges[2] = 20;
	for (int k2 = 0; k2 < 50; k2++)
		at(k2 * 40, 0, 0, 0, 3000, t += 100);
	for (int k2 = 0; k2 < 90; k2++)
		at(2000, 0, (int16_t)(k2 * 200), 0, 3000, t += 20);
	for (int k2 = 50; k2 >= 0; k2--)
		at(k2 * 40, 300, 18000, 0, 3000, t += 100);
	CHECK(sup_mode(&sup) != SUP_UNREACHABLE);
}

/* A loop back to H that does not go round the goal proves nothing, however the heading
 * turned: the robot followed the inside of a V out by its mouth, drove back in toward the
 * goal beyond the V's apex and reached H again. The heading turned a full turn (any closed
 * path does); the goal's bearing did not. Modelled as a circle with the wall on the left,
 * counter-clockwise (as the proof's), with the goal outside it. Such a loop sends the robot
 * back the other way, once per hit. */
TEST(test_supervisor_a_loop_not_round_the_goal_proves_nothing)
{
	uint16_t t = hit_at(-900, 0, -9000, 0, -3000, FUZZY_SIDE_R);
	CHECK_EQ(sup_wall_side(&sup), 1);
	ranges[2] = 20;
	view.p_mm = 150;
	/* Back near H the first time, it turns back: the other wall side, the same H. Once:
	 * the second time round it follows on (the circle is driven as before whatever the
	 * side; the supervisor's decisions are what is looked at). */
	int16_t hit_x = sup.hit_x, hit_y = sup.hit_y;
	int flips = 0, flip_at = -1;
	int8_t side = sup_wall_side(&sup);
	for (int k = 0; k < 400; k++) {
		CHECK_EQ(circle(0, 0, 900, 1, 18000 + 200 * k, 1, &t, 0, -3000), 1);
		if (sup_wall_side(&sup) != side) {
			side = sup_wall_side(&sup);
			flips++;
			flip_at = k;
		}
	}
	CHECK(sup_mode(&sup) == SUP_FOLLOW || sup_mode(&sup) == SUP_LOOK);
	CHECK_EQ(flips, 1);
	CHECK_EQ(sup_wall_side(&sup), -1);
	/* Within SUP_LOOP_MM + half the farthest distance (1.8 m: 1.2 m) of H, on the way back
	 * round: about 100° before H, after 260° of the circle. */
	CHECK_MSG(flip_at > 110 && flip_at < 180, "turned back after %d of 180 steps", flip_at);
	CHECK_EQ(sup.hit_x, hit_x);
	CHECK_EQ(sup.hit_y, hit_y);
	/* The goal's bearing turned by less than SUP_TURN_BACK_WIND_DEG either way is all that
	 * turns it back: the same loop round a goal kept on the open side does not. */
	t = hit_at(-900, 0, -9000, 0, 0, FUZZY_SIDE_L); /* wall on the right, going ccw */
	CHECK_EQ(sup_wall_side(&sup), -1);
	ranges[2] = 20;
	int k = circle(0, 0, 900, 1, 18000, 400, &t, 0, 0);
	CHECK_EQ(k, 400);
	CHECK_EQ(sup_wall_side(&sup), -1);
	CHECK(sup_mode(&sup) == SUP_FOLLOW || sup_mode(&sup) == SUP_LOOK);
	/* The same circle with the goal inside it, off its centre: proved, even with a turn
	 * in place on the way (the heading turns once more; the goal's bearing does not). */
	t = hit_at(-900, 0, -9000, 300, -400, FUZZY_SIDE_R);
	ranges[2] = NAV_RANGE_NONE;
	ranges[4] = 15;
	view.p_mm = 150;
	k = circle(0, 0, 900, 1, 18000, 45, &t, 300, -400); /* a quarter round */
	CHECK_EQ(k, 45);
	for (int a = 0; a <= 36000; a += 500)
		at(0, -900, (int16_t)fx_wrap_cdeg(-a), 300, -400, t += 40);
	CHECK(sup_mode(&sup) != SUP_UNREACHABLE);
	k = circle(0, 0, 900, 1, 27000, 200, &t, 300, -400);
	CHECK_EQ(sup_mode(&sup), SUP_UNREACHABLE);
	CHECK_MSG(k > 85 && k < 145, "closed after %d of 135 steps", k);
}

TEST(test_supervisor_looks_when_the_goal_passes_out_of_view)
{
	/* Following a wall on the left heading +x, the goal falls behind on the right (the open
	 * side): a look turns toward it, holding forward motion. */
	uint16_t t = hit_at(0, 0, 0, 0, -2000, FUZZY_SIDE_R);
	CHECK_EQ(sup_wall_side(&sup), 1);
	for (int i = 0; i < 5; i++)
		ranges[i] = NAV_RANGE_NONE;
	ranges[4] = 20;
	view.has_p = 1;
	view.p_mm = 200;
	at(0, 0, 0, 0, -2000, t += 20); /* the goal at -90°: out of view on the open side */
	CHECK_EQ(sup_mode(&sup), SUP_LOOK);
	CHECK(cmd.hold);
	CHECK_EQ(cmd.heading_cdeg, -9000);
	/* Turned toward it, a fresh scan: the way is free for the search radius: leave. */
	view.has_p = 0;
	at(0, 0, -9000, 0, -2000, t += 20);
	CHECK_EQ(sup_mode(&sup), SUP_LOOK);
	at(0, 0, -9000, 0, -2000, t += SUP_LOOK_SETTLE_MS + 40);
	CHECK_EQ(sup_mode(&sup), SUP_GOAL);
	/* A look that finds the way blocked follows on, and does not look again from there. */
	t = hit_at(0, 0, 0, 0, -2000, FUZZY_SIDE_R);
	ranges[2] = NAV_RANGE_NONE;
	view.has_p = 1;
	view.p_mm = 200;
	at(0, 0, 0, 0, -2000, t += 20);
	CHECK_EQ(sup_mode(&sup), SUP_LOOK);
	at(0, 0, -9000, 0, -2000, t += 20);
	at(0, 0, -9000, 0, -2000, t += SUP_LOOK_SETTLE_MS + 40);
	CHECK_EQ(sup_mode(&sup), SUP_FOLLOW);
	at(0, 0, 0, 0, -2000, t += 20);
	CHECK_EQ(sup_mode(&sup), SUP_FOLLOW);
}

TEST(test_supervisor_reset_forgets)
{
	uint16_t t = hit_at(0, 0, 0, 3000, 0, FUZZY_SIDE_R);
	(void)t;
	sup_reset(&sup);
	CHECK_EQ(sup_mode(&sup), SUP_GOAL);
	CHECK_EQ(sup.dmin, 0xFFFFu);
}
