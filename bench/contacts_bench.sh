#!/bin/sh
# LSQR against the linear fit on the 10 245-grain packing, both measured in one run of
# pfsinter-contacts (σ = 1, default -contact_ksp_rtol 1e-12). Not a test: prints numbers.
#   bench/contacts_bench.sh [TOOL] [PACKING] [extra tool options...]
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
tool=${1:-$root/build/pfsinter-contacts}
packing=${2:-${PFS_PACKINGS:-$root/data/packings}/10245particles.cloud}
[ $# -ge 2 ] && shift 2 || shift $#
"$tool" -packing "$packing" -xi_sigma 1 -seed 1 "$@" | awk '
  /^source=/ { print }
  /^dim=/ { for (i = 1; i <= NF; i++) { split($i, kv, "="); v[kv[1]] = kv[2] }
            its = its sep v["lsqr_iterations"]; sep = "/"; ls += v["lsqr_seconds"]; li += v["linear_seconds"] }
  END { printf "lsqr_iterations=%s lsqr_seconds=%.6f linear_seconds=%.6f ratio=%.1f\n", its, ls, li, ls / li }'
