"""Record format: round trip, refusal to overwrite, damaged and foreign files."""

import h5py
import numpy as np
import pytest
from numpy.testing import assert_array_equal

from bench.errors import InputFormatError, OutputExistsError
from bench.records import FORMAT_VERSION, ChannelInfo, Record, Truth, read_record, write_record


def _record(truth=True):
    rng = np.random.default_rng(0)
    n = 50
    data = rng.normal(size=(n, 2))
    chans = (
        ChannelInfo("bottom-x", position=(0.25, 0.0, 0.0), axis=(1.0, 0.0, 0.0), sensitivity=0.0102,
                    range_v=1.0, code_scale=2 / 2**14, delay=0.0, clipped=3, extra={"transverse": 0.01}),
        ChannelInfo("top-y", unit="m/s^2", position=(0.0, 0.25, 0.46), axis=(0.0, 1.0, 0.0)),
    )  # fmt: skip
    tr = None
    if truth:
        tr = Truth(
            sensor_displacement=rng.normal(size=(n, 2, 3)),
            sensor_acceleration=rng.normal(size=(n, 2)),
            plane_displacement=rng.normal(size=(n, 2, 3)),
            absorber_displacement=rng.normal(size=(n, 2)),
        )
    return Record(
        data=data,
        channels=chans,
        sample_rate=1000.0,
        source="simulation",
        start_time=0.5,
        codes=rng.integers(-8192, 8191, size=(n, 2)).astype(np.int16),
        metadata={"case": {"name": "tuned", "k": 2100.0}, "seed": 7, "note": "x", "list": [1.0, 2.0]},
        truth=tr,
    )


def test_round_trip_keeps_data_and_metadata(tmp_path):
    rec = _record()
    path = write_record(rec, tmp_path / "r.h5")
    back = read_record(path)
    assert_array_equal(back.data, rec.data)
    assert_array_equal(back.codes, rec.codes)
    assert back.codes.dtype == np.int16
    assert back.channels == rec.channels
    assert back.sample_rate == rec.sample_rate
    assert back.start_time == rec.start_time
    assert back.source == rec.source
    assert back.metadata == rec.metadata
    for key in ("sensor_displacement", "sensor_acceleration", "plane_displacement", "absorber_displacement"):
        assert_array_equal(getattr(back.truth, key), getattr(rec.truth, key))


def test_plain_h5py_reads_the_layout(tmp_path):
    write_record(_record(), tmp_path / "r.h5")
    with h5py.File(tmp_path / "r.h5", "r") as f:
        assert f.attrs["format"] == "bench-record"
        assert f.attrs["format_version"] == FORMAT_VERSION
        assert f["channels/bottom-x/data"].shape == (50,)
        assert f["channels/bottom-x"].attrs["unit"] == "m/s^2"
        assert f["channels/bottom-x/codes"].dtype == np.int16
        assert f["time"].attrs["unit"] == "s"
        assert f["metadata/case"].attrs["k"] == 2100.0


def test_refuses_to_overwrite(tmp_path):
    write_record(_record(), tmp_path / "r.h5")
    with pytest.raises(OutputExistsError, match="exists; pass --overwrite"):
        write_record(_record(), tmp_path / "r.h5")
    write_record(_record(truth=False), tmp_path / "r.h5", overwrite=True)
    assert read_record(tmp_path / "r.h5").truth is None


def test_truncated_file_is_a_format_error(tmp_path):
    path = write_record(_record(), tmp_path / "r.h5")
    raw = path.read_bytes()
    (tmp_path / "t.h5").write_bytes(raw[: len(raw) // 3])
    with pytest.raises(InputFormatError, match=r"t\.h5"):
        read_record(tmp_path / "t.h5")


def test_foreign_hdf5_is_a_format_error(tmp_path):
    with h5py.File(tmp_path / "f.h5", "w") as f:
        f["x"] = np.arange(3)
    with pytest.raises(InputFormatError, match="not a bench record"):
        read_record(tmp_path / "f.h5")
    (tmp_path / "text.h5").write_text("hello")
    with pytest.raises(InputFormatError, match="not a readable HDF5 file"):
        read_record(tmp_path / "text.h5")


def test_future_version_is_refused(tmp_path):
    path = write_record(_record(), tmp_path / "r.h5")
    with h5py.File(path, "a") as f:
        f.attrs["format_version"] = 99
    with pytest.raises(InputFormatError, match="format_version 99"):
        read_record(path)


def test_shape_checks():
    rec = _record()
    with pytest.raises(ValueError, match="2 data columns but 1 channels"):
        Record(data=rec.data, channels=rec.channels[:1], sample_rate=1e3, source="import")
    with pytest.raises(ValueError, match="channel names must be unique"):
        Record(data=rec.data, channels=(rec.channels[0], rec.channels[0]), sample_rate=1e3, source="import")


def test_dataframe_view():
    df = _record().to_dataframe()
    assert list(df.columns) == ["bottom-x", "top-y"]
    assert df.index[1] == pytest.approx(0.501)
