"""``bench compare`` and ``bench reproduce`` through the CLI."""

import pytest

from bench.cases import load_case, with_unbalance
from bench.records import write_record
from bench.simulate import DaqConfig, simulate_record


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("cmp")
    out = {}
    for case, m_D, spin in (("mistuned", 0.25, 13.0), ("tuned", 0.25, 13.0), ("tuned", 0.25, 14.0)):
        p = with_unbalance(load_case(case), m_D).with_overrides(spin_hz=spin)
        out[(case, spin)] = str(
            write_record(simulate_record(p, config=DaqConfig(duration=2.0)), d / f"{case}-{spin}.h5")
        )
    return out


def test_compare_json_contract_and_text(bench, files, tmp_path):
    doc = bench.json("compare", files[("mistuned", 13.0)], files[("tuned", 13.0)])
    assert doc["planes"]["top"]["reduction_pct"] == pytest.approx(60.3, abs=1.0)
    assert doc["planes"]["bottom"]["reduction_pct"] == pytest.approx(33.6, abs=1.0)
    assert doc["whirl_mode"]["baseline"] == "inverse-cone"
    text = bench(
        "compare", files[("mistuned", 13.0)], files[("tuned", 13.0)], "--plot", str(tmp_path / "o.png")
    )
    assert text.exit_code == 0
    assert "whirl mode: inverse-cone ->" in text.stdout
    assert (tmp_path / "o.png").stat().st_size > 0


def test_compare_refuses_different_speeds(bench, files):
    result = bench("compare", files[("mistuned", 13.0)], files[("tuned", 14.0)])
    bench.assert_error(result, "speeds differ", "--force")
    forced = bench("compare", files[("mistuned", 13.0)], files[("tuned", 14.0)], "--force")
    assert forced.exit_code == 0
    assert "Warning: speeds differ" in forced.stderr


def test_compare_bad_inputs(bench, files, tmp_path):
    (tmp_path / "junk.h5").write_bytes(b"\x89HDF\r\n\x1a\nrubbish")
    bench.assert_error(bench("compare", files[("mistuned", 13.0)], str(tmp_path / "junk.h5")), "junk.h5")
    bench.assert_error(bench("compare", files[("mistuned", 13.0)], str(tmp_path / "absent.h5")), "absent.h5")


def test_reproduce_refuses_an_existing_directory(bench, tmp_path):
    (tmp_path / "summary.md").write_text("old")
    bench.assert_error(bench("reproduce", "-o", str(tmp_path)), "summary.md exists", "--overwrite")
