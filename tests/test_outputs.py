"""bench.outputs: atomic writes, refusal to clobber, clean-up on failure, strict JSON."""

import json
import os
from pathlib import Path

import numpy as np
import pytest

from bench.errors import BenchError, OutputExistsError
from bench.outputs import check_output, json_dumps, write_atomic, write_text_atomic


def test_write_creates_parents_and_leaves_no_temp_file(tmp_path: Path) -> None:
    target = tmp_path / "a" / "b" / "out.txt"
    seen: list[Path] = []

    def writer(tmp: Path) -> None:
        seen.append(tmp)
        tmp.write_text("data", encoding="utf-8")

    assert write_atomic(target, writer, overwrite=False) == target
    assert target.read_text(encoding="utf-8") == "data"
    assert list(target.parent.iterdir()) == [target]
    (tmp,) = seen
    assert tmp.parent == target.parent
    assert tmp.name.startswith(f".out.txt.bench-tmp.{os.getpid()}.")
    assert tmp.suffix == ".txt"  # the real suffix, so matplotlib picks the format


def test_refuses_existing_file(tmp_path: Path) -> None:
    target = tmp_path / "out.txt"
    target.write_text("old", encoding="utf-8")
    with pytest.raises(OutputExistsError, match=r"out\.txt exists; pass --overwrite to replace it"):
        write_text_atomic(target, "new", overwrite=False)
    assert target.read_text(encoding="utf-8") == "old"
    with pytest.raises(OutputExistsError, match="exists"):
        check_output(target, overwrite=False)


def test_overwrite_replaces(tmp_path: Path) -> None:
    target = tmp_path / "out.txt"
    target.write_text("old", encoding="utf-8")
    write_text_atomic(target, "new", overwrite=True)
    assert target.read_text(encoding="utf-8") == "new"
    assert list(tmp_path.iterdir()) == [target]


def test_directory_refused(tmp_path: Path) -> None:
    with pytest.raises(OutputExistsError, match="is a directory"):
        write_text_atomic(tmp_path, "x", overwrite=True)


def test_a_device_a_fifo_or_a_path_under_a_file_is_refused(tmp_path: Path) -> None:
    """``-o /dev/null --overwrite`` (as root) replaced the device with a regular file, as it does a
    FIFO (tested: a device is not made here). A path under a file failed as 'cannot write ...: File
    exists'."""
    fifo = tmp_path / "pipe.csv"
    os.mkfifo(fifo)
    with pytest.raises(OutputExistsError, match="is not a regular file"):
        write_text_atomic(fifo, "x", overwrite=True)
    assert fifo.is_fifo()
    (tmp_path / "a.csv").write_text("kept")
    for target in (tmp_path / "a.csv" / "x.csv", tmp_path / "a.csv" / "sub" / "x.csv"):
        with pytest.raises(OutputExistsError, match=r"a.csv is not a directory"):
            check_output(target, overwrite=False)
    assert (tmp_path / "a.csv").read_text() == "kept"


def test_writer_failure_cleans_up_and_keeps_old_file(tmp_path: Path) -> None:
    target = tmp_path / "out.png"
    target.write_bytes(b"old")

    def failing(tmp: Path) -> None:
        tmp.write_bytes(b"half")
        raise RuntimeError("writer broke")

    with pytest.raises(RuntimeError, match="writer broke"):
        write_atomic(target, failing, overwrite=True)
    assert target.read_bytes() == b"old"
    assert list(tmp_path.iterdir()) == [target]


def test_writer_failure_without_old_file(tmp_path: Path) -> None:
    def failing(tmp: Path) -> None:
        raise ValueError("nope")

    with pytest.raises(ValueError, match="nope"):
        write_atomic(tmp_path / "new.txt", failing, overwrite=False)
    assert list(tmp_path.iterdir()) == []


def test_unwritable_parent_is_a_bench_error(tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("", encoding="utf-8")
    with pytest.raises(BenchError, match="cannot write"):
        write_text_atomic(blocker / "sub" / "out.txt", "x", overwrite=False)


def test_round_trip_json(tmp_path: Path) -> None:
    doc = {"a": np.array([1.0, np.nan, np.inf]), "b": np.float64(2.5), "c": [np.int64(3)], "d": "x"}
    target = write_text_atomic(tmp_path / "doc.json", json_dumps(doc), overwrite=False)
    assert json.loads(target.read_text(encoding="utf-8")) == {
        "a": [1.0, None, None],
        "b": 2.5,
        "c": [3],
        "d": "x",
    }
