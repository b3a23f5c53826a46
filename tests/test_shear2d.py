"""The quasi-2D direct shear test (issue 7): input set, shapes, and tiny real runs of the monolayer."""

import json
import math
from dataclasses import replace

import numpy as np
import pytest

from odec.clumps.builtin import builtin_clump
from odec.errors import InputError
from odec.liggghts.parsers import parse_dump_custom
from odec.shear.analysis import out_of_plane_displacement
from odec.shear.gradation import Gradation
from odec.shear.protocols import get_protocol
from odec.shear.run import load_shape, run_shear_test
from odec.shear.setup import LAYER_WIDTH_FACTOR, GrainShape, ShearSettings, make_input_set

SMALL_2D = dict(dimension=2, grains=40, box_length_mm=2.5, shear_displacement_mm=0.12, sigma_kpa=100.0,
                gradation=Gradation.from_d50_cu(0.375, 1.2, classes=3), history_rows=60)


def test_disc_clump_is_normalised_to_unit_area_equivalent_diameter():
    clump = builtin_clump("michigan-dune-2d-2")
    shape = GrainShape.from_discs("m2", clump.centres[:, :2], clump.radii)
    assert shape.dimension == 2 and not shape.is_sphere
    assert shape.area_unit == pytest.approx(math.pi / 4, rel=0.01)
    assert np.all(shape.centres[:, 1] == 0)  # in the x-z plane
    # one disc alone: its sphere has unit diameter
    single = GrainShape.from_discs("one", [[0.3, -0.2]], [2.0])
    assert single.radii[0] == pytest.approx(0.5, rel=0.01)
    assert single.volume == pytest.approx(math.pi / 6, rel=0.02)


def test_2d_input_set_confines_the_layer():
    shape = GrainShape.disc()
    settings = ShearSettings(**SMALL_2D)
    files = make_input_set(settings, shape).files
    params = make_input_set(settings, shape).parameters
    d_max = max(settings.gradation.sizes_mm) * 1e-3
    assert params["layer_width_m"] == pytest.approx(LAYER_WIDTH_FACTOR * d_max)
    assert "planes.stl" in files and "fix             planes all mesh/surface file planes.stl type 3" in files[
        "walls.in"]
    # a disc is a plain sphere whose out-of-plane force is zeroed after every wall fix
    assert "particletemplate/sphere" in files["particles.in"] and "nve/sphere" in files["particles.in"]
    assert params["liggghts_variables"]["planar"] == 1
    assert files["in.shear"].count('"${planar} == 1"') == 2
    assert "orientation template" in files["walls.in"] and "all_in no" in files["walls.in"]
    clump = make_input_set(settings, load_shape("daytona-beach-2d-2", dimension=2)[0])
    assert "fflag on off on tflag off on off" in clump.files["particles.in"]
    assert clump.parameters["liggghts_variables"]["planar"] == 0
    v = params["liggghts_variables"]
    assert v["fill_yhi"] - v["fill_ylo"] == pytest.approx(1e-5)
    # centres a bounding radius from the bottom and the end walls: no grain may be inserted through them
    reach = 2 * shape.bounding_radius * d_max
    assert v["fill_zlo"] == pytest.approx(v["zbot"] + reach / 2)
    assert v["fill_xlo"] == pytest.approx(-v["L"] / 2 + reach / 2)
    three_d = make_input_set(ShearSettings(grains=64, box_length_mm=1.9, box_width_mm=1.9, gradation=Gradation.from_d50_cu(0.375, 1.2, classes=3)), GrainShape.sphere())
    assert "planes.stl" not in three_d.files and "all_in yes orientation random" in three_d.files["walls.in"]
    with pytest.raises(InputError, match="2D grain shape"):
        make_input_set(ShearSettings(grains=64, box_length_mm=1.9, box_width_mm=1.9, gradation=Gradation.from_d50_cu(0.375, 1.2, classes=3)), shape)


def test_2d_shapes_load_and_bad_ones_are_refused(tmp_path):
    assert load_shape("discs", dimension=2)[0].dimension == 2
    assert load_shape("daytona-beach-2d-2", dimension=2)[0].name == "daytona-beach-2d-2"
    with pytest.raises(InputError, match="3D clump"):
        load_shape("daytona-beach-3d-1", dimension=2)
    off_plane = tmp_path / "bad.multisphere"
    off_plane.write_text("0 0 0 0.5\n0.3 0 0.2 0.4\n")
    with pytest.raises(InputError, match="plane z = 0"):
        load_shape(str(off_plane), dimension=2)
    with pytest.raises(InputError, match="dimension"):
        ShearSettings(dimension=4)


@pytest.mark.liggghts
@pytest.mark.parametrize("particles", ["discs", "daytona-beach-2d-2"])
def test_monolayer_stays_in_its_plane(tmp_path, particles):
    shape, _ = load_shape(particles, dimension=2)
    result = run_shear_test(ShearSettings(seed=3, **SMALL_2D), shape, tmp_path / particles)
    run = tmp_path / particles
    consolidated = parse_dump_custom(run / "consolidated.dump")[-1].data
    final = parse_dump_custom(run / "final.dump")[-1].data
    assert len(final) == len(consolidated)  # nothing lost
    d50 = 0.375e-3
    assert out_of_plane_displacement(consolidated, final) < 1e-3 * d50
    assert np.abs(final["y"]).max() <= 5e-6 + 1e-12  # still inside the insertion slab about y = 0
    assert result.final.grains == 40
    assert result.summary.sigma_mean_kpa == pytest.approx(100.0, rel=0.1)
    assert 0 < result.summary.tau_peak_kpa < 200  # a friction angle below 63 degrees
    assert 0.05 < result.consolidated.void_ratio < 0.6  # a 2D void ratio: areas in the plane
    params = json.loads((run / "parameters.json").read_text())
    assert params["settings"]["dimension"] == 2


@pytest.mark.liggghts
def test_compare_puts_2d_beside_3d(tmp_path, capsys):
    from odec.cli import main
    from odec.shear.series import run_shear_series

    discs, _ = load_shape("discs", dimension=2)
    settings = ShearSettings(seed=4, **SMALL_2D)
    run_shear_series(settings, [100.0, 200.0], discs, tmp_path / "discs")
    spheres, _ = load_shape("spheres")
    tiny_3d = ShearSettings(seed=4, grains=64, box_length_mm=1.9, box_width_mm=1.9, shear_displacement_mm=0.06,
                            gradation=Gradation.from_d50_cu(0.375, 1.2, classes=3), history_rows=60)
    run_shear_series(tiny_3d, [100.0, 200.0], spheres, tmp_path / "spheres")
    capsys.readouterr()
    assert main(["compare", str(tmp_path / "discs"), str(tmp_path / "spheres")]) == 0
    text = capsys.readouterr().out
    line = next(row for row in text.splitlines() if row.startswith("Rounded particles"))
    assert "17.2" in line and "25.0 - 26.6" in line  # the dissertation's table 7.3 beside odec's angles
    angles = [float(word.rstrip("°")) for word in line.split()[2:4]]
    assert all(0 < a < 60 for a in angles)
    assert main(["compare", str(tmp_path)]) == 1  # not a shear folder


@pytest.mark.liggghts
def test_a_very_short_shear_judges_its_consolidation_on_the_mean_platen_force(tmp_path):
    """A shear of 0.01 mm records every step (history interval 1): the consolidation criterion still averages the
    platen force over a whole consolidation chunk (before, it saw one step's force, 127-148 % off on soft linear
    contacts, and every such test reported a failed consolidation)."""
    fields = {**get_protocol("dissertation").settings_for(2), "grains": 120, "box_length_mm": 5.0}
    settings = ShearSettings(dimension=2, protocol="dissertation", sigma_kpa=100.0, seed=2,
                             shear_displacement_mm=0.01, **fields)
    shape, _ = load_shape("discs", dimension=2)
    params = make_input_set(settings, shape).parameters
    assert params["derived"]["history_every"] == 1
    result = run_shear_test(settings, shape, tmp_path / "short")
    assert result.steady
    assert result.summary.sigma_mean_kpa == pytest.approx(100.0, rel=0.05)


def _platen_force_excursion(run_dir):
    """How far each step's platen force strays from its target at the shear stage's thermo rows: the mean of
    |F / F_target - 1| (the first and last rows, read when a run starts, left out)."""
    from odec.liggghts.parsers import parse_log_thermo

    shear = max((block for block in parse_log_thermo(run_dir / "log.liggghts") if "disp" in block.columns), key=len)
    ratio = (shear["fplaten"] / shear["ftarget"]).to_numpy()[1:-1]
    return float(np.abs(ratio - 1.0).mean())


@pytest.mark.liggghts
def test_a_servo_on_the_moving_mean_of_the_platen_force_stops_its_chatter(tmp_path):
    """On the dissertation's soft linear contacts the servo on each step's platen force chatters: sampled during
    the shear, the force is far from its target (measured: pulling, at -0.6 to -0.1 of it, the viscous part of
    the contacts as the platen jerks up). Read over a 50-step moving mean, the same servo holds each step's force
    at its target (docs/validation/servo/)."""
    fields = {**get_protocol("dissertation").settings_for(2), "grains": 300, "box_length_mm": 9.0}
    settings = ShearSettings(dimension=2, protocol="dissertation", sigma_kpa=50.0, seed=2,
                             shear_displacement_mm=0.3, **{**fields, "servo_window_steps": 1})
    shape, _ = load_shape("discs", dimension=2)
    each_step = run_shear_test(settings, shape, tmp_path / "each-step")
    windowed = run_shear_test(replace(settings, servo_window_steps=50), shape, tmp_path / "window")
    assert "servo_force" in (windowed.run_dir / "in.shear").read_text()
    assert "servo_force" not in (each_step.run_dir / "in.shear").read_text()
    assert windowed.steady and windowed.summary.sigma_mean_kpa == pytest.approx(50.0, rel=0.01)
    assert _platen_force_excursion(each_step.run_dir) > 0.5  # chatter
    assert _platen_force_excursion(windowed.run_dir) < 0.05
