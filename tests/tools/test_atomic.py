"""pfsinter.atomic, the tools' one way to write a file: the new contents replace the old whole
(readable by others, 0644), a failure half-way leaves the old file and no temporary file, an
unwritable target raises to the caller, and figures keep the format of their extension."""
import os
import shutil
import stat
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "e2e"))
from common import expect, finish  # noqa: E402
from pfsinter.atomic import copy_file, save_figure, write_text  # noqa: E402

scratch = sys.argv[2]
shutil.rmtree(scratch, ignore_errors=True)
os.makedirs(scratch)


def leftovers():
    return sorted(x for x in os.listdir(scratch) if x.startswith("."))


def content(path):
    with open(path, "rb") as f:
        return f.read()


# --- a write replaces the file whole, keeps "\n" as given, is world-readable ---
path = os.path.join(scratch, "table.csv")
write_text(path, "a,b\n1,2\n")
write_text(path, "a,b\n3,4\n")
expect(content(path) == b"a,b\n3,4\n" and not leftovers(), "write_text: the new contents, LF kept, no temporary")
expect(stat.S_IMODE(os.stat(path).st_mode) == 0o644, "write_text: mode 0644 (not mkstemp's 0600)")

# --- a failure half-way: the old file stays, the temporary goes, the error reaches the caller ---
try:
    write_text(path, 42)  # not text: the write itself fails, after the temporary exists
    raised = False
except TypeError:
    raised = True
expect(raised and content(path) == b"a,b\n3,4\n" and not leftovers(),
       "write_text of a bad value: raises, old file intact, no temporary")


class HalfFigure:
    """Writes part of a file, then fails, as a savefig that runs out of disk would."""
    def savefig(self, fname, **kw):
        with open(fname, "wb") as f:
            f.write(b"\x89PNG partial")
        raise OSError(28, "No space left on device")


png = os.path.join(scratch, "plot.png")
write_text(png, "old")
try:
    save_figure(HalfFigure(), png, dpi=90)
    raised = False
except OSError:
    raised = True
expect(raised and content(png) == b"old" and not leftovers(),
       "save_figure failing half-way: raises, old file intact, no temporary")

try:
    copy_file(os.path.join(scratch, "missing"), path)
    raised = False
except FileNotFoundError:
    raised = True
expect(raised and content(path) == b"a,b\n3,4\n" and not leftovers(),
       "copy_file of a missing source: raises, target intact, no temporary")
copy_file(path, os.path.join(scratch, "copy.csv"))
expect(content(os.path.join(scratch, "copy.csv")) == b"a,b\n3,4\n" and not leftovers(), "copy_file copies")

missing = os.path.join(scratch, "no_dir", "x.csv")
try:
    write_text(missing, "x")
    raised = None
except OSError as e:
    raised = e
expect(isinstance(raised, FileNotFoundError) and not os.path.exists(os.path.join(scratch, "no_dir")),
       "a target in a missing folder raises FileNotFoundError")
expect(raised is not None and raised.filename == missing,
       f"the error names the target, not the temporary: {getattr(raised, 'filename', None)}")

# --- a real figure: the extension picks the format (the temporary's name ends in .tmp.png) ---
import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

fig, ax = plt.subplots()
ax.plot([0, 1], [1, 0])
save_figure(fig, png, dpi=50)
save_figure(fig, os.path.join(scratch, "plot.svg"))
plt.close(fig)
expect(content(png)[:8] == b"\x89PNG\r\n\x1a\n" and b"<svg" in content(os.path.join(scratch, "plot.svg"))
       and not leftovers(), "save_figure: PNG for .png, SVG for .svg, no temporary")
finish()
