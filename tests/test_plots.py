"""bench.plots: artists of the unbalance response (Figs. 9, 12) and Campbell figures (Agg, no pixels)."""

import matplotlib
import numpy as np
import pytest
from numpy.testing import assert_allclose

from bench.cases import load_case
from bench.model.response import campbell, unbalance_response
from bench.plots import plot_campbell, plot_unbalance_response

matplotlib.use("Agg")

SPIN = np.linspace(0.2, 30.0, 400)


def _data_lines(ax):
    """Lines drawn for points (vertical marker lines have two x values)."""
    return [line for line in ax.get_lines() if len(line.get_xdata()) > 2]


@pytest.fixture(scope="module")
def tuned_figure():
    return plot_unbalance_response(unbalance_response(load_case("tuned"), SPIN))


def test_response_without_absorber_against_spin() -> None:
    fig = plot_unbalance_response(unbalance_response(load_case("mistuned"), SPIN))
    ax_amp, ax_phase = fig.axes
    assert len(_data_lines(ax_amp)) == len(_data_lines(ax_phase)) == 2
    assert [line.get_linestyle() for line in _data_lines(ax_amp)] == ["-", "--"]
    assert "[Hz]" in ax_phase.get_xlabel()
    assert "mm/(kg m)" in ax_amp.get_ylabel()
    assert "[deg]" in ax_phase.get_ylabel()
    assert "mistuned" in fig.get_suptitle()
    vertical = [line for line in ax_amp.get_lines() if len(line.get_xdata()) == 2]
    assert len(vertical) == 1
    assert vertical[0].get_linestyle() == ":"
    assert_allclose(vertical[0].get_xdata(), [13.0, 13.0])


def test_response_with_absorber_against_frequency_ratio(tuned_figure) -> None:
    ax_amp, ax_phase = tuned_figure.axes
    lines = _data_lines(ax_amp)
    assert [line.get_linestyle() for line in lines] == ["-", "--", "-."]
    labels = [line.get_label() for line in lines]
    assert labels[2] == "CGa (relative)"
    assert "A" in labels[0]
    assert "B" in labels[1]
    assert ax_phase.get_xlabel() == "frequency ratio φ'/ω_a [-]"
    assert ax_amp.get_yscale() == "log"
    legend = ax_amp.get_legend()
    assert legend is not None
    assert len(legend.get_texts()) == 5  # three points, the resonances and the operating spin
    # amplitudes plotted in mm/(kg m), abscissa is spin / omega_a
    omega_a = np.sqrt(45086.8 / 5.0) / (2 * np.pi)
    assert_allclose(lines[0].get_xdata(), SPIN / omega_a)
    response = unbalance_response(load_case("tuned"), SPIN)
    assert_allclose(lines[1].get_ydata(), 1e3 * response.amplitude("B"))
    vertical = [line for line in ax_amp.get_lines() if len(line.get_xdata()) == 2]
    assert_allclose(vertical[0].get_xdata(), [13.0 / omega_a] * 2)


def test_response_on_given_axes_with_spin() -> None:
    from matplotlib.figure import Figure

    fig = Figure()
    axes = fig.subplots(2, 1)
    out = plot_unbalance_response(unbalance_response(load_case("mistuned"), SPIN), spin_hz=10.0, axes=axes)
    assert out is fig
    vertical = [line for line in axes[1].get_lines() if len(line.get_xdata()) == 2]
    assert_allclose(vertical[0].get_xdata(), [10.0, 10.0])


def test_campbell_artists() -> None:
    data = campbell(load_case("tuned"), np.linspace(0.1, 30.0, 120))
    fig = plot_campbell(data, title="tuned")
    (ax,) = fig.axes
    labels = [line.get_label() for line in ax.get_lines()]
    assert labels.count("forward whirl") == 1
    assert labels.count("backward whirl") == 1
    assert "1X (spin)" in labels
    styles = {line.get_label(): line.get_linestyle() for line in ax.get_lines()}
    assert styles["forward whirl"] == "-"
    assert styles["backward whirl"] == "--"
    assert styles["1X (spin)"] == ":"
    (marks,) = [line for line in ax.get_lines() if line.get_label().startswith("critical speeds")]
    assert_allclose(marks.get_xdata(), data.critical_speeds_hz())
    assert len(ax.get_lines()) == 2 * data.frequency_hz.shape[1] + 2
    assert "[Hz]" in ax.get_xlabel()
    assert "[Hz]" in ax.get_ylabel()
    assert ax.get_title() == "tuned"


def test_campbell_on_given_axes() -> None:
    from matplotlib.figure import Figure

    fig = Figure()
    ax = fig.subplots()
    assert plot_campbell(campbell(load_case("mistuned"), [1.0, 2.0, 3.0]), ax=ax) is fig
