/*
 * Scenario tests (issue 6): the real firmware drives the simulated robot through the worlds
 * in worlds/, through build/sim/robotsim exactly as a builder runs it. Each asserts
 * "reached, no collision, within a time limit" from robotsim's exit status and summary
 * line; u_trap is the documented known limit of a reactive controller: there only "no
 * collision" is asserted.
 *
 *   test_scenarios BUILD/avr/robot.elf      (robotsim is found beside it: BUILD/sim/robotsim)
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "testlib.h"

typedef struct {
	int exit_code;            /* robotsim's exit status (-1: could not run) */
	char result[16];
	double time_s, path_cm, shortest_cm, ratio, min_clearance_cm;
	char summary[256];
} run_t;

static char robotsim_path[600], elf_path[512];

static void locate(void)
{
	if (robotsim_path[0])
		return;
	const char *elf = testlib_arg(0) ? testlib_arg(0) : "build/avr/robot.elf";
	snprintf(elf_path, sizeof elf_path, "%s", elf);
	/* BUILD/avr/robot.elf -> BUILD/sim/robotsim */
	char dir[560];
	snprintf(dir, sizeof dir, "%s", elf);
	char *slash = strrchr(dir, '/');
	if (slash)
		*slash = '\0';
	slash = strrchr(dir, '/');
	if (slash)
		slash[1] = '\0';
	else
		snprintf(dir, sizeof dir, "./");
	snprintf(robotsim_path, sizeof robotsim_path, "%ssim/robotsim", dir);
}

/* Runs robotsim on worlds/NAME.world with extra options; fills r from its last line. */
static int run(const char *world, const char *options, run_t *r)
{
	locate();
	memset(r, 0, sizeof *r);
	r->exit_code = -1;
	char cmdline[2048];
	snprintf(cmdline, sizeof cmdline, "%s --firmware %s %s worlds/%s.world 2>&1", robotsim_path,
	         elf_path, options ? options : "", world);
	FILE *p = popen(cmdline, "r");
	if (!p)
		return -1;
	char line[256];
	while (fgets(line, sizeof line, p)) {
		line[strcspn(line, "\n")] = '\0';
		if (strncmp(line, "result=", 7) == 0)
			memcpy(r->summary, line, sizeof line);
	}
	int status = pclose(p);
	r->exit_code = (status >= 0 && (status & 0x7f) == 0) ? (status >> 8) & 0xff : -1;
	if (sscanf(r->summary, "result=%15s time_s=%lf path_cm=%lf shortest_cm=%lf ratio=%lf min_clearance_cm=%lf",
	           r->result, &r->time_s, &r->path_cm, &r->shortest_cm, &r->ratio, &r->min_clearance_cm) != 6)
		return -1;
	printf("  %-16s %-28s %s\n", world, options ? options : "", r->summary);
	return 0;
}

/* The standard assertion: reached within limit_s, never touching an obstacle. */
static void expect_reached(const char *world, const char *options, double limit_s)
{
	run_t r;
	CHECK_MSG(run(world, options, &r) == 0, "%s: robotsim gave no summary line", world);
	CHECK_MSG(r.exit_code == 0, "%s: exit %d (%s)", world, r.exit_code, r.summary);
	CHECK_MSG(strcmp(r.result, "reached") == 0, "%s: %s", world, r.summary);
	CHECK_MSG(r.min_clearance_cm >= 0.0, "%s: the body touched an obstacle (%s)", world, r.summary);
	CHECK_MSG(r.time_s <= limit_s, "%s: %.1f s, limit %.1f s", world, r.time_s, limit_s);
}

TEST(test_scenario_open_field) { expect_reached("open_field", NULL, 30); }
TEST(test_scenario_dead_ahead) { expect_reached("dead_ahead", NULL, 40); }
TEST(test_scenario_offset) { expect_reached("offset", NULL, 40); }
TEST(test_scenario_staggered) { expect_reached("staggered", NULL, 50); }
TEST(test_scenario_wall_door) { expect_reached("wall_door", NULL, 60); }
TEST(test_scenario_corridor_posts) { expect_reached("corridor_posts", NULL, 60); }
TEST(test_scenario_clutter) { expect_reached("clutter", NULL, 90); }
TEST(test_scenario_goal_behind) { expect_reached("goal_behind", NULL, 40); }
TEST(test_scenario_demo) { expect_reached("demo", NULL, 60); }
TEST(test_scenario_staggered_noise_dropout) { expect_reached("staggered", "--noise 2 --dropout 0.05 --seed 7", 60); }
TEST(test_scenario_clutter_noise_dropout) { expect_reached("clutter", "--noise 2 --dropout 0.05 --seed 11", 100); }

TEST(test_scenario_u_trap_known_limit_no_collision)
{
	/* A reactive controller follows the line into the U and circles there: this world
	 * documents that limit. What must hold anyway is safety: no collision. */
	run_t r;
	CHECK(run("u_trap", "--timeout 60", &r) == 0);
	CHECK_MSG(r.exit_code == 0 || r.exit_code == 2, "u_trap: exit %d (%s)", r.exit_code, r.summary);
	CHECK_MSG(r.min_clearance_cm >= 0.0, "u_trap: collision (%s)", r.summary);
}

TEST(test_scenario_bad_world_is_refused)
{
	run_t r;
	locate();
	FILE *f = fopen("build/bad.world", "w");
	CHECK(f != NULL);
	if (!f)
		return;
	fputs("start 0 0 0\ngoal 100 0\ncircle 50 0 oops\n", f);
	fclose(f);
	char cmdline[2048];
	snprintf(cmdline, sizeof cmdline, "%s --firmware %s build/bad.world 2>&1", robotsim_path, elf_path);
	FILE *p = popen(cmdline, "r");
	CHECK(p != NULL);
	if (!p)
		return;
	char line[512], all[2048] = "";
	while (fgets(line, sizeof line, p))
		strncat(all, line, sizeof all - strlen(all) - 1);
	int status = pclose(p);
	CHECK_EQ((status >> 8) & 0xff, 3);
	CHECK_MSG(strstr(all, "bad.world:3") != NULL, "no file:line in: %s", all);
	(void)r;
}
