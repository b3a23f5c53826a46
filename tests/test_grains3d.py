"""3D grains: loaders, descriptors against shapes with known answers, spherical harmonics, virtual sand (issue 4)."""

import functools

import numpy as np
import pandas as pd
import pytest
import tifffile
import trimesh

from odec.cli import main
from odec.descriptors import shape3d
from odec.descriptors.describe3d import COLUMNS_3D, describe_grain3d
from odec.geometry.spherical import fit_harmonics, reconstruction_mesh
from odec.errors import InputError
from odec.examples import example_grain_names, example_grain_path
from odec.grains.grain3d import (grain_from_mesh, grain_from_sh, grain_from_voxels, grains_from_ct, read_ct_stack,
                                 segment_volume, voxelize_mesh)
from odec.geometry.harmonics import format_anm, read_anm, sh_radius

def vcctl_files():
    """The real VCCTL grains shipped with odec (odec/examples)."""
    return [example_grain_path(name) for name in example_grain_names()]


def ball(radius, pad=4, offset=0.37):
    n = 2 * radius + 2 * pad
    grid = np.indices((n, n, n)) - n / 2 + offset
    return (grid ** 2).sum(axis=0) < radius * radius


def ellipsoid(a, b, c, pad=4):
    shape = (2 * a + 2 * pad, 2 * b + 2 * pad, 2 * c + 2 * pad)
    grid = np.indices(shape).astype(float)
    for axis, half in enumerate((a, b, c)):
        grid[axis] -= shape[axis] / 2 - 0.5 + 0.21 * (axis + 1)
    return (grid[0] / a) ** 2 + (grid[1] / b) ** 2 + (grid[2] / c) ** 2 < 1


def ellipsoid_area(a, b, c, n=2000):
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, n), np.linspace(0, np.pi, n // 2), indexing="ij")
    ru = np.stack([-a * np.sin(u) * np.sin(v), b * np.cos(u) * np.sin(v), 0 * u])
    rv = np.stack([a * np.cos(u) * np.cos(v), b * np.sin(u) * np.cos(v), -c * np.sin(v)])
    density = np.linalg.norm(np.cross(ru, rv, axis=0), axis=0)
    return np.trapezoid(np.trapezoid(density, np.linspace(0, np.pi, n // 2), axis=1), np.linspace(0, 2 * np.pi, n))


@functools.lru_cache(maxsize=None)
def described(kind):
    if kind == "sphere":
        return describe_grain3d(grain_from_voxels(ball(30), 0.01))
    if kind == "cube":
        mask = np.zeros((68, 68, 68), bool)
        mask[4:-4, 4:-4, 4:-4] = True
        return describe_grain3d(grain_from_voxels(mask, 0.01))
    if kind == "ellipsoid":
        return describe_grain3d(grain_from_voxels(ellipsoid(40, 25, 15), 0.01))
    raise KeyError(kind)


def test_sphere():
    row = described("sphere").row
    assert row["volume_mm3"] == pytest.approx(4 / 3 * np.pi * 0.3 ** 3, rel=0.005)
    assert row["surface_area_mm2"] == pytest.approx(4 * np.pi * 0.3 ** 2, rel=0.01)
    assert row["wadell_sphericity"] == pytest.approx(1.0, abs=0.01)
    assert row["krumbein_sphericity"] == pytest.approx(1.0, abs=0.03)
    assert row["intercept_sphericity"] == pytest.approx(1.0, abs=0.01)
    assert row["flatness"] == pytest.approx(1.0, abs=0.01) and row["elongation"] == pytest.approx(1.0, abs=0.01)
    assert row["convexity"] == pytest.approx(1.0, abs=0.005)
    assert row["lees_sphericity"] == pytest.approx(12.8 / (3 + 6 * np.sqrt(3)), abs=0.005)
    assert row["star_shaped"] and row["star_violation_fraction"] == 0
    assert row["sh_mean_radius_mm"] == pytest.approx(0.3, rel=0.01)
    assert row["sh_energy_2"] < 1e-4 and row["sh_rms_error_rel"] < 0.005
    assert row["roundness"] == 1.0 and row["surface_texture_pct"] < 0.5


def test_cube_wadell_sphericity():
    row = described("cube").row
    exact = np.pi ** (1 / 3) * 6 ** (2 / 3) / 6  # 0.806
    # the 1-voxel blur rounds the cube's edges (area -2.9 %): documented bias +0.024
    assert row["wadell_sphericity"] == pytest.approx(exact, abs=0.03)
    assert row["wadell_sphericity"] > exact
    assert row["length_mm"] == pytest.approx(0.6, rel=0.01) and row["flatness"] == pytest.approx(1.0, abs=0.01)
    assert row["krumbein_sphericity"] == pytest.approx(1 / (np.pi * np.sqrt(3) / 2), abs=0.04)
    assert row["angularity_factor_pct"] > 15 and row["roundness"] < 0.2


def test_ellipsoid_volume_area_and_axes():
    a, b, c = 40, 25, 15
    row = described("ellipsoid").row
    h = 0.01
    assert row["volume_mm3"] == pytest.approx(4 / 3 * np.pi * a * b * c * h ** 3, rel=0.005)
    assert row["surface_area_mm2"] == pytest.approx(ellipsoid_area(a, b, c) * h * h, rel=0.01)
    assert row["length_mm"] == pytest.approx(2 * a * h, rel=0.02)
    assert row["width_mm"] == pytest.approx(2 * b * h, rel=0.03)
    assert row["thickness_mm"] == pytest.approx(2 * c * h, rel=0.05)
    p, q = c / b, b / a
    assert row["flatness"] == pytest.approx(p, abs=0.02) and row["elongation"] == pytest.approx(q, abs=0.02)
    assert row["lees_shape_factor"] == pytest.approx(p / q, abs=0.04)
    assert row["lees_sphericity"] == pytest.approx(shape3d.lees_sphericity(p, q), abs=0.01)
    # Krumbein's intercept sphericity (b c / a^2)^(1/3) and the dissertation's volume ratio b c / a^2 (the
    # circumscribing sphere has radius a): two different numbers for one shape
    assert row["intercept_sphericity"] == pytest.approx((b * c / a ** 2) ** (1 / 3), abs=0.02)
    assert row["krumbein_sphericity"] == pytest.approx(b * c / a ** 2, abs=0.02)
    assert row["convexity"] == pytest.approx(1.0, abs=0.01)
    # the three principal views are ellipses of axis ratios a/b, a/c, b/c
    ratios = sorted(v["aspect_ratio"] for v in described("ellipsoid").views)
    assert ratios == pytest.approx(sorted([a / b, a / c, b / c]), rel=0.03)


def test_ellipsoid_harmonics_match_the_analytic_surface():
    a, b, c = 40, 25, 15
    description = described("ellipsoid")
    directions = np.asarray(trimesh.creation.icosphere(subdivisions=5).vertices)
    r = 1 / np.sqrt((directions[:, 0] / a) ** 2 + (directions[:, 1] / b) ** 2 + (directions[:, 2] / c) ** 2)
    exact = fit_harmonics(directions * r[:, None] * 0.01, 20)
    fitted = description.harmonics
    a00 = exact.coefficients[(0, 0)].real
    assert fitted.coefficients[(0, 0)].real == pytest.approx(a00, rel=0.01)
    for key in ((2, 0), (2, 2), (4, 0), (4, 2), (4, 4)):  # the principal frame is the array's, up to signs
        assert abs(abs(fitted.coefficients[key]) - abs(exact.coefficients[key])) < 0.01 * a00, key
    assert description.row["sh_energy_2"] == pytest.approx(exact.degree_spectrum()[2], rel=0.05)


def test_spherical_harmonic_fit_recovers_exact_coefficients():
    rng = np.random.default_rng(0)
    coefficients = {(0, 0): 10.0 + 0j}
    for n in range(1, 7):
        coefficients[(n, 0)] = complex(rng.normal(0, 0.3), 0)
        for m in range(1, n + 1):
            value = complex(*rng.normal(0, 0.3, 2))
            coefficients[(n, m)], coefficients[(n, -m)] = value, (-1) ** m * np.conj(value)
    directions = rng.normal(size=(4000, 3))
    directions /= np.linalg.norm(directions, axis=1)[:, None]
    theta = np.arccos(directions[:, 2])
    phi = np.mod(np.arctan2(directions[:, 1], directions[:, 0]), 2 * np.pi)
    points = directions * sh_radius(coefficients, theta, phi)[:, None]
    fit = fit_harmonics(points, 6)
    assert max(abs(fit.coefficients[k] - v) for k, v in coefficients.items()) < 1e-9
    assert fit.rms_error < 1e-9
    vertices, faces = reconstruction_mesh(fit.coefficients)
    assert trimesh.Trimesh(vertices, faces).is_watertight


def test_sh_radius_is_right_at_the_poles():
    from scipy.special import sph_harm_y_all

    coefficients = read_anm(vcctl_files()[1])
    theta, phi = np.array([0.0, np.pi, 1.0]), np.array([0.3, 2.0, 4.0])
    harmonics = sph_harm_y_all(30, 30, theta, phi)
    reference = sum(a * harmonics[n, m % 61] for (n, m), a in coefficients.items()).real
    assert sh_radius(coefficients, theta, phi) == pytest.approx(reference, rel=1e-6)


def test_real_grains_round_trip_through_voxels():
    """VCCTL grains voxelised 100 across and re-expanded give back their low-degree coefficients."""
    for path in vcctl_files()[:3]:
        grain = grain_from_sh(path, voxels_across=100)
        vertices, _ = shape3d.surface_mesh(grain.mask)
        fit = fit_harmonics((vertices - grain.centre_vox) * grain.voxel_size_mm, 12)
        a00 = abs(grain.coefficients[(0, 0)])
        worst = max(abs(fit.coefficients[(n, m)] - grain.coefficients[(n, m)]) / a00
                    for n in range(5) for m in range(-n, n + 1))
        assert worst < 0.006, path.name


def test_a_c_shaped_grain_is_flagged_not_expanded():
    grid = np.indices((56, 56, 24)) - np.array([28, 28, 12])[:, None, None, None]
    shell = (np.hypot(grid[0], grid[1]) > 8) & (np.hypot(grid[0], grid[1]) < 20) & (np.abs(grid[2]) < 6)
    c_shape = shell & ~((grid[0] > 0) & (np.abs(grid[1]) < 5))  # a thick ring with a gap: centroid in the hole
    row = describe_grain3d(grain_from_voxels(c_shape, 0.01)).row
    assert not row["star_shaped"] and row["star_violation_fraction"] > 0.1
    assert np.isnan(row["sh_rms_error_rel"]) and np.isnan(row["sh_mean_radius_mm"])
    assert row["convexity"] < 0.8


def test_every_column_is_filled():
    description = described("sphere")
    assert list(description.row) == list(COLUMNS_3D)
    # sh_source_degree is empty by design for grains that do not come from a coefficient file
    numbers = [v for k, v in description.row.items() if k not in ("source", "sh_source_degree")]
    assert all(np.isfinite(float(v)) for v in numbers)
    assert description.row["sh_source_degree"] is None


# ---- CT stacks ----------------------------------------------------------------------------------------------------


def ct_volume(seed=0):
    """Two touching balls, a separate one, one cut by the border and a speck, grey levels with noise."""
    rng = np.random.default_rng(seed)
    shape = (70, 110, 90)
    grid = np.indices(shape).astype(float)

    def ball_at(centre, radius):
        return sum((grid[k] - centre[k]) ** 2 for k in range(3)) < radius ** 2

    mask = ball_at((35, 30, 30), 14) | ball_at((35, 54, 30), 14) | ball_at((35, 75, 65), 12)
    mask |= ball_at((35, 105, 20), 10)  # cut by the border
    mask[58:62, 5:9, 80:84] = True  # 64 voxels
    return np.where(mask, 180.0, 60.0) + rng.normal(0, 10, shape)


def test_ct_segmentation_splits_touching_grains_and_reports_the_rest():
    result = segment_volume(ct_volume(), 0.005, source="ct")
    assert len(result.grains) == 3 and result.split == 1
    assert sorted(s.reason for s in result.skipped) == ["fewer than 100 voxels", "touches the volume border"]
    volumes = sorted(g.voxel_count for g in result.grains)
    assert volumes[0] == pytest.approx(4 / 3 * np.pi * 12 ** 3, rel=0.05)
    assert volumes[1] + volumes[2] == pytest.approx(2 * 4 / 3 * np.pi * 14 ** 3, rel=0.06)
    assert abs(volumes[1] - volumes[2]) < 0.1 * volumes[1]
    unsplit = segment_volume(ct_volume(), 0.005, split=False)
    assert len(unsplit.grains) == 2


def test_ct_stack_files(tmp_path):
    volume = np.clip(ct_volume(), 0, 255).astype(np.uint8)
    tifffile.imwrite(tmp_path / "stack.tif", volume)
    assert len(grains_from_ct(tmp_path / "stack.tif", 0.005).grains) == 3
    folder = tmp_path / "slices"
    folder.mkdir()
    for k, plane in enumerate(volume):
        tifffile.imwrite(folder / f"slice{k:03d}.tif", plane)
    assert read_ct_stack(folder).shape == volume.shape
    assert len(grains_from_ct(folder, 0.005).grains) == 3
    (folder / "slice999.tif").write_bytes(b"garbage")
    with pytest.raises(InputError, match="slices"):
        read_ct_stack(folder)
    with pytest.raises(InputError, match="does not exist"):
        read_ct_stack(tmp_path / "nope.tif")


# ---- meshes -------------------------------------------------------------------------------------------------------


def test_mesh_voxelisation_is_unbiased():
    sphere = trimesh.creation.icosphere(subdivisions=5, radius=1.0)
    mask, _ = voxelize_mesh(sphere.vertices, sphere.faces, 1 / 30)
    assert mask.sum() / 30 ** 3 == pytest.approx(sphere.volume, rel=0.005)


def test_mesh_files(tmp_path):
    box = trimesh.creation.box(extents=(0.6, 0.6, 0.6))
    box = box.subdivide().subdivide()
    path = tmp_path / "cube.stl"
    box.export(path)
    grain = grain_from_mesh(path, voxel_size_mm=0.01)
    assert grain.voxel_count == pytest.approx(60 ** 3, rel=0.01)
    ellipsoid_mesh = trimesh.creation.icosphere(subdivisions=4)
    ellipsoid_mesh.apply_scale((0.4, 0.25, 0.15))
    ellipsoid_mesh.export(tmp_path / "e.ply")
    grain = grain_from_mesh(tmp_path / "e.ply", voxels_across=60)
    d_eq = 2 * np.cbrt(0.4 * 0.25 * 0.15)
    assert grain.voxel_size_mm == pytest.approx(d_eq / 60, rel=0.01)
    assert grain.voxel_count * grain.voxel_size_mm ** 3 == pytest.approx(ellipsoid_mesh.volume, rel=0.01)
    grain = grain_from_mesh(tmp_path / "e.ply", voxels_across=40, units_mm=0.001)  # the mesh in micrometres
    assert grain.voxel_size_mm == pytest.approx(d_eq / 40 * 0.001, rel=0.01)


def test_broken_meshes_are_refused_or_repaired(tmp_path):
    sphere = trimesh.creation.icosphere(subdivisions=3)
    holed = trimesh.Trimesh(sphere.vertices, sphere.faces[1:], process=False)
    path = tmp_path / "holed.stl"
    holed.export(path)
    with pytest.raises(InputError, match="not watertight.*repair"):
        grain_from_mesh(path)
    grain = grain_from_mesh(path, repair=True, voxels_across=30)
    assert grain.voxel_count > 0.9 * 4 / 3 * np.pi * 15 ** 3
    junk = tmp_path / "junk.stl"
    junk.write_bytes(b"solid nothing\nendsolid\n")
    with pytest.raises(InputError, match="junk.stl"):
        grain_from_mesh(junk)
    two = trimesh.util.concatenate([sphere, sphere.copy().apply_translation((5, 0, 0))])
    two.export(tmp_path / "two.stl")
    with pytest.raises(InputError, match="2 separate bodies"):
        grain_from_mesh(tmp_path / "two.stl")


# ---- bad input ----------------------------------------------------------------------------------------------------


def test_bad_volumes_are_refused_with_a_clear_error():
    with pytest.raises(InputError, match="empty"):
        grain_from_voxels(np.zeros((10, 10, 10), bool), 0.01)
    one = np.zeros((10, 10, 10), bool)
    one[5, 5, 5] = True
    with pytest.raises(InputError, match="fewer than 100"):
        grain_from_voxels(one, 0.01)
    plate = np.zeros((40, 40, 10), bool)
    plate[5:35, 5:35, 5] = True
    with pytest.raises(InputError, match="1 voxel thick"):
        grain_from_voxels(plate, 0.01)
    for bad in (0.0, float("nan"), -0.01, 12.0):
        with pytest.raises(InputError, match="voxel size"):
            grain_from_voxels(ball(10), bad)
    with pytest.raises(InputError, match="3D"):
        grain_from_voxels(np.zeros((10, 10), bool), 0.01)
    with pytest.raises(InputError, match="uniform"):
        segment_volume(np.full((10, 10, 10), 3.0), 0.01)
    with pytest.raises(InputError, match="NaN"):
        segment_volume(np.full((10, 10, 10), np.nan), 0.01)
    two = ball(10)
    two = np.concatenate([two, two], axis=0)
    with pytest.raises(InputError, match="2 separate grains"):
        grain_from_voxels(two, 0.01)


def test_bad_coefficient_files(tmp_path):
    text = vcctl_files()[0].read_text().splitlines()
    missing = tmp_path / "missing.dat"
    missing.write_text("\n".join(text[:5] + text[6:]) + "\n")
    with pytest.raises(InputError, match="missing.dat.*lacks"):
        grain_from_sh(missing)
    nan = tmp_path / "nan.dat"
    nan.write_text("\n".join(text[:3] + ["1 1 nan 0.0"] + text[4:]) + "\n")
    with pytest.raises(InputError, match="NaN"):
        grain_from_sh(nan)


def test_coefficients_round_trip_through_text():
    coefficients = read_anm(vcctl_files()[0])
    path_text = format_anm(coefficients)
    back = {}
    for line in path_text.splitlines():
        n, m, re, im = line.split()
        back[(int(n), int(m))] = complex(float(re), float(im))
    assert max(abs(back[k] - v) for k, v in coefficients.items()) < 1e-9 * abs(coefficients[(0, 0)])


# ---- commands -----------------------------------------------------------------------------------------------------


def test_describe_render_and_virtual_sand_commands(tmp_path, capsys):
    npy = tmp_path / "ball.npy"
    np.save(npy, ball(15))
    files = [str(p) for p in vcctl_files()[:2]]
    assert main(["describe", str(npy), "--voxel-size", "0.01", "-o", str(tmp_path / "a"), "--sh-degree", "8"]) == 0
    table = pd.read_csv(tmp_path / "a" / "descriptors.csv")
    assert len(table) == 1 and table["wadell_sphericity"].iloc[0] == pytest.approx(1, abs=0.02)
    assert len(pd.read_csv(tmp_path / "a" / "views.csv")) == 3
    assert main(["describe", *files, "--size-mm", "0.4", "--voxels-across", "50", "-o", str(tmp_path / "b"),
                 "--sh-degree", "10"]) == 0
    assert len(pd.read_csv(tmp_path / "b" / "descriptors.csv")) == 2
    assert main(["describe", str(npy), files[0], "--voxel-size", "0.01", "-o", str(tmp_path / "c")]) == 0
    assert main(["render", files[0], "--voxels-across", "50", "--sh-degree", "10", "-o",
                 str(tmp_path / "g.png")]) == 0
    assert (tmp_path / "g.png").read_bytes()[:4] == b"\x89PNG"
    capsys.readouterr()
    assert main(["describe", str(npy), "-o", str(tmp_path / "d")]) == 1
    assert "voxel size" in capsys.readouterr().err
    assert main(["virtual-sand", *files, "--count", "2", "--degree", "8", "--voxels-across", "30", "-o",
                 str(tmp_path / "v")]) == 0
    made = sorted((tmp_path / "v").iterdir())
    assert [p.suffix for p in made] == [".dat", ".npy", ".stl"] * 2
    assert trimesh.load(made[2]).is_watertight
    assert read_anm(made[0])[(0, 0)].real > 0


def test_virtual_sand_matches_the_real_grains_descriptors():
    """Twelve virtual grains from the real ones shipped with odec: sphericity, flatness and elongation means within
    the real sample's spread (one standard deviation)."""
    from odec.grains.virtual import ShapeModel, degree_spectrum, virtual_grains

    real = [read_anm(p) for p in vcctl_files()]
    model = ShapeModel.from_coefficients(real, degree=12)
    virtual = virtual_grains(model, 12, seed=1)
    assert virtual_grains(model, 2, seed=1)[1][(3, 1)] == virtual[1][(3, 1)]  # seeded

    def descriptors(sets):
        rows = [describe_grain3d(grain_from_sh(c, voxels_across=40, size_mm=0.4), sh_degree=4).row for c in sets]
        return pd.DataFrame(rows)[["wadell_sphericity", "flatness", "elongation"]]

    real_table, virtual_table = descriptors(real), descriptors(virtual)
    for column in real_table:
        spread = real_table[column].std()
        assert abs(virtual_table[column].mean() - real_table[column].mean()) <= spread, column
    spectra = np.array([degree_spectrum(c, 12) for c in virtual])
    for n in range(2, 6):  # the degree spectrum stays within the real grains' spread
        assert abs(spectra[:, n].mean() - model.spectrum_mean[n]) <= 2 * model.spectrum_std[n], n


def test_clump_command_takes_meshes_and_images(tmp_path, capsys):
    import imageio.v3 as iio

    sphere = trimesh.creation.icosphere(subdivisions=3)
    sphere.apply_scale((0.3, 0.2, 0.15))
    sphere.export(tmp_path / "grain.stl")
    assert main(["clump", str(tmp_path / "grain.stl"), "--voxels-across", "30", "-o", str(tmp_path / "c3")]) == 0
    assert (tmp_path / "c3.multisphere").exists()
    image = np.full((80, 80), 30, np.uint8)
    image[20:60, 25:55] = 220
    iio.imwrite(tmp_path / "grain.png", image)
    assert main(["clump", str(tmp_path / "grain.png"), "--voxel-size", "0.01", "-o", str(tmp_path / "c2")]) == 0
    image[65:75, 5:15] = 220  # a second grain
    iio.imwrite(tmp_path / "two.png", image)
    capsys.readouterr()
    assert main(["clump", str(tmp_path / "two.png"), "--voxel-size", "0.01", "-o", str(tmp_path / "c4")]) == 1
    assert "holds 2 grains" in capsys.readouterr().err
