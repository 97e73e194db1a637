#!/bin/sh
# Scaled-down size study (issue 6; the paper's Fig. of density over time for packing sizes):
# MDi and ADV-mu on the 51, 102 and 212 packings of data/packings at radius 6 voxels with eps = 3 cells
# (the paper's R/eps = 2 at 8/4), to a common end time: the MDi runs one after the other on
# one core, the ADV-mu runs on the other.
#   bench/size_study.sh OUT_DIR [T_END] [PFSINTER]
# Each run writes OUT_DIR/<n>_<model>/ (timeseries.csv every 25 steps: density, grains,
# contacts, coordination; grains.csv; fields at the start and the end; a checkpoint every 200
# steps, so a run can be continued to a later time with -restart) and a .log.
# python/plot_size_study.py OUT_DIR makes the figures of docs/validation.md. MDi runs with
# emission allowed (-absorb_only false, the default before issue 12), as documented there.
set -eu
out=${1:?usage: bench/size_study.sh OUT_DIR [T_END] [PFSINTER]}
t_end=${2:-0.005}
here=$(cd "$(dirname "$0")/.." && pwd)
exe=${3:-$here/build/pfsinter}
packs=${PFS_PACKINGS:-$here/data/packings}
mkdir -p "$out"
run() {  # n model
  "$exe" -scene packing -packing "$packs/$1particles.cloud" -radius 6 -eps_cells 3 -model "$2" \
    $([ "$2" = mdi ] && echo -absorb_only false) -ts_max_time "$t_end" -series_interval 25 -output_interval 1000000 -monitor_interval 100 \
    -coord_margin 1 -checkpoint_interval 200 -output "$out/$1_$2" -output_clear > "$out/$1_$2.log" 2>&1 || echo "run $1 $2 failed (see $out/$1_$2.log)"
}
for model in mdi advmu; do
  (for n in 212 102 51; do run "$n" "$model"; done) &
done
wait
echo "size study done: $out"
