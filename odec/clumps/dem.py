"""Clumps made for DEM: the shape tolerance met at the lowest cost of a simulation.

A DEM step costs about as much as the clump's sub-spheres, and the stable step is set by the smallest of them: the
Rayleigh time under Hertz contacts is proportional to its radius, and a sub-sphere is pushed through a mesh wall
once a contact force reaches k r_min (linear springs; `odec.shear.protocols`). So the cost of simulating one
grain goes as

    cost = n_spheres / r_min

`clump_for_dem` builds the ODEC clump at several smallest radii allowed (``min_radius_ratio``, a fraction of the
grain's equivalent radius) and keeps the cheapest one that still meets the coverage target.
"""

from dataclasses import dataclass, field

from ..errors import InputError
from .coverage import odec_clump

#: Smallest sub-sphere radii tried, as fractions of the grain's equivalent radius (0: no limit, the plain clump).
DEM_RADIUS_RATIOS = (0.0, 0.1, 0.2, 0.3, 0.4, 0.5)


@dataclass(frozen=True)
class DemClumpChoice:
    """The clump chosen for DEM and every option tried.

    ``options`` holds one dict per smallest radius tried: ``min_radius_ratio``, ``spheres``, ``smallest_radius``
    (in the mask's pixel/voxel units), ``coverage``, ``reached_target`` and ``relative_cost`` (n / r_min over that
    of the plain clump, ``min_radius_ratio`` 0); ``chosen`` is the index of the chosen one.
    """

    clump: object  # ClumpResult
    options: list = field(repr=False)
    chosen: int

    @property
    def relative_cost(self):
        return self.options[self.chosen]["relative_cost"]


def clump_for_dem(mask, *, coverage=0.95, ratios=DEM_RADIUS_RATIOS, **options):
    """The ODEC clump of a grain that meets ``coverage`` at the lowest DEM cost, n_spheres / r_min.

    Parameters
    ----------
    mask : bool ndarray
        One grain, 2D or 3D, not touching the border.
    coverage : float, optional
        Coverage target every option must meet (in (0, 1]).
    ratios : sequence of float, optional
        Smallest sub-sphere radii allowed, as fractions of the grain's equivalent radius; 0 (the plain clump) is
        always tried.
    **options
        Passed to `odec.clumps.coverage.odec_clump` (``max_spheres``, ``candidates``, ``protrusion``, ...).

    Returns
    -------
    DemClumpChoice
        The cheapest clump that reaches the target (the plain clump when no other does), and the table of options.

    Raises
    ------
    InputError
        On a bad mask or target (as `odec_clump`), or a ratio outside [0, 1).

    Examples
    --------
    >>> import numpy as np
    >>> zz, yy, xx = np.mgrid[:32, :32, :52]
    >>> grain = ((xx - 26) / 24) ** 2 + ((yy - 16) / 14) ** 2 + ((zz - 16) / 10) ** 2 <= 1  # an ellipsoid
    >>> choice = clump_for_dem(grain, coverage=0.9)
    >>> plain = choice.options[0]
    >>> choice.clump.n_spheres <= plain["spheres"], choice.relative_cost <= 1.0, choice.clump.reached_target
    (True, True, True)
    """
    ratios = sorted({0.0, *(float(r) for r in ratios)})
    for ratio in ratios:
        if not 0.0 <= ratio < 1.0:
            raise InputError(f"smallest-radius ratios must lie in [0, 1), got {ratio!r}")
    clumps, rows = [], []
    budget = options.pop("max_spheres", None)
    for ratio in ratios:
        cap = budget
        if clumps and clumps[0] is not None:
            # an option can only be cheaper than the plain clump with fewer than n0 r_min / r0 spheres, and r_min is
            # at most the largest inscribed radius: beyond that many spheres it is given up
            plain = clumps[0]
            bound = int(plain.n_spheres * float(plain.radii_vox.max()) / float(plain.radii_vox.min())) + 1
            cap = bound if budget is None else min(budget, bound)
        try:
            clump = odec_clump(mask, coverage=coverage, min_radius_ratio=ratio, max_spheres=cap, **options)
        except InputError as error:
            if ratio == 0.0:
                raise
            rows.append({"min_radius_ratio": ratio, "spheres": 0, "smallest_radius": float("nan"), "coverage": 0.0,
                         "reached_target": False, "cost": float("inf"), "note": str(error)})
            clumps.append(None)
            continue
        smallest = float(clump.radii_vox.min())
        rows.append({"min_radius_ratio": ratio, "spheres": clump.n_spheres, "smallest_radius": smallest,
                     "coverage": clump.coverage, "reached_target": clump.reached_target,
                     "cost": clump.n_spheres / smallest, "note": ""})
        clumps.append(clump)
    base = rows[0]["cost"]  # the plain clump's (ratio 0 is always tried first)
    for row in rows:
        row["relative_cost"] = row.pop("cost") / base
    candidates = [k for k, row in enumerate(rows) if row["reached_target"]] or [0]
    best = min(candidates, key=lambda k: (rows[k]["relative_cost"], rows[k]["spheres"]))
    return DemClumpChoice(clumps[best], rows, best)
