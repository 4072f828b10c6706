"""Shared pieces of the fuzz and fault suites (issue 16).

Hypothesis profiles: ``ci`` (the default, bounded so that ``make test`` stays short) and ``long``
(``BENCH_FUZZ=long``: many more examples per property, for a nightly or a release run; the counts of
the last one are in docs/reliability.md).
"""

import os
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings

settings.register_profile(
    "ci", max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True
)
settings.register_profile(
    "long", max_examples=2000, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
settings.load_profile("long" if os.environ.get("BENCH_FUZZ") == "long" else "ci")


@pytest.fixture(scope="session")
def small_record(tmp_path_factory) -> Path:
    """A short simulated record (0.5 s) written by bench, for the damage tests."""
    from bench.cases import load_case
    from bench.daq.config import DaqConfig
    from bench.records import write_record
    from bench.simulate import simulate_record

    path = tmp_path_factory.mktemp("records") / "small.h5"
    write_record(simulate_record(load_case("mistuned"), seed=1, config=DaqConfig(duration=0.5)), path)
    return path
