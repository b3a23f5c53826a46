"""Rewrite the tables of the clump study (docs/validation/clumps/README.md, between its ``<!-- clumps -->`` and
``<!-- clumps-2e-3 -->`` markers) from the ``angles.csv`` and ``results.csv`` committed in
docs/validation/clumps/daytona-3d/ (at 4e-3), and in docs/validation/table7_2/ and
docs/validation/clumps/daytona-3d-s20-i2e-3/ and docs/validation/speed/daytona-3d-s20-levers-i2e-3/ (at the
protocol's 2e-3).

    .venv/bin/python scripts/clump_summary.py

One row per clump, the 39-sphere clump of table 7.8 first: its sub-spheres, phi peak as mean and Student-t 95 %
interval over the assemblies ("≥" when some maximum was still rising), each assembly's angle, the difference of
the mean from the 39-sphere clump's, the tests done of those planned, the peaks not reached, the mean consolidated
void ratio, the mean LIGGGHTS time per test and that time over the 39-sphere clump's; at 2e-3 also the grid's
LIGGGHTS time on 2 cores (the sum of its tests' over two). The prose around the tables is not touched.
"""

import sys
from pathlib import Path

import pandas as pd

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from odec.campaigns.plan import plan_campaign  # noqa: E402
from odec.campaigns.spec import load_campaign  # noqa: E402
from summary_tables import committed_grid, phi_cell, replace_marked  # noqa: E402  (beside this script)

WORKFLOW = REPO / "workflows" / "clumps" / "daytona-3d.toml"
FOLDER = REPO / "docs" / "validation" / "clumps" / "daytona-3d"
PAGE = REPO / "docs" / "validation" / "clumps" / "README.md"
REFERENCE = "daytona"  # the material whose clump is table 7.8's own
CORES = 2  # the grid's LIGGGHTS time is given over this many cores
# at the protocol's shear speed (2e-3): table 7.2's Daytona grid, the same grid with the 20-sphere clump, and with
# it and issue 18's two other levers (a settle that ends at rest, the time step from the walls' normal direction);
# (folder, material, sub-spheres, row label)
GRIDS_2E3 = ((REPO / "docs" / "validation" / "table7_2", "daytona", 39, "daytona"),
             (REPO / "docs" / "validation" / "clumps" / "daytona-3d-s20-i2e-3", "daytona-s20", 20, "daytona-s20"),
             (REPO / "docs" / "validation" / "speed" / "daytona-3d-s20-levers-i2e-3", "daytona-s20", 20,
              "daytona-s20, settled until at rest, time step fraction 0.231"))


def clump_table():
    """The page's table, as a list of lines."""
    spheres = {run.material: len(run.shape.radii) for run in plan_campaign(load_campaign(WORKFLOW))}
    angles = pd.read_csv(FOLDER / "angles.csv").set_index("material")
    results = pd.read_csv(FOLDER / "results.csv")
    seconds = results.groupby("material")["liggghts_seconds"].mean()
    reference = angles.loc[REFERENCE]
    lines = ["| clump | sub-spheres | φ peak (°, mean ± 95 % CI) | per assembly (°) | against 39 spheres (°) "
             "| tests done of planned | peaks not reached | void ratio consolidated | LIGGGHTS s per test "
             "| time against 39 spheres |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for material in sorted(spheres, key=lambda m: -spheres[m]):
        if material not in angles.index or not angles.loc[material, "tests"]:
            lines.append(f"| {material} | {spheres[material]} | not run yet | | | | | | | |")
            continue
        lines.append(f"| {material} | {spheres[material]} | "
                     + _cells(angles.loc[material], reference, material == REFERENCE, seconds[material])
                     + f" | {seconds[material] / seconds[REFERENCE]:.2f} |")
    return lines


def _cells(row, reference, is_reference, seconds):
    """A clump's cells from φ peak to its LIGGGHTS seconds per test, joined by " | ": ``row`` and ``reference``
    are angles.csv rows of the clump and of the 39-sphere clump (no difference printed for that one itself)."""
    difference = "" if is_reference else f"{row.phi_peak_mean_deg - reference.phi_peak_mean_deg:+.1f}"
    return (f"{phi_cell(row)} | {row.per_assembly_phi_peak_deg} | {difference} | "
            f"{row.tests} of {row.tests_planned} | {row.peaks_not_reached} | "
            f"{row.void_ratio_consolidated_mean:.3f} | {seconds:.0f}")


def speed_table():
    """The table of the clumps at the protocol's 2e-3, as a list of lines: one row per grid of `GRIDS_2E3`."""
    lines = ["| clump | sub-spheres | φ peak (°, mean ± 95 % CI) | per assembly (°) | against 39 spheres (°) "
             "| tests done of planned | peaks not reached | void ratio consolidated | LIGGGHTS s per test "
             "| grid on 2 cores (min) | time against 39 spheres |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    grids = {label: _grid(folder, material) for folder, material, _, label in GRIDS_2E3}
    reference = grids[GRIDS_2E3[0][3]]  # table 7.2's 39-sphere grid, always committed
    for _, _, spheres, label in GRIDS_2E3:
        if grids[label] is None:
            lines.append(f"| {label} | {spheres} | not run yet | | | | | | | | |")
            continue
        row, seconds = grids[label]
        lines.append(f"| {label} | {spheres} | "
                     + _cells(row, reference[0], spheres == 39, seconds.mean())
                     + f" | {seconds.sum() / CORES / 60:.1f} | {seconds.mean() / reference[1].mean():.2f} |")
    return lines


def _grid(folder, material):
    """The angles.csv row of ``material`` in the committed ``folder`` and its tests' LIGGGHTS seconds, or None when
    the grid has not run."""
    grid = committed_grid(folder, material)
    return None if grid is None else (grid[0], grid[1]["liggghts_seconds"])


def page_text():
    """The page with its tables rewritten from the committed files."""
    text = replace_marked(PAGE, PAGE.read_text(), "clumps", clump_table())
    return replace_marked(PAGE, text, "clumps-2e-3", speed_table())


def main():
    PAGE.write_text(page_text())
    print(f"wrote the tables of {PAGE}")


if __name__ == "__main__":
    main()
