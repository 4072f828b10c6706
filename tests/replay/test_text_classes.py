"""Issue 12, failure classes of text exports, each on a small file written here (classes 4-11, 13, 14)."""

import json
from pathlib import Path

import numpy as np
import pytest
import replay_support
from click.testing import CliRunner
from numpy.testing import assert_array_equal

from bench.errors import InputFormatError
from bench.replay import import_file, load_channel_map

write = replay_support.write

LVM_HEAD = (
    "LabVIEW Measurement\t\nWriter_Version\t2\nReader_Version\t2\nSeparator\tTab\nDecimal_Separator\t.\n"
    "Multi_Headings\tNo\nX_Columns\t{xcols}\nTime_Pref\tRelative\nDate\t2024/05/01\nTime\t10:00:00\n"
    "***End_of_Header***\t\n\t\nChannels\t1\t\nDate\t2024/05/01\t\nTime\t10:00:00\t\n"
    "X0\t0.0000000000000000E+0\t\nDelta_X\t{dx}\t\n***End_of_Header***\t\t\nX_Value\ta\tComment\n"
)


def test_class4_regular_restarts_are_one_series(write) -> None:
    """Blocks of equal length and step, the X restarting at 0: one series, each block continuing the clock."""
    rows = "".join(f"{k * 0.001:.6f}\t{b * 10 + k}\n" for b in range(3) for k in range(4))
    path = write("loop.lvm", LVM_HEAD.format(xcols="One", dx="0.001") + rows)
    record = import_file(path)  # not "time goes backwards"
    assert_array_equal(record.data[:, 0], [b * 10 + k for b in range(3) for k in range(4)])
    assert record.sample_rate == 1000.0
    meta = record.metadata["import"]
    assert meta["segments_in_file"] == 1
    assert meta["time_axis"]["uniform"]
    assert meta["time_axis"]["n_steps"] == 11
    assert any("restarts every 4 rows" in n and "one series" in n for n in meta["notes"])


@pytest.mark.parametrize(
    "blocks",
    [[4, 3, 4], [4, 4, 4]],  # lengths differ; the same lengths but another step in the last block
    ids=["lengths", "steps"],
)
def test_class4_irregular_restarts_are_blocks(write, blocks: list[int]) -> None:
    steps = [0.001, 0.001, 0.001 if blocks[1] == 3 else 0.002]
    rows = "".join(
        f"{k * dt:.6f}\t{b * 10 + k}\n"
        for b, (n, dt) in enumerate(zip(blocks, steps, strict=True))
        for k in range(n)
    )
    path = write("loop.lvm", LVM_HEAD.format(xcols="One", dx="0.001") + rows)
    record = import_file(path)  # not "time goes backwards"
    assert_array_equal(record.data[:, 0], [0, 1, 2, 3])
    assert record.sample_rate == 1000.0
    assert record.metadata["import"]["segments_in_file"] == 3
    assert any("restarts at 2 rows" in n for n in record.metadata["import"]["notes"])
    assert_array_equal(import_file(path, segment=3).data[:, 0], [20, 21, 22, 23])


def test_class5_lone_cr_ends_the_name_row(write) -> None:
    path = write("glued.csv", "time,a,b\r0,1,2\n0.001,3,4\n0.002,5,6\n")
    record = import_file(path)
    assert record.channel_names == ("a", "b")
    assert_array_equal(record.data, [[1, 2], [3, 4], [5, 6]])
    assert any("lone CR" in n for n in record.metadata["import"]["notes"])


def test_class6_runs_of_spaces_are_read(write) -> None:
    path = write(
        "spaces.txt", "  time    a      b\n  0.000   1.5   -2\n  0.001   2.5    3e-3\n  0.002  -1     4\n"
    )
    record = import_file(path)
    assert record.channel_names == ("a", "b")
    assert_array_equal(record.data, [[1.5, -2.0], [2.5, 3e-3], [-1.0, 4.0]])


def test_class6_an_unknown_layout_gives_no_hint_that_fails_again(write) -> None:
    path = write("prose.txt", "Dear lab,\nhere are the results\n")
    with pytest.raises(InputFormatError, match="unknown layout") as err:
        import_file(path)
    assert "--format" not in str(err.value)


def test_class7_empty_first_column_is_dropped(write) -> None:
    path = write("xno.txt", "\t1.5\t2\n\t0.5\t3\n\t3.5\t4\n")
    record = import_file(path, rate=100.0)
    assert record.data.shape[1] == 2
    assert_array_equal(record.data, [[1.5, 2], [0.5, 3], [3.5, 4]])
    assert any("empty in every row" in n for n in record.metadata["import"]["notes"])
    lvm = write("xno.lvm", LVM_HEAD.format(xcols="No", dx="0.001") + "\t1\n\t2\n\t3\n")
    rec = import_file(lvm)
    assert rec.data.shape[1] == 1
    assert any("X_Value column is empty" in n for n in rec.metadata["import"]["notes"])


def test_class8_info_describes_a_file_without_time_axis(write) -> None:
    from bench.cli import cli

    path = write("notime.csv", "a;b\n1;2\n3;4\n5;6\n")
    runner = CliRunner()
    result = runner.invoke(cli, ["info", str(path)])
    assert result.exit_code == 0, result.output
    assert "2 channels" in result.output
    assert "3 rows" in result.output
    assert "--rate" in result.output
    facts = json.loads(runner.invoke(cli, ["info", "--json", str(path)]).output)
    assert facts["segments"][0]["rows"] == 3
    assert "--rate" in facts["missing"]
    refused = runner.invoke(cli, ["import", str(path), "-o", str(path.with_suffix(".h5"))])
    assert refused.exit_code == 2
    assert "--rate" in refused.output


def test_class9_delta_x_one_with_a_still_x_column_asks_for_rate(write) -> None:
    path = write("still.lvm", LVM_HEAD.format(xcols="One", dx="1.000000") + "0\t1\n0\t2\n0\t3\n")
    with pytest.raises(InputFormatError, match=r"Delta_X 1 .* not a real 1 Hz; give .* --rate"):
        import_file(path)
    record = import_file(path, rate=250.0)
    assert record.sample_rate == 250.0
    assert record.metadata["import"]["time_axis"]["source"] == "--rate"


def test_class10_one_rate_policy_and_the_source_used(write) -> None:
    rows = "".join(f"{k * 0.002:.6f}\t{k}\n" for k in range(10))  # X column: 500 Hz
    path = write("disagree.lvm", LVM_HEAD.format(xcols="One", dx="0.001") + rows)
    record = import_file(path)
    assert record.sample_rate == 500.0
    assert record.metadata["import"]["time_axis"]["source"] == "X column"
    assert record.metadata["import"]["rate"]["derived_from"] == "X column"
    assert any("Delta_X disagrees with the X column" in w for w in record.warnings)
    forced = import_file(path, rate=800.0)
    assert forced.metadata["import"]["time_axis"]["source"] == "--rate"
    assert any("overrides the file" in w for w in forced.warnings)


def test_class11_map_range_sets_the_clipping_limit(write, tmp_path: Path) -> None:
    values = np.clip(np.sin(np.linspace(0, 20, 200)) * 1.5, -1, 1)
    path = write(
        "sat.csv", "time,v [V]\n" + "".join(f"{k / 1000!r},{v!r}\n" for k, v in enumerate(values.tolist()))
    )
    assert import_file(path).channels[0].clipped > 0  # flat tops at the extremes
    cmap = tmp_path / "map.toml"
    cmap.write_text('[channels."v"]\nrange = 10\n')
    mapped = import_file(path, channel_map=load_channel_map(cmap))
    assert mapped.channels[0].clipped == 0  # far inside +-10 V
    assert mapped.channels[0].range_v == 10.0


def test_class13_speed_outside_the_band_is_not_at_the_edge() -> None:
    from bench.signal.pipeline import window_warnings
    from bench.signal.speed import SpeedEstimate

    outside = SpeedEstimate(20.0, 20.0, "sine-fit", (5.0, 15.0), 3, 1000)
    window = slice(1000, 9000)
    said = window_warnings(10000, 1000.0, window, highpass=1.0, taper=0.1, speed=outside)
    assert any("outside the search band" in w for w in said)
    assert not any("at the edge" in w for w in said)
    edge = SpeedEstimate(14.9, 14.9, "sine-fit", (5.0, 15.0), 3, 1000)
    said = window_warnings(10000, 1000.0, window, highpass=1.0, taper=0.1, speed=edge)
    assert any("at the edge" in w for w in said)


def test_class14_ptbr_point_read_as_thousands_is_said(write) -> None:
    path = write("ptbr.csv", "sep=;\ntempo;a\n0,000;1.234\n0,001;2,5\n0,002;1.234,5\n")
    record = import_file(path)
    assert_array_equal(record.data[:, 0], [1234.0, 2.5, 1234.5])
    (said,) = [w for w in record.warnings if "thousands separator" in w]
    assert "line 3" in said
    assert "'1.234' read as 1234.0" in said


def _two_segments(second_x: list[float]) -> str:
    seg = "Channels\t1\t\nDelta_X\t0.001\t\n***End_of_Header***\t\t\nX_Value\ta\tComment\n"
    first = "".join(f"{k * 0.001:.6f}\t{k}\n" for k in range(4))
    rest = "".join(f"{x:.6f}\t{10 + k}\n" for k, x in enumerate(second_x))
    return LVM_HEAD.format(xcols="One", dx="0.001") + first + "\n" + seg + rest


@pytest.mark.parametrize(
    ("second_x", "joined"),
    [([0.004, 0.005], True), ([0.5, 0.501], False), ([0.0, 0.001], False)],
    ids=["continues", "gap", "restarts"],
)
def test_class1_lvm_segments_join_only_when_their_x_continues(write, second_x, joined) -> None:
    record = import_file(write("segs.lvm", _two_segments(second_x)))
    assert record.n_samples == (6 if joined else 4)
    assert ("joined" in record.metadata["import"]["segment"]) is joined


def test_numpy_savetxt_header_names_the_time_column(tmp_path) -> None:
    """``numpy.savetxt(..., header="time,a")`` writes ``# time,a``: the time column was not found
    ("no time axis"), since its name was ``# time``."""
    import numpy as np

    from bench.replay import import_file

    t = np.arange(100) / 1000
    np.savetxt(tmp_path / "np.csv", np.column_stack([t, np.sin(t)]), delimiter=",", header="time,a")
    rec = import_file(tmp_path / "np.csv")
    assert rec.channel_names == ("a",)
    assert rec.sample_rate == 1000.0
    assert np.array_equal(rec.data[:, 0], np.sin(t))


def test_a_quoted_number_far_into_an_unquoted_csv_is_read(tmp_path) -> None:
    """Quotes are looked for on every line, not only in the first 50 (a quoted cell at line 300)."""
    rows = [f"{k / 1000!r},{k * 0.5!r}" for k in range(400)]
    rows[300] = f'{300 / 1000!r},"{300 * 0.5!r}"'
    path = tmp_path / "late_quote.csv"
    path.write_text("time,a\n" + "\n".join(rows) + "\n")
    rec = import_file(path)
    assert rec.data[:, 0].tolist() == [k * 0.5 for k in range(400)]


def _savetxt(path: Path, header: str, **kw) -> np.ndarray:
    t = np.arange(400) / 1000.0
    table = np.column_stack([t, np.sin(50 * t), np.cos(50 * t) * 1e-3])
    np.savetxt(path, table, header=header, **kw)
    return table


@pytest.mark.parametrize(
    ("header", "kw", "comments"),
    [
        ("time a b", {}, []),  # numpy.savetxt's default: '# time a b' over space-separated rows
        ("time,a,b", {"delimiter": ","}, []),
        (
            "recorded on rig 3\noperator: ana\ntime a b",
            {},
            ["line 1: recorded on rig 3", "line 2: operator: ana"],
        ),
        ("rig 3", {"delimiter": ";"}, ["line 1: rig 3"]),  # a comment, no names
    ],
)
def test_hash_header_lines_are_names_or_comments(tmp_path, header, kw, comments) -> None:
    """Lines beginning with '#' before the table (numpy.savetxt's header, a script's notes) are
    comments kept in the metadata, and the last one names the columns when it has as many cells."""
    path = tmp_path / "saved.txt"
    table = _savetxt(path, header, **kw)
    rec = import_file(path, rate=None)
    names = ["a", "b"] if "time" in header else ["#0", "#1"]
    assert [c.name for c in rec.channels] == names
    assert_array_equal(rec.data.view(np.uint64), np.ascontiguousarray(table[:, 1:]).view(np.uint64))
    assert rec.sample_rate == 1000.0
    assert rec.metadata["import"]["comments"] == comments


def test_a_commented_out_row_and_comments_before_a_names_row(tmp_path) -> None:
    path = tmp_path / "c.csv"
    path.write_text("# 0,9,9\n# bench rig\ntime,a,b\n0,1,2\n0.001,3,4\n0.002,5,6\n")
    rec = import_file(path)
    assert [c.name for c in rec.channels] == ["a", "b"]
    assert rec.metadata["import"]["comments"] == ["line 1: 0,9,9", "line 2: bench rig"]
    assert rec.data[:, 1].tolist() == [2.0, 4.0, 6.0]


@pytest.mark.parametrize(("header", "step", "rate"), [("time (ms),a", 1, 1000.0), ("t;a\nus;g", 500, 2000.0)])
def test_a_time_column_in_another_unit_is_read_in_seconds(
    tmp_path, header: str, step: int, rate: float
) -> None:
    """'time (ms)' used to be read as seconds: a 1 kHz record became 1 Hz without a word."""
    sep = ";" if ";" in header else ","
    path = tmp_path / "units.csv"
    path.write_text(header + "\n" + "".join(f"{k * step}{sep}{k * 0.5}\n" for k in range(2000)))
    rec = import_file(path)
    assert rec.sample_rate == rate
    assert rec.data[:, 0].tolist() == [k * 0.5 for k in range(2000)]
    assert any("the time column is in" in n for n in rec.metadata["import"]["notes"])


@pytest.mark.parametrize("names", [True, False])
@pytest.mark.parametrize(("blocks", "segments"), [([4, 4, 4], 1), ([4, 4, 2], 1), ([4, 3, 4], 3)])
def test_a_spreadsheet_file_appended_by_a_loop(
    tmp_path, names: bool, blocks: list[int], segments: int
) -> None:
    """Class 4 in delimited files (Write To Spreadsheet File in a loop): each block's time restarts at
    0. Regular blocks (the last may be shorter) are one series; others one segment each."""
    rows = "".join(f"{k * 0.001:.3f}\t{b * 10 + k:.3f}\n" for b, n in enumerate(blocks) for k in range(n))
    path = tmp_path / "loop.txt"
    path.write_text(("Time\tVoltage\n" if names else "") + rows)
    rec = import_file(path)
    assert rec.sample_rate == 1000.0
    assert rec.metadata["import"]["segments_in_file"] == segments
    first = blocks[0] if segments > 1 else sum(blocks)
    assert rec.data[:, 0].tolist() == [b * 10 + k for b, n in enumerate(blocks) for k in range(n)][:first]


@pytest.mark.parametrize("sep", [",", " "])
def test_many_hash_lines_before_the_table_are_detected(tmp_path, sep: str) -> None:
    """Four '#' lines: detection looked at lines 3 on and found no table ('unknown layout')."""
    path = tmp_path / "notes.txt"
    path.write_text("# a\n# b\n# c\n# d\n" + "".join(f"{k / 1000!r}{sep}{k * 0.5!r}\n" for k in range(5)))
    rec = import_file(path)
    assert rec.sample_rate == 1000.0
    assert rec.metadata["import"]["comments"] == ["line 1: a", "line 2: b", "line 3: c", "line 4: d"]


def test_a_rate_of_exactly_one_hertz_is_warned_about(tmp_path) -> None:
    """Class 9's look with timing that agrees (X = 0, 1, 2 under Delta_X 1, as the LabVIEW 2026 file in
    ../shared/realdata): imported, with a warning; --rate silences it."""
    path = tmp_path / "indices.csv"
    path.write_text("time,a\n0,1\n1,2\n2,3\n3,4\n")
    assert any("exactly 1 Hz" in w for w in import_file(path).warnings)
    assert not any("exactly 1 Hz" in w for w in import_file(path, rate=1000.0).warnings)


@pytest.mark.parametrize(
    ("rate", "rows", "expected"), [(1024.0, 50, 1024.0), (1024.0, 5000, 1024.0), (1000.0, 100, 1000.0)]
)
def test_a_time_printed_to_the_millisecond_gives_the_clock_that_fits_it(
    tmp_path, rate: float, rows: int, expected: float
) -> None:
    """%.3f at 1024 Hz over 50 rows: the round 1000 Hz lies in the estimate's window and was taken,
    though no 1 kHz clock fits the printed times; the snap now takes the first round rate whose clock
    does, and no warning is given for an axis that is uniform."""
    path = tmp_path / "ms.csv"
    path.write_text("time,a\n" + "".join(f"{k / rate:.3f},{k}\n" for k in range(rows)))
    rec = import_file(path)
    assert rec.sample_rate == expected
    assert not any("not uniform" in w for w in rec.warnings)
