"""Campaign speed (issue 8), measured against baselines taken in the same run (these machines are noisy).

1. Orchestration overhead: wall time of ``odec campaign run`` on 6 short runs with 2 workers, against the sum of the
   runs' LIGGGHTS times divided by 2. Goal: at most 3 % more.
2. Parallel speed-up: the same campaign with 1 worker and with 2. Goal: 2 workers take at most 0.6 of the time.
3. Script speed: sphere-steps per second of odec's shear stage, against a minimal hand-written LIGGGHTS script that
   shears the same consolidated sample (same contact law, force-measuring meshes, time step, shear speed, and the
   measured forces printed as often as odec's history; no servo, no dumps, thermo once, LIGGGHTS' default
   neighbour and sorting settings). Goal: odec at least 0.9 of the minimal script's rate.

    .venv/bin/python benchmarks/campaign_benchmark.py [--grains 800 --box-mm 4]   (about 2 minutes)
"""

import argparse
import json
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd

ODEC = [sys.executable, "-m", "odec.cli"]

CAMPAIGN = """
[campaign]
name = "bench"
[[material]]
name = "spheres"
particles = "spheres"
[grid]
normal_stress_kpa = [100, 150, 200]
assemblies = 2
[box]
grains = {grains}
length_mm = {box}
width_mm = {box}
[gradation]
d50_mm = 0.375
cu = 1.2
classes = 3
"""

_LOOP = re.compile(r"Loop time of ([0-9.eE+-]+) on \d+ procs for (\d+) steps with (\d+) atoms")


def campaign_wall(campaign_file, out, workers):
    started = time.monotonic()
    proc = subprocess.run(ODEC + ["campaign", "run", str(campaign_file), "--output", str(out), "--workers",
                                  str(workers)], capture_output=True, text=True)
    if proc.returncode != 0:
        sys.exit(f"campaign failed:\n{proc.stderr}")
    return time.monotonic() - started, pd.read_csv(out / "results.csv")


def shear_loop(log_text, steps):
    """(seconds, steps, atoms) of the run command with ``steps`` steps: the shear stage."""
    for seconds, n, atoms in _LOOP.findall(log_text):
        if int(n) == steps:
            return float(seconds), int(n), int(atoms)
    raise SystemExit(f"no loop of {steps} steps in the log")


def minimal_script(run_dir, out_dir):
    """A hand-written shear stage of the consolidated sample of ``run_dir``; returns the script's folder."""
    from odec.liggghts.parsers import parse_dump_custom

    params = json.loads((run_dir / "parameters.json").read_text())
    v = params["liggghts_variables"]
    s = params["settings"]
    atoms = parse_dump_custom(run_dir / "consolidated.dump")[-1].data
    raw = (run_dir / "shear.txt").read_text().splitlines()
    zplaten = float(raw[1].split()[2])  # first shear row: platen height
    out_dir.mkdir(parents=True, exist_ok=True)
    lines = ["LIGGGHTS data file: consolidated sample", "", f"{len(atoms)} atoms", "3 atom types", "",
             f"{v['xlo']} {v['xhi']} xlo xhi", f"{v['ylo']} {v['yhi']} ylo yhi", f"{v['zlo']} {v['zhi']} zlo zhi", "",
             "Atoms", ""]
    for k, row in enumerate(atoms.itertuples(), start=1):
        lines.append(f"{k} 1 {2 * row.radius!r} {s['density']!r} {row.x!r} {row.y!r} {row.z!r}")
    (out_dir / "sample.data").write_text("\n".join(lines) + "\n")
    for name in ("lower_box.stl", "upper_box.stl", "platen.stl"):
        (out_dir / name).write_text((run_dir / name).read_text())
    e, nu, rest = s["youngs_modulus_pa"], s["poisson_ratio"], s["restitution"]
    mu = s["friction"]
    script = f"""atom_style sphere
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
read_data sample.data
neighbor {v['skin']} bin
pair_style gran model hertz tangential history
pair_coeff * *
fix m1 all property/global youngsModulus peratomtype {e} {e} {e}
fix m2 all property/global poissonsRatio peratomtype {nu} {nu} {nu}
fix m3 all property/global coefficientRestitution peratomtypepair 3 {' '.join([str(rest)] * 9)}
fix m4 all property/global coefficientFriction peratomtypepair 3 {mu} 0 0 0 0 0 0 0 0
timestep {v['dt']}
fix gravity all gravity 9.81 vector 0.0 0.0 -1.0
fix lower all mesh/surface/stress file lower_box.stl type 2
fix upper all mesh/surface/stress file upper_box.stl type 2
fix platen all mesh/surface/stress file platen.stl type 3 move 0.0 0.0 {zplaten}
fix walls all wall/gran model hertz tangential history mesh n_meshes 3 meshes lower upper platen
fix integrate all nve/sphere
fix shear all move/mesh mesh upper linear {v['vshear']} 0.0 0.0
fix carry all move/mesh mesh platen linear {v['vshear']} 0.0 0.0
variable step equal step
variable fx equal f_upper[1]
variable fz equal f_platen[3]
fix history all print {v['nhist']} "${{step}} ${{fx}} ${{fz}}" screen no file shear.txt
thermo 100000
run {v['nshear']}
"""
    (out_dir / "in.minimal").write_text(script)
    return out_dir


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grains", type=int, default=800, help="spheres per run (default 800, as in table 7.2)")
    parser.add_argument("--box-mm", type=float, default=4.0)
    args = parser.parse_args()
    from odec.liggghts.profile import LiggghtsProfile, liggghts_environment

    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        campaign = tmp / "bench.toml"
        campaign.write_text(CAMPAIGN.format(grains=args.grains, box=args.box_mm))
        wall_2, table_2 = campaign_wall(campaign, tmp / "two", 2)
        wall_1, table_1 = campaign_wall(campaign, tmp / "one", 1)
        liggghts_2 = table_2["liggghts_seconds"].sum()
        overhead = wall_2 / (liggghts_2 / 2) - 1
        print(f"campaign of {len(table_2)} runs ({args.grains} spheres each), 2 workers: wall {wall_2:.1f} s, "
              f"LIGGGHTS {liggghts_2:.1f} s in all")
        print(f"  orchestration overhead: {100 * overhead:+.1f} % of LIGGGHTS time / 2 workers (goal <= 3 %)")
        liggghts_1 = table_1["liggghts_seconds"].sum()
        print(f"  1 worker: wall {wall_1:.1f} s, LIGGGHTS {liggghts_1:.1f} s: overhead "
              f"{100 * (wall_1 / liggghts_1 - 1):+.1f} % (no waiting for a partner run)")
        print(f"  2 workers / 1 worker = {wall_2 / wall_1:.2f} (goal <= 0.6)")

        run_dir = next((tmp / "one" / "runs").iterdir())
        params = json.loads((run_dir / "parameters.json").read_text())
        steps = params["liggghts_variables"]["nshear"]
        odec_s, _, atoms = shear_loop((run_dir / "log.liggghts").read_text(), steps)
        folder = minimal_script(run_dir, tmp / "minimal")
        binary = LiggghtsProfile().binary
        proc = subprocess.run([binary, "-in", "in.minimal", "-log", "log.minimal"], cwd=folder, capture_output=True,
                              text=True, env=liggghts_environment())
        if proc.returncode != 0 or "ERROR" in proc.stdout:
            sys.exit("minimal script failed:\n" + proc.stdout[-2000:])
        minimal_s, _, minimal_atoms = shear_loop((folder / "log.minimal").read_text(), steps)
        odec_rate = atoms * steps / odec_s
        minimal_rate = minimal_atoms * steps / minimal_s
        print(f"shear stage, {steps} steps: odec {odec_rate:.3g} sphere-steps/s, minimal script "
              f"{minimal_rate:.3g} sphere-steps/s; odec / minimal = {odec_rate / minimal_rate:.2f} (goal >= 0.9)")


if __name__ == "__main__":
    main()
