"""tsph: weakly compressible SPH for coastal wave run-up with bed friction, on Taichi."""
import os

from .version import __version__  # noqa: E402  (first: no Taichi)
os.environ.setdefault("ENABLE_TAICHI_HEADER_PRINT", "0")  # tsph prints the arch it got instead

from .case.sections import Case, load_case  # noqa: E402
from .errors import CaseError  # noqa: E402
from .result import RunResult  # noqa: E402


def __getattr__(name):  # Simulation imports Taichi: load it on first use only
    if name == "Simulation":
        from .simulation import Simulation
        return Simulation
    raise AttributeError(name)


__all__ = ["Case", "CaseError", "load_case", "RunResult", "Simulation", "__version__"]
