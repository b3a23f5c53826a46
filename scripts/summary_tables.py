"""Pieces the validation summaries (scripts/size_summary.py, scripts/calibration_summary.py, ...) share: the angle
cell of a report's ``angles.csv`` row, the "peak reached" cell of a ``results.csv`` row, and the rewriting of a
Markdown table between ``<!-- NAME -->`` markers."""

import math
import re

from odec.shear.analysis import maximum_at_the_end


def phi_cell(angles):
    """phi peak as the tables print it: mean and 95 % interval, "≥" when some test was still rising at its end.

    ``angles`` is one row of a report's ``angles.csv`` (a mapping or a namedtuple)."""
    get = angles.get if hasattr(angles, "get") else lambda name: getattr(angles, name)
    bound = "" if get("peaks_not_reached") == 0 else "≥ "
    ci = get("phi_peak_ci95_deg")
    return f"{bound}{get('phi_peak_mean_deg'):.1f}" + (f" ± {ci:.1f}" if math.isfinite(ci) else "")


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
