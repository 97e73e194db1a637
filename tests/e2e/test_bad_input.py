"""Bad input: a one-line error naming the option or file, a non-zero exit, no output."""
import os

import common
from common import expect

exe, scratch = common.args()
with open(f"{scratch}/empty.cloud", "w") as f:
    f.write("# x,y,z,r\n")
with open(f"{scratch}/truncated.cloud", "w") as f:
    f.write("# x,y,z,r\n1,2,3,1\n4,5,")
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
]
for i, (opts, name) in enumerate(cases):
    out = f"{scratch}/case_{i}"
    p = common.run(exe, opts + ["-output", out] if "-output" not in opts else opts, None, check=False)
    err = [ln for ln in p.stderr.strip().splitlines() if ln.strip()]
    one_line = len(err) == 1 and err[0].startswith("pfsinter: error:") and name in err[0]
    expect(p.returncode != 0 and one_line and not os.path.exists(out),
           f"{' '.join(opts)}: exit {p.returncode}, stderr {err!r}")
common.finish()
