"""`bench record` output for the four paper cases: the pipeline against the simulator's ground truth.

The simulator (``bench.simulate``) applies the sensors on tilted axes, the IEPE coupling, the 8-pole
300 Hz filter, the multiplexer delays, noise and 14-bit quantization; the truth is the plane-centre
displacement of the model. The truth's 1X ellipse is fitted by least squares over the whole record at the
case's spin, which the pipeline does not know.
"""

from __future__ import annotations

import numpy as np
import pytest

from bench.cases import load_case, with_unbalance
from bench.signal.orbits import ellipse, fit_harmonics
from bench.signal.pipeline import record_orbits
from bench.simulate import simulate_record

PAPER_CASES = [(case, m) for case in ("mistuned", "tuned") for m in (0.25, 0.5)]


@pytest.mark.parametrize(("case", "unbalance"), PAPER_CASES, ids=lambda v: str(v))
def test_1x_semi_axes_agree_with_the_truth_within_1_percent(case: str, unbalance: float) -> None:
    record = simulate_record(with_unbalance(load_case(case), unbalance), seed=4)
    assert record.truth is not None
    spin = record.spin_hz
    orbits = record_orbits(record)
    assert orbits.speed_hz == pytest.approx(spin, abs=5e-3)
    assert orbits.settings["response_correction"]["filter_order"] == 8
    for i, plane in enumerate(("bottom", "top")):
        c = fit_harmonics(
            record.truth.plane_displacement[:, i, :2], record.sample_rate, spin, start_time=record.start_time
        )
        truth = ellipse(complex(c[0, 0]), complex(c[0, 1]))
        got = orbits.planes[plane]
        assert got.semi_major == pytest.approx(truth.semi_major, rel=0.01)
        assert got.semi_minor == pytest.approx(truth.semi_minor, rel=0.01)
        assert got.ellipse.precession == truth.precession
        # with the filter and delays undone the orbit is in time with the truth
        assert abs(np.degrees(np.angle(got.ellipse.forward / truth.forward))) < 0.5
    if case == "mistuned":
        assert orbits.whirl_mode == "inverse-cone"  # Fig. 8: the top orbit is larger
