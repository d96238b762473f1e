/* testlib: see testlib.h. */
#include "testlib.h"

#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#define TESTLIB_MAX_TESTS 512
#define TESTLIB_MAX_ARGS  8

static struct {
	const char *name;
	testlib_fn fn;
} tests[TESTLIB_MAX_TESTS];
static int test_count;
static int failures_in_test;
static const char *skip_reason;
static const char *args[TESTLIB_MAX_ARGS];
static int arg_count;
static int flag_argc;
static char **flag_argv;

void testlib_register(const char *name, testlib_fn fn)
{
	if (test_count == TESTLIB_MAX_TESTS) {
		fprintf(stderr, "testlib: more than %d tests\n", TESTLIB_MAX_TESTS);
		exit(2);
	}
	tests[test_count].name = name;
	tests[test_count].fn = fn;
	test_count++;
}

void testlib_fail(const char *file, int line, const char *fmt, ...)
{
	failures_in_test++;
	if (failures_in_test > TESTLIB_MAX_REPORTS)
		return;
	va_list ap;
	va_start(ap, fmt);
	fprintf(stdout, "  %s:%d: ", file, line);
	vfprintf(stdout, fmt, ap);
	fputc('\n', stdout);
	va_end(ap);
	if (failures_in_test == TESTLIB_MAX_REPORTS)
		fprintf(stdout, "  (further failures of this test not shown)\n");
}

const char *testlib_arg(int i)
{
	return (i >= 0 && i < arg_count) ? args[i] : NULL;
}

int testlib_flag(const char *flag)
{
	for (int i = 1; i < flag_argc; i++)
		if (strcmp(flag_argv[i], flag) == 0)
			return 1;
	return 0;
}

void testlib_skip(const char *why)
{
	skip_reason = why;
}

int testlib_current_failures(void)
{
	return failures_in_test;
}

int main(int argc, char **argv)
{
	const char *filter = NULL;
	flag_argc = argc;
	flag_argv = argv;
	for (int i = 1; i < argc; i++) {
		if (strcmp(argv[i], "-k") == 0 && i + 1 < argc)
			filter = argv[++i];
		else if (argv[i][0] == '-' && argv[i][1] == '-')
			continue; /* a flag for the tests, see testlib_flag() */
		else if (arg_count < TESTLIB_MAX_ARGS)
			args[arg_count++] = argv[i];
	}
	setvbuf(stdout, NULL, _IOLBF, 0);

	int passed = 0, failed = 0, skipped = 0;
	for (int i = 0; i < test_count; i++) {
		if (filter && !strstr(tests[i].name, filter))
			continue;
		failures_in_test = 0;
		skip_reason = NULL;
		tests[i].fn();
		if (skip_reason && !failures_in_test) {
			skipped++;
			printf("skip %s (%s)\n", tests[i].name, skip_reason);
		} else if (failures_in_test) {
			failed++;
			printf("FAIL %s (%d failed checks)\n", tests[i].name, failures_in_test);
		} else {
			passed++;
			printf("ok   %s\n", tests[i].name);
		}
	}
	if (skipped)
		printf("summary: %d passed, %d failed, %d skipped\n", passed, failed, skipped);
	else
		printf("summary: %d passed, %d failed\n", passed, failed);
	return failed ? 1 : 0;
}
