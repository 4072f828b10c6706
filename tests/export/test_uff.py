"""UFF dataset 58: bench's writer and reader against the layout and against pyuff's files."""

from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from bench.errors import InputFormatError
from bench.export import export_record, read_bench_file
from bench.export.uff import is_uff, read_uff
from bench.records import ChannelInfo, Record

HARD = [0.1, -0.0, 5e-324, 1.7976931348623157e308, 1 / 3, np.nan, np.inf, -np.inf]


def bits(a: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(a).view(np.uint64)


def record(rate: float = 51200 / 31) -> Record:
    col = np.array(HARD)
    return Record(
        data=np.column_stack([col, col[::-1]]),
        channels=(
            ChannelInfo("top-y", "m/s^2", axis=(0.0, -1.0, 0.0), sensitivity=0.0102),
            ChannelInfo("Dev1/ai0", "V", axis=None),
        ),
        sample_rate=rate,
        source="import",
        start_time=-2.5,
        start_datetime="2026-03-14T10:20:31.250000",
    )


def test_layout_nodes_directions_and_special_values(tmp_path: Path) -> None:
    rec = record()
    path = export_record(rec, tmp_path / "x.uff", fmt="uff")
    assert is_uff(path)
    lines = path.read_bytes().split(b"\n")
    assert lines[0] == b"    -1"
    assert lines[1].startswith(b"    58b     1     2          11          64")
    assert lines[2].rstrip() == b"top-y"
    assert len(lines[2]) == 80
    assert lines[7][41:55] == b"         2  -2"  # node 2 (top plane), direction -Y
    back = read_bench_file(path)
    assert back is not None
    assert_array_equal(bits(back.data), bits(rec.data))  # NaN and infinities too
    assert back.sample_rate == rec.sample_rate
    assert (back.start_time, back.start_datetime) == (-2.5, rec.start_datetime)
    assert [c.axis for c in back.channels] == [(0.0, -1.0, 0.0), None]
    assert [c.unit for c in back.channels] == ["m/s^2", "V"]
    assert back.channels[0].sensitivity == 0.0102
    assert back.metadata["import"]["format"] == "uff"


def test_pyuff_reads_what_bench_writes(tmp_path: Path) -> None:
    pyuff = pytest.importorskip("pyuff")
    rec = record(rate=1000.0)
    rec = Record(data=np.nan_to_num(rec.data), channels=rec.channels, sample_rate=1000.0, source="import")
    path = export_record(rec, tmp_path / "x.uff", fmt="uff")
    sets = pyuff.UFF(str(path)).read_sets()
    assert [s["id1"] for s in sets] == ["top-y", "Dev1/ai0"]
    assert_array_equal(bits(sets[0]["data"]), bits(rec.data[:, 0]))
    assert (sets[0]["rsp_node"], sets[0]["rsp_dir"], sets[0]["abscissa_inc"]) == (2, -2, 0.001)
    assert sets[0]["ordinate_axis_units_lab"] == "m/s^2"


def test_bench_reads_what_pyuff_writes(tmp_path: Path) -> None:
    pyuff = pytest.importorskip("pyuff")
    base = {
        "type": 58,
        "binary": 0,
        "func_type": 1,
        "rsp_node": 3,
        "ref_node": 0,
        "ref_dir": 0,
        "abscissa_spacing": 1,
        "orddenom_spec_data_type": 0,
        "ordinate_axis_units_lab": "m/s^2",
        "data": np.sin(np.arange(9.0)),
        "x": np.arange(9) / 2048.0,
    }
    path = tmp_path / "p.uff"
    pyuff.UFF(str(path)).write_sets(
        [{**base, "id1": "acc x", "rsp_dir": 1}, {**base, "id1": "acc y", "rsp_dir": -2}], mode="overwrite"
    )
    back = read_uff(path)
    ref = pyuff.UFF(str(path)).read_sets()
    assert_array_equal(back.data, np.column_stack([ref[0]["data"], ref[1]["data"]]))  # the same 12 digits
    assert back.sample_rate == 2048.0  # 4.88281e-04 in the header, snapped
    assert back.channel_names == ("acc x", "acc y")
    assert [c.axis for c in back.channels] == [(1.0, 0.0, 0.0), (0.0, -1.0, 0.0)]


def test_broken_uff_files_are_one_line_errors(tmp_path: Path) -> None:
    path = export_record(record(), tmp_path / "x.uff", fmt="uff")
    raw = path.read_bytes()
    (tmp_path / "cut.uff").write_bytes(raw[:300])
    with pytest.raises(InputFormatError, match=r"cut\.uff: dataset 1 \(58b\): cut short"):
        read_uff(tmp_path / "cut.uff")
    (tmp_path / "none.uff").write_bytes(b"    -1\n   151\nmodel\n    -1\n")
    with pytest.raises(InputFormatError, match="without a dataset 58"):
        read_uff(tmp_path / "none.uff")


def test_names_uff_cannot_carry(bench, tmp_path: Path) -> None:
    """A line end in a name would cut its ASCII record (the file would not read back): refused before
    any file is written. A non-ASCII or over-long name or unit is written as UFF allows, with a warning
    naming what comes back."""
    from dataclasses import replace

    from bench.errors import ParameterError
    from bench.records import write_record

    rec = record()
    cut = replace(rec, channels=(replace(rec.channels[0], name="top\ny"), rec.channels[1]))
    with pytest.raises(ParameterError, match="control character"):
        export_record(cut, tmp_path / "cut.uff", fmt="uff")
    assert not (tmp_path / "cut.uff").exists()
    lossy = replace(
        rec,
        channels=(replace(rec.channels[0], name="Beschleunigung ü"), replace(rec.channels[1], name="x" * 90)),
    )
    src = write_record(lossy, tmp_path / "lossy.h5")
    doc = bench.json("export", str(src), "-o", str(tmp_path / "lossy.uff"))
    assert doc["warnings"][:2] == [
        "channel 'Beschleunigung ü': its name is written to UFF as 'Beschleunigung ?' "
        "(ASCII, 80 characters at most)",
        f"channel '{'x' * 90}': its name is written to UFF as '{'x' * 80}' (ASCII, 80 characters at most)",
    ]
    assert read_uff(tmp_path / "lossy.uff").channel_names == ("Beschleunigung ?", "x" * 80)
    assert bench.json("export", str(src), "-o", str(tmp_path / "fine.mat"))["warnings"] == []


def test_datasets_of_another_length_spacing_or_a_negative_increment_are_named(tmp_path: Path) -> None:
    """The message said 'its 1 datasets 58 differ in length or spacing' for one set stepping backwards."""
    from dataclasses import replace

    rec = record(rate=1000.0)
    short = replace(rec, data=rec.data[:4, :1], channels=rec.channels[:1])
    raw = export_record(rec, tmp_path / "a.uff", fmt="uff").read_bytes()
    other = export_record(short, tmp_path / "b.uff", fmt="uff").read_bytes()
    (tmp_path / "mixed.uff").write_bytes(raw + other)
    with pytest.raises(InputFormatError, match=r"differ in length \(\[4, 8\] samples\)"):
        read_uff(tmp_path / "mixed.uff")
    slow = export_record(replace(short, sample_rate=500.0), tmp_path / "c.uff", fmt="uff").read_bytes()
    (tmp_path / "rates.uff").write_bytes(other + slow)
    with pytest.raises(InputFormatError, match=r"differ in spacing \(\[0.001, 0.002\] s\)"):
        read_uff(tmp_path / "rates.uff")
    back = other.replace(b"  1.00000e-03", b" -1.00000e-03", 1)
    assert back != other
    (tmp_path / "back.uff").write_bytes(back)
    with pytest.raises(InputFormatError, match=r"abscissa increment -0.001 s: not a time record"):
        read_uff(tmp_path / "back.uff")
