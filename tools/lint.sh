#!/bin/sh
# Static checks, counted as one test by make test: cppcheck over the AVR configuration
# (firmware and drivers, as avr-gcc sees them) and over the host configuration (portable
# logic, simulator, tools, tests). Any finding fails. The compilers' -Wall -Wextra -Werror
# run on every build already.
set -u
cd "$(dirname "$0")/.."
common="--quiet --enable=warning,performance,portability --error-exitcode=1 --inline-suppr
        --suppress=missingIncludeSystem --std=c99 -Iinclude"
status=0
echo "cppcheck: AVR configuration (src, firmware)"
# shellcheck disable=SC2086
cppcheck $common -D__AVR__ -D__AVR_ATmega128__ -DF_CPU=16000000UL src firmware || status=1
echo "cppcheck: host configuration (src, sim, tools, test)"
# shellcheck disable=SC2086
cppcheck $common -Isim -Itest/host src sim tools test || status=1
if [ $status -eq 0 ]; then
	echo "ok   cppcheck clean"
	echo "summary: 1 passed, 0 failed"
else
	echo "FAIL cppcheck reported findings"
	echo "summary: 0 passed, 1 failed"
fi
exit $status
