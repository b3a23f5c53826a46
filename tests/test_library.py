"""The particle shape library (issue 6): built-in tables, ingestion, resumability, concurrency, assemblies, exports,
the static site in a real headless browser, and bad input."""

import json
import os
import re
import shutil
import signal
import sqlite3
import subprocess
import sys
import time

import imageio.v3 as iio
import numpy as np
import pytest
from skimage.draw import ellipse

from odec import cli
from odec.cli import main
from odec.errors import InputError
from odec.library.assembly import draw_assembly
from odec.library.builtin import builtin_facts, builtin_samples
from odec.library.export import clump_by_index, library_tables, multisphere_text, write_tables
from odec.library.ingest import AddSettings, add_files
from odec.library.store import SCHEMA_VERSION, ShapeLibrary, check_sample_name
from odec.clumps.io import parse_multisphere
from odec.examples import example_grain_path

VCCTL = example_grain_path("ma106a-00002").parent  # the real CT grains shipped with odec
ODEC = [sys.executable, "-m", "odec.cli"]
MICHIGAN_2D = [8, 12, 10, 10]  # discs per particle, table 7.6


def grain_image(path, sizes, *, aspects=None, seed=0):
    """A light-background picture of dark elliptical grains, one per size (pixels), written to ``path``."""
    rng = np.random.default_rng(seed)
    aspects = aspects if aspects is not None else [1.3 + 0.4 * rng.random() for _ in sizes]
    cell = int(2.6 * max(sizes)) + 10
    image = np.full((cell, cell * len(sizes)), 220.0)
    for k, (size, aspect) in enumerate(zip(sizes, aspects)):
        rr, cc = ellipse(cell / 2, cell * k + cell / 2, size, size / aspect, rotation=rng.random() * np.pi,
                         shape=image.shape)
        image[rr, cc] = 40.0
    image += rng.normal(0, 4, image.shape)
    iio.imwrite(path, np.clip(image, 0, 255).astype(np.uint8))
    return path


@pytest.fixture
def library(tmp_path):
    with ShapeLibrary(tmp_path / "library.sqlite") as lib:
        yield lib


def counts(path):
    db = sqlite3.connect(path)
    try:
        return tuple(db.execute(f"SELECT COUNT(*) FROM {t}").fetchone()[0]
                     for t in ("samples", "grains", "descriptors", "clumps"))
    finally:
        db.close()


def test_builtin_tables_are_seeded_and_traceable(library):
    samples = {s["name"]: s for s in library.samples()}
    assert len(samples) == 26  # table 3.1
    assert samples["Daytona Beach"]["d50_mm"] == 0.130 and samples["Daytona Beach"]["cu"] == 1.875
    assert samples["Michigan Dune"]["sample_size"] == 100  # table 5.2
    names = {s.name for s in builtin_samples()}
    assert {f.sample for f in builtin_facts()} <= names
    facts = {(f["quantity"], f["source"]): f["value"] for f in library.facts(library.sample_id("Toyoura"))}
    assert facts[("mean_triangularity_h3", "table 5.4")] == 0.100307
    assert facts[("mean_aspect_ratio", "table 7.4")] == 1.333
    # the conflict between tables 3.1 and 7.4 is kept, each value with its table
    red_sea = library.sample("Red Sea")
    assert red_sea["d50_mm"] == 0.9
    assert {(f["quantity"], f["source"]): f["value"] for f in library.facts(red_sea["id"])}[("d50_mm", "table 7.4")] \
        == 0.44
    daytona, michigan = library.sample_id("Daytona Beach"), library.sample_id("Michigan Dune")
    assert [c["n_spheres"] for c in library.clumps(daytona, dimension=2)] == [10, 8, 11]  # table 7.5
    assert [c["n_spheres"] for c in library.clumps(michigan, dimension=2)] == MICHIGAN_2D  # table 7.6
    assert [c["n_spheres"] for c in library.clumps(michigan, dimension=3)] == [32]  # table 7.7
    assert [c["n_spheres"] for c in library.clumps(daytona, dimension=3)] == [39]  # table 7.8
    assert all(c["source"].startswith("Das, table 7.") for c in library.clumps(daytona))
    assert library.integrity_problems() == []


def test_builtin_rows_are_read_only(library):
    with pytest.raises(sqlite3.IntegrityError, match="read-only"):
        library.db.execute("UPDATE samples SET d50_mm = 1 WHERE name = 'Daytona Beach'")
    with pytest.raises(sqlite3.IntegrityError, match="read-only"):
        library.db.execute("DELETE FROM clumps")
    assert library.sample("Daytona Beach")["d50_mm"] == 0.130


def test_list_works_on_a_fresh_install_and_where_nothing_may_be_written(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("ODEC_LIBRARY", str(tmp_path / "new" / "library.sqlite"))
    assert main(["library", "list"]) == 0
    out = capsys.readouterr().out
    assert "Daytona Beach" in out and "26 samples" in out
    assert (tmp_path / "new" / "library.sqlite").exists()
    # a library location that cannot be created: the built-in data is served from memory
    monkeypatch.setenv("ODEC_LIBRARY", "/proc/odec-cannot-be-here/library.sqlite")
    assert main(["library", "list"]) == 0
    assert "26 samples in :memory:" in capsys.readouterr().out


def test_schema_from_a_newer_odec_and_foreign_files_are_refused(tmp_path):
    path = tmp_path / "library.sqlite"
    ShapeLibrary(path).close()
    db = sqlite3.connect(path)
    db.execute(f"PRAGMA user_version = {SCHEMA_VERSION + 1}")
    db.commit()
    db.close()
    before = path.read_bytes()
    with pytest.raises(InputError, match="newer than this odec"):
        ShapeLibrary(path)
    assert path.read_bytes() == before
    other = tmp_path / "other.sqlite"
    db = sqlite3.connect(other)
    db.execute("CREATE TABLE things (x)")
    db.commit()
    db.close()
    with pytest.raises(InputError, match="not an odec shape library"):
        ShapeLibrary(other)
    junk = tmp_path / "junk.sqlite"
    junk.write_bytes(b"this is not a database at all" * 100)
    with pytest.raises(InputError, match="not an odec shape library"):
        ShapeLibrary(junk)


def test_read_only_library_refuses_writes_and_is_unchanged(tmp_path):
    path = tmp_path / "library.sqlite"
    ShapeLibrary(path).close()
    before = counts(path)
    with ShapeLibrary(path, readonly=True) as lib:
        assert len(lib.samples()) == 26
        with pytest.raises(InputError, match="read-only"):
            lib.create_sample("Mine")
    assert counts(path) == before
    if os.geteuid() != 0:  # root may write a 0444 file anyway
        path.chmod(0o444)
        with pytest.raises(InputError, match="read-only"):
            ShapeLibrary(path)


@pytest.mark.parametrize("name", ["../escape", "a/b", "back\\slash", 'quo"te', "it's", "line\nbreak", "", " pad",
                                  "x" * 81, ".."])
def test_hostile_sample_names_are_refused(name, library):
    with pytest.raises(InputError):
        check_sample_name(name)
    with pytest.raises(InputError):
        library.create_sample(name)


def test_add_2d_grains_is_resumable_and_refuses_duplicates(tmp_path, library):
    image = grain_image(tmp_path / "grains.png", [22, 26, 30])
    settings = AddSettings(pixel_size_mm=0.005)
    report = add_files(library, "My Beach", [image], settings, create_sample={"location": "lab", "d50_mm": 0.25})
    assert len(report.added) == 3 and not report.failed
    sid = library.sample_id("My Beach")
    table = library.descriptor_table(sid, "2d")
    assert len(table) == 3 and (table["aspect_ratio"] > 1.2).all()
    clumps = library.clumps(sid, dimension=2)
    assert all(c["coverage_achieved"] >= 0.98 for c in clumps)
    assert library.integrity_problems() == []
    # again: nothing is recomputed
    again = add_files(library, "My Beach", [image], settings)
    assert len(again.unchanged) == 3 and not again.added
    # another coverage: only the clumps are new, descriptors and grains are kept
    more = add_files(library, "My Beach", [image], AddSettings(pixel_size_mm=0.005, coverage=0.9))
    assert [added for *_, added in more.added] == [["clump"]] * 3
    assert len(library.grains(sid)) == 3 and len(library.clumps(sid)) == 6
    # the same file in another sample, the same content twice, a broken file: refused, nothing written
    before = counts(library.path)
    with pytest.raises(InputError, match="already in the library"):
        add_files(library, "Other Beach", [image], settings, create_sample={})
    copy = tmp_path / "copy.png"
    shutil.copy(image, copy)
    second = grain_image(tmp_path / "second.png", [25], seed=3)
    with pytest.raises(InputError, match="same content"):
        add_files(library, "My Beach", [second, image, copy], settings)
    junk = tmp_path / "junk.png"
    junk.write_bytes(b"\x89PNG not really")
    with pytest.raises(InputError, match="junk.png"):
        add_files(library, "My Beach", [second, junk], settings)
    with pytest.raises(InputError, match="pixel size"):
        add_files(library, "My Beach", [second], AddSettings())
    with pytest.raises(InputError, match="no sample"):
        add_files(library, "Nowhere", [second], settings)
    assert counts(library.path) == before


def test_add_3d_grain_and_export_its_clump(tmp_path, library, capsys):
    grain = VCCTL / "MA106A-1-fine-anm-00004.dat"
    report = add_files(library, "MA106A", [grain], AddSettings(voxels_across=40), create_sample={})
    assert len(report.added) == 1
    sid = library.sample_id("MA106A")
    table = library.descriptor_table(sid, "3d-sh20")
    assert 0.5 < table["wadell_sphericity"].iloc[0] <= 1.0
    (clump,) = library.clumps(sid, dimension=3)
    assert clump["coverage_achieved"] >= 0.85 and clump["n_spheres"] >= 2
    inertia = clump["inertia_unit"]
    assert np.allclose(inertia, inertia.T) and np.all(np.linalg.eigvalsh(inertia) > 0)
    target = tmp_path / "grain.multisphere"
    assert main(["library", "export-clump", "MA106A", "--dimension", "3", "--index", "1", "-o", str(target),
                 "--db", str(library.path)]) == 0
    centres, radii = parse_multisphere(target.read_text())
    assert len(radii) == clump["n_spheres"] and np.all(radii > 0)
    assert main(["library", "export-clump", "MA106A", "--dimension", "3", "--index", "2", "-o", str(target),
                 "--db", str(library.path)]) == 1
    assert "clump index must be 1-1" in capsys.readouterr().err


def test_exports_csv_and_excel(tmp_path, library):
    tables = library_tables(library)
    assert len(tables["samples"]) == 26
    assert len(tables["clump_spheres"]) == tables["clumps"]["n_spheres"].sum()
    paths = write_tables(tables, tmp_path / "csv")
    assert {p.name for p in paths} >= {"samples.csv", "facts.csv", "clumps.csv", "clump_spheres.csv"}
    import pandas as pd

    facts = pd.read_csv(tmp_path / "csv" / "facts.csv")
    assert set(facts["source"]) == {"table 5.2", "table 5.3", "table 5.4", "table 7.4"}
    (book,) = write_tables(library_tables(library, "Daytona"), tmp_path / "xlsx", fmt="xlsx")
    sheets = pd.read_excel(book, sheet_name=None)
    assert list(sheets["samples"]["name"]) == ["Daytona Beach"]
    assert len(sheets["clumps"]) == 4
    row, clump = clump_by_index(library, "Daytona Beach", 2, 2)
    centres, radii = parse_multisphere(multisphere_text(row, clump))
    assert len(radii) == 8 and np.all(centres[:, 2] == 0)  # discs in the plane z = 0


def test_assembly_without_size_shape_relationship_draws_irrespective_of_size(library):
    first = draw_assembly(library, "Michigan Dune", 3, dimension=2, shapes=3, seed=5)
    again = draw_assembly(library, "Michigan Dune", 3, dimension=2, shapes=3, seed=5)
    assert first.clump_ids == again.clump_ids and len(first.clump_ids) == 3
    assert first.size_shape == "no relationship (assumed)"
    shares = np.asarray(first.shape.class_shares)
    assert np.allclose(shares, 1 / 3)
    seeds = {draw_assembly(library, "Michigan Dune", 3, dimension=2, shapes=3, seed=s).clump_ids for s in range(8)}
    assert len(seeds) > 1  # the seed matters
    single = draw_assembly(library, "Daytona Beach", 5, dimension=3)  # one 3D clump (table 7.8): no mixture
    assert single.shape.name.startswith("daytona-beach-3d") and len(single.clump_ids) == 1
    assert len(single.shape.radii) == 39
    with pytest.raises(InputError, match="no 3D clumps"):
        draw_assembly(library, "Hostun", 3, dimension=3)


def test_assembly_with_size_shape_relationship_draws_per_size_class(tmp_path, library):
    # small grains round, large ones elongated: a strong size-shape relationship
    sizes = [12, 14, 16, 18, 20, 22, 24, 26, 28, 30, 32, 34]
    aspects = [1.0 + 0.08 * k for k in range(len(sizes))]
    image = grain_image(tmp_path / "trend.png", sizes, aspects=aspects, seed=1)
    add_files(library, "Trend", [image], AddSettings(pixel_size_mm=0.01, coverage=0.9), create_sample={})
    assembly = draw_assembly(library, "Trend", 3, dimension=2, shapes=6, seed=2)
    assert assembly.size_shape == "relationship"
    shares = np.asarray(assembly.shape.class_shares)
    assert np.all((shares > 0).sum(axis=1) == 1)  # each shape in one class only
    sizes_by_clump = {c["id"]: c["equivalent_diameter_mm"] for c in library.clumps(library.sample_id("Trend"))}
    classes = shares.argmax(axis=1)
    drawn = [sizes_by_clump[i] for i in assembly.clump_ids]
    for k in range(2):  # the smaller class takes the smaller grains
        assert max(d for d, c in zip(drawn, classes) if c == k) <= min(d for d, c in zip(drawn, classes) if c == k + 1)


@pytest.mark.liggghts
def test_shear_from_the_library_runs_a_mixed_2d_assembly(tmp_path, capsys):
    db = tmp_path / "library.sqlite"
    out = tmp_path / "run"
    code = main(["shear", "--sample", "Daytona Beach", "--dimension", "2", "--db", str(db), "--grains", "40", "--assemblies", "1",
                 "--box-mm", "2.5", "2.5", "--shear-mm", "0.12", "--sigma-kpa", "100", "--cu", "1.2", "-o", str(out)])
    assert code == 0
    printed = capsys.readouterr().out
    assert "3 of 3 clumps" in printed and "no size-shape relationship assumed" in printed
    assert "does not use Daytona Beach's own gradation (D50 0.13 mm, Cu 1.88) but D50 0.375 mm, Cu 1.2" in printed
    (run_dir,) = [p for p in (out / "runs").iterdir() if p.is_dir()]  # the test's folder, named by its key
    params = json.loads((run_dir / "parameters.json").read_text())
    assert len(params["shape"]["members"]) == 3 and len(params["shape"]["templates"]) == 3 * 5
    assert sorted(p.name for p in run_dir.glob("clump*.multisphere")) == [
        "clump1.multisphere", "clump2.multisphere", "clump3.multisphere"]
    assert json.loads((run_dir / "run.json").read_text())["status"] == "complete"


def _add_process(db, sample, files, *extra):
    return subprocess.Popen(ODEC + ["library", "add", sample, *map(str, files), "--db", str(db), *extra],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def test_two_concurrent_adds_do_not_corrupt_the_library(tmp_path):
    db = tmp_path / "library.sqlite"
    ShapeLibrary(db).close()
    first = [grain_image(tmp_path / f"a{k}.png", [20 + k, 24], seed=k) for k in range(3)]
    second = [grain_image(tmp_path / f"b{k}.png", [22, 27 + k], seed=10 + k) for k in range(3)]
    procs = [_add_process(db, "Beach A", first, "--pixel-size", "0.005"),
             _add_process(db, "Beach B", second, "--pixel-size", "0.005")]
    for proc in procs:
        out, err = proc.communicate(timeout=300)
        assert proc.returncode == 0, err
    with ShapeLibrary(db) as lib:
        assert lib.integrity_problems() == []
        assert len(lib.grains(lib.sample_id("Beach A"))) == 6 and len(lib.grains(lib.sample_id("Beach B"))) == 6
    # the same files added by two processes at once: each grain once
    procs = [_add_process(db, "Beach A", first, "--pixel-size", "0.005", "--coverage", "0.9") for _ in range(2)]
    for proc in procs:
        out, err = proc.communicate(timeout=300)
        assert proc.returncode == 0, err
    with ShapeLibrary(db) as lib:
        assert len(lib.grains(lib.sample_id("Beach A"))) == 6
        assert len(lib.clumps(lib.sample_id("Beach A"))) == 12  # one per grain and coverage
        assert lib.integrity_problems() == []


def test_killed_add_leaves_only_whole_grains_and_resumes(tmp_path):
    db = tmp_path / "library.sqlite"
    ShapeLibrary(db).close()
    files = sorted(VCCTL.glob("*.dat"))[:4]
    proc = _add_process(db, "MA106A", files, "--voxels-across", "40")
    deadline = time.time() + 240
    while time.time() < deadline and counts(db)[1] < 1:
        time.sleep(0.2)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    with ShapeLibrary(db) as lib:
        assert lib.integrity_problems() == []  # every grain has its descriptors and clump
        done = len(lib.grains(lib.sample_id("MA106A")))
    assert 1 <= done < 4
    proc = _add_process(db, "MA106A", files, "--voxels-across", "40")
    out, err = proc.communicate(timeout=300)
    assert proc.returncode == 0, err
    assert f"{4 - done} grain(s) added or completed, {done} already in the library" in out
    with ShapeLibrary(db) as lib:
        assert len(lib.grains(lib.sample_id("MA106A"))) == 4 and lib.integrity_problems() == []


def _chromium():
    return shutil.which("chromium") or shutil.which("chromium-browser")


def test_static_site_loads_in_headless_chromium(tmp_path, library):
    browser = _chromium()
    if browser is None and not os.environ.get("CI"):
        pytest.skip("chromium not installed (bash scripts/install.sh --test installs it)")
    assert browser is not None, "the test setup installs chromium"
    add_files(library, "Site Beach", [grain_image(tmp_path / "g.png", [20, 26])], AddSettings(pixel_size_mm=0.005),
              create_sample={"location": "Lab <b>&</b>", "d50_mm": 0.2, "d10_mm": 0.1, "cu": 1.6})
    from odec.library.site import write_site

    site = write_site(library, tmp_path / "site")
    pages = [site / "index.html"] + sorted((site / "samples").glob("*.html"))
    assert len(pages) == 28
    for page in pages:  # every link and image points at a file of the site
        text = page.read_text()
        for target in re.findall(r'(?:href|src)="([^"]+)"', text):
            assert (page.parent / target).resolve().is_file(), (page.name, target)
    assert "Lab &lt;b&gt;&amp;&lt;/b&gt;" in (site / "samples").joinpath(
        [p.name for p in pages if "site-beach" in p.name][0]).read_text()
    flags = ["--headless", "--no-sandbox", "--disable-gpu", "--virtual-time-budget=5000", "--user-data-dir="
             + str(tmp_path / "profile")]
    for page in pages:
        dom = subprocess.run([browser, *flags, "--dump-dom", page.as_uri()], capture_output=True, text=True,
                             timeout=120).stdout
        body = re.search(r'<body[^>]*data-images="(\d+)"[^>]*data-images-failed="(\d+)"', dom)
        assert body is not None, f"{page.name} did not finish loading in chromium"
        images, failed = map(int, body.groups())
        assert failed == 0 and (images >= 2 or page.name == "index.html"), (page.name, images, failed)
    shot = tmp_path / "index.png"
    subprocess.run([browser, *flags, "--window-size=1200,900", f"--screenshot={shot}",
                    (site / "index.html").as_uri()], capture_output=True, timeout=120)
    assert shot.exists() and iio.imread(shot).shape[:2] == (900, 1200)


def test_reading_a_library_still_being_seeded_waits_for_its_builtin_data(tmp_path):
    # a library whose schema is committed but whose built-in data is not yet (another process is seeding it, as when
    # two campaigns start at once on a fresh machine): a reader must not open it read-only and miss the samples
    from odec.library.store import open_library

    db = tmp_path / "library.sqlite"
    ShapeLibrary(db).close()
    raw = sqlite3.connect(db)
    raw.execute("DELETE FROM meta WHERE key = 'builtin_data'")
    raw.commit()
    raw.close()
    with open_library(db, write=False) as library:
        assert library.sample("Daytona Beach")["name"] == "Daytona Beach"
    raw = sqlite3.connect(db)
    assert raw.execute("SELECT value FROM meta WHERE key = 'builtin_data'").fetchone() is not None
    raw.close()


def test_first_use_by_concurrent_processes_finds_the_builtin_samples(tmp_path):
    db = tmp_path / "fresh" / "library.sqlite"
    procs = [subprocess.Popen(ODEC + ["library", "list", "--db", str(db)], stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True) for _ in range(3)]
    for proc in procs:
        out, err = proc.communicate(timeout=300)
        assert proc.returncode == 0, err
        assert "Daytona Beach" in out


def test_shear_from_the_library_takes_the_samples_own_gradation_and_sizes_the_box_for_it(tmp_path):
    db = tmp_path / "library.sqlite"
    ShapeLibrary(db).close()
    row = {"d50_mm": 0.13, "cu": 1.875}  # Daytona Beach, as the dissertation's table 3.1 gives it
    parse = cli.build_parser().parse_args
    args = parse(["shear", "--sample", "Daytona Beach", "--db", str(db), "-o", "unused"])
    cli._sample_gradation(args)
    settings = cli._settings(args)
    assert settings.gradation.d50_mm == pytest.approx(row["d50_mm"]) and settings.grains == 1600
    # the default protocol's 1600 grains in 13.4 D50 square, the gap scaled alike
    assert settings.box_length_mm == pytest.approx(4.0 * 2 ** (1 / 3) * 0.13 / 0.375)
    assert settings.gap_mm == pytest.approx(0.04 * 0.13 / 0.375)
    # a gradation given on the command line wins, and --sample-gradation refuses to be overridden
    args = parse(["shear", "--sample", "Daytona Beach", "--db", str(db), "--cu", "1.2", "-o", "unused"])
    cli._sample_gradation(args)
    assert cli._settings(args).gradation.d50_mm == pytest.approx(0.375)
    args = parse(["shear", "--sample", "Daytona Beach", "--db", str(db), "--d50-mm", "0.3", "--sample-gradation",
                  "-o", "unused"])
    with pytest.raises(cli.OdecError, match="--sample-gradation"):
        cli._sample_gradation(args)


def test_a_sample_whose_own_gradation_the_protocol_box_cannot_hold_says_how_to_give_another(tmp_path):
    db = tmp_path / "library.sqlite"
    ShapeLibrary(db).close()
    parse = cli.build_parser().parse_args
    args = parse(["shear", "--sample", "Daytona Beach", "--db", str(db), "--protocol", "dissertation", "-o", "unused"])
    assert cli._sample_gradation(args)  # the sample's own
    # the dissertation's 800 grains in its fixed 4 x 4 mm box, at the sample's own D50 of 0.13 mm
    with pytest.raises(cli.InputError, match=r"0.5 median grains.*own gradation, D50 0.13 mm and Cu 1.875.*"
                                             r"--d50-mm 0.375 --cu 1.5"):
        cli._sample_settings(args, gradation_from_sample=True)
    args = parse(["shear", "--sample", "Daytona Beach", "--db", str(db), "--protocol", "dissertation",
                  "--d50-mm", "0.375", "--cu", "1.5", "-o", "unused"])
    assert not cli._sample_gradation(args)
    assert cli._sample_settings(args, gradation_from_sample=False).box_length_mm == 4.0
