#!/usr/bin/env bash
# MDi strain against the time step (issue 12): two particles (R = 10 voxels, the default
# geometry), t = 0.02, -dt_factor 1, 0.5, 0.25, 0.125, for the constraint form (default) at the
# paper's Omega and at 5x Omega, and the relaxation form at the paper's Omega and at 5x (with
# the default absorb-only, and with emission allowed, where it oscillates and stops). Prints
# the table (python/convergence_table.py) with the observed order.
#   bench/dt_convergence.sh [OUTDIR]   (default out/dt_convergence; ~10 min on 2 cores)
set -euo pipefail
cd "$(dirname "$0")/.."
exe="${PFS_EXE:-build/pfsinter}"
out="${1:-out/dt_convergence}"
mkdir -p "$out"
run() {  # name options...
  local name=$1; shift
  [ -f "$out/$name/done" ] && return 0
  rm -rf "$out/$name"
  if nice -n 5 "$exe" -radius 10 -model mdi -ts_max_time 0.02 -output "$out/$name" \
       -output_interval 100000 -monitor_interval 1000000 "$@" > "$out/$name.log" 2>&1; then
    touch "$out/$name/done"
  fi
  tail -1 "$out/$name.log"
}
for f in 1 0.5 0.25 0.125; do
  run "constraint_f$f" -dt_factor "$f"
  run "constraint_omega5_f$f" -dt_factor "$f" -omega 6.1e-5
  run "relaxation_f$f" -dt_factor "$f" -absorption relaxation
  run "relaxation_omega5_f$f" -dt_factor "$f" -absorption relaxation -omega 6.1e-5
  run "relaxation_omega5_emission_f$f" -dt_factor "$f" -absorption relaxation -omega 6.1e-5 \
    -absorb_only false
done
/usr/bin/python3 python/convergence_table.py dt "$out" constraint constraint_omega5 relaxation \
  relaxation_omega5 relaxation_omega5_emission
