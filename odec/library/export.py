"""What ``odec library export`` and ``export-clump`` write: tables of the library, and one clump for LIGGGHTS.

`library_tables` is pure (DataFrames from an open library); the writers put them on disk atomically, as CSV
files or one Excel workbook (openpyxl, optional) laid out like the dissertation's spreadsheet: one sheet per table.
"""

import io
import json
from pathlib import Path

import numpy as np

from ..atomic import replacing_file, write_text_atomic
from ..clumps.io import format_multisphere
from ..errors import InputError

TABLES = ("samples", "facts", "grains", "descriptors_2d", "descriptors_3d", "clumps", "clump_spheres")


def library_tables(library, sample=None):
    """The library as tables, for every sample or for one.

    Parameters
    ----------
    library : ShapeLibrary
    sample : str, optional
        One sample's name; every sample when omitted.

    Returns
    -------
    dict of str to DataFrame
        ``samples``, ``facts`` (one number per table that prints it), ``grains`` (without masks), descriptors per
        dimension (one row per grain), ``clumps`` and their ``spheres`` (normalised to equivalent diameter 1, centre
        of mass at the origin).
    """
    import pandas as pd

    rows = library.samples()
    if sample is not None:
        wanted = library.sample(sample)["id"]
        rows = [r for r in rows if r["id"] == wanted]
    samples = pd.DataFrame(rows).rename(columns={"id": "sample_id"})
    facts, grains, d2, d3, clumps, spheres = [], [], [], [], [], []
    for row in rows:
        sid, name = row["id"], row["name"]
        facts += [{"sample": name, **f} for f in library.facts(sid)]
        grains += [{"sample": name, **{k: v for k, v in g.items() if k != "sample_id"}} for g in library.grains(sid)]
        for dimension, sink in ((2, d2), (3, d3)):
            for descriptor_set in library.descriptor_sets(sid, dimension=dimension):
                table = library.descriptor_table(sid, descriptor_set)
                table.insert(0, "descriptor_set", descriptor_set)
                table.insert(0, "sample", name)
                sink.append(table)
        for index_by_dim in (2, 3):
            for k, c in enumerate(library.clumps(sid, dimension=index_by_dim), start=1):
                clumps.append({"sample": name, "clump_id": c["id"], "dimension": c["dimension"], "index": k,
                               "grain_id": c["grain_id"], "method": c["method"], "source": c["source"],
                               "coverage_target": c["coverage_target"], "coverage_achieved": c["coverage_achieved"],
                               "n_spheres": c["n_spheres"], "volume_unit": c["volume_unit"],
                               "area_unit": c["area_unit"], "equivalent_diameter_mm": c["equivalent_diameter_mm"],
                               "inertia_unit": json.dumps(np.round(c["inertia_unit"], 12).tolist()),
                               "odec_version": c["odec_version"]})
                for j, (x, y, z, r) in enumerate(c["spheres"], start=1):
                    spheres.append({"clump_id": c["id"], "sphere": j, "x": x, "y": y, "z": z, "radius": r})
    return {
        "samples": samples,
        "facts": pd.DataFrame(facts, columns=["sample", "quantity", "value", "source"]),
        "grains": pd.DataFrame(grains),
        "descriptors_2d": pd.concat(d2, ignore_index=True) if d2 else pd.DataFrame(),
        "descriptors_3d": pd.concat(d3, ignore_index=True) if d3 else pd.DataFrame(),
        "clumps": pd.DataFrame(clumps),
        "clump_spheres": pd.DataFrame(spheres, columns=["clump_id", "sphere", "x", "y", "z", "radius"]),
    }


def write_tables(tables, out_dir, *, fmt="csv"):
    """Write ``tables`` into ``out_dir``: ``NAME.csv`` each, or ``library.xlsx`` with one sheet each.

    Parameters
    ----------
    tables : dict of str to DataFrame
    out_dir : str or path
        Created if missing.
    fmt : {"csv", "xlsx"}, optional
        Excel needs openpyxl (``pip install 'odec[excel]'``).

    Returns
    -------
    list of path

    Raises
    ------
    InputError
        For another format, or xlsx without openpyxl.

    Examples
    --------
    >>> import tempfile
    >>> import pandas as pd
    >>> [path.name for path in write_tables({"samples": pd.DataFrame({"name": ["a"]})}, tempfile.mkdtemp())]
    ['samples.csv']
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    if fmt == "csv":
        paths = []
        for name, table in tables.items():
            buffer = io.StringIO()
            table.to_csv(buffer, index=False)
            paths.append(write_text_atomic(out / f"{name}.csv", buffer.getvalue()))
        return paths
    if fmt == "xlsx":
        try:
            import openpyxl  # noqa: F401  (pandas' Excel writer)
        except ImportError:
            raise InputError("Excel export needs openpyxl: pip install 'odec[excel]' (or export --format csv)") \
                from None
        import pandas as pd

        target = out / "library.xlsx"
        with replacing_file(target, suffix=".tmp.xlsx") as tmp:
            with pd.ExcelWriter(tmp, engine="openpyxl") as writer:
                for name, table in tables.items():
                    (table if len(table.columns) else pd.DataFrame({"empty": []})).to_excel(
                        writer, sheet_name=name[:31], index=False)
        return [target]
    raise InputError(f"export format must be csv or xlsx, got {fmt!r}")


def clump_by_index(library, sample, dimension, index):
    """The ``index``-th (from 1) ``dimension``-D clump of ``sample``: built-in ones first, in table order.

    Parameters
    ----------
    library : ShapeLibrary
    sample : str
    dimension : {2, 3}
    index : int

    Returns
    -------
    sample_row : dict
    clump : dict
        The clump row (spheres normalised to equivalent diameter 1).

    Raises
    ------
    InputError
        When the sample has no such clump.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from odec.library.store import open_library
    >>> library = open_library(pathlib.Path(tempfile.mkdtemp()) / "library.sqlite", write=True)
    >>> sample, clump = clump_by_index(library, "Daytona Beach", 3, 1)
    >>> clump["n_spheres"], clump["source"]
    (39, 'Das, table 7.8, particle 1')
    >>> multisphere_text(sample, clump).splitlines()[1]
    '0.1720709405 0.1074932135 0.1395915435 0.292656439'
    """
    row = library.sample(sample)
    rows = library.clumps(row["id"], dimension=dimension)
    if not rows:
        raise InputError(f"sample {row['name']!r} has no {dimension}D clumps")
    if not isinstance(index, int) or not 1 <= index <= len(rows):
        raise InputError(f"clump index must be 1-{len(rows)} for the {dimension}D clumps of {row['name']!r}, "
                         f"got {index!r}")
    return row, rows[index - 1]


def multisphere_text(sample_row, clump):
    """A clump as a LIGGGHTS multisphere file: ``x y z r`` rows, normalised to equivalent diameter 1.

    Parameters
    ----------
    sample_row : dict
    clump : dict
        A clump row (`clump_by_index`).

    Returns
    -------
    str
        A comment line naming the sample, the clump and its source, then one sphere per line (discs: ``x y 0 r``).
    """
    word = "discs (x y 0 r)" if clump["dimension"] == 2 else "spheres"
    comment = (f"odec shape library: {sample_row['name']}, {clump['dimension']}D clump (library id {clump['id']}), {word}; "
               f"{clump['source']}; normalised to equivalent diameter 1, centre of mass at origin; use with "
               f"'scale D' (m)")
    spheres = clump["spheres"]
    centres = spheres[:, :3].copy()
    if clump["dimension"] == 2:  # stored in the x-z plane of the quasi-2D test; written as the plane z = 0
        centres = np.c_[centres[:, 0], centres[:, 2], np.zeros(len(centres))]
    return format_multisphere(centres, spheres[:, 3], comment=comment)
