#!/bin/sh
# world_seed.sh WORLD: the noise seed of a world's runs, for the bench and the fault matrix:
# the digits of a name ending in _s and digits (a generated world, L3_s3008.world: 3008),
# else 1 (a scenario world: cul_de_sac.world has no seed, "ac" is not one).
seed=$(basename "$1" .world | sed -n 's/.*_s\([0-9][0-9]*\)$/\1/p')
echo "${seed:-1}"
