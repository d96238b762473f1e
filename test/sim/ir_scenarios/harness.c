/*
 * Scenario tests of the infrared rangers: the real firmware drives the simulated robot
 * through robotsim, as a builder runs it, with and without its rangers. Each asserts
 * "reached, no collision" (and where it matters, no fault reported) from robotsim's exit
 * status, summary line and link log; the sonar-only run of the same case is printed beside
 * it.
 *
 *   test_ir_scenarios BUILD/avr/robot.elf      (robotsim is found beside it)
 */
#include <stdio.h>
#include <string.h>

#include "robotsim_run.h"
#include "testlib.h"

#define TMP "build/test-ir-scenarios"

/* Each case runs in `ideal` and in `real` (robot seed 1, calibrated: robotsim_run.h). A
 * collision or a fault report always fails; not reaching the goal in time is the verdict
 * on the navigation (ROBOTSIM_EXPECT, so that the known-limits list can hold it). */
static void expect_reached(const char *world, const char *options, double limit_s)
{
	char path[128];
	robotsim_result_t r;
	snprintf(path, sizeof path, "worlds/%s.world", world);
	CHECK_MSG(robotsim_run(path, options, &r) == 0, "%s: robotsim gave no summary line", world);
	CHECK_MSG(robotsim_ran(&r), "%s: robotsim failed, exit %d", world, r.exit_code);
	CHECK_MSG(r.min_clearance_cm >= 0.0 && strcmp(r.result, "collision") != 0,
	          "%s: the body touched an obstacle (%s)", world, r.summary);
	ROBOTSIM_EXPECT(r.exit_code == 0 && strcmp(r.result, "reached") == 0, "%s %s: %s", world,
	                options ? options : "", r.summary);
	ROBOTSIM_EXPECT(r.time_s <= limit_s, "%s: %.1f s, limit %.1f s", world, r.time_s, limit_s);
}

/* The same run without the rangers, for the log: what a sonar-only robot does there. */
static void sonar_only(const char *world, const char *options)
{
	char path[128], opt[256];
	robotsim_result_t r;
	snprintf(path, sizeof path, "worlds/%s.world", world);
	snprintf(opt, sizeof opt, "--ir off %s", options ? options : "");
	robotsim_run(path, opt, &r);
}

/* A case in both profiles, then the same run without the rangers for the log. */
#define IR_SCENARIO(name, world, options, limit_s) \
	static void name##_body(void)                  \
	{                                              \
		expect_reached(world, options, limit_s);   \
		sonar_only(world, options);                \
	}                                              \
	TEST(name)                                     \
	{                                              \
		robotsim_in_profiles(#name, name##_body);  \
	}

IR_SCENARIO(test_ir_scenario_thin_post_with_the_centre_sonar_dead, "thin_post", "--dead 2", 45)
IR_SCENARIO(test_ir_scenario_thin_post_with_the_centre_sonar_stuck, "thin_post", "--stuck 2", 45)

/* Walls met at grazing angles (the sonar's blind spot with honest physics): the fused
 * picture still takes the robot round them. */
IR_SCENARIO(test_ir_scenario_oblique_wall, "oblique_wall", NULL, 50)
IR_SCENARIO(test_ir_scenario_oblique_corridor, "oblique_corridor", NULL, 50)

/* Surfaces the two kinds see differently: dark rubber posts absorb the rangers' light (the
 * sonar hears them), a glass wall lets it through (the sonar hears the glass). The fused
 * picture keeps the sonar's returns in both. */
IR_SCENARIO(test_ir_scenario_dark_posts, "dark_posts", NULL, 45)
IR_SCENARIO(test_ir_scenario_glass_wall_with_a_door, "glass_door", NULL, 50)

/* A ranger unplugged, another stuck, mid-run: reported on the link, never a fault stop,
 * the run goes on as with fewer rangers. */
TEST(test_ir_scenario_rangers_failing_mid_run)
{
	robotsim_result_t r;
	CHECK(robotsim_write_file(TMP "/tele.txt", "telemetry 2\n") == 0);
	if (!robotsim_begin("test_ir_scenario_rangers_failing_mid_run", "real"))
		return;
	CHECK(robotsim_run("worlds/clutter.world",
	                   "--ir-dead 0 --ir-stuck 2 --fail-at 4 --uart " TMP
	                   "/tele.txt --uart-log " TMP "/fail.log",
	                   &r) == 0);
	CHECK_MSG(r.min_clearance_cm >= 0.0, "%s", r.summary);
	ROBOTSIM_EXPECT(strcmp(r.result, "reached") == 0, "%s", r.summary);
	robotsim_end();
	const char *log = robotsim_slurp(TMP "/fail.log");
	CHECK_MSG(robotsim_count(log, "ev=fault") == 0, "a ranger's fault stopped the robot");
	CHECK_MSG(strstr(log, "rangers failed (unplugged 01, stuck 04)") != NULL,
	          "no failure in the log");
	CHECK_MSG(strstr(log, "ir=x,") != NULL, "the unplugged ranger never showed as x");
}

/* Without rangers (--ir off): the firmware finds none and is a sonar-only robot, with no
 * fault and no infrared line on its link. */
TEST(test_ir_scenario_without_rangers)
{
	robotsim_result_t r;
	CHECK(robotsim_write_file(TMP "/tele.txt", "telemetry 2\n") == 0);
	if (!robotsim_begin("test_ir_scenario_without_rangers", "real"))
		return;
	CHECK(robotsim_run("worlds/staggered.world",
	                   "--ir off --uart " TMP "/tele.txt --uart-log " TMP "/off.log", &r) == 0);
	CHECK_MSG(r.min_clearance_cm >= 0.0, "%s", r.summary);
	ROBOTSIM_EXPECT(strcmp(r.result, "reached") == 0, "%s", r.summary);
	robotsim_end();
	const char *log = robotsim_slurp(TMP "/off.log");
	CHECK(robotsim_count(log, " t=") >= 20 || robotsim_count(log, "t=") >= 20);
	CHECK_EQ(robotsim_count(log, "ir="), 0);
	CHECK_EQ(robotsim_count(log, "ev=fault"), 0);
}
