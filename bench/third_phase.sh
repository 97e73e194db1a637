#!/bin/sh
# Third-phase stability (docs/validation.md): how many grains come to share the cells of the
# free surfaces, for a range of the triple term γ_t (-gamma_triple).
#   bench/third_phase.sh OUT_DIR [BUILD_DIR]
# - A generated monodisperse 30-grain packing (pfsinter-pack -n 30 -seed 1) at R = 6 voxels,
#   MDi, 300 steps: phases_max and minor_fraction of the time series every 50 steps, density
#   and free energy, wall time.
# - The default two particles (2D, R = 10 voxels), MDi to t = 0.02: strain and phases_max.
# The bound of the start-up note (third_phase.hpp) is read from the logs. GAMMAS="..." sets
# the γ_t values (default 10 12 15 20 40), RADIUS the packing's (default 6), STEPS its steps
# (default 300; series rows every STEPS/6), TWO_PARTICLE=0 leaves the two particles out,
# EXTRA="..." adds options to every run (e.g. EXTRA="-chem_share presence"); two
# runs at a time, about 15 min on 2 cores with the defaults.
# /usr/bin/python3 python/third_phase_table.py OUT_DIR prints the table.
set -eu
out=${1:?usage: bench/third_phase.sh OUT_DIR [BUILD_DIR]}
here=$(cd "$(dirname "$0")/.." && pwd)
build=${2:-$here/build}
gammas=${GAMMAS:-10 12 15 20 40}
radius=${RADIUS:-6}
steps=${STEPS:-300}
mkdir -p "$out"
cloud="$out/mono_30.cloud"
[ -f "$cloud" ] || "$build/pfsinter-pack" -n 30 -seed 1 -output "$cloud" > "$out/pack.log"
run() {  # name options...
  name=$1; shift
  if grep -q "output in" "$out/$name.log" 2>/dev/null; then return 0; fi
  "$build/pfsinter" "$@" -output "$out/$name" -output_clear > "$out/$name.log" 2>&1 ||
    echo "run $name failed (see $out/$name.log)"
}
for gt in $gammas; do
  run "packing_g$gt" -scene packing -packing "$cloud" -radius "$radius" -model mdi \
    -ts_max_steps "$steps" -series_interval $((steps / 6)) -output_interval 100000 -gamma_triple "$gt" ${EXTRA:-} &
  [ "${TWO_PARTICLE:-1}" = 0 ] ||
    run "two_particle_g$gt" -model mdi -ts_max_time 0.02 -output_interval 100000 -gamma_triple "$gt" ${EXTRA:-} &
  wait
done
/usr/bin/python3 "$here/python/third_phase_table.py" "$out"
