"""``bench record``: simulate the paper's four-accelerometer recording into an HDF5 record."""

from __future__ import annotations

from typing import Any, get_args

import click

from bench.cli.helpers import (
    echo,
    echo_json,
    emit_warnings,
    format_table,
    load_params,
    option_given,
    result_line,
)
from bench.cli.options import (
    Quantity,
    case_option,
    formulation_option,
    json_option,
    output_option,
    overwrite_option,
    set_option,
    unbalance_option,
    verbosity_option,
    yield_option,
)
from bench.daq.usb6009 import MuxMode
from bench.errors import ParameterError, UnitError

#: fewer revolutions than this in a record and its 1X cannot be told from the noise [-]
MIN_RECORD_REVOLUTIONS = 5


def _range(text: str) -> float | None:
    from bench.daq.usb6009 import check_range
    from bench.units import parse_quantity

    if text.strip() == "auto":
        return None
    try:
        volts = parse_quantity(text, "voltage", require_unit=True)
    except UnitError as err:
        raise UnitError(f"invalid --range: {err}") from err
    return check_range(volts)


@click.command("record")
@case_option
@set_option
@unbalance_option
@formulation_option
@output_option("Output record (HDF5); default CASE-UNBALANCE.h5.", metavar=None)
@click.option(
    "--seed",
    type=click.IntRange(min=0, max=2**63 - 1),
    default=0,
    show_default=True,
    help="Seed of noise and calibration tolerances (>= 0).",
)
@click.option(
    "--spin",
    type=Quantity("frequency", positive=True),
    default=None,
    help="Spin, e.g. 13Hz (default: the case's).",
)
@click.option(
    "--duration", type=Quantity("time", positive=True), default="3s", show_default=True, help="Record length."
)
@click.option(
    "--rate", type=Quantity("frequency", positive=True), default="1kHz", show_default=True, help="Scan rate."
)
@click.option(
    "--range", "range_text", default="auto", show_default=True, help="USB-6009 input range, e.g. 1V, or auto."
)
@click.option(
    "--noise",
    type=Quantity("noise_density"),
    default="10ug/rtHz",
    show_default=True,
    help="Sensor noise density.",
)
@click.option(
    "--noise-corner", type=Quantity("frequency"), default="0Hz", show_default=True, help="1/f noise corner."
)
@click.option(
    "--filter",
    "filter_text",
    default="butterworth:8:300Hz",
    show_default=True,
    help="Anti-alias filter KIND:ORDER:CUTOFF (butterworth, bessel, elliptic) or none.",
)
@click.option(
    "--sensitivity",
    type=Quantity("sensitivity", positive=True),
    default="100mV/g",
    show_default=True,
    help="Accelerometer sensitivity.",
)
@click.option(
    "--iepe-tau",
    type=Quantity("time"),
    default="1s",
    show_default=True,
    help="IEPE discharge time constant (0 = DC coupled).",
)
@click.option(
    "--mux",
    type=click.Choice(get_args(MuxMode)),
    default="burst",
    show_default=True,
    help="Multiplexer timing between channels.",
)
@click.option(
    "--transverse",
    type=float,
    default=0.0,
    show_default=True,
    help="Transverse sensitivity ratio of the sensors.",
)
@click.option(
    "--gain-tolerance",
    type=float,
    default=0.0,
    show_default=True,
    help="Per-channel gain tolerance (relative, uniform +-).",
)
@click.option(
    "--phase-tolerance", type=float, default=0.0, show_default=True, help="Per-channel phase tolerance [deg]."
)
@click.option(
    "--radius",
    type=Quantity("length"),
    default="0.25m",
    show_default=True,
    help="Sensor radius on the tank wall.",
)
@click.option(
    "--profile",
    "profile_spec",
    default=None,
    metavar="PROFILE",
    help="Speed program instead of a steady spin: ramp:0Hz:13Hz:10s,hold:5s,... or a CSV/TOML of "
    "(time, speed); the record spans it (not with --duration or --spin).",
)
@click.option(
    "--gap",
    type=Quantity("length", positive=True),
    default="25mm",
    show_default=True,
    help="Tub-to-cabinet gap: the run-up summary's clearance margin (with --profile); a steady record "
    "whose orbit reaches it is warned about.",
)
@yield_option("Yield strength of the absorber rods, for the warning when they yield.")
@overwrite_option
@json_option
@verbosity_option
def record_command(
    case: str,
    overrides: tuple[str, ...],
    unbalance: float,
    formulation: Any,
    output: str | None,
    seed: int,
    spin: float | None,
    duration: float,
    rate: float,
    range_text: str,
    noise: float,
    noise_corner: float,
    filter_text: str,
    sensitivity: float,
    iepe_tau: float,
    mux: MuxMode,
    transverse: float,
    gain_tolerance: float,
    phase_tolerance: float,
    radius: float,
    profile_spec: str | None,
    gap: float,
    yield_strength: float,
    overwrite: bool,
    as_json: bool,
) -> None:
    """Simulate the paper's experiment: 4 accelerometers, 300 Hz filter, NI USB-6009 at 1 kHz for 3 s.

    The machine's periodic steady state at the spin is sampled at the exact instants of every channel,
    through the sensor, conditioning and 14-bit converter. The record holds raw codes, accelerations,
    the whole configuration and the ground truth (docs/record-format.md).
    """
    from bench.analog import AnalogChain
    from bench.records import check_record_output, write_record
    from bench.simulate import DaqConfig, default_output_name, simulate_record

    if profile_spec is not None:
        ignored = [
            flag for name, flag in (("spin", "--spin"), ("duration", "--duration")) if option_given(name)
        ]
        if ignored:
            raise ParameterError(
                f"{' and '.join(ignored)} with --profile: the speed program sets the spin and the record's "
                "length; give one or the other"
            )
    params = load_params(case, overrides, unbalance=unbalance, spin=spin)
    target = check_record_output(output or default_output_name(params), overwrite=overwrite)
    config = DaqConfig(
        sample_rate=rate,
        duration=duration,
        range_v=_range(range_text),
        sensitivity=sensitivity,
        noise_density=noise,
        noise_corner=noise_corner,
        chain=AnalogChain.parse(filter_text, iepe_tau=iepe_tau),
        mux=mux,
        transverse=transverse,
        gain_tolerance=gain_tolerance,
        phase_tolerance_deg=phase_tolerance,
        sensor_radius=radius,
    )
    if profile_spec is not None:
        from bench.cli.runup import record_runup

        record_runup(
            params, profile_spec, config, formulation, seed, target, overwrite, gap, as_json, yield_strength
        )
        return
    rec = simulate_record(params, config=config, formulation=formulation, seed=seed)
    write_record(rec, target, overwrite=overwrite)
    warnings = [*rec.warnings, *_run_warnings(rec, params, yield_strength, gap)]
    if params.absorber:
        from bench.rods import rod_model_warnings

        warnings += rod_model_warnings(params.n_rods, params.rod_length, params.rod_diameter)
    emit_warnings(warnings)
    if as_json:
        echo_json({"path": str(target), **rec.describe(), "warnings": warnings})
        return
    daq = rec.metadata["daq"]
    result_line(f"wrote {target}")
    what = f"case {params.name}, unbalance {params.m_D * 1e3:g} g, spin {params.spin_hz:g} Hz"
    echo(f"{what}, {formulation} formulation")
    shape = f"{rec.n_samples} samples x {len(rec.channels)} channels at {rec.sample_rate:g} Hz"
    echo(f"{shape} ({rec.duration:g} s), range +-{daq['range_v']:g} V, seed {seed}")
    rows = [
        [
            ch.name,
            f"{rec.data[:, i].std():.3f}",
            f"{abs(rec.data[:, i]).max():.3f}",
            f"{ch.delay * 1e6:.1f}",
            str(ch.clipped),
        ]
        for i, ch in enumerate(rec.channels)
    ]
    for line in format_table(["channel", "rms [m/s^2]", "peak [m/s^2]", "delay [us]", "clipped"], rows):
        result_line(line)
    echo(f"steady state: {rec.metadata['solver']['message']}", level=1)


def _run_warnings(rec: Any, params: Any, yield_strength: float, gap: float) -> list[str]:
    """Too few turns, an orbit reaching the tub-to-cabinet gap, rods above yield (as ``bench response``)."""
    import numpy as np

    from bench.model.absorber import rod_stress

    warnings = []
    revolutions = rec.duration * params.spin_hz
    if revolutions < MIN_RECORD_REVOLUTIONS:
        warnings.append(
            f"the record holds {revolutions:.2f} revolutions ({rec.duration:g} s at {params.spin_hz:g} Hz), "
            f"fewer than {MIN_RECORD_REVOLUTIONS}: its 1X cannot be told from the noise; record longer "
            "(--duration) or spin faster (--spin)"
        )
    if rec.truth is not None:
        radius = np.hypot(rec.truth.plane_displacement[..., 0], rec.truth.plane_displacement[..., 1])
        peak = radius.max(axis=0)  # per plane: bottom (A), top (B)
        if peak.max() >= gap:
            plane = ("bottom", "top")[int(np.argmax(peak))]
            warnings.append(
                f"the {plane} plane's orbit reaches {1e3 * peak.max():.1f} mm from its centre, at or beyond "
                f"the {1e3 * gap:g} mm tub-to-cabinet gap (--gap): the tub would strike the cabinet, and "
                "the model (no contact) no longer describes the machine"
            )
    if params.absorber and rec.truth is not None:
        deflection = float(np.nanmax(np.hypot(*rec.truth.absorber_displacement.T)))
        stress = rod_stress(params, deflection, yield_strength=yield_strength)
        if stress.yields:
            warnings.append(
                f"rod stress {stress.stress / 1e6:,.0f} MPa is above the {yield_strength / 1e6:,.0f} MPa "
                f"yield ({1e3 * params.rod_length:g} mm rods, ring deflection {1e3 * deflection:.2f} mm): "
                "the rods of this absorber would yield (bench response gives the linear estimate)"
            )
    return warnings
