"""Continue a finished run from its last snapshot to a later end time (a warm restart).

    python docs/results/runup_convergence/extend.py RUN_DIR END_TIME

writes RUN_DIR.cont/ (probes, snapshots, summary), which analyse.py reads after RUN_DIR's own
snapshots.  Case 2's runs were first made to 26.5 s, but its first developed wave peaks on the
beach at 26-28 s (the analysis window from linear celerity, 18.5-26.5 s, opens on the ramp wave's
backwash and closes before that peak), so they are continued to 30 s.

A snapshot holds positions, velocities, densities and kinds in particle-id order, not the full
state, so the continuation is not bitwise the run that would have gone on: the Verlet history
starts again (v- = v, rho- = rho, as at t = 0), the neighbour grid is rebuilt and the friction
columns' lowest distances start at dp/2 (one step).  Those are perturbations of the size of the
step's own increments; the wall particles, the paddle's rest positions and mDBC's ghost nodes are
taken from the snapshot itself, so any run folder continues with its own particles.
"""
import json
import sys
from pathlib import Path

import numpy as np

from tsph.arch import host_real
from tsph.case import case_from_dict
from tsph.particles import PISTON, Particles
from tsph.walls import ghost_offsets
from tsph.simulation import Simulation
from tsph.snapshots import load_snapshot, snapshot_files


def extend(run: Path, end: float) -> Path:
    raw = json.loads((run / "case.json").read_text())
    raw["end_time"] = end
    raw["render"] = {**raw.get("render", {}), "enabled": False}
    case = case_from_dict(raw)
    t, snap = load_snapshot(snapshot_files(run)[-1])
    out = run.with_name(run.name + ".cont")
    sim = Simulation(case, threads=1, out_dir=out, render=False)
    built = sim.particles
    if len(built.kind) != len(snap["kind"]) or np.any((built.kind == PISTON) != (snap["kind"] == PISTON)):
        # the run's own particles (an earlier layout): rest positions from the snapshot
        rest = snap["pos"].copy()
        rest[snap["kind"] == PISTON, 0] -= sim.motion.position(t)
        kind = np.where(snap["kind"] == PISTON, PISTON, np.minimum(snap["kind"], 1)).astype(np.int32)
        ghost = ghost_offsets(case, rest, kind) if case.physics.boundary == "mdbc" else None
        built = Particles(rest, kind, snap["drho"], built.mass, built.domain_lo, built.domain_hi, ghost)
        sim = Simulation(case, threads=1, out_dir=out, render=False)
        sim.particles = built
        from tsph.sph.solver import Solver
        sim.solver = Solver(case, built, sim.motion)
    n = len(snap["kind"])
    state = {"pos": snap["pos"], "vel": snap["vel"], "vel_prev": snap["vel"], "drho": snap["drho"],
             "drho_prev": snap["drho"], "kind": snap["kind"].astype(np.int32), "pid": np.arange(n, dtype=np.int32),
             "pos_rest": built.pos, "time": np.float64(t), "steps": np.int64(0)}
    if built.ghost is not None:
        state["ghost"] = built.ghost
    if sim.solver.use_friction:
        state["friction_d_low"] = np.full(n, 0.5 * case.numerics.dp)
    state = {k: (v.astype(host_real()) if v.dtype.kind == "f" and v.ndim else v) for k, v in state.items()}
    sim.solver.load_state(state)
    sim._next_out = t + case.output.interval
    summary = sim.run()
    print(f"{run.name}: continued from t = {t:.3f} s to {sim.t:.3f} s, status {summary['status']}, "
          f"{summary.get('wall_time_s', 0):.0f} s")
    return out


if __name__ == "__main__":
    extend(Path(sys.argv[1]), float(sys.argv[2]))
