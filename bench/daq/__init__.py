"""The virtual measurement chain: accelerometers on the tank, their conditioning, and the NI USB-6009.

:mod:`~bench.daq.sensors` (layout, specific force on tilted axes), :mod:`~bench.daq.chain` (IEPE sensor,
noise, AC coupling, analog anti-alias filter), :mod:`~bench.daq.usb6009` (ranges, multiplexer delay,
14-bit quantization, clipping). The model is seen only through point kinematics.
"""
