"""Refactoring guard: short runs of the dam break with each boundary model and friction variant,
and of a run-up case (paddle, absorption, packing, mDBC, friction), must give bitwise the same
state and probe records as when the digests were recorded.  Floating-point bits depend on the
machine's instruction set and the Taichi version, so the digests are compared only on the
platform that recorded them; elsewhere the test is skipped and says why.

Record again (only for a change that is meant to change results, said so in its commit):
    python tests/test_digests.py          # writes tests/data/digests.json
"""
import hashlib
import json
import platform
import sys
from pathlib import Path

import numpy as np
import pytest

from conftest import cpu_info

DIGESTS = Path(__file__).parent / "data" / "digests.json"

RUNS = {
    "dambreak_dbc_stepped": ("dambreak", ["numerics.dp=0.0146", "end_time=0.12", "physics.boundary=dbc",
                                          "friction.method=stepped", "friction.f=0.4"]),
    "dambreak_dbc_relaxed": ("dambreak", ["numerics.dp=0.0146", "end_time=0.12", "physics.boundary=dbc",
                                          "physics.wall_relaxation=1"]),
    "dambreak_adami": ("dambreak", ["numerics.dp=0.0146", "end_time=0.12", "physics.boundary=adami"]),
    "dambreak_mdbc_smoothed": ("dambreak", ["numerics.dp=0.0146", "end_time=0.12", "physics.boundary=mdbc",
                                            "friction.method=smoothed", "friction.f=0.4"]),
    "dambreak_mdbc_symplectic": ("dambreak", ["numerics.dp=0.0146", "end_time=0.12", "physics.boundary=mdbc",
                                              "numerics.integrator=symplectic", "physics.density_diffusion=false"]),
    "runup_case2_smoothed": ("runup_case2", ["numerics.dp=0.1", "end_time=1.5", "output.interval=0.25",
                                             "friction.method=smoothed", "friction.f=0.1"]),
}


def platform_key() -> str:
    import taichi as ti

    info = cpu_info()
    simd = " ".join(f for f in info.get("flags", "").split() if f.startswith(("avx", "fma", "sse4")))
    return f"taichi {ti.__version__} {platform.system()} {platform.machine()} {info.get('model name', '')} [{simd}]"


def run_digest(name: str) -> str:
    from tsph.case import load_case
    from tsph.simulation import Simulation

    case_name, sets = RUNS[name]
    sim = Simulation(load_case(case_name, sets), threads=2, out_dir=False)
    sim.run()
    h = hashlib.sha256()
    for key, value in sorted(sim.solver.state().items()):
        h.update(key.encode())
        h.update(np.ascontiguousarray(value).tobytes())
    for probe in sim.probes:
        h.update(probe.name.encode())
        h.update(np.ascontiguousarray(probe.table()).tobytes())
    return h.hexdigest()


def _recorded() -> dict:
    return json.loads(DIGESTS.read_text())


@pytest.mark.parametrize("name", sorted(RUNS))
def test_short_runs_are_bitwise_as_recorded(name):
    recorded = _recorded()
    if recorded["platform"] != platform_key():
        pytest.skip(f"digests recorded on '{recorded['platform']}', this is '{platform_key()}'")
    assert run_digest(name) == recorded["runs"][name]


if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
    record = {"platform": platform_key(), "runs": {n: run_digest(n) for n in sorted(RUNS)}}
    DIGESTS.write_text(json.dumps(record, indent=2) + "\n")
