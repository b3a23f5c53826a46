"""Glue: write a shear test's run directory, run it with the LIGGGHTS profile, read back and check its results."""

import os
import re
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pandas as pd

from ..clumps.builtin import BUILTIN_CLUMPS, builtin_clump
from ..clumps.io import read_multisphere
from ..errors import InputError, LiggghtsRunError, OdecError, ParseError
from ..atomic import write_json_atomic, write_text_atomic
from ..liggghts.profile import LiggghtsProfile, interrupt_all_runs
from ..validation import no_control_characters
from . import analysis
from .folder import RunFolder, ShearTestResult  # noqa: F401 (ShearTestResult: importable here)
from .pictures import write_sample_views
from .setup import GrainShape
from .plots import plot_series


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


def run_directory_name(shape, sigma_kpa, seed):
    return f"{shape.name}_sigma{float(sigma_kpa):g}kPa_seed{seed}"


@dataclass
class SeriesResult:
    """Tests of one material at several normal stresses, and their envelope."""

    tests: list
    envelope: analysis.FrictionEnvelope

    @property
    def table(self):
        return pd.DataFrame([t.row() for t in self.tests])


@dataclass
class ShearJob:
    """One test to run: settings, grain shape and run directory."""

    settings: object
    shape: GrainShape
    run_dir: Path
    source_clump_text: str | None = None


def run_shear_jobs(jobs, *, workers=None, profile=None, timeout=None, progress=None):
    """Run tests in parallel (``workers`` LIGGGHTS processes, default: cores); return results in job order.

    Jobs are started in the order given, so put the longest first. If any test fails, the others still finish and
    the first failure is raised afterwards (its message names its run directory). ``progress`` is a
    `ProgressBoard` (or None).
    """
    profile = profile or LiggghtsProfile()
    workers = workers or min(len(jobs), os.cpu_count() or 1)

    def one(job):
        label = Path(job.run_dir).name
        callback = progress.callback(label) if progress else None
        try:
            return run_shear_test(job.settings, job.shape, job.run_dir, profile=profile, timeout=timeout,
                                  progress=callback, source_clump_text=job.source_clump_text)
        finally:
            if progress:
                progress.finished(label)

    with ThreadPoolExecutor(max_workers=workers) as pool:
        futures = [pool.submit(one, job) for job in jobs]
        results, errors = [], []
        try:
            for f in futures:
                try:
                    results.append(f.result())
                except OdecError as error:
                    errors.append(error)
        except KeyboardInterrupt:
            # Ctrl-C reaches only this thread (LIGGGHTS runs in its own session): stop the queued jobs and the
            # running binaries; their run directories are marked failed, "interrupted".
            for f in futures:
                f.cancel()
            interrupt_all_runs()
            raise
    if errors:
        raise errors[0]
    return results


def series_jobs(settings, sigmas_kpa, shape, out_dir, *, source_clump_text=None):
    """One job per normal stress, run directories under ``out_dir``; validates every stress first."""
    if not sigmas_kpa:
        raise InputError("at least one normal stress is needed")
    all_settings = [replace(settings, sigma_kpa=float(s)) for s in sigmas_kpa]
    return [ShearJob(s, shape, Path(out_dir) / run_directory_name(shape, s.sigma_kpa, s.seed), source_clump_text)
            for s in all_settings]


def run_shear_series(settings, sigmas_kpa, shape, out_dir, *, workers=None, profile=None, timeout=None,
                     progress=None, source_clump_text=None):
    """Run one test per normal stress (in parallel), then write results.csv, envelope.json and the plots."""
    jobs = series_jobs(settings, sigmas_kpa, shape, out_dir, source_clump_text=source_clump_text)
    Path(out_dir).mkdir(parents=True, exist_ok=True)
    tests = run_shear_jobs(jobs, workers=workers, profile=profile, timeout=timeout, progress=progress)
    return finish_series(tests, out_dir)


def finish_series(tests, out_dir):
    """Envelope (of the accepted tests only), results.csv (every test, with ``accepted`` and the reason),
    envelope.json and PNG plots. Raises InputError when no test may enter an envelope."""

    tests = sorted(tests, key=lambda t: t.sigma_kpa)
    good = [t for t in tests if t.accepted]
    out_dir = Path(out_dir)
    table = pd.DataFrame([t.row() for t in tests])
    write_text_atomic(out_dir / "results.csv", table.to_csv(index=False))
    if not good:
        raise InputError("no test may enter a friction envelope: " + "; ".join(
            f"{t.run_dir.name}: {t.rejection}" for t in tests) + f" (results in {out_dir / 'results.csv'})")
    envelope = analysis.friction_envelope(
        [t.sigma_kpa for t in good], [t.summary.tau_peak_kpa for t in good],
        [t.summary.tau_residual_kpa for t in good], [t.summary.dilation_angle_deg for t in good])
    series = SeriesResult(tests, envelope)
    write_json_atomic(out_dir / "envelope.json", {**envelope.as_dict(),
                                                  "peak_reached": all(t.summary.peak_reached for t in good),
                                                  "tests_rejected": len(tests) - len(good)})
    plot_series(series, out_dir)
    return series
