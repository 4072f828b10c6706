"""``bench sweep --scheduler`` against a real cluster: a ``dask scheduler`` and two ``dask worker`` processes
started here (separate processes, TCP on the loopback), a worker killed mid-sweep (the sweep completes, no
point lost or repeated), and a client killed mid-sweep then resumed.

Robust by construction: the scheduler picks a free port and writes it to a scheduler file; every wait has
a deadline; each process started is killed in ``finally``; "mid-sweep" is observed (finished chunks in
``<output>.parts``, no output yet), not guessed from a sleep.
"""

import contextlib
import json
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pandas as pd
import pytest

pytest.importorskip("distributed")

from bench.cases import load_case
from bench.sweep import SweepSpec, parse_vary, read_sweep, run_sweep

#: the dask and bench command-line tools of this environment
DASK = [str(Path(sys.executable).with_name("dask"))]
BENCH = str(Path(sys.executable).with_name("bench"))
#: a nonlinear grid of 400 points in chunks of 4: 100 tasks, a few seconds on two workers
VARY = "rod_length=90mm:97.98mm:400"
GRID = ("--case", "tuned", "--vary", VARY, "--nonlinear", "--chunk-size", "4")
DEADLINE_S = 45.0


def _wait(condition, what: str, timeout: float = DEADLINE_S) -> None:
    end = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > end:
            raise AssertionError(f"timed out after {timeout:g} s waiting for {what}")
        time.sleep(0.02)


def _stop(process: subprocess.Popen) -> None:
    """Kill a process started here (if it still runs), reap it and close its pipes."""
    if process.poll() is None:
        process.kill()
    with contextlib.suppress(subprocess.TimeoutExpired):  # the kernel reaps it eventually
        process.wait(timeout=10)
    for stream in (process.stdout, process.stderr):
        if stream is not None:
            stream.close()


@pytest.fixture
def cluster(tmp_path: Path) -> Iterator[tuple[str, list[subprocess.Popen]]]:
    """A scheduler and two single-threaded workers (no nanny: a killed worker stays dead)."""
    if not (Path(DASK[0]).exists() and Path(BENCH).exists()):
        pytest.skip("the dask or bench command-line tool is not installed beside this Python")
    from distributed import Client

    env = {**os.environ, "DASK_DISTRIBUTED__WORKER__PROFILE__ENABLED": "False"}
    started: list[subprocess.Popen] = []
    files = []
    scheduler_file = tmp_path / "scheduler.json"
    logs = tmp_path / "logs"
    logs.mkdir()

    def start(name: str, *args: str) -> subprocess.Popen:
        log = (logs / f"{name}.log").open("wb")
        files.append(log)
        process = subprocess.Popen([*DASK, *args], stdout=log, stderr=subprocess.STDOUT, env=env)
        started.append(process)
        return process

    try:
        start(
            "scheduler", "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
            "--scheduler-file", str(scheduler_file),
        )  # fmt: skip
        _wait(lambda: scheduler_file.exists() and scheduler_file.stat().st_size > 0, "the scheduler file")
        address = json.loads(scheduler_file.read_text())["address"]
        worker = ("worker", address, "--nthreads", "1", "--no-nanny", "--no-dashboard", "--host", "127.0.0.1")
        workers = [start(f"worker{i}", *worker, "--name", f"w{i}") for i in range(2)]
        with Client(address, timeout="20s") as client:
            client.wait_for_workers(2, timeout=DEADLINE_S)
        yield address, workers
    finally:
        for process in reversed(started):
            _stop(process)
        for log in files:
            log.close()


def _sweep(address: str, out: Path, *extra: str) -> subprocess.Popen:
    """``bench sweep`` in its own process: the client."""
    command = [BENCH, "sweep", *GRID, "--scheduler", address, "-o", str(out)]
    return subprocess.Popen(
        [*command, *extra, "--json"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )


def _parts(out: Path) -> int:
    folder = out.with_name(out.name + ".parts")
    return len(list(folder.glob("chunk-*.npz"))) if folder.is_dir() else 0


@pytest.fixture(scope="module")
def expected() -> pd.DataFrame:
    """The same grid in-process."""
    tuned = load_case("tuned")
    spec = SweepSpec(params=tuned, axes=(parse_vary(VARY),), nonlinear=True, reference=load_case("mistuned"))
    return run_sweep(spec, chunk_size=4).table


def _same_rows(table: pd.DataFrame, expected: pd.DataFrame) -> None:
    assert table["point"].tolist() == list(range(len(expected)))  # none lost, none repeated
    pd.testing.assert_frame_equal(table, expected, check_exact=False, rtol=1e-9)


def test_a_worker_killed_mid_sweep_loses_and_repeats_nothing(cluster, tmp_path: Path, expected) -> None:
    address, workers = cluster
    out = tmp_path / "grid.parquet"
    client = _sweep(address, out)
    try:
        _wait(lambda: _parts(out) >= 2 or client.poll() is not None, "the first finished chunks")
        assert client.poll() is None, client.communicate()  # still running: mid-sweep
        assert not out.exists()
        workers[0].send_signal(signal.SIGKILL)
        workers[0].wait(timeout=10)
        stdout, stderr = client.communicate(timeout=DEADLINE_S)
    finally:
        _stop(client)
    assert client.returncode == 0, stderr
    doc = json.loads(stdout)
    assert doc["backend"].startswith(f"dask scheduler {address}")
    assert (doc["computed"], doc["resumed"]) == (400, 0)
    _same_rows(read_sweep(out), expected)


def test_a_killed_client_resumes_where_it_stopped(cluster, tmp_path: Path, expected) -> None:
    address, _ = cluster
    out = tmp_path / "grid.h5"
    client = _sweep(address, out)
    try:
        _wait(lambda: _parts(out) >= 3 or client.poll() is not None, "the first finished chunks")
        assert client.poll() is None, client.communicate()
        client.send_signal(signal.SIGKILL)
        client.wait(timeout=10)
    finally:
        _stop(client)
    kept = _parts(out)
    assert 3 <= kept < 100
    assert not out.exists()
    again = _sweep(address, out, "--resume")
    try:
        stdout, stderr = again.communicate(timeout=DEADLINE_S)
    finally:
        _stop(again)
    assert again.returncode == 0, stderr
    doc = json.loads(stdout)
    assert doc["resumed"] >= 4 * kept - 4  # every chunk found (the last may have been cut short)
    assert doc["resumed"] + doc["computed"] == 400
    _same_rows(read_sweep(out), expected)
