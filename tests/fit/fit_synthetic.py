"""Synthetic observations for the fit tests: the model at held-out values plus Gaussian noise."""

import math

import numpy as np

from bench.fit import Observation
from bench.model.response import unbalance_response

#: held-out truth: omega_a = 13.6 Hz (k_a = m_a (2 pi 13.6)^2), d_a = 25 N s/m
OMEGA_A_HZ = 13.6
D_A = 25.0
#: standard error of each of the real and imaginary parts of every complex 1X amplitude [m]
SIGMA = 1e-5


def true_k_a(m_a: float = 5.0) -> float:
    return m_a * (2.0 * math.pi * OMEGA_A_HZ) ** 2


def synthetic_runs(truth, spins, *, seed, m_D=0.25, known=True, sigma=SIGMA):
    """One complex-form Observation per spin: the truth's 1X at a random unbalance phase plus noise."""
    rng = np.random.default_rng(seed)
    r = unbalance_response(truth, spins)
    runs = []
    for i, spin in enumerate(spins):
        u = m_D * truth.e_D * np.exp(2j * np.pi * rng.uniform())
        noise = sigma * (rng.standard_normal(4) + 1j * rng.standard_normal(4))
        z = u * np.array([r.x["A"][i], r.y["A"][i], r.x["B"][i], r.y["B"][i]]) + noise
        runs.append(
            Observation(
                source=f"synthetic-{spin:g}Hz-seed{seed}",
                spin_hz=float(spin),
                m_D=m_D if known else None,
                x={"bottom": complex(z[0]), "top": complex(z[2])},
                y={"bottom": complex(z[1]), "top": complex(z[3])},
                x_se={"bottom": sigma, "top": sigma},
                y_se={"bottom": sigma, "top": sigma},
            )
        )
    return runs
