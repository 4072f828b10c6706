"""Results that would mislead without a word (issue 13): yield, few revolutions, no clear 1X, a speed off the
spectral peak, a high-pass near the 1X, a sweep table given as a record; ``-q`` keeps the result; every
warning is also in the ``--json`` document."""

from pathlib import Path

import pytest


@pytest.fixture(scope="module")
def records(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """A normal 13 Hz record, a 13 rpm one (0.65 of a revolution) and a sweep table, made once."""
    from click.testing import CliRunner

    from bench.cli import cli

    folder = tmp_path_factory.mktemp("honest")
    runner = CliRunner()
    made = {
        "normal": ("record", "--case", "mistuned", "-o"),
        "slow": ("record", "--case", "mistuned", "--spin", "13rpm", "-o"),
        "sweep": ("sweep", "--case", "tuned", "--vary", "d_a=5:10:3", "--workers", "0", "-o"),
    }
    paths = {}
    for name, args in made.items():
        path = folder / f"{name}.h5"
        result = runner.invoke(cli, [*args, str(path)], catch_exceptions=False)
        assert result.exit_code == 0, result.stderr
        paths[name] = path
    return paths


def test_record_warns_about_rods_above_yield_like_response(bench, tmp_path: Path) -> None:
    args = ("--case", "tuned-105mm", "--unbalance", "500g")
    recorded = bench("record", *args, "-o", str(tmp_path / "y.h5"))
    assert recorded.exit_code == 0
    assert "Warning: rod stress 1,8" in recorded.stderr
    assert "above the 1,500 MPa yield" in recorded.stderr
    response = bench("response", *args)
    assert "YIELDS" in response.stdout
    assert "Warning: rod stress (linear)" in response.stderr
    doc = bench.json("record", *args, "-o", str(tmp_path / "y2.h5"))
    assert any("above the 1,500 MPa yield" in w for w in doc["warnings"])
    fine = bench.json("record", "--case", "tuned", "--unbalance", "250g", "-o", str(tmp_path / "ok.h5"))
    assert fine["warnings"] == []


def test_record_warns_below_a_few_revolutions(bench, tmp_path: Path) -> None:
    doc = bench.json("record", "--case", "mistuned", "--spin", "13rpm", "-o", str(tmp_path / "s.h5"))
    assert any("0.65 revolutions" in w and "fewer than 5" in w for w in doc["warnings"])


def test_orbits_refuses_a_record_without_a_clear_one_times(bench, records) -> None:
    result = bench("orbits", str(records["slow"]))
    bench.assert_error(result, "no clear 1X", "the record's spin is 0.217 Hz")


def test_orbits_warns_when_the_given_speed_is_off_the_spectral_peak(bench, records) -> None:
    doc = bench.json("orbits", str(records["normal"]), "--speed", "12Hz")
    text = " | ".join(doc["warnings"])
    assert "off the spectral peak at 13.000 Hz" in text
    assert "differs from the spin stored in the record, 13.000 Hz" in text
    assert "no clear 1X" in text
    assert bench.json("orbits", str(records["normal"]), "--speed", "13Hz")["warnings"] == []


def test_orbits_warns_when_the_highpass_cuts_into_the_one_times(bench, records) -> None:
    doc = bench.json("orbits", str(records["normal"]), "--highpass", "12Hz")
    top = doc["planes"]["top"]
    assert top["smax_mm"] < top["semi_major_mm"]
    assert any("top plane: Smax(pk)" in w and "too close to the 1X" in w for w in doc["warnings"])
    assert bench.json("orbits", str(records["normal"]))["warnings"] == []


def test_orbits_says_a_sweep_table_is_one(bench, records) -> None:
    result = bench("orbits", str(records["sweep"]))
    bench.assert_error(result, "parameter-sweep table written by `bench sweep`", "not a record")


@pytest.mark.parametrize(
    ("command", "needle"),
    [
        (("orbits", "{normal}"), "1X semi-major [mm]"),
        (("response", "--case", "tuned"), "operating point: spin 13 Hz"),
        (("record", "--case", "mistuned", "-o", "{tmp}/q.h5"), "rms [m/s^2]"),
        (("design", "--case", "tuned", "--no-confirm", "--length", "90mm:100mm:11"), "reduction B [%]"),
    ],
)
def test_quiet_keeps_the_result(bench, records, tmp_path: Path, command, needle: str) -> None:
    args = [a.format(normal=records["normal"], tmp=tmp_path) for a in command]
    quiet = bench(*args, "-q")
    assert quiet.exit_code == 0, quiet.stderr
    assert needle in quiet.stdout
    loud = bench(*[a.replace("q.h5", "l.h5") for a in args])
    assert len(quiet.stdout) < len(loud.stdout)  # the notes go


def test_design_edge_optimum_says_widen_the_range(bench) -> None:
    doc = bench.json("design", "--case", "tuned", "--no-confirm", "--length", "80mm:88mm:9")
    assert doc["edges"] == ["rod_length"]  # the longer the better, up to the stress limit
    assert any("widen the range (--length)" in w for w in doc["warnings"])
    inner = bench.json("design", "--case", "tuned", "--no-confirm", "--length", "80mm:130mm:51")
    assert inner["edges"] == []
    assert inner["warnings"] == []


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (("response", "--case", "mistunde"), "(did you mean 'mistuned'?)"),
        (("response", "--case", "tuned", "--set", "k_aa=40000"), "(did you mean 'k_a'?)"),
        (("sweep", "--case", "tuned", "--vary", "d_aa=5:10:3"), "(did you mean 'd_a'?)"),
    ],
)
def test_near_miss_names_get_a_suggestion(bench, args, needle: str) -> None:
    bench.assert_error(bench(*args), needle)


@pytest.mark.parametrize(
    "command",
    [
        ("cases",),
        ("response", "--case", "tuned"),
        ("campbell", "--case", "tuned", "--sweep", "1:20:40"),
        ("record", "--case", "mistuned", "--duration", "1s", "-o", "{tmp}/r.h5"),
        ("info", "{normal}"),
        ("orbits", "{normal}"),
        ("compare", "{normal}", "{copy}", "--force"),  # a file with itself is refused
        ("design", "--case", "tuned", "--no-confirm", "--length", "90mm:100mm:11"),
        ("sweep", "--case", "tuned", "--vary", "d_a=5:10:3", "--workers", "0"),
        ("export", "{normal}", "-o", "{tmp}/e.csv"),
    ],
)
def test_every_json_document_has_a_warnings_list(bench, records, tmp_path: Path, command) -> None:
    copy = tmp_path / "copy.h5"
    copy.write_bytes(records["normal"].read_bytes())
    args = [a.format(normal=records["normal"], copy=copy, tmp=tmp_path) for a in command]
    doc = bench.json(*args)
    assert isinstance(doc["warnings"], list)
    assert all(isinstance(w, str) for w in doc["warnings"])
