"""From a run's outputs to shear-test results: stress histories, peak and residual strength, packing state,
and Mohr-Coulomb friction envelopes. Pure computation on parsed data; nothing here runs or writes."""

import math
from dataclasses import asdict, dataclass

import numpy as np
import pandas as pd

from ..errors import InputError, ParseError
from .settings import VOID_RATIO_TOLERANCE

RESIDUAL_FRACTION = 0.2  # residual strength: mean over the last 20 % of the shear displacement
# A peak is reached when the (smoothed) maximum is followed by a drop of PEAK_DROP of itself within the rest of
# the test and lies at least PEAK_MARGIN of the shear path before its end, or when the stress has settled: over
# the last PLATEAU_FRACTION of the path its fitted trend changes by less than PLATEAU_TOLERANCE of the maximum.
SMOOTHING_FRACTION = 0.05
PEAK_DROP = 0.03
PEAK_MARGIN = 0.1
PLATEAU_FRACTION = 0.25
PLATEAU_TOLERANCE = 0.02
# A test enters an envelope only if its consolidation met its criteria and the normal stress measured while it
# sheared (mean) is within this fraction of its target.
SIGMA_TOLERANCE = 0.02


def shear_history(raw, *, length_m, width_m, area_shrinks=True):
    """A raw ``fix print`` shear history (SI) as the test's history table.

    Parameters
    ----------
    raw : pandas.DataFrame
        Columns ``disp_m``, ``zplaten_m``, ``fz_platen_n``, ``fx_lower_n`` (and ``step``), as
        `odec.liggghts.parsers.parse_fix_print` reads them.
    length_m, width_m : float
        Box length along the shear and width (m).
    area_shrinks : bool, optional
        Stresses over the current shear-plane area W (L - d) (True) or the nominal L W (a constant-force test).

    Returns
    -------
    pandas.DataFrame
        ``step``, ``shear_displacement_mm`` (mm, from the first row), ``shear_stress_kpa`` (force on the lower
        half, flange included, over the area, kPa), ``normal_stress_kpa`` (platen force over the same area, kPa),
        ``dz_mm`` (platen height change since shearing began, mm; positive is dilation).

    Raises
    ------
    ParseError
        When a column is missing or the history has fewer than two rows.

    Examples
    --------
    >>> import pandas as pd
    >>> raw = pd.DataFrame({"disp_m": [0.0, 1e-4], "zplaten_m": [2e-3, 2.01e-3], "fz_platen_n": [1.6, 1.6],
    ...                     "fx_lower_n": [0.0, 1.0]})
    >>> shear_history(raw, length_m=4e-3, width_m=4e-3, area_shrinks=False).round(3).to_dict("records")[1]
    {'step': 1, 'shear_displacement_mm': 0.1, 'shear_stress_kpa': 62.5, 'normal_stress_kpa': 100.0, 'dz_mm': 0.01}
    """
    required = ("disp_m", "zplaten_m", "fz_platen_n", "fx_lower_n")
    missing = [c for c in required if c not in raw]
    if missing:
        raise ParseError(f"shear history lacks columns {missing}")
    if len(raw) < 2:
        raise ParseError("shear history has fewer than two rows")
    d = raw["disp_m"].to_numpy()
    area = width_m * (length_m - (d if area_shrinks else 0.0 * d))
    return pd.DataFrame({
        "step": raw["step"].to_numpy() if "step" in raw else np.arange(len(raw)),
        "shear_displacement_mm": (d - d[0]) * 1e3,
        "shear_stress_kpa": raw["fx_lower_n"].to_numpy() / area * 1e-3,
        "normal_stress_kpa": raw["fz_platen_n"].to_numpy() / area * 1e-3,
        "dz_mm": (raw["zplaten_m"].to_numpy() - raw["zplaten_m"].iloc[0]) * 1e3,
    })


@dataclass(frozen=True)
class StrengthSummary:
    """Peak and residual strength of one test (kPa, mm, degrees)."""

    tau_peak_kpa: float
    displacement_at_peak_mm: float
    tau_residual_kpa: float
    sigma_mean_kpa: float
    dz_final_mm: float
    dilation_angle_deg: float
    peak_reached: bool = True
    peak_kind: str = "drop"  # "drop", "plateau" or "none" (the stress was still rising: the maximum is a bound)
    dz_min_mm: float = 0.0  # largest contraction (most negative height change) during shearing


def peak_state(displacement_mm, tau_kpa):
    """Whether a shear curve reached its peak.

    The curve is smoothed by a centred running mean over 5 % of its rows. ``"drop"``: the smoothed maximum lies
    at least 10 % of the shear path before the end and the smoothed stress falls by 3 % of it afterwards.
    ``"plateau"``: over the last 25 % of the path the least-squares trend of the stress changes by less than 2 % of
    the smoothed maximum. Otherwise the stress was still rising and the maximum is only a lower bound of the
    peak.

    Parameters
    ----------
    displacement_mm : (N,) array_like
        Shear displacement (mm, or any unit).
    tau_kpa : (N,) array_like
        Shear stress (kPa, or any unit).

    Returns
    -------
    reached : bool
    kind : str
        ``"drop"``, ``"plateau"`` or ``"none"``.

    Examples
    --------
    >>> import numpy as np
    >>> d = np.linspace(0, 1, 200)
    >>> peak_state(d, np.minimum(d, 0.4) - 0.2 * np.maximum(d - 0.4, 0))
    (True, 'drop')
    >>> peak_state(d, 1 - np.exp(-d / 0.05))
    (True, 'plateau')
    >>> peak_state(d, d)
    (False, 'none')
    """
    d = np.asarray(displacement_mm, dtype=float)
    tau = np.asarray(tau_kpa, dtype=float)
    window = max(3, int(round(SMOOTHING_FRACTION * len(tau))) | 1)
    smooth = pd.Series(tau).rolling(window, center=True, min_periods=1).mean().to_numpy()
    k = int(np.argmax(smooth))
    top = smooth[k]
    span = d[-1] - d[0]
    if top <= 0 or span <= 0:
        return False, "none"
    if d[k] <= d[-1] - PEAK_MARGIN * span and smooth[k:].min() <= (1.0 - PEAK_DROP) * top:
        return True, "drop"
    tail = d >= d[-1] - PLATEAU_FRACTION * span
    if tail.sum() >= 3:
        slope = np.polyfit(d[tail], tau[tail], 1)[0]
        if abs(slope * PLATEAU_FRACTION * span) < PLATEAU_TOLERANCE * top:
            return True, "plateau"
    return False, "none"


def maximum_at_the_end(displacement_at_peak_mm, sheared_mm):
    """Whether a test's maximum came in the last `PEAK_MARGIN` of its shear path, or where is unknown (a test whose
    peak was not reached, then, was still rising when it stopped).

    Parameters
    ----------
    displacement_at_peak_mm : float
        Shear displacement at the maximum shear stress (mm).
    sheared_mm : float or None
        Shear displacement at the end of the test (mm); None or NaN when unknown.

    Returns
    -------
    bool

    Examples
    --------
    >>> maximum_at_the_end(9.5, 9.59), maximum_at_the_end(6.21, 9.59), maximum_at_the_end(6.21, None)
    (True, False, True)
    """
    if not _positions_known(displacement_at_peak_mm, sheared_mm):
        return True
    return displacement_at_peak_mm >= (1.0 - PEAK_MARGIN) * sheared_mm


def _positions_known(displacement_at_peak_mm, sheared_mm):
    """Whether both the maximum's position and the distance sheared are finite numbers (mm)."""
    return sheared_mm is not None and math.isfinite(sheared_mm) and math.isfinite(displacement_at_peak_mm)


def peak_not_reached_reason(displacement_at_peak_mm, sheared_mm):
    """Why a test's maximum is only a lower bound of its peak, in words (for a test `peak_state` calls ``"none"``).

    A maximum in the last `PEAK_MARGIN` of the shear path: the stress was still rising when the test stopped.
    An earlier one: neither a lasting drop nor a settled plateau followed it (the curve fluctuates about it).

    Parameters
    ----------
    displacement_at_peak_mm : float
        Shear displacement at the maximum (mm).
    sheared_mm : float or None
        Shear displacement at the end of the test (mm); None when unknown.

    Returns
    -------
    str

    Examples
    --------
    >>> peak_not_reached_reason(9.5, 9.59)
    'the shear stress was still rising at 9.59 mm'
    >>> peak_not_reached_reason(6.21, 9.59)
    'its maximum, at 6.21 of 9.59 mm, was followed by neither a lasting drop nor a settled plateau'
    """
    if not _positions_known(displacement_at_peak_mm, sheared_mm):
        return "the shear stress was still rising at the end of the shear"
    if maximum_at_the_end(displacement_at_peak_mm, sheared_mm):
        return f"the shear stress was still rising at {sheared_mm:.2f} mm"
    return (f"its maximum, at {displacement_at_peak_mm:.2f} of {sheared_mm:.2f} mm, was followed by neither a "
            "lasting drop nor a settled plateau")


def strength_summary(history):
    """Peak and residual strength, mean normal stress, dilation angle, and whether the peak was reached.

    The residual is the mean over the last 20 % of the displacement; the dilation angle is the steepest slope of
    height change against shear displacement, each slope fitted by least squares over a window of 10 % of the
    displacement (positive when the sample dilates); ``peak_reached`` is `peak_state`.

    Parameters
    ----------
    history : pandas.DataFrame
        The test's history (`shear_history`).

    Returns
    -------
    StrengthSummary
        kPa, mm and degrees.

    Raises
    ------
    ParseError
        When the history has fewer than 5 rows or a stress that is not finite.

    Examples
    --------
    >>> import numpy as np, pandas as pd
    >>> d = np.linspace(0, 1, 200)
    >>> history = pd.DataFrame({"shear_displacement_mm": d, "shear_stress_kpa": 100 * np.minimum(d, 0.4) + 50,
    ...                         "normal_stress_kpa": 200.0, "dz_mm": 0.01 * d})
    >>> s = strength_summary(history)
    >>> round(s.tau_peak_kpa, 1), round(s.tau_residual_kpa, 1), s.peak_kind, round(s.dilation_angle_deg, 2)
    (90.0, 90.0, 'plateau', 0.57)
    """
    d = history["shear_displacement_mm"].to_numpy()
    tau = history["shear_stress_kpa"].to_numpy()
    dz = history["dz_mm"].to_numpy()
    if len(d) < 5 or not np.all(np.isfinite(tau)):
        raise ParseError("shear history too short or not finite to summarise")
    k = int(np.argmax(tau))
    tail = d >= d[-1] - RESIDUAL_FRACTION * (d[-1] - d[0])
    window = max(3, len(d) // 10)
    slopes = [np.polyfit(d[i:i + window], dz[i:i + window], 1)[0] for i in range(0, len(d) - window + 1)]
    reached, kind = peak_state(d, tau)
    return StrengthSummary(
        tau_peak_kpa=float(tau[k]),
        displacement_at_peak_mm=float(d[k]),
        tau_residual_kpa=float(tau[tail].mean()),
        sigma_mean_kpa=float(history["normal_stress_kpa"].mean()),
        dz_final_mm=float(dz[-1]),
        dilation_angle_deg=float(math.degrees(math.atan(max(slopes)))),
        peak_reached=reached,
        peak_kind=kind,
        dz_min_mm=float(dz.min()),
    )


def void_ratio_reached(void_ratio, target):
    """Whether a test prepared to a target void ratio ended its consolidation within 0.02 of it.

    Parameters
    ----------
    void_ratio : float
        The consolidated void ratio.
    target : float or None
        The void ratio it was prepared to; None when it had no target.

    Returns
    -------
    bool or None
        None without a target; False also for a void ratio that is not a number.

    Examples
    --------
    >>> void_ratio_reached(0.635, 0.62), void_ratio_reached(0.655, 0.62), void_ratio_reached(0.7, None)
    (True, False, None)
    """
    if target is None:
        return None
    return bool(abs(void_ratio - target) <= VOID_RATIO_TOLERANCE)


def acceptance(summary, *, sigma_target_kpa, steady, void_ratio=None, void_ratio_target=None):
    """Why a test may not enter a friction envelope: ``""`` when it may, else the reasons (``; ``-joined).

    A test is refused when its consolidation missed its force and kinetic-energy criteria, when the mean normal
    stress measured while it sheared strays more than 2 % from its target, or, when it was prepared to a target
    void ratio, when its consolidated void ratio is more than 0.02 from that target.

    Parameters
    ----------
    summary : StrengthSummary
        The test's strength summary (its ``sigma_mean_kpa``).
    sigma_target_kpa : float
        The normal stress it was run at (kPa).
    steady : bool
        Whether its consolidation met its criteria.
    void_ratio : float, optional
        Its void ratio after consolidation.
    void_ratio_target : float, optional
        The void ratio it was prepared to, if any.

    Returns
    -------
    str

    Examples
    --------
    >>> summary = StrengthSummary(90.0, 0.4, 85.0, 195.0, 0.01, 2.0)
    >>> acceptance(summary, sigma_target_kpa=200.0, steady=True)
    'normal stress 195.0 kPa is -2.5 % off its target 200 kPa (allowed 2 %)'
    >>> acceptance(summary, sigma_target_kpa=196.0, steady=True)
    ''
    >>> acceptance(summary, sigma_target_kpa=196.0, steady=True, void_ratio=0.655, void_ratio_target=0.62)
    'void ratio 0.655 is 0.035 from its target 0.62 (allowed 0.02)'
    """
    reasons = []
    if not steady:
        reasons.append("consolidation missed its criteria")
    error = summary.sigma_mean_kpa / sigma_target_kpa - 1.0
    if not abs(error) <= SIGMA_TOLERANCE:
        reasons.append(f"normal stress {summary.sigma_mean_kpa:.1f} kPa is {100 * error:+.1f} % off its target "
                       f"{sigma_target_kpa:g} kPa (allowed {100 * SIGMA_TOLERANCE:g} %)")
    if void_ratio_reached(void_ratio, void_ratio_target) is False:
        reasons.append(f"void ratio {void_ratio:.3f} is {abs(void_ratio - void_ratio_target):.3f} from its target "
                       f"{void_ratio_target:g} (allowed {VOID_RATIO_TOLERANCE:g})")
    return "; ".join(reasons)


@dataclass(frozen=True)
class PackingState:
    """Void ratio and mechanical coordination number (contacts per grain, grain-grain only)."""

    void_ratio: float
    coordination_number: float
    grains: int
    contacts: int


def grain_ids(atoms):
    """The grain each dumped sphere belongs to: ``mol`` for clumps, ``id`` for plain spheres.

    Parameters
    ----------
    atoms : pandas.DataFrame
        A ``dump custom`` frame.

    Returns
    -------
    ndarray
        One grain id per row.

    Examples
    --------
    >>> import pandas as pd
    >>> atoms = pd.DataFrame({"id": [1, 2, 3, 4], "mol": [1, 1, 2, 2], "radius": [2e-4, 1e-4, 1e-4, 5e-5],
    ...                       "x": [0.0, 3e-4, 1e-3, 1.1e-3], "y": 0.0, "z": [-5e-4, -5e-4, 5e-4, 5e-4]})
    >>> grain_ids(atoms).tolist(), grain_ids(atoms.drop(columns="mol")).tolist()
    ([1, 1, 2, 2], [1, 2, 3, 4])
    """
    return atoms["mol"].to_numpy() if "mol" in atoms else atoms["id"].to_numpy()


@dataclass(frozen=True)
class Interpenetration:
    """How deeply the grains of a frame overlap one another, sphere by sphere (pure geometry, from positions).

    ``contacts_per_grain``: median number of overlapping sphere pairs between a grain and the others (a sphere of
    one clump touching a sphere of another counts once); ``depth_median``, ``depth_p90`` and ``depth_max``: overlap
    depth r_i + r_j - |x_i - x_j| over the smaller radius, for those pairs; ``deep_fraction``: the share of pairs
    deeper than half the smaller radius."""

    contacts_per_grain: float
    depth_median: float
    depth_p90: float
    depth_max: float
    deep_fraction: float


def interpenetration(atoms):
    """Sphere-by-sphere overlaps between different grains of a ``dump custom`` frame (`Interpenetration`).

    A sample made by DEM contacts overlaps its grains by a small fraction of a sphere's radius; grains that were
    placed into one another (a clump replacing a sphere in a dense packing) stay tangled, with many deep overlaps.

    Parameters
    ----------
    atoms : pandas.DataFrame
        ``x y z radius`` (m) and ``mol`` for clumps (else each sphere is a grain).

    Returns
    -------
    Interpenetration

    Raises
    ------
    ParseError
        When no two grains overlap.

    Examples
    --------
    >>> import pandas as pd
    >>> atoms = pd.DataFrame({"mol": [1, 1, 2], "radius": 1e-4, "x": [0.0, 1e-4, 3e-4], "y": 0.0, "z": 0.0})
    >>> state = interpenetration(atoms)
    >>> state.contacts_per_grain, round(state.depth_max, 3), state.deep_fraction
    (1.0, 0.0, 0.0)
    >>> round(interpenetration(atoms.assign(x=[0.0, 1e-4, 2.5e-4])).depth_max, 3)
    0.5
    """
    from scipy.spatial import cKDTree

    grain = grain_ids(atoms)
    x = atoms[["x", "y", "z"]].to_numpy(dtype=float)
    r = atoms["radius"].to_numpy(dtype=float)
    pairs = cKDTree(x).query_pairs(2.0 * float(r.max()) * (1.0 + 1e-9), output_type="ndarray")
    i, j = (pairs[:, 0], pairs[:, 1]) if len(pairs) else (np.array([], int), np.array([], int))
    depth = r[i] + r[j] - np.linalg.norm(x[i] - x[j], axis=1)
    touching = (depth >= 0.0) & (grain[i] != grain[j])
    if not touching.any():
        raise ParseError("no two grains of the frame overlap")
    i, j = i[touching], j[touching]
    relative = depth[touching] / np.minimum(r[i], r[j])
    _, index = np.unique(grain, return_inverse=True)
    per_grain = np.bincount(np.concatenate([index[i], index[j]]), minlength=index.max() + 1)
    return Interpenetration(float(np.median(per_grain)), float(np.median(relative)),
                            float(np.quantile(relative, 0.9)), float(relative.max()),
                            float(np.mean(relative > 0.5)))


def packing_state(atoms, pairs, *, sample_volume_m3, solid_volume_m3):
    """Void ratio ``V_voids / V_solid`` and coordination number ``2 * distinct grain pairs / grains``.

    Contacts between spheres of one clump are not counted, nor are several contacts of one pair of grains twice.

    Parameters
    ----------
    atoms : pandas.DataFrame
        A ``dump custom`` frame (``id`` and, for clumps, ``mol``).
    pairs : pandas.DataFrame
        A ``dump local`` frame of contact pairs (two columns of atom ids).
    sample_volume_m3, solid_volume_m3 : float
        The sample's and its grains' volume (m3; in 2D, areas in m2).

    Returns
    -------
    PackingState

    Raises
    ------
    InputError
        When the sample volume does not exceed the solid's; ParseError when a pair names an unknown atom.

    Examples
    --------
    >>> import pandas as pd
    >>> atoms = pd.DataFrame({"id": [1, 2, 3, 4], "mol": [1, 1, 2, 2], "radius": [2e-4, 1e-4, 1e-4, 5e-5],
    ...                       "x": [0.0, 3e-4, 1e-3, 1.1e-3], "y": 0.0, "z": [-5e-4, -5e-4, 5e-4, 5e-4]})
    >>> pairs = pd.DataFrame({"a": [1, 2, 2], "b": [2, 3, 4]})  # 1-2 inside clump 1; 2-3 and 2-4: one pair
    >>> packing_state(atoms, pairs, sample_volume_m3=3e-9, solid_volume_m3=2e-9)
    PackingState(void_ratio=0.5, coordination_number=1.0, grains=2, contacts=1)
    """
    if solid_volume_m3 <= 0 or sample_volume_m3 <= solid_volume_m3:
        raise InputError(f"sample volume {sample_volume_m3:.4g} m3 must exceed solid volume {solid_volume_m3:.4g} m3")
    owner = pd.Series(grain_ids(atoms), index=atoms["id"].to_numpy())
    n_grains = int(owner.nunique())
    if len(pairs):
        a = owner.reindex(pairs.iloc[:, 0].to_numpy()).to_numpy()
        b = owner.reindex(pairs.iloc[:, 1].to_numpy()).to_numpy()
        if np.any(pd.isna(a)) or np.any(pd.isna(b)):
            raise ParseError("contact pairs name atoms that are not in the dump")
        keep = a != b
        lo, hi = np.minimum(a[keep], b[keep]), np.maximum(a[keep], b[keep])
        contacts = len(set(zip(lo.tolist(), hi.tolist())))
    else:
        contacts = 0
    return PackingState(
        void_ratio=float(sample_volume_m3 / solid_volume_m3 - 1.0),
        coordination_number=float(2.0 * contacts / n_grains),
        grains=n_grains,
        contacts=contacts,
    )


def grain_members(atoms, shape):
    """Which member shape each grain of a dump frame is, and its size.

    A grain's member shape is the one whose sub-sphere radii, sorted and divided by the largest, match its own
    (same count, least squares); its size is its largest sphere over that shape's largest radius.

    Parameters
    ----------
    atoms : pandas.DataFrame
        A ``dump custom`` frame with ``radius``.
    shape : GrainShape or GrainMixture
        The test's grains.

    Returns
    -------
    index : (grains,) int ndarray
        Member of ``shape.members`` of each grain.
    size : (grains,) ndarray
        Equivalent diameter of each grain (m).

    Raises
    ------
    ParseError
        When a grain matches none of the shapes.

    Examples
    --------
    >>> from odec.clumps.shapes import GrainShape
    >>> import pandas as pd
    >>> atoms = pd.DataFrame({"id": [1, 2], "radius": [2e-4, 1e-4]})
    >>> index, size = grain_members(atoms, GrainShape.sphere())
    >>> index.tolist(), size.tolist()
    ([0, 0], [0.0004, 0.0002])
    """
    r = atoms["radius"].to_numpy()
    ids = grain_ids(atoms)
    members = shape.members
    if len(members) == 1:
        biggest = pd.Series(r).groupby(ids).max().to_numpy()
        return np.zeros(len(biggest), dtype=int), biggest / members[0].radii.max()
    signatures = [np.sort(m.radii) / m.radii.max() for m in members]
    index, size = [], []
    for _, radii in pd.Series(r).groupby(ids):
        own = np.sort(radii.to_numpy())
        scores = [np.sum((own / own[-1] - sig) ** 2) if len(sig) == len(own) else np.inf for sig in signatures]
        best = int(np.argmin(scores))
        if not np.isfinite(scores[best]):
            raise ParseError(f"a grain of {len(own)} spheres matches none of the assembly's shapes")
        index.append(best)
        size.append(own[-1] / members[best].radii.max())
    return np.asarray(index), np.asarray(size)


def solid_area(atoms, shape):
    """Quasi-2D: the grains' total area (m2) in the plane of the layer, each grain's size and shape from its
    spheres (`grain_members`).

    Parameters
    ----------
    atoms : pandas.DataFrame
        A ``dump custom`` frame with ``radius``.
    shape : GrainShape or GrainMixture
        The test's 2D grains.

    Returns
    -------
    float
        m2.

    Examples
    --------
    >>> import numpy as np, pandas as pd
    >>> from odec.clumps.shapes import GrainShape
    >>> area = solid_area(pd.DataFrame({"id": [1], "radius": [1e-3]}), GrainShape.disc())
    >>> bool(np.isclose(area, np.pi * 1e-6))
    True
    """
    index, size = grain_members(atoms, shape)
    area = np.array([m.area_unit for m in shape.members])[index]
    return float(np.sum(area * size ** 2))


def out_of_plane_displacement(before, after):
    """Largest |y change| of any sphere between two dump frames of the same atoms (the quasi-2D check).

    Parameters
    ----------
    before, after : pandas.DataFrame
        ``dump custom`` frames with ``id`` and ``y`` (m).

    Returns
    -------
    float
        m; 0 when the frames share no atom.

    Examples
    --------
    >>> import pandas as pd
    >>> before = pd.DataFrame({"id": [1, 2], "y": [0.0, 0.0]})
    >>> out_of_plane_displacement(before, pd.DataFrame({"id": [2, 1], "y": [1e-9, -3e-9]}))
    3e-09
    """
    a = before.set_index("id")["y"]
    b = after.set_index("id")["y"]
    common = a.index.intersection(b.index)
    return float(np.max(np.abs(b.loc[common].to_numpy() - a.loc[common].to_numpy()))) if len(common) else 0.0


def solid_volume(atoms, shape):
    """The grains' total volume in a dump frame: each grain's size from its largest sphere and the shape.

    Parameters
    ----------
    atoms : pandas.DataFrame
        A ``dump custom`` frame with ``radius`` (and ``mol`` for clumps).
    shape : GrainShape or GrainMixture
        The test's grains.

    Returns
    -------
    float
        m3.

    Examples
    --------
    >>> import numpy as np, pandas as pd
    >>> from odec.clumps.shapes import GrainShape
    >>> volume = solid_volume(pd.DataFrame({"id": [1, 2], "radius": [1e-3, 1e-3]}), GrainShape.sphere())
    >>> bool(np.isclose(volume, 2 * 4 / 3 * np.pi * 1e-9))
    True
    """
    r = atoms["radius"].to_numpy()
    if shape.is_sphere:
        return float(np.sum(4.0 / 3.0 * np.pi * r ** 3))
    index, size = grain_members(atoms, shape)  # equivalent diameter of each grain (m)
    volume = np.array([m.volume for m in shape.members])[index]
    return float(np.sum(volume * size ** 3))


def escaped_grains(atoms, *, length_m, width_m, zbot_m, zplaten_m, displacement_m):
    """Grains with a sphere outside the box: outside both the lower half's footprint and the upper half's (shifted
    by ``displacement_m``) by more than its radius, below the bottom or above the platen.

    A sphere is in the box when its centre lies within its radius of the lower half (the bottom up to the platen's
    height: where the upper half has moved away, the lower half's top is uncovered, and its grains may rise above
    the shear plane there) or of the upper half (from the shear plane up: a sphere pressed into the gap or resting
    on the lower flange under the upper half's overhang is inside). Only the sides, the bottom and the platen
    bound the sample; LIGGGHTS' own count of atoms catches grains that left the simulation domain.

    Parameters
    ----------
    atoms : pandas.DataFrame
        A ``dump custom`` frame (``x y z radius``, m; ``mol`` for clumps).
    length_m, width_m : float
        The box (m), centred on x = y = 0, shear plane at z = 0.
    zbot_m, zplaten_m : float
        Heights of the box bottom and the platen (m).
    displacement_m : float
        How far the upper half has moved in +x (m).

    Returns
    -------
    int
        Number of grains outside.

    Examples
    --------
    >>> import pandas as pd
    >>> atoms = pd.DataFrame({"id": [1, 2, 3, 4], "mol": [1, 1, 2, 2], "radius": [2e-4, 1e-4, 1e-4, 5e-5],
    ...                       "x": [0.0, 3e-4, 1e-3, 1.1e-3], "y": 0.0, "z": [-5e-4, -5e-4, 5e-4, 5e-4]})
    >>> escaped_grains(atoms, length_m=2e-3, width_m=2e-3, zbot_m=-1e-3, zplaten_m=1e-3, displacement_m=0.0)
    1
    >>> escaped_grains(atoms, length_m=2e-3, width_m=2e-3, zbot_m=-1e-3, zplaten_m=1e-3, displacement_m=5e-4)
    0

    A lower-half grain poking above the shear plane where the upper half has moved away is in the box:

    >>> poking = pd.DataFrame({"id": [1, 2], "mol": [1, 1], "radius": [1e-4, 4e-5], "x": -8e-4, "y": 0.0,
    ...                        "z": [-1e-4, 1e-5]})
    >>> escaped_grains(poking, length_m=2e-3, width_m=2e-3, zbot_m=-1e-3, zplaten_m=1e-3, displacement_m=5e-4)
    0
    """
    x, y, z = (atoms[c].to_numpy() for c in ("x", "y", "z"))
    r = atoms["radius"].to_numpy()
    across = np.abs(y) <= width_m / 2 + r
    below_platen = z <= zplaten_m + r
    in_lower = (np.abs(x) <= length_m / 2 + r) & (z >= zbot_m - r)
    in_upper = (np.abs(x - displacement_m) <= length_m / 2 + r) & (z >= -r)
    outside = ~(across & below_platen & (in_lower | in_upper))
    return int(len(set(grain_ids(atoms)[outside].tolist())))


@dataclass(frozen=True)
class FrictionEnvelope:
    """Mohr-Coulomb envelopes tau = c + sigma tan(phi), peak and residual, over a series of normal stresses."""

    phi_peak_deg: float
    phi_residual_deg: float
    phi_peak_free_deg: float
    c_peak_kpa: float
    phi_residual_free_deg: float
    c_residual_kpa: float
    r2_peak: float
    r2_residual: float
    r2_peak_free: float
    dilation_angle_deg: float
    points: int

    def as_dict(self):
        """The envelope as a JSON-ready dict (its fields).

        Returns
        -------
        dict
        """
        return asdict(self)


def _through_origin(sigma, tau):
    slope = float(np.dot(sigma, tau) / np.dot(sigma, sigma))
    return slope, _r2(tau, slope * sigma)


def _free(sigma, tau):
    if len(sigma) < 2 or np.ptp(sigma) == 0:
        return float("nan"), float("nan"), float("nan")
    slope, intercept = np.polyfit(sigma, tau, 1)
    return float(slope), float(intercept), _r2(tau, slope * sigma + intercept)


def _r2(observed, fitted):
    ss_tot = float(np.sum((observed - observed.mean()) ** 2))
    ss_res = float(np.sum((observed - fitted) ** 2))
    return 1.0 - ss_res / ss_tot if ss_tot > 0 else float("nan")


def friction_envelope(sigma_kpa, tau_peak_kpa, tau_residual_kpa, dilation_angles_deg):
    """Mohr-Coulomb envelopes by least squares: through the origin (phi) and with a free intercept (phi, c).

    Parameters
    ----------
    sigma_kpa : (N,) array_like
        Each test's applied normal stress (kPa, > 0).
    tau_peak_kpa, tau_residual_kpa : (N,) array_like
        Their peak and residual shear stresses (kPa).
    dilation_angles_deg : (N,) array_like
        Their dilation angles (degrees); the envelope keeps their mean.

    Returns
    -------
    FrictionEnvelope
        Angles in degrees, cohesions in kPa, with R^2; with a single stress only the through-origin angles are
        defined and the free-intercept fields are NaN.

    Raises
    ------
    InputError
        When the arrays differ in length or a normal stress is not finite and > 0.

    Examples
    --------
    >>> env = friction_envelope([100, 200], [70, 140], [60, 120], [5, 7])
    >>> round(env.phi_peak_deg, 2), round(env.phi_residual_deg, 2), round(env.c_peak_kpa, 6), env.dilation_angle_deg
    (34.99, 30.96, 0.0, 6.0)
    """
    sigma = np.asarray(sigma_kpa, dtype=float)
    peak = np.asarray(tau_peak_kpa, dtype=float)
    residual = np.asarray(tau_residual_kpa, dtype=float)
    if sigma.size == 0 or sigma.shape != peak.shape or sigma.shape != residual.shape:
        raise InputError("friction envelope needs one peak and one residual stress per normal stress")
    if np.any(~np.isfinite(sigma)) or np.any(sigma <= 0):
        raise InputError("normal stresses must be finite and > 0")
    t_peak, r2_peak = _through_origin(sigma, peak)
    t_res, r2_res = _through_origin(sigma, residual)
    s_peak, c_peak, r2_peak_free = _free(sigma, peak)
    s_res, c_res, _ = _free(sigma, residual)
    deg = lambda t: float(math.degrees(math.atan(t))) if np.isfinite(t) else float("nan")  # noqa: E731
    return FrictionEnvelope(
        phi_peak_deg=deg(t_peak), phi_residual_deg=deg(t_res),
        phi_peak_free_deg=deg(s_peak), c_peak_kpa=c_peak,
        phi_residual_free_deg=deg(s_res), c_residual_kpa=c_res,
        r2_peak=r2_peak, r2_residual=r2_res, r2_peak_free=r2_peak_free,
        dilation_angle_deg=float(np.mean(dilation_angles_deg)), points=int(sigma.size),
    )
