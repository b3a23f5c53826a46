"""Every 2D descriptor of a grain in one row: `describe_grain2d`, and `describe_grains` for a sample."""

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from . import fourier, shape2d
from ..geometry.outline import oriented, polygon_area, polygon_centroid, polygon_perimeter, trace_outline
from ..grains.grain2d import MIN_GRAIN_PIXELS

#: Columns of a 2D descriptor row, with units; the README's table of descriptors lists the same.
COLUMNS_2D = {
    "source": "file or label the grain came from",
    "label": "grain number in its source (1, 2, ...)",
    "centroid_row": "centroid row in the source image (pixels)",
    "centroid_col": "centroid column in the source image (pixels)",
    "pixel_size_mm": "pixel side (mm)",
    "pixels": "pixels in the grain",
    "area_mm2": "area (mm^2)",
    "perimeter_mm": "perimeter (mm): sub-pixel outline of masks (within 1 % on discs and squares), exact on outlines",
    "equivalent_diameter_mm": "diameter of the circle of equal area (mm)",
    "feret_max_mm": "largest caliper diameter (mm)",
    "feret_min_mm": "smallest caliper diameter (mm)",
    "major_axis_mm": "major axis of the equivalent ellipse (mm)",
    "minor_axis_mm": "minor axis of the equivalent ellipse (mm)",
    "aspect_ratio": "major / minor axis of the equivalent ellipse (>= 1)",
    "elongation": "longest chord / longest chord perpendicular to it (>= 1)",
    "circularity": "4 pi A / P^2 (equation 2.1), 1 for a circle",
    "roughness": "perimeter / convex perimeter (equation 2.5), >= 1",
    "convexity": "area / convex-hull area, <= 1",
    "shape_factor_pct": "Sukumaran & Ashmawy shape factor SF (equation 2.2), 0 circle, 100 flat; above 100 only for strongly concave outlines (at most 400)",
    "angularity_factor_pct": "Sukumaran & Ashmawy angularity factor AF (equation 2.3), 0 for a circle",
    "roundness": "Wadell roundness: mean corner radius / inscribed radius, (0, 1]",
    "corners": "corners counted for the roundness",
    "inscribed_diameter_mm": "diameter of the largest inscribed circle (mm)",
    "fractal_dimension": "divider fractal dimension over all steps (equation 2.7)",
    "fractal_textural": "fractal dimension of the small-step line",
    "fractal_structural": "fractal dimension of the large-step line",
    "fractal_break_ratio": "step at the break between the two lines / max Feret (T_r)",
    "surface_texture_pct": "erosion-dilation surface texture ST (equation 2.13), percent of area",
    "fourier_r0_mm": "mean radius R0 of the (R, theta) signature (mm)",
    "circularity_h1": "harmonic 1 amplitude / R0",
    "elongation_h2": "harmonic 2 amplitude / R0",
    "triangularity_h3": "harmonic 3 amplitude / R0",
    "squareness_h4": "harmonic 4 amplitude / R0",
    "texture_slope": "slope of log10 amplitude vs log10 harmonic, orders 9-64",
    "texture_intercept": "intercept of that line",
    "reentrant": "some ray from the centroid crossed the outline more than once (outermost used)",
    "cfd_m1": "complex Fourier descriptor n = -1 / n = 1 (elongation)",
    "cfd_m2": "complex Fourier descriptor n = -2 / n = 1 (triangularity)",
    "cfd_m3": "complex Fourier descriptor n = -3 / n = 1 (squareness)",
    "cfd_p2": "complex Fourier descriptor n = 2 / n = 1",
    "cfd_p3": "complex Fourier descriptor n = 3 / n = 1",
}


@dataclass(frozen=True)
class GrainDescription:
    """One grain's descriptors: ``row`` (the `COLUMNS_2D`), and the spectra behind them."""

    row: dict
    amplitudes: np.ndarray = field(repr=False)  # harmonic n at [n - 1], over R0
    complex_descriptors: dict = field(repr=False)
    fractal_steps_mm: np.ndarray = field(repr=False)
    fractal_perimeters_mm: np.ndarray = field(repr=False)


def describe_grain2d(grain, *, texture_orders=(9, 64), st_cycles=1):
    """Every 2D descriptor of one grain (`odec.grains.grain2d.Grain2D`).

    Parameters
    ----------
    grain : Grain2D
        The grain (mask, pixel size in mm, and its exact outline when it came from one).
    texture_orders : (int, int), optional
        Harmonics of the texture line (`odec.descriptors.fourier.texture_line`).
    st_cycles : int, optional
        Erosion-dilation cycles of the surface texture.

    Returns
    -------
    GrainDescription
        ``row``: one value per `COLUMNS_2D` (lengths in mm, ratios dimensionless, angles in degrees, texture and
        factors in percent); ``amplitudes``: the radius harmonics over R0; the complex Fourier descriptors and the
        fractal (divider) steps and perimeters in mm.

    Raises
    ------
    InputError
        Naming the grain, when its descriptors cannot be computed (fewer than 30 pixels, a degenerate outline,
        a centroid outside it).

    Examples
    --------
    >>> import numpy as np
    >>> from odec.grains.grain2d import grain_from_outline
    >>> t = np.linspace(0, 2 * np.pi, 400, endpoint=False)
    >>> grain = grain_from_outline(0.2 * np.cos(t), 0.1 * np.sin(t), 0.005)  # a 0.4 x 0.2 mm ellipse
    >>> row = describe_grain2d(grain).row
    >>> round(row["aspect_ratio"], 3), round(row["circularity"], 3), round(row["equivalent_diameter_mm"], 3)
    (2.0, 0.841, 0.283)
    """
    try:
        return _describe(grain, texture_orders, st_cycles)
    except InputError as error:
        raise InputError(f"{grain.name}: {error}") from None


def _describe(grain, texture_orders, st_cycles):
    mask = grain.mask
    pixels = int(mask.sum())
    if pixels < MIN_GRAIN_PIXELS:
        raise InputError(f"{pixels} pixels, fewer than {MIN_GRAIN_PIXELS}; too small to describe")
    h = grain.pixel_size_mm
    if grain.outline_px is not None:
        outline = oriented(np.asarray(grain.outline_px, dtype=float))
        area_px = polygon_area(outline)
        perimeter_px = polygon_perimeter(outline)
    else:
        outline = trace_outline(mask)
        area_px = float(pixels)
        perimeter_px = polygon_perimeter(outline)
    hull = shape2d.convex_hull(outline)
    feret = shape2d.feret_diameters(outline, hull=hull)
    feret_max, feret_min, _ = feret
    major, minor = shape2d.equivalent_ellipse(outline)
    r_in = shape2d.inscribed_circle_radius(mask)
    roundness, corners = shape2d.wadell_roundness(outline, r_in)
    fractal = shape2d.fractal_dimension(outline, feret_max=feret_max)
    hull_area = polygon_area(oriented(hull))
    factors = shape2d.sukumaran_factors(outline)
    centroid = polygon_centroid(outline)
    row = {
        "source": grain.source,
        "label": grain.label,
        "centroid_row": grain.origin[0] + float(centroid[1]),
        "centroid_col": grain.origin[1] + float(centroid[0]),
        "pixel_size_mm": h,
        "pixels": pixels,
        "area_mm2": area_px * h * h,
        "perimeter_mm": perimeter_px * h,
        "equivalent_diameter_mm": float(np.sqrt(4 * area_px / np.pi)) * h,
        "feret_max_mm": feret_max * h,
        "feret_min_mm": feret_min * h,
        "major_axis_mm": major * h,
        "minor_axis_mm": minor * h,
        "aspect_ratio": float(major / minor),
        "elongation": shape2d.elongation(outline, feret=feret),
        "circularity": shape2d.circularity(area_px, perimeter_px),
        "roughness": shape2d.roughness(outline, hull=hull),
        "convexity": float(polygon_area(outline) / hull_area),
        "shape_factor_pct": factors[0],
        "angularity_factor_pct": factors[1],
        "roundness": roundness,
        "corners": corners,
        "inscribed_diameter_mm": 2 * r_in * h,
        "fractal_dimension": fractal["fd"],
        "fractal_textural": fractal["fd_textural"],
        "fractal_structural": fractal["fd_structural"],
        "fractal_break_ratio": fractal["break_ratio"],
        "surface_texture_pct": shape2d.erosion_dilation_texture(mask, cycles=st_cycles),
    }
    signature = fourier.radius_signature(outline)
    r0, amplitudes = fourier.radius_fourier(signature.radius)
    normalised = amplitudes / r0
    slope, intercept = fourier.texture_line(normalised, orders=texture_orders)
    row.update({
        "fourier_r0_mm": r0 * h,
        "circularity_h1": float(normalised[0]),
        "elongation_h2": float(normalised[1]),
        "triangularity_h3": float(normalised[2]),
        "squareness_h4": float(normalised[3]),
        "texture_slope": slope,
        "texture_intercept": intercept,
        "reentrant": signature.reentrant,
    })
    cfd = fourier.complex_fourier(outline)
    row.update({"cfd_m1": cfd[-1], "cfd_m2": cfd[-2], "cfd_m3": cfd[-3], "cfd_p2": cfd[2], "cfd_p3": cfd[3]})
    return GrainDescription(row, normalised, cfd, fractal["steps"] * h, fractal["perimeters"] * h)


def describe_grains(grains, *, progress=None, **options):
    """Describe many 2D grains: a sample is never silently short.

    Parameters
    ----------
    grains : iterable of Grain2D
    progress : callable, optional
        ``progress(done, total)``, called after each grain.
    **options
        Passed to `describe_grain2d`.

    Returns
    -------
    table : pandas.DataFrame
        One row per grain, the `COLUMNS_2D`.
    spectra : (grains, 128) ndarray
        Each grain's radius harmonics over R0.

    Raises
    ------
    InputError
        Naming the first grain whose descriptors cannot be computed.

    Examples
    --------
    >>> import numpy as np
    >>> from odec.grains.grain2d import grain_from_outline
    >>> t = np.linspace(0, 2 * np.pi, 400, endpoint=False)
    >>> grain = grain_from_outline(0.2 * np.cos(t), 0.1 * np.sin(t), 0.005)  # a 0.4 x 0.2 mm ellipse
    >>> table, spectra = describe_grains([grain, grain])
    >>> len(table), spectra.shape
    (2, (2, 128))
    """
    import pandas as pd

    grains = list(grains)
    rows, spectra = [], []
    for k, grain in enumerate(grains, start=1):
        description = describe_grain2d(grain, **options)
        rows.append(description.row)
        spectra.append(description.amplitudes)
        if progress is not None:
            progress(k, len(grains))
    table = pd.DataFrame(rows, columns=list(COLUMNS_2D))
    return table, (np.vstack(spectra) if spectra else np.zeros((0, fourier.SIGNATURE_SAMPLES // 2)))
