"""flightsim: a command-line batch flight simulator of the simplified flight model of Folfas, Kwok & Toh."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("flightsim")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0.0.0+unknown"
