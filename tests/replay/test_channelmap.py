"""The channel map: loading, resolving against an export, and every refusal (map file + line + cause)."""

from pathlib import Path

import pytest
import replay_support

from bench.errors import InputFormatError
from bench.records import PlaneGeometry
from bench.replay import import_file, load_channel_map

write = replay_support.write


LVM = (
    "LabVIEW Measurement\t\nSeparator\tTab\nDecimal_Separator\t.\nX_Columns\tOne\n***End_of_Header***\t\n\t\n"
    "Channels\t3\t\t\t\nSamples\t2\t2\t2\t\nY_Unit_Label\tVolts\tg\t\t\nX0\t0\t0\t0\t\n"
    "Delta_X\t0.001000\t0.001000\t0.001000\t\n***End_of_Header***\t\t\t\t\n"
    "X_Value\tDev1/ai0\tacc\traw\tComment\n0.000000\t0.1\t0.2\t0.3\n0.001000\t0.4\t0.5\t0.6\n"
)


@pytest.fixture
def export(write) -> Path:
    return write("three.lvm", LVM)


def _map(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "map.toml"
    path.write_text(text)
    return path


def test_map_by_name_position_and_loose_name(tmp_path: Path, export: Path) -> None:
    cmap = _map(
        tmp_path,
        '[channels."dev1_AI0"]\nsensor = "top-x"\nsensitivity = "10 mV/(m/s^2)"\n\n'
        '[channels."#1"]\nsensor = "top-y"\nsign = -1\n\n'
        '[channels."raw"]\nsensor = "bottom-x"\nunit = "m/s^2"\n'
        '[geometry]\nbottom_z = "10 mm"\ntop_z = "0.46 m"\n',
    )
    record = import_file(export, channel_map=cmap)
    assert record.channel_names == ("top-x", "top-y", "bottom-x")
    top_x, top_y, bottom_x = record.channels
    assert top_x.unit == "V"
    assert top_x.sensitivity == pytest.approx(0.01)
    assert top_x.extra["column"] == "Dev1/ai0"
    assert top_x.extra["sensitivity_text"] == "10 mV/(m/s^2)"
    assert top_y.unit == "g"
    assert top_y.sensitivity is None
    assert top_y.extra["sign"] == -1
    assert bottom_x.unit == "m/s^2"
    assert record.geometry == PlaneGeometry(bottom_z=0.01, top_z=0.46)
    assert any("bottom-y" in n for n in record.metadata["import"]["notes"])  # not mapped
    assert record.data[0, 0] == 0.1  # never scaled


@pytest.mark.parametrize(
    ("text", "line", "needles"),
    [
        ('[channels."Dev1/ai9"]\nsensor = "top-x"\n', 1, ["no column 'Dev1/ai9'", "three.lvm", "'acc'"]),
        ('# map\n[channels."Dev1/ai0"]\nsensor = "top-x"\n', 2, ["in volts", "three.lvm (line 13)"]),
        ('[channels."acc"]\nsensor = "top-x"\nsensitivity = "100 mV/g"\n', 1, ["already in g", "remove"]),
        ('[channels."raw"]\nsensor = "top-x"\n', 1, ["states no unit"]),
        ('[channels."acc"]\nsensor = "top-x"\nunit = "V"\n', 1, ["unit = 'V'", "labelled 'g'"]),
        ('[channels."#7"]\nsensor = "top-x"\n', 1, ["only 3 channels"]),
        ('[channels."#0"]\nsensitivity = "1 V/g"\n'
         '[channels."Dev1/ai0"]\nsensitivity = "1 V/g"\n', 3, ["already mapped"]),
    ],
)  # fmt: skip
def test_map_against_export_refused(
    tmp_path: Path, export: Path, text: str, line: int, needles: list[str]
) -> None:
    cmap = _map(tmp_path, text)
    with pytest.raises(InputFormatError) as info:
        import_file(export, channel_map=cmap)
    message = str(info.value)
    assert message.startswith(f"{cmap}: line {line}: ")
    for needle in needles:
        assert needle in message, message


@pytest.mark.parametrize(
    ("text", "needles"),
    [
        ('[channels."a"]\nsensor = "middle-x"\n', ["line 1", "sensor 'middle-x' unknown", "bottom-x"]),
        ('[channels."a"]\nsensor = "top-x"\n[channels."b"]\nsensor = "top-x"\n',
         ["line 3", "already mapped at line 1"]),
        ('[channels."a"]\nsign = 2\n', ["line 1", "sign must be 1 or -1"]),
        ('[channels."a"]\nsign = true\n', ["sign must be 1 or -1"]),
        ('[channels."a"]\nsensitivity = "100 mV/furlong"\n', ["line 1", "unknown unit 'mV/furlong'"]),
        ('[channels."a"]\nsensitivity = "-100 mV/g"\n', ["must be > 0", "sign = -1"]),
        ('[channels."a"]\nunit = "V"\nsensitivity = "100 mV/g"\n'
         '[channels."b"]\nunit = "g"\nsensitivity = "1 V/g"\n',
         ["line 4", "for volt columns"]),
        ('[channels."a"]\ncolour = "red"\n', ["unknown key 'colour'", "sensor"]),
        ('[channels."a"]\nunit = "mV"\n', ["unit 'mV' unknown"]),
        ('[channels."a"]\nsensor = "top-x"\n[geometry]\nbottom_z = "1 furlong"\n', ["line 4", "bottom_z"]),
        ('[channels."a"]\nsensor = "top-x"\n[geometry]\nbottom_z = "1 m"\ntop_z = "0.5 m"\n',
         ["top_z must be above"]),
        ('[channels."a"]\nsensor = "top-x"\n[geometry]\nheight = 1\n', ["unknown key 'height'"]),
        ('[sensors]\nx = 1\n', ["line 1", "unknown table 'sensors'"]),
        ('[geometry]\ntop_z = "1 m"\n', ["no [channels"]),
        ('[channels."a"]\nsensor = "tachometer"\nsensitivity = "1 V/g"\n', ["line 1", "tachometer takes no"]),
        ('[channels."a"\nsensor = 1\n', ["not a valid TOML", "line 1"]),
    ],
)  # fmt: skip
def test_bad_maps(tmp_path: Path, text: str, needles: list[str]) -> None:
    cmap = _map(tmp_path, text)
    with pytest.raises(InputFormatError) as info:
        load_channel_map(cmap)
    message = str(info.value)
    assert str(cmap) in message
    assert "\n" not in message
    for needle in needles:
        assert needle in message, message


def test_missing_map(tmp_path: Path) -> None:
    with pytest.raises(InputFormatError, match="cannot read the channel map"):
        load_channel_map(tmp_path / "none.toml")


def test_mapped_channels_of_different_rates(tmp_path: Path, write) -> None:
    ni = write(
        "ni.csv",
        "Timestamp,2/7/2024 3:58:30 PM,Timestamp,2/7/2024 3:58:30 PM\nInterval,0.001,Interval,0.002\n"
        "Channel name,a,Channel name,b\nUnit,g,Unit,g\n0,1,0,2\n0.001,3,0.002,4\n",
    )
    cmap = _map(tmp_path, '[channels."a"]\nsensor = "bottom-x"\n[channels."b"]\nsensor = "bottom-y"\n')
    with pytest.raises(
        InputFormatError, match=r"map.toml: line 1: .*different rates.*one orbit needs one rate"
    ):
        import_file(ni, channel_map=cmap)
    only_b = _map(tmp_path, '[channels."b"]\nsensor = "bottom-y"\n')
    record = import_file(ni, channel_map=only_b)  # picks the segment that holds the mapped column
    assert record.channel_names == ("bottom-y",)
    assert record.sample_rate == 500.0
