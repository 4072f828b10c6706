"""bench: a virtual test bench for the rotating dynamic absorber of a vertical washing machine.

The package follows the data path of the bench: a case (:mod:`bench.cases`) becomes motion
(:mod:`bench.model`), motion becomes a record, a record becomes orbits (:mod:`bench.signal`).

References
----------
Campos, R. O. and Nicoletti, R. (2014). Vibration reduction in vertical washing machine using a
rotating dynamic absorber. J. Braz. Soc. Mech. Sci. Eng. DOI 10.1007/s40430-014-0161-1
"""

#: the one place the version is written (pyproject.toml reads it; importlib.metadata would cost 25 ms of
#: every command's start-up)
__version__ = "0.2.0"

__all__ = ["__version__"]
