"""Shared test configuration, and the ``bench`` fixture: a click runner that keeps stdout and stderr apart.

``--doctest-modules`` would also collect each directory's ``conftest.py`` as a module named ``conftest``;
with several of them, the second one collected clashes with the first ("import file mismatch") whenever
a run lists the directories in an unlucky order. They hold no doctests, so they are not collected as
modules (pytest still loads them as conftests).
"""

import json
from typing import Any

import pytest
from click.testing import CliRunner, Result

from bench.cli import cli

collect_ignore = ["conftest.py"]
collect_ignore_glob = ["*/conftest.py"]


class Bench:
    """Run ``bench ...`` in-process and parse its output."""

    def __init__(self) -> None:
        self.runner = CliRunner()

    def __call__(self, *args: str) -> Result:
        return self.runner.invoke(cli, list(args), catch_exceptions=False)

    def json(self, *args: str) -> Any:
        result = self(*args, "--json")
        assert result.exit_code == 0, result.stderr
        return json.loads(result.stdout)

    @staticmethod
    def assert_error(result: Result, *needles: str) -> None:
        """Exit status 2, nothing on stdout, a single ``Error: ...`` line naming every needle."""
        assert result.exit_code == 2, (result.stdout, result.stderr)
        assert result.stdout == ""
        lines = result.stderr.splitlines()
        assert len(lines) == 1, result.stderr
        assert lines[0].startswith("Error: ")
        assert "Traceback" not in result.stderr
        for needle in needles:
            assert needle in lines[0], lines[0]


@pytest.fixture
def bench() -> Bench:
    return Bench()
