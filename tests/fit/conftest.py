"""Fixtures of the fit tests: the tuned case and the held-out truth."""

import pytest
from fit_synthetic import D_A, true_k_a

from bench.cases import load_case


@pytest.fixture(scope="session")
def tuned():
    return load_case("tuned")


@pytest.fixture(scope="session")
def truth(tuned):
    return tuned.with_overrides(k_a=true_k_a(tuned.m_a), d_a=D_A)
