"""Synthetic files for every layout, detection, the rate rule, our examples and the record round trip."""

from pathlib import Path

import numpy as np
import pytest
import replay_support
from numpy.testing import assert_array_equal

from bench.records import PlaneGeometry, read_record, write_record
from bench.replay import detect_format, import_file, read_export
from bench.replay.timeaxis import snap_rate
from bench.units import G_N

write = replay_support.write


ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "datasets" / "examples"
EXAMPLE_MAP = ROOT / "datasets" / "channel-maps" / "example.toml"


def test_comma_separated_lvm_with_comment_escapes(write) -> None:
    text = (
        "LabVIEW Measurement,\nWriter_Version,2\nReader_Version,2\nSeparator,Comma\nDecimal_Separator,.\n"
        "Multi_Headings,No\nX_Columns,No\nTime_Pref,Absolute\nOperator,photron\nDate,2024/05/01\n"
        "Time,12:00:00.5\n***End_of_Header***,\n,\nChannels,1,\nSamples,3,\nDate,2024/05/01,\n"
        "Time,12:00:01,\nX0,0.0000000000000000E+0,\nDelta_X,2.000000E-6,\n***End_of_Header***,,\n"
        "X_Value,cam,Comment\n,1.5,caf\xe9\\2C ok\n,NaN,\n,-Inf,\n"
    )
    path = write("comma.lvm", text, newline="\r\n", encoding="cp1252")
    record = import_file(path)
    assert record.sample_rate == 500000.0
    assert_array_equal(record.data[:, 0], [1.5, np.nan, -np.inf])
    meta = record.metadata["import"]
    assert meta["comments"] == ["line 22: caf\xe9, ok"]
    assert any("cp1252" in n for n in meta["notes"])
    assert any("CRLF" in n for n in meta["notes"])
    assert any("1 of 3 samples are empty or NaN" in w for w in meta["warnings"])


def test_lvm_one_header_only_append_is_joined(write) -> None:
    head = (
        "LabVIEW Measurement\t\nSeparator\tTab\nDecimal_Separator\t,\nX_Columns\tOne\n"
        "***End_of_Header***\t\n\t\n"
        "Channels\t1\t\nSamples\t2\t\nX0\t0,0000000000000000E+0\t\nDelta_X\t0,500000\t\n***End_of_Header***\t\t\n"
        "X_Value\tv\tComment\n0,000000\t1,0\n0,500000\t2,0\n\n1,000000\t3,0\n1,500000\t4,0\n"
    )
    record = import_file(write("append.lvm", head))
    assert_array_equal(record.data[:, 0], [1.0, 2.0, 3.0, 4.0])
    assert record.sample_rate == 2.0
    assert "joined" in record.metadata["import"]["segment"]


def test_nicsv_two_rates_are_two_segments(write) -> None:
    text = (
        "Timestamp,2/7/2024 3:58:30 PM,Timestamp,2/7/2024 3:58:30 PM\nInterval,0.0001,Interval,0.0002\n"
        'Channel name,"Frame",Channel name,"Button"\nUnit,"V",Unit,"g"\n'
        "0,0.13845624891109765,0,0.025044171372428536\n0.0001,0.2,0.0002,0.3\n0.0002,0.4,,\n"
    )
    path = write("ni.csv", text)
    assert detect_format(path) == "nicsv"
    export = read_export(path)
    assert [s.names for s in export.segments] == [("Frame",), ("Button",)]
    frame = import_file(path)
    assert frame.sample_rate == 10000.0
    assert frame.data[0, 0] == 0.13845624891109765
    assert frame.start_datetime == "2024-02-07T15:58:30"
    button = import_file(path, segment=2)
    assert button.sample_rate == 5000.0
    assert button.channels[0].unit == "g"


def test_delimited_ptbr_excel_csv(write) -> None:
    text = 'sep=;\n"Tempo (s)";"a [g]";"b"\n0,000;1,5;"1.234,5"\n0,001;-2,25E-3;7\n0,002;;8\n'
    path = write("ptbr.csv", "\ufeff" + text, newline="\r\n")
    assert detect_format(path) == "delimited"
    record = import_file(path)
    assert record.channel_names == ("a", "b")
    assert record.channels[0].unit == "g"
    assert_array_equal(record.data[:, 0], [1.5, -2.25e-3, np.nan])
    assert_array_equal(record.data[:, 1], [1234.5, 7.0, 8.0])
    assert record.sample_rate == 1000.0
    assert any("byte-order mark" in n for n in record.metadata["import"]["notes"])


def test_headerless_tab_file_with_rate(write) -> None:
    path = write("plain.txt", "0.5\t1.0\n0.4\t1.1\n0.6\t1.2\n")
    record = import_file(path, rate=2000.0)
    assert record.channel_names == ("#0", "#1")
    assert record.metadata["import"]["rate"]["derived_from"] == "--rate"


def test_tdms_written_by_nptdms(tmp_path: Path) -> None:
    from nptdms import ChannelObject, TdmsWriter

    path = tmp_path / "w.tdms"
    values = np.array([0.1, -0.2, 0.3])
    props = {"wf_increment": 0.001, "unit_string": "g", "wf_start_offset": 0.0}
    with TdmsWriter(path) as writer:
        writer.write_segment([ChannelObject("Group", "acc", values, properties=props)])
    record = import_file(path)
    assert_array_equal(record.data[:, 0], values)
    assert record.sample_rate == 1000.0
    assert record.channels[0].unit == "g"
    assert record.codes is None


@pytest.mark.parametrize(
    ("estimate", "rel", "expected"),
    [(1 / 0.000977, 7.7e-4, 1024.0), (1 / 0.000488, 1.5e-3, 2048.0), (1 / 0.001, 7.5e-4, 1000.0),
     (1 / 0.000667, 1.1e-3, 1500.0), (1 / 0.000250, 3e-3, 4000.0), (1234.5678, 1e-9, None)],
)  # fmt: skip
def test_snap_rule(estimate: float, rel: float, expected: float | None) -> None:
    assert snap_rate(estimate, rel) == expected


def test_example_lvm_with_map_round_trip(tmp_path: Path) -> None:
    record = import_file(EXAMPLES / "washer-4ch.lvm", channel_map=EXAMPLE_MAP)
    assert record.channel_names == ("bottom-x", "bottom-y", "top-x", "top-y")
    assert [ch.extra["column"] for ch in record.channels] == [f"Dev1/ai{k}" for k in range(4)]
    assert [ch.extra["sign"] for ch in record.channels] == [1, 1, 1, -1]
    assert [ch.axis for ch in record.channels] == [(1, 0, 0), (0, 1, 0), (1, 0, 0), (0, -1, 0)]
    assert all(ch.unit == "V" and ch.sensitivity == pytest.approx(0.1 / G_N) for ch in record.channels)
    assert record.geometry == PlaneGeometry(bottom_z=0.0, top_z=0.46)
    assert record.data.shape == (2000, 4)
    assert record.sample_rate == 1000.0
    # unscaled: the record holds the volts of the file; calibrated amplitude ~ r w^2 (1.2 mm at 13 Hz)
    accel = record.data[:, 0] / record.channels[0].sensitivity
    assert np.abs(accel).max() == pytest.approx(1.2e-3 * (2 * np.pi * 13) ** 2, rel=0.1)
    out = write_record(record, tmp_path / "r.h5")
    back = read_record(out)
    assert back.data.tobytes() == record.data.tobytes()
    assert back.channels[3].extra["sign"] == -1
    assert back.channels[3].axis == (0.0, -1.0, 0.0)
    assert back.geometry == PlaneGeometry(bottom_z=0.0, top_z=0.46)
    assert back.metadata["import"]["format"] == "lvm"
    assert back.metadata["import"]["rate"]["derived_from"] == "X column"


def test_example_ptbr_csv_equals_the_lvm() -> None:
    lvm = import_file(EXAMPLES / "washer-4ch.lvm", channel_map=EXAMPLE_MAP)
    csv = import_file(EXAMPLES / "washer-4ch-ptbr.csv", channel_map=EXAMPLE_MAP)
    assert csv.metadata["import"]["format"] == "delimited"
    assert csv.channel_names == lvm.channel_names
    assert_array_equal(csv.data, lvm.data[:1000])


def test_detection_ignores_the_extension(write) -> None:
    path = write(
        "export.csv", "LabVIEW Measurement\t\nSeparator\tTab\n***End_of_Header***\t\nX_Value\ta\n0\t1\n1\t2\n"
    )
    assert detect_format(path) == "lvm"
    assert detect_format(write("x.lvm", "X_Value\ta\tComment\n0\t1\n")) == "lvm-noheader"
    assert (
        detect_format(write("y.lvm", "channel names:\nx\nstart times:\n\ndt:\n1\ndata:\n1\n"))
        == "signalexpress-text"
    )
