"""Checkpoint/restart: a run killed with SIGKILL and restarted from its last checkpoint ends
bit-identical to the uninterrupted run (time series, grain table, final fields); a checkpoint
for another grid, of another layout (N_max, grain count), of the dense layout (version 2), with
a state of another shape, a truncated or missing one give a one-line error naming -restart."""
import glob
import os
import shutil
import signal
import subprocess
import time

import h5py
import numpy as np

import common
from common import Run, expect

exe, scratch = common.args()
opts = ["-model", "mdi", "-ts_max_time", 0.05, "-output_interval", 200, "-checkpoint_interval", 500,
        "-monitor_interval", 100000]
a, b = f"{scratch}/whole", f"{scratch}/killed"
common.run(exe, opts, a)

shutil.rmtree(b, ignore_errors=True)
p = subprocess.Popen([exe] + [str(o) for o in opts] + ["-output", b], stdout=subprocess.DEVNULL,
                     stderr=subprocess.DEVNULL)
killed_at = None
deadline = time.time() + 120
while time.time() < deadline and p.poll() is None:
    try:
        with open(os.path.join(b, "checkpoint.latest")) as f:
            name = f.read().strip()
        if name >= "checkpoint_00001000":
            p.send_signal(signal.SIGKILL)
            killed_at = name
            break
    except FileNotFoundError:
        pass
    time.sleep(0.005)
p.wait()
expect(killed_at is not None and p.returncode == -signal.SIGKILL,
       f"run killed with SIGKILL after {killed_at} (exit {p.returncode})")
# A kill may land inside a write: then only a *.tmp file is partial, never a final name.
complete = True
for fn in glob.glob(os.path.join(b, "fields_*.h5")):
    try:
        with h5py.File(fn) as f:
            complete = complete and "phi_vapour" in f
    except OSError:
        complete = False
with open(os.path.join(b, "timeseries.csv")) as f:
    text = f.read()
complete = complete and text.endswith("\n") and len({ln.count(",") for ln in text.splitlines()}) == 1
expect(complete, "every file under its final name is complete after the kill")
r = common.run(exe, opts + ["-output", b, "-restart", b])
expect("restarted from" in r.stdout, "the run continued from the checkpoint")


def same_text(name, drop=()):
    """The two runs' file as text; columns in `drop` (wall-clock timings) left out."""
    def rows(path):
        with open(path) as f:
            lines = f.read().splitlines()
        keep = [i for i, c in enumerate(lines[0].split(",")) if c not in drop]
        return [[ln.split(",")[i] for i in keep] for ln in lines]
    return rows(os.path.join(a, name)) == rows(os.path.join(b, name))


expect(same_text("timeseries.csv", drop=("solve_seconds", "wall_seconds")),
       "timeseries.csv identical to the uninterrupted run (but for the wall-clock columns)")
expect(same_text("grains.csv"), "grains.csv identical")
expect(same_text("fields.xmf"), "fields.xmf identical")
last = sorted(glob.glob(os.path.join(a, "fields_*.h5")))[-1]
with h5py.File(last) as fa, h5py.File(os.path.join(b, os.path.basename(last))) as fb:
    same = all(np.array_equal(fa[k][()], fb[k][()]) for k in fa.keys())
expect(same, f"final fields {os.path.basename(last)} bit-identical")

bad = [(["-restart", b, "-radius", 12], "grid"),
       (["-restart", f"{scratch}/nowhere"], "nowhere")]
# Other physics on the same grid: refused, naming the option; what is safe may change.
bad += [(["-restart", b, "-gamma_s", 2.5], "-gamma_s"), (["-restart", b, "-t_r", 1e-6], "-t_r"),
        (["-restart", b, "-displacement", "linear"], "-displacement"),
        (["-restart", b, "-ts_type", "rk"], "-ts_type")]
ck = os.path.join(b, open(os.path.join(b, "checkpoint.latest")).read().strip())
trunc = f"{scratch}/truncated"
shutil.rmtree(trunc, ignore_errors=True)
shutil.copytree(ck, trunc)
with open(os.path.join(trunc, "meta.txt"), "r+") as f:
    f.truncate(200)
bad.append((["-restart", trunc], "truncated"))


def altered(name, edit_meta=None, edit_state=None):
    """A copy of the last checkpoint with meta.txt's lines and/or state.h5 changed."""
    d = f"{scratch}/{name}"
    shutil.rmtree(d, ignore_errors=True)
    shutil.copytree(ck, d)
    if edit_meta:
        with open(os.path.join(d, "meta.txt")) as f:
            lines = f.read().split("\n")
        with open(os.path.join(d, "meta.txt"), "w") as f:
            f.write("\n".join(edit_meta(ln) for ln in lines))
    if edit_state:
        with h5py.File(os.path.join(d, "state.h5"), "r+") as f:
            edit_state(f)
    return d


# The dense layout's checkpoints (version 2: K slots per cell) are refused, naming the layout.
bad.append((["-restart", altered("dense", edit_meta=lambda ln: "pfsinter_checkpoint 2"
                                 if ln.startswith("pfsinter_checkpoint") else ln)], "dense"))
# Another N_max: the layout line names it.
bad.append((["-restart", altered("nmax", edit_meta=lambda ln: "layout " + " ".join(
    [str(int(ln.split()[1]) + 1)] + ln.split()[2:]) if ln.startswith("layout ") else ln)], "N_max"))


def narrow(f):
    """The state with one dof fewer per cell (another layout's vector)."""
    data = f["state"][()]
    del f["state"]
    f["state"] = data[..., :-1]


bad.append((["-restart", altered("state_shape", edit_state=narrow)], "state.h5"))


def bad_ids(f):
    """A cell whose packed id word is not whole."""
    data = f["state"][()]
    nmax = int(f.attrs["nmax"])
    data.reshape(-1, data.shape[-1])[0, nmax] = 0.5
    f["state"][...] = data


bad.append((["-restart", altered("state_ids", edit_state=bad_ids)], "grain ids"))
for extra, word in bad:
    out = f"{scratch}/bad_{word}"
    q = common.run(exe, opts + extra + ["-output", out], None, check=False)
    err = [ln for ln in q.stderr.splitlines() if ln.strip()]
    expect(q.returncode == 1 and len(err) == 1 and "-restart" in err[0] and word in err[0],
           f"{' '.join(map(str, extra))}: exit {q.returncode}, {err}")

# A value that differs beyond the short form's digits (as 32/12 against 2.66667 did): the two
# values shown must differ, or the line would read "written with X, this run has X".
q = common.run(exe, opts + ["-restart", b, "-gamma_s", "2.000000000001", "-output", f"{scratch}/bad_close"],
               None, check=False)
err = [ln for ln in q.stderr.splitlines() if ln.strip()]
shown = [w for w in (err[0].replace(",", " ").replace(";", " ").split() if err else []) if w[:1].isdigit()]
expect(q.returncode == 1 and len(err) == 1 and len(shown) >= 2 and shown[0] != shown[1],
       f"a refusal shows values that differ: {err}")

# A longer end time and other output intervals are safe: the run continues.
longer = f"{scratch}/longer"
shutil.rmtree(longer, ignore_errors=True)
shutil.copytree(b, longer)
r = common.run(exe, [o if o != 0.05 else 0.06 for o in opts] + ["-output", longer, "-restart", longer,
                                                            "-output_interval", 300, "-monitor_interval", 7])
expect(r.returncode == 0 and abs(Run(longer).series["time"][-1] - 0.06) < 1e-12,
       "restart with a later -ts_max_time and other intervals continues to the new end")

# A checkpoint whose state is not finite: -restart refuses it (one line naming the file), and
# nothing of it is written.
nan_ck = f"{scratch}/nan_state"
shutil.rmtree(nan_ck, ignore_errors=True)
shutil.copytree(ck, nan_ck)
with h5py.File(os.path.join(nan_ck, "state.h5"), "r+") as f:
    name = next(iter(f.keys()))
    data = f[name][()]
    data.flat[data.size // 2] = np.nan
    f[name][...] = data
out = f"{scratch}/from_nan"
shutil.rmtree(out, ignore_errors=True)
q = common.run(exe, opts + ["-output", out, "-restart", nan_ck], None, check=False)
err = [ln for ln in q.stderr.splitlines() + q.stdout.splitlines() if "error" in ln]
expect(q.returncode != 0 and len(err) == 1 and "not finite" in err[0] and not glob.glob(f"{out}/fields_*.h5"),
       f"a non-finite state is never written: exit {q.returncode}, {err}, "
       f"files {sorted(os.listdir(out)) if os.path.isdir(out) else []}")
common.finish()
