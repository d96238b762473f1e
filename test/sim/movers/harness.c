/*
 * Moving obstacles in robotsim (issue 17): who caused a contact, and the real firmware among
 * movers.
 *
 * Contacts, with the early-end test firmware driving blind (test/sim/early_end/fw.c: `drive
 * N` runs both motors open loop, it sees nothing): a robot that drives into a mover caused
 * the collision (result=collision); a mover that runs into a robot at rest, or catches it
 * from behind, did (result=hit_while_stopped, exit 1 too).
 *
 * Scenarios, with the real firmware in the `ideal` and the `real` profile: a person crossing
 * the way (worlds/person_crossing.world) and a person coming down a corridor toward the
 * robot (worlds/corridor_mover.world) are passed without a contact and the goal is reached
 * (in `real` a known limit of robotsim_run.c while the odometry drifts); and over variants
 * of both (speeds, directions, the walker's side of the corridor) the robot never causes a
 * contact. A walker that runs into the robot is not the robot's doing: those runs are
 * counted and listed, not failed (the movers are blind: they walk into a robot that waits,
 * or catch it from behind or beside, where it has no sensor).
 *
 *   test_movers BUILD/avr/robot.elf      (robotsim and test_early_end.elf beside it)
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "robotsim_run.h"
#include "testlib.h"

#define TMP "build/test-movers"

/* The blind test firmware beside the robot's. */
static const char *blind_firmware(void)
{
	static char path[600];
	snprintf(path, sizeof path, "%s", robotsim_firmware());
	char *slash = strrchr(path, '/');
	snprintf(slash ? slash + 1 : path, sizeof path - (size_t)(slash ? slash + 1 - path : 0),
	         "test_early_end.elf");
	return path;
}

/* Runs the blind firmware on a world of its own, told script (a --uart file). */
static void run_blind(const char *name, const char *world, const char *script, robotsim_result_t *r)
{
	char wpath[128], spath[128], opt[256];
	snprintf(wpath, sizeof wpath, TMP "/%s.world", name);
	snprintf(spath, sizeof spath, TMP "/%s.txt", name);
	robotsim_write_file(wpath, world);
	robotsim_write_file(spath, script);
	snprintf(opt, sizeof opt, "--profile ideal --timeout 20 --uart %s --svg " TMP "/%s.svg", spath,
	         name);
	CHECK(robotsim_run_firmware(blind_firmware(), wpath, opt, r) == 0);
}

TEST(test_movers_contact_driving_into_a_mover_is_a_collision)
{
	/* A mover walking away at 5 cm/s, the robot behind it driving at about 16 cm/s. */
	robotsim_result_t r;
	run_blind("into", "start 0 0 0\ngoal 400 0\nmover 10 5 60 0 400 0\n", "drive 400\n", &r);
	CHECK_EQ(r.exit_code, 1);
	CHECK_MSG(strcmp(r.result, "collision") == 0, "%s", r.summary);
	CHECK_MSG(r.min_clearance_cm < 0.0, "%s", r.summary);
	CHECK_MSG(strstr(r.messages, "the robot drove into the mover of line 3"), "%s", r.messages);
	/* The picture marks the end as a contact. */
	const char *svg = robotsim_slurp(TMP "/into.svg");
	CHECK(strstr(svg, "id=\"end\" fill=\"none\" stroke=\"#d62728\"") != NULL);
}

TEST(test_movers_contact_a_mover_running_into_a_robot_at_rest)
{
	/* The robot stands at the start; a mover comes down x = 0 at 50 cm/s and meets it
	 * after (150 - 20) / 50 = 2.6 s. */
	robotsim_result_t r;
	run_blind("at_rest", "start 0 0 0\ngoal 400 0\nmover 10 50 0 150 0 -150\n", "say resting\n",
	          &r);
	CHECK_EQ(r.exit_code, 1);
	CHECK_MSG(strcmp(r.result, "hit_while_stopped") == 0, "%s", r.summary);
	CHECK_NEAR(r.time_s, 2.6, 0.01);
	CHECK_MSG(r.min_clearance_cm < 0.0, "%s", r.summary);
	CHECK_MSG(strstr(r.messages, "the robot was hit by the mover of line 3 (the robot at 0.0 cm/s"),
	          "%s", r.messages);
}

TEST(test_movers_contact_a_mover_catching_up_from_behind)
{
	/* Driving away from a mover that is faster: its doing, though the robot moves. */
	robotsim_result_t r;
	run_blind("behind", "start 0 0 0\ngoal 400 0\nmover 10 80 -100 0 400 0\n", "drive 400\n", &r);
	CHECK_EQ(r.exit_code, 1);
	CHECK_MSG(strcmp(r.result, "hit_while_stopped") == 0, "%s", r.summary);
	CHECK_MSG(r.path_cm > 5.0, "the robot did not drive (%s)", r.summary);
	CHECK_MSG(strstr(r.messages, "the robot was hit by the mover of line 3 (the robot at -"), "%s",
	          r.messages);
}

/* A shipped world: reached within limit_s, no contact at all (the robot's or the mover's). */
static void expect_passed(const char *world, double limit_s)
{
	char opts[64];
	robotsim_result_t r;
	snprintf(opts, sizeof opts, "--timeout %.0f", limit_s + 5.0);
	CHECK(robotsim_run(world, opts, &r) == 0);
	CHECK_MSG(robotsim_ran(&r), "%s: exit %d", world, r.exit_code);
	CHECK_MSG(strcmp(r.result, "collision") != 0 && strcmp(r.result, "hit_while_stopped") != 0 &&
	                  r.min_clearance_cm >= 0.0,
	          "%s: a contact (%s)", world, r.summary);
	ROBOTSIM_EXPECT(r.exit_code == 0 && strcmp(r.result, "reached") == 0, "%s: %s", world,
	                r.summary);
	ROBOTSIM_EXPECT(r.time_s <= limit_s, "%s: %.1f s, limit %.1f s", world, r.time_s, limit_s);
}

static void person_crossing_body(void)
{
	expect_passed("worlds/person_crossing.world", 35);
}
static void corridor_body(void)
{
	expect_passed("worlds/corridor_mover.world", 30);
}

TEST(test_movers_person_crossing_is_passed_and_reached)
{
	robotsim_in_profiles("test_movers_person_crossing_is_passed_and_reached", person_crossing_body);
}

TEST(test_movers_corridor_walker_is_passed_and_reached)
{
	robotsim_in_profiles("test_movers_corridor_walker_is_passed_and_reached", corridor_body);
}

/* Variants: a person crossing at 60 or 100 cm/s, from either side, on a 6 or 8 m track;
 * a walker coming down the corridor at 40 or 60 cm/s on its axis or 20 cm to either side;
 * in both profiles (real: robot 1 calibrated), and once more with sonar noise and dropouts. A
 * contact the robot caused fails the test unless the known-limits list holds it. */
TEST(test_movers_never_the_robots_doing)
{
	static const char *const profiles[] = { "ideal", "real", "real" };
	static const char *const extra[] = { "", "", "--noise 1 --dropout 0.02 --seed 3" };
	/* the noisy pass by a name of its own, so that a known limit can name it alone */
	static const char *const pass[] = { "test_movers_never_the_robots_doing",
		                                "test_movers_never_the_robots_doing",
		                                "test_movers_never_the_robots_doing_with_noise" };
	int runs = 0, hits = 0, reached = 0, collisions = 0;
	char hit_list[2048] = "";
	for (int p = 0; p < 3; p++) {
		if (!robotsim_begin(pass[p], profiles[p]))
			continue; /* another board, a pass the ATmega128 lists */
		for (int v = 0; v < 14; v++) {
			char world[512], name[64], path[128], opts[160];
			if (v < 8) {
				int speed = v & 1 ? 100 : 60, up = (v >> 1) & 1, half = v & 4 ? 400 : 300;
				snprintf(name, sizeof name, "cross_%d_%s_%d", speed, up ? "up" : "down", 2 * half);
				snprintf(world, sizeof world,
				         "start 0 0 0\ngoal 400 0\nmover 10 %d 200 %d 200 %d\n", speed,
				         up ? -half : half, up ? half : -half);
			} else {
				int speed = v < 11 ? 40 : 60, side = (v - 8) % 3 * 20 - 20;
				snprintf(name, sizeof name, "corridor_%d_%+d", speed, side);
				snprintf(world, sizeof world,
				         "start 0 0 0\ngoal 500 0\nwall -500 60 600 60 4\n"
				         "wall -500 -60 600 -60 4\nmover 15 %d 550 %d -450 %d\n",
				         speed, side, side);
			}
			snprintf(path, sizeof path, TMP "/%s.world", name);
			robotsim_write_file(path, world);
			snprintf(opts, sizeof opts, "--timeout 30 %s", extra[p]);
			robotsim_result_t r;
			CHECK(robotsim_run(path, opts, &r) == 0);
			CHECK_MSG(robotsim_ran(&r), "%s: exit %d", name, r.exit_code);
			ROBOTSIM_EXPECT(strcmp(r.result, "collision") != 0,
			                "%s (%s %s): the robot ran into something (%s)\n%s", name, profiles[p],
			                extra[p], r.summary, r.messages);
			collisions += strcmp(r.result, "collision") == 0;
			runs++;
			reached += strcmp(r.result, "reached") == 0;
			if (strcmp(r.result, "hit_while_stopped") == 0) {
				hits++;
				snprintf(hit_list + strlen(hit_list), sizeof hit_list - strlen(hit_list),
				         " %s (%s, %.1f s)", name, profiles[p], r.time_s);
			}
		}
		robotsim_end();
	}
	printf("  movers: %d runs, %d collisions, %d reached, %d hit_while_stopped:%s\n", runs,
	       collisions, reached, hits, hits ? hit_list : " none");
}
