"""Real, tiny direct shear tests in LIGGGHTS: spheres and the Daytona Beach clump of table 7.8."""

import json
import sys

import numpy as np
import pandas as pd
import pytest

from odec.errors import LiggghtsRunError
from odec.liggghts.parsers import parse_dump_custom, parse_fix_print, parse_stage_costs
from odec.shear.folder import RunFolder
from odec.shear.gradation import Gradation
from odec.shear.run import load_shape, read_shear_test, run_shear_test
from odec.shear.series import run_shear_series
from odec.shear.setup import ShearSettings

pytestmark = pytest.mark.liggghts

TINY = dict(grains=64, box_length_mm=1.9, box_width_mm=1.9, shear_displacement_mm=0.06,
            gradation=Gradation.from_d50_cu(0.375, 1.2, classes=3), history_rows=60)


@pytest.fixture(scope="module")
def sphere_series(tmp_path_factory):
    out = tmp_path_factory.mktemp("spheres")
    shape, _ = load_shape("spheres")
    return run_shear_series(ShearSettings(seed=5, **TINY), [100.0, 200.0], shape, out), out


def test_series_writes_results_envelope_and_plots(sphere_series):
    series, out = sphere_series
    table = pd.read_csv(out / "results.csv")
    assert list(table["sigma_kpa"]) == [100.0, 200.0]
    assert {"tau_peak_kpa", "tau_residual_kpa", "void_ratio_consolidated", "coordination_final", "run_dir"} <= set(
        table.columns)
    envelope = json.loads((out / "envelope.json").read_text())
    for key in ("phi_peak_deg", "phi_residual_deg", "c_peak_kpa", "r2_peak", "dilation_angle_deg"):
        assert key in envelope
    assert 0 < envelope["phi_peak_deg"] < 60
    for name in ("shear_stress.png", "dilation.png", "envelope.png"):
        assert (out / name).stat().st_size > 1000


def test_run_directory_is_self_describing(sphere_series):
    series, _ = sphere_series
    run_dir = series.tests[0].run_dir
    for name in ("in.shear", "params.in", "contact.in", "particles.in", "lower_box.stl", "upper_box.stl",
                 "platen.stl", "log.liggghts", "screen.txt", "run.json", "shear.txt", "history.csv"):
        assert (run_dir / name).exists(), name
    history = pd.read_csv(run_dir / "history.csv")
    assert list(history.columns) == ["step", "shear_displacement_mm", "shear_stress_kpa", "normal_stress_kpa", "dz_mm"]
    record = json.loads((run_dir / "run.json").read_text())
    assert record["status"] == "complete"
    assert record["liggghts_version"].startswith("LIGGGHTS (Version LIGGGHTS-PUBLIC 3.8")
    assert record["parameters"]["seeds"]["user_seed"] == 5
    assert record["parameters"]["derived"]["timestep_s"] > 0
    assert record["parameters"]["derived"]["shear_velocity_m_s"] > 0


def test_servo_holds_normal_stress(sphere_series):
    series, _ = sphere_series
    for test in series.tests:
        assert test.summary.sigma_mean_kpa == pytest.approx(test.sigma_kpa, rel=0.05)
        assert test.final.grains == 64
        assert test.consolidated.void_ratio > 0.3


def test_same_seed_same_numbers_other_seed_other_assembly(sphere_series, tmp_path):
    series, _ = sphere_series
    shape, _ = load_shape("spheres")
    again = run_shear_test(ShearSettings(seed=5, sigma_kpa=100.0, **TINY), shape, tmp_path / "again")
    assert again.row()["tau_peak_kpa"] == series.tests[0].row()["tau_peak_kpa"]
    pd.testing.assert_frame_equal(again.history, series.tests[0].history)
    other = run_shear_test(ShearSettings(seed=6, sigma_kpa=100.0, **TINY), shape, tmp_path / "other")
    a = parse_dump_custom(again.run_dir / "consolidated.dump")[-1].data
    b = parse_dump_custom(other.run_dir / "consolidated.dump")[-1].data
    assert not np.allclose(a[["x", "y", "z"]].to_numpy(), b[["x", "y", "z"]].to_numpy())


def test_failed_run_is_never_read_as_a_result(sphere_series, tmp_path):
    series, _ = sphere_series
    run_dir = series.tests[0].run_dir
    record = json.loads((run_dir / "run.json").read_text())
    broken = tmp_path / "broken"
    broken.mkdir()
    for f in run_dir.iterdir():
        (broken / f.name).write_bytes(f.read_bytes())
    screen = (broken / "screen.txt").read_text()
    (broken / "screen.txt").write_text(screen.replace("ODEC_RUN_COMPLETE", "something else"))
    shape, _ = load_shape("spheres")
    with pytest.raises(LiggghtsRunError, match="sentinel"):
        read_shear_test(broken, shape)
    record["status"] = "failed"
    (broken / "run.json").write_text(json.dumps(record))
    with pytest.raises(LiggghtsRunError, match="status"):
        read_shear_test(broken, shape)


def test_daytona_clumps_run_as_multisphere_bodies(tmp_path):
    shape, _ = load_shape("daytona-beach-3d-1")
    settings = ShearSettings(sigma_kpa=150.0, seed=2, **{**TINY, "shear_displacement_mm": 0.02})
    result = run_shear_test(settings, shape, tmp_path / "daytona")
    atoms = parse_dump_custom(result.run_dir / "final.dump")[-1].data
    assert atoms["mol"].nunique() == 64 and len(atoms) == 64 * 39
    assert result.final.grains == 64
    log = (result.run_dir / "log.liggghts").read_text()
    assert "particletemplate/multisphere" in (result.run_dir / "particles.in").read_text()
    assert "inertia" in log.lower()


def test_linear_contact_model_runs(tmp_path):
    shape, _ = load_shape("spheres")
    settings = ShearSettings(sigma_kpa=100.0, contact_model="hooke/stiffness", stiffness_n_per_m=5e4,
                             **{**TINY, "shear_displacement_mm": 0.03})
    result = run_shear_test(settings, shape, tmp_path / "hooke")
    assert "hooke/stiffness" in (result.run_dir / "contact.in").read_text()
    assert result.summary.sigma_mean_kpa == pytest.approx(100.0, rel=0.1)
    # the servo tuned for Hertz leaves this soft linear sample ringing: reported, not hidden
    assert isinstance(result.row()["consolidation_steady"], bool)


def test_a_run_folder_holds_vtk_states_and_a_picture(sphere_series):
    """ParaView-ready states (meshio VTU: radius, grain id, displacement, velocity) and a PNG after shearing."""
    import meshio

    series, _ = sphere_series
    run_dir = series.tests[0].run_dir
    consolidated, final = meshio.read(run_dir / "consolidated.vtu"), meshio.read(run_dir / "final.vtu")
    assert len(final.points) == len(consolidated.points) == 64
    for name in ("radius", "grain_id", "displacement", "velocity"):
        assert name in final.point_data, name
    assert np.allclose(consolidated.point_data["displacement"], 0.0)
    # the upper half moved with the box, the lower half stayed: displacements span (about) the shear distance
    dx = final.point_data["displacement"][:, 0]
    shear_m = series.tests[0].history["shear_displacement_mm"].iloc[-1] * 1e-3
    assert dx.max() > 0.5 * shear_m and abs(dx.min()) < 0.5 * shear_m
    assert "final.vtu" in (run_dir / "states.pvd").read_text()
    assert (run_dir / "sample.png").stat().st_size > 5000


def test_constant_force_loading_holds_the_vertical_force(tmp_path):
    """normal_load = force (the dissertation's): the platen force stays sigma L W while the shear plane shrinks."""
    shape, _ = load_shape("spheres")
    settings = ShearSettings(sigma_kpa=100.0, normal_load="force", seed=3, **{**TINY, "shear_displacement_mm": 0.3})
    result = run_shear_test(settings, shape, tmp_path / "force")
    assert "(${L}-${area_shrink}*f_upper[7])" in (result.run_dir / "in.shear").read_text()
    assert "variable        area_shrink equal 0" in (result.run_dir / "params.in").read_text()
    raw = parse_fix_print(result.run_dir / "shear.txt")
    target = 100e3 * TINY["box_length_mm"] * TINY["box_width_mm"] * 1e-6
    assert np.allclose(raw["ftarget_n"], target)
    assert raw["fz_platen_n"].mean() == pytest.approx(target, rel=0.03)


def test_a_series_given_again_resumes_instead_of_running_again(sphere_series, capsys):
    # odec shear and run_shear_series run through the campaigns' executor: tests already done in OUT/runs/<key>
    # are read back, not run again
    series, out = sphere_series
    attempts = {t.run_dir: json.loads((t.run_dir / "run.json").read_text())["attempt"] for t in series.tests}
    shape, _ = load_shape("spheres")
    from odec.shear.series import run_specs, series_specs

    again = run_specs(series_specs(ShearSettings(seed=5, **TINY), [100.0, 200.0], shape), out, stream=sys.stderr)
    assert "2 of 2 tests already done" in capsys.readouterr().err
    assert [t.summary.tau_peak_kpa for t in again] == [t.summary.tau_peak_kpa for t in series.tests]
    assert {t.run_dir: json.loads((t.run_dir / "run.json").read_text())["attempt"] for t in again} == attempts
    assert all(t.run_dir.parent == out / "runs" for t in again)


def test_a_sample_prepared_to_a_target_void_ratio_reaches_it_or_says_it_did_not(tmp_path):
    # 800 spheres in the default box: lowering the friction from 0.5 to 0 takes the void ratio from about 0.71
    # to 0.58 in steps of at most 0.014, so a target between them is met within 0.02
    shape, _ = load_shape("spheres")
    settings = ShearSettings(sigma_kpa=100.0, grains=800, preparation_friction=0.5, target_void_ratio=0.65,
                             shear_displacement_mm=0.05, history_rows=60)
    test = run_shear_test(settings, shape, tmp_path / "dense")
    assert test.void_ratio_reached and abs(test.consolidated.void_ratio - 0.65) <= 0.02, test.consolidated
    assert test.accepted and test.row()["void_ratio_target"] == 0.65
    steps = RunFolder(tmp_path / "dense").screen().densification
    frictions = [float(step["mu"]) for step in steps]
    assert frictions[0] == 0.5 and frictions == sorted(frictions, reverse=True) and 0.0 < frictions[-1] < 0.5
    # it stopped at the first step at or below the target plus 0.005; the last line says where it ended
    assert float(steps[-3]["e"]) > 0.655 >= float(steps[-2]["e"]) and steps[-1]["e"] == steps[-2]["e"]
    # a target looser than the preparation friction packs is not reached, and the test says so
    loose = ShearSettings(sigma_kpa=100.0, seed=5, preparation_friction=0.5, target_void_ratio=1.5, **TINY)
    test = run_shear_test(loose, shape, tmp_path / "loose")
    assert test.void_ratio_reached is False and not test.accepted
    assert "from its target 1.5 (allowed 0.02)" in test.rejection
    assert len(RunFolder(tmp_path / "loose").screen().densification) == 2  # the first estimate, then the end


def test_a_shear_that_stops_after_its_peak_is_the_full_shear_cut_short(tmp_path):
    shape, _ = load_shape("spheres")
    base = dict(TINY, grains=150, box_length_mm=2.2, box_width_mm=2.2, history_rows=200,
                shear_displacement_mm=0.88)  # 0.4 of the box length
    full = run_shear_test(ShearSettings(sigma_kpa=100.0, seed=1, **base), shape, tmp_path / "full")
    cut = run_shear_test(ShearSettings(sigma_kpa=100.0, seed=1, stop_after_peak=True, **base), shape,
                         tmp_path / "cut")
    stop = RunFolder(tmp_path / "cut").screen().shear_stop
    assert stop["early"] == "1" and cut.summary.peak_reached
    rows = len(cut.history)
    assert rows < 0.8 * len(full.history)  # it stopped well before the end
    assert cut.row()["sheared_mm"] < 0.8 * full.row()["sheared_mm"]
    # chunks continue one run (no set-up between them): the curve so far is the full run's, bit for bit
    assert cut.history.equals(full.history.iloc[:rows].reset_index(drop=True))
    assert cut.summary.tau_peak_kpa == full.summary.tau_peak_kpa


def test_a_settle_until_rest_ends_when_the_grains_are_at_rest_and_the_test_goes_on_from_there(tmp_path):
    shape, _ = load_shape("daytona-beach-3d-1")
    settings = ShearSettings(sigma_kpa=150.0, seed=2, settle_until_rest=True,
                             **{**TINY, "shear_displacement_mm": 0.02})
    result = run_shear_test(settings, shape, tmp_path / "resting")
    folder = RunFolder(result.run_dir)
    settled = folder.screen().settled
    variables = folder.parameters["liggghts_variables"]
    stages = parse_stage_costs((result.run_dir / "log.liggghts").read_text()).set_index("stage")
    assert settled["at_rest"] == "1" and float(settled["ke_ratio"]) < variables["ke_tol"]
    # it ended at a chunk's end, before the fixed settle's steps, and the test went on to its shear
    assert stages.loc["settle", "steps"] % variables["settle_chunk"] == 0
    assert stages.loc["settle", "steps"] < variables["settle_steps"]
    assert result.final.grains == 64 and len(result.history) > 10


def test_a_worker_takes_the_next_test_while_another_process_runs_one(tmp_path):
    # two campaign processes share a folder: a worker that meets a test the other process holds must run the next
    # test meanwhile, not wait (it once idled a core for 20 minutes), and read the held one once it is free
    import threading

    from odec.liggghts.profile import LiggghtsProfile
    from odec.shear.executor import _run_local
    from odec.shear.locks import run_lock
    from odec.shear.series import series_specs
    from odec.shear.states import DONE

    shape, _ = load_shape("spheres")
    held, free = series_specs(ShearSettings(seed=7, **TINY), [100.0, 200.0], shape)
    results = {}
    with run_lock(tmp_path / held.key) as mine:  # as the other process holds it
        assert mine
        worker = threading.Thread(target=lambda: results.update(
            (s.run.key, s) for s in _run_local([held, free], tmp_path, workers=1, profile=LiggghtsProfile(), timeout=600,
                                               board=None, stream=None, name="test")))
        worker.start()
        record = tmp_path / free.key / "run.json"
        for _ in range(600):  # the free test runs to its end while the other one stays held
            if record.exists() and json.loads(record.read_text()).get("status") == "complete":
                break
            worker.join(0.5)
        assert record.exists() and json.loads(record.read_text())["status"] == "complete", (
            "the worker waited for the held test instead of running the free one")
        assert not (tmp_path / held.key / "run.json").exists()
    worker.join(600)
    assert not worker.is_alive()
    assert results[free.key].status == DONE and results[held.key].status == DONE


def test_daytona_clumps_on_two_mpi_ranks(tmp_path):
    # a test split across two ranks (odec shear --ranks 2): the same key, every clump whole and kept, the stress
    # held, the ranks recorded; and the same split gives the same numbers again
    from odec.liggghts.profile import LiggghtsProfile
    from odec.shear.setup import run_key

    shape, _ = load_shape("daytona-beach-3d-1")
    settings = ShearSettings(sigma_kpa=150.0, seed=2, **{**TINY, "shear_displacement_mm": 0.02})
    results = [run_shear_test(settings, shape, tmp_path / name, profile=LiggghtsProfile(ranks=2))
               for name in ("first", "again")]
    first = results[0]
    assert json.loads((first.run_dir / "run.json").read_text())["mpi_ranks"] == 2
    assert run_key(settings, shape) == RunFolder(first.run_dir).record["key"]
    atoms = parse_dump_custom(first.run_dir / "final.dump")[-1].data
    assert atoms["mol"].nunique() == 64 and len(atoms) == 64 * 39
    assert atoms.groupby("mol").size().eq(39).all()
    assert first.final.grains == 64
    assert first.summary.sigma_mean_kpa == pytest.approx(150.0, rel=0.05)
    pd.testing.assert_frame_equal(results[1].history, first.history)


def test_a_sample_prepared_as_for_another_shear_speed_is_that_speeds_sample(tmp_path):
    """consolidation_inertial_number: a test sheared twice as fast but prepared as for the slower shear
    consolidates to the slower test's sample, byte for byte, and only then shears at its own speed; prepared at
    its own speed, its faster servo makes another sample."""
    shape, _ = load_shape("spheres")
    base = dict(TINY, sigma_kpa=100.0, seed=1, inertial_number=2e-3)
    slow = run_shear_test(ShearSettings(**base), shape, tmp_path / "slow")
    fast = run_shear_test(ShearSettings(**{**base, "inertial_number": 4e-3}, consolidation_inertial_number=2e-3),
                          shape, tmp_path / "fast")
    coupled = run_shear_test(ShearSettings(**{**base, "inertial_number": 4e-3}), shape, tmp_path / "coupled")
    dump = "consolidated.dump"
    assert (fast.run_dir / dump).read_bytes() == (slow.run_dir / dump).read_bytes()
    assert (coupled.run_dir / dump).read_bytes() != (slow.run_dir / dump).read_bytes()
    derived = {name: json.loads((r.run_dir / "parameters.json").read_text())["derived"]
               for name, r in (("slow", slow), ("fast", fast))}
    assert derived["fast"]["shear_velocity_m_s"] == pytest.approx(2 * derived["slow"]["shear_velocity_m_s"])
    assert derived["fast"]["history_every"] == derived["slow"]["history_every"]  # the preparation's interval
    assert abs(len(fast.history) - len(slow.history) / 2) <= 1  # so half the rows for half the steps
    assert fast.row()["sheared_mm"] == pytest.approx(slow.row()["sheared_mm"], rel=0.02)
    assert fast.row()["sigma_error_pct"] == pytest.approx(0.0, abs=5.0)


def test_a_shear_at_its_own_time_step_starts_from_the_tests_own_sample(tmp_path):
    """shear_timestep_fraction: the sample is the one the test at timestep_fraction consolidates, byte for byte;
    only the shear runs at the longer step: fewer steps for the same displacement, a history as long in time."""
    shape, _ = load_shape("spheres")
    base = dict(TINY, sigma_kpa=100.0, seed=1)
    plain = run_shear_test(ShearSettings(**base), shape, tmp_path / "plain")
    longer = run_shear_test(ShearSettings(**base, shear_timestep_fraction=0.3), shape, tmp_path / "longer")
    dump = "consolidated.dump"
    assert (longer.run_dir / dump).read_bytes() == (plain.run_dir / dump).read_bytes()
    assert (longer.run_dir / "final.dump").read_bytes() != (plain.run_dir / "final.dump").read_bytes()
    derived = {name: json.loads((r.run_dir / "parameters.json").read_text())["derived"]
               for name, r in (("plain", plain), ("longer", longer))}
    assert derived["longer"]["shear_timestep_s"] == pytest.approx(1.5 * derived["plain"]["timestep_s"])
    assert derived["longer"]["shear_steps"] == pytest.approx(derived["plain"]["shear_steps"] / 1.5, abs=1)
    assert abs(len(longer.history) - len(plain.history)) <= 2  # rows as long in time
    assert longer.row()["sheared_mm"] == pytest.approx(plain.row()["sheared_mm"], rel=0.02)
    assert longer.row()["sigma_error_pct"] == pytest.approx(0.0, abs=5.0)
    assert longer.row()["tau_peak_kpa"] == pytest.approx(plain.row()["tau_peak_kpa"], rel=0.3)
