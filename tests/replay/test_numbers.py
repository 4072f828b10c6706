"""The numeric block is parsed by pyarrow, and every sample is ``float()`` of its cell, bit for bit.

Compared as uint64 views (so -0.0, NaN payloads and the last bit count) against Python's own
``float()``: hard cases, every text layout the import reads (files written here), and the real files.
"""

from pathlib import Path

import numpy as np
import pytest
import replay_support
from numpy.testing import assert_array_equal

from bench.replay import import_file
from bench.replay.table import parse_numbers

write = replay_support.write
realdata = replay_support.realdata

HARD = [
    "0.1", "-0.0", "4.9e-324", "2.4703282292062328e-324", "2.2250738585072011e-308",
    "1.7976931348623157e308", "1e400", "-1e400", "9007199254740993", "0.30000000000000004",
    "1.00000000000000011102230246251565404236316680908203125", "123456789012345678901234567890",
    "8.98846567431158e307", "5e-324", "1.", ".5", "+1", "1E+05", "nan", "NaN", "-nan", "inf", "-Inf",
    "Infinity", "0.000488", "3.906250E-5",
]  # fmt: skip


def bits(values: np.ndarray) -> np.ndarray:
    """The uint64 view of float64 values (a copy, C order)."""
    return np.ascontiguousarray(values, dtype=np.float64).view(np.uint64)


def test_hard_cells_equal_float() -> None:
    got = parse_numbers(("\n".join(HARD) + "\n").encode(), sep=";", width=1)
    assert got is not None
    assert_array_equal(bits(got[:, 0]), bits(np.array([float(t) for t in HARD])))


@pytest.mark.parametrize(
    "token", ["1_0", "0x10", "1d5", "1,5", "e5", "--1", "1e", ".", "\u0661", '"1"', "1.2.3", "abc"]
)
def test_cells_float_refuses_or_pyarrow_leaves_to_the_reader(token: str) -> None:
    """pyarrow refuses these (float() refuses most; the others go to the reader's own code)."""
    assert parse_numbers(f"1;2\n3;{token}\n".encode(), sep=";", width=2) is None


def test_decimal_comma_and_the_point_left_to_the_reader() -> None:
    got = parse_numbers(b"0,5;-1,25E-3\n7;\n", sep=";", width=2, decimal=",")
    assert got is not None
    assert_array_equal(bits(got), bits(np.array([[0.5, -1.25e-3], [7.0, np.nan]])))
    for ambiguous in (b"1.234;1\n", b"1.234,5;1\n", b"1.5;1\n"):  # a point: thousands or decimal?
        assert parse_numbers(ambiguous, sep=";", width=2, decimal=",") is None


def test_ragged_and_blank_rows_are_refused() -> None:
    assert parse_numbers(b"1\t2\n3\n", sep="\t", width=2) is None
    assert parse_numbers(b"1\t2\n\t\n", sep="\t", width=2) is None
    assert parse_numbers(b"1\n\n2\n", sep="\t", width=1) is None


def _doubles(n: int = 300) -> np.ndarray:
    rng = np.random.default_rng(12)
    v = rng.standard_normal((n, 2)) * np.array([3.0, 1e-5])
    v[::17, 0] = -0.0
    v[min(5, n - 1), 1] = 5e-324
    return v


def _cells(v: np.ndarray, decimal: str = ".") -> list[list[str]]:
    return [[repr(float(x)).replace(".", decimal) for x in row] for row in v]


def _layouts(v: np.ndarray) -> dict[str, str]:
    t = [f"{k * 0.001:.17f}" for k in range(v.shape[0])]
    point, comma = _cells(v), _cells(v, ",")
    lvm_head = (
        "LabVIEW Measurement\t\nWriter_Version\t2\nReader_Version\t2\nSeparator\tTab\n"
        "Decimal_Separator\t{dec}\nMulti_Headings\tNo\nX_Columns\tOne\nTime_Pref\tRelative\n"
        "***End_of_Header***\t\n\t\nChannels\t2\t\t\nDelta_X\t0.001\t0.001\t\n***End_of_Header***\t\t\t\n"
        "X_Value\ta\tb\tComment\n"
    )
    return {
        "point.lvm": lvm_head.format(dec=".")
        + "".join(f"{x}\t{a}\t{b}\n" for x, (a, b) in zip(t, point, strict=True)),
        "comma.lvm": lvm_head.format(dec=",")
        + "".join(f"{x.replace('.', ',')}\t{a}\t{b}\n" for x, (a, b) in zip(t, comma, strict=True)),
        "noheader.lvm": "X_Value\ta\tb\tComment\n"
        + "".join(f"{x}\t{a}\t{b}\n" for x, (a, b) in zip(t, point, strict=True)),
        "plain.csv": "time,a,b\ns,V,V\n"
        + "".join(f"{x},{a},{b}\n" for x, (a, b) in zip(t, point, strict=True)),
        "ptbr.csv": "sep=;\ntempo;a;b\n"
        + "".join(f"{x.replace('.', ',')};{a};{b}\n" for x, (a, b) in zip(t, comma, strict=True)),
        "tabs.txt": "".join(f"{x}\t{a}\t{b}\n" for x, (a, b) in zip(t, point, strict=True)),
        "se.csv": "Date,12/31/03,12/31/03\nTime,16:00:00,16:00:00\nX0,0.00E+00,0.00E+00\n"
        "Delta_X,0.001,0.001\n***End_of_Header***,,\nX_Value,a,b\n"
        + "".join(f"{x},{a},{b}\n" for x, (a, b) in zip(t, point, strict=True)),
        "ni.csv": "Timestamp,2/7/2024 3:58:30 PM,Timestamp,2/7/2024 3:58:30 PM\n"
        "Interval,0.001,Interval,0.001\n"
        'Channel name,"a",Channel name,"b"\nUnit,"V",Unit,"V"\n'
        + "".join(f"{x},{a},{x},{b}\n" for x, (a, b) in zip(t, point, strict=True)),
    }


@pytest.mark.parametrize("name", sorted(_layouts(_doubles(1))))
@pytest.mark.parametrize("newline", ["\n", "\r\n"])
def test_every_layout_bit_for_bit(write, name: str, newline: str) -> None:
    v = _doubles()
    path = write(name, _layouts(v)[name], newline=newline)
    record = import_file(path)
    assert_array_equal(bits(record.data[:, -2:]), bits(v))


def _tokens(path: Path, first_line: int, columns: slice, sep: str = "\t", decimal: str = ".") -> np.ndarray:
    """Independent reading: float() of each cell's text, by plain splitting of the data lines."""
    rows = []
    for line in path.read_text(encoding="ascii").splitlines()[first_line - 1 :]:
        if not line.strip():
            break
        cells = line.split(sep)[columns]
        rows.append([float(c.replace(decimal, ".")) if c.strip() else np.nan for c in cells])
    return np.asarray(rows)


@pytest.mark.parametrize(
    ("name", "first_line", "columns", "sep", "decimal"),
    [
        ("ladisk_long_single_header_multi_ch.lvm", 23, slice(1, 4), "\t", "."),
        ("ladisk_short.lvm", 24, slice(1, 3), "\t", ","),
        ("jrbrodie77_shelf_inverted.txt", 23, slice(1, 3), "\t", "."),
        ("szczepanwikar_data.lvm", 1, slice(1, 3), "\t", ","),
        ("jrbrodie77_vibedata.csv", 9, slice(1, 3), ",", "."),
        ("jrbrodie77_warehouse_table1_up-down_nofan_010715.txt", 8, slice(0, 1), "\t", "."),
        ("kinxy_fridge_data.lvm", 2, slice(1, 17), "\t", "."),
    ],
)
def test_real_files_bit_for_bit(
    realdata: Path, name: str, first_line: int, columns: slice, sep: str, decimal: str
) -> None:
    """Every sample of the real files equals Python's float() of its text (uint64 views)."""
    record = import_file(realdata / name)
    expected = _tokens(realdata / name, first_line, columns, sep, decimal)
    assert_array_equal(bits(record.data), bits(expected))
