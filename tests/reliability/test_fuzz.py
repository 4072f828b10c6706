"""Property-based fuzz suite (issue 16): hostile input gives a result or one line, never anything else.

Each property feeds generated input to one entry point and accepts exactly two outcomes: a valid
result, or bench's own error (:class:`~bench.errors.BenchError`) with a one-line message. Any other
exception (``ValueError`` from deep inside numpy, ``OverflowError``, ``RecursionError``, ...) is a
failure. Examples per property: the ``ci`` profile by default, ``BENCH_FUZZ=long`` for the long run
(tests/reliability/conftest.py; counts in docs/reliability.md).
"""

import json
import math
import os
import random
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st

from bench.cases import PARAMETER_KEYS, load_case
from bench.cli import cli
from bench.errors import BenchError, InputFormatError
from bench.records import read_record
from bench.replay import import_file
from bench.replay.channelmap import load_channel_map
from bench.units import UNIT_FACTORS, parse_quantity

REPO = Path(__file__).resolve().parents[2]
EXAMPLE_MAP = (REPO / "datasets/channel-maps/example.toml").read_text(encoding="utf-8")
TUNED_CASE = (REPO / "bench/data/cases/tuned.toml").read_text(encoding="utf-8")
LONG = os.environ.get("BENCH_FUZZ") == "long"


def _one_line(err: BaseException) -> None:
    message = str(err)
    assert message, type(err)
    assert "\n" not in message, message


#: pieces of hostile text: numbers at the edges, unit fragments, separators, non-ASCII, controls
TOKENS = st.sampled_from(
    ["0", "-0", "1", "250", "1e999", "-1e999", "nan", "inf", "1e-400", "9" * 400, "0x10", "1_000", ".", "e",
     "+", "-", " ", "\t", "\n", "\x00", "g", "kg", "mm", "Hz", "rpm", "mV/g", "ug/rtHz", "GPa", "/", "µ", "°",
     "ẞ", "\u202e", "=", ":", "[", "]", "{", "}", '"', "'", ",", "#", "\\", "\ufeff"]
)  # fmt: skip
HOSTILE_TEXT = st.one_of(st.lists(TOKENS, max_size=8).map("".join), st.text(max_size=30))


def _mutations(text: str) -> st.SearchStrategy[str]:
    """Generated edits of a valid file: characters replaced, lines dropped or repeated, tokens put in."""

    @st.composite
    def mutate(draw):
        out = text
        for _ in range(draw(st.integers(1, 4))):
            kind = draw(st.sampled_from(["replace", "drop-line", "dup-line", "insert", "truncate"]))
            if not out:
                break
            i = draw(st.integers(0, len(out) - 1))
            if kind == "replace":
                out = out[:i] + draw(HOSTILE_TEXT) + out[i + 1 :]
            elif kind == "insert":
                out = out[:i] + draw(HOSTILE_TEXT) + out[i:]
            elif kind == "truncate":
                out = out[:i]
            else:
                lines = out.splitlines(keepends=True)
                j = draw(st.integers(0, len(lines) - 1))
                lines[j : j + 1] = [] if kind == "drop-line" else [lines[j]] * draw(st.integers(2, 50))
                out = "".join(lines)
        return out

    return mutate()


# ------------------------------------------------------------------------------------- unit parser


@given(text=HOSTILE_TEXT, kind=st.sampled_from(sorted(UNIT_FACTORS)), require=st.booleans())
@example(text="9" * 400 + "g", kind="mass", require=True)
@example(text="1e308kN/m", kind="stiffness", require=False)
def test_unit_parser_gives_a_finite_number_or_one_line(text, kind, require):
    try:
        value = parse_quantity(text, kind, require_unit=require)  # type: ignore[arg-type]
    except BenchError as err:
        _one_line(err)
        return
    assert math.isfinite(value)


# ---------------------------------------------------------------------------------- channel maps


@settings(max_examples=2000 if LONG else 60)
@given(text=_mutations(EXAMPLE_MAP), encoding=st.sampled_from(["utf-8", "utf-8-sig", "latin-1", "utf-16"]))
def test_channel_map_loads_or_refuses_in_one_line(tmp_path_factory, text, encoding):
    path = tmp_path_factory.mktemp("map") / "map.toml"
    try:
        path.write_bytes(text.encode(encoding))
    except UnicodeEncodeError:
        assume(False)
    try:
        cmap = load_channel_map(path)
    except BenchError as err:
        _one_line(err)
        return
    assert cmap is not None


@pytest.mark.parametrize(
    "content",
    [
        b"[channels.a]\nsensor = 'top-x'\n" + b"x = " + b"[" * 3000 + b"]" * 3000 + b"\n",
        b"[channels.a]\nsensor = 'top-x'\nsign = " + b"9" * 400 + b"\n",
        "[channels.a]\nsensor = 'top-x'\n# é\n".encode("latin-1"),
        "[channels.a]\nsensor = 'top-x'\n".encode("utf-16"),
        b"\xff\xfe\xfa" * 10,
    ],
)
def test_hostile_channel_maps_are_one_line(tmp_path, content):
    path = tmp_path / "map.toml"
    path.write_bytes(content)
    with pytest.raises(InputFormatError) as err:
        load_channel_map(path)
    _one_line(err.value)


# ------------------------------------------------------------------------------------- case files


@settings(max_examples=2000 if LONG else 60)
@given(text=_mutations(TUNED_CASE))
def test_case_file_loads_or_refuses_in_one_line(tmp_path_factory, text):
    path = tmp_path_factory.mktemp("case") / "case.toml"
    path.write_text(text, encoding="utf-8")
    try:
        params = load_case(path)
    except BenchError as err:
        _one_line(err)
        return
    for key in PARAMETER_KEYS:
        value = getattr(params, key, None)
        if isinstance(value, float):
            assert not math.isnan(value), key


@pytest.mark.parametrize(
    "content",
    [
        TUNED_CASE.replace("[", "[" * 1, 1) + "\nx = " + "[" * 3000 + "]" * 3000 + "\n",
        "m = " + "9" * 400 + "\n",
        TUNED_CASE.encode("latin-1", "replace").decode("latin-1") + "\ndescription = 'é'\n",
    ],
)
def test_hostile_case_files_are_one_line(tmp_path, content):
    path = tmp_path / "case.toml"
    path.write_bytes(content.encode("latin-1" if "é" in content else "utf-8"))
    with pytest.raises(BenchError) as err:
        load_case(path)
    _one_line(err.value)


# ------------------------------------------------------------------------------ options, overrides

SET_VALUES = st.one_of(
    st.sampled_from(["0", "-1", "1e-300", "1e300", "1e999", "nan", "inf", "9" * 400, "1e9", "0.0", "2.5mm"]),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
)


@settings(max_examples=500 if LONG else 40)
@given(key=st.sampled_from(sorted(PARAMETER_KEYS)), value=SET_VALUES)
@example(key="rod_length", value="0")
@example(key="k_a", value="0")
@example(key="rod_length", value="1.5205646821969455e-238")  # found by the long run: ZeroDivisionError
@example(key="m", value="1.1125369292536007e-308")  # found by the long run: NaN in the linear algebra
@example(key="I_P", value="2.2008595719856248e+306")  # found by the long run: NaN in the linear algebra
def test_any_override_is_a_result_or_one_line(key, value):
    result = CliRunner().invoke(cli, ["response", "--case", "tuned", "--set", f"{key}={value}", "--json"])
    assert result.exit_code in (0, 2), (result.exit_code, result.stderr, result.exception)
    if result.exit_code == 2:
        assert len(result.stderr.splitlines()) == 1, result.stderr
        assert "internal error" not in result.stderr, result.stderr
    else:
        json.loads(result.stdout)  # strict JSON: no NaN


# ------------------------------------------------------------------------------------- text readers


def _number_token(x: float, style: int) -> str:
    return (repr(x), f"{x:.6f}", f"{x:.17e}", f"{x:g}")[style]


@settings(max_examples=300 if LONG else 25)
@given(
    values=st.lists(
        st.lists(st.floats(-1e6, 1e6, allow_nan=False, allow_subnormal=False), min_size=2, max_size=2),
        min_size=3,
        max_size=40,
    ),
    style=st.integers(0, 3),
    sep=st.sampled_from([",", "\t", ";"]),
    eol=st.sampled_from(["\n", "\r\n"]),
)
def test_accepted_csv_round_trips_bit_for_bit(tmp_path_factory, values, style, sep, eol):
    lines = [f"a{sep}b"] + [sep.join(_number_token(v, style) for v in row) for row in values]
    path = tmp_path_factory.mktemp("csv") / "x.csv"
    path.write_text(eol.join(lines) + eol, encoding="utf-8", newline="")
    try:
        rec = import_file(path, rate=1000.0)
    except BenchError as err:
        _one_line(err)
        return
    expected = np.array([[float(_number_token(v, style)) for v in row] for row in values])
    np.testing.assert_array_equal(rec.data, expected)


@settings(max_examples=2000 if LONG else 40)
@given(text=_mutations((REPO / "datasets/examples/washer-4ch.lvm").read_text(encoding="utf-8")[:6000]))
def test_mutated_lvm_imports_or_refuses_in_one_line(tmp_path_factory, text):
    path = tmp_path_factory.mktemp("lvm") / "x.lvm"
    path.write_text(text, encoding="utf-8")
    try:
        rec = import_file(path)
    except BenchError as err:
        _one_line(err)
        return
    assert rec.n_samples >= 1


# ------------------------------------------------------------------------- record reading, damaged

ATTR_VALUES = st.one_of(
    st.none(),
    st.integers(-(2**63), 2**63 - 1),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(st.characters(blacklist_characters="\x00"), max_size=10),  # h5py cannot store a NUL
    st.lists(st.floats(allow_nan=True), max_size=4),
    st.binary(min_size=1, max_size=8),
)
ATTR_PLACES = st.sampled_from(
    [("/", k) for k in ("n_samples", "sample_rate_hz", "start_time_s", "spin_hz", "unbalance_kg", "source",
                        "channel_names", "format_version")]
    + [("chain", k) for k in ("filter_kind", "filter_order", "filter_cutoff_hz", "iepe_tau_s")]
    + [("geometry", k) for k in ("bottom_z_m", "top_z_m")]
    + [("channels/top-x", k) for k in ("unit", "position_m", "axis", "delay_s", "sensitivity_v_per_m_s2",
                                       "code_scale_v", "clipped_samples")]
)  # fmt: skip


@settings(max_examples=1000 if LONG else 40)
@given(damage=st.lists(st.tuples(ATTR_PLACES, ATTR_VALUES), min_size=1, max_size=3))
def test_record_with_damaged_attributes_reads_or_refuses_in_one_line(tmp_path_factory, small_record, damage):
    path = tmp_path_factory.mktemp("rec") / "d.h5"
    path.write_bytes(small_record.read_bytes())
    with h5py.File(path, "r+") as f:
        for (where, key), value in damage:
            if where not in f:
                continue
            if value is None:
                if key in f[where].attrs:
                    del f[where].attrs[key]
            else:
                f[where].attrs[key] = np.void(value) if isinstance(value, bytes) else value
    try:
        rec = read_record(path)
    except InputFormatError as err:
        _one_line(err)
        message = str(err)
        assert "damaged record" in message or "not a bench record" in message, message
        return
    assert np.isfinite(rec.sample_rate)
    assert np.isfinite(rec.start_time)
    for ch in rec.channels:
        assert np.isfinite(ch.delay)


#: reads each damaged file given on the command line; prints one JSON outcome per file
READER = (
    "import json, sys\n"
    "from bench.errors import InputFormatError\n"
    "from bench.records import read_record\n"
    "for p in sys.argv[1:]:\n"
    "    try:\n"
    "        read_record(p); out = 'ok'\n"
    "    except InputFormatError as err:\n"
    "        text = str(err)\n"
    "        ours = 'damaged record' in text or 'not a bench record' in text\n"
    "        out = 'refused' if '\\n' not in text and ours else 'bad: ' + text\n"
    "    except BaseException as err:\n"
    "        out = 'escaped: ' + type(err).__name__ + ': ' + str(err)\n"
    "    print(json.dumps(out), flush=True)\n"
)


def test_bytes_flipped_anywhere_never_crash_the_reader(tmp_path, small_record):
    """Random byte damage over the whole file, read in a child process (a crash in the HDF5 library
    would show as a signal, not take the test runner down)."""
    raw = small_record.read_bytes()
    rng = random.Random(16)
    files = []
    for i in range(2000 if LONG else 60):
        damaged = bytearray(raw)
        for _ in range(rng.randint(1, 8)):
            damaged[rng.randrange(len(raw))] ^= 1 << rng.randrange(8)
        path = tmp_path / f"d{i}.h5"
        path.write_bytes(bytes(damaged[: rng.choice([len(raw), rng.randrange(len(raw))])]))
        files.append(str(path))
    proc = subprocess.run(
        [sys.executable, "-c", READER, *files], capture_output=True, text=True, timeout=600, check=False
    )
    assert proc.returncode == 0, (proc.returncode, proc.stderr[-2000:])
    outcomes = [json.loads(line) for line in proc.stdout.splitlines()]
    assert len(outcomes) == len(files)
    bad = [o for o in outcomes if o not in ("ok", "refused")]
    assert bad == []


def test_a_lone_carriage_return_in_a_quoted_export_is_one_line(tmp_path):
    """Found by the long run: csv.Error escaped the delimited reader. The rebuilt reader ends a line at
    a lone carriage return (issue 12, class 5), so the file is now refused for what it lacks."""
    path = tmp_path / "cr.lvm"
    path.write_bytes(b'"bVIEW Measurement\t\n\rriter_Version\t2\n')
    with pytest.raises(InputFormatError, match=r"lone carriage return|no data rows|ragged row") as err:
        import_file(path)
    _one_line(err.value)
