"""The largest excursion of each plane during a speed change: the direct orbit of a whole record.

A run-up passes the suspension resonance (1.4 Hz) within a few revolutions of the start: there the motion
is the 1X and the free vibration of the suspension mode together, which no window of a revolution or more
separates, so the order-tracked 1X (:mod:`bench.signal.track`) misses the peak. What the clearance to the
cabinet depends on is the whole motion of the plane centre. :func:`direct_orbits` gets it as the orbit
pipeline gets the direct orbit of a steady record: the calibrated acceleration double-integrated by the
frequency route (:func:`bench.signal.displacement.displacement`: the analog chain and the channels'
delays undone, the gravity tilt removed), but with a zero-phase Butterworth high-pass below the
suspension mode (:data:`PASSAGE_HIGHPASS_HZ`, order :data:`PASSAGE_ORDER`) instead of one tied to the 1X,
and no taper. The high-pass makes the double integration stable; below its corner the motion is lost,
which is why the corner sits under the lowest mode (the tilt's gravity term, ``sqrt(g/L)``, 0.73 Hz on
the paper's machine, is left to the spectrum's own correction).

Trusted samples: the high-pass's edge transient lasts about two corner periods at each end of the
record (:data:`EDGE_PERIODS`, 4 s at 0.5 Hz), except at an end where the machine is at rest (a run-up's
start, a coast-down's end: the acceleration there is below :data:`QUIET_FRACTION` of the record's
largest 1 s rms), where the signal starts from zero and nothing is cut. The peak is searched on the
trusted samples only; a record shorter than its cuts has none, and no peak (``bench track`` warns).

Accuracy (``tests/signal/test_passage.py``): the paper machine, mistuned at 250 g, 0 -> 13 Hz in 10 s
through the virtual bench (10 ug/sqrt(Hz)): the peak radius of both planes within 3 % of the model's
(measured: 0.5 % bottom, 0.3 % top); a 5 -> 15 Hz chirp of known forward and backward laws: within 1 %
of ``|R_f| + |R_b|`` on the trusted samples.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bench.signal.displacement import ChainCorrection, displacement
from bench.signal.planes import PlaneSelection

__all__ = [
    "EDGE_PERIODS",
    "PASSAGE_HIGHPASS_HZ",
    "PASSAGE_ORDER",
    "QUIET_FRACTION",
    "DirectOrbits",
    "PassagePeak",
    "direct_orbits",
]

#: corner of the zero-phase high-pass of the passage's double integration [Hz]: below the paper
#: machine's 1.36 Hz suspension mode (at 0.8 Hz the peak was already 1.7 % low, at 1 Hz 8 %)
PASSAGE_HIGHPASS_HZ = 0.5
#: its Butterworth order [-] (order 2 at 0.5 Hz: 2.5 % low)
PASSAGE_ORDER = 4
#: an end of the record whose 1 s acceleration rms is below this fraction of the largest is at rest [-]
QUIET_FRACTION = 0.02
#: corner periods cut at an end where the machine moves [-]: the zero-phase high-pass (its magnitude
#: cubed: acceleration, velocity and displacement) rings that long after a cut signal; on a chirp that
#: starts and stops at full amplitude the radius is 8 % high one period from the edge, 0.5 % two periods
EDGE_PERIODS = 2.0


@dataclass(frozen=True)
class PassagePeak:
    """The largest distance of a plane centre from its mean position, and where it occurs."""

    #: [m]
    radius: float
    #: record time [s]
    time: float
    #: speed there [Hz]; None where the speed is not tracked (before the first tracked instant)
    speed_hz: float | None

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe dict in mm, s and Hz."""
        return {"radius_mm": 1e3 * self.radius, "time_s": self.time, "speed_hz": self.speed_hz}


@dataclass(frozen=True)
class DirectOrbits:
    """The displacement of every plane channel over a record, and the samples it can be trusted on."""

    #: record time [s], shape (n,)
    time: NDArray = field(repr=False)
    #: displacement [m], shape (n, 2 n_planes), columns x, y of each plane
    displacement: NDArray = field(repr=False)
    #: plane names, in column order
    planes: tuple[str, ...]
    #: the samples outside the high-pass's edge transients
    trusted: slice
    #: corner [Hz] and order [-] of the high-pass
    highpass_hz: float
    order: int

    def radius(self, plane: str) -> NDArray:
        """Distance of the plane centre from its mean position [m], shape (n,).

        Parameters
        ----------
        plane : str
            ``bottom`` or ``top``.
        """
        k = self.planes.index(plane)
        return np.asarray(np.hypot(self.displacement[:, 2 * k], self.displacement[:, 2 * k + 1]))

    def peaks(self, sample_speed_hz: NDArray) -> Mapping[str, PassagePeak]:
        """Each plane's largest radius on the trusted samples.

        Parameters
        ----------
        sample_speed_hz : numpy.ndarray, shape (n,)
            Speed at every sample [Hz], NaN where unknown.
        """
        out = {}
        lo = self.trusted.start or 0
        for plane in self.planes:
            r = self.radius(plane)[self.trusted]
            if r.size == 0:
                continue
            i = lo + int(np.argmax(r))
            f = float(sample_speed_hz[i])
            out[plane] = PassagePeak(float(r[i - lo]), float(self.time[i]), f if np.isfinite(f) else None)
        return out


def _at_rest(acc: NDArray, sample_rate: float) -> tuple[bool, bool]:
    """Whether the record starts and ends with the machine at rest (1 s acceleration rms, all channels)."""
    block = max(1, round(sample_rate))
    n = acc.shape[0] // block
    if n < 3:
        return False, False
    rms = np.sqrt(np.mean(acc[: n * block].reshape(n, block, -1) ** 2, axis=(1, 2)))
    tail = np.sqrt(np.mean(acc[-block:] ** 2))
    top = max(float(rms.max()), float(tail))
    return bool(rms[0] <= QUIET_FRACTION * top), bool(tail <= QUIET_FRACTION * top)


def direct_orbits(
    acc: NDArray,
    time: NDArray,
    sample_rate: float,
    selection: PlaneSelection,
    *,
    correction: ChainCorrection,
    tilt_spacing: float | None,
    highpass: float = PASSAGE_HIGHPASS_HZ,
    order: int = PASSAGE_ORDER,
) -> DirectOrbits:
    """The direct orbit of every plane over a whole record whose speed changes.

    Parameters
    ----------
    acc : numpy.ndarray, shape (n_samples, 2 n_planes)
        Calibrated acceleration [m/s^2] (:func:`bench.signal.planes.calibrated_acceleration`).
    time : numpy.ndarray, shape (n_samples,)
        Record time of the samples [s].
    sample_rate : float
        [Hz].
    selection : PlaneSelection
        The planes, in the columns' order.
    correction : ChainCorrection
        The analog chain and channel delays to undo (:func:`bench.signal.displacement.chain_correction`).
    tilt_spacing : float or None
        Height of the top plane above the bottom one [m]; None skips the tilt correction.
    highpass : float, optional
        Corner of the zero-phase high-pass [Hz], below the lowest mode passed.
    order : int, optional
        Its Butterworth order [-].

    Returns
    -------
    DirectOrbits
    """
    disp = displacement(
        acc,
        sample_rate,
        method="frequency",
        highpass=highpass,
        order=order,
        taper=0.0,
        correction=correction,
        tilt_spacing=tilt_spacing,
    )
    n = acc.shape[0]
    edge = int(np.ceil(EDGE_PERIODS * sample_rate / highpass))
    quiet_start, quiet_end = _at_rest(acc, sample_rate)
    lo, hi = (0 if quiet_start else edge), (n if quiet_end else n - edge)
    trusted = slice(lo, hi) if hi > lo else slice(0, 0)  # shorter than its cuts: nothing is trusted
    return DirectOrbits(
        time=time,
        displacement=disp,
        planes=tuple(selection.planes),
        trusted=trusted,
        highpass_hz=float(highpass),
        order=int(order),
    )
