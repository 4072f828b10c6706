"""Tests of bench.errors: the hierarchy other modules and the CLI rely on."""

import ast
from pathlib import Path

import pytest

from bench import errors


@pytest.mark.parametrize(
    ("cls", "builtin"),
    [
        (errors.InputFormatError, ValueError),
        (errors.ParameterError, ValueError),
        (errors.UnitError, ValueError),
        (errors.SimulationError, RuntimeError),
        (errors.StabilityError, errors.ParameterError),
        (errors.OutputExistsError, FileExistsError),
    ],
)
def test_hierarchy(cls: type[Exception], builtin: type[Exception]) -> None:
    assert issubclass(cls, errors.BenchError)
    assert issubclass(cls, builtin)
    with pytest.raises(builtin, match="boom"):
        raise cls("boom")


def test_errors_module_imports_nothing() -> None:
    """The core hierarchy stays free of click (and of any other import)."""
    tree = ast.parse(Path(errors.__file__).read_text(encoding="utf-8"))
    assert not [node for node in ast.walk(tree) if isinstance(node, ast.Import | ast.ImportFrom)]
