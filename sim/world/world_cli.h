/*
 * world_cli.h: robotsim's command line and its summary line, as a library so
 * that the simulator's main stays short and the rules are tested on their own.
 *
 *   robotsim [options] WORLD
 *     --svg FILE        picture of the run (svg.h)
 *     --csv FILE        per-step log (csv.h)
 *     --vcd FILE        signal trace of the simulated MCU
 *     --seed N          seed of the simulated noise, 0..2^64-1 (default 1)
 *     --timeout S       simulated seconds before result=timeout, 0 < S <= 3600 (default 120)
 *     --noise CM        sonar range noise, standard deviation, 0..100 cm (default 0)
 *     --dropout P       probability that an echo is lost, 0..1 (default 0)
 *     --dead I[,J...]   sensors (0..4) that never echo
 *     --stuck I[,J...]  sensors (0..4) whose echo is stuck high
 *     --uart FILE       lines sent to the robot's command link after boot
 *     --uart-log FILE   everything the robot sent on its link
 *     --firmware ELF    the firmware to run (default: robotsim's ../avr/robot.elf)
 *     --eeprom FILE     the MCU's EEPROM kept in FILE across runs (eeprom_file.h)
 *     --pty             the command link on a pseudo-terminal, paced to the wall clock
 *     --gdb PORT        wait for avr-gdb on TCP PORT (1..65535) before running
 *     --html FILE       a self-contained page that replays the run
 *     --ir on|off       the infrared rangers (default on when the firmware has them)
 *     --ir-dead K[,L...]   rangers (0..IR_COUNT-1) unplugged (their inputs at 0 V)
 *     --ir-stuck K[,L...]  rangers whose output is stuck
 *     --profile P       physics: ideal, real (default) or harsh (docs/simulator.md)
 *     --robot-seed N    the robot's spread of motors and wheels, 0..2^64-1 (default 1)
 *     --temp C          air temperature, -40..85 C (default 20): the speed of sound
 *     --robot-info      print the robot's true drive parameters before the run
 *     --cpu-tasks       sample the firmware's PC: CPU time per task (sim/cpu_tasks.h)
 *     --lifted          the robot on a box: its wheels turn freely, the body stays put
 *     --uart-end        the run ends when the --uart script is done (result=interrupted)
 *     --help, -h        usage
 * Each option also takes the form --opt=VALUE. "--" ends the options.
 *
 * Strict: numbers must be whole tokens (no trailing junk, no blanks, no hex, no inf/nan),
 * ranges as above, sensor lists without blanks, repeats or empty items, a sensor cannot be
 * both dead and stuck, an option may not be given twice, exactly one WORLD. A value that
 * starts with "--" is taken as a forgotten value, not as a file name.
 */
#ifndef WORLD_CLI_H
#define WORLD_CLI_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "ir_config.h"
#include "world/world.h"

/* robotsim's exit statuses. */
enum {
	WORLD_EXIT_REACHED = 0,
	WORLD_EXIT_COLLISION = 1,
	WORLD_EXIT_TIMEOUT = 2,
	WORLD_EXIT_USAGE = 3, /* bad command line or bad world file */
	/* Runs that end early (the firmware's own verdicts) and runs ended by the user. */
	WORLD_EXIT_UNREACHABLE = 4,  /* the firmware reported the goal unreachable */
	WORLD_EXIT_STOPPED = 5,      /* the firmware stopped for good on a fault */
	WORLD_EXIT_INTERRUPTED = 130 /* Ctrl-C (128 + SIGINT, the shells' convention) */
};

#define WORLD_CLI_SEED_DEFAULT          1u
#define WORLD_CLI_TIMEOUT_DEFAULT_S     120.0
#define WORLD_CLI_TIMEOUT_MAX_S         3600.0
#define WORLD_CLI_NOISE_MAX_CM          100.0
#define WORLD_CLI_SENSORS               5
#define WORLD_CLI_FIRMWARE_DEFAULT      "build/avr/robot.elf"
#define WORLD_CLI_PTY_TIMEOUT_DEFAULT_S 3600.0 /* --pty without --timeout: an hour at the desk */

/* Physics profiles (--profile). */
typedef enum {
	WORLD_PROFILE_IDEAL = 0, /* exact cones, identical motors, no slip, no sag */
	WORLD_PROFILE_REAL,      /* calibrated sensors and drive (the default) */
	WORLD_PROFILE_HARSH      /* the worst plausible robot and room */
} world_profile_t;
#define WORLD_CLI_ROBOT_SEED_DEFAULT 1u
#define WORLD_CLI_TEMP_DEFAULT_C     20.0
#define WORLD_CLI_TEMP_MIN_C         (-40.0)
#define WORLD_CLI_TEMP_MAX_C         85.0

typedef struct {
	const char *world;           /* WORLD (always set after a successful parse) */
	const char *svg, *csv, *vcd; /* NULL when not given */
	const char *uart, *uart_log;
	const char *firmware; /* NULL: use world_cli_default_firmware() */
	const char *eeprom;   /* --eeprom FILE, NULL when not given */
	uint64_t seed;
	double timeout_s;
	double noise_cm;
	double dropout;
	unsigned dead_mask, stuck_mask; /* bit i: sensor i */
	double fail_at_s;               /* when the dead/stuck sensors fail (0: from the start) */
	world_profile_t profile;        /* --profile (default real) */
	uint64_t robot_seed;            /* --robot-seed */
	double temp_c;                  /* --temp */
	int robot_info;                 /* --robot-info given */
	int cpu_tasks;                  /* --cpu-tasks given */
	int help;                       /* --help given: print usage, exit 0 */
	/* The desk: the robot on a terminal, in a debugger, replayed in a browser. */
	int pty;           /* --pty given */
	unsigned gdb_port; /* --gdb PORT (0: no debugger) */
	const char *html;  /* --html FILE (NULL when not given) */
	int timeout_given; /* --timeout was given (--pty's default differs) */
	/* The infrared rangers. */
	/* --ir: 1 on, 0 off, -1 not given (on when the firmware has rangers) */
	int ir;
	unsigned ir_dead_mask, ir_stuck_mask; /* bit k: ranger k (fail as --fail-at says) */
	/* Calibration at the desk: wheels off the ground, a script that ends the run. */
	int lifted;   /* --lifted given */
	int uart_end; /* --uart-end given */
} world_cli_t;

/* Parses argv[1..argc-1] into *o (defaults first). Returns 0 (check o->help), or
 * WORLD_EXIT_USAGE with a one-line message in err (e.g. "--dropout: 1.5 is outside 0..1").
 * Pointers in *o point into argv. Never exits, never prints. */
int world_cli_parse(world_cli_t *o, int argc, char *const argv[], char *err, size_t errlen);
/* Prints the usage text (options, defaults, exit statuses) to f. */
void world_cli_usage(FILE *f, const char *prog);
/* The firmware beside a robotsim binary: dirname(argv0)/../avr/robot.elf, or
 * WORLD_CLI_FIRMWARE_DEFAULT when argv0 has no directory. Returns buf. */
char *world_cli_default_firmware(const char *argv0, char *buf, size_t size);

typedef enum {
	WORLD_RESULT_REACHED = 0,
	WORLD_RESULT_COLLISION = 1,
	WORLD_RESULT_TIMEOUT = 2,
	WORLD_RESULT_UNREACHABLE = 3, /* ev=unreachable on the link */
	WORLD_RESULT_STOPPED = 4,     /* ev=fault or ev=blocked, then no motion for 5 s */
	WORLD_RESULT_INTERRUPTED = 5, /* Ctrl-C (SIGINT) or SIGTERM */
	/* A mover ran into the robot while the robot was not moving toward it (world_mover.h):
	 * a contact, exit WORLD_EXIT_COLLISION, but not the robot's doing. */
	WORLD_RESULT_HIT_WHILE_STOPPED = 6
} world_result_t;

typedef struct {
	world_result_t result;
	double time_s;           /* simulated time at the end of the run */
	double path_cm;          /* length of the body centre's trajectory */
	double shortest_cm;      /* path.h length; not finite (INFINITY/NAN) when no path */
	double min_clearance_cm; /* least clearance over the run; INFINITY: no obstacle */
} world_summary_t;

/* "ideal", "real", "harsh". */
const char *world_profile_name(world_profile_t p);

/* "reached", "collision", "timeout", "unreachable", "stopped", "interrupted",
 * "hit_while_stopped". */
const char *world_result_name(world_result_t r);
/* The exit status of a result (WORLD_EXIT_*). */
int world_result_exit(world_result_t r);
/* Formats robotsim's last line (no newline):
 *   result=reached time_s=12.34 path_cm=456.7 shortest_cm=401.2 ratio=1.138 min_clearance_cm=3.4
 * time 2 decimals, lengths 1, ratio 3. ratio = path_cm / shortest_cm, only for a run that
 * reached the goal: ratio=none for any other result, with no path (shortest_cm=none) and
 * when shortest_cm is 0; min_clearance_cm=inf when the world has no obstacle, and a
 * negative one (a collision) keeps up to 4 decimals so as to stay negative (-0.004).
 * Returns what snprintf returns (the length it needed). */
int world_summary_format(char *buf, size_t size, const world_summary_t *s);

/* ---- robotsim's input checks: the --uart script, the world against the link ---------- */

/* When a line of a --uart script is due. */
typedef enum {
	WORLD_UART_AT = 0, /* at simulated time at_s ("@T text"; at_s < 0: right after boot) */
	WORLD_UART_AFTER,  /* at_s seconds after the line before it was due ("@+S text") */
	/* once the robot sends a line that begins with `awaits`, after the line before it was due
	 * ("@when PREFIX text") */
	WORLD_UART_WHEN
} world_uart_when_t;

/* One line of a --uart script. */
typedef struct {
	double at_s;
	char *text; /* without its line end; may hold any byte but NUL */
	size_t len;
	world_uart_when_t when;
	char *awaits;  /* WORLD_UART_WHEN: the prefix awaited (else NULL) */
	int wait_only; /* "@+S" or "@when PREFIX" with nothing after: a pure wait */
} world_uart_line_t;

typedef struct {
	world_uart_line_t *lines; /* in file order: the untimed lines first, then times in order */
	size_t n;
} world_uart_script_t;

/* Reads a --uart script, of any length: one line to send each ("\n" or "\r\n" ends it);
 * "@SECONDS text" waits for simulated time SECONDS (>= 0, in order, after every untimed
 * line); "@+SECONDS text" waits SECONDS (>= 0) after the line before it was due;
 * "@when PREFIX text" waits for a line from the robot that begins with PREFIX (no blanks),
 * e.g. "@when ev=reached goal 0 100 1". The last two with no text are pure waits. Untimed
 * lines come first. Refuses with "PATH:LINE: ..." a NUL byte, a bad or out-of-order time; with
 * "PATH: ..." a directory, a file it cannot open or read. Returns 0, or WORLD_EXIT_USAGE
 * with the message in err (nothing kept). */
int world_uart_load(world_uart_script_t *s, const char *path, char *err, size_t errlen);
/* Frees what world_uart_load() kept. */
void world_uart_free(world_uart_script_t *s);

/* What robotsim sends the robot from the world must be something its command link takes
 * (link_config.h): the goal tolerance within LINK_GOAL_TOL_MIN_CM..MAX_CM, coordinates
 * within LINK_COORD_MAX_CM. Returns 0, or WORLD_EXIT_USAGE with "FILE:LINE: ..." in err. */
int world_cli_check_link(const world_t *w, char *err, size_t errlen);

#endif
