"""3D descriptors of the twelve real VCCTL grains at about 128^3 voxels: grains per second for the full set
(spherical harmonics to degree 20 included), against a baseline measured in the same run.

Usage: .venv/bin/python benchmarks/describe3d_benchmark.py [--voxels-across 100] [--degree 20]

Prints, on one core:
- grains per second of :func:`odec.descriptors.describe3d.describe_grain3d` (target 2);
- the baseline: scikit-image's ``regionprops`` on the same volumes (volume, principal axes and inertia: the
  cheap 3D properties it has; its ``solidity`` takes about 30 s per grain here, so it is left out), and the ratio;
- where the time goes on one grain;
- the spherical-harmonic fit's speed against a naive fit that uses scipy's ``sph_harm_y`` on every surface point.
"""

import argparse
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
DATA = REPO.parent / "shared" / "data" / "vcctl-ma106a-fine"

from odec.descriptors import shape3d  # noqa: E402
from odec.descriptors.describe3d import describe_grain3d  # noqa: E402
from odec.geometry.spherical import fit_harmonics, to_spherical  # noqa: E402
from odec.grains.grain3d import grain_from_sh  # noqa: E402

TARGET_PER_SECOND = 2.0


def naive_fit(points, degree):
    """Least squares on every surface point with scipy's sph_harm_y (the straightforward way)."""
    from scipy.special import sph_harm_y_all

    r, theta, phi = to_spherical(points)
    harmonics = sph_harm_y_all(degree, degree, theta, phi)
    columns = []
    for n in range(degree + 1):
        columns.append(harmonics[n, 0].real)
        for m in range(1, n + 1):
            columns.extend([2 * harmonics[n, m].real, -2 * harmonics[n, m].imag])
    return np.linalg.lstsq(np.column_stack(columns), r, rcond=None)[0]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--voxels-across", type=int, default=100)
    parser.add_argument("--degree", type=int, default=20)
    args = parser.parse_args()
    files = sorted(DATA.glob("*.dat"))
    if not files:
        sys.exit(f"no VCCTL grains at {DATA}")
    grains = [grain_from_sh(f, voxels_across=args.voxels_across, size_mm=0.4) for f in files]
    shapes = np.array([g.mask.shape for g in grains])
    print(f"{len(grains)} real grains, {args.voxels_across} voxels across d_eq; arrays {shapes.min(axis=0).tolist()} "
          f"to {shapes.max(axis=0).tolist()}, {int(np.mean([g.mask.size for g in grains]) ** (1 / 3))}^3 on average")
    describe_grain3d(grains[0], sh_degree=args.degree)  # imports out of the timing
    start = time.perf_counter()
    rows = [describe_grain3d(g, sh_degree=args.degree).row for g in grains]
    odec_rate = len(grains) / (time.perf_counter() - start)

    from skimage.measure import regionprops

    start = time.perf_counter()
    for g in grains:
        p = regionprops(g.mask.astype(np.uint8))[0]
        _ = (p.area, p.axis_major_length, p.axis_minor_length, p.inertia_tensor_eigvals)
    base_rate = len(grains) / (time.perf_counter() - start)
    print(f"odec full 3D set (SH degree {args.degree}) : {odec_rate:6.2f} grains/s (target {TARGET_PER_SECOND:g})")
    print(f"skimage regionprops 3D              : {base_rate:6.2f} grains/s (volume, axes, inertia)")
    print(f"ratio odec / regionprops            : {odec_rate / base_rate:6.2f}")
    star = sum(r["star_shaped"] for r in rows)
    print(f"star-shaped about the centroid: {star}/{len(rows)}; SH RMS error (% of R0): "
          f"{np.nanmedian([100 * r['sh_rms_error_rel'] for r in rows]):.2f} median")

    grain = grains[0]
    vertices, faces = shape3d.surface_mesh(grain.mask)
    centre, axes, _ = shape3d.principal_axes(grain.mask)
    parts = {
        "surface (blur + marching cubes)": lambda: shape3d.surface_mesh(grain.mask),
        "principal axes": lambda: shape3d.principal_axes(grain.mask),
        "three principal views": lambda: shape3d.projection_masks(grain.mask, axes, centre),
        "star-shape test": lambda: shape3d.star_shape_violations(grain.mask, centre),
        f"SH fit, degree {args.degree}": lambda: fit_harmonics((vertices - centre) * grain.voxel_size_mm,
                                                               args.degree),
    }
    print("time on one grain (s):")
    for name, part in parts.items():
        start = time.perf_counter()
        part()
        print(f"  {name:<34} {time.perf_counter() - start:6.3f}")
    points = (vertices - centre) * grain.voxel_size_mm
    start = time.perf_counter()
    fit_harmonics(points, args.degree)
    ours = time.perf_counter() - start
    start = time.perf_counter()
    naive_fit(points, args.degree)
    naive = time.perf_counter() - start
    print(f"SH fit: odec {ours:.3f} s against {naive:.3f} s for sph_harm_y on all {len(points)} surface points "
          f"({naive / ours:.1f}x)")


if __name__ == "__main__":
    main()
