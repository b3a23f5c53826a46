"""2D descriptors at sample scale: grains per second for the full descriptor set, against a baseline in the same run.

Usage: .venv/bin/python benchmarks/describe2d_benchmark.py [--grains 1000] [--pixels 200]

The grains are real: projections of the twelve VCCTL sand grains of ../shared/data along their three axes,
voxelised about ``--pixels`` across, each turned by a random angle (seeded) to make ``--grains`` distinct masks.
Prints, on one core:
- grains per second of :func:`odec.descriptors.describe.describe_grain2d` (every descriptor of issue 3);
- the same for scikit-image's ``regionprops`` (area, perimeter, axes, eccentricity, solidity, Feret), the baseline a
  user would otherwise reach for, and the ratio of the two; the ratio is the figure to read on a shared machine;
- where the time goes, per descriptor family, on one grain.
"""

import argparse
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402
from scipy import ndimage  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
DATA = REPO.parent / "shared" / "data" / "vcctl-ma106a-fine"

from odec.descriptors import fourier, shape2d  # noqa: E402
from odec.descriptors.describe import describe_grain2d  # noqa: E402
from odec.geometry.outline import trace_outline  # noqa: E402
from odec.grains.grain2d import grain_from_mask  # noqa: E402
from odec.geometry.harmonics import read_anm, voxelize_sh  # noqa: E402

TARGET_PER_SECOND = 200


def projections(pixels):
    files = sorted(DATA.glob("*.dat"))
    if not files:
        sys.exit(f"no VCCTL grains at {DATA}")
    for path in files:
        volume, _ = voxelize_sh(read_anm(path), voxels_across=int(pixels * 0.8))
        for axis in range(3):
            yield volume.any(axis=axis)


def sample(count, pixels, seed=0):
    rng = np.random.default_rng(seed)
    shapes = list(projections(pixels))
    grains = []
    for k in range(count):
        base = shapes[k % len(shapes)]
        turned = ndimage.rotate(base.astype(np.float32), rng.uniform(0, 360), order=1, reshape=True) > 0.5
        turned = ndimage.binary_fill_holes(np.pad(turned, 3))
        labels, n = ndimage.label(turned)
        if n > 1:
            turned = labels == (np.argmax(np.bincount(labels.ravel())[1:]) + 1)
        grains.append(grain_from_mask(turned, 0.002, source="bench", label=k + 1))
    return grains


def rate(function, grains):
    start = time.perf_counter()
    for grain in grains:
        function(grain)
    return len(grains) / (time.perf_counter() - start)


def regionprops_baseline(grain):
    from skimage.measure import regionprops

    props = regionprops(grain.mask.astype(np.uint8))[0]
    return (props.area, props.perimeter, props.axis_major_length, props.axis_minor_length, props.eccentricity,
            props.solidity, props.feret_diameter_max)


def breakdown(grain):
    outline = trace_outline(grain.mask)
    hull = shape2d.convex_hull(outline)
    feret = shape2d.feret_diameters(outline, hull=hull)
    r_in = shape2d.inscribed_circle_radius(grain.mask)
    parts = {
        "outline (blur + marching squares)": lambda: trace_outline(grain.mask),
        "hull, Feret, elongation, ellipse": lambda: (shape2d.convex_hull(outline), shape2d.elongation(
            outline, feret=shape2d.feret_diameters(outline, hull=hull)), shape2d.equivalent_ellipse(outline)),
        "inscribed circle + Wadell roundness": lambda: (shape2d.inscribed_circle_radius(grain.mask),
                                                        shape2d.wadell_roundness(outline, r_in)),
        "fractal dimension (divider)": lambda: shape2d.fractal_dimension(outline, feret_max=feret[0]),
        "SF, AF": lambda: (shape2d.shape_factor(outline), shape2d.angularity_factor(outline)),
        "erosion-dilation texture": lambda: shape2d.erosion_dilation_texture(grain.mask),
        "Fourier (R-theta, complex)": lambda: (fourier.radius_fourier(fourier.radius_signature(outline).radius),
                                               fourier.complex_fourier(outline)),
    }
    result = {}
    for name, part in parts.items():
        start = time.perf_counter()
        for _ in range(20):
            part()
        result[name] = (time.perf_counter() - start) / 20 * 1e3
    return result


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grains", type=int, default=1000)
    parser.add_argument("--pixels", type=int, default=200, help="grain size in pixels (about)")
    args = parser.parse_args()
    grains = sample(args.grains, args.pixels)
    sizes = np.array([g.mask.shape for g in grains])
    print(f"{len(grains)} real grain projections, {sizes.mean(axis=0).round().astype(int).tolist()} pixels on "
          f"average (rows, cols), {np.mean([g.pixel_count for g in grains]):.0f} grain pixels")
    describe_grain2d(grains[0])  # imports and caches out of the timing
    regionprops_baseline(grains[0])
    odec_rate = rate(describe_grain2d, grains)
    base_rate = rate(regionprops_baseline, grains)
    print(f"odec full descriptor set : {odec_rate:8.1f} grains/s (target {TARGET_PER_SECOND})")
    print(f"skimage regionprops      : {base_rate:8.1f} grains/s (7 basic properties)")
    print(f"ratio odec / regionprops : {odec_rate / base_rate:8.2f} (time per grain: odec takes "
          f"{base_rate / odec_rate:.1f}x as long for about 40 descriptors against 7)")
    print("time per grain by descriptor family (ms):")
    for name, ms in breakdown(grains[0]).items():
        print(f"  {name:<38} {ms:6.2f}")


if __name__ == "__main__":
    main()
