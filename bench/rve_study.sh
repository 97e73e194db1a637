#!/bin/sh
# The RVE study (issue 15): MDi, ADV-mu and DO on generated monodisperse green bodies
# (pfsinter-pack, seed 1, fraction 0.62) of several sizes, to one end time, for the paper's
# question: does the density curve stop depending on the packing size, for which model?
#   bench/rve_study.sh OUT_DIR [quick|full] [BUILD_DIR]
# quick: 30, 60 and 120 grains at R = 6 voxels to t = 0.003 (T_END), about 15 min on 2 cores.
# full:  50, 100, 250, 500 and 1 000 grains and data/packings/1037particles.cloud at R = 8, and
#        50 and 100 grains at R = 12, then data/packings/10245particles.cloud at R = 8 (about
#        26 s per step on 2 ranks early on, 16 h to t = 0.08), to t = 0.08 (T_END). With SUBSTEPS=4 (2 400 steps) one
#        MDi run on 1 core took 0.3 / 0.6 / 1.2 h for 50 / 100 / 250 grains (2026-12-17, 280-500
#        ns per cell and step); 500 and 1 000 grains are about 2.3 and 4.7 h each
#        (docs/validation.md says how far the study got). 0.08, not 0.05: the 50-grain MDi runs
#        gained only 0.090 (R = 8) and 0.082 (R = 12) in density by t = 0.05, and the issue's end
#        time is where MDi has gained 0.10 (R = 8's rate at 0.05 puts that near t = 0.07).
# CASES="n:R ..." replaces the mode's list of packings (n grains, or Ns for the shared DEM packing
# data/packings/Nparticles.cloud: 1037s, 10245s; 10245s at R = 8 is 5.24e7 cells, 13.7 GB).
# Resumable: a run whose time series reached T_END is skipped, one with a checkpoint continues
# from it (-restart; a later T_END extends it), any other starts afresh. Runs go two at a time
# (MDi on one core, ADV-mu then DO on the other); RANKS=n gives each run n MPI ranks instead.
# MODELS="mdi do" runs only those models (default "mdi advmu do"; the paper's R = 12 question
# needs only MDi).
# SUBSTEPS=N passes -diffusion_substeps N (default 1: plain Euler; 4 takes ~3.7x longer steps,
# docs/tradeoff.md; a restart may change it: it is step control, not physics).
# Each run writes OUT_DIR/<n>_r<R>_<model>/ (timeseries.csv every 25 steps, grains.csv, fields
# at the start and the end, interior.csv from them, a checkpoint every CHECKPOINT steps, default
# 200: about 4 GB each at 10245s, give it 50 so that a session's end loses little) and a .log;
# /usr/bin/python3 python/plot_size_study.py OUT_DIR IMG_DIR rve_study makes the table and the
# figures of docs/validation.md; /usr/bin/python3 python/collect_study_run.py OUT_DIR/RUN docs/data/rve_study
# copies a run into the repository (its grain table every 4th row time).
set -eu
out=${1:?usage: bench/rve_study.sh OUT_DIR [quick|full] [BUILD_DIR]}
mode=${2:-quick}
here=$(cd "$(dirname "$0")/.." && pwd)
build=${3:-$here/build}
ranks=${RANKS:-1}
substeps=${SUBSTEPS:-1}
models=${MODELS:-mdi advmu do}
checkpoint=${CHECKPOINT:-200}
for m in $models; do
  case "$m" in mdi|advmu|do) ;; *) echo "bench/rve_study.sh: MODELS holds '$m', not mdi, advmu or do" >&2; exit 1 ;; esac
done
has() { case " $models " in *" $1 "*) return 0 ;; esac; return 1; }
# The coordination number is averaged over the grains inside the solid's box shrunk by a margin:
# the paper's 32 nm is 4 radii at R = 8 (the full mode; 2.67 at R = 12); packings of 30-120
# grains have no grain 4 radii inside, so the quick mode takes 1 radius.
case "$mode" in
  quick) t_end=${T_END:-0.003}; cases="30:6 60:6 120:6"; margin() { echo 1; } ;;
  full) t_end=${T_END:-0.08}; cases="50:8 100:8 250:8 500:8 1000:8 1037s:8 50:12 100:12 10245s:8"
        margin() { awk -v r="$1" 'BEGIN { print 32 / r }'; } ;;
  *) echo "bench/rve_study.sh: mode '$mode' is neither quick nor full" >&2; exit 1 ;;
esac
cases=${CASES:-$cases}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
mkdir -p "$out/packings"

packing() {  # n -> the .cloud file (generated once; "1037s" is the shared DEM packing)
  case "$1" in
    *s) echo "$here/data/packings/${1%s}particles.cloud" ;;
    *) f="$out/packings/mono_$1.cloud"
       [ -f "$f" ] || "$build/pfsinter-pack" -n "$1" -seed 1 -output "$f" > "$out/packings/mono_$1.log"
       echo "$f" ;;
  esac
}

reached() {  # run dir: true when its last series row is at T_END
  [ -f "$1/timeseries.csv" ] &&
    tail -n 1 "$1/timeseries.csv" | awk -F, -v t="$t_end" '$2 + 0 >= t * (1 - 1e-9) { ok = 1 } END { exit !ok }'
}

run() {  # n R model
  dir="$out/$1_r$2_$3"
  if reached "$dir"; then echo "done already: $dir"; return; fi
  if [ -f "$dir/checkpoint.latest" ]; then start="-restart $dir"; else start="-output_clear"; fi
  cloud=$(packing "$1")
  # --bind-to none: Open MPI binds a 1-rank job to core 0, so the two queues shared one core.
  mpirun --oversubscribe --bind-to none -n "$ranks" "$build/pfsinter" -scene packing -packing "$cloud" -radius "$2" \
    -model "$3" -diffusion_substeps "$substeps" -ts_max_time "$t_end" -series_interval 25 -output_interval 1000000 -coord_margin "$(margin "$2")" \
    -monitor_interval 100 -checkpoint_interval "$checkpoint" -output "$dir" $start >> "$dir.log" 2>&1 ||
    { echo "run $1 R=$2 $3 failed (see $dir.log)"; return; }
  # The interior density of the first and last frames (interior.csv, read by plot_size_study.py).
  /usr/bin/python3 "$here/python/interior_density.py" "$dir" >> "$dir.log" 2>&1 ||
    echo "interior density of $dir failed (see $dir.log)"
}

# The packings first (one writer each), then the two queues.
for c in $cases; do packing "${c%%:*}" > /dev/null; done
(for c in $cases; do ! has mdi || run "${c%%:*}" "${c##*:}" mdi; done) &
(for c in $cases; do
   ! has advmu || run "${c%%:*}" "${c##*:}" advmu
   ! has do || run "${c%%:*}" "${c##*:}" do
 done) &
wait
echo "rve study ($mode, t_end $t_end) done: $out"
