/*
 * robotsim_run: runs build/sim/robotsim as a builder would (a child process) and reads its
 * summary line, for the scenario and fault tests. The firmware ELF given to a simavr test
 * (testlib_arg(0), e.g. build/avr/robot.elf) locates robotsim: BUILD/sim/robotsim.
 */
#ifndef ROBOTSIM_RUN_H
#define ROBOTSIM_RUN_H

#include "compiler.h"

typedef struct {
	int exit_code; /* robotsim's exit status; -1 when it could not run */
	/* reached | collision | timeout | unreachable | stopped | ... ("" without a summary) */
	char result[24];
	/* NAN for "none" */
	double time_s, path_cm, shortest_cm, ratio, min_clearance_cm;
	char summary[256];   /* the summary line */
	char stats[256];     /* the stats: line */
	char messages[2048]; /* every other line (errors, warnings), each ending "\n" */
} robotsim_result_t;

/* Runs robotsim on world (a path) with extra options (may be NULL) and the firmware the
 * test was given. Returns 0 when a summary line was read, -1 otherwise. Prints the summary. */
int robotsim_run(const char *world, const char *options, robotsim_result_t *r);

/* robotsim_run() with another firmware ELF. */
int robotsim_run_firmware(const char *elf, const char *world, const char *options,
                          robotsim_result_t *r);

/* Reads a summary line ("result=... time_s=... ratio=none ...") into r's fields, key by key:
 * "none" reads as NAN, "inf" as INFINITY, a missing key as NAN. Returns 0 when the line has
 * a result. */
int robotsim_parse_summary(const char *line, robotsim_result_t *r);

/* Writes text to path, making its directory first; 0, or -1 (reported as a failed check). */
int robotsim_write_file(const char *path, const char *text);

/* A whole file (a log, a CSV) in a static buffer of 2 MB, NUL-terminated; "" when it cannot
 * be read. The buffer is reused by the next call. */
const char *robotsim_slurp(const char *path);

/* How many times needle occurs in hay. */
int robotsim_count(const char *hay, const char *needle);

/* Path of the firmware ELF and of robotsim the tests use. */
const char *robotsim_firmware(void);
const char *robotsim_path(void);
/* The build directory robotsim lives in (BUILD of BUILD/sim/robotsim: its calib/, bench/). */
const char *robotsim_build_dir(void);

/* A value from the stats: line (e.g. "cpu_load_pct"), or -1 when absent. */
double robotsim_stat(const robotsim_result_t *r, const char *key);

/*
 * Profiles and known limits. A scenario or fault test runs its body once per physics
 * profile: robotsim_begin(name, profile) makes the following robotsim_run() calls use
 * --profile PROFILE; robotsim_end() closes it. Checks written ROBOTSIM_EXPECT() are the
 * test's verdict on the firmware. When (name, profile) is in the known-limits list
 * (robotsim_run.c, one table, each entry with its reason; the README's known limits say
 * the same), its failed expectations do not fail the test: robotsim_end() prints
 * "known limit: NAME (PROFILE): REASON" and fails instead if every expectation held (the
 * list must be kept honest). Plain CHECKs (robotsim ran, gave a summary, no simulator
 * error) always count. In `real` and `harsh` the runs drive robot seed 1 calibrated, as a
 * builder would: each gets a copy of BUILD/calib/robot-1-PROFILE.eep (make calibrate),
 * unless its options give --robot-seed or --eeprom.
 * The list is the ATmega128's: on another board (BOARD=mega2560) its entries are not run
 * (robotsim_begin() returns 0: skip the runs and robotsim_end()), and the board's own
 * failures have their own entries.
 */
int robotsim_begin(const char *name, const char *profile);
/* True when robotsim ran to a verdict on the firmware (exit 0, 1, 2, 4 or 5): not bad input,
 * a crash or an interruption. */
int robotsim_ran(const robotsim_result_t *r);
void robotsim_end(void);
/* Runs body once in `ideal` and once in `real` under the name. */
void robotsim_in_profiles(const char *name, void (*body)(void));
/* An expectation on the firmware (see above); printf-style message. */
void robotsim_expect_failed(const char *file, int line, const char *fmt, ...) PRINTF_LIKE(3, 4);
#define ROBOTSIM_EXPECT(cond, ...)                                   \
	do {                                                             \
		if (!(cond))                                                 \
			robotsim_expect_failed(__FILE__, __LINE__, __VA_ARGS__); \
	} while (0)

#endif
