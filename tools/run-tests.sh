#!/bin/sh
# Runs every test binary given on the command line and ends with the total line
# "N passed, N failed" (tests, summed over all binaries).
#
# A simavr harness BUILD/sim/test_NAME is given its firmware: BUILD/avr/test_NAME.elf when
# the test has one, else the robot's own BUILD/avr/robot.elf, BUILD being the binary's own
# (each board builds in its own: build/, build/mega2560/). A binary that crashes or prints
# no summary counts as one failed test. Each binary's output is kept in BUILD/test-logs/.
set -u
first_build=$(dirname "$(dirname "${1:-build/x/y}")") # the tools' logs go there
total_pass=0
total_fail=0
status=0

for bin in "$@"; do
	name=$(basename "$bin")
	build=$(dirname "$(dirname "$bin")") # BUILD, from the binary's path (tools/*.sh: build)
	case "$bin" in tools/*) build=$first_build;; esac
	mkdir -p "$build/test-logs"
	log="$build/test-logs/$name.log"
	board=""
	case "$build" in */mega2560) board=" [mega2560]";; esac
	start=$(date +%s)
	case "$bin" in
	*/sim/test_*)
		elf="$build/avr/${name}.elf"
		[ -f "$elf" ] || elf="$build/avr/robot.elf"
		"$bin" "$elf" >"$log" 2>&1
		rc=$? ;;
	*/fuzz/fuzz_*)
		tools/run-fuzz.sh "$bin" "${FUZZ_SECONDS:-10}" >"$log" 2>&1
		rc=$? ;;
	*)
		"$bin" >"$log" 2>&1
		rc=$? ;;
	esac
	secs=$(( $(date +%s) - start ))
	summary=$(grep -E '^summary: [0-9]+ passed, [0-9]+ failed' "$log" | tail -n 1)
	if [ -z "$summary" ]; then
		echo "FAIL $name$board: exit $rc without a summary (see $log)"
		tail -n 5 "$log" | sed 's/^/     /'
		total_fail=$((total_fail + 1))
		status=1
		continue
	fi
	p=$(echo "$summary" | sed -E 's/^summary: ([0-9]+) passed, ([0-9]+) failed.*/\1/')
	f=$(echo "$summary" | sed -E 's/^summary: ([0-9]+) passed, ([0-9]+) failed.*/\2/')
	total_pass=$((total_pass + p))
	total_fail=$((total_fail + f))
	if [ "$f" -ne 0 ] || [ "$rc" -ne 0 ]; then
		status=1
		echo "FAIL $name$board: $p passed, $f failed, exit $rc (${secs}s)"
		grep -E '^(FAIL|  )' "$log" | head -n 30 | sed 's/^/     /'
		# A non-zero exit with every test passed is still a failure of the binary.
		[ "$f" -eq 0 ] && total_fail=$((total_fail + 1))
	else
		echo "ok   $name$board: $p passed (${secs}s)"
	fi
done

echo "$total_pass passed, $total_fail failed"
exit $status
