#!/usr/bin/env bash
# The chain study (issue 12 part 4): disc and block chains, n = 2..32, to t_e (default 0.05),
# MDi with its choices and ADV-mu, rows of timeseries.csv at common times (-series_dt), into
# OUT/<shape>_<n>_<variant>/; then python/chain_study.py prints the tables and draws the
# figures into OUT/.
#   bench/chain_study.sh [OUT] [T_END]     (default out/chain_study 0.05)
# Variants (MDi unless named advmu), each one change against the paper's choices (per-boundary
# mu_hat, emission allowed, LSQR): emission (those choices); absorb (-absorb_only, the default);
# global (-mu_hat global); linear (-displacement linear); linear_absorb (both).
# emission, absorb and ADV-mu run n = 2, 4, 8, 16, 32; the other variants n = 8, 16, 32.
# PFS_SHAPES (default "disc block") and PFS_VARIANTS restrict what runs.
set -euo pipefail
cd "$(dirname "$0")/.."
exe="${PFS_EXE:-build/pfsinter}"
out="${1:-out/chain_study}"
t_end="${2:-0.05}"
mkdir -p "$out"
declare -A opts=(
  [emission]="-model mdi -absorb_only false" [absorb]="-model mdi -absorb_only true"
  [advmu]="-model advmu" [global]="-model mdi -mu_hat global -absorb_only false"
  [linear]="-model mdi -displacement linear -absorb_only false"
  [linear_absorb]="-model mdi -displacement linear -absorb_only true")
for shape in ${PFS_SHAPES:-disc block}; do
  for variant in ${PFS_VARIANTS:-emission absorb advmu global linear linear_absorb}; do
    ns="8 16 32"
    case $variant in emission|absorb|advmu) ns="2 4 8 16 32" ;; esac
    for n in $ns; do
      run="$out/${shape}_${n}_${variant}"
      [ -f "$run/done" ] && continue
      rm -rf "$run"
      # The validation files give the geometry (options/validation/<shape>_chain_<n>_mdi.opts).
      start=$(date +%s)
      if nice -n 5 "$exe" -options_file "options/validation/${shape}_chain_${n}_mdi.opts" \
           ${opts[$variant]} -ts_max_time "$t_end" -series_dt 0.0025 -output_interval 1000000 \
           -monitor_interval 1000000 -output "$run" > "$run.log" 2>&1; then
        touch "$run/done"
      fi
      echo "$shape n=$n $variant: $(( $(date +%s) - start )) s: $(tail -1 "$run.log")"
    done
  done
done
/usr/bin/python3 python/chain_study.py "$out"
