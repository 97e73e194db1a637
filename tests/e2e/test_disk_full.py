"""A write that fails because the disk is full (a 600 KiB tmpfs as the output directory: two outputs fit):
one error line, non-zero exit, and every file under its final name complete (the partial one
is removed). Skipped (exit 77) where a tmpfs cannot be mounted."""
import glob
import os
import subprocess
import sys

import h5py

import common
from common import expect

exe, scratch = common.args()
mnt = os.path.join(scratch, "full")
os.makedirs(mnt, exist_ok=True)
subprocess.run(["umount", mnt], capture_output=True)
if subprocess.run(["mount", "-t", "tmpfs", "-o", "size=600k", "tmpfs", mnt], capture_output=True).returncode:
    print("SKIP: cannot mount a small tmpfs here (needs root and mount rights)")
    sys.exit(77)
try:
    out = os.path.join(mnt, "out")
    p = common.run(exe, ["-ts_max_time", 0.02, "-output_interval", 20, "-monitor_interval", 100000],
                   out, check=False)
    lines = [ln for ln in (p.stdout + p.stderr).splitlines() if ln.startswith("pfsinter: error:")]
    noise = [ln for ln in p.stderr.splitlines() if "PETSC ERROR" in ln or "HDF5-DIAG" in ln]
    expect(p.returncode != 0 and len(lines) == 1 and "cannot write" in lines[0] and not noise,
           f"exit {p.returncode}, one error line: {lines}, no traces ({len(noise)} lines)")
    frames = sorted(glob.glob(os.path.join(out, "fields_*.h5")))
    ok = True
    for fn in frames:
        try:
            with h5py.File(fn) as f:
                ok = ok and "phi_vapour" in f
        except OSError:
            ok = False
    expect(len(frames) >= 1 and ok, f"{len(frames)} field files written before the disk filled, all complete")
    expect(not glob.glob(os.path.join(out, "*.tmp")), "the partial file was removed")
finally:
    subprocess.run(["umount", mnt], capture_output=True)
common.finish()
