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
    r"""Context manager: a fresh temporary path beside ``path`` that replaces ``path`` on success.

    On success the temporary file is flushed to disk, renamed over ``path`` and the folder is synced. On failure the
    temporary file is removed and ``path`` is left as it was.

    Parameters
    ----------
    path : str or path
        The file to (re)place; its folder must exist.
    suffix : str, optional
        Ending of the temporary file's name (some writers choose the format from it).

    Yields
    ------
    path
        The temporary file to write.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> target = pathlib.Path(tempfile.mkdtemp()) / "table.csv"
    >>> with replacing_file(target) as tmp:
    ...     _ = tmp.write_text("a,b\n1,2\n")
    >>> target.read_text()
    'a,b\n1,2\n'
    """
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
    r"""Write ``text`` to ``path`` atomically (see `replacing_file`).

    Parameters
    ----------
    path : str or path
    text : str

    Returns
    -------
    path
        ``path`` as a `pathlib.Path`.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> path = write_text_atomic(pathlib.Path(tempfile.mkdtemp()) / "note.txt", "done\n")
    >>> path.read_text()
    'done\n'
    """
    path = Path(path)
    with replacing_file(path) as tmp:
        tmp.write_text(text)
    return path


def write_bytes_atomic(path, data):
    r"""Write ``data`` to ``path`` atomically (see `replacing_file`).

    Parameters
    ----------
    path : str or path
    data : bytes

    Returns
    -------
    path
        ``path`` as a `pathlib.Path`.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> write_bytes_atomic(pathlib.Path(tempfile.mkdtemp()) / "mask.bin", b"\x01\x02").read_bytes()
    b'\x01\x02'
    """
    path = Path(path)
    with replacing_file(path) as tmp:
        tmp.write_bytes(data)
    return path


def save_figure_atomic(fig, path, *, dpi=110):
    """Save a matplotlib figure as PNG at ``path`` atomically, then close it (also when saving fails).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    path : str or path
    dpi : int, optional
        Resolution (dots per inch).

    Returns
    -------
    path
        ``path`` as a `pathlib.Path`.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import matplotlib.pyplot as plt
    >>> fig, ax = plt.subplots()
    >>> _ = ax.plot([0, 1], [0, 1])
    >>> save_figure_atomic(fig, pathlib.Path(tempfile.mkdtemp()) / "line.png", dpi=40).stat().st_size > 0
    True
    """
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
    """Write ``data`` as indented JSON with sorted keys to ``path`` atomically (numpy values and paths allowed).

    Parameters
    ----------
    path : str or path
    data : dict or list

    Returns
    -------
    None

    Raises
    ------
    TypeError
        When a value cannot be written as JSON.

    Examples
    --------
    >>> import json, tempfile, pathlib
    >>> import numpy as np
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "run.json"
    >>> write_json_atomic(path, {"radii_mm": np.array([0.1, 0.2]), "folder": pathlib.Path("runs")})
    >>> json.loads(path.read_text())
    {'folder': 'runs', 'radii_mm': [0.1, 0.2]}
    """
    write_text_atomic(path, json.dumps(data, indent=2, sort_keys=True, default=_json_default) + "\n")


def update_json_atomic(path, **fields):
    """Merge ``fields`` into the JSON object at ``path`` (created if missing), atomically.

    Parameters
    ----------
    path : str or path
    **fields
        Keys and values to set; other keys are kept.

    Returns
    -------
    None

    Examples
    --------
    >>> import json, tempfile, pathlib
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "run.json"
    >>> update_json_atomic(path, state="running")
    >>> update_json_atomic(path, seconds=12.5)
    >>> json.loads(path.read_text())
    {'seconds': 12.5, 'state': 'running'}
    """
    path = Path(path)
    data = json.loads(path.read_text()) if path.exists() else {}
    data.update(fields)
    write_json_atomic(path, data)
