"""tsph on DualSPHysics 5.4's CaseDambreakVal2D geometry: a 1 m x 2 m water column in a 4 m wide
tank (the `tsph bench` dam break, `tsph.studies.bench.bench_case_dict`), about 21 000 particles,
DBC walls, coefsound 20, CFL 0.2, Verlet, simulated to t = 1 s with no output but the summary
figures; prints the particles, steps and wall time.

    python docs/results/dualsphysics/tsph_dambreak.py 2 1.41421356   # threads, h/dp (DualSPHysics' coefh = 1 in 2-D)
"""
import sys
import time

from tsph.case.sections import case_from_dict
from tsph.simulation import Simulation
from tsph.studies.bench import DAMBREAK_PARTICLES, bench_case_dict

threads, h_over_dp = int(sys.argv[1]), float(sys.argv[2])
raw = bench_case_dict(DAMBREAK_PARTICLES, h_over_dp)
raw["end_time"] = 1.0
raw["output"] = {"interval": 1.0}
raw["render"] = {"enabled": False}
sim = Simulation(case_from_dict(raw), threads=threads, out_dir=False)
w0 = time.perf_counter()
sim.advance(1.0)
wall = time.perf_counter() - w0
print(f"tsph: {sim.solver.n} particles, h/dp {h_over_dp:.4g}, {threads} threads: {sim.solver.steps} steps to "
      f"t = {sim.t:.3f} s in {wall:.1f} s (compile included)")
