"""The built-in rows of a new library: the sands of tables 3.1, 5.2-5.4 and 7.4, and the clumps of tables 7.5-7.8."""

import functools
from dataclasses import replace

from ..clumps.builtin import BUILTIN_CLUMPS
from .builtin import ALIASES, builtin_facts, builtin_samples
from ..clumps.shapes import GrainShape


def clump_row(shape, *, sample, method, settings, settings_sha256, coverage_target, coverage_achieved, source,
              equivalent_diameter_mm=None):
    """A clump as the library stores it, from a normalised grain shape.

    Parameters
    ----------
    shape : GrainShape
        Unit equivalent diameter, centre of mass at the origin.
    sample : str
    method : str
        How the clump was made (``"odec"``, ``"printed ODEC (Das)"``, ...).
    settings : dict
        The clumping settings.
    settings_sha256 : str
        `odec.library.store.settings_hash` of them.
    coverage_target, coverage_achieved : float or None
    source : str
        Where it came from (a file, a table).
    equivalent_diameter_mm : float, optional
        The real grain's size.

    Returns
    -------
    dict

    Examples
    --------
    >>> from odec.clumps.shapes import GrainShape
    >>> row = clump_row(GrainShape.sphere(), sample="spheres", method="sphere", settings={}, settings_sha256="",
    ...                 coverage_target=None, coverage_achieved=None, source="odec")
    >>> row["dimension"], row["spheres"]
    (3, [[0.0, 0.0, 0.0, 0.5]])
    """
    spheres = [[float(x), float(y), float(z), float(r)] for (x, y, z), r in zip(shape.centres, shape.radii)]
    return {"sample": sample, "dimension": shape.dimension, "method": method, "settings": settings,
            "settings_sha256": settings_sha256, "coverage_target": coverage_target,
            "coverage_achieved": coverage_achieved, "spheres": spheres, "volume_unit": float(shape.volume_unit),
            "area_unit": float(shape.area_unit) if shape.dimension == 2 else None,
            "inertia_unit": shape.inertia.tolist(), "equivalent_diameter_mm": equivalent_diameter_mm,
            "source": source}


@functools.lru_cache(maxsize=1)
def builtin_rows():
    """{"samples": [...], "aliases": {...}, "facts": [...], "clumps": [...]} for `ShapeLibrary._seed_builtin`."""

    facts = builtin_facts()
    sizes = {f.sample: int(f.value) for f in facts if f.quantity == "sample_size" and f.source == "table 5.2"}
    samples = []
    for sample in builtin_samples():
        samples.append(replace(sample, sample_size=sizes.get(sample.name)))
    clumps = []
    for key, clump in BUILTIN_CLUMPS.items():
        if clump.dimension == 2:
            shape = GrainShape.from_discs(key, clump.centres[:, :2], clump.radii)
        else:
            shape = GrainShape.from_spheres(key, clump.centres, clump.radii)
        clumps.append(clump_row(shape, sample=clump.material, method="printed ODEC (Das)",
                                settings={"builtin": key}, settings_sha256=key, coverage_target=clump.coverage,
                                coverage_achieved=None, source=clump.source))
    return {"samples": samples, "aliases": dict(ALIASES), "facts": facts, "clumps": clumps}
