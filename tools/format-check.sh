#!/bin/sh
# The C style check, counted as one test by make test: every C and header file of include/,
# firmware/, src/, sim/, tools/ and test/ must be exactly what clang-format makes of it with
# the repository's .clang-format. A file that differs fails the check, named with its first
# differing lines; `make format` rewrites the files in place.
#
# Usage: tools/format-check.sh          check (make test)
#        tools/format-check.sh --fix    rewrite the files in place (make format)
# CLANG_FORMAT=path picks the binary; by default clang-format-14, else clang-format.
#
# The style is pinned to clang-format 14 (Debian bookworm's): other major versions format
# some constructs differently, so with another version the check says so and skips (it
# would otherwise report lines that are fine), and --fix refuses.
set -u
cd "$(dirname "$0")/.."
want_major=14
fix=0
case "${1:-}" in
--fix) fix=1 ;;
"") ;;
*) echo "usage: tools/format-check.sh [--fix]" >&2; exit 2 ;;
esac

if [ -z "${CLANG_FORMAT:-}" ]; then
	if command -v clang-format-$want_major >/dev/null 2>&1; then
		CLANG_FORMAT=clang-format-$want_major
	else
		CLANG_FORMAT=clang-format
	fi
fi
if ! command -v "$CLANG_FORMAT" >/dev/null 2>&1; then
	echo "FAIL format: $CLANG_FORMAT not found: run tools/ensure-deps.sh --with-format (Debian package clang-format)"
	echo "summary: 0 passed, 1 failed"
	exit 1
fi
version=$("$CLANG_FORMAT" --version 2>/dev/null)
major=$(echo "$version" | sed -n 's/.*clang-format version \([0-9][0-9]*\).*/\1/p' | head -n 1)
if [ "$major" != "$want_major" ]; then
	msg="the style is pinned to clang-format $want_major and $CLANG_FORMAT is ${major:-of an unknown version} ($version)"
	if [ $fix -eq 1 ]; then
		echo "format: $msg: not rewriting anything; install clang-format $want_major (or set CLANG_FORMAT=path)" >&2
		exit 1
	fi
	echo "SKIP format: $msg: install clang-format $want_major (or set CLANG_FORMAT=path) to check"
	echo "summary: 0 passed, 0 failed"
	exit 0
fi

# The files: C sources and headers of the project's own directories (build/ and fetched
# code live elsewhere); assembly (.S) is not clang-format's.
files=$(find include firmware src sim tools test -type f \( -name '*.c' -o -name '*.h' \) | LC_ALL=C sort)

if [ $fix -eq 1 ]; then
	# shellcheck disable=SC2086  # the file list is meant to split (no spaces in the paths)
	echo $files | xargs -n 25 "$CLANG_FORMAT" --style=file -i || exit 1
	echo "format: $(echo "$files" | wc -l) files formatted with $CLANG_FORMAT ($major)"
	exit 0
fi

# One clang-format run over every file finds the ones that differ (its warnings name them);
# each of those is then formatted apart to show its first difference.
# shellcheck disable=SC2086
if ! out=$(echo $files | xargs "$CLANG_FORMAT" --style=file --dry-run 2>&1); then
	echo "FAIL format: $CLANG_FORMAT could not read the files or .clang-format:"
	echo "$out" | head -n 10 | sed 's/^/  /'
	echo "summary: 0 passed, 1 failed"
	exit 1
fi
differ=$(echo "$out" | sed -n 's/^\([^:]*\):[0-9]*:[0-9]*: warning: code should be clang-formatted.*/\1/p' | uniq)
tmp=$(mktemp) || exit 1
trap 'rm -f "$tmp"' EXIT
bad=0
report=""
for f in $differ; do
	"$CLANG_FORMAT" --style=file "$f" >"$tmp" 2>/dev/null
	cmp -s "$f" "$tmp" && continue
	bad=$((bad + 1))
	# The first differing hunk: the file's lines (-) and what the style makes of them (+).
	first=$(diff -U0 "$f" "$tmp" | sed -n 's/^@@ -\([0-9]*\).*/\1/p' | head -n 1)
	hunk=$(diff -U0 "$f" "$tmp" | awk 'NR <= 2 { next } /^@@/ { if (seen) exit; seen = 1; next } { print }' | head -n 8)
	report="$report$(printf 'FAIL %s: not formatted (first difference at line %s):' "$f" "$first")
$(echo "$hunk" | sed 's/^/  /')
"
done

n=$(echo "$files" | wc -l)
if [ $bad -eq 0 ]; then
	echo "ok   format: $n files follow .clang-format ($CLANG_FORMAT $major)"
	echo "summary: 1 passed, 0 failed"
	exit 0
fi
echo "FAIL format: $bad of $n files do not follow .clang-format: run \`make format\` (rewrites them in place), then review and commit"
printf '%s' "$report"
echo "summary: 0 passed, 1 failed"
exit 1
