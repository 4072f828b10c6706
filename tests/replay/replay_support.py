"""Fixtures for the replay tests: the shared real files (skipped when absent) and files in tmp_path.

A plain module, imported by the test modules, not a ``conftest.py``: with ``--doctest-modules`` two
conftest files of the same name in folders without ``__init__.py`` already clash (tests/cli, tests/model).
"""

import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parents[2]
#: real NI exports recorded by other labs, never copied into the project (see its README.md):
#: $BENCH_REALDATA, else ../shared/realdata beside the checkout; the tests that need them skip without
REALDATA = Path(os.environ.get("BENCH_REALDATA") or ROOT.parent / "shared" / "realdata")


@pytest.fixture
def realdata() -> Path:
    """The shared real-data folder, or a clean skip when this checkout has none."""
    if not REALDATA.is_dir():
        pytest.skip(f"real NI exports not available: {REALDATA} is absent")
    return REALDATA


@pytest.fixture
def write(tmp_path: Path) -> Callable[..., Path]:
    """``write(name, text, newline="\\n", encoding="utf-8")`` makes ``tmp_path/name`` and returns it."""

    def make(name: str, text: str, *, newline: str = "\n", encoding: str = "utf-8") -> Path:
        path = tmp_path / name
        path.write_bytes(text.replace("\n", newline).encode(encoding))
        return path

    return make


def write_tdms(path: Path, groups: dict[str, dict[str, tuple[Any, dict[str, Any]]]], **props: Any) -> Path:
    """A TDMS file written by npTDMS: ``{group: {channel: (values, properties)}}``, file ``props``."""
    import numpy as np
    from nptdms import ChannelObject, GroupObject, RootObject, TdmsWriter

    with TdmsWriter(path) as writer:
        objects: list[Any] = [RootObject(properties=props)]
        for group, channels in groups.items():
            objects.append(GroupObject(group))
            objects += [
                ChannelObject(group, name, np.asarray(v), properties=p) for name, (v, p) in channels.items()
            ]
        writer.write_segment(objects)
    return path


def run_bench(*args: Any) -> Any:
    """Run ``bench ARGS`` (click's runner); a traceback (any exception but click's exit) fails the test."""
    from click.testing import CliRunner

    from bench.cli import cli

    result = CliRunner().invoke(cli, [str(a) for a in args])
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        raise AssertionError(f"bench {' '.join(map(str, args))} raised {result.exception!r}\n{result.output}")
    return result


def refused(result: Any, *words: str) -> str:
    """The one-line error of a refused input (exit status 2), checked to name ``words``."""
    assert result.exit_code == 2, result.output
    errors = [line for line in result.output.splitlines() if line.startswith("Error:")]
    assert len(errors) == 1, result.output
    assert "Traceback" not in result.output
    for word in words:
        assert word in errors[0], errors[0]
    return errors[0]


def same_bits(values: Any, cells: list[str]) -> None:
    """``values`` equal ``float()`` of each cell bit for bit (a decimal comma read as a point)."""
    import numpy as np
    from numpy.testing import assert_array_equal

    expected = np.array([float(c.replace(",", ".")) for c in cells], dtype=np.float64)
    assert_array_equal(np.ascontiguousarray(values).view(np.uint64), expected.view(np.uint64))
