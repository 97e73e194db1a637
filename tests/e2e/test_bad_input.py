"""Bad input: a one-line error on stderr naming the option or file, a non-zero exit, no output
directory and no PETSc trace; options that have no effect in the run are bad input too. Then
the run-time failures (exit 2, one line on stderr, the last good state written), a directory
that holds an earlier run's output (refused; -output_clear) and -ts_max_steps 0."""
import glob
import os

import h5py
import numpy as np

import common
from common import expect

exe, scratch = common.args()


def cloud(name, rows):
    path = f"{scratch}/{name}"
    with open(path, "w") as f:
        f.write("# x,y,z,r\n" + "".join(r + "\n" for r in rows))
    return path


def stderr_lines(p):
    return [ln for ln in p.stderr.strip().splitlines() if ln.strip()]


with open(f"{scratch}/empty.cloud", "w") as f:
    f.write("# x,y,z,r\n")
with open(f"{scratch}/truncated.cloud", "w") as f:
    f.write("# x,y,z,r\n1,2,3,1\n4,5,")
with open(f"{scratch}/a_file", "w") as f:
    f.write("not a directory\n")
huge = cloud("huge.cloud", ["0,0,0,1", "1e300,0,0,1"])
dup = cloud("dup.cloud", ["0,0,0,1", "1.9,0,0,1", "0,0,0,1"])
inside = cloud("inside.cloud", ["0,0,0,1", "1.9,0,0,1", "2.1,0,0,0.5"])
far = cloud("far.cloud", ["0,0,0,1", "1.9,0,0,1", "1e9,0,0,1"])
cases = [
    (["-scene", "packing", "-packing", f"{scratch}/empty.cloud"], "empty.cloud"),
    (["-scene", "packing", "-packing", f"{scratch}/truncated.cloud"], "truncated.cloud:3"),
    (["-scene", "packing", "-packing", f"{scratch}/none.cloud"], "none.cloud"),
    (["-scene", "triangle"], "-scene"),
    (["-radius", "-4"], "-radius"),
    (["-radius", "ten"], "-radius"),
    (["-dim", "4"], "-dim"),
    (["-nx", "20"], "-nx"),                      # particles do not fit in the domain
    (["-distance", "3"], "-distance"),           # overlap too much for a GB
    (["-options_file", f"{scratch}/missing.opts"], "missing.opts"),
    (["-radiuss", "10"], "-radiuss"),            # misspelt option
    (["-dt_factor", "0"], "-dt_factor"),
    (["-mu_init", "maybe"], "-mu_init"),
    (["-output", "/proc/forbidden/out"], "-output"),
    (["-model", "wang"], "-model"),
    (["-model", "mdi", "-t_r", "0"], "-t_r"),
    (["-model", "mdi", "-t_r", "-1e-8"], "-t_r"),
    (["-model", "advmu", "-kappa", "-1"], "-kappa"),
    (["-displacement", "qr"], "-displacement"),
    (["-advection", "superbee"], "-advection"),
    (["-test_velocity", "1,x"], "-test_velocity"),
    (["-scene", "block_chain", "-pore_radius", "12"], "-pore_radius"),
    (["-velocity_interval", "0"], "-velocity_interval"),
    (["-series_interval", "-5"], "-series_interval"),
    (["-series_interval", "often"], "-series_interval"),
    (["-coord_margin", "-1"], "-coord_margin"),
    # The ghost rule and the triple-region options.
    (["-ghost_support", "0.5"], "option -ghost_support = 0.5 is out of range"),
    (["-ghost_support", "-1e-3"], "-ghost_support"),
    (["-chem_share", "half"], "-chem_share: unknown value 'half'"),
    (["-surface_gradient", "smooth"], "-surface_gradient: unknown value 'smooth'"),
    # Packings: absurd values, duplicated and contained spheres, named by file and line.
    (["-scene", "packing", "-packing", huge], "huge.cloud:3: value 1e+300"),
    (["-scene", "packing", "-packing", dup], "dup.cloud: lines 2 and 4: two spheres with the same centre"),
    (["-scene", "packing", "-packing", inside], "inside.cloud:4: the sphere lies inside the one of line 3"),
    (["-scene", "packing", "-packing", far], "far.cloud at -radius 10 spans"),
    (["-scene", "packing", "-packing", scratch], "is a directory"),
    # Grids PETSc cannot index (32-bit) are refused before the DMDA exists.
    (["-dim", "3", "-nx", "100000", "-ny", "100000", "-nz", "100000"], "-nx/-ny/-nz"),
    # PETSc's choice options: one line naming the option, with any -ts_type.
    (["-ts_type", "rk", "-ts_rk_type", "garbage"], "-ts_rk_type: unknown value 'garbage' (allowed:"),
    (["-ts_rk_type", "garbage"], "-ts_rk_type"),
    (["-ts_arkimex_type", "zz"], "-ts_arkimex_type"),
    (["-ts_adapt_type", "foo"], "-ts_adapt_type"),
    (["-ts_max_time", "abc"], "-ts_max_time"),
    (["-model", "mdi", "-contact_ksp_type", "foo"], "-contact_ksp_type"),
    # Valid PETSc types that cannot take the rectangular contact matrix (PETSc stopped with a trace).
    (["-model", "mdi", "-contact_ksp_type", "gmres"], "-contact_ksp_type: 'gmres' cannot solve the rectangular"),
    (["-model", "mdi", "-contact_pc_type", "jacobi"], "-contact_pc_type: 'jacobi' needs a square matrix"),
    # End time and step count.
    (["-ts_max_time", "-1"], "-ts_max_time"),
    (["-ts_max_time", "0"], "-ts_max_time"),
    (["-ts_max_steps", "-5"], "-ts_max_steps"),
    # What the output option says.
    (["-output", f"{scratch}/a_file"], "'" + f"{scratch}/a_file" + "' exists and is not a directory"),
    (["-output", ""], "-output needs a value"),
    (["-output_clear"], "-output_clear has no effect without -output"),
    # Options without effect in this run (one rule: the table's condition, or the prefix's).
    (["-displacement", "linear"], "option -displacement has no effect with -model do (it applies with -model mdi)"),
    (["-packing", "F"], "option -packing has no effect with -scene two_particle"),
    (["-n_particles", "8"], "option -n_particles has no effect with -scene two_particle"),
    (["-contact_ksp_rtol", "1e-3"], "option -contact_ksp_rtol has no effect with -model do"),
    (["-model", "mdi", "-kappa", "10"], "option -kappa has no effect with -model mdi (it applies with -model advmu)"),
    (["-scene", "chain", "-grid_n", "3"], "option -grid_n has no effect with -scene chain"),
    (["-scene", "embedded", "-mu_init", "zero"], "option -mu_init has no effect with -scene embedded"),
    (["-advection", "upwind"], "option -advection has no effect with -model do"),
    (["-test_velocity", "1,0", "-model", "advmu"], "option -model has no effect with -test_velocity"),
]


def estimate_bytes(n):
    """The program's own memory estimate for an n^3 grid with output (its start-up line)."""
    p = common.run(exe, ["-dim", 3, "-nx", n, "-ny", n, "-nz", n, "-ts_max_steps", 0],
                   f"{scratch}/estimate_{n}")
    line = next(ln for ln in p.stdout.splitlines() if ln.startswith("pfsinter: memory: about "))
    value, unit = line.split()[3:5]
    return float(value) * {"MB": 1e6, "GB": 1e9}[unit]


for mem in [ln for ln in open("/proc/meminfo") if ln.startswith("MemAvailable:")]:
    # A 3D grid whose estimate is twice what is available, if PETSc can still index it; the
    # bytes per cell are the estimate's own (two small grids), so a recalibration keeps the case.
    per_cell = (estimate_bytes(96) - estimate_bytes(48)) / (96 ** 3 - 48 ** 3)
    avail = float(mem.split()[1]) * 1024
    cells = 2 * avail / per_cell
    if 3 * cells < 2 ** 31 - 1:
        n = int(cells ** (1 / 3)) + 1
        cases.append((["-dim", "3", "-nx", str(n), "-ny", str(n), "-nz", str(n)],
                      "the grid does not fit in memory"))
    else:
        print(f"skip: {avail / 1e9:.0f} GB available, more than a 32-bit grid needs")
for i, (opts, name) in enumerate(cases):
    out = f"{scratch}/case_{i}"
    given = "-output" in opts or "-output_clear" in opts
    p = common.run(exe, opts if given else opts + ["-output", out], None, check=False)
    err = stderr_lines(p)
    one_line = len(err) == 1 and err[0].startswith("pfsinter: error:") and name in err[0]
    expect(p.returncode == 1 and one_line and not os.path.exists(out) and "PETSC" not in p.stdout,
           f"{' '.join(opts)}: exit {p.returncode}, stderr {err!r}")
expect(open(f"{scratch}/a_file").read() == "not a directory\n", "-output naming a file leaves it alone")

# The same rule lets through what has an effect, and PETSc's scheme options of any type.
for opts in (["-model", "mdi", "-displacement", "linear", "-contact_ksp_rtol", "1e-12"],
             ["-scene", "chain", "-n_particles", "3"], ["-ts_rk_type", "3bs", "-ksp_rtol", "1e-9"],
             ["-displacement", "linear", "-allow_unused_options", "true"]):
    p = common.run(exe, opts + ["-ts_max_steps", 1], None, check=False)
    expect(p.returncode == 0 and not p.stderr.strip(), f"{' '.join(opts)}: accepted (exit {p.returncode})")

# Every run states its memory estimate before it allocates.
p = common.run(exe, ["-ts_max_steps", 0], None)
expect(any(ln.startswith("pfsinter: memory: about ") and "available" in ln for ln in p.stdout.splitlines()),
       "the start-up names the memory estimate and what is available")


def field_steps(out):
    return sorted(int(os.path.basename(f)[7:-3]) for f in glob.glob(f"{out}/fields_*.h5"))


def finite(path):
    with h5py.File(path, "r") as f:
        return all(np.all(np.isfinite(f[k][()])) for k in f.keys())


# Run-time failures: exit 2, one line on stderr (not stdout), the last good state written.
out = f"{scratch}/lsqr_fails"
p = common.run(exe, ["-scene", "chain", "-n_particles", 6, "-model", "mdi", "-contact_ksp_max_it", 1,
                     "-ts_max_steps", 5, "-output_interval", 1], out, check=False)
err = stderr_lines(p)
expect(p.returncode == 2 and len(err) == 1 and "-contact_ksp_max_it" in err[0] and "did not converge" in err[0]
       and "last good state" in err[0] and "error" not in p.stdout and "PETSC" not in p.stdout + p.stderr,
       f"LSQR not converging: exit {p.returncode}, stderr {err!r}")
expect(field_steps(out) == [0] and finite(f"{out}/fields_00000000.h5"),
       f"... and the last good state (step 0) is written, finite, nothing after it ({field_steps(out)})")

out = f"{scratch}/nan_repeat"
p = common.run(exe, ["-test_nan_step", 5, "-test_nan_repeat", "-ts_max_steps", 20, "-output_interval", 1],
               out, check=False)
err = stderr_lines(p)
expect(p.returncode == 2 and len(err) == 1 and err[0].startswith("pfsinter: error: step 6")
       and "pfsinter: error" not in p.stdout, f"NaN at every attempt: exit {p.returncode}, stderr {err!r}")

# A new run into an earlier run's directory is refused; -output_clear removes only its files.
out = f"{scratch}/reused"
common.run(exe, ["-ts_max_steps", 4, "-output_interval", 1, "-checkpoint_interval", 2], out)
with open(f"{out}/notes.txt", "w") as f:
    f.write("mine\n")
before = {f: os.path.getmtime(f"{out}/{f}") for f in os.listdir(out)}
p = common.run(exe, ["-ts_max_steps", 2, "-output", out], None, check=False)
err = stderr_lines(p)
expect(p.returncode == 1 and len(err) == 1 and "option -output" in err[0] and "earlier run" in err[0]
       and "-output_clear" in err[0],
       f"a new run into an earlier run's output: exit {p.returncode}, stderr {err!r}")
expect({f: os.path.getmtime(f"{out}/{f}") for f in os.listdir(out)} == before, "... and nothing there is touched")
p = common.run(exe, ["-ts_max_steps", 2, "-output_interval", 1, "-output", out, "-output_clear"], None, check=False)
left = sorted(os.listdir(out))
expect(p.returncode == 0 and field_steps(out) == [0, 1, 2] and "notes.txt" in left
       and not any(f.startswith("checkpoint") for f in left),
       f"-output_clear: exit {p.returncode}, the old frames and checkpoints gone, other files kept: {left}")
rows = open(f"{out}/timeseries.csv").read().splitlines()
expect(len(rows) == 4, f"... and timeseries.csv holds this run's rows only ({len(rows) - 1})")
p = common.run(exe, ["-output", out, "-restart", out, "-output_clear"], None, check=False)
expect(p.returncode == 1 and "-output_clear" in p.stderr, "-output_clear with -restart is refused")

# -ts_max_steps 0: the initial state only.
out = f"{scratch}/zero_steps"
p = common.run(exe, ["-ts_max_steps", 0], out, check=False)
expect(p.returncode == 0 and field_steps(out) == [0] and "done: 0 steps" in p.stdout,
       f"-ts_max_steps 0 writes the initial state only (exit {p.returncode}, frames {field_steps(out)})")
common.finish()
