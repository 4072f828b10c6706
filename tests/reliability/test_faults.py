"""Fault suite (issue 16): damaged records, kills during a write, two writers, ``ulimit -f``, FIFOs.

Each case asserts the promise "bad input or a failing machine: one line ``Error: ...``, exit status 2,
no traceback, nothing left behind". Cases that need a process of their own (signals, resource limits)
run ``bench`` in a subprocess; the rest run in-process through click's runner.
"""

import multiprocessing
import os
import resource
import shutil
import signal
import subprocess
import time
from pathlib import Path

import h5py
import numpy as np
import pytest
from click.testing import CliRunner
from reliability_harness import BENCH, assert_one_line_error, run_bench

from bench.cli import cli
from bench.errors import BenchError, OutputExistsError
from bench.outputs import TMP_MARK, write_atomic
from bench.records import read_record, write_record


def _info(path: Path):
    return CliRunner().invoke(cli, ["info", str(path)], catch_exceptions=False)


def _damage(src: Path, dst: Path, edit) -> Path:
    shutil.copyfile(src, dst)
    with h5py.File(dst, "r+") as f:
        edit(f)
    return dst


def _chunk_offset(path: Path, dataset: str) -> int:
    with h5py.File(path, "r") as f:
        return int(f[dataset].id.get_chunk_info(0).byte_offset)


# ----------------------------------------------------------------------------------- damaged records


def _set_attr(where: str, key: str, value):
    def edit(f):
        f[where].attrs[key] = value

    return edit


def _del(name: str):
    def edit(f):
        del f[name]

    return edit


def _retype(name: str, data):
    def edit(f):
        del f[name]
        f[name] = data

    return edit


def _soft_loop(f):
    f["metadata"]["loop"] = h5py.SoftLink("/metadata/loop")


def _hard_loop(f):
    f["metadata/case"]["up"] = f["metadata"]


def _huge_empty(f):
    for name in f.attrs["channel_names"]:
        del f["channels"][name]["data"]
        f["channels"][name].create_dataset("data", shape=(2**33,), dtype="f8", chunks=(2**20,))
    f.attrs["n_samples"] = 2**33


DAMAGE = {
    "deleted data": (_del("channels/top-x/data"), "top-x/data is missing"),
    "data retyped to text": (
        _retype("channels/top-x/data", np.array(["a"] * 500, dtype="S1")),
        "not numbers",
    ),
    "data reshaped": (_retype("channels/top-x/data", np.zeros((250, 2))), "has shape (250, 2)"),
    "data a group": (
        lambda f: (_del("channels/top-x/data")(f), f["channels/top-x"].create_group("data")),
        "not a dataset",
    ),
    "unit an integer": (_set_attr("channels/top-x", "unit", 3), "unit must be text"),
    "axis x": (_set_attr("channels/top-x", "axis", "x"), "axis must hold 3 numbers"),
    "2-element position": (_set_attr("channels/top-x", "position_m", [0.1, 0.2]), "position_m must hold 3"),
    "NaN position": (_set_attr("channels/top-x", "position_m", [0.1, np.nan, 0.2]), "must be finite"),
    "inf delay": (_set_attr("channels/top-x", "delay_s", np.inf), "delay_s must be finite"),
    "NaN start time": (_set_attr("/", "start_time_s", np.nan), "start_time_s must be finite"),
    "NaN unbalance": (_set_attr("/", "unbalance_kg", np.nan), "unbalance_kg must be finite"),
    "negative spin": (_set_attr("/", "spin_hz", -13.0), "spin_hz must be > 0"),
    "iepe_tau_s x": (_set_attr("chain", "iepe_tau_s", "x"), "iepe_tau_s must be a number"),
    "inf cutoff": (_set_attr("chain", "filter_cutoff_hz", np.inf), "filter_cutoff_hz must be finite"),
    "chain retyped": (_retype("chain", np.zeros(3)), "/chain is a Dataset, not a group"),
    "zero samples": (_set_attr("/", "n_samples", 0), "no samples"),
    "n_samples text": (_set_attr("/", "n_samples", "many"), "n_samples must be a whole number"),
    "no channel_names": (lambda f: f.attrs.__delitem__("channel_names"), "channel_names"),
    "hard-link loop": (_hard_loop, "nested more than"),
    "empty chunked 2^33": (_huge_empty, "stores only"),
    "truth deleted": (_del("truth/plane_displacement"), "plane_displacement is missing"),
}


@pytest.mark.parametrize("name", list(DAMAGE))
def test_damaged_record_is_one_line(tmp_path, small_record, name):
    edit, needle = DAMAGE[name]
    path = _damage(small_record, tmp_path / "d.h5", edit)
    result = _info(path)
    assert_one_line_error(result.exit_code, result.stdout, result.stderr, "damaged record", needle)


def test_soft_link_loop_in_metadata_is_skipped_or_refused(tmp_path, small_record):
    path = _damage(small_record, tmp_path / "d.h5", _soft_loop)
    rec = read_record(path)  # soft links are not followed: the record still reads
    assert "loop" not in rec.metadata


def test_truncated_record(tmp_path, small_record):
    raw = small_record.read_bytes()
    for size in (0, 8, 100, len(raw) // 2, len(raw) - 1):
        path = tmp_path / f"t{size}.h5"
        path.write_bytes(raw[:size])
        result = _info(path)
        assert result.exit_code == 2, (size, result.stderr)
        assert len(result.stderr.splitlines()) == 1, result.stderr
        assert "Traceback" not in result.stderr
        assert "internal error" not in result.stderr


def test_flipped_sample_bytes_fail_the_checksum(tmp_path, small_record):
    offset = _chunk_offset(small_record, "channels/top-x/data")
    raw = bytearray(small_record.read_bytes())
    raw[offset + 64] ^= 0x04
    path = tmp_path / "flip.h5"
    path.write_bytes(bytes(raw))
    result = _info(path)
    assert_one_line_error(result.exit_code, result.stdout, result.stderr, "damaged record", "Fletcher-32")


def test_records_without_checksums_still_open(tmp_path, small_record):
    """Records written before issue 16 have no Fletcher-32 filter: they read as before."""
    old = tmp_path / "old.h5"
    shutil.copyfile(small_record, old)
    with h5py.File(old, "r+") as f:
        for name in f.attrs["channel_names"]:
            g = f["channels"][name]
            data, unit = g["data"][...], g["data"].attrs["unit"]
            del g["data"]
            g.create_dataset("data", data=data).attrs["unit"] = unit
            assert not g["data"].fletcher32
    np.testing.assert_array_equal(read_record(old).data, read_record(small_record).data)


# -------------------------------------------------------------------------------- paths, side files


@pytest.fixture
def fifo(tmp_path):
    path = tmp_path / "pipe"
    os.mkfifo(path)
    return path


@pytest.mark.parametrize(
    "args",
    [
        ["info", "{fifo}"],
        ["import", "{fifo}", "-o", "out.h5"],
        ["orbits", "{fifo}"],
        ["import", "datasets/examples/washer-4ch.lvm", "--channels", "{fifo}", "-o", "out.h5"],
        ["response", "--case", "{fifo}"],
        ["info", "/dev/zero"],
        ["import", "datasets/examples/washer-4ch.lvm", "--channels", "/dev/zero", "-o", "out.h5"],
        ["info", "{dir}"],
        ["info", "{loop}"],
        ["info", "{file}/child.h5"],
        ["info", "{long}"],
    ],
)
def test_not_a_regular_file_is_refused_before_reading(tmp_path, fifo, args):
    repo = Path(__file__).resolve().parents[2]
    loop = tmp_path / "loop"
    loop.symlink_to(loop)
    plain = tmp_path / "plain"
    plain.write_text("x")
    values = {"fifo": fifo, "dir": tmp_path, "loop": loop, "file": plain, "long": "x" * 5000}
    argv = [
        a.format(**values) if "{" in a else str(repo / a) if a.startswith("datasets/") else a for a in args
    ]
    out = tmp_path / "work"
    out.mkdir()
    proc = run_bench(*argv, cwd=out, timeout=60)  # a FIFO used to block the import's hashing thread
    assert_one_line_error(proc.returncode, proc.stdout, proc.stderr)
    assert list(out.iterdir()) == []


@pytest.mark.skipif(os.geteuid() == 0, reason="root reads files without read permission")
def test_unreadable_file(tmp_path, small_record):
    path = tmp_path / "r.h5"
    shutil.copyfile(small_record, path)
    path.chmod(0)
    result = _info(path)
    assert_one_line_error(result.exit_code, result.stdout, result.stderr, "permission denied")


# ------------------------------------------------------------------------------------------- writing


def _limit_file_size(limit: int):
    def preexec():
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    return preexec


@pytest.mark.parametrize("command", [["record", "--case", "mistuned", "-o", "m.h5"],
                                     ["import", "{lvm}", "-o", "m.h5"]])  # fmt: skip
def test_file_size_limit_is_one_line_and_leaves_nothing(tmp_path, command):
    lvm = Path(__file__).resolve().parents[2] / "datasets/examples/washer-4ch.lvm"
    argv = [a.format(lvm=lvm) for a in command]
    proc = run_bench(*argv, cwd=tmp_path, preexec_fn=_limit_file_size(20_000))
    assert_one_line_error(proc.returncode, proc.stdout, proc.stderr, "cannot write", "File too large")
    assert list(tmp_path.iterdir()) == []


def test_disk_full_is_one_line_and_leaves_nothing(tmp_path):
    def full(tmp: Path) -> None:
        tmp.write_bytes(b"half")
        raise OSError(28, "No space left on device")

    with pytest.raises(BenchError, match="No space left on device"):
        write_atomic(tmp_path / "a.h5", full, overwrite=False)
    assert list(tmp_path.iterdir()) == []


def test_input_that_shrinks_while_read(tmp_path, monkeypatch):
    """A text export is read as one copy of its bytes, never through a map of the file (a map of a file
    truncated while it is read raises SIGBUS): with mmap unavailable, a large import still works."""
    import mmap

    from bench.replay import import_file

    class NoMap(mmap.mmap):  # still a type: pandas asks isinstance(handle, mmap.mmap)
        def __new__(cls, *args, **kwargs):
            raise AssertionError("the file was memory-mapped")

    monkeypatch.setattr(mmap, "mmap", NoMap)
    path = tmp_path / "big.csv"
    path.write_text("t,a\n" + "".join(f"{i / 1000},{i % 7}\n" for i in range(200_000)))
    record = import_file(path)
    assert record.n_samples == 200_000


# ---------------------------------------------------------------------------------- no clobbering


def _slow_writer(target: str, start: float, queue) -> None:
    def write(tmp: Path) -> None:
        tmp.write_text(str(os.getpid()))
        time.sleep(0.2)  # both writers are past the existence check before either publishes

    time.sleep(max(0.0, start - time.time()))
    try:
        write_atomic(target, write, overwrite=False)
        queue.put("ok")
    except OutputExistsError:
        queue.put("exists")


def test_two_writers_never_both_succeed(tmp_path):
    ctx = multiprocessing.get_context("fork")
    for trial in range(12):
        target = tmp_path / f"out{trial}.txt"
        queue = ctx.Queue()
        start = time.time() + 0.3
        procs = [ctx.Process(target=_slow_writer, args=(str(target), start, queue)) for _ in range(2)]
        for p in procs:
            p.start()
        for p in procs:
            p.join(30)
        outcomes = sorted(queue.get(timeout=5) for _ in procs)
        assert outcomes == ["exists", "ok"], (trial, outcomes)
        assert [p.name for p in tmp_path.iterdir() if TMP_MARK in p.name] == []


def test_a_file_created_meanwhile_is_not_replaced(tmp_path):
    target = tmp_path / "o.txt"

    def write(tmp: Path) -> None:
        tmp.write_text("mine")
        target.write_text("theirs")  # another process publishes first

    with pytest.raises(OutputExistsError, match="another process"):
        write_atomic(target, write, overwrite=False)
    assert target.read_text() == "theirs"
    assert list(tmp_path.iterdir()) == [target]


def test_failed_run_leaves_no_output_it_created(tmp_path, small_record):
    plot = tmp_path / "o.png"
    result = CliRunner().invoke(
        cli, ["orbits", str(small_record), "--plot", str(plot), "--csv", str(plot)], catch_exceptions=False
    )
    assert result.exit_code == 2, result.stderr
    assert result.stderr.splitlines()[-1].startswith("Error: "), result.stderr  # after the record's warnings
    assert not plot.exists()  # the figure written before the failure is removed


# ------------------------------------------------------------------------------------------- kills

#: a ``bench record`` whose HDF5 write pauses (after creating its temporary file) until it is signalled
SLOW_RECORD = (
    "import sys, time\n"
    "import bench.records as r\n"
    "real = r.create_checked\n"
    "def slow(*a, **k):\n"
    "    print('WRITING', flush=True); time.sleep(60); return real(*a, **k)\n"
    "r.create_checked = slow\n"
    "from bench.cli import main\n"
    "sys.argv = ['bench', 'record', '--case', 'mistuned', '-o', 'm.h5']\n"
    "main()\n"
)


def _start_slow_record(cwd: Path) -> subprocess.Popen:
    proc = subprocess.Popen(
        [BENCH[0], "-c", SLOW_RECORD], cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    assert proc.stdout is not None
    assert proc.stdout.readline().strip() == "WRITING"
    assert [p for p in cwd.iterdir() if TMP_MARK in p.name]  # the temporary exists now
    return proc


@pytest.mark.parametrize(("sig", "code"), [(signal.SIGTERM, 143), (signal.SIGHUP, 129), (signal.SIGINT, 1)])
def test_terminating_signals_remove_the_temporary(tmp_path, sig, code):
    proc = _start_slow_record(tmp_path)
    proc.send_signal(sig)
    _, stderr = proc.communicate(timeout=60)
    assert proc.returncode == code, stderr
    assert "Traceback" not in stderr
    assert len(stderr.strip().splitlines()) == 1, stderr
    assert list(tmp_path.iterdir()) == []


def test_sigkill_leftover_is_cleaned_by_the_next_write(tmp_path):
    proc = _start_slow_record(tmp_path)
    proc.kill()
    proc.communicate(timeout=60)
    leftovers = [p.name for p in tmp_path.iterdir()]
    assert len(leftovers) == 1
    assert leftovers[0].startswith(f".m.h5{TMP_MARK}{proc.pid}.")
    done = run_bench("record", "--case", "mistuned", "-o", "m.h5", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.h5"]
    write_record(read_record(tmp_path / "m.h5"), tmp_path / "again.h5")  # the new file is whole


# ----------------------------------------------------------------------------------- usage errors


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["frobnicate"], "No such command 'frobnicate'"),
        (["response", "--bogus"], "No such option '--bogus'"),
        (["info", "a.h5", "b.h5"], "unexpected extra argument"),
        (["record"], "Missing option '--case'"),
    ],
)
def test_usage_errors_are_one_line(args, needle):
    result = CliRunner().invoke(cli, args, catch_exceptions=False)
    assert_one_line_error(result.exit_code, result.stdout, result.stderr, needle)


def test_bench_alone_still_shows_the_help():
    result = CliRunner().invoke(cli, [], catch_exceptions=False)
    assert "Usage:" in result.output
    assert "Commands:" in result.output


def test_a_bug_is_an_internal_error_with_the_traceback_only_under_v(monkeypatch):
    import bench.cli.info as info

    def broken(path, **kwargs):
        raise ZeroDivisionError("float division by zero")

    monkeypatch.setattr("bench.inputs.open_input", broken)
    assert info  # the command module is imported lazily; patch where it looks the function up
    quiet = CliRunner().invoke(cli, ["info", "x.h5"], catch_exceptions=False)
    assert quiet.exit_code == 2
    assert quiet.stderr.splitlines() == [
        "Error: internal error: ZeroDivisionError: float division by zero (a bug in bench; rerun with -v "
        "for the traceback and report it)"
    ]
    loud = CliRunner().invoke(cli, ["info", "x.h5", "-v"], catch_exceptions=False)
    assert loud.exit_code == 2
    assert "Traceback" in loud.stderr
    assert loud.stderr.splitlines()[-1].startswith("Error: internal error: ZeroDivisionError")


@pytest.mark.parametrize("suffix", [".h5", ".csv"])
def test_sweep_under_a_file_size_limit_leaves_no_parts(tmp_path, suffix):
    proc = run_bench(
        "sweep", "--case", "tuned", "--vary", "k_a=30000:60000:2000", "-o", f"s{suffix}",
        cwd=tmp_path, preexec_fn=_limit_file_size(20_000),
    )  # fmt: skip
    assert_one_line_error(proc.returncode, proc.stdout, proc.stderr, "File too large")
    assert list(tmp_path.iterdir()) == []


def test_a_reader_that_goes_away_keeps_the_output_and_says_nothing(tmp_path):
    # ``bench record ... | head -1``: the pipe's read end is closed before bench writes a byte, so every
    # print fails with EPIPE; the record is complete and must stay, with no "Error: Broken pipe"
    read_end, write_end = os.pipe()
    os.close(read_end)
    try:
        proc = subprocess.run(
            [*BENCH, "record", "--case", "mistuned", "-o", "m.h5"],
            cwd=tmp_path, stdout=write_end, stderr=subprocess.PIPE, text=True, timeout=120, check=False,
        )  # fmt: skip
    finally:
        os.close(write_end)
    assert proc.returncode == 141, proc.stderr
    assert proc.stderr == ""
    assert read_record(tmp_path / "m.h5").n_samples == 3000
    assert not [p for p in tmp_path.iterdir() if TMP_MARK in p.name]
