"""Second hostile-input review of the commands other than import/info: contradicting options, inputs of
another kind, runs the orbit pipeline cannot score, fits that stop at a bound, unstable machines.

Each test fails without its fix; every refusal is one line, exit status 2, and leaves no file.
"""

import json

import pytest
from click.testing import CliRunner
from reliability_harness import assert_one_line_error

from bench.cli import cli


def _bench(*args: str):
    return CliRunner().invoke(cli, list(args), catch_exceptions=False)


# ------------------------------------------------------------------ --set against the other options


def test_set_unbalance_is_not_undone_by_the_default_unbalance():
    """`--set m_D=500g` used to be replaced by the default `--unbalance 250g` without a word."""
    result = _bench("response", "--case", "tuned", "--set", "m_D=500g", "--sweep", "1:30:30", "--json")
    assert result.exit_code == 0, result.output
    doc = json.loads(result.stdout)
    assert doc["unbalance_kg"] == 0.5
    assert doc["params"]["m_D"] == 0.5


def test_set_unbalance_is_the_recorded_unbalance(tmp_path):
    out = tmp_path / "r.h5"
    result = _bench("record", "--case", "mistuned", "--set", "m_D=0.5", "--duration", "0.5s", "-o", str(out))
    assert result.exit_code == 0, result.output
    from bench.records import read_record

    assert read_record(out).unbalance == 0.5


def test_set_unbalance_is_the_design_unbalance():
    result = _bench("design", "--set", "m_D=250g", "--length", "90mm:110mm:21", "--no-confirm", "--json")
    assert result.exit_code == 0, result.output
    assert json.loads(result.stdout)["unbalance_kg"] == 0.25


@pytest.mark.parametrize(
    ("args", "needles"),
    [
        (
            ["response", "--case", "tuned", "--set", "m_D=300g", "--unbalance", "500g"],
            ["--set m_D", "--unbalance"],
        ),
        (
            ["response", "--case", "tuned", "--set", "spin_hz=10", "--spin", "13Hz"],
            ["--set spin_hz", "--spin"],
        ),
        (["campbell", "--case", "tuned", "--set", "spin_hz=10", "--set", "spin_hz=11"], None),
        (
            ["record", "--case", "tuned", "--set", "m_D=0.3", "--unbalance", "250g", "-o", "r.h5"],
            ["--unbalance"],
        ),
        (["design", "--set", "n_rods=10", "--rods", "8"], ["--set n_rods", "--rods"]),
        (["design", "--set", "m_a=3", "--ring-mass", "5kg"], ["--set m_a", "--ring-mass"]),
        (["design", "--set", "d_a=30", "--damping", "5"], ["--set d_a", "--damping"]),
        (["design", "--set", "rod_diameter=3mm", "--diameter", "2.5mm"], ["--diameter"]),
        (["design", "--set", "m_D=300g", "--unbalance", "500g"], ["--unbalance"]),
        (["design", "--set", "rod_length=90mm"], ["searches the rod length", "--length"]),
        (["design", "--set", "k_a=30000"], ["searches the rod length"]),
        (["design", "--target-top", "--target-both"], ["--target-top", "--target-both"]),
        (
            ["sweep", "--case", "tuned", "--vary", "d_a=5:50:3", "--set", "d_a=100"],
            ["--set d_a", "--vary d_a"],
        ),
        (
            ["sweep", "--case", "tuned", "--vary", "k_a=30000:60000:3", "--set", "rod_length=90mm"],
            ["--set rod_length", "--vary k_a", "Eq. 26"],
        ),
        (
            ["sweep", "--case", "tuned", "--vary", "rod_length=90mm:100mm:3", "--set", "k_a=40000"],
            ["--set k_a", "--vary rod_length"],
        ),
        (
            ["sweep", "--case", "tuned", "--vary", "m_D=250g,500g", "--unbalance", "300g"],
            ["--unbalance", "--vary m_D"],
        ),
        (
            ["sweep", "--case", "tuned", "--vary", "d_a=1,2", "--set", "m_D=0.3", "--unbalance", "300g"],
            ["m_D"],
        ),
        (
            ["record", "--case", "tuned", "--profile", "ramp:0Hz:13Hz:10s", "--spin", "10Hz", "-o", "p.h5"],
            ["--spin", "--profile"],
        ),
        (
            ["record", "--case", "tuned", "--profile", "ramp:0Hz:13Hz:10s", "--duration", "5s", "-o", "p.h5"],
            ["--duration", "--profile"],
        ),
    ],
)
def test_options_that_contradict_each_other_are_refused(tmp_path, monkeypatch, args, needles):
    """Each of these used to run, one of the two options silently winning (the default `--unbalance`
    even over an explicit `--set m_D`)."""
    monkeypatch.chdir(tmp_path)
    result = _bench(*args)
    if needles is None:  # a repeated --set of one key: the last wins, as documented
        assert result.exit_code == 0, result.output
        return
    assert_one_line_error(result.exit_code, result.stdout, result.stderr, *needles)
    assert list(tmp_path.iterdir()) == []


# ------------------------------------------------------------------------- inputs of another kind


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """A steady record, a run-up, a record of noise only, and the tables bench writes from them."""
    from bench.cases import load_case
    from bench.daq.config import DaqConfig
    from bench.records import write_record
    from bench.simulate import simulate_record

    root = tmp_path_factory.mktemp("runs")
    config = DaqConfig(duration=1.5)
    write_record(simulate_record(load_case("mistuned"), seed=1, config=config), root / "mis.h5")
    write_record(simulate_record(load_case("tuned"), seed=2, config=config), root / "tun.h5")
    noise = DaqConfig(duration=1.5, noise_density=1e-2)
    write_record(
        simulate_record(load_case("mistuned").with_overrides(m_D=1e-6), seed=3, config=noise),
        root / "noise.h5",
    )
    assert _bench(
        "record", "--case", "mistuned", "--profile", "ramp:2Hz:13Hz:4s", "-q", "-o", str(root / "up.h5")
    )
    tables = tmp_path_factory.mktemp("tables")
    for args in (
        ["sweep", "--case", "tuned", "--vary", "d_a=5,50", "-q", "-o", str(tables / "sweep.csv")],
        ["sweep", "--case", "tuned", "--vary", "d_a=5,50", "-q", "-o", str(tables / "sweep.h5")],
        ["orbits", str(root / "mis.h5"), "-q", "--csv", str(tables / "orbits.csv")],
        ["batch", str(root), "-q", "-o", str(tables / "summary.csv")],
    ):
        _bench(*args)
    assert (root / "up.h5").is_file()
    assert sorted(p.name for p in tables.iterdir()) == [
        "orbits.csv", "summary.csv", "summary.pairs.csv", "sweep.csv", "sweep.h5"
    ]  # fmt: skip
    return root, tables


@pytest.mark.parametrize(
    ("table", "needle"),
    [
        ("sweep.csv", "parameter-sweep table written by `bench sweep`"),
        ("sweep.h5", "parameter-sweep table written by `bench sweep`"),
        ("summary.csv", "run summary written by `bench batch`"),
        ("summary.pairs.csv", "pairs table written by `bench batch`"),
        ("orbits.csv", "displacement orbits written by `bench orbits --csv`"),
    ],
)
@pytest.mark.parametrize("command", ["compare", "export", "fit", "orbits"])
def test_a_table_bench_wrote_is_named_by_every_command(runs, tmp_path, monkeypatch, table, needle, command):
    """compare and export said "not a bench record: attribute format is None" of a sweep table and
    "text 'mis.h5' in a numeric cell" of a batch summary; only orbits knew a sweep table."""
    root, tables = runs
    monkeypatch.chdir(tmp_path)
    path = str(tables / table)
    args = {
        "compare": ["compare", str(root / "mis.h5"), path],
        "export": ["export", path, "-o", "x.csv"],
        "fit": ["fit", path, "--case", "mistuned", "--free", "k"],
        "orbits": ["orbits", path],
    }[command]
    result = _bench(*args)
    assert_one_line_error(
        result.exit_code, result.stdout, result.stderr, needle, "not a record of accelerations"
    )
    assert list(tmp_path.iterdir()) == []


def test_batch_leaves_out_the_tables_it_wrote(runs, tmp_path):
    """A second batch over a folder holding the first one's summary listed it as a failed run."""
    root, tables = runs
    folder = tmp_path / "lab"
    folder.mkdir()
    for name in ("mis.h5", "tun.h5"):
        (folder / name).write_bytes((root / name).read_bytes())
    for name in ("summary.csv", "summary.pairs.csv", "sweep.csv"):
        (folder / name).write_bytes((tables / name).read_bytes())
    result = _bench("batch", str(folder), "-o", str(tmp_path / "s.csv"), "--json")
    assert result.exit_code == 0, result.output
    doc = json.loads(result.stdout)
    assert [(r["file"], r["status"]) for r in doc["runs"]] == [("mis.h5", "ok"), ("tun.h5", "ok")]
    assert "left out, tables bench wrote: summary.csv, summary.pairs.csv, sweep.csv" in doc["warnings"]


@pytest.mark.parametrize("command", ["compare", "fit"])
def test_a_run_up_is_not_scored_as_a_steady_run(runs, command):
    """compare and fit took the mean of a ramp for the running speed and scored it (fit: "converged")."""
    root, _ = runs
    up = str(root / "up.h5")
    args = ["compare", str(root / "mis.h5"), up, "--force"] if command == "compare" else ["fit", up]
    if command == "fit":
        args += ["--case", "mistuned", "--free", "k"]
    result = _bench(*args)
    assert_one_line_error(
        result.exit_code, result.stdout, result.stderr, "up.h5", "the speed changes", "bench track"
    )


def test_batch_fails_a_run_up_and_a_run_of_noise(runs, tmp_path):
    """Both were "ok" rows with a whirl mode (noise: 0.000 mm "inverse-cone" at 42 Hz)."""
    root, _ = runs
    result = _bench("batch", str(root), "-o", str(tmp_path / "s.csv"), "--json")
    assert result.exit_code == 0, result.output
    rows = {r["file"]: r for r in json.loads(result.stdout)["runs"]}
    assert rows["mis.h5"]["status"] == rows["tun.h5"]["status"] == "ok"
    assert rows["up.h5"]["status"] == "failed"
    assert "the speed changes" in rows["up.h5"]["reason"]
    assert rows["noise.h5"]["status"] == "failed"
    assert "no clear 1X" in rows["noise.h5"]["reason"]
    assert "--speed" not in rows["noise.h5"]["reason"]  # batch has no --speed to give


def test_compare_does_not_score_noise(runs):
    """`compare --force` scored a record of noise as a 100 % reduction with an "inverse-cone" whirl."""
    root, _ = runs
    result = _bench("compare", str(root / "mis.h5"), str(root / "noise.h5"), "--force")
    assert_one_line_error(result.exit_code, result.stdout, result.stderr, "noise.h5", "no clear 1X")
    assert "--speed" not in result.stderr


def test_an_export_without_time_axis_names_the_way_in(tmp_path):
    """orbits said "give the sample rate with --rate", an option it does not have."""
    path = tmp_path / "acc.csv"
    path.write_text("bottom-x,bottom-y,top-x,top-y\n" + "1,2,3,4\n" * 50, encoding="utf-8")
    result = _bench("orbits", str(path))
    assert_one_line_error(result.exit_code, result.stdout, result.stderr, "bench import", "--rate RATE")
    result = _bench("export", str(path), "-o", str(tmp_path / "x.lvm"))  # export has --rate itself
    assert_one_line_error(result.exit_code, result.stdout, result.stderr, "give the sample rate with --rate")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["acc.csv"]
    assert _bench("export", str(path), "--rate", "1kHz", "-o", str(tmp_path / "x.lvm")).exit_code == 0


# ------------------------------------------------------------------------------------------- fit


def test_a_fit_stopped_at_its_search_bound_is_not_converged(runs, tmp_path):
    """From k = 1e-3 N/m the search (three decades) stopped at k = 1 N/m: "converged yes", and -o wrote
    k = 1.0 as the fitted case without a word."""
    root, _ = runs
    out = tmp_path / "fit.toml"
    args = ["fit", str(root / "mis.h5"), "--case", "mistuned", "--free", "k", "--set", "k=1e-3"]
    result = _bench(*args, "-o", str(out), "--json")
    assert result.exit_code == 0, result.output
    doc = json.loads(result.stdout)
    assert doc["converged"] is False
    assert "k stopped at the upper edge of its search range (1e-06 to 1 N/m)" in doc["message"]
    assert any("holds the best point found, not an estimate" in w for w in doc["warnings"])
    assert "Warning: the fit did not converge" in result.stderr


def test_a_fit_far_from_the_data_is_warned_about(runs):
    """From k = 1e7 N/m the fit found a local minimum at 3.2e5 N/m with chi2_reduced 1.6e9 and reported it
    converged and identifiable, with a 95 % interval of +-0.5 N/m, and no warning."""
    root, _ = runs
    result = _bench(
        "fit", str(root / "mis.h5"), "--case", "mistuned", "--free", "k", "--set", "k=1e7", "--json"
    )
    assert result.exit_code == 0, result.output
    doc = json.loads(result.stdout)
    assert doc["chi2_reduced"] > 1e6
    assert any(w.startswith("chi2_reduced") and "local minimum" in w for w in doc["warnings"])


def test_fit_json_carries_the_run_warnings(runs):
    """`bench fit --json` had no `warnings` list at all (README: every --json document has one); the
    runs' warnings went to stderr only."""
    root, _ = runs
    result = _bench("fit", str(root / "mis.h5"), "--case", "mistuned", "--free", "k", "--json")
    assert result.exit_code == 0, result.output
    doc = json.loads(result.stdout)
    assert doc["converged"] is True
    assert len(doc["warnings"]) == 1
    assert "revolutions (fewer than 20)" in doc["warnings"][0]


# ------------------------------------------------------------------------------- stability


def test_campbell_of_an_unstable_machine_says_so():
    """A top-heavy machine (L = 0.5 m) got its Campbell table with no word that it grows at every spin
    (negative damping ratios only under -v; JSON `warnings: []`)."""
    result = _bench("campbell", "--case", "tuned", "--set", "L=0.5", "--sweep", "1:30:30", "--json")
    assert result.exit_code == 0, result.output
    (warning,) = json.loads(result.stdout)["warnings"]
    assert "unstable at 30 of the 30 spins" in warning
    assert "mode at 2.6 Hz grows at 15.7 1/s" in warning
    assert result.stderr.startswith("Warning: the machine is unstable")


def test_campbell_of_a_stable_machine_has_no_warning():
    result = _bench("campbell", "--case", "tuned", "--sweep", "1:30:30", "--json")
    assert json.loads(result.stdout)["warnings"] == []
    assert result.stderr == ""


def test_an_undamped_machine_is_neutral_not_unstable():
    """Without damping the nonlinear check said "unstable (largest Floquet multiplier 1.0000 > 1)"."""
    args = ["response", "--case", "mistuned", "--set", "d=0", "--set", "d_t=0", "--nonlinear"]
    result = _bench(*args)
    assert_one_line_error(
        result.exit_code, result.stdout, result.stderr, "neutrally stable", "give it some damping"
    )
    assert "1.0000 > 1" not in result.stderr


# ---------------------------------------------------------------------- absurd values, empty input


@pytest.mark.parametrize("method", ["frequency", "time"])
def test_a_high_pass_far_below_the_record_is_refused(runs, method):
    """`--highpass 1e-9Hz` asked for zero pads of 3e12 samples: "out of memory" after the speed fit."""
    root, _ = runs
    result = _bench("orbits", str(root / "mis.h5"), "--highpass", "1e-9Hz", "--method", method)
    assert_one_line_error(
        result.exit_code, result.stdout, result.stderr, "--highpass 1e-09 Hz", "give at least"
    )
    assert "memory" not in result.stderr


def test_batch_of_an_empty_folder_writes_nothing(tmp_path):
    """An empty (or mistyped-into) folder gave two empty tables and exit status 0."""
    (tmp_path / "lab").mkdir()
    (tmp_path / "lab" / "README.txt").write_text("notes\n", encoding="utf-8")
    result = _bench("batch", str(tmp_path / "lab"), "-o", str(tmp_path / "s.csv"))
    assert_one_line_error(
        result.exit_code, result.stdout, result.stderr, "no record or export found", "README.txt"
    )
    assert sorted(p.name for p in tmp_path.iterdir()) == ["lab"]


def test_a_run_is_not_compared_with_itself(runs, tmp_path):
    """`compare a.h5 ./a.h5` (and a pairs file naming one file twice) scored 0 % reductions."""
    root, _ = runs
    result = _bench("compare", str(root / "mis.h5"), f"{root}/./mis.h5")
    assert_one_line_error(result.exit_code, result.stdout, result.stderr, "are the same file")
    pairs = tmp_path / "pairs.toml"
    pairs.write_text('[[pair]]\nbaseline = "mis.h5"\ncandidate = "mis.h5"\n', encoding="utf-8")
    result = _bench("batch", str(root), "--pairs", str(pairs), "-o", str(tmp_path / "s.csv"), "--json")
    (pair,) = json.loads(result.stdout)["pairs"]
    assert pair["status"] == "failed"
    assert "both baseline and candidate" in pair["reason"]


def test_a_sensor_radius_of_a_kilometre_is_refused(tmp_path):
    """`--radius 1e6m` (a slip of mm) made a record of sensors 1000 km off the axis without a word."""
    result = _bench("record", "--case", "tuned", "--radius", "1e6m", "-o", str(tmp_path / "r.h5"))
    assert_one_line_error(result.exit_code, result.stdout, result.stderr, "sensor radius", "in [0, 100] m")
    assert list(tmp_path.iterdir()) == []


# ----------------------------------------------------------------------- side files of another kind

_CASE = "absorber = 'locked'\nm = 30.0\n"
_MAP = "[channels]\nbottom-x = { column = 'a' }\n"
_NOTEBOOK = "[[run]]\nspin_hz = 13\nsemi_major = { top = 5e-4 }\nsemi_major_se = { top = 1e-5 }\n"
_PAIRS = "[[pair]]\nbaseline = 'a.h5'\ncandidate = 'b.h5'\n"
_PROFILE = "time_s = [0, 10]\nspeed_hz = [0, 13]\n"


@pytest.mark.parametrize(
    ("text", "args", "needle"),
    [
        (_MAP, ["response", "--case", "F.toml"], "this is a channel map: give it with --channels"),
        (_NOTEBOOK, ["response", "--case", "F.toml"], "this is a lab notebook of runs"),
        (_PROFILE, ["response", "--case", "F.toml"], "this is a speed program"),
        (_CASE, ["fit", "--runs", "F.toml", "--case", "tuned", "--free", "k_a"], "this is a case file"),
        (_MAP, ["fit", "--runs", "F.toml", "--case", "tuned", "--free", "k_a"], "this is a channel map"),
        (
            _CASE,
            ["batch", ".", "--pairs", "F.toml", "-o", "s.csv"],
            "this is a case file: give it with --case",
        ),
        (_NOTEBOOK, ["batch", ".", "--pairs", "F.toml", "-o", "s.csv"], "give it with bench fit --runs"),
        (_PAIRS, ["record", "--case", "tuned", "--profile", "F.toml", "-o", "r.h5"], "this is a pairs file"),
        (_CASE, ["record", "--case", "tuned", "--profile", "F.toml", "-o", "r.h5"], "this is a case file"),
    ],
)
def test_a_side_file_of_another_kind_is_named(tmp_path, monkeypatch, text, args, needle):
    """A channel map given as --case was "unknown key(s) channels; allowed: description, absorber, ...";
    a case file as --pairs "no [[pair]] tables"; neither said what the file was."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "F.toml").write_text(text, encoding="utf-8")
    result = _bench(*args)
    assert_one_line_error(result.exit_code, result.stdout, result.stderr, "F.toml", needle)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["F.toml"]


@pytest.mark.parametrize(
    "args",
    [
        ["response", "--case", "R.h5"],
        ["fit", "--runs", "R.h5", "--case", "tuned", "--free", "k_a"],
        ["batch", ".", "--pairs", "R.h5", "-o", "s.csv"],
    ],
)
def test_a_record_given_as_a_side_file_is_named(runs, tmp_path, monkeypatch, args):
    """`fit --runs run.h5` said "not valid UTF-8: 'utf-8' codec can't decode byte 0x89 ..."."""
    root, _ = runs
    monkeypatch.chdir(tmp_path)
    (tmp_path / "R.h5").write_bytes((root / "mis.h5").read_bytes())
    result = _bench(*args)
    assert_one_line_error(result.exit_code, result.stdout, result.stderr, "R.h5: this is an HDF5 file")


@pytest.mark.parametrize(
    "args",
    [["record", "--case", "tuned", "--profile"], ["fit", "--case", "tuned", "--free", "k_a", "--runs"]],
)
def test_a_fifo_as_profile_or_notebook_is_refused_not_waited_on(tmp_path, args):
    """`record --profile pipe.toml` blocked forever opening the FIFO (SIGTERM did not end it); `fit --runs
    pipe.toml` called it "no such file"."""
    import os

    from reliability_harness import run_bench

    fifo = tmp_path / "pipe.toml"
    os.mkfifo(fifo)
    extra = ["-o", str(tmp_path / "r.h5")] if args[0] == "record" else []
    done = run_bench(*args, str(fifo), *extra, cwd=tmp_path, timeout=60)
    assert_one_line_error(done.returncode, done.stdout, done.stderr, "pipe.toml", "FIFO")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["pipe.toml"]


def test_a_run_up_of_a_machine_that_falls_over_names_the_cause(tmp_path):
    """A top-heavy machine's run-up ended in "transient: the solution is not finite near t = 0 s"."""
    args = ["record", "--case", "tuned", "--set", "L=0.5", "--profile", "ramp:0Hz:13Hz:5s"]
    result = _bench(*args, "-o", str(tmp_path / "r.h5"))
    assert_one_line_error(
        result.exit_code,
        result.stdout,
        result.stderr,
        "unstable at 0 to 13 Hz of the speed program",
        "diverges",
    )
    assert list(tmp_path.iterdir()) == []


def test_a_run_up_through_an_unstable_range_is_warned_about(tmp_path):
    """Growth that did not diverge within the program was recorded as if it were the machine's response."""
    args = [
        "record",
        "--case",
        "tuned",
        "--set",
        "k_t=0.001",
        "--set",
        "d_t=0",
        "--profile",
        "ramp:0Hz:30Hz:8s",
    ]
    result = _bench(*args, "-o", str(tmp_path / "r.h5"), "--json")
    assert result.exit_code == 0, result.output
    assert any("is unstable at 0 to" in w for w in json.loads(result.stdout)["warnings"])


def test_a_run_up_json_has_its_warnings():
    """`record --profile --json` had no `warnings` list (a profile starting at speed was only on stderr)."""
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        args = ["record", "--case", "mistuned", "--profile", "hold:13Hz:2s", "-o", f"{tmp}/r.h5", "--json"]
        result = _bench(*args)
    assert result.exit_code == 0, result.output
    (warning,) = json.loads(result.stdout)["warnings"]
    assert "starts at 13 Hz but the machine starts at rest" in warning


def test_batch_overwrite_never_replaces_one_of_its_runs(runs, tmp_path):
    """`batch lab -o lab/run.csv --overwrite` (run.csv a lab export in the folder) left the export out
    and replaced it with the summary: the run was lost."""
    root, _ = runs
    lab = tmp_path / "lab"
    lab.mkdir()
    (lab / "mis.h5").write_bytes((root / "mis.h5").read_bytes())
    assert _bench("export", str(lab / "mis.h5"), "-o", str(lab / "run.csv"), "-q").exit_code == 0
    before = (lab / "run.csv").read_bytes()
    result = _bench("batch", str(lab), "-o", str(lab / "run.csv"), "--overwrite")
    assert_one_line_error(result.exit_code, result.stdout, result.stderr, "is one of the runs in")
    assert (lab / "run.csv").read_bytes() == before
    assert sorted(p.name for p in lab.iterdir()) == ["mis.h5", "run.csv"]


def test_compare_warns_of_a_clipped_run(runs, tmp_path):
    """orbits warned of clipped channels (fit refuses them); compare scored them without a word."""
    from bench.cases import load_case
    from bench.daq.config import DaqConfig
    from bench.records import write_record
    from bench.simulate import simulate_record

    root, _ = runs
    clipped = tmp_path / "clip.h5"
    rec = simulate_record(
        load_case("mistuned").with_overrides(m_D=2.0), seed=4, config=DaqConfig(duration=1.5, range_v=1.0)
    )
    write_record(rec, clipped)
    result = _bench("compare", str(clipped), str(root / "mis.h5"), "--json")
    assert result.exit_code == 0, result.output
    assert any("clip.h5: clipped samples in bottom-x" in w for w in json.loads(result.stdout)["warnings"])


@pytest.mark.parametrize(
    "args",
    [
        ["design", "--length", "1mm:2mm:3", "--no-confirm", "--json"],
        ["response", "--case", "tuned", "--set", "rod_length=5mm", "--sweep", "1:30:30", "--json"],
    ],
)
def test_rods_too_short_for_a_beam_are_warned_about(args):
    """A 2 mm x 2.5 mm "rod" (omega_a 4948 Hz) was designed and reported by Eq. 26 without a word."""
    result = _bench(*args)
    assert result.exit_code == 0, result.output
    assert any("diameters long (fewer than 10)" in w for w in json.loads(result.stdout)["warnings"])


@pytest.mark.parametrize("n_rods", ["1", "2"])
def test_too_few_rods_to_guide_the_ring_are_warned_about(n_rods):
    """One or two rods cannot hold the ring level, yet Eq. 26 took their guided-end stiffness as k_a."""
    args = ["response", "--case", "tuned", "--set", f"n_rods={n_rods}", "--sweep", "1:30:30", "--json"]
    result = _bench(*args)
    assert result.exit_code == 0, result.output
    assert any("do not hold the ring level" in w for w in json.loads(result.stdout)["warnings"])


def test_the_paper_rods_have_no_rod_warning():
    result = _bench("response", "--case", "tuned", "--sweep", "1:30:30", "--json")
    assert json.loads(result.stdout)["warnings"] == []
