"""Rewrite the table of docs/validation/calibration/README.md (between its ``<!-- calibration -->`` markers) from
the committed reports of the calibration campaigns (workflows/calibration/*.toml, each copied into
docs/validation/calibration/NAME/ by scripts/validate.sh): the spheres' friction angle against the grain friction
of the default protocol, beside the laboratory's 24.4-27 degrees for rounded particles (dissertation table 7.3).

    .venv/bin/python scripts/calibration_summary.py
"""

import math
import re
import sys
from pathlib import Path

import pandas as pd

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from odec.campaigns.plan import plan_campaign  # noqa: E402
from odec.campaigns.spec import load_campaign  # noqa: E402
from odec.shear.reference import TABLE_7_3  # noqa: E402

PAGE = REPO / "docs" / "validation" / "calibration" / "README.md"


def rows():
    """One table row per calibration campaign, by grain friction."""
    out = []
    for path in sorted((REPO / "workflows" / "calibration").glob("*.toml")):
        campaign = load_campaign(path)
        friction = plan_campaign(campaign)[0].settings.friction
        folder = PAGE.parent / path.stem
        if not (folder / "angles.csv").exists():
            out.append((friction, f"| {friction:g} | {path.stem} | not run | | | | | |"))
            continue
        a = pd.read_csv(folder / "angles.csv").iloc[0]
        results = pd.read_csv(folder / "results.csv")
        bound = "" if a["peaks_not_reached"] == 0 else "≥ "
        ci = f" ± {a['phi_peak_ci95_deg']:.1f}" if math.isfinite(a["phi_peak_ci95_deg"]) else ""
        complete = len(results) >= a["tests_planned"]
        phi = f"{bound}{a['phi_peak_mean_deg']:.1f}{ci}" if complete else "incomplete"
        out.append((friction, f"| {friction:g} | [{path.stem}]({path.stem}/report.md) | {phi} | "
                              f"{a['per_assembly_phi_peak_deg']} | {len(results)} of {a['tests_planned']} "
                              f"({a['tests_rejected']}) | {a['peaks_not_reached']} | "
                              f"{a['void_ratio_consolidated_mean']:.3f} | "
                              f"{results['liggghts_seconds'].mean():.0f} |"))
    return [line for _, line in sorted(out)]


def speed_rows():
    """One table row per shear-speed check (workflows/calibration/speed/*.toml), against the calibrated campaign."""
    out = []
    for path in [REPO / "workflows" / "calibration" / "rounded-mu-0.25.toml",
                 *sorted((REPO / "workflows" / "calibration" / "speed").glob("*.toml"))]:
        campaign = load_campaign(path)
        inertial = plan_campaign(campaign)[0].settings.inertial_number
        folder = PAGE.parent / path.relative_to(REPO / "workflows" / "calibration").with_suffix("")
        if not (folder / "angles.csv").exists():
            out.append((inertial, f"| {inertial:g} | {path.stem} | not run | | | | |"))
            continue
        a = pd.read_csv(folder / "angles.csv").iloc[0]
        results = pd.read_csv(folder / "results.csv")
        bound = "" if a["peaks_not_reached"] == 0 else "≥ "
        ci = f" ± {a['phi_peak_ci95_deg']:.1f}" if math.isfinite(a["phi_peak_ci95_deg"]) else ""
        reasons = sorted(set(results.loc[~results["accepted"], "rejected_because"].dropna()))
        link = folder.relative_to(PAGE.parent).as_posix()
        out.append((inertial, f"| {inertial:g} | [{path.stem}]({link}/report.md) | {bound}{a['phi_peak_mean_deg']:.1f}{ci} | "
                              f"{a['per_assembly_phi_peak_deg']} | {len(results)} of {a['tests_planned']} "
                              f"({a['tests_rejected']}{': ' + '; '.join(reasons) if reasons else ''}) | "
                              f"{a['peaks_not_reached']} | {results['liggghts_seconds'].mean():.0f} |"))
    return ["| inertial number | campaign | φ peak (°, mean ± 95 % CI) | per assembly (°) | tests done of planned "
            "(rejected) | peaks not reached | LIGGGHTS s per test |",
            "| --- | --- | --- | --- | --- | --- | --- |", *[line for _, line in sorted(out)]]


def _replace(text, marker, lines):
    pattern = re.compile(rf"(<!-- {marker} -->\n).*?(<!-- /{marker} -->)", re.S)
    if not pattern.search(text):
        raise SystemExit(f"{PAGE}: no <!-- {marker} --> ... <!-- /{marker} --> markers")
    return pattern.sub(lambda m: m.group(1) + "\n".join(lines) + "\n" + m.group(2), text)


def main():
    laboratory = next(row[3] for row in TABLE_7_3 if row[0] == "Rounded particles")
    table = [f"| grain friction | campaign | φ peak (°, mean ± 95 % CI) | per assembly (°) | tests done of planned "
             f"(rejected) | peaks not reached | void ratio consolidated | LIGGGHTS s per test |",
             "| --- | --- | --- | --- | --- | --- | --- | --- |", *rows(),
             "", f"Laboratory, rounded particles (dissertation table 7.3): {laboratory} degrees."]
    text = _replace(PAGE.read_text(), "calibration", table)
    PAGE.write_text(_replace(text, "speed", speed_rows()))
    print(f"wrote the table of {PAGE}")


if __name__ == "__main__":
    main()
