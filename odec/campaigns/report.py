"""``odec campaign report``: per material and dimension, the friction envelope of each assembly, the spread of the
angles over assemblies (mean, standard deviation, a Student-t 95 % confidence interval), 2D against 3D, and the
dissertation's tables 7.1-7.3 beside them. Markdown and HTML, with PNG plots, in ``OUT/report/``."""

import html
import math
from pathlib import Path

import numpy as np

from ..atomic import save_figure_atomic, write_bytes_atomic, write_text_atomic
from ..shear import analysis
from ..shear.reference import TABLE_7_1, TABLE_7_2, TABLE_7_3
from ..shear.settings import ASTM_D3080_THICKNESS_RATIO, ASTM_D3080_WIDTH_PER_THICKNESS, ASTM_D3080_WIDTH_RATIO
from ..shear.setup import SampleSize, sample_size
from ..shear.states import DONE
from ..figures import plain_text
from ..stats import mean_spread
from ..shear.pictures import has_sample_views, write_sample_views
from .recorded import is_recorded

CONFIDENCE = 0.95


def spread(values):
    """Mean, sample standard deviation and half-width of the Student-t 95 % confidence interval of ``values``.

    Parameters
    ----------
    values : sequence of float
        For example the friction angles of a campaign's assemblies (degrees).

    Returns
    -------
    tuple of 3 floats
        The half-width is NaN for a single value.

    Examples
    --------
    >>> tuple(round(v, 2) for v in spread([24.0, 26.0, 25.0]))
    (25.0, 1.0, 2.48)
    """

    return mean_spread(values, confidence=CONFIDENCE)


def group_results(campaign, states, *, accepted_only=True):
    """The finished runs' results by material, dimension and sample size, then by assembly.

    Parameters
    ----------
    campaign : Campaign
    states : list of RunState
    accepted_only : bool, optional
        Keep only the tests that may enter an envelope.

    Returns
    -------
    dict
        {(material, dimension, grains): {assembly: [ShearTestResult sorted by stress]}}.
    """
    groups = {}
    for state in states:
        if state.status == DONE and (state.result.accepted or not accepted_only):
            run = state.run
            groups.setdefault((run.material, run.dimension, run.grains), {}).setdefault(run.assembly, []).append(
                state.result)
    for assemblies in groups.values():
        for tests in assemblies.values():
            tests.sort(key=lambda t: t.sigma_kpa)
    return groups


def _envelope(tests):
    return analysis.friction_envelope([t.sigma_kpa for t in tests], [t.summary.tau_peak_kpa for t in tests],
                                      [t.summary.tau_residual_kpa for t in tests],
                                      [t.summary.dilation_angle_deg for t in tests])


def _first_given(tests_by_assembly, attribute):
    """The first test's ``attribute`` that is not None (a setting all the group's tests share), else NaN."""
    return next((getattr(t, attribute) for tests in tests_by_assembly.values() for t in tests
                 if getattr(t, attribute) is not None), math.nan)


def angle_table(campaign, states):
    """One row per material, dimension and sample size: angles over the assemblies and the envelope of all tests pooled.

    Parameters
    ----------
    campaign : Campaign
    states : list of RunState

    Returns
    -------
    DataFrame
        The ``angles.csv`` of the report: tests planned, run and rejected, peaks reached, grains, void ratio,
        peak and residual angles over the assemblies (mean, standard deviation, 95 % interval), the pooled
        envelope and each assembly's angle.
    """
    import pandas as pd

    rows = []
    wanted = [(m, d, n) for m in campaign.materials for d in campaign.dimensions if d in m.dimensions()
              for n, *_ in campaign.samples(d)]
    groups = group_results(campaign, states)
    everything = group_results(campaign, states, accepted_only=False)
    sizes = {}
    for state in states:
        run = state.run
        group = (run.material, run.dimension, run.grains)
        if group not in sizes:  # one sample per group: its size, not every run's
            sizes[group] = sample_size(run.settings, run.shape)
    for material, dimension, grains in wanted:
        size = sizes.get((material.name, dimension, grains))
        assemblies = groups.get((material.name, dimension, grains), {})
        every = everything.get((material.name, dimension, grains), {})
        rejected = [t for tests in every.values() for t in tests if not t.accepted]
        accepted = [t for tests in assemblies.values() for t in tests]
        envelopes = {k: _envelope(tests) for k, tests in sorted(assemblies.items()) if len(tests)}
        pooled = _envelope([t for tests in assemblies.values() for t in tests]) if assemblies else None
        peak = spread([e.phi_peak_deg for e in envelopes.values()])
        residual = spread([e.phi_residual_deg for e in envelopes.values()])
        dilation = spread([e.dilation_angle_deg for e in envelopes.values()])
        planned = campaign.assemblies * len(campaign.normal_stress_kpa)
        rows.append({
            "material": material.name, "dimension": dimension, "dissertation": material.dissertation,
            "tests": sum(len(t) for t in assemblies.values()), "tests_planned": planned,
            "tests_rejected": len(rejected),
            "peak_reached": bool(accepted) and all(t.summary.peak_reached for t in accepted),
            "peaks_not_reached": sum(not t.summary.peak_reached for t in accepted),
            "grains": grains,
            "largest_grain_mm": size.largest_grain_mm if size else math.nan,
            "width_per_largest_grain": size.width_ratio if size else math.nan,
            "height_per_largest_grain": size.height_ratio if size else math.nan,
            "meets_astm_d3080": bool(size and size.meets_astm_d3080),
            "dz_final_mean_mm": (float(np.mean([t.summary.dz_final_mm for t in accepted])) if accepted
                                 else math.nan),
            "dz_min_mean_mm": (float(np.mean([t.summary.dz_min_mm for t in accepted])) if accepted
                               else math.nan),
            "void_ratio_consolidated_mean": (float(np.mean([t.consolidated.void_ratio for t in accepted]))
                                             if accepted else math.nan),
            "void_ratio_target": _first_given(every, "void_ratio_target"),
            "void_ratio_generated": _first_given(every, "void_ratio_generated"),
            "assemblies": len(envelopes),
            "phi_peak_mean_deg": peak[0], "phi_peak_sd_deg": peak[1], "phi_peak_ci95_deg": peak[2],
            "phi_residual_mean_deg": residual[0], "phi_residual_sd_deg": residual[1],
            "phi_residual_ci95_deg": residual[2], "dilation_angle_mean_deg": dilation[0],
            "phi_peak_pooled_deg": pooled.phi_peak_deg if pooled else math.nan,
            "r2_peak_pooled": pooled.r2_peak if pooled else math.nan,
            "c_peak_pooled_kpa": pooled.c_peak_kpa if pooled else math.nan,
            "per_assembly_phi_peak_deg": " ".join(f"{e.phi_peak_deg:.1f}" for e in envelopes.values()),
        })
    return pd.DataFrame(rows)


def _fmt(value, digits=1):
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    return f"{value:.{digits}f}" if isinstance(value, float) else str(value)


def _angle(row, key):
    mean, sd, ci = row[f"{key}_mean_deg"], row[f"{key}_sd_deg"], row[f"{key}_ci95_deg"]
    # a maximum reached at the end of a still-rising curve is a lower bound, never shown as a peak
    text = ("≥ " if key == "phi_peak" and not row["peak_reached"] and math.isfinite(mean) else "") + _fmt(mean)
    if math.isfinite(ci):
        text += f" ± {ci:.1f} (sd {sd:.1f})"
    if row["tests"] < row["tests_planned"]:  # part of the grid: not the angle the campaign asks for
        text = f"incomplete ({row['tests']} of {row['tests_planned']} tests): {text}"
    return text


def _markdown_table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "| " + " | ".join("---" for _ in header) + " |"]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


@plain_text
def _plots(campaign, states, table, out):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    paths = []
    groups = group_results(campaign, states)
    for (material, dimension, grains), assemblies in sorted(groups.items()):
        if all(t.history is None for tests in assemblies.values() for t in tests):
            continue  # every test of the group is a recorded result (odec.campaigns.recorded): no curve to draw
        stem = _stem(campaign, material, dimension, grains)
        fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.8))
        for k, tests in sorted(assemblies.items()):
            for t in tests:
                if t.history is None:
                    continue
                a1.plot(t.history["shear_displacement_mm"], t.history["shear_stress_kpa"], lw=0.8,
                        label=f"a{k}, σ {t.sigma_kpa:g}")
                a2.plot(t.history["shear_displacement_mm"], t.history["dz_mm"] * 1e3, lw=0.8)
        tests = [t for ts in assemblies.values() for t in ts]
        a1.set(xlabel="shear displacement (mm)", ylabel="shear stress (kPa)",
               title=curves_title(material, dimension, grains if campaign.grain_counts else None, tests))
        a2.set(xlabel="shear displacement (mm)", ylabel="vertical displacement (µm)", title="dilation")
        a1.legend(fontsize=6, ncol=2)
        paths.append(save_figure_atomic(fig, out / f"curves-{stem}.png"))
    for (material, dimension, grains), assemblies in sorted(groups.items()):
        picture = _sample_picture(_stem(campaign, material, dimension, grains), assemblies, out)
        if picture is not None:
            paths.append(picture)
    if len(campaign.grain_counts) > 1:
        paths.append(_size_plot(campaign, table, out))
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    top = 0.0
    for n, ((material, dimension, grains), assemblies) in enumerate(sorted(groups.items())):
        tests = [t for ts in assemblies.values() for t in ts]
        sigma = np.array([t.sigma_kpa for t in tests])
        tau = np.array([t.summary.tau_peak_kpa for t in tests])
        env = _envelope(tests)
        colour = f"C{n % 10}"
        ax.plot(sigma, tau, "o" if dimension == 3 else "s", color=colour, ms=4)
        s = np.linspace(0, sigma.max() * 1.1, 10)
        ax.plot(s, s * np.tan(np.radians(env.phi_peak_deg)), "-" if dimension == 3 else "--", color=colour,
                label=f"{material} {dimension}D" + (f" {grains} grains" if campaign.grain_counts else "")
                + f": φ = {env.phi_peak_deg:.1f}°")
        top = max(top, float(sigma.max()) * 1.1)
    ax.set(xlabel="normal stress (kPa)", ylabel="peak shear stress (kPa)", title="peak envelopes (all assemblies)",
           xlim=(0, top or None), ylim=(0, None))
    if groups:
        ax.legend(fontsize=7)
    paths.append(save_figure_atomic(fig, out / "envelopes.png"))
    return paths


def curves_title(material, dimension, grains, tests):
    """The title of a group's shear curves; it says how many of the group's tests it draws when some are recorded
    results (odec.campaigns.recorded), which carry no curve.

    Parameters
    ----------
    material : str
    dimension : int
        2 or 3.
    grains : int or None
        The sample's grains, on a campaign with a grains axis.
    tests : list
        The group's tests; a test whose ``history`` is None has no curve.

    Returns
    -------
    str

    Examples
    --------
    >>> from types import SimpleNamespace as T
    >>> curves_title("daytona", 3, 400, [T(history={}), T(history=None)])
    'daytona, 3D, 400 grains\\n1 of 2 tests drawn, the others recorded without curves'
    """
    drawn = sum(t.history is not None for t in tests)
    return (f"{material}, {dimension}D" + (f", {grains} grains" if grains is not None else "")
            + (f"\n{drawn} of {len(tests)} tests drawn, the others recorded without curves"
               if drawn < len(tests) else ""))


def _stem(campaign, material, dimension, grains):
    """File-name stem of a group's plots: material and dimension, and the grain count on a sample-size axis."""
    return f"{material}-{dimension}d" + (f"-{grains}g" if campaign.grain_counts else "")


@plain_text
def _size_plot(campaign, table, out):
    """phi peak (mean and 95 % interval over assemblies, from `angle_table`'s ``table``) against the number
    of grains, per material and dimension; a size whose grid is not complete is a hollow marker, without its
    interval and not joined to the others."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    for n, ((material, dimension), rows) in enumerate(table.groupby(["material", "dimension"], sort=True)):
        rows = rows[np.isfinite(rows["phi_peak_mean_deg"])].sort_values("grains")
        marker, color = ("o" if dimension == 3 else "s"), f"C{n % 10}"
        complete = rows[rows["tests"] >= rows["tests_planned"]]
        partial = rows[rows["tests"] < rows["tests_planned"]]
        if not complete.empty:
            ci = np.nan_to_num(complete["phi_peak_ci95_deg"].to_numpy(), nan=0.0)
            ax.errorbar(complete["grains"], complete["phi_peak_mean_deg"], yerr=ci, marker=marker, capsize=3,
                        color=color, label=f"{material} {dimension}D")
        if not partial.empty:
            ax.plot(partial["grains"], partial["phi_peak_mean_deg"], marker=marker, linestyle="none",
                    markerfacecolor="none", color=color, label=f"{material} {dimension}D, grid not complete")
    ax.set(xscale="log", xlabel="grains per sample", ylabel="φ peak (°), mean ± 95 % interval",
           title="friction angle against sample size")
    ax.set_xticks(list(campaign.grain_counts), [str(n) for n in campaign.grain_counts])
    ax.minorticks_off()
    ax.legend(fontsize=7)
    return save_figure_atomic(fig, out / "size.png")


def _sample_picture(stem, assemblies, out):
    """The picture of one sample after shearing for a group (first assembly, middle stress), made from the run's
    dumps if the run folder lacks it, copied into the report folder."""

    in_folders = {k: [t for t in tests if t.run_dir is not None] for k, tests in assemblies.items()}
    in_folders = {k: tests for k, tests in in_folders.items() if tests}
    if not in_folders:  # every test of the group is a recorded result: no dump to draw
        return None
    tests = in_folders[min(in_folders)]
    test = tests[len(tests) // 2]
    if not has_sample_views(test.run_dir):
        write_sample_views(test.run_dir, title=f"{stem}, {test.sigma_kpa:g} kPa: after shearing")
    return write_bytes_atomic(out / f"sample-{stem}.png", (test.run_dir / "sample.png").read_bytes())


# Below this R^2, the envelope through the origin of a group's peaks (all assemblies pooled) describes them
# poorly: the committed validation's three-assembly grids pool to 0.70-0.90 (the assemblies' scatter), while a
# 200-clump sample 1.4 largest grains high gave -0.44 (tau/sigma 2.07 at 100 kPa, 1.39 at 200).
ORIGIN_ENVELOPE_MIN_R2 = 0.5


def convergence_notes(campaign, table):
    """Plain sentences on what a campaign's angles can and cannot claim.

    Samples below ASTM D3080's size rule, peaks not reached, rejected tests, peaks far from a line through the
    origin (`ORIGIN_ENVELOPE_MIN_R2`), and too few assemblies for an interval.

    Parameters
    ----------
    campaign : Campaign
    table : DataFrame
        `angle_table`.

    Returns
    -------
    list of str
    """
    notes = []
    for _, r in table.iterrows():
        group = f"{r['material']} {r['dimension']}D, {r['grains']} grains"
        width, height = r["width_per_largest_grain"], r["height_per_largest_grain"]
        # the table keeps the sample's size in units of its largest grain, which is all ASTM's rules look at
        size = SampleSize(largest_grain_mm=1.0, width_mm=width, height_mm=height) if math.isfinite(width) else None
        if size is not None and size.too_thick:
            notes.append(f"{group}: the sample is less than {ASTM_D3080_WIDTH_PER_THICKNESS:g} times as wide as it "
                         f"is high (about {width / height:.2g}), thicker than ASTM D3080's ratio: the box's walls "
                         "carry a larger share of the load than in a standard test")
        if size is not None and not size.grain_ratios_met:
            notes.append(f"{group}: the sample is {r['width_per_largest_grain']:.1f} and "
                         f"{r['height_per_largest_grain']:.1f} times its largest grain across and high, below ASTM "
                         f"D3080's {ASTM_D3080_WIDTH_RATIO:g} and {ASTM_D3080_THICKNESS_RATIO:g}; a sample this small "
                         "can bias the angle (odec's sample-size study, docs/validation/rev/, finds the angle "
                         "falling as the sample grows: spheres by 3.5 degrees from 200 to 3200 grains, Daytona "
                         "clumps by about 5 from 800 to 1600 under the dissertation protocol; under the default "
                         "one, 800 and 1600 clumps agree within 0.4)")
        if r["peaks_not_reached"]:
            notes.append(f"{group}: {r['peaks_not_reached']} of {r['tests']} tests did not reach their peak (still "
                         "rising when they stopped, or no lasting drop nor settled plateau after the maximum: below), "
                         "so the angle is a lower bound (≥)")
        r2, cohesion = r.get("r2_peak_pooled", math.nan), r.get("c_peak_pooled_kpa", math.nan)
        if math.isfinite(r2) and r2 < ORIGIN_ENVELOPE_MIN_R2:
            notes.append(f"{group}: the peaks lie far from a line through the origin (R² {r2:.2f} for the envelope "
                         f"through the origin, all assemblies pooled; a line with an intercept meets the axis at "
                         f"{cohesion:.0f} kPa, a cohesion a dry sand does not have), so the angle depends on the "
                         "stresses chosen; a sample too small for its grains is the first suspect")
        if r["tests_rejected"]:
            notes.append(f"{group}: {r['tests_rejected']} tests left out of the envelopes (below)")
        if r["tests"] < r["tests_planned"]:
            notes.append(f"{group}: {r['tests']} of {r['tests_planned']} tests done")
    if campaign.assemblies < 3:
        notes.append(f"{campaign.assemblies} assembl{'y' if campaign.assemblies == 1 else 'ies'} per material: the "
                     "scatter between assemblies is not measured, so no angle has an interval (odec's committed "
                     "validation, docs/validation/, uses three)")
    return notes or ["every sample meets ASTM D3080's size rule, every test reached its peak and entered its "
                     "envelope, with three or more assemblies"]


def write_report(campaign, states):
    """Write ``report.md``, ``report.html``, ``angles.csv`` and the plots into ``OUT/report/``.

    Parameters
    ----------
    campaign : Campaign
    states : list of RunState

    Returns
    -------
    list of path
    """
    import io

    out = Path(campaign.output) / "report"
    out.mkdir(parents=True, exist_ok=True)
    table = angle_table(campaign, states)
    buffer = io.StringIO()
    table.to_csv(buffer, index=False)
    paths = [write_text_atomic(out / "angles.csv", buffer.getvalue())]
    pictures = _plots(campaign, states, table, out)
    done = sum(s.status == DONE for s in states)
    sections = []  # (title, markdown body, html body)
    summary = [(r["material"], f"{r['dimension']}D", r["grains"], f"{r['tests']}/{r['tests_planned']}"
                + (f" ({r['tests_rejected']} rejected)" if r["tests_rejected"] else ""), r["assemblies"],
                _angle(r, "phi_peak"), ("-" if not r["tests"] else "yes" if r["peak_reached"]
                                         else f"no ({r['peaks_not_reached']} not reached)"),
                _angle(r, "phi_residual"), _fmt(r["phi_peak_pooled_deg"]),
                _fmt(r["r2_peak_pooled"], 3), _fmt(r["void_ratio_consolidated_mean"], 3)
                + (f" (target {r['void_ratio_target']:g})" if math.isfinite(r["void_ratio_target"]) else "")
                + (f" (grown at {r['void_ratio_generated']:.3g})" if math.isfinite(r["void_ratio_generated"])
                   else ""),
                f"{_fmt(r['dz_min_mean_mm'] * 1e3, 0)} / {_fmt(r['dz_final_mean_mm'] * 1e3, 0)}",
                _fmt(r["dilation_angle_mean_deg"]), r["per_assembly_phi_peak_deg"],
                f"{_fmt(r['width_per_largest_grain'])} / {_fmt(r['height_per_largest_grain'])}"
                + ("" if r["meets_astm_d3080"] else " (below)"))
               for _, r in table.iterrows()]
    header = ("material", "dim", "grains", "tests", "assemblies", f"φ peak (°, mean ± {CONFIDENCE:.0%} CI)", "peaks reached",
              "φ residual (°)", "φ peak, pooled (°)", "R² pooled", "void ratio consolidated",
              "dz min / final (µm)", "dilation angle (°)", "φ peak per assembly",
              f"width / height per largest grain (ASTM D3080: {ASTM_D3080_WIDTH_RATIO:g} / "
              f"{ASTM_D3080_THICKNESS_RATIO:g})")
    sections.append(("Friction angles", header, summary))
    compare = []
    for material in campaign.materials:
        # the largest sample of each dimension (the only one without a sample-size axis); a complete one before
        # any incomplete one, so a size that has only started does not stand for the material
        ordered = table.assign(complete=table["tests"] >= table["tests_planned"]).sort_values(["complete", "grains"])
        rows = {int(r["dimension"]): r for _, r in ordered.iterrows() if r["material"] == material.name}
        reference = {m: (d2, d3, e) for m, d2, d3, e in TABLE_7_3}.get(material.dissertation, ("-", "-", "-"))
        compare.append((material.name, _angle(rows[2], "phi_peak") if 2 in rows else "not run",
                        _angle(rows[3], "phi_peak") if 3 in rows else "not run",
                        material.dissertation or "-", *reference))
    sections.append(("2D against 3D, beside the dissertation (table 7.3)",
                     ("material", "odec 2D φ peak (°)", "odec 3D φ peak (°)", "dissertation row", "Das 2D (°)",
                      "Das 3D (°)", "experiments (°)"), compare))
    t71 = [(m, *[f"{tau:.2f}" for tau in taus.values()], tan, f"{phi}") for m, (taus, tan, phi) in TABLE_7_1.items()]
    sections.append(("Dissertation table 7.1 (2D, PFC2D): peak shear stress (kPa)",
                     ("material", "σ 50", "σ 100", "σ 150", "σ 200", "tan φ", "φ (°)"), t71))
    t72 = [(m, f"assembly {k}", *[f"{tau:.2f}" for tau in taus.values()], tan, f"{phi}")
           for m, assemblies in TABLE_7_2.items() for k, (taus, tan, phi) in assemblies.items()]
    sections.append(("Dissertation table 7.2 (3D, PFC3D): peak shear stress (kPa)",
                     ("material", "assembly", "σ 150", "σ 200", "σ 250", "tan φ", "φ (°)"), t72))
    intro = (f"Campaign **{campaign.name}** ({campaign.description or 'no description'}): {done} of {len(states)} "
             f"runs done. Normal stresses {', '.join(f'{s:g}' for s in campaign.normal_stress_kpa)} kPa, "
             f"{campaign.assemblies} assemblies (seeds {campaign.first_seed}-"
             f"{campaign.first_seed + campaign.assemblies - 1}), protocol '{campaign.protocol}'. φ is the envelope "
             f"through the origin of each assembly's peak stresses; the spread is over assemblies."
             + (" 2D stresses are force per unit length over the layer's width." if 2 in campaign.dimensions else "")
             + " A test enters an envelope only when its consolidation met its criteria and its normal stress held "
             "within 2 % of the target; '≥' marks an angle whose tests did not all reach a peak. Samples: "
             + "; ".join(f"{d}D {n} grains in a {length:.3g}" + (f" x {width:.3g}" if d == 3 else "")
                         + " mm box" + (f", sheared {shear:.3g} mm" if shear else "")
                         for d in (3, 2) if d in campaign.dimensions for n, length, width, shear in campaign.samples(d))
             + " (the dissertation: 800 grains in 4 x 4 mm in 3D, table 7.2; 416 in 12 mm in 2D, table 7.1).")
    notes = {}  # material: {dimension: note}
    for state in states:
        if state.run.note:
            notes.setdefault(state.run.material, {}).setdefault(state.run.dimension, state.run.note)
    if notes:
        intro += " Materials: " + "; ".join(
            f"{name}: {next(iter(by_dimension.values()))}" if len(set(by_dimension.values())) == 1
            else f"{name}: " + "; ".join(f"{d}D: {note}" for d, note in sorted(by_dimension.items()))
            for name, by_dimension in notes.items()) + "."
    md = [f"# Campaign {campaign.name}", "", intro, ""]
    page = [f"<h1>Campaign {html.escape(campaign.name)}</h1>", f"<p>{html.escape(intro).replace('**', '')}</p>"]
    caveats = convergence_notes(campaign, table)
    md += ["## What is and is not converged", ""] + [f"- {line}" for line in caveats] + [""]
    page += ["<h2>What is and is not converged</h2><ul>"] + [f"<li>{html.escape(line)}</li>" for line in caveats] \
        + ["</ul>"]
    for title, head, rows in sections:
        md += [f"## {title}", "", _markdown_table(head, rows), ""]
        page.append(f"<h2>{html.escape(title)}</h2><table><tr>" + "".join(f"<th>{html.escape(str(h))}</th>"
                                                                          for h in head) + "</tr>"
                    + "".join("<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in row) + "</tr>"
                              for row in rows) + "</table>")
    md += ["## Plots", ""] + [f"![{p.stem}]({p.name})" for p in pictures]
    page += ["<h2>Plots</h2>"] + [f"<p><img src=\"{p.name}\" alt=\"{p.stem}\" style=\"max-width:100%\"></p>"
                                  for p in pictures]
    rejected = [s for s in states if s.status == DONE and not s.result.accepted]
    _list_section(md, page, "Runs left out of the envelopes",
                  [f"{s.run.label}: {s.result.rejection}" for s in rejected])
    rising = [s for s in states if s.status == DONE and s.result.accepted and not s.result.summary.peak_reached]
    _list_section(md, page, "Peaks not reached", [
        f"{s.run.label}: "
        + analysis.peak_not_reached_reason(s.result.summary.displacement_at_peak_mm, s.result.sheared_mm)
        + "; the maximum is a lower bound of the peak" for s in rising])
    taken = [s for s in states if is_recorded(s)]
    _list_section(md, page, "Runs taken from recorded results", [f"{s.run.label} ({s.run.key}): {s.reason}"
                                                                 for s in taken],
                  preface=f"{len(taken)} test(s) were not run in this folder: each comes from a results table of a "
                  "run with the same key (the same input files), run earlier or elsewhere. They count in every table "
                  "above; the curves and sample pictures show only the runs of this folder.")
    _list_section(md, page, "Runs not done", [f"{s.run.label}: {s.status}" + (f" ({s.reason})" if s.reason else "")
                                              for s in states if s.status != DONE])
    paths.append(write_text_atomic(out / "report.md", "\n".join(md) + "\n"))
    style = "body{font-family:system-ui,sans-serif;max-width:75em;margin:2em auto}td,th{border:1px solid #ccc;" \
            "padding:.2em .5em}table{border-collapse:collapse}"
    paths.append(write_text_atomic(out / "report.html", "<!DOCTYPE html><html><head><meta charset=\"utf-8\">"
                                   f"<title>Campaign {html.escape(campaign.name)}</title><style>{style}</style>"
                                   "</head><body>" + "\n".join(page) + "</body></html>\n"))
    return paths + pictures


def _list_section(md, page, title, items, *, preface=None):
    """Append a titled list (with a paragraph before it, if given) to the Markdown and HTML pages; nothing when
    ``items`` is empty."""
    if not items:
        return
    md += ["", f"## {title}", ""] + ([preface, ""] if preface else []) + [f"- {item}" for item in items]
    page += [f"<h2>{html.escape(title)}</h2>" + (f"<p>{html.escape(preface)}</p>" if preface else "") + "<ul>"] \
        + [f"<li>{html.escape(item)}</li>" for item in items] + ["</ul>"]
