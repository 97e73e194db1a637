#!/bin/sh
# Two builds timed alternately, best of REPS (default 4), on a machine whose speed drifts:
#   bench/alternate.sh BEFORE_BUILD AFTER_BUILD [REPS] [MODEL] [PACKING]
# Each repetition runs BEFORE then AFTER on the packing (default data/packings/212particles.cloud,
# R = 8, MODEL default mdi), 10 steps, 1 rank, no frames; prints every run's field and grain
# velocity seconds and the best of each in ns per cell and step. On the 2-core VM of 2026-12-16
# the same binary varied by up to 1.6× between runs: compare only within one call.
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
before=$1 after=$2 reps=${3:-4} model=${4:-mdi}
packing=${5:-$here/data/packings/212particles.cloud}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for r in $(seq "$reps"); do
  for x in before after; do
    eval b=\$$x
    rm -rf "$tmp/out"
    "$b/pfsinter" -scene packing -packing "$packing" -radius 8 -model "$model" -ts_max_steps 10 \
        -monitor_interval 100000 -output_interval 100000 -output "$tmp/out" 2>&1 |
      awk -v x=$x '/3D grid/ { split($0, a, "grid "); split(a[2], g, " "); cells = g[1] * g[3] * g[5] }
                   /pfsinter: wall time/ { print x, cells, $7, $13 }'
  done
done | awk '{ print; c = $2; if (!($1 in f) || $3 < f[$1]) f[$1] = $3; if (!($1 in v) || $4 < v[$1]) v[$1] = $4 }
            END { for (k in f) printf "best %-6s fields %.1f velocities %.1f sum %.1f ns/cell/step\n", k,
                    f[k] / (c * 10) * 1e9, v[k] / (c * 10) * 1e9, (f[k] + v[k]) / (c * 10) * 1e9 }'
