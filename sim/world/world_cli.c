/*
 * world_cli.c: robotsim's command line and summary line (world_cli.h).
 */
#include "world/world_cli.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "compiler.h"
#include "link_config.h"
#include "world/world.h"

enum opt_kind {
	O_FILE,
	O_SEED,
	O_TIMEOUT,
	O_NOISE,
	O_DROPOUT,
	O_DEAD,
	O_STUCK,
	O_FAIL_AT,
	O_PTY,
	O_GDB,
	O_IR,
	O_IR_DEAD,
	O_IR_STUCK,
	O_PROFILE,
	O_ROBOT_SEED,
	O_TEMP,
	O_FLAG_ROBOT_INFO,
	O_FLAG_CPU_TASKS,
	O_FLAG_LIFTED,
	O_FLAG_UART_END
};

typedef struct {
	const char *name; /* without the leading "--" */
	enum opt_kind kind;
	const char *meta; /* what the value is, for messages */
	size_t off;       /* O_FILE: offset of the const char * in world_cli_t */
} opt_t;

/* Braced initialiser: clang-format would lay its braces out as a block. */
/* clang-format off */
#define FILE_OPT(n, m, field) { n, O_FILE, m, offsetof(world_cli_t, field) }
/* clang-format on */

static const opt_t opts[] = {
	FILE_OPT("svg", "FILE", svg),
	FILE_OPT("csv", "FILE", csv),
	FILE_OPT("vcd", "FILE", vcd),
	FILE_OPT("uart", "FILE", uart),
	FILE_OPT("uart-log", "FILE", uart_log),
	FILE_OPT("firmware", "ELF", firmware),
	FILE_OPT("eeprom", "FILE", eeprom),
	{ "seed", O_SEED, "N", 0 },
	{ "timeout", O_TIMEOUT, "S", 0 },
	{ "noise", O_NOISE, "CM", 0 },
	{ "dropout", O_DROPOUT, "P", 0 },
	{ "dead", O_DEAD, "I[,J...]", 0 },
	{ "stuck", O_STUCK, "I[,J...]", 0 },
	{ "fail-at", O_FAIL_AT, "S", 0 },
	/* The desk options; --pty is a flag (meta NULL: takes no value). */
	{ "pty", O_PTY, NULL, 0 },
	{ "gdb", O_GDB, "PORT", 0 },
	FILE_OPT("html", "FILE", html),
	/* The infrared rangers. */
	{ "ir", O_IR, "on|off", 0 },
	{ "ir-dead", O_IR_DEAD, "K[,L...]", 0 },
	{ "ir-stuck", O_IR_STUCK, "K[,L...]", 0 },
	/* Physics (docs/simulator.md). */
	{ "profile", O_PROFILE, "ideal|real|harsh", 0 },
	{ "robot-seed", O_ROBOT_SEED, "N", 0 },
	{ "temp", O_TEMP, "C", 0 },
	{ "robot-info", O_FLAG_ROBOT_INFO, NULL, 0 },
	/* The firmware's CPU time per task (sim/cpu_tasks.h). */
	{ "cpu-tasks", O_FLAG_CPU_TASKS, NULL, 0 },
	/* Calibration at the desk (flags). */
	{ "lifted", O_FLAG_LIFTED, NULL, 0 },
	{ "uart-end", O_FLAG_UART_END, NULL, 0 },
};
#define N_OPTS ((int)(sizeof opts / sizeof opts[0]))

static int usage_error(char *err, size_t errlen, const char *fmt, ...) PRINTF_LIKE(3, 4);

static int usage_error(char *err, size_t errlen, const char *fmt, ...)
{
	if (err && errlen) {
		va_list ap;
		va_start(ap, fmt);
		vsnprintf(err, errlen, fmt, ap);
		va_end(ap);
	}
	return WORLD_EXIT_USAGE;
}

static int parse_seed(const char *v, uint64_t *out)
{
	if (!*v)
		return -1;
	for (const char *p = v; *p; p++)
		if (*p < '0' || *p > '9')
			return -1;
	errno = 0;
	unsigned long long x = strtoull(v, NULL, 10);
	if (errno == ERANGE)
		return -1;
	*out = (uint64_t)x;
	return 0;
}

/* A comma-separated list of distinct sensor indices (0..count-1, count <= 10) into *mask. */
static int parse_sensors(const char *name, const char *v, int count, unsigned *mask, char *err,
                         size_t errlen)
{
	unsigned m = 0;
	const char *p = v;
	for (;;) {
		size_t len = strcspn(p, ",");
		if (len == 0)
			return usage_error(err, errlen,
			                   "--%s: empty item in '%s' (want I[,J...], sensors 0..%d)", name, v,
			                   count - 1);
		size_t digits = strspn(p, "0123456789");
		if (digits != len)
			return usage_error(err, errlen, "--%s: '%.*s' is not a sensor index (0..%d)", name,
			                   (int)len, p, count - 1);
		if (len > 1 || *p - '0' >= count)
			return usage_error(err, errlen, "--%s: sensor %.*s is outside 0..%d", name, (int)len, p,
			                   count - 1);
		unsigned bit = 1u << (*p - '0');
		if (m & bit)
			return usage_error(err, errlen, "--%s: sensor %c listed twice", name, *p);
		m |= bit;
		p += len;
		if (!*p)
			break;
		p++; /* the comma; an item must follow */
	}
	*mask = m;
	return 0;
}

/* A number for option name within [lo, hi] (lo excluded when lo_open). */
static int parse_range(const char *name, const char *v, double lo, int lo_open, double hi,
                       double *out, char *err, size_t errlen)
{
	double x;
	if (world_parse_number(v, &x) != WORLD_NUM_OK)
		return usage_error(err, errlen, "--%s: '%s' is not a number", name, v);
	if (lo_open && (x <= lo || x > hi))
		return usage_error(err, errlen, "--%s: %s must be > %g and <= %g", name, v, lo, hi);
	if (x < lo || x > hi)
		return usage_error(err, errlen, "--%s: %s is outside %g..%g", name, v, lo, hi);
	*out = x;
	return 0;
}

static int apply(world_cli_t *o, const opt_t *op, const char *v, char *err, size_t errlen)
{
	switch (op->kind) {
	case O_FILE:
		*(const char **)((char *)o + op->off) = v;
		return 0;
	case O_SEED:
		if (parse_seed(v, &o->seed) < 0)
			return usage_error(err, errlen, "--seed: '%s' is not a whole number 0..%llu", v,
			                   (unsigned long long)UINT64_MAX);
		return 0;
	case O_TIMEOUT:
		return parse_range(op->name, v, 0.0, 1, WORLD_CLI_TIMEOUT_MAX_S, &o->timeout_s, err,
		                   errlen);
	case O_NOISE:
		return parse_range(op->name, v, 0.0, 0, WORLD_CLI_NOISE_MAX_CM, &o->noise_cm, err, errlen);
	case O_DROPOUT:
		return parse_range(op->name, v, 0.0, 0, 1.0, &o->dropout, err, errlen);
	case O_DEAD:
		return parse_sensors(op->name, v, WORLD_CLI_SENSORS, &o->dead_mask, err, errlen);
	case O_STUCK:
		return parse_sensors(op->name, v, WORLD_CLI_SENSORS, &o->stuck_mask, err, errlen);
	case O_IR:
		if (strcmp(v, "on") != 0 && strcmp(v, "off") != 0)
			return usage_error(err, errlen, "--ir: '%s' is neither on nor off", v);
		o->ir = strcmp(v, "on") == 0;
		return 0;
	case O_IR_DEAD:
		return parse_sensors(op->name, v, IR_COUNT, &o->ir_dead_mask, err, errlen);
	case O_IR_STUCK:
		return parse_sensors(op->name, v, IR_COUNT, &o->ir_stuck_mask, err, errlen);
	case O_FAIL_AT:
		return parse_range(op->name, v, 0.0, 0, WORLD_CLI_TIMEOUT_MAX_S, &o->fail_at_s, err,
		                   errlen);
	case O_PTY:
		o->pty = 1;
		return 0;
	case O_GDB: {
		uint64_t port;
		if (parse_seed(v, &port) < 0 || port < 1 || port > 65535)
			return usage_error(err, errlen, "--gdb: '%s' is not a TCP port (1..65535)", v);
		o->gdb_port = (unsigned)port;
		return 0;
	}
	case O_PROFILE:
		for (int p = WORLD_PROFILE_IDEAL; p <= WORLD_PROFILE_HARSH; p++)
			if (strcmp(v, world_profile_name((world_profile_t)p)) == 0) {
				o->profile = (world_profile_t)p;
				return 0;
			}
		return usage_error(err, errlen, "--profile: '%s' is not ideal, real or harsh", v);
	case O_ROBOT_SEED:
		if (parse_seed(v, &o->robot_seed) < 0)
			return usage_error(err, errlen, "--robot-seed: '%s' is not a whole number 0..%llu", v,
			                   (unsigned long long)UINT64_MAX);
		return 0;
	case O_TEMP:
		return parse_range(op->name, v, WORLD_CLI_TEMP_MIN_C, 0, WORLD_CLI_TEMP_MAX_C, &o->temp_c,
		                   err, errlen);
	case O_FLAG_ROBOT_INFO:
		o->robot_info = 1;
		return 0;
	case O_FLAG_CPU_TASKS:
		o->cpu_tasks = 1;
		return 0;
	case O_FLAG_LIFTED:
		o->lifted = 1;
		return 0;
	case O_FLAG_UART_END:
		o->uart_end = 1;
		return 0;
	}
	return WORLD_EXIT_USAGE;
}

/* The defaults of every option. */
static void set_defaults(world_cli_t *o)
{
	memset(o, 0, sizeof *o);
	o->seed = WORLD_CLI_SEED_DEFAULT;
	o->timeout_s = WORLD_CLI_TIMEOUT_DEFAULT_S;
	o->ir = -1;
	o->profile = WORLD_PROFILE_REAL;
	o->robot_seed = WORLD_CLI_ROBOT_SEED_DEFAULT;
	o->temp_c = WORLD_CLI_TEMP_DEFAULT_C;
}

/* The index in opts of the option named name[0..nlen-1], or N_OPTS. */
static int find_option(const char *name, size_t nlen)
{
	int k;
	for (k = 0; k < N_OPTS; k++)
		if (strlen(opts[k].name) == nlen && strncmp(opts[k].name, name, nlen) == 0)
			break;
	return k;
}

/* One "--name", "--name=value" or "--name value" at argv[*i] (*i moves past a separate
 * value); given counts each option's uses. 0 or WORLD_EXIT_USAGE with the reason in err. */
static int read_option(world_cli_t *o, int argc, char *const argv[], int *i, int given[N_OPTS],
                       char *err, size_t errlen)
{
	const char *name = argv[*i] + 2, *equals = strchr(name, '=');
	size_t name_len = equals ? (size_t)(equals - name) : strlen(name);
	int k = find_option(name, name_len);
	if (k == N_OPTS) {
		if (name_len == 4 && strncmp(name, "help", 4) == 0)
			return usage_error(err, errlen, "--help takes no value");
		return usage_error(err, errlen, "unknown option '--%.*s' (see --help)", (int)name_len,
		                   name);
	}
	const opt_t *opt = &opts[k];
	if (!opt->meta) { /* a flag */
		if (equals)
			return usage_error(err, errlen, "--%s takes no value", opt->name);
		if (given[k]++)
			return usage_error(err, errlen, "--%s given twice", opt->name);
		apply(o, opt, NULL, err, errlen);
		return 0;
	}
	const char *value;
	if (equals) {
		value = equals + 1;
	} else {
		if (*i + 1 >= argc || !argv[*i + 1])
			return usage_error(err, errlen, "--%s needs a value (%s)", opt->name, opt->meta);
		value = argv[++*i];
		if (value[0] == '-' && value[1] == '-')
			return usage_error(err, errlen, "--%s needs a value (%s), got option '%s'", opt->name,
			                   opt->meta, value);
	}
	if (!*value)
		return usage_error(err, errlen, "--%s: empty value (want %s)", opt->name, opt->meta);
	if (given[k]++)
		return usage_error(err, errlen, "--%s given twice", opt->name);
	int rc = apply(o, opt, value, err, errlen);
	if (rc)
		return rc;
	if (opt->kind == O_TIMEOUT)
		o->timeout_given = 1;
	return 0;
}

/* The lowest bit set in a mask that is not 0. */
static int lowest_bit(unsigned mask)
{
	int s = 0;
	while (!(mask & (1u << s)))
		s++;
	return s;
}

/* The options that contradict each other: no WORLD, a sensor or ranger both dead and stuck,
 * rangers faulted but switched off. */
static int check_combination(const world_cli_t *o, char *err, size_t errlen)
{
	if (!o->world)
		return usage_error(err, errlen, "missing WORLD (the world file to run; see --help)");
	unsigned both = o->dead_mask & o->stuck_mask;
	if (both)
		return usage_error(err, errlen, "sensor %d is both --dead and --stuck", lowest_bit(both));
	both = o->ir_dead_mask & o->ir_stuck_mask;
	if (both)
		return usage_error(err, errlen, "ranger %d is both --ir-dead and --ir-stuck",
		                   lowest_bit(both));
	if (o->ir == 0 && (o->ir_dead_mask | o->ir_stuck_mask))
		return usage_error(err, errlen,
		                   "--ir-dead and --ir-stuck need the rangers (--ir off given)");
	return 0;
}

int world_cli_parse(world_cli_t *o, int argc, char *const argv[], char *err, size_t errlen)
{
	set_defaults(o);
	if (err && errlen)
		err[0] = '\0';
	int given[N_OPTS] = { 0 };
	int options_ended = 0;

	for (int i = 1; i < argc; i++) {
		const char *arg = argv[i];
		if (!arg)
			break;
		if (!options_ended && strcmp(arg, "--") == 0) {
			options_ended = 1;
			continue;
		}
		if (!options_ended && (strcmp(arg, "--help") == 0 || strcmp(arg, "-h") == 0)) {
			o->help = 1;
			return 0;
		}
		if (options_ended || arg[0] != '-' || arg[1] == '\0') {
			if (o->world)
				return usage_error(err, errlen, "only one WORLD expected, got '%s' and '%s'",
				                   o->world, arg);
			o->world = arg;
			continue;
		}
		if (arg[1] != '-')
			return usage_error(err, errlen, "unknown option '%s' (see --help)", arg);
		int rc = read_option(o, argc, argv, &i, given, err, errlen);
		if (rc)
			return rc;
	}
	return check_combination(o, err, errlen);
}

void world_cli_usage(FILE *f, const char *prog)
{
	fprintf(f,
	        "usage: %s [options] WORLD\n"
	        "Runs the robot's firmware in simavr against the world file WORLD and prints\n"
	        "  result=reached|collision|hit_while_stopped|timeout|unreachable|stopped|interrupted\n"
	        "  time_s=... path_cm=... shortest_cm=... ratio=... min_clearance_cm=...\n"
	        "as its last line. Exit status: 0 reached, 1 collision, 2 timeout, 3 bad input,\n"
	        "4 unreachable, 5 stopped, 130 interrupted; 1 also for hit_while_stopped (a mover\n"
	        "ran into the robot while the robot was not moving toward it).\n"
	        "\n"
	        "options (also --opt=VALUE):\n"
	        "  --svg FILE        picture of the run: world, trajectory, sonar hits, shortest path\n"
	        "  --csv FILE        one row per control step (true and odometric pose, ranges, d, alpha, theta)\n"
	        "  --vcd FILE        signal trace of the simulated MCU\n"
	        "  --seed N          seed of the simulated noise, 0..2^64-1 (default %u)\n"
	        "  --timeout S       simulated seconds before result=timeout, 0 < S <= %g (default %g)\n"
	        "  --noise CM        sonar range noise (standard deviation), 0..%g cm (default 0)\n"
	        "  --dropout P       probability that an echo is lost, 0..1 (default 0)\n"
	        "  --dead I[,J...]   sensors that never echo (0..4, right to left)\n"
	        "  --stuck I[,J...]  sensors whose echo line is stuck high\n"
	        "  --fail-at S       the --dead and --stuck sensors fail at simulated time S (default 0)\n"
	        "  --uart FILE       lines sent to the robot's command link after boot; \"@T text\" at\n"
	        "                    simulated time T, \"@+S text\" S s after the line before,\n"
	        "                    \"@when PREFIX text\" once the robot sends a line beginning with PREFIX\n"
	        "  --uart-end        the run ends when the --uart script is done (result=interrupted)\n"
	        "  --uart-log FILE   everything the robot sent on its link\n"
	        "  --firmware ELF    firmware to run (default: ../avr/robot.elf beside %s)\n"
	        "  --pty             the command link on a pseudo-terminal, in real time (prints\n"
	        "                    \"pty: PATH\" first; robotsim then sends no pose, goal or go;\n"
	        "                    default --timeout %g); Ctrl-C ends the run with the summary\n"
	        "  --gdb PORT        the firmware waits for avr-gdb on TCP PORT (target remote :PORT)\n"
	        "  --html FILE       a self-contained page that replays the run in a browser\n"
	        "  --ir on|off       the infrared rangers (default: on when the firmware has them)\n"
	        "  --ir-dead K[,L...]  rangers unplugged (0..%d, right to left; --fail-at applies)\n"
	        "  --ir-stuck K[,L...] rangers whose output is stuck\n"
	        "  --eeprom FILE     the MCU's EEPROM (its settings), loaded before the run and saved\n"
	        "                    after it: raw 4096 bytes or Intel HEX (.eep); created when missing\n"
	        "  --profile P       physics: ideal, real or harsh (default real)\n"
	        "  --robot-seed N    the robot's spread of motors and wheels (default %u)\n"
	        "  --temp C          air temperature, %g..%g C (default %g)\n"
	        "  --robot-info      print the robot's true drive parameters before the run\n"
	        "  --cpu-tasks       the firmware's CPU time per task (a cpu_tasks: line before stats:)\n"
	        "  --lifted          the robot stands on a box: its wheels turn freely, the body stays\n"
	        "  --help, -h        this text\n"
	        "\n"
	        "Early ends: result=unreachable (exit 4) on ev=unreachable from the firmware;\n"
	        "result=stopped (exit 5) on ev=fault or ev=blocked followed by 5 s without motion;\n"
	        "result=interrupted (exit 130) on Ctrl-C or at the end of a --uart-end script.\n",
	        prog, WORLD_CLI_SEED_DEFAULT, WORLD_CLI_TIMEOUT_MAX_S, WORLD_CLI_TIMEOUT_DEFAULT_S,
	        WORLD_CLI_NOISE_MAX_CM, prog, WORLD_CLI_PTY_TIMEOUT_DEFAULT_S, IR_COUNT - 1,
	        WORLD_CLI_ROBOT_SEED_DEFAULT, WORLD_CLI_TEMP_MIN_C, WORLD_CLI_TEMP_MAX_C,
	        WORLD_CLI_TEMP_DEFAULT_C);
}

const char *world_profile_name(world_profile_t p)
{
	switch (p) {
	case WORLD_PROFILE_IDEAL:
		return "ideal";
	case WORLD_PROFILE_REAL:
		return "real";
	case WORLD_PROFILE_HARSH:
		return "harsh";
	}
	return "?";
}

char *world_cli_default_firmware(const char *argv0, char *buf, size_t size)
{
	const char *slash = argv0 ? strrchr(argv0, '/') : NULL;
	if (!slash)
		snprintf(buf, size, "%s", WORLD_CLI_FIRMWARE_DEFAULT);
	else
		snprintf(buf, size, "%.*s/../avr/robot.elf", (int)(slash - argv0), argv0);
	return buf;
}

const char *world_result_name(world_result_t r)
{
	switch (r) {
	case WORLD_RESULT_REACHED:
		return "reached";
	case WORLD_RESULT_COLLISION:
		return "collision";
	case WORLD_RESULT_TIMEOUT:
		return "timeout";
	case WORLD_RESULT_UNREACHABLE:
		return "unreachable";
	case WORLD_RESULT_STOPPED:
		return "stopped";
	case WORLD_RESULT_INTERRUPTED:
		return "interrupted";
	case WORLD_RESULT_HIT_WHILE_STOPPED:
		return "hit_while_stopped";
	}
	return "?";
}

int world_result_exit(world_result_t r)
{
	switch (r) {
	case WORLD_RESULT_REACHED:
		return WORLD_EXIT_REACHED;
	case WORLD_RESULT_COLLISION:
		return WORLD_EXIT_COLLISION;
	case WORLD_RESULT_TIMEOUT:
		return WORLD_EXIT_TIMEOUT;
	case WORLD_RESULT_UNREACHABLE:
		return WORLD_EXIT_UNREACHABLE;
	case WORLD_RESULT_STOPPED:
		return WORLD_EXIT_STOPPED;
	case WORLD_RESULT_INTERRUPTED:
		return WORLD_EXIT_INTERRUPTED;
	case WORLD_RESULT_HIT_WHILE_STOPPED:
		return WORLD_EXIT_COLLISION;
	}
	return WORLD_EXIT_USAGE;
}

/* v with the given decimals, never "-0.0"; "inf"/"none" for +infinity and anything else
 * not finite. */
static const char *fixed(double v, int decimals, char buf[40])
{
	if (!isfinite(v))
		return v > 0.0 ? "inf" : "none";
	if (fabs(v) < 0.5 * pow(10.0, -decimals))
		v = 0.0;
	snprintf(buf, 40, "%.*f", decimals, v);
	return buf;
}

/* The least clearance: one decimal, but a negative one (the body touched something) keeps
 * as many decimals as it needs, up to 4, to stay negative: a collision's first step
 * overlaps by a fraction of a millimetre, which one decimal would show as 0.0. */
static const char *clearance(double v, char buf[40])
{
	if (!(v < 0.0))
		return fixed(v, 1, buf);
	int d = 1;
	while (d < 4 && -v < 0.5 * pow(10.0, -d))
		d++;
	snprintf(buf, 40, "%.*f", d, -v < 0.5 * pow(10.0, -d) ? -pow(10.0, -d) : v);
	return buf;
}

int world_summary_format(char *buf, size_t size, const world_summary_t *s)
{
	char t[40], p[40], sh[40], ra[40], mc[40];
	int has_path = isfinite(s->shortest_cm);
	int has_ratio = has_path && s->shortest_cm > 0.0 && isfinite(s->path_cm) &&
	                s->result == WORLD_RESULT_REACHED;
	return snprintf(buf, size,
	                "result=%s time_s=%s path_cm=%s shortest_cm=%s ratio=%s min_clearance_cm=%s",
	                world_result_name(s->result), fixed(s->time_s, 2, t), fixed(s->path_cm, 1, p),
	                has_path ? fixed(s->shortest_cm, 1, sh) : "none",
	                has_ratio ? fixed(s->path_cm / s->shortest_cm, 3, ra) : "none",
	                clearance(s->min_clearance_cm, mc));
}

/* ---- robotsim's input checks: the --uart script, the world against the link ---------- */

/* The whole file, NUL-terminated (*len without the terminator), or NULL with the reason. */
static char *read_whole(const char *path, size_t *len, char *err, size_t errlen)
{
	FILE *f = fopen(path, "rb");
	if (!f) {
		usage_error(err, errlen, "%s: %s", path, strerror(errno));
		return NULL;
	}
	struct stat st;
	if (fstat(fileno(f), &st) == 0 && S_ISDIR(st.st_mode)) {
		fclose(f);
		usage_error(err, errlen, "%s: is a directory, not a file", path);
		return NULL;
	}
	size_t cap = 4096, n = 0;
	char *buf = malloc(cap);
	while (buf) {
		n += fread(buf + n, 1, cap - 1 - n, f);
		if (n < cap - 1)
			break;
		char *bigger = cap > ((size_t)-1) / 2 ? NULL : realloc(buf, cap * 2);
		if (!bigger) {
			free(buf);
			buf = NULL;
			break;
		}
		buf = bigger;
		cap *= 2;
	}
	if (!buf) {
		fclose(f);
		usage_error(err, errlen, "%s: out of memory", path);
		return NULL;
	}
	if (ferror(f)) {
		int e = errno;
		fclose(f);
		free(buf);
		usage_error(err, errlen, "%s: read error: %s", path, strerror(e));
		return NULL;
	}
	fclose(f);
	buf[n] = '\0';
	*len = n;
	return buf;
}

void world_uart_free(world_uart_script_t *s)
{
	for (size_t i = 0; i < s->n; i++) {
		free(s->lines[i].text);
		free(s->lines[i].awaits);
	}
	free(s->lines);
	s->lines = NULL;
	s->n = 0;
}

/* Adds a line of len bytes at text (a copy); -1 when memory runs out. */
static int add_uart_line(world_uart_script_t *s, size_t *cap, double at_s, const char *text,
                         size_t len)
{
	if (s->n == *cap) {
		size_t c = *cap ? *cap * 2 : 64;
		world_uart_line_t *l = realloc(s->lines, c * sizeof *l);
		if (!l)
			return -1;
		s->lines = l;
		*cap = c;
	}
	char *t = malloc(len + 1);
	if (!t)
		return -1;
	memcpy(t, text, len);
	t[len] = '\0';
	world_uart_line_t *l = &s->lines[s->n++];
	memset(l, 0, sizeof *l);
	l->at_s = at_s;
	l->text = t;
	l->len = len;
	return 0;
}

/* Where the script's reader is, for its messages, and what earlier lines set. */
typedef struct {
	const char *path;
	int lineno;
	char *err;
	size_t errlen;
	double last_at; /* the last "@SECONDS" time (-1: none yet) */
	int timed;      /* a timed line was seen: every later one must be */
} uart_reader_t;

/* When a line is sent: at at_s, at_s after the previous one, or when the robot sends a line
 * starting with awaits. */
typedef struct {
	double at_s;
	world_uart_when_t when;
	const char *awaits;
} uart_timing_t;

/* "@when PREFIX [text]" after the "@when " (at *text): the prefix is the next word, or
 * "in quotes" when it has blanks; *text moves to the line's text. */
static int read_when_prefix(const uart_reader_t *reader, char **text, uart_timing_t *timing)
{
	char *at = *text;
	int quoted = at[0] == '"';
	char *close = quoted ? strchr(at + 1, '"') : at + strcspn(at, " ");
	if (!close || close == at + quoted || (quoted && close[1] != '\0' && close[1] != ' '))
		return usage_error(reader->err, reader->errlen,
		                   "%s:%d: expected \"@when PREFIX text\" (the start "
		                   "of a line the robot sends, e.g. ev=reached or \"ok status\")",
		                   reader->path, reader->lineno);
	timing->when = WORLD_UART_WHEN;
	timing->awaits = at + quoted;
	at = close + quoted;
	if (*at == ' ')
		at++;
	*close = '\0';
	timing->at_s = 0.0;
	*text = at;
	return 0;
}

/* The line's "@..." timing, if any, cut off the line (NUL-terminated at line_end): *text
 * moves to the text sent. Untimed lines may only come before the first timed one. */
static int read_timing(uart_reader_t *reader, char **text, char *line_end, uart_timing_t *timing)
{
	timing->at_s = -1.0;
	timing->when = WORLD_UART_AT;
	timing->awaits = NULL;
	if ((*text)[0] != '@') {
		if (reader->timed)
			return usage_error(reader->err, reader->errlen, "%s:%d: untimed line after a timed one",
			                   reader->path, reader->lineno);
		return 0;
	}
	char *space = strchr(*text, ' ');
	if (space)
		*space = '\0';
	const char *cond = *text + 1;
	*text = space ? space + 1 : line_end;
	if (strcmp(cond, "when") == 0) {
		int rc = read_when_prefix(reader, text, timing);
		if (rc)
			return rc;
	} else if (cond[0] == '+') {
		timing->when = WORLD_UART_AFTER;
		if (world_parse_number(cond + 1, &timing->at_s) != WORLD_NUM_OK || timing->at_s < 0 ||
		    cond[1] == '+' || cond[1] == '-')
			return usage_error(reader->err, reader->errlen,
			                   "%s:%d: expected \"@+SECONDS text\" (a wait of "
			                   "SECONDS >= 0)",
			                   reader->path, reader->lineno);
	} else {
		if (world_parse_number(cond, &timing->at_s) != WORLD_NUM_OK || timing->at_s < 0 ||
		    timing->at_s < reader->last_at)
			return usage_error(reader->err, reader->errlen,
			                   "%s:%d: expected \"@SECONDS text\" with times in "
			                   "order",
			                   reader->path, reader->lineno);
		reader->last_at = timing->at_s;
	}
	reader->timed = 1;
	return 0;
}

/* Appends the line text[0..len-1] with its timing to s. */
static int store_uart_line(world_uart_script_t *s, size_t *cap, const uart_reader_t *reader,
                           const uart_timing_t *timing, const char *text, size_t len)
{
	if (add_uart_line(s, cap, timing->at_s, text, len) != 0)
		return usage_error(reader->err, reader->errlen, "%s:%d: out of memory", reader->path,
		                   reader->lineno);
	world_uart_line_t *line = &s->lines[s->n - 1];
	line->when = timing->when;
	line->wait_only = timing->when != WORLD_UART_AT && len == 0;
	if (timing->awaits && !(line->awaits = strdup(timing->awaits)))
		return usage_error(reader->err, reader->errlen, "%s:%d: out of memory", reader->path,
		                   reader->lineno);
	return 0;
}

int world_uart_load(world_uart_script_t *s, const char *path, char *err, size_t errlen)
{
	s->lines = NULL;
	s->n = 0;
	size_t size;
	char *buf = read_whole(path, &size, err, errlen);
	if (!buf)
		return WORLD_EXIT_USAGE;
	size_t cap = 0;
	int rc = 0;
	uart_reader_t reader = { path, 0, err, errlen, -1.0, 0 };
	for (size_t at = 0; at < size && rc == 0;) {
		reader.lineno++;
		size_t end = at;
		while (end < size && buf[end] != '\n' && buf[end] != '\0')
			end++;
		if (end < size && buf[end] == '\0') {
			rc = usage_error(err, errlen,
			                 "%s:%d: NUL byte: a --uart script is text lines "
			                 "(a binary file?)",
			                 path, reader.lineno);
			break;
		}
		size_t next = end < size ? end + 1 : end;
		if (end > at && buf[end - 1] == '\r')
			end--; /* a CRLF line end */
		buf[end] = '\0';
		char *text = buf + at;
		uart_timing_t timing;
		rc = read_timing(&reader, &text, buf + end, &timing);
		if (rc == 0)
			rc = store_uart_line(s, &cap, &reader, &timing, text, (size_t)(buf + end - text));
		at = next;
	}
	free(buf);
	if (rc)
		world_uart_free(s);
	return rc;
}

int world_cli_check_link(const world_t *w, char *err, size_t errlen)
{
	if (w->goal_tol < LINK_GOAL_TOL_MIN_CM || w->goal_tol > LINK_GOAL_TOL_MAX_CM)
		return usage_error(err, errlen,
		                   "%s:%d: goal tolerance %g cm: the robot's goal command "
		                   "takes %d..%d cm",
		                   w->name, w->goal_line, w->goal_tol, LINK_GOAL_TOL_MIN_CM,
		                   LINK_GOAL_TOL_MAX_CM);
	const double xy[4] = { w->x, w->y, w->goal_x, w->goal_y };
	for (int i = 0; i < 4; i++)
		if (fabs(xy[i]) > LINK_COORD_MAX_CM)
			return usage_error(err, errlen,
			                   "%s:%d: %s %g cm: the robot's %s command takes "
			                   "-%d..%d cm",
			                   w->name, i < 2 ? w->start_line : w->goal_line, i % 2 ? "y" : "x",
			                   xy[i], i < 2 ? "pose" : "goal", LINK_COORD_MAX_CM,
			                   LINK_COORD_MAX_CM);
	return 0;
}
