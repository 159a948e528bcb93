"""Time a window of the README's main job (runup_case2 as bundled) from a saved state, so two
versions of the code can be timed side by side on the same developed swash.

    python docs/results/flume_speed/window.py save STATE.npz 14          # run to t = 14 s, save the state
    python docs/results/flume_speed/window.py time STATE.npz 2000 2      # time 2000 steps on 2 threads
    python docs/results/flume_speed/window.py time STATE.npz 1500 2 numerics.neighbour_skin=0.3   # a case field set

It times the steps itself rather than through `tsph.studies.bench.time_steps`, so that it times
older code too (its `time_steps` returned less).  `profile` prints Taichi's kernel profile of
such a window, `lists` the time of each neighbour list's build (100 builds on the saved state),
`threads` each thread's CPU use over 4 x 100 back-to-back force passes, `versus` two variants
stepped in turn in one process (the machine's drift falls on both; "no-queue": without the
CPU's work queue).

    python docs/results/flume_speed/window.py profile STATE.npz 2000 2
    python docs/results/flume_speed/window.py lists STATE.npz 2
    python docs/results/flume_speed/window.py threads STATE.npz 2
    python docs/results/flume_speed/window.py versus STATE.npz 1000 2 "" "no-queue"

`time` prints one line: wall, particle-steps/s, process CPU use, rebuilds per step, the host's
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


def _simulation(threads: int, overrides: list[str] = (), profile: bool = False) -> Simulation:
    case = load_case(CASE, overrides)
    init_taichi("cpu", threads, case.numerics.precision)
    if profile:  # the same runtime with the kernel profiler on
        import taichi as ti

        ti.init(arch=ti.cpu, cpu_max_num_threads=threads, kernel_profiler=True, default_fp=ti.f32)
    return Simulation(case, arch=None, out_dir=False, render=False)


def _restored(path: str, threads: int, overrides: list[str] = (), profile: bool = False):
    """The solver at the saved state, after WARMUP steps."""
    s = _simulation(threads, overrides, profile).solver
    s.load_state(dict(np.load(path)))
    for _ in range(WARMUP):
        s.step()
    return s


def _cpu_ticks() -> tuple[int, int]:
    """(all, steal) jiffies of the host's CPUs so far."""
    fields = [int(v) for v in open("/proc/stat").readline().split()[1:]]
    return sum(fields), fields[7]


def save(path: str, until: float, threads: int = 2, overrides: list[str] = ()) -> None:
    sim = _simulation(threads, overrides)
    sim.advance(until)
    np.savez(path, **sim.solver.state())
    print(f"saved t = {sim.t:.3f} s after {sim.solver.steps} steps to {path}")


def window(path: str, steps: int, threads: int, overrides: list[str] = ()) -> None:
    s = _restored(path, threads, overrides)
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


def profile(path: str, steps: int, threads: int) -> None:
    import taichi as ti

    s = _restored(path, threads, profile=True)
    ti.profiler.clear_kernel_profiler_info()
    for _ in range(steps):
        s.step()
    ti.profiler.print_kernel_profiler_info("count")


def _per_call(fn, calls: int) -> tuple[float, float]:
    """(wall ms a call, process CPU use) over `calls` calls."""
    fn()
    c0, w0 = os.times(), time.perf_counter()
    for _ in range(calls):
        fn()
    wall, c1 = time.perf_counter() - w0, os.times()
    return 1e3 * wall / calls, (c1.user - c0.user + c1.system - c0.system) / wall


def lists(path: str, threads: int) -> None:
    nb = _restored(path, threads).neighbours
    for name, nl in (("neighbour_list", nb.neighbour_list), ("ghost_list", nb.ghost_list)):
        ms, cpu = _per_call(nl.build, 100)
        print(f"{name}.build {ms:.3f} ms/call, CPU {100 * cpu:.0f} %")


def _thread_ticks() -> dict[str, int]:
    ticks = {}
    for tid in os.listdir("/proc/self/task"):
        stat = open(f"/proc/self/task/{tid}/stat").read().rsplit(")", 1)[1].split()
        ticks[tid] = int(stat[11]) + int(stat[12])  # utime + stime
    return ticks


def threads_busy(path: str, threads: int) -> None:
    s = _restored(path, threads)
    for _ in range(4):
        before, w0 = _thread_ticks(), time.perf_counter()
        for _ in range(100):
            s.force_pass.forces(0)
        wall, after = time.perf_counter() - w0, _thread_ticks()
        busy = sorted(((after[t] - before.get(t, 0)) / os.sysconf("SC_CLK_TCK") / wall for t in after), reverse=True)
        print(f"forces {1e3 * wall / 100:.2f} ms/call, busiest threads " + " ".join(f"{100 * b:.0f} %" for b in busy[:3]))


def _variant(path: str, overrides: list[str]):
    """A solver of the case with `overrides` in the runtime already started, at the saved state
    after WARMUP steps; the override "no-queue" builds it without the CPU's work queue
    (tsph.sph.work), as the code before it ran."""
    from tsph.sph import solver as solver_module

    queue, overrides = "no-queue" not in overrides, [o for o in overrides if o != "no-queue"]
    archs = solver_module.CPU_ARCHS
    solver_module.CPU_ARCHS = archs if queue else ()  # read once, by the Solver's constructor
    try:
        s = Simulation(load_case(CASE, overrides), arch=None, out_dir=False, render=False).solver
    finally:
        solver_module.CPU_ARCHS = archs
    assert s.use_queue == queue
    s.load_state(dict(np.load(path)))
    for _ in range(WARMUP):
        s.step()
    return s


def versus(path: str, steps: int, threads: int, a: list[str], b: list[str]) -> None:
    """Two variants of the case (override lists a and b, `_variant`) restored from one state in
    one process and stepped in turn, a step of A then one of B, so that the machine's drift
    falls on both: each one's wall per step and stage split, and the ratio B / A of their
    medians over blocks of 50 steps."""
    _simulation(threads)  # the runtime both share
    s_a, s_b = _variant(path, a), _variant(path, b)
    walls = {"A": [], "B": []}
    stages = {k: dict(s.stage_time) for k, s in (("A", s_a), ("B", s_b))}
    block = {"A": 0.0, "B": 0.0}
    for k in range(steps):
        for name, s in (("A", s_a), ("B", s_b)):
            w0 = time.perf_counter()
            s.step()
            block[name] += time.perf_counter() - w0
        if (k + 1) % 50 == 0:
            for name in block:
                walls[name].append(block[name] / 50)
                block[name] = 0.0
    import statistics

    for name, s, over in (("A", s_a, a), ("B", s_b, b)):
        split = " ".join(f"{key} {1e3 * (s.stage_time[key] - stages[name][key]) / steps:.3f} ms" for key in s.stage_time)
        print(f"{name} {' '.join(over) or '(as bundled)'}: {1e3 * statistics.median(walls[name]):.3f} ms/step "
              f"(median of {len(walls[name])} blocks of 50), {split}")
    ratios = [wb / wa for wa, wb in zip(walls["A"], walls["B"])]
    print(f"B / A wall per step: median {statistics.median(ratios):.3f} (min {min(ratios):.3f}, max {max(ratios):.3f}) "
          f"over {len(ratios)} blocks, t = {s_a.time:.2f} s, {threads} threads")


if __name__ == "__main__":
    what, path, *rest = sys.argv[1:]
    if what == "save":
        save(path, float(rest[0]), int(rest[1]) if len(rest) > 1 else 2, rest[2:])
    elif what == "profile":
        profile(path, int(rest[0]), int(rest[1]))
    elif what == "lists":
        lists(path, int(rest[0]))
    elif what == "versus":  # versus STATE STEPS THREADS "A overrides" "B overrides"
        versus(path, int(rest[0]), int(rest[1]), rest[2].split(), rest[3].split())
    elif what == "threads":
        threads_busy(path, int(rest[0]))
    else:
        window(path, int(rest[0]), int(rest[1]), rest[2:])
