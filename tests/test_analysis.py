import math

import numpy as np
import pandas as pd
import pytest

from odec.errors import InputError, ParseError
from odec.shear.analysis import escaped_grains, friction_envelope, packing_state, shear_history, strength_summary


def test_envelope_recovers_known_angle_through_origin():
    sigma = np.array([150.0, 200.0, 250.0])
    tau = sigma * math.tan(math.radians(30))
    env = friction_envelope(sigma, tau, 0.8 * tau, [5, 6, 7])
    assert env.phi_peak_deg == pytest.approx(30)
    assert env.phi_residual_deg == pytest.approx(math.degrees(math.atan(0.8 * math.tan(math.radians(30)))))
    assert env.c_peak_kpa == pytest.approx(0, abs=1e-9)
    assert env.r2_peak == pytest.approx(1)
    assert env.dilation_angle_deg == pytest.approx(6)


def test_envelope_with_cohesion():
    sigma = np.array([100.0, 200.0, 300.0])
    env = friction_envelope(sigma, 20 + 0.5 * sigma, 0.5 * sigma, [0, 0, 0])
    assert env.c_peak_kpa == pytest.approx(20)
    assert env.phi_peak_free_deg == pytest.approx(math.degrees(math.atan(0.5)))
    assert env.phi_peak_deg > env.phi_peak_free_deg  # forcing through the origin steepens the line


def test_single_stress_envelope_has_no_intercept():
    env = friction_envelope([200.0], [100.0], [90.0], [1.0])
    assert env.phi_peak_deg == pytest.approx(math.degrees(math.atan(0.5)))
    assert math.isnan(env.c_peak_kpa)


@pytest.mark.parametrize("sigma", [[0.0, 100.0], [-5.0, 100.0], [float("nan"), 100.0]])
def test_envelope_refuses_bad_stresses(sigma):
    with pytest.raises(InputError):
        friction_envelope(sigma, [1.0, 2.0], [1.0, 2.0], [0, 0])


def _raw(n=100):
    d = np.linspace(0, 4e-4, n)
    area = 4e-3 * (4e-3 - d)
    tau = 1e5 * np.minimum(d / 1e-4, 1.0) - 2e4 * np.clip((d - 1e-4) / 3e-4, 0, 1)  # peak 100 kPa, residual 80
    return pd.DataFrame({"step": np.arange(n), "disp_m": d, "zplaten_m": 1e-3 + 0.1 * d,
                         "fz_platen_n": 2e5 * area, "fx_lower_n": tau * area})


def test_history_and_summary_on_known_curve():
    h = shear_history(_raw(), length_m=4e-3, width_m=4e-3)
    np.testing.assert_allclose(h["normal_stress_kpa"], 200)
    s = strength_summary(h)
    assert s.tau_peak_kpa == pytest.approx(100, rel=1e-2)
    assert s.displacement_at_peak_mm == pytest.approx(0.1, abs=0.005)
    # residual: mean over the last 20 % (0.32-0.40 mm) of a line from 85.33 down to 80 kPa
    assert s.tau_residual_kpa == pytest.approx(82.67, abs=0.3)
    assert s.dilation_angle_deg == pytest.approx(math.degrees(math.atan(0.1)), rel=1e-3)


def test_history_missing_column_raises():
    with pytest.raises(ParseError, match="fx_lower_n"):
        shear_history(_raw().drop(columns="fx_lower_n"), length_m=4e-3, width_m=4e-3)


def test_packing_state_counts_distinct_grain_pairs():
    atoms = pd.DataFrame({"id": [1, 2, 3, 4, 5], "mol": [1, 1, 2, 2, 3]})
    # spheres 1-3 and 2-4 both join grains 1 and 2; 1-2 is inside grain 1; 4-5 joins grains 2 and 3
    pairs = pd.DataFrame({"a": [1, 2, 1, 4], "b": [3, 4, 2, 5]})
    state = packing_state(atoms, pairs, sample_volume_m3=3.0, solid_volume_m3=2.0)
    assert state.contacts == 2 and state.grains == 3
    assert state.coordination_number == pytest.approx(4 / 3)
    assert state.void_ratio == pytest.approx(0.5)


def _one_sphere(x, z, radius=4e-5, y=0.0):
    return pd.DataFrame({"id": [1], "mol": [1], "radius": [radius], "x": [x], "y": [y], "z": [z]})


@pytest.mark.parametrize("where, x, z, y, lost", [
    ("inside the lower half", 0.0, -5e-4, 0.0, 0),
    ("inside the shifted upper half", 1.2e-3, 5e-4, 0.0, 0),
    ("above the shear plane where the upper half has moved away (the lower half's uncovered top)",
     -8e-4, 1e-5, 0.0, 0),
    ("on the lower flange under the upper half's overhang", 1.2e-3, -1e-5, 0.0, 0),
    ("beyond both halves' ends", -1.2e-3, 5e-4, 0.0, 1),
    ("below the bottom", 0.0, -1.1e-3, 0.0, 1),
    ("above the platen", 0.0, 1.1e-3, 0.0, 1),
    ("beside the box", 0.0, -5e-4, 1.1e-3, 1),
    ("under the overhang, below the gap", 1.2e-3, -3e-4, 0.0, 1),
])
def test_escaped_grains_bounds_the_sample_by_its_walls_bottom_and_platen(where, x, z, y, lost):
    """A 2 x 2 mm box, bottom at -1 mm, platen at +1 mm, the upper half moved 0.5 mm: what counts as lost."""
    assert escaped_grains(_one_sphere(x, z, y=y), length_m=2e-3, width_m=2e-3, zbot_m=-1e-3, zplaten_m=1e-3,
                          displacement_m=5e-4) == lost, where
