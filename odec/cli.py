"""The ``odec`` command: one subcommand per capability, each a thin wrapper of the Python API."""

import argparse
import os
import sys
from pathlib import Path

from . import __version__
from .errors import InputError, OdecError
from .shear.reference import TABLE_7_3 as REFERENCE_TABLE_7_3
from .validation import no_control_characters

# The main job is sized to finish in about 10 minutes on 2 cores (the Daytona clumps dominate: 39 spheres each).
DEMO_GRAINS = 250
DEMO_BOX_MM = 2.8
DEMO_SHEAR_MM = None  # the default, 0.4 of the box length


def _setting_help(setting, default):
    """An option's help from its schema: what it sets, its unit, what it takes, its default."""
    unit = f" [{setting.unit}]" if setting.unit else ""
    allowed = setting.describe()
    text = (f"{setting.help}{unit}" + (f"; {allowed}" if allowed and not setting.choices else "")
            + f"; default {default}")
    return text.replace("%", "%%")  # argparse formats help strings with %


def _void_ratio_or_settle(text):
    """--generation-void-ratio's value: a void ratio, or "settle" (spheres and discs settle under gravity where the
    protocol would grow them)."""
    from .shear.protocols import SETTLE

    if text == SETTLE:
        return SETTLE
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"a void ratio or {SETTLE!r}, got {text!r}") from None


def _shear_arguments(parser, *, grains, box_mm, shear_mm=None, own_sample=False):
    """The shear-test options. ``grains`` and ``box_mm`` are the sample when the protocol sets none, or always
    with ``own_sample`` (a command with a sample of its own, as the demo's)."""
    from .shear.gradation import DEFAULT_CU, DEFAULT_D50_MM
    from .shear.protocols import PROTOCOLS
    from .shear.settings import SETTINGS, default_of

    parser.add_argument("--protocol", choices=sorted(PROTOCOLS), default="default",
                        help="named set of settings the options below start from: 'default' (Hertz, E = 1e8 Pa, "
                             "grain friction 0.25 calibrated on rounded particles, 1600 grains in 5.04 x 5.04 mm, "
                             "1664 discs in 24 mm) or "
                             "'dissertation' (Das chapter 7: linear contacts, 800 grains in 4 x 4 mm, 416 discs in "
                             "12 mm, its shear distances and stresses; docs/protocols.md)")
    parser.add_argument("--sigma-kpa", type=float, nargs="+",
                        help="normal stresses (kPa); default the protocol's (150 200 250 in 3D)")
    parser.add_argument("--assemblies", type=int, default=None,
                        help="assemblies (seeds seed, seed+1, ...), each with its own envelope, and the mean "
                             "angle with its 95 %% interval; default the protocol's, 3")
    parser.add_argument("--d50-mm", type=float, help=f"median grain size (mm), default {DEFAULT_D50_MM}"
                                                    + ("" if own_sample else " (with --sample: the sample's own)"))
    parser.add_argument("--cu", type=float, help=f"uniformity coefficient D60/D10, default {DEFAULT_CU}"
                                               + ("" if own_sample else " (with --sample: the sample's own)"))
    parser.add_argument("--sizes-mm", type=float, nargs="+", help="explicit size classes (mm), with --fractions")
    parser.add_argument("--fractions", type=float, nargs="+", help="mass fractions of --sizes-mm")
    parser.add_argument("--box-mm", type=float, nargs=2, metavar=("L", "W"),
                        help="box plan length and width (mm), default "
                             + (f"{box_mm:g} {box_mm:g}" if own_sample else "the protocol's (" + "; ".join(
                                 f"{name}: {p.settings_for(3)['box_length_mm']:.3g} "
                                 f"{p.settings_for(3)['box_width_mm']:.3g}" for name, p in sorted(PROTOCOLS.items()))
                                 + "; scaled with D50 where the protocol says so)"))
    parser.add_argument("--shear-mm", type=float, default=shear_mm,
                        help="shear displacement (mm); default " + ("0.4 x box length, or the protocol's"
                                                                     if shear_mm is None else f"{shear_mm}"))
    # every other option sets one ShearSettings field and is made from its schema (odec.shear.settings); left
    # out, it takes the protocol's value, then the field's default
    for setting in SETTINGS.values():
        if setting.option is None:
            continue
        if setting.name == "seed":  # no protocol sets the seed
            parser.add_argument(setting.option, type=int, default=default_of("seed"), dest=setting.name,
                                help=_setting_help(setting, default_of("seed")))
            continue
        default = grains if setting.name == "grains" else default_of(setting.name)
        default = setting.derived if default is None else f"{default:g}" if isinstance(default, float) else default
        if setting.name == "generation_void_ratio":
            grows = "; ".join(f"{name}: " + ", ".join(f"{fields['generation_void_ratio']:g} in {d}D"
                                                      for d, fields in sorted(p.rounded_settings.items(), reverse=True))
                              for name, p in sorted(PROTOCOLS.items()) if p.rounded_settings)
            default = f"{default}; 'settle' lets spheres and discs settle where the protocol grows them ({grows})"
        said = (f"the protocol's, else {default}" if setting.name != "grains" else default if own_sample
                else "the protocol's (" + "; ".join(f"{name}: {p.settings_for(3)['grains']}, "
                                                    f"2D {p.settings_for(2)['grains']}"
                                                    for name, p in sorted(PROTOCOLS.items())) + ")")
        kwargs = {"dest": setting.name, "help": _setting_help(setting, said),
                  "metavar": setting.option.lstrip("-").replace("-", "_").upper()}
        if setting.kind is bool:
            kwargs["action"] = argparse.BooleanOptionalAction
            del kwargs["metavar"]
        else:
            kwargs["type"] = _void_ratio_or_settle if setting.name == "generation_void_ratio" else setting.kind
            if setting.choices:
                kwargs["choices"] = list(setting.choices)
        parser.add_argument(setting.option, **kwargs)
    parser.add_argument("--workers", type=int, help="tests at once (default: one per core, or per RANKS cores)")
    parser.add_argument("--ranks", type=int, default=1,
                        help="MPI processes per test (mpirun -np RANKS; default 1). A parallel test is another "
                             "realisation of the same test: results.csv and run.json record its ranks")
    parser.add_argument("--timeout", type=float, help="seconds allowed per LIGGGHTS run")
    parser.set_defaults(default_grains=grains, default_box_mm=box_mm, own_sample=own_sample)


def _settings(args, *, rounded=False):
    """ShearSettings from the options: the protocol's values (for spheres or discs with ``rounded``, its settings for
    rounded grains, as campaigns take them), overridden by every option given (`odec.shear.protocols.with_given`)."""
    from .shear.gradation import Gradation
    from .shear.protocols import get_protocol, with_given
    from .shear.settings import SETTINGS, ShearSettings

    if args.sizes_mm or args.fractions:
        if not (args.sizes_mm and args.fractions) or len(args.sizes_mm) != len(args.fractions):
            raise OdecError("--sizes-mm and --fractions go together, one fraction per size")
        gradation = Gradation.from_sizes(args.sizes_mm, args.fractions)
    else:
        gradation = Gradation.from_d50_cu(*_d50_cu(args))
    dimension = getattr(args, "dimension", 3)
    protocol = get_protocol(args.protocol)
    fields = protocol.settings_for(dimension, gradation.d50_mm, rounded=rounded)
    if args.own_sample:  # the command's own sample replaces the protocol's
        fields.update(grains=args.default_grains, box_length_mm=args.default_box_mm, box_width_mm=args.default_box_mm)
    fields.setdefault("grains", args.default_grains)
    box = [fields.pop("box_length_mm", args.default_box_mm), fields.pop("box_width_mm", args.default_box_mm)]
    box = args.box_mm or box
    fields = with_given(fields, {setting.name: getattr(args, setting.name) for setting in SETTINGS.values()
                                 if setting.option is not None and setting.name != "seed"
                                 and getattr(args, setting.name, None) is not None})
    if args.sigma_kpa is None:
        args.sigma_kpa = list(protocol.normal_stress_kpa[dimension])
    return ShearSettings(seed=args.seed, gradation=gradation, box_length_mm=box[0], box_width_mm=box[1],
                         shear_displacement_mm=args.shear_mm, sigma_kpa=args.sigma_kpa[0], dimension=dimension,
                         protocol=protocol.name, **fields)


def _d50_cu(args):
    """(D50 mm, Cu) of the test: the options', each defaulting to odec's (0.375 mm and 1.5)."""
    from .shear.gradation import DEFAULT_CU, DEFAULT_D50_MM

    return (DEFAULT_D50_MM if args.d50_mm is None else args.d50_mm, DEFAULT_CU if args.cu is None else args.cu)


def _sample_gradation(args):
    """``--sample`` without --d50-mm, --cu or --sizes-mm: the sample's own recorded D50 and Cu go into ``args``
    (the protocol then sizes the box for them). A sample without a recorded gradation keeps odec's defaults, and
    the command says so. Returns whether the sample's gradation was taken."""
    from .library.store import open_library

    if args.d50_mm is not None or args.cu is not None or args.sizes_mm:
        if args.sample_gradation:
            raise OdecError("--sample-gradation takes the sample's own D50 and Cu; do not give --d50-mm, --cu or "
                            "--sizes-mm with it")
        return False
    with open_library(args.db, write=False) as library:
        row = library.sample(args.sample)
    if row["d50_mm"] is None or row["cu"] is None:
        if args.sample_gradation:
            raise OdecError(f"sample {row['name']!r} has no recorded D50 and Cu; give --d50-mm and --cu")
        return False
    args.d50_mm, args.cu = row["d50_mm"], row["cu"]
    return True


def _sample_settings(args, *, gradation_from_sample):
    """The settings of a ``--sample`` test; when the sample's own gradation (``gradation_from_sample``) makes them
    impossible (a protocol whose box does not scale with D50, such as the dissertation's 4 x 4 mm for D50 0.375
    mm), the error says which gradation it was and how to give another."""
    try:
        return _settings(args)
    except InputError as error:
        if not gradation_from_sample:
            raise
        raise InputError(f"{error} (with the sample's own gradation, D50 {args.d50_mm:g} mm and Cu {args.cu:g}, "
                         f"from the library; give --d50-mm and --cu for another, e.g. the dissertation's chapter 7 "
                         f"set-up: --d50-mm 0.375 --cu 1.5)") from None


def _protocol_shear(args, settings, shape):
    """The protocol's shear distance for this shape when --shear-mm was not given: its own box's distance, scaled
    to this box's length as campaigns do (the same fraction of the length)."""
    from dataclasses import replace

    from .shear.protocols import get_protocol

    if args.shear_mm is not None:
        return settings
    shear = get_protocol(args.protocol).shear_for_box(settings.dimension, shape.is_sphere, settings.box_length_mm)
    return settings if shear is None else replace(settings, shear_displacement_mm=shear)


def _progress(runs):
    from .liggghts.profile import ProgressBoard

    return ProgressBoard(runs)


def _library_shape(args, settings):
    """``--sample``: an assembly of the sample's clumps from the shape library -> (settings, shape)."""
    from .library.assembly import draw_assembly
    from .library.store import open_library
    from .shear.gradation import gradation_statement

    with open_library(args.db, write=False) as library:
        row = library.sample(args.sample)
        nominal = (settings.gradation.d50_mm, settings.gradation.cu) if args.sizes_mm else _d50_cu(args)
        if settings.seed == args.seed:  # said once, for the first assembly
            print(f"odec shear: {gradation_statement(row, *nominal)}")
        assembly = draw_assembly(library, args.sample, len(settings.gradation.sizes_mm), dimension=args.dimension,
                                 shapes=args.shapes, seed=settings.seed, coverage=args.coverage)
    print(f"odec shear: {args.sample}: {assembly.note}")
    return settings, assembly.shape


def _profile(args):
    """The LIGGGHTS profile the options ask for (``--ranks``)."""
    from .liggghts.profile import LiggghtsProfile

    return LiggghtsProfile(ranks=args.ranks)


def cmd_shear(args):
    from dataclasses import replace

    from .shear.protocols import get_protocol
    from .shear.run import load_shape
    from .shear.series import finish_series, run_groups, series_specs
    from .shear.setup import sample_size
    from .stats import mean_spread

    profile = _profile(args)  # the binary and the ranks checked before anything is written
    if args.sample:  # a library sample's clumps, drawn for the settings (its gradation)
        own = _sample_gradation(args)
        settings, shape = _library_shape(args, _sample_settings(args, gradation_from_sample=own))
        source = None
    else:
        shape, source = load_shape(args.particles, dimension=args.dimension)
        settings = _settings(args, rounded=shape.is_sphere)
    settings = _protocol_shear(args, settings, shape)
    assemblies = args.assemblies or get_protocol(args.protocol).assemblies
    if assemblies < 1:
        raise OdecError(f"--assemblies must be at least 1, got {assemblies}")
    layer = (" in a quasi-2D layer (the layer's width is set by the largest sphere; --box-mm's W is not used)"
             if args.dimension == 2 else "")
    print(f"odec shear: {shape.name}, {settings.grains} grains{layer}, protocol {settings.protocol}, sigma "
          f"{args.sigma_kpa} kPa, sheared {settings.shear_mm:g} mm, {assemblies} assembl"
          f"{'y' if assemblies == 1 else 'ies'} -> {args.output}")
    print(f"odec shear: {sample_size(settings, shape).describe()}")
    if settings.generation_void_ratio is not None:
        how = ("as spheres grown in place, each then replaced by its clump (shape conversion; the clumps stay "
               "tangled, docs/validation/conversion/)" if not shape.is_sphere else "by growth in place")
        print(f"odec shear: generated {how} at void ratio {settings.generation_void_ratio:g}"
              + (" (the protocol's; --generation-void-ratio settle lets the grains settle instead)"
                 if args.generation_void_ratio is None else ""))
    # every assembly's tests in one pool, through the executor campaigns use: folders OUTPUT/runs/<key>, locks, and
    # a run that was interrupted resumes where it stopped when the same command is given again
    specs = []
    for k in range(assemblies):
        each = replace(settings, seed=settings.seed + k)
        if args.sample and k:
            each, shape = _library_shape(args, each)
        specs.append((k, shape, series_specs(each, args.sigma_kpa, shape, source_clump_text=source)))
    results = run_groups([group for _, _, group in specs], args.output, workers=args.workers,
                         profile=profile, timeout=args.timeout, progress=_progress(sum(len(g) for _, _, g in specs)),
                         stream=sys.stderr)
    angles = []
    for (k, shape, _), tests in zip(specs, results):
        out = Path(args.output) if assemblies == 1 else Path(args.output) / f"a{k + 1}"
        series = finish_series(tests, out)
        _print_series(shape.name if assemblies == 1 else f"{shape.name} assembly {k + 1} (seed {settings.seed + k})",
                      series)
        angles.append(series.envelope.phi_peak_deg)
    if assemblies > 1:
        mean, _, half = mean_spread(angles)
        print(f"{shape.name}: phi_peak over {assemblies} assemblies = {mean:.1f} +- {half:.1f} deg (95 % interval), "
              f"per assembly " + " ".join(f"{a:.1f}" for a in angles))
    return 0


def _print_series(name, series):
    from .shear.analysis import peak_not_reached_reason

    env = series.envelope
    for test in series.tests:
        where = f"{test.sigma_kpa:g} kPa ({test.run_dir})"
        if not test.accepted:
            print(f"warning: {where} is left out of the envelope: {test.rejection}", file=sys.stderr)
        elif not test.summary.peak_reached:
            reason = peak_not_reached_reason(test.summary.displacement_at_peak_mm, test.sheared_mm)
            print(f"warning: {where}: {reason}; the maximum is a lower bound of the peak (shear further: "
                  f"--shear-mm)", file=sys.stderr)
    table = series.table.drop(columns=["run_dir", "rejected_because"])
    if table["void_ratio_target"].isna().all():  # no target void ratio: nothing to show in its columns
        table = table.drop(columns=["void_ratio_target", "void_ratio_reached"])
    if "void_ratio_generated" in table and table["void_ratio_generated"].isna().all():  # likewise, no growth
        table = table.drop(columns=["void_ratio_generated"])
    print(table.round(3).to_string(index=False))
    good = [t for t in series.tests if t.accepted]
    bound = not all(t.summary.peak_reached for t in good)
    peak = (f"phi at the maximum >= {env.phi_peak_deg:.1f} deg (peak not reached in "
            f"{sum(not t.summary.peak_reached for t in good)} of {len(good)} tests)" if bound
            else f"phi_peak = {env.phi_peak_deg:.1f} deg")
    print(f"{name}: {peak} (R2 {env.r2_peak:.3f}, {len(good)} of {len(series.tests)} tests), "
          f"phi_residual = {env.phi_residual_deg:.1f} deg, c_peak = {env.c_peak_kpa:.1f} kPa, "
          f"dilation angle = {env.dilation_angle_deg:.1f} deg")


def cmd_demo(args):
    """The README's main job: spheres against the Daytona Beach clump of table 7.8, beside table 7.3."""
    from .atomic import write_json_atomic
    from .shear.run import load_shape
    from .shear.executor import default_workers
    from .shear.series import finish_series, run_groups, series_specs

    settings = _settings(args)
    profile = _profile(args)
    out = Path(args.output)
    materials = (("daytona-beach-3d-1", "Daytona Beach sand"), ("spheres", "Rounded particles"))
    groups = {}
    for particles, label in materials:
        shape, _ = load_shape(particles)
        groups[label] = (shape, series_specs(settings, args.sigma_kpa, shape))
        print(f"odec demo: {label}: {shape.name}, {len(shape.radii)} sphere(s) per grain", flush=True)
    count = sum(len(group) for _, group in groups.values())
    print(f"odec demo: {settings.grains} grains per test in a {settings.box_length_mm} x {settings.box_width_mm} mm "
          f"box, sigma {args.sigma_kpa} kPa, {count} LIGGGHTS runs "
          f"(clumps first, {args.workers or default_workers(profile)} at once)", flush=True)
    results = run_groups([group for _, group in groups.values()], out, workers=args.workers, profile=profile,
                         timeout=args.timeout,
                         progress=_progress(count), stream=sys.stderr)
    envelopes = {}
    for (label, (shape, _)), tests in zip(groups.items(), results):
        series = finish_series(tests, out / shape.name)
        _print_series(label, series)
        envelopes[label] = series.envelope
    if settings.grains < 800:
        print(f"note: {settings.grains} grains per test (the dissertation used 800) sheared {settings.shear_mm:g} mm, "
              f"so that the job finishes in minutes on 2 cores; 'odec demo --grains 800 --box-mm 4 4' runs the full "
              f"size, and 'odec campaign run workflows/table7_2.toml' the dissertation's own set-up.")
    print()
    print(f"{'material':<20} {'odec 3D peak':>13} {'odec 3D resid.':>15} {'Das 2D':>7} {'Das 3D':>12} "
          f"{'experiment':>11}")
    for material, das2d, das3d, experiment in REFERENCE_TABLE_7_3:
        env = envelopes[material]
        print(f"{material:<20} {env.phi_peak_deg:>12.1f}° {env.phi_residual_deg:>14.1f}° {das2d:>6}° "
              f"{das3d:>11}° {experiment:>10}°")
    write_json_atomic(out / "comparison.json", {k: v.as_dict() for k, v in envelopes.items()})
    print(f"\nresults, envelopes and plots under {out}/")
    return 0


def cmd_clumps(args):
    from .clumps.builtin import BUILTIN_CLUMPS, builtin_clump
    from .clumps.io import write_multisphere

    if args.export:
        from .clumps.report import plot_spheres

        clump = builtin_clump(args.export)
        target = args.output or f"{clump.key}.multisphere"
        write_multisphere(target, clump.centres, clump.radii, comment=f"{clump.material}, {clump.source}")
        picture = plot_spheres(clump.centres - clump.centres.mean(axis=0), clump.radii,
                               Path(target).with_suffix(".png"),
                               views=((0, 1),) if clump.dimension == 2 else ((1, 2), (0, 2), (0, 1)),
                               title=f"{clump.key}: {len(clump.radii)} {'discs' if clump.dimension == 2 else 'spheres'}")
        print(f"wrote {target} and {picture}")
        return 0
    for key, clump in BUILTIN_CLUMPS.items():
        word = "discs" if clump.dimension == 2 else "spheres"
        print(f"{key:<22} {clump.dimension}D {len(clump.spheres):>3} {word + ',':<8} {clump.coverage:.0%} coverage, "
              f"{clump.source}")
    return 0


def load_grain_mask(path, *, voxel_size_mm=None, voxels_across=100, size_mm=None):
    """A grain file -> (bool mask, voxel size in mm), through the 2D and 3D grain loaders: images and 2D ``.npy``
    masks (need ``voxel_size_mm``, the pixel size), CT stacks and 3D ``.npy`` masks (need ``voxel_size_mm``),
    meshes and VCCTL ``.dat`` spherical-harmonic grains (voxelised ``voxels_across`` voxels across the equivalent
    diameter). A file holding several grains is refused: give one grain, or cut it out first. A ``.npy`` mask is
    used as it is (the clump's coordinates are then the array's); other inputs give the grain's cropped mask."""
    from .descriptors.files import (check_slice_folder, check_voxel_size, input_dimension, load_2d_grains,
                                    load_3d_grains)
    from .errors import InputError

    import numpy as np

    path = Path(path)
    check_slice_folder(path)
    voxel_size_mm = check_voxel_size(path, voxel_size_mm,
                                     kind="pixel size" if input_dimension(path) == 2 else "voxel size")
    if path.suffix.lower() == ".npy":  # kept as given, so the clump's coordinates are the array's
        if voxel_size_mm is None:
            raise InputError(f"{str(path)!r}: a .npy mask needs --voxel-size MM")
        h = voxel_size_mm
        try:
            mask = np.load(path, allow_pickle=False)
        except (OSError, ValueError) as exc:
            raise InputError(f"cannot read mask {str(path)!r}: {exc}") from None
        return mask, h
    if input_dimension(path) == 2:
        if voxel_size_mm is None:
            raise InputError(f"{str(path)!r}: a 2D grain needs --voxel-size MM (the pixel size)")
        segmented, _ = load_2d_grains(path, voxel_size_mm)
        grains = segmented.grains
    else:
        grains, _ = load_3d_grains(path, voxel_size_mm, voxels_across=voxels_across, size_mm=size_mm)
    if len(grains) != 1:
        raise InputError(f"{str(path)!r} holds {len(grains)} grains; odec clump takes one grain per file")
    grain = grains[0]
    return grain.mask, getattr(grain, "pixel_size_mm", None) or grain.voxel_size_mm


def cmd_clump(args):
    from .clumps.coverage import odec_clump
    from .clumps.report import clump_report, write_clump_files

    mask, h = load_grain_mask(args.grain, voxel_size_mm=args.voxel_size, voxels_across=args.voxels_across,
                              size_mm=args.size_mm)
    if args.for_dem:
        from .clumps.dem import clump_for_dem

        if args.min_radius_ratio:
            raise OdecError("--for-dem chooses the smallest sphere itself; leave out --min-radius-ratio")
        choice = clump_for_dem(mask, coverage=args.coverage, max_spheres=args.max_spheres,
                               candidates=args.candidates, protrusion=args.protrusion)
        word = "discs" if mask.ndim == 2 else "spheres"
        print(f"{'smallest r / r_eq':>17} {word:>8} {'smallest r (mm)':>16} {'coverage':>9} {'DEM cost':>9}")
        for k, row in enumerate(choice.options):
            cost = "-" if not row["reached_target"] else f"{row['relative_cost']:.2f}"
            mark = "  <- chosen" if k == choice.chosen else ("" if row["reached_target"] else "  (misses the target)")
            print(f"{row['min_radius_ratio']:>17.2f} {row['spheres']:>8} {row['smallest_radius'] * h:>16.4g} "
                  f"{row['coverage']:>9.4f} {cost:>9}{mark}")
        print("DEM cost: sub-spheres / smallest radius, against the plain clump (the time step goes with the "
              "smallest sub-sphere)")
        result = choice.clump
    else:
        result = odec_clump(mask, coverage=args.coverage, max_spheres=args.max_spheres,
                            min_radius_ratio=args.min_radius_ratio, candidates=args.candidates,
                            protrusion=args.protrusion)
    report = clump_report(mask, result, h, density=args.density)
    paths = write_clump_files(report, mask, args.output)
    word = "discs" if mask.ndim == 2 else "spheres"
    print(f"{args.grain}: {result.n_spheres} {word}, coverage {result.coverage:.4f} "
          f"(target {result.target:g}), excess {report['excess']:.4f}, {result.seconds:.2f} s")
    if not result.reached_target:
        print(f"warning: target not reached ({result.stop_reason}); the best clump found is written",
              file=sys.stderr)
    for kind, path in paths.items():
        print(f"  {kind:<12} {path}")
    return 0


def _describe_progress(done, total):
    if done == total or done % 50 == 0:
        print(f"  described {done}/{total} grains", file=sys.stderr, flush=True)


def cmd_describe(args):
    from .descriptors.files import describe_files, describe_files_3d, input_dimension
    from .errors import InputError

    dimensions = {path: input_dimension(path) for path in args.inputs}
    if len(set(dimensions.values())) > 1:
        flat = [p for p, d in dimensions.items() if d == 2]
        raise InputError(f"mixed 2D and 3D inputs ({', '.join(flat)} are 2D); describe them in separate runs")
    three_d = set(dimensions.values()) == {3}
    options = {"min_pixels": args.min_pixels, "keep_border": args.keep_border, "polarity": args.polarity,
               "clean_radius": args.clean_radius}
    if args.threshold is not None:
        options["threshold"] = args.threshold
    if three_d:
        load = {"voxels_across": args.voxels_across, "size_mm": args.size_mm, "repair": args.repair,
                "keep_border": args.keep_border, "polarity": args.polarity, "clean_radius": args.clean_radius}
        if args.threshold is not None:
            load["threshold"] = args.threshold
        sample = describe_files_3d(args.inputs, args.pixel_size, args.output, sh_degree=args.sh_degree,
                                   progress=_describe_progress, load_options=load)
        columns = ["equivalent_diameter_mm", "flatness", "elongation", "wadell_sphericity", "krumbein_sphericity",
                   "intercept_sphericity", "convexity", "angularity_index_deg", "sh_rms_error_rel"]
    else:
        if args.pixel_size is None:
            raise InputError("2D images and masks need --pixel-size MM")
        sample = describe_files(args.inputs, args.pixel_size, args.output, spectrum=args.spectrum,
                                progress=_describe_progress, **options)
        columns = ["equivalent_diameter_mm", "aspect_ratio", "circularity", "roundness", "elongation_h2",
                   "triangularity_h3", "squareness_h4"]
    table = sample.table
    print(f"odec describe: {len(table)} {'3D' if three_d else '2D'} grains from {len(args.inputs)} file(s), "
          f"{len(sample.skipped)} region(s) skipped")
    reasons = {}
    for skipped in sample.skipped:
        reasons[skipped.reason] = reasons.get(skipped.reason, 0) + 1
    for reason, count in sorted(reasons.items()):
        print(f"  skipped {count}: {reason}")
    print(table[columns].describe().loc[["mean", "std", "min", "max"]].round(4).to_string())
    if three_d:
        _note_coefficient_files(args.inputs, table, args.size_mm)
    if three_d and not table["star_shaped"].all():
        print(f"  {int((~table['star_shaped']).sum())} grain(s) not star-shaped about their centroid: no "
              f"spherical-harmonic expansion for them (sh_* columns empty)")
    for kind, path in sample.paths.items():
        print(f"  {kind:<24} {path}")
    return 0


def _note_coefficient_files(inputs, table, size_mm):
    """State the unit assumed for spherical-harmonic files, the degree they were refit at, and flag spheres."""
    from .descriptors.files import HARMONIC_SUFFIXES

    if not any(Path(p).suffix.lower() in HARMONIC_SUFFIXES for p in inputs):
        return
    print("  note: spherical-harmonic (.dat) coefficients state no unit; "
          + (f"each grain was rescaled to an equivalent diameter of {size_mm:g} mm (--size-mm)" if size_mm else
             "they were read as millimetres (give --size-mm to set the grains' size)"))
    rows = table[table["sh_source_degree"].notna()]
    if len(rows):
        refit = sorted({int(d) for d in rows["sh_degree"].dropna()})
        print(f"  note: .dat grains refit at degree {', '.join(map(str, refit))} (their files' own degree unless "
              f"--sh-degree is given)")
    for _, row in rows[rows["sh_source_degree"] == 0].iterrows():
        print(f"  note: {row['source']} holds only degree 0: it describes a sphere")


def cmd_render(args):
    from .descriptors.describe3d import describe_grain3d
    from .descriptors.files import load_3d_grains
    from .descriptors.plots import render_grain
    from .errors import InputError

    grains, _ = load_3d_grains(args.grain, args.voxel_size, voxels_across=args.voxels_across,
                               size_mm=args.size_mm, repair=args.repair)
    if not grains:
        raise InputError(f"no grain found in {args.grain!r}")
    if len(grains) > 1:
        print(f"odec render: {len(grains)} grains in {args.grain}; rendering the first", file=sys.stderr)
    description = describe_grain3d(grains[0], sh_degree=args.sh_degree)
    path = render_grain(description, grains[0], args.output, reconstruction=not args.no_reconstruction)
    print(f"wrote {path}")
    return 0


def cmd_virtual_sand(args):
    from .geometry.harmonics import read_anm
    from .grains.virtual import ShapeModel, virtual_grains, write_virtual_grains

    sets = [read_anm(path) for path in args.sources]
    print(f"odec virtual-sand: shape model of {len(sets)} real grains to degree {args.degree}", flush=True)
    model = ShapeModel.from_coefficients(sets, degree=args.degree)
    grains = virtual_grains(model, args.count, seed=args.seed)
    written = write_virtual_grains(grains, args.output, voxels_across=args.voxels_across, size_mm=args.size_mm)
    print(f"wrote {len(written)} grains (.dat, .stl, .npy) to {args.output}/")
    return 0


def cmd_stats(args):
    import pandas as pd

    from .atomic import write_text_atomic
    from .errors import InputError

    path = Path(args.table)
    try:
        table = pd.read_csv(path)
    except (OSError, ValueError) as exc:
        raise InputError(f"cannot read descriptor table {str(path)!r}: {exc}") from None
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    if args.analysis == "sample-size":
        from .descriptors.plots import plot_sample_size
        from .stats import sample_size_study

        if args.column not in table:
            raise InputError(f"{str(path)!r} has no column {args.column!r}")
        study = sample_size_study(table[args.column], descriptor=args.column, confidence=args.confidence,
                                  error=args.error, change=args.change, percent=args.percent)
        print(study.summary())
        stem = out / f"sample-size-{args.column}"
        write_text_atomic(stem.with_suffix(".csv"), study.curve.to_csv(index=False))
        print(f"  curve {stem.with_suffix('.csv')}\n  plot  {plot_sample_size(study, stem.with_suffix('.png'))}")
        return 0 if study.required is not None else 3
    from .stats import size_shape_verdict

    result = size_shape_verdict(table, size_column=args.size_column, descriptors=args.columns,
                                r2_threshold=args.r2_threshold)
    print(result.drop(columns=["coefficients", "note"]).round(5).to_string(index=False))
    target = write_text_atomic(out / "size-shape.csv", result.to_csv(index=False))
    print(f"  table {target}")
    return 0


def _material_of(shape_name):
    name = shape_name.lower()
    if name in ("sphere", "disc"):
        return "Rounded particles"
    if name.startswith("daytona"):
        return "Daytona Beach sand"
    if name.startswith("michigan"):
        return "Michigan Dune sand"
    return shape_name


def series_summary(folder):
    """(material, dimension, shape, envelope dict) of an ``odec shear`` output folder."""
    import json

    import pandas as pd

    from .errors import InputError
    from .shear.folder import RunFolder

    folder = Path(folder)
    envelope_path, results_path = folder / "envelope.json", folder / "results.csv"
    if not envelope_path.exists() or not results_path.exists():
        raise InputError(f"{str(folder)!r} is not a finished 'odec shear' folder (no envelope.json/results.csv)")
    envelope = json.loads(envelope_path.read_text())
    run_dir = Path(pd.read_csv(results_path)["run_dir"].iloc[0])
    if not run_dir.is_absolute():
        run_dir = folder / run_dir
    params = RunFolder(run_dir).parameters
    shape = params["shape"]["name"]
    return _material_of(shape), int(params["settings"].get("dimension", 3)), shape, envelope


def cmd_compare(args):
    """2D against 3D friction angles per material, beside the dissertation's table 7.3."""
    rows = {}
    for folder in args.folders:
        material, dimension, shape, envelope = series_summary(folder)
        rows.setdefault(material, {})[dimension] = (shape, envelope)
    reference = {m: (d2, d3, e) for m, d2, d3, e in REFERENCE_TABLE_7_3}
    print(f"{'material':<20} {'odec 2D peak':>13} {'odec 3D peak':>13} {'2D < 3D':>8} {'Das 2D':>7} "
          f"{'Das 3D':>12} {'experiment':>11}")
    for material, by_dimension in rows.items():
        def angle(dim):
            return f"{by_dimension[dim][1]['phi_peak_deg']:.1f}°" if dim in by_dimension else "-"

        verdict = "-"
        if 2 in by_dimension and 3 in by_dimension:
            verdict = "yes" if by_dimension[2][1]["phi_peak_deg"] < by_dimension[3][1]["phi_peak_deg"] else "NO"
        das2, das3, experiment = reference.get(material, ("-", "-", "-"))
        print(f"{material:<20} {angle(2):>13} {angle(3):>13} {verdict:>8} {das2:>6}° {das3:>11}° {experiment:>10}°")
    for material, by_dimension in rows.items():
        for dimension, (shape, envelope) in sorted(by_dimension.items()):
            print(f"  {material}, {dimension}D: {shape}, phi_residual {envelope['phi_residual_deg']:.1f}°, "
                  f"R2 {envelope['r2_peak']:.3f}")
    return 0


def cmd_liggghts(args):
    from .liggghts.profile import LiggghtsProfile

    profile = LiggghtsProfile()
    print(profile.binary)
    print(profile.version())
    return 0


def build_parser():
    parser = argparse.ArgumentParser(prog="odec", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"odec {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    p = sub.add_parser("shear", help="direct shear tests in LIGGGHTS (3D, or a quasi-2D monolayer) and the "
                                     "friction envelope")
    grains = p.add_mutually_exclusive_group(required=True)
    grains.add_argument("--particles",
                        help="'spheres' (3D) / 'discs' (2D), a built-in clump (see 'odec clumps') or a multisphere "
                             "file 'x y z r' (2D: 'x y 0 r')")
    grains.add_argument("--sample", help="a shape-library sample (see 'odec library list'): its clumps, drawn at "
                                         "random (per size class when its grains show a size-shape relationship)")
    p.add_argument("--shapes", type=int, default=8, help="with --sample: clump shapes per assembly, default 8")
    p.add_argument("--coverage", type=float, help="with --sample: only clumps made for this coverage target")
    p.add_argument("--sample-gradation", action="store_true",
                   help="with --sample: insist on the sample's own D50 and Cu (the default when --d50-mm, --cu and "
                        "--sizes-mm are not given; an error when the sample has none recorded)")
    p.add_argument("--db", help="with --sample: library file (default $ODEC_LIBRARY or ~/.local/share/odec/...)")
    p.add_argument("--dimension", type=int, choices=[2, 3], default=3,
                   help="3: the 3D box; 2: a monolayer of discs or 2D clumps between frictionless planes, the "
                        "stress being force per unit length over the layer's width (default 3)")
    p.add_argument("-o", "--output", required=True, help="output folder")
    _shear_arguments(p, grains=800, box_mm=4.0)
    p.set_defaults(func=cmd_shear)

    p = sub.add_parser("demo", help="the main job: spheres vs the Daytona Beach clump (table 7.8) beside table 7.3")
    p.add_argument("-o", "--output", default="odec-main-job", help="output folder (default odec-main-job)")
    _shear_arguments(p, grains=DEMO_GRAINS, box_mm=DEMO_BOX_MM, shear_mm=DEMO_SHEAR_MM, own_sample=True)
    p.set_defaults(func=cmd_demo)

    p = sub.add_parser("clumps", help="list the built-in clumps of the dissertation, or export one")
    p.add_argument("--export", metavar="KEY", help="write this clump as a multisphere file")
    p.add_argument("-o", "--output", help="file to write with --export")
    p.set_defaults(func=cmd_clumps)

    p = sub.add_parser("clump", help="ODEC: cover a grain with overlapping spheres (discs in 2D)")
    p.add_argument("grain", help="one grain: an image, a .npy mask (2D or 3D), a CT stack, a mesh (STL, OBJ, PLY) "
                                 "or a VCCTL spherical-harmonic .dat file")
    p.add_argument("-o", "--output", required=True, help="output prefix: OUT.multisphere, OUT.json, ...")
    p.add_argument("--coverage", type=float, default=0.95, help="coverage target in (0, 1], default 0.95")
    p.add_argument("--max-spheres", type=int, help="sphere budget")
    p.add_argument("--min-radius-ratio", type=float, default=0.0,
                   help="smallest sphere radius / equivalent radius of the grain, default 0")
    p.add_argument("--voxel-size", type=float, help="voxel (pixel) size in mm, for .npy masks")
    p.add_argument("--voxels-across", type=int, default=100,
                   help="voxels across the equivalent diameter when voxelising a .dat grain, default 100")
    p.add_argument("--size-mm", type=float, help="rescale a .dat grain to this equivalent diameter (mm); without "
                                                 "it its coefficients (which state no unit) are read as mm")
    p.add_argument("--density", type=float, default=2500.0, help="grain density for mass properties (kg/m3)")
    p.add_argument("--for-dem", action="store_true",
                   help="choose the smallest sphere allowed so that the clump meets --coverage at the lowest DEM "
                        "cost (sub-spheres / smallest radius); prints every option tried")
    p.add_argument("--protrusion", type=float, default=0.0,
                   help="voxels added to each inscribed radius: fewer spheres, more excess (default 0)")
    p.add_argument("--candidates", choices=["maximal-balls", "skeleton", "all"], default="maximal-balls",
                   help="candidate centres, default maximal-balls")
    p.set_defaults(func=cmd_clump)

    p = sub.add_parser("describe", help="shape descriptors of every grain in images, CT stacks, meshes or SH "
                                        "files, one row per grain")
    p.add_argument("inputs", nargs="+", metavar="FILE",
                   help="2D: images (PNG, TIFF, JPEG, ...) of one or many grains, 2D .npy masks; 3D: CT stacks "
                        "(multi-page TIFF or a folder of slices), 3D .npy masks, meshes (STL, OBJ, PLY), "
                        "spherical-harmonic .dat files")
    p.add_argument("--pixel-size", "--voxel-size", dest="pixel_size", type=float, metavar="MM",
                   help="pixel/voxel side in mm (images, masks and CT stacks)")
    p.add_argument("-o", "--output", default="odec-describe", help="output folder (default odec-describe)")
    p.add_argument("--threshold", type=float, help="grey level between grains and background (default: Otsu)")
    p.add_argument("--polarity", choices=["auto", "light", "dark"], default="auto",
                   help="grains lighter or darker than the background (default: auto, from the image border)")
    p.add_argument("--clean-radius", type=int, default=1,
                   help="radius (pixels) of the erosion/dilation that cleans edges, 0 for none (default 1)")
    p.add_argument("--min-pixels", type=int, default=30, help="skip 2D grains with fewer pixels (default 30)")
    p.add_argument("--keep-border", action="store_true", help="keep grains that touch the image border")
    p.add_argument("--spectrum", action="store_true", help="2D: also plot the mean amplitude spectrum")
    p.add_argument("--voxels-across", type=int, default=100,
                   help="3D meshes and SH files: voxels across the equivalent diameter (default 100)")
    p.add_argument("--size-mm", type=float,
                   help="SH files: rescale to this equivalent diameter (mm); without it their coefficients (which "
                        "state no unit) are read as mm")
    p.add_argument("--repair", action="store_true", help="meshes: try to fill holes of a mesh that is not watertight")
    p.add_argument("--sh-degree", type=int,
                   help="3D: spherical-harmonic degree (default: a .dat file's own degree, else 20)")
    p.set_defaults(func=cmd_describe)

    p = sub.add_parser("render", help="PNG of a 3D grain and of its spherical-harmonic reconstruction")
    p.add_argument("grain", help="3D .npy mask, CT stack, mesh or SH .dat file")
    p.add_argument("-o", "--output", required=True, help="PNG file to write")
    p.add_argument("--voxel-size", type=float, metavar="MM", help="voxel side in mm (masks and CT stacks)")
    p.add_argument("--voxels-across", type=int, default=100, help="meshes and SH files (default 100)")
    p.add_argument("--size-mm", type=float,
                   help="SH files: rescale to this equivalent diameter (mm); without it their coefficients (which "
                        "state no unit) are read as mm")
    p.add_argument("--repair", action="store_true", help="meshes: try to fill holes")
    p.add_argument("--sh-degree", type=int, default=20, help="degree of the reconstruction (default 20)")
    p.add_argument("--no-reconstruction", action="store_true", help="only the grain")
    p.set_defaults(func=cmd_render)

    p = sub.add_parser("virtual-sand", help="new grains whose SH shape statistics match a set of real ones")
    p.add_argument("sources", nargs="+", help="real grains as spherical-harmonic .dat files (two or more)")
    p.add_argument("-o", "--output", required=True, help="folder for the virtual grains")
    p.add_argument("--count", type=int, default=10, help="grains to make (default 10)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--degree", type=int, default=20, help="expansion degree of the model (default 20)")
    p.add_argument("--voxels-across", type=int, default=64, help="voxels across each .npy grain (default 64)")
    p.add_argument("--size-mm", type=float, help="rescale every grain to this equivalent diameter (mm)")
    p.set_defaults(func=cmd_virtual_sand)

    p = sub.add_parser("stats", help="chapter 5 statistics of a descriptor table: sample size, size-shape")
    p.add_argument("analysis", choices=["sample-size", "size-shape"])
    p.add_argument("table", help="descriptors.csv written by 'odec describe'")
    p.add_argument("-o", "--output", default=".", help="folder for the curve/table and plot (default .)")
    p.add_argument("--column", default="aspect_ratio", help="descriptor for sample-size (default aspect_ratio)")
    p.add_argument("--confidence", type=float, default=0.95, help="confidence level (default 0.95)")
    p.add_argument("--error", type=float, default=0.04, help="margin-of-error threshold (default 0.04)")
    p.add_argument("--change", type=float, default=0.001, help="change-of-error threshold (default 0.001)")
    p.add_argument("--percent", type=float, default=5.0, help="error as percent of mean threshold (default 5)")
    p.add_argument("--size-column", default="equivalent_diameter_mm", help="grain size column for size-shape")
    p.add_argument("--columns", nargs="+", help="descriptors for size-shape (default harmonics 1-4)")
    p.add_argument("--r2-threshold", type=float, default=0.1, help="R^2 below which there is no relationship")
    p.set_defaults(func=cmd_stats)

    p = sub.add_parser("compare", help="2D against 3D friction angles of 'odec shear' folders, beside table 7.3")
    p.add_argument("folders", nargs="+", help="output folders of 'odec shear' (2D and 3D, any materials)")
    p.set_defaults(func=cmd_compare)

    from .library.commands import add_parser as add_library_parser

    add_library_parser(sub)

    from .campaigns.commands import add_parser as add_campaign_parser

    add_campaign_parser(sub)

    p = sub.add_parser("examples", help="list the real CT grains shipped with odec (use them as example:NAME)")
    p.set_defaults(func=cmd_examples)
    p = sub.add_parser("liggghts", help="show the LIGGGHTS binary odec will use and its version")
    p.set_defaults(func=cmd_liggghts)
    return parser


def _resolve_examples(args):
    """``example:NAME`` in a grain-file argument stands for a grain shipped with odec (``odec examples``)."""
    from .examples import resolve_input

    for name in ("grain", "inputs", "files"):
        value = getattr(args, name, None)
        if isinstance(value, str):
            setattr(args, name, resolve_input(value))
        elif isinstance(value, list):
            setattr(args, name, [resolve_input(v) for v in value])


def cmd_examples(args):
    from .examples import example_grain_names, example_grain_path

    print("Real CT-scanned sand grains shipped with odec (VCCTL MA106A-1-fine, MIT licence; provenance in "
          f"{example_grain_path(example_grain_names()[0]).parent}):")
    for name in example_grain_names():
        print(f"  example:{name:<14} {example_grain_path(name).name}")
    print("Use them wherever odec takes a grain file, e.g. 'odec describe example:ma106a-00002 --size-mm 0.4' or "
          "'odec clump example:ma106a-00013 --size-mm 0.4 -o grain13'.")
    return 0


def main(argv=None):
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser()
    try:
        for k, value in enumerate(argv):
            no_control_characters(f"argument {k + 1}", value)
        args = parser.parse_args(argv)
        if not getattr(args, "func", None):
            parser.print_help()
            return 2
        _resolve_examples(args)
        return args.func(args)
    except OdecError as error:
        print(f"odec: error: {error}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("odec: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # output piped into e.g. head, which stopped reading
        sys.stdout = open(os.devnull, "w")
        return 0


if __name__ == "__main__":
    sys.exit(main())
