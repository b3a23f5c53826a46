"""Atomic file writes: a uniquely named temporary file in the target folder, flushed to disk, then renamed over
the target, so no reader (and no crash) ever leaves half a file, and two writers (threads or processes) never
share a temporary file."""

import json
import os
import tempfile
from contextlib import contextmanager
from pathlib import Path


@contextmanager
def replacing_file(path, suffix=".tmp"):
    """Yield a fresh temporary path beside ``path``; on success fsync it, rename it over ``path`` and fsync the
    folder. On failure the temporary file is removed and ``path`` is left as it was."""
    path = Path(path)
    fd, name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=suffix, dir=path.parent)
    tmp = Path(name)
    try:  # mkstemp makes the file private (0600); give it the target's mode, or the usual 0644
        os.fchmod(fd, path.stat().st_mode & 0o7777 if path.exists() else 0o644)
    finally:
        os.close(fd)
    try:
        yield tmp
        with open(tmp, "rb+") as handle:
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    try:
        folder = os.open(path.parent, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(folder)
    except OSError:
        pass
    finally:
        os.close(folder)


def write_text_atomic(path, text):
    """Write ``text`` to ``path`` atomically; return the path."""
    path = Path(path)
    with replacing_file(path) as tmp:
        tmp.write_text(text)
    return path


def write_bytes_atomic(path, data):
    """Write ``data`` (bytes) to ``path`` atomically; return the path."""
    path = Path(path)
    with replacing_file(path) as tmp:
        tmp.write_bytes(data)
    return path


def save_figure_atomic(fig, path, *, dpi=110):
    """Save a matplotlib figure as PNG at ``path`` atomically, then close it."""
    import matplotlib.pyplot as plt

    path = Path(path)
    try:
        fig.tight_layout()
        with replacing_file(path, suffix=".tmp.png") as tmp:
            fig.savefig(tmp, dpi=dpi, format="png")
    finally:
        plt.close(fig)
    return path


def _json_default(value):
    if hasattr(value, "tolist"):
        return value.tolist()
    if isinstance(value, Path):
        return str(value)
    raise TypeError(f"cannot write {type(value).__name__} to JSON")


def write_json_atomic(path, data):
    """Write ``data`` as indented JSON to ``path`` atomically (numpy values and paths allowed)."""
    write_text_atomic(path, json.dumps(data, indent=2, sort_keys=True, default=_json_default) + "\n")


def update_json_atomic(path, **fields):
    """Merge ``fields`` into the JSON object at ``path`` (created if missing), atomically."""
    path = Path(path)
    data = json.loads(path.read_text()) if path.exists() else {}
    data.update(fields)
    write_json_atomic(path, data)
