"""The LIGGGHTS profile: finding the binary and judging runs. Real runs of the real binary, tiny ones.

The profile only runs and judges; a run's record (``run.json``) is written by its folder (`RunFolder.run`)."""

import signal
import subprocess
import time

import pytest

from odec.errors import LiggghtsNotFoundError, LiggghtsRunError
from odec.liggghts.profile import SENTINEL, LiggghtsProfile, judge_run
from odec.shear.folder import RunFolder

ONE_GRAIN = """
atom_style      sphere
atom_modify     map array
boundary        f f f
newton          off
communicate     single vel yes
units           si
region          domain block -0.01 0.01 -0.01 0.01 -0.01 0.01 units box
create_box      1 domain
neighbor        0.001 bin
fix             m1 all property/global youngsModulus peratomtype 1e7
fix             m2 all property/global poissonsRatio peratomtype 0.3
fix             m3 all property/global coefficientRestitution peratomtypepair 1 0.5
fix             m4 all property/global coefficientFriction peratomtypepair 1 0.5
pair_style      gran model hertz tangential history
pair_coeff      * *
timestep        1e-6
create_atoms    1 single 0 0 0 units box
set             atom 1 diameter 0.001 density 2500
fix             integrate all nve/sphere
thermo          100
"""


def _script(tmp_path, body):
    run_dir = tmp_path / "run"
    run_dir.mkdir(parents=True)
    (run_dir / "in.test").write_text(ONE_GRAIN + body)
    return run_dir


def test_missing_binary_says_how_to_install(monkeypatch):
    monkeypatch.setenv("ODEC_LIGGGHTS", "/nonexistent/liggghts")
    with pytest.raises(LiggghtsNotFoundError, match="apt-get install -y liggghts"):
        LiggghtsProfile()


pytestmark = pytest.mark.liggghts


def test_version_line():
    assert LiggghtsProfile().version().startswith("LIGGGHTS (Version LIGGGHTS-PUBLIC")


def test_successful_run_records_status_and_version(tmp_path):
    run_dir = _script(tmp_path, f'run 500\nprint "{SENTINEL} lost=0 answer=42"\n')
    seen = []
    outcome = RunFolder(run_dir).run(LiggghtsProfile(), script="in.test", total_steps=500,
                                     progress=lambda s, t: seen.append(s))
    assert outcome.sentinel_fields["answer"] == "42"
    assert outcome.steps == 500 and seen[-1] == 500
    import json

    record = json.loads((run_dir / "run.json").read_text())
    assert record["status"] == "complete" and record["liggghts_version"].startswith("LIGGGHTS")
    assert (run_dir / "log.liggghts").exists() and (run_dir / "screen.txt").exists()


def test_each_run_keeps_open_mpis_session_directory_in_a_folder_of_its_own(tmp_path):
    # two LIGGGHTS processes started at once raced to create the shared ompi.<host>.<uid> and one aborted in
    # MPI_Init (measured: 1 of 40 pairs started together; the first test of a two-worker campaign)
    import tempfile
    from pathlib import Path

    folders = []
    for name in ("one", "two"):
        run_dir = _script(tmp_path / name, 'variable t getenv TMPDIR\nprint "ODEC_TMP=${t}"\nshell ls ${t}\n'
                                           f'print "{SENTINEL} lost=0"\n')
        RunFolder(run_dir).run(LiggghtsProfile(), script="in.test")
        screen = (run_dir / "screen.txt").read_text()
        folder = Path(next(line for line in screen.splitlines() if line.startswith("ODEC_TMP=")).split("=", 1)[1])
        assert folder.parent == Path(tempfile.gettempdir()) and folder.name.startswith("odec-ompi-")
        assert any(line.startswith("ompi.") for line in screen.splitlines())  # Open MPI's session dir was in it
        assert not folder.exists()  # and it went with the run
        folders.append(folder)
    assert folders[0] != folders[1]


def test_error_line_is_quoted(tmp_path):
    run_dir = _script(tmp_path, f'run 10\nfrobnicate everything\nprint "{SENTINEL} lost=0"\n')
    with pytest.raises(LiggghtsRunError, match="ERROR: Unknown command") as info:
        RunFolder(run_dir).run(LiggghtsProfile(), script="in.test")
    assert str(run_dir) in str(info.value)
    import json

    assert json.loads((run_dir / "run.json").read_text())["status"] == "failed"


def test_the_profile_runs_and_judges_but_writes_no_record(tmp_path):
    run_dir = _script(tmp_path, f'run 100\nprint "{SENTINEL} lost=0"\n')
    outcome = LiggghtsProfile().run(run_dir, "in.test")
    assert outcome.liggghts_version.startswith("LIGGGHTS") and outcome.steps == 100
    assert not (run_dir / "run.json").exists()
    failing = _script(tmp_path / "b", "run 10\n")
    with pytest.raises(LiggghtsRunError, match="sentinel") as info:
        LiggghtsProfile().run(failing, "in.test")
    assert info.value.seconds > 0 and info.value.last_step == 10
    assert not (failing / "run.json").exists()


def test_lost_atoms_error_is_reported(tmp_path):
    run_dir = _script(tmp_path, f'thermo_modify lost error\nvelocity all set 0 0 100\nrun 1000\nprint "{SENTINEL} lost=0"\n')
    with pytest.raises(LiggghtsRunError, match="Lost atoms"):
        LiggghtsProfile().run(run_dir, "in.test")


def test_missing_sentinel_means_not_finished(tmp_path):
    run_dir = _script(tmp_path, "run 10\n")
    with pytest.raises(LiggghtsRunError, match="sentinel"):
        LiggghtsProfile().run(run_dir, "in.test")


def test_lost_count_in_sentinel_fails_the_run(tmp_path):
    run_dir = _script(tmp_path, f'run 10\nprint "{SENTINEL} lost=3"\n')
    with pytest.raises(LiggghtsRunError, match="3 particles lost"):
        LiggghtsProfile().run(run_dir, "in.test")


def test_timeout_stops_the_run(tmp_path):
    run_dir = _script(tmp_path, f'run 500000000\nprint "{SENTINEL} lost=0"\n')
    started = time.monotonic()
    with pytest.raises(LiggghtsRunError, match="timed out"):
        LiggghtsProfile().run(run_dir, "in.test", timeout=2)
    assert time.monotonic() - started < 30


def test_sigint_interrupted_run_is_not_a_success(tmp_path):
    run_dir = _script(tmp_path, f'run 500000000\nprint "{SENTINEL} lost=0"\n')
    profile = LiggghtsProfile()
    with open(run_dir / "screen.txt", "w") as screen:
        proc = subprocess.Popen(["stdbuf", "-oL", profile.binary, "-in", "in.test", "-log", "log.liggghts"],
                                cwd=run_dir, stdout=screen, stderr=subprocess.STDOUT)
        time.sleep(2)
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=60)
    with pytest.raises(LiggghtsRunError, match="interrupted"):
        judge_run(run_dir, returncode=proc.returncode)


def test_interrupt_all_runs_stops_a_run_as_interrupted(tmp_path):
    import threading

    from odec.liggghts.profile import interrupt_all_runs

    run_dir = _script(tmp_path, f'run 500000000\nprint "{SENTINEL} lost=0"\n')
    errors = []
    worker = threading.Thread(target=lambda: _capture(errors, RunFolder(run_dir).run, LiggghtsProfile(),
                                                      script="in.test"))
    worker.start()
    for _ in range(100):
        time.sleep(0.1)
        if (run_dir / "screen.txt").exists() and "Step" in (run_dir / "screen.txt").read_text():
            break
    assert interrupt_all_runs() == 1
    worker.join(timeout=30)
    assert len(errors) == 1 and "interrupted" in str(errors[0])
    import json

    assert json.loads((run_dir / "run.json").read_text())["status"] == "interrupted"


def _capture(errors, func, *args, **kwargs):
    try:
        func(*args, **kwargs)
    except LiggghtsRunError as error:
        errors.append(error)


def test_parallel_script_sets_the_split_and_nothing_else():
    from odec.liggghts.profile import parallel_script, processor_grid

    text = "units si\nprocessors      1 1 1\nregion d block 0 1 0 1 0 1\n"
    out = parallel_script(text, processor_grid(2, "y"))
    assert out == text.replace("processors      1 1 1", "processors      1 2 1")
    assert parallel_script(text, processor_grid(2, "x")).splitlines()[1].split() == ["processors", "2", "1", "1"]


@pytest.mark.parametrize("text, found", [("units si\n", 0), ("processors 1 1 1\nprocessors 1 1 1\n", 2),
                                         ("processors * * *\n", 0)])
def test_parallel_script_needs_one_serial_processors_line(text, found):
    from odec.errors import InputError
    from odec.liggghts.profile import parallel_script

    with pytest.raises(InputError, match=f"in.x: .*found {found}"):
        parallel_script(text, "1 2 1", name="in.x")


@pytest.mark.parametrize("ranks", [0, -1, 1.5, "two", True])
def test_ranks_must_be_a_whole_number_of_cores(ranks):
    from odec.errors import InputError
    from odec.liggghts.profile import check_ranks

    with pytest.raises(InputError, match="ranks"):
        check_ranks(ranks, cores=2)
    with pytest.raises(InputError, match="this machine has 2 cores"):
        check_ranks(3, cores=2)


def test_a_serial_script_runs_on_two_ranks(tmp_path):
    # the one-grain script with the serial processors line a parallel run replaces
    run_dir = _script(tmp_path, f'run 200\nprint "{SENTINEL} lost=0 atoms=${{natoms}}"\n')
    text = (run_dir / "in.test").read_text().replace("units           si\n", "units           si\nprocessors      1 1 1\n")
    (run_dir / "in.test").write_text(text.replace("print", "variable natoms equal atoms\nprint", 1))
    outcome = RunFolder(run_dir).run(LiggghtsProfile(ranks=2), script="in.test")
    assert outcome.ranks == 2 and outcome.sentinel_fields["atoms"] == "1"
    assert "processors      1 2 1" in (run_dir / "in.test.ranks2").read_text()
    assert outcome.steps == 200
    import json

    assert json.loads((run_dir / "run.json").read_text())["mpi_ranks"] == 2
    assert "processors      1 1 1" in (run_dir / "in.test").read_text()  # the keyed script is left as it was
