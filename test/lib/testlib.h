/*
 * testlib: the smallest test harness that does the job, for host unit tests and for the
 * simavr harnesses alike.
 *
 *   TEST(test_fuzzy_symmetry) { CHECK(x == y); CHECK_NEAR(a, b, 0.25); }
 *
 * Tests register themselves; testlib's main() runs them in file order (or only those whose
 * name contains argv's "-k WORD"), reports each failed check with file and line, and ends
 * with "summary: N passed, M failed" (counting tests; skipped ones apart). Positional arguments are left for the
 * tests (testlib_arg()), e.g. the firmware ELF a simavr harness runs.
 */
#ifndef TESTLIB_H
#define TESTLIB_H

#include <stdio.h>

#include "compiler.h"

typedef void (*testlib_fn)(void);

/* Registers a test; called by TEST() before main(). */
void testlib_register(const char *name, testlib_fn fn);
/* Records one failed check (used by the CHECK macros). */
void testlib_fail(const char *file, int line, const char *fmt, ...) PRINTF_LIKE(3, 4);
/* Positional argument i (0 = first after the options), or NULL. */
const char *testlib_arg(int i);
/* True when the flag (e.g. "--bench") was given on the command line. */
int testlib_flag(const char *flag);
/* Marks the running test skipped (counted apart, neither passed nor failed) and says why. */
void testlib_skip(const char *why);
/* Failed checks so far in the running test. */
int testlib_current_failures(void);

#define TEST(name)                                \
	static void name(void);                       \
	CONSTRUCTOR static void name##_register(void) \
	{                                             \
		testlib_register(#name, name);            \
	}                                             \
	static void name(void)

#define CHECK(cond)                                               \
	do {                                                          \
		if (!(cond))                                              \
			testlib_fail(__FILE__, __LINE__, "CHECK(%s)", #cond); \
	} while (0)

#define CHECK_MSG(cond, ...)                               \
	do {                                                   \
		if (!(cond))                                       \
			testlib_fail(__FILE__, __LINE__, __VA_ARGS__); \
	} while (0)

#define CHECK_EQ(a, b)                                                                  \
	do {                                                                                \
		long long a_ = (long long)(a), b_ = (long long)(b);                             \
		if (a_ != b_)                                                                   \
			testlib_fail(__FILE__, __LINE__, "%s == %s: %lld != %lld", #a, #b, a_, b_); \
	} while (0)

#define CHECK_NEAR(a, b, tol)                                                                  \
	do {                                                                                       \
		double a_ = (double)(a), b_ = (double)(b), t_ = (double)(tol);                         \
		if (!(a_ - b_ <= t_ && b_ - a_ <= t_))                                                 \
			testlib_fail(__FILE__, __LINE__, "%s ~ %s: %.6g vs %.6g (tol %g)", #a, #b, a_, b_, \
			             t_);                                                                  \
	} while (0)

/* Stop the running test once it has failed this many checks (keeps grids readable). */
#define TESTLIB_MAX_REPORTS 12

#endif
