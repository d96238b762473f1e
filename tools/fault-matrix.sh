#!/bin/sh
# The fault matrix: the firmware in robotsim with every kind of sensor fault, on the
# scenario worlds and on generated worlds, counting per fault (a cell of the matrix) the runs
# that reached the goal, collided, stopped safely (result=stopped: ev=fault or ev=blocked),
# were hit by a mover while stopped (result=hit_while_stopped: the mover's doing, counted
# apart), timed out, proved the goal unreachable (result=unreachable: right on a world with no
# path, robotsim's shortest_cm=none; false_unreachable on one with a path) or ended otherwise.
# Zero collisions is the bar; reaching the goal the aim.
#
#   tools/fault-matrix.sh BUILD ELF PROFILE [WORLDS_PER_LEVEL [CELL ...]]
#
# The world pool: WORLDS_PER_LEVEL (default 30) generated worlds of each of the levels 1-3
# (tools/gen-worlds.sh, seeds LEVEL*1000 + 1 ..), then every world in worlds/. Each cell runs
# FAULT_WORLDS_PER_CELL worlds of the pool (default 0: all of it); fewer than all, cell k
# takes the pool's worlds k*N .. k*N+N-1 (wrapping), so that together the cells still
# cover the pool. CELL names (default: all) pick cells of the list below. Runs use
# BENCH_JOBS processes (default: the cores), FAULT_TIMEOUT_S simulated seconds each
# (default 120), mid-run faults start at FAULT_AT_S (default 5). FAULT_EEPROM: the robot's
# EEPROM image (e.g. make calibrate's BUILD/calib/robot-1-PROFILE.eep), a copy for each run
# (robotsim writes it back); empty (the default): the robot out of the box.
#
# Prints key=value lines, faults_PROFILE_CELL_{runs,reached,collisions,mover_collisions,
# stopped,hits,timeouts,unreachable,false_unreachable,other} per cell and
# faults_PROFILE_{runs,reached_pct,collisions,mover_collisions} over all of it
# (mover_collisions: those of the collisions in which the robot drove into a mover, a part
# of them, not apart), and keeps every run's summary in
# FAULT_OUT/PROFILE.txt (default BUILD/bench/faults; a collision's world and options are
# there to rerun it, and what it hit: with=fixed or with=mover:LINE).
#
# Cells: none; each sensor dead and stuck, from boot and from FAULT_AT_S on (mid-run);
# every pair of dead sensors; the three front ones dead; dropouts 0.1-0.3; noise 2 and 5 cm;
# both at once.
set -eu
build=$1
elf=$2
profile=$3
per_level=${4:-30}
shift 3
[ $# -gt 0 ] && shift
jobs=${BENCH_JOBS:-$(nproc 2>/dev/null || echo 2)}
timeout_s=${FAULT_TIMEOUT_S:-120}
fail_at=${FAULT_AT_S:-5}
per_cell=${FAULT_WORLDS_PER_CELL:-0}
eeprom=${FAULT_EEPROM:-}
robotsim="$build/sim/robotsim"
worldgen="$build/sim/worldgen"
out=${FAULT_OUT:-$build/bench/faults}
mkdir -p "$out/eeprom"

all_cells() {
	echo "none|"
	for i in 0 1 2 3 4; do
		echo "dead$i|--dead $i"
		echo "dead${i}_mid|--dead $i --fail-at $fail_at"
		echo "stuck$i|--stuck $i"
		echo "stuck${i}_mid|--stuck $i --fail-at $fail_at"
	done
	for i in 0 1 2 3; do
		j=$((i + 1))
		while [ "$j" -le 4 ]; do
			echo "dead$i$j|--dead $i,$j"
			j=$((j + 1))
		done
	done
	echo "dead123|--dead 1,2,3"
	echo "drop10|--dropout 0.1"
	echo "drop20|--dropout 0.2"
	echo "drop30|--dropout 0.3"
	echo "noise2|--noise 2"
	echo "noise5|--noise 5"
	echo "noise3_drop20|--noise 3 --dropout 0.2"
	echo "noise5_drop30|--noise 5 --dropout 0.3"
}

cells=$(all_cells)
if [ $# -gt 0 ]; then
	want=" $* "
	cells=$(echo "$cells" | while IFS='|' read -r name opts; do
		case "$want" in *" $name "*) echo "$name|$opts" ;; esac
	done)
fi

worlds="$(tools/gen-worlds.sh "$worldgen" "$build/bench/worlds" "$per_level") $(ls worlds/*.world)"
pool=$(echo $worlds | wc -w)
[ "$per_cell" -gt 0 ] && [ "$per_cell" -lt "$pool" ] || per_cell=$pool

runs="$out/$profile.txt"
: >"$runs"
# One job a line: CELL|OPTIONS|WORLD; the noise seed is the world's (generated) or 1.
echo "$cells" | awk -F'|' -v pool="$worlds" -v n="$per_cell" '
	BEGIN { m = split(pool, w, " ") }
	{ for (j = 0; j < n; j++) printf "%s|%s|%s\n", $1, $2, w[((NR - 1) * n + j) % m + 1] }'  | xargs -P "$jobs" -I{} sh -c '
	job="{}"; name=${job%%|*}; rest=${job#*|}; opts=${rest%%|*}; w=${rest#*|}
	world=$(basename "$w" .world); run="$5/$name-$world"; ee=""
	seed=$(tools/lib/world_seed.sh "$w")
	if [ -n "$4" ]; then cp "$4" "$run.eep"; ee="--eeprom $run.eep"; fi
	line=$(nice "$0" --firmware "$1" --profile "$2" --seed "$seed" --timeout "$3" $ee $opts "$w" 2>"$run.err" | tail -n 1)
	case "$line" in
	*result=collision*)
		# What it hit: a mover (the robot moving toward it) or a fixed obstacle.
		m=$(sed -n "s/.*the robot drove into the mover of line \([0-9]*\).*/\1/p" "$run.err" | tail -n 1)
		if [ -n "$m" ]; then line="$line with=mover:$m"; else line="$line with=fixed"; fi ;;
	*result=*) ;;
	*) line="no summary: $(tail -n 1 "$run.err")" ;;
	esac
	rm -f "$run.err" "$run.eep"
	echo "$name $world [$opts] $line"' "$robotsim" "$elf" "$profile" "$timeout_s" "$eeprom" \
	"$out/eeprom" >>"$runs"

awk -v p="$profile" '
	{ c = $1; if (!(c in n)) order[++k] = c; n[c]++; tot++
	  r = ""; for (i = 2; i <= NF; i++) if ($i ~ /^result=/) { r = substr($i, 8) }
	  if (r == "reached") { ok[c]++; okt++ }
	  else if (r == "collision") { col[c]++; colt++; if ($NF ~ /^with=mover/) { mcol[c]++; mcolt++ } }
	  else if (r == "hit_while_stopped") hit[c]++
	  else if (r == "stopped") stp[c]++
	  else if (r == "timeout") tmo[c]++
	  else if (r == "unreachable") { if ($0 ~ / shortest_cm=none /) unr[c]++; else fun[c]++ }
	  else oth[c]++ }
	END {
	  for (j = 1; j <= k; j++) { c = order[j]
	    printf "faults_%s_%s_runs=%d\n", p, c, n[c]
	    printf "faults_%s_%s_reached=%d\n", p, c, ok[c]
	    printf "faults_%s_%s_collisions=%d\n", p, c, col[c]
	    printf "faults_%s_%s_mover_collisions=%d\n", p, c, mcol[c]
	    printf "faults_%s_%s_stopped=%d\n", p, c, stp[c]
	    printf "faults_%s_%s_hits=%d\n", p, c, hit[c]
	    printf "faults_%s_%s_timeouts=%d\n", p, c, tmo[c]
	    printf "faults_%s_%s_unreachable=%d\n", p, c, unr[c]
	    printf "faults_%s_%s_false_unreachable=%d\n", p, c, fun[c]
	    printf "faults_%s_%s_other=%d\n", p, c, oth[c] }
	  printf "faults_%s_runs=%d\n", p, tot
	  printf "faults_%s_reached_pct=%.1f\n", p, tot ? 100 * okt / tot : 0
	  printf "faults_%s_collisions=%d\n", p, colt
	  printf "faults_%s_mover_collisions=%d\n", p, mcolt
	}' "$runs"
