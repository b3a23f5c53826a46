"""Rewrite the status of the blind Daytona prediction (docs/validation/prediction/README.md, between its
``<!-- status -->`` markers) from the committed ``daytona-3d/results.csv`` and ``angles.csv``.

    .venv/bin/python scripts/prediction_summary.py

The status says how many of the campaign's tests are done; with every test done, the predicted angle (mean and
Student-t 95 % interval over the assemblies, "≥" when some maximum was still rising) against the laboratory's
37.4 degrees and issue 17's goal (within 3 degrees, an interval no wider than 2); before that, each assembly's angle
from the stresses it has so far, marked incomplete. Then one row per test done: its maximum, the normal stress
measured, tau / sigma (sigma the target, as envelopes take it) as an angle, where the maximum came, whether the
peak was reached, the consolidated void ratio and the LIGGGHTS time. The prose around the block is not touched.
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

WORKFLOW = REPO / "workflows" / "prediction" / "daytona-3d.toml"
PAGE = REPO / "docs" / "validation" / "prediction" / "README.md"
FOLDER = PAGE.parent / "daytona-3d"
GOAL_DEG, GOAL_CI_DEG = 3.0, 2.0  # issue 17: within 37.4 +- 3 degrees, a 95 % interval no wider than +- 2


def laboratory_deg():
    """The laboratory's Daytona Beach angle (table 7.3), degrees."""
    [row] = [row for row in TABLE_7_3 if row[0] == "Daytona Beach sand"]
    return float(row[3])


def status_lines():
    """The status block, as a list of lines."""
    planned = plan_campaign(load_campaign(WORKFLOW))
    order = {run.key: k for k, run in enumerate(planned)}
    results = pd.read_csv(FOLDER / "results.csv", dtype={"key": str})
    results = results.sort_values("key", key=lambda keys: keys.map(order).fillna(len(order)), kind="stable")
    [angles] = list(pd.read_csv(FOLDER / "angles.csv").itertuples())
    lab = laboratory_deg()
    stresses = ", ".join(f"{s:g}" for s in sorted(results["sigma_kpa"].unique()))
    lines = [f"**{len(results)} of {len(planned)} tests done** (at {stresses} kPa; the report in "
             "[daytona-3d/](daytona-3d/report.md) covers them)."]
    if len(results) >= len(planned) and math.isfinite(angles.phi_peak_mean_deg):
        ci = angles.phi_peak_ci95_deg
        within = abs(angles.phi_peak_mean_deg - lab) <= GOAL_DEG
        narrow = math.isfinite(ci) and ci <= GOAL_CI_DEG
        lines.append(f"Predicted φ peak: **{phi_cell(angles)} degrees** (assemblies {angles.per_assembly_phi_peak_deg}"
                     f"), against the laboratory's {lab:g}: {'within' if within else 'outside'} issue 17's ± "
                     f"{GOAL_DEG:g} degrees, with an interval {'within' if narrow else 'wider than'} ± "
                     f"{GOAL_CI_DEG:g}.")
    else:
        lines.append(f"No prediction yet: each assembly's angle from the stresses it has so far is "
                     f"{angles.per_assembly_phi_peak_deg} degrees (incomplete, not a prediction"
                     + ("; an assembly with a test still rising gives a lower bound" if angles.peaks_not_reached else "")
                     + f"; the laboratory gives {lab:g}).")
    lines += ["", f"| test | τ max (kPa) | σ measured (kPa) | τ / σ as an angle (°) | maximum at (mm of "
              f"{results['sheared_mm'].max():.2f}) | peak reached | void ratio consolidated | LIGGGHTS s |",
              "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for row in results.itertuples():
        bound = "" if row.peak_reached else "≥ "
        reached = reached_cell(row)
        angle = math.degrees(math.atan(row.tau_peak_kpa / row.sigma_kpa))  # as the envelope takes it
        ranks = getattr(row, "mpi_ranks", 1)  # tables before the column ran every test serially
        ranks = int(ranks) if isinstance(ranks, (int, float)) and math.isfinite(ranks) else 1
        where = f" on {ranks} MPI ranks" if ranks > 1 else ""
        lines.append(f"| {row.label} | {row.tau_peak_kpa:.1f} | {row.sigma_measured_kpa:.1f} | {bound}{angle:.1f} | "
                     f"{row.displacement_at_peak_mm:.2f} | {reached} | {row.void_ratio_consolidated:.3f} | "
                     f"{row.liggghts_seconds:.0f}{where} |")
    return lines


def page_text():
    """The page with its status rewritten from the committed tables."""
    return replace_marked(PAGE, PAGE.read_text(), "status", status_lines())


def main():
    PAGE.write_text(page_text())
    print(f"wrote the status of {PAGE}")


if __name__ == "__main__":
    main()
