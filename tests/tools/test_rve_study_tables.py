"""docs/validation.md's RVE study tables are what python/plot_size_study.py prints from the
committed runs (docs/data/rve_study/): every table row, verbatim and in order, in that section."""
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "e2e"))
from common import expect, finish  # noqa: E402

ROOT = os.path.join(HERE, "..", "..")
scratch = sys.argv[2] if len(sys.argv) > 2 else "/tmp/tools_rve_study_tables"
os.makedirs(scratch, exist_ok=True)
p = subprocess.run([sys.executable, "python/plot_size_study.py", "docs/data/rve_study", scratch, "rve_full"],
                   cwd=ROOT, capture_output=True, text=True)
expect(p.returncode == 0, f"the script runs on the committed data ({p.stderr.strip()[-200:]!r})")
rows = [ln for ln in p.stdout.splitlines() if ln.startswith("| ")]
with open(os.path.join(ROOT, "docs", "validation.md")) as f:
    doc = f.read()
start = doc.index("## The RVE study: 50")
section = doc[start:doc.index("\n## ", start + 1)].splitlines()
expect(len(rows) > 40, f"the run table, the end-time table and the size tables ({len(rows)} rows)")
at = 0
for r in rows:
    try:
        at = section.index(r, at) + 1
    except ValueError:
        expect(False, f"in validation.md's RVE section, after the row before: {r[:90]}")
        break
finish()
