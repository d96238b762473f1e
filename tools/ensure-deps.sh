#!/bin/sh
# Installs the toolchain this project needs when any part of it is missing.
#
# Debian/Ubuntu: installs the missing packages with apt-get (update first, sudo when not root).
# Elsewhere: names what to install and fails, so that a build never half-runs.
# Usage: tools/ensure-deps.sh [--with-fuzz] [--with-gdb] [--with-browser] [--with-maps]
#                             [--with-avrdude] [--with-format]
#   --with-fuzz     clang, libFuzzer, cppcheck (make test, make fuzz), and fuzzylite (make
#                   test's conformance test of the fuzzy engine)
#   --with-maps     libpng, for the simulator's PNG occupancy-grid maps (every make target
#                   that builds the simulator: required)
#   --with-gdb      avr-gdb (make debug, and make test's debugger test)
#   --with-browser  Debian's chromium and libpng (make test's replay-page test, headless)
#   --with-avrdude  avrdude (make flash, fuses, flash-eeprom, and make test's flash check)
#   --with-format   clang-format (make format, and make test's format check)
# --with-gdb and --with-browser are optional: where they cannot be installed (no apt-get, no
# root, a failed install) this says so and succeeds; the tests that need them skip with a
# message.
set -eu

missing=""
need() { # need PACKAGE TEST...
	pkg=$1; shift
	if ! "$@" >/dev/null 2>&1; then missing="$missing $pkg"; fi
}
have_cmd() { command -v "$1"; }
have_file() { [ -e "$1" ]; }
fuzzer_runtime_ok() {
	t=$(mktemp -d) || return 1
	echo 'int LLVMFuzzerTestOneInput(const char *d, unsigned long n) { (void)d; return (int)n * 0; }' >"$t/f.c"
	clang -fsanitize=fuzzer "$t/f.c" -o "$t/f" >/dev/null 2>&1
	ok=$?
	rm -rf "$t"
	return $ok
}

need gcc-avr       have_cmd avr-gcc
need binutils-avr  have_cmd avr-objcopy
need avr-libc      have_file /usr/lib/avr/include/avr/io.h
need simavr        have_cmd simavr
need libsimavr-dev have_file /usr/include/simavr/sim_avr.h
need libelf-dev    have_file /usr/include/libelf.h
if [ "${1:-}" = "--with-fuzz" ]; then
	need clang     have_cmd clang
	need cppcheck  have_cmd cppcheck
	need fuzzylite have_cmd fuzzylite
	# libFuzzer's runtime is a package of its own on newer Debian releases.
	if command -v clang >/dev/null 2>&1 && ! fuzzer_runtime_ok; then
		v=$(clang --version | sed -n 's/.*clang version \([0-9]*\).*/\1/p' | head -n 1)
		missing="$missing libclang-rt-${v:-14}-dev"
	fi
fi

# --with-maps (anywhere on the line): libpng, which the simulator's map reader uses for PNG
# occupancy grids (sim/world/world_map.c).
case " $* " in *" --with-maps "*) need libpng-dev have_file /usr/include/png.h ;; esac

# avrdude: only the targets that talk to a programmer (and make test's flash check) need it.
with_avrdude=0
for arg in "$@"; do [ "$arg" = "--with-avrdude" ] && with_avrdude=1; done
if [ $with_avrdude -eq 1 ]; then
	need avrdude   have_cmd avrdude
fi

# clang-format: make format and make test's format check (tools/format-check.sh). The style
# is pinned to clang-format 14 (Debian bookworm's); another major version is named here and
# by the check (which then skips), not installed over.
case " $* " in *" --with-format "*)
	need clang-format have_cmd clang-format
	cf_major=$(clang-format --version 2>/dev/null | sed -n 's/.*clang-format version \([0-9]*\).*/\1/p')
	if [ -z "${CLANG_FORMAT:-}" ] && [ -n "$cf_major" ] && [ "$cf_major" != 14 ] &&
	   ! command -v clang-format-14 >/dev/null 2>&1; then
		echo "deps: clang-format $cf_major found, the code style needs 14: make test skips its check, make format refuses" >&2
	fi ;;
esac

# The desk's tools, each its own group, optional.
optional=""
want() { # want PACKAGE TEST...
	pkg=$1; shift
	if ! "$@" >/dev/null 2>&1; then optional="$optional $pkg"; fi
}
case " $* " in *" --with-gdb "*)
	want gdb-avr have_cmd avr-gdb ;;
esac
case " $* " in *" --with-browser "*)
	want chromium   have_cmd chromium
	want libpng-dev have_file /usr/include/png.h ;;
esac
optional_skipped() { # WHY
	echo "deps: not installed ($1):$optional; the tests that need them skip" >&2
	exit 0
}
[ -z "$missing" ] && [ -z "$optional" ] && exit 0
if [ -z "$missing" ] && ! command -v apt-get >/dev/null 2>&1; then
	optional_skipped "no apt-get; install avr-gdb, chromium and libpng by hand to run them"
fi

[ -n "$missing" ] && echo "deps: missing packages:$missing"
if ! command -v apt-get >/dev/null 2>&1; then
	cat >&2 <<EOF
deps: this is not a Debian-style system (no apt-get). Install these by hand:
      avr-gcc (5.4 or later), avr-libc, avr-binutils, simavr 1.6 with its headers
      and static library (libsimavr), libelf with headers$( [ "${1:-}" = "--with-fuzz" ] && echo ", clang, cppcheck, fuzzylite 6")$(
      case " $* " in *" --with-maps "*) echo ", libpng with headers" ;; esac)$( [ $with_avrdude -eq 1 ] && echo ", avrdude (7.1 or later)")$(
      case " $* " in *" --with-format "*) echo ", clang-format 14 (Fedora: clang-tools-extra, Homebrew: llvm@14, Arch: clang14)" ;; esac)
      then run make again.
EOF
	exit 1
fi

sudo=""
if [ "$(id -u)" -ne 0 ]; then
	if command -v sudo >/dev/null 2>&1; then sudo="sudo"; else
		[ -z "$missing" ] && optional_skipped "not root and no sudo"
		echo "deps: not root and no sudo: run as root: apt-get install$missing" >&2
		exit 1
	fi
fi
echo "deps: $sudo apt-get update && $sudo apt-get install -y$missing$optional"
$sudo env DEBIAN_FRONTEND=noninteractive apt-get update -q
# shellcheck disable=SC2086  # the package list is meant to split
[ -z "$missing" ] || $sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -q $missing
# shellcheck disable=SC2086
if [ -n "$optional" ] && ! $sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -q $optional; then
	optional_skipped "apt-get install failed"
fi
