#!/bin/sh
# What moves the 50-grain MDi green body (issue 15): the grid (ε/Δx at a fixed physical system),
# the interface width against the particle (R/ε at a fixed grid), and the sub-cycled diffusion
# (-diffusion_substeps), each run against the R = 8, ε = 4Δx run of bench/rve_study.sh.
#   bench/rve_resolution.sh OUT_DIR [BUILD_DIR]
# CASES="R:eps_cells:dx:substeps ..." (default below): R the radius in voxels, the interface
# ε = eps_cells·dx; one physical particle radius R·dx = 0.8 throughout, so every run is the
# same green body (pfsinter-pack -n 50 -seed 1, as bench/rve_study.sh's full mode):
#   6:3:0.13333333333333333:1   ε/Δx = 3, R/ε = 2 (the reference's physics, a coarser grid)
#   8:4:0.1:1                   the reference (rve_study's 50_r8_mdi)
#   8:3:0.1:1                   R/ε = 2.67 on the reference's grid (a thinner interface)
#   8:4:0.1:4                   the reference with -diffusion_substeps 4
# To T_END (default 0.05), one core each, two at a time; resumable (-restart from a
# checkpoint). Each run writes OUT_DIR/50_r<R>_e<eps>_s<substeps>_mdi/ and a .log;
# /usr/bin/python3 python/plot_resolution_study.py OUT_DIR IMG_DIR makes the table and figures
# of docs/validation.md.
set -eu
out=${1:?usage: bench/rve_resolution.sh OUT_DIR [BUILD_DIR]}
here=$(cd "$(dirname "$0")/.." && pwd)
build=${2:-$here/build}
t_end=${T_END:-0.05}
cases=${CASES:-"6:3:0.13333333333333333:1 8:4:0.1:1 8:3:0.1:1 8:4:0.1:4"}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
mkdir -p "$out/packings"
cloud="$out/packings/mono_50.cloud"
[ -f "$cloud" ] || "$build/pfsinter-pack" -n 50 -seed 1 -output "$cloud" > "$out/packings/mono_50.log"

reached() {  # run dir: true when its last series row is at T_END
  [ -f "$1/timeseries.csv" ] &&
    tail -n 1 "$1/timeseries.csv" | awk -F, -v t="$t_end" '$2 + 0 >= t * (1 - 1e-9) { ok = 1 } END { exit !ok }'
}

run() {  # R eps dx substeps
  dir="$out/50_r$1_e$2_s$4_mdi"
  if reached "$dir"; then echo "done already: $dir"; return; fi
  if [ -f "$dir/checkpoint.latest" ]; then start="-restart $dir"; else start="-output_clear"; fi
  "$build/pfsinter" -scene packing -packing "$cloud" -radius "$1" -eps_cells "$2" -dx "$3" \
    -diffusion_substeps "$4" -model mdi -ts_max_time "$t_end" -series_interval 25 \
    -output_interval 1000000 -coord_margin 4 -monitor_interval 100 -checkpoint_interval 200 \
    -output "$dir" $start >> "$dir.log" 2>&1 || echo "run $1 $2 $3 $4 failed (see $dir.log)"
}

i=0
for c in $cases; do
  IFS=: read -r R e dx n <<EOF
$c
EOF
  run "$R" "$e" "$dx" "$n" &
  i=$((i + 1))
  [ $((i % 2)) -eq 0 ] && wait
done
wait
echo "rve resolution study (t_end $t_end) done: $out"
