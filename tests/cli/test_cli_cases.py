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


def test_quiet_prints_nothing(bench) -> None:
    result = bench("cases", "-q")
    assert result.exit_code == 0
    assert result.stdout == ""
