/*
 * Tests of robotsim's inputs and outputs, run as a builder runs it (a child process, the
 * real firmware): a --uart script of any size reaches the robot whole, line for line, at
 * the pace its USART takes; bad inputs and unusable output paths are refused before the
 * run with exit status 3 and a message naming the file (and line); write errors after the
 * run are reported, also with exit status 3.
 *
 *   test_robotsim_io BUILD/avr/robot.elf      (robotsim is found beside it: BUILD/sim/robotsim)
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "robotsim_run.h"
#include "testlib.h"

#define TMP "build/test-robotsim-io"

static void write_file(const char *path, const char *text, size_t len)
{
	if (system("mkdir -p " TMP "/adir") != 0)
		return;
	FILE *f = fopen(path, "wb");
	CHECK(f != NULL);
	if (f) {
		fwrite(text, 1, len, f);
		fclose(f);
	}
}

static int count_lines(const char *path, const char *needle)
{
	FILE *f = fopen(path, "r");
	if (!f)
		return -1;
	char line[512];
	int n = 0;
	while (fgets(line, sizeof line, f))
		n += strstr(line, needle) != NULL;
	fclose(f);
	return n;
}

/* 400 padded `go` lines (16 KB, four times the queue robotsim once had), a line of 300
 * characters, then timed `link` and `stop`: every line arrives whole and in order, none
 * merged with the next, and the robot keeps up (its answers are shorter than the lines). */
TEST(test_robotsim_io_long_uart_script_arrives_whole)
{
	write_file(TMP "/far.world", "start 0 0 0\ngoal 3000 0\n", 24);
	static char script[20000];
	size_t n = 0;
	for (int i = 0; i < 400; i++)
		n += (size_t)sprintf(script + n, "go%*s\n", 38, "");
	memset(script + n, 'x', 300);
	n += 300;
	n += (size_t)sprintf(script + n, "\n@9 link\n@9.5 stop\n");
	write_file(TMP "/long.txt", script, n);
	robotsim_result_t r;
	CHECK(robotsim_run(TMP "/far.world",
	                   "--timeout 10 --uart " TMP "/long.txt --uart-log " TMP "/long.log",
	                   &r) == 0);
	CHECK_EQ(r.exit_code, 2);
	int go = count_lines(TMP "/long.log", " ok go\n");
	int too_long = count_lines(TMP "/long.log", " err line-too-long");
	int link = count_lines(TMP "/long.log", " ok link txdrop=0 rxlost=0 bad=1");
	int stop = count_lines(TMP "/long.log", " ok stop");
	int errs = count_lines(TMP "/long.log", " err ");
	printf("  %d ok go, %d line-too-long, link %d, stop %d, %d err in all\n", go, too_long, link,
	       stop, errs);
	CHECK_EQ(go, 401); /* robotsim's own go after the banner, and the script's 400 */
	CHECK_EQ(too_long, 1);
	CHECK_EQ(link, 1);
	CHECK_EQ(stop, 1);
	CHECK_EQ(errs, 1);
	/* Driving, then stopped by the link: no ev= line, and the stats line says so. */
	CHECK_MSG(strstr(r.stats, " last_event=none") != NULL, "stats: %s", r.stats);
}

/* Each refused before the run: exit 3, its message, and no run (no stats line). */
TEST(test_robotsim_io_refuses_before_the_run)
{
	write_file(TMP "/ok.world", "start 0 0 0\ngoal 300 0\n", 23);
	write_file(TMP "/tol_small.world", "start 0 0 0\ngoal 300 0 0.5\n", 27);
	write_file(TMP "/tol_big.world", "# far\nstart 0 0 0\ngoal 300 0 250\n", 33);
	write_file(TMP "/nul.txt", "status\nst\0op\n", 13);
	write_file(TMP "/order.txt", "@2 go\n@1 stop\n", 14);
	static const struct {
		const char *world, *options, *want;
	} cases[] = {
		{ TMP "/tol_small.world", "", "tol_small.world:2: goal tolerance 0.5 cm" },
		{ TMP "/tol_big.world", "", "tol_big.world:3: goal tolerance 250 cm" },
		{ TMP "/ok.world", "--uart " TMP "/nul.txt", "nul.txt:2: NUL byte" },
		{ TMP "/ok.world", "--uart " TMP "/order.txt", "order.txt:2: expected \"@SECONDS text\"" },
		{ TMP "/ok.world", "--uart " TMP "/adir", "--uart " TMP "/adir: is a directory" },
		{ TMP "/ok.world", "--uart " TMP "/missing.txt", "missing.txt: No such file" },
		{ TMP "/ok.world", "--svg " TMP "/no/such/dir/a.svg",
		  "--svg " TMP "/no/such/dir/a.svg: No such file" },
		{ TMP "/ok.world", "--vcd " TMP "/no/such/dir/a.vcd",
		  "--vcd " TMP "/no/such/dir/a.vcd: No such file" },
		{ TMP "/ok.world", "--csv " TMP "/adir", "--csv " TMP "/adir: is a directory" },
		{ TMP "/ok.world", "--uart-log " TMP "/adir", "--uart-log " TMP "/adir: is a directory" },
		{ TMP "/ok.world", "--svg " TMP "/ok.world", "would overwrite the WORLD file" },
		{ TMP "/ok.world", "--csv " TMP "/x.out --vcd " TMP "/x.out",
		  "--csv and --vcd both write" },
	};
	for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
		robotsim_result_t r;
		robotsim_run(cases[i].world, cases[i].options, &r);
		CHECK_MSG(r.exit_code == 3, "case %zu: exit %d", i, r.exit_code);
		CHECK_MSG(strstr(r.messages, cases[i].want) != NULL, "case %zu: want \"%s\", got \"%s\"", i,
		          cases[i].want, r.messages);
		CHECK_MSG(r.stats[0] == '\0' && r.summary[0] == '\0', "case %zu ran: %s", i, r.stats);
		printf("    %s", r.messages);
	}
	/* The firmware too (robotsim_run gives its own --firmware: run it by hand). */
	char cmd[512], out[512] = "";
	snprintf(cmd, sizeof cmd, "%s --firmware " TMP "/adir " TMP "/ok.world 2>&1", robotsim_path());
	FILE *p = popen(cmd, "r");
	CHECK(p != NULL);
	if (p) {
		size_t n = fread(out, 1, sizeof out - 1, p);
		out[n] = '\0';
		int status = pclose(p);
		CHECK_EQ((status >> 8) & 0xff, 3);
		CHECK_MSG(strstr(out, "--firmware " TMP "/adir: is a directory") != NULL, "%s", out);
		printf("    %s", out);
	}
}

/* A full disk after the run: said, with exit status 3; the summary line still comes. */
TEST(test_robotsim_io_write_errors_are_reported)
{
	static const char *const opts[] = { "--svg", "--csv", "--uart-log", "--vcd" };
	for (size_t i = 0; i < sizeof opts / sizeof opts[0]; i++) {
		char o[64];
		snprintf(o, sizeof o, "--timeout 0.5 %s /dev/full", opts[i]);
		robotsim_result_t r;
		robotsim_run(TMP "/ok.world", o, &r);
		char want[64];
		snprintf(want, sizeof want, "%s /dev/full: write error: No space left on device", opts[i]);
		CHECK_MSG(r.exit_code == 3, "%s: exit %d", opts[i], r.exit_code);
		CHECK_MSG(strstr(r.messages, want) != NULL, "%s: \"%s\"", opts[i], r.messages);
		CHECK(strncmp(r.summary, "result=timeout ", 15) == 0);
	}
	/* /dev/null twice is no clash. */
	robotsim_result_t r;
	robotsim_run(TMP "/ok.world", "--timeout 0.5 --svg /dev/null --csv /dev/null", &r);
	CHECK_EQ(r.exit_code, 2);
}

/* The time stamp of the first line of the log at or after `from` that contains needle
 * (its offset in *at), or -1. */
static double log_time(const char *log, const char *needle, const char **at, const char *from)
{
	const char *p = strstr(from ? from : log, needle);
	if (!p)
		return -1.0;
	while (p > log && p[-1] != '\n')
		p--;
	if (at)
		*at = p;
	return atof(p);
}

/* A script that waits for the robot: "@when ev=reached" after a goal, "@+1" for it to come
 * to rest, "@when \"ok status\"" for the answer; --uart-end ends the run there
 * (result=interrupted), and the log notes the true pose under each `ok status`. */
TEST(test_robotsim_io_script_waits_for_the_robot_and_ends_the_run)
{
	write_file(TMP "/empty.world", "start 0 0 0\ngoal 0 -5000\n", 25);
	static const char script[] =
			"stop\n@+1 status\n@when \"ok status\"\n@+0 pose 0 0 0\n@+0 goal 60 0 1\n"
			"@+0 go\n@when ev=reached\n@+1 status\n@when \"ok status\"\n";
	write_file(TMP "/waits.txt", script, sizeof script - 1);
	robotsim_result_t r;
	CHECK(robotsim_run(TMP "/empty.world",
	                   "--timeout 60 --uart-end --uart " TMP "/waits.txt --uart-log " TMP
	                   "/waits.log",
	                   &r) == 0);
	CHECK_EQ(r.exit_code, 130);
	CHECK(strcmp(r.result, "interrupted") == 0);
	const char *log = robotsim_slurp(TMP "/waits.log"), *at = NULL, *end = NULL;
	double t_reached = log_time(log, " ev=reached ", &at, NULL);
	double t_status = log_time(log, " ok status st=reached", &end, at);
	CHECK_MSG(t_reached > 0 && t_status > t_reached + 1.0 && t_status < t_reached + 1.1,
	          "ev=reached at %.3f s, the status after it at %.3f s", t_reached, t_status);
	CHECK_MSG(r.time_s >= t_status - 0.01 && r.time_s < t_status + 0.1,
	          "run ended at %.2f s, status at %.3f s", r.time_s, t_status);
	/* The note under the last answer: the truth beside the odometry (x=59..61 after a 60 cm
	 * goal with 1 cm tolerance: the robot heads for the goal's centre and stops inside the
	 * tolerance), a few cm apart at most on this robot. */
	double ox = 0, oy = 0, tx = 0, ty = 0;
	CHECK(end && sscanf(end, "%*f ok status st=reached x=%lf y=%lf", &ox, &oy) == 2);
	const char *note = end ? strstr(end, "# robotsim: true pose ") : NULL;
	CHECK(note && sscanf(note, "# robotsim: true pose x=%lf y=%lf", &tx, &ty) == 2);
	printf("  odometry (%.1f, %.1f), true (%.2f, %.2f); ended at %.2f s\n", ox, oy, tx, ty,
	       r.time_s);
	CHECK(ox >= 59.0 && ox <= 61.0 && fabs(tx - ox) < 3.0 && fabs(ty - oy) < 3.0);
	/* The stats line's odometry error is the same distance (the robot at rest since). */
	double odo_error = robotsim_stat(&r, "odo_error_cm");
	CHECK_MSG(fabs(odo_error - hypot(tx - ox, ty - oy)) < 0.3, "odo_error_cm=%.2f, the note's %.2f",
	          odo_error, hypot(tx - ox, ty - oy));
	/* The firmware's last event, as the stats line names it: this run's was ev=reached (a
	 * run without any event says none: test_robotsim_io_long_uart_script_arrives_whole). */
	CHECK_MSG(strstr(r.stats, " last_event=reached") != NULL, "stats: %s", r.stats);
	/* The first status, at rest at the start: the note says (0, 0). */
	CHECK(strstr(log, "# robotsim: true pose x=0.00 y=0.00 h=0.00\n") != NULL);
	/* --uart-end needs a script. */
	robotsim_run(TMP "/empty.world", "--uart-end", &r);
	CHECK_EQ(r.exit_code, 3);
	CHECK(strstr(r.messages, "--uart-end ends the run with the --uart script") != NULL);
}

/* --lifted: the robot on a box. `calibrate motors` turns both wheels both ways for 12 s;
 * the body does not move, and the figures are the free-running motors' (--robot-info). */
TEST(test_robotsim_io_lifted_wheels_turn_the_body_stays)
{
	static const char script[] = "stop\ncalibrate motors\n@when calibrat\n";
	write_file(TMP "/lifted.txt", script, sizeof script - 1);
	robotsim_result_t r;
	CHECK(robotsim_run(TMP "/empty.world",
	                   "--robot-info --lifted --timeout 30 --uart-end --uart " TMP
	                   "/lifted.txt --uart-log " TMP "/lifted.log",
	                   &r) == 0);
	CHECK_EQ(r.exit_code, 130);
	CHECK_NEAR(r.path_cm, 0.0, 0.0);
	double fwd[2], rev[2], db[2];
	const char *info = strstr(r.messages, "robot: ");
	CHECK(info && sscanf(strstr(info, "left_full_fwd"),
	                     "left_full_fwd_mm_s=%lf left_full_rev_mm_s=%lf "
	                     "left_deadband=%lf",
	                     &fwd[0], &rev[0], &db[0]) == 3);
	CHECK(info && sscanf(strstr(info, "right_full_fwd"),
	                     "right_full_fwd_mm_s=%lf right_full_rev_mm_s=%lf "
	                     "right_deadband=%lf",
	                     &fwd[1], &rev[1], &db[1]) == 3);
	const char *log = robotsim_slurp(TMP "/lifted.log"), *line = NULL;
	double got_db[2] = { 0 }, got_ff[2] = { 0 };
	CHECK(log_time(log, " calibrated ", &line, NULL) > 0);
	CHECK(line && sscanf(strstr(line, "calibrated"),
	                     "calibrated deadband_l=%lf deadband_r=%lf ff_l=%lf ff_r=%lf", &got_db[0],
	                     &got_db[1], &got_ff[0], &got_ff[1]) == 4);
	for (int i = 0; i < 2; i++) {
		double full_cm_s = 0.05 * (fwd[i] + rev[i]); /* both ways' mean, cm/s */
		printf("  %s: dead band %.2f %% (motor %.1f %%), full duty %.1f cm/s (motor %.1f)\n",
		       i ? "right" : "left", got_db[i], 100 * db[i], got_ff[i], full_cm_s);
		CHECK(fabs(got_db[i] / (100 * db[i]) - 1.0) < 0.05);
		CHECK(fabs(got_ff[i] / full_cm_s - 1.0) < 0.05);
	}
}

/* A firmware built for the other board (its ELF's AVR architecture, e_flags, differs: avr51
 * for the ATmega128, avr6 for the ATmega2560) is refused before it runs, exit 3, with both
 * boards named. The other board's ELF is the real one with only that byte changed. */
TEST(test_robotsim_io_other_boards_firmware_is_refused)
{
	const char *elf = robotsim_firmware();
	FILE *in = fopen(elf, "rb");
	CHECK_MSG(in != NULL, "cannot read %s", elf);
	if (!in)
		return;
	static unsigned char image[1 << 20];
	size_t n = fread(image, 1, sizeof image, in);
	fclose(in);
	CHECK(n > 52 && n < sizeof image);
	if (n <= 52 || n >= sizeof image)
		return;
	int own = image[36] & 0x7F;
	CHECK_MSG(own == 51 || own == 6, "%s: AVR architecture %d, expected 51 or 6", elf, own);
	image[36] = (unsigned char)((image[36] & 0x80) | (own == 51 ? 6 : 51));
	write_file(TMP "/other_board.elf", (const char *)image, n);
	robotsim_result_t r;
	robotsim_run_firmware(TMP "/other_board.elf", "worlds/open_field.world", "--timeout 1", &r);
	CHECK_EQ(r.exit_code, 3);
	CHECK_MSG(
			strstr(r.messages,
	               own == 51
	                       ? "is built for mega2560 (avr6), this simulator for atmega128 (avr51)"
	                       : "is built for atmega128 (avr51), this simulator for mega2560 (avr6)"),
			"%s", r.messages);
}
