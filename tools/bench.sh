#!/bin/sh
# make bench: the figures that say how good the robot is, as key=value lines (README: benchmarks), and
# a markdown report in BUILD/bench/report.md.
#
#   tools/bench.sh BUILD [WORLDS_PER_LEVEL]
#
# - fuzzy engine: cycles per inference on the simulated ATmega128 (make bench-fuzzy)
# - firmware: flash and static RAM (avr-size), stack peak and CPU load over a closed-loop
#   run of the demo world (robotsim's painted stack and awake cycles)
# - navigation: WORLDS_PER_LEVEL (default 34, so 102 worlds) seeded random worlds at each of
#   the generator's three levels, noise on (1 cm, 2 % dropouts), run by each controller's
#   firmware: fuzzy (robot.elf) and the artificial potential field baseline
#   (robot_apf.elf, when built). Runs use both cores.
# - faults: the fault matrix (tools/fault-matrix.sh) in real and harsh, by default 5 worlds
#   per cell (FAULT_WORLDS_PER_CELL; FAULT_MATRIX_FULL=1: all of it)
# - infrared: every navigation figure of the fuzzy controller again without its rangers
#   (robotsim --ir off: a sonar-only robot), keys fuzzy_sonar_only_*
# - growth: simulation speed and planning time on generated fields of 10 .. 10,000 obstacles
# - level 9: BENCH_MOVER_WORLDS (default 30) generated worlds with 1-5 movers, the same
#   figures per controller and profile, hit_while_stopped apart from collisions
# - physics: every closed-loop figure twice, in robotsim's `real` profile (the default: the
#   keys without a suffix) and in `ideal` (the same keys ending in _ideal); the navigation
#   over random worlds also in `harsh` (keys ending in _harsh, robot 1 calibrated in harsh).
# - timeouts: *_nav_odometry_miss_pct counts the timed-out runs whose firmware said it had
#   reached the goal (robotsim's last_event=reached): its odometry put it there, the truth
#   was outside the tolerance.
# - calibration: in `real` the robot is robot seed 1 calibrated as a builder would (make
#   calibrate's BUILD/calib/robot-1-real.eep, a copy for each run); the navigation figures
#   again with the robot out of the box, keys ending in _uncalibrated (what calibration
#   changes). `ideal`'s robot has the nominal geometry: nothing to calibrate.
set -eu
build=${1:-build}
per_level=${2:-34}
# jobs, timeout_s, out, robotsim, worldgen, runs_awk
# shellcheck source=tools/lib/bench_env.sh
. "$(dirname "$0")/lib/bench_env.sh"
calibrated="$build/calib/robot-1-real.eep"
[ -f "$calibrated" ] || { echo "bench: no $calibrated (make calibrate builds it)" >&2; exit 1; }
mkdir -p "$out/eeprom"

# ---- firmware size and the demo run's stack and load
# The board's MCU (the Makefile passes MCU: atmega128, or atmega2560 with BOARD=mega2560).
size_line=$(avr-size -C --mcu="${MCU:-atmega128}" "$build/avr/robot.elf")
flash=$(echo "$size_line" | sed -n 's/^Program: *\([0-9]*\).*/\1/p')
ram=$(echo "$size_line" | sed -n 's/^Data: *\([0-9]*\).*/\1/p')
echo "flash_bytes=$flash"
echo "ram_bytes=$ram"
demo_stats() { # PROFILE [EEPROM]
	ee=""
	if [ -n "${2:-}" ]; then cp "$2" "$out/eeprom/demo.eep"; ee="--eeprom $out/eeprom/demo.eep"; fi
	# shellcheck disable=SC2086 # ee is empty or two words
	"$robotsim" --firmware "$build/avr/robot.elf" --profile "$1" $ee worlds/demo.world 2>/dev/null | grep '^stats:' || true
}
stats=$(demo_stats real "$calibrated")
stats_ideal=$(demo_stats ideal)
kv() { echo "$stats" | tr ' ' '\n' | sed -n "s/^$1=//p"; }
kvi() { echo "$stats_ideal" | tr ' ' '\n' | sed -n "s/^$1=//p"; }
echo "stack_peak_bytes=$(kv stack_peak_bytes)"
echo "cpu_load_pct=$(kv cpu_load_pct)"
echo "sim_speed_x=$(kv speed_x)"
echo "stack_peak_bytes_ideal=$(kvi stack_peak_bytes)"
echo "cpu_load_pct_ideal=$(kvi cpu_load_pct)"
echo "sim_speed_x_ideal=$(kvi speed_x)"

# ---- CPU share per task over the demo run in real (robotsim --cpu-tasks counts every
# instruction's cycles where it ran; sim/cpu_tasks.h says which functions make each task). The
# same run as the one above, cycle for cycle, made again because stepping one instruction at
# a time is slower and the figures above include the simulation speed.
cp "$calibrated" "$out/eeprom/tasks.eep"
tasks=$("$robotsim" --firmware "$build/avr/robot.elf" --eeprom "$out/eeprom/tasks.eep" --cpu-tasks \
	worlds/demo.world 2>/dev/null | grep '^cpu_tasks:' || true)
for kvt in $(echo "$tasks" | tr ' ' '\n' | grep '_pct='); do
	echo "cpu_task_$kvt"
done

# ---- navigation over random worlds
i=$(tools/gen-worlds.sh "$worldgen" "$out/worlds" "$per_level" | wc -l)

# summarise PREFIX SUFFIX RUNS [hits]: the navigation keys of a file of runs (a world's name,
# then robotsim's summary line; tools/lib/runs.awk counts them). With "hits",
# hit_while_stopped is counted apart (movers); without, it counts with the timeouts and other
# ends.
summarise() {
	awk -v p="$1" -v s="$2" -v hits="${4:+apart}" "$runs_awk"'
		{ runs_count(hits) }
		END { runs_keys(p "_nav_", s, nw, ok, hits, 1) }' "$3"
}

run_controller() { # NAME ELF PROFILE [EEPROM [ROBOTSIM OPTIONS...]]: keys NAME_nav_*, ending _ideal in ideal and
	# _uncalibrated in real without EEPROM (each run gets its own copy of EEPROM)
	name=$1
	elf=$2
	profile=$3
	eeprom=${4:-}
	[ $# -ge 4 ] && shift 4 || shift $#
	suffix=""
	[ "$profile" = real ] || suffix="_$profile"
	[ "$profile" != real ] || [ -n "$eeprom" ] || suffix="_uncalibrated"
	runs="$out/runs/$name$suffix.txt"
	: >"$runs"
	for f in "$out"/worlds/*.world; do
		echo "$f"
	done | xargs -P "$jobs" -I{} sh -c '
		w={}
		for off in $8; do
			tools/lib/bench_run.sh "$0" "$1" "$3" "$2" "$w" "$off" "$4" \
				"$5/$(basename "$w" .world)-$6.eep" "$7"
		done' "$robotsim" "$elf" "$timeout_s" "$profile" "$eeprom" "$out/eeprom" \
		"$name" "$*" "$noise_offsets" >>"$runs"
	summarise "$name" "$suffix" "$runs"
}

# The noise seeds of each world's runs, as offsets from the world's seed: one (0) by default;
# the infrared comparison (fuzzy against fuzzy_sonar_only in real and harsh) runs each world
# with BENCH_IR_NOISE_OFFSETS, three by default, because one world's outcome swings with the
# noise (two runs of a level 3 world that differ only in the noise seed end differently, one
# reaching and one not, about one time in three), and a difference of a few worlds in 102 is
# that swing, not the rangers.
noise_offsets=0
ir_noise_offsets=${BENCH_IR_NOISE_OFFSETS:-"0 100 200"}
calibrated_harsh="$build/calib/robot-1-harsh.eep"
[ -f "$calibrated_harsh" ] || { echo "bench: no $calibrated_harsh (make calibrate PROFILE=harsh builds it)" >&2; exit 1; }
for variant in real ideal harsh uncalibrated; do
	profile=$variant
	sfx="_$variant"
	ee=""
	case $variant in
	real) sfx=""; ee=$calibrated ;;
	harsh) ee=$calibrated_harsh ;;
	uncalibrated) profile=real ;;
	esac
	case $variant in real | harsh) noise_offsets=$ir_noise_offsets ;; esac
	run_controller fuzzy "$build/avr/robot.elf" "$profile" "$ee" | tee "$out/fuzzy$sfx.txt"
	# infrared: the same figures without the rangers (a sonar-only robot)
	[ "$variant" = uncalibrated ] ||
		run_controller fuzzy_sonar_only "$build/avr/robot.elf" "$profile" "$ee" --ir off |
		tee "$out/fuzzy_sonar_only$sfx.txt"
	noise_offsets=0
	# The baseline firmware is built from the same sources with NAV_CONTROLLER_APF; it counts
	# only once the potential-field law is in it (its functions are named nav_apf_*).
	if [ -f "$build/avr/robot_apf.elf" ] && avr-nm "$build/avr/robot_apf.elf" | grep -q ' nav_apf_'; then
		run_controller apf "$build/avr/robot_apf.elf" "$profile" "$ee" | tee "$out/apf$sfx.txt"
	fi
done

# ---- per level 1-8 in real (tools/bench_levels.sh): traps, mazes and no-path worlds too;
# levels 1-3 reuse the runs above. BENCH_LEVEL_WORLDS worlds per level (default 30), each
# once per noise seed of BENCH_LEVEL_NOISE_OFFSETS (default "0 100 200").
level_worlds=${BENCH_LEVEL_WORLDS:-30}
level_start=$(date +%s)
export BENCH_LEVEL_EEPROM="$calibrated"   # the calibrated robot, as the runs above
tools/bench_levels.sh "$build" fuzzy "$build/avr/robot.elf" "$level_worlds" | tee "$out/levels_fuzzy.txt"
# the same without the infrared rangers (levels 1-3 reuse fuzzy_sonar_only's runs above)
BENCH_LEVEL_OPTS="--ir off" tools/bench_levels.sh "$build" fuzzy_sonar_only "$build/avr/robot.elf" "$level_worlds" |
	tee "$out/levels_fuzzy_sonar_only.txt"
if [ -f "$build/avr/robot_apf.elf" ] && avr-nm "$build/avr/robot_apf.elf" | grep -q ' nav_apf_'; then
	tools/bench_levels.sh "$build" apf "$build/avr/robot_apf.elf" "$level_worlds" | tee "$out/levels_apf.txt"
fi
echo "levels_wall_s=$(($(date +%s) - level_start))"

# ---- the fault matrix: every sensor fault of tools/fault-matrix.sh, in real and harsh
# By default each of its cells runs FAULT_WORLDS_PER_CELL (5) worlds of a pool of 30
# generated worlds per level plus the scenario worlds, the cells taking turns through the
# pool (about 10 minutes on 2 cores); FAULT_MATRIX_FULL=1 runs every cell on every world of
# the pool (4,524 runs, about 50 minutes a profile on 2 cores). The robot: robot 1,
# calibrated in each profile (make calibrate).
fault_per_cell=${FAULT_WORLDS_PER_CELL:-5}
[ "${FAULT_MATRIX_FULL:-0}" = 1 ] && fault_per_cell=0
for profile in real harsh; do
	image="$build/calib/robot-1-$profile.eep"
	[ -f "$image" ] || { echo "bench: no $image (make calibrate PROFILE=$profile builds it)" >&2; exit 1; }
	FAULT_WORLDS_PER_CELL=$fault_per_cell FAULT_EEPROM=$image tools/fault-matrix.sh "$build" \
		"$build/avr/robot.elf" "$profile" 30 | tee "$out/faults_$profile.txt"
done
fault_cover="each cell on $fault_per_cell worlds of the pool (30 generated per level + worlds/), in turn"
[ "$fault_per_cell" -gt 0 ] || fault_cover="each cell on every world of the pool (30 generated per level + worlds/)"
echo "faults_worlds_per_cell=$fault_per_cell"  # 0: every world of the pool

# ---- growth: simulation speed and planning time against the size of the world
# Generated fields of N obstacles (one per square metre, sim/world/world_gen.h), run one at a
# time so that the speed is not shared with other runs: speed_x from robotsim's stats over
# BENCH_GROWTH_SIM_S simulated seconds, plan_s from worldplan (the shortest path).
growth_sizes=${BENCH_GROWTH:-"10 100 1000 10000"}
growth_sim_s=${BENCH_GROWTH_SIM_S:-60}
mkdir -p "$out/growth"
: >"$out/growth.txt"
for n in $growth_sizes; do
	f="$out/growth/F$n.world"
	[ -f "$f" ] || "$worldgen" --obstacles "$n" 1 "$f"
	plan=$("$build/sim/worldplan" "$f" || true)
	run=$("$robotsim" --firmware "$build/avr/robot.elf" --timeout "$growth_sim_s" "$f" 2>/dev/null || true)
	gkv() { echo "$1" | tr ' ' '\n' | sed -n "s/^$2=//p" | head -n 1; }
	{
		echo "growth_${n}_speed_x=$(gkv "$(echo "$run" | grep '^stats:')" speed_x)"
		echo "growth_${n}_plan_s=$(gkv "$plan" plan_s)"
		echo "growth_${n}_plan_method=$(gkv "$plan" method)"
	} | tee -a "$out/growth.txt"
done

# ---- level 9: worlds with movers (sim/world/world_gen.h), the same figures per controller
# and profile, and the contacts apart: a collision is the robot's doing (it was moving toward
# what it touched), hit_while_stopped a mover's (README). Keys level9_NAME_nav_*.
movers_worlds=${BENCH_MOVER_WORLDS:-30}
mkdir -p "$out/worlds9"
s=1
while [ "$s" -le "$movers_worlds" ]; do
	seed=$((9000 + s))
	f="$out/worlds9/L9_s$seed.world"
	[ -f "$f" ] || "$worldgen" "$seed" 9 "$f"
	s=$((s + 1))
done
run_movers() { # NAME ELF PROFILE [ROBOTSIM OPTIONS...]
	name=$1
	elf=$2
	profile=$3
	shift 3
	opts="$*"
	suffix=""
	[ "$profile" = real ] || suffix="_$profile"
	runs="$out/runs/level9_$name$suffix.txt"
	# In real robot 1 calibrated, as every other real figure (a copy of the image a run).
	eeprom=""
	[ "$profile" != real ] || eeprom="$calibrated"
	for f in "$out"/worlds9/*.world; do
		echo "$f"
	done | xargs -P "$jobs" -I{} sh -c '
		w={}
		tools/lib/bench_run.sh "$0" "$1" "$3" "$2" "$w" 0 "$5" "$6/$(basename "$w" .world)-$7.eep" "$4"' \
		"$robotsim" "$elf" "$timeout_s" "$profile" "$opts" \
		"$eeprom" "$out/eeprom" "level9_$name" >"$runs"
	summarise "level9_$name" "$suffix" "$runs" hits
}
: >"$out/level9.txt"
for profile in real ideal; do
	run_movers fuzzy "$build/avr/robot.elf" "$profile" | tee -a "$out/level9.txt"
	run_movers fuzzy_sonar_only "$build/avr/robot.elf" "$profile" --ir off | tee -a "$out/level9.txt"
	if [ -f "$build/avr/robot_apf.elf" ] && avr-nm "$build/avr/robot_apf.elf" | grep -q ' nav_apf_'; then
		run_movers apf "$build/avr/robot_apf.elf" "$profile" | tee -a "$out/level9.txt"
	fi
done

# ---- the report
{
	echo "# Benchmark report"
	echo
	echo "Generated by \`make bench\` on $(date -u +%Y-%m-%d). Worlds: $i seeded random worlds"
	echo "($per_level per level of sim/world/world_gen.c), noise 1 cm, dropouts 2 %, timeout ${timeout_s} s;"
	echo "the fuzzy controller with and without infrared in real and harsh: each world with the noise seeds"
	echo "offset by $ir_noise_offsets (runs = worlds x seeds)."
	echo
	echo "| figure | value |"
	echo "|---|---|"
	echo "| flash | $flash bytes |"
	echo "| static RAM | $ram bytes |"
	echo "| stack peak (demo run, real / ideal) | $(kv stack_peak_bytes) / $(kvi stack_peak_bytes) bytes |"
	echo "| CPU load (demo run, real / ideal) | $(kv cpu_load_pct) / $(kvi cpu_load_pct) % |"
	echo "| simulation speed (demo run, real / ideal) | $(kv speed_x) / $(kvi speed_x) x real time |"
	echo "| CPU share per task (demo run, real) | $(echo "$tasks" | sed 's/^cpu_tasks: //; s/_pct=/ /g; s/ cycles=[0-9]*//; s/\([0-9]\) /\1 %, /g') % |"
	echo
	echo "| controller | profile | runs | success % | collision % | timeout % | of which odometry miss % | path ratio | time s | min clearance cm |"
	echo "|---|---|---|---|---|---|---|---|---|---|"
	for c in fuzzy fuzzy_sonar_only apf; do
		for sfx in "" _uncalibrated _harsh _ideal; do
			[ -f "$out/$c$sfx.txt" ] || continue
			case $sfx in
			"") prof="real, calibrated" ;;
			_uncalibrated) prof="real, out of the box" ;;
			_harsh) prof="harsh, calibrated" ;;
			*) prof=ideal ;;
			esac
			g() { sed -n "s/^${c}_nav_$1$sfx=//p" "$out/$c$sfx.txt"; }
			echo "| $c | $prof | $(g runs) | $(g success_pct) | $(g collision_pct) | $(g timeout_pct) | $(g odometry_miss_pct) | $(g path_ratio_mean) | $(g time_mean_s) | $(g min_clearance_mean_cm) |"
		done
	done
	echo
	for c in fuzzy fuzzy_sonar_only apf; do
		[ -f "$out/levels_$c.md" ] || continue
		echo "Per level, $c, real profile ($level_worlds worlds a level, each once per noise seed of"
		echo "BENCH_LEVEL_NOISE_OFFSETS, \"${BENCH_LEVEL_NOISE_OFFSETS:-0 100 200}\"; level 8 has no path, success"
		echo "there is the unreachable verdict; time score: success x t_opt / clamp(t, 2 t_opt, 8 t_opt)):"
		echo
		cat "$out/levels_$c.md"
		echo
	done
	echo "Growth (generated fields, one obstacle per square metre; speed over ${growth_sim_s} simulated s):"
	echo
	echo "| obstacles | simulation speed (x real time) | planning time s | planner |"
	echo "|---|---|---|---|"
	for n in $growth_sizes; do
		gv() { sed -n "s/^growth_${n}_$1=//p" "$out/growth.txt"; }
		echo "| $n | $(gv speed_x) | $(gv plan_s) | $(gv plan_method) |"
	done
	echo
	echo "Fault matrix ($fault_cover; tools/fault-matrix.sh): runs reached / collided"
	echo "(of those, into a mover) / stopped safely / timed out / proved unreachable (rightly:"
	echo "the world has no path), per cell."
	echo
	echo "| cell | real | harsh |"
	echo "|---|---|---|"
	sed -n 's/^faults_real_\(.*\)_runs=.*/\1/p' "$out/faults_real.txt" | while read -r c; do
		fv() { sed -n "s/^faults_$1_${c}_$2=//p" "$out/faults_$1.txt"; }
		fc() { echo "$(fv "$1" runs) runs: $(fv "$1" reached) / $(fv "$1" collisions) ($(fv "$1" mover_collisions)) / $(fv "$1" stopped) / $(fv "$1" timeouts) / $(fv "$1" unreachable)"; }
		echo "| $c | $(fc real) | $(fc harsh) |"
	done
	echo
	echo "Fault-matrix collisions:"
	echo
	grep -h 'result=collision' "$out/faults/real.txt" "$out/faults/harsh.txt" |
		sed 's/^/- /' || true
	echo
	echo "Level 9, movers ($movers_worlds worlds; collision: the robot's doing, hit: a mover ran into it):"
	echo
	echo "| controller | profile | worlds | success % | collision % | hit_while_stopped % | timeout % | path ratio | time s |"
	echo "|---|---|---|---|---|---|---|---|---|"
	for c in fuzzy fuzzy_sonar_only apf; do
		for sfx in "" _ideal; do
			grep -q "^level9_${c}_nav_worlds$sfx=" "$out/level9.txt" || continue
			prof=real
			[ -z "$sfx" ] || prof=ideal
			g9() { sed -n "s/^level9_${c}_nav_$1$sfx=//p" "$out/level9.txt"; }
			echo "| $c | $prof | $(g9 worlds) | $(g9 success_pct) | $(g9 collision_pct) | $(g9 hit_while_stopped_pct) | $(g9 timeout_pct) | $(g9 path_ratio_mean) | $(g9 time_mean_s) |"
		done
	done
	echo
	echo "Runs that did not reach the goal:"
	echo
	for c in fuzzy fuzzy_sonar_only apf; do
		for sfx in "" _uncalibrated _ideal; do
			[ -f "$out/runs/$c$sfx.txt" ] || continue
			grep -v 'result=reached' "$out/runs/$c$sfx.txt" | sed "s/^/- $c${sfx:-_real}: /" || true
		done
	done
	for f in "$out"/runs/level9_*.txt; do
		[ -f "$f" ] || continue
		grep -v 'result=reached' "$f" | sed "s/^/- $(basename "$f" .txt): /" || true
	done
} >"$out/report.md"
echo "bench_report=$out/report.md"
