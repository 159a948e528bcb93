"""Time a window of the README's main job (runup_case2 as bundled) from a saved state, so two
versions of the code can be timed side by side on the same developed swash.

    python docs/results/flume_speed/window.py save STATE.npz 14          # run to t = 14 s, save the state
    python docs/results/flume_speed/window.py time STATE.npz 2000 2      # time 2000 steps on 2 threads
    python docs/results/flume_speed/window.py time STATE.npz 1500 2 numerics.neighbour_skin=0.3   # a case field set

It times the steps itself rather than through `tsph.studies.bench.time_steps`, so that it times
the code before this round's changes too (its `time_steps` returned less).  `time` prints one line: wall, particle-steps/s, process CPU use, rebuilds per step, the host's
steal time over the window (from /proc/stat) and the stage split per step.  The state holds only
what the solver carries from step to step, so any version that reads the same fields restores it.
"""
import os
import sys
import time

import numpy as np

from tsph.arch import init_taichi
from tsph.case import load_case
from tsph.simulation import Simulation

CASE = "runup_case2"
WARMUP = 20  # steps before timing: the compile and the first rebuild after the restore


def _simulation(threads: int, overrides: list[str] = ()) -> Simulation:
    case = load_case(CASE, overrides)
    init_taichi("cpu", threads, case.numerics.precision)
    return Simulation(case, arch=None, out_dir=False, render=False)


def _cpu_ticks() -> tuple[int, int]:
    """(all, steal) jiffies of the host's CPUs so far."""
    fields = [int(v) for v in open("/proc/stat").readline().split()[1:]]
    return sum(fields), fields[7]


def save(path: str, until: float, threads: int = 2) -> None:
    sim = _simulation(threads)
    sim.advance(until)
    np.savez(path, **sim.solver.state())
    print(f"saved t = {sim.t:.3f} s after {sim.solver.steps} steps to {path}")


def window(path: str, steps: int, threads: int, overrides: list[str] = ()) -> None:
    sim = _simulation(threads, overrides)
    s = sim.solver
    s.load_state(dict(np.load(path)))
    for _ in range(WARMUP):
        s.step()
    rebuilds, stages, (all0, steal0) = s.neighbours.rebuilds, dict(s.stage_time), _cpu_ticks()
    c0, w0 = os.times(), time.perf_counter()
    for _ in range(steps):
        s.step()
    wall, c1 = time.perf_counter() - w0, os.times()
    all1, steal1 = _cpu_ticks()
    cpu = (c1.user - c0.user + c1.system - c0.system) / wall
    split = " ".join(f"{k} {1e3 * (s.stage_time[k] - stages[k]) / steps:.3f} ms" for k in s.stage_time)
    print(f"t = {s.time:.2f} s, {s.n} particles, {steps} steps, {threads} threads: wall {wall:.2f} s, "
          f"{s.n * steps / wall / 1e6:.2f} M particle-steps/s, CPU {100 * cpu:.0f} %, "
          f"rebuilds/step {(s.neighbours.rebuilds - rebuilds) / steps:.3f}, "
          f"steal {100 * (steal1 - steal0) / max(all1 - all0, 1):.1f} %, {split}")


if __name__ == "__main__":
    what, path, *rest = sys.argv[1:]
    if what == "save":
        save(path, float(rest[0]), *(int(v) for v in rest[1:]))
    else:
        window(path, int(rest[0]), int(rest[1]), rest[2:])
