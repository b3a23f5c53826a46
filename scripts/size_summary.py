"""Rewrite the tables of the sample-size study (docs/validation/rev/README.md, between its ``<!-- NAME -->``
markers) from the committed ``angles.csv`` and ``results.csv`` of each study in docs/validation/rev/NAME/.

    .venv/bin/python scripts/size_summary.py

Each table has one row per sample size: the box (3D: its length; quasi-2D: the layer's length), the sample's width
(2D: length) and height per longest largest grain, phi peak as mean and Student-t 95 % interval over the
assemblies ("≥" when some maximum was still rising), the angle of each assembly, the tests done of those planned and
how many were rejected, the peaks not reached, the mean consolidated void ratio and the mean LIGGGHTS time per test.
A size whose grid is not complete says so (and which tests it lacks) instead of printing an angle, and one not run
yet says that. A summary table puts the default sample (1600 grains) against the largest complete size of each
study, or the next smaller one when 1600 is the largest. The prose around the tables is not touched.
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
           "daytona-3d-default": "workflows/size/daytona-3d-default.toml", "daytona-2d": "workflows/size/daytona-2d.toml"}
PAGE = REPO / "docs" / "validation" / "rev" / "README.md"
DEFAULT_SAMPLE = 1600  # grains of the default protocol's 3D sample (docs/protocols.md)
SUMMARY = {"default": ("spheres-3d-default", "daytona-3d-default"), "dissertation": ("spheres-3d", "daytona-3d")}


def box_lengths_mm(workflow):
    """The box (3D) or layer (2D) length of each sample size of a size-study campaign, {grains: mm}."""
    campaign = load_campaign(REPO / workflow)
    return {run.grains: run.settings.box_length_mm for run in plan_campaign(campaign)}


def planned_tests(workflow):
    """The (assembly, normal stress in kPa) pairs planned for each sample size, {grains: set}."""
    planned = {}
    for run in plan_campaign(load_campaign(REPO / workflow)):
        planned.setdefault(run.grains, set()).add((run.assembly, float(run.sigma_kpa)))
    return planned


def missing_tests(done, planned):
    """What an incomplete size lacks, per assembly: "assembly 1 without 250 kPa; ..." ."""
    have = {(int(a), float(s)) for a, s in zip(done["assembly"], done["sigma_kpa"])}
    lacking = {}
    for assembly, sigma in sorted(planned - have):
        lacking.setdefault(assembly, []).append(f"{sigma:g}")
    return "; ".join(f"assembly {a} without {', '.join(s)} kPa" for a, s in lacking.items())


def size_table(name, workflow):
    """The Markdown table of one study, as a list of lines."""
    folder = PAGE.parent / name
    angles = pd.read_csv(folder / "angles.csv").sort_values("grains")
    results = pd.read_csv(folder / "results.csv")
    lengths, planned = box_lengths_mm(workflow), planned_tests(workflow)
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
            gaps = missing_tests(done, planned[row.grains])
            per = (f"{row.per_assembly_phi_peak_deg} ({gaps})"
                   if isinstance(row.per_assembly_phi_peak_deg, str) else "")
            phi = "incomplete: not compared"
        seconds = done["liggghts_seconds"].mean()
        lines.append(f"| {row.grains} | {lengths[row.grains]:.2f} | {row.width_per_largest_grain:.1f} / "
                     f"{row.height_per_largest_grain:.1f} | {phi} | {per} | {len(done)} of {row.tests_planned} "
                     f"({row.tests_rejected}) | {row.peaks_not_reached} | {row.void_ratio_consolidated_mean:.3f} | "
                     f"{seconds:.0f} |")
    return lines


def complete_sizes(name):
    """The sizes of a study whose every planned test is done and whose angle is a number, {grains: angles row}."""
    folder = PAGE.parent / name
    angles = pd.read_csv(folder / "angles.csv")
    results = pd.read_csv(folder / "results.csv")
    counts = results["grains"].value_counts()
    return {int(row.grains): row for row in angles.itertuples()
            if counts.get(row.grains, 0) >= row.tests_planned and math.isfinite(row.phi_peak_mean_deg)}


def against_largest(name, sample=DEFAULT_SAMPLE):
    """One cell of the summary: the study's ``sample`` size against its largest complete size, or (when ``sample``
    is the largest) the next smaller complete size against it."""
    sizes = complete_sizes(name)
    if sample not in sizes:
        return f"{sample} not complete"
    larger = [g for g in sizes if g > sample]
    if larger:
        top = max(larger)
        apart = abs(sizes[sample].phi_peak_mean_deg - sizes[top].phi_peak_mean_deg)
        return f"{phi_cell(sizes[sample])} against {phi_cell(sizes[top])} at {top} ({apart:.2f} apart)"
    smaller = [g for g in sizes if g < sample]
    if not smaller:
        return f"{sample} is the only complete size"
    below = max(smaller)
    apart = abs(sizes[sample].phi_peak_mean_deg - sizes[below].phi_peak_mean_deg)
    return (f"{sample} is the largest complete size; {below} give {phi_cell(sizes[below])} against "
            f"{phi_cell(sizes[sample])} ({apart:.2f} apart)")


def summary_table():
    """The default sample against the largest sample run, per protocol and material (issue 17's 1 degree)."""
    lines = [f"| protocol | spheres: {DEFAULT_SAMPLE} against the largest | Daytona clumps: {DEFAULT_SAMPLE} against "
             "the largest |", "| --- | --- | --- |"]
    for protocol, (spheres, daytona) in SUMMARY.items():
        lines.append(f"| {protocol} | {against_largest(spheres)} | {against_largest(daytona)} |")
    return lines


def page_text():
    """The page with its tables rewritten from the committed reports."""
    text = PAGE.read_text()
    for name, workflow in STUDIES.items():
        text = replace_marked(PAGE, text, name, size_table(name, workflow))
    return replace_marked(PAGE, text, "summary", summary_table())


def main():
    PAGE.write_text(page_text())
    print(f"wrote the tables of {PAGE}")


if __name__ == "__main__":
    main()
