"""Rewrite the tables of the dissertation-grid pages (docs/validation/table7_1/README.md and table7_2/README.md,
between their ``<!-- NAME -->`` markers) from the ``angles.csv`` and ``results.csv`` committed beside them.

    .venv/bin/python scripts/table_summary.py

``angles``: one row per material, phi peak as mean and Student-t 95 % interval over the assemblies ("≥" when some
maximum was still rising), each assembly's angle, the residual angle, the mean consolidated void ratio, the mean
lowest and final vertical displacement, the peaks not reached and the tests rejected. ``stresses`` (where the page
has the markers): each material's mean peak shear stress per normal stress beside the dissertation's. ``runs``:
every test's label, key, seed, peak and how it was judged, in the results' order. The prose around the tables is
not touched.
"""

import sys
from pathlib import Path

import pandas as pd

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from odec.shear.reference import TABLE_7_1  # noqa: E402
from summary_tables import phi_cell, replace_marked  # noqa: E402  (beside this script)

PAGES = [REPO / "docs" / "validation" / name / "README.md" for name in ("table7_1", "table7_2")]
RUN_COLUMNS = ["label", "key", "seed", "tau_peak_kpa", "displacement_at_peak_mm", "sigma_measured_kpa", "peak_kind",
               "accepted", "void_ratio_consolidated", "liggghts_seconds"]


def angles_table(folder):
    """The page's angle table, as a list of lines."""
    angles = pd.read_csv(folder / "angles.csv")
    lines = ["| material | dim | tests | φ peak (°, mean ± 95 % CI over assemblies) | per assembly (°) "
             "| φ residual (°) | void ratio consolidated | dz min / final (µm) | peaks not reached | rejected |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for row in angles.itertuples():
        lines.append(f"| {row.material} | {row.dimension}D | {row.tests}/{row.tests_planned} | {phi_cell(row)} | "
                     f"{row.per_assembly_phi_peak_deg} | {row.phi_residual_mean_deg:.1f} | "
                     f"{row.void_ratio_consolidated_mean:.3f} | {row.dz_min_mean_mm * 1e3:.0f} / "
                     f"{row.dz_final_mean_mm * 1e3:.0f} | {row.peaks_not_reached} of {row.tests} | "
                     f"{row.tests_rejected} |")
    return lines


def stresses_table(folder):
    """Mean peak shear stress per normal stress, odec beside table 7.1, as a list of lines."""
    results = pd.read_csv(folder / "results.csv")
    angles = pd.read_csv(folder / "angles.csv")
    sigmas = sorted(results["sigma_kpa"].unique())
    lines = ["| σ (kPa) | " + " | ".join(f"{s:g}" for s in sigmas) + " |", "| --- |" + " --- |" * len(sigmas)]
    for row in angles.itertuples():
        mean = results[results["material"] == row.material].groupby("sigma_kpa")["tau_peak_kpa"].mean()
        lines.append(f"| {row.material}, odec mean peak τ (kPa) | " + " | ".join(f"{mean[s]:.1f}" for s in sigmas)
                     + " |")
        das = TABLE_7_1[row.dissertation][0]
        lines.append(f"| {row.material}, Das (table 7.1) | " + " | ".join(f"{das[s]:.2f}" for s in sigmas) + " |")
    return lines


def runs_block(folder):
    """Every test of the page's results.csv, as a list of lines (a fixed-width block)."""
    results = pd.read_csv(folder / "results.csv", dtype={"key": str})[RUN_COLUMNS]
    return ["```", results.to_string(index=False, float_format=lambda x: f"{x:.3f}"), "```"]


def page_text(page):
    """``page`` with its tables rewritten from the committed tables beside it."""
    text = page.read_text()
    text = replace_marked(page, text, "angles", angles_table(page.parent))
    if "<!-- stresses -->" in text:
        text = replace_marked(page, text, "stresses", stresses_table(page.parent))
    return replace_marked(page, text, "runs", runs_block(page.parent))


def main():
    for page in PAGES:
        page.write_text(page_text(page))
        print(f"wrote the tables of {page}")


if __name__ == "__main__":
    main()
