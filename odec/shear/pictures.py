"""Pictures of a finished shear run, from its dumps: ParaView-ready VTK files of the grains in each saved state and
a PNG of the sample after shearing, grains coloured by how far they moved along the shear, so the band shows.

VTK files are written by meshio (the maintained Python reader/writer of mesh formats) as VTU point clouds: one
point per sphere with its ``radius``, ``grain_id``, ``displacement`` (m, since the consolidated state) and
``velocity`` (m/s). In ParaView: open ``states.pvd``, then Glyph (sphere, scale by ``radius``, factor 2).
"""

import json
from pathlib import Path

import numpy as np

from ..atomic import replacing_file, save_figure_atomic, write_text_atomic
from ..errors import ParseError
from ..figures import plain_text
from ..liggghts.parsers import parse_dump_custom, parse_fix_print
from .analysis import grain_ids

STATES = ("consolidated", "final")


def _frame(run_dir, state):
    frames = parse_dump_custom(Path(run_dir) / f"{state}.dump")
    if len(frames) != 1:
        raise ParseError(f"{Path(run_dir) / f'{state}.dump'} holds {len(frames)} frames, not 1")
    return frames[0].data.sort_values("id").reset_index(drop=True)


def sphere_displacements(before, after):
    """Displacement of every sphere of ``after`` since ``before``, matched by atom id.

    Parameters
    ----------
    before, after : DataFrame
        Dump frames' data with ``id``, ``x``, ``y``, ``z`` (m).

    Returns
    -------
    (n, 3) ndarray
        In ``after``'s row order (m).

    Raises
    ------
    ParseError
        When a sphere of ``after`` is not in ``before``.

    Examples
    --------
    >>> import pandas as pd
    >>> before = pd.DataFrame({"id": [1, 2], "x": [0.0, 1.0], "y": [0.0, 0.0], "z": [0.0, 0.0]})
    >>> after = pd.DataFrame({"id": [2, 1], "x": [1.5, 0.0], "y": [0.0, 0.0], "z": [0.0, 0.1]})
    >>> sphere_displacements(before, after).tolist()
    [[0.5, 0.0, 0.0], [0.0, 0.0, 0.1]]
    """
    start = before.set_index("id")[["x", "y", "z"]]
    end = after.set_index("id")[["x", "y", "z"]]
    missing = end.index.difference(start.index)
    if len(missing):
        raise ParseError(f"{len(missing)} spheres of the final state are not in the consolidated one")
    return (end.to_numpy() - start.loc[end.index].to_numpy())


def grain_mean(values, grains):
    """Mean of ``values`` (one row per sphere) over each sphere's grain, returned per sphere.

    Parameters
    ----------
    values : (n,) or (n, k) ndarray
    grains : (n,) ndarray of int
        Each sphere's grain (LIGGGHTS' ``mol``).

    Returns
    -------
    ndarray
        Shaped like ``values``.

    Examples
    --------
    >>> import numpy as np
    >>> grain_mean(np.array([1.0, 3.0, 10.0]), np.array([7, 7, 9])).tolist()
    [2.0, 2.0, 10.0]
    """
    values = np.asarray(values, dtype=float)
    _, inverse = np.unique(grains, return_inverse=True)
    counts = np.bincount(inverse)
    sums = np.zeros((counts.size,) + values.shape[1:])
    np.add.at(sums, inverse, values)
    return (sums / counts.reshape((-1,) + (1,) * (values.ndim - 1)))[inverse]


def write_state_vtk(atoms, displacement, path):
    """One state as a VTU point cloud (meshio): sphere centres with radius, grain id, displacement and velocity.

    Parameters
    ----------
    atoms : DataFrame
        A dump frame's data.
    displacement : (n, 3) ndarray
        Since consolidation (m).
    path : str or path

    Returns
    -------
    path
    """
    import meshio

    points = atoms[["x", "y", "z"]].to_numpy(dtype=float)
    data = {"radius": atoms["radius"].to_numpy(dtype=float),
            "grain_id": grain_ids(atoms).astype(np.int64),
            "displacement": np.asarray(displacement, dtype=float)}
    if {"vx", "vy", "vz"} <= set(atoms.columns):
        data["velocity"] = atoms[["vx", "vy", "vz"]].to_numpy(dtype=float)
    mesh = meshio.Mesh(points, [("vertex", np.arange(len(points)).reshape(-1, 1))], point_data=data)
    with replacing_file(path, suffix=".tmp.vtu") as tmp:
        meshio.write(tmp, mesh, file_format="vtu")
    return Path(path)


def _collection(paths):
    """A ParaView collection (.pvd) of the states in order: open it to step through them."""
    rows = "".join(f'    <DataSet timestep="{k}" part="0" file="{p.name}"/>\n' for k, p in enumerate(paths))
    return ('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n  <Collection>\n' + rows
            + "  </Collection>\n</VTKFile>\n")


@plain_text
def plot_sample(atoms, displacement_x_m, path, *, length_m, zbot_m, ztop_m, shear_m, two_d, title=""):
    """Side view (x-z) of the sample, each sphere drawn as its cut circle, coloured by its grain's displacement along
    the shear (mm); a PNG.

    In 3D the view is a slice one median grain thick about y = 0; in 2D it shows every sphere.

    Parameters
    ----------
    atoms : DataFrame
        A dump frame's data (m).
    displacement_x_m : (n,) ndarray
        Each sphere's grain's displacement along the shear (m).
    path : str or path
    length_m, zbot_m, ztop_m : float
        The box's length, bottom and the platen's height (m).
    shear_m : float
        How far the upper half moved (m).
    two_d : bool
    title : str, optional

    Returns
    -------
    path
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Circle

    x, y, z = (atoms[c].to_numpy(dtype=float) for c in ("x", "y", "z"))
    r = atoms["radius"].to_numpy(dtype=float)
    half = np.inf if two_d else float(np.median(r))  # a slab of thickness one median sphere diameter
    keep = np.abs(y) < np.minimum(r, half)
    cut = np.sqrt(np.maximum(r[keep] ** 2 - (0.0 if two_d else 1.0) * y[keep] ** 2, 0.0))
    patches = [Circle((xi * 1e3, zi * 1e3), ri * 1e3) for xi, zi, ri in zip(x[keep], z[keep], cut)]
    fig, ax = plt.subplots(figsize=(7.5, 4.2))
    collection = PatchCollection(patches, cmap="viridis", linewidths=0)
    values = np.asarray(displacement_x_m)[keep] * 1e3
    collection.set_array(values)
    collection.set_clim(0.0, max(shear_m * 1e3, float(values.max()) if values.size else 1.0))
    ax.add_collection(collection)
    lx = length_m * 1e3 / 2
    ax.plot([-lx, -lx, lx, lx], [0, zbot_m * 1e3, zbot_m * 1e3, 0], "k-", lw=1)
    ax.plot([-lx + shear_m * 1e3] * 2 + [lx + shear_m * 1e3] * 2, [0, ztop_m * 1e3, ztop_m * 1e3, 0], "k-", lw=1)
    ax.axhline(0.0, color="0.5", lw=0.6, ls="--")
    ax.set_aspect("equal")
    ax.set(xlim=(-lx - 0.05 * lx, lx + shear_m * 1e3 + 0.05 * lx), ylim=(zbot_m * 1e3 * 1.05, ztop_m * 1e3 * 1.1),
           xlabel="x, along the shear (mm)", ylabel="z (mm)",
           title=title or ("the layer after shearing" if two_d else "slice y = 0 after shearing"))
    fig.colorbar(collection, ax=ax, label="grain displacement along the shear (mm)", shrink=0.8)
    return save_figure_atomic(fig, path)


def write_sample_views(run_dir, *, title=""):
    """Write ``consolidated.vtu``, ``final.vtu``, ``states.pvd`` and ``sample.png`` into a finished run folder.

    Reads only the run's own files (``parameters.json``, ``shear.txt``, the dumps).

    Parameters
    ----------
    run_dir : path
    title : str, optional
        Of the picture.

    Returns
    -------
    dict of str to path
    """
    run_dir = Path(run_dir)
    params = json.loads((run_dir / "parameters.json").read_text())
    v = params["liggghts_variables"]
    before, after = _frame(run_dir, "consolidated"), _frame(run_dir, "final")
    moved = sphere_displacements(before, after)
    paths = [write_state_vtk(before, np.zeros((len(before), 3)), run_dir / "consolidated.vtu"),
             write_state_vtk(after, moved, run_dir / "final.vtu")]
    paths.append(write_text_atomic(run_dir / "states.pvd", _collection(paths)))
    history = parse_fix_print(run_dir / "shear.txt")
    grain_dx = grain_mean(moved[:, 0], grain_ids(after))
    paths.append(plot_sample(after, grain_dx, run_dir / "sample.png", length_m=v["L"], zbot_m=v["zbot"],
                             ztop_m=float(history["zplaten_m"].iloc[-1]), shear_m=float(history["disp_m"].iloc[-1]),
                             two_d=params["settings"].get("dimension", 3) == 2, title=title))
    return paths


def has_sample_views(run_dir):
    """Whether a run folder already holds its sample views (`write_sample_views`).

    Parameters
    ----------
    run_dir : path

    Returns
    -------
    bool
    """
    run_dir = Path(run_dir)
    return all((run_dir / name).exists() for name in ("consolidated.vtu", "final.vtu", "states.pvd", "sample.png"))
