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
echo "cppcheck: AVR configuration (src, firmware, test firmwares)"
avr_files=$(find src firmware test/sim -name '*.c' ! -path 'test/sim/*/harness*.c' | sort)
# shellcheck disable=SC2086
cppcheck $common -D__AVR__ -D__AVR_ATmega128__ -DF_CPU=16000000UL -Ifirmware $avr_files || status=1
echo "cppcheck: AVR configuration of the Arduino Mega 2560 (its board file: drivers, firmware)"
# shellcheck disable=SC2086
cppcheck $common -D__AVR__ -D__AVR_ATmega2560__ -DF_CPU=16000000UL -Ifirmware src/*/*_avr.c firmware/*.c || status=1
echo "cppcheck: host configuration (portable src, sim, tools, test)"
# The drivers (*_avr.c) and firmware/ exist only for the AVR: checked above.
host_files=$(find src sim tools test -name '*.c' ! -name '*_avr.c' ! -path 'test/sim/*/fw*.c' | sort)
# shellcheck disable=SC2086
cppcheck $common -Isim -Itest/lib -Itest/host $host_files || status=1
if [ $status -eq 0 ]; then
	echo "ok   cppcheck clean"
	echo "summary: 1 passed, 0 failed"
else
	echo "FAIL cppcheck reported findings"
	echo "summary: 0 passed, 1 failed"
fi
exit $status
