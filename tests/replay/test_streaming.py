"""Large files: mapped and parsed in chunks, fast path bit-exact, same records and errors as whole reading."""

from pathlib import Path

import numpy as np
import pytest
import replay_support
from numpy.testing import assert_array_equal

import bench.replay.table as table
import bench.replay.text as text
from bench.errors import InputFormatError
from bench.replay import import_file
from bench.replay.table import fast_table
from bench.replay.text import MappedLines, read_text

realdata = replay_support.realdata
write = replay_support.write

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = sorted((ROOT / "datasets" / "examples").iterdir())

#: tokens float() refuses: the fast parser must refuse them too (the exact path then names them)
BAD = ["e", "1e", "e5", "-", "+", ".", "1.5.2", "1e5e", "--1", "1-", "1e+", "+-1", "..5", "1..", "0x1p3"]
#: hard cases for a parser that is not correctly rounded
HARD = [
    "2.2250738585072011e-308", "9007199254740993", "0.1000000000000000055511151231257827",
    "1.00000000000000011102230246251565404236316680908203125", "7.038531e-26", "4.9406564584124654e-324",
    "179769313486231580793728971405301e+276", "1e-400", "-1e400", "1e23", "8.41e21", "-0.0", "0.000",
    "1.", ".5", "+.5e-3", "00012", "123456789012345678901234567890", "2.4703282292062328e-324",
]  # fmt: skip


@pytest.fixture(params=["pandas", "float"])
def engine(request: pytest.FixtureRequest, monkeypatch: pytest.MonkeyPatch) -> str:
    monkeypatch.setattr(table, "PANDAS_BYTES", 0 if request.param == "pandas" else 1 << 60)
    return str(request.param)


def test_fast_path_is_bit_exact(engine: str) -> None:
    rng = np.random.default_rng(7)
    values = rng.standard_normal((2000, 3)) * 10.0 ** rng.integers(-300, 300, (2000, 3))
    cells = [[repr(v) for v in row] for row in values.tolist()]
    cells[: len(HARD)] = [[h, "1", ""] for h in HARD]
    raw = "".join("\t".join(row) + "\n" for row in cells).encode()
    got = fast_table(raw, len(cells), sep="\t", width=3)
    assert got is not None
    want = np.array([[float(c) if c else np.nan for c in row] for row in cells])
    assert_array_equal(got.view(np.uint64), want.view(np.uint64))
    hard = fast_table("\n".join(HARD).encode(), len(HARD), sep=";", width=1)
    assert hard is not None
    assert_array_equal(hard[:, 0].view(np.uint64), np.array([float(h) for h in HARD]).view(np.uint64))


@pytest.mark.parametrize("token", BAD)
def test_fast_path_refuses_what_float_refuses(engine: str, token: str) -> None:
    with pytest.raises(ValueError, match="could not convert"):
        float(token)
    assert fast_table(f"1,2\n3,{token}\n".encode(), 2, sep=",", width=2) is None


@pytest.mark.parametrize(
    ("raw", "why"),
    [
        (b"1\t2\n3\n", "short row"),
        (b"1\t2\t\n3\t4\n", "long row"),
        (b"1\t2\n\t\n", "row of empty cells"),
        (b"1\t2\nNaN\t4\n", "a spelling float() reads but the fast path leaves to it"),
        (b'1\t"2"\n3\t4\n', "quotes"),
        (b"1\t2\n3\t4 x\n", "space inside a cell"),
        (b"1\t2\n3\t4\x005\n", "NUL inside a cell"),
        (b"1\t2\n3\r4\t5\n", "stray CR"),
    ],
)
def test_fast_path_leaves_irregular_chunks(engine: str, raw: bytes, why: str) -> None:
    assert fast_table(raw, 2, sep="\t", width=2) is None, why


#: cells a parser might read otherwise than float(): padding, NUL, NaN/Inf spellings, other digits
ODD = [
    " 1.5", "1.5 ", "1.5\x0b", "1.5\x0c", "1.5\x1f", "1.5\x00", "1.5\x00abc", "1 5", "+ 1", "1_0",
    "\u0661\u0662", "1\xa0", "nan", "-nan", "NaN", "+nan", "inf", "-Infinity", "INF", "infx", "1d5",
    "1.5f", "1e5.5", ".e1", "1.e1", "1/2", "#1", "'1'", "0x10", "1e400", "-1e400", "1e-400", "9" * 400,
]  # fmt: skip


@pytest.mark.parametrize("token", ODD)
def test_fast_path_reads_odd_cells_as_float_or_not_at_all(engine: str, token: str) -> None:
    raw = f"1,{token}\n2,3\n".encode()
    got = fast_table(raw, 2, sep=",", width=2)
    if got is None:
        return  # the exact path reads it (or names it in an error)
    want = float(token)
    assert_array_equal(got.view(np.uint64), np.array([[1.0, want], [2.0, 3.0]]).view(np.uint64))


def test_decimal_comma_chunks(engine: str) -> None:
    got = fast_table(b"0,5;1,25\n-3;4,0E-3\n", 2, sep=";", width=2, decimal=",")
    assert got is not None
    assert_array_equal(got, [[0.5, 1.25], [-3.0, 4e-3]])
    assert fast_table(b"1.234,5;1\n", 1, sep=";", width=2, decimal=",") is None  # thousands: exact path


def _records(paths: list[Path]) -> dict[str, object]:
    out: dict[str, object] = {}
    for path in paths:
        try:
            rec = import_file(path)
        except InputFormatError as err:
            out[path.name] = str(err)
            continue
        meta = dict(rec.metadata["import"])
        meta["notes"] = [n for n in meta["notes"] if "read in chunks" not in n]
        out[path.name] = (rec.data.view(np.uint64).tobytes(), rec.sample_rate, rec.channel_names, meta)
    return out


def _text_files(folder: Path) -> list[Path]:
    return sorted(p for p in folder.iterdir() if not p.name.endswith((".source.txt", ".md", ".tdms")))


def _broken(tmp_path: Path) -> list[Path]:
    files = {
        "ragged.lvm": "X_Value\ta\tb\n0\t1\t2\n1\t3\n",
        "text.csv": "time;v\n0;1,5\n1;abc\n",
        "back.csv": "t,v\n0,1\n2,2\n1,3\n",
        "nan.lvm": "X_Value\ta\tComment\n0\t1\tfirst\n1\tNaN\n2\t\n\n3\t4\n",
        "blank.csv": "time,v\n0,1\n\n1,2\n,\n2,3\n",
        "nicsv.csv": (
            'Timestamp,2/7/2024 3:58:30 PM\nInterval,0.5\nChannel name,"F"\nUnit,"V"\n0,1\n0.5,2\n'
        ),
        "se.txt": (
            "channel names:\na - Voltage - Dev1_ai0\nstart times:\n1/7/2015 19:19:10.48\ndt:\n0.5\n"
            "data:\n1\n2\n"
        ),
    }
    for name, content in files.items():
        (tmp_path / name).write_text(content)
    return [tmp_path / name for name in files]


def test_streamed_reading_gives_the_same_records(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    paths = EXAMPLES + _broken(tmp_path)
    if replay_support.REALDATA.is_dir():
        paths += _text_files(replay_support.REALDATA)
    whole = _records(paths)
    monkeypatch.setattr(text, "STREAM_BYTES", 0)
    monkeypatch.setattr(text, "_INDEX_BLOCK", 256)  # line starts found over several blocks
    for chunk, pandas_bytes, threads in ((1, 1 << 60, 1), (64, 0, 3), (2000, 0, 2), (1 << 20, 0, 1)):
        monkeypatch.setattr(table, "CHUNK_BYTES", chunk)
        monkeypatch.setattr(table, "PANDAS_BYTES", pandas_bytes)
        monkeypatch.setattr(table, "THREADS", threads)
        assert _records(paths) == whole, (chunk, pandas_bytes, threads)


def test_large_file_is_mapped_with_progress(write, monkeypatch: pytest.MonkeyPatch) -> None:
    rows = "".join(f"{i / 100!r}\t{float(np.sin(i))!r}\r\n" for i in range(5000))
    path = write("big.txt", "time\tv\r\n" + rows, newline="\n", encoding="utf-8")
    monkeypatch.setattr(text, "STREAM_BYTES", 1000)
    monkeypatch.setattr(table, "CHUNK_BYTES", 20_000)
    tf = read_text(path)
    assert isinstance(tf.lines, MappedLines)
    assert tf.newline == "CRLF"
    assert len(tf.lines) == 5001
    assert tf.lines[0] == "time\tv"
    assert tf.lines[-1] == f"{49.99!r}\t{float(np.sin(4999))!r}"
    assert tf.lines[1:3] == ["0.0\t0.0", f"0.01\t{float(np.sin(1))!r}"]
    seen: list[tuple[int, int]] = []
    rec = import_file(path, progress=lambda done, total: seen.append((done, total)))
    size = path.stat().st_size
    assert seen[-1] == (size, size)
    assert len(seen) > 3
    assert [d for d, _ in seen] == sorted(d for d, _ in seen)
    assert rec.sample_rate == 100.0
    assert_array_equal(rec.data[:, 0], np.sin(np.arange(5000)))
    assert any("read in chunks" in n for n in rec.metadata["import"]["notes"])


def test_mapped_encoding_is_found_over_the_whole_file(write, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(text, "STREAM_BYTES", 10)
    monkeypatch.setattr(text, "_INDEX_BLOCK", 16)
    body = "".join(f"{i}\t{i}\n" for i in range(40))
    tf = read_text(write("cp.txt", "t\tcaf\xe9\n" + body, encoding="cp1252"))
    assert tf.encoding == "cp1252"
    assert tf.lines[0] == "t\tcaf\xe9"
    tf = read_text(write("u8.txt", body + "t\tcaf\xe9 \u00b0C\n", encoding="utf-8"))
    assert tf.encoding == "utf-8"
    assert tf.lines[-1] == "t\tcaf\xe9 \u00b0C"
