"""Speed of a run-up flow from one of its checkpoints: the swash, not the still water at t = 0.

    python docs/results/neighbour_list/developed.py RUN_FOLDER [--threads 2] [--steps 300]
        [--repeats 3] [--set numerics.neighbour_skin=0.4 ...] [--csv out.csv]

RUN_FOLDER is a run's folder with case.json and checkpoint.npz (a run started with
--checkpoint-every).  `--set` changes the case as `tsph run --set` does; it may change what is
computed (a skin changes the cells, so the summation order), which a timing does not mind.
Prints, and appends to `--csv`: particle-steps/s (median of the repeats), ms per step by stage,
grid rebuilds per 100 steps, and the candidates and true neighbours per fluid particle.
"""
import argparse
import csv
import json
import sys
from pathlib import Path

import numpy as np

from tsph.case.sections import case_from_dict
from tsph.simulation import Simulation
from tsph.studies.bench import bench_result, time_steps


def measure(folder: Path, threads: int, steps: int, repeats: int, sets: list[str]) -> dict:
    case = case_from_dict(json.loads((folder / "case.json").read_text()), sets)
    with np.load(folder / Simulation.CHECKPOINT) as data:
        ck = {k: data[k] for k in data.files}
    sim = Simulation(case, threads=threads, out_dir=False, render=False, _checkpoint=ck)
    solver = sim.solver
    for _ in range(20):  # compilation and the first grid build
        solver.step()
    t0, rebuilt = solver.time, solver.neighbours.rebuilds
    rates, splits = zip(*(time_steps(solver, steps) for _ in range(repeats)))
    r = bench_result(sim, case, list(rates), list(splits), steps, t0)  # what `tsph bench` reports
    ps, pairs = r["particle_steps_per_s"], r["pairs_per_fluid_particle"]
    return {"run": folder.name, "sets": " ".join(sets), "threads": threads, "particles": solver.n,
            "from_t": round(t0, 3), "M_particle_steps_per_s": round(ps["median"] / 1e6, 3),
            "min": round(ps["min"] / 1e6, 3), "max": round(ps["max"] / 1e6, 3),
            **{f"{k}_ms": round(v, 3) for k, v in r["stage_ms_per_step"].items()},
            "rebuilds_per_100_steps": round(100 * (solver.neighbours.rebuilds - rebuilt) / (steps * repeats), 2),
            "candidates": round(pairs["candidates"], 1), "neighbours": round(pairs["neighbours"], 1)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folder", type=Path)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--set", action="append", default=[], dest="sets")
    ap.add_argument("--csv", type=Path)
    a = ap.parse_args(argv)
    row = measure(a.folder, a.threads, a.steps, a.repeats, a.sets)
    print(", ".join(f"{k} {v}" for k, v in row.items()))
    if a.csv:
        new = not a.csv.exists()
        with a.csv.open("a", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(row))
            if new:
                w.writeheader()
            w.writerow(row)
    return 0


if __name__ == "__main__":
    sys.exit(main())
