"""-scene packing: the DEM spheres barely touch, so without an initial neck no cell of a
contact reaches φ_aφ_b ≥ g_T and MDi would find no GB. The default -packing_neck (π²ε/24,
the two-particle scene's overlap) gives every geometric contact of the file a GB at t = 0
(counted from grains.csv against the file's pairs with distance ≤ r_i + r_j); -packing_neck 0
gives none."""
import os

import numpy as np

import common
from common import expect

exe, scratch = common.args()
packing = os.path.join(os.path.dirname(__file__), "..", "..", "data", "packings", "51particles.cloud")
d = np.loadtxt(packing, delimiter=",", comments="#")
x, r = d[:, :3], d[:, 3]
geometric = sum(1 for i in range(len(r)) for j in range(i + 1, len(r))
                if np.linalg.norm(x[i] - x[j]) <= r[i] + r[j])
found = {}
for neck in ("default", "0"):
    out = f"{scratch}/neck_{neck}"
    opts = ["-scene", "packing", "-packing", packing, "-radius", 8, "-ts_max_steps", 0,
            "-output_interval", 1, "-monitor_interval", 100000, "-model", "mdi"]
    if neck != "default":
        opts += ["-packing_neck", neck]
    common.run(exe, opts, out)
    rows = [g for g in (common.read_grains(out, i) for i in range(len(r))) if g]
    found[neck] = sum(int(g[0]["contacts"]) for g in rows) // 2
print(f"geometric contacts {geometric}; GB contacts at t = 0: default neck {found['default']}, neck 0 {found['0']}")
expect(found["default"] >= geometric, f"default neck: {found['default']} GB contacts >= {geometric} geometric")
expect(found["0"] == 0, "no neck: no GB region anywhere (why the option exists)")
common.finish()
