#!/usr/bin/env bash
# Runs the paper's chain validation (options/validation/*_chain_*.opts) into out/validation/
# one run after the other, recording each run's wall time, then draws the figures.
# Usage: bench/validation_chains.sh [disc|block|all]   (about 5-10 minutes for "disc" on 2 cores)
set -euo pipefail
cd "$(dirname "$0")/.."
which=${1:-disc}
out=out/validation
mkdir -p "$out"
for f in options/validation/*_chain_*.opts; do
  name=$(basename "$f" .opts)
  case "$which" in all) ;; *) [[ $name == ${which}_* ]] || continue ;; esac
  if [ -f "$out/$name/done" ]; then continue; fi
  start=$(date +%s%N)
  build/pfsinter -options_file "$f" -output "$out/$name" -output_clear > "$out/$name.log"
  end=$(date +%s%N)
  echo "$name $(( (end - start) / 1000000 )) ms" | tee -a "$out/walltimes.txt"
  touch "$out/$name/done"
done
/usr/bin/python3 python/plot_chains.py "$out"
