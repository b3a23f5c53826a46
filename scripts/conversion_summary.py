"""Rewrite the tables of the shape-conversion study (docs/validation/conversion/README.md, between its
``<!-- conversion -->`` and ``<!-- tangles -->`` markers) from the committed files: table 7.2's Daytona grid at
4e-3, as first committed (speed/table7_2-i4e-3/, clumps settled under gravity), beside the same grid with the
samples made by Das's shape conversion (conversion/daytona-3d/), and how deeply the grains of either
interpenetrate (interpenetration.csv).

    .venv/bin/python scripts/conversion_summary.py                # the tables, from the committed files
    .venv/bin/python scripts/conversion_summary.py --collect      # first interpenetration.csv, from the run folders

``--collect`` measures the consolidated sample of every complete run of the two campaigns on this machine
(odec-campaigns/speed/table7_2-i4e-3 and odec-campaigns/conversion/daytona-3d, Daytona tests only) with
`odec.shear.analysis.interpenetration` and writes interpenetration.csv. The prose around the tables is not touched.
"""

import sys
from pathlib import Path

import pandas as pd

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from summary_tables import complete_clump_runs, grid_cells, replace_marked, rewrite_page  # noqa: E402  (beside this script)

VALIDATION = REPO / "docs" / "validation"
PAGE = VALIDATION / "conversion" / "README.md"
TANGLES = VALIDATION / "conversion" / "interpenetration.csv"
# the preparation, its committed folder and the campaign folder its runs are in on the machine that ran them
GRIDS = (("settled under gravity (table 7.2 at 4e-3)", VALIDATION / "speed" / "table7_2-i4e-3",
          REPO / "odec-campaigns" / "speed" / "table7_2-i4e-3"),
         ("shape conversion at e = 0.45", VALIDATION / "conversion" / "daytona-3d",
          REPO / "odec-campaigns" / "conversion" / "daytona-3d"))
MATERIAL = "daytona"


def grid_table():
    """The Daytona grid under either preparation, as a list of lines."""
    lines = ["| preparation | tests | φ peak (°, mean ± 95 % CI) | per assembly (°) | φ residual (°) | peaks not reached "
             "| void ratio consolidated | lowest dz (mm) | final dz (mm) | σ off its target (%) | LIGGGHTS s per test |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for preparation, folder, _ in GRIDS:
        if not (folder / "angles.csv").exists():
            lines.append(f"| {preparation} | not run yet | | | | | | | | | |")
            continue
        row = pd.read_csv(folder / "angles.csv").set_index("material").loc[MATERIAL]
        results = pd.read_csv(folder / "results.csv")
        runs = results[results["material"] == MATERIAL]
        lines.append(f"| {preparation} | {grid_cells(row, runs)} |")
    return lines


def tangle_table():
    """The interpenetration of the consolidated samples under either preparation (means over the tests measured),
    as a list of lines."""
    lines = ["| preparation | samples measured | sphere contacts per grain (median) | overlap / smaller radius: median "
             "| 90th percentile | largest | overlaps deeper than half the smaller radius |",
             "| --- | --- | --- | --- | --- | --- | --- |"]
    if not TANGLES.exists():
        return lines + ["| not measured yet | | | | | | |"]
    table = pd.read_csv(TANGLES)
    for preparation, _, _ in GRIDS:
        rows = table[table["preparation"] == preparation]
        if rows.empty:
            continue
        lines.append(f"| {preparation} | {len(rows)} | {rows['contacts_per_grain'].mean():.0f} | "
                     f"{rows['depth_median'].mean():.2f} | {rows['depth_p90'].mean():.2f} | "
                     f"{rows['depth_max'].max():.2f} | {100 * rows['deep_fraction'].mean():.1f} % |")
    return lines


def collect():
    """interpenetration.csv from the consolidated samples of the two campaigns' run folders on this machine."""
    from odec.liggghts.parsers import parse_dump_custom
    from odec.shear.analysis import interpenetration

    rows = []
    for preparation, _, campaign in GRIDS:
        for run, _ in complete_clump_runs(campaign):  # not the spheres of table 7.2
            dump = run / "consolidated.dump"
            if not dump.exists():
                continue
            state = interpenetration(parse_dump_custom(dump)[0].data)
            rows.append({"preparation": preparation, "run": run.name, **vars(state)})
    if not rows:
        raise SystemExit("no consolidated Daytona sample in odec-campaigns/speed/table7_2-i4e-3 or conversion/daytona-3d")
    pd.DataFrame(rows).to_csv(TANGLES, index=False, float_format="%.4f")
    print(f"wrote {TANGLES.relative_to(REPO)}: {len(rows)} samples")


def page_text():
    """The page with its tables rewritten from the committed files."""
    text = PAGE.read_text()
    text = replace_marked(PAGE, text, "conversion", grid_table())
    return replace_marked(PAGE, text, "tangles", tangle_table())


def main():
    rewrite_page(__doc__.splitlines()[0], PAGE, page_text, collect)


if __name__ == "__main__":
    main()
