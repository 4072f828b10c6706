"""The paper's open question, answered by fitting: does the absorber's frequency explain both planes?

Campos & Nicoletti (2014, Sect. 8) measured orbit reductions of 69/57 % (top) and 22/13 % (bottom) at
250/500 g with the 95 mm absorber; their model predicts 60 % and 34 % at either unbalance. They suggest
that "the actual natural frequency of the absorber lies between 15.1 and 13 Hz" and that "the assumption
of perfect clamping of the rods ... seems to be weak". This module fits the linear model to the measured
reductions, with the mistuned model as the measured baseline (the paper says the model agrees well there):
``omega_a`` alone, ``omega_a`` and ``d_a``, and the rod clamp compliance with ``d_a``, at each unbalance
and at both, and checks the paper's range of ``omega_a`` directly (the clamp, ``k_clamp`` in Eq. 26',
enters through the rods' stiffness only). ``docs/fit.md`` holds the result
(``python -m tools.paper_fit`` regenerates it) and ``bench reproduce`` puts it into ``summary.md``.

The paper states no uncertainty for the reductions, which it reads off its orbit plots; the study assumes
:data:`ASSUMED_SE_PCT` percentage points (one standard error) and says how large an error would be needed
for each verdict to change.

References
----------
Campos & Nicoletti (2014), Sect. 8, DOI 10.1007/s40430-014-0161-1.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bench.cases import Params, load_case
from bench.fit.estimate import fit
from bench.fit.observations import PLANES, POINTS, Observation
from bench.model.response import unbalance_response
from bench.paper import load_paper_values

__all__ = ["ASSUMED_SE_PCT", "PaperAnswer", "StudyRow", "answer_paper_question", "predicted_reductions"]

#: assumed standard error of a measured reduction [percentage points]
ASSUMED_SE_PCT = 3.0
#: the paper's range for the absorber's actual natural frequency [Hz] (Sect. 8)
PAPER_RANGE_HZ = (13.0, 15.1)
#: bounds of the direct least-squares searches: omega_a [Hz] and d_a [N s/m]
_OMEGA_BOUNDS = (10.0, 22.0)
_DAMPING_BOUNDS = (0.1, 500.0)
#: the models fitted: label -> free keys (k_a is reported as omega_a)
MODELS: dict[str, tuple[str, ...]] = {
    "omega_a": ("k_a",),
    "omega_a, d_a": ("k_a", "d_a"),
    "rod clamp k_clamp": ("k_clamp",),
}
#: beyond the question: parameters that move the excitation between the planes, with omega_a
SHIFTS: dict[str, tuple[str, ...]] = {
    "omega_a, L_D": ("k_a", "L_D"),
    "omega_a, L": ("k_a", "L"),
}


def predicted_reductions(candidate: Params, baseline: Params, spin_hz: float) -> dict[str, float]:
    """Orbit reductions the linear model predicts, ``1 - |candidate| / |baseline|`` per plane [1].

    Parameters
    ----------
    candidate, baseline : Params
        The machine with the absorber and the baseline (mistuned) machine.
    spin_hz : float
        Spin [Hz].

    Returns
    -------
    dict
        ``{"bottom": r_A, "top": r_B}``; independent of the unbalance in the linear model.
    """
    c = unbalance_response(candidate, [spin_hz])
    b = unbalance_response(baseline, [spin_hz])
    return {p: 1.0 - float(c.amplitude(POINTS[p])[0]) / float(b.amplitude(POINTS[p])[0]) for p in PLANES}


@dataclass(frozen=True)
class StudyRow:
    """One fit of the study: a model (free keys) against one data set."""

    #: model label, e.g. ``"omega_a, d_a"``
    model: str
    #: data set label, ``"250 g"``, ``"500 g"`` or ``"250 g + 500 g"``
    data: str
    free: tuple[str, ...]
    #: observations (two reductions per unbalance) [1]
    n_observations: int
    #: chi-square at the best point [1]
    chi2: float
    #: degrees of freedom, ``n_observations - len(free)`` [1]
    dof: int
    #: key -> estimate [SI]
    estimates: Mapping[str, float]
    #: key -> 95 % interval [SI] (None: not identifiable, or exactly determined)
    ci95: Mapping[str, tuple[float, float] | None]
    #: the absorber's natural frequency at the best point [Hz], and its 95 % interval when known
    omega_a_hz: float
    omega_a_ci95: tuple[float, float] | None
    #: predicted reductions at the best point, per plane [1]
    predicted: Mapping[str, float]
    #: ``"bench.fit"`` (weighted least squares with profile intervals) or ``"direct"`` (bounded least
    #: squares on the predicted reductions from several starts, for as many observations as parameters
    #: or a restricted range; chi2 0 would mean the data are reproduced exactly)
    method: str

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe dict (SI, reductions in %)."""
        return {
            "model": self.model,
            "data": self.data,
            "free": list(self.free),
            "n_observations": self.n_observations,
            "chi2": self.chi2,
            "dof": self.dof,
            "estimates": dict(self.estimates),
            "ci95": {k: None if v is None else list(v) for k, v in self.ci95.items()},
            "omega_a_hz": self.omega_a_hz,
            "omega_a_ci95": None if self.omega_a_ci95 is None else list(self.omega_a_ci95),
            "predicted_pct": {k: 100.0 * v for k, v in self.predicted.items()},
            "method": self.method,
        }


@dataclass(frozen=True)
class PaperAnswer:
    """The study: every fit, the paper's range checked directly, and the verdicts in words."""

    #: assumed standard error of the measured reductions [percentage points]
    se_pct: float
    #: unbalance label -> measured reductions per plane [1]
    measured: Mapping[str, Mapping[str, float]]
    #: the linear model's own reductions (Table 2 machine) per plane [1]
    model: Mapping[str, float]
    rows: tuple[StudyRow, ...]
    #: best fit with omega_a restricted to the paper's range (d_a free), per data set
    paper_range: tuple[StudyRow, ...]
    #: least chi-square any linear model can reach on both unbalances at once [1]
    chi2_floor: float
    #: the answers, one sentence each
    verdicts: tuple[str, ...]

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe dict (what ``summary.json`` holds under ``paper_question``)."""
        return {
            "se_pct": self.se_pct,
            "measured_pct": {k: {p: 100.0 * v for p, v in m.items()} for k, m in self.measured.items()},
            "model_pct": {p: 100.0 * v for p, v in self.model.items()},
            "rows": [r.to_dict() for r in self.rows],
            "paper_range": [r.to_dict() for r in self.paper_range],
            "chi2_floor": self.chi2_floor,
            "verdicts": list(self.verdicts),
        }

    def markdown(self) -> str:
        """The study as Markdown (``docs/fit.md`` and ``summary.md``)."""
        m = self.measured
        lines = [
            f"Measured reductions (Sect. 8), bottom / top: 250 g {_pct(m['250 g'])}, 500 g "
            f"{_pct(m['500 g'])}; the Table 2 model: {_pct(self.model)} at either unbalance. Assumed "
            "standard error of a "
            f"measured reduction: {self.se_pct:g} percentage points. Baseline: the mistuned model.",
            "",
            "| model | data | omega_a [Hz] (95 %) | other estimates | predicted bottom / top | chi2 / dof |",
            "|---|---|---|---|---|---|",
        ]
        for r in (*self.rows, *self.paper_range):
            lines.append(_row_markdown(r))
        lines += ["", *[f"- {v}" for v in self.verdicts]]
        return "\n".join(lines) + "\n"


def _pct(values: Mapping[str, float]) -> str:
    return f"{100 * values['bottom']:.1f} / {100 * values['top']:.1f} %"


def _row_markdown(r: StudyRow) -> str:
    ci = "" if r.omega_a_ci95 is None else f" [{r.omega_a_ci95[0]:.2f}, {r.omega_a_ci95[1]:.2f}]"
    others = []
    for key, value in r.estimates.items():
        if key == "k_a":
            continue
        interval = r.ci95.get(key)
        text = f"{key} = {value:.4g}"
        if interval is not None:
            text += f" [{interval[0]:.3g}, {interval[1]:.3g}]"
        others.append(text)
    fit_text = f"{r.chi2:.2f} / {r.dof}" + (" (direct)" if r.method == "direct" else "")
    return (
        f"| {r.model} | {r.data} | {r.omega_a_hz:.2f}{ci} | {', '.join(others) or '-'} | "
        f"{_pct(r.predicted)} | {fit_text} |"
    )


def _omega(p: Params) -> float:
    return math.sqrt(float(p.k_a or 0.0) / float(p.m_a or 1.0)) / (2.0 * math.pi)


def _observations(
    measured: Mapping[str, Mapping[str, float]], labels: Sequence[str], se: float
) -> list[Observation]:
    return [
        Observation(
            source=f"paper {label}",
            spin_hz=13.0,
            m_D=float(label.split()[0]) * 1e-3,
            reduction=dict(measured[label]),
            reduction_se=dict.fromkeys(PLANES, se),
            baseline="mistuned",
        )
        for label in labels
    ]


def _fitted_row(
    model: str, data: str, free: tuple[str, ...], tuned: Params, runs: list[Observation]
) -> StudyRow:
    res = fit(tuned, runs, list(free), confirm=False)
    omega = res.omega_a_hz or {"estimate": _omega(res.params), "ci95": None}
    ci = omega.get("ci95")
    return StudyRow(
        model=model,
        data=data,
        free=free,
        n_observations=2 * len(runs),
        chi2=float(res.chi2),
        dof=int(res.dof),
        estimates={k: float(v.estimate) for k, v in res.parameters.items()},
        ci95={
            k: None if v.ci95 is None else (float(v.ci95[0]), float(v.ci95[1]))
            for k, v in res.parameters.items()
        },
        omega_a_hz=float(omega["estimate"]),
        omega_a_ci95=None if ci is None else (float(ci[0]), float(ci[1])),
        predicted=predicted_reductions(res.params, load_case("mistuned"), 13.0),
        method="bench.fit",
    )


def _direct_row(
    model: str,
    data: str,
    tuned: Params,
    measured: Sequence[Mapping[str, float]],
    se: float,
    omega_bounds: tuple[float, float],
) -> StudyRow:
    """omega_a and d_a by direct bounded least squares on the predicted reductions (any dof, even 0)."""
    import scipy.optimize

    assert tuned.m_a is not None
    baseline = load_case("mistuned")

    def params_of(z: NDArray) -> Params:
        return tuned.with_overrides(k_a=tuned.m_a * (2 * math.pi * z[0]) ** 2, d_a=math.exp(z[1]))

    def residual(z: NDArray) -> NDArray:
        pred = predicted_reductions(params_of(z), baseline, 13.0)
        return np.array([(m[p] - pred[p]) / se for m in measured for p in PLANES])

    lo, hi = (
        np.array([omega_bounds[0], math.log(_DAMPING_BOUNDS[0])]),
        np.array([omega_bounds[1], math.log(_DAMPING_BOUNDS[1])]),
    )
    starts = [(f, math.log(d)) for f in np.linspace(*omega_bounds, 4) for d in (2.0, 10.0, 50.0)]
    best = min(
        (scipy.optimize.least_squares(residual, np.clip(s, lo, hi), bounds=(lo, hi)) for s in starts),
        key=lambda r: float(r.cost),
    )
    p = params_of(best.x)
    assert p.d_a is not None
    return StudyRow(
        model=model,
        data=data,
        free=("k_a", "d_a"),
        n_observations=2 * len(measured),
        chi2=float(2.0 * best.cost),
        dof=2 * len(measured) - 2,
        estimates={"k_a": float(p.k_a or 0.0), "d_a": float(p.d_a)},
        ci95={"k_a": None, "d_a": None},
        omega_a_hz=float(best.x[0]),
        omega_a_ci95=None,
        predicted=predicted_reductions(p, baseline, 13.0),
        method="direct",
    )


def answer_paper_question(
    values: Mapping[str, Any] | None = None, *, se_pct: float = ASSUMED_SE_PCT
) -> PaperAnswer:
    """Fit the linear model to the paper's measured reductions and answer its open question.

    Parameters
    ----------
    values : mapping, optional
        The paper's values (:func:`bench.paper.load_paper_values`; default the package's).
    se_pct : float
        Assumed standard error of each measured reduction [percentage points].

    Returns
    -------
    PaperAnswer

    References
    ----------
    Campos & Nicoletti (2014), Sect. 8, DOI 10.1007/s40430-014-0161-1.
    """
    v = load_paper_values() if values is None else values
    measured = {
        f"{g} g": {p: float(v[f"reduction_{p}_{g}g"]["value"]) / 100.0 for p in PLANES} for g in (250, 500)
    }
    se = se_pct / 100.0
    tuned, mistuned = load_case("tuned"), load_case("mistuned")
    sets = {"250 g": ["250 g"], "500 g": ["500 g"], "250 g + 500 g": ["250 g", "500 g"]}
    rows: list[StudyRow] = []
    for model, free in MODELS.items():
        for data, labels in sets.items():
            if 2 * len(labels) > len(free):
                rows.append(_fitted_row(model, data, free, tuned, _observations(measured, labels, se)))
            else:
                rows.append(_direct_row(model, data, tuned, [measured[k] for k in labels], se, _OMEGA_BOUNDS))
    for model, free in SHIFTS.items():
        rows.append(
            _fitted_row(
                model, "250 g + 500 g", free, tuned, _observations(measured, sets["250 g + 500 g"], se)
            )
        )
    paper_range = tuple(
        _direct_row(
            f"omega_a in {PAPER_RANGE_HZ[0]:g}-{PAPER_RANGE_HZ[1]:g} Hz, d_a", data, tuned,
            [measured[k] for k in labels], se, PAPER_RANGE_HZ,
        )
        for data, labels in sets.items()
    )  # fmt: skip
    floor = sum((measured["250 g"][p] - measured["500 g"][p]) ** 2 / (2 * se**2) for p in PLANES)
    return PaperAnswer(
        se_pct=se_pct,
        measured=measured,
        model=predicted_reductions(tuned, mistuned, 13.0),
        rows=tuple(rows),
        paper_range=paper_range,
        chi2_floor=floor,
        verdicts=_verdicts(rows, paper_range, measured, floor, se_pct),
    )


def _verdicts(
    rows: Sequence[StudyRow],
    paper_range: Sequence[StudyRow],
    measured: Mapping[str, Mapping[str, float]],
    floor: float,
    se_pct: float,
) -> tuple[str, ...]:
    by = {(r.model, r.data): r for r in rows}
    one = [by[("omega_a", d)] for d in ("250 g", "500 g")]
    exact = [by[("omega_a, d_a", d)] for d in ("250 g", "500 g")]
    clamp = [by[("rod clamp k_clamp", d)] for d in ("250 g", "500 g")]
    perfect = _omega(load_case("tuned"))
    worst_miss = max(
        abs(m - r.predicted[p]) for r in exact for m, p in ((measured[r.data][q], q) for q in PLANES)
    )
    in_range = paper_range[0]
    shift = by[("omega_a, L_D", "250 g + 500 g")]
    return (
        f"omega_a alone: {one[0].omega_a_hz:.2f} Hz fits best at 250 g and {one[1].omega_a_hz:.2f} Hz at "
        f"500 g, but leaves chi2 = {one[0].chi2:.1f} and {one[1].chi2:.1f} for one degree of freedom: "
        "moving omega_a moves both planes' reductions together, so it cannot lower the bottom reduction "
        "while raising the top one.",
        f"omega_a and d_a together reproduce neither unbalance (two reductions, two parameters, yet the "
        f"best points miss by up to {100 * worst_miss:.0f} percentage points; chi2 = {exact[0].chi2:.1f} "
        f"and {exact[1].chi2:.1f}): the damping hardly changes the reductions at 13 Hz.",
        f"The paper's explanation does not reconcile both planes: with omega_a anywhere in "
        f"{PAPER_RANGE_HZ[0]:g}-{PAPER_RANGE_HZ[1]:g} Hz the best fit at 250 g predicts "
        f"{_pct(in_range.predicted)} (bottom / top) against the measured {_pct(measured['250 g'])} "
        f"(chi2 = {in_range.chi2:.1f}); the model can reach the measured top reduction only where it "
        "predicts about twice the measured bottom one. The verdict holds unless the reductions were "
        f"uncertain by about {se_pct * math.sqrt(in_range.chi2 / 2):.0f} percentage points or more.",
        f"A compliant rod clamp only lowers the rods' stiffness, so it can only move omega_a below the "
        f"perfectly clamped {perfect:.2f} Hz: at 250 g the fit wants {clamp[0].omega_a_hz:.2f} Hz "
        f"(k_clamp = {clamp[0].estimates['k_clamp']:.3g} N m/rad per rod, a nearly perfect clamp, and "
        f"not identifiable: the chi-square hardly changes from there to a rigid joint), at 500 g it runs "
        f"to the perfect clamp and stays worse than omega_a alone (chi2 = {clamp[1].chi2:.1f} against "
        f"{one[1].chi2:.1f}). The clamp does not explain the experiment.",
        f"One linear parameter set cannot explain both unbalances: the linear model's reductions do not "
        f"depend on the unbalance, while the measured ones fall as it doubles; any linear model leaves "
        f"chi2 >= {floor:.1f} on both at once. The absorber behaves amplitude-dependently (friction or "
        "slip at the clamps, nonlinear damping), which the rigid-body model, whose nonlinear 1X agrees "
        "with its linear response within 1e-4, does not hold.",
        f"What the bottom/top split does respond to is where the excitation sits: omega_a with the "
        f"unbalance plane L_D free reaches the average of the two unbalances (chi2 = {shift.chi2:.1f}, the "
        f"floor {floor:.1f}) at L_D = {100 * shift.estimates['L_D']:.1f} cm instead of 15 cm; a test of "
        "the unbalance's height is the experiment that would tell.",
    )
