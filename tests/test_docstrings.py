"""Every public function and method in bench has a docstring that documents each of its parameters.

"Documents" means the parameter's name appears in the docstring (in a numpydoc ``Parameters`` section, or
in the prose for a one-line helper such as ``f`` [Hz]). Click commands are documented by their options'
help, so they are not functions here; dataclass-generated methods and private names are skipped.
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil
import re
from collections.abc import Iterator
from typing import Any

import bench

SKIP_PARAMS = {"args", "kwargs"}
RECEIVERS = {"self", "cls"}

#: Gaps in modules other engineers are editing while this test lands (issue 10 point 8). Each name must
#: still be undocumented (test_pending_gaps_are_still_open), so the set only shrinks; the lead clears it
#: after merging their branches. Do not add to it.
PENDING = {
    "bench.fit.residuals.Problem.residual",
    "bench.fit.residuals.check_spin",
}


def _modules() -> Iterator[Any]:
    for info in pkgutil.walk_packages(bench.__path__, "bench."):
        yield importlib.import_module(info.name)


def _public_callables() -> Iterator[tuple[str, Any]]:
    for module in _modules():
        for name, obj in vars(module).items():
            if name.startswith("_") or getattr(obj, "__module__", None) != module.__name__:
                continue
            if inspect.isfunction(obj):
                yield f"{module.__name__}.{name}", obj
            elif inspect.isclass(obj):
                for attr, member in vars(obj).items():
                    func = member.__func__ if isinstance(member, classmethod | staticmethod) else member
                    if attr.startswith("_") or not inspect.isfunction(func):
                        continue
                    if func.__qualname__.split(".")[0] != obj.__name__ or _overrides_foreign(obj, attr):
                        continue
                    yield f"{module.__name__}.{name}.{attr}", func


def _overrides_foreign(cls: type, attr: str) -> bool:
    """A method that overrides one of a base class outside bench (click's ``convert``, ``invoke``, ...):
    the base documents its parameters."""
    return any(attr in vars(base) and not base.__module__.startswith("bench") for base in cls.__mro__[1:])


def _undocumented(func: Any) -> list[str]:
    doc = inspect.getdoc(func) or ""
    params = [p for p in inspect.signature(func).parameters if p not in SKIP_PARAMS]
    if params and params[0] in RECEIVERS and "." in func.__qualname__:
        params = params[1:]  # a method's self or cls; a module function's ``cls`` is a real parameter
    return [p for p in params if not re.search(rf"(?<![\w]){re.escape(p)}(?![\w])", doc)]


def test_every_public_function_has_a_docstring() -> None:
    missing = [name for name, func in _public_callables() if not (inspect.getdoc(func) or "").strip()]
    assert not missing, "no docstring: " + ", ".join(missing)


def _gaps() -> dict[str, list[str]]:
    return {name: bad for name, func in _public_callables() if (bad := _undocumented(func))}


def test_every_public_function_documents_its_parameters() -> None:
    gaps = {name: bad for name, bad in _gaps().items() if name not in PENDING}
    assert not gaps, "parameters not in the docstring: " + "; ".join(
        f"{name}({', '.join(bad)})" for name, bad in sorted(gaps.items())
    )


def test_pending_gaps_are_still_open() -> None:
    closed = sorted(PENDING - _gaps().keys())
    assert not closed, (
        "documented now (or gone): remove from PENDING in tests/test_docstrings.py: " + ", ".join(closed)
    )
