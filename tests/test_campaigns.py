"""Campaigns (issue 8): the TOML spec and its errors, hash-keyed runs, real local runs of LIGGGHTS, resuming after
SIGKILL at random moments, a killed LIGGGHTS, two campaign processes at once, status and report."""

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from odec.campaigns.plan import plan_campaign
from odec.campaigns.runner import DONE, run_campaign, survey
from odec.campaigns.spec import load_campaign
from odec.cli import main
from odec.errors import InputError
from odec.shear.executor import earlier_attempts
from odec.shear.run import prepare_run
from odec.shear.setup import derive

REPO = Path(__file__).resolve().parents[1]
ODEC = [sys.executable, "-m", "odec.cli"]

TINY = """
[campaign]
name = "tiny"
description = "tiny sphere tests for the test suite"

[[material]]
name = "spheres"
particles = "spheres"
dissertation = "Rounded particles"

[grid]
normal_stress_kpa = {sigmas}
assemblies = {assemblies}

[box]
grains = 64
length_mm = 1.9
width_mm = 1.9
shear_mm = 0.06

[gradation]
d50_mm = 0.375
cu = 1.2
classes = 3

[numerics]
history_rows = 60

[execution]
workers = 2
"""


def tiny(tmp_path, *, sigmas="[100, 200, 300]", assemblies=2, extra=""):
    path = tmp_path / "tiny.toml"
    path.write_text(TINY.format(sigmas=sigmas, assemblies=assemblies) + extra)
    return path


def comparable(table):
    """A results table without what legitimately differs between two identical runs: wall times."""
    return table.drop(columns=["liggghts_seconds"]).sort_values("key").reset_index(drop=True)


def test_shipped_workflows_load_and_plan():
    for name, runs in (("quick.toml", 8), ("table7_2.toml", 18), ("table7_1.toml", 24)):
        campaign = load_campaign(REPO / "workflows" / name)
        assert len(plan_campaign(campaign)) == runs, name


@pytest.mark.parametrize("text, message", [
    ("[campaign]\nname = 'x'\n", r"needs at least one \[\[material\]\]"),
    ("[campaign]\n[[material]]\nname='a'\nparticles='spheres'\n[grid]\nnormal_stress_kpa=[1]\n", r"\[campaign\]\.name: is required"),
    ("[campaign]\nname='x'\n[[material]]\nname='a'\nparticles='spheres'\n[grid]\nnormal_stress_kpa=[100]\n[box]\ngrain=3\n",
     r"\[box\]: unknown key 'grain'; allowed: gap_mm, grains, length_mm, shear_mm, width_mm"),
    ("[campaign]\nname='x'\n[[material]]\nname='a'\nparticles='spheres'\n[grid]\nnormal_stress_kpa=[100, -5]\n",
     r"\[grid\]\.normal_stress_kpa: item 2 must be > 0"),
    ("[campaign]\nname='x'\n[[material]]\nname='a'\nparticles='spheres'\n[grid]\nnormal_stress_kpa=[100]\n"
     "[execution]\nexecutor='cloud'\n", r"\[execution\]\.executor: must be one of 'local', 'slurm'"),
    ("[campaign]\nname='x'\n[[material]]\nname='../up'\nparticles='spheres'\n[grid]\nnormal_stress_kpa=[100]\n",
     r"\[material #1\]\.name: must be 1-64 letters"),
    ("[campaign]\nname='x'\n[[material]]\nname='a'\nsample='Day\\\"tona'\n[grid]\nnormal_stress_kpa=[100]\n",
     r"\[material #1\]\.sample: sample name .* quotes"),
    ("[campaign]\nname='x'\n[[material]]\nname='a'\nclump_3d='daytona-beach-2d-1'\n[grid]\nnormal_stress_kpa=[100]\n",
     r"\[material #1\]\.clump_3d: 'daytona-beach-2d-1' is a 2D clump"),
    ("[campaign]\nname='x'\n[[material]]\nname='a'\nparticles='spheres'\nclump_3d='daytona-beach-3d-1'\n[grid]\n"
     "normal_stress_kpa=[100]\n", r"\[material #1\]: give exactly one of: particles, sample"),
    ("[campaign]\nname='x'\n[[material]]\nname='a'\nsample='Daytona Beach'\nclump_3d='daytona-beach-3d-1'\n"
     "clump_2d='daytona-beach-2d-1'\n[grid]\nnormal_stress_kpa=[100]\n", r"takes nothing from the library"),
    ("[campaign]\nname='x'\n[[material]]\nname='a'\nparticles='spheres'\n[grid]\nnormal_stress_kpa=[100]\n"
     "[contact]\nfriction='high'\n", r"\[contact\]\.friction: must be a number, got 'high'"),
    ("[campaign]\nname='x'\noutput='../../etc'\n[[material]]\nname='a'\nparticles='spheres'\n[grid]\n"
     "normal_stress_kpa=[100]\n", r"\[campaign\]\.output: may not climb out"),
    ("[campaign]\nname='x'\n[[material]]\nname='a'\nparticles='spheres'\n[grid]\nnormal_stress_kpa=[100]\n"
     "[execution.slurm]\npartition='debug; rm -rf /'\n", r"\[execution\.slurm\]\.partition"),
    ("[campaign\nname='x'\n", "is not valid TOML"),
    ("[campaign]\nname='x'\n[[material]]\nname='a'\nparticles='spheres'\n[grid]\nnormal_stress_kpa=[100]\n"
     "[box]\ngrains=3\nlength_mm=0.5\n", r"make no valid 3D test: box 0.5 x 5.04 mm"),
    ("[campaign]\nname='x'\n[[material]]\nname='a'\nparticles='spheres'\n[grid]\nnormal_stress_kpa=[100]\n"
     "[box]\ngrains=90000\n", r"make no valid 3D test: 90000 grains .* taller than the box is wide"),
])
def test_bad_campaign_files_name_the_key(tmp_path, text, message):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(InputError, match=message):
        plan_campaign(load_campaign(path))


def test_a_sample_with_a_clump_takes_it_in_that_dimension_only():
    # the main job's Daytona: the 20-sphere clump in 3D, the library's 2D clumps of the sample in 2D; each run is
    # planned as the campaign that has that shape alone plans it (the clump study, table 7.1), key for key
    def plan(name):
        return plan_campaign(load_campaign(REPO / "workflows" / name))

    quick = {(r.material, r.dimension, r.sigma_kpa): r for r in plan("quick.toml")}
    clumps = {r.sigma_kpa: r for r in plan("clumps/daytona-3d-s20-i2e-3.toml") if r.assembly == 1}
    table7_1 = {r.sigma_kpa: r for r in plan("table7_1.toml") if r.material == "daytona" and r.assembly == 1}
    for sigma in (150.0, 200.0):
        assert quick["daytona", 3, sigma].key == clumps[sigma].key
        assert quick["daytona", 3, sigma].source_clump_text == clumps[sigma].source_clump_text
        assert quick["daytona", 2, sigma].key == table7_1[sigma].key
    # and the report says which clump each dimension took
    assert "daytona-3d-s20.multisphere (20 spheres) in place of the library's" in quick["daytona", 3, 150.0].note
    assert "table 7.5" in quick["daytona", 2, 150.0].note


def test_run_keys_change_only_with_what_defines_the_run(tmp_path):
    first = {r.label: r.key for r in plan_campaign(load_campaign(tiny(tmp_path)))}
    assert len(set(first.values())) == 6
    # 200 and 200.0 are the same run; a new stress adds runs and leaves the others alone
    again = {r.label: r.key for r in plan_campaign(load_campaign(tiny(tmp_path, sigmas="[100.0, 200, 300, 400]")))}
    assert {k: again[k] for k in first} == first and len(again) == 8
    # a changed contact setting changes every key
    changed = {r.label: r.key for r in plan_campaign(load_campaign(tiny(tmp_path, extra="[contact]\nfriction = 0.4\n")))}
    assert not set(changed.values()) & set(first.values())


@pytest.mark.parametrize("constant, value", [("SKIN_FRACTION", 0.2), ("SERVO_GAIN", {"hertz": 1.0, "hooke/stiffness": 1.0}),
                                             ("FILL_VOLUME_FRACTION", {True: 0.25, False: 0.3})])
def test_run_keys_follow_what_liggghts_reads(tmp_path, monkeypatch, constant, value):
    # a module constant that changes the rendered inputs (not the settings) makes new runs: no stale result is
    # taken for one made with other inputs
    import odec.shear.setup as setup

    first = {r.label: r.key for r in plan_campaign(load_campaign(tiny(tmp_path)))}
    monkeypatch.setattr(setup, constant, value)
    changed = {r.label: r.key for r in plan_campaign(load_campaign(tiny(tmp_path)))}
    assert not set(changed.values()) & set(first.values())
    # and the key recorded in a prepared run folder is the planned one
    run = plan_campaign(load_campaign(tiny(tmp_path)))[0]
    prepare_run(run.settings, run.shape, tmp_path / "run")
    assert json.loads((tmp_path / "run" / "run.json").read_text())["key"] == run.key


def _start(campaign_file, out, *extra):
    return subprocess.Popen(ODEC + ["campaign", "run", str(campaign_file), "--output", str(out), *extra],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _attempts(out, *, live=False):
    """{run key: attempt id} of every completed run. ``live``: a campaign is running, and may be clearing a run
    folder for a new attempt as we look."""
    found = {}
    for record in (Path(out) / "runs").glob("*/run.json"):
        try:
            data = json.loads(record.read_text())
        except FileNotFoundError:
            if live:
                continue
            raise
        if data.get("status") == "complete" and "attempt" in data:
            found[data["key"]] = data["attempt"]
    return found


@pytest.mark.liggghts
def test_sigkill_at_random_moments_resumes_to_the_same_results(tmp_path):
    campaign_file = tiny(tmp_path)
    reference_out = tmp_path / "uninterrupted"
    started = time.monotonic()
    proc = _start(campaign_file, reference_out)
    _, err = proc.communicate(timeout=900)
    assert proc.returncode == 0, err
    whole = time.monotonic() - started
    reference = pd.read_csv(reference_out / "results.csv")
    assert len(reference) == 6

    out = tmp_path / "killed"
    rng = np.random.default_rng(7)
    kept = {}
    kills = 0
    finished_at_kill = []
    for _ in range(12):
        proc = _start(campaign_file, out)
        if rng.random() < 0.6:  # mostly let a run finish first, so the campaign makes progress between kills
            deadline = time.monotonic() + whole
            while (len(_attempts(out, live=True)) <= len(kept) and time.monotonic() < deadline
                   and proc.poll() is None):
                time.sleep(0.05)
            time.sleep(float(rng.uniform(0.0, 0.1)) * whole)  # then a random moment: mid-run, mid-write, ...
        else:
            time.sleep(float(rng.uniform(0.05, 0.4)) * whole)
        if proc.poll() is not None:
            continue
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        kills += 1
        time.sleep(0.3)  # LIGGGHTS dies with its parent
        attempts = _attempts(out)
        assert all(attempts[k] == v for k, v in kept.items()), "a finished run was redone"
        kept = attempts
        finished_at_kill.append(len(kept))
        for path in (out / "runs").glob("*/run.json"):
            json.loads(path.read_text())  # never half written
        if (out / "results.csv").exists():
            pd.read_csv(out / "results.csv")
        if kills >= 6 or len(kept) == 6:
            break
    # killed at least 5 times, at least twice with some runs finished and some not
    assert kills >= 5 and sum(0 < n < 6 for n in finished_at_kill) >= 2, finished_at_kill
    orphans = _liggghts_running_in(out)
    assert not orphans, f"an orphan LIGGGHTS survived: {orphans}"
    proc = _start(campaign_file, out)
    _, err = proc.communicate(timeout=900)
    assert proc.returncode == 0, err
    assert all(_attempts(out)[k] == v for k, v in kept.items())
    pd.testing.assert_frame_equal(comparable(pd.read_csv(out / "results.csv")), comparable(reference))
    assert main(["campaign", "status", str(campaign_file), "--output", str(out)]) == 0


def _liggghts_running_in(folder):
    """The PIDs of the live LIGGGHTS processes (zombies, dead but not yet reaped by init, are left out) whose working
    directory lies inside ``folder``: this campaign's, not another LIGGGHTS job's on the same machine."""
    folder = Path(folder).resolve()
    found = []
    for proc in Path("/proc").glob("[0-9]*"):
        try:
            text = (proc / "stat").read_text()
            cwd = Path(os.readlink(proc / "cwd"))
        except OSError:
            continue
        name, state = text[text.index("(") + 1:text.rindex(")")], text[text.rindex(")") + 2]
        if "liggghts" in name.lower() and state != "Z" and cwd.is_relative_to(folder):
            found.append(int(proc.name))
    return found


@pytest.mark.liggghts
def test_killed_liggghts_is_reported_interrupted_and_rerun(tmp_path, capsys):
    campaign_file = tiny(tmp_path, sigmas="[150]", assemblies=1)
    out = tmp_path / "out"
    proc = _start(campaign_file, out, "--workers", "1")
    pid = None
    for _ in range(300):
        time.sleep(0.1)
        pids = _liggghts_running_in(out)
        if pids:
            pid = pids[0]
            break
    assert pid is not None, "LIGGGHTS did not start"
    os.kill(pid, signal.SIGKILL)
    printed, err = proc.communicate(timeout=300)
    assert proc.returncode == 1
    assert "interrupted (killed by signal 9)" in printed + err
    campaign = load_campaign(campaign_file, output=out)
    (state,) = survey(campaign, plan_campaign(campaign))
    assert state.status == "interrupted" and "signal 9" in state.reason
    assert main(["campaign", "status", str(campaign_file), "--output", str(out)]) == 1
    assert "interrupted" in capsys.readouterr().out
    proc = _start(campaign_file, out)
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 0, err
    (state,) = survey(campaign, plan_campaign(campaign))
    assert state.status == DONE
    # the retry ran in a cleaned folder, but the killed attempt's reason is kept beside it
    (earlier,) = earlier_attempts(out / "runs" / state.run.key)
    assert earlier["status"] == "interrupted" and "signal 9" in earlier["reason"]
    assert main(["campaign", "status", str(campaign_file), "--output", str(out)]) == 0
    assert "after 1 failed or interrupted attempt, the last: interrupted (killed by signal 9)" in (
        capsys.readouterr().out)


@pytest.mark.liggghts
def test_two_campaign_processes_never_run_a_run_twice(tmp_path):
    campaign_file = tiny(tmp_path, sigmas="[100, 200]", assemblies=2)
    out = tmp_path / "out"
    procs = [_start(campaign_file, out, "--workers", "1") for _ in range(2)]
    for proc in procs:
        _, err = proc.communicate(timeout=900)
        assert proc.returncode == 0, err
    records = [json.loads(p.read_text()) for p in (out / "runs").glob("*/run.json")]
    assert len(records) == 4 and all(r["status"] == "complete" for r in records)
    # each run directory holds one LIGGGHTS log of one run: its sentinel printed once
    for record in (out / "runs").glob("*/screen.txt"):
        assert record.read_text().count("ODEC_RUN_COMPLETE") == 1
    assert len(pd.read_csv(out / "results.csv")) == 4


@pytest.mark.liggghts
def test_report_lists_angles_spread_and_dissertation_tables(tmp_path):
    campaign_file = tiny(tmp_path, sigmas="[100, 200]", assemblies=2)
    out = tmp_path / "out"
    campaign = load_campaign(campaign_file, output=out)
    states = run_campaign(campaign, plan_campaign(campaign), workers=2, progress=False)
    assert all(s.status == DONE for s in states)
    assert main(["campaign", "report", str(campaign_file), "--output", str(out)]) == 0
    report = (out / "report" / "report.md").read_text()
    angles = pd.read_csv(out / "report" / "angles.csv")
    (row,) = angles.itertuples()
    assert row.assemblies == 2 and np.isfinite(row.phi_peak_ci95_deg) and row.phi_peak_sd_deg >= 0
    assert 5 < row.phi_peak_mean_deg < 60
    assert "Dissertation table 7.2" in report and "25.0 - 26.6" in report and "118.04" in report
    assert "Rounded particles" in report
    # a 64-grain sample in 1.9 mm is far below ASTM D3080's rule, and two assemblies are too few for an interval
    caveats = report.split("## What is and is not converged")[1].split("## ")[0]
    assert "below ASTM D3080's 10 and 6" in caveats and "spheres 3D, 64 grains" in caveats
    assert not angles["meets_astm_d3080"].any() and angles["width_per_largest_grain"].iloc[0] < 10
    html = (out / "report" / "report.html").read_text()
    for png in ("envelopes.png", "curves-spheres-3d.png"):
        assert (out / "report" / png).stat().st_size > 1000 and png in html


@pytest.mark.liggghts
def test_a_campaign_folder_is_a_signac_workspace_and_stale_runs_are_cleaned(tmp_path, capsys):
    """signac reads the campaign as a project (state points in every run folder); 'campaign clean' lists, then
    with --yes removes, run folders edited out of the campaign."""
    import signac

    campaign_file = tiny(tmp_path, sigmas="[100, 200]", assemblies=1)
    out = tmp_path / "out"
    assert main(["campaign", "run", str(campaign_file), "--output", str(out)]) == 0
    project = signac.get_project(str(out))
    jobs = list(project.find_jobs({"material": "spheres", "sigma_kpa": 200.0}))
    assert len(jobs) == 1 and len(project) == 2
    (job,) = jobs
    assert job.sp["dimension"] == 3 and job.sp["settings"]["grains"] == 64
    assert (Path(job.path) / "history.csv").exists()  # the job folder is the run folder
    # edit 200 kPa out of the campaign: its folder is stale
    campaign_file.write_text(campaign_file.read_text().replace("[100, 200]", "[100]"))
    stale = out / "runs" / job.sp["key"]
    assert main(["campaign", "clean", str(campaign_file), "--output", str(out)]) == 0
    assert str(stale) in capsys.readouterr().out and stale.exists()
    assert main(["campaign", "clean", str(campaign_file), "--output", str(out), "--yes"]) == 0
    assert not stale.exists() and len(list((out / "runs").iterdir())) == 1
    assert len(signac.get_project(str(out))) == 1
    assert main(["campaign", "status", str(campaign_file), "--output", str(out)]) == 0


@pytest.mark.liggghts
def test_only_runs_just_the_named_runs_and_reproduces_them(tmp_path):
    """--only LABEL re-runs one run into another folder: the same peak (LIGGGHTS is deterministic here)."""
    campaign_file = tiny(tmp_path, sigmas="[100, 200]", assemblies=1)
    full, one = tmp_path / "full", tmp_path / "one"
    assert main(["campaign", "run", str(campaign_file), "--output", str(full)]) == 0
    assert main(["campaign", "run", str(campaign_file), "--output", str(one), "--only",
                 "spheres-3d-200kPa-a1"]) == 0
    a, b = pd.read_csv(full / "results.csv"), pd.read_csv(one / "results.csv")
    assert list(b["label"]) == ["spheres-3d-200kPa-a1"]
    mine = a.set_index("label").loc["spheres-3d-200kPa-a1"]
    assert b.iloc[0]["key"] == mine["key"] and b.iloc[0]["seed"] == mine["seed"]
    assert b.iloc[0]["tau_peak_kpa"] == pytest.approx(mine["tau_peak_kpa"], rel=0.01)
    assert main(["campaign", "run", str(campaign_file), "--only", "nope", "--output", str(one)]) == 1
    # the same run on two MPI ranks: the same key, its ranks in the table (another realisation of the test)
    two = tmp_path / "two"
    assert main(["campaign", "run", str(campaign_file), "--output", str(two), "--ranks", "2", "--only",
                 "spheres-3d-200kPa-a1"]) == 0
    c = pd.read_csv(two / "results.csv")
    assert c.iloc[0]["key"] == mine["key"] and c.iloc[0]["mpi_ranks"] == 2 and set(a["mpi_ranks"]) == {1}
    assert c.iloc[0]["grains"] == mine["grains"] and abs(c.iloc[0]["sigma_error_pct"]) < 2


@pytest.mark.liggghts
def test_a_committed_table_7_2_run_re_run_alone_gives_its_committed_peak(tmp_path):
    """Issue 14: a committed run re-run with --only gives its committed peak within 1 %. A sphere run of table 7.2
    (800 grown spheres, 1.6 mm, about 20 s): spheres reproduce across machines, clump runs do not
    (docs/validation/table7_2/), so the committed Daytona rows are compared by their assemblies instead."""
    committed = pd.read_csv(REPO / "docs" / "validation" / "table7_2" / "results.csv", dtype={"key": str})
    mine = committed.set_index("label").loc["spheres-3d-200kPa-a1"]
    out = tmp_path / "rerun"
    assert main(["campaign", "run", str(REPO / "workflows" / "table7_2.toml"), "--output", str(out), "--only",
                 "spheres-3d-200kPa-a1"]) == 0
    again = pd.read_csv(out / "results.csv", dtype={"key": str}).iloc[0]
    assert again["key"] == mine["key"] and again["accepted"] and again["peak_kind"] == mine["peak_kind"]
    assert again["tau_peak_kpa"] == pytest.approx(mine["tau_peak_kpa"], rel=0.01)
    assert again["void_ratio_consolidated"] == pytest.approx(mine["void_ratio_consolidated"], rel=0.01)


def test_ranks_that_are_not_a_positive_whole_number_are_refused_on_slurm_too(tmp_path, capsys):
    campaign_file = tiny(tmp_path, sigmas="[100]", assemblies=1)
    assert main(["campaign", "run", str(campaign_file), "--output", str(tmp_path / "out"), "--executor", "slurm",
                 "--ranks", "0"]) == 1
    assert "ranks (MPI processes per run) must be >= 1" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_a_grains_axis_scales_the_box_at_the_same_proportions_and_shear_fraction(tmp_path):
    path = tiny(tmp_path, sigmas="[100]", assemblies=1)
    path.write_text(path.read_text().replace("assemblies = 1", "assemblies = 1\ngrains = [4096, 64, 512]"))
    campaign = load_campaign(path)
    assert campaign.grain_counts == (64, 512, 4096)
    runs = plan_campaign(campaign)
    assert [r.label for r in runs] == ["spheres-3d-64g-100kPa-a1", "spheres-3d-512g-100kPa-a1",
                                       "spheres-3d-4096g-100kPa-a1"]
    by_grains = {r.grains: r.settings for r in runs}
    assert by_grains[64].box_length_mm == 1.9 and by_grains[64].shear_mm == pytest.approx(0.06)
    assert by_grains[512].box_length_mm == pytest.approx(3.8) and by_grains[512].box_width_mm == pytest.approx(3.8)
    assert by_grains[4096].box_length_mm == pytest.approx(7.6) and by_grains[4096].shear_mm == pytest.approx(0.24)
    # the same proportions: the sample height grows with the box
    heights = {n: derive(s, runs[0].shape).estimated_height_m * 1e3 for n, s in by_grains.items()}
    for n, s in by_grains.items():
        assert heights[n] / s.box_length_mm == pytest.approx(heights[64] / 1.9)
    path.write_text(path.read_text().replace("grains = [4096, 64, 512]", "grains = [64, 64]"))
    with pytest.raises(InputError, match=r"\[grid\]\.grains: grain counts must differ"):
        load_campaign(path)
    for bad, message in (("[64, 2.5]", "item 2 must be a whole number"), ("[64, -3]", "item 2 must be > 1"),
                         ("[64, 10000000]", "at most 1000000"), ("'many'", "must be")):
        path.write_text(re.sub(r"grains = \[.*\]|grains = '.*'", f"grains = {bad}", path.read_text(), count=1))
        with pytest.raises(InputError, match=r"\[grid\]\.grains: .*" + re.escape(message)):
            load_campaign(path)


@pytest.mark.liggghts
def test_a_size_study_reports_one_row_per_grain_count_and_a_size_plot(tmp_path):
    path = tiny(tmp_path, sigmas="[100, 200]", assemblies=1)
    path.write_text(path.read_text().replace("assemblies = 1", "assemblies = 1\ngrains = [64, 100]"))
    out = tmp_path / "out"
    assert main(["campaign", "run", str(path), "--output", str(out)]) == 0
    assert main(["campaign", "report", str(path), "--output", str(out)]) == 0
    angles = pd.read_csv(out / "report" / "angles.csv")
    assert list(angles["grains"]) == [64, 100] and angles["phi_peak_mean_deg"].notna().all()
    results = pd.read_csv(out / "results.csv")
    assert sorted(results["grains"]) == [64, 64, 100, 100]
    report = (out / "report" / "report.md").read_text()
    assert "size.png" in report and "curves-spheres-3d-100g.png" in report
    assert (out / "report" / "size.png").stat().st_size > 1000


def test_the_report_says_which_samples_fall_short_of_astm_d3080_and_how(tmp_path):
    """Each of ASTM D3080's two rules is named only when a sample breaks it: too few grains across or high, and less
    than twice as wide as thick."""
    from odec.campaigns.report import convergence_notes

    campaign = load_campaign(tiny(tmp_path, assemblies=3))
    row = {"material": "spheres", "dimension": 3, "peaks_not_reached": 0, "tests": 9, "tests_planned": 9,
           "tests_rejected": 0}
    table = pd.DataFrame([dict(row, grains=800, width_per_largest_grain=7.8, height_per_largest_grain=3.8),
                          dict(row, grains=50000, width_per_largest_grain=40.0, height_per_largest_grain=25.0),
                          dict(row, grains=40000, width_per_largest_grain=40.0, height_per_largest_grain=7.5)])
    notes = convergence_notes(campaign, table)
    assert len(notes) == 2
    assert notes[0].startswith("spheres 3D, 800 grains") and "below ASTM D3080's 10 and 6" in notes[0]
    assert notes[1].startswith("spheres 3D, 50000 grains") and "less than 2 times as wide as it is high" in notes[1]
    assert "every sample meets ASTM D3080" in convergence_notes(campaign, table.iloc[2:])[0]


def test_the_report_says_when_the_peaks_lie_far_from_a_line_through_the_origin(tmp_path):
    # the main job's 200-clump Daytona sample, 1.4 largest grains high: tau/sigma 2.07 at 100 kPa and 1.39 at 200
    from odec.campaigns.report import ORIGIN_ENVELOPE_MIN_R2, convergence_notes

    campaign = load_campaign(tiny(tmp_path, assemblies=3))
    row = {"material": "daytona", "dimension": 3, "grains": 40000, "peaks_not_reached": 0, "tests": 9,
           "tests_planned": 9, "tests_rejected": 0, "width_per_largest_grain": 40.0, "height_per_largest_grain": 7.5}
    poor = pd.DataFrame([dict(row, r2_peak_pooled=-0.44, c_peak_pooled_kpa=135.6)])
    notes = convergence_notes(campaign, poor)
    assert len(notes) == 1 and notes[0].startswith("daytona 3D, 40000 grains: the peaks lie far from a line")
    assert "R² -0.44" in notes[0] and "136 kPa" in notes[0]
    fair = pd.DataFrame([dict(row, r2_peak_pooled=ORIGIN_ENVELOPE_MIN_R2, c_peak_pooled_kpa=20.0)])
    assert "every sample meets ASTM D3080" in convergence_notes(campaign, fair)[0]


def test_runs_start_costliest_first_or_assembly_by_assembly():
    from odec.shear.executor import estimated_cost, start_order

    runs = plan_campaign(load_campaign(REPO / "workflows" / "table7_2.toml"))
    by_cost = start_order(runs)
    assert sorted(map(estimated_cost, by_cost), reverse=True) == [estimated_cost(r) for r in by_cost]
    assert by_cost[0].material == "daytona" and by_cost[-1].material == "spheres"
    by_assembly = start_order(runs, "assembly")
    assert [r.assembly for r in by_assembly] == sorted(r.assembly for r in runs)
    first = [r for r in by_assembly if r.assembly == 1]
    assert [r.material for r in first] == ["daytona"] * 3 + ["spheres"] * 3  # the costliest first within it
    assert sorted(r.key for r in by_assembly) == sorted(r.key for r in runs)
    with pytest.raises(InputError, match="run order must be one of cost, assembly"):
        start_order(runs, "random")
