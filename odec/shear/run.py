"""One shear test: load its grain shape, write its folder, run it with the LIGGGHTS profile, read back and check its
results. Several tests run through `odec.shear.executor`; a series and its envelope is `odec.shear.series`."""

import re
from pathlib import Path

import numpy as np

from ..atomic import write_text_atomic
from ..clumps.builtin import BUILTIN_CLUMPS, builtin_clump
from ..clumps.io import read_multisphere
from ..errors import InputError, LiggghtsRunError, ParseError
from ..liggghts.profile import LiggghtsProfile
from ..validation import no_control_characters
from .folder import RunFolder, ShearTestResult  # noqa: F401 (ShearTestResult: importable here)
from .pictures import write_sample_views
from .setup import GrainShape


def load_shape(particles, *, dimension=3):
    """The grain shape of a ``dimension``-D shear test, from a name or a clump file.

    3D: ``"spheres"``, a built-in 3D clump key (e.g. ``daytona-beach-3d-1``) or a multisphere file ``x y z r``.
    2D: ``"discs"``, a built-in 2D clump key (e.g. ``daytona-beach-2d-2``) or a multisphere file of discs
    (``x y 0 r``, all in the plane z = 0).

    Parameters
    ----------
    particles : str or path
    dimension : {2, 3}, optional

    Returns
    -------
    shape : GrainShape
        Normalised to unit equivalent diameter, centre of mass at the origin.
    source_clump_text : str or None
        The clump file's text, kept beside the run.

    Raises
    ------
    InputError
        For a clump of the other dimension, a 2D clump file with discs off the plane z = 0, or a file that
        `odec.clumps.io.read_multisphere` refuses.

    Examples
    --------
    >>> shape, text = load_shape("daytona-beach-3d-1")
    >>> shape.name, len(shape.radii), text
    ('daytona-beach-3d-1', 39, None)
    >>> load_shape("discs", dimension=2)[0].name
    'disc'
    """
    spec = no_control_characters("particles", particles)
    planar = dimension == 2
    build = GrainShape.from_discs if planar else GrainShape.from_spheres
    if spec in ("spheres", "sphere") or (planar and spec in ("discs", "disc")):
        return (GrainShape.disc() if planar else GrainShape.sphere()), None
    if spec in BUILTIN_CLUMPS:
        clump = builtin_clump(spec)
        if clump.dimension != dimension:
            hint = ("the quasi-2D test needs a 2D clump (see 'odec clumps')" if planar else
                    "the 3D shear test needs a 3D clump (or run the quasi-2D test: --dimension 2)")
            kind = "discs, " if clump.dimension == 2 else ""
            raise InputError(f"{spec!r} is a {clump.dimension}D clump ({kind}{clump.source}); {hint}")
        return build(spec, clump.centres[:, :2] if planar else clump.centres, clump.radii), None
    path = Path(spec)
    centres, radii = read_multisphere(path)
    if planar and np.any(np.abs(centres[:, 2]) > 1e-12 * max(1.0, float(np.abs(centres).max()))):
        raise InputError(f"{str(path)!r}: a 2D clump has every disc in the plane z = 0 (rows 'x y 0 r')")
    name = re.sub(r"[^A-Za-z0-9_.-]+", "_", path.stem) or "clump"
    return build(name, centres[:, :2] if planar else centres, radii), path.read_text()


def prepare_run(settings, shape, run_dir, *, source_clump_text=None, profile=None):
    """Write a test's complete folder (script, parameters, meshes, clump template, ``run.json``) without running it.

    Parameters
    ----------
    settings : ShearSettings
    shape : GrainShape or GrainMixture
    run_dir : path
    source_clump_text : str, optional
        The clump file the shape came from, kept beside the run.
    profile : LiggghtsProfile, optional
        Recorded in ``run.json``.

    Returns
    -------
    path
        ``run_dir``.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from odec.clumps.shapes import GrainShape
    >>> from odec.shear.settings import ShearSettings
    >>> folder = prepare_run(ShearSettings(), GrainShape.sphere(), pathlib.Path(tempfile.mkdtemp()) / "test")
    >>> (folder / "in.shear").is_file(), (folder / "run.json").is_file()
    (True, True)
    """
    version = profile.version() if profile is not None else None
    return RunFolder.prepare(settings, shape, run_dir, source_clump_text=source_clump_text,
                             liggghts_version=version).path


def run_shear_test(settings, shape, run_dir, *, profile=None, timeout=None, progress=None, source_clump_text=None):
    """Prepare, run and read one shear test.

    Parameters
    ----------
    settings : ShearSettings
    shape : GrainShape or GrainMixture
    run_dir : path
    profile : LiggghtsProfile, optional
        The binary and how to call it; found on the PATH by default.
    timeout : float, optional
        Seconds before the run is stopped.
    progress : callable, optional
        Called with each stage and progress line.
    source_clump_text : str, optional

    Returns
    -------
    ShearTestResult

    Raises
    ------
    LiggghtsRunError
        When the run fails in any way: an error, a timeout, an interruption, lost particles, or outputs that do not
        check out.
    """
    profile = profile or LiggghtsProfile()
    folder = RunFolder.prepare(settings, shape, run_dir, source_clump_text=source_clump_text,
                               liggghts_version=profile.version())
    folder.run(profile, timeout=timeout, progress=progress)
    try:
        result = folder.read(shape)
    except (ParseError, InputError) as error:
        folder.update(status="failed", failure=f"outputs do not check out: {error}")
        raise LiggghtsRunError(f"outputs do not check out: {error}", folder.path) from error
    except LiggghtsRunError as error:
        folder.update(status="failed", failure=error.reason)
        raise
    write_text_atomic(folder.path / "history.csv", result.history.to_csv(index=False))
    write_sample_views(folder.path, title=f"{shape.name}, {settings.sigma_kpa:g} kPa, seed {settings.seed}: after "
                                          f"shearing")
    folder.update(results=result.row())
    return result


def read_shear_test(run_dir, shape=None):
    """Read a finished run folder, after checking that the run really completed (`RunFolder.read`).

    Parameters
    ----------
    run_dir : path
    shape : GrainShape or GrainMixture, optional
        The folder's own shape (from ``parameters.json`` or its clump files) when omitted.

    Returns
    -------
    ShearTestResult

    Raises
    ------
    LiggghtsRunError
        When the run did not complete.
    ParseError
        When its outputs are cut or inconsistent.
    """
    return RunFolder(run_dir).read(shape)
