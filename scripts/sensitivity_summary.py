"""Summarise the sensitivity campaigns (workflows/sensitivity/*.toml) into docs/validation/sensitivity/README.md:
each variant's mean friction angle over its assemblies against the base protocol's.

    .venv/bin/python scripts/sensitivity_summary.py
"""

import math
import sys
from pathlib import Path

import pandas as pd

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from odec.campaigns.spec import load_campaign  # noqa: E402


def main():
    rows = []
    for path in sorted((REPO / "workflows" / "sensitivity").glob("*.toml")):
        campaign = load_campaign(path)
        angles = Path(campaign.output) / "report" / "angles.csv"
        if not angles.exists():
            rows.append((path.stem, campaign.description, None, None, None, None, "not run"))
            continue
        row = pd.read_csv(angles).iloc[0]
        rows.append((path.stem, campaign.description, row["phi_peak_mean_deg"], row["phi_peak_ci95_deg"],
                     row["tests"], row["peak_reached"], row["per_assembly_phi_peak_deg"]))
    base = next((r for r in rows if r[0] == "base"), None)
    lines = ["# Sensitivity of the dissertation protocol to the choices its text leaves open", "",
             "Spheres, 800 grains in 4 x 4 mm, 150/200/250 kPa, three assemblies each (the campaigns in "
             "`workflows/sensitivity/`). Regenerate with:", "", "```",
             "for f in workflows/sensitivity/*.toml; do .venv/bin/odec campaign run $f --workers 2; "
             ".venv/bin/odec campaign report $f; done",
             ".venv/bin/python scripts/sensitivity_summary.py", "```", "",
             "| variant | change | φ peak (°, mean ± 95 % CI) | Δ against base (°) | tests | peaks reached | per assembly |",
             "| --- | --- | --- | --- | --- | --- | --- |"]
    for name, text, mean, ci, tests, reached, per in rows:
        if mean is None:
            lines.append(f"| {name} | {text.split(': ', 1)[-1]} | not run | | | | |")
            continue
        delta = "" if base is None or base[2] is None or name == "base" else f"{mean - base[2]:+.1f}"
        ci_text = f" ± {ci:.1f}" if isinstance(ci, float) and math.isfinite(ci) else ""
        lines.append(f"| {name} | {text.split(': ', 1)[-1]} | {mean:.1f}{ci_text} | {delta} | {tests} | "
                     f"{'yes' if reached else 'no'} | {per} |")
    out = REPO / "docs" / "validation" / "sensitivity" / "README.md"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(lines) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
