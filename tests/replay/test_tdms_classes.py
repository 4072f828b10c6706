"""Issue 12, TDMS failure classes: joining groups only on evidence, string channels, start times.

Each test writes its own small TDMS file with npTDMS (classes 1, 2, 3, 9, 12 of the issue).
"""

from pathlib import Path
from typing import Any

import numpy as np
import pytest
import replay_support
from numpy.testing import assert_array_equal

from bench.errors import InputFormatError
from bench.replay import import_file, load_channel_map, read_export

_tdms = replay_support.write_tdms


def _props(**extra: Any) -> dict[str, Any]:
    return {"wf_increment": 0.001, "unit_string": "V", **extra}


def test_class1_groups_without_timing_evidence_are_not_spliced(tmp_path: Path) -> None:
    a, b = np.arange(4.0), np.arange(4.0) + 10
    path = _tdms(tmp_path / "two.tdms", {"run1": {"ai0": (a, _props())}, "run2": {"ai0": (b, _props())}})
    record = import_file(path)
    assert record.n_samples == 4  # one group, not 8 samples spliced end to end
    assert_array_equal(record.data[:, 0], a)
    assert any("2 segments" in w and "run2" in w for w in record.warnings)
    second = import_file(path, segment=2)
    assert_array_equal(second.data[:, 0], b)


def test_class1_equal_offsets_are_no_evidence_but_continuing_start_times_are(tmp_path: Path) -> None:
    t0 = np.datetime64("2024-05-01T10:00:00.000000", "us")
    offsets = {"run1": {"x": (np.zeros(4), _props(wf_start_offset=0.0))},
               "run2": {"x": (np.ones(4), _props(wf_start_offset=0.0))}}  # fmt: skip
    assert import_file(_tdms(tmp_path / "off.tdms", offsets)).n_samples == 4
    later = t0 + np.timedelta64(4000, "us")  # 4 samples at 1 kHz after the first
    timed = {"run1": {"x": (np.zeros(4), _props(wf_start_time=t0))},
             "run2": {"x": (np.ones(4), _props(wf_start_time=later))}}  # fmt: skip
    record = import_file(_tdms(tmp_path / "cont.tdms", timed))
    assert record.n_samples == 8
    assert "joined" in record.metadata["import"]["segment"]


def test_class1_groups_recorded_at_the_same_time_are_parallel_channels(tmp_path: Path) -> None:
    t0 = np.datetime64("2024-05-01T10:00:00.000000", "us")
    groups = {
        "bottom": {"acc": (np.arange(5.0), _props(wf_start_time=t0))},
        "top": {"acc": (np.arange(5.0) * 2, _props(wf_start_time=t0))},
    }
    path = _tdms(tmp_path / "par.tdms", groups)
    record = import_file(path)
    assert record.n_samples == 5
    assert record.channel_names == ("bottom/acc", "top/acc")
    cmap = tmp_path / "map.toml"
    cmap.write_text('[channels."top/acc"]\nsensor = "top-x"\nsensitivity = "100 mV/g"\n')
    mapped = import_file(path, channel_map=load_channel_map(cmap))
    assert mapped.channel_names[1] == "top-x"


def test_class1_a_map_names_group_slash_channel(tmp_path: Path) -> None:
    path = _tdms(tmp_path / "one.tdms", {"Dev1": {"ai0": (np.arange(3.0), _props())}})
    cmap = tmp_path / "map.toml"
    cmap.write_text('[channels."Dev1/ai0"]\nsensor = "bottom-x"\nsensitivity = "100 mV/g"\n')
    assert import_file(path, channel_map=load_channel_map(cmap)).channel_names == ("bottom-x",)


def test_class2_independent_trials_import_one_and_list_the_others(tmp_path: Path) -> None:
    groups = {f"trial{k}": {"ai0": (np.arange(3.0) + k, _props())} for k in (1, 2, 3)}
    record = import_file(_tdms(tmp_path / "trials.tdms", groups))
    assert record.n_samples == 3
    (listing,) = [w for w in record.warnings if "segments" in w]
    assert all(f"trial{k}" in listing for k in (1, 2, 3))


def test_class3_string_channels_numbers_read_text_skipped(tmp_path: Path) -> None:
    groups = {
        "g": {
            "num": (np.array(["1.5", "-2", "3e-3"]), _props()),
            "label": (np.array(["a", "b", "c"]), _props()),
            "acc": (np.array([0.1, 0.2, 0.3]), _props()),
        }
    }
    path = _tdms(tmp_path / "text.tdms", groups)
    export = read_export(path)
    assert export.channel_names == ("num", "acc")
    record = import_file(path)
    assert_array_equal(record.data[:, 0], [1.5, -2.0, 3e-3])
    assert any("numbers stored as text" in n for n in record.metadata["import"]["notes"])
    assert any("'label' holds text" in w for w in record.warnings)


def test_class9_wf_increment_one_alone_is_not_1_hz(tmp_path: Path) -> None:
    path = _tdms(tmp_path / "one.tdms", {"g": {"x": (np.arange(5.0), {"wf_increment": 1.0})}})
    with pytest.raises(InputFormatError, match=r"wf_increment 1 .* not a real 1 Hz; give .* --rate"):
        import_file(path)
    assert import_file(path, rate=500.0).sample_rate == 500.0


def test_class12_start_rounded_and_exp_start_kept(tmp_path: Path) -> None:
    from nptdms.timestamp import TdmsTimestamp

    seconds = int(
        (np.datetime64("2024-05-01T10:00:00") - np.datetime64("1904-01-01")) / np.timedelta64(1, "s")
    )
    t0 = TdmsTimestamp(seconds, int(0.1234567 * 2**64))  # 2^-64 s fractions, beyond the microsecond
    path = _tdms(tmp_path / "t.tdms", {"g": {"x": (np.arange(3.0), _props(wf_start_time=t0))}})
    assert import_file(path).start_datetime == "2024-05-01T10:00:00.123457"  # rounded, not .123456
    unset = np.datetime64("1904-01-01T00:00:00", "us")
    exp = np.datetime64("2016-12-15T22:35:21.5", "us")
    path = _tdms(
        tmp_path / "e.tdms",
        {"g": {"x": (np.arange(3.0), _props(wf_start_time=unset))}},
        NI_ExpStartTimeStamp=exp,
    )
    assert import_file(path).start_datetime == "2016-12-15T22:35:21.500000"
