"""Glue: write a shear test's run directory, run it with the LIGGGHTS profile, read back and check its results."""

import json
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
from ..liggghts.parsers import parse_dump_custom, parse_dump_local, parse_fix_print
from ..atomic import update_json_atomic, write_json_atomic, write_text_atomic
from ..liggghts.profile import LiggghtsProfile, interrupt_all_runs, judge_run
from ..validation import no_control_characters
from . import analysis
from .pictures import write_sample_views
from .setup import GrainShape, make_input_set, run_key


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


@dataclass
class ShearTestResult:
    """One test at one normal stress: its summary, packing before and after shearing, history and directory."""

    sigma_kpa: float
    summary: analysis.StrengthSummary
    consolidated: analysis.PackingState
    final: analysis.PackingState
    history: pd.DataFrame
    run_dir: Path
    steady: bool = True  # consolidation met its force and kinetic-energy criteria before the chunk budget ran out

    @property
    def rejection(self):
        """Why this test may not enter an envelope ("" when it may): see `analysis.acceptance`."""
        return analysis.acceptance(self.summary, sigma_target_kpa=self.sigma_kpa, steady=self.steady)

    @property
    def accepted(self):
        return not self.rejection

    def row(self):
        return {
            "sigma_kpa": self.sigma_kpa,
            "tau_peak_kpa": self.summary.tau_peak_kpa,
            "tau_residual_kpa": self.summary.tau_residual_kpa,
            "displacement_at_peak_mm": self.summary.displacement_at_peak_mm,
            "sigma_measured_kpa": self.summary.sigma_mean_kpa,
            "dz_final_mm": self.summary.dz_final_mm,
            "dilation_angle_deg": self.summary.dilation_angle_deg,
            "void_ratio_consolidated": self.consolidated.void_ratio,
            "void_ratio_final": self.final.void_ratio,
            "coordination_consolidated": self.consolidated.coordination_number,
            "coordination_final": self.final.coordination_number,
            "grains": self.final.grains,
            "consolidation_steady": self.steady,
            "peak_reached": self.summary.peak_reached,
            "peak_kind": self.summary.peak_kind,
            "dz_min_mm": self.summary.dz_min_mm,
            "sigma_error_pct": 100.0 * (self.summary.sigma_mean_kpa / self.sigma_kpa - 1.0),
            "accepted": self.accepted,
            "rejected_because": self.rejection,
            "run_dir": str(self.run_dir),
        }


def prepare_run(settings, shape, run_dir, *, source_clump_text=None, profile=None):
    """Write the complete run directory (script, parameters, meshes, clump template, run.json); return it."""
    inputs = make_input_set(settings, shape, source_clump_text=source_clump_text)
    run_dir = inputs.write(run_dir)
    version = profile.version() if profile is not None else None
    write_json_atomic(run_dir / "run.json", {
        "key": run_key(settings, shape, inputs), "status": "prepared", "liggghts_version": version,
        "parameters": inputs.parameters,
    })
    return run_dir


def run_shear_test(settings, shape, run_dir, *, profile=None, timeout=None, progress=None, source_clump_text=None):
    """Prepare, run and read one shear test. Raises LiggghtsRunError if the run fails in any way."""
    profile = profile or LiggghtsProfile()
    run_dir = prepare_run(settings, shape, run_dir, source_clump_text=source_clump_text, profile=profile)
    params = json.loads((run_dir / "parameters.json").read_text())
    d = params["derived"]
    total = params["liggghts_variables"]["settle_steps"] + 2000 + d["shear_steps"]
    profile.run(run_dir, "in.shear", total_steps=total, timeout=timeout, progress=progress)
    try:
        result = read_shear_test(run_dir, shape)
    except (ParseError, InputError) as error:
        _mark(run_dir, status="failed", failure=f"outputs do not check out: {error}")
        raise LiggghtsRunError(f"outputs do not check out: {error}", run_dir) from error
    except LiggghtsRunError as error:
        _mark(run_dir, status="failed", failure=error.reason)
        raise
    write_text_atomic(run_dir / "history.csv", result.history.to_csv(index=False))
    write_sample_views(run_dir, title=f"{shape.name}, {settings.sigma_kpa:g} kPa, seed {settings.seed}: after shearing")
    _mark(run_dir, results=result.row())
    return result


def _mark(run_dir, **fields):
    update_json_atomic(Path(run_dir) / "run.json", **fields)


def read_shear_test(run_dir, shape):
    """Read a finished run directory into a ShearTestResult, after checking that the run really completed."""
    run_dir = Path(run_dir)
    status = json.loads((run_dir / "run.json").read_text()).get("status") if (run_dir / "run.json").exists() else None
    if status != "complete":
        raise LiggghtsRunError(f"run status is {status!r}, not 'complete'", run_dir)
    judge_run(run_dir, returncode=0)  # sentinel present, no ERROR, nothing lost
    params = json.loads((run_dir / "parameters.json").read_text())
    _check_insertion(run_dir, params["settings"]["grains"])
    v = params["liggghts_variables"]
    L, W, zbot = v["L"], v["W"], v["zbot"]
    raw = parse_fix_print(run_dir / "shear.txt")
    dumps = {}
    for name in ("consolidated.dump", "final.dump", "consolidated_pairs.dump", "final_pairs.dump"):
        frames = (parse_dump_local if "pairs" in name else parse_dump_custom)(run_dir / name)
        if len(frames) != 1:
            raise ParseError(f"{run_dir / name} holds {len(frames)} frames, not 1")
        dumps[name] = frames[0]
    _check_history(raw, dumps["consolidated.dump"].step, dumps["final.dump"].step, params, run_dir)
    history = analysis.shear_history(raw, length_m=L, width_m=W, area_shrinks=v.get("area_shrink", 1) == 1)
    summary = analysis.strength_summary(history)
    states, frames = [], []
    two_d = params["settings"].get("dimension", 3) == 2
    for atoms_file, pairs_file, z_platen, disp in (
        ("consolidated.dump", "consolidated_pairs.dump", raw["zplaten_m"].iloc[0], 0.0),
        ("final.dump", "final_pairs.dump", raw["zplaten_m"].iloc[-1], raw["disp_m"].iloc[-1]),
    ):
        atoms = dumps[atoms_file].data
        pairs = dumps[pairs_file].data
        if len(atoms) != dumps["consolidated.dump"].data.shape[0]:
            raise ParseError(f"{run_dir / atoms_file} holds {len(atoms)} spheres, the consolidated sample "
                             f"{dumps['consolidated.dump'].data.shape[0]}")
        escaped = analysis.escaped_grains(atoms, length_m=L, width_m=W, zbot_m=zbot, zplaten_m=z_platen,
                                          displacement_m=disp)
        if escaped:
            raise LiggghtsRunError(f"{escaped} particles lost (outside the box in {atoms_file})", run_dir)
        frames.append(atoms)
        if two_d:  # void ratio of the layer in its plane: areas
            states.append(analysis.packing_state(atoms, pairs, sample_volume_m3=L * (z_platen - zbot),
                                                 solid_volume_m3=analysis.solid_area(atoms, shape)))
        else:
            states.append(analysis.packing_state(atoms, pairs, sample_volume_m3=L * W * (z_platen - zbot),
                                                 solid_volume_m3=analysis.solid_volume(atoms, shape)))
    if two_d:
        drift = analysis.out_of_plane_displacement(frames[0], frames[1])
        limit = 1e-3 * params["liggghts_variables"]["d50"]
        if drift > limit:
            raise LiggghtsRunError(f"a sphere left the plane of the layer by {drift:.3g} m during shearing (allowed "
                                   f"{limit:.3g} m, 1e-3 D50)", run_dir)
    sigma = params["settings"]["sigma_kpa"]
    screen = (run_dir / "screen.txt").read_text(errors="replace")
    steady = re.findall(r"ODEC_CONSOLIDATED stage=test steady=(\d)", screen)
    return ShearTestResult(sigma, summary, states[0], states[1], history, run_dir, steady=steady[-1:] == ["1"])


def _check_history(raw, start_step, end_step, params, run_dir):
    """The shear history must hold exactly the rows ``fix print`` writes: one per multiple of its interval after the
    consolidated state up to the final one. A history cut short, or with a row missing, is refused."""
    every = params["derived"]["history_every"]
    if end_step - start_step != params["derived"]["shear_steps"]:
        raise ParseError(f"{run_dir}: the final dump is {end_step - start_step} steps after the consolidated one, "
                         f"not the {params['derived']['shear_steps']} shear steps")
    expected = np.arange((start_step // every + 1) * every, end_step + 1, every)
    steps = raw["step"].to_numpy() if "step" in raw else np.array([])
    if len(steps) != len(expected) or not np.array_equal(steps, expected):
        raise ParseError(f"{run_dir / 'shear.txt'}: {len(steps)} history rows, expected {len(expected)} (every "
                         f"{every} steps from {expected[0] if len(expected) else start_step} to {end_step}); "
                         f"the history is incomplete")


_INSERTED = re.compile(r"inserted (\d+) particle templates")


def _check_insertion(run_dir, wanted):
    screen = (Path(run_dir) / "screen.txt").read_text(errors="replace")
    counts = [int(n) for n in _INSERTED.findall(screen)]
    inserted = counts[0] if counts else 0
    if inserted != wanted:
        raise LiggghtsRunError(f"inserted only {inserted} of {wanted} grains (the insertion region was too full)",
                               run_dir)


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
    from .plots import plot_series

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
