"""Accelerometers fixed to the tank: layout and the specific force they sense.

The tank tilts (``beta``, ``gamma``) but does not spin, so a sensor is a point of frame B2 with a
body-fixed sensing axis. An accelerometer senses the specific force ``f = a_P - g_vec`` (``g_vec`` =
``(0, 0, -g)``: at rest it reads ``+g`` upwards), here in B2 components so that a tilted horizontal
axis picks up ``-g sin(tilt)``. Transverse sensitivity adds ``epsilon`` times the component along a
direction perpendicular to the sensing axis.

The paper (section 3, Fig. 3) places x and y accelerometers on the tank wall in the bottom plane
(point A, z = 0) and in the top plane (point B, z = L_B); the tank radius is not given and is a layout
parameter (default 0.25 m, an assumption for a 0.5 m tub).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from bench.cases import Params
from bench.errors import ParameterError
from bench.model.eom import G
from bench.model.kinematics import mtv, point_motion, rotation
from bench.model.steady import SteadyMotion
from bench.records import SENSOR_NAMES

#: default radius of the sensor positions on the tank wall [m] (not given in the paper)
DEFAULT_RADIUS = 0.25


@dataclass(frozen=True)
class Sensor:
    """One accelerometer fixed to the tank."""

    #: channel name
    name: str
    #: position relative to point A, tank (B2) axes [m]
    position: tuple[float, float, float]
    #: sensing axis, unit vector in B2
    axis: tuple[float, float, float]
    #: transverse sensitivity ratio [-] (datasheets: up to ~0.05)
    transverse: float = 0.0
    #: direction of the transverse sensitivity, unit vector in B2 perpendicular to ``axis``
    transverse_axis: tuple[float, float, float] = (0.0, 0.0, 1.0)

    def __post_init__(self) -> None:
        a, t = np.asarray(self.axis, float), np.asarray(self.transverse_axis, float)
        if not np.isclose(np.linalg.norm(a), 1.0, atol=1e-9):
            raise ParameterError(f"sensor {self.name!r}: axis must be a unit vector, got {self.axis}")
        if not np.isclose(np.linalg.norm(t), 1.0, atol=1e-9) or abs(a @ t) > 1e-9:
            raise ParameterError(
                f"sensor {self.name!r}: transverse_axis must be a unit vector normal to axis"
            )
        if not (0.0 <= self.transverse < 1.0):
            raise ParameterError(f"sensor {self.name!r}: transverse must be in [0, 1), got {self.transverse}")


def paper_layout(
    params: Params, *, radius: float = DEFAULT_RADIUS, transverse: float = 0.0
) -> tuple[Sensor, ...]:
    """The paper's four accelerometers (Fig. 3): x and y on the tank wall at A's and B's planes.

    ``bottom-x`` at ``(r, 0, 0)`` along x2, ``bottom-y`` at ``(0, r, 0)`` along y2, and the same at
    ``z = L_B`` for ``top-*``; each one's transverse direction is the other horizontal axis.

    Parameters
    ----------
    params : Params
        The machine; only ``L_B`` [m], the height of plane B above A, is used.
    radius : float, optional
        Distance ``r`` of the sensors from the spin axis [m], >= 0.
    transverse : float, optional
        Transverse sensitivity of every sensor, as a fraction of the main one [-].

    Returns
    -------
    tuple of Sensor
        In the order of ``SENSOR_NAMES``.

    Raises
    ------
    ParameterError
        If ``radius`` is negative or NaN.
    """
    if not radius >= 0:
        raise ParameterError(f"sensor radius must be >= 0 m, got {radius}")
    x, y = (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)
    z = {"bottom": 0.0, "top": params.L_B}
    out = []
    for name in SENSOR_NAMES:
        plane, direction = name.split("-")
        axis, other = (x, y) if direction == "x" else (y, x)
        pos = (radius * axis[0], radius * axis[1], z[plane])
        out.append(Sensor(name=name, position=pos, axis=axis, transverse=transverse, transverse_axis=other))
    return tuple(out)


def specific_force(motion: SteadyMotion, sensor: Sensor) -> NDArray:
    """Specific force at the sensor point in tank (B2) axes [m/s^2], shape (n_times, 3).

    ``R^T (a_P - (0, 0, -g))`` with ``a_P`` from the rigid-body kinematics (translation of A, angular
    acceleration and centripetal terms of the tilt, Eqs. 3-5).

    Parameters
    ----------
    motion : SteadyMotion
        Coordinates and their first two time derivatives at n_times instants: x, y [m], beta, gamma [rad]
        (then the ring's x_a, y_a [m]).
    sensor : Sensor
        The accelerometer; only its ``position`` in tank axes [m] is used.
    """
    r = np.broadcast_to(np.asarray(sensor.position, float), (*motion.q.shape[:-1], 3))
    pm = point_motion(motion.q, motion.qd, motion.qdd, r)
    rot = rotation(motion.q[..., 2], motion.q[..., 3])
    return mtv(rot, pm.acceleration + np.array([0.0, 0.0, G]))


def sensed(motion: SteadyMotion, sensor: Sensor) -> NDArray:
    """What the sensor responds to: ``f . axis + transverse * f . transverse_axis`` [m/s^2], (n_times,).

    Parameters
    ----------
    motion : SteadyMotion
        Coordinates and their first two time derivatives at n_times instants: x, y [m], beta, gamma [rad]
        (then the ring's x_a, y_a [m]).
    sensor : Sensor
        The accelerometer: position [m], sensing and transverse axes, transverse sensitivity [-].
    """
    return sensed_from_force(specific_force(motion, sensor), sensor)


def sensed_from_force(force: NDArray, sensor: Sensor) -> NDArray:
    """:func:`sensed` from the specific force already computed (``f . axis + transverse * f . t``).

    Parameters
    ----------
    force : numpy.ndarray, shape (n_times, 3)
        Specific force at the sensor point, tank axes [m/s^2] (:func:`specific_force`).
    sensor : Sensor
        The accelerometer: sensing and transverse axes, transverse sensitivity [-].
    """
    return force @ np.asarray(sensor.axis) + sensor.transverse * (force @ np.asarray(sensor.transverse_axis))


def displacement(motion: SteadyMotion, sensor: Sensor) -> NDArray:
    """Displacement of the sensor point from its rest position, inertial axes [m], shape (n_times, 3).

    Parameters
    ----------
    motion : SteadyMotion
        Coordinates and their first two time derivatives at n_times instants: x, y [m], beta, gamma [rad]
        (then the ring's x_a, y_a [m]).
    sensor : Sensor
        The accelerometer; only its ``position`` in tank axes [m] is used.
    """
    r = np.broadcast_to(np.asarray(sensor.position, float), (*motion.q.shape[:-1], 3))
    pm = point_motion(motion.q, motion.qd, motion.qdd, r)
    return pm.position - np.asarray(sensor.position, float)
