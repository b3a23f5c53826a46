"""How much the shear-stress curves of a campaign's finished tests fluctuate once the stress has levelled off, and
what the friction angle becomes when the peak is read in other ways.

    .venv/bin/python scripts/curve_fluctuation.py odec-campaigns/table7_1 [odec-campaigns/peaks/discs-2d-4.8mm ...]

For every complete test in FOLDER/runs/ (its ``history.csv``), over the second half of the shear path: the standard
deviation of the shear stress over its mean, and the curve's maximum over that mean. A maximum far above the level
the curve fluctuates about is a maximum of the fluctuations, and grows with the length of the record; the maximum
over the first half of the path, as a share of the whole path's, says how much it grew. One line per material and
dimension, and per sample size in a size study (mean and range over its tests).

Then the friction angle (mean over assemblies of the envelope through the origin, ± the 95 % interval, as the
campaign report) from four readings of each curve: its maximum (the report's φ peak); the maximum of the curve
averaged over a sliding window of SMOOTHING_MM of shear displacement; the maximum of every second row only (the
history recorded half as often); the mean over the second half of the path (the plateau). The angles, like the
report's, leave out the tests the campaign's ``results.csv`` marks as not accepted. Needs the campaign's run folders
(they are not committed).
"""

import json
import math
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from odec.stats import mean_spread

SMOOTHING_MM = 0.1  # sliding window of the smoothed peak (about a quarter of the 2D discs' D50 of 0.375 mm)
READINGS = {"maximum": "maximum", "smoothed": f"maximum of a {SMOOTHING_MM:g} mm running mean",
            "half_rows": "maximum of every second row", "plateau": "mean over the second half"}


def readings(history):
    """The four readings of one test's shear-stress curve (kPa): see the module's text."""
    x = history["shear_displacement_mm"].to_numpy()
    tau = history["shear_stress_kpa"].to_numpy()
    window = max(1, int(round(SMOOTHING_MM / float(np.median(np.diff(x))))))
    smooth = pd.Series(tau).rolling(window, center=True, min_periods=window).mean()
    return {"maximum": tau.max(), "smoothed": smooth.max(), "half_rows": tau[::2].max(),
            "plateau": tau[x >= 0.5 * x.max()].mean()}


def curve_statistics(folder):
    """One row per complete test of a campaign folder: material, dimension, assembly, normal stress (kPa),
    coefficient of variation and maximum over the mean of the shear stress over the second half of its path, and
    the curve's `readings`."""
    rows = []
    runs = Path(folder) / "runs"
    if not runs.is_dir():
        return pd.DataFrame()
    for run_dir in sorted(runs.iterdir()):
        record_path = run_dir / "run.json"
        if not record_path.exists() or json.loads(record_path.read_text()).get("status") != "complete":
            continue
        point = json.loads((run_dir / "signac_statepoint.json").read_text())
        history = pd.read_csv(run_dir / "history.csv")
        x, tau = history["shear_displacement_mm"], history["shear_stress_kpa"]
        tail = tau[x >= 0.5 * x.max()]
        rows.append({"key": run_dir.name, "material": point["material"], "dimension": point["dimension"],
                     "grains": point["settings"]["grains"], "assembly": point["assembly"],
                     "sigma_kpa": point["settings"]["sigma_kpa"],
                     "cv": tail.std() / tail.mean(), "max_over_mean": tau.max() / tail.mean(),
                     "first_half_max": tau[x <= 0.5 * x.max()].max() / tau.max(), **readings(history)})
    table = pd.DataFrame(rows)
    results = Path(folder) / "results.csv"
    if not table.empty and results.exists():  # the report's envelopes leave rejected tests out: so do the angles
        accepted = pd.read_csv(results, dtype={"key": str}).set_index("key")["accepted"]
        table["accepted"] = table["key"].map(accepted).fillna(True).astype(bool)
    elif not table.empty:
        table["accepted"] = True
    return table


def angle_of(group, reading):
    """Mean over assemblies of the through-origin friction angle of ``reading`` (degrees), and its 95 % interval."""
    angles = []
    for _, tests in group.groupby("assembly"):
        sigma, tau = tests["sigma_kpa"].to_numpy(), tests[reading].to_numpy()
        angles.append(math.degrees(math.atan(float(np.dot(sigma, tau) / np.dot(sigma, sigma)))))
    mean, _, half = mean_spread(angles)
    return mean, half


def main(folders):
    if not folders:
        raise SystemExit(__doc__)
    for folder in folders:
        table = curve_statistics(folder)
        if table.empty:
            print(f"{folder}: no complete test (run the campaign first)")
            continue
        sizes = table["grains"].nunique() > 1
        for (material, dimension, grains), group in table.groupby(["material", "dimension", "grains"]):
            label = f"{material} {dimension}D" + (f", {grains} grains" if sizes else "")
            print(f"{folder}: {label}, {len(group)} tests: std / mean {group.cv.mean():.2f} "
                  f"({group.cv.min():.2f}-{group.cv.max():.2f}), max / mean {group.max_over_mean.mean():.2f} "
                  f"({group.max_over_mean.min():.2f}-{group.max_over_mean.max():.2f}), maximum of the first half "
                  f"of the path / maximum {group.first_half_max.mean():.2f} ({group.first_half_max.min():.2f}-"
                  f"{group.first_half_max.max():.2f})")
            kept = group[group.accepted]
            if len(kept) < len(group):
                print(f"    angles from the {len(kept)} tests the report accepts ({len(group) - len(kept)} rejected)")
            for reading, text in READINGS.items():
                mean, half = angle_of(kept, reading)
                print(f"    phi from the {text}: {mean:.1f} ± {half:.1f}")


if __name__ == "__main__":
    main(sys.argv[1:])
