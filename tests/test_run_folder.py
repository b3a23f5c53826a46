"""A run folder both ways: what `RunFolder.prepare` writes, the folder alone reads back (settings, grain shapes,
the run key), and only the folder writes a run's record."""

import json
import re
from pathlib import Path

import numpy as np
import pytest

from odec.clumps.shapes import GrainMixture
from odec.errors import InputError
from odec.liggghts.markers import parse_screen
from odec.shear.folder import RunFolder
from odec.shear.gradation import Gradation
from odec.shear.run import load_shape
from odec.shear.setup import ShearSettings, run_key

PACKAGE = Path(__file__).resolve().parents[1] / "odec"


def _same_shape(a, b):
    assert type(a) is type(b) and a.name == b.name and len(a.members) == len(b.members)
    for m, n in zip(a.members, b.members):
        assert m.name == n.name and m.is_sphere == n.is_sphere and m.dimension == n.dimension
        assert np.array_equal(m.centres, n.centres) and np.array_equal(m.radii, n.radii)
        assert np.array_equal(m.inertia, n.inertia) and m.volume_unit == n.volume_unit


@pytest.mark.parametrize("particles, dimension", [("spheres", 3), ("daytona-beach-3d-1", 3), ("discs", 2),
                                                  ("daytona-beach-2d-2", 2)])
def test_the_folder_alone_gives_back_settings_shape_and_key(tmp_path, particles, dimension):
    shape, _ = load_shape(particles, dimension=dimension)
    box = {"box_length_mm": 8.0} if dimension == 2 else {"box_length_mm": 2.5, "box_width_mm": 2.5}
    settings = ShearSettings(grains=150, sigma_kpa=120.0, seed=7, dimension=dimension, friction=0.4,
                             gradation=Gradation.from_d50_cu(0.375, 1.3, classes=3), **box)
    folder = RunFolder.prepare(settings, shape, tmp_path / "run")
    assert folder.status == "prepared"
    again = folder.settings()
    assert again.as_dict() == settings.as_dict()
    _same_shape(folder.shape(), shape)
    assert run_key(again, folder.shape()) == folder.record["key"] == run_key(settings, shape)


def test_a_mixture_comes_back_with_its_class_shares(tmp_path):
    a, _ = load_shape("daytona-beach-3d-1")
    b, _ = load_shape("michigan-dune-3d-1")
    mixture = GrainMixture("two sands", (a, b), ((1.0, 0.5, 0.0), (0.0, 0.5, 1.0)), "a test mixture")
    settings = ShearSettings(grains=150, box_length_mm=2.6, box_width_mm=2.6,
                             gradation=Gradation.from_d50_cu(0.375, 1.3, classes=3))
    folder = RunFolder.prepare(settings, mixture, tmp_path / "run")
    again = folder.shape()
    _same_shape(again, mixture)
    assert again.class_shares == mixture.class_shares and again.description == "a test mixture"
    assert run_key(folder.settings(), again) == folder.record["key"]


def test_a_folder_of_older_odec_rebuilds_its_shape_from_its_clump_files(tmp_path):
    shape, _ = load_shape("daytona-beach-3d-1")
    settings = ShearSettings(grains=150, box_length_mm=2.5, box_width_mm=2.5)
    folder = RunFolder.prepare(settings, shape, tmp_path / "run")
    parameters = json.loads((folder.path / "parameters.json").read_text())
    del parameters["shape"]["definition"]  # as written before the folder kept its shapes
    (folder.path / "parameters.json").write_text(json.dumps(parameters))
    old = RunFolder(folder.path).shape()
    assert old.name == shape.name and len(old.radii) == len(shape.radii)
    assert np.allclose(old.radii, shape.radii, rtol=1e-3) and np.allclose(old.inertia, shape.inertia, rtol=1e-2)


def test_a_folder_that_is_not_a_run_is_named(tmp_path):
    with pytest.raises(InputError, match="not a shear-test folder"):
        RunFolder(tmp_path).settings()
    assert RunFolder(tmp_path).record == {} and RunFolder(tmp_path).status is None


def test_unknown_status_is_refused(tmp_path):
    with pytest.raises(ValueError, match="unknown run status"):
        RunFolder(tmp_path).update(status="fine")


def test_screen_markers_are_read_in_one_place():
    screen = "\n".join([
        "LIGGGHTS (Version LIGGGHTS-PUBLIC 3.8.0)",
        "INFO: Particle insertion insert: inserted 150 particle templates (mass 1e-06) at step 1",
        "ODEC_STAGE settle",
        "ODEC_STAGE shear steps=400 from=501",
        "ODEC_CONSOLIDATED stage=preparation steady=0 zplaten=0.001",
        "ODEC_CONSOLIDATED stage=test steady=1 zplaten=0.001 fplaten=1.2",
        "ODEC_RUN_COMPLETE inserted=150 atoms=150 lost=0 steady=1",
    ])
    record = parse_screen(screen)
    assert record.inserted == (150,) and record.complete and record.sentinel["lost"] == "0"
    assert [s[0] for s in record.stages] == ["settle", "shear"] and record.stages[1][1]["steps"] == "400"
    assert record.test_consolidation_steady
    unsteady = parse_screen(screen.replace("stage=test steady=1", "stage=test steady=0"))
    assert not unsteady.test_consolidation_steady
    failed = parse_screen("ERROR: Lost atoms: original 150 current 149\n")
    assert failed.errors and not failed.complete


def test_only_the_run_folder_writes_a_runs_record():
    writers = []
    for path in PACKAGE.rglob("*.py"):
        text = path.read_text()
        if path.name in ("folder.py", "atomic.py"):
            continue
        if "update_json_atomic" in text:
            writers.append(f"{path.relative_to(PACKAGE)}: update_json_atomic")
        for line in text.splitlines():
            if re.search(r"write_(json|text)_atomic\(.*run\.json", line):
                writers.append(f"{path.relative_to(PACKAGE)}: {line.strip()}")
    assert not writers, writers


def test_earlier_attempts_are_none_for_a_new_folder_or_a_torn_history(tmp_path):
    from odec.shear.executor import EARLIER_ATTEMPTS, earlier_attempts

    assert earlier_attempts(tmp_path) == []
    (tmp_path / EARLIER_ATTEMPTS).write_text('[{"status": "failed", "reas')
    assert earlier_attempts(tmp_path) == []  # history only: a torn file never stops the test from running
    (tmp_path / EARLIER_ATTEMPTS).write_text('[{"status": "failed", "reason": "lost 1 particle"}]')
    assert earlier_attempts(tmp_path) == [{"status": "failed", "reason": "lost 1 particle"}]
