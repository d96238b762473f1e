/*
 * Scenario tests (issue 6): the real firmware drives the simulated robot through the worlds
 * in worlds/, through build/sim/robotsim exactly as a builder runs it. Each asserts
 * "reached, no collision, within a time limit" from robotsim's exit status and summary
 * line. u_trap is the documented known limit of a reactive controller (the robot follows
 * the line into the U): there only "no collision" is asserted.
 *
 *   test_scenarios BUILD/avr/robot.elf      (robotsim is found beside it: BUILD/sim/robotsim)
 */
#include <stdio.h>
#include <string.h>

#include "robotsim_run.h"
#include "testlib.h"

/* The standard assertion: reached within limit_s, never touching an obstacle. The limits
 * are about three times what a 25 cm/s robot needs for the shortest path. */
static void expect_reached(const char *world, const char *options, double limit_s)
{
	char path[128];
	robotsim_result_t r;
	snprintf(path, sizeof path, "worlds/%s.world", world);
	CHECK_MSG(robotsim_run(path, options, &r) == 0, "%s: robotsim gave no summary line", world);
	CHECK_MSG(r.exit_code == 0, "%s: exit %d (%s)", world, r.exit_code, r.summary);
	CHECK_MSG(strcmp(r.result, "reached") == 0, "%s: %s", world, r.summary);
	CHECK_MSG(r.min_clearance_cm >= 0.0, "%s: the body touched an obstacle (%s)", world, r.summary);
	CHECK_MSG(r.time_s <= limit_s, "%s: %.1f s, limit %.1f s", world, r.time_s, limit_s);
}

TEST(test_scenario_open_field) { expect_reached("open_field", NULL, 40); }
TEST(test_scenario_dead_ahead) { expect_reached("dead_ahead", NULL, 40); }
TEST(test_scenario_offset) { expect_reached("offset", NULL, 40); }
TEST(test_scenario_staggered) { expect_reached("staggered", NULL, 45); }
TEST(test_scenario_wall_door) { expect_reached("wall_door", NULL, 45); }
TEST(test_scenario_corridor_posts) { expect_reached("corridor_posts", NULL, 60); }
TEST(test_scenario_clutter) { expect_reached("clutter", NULL, 60); }
TEST(test_scenario_goal_behind) { expect_reached("goal_behind", NULL, 40); }
TEST(test_scenario_demo) { expect_reached("demo", NULL, 60); }
TEST(test_scenario_staggered_noise_dropout) { expect_reached("staggered", "--noise 2 --dropout 0.05 --seed 7", 45); }
TEST(test_scenario_clutter_noise_dropout) { expect_reached("clutter", "--noise 2 --dropout 0.05 --seed 11", 60); }

TEST(test_scenario_u_trap_known_limit_no_collision)
{
	robotsim_result_t r;
	CHECK(robotsim_run("worlds/u_trap.world", "--timeout 60", &r) == 0);
	CHECK_MSG(r.exit_code == 0 || r.exit_code == 2, "u_trap: exit %d (%s)", r.exit_code, r.summary);
	CHECK_MSG(r.min_clearance_cm >= 0.0, "u_trap: collision (%s)", r.summary);
}

TEST(test_scenario_bad_world_is_refused)
{
	FILE *f = fopen("build/bad.world", "w");
	CHECK(f != NULL);
	if (!f)
		return;
	fputs("start 0 0 0\ngoal 100 0\ncircle 50 0 oops\n", f);
	fclose(f);
	char cmdline[1400], line[512], all[2048] = "";
	snprintf(cmdline, sizeof cmdline, "%s --firmware %s build/bad.world 2>&1", robotsim_path(),
	         robotsim_firmware());
	FILE *p = popen(cmdline, "r");
	CHECK(p != NULL);
	if (!p)
		return;
	while (fgets(line, sizeof line, p))
		strncat(all, line, sizeof all - strlen(all) - 1);
	int status = pclose(p);
	CHECK_EQ((status >> 8) & 0xff, 3);
	CHECK_MSG(strstr(all, "bad.world:3") != NULL, "no file:line in: %s", all);
}
