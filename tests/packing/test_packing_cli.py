"""pfsinter -scene packing from the command line: bad input gives one line naming the option
or file, exit 1 and no output directory; a short run starts, prints N_max and finishes."""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "e2e"))
import common  # noqa: E402
from common import expect  # noqa: E402

exe, scratch = common.args()
packings = sys.argv[3]
malformed = sys.argv[4]
p51 = f"{packings}/51particles.cloud"
base = ["-scene", "packing"]
cases = [
    (["-packing", f"{scratch}/missing.cloud"], "missing.cloud"),
    (["-packing", malformed], "malformed.cloud:4: malformed"),
    (["-packing", p51, "-dim", "2"], "-dim"),
    (["-packing", p51, "-nx", "40"], "-nx = 40"),
    (["-packing", p51, "-nz", "40", "-dim", "3"], "-nz = 40"),
    (["-packing", p51, "-padding", "3"], "-padding"),
    # N_max below the two grains a cell starts with; out of range; the dense layout's -slots.
    (["-packing", p51, "-phases_max", "1"], "option -phases_max = 1"),
    (["-packing", p51, "-phases_max", "40"], "option -phases_max = 40"),
    (["-packing", p51, "-slots", "20"], "-slots"),
    ([], "-packing"),
]
for i, (opts, name) in enumerate(cases):
    out = f"{scratch}/bad_{i}"
    p = common.run(exe, base + opts + ["-output", out], None, check=False)
    err = [ln for ln in p.stderr.strip().splitlines() if ln.strip()]
    one_line = len(err) == 1 and err[0].startswith("pfsinter: error:") and name in err[0]
    expect(p.returncode == 1 and one_line and not os.path.exists(out),
           f"{' '.join(opts)}: exit {p.returncode}, stderr {err!r}")

# A short run: the 51-grain packing at radius 8, one step on 2 ranks (no output: 3D fields
# of 1.3e6 cells take longer to write than the step).
p = common.run(exe, base + ["-packing", p51, "-radius", "8", "-ts_max_steps", "1"], None,
               nprocs=2, check=False)
print(p.stdout)
start = [ln for ln in p.stdout.splitlines() if "pfsinter: packing" in ln]
scene = [ln for ln in p.stdout.splitlines() if ln.startswith("pfsinter: scene packing")]
expect(p.returncode == 0, f"1-step run exits 0 (got {p.returncode}: {p.stderr[-300:]!r})")
expect(len(start) == 1 and "51 grains" in start[0], "the packing line names the grains")
# N_max from the initial state: 6 grains at a cell or its face neighbours at -radius 8 (the
# default neck).
expect(len(scene) == 1 and ", N_max 6 (6 grains near a cell), 51 grains" in scene[0],
       f"the scene line names N_max and why: {scene!r}")
expect("3D grid" in p.stdout and "done: 1 step to" in p.stdout, "3D run takes one step")
common.finish()
