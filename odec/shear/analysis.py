"""From a run's outputs to shear-test results: stress histories, peak and residual strength, packing state,
and Mohr-Coulomb friction envelopes. Pure computation on parsed data; nothing here runs or writes."""

import math
from dataclasses import asdict, dataclass

import numpy as np
import pandas as pd

from ..errors import InputError, ParseError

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
    """Convert a raw ``fix print`` shear history (SI) into the test's history table.

    Columns: ``shear_displacement_mm``, ``shear_stress_kpa`` (force on the lower half, flange included, over the
    current area W (L - d), or the nominal area L W when ``area_shrinks`` is false: a constant-force test),
    ``normal_stress_kpa`` (platen force over the same area), ``dz_mm`` (platen height change since shearing began;
    positive is dilation).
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
    """Whether a shear curve reached its peak: ``(reached, kind)`` with kind ``"drop"``, ``"plateau"`` or
    ``"none"``.

    The curve is smoothed by a centred running mean over 5 % of its rows. ``"drop"``: the smoothed maximum lies
    at least 10 % of the shear path before the end and the smoothed stress falls by 3 % of it afterwards.
    ``"plateau"``: over the last 25 % of the path the least-squares trend of the stress changes by less than 2 % of
    the smoothed maximum. Otherwise the stress was still rising and the maximum is only a lower bound of the
    peak.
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


def strength_summary(history):
    """Peak shear stress, residual (mean over the last 20 % of displacement), mean normal stress, dilation angle,
    and whether the peak was reached (`peak_state`).

    The dilation angle is the steepest slope of height change against shear displacement, each slope fitted by
    least squares over a window of 10 % of the displacement (positive when the sample dilates).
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


def acceptance(summary, *, sigma_target_kpa, steady):
    """Why a test may not enter a friction envelope: ``""`` when it may, else the reasons (``; ``-joined).

    A test is refused when its consolidation missed its force and kinetic-energy criteria, or when the mean normal
    stress measured while it sheared strays more than 2 % from its target."""
    reasons = []
    if not steady:
        reasons.append("consolidation missed its criteria")
    error = summary.sigma_mean_kpa / sigma_target_kpa - 1.0
    if not abs(error) <= SIGMA_TOLERANCE:
        reasons.append(f"normal stress {summary.sigma_mean_kpa:.1f} kPa is {100 * error:+.1f} % off its target "
                       f"{sigma_target_kpa:g} kPa (allowed {100 * SIGMA_TOLERANCE:g} %)")
    return "; ".join(reasons)


@dataclass(frozen=True)
class PackingState:
    """Void ratio and mechanical coordination number (contacts per grain, grain-grain only)."""

    void_ratio: float
    coordination_number: float
    grains: int
    contacts: int


def grain_ids(atoms):
    """The grain each dumped sphere belongs to: ``mol`` for clumps, ``id`` for plain spheres."""
    return atoms["mol"].to_numpy() if "mol" in atoms else atoms["id"].to_numpy()


def packing_state(atoms, pairs, *, sample_volume_m3, solid_volume_m3):
    """Void ratio ``V_voids / V_solid`` and coordination number ``2 * distinct grain pairs / grains``.

    ``atoms`` is a ``dump custom`` frame (``id`` and, for clumps, ``mol``); ``pairs`` a ``dump local`` frame of
    contact pairs (two columns of atom ids). Contacts between spheres of one clump are not counted.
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
    """(member index, size m) of every grain of a dump frame.

    A grain's member shape is the one whose sub-sphere radii, sorted and divided by the largest, match its own
    (same count, least squares); its size is its largest sphere over that shape's largest radius.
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
    """Quasi-2D: total grain area (m2) in the plane of the layer, each grain's size and shape from its spheres."""
    index, size = grain_members(atoms, shape)
    area = np.array([m.area_unit for m in shape.members])[index]
    return float(np.sum(area * size ** 2))


def out_of_plane_displacement(before, after):
    """Largest |y change| (m) of any sphere between two dump frames of the same atoms (quasi-2D check)."""
    a = before.set_index("id")["y"]
    b = after.set_index("id")["y"]
    common = a.index.intersection(b.index)
    return float(np.max(np.abs(b.loc[common].to_numpy() - a.loc[common].to_numpy()))) if len(common) else 0.0


def solid_volume(atoms, shape):
    """Total grain volume (m3) of a dump frame: each grain's size from its largest sphere and the shape."""
    r = atoms["radius"].to_numpy()
    if shape.is_sphere:
        return float(np.sum(4.0 / 3.0 * np.pi * r ** 3))
    index, size = grain_members(atoms, shape)  # equivalent diameter of each grain (m)
    volume = np.array([m.volume for m in shape.members])[index]
    return float(np.sum(volume * size ** 3))


def escaped_grains(atoms, *, length_m, width_m, zbot_m, zplaten_m, displacement_m):
    """Grains with a sphere whose centre is more than its radius outside the box (lower half, upper half shifted by
    ``displacement_m``): a sphere still touching a wall or pressed into the gap between the halves is inside."""
    x, y, z = (atoms[c].to_numpy() for c in ("x", "y", "z"))
    r = atoms["radius"].to_numpy()
    tol = r
    upper = z > 0
    x_lo = np.where(upper, -length_m / 2 + displacement_m, -length_m / 2) - tol
    x_hi = np.where(upper, length_m / 2 + displacement_m, length_m / 2) + tol
    outside = (x < x_lo) | (x > x_hi) | (np.abs(y) > width_m / 2 + tol) | (z < zbot_m - tol) | (z > zplaten_m + tol)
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
    """Fit envelopes by least squares: through the origin (phi) and with a free intercept (phi, c), with R^2.

    ``sigma_kpa`` is each test's applied normal stress. With a single stress only the through-origin angles are
    defined; the free-intercept fields are NaN.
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
