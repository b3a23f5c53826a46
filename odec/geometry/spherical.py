"""Spherical-harmonic expansion of a grain surface, R(theta, phi) about its centroid (chapter 2.1.2.1).

Same convention as `odec.geometry.harmonics` (VCCTL): r = Re sum a_nm Y_n^m with scipy's orthonormal
``sph_harm_y`` (Condon-Shortley phase), theta the polar angle from the third array axis, phi the azimuth from the
first. Real r means a_{n,-m} = (-1)^m conj(a_nm), so the fit solves for a_n0 and the real and imaginary parts of
a_nm (m > 0): (degree + 1)^2 unknowns, by least squares on surface points.
"""

import functools
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from .harmonics import normalised_legendre, sh_radius


def to_spherical(points):
    """Spherical coordinates of points relative to the centre.

    Parameters
    ----------
    points : (N, 3) ndarray
        (x, y, z) = array axes 0, 1, 2 (length unit L).

    Returns
    -------
    r : (N,) ndarray
        L.
    theta : (N,) ndarray
        Polar angle from +z (radians, in [0, pi]).
    phi : (N,) ndarray
        Azimuth from +x (radians, in [0, 2 pi)).

    Examples
    --------
    >>> import numpy as np
    >>> r, theta, phi = to_spherical(np.array([[0.0, 0.0, 2.0], [1.0, 0.0, 0.0]]))
    >>> r.tolist(), theta.round(4).tolist(), phi.tolist()
    ([2.0, 1.0], [0.0, 1.5708], [0.0, 0.0])
    """
    x, y, z = points[:, 0], points[:, 1], points[:, 2]
    r = np.sqrt(x * x + y * y + z * z)
    theta = np.arccos(np.clip(z / np.where(r > 0, r, 1.0), -1.0, 1.0))
    phi = np.mod(np.arctan2(y, x), 2 * np.pi)
    return r, theta, phi


def _design(degree, theta, phi):
    # Y_n^m = P_n^m(cos theta) e^(i m phi) / sqrt(2 pi) with the normalised P (Condon-Shortley phase included):
    # the same numbers as scipy's sph_harm_y, many times faster
    legendre = normalised_legendre(degree, np.cos(theta))
    columns, keys = [], []
    for n in range(degree + 1):
        columns.append(legendre[n, 0] / np.sqrt(2 * np.pi))
        keys.append((n, 0, "re"))
        for m in range(1, n + 1):
            scale = 2 * legendre[n, m] / np.sqrt(2 * np.pi)
            columns.extend([scale * np.cos(m * phi), -scale * np.sin(m * phi)])  # Re(a Y) = ...cos - Im a sin
            keys.extend([(n, m, "re"), (n, m, "im")])
    return np.column_stack(columns), keys


@dataclass(frozen=True)
class HarmonicFit:
    """A fitted expansion: coefficients {(n, m): complex} for -n <= m <= n, in the units of the points."""

    degree: int
    coefficients: dict = field(repr=False)
    rms_error: float  # of r at the fitted points
    max_error: float

    @property
    def mean_radius(self):
        return float(self.coefficients[(0, 0)].real / np.sqrt(4 * np.pi))

    def radius(self, theta, phi):
        """The fitted surface's radius in the directions (theta, phi), in the points' unit.

        Parameters
        ----------
        theta, phi : array_like
            Polar and azimuthal angles (rad).

        Returns
        -------
        ndarray
        """
        return sh_radius(self.coefficients, theta, phi)

    def degree_spectrum(self):
        """Energy per degree, sum_m |a_nm|^2, over |a_00|^2: the 3D counterpart of the 2D amplitude spectrum.

        Returns
        -------
        (degree + 1,) ndarray
        """
        energy = np.zeros(self.degree + 1)
        for (n, _), a in self.coefficients.items():
            energy[n] += abs(a) ** 2
        return energy / energy[0]


@functools.lru_cache(maxsize=8)
def _direction_cells(subdivisions):
    import trimesh
    from scipy.spatial import cKDTree

    return cKDTree(np.asarray(trimesh.creation.icosphere(subdivisions=subdivisions).vertices))


def _spread_in_direction(points, count, seed):
    """Indices of about ``count`` points spread evenly over the directions seen from the centre: one per
    direction cell (nearest icosphere vertex), the point nearest the cell's direction. Surface points of a flat
    grain crowd on its two faces; fitted as they come, its rim would be left to the fit's whims."""
    subdivisions = int(np.clip(np.ceil(np.log(max(count, 12) / 10) / np.log(4)), 1, 6))
    directions = points / np.linalg.norm(points, axis=1)[:, None]
    distance, cell = _direction_cells(subdivisions).query(directions)
    order = np.lexsort((distance, cell))
    first = np.ones(order.size, dtype=bool)
    first[1:] = cell[order][1:] != cell[order][:-1]
    return order[first]


def fit_function(values, theta, phi, degree):
    """Least-squares real expansion sum a_nm Y_n^m of values given at directions.

    Parameters
    ----------
    values : (N,) array_like
        The function at each direction (any unit).
    theta, phi : (N,) array_like
        Polar angle and azimuth (radians).
    degree : int
        Highest degree n.

    Returns
    -------
    dict of (int, int) to complex
        ``{(n, m): a_nm}`` with a_{n,-m} = (-1)^m conj(a_nm), in the unit of ``values``.

    Examples
    --------
    A constant 1 is a_00 Y_0^0 with a_00 = 2 sqrt(pi):

    >>> import numpy as np
    >>> directions = np.random.default_rng(0).normal(size=(4000, 3))
    >>> directions /= np.linalg.norm(directions, axis=1)[:, None]
    >>> spheroid = directions * [2.0, 1.0, 1.0]  # surface points of a prolate spheroid, semi-axes 2, 1, 1
    >>> coefficients = fit_function(np.ones(200), *to_spherical(directions[:200])[1:], 2)
    >>> round(abs(coefficients[(0, 0)]), 4), round(abs(coefficients[(2, 0)]), 6)
    (3.5449, 0.0)
    """
    design, keys = _design(int(degree), theta, phi)
    solution, *_ = np.linalg.lstsq(design, values, rcond=None)
    return _coefficients(solution, keys)


def _coefficients(solution, keys):
    coefficients = {}
    for value, (n, m, part) in zip(solution, keys):
        coefficients[(n, m)] = coefficients.get((n, m), 0j) + (value if part == "re" else 1j * value)
    for (n, m), a in list(coefficients.items()):
        if m > 0:
            coefficients[(n, -m)] = (-1) ** m * np.conj(a)
    return coefficients


def fit_harmonics(points, degree, *, oversampling=4, seed=0):
    """Least-squares expansion r(theta, phi) of surface points about the expansion centre.

    Fits points spread evenly in direction (about ``oversampling`` x (degree + 1)^2 direction cells, one point per
    cell), and measures the errors on the other points (held out from the fit, at most as many again).

    Parameters
    ----------
    points : (N, 3) array_like
        Surface points relative to the centre (length unit L).
    degree : int
        Highest degree, 0 to 60.
    oversampling : int, optional
        Direction cells per unknown.
    seed : int, optional
        Seed of the held-out sample.

    Returns
    -------
    HarmonicFit
        Coefficients (L), and the RMS and maximum error of r on the held-out points (L).

    Raises
    ------
    InputError
        On a bad degree, a point at the centre, or too few directions for the coefficients.

    Examples
    --------
    >>> import numpy as np
    >>> directions = np.random.default_rng(0).normal(size=(4000, 3))
    >>> directions /= np.linalg.norm(directions, axis=1)[:, None]
    >>> spheroid = directions * [2.0, 1.0, 1.0]  # surface points of a prolate spheroid, semi-axes 2, 1, 1
    >>> fit = fit_harmonics(spheroid, 8)
    >>> round(fit.mean_radius, 3), fit.rms_error < 0.01, fit.degree_spectrum()[:3].round(4).tolist()
    (1.209, True, [1.0, 0.0, 0.0374])
    """
    if not isinstance(degree, (int, np.integer)) or degree < 0 or degree > 60:
        raise InputError(f"spherical-harmonic degree must be a whole number in 0..60, got {degree!r}")
    points = np.asarray(points, dtype=float)
    unknowns = (degree + 1) ** 2
    r, theta, phi = to_spherical(points)
    if np.any(r == 0):
        raise InputError("a surface point lies at the expansion centre")
    chosen = _spread_in_direction(points, oversampling * unknowns, seed)
    if len(chosen) < 2 * unknowns:
        raise InputError(f"{len(points)} surface points in {len(chosen)} directions cannot fix {unknowns} "
                         f"coefficients of degree {degree}; lower the degree or use finer voxels")
    design, keys = _design(degree, theta[chosen], phi[chosen])
    solution, *_ = np.linalg.lstsq(design, r[chosen], rcond=None)
    rest = np.setdiff1d(np.arange(len(points)), chosen)
    if rest.size > len(chosen):
        rest = np.random.default_rng(seed).choice(rest, len(chosen), replace=False)
    if rest.size >= unknowns:
        residual = r[rest] - _design(degree, theta[rest], phi[rest])[0] @ solution
    else:
        residual = r[chosen] - design @ solution
    coefficients = _coefficients(solution, keys)
    return HarmonicFit(int(degree), coefficients, float(np.sqrt(np.mean(residual ** 2))),
                       float(np.abs(residual).max()))


def reconstruction_mesh(coefficients, *, subdivisions=4, centre=(0.0, 0.0, 0.0)):
    """The surface r(theta, phi) of an expansion as a triangle mesh over an icosphere of directions.

    Parameters
    ----------
    coefficients : dict of (int, int) to complex
        ``{(n, m): a_nm}`` (length unit L).
    subdivisions : int, optional
        Icosphere subdivisions (2562 vertices at 4).
    centre : (3,) array_like, optional
        Where the expansion centre goes (L).

    Returns
    -------
    vertices : (V, 3) ndarray
        L.
    faces : (F, 3) int ndarray

    Raises
    ------
    InputError
        When r <= 0 in some direction (not a star-shaped surface).

    Examples
    --------
    >>> import numpy as np
    >>> directions = np.random.default_rng(0).normal(size=(4000, 3))
    >>> directions /= np.linalg.norm(directions, axis=1)[:, None]
    >>> spheroid = directions * [2.0, 1.0, 1.0]  # surface points of a prolate spheroid, semi-axes 2, 1, 1
    >>> vertices, faces = reconstruction_mesh(fit_harmonics(spheroid, 8).coefficients)
    >>> vertices.shape, faces.shape, round(float(vertices[:, 0].max()), 2)
    ((2562, 3), (5120, 3), 1.99)
    """
    import trimesh

    sphere = trimesh.creation.icosphere(subdivisions=subdivisions)
    directions = np.asarray(sphere.vertices)
    _, theta, phi = to_spherical(directions)
    r = sh_radius(coefficients, theta, phi)
    if np.any(r <= 0):
        raise InputError("the expansion has r <= 0 in some direction: not a star-shaped surface")
    return np.asarray(centre) + directions * r[:, None], np.asarray(sphere.faces)
