"""Refactoring guard: short runs of the dam break with each boundary model and friction variant,
and of a run-up case (paddle, absorption, packing, mDBC, friction), must give the same results
as when they were recorded, checked two ways:

* bitwise: a digest of the final state and the probe records (less their diagnostic columns).  Floating-point bits depend on the
  instruction set, the CPU generation LLVM compiles for and the Taichi version, so digests are
  kept per platform key (Taichi version, OS, CPU model name, family and model number, SIMD
  flags: two AMD EPYC of one name and the same flags, a Zen 1 and a Zen 3, gave other bits) and
  compared where this machine's key is recorded; elsewhere that test skips and names the key to
  record.
* everywhere: a few observables of each run (the fluid's centre of mass and kinetic energy, each
  probe record's mean) against the recorded values within GOLDEN_RTOL, which the last bits of
  another instruction set or thread count cannot reach and a changed result does.

Record this machine (only on a commit whose results are trusted; a change meant to change
results records every key again and says so in its commit):
    python tests/test_digests.py                 # adds or replaces this key in tests/data/digests.json
    python tests/test_digests.py --observables   # ... and the observables too (a meant change of results)
"""
import hashlib
import json
import math
import platform
import sys
from pathlib import Path

import numpy as np
import pytest

from conftest import cpu_info
from tsph.sph.particles import FLUID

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
    "runup_case2_column": ("runup_case2", ["numerics.dp=0.1", "end_time=1.5", "output.interval=0.25",
                                           "friction.method=column", "friction.f=0.05"]),
}


def platform_key() -> str:
    import taichi as ti

    info = cpu_info()
    simd = " ".join(f for f in info.get("flags", "").split() if f.startswith(("avx", "fma", "sse4")))
    family = f" (family {info['cpu family']} model {info['model']})" if "cpu family" in info and "model" in info else ""
    return (f"taichi {ti.__version__} {platform.system()} {platform.machine()} {info.get('model name', '')}{family} "
            f"[{simd}]")


def measure(name: str) -> tuple[str, dict[str, float]]:
    """The run's digest and observables, read before the next run re-initialises Taichi."""
    from tsph.case.sections import load_case
    from tsph.simulation import Simulation

    case_name, sets = RUNS[name]
    sim = Simulation(load_case(case_name, sets), threads=2, out_dir=False)
    sim.run()
    return digest(sim), observables(sim)


def digest(sim) -> str:
    h = hashlib.sha256()
    for key, value in sorted(sim.solver.state().items()):
        h.update(key.encode())
        h.update(np.ascontiguousarray(value).tobytes())
    for probe in sim.probes:  # its diagnostic columns (a run-up gauge's sheet) are functions of the same
        h.update(probe.name.encode())  # particles as its reading: the observables check them
        kept = [k for k, column in enumerate(probe.columns) if column not in probe.diagnostics]
        h.update(np.ascontiguousarray(probe.table()[:, kept]).tobytes())
    return h.hexdigest()


def observables(sim) -> dict[str, float]:
    """What a changed result moves and the last bits do not: the fluid's centre of mass and
    kinetic energy per unit mass, the time reached, and each probe column's mean."""
    snap = sim.solver.snapshot()
    fluid = snap["kind"] == FLUID
    pos, vel = snap["pos"][fluid].astype(float), snap["vel"][fluid].astype(float)
    out = {"t": sim.t, "x_mean": pos[:, 0].mean(), "y_mean": pos[:, 1].mean(),
           "ke_per_mass": 0.5 * float((vel**2).sum(axis=1).mean())}
    for probe in sim.probes:
        table = probe.table()
        for k, column in enumerate(probe.columns[1:], start=1):
            out[f"{probe.name}.{column}"] = float(np.nanmean(table[:, k])) if len(table) else float("nan")
    return {k: float(v) for k, v in out.items()}


GOLDEN_RTOL = 2e-3   # relative, of each observable's scale ...
GOLDEN_FLOOR = 1e-4  # ... where it is near zero, this absolute [the observable's unit]


def _recorded() -> dict:
    return json.loads(DIGESTS.read_text())


@pytest.fixture(scope="module")
def runs():
    """Each run once for both checks: name -> (digest, observables)."""
    cache = {}

    def get(name):
        if name not in cache:
            cache[name] = measure(name)
        return cache[name]
    return get


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(RUNS))
def test_short_runs_are_bitwise_as_recorded(name, runs):
    platforms = _recorded()["platforms"]
    if platform_key() not in platforms:
        pytest.skip(f"no digests for '{platform_key()}' (recorded: {'; '.join(platforms)}); "
                    "python tests/test_digests.py records them")
    if name not in platforms[platform_key()]:
        pytest.skip(f"{name} was added after this key's digests were recorded")
    assert runs(name)[0] == platforms[platform_key()][name]


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(RUNS))
def test_short_runs_observe_as_recorded_on_any_machine(name, runs):
    golden = _recorded()["observables"][name]
    got = runs(name)[1]
    assert set(got) == set(golden)
    off = {k: (got[k], v) for k, v in golden.items()
           if not (math.isnan(v) and math.isnan(got[k])) and not abs(got[k] - v) <= max(GOLDEN_RTOL * abs(v), GOLDEN_FLOOR)}
    assert not off, off


if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
    record = _recorded() if DIGESTS.is_file() else {}
    measured = {n: measure(n) for n in sorted(RUNS)}
    record.setdefault("platforms", {})[platform_key()] = {n: d for n, (d, _) in measured.items()}
    observed = record.setdefault("observables", {})
    for n, (_, obs) in measured.items():
        if "--observables" in sys.argv or n not in observed:
            observed[n] = obs
    DIGESTS.write_text(json.dumps(record, indent=2) + "\n")
