"""Shared fixtures: the built-in cases."""

import pytest

from bench.cases import load_case


@pytest.fixture(params=["mistuned", "tuned", "tuned-105mm"])
def case(request):
    return load_case(request.param)


@pytest.fixture(params=["paper", "consistent"])
def formulation(request):
    return request.param
