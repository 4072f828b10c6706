"""bench.plots.orbits: the paper's orbit figure, checked on its artists (Agg, no pixels)."""

from __future__ import annotations

import matplotlib
import numpy as np
import pytest
from synthetic import CASES, make_synthetic

from bench.plots.orbits import plot_orbits
from bench.signal.pipeline import record_orbits

matplotlib.use("Agg")


@pytest.fixture(scope="module")
def orbits():
    speed, bottom, top, _ = CASES["bi-conical 13.1 Hz, reverse top"]
    return record_orbits(make_synthetic(speed, bottom, top).record)


def test_two_panels_in_mm_equal_aspect_with_truth_dashed(orbits) -> None:
    fig = plot_orbits(orbits)
    axes = fig.get_axes()
    assert len(axes) == 2
    for ax, plane in zip(axes, ("bottom", "top"), strict=True):
        assert ax.get_xlabel() == "x [mm]"
        assert ax.get_ylabel() == "y [mm]"
        assert ax.get_aspect() == 1.0
        assert ax.get_xlim() == ax.get_ylim()
        labels = [line.get_label() for line in ax.get_lines()]
        assert "direct orbit" in labels
        truth = next(line for line in ax.get_lines() if line.get_label() == "truth (simulation)")
        assert truth.get_linestyle() == "--"
        ellipse = next(line for line in ax.get_lines() if line.get_label().startswith("1X ellipse"))
        assert orbits.planes[plane].ellipse.precession in ellipse.get_label()
        # the ellipse is drawn in mm: its extent is the semi-major axis
        xy = np.column_stack(ellipse.get_data())
        assert np.max(np.hypot(xy[:, 0], xy[:, 1])) == pytest.approx(
            1e3 * orbits.planes[plane].semi_major, rel=1e-3
        )
        assert len(ax.texts) == 1  # the precession arrow (an annotation)
    assert axes[0].get_xlim() == axes[1].get_xlim()  # same scale in both planes


def test_precession_arrow_turns_with_the_orbit(orbits) -> None:
    fig = plot_orbits(orbits)
    for ax, plane in zip(fig.get_axes(), ("bottom", "top"), strict=True):
        arrow = ax.texts[0]
        (x1, y1), (x0, y0) = arrow.xy, arrow.xyann
        sense = x0 * y1 - y0 * x1  # > 0: counter-clockwise, from x to y
        assert (sense > 0) == (orbits.planes[plane].ellipse.precession == "forward")


def test_axes_are_checked(orbits) -> None:
    from matplotlib.figure import Figure

    ax = Figure().subplots()
    with pytest.raises(ValueError, match="need 2 axes"):
        plot_orbits(orbits, axes=[ax])


def test_paper_layout_one_panel_per_run_with_both_planes(orbits) -> None:
    from bench.plots.orbits import plot_paper_orbits

    fig = plot_paper_orbits({"(a) 250 g": orbits, "(b) 500 g": orbits})
    axes = fig.get_axes()
    assert [ax.get_title() for ax in axes] == ["(a) 250 g", "(b) 500 g"]
    for ax in axes:
        lines = {line.get_label(): line for line in ax.get_lines()}
        # the paper's legend: A solid line and circles, B dashed line and squares
        assert lines["point A (model)"].get_linestyle() == "-"
        assert lines["point B (model)"].get_linestyle() == "--"
        assert lines["point A (virtual test)"].get_marker() == "o"
        assert lines["point B (virtual test)"].get_marker() == "s"
        assert ax.get_aspect() == 1.0
        # the model line is the truth over one revolution, in mm
        model = np.column_stack(lines["point B (model)"].get_data())
        truth = 1e3 * orbits.truth["top"][: len(model)]
        np.testing.assert_allclose(model, truth - truth.mean(axis=0), rtol=1e-12, atol=1e-12)
