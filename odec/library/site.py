"""``odec library site``: the library as a static web site (the online library the dissertation promised).

Plain HTML, PNG and CSV files; no server, no external resources, so any static host (or a file:// URL) serves it.
Every page carries a few lines of script that count its images and how many failed to load (``data-images`` and
``data-images-failed`` on ``<body>``), which the headless-browser test reads.
"""

import html
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np

from ..atomic import save_figure_atomic, write_text_atomic
from ..clumps.report import plot_spheres
from .assembly import slug
from .export import TABLES, library_tables, multisphere_text, write_tables
from ..figures import plain_log_ticks, plain_text

GALLERY_GRAINS = 24

_STYLE = """
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 70em; color: #222; }
table { border-collapse: collapse; margin: 1em 0; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: left; }
th { background: #f3f3f3; }
.gallery img { width: 160px; height: 160px; object-fit: contain; border: 1px solid #ddd; margin: 4px; }
figure { display: inline-block; margin: 0.5em; text-align: center; }
"""

_CHECK_IMAGES = """<script>
window.addEventListener('load', function () {
  var images = document.images, failed = 0;
  for (var i = 0; i < images.length; i++) {
    if (!images[i].complete || images[i].naturalWidth === 0) { failed++; }
  }
  document.body.setAttribute('data-images', String(images.length));
  document.body.setAttribute('data-images-failed', String(failed));
});
</script>"""


def _page(title, body):
    return (f"<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{html.escape(title)}</title>"
            f"<style>{_STYLE}</style></head>\n<body>\n{body}\n{_CHECK_IMAGES}\n</body></html>\n")


def _table(header, rows):
    head = "".join(f"<th>{html.escape(str(h))}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{cell}</td>" for cell in row) + "</tr>\n" for row in rows)
    return f"<table><tr>{head}</tr>\n{body}</table>"


def _fmt(value, digits=4):
    if value is None or (isinstance(value, float) and not np.isfinite(value)):
        return "-"
    if isinstance(value, float):
        return f"{value:.{digits}g}"
    return html.escape(str(value))


def page_name(sample_row):
    """The file stem of a sample's page in the static site: ``sample-ID-SLUG``.

    Parameters
    ----------
    sample_row : dict
        With ``id`` and ``name``.

    Returns
    -------
    str

    Examples
    --------
    >>> page_name({"id": 3, "name": "Daytona Beach"})
    'sample-3-daytona-beach'
    """
    return f"sample-{sample_row['id']}-{slug(sample_row['name'])}"


@plain_text
def _gradation_plot(sample_row, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(4.5, 3.2))
    d10, d50, cu = sample_row["d10_mm"], sample_row["d50_mm"], sample_row["cu"]
    points = [(d10, 10), (d50, 50)] + ([(cu * d10, 60)] if cu and d10 else [])
    points = sorted((d, p) for d, p in points if d)
    if points:
        sizes, finer = zip(*points)
        ax.semilogx(sizes, finer, "o-", color="C0", label=f"D10, D50, D60 = Cu D10 ({sample_row['source']})")
        plain_log_ticks(ax.xaxis)
        ax.legend(fontsize=7, loc="lower right")
    else:
        ax.text(0.5, 0.5, "no gradation recorded", ha="center", transform=ax.transAxes)
    ax.set_xlabel("grain size (mm)")
    ax.set_ylabel("percent finer by mass")
    ax.set_ylim(0, 100)
    ax.set_title(sample_row["name"], fontsize=9)
    save_figure_atomic(fig, path, dpi=90)


@plain_text
def _descriptor_plot(sample_row, table, facts, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    columns = [c for c in ("aspect_ratio", "elongation_h2", "triangularity_h3", "squareness_h4", "flatness",
                           "elongation", "wadell_sphericity") if table is not None and c in table]
    if columns:
        fig, axes = plt.subplots(1, len(columns), figsize=(2.6 * len(columns), 2.6), squeeze=False)
        for ax, column in zip(axes[0], columns):
            values = table[column].dropna().to_numpy(dtype=float)
            ax.hist(values, bins=max(5, min(20, len(values) // 3)), color="C1")
            ax.set_title(f"{column} (n = {len(values)})", fontsize=8)
    else:
        means = [(f["quantity"][5:], f["value"], f["source"]) for f in facts if f["quantity"].startswith("mean_")]
        fig, ax = plt.subplots(figsize=(5, 2.8))
        if means:
            labels = [f"{q}\n({s})" for q, _, s in means]
            ax.bar(range(len(means)), [v for _, v, _ in means], color="C2")
            ax.set_xticks(range(len(means)), labels, fontsize=6, rotation=30, ha="right")
            ax.set_title("published sample means (no grains in the library)", fontsize=8)
        else:
            ax.text(0.5, 0.5, "no descriptors recorded", ha="center", transform=ax.transAxes)
            ax.set_axis_off()
    save_figure_atomic(fig, path, dpi=90)


@plain_text
def _grain_picture(mask, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    picture = mask if mask.ndim == 2 else mask.max(axis=0)
    fig, ax = plt.subplots(figsize=(2, 2))
    ax.imshow(picture, cmap="Greys", interpolation="nearest")
    ax.set_axis_off()
    save_figure_atomic(fig, path, dpi=80)


@plain_text
def _clump_picture(clump, path):
    """Discs as circles in their plane; a 3D clump as its spheres seen along x, y and z."""
    spheres = clump["spheres"]
    plot_spheres(spheres[:, :3], spheres[:, 3], path, views=((0, 2),) if clump["dimension"] == 2 else
                 ((1, 2), (0, 2), (0, 1)))


def write_site(library, out_dir, *, progress=None):
    """Write the static site of every sample into ``out_dir``: an index and one page per sample, with pictures.

    ``out_dir`` is a folder the site owns: it is built beside it and replaces it as a whole.

    Parameters
    ----------
    library : ShapeLibrary
    out_dir : str or path
    progress : callable, optional
        Called with a message per sample.

    Returns
    -------
    path
        ``out_dir``.
    """
    out = Path(out_dir)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".tmp", dir=out.parent))
    try:
        _write_site(library, tmp, progress)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    tmp.chmod(0o755)  # mkdtemp makes it private
    if out.exists():
        shutil.rmtree(out)
    os.replace(tmp, out)
    return out


def _write_site(library, tmp, progress):
    (tmp / "samples").mkdir(parents=True)
    write_tables(library_tables(library), tmp / "downloads")
    samples = library.samples()
    index_rows = []
    for k, row in enumerate(samples, start=1):
        name = page_name(row)
        folder = tmp / "samples" / name
        folder.mkdir()
        index_rows.append((f"<a href=\"samples/{name}.html\">{html.escape(row['name'])}</a>",
                           _fmt(row["location"]), _fmt(row["d50_mm"]), _fmt(row["cu"]), _fmt(row["sample_size"]),
                           str(row["grains"]), str(row["clumps_2d"]), str(row["clumps_3d"])))
        (tmp / "samples" / f"{name}.html").write_text(_sample_page(library, row, folder, name))
        if progress is not None:
            progress(k, len(samples), row["name"])
    body = ("<h1>odec particle shape library</h1>\n<p>Sands, their grains, shape descriptors and ODEC clumps. "
            "Built-in rows come from N. Das's dissertation (tables 3.1, 5.2-5.4, 7.4-7.8); each number names its "
            "table on the sample's page.</p>\n"
            + _table(("sample", "location", "D50 (mm)", "Cu", "sample size", "grains", "2D clumps", "3D clumps"),
                     index_rows)
            + "\n<h2>Downloads</h2>\n<ul>"
            + "".join(f"<li><a href=\"downloads/{t}.csv\">{t}.csv</a></li>" for t in
                      TABLES)
            + "</ul>")
    (tmp / "index.html").write_text(_page("odec particle shape library", body))


def _sample_page(library, row, folder, name):
    sid = row["id"]
    rel = f"{name}/"
    _gradation_plot(row, folder / "gradation.png")
    facts = library.facts(sid)
    sets = library.descriptor_sets(sid)
    table = library.descriptor_table(sid, sets[0]) if sets else None
    _descriptor_plot(row, table, facts, folder / "descriptors.png")
    write_tables(library_tables(library, row["name"]), folder / "downloads")
    parts = [f"<p><a href=\"../index.html\">all samples</a></p><h1>{html.escape(row['name'])}</h1>",
             _table(("location", "origin", "D50 (mm)", "D10 (mm)", "Cu", "sample size", "source"),
                    [(_fmt(row["location"]), _fmt(row["origin_type"]), _fmt(row["d50_mm"]), _fmt(row["d10_mm"]),
                      _fmt(row["cu"]), _fmt(row["sample_size"]), _fmt(row["source"]))]),
             "<h2>Gradation</h2>", f"<img src=\"{rel}gradation.png\" alt=\"gradation of {html.escape(row['name'])}\">",
             "<h2>Shape descriptors</h2>", f"<img src=\"{rel}descriptors.png\" alt=\"descriptor distributions\">"]
    if facts:
        parts.append("<h3>Published values</h3>" + _table(("quantity", "value", "source"), [
            (_fmt(f["quantity"]), _fmt(f["value"], 6), _fmt(f["source"])) for f in facts]))
    grains = library.grains(sid)
    if grains:
        parts.append(f"<h2>Grains ({len(grains)}; the first {min(len(grains), GALLERY_GRAINS)} shown)</h2>"
                     "<div class=\"gallery\">")
        for g in grains[:GALLERY_GRAINS]:
            _grain_picture(library.grain_mask(g["id"]), folder / f"grain-{g['id']}.png")
            parts.append(f"<figure><img src=\"{rel}grain-{g['id']}.png\" alt=\"grain {g['id']}\"><figcaption>"
                         f"grain {g['id']}, {g['dimension']}D, {_fmt(g['equivalent_diameter_mm'])} mm<br>"
                         f"{html.escape(g['source_file'])}</figcaption></figure>")
        parts.append("</div>")
    clumps = library.clumps(sid)
    if clumps:
        parts.append(f"<h2>Clumps ({len(clumps)})</h2><div class=\"gallery\">")
        counters = {2: 0, 3: 0}
        for c in clumps:
            counters[c["dimension"]] += 1
            index = counters[c["dimension"]]
            stem = f"clump-{c['dimension']}d-{index}"
            _clump_picture(c, folder / f"{stem}.png")
            write_text_atomic(folder / f"{stem}.multisphere", multisphere_text(row, c))
            word = "discs" if c["dimension"] == 2 else "spheres"
            coverage = c["coverage_achieved"] if c["coverage_achieved"] is not None else c["coverage_target"]
            parts.append(f"<figure><img src=\"{rel}{stem}.png\" alt=\"{stem}\"><figcaption>{c['dimension']}D "
                         f"clump {index}: {c['n_spheres']} {word}, coverage {_fmt(coverage, 3)}<br>"
                         f"{html.escape(c['source'])}<br><a href=\"{rel}{stem}.multisphere\">multisphere file"
                         f"</a></figcaption></figure>")
        parts.append("</div>")
    parts.append("<h2>Downloads</h2><ul>" + "".join(
        f"<li><a href=\"{rel}downloads/{t}.csv\">{t}.csv</a></li>" for t in
        TABLES) + "</ul>")
    return _page(f"{row['name']} - odec particle shape library", "\n".join(parts))
