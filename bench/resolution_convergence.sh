#!/usr/bin/env bash
# Strain against resolution (issue 12): the same physical two particles (radius 1, centre
# distance 1.671, eps = 4 dx, Gibbs-Thomson start) at R = 10 / 20 / 40 voxels (dx = 0.1 / 0.05
# / 0.025), t = 0.02, for DO, MDi and ADV-mu with the default GB measure, and MDi / ADV-mu with
# the GB core only (-gb_vapour_max 0); and, as series *_eps04, the same at the fixed physical
# eps = 0.4 (eps = 4/8/16 dx): the grid's own convergence. Prints the tables
# (python/convergence_table.py resolution).
#   bench/resolution_convergence.sh [OUTDIR] [LEVELS]
#   (default out/resolution, LEVELS "10 20 40"; the R = 40 runs take 5-15 min each on 2 cores)
# PFS_SERIES overrides the series: "name:options;name:options" (options space-separated).
set -euo pipefail
cd "$(dirname "$0")/.."
exe="${PFS_EXE:-build/pfsinter}"
out="${1:-out/resolution}"
levels="${2:-10 20 40}"
series="${PFS_SERIES:-do:-model do;mdi:-model mdi;advmu:-model advmu;mdi_core:-model mdi -gb_vapour_max 0;advmu_core:-model advmu -gb_vapour_max 0;do_eps04:-model do;mdi_eps04:-model mdi;advmu_eps04:-model advmu}"
mkdir -p "$out"
IFS=';' read -ra list <<<"$series"
for R in $levels; do
  dx=$(awk "BEGIN{print 1.0/$R}")
  dist=$(awk "BEGIN{print 16.71*$R/10}")
  for item in "${list[@]}"; do
    name=${item%%:*}
    read -ra opts <<<"${item#*:}"
    run="$out/${name}_R$R"
    eps_cells=4
    case $name in *_eps04) eps_cells=$(awk "BEGIN{print 0.4*$R}") ;; esac
    [ -f "$run/done" ] && continue
    rm -rf "$run"
    if nice -n 5 "$exe" -radius "$R" -dx "$dx" -distance "$dist" -eps_cells "$eps_cells" -ts_max_time 0.02 \
         -output "$run" -output_interval 1000000 -monitor_interval 1000000 "${opts[@]}" \
         > "$run.log" 2>&1; then
      touch "$run/done"
    fi
    echo "$name R=$R: $(tail -1 "$run.log")"
  done
done
names=()
for item in "${list[@]}"; do names+=("${item%%:*}"); done
/usr/bin/python3 python/convergence_table.py resolution "$out" "${names[@]}"
