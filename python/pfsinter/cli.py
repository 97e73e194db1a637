"""The tools' command-line contract: a bad input (a missing or unreadable file or directory, a
malformed table, a missing column) is one line "NAME: error: ..." on stderr and exit 1, never a
traceback. A traceback is left for what is a bug of the tool itself."""
import sys

# What a bad input raises: files and HDF5 (OSError), numbers and shapes (ValueError, IndexError),
# columns (KeyError), a table without rows (StopIteration from next()).
INPUT_ERRORS = (OSError, ValueError, KeyError, IndexError, StopIteration)


def fail(name, msg):
    """One line on stderr, exit 1."""
    print(f"{name}: error: {msg}", file=sys.stderr)
    sys.exit(1)


def describe(e):
    """A one-line description of an input error (the file it names first)."""
    if isinstance(e, OSError) and e.filename:
        return f"{e.filename}: {e.strerror or e}"
    if isinstance(e, KeyError):
        return f"no column or entry {e} (not the table this tool reads?)"
    text = " ".join(str(e).split()) or type(e).__name__
    return text


def run(name, main, *args):
    """main(*args), an input error reported by fail(); main's return value is the exit code."""
    try:
        rc = main(*args)
    except INPUT_ERRORS as e:
        fail(name, describe(e))
    sys.exit(rc or 0)


def need(name, items, what):
    """fail() unless `items` holds something: what the tool found nothing of."""
    if not items:
        fail(name, f"no {what}")
    return items
