/*
 * robotsim's early ends (result=unreachable exit 4, result=stopped exit 5) with a test
 * firmware that sends the event lines on cue (fw.c) and with the real firmware's fault stop.
 *
 *   test_early_end BUILD/avr/test_early_end.elf      (robotsim and robot.elf beside it)
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "robotsim_run.h"
#include "testlib.h"

#define TMP "build/test-early-end"

static void write_file(const char *path, const char *text)
{
	robotsim_write_file(path, text);
}

/* Runs the test firmware with a --uart script. */
static void run_script(const char *script, const char *options, robotsim_result_t *r)
{
	write_file(TMP "/script.txt", script);
	char opt[256];
	snprintf(opt, sizeof opt, "--uart " TMP "/script.txt %s", options ? options : "");
	CHECK(robotsim_run("worlds/open_field.world", opt, r) == 0);
}

TEST(test_early_end_unreachable_ends_at_once)
{
	robotsim_result_t r;
	run_script("@2 say ev=unreachable t=2000 why=0000\n", "--timeout 30", &r);
	CHECK_EQ(r.exit_code, 4);
	CHECK_MSG(strcmp(r.result, "unreachable") == 0, "%s", r.summary);
	CHECK_MSG(r.time_s >= 2.0 && r.time_s < 2.2, "ended at %.2f s, the event came at 2 s",
	          r.time_s);
	CHECK_MSG(strstr(r.summary, "ratio=none"), "a run that did not reach has no ratio: %s",
	          r.summary);
}

TEST(test_early_end_blocked_then_still_for_5s_is_stopped)
{
	robotsim_result_t r;
	run_script("@1 say ev=blocked t=1000 why=0080\n", "--timeout 30", &r);
	CHECK_EQ(r.exit_code, 5);
	CHECK_MSG(strcmp(r.result, "stopped") == 0, "%s", r.summary);
	CHECK_MSG(r.time_s >= 5.99 && r.time_s < 6.2, "ended at %.2f s: event at 1 s + 5 s", r.time_s);
}

TEST(test_early_end_fault_is_stopped_too)
{
	robotsim_result_t r;
	run_script("@3 say ev=fault t=3000 why=0800\n", "--timeout 30", &r);
	CHECK_EQ(r.exit_code, 5);
	CHECK_MSG(r.time_s >= 7.99 && r.time_s < 8.2, "ended at %.2f s: event at 3 s + 5 s", r.time_s);
}

TEST(test_early_end_driving_again_cancels_and_a_new_event_rearms)
{
	/* Blocked at 1 s, driving again at 3 s (the stop was not for good), a fault at 8 s. */
	robotsim_result_t r;
	run_script("@1 say ev=blocked t=1000 why=0080\n@3 state 1\n@8 say ev=fault t=8000 why=0400\n",
	           "--timeout 30", &r);
	CHECK_EQ(r.exit_code, 5);
	CHECK_MSG(r.time_s >= 12.99 && r.time_s < 13.2, "ended at %.2f s: fault at 8 s + 5 s",
	          r.time_s);
	/* Another event (here reached) also ends the wait. */
	run_script("@1 say ev=blocked t=1000 why=0080\n@2 say ev=reached t=2000 why=0002\n",
	           "--timeout 9", &r);
	CHECK_MSG(r.exit_code == 2 && strcmp(r.result, "timeout") == 0, "%s (exit %d)", r.summary,
	          r.exit_code);
}

TEST(test_early_end_none_without_an_event)
{
	robotsim_result_t r;
	run_script("@1 say hello\n", "--timeout 8", &r);
	CHECK_MSG(r.exit_code == 2 && strcmp(r.result, "timeout") == 0, "%s (exit %d)", r.summary,
	          r.exit_code);
	CHECK_NEAR(r.time_s, 8.0, 0.01);
}

TEST(test_early_end_real_firmware_every_sensor_dead)
{
	/* The real firmware reports ev=fault when every sensor is dead, stops, and robotsim ends
	 * the run 5 s later instead of waiting for the timeout. */
	char elf[600];
	snprintf(elf, sizeof elf, "%s", robotsim_firmware());
	char *slash = strrchr(elf, '/');
	snprintf(slash ? slash + 1 : elf, sizeof elf - (size_t)(slash ? slash + 1 - elf : 0),
	         "robot.elf");
	char opt[800];
	snprintf(opt, sizeof opt,
	         "--dead 0,1,2,3,4 --fail-at 3 --timeout 60 --uart-log " TMP "/dead.log");
	robotsim_result_t r;
	CHECK(robotsim_run_firmware(elf, "worlds/open_field.world", opt, &r) == 0);
	CHECK_EQ(r.exit_code, 5);
	CHECK_MSG(strcmp(r.result, "stopped") == 0, "%s", r.summary);
	CHECK_MSG(r.time_s > 8.0 && r.time_s < 9.5, "ended at %.2f s: failure at 3 s, stop, + 5 s",
	          r.time_s);
	CHECK_MSG(r.min_clearance_cm > 0, "%s", r.summary);
}
