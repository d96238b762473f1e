#!/bin/sh
# The benchmark's generated worlds: PER_LEVEL seeded worlds at each of worldgen's levels 1-3
# (seed LEVEL*1000 + 1 .. LEVEL*1000 + PER_LEVEL), written once into DIR as
# L<level>_s<seed>.world (kept between runs); prints their paths, one a line.
#
#   tools/gen-worlds.sh WORLDGEN DIR PER_LEVEL
set -eu
worldgen=$1
dir=$2
per_level=$3
mkdir -p "$dir"
for level in 1 2 3; do
	s=1
	while [ "$s" -le "$per_level" ]; do
		seed=$((level * 1000 + s))
		f="$dir/L${level}_s${seed}.world"
		[ -f "$f" ] || "$worldgen" "$seed" "$level" "$f" >/dev/null
		echo "$f"
		s=$((s + 1))
	done
done
