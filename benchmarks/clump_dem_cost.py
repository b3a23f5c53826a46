"""DEM cost of ODEC clumps: the plain clump against the one `odec clump --for-dem` chooses, on the real CT grains
shipped with odec (issue 18, "clumps made for DEM").

The cost of simulating a grain goes as its sub-spheres over its smallest radius (`odec.clumps.dem`); this script
prints, per grain, both clumps' spheres, smallest radius and coverage, and the chosen clump's cost as a ratio of
the plain clump's, measured in the same run:

    .venv/bin/python benchmarks/clump_dem_cost.py [--coverage 0.95] [--voxels-across 100]
"""

import argparse
import time

from odec.clumps.dem import clump_for_dem
from odec.examples import example_grain_names, example_grain_path
from odec.geometry.harmonics import read_anm, voxelize_sh


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--coverage", type=float, default=0.95)
    parser.add_argument("--voxels-across", type=int, default=100)
    args = parser.parse_args()
    print(f"ODEC clumps at {args.coverage:.0%} coverage, {args.voxels_across} voxels across each grain")
    print(f"{'grain':<14} {'plain: spheres':>14} {'r_min/r_eq':>10} {'for DEM: spheres':>16} {'r_min/r_eq':>10} "
          f"{'coverage':>9} {'cost ratio':>10} {'seconds':>8}")
    ratios = []
    for name in example_grain_names():
        mask, _ = voxelize_sh(read_anm(example_grain_path(name)), voxels_across=args.voxels_across)
        started = time.perf_counter()
        choice = clump_for_dem(mask, coverage=args.coverage)
        seconds = time.perf_counter() - started
        plain, chosen = choice.options[0], choice.options[choice.chosen]
        r_eq = choice.clump.extra["equivalent_radius_vox"]
        ratios.append(chosen["relative_cost"])
        print(f"{name:<14} {plain['spheres']:>14} {plain['smallest_radius'] / r_eq:>10.3f} {chosen['spheres']:>16} "
              f"{chosen['smallest_radius'] / r_eq:>10.3f} {chosen['coverage']:>9.4f} {chosen['relative_cost']:>10.2f} "
              f"{seconds:>8.1f}")
    print(f"mean cost ratio {sum(ratios) / len(ratios):.2f} (1.00: the plain clump is already the cheapest)")


if __name__ == "__main__":
    main()
