"""A shear test's run folder, both ways: it writes a run's inputs and its record, and it reads a finished run back
from the folder alone (settings, grain shapes, what the binary printed, results).

Like an input set of pymatgen, a :class:`RunFolder` is the one place that knows the folder's layout:

- the input files LIGGGHTS reads (``in.shear``, ``params.in``, meshes, clump templates; `ShearInputSet`) and
  odec's own record of them, ``parameters.json`` (settings, derived quantities, the grain shapes exactly);
- ``run.json``, the run's state, which only the folder writes: ``prepared``, ``running``, then ``complete``,
  ``failed`` or ``interrupted`` with the reason, the seconds the binary ran and its last step;
- what the binary wrote (``screen.txt``, ``log.liggghts``, dumps and the shear history), read by
  :meth:`RunFolder.read`, which refuses a run that did not really finish.
"""

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from ..atomic import update_json_atomic, write_json_atomic
from ..clumps.io import read_multisphere
from ..clumps.shapes import GrainMixture, GrainShape, shape_from_record
from ..errors import InputError, LiggghtsRunError, ParseError
from ..liggghts.markers import parse_screen
from ..liggghts.parsers import parse_dump_custom, parse_dump_local, parse_fix_print
from ..liggghts.profile import judge_run
from . import analysis
from .gradation import Gradation
from .settings import ShearSettings
from .setup import make_input_set, run_key

@dataclass
class ShearTestResult:
    """One test at one normal stress: its summary, packing before and after shearing, history and directory."""

    sigma_kpa: float
    summary: analysis.StrengthSummary
    consolidated: analysis.PackingState
    final: analysis.PackingState
    history: pd.DataFrame | None  # None for a result read back from a results table (`from_row`)
    run_dir: Path | None
    steady: bool = True  # consolidation met its force and kinetic-energy criteria before the chunk budget ran out
    void_ratio_target: float | None = None  # the void ratio it was prepared to, if any
    recorded_sheared_mm: float | None = None  # the distance sheared, when there is no history
    recorded_from: str | None = None  # the results table a result read back by `from_row` came from

    @property
    def sheared_mm(self):
        """The distance the test sheared (mm)."""
        if self.history is None:
            return self.recorded_sheared_mm
        return float(self.history["shear_displacement_mm"].iloc[-1])

    @classmethod
    def from_row(cls, row, recorded_from):
        """The result of a test as one row of ``results.csv`` recorded it (`row`), without history or folder.

        Its acceptance is judged again from the recorded numbers, by the same rules as a test read from its folder.

        Parameters
        ----------
        row : mapping
            A ``results.csv`` row (column name to value); the columns `row` writes.
        recorded_from : str
            Where the row came from (kept as `recorded_from`).

        Returns
        -------
        ShearTestResult

        Raises
        ------
        ParseError
            When a column is missing or a number is not finite.
        """
        def number(name):
            try:
                value = float(row[name])
            except KeyError:
                raise ParseError(f"the recorded row lacks the column {name!r}") from None
            except (TypeError, ValueError):
                raise ParseError(f"the recorded row's {name!r} is not a number: {row[name]!r}") from None
            if not np.isfinite(value):
                raise ParseError(f"the recorded row's {name!r} is not finite: {row[name]!r}")
            return value

        def optional(name):  # a column older tables lack, or that is empty when it does not apply
            value = row.get(name)
            return None if value is None or (isinstance(value, float) and np.isnan(value)) else number(name)

        def flag(name):
            value = row.get(name)
            if isinstance(value, str):
                value = {"true": True, "false": False}.get(value.strip().lower(), value)
            if not isinstance(value, (bool, np.bool_)):
                raise ParseError(f"the recorded row's {name!r} is not True or False: {value!r}")
            return bool(value)

        summary = analysis.StrengthSummary(
            tau_peak_kpa=number("tau_peak_kpa"), displacement_at_peak_mm=number("displacement_at_peak_mm"),
            tau_residual_kpa=number("tau_residual_kpa"), sigma_mean_kpa=number("sigma_measured_kpa"),
            dz_final_mm=number("dz_final_mm"), dilation_angle_deg=number("dilation_angle_deg"),
            peak_reached=flag("peak_reached"), peak_kind=str(row.get("peak_kind", "")),
            dz_min_mm=number("dz_min_mm"))
        grains = int(number("grains"))

        def packing(stage):
            coordination = number(f"coordination_{stage}")
            return analysis.PackingState(void_ratio=number(f"void_ratio_{stage}"), coordination_number=coordination,
                                         grains=grains, contacts=int(round(coordination * grains / 2)))

        return cls(sigma_kpa=number("sigma_kpa"), summary=summary, consolidated=packing("consolidated"),
                   final=packing("final"), history=None, run_dir=None, steady=flag("consolidation_steady"),
                   void_ratio_target=optional("void_ratio_target"), recorded_sheared_mm=optional("sheared_mm"),
                   recorded_from=recorded_from)

    @property
    def rejection(self):
        """Why this test may not enter an envelope ("" when it may): see `analysis.acceptance`."""
        return analysis.acceptance(self.summary, sigma_target_kpa=self.sigma_kpa, steady=self.steady,
                                   void_ratio=self.consolidated.void_ratio, void_ratio_target=self.void_ratio_target)

    @property
    def void_ratio_reached(self):
        """Whether the consolidated void ratio is within 0.02 of its target (None without a target)."""
        return analysis.void_ratio_reached(self.consolidated.void_ratio, self.void_ratio_target)

    @property
    def accepted(self):
        return not self.rejection

    def row(self):
        """The test's results as one row of ``results.csv``: stresses (kPa), displacements (mm), dilation, void ratios,
        coordination, grains, consolidation, peak and acceptance.

        Returns
        -------
        dict
        """
        return {
            "sigma_kpa": self.sigma_kpa,
            "tau_peak_kpa": self.summary.tau_peak_kpa,
            "tau_residual_kpa": self.summary.tau_residual_kpa,
            "displacement_at_peak_mm": self.summary.displacement_at_peak_mm,
            "sheared_mm": self.sheared_mm,
            "sigma_measured_kpa": self.summary.sigma_mean_kpa,
            "dz_final_mm": self.summary.dz_final_mm,
            "dilation_angle_deg": self.summary.dilation_angle_deg,
            "void_ratio_consolidated": self.consolidated.void_ratio,
            "void_ratio_target": self.void_ratio_target,
            "void_ratio_reached": self.void_ratio_reached,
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
            "run_dir": "" if self.run_dir is None else str(self.run_dir),
        }


RECORD = "run.json"
SCRIPT = "in.shear"
STATES = ("prepared", "running", "complete", "failed", "interrupted")


class RunFolder:
    """The folder of one shear test (``path``), whether prepared, running or finished."""

    def __init__(self, path):
        self.path = Path(path)
        self._parameters = None

    def __repr__(self):
        return f"RunFolder({str(self.path)!r})"

    # ---- writing ----------------------------------------------------------------------------------------------

    @classmethod
    def prepare(cls, settings, shape, path, *, source_clump_text=None, liggghts_version=None):
        """Write every input file of a test and its record (status ``prepared``, run key, parameters).

        Parameters
        ----------
        settings : ShearSettings
        shape : GrainShape or GrainMixture
        path : path
            The folder; created if missing.
        source_clump_text : str, optional
            The clump file the shape came from, kept beside the run.
        liggghts_version : str, optional
            Recorded in ``run.json``.

        Returns
        -------
        RunFolder
        """
        inputs = make_input_set(settings, shape, source_clump_text=source_clump_text)
        folder = cls(inputs.write(path))
        write_json_atomic(folder.path / RECORD, {
            "key": run_key(settings, shape, inputs), "status": "prepared", "liggghts_version": liggghts_version,
            "parameters": inputs.parameters,
        })
        return folder

    def update(self, **fields):
        """Add or change fields of ``run.json`` (atomically): the one writer of a run's record.

        Parameters
        ----------
        **fields
            For example ``status="running"``.

        Returns
        -------
        None

        Raises
        ------
        ValueError
            For an unknown status.
        """
        status = fields.get("status")
        if status is not None and status not in STATES:
            raise ValueError(f"unknown run status {status!r}")
        update_json_atomic(self.path / RECORD, **fields)

    def run(self, profile, *, script=SCRIPT, total_steps=None, timeout=None, progress=None):
        """Run the folder's script with ``profile`` and record the outcome in ``run.json``.

        A failed, timed-out or interrupted run is recorded as such, with its reason, and the error raised again.

        Parameters
        ----------
        profile : LiggghtsProfile
        script : str, optional
        total_steps : int, optional
            For progress; `planned_steps` by default.
        timeout : float, optional
            Seconds.
        progress : callable, optional

        Returns
        -------
        RunOutcome

        Raises
        ------
        LiggghtsRunError
            When the run fails, times out or is interrupted (KeyboardInterrupt is raised again as it is).
        """
        if total_steps is None and (self.path / "parameters.json").exists():
            total_steps = self.planned_steps()
        self.update(status="running", liggghts_version=profile.version(), liggghts_binary=profile.binary)
        try:
            outcome = profile.run(self.path, script, total_steps=total_steps, timeout=timeout, progress=progress)
        except LiggghtsRunError as error:
            self._record_failure(error)
            raise
        except KeyboardInterrupt as interrupt:
            error = getattr(interrupt, "run_error", None) or LiggghtsRunError("interrupted", self.path)
            self._record_failure(error, status="interrupted")
            raise
        self.update(status="complete", seconds=outcome.seconds, last_step=outcome.steps, failure=None)
        return outcome

    def _record_failure(self, error, status=None):
        if status is None:
            status = "interrupted" if error.reason.startswith(("interrupted", "timed out")) else "failed"
        self.update(status=status, failure=error.reason, seconds=error.seconds, last_step=error.last_step)

    # ---- reading ----------------------------------------------------------------------------------------------

    @property
    def record(self):
        """``run.json`` as a dict ({} before the folder is prepared)."""
        path = self.path / RECORD
        return json.loads(path.read_text()) if path.exists() else {}

    @property
    def status(self):
        return self.record.get("status")

    @property
    def parameters(self):
        """``parameters.json``: settings, shape, derived quantities, LIGGGHTS variables and seeds."""
        if self._parameters is None:
            path = self.path / "parameters.json"
            if not path.exists():
                raise InputError(f"{self.path}: not a shear-test folder (no parameters.json)")
            self._parameters = json.loads(path.read_text())
        return self._parameters

    def planned_steps(self):
        """Steps the script is expected to run: settle, about 2000 for approach and consolidation, and shear.

        Returns
        -------
        int
        """
        return (self.parameters["liggghts_variables"]["settle_steps"] + 2000
                + self.parameters["derived"]["shear_steps"])

    def settings(self):
        """The test's `ShearSettings`, rebuilt exactly from the folder's ``parameters.json``.

        Returns
        -------
        ShearSettings
        """
        data = dict(self.parameters["settings"])
        grading = data.pop("gradation")
        data["gradation"] = Gradation(tuple(map(float, grading["sizes_mm"])),
                                      tuple(map(float, grading["mass_fractions"])))  # exactly, not renormalised
        return ShearSettings(**data)

    def shape(self):
        """The grains of the test, rebuilt from the folder.

        Exactly from ``parameters.json`` where it holds their definition, else (folders written by older odec) from
        the clump templates beside it.

        Returns
        -------
        GrainShape or GrainMixture
        """
        shape = self.parameters["shape"]
        if "definition" in shape:
            return shape_from_record(shape["definition"])
        planar = shape.get("dimension", 3) == 2
        members = []
        for member in shape["members"]:
            if shape["spheres_per_grain"] == 1 and member["spheres"] == 1 and len(shape["members"]) == 1 \
                    and not (self.path / member["file"]).exists():
                return GrainShape.disc() if planar else GrainShape.sphere()
            centres, radii = read_multisphere(self.path / member["file"])
            members.append(GrainShape.from_discs(member["name"], centres[:, [0, 2]], radii) if planar
                           else GrainShape.from_spheres(member["name"], centres, radii))
        if len(members) == 1:
            return members[0]
        classes = len(self.parameters["settings"]["gradation"]["sizes_mm"])
        shares = np.zeros((len(members), classes))
        sizes = [round(s, 9) for s in self.parameters["settings"]["gradation"]["sizes_mm"]]
        for template in shape["templates"]:
            shares[template["member"], sizes.index(round(template["size_mm"], 9))] += template["mass_fraction"]
        shares /= shares.sum(axis=0, keepdims=True)
        return GrainMixture(shape["name"], tuple(members), tuple(map(tuple, shares)))

    def screen(self):
        """What the binary printed, by marker.

        Returns
        -------
        ScreenRecord
            Empty when there is no ``screen.txt``.
        """
        path = self.path / "screen.txt"
        return parse_screen(path.read_text(errors="replace") if path.exists() else "")

    def read(self, shape=None):
        """The finished test, after checking that the run really completed.

        The checks: its status, the binary's sentinel, no error, every grain inserted and none lost, a complete shear
        history.

        Parameters
        ----------
        shape : GrainShape or GrainMixture, optional
            The test's grain shape when the caller has it; by default the folder's own (:meth:`shape`).

        Returns
        -------
        ShearTestResult

        Raises
        ------
        LiggghtsRunError
            When the run did not complete, or lost or failed to insert grains.
        ParseError
            When an output is cut or inconsistent.
        """
        run_dir = self.path
        status = self.status
        if status != "complete":
            raise LiggghtsRunError(f"run status is {status!r}, not 'complete'", run_dir)
        screen = self.screen()
        judge_run(run_dir, returncode=0, screen=screen)  # sentinel present, no ERROR, nothing lost
        shape = shape if shape is not None else self.shape()
        params = self.parameters
        wanted = params["settings"]["grains"]
        inserted = screen.inserted[0] if screen.inserted else 0
        if inserted != wanted:
            raise LiggghtsRunError(f"inserted only {inserted} of {wanted} grains (the insertion region was too "
                                   f"full)", run_dir)
        v = params["liggghts_variables"]
        L, W, zbot = v["L"], v["W"], v["zbot"]
        raw = parse_fix_print(run_dir / "shear.txt")
        dumps = {}
        for name in ("consolidated.dump", "final.dump", "consolidated_pairs.dump", "final_pairs.dump"):
            frames = (parse_dump_local if "pairs" in name else parse_dump_custom)(run_dir / name)
            if len(frames) != 1:
                raise ParseError(f"{run_dir / name} holds {len(frames)} frames, not 1")
            dumps[name] = frames[0]
        _check_history(raw, dumps["consolidated.dump"].step, dumps["final.dump"].step, params, run_dir,
                       stopped=screen.shear_stop)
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
            limit = 1e-3 * v["d50"]
            if drift > limit:
                raise LiggghtsRunError(f"a sphere left the plane of the layer by {drift:.3g} m during shearing "
                                       f"(allowed {limit:.3g} m, 1e-3 D50)", run_dir)
        return ShearTestResult(params["settings"]["sigma_kpa"], summary, states[0], states[1], history, run_dir,
                               steady=screen.test_consolidation_steady,
                               void_ratio_target=params["settings"].get("target_void_ratio"))


def _check_history(raw, start_step, end_step, params, run_dir, *, stopped=None):
    """The shear history must hold exactly the rows ``fix print`` writes: one per multiple of its interval after the
    consolidated state up to the final one. A history cut short, or with a row missing, is refused.

    A shear that stops after its peak (``stop_after_peak``) runs whole chunks up to its full displacement, and must
    have said where it stopped (``stopped``, the ``ODEC_SHEAR_STOPPED`` fields)."""
    every = params["derived"]["history_every"]
    variables = params["liggghts_variables"]
    steps_run = end_step - start_step
    if params["settings"].get("stop_after_peak"):
        chunk, chunks = variables["stop_chunk"], variables["stop_max_chunks"]
        if stopped is None:
            raise ParseError(f"{run_dir}: a shear that stops after its peak never said where it stopped")
        if steps_run <= 0 or steps_run % chunk or steps_run > chunk * chunks:
            raise ParseError(f"{run_dir}: the final dump is {steps_run} steps after the consolidated one, not a "
                             f"whole number of {chunk}-step chunks up to {chunk * chunks}")
    elif steps_run != params["derived"]["shear_steps"]:
        raise ParseError(f"{run_dir}: the final dump is {steps_run} steps after the consolidated one, "
                         f"not the {params['derived']['shear_steps']} shear steps")
    expected = np.arange((start_step // every + 1) * every, end_step + 1, every)
    steps = raw["step"].to_numpy() if "step" in raw else np.array([])
    if len(steps) != len(expected) or not np.array_equal(steps, expected):
        raise ParseError(f"{run_dir / 'shear.txt'}: {len(steps)} history rows, expected {len(expected)} (every "
                         f"{every} steps from {expected[0] if len(expected) else start_step} to {end_step}); "
                         f"the history is incomplete")
