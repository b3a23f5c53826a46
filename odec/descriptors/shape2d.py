"""Geometric 2D shape descriptors (dissertation chapter 2.1.1), on outlines in pixel units.

Every function is pure: arrays in, numbers out. Lengths are in pixels; `odec.descriptors.describe` scales them.
"""

import numpy as np
from scipy import ndimage

from ..geometry.distance import raw_distance, snap_to_lattice
from ..geometry.outline import (convex_hull, oriented, polygon_area, polygon_centroid, polygon_perimeter,
                                polygon_second_moments, resample_closed)

#: Sides of the equivalent polygon of the shape and angularity factors; divisible by 3 and 4, so that regular
#: triangles and squares are represented exactly when the polygon starts at a corner.
EQUIVALENT_POLYGON_SIDES = 48


def equivalent_ellipse(outline):
    """Axis lengths of the ellipse with the outline's area and area second moments.

    Parameters
    ----------
    outline : (M, 2) array_like
        Closed polygon (pixels, or any length unit).

    Returns
    -------
    major, minor : float
        Full axis lengths (units of ``outline``), major >= minor.

    Examples
    --------
    >>> import numpy as np
    >>> square = np.array([[0, 0], [10, 0], [10, 10], [0, 10]], dtype=float)
    >>> [round(axis, 3) for axis in equivalent_ellipse(square)]
    [11.547, 11.547]
    """
    ixx, iyy, ixy = polygon_second_moments(oriented(outline))
    area = polygon_area(oriented(outline))
    mean = 0.5 * (ixx + iyy)
    half_gap = np.hypot(0.5 * (ixx - iyy), ixy)
    lam_major, lam_minor = (mean + half_gap) / area, max(mean - half_gap, 0.0) / area
    return float(4.0 * np.sqrt(lam_major)), float(4.0 * np.sqrt(lam_minor))


def aspect_ratio(outline):
    """Aspect ratio: major over minor axis of the equivalent ellipse (`equivalent_ellipse`).

    Parameters
    ----------
    outline : (M, 2) array_like
        Closed polygon (any length unit).

    Returns
    -------
    float
        Dimensionless, >= 1; inf for a degenerate (zero-width) outline.

    Examples
    --------
    >>> import numpy as np
    >>> round(aspect_ratio(np.array([[0, 0], [20, 0], [20, 10], [0, 10]], dtype=float)), 6)
    2.0
    """
    major, minor = equivalent_ellipse(outline)
    return float(major / minor) if minor > 0 else float("inf")


def feret_diameters(outline, *, hull=None, directions=720):
    """Maximum and minimum caliper (Feret) diameters, from the convex hull.

    The minimum is exact: it lies across a hull edge (on hulls of more than 400 vertices only the edges facing
    near the narrowest of the sampled directions are tried). The maximum is the largest extent over ``directions``
    equally spaced directions, refined over the hull vertex pairs near it (exact unless the hull has two far-apart
    diameters within a quarter degree of each other, where both lengths agree to 1e-5 anyway).

    Parameters
    ----------
    outline : (M, 2) array_like
        Closed polygon (any length unit).
    hull : (K, 2) ndarray, optional
        Its convex hull, when already computed (`convex_hull`).
    directions : int, optional
        Directions sampled for the maximum.

    Returns
    -------
    feret_max, feret_min : float
        Units of ``outline``.
    ends : tuple of two (2,) ndarray
        The hull points at the ends of the maximum diameter.

    Examples
    --------
    >>> import numpy as np
    >>> square = np.array([[0, 0], [10, 0], [10, 10], [0, 10]], dtype=float)
    >>> feret_max, feret_min, _ = feret_diameters(square)
    >>> round(feret_max, 3), round(feret_min, 3)
    (14.142, 10.0)
    """
    hull = convex_hull(np.asarray(outline, dtype=float)) if hull is None else hull
    angles = np.linspace(0.0, np.pi, directions, endpoint=False)
    projection = hull @ np.vstack([np.cos(angles), np.sin(angles)])
    best = int(np.argmax(np.ptp(projection, axis=0)))
    near = np.unique(np.concatenate([np.argsort(projection[:, best])[:4], np.argsort(projection[:, best])[-4:]]))
    candidates = hull[near]
    diff = candidates[:, None, :] - candidates[None, :, :]
    dist2 = np.einsum("ijk,ijk->ij", diff, diff)
    i, j = np.unravel_index(np.argmax(dist2), dist2.shape)
    edges = np.roll(hull, -1, axis=0) - hull
    normals = np.column_stack([-edges[:, 1], edges[:, 0]]) / np.hypot(*edges.T)[:, None]
    if len(hull) > 400:  # keep the edges whose normals lie near the narrowest of the sampled directions
        coarse = np.ptp(projection, axis=0)
        narrow = angles[np.argsort(coarse)[:3]]
        normal_angle = np.arctan2(normals[:, 1], normals[:, 0]) % np.pi
        gap = np.abs((normal_angle[:, None] - narrow[None, :] + np.pi / 2) % np.pi - np.pi / 2)
        normals = normals[np.any(gap <= 2 * np.pi / directions, axis=1)]
    widths = np.ptp(hull @ normals.T, axis=0)
    return float(np.sqrt(dist2[i, j])), float(widths.min()), (candidates[i], candidates[j])


def elongation(outline, *, samples=128, feret=None):
    """Elongation: the longest chord over the longest chord perpendicular to it (dissertation chapter 2.1.1).

    The longest chord is the maximum Feret diameter; perpendicular chords are the segments inside the outline on
    lines at right angles to it, evaluated at every vertex of the outline resampled at ``samples`` points (a chord's
    length is linear between vertices, so its maximum lies at one).

    Parameters
    ----------
    outline : (M, 2) array_like
        Closed polygon (any length unit).
    samples : int, optional
        Points of the resampled outline.
    feret : tuple, optional
        `feret_diameters`' result, when already computed.

    Returns
    -------
    float
        Dimensionless, >= 1.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0, 2 * np.pi, 720, endpoint=False)
    >>> round(elongation(np.column_stack([3 * np.cos(t), np.sin(t)])), 2)
    3.0
    """
    length, _, (p, q) = feret_diameters(outline) if feret is None else feret
    u = (q - p) / length
    v = np.array([-u[1], u[0]])
    points = resample_closed(oriented(np.asarray(outline, dtype=float)), samples)
    s = points @ u
    t = points @ v
    s_next, t_next = np.roll(s, -1), np.roll(t, -1)
    width = np.ptp(s)
    queries = s + 1e-9 * width
    lo, hi = np.minimum(s, s_next), np.maximum(s, s_next)
    crosses = (queries[:, None] >= lo[None, :]) & (queries[:, None] < hi[None, :])
    with np.errstate(divide="ignore", invalid="ignore"):
        f = (queries[:, None] - s[None, :]) / (s_next - s)[None, :]
    tc = np.where(crosses, t[None, :] + f * (t_next - t)[None, :], np.nan)
    counts = crosses.sum(axis=1)
    best = 0.0
    simple = counts == 2
    if simple.any():
        best = float(np.nanmax(np.nanmax(tc[simple], axis=1) - np.nanmin(tc[simple], axis=1)))
    for row in np.flatnonzero(counts > 2):
        values = np.sort(tc[row][np.isfinite(tc[row])])
        if values.size >= 2:
            best = max(best, float(np.max(values[1::2][: values.size // 2] - values[0::2][: values.size // 2])))
    return float(length / best) if best > 0 else float("inf")


def circularity(area, perimeter):
    """Circularity 4 pi A / P^2 (equation 2.1).

    Parameters
    ----------
    area : float
        Area (length unit squared).
    perimeter : float
        Perimeter (the same length unit).

    Returns
    -------
    float
        Dimensionless: 1 for a circle, pi / 4 for a square.

    Examples
    --------
    >>> round(circularity(100.0, 40.0), 4)
    0.7854
    """
    return float(4.0 * np.pi * area / perimeter ** 2)


def roughness(outline, *, hull=None):
    """Roughness: perimeter over convex-hull perimeter (equation 2.5, Janoo 1998).

    Parameters
    ----------
    outline : (M, 2) array_like
        Closed polygon (any length unit).
    hull : (K, 2) ndarray, optional
        Its convex hull, when already computed.

    Returns
    -------
    float
        Dimensionless, >= 1; 1 for a convex outline.

    Examples
    --------
    >>> import numpy as np
    >>> notched = np.array([[0, 0], [10, 0], [10, 10], [5, 5], [0, 10]], dtype=float)
    >>> round(roughness(notched), 4)
    1.1036
    """
    points = np.asarray(outline, dtype=float)
    hull = convex_hull(points) if hull is None else hull
    return float(polygon_perimeter(points) / polygon_perimeter(hull))


def _equivalent_polygon(outline, sides):
    points = oriented(np.asarray(outline, dtype=float))
    far = int(np.argmax(np.hypot(*(points - polygon_centroid(points)).T)))  # a corner if there is one
    polygon = resample_closed(points, sides, start=far)
    edges = np.roll(polygon, -1, axis=0) - polygon
    direction = np.unwrap(np.arctan2(edges[:, 1], edges[:, 0]))
    turning = np.diff(np.append(direction, direction[0] + 2 * np.pi))
    return direction, turning


def sukumaran_factors(outline, *, sides=EQUIVALENT_POLYGON_SIDES):
    """Shape and angularity factors (SF, AF) from one equivalent polygon.

    See `shape_factor` and `angularity_factor`, which return one each.

    Parameters
    ----------
    outline : (M, 2) array_like
        Closed polygon (any length unit).
    sides : int, optional
        Sides of the equivalent polygon (48 by default).

    Returns
    -------
    sf, af : float
        Percent.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0, 2 * np.pi, 720, endpoint=False)
    >>> [round(abs(f), 3) for f in sukumaran_factors(np.column_stack([np.cos(t), np.sin(t)]))]
    [0.0, 0.0]
    """
    direction, turning = _equivalent_polygon(outline, sides)
    ideal = direction[0] + 2 * np.pi * np.arange(sides) / sides
    alpha = np.degrees(direction - ideal)
    alpha -= np.median(alpha)
    sf = float(np.abs(alpha).sum() / (sides * 45.0) * 100.0)
    beta = 180.0 - np.degrees(turning)
    base = 360.0 ** 2 / sides
    af = float((np.sum((beta - 180.0) ** 2) - base) / (3 * 180.0 ** 2 - base) * 100.0)
    return sf, af


def shape_factor(outline, *, sides=EQUIVALENT_POLYGON_SIDES):
    """Shape factor SF (equation 2.2, Sukumaran & Ashmawy 2001): 0 for a circle, 100 for a flat grain.

    The outline becomes an equivalent polygon of ``sides`` equal arc-length sides starting at the point furthest from
    the centroid; the distortion angle of side i is its direction minus that of side i of a circle traversed the same
    way, offset by their median (the offset that minimises the sum). SF = sum |alpha_i| / (N x 45 deg) x 100.
    A strongly concave outline can exceed 100 (each |alpha_i| is at most 180 deg, so SF is at most 400).

    Parameters
    ----------
    outline : (M, 2) array_like
        Closed polygon (any length unit).
    sides : int, optional
        Sides of the equivalent polygon.

    Returns
    -------
    float
        Percent.

    Examples
    --------
    >>> import numpy as np
    >>> square = np.array([[0, 0], [10, 0], [10, 10], [0, 10]], dtype=float)
    >>> round(shape_factor(square), 1)
    50.0
    """
    return sukumaran_factors(outline, sides=sides)[0]


def angularity_factor(outline, *, sides=EQUIVALENT_POLYGON_SIDES):
    """Angularity factor AF (equation 2.3, Sukumaran & Ashmawy 2001): 0 for a circle.

    With beta_i the interior angles (degrees) of the equivalent polygon (see `shape_factor`),
    AF = (sum (beta_i - 180)^2 - 360^2 / N) / (3 x 180^2 - 360^2 / N) x 100.

    Parameters
    ----------
    outline : (M, 2) array_like
        Closed polygon (any length unit).
    sides : int, optional
        Sides of the equivalent polygon.

    Returns
    -------
    float
        Percent.

    Examples
    --------
    >>> import numpy as np
    >>> square = np.array([[0, 0], [10, 0], [10, 10], [0, 10]], dtype=float)
    >>> round(angularity_factor(square), 2)
    31.43
    """
    return sukumaran_factors(outline, sides=sides)[1]


def inscribed_circle_radius(mask):
    """Radius of the largest circle inside a mask: the largest distance to a background pixel centre, less half a
    pixel (the boundary lies half-way between pixel centres).

    Parameters
    ----------
    mask : (H, W) bool array_like
        The grain.

    Returns
    -------
    float
        Pixels.

    Examples
    --------
    A digitised disc of radius 20 (its nearest background pixel centre is 20.02 away, diagonally):

    >>> import numpy as np
    >>> yy, xx = np.mgrid[:61, :61]
    >>> round(inscribed_circle_radius((xx - 30) ** 2 + (yy - 30) ** 2 <= 20 ** 2), 1)
    19.5
    """

    largest = snap_to_lattice(raw_distance(np.pad(mask, 1)).max())  # snap only the maximum: this is a hot path
    return float(largest - 0.5)


def _circle_radius(points):
    """Radius of the least-squares (Kasa) circle through ``points``."""
    centred = points - points.mean(axis=0)
    x, y = centred[:, 0], centred[:, 1]
    design = np.column_stack([x, y, np.ones_like(x)])
    (cx2, cy2, k), *_ = np.linalg.lstsq(design, x * x + y * y, rcond=None)
    return float(np.sqrt(max(k + cx2 * cx2 / 4 + cy2 * cy2 / 4, 0.0)))


def corner_radii(outline, inscribed_radius, *, smoothing=0.1, min_smoothing_px=6.0, min_turning_deg=10.0,
                 min_sharpness=1.25):
    """Radii of the corners of an outline, after Wadell (1932) as automated by Zheng & Hryciw (2015).

    Corners are found on the outline resampled every pixel and smoothed along its length by a Gaussian of
    ``smoothing`` x the inscribed radius, at least ``min_smoothing_px`` (the pixel staircase makes curvature noisy;
    this much smoothing brings its spread on a digitised disc to about 5 %). A corner is a run of convex points whose
    curvature radius is below the inscribed radius, that turns the outline by at least ``min_turning_deg`` (shorter
    runs are pixel noise), and whose peak curvature is at least ``min_sharpness`` / inscribed radius (a corner of
    radius above 0.8 R counts as no corner). Its radius is that of the circle fitted (least squares) to the
    *unsmoothed* points of its core, where the smoothed curvature exceeds half the run's peak: the smoothing spreads
    a corner but does not move its middle. Radii are capped at the inscribed radius.

    Parameters
    ----------
    outline : (M, 2) array_like
        Closed polygon (pixels).
    inscribed_radius : float
        The grain's inscribed circle radius (pixels, `inscribed_circle_radius`).
    smoothing, min_smoothing_px, min_turning_deg, min_sharpness : float, optional
        The corner criteria above.

    Returns
    -------
    (K,) ndarray
        Corner radii (pixels); empty for a circle or an outline without corners.

    Examples
    --------
    A 100-pixel square with corners rounded to 10 pixels:

    >>> import numpy as np
    >>> t = np.linspace(0, np.pi / 2, 60)
    >>> arc = np.column_stack([10 * np.cos(t), 10 * np.sin(t)])
    >>> corners = [arc + [40, 40], arc @ [[0, 1], [-1, 0]] + [-40, 40], -arc + [-40, -40],
    ...            arc @ [[0, -1], [1, 0]] + [40, -40]]
    >>> radii = corner_radii(np.vstack(corners), 50.0)
    >>> len(radii), [round(r) for r in radii]
    (4, [10, 10, 10, 10])
    """
    points = resample_closed(oriented(np.asarray(outline, dtype=float)), spacing=1.0)
    if len(points) < 16:
        points = resample_closed(points, 16)
    sigma = max(min_smoothing_px, smoothing * inscribed_radius)
    smooth = ndimage.gaussian_filter1d(points, sigma, axis=0, mode="wrap")
    d1 = (np.roll(smooth, -1, axis=0) - np.roll(smooth, 1, axis=0)) / 2
    d2 = np.roll(smooth, -1, axis=0) - 2 * smooth + np.roll(smooth, 1, axis=0)
    speed = np.hypot(d1[:, 0], d1[:, 1])
    curvature = (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]) / np.maximum(speed ** 3, 1e-12)
    corner = curvature > 1.0 / inscribed_radius
    if corner.all() or not corner.any():
        return np.array([])  # a circle, or no point sharper than the inscribed circle
    start = int(np.argmin(corner))  # begin on a non-corner point so no run wraps around
    corner = np.roll(corner, -start)
    curvature = np.roll(curvature, -start)
    turning = curvature * np.roll(speed, -start)  # angle turned per resampled point (radians)
    raw = np.roll(points, -start, axis=0)
    edges = np.diff(np.concatenate([[0], corner.astype(np.int8), [0]]))
    radii = []
    for first, last in zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)):
        if np.degrees(turning[first:last].sum()) < min_turning_deg:
            continue
        run = curvature[first:last]
        if run.max() * inscribed_radius < min_sharpness:
            continue
        core = np.flatnonzero(run >= 0.5 * run.max()) + first
        core = np.arange(core[0], core[-1] + 1) if core.size >= 5 else np.arange(first, last)
        radii.append(min(_circle_radius(raw[core]), inscribed_radius))
    return np.asarray(radii)


def wadell_roundness(outline, inscribed_radius, **options):
    """Wadell roundness: mean corner radius over the inscribed circle radius.

    Parameters
    ----------
    outline : (M, 2) array_like
        Closed polygon (pixels).
    inscribed_radius : float
        Pixels.
    **options
        Passed to `corner_radii`.

    Returns
    -------
    roundness : float
        Dimensionless, in (0, 1]; 1 without corners.
    corners : int
        Corners found.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0, 2 * np.pi, 720, endpoint=False)
    >>> wadell_roundness(np.column_stack([50 * np.cos(t), 50 * np.sin(t)]), 50.0)
    (1.0, 0)
    """
    radii = corner_radii(outline, inscribed_radius, **options)
    if radii.size == 0:
        return 1.0, 0
    return float(radii.mean() / inscribed_radius), int(radii.size)


def divider_perimeters(outline, steps, *, oversampling=4, reach=3):
    """Perimeters of the structured walk (Richardson's divider), one per step length.

    From the first point, each stride goes to the first outline point at a straight distance >= the step; the
    outline is resampled every step / ``oversampling``, so a stride is the step plus at most that much, and its true
    length is summed. A stride is sought within ``reach`` steps of arc length (further only at hairpin bends, where
    the stride ends at ``reach`` steps). The final partial stride back to the start is added.

    Parameters
    ----------
    outline : (M, 2) array_like
        Closed polygon (pixels, or any length unit).
    steps : sequence of float
        Divider step lengths (units of ``outline``).
    oversampling : int, optional
        Resampled points per step.
    reach : int, optional
        Steps of arc length within which a stride is sought.

    Returns
    -------
    (len(steps),) ndarray
        Perimeters (units of ``outline``).

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0, 2 * np.pi, 2000, endpoint=False)
    >>> (divider_perimeters(np.column_stack([100 * np.cos(t), 100 * np.sin(t)]), [2.0, 20.0]) / (200 * np.pi)).round(3)
    array([1.   , 0.997])
    """
    from numpy.lib.stride_tricks import sliding_window_view

    points = oriented(np.asarray(outline, dtype=float))
    perimeters = []
    for step in steps:
        dense = resample_closed(points, spacing=step / oversampling)
        m = len(dense)
        width = min(oversampling * reach, m - 1)
        wrapped = np.concatenate([dense, dense[: width + 1]])
        wx = sliding_window_view(wrapped[:, 0], width + 1)[:m, oversampling:]
        wy = sliding_window_view(wrapped[:, 1], width + 1)[:m, oversampling:]
        chord2 = (wx - dense[:, :1]) ** 2 + (wy - dense[:, 1:]) ** 2
        far_enough = chord2 >= step * step
        first = np.where(far_enough.any(axis=1), np.argmax(far_enough, axis=1), width - oversampling)
        stride = (first + oversampling).tolist()
        length = np.sqrt(chord2[np.arange(m), first]).tolist()
        position, total = 0, 0.0
        while position + stride[position] < m:
            total += length[position]
            position += stride[position]
        total += float(np.hypot(*(dense[0] - dense[position])))
        perimeters.append(total)
    return np.asarray(perimeters)


def _line_fit(x, y):
    """Slope, intercept and squared error of the least-squares line."""
    xm, ym = x.mean(), y.mean()
    sxx = ((x - xm) ** 2).sum()
    slope = ((x - xm) * (y - ym)).sum() / sxx
    residual = y - ym - slope * (x - xm)
    return slope, ym - slope * xm, float((residual ** 2).sum())


def fractal_dimension(outline, *, feret_max=None, steps=None, count=10):
    """Divider fractal dimension (Mandelbrot 1967; Orford & Whalley 1983; equation 2.7: FD = 1 - slope).

    Steps run geometrically from 2 pixels to a fifth of the maximum Feret diameter unless given.

    Parameters
    ----------
    outline : (M, 2) array_like
        Closed polygon (pixels).
    feret_max : float, optional
        Its maximum Feret diameter (pixels), when already computed.
    steps : sequence of float, optional
        Divider steps (pixels).
    count : int, optional
        Number of default steps.

    Returns
    -------
    dict
        ``fd`` over all steps; ``fd_textural`` (small steps) and ``fd_structural`` (large steps) from the two-line
        fit with the least squared error, with ``break_ratio`` = step at the break / maximum Feret (T_r); and the
        ``steps`` and ``perimeters`` themselves, for the Mandelbrot-Richardson plot. Dimensions are dimensionless.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0, 2 * np.pi, 2000, endpoint=False)
    >>> round(fractal_dimension(np.column_stack([100 * np.cos(t), 100 * np.sin(t)]))["fd"], 3)
    1.003
    """
    points = np.asarray(outline, dtype=float)
    if feret_max is None:
        feret_max, _, _ = feret_diameters(points)
    if steps is None:
        steps = np.geomspace(2.0, max(feret_max / 5.0, 4.0), count)
    steps = np.asarray(steps, dtype=float)
    perimeters = divider_perimeters(points, steps)
    x, y = np.log10(steps), np.log10(perimeters)
    slope = _line_fit(x, y)[0]
    result = {"fd": float(1.0 - slope), "steps": steps, "perimeters": perimeters}
    best = None
    for k in range(3, len(x) - 1):  # at least three points on each side, sharing the break
        left, right = _line_fit(x[:k], y[:k]), _line_fit(x[k - 1:], y[k - 1:])
        error = left[2] + right[2]
        if best is None or error < best[0]:
            best = (error, left[0], right[0], steps[k - 1])
    if best is None:
        result.update(fd_textural=result["fd"], fd_structural=result["fd"], break_ratio=float("nan"))
    else:
        result.update(fd_textural=float(1 - best[1]), fd_structural=float(1 - best[2]),
                      break_ratio=float(best[3] / feret_max))
    return result


def erosion_dilation_texture(mask, *, cycles=1):
    """Surface texture ST (equation 2.13, Masad et al. 1999): the area lost by ``cycles`` erosions followed by as
    many dilations (3 x 3 cross), over the original area.

    Parameters
    ----------
    mask : (H, W) bool array_like
        The grain.
    cycles : int, optional
        Erosions (and dilations).

    Returns
    -------
    float
        Percent.

    Examples
    --------
    >>> import numpy as np
    >>> square = np.ones((20, 20), dtype=bool)
    >>> round(erosion_dilation_texture(square), 2)
    1.0
    """
    padded = np.pad(mask, cycles + 1)
    opened = ndimage.binary_dilation(ndimage.binary_erosion(padded, iterations=cycles), iterations=cycles)
    a1 = padded.sum()
    return float((a1 - opened.sum()) * 100.0 / a1)
