"""The committed validation stays reproducible: every workflow behind a committed results table still plans the
runs of that table, key for key (the same input files), so `--only` and `--recorded` find them and a change of
odec that would alter a committed run's inputs (a template, a constant, a protocol's default) shows here."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from odec.campaigns.plan import plan_campaign
from odec.campaigns.spec import load_campaign

REPO = Path(__file__).resolve().parents[1]
VALIDATION = REPO / "docs" / "validation"


def _committed_table(campaign):
    """The committed results.csv of a workflow: docs/validation/ + its output under odec-campaigns/ (a campaign
    written elsewhere, the main job: + its name), or, for the sensitivity runs,
    docs/validation/sensitivity/reports/NAME-results.csv."""
    parts = Path(campaign.output).parts
    folder = Path(*parts[1:]) if parts[0] == "odec-campaigns" else Path(campaign.name)  # odec-campaigns/X -> X
    for path in (VALIDATION / folder / "results.csv",
                 VALIDATION / folder.parent / "reports" / f"{folder.name}-results.csv"):
        if path.exists():
            return path
    return None


WORKFLOWS = sorted(p.relative_to(REPO).as_posix() for p in (REPO / "workflows").rglob("*.toml"))
COMMITTED = [w for w in WORKFLOWS if _committed_table(load_campaign(REPO / w)) is not None]


def test_the_committed_validation_covers_the_shipped_studies():
    assert {"workflows/quick.toml", "workflows/table7_1.toml", "workflows/table7_2.toml",
            "workflows/size/spheres-3d.toml", "workflows/size/daytona-3d.toml", "workflows/size/discs-2d.toml",
            "workflows/size/daytona-2d.toml",
            "workflows/calibration/rounded-mu-0.25.toml", "workflows/sensitivity/base.toml"} <= set(COMMITTED)


@pytest.mark.parametrize("workflow", COMMITTED)
def test_a_committed_table_is_planned_by_its_workflow_key_for_key(workflow):
    campaign = load_campaign(REPO / workflow)
    table = pd.read_csv(_committed_table(campaign), dtype={"key": str, "label": str})
    planned = {run.key: run.label for run in plan_campaign(campaign)}
    missing = [f"{label} ({key})" for key, label in zip(table["key"], table["label"]) if planned.get(key) != label]
    assert not missing, f"{workflow}: committed runs no longer planned: {missing}"


def test_the_main_job_gave_the_committed_validation_runs_it_is_made_of():
    """Each test of the main job is a validation test, key for key (tests/test_campaigns.py); run in a fresh
    clone, it gave each one's committed peak and state again (docs/validation/quick/)."""
    quick = pd.read_csv(VALIDATION / "quick" / "results.csv", dtype={"key": str})
    committed = pd.concat([pd.read_csv(VALIDATION / name / "results.csv", dtype={"key": str})
                           for name in ("table7_1", "table7_2", "clumps/daytona-3d-s20-i2e-3")])
    pairs = quick.merge(committed, on="key", suffixes=("", "_validation"))
    assert len(pairs) == len(quick) == 8
    for column in ("tau_peak_kpa", "displacement_at_peak_mm", "sigma_measured_kpa", "peak_reached", "accepted"):
        assert (pairs[column] == pairs[f"{column}_validation"]).all(), column


@pytest.mark.parametrize("script", ["size_summary", "calibration_summary", "sensitivity_summary",
                                    "prediction_summary", "clump_summary", "dimension_summary", "servo_summary",
                                    "conversion_summary", "speed_summary", "assemblies_summary"])
def test_the_validation_pages_print_what_their_committed_tables_hold(script, monkeypatch):
    """Each summary page's tables are what its script makes of the committed reports: no number typed by hand."""
    import importlib

    monkeypatch.syspath_prepend(str(REPO / "scripts"))
    module = importlib.import_module(script)
    assert module.page_text() == module.PAGE.read_text(), (
        f"{module.PAGE.relative_to(REPO)} is not what scripts/{script}.py makes of the committed reports; run it")


def test_the_dissertation_grid_pages_print_what_their_committed_tables_hold(monkeypatch):
    import importlib

    monkeypatch.syspath_prepend(str(REPO / "scripts"))
    module = importlib.import_module("table_summary")
    for page in module.PAGES:
        assert module.page_text(page) == page.read_text(), (
            f"{page.relative_to(REPO)} is not what scripts/table_summary.py makes of the committed tables; run it")


@pytest.mark.parametrize("workflow", WORKFLOWS)
def test_every_shipped_workflow_plans_samples_at_least_twice_as_wide_as_high(workflow):
    """ASTM D3080's width to thickness ratio, as docs/shear.md says every shipped workflow keeps."""
    from odec.shear.setup import sample_size

    campaign = load_campaign(REPO / workflow)
    thick = {run.label for run in plan_campaign(campaign) if sample_size(run.settings, run.shape).too_thick}
    assert not thick, f"{workflow}: samples less than twice as wide as high: {sorted(thick)}"


def test_the_clump_study_differs_from_table_7_2_in_the_clump_alone(monkeypatch):
    """workflows/clumps/daytona-3d.toml: its 39-sphere runs are table 7.2's Daytona runs at 4e-3 (the speed the
    study ran at) key for key, its re-clumped variants have their settings to the last field, and its clump files
    are what scripts/clump_variants.py makes."""
    import importlib

    at_4e3 = load_campaign(REPO / "workflows" / "speed" / "table7_2-i4e-3.toml")
    table72 = {run.label: run for run in plan_campaign(at_4e3) if run.material == "daytona"}
    runs = plan_campaign(load_campaign(REPO / "workflows" / "clumps" / "daytona-3d.toml"))
    assert len(runs) == 36
    for run in runs:
        twin = table72[run.label.replace(run.material, "daytona", 1)]
        assert run.settings.as_dict() == twin.settings.as_dict()
        assert (run.key == twin.key) == (run.material == "daytona")
    spheres = {run.material: len(run.shape.radii) for run in runs}
    assert spheres == {"daytona": 39, "daytona-s30": 30, "daytona-s20": 20, "daytona-s10": 10}

    monkeypatch.syspath_prepend(str(REPO / "scripts"))
    module = importlib.import_module("clump_variants")
    for row in module.variants()[1:]:
        assert (module.CLUMPS / f"{row['name']}.multisphere").read_text() == row["text"], row["name"]


def test_the_fluctuation_script_reads_a_curve_four_ways(monkeypatch):
    """scripts/curve_fluctuation.py: a plateau at 50 kPa with one excursion to 80 kPa lasting 0.02 mm. The maximum
    is the excursion's, the 0.1 mm running mean spreads it out, the plateau mean is the level."""
    import importlib

    monkeypatch.syspath_prepend(str(REPO / "scripts"))
    module = importlib.import_module("curve_fluctuation")
    x = np.linspace(0.0, 2.0, 401)  # 0.005 mm per row
    tau = np.where(x < 0.2, 250.0 * x, 50.0)
    tau[(x > 1.500) & (x < 1.520)] = 80.0  # rows 301-303
    found = module.readings(pd.DataFrame({"shear_displacement_mm": x, "shear_stress_kpa": tau}))
    assert found["maximum"] == 80.0 and found["half_rows"] == 80.0
    assert found["smoothed"] == pytest.approx(50.0 + 30.0 * 3 / 20)
    assert found["plateau"] == pytest.approx(50.0 + 30.0 * 3 / 201)
