/*
 * Scenario tests (issue 6): the real firmware drives the simulated robot through the worlds
 * in worlds/, through build/sim/robotsim exactly as a builder runs it. Each asserts
 * "reached, no collision, within a time limit" from robotsim's exit status and summary
 * line, in the `ideal` and in the `real` physics profile (failures in `real` that the
 * navigation does not handle yet are the known limits of robotsim_run.c). The traps, the
 * room with its door behind, the dense clutter and the oblique wall need the supervisor
 * (a memoryless controller is held there); goal_enclosed has no path and must end with
 * result=unreachable.
 *
 *   test_scenarios BUILD/avr/robot.elf      (robotsim is found beside it: BUILD/sim/robotsim)
 */
#include <stdio.h>
#include <string.h>

#include "robotsim_run.h"
#include "testlib.h"

/* The standard assertion: reached within limit_s, never touching an obstacle. The limits
 * are about three times what a 25 cm/s robot needs for the shortest path; a run ends a
 * little after its limit (it has failed by then). */
static void expect_reached(const char *world, const char *options, double limit_s)
{
	char path[128], opts[256];
	robotsim_result_t r;
	snprintf(path, sizeof path, "worlds/%s.world", world);
	snprintf(opts, sizeof opts, "--timeout %.0f %s", limit_s + 5.0, options ? options : "");
	CHECK_MSG(robotsim_run(path, opts, &r) == 0, "%s: robotsim gave no summary line", world);
	CHECK_MSG(robotsim_ran(&r), "%s: robotsim failed, exit %d", world, r.exit_code);
	ROBOTSIM_EXPECT(r.exit_code == 0, "%s: exit %d (%s)", world, r.exit_code, r.summary);
	ROBOTSIM_EXPECT(strcmp(r.result, "reached") == 0, "%s: %s", world, r.summary);
	ROBOTSIM_EXPECT(r.min_clearance_cm >= 0.0, "%s: the body touched an obstacle (%s)", world,
	                r.summary);
	ROBOTSIM_EXPECT(r.time_s <= limit_s, "%s: %.1f s, limit %.1f s", world, r.time_s, limit_s);
}

#define SCENARIO(name, world, options, limit_s)   \
	static void name##_body(void)                 \
	{                                             \
		expect_reached(world, options, limit_s);  \
	}                                             \
	TEST(name)                                    \
	{                                             \
		robotsim_in_profiles(#name, name##_body); \
	}

SCENARIO(test_scenario_open_field, "open_field", NULL, 40)
SCENARIO(test_scenario_dead_ahead, "dead_ahead", NULL, 40)
SCENARIO(test_scenario_offset, "offset", NULL, 40)
SCENARIO(test_scenario_staggered, "staggered", NULL, 45)
SCENARIO(test_scenario_wall_door, "wall_door", NULL, 45)
SCENARIO(test_scenario_corridor_posts, "corridor_posts", NULL, 60)
SCENARIO(test_scenario_clutter, "clutter", NULL, 60)
SCENARIO(test_scenario_goal_behind, "goal_behind", NULL, 40)
SCENARIO(test_scenario_demo, "demo", NULL, 60)
SCENARIO(test_scenario_staggered_noise_dropout, "staggered", "--noise 2 --dropout 0.05 --seed 7",
         45)
SCENARIO(test_scenario_clutter_noise_dropout, "clutter", "--noise 2 --dropout 0.05 --seed 11", 60)

/* Worlds a memoryless controller cannot finish: the supervisor's (docs/design.md). */
SCENARIO(test_scenario_u_trap, "u_trap", NULL, 90)
SCENARIO(test_scenario_v_trap, "v_trap", NULL, 90)
SCENARIO(test_scenario_bottle, "bottle", NULL, 100)
SCENARIO(test_scenario_cul_de_sac, "cul_de_sac", NULL, 90)
SCENARIO(test_scenario_horseshoe, "horseshoe", NULL, 90)
SCENARIO(test_scenario_room_door_behind, "room_door_behind", NULL, 90)
SCENARIO(test_scenario_dense_clutter, "dense_clutter", NULL, 80)
SCENARIO(test_scenario_long_oblique_wall, "long_oblique_wall", NULL, 90)

/* No path: the run must end with the supervisor's verdict (exit 4), not by the timeout,
 * and without touching anything. */
static void expect_unreachable(const char *world, double limit_s)
{
	char path[128], opts[64];
	robotsim_result_t r;
	snprintf(path, sizeof path, "worlds/%s.world", world);
	snprintf(opts, sizeof opts, "--timeout %.0f", limit_s + 5.0);
	CHECK_MSG(robotsim_run(path, opts, &r) == 0, "%s: robotsim gave no summary line", world);
	CHECK_MSG(robotsim_ran(&r), "%s: robotsim failed, exit %d", world, r.exit_code);
	ROBOTSIM_EXPECT(r.exit_code == 4 && strcmp(r.result, "unreachable") == 0, "%s: exit %d (%s)",
	                world, r.exit_code, r.summary);
	ROBOTSIM_EXPECT(r.min_clearance_cm >= 0.0, "%s: the body touched an obstacle (%s)", world,
	                r.summary);
	ROBOTSIM_EXPECT(r.time_s <= limit_s, "%s: %.1f s, limit %.1f s", world, r.time_s, limit_s);
}

static void goal_enclosed_body(void)
{
	expect_unreachable("goal_enclosed", 90);
}
TEST(test_scenario_goal_enclosed_unreachable)
{
	robotsim_in_profiles("test_scenario_goal_enclosed_unreachable", goal_enclosed_body);
}

/* harsh runs end normally (no simulator error); the firmware is not judged there. The
 * robot is robot seed 1, calibrated in harsh (robotsim_run.h). */
TEST(test_scenario_harsh_profile_runs)
{
	robotsim_result_t r;
	if (!robotsim_begin("test_scenario_harsh_profile_runs", "harsh"))
		return;
	CHECK(robotsim_run("worlds/dead_ahead.world", "--timeout 10", &r) == 0);
	CHECK_MSG(robotsim_ran(&r), "harsh: exit %d (%s)", r.exit_code, r.summary);
	CHECK_MSG(robotsim_stat(&r, "speed_x") > 0, "harsh: no stats line (%s)", r.stats);
	CHECK(strstr(r.stats, "profile=harsh") != NULL);
	robotsim_end();
}

TEST(test_scenario_bad_world_is_refused)
{
	FILE *f = fopen("build/bad.world", "w");
	CHECK(f != NULL);
	if (!f)
		return;
	fputs("start 0 0 0\ngoal 100 0\ncircle 50 0 oops\n", f);
	fclose(f);
	robotsim_result_t r;
	robotsim_run("build/bad.world", NULL, &r);
	CHECK_EQ(r.exit_code, 3);
	CHECK_MSG(strstr(r.messages, "bad.world:3") != NULL, "no file:line in: %s", r.messages);
}
