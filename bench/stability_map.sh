#!/usr/bin/env bash
# Stability map (issue 5, docs/stability.md): every case is run once and classified as
#   stable                 exit 0, no step rejected
#   rejected-and-recovered exit 0, some attempts rejected and retried
#   stopped cleanly        exit 2 with one 'pfsinter: error:' line, last good state written
#   FAILED                 anything else, or a non-finite number in any output file
#
#   bench/stability_map.sh [OUTDIR]     (default out/stability; about 3 min on 2 cores)
#
# Base case: two MDi particles, R = 8 voxels, to t = 0.003 (~220 explicit steps).
set -euo pipefail
cd "$(dirname "$0")/.."
exe="${PFS_EXE:-build/pfsinter}"
out="${1:-out/stability}"
mkdir -p "$out"
list="$out/cases.csv"
echo "case|options|exit|rejected|steps|message" > "$list"
BASE="-scene two_particle -radius 8 -model mdi -ts_max_time 0.003"
IMEX="-ts_type arkimex -ts_arkimex_type a2"

run() {  # name options...
  local name=$1; shift
  local dir="$out/$name" rc=0 log
  rm -rf "$dir"
  log=$(nice "$exe" $BASE "$@" -output "$dir" -output_interval 100000 -monitor_interval 1000000 2>&1) || rc=$?
  local rej steps msg
  rej=$(sed -n 's/^pfsinter: \([0-9]*\) step attempts rejected.*/\1/p' <<<"$log")
  steps=$(sed -n 's/.*done: \([0-9]*\) steps\?.*/\1/p' <<<"$log")
  msg=$(grep -m1 "pfsinter: error" <<<"$log" | sed 's/|/\//g' || true)
  echo "$name|$*|$rc|${rej:-0}|${steps:-}|$msg" >> "$list"
  echo "stability: $name exit $rc, rejected ${rej:-0} ${msg}"
}

for f in 0.5 0.9 1.1 2; do run explicit_f$f -dt_factor $f; done
for f in 1.1 2; do run rk3bs_f$f -ts_type rk -ts_rk_type 3bs -dt_factor $f; done
for k in 10 20 50; do run imex_${k}x_diffusion $IMEX -dt_factor 100 -imex_diffusion_factor $k; done
for f in 1 2 4; do run imex_phase_f$f $IMEX -dt_factor $f; done
run imex_adaptive $IMEX -dt_factor 4 -ts_adapt_type basic
for tr in 1e-12 1e-8 1e-4 1e2; do run t_r_$tr -t_r $tr; done
for k in 0 3200 1e6; do run kappa_$k -model advmu -kappa $k; done
run Ds_Dvol_1e6 -D_vol 1.69e-4
run Ds_Dvol_1 -D_vol 169
run Ds_Dvol_1e6_imex -D_vol 1.69e-4 $IMEX -dt_factor 1
run radius_4 -radius 4
run radius_64 -radius 64 -ts_max_steps 300
run radius_64_imex -radius 64 -ts_max_steps 100 $IMEX -dt_factor 1
run one_grain -scene single
run no_contacts -scene chain -n_particles 3 -distance 24
run tension -p_ext -100
for a in 10 1e3 1e5; do run noise_$a -test_noise $a; done
run noise_1e5_imex -test_noise 1e5 $IMEX -dt_factor 1 -ts_max_time 0.0001

/usr/bin/python3 - "$out" <<'PY'
import csv, glob, os, sys
import h5py
import numpy as np
out = sys.argv[1]
rows = list(csv.DictReader(open(os.path.join(out, "cases.csv")), delimiter="|"))
lines = ["| case | options | outcome | rejected attempts | steps | message |", "|---|---|---|---|---|---|"]
for r in rows:
    d = os.path.join(out, r["case"])
    finite = True
    for fn in glob.glob(os.path.join(d, "fields_*.h5")):
        with h5py.File(fn, "r") as f:
            finite &= all(np.all(np.isfinite(f[k][()])) for k in f.keys())
    ts = os.path.join(d, "timeseries.csv")
    if os.path.exists(ts):
        for row in csv.DictReader(open(ts)):
            for k in ("time", "dt", "solid_amount", "mass_drift", "free_energy"):
                finite &= np.isfinite(float(row[k]))
    rc, rej = int(r["exit"]), int(r["rejected"] or 0)
    if not finite:
        outcome = "FAILED (non-finite output)"
    elif rc == 0:
        outcome = "stable" if rej == 0 else "rejected-and-recovered"
    elif rc == 2 and r["message"]:
        outcome = "stopped cleanly"
    else:
        outcome = f"FAILED (exit {rc})"
    lines.append(f"| {r['case']} | `{r['options']}` | {outcome} | {rej} | {r['steps']} | {r['message'].replace('pfsinter: error: ', '')} |")
open(os.path.join(out, "stability.md"), "w").write("\n".join(lines) + "\n")
print("\n".join(lines))
PY
