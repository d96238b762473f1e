#!/bin/sh
# bench_run.sh ROBOTSIM ELF PROFILE TIMEOUT_S WORLD OFFSET IMAGE COPY OPTIONS: one run of the
# benchmark's, as tools/bench.sh and tools/bench_levels.sh make every one of theirs (the
# second reuses the first's runs, so they must be made alike): the firmware ELF on WORLD in
# PROFILE, 1 cm of noise and 2 % dropouts, the noise seed the world's (world_seed.sh) plus
# OFFSET, TIMEOUT_S simulated seconds, OPTIONS more robotsim options (one string, split at
# spaces; "" for none). IMAGE, when not "", is a calibration image copied to COPY for the
# run (--eeprom COPY: the run starts from the calibrated robot and its saves stay in COPY).
# Prints the run's line: NAME+OFFSET (NAME the world's file name without .world), robotsim's
# summary line, and last_event=EVENT from its stats (the firmware's last ev=, "none").
set -u
robotsim=$1 elf=$2 profile=$3 timeout_s=$4 world=$5 offset=$6 image=$7 copy=$8 opts=$9
seed=$(($("$(dirname "$0")/world_seed.sh" "$world") + offset))
ee=""
if [ -n "$image" ]; then
	cp "$image" "$copy"
	ee="--eeprom $copy"
fi
# shellcheck disable=SC2086 # ee and opts are words for robotsim
run=$("$robotsim" --firmware "$elf" --profile "$profile" $ee $opts --noise 1 --dropout 0.02 \
	--seed "$seed" --timeout "$timeout_s" "$world" 2>/dev/null)
ev=$(echo "$run" | sed -n "s/^stats:.* last_event=\([a-z]*\).*/\1/p")
echo "$(basename "$world" .world)+$offset $(echo "$run" | tail -n 1) last_event=$ev"
