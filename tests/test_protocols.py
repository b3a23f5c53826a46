"""Named shear protocols (the dissertation's set-up), one gap per campaign, per-pair contact stiffness, the linear
time step, ``--only``, and which tests may enter an envelope (issue 14)."""

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from odec import cli
from odec.campaigns.plan import plan_campaign, select_runs
from odec.campaigns.spec import campaign_from_dict, load_campaign
from odec.errors import InputError
from odec.shear import analysis
from odec.shear.gradation import Gradation
from odec.shear.protocols import PROTOCOLS, get_protocol, series
from odec.shear.run import ShearTestResult, load_shape
from odec.shear.series import finish_series
from odec.shear.setup import (GrainShape, ShearSettings, contact_stiffness, derive, layer_width_m,
                              linear_critical_timestep, make_input_set, smallest_contact_mass)

REPO = Path(__file__).resolve().parents[1]


def _campaign(**tables):
    data = {"campaign": {"name": "p"}, "material": [{"name": "spheres", "particles": "spheres"}],
            "grid": {"normal_stress_kpa": [100, 200]}, "box": {"grains": 200, "length_mm": 2.8, "width_mm": 2.8}}
    for key, value in tables.items():
        data[key] = value if isinstance(value, list) else {**data.get(key, {}), **value}
    return campaign_from_dict(data, REPO / "workflows" / "p.toml")


def test_dissertation_protocol_states_chapter_7():
    p = get_protocol("dissertation")
    s3, s2 = p.settings_for(3), p.settings_for(2)
    # PFC's linear model: two springs of 1e3 N/m in series
    assert s3["stiffness_n_per_m"] == pytest.approx(500.0)
    assert s2["stiffness_n_per_m"] == pytest.approx(5e6) and s2["stiffness_per_layer_width"]
    assert s3["wall_stiffness_n_per_m"] > s3["stiffness_n_per_m"]
    assert (s3["grains"], s3["box_length_mm"], s3["box_width_mm"]) == (800, 4.0, 4.0)
    assert (s2["grains"], s2["box_length_mm"]) == (416, 12.0)
    assert s3["friction"] == s2["friction"] == 0.5 and s3["density"] == 2500.0
    assert p.assemblies == 3
    assert p.shear_for(3, rounded=True) == 1.6 and p.shear_for(3, rounded=False) == 2.1
    assert p.shear_for(2, rounded=True) == 2.8 and p.shear_for(2, rounded=False) == 3.0
    assert get_protocol("default").shear_for(3, rounded=False) is None
    assert series(1e3, 1e3) == pytest.approx(500.0)
    # the quasi-2D servo reads a moving mean of the platen force (docs/validation/servo/), the 3D one each step's
    assert s2["servo_window_steps"] == 50 and "servo_window_steps" not in s3


@pytest.mark.parametrize("study, grid, materials, committed_window", [
    ("table7_1-window.toml", "servo/table7_1-step.toml", {"daytona", "discs"}, 1),  # table 7.1 as first committed
    ("table7_2-daytona-window.toml", "speed/table7_2-i4e-3.toml", {"daytona"}, None),  # table 7.2 at 4e-3
])
def test_the_servo_studies_differ_from_the_dissertation_grids_in_the_servo_alone(study, grid, materials,
                                                                               committed_window):
    committed = {r.label: r for r in plan_campaign(load_campaign(REPO / "workflows" / grid)) if r.material in materials}
    window = {r.label: r for r in plan_campaign(load_campaign(REPO / "workflows" / "servo" / study))}
    assert set(committed) == set(window)
    for label, run in committed.items():
        assert run.settings.servo_window_steps == committed_window and window[label].settings.servo_window_steps == 50
        assert replace(run.settings, servo_window_steps=50) == window[label].settings, label


def test_table_7_1_is_the_servo_studys_grid_under_the_moving_mean():
    """docs/validation/table7_1/ is the protocol's grid (the servo on the platen force's 50-step mean), the servo
    study's runs key for key; the grid as first committed (each step's force) is workflows/servo/table7_1-step.toml."""
    table71 = plan_campaign(load_campaign(REPO / "workflows" / "table7_1.toml"))
    window = plan_campaign(load_campaign(REPO / "workflows" / "servo" / "table7_1-window.toml"))
    assert {r.key: r.label for r in table71} == {r.key: r.label for r in window}
    assert {r.settings.servo_window_steps for r in table71} == {
        get_protocol("dissertation").shear_settings(2).servo_window_steps}


def test_the_dissertation_protocol_shears_its_3d_samples_half_as_fast_as_it_prepares_them():
    # docs/validation/speed/: the Daytona clumps' angle levels off at 2e-3 (1e-3 gives what 2e-3 gives, 4e-3 and
    # 8e-3 about 2 degrees more); prepared at 8e-3, a Daytona sample never consolidated, so the servo, the
    # consolidation's chunks and the history interval stay at 4e-3
    p = get_protocol("dissertation")
    s3, s2 = p.shear_settings(3), p.shear_settings(2)
    assert (s3.inertial_number, s3.consolidation_inertial_number) == (2e-3, 4e-3) and s3.prepared_at_another_speed
    assert s2.inertial_number == 4e-3 and not s2.prepared_at_another_speed
    # a user's own speed keeps the protocol's preparation; giving both speeds equal prepares at that speed
    assert p.shear_settings(3, inertial_number=8e-3).consolidation_inertial_number == 4e-3
    own = p.shear_settings(3, inertial_number=2e-3, consolidation_inertial_number=2e-3)
    assert not own.prepared_at_another_speed and "consolidation_inertial_number" not in own.as_dict()


def test_table_7_2_is_the_speed_studys_grids_at_2e_3_and_its_first_grid_the_one_at_4e_3():
    """docs/validation/table7_2/ holds the speed study's 2e-3 runs, key for key; the studies that compare with
    table 7.2 at 4e-3 compare with workflows/speed/table7_2-i4e-3.toml, which differs in the shear speed alone."""
    table72 = {r.key: r for r in plan_campaign(load_campaign(REPO / "workflows" / "table7_2.toml"))}
    fast = [r for name in ("daytona-3d-i2e-3", "spheres-3d-i2e-3")
            for r in plan_campaign(load_campaign(REPO / "workflows" / "speed" / f"{name}.toml"))]
    assert {r.key: r.label for r in fast} == {key: r.label for key, r in table72.items()}
    first = {r.label: r for r in plan_campaign(load_campaign(REPO / "workflows" / "speed" / "table7_2-i4e-3.toml"))}
    assert set(first) == {r.label for r in table72.values()}
    for run in table72.values():
        assert replace(run.settings, inertial_number=4e-3) == replace(first[run.label].settings,
                                                                      consolidation_inertial_number=4e-3)
        assert run.key != first[run.label].key


def test_unknown_protocol_is_refused_with_the_known_ones():
    with pytest.raises(InputError, match="dissertation"):
        get_protocol("das2009")
    with pytest.raises(InputError, match=r"\[campaign\]\.protocol"):
        _campaign(campaign={"name": "p", "protocol": "das2009"})


def test_shipped_dissertation_workflows_use_the_protocol():
    t72 = plan_campaign(load_campaign(REPO / "workflows" / "table7_2.toml"))
    t71 = plan_campaign(load_campaign(REPO / "workflows" / "table7_1.toml"))
    for runs, dimension in ((t72, 3), (t71, 2)):
        assert {r.settings.protocol for r in runs} == {"dissertation"}
        assert {r.settings.contact_model for r in runs} == {"hooke/stiffness"}
        assert {r.assembly for r in runs} == {1, 2, 3}
        assert len({r.settings.gap_mm for r in runs}) == 1  # one box for every material
    shear = {(r.material, r.dimension): r.settings.shear_mm for r in t72 + t71}
    assert shear == {("daytona", 3): 2.1, ("spheres", 3): 1.6, ("daytona", 2): 3.0, ("discs", 2): 2.8}
    assert {r.settings.grains for r in t72} == {800} and {r.settings.grains for r in t71} == {416}
    # generated as Das generated them: spheres and discs grown in place at his void ratios, clumps settled
    grown = {(r.material, r.dimension): r.settings.generation_void_ratio for r in t72 + t71}
    assert grown == {("daytona", 3): None, ("spheres", 3): 0.45, ("daytona", 2): None, ("discs", 2): 0.3}


def test_the_dissertation_protocol_grows_rounded_grains_unless_told_otherwise():
    das = {"name": "p", "protocol": "dissertation"}
    clump = {"name": "clumps", "clump_3d": "daytona-beach-3d-1"}
    runs = plan_campaign(_campaign(campaign=das, material=[{"name": "spheres", "particles": "spheres"}, clump]))
    assert {(r.material, r.settings.generation_void_ratio) for r in runs} == {("spheres", 0.45), ("clumps", None)}
    # "settle" keeps a settled sample, with the run key the protocol gave before it grew spheres
    settled = plan_campaign(_campaign(campaign=das, loading={"generation_void_ratio": "settle"}))
    assert {r.settings.generation_void_ratio for r in settled} == {None}
    assert "generation_void_ratio" not in settled[0].settings.as_dict()
    # a target void ratio is the other way of preparing a sample: it replaces the protocol's generation
    dense = plan_campaign(_campaign(campaign=das, loading={"target_void_ratio": 0.6}))
    assert {(r.settings.target_void_ratio, r.settings.generation_void_ratio) for r in dense} == {(0.6, None)}
    assert plan_campaign(_campaign())[0].settings.generation_void_ratio is None  # the default protocol settles
    with pytest.raises(InputError, match=r"generation_void_ratio: must be a void ratio or 'settle', got 'grow'"):
        _campaign(campaign=das, loading={"generation_void_ratio": "grow"})
    # odec shear takes the same settings from the protocol for the same grains
    shape, _ = load_shape("sphere")
    for extra, expected in (([], 0.45), (["--generation-void-ratio", "settle"], None),
                            (["--generation-void-ratio", "0.5"], 0.5), (["--target-void-ratio", "0.6"], None)):
        args = cli.build_parser().parse_args(["shear", "--particles", "sphere", "--protocol", "dissertation",
                                              "-o", "unused", *extra])
        assert cli._settings(args, rounded=shape.is_sphere).generation_void_ratio == expected, extra
    clump, _ = load_shape("daytona-beach-3d-1")
    args = cli.build_parser().parse_args(["shear", "--particles", "daytona-beach-3d-1", "--protocol",
                                          "dissertation", "-o", "unused"])
    assert cli._settings(args, rounded=clump.is_sphere).generation_void_ratio is None


def test_campaign_keys_override_the_protocol():
    c = _campaign(campaign={"name": "p", "protocol": "dissertation"}, contact={"wall_stiffness_n_per_m": 2e4},
                  numerics={"inertial_number": 1e-3})
    s = plan_campaign(c)[0].settings
    assert s.wall_stiffness_n_per_m == 2e4 and s.inertial_number == 1e-3
    assert s.stiffness_n_per_m == pytest.approx(500.0)  # the protocol's, not given in the file
    assert s.grains == 200  # [box] given


def test_one_gap_for_every_material_of_a_campaign():
    data = {"material": [{"name": "spheres", "particles": "spheres"},
                         {"name": "daytona", "clump_3d": "daytona-beach-3d-1"}]}
    runs = plan_campaign(_campaign(**data))
    gaps = {r.material: r.settings.gap_mm for r in runs}
    assert gaps["spheres"] == gaps["daytona"]
    daytona, _ = load_shape("daytona-beach-3d-1")
    assert gaps["daytona"] < 2 * daytona.smallest_radius * min(runs[0].settings.gradation.sizes_mm)
    given = _campaign(box={"gap_mm": 0.05})
    assert {r.settings.gap_mm for r in plan_campaign(given)} == {0.05}


def test_a_gap_wider_than_the_smallest_subsphere_is_refused():
    daytona, _ = load_shape("daytona-beach-3d-1")
    settings = ShearSettings(grains=200, box_length_mm=2.8, box_width_mm=2.8, gap_mm=0.2)
    with pytest.raises(InputError, match="gap_mm 0.2 mm is wider than the smallest sub-sphere") as refused:
        make_input_set(settings, daytona)
    assert "--gap-mm" in str(refused.value) and "[box] gap_mm" in str(refused.value)
    narrow = make_input_set(replace(settings, gap_mm=0.02), daytona)
    assert narrow.parameters["settings"]["gap_mm"] == 0.02


def test_contact_stiffness_is_set_per_pair_of_atom_types():
    s = ShearSettings(grains=200, box_length_mm=2.8, box_width_mm=2.8, contact_model="hooke/stiffness",
                      stiffness_n_per_m=500.0, wall_stiffness_n_per_m=20000.0, platen_stiffness_n_per_m=5000.0)
    text = make_input_set(s, GrainShape.sphere()).files["contact.in"]
    kn = [float(v) for v in next(line for line in text.splitlines() if " kn peratomtypepair" in line).split()[-9:]]
    # atom types 1 grains, 2 box walls, 3 platen: grain-grain 500, grain-wall 2e4, grain-platen 5e3
    assert (kn[0], kn[1], kn[2], kn[3], kn[6]) == (500.0, 20000.0, 5000.0, 20000.0, 5000.0)


def test_quasi_2d_stiffness_per_layer_width():
    s = ShearSettings(grains=200, box_length_mm=8.0, dimension=2, contact_model="hooke/stiffness",
                      stiffness_n_per_m=5e6, wall_stiffness_n_per_m=5e7, stiffness_per_layer_width=True)
    disc = GrainShape.disc()
    width = layer_width_m(s, disc)
    assert width == pytest.approx(1.1 * max(s.gradation.sizes_mm) * 1e-3)
    assert contact_stiffness(s, disc) == pytest.approx((5e6 * width, 5e7 * width, 5e7 * width))
    with pytest.raises(InputError, match="quasi-2D"):
        ShearSettings(contact_model="hooke/stiffness", stiffness_per_layer_width=True)


def test_smallest_contact_mass_of_a_sphere_and_a_clump():
    sphere = GrainShape.sphere()
    # a tangential force at the surface of a solid sphere: 1/m + r^2/I = 3.5/m
    assert smallest_contact_mass(sphere) == pytest.approx(sphere.volume / 3.5, rel=1e-3)
    daytona, _ = load_shape("daytona-beach-3d-1")
    assert 0 < smallest_contact_mass(daytona) < smallest_contact_mass(sphere)


def test_linear_time_step_follows_mass_and_stiffness():
    s = ShearSettings(grains=200, box_length_mm=2.8, box_width_mm=2.8, contact_model="hooke/stiffness",
                      stiffness_n_per_m=500.0)
    sphere = GrainShape.sphere()
    size = min(s.gradation.sizes_mm) * 1e-3
    m_eff = s.density * math.pi / 6 * size ** 3 / 3.5
    # walls as stiff as grains: a grain pair (half the effective mass) sets the limit 2 sqrt(m_eff / 2 k)
    assert linear_critical_timestep(s, sphere) == pytest.approx(2 * math.sqrt(0.5 * m_eff / 500.0), rel=1e-3)
    # walls 4 times stiffer: the wall contact (an immovable partner) sets it, 2 sqrt(m_eff / k_wall)
    stiff = replace(s, wall_stiffness_n_per_m=2000.0)
    assert linear_critical_timestep(stiff, sphere) == pytest.approx(2 * math.sqrt(m_eff / 2000.0), rel=1e-3)
    assert derive(s, sphere).timestep_s == pytest.approx(s.timestep_fraction * linear_critical_timestep(s, sphere))


def test_only_selects_runs_by_label_or_key():
    runs = plan_campaign(_campaign())
    assert [r.label for r in select_runs(runs, [runs[1].label])] == [runs[1].label]
    assert select_runs(runs, [runs[0].key]) == [runs[0]]
    assert select_runs(runs, None) == runs
    with pytest.raises(InputError, match="no run called 'nope'.*spheres-3d-100kPa-a1"):
        select_runs(runs, ["nope"])
    # a pattern picks every label it matches, in plan order; one that matches nothing is refused like a name
    assert select_runs(runs, ["spheres-3d-*kPa-a1"]) == [r for r in runs if r.label.endswith("-a1")]
    assert select_runs(runs, ["*-a1", runs[0].label]) == [r for r in runs if r.label.endswith("-a1")]
    with pytest.raises(InputError, match=r"no run called 'spheres-3d-\*-a9'"):
        select_runs(runs, ["spheres-3d-*-a9"])


def _curve(tau):
    d = np.linspace(0.0, 1.0, len(tau))
    return d, np.asarray(tau, dtype=float)


def test_a_curve_still_rising_has_not_reached_its_peak():
    d, tau = _curve(100 * np.sqrt(np.linspace(0.01, 1.0, 400)))
    assert analysis.peak_state(d, tau) == (False, "none")


def test_a_peak_followed_by_a_drop_is_reached():
    x = np.linspace(0, 1, 400)
    d, tau = _curve(np.where(x < 0.3, 100 * x / 0.3, 100 - 30 * (x - 0.3)))
    assert analysis.peak_state(d, tau) == (True, "drop")


def test_a_settled_plateau_is_reached_even_with_its_maximum_late():
    rng = np.random.default_rng(0)
    x = np.linspace(0, 1, 400)
    d, tau = _curve(100 * np.minimum(x / 0.2, 1.0) + rng.normal(0, 0.3, x.size))
    reached, kind = analysis.peak_state(d, tau)
    assert reached


def test_a_maximum_at_the_end_after_a_dip_is_not_a_peak():
    x = np.linspace(0, 1, 400)
    d, tau = _curve(np.where(x < 0.3, 90 * x / 0.3, np.where(x < 0.6, 90 - 20 * (x - 0.3), 84 + 80 * (x - 0.6))))
    assert analysis.peak_state(d, tau) == (False, "none")


def test_a_fluctuating_curve_is_not_said_to_be_still_rising_when_its_maximum_came_early():
    """A maximum at 0.6 of the shear, held, then a fall of 2.8 % over the last quarter: no drop of 3 %, no settled
    plateau, so not reached; the words say why, and a maximum at the end is still rising."""
    x = np.linspace(0, 1, 400)
    tau = np.where(x < 0.6, 100 * x / 0.6, np.where(x < 0.75, 100.0, 100 - 2.8 * (x - 0.75) / 0.25))
    d, tau = _curve(tau)
    assert analysis.peak_state(d, tau) == (False, "none")
    at = d[np.argmax(tau)]
    assert at < 0.9
    reason = analysis.peak_not_reached_reason(at, 1.0)
    assert "neither a lasting drop nor a settled plateau" in reason and "rising" not in reason
    assert analysis.peak_not_reached_reason(0.95, 1.0) == "the shear stress was still rising at 1.00 mm"


def _summary(sigma_mean, peak=100.0, reached=True):
    return analysis.StrengthSummary(peak, 0.2, 0.8 * peak, sigma_mean, 0.01, 3.0, reached,
                                    "drop" if reached else "none", -0.005)


def test_acceptance_of_a_test():
    assert analysis.acceptance(_summary(201.0), sigma_target_kpa=200.0, steady=True) == ""
    assert "consolidation missed" in analysis.acceptance(_summary(200.0), sigma_target_kpa=200.0, steady=False)
    reason = analysis.acceptance(_summary(205.0), sigma_target_kpa=200.0, steady=True)
    assert "+2.5 % off its target 200 kPa" in reason
    assert analysis.acceptance(_summary(float("nan")), sigma_target_kpa=200.0, steady=True)


def _result(tmp_path, sigma, tau, *, sigma_mean=None, steady=True, reached=True):
    history = pd.DataFrame({"shear_displacement_mm": np.linspace(0, 0.6, 50), "shear_stress_kpa": tau,
                            "normal_stress_kpa": sigma, "dz_mm": np.linspace(0, 0.01, 50)})
    packing = analysis.PackingState(0.6, 5.0, 100, 250)
    run_dir = tmp_path / f"run{sigma:g}"
    run_dir.mkdir()
    return ShearTestResult(sigma, _summary(sigma if sigma_mean is None else sigma_mean, tau, reached), packing,
                           packing, history, run_dir, steady=steady)


def test_rejected_tests_never_enter_the_envelope(tmp_path):
    tests = [_result(tmp_path, 100.0, 50.0), _result(tmp_path, 200.0, 100.0),
             _result(tmp_path, 150.0, 150.0, sigma_mean=204.7)]  # the servo held 204.7 kPa for 150
    series_ = finish_series(tests, tmp_path)
    assert series_.envelope.points == 2
    assert series_.envelope.phi_peak_deg == pytest.approx(math.degrees(math.atan(0.5)))
    table = pd.read_csv(tmp_path / "results.csv")
    assert table["accepted"].tolist() == [True, False, True]
    assert "off its target" in table.loc[1, "rejected_because"]


def test_no_envelope_when_every_test_is_rejected(tmp_path):
    tests = [_result(tmp_path, 100.0, 50.0, steady=False), _result(tmp_path, 200.0, 100.0, steady=False)]
    with pytest.raises(InputError, match="no test may enter a friction envelope"):
        finish_series(tests, tmp_path)
    assert (tmp_path / "results.csv").exists()


def test_every_protocol_makes_valid_settings():
    for protocol in PROTOCOLS.values():
        for dimension in (2, 3):
            fields = protocol.settings_for(dimension)
            fields.setdefault("box_length_mm", 12.0 if dimension == 2 else 4.0)
            s = ShearSettings(dimension=dimension, protocol=protocol.name, **fields)
            assert derive(s, GrainShape.disc() if dimension == 2 else GrainShape.sphere()).timestep_s > 0


def test_the_protocols_shear_distance_scales_with_the_box_in_the_cli_as_in_campaigns():
    protocol = get_protocol("dissertation")
    assert protocol.shear_for_box(3, False, 4.0) == 2.1 and protocol.shear_for_box(3, False, 2.0) == 1.05
    assert protocol.shear_for_box(2, True, 6.0) == 1.4 and get_protocol("default").shear_for_box(3, True, 2.0) is None
    args = cli.build_parser().parse_args(["shear", "--particles", "daytona-beach-3d-1", "--protocol", "dissertation",
                                          "--box-mm", "2", "2", "--grains", "100", "-o", "unused"])
    shape, _ = load_shape("daytona-beach-3d-1")
    settings = cli._protocol_shear(args, cli._settings(args), shape)
    assert settings.shear_mm == 1.05  # half the dissertation's box, half its 2.1 mm


def test_the_default_protocol_is_the_calibrated_one_sized_in_grains():
    # docs/validation/calibration/: grain friction 0.25, inertial number 2e-3; docs/validation/rev/: 1600 grains
    default = get_protocol("default")
    s3 = default.shear_settings(3)
    assert (s3.friction, s3.inertial_number, s3.grains, s3.gap_mm) == (0.25, 2e-3, 1600, 0.04)
    assert s3.box_length_mm == s3.box_width_mm == 4.0 * 2.0 ** (1.0 / 3.0)  # the 800-grain 4 x 4 mm box, doubled
    s2 = default.shear_settings(2)
    assert (s2.friction, s2.grains, s2.box_length_mm) == (0.25, 1664, 24.0)
    # another sand keeps the sample in grain units: box and gap scale with its D50; the dissertation's box does not
    fine = default.shear_settings(3, gradation=Gradation.from_d50_cu(0.1875, 1.5))
    assert fine.box_length_mm == pytest.approx(s3.box_length_mm / 2) and fine.gap_mm == pytest.approx(0.02)
    assert fine.grains == 1600
    assert get_protocol("dissertation").settings_for(3, d50_mm=0.1875)["box_length_mm"] == 4.0
    base = {"campaign": {"name": "fine"}, "material": [{"name": "spheres", "particles": "spheres"}],
            "grid": {"normal_stress_kpa": [100, 200], "assemblies": 1}, "gradation": {"d50_mm": 0.1875, "cu": 1.5}}
    (run, _) = plan_campaign(campaign_from_dict(base, REPO / "workflows" / "fine.toml"))
    assert run.settings.box_length_mm == pytest.approx(fine.box_length_mm)
    assert run.settings.gap_mm == pytest.approx(0.02)
    args = cli.build_parser().parse_args(["shear", "--particles", "spheres", "--d50-mm", "0.1875", "-o", "unused"])
    settings = cli._settings(args)
    assert settings.box_length_mm == pytest.approx(fine.box_length_mm) and settings.gap_mm == pytest.approx(0.02)
    # the command-line default is the protocol's, and odec demo keeps its own small sample
    demo = cli._settings(cli.build_parser().parse_args(["demo"]))
    assert (demo.grains, demo.box_length_mm) == (cli.DEMO_GRAINS, cli.DEMO_BOX_MM)


def test_a_campaign_takes_a_library_samples_own_gradation_when_asked():
    def daytona(**tables):
        data = {"campaign": {"name": "p"}, "material": [{"name": "daytona", "sample": "Daytona Beach"}],
                "grid": {"normal_stress_kpa": [100], "dimensions": [3], "assemblies": 1}, **tables}
        return campaign_from_dict(data, REPO / "workflows" / "p.toml")

    plain = plan_campaign(daytona())[0]
    assert plain.settings.gradation.d50_mm == pytest.approx(0.375, rel=0.02)
    assert '[gradation] sample = "Daytona Beach" gives it' in plain.note
    own = plan_campaign(daytona(gradation={"sample": "Daytona Beach", "classes": 3}))[0]
    gradation = own.settings.gradation
    assert gradation == Gradation.from_d50_cu(0.13, 1.875, classes=3)  # table 3.1's D50 and Cu
    assert "uses Daytona Beach's own gradation" in own.note
    # the default protocol sizes its box for that D50: the same box in grains
    assert own.settings.box_length_mm / plain.settings.box_length_mm == pytest.approx(0.13 / 0.375, rel=0.02)
    assert own.settings.grains == plain.settings.grains
    with pytest.raises(InputError, match=r"\[gradation\]\.sample: sample takes .* do not give d50_mm"):
        daytona(gradation={"sample": "Daytona Beach", "d50_mm": 0.2})
    with pytest.raises(InputError, match=r"\[gradation\]\.sample: no sample 'Atlantis'"):
        daytona(gradation={"sample": "Atlantis"})
