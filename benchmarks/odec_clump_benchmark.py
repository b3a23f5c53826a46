"""ODEC clumps, measured side by side in one run: lazy vs naive greedy, and odec vs the `multisphere` package.

Usage: .venv/bin/python benchmarks/odec_clump_benchmark.py [--grains N] [--voxels-across V] [--no-peer]

Prints, on the real VCCTL grains of ../shared/data (voxelised V voxels across their equivalent diameter):
- lazy vs naive greedy on small grains: identical spheres, and the time ratio;
- spheres, coverage, excess and seconds to reach 90, 95 and 98 % coverage, for odec and for `multisphere`
  (Buchele et al., GPL: installed into a temporary folder by this script and used only as a peer here, never
  imported by odec);
- a 2D grain of about 200 x 200 pixels to 98 %;
- peak memory of one 3D clump at about 256^3 voxels (in a child process);
- the dissertation's tables 6.1 and 6.2 as reference rows.
Ratios are measured in the same run; the machine is shared, so read them, not the absolute seconds.
"""

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
DATA = REPO.parent / "shared" / "data" / "vcctl-ma106a-fine"

from odec.clumps.coverage import odec_clump  # noqa: E402
from odec.clumps.report import clump_quality  # noqa: E402
from odec.geometry.harmonics import read_anm, voxelize_sh  # noqa: E402

TARGETS = (0.90, 0.95, 0.98)
TABLE_6_1 = {0.98: "9-14", 0.95: "4-8", 0.90: "3-6", 0.85: "2-4"}  # discs, Daytona Beach (2D)
TABLE_6_2 = {0.98: ("217-297", "251-296"), 0.95: ("98-126", "123-133"), 0.90: ("49-57", "61-62"),
             0.85: ("32", "35-39")}  # spheres, Michigan Dune and Daytona Beach (3D)


def grains(count, voxels_across):
    files = sorted(DATA.glob("*.dat"))[:count]
    if not files:
        sys.exit(f"no VCCTL grains at {DATA}")
    for f in files:
        mask, _ = voxelize_sh(read_anm(f), voxels_across=voxels_across)
        yield f.stem.split("-")[-1], mask


class _Result:
    """Adapter so clump_quality can score any sphere list (centres and radii in voxels)."""

    def __init__(self, centres, radii):
        self.centres_vox = np.asarray(centres, float)
        self.radii_vox = np.asarray(radii, float)


def coverage_of(mask, centres, radii):
    grids = np.indices(mask.shape)
    covered = np.zeros(mask.shape, bool)
    for c, r in zip(centres, radii):
        lo = np.maximum(np.floor(c - r).astype(int), 0)
        hi = np.minimum(np.ceil(c + r).astype(int) + 1, mask.shape)
        sl = tuple(slice(a, b) for a, b in zip(lo, hi))
        d2 = sum((g[sl] - ck) ** 2 for g, ck in zip(grids, c))
        covered[sl] |= d2 < r * r
    return float((covered & mask).sum() / mask.sum())


def install_peer():
    target = Path(tempfile.mkdtemp(prefix="odec-peer-"))
    proc = subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--target", str(target),
                           "multisphere==1.1.1"], capture_output=True, text=True)
    if proc.returncode != 0:
        print(f"peer: could not install multisphere ({proc.stderr.strip().splitlines()[-1:]}); skipped")
        return None
    # The package's __init__ imports its pyvista viewer; load just the reconstruction modules as a package shell.
    import importlib
    import types

    package = types.ModuleType("multisphere")
    package.__path__ = [str(target / "multisphere")]
    sys.modules["multisphere"] = package
    datatypes = importlib.import_module("multisphere.multisphere_datatypes")
    reconstruction = importlib.import_module("multisphere.multisphere_reconstruction")
    return types.SimpleNamespace(VoxelGrid=datatypes.VoxelGrid,
                                 multisphere_from_voxels=reconstruction.multisphere_from_voxels)


def peer_clump(mss, mask, target):
    grid = mss.VoxelGrid(mask.astype(np.uint8), voxel_size=1.0, origin=(0.0, 0.0, 0.0))
    started = time.perf_counter()
    pack = mss.multisphere_from_voxels(voxel_grid=grid, precision=target, min_radius_vox=1, max_spheres=2000)
    seconds = time.perf_counter() - started
    return np.asarray(pack.centers), np.asarray(pack.radii), seconds


def memory_child(voxels_across):
    code = f"""
import resource, sys, time
sys.path.insert(0, {str(REPO)!r})
from odec.geometry.harmonics import read_anm, voxelize_sh
from odec.clumps.coverage import odec_clump
mask, _ = voxelize_sh(read_anm({str(sorted(DATA.glob('*.dat'))[0])!r}), voxels_across={voxels_across})
before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
t = time.perf_counter(); r = odec_clump(mask, coverage=0.95); t = time.perf_counter() - t
print(mask.shape, r.n_spheres, round(t, 2), resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0)
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    return out.stdout.strip() or out.stderr.strip().splitlines()[-1]


def section_2d(args):
    from skimage.transform import resize

    print("\n== 2D: projections resized to 200 x 200 pixels, to 98 % ==")
    for name, mask in grains(min(args.grains, 3), 60):
        projection = mask.any(axis=2)
        projection = projection[projection.any(1)][:, projection.any(0)]
        image = np.pad(resize(projection.astype(float), (196, 196), order=1) > 0.5, 2)
        r = odec_clump(image, coverage=0.98)
        print(f"grain {name}: {image.shape}, {r.n_spheres} discs, coverage {r.coverage:.3f}, "
              f"{1000 * r.seconds:.0f} ms (target 50 ms), candidate stages {r.extra['candidate_stages']}")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--grains", type=int, default=4)
    parser.add_argument("--voxels-across", type=int, default=60)
    parser.add_argument("--no-peer", action="store_true")
    parser.add_argument("--no-memory", action="store_true")
    parser.add_argument("--only-2d", action="store_true", help="just the 2D section")
    args = parser.parse_args()

    if args.only_2d:
        return section_2d(args)
    print("== lazy vs naive greedy (same spheres?), grains 20 voxels across, 90 % ==")
    for name, mask in grains(args.grains, 20):
        lazy = odec_clump(mask, coverage=0.9)
        naive = odec_clump(mask, coverage=0.9, method="naive")
        same = np.array_equal(lazy.centres_vox, naive.centres_vox) and np.array_equal(lazy.radii_vox,
                                                                                      naive.radii_vox)
        print(f"grain {name}: {lazy.n_spheres} spheres, identical={same}, naive/lazy time = "
              f"{naive.seconds / lazy.seconds:.1f} ({naive.gain_evaluations} vs {lazy.gain_evaluations} gain "
              f"evaluations)")

    mss = None if args.no_peer else install_peer()
    print(f"\n== 3D, grains {args.voxels_across} voxels across ==")
    print(f"{'grain':>6} {'array':>15} {'target':>6} | {'odec n':>6} {'cov':>6} {'excess':>7} {'s':>6} | "
          f"{'peer n':>6} {'cov':>6} {'excess':>7} {'s':>6} | {'peer/odec':>10}")
    for name, mask in grains(args.grains, args.voxels_across):
        padded = np.pad(mask, 1)
        for target in TARGETS:
            ours = odec_clump(padded, coverage=target)
            oq = clump_quality(padded, ours)
            row = (f"{name:>6} {str(padded.shape):>15} {target:>6.2f} | {ours.n_spheres:>6} {ours.coverage:>6.3f} "
                   f"{oq['excess']:>7.4f} {ours.seconds:>6.2f} |")
            if mss is not None:
                centres, radii, seconds = peer_clump(mss, padded, target)
                pq = clump_quality(padded, _Result(centres, radii))
                cov = coverage_of(padded, centres, radii)
                same = odec_clump(padded, coverage=min(cov, 1.0))
                sq = clump_quality(padded, same)
                # the peer's spheres protrude; let odec's protrude as far as keeps its excess within the peer's
                matched = None
                for protrusion in (0.25, 0.5, 0.75, 1.0, 1.5, 2.0):
                    trial = odec_clump(padded, coverage=min(cov, 1.0), protrusion=protrusion)
                    tq = clump_quality(padded, trial)
                    if tq["excess"] > pq["excess"]:
                        break
                    matched = (protrusion, trial, tq)
                row += (f" {len(radii):>6} {cov:>6.3f} {pq['excess']:>7.4f} {seconds:>6.2f} | "
                        f"{seconds / ours.seconds:>10.2f} | odec at the peer's coverage: {same.n_spheres} spheres, "
                        f"excess {sq['excess']:.4f}, {same.seconds:.2f} s")
                if matched:
                    protrusion, trial, tq = matched
                    row += (f"; with protrusion {protrusion} voxel (excess {tq['excess']:.4f} <= peer's): "
                            f"{trial.n_spheres} spheres")
            print(row)

    section_2d(args)

    if not args.no_memory:
        print("\n== memory at about 256^3 (child process: shape, spheres, seconds, peak RSS MB) ==")
        print(memory_child(118))

    print("\n== reference: the dissertation (Matlab; 96 h per 3D grain) ==")
    print("coverage | table 6.1 discs (Daytona 2D) | table 6.2 spheres Michigan Dune | Daytona Beach")
    for c in (0.98, 0.95, 0.90, 0.85):
        print(f"{c:>7.0%} | {TABLE_6_1[c]:>28} | {TABLE_6_2[c][0]:>31} | {TABLE_6_2[c][1]}")


if __name__ == "__main__":
    main()
