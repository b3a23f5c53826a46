"""A clump in physical units with its quality and mass properties, and the files it is written to.

Quality (pure computation): excess (share of the clump's volume outside the grain, on a grid twice as fine as the
mask), surface distance between grain and clump, exact mass properties of the union, and the error of the
dissertation's density scaling (equation 2.17: spheres summed as if they did not overlap, density scaled to the grain
mass) against them.
"""

import json
import math
from pathlib import Path

import numpy as np
from scipy import ndimage

from ..atomic import save_figure_atomic, write_text_atomic
from .io import format_multisphere
from .mass import density_scaling_properties, union_grid, union_mass_properties
from ..figures import plain_text


def _fine_union(shape, centres, radii, factor=2):
    """The union rasterised on a grid ``factor`` times finer than the mask (cell centres at voxel sub-positions)."""
    # fine cell j has its centre at (j + 0.5) / factor - 0.5 in voxel coordinates
    return union_grid(centres, radii, low=np.full(len(shape), -0.5), cell=1.0 / factor,
                      shape=tuple(n * factor for n in shape), surface_inside=False)


def clump_quality(mask, result):
    """How well a clump fits its grain: its excess volume outside the grain and its distance to the grain's surface.

    Parameters
    ----------
    mask : ndarray of bool
        The grain (2D or 3D).
    result : ClumpResult
        The clump of ``mask`` (`odec.clumps.coverage.odec_clump`).

    Returns
    -------
    dict
        ``excess`` (the clump's volume outside the grain, as a fraction of the grain's), ``surface_distance_mean_vox``
        and ``surface_distance_max_vox`` (from the grain's surface voxels to the clump's surface, voxels).

    Examples
    --------
    >>> import numpy as np
    >>> from odec.clumps.coverage import odec_clump
    >>> yy, xx = np.mgrid[:60, :90]
    >>> grain = ((xx - 45) / 35) ** 2 + ((yy - 30) / 20) ** 2 <= 1
    >>> quality = clump_quality(grain, odec_clump(grain, coverage=0.9))
    >>> {key: round(value, 3) for key, value in quality.items()}
    {'excess': 0.005, 'surface_distance_mean_vox': 0.802, 'surface_distance_max_vox': 3.208}
    """
    union = _fine_union(mask.shape, result.centres_vox, result.radii_vox)
    fine_mask = mask
    for axis in range(mask.ndim):
        fine_mask = np.repeat(fine_mask, 2, axis=axis)
    union_cells = int(union.sum())
    excess = float((union & ~fine_mask).sum() / union_cells) if union_cells else 0.0
    surface = mask & ~ndimage.binary_erosion(mask)
    points = np.argwhere(surface).astype(float)
    signed = np.full(len(points), np.inf)
    for c, r in zip(result.centres_vox, result.radii_vox):
        signed = np.minimum(signed, np.linalg.norm(points - c, axis=1) - r)
    distance = np.abs(signed)
    return {"excess": excess, "surface_distance_mean_vox": float(distance.mean()),
            "surface_distance_max_vox": float(distance.max())}


def clump_report(mask, result, voxel_size_mm, *, density=2500.0):
    """Everything about a clump in mm (and normalised by the grain's equivalent diameter), as a JSON-ready dict.

    ``com_input_mm`` is the clump's centre of mass in the input's frame (origin at the centre of voxel [0, 0, 0],
    axes in array index order); the written sphere centres are relative to it.

    Parameters
    ----------
    mask : ndarray of bool
        The grain (2D or 3D).
    result : ClumpResult
        Its clump.
    voxel_size_mm : float
        Pixel or voxel side (mm).
    density : float, optional
        Solid density (kg/m3) of the mass properties.

    Returns
    -------
    dict
        Sphere count, coverage and its curve, stop reason, fit quality, equivalent diameter (mm), centres and radii
        (mm and normalised), and the union's exact mass properties.

    Examples
    --------
    >>> import numpy as np
    >>> from odec.clumps.coverage import odec_clump
    >>> yy, xx = np.mgrid[:60, :90]
    >>> grain = ((xx - 45) / 35) ** 2 + ((yy - 30) / 20) ** 2 <= 1
    >>> report = clump_report(grain, odec_clump(grain, coverage=0.9), 0.01)
    >>> report["n_spheres"], report["dimension"], round(report["equivalent_diameter_mm"], 4)
    (3, 2, 0.5287)
    """
    h = float(voxel_size_mm)
    ndim = mask.ndim
    centres = result.centres_vox * h
    radii = result.radii_vox * h
    n_points = int(mask.sum())
    if ndim == 2:
        d_eq = 2.0 * math.sqrt(n_points * h * h / math.pi)
        c3 = np.c_[centres, np.zeros(len(centres))]
    else:
        d_eq = (6.0 * n_points * h ** 3 / math.pi) ** (1.0 / 3.0)
        c3 = centres
    quality = clump_quality(mask, result)
    props = union_mass_properties(c3, radii, cells_across=200)
    com = props.centre[:ndim]
    grain_volume = n_points * h ** ndim if ndim == 3 else None
    report = {
        "dimension": ndim,
        "n_spheres": result.n_spheres,
        "coverage": result.coverage,
        "coverage_target": result.target,
        "reached_target": result.reached_target,
        "stop_reason": result.stop_reason,
        "coverage_curve": result.coverage_curve.tolist(),
        "excess": quality["excess"],
        "surface_distance_mean_mm": quality["surface_distance_mean_vox"] * h,
        "surface_distance_max_mm": quality["surface_distance_max_vox"] * h,
        "voxel_size_mm": h,
        "equivalent_diameter_mm": d_eq,
        "com_input_mm": com.tolist(),
        "centres_mm": (centres - com).tolist(),
        "radii_mm": radii.tolist(),
        "centres_normalised": ((centres - com) / d_eq).tolist(),
        "radii_normalised": (radii / d_eq).tolist(),
        "seconds": result.seconds,
        "candidates": result.candidates,
        "gain_evaluations": result.gain_evaluations,
    }
    if ndim == 3:
        inertia = props.inertia  # per unit density, about the centre of mass, mm^5
        naive_volume, _, naive_inertia = density_scaling_properties(c3 - props.centre, radii)
        # equation 2.17: density scaled so the summed spheres weigh what the grain weighs
        rho_scaled = density * grain_volume / naive_volume
        exact = density * grain_volume / props.volume * inertia  # union given the grain's mass
        naive = rho_scaled * naive_inertia
        report["mass_properties"] = {
            "volume_mm3": props.volume,
            "mass_kg": density * props.volume * 1e-9,
            "density_kg_m3": density,
            "inertia_tensor_kg_m2": (density * inertia * 1e-15).tolist(),
            "principal_moments_kg_m2": (density * props.principal_moments * 1e-15).tolist(),
            "principal_axes": np.linalg.eigh(inertia)[1].tolist(),
            "grain_volume_mm3": grain_volume,
        }
        report["density_scaling_error"] = {
            "summed_sphere_volume_over_union": naive_volume / props.volume,
            "principal_moment_relative_error": (
                (np.linalg.eigvalsh(naive) - np.linalg.eigvalsh(exact)) / np.linalg.eigvalsh(exact)).tolist(),
        }
    return report


def template_line(report, multisphere_name, *, seed=15485863, template_type=1):
    """A ready LIGGGHTS ``fix particletemplate/multisphere`` line for a 3D clump (SI; the file in mm, ``scale 0.001``).

    Parameters
    ----------
    report : dict
        A 3D `clump_report`.
    multisphere_name : str
        The clump file the line reads.
    seed : int, optional
        A prime, as LIGGGHTS asks.
    template_type : int, optional
        Number in the fix's name (``pts1``).

    Returns
    -------
    str

    Examples
    --------
    >>> import numpy as np
    >>> from skimage.morphology import ball
    >>> from odec.clumps.coverage import odec_clump
    >>> grain = np.pad(ball(10), 2).astype(bool)
    >>> report = clump_report(grain, odec_clump(grain, coverage=0.9), 0.02)
    >>> template_line(report, "grain.multisphere")[:100]
    'fix pts1 all particletemplate/multisphere 15485863 atom_type 1 density constant 2500 nspheres 1 ntry'
    """
    mp = report["mass_properties"]
    t = np.asarray(mp["inertia_tensor_kg_m2"])
    tensor = " ".join(f"{t[i, j]:.10g}" for i, j in ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)))
    return (f"fix pts{template_type} all particletemplate/multisphere {seed} atom_type 1 density constant "
            f"{mp['density_kg_m3']:g} nspheres {report['n_spheres']} ntry 1000000 spheres file {multisphere_name} "
            f"scale 0.001 type {template_type} mass {mp['mass_kg']:.10g} inertia_tensor {tensor} use_density")


def vtk_text(report):
    """Legacy ASCII VTK polydata: sphere centres with a ``radius`` point array (ParaView: Glyph by radius).

    Parameters
    ----------
    report : dict
        A `clump_report`.

    Returns
    -------
    str

    Examples
    --------
    >>> import numpy as np
    >>> from skimage.morphology import ball
    >>> from odec.clumps.coverage import odec_clump
    >>> grain = np.pad(ball(10), 2).astype(bool)
    >>> vtk_text(clump_report(grain, odec_clump(grain, coverage=0.9), 0.02)).splitlines()[:5]
    ['# vtk DataFile Version 3.0', 'odec clump (mm)', 'ASCII', 'DATASET POLYDATA', 'POINTS 1 double']
    """
    centres = np.asarray(report["centres_mm"])
    if centres.shape[1] == 2:
        centres = np.c_[centres, np.zeros(len(centres))]
    lines = ["# vtk DataFile Version 3.0", "odec clump (mm)", "ASCII", "DATASET POLYDATA",
             f"POINTS {len(centres)} double"]
    lines += [f"{x:.10g} {y:.10g} {z:.10g}" for x, y, z in centres]
    lines += [f"VERTICES {len(centres)} {2 * len(centres)}"] + [f"1 {i}" for i in range(len(centres))]
    lines += [f"POINT_DATA {len(centres)}", "SCALARS radius double 1", "LOOKUP_TABLE default"]
    lines += [f"{r:.10g}" for r in report["radii_mm"]]
    return "\n".join(lines) + "\n"


def write_clump_files(report, mask, out_prefix):
    """Write a clump's files: OUT.multisphere, OUT.json, OUT.csv, OUT.vtk and OUT.png.

    Parameters
    ----------
    report : dict
        A `clump_report`.
    mask : ndarray of bool
        The grain, drawn under the clump in the picture.
    out_prefix : str or path
        The files' common path without suffix; its folder is created.

    Returns
    -------
    dict
        {kind: path} for ``multisphere``, ``json``, ``csv``, ``vtk`` and ``png``.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> import numpy as np
    >>> from skimage.morphology import ball
    >>> from odec.clumps.coverage import odec_clump
    >>> grain = np.pad(ball(10), 2).astype(bool)
    >>> report = clump_report(grain, odec_clump(grain, coverage=0.9), 0.02)
    >>> sorted(write_clump_files(report, grain, pathlib.Path(tempfile.mkdtemp()) / "grain"))
    ['csv', 'json', 'multisphere', 'png', 'vtk']
    """
    out = Path(out_prefix)
    out.parent.mkdir(parents=True, exist_ok=True)
    centres = np.asarray(report["centres_mm"])
    radii = np.asarray(report["radii_mm"])
    c3 = centres if centres.shape[1] == 3 else np.c_[centres, np.zeros(len(centres))]
    paths = {}
    paths["multisphere"] = out.with_name(out.name + ".multisphere")
    write_text_atomic(paths["multisphere"], format_multisphere(
        c3, radii, comment=f"odec clump: {report['n_spheres']} spheres, coverage {report['coverage']:.4f}, mm, "
                           f"centred on the centre of mass"))
    if report["dimension"] == 3:
        report = dict(report, liggghts_template=template_line(report, paths["multisphere"].name))
    paths["json"] = out.with_name(out.name + ".json")
    write_text_atomic(paths["json"], json.dumps(report, indent=2) + "\n")
    paths["csv"] = out.with_name(out.name + ".csv")
    rows = ["sphere,x_mm,y_mm,z_mm,r_mm,coverage_after"] + [
        f"{k + 1},{x:.10g},{y:.10g},{z:.10g},{r:.10g},{cov:.6f}"
        for k, ((x, y, z), r, cov) in enumerate(zip(c3, radii, report["coverage_curve"]))]
    write_text_atomic(paths["csv"], "\n".join(rows) + "\n")
    paths["vtk"] = out.with_name(out.name + ".vtk")
    write_text_atomic(paths["vtk"], vtk_text(report))
    paths["png"] = out.with_name(out.name + ".png")
    _plot(report, mask, paths["png"])
    return paths


@plain_text
def _plot(report, mask, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle

    h = report["voxel_size_mm"]
    com = np.asarray(report["com_input_mm"])
    centres = np.asarray(report["centres_mm"]) + com
    radii = np.asarray(report["radii_mm"])
    views = [(0, 1)] if mask.ndim == 2 else [(1, 2), (0, 2), (0, 1)]
    panels = len(views) + (1 if mask.ndim == 3 else 0)
    fig = plt.figure(figsize=(4.5 * panels, 4.5))
    if mask.ndim == 3:  # a shaded 3D render of the spheres
        ax3 = fig.add_subplot(1, panels, 1, projection="3d")
        u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 14), np.linspace(0, np.pi, 8))
        for c, r in zip(centres, radii):
            ax3.plot_surface(c[0] + r * np.cos(u) * np.sin(v), c[1] + r * np.sin(u) * np.sin(v),
                             c[2] + r * np.cos(v), color="tab:orange", linewidth=0, shade=True, alpha=0.9)
        span = (centres + radii[:, None]).max(axis=0) - (centres - radii[:, None]).min(axis=0)
        ax3.set_box_aspect(span)
        ax3.set(xlabel="axis 0 (mm)", ylabel="axis 1 (mm)", zlabel="axis 2 (mm)")
    first = 2 if mask.ndim == 3 else 1
    for k, (a, b) in enumerate(views):
        ax = fig.add_subplot(1, panels, first + k)
        image = mask if mask.ndim == 2 else mask.any(axis=3 - a - b)
        ax.imshow(image.T, origin="lower", cmap="Greys", alpha=0.35,
                  extent=(-0.5 * h, (image.shape[0] - 0.5) * h, -0.5 * h, (image.shape[1] - 0.5) * h))
        for c, r in zip(centres, radii):
            ax.add_patch(Circle((c[a], c[b]), r, fill=False, lw=0.8, color="tab:red"))
        ax.set_aspect("equal")
        ax.set(xlabel=f"axis {a} (mm)", ylabel=f"axis {b} (mm)")
    fig.suptitle(f"{report['n_spheres']} {'discs' if mask.ndim == 2 else 'spheres'}, coverage "
                 f"{100 * report['coverage']:.1f} %")
    save_figure_atomic(fig, path, dpi=100)


@plain_text
def plot_spheres(centres, radii, path, *, views=((1, 2), (0, 2), (0, 1)), title="", dpi=80):
    """A clump's spheres (discs) as filled circles seen along each axis pair of ``views``; a PNG.

    Parameters
    ----------
    centres : (n, 2) or (n, 3) ndarray
    radii : (n,) ndarray
        In one length unit.
    path : str or path
    views : tuple of axis pairs, optional
        One panel per pair; a 2D clump gets one view of its plane.
    title : str, optional
    dpi : int, optional

    Returns
    -------
    path

    Examples
    --------
    >>> import tempfile, pathlib
    >>> import numpy as np
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "clump.png"
    >>> plot_spheres(np.array([[0.0, 0, 0], [0.3, 0, 0]]), np.array([0.5, 0.4]), path, dpi=30) == path
    True
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle

    centres, radii = np.asarray(centres, dtype=float), np.asarray(radii, dtype=float)
    fig, axes = plt.subplots(1, len(views), figsize=(2.2 * len(views), 2.2 + (0.3 if title else 0)), squeeze=False)
    reach = float(np.max(np.abs(centres).max(axis=1) + radii))
    for ax, (a, b) in zip(axes[0], views):
        for c, r in zip(centres, radii):
            ax.add_patch(Circle((c[a], c[b]), r, fill=True, alpha=0.35, edgecolor="C0"))
        ax.set_xlim(-reach, reach)
        ax.set_ylim(-reach, reach)
        ax.set_aspect("equal")
        ax.set_axis_off()
    if title:
        fig.suptitle(title, fontsize=8)
    return save_figure_atomic(fig, path, dpi=dpi)
