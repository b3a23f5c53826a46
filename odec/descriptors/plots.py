"""Pictures of a described sample: labelled grains, the mean amplitude spectrum (figures 4.5-4.7) and the
sample-size curves (figures 5.2-5.4)."""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..atomic import save_figure_atomic  # noqa: E402
from ..figures import plain_log_ticks, plain_text
from ..geometry.spherical import reconstruction_mesh
from .shape3d import surface_mesh


@plain_text
def plot_labelled_grains(image, segmented, path):
    """The source image with each kept grain outlined and numbered, skipped regions hatched in grey; a PNG.

    Parameters
    ----------
    image : (rows, cols) ndarray
        The grey image.
    segmented : SegmentedImage
        Its segmentation.
    path : str or path

    Returns
    -------
    path
    """
    fig, ax = plt.subplots(figsize=(7, 7 * image.shape[0] / max(image.shape[1], 1)))
    ax.imshow(image, cmap="gray")
    if segmented.grains:
        ax.contour(segmented.labels > 0, levels=[0.5], colors="tab:orange", linewidths=0.8)
    for grain in segmented.grains:
        rows, cols = np.nonzero(grain.mask)
        ax.text(grain.origin[1] + cols.mean(), grain.origin[0] + rows.mean(), str(grain.label), color="yellow",
                ha="center", va="center", fontsize=8, weight="bold")
    for skipped in segmented.skipped:
        r0, c0, r1, c1 = skipped.bbox
        ax.add_patch(plt.Rectangle((c0 - 0.5, r0 - 0.5), c1 - c0, r1 - r0, fill=False, ec="0.6", ls="--", lw=0.7))
    ax.set_title(f"{segmented.source}: {len(segmented.grains)} grains, {len(segmented.skipped)} skipped "
                 f"(dashed), threshold {segmented.threshold:.3g}", fontsize=9)
    ax.set_axis_off()
    return save_figure_atomic(fig, Path(path))


@plain_text
def plot_mean_spectrum(spectra, path, *, harmonics=24, label=""):
    """Mean normalised Fourier amplitude of harmonics 1 .. ``harmonics`` (bars, with the standard deviation) and, on
    log-log axes, all 128 with the texture line's range marked; a PNG.

    Parameters
    ----------
    spectra : (grains, 128) ndarray
        Normalised amplitudes (`odec.descriptors.fourier`).
    path : str or path
    harmonics : int, optional
    label : str, optional
        The sample's name, for the title.

    Returns
    -------
    path
    """
    spectra = np.asarray(spectra, dtype=float)
    mean, std = spectra.mean(axis=0), spectra.std(axis=0)
    n = np.arange(1, spectra.shape[1] + 1)
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4))
    left.bar(n[:harmonics], mean[:harmonics], yerr=std[:harmonics], color="tab:blue", ecolor="0.5", capsize=2)
    left.set(xlabel="harmonic number", ylabel="amplitude / R0",
             title=f"mean amplitude spectrum{' of ' + label if label else ''} ({len(spectra)} grains)")
    right.loglog(n, mean, ".-", ms=3)
    plain_log_ticks(right.xaxis)
    plain_log_ticks(right.yaxis)
    right.axvspan(9, 64, color="0.9", zorder=0, label="texture line range (9-64)")
    right.set(xlabel="harmonic number", ylabel="mean amplitude / R0", title="log amplitude vs log harmonic")
    right.legend(fontsize=8)
    fig.tight_layout()
    return save_figure_atomic(fig, Path(path))


@plain_text
def plot_sample_size(study, path):
    """Error, change of error per grain and error as percent of the mean against sample size (figures 5.2-5.4).

    Parameters
    ----------
    study : SampleSizeStudy
        `odec.stats.sample_size_study`.
    path : str or path

    Returns
    -------
    path
    """
    curve = study.curve
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    panels = (("error", "margin of error E", study.thresholds["error"], study.by_error),
              ("change", "change of error per grain", study.thresholds["change"], study.by_change),
              ("error_pct", "error as % of mean", study.thresholds["percent"], study.by_percent))
    for ax, (column, title, threshold, size) in zip(axes, panels):
        ax.plot(curve["n"], curve[column], lw=1)
        ax.axhline(threshold, color="tab:red", lw=0.8, ls="--")
        if column == "change":
            ax.axhline(-threshold, color="tab:red", lw=0.8, ls="--")
        if size is not None:
            ax.axvline(size, color="tab:green", lw=0.8, label=f"n = {size}")
            ax.legend(fontsize=8)
        ax.set(xlabel="sample size n", title=title)
    required = study.required
    fig.suptitle(f"{study.descriptor}: required sample size "
                 f"{required if required is not None else 'not reached'} ({study.confidence:.0%} confidence)",
                 fontsize=10)
    fig.tight_layout()
    return save_figure_atomic(fig, Path(path))


def _draw_mesh(ax, vertices, faces, colour, title):
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    triangles = vertices[faces]
    normals = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
    normals /= np.maximum(np.linalg.norm(normals, axis=1), 1e-12)[:, None]
    light = np.clip(normals @ np.array([0.4, 0.3, 0.85]), 0.15, 1.0)
    base = np.array(matplotlib.colors.to_rgb(colour))
    collection = Poly3DCollection(triangles, facecolors=light[:, None] * base, edgecolor="none")
    ax.add_collection3d(collection)
    lo, hi = vertices.min(axis=0), vertices.max(axis=0)
    ax.set(xlim=(lo[0], hi[0]), ylim=(lo[1], hi[1]), zlim=(lo[2], hi[2]), title=title)
    ax.set_box_aspect(hi - lo)
    ax.set(xlabel="axis 0 (mm)", ylabel="axis 1 (mm)", zlabel="axis 2 (mm)")


@plain_text
def render_grain(description, grain, path, *, reconstruction=True):
    """PNG of a described 3D grain: its surface (marching cubes) and, when star-shaped, its spherical-harmonic
    reconstruction, side by side, both in mm.

    Parameters
    ----------
    description : dict
        The grain's descriptors (`odec.descriptors.describe3d.describe_grain3d`).
    grain : Grain3D
    path : str or path
    reconstruction : bool, optional
        Draw the reconstruction too.

    Returns
    -------
    path
    """

    h = grain.voxel_size_mm
    vertices, faces = surface_mesh(grain.mask, step=max(1, int(np.ceil(max(grain.mask.shape) / 70))))
    panels = 2 if (reconstruction and description.harmonics is not None) else 1
    fig = plt.figure(figsize=(5.5 * panels, 5))
    row = description.row
    ax = fig.add_subplot(1, panels, 1, projection="3d")
    _draw_mesh(ax, vertices * h, faces, "tab:olive",
               f"{grain.name}: d_eq {row['equivalent_diameter_mm']:.3g} mm, Wadell {row['wadell_sphericity']:.3f}")
    if panels == 2:
        centre = description.centroid_vox * h
        rv, rf = reconstruction_mesh(description.harmonics.coefficients, centre=centre)
        ax = fig.add_subplot(1, panels, 2, projection="3d")
        _draw_mesh(ax, rv, rf, "tab:blue", f"degree {row['sh_degree']} reconstruction, RMS error "
                                           f"{100 * row['sh_rms_error_rel']:.1f} % of R0")
    return save_figure_atomic(fig, Path(path))
