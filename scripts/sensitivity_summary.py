"""Rewrite the table of docs/validation/sensitivity/README.md (between its ``<!-- sensitivity -->`` markers) from
the committed reports of the sensitivity campaigns (workflows/sensitivity/*.toml): each variant's mean friction
angle over its assemblies against the base protocol's. The prose around the table is not touched.

    .venv/bin/python scripts/sensitivity_summary.py            # from docs/validation/sensitivity/reports/
    .venv/bin/python scripts/sensitivity_summary.py --collect  # first copy each campaign's results.csv and
                                                               # angles.csv there from its folder (odec-campaigns/)
"""

import argparse
import shutil
import sys
from pathlib import Path

import pandas as pd

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from odec.campaigns.spec import load_campaign  # noqa: E402
from summary_tables import phi_cell, replace_marked  # noqa: E402  (beside this script)

WORKFLOWS = REPO / "workflows" / "sensitivity"
PAGE = REPO / "docs" / "validation" / "sensitivity" / "README.md"
REPORTS = PAGE.parent / "reports"


def collect(path):
    """Copy campaign ``path``'s results.csv and report/angles.csv into REPORTS as NAME-results.csv and
    NAME-angles.csv; says so when the campaign has no report yet."""
    out = Path(load_campaign(path).output)
    if not out.is_absolute():
        out = REPO / out
    sources = {"results": out / "results.csv", "angles": out / "report" / "angles.csv"}
    missing = [str(p) for p in sources.values() if not p.exists()]
    if missing:
        print(f"{path.stem}: not copied, {', '.join(missing)} missing (run and report the campaign first)")
        return
    REPORTS.mkdir(parents=True, exist_ok=True)
    for kind, source in sources.items():
        shutil.copyfile(source, REPORTS / f"{path.stem}-{kind}.csv")


def table_lines(paths):
    """The Markdown table, one row per campaign of ``paths``, the base's first."""
    rows = {}
    for path in paths:
        angles, results = REPORTS / f"{path.stem}-angles.csv", REPORTS / f"{path.stem}-results.csv"
        change = load_campaign(path).description.split(": ", 1)[-1]
        rows[path.stem] = (change, pd.read_csv(angles).iloc[0] if angles.exists() else None,
                           pd.read_csv(results) if results.exists() else None)
    base = rows.get("base", (None, None, None))[1]
    lines = ["| variant | change | φ peak (°, mean ± 95 % CI) | Δ against base (°) | tests | peaks reached | "
             "per assembly |", "| --- | --- | --- | --- | --- | --- | --- |"]
    for name in sorted(rows, key=lambda n: (n != "base", n)):
        change, a, results = rows[name]
        if a is None or results is None:
            lines.append(f"| {name} | {change} | not run | | | | |")
            continue
        complete = len(results) >= a["tests_planned"]
        delta = ("" if name == "base" or base is None or not complete
                 else f"{a['phi_peak_mean_deg'] - base['phi_peak_mean_deg']:+.1f}")
        lines.append(f"| {name} | {change} | {phi_cell(a) if complete else 'incomplete'} | {delta} | "
                     f"{len(results)} of {a['tests_planned']} | {'yes' if a['peaks_not_reached'] == 0 else 'no'} | "
                     f"{a['per_assembly_phi_peak_deg']} |")
    return lines


def page_text():
    """The page with its table rewritten from the committed reports."""
    return replace_marked(PAGE, PAGE.read_text(), "sensitivity", table_lines(sorted(WORKFLOWS.glob("*.toml"))))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--collect", action="store_true",
                        help="copy each campaign's results.csv and angles.csv from its folder first")
    args = parser.parse_args(argv)
    paths = sorted(WORKFLOWS.glob("*.toml"))
    if args.collect:
        for path in paths:
            collect(path)
    PAGE.write_text(page_text())
    print(f"wrote the table of {PAGE}")


if __name__ == "__main__":
    main()
