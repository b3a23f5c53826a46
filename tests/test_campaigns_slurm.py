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
