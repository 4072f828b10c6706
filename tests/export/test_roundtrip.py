"""Every exported format round-trips: import(export(record)) gives the samples bit for bit, same orbits."""

from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from bench.cases import load_case
from bench.errors import InputFormatError
from bench.export import export_record
from bench.export.mat import read_mat
from bench.inputs import open_input
from bench.records import ChannelInfo, Record, read_record, write_record
from bench.replay import import_file
from bench.signal.pipeline import record_orbits
from bench.simulate import DaqConfig, simulate_record

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "datasets" / "examples" / "washer-4ch.lvm"
EXAMPLE_MAP = ROOT / "datasets" / "channel-maps" / "example.toml"
SENSORS = ("bottom-x", "bottom-y", "top-x", "top-y")
SENSOR_MAP = "".join(f'[channels."{s}"]\nsensor = "{s}"\n\n' for s in SENSORS)


@pytest.fixture(scope="module")
def washer() -> Record:
    """A simulated four-channel record (1 s at 1 kHz) with chain, geometry, spin, unbalance and truth."""
    return simulate_record(load_case("mistuned"), config=DaqConfig(duration=1.0), seed=3)


def bits(a: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(a).view(np.uint64)


def same_orbits(a: Record, b: Record) -> None:
    oa, ob = record_orbits(a), record_orbits(b)
    assert oa.whirl_mode == ob.whirl_mode
    for plane in oa.planes:
        pa, pb = oa.planes[plane], ob.planes[plane]
        assert (pa.semi_major, pa.semi_minor) == (pb.semi_major, pb.semi_minor)
        assert pa.semi_axes_stderr == pb.semi_axes_stderr


@pytest.mark.parametrize("fmt", ["lvm", "mat", "tdms", "uff"])
def test_simulated_record_round_trips_with_its_facts(tmp_path: Path, washer: Record, fmt: str) -> None:
    back = open_input(export_record(washer, tmp_path / f"w.{fmt}", fmt=fmt))
    assert_array_equal(bits(back.data), bits(washer.data))
    assert back.channel_names == washer.channel_names
    assert [c.unit for c in back.channels] == [c.unit for c in washer.channels]
    assert [c.axis for c in back.channels] == [c.axis for c in washer.channels]
    assert [c.position for c in back.channels] == [c.position for c in washer.channels]
    assert back.sample_rate == washer.sample_rate
    assert back.start_time == washer.start_time
    assert (back.chain, back.geometry, back.spin_hz, back.unbalance) == (
        washer.chain,
        washer.geometry,
        washer.spin_hz,
        washer.unbalance,
    )
    if fmt != "uff":  # UFF has 3 x 80 characters for what it has no field for: no case
        assert back.metadata["case"] == washer.metadata["case"]
    assert back.warnings == []
    same_orbits(back, washer)


def test_csv_round_trips_samples_and_the_orbits_of_an_imported_record(tmp_path: Path) -> None:
    """CSV carries names, units and samples only: the orbits come back when the map gives the rest."""
    a = import_file(EXAMPLE, channel_map=EXAMPLE_MAP)
    path = export_record(a, tmp_path / "a.csv", fmt="csv")
    facts = "".join(
        f'[channels."{c.name}"]\nsensor = "{c.name}"\nsensitivity = "100 mV/g"\n'
        + (f"sign = {int(c.extra['sign'])}\n" if "sign" in c.extra else "")
        for c in a.channels
    )
    geometry = "" if a.geometry is None else EXAMPLE_MAP.read_text().split("[geometry]", 1)[-1]
    (tmp_path / "m.toml").write_text(facts + ("\n[geometry]" + geometry if a.geometry else ""))
    b = import_file(path, channel_map=tmp_path / "m.toml")
    assert_array_equal(bits(b.data), bits(a.data))
    assert b.sample_rate == a.sample_rate
    assert b.geometry == a.geometry
    same_orbits(b, a)


def test_csv_of_a_simulated_record_gives_the_samples_back(tmp_path: Path, washer: Record) -> None:
    (tmp_path / "map.toml").write_text(SENSOR_MAP)
    back = import_file(
        export_record(washer, tmp_path / "w.csv", fmt="csv"), channel_map=tmp_path / "map.toml"
    )
    assert_array_equal(bits(back.data), bits(washer.data))
    assert back.chain is None  # what CSV cannot carry (docs/interop.md)


def test_mat_layout_is_what_the_docs_say(tmp_path: Path, washer: Record) -> None:
    from scipy.io import loadmat

    path = export_record(washer, tmp_path / "w.mat", fmt="mat")
    mat = loadmat(path, squeeze_me=True)
    assert mat["data"].shape == (washer.n_samples, 4)
    assert_array_equal(mat["time"], washer.time)
    assert mat["sample_rate_hz"] == 1000.0
    assert list(mat["channel_names"]) == list(SENSORS)
    assert list(mat["units"]) == ["m/s^2"] * 4
    assert mat["channels"]["name"].tolist() == list(SENSORS)
    assert_array_equal(mat["channels"][2]["axis"], washer.channels[2].axis)
    assert str(mat["chain"]["filter_kind"]) == washer.chain.kind
    assert float(mat["chain"]["filter_cutoff_hz"]) == washer.chain.cutoff
    assert "geometry" not in mat  # unknown for a simulation: the channel positions tell
    assert float(mat["spin_hz"]) == washer.spin_hz
    assert float(mat["case"]["L_B"]) == washer.metadata["case"]["L_B"]
    assert mat["truth"]["plane_displacement"].item().shape == (washer.n_samples, 2, 3)
    back = read_mat(path)
    assert_array_equal(back.truth.plane_displacement, washer.truth.plane_displacement)
    assert_array_equal(back.codes, washer.codes)


def test_mat_import_through_the_cli_and_foreign_mat_without_time_base(
    bench, tmp_path: Path, washer: Record
) -> None:
    from scipy.io import savemat

    src = write_record(washer, tmp_path / "w.h5")
    doc = bench.json("export", str(src), "-o", str(tmp_path / "w.mat"))
    assert doc["format"] == "mat"
    got = bench.json("import", str(tmp_path / "w.mat"), "-o", str(tmp_path / "back.h5"))
    assert got["format"] == "mat"
    assert_array_equal(bits(read_record(tmp_path / "back.h5").data), bits(washer.data))
    savemat(tmp_path / "other.mat", {"x": np.ones(3)})
    bench.assert_error(bench("import", str(tmp_path / "other.mat")), "other.mat", "no time base", "--rate")
    with pytest.raises(InputFormatError, match="bench export did not write"):
        read_mat(tmp_path / "other.mat")
    (tmp_path / "bad.mat").write_bytes(b"MATLAB 5.0 MAT-file" + b"\0" * 20)
    with pytest.raises(InputFormatError, match="not a readable MAT"):
        read_mat(tmp_path / "bad.mat")


def test_tdms_has_ni_waveform_properties(tmp_path: Path) -> None:
    from nptdms import TdmsFile

    rec = Record(
        data=np.arange(12.0).reshape(6, 2) / 3,
        channels=(ChannelInfo("a", "V"), ChannelInfo("b", "g")),
        sample_rate=51200 / 31,
        source="import",
        start_time=-0.5,
        start_datetime="2026-03-14T10:20:31.250000",
    )
    path = export_record(rec, tmp_path / "x.tdms", fmt="tdms")
    ch = TdmsFile.read(path)["bench"]["b"]
    assert ch.properties["wf_increment"] == 31 / 51200
    assert ch.properties["unit_string"] == "g"
    assert ch.properties["NI_ChannelName"] == "b"
    assert str(ch.properties["wf_start_time"]) == "2026-03-14T10:20:31.250000"
    assert_array_equal(ch.time_track()[:2], [-0.5, -0.5 + 31 / 51200])
    back = open_input(path)
    assert_array_equal(bits(back.data), bits(rec.data))
    assert back.sample_rate == rec.sample_rate
    assert (back.start_time, back.start_datetime) == (-0.5, rec.start_datetime)


def test_tdms_raw_codes_scaled_for_ni_tools_and_exact_for_bench(tmp_path: Path, washer: Record) -> None:
    from nptdms import TdmsFile

    path = export_record(washer, tmp_path / "w.tdms", fmt="tdms")
    tdms = TdmsFile.read(path)
    assert tdms["bench"].properties["bench_codes_group"] == "bench codes"
    for k, name in enumerate(SENSORS):
        ch = tdms["bench codes"][name]
        raw = ch.read_data(scaled=False)
        assert raw.dtype == washer.codes.dtype  # int16: the 14-bit converter's codes as stored
        assert_array_equal(raw, washer.codes[:, k])
        # what a reader applying NI's scaling shows: volts, codes * code_scale_v + code_offset_v
        info = washer.channels[k]
        assert_array_equal(ch[:], washer.codes[:, k] * info.code_scale + info.code_offset)
        assert ch.properties["NI_Scaling_Status"] == "unscaled"
        assert ch.properties["unit_string"] == "V"
        assert "wf_start_time" not in ch.properties
    back = open_input(path)
    assert_array_equal(bits(back.data), bits(washer.data))
    assert back.codes.dtype == washer.codes.dtype
    assert_array_equal(back.codes, washer.codes)
    assert back.warnings == []  # the codes group is not taken for a second recording
    # a map renaming the file's channels: the codes are found by the file's names
    (tmp_path / "m.toml").write_text(
        '[channels."top-x"]\nsensor = "top-y"\n[channels."top-y"]\nsensor = "top-x"\n'
    )
    swapped = open_input(path, channels=tmp_path / "m.toml")
    assert_array_equal(swapped.codes, washer.codes)
    plain = Record(
        data=washer.data, channels=washer.channels, sample_rate=washer.sample_rate, source="import"
    )
    bare = TdmsFile.read(export_record(plain, tmp_path / "p.tdms", fmt="tdms"))
    assert [g.name for g in bare.groups()] == ["bench"]
    (tmp_path / "cut.tdms").write_bytes(path.read_bytes()[: -washer.n_samples])  # codes cut short
    with pytest.raises(InputFormatError, match=r"raw codes|codes for"):
        open_input(tmp_path / "cut.tdms")


@pytest.mark.parametrize("fmt", ["mat", "tdms", "uff"])
def test_binary_formats_via_the_cli_refuse_overwrite(bench, tmp_path: Path, washer: Record, fmt: str) -> None:
    src = write_record(washer, tmp_path / "w.h5")
    out = tmp_path / f"o.{fmt}"
    assert bench.json("export", str(src), "-o", str(out))["warnings"] == []
    bench.assert_error(bench("export", str(src), "-o", str(out)), "--overwrite")
    assert bench("export", str(src), "-o", str(out), "--overwrite").exit_code == 0
