"""The CLI's unit rule: quantities take units; a bare number only where its unit is obvious and documented.

Bare numbers are Hz for speeds and frequencies, counts as is, zero in any unit, SI for ``--set``,
``--vary`` and ``--damping``; any other bare number is refused in one line with a hint. ``--set`` takes
units like ``--vary`` and keeps ``k_a`` and the rods tied by Eq. (26).
"""

import math
import os
from importlib import resources
from pathlib import Path

import pytest

from bench.cases import EQ26_RTOL, load_case, rod_stiffness


@pytest.fixture
def in_tmp(tmp_path):
    cwd = Path.cwd()
    os.chdir(tmp_path)
    yield tmp_path
    os.chdir(cwd)


HINT = "needs a unit (a bare number is taken as Hz only for speeds and frequencies): did you mean"


@pytest.mark.parametrize(
    ("command", "args", "hint"),
    [
        ("response", ["--case", "tuned", "--unbalance", "250"], "250g?"),
        ("response", ["--case", "tuned", "--unbalance", "0.5"], "0.5kg?"),
        ("response", ["--case", "tuned", "--yield", "1.5"], "1.5GPa?"),
        ("response", ["--case", "tuned", "--yield", "1500"], "1500MPa?"),
        ("record", ["--case", "tuned", "--duration", "3"], "3s?"),
        ("record", ["--case", "tuned", "--iepe-tau", "1"], "1s?"),
        ("record", ["--case", "tuned", "--noise", "10"], "10ug/rtHz?"),
        ("record", ["--case", "tuned", "--sensitivity", "100"], "100mV/g?"),
        ("record", ["--case", "tuned", "--radius", "0.25"], "0.25m?"),
        ("record", ["--case", "tuned", "--range", "2"], "2V?"),
        ("design", ["--unbalance", "500"], "500g?"),
        ("design", ["--diameter", "2.5"], "2.5mm?"),
        ("design", ["--length", "80:130mm"], "80mm?"),
        ("design", ["--ring-mass", "5"], "5g?"),
        ("sweep", ["--case", "tuned", "--vary", "d_a=5,10", "--unbalance", "500"], "500g?"),
    ],
)
def test_bare_number_is_refused_with_a_hint(bench, in_tmp, command, args, hint) -> None:
    result = bench(command, *args)
    option = next(a for a in reversed(args) if a.startswith("--"))
    bench.assert_error(result, option, HINT, hint)
    assert result.stderr.rstrip().endswith(hint)


def test_unbalance_250_message(bench) -> None:
    """The issue's example, word for word."""
    result = bench("response", "--case", "tuned", "--unbalance", "250")
    assert result.stderr == (
        "Error: Invalid value for '--unbalance': '250' needs a unit (a bare number is taken as Hz only "
        "for speeds and frequencies): did you mean 250g?\n"
    )
    assert result.exit_code == 2


@pytest.mark.parametrize(
    ("args", "value"),
    [
        (["--spin", "12"], lambda d: d["params"]["spin_hz"] == pytest.approx(12.0)),  # Hz
        (["--spin", "720rpm"], lambda d: d["params"]["spin_hz"] == pytest.approx(12.0)),
        (["--sweep", "1:30:5"], lambda d: d["spin_hz"] == pytest.approx([1.0, 8.25, 15.5, 22.75, 30.0])),
        (["--yield", "1GPa"], lambda d: d["rod_stress"]["yield_strength_pa"] == pytest.approx(1e9)),
        (["--unbalance", "500g"], lambda d: d["unbalance_kg"] == pytest.approx(0.5)),
    ],
)
def test_bare_hz_and_units_are_accepted(bench, args, value) -> None:
    assert value(bench.json("response", "--case", "tuned", *args))


def test_bare_zero_needs_no_unit(bench, in_tmp) -> None:
    """Zero is zero in every unit: ``--iepe-tau 0`` (DC coupled), ``--yield 0`` reaches the > 0 check."""
    bench.assert_error(bench("response", "--case", "tuned", "--yield", "0"), "--yield", "> 0")
    doc = bench.json("record", "--case", "tuned", "--iepe-tau", "0", "--duration", "0.5s", "-o", "dc.h5")
    assert (in_tmp / "dc.h5").is_file()
    assert doc


def test_design_damping_and_rods_take_bare_numbers(bench) -> None:
    """``--damping`` is documented in N s/m and ``--rods`` is a count: bare numbers are fine."""
    doc = bench.json(
        "design", "--damping", "10", "--rods", "8", "--length", "94mm:96mm:3", "--safety-factor", "1",
        "--no-confirm",
    )  # fmt: skip
    assert doc


@pytest.mark.parametrize(
    ("sets", "expected"),
    [
        (["rod_length=100mm"], {"rod_length": 0.1}),
        (["rod_length=0.1"], {"rod_length": 0.1}),  # plain SI
        (["k_a=40kN/m"], {"k_a": 40000.0}),
        (["spin_hz=780rpm"], {"spin_hz": 13.0}),
        (["d_a=20 N s/m", "n_rods=10"], {"d_a": 20.0, "n_rods": 10}),
        (["E_rod=200GPa"], {"E_rod": 200e9}),
    ],
)
def test_set_takes_units_and_keeps_eq26(bench, sets, expected) -> None:
    args = [a for s in sets for a in ("--set", s)]
    params = bench.json("response", "--case", "tuned", *args)["params"]
    for key, value in expected.items():
        assert params[key] == pytest.approx(value, rel=1e-12), key
    area = math.pi * params["rod_diameter"] ** 4 / 64
    k_a = params["n_rods"] * 12 * params["E_rod"] * area / params["rod_length"] ** 3  # Eq. (26)
    assert params["k_a"] == pytest.approx(k_a, rel=EQ26_RTOL)  # re-derived, or the case's (tuned: 5e-7)


def test_set_rod_length_re_derives_k_a(bench) -> None:
    params = bench.json("response", "--case", "tuned", "--set", "rod_length=105mm")["params"]
    assert params["k_a"] == pytest.approx(8 * rod_stiffness(210e9, 2.5e-3, 0.105), rel=1e-12)
    assert params["k_a"] != load_case("tuned").k_a


def test_set_k_clamp_re_derives_k_a_and_inf_restores_the_perfect_clamp(bench) -> None:
    params = bench.json("response", "--case", "tuned", "--set", "k_clamp=30 N m/rad")["params"]
    assert params["k_clamp"] == 30.0
    assert params["k_a"] == pytest.approx(8 * rod_stiffness(210e9, 2.5e-3, 0.095, 30.0), rel=1e-12)  # Eq. 26'
    params = bench.json("response", "--case", "tuned", "--set", "k_clamp=inf")["params"]
    assert params["k_clamp"] is None  # JSON null: the perfect clamp
    assert params["k_a"] == pytest.approx(8 * rod_stiffness(210e9, 2.5e-3, 0.095), rel=1e-12)


@pytest.mark.parametrize(
    ("sets", "needles"),
    [
        (["k_a=40kN/m", "rod_length=100mm"], ["k_a and rod_length are tied by Eq. 26", "not both"]),
        (["rod_length=95 kg"], ["bad override 'rod_length=95 kg'", "units accepted: m, cm, mm"]),
        (["spin_hz=13 furlongs"], ["spin_hz", "units accepted: Hz"]),
    ],
)
def test_set_errors(bench, sets, needles) -> None:
    args = [a for s in sets for a in ("--set", s)]
    bench.assert_error(bench("response", "--case", "tuned", *args), *needles)


def test_case_file_with_disagreeing_k_a_is_one_line(bench, tmp_path) -> None:
    tuned = resources.files("bench").joinpath("data", "cases", "tuned.toml").read_text(encoding="utf-8")
    copied = tmp_path / "longer.toml"
    copied.write_text(tuned.replace("rod_length = 0.095", "rod_length = 0.100"), encoding="utf-8")
    bench.assert_error(
        bench("response", "--case", str(copied)),
        "longer.toml",
        "k_a = 45086.8 N/m disagrees with the rods",
        "remove k_a to derive it from the rods",
    )
    copied.write_text(
        "\n".join(line for line in tuned.splitlines() if not line.startswith("k_a")).replace(
            "rod_length = 0.095", "rod_length = 0.100"
        ),
        encoding="utf-8",
    )
    params = bench.json("response", "--case", str(copied))["params"]
    assert params["k_a"] == pytest.approx(8 * rod_stiffness(210e9, 2.5e-3, 0.1), rel=1e-12)
