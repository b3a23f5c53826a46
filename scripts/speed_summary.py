"""Rewrite the tables of the shear-speed study (docs/validation/speed/README.md, between its ``<!-- speed -->``,
``<!-- speed-daytona -->`` and ``<!-- speed-spheres -->`` markers) from the committed files: table 7.2's grids at
an inertial number of 4e-3, the dissertation protocol's 3D shear speed when they ran (speed/table7_2-i4e-3/; for
Daytona also the same keys run again on a second machine by the size study), beside the same grids from the same
samples sheared twice as fast (speed/daytona-3d-i8e-3/, speed/spheres-3d-i8e-3/: table 7.2's runs until the
protocol's 3D shear went to 2e-3), half as fast (speed/daytona-3d-i2e-3/, speed/spheres-3d-i2e-3/: the protocol's
3D speed now, and table 7.2's runs) and, for Daytona, a quarter as fast (speed/daytona-3d-i1e-3/); and, between
``<!-- speed-size -->`` markers, the size study's 1600-clump Daytona row (rev/daytona-3d/, at 4e-3) beside the same
samples sheared at 2e-3 (speed/daytona-3d-1600g-i2e-3/), and between ``<!-- speed-2d -->`` markers table 7.1's
quasi-2D grid at 4e-3 (servo/table7_1-window/) beside the same samples sheared at 2e-3 (speed/table7_1-i2e-3/).
Issue 18's levers: between ``<!-- speed-levers -->`` markers the three together beside table 7.2, between
``<!-- speed-walls -->`` the walls alone beside the protocol's six assemblies (with the Welch difference of the
angles), between ``<!-- speed-walls-spheres -->`` the same on table 7.2's spheres, between
``<!-- speed-settle -->`` the settle to rest alone beside the six assemblies, and between
``<!-- speed-shear-step -->`` table 7.2's samples sheared at a longer step beside table 7.2 (with the difference
paired on the samples).

    .venv/bin/python scripts/speed_summary.py             # the tables, from the committed files
    .venv/bin/python scripts/speed_summary.py --collect   # first the stages files, from the run folders

``--collect`` reads LIGGGHTS' loop times per stage (`odec.liggghts.parsers.parse_stage_costs`) from the log of every
complete Daytona run on this machine of the campaign folders of `STAGE_TABLES`: the fast grid
(odec-campaigns/speed/daytona-3d-i8e-3) and table 7.2 at 4e-3 (odec-campaigns/speed/table7_2-i4e-3) for stages.csv
(the ``<!-- speed-stages -->`` table), and table 7.2's folder (odec-campaigns/table7_2, its runs at 8e-3 and at
2e-3) for stages-2e-3.csv (``<!-- speed-stages-now -->``), and each lever grid's folder for its stages file
(`LEVER_STAGES`). A file whose folders are absent is left as it is. The
prose around the tables is not touched.
"""

import sys
from pathlib import Path

import pandas as pd

from odec.shear.protocols import PREPARATION_INERTIAL_NUMBER  # 4e-3: every grid's samples are prepared as for it

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from summary_tables import (assembly_angles, committed_grid, complete_clump_runs, grid_cells,  # noqa: E402
                            reached_cell, replace_marked, rewrite_page)  # (beside this script)

VALIDATION = REPO / "docs" / "validation"
PAGE = VALIDATION / "speed" / "README.md"
GRAINS = 800
# per material: name, inertial number and committed folder of each grid (those at 4e-3 sheared at the speed their
# samples are prepared for, the others at another speed from the same samples; 2e-3 is the protocol's 3D speed, and
# its grids are table 7.2's runs); every grid holds tests of table 7.2's labels for the material (the nine, or
# those run so far)
FIRST = VALIDATION / "speed" / "table7_2-i4e-3"
GRIDS = {"daytona": (("4e-3, first table 7.2", 4e-3, FIRST),
                     ("4e-3, size study", 4e-3, VALIDATION / "rev" / "daytona-3d"),
                     ("1e-3", 1e-3, VALIDATION / "speed" / "daytona-3d-i1e-3"),
                     ("2e-3, table 7.2", 2e-3, VALIDATION / "speed" / "daytona-3d-i2e-3"),
                     ("8e-3", 8e-3, VALIDATION / "speed" / "daytona-3d-i8e-3")),
         "spheres": (("4e-3, first table 7.2", 4e-3, FIRST),
                     ("2e-3, table 7.2", 2e-3, VALIDATION / "speed" / "spheres-3d-i2e-3"),
                     ("8e-3", 8e-3, VALIDATION / "speed" / "spheres-3d-i8e-3"))}
CORES = 2
# the grid whose tests consolidate the fast grid's samples (the fast grid prepares as at 4e-3): clump runs are
# reproducible on one kind of machine only, and this machine is the size study's kind (the fast grid's
# daytona-3d-200kPa-a1 consolidated to the size study's sample byte for byte); spheres on every machine
PAIRED_WITH = {"daytona": 1, "spheres": 0}
# the sample size at the protocol's speed: the size study's 1600-clump Daytona row (at 4e-3) and the same samples
# sheared at 2e-3 (workflows/speed/daytona-3d-1600g-i2e-3.toml), the assemblies run so far
SIZE_GRAINS = 1600
SIZE_GRIDS = (("1600 clumps, 4e-3, size study", 4e-3, VALIDATION / "rev" / "daytona-3d"),
              ("1600 clumps, 2e-3", 2e-3, VALIDATION / "speed" / "daytona-3d-1600g-i2e-3"))
# the quasi-2D layer: table 7.1's grid under the protocol as it is now (the servo study's, at 4e-3) and the same
# samples sheared at 2e-3 (workflows/speed/table7_1-i2e-3.toml)
GRAINS_2D = 416
GRIDS_2D = (("table 7.1, 4e-3 (servo study)", 4e-3, VALIDATION / "servo" / "table7_1-window"),
            ("table 7.1, 2e-3", 2e-3, VALIDATION / "speed" / "table7_1-i2e-3"))
# issue 18's levers that keep table 7.8's clump, together: table 7.2's grid against the same grid with walls 20 x the
# grain contact, the time step from the walls' normal direction and a settle that ends at rest
# (workflows/speed/daytona-3d-walls-20x-levers-i2e-3.toml); the stages of its runs, and of table 7.2's at 2e-3
LEVERS_GRIDS = (("table 7.2, 2e-3", 2e-3, VALIDATION / "table7_2"),
                ("walls 20 x, the walls' normal time step, settled until at rest, 2e-3", 2e-3,
                 VALIDATION / "speed" / "daytona-3d-walls-20x-levers-i2e-3"))
LEVERS_TAGS = ("table 7.2", "levers")
# the stages of each lever grid's runs against table 7.2's at 2e-3 (stages-2e-3.csv): marker -> (the grid's tag, its
# stages file, the campaign folder --collect reads it from)
LEVER_STAGES = {
    "speed-levers-stages": ("levers", VALIDATION / "speed" / "stages-walls-20x-levers.csv",
                            REPO / "odec-campaigns" / "speed" / "daytona-3d-walls-20x-levers-i2e-3"),
    "speed-walls-stages": ("walls 20 x", VALIDATION / "speed" / "stages-walls-20x.csv",
                           REPO / "odec-campaigns" / "speed" / "daytona-3d-walls-20x-i2e-3"),
    "speed-settle-stages": ("settle to rest", VALIDATION / "speed" / "stages-settle-rest.csv",
                            REPO / "odec-campaigns" / "speed" / "daytona-3d-settle-rest-i2e-3"),
    "speed-shear-step-stages": ("shear step 0.224", VALIDATION / "speed" / "stages-shear-step-0224.csv",
                                REPO / "odec-campaigns" / "speed" / "daytona-3d-shear-step-0224-i2e-3")}
# the walls lever alone (workflows/speed/daytona-3d-walls-20x-i2e-3.toml) against the protocol's six assemblies
WALLS_GRIDS = (("the protocol, six assemblies, 2e-3", 2e-3, VALIDATION / "assemblies" / "daytona-3d"),
               ("walls 20 x, six assemblies, 2e-3", 2e-3, VALIDATION / "speed" / "daytona-3d-walls-20x-i2e-3"))
WALLS_TAGS = ("protocol", "walls 20 x")
# and on table 7.2's spheres (workflows/speed/spheres-3d-walls-20x-i2e-3.toml), seed by seed
WALLS_SPHERES_GRIDS = (("table 7.2, 2e-3", 2e-3, VALIDATION / "table7_2"),
                       ("walls 20 x, 2e-3", 2e-3, VALIDATION / "speed" / "spheres-3d-walls-20x-i2e-3"))
# the settle to rest alone (workflows/speed/daytona-3d-settle-rest-i2e-3.toml) against the protocol's six assemblies
SETTLE_GRIDS = (("the protocol, six assemblies, 2e-3", 2e-3, VALIDATION / "assemblies" / "daytona-3d"),
                ("settled until at rest, six assemblies, 2e-3", 2e-3,
                 VALIDATION / "speed" / "daytona-3d-settle-rest-i2e-3"))
SETTLE_TAGS = ("protocol", "settle to rest")
# the time-step lever alone, on one sample (workflows/speed/daytona-3d-shear-step-0224-i2e-3.toml): table 7.2's
# samples, only their shear at 0.224 of the critical step instead of 0.2
STEP_GRIDS = (("table 7.2, 2e-3", 2e-3, VALIDATION / "table7_2"),
              ("the shear at 0.224 of the critical step, 2e-3", 2e-3,
               VALIDATION / "speed" / "daytona-3d-shear-step-0224-i2e-3"))
STEP_TAGS = ("step 0.2", "shear step 0.224")
STAGES = VALIDATION / "speed" / "stages.csv"
PAIRED = "daytona-3d-200kPa-a1"  # the test run at either speed on one machine
# the stages tables: marker -> (stages file, the paired test's two speeds, the campaign folders whose complete
# Daytona runs --collect reads). The first: table 7.2's test at 4e-3 and at 8e-3 on one machine, sessions apart;
# the second: table 7.2's grids at 8e-3 (run again from clean folders) and at 2e-3, one machine, one session
STAGE_TABLES = {
    "speed-stages": (STAGES, 4e-3, 8e-3, (REPO / "odec-campaigns" / "speed" / "table7_2-i4e-3",
                                          REPO / "odec-campaigns" / "speed" / "daytona-3d-i8e-3")),
    "speed-stages-now": (VALIDATION / "speed" / "stages-2e-3.csv", 8e-3, 2e-3,
                         (REPO / "odec-campaigns" / "table7_2",))}


def _label(label):
    """table 7.2's label of a run (the size study's labels name the grain count: daytona-3d-800g-150kPa-a1)."""
    return label.replace(f"-{GRAINS}g-", "-")


def _grid(folder, material, grains=GRAINS):
    """The grid's angles.csv row and its runs of ``grains`` grains of ``material``, or None when it has not run."""
    grid = committed_grid(folder, material, grains)
    if grid is None:
        return None
    row, runs = grid
    runs["label"] = runs["label"].map(_label)
    return row, runs.set_index("label")


def _grid_rows(entries, grid_minutes=False):
    """A header and one row per (material, grid name, inertial number, grid from `_grid` or None) of ``entries``,
    as a list of lines; with ``grid_minutes`` a last column, the grid's LIGGGHTS time over `CORES` (min)."""
    columns = 13 + grid_minutes
    lines = ["| material | grid | inertial number | tests | φ peak (°, mean ± 95 % CI) | per assembly (°) | φ residual (°) "
             "| peaks not reached | void ratio consolidated | lowest dz (mm) | final dz (mm) | σ off its target (%) "
             "| LIGGGHTS s per test |" + (" grid on 2 cores (min) |" if grid_minutes else ""),
             "|" + " --- |" * columns]
    for material, name, inertial, grid in entries:
        if grid is None:
            lines.append(f"| {material} | {name} | {inertial:g} | not run yet |" + " |" * (columns - 4))
            continue
        row, runs = grid
        minutes = f" {runs['liggghts_seconds'].sum() / CORES / 60:.1f} |" if grid_minutes else ""
        lines.append(f"| {material} | {name} | {inertial:g} | {grid_cells(row, runs)} |" + minutes)
    return lines


def grid_table():
    """Every material's grids side by side, as a list of lines."""
    return _grid_rows(((material, name, inertial, _grid(folder, material))
                       for material, grids in GRIDS.items() for name, inertial, folder in grids), grid_minutes=True)


def runs_table(material):
    """Test by test: the peak of each grid of ``material``, and each grid at another speed against the test at
    4e-3 on the same sample (`PAIRED_WITH`), as a list of lines."""
    grids = [(name, inertial, _grid(folder, material)) for name, inertial, folder in GRIDS[material]]
    done = [(name, grid) for name, _, grid in grids if grid is not None]
    pair_name, _, pair = grids[PAIRED_WITH[material]]
    others = [(name, grid) for name, inertial, grid in grids if inertial != PREPARATION_INERTIAL_NUMBER and grid is not None]
    lines = ["| test | " + " | ".join(f"τ peak (kPa), {name}" for name, _ in done)
             + "".join(f" | {name} / {pair_name}" for name, _ in others)
             + f" | peak at (mm), {pair_name} / " + " / ".join(name for name, _ in others)
             + "".join(f" | peak reached, {name}" for name, _ in others)
             + " | void ratio consolidated, " + " / ".join(name for name, _ in done) + " |",
             "| --- | " + " | ".join("---" for _ in done) + " | ---" * (2 * len(others) + 2) + " |"]
    for label in grids[0][2][1].index:
        def cell(grid, column, form):
            return form.format(grid[1].loc[label, column]) if label in grid[1].index else "-"

        base = pair[1].loc[label]
        row = [cell(grid, "tau_peak_kpa", "{:.1f}") for _, grid in done]
        row += [f"{grid[1].loc[label, 'tau_peak_kpa'] / base.tau_peak_kpa:.3f}" if label in grid[1].index else "-"
                for _, grid in others]
        row.append(" / ".join([f"{base.displacement_at_peak_mm:.2f}"]
                              + [cell(grid, "displacement_at_peak_mm", "{:.2f}") for _, grid in others]))
        row += [reached_cell(grid[1].loc[label]) if label in grid[1].index else "-" for _, grid in others]
        row.append(" / ".join(cell(grid, "void_ratio_consolidated", "{:.4f}") for _, grid in done))
        lines.append(f"| {label} | " + " | ".join(row) + " |")
    return lines


def _speed(inertial):
    """An inertial number as the page writes it: 0.002 -> "2e-3"."""
    mantissa, exponent = f"{inertial:.0e}".split("e")
    return f"{mantissa}e{int(exponent)}"


def difference_line(before, after, tags, same_samples):
    """The difference of two grids' φ peak (``after`` minus ``before``, their `_grid` values) over their complete
    assemblies, with its 95 % interval, as one line: paired assembly by assembly when the grids shear the same
    samples (``same_samples``), else the difference of the means (Welch)."""
    from scipy import stats

    stresses = sorted(set(before[1]["sigma_kpa"]) | set(after[1]["sigma_kpa"]))
    a, b = ({k: phi for k, (phi, _) in assembly_angles(grid[1], stresses).items()} for grid in (before, after))
    if same_samples:
        common = sorted(a.keys() & b.keys())
        if len(common) < 2:
            return f"φ peak, {tags[1]} - {tags[0]}: fewer than two assemblies done in both."
        test = stats.ttest_rel([b[k] for k in common], [a[k] for k in common])
        how = f"paired over the {len(common)} assemblies' samples, p = {test.pvalue:.2f}"
        mean = sum(b[k] - a[k] for k in common) / len(common)
    else:
        if len(a) < 2 or len(b) < 2:
            return f"φ peak, {tags[1]} - {tags[0]}: fewer than two assemblies done in one grid."
        test = stats.ttest_ind(list(b.values()), list(a.values()), equal_var=False)
        how = f"difference of the means of {len(b)} and {len(a)} assemblies, Welch, {test.df:.1f} degrees of " \
              f"freedom, p = {test.pvalue:.2f}"
        mean = sum(b.values()) / len(b) - sum(a.values()) / len(a)
    interval = test.confidence_interval(0.95)
    return (f"φ peak, {tags[1]} - {tags[0]}: {mean:+.1f} ± {(interval.high - interval.low) / 2:.1f} degrees "
            f"(95 % interval; {how}).")


def paired_table(grids, materials, grains, tags=None, difference=None):
    """Two grids of ``grains`` grains side by side for each of ``materials``, then test by test (the faster grid's
    test against the slower one's on the same sample), as a list of lines. ``grids`` is ((name, inertial number,
    folder) of the grid at the preparation's speed, the same of the grid at another speed); ``tags`` names the two
    in the test-by-test columns (default: their inertial numbers). ``difference`` ("paired": the same samples,
    "welch": other samples) adds the line of `difference_line` per material."""
    found = {(material, name): _grid(folder, material, grains)
             for material in materials for name, _, folder in grids}
    lines = _grid_rows((material, name, inertial, found[material, name])
                       for material in materials for name, inertial, _ in grids)
    (slow_name, slow_i, _), (fast_name, fast_i, _) = grids
    slow_i, fast_i = tags or (_speed(slow_i), _speed(fast_i))
    lines += ["", f"| test | τ peak (kPa), {slow_name} | τ peak (kPa), {fast_name} | {fast_i} / {slow_i} "
                  f"| peak at (mm), {slow_i} / {fast_i} | peak reached, {slow_i} | peak reached, {fast_i} "
                  f"| void ratio consolidated, {slow_i} / {fast_i} |",
              "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for material in materials:
        slow, fast = found[material, slow_name], found[material, fast_name]
        if slow is None or fast is None:
            continue
        for label, run in fast[1].iterrows():
            base = slow[1].loc[label]
            lines.append(f"| {label} | {base.tau_peak_kpa:.1f} | {run.tau_peak_kpa:.1f} | "
                         f"{run.tau_peak_kpa / base.tau_peak_kpa:.3f} | "
                         f"{base.displacement_at_peak_mm:.2f} / {run.displacement_at_peak_mm:.2f} | "
                         f"{reached_cell(base)} | {reached_cell(run)} | "
                         f"{base.void_ratio_consolidated:.4f} / {run.void_ratio_consolidated:.4f} |")
    for material in materials if difference else ():
        slow, fast = found[material, slow_name], found[material, fast_name]
        if slow is not None and fast is not None:
            lines += ["", difference_line(slow, fast, (slow_i, fast_i), difference == "paired")]
    return lines


def collect():
    """Each stages file of `STAGE_TABLES` from the logs of the complete Daytona runs of its campaign folders on this
    machine; a file whose folders hold no such run is left as it is."""
    import json

    from odec.liggghts.parsers import parse_stage_costs

    sources = [(path, folders) for path, _, _, folders in STAGE_TABLES.values()]
    sources += [(path, (folder,)) for _, path, folder in LEVER_STAGES.values()]
    written = 0
    for path, folders in sources:
        rows = []
        for campaign in folders:
            for run, record in complete_clump_runs(campaign):  # not table 7.2's spheres
                inertial = json.loads((run / "parameters.json").read_text())["settings"]["inertial_number"]
                for stage in parse_stage_costs((run / "log.liggghts").read_text()).itertuples():
                    rows.append({"inertial_number": inertial, "run": run.name, "label": record["campaign_label"],
                                 "stage": stage.stage, "steps": stage.steps, "seconds": stage.seconds,
                                 "atom_steps": stage.atom_steps})
        if rows:
            pd.DataFrame(rows).to_csv(path, index=False, float_format="%.4f")
            print(f"wrote {path.relative_to(REPO)}: {len(rows)} stages")
            written += 1
    if not written:
        raise SystemExit("no complete Daytona run in " + ", ".join(
            str(folder.relative_to(REPO)) for _, folders in sources for folder in folders))


def lever_stage_table(tag, path):
    """Mean steps and LIGGGHTS seconds per stage of a test of table 7.2's Daytona grid at 2e-3 (``stages-2e-3.csv``)
    and of a lever's grid (its stages file ``path``, its grid ``tag``, `LEVER_STAGES`), and their ratio, as a list
    of lines."""
    lines = [f"| stage | steps, table 7.2 | steps, {tag} | {tag} / table 7.2 | s, table 7.2 | s, {tag} |",
             "| --- | --- | --- | --- | --- | --- |"]
    if not path.exists():
        return lines + ["| not measured yet | | | | | |"]
    before = pd.read_csv(VALIDATION / "speed" / "stages-2e-3.csv")
    before = before[before["inertial_number"] == 2e-3]
    after = pd.read_csv(path)
    means = [table[table["stage"] != "insert"].groupby("stage", sort=False)[["steps", "seconds"]].mean()
             for table in (before, after)]
    for stage in list(means[0].index) + ["in all"]:
        b, a = (m.sum() if stage == "in all" else m.loc[stage] for m in means)
        lines.append(f"| {stage} | {b.steps:,.0f} | {a.steps:,.0f} | {a.steps / b.steps:.3f} | {b.seconds:.0f} "
                     f"| {a.seconds:.0f} |")
    return lines + [f"| (tests) | {before['run'].nunique()} | {after['run'].nunique()} | | | |"]


def stage_table(path, slow_inertial, fast_inertial):
    """Steps and seconds per stage of the same test (daytona-3d-200kPa-a1) at either speed, and the grid's means
    at ``fast_inertial``, from the stages file ``path``, as a list of lines."""
    a, b = _speed(slow_inertial), _speed(fast_inertial)
    lines = [f"| stage | steps at {a} | steps at {b} | s at {a} | s at {b} | sub-sphere-steps / s at {a} "
             f"| at {b} | steps at {b}, mean of the grid |",
             "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    if not path.exists():
        return lines + ["| not measured yet | | | | | | | |"]
    table = pd.read_csv(path)
    paired = table[table["label"] == PAIRED]
    slow, fast = (paired[paired["inertial_number"] == i].set_index("stage") for i in (slow_inertial, fast_inertial))
    grid = table[table["inertial_number"] == fast_inertial]
    means = grid.groupby("stage", sort=False)["steps"].mean()
    tests = grid["run"].nunique()
    for stage in [s for s in slow.index if s != "insert"] + ["in all"]:
        if stage == "in all":
            s, f = slow.drop("insert").sum(), fast.drop("insert").sum()
            mean = grid.groupby("run")["steps"].sum().mean()
        else:
            s, f, mean = slow.loc[stage], fast.loc[stage], means[stage]
        rates = ["", ""] if stage == "in all" else [f"{row.atom_steps / row.seconds:.2g}" for row in (s, f)]
        lines.append(f"| {stage} | {s.steps:,.0f} | {f.steps:,.0f} | {s.seconds:.0f} | {f.seconds:.0f} | "
                     f"{rates[0]} | {rates[1]} | {mean:,.0f} |")
    return lines + [f"| (tests) | 1 | 1 | | | | | {tests} |"]


def page_text():
    """The page with its tables rewritten from the committed files."""
    text = PAGE.read_text()
    text = replace_marked(PAGE, text, "speed", grid_table())
    for material in GRIDS:
        text = replace_marked(PAGE, text, f"speed-{material}", runs_table(material))
    text = replace_marked(PAGE, text, "speed-size", paired_table(SIZE_GRIDS, ["daytona"], SIZE_GRAINS))
    text = replace_marked(PAGE, text, "speed-2d", paired_table(GRIDS_2D, ["daytona", "discs"], GRAINS_2D))
    for marker, (path, slow, fast, _) in STAGE_TABLES.items():
        text = replace_marked(PAGE, text, marker, stage_table(path, slow, fast))
    text = replace_marked(PAGE, text, "speed-levers", paired_table(LEVERS_GRIDS, ["daytona"], GRAINS, LEVERS_TAGS))
    for marker, (tag, path, _) in LEVER_STAGES.items():
        text = replace_marked(PAGE, text, marker, lever_stage_table(tag, path))
    text = replace_marked(PAGE, text, "speed-walls",
                          paired_table(WALLS_GRIDS, ["daytona"], GRAINS, WALLS_TAGS, difference="welch"))
    text = replace_marked(PAGE, text, "speed-walls-spheres",
                          paired_table(WALLS_SPHERES_GRIDS, ["spheres"], GRAINS, WALLS_TAGS, difference="welch"))
    text = replace_marked(PAGE, text, "speed-settle",
                          paired_table(SETTLE_GRIDS, ["daytona"], GRAINS, SETTLE_TAGS, difference="welch"))
    return replace_marked(PAGE, text, "speed-shear-step",
                          paired_table(STEP_GRIDS, ["daytona"], GRAINS, STEP_TAGS, difference="paired"))


def main():
    rewrite_page(__doc__.splitlines()[0], PAGE, page_text, collect)


if __name__ == "__main__":
    main()
