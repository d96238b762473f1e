/*
 * Big worlds and maps with the real firmware (issue 17), through build/sim/robotsim as a
 * builder runs it: a generated field of 10,000 obstacles loads, plans and runs (a short
 * run: it is not asked to reach a goal 100 m away); the flat of worlds/flat.world, a map
 * with two doors on the way, is reached without touching anything (in the `ideal` and the
 * `real` profile, with the known limits of robotsim_run.c); a world whose map is broken is
 * refused with the map's file and line; make bench's per-level script runs each world once
 * per noise seed.
 *
 *   test_worlds BUILD/avr/robot.elf      (robotsim is found beside it: BUILD/sim/robotsim)
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "robotsim_run.h"
#include "testlib.h"
#include "world/world.h"
#include "world/world_gen.h"

TEST(test_worlds_ten_thousand_obstacles_load_plan_and_run)
{
	static world_t w;
	char err[WORLD_ERR_MAX];
	CHECK_MSG(world_generate_field(&w, 17, 10000, err, sizeof err) == 0, "%s", err);
	CHECK(world_save("build/test-worlds-10k.world", &w,
	                 "test_worlds: a field of 10,000 obstacles") == 0);
	world_free(&w);
	robotsim_result_t r;
	CHECK(robotsim_run("build/test-worlds-10k.world", "--timeout 20", &r) == 0);
	/* It ran the whole time, drove, never touched anything, and had a shortest path. */
	CHECK_MSG(r.exit_code == 2 && strcmp(r.result, "timeout") == 0, "exit %d (%s)", r.exit_code,
	          r.summary);
	CHECK_NEAR(r.time_s, 20.0, 0.01);
	CHECK_MSG(r.path_cm > 100.0, "drove only %.1f cm", r.path_cm);
	CHECK_MSG(r.min_clearance_cm >= 0.0, "touched an obstacle (%s)", r.summary);
	CHECK_MSG(r.shortest_cm > 9000.0, "no shortest path across the field (%s)", r.summary);
	printf("  10,000 obstacles: %s\n", r.stats);
}

static void flat_map_reached_body(void)
{
	robotsim_result_t r;
	CHECK(robotsim_run("worlds/flat.world", "--timeout 95", &r) == 0);
	CHECK_MSG(robotsim_ran(&r), "robotsim failed, exit %d", r.exit_code);
	ROBOTSIM_EXPECT(r.exit_code == 0 && strcmp(r.result, "reached") == 0, "exit %d (%s)",
	                r.exit_code, r.summary);
	ROBOTSIM_EXPECT(r.min_clearance_cm >= 0.0, "touched the map (%s)", r.summary);
	ROBOTSIM_EXPECT(r.time_s <= 90.0, "%.1f s", r.time_s);
	CHECK(r.shortest_cm > 400.0);
}

TEST(test_worlds_flat_map_is_reached)
{
	robotsim_in_profiles("test_worlds_flat_map_is_reached", flat_map_reached_body);
}

static void flat_map_noise_body(void)
{
	robotsim_result_t r;
	CHECK(robotsim_run("worlds/flat.world", "--noise 2 --dropout 0.05 --seed 5 --timeout 90", &r) ==
	      0);
	CHECK_MSG(robotsim_ran(&r), "robotsim failed, exit %d", r.exit_code);
	ROBOTSIM_EXPECT(r.exit_code == 0 || r.exit_code == 2, "exit %d (%s)", r.exit_code, r.summary);
	ROBOTSIM_EXPECT(r.min_clearance_cm >= 0.0, "touched the map (%s)", r.summary);
}

TEST(test_worlds_flat_map_with_noise_never_collides)
{
	robotsim_in_profiles("test_worlds_flat_map_with_noise_never_collides", flat_map_noise_body);
}

TEST(test_worlds_broken_map_is_refused_with_file_and_line)
{
	FILE *f = fopen("build/test-worlds-bad.yaml", "w");
	CHECK(f != NULL);
	if (!f)
		return;
	fputs("image: ../worlds/flat.pgm\nresolution: 0.05\norigin: [0, 0]\n", f);
	fclose(f);
	f = fopen("build/test-worlds-bad.world", "w");
	CHECK(f != NULL);
	if (!f)
		return;
	fputs("start 100 100 0\ngoal 200 100\nmap test-worlds-bad.yaml\n", f);
	fclose(f);
	robotsim_result_t r;
	robotsim_run("build/test-worlds-bad.world", NULL, &r);
	CHECK_EQ(r.exit_code, 3);
	CHECK_MSG(
			strstr(r.messages,
	               "build/test-worlds-bad.world:3: map: build/test-worlds-bad.yaml:3: origin: expected [X, Y, YAW]"),
			"got: %s", r.messages);
}

/* make bench's per-level figures (tools/bench_levels.sh) run each generated world once per
 * noise seed of BENCH_LEVEL_NOISE_OFFSETS, and take a run that tools/bench.sh already made
 * of the same world and seed from its list instead of running it again: one world of
 * levels 1 and 8, two seeds, and in the reuse list a made-up run of level 1's first seed,
 * which must come through as it is while the other three are run. */
TEST(test_worlds_bench_levels_runs_each_world_once_per_noise_seed)
{
	char build[512], image[600], cmd[4096];
	snprintf(build, sizeof build, "%s", robotsim_build_dir());
	snprintf(image, sizeof image, "%s/calib/robot-1-real.eep", build);
	static const char made_up[] = "L1_s1001+0 result=reached time_s=5.00 path_cm=300.0 "
								  "shortest_cm=300.0 ratio=1.000 min_clearance_cm=9.0 "
								  "last_event=none";
	snprintf(cmd, sizeof cmd,
	         "mkdir -p %s/bench/runs && echo '%s' >%s/bench/runs/test_levels.txt && "
	         "BENCH_LEVEL_NOISE_OFFSETS='0 100' BENCH_TIMEOUT_S=30 BENCH_LEVEL_EEPROM=%s "
	         "tools/bench_levels.sh %s test_levels %s 1 '1 8' 2>&1",
	         build, made_up, build, image, build, robotsim_firmware());
	FILE *p = popen(cmd, "r");
	CHECK_MSG(p != NULL, "cannot run %s", cmd);
	if (!p)
		return;
	char line[256];
	int worlds1 = -1, runs1 = -1, runs8 = -1, score8 = 0;
	while (fgets(line, sizeof line, p)) {
		sscanf(line, "test_levels_L1_worlds=%d", &worlds1);
		sscanf(line, "test_levels_L1_runs=%d", &runs1);
		sscanf(line, "test_levels_L8_runs=%d", &runs8);
		if (strncmp(line, "test_levels_L8_time_score=none", 30) == 0)
			score8 = 1;
	}
	CHECK_MSG(pclose(p) == 0, "tools/bench_levels.sh failed");
	CHECK_EQ(worlds1, 1);
	CHECK_EQ(runs1, 2);
	CHECK_EQ(runs8, 2);
	CHECK_MSG(score8, "level 8 has no time score");
	snprintf(cmd, sizeof cmd, "%s/bench/runs/levels_test_levels.txt", build);
	const char *list = robotsim_slurp(cmd);
	CHECK_MSG(*list != '\0', "no run list %s", cmd);
	CHECK_MSG(strstr(list, made_up) != NULL, "the reused run did not come through: %s", list);
	CHECK_EQ(robotsim_count(list, "L1_s1001+0 "), 1);
	CHECK_EQ(robotsim_count(list, "L1_s1001+100 result="), 1);
	CHECK_EQ(robotsim_count(list, "L8_s8001+0 result="), 1);
	CHECK_EQ(robotsim_count(list, "L8_s8001+100 result="), 1);
}
