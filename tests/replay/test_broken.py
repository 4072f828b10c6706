"""Every error path of the readers: one line naming the file, the line number and the cause."""

from pathlib import Path

import pytest
import replay_support

from bench.errors import InputFormatError
from bench.replay import import_file

realdata = replay_support.realdata
write = replay_support.write


LVM_HEAD = """LabVIEW Measurement\t
Writer_Version\t2
Reader_Version\t2
Separator\tTab
Decimal_Separator\t.
Multi_Headings\tNo
X_Columns\tOne
Time_Pref\tRelative
Operator\tx
Date\t2026/01/02
Time\t10:00:00.5
***End_of_Header***\t
\t
Channels\t2\t\t
Samples\t3\t3\t
Date\t2026/01/02\t2026/01/02\t
Time\t10:00:01\t10:00:01\t
Y_Unit_Label\tVolts\tVolts\t
X_Dimension\tTime\tTime\t
X0\t0.0000000000000000E+0\t0.0000000000000000E+0\t
Delta_X\t0.001000\t0.001000\t
***End_of_Header***\t\t\t
X_Value\ta\tb\tComment
"""  # the column line is line 23


def _raises(path: Path, *needles: str, **kwargs: object) -> str:
    with pytest.raises(InputFormatError) as info:
        import_file(path, **kwargs)  # type: ignore[arg-type]
    message = str(info.value)
    assert "\n" not in message
    assert str(path) in message
    for needle in needles:
        assert needle in message, message
    return message


def test_good_lvm_reads(tmp_path: Path, write) -> None:
    path = write("ok.lvm", LVM_HEAD + "0.000000\t1.5\t2.5\n0.001000\t1.6\t2.6\n0.002000\t1.7\t2.7\n")
    record = import_file(path)
    assert record.data.shape == (3, 2)
    assert record.sample_rate == 1000.0


@pytest.mark.parametrize(
    ("rows", "needles"),
    [
        ("0.000000\t1.5\t2.5\n0.001000\t1.6\n", ["line 25", "ragged row", "2 cells"]),
        ("0.000000\t1.5\t2.5\n0.001000\t1.6\t2.6\textra\tmore\n", ["line 25", "ragged row"]),
        ("0.000000\t1.5\t2.5\n0.001000\t2.5V\t2.6\n", ["line 25", "column 2", "'a'", "text '2.5V'"]),
        ("0.000000\t1.5\t2.5\n0.001000\t1.6\t2.6\n0.000500\t1.7\t2.7\n", ["line 26", "goes backwards"]),
    ],
)
def test_lvm_broken_rows(tmp_path: Path, rows: str, needles: list[str], write) -> None:
    _raises(write("bad.lvm", LVM_HEAD + rows), *needles)


def test_lvm_header_without_end(tmp_path: Path, write) -> None:
    text = LVM_HEAD.split("***End_of_Header***")[0]
    _raises(write("bad.lvm", text), "line 1", "no ***End_of_Header***")


def test_lvm_missing_column_line(tmp_path: Path, write) -> None:
    text = LVM_HEAD.replace("X_Value\ta\tb\tComment\n", "0.0\t1.0\t2.0\n")
    _raises(write("bad.lvm", text), "line 23", "column line")


def test_lvm_column_line_without_rows(tmp_path: Path, write) -> None:
    _raises(write("bad.lvm", LVM_HEAD), "line 23", "no data rows")


def test_lvm_separator_contradiction(tmp_path: Path, write) -> None:
    text = LVM_HEAD.replace("Separator\tTab", "Separator\tComma")
    _raises(write("bad.lvm", text + "0\t1\t2\n"), "line 1", "Separator")


def test_lvm_unexpected_line(tmp_path: Path, write) -> None:
    text = LVM_HEAD + "0.000000\t1.5\t2.5\n\nsomething odd\n"
    _raises(write("bad.lvm", text), "line 26", "unexpected 'something odd'")


def test_unknown_layout(tmp_path: Path, write) -> None:
    path = write("notes.txt", "Dear lab,\nhere are the results\n")
    _raises(path, "line 1", "unknown layout", "save it from the software as CSV or LVM")


def test_empty_file(tmp_path: Path, write) -> None:
    _raises(write("empty.lvm", ""), "line 1", "empty file")


def test_missing_file(tmp_path: Path) -> None:
    _raises(tmp_path / "nope.lvm", "no such file")


def test_binary_not_tdms(tmp_path: Path) -> None:
    path = tmp_path / "blob.dat"
    path.write_bytes(b"\x00\x01\x02garbage")
    _raises(path, "line 1", "binary")


def test_signalexpress_csv_text_cell(tmp_path: Path, write) -> None:
    text = (
        "Date,12/31/03,12/31/03\nTime,16:00:00,16:00:00\nY_Unit_Label,Acceleration (g),Acceleration (g)\n"
        "X_Dimension,Time (s),Time (s)\nX0,0.00E+00,0.00E+00\nDelta_X,0.000488,0.000488\n"
        "***End_of_Header***,,\n"
        "X_Value,a,b\n0,0.1,0.2\n0.000488,oops,0.3\n"
    )
    _raises(write("se.csv", text), "line 10", "text 'oops'")


SE_TEXT = (
    "channel names:\nStep - Voltage - Dev1_ai0\nstart times:\n8/30/2010 12:52:04.939500\n"
    "dt:\n{dt}\ndata:\n{data}"
)


def test_signalexpress_text_ok_and_broken(tmp_path: Path, write) -> None:
    good = import_file(write("ok.txt", SE_TEXT.format(dt="0.002000", data="1.0E-3\n2.0E-3\n")))
    assert good.sample_rate == 500.0
    assert good.channels[0].unit == "V"
    _raises(write("dt.txt", SE_TEXT.format(dt="-1", data="1\n2\n")), "line 6", "dt '-1'")
    _raises(write("cell.txt", SE_TEXT.format(dt="0.002", data="1\nx\n")), "line 9", "text 'x'")
    _raises(write("rag.txt", SE_TEXT.format(dt="0.002", data="1\n2\t3\n")), "line 9", "ragged")
    text = SE_TEXT.format(dt="0.002", data="1\n").replace("dt:\n0.002\n", "")
    _raises(write("blk.txt", text), "line 5", "expected 'dt:'", fmt="signalexpress-text")


NICSV = (
    "Timestamp,2/7/2024 3:58:30 PM,Timestamp,2/7/2024 3:58:30 PM\nInterval,0.0001,Interval,{iv}\n"
    'Channel name,"Frame",Channel name,"Button"\nUnit,"V",Unit,"V"\n{rows}'
)


def test_nicsv_broken(tmp_path: Path, write) -> None:
    rows = "0,0.1,0,0.2\n0.0001,0.3\n"
    _raises(write("rag.csv", NICSV.format(iv="0.0001", rows=rows)), "line 6", "ragged row")
    rows = "0,0.1,0,0.2\n0.0001,abc,0.0001,0.3\n"
    _raises(write("txt.csv", NICSV.format(iv="0.0001", rows=rows)), "line 6", "'Frame'", "text 'abc'")
    rows = "0.0002,0.1,0,0.2\n0.0001,0.2,0.0001,0.3\n"
    _raises(write("back.csv", NICSV.format(iv="0.0001", rows=rows)), "line 6", "backwards")
    text = NICSV.format(iv="0.0001", rows="0,1,0,2\n").replace("Interval,", "Intervalo,", 1)
    _raises(write("hdr.csv", text), "line 2", "Interval", fmt="nicsv")


def test_delimited_broken(tmp_path: Path, write) -> None:
    _raises(write("rag.csv", "t;a;b\n0;1,5;2\n0,001;1\n"), "line 3", "ragged row")
    _raises(write("txt.csv", "t;a;b\n0;1,5;2\n0,001;1;x2\n"), "line 3", "column 3", "'b'", "text 'x2'")
    _raises(write("back.csv", "t;a\n0,002;1\n0,001;2\n0,003;3\n"), "line 3", "backwards")
    path = write("norate.tsv", "a\tb\n1\t2\n1\t3\n0\t4\n")
    _raises(path, "line 2", "no time axis", "--rate")
    assert import_file(path, rate=250.0).sample_rate == 250.0


def test_tdms_truncated(tmp_path: Path, realdata: Path) -> None:
    path = tmp_path / "cut.tdms"
    path.write_bytes((realdata / "nptdms_raw1.tdms").read_bytes()[:300])
    _raises(path, "without any channel data", "incomplete")
    path.write_bytes(b"TDSm" + bytes(range(256)) * 4)
    _raises(path, "without any channel data", "Unrecognised version number")


def test_segment_out_of_range(tmp_path: Path, write) -> None:
    path = write("ok.lvm", LVM_HEAD + "0.000000\t1.5\t2.5\n")
    _raises(path, "--segment 3", "1 segment(s)", segment=3)


def test_unknown_format_name(tmp_path: Path, write) -> None:
    path = write("ok.lvm", LVM_HEAD + "0.000000\t1.5\t2.5\n")
    _raises(path, "unknown format 'xls'", "lvm", fmt="xls")
