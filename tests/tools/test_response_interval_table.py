"""docs/tradeoff.md's -gb_response_interval table is what python/response_interval_table.py
prints from the committed runs (docs/data/gb_response_interval/): every row, verbatim."""
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "e2e"))
from common import expect, finish  # noqa: E402

ROOT = os.path.join(HERE, "..", "..")
data = "docs/data/gb_response_interval"
p = subprocess.run([sys.executable, "python/response_interval_table.py"] +
                   [f"{data}/100_k{k}" for k in (1, 5, 20)], cwd=ROOT, capture_output=True, text=True)
expect(p.returncode == 0, f"the tool runs on the committed data ({p.stderr.strip()[-200:]!r})")
rows = [ln for ln in p.stdout.splitlines() if ln.startswith("| ")]
with open(os.path.join(ROOT, "docs", "tradeoff.md")) as f:
    doc = f.read().splitlines()
expect(len(rows) == 4, f"a header and three runs ({len(rows)} rows)")
for r in rows:
    expect(r in doc, f"in docs/tradeoff.md: {r[:70]}")
finish()
