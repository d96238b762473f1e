/*
 * Tests of robotsim's CPU time per task (sim/cpu_tasks.h): the mapping of the firmware's
 * functions and interrupt vectors to tasks, read from the real firmware's ELF, a
 * --cpu-tasks run whose shares add up to 100 % and to cpu_load_pct's cycles awake, and the
 * same run with and without --cpu-tasks (counting must not move a cycle of it).
 *
 *   test_cpu_tasks BUILD/avr/robot.elf      (robotsim is found beside it: BUILD/sim/robotsim)
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cpu_tasks.h"
#include "robotsim_run.h"
#include "testlib.h"

/* Names and source files of each kind map to their task. */
/* The interrupt vectors of each board, by avr-libc's numbers (written out here, not read
 * from board.h, which they check). */
static const struct {
	const char *name, *what;
	cpu_task_t task;
} board_vectors[] = {
#ifdef BOARD_MEGA2560
	{ "__vector_5", "INT4", CPU_TASK_SPEED },
	{ "__vector_6", "INT5", CPU_TASK_SPEED },
	{ "__vector_21", "TIMER0_COMPA", CPU_TASK_TICK },
	{ "__vector_30", "EE_READY", CPU_TASK_LINK },
	{ "__vector_41", "TIMER4_CAPT", CPU_TASK_SONAR },
	{ "__vector_42", "TIMER4_COMPA", CPU_TASK_SONAR },
	{ "__vector_36", "USART1_RX", CPU_TASK_LINK },
	{ "__vector_37", "USART1_UDRE", CPU_TASK_LINK },
	{ "__vector_29", "ADC: infrared", CPU_TASK_SONAR },
#else
	{ "__vector_5", "INT4", CPU_TASK_SPEED },
	{ "__vector_6", "INT5", CPU_TASK_SPEED },
	{ "__vector_15", "TIMER0_COMP", CPU_TASK_TICK },
	{ "__vector_22", "EE_READY", CPU_TASK_LINK },
	{ "__vector_25", "TIMER3_CAPT", CPU_TASK_SONAR },
	{ "__vector_26", "TIMER3_COMPA", CPU_TASK_SONAR },
	{ "__vector_30", "USART1_RX", CPU_TASK_LINK },
	{ "__vector_31", "USART1_UDRE", CPU_TASK_LINK },
	{ "__vector_21", "ADC: infrared", CPU_TASK_SONAR },
#endif
};

TEST(test_cpu_tasks_classify_by_name_file_and_vector)
{
	CHECK_EQ(cpu_tasks_classify("nav_step", NULL), CPU_TASK_NAV);
	CHECK_EQ(cpu_tasks_classify("sup_step", NULL), CPU_TASK_NAV);
	CHECK_EQ(cpu_tasks_classify("fuzzy_eval", NULL), CPU_TASK_NAV);
	CHECK_EQ(cpu_tasks_classify("sonar_poll", NULL), CPU_TASK_SONAR);
	CHECK_EQ(cpu_tasks_classify("motor_ctl_step", NULL), CPU_TASK_SPEED);
	CHECK_EQ(cpu_tasks_classify("odometry_update", NULL), CPU_TASK_SPEED);
	CHECK_EQ(cpu_tasks_classify("cmd_exec", NULL), CPU_TASK_LINK);
	CHECK_EQ(cpu_tasks_classify("telemetry_send", NULL), CPU_TASK_LINK);
	CHECK_EQ(cpu_tasks_classify("settings_save", NULL), CPU_TASK_LINK);
	CHECK_EQ(cpu_tasks_classify("eeprom_read_byte", NULL), CPU_TASK_LINK);
	CHECK_EQ(cpu_tasks_classify("clock_ms", NULL), CPU_TASK_TICK);
	CHECK_EQ(cpu_tasks_classify("fx_mul_q15", NULL), CPU_TASK_SHARED);
	CHECK_EQ(cpu_tasks_classify("__udivmodsi4", NULL), CPU_TASK_SHARED);
	CHECK_EQ(cpu_tasks_classify("memcpy", NULL), CPU_TASK_SHARED);
	CHECK_EQ(cpu_tasks_classify("main", NULL), CPU_TASK_MAIN);
	CHECK_EQ(cpu_tasks_classify("frobnicate", NULL), CPU_TASK_OTHER);
	/* A local function goes by its file, whatever its name says. */
	CHECK_EQ(cpu_tasks_classify("follow", "supervisor.c"), CPU_TASK_NAV);
	CHECK_EQ(cpu_tasks_classify("control", "nav.c"), CPU_TASK_NAV);
	CHECK_EQ(cpu_tasks_classify("next_slot", "sonar_avr.c"), CPU_TASK_SONAR);
	CHECK_EQ(cpu_tasks_classify("cal_step", "motor_ctl.c"), CPU_TASK_SPEED);
	CHECK_EQ(cpu_tasks_classify("poll_link", "main.c"), CPU_TASK_MAIN);
	CHECK_EQ(cpu_tasks_classify("finish_line", "link_rx.c"), CPU_TASK_LINK);
	CHECK_EQ(cpu_tasks_classify("nav_like", "mystery.c"), CPU_TASK_OTHER);
	CHECK_EQ(cpu_tasks_classify("__udivmodsi4_loop", "_udivmodsi4.o"), CPU_TASK_SHARED);
	/* The board's vectors (avr-libc numbers) as it wires them. */
	for (size_t i = 0; i < sizeof board_vectors / sizeof board_vectors[0]; i++)
		CHECK_MSG(cpu_tasks_classify(board_vectors[i].name, NULL) == board_vectors[i].task,
		          "%s (%s): task %s", board_vectors[i].name, board_vectors[i].what,
		          cpu_tasks_name(cpu_tasks_classify(board_vectors[i].name, NULL)));
	CHECK_EQ(cpu_tasks_classify("ir_poll", NULL), CPU_TASK_SONAR);
	CHECK_EQ(cpu_tasks_classify("fusion_add_ir", NULL), CPU_TASK_SONAR);
	CHECK_EQ(cpu_tasks_classify("__vector_1", NULL), CPU_TASK_OTHER); /* INT0: unused */
	for (int t = 0; t < CPU_TASK_COUNT; t++)
		CHECK(strcmp(cpu_tasks_name((cpu_task_t)t), "?") != 0);
	CHECK(strcmp(cpu_tasks_name(CPU_TASK_COUNT), "?") == 0);
}

static void expect_task(const cpu_tasks_t *c, const char *name, cpu_task_t task)
{
	const cpu_func_t *f = cpu_tasks_find(c, name);
	CHECK_MSG(f != NULL, "%s: not in the firmware's symbol table", name);
	if (!f)
		return;
	/* Its first and last byte, through the address lookup the sampler uses. */
	CHECK_MSG(cpu_tasks_of(c, f->addr) == task && cpu_tasks_of(c, f->addr + f->size - 1) == task,
	          "%s at 0x%x: task %s, expected %s", name, (unsigned)f->addr,
	          cpu_tasks_name(cpu_tasks_of(c, f->addr)), cpu_tasks_name(task));
}

/* The real firmware's functions, C and assembly (the engine, libgcc's routines), land in
 * their tasks; code in no task is a few bytes at most (the vector table, startup). */
TEST(test_cpu_tasks_real_firmware_symbols)
{
	cpu_tasks_t c;
	if (cpu_tasks_load(&c, robotsim_firmware()) != 0) {
		CHECK_MSG(0, "cannot load %s", robotsim_firmware());
		return;
	}
	static const struct {
		const char *name;
		cpu_task_t task;
	} expected[] = {
		{ "nav_step", CPU_TASK_NAV },    { "fuzzy_eval", CPU_TASK_NAV },
		{ "follow", CPU_TASK_NAV },      { "control", CPU_TASK_NAV },
		{ "next_slot", CPU_TASK_SONAR }, { "__udivmodsi4", CPU_TASK_SHARED },
		{ "__mulsi3", CPU_TASK_SHARED }, { "fx_mul_q15", CPU_TASK_SHARED },
		{ "main", CPU_TASK_MAIN },
	};
	for (size_t i = 0; i < sizeof expected / sizeof expected[0]; i++)
		expect_task(&c, expected[i].name, expected[i].task);
	/* Every vector the board wires has its handler in the firmware (the EEPROM's too). */
	for (size_t i = 0; i < sizeof board_vectors / sizeof board_vectors[0]; i++)
		expect_task(&c, board_vectors[i].name, board_vectors[i].task);
	CHECK(cpu_tasks_find(&c, "no_such_function") == NULL);
	CHECK_EQ(cpu_tasks_of(&c, 0x1FFFFu), CPU_TASK_OTHER); /* past the code */
	uint32_t other = 0, all = 0;
	for (int i = 0; i < c.n_func; i++) {
		all += c.func[i].size;
		if (c.func[i].task == CPU_TASK_OTHER)
			other += c.func[i].size;
		if (i > 0)
			CHECK(c.func[i].addr >= c.func[i - 1].addr);
	}
	CHECK_MSG(all > 10000 && other * 100 < all, "%u of %u code bytes in no task", other, all);
	cpu_tasks_free(&c);
	CHECK_EQ(cpu_tasks_load(&c, "build/no-such.elf"), -1);
}

/* A step's cycles count where the PC is, asleep ones as idle; past the table (or without
 * one) the lookup by address answers the same. */
TEST(test_cpu_tasks_counting)
{
	cpu_func_t f[2] = { { 0x100, 0x10, CPU_TASK_NAV, "a" }, { 0x200, 0x20, CPU_TASK_SONAR, "b" } };
	cpu_tasks_t c;
	memset(&c, 0, sizeof c);
	c.func = f;
	c.n_func = 2;
	cpu_tasks_count(&c, 0x100, 0, 500);
	cpu_tasks_count(&c, 0x10E, 2, 0);
	cpu_tasks_count(&c, 0x110, 1, 0);
	cpu_tasks_count(&c, 0x21E, 3, 7);
	CHECK_EQ(c.total, 513);
	CHECK_EQ(c.asleep, 507);
	CHECK_EQ(c.cycles[CPU_TASK_NAV], 2);
	CHECK_EQ(c.cycles[CPU_TASK_OTHER], 1);
	CHECK_EQ(c.cycles[CPU_TASK_SONAR], 3);
	uint8_t table[0x110 / 2];
	memset(table, CPU_TASK_LINK, sizeof table);
	c.task_at = table;
	c.n_words = sizeof table;
	cpu_tasks_count(&c, 0x10E, 4, 0); /* the table's answer */
	cpu_tasks_count(&c, 0x210, 5, 0); /* past it: by address */
	CHECK_EQ(c.cycles[CPU_TASK_LINK], 4);
	CHECK_EQ(c.cycles[CPU_TASK_SONAR], 8);
}

/* The table cpu_tasks_load() fills agrees with the lookup by address on every word of the
 * real firmware's code. */
TEST(test_cpu_tasks_table_matches_lookup)
{
	cpu_tasks_t c;
	if (cpu_tasks_load(&c, robotsim_firmware()) != 0) {
		CHECK_MSG(0, "cannot load %s", robotsim_firmware());
		return;
	}
	CHECK(c.task_at != NULL && c.n_words > 5000);
	uint32_t differ = 0;
	for (uint32_t w = 0; c.task_at && w < c.n_words; w++)
		differ += c.task_at[w] != (uint8_t)cpu_tasks_of(&c, 2u * w);
	CHECK_EQ(differ, 0);
	cpu_tasks_free(&c);
	CHECK(c.task_at == NULL && c.func == NULL);
}

/* A run with --cpu-tasks: every task the robot runs shows, the shares and idle add up to
 * 100 %, and the awake shares add up to cpu_load_pct (the same cycles; the print's
 * rounding apart). */
TEST(test_cpu_tasks_robotsim_shares_add_up)
{
	robotsim_result_t r;
	if (robotsim_run("worlds/open_field.world", "--cpu-tasks --timeout 30", &r) != 0) {
		CHECK_MSG(0, "robotsim gave no summary: %s", r.messages);
		return;
	}
	CHECK(robotsim_ran(&r));
	const char *line = strstr(r.messages, "cpu_tasks:");
	CHECK_MSG(line != NULL, "no cpu_tasks: line in %s", r.messages);
	if (!line)
		return;
	double sum = 0, awake = 0, idle = -1, cycles = 0;
	int keys = 0;
	for (int t = 0; t < CPU_TASK_COUNT; t++) {
		char key[32];
		snprintf(key, sizeof key, " %s_pct=", cpu_tasks_name((cpu_task_t)t));
		const char *k = strstr(line, key);
		CHECK_MSG(k != NULL, "%s missing", key);
		if (!k)
			continue;
		double v = atof(k + strlen(key));
		keys++;
		sum += v;
		awake += v;
		if (t <= CPU_TASK_LINK)
			CHECK_MSG(v > 0.0, "%s %.2f: the robot runs that task", key, v);
	}
	const char *k = strstr(line, " idle_pct=");
	const char *s = strstr(line, " cycles=");
	CHECK(k && s);
	if (!k || !s)
		return;
	idle = atof(k + 10);
	cycles = atof(s + 8);
	sum += idle;
	CHECK_EQ(keys, CPU_TASK_COUNT);
	CHECK_NEAR(sum, 100.0, 0.06); /* nine figures rounded to 0.01 */
	/* Every cycle of the run, from the first: sim_s at 16 MHz (to the print's 0.01 s). */
	CHECK_NEAR(cycles / 16e6, robotsim_stat(&r, "sim_s"), 0.01);
	double load = robotsim_stat(&r, "cpu_load_pct");
	CHECK(load > 0);
	CHECK_MSG(fabs(awake - load) <= 0.06, "awake shares %.2f %% vs cpu_load_pct %.2f %%", awake,
	          load);
}

/* The stats line without the wall-clock figures (wall_s, speed_x). */
static void stats_of_run(const robotsim_result_t *r, char *out, size_t n)
{
	out[0] = '\0';
	char copy[sizeof r->stats];
	snprintf(copy, sizeof copy, "%s", r->stats);
	for (char *tok = strtok(copy, " "); tok; tok = strtok(NULL, " "))
		if (strncmp(tok, "wall_s=", 7) != 0 && strncmp(tok, "speed_x=", 8) != 0)
			snprintf(out + strlen(out), n - strlen(out), "%s ", tok);
}

/* Counting the CPU's time does not change the run it counts: with and without --cpu-tasks
 * the robot takes the same path to the cycle (the same summary, the same stats), on the demo
 * world with noise and dropouts. A sampler with a cycle timer of its own moved the sleeping
 * CPU's interrupts by a cycle (docs/simavr.md, trap 20) and with them the whole path. */
TEST(test_cpu_tasks_does_not_change_the_run)
{
	static const char *const options[] = {
		"--timeout 60 --noise 1 --dropout 0.02 --seed 3",
		"--timeout 60 --profile ideal",
	};
	for (size_t i = 0; i < sizeof options / sizeof options[0]; i++) {
		char with_tasks[160];
		snprintf(with_tasks, sizeof with_tasks, "%s --cpu-tasks", options[i]);
		robotsim_result_t plain, counted;
		if (robotsim_run("worlds/demo.world", options[i], &plain) != 0 ||
		    robotsim_run("worlds/demo.world", with_tasks, &counted) != 0) {
			CHECK_MSG(0, "robotsim gave no summary (%s)", options[i]);
			continue;
		}
		CHECK_MSG(strcmp(plain.summary, counted.summary) == 0, "%s: \"%s\" against \"%s\"",
		          options[i], plain.summary, counted.summary);
		char a[256], b[256];
		stats_of_run(&plain, a, sizeof a);
		stats_of_run(&counted, b, sizeof b);
		CHECK_MSG(strcmp(a, b) == 0, "%s: stats \"%s\" against \"%s\"", options[i], a, b);
	}
}
