"""Tests of bench.cases: built-in cases against the paper, user TOML files, overrides.

Published values: Campos & Nicoletti (2014), Tables 1 and 2 and Eqs. 25-26,
DOI 10.1007/s40430-014-0161-1.
"""

import dataclasses
import json
import math
from pathlib import Path

import pytest

from bench.cases import (
    EQ26_RTOL,
    KINDS,
    PARAMETER_KEYS,
    ROD_KEYS,
    UNITS,
    Params,
    apply_overrides,
    builtin_cases,
    load_case,
    parse_override,
    rod_length,
    rod_stiffness,
    with_unbalance,
)
from bench.errors import BenchError, InputFormatError, ParameterError
from bench.units import SI_UNITS, UNIT_FACTORS

TABLE_1 = {
    "m": 30.0,
    "I_P": 0.632,
    "I_T": 3.658,
    "L": -0.007,
    "L_B": 0.46,
    "k": 2100.0,
    "k_t": 100.0,
    "d": 60.0,
    "d_t": 10.0,
    "m_D": 0.25,
    "L_D": 0.15,
    "e_D": 0.23,
    "spin_hz": 13.0,
}
TABLE_2 = TABLE_1 | {
    "m": 25.0,
    "L": -0.101,
    "m_a": 5.0,
    "L_C": 0.56,
    "k_a": 45086.8,
    "d_a": 10.0,
}
EQ_25_K_A = 33359.3  # N/m

TUNED_TOML = """\
description = "user case"
absorber = "free"
m = 25.0
I_P = 0.632
I_T = 3.658
L = -0.101
L_B = 0.46
k = 2100
k_t = 100.0
d = 60.0
d_t = 10.0
m_D = 0.5
e_D = 0.23
L_D = 0.15
spin_hz = 13.0
m_a = 5.0
L_C = 0.56
k_a = 38656.3
d_a = 10.0

[rods]
n_rods = 8
rod_diameter = 0.0025
rod_length = 0.1
E_rod = 210e9
"""


def _rod_stiffness(p: Params) -> float:
    """Total stiffness [N/m] of n clamped-clamped rods, Eq. (26): 12 E I / l^3 each."""
    area_moment = math.pi * p.rod_diameter**4 / 64.0
    return p.n_rods * 12.0 * p.E_rod * area_moment / p.rod_length**3


def _write(tmp_path: Path, text: str, name: str = "user.toml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_builtin_cases_listed() -> None:
    assert builtin_cases() == ["mistuned", "tuned", "tuned-105mm"]


@pytest.mark.parametrize("name", ["mistuned", "tuned", "tuned-105mm"])
def test_builtin_case_loads(name: str) -> None:
    p = load_case(name)
    assert p.name == name
    assert p.source == name
    assert p.description
    assert p.n_rods == 8
    assert p.rod_diameter == 0.0025
    assert p.E_rod == 210e9
    assert p.spin == pytest.approx(2 * math.pi * 13.0)


def test_mistuned_is_table_1() -> None:
    p = load_case("mistuned")
    assert {key: getattr(p, key) for key in TABLE_1} == TABLE_1
    assert p.absorber is False
    assert p.n_dof == 4
    assert p.rod_length == 0.095


def test_tuned_is_table_2() -> None:
    p = load_case("tuned")
    assert {key: getattr(p, key) for key in TABLE_2} == TABLE_2
    assert p.absorber is True
    assert p.n_dof == 6
    assert p.rod_length == 0.095


def test_tuned_105mm_is_eq_25() -> None:
    p = load_case("tuned-105mm")
    assert {key: getattr(p, key) for key in TABLE_2} == TABLE_2 | {"k_a": EQ_25_K_A}
    assert p.rod_length == 0.105
    assert "collapsed" in p.description


def test_tuned_k_a_agrees_with_eq_26() -> None:
    """Independent route: Table 2's k_a from the 95 mm rod geometry through Eq. (26)."""
    p = load_case("tuned")
    assert _rod_stiffness(p) == pytest.approx(p.k_a, abs=0.1)
    assert _rod_stiffness(p) / p.n_rods == pytest.approx(5635.8, abs=0.1)  # Sect. 8


def test_tuned_105mm_k_a_tunes_to_spin() -> None:
    """Eq. (25): k_a = m_a * omega_a^2 with omega_a the 13 Hz spin."""
    p = load_case("tuned-105mm")
    assert p.m_a is not None
    assert p.k_a == pytest.approx(p.m_a * (2 * math.pi * 13.0) ** 2, abs=1.0)
    assert p.k_a is not None
    assert p.k_a / p.n_rods == pytest.approx(4169.9, abs=0.1)  # Sect. 8


def test_tuned_absorber_frequency_is_15_1_hz() -> None:
    p = load_case("tuned")
    assert p.k_a is not None
    assert p.m_a is not None
    assert math.sqrt(p.k_a / p.m_a) / (2 * math.pi) == pytest.approx(15.1, abs=0.05)  # Sect. 8


def test_keys_and_units_cover_the_fields() -> None:
    fields = [f.name for f in dataclasses.fields(Params)]
    assert set(PARAMETER_KEYS) == set(UNITS)
    assert set(PARAMETER_KEYS) == set(fields) - {"name", "description", "absorber", "source"}
    assert [key for key in fields if key in PARAMETER_KEYS] == list(PARAMETER_KEYS)


def test_glossary_lists_every_key() -> None:
    glossary = (Path(__file__).parents[1] / "docs" / "glossary.md").read_text(encoding="utf-8")
    for key in PARAMETER_KEYS:
        assert f"| `{key}` |" in glossary, key


def test_to_dict_is_json_safe_and_round_trips() -> None:
    p = load_case("mistuned")
    data = json.loads(json.dumps(p.to_dict()))
    assert data["k_a"] is None
    assert data["absorber"] is False
    assert Params(**data) == p


def test_user_toml_loads(tmp_path: Path) -> None:
    path = _write(tmp_path, TUNED_TOML)
    p = load_case(path)
    assert p.name == "user"
    assert p.source == str(path)
    assert p.k == 2100.0
    assert isinstance(p.k, float)
    assert p.k_a == 38656.3  # Eq. 26 for its 8 rods of 2.5 mm x 100 mm
    assert p.m_D == 0.5
    assert load_case(str(path)) == p


def test_locked_user_case_may_omit_absorber_keys(tmp_path: Path) -> None:
    text = TUNED_TOML.replace('"free"', '"locked"')
    text = "\n".join(line for line in text.splitlines() if not line.startswith(("m_a", "L_C", "k_a", "d_a")))
    p = load_case(_write(tmp_path, text))
    assert p.absorber is False
    assert (p.m_a, p.L_C, p.k_a, p.d_a) == (None, None, None, None)


def test_unknown_case_name() -> None:
    with pytest.raises(
        ParameterError, match=r"unknown case 'nope': not a built-in case \(mistuned, tuned, tuned"
    ):
        load_case("nope")


def test_directory_is_not_a_case(tmp_path: Path) -> None:
    with pytest.raises(InputFormatError, match="case file is a directory, not a file"):
        load_case(tmp_path)


def test_toml_syntax_error_names_file_and_line(tmp_path: Path) -> None:
    path = _write(tmp_path, TUNED_TOML.replace("k_t = 100.0", "k_t = = 100"), "broken.toml")
    with pytest.raises(InputFormatError, match=r"broken\.toml: invalid TOML: .*line 9"):
        load_case(path)


def test_non_utf8_file(tmp_path: Path) -> None:
    path = tmp_path / "latin1.toml"
    path.write_bytes('description = "d\xe9j\xe0"\n'.encode("latin-1"))
    with pytest.raises(InputFormatError, match=r"latin1\.toml: case file is not valid UTF-8"):
        load_case(path)


def test_unknown_key(tmp_path: Path) -> None:
    path = _write(tmp_path, "omega = 3.0\n" + TUNED_TOML)
    with pytest.raises(ParameterError, match=r"unknown key\(s\) omega; allowed: description"):
        load_case(path)


def test_unknown_rod_key(tmp_path: Path) -> None:
    path = _write(tmp_path, TUNED_TOML + "yield_stress = 1e9\n")
    with pytest.raises(ParameterError, match=r"unknown key\(s\) in \[rods\] yield_stress"):
        load_case(path)


def test_rods_must_be_a_table(tmp_path: Path) -> None:
    path = _write(tmp_path, "rods = 3\n" + TUNED_TOML.split("[rods]")[0])
    with pytest.raises(ParameterError, match="rods must be a table, got 3"):
        load_case(path)


def test_missing_keys(tmp_path: Path) -> None:
    text = (
        TUNED_TOML.replace("k_a = 38656.3\n", "").replace("rod_length = 0.1\n", "").replace("m_a = 5.0\n", "")
    )
    with pytest.raises(ParameterError, match=r"missing required key\(s\) m_a, rod_length$"):
        load_case(_write(tmp_path, text))


# -- Eq. (26) in case files: k_a and the rods agree, or k_a is derived ---------------------------------


@pytest.mark.parametrize("name", ["mistuned", "tuned", "tuned-105mm"])
def test_builtin_cases_pass_the_eq26_check(name: str) -> None:
    p = load_case(name)
    if p.k_a is not None:
        assert p.k_a == pytest.approx(_rod_stiffness(p), rel=EQ26_RTOL)


def test_case_file_without_k_a_derives_it_from_the_rods(tmp_path: Path) -> None:
    """A copied case with only rod_length changed and k_a removed: k_a follows from Eq. (26)."""
    text = TUNED_TOML.replace("k_a = 38656.3\n", "").replace("rod_length = 0.1", "rod_length = 0.105")
    p = load_case(_write(tmp_path, text))
    assert p.k_a == pytest.approx(33392.78, abs=0.01)  # docs/glossary.md: 8 x 4,174.1 N/m
    assert p.k_a == pytest.approx(_rod_stiffness(p), rel=1e-12)


def test_case_file_whose_k_a_disagrees_with_its_rods_is_refused(tmp_path: Path) -> None:
    text = TUNED_TOML.replace("rod_length = 0.1", "rod_length = 0.105")  # k_a still that of 100 mm rods
    path = _write(tmp_path, text)
    match = (
        r"case 'user' \(.*user\.toml\): k_a = 38656\.3 N/m disagrees with the rods: Eq\. 26 gives "
        r"33392\.8 N/m for 8 rods of 2\.5 mm x 105 mm \(E_rod = 210 GPa\); remove k_a to derive it "
        r"from the rods, or make the two agree within 0\.2%$"
    )
    with pytest.raises(ParameterError, match=match):
        load_case(path)


def test_case_file_k_a_within_the_tolerance_is_kept(tmp_path: Path) -> None:
    k_a = 38656.3 * (1 + 0.9 * EQ26_RTOL)
    p = load_case(_write(tmp_path, TUNED_TOML.replace("k_a = 38656.3", f"k_a = {k_a!r}")))
    assert p.k_a == k_a  # as given, not re-derived
    k_a = 38656.3 * (1 + 1.1 * EQ26_RTOL)
    with pytest.raises(ParameterError, match="disagrees with the rods"):
        load_case(_write(tmp_path, TUNED_TOML.replace("k_a = 38656.3", f"k_a = {k_a!r}"), "off.toml"))


def test_locked_case_file_with_a_disagreeing_k_a_is_refused(tmp_path: Path) -> None:
    text = TUNED_TOML.replace('"free"', '"locked"').replace("k_a = 38656.3", "k_a = 45086.8")
    with pytest.raises(ParameterError, match=r"k_a = 45086\.8 N/m disagrees with the rods"):
        load_case(_write(tmp_path, text))


def test_locked_case_file_does_not_derive_k_a(tmp_path: Path) -> None:
    text = TUNED_TOML.replace('"free"', '"locked"').replace("k_a = 38656.3\n", "")
    assert load_case(_write(tmp_path, text)).k_a is None


@pytest.mark.parametrize(
    ("old", "new", "match"),
    [
        ("rod_length = 0.1", "rod_length = -0.1", r"case 'user': rod_length must be > 0 m, got -0\.1"),
        ("E_rod = 210e9", 'E_rod = "210 GPa"', r"case 'user': E_rod must be a number, got '210 GPa'"),
        ("n_rods = 8", "n_rods = 0", r"case 'user': n_rods must be > 0 1, got 0"),
    ],
)
def test_bad_rods_are_refused_before_deriving_k_a(tmp_path: Path, old: str, new: str, match: str) -> None:
    text = TUNED_TOML.replace("k_a = 38656.3\n", "").replace(old, new)
    with pytest.raises(ParameterError, match=match):
        load_case(_write(tmp_path, text))


@pytest.mark.parametrize("mode", ['"on"', "true", "[1]", None])
def test_bad_absorber_mode(tmp_path: Path, mode: str | None) -> None:
    line = 'absorber = "free"\n'
    text = TUNED_TOML.replace(line, "" if mode is None else f"absorber = {mode}\n")
    with pytest.raises(ParameterError, match=r"absorber must be one of 'locked', 'free', got"):
        load_case(_write(tmp_path, text))


def test_bad_description(tmp_path: Path) -> None:
    text = TUNED_TOML.replace('"user case"', "3")
    with pytest.raises(ParameterError, match="description must be a string, got 3"):
        load_case(_write(tmp_path, text))


@pytest.mark.parametrize(
    ("old", "new", "match"),
    [
        ("k = 2100", "k = -2100", r"case 'user': k must be > 0 N/m, got -2100.0"),
        ("d_a = 10.0", "d_a = -1.0", r"d_a must be >= 0 N s/m, got -1.0"),
        ("k_a = 38656.3", "k_a = nan", r"k_a must be finite, got nan"),
        ("m = 25.0", 'm = "25 kg"', r"m must be a number, got '25 kg'"),
        ("m = 25.0", "m = true", r"m must be a number, got True"),
        ("n_rods = 8", "n_rods = 8.5", r"n_rods must be an integer, got 8.5"),
        ("n_rods = 8", 'n_rods = "8"', r"n_rods must be an integer, got '8'"),
        ("n_rods = 8", "n_rods = 0", r"n_rods must be > 0 1, got 0"),
        ("E_rod = 210e9", "E_rod = inf", r"E_rod must be finite, got inf"),
    ],
)
def test_invalid_value_in_file(tmp_path: Path, old: str, new: str, match: str) -> None:
    assert old in TUNED_TOML
    with pytest.raises(ParameterError, match=match):
        load_case(_write(tmp_path, TUNED_TOML.replace(old, new)))


def test_integral_float_rod_count_is_accepted(tmp_path: Path) -> None:
    p = load_case(_write(tmp_path, TUNED_TOML.replace("n_rods = 8", "n_rods = 8.0")))
    assert p.n_rods == 8
    assert isinstance(p.n_rods, int)


@pytest.mark.parametrize(
    ("key", "value", "match"),
    [
        ("k_a", -1.0, r"case 'tuned': k_a must be > 0 N/m, got -1.0"),
        ("m", 0.0, r"case 'tuned': m must be > 0 kg, got 0.0"),
        ("spin_hz", -13.0, r"spin_hz must be > 0 Hz"),
        ("d", -0.1, r"d must be >= 0 N s/m, got -0.1"),
        ("d_t", math.nan, r"d_t must be finite, got nan"),
        ("L", math.inf, r"L must be finite, got inf"),
        ("rod_diameter", 0.0, r"rod_diameter must be > 0 m"),
        ("k_a", None, r"k_a \[N/m\] is required when the absorber is free"),
        ("m_a", None, r"m_a \[kg\] is required when the absorber is free"),
    ],
)
def test_post_init_validation(key: str, value: float | None, match: str) -> None:
    p = load_case("tuned")
    with pytest.raises(ParameterError, match=match):
        dataclasses.replace(p, **{key: value})


def test_absorber_must_be_bool() -> None:
    with pytest.raises(ParameterError, match="absorber must be a bool, got 'free'"):
        dataclasses.replace(load_case("tuned"), absorber="free")


def test_locked_case_with_given_absorber_values_still_checks_them() -> None:
    with pytest.raises(ParameterError, match=r"case 'mistuned': m_a must be > 0 kg, got -5.0"):
        dataclasses.replace(load_case("mistuned"), m_a=-5.0)


def test_overriding_an_absorber_key_of_a_locked_case_is_refused() -> None:
    # the 4-DOF model has no absorber: k_a, d_a, m_a, L_C would silently do nothing
    with pytest.raises(ParameterError, match=r"case 'mistuned' has a locked absorber \(4 DOF\): d_a, k_a"):
        load_case("mistuned").with_overrides(k_a=1e4, d_a=5.0)


def test_negative_l_is_allowed() -> None:
    assert load_case("mistuned").with_overrides(L=-0.5).L == -0.5


def test_params_is_frozen() -> None:
    p = load_case("tuned")
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.k = 1.0  # type: ignore[misc]


def test_with_overrides() -> None:
    p = load_case("tuned")
    q = p.with_overrides(k_a=40000.0, d_a=0.0, n_rods=6.0)
    assert (q.k_a, q.d_a, q.n_rods) == (40000.0, 0.0, 6)
    assert q.rod_length == pytest.approx(rod_length(210e9, 2.5e-3, 40000.0 / 6), rel=1e-12)  # Eq. 26
    assert isinstance(q.n_rods, int)
    assert q.name == p.name
    assert q.source == p.source
    assert p.k_a == 45086.8  # the original is untouched


def test_with_overrides_keeps_eq26() -> None:
    """Setting k_a re-derives rod_length; setting a rod key re-derives k_a; other keys leave both."""
    tuned = load_case("tuned")
    q = tuned.with_overrides(k_a=33359.3)
    assert q.k_a == 33359.3
    assert 1e3 * q.rod_length == pytest.approx(105.04, abs=0.01)  # Eq. 26 inverted, Sect. 8
    assert q.k_a == pytest.approx(_rod_stiffness(q), rel=1e-12)
    for key, value in (("rod_length", 0.105), ("rod_diameter", 3e-3), ("n_rods", 10), ("E_rod", 200e9)):
        q = tuned.with_overrides(**{key: value})
        assert q.k_a == pytest.approx(_rod_stiffness(q), rel=1e-12), key
        assert q.k_a != tuned.k_a
    q = tuned.with_overrides(m_D=0.5, d_a=20.0)
    assert (q.k_a, q.rod_length) == (tuned.k_a, tuned.rod_length)
    locked = load_case("mistuned").with_overrides(rod_length=0.105)
    assert (locked.k_a, locked.rod_length) == (None, 0.105)


def test_with_overrides_refuses_k_a_and_rod_length_together() -> None:
    with pytest.raises(
        ParameterError,
        match=r"case 'tuned': k_a and rod_length are tied by Eq\. 26 \(k_a = n_rods 12 E I / l\^3\): "
        r"give one of them, not both$",
    ):
        load_case("tuned").with_overrides(k_a=40000.0, rod_length=0.1)


def test_with_overrides_validates_before_deriving() -> None:
    with pytest.raises(ParameterError, match=r"case 'tuned': E_rod must be > 0 Pa, got -1\.0"):
        load_case("tuned").with_overrides(E_rod=-1.0)
    with pytest.raises(ParameterError, match=r"case 'tuned': n_rods must be > 0 1, got 0"):
        load_case("tuned").with_overrides(n_rods=0, k_a=4e4)


def test_eq26_functions() -> None:
    """Eq. (26) both ways, against the paper's per-rod numbers (Sect. 8)."""
    assert rod_stiffness(210e9, 2.5e-3, 0.095) == pytest.approx(5635.8, abs=0.1)
    assert rod_length(210e9, 2.5e-3, 4169.9) == pytest.approx(0.105, abs=1e-4)
    assert rod_length(210e9, 2.5e-3, rod_stiffness(210e9, 2.5e-3, 0.1)) == pytest.approx(0.1, rel=1e-12)


def test_with_overrides_unknown_key() -> None:
    with pytest.raises(ParameterError, match=r"unknown parameter\(s\) omega, zeta; allowed keys: m, I_P"):
        load_case("tuned").with_overrides(zeta=1.0, omega=2.0)


def test_with_overrides_rejects_fractional_rod_count() -> None:
    with pytest.raises(ParameterError, match=r"n_rods must be an integer, got 7\.5"):
        load_case("tuned").with_overrides(n_rods=7.5)


def test_with_unbalance() -> None:
    assert with_unbalance(load_case("mistuned"), 0.5).m_D == 0.5
    with pytest.raises(ParameterError, match=r"m_D must be > 0 kg, got 0\.0"):
        with_unbalance(load_case("mistuned"), 0.0)


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("k_a=40000", ("k_a", 40000.0)),
        (" m_D = 0.5 ", ("m_D", 0.5)),
        ("L=-0.1", ("L", -0.1)),
        ("E_rod=2.1e11", ("E_rod", 2.1e11)),
        ("rod_length=100mm", ("rod_length", 0.1)),
        ("k_a=40kN/m", ("k_a", 40000.0)),
        ("spin_hz=780rpm", ("spin_hz", 13.0)),
        ("spin_hz=13", ("spin_hz", 13.0)),
        ("m_D=250g", ("m_D", 0.25)),
        ("E_rod=210 GPa", ("E_rod", 210e9)),
        ("d_a = 20 N s/m", ("d_a", 20.0)),
        ("I_P=0.632 kg m^2", ("I_P", 0.632)),
        ("k_t=100 N m/rad", ("k_t", 100.0)),
        ("n_rods=10", ("n_rods", 10.0)),
    ],
)
def test_parse_override(text: str, expected: tuple[str, float]) -> None:
    assert parse_override(text) == expected


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("k_a", r"bad override 'k_a': expected KEY=VALUE"),
        ("=3", r"bad override '=3': expected KEY=VALUE"),
        ("omega=3", r"unknown key 'omega'; allowed keys: m, I_P, I_T"),
        ("k_a=stiff", r"k_a needs a finite number in N/m, got 'stiff'"),
        ("k_a=", r"k_a needs a finite number in N/m, got ''"),
        (
            "m_D=250 furlongs",
            r"m_D needs a finite number in kg, got '250 furlongs'; units accepted: kg, g, mg$",
        ),
        ("rod_length=95kg", r"rod_length needs a finite number in m, got '95kg'; units accepted: m, cm, mm$"),
        ("I_P=1kg", r"I_P needs a finite number in kg m\^2, got '1kg'; units accepted: kg m\^2$"),
        ("n_rods=8mm", r"n_rods needs a finite number in 1, got '8mm'$"),
        ("k_a=nan", r"k_a needs a finite number in N/m, got 'nan'"),
        ("k_a=inf", r"k_a needs a finite number"),
    ],
)
def test_parse_override_rejects(text: str, match: str) -> None:
    with pytest.raises(ParameterError, match=match):
        parse_override(text)


def test_apply_overrides() -> None:
    p = apply_overrides(load_case("tuned"), ["k_a=40000", "m_D=0.5", "k_a=41000"])
    assert p.k_a == 41000.0
    assert p.m_D == 0.5
    assert apply_overrides(p, []) == p


def test_apply_overrides_takes_units_and_keeps_eq26() -> None:
    p = apply_overrides(load_case("tuned"), ["rod_length=105mm", "m_D=500g", "spin_hz=720rpm"])
    assert (p.rod_length, p.m_D, p.spin_hz) == (pytest.approx(0.105), 0.5, pytest.approx(12.0))
    assert p.k_a == pytest.approx(_rod_stiffness(p), rel=1e-12)
    with pytest.raises(ParameterError, match=r"k_a and rod_length are tied by Eq\. 26"):
        apply_overrides(load_case("tuned"), ["k_a=40kN/m", "rod_length=100mm"])


def test_every_key_has_one_kind_and_its_unit() -> None:
    assert tuple(KINDS) == PARAMETER_KEYS
    assert {key: SI_UNITS[kind] for key, kind in KINDS.items()} == UNITS
    assert all(UNITS[key] in UNIT_FACTORS[KINDS[key]] or KINDS[key] == "dimensionless" for key in KINDS)
    assert set(ROD_KEYS) < set(PARAMETER_KEYS)


def test_apply_overrides_fails_on_bad_value() -> None:
    with pytest.raises(ParameterError, match=r"case 'tuned': k_a must be > 0 N/m, got -1\.0"):
        apply_overrides(load_case("tuned"), ["k_a=-1"])


def test_errors_are_bench_errors() -> None:
    assert issubclass(ParameterError, BenchError)
    assert issubclass(ParameterError, ValueError)
    assert issubclass(InputFormatError, ValueError)


# Rod clamp compliance, Eq. (26') of docs/model.md: k_clamp [N m/rad], omitted = perfect clamp.


def _clamped_rods(p: Params) -> float:
    """Total stiffness [N/m] of n rods with the clamp, Eq. (26'): 12 E I / l^3 (1 + phi) / (1 + 4 phi)."""
    phi = p.E_rod * math.pi * p.rod_diameter**4 / 64.0 / (p.k_clamp * p.rod_length)
    return _rod_stiffness(p) * (1.0 + phi) / (1.0 + 4.0 * phi)


def test_builtin_cases_have_a_perfect_clamp() -> None:
    for name in builtin_cases():
        p = load_case(name)
        assert p.k_clamp is None
        assert json.loads(json.dumps(p.to_dict(), allow_nan=False))["k_clamp"] is None
    assert "k_clamp" in ROD_KEYS
    assert KINDS["k_clamp"] == "angular_stiffness"
    assert UNITS["k_clamp"] == "N m/rad"


def test_with_overrides_k_clamp_re_derives_k_a_and_k_a_re_derives_the_length() -> None:
    tuned = load_case("tuned")
    q = tuned.with_overrides(k_clamp=30.0)
    assert (q.k_clamp, q.rod_length) == (30.0, tuned.rod_length)
    assert q.k_a == pytest.approx(_clamped_rods(q), rel=1e-12)
    assert q.k_a == pytest.approx(8 * rod_stiffness(210e9, 2.5e-3, 0.095, 30.0), rel=1e-12)
    assert q.k_a < tuned.k_a
    r = q.with_overrides(k_a=EQ_25_K_A)  # the clamp stays, the rods that give k_a with it are shorter
    assert (r.k_a, r.k_clamp) == (EQ_25_K_A, 30.0)
    assert r.k_a == pytest.approx(_clamped_rods(r), rel=1e-12)
    assert r.rod_length < tuned.with_overrides(k_a=EQ_25_K_A).rod_length
    both = tuned.with_overrides(k_a=EQ_25_K_A, k_clamp=30.0)  # k_a with a new clamp: the length follows
    assert both.rod_length == pytest.approx(r.rod_length, rel=1e-12)
    for key, value in (("rod_length", 0.105), ("rod_diameter", 3e-3), ("n_rods", 10), ("E_rod", 200e9)):
        s = q.with_overrides(**{key: value})
        assert s.k_a == pytest.approx(_clamped_rods(s), rel=1e-12), key
    perfect = q.with_overrides(k_clamp=math.inf)
    assert perfect.k_clamp is None
    assert perfect.k_a == pytest.approx(_rod_stiffness(perfect), rel=1e-12)
    locked = load_case("mistuned").with_overrides(k_clamp=30.0)
    assert (locked.k_a, locked.k_clamp) == (None, 30.0)


@pytest.mark.parametrize("value", [0.0, -5.0, math.nan, -math.inf])
def test_k_clamp_must_be_positive_or_the_perfect_clamp(value: float) -> None:
    message = r"case 'tuned': k_clamp must be .*\(omit it or give inf for a perfect clamp\), got"
    with pytest.raises(ParameterError, match=message):
        load_case("tuned").with_overrides(k_clamp=value)


def test_params_with_a_clamp_round_trip_through_json() -> None:
    p = load_case("tuned").with_overrides(k_clamp=30.0)
    doc = json.loads(json.dumps(p.to_dict(), allow_nan=False))
    assert Params(**doc) == p
    q = load_case("tuned")
    assert Params(**json.loads(json.dumps(q.to_dict(), allow_nan=False))) == q
    assert dataclasses.replace(q, k_clamp=math.inf) == q  # inf is stored as None


def test_case_file_with_k_clamp(tmp_path: Path) -> None:
    """A [rods] k_clamp loads; the Eq. 26 check of a stated k_a uses the compliant rods (Eq. 26')."""
    clamped = TUNED_TOML.replace("E_rod = 210e9\n", "E_rod = 210e9\nk_clamp = 30.0\n")
    with pytest.raises(
        ParameterError,
        match=r"k_a = 38656\.3 N/m disagrees with the rods: Eq\. 26 gives 28\d{3}\.\d N/m for 8 rods of "
        r"2\.5 mm x 100 mm \(E_rod = 210 GPa, k_clamp = 30 N m/rad \(Eq\. 26'\)\)",
    ):
        load_case(_write(tmp_path, clamped))  # the perfect clamp's k_a no longer matches
    derived = load_case(_write(tmp_path, clamped.replace("k_a = 38656.3\n", ""), "derived.toml"))
    assert derived.k_clamp == 30.0
    assert derived.k_a == pytest.approx(_clamped_rods(derived), rel=1e-12)
    stated = clamped.replace("k_a = 38656.3", f"k_a = {derived.k_a:.1f}")
    assert load_case(_write(tmp_path, stated, "stated.toml")).k_a == pytest.approx(derived.k_a, abs=0.05)
    spelled_inf = TUNED_TOML.replace("E_rod = 210e9\n", "E_rod = 210e9\nk_clamp = inf\n")
    (tmp_path / "omitted").mkdir()
    with_inf = load_case(_write(tmp_path, spelled_inf, "same.toml"))
    omitted = load_case(_write(tmp_path / "omitted", TUNED_TOML, "same.toml"))
    assert dataclasses.replace(with_inf, source="") == dataclasses.replace(omitted, source="")
    bad = clamped.replace("k_clamp = 30.0", "k_clamp = -1.0").replace("k_a = 38656.3\n", "")
    with pytest.raises(ParameterError, match=r"k_clamp must be > 0 N m/rad \(omit it or give inf"):
        load_case(_write(tmp_path, bad, "bad.toml"))


def test_set_k_clamp_parses_units_and_inf() -> None:
    assert parse_override("k_clamp=30") == ("k_clamp", 30.0)
    assert parse_override("k_clamp=30 N m/rad") == ("k_clamp", 30.0)
    assert parse_override("k_clamp=inf") == ("k_clamp", math.inf)
    assert parse_override("k_clamp=Infinity") == ("k_clamp", math.inf)
    p = apply_overrides(load_case("tuned"), ["k_clamp=30", "k_clamp=inf"])  # the last one wins
    assert p.k_clamp is None
    with pytest.raises(ParameterError, match=r"k_clamp needs a finite number in N m/rad, got 'inf Nm'"):
        parse_override("k_clamp=inf Nm")
    with pytest.raises(ParameterError, match=r"k_a needs a finite number in N/m, got 'inf'"):
        parse_override("k_a=inf")  # only the clamp has a meaningful infinity
