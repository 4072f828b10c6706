"""Whether a record's orbits can be trusted: a clear 1X, the speed where the spectrum puts it, a high-pass
that leaves the 1X alone.

:func:`orbit_checks` looks at the result of :func:`bench.signal.pipeline.record_orbits` and its record
and returns one sentence per doubt: a 1X semi-major hardly above its standard error (no clear 1X: the
speed was found in the noise, the whirl mode means nothing), an estimated speed far from the spin stored
in the record (:attr:`bench.records.Record.spin_hz`), a given ``--speed`` off the spectral peak, and an
Smax(pk) below the 1X semi-major (a high-pass close to the 1X attenuates the direct orbit).
:func:`check_clear_one_times` refuses orbits without a clear 1X at all. Like the rest of
:mod:`bench.signal`, it knows nothing of the model.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Final

import numpy as np

from bench.errors import InputFormatError
from bench.signal.speed import DEFAULT_BAND, fft_peak

if TYPE_CHECKING:
    from bench.records import Record
    from bench.signal.orbits import Orbits

__all__ = ["CLEAR_1X", "NO_1X", "check_clear_one_times", "one_times_snr", "orbit_checks"]

#: 1X semi-major in standard errors below which the 1X is not clear (warned) [-]; a 3 s record of the
#: paper's machine has about 10^5, noise alone a few
CLEAR_1X: Final = 20.0
#: ... and below which there is no 1X at all in any plane (refused when the speed was estimated) [-]
NO_1X: Final = 5.0
#: relative distance between two speeds that is worth a word [-]
SPEED_TOLERANCE: Final = 0.01
#: Smax(pk) may fall below the 1X semi-major by this fraction before it is a high-pass artefact [-]
SMAX_TOLERANCE: Final = 0.02


def one_times_snr(orbits: Orbits) -> dict[str, float]:
    """Each plane's 1X semi-major divided by its standard error [-] (inf without standard errors).

    Parameters
    ----------
    orbits : Orbits
        From :func:`~bench.signal.pipeline.record_orbits`.

    Returns
    -------
    dict of str to float
        Plane name -> semi-major / its standard error.
    """
    out = {}
    for name, plane in orbits.planes.items():
        se = plane.semi_axes_stderr
        out[name] = float("inf") if se is None or se[0] == 0 else plane.semi_major / se[0]
    return out


def check_clear_one_times(
    orbits: Orbits, source: str, *, spin_hz: float | None = None, speed_hint: bool = True
) -> None:
    """Refuse orbits without a 1X in any plane (every semi-major within :data:`NO_1X` standard errors).

    Parameters
    ----------
    orbits : Orbits
        From :func:`~bench.signal.pipeline.record_orbits`.
    source : str
        Name of the input, for the message.
    spin_hz : float, optional
        The spin stored in the record [Hz], named in the message when known.
    speed_hint : bool, optional
        End the message with the hint to give ``--speed`` (for a command that has the option).

    Raises
    ------
    InputFormatError
        If no plane's 1X semi-major reaches :data:`NO_1X` standard errors.
    """
    snr = one_times_snr(orbits)
    if snr and max(snr.values()) < NO_1X:
        best = max(snr.values())
        stored = "" if spin_hz is None else f" (the record's spin is {spin_hz:.3g} Hz)"
        raise InputFormatError(
            f"{source}: no clear 1X: the strongest line, at {orbits.speed_hz:.3f} Hz{stored}, has a 1X of "
            f"{best:.1f} standard errors (fewer than {NO_1X:g}), which is noise; is the record long enough "
            "for a few revolutions?" + (" give --speed if you know the running speed" if speed_hint else "")
        )


#: mains frequencies [Hz] and how near a 1X must be to be suspected of being a hum [Hz]
MAINS_HZ = (50.0, 60.0, 100.0)
MAINS_WIDTH_HZ = 0.5
#: a sample this many standard deviations from its channel's mean is a spike [-] (a sinusoid reaches
#: 1.4, Gaussian noise over a million samples about 5)
SPIKE_SIGMAS = 10.0


def orbit_checks(orbits: Orbits, record: Record, *, speed_given: bool) -> list[str]:
    """The doubts about a record's orbits, one sentence each (empty when there are none).

    Parameters
    ----------
    orbits : Orbits
        From :func:`~bench.signal.pipeline.record_orbits` on ``record``.
    record : Record
        The record; its stored spin (:attr:`~bench.records.Record.spin_hz`, when known) checks the speed.
    speed_given : bool
        Whether the 1X frequency was given (``--speed``) rather than estimated.

    Returns
    -------
    list of str
        Weak 1X (below :data:`CLEAR_1X` standard errors), speed off the stored spin or, when given, off the
        spectral peak (by more than :data:`SPEED_TOLERANCE` and a frequency bin), Smax(pk) below the 1X
        semi-major (a high-pass too close to the 1X).
    """
    warnings = []
    f1 = orbits.speed_hz
    resolution = record.sample_rate / max(record.n_samples, 1)
    snr = one_times_snr(orbits)
    weak = {name: value for name, value in snr.items() if value < CLEAR_1X}
    if weak and len(weak) == len(snr):
        listed = ", ".join(f"{name} {value:.1f}" for name, value in weak.items())
        warnings.append(
            f"no clear 1X at {f1:.3f} Hz: the 1X semi-major is only {listed} standard errors (fewer than "
            f"{CLEAR_1X:g}); the orbits and the whirl mode may be noise"
        )

    def off(a: float, b: float) -> bool:
        return abs(a - b) > max(SPEED_TOLERANCE * b, resolution)

    spin = record.spin_hz
    if spin is not None and off(f1, spin):
        how = "given" if speed_given else "estimated"
        warnings.append(
            f"the {how} speed {f1:.3f} Hz differs from the spin stored in the record, {spin:.3f} Hz"
        )
    if speed_given:
        names = [channel.name for channel in record.channels]
        columns = [names.index(name) for name in orbits.settings.get("channels", []) if name in names]
        data = record.data[:, columns] if columns else record.data
        band = tuple(orbits.settings.get("speed", {}).get("band_hz", DEFAULT_BAND))
        peak = fft_peak(data, record.sample_rate, (float(band[0]), float(band[1])))
        if off(f1, peak):
            warnings.append(
                f"the given speed {f1:.3f} Hz is off the spectral peak at {peak:.3f} Hz: the 1X is fitted at "
                "the wrong frequency and underestimated; check --speed or leave it out"
            )
    mains = next((m for m in MAINS_HZ if abs(f1 - m) <= MAINS_WIDTH_HZ), None)
    if not speed_given and mains is not None and (spin is None or off(f1, spin)):
        warnings.append(
            f"the 1X was found at {f1:.3f} Hz, the mains frequency ({mains:g} Hz): a hum may have been taken "
            "for the spin; check the wiring, or give the spin (--speed)"
        )
    warnings += spike_warnings(record)
    highpass = float(orbits.settings.get("highpass_hz", np.nan))
    for name, plane in orbits.planes.items():
        if plane.smax < (1.0 - SMAX_TOLERANCE) * plane.semi_major:
            warnings.append(
                f"{name} plane: Smax(pk) {1e3 * plane.smax:.4f} mm is below the 1X semi-major "
                f"{1e3 * plane.semi_major:.4f} mm: the high-pass at {highpass:.3g} Hz is too close to the 1X "
                f"({f1:.3g} Hz) and attenuates the direct orbit; lower --highpass (default 1X / 5)"
            )
    return warnings


def spike_warnings(record: Record) -> list[str]:
    """A warning per channel of ``record`` holding samples beyond :data:`SPIKE_SIGMAS` standard deviations
    of its own (a single-sample spike: a connector, an impact): they weigh on the 1X's least squares."""
    out = []
    for k, ch in enumerate(record.channels):
        x = record.data[:, k]
        finite = x[np.isfinite(x)]
        if finite.size < 100:
            continue
        dev = np.abs(finite - finite.mean())
        sigma = float(finite.std())
        far = np.flatnonzero(dev > SPIKE_SIGMAS * sigma) if sigma > 0 else np.zeros(0, dtype=int)
        if far.size and far.size <= 0.001 * finite.size + 1:
            many = "s" if far.size != 1 else ""
            out.append(
                f"channel {ch.name!r}: {far.size} sample{many} beyond {SPIKE_SIGMAS:g} standard deviations "
                f"(a spike?), the first at {far[0] / record.sample_rate:g} s: they weigh on the 1X; check "
                "the channel"
            )
    return out
