import math

import numpy as np
import pytest

from odec.clumps import builtin_clump
from odec.errors import InputError
from odec.shear.gradation import Gradation
from odec.shear.setup import GrainShape, ShearSettings, derive, make_input_set, rayleigh_time


@pytest.fixture(scope="module")
def daytona():
    c = builtin_clump("daytona-beach-3d-1")
    return GrainShape.from_spheres("daytona", c.centres, c.radii)


def test_clump_shape_is_normalised(daytona):
    from odec.clumps import union_mass_properties

    props = union_mass_properties(daytona.centres, daytona.radii)
    assert props.equivalent_diameter == pytest.approx(1.0, rel=1e-3)
    np.testing.assert_allclose(props.centre, 0, atol=2e-3)


def test_timestep_is_fraction_of_rayleigh_time_of_smallest_subsphere(daytona):
    s = ShearSettings()
    d = derive(s, daytona)
    r_min = daytona.smallest_radius * min(s.gradation.sizes_mm) * 1e-3
    assert d.smallest_subsphere_m == pytest.approx(r_min)
    assert d.timestep_s == pytest.approx(0.2 * rayleigh_time(r_min, 2500, 1e8, 0.3))
    assert d.timestep_s < derive(s, GrainShape.sphere()).timestep_s


def test_shear_velocity_gives_target_inertial_number():
    s = ShearSettings(sigma_kpa=150)
    d = derive(s, GrainShape.sphere())
    inertial = d.shear_velocity_m_s / d.estimated_height_m * 0.375e-3 * math.sqrt(2500 / 150e3)
    assert inertial == pytest.approx(1e-3, rel=1e-3)


def test_gradation_from_d50_cu():
    g = Gradation.from_d50_cu(0.375, 1.5)
    assert sum(g.mass_fractions) == pytest.approx(1)
    assert g.d50_mm == pytest.approx(0.375, rel=1e-6)
    assert Gradation.from_d50_cu(0.3, 1.0).sizes_mm == (0.3,)


def test_input_set_files(daytona):
    inputs = make_input_set(ShearSettings(grains=150, box_length_mm=2.5, box_width_mm=2.5), daytona)
    names = set(inputs.files)
    assert {"in.shear", "params.in", "contact.in", "particles.in", "lower_box.stl", "upper_box.stl",
            "platen.stl", "clump.multisphere", "parameters.json"} <= names
    script = inputs.files["in.shear"]
    assert script.rstrip().splitlines()[-1].startswith('print           "ODEC_RUN_COMPLETE')
    assert "particletemplate/multisphere" in inputs.files["particles.in"]
    assert "inertia_tensor" in inputs.files["particles.in"]
    seeds = [int(line.split()[4]) for line in inputs.files["particles.in"].splitlines()
             if line.startswith("fix") and "particle" in line.split()[3]]
    seeds.append(inputs.parameters["seeds"]["insertion"])
    assert len(seeds) == 7 and len(set(seeds)) == 7  # 5 size classes, the distribution, the insertion


def test_same_settings_same_files():
    a = make_input_set(ShearSettings(seed=3), GrainShape.sphere()).files
    b = make_input_set(ShearSettings(seed=3), GrainShape.sphere()).files
    c = make_input_set(ShearSettings(seed=4), GrainShape.sphere()).files
    assert a == b
    assert a["particles.in"] != c["particles.in"]


@pytest.mark.parametrize("kwargs, message", [
    ({"sigma_kpa": 0}, "sigma_kpa"),
    ({"sigma_kpa": -100}, "sigma_kpa"),
    ({"sigma_kpa": float("nan")}, "sigma_kpa"),
    ({"grains": 0}, "grains"),
    ({"friction": float("inf")}, "friction"),
    ({"box_length_mm": 1.0}, "five median grains"),
    ({"youngs_modulus_pa": 7e10}, "youngs_modulus_pa"),
    ({"contact_model": "hertz\nrun 1"}, "contact_model"),
    ({"seed": -2}, "seed"),
    ({"grains": 30, "box_length_mm": 2.0, "box_width_mm": 2.0}, "at least 2 grains of height"),
    ({"density": "2500 $x"}, "density"),
    ({"grains": 100000}, "taller than the box is wide"),
    ({"dimension": 2, "grains": 5000, "box_length_mm": 12.0, "box_width_mm": 5.0}, "taller than the box is wide"),
])
def test_bad_settings_refused(kwargs, message):
    with pytest.raises(InputError, match=message):
        ShearSettings(**kwargs)


def test_gradation_refuses_bad_fractions():
    with pytest.raises(InputError):
        Gradation.from_sizes([0.3, 0.4], [0.5, float("nan")])
    with pytest.raises(InputError, match="cu"):
        Gradation.from_d50_cu(0.3, 0.5)


def test_sample_size_judges_the_box_by_the_longest_grain_not_d50():
    from odec.shear.run import load_shape
    from odec.shear.setup import SampleSize, sample_size

    sphere = GrainShape.sphere()
    assert sphere.longest_extent == pytest.approx(1.0)
    clump, _ = load_shape("daytona-beach-3d-1")
    assert 1.4 < clump.longest_extent < 2.0  # an elongated grain: longer than its equivalent diameter
    settings = ShearSettings(gradation=Gradation.from_d50_cu(0.375, 1.5), box_length_mm=4.0, box_width_mm=4.0)
    spheres, clumps = sample_size(settings, sphere), sample_size(settings, clump)
    assert spheres.largest_grain_mm == pytest.approx(max(settings.gradation.sizes_mm))
    assert clumps.largest_grain_mm == pytest.approx(clump.longest_extent * spheres.largest_grain_mm)
    assert clumps.width_ratio < spheres.width_ratio < 10 and not spheres.meets_astm_d3080
    assert "below ASTM D3080" in clumps.describe()
    assert SampleSize(0.5, 6.0, 3.0).meets_astm_d3080 and not SampleSize(0.5, 6.0, 2.9).meets_astm_d3080
    assert "meets ASTM D3080" in SampleSize(0.5, 6.0, 3.0).describe()
    # 10 and 6 times its largest grain, but less than twice as wide as thick
    thick = SampleSize(0.5, 5.0, 3.0)
    assert thick.too_thick and not thick.meets_astm_d3080
    assert "less than 2 times as wide as high" in thick.describe() and "ASTM D3080 (" not in thick.describe()


def test_a_sample_is_refused_taller_than_wide_and_described_thicker_than_half_its_width():
    from odec.shear.setup import sample_size

    sphere = GrainShape.sphere()
    heights = {}
    for grains in (800, 1500):
        size = sample_size(ShearSettings(grains=grains), sphere)
        heights[grains] = size.height_mm
        assert size.too_thick == (grains == 1500)
        assert ("less than 2 times as wide as high" in size.describe()) == (grains == 1500)
    assert heights[800] < 2.0 < heights[1500] < 4.0  # the 4 mm box: half its width lies between
    with pytest.raises(InputError, match=r"100000 grains fill the 4 x 4 mm box about 2\d\d mm high.*"
                                         r"at most about 8\d\d grains"):
        ShearSettings(grains=100000)
    # a wide enough sample that meets the grain ratios also meets the standard; too thick, it does not
    wide = sample_size(ShearSettings(grains=40000, box_length_mm=20.0, box_width_mm=20.0), sphere)
    assert wide.width_ratio >= 10 and wide.height_ratio >= 6 and not wide.too_thick and wide.meets_astm_d3080


def test_gradation_cu_and_the_plain_statement_on_a_sample_gradation():
    from odec.shear.gradation import gradation_statement

    assert Gradation.from_d50_cu(0.375, 1.0).cu == 1.0
    wide, narrow = Gradation.from_d50_cu(0.375, 3.0), Gradation.from_d50_cu(0.375, 1.5)
    assert wide.cu > narrow.cu > 1.0 and wide.passing_size_mm(0.1) < wide.d50_mm < wide.passing_size_mm(0.6)
    daytona = {"name": "Daytona Beach", "d50_mm": 0.13, "cu": 1.875}
    assert gradation_statement(daytona, 0.13, 1.875) == "the test uses Daytona Beach's own gradation (D50 0.13 mm, Cu 1.88)"
    other = gradation_statement(daytona, 0.375, 1.5)
    assert "does not use Daytona Beach's own gradation (D50 0.13 mm, Cu 1.88) but D50 0.375 mm, Cu 1.5" in other
    assert "no recorded gradation" in gradation_statement({"name": "x", "d50_mm": None, "cu": None}, 0.3, 1.2)


def test_a_target_void_ratio_adds_the_densification_stage_and_leaves_other_runs_as_they_were():
    from dataclasses import replace

    from odec.shear.setup import DENSITY_FRICTION_STEP, run_key

    plain = ShearSettings()
    target = replace(plain, target_void_ratio=0.62)
    before, after = make_input_set(plain, GrainShape.sphere()), make_input_set(target, GrainShape.sphere())
    assert "density.in" not in before.files and "include         density.in" not in before.files["in.shear"]
    assert "target_void_ratio" not in before.parameters["settings"]  # so the keys of runs without one stay
    assert "density.in" in after.files
    script = after.files["in.shear"].splitlines()
    at = script.index("include         density.in")
    assert script[at - 1].startswith('print           "ODEC_CONSOLIDATED stage=preparation')
    assert script[at + 2] == "include         friction.in"  # the test's friction comes after the densification
    variables = dict(line.split()[1::2] for line in after.files["params.in"].splitlines()
                     if line.startswith("variable"))
    assert float(variables["e_target"]) == 0.62 and float(variables["mu_start"]) == plain.preparation_friction
    assert float(variables["mu_step"]) == DENSITY_FRICTION_STEP
    assert math.isclose(float(variables["solid_estimate"]), derive(plain, GrainShape.sphere()).solid_volume_m3)
    assert after.parameters["settings"]["target_void_ratio"] == 0.62
    assert run_key(target, GrainShape.sphere()) != run_key(plain, GrainShape.sphere())
    two_d = replace(ShearSettings(dimension=2, grains=120, box_length_mm=5.0), target_void_ratio=0.2)
    variables = dict(line.split()[1::2] for line in make_input_set(two_d, GrainShape.disc()).files["params.in"]
                     .splitlines() if line.startswith("variable"))
    assert float(variables["solid_span"]) == 5.0e-3  # quasi-2D: areas over the box length


def test_a_target_void_ratio_needs_a_preparation_friction_no_higher_than_the_test_friction():
    with pytest.raises(InputError, match="preparation_friction .0.8.* must not exceed the test's friction .0.5."):
        ShearSettings(target_void_ratio=0.6, preparation_friction=0.8, friction=0.5)
    ShearSettings(target_void_ratio=0.6, preparation_friction=0.5, friction=0.5)


def test_a_shear_that_stops_after_its_peak_runs_in_whole_chunks_and_leaves_other_runs_as_they_were():
    from dataclasses import replace

    from odec.shear.setup import STOP_CHUNKS

    plain = ShearSettings()
    stopping = replace(plain, stop_after_peak=True)
    before, after = make_input_set(plain, GrainShape.sphere()), make_input_set(stopping, GrainShape.sphere())
    assert "shear_stop.in" not in before.files and "stop_after_peak" not in before.parameters["settings"]
    assert "run             ${nshear}" in before.files["in.shear"]
    assert "run             ${nshear}" not in after.files["in.shear"]
    assert "include         shear_stop.in" in after.files["in.shear"]
    variables = dict(line.split()[1::2] for line in after.files["params.in"].splitlines()
                     if line.startswith("variable"))
    derived = derive(plain, GrainShape.sphere())
    chunk, chunks = int(variables["stop_chunk"]), int(variables["stop_max_chunks"])
    assert chunk % derived.history_every == 0  # the chunk average spans whole history intervals
    assert chunk * chunks <= derived.shear_steps < chunk * (chunks + 1)
    assert chunks == STOP_CHUNKS
    both = replace(stopping, target_void_ratio=0.6)
    script = make_input_set(both, GrainShape.sphere()).files["in.shear"]
    assert "include         density.in" in script and "include         shear_stop.in" in script


def test_a_settle_until_rest_runs_the_fixed_settle_in_chunks_and_leaves_other_runs_as_they_were():
    from dataclasses import replace

    from odec.shear.setup import SETTLE_CHUNKS, run_key

    plain = ShearSettings()
    resting = replace(plain, settle_until_rest=True)
    before, after = make_input_set(plain, GrainShape.sphere()), make_input_set(resting, GrainShape.sphere())
    assert "settle.in" not in before.files and "settle_until_rest" not in before.parameters["settings"]
    assert "run             ${settle_steps}" in before.files["in.shear"]
    assert "run             ${settle_steps}" not in after.files["in.shear"]
    assert "include         settle.in" in after.files["in.shear"] and "settle.in" in after.files
    assert after.parameters["settings"]["settle_until_rest"] is True
    assert run_key(resting, GrainShape.sphere()) != run_key(plain, GrainShape.sphere())
    variables = dict(line.split()[1::2] for line in after.files["params.in"].splitlines()
                     if line.startswith("variable"))
    steps, chunk, chunks = (int(variables[k]) for k in ("settle_steps", "settle_chunk", "settle_max_chunks"))
    assert chunks == SETTLE_CHUNKS and chunk * chunks >= steps > (chunk - 1) * chunks  # at most the fixed settle
    # grains grown in place have no settle stage: the setting changes nothing, not even their key
    grown = replace(plain, generation_void_ratio=0.45)
    assert run_key(replace(grown, settle_until_rest=True), GrainShape.sphere()) == run_key(grown, GrainShape.sphere())
    assert "settle.in" not in make_input_set(replace(grown, settle_until_rest=True), GrainShape.sphere()).files


def test_a_short_history_interval_gives_the_consolidation_criterion_a_window_of_a_whole_chunk():
    from dataclasses import replace

    from odec.shear.setup import CRITERION_MIN_CHUNK_FRACTION

    def variables(files):
        return dict(line.split()[1::2] for line in files["params.in"].splitlines() if line.startswith("variable"))

    plain = ShearSettings()
    before = make_input_set(plain, GrainShape.sphere()).files
    assert int(variables(before)["nhist"]) >= CRITERION_MIN_CHUNK_FRACTION * int(variables(before)["cons_chunk"])
    assert "cons_window" not in variables(before) and "avg_cons" not in before["in.shear"]
    assert "ferr_avg equal 1.0-f_avg[1]/" in before["in.shear"]  # the template as it is
    short = make_input_set(replace(plain, shear_displacement_mm=0.02), GrainShape.sphere()).files
    nhist, chunk, window = (int(variables(short)[k]) for k in ("nhist", "cons_chunk", "cons_window"))
    assert nhist < CRITERION_MIN_CHUNK_FRACTION * chunk
    assert chunk <= nhist * window < chunk + nhist  # whole history intervals spanning one consolidation chunk
    script = short["in.shear"]
    assert "fix             avg_cons all ave/time 1 ${nhist} ${nhist} f_platen[3] ave window ${cons_window}" in script
    assert script.count("variable        ferr_avg equal") == 1 and "ferr_avg equal 1.0-f_avg_cons/" in script
    assert script.index("fix             avg_cons") < script.index("include         consolidate.in")


def test_a_servo_window_averages_the_platen_force_it_acts_on_and_leaves_other_runs_as_they_were():
    from dataclasses import replace

    plain = ShearSettings(contact_model="hooke/stiffness", stiffness_n_per_m=500.0)
    before = make_input_set(plain, GrainShape.sphere())
    after = make_input_set(replace(plain, servo_window_steps=50), GrainShape.sphere())
    assert "servo_window_steps" not in before.parameters["settings"]
    assert "servo_window" not in before.files["params.in"] and "servo_force" not in before.files["in.shear"]
    assert after.parameters["settings"]["servo_window_steps"] == 50
    assert "variable        servo_window equal 50" in after.files["params.in"]
    script = after.files["in.shear"]
    assert "fix             servo_force all ave/time 1 1 1 f_platen[3] ave window ${servo_window}" in script
    # the servo reads the window's mean; the consolidation criterion and the approach are as they were
    servo = [line for line in script.splitlines() if line.startswith("variable        vz equal -${vservo}")]
    assert len(servo) == 1 and "v_ferr_servo" in servo[0] and "v_ferr/" not in servo[0]
    assert script.index("fix             servo_force") < script.index("include         consolidate.in")
    # nothing else changes: put the instantaneous servo line back and the script is the template's
    block = script[script.index("# (odec: the servo reads"):script.index(servo[0]) + len(servo[0]) + 1]
    original = [line for line in before.files["in.shear"].splitlines(keepends=True) if "vz equal -${vservo}" in line]
    assert script.replace(block, original[0]) == before.files["in.shear"]
    # a window of one step is each step's force: the same test, inputs and key as without a window
    one = make_input_set(replace(plain, servo_window_steps=1), GrainShape.sphere())
    assert one.files == before.files
    with pytest.raises(InputError, match="servo_window_steps"):
        ShearSettings(servo_window_steps=0)


@pytest.mark.parametrize("servo_window", [None, 50])
def test_a_sample_prepared_as_for_another_shear_speed_changes_the_shear_stage_alone(servo_window):
    """consolidation_inertial_number: the preparation's inputs are those of the test at that inertial number; the
    shear runs at the test's own speed with its own servo speed, set just before the shear stage."""
    from dataclasses import replace

    def variables(inputs):
        return dict(line.split()[1::2] for line in inputs.files["params.in"].splitlines()
                    if line.startswith("variable"))

    slow = ShearSettings(contact_model="hooke/stiffness", stiffness_n_per_m=500.0, inertial_number=4e-3,
                         servo_window_steps=servo_window)
    fast = replace(slow, inertial_number=8e-3, consolidation_inertial_number=4e-3)
    slow_in, fast_in = make_input_set(slow, GrainShape.sphere()), make_input_set(fast, GrainShape.sphere())
    coupled_in = make_input_set(replace(fast, consolidation_inertial_number=None), GrainShape.sphere())
    a, b, c = variables(slow_in), variables(fast_in), variables(coupled_in)
    changed = {k for k in a.keys() | b.keys() if a.get(k) != b.get(k)}
    assert {"vshear", "nshear", "vservo_shear"} <= changed <= {"vshear", "nshear", "nthermo", "vservo_shear"}
    assert float(b["vshear"]) == pytest.approx(2 * float(a["vshear"]))
    assert b["vservo_shear"] == c["vservo"] and b["vservo"] == a["vservo"] and c["nhist"] != a["nhist"]
    assert fast_in.parameters["derived"]["history_every"] == slow_in.parameters["derived"]["history_every"]
    script = fast_in.files["in.shear"]
    servo = [line for line in script.splitlines() if line.startswith("variable        vz equal -${vservo")]
    assert len(servo) == 2 and servo[1] == servo[0].replace("${vservo}", "${vservo_shear}")
    assert script.index(servo[1]) < script.index('print           "ODEC_STAGE shear')
    assert script.index(servo[1]) > script.index('print           "ODEC_CONSOLIDATED stage=test')
    # None, or the test's own inertial number, is the test as it was: the same inputs and key
    assert coupled_in.files == make_input_set(replace(fast, consolidation_inertial_number=8e-3),
                                              GrainShape.sphere()).files
    assert "consolidation_inertial_number" not in coupled_in.parameters["settings"]
    assert fast_in.parameters["settings"]["consolidation_inertial_number"] == 4e-3
    with pytest.raises(InputError, match="consolidation_inertial_number"):
        ShearSettings(consolidation_inertial_number=float("nan"))


@pytest.mark.parametrize("prepared_at", [None, 4e-3])
def test_a_shear_at_its_own_time_step_changes_the_shear_stage_alone(prepared_at):
    """shear_timestep_fraction: the preparation's inputs are the test's at timestep_fraction; the shear's steps and
    history interval follow its own step, set once the sample is consolidated, its history about as long in time."""
    from dataclasses import replace

    def variables(inputs):
        return dict(line.split()[1::2] for line in inputs.files["params.in"].splitlines()
                    if line.startswith("variable"))

    plain = ShearSettings(contact_model="hooke/stiffness", stiffness_n_per_m=500.0, inertial_number=2e-3,
                          consolidation_inertial_number=prepared_at)
    longer = replace(plain, shear_timestep_fraction=0.3)
    plain_in, longer_in = make_input_set(plain, GrainShape.sphere()), make_input_set(longer, GrainShape.sphere())
    a, b = variables(plain_in), variables(longer_in)
    changed = {k for k in a.keys() | b.keys() if a.get(k) != b.get(k)}
    assert {"dt_shear", "nhist_shear", "nshear"} <= changed <= {"dt_shear", "nhist_shear", "nshear", "nthermo"}
    assert float(b["dt_shear"]) == pytest.approx(1.5 * float(a["dt"])) and b["dt"] == a["dt"]
    assert int(b["nshear"]) == pytest.approx(int(a["nshear"]) / 1.5, abs=1)
    assert int(b["nhist_shear"]) == round(int(a["nhist"]) / 1.5)
    derived = longer_in.parameters["derived"]
    assert derived["shear_timestep_s"] == float(b["dt_shear"]) and derived["timestep_s"] == float(a["dt"])
    assert (derived["shear_steps"], derived["history_every"]) == (int(b["nshear"]), int(b["nhist_shear"]))
    script = longer_in.files["in.shear"].splitlines()
    means = [i for i, line in enumerate(script) if line.startswith("fix             avg all ave/time")]
    step, interval, shear = (script.index(line) for line in (
        "timestep        ${dt_shear}", "variable        nhist equal ${nhist_shear}",
        'print           "ODEC_STAGE shear steps=${nshear} from=${step}"'))
    consolidated = next(i for i, line in enumerate(script) if line.startswith('print           "ODEC_CONSOLIDATED '
                                                                               'stage=test'))
    assert consolidated < step < interval < means[1] < shear and len(means) == 2
    assert script[means[1] - 1] == "unfix           avg" and script[means[1]] == script[means[0]]
    # None, or the preparation's own fraction, is the test as it was: the same inputs and key
    assert make_input_set(replace(plain, shear_timestep_fraction=0.2), GrainShape.sphere()).files == plain_in.files
    assert "shear_timestep_fraction" not in plain_in.parameters["settings"]
    assert longer_in.parameters["settings"]["shear_timestep_fraction"] == 0.3
    assert plain_in.parameters["derived"]["shear_timestep_s"] is None  # one time step: no shear step of its own
    for bad in (float("nan"), 0.0, 0.9):
        with pytest.raises(InputError, match="shear_timestep_fraction"):
            ShearSettings(shear_timestep_fraction=bad)
