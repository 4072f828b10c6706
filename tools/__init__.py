"""Developer tools of the bench checkout: the symbolic derivation, the example-export generator, the golden
values and the record-format tables.

A package only so that the tests can import them (``from tools import derive_eom``; pytest puts the
checkout on ``sys.path``, ``pythonpath = ["."]`` in pyproject.toml). Not part of the wheel, which installs
``bench`` only. Each module still runs as a script, e.g. ``python tools/derive_eom.py``.
"""
