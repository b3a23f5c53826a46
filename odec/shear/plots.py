"""PNG plots of a shear series: stress and dilation against displacement, and the friction envelope."""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..atomic import save_figure_atomic  # noqa: E402
from ..figures import plain_text


@plain_text
def plot_series(series, out_dir, *, label=None):
    """Write ``shear_stress.png``, ``dilation.png`` and ``envelope.png`` of a series into ``out_dir``.

    Parameters
    ----------
    series : SeriesResult
    out_dir : path
    label : str, optional
        The material's name in titles.

    Returns
    -------
    dict of str to path
    """
    out_dir = Path(out_dir)
    paths = []
    fig, ax = plt.subplots(figsize=(6, 4))
    for t in series.tests:
        ax.plot(t.history["shear_displacement_mm"], t.history["shear_stress_kpa"], label=f"σ = {t.sigma_kpa:g} kPa")
    ax.set(xlabel="shear displacement (mm)", ylabel="shear stress (kPa)", title=label or "shear stress")
    ax.legend()
    paths.append(save_figure_atomic(fig, out_dir / "shear_stress.png"))

    fig, ax = plt.subplots(figsize=(6, 4))
    for t in series.tests:
        ax.plot(t.history["shear_displacement_mm"], t.history["dz_mm"] * 1e3, label=f"σ = {t.sigma_kpa:g} kPa")
    ax.axhline(0, color="0.7", lw=0.8)
    ax.set(xlabel="shear displacement (mm)", ylabel="vertical displacement (µm, + = dilation)",
           title=label or "dilation")
    ax.legend()
    paths.append(save_figure_atomic(fig, out_dir / "dilation.png"))

    env = series.envelope
    sigma = np.array([t.sigma_kpa for t in series.tests])
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(sigma, [t.summary.tau_peak_kpa for t in series.tests], "o", label="peak")
    ax.plot(sigma, [t.summary.tau_residual_kpa for t in series.tests], "s", label="residual")
    s = np.linspace(0, sigma.max() * 1.1, 20)
    ax.plot(s, s * np.tan(np.radians(env.phi_peak_deg)), "-", label=f"peak φ = {env.phi_peak_deg:.1f}°")
    ax.plot(s, s * np.tan(np.radians(env.phi_residual_deg)), "--",
            label=f"residual φ = {env.phi_residual_deg:.1f}°")
    if np.isfinite(env.c_peak_kpa):
        ax.plot(s, env.c_peak_kpa + s * np.tan(np.radians(env.phi_peak_free_deg)), ":",
                label=f"peak, free c = {env.c_peak_kpa:.1f} kPa")
    ax.set(xlabel="normal stress (kPa)", ylabel="shear stress (kPa)", title=label or "friction envelope",
           xlim=(0, None), ylim=(0, None))
    ax.legend()
    paths.append(save_figure_atomic(fig, out_dir / "envelope.png"))
    return paths
