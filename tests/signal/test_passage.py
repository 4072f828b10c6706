"""The largest excursion during a speed change (bench.signal.passage), on known truth.

The issue-14 check: the paper machine (mistuned, 250 g) from rest to 13 Hz in 10 s through the virtual
bench; the largest radius of each plane centre, from the records alone, within 3 % of the model's.
"""

import numpy as np
import pytest
from test_track import chirp_record

from bench.cases import load_case, with_unbalance
from bench.model.profile import parse_profile
from bench.records import Record
from bench.runup import simulate_runup
from bench.signal.passage import EDGE_PERIODS, PASSAGE_HIGHPASS_HZ, direct_orbits
from bench.signal.pipeline import calibrated_acceleration, chain_correction, select_planes
from bench.signal.track import track_record


@pytest.fixture(scope="module")
def paper_runup() -> Record:
    params = with_unbalance(load_case("mistuned"), 0.25)
    return simulate_runup(params, parse_profile("ramp:0Hz:13Hz:10s,hold:2s"), seed=1)


def _true_peak(record: Record, k: int) -> tuple[float, float]:
    assert record.truth is not None
    d = record.truth.plane_displacement[:, k, :2]
    r = np.hypot(d[:, 0], d[:, 1])
    i = int(np.argmax(r))
    return float(r[i]), float(record.time[i])


def test_the_passage_peak_of_the_paper_machine_within_3_percent(paper_runup: Record) -> None:
    track = track_record(paper_runup)
    for k, plane in enumerate(("bottom", "top")):
        radius, time = _true_peak(paper_runup, k)
        peak = track.passage[plane]
        assert abs(peak.radius / radius - 1) < 0.03, (plane, peak, radius)
        assert abs(peak.time - time) < 0.05
        # the peak lies 1.7 s into the run, before the first tracked instant: its speed is not stated
        assert peak.time < track.time[0]
        assert peak.speed_hz is None
    # the order-tracked 1X does not see it (the reason for this route)
    assert track.peak("top")["semi_major_mm"] < 0.6 * 1e3 * _true_peak(paper_runup, 1)[0]
    doc = track.to_dict()["passage_peak"]
    assert set(doc["top"]) == {"radius_mm", "time_s", "speed_hz"}


def test_the_edges_are_cut_unless_the_machine_is_at_rest(paper_runup: Record) -> None:
    sel = select_planes(paper_runup)
    acc = calibrated_acceleration(paper_runup, sel)
    corr = chain_correction(paper_runup, sel, enabled=True)
    direct = direct_orbits(
        acc, paper_runup.time, paper_runup.sample_rate, sel, correction=corr, tilt_spacing=sel.spacing
    )
    edge = int(np.ceil(EDGE_PERIODS * paper_runup.sample_rate / PASSAGE_HIGHPASS_HZ))
    # starts at rest (kept from the first sample), ends spinning at 13 Hz (two corner periods cut)
    assert direct.trusted == slice(0, paper_runup.n_samples - edge)
    # the same motion cut to start at 13 Hz: both edges are cut
    late = acc[4000:]
    cut = direct_orbits(
        late, paper_runup.time[4000:], paper_runup.sample_rate, sel, correction=corr, tilt_spacing=sel.spacing
    )
    assert cut.trusted == slice(edge, late.shape[0] - edge)


def test_a_chirp_excursion_is_its_known_orbit_radius() -> None:
    # 5 -> 15 Hz chirp with known forward/backward laws: the largest radius of each plane is
    # max |Rf(t)| + |Rb(t)| over the trusted samples (the exact direct orbit of two counter-rotating terms)
    record, laws = chirp_record(duration=20.0, noise=1e-4)
    track = track_record(record)
    t = record.time
    for plane, (rf0, rb0, slope) in laws.items():
        envelope = (abs(rf0) + abs(rb0)) * (1 + slope * t)  # both envelopes scale by (1 + slope t)
        lo, hi = EDGE_PERIODS / PASSAGE_HIGHPASS_HZ, t[-1] - EDGE_PERIODS / PASSAGE_HIGHPASS_HZ
        inside = (t >= lo) & (t <= hi)
        assert track.passage[plane].radius == pytest.approx(envelope[inside].max(), rel=0.01)


@pytest.mark.parametrize("profile", ["ramp:0Hz:13Hz:3s", "ramp:5Hz:13Hz:5s"])
def test_a_record_shorter_than_its_cuts_has_no_passage_peak(profile: str) -> None:
    """Cuts of 4 s at each moving end leave nothing of a 3 s run-up or a 5 s ramp between speeds: the
    trusted range used to be clamped to the record's middle, and its one sample (or the edge of the
    end's ringing) reported as the largest excursion (2.8 mm for the model's 8.3 mm)."""
    params = with_unbalance(load_case("mistuned"), 0.25)
    record = simulate_runup(params, parse_profile(profile), seed=1)
    track = track_record(record)
    assert track.passage == {}
    assert any("no largest excursion" in w for w in track.settings["warnings"])


def test_a_steady_record_is_not_told_to_record_from_rest() -> None:
    """A steady 3 s record has no passage to look for: the 'no largest excursion ... record longer, from
    rest' warning was true but noise on every steady track."""
    from bench.simulate import simulate_record

    track = track_record(simulate_record(with_unbalance(load_case("mistuned"), 0.25), seed=1))
    assert not any("no largest excursion" in w for w in track.settings["warnings"])
