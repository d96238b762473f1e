#!/bin/sh
# Runs one libFuzzer target for a bounded time from its seed corpus and reports in the
# testlib format ("summary: 1 passed, 0 failed"), so that make test counts it as a test.
# Usage: tools/run-fuzz.sh build/fuzz/fuzz_NAME SECONDS
# A crash leaves its reproducer in build/fuzz/crashes/; run the target on that file to
# reproduce it.
set -u
bin=$1
secs=${2:-10}
name=$(basename "$bin")
dir=$(dirname "$bin")
corpus="$dir/corpus/$name"
crashes="$dir/crashes"
mkdir -p "$corpus" "$crashes"
[ -d "test/fuzz/corpus/$name" ] && cp -n test/fuzz/corpus/"$name"/* "$corpus"/ 2>/dev/null
"$bin" -max_total_time="$secs" -timeout=5 -rss_limit_mb=1024 -print_final_stats=1 \
       -artifact_prefix="$crashes/$name-" "$corpus" 2>&1
rc=$?
if [ $rc -eq 0 ]; then
	echo "ok   $name (${secs}s of fuzzing, no crash, no sanitizer report)"
	echo "summary: 1 passed, 0 failed"
else
	echo "FAIL $name: the fuzzer found a failing input (exit $rc), see $crashes/"
	echo "summary: 0 passed, 1 failed"
fi
exit $rc
