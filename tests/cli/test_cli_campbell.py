"""``bench campbell``: the table, JSON and plot."""

from pathlib import Path

import pytest


def test_json(bench) -> None:
    doc = bench.json("campbell", "--case", "tuned", "--sweep", "0.1Hz:30Hz:200")
    assert len(doc["spin_hz"]) == 200
    assert len(doc["frequency_hz"][0]) == 6
    assert 13.0 in doc["table"]["spin_hz"]
    # the suspension mode near 1.3-1.4 Hz is a critical speed (Figs. 9 and 12)
    assert any(1.2 < c < 1.5 for c in doc["critical_speeds_hz"])


def test_table(bench) -> None:
    result = bench("campbell", "--case", "mistuned")
    assert result.exit_code == 0
    assert "mode 4 [Hz]" in result.stdout
    assert "13 *" in result.stdout
    assert " F" in result.stdout
    assert " B" in result.stdout
    assert "critical speeds" in result.stdout


def test_plot_and_overwrite(bench, tmp_path: Path) -> None:
    target = tmp_path / "campbell.svg"
    assert bench("campbell", "--case", "tuned", "--plot", str(target)).exit_code == 0
    assert "<svg" in target.read_text(encoding="utf-8")
    bench.assert_error(bench("campbell", "--case", "tuned", "--plot", str(target)), str(target))
    assert bench("campbell", "--case", "tuned", "--plot", str(target), "--overwrite").exit_code == 0


@pytest.mark.parametrize(
    ("args", "needles"),
    [
        (["--case", "nope"], ["nope"]),
        (["--case", "tuned", "--sweep", "3Hz:1Hz:4"], ["--sweep"]),
        (["--case", "tuned", "--set", "d=-1"], ["d must be >= 0"]),
    ],
)
def test_bad_input(bench, args: list[str], needles: list[str]) -> None:
    bench.assert_error(bench("campbell", *args), *needles)
