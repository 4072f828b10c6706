"""Every real export in ../shared/realdata: channels, rows, rate, first/last values from its .source.txt.

The expected values are independent facts: counts and rates stated in each file's ``.source.txt``,
and first/last samples copied by eye from the file's text.
"""

from pathlib import Path

import numpy as np
import pytest
import replay_support
from numpy.testing import assert_array_equal

from bench.replay import import_file, read_export

realdata = replay_support.realdata


CASES = {
    # file: (format, channels, rows, rate [Hz], first row, last row)
    "ladisk_long_single_header_multi_ch.lvm": (
        "lvm", 3, 16384, 1024.0, [0.052530, 0.234571, 0.244440], [0.052073, 0.235689, 0.263686],
    ),
    "ladisk_short.lvm": ("lvm", 2, 10, 25600.0, [0.914018, 1.204792], [0.680572, 1.212775]),
    "ladisk_no_decimal_separator.lvm": (
        "lvm", 3, 4, 4000.0, [-0.008807, -0.028189, 0.021503], [0.059248, -0.021172, -0.009433],
    ),
    "lvmio_labview2026_appended_runs.lvm": ("lvm", 2, 3, 1.0, [1.0, 4.0], [-3.25, 6.0]),
    "jrbrodie77_vibedata.csv": (
        "signalexpress-csv", 2, 4096, 2048.0, [0.16584, 0.004643], [-0.015168, -0.003146],
    ),
    "jrbrodie77_shelf_inverted.txt": (
        "lvm", 2, 6400, 51200 / 31, [0.001925, 0.001705], [0.001795, -2.302412e-6],
    ),
    "jrbrodie77_warehouse_table1_up-down_nofan_010715.txt": (
        "signalexpress-text", 1, 6144, 2048.0, [2.986873e-4], [3.877928e-4],
    ),
    "szczepanwikar_data.lvm": ("delimited", 2, 2113, 100.0, [305.800815, 1.883096], [-62.480212, 0.079948]),
    "nptdms_raw1.tdms": ("tdms", 7, 2000, 50000.0, None, None),
}  # fmt: skip


@pytest.mark.parametrize("name", sorted(CASES))
def test_counts_rate_and_end_values(realdata: Path, name: str) -> None:
    fmt, n_ch, rows, rate, first, last = CASES[name]
    record = import_file(realdata / name)
    meta = record.metadata["import"]
    assert meta["format"] == fmt
    assert record.source == "import"
    assert record.data.shape == (rows, n_ch)
    assert record.sample_rate == pytest.approx(rate, rel=1e-12)
    assert meta["file"] == name
    if first is not None:
        assert_array_equal(record.data[0], first)
        assert_array_equal(record.data[-1], last)


def test_ladisk_long_samples_mismatch_and_units(realdata: Path) -> None:
    record = import_file(realdata / "ladisk_long_single_header_multi_ch.lvm")
    assert [ch.unit for ch in record.channels] == ["g", "m/s^2", "m/s^2"]
    assert record.channel_names == ("F", "m_1", "m_2")
    notes = " ".join(record.metadata["import"]["notes"])
    assert "Samples says 8192" in notes
    assert "16384 rows" in notes
    rate = record.metadata["import"]["rate"]
    assert rate["derived_from"] == "Delta_X"
    assert rate["snapped"]
    assert record.data[:, 0].min() == pytest.approx(-18.03, abs=0.01)
    assert record.start_datetime == "2013-08-30T09:18:17.725441"


def test_ladisk_with_empty_fields(realdata: Path) -> None:
    record = import_file(realdata / "ladisk_with_empty_fields.lvm")
    names = record.channel_names
    assert names == (
        "Dev0/Ai0",
        "Dev0/Ai2",
        "Untitled",
        "Untitled 1",
        "Untitled 2",
        "Untitled 3",
        "Dev0/Ai0 1",
    )
    assert np.isnan(record.channel("Untitled")).all()
    assert_array_equal(record.channel("Dev0/Ai0"), record.channel("Dev0/Ai0 1"))
    meta = record.metadata["import"]
    assert meta["segment_header"]["Notes"] == "X values guaranteed valid only for Dev0/Ai0"
    assert any("holds no samples" in w for w in meta["warnings"])
    assert record.channels[0].extra["header_Delta_X"] == "0.001000"
    assert record.channels[2].extra["header_Delta_X"] == "1.000000"  # kept per channel


def test_appended_runs_two_sessions(realdata: Path) -> None:
    path = realdata / "lvmio_labview2026_appended_runs.lvm"
    export = read_export(path)
    assert [s.names for s in export.segments] == [("Untitled", "Untitled 1"), ("Untitled",)]
    first = import_file(path)
    assert any("2 segments" in w for w in first.metadata["import"]["warnings"])
    assert any("file header repeated at line 27" in n for n in first.metadata["import"]["notes"])
    second = import_file(path, segment=2)
    assert_array_equal(second.data[:, 0], [7.0, 8.0])
    assert second.start_datetime == "2026-10-15T02:26:07.299774"


def test_signalexpress_start_times(realdata: Path) -> None:
    shelf = import_file(realdata / "jrbrodie77_shelf_inverted.txt")
    assert shelf.start_datetime == "2014-12-10T17:10:50.318084"  # from the X0 time string, rounded
    assert [ch.unit for ch in shelf.channels] == ["g", "g"]
    vib = import_file(realdata / "jrbrodie77_vibedata.csv")
    assert vib.start_datetime == ""  # 12/31/03 16:00:00 is the unset 1904 epoch
    assert vib.data[:, 0].min() == pytest.approx(-0.86, abs=0.01)
    assert vib.data[:, 0].max() == pytest.approx(1.34, abs=0.01)
    text = import_file(realdata / "jrbrodie77_warehouse_table1_up-down_nofan_010715.txt")
    assert text.start_datetime == "2015-01-07T19:19:10.483104"
    assert text.channel_names == ("01/07/2015 07:19:07 PM - Acceleration - Ref",)


def test_kinxy_mixed_rates_gaps_and_empty_cells(realdata: Path) -> None:
    record = import_file(realdata / "kinxy_fridge_data.lvm")
    meta = record.metadata["import"]
    assert meta["format"] == "lvm-noheader"
    assert record.data.shape == (930, 16)
    assert record.channel_names[-1] == "Compressor In"
    assert not meta["time_axis"]["uniform"]
    assert meta["time_axis"]["n_gaps"] > 80
    assert any("not uniform" in w and "not resampled" in w for w in meta["warnings"])
    assert np.isnan(record.channel("T5")).sum() == 651
    assert not np.isnan(record.channel("Compressor In")).any()
    assert record.sample_rate == pytest.approx(51200 / 31)


def test_szczepanwikar_headerless_comma_decimal(realdata: Path) -> None:
    record = import_file(realdata / "szczepanwikar_data.lvm")
    assert record.channel_names == ("#0", "#1")
    assert record.start_time == 1.139302
    meta = record.metadata["import"]
    assert not meta["time_axis"]["uniform"]
    assert meta["time_axis"]["nominal_step_s"] == pytest.approx(0.01)


def test_tdms_daqmx_raw_codes(realdata: Path) -> None:
    record = import_file(realdata / "nptdms_raw1.tdms")
    assert record.channel_names[0] == "First  Channel"
    assert record.codes is not None
    assert record.codes.dtype == np.int16
    slope = 10 / 32767
    for k, ch in enumerate(record.channels):
        assert ch.unit == "V"
        assert ch.code_scale == pytest.approx(slope, rel=1e-12)
        assert_array_equal(record.codes[:, k] * ch.code_scale + ch.code_offset, record.data[:, k])
    assert record.start_datetime.startswith("2016-12-15T22:35:21")


def _tokens(path: Path, first_line: int, columns: slice, decimal: str = ".") -> np.ndarray:
    """Independent reading: float() of each cell's text, by plain splitting of the data lines."""
    rows = []
    for line in path.read_text(encoding="ascii").splitlines()[first_line - 1 :]:
        if not line.strip():
            break
        rows.append([float(c.replace(decimal, ".")) for c in line.split("\t")[columns]])
    return np.asarray(rows)


@pytest.mark.parametrize(
    ("name", "first_line", "columns", "decimal"),
    [
        ("ladisk_long_single_header_multi_ch.lvm", 23, slice(1, 4), "."),
        ("ladisk_short.lvm", 24, slice(1, 3), ","),
        ("jrbrodie77_shelf_inverted.txt", 23, slice(1, 3), "."),
        ("szczepanwikar_data.lvm", 1, slice(1, 3), ","),
    ],
)
def test_bit_for_bit(realdata: Path, name: str, first_line: int, columns: slice, decimal: str) -> None:
    """Every sample equals Python's float() of its text, exactly (no tolerance)."""
    record = import_file(realdata / name)
    expected = _tokens(realdata / name, first_line, columns, decimal)
    assert record.data.tobytes() == np.ascontiguousarray(expected).tobytes()


def test_source_file_untouched_and_no_side_files(realdata: Path) -> None:
    before = {p.name: p.stat().st_mtime_ns for p in realdata.iterdir()}
    for name in CASES:
        import_file(realdata / name)
    assert {p.name: p.stat().st_mtime_ns for p in realdata.iterdir()} == before


@pytest.mark.parametrize("name", sorted(CASES))
def test_sha256_matches_source_txt(realdata: Path, name: str) -> None:
    stated = next(
        line.split(":", 1)[1].split()[0]
        for line in (realdata / f"{name}.source.txt").read_text().splitlines()
        if line.startswith("sha256")
    )
    assert import_file(realdata / name).metadata["import"]["sha256"] == stated
