"""bench.sweep: grids, the Eq. 26 tie, in-process vs a real 2-worker Dask cluster, resume, round trips."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from bench.cases import load_case
from bench.design import evaluate
from bench.errors import BenchError, InputFormatError, OutputExistsError, ParameterError
from bench.model.absorber import rod_length
from bench.sweep import COLUMNS, SweepSpec, default_spec, parse_vary, read_sweep, run_sweep
from bench.sweep import run as sweep_run

SMALL = {"k_a": [35000.0, 40000.0, 45000.0, 50000.0], "d_a": [5.0, 10.0, 20.0]}


class Interrupted(Exception):
    """Stands in for Ctrl-C or a lost connection."""


def _spec(**kwargs) -> SweepSpec:
    base = default_spec(**SMALL)
    return SweepSpec(params=base.params, axes=base.axes, **kwargs)


def test_parse_vary() -> None:
    assert parse_vary("k_a=30000:60000:200")[1][-1] == 60000.0
    assert parse_vary("rod_length=90mm:110mm:3") == ("rod_length", pytest.approx((0.09, 0.1, 0.11)))
    assert parse_vary("m_D=250g,500g") == ("m_D", (0.25, 0.5))
    assert parse_vary("n_rods=6:8") == ("n_rods", (6.0, 7.0, 8.0))
    with pytest.raises(ParameterError, match="unknown key 'spring'"):
        parse_vary("spring=1:2:3")
    with pytest.raises(ParameterError, match="expected KEY=START:STOP:COUNT"):
        parse_vary("k_a")
    with pytest.raises(ParameterError, match=r"bad --vary 'n_rods=7\.5'"):
        parse_vary("n_rods=7.5")
    with pytest.raises(ParameterError, match="bad --vary 'I_P=1kg:2kg:3'"):
        parse_vary("I_P=1kg:2kg:3")  # kg m^2 has no unit spelling: plain numbers only


def test_spec_rules() -> None:
    tuned = load_case("tuned")
    with pytest.raises(ParameterError, match="vary k_a or rod_length, not both"):
        SweepSpec(params=tuned, axes=(("k_a", (4e4,)), ("rod_length", (0.1,))))
    with pytest.raises(ParameterError, match="sweep keys repeat"):
        SweepSpec(params=tuned, axes=(("d_a", (1.0,)), ("d_a", (2.0,))))
    with pytest.raises(ParameterError, match="at least one axis"):
        SweepSpec(params=tuned, axes=())
    with pytest.raises(ParameterError, match="d_a must be >= 0"):
        SweepSpec(params=tuned, axes=(("d_a", (-1.0,)),))


def test_rows_in_grid_order_with_eq26_and_the_evaluation() -> None:
    spec = _spec()
    table = run_sweep(spec).table
    ka, da = "k_a_n_per_m", "d_a_ns_per_m"  # every column name ends in its unit
    assert list(table.columns) == ["point", ka, da, *[c for c in COLUMNS if c != ka]]
    assert_array_equal(table["point"], np.arange(12))
    assert_array_equal(table[ka], np.repeat(SMALL["k_a"], 3))  # the last axis varies fastest
    assert_array_equal(table[da], np.tile(SMALL["d_a"], 4))
    # varying k_a, the rod length follows from Eq. 26 inverted, so the stress is that of these rods
    assert_allclose(table["rod_length_m"], [rod_length(210e9, 2.5e-3, k / 8) for k in table[ka]], rtol=1e-12)
    e = evaluate([spec.point(i) for i in range(12)])
    assert_allclose(table["radius_B_m"], e.radius_B, rtol=0)
    assert_allclose(table["safety_factor"], 1.5e9 / e.rod_stress, rtol=1e-12)
    assert_allclose(table["omega_a_hz"], np.sqrt(table[ka] / 5.0) / (2 * np.pi), rtol=1e-12)
    assert_allclose(table["reduction_B_pct"], 100.0 * e.reduction_B, rtol=1e-12)
    assert_array_equal(table["feasible"], e.rod_stress <= 1.5e9)
    assert set(table["status"]) == {"ok"}


def test_chunking_does_not_change_the_rows() -> None:
    spec = _spec()
    pd.testing.assert_frame_equal(run_sweep(spec, chunk_size=5).table, run_sweep(spec, chunk_size=1000).table)


def test_two_worker_local_cluster_gives_the_in_process_rows() -> None:
    """A real dask.distributed LocalCluster with two worker processes, chunks of 5 points."""
    spec = _spec()
    local = run_sweep(spec, chunk_size=5)
    seen: list[int] = []
    cluster = run_sweep(spec, chunk_size=5, workers=2, progress=lambda done, total: seen.append(done))
    assert cluster.backend == "dask LocalCluster, 2 worker(s)"
    pd.testing.assert_frame_equal(cluster.table, local.table)
    assert seen[0] == 0
    assert seen[-1] == 12
    assert sorted(seen) == seen


def test_resume_after_an_interruption_loses_and_repeats_nothing(tmp_path: Path) -> None:
    spec = _spec()
    out = tmp_path / "grid.parquet"

    def stop_after_two_chunks(done: int, total: int) -> None:
        if done >= 6:
            raise Interrupted

    with pytest.raises(Interrupted):
        run_sweep(spec, output=out, chunk_size=3, progress=stop_after_two_chunks)
    parts = tmp_path / "grid.parquet.parts"
    assert not out.exists()
    assert sorted(p.name for p in parts.iterdir()) == [
        "chunk-000000.npz",
        "chunk-000001.npz",
        "manifest.json",
    ]
    with pytest.raises(ParameterError, match="pass --resume to continue"):
        run_sweep(spec, output=out, chunk_size=3)
    with pytest.raises(ParameterError, match="belongs to a different sweep"):
        run_sweep(spec, output=out, chunk_size=4, resume=True)
    calls = []
    real = sweep_run.evaluate_chunk

    def counting(spec_, start, stop):
        calls.append((start, stop))
        return real(spec_, start, stop)

    sweep_run.evaluate_chunk = counting  # type: ignore[assignment]
    try:
        resumed = run_sweep(spec, output=out, chunk_size=3, resume=True)
    finally:
        sweep_run.evaluate_chunk = real
    assert calls == [(6, 9), (9, 12)]
    assert (resumed.resumed, resumed.computed) == (6, 6)
    assert not parts.exists()
    table = read_sweep(out)
    assert table["point"].is_unique
    pd.testing.assert_frame_equal(table, run_sweep(spec).table, check_like=False)


def test_a_damaged_part_is_recomputed_on_resume(tmp_path: Path) -> None:
    spec = _spec()
    out = tmp_path / "grid.csv"

    def stop_after_two_chunks(done: int, total: int) -> None:
        if done >= 6:
            raise Interrupted

    with pytest.raises(Interrupted):
        run_sweep(spec, output=out, chunk_size=3, progress=stop_after_two_chunks)
    part = tmp_path / "grid.csv.parts" / "chunk-000001.npz"
    part.write_bytes(part.read_bytes()[:100])  # cut short, as by a full disk
    resumed = run_sweep(spec, output=out, chunk_size=3, resume=True)
    assert (resumed.resumed, resumed.computed) == (3, 9)
    pd.testing.assert_frame_equal(read_sweep(out), run_sweep(spec).table, check_like=False)


def test_overwrite_discards_old_parts_and_output_is_not_clobbered(tmp_path: Path) -> None:
    spec = _spec()
    out = tmp_path / "grid.h5"
    with pytest.raises(Interrupted):
        run_sweep(spec, output=out, chunk_size=3, progress=lambda d, t: (_ for _ in ()).throw(Interrupted))
    result = run_sweep(spec, output=out, chunk_size=3, overwrite=True)
    assert (result.resumed, result.computed) == (0, 12)
    with pytest.raises(OutputExistsError, match="--overwrite"):
        run_sweep(spec, output=out)
    with pytest.raises(ParameterError, match="--resume needs the output file"):
        run_sweep(spec, resume=True)
    with pytest.raises(ParameterError, match=r"unknown output format '\.xlsx'"):
        run_sweep(spec, output=tmp_path / "grid.xlsx")
    with pytest.raises(ParameterError, match="chunk size must be >= 1"):
        run_sweep(spec, chunk_size=0)


@pytest.mark.parametrize("suffix", [".parquet", ".h5", ".csv"])
def test_write_read_round_trip(tmp_path: Path, suffix: str) -> None:
    spec = _spec()
    result = run_sweep(spec, output=tmp_path / f"grid{suffix}")
    table = read_sweep(tmp_path / f"grid{suffix}")
    pd.testing.assert_frame_equal(table, result.table, check_dtype=suffix != ".csv")
    if suffix != ".csv":
        assert table.attrs["bench.sweep"] == result.table.attrs["bench.sweep"]
    assert sorted(p.name for p in tmp_path.iterdir()) == [f"grid{suffix}"]  # no parts, no temp files


def test_read_sweep_rejects_other_files(tmp_path: Path) -> None:
    import h5py

    with pytest.raises(InputFormatError, match="not a sweep file"):
        read_sweep(tmp_path / "x.txt")
    with h5py.File(tmp_path / "other.h5", "w") as f:
        f.create_dataset("x", data=[1.0])
    with pytest.raises(InputFormatError, match="no 'sweep' group"):
        read_sweep(tmp_path / "other.h5")


def test_nonlinear_sweep_agrees_with_linear() -> None:
    base = default_spec(rod_length=[0.09, 0.095, 0.1])
    lin = run_sweep(base).table
    non = run_sweep(SweepSpec(params=base.params, axes=base.axes, nonlinear=True)).table
    assert_allclose(non["radius_B_m"], lin["radius_B_m"], rtol=1e-3)
    assert_allclose(non["rod_stress_pa"], lin["rod_stress_pa"], rtol=1e-3)


def test_backend_choice(monkeypatch: pytest.MonkeyPatch) -> None:
    spec = _spec()
    monkeypatch.setattr(sweep_run, "dask_available", lambda: False)
    result = run_sweep(spec, workers=None, chunk_size=3)
    assert result.backend == "in-process"
    assert "dask is not installed" in result.note
    with pytest.raises(BenchError, match=r"pip install '\.\[cluster\]'"):
        run_sweep(spec, workers=2)
    monkeypatch.setattr(sweep_run, "dask_available", lambda: True)
    assert "one chunk" in run_sweep(spec, workers=None).note
    # a small grid of several chunks stays in-process: a cluster would not pay for its start
    small = run_sweep(spec, workers=None, chunk_size=3)
    assert small.backend == "in-process"
    assert "faster in-process" in small.note
    assert sweep_run._backend_for(None, None, 30, 60_000, "linear")[0] == "local"
    assert sweep_run._backend_for(None, None, 30, 60_000 - 10_001, "linear")[0] == "in-process"
    assert sweep_run._backend_for(None, None, 250, 10_000, "nonlinear")[0] == "local"
    assert sweep_run._backend_for(None, None, 60, 3_000, "nonlinear")[0] == "in-process"
