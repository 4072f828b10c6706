"""Synthetic acceleration records built from known elliptical orbits, for the orbit-pipeline tests.

Imported by the tests of this directory as ``synthetic`` (pytest puts the directory on ``sys.path``).

Everything here is analytic: each plane's 1X orbit is given by its ellipse (semi-axes, major-axis angle,
precession, phase), turned into the forward/backward components and the x/y amplitudes, and the
acceleration is the exact second derivative of the displacement, plus what makes a real 3 s record hard:
2X content, a DC offset and a slow drift of the accelerometer, a decaying 1.4 Hz suspension mode, white
noise, the gravity component of the tank's tilt and the multiplexer delay between channels.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bench.records import ChannelInfo, Record, Truth
from bench.units import G_N

FS = 1000.0
DURATION = 3.0
#: plane heights [m] (the paper's L_B = 0.46 m)
Z_BOTTOM, Z_TOP = 0.0, 0.46
#: the issue's noise: 20 micro-g/sqrt(Hz), one-sided white [m/s^2/sqrt(Hz)]
NOISE = 20e-6 * G_N


@dataclass(frozen=True)
class Ellipse1X:
    """A known 1X orbit: semi-axes [m], major-axis angle [deg], precession, phase of R_f [deg]."""

    a: float
    b: float
    angle_deg: float
    forward: bool = True
    phase_deg: float = 0.0

    def components(self) -> tuple[complex, complex]:
        """(R_f, R_b) with |R_f| + |R_b| = a, ||R_f| - |R_b|| = b, arg(R_f R_b) / 2 = angle."""
        big, small = (self.a + self.b) / 2.0, (self.a - self.b) / 2.0
        mf, mb = (big, small) if self.forward else (small, big)
        pf = np.radians(self.phase_deg)
        pb = 2.0 * np.radians(self.angle_deg) - pf
        return complex(mf * np.exp(1j * pf)), complex(mb * np.exp(1j * pb))

    def amplitudes(self) -> tuple[complex, complex]:
        """(C_x, C_y): x = Re(C_x e^{jwt}), y = Re(C_y e^{jwt})."""
        rf, rb = self.components()
        return rf + np.conj(rb), -1j * (rf - np.conj(rb))


@dataclass(frozen=True)
class Synthetic:
    """A synthetic record and the truth it was built from."""

    record: Record
    speed: float
    bottom: Ellipse1X
    top: Ellipse1X
    #: what passes the high-pass: 1X + 2X displacement of the planes at the nominal instants [m],
    #: shape (n_samples, 2 planes, 2 axes)
    passband: np.ndarray

    def phase_deg(self, plane: str) -> float:
        """Phase of the plane's forward 1X component relative to bottom-x's 1X [deg]."""
        cx_bottom = self.bottom.amplitudes()[0]
        rf = (self.bottom if plane == "bottom" else self.top).components()[0]
        return float(np.degrees(np.angle(rf / cx_bottom)))


def _decay(t: np.ndarray, amp: float, f: float, sigma: float, phase: float) -> tuple[np.ndarray, np.ndarray]:
    """Displacement and its exact second derivative of ``amp e^{-sigma t} cos(2 pi f t + phase)``."""
    wd = 2.0 * np.pi * f
    env = amp * np.exp(-sigma * t)
    c, s = np.cos(wd * t + phase), np.sin(wd * t + phase)
    return env * c, env * ((sigma**2 - wd**2) * c + 2.0 * sigma * wd * s)


def make_synthetic(
    speed: float,
    bottom: Ellipse1X,
    top: Ellipse1X,
    *,
    seed: int = 0,
    noise: float = NOISE,
    second: float = 0.08,
    dc: float = 0.05,
    drift: float = 0.02,
    decay: float = 0.5e-3,
    gravity: bool = True,
    delays: tuple[float, ...] = (0.0, 1 / 48e3, 2 / 48e3, 3 / 48e3),
    start_time: float = 0.0,
) -> Synthetic:
    """Build the record: ``second`` = 2X amplitude over 1X, ``dc`` [m/s^2], ``drift`` [m/s^3],
    ``decay`` = amplitude of the 1.4 Hz mode [m], ``noise`` density [m/s^2/sqrt(Hz)]."""
    rng = np.random.default_rng(seed)
    n = round(FS * DURATION)
    t_nom = start_time + np.arange(n) / FS
    w = 2.0 * np.pi * speed
    names = ("bottom-x", "bottom-y", "top-x", "top-y")
    amps = [*bottom.amplitudes(), *top.amplitudes()]
    phases2 = rng.uniform(0, 2 * np.pi, 4)
    phases_d = rng.uniform(0, 2 * np.pi, 4)

    def synchronous(c: int, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """1X + 2X displacement and acceleration of channel c's direction at instants t."""
        c1 = amps[c]
        c2 = second * abs(c1) * np.exp(1j * phases2[c])
        e1, e2 = np.exp(1j * w * t), np.exp(2j * w * t)
        return (c1 * e1 + c2 * e2).real, (-(w**2) * c1 * e1 - 4 * w**2 * c2 * e2).real

    def motion(c: int, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Displacement and acceleration of channel c's direction at instants t."""
        d, a = synchronous(c, t)
        dd, ad = _decay(t - start_time, decay * (1.0 if c < 2 else 1.6), 1.4, 0.4, phases_d[c % 2])
        return d + dd, a + ad

    data = np.empty((n, 4))
    plane_truth = np.zeros((n, 2, 3))
    passband = np.zeros((n, 2, 2))
    sensor_disp = np.zeros((n, 4, 3))
    sensor_acc = np.empty((n, 4))
    for c in range(4):
        t_c = t_nom + delays[c]
        d, a = motion(c, t_c)
        if gravity:  # the sensor's axis tilts by (top - bottom) / L: it reads -g times that
            d_other, _ = motion(c + 2 if c < 2 else c - 2, t_c)
            d_bottom, d_top = (d, d_other) if c < 2 else (d_other, d)
            a = a - G_N * (d_top - d_bottom) / (Z_TOP - Z_BOTTOM)
        sensor_acc[:, c] = a
        sensor_disp[:, c, c % 2] = d
        data[:, c] = a + dc * (1 + c) + drift * (t_c - start_time) ** 2 * (1 - 0.5 * c)
        data[:, c] += noise * np.sqrt(FS / 2.0) * rng.standard_normal(n)
        plane_truth[:, c // 2, c % 2] = motion(c, t_nom)[0]
        passband[:, c // 2, c % 2] = synchronous(c, t_nom)[0]
    positions = [(0.25, 0.0, Z_BOTTOM), (0.0, 0.25, Z_BOTTOM), (0.25, 0.0, Z_TOP), (0.0, 0.25, Z_TOP)]
    axes = [(1.0, 0.0, 0.0), (0.0, 1.0, 0.0)] * 2
    channels = tuple(
        ChannelInfo(name=nm, position=p, axis=ax, delay=dl)
        for nm, p, ax, dl in zip(names, positions, axes, delays, strict=True)
    )
    truth = Truth(
        sensor_displacement=sensor_disp,
        sensor_acceleration=sensor_acc,
        plane_displacement=plane_truth,
        absorber_displacement=np.full((n, 2), np.nan),
    )
    record = Record(
        data=data,
        channels=channels,
        sample_rate=FS,
        source="simulation",
        start_time=start_time,
        metadata={"created_by": "tests/signal/conftest.py"},
        truth=truth,
    )
    return Synthetic(record=record, speed=speed, bottom=bottom, top=top, passband=passband)


#: the issue's cases: off-grid speeds (not a whole number of revolutions in 3 s), with known whirl modes
CASES: dict[str, tuple[float, Ellipse1X, Ellipse1X, str]] = {
    "inverse-cone 12.9 Hz": (
        12.9,
        Ellipse1X(a=1.0e-3, b=0.6e-3, angle_deg=30.0, phase_deg=20.0),
        Ellipse1X(a=1.8e-3, b=1.1e-3, angle_deg=40.0, phase_deg=35.0),
        "inverse-cone",
    ),
    "upside-cone 13.1 Hz": (
        13.1,
        Ellipse1X(a=1.5e-3, b=0.7e-3, angle_deg=100.0, phase_deg=-60.0),
        Ellipse1X(a=0.6e-3, b=0.25e-3, angle_deg=120.0, phase_deg=-40.0),
        "upside-cone",
    ),
    "bi-conical 13.1 Hz, reverse top": (
        13.1,
        Ellipse1X(a=1.2e-3, b=0.5e-3, angle_deg=10.0, phase_deg=80.0),
        Ellipse1X(a=0.9e-3, b=0.3e-3, angle_deg=150.0, forward=False, phase_deg=-95.0),
        "bi-conical",
    ),
    "cylindrical 12.9 Hz": (
        12.9,
        Ellipse1X(a=1.0e-3, b=0.8e-3, angle_deg=60.0, phase_deg=5.0),
        Ellipse1X(a=1.02e-3, b=0.81e-3, angle_deg=62.0, phase_deg=8.0),
        "cylindrical",
    ),
}
