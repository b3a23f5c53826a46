"""How much the shear-stress curves of a campaign's finished tests fluctuate once the stress has levelled off.

    .venv/bin/python scripts/curve_fluctuation.py odec-campaigns/table7_1 [odec-campaigns/peaks/discs-2d-4.8mm ...]

For every complete test in FOLDER/runs/ (its ``history.csv``), over the second half of the shear path: the standard
deviation of the shear stress over its mean, and the curve's maximum over that mean. A maximum far above the level
the curve fluctuates about is a maximum of the fluctuations, and grows with the length of the record. One line per
material and dimension (mean and range over its tests). Needs the campaign's run folders (they are not committed).
"""

import json
import sys
from pathlib import Path

import pandas as pd


def curve_statistics(folder):
    """One row per complete test of a campaign folder: material, dimension, coefficient of variation and maximum
    over the mean of the shear stress over the second half of its path."""
    rows = []
    runs = Path(folder) / "runs"
    if not runs.is_dir():
        raise SystemExit(f"{folder}: no runs/ folder (run the campaign first)")
    for run_dir in sorted(runs.iterdir()):
        record_path = run_dir / "run.json"
        if not record_path.exists() or json.loads(record_path.read_text()).get("status") != "complete":
            continue
        params = json.loads((run_dir / "parameters.json").read_text())
        history = pd.read_csv(run_dir / "history.csv")
        x, tau = history["shear_displacement_mm"], history["shear_stress_kpa"]
        tail = tau[x >= 0.5 * x.max()]
        rows.append({"shape": params.get("shape", {}).get("name", run_dir.name),
                     "dimension": params["settings"]["dimension"], "cv": tail.std() / tail.mean(),
                     "max_over_mean": tau.max() / tail.mean()})
    return pd.DataFrame(rows)


def main(folders):
    if not folders:
        raise SystemExit(__doc__)
    for folder in folders:
        table = curve_statistics(folder)
        if table.empty:
            print(f"{folder}: no complete test")
            continue
        for (shape, dimension), group in table.groupby(["shape", "dimension"]):
            print(f"{folder}: {shape} {dimension}D, {len(group)} tests: std / mean {group.cv.mean():.2f} "
                  f"({group.cv.min():.2f}-{group.cv.max():.2f}), max / mean {group.max_over_mean.mean():.2f} "
                  f"({group.max_over_mean.min():.2f}-{group.max_over_mean.max():.2f})")


if __name__ == "__main__":
    main(sys.argv[1:])
