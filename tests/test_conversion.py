"""Das's shape conversion (``generation_void_ratio`` with clumps, issue 14): spheres grown in place, each replaced by
a randomly oriented clump of its size. The input set, what it refuses, the tangle measure, and a real LIGGGHTS run of
a small 3D sample against its settled twin."""

from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

from odec.errors import InputError, ParseError
from odec.liggghts.markers import parse_screen
from odec.liggghts.profile import LiggghtsProfile
from odec.liggghts.parsers import parse_dump_custom
from odec.shear.analysis import interpenetration
from odec.shear.gradation import Gradation
from odec.shear.protocols import get_protocol
from odec.shear.run import load_shape, run_shear_test
from odec.shear.settings import ShearSettings
from odec.shear.setup import make_input_set, run_key


def _small_3d(**fields):
    """The dissertation protocol's 3D test, made small: 120 clumps in a 2 x 2 mm box, 200 kPa, 0.1 mm."""
    base = get_protocol("dissertation").settings_for(3)
    base.update(grains=120, box_length_mm=2.0, box_width_mm=2.0, shear_displacement_mm=0.1, sigma_kpa=200.0,
                gradation=Gradation.from_d50_cu(0.375, 1.5, classes=3), history_rows=40, seed=3)
    base.update(fields)
    return ShearSettings(**base)


@pytest.fixture(scope="module")
def daytona():
    return load_shape("daytona-beach-3d-1")[0]


def test_a_clump_with_a_generation_void_ratio_grows_spheres_then_converts_them(daytona):
    settled = _small_3d()
    converted = replace(settled, generation_void_ratio=0.45)
    files = make_input_set(converted, daytona).files
    script = files["in.shear"]
    assert script.index("include         grow.in") < script.index("include         convert.in")
    # the grown grains are spheres of the clumps' sizes; the clumps come in convert.in
    assert "particletemplate/sphere" in files["particles.in"] and "multisphere" not in files["particles.in"]
    convert = files["convert.in"]
    insertions = [line for line in convert.splitlines() if " insert/pack " in line]
    assert len(insertions) == 120 and all("orientation random" in line for line in insertions)
    seeds = [line.split(" seed ")[1].split()[0] for line in insertions]
    assert len(set(seeds)) == 120  # each clump its own random orientation
    assert "fix             integrate all multisphere" in convert and "region          conv120 sphere $(x[120])" in convert
    # convert.in's lid stays on as the platen: the template does not make another
    assert "move 0.0 0.0 ${zstart}" in make_input_set(settled, daytona).files["in.shear"]
    assert "move 0.0 0.0 ${zstart}" not in script and "platen is convert.in's lid" in script
    assert run_key(converted, daytona) != run_key(settled, daytona)


def test_the_conversion_is_refused_in_the_quasi_2d_layer():
    daytona_2d, _ = load_shape("daytona-beach-2d-2", dimension=2)
    settings = ShearSettings(dimension=2, grains=120, box_length_mm=4.0, shear_displacement_mm=0.3,
                             gradation=Gradation.from_d50_cu(0.375, 1.5, classes=3), generation_void_ratio=0.3)
    with pytest.raises(InputError, match="clumps of 'daytona-beach-2d-2' in the quasi-2D layer.*random orientation"):
        make_input_set(settings, daytona_2d)


def test_interpenetration_counts_only_overlaps_between_grains():
    # two clumps of two spheres each; their spheres 3 and 1 overlap by half a radius
    atoms = pd.DataFrame({"mol": [1, 1, 2, 2], "radius": 1e-4, "x": [0.0, 1e-4, 3.5e-4, 6e-4], "y": 0.0, "z": 0.0})
    state = interpenetration(atoms.assign(x=[0.0, 1e-4, 2.5e-4, 4e-4]))
    assert state.contacts_per_grain == 1.0 and state.depth_max == pytest.approx(0.5) and state.deep_fraction == 0.0
    with pytest.raises(ParseError, match="no two grains"):
        interpenetration(atoms.assign(x=[0.0, 1e-4, 5e-4, 6e-4]))


@pytest.mark.liggghts
def test_converted_clumps_fill_the_box_at_random_orientations_and_stay_tangled(tmp_path, daytona):
    """The conversion (the real convert.in, run to its end by the real binary) replaces each of 120 grown spheres by
    one 39-sphere clump at its own orientation and unloads the lid to the test's force. Placed into one another,
    the clumps stay tangled: many more, and deeper, sphere overlaps between grains than in a settled twin's
    consolidated sample (docs/validation/conversion/). The test after the conversion is not run here: at the
    protocol's time step a tangled sample can lose grains, and this small one does."""
    settled = run_shear_test(_small_3d(), daytona, tmp_path / "settled")
    run_dir = tmp_path / "converted"
    make_input_set(_small_3d(generation_void_ratio=0.45), daytona).write(run_dir)
    script = (run_dir / "in.shear").read_text()
    end = script.index("include         convert.in\n") + len("include         convert.in\n")
    (run_dir / "in.convert").write_text(
        script[:end] + "dump            state all custom 1 converted.dump ${dump_columns}\nrun             0\n"
        'print           "ODEC_RUN_COMPLETE lost=0"\n')
    LiggghtsProfile().run(run_dir, "in.convert")
    screen = parse_screen((run_dir / "screen.txt").read_text())
    assert screen.inserted == (120,) + (1,) * 120
    assert float(screen.grown["e"]) == pytest.approx(0.45, abs=1e-3)
    unloaded = screen.conversion["unloaded"]
    assert unloaded["unloaded"] == "1" and float(unloaded["flid"]) == pytest.approx(0.8, rel=0.02)  # sigma L W
    atoms = parse_dump_custom(run_dir / "converted.dump")[0].data.sort_values("id")
    assert len(atoms) == 120 * len(daytona.radii) and atoms["mol"].nunique() == 120
    # the direction from each clump's first sphere to its second: spread over the sphere, not one direction
    first_two = atoms.groupby("mol").head(2)[["mol", "x", "y", "z"]].to_numpy()
    directions = first_two[1::2, 1:] - first_two[0::2, 1:]
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    assert np.linalg.norm(directions.mean(axis=0)) < 0.3
    tangled = interpenetration(atoms)
    calm = interpenetration(parse_dump_custom(settled.run_dir / "consolidated.dump")[0].data)
    assert tangled.contacts_per_grain > 1.3 * calm.contacts_per_grain
    assert tangled.deep_fraction > 5.0 * calm.deep_fraction
