"""Pieces the validation summaries (scripts/size_summary.py, scripts/calibration_summary.py, ...) share: the angle
cell of a report's ``angles.csv`` row, each assembly's angle from a ``results.csv``, the "peak reached" cell of a
``results.csv`` row, a grid's cells, the complete clump runs of a campaign folder, the rewriting of a Markdown table
between ``<!-- NAME -->`` markers and the command line that rewrites a page."""

import json
import math
import re

import pandas as pd

from odec.shear.analysis import friction_envelope, maximum_at_the_end


def phi_cell(angles):
    """phi peak as the tables print it: mean and 95 % interval, "≥" when some test was still rising at its end.

    ``angles`` is one row of a report's ``angles.csv`` (a mapping or a namedtuple)."""
    get = angles.get if hasattr(angles, "get") else lambda name: getattr(angles, name)
    bound = "" if get("peaks_not_reached") == 0 else "≥ "
    ci = get("phi_peak_ci95_deg")
    return f"{bound}{get('phi_peak_mean_deg'):.1f}" + (f" ± {ci:.1f}" if math.isfinite(ci) else "")


def assembly_angles(results, stresses=None):
    """Each assembly's φ peak (degrees) and its tests whose peak was not reached, from one material's rows of a
    ``results.csv``, as the report fits it (its accepted tests, an envelope through the origin), for the assemblies
    whose accepted tests cover every one of ``stresses`` (default: every stress of the accepted tests).

    Returns a dict: assembly -> (φ peak, tests not at their peak)."""
    accepted = results[results["accepted"].astype(bool)]
    stresses = set(accepted["sigma_kpa"]) if stresses is None else set(stresses)
    angles = {}
    for assembly, tests in accepted.groupby("assembly"):
        if set(tests["sigma_kpa"]) != stresses:  # an assembly that is not complete has no angle yet
            continue
        envelope = friction_envelope(tests["sigma_kpa"], tests["tau_peak_kpa"], tests["tau_residual_kpa"],
                                     tests["dilation_angle_deg"])
        angles[int(assembly)] = (envelope.phi_peak_deg, int((~tests["peak_reached"].astype(bool)).sum()))
    return angles


def reached_cell(row):
    """A test's "peak reached" cell: ``yes (drop)``, ``yes (plateau)``, ``no (still rising)`` when its maximum came
    in the last tenth of the shear, ``no (no lasting drop after it)`` when it came earlier (the curve fluctuates
    about it: neither a lasting drop nor a settled plateau followed it).

    ``row`` is one row of a ``results.csv`` (a namedtuple)."""
    if row.peak_reached:
        return f"yes ({row.peak_kind})"
    if maximum_at_the_end(row.displacement_at_peak_mm, row.sheared_mm):
        return "no (still rising)"
    return "no (no lasting drop after it)"


def replace_marked(page, text, marker, lines):
    """``text`` (the contents of ``page``) with the lines between ``<!-- marker -->`` and ``<!-- /marker -->``
    replaced by ``lines``; exits naming the page when the markers are missing."""
    pattern = re.compile(rf"(<!-- {re.escape(marker)} -->\n).*?(<!-- /{re.escape(marker)} -->)", re.S)
    if not pattern.search(text):
        raise SystemExit(f"{page}: no <!-- {marker} --> ... <!-- /{marker} --> markers")
    return pattern.sub(lambda m: m.group(1) + "\n".join(lines) + "\n" + m.group(2), text)


def rewrite_page(description, page, page_text, collect=None):
    """The command line of a summary script: ``--collect`` (when the script has a ``collect``) reads the run
    folders first; then ``page`` is rewritten with ``page_text()``."""
    import argparse

    parser = argparse.ArgumentParser(description=description)
    if collect is not None:
        parser.add_argument("--collect", action="store_true", help="read the run folders first")
    if getattr(parser.parse_args(), "collect", False):
        collect()
    page.write_text(page_text())
    print(f"wrote the tables of {page}")


def committed_grid(folder, material, grains=None):
    """The ``angles.csv`` row of ``material`` (of ``grains`` grains, on a campaign with a grains axis) in the
    committed campaign ``folder`` and its ``results.csv`` rows, or None when the grid has not run."""
    if not (folder / "angles.csv").exists():
        return None
    angles = pd.read_csv(folder / "angles.csv")
    results = pd.read_csv(folder / "results.csv", dtype={"key": str})
    pick_angles, pick_runs = angles["material"] == material, results["material"] == material
    if grains is not None:
        pick_angles &= angles["grains"] == grains
        pick_runs &= results["grains"] == grains
    return angles[pick_angles].iloc[0], results[pick_runs].copy()


def grid_cells(angles, runs):
    """A grid's cells from its ``angles.csv`` row and its ``results.csv`` rows: tests done of planned, phi peak,
    per assembly, phi residual, peaks not reached, mean consolidated void ratio, lowest and final dz (mm), the range
    of sigma off its target (%) and the mean LIGGGHTS seconds per test, joined by ``" | "``."""
    errors = runs["sigma_error_pct"]
    return (f"{angles.tests} of {angles.tests_planned} | {phi_cell(angles)} | {angles.per_assembly_phi_peak_deg} | "
            f"{angles.phi_residual_mean_deg:.1f} | {angles.peaks_not_reached} | "
            f"{runs['void_ratio_consolidated'].mean():.3f} | {runs['dz_min_mm'].mean():+.3f} | "
            f"{runs['dz_final_mm'].mean():+.3f} | {errors.min():+.2f} to {errors.max():+.2f} | "
            f"{runs['liggghts_seconds'].mean():.0f}")


def complete_clump_runs(campaign):
    """The run folders of ``campaign`` (a campaign folder) whose run completed and holds clumps, not spheres, with
    their ``run.json`` records, in folder order."""
    for run in sorted((campaign / "runs").glob("*/")):
        status = run / "run.json"
        if not status.exists():
            continue
        record = json.loads(status.read_text())
        if record.get("status") != "complete":
            continue
        if json.loads((run / "parameters.json").read_text())["shape"]["spheres_per_grain"] < 2:
            continue
        yield run, record
