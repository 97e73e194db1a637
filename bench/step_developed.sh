#!/bin/sh
# The step's cost once the state has developed (docs/performance.md): bench/step.sh times the
# first steps, before the grains that come to share the surface cells (docs/validation.md,
# "Third-phase stability") have formed. This runs a packing (MDi, 1 rank) for WARMUP + STEPS
# steps with a series row every STEPS steps and prints ns per cell and step over the first
# STEPS steps and over the last STEPS, with phases_max at both, for each -gamma_triple.
#   bench/step_developed.sh OUT_DIR [BUILD] [PACKING] [RADIUS]
# WARMUP (default 100), STEPS (default 25), GAMMAS (default "10 20"), EXTRA="..." options added to
# every run (e.g. EXTRA="-ghost_support 0"). Nothing else should run.
set -eu
out=${1:?usage: bench/step_developed.sh OUT_DIR [BUILD] [PACKING] [RADIUS]}
here=$(cd "$(dirname "$0")/.." && pwd)
build=${2:-$here/build}
packing=${3:-$here/data/packings/212particles.cloud}
radius=${4:-8}
warmup=${WARMUP:-100}
steps=${STEPS:-25}
mkdir -p "$out"
for gt in ${GAMMAS:-10 20}; do
  dir="$out/g$gt"
  "$build/pfsinter" -scene packing -packing "$packing" -radius "$radius" -model mdi \
    -ts_max_steps $((warmup + steps)) -series_interval "$steps" -output_interval 1000000 \
    -monitor_interval 1000000 -gamma_triple "$gt" ${EXTRA:-} -output "$dir" -output_clear > "$dir.log" 2>&1
  cells=$(awk '/3D grid/ { split($0, a, "grid "); split(a[2], g, " "); print g[1] * g[3] * g[5] }' "$dir.log")
  /usr/bin/python3 - "$dir/timeseries.csv" "$cells" "$steps" "$warmup" "$gt" "${EXTRA:-}" <<'PY'
import csv, sys
rows = {int(r["step"]): r for r in csv.DictReader(open(sys.argv[1]))}
cells, steps, warmup, gt = float(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]), sys.argv[5]
def cost(a, b):
    return 1e9 * (float(rows[b]["wall_seconds"]) - float(rows[a]["wall_seconds"])) / (cells * (b - a))
last = warmup + steps
print(f"gamma_triple {gt} {sys.argv[6]}: cells {cells:.0f}  steps 0-{steps}: {cost(0, steps):.0f} ns/cell/step "
      f"(phases_max {rows[steps]['phases_max']})  steps {warmup}-{last}: {cost(warmup, last):.0f} "
      f"ns/cell/step (phases_max {rows[last]['phases_max']}, minor_fraction {float(rows[last]['minor_fraction']):.4f})")
PY
done
