"""Atomic file writes for the tools: a reader sees the old file or the whole new one, never a
part. Each writes a temporary file in the target's directory (same file system, so the rename
is atomic), syncs it and renames it over the target; on any error the temporary file is
removed and the target is untouched."""
import contextlib
import os
import shutil
import tempfile


@contextlib.contextmanager
def _replacing(path, suffix=""):
    """Yields a temporary path beside `path`; on a clean exit it is synced and renamed to
    `path`, on an error removed. A unique name, so concurrent writers do not collide."""
    path = os.fspath(path)
    tmp = None
    try:
        fd, tmp = tempfile.mkstemp(prefix="." + os.path.basename(path) + ".",
                                   suffix=".tmp" + suffix, dir=os.path.dirname(path) or ".")
        os.close(fd)
        yield tmp
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())
        os.chmod(tmp, 0o644)  # mkstemp's 0600 would make the data unreadable to others
        os.replace(tmp, path)
    except OSError as e:
        _remove(tmp)
        # The caller asked for `path`: an error of the temporary (not creatable in an unwritable
        # or missing folder, a full disk) names `path`, not a hidden name the caller never saw.
        if tmp is None or e.filename == tmp:
            raise OSError(e.errno, e.strerror, path) from None
        raise
    except BaseException:
        _remove(tmp)
        raise


def _remove(tmp):
    if tmp is not None:
        with contextlib.suppress(FileNotFoundError):
            os.remove(tmp)


def write_text(path, text):
    """Writes `text` to `path` atomically (newlines as given)."""
    with _replacing(path) as tmp:
        with open(tmp, "w", newline="") as f:
            f.write(text)


def copy_file(src, dst):
    """Copies the contents of `src` to `dst` atomically."""
    with _replacing(dst) as tmp:
        shutil.copyfile(src, tmp)


def save_figure(fig, path, **savefig_kw):
    """fig.savefig to `path` atomically; the format follows path's extension."""
    ext = os.path.splitext(os.fspath(path))[1]
    with _replacing(path, ext) as tmp:
        fig.savefig(tmp, format=ext[1:] or None, **savefig_kw)
