"""Rewrite the table of the assemblies study (docs/validation/assemblies/README.md, between its
``<!-- assemblies -->`` markers) from the ``results.csv`` committed in docs/validation/assemblies/daytona-3d/.

    .venv/bin/python scripts/assemblies_summary.py

Table 7.2's Daytona grid with six assemblies: seeds 1-3 (table 7.2's own runs), seeds 4-6, all six, and Das's
three (table 7.2 of the dissertation). Per row: the assemblies done, phi peak as mean and Student-t 95 % interval
("≥" when some maximum was still rising), the standard deviation, each assembly's angle (through the origin of its
maximum shear stresses, as the report fits it) and the tests whose peak was not reached; then the difference of
odec's six-assembly mean from Das's mean with its Welch 95 % interval. The prose around the table is not touched.
"""

import sys
from pathlib import Path

import pandas as pd
from scipy import stats

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from odec.campaigns.report import spread  # noqa: E402
from odec.shear.reference import TABLE_7_2  # noqa: E402
from summary_tables import assembly_angles, phi_cell, replace_marked  # noqa: E402  (beside this script)

PAGE = REPO / "docs" / "validation" / "assemblies" / "README.md"
FOLDER = PAGE.parent / "daytona-3d"
MATERIAL, DISSERTATION = "daytona", "Daytona Beach sand"
ROWS = (("seeds 1-3 (table 7.2's runs)", (1, 2, 3)), ("seeds 4-6", (4, 5, 6)), ("seeds 1-6", (1, 2, 3, 4, 5, 6)))


def _row(name, values, not_reached):
    mean, sd, ci = spread(values)
    angle = phi_cell({"peaks_not_reached": not_reached, "phi_peak_mean_deg": mean, "phi_peak_ci95_deg": ci})
    return (f"| {name} | {len(values)} | {angle} | {sd:.1f} | "
            f"{' '.join(f'{v:.1f}' for v in values)} | {not_reached} |")


def assemblies_table():
    """The page's table and the comparison with Das, as a list of lines."""
    results = pd.read_csv(FOLDER / "results.csv", dtype={"key": str})
    angles = assembly_angles(results[results["material"] == MATERIAL])  # assembly k is seed k
    lines = ["| assemblies | done | φ peak (°, mean ± 95 % CI) | standard deviation (°) | per assembly (°) "
             "| peaks not reached |", "| --- | --- | --- | --- | --- | --- |"]
    for name, seeds in ROWS:
        done = [seed for seed in seeds if seed in angles]
        if not done:
            lines.append(f"| {name} | 0 | not run yet | | | |")
            continue
        lines.append(_row(name, [angles[s][0] for s in done], sum(angles[s][1] for s in done)))
    das = [angle for _, _, angle in TABLE_7_2[DISSERTATION].values()]
    lines.append(_row("Das (dissertation, table 7.2)", das, 0))
    ours = [angles[s][0] for s in ROWS[-1][1] if s in angles]
    if len(ours) >= 2:
        welch = stats.ttest_ind(ours, das, equal_var=False)
        interval = welch.confidence_interval(0.95)
        lines += ["", f"odec's {len(ours)} assemblies against Das's {len(das)}: "
                      f"{(interval.high + interval.low) / 2:+.1f} ± {(interval.high - interval.low) / 2:.1f} degrees "
                      f"(difference of the means, Welch 95 % interval, {welch.df:.1f} degrees of freedom)."]
    return lines


def page_text():
    """The page with its table rewritten from the committed files."""
    return replace_marked(PAGE, PAGE.read_text(), "assemblies", assemblies_table())


def main():
    PAGE.write_text(page_text())
    print(f"wrote the table of {PAGE}")


if __name__ == "__main__":
    main()
