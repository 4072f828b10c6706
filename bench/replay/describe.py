"""What an export holds when it cannot become a record yet (`bench info` on a file without a time axis)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from bench.replay.importer import read_export

__all__ = ["describe_export"]


def describe_export(path: str | os.PathLike[str], *, missing: str = "") -> dict[str, Any]:
    """The layout, segments, channels and rows of an export, and what it lacks to be imported.

    Parameters
    ----------
    path : path-like
        The export; it is only read.
    missing : str, optional
        Why it cannot be imported as it is (the import's message), kept as ``missing``.

    Returns
    -------
    dict
        ``{"file", "format", "segments": [{"label", "rows", "channels": [{"name", "unit", "samples"}]}],
        "notes", "warnings", "missing"}``, JSON-safe.

    Raises
    ------
    InputFormatError
        If the file cannot be read at all.
    """
    from bench.export.mat import is_mat

    if is_mat(path):  # another tool's .mat (bench's own always has a time base)
        from bench.export.matvars import foreign_mat_export

        export = foreign_mat_export(Path(path))
    else:
        export = read_export(path)
    return {
        "file": str(export.path),
        "format": export.format,
        "segments": [
            {
                "label": seg.label,
                "rows": seg.n_rows,
                "channels": [
                    {"name": c.name, "unit": c.unit_label, "samples": c.n_finite} for c in seg.channels
                ],
            }
            for seg in export.segments
        ],
        "notes": [*export.notes, *(n for seg in export.segments for n in seg.notes)],
        "warnings": [*export.warnings, *(w for seg in export.segments for w in seg.warnings)],
        "missing": missing,
    }
