"""From grain files to descriptor tables on disk: what ``odec describe`` does, callable from Python.

Writes into an output folder (atomically, so an interrupted run leaves the previous files or none):
``descriptors.csv`` (one row per grain, `odec.descriptors.describe.COLUMNS_2D`), ``descriptors.parquet`` when
pyarrow is installed, ``spectra.csv`` (normalised amplitudes of harmonics 1-128 per grain), ``skipped.csv`` (regions
dropped, and why), ``labels-<image>.png`` per image and, when asked, ``spectrum.png``.
"""

import io
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..atomic import replacing_file, write_text_atomic
from ..errors import InputError
from ..validation import positive_number
from ..grains.grain2d import grains_from_mask, read_grey_image, segment_grains
from .describe import describe_grains
from .plots import plot_labelled_grains, plot_mean_spectrum
from ..grains.grain3d import grain_from_mesh, grain_from_sh, grains_from_ct, segment_volume
from .describe3d import describe_grains3d

IMAGE_SUFFIXES = (".png", ".tif", ".tiff", ".jpg", ".jpeg", ".bmp", ".gif")


@dataclass
class DescribedSample:
    table: "object"  # pandas DataFrame, one row per grain
    spectra: np.ndarray  # (grains, 128)
    skipped: list  # SkippedGrain
    paths: dict  # kind -> Path written


def check_voxel_size(path, voxel_size_mm, *, kind="voxel size"):
    """The pixel or voxel size (mm) given for ``path``: None when not given, else a finite number > 0.

    Whatever the input kind: a coefficient file or mesh that does not use it still refuses 0, -1 or NaN.

    Parameters
    ----------
    path : str or path
        The input it belongs to, for the message.
    voxel_size_mm : float, str or None
    kind : str, optional
        ``"voxel size"`` or ``"pixel size"``, for the message.

    Returns
    -------
    float or None

    Raises
    ------
    InputError
        Naming ``path`` and the command-line option.
    """
    if voxel_size_mm is None:
        return None
    try:
        return positive_number(f"{kind} (mm)", voxel_size_mm)
    except InputError as error:
        raise InputError(f"{str(path)!r}: {error} (--voxel-size / --pixel-size)") from None


def check_slice_folder(path):
    """Refuse a folder given as a CT stack that holds no slices, before anything else is asked of it.

    Parameters
    ----------
    path : path

    Returns
    -------
    None

    Raises
    ------
    InputError
        Naming the folder.
    """
    path = Path(path)
    if path.is_dir() and not any(p.suffix.lower() in (".tif", ".tiff", ".png") for p in path.iterdir()):
        raise InputError(f"folder {str(path)!r} holds no .tif/.tiff/.png slices, so it is no CT stack")


def load_2d_grains(path, pixel_size_mm, **segment_options):
    """The grains of an image file or a 2D ``.npy`` mask of one or many grains.

    Parameters
    ----------
    path : str or path
    pixel_size_mm : float
        Pixel side (mm).
    **segment_options
        Passed to `odec.grains.grain2d.segment_grains` (images only).

    Returns
    -------
    segmented : SegmentedImage
    image : ndarray or None
        The grey image (or the mask as floats), for pictures.

    Raises
    ------
    InputError
        Naming the file: missing, unreadable, an unknown format, or a ``.npy`` that is not 2D.
    """

    path = Path(path)
    pixel_size_mm = check_voxel_size(path, pixel_size_mm, kind="pixel size")
    suffix = path.suffix.lower()
    if suffix == ".npy":
        try:
            array = np.load(path, allow_pickle=False)
        except FileNotFoundError:
            raise InputError(f"{str(path)!r} does not exist") from None
        except (OSError, ValueError) as exc:
            raise InputError(f"cannot read {str(path)!r}: {exc}") from None
        if array.ndim != 2:
            raise InputError(f"{str(path)!r} holds a {array.ndim}D array of shape {array.shape}; a 2D mask is "
                             f"expected here")
        options = {k: v for k, v in segment_options.items() if k in ("min_pixels", "keep_border")}
        return grains_from_mask(array, pixel_size_mm, source=path.name, **options), array.astype(float)
    if suffix in IMAGE_SUFFIXES:
        image = read_grey_image(path)
        return segment_grains(image, pixel_size_mm, source=path.name, **segment_options), image
    raise InputError(f"{str(path)!r}: unknown 2D grain format {suffix!r} (images: "
                     f"{', '.join(IMAGE_SUFFIXES)}; masks: .npy)")


def _csv_text(table):
    buffer = io.StringIO()
    table.to_csv(buffer, index=False)
    return buffer.getvalue()


def _write_skipped(out, skipped, size_column, bbox_column):
    """``skipped.csv``: one row per region that did not become a grain, with its size and reason."""
    import pandas as pd

    columns = ["source", "region", size_column, "reason", bbox_column]
    table = pd.DataFrame([(s.source, s.label, s.size, s.reason, " ".join(map(str, s.bbox))) for s in skipped],
                         columns=columns)
    return write_text_atomic(out / "skipped.csv", _csv_text(table))


def describe_files(paths, pixel_size_mm, out_dir, *, spectrum=False, progress=None, **segment_options):
    """Segment and describe every 2D grain of ``paths`` and write the tables and pictures into ``out_dir``.

    Every file is read and segmented before anything is written, so a bad file stops the run with nothing
    half-done.

    Parameters
    ----------
    paths : list of str or path
        Images or 2D ``.npy`` masks (`load_2d_grains`).
    pixel_size_mm : float
        Pixel side (mm) of every input.
    out_dir : str or path
    spectrum : bool, optional
        Also write the mean Fourier spectrum's plot.
    progress : callable, optional
        Called with a message per grain.
    **segment_options
        Passed to `odec.grains.grain2d.segment_grains`.

    Returns
    -------
    DescribedSample
        The descriptors table (one row per grain), the Fourier spectra, the skipped regions and the written paths.

    Raises
    ------
    InputError
        When no file is given, a file is refused, or no grain is found at all.
    """
    import pandas as pd

    paths = [Path(p) for p in paths]
    if not paths:
        raise InputError("no input files")
    loaded = [(path, *load_2d_grains(path, pixel_size_mm, **segment_options)) for path in paths]
    grains = [g for _, segmented, _ in loaded for g in segmented.grains]
    skipped = [s for _, segmented, _ in loaded for s in segmented.skipped]
    if not grains:
        reasons = ", ".join(sorted({s.reason for s in skipped})) or "nothing above the threshold"
        raise InputError(f"no grain found in {len(paths)} file(s) ({len(skipped)} region(s) skipped: {reasons})")
    table, spectra = describe_grains(grains, progress=progress)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = {"descriptors": write_text_atomic(out / "descriptors.csv", _csv_text(table))}
    try:
        import pyarrow  # noqa: F401
    except ImportError:
        pass
    else:
        target = out / "descriptors.parquet"
        with replacing_file(target, suffix=".tmp.parquet") as partial:
            table.to_parquet(partial, index=False)
        written["parquet"] = target
    harmonics = pd.DataFrame(spectra, columns=[f"h{n}" for n in range(1, spectra.shape[1] + 1)])
    harmonics.insert(0, "label", table["label"].to_numpy())
    harmonics.insert(0, "source", table["source"].to_numpy())
    written["spectra"] = write_text_atomic(out / "spectra.csv", _csv_text(harmonics))
    written["skipped"] = _write_skipped(out, skipped, "pixels", "bbox_row0_col0_row1_col1")
    for path, segmented, image in loaded:
        written[f"labels:{path.name}"] = plot_labelled_grains(image, segmented, out / f"labels-{path.stem}.png")
    if spectrum:
        written["spectrum"] = plot_mean_spectrum(spectra, out / "spectrum.png")
    return DescribedSample(table, spectra, skipped, written)


MESH_SUFFIXES = (".stl", ".obj", ".ply", ".off")
HARMONIC_SUFFIXES = (".dat", ".anm")


def input_dimension(path):
    """2 or 3: what a grain file holds (a folder is a CT stack of slices; a TIFF may be either).

    Parameters
    ----------
    path : str or path

    Returns
    -------
    int

    Raises
    ------
    InputError
        For a missing or unreadable file, or an unknown format.

    Examples
    --------
    >>> from odec.examples import example_grain_path
    >>> input_dimension(example_grain_path("ma106a-00002"))
    3
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if path.is_dir() or suffix in MESH_SUFFIXES + HARMONIC_SUFFIXES:
        return 3
    if suffix == ".npy":
        try:
            return int(np.load(path, mmap_mode="r", allow_pickle=False).ndim)
        except FileNotFoundError:
            raise InputError(f"{str(path)!r} does not exist") from None
        except (OSError, ValueError) as exc:
            raise InputError(f"cannot read {str(path)!r}: {exc}") from None
    if suffix in (".tif", ".tiff"):
        import tifffile

        try:
            with tifffile.TiffFile(path) as tif:
                series = tif.series[0]
                shape = series.shape
        except FileNotFoundError:
            raise InputError(f"{str(path)!r} does not exist") from None
        except Exception as exc:
            raise InputError(f"cannot read TIFF {str(path)!r}: {exc}") from None
        if len(shape) == 2 or (len(shape) == 3 and shape[-1] in (3, 4)):
            return 2  # one grey or colour picture
        return 3
    if suffix in IMAGE_SUFFIXES:
        return 2
    raise InputError(f"{str(path)!r}: unknown grain format {suffix!r}")


def load_3d_grains(path, voxel_size_mm=None, *, voxels_across=100, size_mm=None, repair=False, units_mm=1.0,
                   **segment_options):
    """The grains of a CT stack, a 3D ``.npy``, a mesh or a coefficient file.

    Parameters
    ----------
    path : str or path
    voxel_size_mm : float, optional
        Voxel side (mm): needed by CT stacks and ``.npy`` volumes; a mesh's voxelisation step otherwise.
    voxels_across : int, optional
        Voxels across the equivalent diameter of a mesh or coefficient grain.
    size_mm : float, optional
        Rescale a coefficient grain to this equivalent diameter (mm).
    repair : bool, optional
        Let trimesh repair a mesh.
    units_mm : float, optional
        Millimetres per mesh unit.
    **segment_options
        Passed to `odec.grains.grain3d.segment_volume`.

    Returns
    -------
    grains : list of Grain3D
    skipped : list of SkippedGrain

    Raises
    ------
    InputError
        Naming the file: as its loader does, or a voxel volume without a voxel size.

    Examples
    --------
    >>> from odec.examples import example_grain_path
    >>> grains, skipped = load_3d_grains(example_grain_path("ma106a-00002"), voxels_across=24)
    >>> len(grains), skipped
    (1, [])
    """

    path = Path(path)
    suffix = path.suffix.lower()
    voxel_size_mm = check_voxel_size(path, voxel_size_mm)
    check_slice_folder(path)
    if suffix in MESH_SUFFIXES:
        return [grain_from_mesh(path, voxel_size_mm=voxel_size_mm, voxels_across=voxels_across, repair=repair,
                                units_mm=units_mm)], []
    if suffix in HARMONIC_SUFFIXES:
        return [grain_from_sh(path, voxels_across=voxels_across, size_mm=size_mm)], []
    if voxel_size_mm is None:
        raise InputError(f"{str(path)!r}: a voxel volume needs its voxel size (--voxel-size MM)")
    if suffix == ".npy":
        volume = np.load(path, allow_pickle=False)
        options = {k: v for k, v in segment_options.items() if k in ("min_voxels", "keep_border", "split")}
        segmented = segment_volume(volume.astype(bool) if volume.dtype != bool else volume, voxel_size_mm,
                                   source=path.name, clean_radius=0, **options)
    else:
        segmented = grains_from_ct(path, voxel_size_mm, **segment_options)
    return segmented.grains, segmented.skipped


def describe_files_3d(paths, voxel_size_mm, out_dir, *, sh_degree=None, progress=None, load_options=None):
    """Describe every 3D grain of ``paths`` into ``out_dir``.

    Writes ``descriptors.csv`` (`COLUMNS_3D`), ``views.csv`` (the 2D descriptors of each grain's three principal
    views), ``sh_spectra.csv`` (degree energies) and ``skipped.csv``. Everything is loaded before anything is
    written.

    Parameters
    ----------
    paths : list of str or path
        CT stacks, 3D ``.npy`` masks, meshes or coefficient files (`load_3d_grains`).
    voxel_size_mm : float or None
        Voxel side (mm); needed by voxel inputs.
    out_dir : str or path
    sh_degree : int, optional
        Degree of the spherical-harmonic fit.
    progress : callable, optional
    load_options : dict, optional
        Passed to `load_3d_grains`.

    Returns
    -------
    DescribedSample

    Raises
    ------
    InputError
        When no file is given, a file is refused, or no grain is found at all.
    """
    import pandas as pd

    paths = [Path(p) for p in paths]
    if not paths:
        raise InputError("no input files")
    grains, skipped = [], []
    for path in paths:
        found, dropped = load_3d_grains(path, voxel_size_mm, **(load_options or {}))
        grains.extend(found)
        skipped.extend(dropped)
    if not grains:
        raise InputError(f"no grain found in {len(paths)} file(s) ({len(skipped)} region(s) skipped: "
                         f"{', '.join(sorted({s.reason for s in skipped})) or 'nothing above the threshold'})")
    table, descriptions = describe_grains3d(grains, progress=progress, sh_degree=sh_degree)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = {"descriptors": write_text_atomic(out / "descriptors.csv", _csv_text(table))}
    views = []
    for description in descriptions:
        for k, view in enumerate(description.views, start=1):
            views.append({"source": description.row["source"], "grain": description.row["label"], "view": k,
                          **{key: value for key, value in view.items() if key not in ("source", "label")}})
    written["views"] = write_text_atomic(out / "views.csv", _csv_text(pd.DataFrame(views)))
    spectra = pd.DataFrame([{"source": d.row["source"], "label": d.row["label"],
                             **({f"E{n}": e for n, e in enumerate(d.harmonics.degree_spectrum())}
                                if d.harmonics is not None else {})} for d in descriptions])
    written["sh_spectra"] = write_text_atomic(out / "sh_spectra.csv", _csv_text(spectra))
    written["skipped"] = _write_skipped(out, skipped, "voxels", "bbox")
    return DescribedSample(table, spectra, skipped, written)
