"""The LIGGGHTS multisphere clump file: one sphere per line, ``x y z r``, '#' starts a comment."""

from pathlib import Path

import numpy as np

from ..errors import InputError


def parse_multisphere(text, *, source="clump file"):
    r"""Spheres from multisphere text: one sphere per line, ``x y z r`` (commas allowed), '#' starts a comment.

    Parameters
    ----------
    text : str
    source : str, optional
        What the text is, for messages.

    Returns
    -------
    centres : (n, 3) ndarray
    radii : (n,) ndarray
        In the text's length unit.

    Raises
    ------
    InputError
        Naming ``source`` and the line: not four numbers, NaN or infinite, a radius <= 0, or no sphere at all.

    Examples
    --------
    >>> centres, radii = parse_multisphere("# two spheres\n0 0 0 0.5\n0.3, 0, 0, 0.4\n")
    >>> centres.tolist(), radii.tolist()
    ([[0.0, 0.0, 0.0], [0.3, 0.0, 0.0]], [0.5, 0.4])
    """
    rows = []
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        fields = line.replace(",", " ").split()
        if len(fields) != 4:
            raise InputError(f"{source}, line {number}: expected 4 numbers 'x y z r', got {raw.strip()!r}")
        try:
            values = [float(f) for f in fields]
        except ValueError:
            raise InputError(f"{source}, line {number}: not a number in {raw.strip()!r}") from None
        if not np.all(np.isfinite(values)):
            raise InputError(f"{source}, line {number}: NaN or infinite value in {raw.strip()!r}")
        if values[3] <= 0:
            raise InputError(f"{source}, line {number}: radius must be > 0, got {values[3]!r}")
        rows.append(values)
    if not rows:
        raise InputError(f"{source} holds no sphere")
    data = np.array(rows, dtype=float)
    return data[:, :3].copy(), data[:, 3].copy()


def read_multisphere(path):
    """Spheres from a multisphere file (`parse_multisphere`).

    Parameters
    ----------
    path : str or path

    Returns
    -------
    centres : (n, 3) ndarray
    radii : (n,) ndarray
        In the file's length unit.

    Raises
    ------
    InputError
        Naming the file, when it cannot be read or holds a bad line.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "clump.multisphere"
    >>> write_multisphere(path, [[0, 0, 0], [0.3, 0, 0]], [0.5, 0.4])
    >>> read_multisphere(path)[1].tolist()
    [0.5, 0.4]
    """
    path = Path(path)
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read clump file {str(path)!r}: {exc}") from None
    return parse_multisphere(text, source=f"clump file {str(path)!r}")


def format_multisphere(centres, radii, *, comment=None):
    """Spheres as multisphere text: ``x y z r`` per line, 10 significant digits, a comment first if given.

    Parameters
    ----------
    centres : (n, 3) array_like
    radii : (n,) array_like
    comment : str, optional
        Written as '#' lines.

    Returns
    -------
    str

    Examples
    --------
    >>> print(format_multisphere([[0, 0, 0]], [0.5], comment="one sphere"), end="")
    # one sphere
    0 0 0 0.5
    """
    centres = np.asarray(centres, dtype=float)
    radii = np.asarray(radii, dtype=float)
    lines = [f"# {line}" for line in (comment or "").splitlines()]
    lines += [f"{x:.10g} {y:.10g} {z:.10g} {r:.10g}" for (x, y, z), r in zip(centres, radii)]
    return "\n".join(lines) + "\n"


def write_multisphere(path, centres, radii, *, comment=None):
    r"""Write spheres to a file in the LIGGGHTS multisphere format (`format_multisphere`).

    Parameters
    ----------
    path : str or path
    centres : (n, 3) array_like
    radii : (n,) array_like
    comment : str, optional

    Returns
    -------
    None

    Examples
    --------
    >>> import tempfile, pathlib
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "one.multisphere"
    >>> write_multisphere(path, [[0, 0, 0]], [0.5])
    >>> path.read_text()
    '0 0 0 0.5\n'
    """
    Path(path).write_text(format_multisphere(centres, radii, comment=comment))
