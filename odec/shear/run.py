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
    """A grain shape for a ``dimension``-D shear test -> (GrainShape, source clump text or None).

    3D: ``"spheres"``, a built-in 3D clump key (e.g. ``daytona-beach-3d-1``) or a multisphere file ``x y z r``.
    2D: ``"discs"``, a built-in 2D clump key (e.g. ``daytona-beach-2d-2``) or a multisphere file of discs
    (``x y 0 r``, all in the plane z = 0).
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
    """Write the complete run directory (script, parameters, meshes, clump template, run.json); return its path."""
    version = profile.version() if profile is not None else None
    return RunFolder.prepare(settings, shape, run_dir, source_clump_text=source_clump_text,
                             liggghts_version=version).path


def run_shear_test(settings, shape, run_dir, *, profile=None, timeout=None, progress=None, source_clump_text=None):
    """Prepare, run and read one shear test. Raises LiggghtsRunError if the run fails in any way."""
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
    """Read a finished run directory into a ShearTestResult, after checking that the run really completed
    (`RunFolder.read`); the grain shape is the folder's own unless given."""
    return RunFolder(run_dir).read(shape)
