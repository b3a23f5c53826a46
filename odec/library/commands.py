"""``odec library ...``: the shape library from the command line (thin wrappers of the library modules)."""

import sys
from pathlib import Path

from .store import open_library


def cmd_list(args):
    with open_library(args.db, write=False) as library:
        rows = library.samples()
        print(f"{'sample':<24} {'location':<28} {'D50 mm':>7} {'Cu':>6} {'n':>5} {'grains':>6} {'2D cl':>5} "
              f"{'3D cl':>5}  source")
        for r in rows:
            location = (r["location"] or "")[:28]
            print(f"{r['name'][:24]:<24} {location:<28} {_num(r['d50_mm']):>7} {_num(r['cu']):>6} "
                  f"{_num(r['sample_size']):>5} {r['grains']:>6} {r['clumps_2d']:>5} {r['clumps_3d']:>5}  "
                  f"{r['source']}{' (built in)' if r['builtin'] else ''}")
        print(f"{len(rows)} samples in {library.path}")
    return 0


def _num(value):
    return "-" if value is None else f"{value:g}"


def cmd_show(args):
    with open_library(args.db, write=False) as library:
        row = library.sample(args.sample)
        print(f"{row['name']}: {row['location'] or 'location not recorded'}; origin {row['origin_type']}")
        print(f"  D50 {_num(row['d50_mm'])} mm, D10 {_num(row['d10_mm'])} mm, Cu {_num(row['cu'])}, sample size "
              f"{_num(row['sample_size'])} ({row['source']})")
        for fact in library.facts(row["id"]):
            print(f"  {fact['quantity']:<28} {fact['value']:<12g} {fact['source']}")
        grains = library.grains(row["id"])
        for dimension in (2, 3):
            mine = [g for g in grains if g["dimension"] == dimension]
            if mine:
                sizes = [g["equivalent_diameter_mm"] for g in mine]
                print(f"  {len(mine)} {dimension}D grains, equivalent diameter {min(sizes):.3g}-{max(sizes):.3g} mm")
        for dimension in (2, 3):
            for k, c in enumerate(library.clumps(row["id"], dimension=dimension), start=1):
                word = "discs" if dimension == 2 else "spheres"
                achieved = "" if c["coverage_achieved"] is None else f", achieved {c['coverage_achieved']:.3f}"
                target = "" if c["coverage_target"] is None else f"target {c['coverage_target']:g}"
                print(f"  {dimension}D clump {k}: {c['n_spheres']} {word}, {target}{achieved}; {c['source']}")
    return 0


def cmd_add(args):
    from .ingest import AddSettings, add_files, print_progress

    settings = AddSettings(pixel_size_mm=args.pixel_size, voxels_across=args.voxels_across, size_mm=args.size_mm,
                           threshold=args.threshold, polarity=args.polarity, clean_radius=args.clean_radius,
                           keep_border=args.keep_border, repair=args.repair, coverage=args.coverage,
                           max_spheres=args.max_spheres, sh_degree=args.sh_degree)
    create = {"location": args.location or "", "origin_type": args.origin or "not stated", "d50_mm": args.d50_mm,
              "d10_mm": args.d10_mm, "cu": args.cu, "sample_size": args.sample_size}
    with open_library(args.db, write=True) as library:
        new = library.sample_id(args.sample) is None
        report = add_files(library, args.sample, args.files, settings, workers=args.workers,
                           progress=print_progress, create_sample=create)
        if new:
            print(f"new sample {args.sample!r}")
        for region in report.skipped_regions:
            print(f"skipped region {region.label} of {region.source} ({region.size} px/voxels): {region.reason}")
        for source, label, reason in report.failed:
            print(f"failed: {source}#{label}: {reason}", file=sys.stderr)
        print(f"{args.sample}: {len(report.added)} grain(s) added or completed, {len(report.unchanged)} already in "
              f"the library (not recomputed), {len(report.failed)} failed -> {library.path}")
    return 1 if report.failed else 0


def cmd_export(args):
    from .export import library_tables, write_tables

    with open_library(args.db, write=False) as library:
        paths = write_tables(library_tables(library, args.sample), args.output, fmt=args.format)
    for path in paths:
        print(f"wrote {path}")
    return 0


def cmd_export_clump(args):
    from ..atomic import write_text_atomic
    from ..clumps.report import plot_spheres
    from .export import clump_by_index, multisphere_text

    with open_library(args.db, write=False) as library:
        row, clump = clump_by_index(library, args.sample, args.dimension, args.index)
        target = write_text_atomic(Path(args.output), multisphere_text(row, clump))
    word = "discs" if args.dimension == 2 else "spheres"
    spheres = clump["spheres"]
    picture = plot_spheres(spheres[:, :3], spheres[:, 3], target.with_suffix(".png"),
                           views=((0, 2),) if args.dimension == 2 else ((1, 2), (0, 2), (0, 1)),
                           title=f"{row['name']}, {args.dimension}D clump {args.index}: {clump['n_spheres']} {word}")
    print(f"wrote {target} and {picture}: {row['name']}, {args.dimension}D clump {args.index}, {clump['n_spheres']} "
          f"{word} ({clump['source']})")
    return 0


def cmd_site(args):
    from .site import write_site

    def progress(done, total, name):
        print(f"  [{done}/{total}] {name}", file=sys.stderr, flush=True)

    with open_library(args.db, write=False) as library:
        out = write_site(library, args.output, progress=progress)
    print(f"wrote {out / 'index.html'}")
    return 0


def add_parser(sub):
    """The ``library`` subcommand and its own subcommands."""
    import argparse

    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--db", help="library file (default $ODEC_LIBRARY, else ~/.local/share/odec/library.sqlite)")
    p = sub.add_parser("library", help="the particle shape library: samples, grains, descriptors, clumps")
    lib = p.add_subparsers(dest="library_command", metavar="ACTION")

    q = lib.add_parser("list", parents=[common], help="every sample (the built-in ones need no setup)")
    q.set_defaults(func=cmd_list)

    q = lib.add_parser("show", parents=[common], help="one sample: gradation, published values, grains, clumps")
    q.add_argument("sample")
    q.set_defaults(func=cmd_show)

    q = lib.add_parser("add", parents=[common], help="add grain files to a sample (created if new): descriptors "
                                                     "and clumps are computed; finished grains are not redone")
    q.add_argument("sample")
    q.add_argument("files", nargs="+", help="images, CT stacks (TIFF or folder), .npy masks, meshes, .dat files")
    q.add_argument("--pixel-size", type=float, help="pixel (2D) or voxel (3D volumes and meshes) size, mm")
    q.add_argument("--voxels-across", type=int, default=100, help="meshes and .dat grains: voxels across (100)")
    q.add_argument("--size-mm", type=float, help=".dat grains: equivalent diameter to scale to (mm)")
    q.add_argument("--threshold", type=float, help="grey threshold (default Otsu's)")
    q.add_argument("--polarity", choices=["auto", "light", "dark"], default="auto")
    q.add_argument("--clean-radius", type=int, default=1)
    q.add_argument("--keep-border", action="store_true", help="keep grains cut by the image border")
    q.add_argument("--repair", action="store_true", help="repair meshes that are not watertight")
    q.add_argument("--coverage", type=float, help="ODEC coverage target (default 0.98 in 2D, 0.85 in 3D)")
    q.add_argument("--max-spheres", type=int, help="ODEC sphere budget")
    q.add_argument("--sh-degree", type=int, default=20, help="3D spherical-harmonic degree (20)")
    q.add_argument("--workers", type=int, default=1, help="grains analysed at once (processes), default 1")
    q.add_argument("--location", help="new sample: where it comes from")
    q.add_argument("--origin", help="new sample: beach, dune, river, processed ...")
    q.add_argument("--d50-mm", type=float, help="new sample: D50 (mm)")
    q.add_argument("--d10-mm", type=float, help="new sample: D10 (mm)")
    q.add_argument("--cu", type=float, help="new sample: Cu = D60/D10")
    q.add_argument("--sample-size", type=int, help="new sample: grains needed (chapter 5)")
    q.set_defaults(func=cmd_add)

    q = lib.add_parser("export", parents=[common], help="tables as CSV files or one Excel workbook")
    q.add_argument("sample", nargs="?", help="one sample (default: all)")
    q.add_argument("-o", "--output", required=True, help="output folder")
    q.add_argument("--format", choices=["csv", "xlsx"], default="csv", help="csv (default) or xlsx (openpyxl)")
    q.set_defaults(func=cmd_export)

    q = lib.add_parser("export-clump", parents=[common], help="one clump as a LIGGGHTS multisphere file")
    q.add_argument("sample")
    q.add_argument("--dimension", type=int, choices=[2, 3], default=3)
    q.add_argument("--index", type=int, default=1, help="clump number within the sample and dimension (from 1)")
    q.add_argument("-o", "--output", required=True, help="file to write (e.g. grain.multisphere)")
    q.set_defaults(func=cmd_export_clump)

    q = lib.add_parser("site", parents=[common], help="the library as a static web site")
    q.add_argument("output", help="output folder (replaced)")
    q.set_defaults(func=cmd_site)
    return p
