"""The LIGGGHTS multisphere clump file: one sphere per line, ``x y z r``, '#' starts a comment."""

from pathlib import Path

import numpy as np

from ..errors import InputError


def parse_multisphere(text, *, source="clump file"):
    """Parse multisphere text into ``(centres (n, 3), radii (n,))``; refuse NaN, r <= 0 and empty input."""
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
    """Read a multisphere file; return ``(centres (n, 3), radii (n,))`` in the file's length unit."""
    path = Path(path)
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read clump file {str(path)!r}: {exc}") from None
    return parse_multisphere(text, source=f"clump file {str(path)!r}")


def format_multisphere(centres, radii, *, comment=None):
    """Render spheres as multisphere text (``x y z r`` per line, full float precision)."""
    centres = np.asarray(centres, dtype=float)
    radii = np.asarray(radii, dtype=float)
    lines = [f"# {line}" for line in (comment or "").splitlines()]
    lines += [f"{x:.10g} {y:.10g} {z:.10g} {r:.10g}" for (x, y, z), r in zip(centres, radii)]
    return "\n".join(lines) + "\n"


def write_multisphere(path, centres, radii, *, comment=None):
    """Write spheres to ``path`` in the LIGGGHTS multisphere format."""
    Path(path).write_text(format_multisphere(centres, radii, comment=comment))
