"""What a newcomer reads first (issue 13): the README's command table and promises, ``make demo`` without the
test extras, the real-data tests' location."""

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from bench.cli import COMMANDS

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")


def test_every_command_is_in_the_readme_table() -> None:
    listed = re.findall(r"^\| `bench (\w+)` \|", README, flags=re.MULTILINE)
    assert sorted(listed) == sorted(COMMANDS)


def test_readme_says_how_long_the_first_demo_takes_and_where_real_data_live() -> None:
    assert "first `make demo` takes a few minutes" in README
    assert "about 6 s" in README
    assert "BENCH_REALDATA" in README
    assert "../shared/realdata" in README


def test_readme_python_snippet_says_its_units() -> None:
    snippet = README.split("```python", 1)[1].split("```", 1)[0]
    assert "SI inside" in snippet
    assert "mm" in snippet


@pytest.mark.skipif(shutil.which("make") is None, reason="make is not installed")
def test_make_demo_installs_the_runtime_only(tmp_path: Path) -> None:
    """A dry run from a missing environment: bench is installed without the test extras."""
    result = subprocess.run(
        ["make", "-n", "-B", "-C", str(ROOT), "demo", f"VENV={tmp_path / 'venv'}"],
        capture_output=True,
        text=True,
        timeout=60,
        check=True,
    )
    installs = [line for line in result.stdout.splitlines() if "pip install" in line and "-e" in line]
    assert installs, result.stdout
    assert all("[test]" not in line for line in installs), installs
    assert "bench reproduce" in result.stdout


@pytest.mark.parametrize("module", ["tests/replay/replay_support.py", "tests/cli/test_cli_import.py"])
def test_real_data_location_follows_the_environment(tmp_path: Path, module: str) -> None:
    path = ROOT / module
    code = (
        "import importlib.util, sys\n"
        f"spec = importlib.util.spec_from_file_location('m', {str(path)!r})\n"
        "m = importlib.util.module_from_spec(spec); spec.loader.exec_module(m)\n"
        "print(m.REALDATA)\n"
    )
    env = {**os.environ, "BENCH_REALDATA": str(tmp_path)}
    shown = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=60)
    assert shown.returncode == 0, shown.stderr
    assert shown.stdout.strip() == str(tmp_path)
    env.pop("BENCH_REALDATA")
    default = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=60
    )
    assert default.stdout.strip() == str(ROOT.parent / "shared" / "realdata")
