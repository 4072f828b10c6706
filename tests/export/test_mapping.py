"""A channel map applied to UFF and ``.mat`` inputs: other writers' files, by node/direction and variable."""

from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from bench.errors import InputFormatError
from bench.export import export_record, read_bench_file
from bench.inputs import open_input
from bench.records import ChannelInfo, Record
from bench.signal.pipeline import record_orbits
from bench.units import G_N

RATE, SPIN, SECONDS = 1000.0, 12.5, 4.0
#: the truth: per plane, x = A cos(wt), y = B sin(wt) [m]
AXES = {"bottom": (1.0e-3, 0.6e-3), "top": (2.0e-3, 1.0e-3)}
SENS = 0.1 / G_N  # 100 mV/g [V/(m/s^2)]


def accelerations() -> dict[str, np.ndarray]:
    """sensor -> acceleration [m/s^2] of the known orbits."""
    t = np.arange(int(RATE * SECONDS)) / RATE
    w = 2 * np.pi * SPIN
    out = {}
    for plane, (a, b) in AXES.items():
        out[f"{plane}-x"] = -(w**2) * a * np.cos(w * t)
        out[f"{plane}-y"] = -(w**2) * b * np.sin(w * t)
    return out


def write_pyuff(path: Path, sets: list[dict]) -> None:
    pyuff = pytest.importorskip("pyuff")
    base = {
        "type": 58,
        "binary": 0,
        "func_type": 1,
        "ref_node": 0,
        "ref_dir": 0,
        "abscissa_spacing": 1,
        "orddenom_spec_data_type": 0,
        "x": np.arange(int(RATE * SECONDS)) / RATE,
    }
    pyuff.UFF(str(path)).write_sets([{**base, **s} for s in sets], mode="overwrite")


def semi_axes(record: Record) -> dict[str, tuple[float, float]]:
    # the synthetic accelerations hold no gravity component of the tank's tilt: none to correct
    orbits = record_orbits(record, correct_tilt=False)
    return {p: (o.semi_major, o.semi_minor) for p, o in orbits.planes.items()}


def test_modal_software_uff_mapped_by_node_and_direction(tmp_path: Path) -> None:
    """id1 "NONE", nodes 101/102, g; the top y sensor mounted reversed (direction -Y)."""
    acc = accelerations()
    where = {"bottom-x": (101, 1), "bottom-y": (101, 2), "top-x": (102, 1), "top-y": (102, -2)}
    sets = []
    for sensor, (node, direction) in where.items():
        sign = -1.0 if direction < 0 else 1.0
        sets.append(
            {"id1": "NONE", "rsp_node": node, "rsp_dir": direction, "ordinate_axis_units_lab": "g"}
            | {"data": sign * acc[sensor] / G_N}
        )
    path = tmp_path / "modal.unv"
    write_pyuff(path, sets)
    plain = read_bench_file(path)
    assert plain is not None
    assert plain.channel_names == ("101:+X", "101:+Y", "102:+X", "102:-Y")
    cmap = tmp_path / "map.toml"
    cmap.write_text(
        '[channels."101:+X"]\nsensor = "bottom-x"\n[channels."101:+Y"]\nsensor = "bottom-y"\n'
        '[channels."102:+X"]\nsensor = "top-x"\n[channels."102:-Y"]\nsensor = "top-y"\nsign = -1\n'
        '[geometry]\nbottom_z = "0 m"\ntop_z = "0.46 m"\n'
    )
    rec = open_input(path, channels=cmap)
    assert rec.channel_names == ("bottom-x", "bottom-y", "top-x", "top-y")
    assert_array_equal(rec.data, plain.data)  # the samples are not touched
    assert rec.channels[3].axis == (0.0, -1.0, 0.0)
    assert rec.channels[3].extra["column"] == "102:-Y"
    assert rec.channels[0].extra["uff_node"] == 101
    assert rec.geometry is not None
    assert rec.geometry.top_z == 0.46
    assert rec.metadata["import"]["channel_map"] == str(cmap)
    for plane, (major, minor) in semi_axes(rec).items():
        assert major == pytest.approx(AXES[plane][0], rel=1e-6)
        assert minor == pytest.approx(AXES[plane][1], rel=1e-6)


def test_volt_uff_with_repeated_names_mapped_by_position_with_sensitivities(tmp_path: Path) -> None:
    acc = accelerations()
    sets = [
        {"id1": "Accelerometer", "rsp_node": 7, "rsp_dir": k % 2 + 1, "ordinate_axis_units_lab": "V"}
        | {"data": SENS * acc[sensor]}
        for k, sensor in enumerate(acc)
    ]
    path = tmp_path / "volts.uff"
    write_pyuff(path, sets)
    names = read_bench_file(path).channel_names  # type: ignore[union-attr]
    assert names == (
        "Accelerometer 7:+X #0",  # id1 and node/direction repeat: the position is added (as "#N" in a map)
        "Accelerometer 7:+Y #1",
        "Accelerometer 7:+X #2",
        "Accelerometer 7:+Y #3",
    )
    cmap = tmp_path / "map.toml"
    body = "".join(
        f'[channels."#{k}"]\nsensor = "{s}"\nsensitivity = "100 mV/g"\n' for k, s in enumerate(acc)
    )
    cmap.write_text(body)
    rec = open_input(path, channels=cmap)
    assert [c.sensitivity for c in rec.channels] == pytest.approx([SENS] * 4, rel=1e-5)
    assert [c.unit for c in rec.channels] == ["V"] * 4
    top = semi_axes(rec)["top"]
    assert top == pytest.approx(AXES["top"], rel=1e-6)
    cmap.write_text('[channels."#0"]\nsensor = "bottom-x"\n')
    with pytest.raises(
        InputFormatError, match=r"map.toml: line 1: .*in volts: sensor 'bottom-x' needs sensitivity"
    ):
        open_input(path, channels=cmap)
    cmap.write_text('[channels."9:+Z"]\nsensor = "bottom-x"\n')
    with pytest.raises(
        InputFormatError, match=r"no column '9:\+Z' in .*volts.uff \(columns: 'Accelerometer 7:\+X #0'"
    ):
        open_input(path, channels=cmap)


def test_benchs_own_uff_and_mat_renamed_by_a_map(tmp_path: Path) -> None:
    acc = accelerations()
    rec = Record(
        data=np.column_stack([SENS * acc["top-x"], acc["top-y"]]),
        channels=(ChannelInfo("Dev1/ai0", "V"), ChannelInfo("Dev1/ai1", "m/s^2", delay=1e-5)),
        sample_rate=RATE,
        source="import",
    )
    cmap = tmp_path / "map.toml"
    cmap.write_text(
        '[channels."Dev1/ai0"]\nsensor = "top-x"\nsensitivity = "100 mV/g"\n'
        '[channels."dev1_ai1"]\nsensor = "top-y"\nsign = -1\n'
    )
    for fmt in ("uff", "mat"):
        path = export_record(rec, tmp_path / f"run.{fmt}", fmt=fmt)
        back = open_input(path, channels=cmap)
        assert back.channel_names == ("top-x", "top-y"), fmt
        assert_array_equal(back.data, rec.data)
        assert back.channels[0].sensitivity == pytest.approx(SENS, rel=1e-5)
        assert back.channels[1].axis == (0.0, -1.0, 0.0)
        assert back.channels[1].delay == 1e-5  # what the map does not touch stays
        assert back.channels[1].extra["column"] == "Dev1/ai1"


def test_foreign_mat_by_variable(tmp_path: Path) -> None:
    from scipy.io import savemat

    acc = accelerations()
    n = acc["top-x"].size
    t = (np.arange(n) / RATE).reshape(-1, 1)
    savemat(
        tmp_path / "lab.mat", {"t": t, "ax": acc["top-x"] / G_N, "ay": acc["top-y"] / G_N, "note": "run 3"}
    )
    cmap = tmp_path / "map.toml"
    cmap.write_text(
        '[channels."ax"]\nsensor = "top-x"\nunit = "g"\n[channels."ay"]\nsensor = "top-y"\nunit = "g"\n'
    )
    rec = open_input(tmp_path / "lab.mat", channels=cmap)
    assert rec.channel_names == ("top-x", "top-y")
    assert rec.sample_rate == RATE
    assert rec.metadata["import"]["format"] == "mat"
    assert "variables that are not real numeric vectors left out: note" in rec.metadata["import"]["notes"]
    assert_array_equal(rec.data[:, 0], acc["top-x"] / G_N)
    assert semi_axes(rec)["top"] == pytest.approx(AXES["top"], rel=1e-6)
    # one matrix, channels by rows, and a sample rate; columns named data(:,k)
    volts = np.vstack([SENS * acc[s] for s in acc])
    savemat(tmp_path / "matrix.mat", {"data": volts, "Fs": RATE})
    plain = open_input(tmp_path / "matrix.mat")
    assert plain.channel_names == ("data(:,1)", "data(:,2)", "data(:,3)", "data(:,4)")
    assert plain.sample_rate == RATE
    cmap.write_text(
        "".join(
            f'[channels."data(:,{k + 1})"]\nsensor = "{s}"\nsensitivity = "100 mV/g"\n'
            for k, s in enumerate(acc)
        )
    )
    assert semi_axes(open_input(tmp_path / "matrix.mat", channels=cmap))["bottom"] == pytest.approx(
        AXES["bottom"], rel=1e-6
    )
    savemat(tmp_path / "norate.mat", {"ax": acc["top-x"]})
    assert open_input(tmp_path / "norate.mat", rate=RATE).sample_rate == RATE
    cmap.write_text('[channels."az"]\nsensor = "top-x"\n')
    with pytest.raises(InputFormatError, match=r"no column 'az' in .*lab.mat \(columns: 'ax', 'ay'\)"):
        open_input(tmp_path / "lab.mat", channels=cmap)


def test_bench_import_of_a_foreign_mat_with_rate_and_map(bench, tmp_path: Path) -> None:
    from scipy.io import savemat

    acc = accelerations()
    savemat(tmp_path / "lab.mat", {"ax": acc["top-x"], "ay": acc["top-y"]})
    cmap = tmp_path / "map.toml"
    cmap.write_text('[channels."ax"]\nsensor = "top-x"\nunit = "m/s^2"\n')
    args = ["import", str(tmp_path / "lab.mat"), "--channels", str(cmap), "-o", str(tmp_path / "o.h5")]
    bench.assert_error(bench(*args), "lab.mat", "no time base", "--rate")
    doc = bench.json(*args, "--rate", "1kHz")
    assert doc["sample_rate_hz"] == RATE
    assert [c["name"] for c in doc["channels"]] == ["top-x", "ay"]


@pytest.mark.parametrize(
    ("variables", "expected"),
    [
        (
            {"t": np.arange(100.0)[::-1] / RATE},
            r"sample 1: the time axis goes backwards \(the time vector 't'",
        ),
        ({"t": np.zeros(100)}, r"the file: no time axis \(an X column that never advances"),
        ({"fs": np.nan}, r"the variable fs = nan is not a sample rate"),
        ({"fs": np.inf}, r"the variable fs = inf is not a sample rate"),
        ({"Fs": -1000.0}, r"the variable Fs = -1000.0 is not a sample rate"),
        ({"dt": 0.0}, r"the variable dt = 0.0 is not a sample interval"),
    ],
)
def test_a_foreign_mat_time_base_that_is_wrong_is_named(
    tmp_path: Path, variables: dict, expected: str
) -> None:
    """A backwards time vector, a NaN or negative fs: one line naming it, not "no time base" or
    "line 1: no X column"; with --rate, a bad fs is ignored as --rate overrides it."""
    from scipy.io import savemat

    savemat(tmp_path / "lab.mat", {"ax": np.arange(100.0), **variables})
    with pytest.raises(InputFormatError, match=expected):
        open_input(tmp_path / "lab.mat")
    if "t" not in variables:
        assert open_input(tmp_path / "lab.mat", rate=RATE).sample_rate == RATE


def test_a_matlab_73_file_is_named(tmp_path: Path) -> None:
    """MAT 7.3 is HDF5 behind a 512-byte text header: refused with what to do, not as binary junk."""
    import h5py

    path = tmp_path / "run.mat"
    with h5py.File(path, "w", userblock_size=512) as f:
        f["ax"] = np.arange(10.0)
    with path.open("r+b") as f:
        f.write(
            b"MATLAB 7.3 MAT-file, Platform: GLNXA64, Created on: Tue Dec 15 10:00:00 2026 HDF5 schema 1.00 ."
        )
    with pytest.raises(InputFormatError, match=r"run.mat: a MATLAB 7.3 MAT file \(HDF5\).*-v7"):
        open_input(path)


def test_a_foreign_mat_without_channels_lists_its_variables(tmp_path: Path) -> None:
    """Structs, cells, complex data: the message says what the file holds, not only 'no channel'."""
    from scipy.io import savemat

    x = np.arange(100.0)
    savemat(
        tmp_path / "lab.mat", {"s": {"a": x}, "c": np.array([x, x], dtype=object), "z": x + 1j * x, "fs": 1e3}
    )
    expected = (
        r"no channel to import \(variables: s \(struct 1x1\), c \(cell .*\), z \(complex128 1x100\), fs"
    )
    with pytest.raises(InputFormatError, match=expected):
        open_input(tmp_path / "lab.mat")
