"""Every figure bench makes, rendered and checked mechanically (issue 13): nothing outside the canvas, no
legend over the data, the paper's titles, Fig. 9's resonance marked, Fig. 12 on one abscissa, the 105 mm
stress figure holding the 105 mm rods only.

What a test can check without looking: matplotlib's tight bounding box of the drawn figure (every text,
tick label and legend) lies inside the canvas, and no legend's box covers a point of a data line of its
axes. The figures were also looked at (``bench reproduce``, ``bench orbits --plot``).
"""

from pathlib import Path

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from bench.cases import load_case, with_unbalance
from bench.design import DesignSpace, design_absorber
from bench.model.response import campbell, unbalance_response
from bench.plots import (
    plot_campbell,
    plot_comparison,
    plot_design,
    plot_orbits,
    plot_unbalance_response,
)
from bench.reproduce import CASES, FIGURES, UNBALANCES_KG, Run, reproduction_figures
from bench.signal.pipeline import record_orbits
from bench.simulate import DaqConfig, simulate_record

#: slack for rounding of the bounding boxes [in]
SLACK = 1e-3


def layout_problems(fig: Figure) -> list[str]:
    """What is wrong with a drawn figure: text outside the canvas, a legend over a data line.

    A "data line" is a line of three or more points (markers and the vertical/horizontal reference lines
    of two points are left out: a legend may sit over a grid line or the yield level).
    """
    FigureCanvasAgg(fig)
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
    problems = []
    tight, canvas = fig.get_tightbbox(renderer), fig.bbox_inches
    if tight.x0 < -SLACK or tight.y0 < -SLACK or tight.x1 > canvas.x1 + SLACK or tight.y1 > canvas.y1 + SLACK:
        problems.append(f"drawn {tight.bounds} outside the canvas {canvas.bounds} [in]")
    for ax in fig.axes:
        legend = ax.get_legend()
        if legend is None:
            continue
        box = legend.get_window_extent(renderer)
        for line in ax.get_lines():
            xy = np.asarray(line.get_xydata(), dtype=float)
            if not line.get_visible() or len(xy) < 3:
                continue
            shown = line.get_transform().transform(xy)
            clip = ax.bbox
            on_axes = (shown[:, 0] >= clip.x0) & (shown[:, 0] <= clip.x1)
            on_axes &= (shown[:, 1] >= clip.y0) & (shown[:, 1] <= clip.y1)
            under = (shown[:, 0] >= box.x0) & (shown[:, 0] <= box.x1)
            under &= (shown[:, 1] >= box.y0) & (shown[:, 1] <= box.y1)
            if (under & on_axes).any():
                problems.append(f"legend of {ax.get_title()!r} covers {line.get_label()!r}")
    return problems


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict[tuple[str, float], Run]:
    """The reproduction's four runs, on 1 s records."""
    out = {}
    for i, (case, m_D) in enumerate((c, m) for c in CASES for m in UNBALANCES_KG):
        p = with_unbalance(load_case(case), m_D)
        rec = simulate_record(p, config=DaqConfig(duration=1.0), seed=2014 + i)
        out[(case, m_D)] = Run(params=p, record=rec, orbits=record_orbits(rec), path=Path(f"{case}.h5"))
    return out


@pytest.fixture(scope="module")
def figures(runs) -> dict[str, Figure]:
    """Every figure bench makes: the reproduction's, and each command's --plot."""
    figs = dict(reproduction_figures(runs, 1.5e9))
    mistuned, tuned = runs[("mistuned", 0.25)].orbits, runs[("tuned", 0.25)].orbits
    figs["orbits --plot"] = plot_orbits(mistuned, title="mistuned-250g.h5")
    figs["compare --plot"] = plot_comparison(mistuned, tuned, labels=("mistuned-250g.h5", "tuned-250g.h5"))
    figs["response --plot"] = plot_unbalance_response(unbalance_response(load_case("tuned")))
    figs["campbell --plot"] = plot_campbell(campbell(load_case("tuned"), np.linspace(0.1, 30.0, 120)))
    params = load_case("tuned")
    space = DesignSpace.around(params, rod_length=tuple(np.linspace(0.08, 0.13, 51)))
    figs["design --plot"] = plot_design(design_absorber(params, space, confirm=False))
    figs["track --plot"] = _track_figure()
    return figs


def _track_figure() -> Figure:
    """``bench track --plot`` of a synthetic chirp (Bode, polar, cascades, orbit snapshots)."""
    from bench.plots.track import plot_track
    from bench.signal.track import track_record
    from tests.signal.test_track import chirp_record

    record, _ = chirp_record(duration=8.0)
    return plot_track(
        track_record(record),
        acc=record.data,
        sample_rate=record.sample_rate,
        snapshots=(6.0, 7.5),
        title="chirp.h5",
    )


def test_every_reproduction_figure_is_rendered(figures) -> None:
    assert set(FIGURES) <= set(figures)


@pytest.mark.parametrize(
    "name",
    [
        *FIGURES,
        "orbits --plot",
        "compare --plot",
        "response --plot",
        "campbell --plot",
        "design --plot",
        "track --plot",
    ],
)
def test_figure_layout(figures, name: str) -> None:
    assert layout_problems(figures[name]) == []


def test_the_check_catches_a_cut_label_and_a_covering_legend() -> None:
    fig = Figure(figsize=(4.0, 3.0))  # no layout engine: the label falls off the canvas
    ax = fig.add_axes((0.1, 0.0, 0.85, 0.95))
    t = np.linspace(-1.0, 1.0, 50)
    ax.plot(t, t, label="orbit B")
    ax.set_xlabel("x [mm]")
    ax.legend(loc="center")
    problems = layout_problems(fig)
    assert any("outside the canvas" in p for p in problems)
    assert any("covers 'orbit B'" in p for p in problems)


def test_paper_titles(figures) -> None:
    assert figures["fig9"].get_suptitle().startswith("Fig. 9:")
    assert figures["fig12"].get_suptitle().startswith("Fig. 12:")
    assert figures["fig8"].get_suptitle().startswith("Fig. 8:")
    assert figures["fig11"].get_suptitle().startswith("Fig. 11:")


def test_fig9_marks_the_resonance_away_from_the_edge(figures) -> None:
    ax = figures["fig9"].axes[0]
    marks = [line for line in ax.get_lines() if line.get_label() == "resonance"]
    assert len(marks) == 1
    f = float(marks[0].get_xdata()[0])
    assert f == pytest.approx(1.36, abs=0.02)
    assert any("1.36 Hz" in text.get_text() for text in ax.texts)
    lo, hi = ax.get_xlim()
    assert ax.get_xscale() == "log"
    assert np.log(f / lo) / np.log(hi / lo) > 0.2  # a fifth of the width from the left edge
    assert hi >= 13.0  # the operating spin stays in view


def test_fig12_has_one_abscissa(figures) -> None:
    fig = figures["fig12"]
    assert len(fig.axes) == 2  # the two panels, no secondary (Hz) axis
    assert fig.axes[1].get_xlabel() == "frequency ratio φ'/ω_a [-]"


def test_rod_stress_105mm_holds_only_the_105mm_rods(figures) -> None:
    ax = figures["stress"].axes[0]
    curves = [line.get_label() for line in ax.get_lines() if len(line.get_xdata()) > 2]
    assert curves == ["105 mm rods, 250 g", "105 mm rods, 500 g"]


def test_overlay_says_what_it_draws(figures) -> None:
    fig = figures["overlay"]
    assert "1X ellipses" in fig.get_suptitle()
    assert "direct orbits" in fig.get_suptitle()
    labels = {line.get_label() for ax in fig.axes for line in ax.get_lines()}
    assert {"mistuned 250 g: 1X ellipse", "mistuned 250 g: direct orbit"} <= labels
    assert not [label for label in labels if label.startswith("_child")]  # every curve labelled
