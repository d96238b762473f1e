#!/bin/sh
# The benchmark per level of the world generator (1-8), in robotsim's `real` profile: per
# level and controller, key=value lines and a markdown table (docs/design.md, "Supervisor").
#
#   tools/bench_levels.sh BUILD NAME ELF [WORLDS_PER_LEVEL [LEVELS]]
#
# Runs WORLDS_PER_LEVEL (default 30) seeded worlds of each level in LEVELS (default
# "1 2 3 4 5 6 7 8") with the firmware ELF, noise 1 cm and 2 % dropouts as the rest of make
# bench, both cores (BENCH_JOBS), timeout BENCH_TIMEOUT_S (120 s), each world once for each
# noise seed of BENCH_LEVEL_NOISE_OFFSETS (offsets from the world's seed, default "0 100
# 200": one world's outcome swings with the noise alone, and 30 runs a level swing by about
# 9 points from one set of seeds to the next). Runs already in BUILD/bench/runs/NAME.txt
# (tools/bench.sh's levels 1-3, same seeds and options) are reused. BENCH_LEVEL_EEPROM: a
# calibration image (make calibrate's), copied for each run (--eeprom), so that every run
# starts from the calibrated robot. BENCH_LEVEL_OPTS: more robotsim options for every run
# (e.g. "--ir off": a sonar-only robot). Prints, for each level L:
#   NAME_L<L>_worlds, _runs (worlds x noise seeds; the percentages are of runs),
#   _success_pct, _collision_pct, _timeout_pct, _odometry_miss_pct (the timeouts whose
#   firmware had stopped at the goal by its dead reckoning, ev=reached, outside the
#   tolerance), _stopped_pct, _unreachable_pct (the correct end on level 8, a failure
#   elsewhere), _path_ratio_mean, _time_mean_s (reached runs), _min_clearance_mean_cm,
#   _time_score (mean over the level's runs of success x t_opt / clamp(t, 2 t_opt,
#   8 t_opt), t_opt = shortest path / 50 cm/s; on level 8 success is the unreachable
#   verdict and the score is not defined)
# and appends the level table to BUILD/bench/levels_NAME.md.
set -eu
build=$1
name=$2
elf=$3
per_level=${4:-30}
levels=${5:-"1 2 3 4 5 6 7 8"}
# jobs, timeout_s, out, robotsim, worldgen, runs_awk: as tools/bench.sh's runs
# shellcheck source=tools/lib/bench_env.sh
. "$(dirname "$0")/lib/bench_env.sh"
offsets=${BENCH_LEVEL_NOISE_OFFSETS:-"0 100 200"}
runs="$out/runs/levels_$name.txt"
reuse="$out/runs/$name.txt"
: >"$runs"

todo="$out/runs/levels_$name.todo"
: >"$todo"
for level in $levels; do
	s=1
	while [ "$s" -le "$per_level" ]; do
		seed=$((level * 1000 + s))
		base="L${level}_s${seed}"
		f="$out/worlds/$base.world"
		[ -f "$f" ] || "$worldgen" "$seed" "$level" "$f"
		# (tools/bench.sh names a world's runs NAME+OFFSET by their noise seed's offset, as
		# here)
		for off in $offsets; do
			if [ -f "$reuse" ] && grep -q "^$base+$off " "$reuse"; then
				grep "^$base+$off " "$reuse" | head -n 1 >>"$runs"
			else
				echo "$f $off" >>"$todo"
			fi
		done
		s=$((s + 1))
	done
done
eeprom=${BENCH_LEVEL_EEPROM:-}
mkdir -p "$out/eeprom"
# shellcheck disable=SC2016 # the inner script's variables are its own
xargs -P "$jobs" -I{} sh -c '
	set -- "$@" {}; w=$6; off=$7
	tools/lib/bench_run.sh "$0" "$1" real "$2" "$w" "$off" "$3" \
		"$4/$(basename "$w" .world)+$off-levels.eep" "$5"' "$robotsim" "$elf" "$timeout_s" "$eeprom" \
	"$out/eeprom" "${BENCH_LEVEL_OPTS:-}" <"$todo" >>"$runs"
rm -f "$todo"

table="$out/levels_$name.md"
{
	echo "| level | worlds | runs | success % | collision % | timeout % | stopped % | unreachable % | path ratio | time s | time score |"
	echo "|---|---|---|---|---|---|---|---|---|---|---|"
} >"$table"
# The tally and the keys but the time score: tools/lib/runs.awk's (a mover's hit counts as a
# collision here).
for level in $levels; do
	grep "^L${level}_" "$runs" | awk -v p="$name" -v L="$level" -v tab="$table" "$runs_awk"'
		{ runs_count("collision")
		  if (L != 8 && v["result"] == "reached" && v["shortest_cm"] != "none") {
		      topt = v["shortest_cm"] / 50.0; tt = v["time_s"]
		      if (tt < 2 * topt) tt = 2 * topt
		      if (tt > 8 * topt) tt = 8 * topt
		      score += topt / tt } }
		END {
		  succ = (L == 8) ? unr : ok
		  runs_keys(sprintf("%s_L%d_", p, L), "", nw, succ, "collision", 1)
		  if (L == 8) printf "%s_L%d_time_score=none\n", p, L
		  else printf "%s_L%d_time_score=%.3f\n", p, L, n ? score / n : 0
		  printf "| %d | %d | %d | %.1f | %.1f | %.1f | %.1f | %.1f | %.3f | %.1f | %s |\n", L, nw, n,
		         n ? 100 * succ / n : 0, n ? 100 * coll / n : 0, n ? 100 * tmo / n : 0,
		         n ? 100 * stp / n : 0, n ? 100 * unr / n : 0, ok ? ratio / ok : 0,
		         ok ? t / ok : 0, L == 8 ? "-" : sprintf("%.3f", n ? score / n : 0) >>tab
		}'
done
