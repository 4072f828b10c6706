"""``bench record`` and ``bench info``: files, the info JSON contract, and every bad-input path."""

import os
from pathlib import Path

import h5py
import numpy as np
import pytest

from bench.analog import AnalogChain
from bench.records import read_record


@pytest.fixture
def in_tmp(tmp_path):
    cwd = Path.cwd()
    os.chdir(tmp_path)
    yield tmp_path
    os.chdir(cwd)


def test_record_writes_the_default_name(bench, in_tmp):
    result = bench("record", "--case", "mistuned")
    assert result.exit_code == 0, result.stderr
    assert "wrote mistuned-250g.h5" in result.stdout
    rec = read_record(in_tmp / "mistuned-250g.h5")
    assert rec.channel_names == ("bottom-x", "bottom-y", "top-x", "top-y")
    assert rec.n_samples == 3000
    assert rec.metadata["case"]["m_D"] == 0.25


def test_record_options_reach_the_file(bench, in_tmp):
    args = ["record", "--case", "tuned", "--unbalance", "500g", "-o", "t.h5", "--seed", "4",
            "--duration", "2s", "--rate", "2kHz", "--range", "2V", "--noise", "20ug/rtHz",
            "--filter", "bessel:4:400Hz", "--mux", "round-robin", "--sensitivity", "50mV/g"]  # fmt: skip
    assert bench(*args).exit_code == 0
    rec = read_record(in_tmp / "t.h5")
    daq = rec.metadata["daq"]
    assert (rec.n_samples, rec.sample_rate) == (4000, 2000.0)
    assert daq["range_v"] == 2.0
    assert rec.chain == AnalogChain("bessel", 4, 400.0, iepe_tau=1.0)
    assert "filter" not in daq  # the chain is a typed field, not metadata
    assert daq["noise_density_m_s2_rthz"] == pytest.approx(20e-6 * 9.80665)
    assert rec.channels[1].delay == pytest.approx(1 / 8000)
    assert rec.metadata["seed"] == 4
    assert (rec.unbalance, rec.spin_hz) == (0.5, 13.0)


def test_info_json_contract(bench, in_tmp):
    bench("record", "--case", "tuned", "-o", "r.h5")
    doc = bench.json("info", "r.h5")
    assert doc["source"] == "simulation"
    assert doc["sample_rate_hz"] == 1000.0
    assert doc["n_samples"] == 3000
    assert [c["name"] for c in doc["channels"]] == ["bottom-x", "bottom-y", "top-x", "top-y"]
    assert all(c["unit"] == "m/s^2" and c["n_samples"] == 3000 for c in doc["channels"])
    text = bench("info", "r.h5")
    assert "simulation record, 3000 samples at 1000 Hz" in text.stdout


def test_record_refuses_to_overwrite(bench, in_tmp):
    assert bench("record", "--case", "mistuned").exit_code == 0
    bench.assert_error(bench("record", "--case", "mistuned"), "mistuned-250g.h5 exists", "--overwrite")
    assert bench("record", "--case", "mistuned", "--overwrite").exit_code == 0


def test_clipping_warns_on_stderr(bench, in_tmp):
    result = bench(
        "record", "--case", "mistuned", "--unbalance", "500g", "--sensitivity", "1V/g", "--range", "4V"
    )
    assert result.exit_code == 0
    assert "Warning: channel top-x:" in result.stderr
    assert "clipped" in result.stderr


def test_an_orbit_reaching_the_gap_is_warned_about(bench, in_tmp):
    # mistuned at 2 kg: the top orbit's radius is 26.7 mm (the model's 1X, 13.35 mm/kg x 2 kg)
    quiet = bench.json("record", "--case", "mistuned", "--unbalance", "2kg", "--gap", "30mm", "-o", "a.h5")
    assert not [w for w in quiet["warnings"] if "gap" in w]
    warned = bench.json("record", "--case", "mistuned", "--unbalance", "2kg", "--gap", "20mm", "-o", "b.h5")
    (warning,) = [w for w in warned["warnings"] if "gap" in w]
    assert "top plane's orbit reaches 26.7 mm" in warning
    assert "20 mm tub-to-cabinet gap" in warning
    assert bench("record", "--case", "mistuned", "-o", "c.h5").stderr == ""  # 250 g: 3.3 mm, nothing


@pytest.mark.parametrize(
    ("args", "needles"),
    [
        (["--duration", "3parsecs"], ["3parsecs", "time"]),
        (["--range", "3V"], ["input range must be one of"]),
        (["--rate", "20kHz"], ["48000 S/s"]),
        (["--filter", "butterworth"], ["KIND:ORDER:CUTOFF"]),
        (["--set", "k_a=-1"], ["k_a"]),
        (["--set", "L=0.5"], ["unstable"]),
        (["-o", "r.txt"], ["HDF5", ".h5"]),
        (["--seed", "-1"], ["--seed", "-1"]),
        (["--duration", "1e9s"], ["samples per channel", "at most"]),
    ],
)
def test_record_bad_input(bench, in_tmp, args, needles):
    bench.assert_error(bench("record", "--case", "tuned", *args), *needles)


def test_info_on_truncated_foreign_and_missing_files(bench, in_tmp):
    bench("record", "--case", "mistuned", "-o", "good.h5")
    raw = (in_tmp / "good.h5").read_bytes()
    (in_tmp / "cut.h5").write_bytes(raw[: len(raw) // 2])
    bench.assert_error(bench("info", "cut.h5"), "cut.h5")
    with h5py.File(in_tmp / "foreign.h5", "w") as f:
        f["x"] = np.arange(4)
    bench.assert_error(bench("info", "foreign.h5"), "foreign.h5", "not a bench record")
    bench.assert_error(bench("info", "absent.h5"), "absent.h5", "no such file")
