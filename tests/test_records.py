"""Record format: round trip, refusal to overwrite, damaged and foreign files."""

from dataclasses import replace
from pathlib import Path

import h5py
import numpy as np
import pytest
from numpy.testing import assert_array_equal

from bench.analog import AnalogChain
from bench.errors import InputFormatError, OutputExistsError
from bench.fields import stored_fields
from bench.records import (
    FORMAT_VERSION,
    ChannelInfo,
    PlaneGeometry,
    Record,
    Truth,
    format_tables,
    read_record,
    write_record,
)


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


def test_metadata_larger_than_an_hdf5_header_round_trips(tmp_path):
    """A long list in the metadata (a logged speed profile of 60,000 points, 480 kB) is written and read
    back: HDF5's compact attributes stop at 64 kB ("object header message is too large")."""
    from dataclasses import replace as _replace

    profile = {"time_s": np.arange(60000.0).tolist(), "speed_hz": np.linspace(0, 13, 60000).tolist()}
    rec = _replace(_record(), metadata={"profile": profile})
    back = read_record(write_record(rec, tmp_path / "big.h5"))
    assert back.metadata["profile"]["time_s"] == profile["time_s"]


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


# ------------------------------------------------------------------------------- typed run fields

TYPED = {
    "chain": AnalogChain("bessel", 4, 250.0, iepe_tau=0.5),
    "geometry": PlaneGeometry(bottom_z=0.01, top_z=0.46),
    "spin_hz": 13.0,
    "unbalance": 0.25,
}


def test_typed_fields_round_trip_and_are_stored_under_their_declared_keys(tmp_path):
    rec = replace(_record(), **TYPED)
    path = write_record(rec, tmp_path / "r.h5")
    back = read_record(path)
    for key, value in TYPED.items():
        assert getattr(back, key) == value
    with h5py.File(path, "r") as f:
        assert f.attrs["format_version"] == FORMAT_VERSION == 2
        assert (f.attrs["spin_hz"], f.attrs["unbalance_kg"]) == (13.0, 0.25)
        assert dict(f["chain"].attrs) == {
            "filter_kind": "bessel", "filter_order": 4, "filter_cutoff_hz": 250.0, "iepe_tau_s": 0.5
        }  # fmt: skip
        assert dict(f["geometry"].attrs) == {"bottom_z_m": 0.01, "top_z_m": 0.46}
        assert f["channels/bottom-x"].attrs["sensitivity_v_per_m_s2"] == 0.0102
    described = rec.describe()
    assert described["chain"]["filter_cutoff_hz"] == 250.0
    assert (described["spin_hz"], described["unbalance_kg"]) == (13.0, 0.25)
    assert described["geometry"] == {"bottom_z_m": 0.01, "top_z_m": 0.46}


def test_unknown_typed_fields_are_absent_not_null(tmp_path):
    path = write_record(_record(), tmp_path / "r.h5")
    back = read_record(path)
    assert (back.chain, back.geometry, back.spin_hz, back.unbalance) == (None, None, None, None)
    with h5py.File(path, "r") as f:
        assert {"chain", "geometry"}.isdisjoint(f)
        assert "spin_hz" not in f.attrs
    assert _record().describe()["chain"] is None


def _as_version_1(path):
    """Rewrite a version-2 file the way bench 0.1 (format 1) laid it out: run facts in the metadata."""
    with h5py.File(path, "r+") as f:
        f.attrs["format_version"] = 1
        chain = dict(f["chain"].attrs)
        geometry = dict(f["geometry"].attrs)
        del f["chain"], f["geometry"]
        meta = f["metadata"]
        daq = meta.require_group("daq")
        daq.attrs["iepe_tau_s"] = chain["iepe_tau_s"]
        daq.attrs["device"] = "NI USB-6009 (simulated), differential"
        filt = daq.create_group("filter")
        filt.attrs.update({"kind": chain["filter_kind"], "order": chain["filter_order"],
                           "cutoff_hz": chain["filter_cutoff_hz"]})  # fmt: skip
        meta.create_group("geometry").attrs.update(geometry)
        for key in ("spin_hz", "unbalance_kg"):
            meta.attrs[key] = f.attrs[key]
            del f.attrs[key]


def test_version_1_records_still_open_with_their_typed_fields(tmp_path):
    rec = replace(_record(), **TYPED)
    path = write_record(rec, tmp_path / "v1.h5")
    _as_version_1(path)
    back = read_record(path)
    for key, value in TYPED.items():
        assert getattr(back, key) == value
    # the facts left the metadata: one owner each
    assert back.metadata["daq"] == {"device": "NI USB-6009 (simulated), differential"}
    assert {"geometry", "spin_hz", "unbalance_kg"}.isdisjoint(back.metadata)
    assert_array_equal(back.data, rec.data)


def test_a_simulated_version_1_record_gives_the_same_orbits(tmp_path):
    from bench.cases import load_case
    from bench.signal.pipeline import record_orbits
    from bench.simulate import DaqConfig, simulate_record

    rec = simulate_record(load_case("mistuned"), config=DaqConfig(duration=2.0), seed=3)
    write_record(rec, tmp_path / "v2.h5")
    v2 = read_record(tmp_path / "v2.h5")
    # bench 0.1 wrote the chain into metadata/daq; build that file from the version-2 one
    with h5py.File(tmp_path / "v2.h5", "r") as f:
        geometry_absent = "geometry" not in f
    assert geometry_absent  # a simulation's plane heights are its channels' positions
    path = tmp_path / "v1.h5"
    write_record(replace(v2, geometry=PlaneGeometry(0.0, 0.46)), path)
    _as_version_1(path)
    v1 = read_record(path)
    assert v1.chain == v2.chain == DaqConfig().chain
    a, b = record_orbits(v1), record_orbits(v2)
    for plane in ("bottom", "top"):
        assert a.planes[plane].semi_major == b.planes[plane].semi_major
        assert a.planes[plane].smax == b.planes[plane].smax


@pytest.mark.parametrize(
    ("where", "key", "value", "message"),
    [
        ("chain", "filter_order", "eight", "filter_order must be a number"),
        ("chain", "filter_order", 8.5, "filter_order must be an integer"),
        ("chain", "filter_kind", "chebyshev", "filter kind must be one of"),
        ("chain", "iepe_tau_s", np.nan, "iepe_tau_s must be finite"),
        ("geometry", "top_z_m", -1.0, "top_z .* must lie above bottom_z"),
        ("/", "spin_hz", -13.0, "spin_hz must be > 0"),
        ("/", "unbalance_kg", "250g", "unbalance_kg must be a number"),
        ("channels/bottom-x", "position_m", np.array([0.1, 0.2]), "position_m must hold 3 numbers"),
        ("channels/bottom-x", "delay_s", np.inf, "delay_s must be finite"),
    ],
)
def test_damaged_typed_fields_are_one_line_naming_the_key(tmp_path, where, key, value, message):
    path = write_record(replace(_record(), **TYPED), tmp_path / "r.h5")
    with h5py.File(path, "r+") as f:
        f[where].attrs[key] = value
    with pytest.raises(InputFormatError, match=f"damaged record: .*{message}") as err:
        read_record(path)
    assert "\n" not in str(err.value)


def test_record_format_doc_holds_the_generated_tables():
    # regenerate with: python tools/record_format.py
    doc = (Path(__file__).resolve().parents[1] / "docs" / "record-format.md").read_text(encoding="utf-8")
    begin, end = "<!-- generated: record fields -->\n", "<!-- end of generated record fields -->"
    assert begin in doc, "docs/record-format.md lost its generated section"
    assert doc.split(begin, 1)[1].split(end, 1)[0] == "\n" + format_tables() + "\n"


def test_stored_field_declarations_are_unique_keys():
    for cls in (Record, ChannelInfo, PlaneGeometry, AnalogChain):
        keys = [spec.key for spec in stored_fields(cls)]
        assert len(keys) == len(set(keys)), cls
        assert all(spec.doc and spec.unit is not None for spec in stored_fields(cls))


def test_attributes_beyond_64_kib_are_written(tmp_path) -> None:
    """The names of a 10,000-column export are one attribute of 160 kB, beyond the 64 KiB of HDF5's
    compact attributes: such a record must be written, not refused with HDF5's 'object header
    message is too large' (shown here with lists in the metadata, to keep the test fast)."""
    rec = Record(
        data=np.arange(4.0).reshape(2, 2),
        sample_rate=1000.0,
        channels=(ChannelInfo(name="a", unit="V"), ChannelInfo(name="b", unit="V")),
        source="import",
        metadata={"import": {"warnings": [f"warning {k}" for k in range(5000)], "x": list(range(10_000))}},
    )
    back = read_record(write_record(rec, tmp_path / "wide.h5"))
    assert back.metadata["import"]["warnings"] == rec.metadata["import"]["warnings"]
    assert back.metadata["import"]["x"] == list(range(10_000))
