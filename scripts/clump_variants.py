"""The table-7.8 Daytona clump re-clumped with fewer spheres, for issue 18's clump study (phi against sub-spheres
per grain), and what the dissertation protocol's time step and cost make of each.

    .venv/bin/python scripts/clump_variants.py [--write]

The shape is the union of the dissertation's 39 spheres (table 7.8, odec's ``daytona-beach-3d-1``), voxelised at
VOXELS_ACROSS voxels across its equivalent diameter and covered again by the ODEC greedy (`odec_clump`, the
biggest uncovered volume first) up to a budget of n spheres. Per budget it prints the spheres, the share of the
union they cover, the smallest sphere and the longest extent (both over the equivalent diameter), the time step
of table 7.2's Daytona test (`odec.shear.setup.derive`, the dissertation protocol's linear contacts) and the
cost of the test relative to the 39-sphere clump, taken as sub-spheres / time step (a step costs about as much as
its sub-spheres: a model, not a timed run). With ``--write`` it writes each variant to
``workflows/clumps/daytona-3d-sN.multisphere``, the files that ``workflows/clumps/daytona-3d-sN.toml`` shear.
"""

import argparse
from pathlib import Path

import numpy as np

from odec.campaigns.plan import plan_campaign
from odec.campaigns.spec import load_campaign
from odec.clumps.builtin import builtin_clump
from odec.clumps.coverage import odec_clump
from odec.clumps.io import format_multisphere
from odec.clumps.mass import cell_centres, union_grid
from odec.clumps.shapes import GrainShape
from odec.shear.setup import derive

REPO = Path(__file__).resolve().parents[1]
CLUMPS = REPO / "workflows" / "clumps"
BUDGETS = (10, 20, 30)
VOXELS_ACROSS = 80
SOURCE = "daytona-beach-3d-1"


def union_mask(shape, voxels_across=VOXELS_ACROSS):
    """The union of a normalised clump's spheres as a voxel mask, and the coordinate of voxel [0, 0, 0]'s centre
    and the voxel size (in equivalent diameters)."""
    size = 1.0 / voxels_across
    lo = (shape.centres - shape.radii[:, None]).min(axis=0) - 3 * size
    hi = (shape.centres + shape.radii[:, None]).max(axis=0) + 3 * size
    cells = tuple(len(np.arange(a, b, size)) for a, b in zip(lo, hi))
    first_centre = np.array([axis[0] for axis in cell_centres(lo, size, cells)])
    return union_grid(shape.centres, shape.radii, lo, size, cells), first_centre, size


def variants(budgets=BUDGETS):
    """The re-clumped variants: one dict per budget (``shape``, ``coverage`` of the union, ``text`` of its
    multisphere file), after the source clump itself."""
    source = builtin_clump(SOURCE)
    original = GrainShape.from_spheres(SOURCE, source.centres, source.radii)
    mask, origin, size = union_mask(original)
    rows = [{"name": SOURCE, "shape": original, "coverage": 1.0, "text": None}]
    for budget in budgets:
        clump = odec_clump(mask, coverage=1.0, max_spheres=budget)
        centres = origin + np.asarray(clump.centres_vox) * size
        radii = np.asarray(clump.radii_vox) * size
        name = f"daytona-3d-s{budget}"
        comment = (f"{name}: the union of the 39 spheres of Das's table 7.8 Daytona clump ({SOURCE}), voxelised "
                   f"at {VOXELS_ACROSS} voxels across its equivalent diameter and covered by the ODEC greedy "
                   f"with at most {budget} spheres ({clump.coverage:.1%} of the union); unit: the union's "
                   f"equivalent diameter; written by scripts/clump_variants.py")
        rows.append({"name": name, "shape": GrainShape.from_spheres(name, centres, radii),
                     "coverage": clump.coverage, "text": format_multisphere(centres, radii, comment=comment)})
    return rows


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true", help="write workflows/clumps/daytona-3d-sN.multisphere")
    args = parser.parse_args()
    run = next(r for r in plan_campaign(load_campaign(REPO / "workflows" / "speed" / "table7_2-i4e-3.toml"))
               if r.material == "daytona")
    rows = variants()
    reference = None
    print(f"table 7.2's Daytona test ({run.settings.grains} grains, {run.settings.contact_model}), "
          f"its clump re-clumped at {VOXELS_ACROSS} voxels across")
    print(f"{'clump':<20} {'spheres':>7} {'of union':>8} {'r_min/D':>7} {'longest/D':>9} {'dt (s)':>9} "
          f"{'cost':>6}")
    for row in rows:
        shape = row["shape"]
        timestep = derive(run.settings, shape).timestep_s
        cost = len(shape.radii) / timestep
        reference = reference or cost
        print(f"{row['name']:<20} {len(shape.radii):>7} {row['coverage']:>8.3f} {shape.smallest_radius:>7.3f} "
              f"{shape.longest_extent:>9.3f} {timestep:>9.3g} {cost / reference:>6.2f}")
        if args.write and row["text"] is not None:
            CLUMPS.mkdir(parents=True, exist_ok=True)
            (CLUMPS / f"{row['name']}.multisphere").write_text(row["text"])
    print("cost: sub-spheres / time step, relative to the 39-sphere clump (a model of the LIGGGHTS time)")


if __name__ == "__main__":
    main()
