"""Every python tool meets the command-line contract on bad input (pfsinter.cli): a missing
run directory, an empty one, a time series without rows or with a malformed value, a
missing table. Each is one line on stderr naming the tool, exit 1, no traceback, and nothing
written where the output would have gone."""
import os
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "e2e"))
from common import expect, finish  # noqa: E402

PY = os.path.join(HERE, "..", "..", "python")
scratch = sys.argv[2]
shutil.rmtree(scratch, ignore_errors=True)
os.makedirs(scratch)
missing = os.path.join(scratch, "missing")
empty = os.path.join(scratch, "empty")
os.makedirs(empty)
norows = os.path.join(scratch, "norows")  # a frame-less run whose series has a header only
os.makedirs(norows)
with open(os.path.join(norows, "timeseries.csv"), "w") as f:
    f.write("step,time,strain\n")
with open(os.path.join(scratch, "runs.csv"), "w") as f:  # plot_tradeoff: a row without columns
    f.write("scene\nx\n")

CASES = [
    ("plot_run", [missing]), ("plot_run", [empty]),
    ("figures", [missing, os.path.join(missing, "img")]),
    ("plot_chains", [missing]), ("plot_chains", [empty]),
    ("chain_study", [missing]), ("chain_study", []),
    ("convergence_table", ["dt", missing, "a"]), ("convergence_table", ["bogus"]),
    ("third_phase_table", [missing]), ("third_phase_table", []),
    ("plot_relaxation", [missing]), ("plot_relaxation", [empty]),
    ("plot_tradeoff", [missing]), ("plot_tradeoff", [scratch]),
    ("plot_size_study", [missing, os.path.join(missing, "img"), "x"]),
    ("plot_resolution_study", [missing, os.path.join(missing, "img")]),
    ("interior_density", [missing]), ("interior_density", [norows]),
    ("collect_study_run", [missing, os.path.join(missing, "dest")]),
    ("compare", [missing]),
    ("response_interval_table", [missing, empty]), ("response_interval_table", [norows, norows]),
    ("response_interval_table", [missing]),
]
for tool, argv in CASES:
    p = subprocess.run([sys.executable, os.path.join(PY, tool + ".py")] + argv, capture_output=True, text=True)
    line = p.stderr.strip()
    expect(p.returncode == 1 and line.startswith(tool) and "\n" not in line and "Traceback" not in line,
           f"{tool} {' '.join(os.path.basename(a) for a in argv)}: exit 1, one line ({p.returncode}: {line[-300:]!r})")
expect(not os.path.exists(missing), "no tool created the missing directory or anything in it")
finish()
