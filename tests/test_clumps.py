import numpy as np
import pytest

from odec.clumps import builtin_clump, read_multisphere, union_mass_properties, write_multisphere
from odec.clumps.io import parse_multisphere
from odec.clumps.mass import density_scaling_properties
from odec.errors import InputError


def test_builtin_tables_as_printed():
    daytona = builtin_clump("daytona-beach-3d-1")
    michigan = builtin_clump("michigan-dune-3d-1")
    assert len(daytona.spheres) == 39 and len(michigan.spheres) == 32  # table 7.8 and 7.7 captions
    assert daytona.spheres[0] == (0.371605, 0.222963, 0.371605, 0.532057)
    assert daytona.spheres[-1] == (0.260124, 0.074321, 0.445926, 0.48877)
    assert michigan.spheres[1] == (-0.222243, 0.133346, 0.0, 0.556939)
    assert michigan.spheres[-1] == (0.266691, -0.044449, -1.200112, 0.208482)
    assert "7.8" in daytona.source and "7.7" in michigan.source


def test_unknown_builtin_names_known_ones():
    with pytest.raises(InputError, match="daytona-beach-3d-1"):
        builtin_clump("nope")


def test_multisphere_round_trip(tmp_path):
    c = builtin_clump("daytona-beach-3d-1")
    path = tmp_path / "d.multisphere"
    write_multisphere(path, c.centres, c.radii, comment="two\nlines")
    centres, radii = read_multisphere(path)
    np.testing.assert_array_equal(centres, c.centres)
    np.testing.assert_array_equal(radii, c.radii)


@pytest.mark.parametrize("text, message", [
    ("", "no sphere"),
    ("# only a comment\n", "no sphere"),
    ("0 0 0 nan\n", "NaN"),
    ("0 0 0 -1\n", "radius must be > 0"),
    ("0 0 0 0\n", "radius must be > 0"),
    ("0 0 1\n", "expected 4 numbers"),
    ("0 0 zero 1\n", "not a number"),
])
def test_bad_clump_text_refused(text, message):
    with pytest.raises(InputError, match=message):
        parse_multisphere(text, source="test clump")


def test_unreadable_clump_file_names_it(tmp_path):
    with pytest.raises(InputError, match="missing.multisphere"):
        read_multisphere(tmp_path / "missing.multisphere")


def test_mass_properties_of_one_sphere():
    props = union_mass_properties(np.array([[1.0, 2.0, 3.0]]), np.array([2.0]))
    assert props.volume == pytest.approx(4 / 3 * np.pi * 8, rel=1e-3)
    np.testing.assert_allclose(props.centre, [1, 2, 3], atol=1e-3)
    np.testing.assert_allclose(props.inertia, np.eye(3) * 0.4 * props.volume * 4, rtol=2e-3, atol=1e-2)


def test_mass_properties_of_overlapping_pair_match_lens_formula():
    r, d = 1.0, 1.0
    lens = np.pi * (4 * r + d) * (2 * r - d) ** 2 / 12  # volume of the intersection of two equal spheres
    exact = 2 * 4 / 3 * np.pi * r ** 3 - lens
    props = union_mass_properties(np.array([[0, 0, 0], [d, 0, 0]], float), np.array([r, r]))
    assert props.volume == pytest.approx(exact, rel=1e-3)
    np.testing.assert_allclose(props.centre, [0.5, 0, 0], atol=1e-3)
    naive_volume, _, naive_inertia = density_scaling_properties(np.array([[0, 0, 0], [d, 0, 0]], float),
                                                                np.array([r, r]))
    assert naive_volume > props.volume * 1.1  # the naive sum counts the overlap twice
    assert np.all(np.linalg.eigvalsh(naive_inertia) > np.linalg.eigvalsh(props.inertia))


def test_mass_properties_symmetric_positive_definite_for_table_clump():
    c = builtin_clump("daytona-beach-3d-1")
    props = union_mass_properties(c.centres, c.radii)
    np.testing.assert_allclose(props.inertia, props.inertia.T)
    assert np.all(props.principal_moments > 0)
    assert props.volume < np.sum(4 / 3 * np.pi * c.radii ** 3)


def test_builtin_2d_tables_as_printed():
    from odec.clumps import BUILTIN_CLUMPS

    two_d = {k: c for k, c in BUILTIN_CLUMPS.items() if c.dimension == 2}
    assert sorted(two_d) == [f"daytona-beach-2d-{k}" for k in (1, 2, 3)] + [f"michigan-dune-2d-{k}" for k in
                                                                            (1, 2, 3, 4)]
    assert [len(two_d[f"michigan-dune-2d-{k}"].spheres) for k in (1, 2, 3, 4)] == [8, 12, 10, 10]
    assert [len(two_d[f"daytona-beach-2d-{k}"].spheres) for k in (1, 2, 3)] == [10, 8, 11]
    first = two_d["daytona-beach-2d-3"]
    assert first.spheres[0] == (0.086271, 0.140719, 0.0, 0.781997) and first.coverage == 0.98
    assert all(np.all(c.centres[:, 2] == 0) and np.all(c.radii > 0) for c in two_d.values())
    assert "illegible" in two_d["daytona-beach-2d-1"].source


def test_2d_clumps_are_refused_by_the_3d_shear_test():
    from odec.errors import InputError
    from odec.shear.run import load_shape

    with pytest.raises(InputError, match="2D clump"):
        load_shape("michigan-dune-2d-1")


def test_union_mass_properties_refuses_spheres_finer_than_its_grid():
    # two tiny spheres far apart: at 48 cells across, neither holds a cell centre (found by the property tests)
    from odec.clumps.mass import union_mass_properties

    with pytest.raises(InputError, match="smaller than one integration cell"):
        union_mass_properties([[0, 0, 0], [0, 1, 2]], [0.0117, 0.0156], cells_across=48)
    assert union_mass_properties([[0, 0, 0], [0, 1, 2]], [0.0117, 0.0156], cells_across=400).volume > 0
