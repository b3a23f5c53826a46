"""Cost of an honest shear test (issue 18), per lever, against the previous settings measured in the same run.

Each lever is one reduced test of the dissertation protocol on the Daytona Beach clump (table 7.8, 39 spheres):
by default 200 grains in a 2 x 2 mm box (the 800-grain, 4 x 4 mm sample of table 7.2 at a quarter of its plan, so
the same height, time step and shear speed), at 200 kPa, sheared 0.3 mm. Printed per lever:

- the time step (s) and the steps per mm sheared (the cost of a test at a given shear distance);
- sub-sphere-steps per second of the shear stage (the cost of a step; LIGGGHTS' own loop times);
- seconds per stage and in all, and the full table-7.2 test's estimated LIGGGHTS time (the shear stage scaled to
  2.1 mm and 4 times the grains, the preparation to 4 times the grains);
- the reduced test's tau / sigma at its maximum, for orientation only: angles are compared on the committed
  validation campaigns (docs/validation/), three assemblies each, not on one reduced test.

A lever that loses grains or fails is reported as such; a finished test whose normal stress strayed is shown with
its cost and marked rejected. Two tests run at once (``--workers``), as a campaign does. ``previous`` is the
protocol as its first table 7.2 ran it (sheared at an inertial number of 4e-3, docs/validation/speed/table7_2-i4e-3),
and the levers named after one change are that plus the change; ``current`` is the protocol as it is now (sheared
at 2e-3 from samples prepared as at 4e-3, the ``inertial-2e-3`` lever: the fastest shear the speed study calls
quasi-static for the clumps), and the clump and ranks levers are that.

    .venv/bin/python benchmarks/shear_cost.py [--grains 200 --box-mm 2 --shear-mm 0.3 --levers base walls-10x]
    .venv/bin/python benchmarks/shear_cost.py --levers current clump-s30 clump-s20 clump-s10
    .venv/bin/python benchmarks/shear_cost.py --workers 1 --levers current ranks-2
    .venv/bin/python benchmarks/shear_cost.py --levers current walls-20x shear-step-0.224
"""

import argparse
import json
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from odec.liggghts.parsers import parse_stage_costs

# the protocol as its first table 7.2 ran it: walls 40 x, gap 0.04 mm, time step fraction 0.2, sheared at 4e-3
PREVIOUS = ["--wall-stiffness", "20000", "--gap-mm", "0.04", "--inertial-number", "4e-3"]
# name: (what it changes, odec shear options, module constants patched in odec.shear.setup)
LEVERS = {
    "previous": ("the dissertation protocol as its first table 7.2 ran it (walls 40 x, gap 0.04 mm, timestep "
                 "fraction 0.2, inertial number 4e-3; docs/validation/speed/table7_2-i4e-3)", PREVIOUS, {}),
    "current": ("the dissertation protocol as it is now", [], {}),
    "timestep-0.3": ("timestep fraction 0.3 instead of 0.2 (previous)", [*PREVIOUS, "--timestep-fraction", "0.3"], {}),
    "walls-10x": ("walls 10 x the grain contact instead of 40 x (the platen's), gap 0.04 mm (previous)",
                  [*PREVIOUS, "--wall-stiffness", "5000"], {}),
    "walls-10x-gap-0.02": ("walls 10 x, gap 0.02 mm (previous)",
                           [*PREVIOUS, "--wall-stiffness", "5000", "--gap-mm", "0.02"], {}),
    "inertial-8e-3": ("shear twice as fast (inertial number 8e-3), prepared as at 4e-3: the protocol's for a while, "
                      "about 2 degrees above the slower shears' Daytona angle",
                      [*PREVIOUS, "--inertial-number", "8e-3", "--consolidation-inertial-number", "4e-3"], {}),
    "inertial-2e-3": ("shear half as fast (inertial number 2e-3), prepared as at 4e-3: the protocol's now",
                      [*PREVIOUS, "--inertial-number", "2e-3", "--consolidation-inertial-number", "4e-3"], {}),
    "skin-0.05": ("neighbour skin 0.05 D50 instead of 0.1 (previous)", PREVIOUS, {"SKIN_FRACTION": 0.05}),
    "skin-0.2": ("neighbour skin 0.2 D50 instead of 0.1 (previous)", PREVIOUS, {"SKIN_FRACTION": 0.2}),
}
# the same Daytona shape in fewer spheres (scripts/clump_variants.py; workflows/clumps/daytona-3d.toml is the study)
CLUMPS = Path(__file__).resolve().parents[1] / "workflows" / "clumps"
for _spheres in (30, 20, 10):
    LEVERS[f"clump-s{_spheres}"] = (f"table 7.8's clump re-clumped in {_spheres} spheres instead of 39",
                                    ["--particles", str(CLUMPS / f"daytona-3d-s{_spheres}.multisphere")], {})
# issue 18's levers on the protocol as it is (docs/validation/speed/ measures each on a whole grid)
LEVERS["walls-20x"] = ("walls 20 x the grain contact instead of 40 x (current)", ["--wall-stiffness", "10000"], {})
LEVERS["shear-step-0.224"] = ("only the shear at 0.224 of the critical step, the walls' normal limit, prepared at "
                              "0.2 (current)", ["--shear-timestep-fraction", "0.224"], {})
# one test on both cores (mpirun -np 2): compare with "current" one at a time, --workers 1
LEVERS["ranks-2"] = ("the dissertation protocol on 2 MPI ranks (run with --workers 1: one test on the machine)",
                     ["--ranks", "2"], {})
# "inertial-2e-3" is left out: it is "current", whose test the default run already makes
DEFAULT_LEVERS = ["previous", "current", "timestep-0.3", "walls-10x", "walls-10x-gap-0.02", "inertial-8e-3",
                  "skin-0.05", "skin-0.2"]
FULL_GRAINS, FULL_SHEAR_MM = 800, 2.1  # table 7.2's Daytona test

_RUNNER = ("import sys, json; import odec.shear.setup as setup\n"
           "for name, value in json.loads(sys.argv[1]).items(): setattr(setup, name, value)\n"
           "from odec.cli import main\nraise SystemExit(main(sys.argv[2:]))\n")


def run_lever(name, out, args):
    _, options, constants = LEVERS[name]
    # table 7.8's clump at table 7.2's gradation (the library sample would bring its own, D50 0.13 mm)
    grains = ["--d50-mm", "0.375", "--cu", "1.5"]
    grains += [] if "--particles" in options else ["--particles", "daytona-beach-3d-1"]
    command = [sys.executable, "-c", _RUNNER, json.dumps(constants), "shear", *grains,
               "--protocol", "dissertation", "--sigma-kpa", str(args.sigma_kpa), "--assemblies", "1",
               "--grains", str(args.grains), "--box-mm", str(args.box_mm), str(args.box_mm),
               "--shear-mm", str(args.shear_mm), "--workers", "1", "-o", str(out / name), *options]
    started = time.monotonic()
    proc = subprocess.run(command, capture_output=True, text=True)
    wall = time.monotonic() - started
    runs = out / name / "runs"  # the test's folder, named by its key
    run_dirs = [p for p in runs.iterdir() if p.is_dir()] if runs.is_dir() else []
    record = json.loads((run_dirs[0] / "run.json").read_text()) if len(run_dirs) == 1 else {}
    reason = (proc.stderr.strip().splitlines() or ["no output"])[-1]
    if "results" not in record:  # the run itself failed (lost atoms, an error): no cost to compare
        return {"lever": name, "failed": reason[:200], "wall_s": wall}
    run_dir = run_dirs[0]
    params = json.loads((run_dir / "parameters.json").read_text())
    results = record["results"]
    costs = parse_stage_costs(run_dir / "log.liggghts").set_index("stage")
    shear = costs.loc["shear"]
    preparation_s = float(costs["seconds"].sum() - shear["seconds"])
    scale = FULL_GRAINS / args.grains
    full_shear_s = float(shear["seconds"]) * scale * FULL_SHEAR_MM / args.shear_mm
    return {
        "lever": name, "failed": "",
        # the shear's time step (its own, shear_timestep_fraction, when it has one)
        "dt_s": params["derived"].get("shear_timestep_s") or params["derived"]["timestep_s"],
        "steps_per_mm": params["derived"]["shear_steps"] / args.shear_mm,
        "subsphere_steps_per_s": float(shear["atom_steps"] / shear["seconds"]),
        "preparation_s": preparation_s, "shear_s": float(shear["seconds"]), "wall_s": wall,
        "full_test_estimate_s": preparation_s * scale + full_shear_s,
        "tau_over_sigma": results["tau_peak_kpa"] / results["sigma_measured_kpa"],
        "peak_kind": results["peak_kind"],
        # a finished test that may not enter an envelope (its normal stress strayed, say) still shows its cost
        "note": "" if proc.returncode == 0 else "rejected: " + reason.split(": ")[-1][:80],
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grains", type=int, default=200)
    parser.add_argument("--box-mm", type=float, default=2.0)
    parser.add_argument("--shear-mm", type=float, default=0.3)
    parser.add_argument("--sigma-kpa", type=float, default=200.0)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--levers", nargs="+", default=DEFAULT_LEVERS, choices=sorted(LEVERS))
    args = parser.parse_args()
    if "previous" not in args.levers:
        args.levers = ["previous", *args.levers]
    print(f"reduced Daytona test: {args.grains} clumps in {args.box_mm:g} x {args.box_mm:g} mm, "
          f"{args.sigma_kpa:g} kPa, sheared {args.shear_mm:g} mm; {args.workers} at once", flush=True)
    with tempfile.TemporaryDirectory() as tmp:
        with ThreadPoolExecutor(args.workers) as pool:
            rows = list(pool.map(lambda name: run_lever(name, Path(tmp), args), args.levers))
    base = rows[0]
    if base["failed"]:
        sys.exit(f"the baseline failed: {base['failed']}")
    print(f"\n{'lever':<20} {'dt (s)':>9} {'steps/mm':>9} {'ssteps/s':>9} {'prep s':>7} {'shear s':>8} "
          f"{'full test s':>11} {'x faster':>8} {'tau/sigma':>9}")
    for row in rows:
        if row["failed"]:
            print(f"{row['lever']:<20} FAILED: {row['failed']}")
            continue
        speedup = base["full_test_estimate_s"] / row["full_test_estimate_s"]
        print(f"{row['lever']:<20} {row['dt_s']:9.3g} {row['steps_per_mm']:9.0f} {row['subsphere_steps_per_s']:9.3g} "
              f"{row['preparation_s']:7.1f} {row['shear_s']:8.1f} {row['full_test_estimate_s']:11.0f} "
              f"{speedup:8.2f} {row['tau_over_sigma']:9.3f}  {row['note']}")
    print()
    for name in args.levers:
        print(f"  {name}: {LEVERS[name][0]}")


if __name__ == "__main__":
    main()
