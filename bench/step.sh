#!/bin/sh
# The cost of a full explicit MDi step on a 3D packing (issue 13), and STREAM in the same run:
#   [ROUNDS=n] bench/step.sh [BUILD] [BEFORE_BUILD] [PACKING] [STEPS]
# BUILD (default build) and, if given, BEFORE_BUILD (the code before a change, built the same
# way) each run the packing (default data/packings/212particles.cloud, radius 8, MDi) for STEPS
# steps (default 10) on 1 and 2 ranks. Per run: ns per cell and step for the field sweeps, the
# grain velocities and the whole step (wall time less output), peak memory per cell and in units
# of the run's own state vector (8 dof bytes per cell: dof = N_max + ceil(N_max/3) + 1 for the
# compact storage, K + 1 for the dense code before issue 14, read from the start-up line; the
# program's own peak line; code without one: /usr/bin/time's largest process times the ranks). AFTER_EXTRA="-absorption
# relaxation" adds options to BUILD's runs only (the code before knew only the paper's form).
# Also the field time per interface cell visited (core-ns; the program's "field sweeps" line):
# what a dense body's step costs per cell, as its interface cells are most of its cells (the
# 212 packing's state holds 29-36 % of them, a developed dense body up to ~80 %).
# Nothing else should run on the machine.
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
before=${2:-}
packing=${3:-$here/data/packings/212particles.cloud}
steps=${4:-10}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
mpi="mpirun --oversubscribe"
echo "== machine: $(uname -m), $(grep -m1 'model name' /proc/cpuinfo | sed 's/.*: //'), $(nproc) cores"
for np in 1 2; do $mpi -n $np "$build/pfsinter-bench" stream | sed "s/^/ranks=$np /"; done
one() {  # build label ranks [extra options]
  b=$1 label=$2 np=$3; shift 3
  /usr/bin/time -v $mpi -n "$np" "$b/pfsinter" -scene packing -packing "$packing" -radius 8 -model mdi \
      -ts_max_steps "$steps" -monitor_interval 100000 "$@" 2>&1 |
    awk -v label="$label" -v np="$np" -v steps="$steps" '
      /3D grid/ { split($0, a, "grid "); split(a[2], g, " "); cells = g[1] * g[3] * g[5];
                  if (match($0, /N_max [0-9]+/)) { n = substr($0, RSTART + 6, RLENGTH - 6) + 0; dof = n + int((n + 2) / 3) + 1; lay = "N_max=" n }
                  else if (match($0, /[0-9]+ slots/)) { K = substr($0, RSTART, RLENGTH) + 0; dof = K + 1; lay = "K=" K } }
      /pfsinter: wall time/ { wall = $4; fields = $7; vel = $13; out = $(NF - 3) }
      /peak memory/ { peak = $4 * 1073741824 }
      /field sweeps: .* interface cells/ { visits = $4 }
      /Maximum resident set size/ { if (!peak) peak = $NF * 1024 * np }
      END { per = 1e9 / (cells * steps);
            printf "%-7s ranks=%d %s dof=%d cells=%d steps=%d  ns/cell/step: fields %.1f velocities %.1f step %.1f (wall less output)  peak %.0f MiB (all ranks) = %.1f B/cell = %.2f x 8 dof",
                   label, np, lay, dof, cells, steps, fields * per * np, vel * per * np, (wall - out) * per * np,
                   peak / 1048576, peak / cells, peak / cells / (8 * dof);
            if (visits > 0) printf "  fields per interface cell %.0f ns (%.0f %% of the cells)", fields * np * 1e9 / visits, 100 * visits / (cells * steps);
            printf "\n" }'
}
# ROUNDS=n repeats each pair, after and before alternated: the machine's state can move a
# build's time by 5 % from one call to the next, so only rounds of one call compare.
for np in 1 2; do
  for round in $(seq "${ROUNDS:-1}"); do
    one "$build" after "$np" ${AFTER_EXTRA:-}
    [ -n "$before" ] && one "$before" before "$np"
  done
done
echo "== the fused step alone (DO), best of 10"
"$build/pfsinter-bench" fused "$packing" 10
