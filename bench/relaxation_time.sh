#!/usr/bin/env bash
# MDi shrinkage against the GB relaxation time t_r (two particles, R = 10, t = 0.02), and DO
# for reference, for the constraint form (default, out/relaxation) and the relaxation form
# (-absorption relaxation, out/relaxation/relaxation_form); plot docs-ready:
# out/relaxation/relaxation_time.png.
set -euo pipefail
cd "$(dirname "$0")/.."
out=out/relaxation
mkdir -p "$out/relaxation_form"
for tr in 1e-12 1e-10 1e-8 1e-6 1e-5 1e-4 1e-3 1e-2 1e-1 1e2; do
  build/pfsinter -radius 10 -model mdi -t_r "$tr" -ts_max_time 0.02 -output "$out/tr_$tr" -output_clear \
    -output_interval 100000 -monitor_interval 100000 | tail -1
  build/pfsinter -radius 10 -model mdi -absorption relaxation -t_r "$tr" -ts_max_time 0.02 \
    -output "$out/relaxation_form/tr_$tr" -output_interval 100000 -monitor_interval 100000 | tail -1
done
build/pfsinter -radius 10 -model do -ts_max_time 0.02 -output "$out/do" -output_clear -output_interval 100000 \
  -monitor_interval 100000 | tail -1
ln -sfn ../do "$out/relaxation_form/do"
/usr/bin/python3 python/plot_relaxation.py "$out/relaxation_form" "$out/relaxation_form/relaxation_time.png"
/usr/bin/python3 python/plot_relaxation.py "$out"
