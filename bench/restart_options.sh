#!/bin/sh
# One developed state, several option sets, timed in the same call (docs/tradeoff.md,
# "-gb_response_interval"): every repetition copies the run directory RUN_DIR (a study run with
# its checkpoint, e.g. the 1 000-grain MDi body at t = 0.08), restarts it for STEPS steps with
# each option set in turn, and prints the wall, field and grain-velocity seconds and each
# set's step time (fields + grain velocities) over the first set's of that repetition (the VM's speed drifts by up to 35 %
# between runs; the ratio within one repetition is the measure). Nothing else should run.
#   bench/restart_options.sh RUN_DIR PACKING RADIUS "OPTS_1" "OPTS_2" ...
# STEPS (default 15), REPS (default 2), BUILD (default build/), RANKS (default 1); every run also
# gets the study's options (MDi, -diffusion_substeps 4, no frames, no checkpoints). A restart
# keeps the physics: the sets may differ only in options the checkpoint does not record (the
# study's 0fab378 checkpoints predate -gb_response_interval).
set -eu
run=${1:?usage: bench/restart_options.sh RUN_DIR PACKING RADIUS "OPTS_1" ...}
packing=$2 radius=$3
shift 3
here=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD:-$here/build}
steps=${STEPS:-15}
ranks=${RANKS:-1}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
step0=$(sed -n 's/^step //p' "$run/$(cat "$run/checkpoint.latest")/meta.txt")
for rep in $(seq "${REPS:-2}"); do
  i=0
  for opts in "$@"; do
    i=$((i + 1))
    rm -rf "$tmp/run"
    cp -r "$run" "$tmp/run"
    # shellcheck disable=SC2086  # the option set is a word list
    mpiexec --bind-to none -n "$ranks" "$build/pfsinter" -scene packing -packing "$packing" \
      -radius "$radius" -model mdi -diffusion_substeps 4 -ts_max_steps $((step0 + steps)) -ts_max_time 1e9 \
      -series_interval "$steps" -output_interval 1000000 -monitor_interval 1000000 \
      -checkpoint_interval 1000000 -coord_margin 4 $opts -output "$tmp/run" -restart "$tmp/run" \
      > "$tmp/log" 2>&1 || { echo "restart_options: the run with '$opts' failed:"; tail -3 "$tmp/log"; exit 1; }
    grep -q "pfsinter: wall time .*fields 0.00 s" "$tmp/log" && { echo "restart_options: '$opts' took no step"; exit 1; }
    awk -v rep="$rep" -v i="$i" -v opts="$opts" '/pfsinter: wall time/ {
          printf "%s %s step %.2f wall %s fields %s velocities %s [%s]\n", rep, i, $7 + $13, $4, $7, $13, opts }' "$tmp/log"
  done
done | awk '{ print; if ($2 == 1) base = $4; r[$2] = r[$2] " " sprintf("%.3f", $4 / base); o[$2] = $0 }
            END { for (k = 1; k in r; k++) { sub(/.*\[/, "[", o[k]); printf "set %d step / set 1:%s %s\n", k, r[k], o[k] } }'
