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
