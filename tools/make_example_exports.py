"""Write the example lab exports in ``datasets/examples/``.

Regenerate with ``.venv/bin/python tools/make_example_exports.py`` (deterministic; review the diff).

A simulated washer at the paper's 13 Hz spin, as a NI USB-6009 would record it through four
100 mV/g accelerometers (point A = bottom plane, point B = top plane; the top-y sensor is mounted
the other way, see ``datasets/channel-maps/example.toml``). The motion is a forward whirl with an
inverse cone (bottom and top orbits in phase, the top one larger: the mistuned machine of section 8), plus
sensor noise, quantized to the 6009's 14-bit code step on +-10 V. Two files:

* ``washer-4ch.lvm``: LabVIEW Measurement File as Write To Measurement File makes it (Tab, CRLF,
  ``X_Columns One``, ``%.6f`` numbers, ``Y_Unit_Label Volts``), 1 kHz, 2 s;
* ``washer-4ch-ptbr.csv``: the same first second saved by Excel on a pt-BR PC (UTF-8 BOM,
  ``sep=;``, ``;`` delimiter, decimal comma, CRLF).

The values are synthetic (not a measurement); the script is deterministic (seeded).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from bench.units import G_N

OUT = Path(__file__).resolve().parent.parent / "datasets" / "examples"
RATE = 1000.0  # [Hz]
SECONDS = 2.0  # [s]
SPIN = 13.0  # [Hz], paper Table 1
G = G_N  # [m/s^2], standard gravity
SENSITIVITY = 0.100 / G  # 100 mV/g in V/(m/s^2)
LSB = 20.0 / 2**14  # [V], 14-bit on +-10 V
RADIUS = {"bottom": 1.2e-3, "top": 2.0e-3}  # orbit radii [m]
PHASE = {"bottom": 0.0, "top": 0.0}  # inverse cone: in phase, top larger
SIGN = {"bottom-x": 1, "bottom-y": 1, "top-x": 1, "top-y": -1}
COLUMNS = {"bottom-x": "Dev1/ai0", "bottom-y": "Dev1/ai1", "top-x": "Dev1/ai2", "top-y": "Dev1/ai3"}


def volts(t: np.ndarray, rng: np.random.Generator) -> dict[str, np.ndarray]:
    """Quantized sensor voltages [V] per sensor, shape (n,)."""
    w = 2 * np.pi * SPIN
    out = {}
    for sensor in COLUMNS:
        plane, axis = sensor.split("-")
        angle = w * t + PHASE[plane] - (np.pi / 2 if axis == "y" else 0.0)
        accel = -RADIUS[plane] * w**2 * np.cos(angle)  # forward whirl: y lags x by 90 deg
        v = SIGN[sensor] * SENSITIVITY * accel + rng.normal(0.0, 2e-3, t.size)
        out[sensor] = np.round(v / LSB) * LSB
    return out


def lvm_text(t: np.ndarray, v: dict[str, np.ndarray]) -> str:
    """LabVIEW Measurement File text (LVM 2.0, Tab, decimal point)."""
    names = list(COLUMNS.values())
    n = len(names)

    def row(tag: str, value: str) -> str:
        return "\t".join([tag, *([value] * n), ""])

    lines = [
        "LabVIEW Measurement\t",
        "Writer_Version\t2",
        "Reader_Version\t2",
        "Separator\tTab",
        "Decimal_Separator\t.",
        "Multi_Headings\tNo",
        "X_Columns\tOne",
        "Time_Pref\tRelative",
        "Operator\tbench",
        "Description\tSimulated washer, 13 Hz spin, 4 x 100 mV/g accelerometers (synthetic)",
        "Date\t2026/03/14",
        "Time\t10:20:30.5",
        "***End_of_Header***\t",
        "\t",
        "\t".join(["Channels", str(n), *[""] * n]),
        row("Samples", str(t.size)),
        row("Date", "2026/03/14"),
        row("Time", "10:20:31.25"),
        row("Y_Unit_Label", "Volts"),
        row("X_Dimension", "Time"),
        row("X0", "0.0000000000000000E+0"),
        row("Delta_X", f"{1 / RATE:.6f}"),
        "\t".join(["***End_of_Header***", *[""] * (n + 1)]),
        "\t".join(["X_Value", *names, "Comment"]),
    ]
    sensors = list(COLUMNS)
    for i, ti in enumerate(t):
        cells = [f"{ti:.6f}", *(f"{v[s][i]:.6f}" for s in sensors)]
        if i == 0:
            cells.append("simulated washer run")
        lines.append("\t".join(cells))
    return "\r\n".join(lines) + "\r\n"


def ptbr_csv_text(t: np.ndarray, v: dict[str, np.ndarray]) -> str:
    """Excel pt-BR CSV text: sep line, ';' delimiter, decimal comma."""
    lines = ["sep=;", ";".join(["Tempo (s)", *(f"{c} (V)" for c in COLUMNS.values())])]
    for i, ti in enumerate(t):
        cells = [f"{ti:.3f}", *(f"{v[s][i]:.6f}" for s in COLUMNS)]
        lines.append(";".join(c.replace(".", ",") for c in cells))
    return "\r\n".join(lines) + "\r\n"


def main() -> None:
    """Write both example exports."""
    rng = np.random.default_rng(2014)
    t = np.arange(round(RATE * SECONDS)) / RATE
    v = volts(t, rng)
    OUT.mkdir(parents=True, exist_ok=True)
    (OUT / "washer-4ch.lvm").write_bytes(lvm_text(t, v).encode("ascii"))
    half = round(RATE * 1.0)
    first = {s: a[:half] for s, a in v.items()}
    csv = b"\xef\xbb\xbf" + ptbr_csv_text(t[:half], first).encode("utf-8")  # Excel's "CSV UTF-8"
    (OUT / "washer-4ch-ptbr.csv").write_bytes(csv)
    print(f"wrote {OUT / 'washer-4ch.lvm'} and {OUT / 'washer-4ch-ptbr.csv'}")


if __name__ == "__main__":
    main()
