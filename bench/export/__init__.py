"""The writing direction: records become lab exports (``bench export``), apart from the import.

:mod:`~bench.export.writers` writes a plain CSV or a LabVIEW Measurement File; :mod:`~bench.export.notes`
owns the JSON that an exported LVM carries in ``Notes`` (written, and applied again on import by
:func:`~bench.export.notes.restore`). The reading direction is :mod:`bench.replay`.
"""

from bench.export.notes import restore
from bench.export.writers import EXPORT_FORMATS, ExportFormat, export_record

__all__ = ["EXPORT_FORMATS", "ExportFormat", "export_record", "restore"]
