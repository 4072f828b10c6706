"""``bench track`` with a tachometer (keyphasor) channel: edges, speed, absolute phase, bad pulses."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from bench.errors import InputFormatError
from bench.records import ChannelInfo, Record
from bench.signal.tachometer import pulse_edges, tachometer_speed
from bench.signal.track import track_record
from tests.signal.test_track import FS, chirp_record


def keyphasor(
    theta: np.ndarray, sample_rate: float = FS, rise: float = 3.0, swing: float = 5.0
) -> np.ndarray:
    """A TTL-like pulse per revolution, high for its first 0.1 revolution, its rising edge crossing the
    mid-level exactly at ``theta = 2 pi k``; the edges ramp over ``rise`` samples (a filtered step)."""
    ph = (np.mod(theta + np.pi, 2 * np.pi) - np.pi) / (2 * np.pi)  # -1/2 .. 1/2 revolution, 0 at the edge
    f = np.maximum(np.gradient(theta, 1.0 / sample_rate) / (2 * np.pi), 1e-6)
    r = f * rise / sample_rate  # the ramp in revolutions
    up = np.clip(0.5 + ph / r, 0.0, 1.0)
    down = np.clip(0.5 + (0.1 - ph) / r, 0.0, 1.0)
    return swing * np.minimum(up, down)


def with_tachometer(record: Record, pulses: np.ndarray) -> Record:
    """``record`` with a ``tachometer`` channel of ``pulses`` [V] appended."""
    return Record(
        data=np.column_stack([record.data, pulses]),
        channels=(*record.channels, ChannelInfo(name="tachometer", unit="V")),
        sample_rate=record.sample_rate,
        source=record.source,
        chain=record.chain,
        geometry=record.geometry,
        unbalance=record.unbalance,
        start_time=record.start_time,
    )


def chirp_theta(t: np.ndarray) -> np.ndarray:
    """The shaft angle of ``chirp_record()`` (5 Hz + 0.5 Hz/s) [rad]."""
    return 2 * np.pi * (5.0 * t + 0.25 * t**2)


def test_edges_are_found_between_samples() -> None:
    t = np.arange(20_000) / FS
    theta = 2 * np.pi * (3.3 * t + 0.1 * t**2)
    rng = np.random.default_rng(4)
    pulses = keyphasor(theta) + 0.05 * rng.standard_normal(t.size)  # 1 % noise: hysteresis holds
    edges = pulse_edges(pulses, FS)
    k = np.arange(1, edges.size + 1)  # the edge at t = 0 has no low before it
    truth = (-3.3 + np.sqrt(3.3**2 + 0.4 * k)) / 0.2  # theta(t) = 2 pi k
    assert edges.size == int(theta[-1] / (2 * np.pi))
    # the noise moves a 3-sample ramp by 0.03 sample rms: within 0.15 sample, and exact without noise
    np.testing.assert_allclose(edges, truth, atol=0.15 / FS)
    np.testing.assert_allclose(pulse_edges(keyphasor(theta), FS), truth, atol=1e-6 / FS)


def test_chirp_with_a_tachometer_gives_speed_amplitude_and_absolute_phase() -> None:
    record, laws = chirp_record()
    track = track_record(with_tachometer(record, keyphasor(chirp_theta(record.time))))
    assert track.settings["phase_reference"].startswith("keyphasor")
    t = track.time
    inner = (t > 2.0) & (t < 18.0)
    np.testing.assert_allclose(track.speed_hz[inner], 5.0 + 0.5 * t[inner], rtol=1e-6)
    for plane, (rf0, rb0, slope) in laws.items():
        p = track.planes[plane]
        major = (abs(rf0) + abs(rb0)) * (1 + slope * t)
        np.testing.assert_allclose(p.semi_major[inner], major[inner], rtol=2e-4)
        # absolute: the forward 1X's angle at the keyphasor edge is the law's
        np.testing.assert_allclose(p.phase_deg[inner], np.degrees(np.angle(rf0)), atol=0.1)
    assert track.speed.speed_stderr_hz.max() < 1e-3


def test_hard_step_pulses_still_track_within_half_a_percent() -> None:
    """Edges that are steps between two samples: half a sample of quantization, smoothed."""
    record, laws = chirp_record()
    steps = 5.0 * (np.mod(chirp_theta(record.time), 2 * np.pi) < 0.2 * np.pi)
    track = track_record(with_tachometer(record, steps))
    inner = (track.time > 2.0) & (track.time < 18.0)
    for plane, (rf0, rb0, slope) in laws.items():
        major = (abs(rf0) + abs(rb0)) * (1 + slope * track.time)
        np.testing.assert_allclose(track.planes[plane].semi_major[inner], major[inner], rtol=5e-3)
    err = track.speed_hz[inner] / (5.0 + 0.5 * track.time[inner]) - 1.0
    assert np.max(np.abs(err)) < 5e-3
    assert np.median(track.speed.speed_stderr_hz) > 1e-4  # the jitter is seen


def test_short_windows_with_a_tachometer() -> None:
    """One revolution per window is allowed with a keyphasor (refused without)."""
    record, laws = chirp_record()
    track = track_record(with_tachometer(record, keyphasor(chirp_theta(record.time))), revolutions=1)
    inner = (track.time > 2.0) & (track.time < 18.0)
    rf0, rb0, slope = laws["top"]
    major = (abs(rf0) + abs(rb0)) * (1 + slope * track.time)
    np.testing.assert_allclose(track.planes["top"].semi_major[inner], major[inner], rtol=2e-3)
    with pytest.raises(Exception, match="revolutions must be >= 2 without a tachometer"):
        track_record(record, revolutions=1)


@pytest.mark.parametrize(
    ("pulses", "count"),
    [(np.zeros(8000), "0 pulses"), (np.where(np.arange(8000) % 3000 < 100, 5.0, 0.0), "2 pulses")],
)
def test_a_tachometer_without_pulses_is_refused(pulses: np.ndarray, count: str) -> None:
    record, _ = chirp_record(duration=8.0)
    with pytest.raises(InputFormatError, match=count):
        track_record(with_tachometer(record, pulses))
    with pytest.raises(InputFormatError, match="at least 4"):
        tachometer_speed(pulses, FS)
    assert track_record(with_tachometer(record, pulses), tachometer=False).time.size > 0


def test_the_cli_refuses_a_silent_tachometer(bench, tmp_path: Path) -> None:
    from bench.records import write_record

    record, _ = chirp_record(duration=8.0)
    path = tmp_path / "silent.h5"
    write_record(with_tachometer(record, np.full(record.n_samples, 0.2)), path)
    bench.assert_error(bench("track", str(path)), "tachometer channel has 0 pulses")


def test_the_channel_map_names_a_tachometer(tmp_path: Path) -> None:
    from bench.replay.channelmap import load_channel_map

    path = tmp_path / "map.toml"
    path.write_text('[channels."Dev1/ai4"]\nsensor = "tachometer"\nunit = "V"\n', encoding="utf-8")
    (spec,) = load_channel_map(path).channels
    assert spec.sensor == "tachometer"


def test_windows_stepped_by_a_fraction_of_a_revolution() -> None:
    """step = 1/4: four instants per revolution, as accurate as one per revolution."""
    record, laws = chirp_record()
    tacho = with_tachometer(record, keyphasor(chirp_theta(record.time)))
    whole, quarter = track_record(tacho, revolutions=2), track_record(tacho, revolutions=2, step=0.25)
    assert 3.8 < quarter.time.size / whole.time.size < 4.2
    inner = (quarter.time > 2.0) & (quarter.time < 18.0)
    rf0, rb0, slope = laws["bottom"]
    major = (abs(rf0) + abs(rb0)) * (1 + slope * quarter.time)
    np.testing.assert_allclose(quarter.planes["bottom"].semi_major[inner], major[inner], rtol=2e-4)
    with pytest.raises(Exception, match="step must be"):
        track_record(tacho, step=0.3)


def _faulty(kind: str, theta: np.ndarray) -> np.ndarray:
    pulses = keyphasor(theta)
    rev = np.floor(theta / (2 * np.pi))
    frac = theta / (2 * np.pi) - rev
    if kind == "missing":
        pulses[rev == 30] = 0.0
    elif kind == "double":
        pulses[(rev == 30) & (frac > 0.5) & (frac < 0.6)] = 5.0
    elif kind == "nan":
        pulses[4000] = np.nan
    return pulses


@pytest.mark.parametrize(
    ("kind", "needle"),
    [("missing", r"1\.9\d times the one before"), ("double", "missing or an extra pulse"), ("nan", "1 NaN")],
)
def test_a_missing_an_extra_or_a_nan_pulse_is_refused(kind: str, needle: str) -> None:
    """A missing pulse made one revolution twice as long (the speed halved there, 2 Hz off), an extra
    one split it (13.7 Hz on a 13 Hz run), both silently; NaN was counted as "0 pulses"."""
    record, _ = chirp_record(duration=8.0)
    faulty = with_tachometer(record, _faulty(kind, chirp_theta(record.time)))
    with pytest.raises(InputFormatError, match=needle):
        track_record(faulty)
    assert track_record(faulty, tachometer=False).time.size > 0


def test_a_run_from_rest_and_a_coast_to_rest_pass_the_interval_check() -> None:
    """The first revolutions from rest (and the last ones into rest) are long: not a missing pulse."""
    t = np.arange(0, 10.0, 1 / FS)
    for theta in (2 * np.pi * 0.65 * t**2, 2 * np.pi * 0.65 * (100.0 - (10.0 - t) ** 2)):
        assert tachometer_speed(keyphasor(theta), FS).speed_hz.size > 20


def test_too_many_revolutions_with_a_tachometer_names_the_input() -> None:
    record, _ = chirp_record(duration=8.0)
    keyed = with_tachometer(record, keyphasor(chirp_theta(record.time)))
    with pytest.raises(InputFormatError, match=r"^run\.h5: the record is too short to track"):
        track_record(keyed, revolutions=1000, source="run.h5")


@pytest.mark.parametrize("offset", [0.0, 0.9])  # the first edge 1 revolution or 0.1 revolution in
def test_hard_step_pulses_from_rest_keep_the_first_revolutions(offset: float) -> None:
    """From rest at 1.3 Hz/s with pulses that are steps between samples (smoothed edges): the speed of
    the revolutions from the 4th on within 0.5 %; smoothing the times against the count (t ~ sqrt(k)
    there) put them 1.5 % (TTL) to 7 % (negative pulses) off at bench track's first instant."""
    t = np.arange(0, 12.0, 1 / FS)
    turns = 0.65 * t**2 + offset
    pulses = np.where(turns - np.floor(turns) < 0.1, 5.0, 0.0)
    speed = tachometer_speed(pulses, FS)
    truth = 1.3 * speed.time
    np.testing.assert_allclose(speed.speed_hz[3:], truth[3:], rtol=5e-3)


@pytest.mark.parametrize("width", [0.005, 0.003])  # 1 and 0.6 ms pulses at 5 Hz: 0.7 % / 0.3 % duty
@pytest.mark.parametrize("negative", [False, True])
def test_short_pulses_are_found(width: float, negative: bool) -> None:
    """Pulses filling less than 1 % of the samples hid above the 99th percentile: "0 pulses"."""
    t = np.arange(0, 10.0, 1 / FS)
    turns = 5.0 * t
    pulses = np.where(turns - np.floor(turns) < width, 5.0, 0.0)
    edges = pulse_edges(5.0 - pulses if negative else pulses, FS)
    assert edges.size in (49, 50)
    np.testing.assert_allclose(np.diff(edges), 0.2, atol=2e-3)


def test_a_glitch_does_not_set_the_pulse_levels() -> None:
    """One 50 V spike among 0/5 V pulses: the levels stay 0 and 5 V (all 49 edges found)."""
    t = np.arange(0, 10.0, 1 / FS)
    turns = 5.0 * t
    pulses = np.where(turns - np.floor(turns) < 0.1, 5.0, 0.0)
    pulses[5000] = 50.0
    assert pulse_edges(pulses, FS).size in (49, 50)


def _with_marks(record: Record, marks: int, declared: int | None) -> Record:
    """``record`` with a keyphasor of ``marks`` pulses a revolution, the map declaring ``declared``."""
    theta = chirp_theta(record.time)
    rec = with_tachometer(record, keyphasor(marks * theta))
    if declared is None:
        return rec
    tacho = replace(rec.channels[-1], extra={"pulses_per_rev": declared})
    return replace(rec, channels=(*rec.channels[:-1], tacho))


@pytest.mark.parametrize(("marks", "declared", "factor"), [(2, None, 2.0), (3, None, 3.0), (1, 2, 0.5)])
def test_a_wrong_pulse_count_is_warned_about(marks: int, declared: int | None, factor: float) -> None:
    """Two marks on the shaft read as one double the speed: the vibration's 1X then sits at order 1/2
    of the pulse train, which the track says (it used to pass without a word)."""
    record, _ = chirp_record()
    track = track_record(_with_marks(record, marks, declared))
    t = track.time
    inner = (t > 2.0) & (t < 18.0)
    np.testing.assert_allclose(track.speed_hz[inner], factor * (5.0 + 0.5 * t[inner]), rtol=1e-3)
    said = [w for w in track.settings["warnings"] if "pulses a revolution" in w]
    assert len(said) == 1, track.settings["warnings"]
    expected = marks if declared is None else 1
    assert f"set pulses_per_rev = {expected}" in said[0]


@pytest.mark.parametrize("marks", [1, 2, 3])
def test_a_declared_pulse_count_gives_the_shaft_speed(marks: int) -> None:
    record, _ = chirp_record()
    track = track_record(_with_marks(record, marks, marks if marks > 1 else None))
    t = track.time
    inner = (t > 2.0) & (t < 18.0)
    np.testing.assert_allclose(track.speed_hz[inner], 5.0 + 0.5 * t[inner], rtol=1e-5)
    assert not [w for w in track.settings["warnings"] if "pulses a revolution" in w]


def test_a_pulse_count_that_is_not_a_positive_integer_is_refused() -> None:
    record, _ = chirp_record()
    with pytest.raises(InputFormatError, match="pulses_per_rev must be an integer >= 1"):
        track_record(_with_marks(record, 1, 0))


def test_the_channel_map_declares_the_pulses_per_revolution(tmp_path: Path) -> None:
    """``pulses_per_rev = 2`` for the tachometer in the map reaches the track through the import."""
    from bench.export.writers import export_record
    from bench.replay import import_file

    record, _ = chirp_record()
    rec = with_tachometer(record, keyphasor(2 * chirp_theta(record.time)))
    path = export_record(rec, tmp_path / "two.csv", fmt="csv")
    names = [c.name for c in rec.channels]
    table = "".join(f'[channels."{n}"]\nsensor = "{n}"\nunit = "m/s^2"\n' for n in names[:-1])
    cmap = tmp_path / "map.toml"
    cmap.write_text(table + '[channels."tachometer"]\nsensor = "tachometer"\npulses_per_rev = 2\n')
    track = track_record(import_file(path, channel_map=cmap))
    inner = (track.time > 2.0) & (track.time < 18.0)
    np.testing.assert_allclose(track.speed_hz[inner], 5.0 + 0.5 * track.time[inner], rtol=1e-4)
    assert not [w for w in track.settings["warnings"] if "pulses a revolution" in w]


@pytest.mark.parametrize(
    ("table", "needle"),
    [
        (
            '[channels."a"]\nsensor = "top-x"\nunit = "g"\npulses_per_rev = 2\n',
            "pulses_per_rev is for the tachometer",
        ),
        ('[channels."a"]\nsensor = "tachometer"\npulses_per_rev = 0\n', "an integer >= 1"),
        ('[channels."a"]\nsensor = "tachometer"\npulses_per_rev = 1.5\n', "an integer >= 1"),
    ],
)
def test_a_bad_pulses_per_rev_in_the_map_is_one_line(tmp_path: Path, table: str, needle: str) -> None:
    from bench.replay import load_channel_map

    path = tmp_path / "map.toml"
    path.write_text(table)
    with pytest.raises(InputFormatError, match=needle):
        load_channel_map(path)
