"""Tests of bench.units: quantity and range parsing at the edges."""

import math
import re

import pytest

from bench.errors import BenchError, UnitError
from bench.units import (
    ACCELERATION_UNITS,
    BARE_UNITS,
    COLUMN_ACCELERATION_UNITS,
    COLUMN_UNITS,
    G_N,
    SI_UNITS,
    UNIT_FACTORS,
    UNIT_LABELS,
    VOLTAGE_UNITS,
    Kind,
    parse_quantity,
    parse_range,
)


@pytest.mark.parametrize(
    ("text", "kind", "expected"),
    [
        ("250g", "mass", 0.25),
        ("250 g", "mass", 0.25),
        ("0.5kg", "mass", 0.5),
        ("500 mg", "mass", 5e-4),
        ("95mm", "length", 0.095),
        ("9.5 cm", "length", 0.095),
        ("0.46 m", "length", 0.46),
        ("13Hz", "frequency", 13.0),
        ("13 hz", "frequency", 13.0),
        ("1 kHz", "frequency", 1000.0),
        ("780 rpm", "frequency", 13.0),
        (f"{2 * math.pi * 13} rad/s", "frequency", 13.0),
        ("210 GPa", "stress", 210e9),
        ("250 MPa", "stress", 250e6),
        ("3 kPa", "stress", 3e3),
        ("7 Pa", "stress", 7.0),
        ("2100 N/m", "stiffness", 2100.0),
        ("45.0868 kN/m", "stiffness", 45086.8),
        ("60 N s/m", "damping", 60.0),
        ("60 Ns/m", "damping", 60.0),
        ("60 N  s/m", "damping", 60.0),
        ("3 s", "time", 3.0),
        ("1 ms", "time", 1e-3),
        ("10 V", "voltage", 10.0),
        ("250 mV", "voltage", 0.25),
        ("100 mV/g", "sensitivity", 0.1 / 9.80665),
        ("1 V/g", "sensitivity", 1 / 9.80665),
        ("0.0102 V/(m/s^2)", "sensitivity", 0.0102),
        ("10.2 mV/(m/s^2)", "sensitivity", 0.0102),
        ("0.5", "dimensionless", 0.5),
        ("-0.101", "length", -0.101),
        ("2.1e3", "stiffness", 2100.0),
        ("  .5 kg ", "mass", 0.5),
        (2100, "stiffness", 2100.0),
        (0.25, "mass", 0.25),
    ],
)
def test_parse_quantity_to_si(text: str | float, kind: Kind, expected: float) -> None:
    assert parse_quantity(text, kind) == pytest.approx(expected, rel=1e-12)


def test_every_kind_has_an_si_unit() -> None:
    assert set(SI_UNITS) == set(UNIT_FACTORS)


@pytest.mark.parametrize(
    ("text", "kind", "match"),
    [
        ("", "mass", r"cannot parse '' as mass: expected a plain number in kg or .*g, mg"),
        ("   ", "length", r"cannot parse '   ' as length"),
        ("abc", "mass", r"cannot parse 'abc' as mass.*kg, g, mg"),
        ("nan", "mass", r"cannot parse 'nan' as mass"),
        ("inf Hz", "frequency", r"cannot parse 'inf Hz' as frequency"),
        ("1e999", "stress", r"'1e999' as stress: value must be finite"),
        (math.nan, "mass", r"cannot parse nan as mass: value must be finite"),
        (math.inf, "length", r"value must be finite"),
        ("250 G", "mass", r"unknown unit 'G'; expected .*kg, g, mg"),
        ("13 MHz", "frequency", r"unknown unit 'MHz'.*Hz, hz, kHz, rpm, rad/s"),
        ("10 MV", "voltage", r"unknown unit 'MV'.*V, mV"),
        ("95 mm", "mass", r"'95 mm' as mass: unknown unit 'mm'"),
        ("1 N m/rad", "stiffness", r"unknown unit 'N m/rad'.*N/m, kN/m"),
        ("5 %", "dimensionless", r"unknown unit '%'; expected a plain number"),
        ("1 2 kg", "mass", r"unknown unit '2 kg'"),
        (True, "mass", r"cannot parse True as mass"),
    ],
)
def test_parse_quantity_rejects(text: str | float, kind: Kind, match: str) -> None:
    with pytest.raises(UnitError, match=match):
        parse_quantity(text, kind)


def test_parse_quantity_unknown_kind() -> None:
    with pytest.raises(UnitError, match=r"unknown quantity kind 'speed'; expected one of mass"):
        parse_quantity("1", "speed")


def test_unit_error_is_a_value_error() -> None:
    with pytest.raises(ValueError, match="cannot parse"):
        parse_quantity("x", "mass")
    assert issubclass(UnitError, BenchError)


@pytest.mark.parametrize(
    ("text", "kind", "expected"),
    [
        ("1Hz:30Hz:500", "frequency", (1.0, 30.0, 500)),
        ("1:30:2", "frequency", (1.0, 30.0, 2)),
        (" 60 rpm : 1800 rpm : 3 ", "frequency", (1.0, 30.0, 3)),
        ("90mm:0.11:21", "length", (0.09, 0.11, 21)),
    ],
)
def test_parse_range(text: str, kind: Kind, expected: tuple[float, float, int]) -> None:
    start, stop, count = parse_range(text, kind)
    assert start == pytest.approx(expected[0], rel=1e-12)
    assert stop == pytest.approx(expected[1], rel=1e-12)
    assert count == expected[2]
    assert isinstance(count, int)


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("1Hz:30Hz", r"cannot parse range '1Hz:30Hz': expected START:STOP:COUNT"),
        ("1:2:3:4", r"expected START:STOP:COUNT"),
        ("1Hz:30Hz:1", r"COUNT must be an integer >= 2, got 1"),
        ("1Hz:30Hz:2.5", r"COUNT must be an integer >= 2, got '2.5'"),
        ("1Hz:30Hz:", r"COUNT must be an integer >= 2, got ''"),
        ("30Hz:1Hz:10", r"START must be less than STOP, got 30.0 >= 1.0 Hz"),
        ("5:5:10", r"START must be less than STOP"),
        ("1 kg:30Hz:10", r"cannot parse '1 kg' as frequency: unknown unit 'kg'"),
        ("nan:30:10", r"cannot parse 'nan' as frequency"),
    ],
)
def test_parse_range_rejects(text: str, match: str) -> None:
    with pytest.raises(UnitError, match=match):
        parse_range(text, "frequency")


@pytest.mark.parametrize(
    ("text", "kind", "expected"),
    [
        ("13", "frequency", 13.0),  # Hz is obvious for speeds and frequencies
        ("8", "dimensionless", 8.0),
        ("0", "time", 0.0),  # zero needs no unit
        ("0.0", "mass", 0.0),
        ("250g", "mass", 0.25),
        (0.25, "mass", 0.25),  # numbers from code are SI
    ],
)
def test_require_unit_accepts(text: str | float, kind: Kind, expected: float) -> None:
    assert parse_quantity(text, kind, require_unit=True) == expected


@pytest.mark.parametrize(
    ("text", "kind", "hint"),
    [
        ("250", "mass", "250g"),
        ("0.5", "mass", "0.5kg"),
        ("95", "length", "95mm"),
        ("0.25", "length", "0.25m"),
        ("1.5", "stress", "1.5GPa"),
        ("250", "stress", "250MPa"),
        ("3", "time", "3s"),
        ("2", "voltage", "2V"),
        ("100", "sensitivity", "100mV/g"),
        ("10", "noise_density", "10ug/rtHz"),
        ("40000", "stiffness", "40000N/m"),
        ("0.6", "inertia", "0.6kg m^2"),
    ],
)
def test_require_unit_refuses_bare_numbers_with_a_hint(text: str, kind: Kind, hint: str) -> None:
    match = (
        rf"^'{re.escape(text)}' needs a unit \(a bare number is taken as Hz only for speeds and "
        rf"frequencies\): did you mean {re.escape(hint)}\?$"
    )
    with pytest.raises(UnitError, match=match):
        parse_quantity(text, kind, require_unit=True)


def test_bare_numbers_are_si_by_default() -> None:
    assert parse_quantity("250", "mass") == 250.0
    assert set(BARE_UNITS) <= set(SI_UNITS)


def test_sample_and_label_tables() -> None:
    """The unit tables the importer and calibration use, owned here (gravity once)."""
    assert ACCELERATION_UNITS["g"] == G_N == 9.80665
    assert ACCELERATION_UNITS["m/s2"] == ACCELERATION_UNITS["m/s^2"] == 1.0
    assert VOLTAGE_UNITS["\u00b5V"] == VOLTAGE_UNITS["\u03bcV"] == VOLTAGE_UNITS["uV"] == 1e-6
    assert set(UNIT_LABELS.values()) <= {*COLUMN_UNITS, ""}
    assert set(COLUMN_ACCELERATION_UNITS) < set(COLUMN_UNITS)
    assert all(unit in ACCELERATION_UNITS for unit in COLUMN_ACCELERATION_UNITS)
    assert all(label == label.lower() for label in UNIT_LABELS)
