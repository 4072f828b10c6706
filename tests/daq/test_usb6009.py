"""NI USB-6009 model: code step, clipping, ranges, multiplexer."""

import numpy as np
import pytest

from bench.daq import usb6009
from bench.errors import ParameterError


def test_code_step_is_the_span_over_2_to_the_14():
    for r in usb6009.RANGES_V:
        assert usb6009.code_step(r) == 2 * r / 2**14


def test_quantize_rounds_and_clips():
    step = usb6009.code_step(1.0)
    q = usb6009.quantize(np.array([0.0, 0.4 * step, 0.6 * step, -3.0 * step, 1.5, -1.5]), 1.0)
    assert q.codes.tolist() == [0, 0, 1, -3, 8191, -8192]
    assert q.clipped == 2
    assert q.codes.dtype == np.int16


def test_quantization_error_is_within_half_a_step():
    v = np.random.default_rng(1).uniform(-0.99, 0.99, 10_000)
    q = usb6009.quantize(v, 1.0)
    assert np.max(np.abs(q.codes * q.step - v)) <= q.step / 2 + 1e-15


def test_multiplexer_delays():
    assert usb6009.channel_delays(4, 1000.0).tolist() == pytest.approx([0, 1 / 48e3, 2 / 48e3, 3 / 48e3])
    assert usb6009.channel_delays(4, 1000.0, "round-robin")[1] == pytest.approx(250e-6)


def test_ranges_and_rates_are_checked():
    assert usb6009.choose_range(0.7) == 1.0
    assert usb6009.choose_range(0.9) == 1.25
    assert usb6009.choose_range(100.0) == 20.0
    with pytest.raises(ParameterError, match=r"input range must be one of \+-1, 1.25"):
        usb6009.check_range(3.0)
    with pytest.raises(ParameterError, match="converts at most 48000 S/s"):
        usb6009.check_rate(4, 20_000.0)
