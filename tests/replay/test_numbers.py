"""The numeric block is parsed by pandas, and every sample is ``float()`` of its cell, bit for bit.

Compared as uint64 views (so -0.0, NaN payloads and the last bit count) against Python's own
``float()``: hostile numerals, every text layout the import reads (files written here), and the real
files. What pandas would read otherwise than ``float()`` must be refused by the parser and read by
the reader's own code, exactly as well.
"""

import warnings
from pathlib import Path

import numpy as np
import pytest
import replay_support
from numpy.testing import assert_array_equal

from bench.errors import InputFormatError
from bench.replay import import_file, table
from bench.replay.table import parse_numbers

write = replay_support.write
realdata = replay_support.realdata

#: numerals the parser must read as float() does: halfway cases, 17+ digits, subnormals, leading
#: zeros, huge exponents, signs, blanks around the number, the NaN and Inf spellings it is told
HARD = [
    "0.1", "-0.0", "4.9e-324", "2.4703282292062328e-324", "2.2250738585072011e-308",
    "1.7976931348623157e308", "1.7976931348623158e308", "1e400", "-1e400", "9007199254740993",
    "0.30000000000000004", "1.00000000000000011102230246251565404236316680908203125",
    "123456789012345678901234567890", "8.98846567431158e307", "5e-324", "1e-320", "-1e-320",
    "0.00000000000001953", "000123.5", "-00.000", "1e999999", "1e-999999", "1.5e-0000000000000000000003",
    "0." + "0" * 330 + "49", "4" + "0" * 330, "2.225073858507201136057409796709131975934819546351645648e-308",
    "1.", ".5", "+1", "+.5e+3", "-.5E-3", "1E+05", " 1.5", "2.5 ", "nan", "NaN", "NAN", "+nan", "inf",
    "-Inf", "+inf", "INF", "Infinity", "-infinity", "iNfInItY", "0.000488", "3.906250E-5", "-0", "1.e5",
    "9" * 400, "1e0000000000000000000000000001", "0.0e-99999999999999999999", "00000000000000000000001e-10",
]  # fmt: skip
#: cells pandas must not be given (or must refuse): float() reads some of them otherwise, or not at all
LEFT_TO_THE_READER = [
    "-nan", "-NaN", "1_0", "\u0661", '"1"', "True", "false", "tRuE", "FALSE", "0x10", "1d5", "1,5",
    "e5", "--1", "1e", ".", "1.2.3", "abc", "nan(1)", "infinityx", " nan", "NaN ", "infinity ", "+-1",
    "0x1p-2", "1 5", ".e5",
]  # fmt: skip


def bits(values: np.ndarray) -> np.ndarray:
    """The uint64 view of float64 values (a copy, C order)."""
    return np.ascontiguousarray(values, dtype=np.float64).view(np.uint64)


@pytest.mark.parametrize("newline", ["\n", "\r\n", "\r"])
def test_hard_cells_equal_float(newline: str) -> None:
    block = "".join(f"{k};{t}{newline}" for k, t in enumerate(HARD))  # a row of NaN only: the reader's
    got = parse_numbers(block.encode(), sep=";", width=2)
    assert got is not None
    assert_array_equal(bits(got[:, 1]), bits(np.array([float(t) for t in HARD])))


@pytest.mark.parametrize("token", LEFT_TO_THE_READER)
def test_cells_left_to_the_reader(token: str) -> None:
    """The parser refuses these: pandas would read some otherwise than float() (-nan's sign, true as 1)."""
    assert parse_numbers(f"1;2\n3;{token}\n".encode(), sep=";", width=2) is None


@pytest.mark.parametrize("token", [t for t in LEFT_TO_THE_READER if t not in ('"1"', "1,5")])
def test_import_reads_them_as_float_or_names_the_line(write, token: str) -> None:
    """The reader's own code then reads what float() reads, bit for bit, and refuses the rest in one line.

    (A quoted cell is a CSV cell to the delimited reader, and ``1,5`` a decimal comma.)
    """
    path = write("t.csv", f"time;a\n0;1\n0.001;{token}\n0.002;3\n")
    try:
        expected = float(token)
    except ValueError:
        with pytest.raises(InputFormatError, match=r"line 3: column 2 \('a'\)"):
            import_file(path)
        return
    assert_array_equal(bits(import_file(path).data[:, 0]), bits(np.array([1.0, expected, 3.0])))


def test_decimal_comma_and_the_point_left_to_the_reader() -> None:
    got = parse_numbers(b"0,5;-1,25E-3\n7;\n", sep=";", width=2, decimal=",")
    assert got is not None
    assert_array_equal(bits(got), bits(np.array([[0.5, -1.25e-3], [7.0, np.nan]])))
    for ambiguous in (b"1.234;1\n", b"1.234,5;1\n", b"1.5;1\n"):  # a point: thousands or decimal?
        assert parse_numbers(ambiguous, sep=";", width=2, decimal=",") is None


@pytest.mark.parametrize(
    "block",
    [
        b"1\t2\n3\n",  # a short row (pandas pads it with NaN)
        b"1\t2\r3\r",  # the same with CR line ends
        b"1\t2\n3",  # the same without a last line end
        b"1\t2\t3\n4\t5\n",  # a long first row (pandas cuts it)
        b"1\t2\n3\t4\t5\n",  # a long row
        b"1\t2\n\t\n",  # a row of empty cells
        b"1\t2\n\n3\t4\n",  # a blank line
    ],
)
def test_ragged_and_blank_rows_are_refused(block: bytes) -> None:
    assert parse_numbers(block, sep="\t", width=2) is None


def test_a_long_first_row_is_refused_whatever_the_warning_filters(monkeypatch) -> None:
    """pandas cuts a first row of more cells with a mere ParserWarning; the parser checks it itself."""
    monkeypatch.setattr(warnings, "simplefilter", lambda *args, **kwargs: None)
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore")
        assert parse_numbers(b"1\t2\t3\n4\t5\n", sep="\t", width=2) is None
        assert parse_numbers(b"1\t2\t\n4\t5\t\n", sep="\t", width=2) is not None  # trailing separators


def test_blank_line_in_one_column_is_refused_and_empty_cells_kept() -> None:
    assert parse_numbers(b"1\n\n2\n", sep="\t", width=1) is None
    got = parse_numbers(b"1\t\n\t2\n3\t4", sep="\t", width=2)  # empty cells, not short rows
    assert got is not None
    assert_array_equal(bits(got), bits(np.array([[1.0, np.nan], [np.nan, 2.0], [3.0, 4.0]])))


@pytest.mark.parametrize("bad", ["", "1\n", "1;2;3\n", "\n", ";\n", "1;True\n"])
def test_a_large_block_is_parsed_in_two_halves_alike(monkeypatch, bad: str) -> None:
    """Cut at a line end near its middle and parsed in two threads: the same values, the same refusals."""
    monkeypatch.setattr(table, "SPLIT_BYTES", 64)
    head = "".join(f"{k};{t.strip()}\n" for k, t in enumerate(HARD))
    got = parse_numbers(f"{head}{bad}7;8\n".encode(), sep=";", width=2)
    if bad:
        assert got is None
        return
    assert got is not None
    expected = np.array([float(t) for t in HARD] + [8.0])
    assert_array_equal(bits(got[:, 1]), bits(expected))


@pytest.mark.parametrize("bad", ["-nan", "abc"])
def test_a_refused_large_block_is_parsed_again_in_pieces(write, monkeypatch, bad: str) -> None:
    """One cell pandas must not take sends only its piece to the reader: the same values, the right line."""
    monkeypatch.setattr(table, "PARSE_BYTES", 1 << 10)
    monkeypatch.setattr(table, "PIECE_BYTES", 1 << 10)
    parsed: list[bool] = []
    real = table.parse_numbers

    def spy(raw: bytes, **options: object) -> np.ndarray | None:
        out = real(raw, **options)  # type: ignore[arg-type]
        parsed.append(out is not None)
        return out

    monkeypatch.setattr(table, "parse_numbers", spy)
    rows = [[f"{k * 0.001:.3f}", repr(k / 7)] for k in range(5000)]
    rows[3210][1] = bad
    path = write("big.csv", "time,a\n" + "".join(f"{t},{a}\n" for t, a in rows))
    if bad == "abc":
        with pytest.raises(InputFormatError, match="line 3212: column 2"):
            import_file(path)
        return
    record = import_file(path)
    assert parsed.count(False) == 2  # the whole block, then the piece holding the cell
    assert parsed.count(True) > 2
    assert_array_equal(bits(record.data[:, 0]), bits(np.array([float(a) for _, a in rows])))


def _texts(n: int = 300, hostile: tuple[str, ...] = ()) -> list[list[str]]:
    """Cells of two channels: full-precision doubles, and the hard numerals (then ``hostile``) in turn."""
    rng = np.random.default_rng(12)
    v = rng.standard_normal(n) * 3.0
    v[::17] = -0.0
    hard = [t.strip() for t in HARD] + list(hostile)
    return [[repr(float(v[k])), hard[k % len(hard)]] for k in range(n)]


def _cells(texts: list[list[str]], decimal: str = ".") -> list[list[str]]:
    return [[c.replace(".", decimal) for c in row] for row in texts]


def _expected(texts: list[list[str]]) -> np.ndarray:
    return np.array([[float(c) for c in row] for row in texts])


def _layouts(texts: list[list[str]]) -> dict[str, str]:
    t = [f"{k * 0.001:.17f}" for k in range(len(texts))]
    point, comma = _cells(texts), _cells(texts, ",")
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


@pytest.mark.parametrize("name", sorted(_layouts(_texts(1))))
@pytest.mark.parametrize("newline", ["\n", "\r\n"])
@pytest.mark.parametrize(
    ("hostile", "small"),
    [((), False), (("-nan", "1_5"), False), ((), True)],
    ids=["parsed", "refused, read by the reader", "small, read by the reader"],
)
def test_every_layout_bit_for_bit(
    write, monkeypatch, name: str, newline: str, hostile: tuple[str, ...], small: bool
) -> None:
    """Hard numerals in every layout, parsed by pandas, or (with cells it must not take, or in a block
    too small to be worth it) read by the reader's own code."""
    if not small:
        monkeypatch.setattr(table, "PARSE_BYTES", 0)
    texts = _texts(hostile=hostile)
    path = write(name, _layouts(texts)[name], newline=newline)
    parsed: list[bool] = []
    real = table.parse_numbers

    def spy(raw: bytes, **options: object) -> np.ndarray | None:
        out = real(raw, **options)  # type: ignore[arg-type]
        parsed.append(out is not None)
        return out

    monkeypatch.setattr(table, "parse_numbers", spy)
    record = import_file(path)
    assert parsed == ([] if small else [not hostile])
    assert_array_equal(bits(record.data[:, -2:]), bits(_expected(texts)))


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
        ("ladisk_with_empty_fields.lvm", 24, slice(1, 8), "\t", "."),
        ("ladisk_no_decimal_separator.lvm", 23, slice(1, 6, 2), "\t", "."),
    ],
)
@pytest.mark.parametrize("parser", [True, False], ids=["parsed", "read by the reader"])
def test_real_files_bit_for_bit(
    realdata: Path,
    monkeypatch,
    name: str,
    first_line: int,
    columns: slice,
    sep: str,
    decimal: str,
    parser: bool,
) -> None:
    """Every sample of the real files equals Python's float() of its text (uint64 views), whether the
    numeric block is parsed by pandas (forced: the files are small) or read by the reader's own code."""
    monkeypatch.setattr(table, "PARSE_BYTES", 0 if parser else 1 << 40)
    record = import_file(realdata / name)
    expected = _tokens(realdata / name, first_line, columns, sep, decimal)
    assert_array_equal(bits(record.data), bits(expected))


@pytest.mark.parametrize(
    "data",
    [
        b"a\nb\nc\n",
        b"a\r\nb\r\nc",
        b"a\r\nb\r\nc\r\n",
        b"a\rb\rc\r",
        b"",
        b"x",
        b"a\nb\n\n",
        b"\n",
        b"a\r\n\r\nb",
    ],
)
def test_the_last_lines_are_those_of_the_index(data: bytes) -> None:
    """``Lines.last`` reads the end of the bytes (no index of the whole file, which cost the import of
    the benchmark file 0.3 s) and gives the lines the index would."""
    from bench.replay.text import Lines

    lines = Lines(data, "utf-8")
    for n in (1, 2, 3, 10):
        assert lines.last(n) == list(lines)[-n:]
