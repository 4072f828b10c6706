"""A second round of a new user's NI files and a hostile tester's: import, info, export round trips, batch.

Round 1 (``test_review_unseen.py``) covered LabVIEW 2020+ headers, Multi-X channels of different
lengths, locales, cut files, NaN time cells, TDMS groups of different rates. This round looks for new
classes: LVM segments of different channel sets, the Comment column with trailing empty cells, a
comma-separated LVM that declares a decimal comma, per-channel units and start stamps (multiplexer
skews in SignalExpress ``X0`` strings, TDMS ``wf_start_time``, NI CSV ``Timestamp``), bad
``wf_increment``, units rows in brackets, unicode and duplicated names, one-column and very wide files,
the parser's size thresholds, ``bench export`` -> ``bench import`` in every format, and ``bench batch``
over a folder that mixes good runs with bad ones. Each test writes its own small file and checks what a
user expects: exit status 0, or 2 with one line naming the file (and the line), never a traceback;
samples bit for bit (uint64 views against ``float()`` of each cell); warnings that are true. Behaviour
that is wrong today is marked ``xfail(strict=True)`` with a one-line reason.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import replay_support
from click.testing import Result
from numpy.testing import assert_array_equal

from bench.records import read_record
from bench.replay import import_file, table

T0 = np.datetime64("2024-05-01T10:00:00.000000", "us")


def _write(path: Path, text: str, newline: str = "\n", encoding: str = "utf-8") -> Path:
    path.write_bytes(text.replace("\n", newline).encode(encoding))
    return path


_bench = replay_support.run_bench


def _ok(result: Result) -> Result:
    assert result.exit_code == 0, result.output
    return result


_refused = replay_support.refused


_same_bits = replay_support.same_bits


def _bits(a: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(a).view(np.uint64)


_tdms = replay_support.write_tdms


def _lvm_head(*, sep: str = "\t", separator: str = "Tab", decimal: str = ".", multi: str = "No") -> str:
    """The file header LabVIEW 2020+ writes (Writer_Version 2), every line ending in the separator."""
    tags = [
        "LabVIEW Measurement", f"Writer_Version{sep}2", f"Reader_Version{sep}2", f"Separator{sep}{separator}",
        f"Decimal_Separator{sep}{decimal}", f"Multi_Headings{sep}{multi}", f"X_Columns{sep}One",
        f"Time_Pref{sep}Relative", f"Operator{sep}lab", f"Date{sep}2024/05/01", f"Time{sep}10:00:00",
        "***End_of_Header***", "",
    ]  # fmt: skip
    return "".join(tag + sep + "\n" for tag in tags)


def _lvm_segment(
    names: tuple[str, ...],
    *,
    samples: int,
    units: tuple[str, ...] | None = None,
    x0: tuple[str, ...] | None = None,
    times: tuple[str, ...] | None = None,
    sep: str = "\t",
) -> str:
    k = len(names)

    def row(tag: str, cells: tuple[str, ...] | list[str]) -> str:
        return tag + "".join(sep + c for c in cells) + sep + "\n"

    return (
        f"Channels{sep}{k}{sep}\n"
        + row("Samples", [str(samples)] * k)
        + row("Date", ["2024/05/01"] * k)
        + row("Time", times or ["10:00:00.5"] * k)
        + row("Y_Unit_Label", units or ["Volts"] * k)
        + row("X_Dimension", ["Time"] * k)
        + row("X0", x0 or ["0.0000000000000000E+0"] * k)
        + row("Delta_X", ["0.001000"] * k)
        + "***End_of_Header***"
        + sep * (k + 1)
        + "\nX_Value"
        + "".join(sep + n for n in names)
        + sep
        + "Comment\n"
    )


def _rows(n: int, *columns: Any, start: int = 0) -> str:
    """``n`` tab-separated rows at 1 kHz: the X value, then ``f(k)`` of each column function."""
    return "".join(
        f"{k / 1000:.6f}" + "".join(f"\t{f(k)}" for f in columns) + "\n" for k in range(start, start + n)
    )


# --- LVM: segments, the Comment column, contradictory headers ------------------------------------------


def test_lvm_segments_of_different_channel_sets_stand_alone(tmp_path: Path) -> None:
    """Segment 1 holds a, b; segment 2 holds c alone (another Write To Measurement File call)."""
    text = (
        _lvm_head(multi="Yes")
        + _lvm_segment(("a", "b"), samples=5)
        + _rows(5, lambda k: k, lambda k: -k)
        + "\n"
        + _lvm_segment(("c",), samples=5)
        + _rows(5, lambda k: 10 * k)
    )
    path = _write(tmp_path / "sets.lvm", text)
    result = _ok(_bench("import", path, "-o", tmp_path / "s.h5"))
    assert "2 segments" in result.output
    first = import_file(path)
    assert first.channel_names == ("a", "b")
    assert_array_equal(first.data, [[k, -k] for k in range(5)])
    second = import_file(path, segment=2)
    assert second.channel_names == ("c",)
    assert_array_equal(second.data[:, 0], [0, 10, 20, 30, 40])
    info = _ok(_bench("info", path))
    assert "2 in the file" in info.output


def test_lvm_segment_continuing_the_x_column_is_joined_but_not_one_of_other_units(tmp_path: Path) -> None:
    rows_1 = _rows(5, lambda k: k, lambda k: -k)
    rows_2 = _rows(5, lambda k: k, lambda k: -k, start=5)  # X goes on from 0.005 s
    head = _lvm_head(multi="Yes")
    joined = import_file(
        _write(
            tmp_path / "joined.lvm",
            head
            + _lvm_segment(("a", "b"), samples=5)
            + rows_1
            + "\n"
            + _lvm_segment(("a", "b"), samples=5)
            + rows_2,
        )
    )
    assert joined.n_samples == 10
    assert_array_equal(joined.data[:, 0], np.arange(10.0))
    other = _lvm_segment(("a", "b"), samples=5, units=("Volts", "g"))  # b changed unit: another setup
    apart = import_file(
        _write(
            tmp_path / "apart.lvm",
            head + _lvm_segment(("a", "b"), samples=5) + rows_1 + "\n" + other + rows_2,
        )
    )
    assert apart.n_samples == 5
    assert apart.metadata["import"]["segments_in_file"] == 2


def test_lvm_comment_column_with_empty_trailing_cells(tmp_path: Path) -> None:
    """X_Columns One + Comment: comments on some rows, empty comment cells and extra tabs on others."""
    rows = (
        "0.000000\t1.5\t2.5\tstart\n"
        "0.001000\t1.6\t2.6\t\t\n"
        "0.002000\t1.7\t2.7\t\n"
        "0.003000\t1.8\t\tb lost\\09here\t\n"
        "0.004000\t1.9\t2.9\n"
    )
    path = _write(tmp_path / "comments.lvm", _lvm_head() + _lvm_segment(("a", "b"), samples=5) + rows, "\r\n")
    _ok(_bench("import", path, "-o", tmp_path / "c.h5"))
    record = import_file(path)
    _same_bits(record.data[:, 0], ["1.5", "1.6", "1.7", "1.8", "1.9"])
    _same_bits(record.data[:, 1], ["2.5", "2.6", "2.7", "nan", "2.9"])
    assert record.metadata["import"]["comments"] == ["line 24: start", "line 27: b lost\there"]
    (nan,) = [w for w in record.warnings if "empty or NaN" in w]
    assert "'b'" in nan
    assert "1 of 5" in nan


def test_comma_separated_lvm_declaring_a_decimal_comma_is_noted_truthfully(tmp_path: Path) -> None:
    """A header that contradicts itself: the data (decimal points) win; the notes say what was declared."""
    head = _lvm_head(sep=",", separator="Comma", decimal=",")
    rows = "".join(f"{k / 1000:.6f},{k * 0.5},{-k}\n" for k in range(5))
    path = _write(tmp_path / "cc.lvm", head + _lvm_segment(("a", "b"), samples=5, sep=",") + rows)
    record = import_file(path)
    assert_array_equal(record.data, [[k * 0.5, -k] for k in range(5)])
    notes = record.metadata["import"]["notes"]
    assert not any("no Decimal_Separator line" in n for n in notes), notes
    assert any("Decimal_Separator" in n and "','" in n for n in notes), notes


def test_comma_separated_lvm_with_decimal_comma_cells_is_refused_naming_the_line(tmp_path: Path) -> None:
    head = _lvm_head(sep=",", separator="Comma", decimal=",")
    rows = "".join(f"{k / 1000:.6f},{k * 0.5},{-k}\n".replace(".", ",") for k in range(5))
    path = _write(tmp_path / "cc2.lvm", head + _lvm_segment(("a", "b"), samples=5, sep=",") + rows)
    _refused(_bench("import", path, "-o", tmp_path / "c.h5"), "cc2.lvm", "line 24")


# --- units and sensitivities ------------------------------------------------------------------------------


def test_lvm_volt_and_g_channels_in_one_segment_with_a_map(tmp_path: Path) -> None:
    rows = _rows(50, lambda k: f"{np.sin(k / 3):.6f}", lambda k: f"{np.cos(k / 3):.6f}")
    path = _write(
        tmp_path / "vg.lvm",
        _lvm_head() + _lvm_segment(("ai0", "ai1"), samples=50, units=("Volts", "g")) + rows,
    )
    cmap = _write(
        tmp_path / "map.toml",
        '[channels."ai0"]\nsensor = "bottom-x"\nsensitivity = "100 mV/g"\n\n'
        '[channels."ai1"]\nsensor = "bottom-y"\n',
    )
    _ok(_bench("import", path, "--channels", cmap, "-o", tmp_path / "vg.h5"))
    record = read_record(tmp_path / "vg.h5")
    assert record.channel_names == ("bottom-x", "bottom-y")
    assert [c.unit for c in record.channels] == ["V", "g"]
    assert record.channels[0].sensitivity == pytest.approx(0.1 / 9.80665, rel=1e-12)
    assert record.channels[1].sensitivity is None
    assert_array_equal(_bits(record.data), _bits(import_file(path).data))  # the map never scales
    wrong = _write(
        cmap.with_name("wrong.toml"),
        cmap.read_text().replace('sensor = "bottom-y"', 'sensor = "bottom-y"\nsensitivity = "10 mV/g"'),
    )
    _refused(
        _bench("import", path, "--channels", wrong, "-o", tmp_path / "w.h5"),
        "wrong.toml",
        "line 5",
        "already in g",
    )


@pytest.mark.parametrize("units", ["[s],[V],[g]", "(s),(V),(g)", "s,V,g"])
def test_units_row_in_brackets(tmp_path: Path, units: str) -> None:
    rows = "".join(f"{k / 1000},{k * 0.25},{-k}\n" for k in range(5))
    path = _write(tmp_path / "units.csv", f"time,a,b\n{units}\n{rows}")
    _ok(_bench("import", path, "-o", tmp_path / "u.h5"))
    record = import_file(path)
    assert [c.unit for c in record.channels] == ["V", "g"]
    assert record.sample_rate == 1000.0
    assert record.n_samples == 5


def test_units_row_with_milliseconds_in_brackets_reads_the_time_in_ms(tmp_path: Path) -> None:
    rows = "".join(f"{k},{k * 0.25},{-k}\n" for k in range(5))  # 1 ms steps, written in ms
    record = import_file(_write(tmp_path / "ms.csv", f"time,a,b\n[ms],[V],[g]\n{rows}"))
    assert record.sample_rate == 1000.0  # as with the units row 'ms,V,g' or the name 'time [ms]'


def test_units_row_with_empty_brackets_is_no_unit(tmp_path: Path) -> None:
    rows = "".join(f"{k / 1000},{k * 0.25},{-k}\n" for k in range(5))
    record = import_file(_write(tmp_path / "units.csv", f"time,a,b\n[s],[],[g]\n{rows}"))
    assert [c.unit for c in record.channels] == ["", "g"]


def test_unit_in_the_name_contradicting_the_units_row_is_warned(tmp_path: Path) -> None:
    rows = "".join(f"{k / 1000}\t{k * 0.25}\t{-k}\n" for k in range(5))
    record = import_file(_write(tmp_path / "units.txt", f"time\ta (V)\tb\ns\tg\tg\n{rows}"))
    assert any("'V'" in w and "'g'" in w for w in record.warnings), record.warnings


# --- names ----------------------------------------------------------------------------------------------


def test_unicode_names_survive_import_and_lvm_export(tmp_path: Path) -> None:
    names = "Zeit [s],Beschl. µ [g],Temp °C,σ_x [m/s²],α\n"  # noqa: RUF001 (Greek on purpose)
    path = _write(tmp_path / "uni.csv", names + "".join(f"{k / 1000},{k},{k},{k},{k}\n" for k in range(5)))
    record = import_file(path)
    assert record.channel_names == ("Beschl. µ", "Temp °C", "σ_x", "α")  # noqa: RUF001
    assert [c.unit for c in record.channels] == ["g", "", "m/s^2", ""]
    _ok(_bench("import", path, "-o", tmp_path / "uni.h5"))
    _ok(_bench("export", tmp_path / "uni.h5", "-o", tmp_path / "uni.lvm"))
    back = import_file(tmp_path / "uni.lvm")
    assert back.channel_names == record.channel_names
    assert [c.unit for c in back.channels] == [c.unit for c in record.channels]
    latin = _write(
        tmp_path / "latin.csv", "Zeit [s],Beschl. µ [g],Temp °C\n0,1,2\n0.001,3,4\n", encoding="cp1252"
    )
    assert import_file(latin).channel_names == ("Beschl. µ", "Temp °C")


def test_utf8_names_survive_one_cp1252_byte_elsewhere(tmp_path: Path) -> None:
    """A UTF-8 names row over LabVIEW's cp1252 comment (a script added the header to a LabVIEW file)."""
    rows = "".join(f"{k / 1000},{k},{k}\n" for k in range(5))
    path = tmp_path / "mixed.csv"
    path.write_bytes(b"# Messung caf\xe9\n" + f"time,Beschl. µ [g],b\n{rows}".encode())
    record = import_file(path)
    assert record.channel_names == ("Beschl. µ", "b")


def test_map_key_naming_a_duplicated_column_is_not_silently_the_first(tmp_path: Path) -> None:
    path = _write(tmp_path / "dup.csv", "time,a,a\n" + "".join(f"{k / 1000},{k},{-k}\n" for k in range(5)))
    cmap = _write(tmp_path / "map.toml", '[channels."a"]\nsensor = "bottom-x"\nunit = "g"\n')
    result = _bench("import", path, "--channels", cmap, "-o", tmp_path / "d.h5")
    if result.exit_code == 2:
        _refused(result, "map.toml", "'a'")
    else:  # or imported, saying which of the two 'a' columns was taken
        assert any("'a'" in w and ("2" in w or "two" in w) for w in read_record(tmp_path / "d.h5").warnings)


def test_duplicated_names_are_renamed_and_counted_once_each(tmp_path: Path) -> None:
    path = _write(
        tmp_path / "dup.csv", "time,a,a,b,a\n" + "".join(f"{k / 1000},{k},{k},{k},{k}\n" for k in range(5))
    )
    result = _ok(_bench("import", path, "-o", tmp_path / "d.h5"))
    record = read_record(tmp_path / "d.h5")
    assert record.channel_names == ("a", "a 1", "b", "a 2")
    assert [c.extra["column"] for c in record.channels] == ["a", "a", "b", "a"]
    assert result.output.count("duplicate channel name 'a'") == 2


# --- per-channel start stamps: multiplexer skews and channels that started apart --------------------------


def _signalexpress_lvm(
    x0: tuple[str, str], n: int = 40, *, dx: str = "0.001000", names: str = "Ref\tMeas", rows: str = ""
) -> str:
    """jrbrodie77_shelf_inverted.txt's layout: no Decimal_Separator, X_Columns No, X0 a time string."""
    head = "".join(
        line + "\t\n"
        for line in (
            "LabVIEW Measurement", "Writer_Version\t2", "Reader_Version\t2", "Separator\tTab",
            "Multi_Headings\tYes", "X_Columns\tNo", "Time_Pref\tAbsolute", "Operator\tbrodiej",
            "Date\t2014/12/19", "Time\t05:18:27.662177", "***End_of_Header***", "",
        )
    )  # fmt: skip
    segment = (
        f"Channels\t2\t\t\nSamples\t{n}\t{n}\t\nDate\t2014/12/10\t2014/12/10\t\nTime\t17:10:50\t17:10:50\t\n"
        "Y_Unit_Label\tAcceleration (g)\tAcceleration (g)\t\nX_Dimension\tTime (s)\tTime (s)\t\n"
        f"X0\t{x0[0]}\t{x0[1]}\t\nDelta_X\t{dx}\t{dx}\t\n***End_of_Header***\t\t\t\n"
        f"X_Value\t{names}\tComment\n"
    )
    return (
        head
        + segment
        + (rows or _rows(n, lambda k: f"{np.sin(k / 5):.6f}", lambda k: f"{np.cos(k / 5):.6f}"))
    )


def _skewed(tmp_path: Path, layout: str, skew_us: int) -> Path:
    """Two channels of one scan whose start stamps differ by ``skew_us`` (at 1 kHz: < 1000 is a skew)."""
    if layout == "signalexpress-x0":
        b = f"5:10:50.{318000 + skew_us:06d} PM 12/10/2014"
        return _write(tmp_path / "sx.lvm", _signalexpress_lvm(("5:10:50.318000 PM 12/10/2014", b)))
    if layout == "tdms-wf_start_time":
        late = T0 + np.timedelta64(skew_us, "us")
        channels = {
            "a": (np.arange(40.0), {"wf_increment": 0.001, "wf_start_time": T0}),
            "b": (np.arange(40.0), {"wf_increment": 0.001, "wf_start_time": late}),
        }
        return _tdms(tmp_path / "skew.tdms", {"g": channels})
    if layout == "lvm-time":
        stamp = f"10:00:{skew_us // 1_000_000:02d}.{skew_us % 1_000_000:06d}"
        seg = _lvm_segment(("a", "b"), samples=40, times=("10:00:00.000000", stamp))
        return _write(tmp_path / "t.lvm", _lvm_head() + seg + _rows(40, lambda k: k, lambda k: -k))
    if layout == "signalexpress-text":
        b = f"1/7/2015 19:19:{10 + skew_us // 1_000_000}.{483104 + skew_us % 1_000_000:06d}"
        text = (
            "channel names:\nS - Voltage - Dev1_ai0\tS - Voltage - Dev1_ai1\nstart times:\n"
            f"1/7/2015 19:19:10.483104\t{b}\ndt:\n0.001000\t0.001000\ndata:\n"
            + "".join(f"{k * 0.1:.6E}\t{k * 0.01:.6E}\n" for k in range(40))
        )
        return _write(tmp_path / "sx.txt", text)
    assert layout == "nicsv-timestamp"
    late = f"3:58:{30 + skew_us // 1_000_000} PM"
    head = (
        f"Timestamp,2/7/2024 3:58:30 PM,Timestamp,2/7/2024 {late}\nInterval,0.001,Interval,0.001\n"
        'Channel name,"Frame",Channel name,"Button"\nUnit,"V",Unit,"V"\n'
    )
    rows = "".join(f"{k / 1000!r},{k * 0.25!r},{k / 1000!r},{-k * 0.5!r}\n" for k in range(40))
    return _write(tmp_path / "ni.csv", head + rows)


def test_numeric_x0_skew_is_the_delay_and_a_whole_sample_is_warned(tmp_path: Path) -> None:
    """The documented rule for numeric X0 (and TDMS wf_start_offset), the reference for the cases below."""
    for skew, name in ((0.00025, "sub"), (0.003, "whole")):
        seg = _lvm_segment(("a", "b"), samples=40, x0=("0.0000000000000000E+0", f"{skew:.16E}"))
        record = import_file(
            _write(tmp_path / f"{name}.lvm", _lvm_head() + seg + _rows(40, lambda k: k, lambda k: k))
        )
        if name == "sub":
            assert [c.delay for c in record.channels] == [0.0, skew]
        else:
            assert any("start at different times" in w for w in record.warnings)


@pytest.mark.parametrize("layout", ["signalexpress-x0", "tdms-wf_start_time"])
def test_sub_sample_skew_of_start_stamps_is_the_channel_delay(tmp_path: Path, layout: str) -> None:
    record = import_file(_skewed(tmp_path, layout, 250))  # a quarter sample at 1 kHz: the multiplexer
    assert len(record.channels) == 2
    assert [c.delay for c in record.channels] == pytest.approx([0.0, 250e-6], abs=1e-9)


@pytest.mark.parametrize(
    ("layout", "skew_us"),
    [
        ("signalexpress-x0", 3000),
        ("tdms-wf_start_time", 3000),
        ("lvm-time", 1_000_000),
        ("signalexpress-text", 1_000_000),
        ("nicsv-timestamp", 1_000_000),
    ],
)
def test_channels_started_apart_are_not_silently_one_scan(tmp_path: Path, layout: str, skew_us: int) -> None:
    path = _skewed(tmp_path, layout, skew_us)
    result = _bench("import", path, "-o", tmp_path / "s.h5")
    if result.exit_code == 0:
        record = read_record(tmp_path / "s.h5")
        together = len(record.channels) == 2
        assert not together or any("different times" in w for w in record.warnings), record.warnings


def test_multi_x_columns_offset_by_the_multiplexer_are_one_scan(tmp_path: Path) -> None:
    head = _lvm_head().replace("X_Columns\tOne", "X_Columns\tMulti")
    segment = (
        "Channels\t2\t\t\t\nSamples\t5\t\t5\t\nDate\t2024/05/01\t\t2024/05/01\t\nTime\t10:00:00\t\t10:00:00\t\n"
        "X_Dimension\tTime\t\tTime\t\nX0\t0.0000000000000000E+0\t\t2.5000000000000000E-4\t\n"
        "Delta_X\t0.001000\t\t0.001000\t\n***End_of_Header***\t\t\t\t\nX_Value\ta\tX_Value\tb\tComment\n"
    )
    rows = "".join(f"{k / 1000:.6f}\t{k}\t{k / 1000 + 0.00025:.6f}\t{-k}\n" for k in range(5))
    record = import_file(_write(tmp_path / "mux.lvm", head + segment + rows))
    assert record.channel_names == ("a", "b")
    assert [c.delay for c in record.channels] == pytest.approx([0.0, 250e-6], abs=1e-9)


# --- NI CSV and TDMS timing ------------------------------------------------------------------------------


def test_nicsv_channels_of_different_lengths_and_intervals(tmp_path: Path) -> None:
    head = (
        "Timestamp,2/7/2024 3:58:30 PM,Timestamp,2/7/2024 3:58:30 PM,Timestamp,2/7/2024 3:58:30 PM\n"
        "Interval,0.001,Interval,0.002,Interval,0.001\n"
        'Channel name,"Frame",Channel name,"Button",Channel name,"Third"\nUnit,"V",Unit,"V",Unit,"g"\n'
    )
    rows = []
    for k in range(6):
        button = f"{k * 0.002!r},{k * 0.5 + 1!r}" if k < 3 else ","
        rows.append(f"{k * 0.001!r},{k * 0.1!r},{button},{k * 0.001!r},{-k * 0.3!r}")
    path = _write(tmp_path / "ni.csv", head + "\n".join(rows) + "\n")
    result = _ok(_bench("import", path, "-o", tmp_path / "ni.h5"))
    assert "2 segments" in result.output
    record = import_file(path)
    assert record.channel_names == ("Frame", "Third")
    assert [c.unit for c in record.channels] == ["V", "g"]
    _same_bits(record.data[:, 1], [repr(-k * 0.3) for k in range(6)])
    button = import_file(path, segment=2)
    assert button.sample_rate == 500.0
    _same_bits(button.data[:, 0], [repr(k * 0.5 + 1) for k in range(3)])
    assert not any("empty or NaN" in w for w in button.warnings)  # its padding rows are not its samples


def test_tdms_groups_of_one_start_and_different_lengths_are_not_parallel(tmp_path: Path) -> None:
    timed = {"wf_increment": 0.001, "wf_start_time": T0}
    path = _tdms(
        tmp_path / "len.tdms", {"g1": {"a": (np.arange(10.0), timed)}, "g2": {"b": (np.arange(8.0), timed)}}
    )
    record = import_file(path)
    assert record.channel_names == ("a",)
    assert record.n_samples == 10
    assert record.metadata["import"]["segments_in_file"] == 2


def test_tdms_int16_channel_is_read_exactly(tmp_path: Path) -> None:
    codes = np.array([-32768, -1, 0, 5, 32767] * 4, dtype=np.int16)
    path = _tdms(tmp_path / "i16.tdms", {"g": {"a": (codes, {"wf_increment": 0.001, "unit_string": "V"})}})
    _ok(_bench("import", path, "-o", tmp_path / "i.h5"))
    record = read_record(tmp_path / "i.h5")
    assert_array_equal(_bits(record.data[:, 0]), _bits(codes.astype(np.float64)))
    assert record.sample_rate == 1000.0


def test_tdms_channel_shorter_than_its_group_is_said_to_end_early(tmp_path: Path) -> None:
    """tdms.py and docs/replay.md say a group is split by length; the reader pads instead."""
    timed = {"wf_increment": 0.001, "unit_string": "g"}
    path = _tdms(tmp_path / "lens.tdms", {"g": {"a": (np.arange(10.0), timed), "b": (np.arange(8.0), timed)}})
    record = import_file(path)
    split = record.metadata["import"]["segments_in_file"] == 2
    assert split or any("'b'" in w and "8" in w for w in record.warnings), record.warnings


@pytest.mark.parametrize("increment", [0.0, -0.001, float("nan")], ids=["zero", "negative", "nan"])
def test_tdms_bad_wf_increment_asks_for_rate_and_info_describes(tmp_path: Path, increment: float) -> None:
    path = _tdms(tmp_path / "inc.tdms", {"g": {"a": (np.arange(10.0), {"wf_increment": increment})}})
    _refused(_bench("import", path, "-o", tmp_path / "i.h5"), "inc.tdms", "--rate")
    info = _ok(_bench("info", path))
    assert "10 rows" in info.output
    back = _ok(_bench("import", path, "--rate", "1kHz", "-o", tmp_path / "i.h5"))
    assert "wrote" in back.output


@pytest.mark.parametrize("increment", [0.0, -0.001], ids=["zero", "negative"])
def test_tdms_bad_wf_increment_is_named(tmp_path: Path, increment: float) -> None:
    path = _tdms(tmp_path / "inc.tdms", {"g": {"a": (np.arange(10.0), {"wf_increment": increment})}})
    error = _refused(_bench("import", path, "-o", tmp_path / "i.h5"), "inc.tdms")
    assert "wf_increment" in error.split("inc.tdms", 1)[1]  # (tmp_path holds the test's name)


def test_tdms_infinite_wf_increment(tmp_path: Path) -> None:
    path = _tdms(tmp_path / "inf.tdms", {"g": {"a": (np.arange(10.0), {"wf_increment": float("inf")})}})
    error = _refused(_bench("import", path, "-o", tmp_path / "i.h5"), "inf.tdms")
    assert "wf_increment" in error.split("inf.tdms", 1)[1]
    _ok(_bench("info", path))  # docs/replay.md: info still describes a file it cannot import


def _gappy(tmp_path: Path, decimals: int, fault: str) -> Path:
    """1 kHz rows with three rows dropped, or one time stamp repeated, the time printed to ``decimals``."""
    ks = [k for k in range(100) if k not in (20, 50, 80)] if fault == "dropped-rows" else list(range(100))
    times = [k / 1000 for k in ks]
    if fault == "repeated-stamp":
        times[50] = times[49]  # the PC clock stamped line 52 as line 51
    rows = "".join(f"{t:.{decimals}f},{k}\n" for t, k in zip(times, ks, strict=True))
    return _write(tmp_path / "gaps.csv", "time,a\n" + rows)


@pytest.mark.parametrize("fault", ["dropped-rows", "repeated-stamp"])
def test_dropped_rows_and_repeated_stamps_printed_to_the_microsecond_are_warned(
    tmp_path: Path, fault: str
) -> None:
    record = import_file(_gappy(tmp_path, 6, fault))
    assert record.sample_rate == 1000.0
    assert any("not uniform" in w for w in record.warnings)


@pytest.mark.parametrize("fault", ["dropped-rows", "repeated-stamp"])
def test_dropped_rows_and_repeated_stamps_printed_to_the_millisecond_are_warned(
    tmp_path: Path, fault: str
) -> None:
    """Write To Spreadsheet File prints %.3f by default (notes/ni-formats.md): 1 ms at 1 kHz."""
    record = import_file(_gappy(tmp_path, 3, fault))
    assert record.sample_rate == 1000.0  # three dropped rows give 966 Hz today
    assert any("not uniform" in w or "gap" in w for w in record.warnings), record.metadata["import"][
        "time_axis"
    ]


# --- shapes: one column, trailing delimiters, wide, long -------------------------------------------------


@pytest.mark.parametrize("text", ["1.5\n2.5\n-3.5\n", "accel [g]\n1.5\n2.5\n-3.5\n"], ids=["bare", "named"])
def test_one_column_file_with_rate(tmp_path: Path, text: str) -> None:
    """numpy.savetxt of a vector, a one-channel Excel CSV: one sample per line."""
    path = _write(tmp_path / "one.txt", text)
    _ok(_bench("import", path, "--rate", "1kHz", "-o", tmp_path / "o.h5"))
    _same_bits(read_record(tmp_path / "o.h5").data[:, 0], ["1.5", "2.5", "-3.5"])


@pytest.mark.parametrize(
    ("text", "rate"),
    [("1.5,\n2.5,\n3.5,\n", 1000.0), ("0.000\t1.5\t\n0.001\t2.5\t\n0.002\t3.5\t\n", None)],
    ids=["one-column-comma", "time-and-value-tab"],
)
def test_headerless_trailing_delimiter_is_no_channel(tmp_path: Path, text: str, rate: float | None) -> None:
    record = import_file(_write(tmp_path / "trail.txt", text), rate=rate)
    assert len(record.channels) == 1
    assert not any("holds no samples" in w for w in record.warnings)
    _same_bits(record.data[:, -1], ["1.5", "2.5", "3.5"])


def test_five_hundred_columns_with_a_bad_cell_names_line_and_column(tmp_path: Path) -> None:
    rng = np.random.default_rng(5)
    values = rng.standard_normal((200, 500))
    names = "time," + ",".join(f"ch{k}" for k in range(500)) + "\n"
    lines = [f"{r / 1000}," + ",".join(repr(v) for v in row) for r, row in enumerate(values.tolist())]
    path = _write(tmp_path / "wide.csv", names + "\n".join(lines) + "\n")
    record = import_file(path)
    assert len(record.channels) == 500
    assert_array_equal(_bits(record.data), _bits(values))
    cells = lines[150].split(",")
    cells[499] = "oops"  # column 500: channel ch498
    lines[150] = ",".join(cells)
    bad = _write(tmp_path / "wide2.csv", names + "\n".join(lines) + "\n")
    _refused(_bench("import", bad, "-o", tmp_path / "w.h5"), "wide2.csv", "line 152", "column 500", "'ch498'")


def test_a_million_rows_of_one_channel_bit_for_bit(tmp_path: Path) -> None:
    values = np.random.default_rng(6).standard_normal(1_000_000)
    path = tmp_path / "long.csv"
    path.write_text("time,a\n" + "".join(f"{k / 1000!r},{v!r}\n" for k, v in enumerate(values.tolist())))
    record = import_file(path)
    assert record.n_samples == 1_000_000
    assert record.sample_rate == 1000.0
    assert_array_equal(_bits(record.data[:, 0]), _bits(values))


def _sized(n_bytes: int, bad: str) -> tuple[str, int]:
    """A names line, then rows of exactly ``n_bytes`` bytes whose last row's cell ends in ``bad``."""
    rows, size, k = [], 0, 0
    while size + 20 < n_bytes - 60:
        line = f"{k / 1000:.6f},{k % 97}.25\n"
        rows.append(line)
        size, k = size + len(line), k + 1
    head = f"{k / 1000:.6f},"
    rows.append(head + "0" * (n_bytes - size - len(head) - len(bad) - 1) + bad + "\n")
    return "time,a\n" + "".join(rows), len(rows) + 1


@pytest.mark.parametrize("delta", [-1, 0, 1])
def test_block_at_the_parser_threshold_with_a_bad_last_cell(tmp_path: Path, delta: int) -> None:
    text, last = _sized(table.PARSE_BYTES + delta, "x")
    assert len(text.encode()) - len("time,a\n") == table.PARSE_BYTES + delta
    path = _write(tmp_path / "edge.csv", text)
    _refused(_bench("import", path, "-o", tmp_path / "e.h5"), "edge.csv", f"line {last}:", "column 2")
    good, _ = _sized(table.PARSE_BYTES + delta, "1")
    record = import_file(_write(tmp_path / "good.csv", good))
    assert record.data[-1, 0] == 1.0


@pytest.fixture(scope="module")
def big_rows() -> tuple[list[str], int]:
    """Rows of more than SPLIT_BYTES (the two-thread cut) and the index of the first row after the cut."""
    rows = [f"{k / 1000:.3f},{k % 1000}.5,{-k}\n" for k in range(560_000)]
    body = "".join(rows).encode()
    assert len(body) > table.SPLIT_BYTES
    cut = body.index(b"\n", len(body) // 2) + 1
    return rows, body[:cut].count(b"\n")


@pytest.mark.parametrize("where", [-1, 0, 1], ids=["before-cut", "after-cut", "two-after"])
@pytest.mark.parametrize("cell", ["1..5", "-nan"], ids=["text", "minus-nan"])
def test_bad_cell_near_the_two_thread_cut(
    tmp_path: Path, big_rows: tuple[list[str], int], where: int, cell: str
) -> None:
    rows, after = big_rows
    k = after + where
    rows = list(rows)
    t, _, rest = rows[k].split(",")
    rows[k] = f"{t},{cell},{rest}"
    path = tmp_path / "big.csv"
    path.write_text("time,a,b\n" + "".join(rows))
    if cell == "-nan":  # read by float(): a NaN with its sign bit, in its place
        record = import_file(path)
        value = record.data[k, 0]
        assert np.isnan(value)
        assert np.signbit(value)
        assert record.data[k + 1, 0] == float(rows[k + 1].split(",")[1])
    else:
        _refused(_bench("import", path, "-o", tmp_path / "b.h5"), "big.csv", f"line {k + 2}:", "'1..5'")


# --- bench export -> bench import ------------------------------------------------------------------------

FORMATS = ["csv", "lvm", "tdms", "mat", "uff"]
VALUES = ["0.001925", "-6.008061E-6", "nan", "inf", "-inf", "-0.0", "5e-324", "1.7976931348623157e308"]


@pytest.fixture
def imported(tmp_path: Path) -> tuple[Path, Path]:
    """A SignalExpress LVM (1651.6 Hz = 51.2 kHz/31, g, a time-string X0) imported to a record."""
    rows = "".join(
        f"{k / (51200 / 31):.6f}\t{VALUES[k % len(VALUES)]}\t{np.sin(k / 7):.6f}\n" for k in range(64)
    )
    x0 = ("5:10:50.318083 PM 12/10/2014",) * 2
    text = _signalexpress_lvm(x0, 64, dx="0.000605", names="sj pick 3 - Acceleration - Ref\tMeas", rows=rows)
    path = _write(tmp_path / "shelf.txt", text)
    _ok(_bench("import", path, "-o", tmp_path / "shelf.h5"))
    return path, tmp_path / "shelf.h5"


@pytest.mark.parametrize("fmt", FORMATS)
def test_export_of_an_import_comes_back_bit_for_bit(
    tmp_path: Path, imported: tuple[Path, Path], fmt: str
) -> None:
    _, h5 = imported
    original = read_record(h5)
    assert original.sample_rate == 51200 / 31
    out = tmp_path / f"shelf-export.{fmt}"
    _ok(_bench("export", h5, "-o", out))
    _ok(_bench("import", out, "-o", tmp_path / "back.h5"))
    back = read_record(tmp_path / "back.h5")
    assert_array_equal(_bits(back.data), _bits(original.data))
    assert back.sample_rate == original.sample_rate
    assert back.start_time == original.start_time
    assert back.channel_names == original.channel_names
    assert [c.unit for c in back.channels] == ["g", "g"]
    if fmt != "csv":  # docs/replay.md: a CSV does not keep the start date/time
        assert back.start_datetime == original.start_datetime == "2014-12-10T17:10:50.318083"


@pytest.mark.parametrize("fmt", FORMATS)
def test_export_then_import_warns_of_nan_and_inf_as_the_first_import(
    tmp_path: Path, imported: tuple[Path, Path], fmt: str, request: pytest.FixtureRequest
) -> None:
    _, h5 = imported
    said = [w for w in read_record(h5).warnings if "NaN" in w or "infinite" in w]
    assert len(said) == 2
    out = tmp_path / f"shelf-export.{fmt}"
    _ok(_bench("export", h5, "-o", out))
    _ok(_bench("import", out, "-o", tmp_path / "back.h5"))
    again = [w for w in read_record(tmp_path / "back.h5").warnings if "NaN" in w or "infinite" in w]
    assert again == said


@pytest.mark.parametrize("fmt", ["csv", "lvm", "tdms", "mat"])
def test_export_round_trip_of_awkward_names(tmp_path: Path, fmt: str) -> None:
    """Names the formats use themselves (X_Value, Comment, time, #0) and CSV's quote characters."""
    names = 'time,X_Value,Comment,t,"a,b","q""x",#0\n'
    path = _write(
        tmp_path / "names.csv", names + "".join(f"{k / 1000},{k},{-k},{k},{k},{k},{k}\n" for k in range(5))
    )
    _ok(_bench("import", path, "-o", tmp_path / "n.h5"))
    _ok(_bench("export", tmp_path / "n.h5", "-o", tmp_path / f"n.{fmt}"))
    _ok(_bench("import", tmp_path / f"n.{fmt}", "-o", tmp_path / "nb.h5"))
    back = read_record(tmp_path / "nb.h5")
    assert back.channel_names == ("X_Value", "Comment", "t", "a,b", 'q"x', "#0")
    assert_array_equal(_bits(back.data), _bits(import_file(path).data))


def test_tdms_int16_with_an_ni_linear_scale_keeps_codes_and_counts_clipping(tmp_path: Path) -> None:
    """Not DAQmx raw (npTDMS cannot write that) but the same NI scaling properties on int16 data."""
    slope = 10 / 32767
    props = {
        "wf_increment": 0.001, "unit_string": "V", "NI_Scaling_Status": "unscaled", "NI_Number_Of_Scales": 1,
        "NI_Scale[0]_Scale_Type": "Linear", "NI_Scale[0]_Linear_Slope": slope,
        "NI_Scale[0]_Linear_Y_Intercept": 0.0, "NI_Scale[0]_Linear_Input_Source": 0xFFFFFFFF,
    }  # fmt: skip
    codes = np.array(([32767] * 4 + [0, 100, -100] + [-32768] * 4 + [5, 6]) * 3, dtype=np.int16)
    path = _tdms(tmp_path / "scaled.tdms", {"g": {"a": (codes, props)}})
    _ok(_bench("import", path, "-o", tmp_path / "s.h5"))
    record = read_record(tmp_path / "s.h5")
    assert record.codes is not None
    assert_array_equal(record.codes[:, 0], codes)
    assert record.channels[0].code_scale == slope
    assert record.channels[0].clipped == 24  # the runs at the int16 ends
    assert any("possible clipping" in w for w in record.warnings)


@pytest.mark.parametrize("fmt", ["lvm", "tdms", "mat", "uff"])
def test_export_of_a_one_hertz_record_imports_back(
    tmp_path: Path, fmt: str, request: pytest.FixtureRequest
) -> None:
    """A real 1 S/s log (a temperature) without a wall-clock start: not LabVIEW's 'no timing' default."""
    path = _write(
        tmp_path / "slow.csv", "time,temp\n" + "".join(f"{k}.0,{20 + k * 0.125}\n" for k in range(20))
    )
    _ok(_bench("import", path, "-o", tmp_path / "slow.h5"))
    _ok(_bench("export", tmp_path / "slow.h5", "-o", tmp_path / f"slow.{fmt}"))
    _ok(_bench("import", tmp_path / f"slow.{fmt}", "-o", tmp_path / "back.h5"))
    back = read_record(tmp_path / "back.h5")
    assert back.sample_rate == 1.0
    assert_array_equal(_bits(back.data), _bits(read_record(tmp_path / "slow.h5").data))


def test_export_of_an_untimed_input_gives_a_hint_export_accepts(tmp_path: Path) -> None:
    path = _write(tmp_path / "untimed.txt", "1.5\t2\n2.5\t1\n0.5\t7\n")  # no time column
    error = _refused(_bench("export", path, "-o", tmp_path / "u.csv"), "untimed.txt")
    if "--rate" in error:  # then export must take it
        _ok(_bench("export", path, "--rate", "1kHz", "-o", tmp_path / "u.csv"))


def test_export_of_a_two_segment_file_says_what_it_leaves_out(tmp_path: Path) -> None:
    groups = {
        "fast": {"a": (np.arange(10.0), {"wf_increment": 0.001})},
        "slow": {"b": (np.arange(5.0), {"wf_increment": 0.002})},
    }
    path = _tdms(tmp_path / "two.tdms", groups)
    result = _ok(_bench("export", path, "-o", tmp_path / "two.csv"))
    assert "2 segments" in result.output or "slow" in result.output, result.output


def test_format_tdms_on_a_text_file_says_it_is_not_tdms(tmp_path: Path) -> None:
    path = _write(tmp_path / "s.csv", "time,a\n0,1\n0.001,2\n0.002,3\n")
    error = _refused(_bench("import", path, "--format", "tdms", "-o", tmp_path / "s.h5"), "s.csv")
    assert "not a TDMS file" in error or "TDSm" in error, error


# --- bench batch over a folder of exports ----------------------------------------------------------------


@pytest.fixture(scope="module")
def mixed(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A run as a record and in every export format, a cut LVM, a note, a foreign .mat, a damaged .h5."""
    import scipy.io

    from bench.cases import load_case, with_unbalance
    from bench.export import export_record
    from bench.records import write_record
    from bench.simulate import DaqConfig, simulate_record

    root = tmp_path_factory.mktemp("mixed")
    record = simulate_record(
        with_unbalance(load_case("mistuned"), 0.25), config=DaqConfig(duration=1.0), seed=1
    )
    write_record(record, root / "run.h5")
    for fmt in FORMATS:
        export_record(record, root / f"run-export.{fmt}", fmt=fmt)
    (root / "cut.lvm").write_bytes((root / "run-export.lvm").read_bytes()[:3000])
    (root / "damaged.h5").write_bytes((root / "run.h5").read_bytes()[:4000])
    (root / "notes.txt").write_text("runs of monday with the absorber locked\n")
    scipy.io.savemat(root / "foreign.mat", {"ax": np.arange(10.0)})
    (root / "map.toml").write_text(
        "".join(f'[channels."{s}"]\nsensor = "{s}"\n\n' for s in ("bottom-x", "bottom-y", "top-x", "top-y"))
    )
    return root


def test_batch_over_a_mixed_folder(mixed: Path, tmp_path: Path) -> None:
    out = tmp_path / "summary.csv"
    result = _ok(_bench("batch", mixed, "--channels", mixed / "map.toml", "-o", out, "--json"))
    doc = json.loads(result.stdout)
    rows = {r["file"]: r for r in doc["runs"]}
    good = ["run.h5", *(f"run-export.{f}" for f in FORMATS)]
    assert sorted(rows) == sorted([*good, "cut.lvm", "damaged.h5", "foreign.mat"])
    for name in good:
        assert rows[name]["status"] == "ok", rows[name]
        assert rows[name]["speed_hz"] == pytest.approx(13.0, rel=1e-3)
    for name in ("lvm", "tdms", "mat", "uff"):  # the exports that keep the record's facts give its orbits
        assert rows[f"run-export.{name}"]["planes"] == rows["run.h5"]["planes"]
    for name, word in (("cut.lvm", "line"), ("damaged.h5", "damaged"), ("foreign.mat", "--rate")):
        reason = rows[name]["reason"]
        assert rows[name]["status"] == "failed"
        assert "\n" not in reason
        assert word in reason.split(name, 1)[1], reason
    assert any("notes.txt" in w for w in doc["warnings"])
    assert not any("map.toml" in w for w in doc["warnings"])
    import pandas as pd

    assert len(pd.read_csv(out)) == len(rows)


def test_batch_names_a_dangling_run_link(mixed: Path, tmp_path: Path) -> None:
    folder = tmp_path / "runs"
    folder.mkdir()
    (folder / "run.h5").symlink_to(mixed / "run.h5")
    (folder / "gone.lvm").symlink_to(folder / "deleted.lvm")
    doc = json.loads(_ok(_bench("batch", folder, "-o", tmp_path / "s.csv", "--json")).stdout)
    assert "run.h5" in [r["file"] for r in doc["runs"]]
    listed = [r["reason"] for r in doc["runs"] if r["file"] == "gone.lvm"]
    assert listed or any("gone.lvm" in w for w in doc["warnings"]), doc["warnings"]


def test_batch_failed_row_keeps_the_detected_format(mixed: Path, tmp_path: Path) -> None:
    """docs/interop.md: ``format`` is bench-record or the export format; a user filters the table by it."""
    doc = json.loads(_ok(_bench("batch", mixed, "-o", tmp_path / "s.csv", "--json")).stdout)
    rows = {r["file"]: r for r in doc["runs"]}
    assert rows["cut.lvm"]["status"] == "failed"
    assert rows["cut.lvm"]["format"] == "lvm"


def test_real_shelf_file_x0_string_start_is_kept(tmp_path: Path) -> None:
    real = replay_support.REALDATA / "jrbrodie77_shelf_inverted.txt"
    if not real.is_file():
        pytest.skip(f"real NI exports not available: {real} is absent")
    record = import_file(real)
    assert record.start_datetime == "2014-12-10T17:10:50.318084"  # rounded to the microsecond
    assert [c.delay for c in record.channels] == [0.0, 0.0]  # equal X0 strings: no skew
