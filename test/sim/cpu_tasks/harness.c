/*
 * Tests of robotsim's CPU time per task (sim/cpu_tasks.h): the mapping of the firmware's
 * functions and interrupt vectors to tasks, read from the real firmware's ELF, and a
 * --cpu-tasks run whose shares add up to 100 % and agree with the cycle count of
 * cpu_load_pct within the sampling error.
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

/* A sample counts where the PC is, and the sampling interval stays in 0.5..1.5 ms. */
TEST(test_cpu_tasks_sampling)
{
	cpu_func_t f[2] = { { 0x100, 0x10, CPU_TASK_NAV, "a" }, { 0x200, 0x20, CPU_TASK_SONAR, "b" } };
	cpu_tasks_t c;
	memset(&c, 0, sizeof c);
	c.func = f;
	c.n_func = 2;
	c.rng = 1;
	cpu_tasks_sample(&c, 1, 0x100);
	cpu_tasks_sample(&c, 0, 0x10F);
	cpu_tasks_sample(&c, 0, 0x110);
	cpu_tasks_sample(&c, 0, 0x21F);
	CHECK_EQ(c.total, 4);
	CHECK_EQ(c.asleep, 1);
	CHECK_EQ(c.samples[CPU_TASK_NAV], 1);
	CHECK_EQ(c.samples[CPU_TASK_OTHER], 1);
	CHECK_EQ(c.samples[CPU_TASK_SONAR], 1);
	uint64_t lo = ~0ull, hi = 0, sum = 0;
	for (int i = 0; i < 10000; i++) {
		uint64_t n = cpu_tasks_next_cycles(&c, 16000000u);
		lo = n < lo ? n : lo;
		hi = n > hi ? n : hi;
		sum += n;
	}
	CHECK(lo >= 8000 && lo < 8100);
	CHECK(hi <= 24000 && hi > 23900);
	CHECK_NEAR((double)sum / 10000.0, 16000.0, 200.0);
}

/* A run with --cpu-tasks: every task the robot runs shows, the shares and idle add up to
 * 100 %, and the awake shares agree with cpu_load_pct (cycles awake) within the sampling
 * error (four standard deviations of the binomial count, and the print's rounding). */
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
	double sum = 0, awake = 0, idle = -1, samples = 0;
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
	const char *s = strstr(line, " samples=");
	CHECK(k && s);
	if (!k || !s)
		return;
	idle = atof(k + 10);
	samples = atof(s + 9);
	sum += idle;
	CHECK_EQ(keys, CPU_TASK_COUNT);
	CHECK_NEAR(sum, 100.0, 0.06); /* nine figures rounded to 0.01 */
	CHECK(samples > 5000);        /* about 1 kHz over the run (5 s or more) */
	double load = robotsim_stat(&r, "cpu_load_pct");
	CHECK(load > 0);
	double p = load / 100.0;
	double sigma_pct = 100.0 * sqrt(p * (1 - p) / samples);
	CHECK_MSG(fabs(awake - load) <= 4 * sigma_pct + 0.06,
	          "awake shares %.2f %% vs cpu_load_pct %.2f %% (sigma %.3f)", awake, load, sigma_pct);
}
