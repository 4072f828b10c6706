"""Replay of real lab exports: NI LabVIEW/SignalExpress/NI CSV/TDMS files become records.

One reader per layout (:mod:`~bench.replay.lvm`, :mod:`~bench.replay.signalexpress`,
:mod:`~bench.replay.nicsv`, :mod:`~bench.replay.delimited`, :mod:`~bench.replay.tdms`), content
sniffing in :mod:`~bench.replay.detect`, the TOML channel map in :mod:`~bench.replay.channelmap`,
and :mod:`~bench.replay.importer`, which turns what a reader found (an
:class:`~bench.replay.export.Export`) into a :class:`~bench.records.Record` (``source="import"``)
with the samples kept bit for bit. Shared rules: :mod:`~bench.replay.text` (decoding, lines, number
cells, time stamps, unit labels), :mod:`~bench.replay.table` (numeric blocks, parsed by pandas),
:mod:`~bench.replay.timeaxis` (direction, uniformity, rate snapping), :mod:`~bench.replay.segments`
(which segments make the record), :mod:`~bench.replay.channels` (units, sensors, clipping). The
writing direction (``bench export``) is :mod:`bench.export`.
What each reader accepts: ``docs/replay.md``; the map: ``docs/channel-map.md``.
"""

from bench.replay.channelmap import ChannelMap, load_channel_map
from bench.replay.detect import FORMATS, detect_format
from bench.replay.importer import import_file, read_export, to_record

__all__ = [
    "FORMATS",
    "ChannelMap",
    "detect_format",
    "import_file",
    "load_channel_map",
    "read_export",
    "to_record",
]
