"""Strategies and checks shared by the property tests (test_properties.py), the corruption tests
(test_corruption.py) and the figures script (benchmarks/robustness_figures.py).

Every check calls public odec functions through :func:`guarded`: odec's own error (OdecError) is a refusal, any other
exception a :class:`Crash`. A returned result must keep its invariants (assertions).
"""

import math
import os
from pathlib import Path

import numpy as np
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from odec.errors import InputError, OdecError, ParseError

REFUSED = object()
HOSTILE_CHARACTERS = "\n\r\t\x00\x1b$&;|`'\"\\/.*{}()<>#%!~ =,é中🙂"
HOSTILE_WORDS = ["..", "../x", "../../etc/passwd", "/tmp/x", "${x}", "$(rm -rf /)", "a\nprint \"x\"", "x;y", "`id`",
                 "a'b", 'a"b', "CON", " lead", "trail ", "", ".", "#", "%s", "\u202e", "a" * 200]


class Crash(AssertionError):
    """A public function raised something other than odec's own error."""


class WrongError(Crash):
    """A public function raised one of odec's errors, but not the one it documents (e.g. InputError from a parser)."""


def guarded(func, *args, expected=OdecError, **kwargs):
    """``func(*args)``; REFUSED when it raises ``expected``; :class:`Crash` on any other exception."""
    try:
        return func(*args, **kwargs)
    except expected:
        return REFUSED
    except OdecError as error:
        raise WrongError(f"{func.__name__} raised {type(error).__name__} (expected {expected.__name__}): "
                         f"{error}") from error
    except Exception as error:  # noqa: BLE001 - the point of the harness
        raise Crash(f"{func.__name__} crashed with {type(error).__name__}: {error}") from error


# -- strategies --------------------------------------------------------------------------------------------------

@st.composite
def _blob(draw, ndim):
    n = draw(st.integers(4, 28) if ndim == 2 else st.integers(7, 16))
    axes = [draw(st.floats(0.5 if ndim == 2 else 2.5, n / 2)) for _ in range(ndim)]
    grid = np.indices((n + 4,) * ndim).astype(float) - (n + 3) / 2
    inside = sum((g / a) ** 2 for g, a in zip(grid, axes)) <= 1.0
    if draw(st.booleans()):  # a bite out of it
        k = draw(st.integers(0, n))
        inside[tuple(slice(k, k + 3) for _ in range(ndim))] = False
    return inside


@st.composite
def _special_2d(draw):
    kind = draw(st.sampled_from(["empty", "pixel", "line", "ring", "many", "aspect", "full", "checker", "cross"]))
    n = draw(st.integers(8, 40))
    mask = np.zeros((n, n), dtype=bool)
    if kind == "pixel":
        mask[n // 2, n // 2] = True
    elif kind == "line":
        mask[n // 2, 2:n - 2] = True
    elif kind == "ring":
        yy, xx = np.indices(mask.shape) - n / 2
        r = np.hypot(yy, xx)
        mask = (r < n / 2 - 2) & (r > n / 2 - 5)
    elif kind == "many":
        for k in range(draw(st.integers(2, 5))):
            mask[2 + 6 * (k % 3):6 + 6 * (k % 3), 2 + 6 * (k // 3):6 + 6 * (k // 3)] = True
    elif kind == "aspect":
        mask = np.zeros((5, draw(st.integers(60, 400))), dtype=bool)
        mask[1:4, 1:-1] = True
    elif kind == "full":
        mask[:] = True
    elif kind == "checker":
        mask[::2, ::2] = True
    elif kind == "cross":
        mask[n // 2 - 1:n // 2 + 2, 2:-2] = True
        mask[2:-2, n // 2 - 1:n // 2 + 2] = True
    return mask


def masks_2d():
    random = arrays(np.bool_, st.tuples(st.integers(1, 30), st.integers(1, 30)))
    return st.one_of(random, _blob(2), _special_2d())


@st.composite
def _special_3d(draw):
    kind = draw(st.sampled_from(["empty", "voxel", "plate", "rod", "two", "shell"]))
    n = draw(st.integers(8, 18))
    mask = np.zeros((n, n, n), dtype=bool)
    if kind == "voxel":
        mask[n // 2, n // 2, n // 2] = True
    elif kind == "plate":
        mask[n // 2, 2:-2, 2:-2] = True
    elif kind == "rod":
        mask[n // 2 - 1:n // 2 + 1, n // 2 - 1:n // 2 + 1, 2:-2] = True
    elif kind == "two":
        mask[2:6, 2:6, 2:6] = True
        mask[n - 6:n - 2, n - 6:n - 2, n - 6:n - 2] = True
    elif kind == "shell":
        r = np.linalg.norm(np.indices(mask.shape) - (n - 1) / 2, axis=0)
        mask = (r < n / 2 - 1) & (r > n / 2 - 3)
    return mask


def masks_3d():
    random = arrays(np.bool_, st.tuples(st.integers(1, 10), st.integers(1, 10), st.integers(1, 10)))
    return st.one_of(random, _blob(3), _special_3d())


@st.composite
def outlines(draw):
    n = draw(st.integers(0, 80))
    kind = draw(st.sampled_from(["star", "random", "degenerate"]))
    if kind == "star":  # star-shaped about the origin: a grain outline with any roughness
        n = max(n, 3)
        jitter = np.asarray(draw(st.lists(st.floats(0, 0.9), min_size=n, max_size=n)))
        theta = 2 * math.pi * (np.arange(n) + jitter) / n
        radius = np.asarray(draw(st.lists(st.floats(0.2, 1.0), min_size=n, max_size=n)))
        return radius * np.cos(theta), radius * np.sin(theta)
    if kind == "random":
        values = st.one_of(st.floats(-1.0, 1.0), st.sampled_from([math.nan, math.inf, -math.inf]))
        return (np.asarray(draw(st.lists(values, min_size=n, max_size=n))),
                np.asarray(draw(st.lists(values, min_size=n, max_size=n))))
    x = np.full(n, 0.2)
    return x, np.linspace(0, 1, n)  # every point on one line


def clump_texts():
    number = st.one_of(st.floats(allow_nan=True, allow_infinity=True).map(repr), st.integers().map(str),
                       st.sampled_from(["nan", "inf", "-0", "1e999", "x", "", "1,5", "0x10"]))
    line = st.lists(number, min_size=0, max_size=6).map(" ".join)
    comment = st.text(alphabet=HOSTILE_CHARACTERS + "abc123", max_size=12).map(lambda t: "# " + t)
    sphere = st.tuples(st.floats(-2, 2), st.floats(-2, 2), st.floats(-2, 2), st.floats(0.01, 1.0)).map(
        lambda v: " ".join(repr(x) for x in v))
    valid = st.lists(st.one_of(sphere, comment), min_size=1, max_size=8).map("\n".join)
    return st.one_of(valid, st.lists(st.one_of(line, comment, sphere), max_size=8).map("\n".join),
                     st.binary(max_size=64).map(lambda b: b.decode("latin-1")))


def sphere_sets():
    sphere = st.tuples(st.floats(-2, 2), st.floats(-2, 2), st.floats(-2, 2), st.floats(0.05, 1.5))
    return st.lists(sphere, min_size=1, max_size=8)


def hostile_text():
    return st.one_of(st.sampled_from(HOSTILE_WORDS),
                     st.text(alphabet=HOSTILE_CHARACTERS + "abcXYZ019-_", min_size=0, max_size=24))


_ANY_VALUE = st.recursive(st.one_of(st.none(), st.booleans(), st.integers(-10 ** 6, 10 ** 6),
                                    st.floats(allow_nan=True, allow_infinity=True), hostile_text()),
                          lambda inner: st.one_of(st.lists(inner, max_size=3),
                                                  st.dictionaries(hostile_text(), inner, max_size=3)),
                          max_leaves=6)


@st.composite
def campaign_dicts(draw):
    """Campaign tables near valid ones, with one or two values replaced by anything."""
    data = {"campaign": {"name": "c1"}, "material": [{"name": "m1", "particles": "spheres"}],
            "grid": {"normal_stress_kpa": [100.0, 200.0], "assemblies": 1},
            "box": {"grains": 64, "length_mm": 1.9, "width_mm": 1.9},
            "gradation": {"d50_mm": 0.375, "cu": 1.2, "classes": 3}}
    paths = [("campaign", "name"), ("campaign", "output"), ("grid", "normal_stress_kpa"), ("grid", "assemblies"),
             ("grid", "dimensions"), ("box", "grains"), ("box", "length_mm"), ("gradation", "cu"),
             ("gradation", "sizes_mm"), ("contact", "friction"), ("contact", "model"), ("execution", "executor"),
             ("execution", "workers"), ("execution", "slurm"), ("numerics", "timestep_fraction"),
             ("material", "name"), ("material", "particles"), ("material", "sample"), ("material", "clump_3d"),
             ("bogus", "key")]
    plausible = st.one_of(st.floats(-1e3, 1e3), st.integers(-5, 5000), st.sampled_from(
        ["spheres", "discs", "hertz", "local", "slurm", "Daytona Beach", "daytona-beach-3d-1", "m2"]),
        st.lists(st.floats(1, 500), min_size=1, max_size=3), st.sampled_from([[2], [3], [2, 3], [4]]))
    for table, key in draw(st.lists(st.sampled_from(paths), min_size=1, max_size=2)):
        value = draw(st.one_of(plausible, _ANY_VALUE))
        if table == "material":
            data["material"][0][key] = value
        else:
            data.setdefault(table, {})[key] = value
    return data


# -- invariants ---------------------------------------------------------------------------------------------------

def check_coverage(value):
    assert 0.0 <= value <= 1.0, f"coverage {value} outside [0, 1]"
    return value


def check_inertia(tensor):
    tensor = np.asarray(tensor, dtype=float)
    assert tensor.shape == (3, 3) and np.all(np.isfinite(tensor)), "inertia tensor not a finite 3 x 3"
    assert np.allclose(tensor, tensor.T, rtol=1e-9, atol=1e-12 * np.abs(tensor).max()), "inertia not symmetric"
    eig = np.linalg.eigvalsh(tensor)
    assert eig.min() > 0, f"inertia not positive definite: {eig}"
    return float(eig.min())


RANGES_2D = {"area_mm2": (0, math.inf), "perimeter_mm": (0, math.inf), "equivalent_diameter_mm": (0, math.inf),
             "aspect_ratio": (1 - 1e-9, math.inf), "elongation": (1 - 1e-9, math.inf), "circularity": (0, 1.2),
             "convexity": (0, 1 + 1e-6), "roundness": (0, 1 + 1e-9), "shape_factor_pct": (0, 400 + 1e-9),
             "circularity_h1": (0, math.inf), "elongation_h2": (0, math.inf), "triangularity_h3": (0, math.inf),
             "squareness_h4": (0, math.inf)}
OPTIONAL_2D = {"fractal_dimension": (0.9, 2.2), "surface_texture_pct": (0, 100 + 1e-9)}


def check_row_2d(row):
    for column, (low, high) in RANGES_2D.items():
        value = float(row[column])
        assert math.isfinite(value) and low < value <= high or (low == 0 and value == 0 and column.endswith(
            ("_h1", "_h2", "_h3", "_h4"))), f"{column} = {value} outside ({low}, {high}]"
    for column, (low, high) in OPTIONAL_2D.items():
        value = float(row[column])
        assert math.isnan(value) or low <= value <= high, f"{column} = {value} outside [{low}, {high}]"
    for column, value in row.items():
        if isinstance(value, float):
            assert not math.isinf(value), f"{column} is infinite"


def _check_described(grain):
    """A loaded 2D grain (or REFUSED) described: the row keeps its ranges, or odec refuses it."""
    from odec.descriptors.describe import describe_grain2d

    if grain is REFUSED:
        return REFUSED
    result = guarded(describe_grain2d, grain, expected=InputError)
    if result is not REFUSED:
        check_row_2d(result.row)
    return result


def check_2d_mask(mask):
    from odec.grains.grain2d import grain_from_mask

    return _check_described(guarded(grain_from_mask, mask, 0.01, expected=InputError))


def _check_clump(mask, dimension):
    from odec.clumps.coverage import odec_clump

    result = guarded(odec_clump, mask, coverage=0.9, max_spheres=40, expected=InputError)
    if result is REFUSED:
        return REFUSED
    check_coverage(result.coverage)
    assert result.n_spheres >= 1 and np.all(result.radii_vox > 0)
    assert result.centres_vox.shape == (result.n_spheres, dimension)
    assert np.all(result.centres_vox >= 0) and np.all(result.centres_vox <= np.asarray(mask.shape) - 1)
    return result


def check_2d_clump(mask):
    return _check_clump(mask, 2)


def check_3d_mask(mask):
    from odec.clumps.mass import union_mass_properties
    from odec.grains.grain3d import grain_from_voxels

    grain = guarded(grain_from_voxels, mask, 0.01, expected=InputError)
    result = _check_clump(mask, 3)
    if result is REFUSED:
        return REFUSED
    props = guarded(union_mass_properties, result.centres_vox, result.radii_vox, expected=InputError)
    if props is not REFUSED:
        check_inertia(props.inertia)
        assert props.volume > 0
    return grain if grain is REFUSED else result


def check_outline(outline):
    from odec.grains.grain2d import grain_from_outline

    x, y = outline
    return _check_described(guarded(grain_from_outline, x, y, 0.02, expected=InputError))


def check_clump_text(text):
    from odec.clumps.io import parse_multisphere

    parsed = guarded(parse_multisphere, text, expected=InputError)
    if parsed is REFUSED:
        return REFUSED
    centres, radii = parsed
    assert centres.shape == (len(radii), 3) and np.all(np.isfinite(centres)) and np.all(radii > 0)
    return check_spheres(np.c_[centres, radii])


def check_spheres(spheres):
    from odec.shear.setup import GrainShape

    spheres = np.asarray(spheres, dtype=float)
    shape = guarded(GrainShape.from_spheres, "s", spheres[:, :3], spheres[:, 3], cells_across=48,
                    expected=InputError)
    if shape is REFUSED:
        return REFUSED
    check_inertia(shape.inertia)
    assert np.all(shape.radii > 0) and np.all(np.isfinite(shape.centres))
    assert abs(shape.volume - math.pi / 6) < 1e-9  # unit equivalent diameter
    return shape


def check_campaign(data, base=None):
    from odec.campaigns.plan import plan_campaign
    from odec.campaigns.spec import _NAME, campaign_from_dict

    base = Path(base or "/nonexistent-odec-campaign-dir")
    campaign = guarded(campaign_from_dict, data, base / "c.toml", expected=InputError)
    if campaign is REFUSED:
        return REFUSED
    assert _NAME.match(campaign.name) and all(_NAME.match(m.name) for m in campaign.materials)
    assert all(s > 0 for s in campaign.normal_stress_kpa) and ".." not in Path(campaign.output).parts
    if all(m.particles for m in campaign.materials):
        runs = guarded(plan_campaign, campaign, expected=InputError)
        if runs is not REFUSED:
            assert len({r.key for r in runs}) == len(runs)
    return campaign


def _files_under(folder):
    return {p.resolve() for p in Path(folder).rglob("*")}


def check_hostile_name(name, folder):
    """A hostile string as a sample name (library, site), a campaign and material name, a multisphere comment and
    a clump file's name: refused, or used without writing outside ``folder`` or adding lines to a script."""
    from odec.clumps.io import format_multisphere, parse_multisphere
    from odec.library.store import ShapeLibrary

    folder = Path(folder).resolve()
    outside_before = set(os.listdir(folder.parent))
    # a multisphere comment never becomes a sphere
    text = format_multisphere([[0.0, 0.0, 0.0], [0.1, 0.0, 0.0]], [0.5, 0.4], comment=name)
    centres, radii = parse_multisphere(text)
    assert len(radii) == 2, f"the comment {name!r} added spheres"
    # a sample name: refused, or a library row and a site that stays in its folder
    with ShapeLibrary(folder / "library.sqlite") as library:
        created = guarded(library.create_sample, name, expected=InputError)
        if created is not REFUSED:
            assert library.sample(name)["name"] == name
            from odec.library.site import _sample_page, page_name

            row = library.sample(name)
            page = page_name(row)
            assert "/" not in page and ".." not in page and page.isascii()
            sample_dir = folder / "site" / page
            sample_dir.mkdir(parents=True)
            html = guarded(_sample_page, library, row, sample_dir, page, expected=InputError)
            if html is not REFUSED:
                assert "<script>alert" not in html and "\x00" not in html
    # a campaign and material name
    check_campaign({"campaign": {"name": name, "output": str(folder / "out")},
                    "material": [{"name": name, "particles": "spheres"}],
                    "grid": {"normal_stress_kpa": [100.0]}, "box": {"grains": 64, "length_mm": 1.9,
                                                                    "width_mm": 1.9}}, folder)
    # a clump file with that name: its shape name is sanitised before it reaches a script comment
    safe_file = name and "/" not in name and "\x00" not in name and name not in (".", "..") and len(name) < 100
    if safe_file:
        from odec.shear.run import load_shape
        from odec.shear.setup import ShearSettings, make_input_set

        path = folder / f"{name}.multisphere"
        path.write_text("0 0 0 0.5\n0.2 0 0 0.4\n")
        shape = guarded(load_shape, str(path), expected=InputError)
        if shape is not REFUSED:
            from odec.shear.gradation import Gradation

            settings = ShearSettings(grains=64, box_length_mm=1.9, box_width_mm=1.9,
                                     gradation=Gradation.from_d50_cu(0.375, 1.2, classes=3))
            files = make_input_set(settings, shape[0]).files
            for file_name, content in files.items():
                assert "\x00" not in content
                if file_name.endswith(".multisphere"):
                    assert len(parse_multisphere(content)[1]) == 2
            assert all(c.isalnum() or c in "_.-" for c in shape[0].name)
    assert set(os.listdir(folder.parent)) == outside_before, "something was written beside the output folder"
    assert all(str(p).startswith(str(folder)) for p in _files_under(folder))


def corrupt_cases(text):
    """Corrupted versions of a file's text: cut at every line, cut mid-line, a dropped column, binary garbage."""
    lines = text.splitlines(keepends=True)
    cases = []
    for k in range(len(lines)):
        cases.append((f"cut after line {k}", "".join(lines[:k])))
    for k in range(1, len(lines), max(1, len(lines) // 15)):
        line = lines[k]
        if len(line) > 4:
            cases.append((f"line {k + 1} cut mid-row", "".join(lines[:k]) + line[: len(line) // 2]))
            fields = line.split()
            if len(fields) > 1:
                cases.append((f"line {k + 1} lost a column", "".join(lines[:k]) + " ".join(fields[:-1]) + "\n"
                              + "".join(lines[k + 1:])))
    rng = np.random.default_rng(0)
    cases.append(("binary garbage", bytes(rng.integers(0, 256, 2000, dtype=np.uint8)).decode("latin-1")))
    return cases



# -- parsers ------------------------------------------------------------------------------------------------------

def check_history_text(text):
    """parse_fix_print: ParseError, or every data line of the text as a row (none dropped)."""
    from odec.liggghts.parsers import parse_fix_print

    frame = guarded(parse_fix_print, text if "\n" in text else text + "\n", expected=ParseError) \
        if text else guarded(parse_fix_print, "\n", expected=ParseError)
    if frame is REFUSED:
        return REFUSED
    data_lines = [l for l in text.splitlines()[1:] if l.split() and not l.startswith("#")]
    assert len(frame) == len(data_lines), f"{len(data_lines)} history lines read as {len(frame)} rows"
    assert np.all(np.isfinite(frame.to_numpy(dtype=float)) | np.isnan(frame.to_numpy(dtype=float)))
    return frame


def check_dump_text(text, *, local=False):
    """parse_dump_*: ParseError, or every frame the text starts, each with all the rows it announces."""
    from odec.liggghts.parsers import parse_dump_custom, parse_dump_local

    parser = parse_dump_local if local else parse_dump_custom
    frames = guarded(parser, text if "\n" in text else text + "\n", expected=ParseError)
    if frames is REFUSED:
        return REFUSED
    assert len(frames) == text.count("ITEM: TIMESTEP"), "a frame was dropped"
    item = "ITEM: NUMBER OF ENTRIES" if local else "ITEM: NUMBER OF ATOMS"
    lines = text.splitlines()
    announced = [int(lines[k + 1]) for k, line in enumerate(lines) if line.startswith(item)]
    assert [len(f.data) for f in frames] == announced, "a frame holds fewer rows than it announced"
    return frames


def check_log_text(text):
    """parse_log_thermo: ParseError, or blocks where only those with their 'Loop time' line are complete."""
    from odec.liggghts.parsers import parse_log_thermo

    blocks = guarded(parse_log_thermo, text if "\n" in text else text + "\n", expected=ParseError)
    if blocks is REFUSED:
        return REFUSED
    complete = sum(bool(b.attrs["complete"]) for b in blocks)
    ended = sum(1 for line in text.splitlines(keepends=True) if line.startswith("Loop time") and line.endswith("\n"))
    assert complete <= ended, "a block was flagged complete without its Loop time line"
    assert all(b.attrs["complete"] for b in blocks[:-1]), "only the last block can be cut"
    return blocks
