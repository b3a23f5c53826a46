"""Rewrite the tables of the sample-size study (docs/validation/rev/README.md, between its ``<!-- NAME -->``
markers) from the committed ``angles.csv`` and ``results.csv`` of each study in docs/validation/rev/NAME/.

    .venv/bin/python scripts/size_summary.py

Each table has one row per sample size: the box (3D: its length; quasi-2D: the layer's length), the sample's width
(2D: length) and height per longest largest grain, phi peak as mean and Student-t 95 % interval over the
assemblies ("≥" when some maximum was still rising), the angle of each assembly, the tests done of those planned and
how many were rejected, the peaks not reached, the mean consolidated void ratio and the mean LIGGGHTS time per test.
A size whose grid is not complete says so instead of printing an angle, and one not run yet says that. The prose
around the tables is not touched.
"""

import math
import sys
from pathlib import Path

import pandas as pd

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from odec.campaigns.plan import plan_campaign  # noqa: E402
from odec.campaigns.spec import load_campaign  # noqa: E402
from summary_tables import phi_cell, replace_marked  # noqa: E402  (beside this script)

STUDIES = {"spheres-3d": "workflows/size/spheres-3d.toml", "daytona-3d": "workflows/size/daytona-3d.toml",
           "discs-2d": "workflows/size/discs-2d.toml", "spheres-3d-default": "workflows/size/spheres-3d-default.toml",
           "daytona-3d-default": "workflows/size/daytona-3d-default.toml"}
PAGE = REPO / "docs" / "validation" / "rev" / "README.md"


def box_lengths_mm(workflow):
    """The box (3D) or layer (2D) length of each sample size of a size-study campaign, {grains: mm}."""
    campaign = load_campaign(REPO / workflow)
    return {run.grains: run.settings.box_length_mm for run in plan_campaign(campaign)}


def size_table(name, workflow):
    """The Markdown table of one study, as a list of lines."""
    folder = PAGE.parent / name
    angles = pd.read_csv(folder / "angles.csv").sort_values("grains")
    results = pd.read_csv(folder / "results.csv")
    lengths = box_lengths_mm(workflow)
    two_d = int(angles["dimension"].iloc[0]) == 2
    lines = [f"| grains | {'layer length' if two_d else 'box'} (mm) | {'length' if two_d else 'width'} / height per "
             "largest grain | φ peak (°, mean ± 95 % CI) | per assembly (°) | tests done of planned (rejected) | "
             "peaks not reached | void ratio consolidated | LIGGGHTS s per test |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for row in angles.itertuples():
        done = results[results["grains"] == row.grains]
        if done.empty:  # a planned size not run yet
            lines.append(f"| {row.grains} | {lengths[row.grains]:.2f} | {row.width_per_largest_grain:.1f} / "
                         f"{row.height_per_largest_grain:.1f} | not run | | 0 of {row.tests_planned} | | | |")
            continue
        complete = len(done) >= row.tests_planned
        if complete and math.isfinite(row.phi_peak_mean_deg):
            phi, per = phi_cell(row), row.per_assembly_phi_peak_deg
        else:
            stresses = ", ".join(f"{x:g}" for x in sorted(done["sigma_kpa"].unique()))
            per = (f"{row.per_assembly_phi_peak_deg} (from {stresses} kPa only)"
                   if isinstance(row.per_assembly_phi_peak_deg, str) else "")
            phi = "incomplete: not compared"
        seconds = done["liggghts_seconds"].mean()
        lines.append(f"| {row.grains} | {lengths[row.grains]:.2f} | {row.width_per_largest_grain:.1f} / "
                     f"{row.height_per_largest_grain:.1f} | {phi} | {per} | {len(done)} of {row.tests_planned} "
                     f"({row.tests_rejected}) | {row.peaks_not_reached} | {row.void_ratio_consolidated_mean:.3f} | "
                     f"{seconds:.0f} |")
    return lines


def page_text():
    """The page with its tables rewritten from the committed reports."""
    text = PAGE.read_text()
    for name, workflow in STUDIES.items():
        text = replace_marked(PAGE, text, name, size_table(name, workflow))
    return text


def main():
    PAGE.write_text(page_text())
    print(f"wrote the tables of {PAGE}")


if __name__ == "__main__":
    main()
