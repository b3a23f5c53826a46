"""Readers of what LIGGGHTS writes: log thermo blocks, ``fix print`` histories, ``dump custom`` and ``dump local``.

They need no run and no binary: each takes a path (or text) and returns pandas DataFrames. A file cut short
(a dump frame with fewer rows than it announced, a history row with a missing column, a last line without its
newline) raises ParseError naming the file and line; nothing is silently shortened. A file cut exactly between two
records reads as the records it holds: whoever knows how many there should be checks the count
(`odec.shear.run.read_shear_test` does, exactly).
"""

import gzip
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import ParseError
from .markers import STAGE


_BINARY = re.compile(r"[\x00-\x08\x0e-\x1f\x7f]")


def _read_text(source):
    """Text of a path (plain or .gz) or of a string holding the text itself; returns (text, name).

    Refuses binary data (control characters LIGGGHTS never writes) with ParseError."""
    text, name = _raw_text(source)
    bad = _BINARY.search(text)
    if bad:
        line = text.count("\n", 0, bad.start()) + 1
        raise ParseError(f"{name}, line {line}: binary data ({bad.group()!r}), not a LIGGGHTS text file")
    return text, name


def _raw_text(source):
    if isinstance(source, Path) or (isinstance(source, str) and "\n" not in source):
        path = Path(source)
        try:
            raw = path.read_bytes()
        except OSError as exc:
            raise ParseError(f"cannot read {str(path)!r}: {exc}") from None
        if path.suffix == ".gz":
            try:
                raw = gzip.decompress(raw)
            except (OSError, EOFError) as exc:
                raise ParseError(f"{str(path)!r} is not valid gzip: {exc}") from None
        try:
            return raw.decode("utf-8"), str(path)
        except UnicodeDecodeError:
            raise ParseError(f"{str(path)!r} is not text (binary data)") from None
    return source, "<text>"


def _complete_lines(text, name):
    """The lines of a data file, refusing one whose last line was cut (no final newline): a cut number still
    parses, as a wrong value."""
    if text and not text.endswith("\n"):
        lines = text.splitlines()
        raise ParseError(f"{name}, line {len(lines)}: the file ends in the middle of a line "
                         f"({lines[-1][:40]!r}): it was cut while being written")
    return text.splitlines()


def _numbers(fields, name, number):
    try:
        return [float(f) for f in fields]
    except ValueError:
        raise ParseError(f"{name}, line {number}: non-numeric value in {' '.join(fields)!r}") from None


def parse_log_thermo(source):
    r"""Thermo blocks of a LIGGGHTS log, one DataFrame per ``run``, columns named as in the header row.

    A block whose run was cut off (no ``Loop time`` line) is returned too, with ``df.attrs["complete"] = False``;
    a last line cut mid-way (no final newline) is not read as a row.

    Parameters
    ----------
    source : str or path
        A log file (plain or ``.gz``), or the log's text itself (any string holding a newline).

    Returns
    -------
    list of DataFrame

    Raises
    ------
    ParseError
        When the file cannot be read or holds binary data.

    Examples
    --------
    >>> log = ("Step Atoms KinEng\n"
    ...        "0 800 0\n"
    ...        "1000 800 1.5e-09\n"
    ...        "Loop time of 2.5 on 1 procs for 1000 steps with 800 atoms\n")
    >>> [block] = parse_log_thermo(log)
    >>> block["KinEng"].tolist(), block.attrs["complete"]
    ([0.0, 1.5e-09], True)
    """
    text, name = _read_text(source)
    blocks = []
    header = None
    rows = []
    lines = text.splitlines()
    if text and not text.endswith("\n"):
        lines = lines[:-1]
    for number, line in enumerate(lines, start=1):
        fields = line.split()
        if fields[:1] == ["Step"]:
            header, rows = fields, []
            continue
        if header is None:
            continue
        if line.startswith("Loop time"):
            blocks.append(_thermo_frame(header, rows, complete=True))
            header = None
            continue
        if len(fields) == len(header):
            try:
                rows.append([float(f) for f in fields])
                continue
            except ValueError:
                pass
        # Anything else inside a block (warnings, insertion progress) is not a thermo row.
    if header is not None:
        blocks.append(_thermo_frame(header, rows, complete=False))
    return blocks


_LOOP_TIME = re.compile(r"^Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")


def parse_stage_costs(source):
    r"""Time and work per stage of an odec run, from its LIGGGHTS log.

    Stages are named by the ``ODEC_STAGE name`` lines the odec script prints; loops before the first are ``start``.

    Parameters
    ----------
    source : str or path
        A log file (plain or ``.gz``), or its text.

    Returns
    -------
    DataFrame
        One row per stage in the order met; columns ``stage``, ``seconds`` (LIGGGHTS' loop time), ``steps`` and
        ``atom_steps`` (atoms times steps, summed over the stage's ``run`` commands).

    Examples
    --------
    >>> log = ("ODEC_STAGE settle\n"
    ...        "Loop time of 2.0 on 1 procs for 1000 steps with 800 atoms\n"
    ...        "ODEC_STAGE shear\n"
    ...        "Loop time of 3.0 on 1 procs for 500 steps with 800 atoms\n"
    ...        "Loop time of 1.0 on 1 procs for 500 steps with 800 atoms\n")
    >>> parse_stage_costs(log).values.tolist()
    [['settle', 2.0, 1000, 800000], ['shear', 4.0, 1000, 800000]]
    """
    text, _ = _read_text(source)
    stage, order, totals = "start", [], {}
    for line in text.splitlines():
        marker = STAGE.match(line)
        if marker:
            stage = marker.group(1)
            continue
        match = _LOOP_TIME.match(line)
        if match is None:
            continue
        seconds, steps, atoms = float(match[1]), int(match[3]), int(match[4])
        if stage not in totals:
            order.append(stage)
            totals[stage] = [0.0, 0, 0]
        total = totals[stage]
        total[0] += seconds
        total[1] += steps
        total[2] += steps * atoms
    return pd.DataFrame([(name, *totals[name]) for name in order],
                        columns=["stage", "seconds", "steps", "atom_steps"])


def _thermo_frame(header, rows, *, complete):
    frame = pd.DataFrame(rows, columns=header)
    if "Step" in frame:
        frame["Step"] = frame["Step"].astype(np.int64)
    frame.attrs["complete"] = complete
    return frame


def parse_fix_print(source):
    r"""A ``fix print ... title "a b c" file F`` history: a DataFrame with the title's column names.

    Parameters
    ----------
    source : str or path
        A history file (plain or ``.gz``), or its text.

    Returns
    -------
    DataFrame
        A ``step`` column is made integer.

    Raises
    ------
    ParseError
        Naming the file and line: empty, no column names, a row with too few or too many values, a non-number, or
        a last line without its newline (the file was cut while being written).

    Examples
    --------
    >>> history = parse_fix_print("# step shear_disp tau\n0 0 0\n100 1e-06 5200.5\n")
    >>> history.dtypes["step"].kind, history["tau"].tolist()
    ('i', [0.0, 5200.5])
    >>> parse_fix_print("# step tau\n0 0\n100\n")
    Traceback (most recent call last):
    ...
    odec.errors.ParseError: <text>, line 3: 1 values for 2 columns
    """
    text, name = _read_text(source)
    lines = _complete_lines(text, name)
    if not lines:
        raise ParseError(f"{name} is empty: no history header")
    columns = lines[0].lstrip("#").split()
    if not columns:
        raise ParseError(f"{name}, line 1: no column names")
    rows = []
    for number, line in enumerate(lines[1:], start=2):
        fields = line.split()
        if not fields or line.startswith("#"):
            continue
        if len(fields) != len(columns):
            raise ParseError(f"{name}, line {number}: {len(fields)} values for {len(columns)} columns")
        rows.append(_numbers(fields, name, number))
    frame = pd.DataFrame(rows, columns=columns)
    if "step" in frame:
        frame["step"] = frame["step"].astype(np.int64)
    return frame


@dataclass
class DumpFrame:
    """One snapshot of a dump: its step, box bounds ((3, 2) array) and data (DataFrame)."""

    step: int
    box: np.ndarray
    data: pd.DataFrame


def _parse_dump(source, count_item, data_item):
    text, name = _read_text(source)
    lines = _complete_lines(text, name)
    frames = []
    i = 0

    def expect(item):
        nonlocal i
        if i >= len(lines) or not lines[i].startswith(item):
            found = lines[i] if i < len(lines) else "end of file"
            raise ParseError(f"{name}, line {i + 1}: expected {item!r}, found {found!r}")
        i += 1

    while i < len(lines):
        if not lines[i].strip():
            i += 1
            continue
        expect("ITEM: TIMESTEP")
        try:
            step = int(lines[i])
        except (IndexError, ValueError):
            raise ParseError(f"{name}, line {i + 1}: bad timestep") from None
        i += 1
        expect(count_item)
        try:
            count = int(lines[i])
        except (IndexError, ValueError):
            raise ParseError(f"{name}, line {i + 1}: bad entry count") from None
        i += 1
        expect("ITEM: BOX BOUNDS")
        box = []
        for _ in range(3):
            if i >= len(lines):
                raise ParseError(f"{name}: file ends inside the box bounds of step {step}")
            bounds = lines[i].split()[:2]
            if len(bounds) != 2:
                raise ParseError(f"{name}, line {i + 1}: a box bound needs a low and a high value, got "
                                 f"{lines[i]!r}")
            box.append(_numbers(bounds, name, i + 1))
            i += 1
        if i >= len(lines) or not lines[i].startswith(data_item):
            raise ParseError(f"{name}, line {i + 1}: expected {data_item!r}")
        columns = lines[i][len(data_item):].split()
        i += 1
        if i + count > len(lines):
            raise ParseError(f"{name}: step {step} announces {count} rows but the file ends after "
                             f"{len(lines) - i}")
        rows = []
        for number in range(i, i + count):
            fields = lines[number].split()
            if len(fields) != len(columns):
                raise ParseError(f"{name}, line {number + 1}: {len(fields)} values for {len(columns)} columns")
            rows.append(_numbers(fields, name, number + 1))
        i += count
        data = pd.DataFrame(rows, columns=columns)
        for column in ("id", "mol", "type"):
            if column in data:
                data[column] = data[column].astype(np.int64)
        frames.append(DumpFrame(step=step, box=np.array(box), data=data))
    if not frames:
        raise ParseError(f"{name} holds no dump frame")
    return frames


def parse_dump_custom(source):
    r"""Frames of a ``dump custom`` file (``ITEM: ATOMS`` columns, e.g. ``id mol type x y z radius``).

    Parameters
    ----------
    source : str or path
        A dump file (plain or ``.gz``), or its text.

    Returns
    -------
    list of DumpFrame
        ``id``, ``mol`` and ``type`` columns are made integer.

    Raises
    ------
    ParseError
        Naming the file and line: a frame with fewer rows than it announces, a row of the wrong width, a non-number,
        a cut last line, or no frame at all.

    Examples
    --------
    >>> dump = ("ITEM: TIMESTEP\n100\nITEM: NUMBER OF ATOMS\n2\n"
    ...         "ITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\n"
    ...         "ITEM: ATOMS id type x y z radius\n"
    ...         "1 1 0.2 0.5 0.5 0.1\n2 1 0.4 0.5 0.5 0.1\n")
    >>> [frame] = parse_dump_custom(dump)
    >>> frame.step, frame.data["x"].tolist(), frame.box.shape
    (100, [0.2, 0.4], (3, 2))
    """
    return _parse_dump(source, "ITEM: NUMBER OF ATOMS", "ITEM: ATOMS")


def parse_dump_local(source):
    r"""Frames of a ``dump local`` file (``ITEM: ENTRIES`` columns, e.g. contact pairs ``c_contacts[1] c_contacts[2]``).

    Parameters
    ----------
    source : str or path
        A dump file (plain or ``.gz``), or its text.

    Returns
    -------
    list of DumpFrame

    Raises
    ------
    ParseError
        As `parse_dump_custom`.

    Examples
    --------
    >>> dump = ("ITEM: TIMESTEP\n0\nITEM: NUMBER OF ENTRIES\n1\n"
    ...         "ITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\n"
    ...         "ITEM: ENTRIES c_contacts[1] c_contacts[2]\n1 2\n")
    >>> parse_dump_local(dump)[0].data.values.tolist()
    [[1.0, 2.0]]
    """
    return _parse_dump(source, "ITEM: NUMBER OF ENTRIES", "ITEM: ENTRIES")
