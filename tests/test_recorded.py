"""Recorded results (odec.campaigns.recorded): runs whose folders are gone enter a campaign from a results.csv row
of the same key. Checked against the committed validation of the size study: its own rows give back its angles."""

import math
from pathlib import Path

import pandas as pd
import pytest

from odec.campaigns.plan import plan_campaign
from odec.campaigns.recorded import is_recorded, read_recorded, with_recorded
from odec.campaigns.report import angle_table, write_report
from odec.campaigns.runner import DONE, run_campaign, survey
from odec.campaigns.spec import load_campaign
from odec.cli import main
from odec.errors import InputError

REPO = Path(__file__).resolve().parents[1]
STUDY = REPO / "workflows" / "size" / "spheres-3d.toml"
COMMITTED = REPO / "docs" / "validation" / "rev" / "spheres-3d"


@pytest.fixture
def study(tmp_path):
    campaign = load_campaign(STUDY, output=tmp_path / "study")
    return campaign, plan_campaign(campaign)


def test_recorded_rows_give_back_the_committed_angles(study):
    campaign, runs = study
    recorded = read_recorded([COMMITTED / "results.csv"], runs)
    assert len(recorded) == len(runs) == 45  # 5 sizes x 3 stresses x 3 assemblies, every key committed
    states = with_recorded(survey(campaign, runs), recorded)  # an empty folder: every run from its row
    assert all(s.status == DONE and is_recorded(s) for s in states)
    table = angle_table(campaign, states)
    committed = pd.read_csv(COMMITTED / "angles.csv")
    for column in ("tests", "tests_rejected", "peaks_not_reached", "grains", "phi_peak_mean_deg",
                   "phi_peak_ci95_deg", "phi_residual_mean_deg", "phi_peak_pooled_deg", "void_ratio_consolidated_mean",
                   "dz_min_mean_mm", "dilation_angle_mean_deg"):
        assert table[column].tolist() == pytest.approx(committed[column].tolist(), rel=1e-9, abs=1e-12), column
    assert table["per_assembly_phi_peak_deg"].tolist() == committed["per_assembly_phi_peak_deg"].tolist()


def test_a_campaign_whose_runs_are_all_recorded_runs_nothing_and_reports_them(study, capsys):
    campaign, runs = study
    small = [r for r in runs if r.grains == 200]
    recorded = read_recorded([COMMITTED / "results.csv"], small)
    # no LIGGGHTS process starts: there is nothing left to run
    states = run_campaign(campaign, small, progress=False, recorded=recorded, profile=object())
    assert [s.status for s in states] == [DONE] * 9
    assert "9 done (9 from recorded results), 0 to run" in capsys.readouterr().err
    results = pd.read_csv(campaign.output / "results.csv", dtype={"key": str})
    committed = pd.read_csv(COMMITTED / "results.csv", dtype={"key": str}).set_index("key").loc[results["key"]]
    assert results["tau_peak_kpa"].tolist() == committed["tau_peak_kpa"].tolist()
    assert results["accepted"].tolist() == committed["accepted"].tolist()
    assert set(results["recorded_from"]) == {str(COMMITTED / "results.csv")}
    paths = write_report(campaign, states)
    report = (campaign.output / "report" / "report.md").read_text()
    assert "## Runs taken from recorded results" in report and "spheres-3d-200g-150kPa-a1" in report
    assert not any(p.name.startswith(("curves-", "sample-")) for p in paths)  # no history, no dump to draw


def test_the_command_line_takes_recorded_results_for_status_and_report(tmp_path, capsys):
    out = tmp_path / "study"
    code = main(["campaign", "status", str(STUDY), "--output", str(out), "--recorded",
                 str(COMMITTED / "results.csv"), "--only", "spheres-3d-400g-150kPa-a1", "spheres-3d-400g-200kPa-a1"])
    assert code == 0
    captured = capsys.readouterr()
    assert "2 run(s) of the campaign found" in captured.err and "spheres-3d-400g-150kPa-a1" in captured.out
    assert main(["campaign", "report", str(STUDY), "--output", str(out), "--recorded",
                 str(COMMITTED / "results.csv")]) == 0
    assert "Runs taken from recorded results" in (out / "report" / "report.md").read_text()


def _table(tmp_path, rows, name="results.csv"):
    path = tmp_path / name
    pd.DataFrame(rows).to_csv(path, index=False)
    return path


def test_bad_recorded_tables_are_refused_naming_the_file(study, tmp_path):
    campaign, runs = study
    committed = pd.read_csv(COMMITTED / "results.csv", dtype={"key": str})
    first = committed.iloc[0].to_dict()
    with pytest.raises(InputError, match="cannot be read"):
        read_recorded([tmp_path / "missing.csv"], runs)
    (tmp_path / "other.csv").write_text("a,b\n1,2\n")
    with pytest.raises(InputError, match="other.csv.*lack the column"):
        read_recorded([tmp_path / "other.csv"], runs)
    with pytest.raises(InputError, match="appears twice"):
        read_recorded([_table(tmp_path, [first, first])], runs)
    relabelled = dict(first, label="spheres-3d-200g-250kPa-a1")
    with pytest.raises(InputError, match="but the campaign's run of that key is"):
        read_recorded([_table(tmp_path, [relabelled])], runs)
    broken = dict(first, tau_peak_kpa=math.nan)
    recorded = read_recorded([_table(tmp_path, [broken], "broken.csv")], runs)
    with pytest.raises(InputError, match="broken.csv.*tau_peak_kpa.*not finite"):
        with_recorded(survey(campaign, runs), recorded)
    hostile = dict(first, mpi_ranks="2; rm -rf /")
    recorded = read_recorded([_table(tmp_path, [hostile], "hostile.csv")], runs)
    with pytest.raises(InputError, match="hostile.csv.*mpi_ranks.*is not a number"):
        with_recorded(survey(campaign, runs), recorded)
    recorded = read_recorded([_table(tmp_path, [dict(first, mpi_ranks=2.5)], "half.csv")], runs)
    with pytest.raises(InputError, match="half.csv.*mpi_ranks.*whole number"):
        with_recorded(survey(campaign, runs), recorded)
    # optional columns left empty read as unknown seconds and one rank, as in tables older than them
    bare = dict(first, liggghts_seconds=math.nan, mpi_ranks=math.nan)
    states = with_recorded(survey(campaign, runs), read_recorded([_table(tmp_path, [bare], "bare.csv")], runs))
    taken = [s for s in states if s.status == DONE]
    assert len(taken) == 1 and taken[0].liggghts_seconds is None and taken[0].mpi_ranks == 1
    # rows of other campaigns' runs are ignored, not taken
    assert read_recorded([_table(tmp_path, [dict(first, key="0123456789ab")], "foreign.csv")], runs) == {}



def test_a_size_study_takes_the_tests_of_a_campaign_that_ran_one_size_alone(tmp_path):
    """Table 7.1's 416-grain Daytona tests as first committed (each step's force in the servo) are the 2D size
    study's 416-grain tests, key for key: its rows, labelled without the grains token, are taken; a row labelled
    with another size is still refused."""
    runs = plan_campaign(load_campaign(REPO / "workflows" / "size" / "daytona-2d.toml", output=tmp_path / "study"))
    table = REPO / "docs" / "validation" / "servo" / "table7_1-step" / "results.csv"
    recorded = read_recorded([table], runs)
    taken = {run.label for run in runs if run.key in recorded}
    assert taken == {f"daytona-2d-416g-{s}kPa-a{k}" for s in (50, 100, 150, 200) for k in (1, 2, 3)}
    assert {row["label"] for _, row in recorded.values()} == {label.replace("-416g-", "-") for label in taken}
    other_size = pd.read_csv(table, dtype={"key": str}).replace({"daytona-2d-50kPa-a1": "daytona-2d-832g-50kPa-a1"})
    with pytest.raises(InputError, match="but the campaign's run of that key is"):
        read_recorded([_table(tmp_path, other_size.to_dict("records"))], runs)
