"""The reproduction end to end (reduced: 1 s records), its files and its summary."""

import json

import pytest

from bench.errors import InputFormatError, OutputExistsError
from bench.paper import PAPER_VALUES, load_paper_values
from bench.reproduce import FIGURES, N_STEPS, planned_files, reproduce
from bench.simulate import DaqConfig


@pytest.fixture(scope="module")
def result(tmp_path_factory):
    out = tmp_path_factory.mktemp("repro")
    steps = []
    res = reproduce(out, config=DaqConfig(duration=1.0), progress=steps.append)
    return res, steps


def test_every_listed_file_is_written(result):
    res, steps = result
    assert sorted(res.files) == sorted(planned_files(res.directory))
    for f in res.files:
        assert f.is_file(), f
        assert f.stat().st_size > 0, f
    assert {f.name for f in res.files} >= set(FIGURES.values()) | {"summary.md", "summary.json"}
    assert len(steps) == N_STEPS == 13  # 4 records, the comparison, 6 figures, the fit, the summary


def test_summary_holds_every_paper_number(result):
    res, _ = result
    values = load_paper_values()
    doc = json.loads((res.directory / "summary.json").read_text())
    keys = {row["key"] for row in doc["rows"]}
    assert keys == set(values)
    for row in doc["rows"]:
        assert row["paper"] == values[row["key"]]["value"]
        assert isinstance(row["bench"], float)
    md = (res.directory / "summary.md").read_text()
    assert md.count("\n| ") >= len(values)
    assert "item 20" in md
    # the paper's open question, answered by the fit (bench.fit.paper), in both summaries
    assert "## The paper's open question" in md
    assert "The paper's explanation does not reconcile both planes" in md
    question = doc["paper_question"]
    assert question["verdicts"]
    assert question["rows"][0]["model"] == "omega_a"


def test_summary_values_are_computed(result):
    res, _ = result
    rows = {r["key"]: r for r in res.summary["rows"]}
    lin = res.summary["reductions_linear_model_pct"]
    assert rows["reduction_top_250g"]["bench"] == pytest.approx(lin["top"], abs=1.0)
    assert rows["reduction_bottom_500g"]["bench"] == pytest.approx(lin["bottom"], abs=1.0)
    assert rows["antiresonance_A_ratio"]["bench"] == pytest.approx(1.12, abs=0.01)
    assert rows["k_a_tuned_13hz"]["bench"] == pytest.approx(33359.3, abs=0.1)
    stress = res.summary["rod_stress"]["cases"]
    assert stress["105 mm 500 g"]["yields"]
    assert not stress["95 mm 500 g"]["yields"]
    assert res.summary["whirl_mode"]["bench"]["mistuned 250 g"] == "inverse-cone"


def test_existing_reproduction_is_not_overwritten(result):
    res, _ = result
    with pytest.raises(OutputExistsError, match="pass --overwrite"):
        reproduce(res.directory, config=DaqConfig(duration=1.0))


def test_paper_values_are_package_data():
    # read through importlib.resources from the installed package, not from the checkout's datasets/
    assert PAPER_VALUES.name == "values.toml"
    assert PAPER_VALUES.is_file()
    assert load_paper_values() == load_paper_values(str(PAPER_VALUES))
    assert load_paper_values()["first_resonance"]["value"] == 1.4


def test_paper_values_errors(tmp_path):
    with pytest.raises(InputFormatError, match=r"missing\.toml: the paper's values are missing"):
        load_paper_values(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("value = \n", encoding="utf-8")
    with pytest.raises(InputFormatError, match=r"bad\.toml: "):
        load_paper_values(bad)


def test_summary_difference_and_percent_agree_in_sign(result):
    res, _ = result
    doc = json.loads((res.directory / "summary.json").read_text())
    signed = [r for r in doc["rows"] if r.get("relative_difference_pct") not in (None, 0.0)]
    assert any(r["paper"] < 0 for r in signed)  # the -180 deg phase: the case that disagreed
    for r in signed:
        assert (r["difference"] > 0) == (r["relative_difference_pct"] > 0), r["key"]


def test_summary_sentences_start_upper_case(result):
    res, _ = result
    md = (res.directory / "summary.md").read_text()
    lines = md.splitlines()
    start = lines.index(next(line for line in lines if line.startswith("| quantity"))) + 2
    rows = lines[start : lines.index("", start)]  # the paper's numbers: quantity and note read as sentences
    cells = [c.strip() for row in rows for i, c in enumerate(row.split("|")) if i in (1, 8)]
    assert all(c[0].isupper() for c in cells if c and c[0].isalpha()), [c for c in cells if c[:1].islower()]
    paragraphs = [p.strip() for p in md.split("\n\n") if p.strip() and p.strip()[0].isalpha()]
    assert all(p[0].isupper() for p in paragraphs), [p for p in paragraphs if p[0].islower()]
