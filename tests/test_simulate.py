"""The virtual bench end to end: seeds, quantization, noise, truth, clipping."""

import numpy as np
import pytest
import scipy.signal
from numpy.testing import assert_allclose, assert_array_equal

from bench.analog import AnalogChain
from bench.cases import load_case, with_unbalance
from bench.daq import usb6009
from bench.errors import ParameterError, StabilityError
from bench.records import read_record, write_record
from bench.simulate import DaqConfig, default_output_name, simulate_record
from bench.units import G_N


@pytest.fixture(scope="module")
def tuned():
    return with_unbalance(load_case("tuned"), 0.25)


@pytest.fixture(scope="module")
def record(tuned):
    return simulate_record(tuned, seed=1)


def test_same_seed_same_record_different_seed_different_noise(tuned, record, tmp_path):
    again = simulate_record(tuned, seed=1)
    assert_array_equal(again.codes, record.codes)
    a = write_record(record, tmp_path / "a.h5")
    b = write_record(again, tmp_path / "b.h5")
    assert a.read_bytes() == b.read_bytes()  # identical files
    other = simulate_record(tuned, seed=2)
    assert np.any(other.codes != record.codes)


def test_samples_are_codes_times_the_14_bit_step(record):
    ch = record.channels[0]
    assert ch.code_scale == pytest.approx(2 * ch.range_v / 2**14)
    volts = record.data * ch.sensitivity
    assert_allclose(volts / ch.code_scale, record.codes, atol=1e-9)
    levels = np.unique(record.codes[:, 0])
    assert np.min(np.diff(levels)) == 1


def test_measured_noise_density_is_the_configured_one(tuned):
    density = 1e-3 * G_N  # 1 mg/rtHz so that quantization noise is negligible
    noisy = simulate_record(tuned, config=DaqConfig(noise_density=density, range_v=2.0), seed=3)
    clean = simulate_record(tuned, config=DaqConfig(noise_density=0.0, range_v=2.0), seed=3)
    diff = noisy.data - clean.data
    f, psd = scipy.signal.welch(diff, fs=1000.0, nperseg=500, axis=0)
    band = (f > 20) & (f < 150)
    measured = np.sqrt(psd[band].mean(axis=0))
    assert_allclose(measured, density, rtol=0.10)


def test_ideal_chain_reproduces_the_truth(tuned):
    # no noise, no AC coupling, no filter: the samples are the truth up to quantization
    cfg = DaqConfig(noise_density=0.0, chain=AnalogChain("none", iepe_tau=0.0))
    rec = simulate_record(tuned, config=cfg)
    step = rec.channels[0].code_scale / rec.channels[0].sensitivity
    assert np.max(np.abs(rec.data - rec.truth.sensor_acceleration)) <= step / 2 + 1e-12


def test_truth_displacement_differentiates_to_the_sensed_acceleration(record):
    # second derivative (spectral, the record holds 39 whole periods) of the truth displacement along the
    # rest axis vs the noise-free, unfiltered specific force: equal within 0.5 % (gravity tilt term)
    n = record.n_samples
    w = 2 * np.pi * np.fft.rfftfreq(n, 1 / record.sample_rate)
    for c, ch in enumerate(record.channels):
        d = record.truth.sensor_displacement[:, c] @ np.asarray(ch.axis)
        acc = np.fft.irfft(-(w**2) * np.fft.rfft(d), n)
        ref = record.truth.sensor_acceleration[:, c]
        err = np.sqrt(np.mean((acc - (ref - ref.mean())) ** 2)) / np.sqrt(np.mean(ref**2))
        assert err < 5e-3, ch.name


def test_chain_delays_and_filters_the_truth_as_stated(tuned, record):
    # 1X of the record vs 1X of the truth: ratio = sensor/filter response x channel delay, for every channel
    t = record.time
    f0 = tuned.spin_hz
    basis = np.exp(2j * np.pi * f0 * t)
    aa = AnalogChain().lowpass_response([f0])[0]
    ac = (2j * np.pi * f0) / (1 + 2j * np.pi * f0)
    for c, ch in enumerate(record.channels):
        meas = 2 * np.mean(record.data[:, c] * np.conj(basis))
        true = 2 * np.mean(
            record.truth.sensor_acceleration[:, c] * np.conj(basis)
        )  # truth at delayed instants
        ratio = meas / true
        assert abs(ratio) == pytest.approx(abs(aa * ac), rel=2e-3), ch.name
        assert np.degrees(np.angle(ratio / (aa * ac))) == pytest.approx(0.0, abs=0.1), ch.name
    assert [ch.delay for ch in record.channels] == pytest.approx([0, 1 / 48e3, 2 / 48e3, 3 / 48e3])


def test_clipping_is_reported_per_channel():
    p = with_unbalance(load_case("mistuned"), 0.5)
    rec = simulate_record(p, config=DaqConfig(sensitivity=1.0 / G_N, range_v=4.0))
    assert rec.channels[2].clipped > 0  # top channels reach 4.5 V at 1 V/g, bottom 2.7 V
    assert rec.channels[0].clipped == 0
    assert any("top-x" in w and "clipped" in w for w in rec.metadata["warnings"])
    assert rec.codes[:, 2].max() == 2**13 - 1


def test_auto_range_is_the_smallest_that_holds_the_signal(record):
    peak_v = np.max(np.abs(record.data)) * record.channels[0].sensitivity
    chosen = record.channels[0].range_v
    assert record.metadata["daq"]["range_mode"] == "auto"
    assert peak_v * 1.25 <= chosen
    assert all(r < peak_v * 1.25 for r in usb6009.RANGES_V if r < chosen)


def test_simulated_record_round_trips(record, tmp_path):
    back = read_record(write_record(record, tmp_path / "r.h5"))
    assert back.metadata == record.metadata
    assert back.channels == record.channels
    assert_array_equal(back.truth.plane_displacement, record.truth.plane_displacement)


def test_locked_absorber_truth_is_nan():
    rec = simulate_record(load_case("mistuned"))
    assert np.all(np.isnan(rec.truth.absorber_displacement))
    assert default_output_name(load_case("mistuned")) == "mistuned-250g.h5"


def test_bad_configurations_are_rejected():
    with pytest.raises(ParameterError, match="converts at most 48000 S/s"):
        DaqConfig(sample_rate=20_000.0)
    with pytest.raises(ParameterError, match="input range must be one of"):
        DaqConfig(range_v=3.0)
    with pytest.raises(ParameterError, match="transverse sensitivity must be in"):
        DaqConfig(transverse=2.0)
    with pytest.raises(StabilityError):
        simulate_record(load_case("tuned").with_overrides(L=0.5))


def test_a_cut_off_above_nyquist_is_warned(tuned):
    rec = simulate_record(tuned, config=DaqConfig(sample_rate=500.0, noise_density=0.0))
    assert any("harmonics alias" in w and "Nyquist 250 Hz" in w for w in rec.metadata["warnings"])
    assert not any("alias" in w for w in simulate_record(tuned).metadata["warnings"])
