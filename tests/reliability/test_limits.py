"""Sizes, plausibility, degenerate records, stability and round trips (issue 16, classes 7-10).

Every case is refused before any computation in one line with exit status 2 (or, for stability,
carried by the result); none reaches an internal error.
"""

import dataclasses

import numpy as np
import pytest
import scipy.linalg
from click.testing import CliRunner
from reliability_harness import assert_one_line_error

from bench.cases import load_case, with_unbalance
from bench.cli import cli
from bench.errors import StabilityError
from bench.model import steady
from bench.model.linear import linear_system
from bench.records import read_record, write_record
from bench.sweep.grid import default_spec
from bench.sweep.run import run_sweep
from bench.sweep.store import parts_dir


def _bench(*args: str):
    return CliRunner().invoke(cli, list(args), catch_exceptions=False)


# ------------------------------------------------------------------------- sizes and plausibility


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["response", "--case", "tuned", "--unbalance", "1e9kg"], "m_D = 1e+09 kg is implausible"),
        (["response", "--case", "tuned", "--spin", "1e9Hz"], "spin_hz = 1e+09 Hz is implausible"),
        (["response", "--case", "tuned", "--set", "rod_length=1e9"], "rod_length = 1e+09 m is implausible"),
        (["response", "--case", "tuned", "--set", "rod_length=0"], "rod_length must be > 0"),
        (["response", "--case", "tuned", "--set", "k_a=0"], "k_a must be > 0"),
        (["response", "--case", "tuned", "--set", "k_a=1e999"], "finite"),
        (["campbell", "--case", "tuned", "--sweep", "1:30:100000000"], "at most 100,000"),
        (["response", "--case", "tuned", "--sweep", "1:30:100000000"], "at most 100,000"),
        (["record", "--case", "mistuned", "--seed", str(2**70), "-o", "s.h5"], "--seed"),
    ],
)
def test_implausible_sizes_are_refused_up_front(tmp_path, monkeypatch, args, needle):
    monkeypatch.chdir(tmp_path)
    result = _bench(*args)
    assert_one_line_error(result.exit_code, result.stdout, result.stderr, needle)
    assert list(tmp_path.iterdir()) == []


def test_implausible_values_in_a_case_file_are_refused(tmp_path):
    text = (load_case.__globals__["_cases_dir"]() / "mistuned.toml").read_text(encoding="utf-8")
    path = tmp_path / "big.toml"
    path.write_text(text.replace("m_D = ", "m_D = 1e9 # ", 1), encoding="utf-8")
    result = _bench("response", "--case", str(path))
    assert_one_line_error(result.exit_code, result.stdout, result.stderr, "m_D = 1e+09 kg is implausible")


# ---------------------------------------------------------------------------- degenerate records


@pytest.fixture(scope="module")
def full_record(tmp_path_factory):
    from bench.simulate import simulate_record

    return simulate_record(load_case("mistuned"), seed=1)


@pytest.mark.parametrize(
    ("make", "extra", "needle"),
    [
        (lambda r: dataclasses.replace(r, data=np.zeros_like(r.data), codes=None), [], "no 1X found"),
        (lambda r: dataclasses.replace(r, data=r.data[:10], codes=None, truth=None), [], "too few"),
        (lambda r: r, ["--speed", "1e-9Hz"], "revolutions"),
        (lambda r: r, ["--speed", "0.01Hz"], "revolutions"),
    ],
)
def test_orbits_of_nothing_are_refused(tmp_path, full_record, make, extra, needle):
    rec = make(full_record)
    if rec.truth is not None and rec.truth.sensor_displacement.shape[0] != rec.n_samples:
        rec = dataclasses.replace(rec, truth=None)
    path = write_record(rec, tmp_path / "r.h5")
    result = _bench("orbits", str(path), *extra)
    assert_one_line_error(result.exit_code, result.stdout, result.stderr, needle)


# ---------------------------------------------------------------------------------------- stability


def test_floquet_multipliers_match_the_linear_monodromy():
    """At a tiny unbalance the orbit is the equilibrium: its multipliers are eig(expm(A T))."""
    p = with_unbalance(load_case("tuned"), 1e-6)
    ss = steady.periodic_steady_state(p)
    lin = np.linalg.eigvals(scipy.linalg.expm(linear_system(p).state_matrix(p.spin) / p.spin_hz))
    np.testing.assert_allclose(np.sort(np.abs(ss.floquet_multipliers)), np.sort(np.abs(lin)), atol=1e-6)
    assert ss.stable is True
    solver = ss.to_dict()
    assert solver["stable"] is True
    assert solver["floquet_max_abs"] < 1
    assert len(solver["floquet_multipliers_re"]) == 2 * p.n_dof


def test_paper_cases_are_stable_and_say_so():
    for case in ("mistuned", "tuned"):
        ss = steady.periodic_steady_state(with_unbalance(load_case(case), 0.5))
        assert ss.stable is True
        assert "largest Floquet multiplier" in ss.message


def test_an_unstable_orbit_is_refused_unless_allowed(monkeypatch):
    p = with_unbalance(load_case("tuned"), 0.5)
    monkeypatch.setattr(steady, "floquet_multipliers", lambda *a, **k: np.array([1.066, 0.5]))
    with pytest.raises(StabilityError, match=r"unstable \(largest Floquet multiplier 1.0660 > 1\)"):
        steady.periodic_steady_state(p)
    ss = steady.periodic_steady_state(p, allow_unstable=True)
    assert ss.stable is False


def test_harmonic_balance_failure_names_no_method_the_cli_lacks():
    p = with_unbalance(load_case("tuned"), 0.5)
    with pytest.raises(Exception, match="did not converge") as err:
        steady.periodic_steady_state(p, max_iterations=1, tol=1e-300)
    assert "shooting" not in str(err.value)


# ------------------------------------------------------------------------------------- round trips


@pytest.mark.parametrize("unit", ["m/s^2\nX", "m/s\t^2", " m/s^2"])
@pytest.mark.parametrize("fmt", ["csv", "lvm"])
def test_export_refuses_what_import_would_not_read_back(tmp_path, full_record, unit, fmt):
    channels = tuple(dataclasses.replace(c, unit=unit) for c in full_record.channels)
    path = write_record(dataclasses.replace(full_record, channels=channels, truth=None), tmp_path / "u.h5")
    result = _bench("export", str(path), "--format", fmt, "-o", str(tmp_path / f"u.{fmt}"))
    assert_one_line_error(result.exit_code, result.stdout, result.stderr, "cannot carry")
    assert not (tmp_path / f"u.{fmt}").exists()


@pytest.mark.parametrize("unit", ['m/s"2', "m/s,2", "µm/s²", "m/s;2"])
def test_export_of_odd_units_imports_back(tmp_path, full_record, unit):
    channels = tuple(dataclasses.replace(c, unit=unit) for c in full_record.channels)
    path = write_record(dataclasses.replace(full_record, channels=channels, truth=None), tmp_path / "u.h5")
    for fmt in ("csv", "lvm"):
        assert _bench("export", str(path), "--format", fmt, "-o", str(tmp_path / f"u.{fmt}")).exit_code == 0
        back = tmp_path / f"back-{fmt}.h5"
        result = _bench("import", str(tmp_path / f"u.{fmt}"), "-o", str(back))
        assert result.exit_code == 0, result.stderr
        assert read_record(back).channels[0].unit == unit


def _spec():
    return default_spec(k_a=[40000.0, 45000.0, 50000.0, 55000.0], d_a=[10.0, 20.0])


def test_sweep_resume_redoes_a_part_copied_from_another_chunk(tmp_path):
    out = tmp_path / "s.csv"
    reference = run_sweep(_spec(), output=tmp_path / "ref.csv", chunk_size=2).table
    parts = parts_dir(out)

    def interrupt_after_two(done, total):
        if done >= 4:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_sweep(_spec(), output=out, chunk_size=2, progress=interrupt_after_two)
    chunks = sorted(parts.glob("chunk-*.npz"))
    assert len(chunks) == 2
    chunks[1].write_bytes(chunks[0].read_bytes())  # chunk 1 replaced by a copy of chunk 0
    result = run_sweep(_spec(), output=out, chunk_size=2, resume=True)
    assert result.resumed == 2  # chunk 0 kept, the copy detected and chunk 1 recomputed
    np.testing.assert_array_equal(result.table["point"], reference["point"])
    np.testing.assert_allclose(result.table["radius_B_m"], reference["radius_B_m"])
    assert not parts.exists()


def test_sweep_failing_before_its_first_part_leaves_no_parts_folder(tmp_path, monkeypatch):
    import bench.sweep.run as run

    def broken(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(run, "evaluate_chunk", broken)
    with pytest.raises(OSError, match="No space"):
        run_sweep(_spec(), output=tmp_path / "s.csv", chunk_size=2)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    "args",
    [
        ["sweep", "--case", "tuned", "--vary", "k_a=30000:60000:100000", "--vary", "d_a=5:100:100000"],
        ["design", "--case", "tuned", "--length", "80mm:160mm:10000000"],
    ],
)
def test_huge_grids_need_yes_and_say_their_size(tmp_path, monkeypatch, args):
    monkeypatch.chdir(tmp_path)
    result = _bench(*args)
    assert_one_line_error(result.exit_code, result.stdout, result.stderr, "points: about", "--yes")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    ("times", "needle"),
    [(("0", "1e999", "2e999"), "too large"), (("0", "1e-300", "2e-300"), "too large"),
     (("0", "1e300", "2e300"), "sample_rate must lie between")],
)  # fmt: skip
def test_absurd_time_columns_are_one_line(tmp_path, times, needle):
    path = tmp_path / "t.csv"
    path.write_text(
        "time,a,b\n" + "".join(f"{t},{i},{i + 1}\n" for i, t in enumerate(times)), encoding="utf-8"
    )
    result = _bench("import", str(path), "-o", str(tmp_path / "t.h5"))
    assert_one_line_error(result.exit_code, result.stdout, result.stderr, needle)
    assert not (tmp_path / "t.h5").exists()
