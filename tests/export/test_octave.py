"""The MATLAB snippet of docs/interop.md, run under GNU Octave on a bench .mat (skipped without Octave)."""

import re
import shutil
import subprocess
from pathlib import Path

import pytest

from bench.cases import load_case, with_unbalance
from bench.export import export_record
from bench.signal.pipeline import record_orbits
from bench.simulate import DaqConfig, simulate_record

DOC = Path(__file__).resolve().parents[2] / "docs" / "interop.md"
OCTAVE = shutil.which("octave-cli") or shutil.which("octave")


def snippet() -> str:
    """The ```matlab block of docs/interop.md (there is one)."""
    blocks = re.findall(r"```matlab\n(.*?)```", DOC.read_text(encoding="utf-8"), flags=re.S)
    assert len(blocks) == 1
    return blocks[0]


@pytest.mark.skipif(OCTAVE is None, reason="GNU Octave is not installed")
def test_the_docs_matlab_snippet_gives_benchs_semi_major(tmp_path: Path) -> None:
    assert OCTAVE is not None
    record = simulate_record(
        with_unbalance(load_case("mistuned"), 0.25), config=DaqConfig(duration=3.0), seed=1
    )
    export_record(record, tmp_path / "run.mat", fmt="mat")
    (tmp_path / "snippet.m").write_text(snippet(), encoding="utf-8")
    run = subprocess.run(
        [
            OCTAVE,
            "--no-gui",
            "--quiet",
            "--no-init-file",
            "--eval",
            "set(0, 'defaultfigurevisible', 'off'); run('snippet.m');",
        ],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    if "no graphics toolkits are available" in run.stderr:
        pytest.skip("Octave has no graphics toolkit (install gnuplot) for the snippet's plot")
    assert run.returncode == 0, run.stderr
    got = re.search(r"top 1X semi-major ([0-9.]+) mm, semi-minor ([0-9.]+) mm", run.stdout)
    assert got is not None, run.stdout
    # the snippet's simplifications (no chain or tilt correction), as bench computes them ...
    plain = record_orbits(record, correct_response=False, correct_tilt=False).planes["top"]
    assert float(got[1]) == pytest.approx(1e3 * plain.semi_major, abs=1e-6)
    assert float(got[2]) == pytest.approx(1e3 * plain.semi_minor, abs=1e-6)
    # ... and within a percent of the full pipeline's orbit
    full = record_orbits(record).planes["top"]
    assert float(got[1]) == pytest.approx(1e3 * full.semi_major, rel=0.01)
