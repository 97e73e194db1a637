"""The checkout stands alone: no tracked file refers to a folder beside the clone (the team's
shared/ area), which a user who clones the repository does not have.
    test_standalone_refs.py SOURCE_DIR
Exit 77 (skipped) when SOURCE_DIR is not a git checkout (e.g. an unpacked archive)."""
import os
import re
import subprocess
import sys

# Built from pieces so that this file does not match itself.
SHARED = "shar" + "ed"
PATTERNS = [re.compile(p.encode()) for p in (
    r"\.\./" + SHARED + r"\b",                 # a relative path up and into it
    r"/work/" + SHARED + r"\b",                # the absolute path of the same folder
    r"""["']\.\.["']\s*,\s*["']""" + SHARED + r"""["']""",  # the same, as os.path.join parts
)]


def hits(data):
    """(line number, line) of every line of data that matches a pattern."""
    out = []
    for no, line in enumerate(data.split(b"\n"), 1):
        if any(p.search(line) for p in PATTERNS):
            out.append((no, line.decode("utf-8", "replace").strip()))
    return out


# The scanner itself, on lines with a known answer, so a broken pattern cannot pass silently.
for text, want in ((f"packs=$here/../{SHARED}/data/packings", 1),
                   (f"see /work/{SHARED}/docs/MODEL.md", 1),
                   (f'os.path.join(d, "..", "..", "{SHARED}", "data")', 1),
                   ("set(DIR ${CMAKE_SOURCE_DIR}/data/packings)", 0),
                   (f"options table {SHARED} by the solver; ../{SHARED}d_lib", 0)):
    if len(hits(text.encode())) != want:
        print(f"FAIL: the scanner finds {len(hits(text.encode()))} reference(s) in {text!r}, not {want}")
        sys.exit(1)

src = sys.argv[1]
try:
    top = subprocess.run(["git", "-C", src, "rev-parse", "--show-toplevel"],
                         capture_output=True, text=True)
except FileNotFoundError:
    print("SKIP: git is not installed")
    sys.exit(77)
if top.returncode != 0:
    if "not a git repository" in top.stderr:
        print(f"SKIP: {src} is not a git checkout")
        sys.exit(77)
    print(f"FAIL: git rev-parse in {src}: {top.stderr.strip()}")
    sys.exit(1)
files = subprocess.run(["git", "-C", src, "ls-files", "-z"], capture_output=True, check=True).stdout
names = [n.decode() for n in files.split(b"\0") if n]

bad = []
for name in names:
    path = os.path.join(src, name)
    if not os.path.isfile(path) or os.path.islink(path):
        continue  # deleted in the working tree, or a link (its target is checked where tracked)
    with open(path, "rb") as f:
        bad += [f"{name}:{no}: {line}" for no, line in hits(f.read())]
for b in bad:
    print(b)
if not names:
    print(f"FAIL: git ls-files lists no files in {src}")
    sys.exit(1)
if bad:
    print(f"FAIL: {len(bad)} line(s) of tracked files refer to the {SHARED} folder beside the "
          "checkout; the project must carry what it needs (data/packings, docs/model.md)")
    sys.exit(1)
print(f"ok: {len(names)} tracked files, none refers to ../{SHARED} or /work/{SHARED}")
