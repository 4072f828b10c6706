"""Golden tier: the key paper-case numbers recomputed and compared with ``tests/golden/*.json``.

A failure lists every changed number as ``path: stored -> new``. If the change is intended, regenerate with
``make golden`` (``.venv/bin/python -m tools.golden --write``) and let the diff of ``tests/golden/`` be
reviewed; ``tools/golden.py`` says what each section holds and why its tolerances are what they are.
"""

import doctest
import json

import pytest

from tools import golden


@pytest.mark.parametrize("section", list(golden.SECTIONS))
def test_section_matches_its_golden_file(section):
    found = golden.check(section)
    assert not found, (
        f"{len(found)} golden value(s) of {section!r} changed (regenerate with `make golden` if intended):\n"
        + "\n".join(found[:40])
    )


def test_every_golden_file_is_a_section():
    stored = sorted(p.stem for p in golden.GOLDEN_DIR.glob("*.json"))
    assert stored == sorted(golden.SECTIONS)


def test_a_changed_number_is_reported(tmp_path):
    path = golden.write("landmarks", tmp_path)
    assert golden.check("landmarks", tmp_path) == []
    doc = json.loads(path.read_text())
    doc["values"]["tuned"]["resonances_hz"][2] *= 1.0 + 1e-6
    doc["values"]["mistuned"]["crossings_hz"].append(1.0)
    path.write_text(json.dumps(doc))
    found = golden.check("landmarks", tmp_path)
    assert len(found) == 2
    assert found[0] == "mistuned.crossings_hz: 1 items -> 0 items"
    assert found[1].startswith("tuned.resonances_hz[2]: ")


def test_strings_and_booleans_must_be_equal():
    assert golden.differences({"w": "cylindrical"}, {"w": "upside-cone"}, rtol=1.0, atol=1.0) == [
        "w: 'cylindrical' -> 'upside-cone'"
    ]
    assert golden.differences([True], [False], rtol=1.0, atol=1.0) == ["[0]: True -> False"]
    assert golden.differences({"a": 1}, {"b": 1}, rtol=0.0, atol=0.0) == ["a: missing", "b: new key"]


def test_unknown_section_is_refused():
    with pytest.raises(KeyError, match="unknown golden section 'nope'"):
        golden.compute("nope")


def test_docstring_examples():
    assert doctest.testmod(golden).failed == 0
