"""Files cut short: a text export warns (its last row may be incomplete), a TDMS file says so in one line."""

from pathlib import Path

import numpy as np
import pytest
import replay_support

from bench.errors import InputFormatError
from bench.replay import import_file

realdata = replay_support.realdata  # the fixture
EXAMPLE = replay_support.ROOT / "datasets" / "examples" / "washer-4ch.lvm"


def test_text_export_without_final_line_break_warns(tmp_path: Path) -> None:
    cut = tmp_path / "cut.lvm"
    cut.write_bytes(EXAMPLE.read_bytes()[:5000])  # mid-number in the last row
    warnings = import_file(cut).metadata["import"]["warnings"]
    assert any("does not end with a line break" in w for w in warnings)
    whole = import_file(EXAMPLE).metadata["import"]["warnings"]
    assert not any("line break" in w for w in whole)


def test_truncated_tdms_names_the_truncation_in_one_line(
    tmp_path: Path, realdata: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    source = realdata / "nptdms_raw1.tdms"
    cut = tmp_path / "cut.tdms"
    cut.write_bytes(source.read_bytes()[:20000])
    with pytest.raises(InputFormatError, match=r"cut\.tdms: group .*looks truncated") as err:
        import_file(cut)
    assert "\n" not in str(err.value)
    assert "line 1" not in str(err.value)
    assert capsys.readouterr().err == ""  # npTDMS's own log lines are kept, not printed


@pytest.mark.parametrize("codec", ["utf-16", "utf-16-le"])
def test_utf16_text_is_one_clear_error(tmp_path: Path, codec: str) -> None:
    path = tmp_path / "unicode.csv"
    path.write_bytes("time\tx\r\n0\t1\r\n0.001\t2\r\n".encode(codec))
    with pytest.raises(InputFormatError, match=r"unicode\.csv: line 1: UTF-16 text .*save it as UTF-8"):
        import_file(path)


def test_numbers_beyond_double_range_are_warned(tmp_path: Path) -> None:
    path = tmp_path / "huge.txt"
    path.write_text("a\tb\n1\t2\n2\t-1e400\n3\t4\n")
    rec = import_file(path, rate=1000.0)
    assert np.isneginf(rec.channel("b")[1])  # float("-1e400"), as the text says
    assert any("'b': 1 samples are infinite" in w for w in rec.metadata["import"]["warnings"])


def test_classic_mac_line_ends_are_read(tmp_path: Path) -> None:
    rows = ["time,a,b", "0.0,0.000345584192064786,1.5", "0.001,-0.0013031572316043,2.5", "0.002,7e-05,3.5"]
    path = tmp_path / "mac.csv"
    path.write_bytes("\r".join(rows).encode() + b"\r")
    rec = import_file(path)
    np.testing.assert_array_equal(rec.channel("a"), [float(r.split(",")[1]) for r in rows[1:]])
    assert rec.sample_rate == 1000.0
    assert "line ends CR" in rec.metadata["import"]["notes"]


def test_a_file_growing_while_read_is_described_as_read(tmp_path, monkeypatch) -> None:
    """The SHA-256 and the size in the record are those of the bytes the samples came from, not of
    the file on the disk once the writer has appended more (the size was stat()ed afterwards)."""
    import hashlib
    from pathlib import Path

    from bench.replay import import_file

    path = tmp_path / "live.csv"
    first = "time,a\n" + "".join(f"{k / 1000},{k}\n" for k in range(100))
    path.write_text(first)
    real = Path.read_bytes

    def read_then_grow(self: Path) -> bytes:
        raw = real(self)
        if self == path:
            with path.open("a") as f:
                f.write("".join(f"{k / 1000},{k}\n" for k in range(100, 200)))
        return raw

    monkeypatch.setattr(Path, "read_bytes", read_then_grow)
    rec = import_file(path)
    facts = rec.metadata["import"]
    assert rec.n_samples == 100
    assert facts["size_bytes"] == len(first.encode())
    assert facts["sha256"] == hashlib.sha256(first.encode()).hexdigest()
