"""User text in plots is drawn as typed (issue 16): matplotlib never parses sample, grain or file names."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from odec.atomic import save_figure_atomic  # noqa: E402
from odec.figures import plain_log_ticks, plain_text  # noqa: E402

HOSTILE = ["$$", r"$\frac{1}{$", "a_$x^2$_b", "50 % \\ sand", "$x$ and $y$"]


@pytest.mark.parametrize("name", HOSTILE)
def test_a_plain_text_plot_draws_user_text_as_typed(tmp_path, name):
    @plain_text
    def plot(path):
        fig, ax = plt.subplots()
        ax.plot([1, 2], [1, 2], label=name)
        ax.set_title(name)
        ax.legend()
        save_figure_atomic(fig, path)
        return ax.title

    title = plot(tmp_path / "p.png")
    assert title.get_text() == name and title.get_parse_math() is False
    assert (tmp_path / "p.png").stat().st_size > 0


def test_outside_plain_text_matplotlib_parses_dollars():
    """The reason for plain_text: matplotlib reads text between two dollars as mathtext, unless told not to."""
    fig, ax = plt.subplots()
    assert ax.set_title("$x$").get_parse_math() is True
    plt.close(fig)


def test_log_axes_get_plain_number_labels():
    fig, ax = plt.subplots()
    ax.loglog([0.1, 10.0], [1.0, 100.0])
    plain_log_ticks(ax.xaxis)
    assert ax.xaxis.get_major_formatter()(0.1, 0) == "0.1"
    plt.close(fig)


def test_shear_plots_take_any_label(tmp_path):
    import pandas as pd

    from odec.shear import analysis
    from odec.shear.plots import plot_series
    from odec.shear.run import ShearTestResult
    from odec.shear.series import SeriesResult

    history = pd.DataFrame({"shear_displacement_mm": np.linspace(0, 0.5, 20), "shear_stress_kpa": np.linspace(0, 50, 20),
                            "normal_stress_kpa": 100.0, "dz_mm": 0.0})
    summary = analysis.strength_summary(history)
    packing = analysis.PackingState(0.6, 5.0, 10, 20)
    test = ShearTestResult(100.0, summary, packing, packing, history, tmp_path)
    envelope = analysis.friction_envelope([100.0], [50.0], [45.0], [1.0])
    paths = plot_series(SeriesResult([test], envelope), tmp_path, label="$$ sand")
    assert all(p.exists() for p in paths)


def test_plots_drawn_from_several_threads_leave_matplotlib_as_it_was(tmp_path):
    """Campaign runs draw their pictures from worker threads: rcParams must come back as they were."""
    from concurrent.futures import ThreadPoolExecutor

    @plain_text
    def plot(k):
        fig, ax = plt.subplots()
        ax.set_title(f"$run {k}$")
        save_figure_atomic(fig, tmp_path / f"p{k}.png")

    with ThreadPoolExecutor(4) as pool:
        list(pool.map(plot, range(16)))
    assert matplotlib.rcParams["text.parse_math"] is True
