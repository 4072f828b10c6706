"""bench: a virtual test bench for the rotating dynamic absorber of a vertical washing machine.

The package follows the data path of the bench: a case (:mod:`bench.cases`) becomes motion
(:mod:`bench.model`), motion becomes a record, a record becomes orbits (:mod:`bench.signal`).

References
----------
Campos, R. O. and Nicoletti, R. (2014). Vibration reduction in vertical washing machine using a
rotating dynamic absorber. J. Braz. Soc. Mech. Sci. Eng. DOI 10.1007/s40430-014-0161-1
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("bench")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0.0.0+unknown"

__all__ = ["__version__"]
