"""Rewrite the tables of the servo study (docs/validation/servo/README.md, between its ``<!-- servo -->`` and
``<!-- servo-1664 -->`` markers) from the committed tables: the dissertation grids as committed (the servo on each
step's platen force: table 7.1 as first committed, servo/table7_1-step/, and table 7.2's Daytona) beside the same
grids with the servo on the force's moving mean (servo/table7_1-window/, servo/table7_2-daytona-window/), and the
1664-grain Daytona 2D tests at 50 kPa of the size study (rev/daytona-2d/) beside their windowed runs
(servo/daytona-2d-1664g-window/).

    .venv/bin/python scripts/servo_summary.py

The prose around the tables is not touched.
"""

import sys
from pathlib import Path

import pandas as pd

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from summary_tables import phi_cell, reached_cell, replace_marked  # noqa: E402  (beside this script)

VALIDATION = REPO / "docs" / "validation"
PAGE = VALIDATION / "servo" / "README.md"
# per grid: its name, then (the servo it read, its committed folder) for each servo
GRIDS = (("table 7.1 (2D)", (("each step's force", VALIDATION / "servo" / "table7_1-step"),
                             ("50-step mean", VALIDATION / "servo" / "table7_1-window"))),
         ("table 7.2 at 4e-3 (3D)", (("each step's force", VALIDATION / "speed" / "table7_2-i4e-3"),
                             ("50-step mean", VALIDATION / "servo" / "table7_2-daytona-window"))))
LAYERS = (("each step's force", VALIDATION / "rev" / "daytona-2d"),
          ("50-step mean", VALIDATION / "servo" / "daytona-2d-1664g-window"))
LAYER_LABELS = "daytona-2d-1664g-50kPa-a"


def _sigma_range(results):
    errors = results["sigma_error_pct"]
    return f"{errors.min():+.2f} to {errors.max():+.2f}"


def grid_table():
    """The dissertation grids' angles under either servo, as a list of lines (the windowed grids' materials only)."""
    lines = ["| grid | material | servo reads | tests | φ peak (°, mean ± 95 % CI) | per assembly (°) | φ residual (°) "
             "| σ off its target (%) | rejected | peaks not reached | LIGGGHTS s per test |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for grid, servos in GRIDS:
        tables = [(servo, pd.read_csv(folder / "angles.csv").set_index("material"),
                   pd.read_csv(folder / "results.csv")) for servo, folder in servos if (folder / "angles.csv").exists()]
        if len(tables) < 2:
            lines.append(f"| {grid} | | 50-step mean | not run yet | | | | | | | |")
            continue
        for material in tables[-1][1].index:
            for servo, angles, results in tables:
                row, runs = angles.loc[material], results[results["material"] == material]
                lines.append(f"| {grid} | {material} | {servo} | {row.tests} of {row.tests_planned} | "
                             f"{phi_cell(row)} | {row.per_assembly_phi_peak_deg} | {row.phi_residual_mean_deg:.1f} | "
                             f"{_sigma_range(runs)} | {row.tests_rejected} | {row.peaks_not_reached} | "
                             f"{runs['liggghts_seconds'].mean():.0f} |")
    return lines


def layer_table():
    """The 1664-grain Daytona 2D tests at 50 kPa under either servo, one line per test, as a list of lines."""
    lines = ["| test | servo reads | σ off its target (%) | accepted | τ peak (kPa) | at (mm) | peak reached "
             "| LIGGGHTS s |",
             "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for servo, folder in LAYERS:
        if not (folder / "results.csv").exists():
            continue
        results = pd.read_csv(folder / "results.csv")
        for row in results[results["label"].str.startswith(LAYER_LABELS)].sort_values("label").itertuples():
            lines.append(f"| {row.label} | {servo} | {row.sigma_error_pct:+.2f} | {'yes' if row.accepted else 'no'} "
                         f"| {row.tau_peak_kpa:.1f} | {row.displacement_at_peak_mm:.2f} | "
                         f"{reached_cell(row)} | "
                         f"{row.liggghts_seconds:.0f} |")
    return lines


def page_text():
    """The page with its tables rewritten from the committed files."""
    text = PAGE.read_text()
    text = replace_marked(PAGE, text, "servo", grid_table())
    return replace_marked(PAGE, text, "servo-1664", layer_table())


def main():
    PAGE.write_text(page_text())
    print(f"wrote the tables of {PAGE}")


if __name__ == "__main__":
    main()
