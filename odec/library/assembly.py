"""DEM assemblies drawn from a library sample: which clump shapes go into which size class.

Chapter 5.3: when a sand shows no relationship between grain size and grain shape, shapes may be drawn at random
irrespective of size; when it does, each size class takes the shapes of grains of that size. odec decides from the
sample's own described grains (at least `MIN_GRAINS_FOR_VERDICT`, the size-shape regressions of
`odec.stats.size_shape_verdict`); with fewer it assumes no relationship, as the dissertation found for all six
sands it tested (table 5.5), and says so.
"""

import re
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..validation import positive_integer
from ..clumps.shapes import GrainMixture, GrainShape
from ..stats import size_shape_verdict

MIN_GRAINS_FOR_VERDICT = 10
VERDICT_DESCRIPTORS = {2: ("circularity_h1", "elongation_h2", "triangularity_h3", "squareness_h4"),
                       3: ("flatness", "elongation", "wadell_sphericity")}


@dataclass(frozen=True)
class Assembly:
    """The grain shapes of a DEM sample: a GrainShape (one clump) or GrainMixture, and how they were chosen."""

    shape: object
    clump_ids: tuple
    size_shape: str  # "relationship", "no relationship" or "no relationship (assumed)"
    note: str


def slug(text):
    """A lower-case name safe in paths and LIGGGHTS comments: runs of other characters become one hyphen.

    Parameters
    ----------
    text : str

    Returns
    -------
    str
        ``"sample"`` when nothing is left.

    Examples
    --------
    >>> slug("Daytona Beach (FL)")
    'daytona-beach-fl'
    """
    return re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-") or "sample"


def grain_shape(row, name):
    """A library clump row as a normalised grain shape (unit equivalent diameter, centre of mass at the origin).

    Parameters
    ----------
    row : dict
        A clump row of the library (``spheres``, ``inertia_unit``, ``volume_unit``, ``dimension``, ...).
    name : str
        The shape's name in run folders and tables.

    Returns
    -------
    GrainShape
    """

    spheres = row["spheres"]
    return GrainShape(name, spheres[:, :3].copy(), spheres[:, 3].copy(), row["inertia_unit"], False,
                      dimension=int(row["dimension"]), volume_unit=float(row["volume_unit"]),
                      area_unit=float(row["area_unit"]) if row["area_unit"] is not None else np.pi / 4)


def size_shape_of(library, sample_id, dimension):
    """Whether a sample's grains show a size-shape relationship, and why that verdict.

    Fewer than `MIN_GRAINS_FOR_VERDICT` described grains give "no relationship (assumed)", as the dissertation found
    for its six sands (chapter 5.3, table 5.5); otherwise the regressions of `odec.stats` decide.

    Parameters
    ----------
    library : ShapeLibrary
    sample_id : int
    dimension : {2, 3}

    Returns
    -------
    verdict : str
        ``"relationship"``, ``"no relationship"`` or ``"no relationship (assumed)"``.
    note : str
        One sentence on the grains and descriptors behind the verdict.
    """

    sets = library.descriptor_sets(sample_id, dimension=dimension)
    table = library.descriptor_table(sample_id, sets[0]) if sets else None
    if table is None or len(table) < MIN_GRAINS_FOR_VERDICT:
        n = 0 if table is None else len(table)
        return "no relationship (assumed)", (
            f"{n} described {dimension}D grain(s), fewer than {MIN_GRAINS_FOR_VERDICT}: no size-shape relationship "
            f"assumed, as the dissertation found for its six sands (chapter 5.3, table 5.5)")
    table = table.drop_duplicates("grain_id", keep="last")
    verdicts = size_shape_verdict(table, descriptors=list(VERDICT_DESCRIPTORS[dimension]))
    per = verdicts.groupby("descriptor")["verdict"].first()
    related = [d for d, v in per.items() if v == "relationship"]
    if related:
        return "relationship", (f"{len(table)} grains: size-shape relationship in {', '.join(related)} "
                                f"(R^2 >= 0.1, p < 0.05); shapes drawn per size class")
    return "no relationship", (f"{len(table)} grains: no size-shape relationship ({', '.join(per.index)}); "
                               f"shapes drawn irrespective of size")


def draw_assembly(library, sample, n_classes, *, dimension=3, shapes=8, seed=1, coverage=None):
    """The grain shapes of a DEM sample of a library ``sample``: up to ``shapes`` clumps, seeded.

    Without a size-shape relationship every size class draws from all clumps; with one, the clumps are sorted by
    size and each class draws from its own size range.

    Parameters
    ----------
    library : ShapeLibrary
    sample : str
        The sample's name (or an alias the tables use).
    n_classes : int
        Size classes of the test's gradation.
    dimension : {2, 3}, optional
    shapes : int, optional
        At most this many different clumps.
    seed : int, optional
    coverage : float, optional
        Keep only clumps made for this coverage target.

    Returns
    -------
    Assembly
        The shape (one clump) or mixture, the clumps' ids, the size-shape verdict and a note.

    Raises
    ------
    InputError
        When the sample has no clump of that dimension (and coverage), or too few sized clumps for a relationship.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from odec.library.store import open_library
    >>> library = open_library(pathlib.Path(tempfile.mkdtemp()) / "library.sqlite", write=True)
    >>> assembly = draw_assembly(library, "Daytona Beach", 5)
    >>> assembly.shape.name, len(assembly.shape.radii), assembly.size_shape
    ('daytona-beach-3d-c2', 39, 'no relationship (assumed)')
    """

    sample_row = library.sample(sample)
    shapes = positive_integer("shapes per assembly", shapes)
    n_classes = positive_integer("size classes", n_classes)
    rows = library.clumps(sample_row["id"], dimension=dimension)
    if coverage is not None:
        rows = [r for r in rows if r["coverage_target"] is not None and abs(r["coverage_target"] - coverage) < 1e-9]
    if not rows:
        raise InputError(f"sample {sample_row['name']!r} has no {dimension}D clumps"
                         + (f" at coverage {coverage:g}" if coverage is not None else "")
                         + "; add grains with 'odec library add'")
    verdict, note = size_shape_of(library, sample_row["id"], dimension)
    rng = np.random.default_rng([int(seed), 0xA55E])
    base = f"{slug(sample_row['name'])}-{dimension}d"
    if verdict == "relationship":
        sized = [r for r in rows if r["grain_id"] is not None]
        sizes = {g["id"]: g["equivalent_diameter_mm"] for g in library.grains(sample_row["id"], dimension=dimension)}
        sized.sort(key=lambda r: sizes[r["grain_id"]])
        bins = np.array_split(np.arange(len(sized)), n_classes)
        per_class = max(1, shapes // n_classes)
        chosen, shares = [], []
        for k, members in enumerate(bins):
            if len(members) == 0:
                raise InputError(f"sample {sample_row['name']!r} has {len(sized)} sized clumps, fewer than the "
                                 f"{n_classes} size classes")
            picks = rng.choice(members, size=min(per_class, len(members)), replace=False)
            for p in sorted(picks):
                chosen.append(sized[p])
                column = np.zeros(n_classes)
                column[k] = 1.0 / len(picks)
                shares.append(column)
        shares = np.asarray(shares)
    else:
        picks = sorted(rng.choice(len(rows), size=min(shapes, len(rows)), replace=False))
        chosen = [rows[p] for p in picks]
        shares = np.full((len(chosen), n_classes), 1.0 / len(chosen))
    members = tuple(grain_shape(r, f"{base}-c{r['id']}") for r in chosen)
    ids = tuple(int(r["id"]) for r in chosen)
    sources = "; ".join(sorted({r["source"] for r in chosen}))
    note = f"{note}; {len(chosen)} of {len(rows)} clumps ({sources})"
    if len(members) == 1:
        return Assembly(members[0], ids, verdict, note)
    mixture = GrainMixture(f"{base}-mix{len(members)}-s{int(seed)}", members, tuple(map(tuple, shares)), note)
    return Assembly(mixture, ids, verdict, note)
