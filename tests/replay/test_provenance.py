"""Per-channel start times and bench's own export notes are applied on import."""

from pathlib import Path

import numpy as np
import pytest

from bench.cases import load_case, with_unbalance
from bench.export.notes import restore
from bench.export.writers import export_record
from bench.records import ChannelInfo, write_record
from bench.replay import import_file
from bench.replay.importer import _x0_delays
from bench.signal.pipeline import record_orbits
from bench.simulate import DaqConfig, simulate_record


def test_x0_within_a_sample_become_channel_delays() -> None:
    infos = [ChannelInfo(n) for n in ("a", "b", "c")]
    out, notes, warnings = _x0_delays(infos, [1.0, 1.0 + 2.5e-4, 1.0 + 5e-4], "per-channel X0", 1000.0)
    assert [ch.delay for ch in out] == pytest.approx([0.0, 2.5e-4, 5e-4])
    assert notes
    assert not warnings
    out, notes, warnings = _x0_delays(infos, [0.0, 0.002, 0.004], "per-channel X0", 1000.0)
    assert [ch.delay for ch in out] == [0.0, 0.0, 0.0]
    assert "not corrected" in warnings[0]
    assert _x0_delays(infos, [0.5, 0.5, 0.5], "per-channel X0", 1000.0)[0] == infos


def test_an_exported_record_is_processed_as_the_original(tmp_path: Path) -> None:
    # round-robin multiplexing: channel delays up to 0.75 ms, which the orbit pipeline must undo
    p = with_unbalance(load_case("mistuned"), 0.5)
    rec = simulate_record(p, config=DaqConfig(mux="round-robin"))
    write_record(rec, tmp_path / "r.h5")
    export_record(rec, tmp_path / "r.lvm", fmt="lvm")
    back = restore(import_file(tmp_path / "r.lvm"))
    np.testing.assert_array_equal(back.data, rec.data)
    assert [ch.delay for ch in back.channels] == [ch.delay for ch in rec.channels]
    assert back.metadata["daq"] == rec.metadata["daq"]
    a, b = record_orbits(rec), record_orbits(back)
    for plane in ("bottom", "top"):
        assert b.planes[plane].semi_major == pytest.approx(a.planes[plane].semi_major, rel=1e-9)
        assert b.planes[plane].phase_deg == pytest.approx(a.planes[plane].phase_deg, abs=1e-6)


def test_x_columns_multi_with_a_shorter_channel_is_one_time_base(tmp_path: Path) -> None:
    # LabVIEW's X_Columns Multi: a channel with fewer samples ends in empty cells, on the same time base
    head = [
        "LabVIEW Measurement\t", "Writer_Version\t2", "Reader_Version\t2", "Separator\tTab",
        "Decimal_Separator\t.", "Multi_Headings\tYes", "X_Columns\tMulti", "Time_Pref\tRelative",
        "***End_of_Header***\t", "", "Channels\t2\t\t\t", "Samples\t6\t\t4\t",
        "Y_Unit_Label\tV\t\tV\t", "X_Dimension\tTime\t\tTime\t", "X0\t0\t\t0\t", "Delta_X\t0.001\t\t0.001\t",
        "***End_of_Header***\t\t\t\t", "X_Value\ta\tX_Value\tb\tComment",
    ]  # fmt: skip
    rows = [
        f"{i / 1000}\t{i + 0.5}\t" + (f"{i / 1000}\t{-i - 0.25}" if i < 4 else "\t") + "\t" for i in range(6)
    ]
    path = tmp_path / "multi.lvm"
    path.write_text("\n".join(head + rows) + "\n")
    rec = import_file(path)
    assert rec.channel_names == ("a", "b")
    assert rec.metadata["import"]["segments_in_file"] == 1
    np.testing.assert_array_equal(rec.channel("b")[:4], [-0.25, -1.25, -2.25, -3.25])
    assert np.isnan(rec.channel("b")[4:]).all()
    assert any("'b': 2 of 6 samples are empty" in w for w in rec.metadata["import"]["warnings"])
