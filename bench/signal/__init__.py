"""Orbit pipeline: acceleration records to the paper's orbits (section 3, Figs. 8 and 11).

Stages, in data order: :mod:`~bench.signal.calibrate` (units, sensor/filter response, multiplexer delay,
gravity tilt), :mod:`~bench.signal.speed` (tacholess 1X), :mod:`~bench.signal.integrate` (detrend, taper,
pad, zero-phase high-pass, double integration), :mod:`~bench.signal.orbits` (harmonic fit, 1X ellipse,
Smax, whirl mode, the result dataclasses) and :mod:`~bench.signal.pipeline` (:func:`record_orbits`, the
stages on a record). Nothing here imports the machine model: the pipeline works on real data.
"""
