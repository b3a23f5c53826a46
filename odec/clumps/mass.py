"""Mass properties of a union of overlapping spheres, integrated on a fine grid.

The dissertation (equation 2.17) scales the density of a clump so that the sum of its sphere masses equals the grain
mass, which double-counts every overlap in the inertia. Here the union itself is integrated: each grid cell whose centre
lies in at least one sphere counts once.
"""

from dataclasses import dataclass

import numpy as np

from ..errors import InputError


@dataclass(frozen=True)
class MassProperties:
    """Per unit density, in the clump's length unit L: volume (L^3), centre (L), inertia about the centre (L^5)."""

    volume: float
    centre: np.ndarray
    inertia: np.ndarray
    grid_cells: int

    @property
    def principal_moments(self):
        return np.linalg.eigvalsh(self.inertia)

    @property
    def equivalent_diameter(self):
        """Diameter of the sphere of equal volume (L)."""
        return float((6.0 * self.volume / np.pi) ** (1.0 / 3.0))

    def as_dict(self):
        """The properties as a JSON-ready dict (volume, centre, inertia per unit density, equivalent diameter, grid).

        Returns
        -------
        dict
        """
        return {
            "volume": self.volume,
            "centre": self.centre.tolist(),
            "inertia_per_density": self.inertia.tolist(),
            "equivalent_diameter": self.equivalent_diameter,
            "grid_cells_across": self.grid_cells,
        }


def check_spheres(centres, radii, *, name="clump"):
    """Centres and radii of a sphere set as float arrays, refusing NaN, radii <= 0 and empty input.

    Parameters
    ----------
    centres : (n, 3) array_like
        Sphere centres (length unit L).
    radii : (n,) array_like
        Radii (L).
    name : str, optional
        What the spheres are, for messages.

    Returns
    -------
    centres : (n, 3) ndarray
    radii : (n,) ndarray

    Raises
    ------
    InputError
        Naming ``name``, on wrong shapes, no sphere, NaN or infinite values, or a radius <= 0.

    Examples
    --------
    >>> centres, radii = check_spheres([[0, 0, 0], [1, 0, 0]], [1, 0.5])
    >>> centres.shape, radii.tolist()
    ((2, 3), [1.0, 0.5])
    """
    centres = np.asarray(centres, dtype=float)
    radii = np.asarray(radii, dtype=float)
    if centres.ndim != 2 or centres.shape[1] != 3 or radii.shape != (centres.shape[0],):
        raise InputError(f"{name}: centres must be (n, 3) and radii (n,), got {centres.shape} and {radii.shape}")
    if len(radii) == 0:
        raise InputError(f"{name} holds no sphere")
    if not (np.all(np.isfinite(centres)) and np.all(np.isfinite(radii))):
        raise InputError(f"{name} holds NaN or infinite values")
    if np.any(radii <= 0):
        raise InputError(f"{name} has a radius <= 0")
    return centres, radii


def cell_centres(low, cell, shape):
    """The cell centres of a regular grid along each axis: ``low[k] + cell * (i + 0.5)`` for ``i < shape[k]`` (L).

    Parameters
    ----------
    low : (d,) array_like
        The grid's lower corner (L).
    cell : float
        Cell size (L).
    shape : tuple of int
        Cells per axis.

    Returns
    -------
    list of ndarray
        One array of cell-centre coordinates (L) per axis.

    Examples
    --------
    >>> [a.tolist() for a in cell_centres([0.0, -1.0], 0.5, (2, 1))]
    [[0.25, 0.75], [-0.75]]
    """
    low = np.asarray(low, dtype=float)
    return [low[k] + cell * (np.arange(shape[k]) + 0.5) for k in range(len(shape))]


def union_grid(centres, radii, low, cell, shape, *, surface_inside=True):
    """The union of balls sampled on a regular grid: True where a cell's centre lies in some ball.

    Cell ``i`` (per axis) has its centre at ``low + cell * (i + 0.5)``. Works in 2D (discs) and 3D (spheres).

    Parameters
    ----------
    centres : (n, d) array_like
        Ball centres (length unit L).
    radii : (n,) array_like
        Radii (L).
    low : (d,) array_like
        The grid's lower corner (L).
    cell : float
        Cell size (L).
    shape : tuple of int
        Cells per axis.
    surface_inside : bool, optional
        Whether a cell centre exactly on a ball's surface counts as inside.

    Returns
    -------
    ndarray of bool
        Of ``shape``.

    Examples
    --------
    >>> int(union_grid([[0.0, 0.0]], [1.0], low=[-2, -2], cell=0.5, shape=(8, 8)).sum())  # 12 of 16 inner cells
    12
    """
    centres = np.atleast_2d(np.asarray(centres, dtype=float))
    radii = np.asarray(radii, dtype=float).reshape(-1)
    low, shape = np.asarray(low, dtype=float), np.asarray(shape, dtype=int)
    inside = np.zeros(tuple(shape), dtype=bool)
    axes = cell_centres(low, cell, shape)
    for c, r in zip(centres, radii):
        lo = np.clip(np.floor((c - r - low) / cell).astype(int), 0, shape)
        hi = np.clip(np.ceil((c + r - low) / cell).astype(int) + 1, 0, shape)
        if np.any(hi <= lo):
            continue  # the ball lies outside the grid
        offsets = np.meshgrid(*[axes[k][lo[k]:hi[k]] - c[k] for k in range(len(shape))], indexing="ij",
                              sparse=True)
        d2 = sum(o * o for o in offsets)
        ball = d2 <= r * r if surface_inside else d2 < r * r
        inside[tuple(slice(a, b) for a, b in zip(lo, hi))] |= ball
    return inside


def union_mass_properties(centres, radii, *, cells_across=160):
    """Volume, centre and inertia tensor (unit density) of the union of spheres, each overlap counted once.

    Parameters
    ----------
    centres : (n, 3) array_like
        Sphere centres (length unit L).
    radii : (n,) array_like
        Radii (L).
    cells_across : int, optional
        Grid cells across the largest extent of the union's bounding box; the relative volume error falls as
        roughly ``1 / cells_across**2`` for smooth unions (about 1e-4 at the default).

    Returns
    -------
    MassProperties
        Volume (L^3), centre (L) and inertia about the centre (L^5), per unit density.

    Raises
    ------
    InputError
        On bad spheres (`check_spheres`), or a sphere smaller than one integration cell.

    Examples
    --------
    Two unit spheres whose centres are one radius apart: the union is 1.69 sphere volumes, not 2.

    >>> import numpy as np
    >>> union = union_mass_properties([[0, 0, 0], [1, 0, 0]], [1.0, 1.0])
    >>> round(union.volume / (4 / 3 * np.pi), 3), round(float(union.centre[0]), 3)
    (1.688, 0.5)
    """
    centres, radii = check_spheres(centres, radii)
    low = (centres - radii[:, None]).min(axis=0)
    high = (centres + radii[:, None]).max(axis=0)
    h = float((high - low).max()) / cells_across
    if radii.min() < h:  # a ball this small may hold no cell centre at all: its mass would be silently wrong
        raise InputError(f"clump: its smallest sphere (r = {radii.min():.4g}) is smaller than one integration cell "
                         f"({h:.4g}) of a grid {cells_across} cells across the union, which spans "
                         f"{float((high - low).max()) / radii.min():.0f} times that radius; use a finer grid "
                         f"(cells_across) or a more compact clump")
    shape = np.ceil((high - low) / h).astype(int) + 1
    axes = cell_centres(low, h, shape)
    inside = union_grid(centres, radii, low, h, tuple(shape))
    idx = np.nonzero(inside)
    points = np.stack([axes[k][idx[k]] for k in range(3)], axis=1)
    cell = h ** 3
    volume = len(points) * cell
    centre = points.mean(axis=0)
    d = points - centre
    second = d.T @ d * cell  # integral of x_i x_j
    inertia = np.eye(3) * np.trace(second) - second
    inertia += np.eye(3) * volume * h * h / 6.0  # each cell's own moment about its centre
    return MassProperties(volume=float(volume), centre=centre, inertia=inertia, grid_cells=cells_across)


def density_scaling_properties(centres, radii):
    """The dissertation's baseline (equation 2.17): the spheres summed as if they did not overlap.

    Parameters
    ----------
    centres : (n, 3) array_like
        Sphere centres (length unit L).
    radii : (n,) array_like
        Radii (L).

    Returns
    -------
    volume : float
        Sum of the sphere volumes (L^3).
    centre : (3,) ndarray
        Volume-weighted centre (L).
    inertia : (3, 3) ndarray
        Inertia about that centre (L^5), per unit density; compare `union_mass_properties`.

    Examples
    --------
    >>> import numpy as np
    >>> volume, centre, inertia = density_scaling_properties([[0, 0, 0], [1, 0, 0]], [1.0, 1.0])
    >>> round(volume / (4 / 3 * np.pi), 3)
    2.0
    """
    centres, radii = check_spheres(centres, radii)
    vols = 4.0 / 3.0 * np.pi * radii ** 3
    centre = (vols[:, None] * centres).sum(axis=0) / vols.sum()
    d = centres - centre
    inertia = np.zeros((3, 3))
    for v, r, dv in zip(vols, radii, d):
        inertia += v * (0.4 * r * r * np.eye(3) + (dv @ dv) * np.eye(3) - np.outer(dv, dv))
    return float(vols.sum()), centre, inertia
