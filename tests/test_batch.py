"""``bench batch``: a folder of records and exports, one row per run, failures listed, pairs scored."""

import json
from pathlib import Path

import pandas as pd
import pytest

from bench.batch import find_runs, load_pairs, run_batch
from bench.cases import load_case, with_unbalance
from bench.cli import cli
from bench.errors import InputFormatError
from bench.export import export_record
from bench.records import write_record
from bench.simulate import DaqConfig, simulate_record

RUN_KEYS = {"file", "status", "reason", "format", "speed_hz", "planes", "whirl_mode", "warnings"}
PLANE_KEYS = {"semi_major_mm", "semi_major_stderr_mm", "semi_minor_mm", "semi_minor_stderr_mm", "smax_mm"}


@pytest.fixture(scope="module")
def folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Mistuned and tuned at 250 g as records; the tuned one also as TDMS and UFF; a broken LVM; a note."""
    root = tmp_path_factory.mktemp("runs")
    (root / "sub").mkdir()
    for case in ("mistuned", "tuned"):
        rec = simulate_record(with_unbalance(load_case(case), 0.25), config=DaqConfig(duration=1.0), seed=1)
        write_record(rec, root / f"{case}.h5")
        if case == "tuned":
            export_record(rec, root / "sub" / "tuned.data", fmt="tdms")  # by content, not by extension
            export_record(rec, root / "sub" / "tuned.uff", fmt="uff")
    (root / "broken.lvm").write_text("LabVIEW Measurement\t\nWriter_Version\t2\n")
    (root / "README").write_text("runs of 14 March\n")
    return root


def test_find_runs_by_content(folder: Path) -> None:
    names = [str(p.relative_to(folder)) for p in find_runs(folder)]
    assert names == ["broken.lvm", "mistuned.h5", "sub/tuned.data", "sub/tuned.uff", "tuned.h5"]
    with pytest.raises(InputFormatError, match="not a folder"):
        find_runs(folder / "missing")


def test_rows_failures_and_pairs_from_the_case(folder: Path) -> None:
    result = run_batch(folder)
    rows = {r.file: r for r in result.runs}
    assert rows["broken.lvm"].status == "failed"
    assert "End_of_Header" in rows["broken.lvm"].reason
    assert "\n" not in rows["broken.lvm"].reason
    assert [rows[f].format for f in ("mistuned.h5", "sub/tuned.data", "sub/tuned.uff")] == [
        "bench-record",
        "tdms",
        "uff",
    ]
    top = rows["tuned.h5"].planes["top"]
    assert set(top) == PLANE_KEYS
    assert top["semi_major_stderr_mm"] > 0
    for exported in ("sub/tuned.data", "sub/tuned.uff"):  # the exports give the record's orbits exactly
        assert rows[exported].planes == rows["tuned.h5"].planes
    assert rows["tuned.h5"].speed_hz == pytest.approx(13.0, rel=1e-3)
    pairs = {(p.baseline, p.candidate): p for p in result.pairs}
    # UFF carries no case: it is paired only by a pairs file
    assert set(pairs) == {("mistuned.h5", "sub/tuned.data"), ("mistuned.h5", "tuned.h5")}
    score = pairs[("mistuned.h5", "tuned.h5")]
    assert score.status == "ok"
    assert score.state == "unbalance 0.25 kg"
    assert score.planes["top"]["reduction_pct"] > 50


def test_pairs_file(folder: Path, tmp_path: Path) -> None:
    pairs = tmp_path / "pairs.toml"
    pairs.write_text(
        '[[pair]]\nbaseline = "mistuned.h5"\ncandidate = "sub/tuned.uff"\n\n'
        '[[pair]]\nbaseline = "broken.lvm"\ncandidate = "tuned.h5"\n'
    )
    assert load_pairs(pairs) == [("mistuned.h5", "sub/tuned.uff"), ("broken.lvm", "tuned.h5")]
    result = run_batch(folder, pairs=pairs)
    assert [(p.status, p.state) for p in result.pairs] == [("ok", "pairs file"), ("failed", "pairs file")]
    assert result.pairs[1].reason.startswith("broken.lvm: failed: ")
    pairs.write_text('[[pair]]\nbaseline = "a"\n')
    with pytest.raises(InputFormatError, match="pair 1: needs baseline and candidate"):
        load_pairs(pairs)


def test_pairs_file_keys_and_a_file_that_is_no_run(folder: Path, tmp_path: Path) -> None:
    """An unknown key was ignored; a pair naming a file that is there but no run said 'not in the folder'."""
    pairs = tmp_path / "pairs.toml"
    pairs.write_text('[[pair]]\nbaseline = "a"\ncandidate = "b"\nspeed = 13\n')
    with pytest.raises(InputFormatError, match="pair 1: unknown key 'speed'; allowed: baseline, candidate"):
        load_pairs(pairs)
    pairs.write_text('title = "x"\n[[pair]]\nbaseline = "a"\ncandidate = "b"\n')
    with pytest.raises(InputFormatError, match="unknown table or key 'title'"):
        load_pairs(pairs)
    pairs.write_text(
        '[[pair]]\nbaseline = "README"\ncandidate = "gone.h5"\n'
        '[[pair]]\nbaseline = "gone.h5"\ncandidate = "x"\n'
    )
    reasons = [p.reason for p in run_batch(folder, pairs=pairs).pairs]
    assert reasons == ["README: not a run bench recognises", "gone.h5: not in the folder"]


def test_cli_json_contract_and_tables(folder: Path, tmp_path: Path) -> None:
    from click.testing import CliRunner

    out = tmp_path / "summary.csv"
    result = CliRunner().invoke(cli, ["batch", str(folder), "-o", str(out), "--json"], catch_exceptions=False)
    assert result.exit_code == 0, result.stderr
    doc = json.loads(result.stdout)
    assert set(doc) == {"runs", "pairs", "warnings"}
    assert all(set(r) == RUN_KEYS for r in doc["runs"])
    ok = next(r for r in doc["runs"] if r["file"] == "tuned.h5")
    assert set(ok["planes"]) == {"bottom", "top"}
    assert set(ok["planes"]["top"]) == PLANE_KEYS
    assert doc["warnings"] == [f"broken.lvm: {doc['runs'][0]['reason']}"]
    table = pd.read_csv(out)
    assert list(table["file"]) == [r["file"] for r in doc["runs"]]
    assert "top_semi_major_stderr_mm" in table.columns
    assert len(pd.read_csv(tmp_path / "summary.pairs.csv")) == 2
    again = CliRunner().invoke(cli, ["batch", str(folder), "-o", str(out)])
    assert again.exit_code == 2
    assert "--overwrite" in again.stderr
    bad = CliRunner().invoke(cli, ["batch", str(folder), "-o", str(tmp_path / "s.xlsx")])
    assert bad.exit_code == 2
    assert "FILE.csv or FILE.parquet" in bad.stderr


def test_two_dask_workers_give_the_in_process_rows(folder: Path) -> None:
    pytest.importorskip("distributed")
    local = run_batch(folder)
    remote = run_batch(folder, n_workers=2)
    assert remote.backend == "dask LocalCluster, 2 worker(s)"
    assert [r.to_dict() for r in remote.runs] == [r.to_dict() for r in local.runs]
    assert [p.to_dict() for p in remote.pairs] == [p.to_dict() for p in local.pairs]


def test_an_interrupted_batch_resumes_from_its_journal(folder: Path, tmp_path: Path) -> None:
    import shutil

    from bench.batch import RunRow

    folder = Path(shutil.copytree(folder, tmp_path / "runs"))
    journal = tmp_path / "s.csv.parts.jsonl"
    first = run_batch(folder, journal=journal)
    assert len(journal.read_text().splitlines()) == len(first.runs)
    # keep two finished runs and a line cut short, as a batch stopped mid-write leaves them
    lines = journal.read_text().splitlines()
    journal.write_text("\n".join(lines[:2]) + "\n" + lines[2][:30])
    again = run_batch(folder, journal=journal)
    assert again.resumed == 2
    assert [r.to_dict() for r in again.runs] == [r.to_dict() for r in first.runs]
    assert isinstance(again.runs[0], RunRow)
    # a file changed since: processed again
    (folder / "broken.lvm").write_text("LabVIEW Measurement\t\nWriter_Version\t2\n\n")
    assert run_batch(folder, journal=journal).resumed == len(first.runs) - 1


def test_cli_resume(folder: Path, tmp_path: Path) -> None:
    from click.testing import CliRunner

    out = tmp_path / "s.csv"
    bad = CliRunner().invoke(cli, ["batch", str(folder), "-o", str(out), "--resume"])
    assert bad.exit_code == 2
    assert "to resume from" in bad.stderr
    run_batch(folder, journal=tmp_path / "s.csv.parts.jsonl")
    ok = CliRunner().invoke(cli, ["batch", str(folder), "-o", str(out), "--resume"], catch_exceptions=False)
    assert ok.exit_code == 0, ok.stderr
    assert "5 resumed" in ok.stdout
    assert not (tmp_path / "s.csv.parts.jsonl").exists()


def test_a_resume_with_another_map_or_a_damaged_journal_processes_the_runs_again(
    folder: Path, tmp_path: Path
) -> None:
    """A journal's rows hold only for the channel map they were made with; a line of bytes that are
    not UTF-8 (a crash mid-write, a damaged disk) is one run processed again, not a failed resume."""
    import shutil

    folder = Path(shutil.copytree(folder, tmp_path / "runs"))
    journal = tmp_path / "s.csv.parts.jsonl"
    first_map = tmp_path / "a.toml"
    first_map.write_text('[channels."#0"]\nunit = "m/s^2"\n')
    first = run_batch(folder, journal=journal, channels=first_map)
    assert run_batch(folder, journal=journal, channels=first_map).resumed == len(first.runs)
    other_map = tmp_path / "b.toml"
    other_map.write_text("")
    assert run_batch(folder, journal=journal, channels=other_map).resumed == 0
    assert run_batch(folder, journal=journal).resumed == 0
    first_map.write_text('[channels."#1"]\nunit = "m/s^2"\n')  # the map corrected in place
    assert run_batch(folder, journal=journal, channels=first_map).resumed == 0
    journal.write_bytes(b"")
    full = run_batch(folder, journal=journal)
    lines = journal.read_bytes().splitlines(keepends=True)
    journal.write_bytes(b"".join(lines[:2]) + b'{"key": "\xff\xfe' + lines[2][12:] + b'{"row": {}}\n[1]\n')
    again = run_batch(folder, journal=journal)
    assert again.resumed == 2
    assert [r.to_dict() for r in again.runs] == [r.to_dict() for r in full.runs]


def test_a_journal_inside_the_folder_is_not_a_run(folder: Path, tmp_path: Path) -> None:
    """``bench batch DIR -o DIR/s.csv`` keeps its journal in DIR: a resume listed it as a failed run."""
    import shutil

    folder = Path(shutil.copytree(folder, tmp_path / "runs"))
    journal = folder / "s.csv.parts.jsonl"
    first = run_batch(folder, journal=journal)
    again = run_batch(folder, journal=journal)
    assert [r.file for r in again.runs] == [r.file for r in first.runs]
    assert "s.csv.parts.jsonl" not in [r.file for r in again.runs]
    assert again.resumed == len(first.runs)


def test_file_names_that_are_not_utf8(tmp_path: Path) -> None:
    """A file named with bytes that are not UTF-8 (an old Windows share): its import, its TDMS export and
    the batch's tables failed as a whole ('cannot decode the input: ... surrogates not allowed')."""
    import os

    from click.testing import CliRunner

    from bench.inputs import open_input
    from bench.records import read_record

    rec = simulate_record(load_case("mistuned"), config=DaqConfig(duration=1.0), seed=1)
    folder = tmp_path / "runs"
    odd = folder / os.fsdecode(b"run \xff1.lvm")
    export_record(rec, odd, fmt="lvm")
    export_record(rec, folder / "plain.lvm", fmt="lvm")
    back = read_record(write_record(open_input(odd), tmp_path / "odd.h5"))
    assert back.metadata["import"]["file"] == "run \\xff1.lvm"
    export_record(open_input(odd), tmp_path / "odd.tdms", fmt="tdms")
    out = tmp_path / "s.csv"
    result = CliRunner().invoke(cli, ["batch", str(folder), "-o", str(out), "--json"], catch_exceptions=False)
    assert result.exit_code == 0, result.stderr
    assert [(r["file"], r["status"]) for r in json.loads(result.stdout)["runs"]] == [
        ("plain.lvm", "ok"),
        ("run \\xff1.lvm", "ok"),
    ]
    assert pd.read_csv(out)["file"].tolist() == ["plain.lvm", "run \\xff1.lvm"]


def test_a_file_with_a_runs_suffix_that_is_not_a_run_is_named(folder: Path, tmp_path: Path) -> None:
    """An empty ``run.lvm`` (a copy cut short) and a ``.csv`` of notes were silently missing from the
    summary; they are named in the warnings. A file of another suffix (README) stays unnamed."""
    import shutil

    folder = Path(shutil.copytree(folder, tmp_path / "runs"))
    (folder / "sub" / "run7.lvm").write_bytes(b"")
    (folder / "notes.csv").write_text("operator: Ana\n")
    result = run_batch(folder)
    assert "sub/run7.lvm" not in [r.file for r in result.runs]
    assert result.warnings[0] == (
        "left out, not a record or an export bench recognises: notes.csv, sub/run7.lvm (empty)"
    )
    out = tmp_path / "s.csv"
    doc = batch_json(["batch", str(folder), "-o", str(out)])
    assert doc["warnings"][-1] == result.warnings[0]


def batch_json(args: list[str]) -> dict:
    from click.testing import CliRunner

    done = CliRunner().invoke(cli, [*args, "--json"], catch_exceptions=False)
    assert done.exit_code == 0, done.stderr
    return json.loads(done.stdout)
