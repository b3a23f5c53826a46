"""``odec library add``: grain files -> grains, descriptors and clumps in the library.

Every file is hashed and loaded (through the 2D and 3D grain loaders) before anything is written, so a file that
cannot be read, or that is already in another sample, stops the command with the library unchanged. Then each grain
is analysed (descriptors and an ODEC clump; in worker processes when ``workers > 1``) and written in its own
transaction: an interrupted add keeps the grains it finished, complete, and none half-written. A grain already in the
library with the same source hash and load settings is not recomputed; only what it lacks (descriptors of this odec
version, a clump with these settings) is.
"""

import hashlib
import math
import sys
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..validation import number_in_range, positive_integer, positive_number
from .seed import clump_row
from .store import settings_hash
from ..descriptors.files import input_dimension, load_2d_grains, load_3d_grains
from ..clumps.coverage import odec_clump
from ..clumps.shapes import GrainShape
from ..descriptors.describe import describe_grain2d
from ..descriptors.describe3d import describe_grain3d

DEFAULT_COVERAGE = {2: 0.98, 3: 0.85}  # the dissertation's tables 7.5-7.8


@dataclass
class GrainRecord:
    """One grain ready for the library: its mask and origin, descriptors and clump (pure data)."""

    dimension: int
    mask: np.ndarray
    voxel_size_mm: float
    equivalent_diameter_mm: float
    source_file: str
    source_sha256: str
    label: int
    origin: tuple
    load_settings: dict
    load_settings_sha256: str
    descriptor_set: str
    descriptors: dict | None = None
    clump: dict | None = None


@dataclass
class AddReport:
    added: list = field(default_factory=list)  # (grain id, source, label, what was new)
    unchanged: list = field(default_factory=list)  # (grain id, source, label): already complete
    failed: list = field(default_factory=list)  # (source, label, reason)
    skipped_regions: list = field(default_factory=list)  # odec.grains.masks.SkippedGrain


def source_sha256(path):
    """sha256 of a file's bytes, or of a folder's files (names and bytes, sorted by name).

    Parameters
    ----------
    path : str or path

    Returns
    -------
    str
        64 hexadecimal digits.

    Raises
    ------
    InputError
        For a missing or unreadable path.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "grain.dat"
    >>> _ = path.write_bytes(b"")
    >>> source_sha256(path)
    'e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855'
    """
    path = Path(path)
    digest = hashlib.sha256()
    if path.is_dir():
        for member in sorted(p for p in path.iterdir() if p.is_file()):
            digest.update(member.name.encode() + b"\0" + member.read_bytes())
    else:
        try:
            digest.update(path.read_bytes())
        except FileNotFoundError:
            raise InputError(f"{str(path)!r} does not exist") from None
        except OSError as error:
            raise InputError(f"cannot read {str(path)!r}: {error}") from None
    return digest.hexdigest()


@dataclass(frozen=True)
class AddSettings:
    """How grains are loaded, described and clumped. Lengths in mm."""

    pixel_size_mm: float | None = None  # 2D images and voxel volumes (CT stacks, .npy)
    voxels_across: int = 100  # meshes and coefficient files are voxelised this many voxels across
    size_mm: float | None = None  # coefficient files: equivalent diameter to scale to
    threshold: float | None = None
    polarity: str = "auto"
    clean_radius: int = 1
    keep_border: bool = False
    repair: bool = False
    coverage: float | None = None  # default 0.98 in 2D, 0.85 in 3D
    max_spheres: int | None = None
    sh_degree: int = 20

    def __post_init__(self):
        if self.pixel_size_mm is not None:
            positive_number("pixel/voxel size (mm)", self.pixel_size_mm)
        positive_integer("voxels across", self.voxels_across)
        if self.size_mm is not None:
            positive_number("size (mm)", self.size_mm)
        if self.coverage is not None:
            number_in_range("coverage", self.coverage, 0.05, 1.0)
        if self.max_spheres is not None:
            positive_integer("max spheres", self.max_spheres)
        positive_integer("spherical-harmonic degree", self.sh_degree)

    def load_settings(self, dimension, suffix):
        """The settings that change which mask a file gives (hashed into the grain's identity).

        Parameters
        ----------
        dimension : {2, 3}
        suffix : str
            The file's suffix (``.stl``, ``.dat``, ``.tif``, ...).

        Returns
        -------
        dict
        """
        if dimension == 2:
            return {"pixel_size_mm": self.pixel_size_mm, "threshold": self.threshold, "polarity": self.polarity,
                    "clean_radius": self.clean_radius, "keep_border": self.keep_border}
        if suffix in (".stl", ".ply", ".obj", ".off"):
            return {"voxel_size_mm": self.pixel_size_mm, "voxels_across": self.voxels_across, "repair": self.repair}
        if suffix in (".dat", ".anm"):
            return {"voxels_across": self.voxels_across, "size_mm": self.size_mm}
        return {"voxel_size_mm": self.pixel_size_mm, "threshold": self.threshold, "polarity": self.polarity,
                "clean_radius": self.clean_radius, "keep_border": self.keep_border}

    def clump_settings(self, dimension):
        """The settings of a grain's clump (hashed into the clump's identity): method, coverage target, sphere budget.

        Parameters
        ----------
        dimension : {2, 3}

        Returns
        -------
        dict
        """
        return {"method": "odec greedy, maximal balls", "coverage": self.coverage or DEFAULT_COVERAGE[dimension],
                "max_spheres": self.max_spheres}


def load_file(path, settings):
    """One grain file through the grain loaders.

    Parameters
    ----------
    path : str or path
    settings : AddSettings

    Returns
    -------
    dimension : int
    grains : list of Grain2D or Grain3D
    skipped : list of SkippedGrain

    Raises
    ------
    InputError
        Naming the file, as its loader does, or a 2D image without a pixel size.
    """

    path = Path(path)
    dimension = input_dimension(path)
    if dimension == 2:
        if settings.pixel_size_mm is None:
            raise InputError(f"{str(path)!r}: a 2D grain image needs its pixel size (--pixel-size MM)")
        options = {"keep_border": settings.keep_border}
        if path.suffix.lower() != ".npy":
            options.update(threshold=settings.threshold, polarity=settings.polarity, clean_radius=settings.clean_radius)
        segmented, _ = load_2d_grains(path, settings.pixel_size_mm, **options)
        return 2, segmented.grains, segmented.skipped
    options = {}
    if path.suffix.lower() not in (".npy", ".stl", ".ply", ".obj", ".off", ".dat", ".anm"):
        options.update(threshold=settings.threshold, polarity=settings.polarity, clean_radius=settings.clean_radius,
                       keep_border=settings.keep_border)
    grains, skipped = load_3d_grains(path, settings.pixel_size_mm, voxels_across=settings.voxels_across,
                                     size_mm=settings.size_mm, repair=settings.repair, **options)
    return 3, grains, skipped


def equivalent_diameter_mm(grain, dimension):
    """Diameter (mm) of the circle (2D) or sphere (3D) of the grain's area or volume.

    Parameters
    ----------
    grain : Grain2D or Grain3D
    dimension : {2, 3}

    Returns
    -------
    float

    Examples
    --------
    >>> import numpy as np
    >>> from skimage.morphology import ball
    >>> from odec.grains.grain3d import grain_from_voxels
    >>> f"{equivalent_diameter_mm(grain_from_voxels(np.pad(ball(8), 2), 0.02), 3):.4f}"
    '0.3182'
    """
    n = int(grain.mask.sum())
    if dimension == 2:
        return 2.0 * math.sqrt(n * grain.pixel_size_mm ** 2 / math.pi)
    return (6.0 * n * grain.voxel_size_mm ** 3 / math.pi) ** (1.0 / 3.0)


def analyse_grain(grain, dimension, settings):
    """Every descriptor of a grain's dimension and an ODEC clump of it.

    The clump is normalised the way the shear test uses it: unit equivalent diameter of the union (area-equivalent
    in 2D), centre of mass at the origin, with the union's exact inertia per unit density.

    Parameters
    ----------
    grain : Grain2D or Grain3D
    dimension : {2, 3}
    settings : AddSettings

    Returns
    -------
    descriptors : dict
    clump : dict
        A clump row (`odec.library.seed.clump_row`).
    """

    h = grain.pixel_size_mm if dimension == 2 else grain.voxel_size_mm
    if dimension == 2:
        descriptors = describe_grain2d(grain).row
    else:
        descriptors = describe_grain3d(grain, sh_degree=settings.sh_degree).row
    clump_settings = settings.clump_settings(dimension)
    result = odec_clump(grain.mask, coverage=clump_settings["coverage"], max_spheres=settings.max_spheres)
    centres = result.centres_vox * h
    radii = result.radii_vox * h
    name = f"{grain.name}"
    shape = (GrainShape.from_discs(name, centres, radii) if dimension == 2
             else GrainShape.from_spheres(name, centres, radii))
    clump = clump_row(shape, sample=None, method=clump_settings["method"], settings=clump_settings,
                      settings_sha256=settings_hash(clump_settings), coverage_target=result.target,
                      coverage_achieved=float(result.coverage), source=f"odec, from {grain.name}",
                      equivalent_diameter_mm=equivalent_diameter_mm(grain, dimension))
    return descriptors, clump


def add_files(library, sample, paths, settings=None, *, workers=1, progress=None, create_sample=None):
    """Add the grains of ``paths`` to ``sample``: each file's grains, their descriptors and an ODEC clump each.

    Every file is loaded before anything is stored. A grain already complete in the library is left unchanged;
    the others are described and clumped, and each is stored in its own transaction; a grain whose analysis
    fails is listed in ``failed`` and not stored.

    Parameters
    ----------
    library : ShapeLibrary
        Opened for writing.
    sample : str
    paths : list of str or path
        Grain files (images, CT stacks, ``.npy`` masks, meshes, coefficient files).
    settings : AddSettings, optional
        How grains are loaded, described and clumped.
    workers : int, optional
        Processes that describe and clump grains.
    progress : callable, optional
        ``progress(done, total, message)``, called as grains finish.
    create_sample : dict, optional
        Sample fields (location, d50_mm, ...) to create the sample if it does not exist; without it an unknown
        sample is an error.

    Returns
    -------
    AddReport
        Grains added, unchanged and failed, and the regions skipped in segmentation.

    Raises
    ------
    InputError
        For no files, a duplicate file, a file that is already another sample's, or a file without grains.
    """
    settings = settings or AddSettings()
    workers = positive_integer("workers", workers)
    paths = [Path(p) for p in paths]
    if not paths:
        raise InputError("no grain files given")
    sample_id = library.sample_id(sample)
    if sample_id is None and create_sample is None:
        library.sample(sample)  # raises, naming near samples
    # 1. hash and load every file before writing anything
    loaded, seen = [], {}
    report = AddReport()
    for path in paths:
        digest = source_sha256(path)
        if digest in seen:
            raise InputError(f"{str(path)!r} has the same content as {str(seen[digest])!r}: a duplicate grain file")
        seen[digest] = path
        other = library.source_elsewhere(sample_id if sample_id is not None else -1, digest)
        if other is not None:
            raise InputError(f"{str(path)!r} is already in the library as grains of sample {other!r}; a grain "
                             f"belongs to one sample")
        dimension, grains, skipped = load_file(path, settings)
        if not grains:
            raise InputError(f"{str(path)!r}: no grain found ({len(skipped)} region(s) skipped)")
        report.skipped_regions.extend(skipped)
        load_settings = settings.load_settings(dimension, path.suffix.lower())
        for grain in grains:
            loaded.append((path, digest, dimension, grain, load_settings))
    if sample_id is None:
        sample_id = library.create_sample(sample, **create_sample)
    # 2. analyse what is missing, write each grain in its own transaction
    todo = []
    for path, digest, dimension, grain, load_settings in loaded:
        load_hash = settings_hash(load_settings)
        descriptor_set = f"{dimension}d" if dimension == 2 else f"3d-sh{settings.sh_degree}"
        grain_id = library.find_grain(sample_id, digest, grain.label, load_hash)
        clump_hash = settings_hash(settings.clump_settings(dimension))
        if (grain_id is not None and library.has_descriptors(grain_id, descriptor_set)
                and library.has_clump(grain_id, clump_hash)):
            report.unchanged.append((grain_id, path.name, grain.label))
            continue
        h = grain.pixel_size_mm if dimension == 2 else grain.voxel_size_mm
        todo.append((grain, GrainRecord(dimension, grain.mask, h, equivalent_diameter_mm(grain, dimension),
                                        path.name, digest, int(grain.label),
                                        tuple(int(v) for v in grain.origin), load_settings, load_hash,
                                        descriptor_set)))
    total = len(todo)

    def store(record, outcome):
        descriptors, clump = outcome
        record.descriptors = descriptors
        record.clump = clump
        grain_id, added = library.insert_grain(sample_id, record)
        report.added.append((grain_id, record.source_file, record.label, added))
        if progress is not None:
            progress(len(report.added) + len(report.failed), total,
                     f"{record.source_file}#{record.label}: grain {grain_id}, {len(clump['spheres'])} "
                     f"{'discs' if record.dimension == 2 else 'spheres'}, coverage {clump['coverage_achieved']:.3f}, "
                     f"added {', '.join(added) or 'nothing (written meanwhile by another process)'}")

    def failed(record, error):
        report.failed.append((record.source_file, record.label, str(error)))
        if progress is not None:
            progress(len(report.added) + len(report.failed), total, f"{record.source_file}#{record.label}: {error}")

    if workers == 1 or total <= 1:
        for grain, record in todo:
            try:
                outcome = analyse_grain(grain, record.dimension, settings)
            except InputError as error:
                failed(record, error)
                continue
            store(record, outcome)
    else:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            futures = {pool.submit(analyse_grain, grain, record.dimension, settings): record for grain, record in todo}
            try:
                for future in as_completed(futures):
                    record = futures[future]
                    try:
                        outcome = future.result()
                    except InputError as error:
                        failed(record, error)
                        continue
                    store(record, outcome)
            except BaseException:
                for future in futures:
                    future.cancel()
                raise
    return report


def print_progress(done, total, message):
    """Print ``[done/total] message`` on one line to standard error (the CLI's progress of ``library add``).

    Parameters
    ----------
    done, total : int
    message : str

    Returns
    -------
    None
    """
    print(f"  [{done}/{total}] {message}", file=sys.stderr, flush=True)
