"""A new user's NI files that bench has not seen, and a hostile tester's: `bench import` and `bench info`.

Each test writes its own small file (LabVIEW 2020+ LVM, Multi-X channels of different lengths, NI CSV on
a German PC, SignalExpress exports of several steps, TDMS groups of different rates, cut files, NaN in
time columns...) after the layouts in ``notes/ni-formats.md`` and ``../shared/realdata``, and checks
what a user expects: exit status 0, or 2 with one line naming the file (and the line), never a
traceback; samples bit for bit (uint64 views against ``float()`` of each cell); warnings that are true.
Behaviour that is wrong today is marked ``xfail(strict=True)`` with a one-line reason.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest
import replay_support
from numpy.testing import assert_array_equal

from bench.replay import import_file

T0 = np.datetime64("2024-05-01T10:00:00.000000", "us")


def _write(path: Path, text: str, newline: str = "\n", encoding: str = "utf-8") -> Path:
    path.write_bytes(text.replace("\n", newline).encode(encoding))
    return path


_bench = replay_support.run_bench


_refused = replay_support.refused


_same_bits = replay_support.same_bits


_tdms = replay_support.write_tdms


def _lvm_head(*, x_columns: str = "One", decimal: str = ".") -> str:
    """The file header LabVIEW 2020+ writes (Writer_Version 2), with Description and Project."""
    return (
        "LabVIEW Measurement\t\nWriter_Version\t2\nReader_Version\t2\nSeparator\tTab\n"
        f"Decimal_Separator\t{decimal}\nMulti_Headings\tNo\nX_Columns\t{x_columns}\nTime_Pref\tRelative\n"
        "Operator\tlab\nDescription\tshaker run 3, 4 sensors\nProject\twasher\nDate\t2024/05/01\n"
        f"Time\t10:00:00{decimal}5\n***End_of_Header***\t\n\t\n"
    )


def _lvm_segment(names: tuple[str, ...], *, samples: int, dx: str = "0.001000", decimal: str = ".") -> str:
    k = len(names)
    zero = "0.0000000000000000E+0".replace(".", decimal)

    def row(tag: str, cell: str) -> str:
        return tag + f"\t{cell}" * k + "\t\n"

    return (
        f"Channels\t{k}\t\n"
        + row("Samples", str(samples))
        + row("Date", "2024/05/01")
        + row("Time", f"10:00:00{decimal}5")
        + row("Y_Unit_Label", "Volts")
        + row("X_Dimension", "Time")
        + row("X0", zero)
        + row("Delta_X", dx)
        + "***End_of_Header***"
        + "\t" * (k + 1)
        + "\nX_Value\t"
        + "\t".join(names)
        + "\tComment\n"
    )


def _multi_lvm(tmp_path: Path, dx_b: str) -> Path:
    """X_Columns Multi, channel a of 4 samples at 1 ms, channel b of 2 samples at ``dx_b`` (empty below)."""
    step_b = float(dx_b)
    segment = (
        "Channels\t2\t\t\t\nSamples\t4\t\t2\t\nDate\t2024/05/01\t\t2024/05/01\t\n"
        "Time\t10:00:00\t\t10:00:00\t\nX_Dimension\tTime\t\tTime\t\n"
        "X0\t0.0000000000000000E+0\t\t0.0000000000000000E+0\t\n"
        f"Delta_X\t0.001000\t\t{dx_b}\t\n***End_of_Header***\t\t\t\t\nX_Value\ta\tX_Value\tb\tComment\n"
    )
    rows = f"0.000000\t1\t0.000000\t10\n0.001000\t2\t{step_b:.6f}\t20\n0.002000\t3\t\t\n0.003000\t4\t\t\n"
    return _write(tmp_path / "multi.lvm", _lvm_head(x_columns="Multi") + segment + rows)


# --- LVM written by LabVIEW 2020+ -------------------------------------------------------------------


def test_lvm_x_columns_no_takes_the_rate_from_delta_x_and_drops_the_empty_x(tmp_path: Path) -> None:
    cells = [("0.500000", "-1.250000"), ("1.500000", "2.5E-7"), ("-0.000000", "3.000000")]
    rows = "".join(f"\t{a}\t{b}\n" for a, b in cells)
    path = _write(
        tmp_path / "xno.lvm", _lvm_head(x_columns="No") + _lvm_segment(("a", "b"), samples=3) + rows
    )
    result = _bench("import", path, "-o", tmp_path / "xno.h5")
    assert result.exit_code == 0, result.output
    record = import_file(path)
    assert record.channel_names == ("a", "b")
    assert record.sample_rate == 1000.0
    assert record.metadata["import"]["rate"]["derived_from"] == "Delta_X"
    _same_bits(record.data[:, 0], [a for a, _ in cells])
    _same_bits(record.data[:, 1], [b for _, b in cells])
    assert record.start_datetime.startswith("2024-05-01T10:00:00.5")
    assert record.metadata["import"]["header"]["Description"] == "shaker run 3, 4 sensors"


def test_lvm_decimal_comma_cells_that_look_like_thousands_are_decimals(tmp_path: Path) -> None:
    """In an LVM that declares ',' a cell '1,234' is 1.234 (LabVIEW never groups thousands)."""
    cells = [("1,234", "1,234567"), ("1234,000000", "-0,5"), ("1,000", "12,345")]
    rows = "".join(f"{k * 0.001:.6f}\t{a}\t{b}\n".replace(".", ",") for k, (a, b) in enumerate(cells))
    head = _lvm_head(decimal=",") + _lvm_segment(("a", "b"), samples=3, dx="0,001000", decimal=",")
    record = import_file(_write(tmp_path / "dc.lvm", head + rows))
    _same_bits(record.data[:, 0], [a for a, _ in cells])
    _same_bits(record.data[:, 1], [b for _, b in cells])
    assert record.sample_rate == 1000.0
    assert not any("thousands" in w for w in record.warnings)


def test_lvm_crlf_with_escaped_tabs_in_the_comment_column(tmp_path: Path) -> None:
    rows = "0.000000\t1.5\tfirst\\09run\\\\A\\2Cb\n0.001000\t2.5\n0.002000\t3.5\n"
    path = _write(tmp_path / "crlf.lvm", _lvm_head() + _lvm_segment(("a",), samples=3) + rows, "\r\n")
    record = import_file(path)
    assert_array_equal(record.data[:, 0], [1.5, 2.5, 3.5])
    (comment,) = record.metadata["import"]["comments"]
    assert comment.endswith("first\trun\\A,b")
    assert record.sample_rate == 1000.0


def test_lvm_with_fewer_rows_than_samples_at_the_end_is_warned(tmp_path: Path) -> None:
    head = _lvm_head().replace("Multi_Headings\tNo", "Multi_Headings\tYes")  # every segment its header
    rows = "".join(f"{k / 1000:.6f}\t{k * 0.5}\n" for k in range(6))
    record = import_file(_write(tmp_path / "cut.lvm", head + _lvm_segment(("a",), samples=10) + rows))
    assert record.n_samples == 6
    assert any("Samples" in w and "10" in w for w in record.warnings)  # the file may have been cut


def test_multi_x_channel_of_another_rate_is_its_own_segment(tmp_path: Path) -> None:
    path = _multi_lvm(tmp_path, "0.002000")
    result = _bench("import", path, "-o", tmp_path / "m.h5")
    assert result.exit_code == 0, result.output
    record = import_file(path)
    assert record.channel_names == ("a",)
    assert_array_equal(record.data[:, 0], [1, 2, 3, 4])
    assert record.metadata["import"]["segments_in_file"] == 2
    assert any("2 segments" in w for w in record.warnings)
    assert import_file(path, segment=2).sample_rate == 500.0


def test_lvm_start_rounded_to_the_microsecond_carries_into_the_next_day(tmp_path: Path) -> None:
    segment = _lvm_segment(("a",), samples=2).replace("2024/05/01", "2024/12/31")
    segment = segment.replace("10:00:00.5", "23:59:59.9999996")  # 0.4 us before midnight
    record = import_file(_write(tmp_path / "late.lvm", _lvm_head() + segment + "0.000000\t1\n0.001000\t2\n"))
    assert record.start_datetime in ("2025-01-01T00:00:00", "2025-01-01T00:00:00.000000")


def test_multi_x_shorter_channel_alone_has_its_own_length(tmp_path: Path) -> None:
    record = import_file(_multi_lvm(tmp_path, "0.002000"), segment=2)
    assert_array_equal(record.data[:, 0], [10, 20])  # Samples 2; its X column ends after two rows
    assert not any("empty or NaN" in w for w in record.warnings)


def test_multi_x_shorter_channel_of_the_same_rate_gives_no_false_warning(tmp_path: Path) -> None:
    record = import_file(_multi_lvm(tmp_path, "0.001000"))
    assert record.channel_names == ("a", "b")
    assert_array_equal(record.data[:2, 1], [10, 20])
    assert not any("X columns differ" in w for w in record.warnings)  # they agree where b has values


@pytest.mark.parametrize("blocks", [[4, 4, 4, 4, 2], [4, 4, 1]], ids=["last-2-rows", "last-1-row"])
def test_lvm_loop_blocks_with_a_short_last_block(tmp_path: Path, blocks: list[int]) -> None:
    """A LabVIEW loop appending 4 samples a turn, the last turn cut short: rule 4 (never 'backwards')."""
    rows = "".join(f"{k * 0.001:.6f}\t{b * 10 + k}\n" for b, n in enumerate(blocks) for k in range(n))
    path = _write(tmp_path / "loop.lvm", _lvm_head() + _lvm_segment(("a",), samples=4) + rows)
    result = _bench("import", path, "-o", tmp_path / "l.h5")
    assert result.exit_code == 0, result.output
    record = import_file(path)
    assert record.n_samples >= 4 * (len(blocks) - 1)  # the regular blocks are one series
    assert record.sample_rate == 1000.0


def test_spreadsheet_file_appended_by_a_loop_is_not_going_backwards(tmp_path: Path) -> None:
    """Write To Spreadsheet File, append on, in a loop: each block's time restarts at 0 (rule 4)."""
    rows = "".join(f"{k * 0.001:.3f}\t{b * 10 + k:.3f}\n" for b in range(3) for k in range(4))
    path = _write(tmp_path / "loop.txt", "Time\tVoltage\n" + rows)
    result = _bench("import", path, "-o", tmp_path / "l.h5")
    assert result.exit_code == 0, result.output
    record = import_file(path)
    assert_array_equal(record.data[:, 0], [b * 10 + k for b in range(3) for k in range(4)])
    assert record.sample_rate == 1000.0


# --- numbers, bit for bit ---------------------------------------------------------------------------

HOSTILE = [
    "1e309", "-1e309", "-0.0", "4.9e-324", "2.2250738585072009e-308", "1.7976931348623157e308",
    "1e-400", "-1e-400", "0.1", "123456789012345678901234567890", "NaN", "Inf", "-Inf", "+inf",
    "2.5E+0", "1.", ".5", "-.5e-3", "00012.5", "1E5", "0.30000000000000004", "9007199254740993",
]  # fmt: skip


@pytest.mark.parametrize("layout", ["csv", "tab-noheader", "ptbr", "lvm"])
def test_hostile_numerals_are_float_of_their_text(tmp_path: Path, layout: str) -> None:
    cells = [c.replace(".", ",") for c in HOSTILE] if layout == "ptbr" else HOSTILE
    if layout == "csv":
        text = "time,a\n" + "".join(f"{k / 1000},{c}\n" for k, c in enumerate(cells))
    elif layout == "tab-noheader":
        text = "".join(f"{k / 1000}\t{c}\n" for k, c in enumerate(cells))
    elif layout == "ptbr":
        text = "\ufeffsep=;\ntempo;a\n" + "".join(f"0,{k:03d};{c}\n" for k, c in enumerate(cells))
    else:
        text = (
            _lvm_head()
            + _lvm_segment(("a",), samples=len(cells))
            + "".join(f"{k / 1000:.6f}\t{c}\n" for k, c in enumerate(cells))
        )
    path = _write(tmp_path / f"hostile.{layout}", text, "\r\n" if layout == "ptbr" else "\n")
    result = _bench("import", path, "-o", tmp_path / "h.h5")
    assert result.exit_code == 0, result.output
    _same_bits(import_file(path).data[:, 0], cells)


def test_literal_inf_cells_are_not_called_overflows(tmp_path: Path) -> None:
    record = import_file(_write(tmp_path / "inf.csv", "time,a\n0,1\n0.001,Inf\n0.002,-Inf\n0.003,2\n"))
    (said,) = [w for w in record.warnings if "infinite" in w]
    assert "beyond 1.8e308" not in said  # the file wrote Inf, not a number too large


def test_tdms_doubles_are_kept_bit_for_bit(tmp_path: Path) -> None:
    values = np.array([-0.0, 5e-324, 2.2250738585072009e-308, 1.7976931348623157e308, np.nan, -np.inf])
    path = _tdms(tmp_path / "bits.tdms", {"g": {"a": (values, {"wf_increment": 0.001})}})
    record = import_file(path)
    assert_array_equal(record.data[:, 0].view(np.uint64), values.view(np.uint64))


# --- how files end, line ends, tiny files ----------------------------------------------------------


def test_file_without_final_newline_is_read_with_a_warning(tmp_path: Path) -> None:
    path = _write(tmp_path / "nonl.csv", "time,a\n0,1\n0.001,2\n0.002,3")
    result = _bench("import", path, "-o", tmp_path / "n.h5")
    assert result.exit_code == 0, result.output
    assert "may have been cut short" in result.output
    assert_array_equal(import_file(path).data[:, 0], [1, 2, 3])


def test_last_row_cut_mid_cell_names_its_line(tmp_path: Path) -> None:
    path = _write(tmp_path / "cut.csv", "time,a,b\n0,1,2\n0.001,3,4\n0.002,5,4.1e")
    _refused(_bench("import", path, "-o", tmp_path / "c.h5"), "cut.csv", "line 4")


def test_last_row_cut_after_its_first_cell_names_its_line(tmp_path: Path) -> None:
    rows = "".join(f"{k / 1000},{k},{-k}\n" for k in range(50))
    path = _write(tmp_path / "cut.csv", "time,a,b\n" + rows + "0.05")  # a download stopped mid-row
    error = _refused(_bench("import", path, "-o", tmp_path / "c.h5"), "cut.csv", "line 52")
    assert "unknown layout" not in error


def test_mixed_crlf_and_lf_lines_are_read(tmp_path: Path) -> None:
    path = tmp_path / "mixed.csv"
    path.write_bytes(b"time,a\r\n0,1\n0.001,2\r\n0.002,3\n")
    record = import_file(path)
    assert_array_equal(record.data[:, 0], [1, 2, 3])
    assert record.sample_rate == 1000.0


@pytest.mark.parametrize(
    "name",
    [
        "ladisk_with_empty_fields.lvm",  # first line 'LabVIEW Measurement' without a trailing tab
        "jrbrodie77_vibedata.csv",  # SignalExpress CSV
        "jrbrodie77_warehouse_table1_up-down_nofan_010715.txt",  # SignalExpress text
    ],
)
def test_real_files_with_classic_mac_line_ends_read_as_with_lf(tmp_path: Path, name: str) -> None:
    """docs/replay.md: 'Classic Mac OS line ends (CR only) are read'; the same real file with LF is."""
    real = replay_support.REALDATA / name
    if not real.is_file():
        pytest.skip(f"real NI exports not available: {real} is absent")
    raw = real.read_bytes().replace(b"\r\n", b"\n")
    (tmp_path / f"lf-{name}").write_bytes(raw)
    lf = import_file(tmp_path / f"lf-{name}")
    path = tmp_path / f"cr-{name}"
    path.write_bytes(raw.replace(b"\n", b"\r"))
    result = _bench("import", path, "-o", tmp_path / "cr.h5")
    assert result.exit_code == 0, result.output
    assert_array_equal(import_file(path).data.view(np.uint64), lf.data.view(np.uint64))


def test_one_row_asks_for_rate_and_info_still_describes_it(tmp_path: Path) -> None:
    path = _write(tmp_path / "one.csv", "time,a\n0,1.5\n")
    _refused(_bench("import", path, "-o", tmp_path / "o.h5"), "one.csv", "line 2", "--rate")
    info = _bench("info", path)
    assert info.exit_code == 0, info.output
    assert "1 rows" in info.output or "1 row" in info.output
    assert _bench("import", path, "--rate", "1kHz", "-o", tmp_path / "o.h5").exit_code == 0


@pytest.mark.parametrize(
    ("name", "text", "words"),
    [
        ("header.csv", "time,a,b\n", ("line 1", "no data")),
        ("empty.csv", "", ("line 1", "empty")),
        ("blank.lvm", _lvm_head() + _lvm_segment(("a",), samples=0), ("blank.lvm",)),
    ],
    ids=["only-header", "zero-bytes", "lvm-without-rows"],
)
def test_files_without_data_are_refused_in_one_line(
    tmp_path: Path, name: str, text: str, words: tuple[str, ...]
) -> None:
    path = _write(tmp_path / name, text)
    _refused(_bench("import", path, "-o", tmp_path / "o.h5"), name, *words)


def test_trailing_delimiter_on_every_row_is_no_channel(tmp_path: Path) -> None:
    record = import_file(_write(tmp_path / "trail.csv", "time,a,b,\n0,1,2,\n0.001,3,4,\n0.002,5,6,\n"))
    assert record.channel_names == ("a", "b")
    assert not any("holds no samples" in w for w in record.warnings)


def test_unnamed_column_counts_channels_only(tmp_path: Path) -> None:
    record = import_file(_write(tmp_path / "gap.csv", "time,a,,b\n0,1,9,2\n0.001,3,9,4\n0.002,5,9,6\n"))
    assert record.channel_names == ("a", "#1", "b")  # docs/replay.md: the time column is not counted


@pytest.mark.parametrize(
    ("name", "text"),
    [
        ("ptbr.csv", "tempo;a\n0,000;12.34\n0,001;2,5\n0,002;3,5\n0,003;4,5\n"),  # '.' not a grouping
        ("marker.csv", "time,a,b\n0,1,x\n0.001,2,3\n0.002,3,4\n0.003,4,5\n"),
        ("excel.csv", "time,a\n0,#N/A\n0.001,2\n0.002,3\n0.003,4\n"),
    ],
    ids=["ptbr-12.34", "text-marker", "excel-na"],
)
def test_first_data_row_with_a_bad_cell_is_not_a_units_row(tmp_path: Path, name: str, text: str) -> None:
    """The same cell on line 3 is refused ('text in a numeric cell'); on line 2 the row vanished."""
    path = _write(tmp_path / name, text)
    result = _bench("import", path, "-o", tmp_path / "u.h5")
    if result.exit_code == 0:
        record = import_file(path)
        assert record.n_samples == 4
        assert record.start_time == 0.0
    else:
        _refused(result, name, "line 2")


# --- locales ------------------------------------------------------------------------------------------


def test_ptbr_bom_sep_line_crlf(tmp_path: Path) -> None:
    text = "\ufeffsep=;\ntempo;a;b\n0,000;1,5;2\n0,001;2,5;3\n0,002;3,5;4\n"
    record = import_file(_write(tmp_path / "ptbr.csv", text, "\r\n"))
    assert record.channel_names == ("a", "b")
    assert_array_equal(record.data, [[1.5, 2], [2.5, 3], [3.5, 4]])
    assert record.sample_rate == 1000.0


def test_tab_decimal_comma_with_grouped_thousands(tmp_path: Path) -> None:
    text = "0,000\t1.234,5\t0,5\n0,001\t2.345,25\t0,25\n0,002\t1,000\t0,125\n"
    record = import_file(_write(tmp_path / "de.txt", text))
    assert_array_equal(record.data, [[1234.5, 0.5], [2345.25, 0.25], [1.0, 0.125]])


def _nicsv_de(tmp_path: Path) -> Path:
    head = (
        "Timestamp;07.02.2024 15:58:30;Timestamp;07.02.2024 15:58:30\nInterval;0,001;Interval;0,001\n"
        'Channel name;"Frame";Channel name;"Button"\nUnit;"V";Unit;"V"\n'
    )
    rows = "".join(f"0,{k:03d};{k * 0.25};0,{k:03d};{-k * 0.5}\n".replace(".", ",") for k in range(5))
    return _write(tmp_path / "ni_de.csv", head + rows)


def test_nicsv_semicolon_and_decimal_comma_is_read(tmp_path: Path) -> None:
    path = _nicsv_de(tmp_path)
    result = _bench("import", path, "-o", tmp_path / "ni.h5")
    assert result.exit_code == 0, result.output
    record = import_file(path)
    assert_array_equal(record.data, [[k * 0.25, -k * 0.5] for k in range(5)])
    assert record.sample_rate == 1000.0


def test_nicsv_semicolon_decimal_comma_refusal_is_one_line(tmp_path: Path) -> None:
    """Whatever the reading, never a traceback (today: refused, naming the file and line 5)."""
    result = _bench("import", _nicsv_de(tmp_path), "-o", tmp_path / "ni.h5")
    if result.exit_code != 0:
        _refused(result, "ni_de.csv", "line 5")


def test_signalexpress_text_german_start_stamp(tmp_path: Path) -> None:
    text = (
        "channel names:\nSchritt - Voltage - Dev1_ai0\nstart times:\n07.02.2024 15:58:30,500000\n"
        "dt:\n0,001000\ndata:\n" + "".join(f"{k * 0.1:.6E}\n".replace(".", ",") for k in range(6))
    )
    record = import_file(_write(tmp_path / "sx_de.txt", text))
    assert record.sample_rate == 1000.0
    assert record.start_datetime == "2024-02-07T15:58:30.500000"


# --- SignalExpress with several steps ---------------------------------------------------------------


def test_signalexpress_text_steps_of_different_dt_are_not_one_record(tmp_path: Path) -> None:
    head = (
        "channel names:\nStep A - Voltage - Dev1_ai0\tStep B - Acceleration - cDAQ1Mod1_ai0\n"
        "start times:\n1/7/2015 19:19:10.483104\t1/7/2015 19:19:10.483104\ndt:\n0.001000\t0.000488\ndata:\n"
    )
    rows = "".join(f"{k * 0.1:.6E}\t{k * 0.01:.6E}\n" for k in range(6))
    record = import_file(_write(tmp_path / "steps.txt", head + rows))
    # one record has one rate: the 2048 Hz step is not a 1000 Hz channel
    assert record.metadata["import"]["segments_in_file"] == 2
    assert record.channel_names == ("Step A - Voltage - Dev1_ai0",)


def test_signalexpress_csv_steps_of_different_delta_x_are_segments(tmp_path: Path) -> None:
    head = (
        "Date,12/31/03,12/31/03\nTime,16:00:00,16:00:00\nY_Unit_Label,Acceleration (g),Voltage (V)\n"
        "X_Dimension,Time (s),Time (s)\nX0,0.00E+00,0.00E+00\nDelta_X,0.000488,0.001000\n"
        "***End_of_Header***,,\nX_Value,Step 1 - Acceleration - a,Step 2 - Voltage - v\n"
    )
    rows = "".join(f"{k * 0.000488:.6f},{k * 0.1:.6f},{k * 0.2:.6f}\n" for k in range(6))
    path = _write(tmp_path / "steps.csv", head + rows)
    result = _bench("import", path, "-o", tmp_path / "s.h5")
    assert result.exit_code == 0, result.output
    record = import_file(path)
    assert record.sample_rate == 2048.0
    assert record.metadata["import"]["segments_in_file"] == 2
    assert record.start_datetime == ""  # 12/31/03 16:00:00 is the 1904 epoch in US-Pacific time


# --- time columns with NaN / inf --------------------------------------------------------------------


def test_nan_time_cell_does_not_halve_the_rate(tmp_path: Path) -> None:
    record = import_file(_write(tmp_path / "tnan.csv", "time,a\n0,1\n0.001,2\nNaN,3\n0.003,4\n0.004,5\n"))
    assert record.sample_rate == 1000.0 or any("line 4" in w for w in record.warnings)


def test_nan_first_time_cell_keeps_the_start(tmp_path: Path) -> None:
    rows = "".join(f"{k / 1000:.6f},{k}\n" for k in range(1, 100))
    record = import_file(_write(tmp_path / "t0.csv", "time,a\nNaN,0\n" + rows))
    assert record.start_time == 0.0 or any("line 2" in w for w in record.warnings)


def test_nan_time_cell_is_named_not_called_a_gap(tmp_path: Path) -> None:
    rows = [f"{k / 1000:.6f},{k}" for k in range(100)]
    rows[50] = "NaN,50"  # line 52
    record = import_file(_write(tmp_path / "tmid.csv", "time,a\n" + "\n".join(rows) + "\n"))
    assert record.sample_rate == 1000.0
    assert any("line 52" in w for w in record.warnings)
    assert record.metadata["import"]["time_axis"]["n_gaps"] == 0  # no sample is missing


def test_time_column_in_milliseconds_is_not_read_as_seconds(tmp_path: Path) -> None:
    rows = "".join(f"{k},{k * 0.5}\n" for k in range(10))
    record = import_file(_write(tmp_path / "ms.csv", "time (ms),a\n" + rows))
    assert record.sample_rate == 1000.0 or any("ms" in w for w in record.warnings)


def test_unix_time_column_at_1024_hz_is_uniform(tmp_path: Path) -> None:
    """docs/replay.md: the print resolution is at least the spacing of doubles at the times."""
    rows = "".join(f"{1.7e9 + k / 1024:.6f},{k}\n" for k in range(2048))
    record = import_file(_write(tmp_path / "unix.csv", "time,a\n" + rows))
    assert record.sample_rate == 1024.0
    assert not any("not uniform" in w for w in record.warnings)  # the steps scatter by the printing only


def test_inf_in_time_column_is_refused_naming_the_line(tmp_path: Path) -> None:
    path = _write(tmp_path / "tinf.csv", "time,a\n0,1\n0.001,2\ninf,3\n0.003,4\n0.004,5\n")
    _refused(_bench("import", path, "-o", tmp_path / "t.h5"), "tinf.csv", "line 5")


# --- outputs and maps -------------------------------------------------------------------------------


def test_existing_output_and_the_input_itself_are_refused(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    path = _write(tmp_path / "x.csv", "time,a\n0,1\n0.001,2\n0.002,3\n")
    before = path.read_bytes()
    assert _bench("import", path).exit_code == 0
    written = (tmp_path / "x.h5").read_bytes()
    _refused(_bench("import", path), "x.h5", "--overwrite")
    assert (tmp_path / "x.h5").read_bytes() == written
    _refused(_bench("import", path, "-o", path, "--overwrite"), "input itself")
    (tmp_path / "link.h5").symlink_to(path)
    _refused(_bench("import", path, "-o", tmp_path / "link.h5", "--overwrite"), "input itself")
    assert path.read_bytes() == before


def test_output_that_is_not_h5_is_refused(tmp_path: Path) -> None:
    path = _write(tmp_path / "x.csv", "time,a\n0,1\n0.001,2\n0.002,3\n")
    other = _write(tmp_path / "other.csv", "time,b\n0,5\n")  # another export beside it
    _refused(_bench("import", path, "-o", other, "--overwrite"), ".h5")
    assert other.read_text() == "time,b\n0,5\n"


def test_map_naming_an_absent_column_names_map_line_and_file(tmp_path: Path) -> None:
    path = _write(tmp_path / "x.csv", "time,a\n0,1\n0.001,2\n0.002,3\n")
    cmap = _write(
        tmp_path / "map.toml", '[channels."a"]\nunit = "g"\n\n[channels."nope"]\nsensor = "top-x"\n'
    )
    result = _bench("import", path, "--channels", cmap, "-o", tmp_path / "m.h5")
    _refused(result, "map.toml", "line 4", "'nope'", "x.csv")


def test_tdms_map_naming_an_absent_channel_lists_every_group(tmp_path: Path) -> None:
    groups = {f"trial{k}": {"ai0": (np.arange(3.0), {"wf_increment": 0.001})} for k in (1, 2)}
    path = _tdms(tmp_path / "t.tdms", groups)
    cmap = _write(tmp_path / "map.toml", '[channels."trial3/ai0"]\nsensor = "bottom-x"\nunit = "g"\n')
    error = _refused(_bench("import", path, "--channels", cmap, "-o", tmp_path / "m.h5"), "trial3/ai0")
    assert "trial1/ai0" in error
    assert "trial2/ai0" in error


# --- TDMS --------------------------------------------------------------------------------------------


def test_tdms_groups_of_different_rates_are_not_parallel(tmp_path: Path) -> None:
    groups = {
        "fast": {"a": (np.arange(8.0), {"wf_increment": 0.001, "wf_start_time": T0, "unit_string": "V"})},
        "slow": {"b": (np.arange(4.0), {"wf_increment": 0.002, "wf_start_time": T0, "unit_string": "V"})},
    }
    path = _tdms(tmp_path / "rates.tdms", groups)
    record = import_file(path)
    assert record.channel_names == ("a",)
    assert record.sample_rate == 1000.0
    (listing,) = [w for w in record.warnings if "segments" in w]
    assert "fast" in listing
    assert "slow" in listing
    cmap = _write(
        tmp_path / "map.toml",
        '[channels."fast/a"]\nsensor = "bottom-x"\nsensitivity = "100 mV/g"\n'
        '[channels."slow/b"]\nsensor = "bottom-y"\nsensitivity = "100 mV/g"\n',
    )
    _refused(_bench("import", path, "--channels", cmap, "-o", tmp_path / "m.h5"), "map.toml", "one rate")


def test_tdms_map_picks_the_group_of_untimed_trials(tmp_path: Path) -> None:
    groups = {f"trial{k}": {"ai0": (np.arange(3.0) + 10 * k, {"wf_increment": 0.001})} for k in (1, 2)}
    path = _tdms(tmp_path / "trials.tdms", groups)
    cmap = _write(tmp_path / "map.toml", '[channels."trial2/ai0"]\nsensor = "bottom-x"\nunit = "g"\n')
    record = import_file(path, channel_map=cmap)
    assert_array_equal(record.data[:, 0], [20, 21, 22])
    assert record.channel_names == ("bottom-x",)


def test_tdms_digital_line_is_not_clipping(tmp_path: Path) -> None:
    door = np.tile([0.0] * 5 + [1.0] * 5, 20)
    timed = {"wf_increment": 0.001}
    groups = {"g": {"door": (door, timed), "acc": (np.sin(np.arange(200.0)), timed)}}
    record = import_file(_tdms(tmp_path / "dig.tdms", groups))
    assert [c.clipped for c in record.channels] == [0, 0]
    assert not any("clipping" in w for w in record.warnings)


def test_tdms_numeric_text_with_an_empty_entry_is_read_with_nan(tmp_path: Path) -> None:
    groups = {"g": {"num": (np.array(["1.5", "", "3"]), {"wf_increment": 0.001})}}
    record = import_file(_tdms(tmp_path / "s.tdms", groups))
    _same_bits(record.data[:, 0], ["1.5", "nan", "3"])


def test_tdms_complex_channel_is_not_cut_to_its_real_part(tmp_path: Path) -> None:
    timed = {"wf_increment": 0.001}
    groups = {"g": {"spectrum": (np.array([1 + 2j, 3 - 1j, 0.5j]), timed), "a": (np.arange(3.0), timed)}}
    path = _tdms(tmp_path / "cx.tdms", groups)
    with warnings.catch_warnings(record=True) as caught:  # as outside pytest: warnings are not errors
        warnings.simplefilter("always")
        record = import_file(path)
    assert not caught, [str(w.message) for w in caught]
    assert record.channel_names == ("a",)  # skipped, as a text channel is
    assert any("'spectrum'" in w for w in record.warnings)


def test_tdms_of_text_channels_only_names_them(tmp_path: Path) -> None:
    path = _tdms(tmp_path / "labels.tdms", {"g": {"label": (np.array(["a", "b"]), {"wf_increment": 0.001})}})
    _refused(_bench("import", path, "-o", tmp_path / "l.h5"), "labels.tdms", "'label'")


def test_info_without_time_axis_lists_skipped_text_channels(tmp_path: Path) -> None:
    groups = {"g": {"a": (np.arange(4.0), {"wf_increment": 1.0}), "note": (np.array(list("wxyz")), {})}}
    path = _tdms(tmp_path / "w1.tdms", groups)
    _refused(_bench("import", path, "-o", tmp_path / "w.h5"), "w1.tdms", "--rate")
    info = _bench("info", path)
    assert info.exit_code == 0, info.output
    assert "'note'" in info.output


def test_tdms_start_is_not_called_local_time(tmp_path: Path) -> None:
    timed = {"wf_increment": 0.001, "wf_start_time": T0}
    path = _tdms(tmp_path / "utc.tdms", {"g": {"a": (np.arange(4.0), timed)}})
    imported = _bench("import", path, "-o", tmp_path / "u.h5")
    assert imported.exit_code == 0, imported.output
    info = _bench("info", tmp_path / "u.h5")
    for output in (imported.output, info.output):
        assert "2024-05-01T10:00:00" in output
        assert "local time" not in output


def test_info_of_a_tdms_record_names_no_line(tmp_path: Path) -> None:
    path = _tdms(tmp_path / "b.tdms", {"g": {"a": (np.arange(4.0), {"wf_increment": 0.001})}})
    info = _bench("info", path)
    assert info.exit_code == 0, info.output
    assert "line 0" not in info.output


# --- clipping ----------------------------------------------------------------------------------------


def test_tachometer_pulses_are_not_clipping(tmp_path: Path) -> None:
    pulses = np.zeros(1000)
    for s in range(0, 1000, 100):
        pulses[s : s + 50] = 5.0
        pulses[s - 1] = 2.5 if s else 0.0  # the converter caught the rising edge half way
    acc = np.sin(np.arange(1000) / 7)
    text = "time,tach,acc\n" + "".join(
        f"{k / 1000!r},{float(p)!r},{float(a)!r}\n" for k, (p, a) in enumerate(zip(pulses, acc, strict=True))
    )
    path = _write(tmp_path / "tach.csv", text)
    cmap = _write(tmp_path / "map.toml", '[channels."tach"]\nsensor = "tachometer"\n')
    record = import_file(path, channel_map=cmap)
    assert record.channels[0].clipped == 0
    assert not any("clipping" in w for w in record.warnings)


def test_whitespace_table_with_names_and_negatives(tmp_path: Path) -> None:
    text = "  t      a       b\n  0.000  -1.5    2\n  0.001   2.5   -3e-3\n  0.002  -3.5    4\n"
    record = import_file(_write(tmp_path / "ws.txt", text))
    assert record.channel_names == ("a", "b")
    _same_bits(record.data[:, 1], ["2", "-3e-3", "4"])
    assert record.sample_rate == 1000.0
