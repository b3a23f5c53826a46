"""Fourier shape descriptors of 2D outlines (dissertation chapters 2.1.1.4 and 4.3.1).

- `radius_signature` and `radius_fourier`: the (R, theta) method (Ehrlich & Weinberg 1970): 256 radii from
  the centroid at 1.40625 degree steps, expanded as R0 + sum A_n cos(n theta) + B_n sin(n theta) (equations 4.1-4.2).
  Harmonic n's amplitude sqrt(A_n^2 + B_n^2) / R0: n = 1 circularity, 2 elongation, 3 triangularity, 4 squareness.
- `complex_fourier`: Clark's (1981) descriptors of the outline traversed at constant speed (equation 2.9), which
  have no re-entrant problem.
- `texture_line`: the straight line of log10(amplitude) against log10(n) above order 8 (Meloy 1977; Bowman et
  al. 2001): a higher intercept means rougher, a steeper slope a faster decay of roughness at fine scales.
"""

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..geometry.outline import oriented, polygon_centroid, resample_closed

SIGNATURE_SAMPLES = 256


@dataclass(frozen=True)
class RadiusSignature:
    """Radii (pixel units) from the centroid at angles 2 pi k / samples; ``reentrant`` when some ray crossed the
    outline more than once (the outermost crossing is used)."""

    theta: np.ndarray
    radius: np.ndarray
    centre: np.ndarray
    reentrant: bool
    max_crossings: int


def radius_signature(outline, *, samples=SIGNATURE_SAMPLES, centre=None):
    """The (R, theta) signature of a closed outline about its area centroid.

    Parameters
    ----------
    outline : (M, 2) array_like
        Closed polygon, x and y in pixels (any orientation; the last vertex joins the first).
    samples : int, optional
        Number of equally spaced angles; 256 in the dissertation (1.40625 degree steps).
    centre : (2,) array_like, optional
        Origin of the rays (pixels); default the outline's area centroid.

    Returns
    -------
    RadiusSignature
        ``theta`` (rad), ``radius`` (pixels, the outermost crossing of each ray), ``centre``, and ``reentrant``
        when some ray crossed the outline more than once.

    Raises
    ------
    InputError
        When some ray from the centre meets no outline (the centroid lies outside the grain).

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0, 2 * np.pi, 720, endpoint=False)
    >>> circle = np.column_stack([10 * np.cos(t), 10 * np.sin(t)])
    >>> signature = radius_signature(circle)
    >>> signature.radius.shape, round(float(signature.radius.mean()), 3), signature.reentrant
    ((256,), 10.0, False)
    """
    points = oriented(np.asarray(outline, dtype=float))
    c = polygon_centroid(points) if centre is None else np.asarray(centre, dtype=float)
    theta = 2.0 * np.pi * np.arange(samples) / samples
    rel = points - c
    angle = np.unwrap(np.arctan2(rel[:, 1], rel[:, 0]))
    closed_angle = np.append(angle, angle[0] + 2 * np.pi)
    steps = np.diff(closed_angle)
    if np.all(steps > 0):
        # star-shaped and swept once: each ray meets exactly one segment, found by bisection
        phase = (theta - angle[0]) % (2 * np.pi) + angle[0]
        k = np.clip(np.searchsorted(closed_angle, phase, side="right") - 1, 0, len(points) - 1)
        a, b = points[k], points[(k + 1) % len(points)]
        d = np.column_stack([np.cos(theta), np.sin(theta)])
        e = b - a
        w = a - c
        denom = d[:, 0] * e[:, 1] - d[:, 1] * e[:, 0]
        radius = (w[:, 0] * e[:, 1] - w[:, 1] * e[:, 0]) / denom
        return RadiusSignature(theta, radius, c, False, 1)
    # General outline: each segment is crossed only by the rays inside the angle it subtends from the centre.
    a, b = points, np.roll(points, -1, axis=0)
    start = np.arctan2(a[:, 1] - c[1], a[:, 0] - c[0])
    sweep = np.angle(np.exp(1j * (np.arctan2(b[:, 1] - c[1], b[:, 0] - c[0]) - start)))  # in (-pi, pi]
    low = np.where(sweep >= 0, start, start + sweep)
    step = 2 * np.pi / samples
    first = np.ceil(low / step).astype(np.int64)  # rays in [low, low + |sweep|): a vertex belongs to one side
    end = np.ceil((low + np.abs(sweep)) / step).astype(np.int64)
    counts = np.clip(end - first, 0, None)
    segment = np.repeat(np.arange(len(points)), counts)
    ray = (first[segment] + np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)) % samples
    d = np.column_stack([np.cos(theta[ray]), np.sin(theta[ray])])
    e = (b - a)[segment]
    w = a[segment] - c
    denom = d[:, 0] * e[:, 1] - d[:, 1] * e[:, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (w[:, 0] * e[:, 1] - w[:, 1] * e[:, 0]) / denom
    ok = np.isfinite(t) & (t > 0)
    crossings = np.bincount(ray[ok], minlength=samples)
    if np.any(crossings == 0):
        raise InputError("the centroid lies outside the grain (some rays from it miss the outline): the (R, theta) "
                         "signature is undefined; use the complex Fourier descriptors")
    radius = np.zeros(samples)
    np.maximum.at(radius, ray[ok], t[ok])
    most = int(crossings.max())
    return RadiusSignature(theta, radius, c, most > 1, most)


def radius_fourier(radius):
    """R0 and the harmonic amplitudes sqrt(A_n^2 + B_n^2), n = 1 .. N/2, of a radius signature (equations 4.1-4.2).

    Parameters
    ----------
    radius : (N,) array_like
        Radii at N equally spaced angles (any length unit), as `radius_signature` gives them.

    Returns
    -------
    r0 : float
        The mean radius (units of ``radius``).
    amplitudes : (N // 2,) ndarray
        ``amplitudes[n - 1]`` is harmonic n's amplitude (units of ``radius``); divided by ``r0``, n = 1 is the
        circularity, 2 the elongation, 3 the triangularity and 4 the squareness descriptor.

    Examples
    --------
    >>> import numpy as np
    >>> theta = 2 * np.pi * np.arange(256) / 256
    >>> r0, amplitudes = radius_fourier(10 + 2 * np.cos(2 * theta) + 0.5 * np.sin(3 * theta))
    >>> round(r0, 9), amplitudes[:4].round(9).tolist()
    (10.0, [0.0, 2.0, 0.5, 0.0])
    """
    r = np.asarray(radius, dtype=float)
    n = r.size
    spectrum = np.fft.rfft(r)
    r0 = spectrum[0].real / n
    amplitude = 2.0 * np.abs(spectrum[1:]) / n
    if n % 2 == 0:
        amplitude[-1] /= 2.0  # the Nyquist term is not doubled
    return float(r0), amplitude


def complex_fourier(outline, *, points=SIGNATURE_SAMPLES):
    """Clark's (1981) Fourier descriptors of an outline traversed at constant speed (equation 2.9).

    The outline is resampled at ``points`` equally spaced arc-length positions, oriented counter-clockwise, so the
    fundamental is n = +1; the descriptors are invariant to translation, scale, rotation and starting point, and
    defined for re-entrant outlines too.

    Parameters
    ----------
    outline : (M, 2) array_like
        Closed polygon, x and y in any length unit.
    points : int, optional
        Arc-length samples (256 by default).

    Returns
    -------
    dict of int to float
        ``{n: |a_n + i b_n| / |a_1 + i b_1|}`` for n = -points/2 + 1 .. points/2, n != 0 (dimensionless);
        n = -1 carries the elongation, -2 the triangularity, -3 the squareness.

    Raises
    ------
    InputError
        When the outline has no fundamental (a degenerate outline).

    Examples
    --------
    A circle has only its fundamental; a 2:1 ellipse adds n = -1 (0.26, not the 1/3 of its angle
    parametrisation, because the outline is traversed at constant speed):

    >>> import numpy as np
    >>> t = np.linspace(0, 2 * np.pi, 720, endpoint=False)
    >>> round(complex_fourier(np.column_stack([np.cos(t), np.sin(t)]))[-1], 6)
    0.0
    >>> round(complex_fourier(np.column_stack([2 * np.cos(t), np.sin(t)]))[-1], 2)
    0.26
    """
    resampled = resample_closed(oriented(np.asarray(outline, dtype=float)), points)
    z = resampled[:, 0] + 1j * resampled[:, 1]
    coefficients = np.fft.fft(z) / points  # sum z e^{-2 pi i n m / M} / M: a counter-clockwise circle -> n = +1
    orders = np.fft.fftfreq(points, d=1.0 / points).astype(int)
    fundamental = abs(coefficients[orders == 1][0])
    if fundamental == 0:
        raise InputError("the outline has no fundamental (degenerate outline)")
    return {int(n): float(abs(c) / fundamental) for n, c in zip(orders, coefficients) if n != 0}


def texture_line(amplitudes, *, orders=(9, 64)):
    """Slope and intercept of log10(amplitude) against log10(n) over harmonics ``orders[0]`` .. ``orders[1]``.

    Orders above 64 are excluded by default: for a grain of 100 pixels radius their wavelength is under 10 pixels,
    where pixel noise and the outline's anti-staircase blur dominate.

    Parameters
    ----------
    amplitudes : (N,) array_like
        ``amplitudes[n - 1]`` is harmonic n's amplitude divided by R0 (dimensionless).
    orders : (int, int), optional
        First and last harmonic of the fit; (9, 64) by default, the orders above 8 (Meloy 1977).

    Returns
    -------
    slope, intercept : float
        Of the least-squares line (dimensionless); (nan, nan) when fewer than three amplitudes in the range are
        positive (a perfect circle).

    Examples
    --------
    >>> import numpy as np
    >>> slope, intercept = texture_line(0.1 * np.arange(1, 129) ** -2.0)
    >>> round(slope, 9), round(intercept, 9)
    (-2.0, -1.0)
    """
    low, high = orders
    amplitudes = np.asarray(amplitudes, dtype=float)
    n = np.arange(1, amplitudes.size + 1)
    keep = (n >= low) & (n <= min(high, amplitudes.size)) & (amplitudes > 0)
    if keep.sum() < 3:
        return float("nan"), float("nan")
    slope, intercept = np.polyfit(np.log10(n[keep]), np.log10(amplitudes[keep]), 1)
    return float(slope), float(intercept)
