"""Property-based tests (issue 9): random masks, outlines, clump files, campaign values and hostile names through
the public functions. Each call either returns a result that keeps its invariants or raises odec's own error
(OdecError); any other exception fails the test. The tally of inputs tried, crashes and wrong error types is printed
by benchmarks/robustness_figures.py, which runs the same properties."""

import math
import string

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings

from odec.errors import OdecError

import robustness

# example counts per property; derandomization, the database and health checks come from the profile the test
# command selects (tests/conftest.py: "ci")
FAST = settings(settings.default, max_examples=60)
SLOW = settings(settings.default, max_examples=20)


@FAST
@given(robustness.masks_2d())
def test_2d_masks_describe_or_refuse(mask):
    robustness.check_2d_mask(mask)


@SLOW
@given(robustness.masks_2d())
def test_2d_masks_clump_or_refuse(mask):
    robustness.check_2d_clump(mask)


@SLOW
@given(robustness.masks_3d())
def test_3d_masks_clump_or_refuse(mask):
    robustness.check_3d_mask(mask)


@FAST
@given(robustness.outlines())
def test_outlines_describe_or_refuse(outline):
    robustness.check_outline(outline)


@FAST
@given(robustness.clump_texts())
def test_clump_files_parse_or_refuse(text):
    robustness.check_clump_text(text)


@FAST
@given(robustness.sphere_sets())
def test_sphere_unions_have_valid_mass_properties(spheres):
    robustness.check_spheres(spheres)


@FAST
@given(robustness.campaign_dicts())
def test_campaign_values_load_or_refuse(data):
    robustness.check_campaign(data)


@FAST
@given(robustness.hostile_text())
@example("$$")  # crashed 'odec library site': matplotlib parsed the sample name as mathtext (issue 16)
@example(r"sand $\frac{1}{$ \\ 50% ^_")
def test_hostile_names_never_escape_the_output_folder(tmp_path_factory, name):
    robustness.check_hostile_name(name, tmp_path_factory.mktemp("hostile"))


def test_the_test_command_runs_properties_derandomized(request):
    """The README's test command (which CI runs) selects the 'ci' profile: the same examples on every run."""
    from pathlib import Path

    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    assert "pytest -q --hypothesis-profile=ci" in readme
    if request.config.getoption("hypothesis_profile", None) == "ci":
        assert FAST.derandomize and SLOW.derandomize and FAST.database is None


def test_the_harness_catches_what_it_should():
    """The checks themselves can fail: a foreign exception and a broken invariant are reported."""
    with pytest.raises(robustness.Crash):
        robustness.guarded(lambda: [][1])
    assert robustness.guarded(lambda: (_ for _ in ()).throw(OdecError("refused"))) is robustness.REFUSED
    with pytest.raises(AssertionError):
        robustness.check_coverage(1.5)
    with pytest.raises(AssertionError):
        robustness.check_inertia(np.array([[1.0, 0.0, 0.0], [0.1, 1.0, 0.0], [0.0, 0.0, 1.0]]))
    assert math.isfinite(robustness.check_inertia(np.eye(3)))
    assert set(string.punctuation) & set(robustness.HOSTILE_CHARACTERS)
