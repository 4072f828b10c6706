"""The paper reproduced from scratch with the virtual bench: what ``bench reproduce`` and ``make demo`` run.

Records the mistuned machine and the machine with the 95 mm absorber at 250 g and 500 g through the virtual
DAQ, processes every record with the orbit pipeline, compares tuned against mistuned, computes the unbalance
responses and the rod stress, and writes to one directory: the records, the paper's figures (Figs. 8, 9, 11,
12, a mistuned-versus-tuned overlay, the rod stress of the 105 mm absorber against yield) and a summary
table of every number the paper states beside the bench's value. The paper's own values come from one data
file shipped with the package (``bench/data/paper/values.toml``); every other number is computed in the run.

References
----------
Campos & Nicoletti (2014), DOI 10.1007/s40430-014-0161-1, sections 7-8.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from importlib.resources.abc import Traversable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from bench import __version__
from bench.cases import Params, load_case, with_unbalance
from bench.compare import Comparison, compare_runs
from bench.errors import OutputExistsError
from bench.fit.paper import answer_paper_question
from bench.model import absorber
from bench.model.response import landmarks, unbalance_response
from bench.outputs import check_output, json_dumps, write_atomic, write_text_atomic
from bench.paper import PAPER_VALUES, load_paper_values
from bench.records import Record, write_record
from bench.signal.orbits import Orbits
from bench.signal.pipeline import record_orbits
from bench.simulate import DaqConfig, default_output_name, simulate_record

if TYPE_CHECKING:
    from matplotlib.figure import Figure

#: the two machines of the experiment, and the unbalances tested (section 3)
CASES = ("mistuned", "tuned")
UNBALANCES_KG = (0.25, 0.5)
#: figure files written, in the order they are made
FIGURES = {
    "fig8": "fig8_mistuned_orbits.png",
    "fig9": "fig9_mistuned_response.png",
    "fig11": "fig11_tuned_orbits.png",
    "fig12": "fig12_tuned_response.png",
    "overlay": "overlay_mistuned_vs_tuned.png",
    "stress": "rod_stress_105mm.png",
}
SUMMARY_FILES = ("summary.md", "summary.json")


@dataclass(frozen=True)
class Run:
    """One recorded and processed run."""

    params: Params
    record: Record
    orbits: Orbits
    path: Path


@dataclass(frozen=True)
class Reproduction:
    """What a reproduction produced."""

    #: output directory
    directory: Path
    #: every file written
    files: tuple[Path, ...]
    #: the summary document (also in summary.json)
    summary: Mapping[str, Any] = field(repr=False)


def planned_files(directory: Path) -> list[Path]:
    """Every file a reproduction writes into ``directory``."""
    records = [
        directory / "records" / default_output_name(with_unbalance(load_case(c), m))
        for c in CASES
        for m in UNBALANCES_KG
    ]
    return records + [directory / f for f in FIGURES.values()] + [directory / f for f in SUMMARY_FILES]


def _linear_reductions(mistuned: Params, tuned: Params) -> dict[str, float]:
    """Reductions predicted by the linear model at the spin [%] (independent of the unbalance)."""
    m = unbalance_response(mistuned, [mistuned.spin_hz])
    t = unbalance_response(tuned, [tuned.spin_hz])
    return {
        plane: 100.0 * (1.0 - float(t.amplitude(point)[0]) / float(m.amplitude(point)[0]))
        for plane, point in (("bottom", "A"), ("top", "B"))
    }


def _response_figure(case: str) -> Any:
    """Fig. 9 (mistuned: 0.3-30 Hz on a log axis, the 1.36 Hz resonance marked) or Fig. 12 (tuned)."""
    from bench.plots.response import plot_unbalance_response

    if case == "mistuned":
        response = unbalance_response(load_case(case), np.geomspace(0.3, 30.0, 2000))
        title = "Fig. 9: unbalance response of the machine with the mistuned (locked) absorber"
        return plot_unbalance_response(response, title=title, xscale="log")
    title = "Fig. 12: unbalance response of the machine with the 95 mm rod absorber"
    return plot_unbalance_response(unbalance_response(load_case(case)), title=title)


def _stress_curves(spin: np.ndarray) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """The 105 mm rods' stress at each unbalance (``rod_stress_105mm.png``)."""
    curves = {}
    for name in ("tuned-105mm",):
        p = load_case(name)
        r = unbalance_response(p, spin)
        rods = f"{p.rod_length * 1e3:.0f} mm rods"
        for m_D in UNBALANCES_KG:
            deflection = r.amplitude("absorber") * m_D * p.e_D
            stress = absorber.rod_bending_stress(p.E_rod, p.rod_diameter, p.rod_length, deflection, p.k_clamp)
            curves[f"{rods}, {m_D * 1e3:.0f} g"] = (spin, stress)
    return curves


def _row(values: Mapping[str, Any], key: str, bench: Any, note: str = "", errata: str = "") -> dict[str, Any]:
    entry = values[key]
    paper = entry["value"]
    row: dict[str, Any] = {
        "key": key,
        "description": entry["description"],
        "where": entry["where"],
        "kind": entry["kind"],
        "unit": entry["unit"],
        "paper": paper,
        "bench": bench,
        "note": note,
        "errata": errata,
    }
    if isinstance(paper, int | float) and isinstance(bench, int | float):
        row["difference"] = float(bench) - float(paper)
        # relative to |paper|, so that its sign is the sign of the difference (paper values can be negative)
        row["relative_difference_pct"] = (
            None if paper == 0 else 100.0 * (float(bench) - float(paper)) / abs(float(paper))
        )
    return row


def paper_comparison(
    runs: Mapping[tuple[str, float], Run],
    comparisons: Mapping[float, Comparison],
    values: Mapping[str, Any],
    *,
    yield_strength: float,
) -> dict[str, Any]:
    """Every number the paper states beside the bench's value (all computed here).

    Parameters
    ----------
    runs : Mapping
        ``(case name, unbalance [kg])`` -> the recorded and processed :class:`Run`.
    comparisons : Mapping
        Unbalance [kg] -> the tuned run scored against the mistuned one.
    values : Mapping
        The paper's stated numbers, from :func:`load_paper_values`.
    yield_strength : float
        The rods' yield strength [Pa] for the stress check.

    Returns
    -------
    dict
        The JSON summary: rows of paper vs bench values, whirl modes, rod stress, linear and virtual-test
        reductions, comparisons and record names.
    """
    mistuned, tuned, t105 = load_case("mistuned"), load_case("tuned"), load_case("tuned-105mm")
    resp_m = unbalance_response(mistuned)
    resp_t = unbalance_response(tuned)
    marks_m, marks_t = landmarks(resp_m), landmarks(resp_t)
    m_a, e, d = tuned.m_a or 0.0, tuned.E_rod, tuned.rod_diameter
    wa = absorber.absorber_frequency_hz(tuned.k_a or 0.0, m_a)

    def nearest(candidates: list[float], target: float) -> float:
        return float(min(candidates, key=lambda f: abs(f - target))) if candidates else float("nan")

    def absorber_at(ratio: float) -> float:
        r = unbalance_response(tuned, [ratio * wa])
        return 1e3 * float(r.amplitude("absorber")[0])

    k_a_13 = absorber.tuning_stiffness(m_a, 13.0)
    k_rod_105 = k_a_13 / tuned.n_rods
    k_rod_95 = absorber.rod_stiffness(e, d, 0.095)
    high = [f for f in marks_t.crossings_hz if f > 5.0]
    lin = _linear_reductions(mistuned, tuned)
    phase_a = float(unbalance_response(mistuned, [13.0]).phase_deg("A")[0])
    second = max(marks_t.resonances_hz)
    anti_b = nearest(marks_t.antiresonances_hz["B"], wa)
    anti_a = nearest(marks_t.antiresonances_hz["A"], 1.12 * wa)
    cylindrical = (high[0] / wa) if high else float("nan")
    ring = "relative ring motion"
    table: list[tuple[str, Any, str, str]] = [
        ("first_resonance", nearest(marks_m.resonances_hz, 1.4), "mistuned, paper formulation", "item 19"),
        ("mistuned_operating_phase", phase_a, "phase of A relative to the force at 13 Hz", ""),
        ("second_resonance", second, "95 mm absorber", "item 15"),
        ("second_resonance_ratio", second / wa, "95 mm absorber", "item 15"),
        ("antiresonance_B_ratio", anti_b / wa, "", "item 17"),
        ("antiresonance_A_ratio", anti_a / wa, "", "item 17"),
        ("cylindrical_ratio", cylindrical, "first |A| = |B| above 5 Hz", "item 16"),
        ("absorber_response_086", absorber_at(0.86), ring, "item 18"),
        ("absorber_response_100", absorber_at(1.0), ring, "item 18"),
        ("absorber_response_112", absorber_at(1.12), ring, "item 18"),
        ("k_a_tuned_13hz", k_a_13, "Eq. (25) with m_a = 5 kg", ""),
        ("k_rod_105mm", k_rod_105, "Eq. (25) / 8 rods", ""),
        (
            "rod_length_tuned",
            absorber.rod_length(e, d, k_rod_105),
            "Eq. (26) inverted, E = 210 GPa",
            "item 14",
        ),
        ("k_rod_95mm", k_rod_95, "Eq. (26), E = 210 GPa, d = 2.5 mm", "item 14"),
        ("k_a_95mm", tuned.n_rods * k_rod_95, "8 x Eq. (26)", ""),
        ("omega_a_95mm", wa, "sqrt(k_a / m_a) / 2 pi", ""),
    ]
    rows = [_row(values, key, value, note, errata) for key, value, note, errata in table]
    for m_D, comp in comparisons.items():
        grams = f"{m_D * 1e3:.0f}g"
        for plane in ("top", "bottom"):
            rows.append(
                _row(
                    values,
                    f"reduction_{plane}_{grams}",
                    comp.planes[plane].reduction_pct,
                    f"virtual test (records -> orbits); linear model {lin[plane]:.1f} %",
                    "item 20",
                )
            )
    stress = {}
    for name, p in (("95 mm", tuned), ("105 mm", t105)):
        for m_D in UNBALANCES_KG:
            q = with_unbalance(p, m_D)
            r = unbalance_response(q, [q.spin_hz])
            s = absorber.rod_stress(
                q, float(r.amplitude("absorber")[0]) * q.m_D * q.e_D, yield_strength=yield_strength
            )
            stress[f"{name} {m_D * 1e3:.0f} g"] = s.to_dict()
    whirl = {f"{c} {m * 1e3:.0f} g": runs[(c, m)].orbits.whirl_mode for c, m in runs}
    return {
        "bench_version": __version__,
        "paper": "Campos & Nicoletti (2014), DOI 10.1007/s40430-014-0161-1",
        "rows": rows,
        "whirl_mode": {
            "bench": whirl,
            "paper_experiment": {"mistuned": "inverse-cone", "tuned": "upside-cone"},
            "note": "the paper's own model also predicts a nearly cylindrical whirl with the 95 mm absorber "
            "(Sect. 8)",
        },
        "rod_stress": {
            "yield_strength_pa": yield_strength,
            "cases": stress,
            "paper": "the 105 mm rods yielded (Fig. 10); the 95 mm rods held",
        },
        "reductions_linear_model_pct": lin,
        "comparisons": {f"{m * 1e3:.0f} g": c.to_dict() for m, c in comparisons.items()},
        "records": {f"{c} {m * 1e3:.0f} g": str(run.path.name) for (c, m), run in runs.items()},
    }  # fmt: skip


def _fmt(value: Any) -> str:
    if isinstance(value, float):
        if not np.isfinite(value):
            return "-"
        return f"{value:.4g}" if abs(value) < 1e3 else f"{value:,.1f}"
    return str(value)


def _sentence(text: Any) -> str:
    """``text`` with its first letter upper case (table cells and notes read as sentences)."""
    text = str(text)
    return text[:1].upper() + text[1:]


def summary_markdown(summary: Mapping[str, Any]) -> str:
    """The summary as a Markdown report."""
    lines = [
        "# bench reproduction of Campos & Nicoletti (2014)",
        "",
        f"Generated by `bench reproduce` (bench {summary['bench_version']}). Every bench value below is",
        "computed in this run; the paper's values come from `bench/data/paper/values.toml`. Differences are",
        "discussed in `docs/errata.md` (item numbers in the last column).",
        "",
        "| quantity | where | kind | unit | paper | bench | difference | note | errata |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in summary["rows"]:
        diff = r.get("difference")
        rel = r.get("relative_difference_pct")
        dtext = "-" if diff is None else f"{_fmt(diff)}" + ("" if rel is None else f" ({rel:+.1f} %)")
        lines.append(
            f"| {_sentence(r['description'])} | {r['where']} | {r['kind']} | {r['unit']} | "
            f"{_fmt(r['paper'])} | {_fmt(r['bench'])} | {dtext} | {_sentence(r['note'])} | {r['errata']} |"
        )
    w = summary["whirl_mode"]
    lines += ["", "## Whirl modes", "", "| run | bench | paper (experiment) |", "|---|---|---|"]
    for run, mode in w["bench"].items():
        lines.append(f"| {run} | {mode} | {w['paper_experiment'][run.split()[0]]} |")
    lines += ["", _sentence(w["note"]) + ".", "", "## Rod stress (steady state at 13 Hz)", ""]
    rs = summary["rod_stress"]
    lines += [
        f"Yield strength {rs['yield_strength_pa'] * 1e-6:.0f} MPa (assumed, docs/model.md). "
        f"{_sentence(rs['paper'])}.",
        "",
    ]
    lines += [
        "| rods, unbalance | deflection [mm] | stress [MPa] | safety factor | yields |",
        "|---|---|---|---|---|",
    ]
    for name, s in rs["cases"].items():
        cells = [name, f"{s['deflection_m'] * 1e3:.2f}", f"{s['stress_pa'] * 1e-6:.0f}"]
        cells += [f"{s['safety_factor']:.2f}", "yes" if s["yields"] else "no"]
        lines.append("| " + " | ".join(cells) + " |")
    lines += ["", "## Orbit comparisons (1X semi-major axis)", ""]
    lines += ["| unbalance | plane | mistuned [mm] | tuned [mm] | reduction [%] | Smax reduction [%] |",
              "|---|---|---|---|---|---|"]  # fmt: skip
    for grams, c in summary["comparisons"].items():
        for plane, p in c["planes"].items():
            cells = [grams, plane, f"{p['baseline_mm']:.3f}", f"{p['candidate_mm']:.3f}"]
            cells += [f"{p['reduction_pct']:.1f}", f"{p['reduction_smax_pct']:.1f}"]
            lines.append("| " + " | ".join(cells) + " |")
    question = summary.get("paper_question")
    if isinstance(question, Mapping):
        lines += ["", "## The paper's open question: does the absorber's frequency explain both planes?", ""]
        lines += [
            "The linear model fitted to the measured reductions (`bench.fit.paper`, `docs/fit.md`):",
            "",
            str(question["markdown"]).rstrip(),
        ]
    return "\n".join(lines) + "\n"


def preflight(directory: str | os.PathLike[str], *, overwrite: bool) -> Path:
    """Refuse, before any work, a directory that holds an earlier reproduction (unless ``overwrite``)."""
    out = Path(directory)
    files = planned_files(out)
    existing = [f for f in files if f.exists()]
    if existing and not overwrite:
        raise OutputExistsError(
            f"{existing[0]} exists; pass --overwrite to replace the reproduction in {out}"
        )
    for f in files:
        check_output(f, overwrite=overwrite)
    return out


def reproduce(
    directory: str | os.PathLike[str] = "reproduction",
    *,
    overwrite: bool = False,
    config: DaqConfig | None = None,
    seed: int = 2014,
    yield_strength: float = absorber.DEFAULT_YIELD,
    paper_values: str | os.PathLike[str] | Traversable = PAPER_VALUES,
    progress: Callable[[str], None] | None = None,
) -> Reproduction:
    """Run the whole reproduction and write it to ``directory``.

    Parameters
    ----------
    directory : path-like
        Output directory (created).
    overwrite : bool
        Replace files of an earlier reproduction; otherwise an existing output file is refused before any
        work is done.
    config : DaqConfig, optional
        Acquisition settings of the four records (default: the paper's 1 kHz, 3 s).
    seed : int
        Base seed of the records' noise (each run gets ``seed + i``).
    yield_strength : float
        Rod yield strength for the stress check [Pa].
    paper_values : path-like or Traversable
        The paper's numbers (default: the package's ``bench/data/paper/values.toml``).
    progress : callable, optional
        Called with a short description after each step (:data:`N_STEPS` in all).
    """
    out = preflight(directory, overwrite=overwrite)
    values = load_paper_values(paper_values)
    tick = progress or (lambda _text: None)

    runs: dict[tuple[str, float], Run] = {}
    for i, (case, m_D) in enumerate((c, m) for c in CASES for m in UNBALANCES_KG):
        p = with_unbalance(load_case(case), m_D)
        rec = simulate_record(p, config=config, seed=seed + i)
        path = write_record(rec, out / "records" / default_output_name(p), overwrite=overwrite)
        runs[(case, m_D)] = Run(params=p, record=rec, orbits=record_orbits(rec), path=path)
        tick(f"recorded and processed {path.name}")
    comparisons = {
        m: compare_runs(
            (runs[("mistuned", m)].orbits, runs[("mistuned", m)].record, runs[("mistuned", m)].path.name),
            (runs[("tuned", m)].orbits, runs[("tuned", m)].record, runs[("tuned", m)].path.name),
        )
        for m in UNBALANCES_KG
    }
    tick("compared tuned against mistuned")
    written = [run.path for run in runs.values()]
    written += _figures(out, runs, yield_strength, overwrite=overwrite, tick=tick)
    summary = paper_comparison(runs, comparisons, values, yield_strength=yield_strength)
    question = answer_paper_question(values)
    summary = {**summary, "paper_question": {**question.to_dict(), "markdown": question.markdown()}}
    tick("fitted the model to the measured reductions (the paper's open question)")
    written.append(write_text_atomic(out / "summary.json", json_dumps(summary), overwrite=overwrite))
    written.append(write_text_atomic(out / "summary.md", summary_markdown(summary), overwrite=overwrite))
    tick("wrote summary.md and summary.json")
    return Reproduction(directory=out, files=tuple(written), summary=summary)


#: steps reported through ``progress``: 4 records, the comparison, 6 figures, the fit, the summary
N_STEPS = len(CASES) * len(UNBALANCES_KG) + 1 + len(FIGURES) + 2


def _figures(
    out: Path,
    runs: Mapping[tuple[str, float], Run],
    yield_strength: float,
    *,
    overwrite: bool,
    tick: Callable[[str], None],
) -> list[Path]:
    written = []
    for key, fig in reproduction_figures(runs, yield_strength):
        name = FIGURES[key]
        written.append(write_atomic(out / name, _saver(fig), overwrite=overwrite))
        tick(f"drew {name}")
    return written


def _saver(fig: Figure) -> Callable[[Path], None]:
    """Write ``fig`` to a (temporary) path at 150 dpi."""
    return lambda tmp: fig.savefig(tmp, dpi=150)


def reproduction_figures(
    runs: Mapping[tuple[str, float], Run], yield_strength: float
) -> Iterator[tuple[str, Figure]]:
    """The reproduction's figures, one at a time: ``(key of FIGURES, figure)``.

    Parameters
    ----------
    runs : mapping of (case, unbalance) to Run
        The four processed runs (``mistuned``/``tuned`` at 250 g and 500 g).
    yield_strength : float
        Rod yield strength drawn in the stress figure [Pa].

    Yields
    ------
    (str, matplotlib.figure.Figure)
        Figs. 8, 9, 11 and 12 (titled as the paper's), the overlay and the 105 mm rods' stress.
    """
    from matplotlib.figure import Figure

    from bench.plots.compare import plot_comparison
    from bench.plots.orbits import plot_paper_orbits
    from bench.plots.stress import plot_rod_stress

    for key, case, paper_fig in (("fig8", "mistuned", "Fig. 8"), ("fig11", "tuned", "Fig. 11")):
        panels = {
            f"({'ab'[i]}) {m_D * 1e3:.0f} g unbalance": runs[(case, m_D)].orbits
            for i, m_D in enumerate(UNBALANCES_KG)
        }
        machine = "mistuned absorber" if case == "mistuned" else "95 mm rod absorber"
        yield (
            key,
            plot_paper_orbits(panels, title=f"{paper_fig}: orbits of the machine with the {machine} (13 Hz)"),
        )
        yield ("fig9" if case == "mistuned" else "fig12"), _response_figure(case)
    fig = Figure(figsize=(12.0, 10.0), layout="constrained")
    grid = fig.subplots(2, 2)
    for row, m_D in zip(grid, UNBALANCES_KG, strict=True):
        grams = f"{m_D * 1e3:.0f} g"
        base, cand = runs[("mistuned", m_D)].orbits, runs[("tuned", m_D)].orbits
        plot_comparison(base, cand, labels=(f"mistuned {grams}", f"tuned 95 mm {grams}"), axes=list(row))
    fig.suptitle(
        "Mistuned (Fig. 8) against the 95 mm absorber (Fig. 11), 250 g (top) and 500 g (bottom):\n"
        "1X ellipses (thick) and direct orbits (dashed)"
    )
    yield "overlay", fig
    spin = np.linspace(5.0, 25.0, 801)
    yield (
        "stress",
        plot_rod_stress(
            _stress_curves(spin),
            yield_strength,
            spin_hz=13.0,
            title="The 105 mm rods (tuned to 13 Hz) against yield: Fig. 10's collapse",
        ),
    )
