"""The time-domain chain equals the per-harmonic chain at constant speed (0.1 %, 0.1 deg)."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from bench.analog import AnalogChain
from bench.cases import load_case, with_unbalance
from bench.daq.chain import ChannelChain, periodic_output
from bench.daq.sensors import paper_layout, sensed
from bench.daq.timechain import filter_signal, modal_chain
from bench.model.steady import fourier_coefficients, periodic_steady_state


@pytest.mark.parametrize("kind", ["butterworth", "bessel", "elliptic"])
def test_partial_fractions_match_response(kind: str) -> None:
    chain = ChannelChain(sensitivity=0.0102, gain=1.01, analog=AnalogChain(kind=kind))  # type: ignore[arg-type]
    f = np.array([0.05, 1.0, 13.0, 300.0, 800.0])
    assert_allclose(modal_chain(chain).response(f), chain.response(f), rtol=1e-7)


@pytest.mark.parametrize("phase_deg", [0.0, 0.4])
def test_time_domain_equals_per_harmonic(phase_deg: float) -> None:
    p = with_unbalance(load_case("tuned"), 0.5)
    ss = periodic_steady_state(p)
    sensor = paper_layout(p)[2]
    chain = ChannelChain(sensitivity=0.0102, phase=np.radians(phase_deg), analog=AnalogChain())
    fs, m = 1000.0, 20
    t = np.arange(int(9.0 * fs * m)) / (fs * m)  # 8 s for the IEPE transient (tau 1 s), 1 s compared
    u = sensed(ss.evaluate(t), sensor)
    volts = filter_signal(u, fs * m, chain)[::m]
    ts = t[::m]
    coeff = fourier_coefficients(sensed(ss.evaluate(np.arange(128) * ss.period / 128), sensor))
    want = periodic_output(coeff, p.spin_hz, chain, ts)
    keep = ts >= 8.0
    err = volts[keep] - want[keep]
    assert np.sqrt(np.mean(err**2)) / np.sqrt(np.mean(want[keep] ** 2)) < 1e-3
    # 1X phase and amplitude by least squares at the known spin
    w = p.spin * ts[keep]
    basis = np.stack([np.cos(w), np.sin(w), np.ones_like(w)], axis=1)
    a = np.linalg.lstsq(basis, volts[keep], rcond=None)[0]
    b = np.linalg.lstsq(basis, want[keep], rcond=None)[0]
    za, zb = complex(a[0], -a[1]), complex(b[0], -b[1])
    assert abs(abs(za) / abs(zb) - 1) < 1e-3
    assert abs(np.degrees(np.angle(za / zb))) < 0.1
