/* Host tests of robotsim's command line and summary line (sim/world/world_cli.c, README: the simulator). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cmd.h"
#include "settings.h"
#include "testlib.h"
#include "world/world_cli.h"

static world_cli_t o;
static char err[256];

/* Parses a NULL-terminated list of arguments (argv[0] = "robotsim" is added). */
static int parse_v(const char *const *args)
{
	char *argv[32];
	int argc = 0;
	argv[argc++] = (char *)"robotsim";
	while (*args && argc < 31)
		argv[argc++] = (char *)*args++;
	argv[argc] = NULL;
	err[0] = '\0';
	return world_cli_parse(&o, argc, argv, err, sizeof err);
}

#define PARSE(...) parse_v((const char *const[]){ __VA_ARGS__, NULL })

TEST(test_world_cli_defaults)
{
	CHECK_EQ(PARSE("w.world"), 0);
	CHECK(strcmp(o.world, "w.world") == 0);
	CHECK(!o.svg && !o.csv && !o.vcd && !o.uart && !o.uart_log && !o.firmware);
	CHECK(o.seed == WORLD_CLI_SEED_DEFAULT);
	CHECK_NEAR(o.timeout_s, WORLD_CLI_TIMEOUT_DEFAULT_S, 0);
	CHECK_NEAR(o.noise_cm, 0, 0);
	CHECK_NEAR(o.dropout, 0, 0);
	CHECK_EQ(o.dead_mask, 0);
	CHECK_EQ(o.stuck_mask, 0);
	CHECK_EQ(o.help, 0);
}

TEST(test_world_cli_every_option)
{
	CHECK_EQ(PARSE("--svg", "a.svg", "--csv", "a.csv", "--vcd", "a.vcd", "--seed",
	               "18446744073709551615", "--timeout", "12.5", "--noise", "1.5", "--dropout",
	               "0.25", "--dead", "0,4", "--stuck", "2", "--uart", "cmds.txt", "--uart-log",
	               "log.txt", "--firmware", "fw.elf", "demo.world"),
	         0);
	CHECK_MSG(err[0] == '\0', "%s", err);
	CHECK(strcmp(o.svg, "a.svg") == 0);
	CHECK(strcmp(o.csv, "a.csv") == 0);
	CHECK(strcmp(o.vcd, "a.vcd") == 0);
	CHECK(o.seed == UINT64_MAX);
	CHECK_NEAR(o.timeout_s, 12.5, 0);
	CHECK_NEAR(o.noise_cm, 1.5, 0);
	CHECK_NEAR(o.dropout, 0.25, 0);
	CHECK_EQ(o.dead_mask, 0x11);
	CHECK_EQ(o.stuck_mask, 0x04);
	CHECK(strcmp(o.uart, "cmds.txt") == 0);
	CHECK(strcmp(o.uart_log, "log.txt") == 0);
	CHECK(strcmp(o.firmware, "fw.elf") == 0);
	CHECK(strcmp(o.world, "demo.world") == 0);

	/* The --opt=VALUE form, the world first, "--" before a world named like an option. */
	CHECK_EQ(PARSE("w.world", "--seed=0", "--timeout=1e2", "--dead=1,2,3", "--dropout=1",
	               "--noise=0", "--svg=-.svg"),
	         0);
	CHECK(o.seed == 0);
	CHECK_NEAR(o.timeout_s, 100, 0);
	CHECK_EQ(o.dead_mask, 0x0E);
	CHECK_NEAR(o.dropout, 1, 0);
	CHECK(strcmp(o.svg, "-.svg") == 0);
	CHECK_EQ(PARSE("--seed", "3", "--", "--odd.world"), 0);
	CHECK(strcmp(o.world, "--odd.world") == 0);
	CHECK_EQ(PARSE("-"), 0); /* "-" is a name, not an option */
	CHECK(strcmp(o.world, "-") == 0);
	/* A single-dash value is a value (e.g. a file called -x.svg). */
	CHECK_EQ(PARSE("--svg", "-x.svg", "w"), 0);
	CHECK(strcmp(o.svg, "-x.svg") == 0);
	/* --fail-at: when the dead/stuck sensors fail; 0 (from the start) by default. */
	CHECK_NEAR(o.fail_at_s, 0, 0);
	CHECK_EQ(PARSE("--dead", "2", "--fail-at", "4.5", "w"), 0);
	CHECK_NEAR(o.fail_at_s, 4.5, 0);
	CHECK_EQ(PARSE("--fail-at", "-1", "w"), WORLD_EXIT_USAGE);
	CHECK(strstr(err, "--fail-at") != NULL);
	CHECK_EQ(PARSE("--fail-at", "soon", "w"), WORLD_EXIT_USAGE);
	/* Calibration at the desk: the wheels lifted, a script that ends the run. */
	CHECK_EQ(PARSE("w"), 0);
	CHECK(!o.lifted && !o.uart_end);
	CHECK_EQ(PARSE("--lifted", "--uart-end", "--uart", "s.txt", "w"), 0);
	CHECK(o.lifted && o.uart_end);
	CHECK_EQ(PARSE("--lifted=1", "w"), WORLD_EXIT_USAGE);
	CHECK(strstr(err, "--lifted takes no value") != NULL);
}

TEST(test_world_cli_help)
{
	CHECK_EQ(PARSE("--help"), 0);
	CHECK_EQ(o.help, 1);
	CHECK_EQ(PARSE("-h"), 0);
	CHECK_EQ(o.help, 1);
	CHECK_EQ(PARSE("--svg", "x", "--help", "--bogus"), 0); /* help wins, no world needed */
	CHECK_EQ(o.help, 1);
	char *text = NULL;
	size_t len = 0;
	FILE *f = open_memstream(&text, &len);
	world_cli_usage(f, "build/sim/robotsim");
	fclose(f);
	static const char *mention[] = { "usage: build/sim/robotsim [options] WORLD",
		                             "--svg FILE",
		                             "--csv FILE",
		                             "--vcd FILE",
		                             "--seed N",
		                             "--timeout S",
		                             "--noise CM",
		                             "--dropout P",
		                             "--dead I[,J...]",
		                             "--stuck I[,J...]",
		                             "--uart FILE",
		                             "--uart-log FILE",
		                             "--firmware ELF",
		                             "--help",
		                             "0 reached, 1 collision, 2 timeout, 3 bad input",
		                             "@when PREFIX text",
		                             "--uart-end",
		                             "--lifted" };
	for (size_t i = 0; i < sizeof mention / sizeof mention[0]; i++)
		CHECK_MSG(text && strstr(text, mention[i]), "usage lacks \"%s\"", mention[i]);
	free(text);
}

/* Each bad command line: status 3 and this message. */
static const struct {
	const char *args[6];
	const char *want;
} bad[] = {
	{ { NULL }, "missing WORLD (the world file to run; see --help)" },
	{ { "a.world", "b.world" }, "only one WORLD expected, got 'a.world' and 'b.world'" },
	{ { "--bogus", "w" }, "unknown option '--bogus' (see --help)" },
	{ { "--svgx=1", "w" }, "unknown option '--svgx' (see --help)" },
	{ { "-x", "w" }, "unknown option '-x' (see --help)" },
	{ { "--help=1", "w" }, "--help takes no value" },
	{ { "w", "--svg" }, "--svg needs a value (FILE)" },
	{ { "--csv", "--svg", "x", "w" }, "--csv needs a value (FILE), got option '--svg'" },
	{ { "--svg=", "w" }, "--svg: empty value (want FILE)" },
	{ { "--firmware", "", "w" }, "--firmware: empty value (want ELF)" },
	{ { "--svg", "a", "--svg", "b", "w" }, "--svg given twice" },
	{ { "--seed", "-1", "w" }, "--seed: '-1' is not a whole number 0..18446744073709551615" },
	{ { "--seed", "1.5", "w" }, "--seed: '1.5' is not a whole number" },
	{ { "--seed", "18446744073709551616", "w" },
	  "--seed: '18446744073709551616' is not a whole number" },
	{ { "--seed", " 1", "w" }, "--seed: ' 1' is not a whole number" },
	{ { "--seed", "0x10", "w" }, "--seed: '0x10' is not a whole number" },
	{ { "--timeout", "0", "w" }, "--timeout: 0 must be > 0 and <= 3600" },
	{ { "--timeout", "-5", "w" }, "--timeout: -5 must be > 0 and <= 3600" },
	{ { "--timeout", "3600.5", "w" }, "--timeout: 3600.5 must be > 0 and <= 3600" },
	{ { "--timeout", "10s", "w" }, "--timeout: '10s' is not a number" },
	{ { "--timeout", "nan", "w" }, "--timeout: 'nan' is not a number" },
	{ { "--timeout", "inf", "w" }, "--timeout: 'inf' is not a number" },
	{ { "--noise", "-0.1", "w" }, "--noise: -0.1 is outside 0..100" },
	{ { "--noise", "101", "w" }, "--noise: 101 is outside 0..100" },
	{ { "--noise", "1,5", "w" }, "--noise: '1,5' is not a number" },
	{ { "--dropout", "1.01", "w" }, "--dropout: 1.01 is outside 0..1" },
	{ { "--dropout", "-0", "w" }, NULL }, /* -0 is 0: accepted */
	{ { "--dropout", "50%", "w" }, "--dropout: '50%' is not a number" },
	{ { "--dead", "5", "w" }, "--dead: sensor 5 is outside 0..4" },
	{ { "--dead", "12", "w" }, "--dead: sensor 12 is outside 0..4" },
	{ { "--dead", "-1", "w" }, "--dead: '-1' is not a sensor index (0..4)" },
	{ { "--dead", "1,,2", "w" }, "--dead: empty item in '1,,2'" },
	{ { "--dead", "1,", "w" }, "--dead: empty item in '1,'" },
	{ { "--stuck", ",1", "w" }, "--stuck: empty item in ',1'" },
	{ { "--stuck", "a", "w" }, "--stuck: 'a' is not a sensor index (0..4)" },
	{ { "--stuck", "1, 2", "w" }, "--stuck: ' 2' is not a sensor index (0..4)" },
	{ { "--stuck", "3,3", "w" }, "--stuck: sensor 3 listed twice" },
	{ { "--dead", "0,2", "--stuck", "4,2", "w" }, "sensor 2 is both --dead and --stuck" },
};

TEST(test_world_cli_refuses_each_bad_form)
{
	for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
		int rc = parse_v(bad[i].args);
		if (!bad[i].want) {
			CHECK_MSG(rc == 0, "case %zu refused: %s", i, err);
			continue;
		}
		CHECK_MSG(rc == WORLD_EXIT_USAGE, "case %zu: status %d (want 3), \"%s\"", i, rc, err);
		CHECK_MSG(strncmp(err, bad[i].want, strlen(bad[i].want)) == 0,
		          "case %zu: got \"%s\", want \"%s\"", i, err, bad[i].want);
	}
	/* A short error buffer truncates, never overflows; NULL is allowed. */
	char small[8];
	memset(small, 'x', sizeof small);
	char *argv[] = { (char *)"robotsim", NULL };
	CHECK_EQ(world_cli_parse(&o, 1, argv, small, sizeof small), WORLD_EXIT_USAGE);
	CHECK(memchr(small, '\0', sizeof small) != NULL);
	CHECK_EQ(world_cli_parse(&o, 1, argv, NULL, 0), WORLD_EXIT_USAGE);
}

TEST(test_world_cli_default_firmware)
{
	char buf[128];
	CHECK(strcmp(world_cli_default_firmware("build/sim/robotsim", buf, sizeof buf),
	             "build/sim/../avr/robot.elf") == 0);
	CHECK(strcmp(world_cli_default_firmware("/opt/x/robotsim", buf, sizeof buf),
	             "/opt/x/../avr/robot.elf") == 0);
	CHECK(strcmp(world_cli_default_firmware("robotsim", buf, sizeof buf), "build/avr/robot.elf") ==
	      0);
	CHECK(strcmp(world_cli_default_firmware(NULL, buf, sizeof buf), "build/avr/robot.elf") == 0);
}

static const char *fmt(world_result_t r, double t, double p, double s, double c)
{
	static char buf[256];
	world_summary_t sum = { r, t, p, s, c };
	int n = world_summary_format(buf, sizeof buf, &sum);
	CHECK(n > 0 && (size_t)n == strlen(buf));
	return buf;
}

TEST(test_world_cli_summary_line)
{
	CHECK(strcmp(fmt(WORLD_RESULT_REACHED, 12.344, 456.74, 401.2, 3.44),
	             "result=reached time_s=12.34 path_cm=456.7 shortest_cm=401.2 ratio=1.138 "
	             "min_clearance_cm=3.4") == 0);
	/* ratio only for a run that reached: the field stays, "none", so the line parses alike. */
	CHECK(strcmp(fmt(WORLD_RESULT_COLLISION, 3.1, 80, 300, -1.26),
	             "result=collision time_s=3.10 path_cm=80.0 shortest_cm=300.0 ratio=none "
	             "min_clearance_cm=-1.3") == 0);
	CHECK(strcmp(fmt(WORLD_RESULT_STOPPED, 9.5, 80, 300, 4),
	             "result=stopped time_s=9.50 path_cm=80.0 shortest_cm=300.0 ratio=none "
	             "min_clearance_cm=4.0") == 0);
	/* Within the goal tolerance the run ends before the goal's centre: below 1 is possible. */
	CHECK(strcmp(fmt(WORLD_RESULT_REACHED, 9, 295, 300, 4),
	             "result=reached time_s=9.00 path_cm=295.0 shortest_cm=300.0 ratio=0.983 "
	             "min_clearance_cm=4.0") == 0);
	CHECK(strcmp(fmt(WORLD_RESULT_TIMEOUT, 120, 1234.5, INFINITY, 0.04),
	             "result=timeout time_s=120.00 path_cm=1234.5 shortest_cm=none ratio=none "
	             "min_clearance_cm=0.0") == 0);
	/* No "-0.0"; no obstacle: inf; start at the goal: ratio none. */
	CHECK(strcmp(fmt(WORLD_RESULT_REACHED, 0, 0, 0, INFINITY),
	             "result=reached time_s=0.00 path_cm=0.0 shortest_cm=0.0 ratio=none "
	             "min_clearance_cm=inf") == 0);
	/* A collision stays negative, with the decimals it needs (up to 4). */
	CHECK(strcmp(fmt(WORLD_RESULT_COLLISION, 1, 10, NAN, -0.04),
	             "result=collision time_s=1.00 path_cm=10.0 shortest_cm=none ratio=none "
	             "min_clearance_cm=-0.04") == 0);
	CHECK(strstr(fmt(WORLD_RESULT_COLLISION, 1, 10, 20, -0.0062), " min_clearance_cm=-0.01"));
	CHECK(strstr(fmt(WORLD_RESULT_COLLISION, 1, 10, 20, -0.0042), " min_clearance_cm=-0.004"));
	CHECK(strstr(fmt(WORLD_RESULT_COLLISION, 1, 10, 20, -0.00004), " min_clearance_cm=-0.0001"));
	CHECK(strstr(fmt(WORLD_RESULT_COLLISION, 1, 10, 20, -0.05), " min_clearance_cm=-0.1"));
	CHECK(strstr(fmt(WORLD_RESULT_REACHED, 1, 10, 20, 0.0), " min_clearance_cm=0.0"));
	/* Truncation like snprintf. */
	char tiny[10];
	world_summary_t s = { WORLD_RESULT_REACHED, 1, 2, 3, 4 };
	int n = world_summary_format(tiny, sizeof tiny, &s);
	CHECK(n > (int)sizeof tiny);
	CHECK(strcmp(tiny, "result=re") == 0);

	CHECK_EQ(world_result_exit(WORLD_RESULT_REACHED), 0);
	CHECK_EQ(world_result_exit(WORLD_RESULT_COLLISION), 1);
	CHECK_EQ(world_result_exit(WORLD_RESULT_TIMEOUT), 2);
	CHECK_EQ(WORLD_EXIT_USAGE, 3);
	CHECK_EQ(world_result_exit(WORLD_RESULT_UNREACHABLE), 4);
	CHECK_EQ(world_result_exit(WORLD_RESULT_STOPPED), 5);
	CHECK_EQ(world_result_exit(WORLD_RESULT_INTERRUPTED), 130);
	CHECK(strcmp(world_result_name(WORLD_RESULT_TIMEOUT), "timeout") == 0);
	CHECK(strcmp(world_result_name(WORLD_RESULT_UNREACHABLE), "unreachable") == 0);
	CHECK(strcmp(world_result_name(WORLD_RESULT_STOPPED), "stopped") == 0);
	CHECK(strcmp(world_result_name(WORLD_RESULT_INTERRUPTED), "interrupted") == 0);
	CHECK_EQ(world_result_exit(WORLD_RESULT_HIT_WHILE_STOPPED), 1);
	CHECK(strcmp(world_result_name(WORLD_RESULT_HIT_WHILE_STOPPED), "hit_while_stopped") == 0);
}

TEST(test_world_cli_desk_options)
{
	CHECK_EQ(PARSE("w.world"), 0);
	CHECK(!o.pty && o.gdb_port == 0 && !o.html && !o.timeout_given);
	CHECK_EQ(PARSE("--pty", "--gdb", "1234", "--html", "r.html", "w.world"), 0);
	CHECK(o.pty && o.gdb_port == 1234 && strcmp(o.html, "r.html") == 0);
	CHECK_EQ(PARSE("--gdb=65535", "--timeout", "5", "w"), 0);
	CHECK(o.gdb_port == 65535 && o.timeout_given);
	/* --pty takes no value; --gdb wants a port. */
	CHECK_EQ(PARSE("--pty=1", "w"), WORLD_EXIT_USAGE);
	CHECK_MSG(strstr(err, "--pty takes no value"), "%s", err);
	CHECK_EQ(PARSE("--pty", "--pty", "w"), WORLD_EXIT_USAGE);
	CHECK_MSG(strstr(err, "given twice"), "%s", err);
	static const char *const bad_ports[] = { "0", "65536", "-1", "12x", "1.5", "" };
	for (size_t i = 0; i < sizeof bad_ports / sizeof bad_ports[0]; i++) {
		CHECK_EQ(PARSE("--gdb", bad_ports[i], "w"), WORLD_EXIT_USAGE);
		CHECK_MSG(strstr(err, "--gdb"), "%s", err);
	}
	CHECK_EQ(PARSE("--gdb", "w"), WORLD_EXIT_USAGE);  /* w taken as the port, no world */
	CHECK_EQ(PARSE("--html", "w"), WORLD_EXIT_USAGE); /* no world left */
}

TEST(test_world_cli_infrared_options)
{
	CHECK_EQ(PARSE("w.world"), 0);
	CHECK_EQ(o.ir, -1); /* by the firmware */
	CHECK_EQ(o.ir_dead_mask | o.ir_stuck_mask, 0);
	CHECK_EQ(PARSE("--ir", "off", "w.world"), 0);
	CHECK_EQ(o.ir, 0);
	CHECK_EQ(PARSE("--ir=on", "--ir-dead", "0", "--ir-stuck", "1", "w.world"), 0);
	CHECK_MSG(err[0] == '\0', "%s", err);
	CHECK_EQ(o.ir, 1);
	CHECK_EQ(o.ir_dead_mask, 1);
	CHECK_EQ(o.ir_stuck_mask, 2);
	static const struct {
		const char *a[5];
		const char *msg;
	} ir_bad[] = {
		{ { "--ir", "yes", "w.world" }, "--ir: 'yes' is neither on nor off" },
		{ { "--ir", "on", "--ir", "off", "w.world" }, "--ir given twice" },
		{ { "--ir-dead", "3", "w.world" }, "--ir-dead: sensor 3 is outside 0..2" },
		{ { "--ir-dead", "0", "--ir-stuck", "0", "w.world" },
		  "ranger 0 is both --ir-dead and --ir-stuck" },
		{ { "--ir", "off", "--ir-stuck", "1", "w.world" },
		  "--ir-dead and --ir-stuck need the rangers (--ir off given)" },
	};
	for (size_t i = 0; i < sizeof ir_bad / sizeof ir_bad[0]; i++) {
		const char *const *a = ir_bad[i].a;
		const char *argv[6] = { a[0], a[1], a[2], a[3], a[4], NULL };
		CHECK_EQ(parse_v(argv), WORLD_EXIT_USAGE);
		if (IR_COUNT == 3 || i != 2)
			CHECK_MSG(strcmp(err, ir_bad[i].msg) == 0, "got '%s', want '%s'", err, ir_bad[i].msg);
	}
}

/* ---- robotsim's input checks: the --uart script, the world against the link ---------- */

#define TMPDIR "build/test-world-cli"

static const char *tmp_file(const char *name, const char *text, size_t len)
{
	static char path[128];
	if (system("mkdir -p " TMPDIR) != 0)
		return NULL;
	snprintf(path, sizeof path, TMPDIR "/%s", name);
	FILE *f = fopen(path, "wb");
	if (!f)
		return NULL;
	fwrite(text, 1, len, f);
	fclose(f);
	return path;
}

static int load_script(world_uart_script_t *sc, const char *text, size_t len)
{
	const char *path = tmp_file("script.txt", text, len);
	CHECK(path != NULL);
	err[0] = '\0';
	return path ? world_uart_load(sc, path, err, sizeof err) : -1;
}

TEST(test_world_cli_uart_script_lines_and_times)
{
	world_uart_script_t sc;
	static const char text[] =
			"pose 1 2 3\r\ngoal 5 5\n\nst\rop \x01\xff\n@0.5 go\n@2 \n@2 stop\n@3.25";
	CHECK_EQ(load_script(&sc, text, sizeof text - 1), 0);
	CHECK_EQ(sc.n, 8);
	if (sc.n == 8) {
		CHECK(strcmp(sc.lines[0].text, "pose 1 2 3") == 0 && sc.lines[0].at_s < 0);
		CHECK(strcmp(sc.lines[1].text, "goal 5 5") == 0);
		CHECK(sc.lines[2].len == 0);
		CHECK(strcmp(sc.lines[3].text, "st\rop \x01\xff") == 0); /* kept as written */
		CHECK(strcmp(sc.lines[4].text, "go") == 0 && sc.lines[4].at_s == 0.5);
		CHECK(sc.lines[5].len == 0 && sc.lines[5].at_s == 2.0);
		CHECK(strcmp(sc.lines[6].text, "stop") == 0 && sc.lines[6].at_s == 2.0);
		CHECK(strcmp(sc.lines[7].text, "") == 0 && sc.lines[7].at_s == 3.25); /* no line end */
	}
	world_uart_free(&sc);
	CHECK(sc.n == 0 && sc.lines == NULL);
	/* Empty file: nothing to send. */
	CHECK_EQ(load_script(&sc, "", 0), 0);
	CHECK_EQ(sc.n, 0);
	world_uart_free(&sc);
}

/* "@+S" waits after the line before, "@when PREFIX" for a line from the robot; without
 * text both are pure waits. */
TEST(test_world_cli_uart_script_waits)
{
	world_uart_script_t sc;
	static const char text[] =
			"stop\n@1 status\n@+0.5 pose 0 0 0\n@when ev=reached goal 100 0 1\n"
			"@+0 go\n@when ev=reached\n@when \"ok status\"\n@when \"ok get\" get track\n"
			"@+2\n@4 go\n";
	CHECK_EQ(load_script(&sc, text, sizeof text - 1), 0);
	CHECK_MSG(err[0] == '\0', "%s", err);
	CHECK_EQ(sc.n, 10);
	if (sc.n == 10) {
		const world_uart_line_t *l = sc.lines;
		CHECK(l[0].when == WORLD_UART_AT && l[0].at_s < 0 && !l[0].wait_only);
		CHECK(l[1].when == WORLD_UART_AT && l[1].at_s == 1.0 && strcmp(l[1].text, "status") == 0);
		CHECK(l[2].when == WORLD_UART_AFTER && l[2].at_s == 0.5 &&
		      strcmp(l[2].text, "pose 0 0 0") == 0);
		CHECK(l[3].when == WORLD_UART_WHEN && strcmp(l[3].awaits, "ev=reached") == 0 &&
		      strcmp(l[3].text, "goal 100 0 1") == 0 && !l[3].wait_only);
		CHECK(l[4].when == WORLD_UART_AFTER && l[4].at_s == 0.0 && strcmp(l[4].text, "go") == 0);
		CHECK(l[5].when == WORLD_UART_WHEN && strcmp(l[5].awaits, "ev=reached") == 0 &&
		      l[5].wait_only);
		CHECK(l[6].when == WORLD_UART_WHEN && strcmp(l[6].awaits, "ok status") == 0 &&
		      l[6].wait_only);
		CHECK(strcmp(l[7].awaits, "ok get") == 0 && strcmp(l[7].text, "get track") == 0);
		CHECK(l[8].when == WORLD_UART_AFTER && l[8].at_s == 2.0 && l[8].wait_only);
		CHECK(l[9].when == WORLD_UART_AT && l[9].at_s == 4.0 && !l[9].wait_only);
	}
	world_uart_free(&sc);
	static const struct {
		const char *text, *want;
	} refused[] = {
		{ "@when\n", ":1: expected \"@when PREFIX text\"" },
		{ "@when  go\n", ":1: expected \"@when PREFIX text\"" },
		{ "@when \"ok status go\n", ":1: expected \"@when PREFIX text\"" },
		{ "@when \"\" go\n", ":1: expected \"@when PREFIX text\"" },
		{ "@when \"ok\"x go\n", ":1: expected \"@when PREFIX text\"" },
		{ "@+ go\n", ":1: expected \"@+SECONDS text\"" },
		{ "@+-1 go\n", ":1: expected \"@+SECONDS text\"" },
		{ "@++1 go\n", ":1: expected \"@+SECONDS text\"" },
		{ "@+1 go\nstop\n", ":2: untimed line after a timed one" },
		{ "@when ev=reached go\nstop\n", ":2: untimed line after a timed one" },
		{ "@5 go\n@+1 x\n@4 y\n", ":3: expected \"@SECONDS text\" with times in order" },
	};
	for (size_t i = 0; i < sizeof refused / sizeof refused[0]; i++) {
		CHECK_EQ(load_script(&sc, refused[i].text, strlen(refused[i].text)), WORLD_EXIT_USAGE);
		CHECK_MSG(strstr(err, refused[i].want) != NULL, "case %zu: \"%s\"", i, err);
		CHECK(sc.n == 0 && sc.lines == NULL);
	}
}

/* Any number of lines, any length: nothing cut, nothing merged. */
TEST(test_world_cli_uart_script_of_any_size)
{
	size_t lines = 50000, size = 0;
	char *text = malloc(lines * 16 + 1200);
	CHECK(text != NULL);
	if (!text)
		return;
	for (size_t i = 0; i < lines; i++)
		size += (size_t)sprintf(text + size, "status %zu\n", i);
	memset(text + size, 'x', 1000);
	size += 1000;
	size += (size_t)sprintf(text + size, "\n@5 stop\n");
	world_uart_script_t sc;
	CHECK_EQ(load_script(&sc, text, size), 0);
	CHECK_EQ(sc.n, lines + 2);
	if (sc.n == lines + 2) {
		CHECK(strcmp(sc.lines[lines - 1].text, "status 49999") == 0);
		CHECK_EQ(sc.lines[lines].len, 1000);
		CHECK(strcmp(sc.lines[lines + 1].text, "stop") == 0 && sc.lines[lines + 1].at_s == 5.0);
	}
	world_uart_free(&sc);
	free(text);
}

TEST(test_world_cli_uart_script_refusals)
{
	static const struct {
		const char *text;
		size_t len;
		const char *want; /* after "PATH" */
	} refused[] = {
		{ "go\nst\0op\n", 9, ":2: NUL byte" },
		{ "@1 go\nstop\n", 11, ":2: untimed line after a timed one" },
		{ "@2 go\n@1 stop\n", 14, ":2: expected \"@SECONDS text\"" },
		{ "@-1 go\n", 7, ":1: expected" },
		{ "@1x go\n", 7, ":1: expected" },
		{ "@ go\n", 5, ":1: expected" },
		{ "@inf go\n", 8, ":1: expected" },
	};
	world_uart_script_t sc;
	for (size_t i = 0; i < sizeof refused / sizeof refused[0]; i++) {
		CHECK_EQ(load_script(&sc, refused[i].text, refused[i].len), WORLD_EXIT_USAGE);
		CHECK_MSG(strstr(err, refused[i].want) != NULL, "case %zu: \"%s\"", i, err);
		CHECK(sc.n == 0 && sc.lines == NULL);
	}
	if (system("mkdir -p " TMPDIR "/adir") == 0) {
		CHECK_EQ(world_uart_load(&sc, TMPDIR "/adir", err, sizeof err), WORLD_EXIT_USAGE);
		CHECK_MSG(strstr(err, "adir: is a directory") != NULL, "%s", err);
	}
	CHECK_EQ(world_uart_load(&sc, TMPDIR "/missing.txt", err, sizeof err), WORLD_EXIT_USAGE);
	CHECK_MSG(strstr(err, "missing.txt: No such file") != NULL, "%s", err);
}

/* The world's goal, as robotsim sends it, must be one the robot's parser takes; the range
 * robotsim checks is the parser's own. */
/* `status`, `link` and `pose` are not sent here: a robot at rest at the origin. */
static void report_rest(cmd_status_t *s)
{
	memset(s, 0, sizeof *s);
}

static void ignore_pose(int32_t x_mm, int32_t y_mm, int16_t h_cdeg)
{
	(void)x_mm;
	(void)y_mm;
	(void)h_cdeg;
}

static const cmd_hooks_t rest_hooks = { report_rest, ignore_pose };

TEST(test_world_cli_world_checked_against_the_link)
{
	static world_t w;
	world_init(&w, "w.world");
	world_set_start(&w, 0, 0, 0);
	world_set_goal(&w, 300, 0, 10);
	w.goal_line = 2;
	CHECK_EQ(world_cli_check_link(&w, err, sizeof err), 0);
	w.goal_tol = 0.5;
	CHECK_EQ(world_cli_check_link(&w, err, sizeof err), WORLD_EXIT_USAGE);
	CHECK_MSG(strncmp(err, "w.world:2: goal tolerance 0.5 cm", 32) == 0, "%s", err);
	w.goal_tol = 250;
	CHECK_EQ(world_cli_check_link(&w, err, sizeof err), WORLD_EXIT_USAGE);
	w.goal_tol = LINK_GOAL_TOL_MIN_CM;
	CHECK_EQ(world_cli_check_link(&w, err, sizeof err), 0);
	w.goal_tol = LINK_GOAL_TOL_MAX_CM;
	CHECK_EQ(world_cli_check_link(&w, err, sizeof err), 0);

	static cmd_t c;
	static nav_t nav;
	nav_init(&nav);
	settings_init(&settings, &nav);
	cmd_init(&c, &rest_hooks);
	char reply[CMD_REPLY_MAX], line[64];
	const double tols[] = { LINK_GOAL_TOL_MIN_CM, LINK_GOAL_TOL_MAX_CM, LINK_GOAL_TOL_MIN_CM - 0.1,
		                    LINK_GOAL_TOL_MAX_CM + 0.1 };
	for (int i = 0; i < 4; i++) {
		snprintf(line, sizeof line, "goal %d 0 %.1f", LINK_COORD_MAX_CM, tols[i]);
		cmd_execute(&c, line, reply, sizeof reply);
		CHECK_MSG(strncmp(reply, i < 2 ? "ok goal" : "err out-of-range", 7) == 0, "%s -> %s", line,
		          reply);
	}
	snprintf(line, sizeof line, "goal %.1f 0", LINK_COORD_MAX_CM + 0.1);
	cmd_execute(&c, line, reply, sizeof reply);
	CHECK_MSG(strcmp(reply, "err out-of-range") == 0, "%s -> %s", line, reply);
}

TEST(test_world_cli_physics_options)
{
	CHECK_EQ(PARSE("w.world"), 0);
	CHECK_EQ(o.profile, WORLD_PROFILE_REAL);
	CHECK(o.robot_seed == WORLD_CLI_ROBOT_SEED_DEFAULT);
	CHECK_NEAR(o.temp_c, 20.0, 0);
	CHECK_EQ(o.robot_info, 0);
	CHECK_EQ(PARSE("--profile", "ideal", "--robot-seed", "18446744073709551615", "--temp=-12.5",
	               "--robot-info", "w.world"),
	         0);
	CHECK_EQ(o.profile, WORLD_PROFILE_IDEAL);
	CHECK(o.robot_seed == UINT64_MAX);
	CHECK_NEAR(o.temp_c, -12.5, 0);
	CHECK_EQ(o.robot_info, 1);
	CHECK_EQ(PARSE("--profile=harsh", "w.world"), 0);
	CHECK_EQ(o.profile, WORLD_PROFILE_HARSH);
	CHECK(strcmp(world_profile_name(WORLD_PROFILE_REAL), "real") == 0);
	static const struct {
		const char *a, *b, *want;
	} refused[] = {
		{ "--profile", "Real", "--profile: 'Real' is not ideal, real or harsh" },
		{ "--profile", "--temp", "--profile needs a value" },
		{ "--temp", "86", "--temp: 86 is outside -40..85" },
		{ "--temp", "nan", "--temp: 'nan' is not a number" },
		{ "--robot-seed", "-1", "--robot-seed: '-1' is not a whole number" },
		{ "--robot-info=1", "w.world", "--robot-info takes no value" },
		{ "--robot-info", "--robot-info", "--robot-info given twice" },
	};
	for (size_t i = 0; i < sizeof refused / sizeof refused[0]; i++) {
		CHECK_EQ(PARSE(refused[i].a, refused[i].b, "w.world"), WORLD_EXIT_USAGE);
		CHECK_MSG(strncmp(err, refused[i].want, strlen(refused[i].want)) == 0,
		          "got \"%s\", want \"%s\"", err, refused[i].want);
	}
}
