"""Rewrite the tables of the default protocol's 2D against 3D comparison (docs/validation/default/README.md, between
its ``<!-- dimensions -->`` and ``<!-- tests -->`` markers) from the committed tables.

    .venv/bin/python scripts/dimension_summary.py

The first table puts each material's quasi-2D angle (``default/both-2d/``) beside its 3D angle under the same
protocol (spheres: the calibration's speed check at the protocol's inertial number, ``calibration/speed/
rounded-mu-0.25-i2e-3/``; Daytona: the blind prediction, ``prediction/daytona-3d/``), the dissertation's 2D and 3D
angles (tables 7.1, 7.2) and the laboratory's (table 7.3), and says whether 2D is below 3D, as the dissertation
finds (issue 17). A material whose 2D grid is not complete says so, with each assembly's angle from the tests it has.
The second table has one row per 2D test done. The prose around the tables is not touched.
"""

import math
import sys
from pathlib import Path

import pandas as pd

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from odec.campaigns.plan import plan_campaign  # noqa: E402
from odec.campaigns.spec import load_campaign  # noqa: E402
from odec.shear.reference import TABLE_7_3  # noqa: E402
from summary_tables import phi_cell, reached_cell, replace_marked  # noqa: E402  (beside this script)

VALIDATION = REPO / "docs" / "validation"
PAGE = VALIDATION / "default" / "README.md"
WORKFLOW = REPO / "workflows" / "default" / "both-2d.toml"
FOLDER_2D = VALIDATION / "default" / "both-2d"
FOLDERS_3D = {"discs": VALIDATION / "calibration" / "speed" / "rounded-mu-0.25-i2e-3",
              "daytona": VALIDATION / "prediction" / "daytona-3d"}
NAMES = {"discs": "rounded (spheres in 3D, discs in 2D)", "daytona": "Daytona Beach sand (clumps)"}


def _angles(folder, material=None):
    """The ``angles.csv`` row of a committed report (of ``material`` when it holds several), or None."""
    path = folder / "angles.csv"
    if not path.exists():
        return None
    angles = pd.read_csv(path)
    if material is not None:
        angles = angles[angles["material"] == material]
    return next(angles.itertuples(), None)


def _complete(row):
    return row is not None and row.tests >= row.tests_planned and math.isfinite(row.phi_peak_mean_deg)


def dimension_lines():
    """The 2D against 3D table, as a list of lines."""
    lines = ["| material | 3D φ peak (°) | 2D φ peak (°) | 2D below 3D | Das 3D (table 7.2) | Das 2D (table 7.1) | "
             "laboratory (table 7.3) |", "| --- | --- | --- | --- | --- | --- | --- |"]
    for material, name in NAMES.items():
        three = _angles(FOLDERS_3D[material])
        two = _angles(FOLDER_2D, material)
        das = next(row for row in TABLE_7_3 if row[0] == two.dissertation) if two is not None else None
        if _complete(two):
            cell_2d = phi_cell(two)
            # both are means over three assemblies; a "≥" 2D angle below a 3D one is below it only if its peaks are
            below = two.phi_peak_mean_deg < three.phi_peak_mean_deg
            verdict = ("yes" if below else "no") + (f" ({three.phi_peak_mean_deg - two.phi_peak_mean_deg:.1f} "
                                                    "degrees)" if below else "")
            if below and two.peaks_not_reached:
                verdict += "; 2D is a lower bound"
        elif two is None:
            cell_2d, verdict = "not run", ""
        else:
            cell_2d = (f"incomplete ({two.tests} of {two.tests_planned} tests): assemblies "
                       f"{two.per_assembly_phi_peak_deg} from the tests done")
            verdict = "not compared"
        lines.append(f"| {name} | {phi_cell(three)} | {cell_2d} | {verdict} | {das[2] if das else ''} | "
                     f"{das[1] if das else ''} | {das[3] if das else ''} |")
    return lines


def test_lines():
    """One row per 2D test done, in the campaign's order."""
    planned = plan_campaign(load_campaign(WORKFLOW))
    order = {run.key: k for k, run in enumerate(planned)}
    path = FOLDER_2D / "results.csv"
    if not path.exists():
        return [f"No test done yet (0 of {len(planned)})."]
    results = pd.read_csv(path, dtype={"key": str})
    results = results.sort_values("key", key=lambda keys: keys.map(order).fillna(len(order)), kind="stable")
    lines = [f"{len(results)} of {len(planned)} tests done.", "",
             f"| test | τ max (kPa) | σ measured (kPa) | τ / σ as an angle (°) | maximum at (mm of "
             f"{results['sheared_mm'].max():.2f}) | peak reached | void ratio consolidated | platen lowest / end "
             "(µm) | LIGGGHTS s |", "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for row in results.itertuples():
        bound = "" if row.peak_reached else "≥ "
        reached = reached_cell(row)
        if not row.accepted:
            reached += f"; rejected: {row.rejected_because}"
        angle = math.degrees(math.atan(row.tau_peak_kpa / row.sigma_kpa))  # as the envelope takes it
        lines.append(f"| {row.label} | {row.tau_peak_kpa:.1f} | {row.sigma_measured_kpa:.1f} | {bound}{angle:.1f} | "
                     f"{row.displacement_at_peak_mm:.2f} | {reached} | {row.void_ratio_consolidated:.3f} | "
                     f"{row.dz_min_mm * 1000:.0f} / {row.dz_final_mm * 1000:+.0f} | {row.liggghts_seconds:.0f} |")
    return lines


def page_text():
    """The page with its tables rewritten from the committed tables."""
    text = replace_marked(PAGE, PAGE.read_text(), "dimensions", dimension_lines())
    return replace_marked(PAGE, text, "tests", test_lines())


def main():
    PAGE.write_text(page_text())
    print(f"wrote the tables of {PAGE}")


if __name__ == "__main__":
    main()
