"""Fixtures for the CLI tests: a click runner that keeps stdout and stderr apart."""

import json
from typing import Any

import pytest
from click.testing import CliRunner, Result

from bench.cli import cli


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
