"""Tests of one material at several normal stresses (and assemblies), run through the executor, and their
friction envelopes: what ``odec shear`` and ``odec demo`` do, and `run_shear_series` in Python."""

from dataclasses import dataclass, replace
from pathlib import Path

import pandas as pd

from ..atomic import write_json_atomic, write_text_atomic
from ..errors import InputError, LiggghtsRunError
from . import analysis
from .executor import RunSpec, execute_all
from .plots import plot_series
from .setup import run_key
from .states import DONE


def run_label(shape, sigma_kpa, seed):
    """A test's name in progress lines and tables: shape, normal stress and seed.

    Parameters
    ----------
    shape : GrainShape or GrainMixture
    sigma_kpa : float
        Normal stress (kPa).
    seed : int

    Returns
    -------
    str

    Examples
    --------
    >>> from odec.clumps.shapes import GrainShape
    >>> run_label(GrainShape.sphere(), 200, 1)
    'sphere_sigma200kPa_seed1'
    """
    return f"{shape.name}_sigma{float(sigma_kpa):g}kPa_seed{seed}"


@dataclass
class SeriesResult:
    """Tests of one material at several normal stresses, and their envelope."""

    tests: list
    envelope: analysis.FrictionEnvelope

    @property
    def table(self):
        return pd.DataFrame([t.row() for t in self.tests])


def series_specs(settings, sigmas_kpa, shape, *, source_clump_text=None):
    """One `RunSpec` per normal stress; every stress is validated before any spec is made.

    Parameters
    ----------
    settings : ShearSettings
        Its ``sigma_kpa`` is replaced by each stress.
    sigmas_kpa : sequence of float
        Normal stresses (kPa).
    shape : GrainShape or GrainMixture
    source_clump_text : str, optional

    Returns
    -------
    list of RunSpec

    Raises
    ------
    InputError
        For no stress, or a stress out of range.

    Examples
    --------
    >>> from odec.clumps.shapes import GrainShape
    >>> from odec.shear.settings import ShearSettings
    >>> [spec.label for spec in series_specs(ShearSettings(), [100, 200], GrainShape.sphere())]
    ['sphere_sigma100kPa_seed1', 'sphere_sigma200kPa_seed1']
    """
    if not sigmas_kpa:
        raise InputError("at least one normal stress is needed")
    all_settings = [replace(settings, sigma_kpa=float(s)) for s in sigmas_kpa]
    return [RunSpec(run_key(s, shape), run_label(shape, s.sigma_kpa, s.seed), s, shape, source_clump_text)
            for s in all_settings]


def run_specs(specs, out_dir, *, workers=None, profile=None, timeout=None, progress=None, stream=None):
    """Run tests, each in ``out_dir/runs/<key>`` and resumed where a previous attempt stopped.

    If any test fails, the others still finish and the first failure is raised afterwards, naming its folder.

    Parameters
    ----------
    specs : list of RunSpec
    out_dir : path
    workers : int, optional
        LIGGGHTS processes at once (default: one per core).
    profile : LiggghtsProfile, optional
    timeout : float, optional
        Seconds per test.
    progress : ProgressBoard, optional
    stream : file, optional
        Where failures are reported.

    Returns
    -------
    list of ShearTestResult
        In the order given.

    Raises
    ------
    LiggghtsRunError
        The first failure, after every test has finished.
    """
    base = Path(out_dir) / "runs"
    states = execute_all(specs, base, workers=workers, profile=profile, timeout=timeout, board=progress,
                         stream=stream)
    failed = [s for s in states if s.status != DONE]
    if failed:
        first = failed[0]
        raise LiggghtsRunError(f"{first.run.label}: {first.status}: {first.reason}"
                               + (f" ({len(failed) - 1} more not done)" if len(failed) > 1 else ""),
                               base / first.run.key)
    return [s.result for s in states]


def run_groups(groups, out_dir, **options):
    """Run several groups of tests (say one series per material or assembly) in one pool, through `run_specs`.

    Parameters
    ----------
    groups : list of list of RunSpec
    out_dir : path
    **options
        Passed to `run_specs`.

    Returns
    -------
    list of list of ShearTestResult
        Each group's results, in the order given.
    """
    flat = [spec for group in groups for spec in group]
    results = dict(zip((spec.key for spec in flat), run_specs(flat, out_dir, **options)))
    return [[results[spec.key] for spec in group] for group in groups]


def run_shear_series(settings, sigmas_kpa, shape, out_dir, *, workers=None, profile=None, timeout=None,
                     progress=None, source_clump_text=None):
    """Run one test per normal stress (in parallel, resumable), then write the series' tables and plots.

    Parameters
    ----------
    settings : ShearSettings
    sigmas_kpa : sequence of float
        Normal stresses (kPa).
    shape : GrainShape or GrainMixture
    out_dir : path
        Gets ``results.csv``, ``envelope.json`` and the plots; the tests' folders are ``out_dir/runs/<key>``.
    workers, profile, timeout, progress
        As `run_specs`.
    source_clump_text : str, optional

    Returns
    -------
    SeriesResult
        The tests and their friction envelope.
    """
    specs = series_specs(settings, sigmas_kpa, shape, source_clump_text=source_clump_text)
    Path(out_dir).mkdir(parents=True, exist_ok=True)
    tests = run_specs(specs, out_dir, workers=workers, profile=profile, timeout=timeout, progress=progress)
    return finish_series(tests, out_dir)


def finish_series(tests, out_dir):
    """The friction envelope of a series' accepted tests, and its files.

    Writes ``results.csv`` (every test, with ``accepted`` and the reason), ``envelope.json`` and PNG plots.

    Parameters
    ----------
    tests : list of ShearTestResult
    out_dir : path

    Returns
    -------
    SeriesResult

    Raises
    ------
    InputError
        When no test may enter an envelope (each rejection is named).
    """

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
