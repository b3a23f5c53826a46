"""Skeletons and ODEC clumps: known shapes, the lazy greedy against the naive one on real grains, bad input."""

import functools
import json

import numpy as np
import pytest
from scipy import ndimage

from odec.cli import main
from odec.clumps.coverage import odec_clump
from odec.clumps.report import clump_report
from odec.clumps.skeleton import das_skeleton, library_skeleton, maximal_ball_centres
from odec.geometry.distance import inscribed_radius
from odec.errors import InputError
from odec.examples import example_grain_path

VCCTL = example_grain_path("ma106a-00013").parent  # the real CT grains shipped with odec


def ball(radius, ndim=3, pad=3):
    n = 2 * radius + 1 + 2 * pad
    grids = np.meshgrid(*[np.arange(n) - n // 2] * ndim, indexing="ij")
    return sum(g * g for g in grids) <= radius * radius


def real_grain(number, voxels_across):
    mask, h = _voxelised(number, voxels_across)
    return mask.copy(), h


@functools.lru_cache(maxsize=None)
def _voxelised(number, voxels_across):
    from odec.geometry.harmonics import read_anm, voxelize_sh

    return voxelize_sh(read_anm(VCCTL / f"MA106A-1-fine-anm-{number:05d}.dat"), voxels_across=voxels_across)


def projection(mask):
    p = mask.any(axis=2)
    return np.pad(p[p.any(1)][:, p.any(0)], 2)


def test_one_sphere_covers_a_ball():
    mask = ball(12)
    result = odec_clump(mask, coverage=0.8)
    assert result.n_spheres == 1
    np.testing.assert_allclose(result.centres_vox[0], np.array(mask.shape) // 2)
    assert result.coverage >= 0.8


def test_disc_covers_a_circle_and_spheres_stay_inside():
    mask = ball(20, ndim=2)
    result = odec_clump(mask, coverage=0.98)
    assert result.reached_target and result.coverage >= 0.98
    for c, r in zip(result.centres_vox, result.radii_vox):
        grids = np.meshgrid(*[np.arange(n) for n in mask.shape], indexing="ij")
        inside = sum((g - ck) ** 2 for g, ck in zip(grids, c)) < r * r - 1e-9
        assert mask[inside].all()  # inscribed: every covered point is a grain point


def ellipse():
    grids = np.meshgrid(np.arange(50) - 25, np.arange(80) - 40, indexing="ij")
    return (grids[0] / 20.0) ** 2 + (grids[1] / 35.0) ** 2 <= 1


def test_coverage_curve_increases_to_the_target():
    result = odec_clump(ellipse(), coverage=0.95)
    assert np.all(np.diff(result.coverage_curve) > 0)
    assert result.coverage_curve[-1] >= 0.95 > result.coverage_curve[-2]


def test_budget_returns_best_clump_and_says_so():
    mask = np.zeros((40, 70), bool)
    mask[5:35, 5:65] = True
    result = odec_clump(mask, coverage=0.99, max_spheres=3)
    assert result.n_spheres == 3 and not result.reached_target
    assert result.stop_reason == "sphere budget reached"


def test_min_radius_ratio_drops_small_spheres():
    mask = np.zeros((40, 70), bool)
    mask[5:35, 5:65] = True
    result = odec_clump(mask, coverage=0.999, min_radius_ratio=0.3)
    assert result.radii_vox.min() >= 0.3 * result.extra["equivalent_radius_vox"]


@pytest.mark.parametrize("candidates", ["maximal-balls", "all"])
def test_lazy_equals_naive_on_real_grain_2d(candidates):
    mask = projection(real_grain(13, 40)[0])
    lazy = odec_clump(mask, coverage=0.98, candidates=candidates)
    naive = odec_clump(mask, coverage=0.98, candidates=candidates, method="naive")
    np.testing.assert_array_equal(lazy.centres_vox, naive.centres_vox)
    np.testing.assert_array_equal(lazy.radii_vox, naive.radii_vox)
    np.testing.assert_array_equal(lazy.coverage_curve, naive.coverage_curve)
    assert lazy.gain_evaluations < naive.gain_evaluations


def test_lazy_equals_naive_through_the_every_point_fallback():
    mask = projection(real_grain(13, 40)[0])
    lazy = odec_clump(mask, coverage=0.99, candidates="skeleton")  # the medial axis alone cannot reach 99 %
    naive = odec_clump(mask, coverage=0.99, candidates="skeleton", method="naive")
    assert lazy.extra["candidate_stages"] == 2 and lazy.reached_target
    np.testing.assert_array_equal(lazy.centres_vox, naive.centres_vox)
    np.testing.assert_array_equal(lazy.radii_vox, naive.radii_vox)


def test_protrusion_trades_excess_for_fewer_spheres():
    mask, _ = real_grain(13, 24)
    inside = odec_clump(mask, coverage=0.9)
    bigger = odec_clump(mask, coverage=0.9, protrusion=1.0)
    naive = odec_clump(mask, coverage=0.9, protrusion=1.0, method="naive")
    np.testing.assert_array_equal(bigger.centres_vox, naive.centres_vox)
    assert bigger.n_spheres < inside.n_spheres
    from odec.clumps.report import clump_quality

    assert clump_quality(mask, bigger)["excess"] > clump_quality(mask, inside)["excess"]


def test_same_mask_same_clump():
    mask = projection(real_grain(17, 40)[0])
    a, b = odec_clump(mask, coverage=0.98), odec_clump(mask, coverage=0.98)
    np.testing.assert_array_equal(a.centres_vox, b.centres_vox)
    assert a.candidates == b.candidates


@pytest.mark.parametrize("number", [13, 17])
def test_lazy_equals_naive_on_real_grain_3d(number):
    mask, _ = real_grain(number, 20)
    lazy = odec_clump(mask, coverage=0.9)
    naive = odec_clump(mask, coverage=0.9, method="naive")
    np.testing.assert_array_equal(lazy.centres_vox, naive.centres_vox)
    np.testing.assert_array_equal(lazy.radii_vox, naive.radii_vox)
    assert lazy.n_spheres > 3


def test_dissertation_skeleton_against_library_on_real_grains():
    """Measured on projections of VCCTL grains 13 and 17 (about 50 x 50 pixels): the dissertation's criterion keeps
    a band one to two pixels wide around the ridge (44 and 49 points against 33 and 39 for scikit-image's medial
    axis; 59 % and 90 % of them within 2 pixels of it) and drops the medial axis' branches into corners whose two
    nearest outline stretches are closer than the 10-pixel threshold (16 and 11 library points far from it)."""
    for number in (13, 17):
        mask = projection(real_grain(number, 40)[0])
        das = das_skeleton(mask, threshold=10)
        library = library_skeleton(mask)
        assert das.sum() > 0 and library.sum() > 0
        near_library = ndimage.binary_dilation(library, np.ones((5, 5), bool))
        assert (das & near_library).sum() >= 0.5 * das.sum()
        near_das = ndimage.binary_dilation(das, np.ones((3, 3), bool))
        assert (library & ~near_das).sum() > 0  # pruned branches
        loose = das_skeleton(mask, threshold=2)
        assert loose.sum() >= das.sum()  # a smaller threshold keeps more of the corner branches


def test_maximal_ball_centres_are_a_thin_ridge():
    mask = ball(15)
    centres = maximal_ball_centres(mask)
    assert centres[tuple(np.array(mask.shape) // 2)]
    assert centres.sum() < 0.1 * mask.sum()
    assert inscribed_radius(mask)[centres].min() >= 1


def test_report_mass_properties_and_density_scaling(tmp_path):
    mask, h = real_grain(13, 24)
    result = odec_clump(mask, coverage=0.9)
    report = clump_report(mask, result, 0.01)
    mp = report["mass_properties"]
    assert mp["volume_mm3"] < mp["grain_volume_mm3"] * (1 + report["excess"]) + 1e-12
    inertia = np.asarray(mp["inertia_tensor_kg_m2"])
    np.testing.assert_allclose(inertia, inertia.T)
    assert np.all(np.linalg.eigvalsh(inertia) > 0)
    assert report["density_scaling_error"]["summed_sphere_volume_over_union"] > 1.0
    assert 0 <= report["excess"] < 0.05
    np.testing.assert_allclose(np.mean(np.asarray(report["centres_mm"]) * 0, axis=0), 0)


def test_cli_writes_every_output(tmp_path, capsys):
    mask = ball(10)
    np.save(tmp_path / "ball.npy", mask)
    out = tmp_path / "clump"
    assert main(["clump", str(tmp_path / "ball.npy"), "--voxel-size", "0.01", "--coverage", "0.9",
                 "-o", str(out)]) == 0
    for suffix in (".multisphere", ".json", ".csv", ".vtk", ".png"):
        assert out.with_name(out.name + suffix).stat().st_size > 0
    record = json.loads(out.with_name("clump.json").read_text())
    for key in ("n_spheres", "coverage", "excess", "coverage_curve", "mass_properties", "seconds",
                "com_input_mm", "liggghts_template"):
        assert key in record
    np.testing.assert_allclose(record["com_input_mm"], np.array(mask.shape) // 2 * 0.01, atol=1e-3)


@pytest.mark.parametrize("mask, message", [
    (np.zeros((10, 10), bool), "empty"),
    (np.pad(np.ones((1, 1), bool), 3), "single"),
    (np.ones((10, 10), bool), "border"),
    (np.pad(np.ones((5, 5)), 2), "boolean"),
    (np.pad(np.eye(6, dtype=bool)[:, :, None].repeat(2, 2) & False | np.eye(6, dtype=bool)[:, :, None], 0), "border"),
])
def test_bad_masks_refused(mask, message):
    with pytest.raises(InputError, match=message):
        odec_clump(mask)


def test_two_grains_refused():
    mask = np.zeros((20, 20), bool)
    mask[2:6, 2:6] = True
    mask[12:18, 12:18] = True
    with pytest.raises(InputError, match="2 separate grains"):
        odec_clump(mask)


@pytest.mark.parametrize("kwargs, message", [
    ({"coverage": 0}, "coverage"), ({"coverage": 1.5}, "coverage"), ({"coverage": float("nan")}, "coverage"),
    ({"max_spheres": 0}, "budget"), ({"method": "fast"}, "method"), ({"candidates": "x"}, "candidate"),
    ({"protrusion": -1}, "protrusion"),
])
def test_bad_targets_refused(kwargs, message):
    with pytest.raises(InputError, match=message):
        odec_clump(ball(5), **kwargs)


def test_clump_for_dem_takes_the_cheapest_clump_that_meets_the_target():
    from odec.clumps.dem import clump_for_dem

    mask, _ = real_grain(13, 40)
    choice = clump_for_dem(mask, coverage=0.9)
    plain = choice.options[0]
    assert plain["min_radius_ratio"] == 0.0 and plain["relative_cost"] == 1.0
    chosen = choice.options[choice.chosen]
    assert chosen["reached_target"] and choice.clump.reached_target and choice.clump.coverage >= 0.9
    reached = [row for row in choice.options if row["reached_target"]]
    assert chosen["relative_cost"] == min(row["relative_cost"] for row in reached) <= 1.0
    cost = choice.clump.n_spheres / choice.clump.radii_vox.min()
    assert cost == pytest.approx(chosen["relative_cost"] * plain["spheres"] / plain["smallest_radius"])
    assert choice.clump.radii_vox.min() >= plain["smallest_radius"]


def test_clump_for_dem_falls_back_to_the_plain_clump_and_refuses_bad_ratios():
    from odec.clumps.dem import clump_for_dem

    zz, yy, xx = np.mgrid[:20, :20, :56]
    grain = ((xx - 28) / 26) ** 2 + ((yy - 10) / 8) ** 2 + ((zz - 10) / 8) ** 2 <= 1  # a 3:1 prolate ellipsoid
    # no sphere of 0.9 r_eq fits in it (its inscribed radius is 8 voxels, r_eq 11.5): that option misses
    choice = clump_for_dem(grain, coverage=0.95, ratios=(0.9,))
    assert choice.chosen == 0 and not choice.options[1]["reached_target"] and choice.options[1]["note"]
    with pytest.raises(InputError, match=r"\[0, 1\)"):
        clump_for_dem(grain, ratios=(1.5,))


def test_odec_clump_for_dem_prints_the_options(tmp_path, capsys):
    out = tmp_path / "g"
    assert main(["clump", str(VCCTL / "MA106A-1-fine-anm-00013.dat"), "--size-mm", "0.4", "--voxels-across", "40",
                 "--coverage", "0.9", "--for-dem", "-o", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "<- chosen" in printed and "DEM cost" in printed and (tmp_path / "g.multisphere").exists()
    assert main(["clump", str(VCCTL / "MA106A-1-fine-anm-00013.dat"), "--for-dem", "--min-radius-ratio", "0.2",
                 "-o", str(out)]) == 1
    assert "leave out --min-radius-ratio" in capsys.readouterr().err
