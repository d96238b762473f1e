/*
 * compiler.h: the GNU C attributes the project uses, each under one name, for avr-gcc and
 * for the host compilers (gcc, clang) alike.
 *
 * Code writes NOINLINE, ALWAYS_INLINE, FLASH, ... and never spells __attribute__ itself, so
 * a reader finds here what each means and why the project wants it.
 */
#ifndef COMPILER_H
#define COMPILER_H

/* A function kept out of line: its locals leave the caller's stack frame, or the call
 * costs less than the copies inlining would make. */
#define NOINLINE                      __attribute__((noinline))
/* ... and not cloned for a constant argument either (gcc would propagate it back in). */
#define NOCLONE                       __attribute__((noclone))
/* A static inline function inlined even at -Os: an ISR's helper, where a call would make
 * the ISR save every call-clobbered register. */
#define ALWAYS_INLINE                 inline __attribute__((always_inline))
/* No prologue or epilogue (AVR start-up code in .initN sections, which runs without a
 * stack frame and must not return through ret). */
#define NAKED                         __attribute__((naked))
/* Kept by the linker and the compiler although nothing calls it (code placed in .initN). */
#define USED                          __attribute__((used))
/* Placed in the named section, e.g. SECTION(".init3"). */
#define SECTION(name)                 __attribute__((section(name)))
/* A variable the C runtime leaves as it is at reset (not zeroed): survives a reset. */
#define NOINIT                        SECTION(".noinit")
/* Never returns (an error exit). */
#define NORETURN                      __attribute__((noreturn))
/* Runs before main() (host: the tests' self-registration). */
#define CONSTRUCTOR                   __attribute__((constructor))
/* printf-like: argument fmt_index is the format, the variable arguments start at first. */
#define PRINTF_LIKE(fmt_index, first) __attribute__((format(printf, fmt_index, first)))

/* Const tables in program memory on the AVR, in plain memory on the host, with no
 * pgm_read_*() calls in portable code. avr-gcc's __flash address space (GNU C,
 * -std=gnu99) makes the compiler emit LPM for every read through a FLASH-qualified object or
 * pointer; on the host the qualifier vanishes.
 *   static const FLASH uint8_t table[] = { ... };   const FLASH struct x *p = &table[i];
 */
#if defined(__AVR__)
#define FLASH __flash
#else
#define FLASH
#endif

#endif
