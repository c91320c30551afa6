"""The package's version, as installed (`0.0.0` when run from a source tree): written into every
run's `status.json` and the validation report, so that a result names the build that made it."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("emps")
except PackageNotFoundError:  # running from a source tree
    __version__ = "0.0.0"
