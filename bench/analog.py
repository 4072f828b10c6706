"""Analog responses shared by the simulated chain (:mod:`bench.daq`) and its correction (:mod:`bench.signal`).

The anti-alias filter ahead of the DAQ and the AC coupling of an IEPE accelerometer are linear analog
systems; this module gives their exact complex frequency responses ``H(f)``, so that the simulator applies
them and the orbit pipeline can undo them from the same description, :class:`AnalogChain`, stored as the
record's typed ``chain`` field.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal, get_args

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bench.errors import ParameterError
from bench.fields import stored, to_attrs

__all__ = ["FILTER_KINDS", "AnalogChain", "FilterKind", "ac_coupling_response"]

FilterKind = Literal["butterworth", "bessel", "elliptic", "none"]
FILTER_KINDS: tuple[str, ...] = get_args(FilterKind)


@dataclass(frozen=True)
class AnalogChain:
    """The analog conditioning shared by every channel of a record: IEPE AC coupling, then a low-pass.

    The simulator applies it (:mod:`bench.daq`) and the orbit pipeline undoes it (:mod:`bench.signal`) from
    this one description, stored in the record (``/chain``, ``docs/record-format.md``). The default is the
    paper's chain: an 8-pole Butterworth at 300 Hz behind 100 mV/g IEPE sensors with a 1 s discharge time
    constant (Sect. 3; ``docs/daq.md``).
    """

    kind: FilterKind = stored(
        "filter_kind",
        "",
        "low-pass family: butterworth, bessel, elliptic or none",
        kind="str",
        default="butterworth",
    )
    order: int = stored("filter_order", "1", "number of poles of the low-pass", kind="int", default=8)
    cutoff: float = stored(
        "filter_cutoff_hz",
        "Hz",
        "cut-off: -3 dB (Butterworth, magnitude-normalized Bessel), passband edge (elliptic, 0.1 dB ripple, "
        "80 dB stop band)",
        default=300.0,
    )
    iepe_tau: float = stored(
        "iepe_tau_s", "s", "IEPE discharge time constant (first-order high-pass); 0 = DC coupled", default=1.0
    )

    def __post_init__(self) -> None:
        if self.kind not in FILTER_KINDS:
            raise ParameterError(f"filter kind must be one of {', '.join(FILTER_KINDS)}; got {self.kind!r}")
        if isinstance(self.order, bool) or not isinstance(self.order, int | np.integer):
            raise ParameterError(f"filter order must be an integer, got {self.order!r}")
        if self.kind != "none" and not (1 <= self.order <= 16):
            raise ParameterError(f"filter order must be 1 to 16, got {self.order}")
        if not (np.isfinite(self.cutoff) and self.cutoff > 0):
            raise ParameterError(f"filter cut-off must be > 0 Hz, got {self.cutoff}")
        if not (np.isfinite(self.iepe_tau) and self.iepe_tau >= 0):
            raise ParameterError(f"IEPE time constant must be >= 0 s, got {self.iepe_tau!r}")

    @classmethod
    def parse(cls, text: str, *, iepe_tau: float = 1.0) -> AnalogChain:
        """A chain from a low-pass text ``"butterworth:8:300Hz"``, ``"bessel:4:300"`` or ``"none"``.

        Parameters
        ----------
        text : str
            ``KIND:ORDER:CUTOFF`` or ``none``.
        iepe_tau : float
            IEPE discharge time constant [s].

        Examples
        --------
        >>> AnalogChain.parse("bessel:4:250Hz", iepe_tau=0.0)
        AnalogChain(kind='bessel', order=4, cutoff=250.0, iepe_tau=0.0)
        """
        from bench.units import parse_quantity

        if text.strip() == "none":
            return cls(kind="none", iepe_tau=iepe_tau)
        parts = text.split(":")
        if len(parts) != 3:
            raise ParameterError(
                f"cannot parse filter {text!r}: expected KIND:ORDER:CUTOFF, e.g. butterworth:8:300Hz"
            )
        try:
            order = int(parts[1])
        except ValueError:
            raise ParameterError(f"cannot parse filter {text!r}: ORDER must be an integer") from None
        cutoff = parse_quantity(parts[2], "frequency")
        return cls(kind=parts[0].strip(), order=order, cutoff=cutoff, iepe_tau=iepe_tau)  # type: ignore[arg-type]

    @property
    def has_lowpass(self) -> bool:
        """True unless ``kind`` is ``"none"``."""
        return self.kind != "none"

    def zpk(self) -> tuple[NDArray, NDArray, float]:
        """Analog zeros, poles [rad/s] and gain of the low-pass.

        Butterworth from its closed form ``p_k = w_c exp(j pi (2k + n - 1) / (2n))``, ``k = 1..n``, gain
        ``w_c^n``, not ``scipy.signal.butter(analog=True, output="zpk")``: importing scipy.signal would
        double the start-up of ``bench record`` (``tests/daq/test_chain.py`` checks both agree); the others
        from scipy.signal.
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

    def lowpass_response(self, f: ArrayLike) -> NDArray:
        """Response of the low-pass at ``f`` [Hz]: ``k prod(s - z) / prod(s - p)``, ``s = j 2 pi f``."""
        f = np.asarray(f, dtype=float)
        if self.kind == "none":
            return np.ones(f.shape, dtype=complex)
        z, p, k = self.zpk()
        s = 2j * np.pi * f[..., None]
        num = np.prod(s - z, axis=-1) if len(z) else np.ones(f.shape, dtype=complex)
        return np.asarray(k * num / np.prod(s - p, axis=-1))

    def response(self, f: ArrayLike) -> NDArray:
        """Complex response of the whole chain at ``f`` [Hz], AC coupling times low-pass [-]."""
        f = np.asarray(f, dtype=float)
        return np.asarray(ac_coupling_response(f, self.iepe_tau) * self.lowpass_response(f), dtype=complex)

    def describe(self) -> str:
        """Short text, e.g. ``"butterworth:8:300Hz, IEPE tau 1 s"``."""
        lp = "no low-pass" if self.kind == "none" else f"{self.kind}:{self.order}:{self.cutoff:g}Hz"
        coupling = "DC coupled" if self.iepe_tau == 0 else f"IEPE tau {self.iepe_tau:g} s"
        return f"{lp}, {coupling}"

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe description, keyed as stored (``filter_kind``, ``filter_order``, ...)."""
        return to_attrs(self)


def ac_coupling_response(f: ArrayLike, tau: float) -> NDArray:
    """First-order high-pass of the IEPE discharge time constant ``tau`` [s]: ``j w tau / (1 + j w tau)``.

    ``tau = 0`` means DC coupled (response 1). A 1 s constant puts the -3 dB point at 0.16 Hz and leads
    by 0.70 deg at 13 Hz.

    Parameters
    ----------
    f : array_like
        Frequencies [Hz].
    tau : float
        Discharge time constant [s]; 0 for DC coupling.

    Returns
    -------
    numpy.ndarray
        Complex response [-], the shape of ``f``.
    """
    f = np.asarray(f, dtype=float)
    if tau == 0:
        return np.ones(f.shape, dtype=complex)
    jwt = 2j * np.pi * f * tau
    return jwt / (1.0 + jwt)
