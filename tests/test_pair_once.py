"""The pair-once force pass (numerics.pair_once, the CPU's default) against the gather pass it
replaces: the same pairs and terms, summed in another order, so a run's state agrees to float32
rounding, for each boundary model, friction variant and shifting (the brute-force comparison,
tests/test_forces.py, covers the terms both passes share on one state)."""
import numpy as np
import pytest

from tsph import load_case
from tsph.simulation import Simulation

DAMBREAK = ["numerics.dp=0.0146"]
STEPS = 300
RUNS = {
    "mdbc_smoothed": ("dambreak", DAMBREAK + ["physics.boundary=mdbc", "friction.method=smoothed", "friction.f=0.4"]),
    "adami_stepped": ("dambreak", DAMBREAK + ["physics.boundary=adami", "friction.method=stepped", "friction.f=0.4"]),
    "runup_column_shifting": ("runup_case2", ["numerics.dp=0.1", "friction.method=column",
                                              "friction.f=0.05", "numerics.shifting=fickian_surface"]),
}


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(RUNS))
def test_pair_once_and_gather_agree_to_rounding(name):
    base, overrides = RUNS[name]
    states = []
    for pair_once in (True, False):
        sim = Simulation(load_case(base, overrides + [f"numerics.pair_once={str(pair_once).lower()}"]), threads=2,
                         out_dir=False)
        assert sim.solver.neighbours.pair_once == pair_once
        for _ in range(STEPS):
            sim.solver.step()
        states.append(sim.solver.snapshot())
    once, gather = states
    for key, bound in (("pos", 1e-5), ("vel", 1e-3), ("drho", 1e-3)):
        scale = np.abs(gather[key]).max()
        assert scale > 0
        assert np.abs(once[key] - gather[key]).max() <= bound * scale, key
