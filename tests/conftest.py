"""Shared helpers: small cases built in code, so tests do not depend on the bundled files' resolution."""
import sys
from pathlib import Path

import pytest

from tsph.studies import stress

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))


def cpu_info() -> dict:
    """The first value of each /proc/cpuinfo key (empty where there is none): the CPU's model
    name and SIMD flags, which decide what is bitwise reproducible."""
    info = {}
    try:
        for line in open("/proc/cpuinfo"):
            key, _, value = line.partition(":")
            info.setdefault(key.strip(), value.strip())
    except OSError:
        pass
    return info


def pytest_addoption(parser):
    parser.addoption("--arch", default="cpu", choices=("cpu", "cuda"),
                     help="the arch the tests' simulations run on (default cpu; cuda: tsph.studies.gpu_check)")


def pytest_configure(config):
    """--arch cuda: every Simulation asked for the CPU runs on CUDA instead (tests that run tsph
    in a subprocess, or time or digest the CPU, stay on it)."""
    arch = config.getoption("--arch")
    if arch != "cpu":
        import tsph.simulation as simulation

        real = simulation.init_taichi

        def on_arch(want="cpu", threads=None, *args, **kwargs):
            return real(arch, None, *args, **kwargs) if want == "cpu" else real(want, threads, *args, **kwargs)

        simulation.init_taichi = on_arch


def tank_case(width=0.4, depth=0.2, dp=0.01, water_width=None, end_time=0.5, **sections) -> dict:
    """A closed-bottom tank of `width`, water `depth` deep over `water_width` from the left wall."""
    return stress.tank_case(depth, width, dp, end_time=end_time, water_width=water_width,
                            interval=min(0.05, end_time), **sections)


@pytest.fixture
def tmp_renders(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    return tmp_path
