"""Rewrite the tables of docs/validation/calibration/README.md (between its ``<!-- calibration -->`` and
``<!-- speed -->`` markers) from the committed reports of the calibration campaigns, each copied into
docs/validation/calibration/NAME/ by scripts/validate.sh:

- workflows/calibration/*.toml: the spheres' friction angle against the grain friction of the default protocol,
  beside the laboratory's 24.4-27 degrees for rounded particles (dissertation table 7.3);
- workflows/calibration/speed/*.toml: the calibrated tests at other shear speeds (inertial numbers).

    .venv/bin/python scripts/calibration_summary.py
"""

import sys
from pathlib import Path

import pandas as pd

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from odec.campaigns.plan import plan_campaign  # noqa: E402
from odec.campaigns.spec import load_campaign  # noqa: E402
from odec.shear.reference import TABLE_7_3  # noqa: E402
from summary_tables import phi_cell, replace_marked  # noqa: E402  (beside this script)

WORKFLOWS = REPO / "workflows" / "calibration"
PAGE = REPO / "docs" / "validation" / "calibration" / "README.md"
CALIBRATED = WORKFLOWS / "rounded-mu-0.25.toml"


def campaign_table(paths, heading, value_of):
    """One row per campaign of ``paths``, sorted by the setting ``value_of(settings)`` it varies."""
    out = []
    for path in paths:
        value = value_of(plan_campaign(load_campaign(path))[0].settings)
        folder = PAGE.parent / path.relative_to(WORKFLOWS).with_suffix("")
        if not (folder / "angles.csv").exists():
            out.append((value, f"| {value:g} | {path.stem} | not run | | | | | |"))
            continue
        a = pd.read_csv(folder / "angles.csv").iloc[0]
        results = pd.read_csv(folder / "results.csv")
        phi = phi_cell(a) if len(results) >= a["tests_planned"] else "incomplete"
        reasons = sorted(set(results.loc[~results["accepted"], "rejected_because"].dropna()))
        link = folder.relative_to(PAGE.parent).as_posix()
        out.append((value, f"| {value:g} | [{path.stem}]({link}/report.md) | {phi} | "
                           f"{a['per_assembly_phi_peak_deg']} | {len(results)} of {a['tests_planned']} "
                           f"({a['tests_rejected']}{': ' + '; '.join(reasons) if reasons else ''}) | "
                           f"{a['peaks_not_reached']} | {a['void_ratio_consolidated_mean']:.3f} | "
                           f"{results['liggghts_seconds'].mean():.0f} |"))
    return [f"| {heading} | campaign | φ peak (°, mean ± 95 % CI) | per assembly (°) | tests done of planned "
            "(rejected) | peaks not reached | void ratio consolidated | LIGGGHTS s per test |",
            "| --- | --- | --- | --- | --- | --- | --- | --- |", *[line for _, line in sorted(out)]]


def page_text():
    """The page with its tables rewritten from the committed reports."""
    laboratory = next(row[3] for row in TABLE_7_3 if row[0] == "Rounded particles")
    friction = campaign_table(sorted(WORKFLOWS.glob("*.toml")), "grain friction", lambda s: s.friction)
    friction += ["", f"Laboratory, rounded particles (dissertation table 7.3): {laboratory} degrees."]
    speed = campaign_table([CALIBRATED, *sorted((WORKFLOWS / "speed").glob("*.toml"))], "inertial number",
                           lambda s: s.inertial_number)
    text = replace_marked(PAGE, PAGE.read_text(), "calibration", friction)
    return replace_marked(PAGE, text, "speed", speed)


def main():
    PAGE.write_text(page_text())
    print(f"wrote the tables of {PAGE}")


if __name__ == "__main__":
    main()
