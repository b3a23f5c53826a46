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
    """A test's name in progress lines and tables: shape, normal stress and seed."""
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
    """One `RunSpec` per normal stress (kPa); validates every stress first."""
    if not sigmas_kpa:
        raise InputError("at least one normal stress is needed")
    all_settings = [replace(settings, sigma_kpa=float(s)) for s in sigmas_kpa]
    return [RunSpec(run_key(s, shape), run_label(shape, s.sigma_kpa, s.seed), s, shape, source_clump_text)
            for s in all_settings]


def run_specs(specs, out_dir, *, workers=None, profile=None, timeout=None, progress=None, stream=None):
    """Run the tests (each in ``out_dir/runs/<key>``, resumed where a previous attempt stopped) and return their
    `ShearTestResult` in the order given. If any test fails, the others still finish and the first failure is
    raised afterwards, naming its folder. ``progress`` is a `ProgressBoard` (or None)."""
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
    """Run several groups of tests (each a list of `RunSpec`, say one series per material or assembly) in one pool,
    through `run_specs`; return each group's `ShearTestResult` list, in the order given."""
    flat = [spec for group in groups for spec in group]
    results = dict(zip((spec.key for spec in flat), run_specs(flat, out_dir, **options)))
    return [[results[spec.key] for spec in group] for group in groups]


def run_shear_series(settings, sigmas_kpa, shape, out_dir, *, workers=None, profile=None, timeout=None,
                     progress=None, source_clump_text=None):
    """Run one test per normal stress (in parallel, resumable), then write results.csv, envelope.json and the
    plots into ``out_dir``; the tests' folders are ``out_dir/runs/<key>``."""
    specs = series_specs(settings, sigmas_kpa, shape, source_clump_text=source_clump_text)
    Path(out_dir).mkdir(parents=True, exist_ok=True)
    tests = run_specs(specs, out_dir, workers=workers, profile=profile, timeout=timeout, progress=progress)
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
