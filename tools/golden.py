"""Golden values of the paper cases: the key numbers of the bench, kept in ``tests/golden/*.json``.

The golden tier of the tests (``docs/STYLE``: published values, independent routes, golden files). Each
section below recomputes one group of results through bench's public Python API and writes it as one JSON
file; ``tests/test_golden.py`` recomputes every section and compares it with the stored file, so that a
change in any of these numbers shows in review as a diff of ``tests/golden/``.

Regenerate (after a change that is *meant* to move a number; review the diff, say why in the commit)::

    make golden                       # = .venv/bin/python -m tools.golden --write
    .venv/bin/python -m tools.golden  # compare only: prints every difference, exit status 1 if any

Sections (one file each):

``operating_point``
    The linear response at the 13 Hz spin at A, B and the absorber (per unit unbalance, orbit radius,
    phase, whirl), whirl mode and rod stress: ``mistuned``, ``tuned``, ``tuned-105mm`` at 250 g and 500 g,
    both formulations.
``landmarks``
    Resonances, anti-resonances and ``|A| = |B|`` crossings of the unbalance response (default sweep).
``campbell``
    Critical speeds on the ``bench campbell`` default grid and the natural frequencies at 13 Hz.
``steady``
    The nonlinear periodic steady state's 1X orbit radii against the linear ones, with the rod stress,
    both formulations.
``records``
    Simulated records (seed 1; ``mistuned`` 250 g, ``tuned`` 500 g, the paper's 1 kHz, 3 s DAQ) through
    the orbit pipeline: 1X semi-axes, precession, Smax(pk), phase, whirl mode, speed; and the comparison
    of the two (reductions per plane, warnings).
``design``
    ``bench design --case tuned`` with its defaults (rod lengths 80-130 mm in 501 steps, 500 g, top plane)
    and the same search with ``--target-both``.
``reproduce``
    The numbers of ``bench reproduce``'s ``summary.json`` (the four records with seeds 2014-2017), without
    the files and figures; ``bench_version`` is left out so that a version bump is not a golden change.

Tolerances (:data:`TOLERANCES`, relative ``rtol`` and absolute ``atol`` in the stored unit; a float passes
when ``|new - old| <= atol + rtol |old|``; strings, booleans, integers and None must be equal):

* direct linear algebra (operating point, Campbell, harmonic balance converged to a 1e-11 residual, the
  linear design search): ``rtol = 1e-9``, about 1e5 times the rounding of a different BLAS, and far
  below any change a reviewer would care about;
* the nonlinear steady state: ``atol = 1e-10`` besides, because its ``relative_difference`` (nonlinear /
  linear - 1, about 1e-7) is a difference of two numbers each good to ~1e-13;
* landmarks and the design (its second resonance is a landmark): ``atol = 2e-7 Hz`` besides, because
  extrema are refined by a bounded scalar search that stops at ``xatol = 1e-7 Hz`` (a different rounding
  of the response can end the search elsewhere inside that tolerance);
* simulated records and what is computed from them (``records``, ``reproduce``): ``rtol = 1e-7`` and
  ``atol = 1e-5`` (mm, deg, %, Hz): the pipeline's speed estimate is the same kind of bounded search
  (``xatol = 1e-7 Hz``), and the reductions in % are differences of nearly equal numbers.

Every bench name this module uses is imported in the one block below, so that a rename in the package
is one edit here.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any, cast

import numpy as np

# --- the public API read by the golden tier (one place: a rename in bench is one edit here) -----------
from bench.cases import load_case, with_unbalance
from bench.compare import compare_runs
from bench.design import DesignSpace, design_absorber, parse_values
from bench.model.absorber import DEFAULT_YIELD
from bench.model.eom import FORMULATIONS, Formulation
from bench.model.response import campbell, landmarks, unbalance_response
from bench.operating import nonlinear_check, operating_point
from bench.outputs import json_dumps, jsonable
from bench.paper import load_paper_values
from bench.reproduce import CASES as REPRODUCE_CASES
from bench.reproduce import UNBALANCES_KG as REPRODUCE_UNBALANCES_KG
from bench.reproduce import Run, paper_comparison
from bench.signal.orbits import Orbits
from bench.signal.pipeline import record_orbits
from bench.simulate import default_output_name, simulate_record

# --------------------------------------------------------------------------------------------------------

#: where the golden files live
GOLDEN_DIR = Path(__file__).resolve().parents[1] / "tests" / "golden"
#: how to regenerate them (written into every file)
REGENERATE = "make golden  (= .venv/bin/python -m tools.golden --write); review the diff of tests/golden/"
#: the paper's cases and unbalances [kg]
CASES = ("mistuned", "tuned", "tuned-105mm")
UNBALANCES_KG = (0.25, 0.5)
#: both formulations of the equations of motion
FORMS = cast(tuple[Formulation, ...], FORMULATIONS)
#: the simulated records of the ``records`` section: (case, unbalance [kg]), and their noise seed
RECORDS = (("mistuned", 0.25), ("tuned", 0.5))
RECORD_SEED = 1
#: ``bench reproduce``'s default base seed (run i gets ``seed + i``)
REPRODUCE_SEED = 2014
#: ``bench campbell``'s default spin grid [Hz]: start, stop, count
CAMPBELL_SWEEP = (0.1, 30.0, 300)
#: ``bench design``'s default rod lengths (as the option text) and their count
DESIGN_LENGTHS = ("80mm:130mm", 501)

_LINEAR = {"rtol": 1e-9, "atol": 0.0}
_RECORDS = {"rtol": 1e-7, "atol": 1e-5}
#: section -> tolerances of its floats (see the module docstring for why)
TOLERANCES: dict[str, dict[str, float]] = {
    "operating_point": _LINEAR,
    "landmarks": {"rtol": 1e-9, "atol": 2e-7},
    "campbell": _LINEAR,
    "steady": {"rtol": 1e-9, "atol": 1e-10},
    "records": _RECORDS,
    "design": {"rtol": 1e-9, "atol": 2e-7},
    "reproduce": _RECORDS,
}


def _operating_point() -> dict[str, Any]:
    """13 Hz linear response at A, B and the absorber, whirl mode and rod stress (mm, deg, Pa)."""
    return {
        f"{case} {1e3 * m_D:.0f} g {form}": operating_point(
            with_unbalance(load_case(case), m_D), formulation=form
        ).to_dict()
        for case in CASES
        for m_D in UNBALANCES_KG
        for form in FORMS
    }


def _landmarks() -> dict[str, Any]:
    """Landmarks of the unbalance response over the default sweep [Hz]."""
    return {case: landmarks(unbalance_response(load_case(case))).to_dict() for case in CASES}


def _campbell() -> dict[str, Any]:
    """Critical speeds [Hz] and the damped natural frequencies at the spin [Hz, -]."""
    out: dict[str, Any] = {}
    for case in CASES:
        p = load_case(case)
        for form in FORMS:
            grid = np.linspace(*CAMPBELL_SWEEP[:2], CAMPBELL_SWEEP[2])
            at_spin = campbell(p, [p.spin_hz], formulation=form)
            out[f"{case} {form}"] = {
                "critical_speeds_hz": campbell(p, grid, formulation=form).critical_speeds_hz(),
                "spin_hz": p.spin_hz,
                "frequency_hz": at_spin.frequency_hz[0],
                "damping_ratio": at_spin.damping_ratio[0],
                "forward": at_spin.forward[0],
            }
    return out


def _steady() -> dict[str, Any]:
    """1X radii of the nonlinear periodic steady state against the linear ones (mm), rod stress (Pa).

    The solver's own record (iterations, final residual) is left out: it is rounding-level noise.
    """
    out: dict[str, Any] = {}
    for case in CASES:
        for m_D in UNBALANCES_KG:
            for form in FORMS:
                check = nonlinear_check(with_unbalance(load_case(case), m_D), formulation=form).to_dict()
                del check["solver"]
                out[f"{case} {1e3 * m_D:.0f} g {form}"] = check
    return out


def _orbit_results(orbits: Orbits) -> dict[str, Any]:
    """What ``bench orbits`` reports of a record, without the harmonics table and the settings."""
    keys = ("semi_major_mm", "semi_minor_mm", "precession", "smax_mm", "phase_deg")
    doc = orbits.to_dict()
    return {
        "speed_hz": doc["speed_hz"],
        "whirl_mode": doc["whirl_mode"],
        "ratio": doc["ratio"],
        "phase_difference_deg": doc["phase_difference_deg"],
        "planes": {name: {k: plane[k] for k in keys} for name, plane in doc["planes"].items()},
    }


def _records() -> dict[str, Any]:
    """Seeded virtual records through the orbit pipeline, and their comparison."""
    runs = []
    for case, m_D in RECORDS:
        p = with_unbalance(load_case(case), m_D)
        rec = simulate_record(p, seed=RECORD_SEED)
        runs.append((record_orbits(rec), rec, default_output_name(p)))
    comparison = compare_runs(runs[0], runs[1]).to_dict()
    return {
        "seed": RECORD_SEED,
        "orbits": {label: _orbit_results(orbits) for orbits, _, label in runs},
        "compare": {key: comparison[key] for key in ("planes", "whirl_mode", "warnings", "forced")},
    }


def _design() -> dict[str, Any]:
    """The default ``bench design --case tuned`` optimum, for the top plane and for both planes."""
    p = load_case("tuned")
    text, count = DESIGN_LENGTHS
    space = DesignSpace.around(p, rod_length=parse_values(text, "length", count=count))
    out = {}
    for target in ("top", "both"):
        doc = design_absorber(p, space, target=target).to_dict()
        del doc["params"]  # the whole case; its design variables are in doc["design"]
        out[target] = doc
    return out


def _reproduce() -> dict[str, Any]:
    """``bench reproduce``'s summary numbers, computed as it does (no files, no figures)."""
    runs: dict[tuple[str, float], Run] = {}
    for i, (case, m_D) in enumerate((c, m) for c in REPRODUCE_CASES for m in REPRODUCE_UNBALANCES_KG):
        p = with_unbalance(load_case(case), m_D)
        rec = simulate_record(p, seed=REPRODUCE_SEED + i)
        runs[(case, m_D)] = Run(
            params=p, record=rec, orbits=record_orbits(rec), path=Path(default_output_name(p))
        )

    def run(case: str, m_D: float) -> tuple[Orbits, Any, str]:
        r = runs[(case, m_D)]
        return r.orbits, r.record, r.path.name

    comparisons = {m: compare_runs(run("mistuned", m), run("tuned", m)) for m in REPRODUCE_UNBALANCES_KG}
    summary = paper_comparison(runs, comparisons, load_paper_values(), yield_strength=DEFAULT_YIELD)
    summary.pop("bench_version")
    return summary


#: section name -> function computing it (JSON-safe after :func:`bench.outputs.jsonable`)
SECTIONS: dict[str, Callable[[], dict[str, Any]]] = {
    "operating_point": _operating_point,
    "landmarks": _landmarks,
    "campbell": _campbell,
    "steady": _steady,
    "records": _records,
    "design": _design,
    "reproduce": _reproduce,
}


def compute(section: str) -> dict[str, Any]:
    """The golden document of one section, as written to ``tests/golden/<section>.json``.

    Parameters
    ----------
    section : str
        A key of :data:`SECTIONS`.

    Returns
    -------
    dict
        ``{"about", "regenerate", "tolerance", "values"}``; ``values`` is JSON-safe (NaN as None), in the
        units of the keys (mm, deg, Hz, Pa, %).
    """
    if section not in SECTIONS:
        raise KeyError(f"unknown golden section {section!r}; expected one of {', '.join(SECTIONS)}")
    return {
        "about": f"golden values of bench, section {section!r} (tools/golden.py says what and why)",
        "regenerate": REGENERATE,
        "tolerance": TOLERANCES[section],
        "values": jsonable(SECTIONS[section]()),
    }


def path_of(section: str, directory: Path = GOLDEN_DIR) -> Path:
    """The golden file of ``section`` in ``directory``."""
    return directory / f"{section}.json"


def load(section: str, directory: Path = GOLDEN_DIR) -> dict[str, Any]:
    """The stored golden document of ``section``."""
    with path_of(section, directory).open(encoding="utf-8") as f:
        doc: dict[str, Any] = json.load(f)
    return doc


def differences(old: Any, new: Any, *, rtol: float, atol: float, where: str = "") -> list[str]:
    """Every place where ``new`` differs from ``old`` beyond the tolerances, as ``path: old -> new``.

    Parameters
    ----------
    old, new : JSON-safe values
        The stored and the recomputed document (dicts, lists, str, bool, int, float, None).
    rtol, atol : float
        A float passes when ``|new - old| <= atol + rtol |old|`` [-, unit of the value]; anything else
        must be equal (a bool is not a number here).
    where : str
        Path of ``old`` in the document (for the messages).

    Returns
    -------
    list of str
        Empty when the documents agree.

    Examples
    --------
    >>> differences({"a": [1.0, "x"]}, {"a": [1.0 + 1e-12, "x"]}, rtol=1e-9, atol=0.0)
    []
    >>> differences({"a": 1.0, "b": True}, {"a": 1.1, "b": 1}, rtol=1e-9, atol=0.0)
    ['a: 1.0 -> 1.1', 'b: True -> 1']
    """
    here = where or "."
    if isinstance(old, Mapping) and isinstance(new, Mapping):
        out = [f"{where}.{k}: missing" if where else f"{k}: missing" for k in old if k not in new]
        out += [f"{where}.{k}: new key" if where else f"{k}: new key" for k in new if k not in old]
        for k in old:
            if k in new:
                sub = f"{where}.{k}" if where else str(k)
                out += differences(old[k], new[k], rtol=rtol, atol=atol, where=sub)
        return out
    if isinstance(old, list) and isinstance(new, list):
        if len(old) != len(new):
            return [f"{here}: {len(old)} items -> {len(new)} items"]
        out = []
        for i, (a, b) in enumerate(zip(old, new, strict=True)):
            out += differences(a, b, rtol=rtol, atol=atol, where=f"{where}[{i}]")
        return out
    numbers = (int, float)
    if (
        isinstance(old, numbers)
        and isinstance(new, numbers)
        and not isinstance(old, bool)
        and not isinstance(new, bool)
        and (isinstance(old, float) or isinstance(new, float))
    ):
        if abs(new - old) <= atol + rtol * abs(old):
            return []
        return [f"{here}: {old!r} -> {new!r}"]
    if type(old) is type(new) and old == new:
        return []
    return [f"{here}: {old!r} -> {new!r}"]


def check(section: str, directory: Path = GOLDEN_DIR, document: Mapping[str, Any] | None = None) -> list[str]:
    """Differences between the stored golden file of ``section`` and a fresh computation.

    Parameters
    ----------
    section : str
        A key of :data:`SECTIONS`.
    directory : pathlib.Path
        Where the golden files are.
    document : mapping, optional
        The recomputed document (:func:`compute` is called otherwise).

    Returns
    -------
    list of str
        Empty when they agree; a changed tolerance or header is a difference too.
    """
    new = compute(section) if document is None else document
    old = load(section, directory)
    tol = TOLERANCES[section]
    out = [f"{k}: {old.get(k)!r} -> {new[k]!r}" for k in ("tolerance",) if old.get(k) != new[k]]
    return out + differences(old["values"], new["values"], rtol=tol["rtol"], atol=tol["atol"])


def write(section: str, directory: Path = GOLDEN_DIR) -> Path:
    """Recompute ``section`` and write its golden file (replacing the old one); return the path."""
    path = path_of(section, directory)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json_dumps(compute(section)) + "\n", encoding="utf-8")
    return path


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: compare every section with its golden file, or ``--write`` them anew."""
    parser = argparse.ArgumentParser(prog="python -m tools.golden", description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true", help="regenerate tests/golden/*.json")
    parser.add_argument(
        "sections", nargs="*", metavar="SECTION", help=f"default: all of {', '.join(SECTIONS)}"
    )
    args = parser.parse_args(argv)
    unknown = [s for s in args.sections if s not in SECTIONS]
    if unknown:
        parser.error(f"unknown section(s) {', '.join(unknown)}; expected {', '.join(SECTIONS)}")
    status = 0
    for section in args.sections or SECTIONS:
        if args.write:
            print(f"wrote {write(section)}")
            continue
        found = check(section)
        status |= bool(found)
        print(f"{section}: " + ("ok" if not found else f"{len(found)} difference(s)"))
        for line in found:
            print(f"  {line}")
    return status


if __name__ == "__main__":
    sys.exit(main())
