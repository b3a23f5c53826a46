"""Corruption tests (issue 9): every parser on real LIGGGHTS outputs cut at every line, cut mid-row, with a column
lost, and as binary garbage; and whole run folders with those files, which must never read as a finished test."""

import gzip
import json
import shutil

import pytest

from odec.errors import LiggghtsRunError, OdecError
from odec.liggghts.profile import judge_run
from odec.shear.gradation import Gradation
from odec.shear.run import load_shape, read_shear_test, run_shear_test
from odec.shear.setup import ShearSettings

import robustness


def _sample(data_dir, name):
    return gzip.decompress((data_dir / "clump_run" / name).read_bytes()).decode()


def _truncated_sample(text, rows=120):
    """The first ``rows`` lines and the last 40 of a long file (every line of a 5000-line log would take long)."""
    lines = text.splitlines(keepends=True)
    return "".join(lines[:rows] + lines[-40:]) if len(lines) > rows + 40 else text


@pytest.mark.parametrize("name, check", [
    ("shear.txt.gz", robustness.check_history_text),
    ("final.dump.gz", robustness.check_dump_text),
    ("final_pairs.dump.gz", lambda text: robustness.check_dump_text(text, local=True)),
    ("log.liggghts.gz", robustness.check_log_text),
])
def test_parsers_refuse_or_read_every_corruption_of_a_real_file(data_dir, name, check):
    text = _sample(data_dir, name)
    if name.startswith("log"):
        text = _truncated_sample(text)
    cases = robustness.corrupt_cases(text)
    outcomes = {"refused": 0, "read": 0}
    for label, corrupted in cases:
        result = check(corrupted)  # raises on a crash, a wrong error type or a broken invariant
        outcomes["refused" if result is robustness.REFUSED else "read"] += 1
    assert outcomes["refused"] > 0 and sum(outcomes.values()) == len(cases)
    assert check(text) is not robustness.REFUSED  # the intact file reads


def test_a_history_with_a_missing_column_is_refused(data_dir):
    text = _sample(data_dir, "shear.txt.gz").splitlines()
    broken = "\n".join(text[:10] + [" ".join(text[10].split()[:-1])] + text[11:]) + "\n"
    assert robustness.check_history_text(broken) is robustness.REFUSED


def test_a_log_that_ended_in_lost_atoms_is_a_failed_run(tmp_path, data_dir):
    log = _sample(data_dir, "log.liggghts.gz").splitlines()
    longest = max((k for k, line in enumerate(log) if line.startswith("Loop time")),
                  key=lambda k: int(log[k].split(" for ")[1].split()[0]))
    log = log[:longest - 2]  # the run died inside its longest thermo block
    (tmp_path / "log.liggghts").write_text("\n".join(log + ["ERROR: Lost atoms: original 64 current 63"]) + "\n")
    (tmp_path / "screen.txt").write_text("ODEC_STAGE shear\n")
    with pytest.raises(LiggghtsRunError, match="Lost atoms"):
        judge_run(tmp_path, returncode=0)
    assert robustness.check_log_text((tmp_path / "log.liggghts").read_text())[-1].attrs["complete"] is False


@pytest.fixture(scope="module")
def finished_run(tmp_path_factory):
    shape, _ = load_shape("spheres")
    settings = ShearSettings(grains=64, box_length_mm=1.9, box_width_mm=1.9, shear_displacement_mm=0.06,
                             gradation=Gradation.from_d50_cu(0.375, 1.2, classes=3), history_rows=40, seed=3,
                             sigma_kpa=100.0)
    run_dir = tmp_path_factory.mktemp("run") / "run"
    run_shear_test(settings, shape, run_dir)
    return run_dir, shape


@pytest.mark.liggghts
@pytest.mark.parametrize("name", ["shear.txt", "final.dump", "consolidated.dump", "final_pairs.dump",
                                  "screen.txt"])
def test_a_run_with_a_corrupted_output_is_never_read_as_finished(tmp_path, finished_run, name):
    run_dir, shape = finished_run
    intact = read_shear_test(run_dir, shape)
    text = (run_dir / name).read_text()
    cases = robustness.corrupt_cases(text)
    if len(cases) > 80:  # long files: every cut near the start and the end, and a sample in between
        cases = cases[:30] + cases[len(cases) // 2:len(cases) // 2 + 5] + cases[-45:]
    read_as_finished = []
    for label, corrupted in cases:
        if corrupted == text:
            continue
        copy = tmp_path / "copy"
        if copy.exists():
            shutil.rmtree(copy)
        shutil.copytree(run_dir, copy)
        (copy / name).write_text(corrupted)
        try:
            result = read_shear_test(copy, shape)
        except OdecError:
            continue
        except Exception as error:  # noqa: BLE001
            raise robustness.Crash(f"{name}, {label}: {type(error).__name__}: {error}") from error
        # what still reads must be the whole test: the same history, to the row
        if len(result.history) != len(intact.history) or result.summary != intact.summary:
            read_as_finished.append(label)
    assert not read_as_finished, f"{name}: read as a (different) finished test after: {read_as_finished[:5]}"
    assert json.loads((run_dir / "run.json").read_text())["status"] == "complete"
