# bench_env.sh: what tools/bench.sh and tools/bench_levels.sh share, sourced by each once
# $build holds BUILD. The runs' settings are set here once because bench_levels.sh reuses
# bench.sh's runs, which must have been made with the same ones: jobs, the robotsim runs at
# a time (BENCH_JOBS, default the cores), and timeout_s, the simulated seconds a run may take
# (BENCH_TIMEOUT_S, default 120). Then where the runs go ($out) and the simulator's tools, and
# runs_awk: the functions of tools/lib/runs.awk, which the scripts put ahead of their awk
# programs.
# shellcheck shell=sh
jobs=${BENCH_JOBS:-$(nproc 2>/dev/null || echo 2)}
timeout_s=${BENCH_TIMEOUT_S:-120}
out="$build/bench"
mkdir -p "$out/worlds" "$out/runs"
robotsim="$build/sim/robotsim"
worldgen="$build/sim/worldgen"
# shellcheck disable=SC2034 # used by the sourcing script
runs_awk=$(cat "$(dirname "$0")/lib/runs.awk")
