"""3D grains: one boolean voxel mask per grain, from CT stacks, meshes, spherical-harmonic files or arrays.

A CT stack goes through the dissertation's steps (chapter 4.2) plus a watershed: grey levels, a threshold (Otsu by
default), an erosion then a dilation to clean, holes filled, grains labelled, touching grains split by a
distance-transform watershed. Grains cut by the volume's border and grains below a minimum voxel count are dropped
and *reported*.
"""

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy import ndimage

from ..errors import InputError
from ..validation import positive_integer, positive_number
from .masks import SkippedGrain, binary_mask, crop_padded, grid_step, numeric_array
from ..geometry.distance import inscribed_radius
from ..geometry.harmonics import read_anm, voxelize_sh

#: Fewer voxels than this cannot carry a surface, principal axes or a spherical-harmonic fit worth the name.
MIN_GRAIN_VOXELS = 100

_TWENTY_SIX = np.ones((3, 3, 3), dtype=bool)


@dataclass(frozen=True, eq=False)
class Grain3D:
    """One grain in space.

    Attributes
    ----------
    mask : (nz, ny, nx) bool array, True inside, with background all round. Axis order is the array's own
        (for VCCTL grains: x, y, z of the expansion).
    voxel_size_mm : float
    origin : (int, int, int), index of ``mask[0, 0, 0]`` in the source volume.
    source, label : where it came from.
    coefficients : {(n, m): complex} or None, the spherical-harmonic expansion the grain was made from.
    centre_vox : (3,) float or None, the expansion centre in ``mask`` index coordinates (with ``coefficients``).
    """

    mask: np.ndarray
    voxel_size_mm: float
    origin: tuple = (0, 0, 0)
    source: str = ""
    label: int = 1
    coefficients: dict | None = field(default=None, repr=False)
    centre_vox: np.ndarray | None = field(default=None, repr=False)

    @property
    def voxel_count(self):
        return int(self.mask.sum())

    @property
    def name(self):
        return f"{self.source}#{self.label}" if self.source else f"grain {self.label}"


@dataclass(frozen=True)
class SegmentedVolume:
    source: str
    grains: list
    skipped: list
    threshold: float
    split: int  # grains that came from splitting touching ones


def voxel_size(value, name):
    """``value`` as a voxel size in mm, refusing NaN, <= 0 and sizes no sand scan has (a units mistake).

    Parameters
    ----------
    value : float or str
        The size (mm).
    name : str
        The scan it belongs to, for the message.

    Returns
    -------
    float

    Raises
    ------
    InputError
        Naming ``name``.

    Examples
    --------
    >>> voxel_size("0.005", "scan.tif")
    0.005
    """
    return grid_step(value, name, "voxel")


def grain_from_voxels(mask, voxel_size_mm, *, source="", label=1, min_voxels=MIN_GRAIN_VOXELS):
    """One grain from a boolean 3D mask holding exactly one grain (holes filled).

    Parameters
    ----------
    mask : (nz, ny, nx) array_like of bool or 0/1
    voxel_size_mm : float
        Voxel side (mm).
    source : str, optional
    label : int, optional
    min_voxels : int, optional
        Fewer voxels are refused.

    Returns
    -------
    Grain3D

    Raises
    ------
    InputError
        For an empty or full volume, several grains, a grain touching the border, fewer than ``min_voxels`` voxels,
        a grain one voxel thick in some direction, and a voxel size that is not a finite positive number.

    Examples
    --------
    >>> import numpy as np
    >>> from skimage.morphology import ball
    >>> grain = grain_from_voxels(np.pad(ball(8), 2), 0.02, source="ball")
    >>> grain.name, grain.voxel_count
    ('ball#1', 2109)
    """
    name = f"volume {source!r}" if source else "volume"
    h = voxel_size(voxel_size_mm, name)
    array = binary_mask(mask, name, 3, hint="threshold a CT stack with segment_volume")
    if not array.any():
        raise InputError(f"{name} is empty: no grain voxel")
    if array.all():
        raise InputError(f"{name} is all foreground: no background around a grain")
    filled = ndimage.binary_fill_holes(array)
    _, count = ndimage.label(filled, structure=_TWENTY_SIX)
    if count != 1:
        raise InputError(f"{name} holds {count} separate grains; use segment_volume to split them")
    for axis in range(3):
        if filled.take(0, axis=axis).any() or filled.take(-1, axis=axis).any():
            raise InputError(f"{name}: the grain touches the volume border, so its surface is cut")
    voxels = int(filled.sum())
    minimum = positive_integer("min_voxels", min_voxels)
    if voxels < minimum:
        raise InputError(f"{name}: the grain has {voxels} voxels, fewer than {minimum}; too small to describe")
    cropped, origin = crop_padded(filled)
    thin = [s - 4 for s in cropped.shape]
    if min(thin) < 2:
        raise InputError(f"{name}: the grain is {min(thin)} voxel thick along axis {int(np.argmin(thin))}; a flat "
                         f"grain has no volume to describe at this voxel size")
    return Grain3D(cropped, h, origin=origin, source=str(source), label=int(label))


def read_ct_stack(path):
    """A CT stack as a 3D float array: a multi-page TIFF, or a folder of 2D slices (TIFF/PNG, sorted by name).

    Parameters
    ----------
    path : str or path

    Returns
    -------
    (nz, ny, nx) ndarray of float

    Raises
    ------
    InputError
        Naming the file or folder: missing, unreadable, a folder without slices, slices of different shapes,
        not 3D, or NaN.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> import numpy as np, tifffile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "stack.tif"
    >>> tifffile.imwrite(path, np.zeros((5, 8, 8), np.uint8))
    >>> read_ct_stack(path).shape
    (5, 8, 8)
    """
    import tifffile

    path = Path(path)
    if not path.exists():
        raise InputError(f"CT stack {str(path)!r} does not exist")
    try:
        if path.is_dir():
            slices = sorted(p for p in path.iterdir() if p.suffix.lower() in (".tif", ".tiff", ".png"))
            if not slices:
                raise InputError(f"folder {str(path)!r} holds no .tif/.tiff/.png slices")
            if all(p.suffix.lower() in (".tif", ".tiff") for p in slices):
                volume = np.stack([tifffile.imread(p) for p in slices])
            else:
                import imageio.v3 as iio

                volume = np.stack([np.asarray(iio.imread(p)) for p in slices])
        else:
            volume = tifffile.imread(path)
    except InputError:
        raise
    except ValueError as exc:
        raise InputError(f"CT stack {str(path)!r}: slices differ in shape or cannot be read ({exc})") from None
    except Exception as exc:  # tifffile raises several types for corrupt files
        raise InputError(f"cannot read CT stack {str(path)!r}: {exc}") from None
    volume = np.asarray(volume)
    if volume.ndim == 4 and volume.shape[-1] in (3, 4):
        volume = volume[..., :3].mean(axis=-1)
    if volume.ndim != 3:
        raise InputError(f"CT stack {str(path)!r} has shape {volume.shape}; expected slices x rows x columns")
    volume = volume.astype(np.float32)
    if not np.all(np.isfinite(volume)):
        raise InputError(f"CT stack {str(path)!r} holds NaN or infinite grey levels")
    return volume


def segment_volume(volume, voxel_size_mm, *, source="volume", threshold=None, polarity="auto", clean_radius=1,
                   split=True, split_depth=2.0, min_voxels=MIN_GRAIN_VOXELS, keep_border=False, progress=None):
    """Threshold, clean, fill, label and split a CT volume.

    Parameters
    ----------
    volume : (nz, ny, nx) array_like
        Grey levels, or booleans.
    voxel_size_mm : float
        Voxel side (mm).
    source : str, optional
    threshold : float, optional
        Otsu's when omitted.
    polarity : {"auto", "light", "dark"}
        As in `odec.grains.grain2d.segment_grains`.
    clean_radius : int
        Radius (voxels) of the ball of the opening and closing; 0 skips cleaning.
    split : bool
        Split touching grains.
    split_depth : float
        Touching grains are split where the distance transform has separate maxima at least this much (voxels)
        higher than the saddle between them (h-maxima markers, then a watershed of the distance map).
    min_voxels : int
    keep_border : bool
    progress : callable, optional
        Called with a short message per stage.

    Returns
    -------
    SegmentedVolume
        The grains, the skipped regions, the threshold and how many grains came from splitting.

    Examples
    --------
    >>> import numpy as np
    >>> from skimage.morphology import ball
    >>> segmented = segment_volume(np.pad(ball(6), 9).astype(float), 0.01, source="v")
    >>> len(segmented.grains), segmented.split, segmented.grains[0].voxel_count
    (1, 0, 901)
    """
    from skimage.filters import threshold_otsu
    from skimage.morphology import ball

    h = voxel_size(voxel_size_mm, repr(source))
    volume = numeric_array(volume, repr(source), 3)
    if polarity not in ("auto", "light", "dark"):
        raise InputError(f"polarity must be 'auto', 'light' or 'dark', got {polarity!r}")
    minimum = positive_integer("min_voxels", min_voxels)
    if volume.dtype == bool:
        foreground, level = volume.copy(), 0.5
    else:
        grey = volume.astype(np.float32)
        if grey.min() == grey.max():
            raise InputError(f"{source!r} is uniform (every voxel {float(grey.min()):g}): no grain to find")
        level = float(threshold_otsu(grey)) if threshold is None else float(threshold)
        if not np.isfinite(level):
            raise InputError(f"threshold must be finite, got {threshold!r}")
        light = grey > level
        if polarity == "auto":
            faces = np.concatenate([light[0].ravel(), light[-1].ravel(), light[:, 0].ravel(), light[:, -1].ravel(),
                                    light[:, :, 0].ravel(), light[:, :, -1].ravel()])
            polarity = "dark" if faces.mean() > 0.5 else "light"
        foreground = light if polarity == "light" else ~light
    if not foreground.any():
        raise InputError(f"{source!r}: no voxel on the grain side of the threshold {level:g}")
    if foreground.all():
        raise InputError(f"{source!r} is all foreground at threshold {level:g}: no background around grains")
    if clean_radius:
        radius = positive_integer("clean_radius", clean_radius)
        pad = radius + 1
        padded = np.pad(foreground, pad, mode="edge")
        padded = ndimage.binary_closing(ndimage.binary_opening(padded, ball(radius)), ball(radius))
        foreground = padded[pad:-pad, pad:-pad, pad:-pad]
    foreground = ndimage.binary_fill_holes(foreground)
    labels, count = ndimage.label(foreground, structure=_TWENTY_SIX)
    split_count = 0
    if split and count:
        labels, split_count = _watershed_split(foreground, labels, positive_number("split_depth", split_depth))
    grains, skipped = [], []
    shape = labels.shape
    boxes = ndimage.find_objects(labels)
    for index, box in enumerate(boxes, start=1):
        if box is None:
            continue
        region = labels[box] == index
        voxels = int(region.sum())
        bbox = tuple(s.start for s in box) + tuple(s.stop for s in box)
        touches = any(s.start == 0 or s.stop == n for s, n in zip(box, shape))
        if touches and not keep_border:
            skipped.append(SkippedGrain(str(source), index, voxels, "touches the volume border", bbox))
            continue
        if voxels < minimum:
            skipped.append(SkippedGrain(str(source), index, voxels, f"fewer than {minimum} voxels", bbox))
            continue
        if min(s.stop - s.start for s in box) < 2:
            skipped.append(SkippedGrain(str(source), index, voxels, "one voxel thick", bbox))
            continue
        padded = np.pad(region, 2)
        origin = tuple(s.start - 2 for s in box)
        grains.append(Grain3D(padded, h, origin=origin, source=str(source), label=len(grains) + 1))
        if progress is not None:
            progress(index, len(boxes))
    return SegmentedVolume(str(source), grains, skipped, float(level), split_count)


def _watershed_split(foreground, labels, depth):
    """Split touching grains: one marker per distance-transform maximum that stands ``depth`` voxels above its
    surroundings (h-maxima), one more for each component that has none; then a watershed of the distance map."""
    from skimage.morphology import h_maxima
    from skimage.segmentation import watershed


    distance = inscribed_radius(foreground)
    peaks = h_maxima(distance, depth).astype(bool)
    markers, count = ndimage.label(peaks, structure=_TWENTY_SIX)
    components = labels.max()
    marked = np.unique(labels[peaks])
    for component in np.setdiff1d(np.arange(1, components + 1), marked):
        region = labels == component
        spot = np.unravel_index(np.argmax(np.where(region, distance, -1)), distance.shape)
        count += 1
        markers[spot] = count
    if count == components:
        return labels, 0
    split = watershed(-distance, markers, mask=foreground)
    return split, int(count - components)


def grains_from_ct(path, voxel_size_mm, **options):
    """Read a CT stack (file or folder of slices) and segment it (`read_ct_stack`, then `segment_volume`).

    Parameters
    ----------
    path : str or path
        A multi-page TIFF, or a folder of 2D slices.
    voxel_size_mm : float
        Voxel side (mm).
    **options
        Passed to `segment_volume`.

    Returns
    -------
    SegmentedVolume

    Examples
    --------
    >>> import tempfile, pathlib
    >>> import numpy as np, tifffile
    >>> from skimage.morphology import ball
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "stack.tif"
    >>> tifffile.imwrite(path, (200 * np.pad(ball(6), 9)).astype(np.uint8))
    >>> len(grains_from_ct(path, 0.01).grains)
    1
    """
    return segment_volume(read_ct_stack(path), voxel_size_mm, source=Path(path).name, **options)


def voxelize_mesh(vertices, faces, pitch):
    """Boolean mask of the voxel centres inside a closed triangle mesh (even-odd rule along x).

    Exact for centres: no half-voxel growth of surface-voxel methods.

    Parameters
    ----------
    vertices : (V, 3) array_like
    faces : (F, 3) array_like of int
    pitch : float
        Voxel side, in the vertices' unit.

    Returns
    -------
    mask : (nx, ny, nz) ndarray of bool
        With at least a voxel of background all round.
    origin : (3,) ndarray
        Coordinates of voxel (0, 0, 0)'s centre.

    Examples
    --------
    >>> import trimesh
    >>> sphere = trimesh.creation.icosphere(subdivisions=3, radius=0.5)
    >>> mask, origin = voxelize_mesh(sphere.vertices, sphere.faces, 0.1)
    >>> mask.shape, int(mask.sum()), origin.tolist()
    ((15, 15, 15), 487, [-0.7, -0.7, -0.7])
    """
    v = np.asarray(vertices, dtype=float)
    lo = v.min(axis=0) - 2 * pitch
    n = np.ceil((v.max(axis=0) + 2 * pitch - lo) / pitch).astype(int) + 1
    grid = (v - lo) / pitch  # vertex positions in voxel index units
    tri = grid[np.asarray(faces)]  # (F, 3 vertices, xyz)
    y, z = tri[:, :, 1], tri[:, :, 2]
    y0, y1 = np.ceil(y.min(axis=1)).astype(int), np.floor(y.max(axis=1)).astype(int)
    z0, z1 = np.ceil(z.min(axis=1)).astype(int), np.floor(z.max(axis=1)).astype(int)
    ny, nz = np.clip(y1 - y0 + 1, 0, None), np.clip(z1 - z0 + 1, 0, None)
    counts = ny * nz
    face = np.repeat(np.arange(len(tri)), counts)
    local = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
    gy = y0[face] + local % np.maximum(ny[face], 1)
    gz = z0[face] + local // np.maximum(ny[face], 1)
    # barycentric coordinates of the column (gy, gz) in the triangle's yz projection; half-open edges
    a, b, c = tri[face, 0], tri[face, 1], tri[face, 2]
    py, pz = gy + 1e-7, gz + 2e-7  # nudge off edges and vertices so no column counts a crossing twice
    det = (b[:, 1] - a[:, 1]) * (c[:, 2] - a[:, 2]) - (c[:, 1] - a[:, 1]) * (b[:, 2] - a[:, 2])
    with np.errstate(divide="ignore", invalid="ignore"):
        l1 = ((py - a[:, 1]) * (c[:, 2] - a[:, 2]) - (c[:, 1] - a[:, 1]) * (pz - a[:, 2])) / det
        l2 = ((b[:, 1] - a[:, 1]) * (pz - a[:, 2]) - (py - a[:, 1]) * (b[:, 2] - a[:, 2])) / det
        inside = (det != 0) & (l1 >= 0) & (l2 >= 0) & (l1 + l2 <= 1)  # NaN where det = 0 compares False
    x = a[:, 0] + l1 * (b[:, 0] - a[:, 0]) + l2 * (c[:, 0] - a[:, 0])
    gy, gz, x = gy[inside], gz[inside], x[inside]
    mask = np.zeros((n[0], n[1], n[2]), dtype=bool)
    if x.size == 0:
        return mask, lo
    order = np.lexsort((x, gy, gz))
    gy, gz, x = gy[order], gz[order], x[order]
    column = gz * n[1] + gy
    if np.any(np.bincount(column, minlength=n[1] * n[2]) % 2):
        raise InputError("the mesh is not closed: some line crosses its surface an odd number of times")
    begin = np.clip(np.ceil(x[0::2]).astype(int), 0, n[0])
    end = np.clip(np.ceil(x[1::2]).astype(int), 0, n[0])
    marks = np.zeros((n[0] + 1, n[1], n[2]), dtype=np.int32)
    np.add.at(marks, (begin, gy[0::2], gz[0::2]), 1)
    np.add.at(marks, (end, gy[0::2], gz[0::2]), -1)
    mask[:] = np.cumsum(marks, axis=0)[: n[0]] > 0
    return mask, lo


def load_mesh(path, *, repair=False):
    """A watertight triangle mesh from an STL, OBJ or PLY file.

    Parameters
    ----------
    path : str or path
    repair : bool, optional
        Let trimesh merge vertices, fill small holes and fix normals first.

    Returns
    -------
    trimesh.Trimesh

    Raises
    ------
    InputError
        Naming the file and what is wrong: missing, unreadable, no triangles, NaN coordinates, not watertight,
        several bodies, or no enclosed volume.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> import trimesh
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "sphere.stl"
    >>> _ = trimesh.creation.icosphere(subdivisions=3, radius=0.5).export(path)
    >>> mesh = load_mesh(path)
    >>> mesh.is_watertight, len(mesh.faces)
    (True, 1280)
    """
    import trimesh

    path = Path(path)
    if not path.exists():
        raise InputError(f"mesh {str(path)!r} does not exist")
    try:
        mesh = trimesh.load(path, force="mesh", process=True)
    except Exception as exc:  # trimesh raises many types for broken files
        raise InputError(f"cannot read mesh {str(path)!r}: {exc}") from None
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise InputError(f"mesh {str(path)!r} holds no triangles")
    if not np.all(np.isfinite(mesh.vertices)):
        raise InputError(f"mesh {str(path)!r} has NaN or infinite vertex coordinates")
    if not mesh.is_watertight and repair:
        trimesh.repair.fill_holes(mesh)
        trimesh.repair.fix_normals(mesh)
    if not mesh.is_watertight:
        hint = "" if repair else " (pass repair=True / --repair to try filling its holes)"
        raise InputError(f"mesh {str(path)!r} is not watertight: it has holes or open edges, so it has no inside"
                         f"{hint}")
    if mesh.body_count != 1:
        raise InputError(f"mesh {str(path)!r} holds {mesh.body_count} separate bodies; give one grain per file")
    if mesh.volume < 0:
        mesh.invert()
    if not mesh.volume > 0:
        raise InputError(f"mesh {str(path)!r} encloses no volume")
    return mesh


def grain_from_mesh(mesh_or_path, *, voxel_size_mm=None, voxels_across=100, units_mm=1.0, repair=False,
                    source=None):
    """Voxelise a closed mesh: at ``voxel_size_mm``, or ``voxels_across`` voxels across its equivalent diameter.

    Parameters
    ----------
    mesh_or_path : trimesh.Trimesh, str or path
        A mesh, or an STL/OBJ/PLY file (`load_mesh`).
    voxel_size_mm : float, optional
        Voxel side (mm); overrides ``voxels_across``.
    voxels_across : int, optional
    units_mm : float, optional
        Millimetres per mesh unit (0.001 for a mesh in micrometres).
    repair : bool, optional
        Let trimesh fill small holes and fix normals first.
    source : str, optional
        Defaults to the file's name.

    Returns
    -------
    Grain3D

    Raises
    ------
    InputError
        As `load_mesh`, or when the voxel size would put more than 600 voxels across the grain.

    Examples
    --------
    >>> import trimesh
    >>> grain = grain_from_mesh(trimesh.creation.icosphere(subdivisions=3, radius=0.5), voxels_across=20)
    >>> grain.mask.shape, f"{grain.voxel_size_mm:.4f}"
    ((24, 24, 24), '0.0499')
    """
    import trimesh

    if isinstance(mesh_or_path, trimesh.Trimesh):
        mesh, name = mesh_or_path, source or "mesh"
    else:
        mesh, name = load_mesh(mesh_or_path, repair=repair), source or Path(mesh_or_path).name
    scale = positive_number("mesh units (mm per unit)", units_mm)
    d_eq = (6 * mesh.volume / np.pi) ** (1 / 3) * scale
    if voxel_size_mm is None:
        h = d_eq / positive_integer("voxels across", voxels_across)
    else:
        h = voxel_size(voxel_size_mm, repr(name))
    if d_eq / h > 600:
        raise InputError(f"{name!r}: {d_eq / h:.0f} voxels across its equivalent diameter is more than 600; "
                         f"choose a larger voxel size")
    mask, _ = voxelize_mesh(mesh.vertices * scale, mesh.faces, h)
    return grain_from_voxels(mask, h, source=name)


def grain_from_sh(path_or_coefficients, *, voxels_across=100, size_mm=None, source=None):
    """Voxelise a spherical-harmonic grain, ``voxels_across`` voxels across its equivalent diameter.

    Parameters
    ----------
    path_or_coefficients : str, path or dict
        A VCCTL ``n m Re Im`` file, or coefficients {(n, m): complex}.
    voxels_across : int, optional
    size_mm : float, optional
        Rescale to this equivalent diameter (mm); the file's units otherwise.
    source : str, optional
        Defaults to the file's name.

    Returns
    -------
    Grain3D
        With ``coefficients`` and ``centre_vox`` set.

    Raises
    ------
    InputError
        For a file that `odec.geometry.harmonics.read_anm` refuses.

    Examples
    --------
    >>> from odec.examples import example_grain_path
    >>> grain = grain_from_sh(example_grain_path("ma106a-00002"), voxels_across=30, size_mm=0.4)
    >>> grain.name, grain.mask.shape
    ('MA106A-1-fine-anm-00002.dat#1', (52, 55, 19))
    """

    if isinstance(path_or_coefficients, dict):
        coefficients, name = path_or_coefficients, source or "coefficients"
    else:
        coefficients, name = read_anm(path_or_coefficients), source or Path(path_or_coefficients).name
    n = positive_integer("voxels across", voxels_across)
    mask, h = voxelize_sh(coefficients, voxels_across=n)
    factor = 1.0
    if size_mm is not None:
        factor = positive_number("size (mm)", size_mm) / (h * n)
        coefficients = {k: v * factor for k, v in coefficients.items()}
        h = h * factor
    centre = (np.array(mask.shape, dtype=float) - 1) / 2  # voxelize_sh centres the expansion in its array
    grain = grain_from_voxels(mask, h, source=name)
    return Grain3D(grain.mask, h, origin=grain.origin, source=name, coefficients=coefficients,
                   centre_vox=centre - np.array(grain.origin, dtype=float))
