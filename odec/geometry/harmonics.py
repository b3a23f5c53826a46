"""Spherical-harmonic grains in the ``n m Re Im`` format of NIST's VCCTL and Garboczi's work.

The surface is r(theta, phi) = Re sum_{n,m} a_nm Y_n^m(theta, phi), theta the polar angle from +z, phi the azimuth,
with Y_n^m the orthonormal complex harmonic with the Condon-Shortley phase (``scipy.special.sph_harm_y``); see
``../shared/data/vcctl-ma106a-fine/README.md`` for the convention. The length unit of the files is not stated.
"""

from pathlib import Path

import numpy as np
from scipy.interpolate import RegularGridInterpolator

from ..errors import InputError


def read_anm(path):
    """Read a spherical-harmonic coefficient file (VCCTL's ``n m Re Im`` lines).

    Parameters
    ----------
    path : str or path
        The file.

    Returns
    -------
    dict of (int, int) to complex
        ``{(n, m): a_nm}`` for every 0 <= n <= degree, -n <= m <= n (file units).

    Raises
    ------
    InputError
        Naming the file and line: unreadable, a line not ``n m Re Im``, NaN, an order outside [-n, n], no
        coefficient, or a coefficient missing.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "grain.dat"
    >>> _ = path.write_text(format_anm({(0, 0): 3.5, (1, -1): 0.1j, (1, 0): 0.0, (1, 1): 0.1j}))
    >>> read_anm(path)[(1, 1)]
    0.1j
    """
    path = Path(path)
    try:
        lines = path.read_text().splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read coefficient file {str(path)!r}: {exc}") from None
    coefficients = {}
    for number, line in enumerate(lines, start=1):
        fields = line.split()
        if not fields:
            continue
        if len(fields) != 4:
            raise InputError(f"{str(path)!r}, line {number}: expected 'n m Re Im', got {line.strip()!r}")
        try:
            n, m = int(fields[0]), int(fields[1])
            value = complex(float(fields[2]), float(fields[3]))
        except ValueError:
            raise InputError(f"{str(path)!r}, line {number}: not numbers: {line.strip()!r}") from None
        if not (np.isfinite(value.real) and np.isfinite(value.imag)):
            raise InputError(f"{str(path)!r}, line {number}: NaN or infinite coefficient")
        if abs(m) > n or n < 0:
            raise InputError(f"{str(path)!r}, line {number}: order m = {m} outside [-n, n] for n = {n}")
        coefficients[(n, m)] = value
    if not coefficients:
        raise InputError(f"coefficient file {str(path)!r} holds no coefficient")
    degree = max(n for n, _ in coefficients)
    missing = [(n, m) for n in range(degree + 1) for m in range(-n, n + 1) if (n, m) not in coefficients]
    if missing:
        raise InputError(f"coefficient file {str(path)!r} lacks {len(missing)} coefficient(s), first (n, m) = "
                         f"{missing[0]} (a line is missing?)")
    return coefficients


def format_anm(coefficients):
    """Coefficients as text in VCCTL's ``n m Re Im`` layout (n ascending, m from -n to n), readable by `read_anm`.

    Parameters
    ----------
    coefficients : dict of (int, int) to complex
        ``{(n, m): a_nm}``; orders left out are written as 0.

    Returns
    -------
    str

    Examples
    --------
    >>> print(format_anm({(0, 0): 3.5}), end="")
    0 0 3.500000000000e+00 0.000000000000e+00
    """
    degree = max(n for n, _ in coefficients)
    lines = []
    for n in range(degree + 1):
        for m in range(-n, n + 1):
            a = complex(coefficients.get((n, m), 0j))
            lines.append(f"{n:d} {m:d} {a.real:.12e} {a.imag:.12e}")
    return "\n".join(lines) + "\n"


def normalised_legendre(degree, x):
    """Normalised associated Legendre functions P_n^m(x), 0 <= m <= n <= degree, with the Condon-Shortley phase.

    Normalised so that the integral of P^2 over [-1, 1] is 1, by the standard stable recurrences (m = n, then
    n = m + 1, then upwards in n). The same numbers as SciPy's ``assoc_legendre_p_all(..., norm=True)``, which
    computes the negative orders too (four times slower here) and returns 1 for every degree at exactly
    x = +-1 (SciPy 1.17), putting spikes at the poles of surfaces.

    Parameters
    ----------
    degree : int
    x : array_like
        Points in [-1, 1] (cos theta).

    Returns
    -------
    ndarray
        Shape (degree + 1, degree + 1) + x.shape, indexed [n, m]; zero for m > n.

    Examples
    --------
    >>> import numpy as np
    >>> table = normalised_legendre(2, np.array([0.0, 1.0]))
    >>> table[1, 0].round(6).tolist(), table[2, 0].round(6).tolist()
    ([0.0, 1.224745], [-0.790569, 1.581139])
    """
    x = np.asarray(x, dtype=float)
    s = np.sqrt(np.clip(1.0 - x * x, 0.0, None))
    table = np.zeros((degree + 1, degree + 1) + x.shape)
    table[0, 0] = np.sqrt(0.5)
    for m in range(1, degree + 1):
        table[m, m] = -np.sqrt((2 * m + 1) / (2 * m)) * s * table[m - 1, m - 1]
    for m in range(0, degree):
        table[m + 1, m] = np.sqrt(2 * m + 3) * x * table[m, m]
    for m in range(0, degree + 1):
        for n in range(m + 2, degree + 1):
            a = np.sqrt((4 * n * n - 1) / (n * n - m * m))
            b = np.sqrt(((n - 1) ** 2 - m * m) / (4 * (n - 1) ** 2 - 1))
            table[n, m] = a * (x * table[n - 1, m] - b * table[n - 2, m])
    return table


def sh_radius(coefficients, theta, phi):
    """The surface r(theta, phi) = Re sum a_nm Y_n^m(theta, phi) of a set of coefficients.

    Computed as Re sum_{m >= 0} c_nm P_n^m(cos theta) e^(i m phi) / sqrt(2 pi) with c_n0 = a_n0 and
    c_nm = a_nm + (-1)^m conj(a_n,-m) (Y_n^-m = (-1)^m conj(Y_n^m)): exact for any coefficients, and many times
    faster than summing SciPy's ``sph_harm_y``.

    Parameters
    ----------
    coefficients : dict of (int, int) to complex
    theta, phi : array_like
        Polar angle from +z and azimuth (radians), broadcast together.

    Returns
    -------
    ndarray
        r in the coefficients' units, the broadcast shape of ``theta`` and ``phi``.

    Examples
    --------
    >>> import numpy as np
    >>> sphere = {(0, 0): 2 * np.sqrt(np.pi)}  # r = 1: a_00 Y_0^0 with Y_0^0 = 1 / (2 sqrt(pi))
    >>> sh_radius(sphere, [0.0, 1.0, 2.0], 0.5).round(12).tolist()
    [1.0, 1.0, 1.0]
    """
    theta, phi = np.broadcast_arrays(np.asarray(theta, float), np.asarray(phi, float))
    degree = max(n for n, _ in coefficients)
    c = np.zeros((degree + 1, degree + 1), dtype=complex)
    for (n, m), a in coefficients.items():
        if m >= 0:
            c[n, m] += a
        else:
            c[n, -m] += (-1) ** m * np.conj(a)
    flat_t, flat_p = theta.ravel(), phi.ravel()
    total = np.empty(flat_t.shape)
    chunk = max(1, int(64 * 2 ** 20 // ((degree + 1) ** 2 * 8)))  # about 64 MB of P_n^m at a time
    orders = np.arange(degree + 1)
    for start in range(0, flat_t.size, chunk):
        stop = start + chunk
        legendre = normalised_legendre(degree, np.cos(flat_t[start:stop]))  # (n, m, points)
        real = np.einsum("nm,nmp->mp", c.real, legendre)
        imag = np.einsum("nm,nmp->mp", c.imag, legendre)
        angle = np.outer(orders, flat_p[start:stop])
        total[start:stop] = (real * np.cos(angle) - imag * np.sin(angle)).sum(axis=0) / np.sqrt(2 * np.pi)
    return total.reshape(theta.shape)


def voxelize_sh(coefficients, *, voxels_across=100, grid=(181, 361)):
    """Voxel mask of a star-shaped spherical-harmonic grain.

    A voxel is inside when its centre's distance from the expansion centre is below r in its direction (r
    interpolated from a ``grid`` of (theta, phi)).

    Parameters
    ----------
    coefficients : dict of (int, int) to complex
    voxels_across : int, optional
        Voxels across the grain's equivalent diameter.
    grid : (int, int), optional
        Samples of theta and phi for the interpolation.

    Returns
    -------
    mask : 3D bool ndarray
    voxel_size : float
        In the coefficients' units.

    Raises
    ------
    InputError
        When r <= 0 somewhere (not a star-shaped grain).

    Examples
    --------
    >>> import numpy as np
    >>> sphere = {(0, 0): 2 * np.sqrt(np.pi)}  # r = 1: a_00 Y_0^0 with Y_0^0 = 1 / (2 sqrt(pi))
    >>> mask, h = voxelize_sh(sphere, voxels_across=20)
    >>> round(h, 3), round(float(mask.sum() * h ** 3) / (4 / 3 * np.pi), 2)
    (0.1, 1.0)
    """
    theta = np.linspace(0.0, np.pi, grid[0])
    phi = np.linspace(0.0, 2.0 * np.pi, grid[1])
    t, p = np.meshgrid(theta, phi, indexing="ij")
    r = sh_radius(coefficients, t, p)
    if np.any(r <= 0):
        raise InputError("spherical-harmonic surface has r <= 0 somewhere: not a star-shaped grain")
    volume = float(np.trapezoid(np.trapezoid(r ** 3 / 3.0 * np.sin(t), phi, axis=1), theta))
    d_eq = (6.0 * volume / np.pi) ** (1.0 / 3.0)
    h = d_eq / float(voxels_across)
    half = int(np.ceil(r.max() / h)) + 2
    axis = (np.arange(-half, half + 1)) * h
    interpolate = RegularGridInterpolator((theta, phi), r)
    mask = np.zeros((axis.size,) * 3, dtype=bool)
    y, z = np.meshgrid(axis, axis, indexing="ij")
    for i, x in enumerate(axis):  # one slab at a time keeps memory at a few slabs
        rho = np.sqrt(x * x + y * y + z * z)
        th = np.arccos(np.clip(z / np.where(rho > 0, rho, 1.0), -1.0, 1.0))
        ph = np.mod(np.arctan2(y, x), 2.0 * np.pi)
        surface = interpolate(np.stack([th.ravel(), ph.ravel()], axis=1)).reshape(rho.shape)
        mask[i] = rho < surface
    return mask, h
