"""2D descriptors against shapes with known answers (issue 3)."""

import numpy as np
import pytest
from skimage import draw

from odec.descriptors import fourier, shape2d
from odec.descriptors.describe import COLUMNS_2D, describe_grain2d
from odec.geometry.outline import polygon_area, polygon_perimeter, trace_outline
from odec.errors import InputError
from odec.grains.grain2d import grain_from_mask, grain_from_outline


def disc_mask(radius, centre_offset=(0.3, -0.2)):
    n = 2 * radius + 12
    mask = np.zeros((n, n), bool)
    rr, cc = draw.disk((n / 2 + centre_offset[0], n / 2 + centre_offset[1]), radius)
    mask[rr, cc] = True
    return mask


def ellipse_outline(a, b, points=4000, rotation=0.0):
    t = np.linspace(0, 2 * np.pi, points, endpoint=False)
    x, y = a * np.cos(t), b * np.sin(t)
    c, s = np.cos(rotation), np.sin(rotation)
    return c * x - s * y, s * x + c * y


def rounded_square(side, corner_radius, points=4000):
    h = side / 2 - corner_radius
    arcs = []
    for cx, cy, start in [(h, h, 0), (-h, h, np.pi / 2), (-h, -h, np.pi), (h, -h, 1.5 * np.pi)]:
        t = np.linspace(start, start + np.pi / 2, points // 4, endpoint=False)
        arcs.append(np.column_stack([cx + corner_radius * np.cos(t), cy + corner_radius * np.sin(t)]))
    p = np.vstack(arcs)
    return p[:, 0], p[:, 1]


def koch_snowflake(level):
    p = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, -np.sqrt(3) / 2]])
    rot = np.array([[0.5, -np.sqrt(3) / 2], [np.sqrt(3) / 2, 0.5]])
    for _ in range(level):
        a, d = p, np.roll(p, -1, axis=0) - p
        p1, p3 = a + d / 3, a + 2 * d / 3
        p = np.stack([a, p1, p1 + (d / 3) @ rot.T, p3], axis=1).reshape(-1, 2)
    return p


def ramanujan_perimeter(a, b):
    h = ((a - b) / (a + b)) ** 2
    return np.pi * (a + b) * (1 + 3 * h / (10 + np.sqrt(4 - 3 * h)))


# ---- circles ---------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("radius, sf_noise, af_noise", [(20, 8.0, 3.0), (60, 3.0, 0.5)])
def test_disc_mask_reads_as_a_circle(radius, sf_noise, af_noise):
    row = describe_grain2d(grain_from_mask(disc_mask(radius), 0.01)).row
    assert row["circularity"] == pytest.approx(1.0, abs=0.02)
    assert row["aspect_ratio"] == pytest.approx(1.0, abs=0.01)
    assert row["elongation"] == pytest.approx(1.0, abs=0.02)
    assert row["roundness"] == 1.0 and row["corners"] == 0
    assert row["roughness"] == pytest.approx(1.0, abs=0.01)
    for harmonic in ("circularity_h1", "elongation_h2", "triangularity_h3", "squareness_h4"):
        assert row[harmonic] < 0.005
    # the 48-side equivalent polygon of a small disc has sides of a few pixels, whose directions carry pixel noise
    assert row["shape_factor_pct"] < sf_noise and row["angularity_factor_pct"] < af_noise
    assert row["fractal_dimension"] == pytest.approx(1.0, abs=0.02)
    assert row["surface_texture_pct"] < 0.5
    assert row["equivalent_diameter_mm"] == pytest.approx(2 * radius * 0.01, rel=0.01)
    assert row["inscribed_diameter_mm"] == pytest.approx(2 * radius * 0.01, rel=0.05)
    assert not row["reentrant"]


def test_perimeter_of_pixel_staircases_is_not_overestimated():
    for radius in (15, 50, 100):
        outline = trace_outline(disc_mask(radius))
        assert polygon_perimeter(outline) / (2 * np.pi * radius) == pytest.approx(1.0, abs=0.008)
    for angle in (0, 10, 22.5, 45):
        a = np.radians(angle)
        corners = np.array([[-80, -80], [80, -80], [80, 80], [-80, 80]]) @ np.array(
            [[np.cos(a), np.sin(a)], [-np.sin(a), np.cos(a)]]) + 130
        mask = np.zeros((260, 260), bool)
        rr, cc = draw.polygon(corners[:, 1], corners[:, 0], mask.shape)
        mask[rr, cc] = True
        assert polygon_perimeter(trace_outline(mask)) / 640 == pytest.approx(1.0, abs=0.01)


def test_outline_goes_round_the_whole_grain_across_a_one_pixel_neck():
    # two blobs joined by a row one pixel thick: the blur alone would cut the neck and trace one blob only
    # (found by the property test: circularity 2.1)
    mask = np.zeros((16, 16), bool)
    mask[6, 4:6] = mask[6, 9:12] = True
    mask[7:9, 2:6] = mask[7:9, 9:14] = True
    mask[9, 4:12] = True
    outline = trace_outline(mask)
    assert polygon_area(outline) == pytest.approx(mask.sum(), rel=0.15)
    assert outline[:, 0].min() < 3 and outline[:, 0].max() > 12  # both blobs
    assert 4 * np.pi * polygon_area(outline) / polygon_perimeter(outline) ** 2 < 1.0


# ---- ellipses --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("ratio", [1.5, 2.0, 3.0])
def test_ellipse_outline_axis_ratios_and_circularity(ratio):
    a, b = 1.0, 1.0 / ratio
    x, y = ellipse_outline(a, b, rotation=0.4)
    row = describe_grain2d(grain_from_outline(x, y, 0.005)).row
    assert row["aspect_ratio"] == pytest.approx(ratio, rel=1e-3)
    assert row["elongation"] == pytest.approx(ratio, rel=2e-3)
    assert row["feret_max_mm"] == pytest.approx(2 * a, rel=1e-4)
    assert row["feret_min_mm"] == pytest.approx(2 * b, rel=1e-3)
    expected = 4 * np.pi * np.pi * a * b / ramanujan_perimeter(a, b) ** 2
    assert row["circularity"] == pytest.approx(expected, rel=1e-3)


def test_ellipse_radius_harmonics_match_the_analytic_signature():
    a, b = 1.0, 0.5
    x, y = ellipse_outline(a, b, points=20000)
    theta = 2 * np.pi * np.arange(256) / 256
    analytic = a * b / np.sqrt((b * np.cos(theta)) ** 2 + (a * np.sin(theta)) ** 2)
    r0, amplitudes = fourier.radius_fourier(analytic)
    row = describe_grain2d(grain_from_outline(x, y, 0.005)).row
    assert row["fourier_r0_mm"] == pytest.approx(r0, rel=1e-4)
    assert row["elongation_h2"] == pytest.approx(amplitudes[1] / r0, rel=1e-3)
    assert row["squareness_h4"] == pytest.approx(amplitudes[3] / r0, rel=1e-2)
    assert row["circularity_h1"] < 1e-4 and row["triangularity_h3"] < 1e-4


def test_ellipse_mask_matches_its_outline():
    mask = np.zeros((240, 240), bool)
    rr, cc = draw.ellipse(120, 120, 100, 50, rotation=0.3)
    mask[rr, cc] = True
    row = describe_grain2d(grain_from_mask(mask, 0.01)).row
    assert row["aspect_ratio"] == pytest.approx(2.0, rel=0.01)
    assert row["elongation"] == pytest.approx(2.0, rel=0.01)
    assert row["circularity"] == pytest.approx(4 * np.pi ** 2 * 100 * 50 / ramanujan_perimeter(100, 50) ** 2,
                                              abs=0.015)


# ---- polygons --------------------------------------------------------------------------------------------------


def test_square_and_triangle_harmonics_and_sukumaran_factors():
    square = describe_grain2d(grain_from_outline([0, 2, 2, 0], [0, 0, 2, 2], 0.01)).row
    triangle = describe_grain2d(grain_from_outline([0, 2, 1], [0, 0, np.sqrt(3)], 0.01)).row
    assert square["squareness_h4"] > 10 * max(square["circularity_h1"], square["elongation_h2"],
                                              square["triangularity_h3"])
    assert triangle["triangularity_h3"] > 10 * max(triangle["circularity_h1"], triangle["elongation_h2"],
                                                   triangle["squareness_h4"])
    assert square["circularity"] == pytest.approx(np.pi / 4, rel=1e-6)
    assert triangle["circularity"] == pytest.approx(np.pi / (3 * np.sqrt(3)), rel=1e-6)
    assert square["cfd_m3"] > 10 * max(square["cfd_m1"], square["cfd_m2"])
    assert triangle["cfd_m2"] > 10 * max(triangle["cfd_m1"], triangle["cfd_m3"])
    # Equation 2.3 with N = 48 and the corners on polygon vertices: sum (beta - 180)^2 = k (360 / k)^2
    base = 360 ** 2 / 48
    for row, corners in ((square, 4), (triangle, 3)):
        expected = (corners * (360 / corners) ** 2 - base) / (3 * 180 ** 2 - base) * 100
        assert row["angularity_factor_pct"] == pytest.approx(expected, rel=1e-6)
    # Equation 2.2: the turning function of a k-gon against the circle's is a saw of amplitude 180/k degrees
    assert square["shape_factor_pct"] == pytest.approx(50.0, rel=1e-6)
    assert triangle["shape_factor_pct"] == pytest.approx(100 * 2 / 3, rel=1e-6)
    # perpendicular chords are taken at 128 resampled outline points, which cut sharp corners slightly
    assert triangle["elongation"] == pytest.approx(2 / np.sqrt(3), rel=0.01)
    assert square["elongation"] == pytest.approx(1.0, abs=1e-3)


@pytest.mark.parametrize("ratio", [0.2, 0.5])
def test_rounded_square_roundness_is_corner_over_inscribed_radius(ratio):
    x, y = rounded_square(2.0, ratio * 1.0)
    exact = describe_grain2d(grain_from_outline(x, y, 0.01)).row
    pixels = describe_grain2d(grain_from_mask(grain_from_outline(x, y, 0.01).mask, 0.01)).row
    for row in (exact, pixels):
        assert row["corners"] == 4
        assert row["roundness"] == pytest.approx(ratio, abs=0.04)


def test_roundness_falls_with_sharper_corners():
    values = [describe_grain2d(grain_from_outline(*rounded_square(2.0, r), 0.01)).row["roundness"]
              for r in (0.7, 0.4, 0.15)]
    assert values[0] > values[1] > values[2]


def test_koch_snowflake_fractal_dimension():
    p = koch_snowflake(7) * 400  # side 400 pixels at pixel size 1
    grain = grain_from_outline(p[:, 0], p[:, 1], 1.0)
    segment = 400 / 3 ** 7
    result = shape2d.fractal_dimension(grain.outline_px, steps=np.geomspace(3 * segment, 400 / 27, 10))
    assert result["fd"] == pytest.approx(np.log(4) / np.log(3), abs=0.02)


def test_fractal_dimension_of_a_smooth_outline_is_one():
    x, y = ellipse_outline(1.0, 0.6)
    row = describe_grain2d(grain_from_outline(x, y, 0.005)).row
    assert row["fractal_dimension"] == pytest.approx(1.0, abs=0.01)
    assert 0 < row["fractal_break_ratio"] < 1


def test_erosion_dilation_texture_sees_one_pixel_teeth():
    square = np.zeros((80, 80), bool)
    square[10:70, 10:70] = True
    # one erosion and one dilation with the 3 x 3 cross remove only the four corner pixels of a square
    assert shape2d.erosion_dilation_texture(square) == pytest.approx(100 * 4 / 3600)
    toothed = square.copy()
    toothed[8:10, 13:67:3] = True  # a comb of teeth 1 pixel wide and 2 tall: each loses its tip
    teeth = len(range(13, 67, 3))
    assert shape2d.erosion_dilation_texture(toothed) == pytest.approx(100 * (4 + teeth) / toothed.sum())


def test_texture_line_recovers_a_power_law():
    n = np.arange(1, 129)
    amplitudes = 10 ** -1.5 * n ** -1.8
    slope, intercept = fourier.texture_line(amplitudes)
    assert slope == pytest.approx(-1.8) and intercept == pytest.approx(-1.5)
    assert np.isnan(fourier.texture_line(np.zeros(128))[0])


def test_radius_fourier_of_a_pure_harmonic():
    theta = 2 * np.pi * np.arange(256) / 256
    r0, amplitudes = fourier.radius_fourier(10 + 0.7 * np.cos(3 * theta + 0.4))
    assert r0 == pytest.approx(10)
    assert amplitudes[2] == pytest.approx(0.7)
    assert np.delete(amplitudes, 2).max() < 1e-12


# ---- re-entrant outlines ---------------------------------------------------------------------------------------


def test_reentrant_outline_uses_the_outermost_crossing():
    # a disc with a slanted slit: rays between -1.0 and -0.2 rad cross the arc and both sides of the slit
    t = np.linspace(0, 2 * np.pi - 0.2, 1500)
    arc = np.column_stack([np.cos(t), np.sin(t)])
    tip = 0.6 * np.array([[np.cos(-1.0), np.sin(-1.0)]])
    outline = np.vstack([arc, tip])
    signature = fourier.radius_signature(outline)
    assert signature.reentrant and signature.max_crossings == 3
    directions = np.column_stack([np.cos(signature.theta), np.sin(signature.theta)])
    ends = signature.centre + signature.radius[:, None] * directions
    assert np.allclose(np.hypot(ends[:, 0], ends[:, 1])[signature.theta < 2 * np.pi - 0.2], 1.0, atol=1e-3)
    row = describe_grain2d(grain_from_outline(outline[:, 0], outline[:, 1], 0.005)).row
    assert row["reentrant"]


def test_centroid_outside_the_grain_is_refused():
    t = np.linspace(0.3, 2 * np.pi - 0.3, 400)
    outer = np.column_stack([np.cos(t), np.sin(t)])
    inner = np.column_stack([0.8 * np.cos(t[::-1]), 0.8 * np.sin(t[::-1])])
    ring = np.vstack([outer, inner])  # a thin C: its centroid lies in the gap
    with pytest.raises(InputError, match="centroid lies outside"):
        fourier.radius_signature(ring)
    with pytest.raises(InputError, match="crescent.*centroid lies outside"):
        describe_grain2d(grain_from_outline(ring[:, 0], ring[:, 1], 0.005, source="crescent"))


# ---- invariances -----------------------------------------------------------------------------------------------


def test_rotation_and_scale_invariance():
    mask = np.zeros((200, 260), bool)
    rr, cc = draw.polygon([30, 40, 120, 170, 150, 60], [40, 200, 230, 150, 60, 20], mask.shape)
    mask[rr, cc] = True
    base = describe_grain2d(grain_from_mask(mask, 0.01)).row
    turned = describe_grain2d(grain_from_mask(np.rot90(mask), 0.01)).row
    scaled = describe_grain2d(grain_from_mask(mask, 0.02)).row
    for key in ("aspect_ratio", "elongation", "circularity", "elongation_h2", "squareness_h4", "shape_factor_pct",
                "roundness", "fractal_dimension", "cfd_m1"):
        assert turned[key] == pytest.approx(base[key], rel=0.03, abs=0.005), key
        assert scaled[key] == pytest.approx(base[key], rel=1e-9), key
    assert scaled["area_mm2"] == pytest.approx(4 * base["area_mm2"])
    assert scaled["feret_max_mm"] == pytest.approx(2 * base["feret_max_mm"])


def test_every_column_is_filled_and_documented():
    description = describe_grain2d(grain_from_mask(disc_mask(30), 0.01, source="disc"))
    assert list(description.row) == list(COLUMNS_2D)
    numbers = [v for k, v in description.row.items() if k not in ("source", "texture_slope", "texture_intercept")]
    assert all(np.isfinite(float(v)) for v in numbers)
    assert description.amplitudes.shape == (128,)


def test_outline_rasterisation_matches_pixel_centres():
    x, y = ellipse_outline(30.0, 12.0, points=500, rotation=0.5)
    grain = grain_from_outline(x, y, 1.0)
    # pixel centres inside the ellipse, by the ellipse equation
    rows, cols = np.indices(grain.mask.shape)
    x0, y0 = grain.origin[1], grain.origin[0]
    u, v = cols + x0, rows + y0
    c, s = np.cos(-0.5), np.sin(-0.5)
    inside = ((c * u - s * v) / 30.0) ** 2 + ((s * u + c * v) / 12.0) ** 2 < 1
    assert np.sum(grain.mask != inside) <= 0.01 * inside.sum()  # only pixels the 500-gon cuts differently


def test_polygon_helpers():
    square = np.array([[0, 0], [2, 0], [2, 2], [0, 2]], float)
    assert polygon_area(square) == 4 and polygon_area(square[::-1]) == -4
    assert polygon_perimeter(square) == 8
