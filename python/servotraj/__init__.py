"""servotraj: offline trajectory planning for servo-driven machines.

The compiled core lives in :mod:`servotraj._core`; this package re-exports it and adds the
Python API surface, the CLI, I/O, configs and plots.
"""
from ._core import *  # noqa: F401,F403
from ._core import __version__
from . import _core

__all__ = [name for name in dir(_core) if not name.startswith("_")] + ["__version__"]
