#!/bin/sh
# Checks on the pfsinter-contacts executable, run by ctest.
#   tool_test.sh error TOOL PATTERN ARGS...   exit 1, one stderr line "pfsinter-contacts: error:
#                                             ...PATTERN..." and nothing on stdout
#   tool_test.sh rrmse TOOL TOL ARGS...       every dim line has rrmse <= TOL
#   tool_test.sh ranks MPIEXEC TOOL ARGS...   1 and 2 ranks give the same CSV and rrmse (1e-10)
set -u
mode=$1; shift
tmp=${TMPDIR:-/tmp}/pfs_contacts_$$
mkdir -p "$tmp"; trap 'rm -rf "$tmp"' EXIT
case $mode in
error)
  tool=$1; pat=$2; shift 2
  "$tool" "$@" >"$tmp/out" 2>"$tmp/err"; rc=$?
  [ $rc -eq 1 ] || { echo "exit code $rc, want 1"; cat "$tmp/err"; exit 1; }
  [ "$(wc -l <"$tmp/err")" -eq 1 ] || { echo "stderr is not one line:"; cat "$tmp/err"; exit 1; }
  [ ! -s "$tmp/out" ] || { echo "unexpected stdout:"; cat "$tmp/out"; exit 1; }
  grep -q "^pfsinter-contacts: error: .*$pat" "$tmp/err" || { echo "message lacks '$pat':"; cat "$tmp/err"; exit 1; }
  cat "$tmp/err" ;;
rrmse)
  tool=$1; tol=$2; shift 2
  "$tool" "$@" >"$tmp/out" || { cat "$tmp/out"; exit 1; }
  cat "$tmp/out"
  awk -v tol="$tol" '/^dim=/ { n++; for (i = 1; i <= NF; i++) if ($i ~ /^rrmse=/) { v = substr($i, 7) + 0; if (!(v <= tol)) bad++ } }
       END { if (n == 0 || bad) { print "FAIL: " n " dim lines, " bad " above " tol; exit 1 } }' "$tmp/out" ;;
ranks)
  mpiexec=$1; tool=$2; shift 2
  $mpiexec -n 1 "$tool" "$@" -output "$tmp/one.csv" >"$tmp/one" || exit 1
  $mpiexec -n 2 "$tool" "$@" -output "$tmp/two.csv" >"$tmp/two" || exit 1
  cat "$tmp/one" "$tmp/two"
  grep -q "ranks=2" "$tmp/two" || { echo "second run did not use 2 ranks"; exit 1; }
  # Per displacement column: max |a − b| ≤ 1e-10 · max |a| (columns 7.. hold the solutions).
  paste -d, "$tmp/one.csv" "$tmp/two.csv" | awk -F, 'NR == 1 { n = NF / 2; next }
    { for (c = 7; c <= n; c++) { d = $c - $(c + n); if (d < 0) d = -d; a = $c < 0 ? -$c : $c;
        if (d > dm[c]) dm[c] = d; if (a > am[c]) am[c] = a } rows++ }
    END { if (rows < 2) { print "no rows"; exit 1 }
          for (c = 7; c <= n; c++) { printf "column %d: max diff %g of max %g\n", c, dm[c], am[c];
            if (dm[c] > 1e-10 * am[c]) bad++ } exit bad ? 1 : 0 }' || exit 1
  # The rrmse values agree too.
  grep '^dim=' "$tmp/one" | sed 's/.*rrmse=\([^ ]*\).*/\1/' >"$tmp/r1"
  grep '^dim=' "$tmp/two" | sed 's/.*rrmse=\([^ ]*\).*/\1/' >"$tmp/r2"
  paste "$tmp/r1" "$tmp/r2" | awk '{ d = $1 - $2; if (d < 0) d = -d; if (d > 1e-10 * $1 || $1 <= 0) bad++; n++ }
    END { if (n == 0 || bad) { print "rrmse differ"; exit 1 } }' ;;
*) echo "unknown mode $mode"; exit 2 ;;
esac
