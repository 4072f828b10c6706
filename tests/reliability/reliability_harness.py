"""Helpers of the fault and fuzz suites: run ``bench`` in a subprocess, check the one-line promise."""

import subprocess
import sys
from pathlib import Path

#: runs ``bench`` in a fresh interpreter (signals, resource limits, crashes need a process of their own)
BENCH = [sys.executable, "-c", "from bench.cli import main; main()"]


def run_bench(*args: str, cwd: Path, timeout: float = 120, **kwargs) -> subprocess.CompletedProcess:
    """``bench ARGS`` in a subprocess; stdout and stderr as text."""
    return subprocess.run(
        [*BENCH, *args], cwd=cwd, capture_output=True, text=True, timeout=timeout, check=False, **kwargs
    )


def assert_one_line_error(code: int, stdout: str, stderr: str, *needles: str) -> None:
    """Exit 2, nothing on stdout, one ``Error: ...`` line holding every needle, no traceback."""
    assert code == 2, (code, stdout, stderr)
    assert stdout == ""
    lines = stderr.splitlines()
    assert len(lines) == 1, stderr
    assert lines[0].startswith("Error: "), lines[0]
    assert "Traceback" not in stderr
    assert "internal error" not in stderr, stderr
    for needle in needles:
        assert needle in lines[0], lines[0]
