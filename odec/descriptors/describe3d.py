"""Every 3D descriptor of a grain in one row: `describe_grain3d`, and `describe_grains3d`."""

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from . import shape2d, shape3d
from ..geometry.outline import (oriented, polygon_centroid, polygon_perimeter, polygon_second_moments,
                                resample_closed, trace_outline)
from ..geometry.spherical import fit_harmonics
from ..grains.grain3d import MIN_GRAIN_VOXELS

#: Degree of the spherical-harmonic expansion unless asked otherwise.
SH_DEGREE = 20

COLUMNS_3D = {
    "source": "file or label the grain came from",
    "label": "grain number in its source",
    "voxel_size_mm": "voxel side (mm)",
    "voxels": "voxels in the grain",
    "volume_mm3": "volume (mm^3): voxel count",
    "surface_area_mm2": "surface area (mm^2): marching cubes on the mask blurred by 1 voxel",
    "equivalent_diameter_mm": "diameter of the sphere of equal volume (mm)",
    "length_mm": "L, extent along the first principal axis (mm)",
    "width_mm": "I, extent along the second principal axis (mm)",
    "thickness_mm": "S, extent along the third principal axis (mm)",
    "flatness": "p = S / I",
    "elongation": "q = I / L",
    "lees_shape_factor": "F = p / q (equation 2.10)",
    "lees_sphericity": "psi (equation 2.11); 0.956 at p = q = 1, as the formula gives",
    "wadell_sphericity": "surface of the equal-volume sphere / surface",
    "krumbein_sphericity": "the dissertation's Krumbein sphericity (chapter 2.1.2, L233): volume / volume of the "
                           "smallest circumscribing sphere",
    "intercept_sphericity": "Krumbein's (1941) intercept sphericity (I S / L^2)^(1/3) from the principal extents, "
                            "what most users mean by Krumbein sphericity; 1 for a sphere",
    "convexity": "volume / convex-hull volume, both of the surface mesh",
    "angularity_index_deg": "area-weighted angularity index of the three principal views (equation 2.12)",
    "surface_texture_pct": "area-weighted erosion-dilation texture of the three views (equation 2.14)",
    "angularity_factor_pct": "area-weighted Sukumaran & Ashmawy AF of the three views",
    "roundness": "area-weighted Wadell roundness of the three views",
    "sh_source_degree": "degree of the coefficient file the grain came from (empty for voxel and mesh inputs; 0 "
                        "means the file describes a sphere)",
    "star_shaped": "every surface voxel sees the centroid through the grain",
    "star_violation_fraction": "fraction of surface voxels whose segment to the centroid leaves the grain",
    "sh_degree": "degree of the spherical-harmonic expansion about the centroid (default: a coefficient file's own "
                 "degree, else 20)",
    "sh_mean_radius_mm": "a_00 / sqrt(4 pi): mean radius of the expansion (mm)",
    "sh_rms_error_rel": "RMS of r(fit) - r(surface) over the mean radius",
    "sh_max_error_rel": "largest |r(fit) - r(surface)| over the mean radius",
    "sh_energy_2": "degree-2 energy sum_m |a_2m|^2 / |a_00|^2",
    "sh_energy_3": "degree-3 energy / |a_00|^2",
    "sh_energy_4": "degree-4 energy / |a_00|^2",
}


@dataclass(frozen=True)
class GrainDescription3D:
    row: dict
    harmonics: object = field(repr=False)  # HarmonicFit about the centroid, in mm (None if not star-shaped)
    centroid_vox: np.ndarray = field(repr=False)
    axes: np.ndarray = field(repr=False)  # principal axes as rows
    views: list = field(repr=False)  # per principal view: area, aspect ratio, angularity, texture, roundness
    surface: tuple = field(repr=False)  # (vertices in voxel index coordinates, faces)


def rao_angularity(outline, *, sides=24):
    """Angularity of one view, after Rao, Tutumluer & Kim (2002).

    The outline and its equivalent ellipse (same second moments, same orientation) become polygons of ``sides``
    equal arc-length sides; at each vertex the change of interior angle from the previous vertex is binned in
    10-degree steps and summed. The view's angularity is the outline's sum less the ellipse's (form removed).

    Parameters
    ----------
    outline : (M, 2) array_like
        Closed polygon (any length unit).
    sides : int, optional
        Sides of the equivalent polygons.

    Returns
    -------
    float
        Degrees, >= 0.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0, 2 * np.pi, 400, endpoint=False)
    >>> rao_angularity(np.column_stack([np.cos(t), np.sin(t)])), rao_angularity(np.array([[0, 0], [1, 0], [1, 1], [0, 1]]))
    (0.0, 720.0)
    """

    def angle_changes(points):
        far = int(np.argmax(np.hypot(*(points - polygon_centroid(points)).T)))
        polygon = resample_closed(oriented(points), sides, start=far)
        edges = np.roll(polygon, -1, axis=0) - polygon
        direction = np.unwrap(np.arctan2(edges[:, 1], edges[:, 0]))
        beta = 180.0 - np.degrees(np.diff(np.append(direction, direction[0] + 2 * np.pi)))
        change = np.abs(np.diff(np.append(beta, beta[0])))
        return float(np.sum(np.floor(change / 10.0) * 10.0))

    points = oriented(np.asarray(outline, dtype=float))
    ixx, iyy, ixy = polygon_second_moments(points)
    major, minor = shape2d.equivalent_ellipse(points)
    angle = 0.5 * np.arctan2(2 * ixy, ixx - iyy)
    t = np.linspace(0, 2 * np.pi, 512, endpoint=False)
    ellipse = np.column_stack([major / 2 * np.cos(t), minor / 2 * np.sin(t)])
    rotation = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    ellipse = ellipse @ rotation.T + polygon_centroid(points)
    return max(angle_changes(points) - angle_changes(ellipse), 0.0)


def _view_descriptors(silhouette, h):
    """The 2D descriptors equations 2.12 and 2.14 weight, of one principal view (a silhouette mask)."""

    mask = np.pad(silhouette, 2)
    outline = trace_outline(mask)
    r_in = shape2d.inscribed_circle_radius(mask)
    roundness, corners = shape2d.wadell_roundness(outline, r_in)
    area = float(mask.sum())
    return {
        "area_mm2": area * h * h,
        "aspect_ratio": shape2d.aspect_ratio(outline),
        "circularity": shape2d.circularity(area, polygon_perimeter(outline)),
        "rao_angularity_deg": rao_angularity(outline),
        "angularity_factor_pct": shape2d.angularity_factor(outline),
        "roundness": roundness,
        "corners": corners,
        "surface_texture_pct": shape2d.erosion_dilation_texture(mask),
    }


def source_degree(grain):
    """The degree of the spherical-harmonic coefficient file a grain came from (a VCCTL ``.dat``).

    Parameters
    ----------
    grain : Grain3D

    Returns
    -------
    int or None
        None for grains from voxels, CT stacks or meshes.

    Examples
    --------
    >>> import numpy as np
    >>> from odec.grains.grain3d import grain_from_voxels
    >>> print(source_degree(grain_from_voxels(np.pad(np.ones((8, 8, 8), dtype=bool), 1), 0.01)))
    None
    """
    coefficients = getattr(grain, "coefficients", None)
    return max(n for n, _ in coefficients) if coefficients else None


def describe_grain3d(grain, *, sh_degree=None):
    """Every 3D descriptor of one grain (`odec.grains.grain3d.Grain3D`).

    The spherical-harmonic columns are filled for star-shaped grains only; for others ``star_shaped`` is False
    and the expansion columns are NaN (the expansion would describe another shape).

    Parameters
    ----------
    grain : Grain3D
        The grain (voxel mask and voxel size in mm).
    sh_degree : int, optional
        Degree of the spherical-harmonic expansion; by default the degree of the grain's own coefficient file
        (refit at 20 instead, a degree-30 VCCTL grain kept a 31 % maximum surface error on a flat grain, 7 % at
        30), else 20.

    Returns
    -------
    GrainDescription3D
        ``row``: one value per `COLUMNS_3D` (lengths in mm, areas in mm2, volumes in mm3, ratios dimensionless,
        angles in degrees); the harmonic fit, principal axes, the three views and the surface mesh.

    Raises
    ------
    InputError
        Naming the grain, when its descriptors cannot be computed.

    Examples
    --------
    A digitised ball 30 voxels across (its marching-cubes surface is about 2 % short at this size, so Wadell's
    sphericity comes out just above 1):

    >>> import numpy as np
    >>> from odec.grains.grain3d import grain_from_voxels
    >>> zz, yy, xx = np.mgrid[:41, :41, :41]
    >>> ball = grain_from_voxels((xx - 20) ** 2 + (yy - 20) ** 2 + (zz - 20) ** 2 <= 15 ** 2, 0.01)
    >>> row = describe_grain3d(ball, sh_degree=8).row
    >>> round(row["equivalent_diameter_mm"], 2), round(row["wadell_sphericity"], 3), bool(row["star_shaped"])
    (0.3, 1.007, True)
    """
    if sh_degree is None:
        sh_degree = source_degree(grain) or SH_DEGREE
    try:
        return _describe3d(grain, sh_degree)
    except InputError as error:
        raise InputError(f"{grain.name}: {error}") from None


def _describe3d(grain, sh_degree):
    from scipy.spatial import ConvexHull

    mask = shape3d.check_volume_mask(grain.mask)
    voxels = int(mask.sum())
    if voxels < MIN_GRAIN_VOXELS:
        raise InputError(f"{voxels} voxels, fewer than {MIN_GRAIN_VOXELS}; too small to describe")
    h = grain.voxel_size_mm
    vertices, faces = shape3d.surface_mesh(mask)
    area, mesh_volume = shape3d.mesh_area_volume(vertices, faces)
    volume = float(voxels)
    centre, axes, _ = shape3d.principal_axes(mask)
    length, width, thickness = shape3d.principal_dimensions(vertices, centre, axes)
    p, q = thickness / width, width / length
    hull = ConvexHull(vertices)
    views = [_view_descriptors(silhouette, h) for silhouette in shape3d.projection_masks(mask, axes, centre)]
    weights = np.array([v["area_mm2"] for v in views])

    def weighted(key):
        return float(np.dot(weights, [v[key] for v in views]) / weights.sum())

    violations = shape3d.star_shape_violations(mask, centre)
    star = violations == 0.0
    row = {
        "source": grain.source,
        "label": grain.label,
        "voxel_size_mm": h,
        "voxels": voxels,
        "volume_mm3": volume * h ** 3,
        "surface_area_mm2": area * h * h,
        "equivalent_diameter_mm": float(np.cbrt(6 * volume / np.pi)) * h,
        "length_mm": length * h,
        "width_mm": width * h,
        "thickness_mm": thickness * h,
        "flatness": p,
        "elongation": q,
        "lees_shape_factor": p / q,
        "lees_sphericity": shape3d.lees_sphericity(p, q),
        "wadell_sphericity": shape3d.wadell_sphericity(volume, area),
        "krumbein_sphericity": shape3d.krumbein_sphericity(volume, vertices[hull.vertices]),
        "intercept_sphericity": shape3d.intercept_sphericity(length, width, thickness),
        "convexity": float(min(mesh_volume / hull.volume, 1.0)),
        "angularity_index_deg": weighted("rao_angularity_deg"),
        "surface_texture_pct": weighted("surface_texture_pct"),
        "angularity_factor_pct": weighted("angularity_factor_pct"),
        "roundness": weighted("roundness"),
        "sh_source_degree": source_degree(grain),
        "star_shaped": bool(star),
        "star_violation_fraction": violations,
    }
    fit = None
    nan = float("nan")
    if star:
        fit = fit_harmonics((vertices - centre) * h, int(sh_degree))
        energy = fit.degree_spectrum()
        r0 = fit.mean_radius
        row.update({"sh_degree": int(sh_degree), "sh_mean_radius_mm": r0, "sh_rms_error_rel": fit.rms_error / r0,
                    "sh_max_error_rel": fit.max_error / r0,
                    **{f"sh_energy_{n}": float(energy[n]) if n <= sh_degree else nan for n in (2, 3, 4)}})
    else:
        row.update({"sh_degree": int(sh_degree), "sh_mean_radius_mm": nan, "sh_rms_error_rel": nan,
                    "sh_max_error_rel": nan, "sh_energy_2": nan, "sh_energy_3": nan, "sh_energy_4": nan})
    return GrainDescription3D(row, fit, centre, axes, views, (vertices, faces))


def describe_grains3d(grains, *, progress=None, **options):
    """Describe many 3D grains.

    Parameters
    ----------
    grains : iterable of Grain3D
    progress : callable, optional
        ``progress(done, total)``, called after each grain.
    **options
        Passed to `describe_grain3d`.

    Returns
    -------
    table : pandas.DataFrame
        One row per grain, the `COLUMNS_3D`.
    descriptions : list of GrainDescription3D

    Raises
    ------
    InputError
        Naming the first grain whose descriptors cannot be computed.

    Examples
    --------
    >>> import numpy as np
    >>> from odec.grains.grain3d import grain_from_voxels
    >>> zz, yy, xx = np.mgrid[:41, :41, :41]
    >>> ball = grain_from_voxels((xx - 20) ** 2 + (yy - 20) ** 2 + (zz - 20) ** 2 <= 15 ** 2, 0.01)
    >>> table, descriptions = describe_grains3d([ball], sh_degree=8)
    >>> len(table), len(descriptions)
    (1, 1)
    """
    import pandas as pd

    grains = list(grains)
    descriptions = []
    for k, grain in enumerate(grains, start=1):
        descriptions.append(describe_grain3d(grain, **options))
        if progress is not None:
            progress(k, len(grains))
    table = pd.DataFrame([d.row for d in descriptions], columns=list(COLUMNS_3D))
    return table, descriptions
