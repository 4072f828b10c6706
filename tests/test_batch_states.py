"""``bench batch`` pairs by the machine state the channel map's ``[runs."PATTERN"]`` tables give."""

import json
from pathlib import Path

import pytest

from bench.batch import run_batch
from bench.cases import load_case, with_unbalance
from bench.cli import cli
from bench.errors import InputFormatError
from bench.export import export_record
from bench.pairing import load_run_states, match_states
from bench.records import write_record
from bench.simulate import DaqConfig, simulate_record

MAP_CHANNELS = '[channels."top-x"]\nsensor = "top-x"\n\n'
STATES = """
[runs."mistuned-250g.uff"]
state = "baseline"
group = "250 g"

[runs."tuned-250g*.uff"]     # a glob: every tuned UFF run at 250 g
state = "candidate"
group = "250 g"

[runs."sub/tuned-500g.uff"]
state = "candidate"
group = 0.5

[runs."gone.uff"]
state = "baseline"
"""


@pytest.fixture(scope="module")
def folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Mistuned and tuned at 250 g as records and UFF exports (no case in UFF), tuned at 500 g as UFF."""
    root = tmp_path_factory.mktemp("states")
    (root / "sub").mkdir()
    for case, kg, name in (("mistuned", 0.25, "mistuned-250g"), ("tuned", 0.25, "tuned-250g")):
        rec = simulate_record(with_unbalance(load_case(case), kg), config=DaqConfig(duration=1.0), seed=1)
        write_record(rec, root / f"{name}.h5")
        export_record(rec, root / f"{name}.uff", fmt="uff")
    rec = simulate_record(with_unbalance(load_case("tuned"), 0.5), config=DaqConfig(duration=1.0), seed=2)
    export_record(rec, root / "sub" / "tuned-500g.uff", fmt="uff")
    return root


def _map(tmp_path: Path, states: str = STATES) -> Path:
    path = tmp_path / "map.toml"
    path.write_text(MAP_CHANNELS + states)
    return path


def test_groups_of_the_map_pair_runs_without_case_metadata(folder: Path, tmp_path: Path) -> None:
    by_case = {(p.baseline, p.candidate): p for p in run_batch(folder).pairs}
    result = run_batch(folder, channels=_map(tmp_path))
    pairs = {(p.baseline, p.candidate): p for p in result.pairs}
    # the map replaces the case metadata: the .h5 records it does not name are not paired
    assert set(pairs) == {("mistuned-250g.uff", "tuned-250g.uff"), ("", "sub/tuned-500g.uff")}
    ok = pairs[("mistuned-250g.uff", "tuned-250g.uff")]
    assert (ok.status, ok.state) == ("ok", "group 250 g")
    # the UFF exports hold the records' samples bit for bit: the same scores as the records' pair
    assert ok.planes == by_case[("mistuned-250g.h5", "tuned-250g.h5")].planes
    assert ok.planes["top"]["reduction_pct"] > 50
    lone = pairs[("", "sub/tuned-500g.uff")]
    assert (lone.status, lone.reason) == ("failed", "group 0.5 has no baseline run")
    assert result.warnings == (f"{tmp_path / 'map.toml'}: line 17: [runs.'gone.uff'] matches no file",)


def test_a_pairs_file_overrides_the_map(folder: Path, tmp_path: Path) -> None:
    pairs = tmp_path / "pairs.toml"
    pairs.write_text('[[pair]]\nbaseline = "mistuned-250g.h5"\ncandidate = "sub/tuned-500g.uff"\n')
    result = run_batch(folder, channels=_map(tmp_path), pairs=pairs)
    assert [(p.baseline, p.candidate, p.state) for p in result.pairs] == [
        ("mistuned-250g.h5", "sub/tuned-500g.uff", "pairs file")
    ]


def test_two_baselines_in_a_group_score_against_the_first(folder: Path, tmp_path: Path) -> None:
    states = '[runs."mistuned-250g.*"]\nstate = "baseline"\n\n[runs."tuned-250g.h5"]\nstate = "candidate"\n'
    result = run_batch(folder, channels=_map(tmp_path, states))
    assert [(p.baseline, p.candidate, p.state, p.status) for p in result.pairs] == [
        ("mistuned-250g.h5", "tuned-250g.h5", "channel map", "ok")
    ]
    assert (
        result.pairs[0].warnings[0]
        == "channel map has 2 baselines; each candidate is scored against the first"
    )


@pytest.mark.parametrize(
    ("states", "message"),
    [
        (
            '[runs."a.lvm"]\nstate = "tuned"\n',
            "line 4: [runs.'a.lvm']: state must be 'baseline' or 'candidate'",
        ),
        ('[runs."a.lvm"]\nstate = "baseline"\nspeed = 13\n', "unknown key 'speed'; allowed: state, group"),
        ('[runs."a.lvm"]\nstate = "baseline"\ngroup = true\n', "group must be a name or a number"),
        ('[runs."a.lvm"]\nstate = "baseline"\ngroup = nan\n', "group must be a name or a number, got nan"),
        ('[runs]\n"a.lvm" = 3\n', "line 5: [runs.'a.lvm']: expected a table of state, group"),
    ],
)
def test_bad_states_are_one_line_with_the_map_line(tmp_path: Path, states: str, message: str) -> None:
    with pytest.raises(InputFormatError, match=message.replace("[", r"\[").replace("]", r"\]")):
        load_run_states(_map(tmp_path, states))


def test_a_file_given_two_states_is_refused(tmp_path: Path) -> None:
    states = load_run_states(
        _map(tmp_path, '[runs."*.uff"]\nstate = "candidate"\n[runs."a.uff"]\nstate = "baseline"\n')
    )
    assert match_states(["b.uff"], states, where="m")[0]["b.uff"].state == "candidate"
    with pytest.raises(
        InputFormatError, match=r"line 6: \[runs.'a.uff'\]: a.uff is already given a state by"
    ):
        match_states(["a.uff"], states, where="m")


def test_cli_json_contract_keeps_its_keys(folder: Path, tmp_path: Path) -> None:
    from click.testing import CliRunner

    out = tmp_path / "s.csv"
    args = ["batch", str(folder), "--channels", str(_map(tmp_path)), "-o", str(out), "--json"]
    result = CliRunner().invoke(cli, args, catch_exceptions=False)
    assert result.exit_code == 0, result.stderr
    doc = json.loads(result.stdout)
    assert set(doc) == {"runs", "pairs", "warnings"}
    assert [p["state"] for p in doc["pairs"]] == ["group 250 g", "group 0.5"]
    assert doc["warnings"][-1].endswith("[runs.'gone.uff'] matches no file")
    bad = _map(tmp_path, '[runs."x"]\nstate = "new"\n')
    refused = CliRunner().invoke(
        cli, ["batch", str(folder), "--channels", str(bad), "-o", str(tmp_path / "t.csv")]
    )
    assert refused.exit_code == 2
    assert "state must be" in refused.stderr


def test_a_map_of_runs_tables_only_pairs_the_runs(folder: Path, tmp_path: Path) -> None:
    """A map holding only [runs] tables (the UFF exports need no channel table) was refused for
    every run ('no [channels."COLUMN"] table'): every run and pair failed."""
    path = tmp_path / "runs.toml"
    path.write_text(STATES)
    result = run_batch(folder, channels=path)
    assert {r.status for r in result.runs} == {"ok"}
    pairs = {(p.baseline, p.candidate): p.status for p in result.pairs}
    assert pairs[("mistuned-250g.uff", "tuned-250g.uff")] == "ok"
    assert pairs == {
        (p.baseline, p.candidate): p.status for p in run_batch(folder, channels=_map(tmp_path)).pairs
    }


def test_group_1_and_group_1_0_are_one_group(tmp_path: Path) -> None:
    """TOML's 1 and 1.0 are one machine state: the candidate had 'no baseline run'."""
    states = load_run_states(
        _map(
            tmp_path,
            '[runs."a.uff"]\nstate = "baseline"\ngroup = 1\n'
            '[runs."b.uff"]\nstate = "candidate"\ngroup = 1.0\n',
        )
    )
    assert [s.group for s in states] == ["1", "1"]
