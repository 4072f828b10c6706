"""``bench cases`` and the group: version, help, the case table and its JSON."""

import pytest

from bench import __version__
from bench.cases import builtin_cases


def test_version(bench) -> None:
    result = bench("--version")
    assert result.exit_code == 0
    assert __version__ in result.stdout


@pytest.mark.parametrize("command", ["cases", "response", "campbell"])
def test_help(bench, command: str) -> None:
    result = bench(command, "--help")
    assert result.exit_code == 0
    assert "--json" in result.stdout


def test_cases_json_lists_the_three_cases(bench) -> None:
    doc = bench.json("cases")
    names = [c["name"] for c in doc["cases"]]
    assert names == builtin_cases() == ["mistuned", "tuned", "tuned-105mm"]
    by_name = {c["name"]: c for c in doc["cases"]}
    assert by_name["mistuned"]["n_dof"] == 4
    assert by_name["mistuned"]["k_a"] is None
    assert by_name["tuned"]["n_dof"] == 6
    assert by_name["tuned"]["omega_a_hz"] == pytest.approx(15.1, abs=0.05)  # section 8
    assert by_name["tuned-105mm"]["omega_a_hz"] == pytest.approx(13.0, abs=1e-3)  # Eq. 25
    assert by_name["tuned-105mm"]["rod_length"] == pytest.approx(0.105)


def test_cases_table_has_one_row_per_case(bench) -> None:
    result = bench("cases")
    assert result.exit_code == 0
    lines = result.stdout.splitlines()
    assert lines[0].split()[:3] == ["name", "DOF", "m"]
    assert [line.split()[0] for line in lines[1:]] == builtin_cases()
    assert "locked" in lines[1]


def test_quiet_keeps_the_table(bench) -> None:
    """-q quiets notes and progress, never the result."""
    assert bench("cases", "-q").stdout == bench("cases").stdout != ""


def test_one_line_per_case_says_what_it_is(bench) -> None:
    rows = {line.split()[0]: line for line in bench("cases").stdout.splitlines()[1:]}
    assert "Locked absorber" in rows["mistuned"]
    assert rows["mistuned"].split()[3:5] == ["locked", "-"]  # no rod length for the locked absorber
    assert "95 mm rods, omega_a 15.1 Hz: slightly mistuned" in rows["tuned"]
    assert "13 Hz" in rows["tuned-105mm"]
    assert "collapsed" in rows["tuned-105mm"]
    for line in rows.values():
        assert len(line.split("  ")[-1].strip()) < 100  # one short line


def test_verbose_adds_detail(bench) -> None:
    plain, verbose = bench("cases").stdout.splitlines(), bench("cases", "-v").stdout.splitlines()
    assert "k_a [N/m]" in verbose[0]
    assert "clamp [N m/rad]" in verbose[0]
    assert "k_a [N/m]" not in plain[0]
