"""Analog responses shared by the simulated chain (:mod:`bench.daq`) and its correction (:mod:`bench.signal`).

The anti-alias filter ahead of the DAQ and the AC coupling of an IEPE accelerometer are linear analog
systems; this module gives their exact complex frequency responses ``H(f)``, so that the simulator applies
them and the orbit pipeline can undo them from the same description stored in a record's metadata
(``metadata["daq"]["filter"]``, ``metadata["daq"]["iepe_tau_s"]``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal, get_args

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bench.errors import ParameterError

__all__ = ["FILTER_KINDS", "AntiAliasFilter", "FilterKind", "ac_coupling_response"]

FilterKind = Literal["butterworth", "bessel", "elliptic", "none"]
FILTER_KINDS: tuple[str, ...] = get_args(FilterKind)


@dataclass(frozen=True)
class AntiAliasFilter:
    """External analog low-pass ahead of the DAQ (the paper's 300 Hz filter)."""

    kind: FilterKind = "butterworth"
    #: number of poles
    order: int = 8
    #: cut-off frequency [Hz] (-3 dB for Butterworth and magnitude-normalized Bessel; passband edge
    #: for elliptic, 0.1 dB ripple, 80 dB stop band)
    cutoff: float = 300.0

    def __post_init__(self) -> None:
        if self.kind not in FILTER_KINDS:
            raise ParameterError(f"filter kind must be one of {', '.join(FILTER_KINDS)}; got {self.kind!r}")
        if self.kind != "none" and not (1 <= self.order <= 16):
            raise ParameterError(f"filter order must be 1 to 16, got {self.order}")
        if not (np.isfinite(self.cutoff) and self.cutoff > 0):
            raise ParameterError(f"filter cut-off must be > 0 Hz, got {self.cutoff}")

    @classmethod
    def parse(cls, text: str) -> AntiAliasFilter:
        """``"butterworth:8:300Hz"``, ``"bessel:4:300"``, ``"elliptic:8:300Hz"`` or ``"none"``."""
        from bench.units import parse_quantity

        if text.strip() == "none":
            return cls(kind="none")
        parts = text.split(":")
        if len(parts) != 3:
            raise ParameterError(
                f"cannot parse filter {text!r}: expected KIND:ORDER:CUTOFF, e.g. butterworth:8:300Hz"
            )
        try:
            order = int(parts[1])
        except ValueError:
            raise ParameterError(f"cannot parse filter {text!r}: ORDER must be an integer") from None
        return cls(kind=parts[0].strip(), order=order, cutoff=parse_quantity(parts[2], "frequency"))  # type: ignore[arg-type]

    def zpk(self) -> tuple[NDArray, NDArray, float]:
        """Analog zeros, poles [rad/s] and gain of the filter.

        Butterworth from its closed form ``p_k = w_c exp(j pi (2k + n - 1) / (2n))``, ``k = 1..n``, gain
        ``w_c^n`` (so ``bench record`` does not import scipy.signal); the others from scipy.signal.
        """
        wc = 2.0 * np.pi * self.cutoff
        if self.kind == "none":
            return np.array([]), np.array([]), 1.0
        if self.kind == "butterworth":
            k = np.arange(1, self.order + 1)
            poles = wc * np.exp(1j * np.pi * (2 * k + self.order - 1) / (2 * self.order))
            return np.array([]), poles, float(wc**self.order)
        import scipy.signal

        if self.kind == "bessel":
            z, p, g = scipy.signal.bessel(self.order, wc, analog=True, output="zpk", norm="mag")
        else:
            z, p, g = scipy.signal.ellip(self.order, 0.1, 80.0, wc, analog=True, output="zpk")
        return z, p, float(g)

    def response(self, f: ArrayLike) -> NDArray:
        """Complex frequency response at ``f`` [Hz]: ``k prod(s - z) / prod(s - p)``, ``s = j 2 pi f``."""
        f = np.asarray(f, dtype=float)
        if self.kind == "none":
            return np.ones(f.shape, dtype=complex)
        z, p, k = self.zpk()
        s = 2j * np.pi * f[..., None]
        num = np.prod(s - z, axis=-1) if len(z) else np.ones(f.shape, dtype=complex)
        return np.asarray(k * num / np.prod(s - p, axis=-1))

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe description."""
        return {"kind": self.kind, "order": self.order, "cutoff_hz": self.cutoff}


def ac_coupling_response(f: ArrayLike, tau: float) -> NDArray:
    """First-order high-pass of the IEPE discharge time constant ``tau`` [s]: ``j w tau / (1 + j w tau)``.

    ``tau = 0`` means DC coupled (response 1). A 1 s constant puts the -3 dB point at 0.16 Hz and leads
    by 0.70 deg at 13 Hz.
    """
    f = np.asarray(f, dtype=float)
    if tau == 0:
        return np.ones(f.shape, dtype=complex)
    jwt = 2j * np.pi * f * tau
    return jwt / (1.0 + jwt)
