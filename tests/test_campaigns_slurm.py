"""A campaign through a real single-node SLURM (issue 8): scripts/slurm-local.sh starts munge, MariaDB, slurmdbd,
slurmctld and slurmd on this machine; the campaign's runs go through submitit as a job array."""

import os
import shutil
import subprocess
from pathlib import Path

import pandas as pd
import pytest

from test_campaigns import ODEC, comparable, tiny

REPO = Path(__file__).resolve().parents[1]
pytestmark = [pytest.mark.liggghts, pytest.mark.slurm]


@pytest.fixture(scope="module")
def slurm():
    script = [str(REPO / "scripts" / "slurm-local.sh"), "start"]
    if os.geteuid() != 0:
        if shutil.which("sudo") is None:
            pytest.skip("starting SLURM needs root")
        script = ["sudo", "-n"] + script
    if shutil.which("slurmctld") is None and not os.environ.get("CI"):
        pytest.skip("SLURM not installed (bash scripts/install.sh --test installs it)")
    proc = subprocess.run(["bash"] + script if script[0] != "sudo" else script, capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr
    return True


def test_two_run_campaign_through_slurm_matches_a_local_run(tmp_path, slurm):
    campaign_file = tiny(tmp_path, sigmas="[100, 200]", assemblies=1)
    on_slurm = tmp_path / "slurm-run"
    proc = subprocess.run(ODEC + ["campaign", "run", str(campaign_file), "--output", str(on_slurm), "--executor",
                                  "slurm"], capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr + proc.stdout
    assert "submitted 2 SLURM task(s)" in proc.stderr
    assert sorted(p.name for p in (on_slurm / "slurm").iterdir() if p.is_dir())  # submitit's job folders
    local = tmp_path / "local-run"
    proc = subprocess.run(ODEC + ["campaign", "run", str(campaign_file), "--output", str(local)],
                          capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr
    pd.testing.assert_frame_equal(comparable(pd.read_csv(on_slurm / "results.csv")),
                                  comparable(pd.read_csv(local / "results.csv")))
    status = subprocess.run(ODEC + ["campaign", "status", str(campaign_file), "--output", str(on_slurm)],
                            capture_output=True, text=True, timeout=120)
    assert status.returncode == 0 and "2 done" in status.stdout


def test_a_task_runs_its_test_on_its_cpus_per_task_as_mpi_ranks(tmp_path, slurm):
    """cpus_per_task = 2: the task runs its test as mpirun -np 2, the same numbers as --ranks 2 on this machine."""
    campaign_file = tiny(tmp_path, sigmas="[100]", assemblies=1, extra="\n[execution.slurm]\ncpus_per_task = 2\n")
    on_slurm, local = tmp_path / "slurm-run", tmp_path / "local-run"
    proc = subprocess.run(ODEC + ["campaign", "run", str(campaign_file), "--output", str(on_slurm), "--executor",
                                  "slurm"], capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr + proc.stdout
    assert "each test on 2 MPI ranks" in proc.stderr
    proc = subprocess.run(ODEC + ["campaign", "run", str(campaign_file), "--output", str(local), "--executor",
                                  "local", "--ranks", "2"], capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr
    a, b = pd.read_csv(on_slurm / "results.csv"), pd.read_csv(local / "results.csv")
    assert list(a["mpi_ranks"]) == [2]
    pd.testing.assert_frame_equal(comparable(a), comparable(b))


def test_a_task_killed_by_scancel_is_reported_and_run_again(tmp_path, slurm):
    """scancel of a running task: the campaign reports the SLURM state, the run is 'interrupted', not done, and the
    next 'odec campaign run' runs it to the end."""
    import json
    import time

    campaign_file = tiny(tmp_path, sigmas="[100]", assemblies=1)
    # a slower shear (about a minute of LIGGGHTS, 330,000 steps), so the task is still running when it is cancelled
    # at the start of its settling; the run is repeated to its end below (at inertial number 1e-5 that repeat took
    # 7 of the 10 minutes allowed)
    campaign_file.write_text(campaign_file.read_text().replace("shear_mm = 0.06", "shear_mm = 0.3")
                             .replace("history_rows = 60", "history_rows = 60\ninertial_number = 1e-4"))
    out = tmp_path / "cancelled"
    log = open(tmp_path / "campaign.log", "w")
    proc = subprocess.Popen(ODEC + ["campaign", "run", str(campaign_file), "--output", str(out), "--executor",
                                    "slurm"], stdout=log, stderr=subprocess.STDOUT, text=True)
    deadline = time.time() + 300
    running = None
    while time.time() < deadline and running is None:
        for record in (out / "runs").glob("*/run.json") if (out / "runs").exists() else ():
            screen = record.parent / "screen.txt"
            if json.loads(record.read_text()).get("status") == "running" and screen.exists() and \
                    "ODEC_STAGE settle" in screen.read_text():
                running = record.parent
        time.sleep(0.5)
    assert running is not None, (tmp_path / "campaign.log").read_text()
    jobs = json.loads((out / "slurm" / "jobs.json").read_text())["jobs"]
    subprocess.run(["scancel", jobs[0]["job_id"].split("_")[0]], check=True)
    assert proc.wait(timeout=180) == 1
    log.close()
    text = (tmp_path / "campaign.log").read_text()
    assert "CANCELLED" in text, text
    status = subprocess.run(ODEC + ["campaign", "status", str(campaign_file), "--output", str(out)],
                            capture_output=True, text=True, timeout=120)
    assert status.returncode == 1
    assert "interrupted" in status.stdout and "SLURM task" in status.stdout and "CANCELLED" in status.stdout
    again = subprocess.run(ODEC + ["campaign", "run", str(campaign_file), "--output", str(out)],
                           capture_output=True, text=True, timeout=600)
    assert again.returncode == 0, again.stderr + again.stdout
    assert "1 done" in again.stdout
