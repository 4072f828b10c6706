"""Shared test configuration.

``--doctest-modules`` would also collect each directory's ``conftest.py`` as a module named ``conftest``;
with several of them, the second one collected clashes with the first ("import file mismatch") whenever
a run lists the directories in an unlucky order. They hold no doctests, so they are not collected as
modules (pytest still loads them as conftests).
"""

collect_ignore = ["conftest.py"]
collect_ignore_glob = ["*/conftest.py"]
