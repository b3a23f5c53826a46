"""Generation of a sample by growth in place (``generation_void_ratio``, issues 14 and 17): the input set, what it
refuses, and real LIGGGHTS runs of small quasi-2D and 3D samples grown to a void ratio looser than settling gives."""

import json
from dataclasses import replace

import numpy as np
import pytest

from odec.errors import InputError
from odec.liggghts.markers import parse_screen
from odec.liggghts.parsers import parse_dump_custom
from odec.shear.gradation import Gradation
from odec.shear.run import load_shape, run_shear_test
from odec.shear.settings import ShearSettings
from odec.shear.setup import GROWTH_START_SCALE, GrainShape, make_input_set, run_key

SMALL_2D = dict(dimension=2, grains=120, box_length_mm=4.0, shear_displacement_mm=0.3, sigma_kpa=100.0,
                gradation=Gradation.from_d50_cu(0.375, 1.5, classes=3), history_rows=60, friction=0.5,
                preparation_friction=0.5)


def test_growth_replaces_the_settling_and_inserts_the_grains_small():
    settled = ShearSettings(**SMALL_2D)
    grown = replace(settled, generation_void_ratio=0.3)
    before, after = make_input_set(settled, GrainShape.disc()), make_input_set(grown, GrainShape.disc())
    assert "grow.in" in after.files and "grow.in" not in before.files
    assert "include         grow.in" in after.files["in.shear"]
    assert "ODEC_STAGE settle" in before.files["in.shear"] and "ODEC_STAGE settle" not in after.files["in.shear"]
    # everything after the settling is the same script
    tail = before.files["in.shear"].split("run             ${settle_steps}\n")[1]
    assert after.files["in.shear"].endswith(tail)
    radius = lambda files: float(files["particles.in"].splitlines()[1].split("radius constant ")[1])  # noqa: E731
    assert radius(after.files) == pytest.approx(GROWTH_START_SCALE[2] * radius(before.files))
    v = after.parameters["liggghts_variables"]
    assert v["e_gen"] == 0.3 and v["gen_power"] == 2 and v["grow_end"] * v["grow_scale"] == pytest.approx(1.0)
    assert v["fill_zhi"] < before.parameters["liggghts_variables"]["fill_zhi"]  # inserted below the lid
    assert run_key(grown, GrainShape.disc()) != run_key(settled, GrainShape.disc())
    assert "generation_void_ratio" not in settled.as_dict()  # settled runs keep their keys


def test_growth_refuses_2d_clumps_a_target_void_ratio_and_a_sample_too_loose_for_the_box():
    daytona, _ = load_shape("daytona-beach-2d-2", dimension=2)  # 3D clumps are converted (test_conversion.py)
    with pytest.raises(InputError, match="clumps of 'daytona-beach-2d-2' in the quasi-2D layer"):
        make_input_set(ShearSettings(**SMALL_2D, generation_void_ratio=0.3), daytona)
    with pytest.raises(InputError, match="target_void_ratio .* or generation_void_ratio .* not both"):
        ShearSettings(**SMALL_2D, generation_void_ratio=0.3, target_void_ratio=0.25)
    with pytest.raises(InputError, match="generation_void_ratio 4.5 needs the 120 grains .* more than the box holds"
                                         ".*--generation-void-ratio settle"):
        make_input_set(ShearSettings(**SMALL_2D, generation_void_ratio=4.5), GrainShape.disc())


@pytest.mark.liggghts
def test_discs_grow_to_their_full_size_at_the_void_ratio_asked_for(tmp_path):
    """Das generated his discs at e = 0.30 at friction 0.5. Grown so, they fill the closed layer at exactly that void
    ratio with the very sizes a settled twin has; the layer then carries almost nothing (discs roll), and the servo
    compacts it, as in docs/validation/generation/."""
    settings = ShearSettings(**SMALL_2D, seed=2)
    settled = run_shear_test(settings, GrainShape.disc(), tmp_path / "settled")
    grown = run_shear_test(replace(settings, generation_void_ratio=0.3), GrainShape.disc(), tmp_path / "grown")
    assert settled.void_ratio_generated is None
    assert grown.void_ratio_generated == pytest.approx(0.3, abs=1e-3)
    assert grown.row()["void_ratio_generated"] == grown.void_ratio_generated
    radii = {name: np.sort(parse_dump_custom(tmp_path / name / "consolidated.dump")[0].data["radius"].to_numpy())
             for name in ("settled", "grown")}
    assert np.allclose(radii["grown"], radii["settled"], rtol=1e-5)  # full size, the same grains
    assert grown.steady and grown.accepted, grown.rejection
    assert grown.consolidated.void_ratio < 0.3  # the load only compacts it
    lid = parse_screen((tmp_path / "grown" / "screen.txt").read_text()).grown
    target_force = settings.sigma_kpa * 1e3 * settings.box_length_mm * 1e-3 * grown_width(grown)
    assert float(lid["flid"]) < 0.1 * target_force  # at 0.30 the discs do not jam


def grown_width(result):
    return json.loads((result.run_dir / "parameters.json").read_text())["layer_width_m"]
