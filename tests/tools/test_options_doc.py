"""pfsinter-options-doc: the --check mode catches a stale reference (naming scripts/gen-docs),
--write writes exactly what it prints, and the reference lists every option of
`pfsinter -help` with its default."""
import os
import re
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "e2e"))
from common import expect, finish  # noqa: E402

tool, exe, scratch = sys.argv[1], sys.argv[2], sys.argv[3]
shutil.rmtree(scratch, ignore_errors=True)
os.makedirs(scratch)

text = subprocess.run([tool], capture_output=True, text=True, check=True).stdout
doc = os.path.join(scratch, "options.md")
p = subprocess.run([tool, "--write", doc], capture_output=True, text=True)
expect(p.returncode == 0 and open(doc).read() == text, "--write writes what the tool prints")
expect(not [f for f in os.listdir(scratch) if f != "options.md"], "--write leaves no temp file")
p = subprocess.run([tool, "--check", doc], capture_output=True, text=True)
expect(p.returncode == 0, "--check accepts the fresh file")

# One changed line in the table: stale, one line naming the file, the line and the fix.
lines = text.splitlines(keepends=True)
row = next(i for i, ln in enumerate(lines) if ln.startswith("| `-radius`"))
lines[row] = lines[row].replace("`10`", "`11`")
with open(doc, "w") as f:
    f.write("".join(lines))
p = subprocess.run([tool, "--check", doc], capture_output=True, text=True)
msg = p.stderr.strip()
expect(p.returncode == 1, f"--check fails on a changed default (exit {p.returncode})")
expect("scripts/gen-docs" in msg and f"line {row + 1}" in msg and "\n" not in msg,
       f"one line naming the line and scripts/gen-docs: {msg!r}")
with open(doc, "w") as f:
    f.write(text + "| `-extra` | real | | | | |\n")
p = subprocess.run([tool, "--check", doc], capture_output=True, text=True)
expect(p.returncode == 1, "--check fails on an extra trailing row")
p = subprocess.run([tool, "--check", os.path.join(scratch, "missing.md")], capture_output=True,
                   text=True)
expect(p.returncode == 1 and "missing.md" in p.stderr, "--check names a missing file")
p = subprocess.run([tool, "--bogus"], capture_output=True, text=True)
expect(p.returncode == 1 and "usage" in p.stderr, "unknown argument: usage line, exit 1")

# The reference covers the program's own -help, option by option, defaults included.
env = dict(os.environ)
help_text = subprocess.run([exe, "-help"], capture_output=True, text=True, env=env).stdout
opts = re.findall(r"^  -(\S+) <\w+> default (\S+)", help_text, re.M)
expect(len(opts) >= 20, f"pfsinter -help lists {len(opts)} options")
table = {m.group(1): m.group(2) for m in re.finditer(r"^\| `-(\S+)` \| \w+ \| `?([^|`]*)`? \|",
                                                     text, re.M)}
missing = [n for n, _ in opts if n not in table]
expect(not missing, f"every -help option is in the reference (missing: {missing})")
wrong = [n for n, d in opts if n in table and (table[n] or "(none)") != d]
expect(not wrong, f"defaults agree with -help (differ: {wrong})")
expect(len(table) == len(opts), f"no option in the reference that -help lacks ({len(table)})")
# -help: pfsinter's own, grouped, before (and without) PETSc's generic help; once on 2 ranks.
expect(help_text.startswith("pfsinter: phase-field simulation"), "-help starts with pfsinter's line")
expect("PETSc programs" not in help_text and "-on_error_abort" not in help_text,
       "no generic PETSc help in -help")
groups = ["\nScene\n", "\nModel and grain motion\n", "\nMDi (-model mdi)\n", "\nTime stepping\n",
          "\nOutput and restart\n", "\nTesting and checks\n", "\nPETSc options that apply"]
where = [help_text.find(g) for g in groups]
expect(all(w >= 0 for w in where) and where == sorted(where), f"-help groups in order: {where}")
expect(all(f"## {g.strip()}" in text for g in groups[:-1]) and "## PETSc options" in text,
       "docs/options.md has the same groups")
expect("-contact_*" in help_text and "-snes_*" in help_text and "-log_view" in help_text,
       "-help lists the PETSc prefixes that apply")
mpiexec = os.environ.get("MPIEXEC", "mpiexec")
two = subprocess.run([mpiexec, "--oversubscribe", "-n", "2", exe, "-help"], capture_output=True, text=True,
                     env=env)
expect(two.returncode == 0 and two.stdout.count("\nScene\n") == 1 and two.stdout == help_text,
       f"mpirun -n 2 pfsinter -help prints it once (exit {two.returncode})")
finish()
