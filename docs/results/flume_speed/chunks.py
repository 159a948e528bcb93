"""How Taichi 1.7.4 shares a CPU range-for between threads, and what the work queue changes.

    python docs/results/flume_speed/chunks.py 2

Two uneven loops, each item of work spinning the same time: 406 items with the work in items
50-240 (as the water fills part of a flume's 406 grid strips), and 23 221 items with none in
the first 4 022 (the flume's wall particles, which come first in its cell order's bottom rows)
and the same in every other.  Each is timed as Taichi's plain range-for and with its items
taken from a `tsph.sph.work.WorkQueue` in units of 64 items (`each_particle`, as the solver's
particle loops); printed per loop: wall time a call and the process's
CPU use (200 %: both threads busy throughout).
"""
import os
import sys
import time

import taichi as ti

threads = int(sys.argv[1]) if len(sys.argv) > 1 else 2
ti.init(arch=ti.cpu, cpu_max_num_threads=threads, log_level=ti.ERROR)

from tsph.sph.work import WorkQueue, each_particle  # noqa: E402  (after ti.init: it allocates a field)

LOOPS = {"406 strips, work in 50-240": (406, 50, 241, 20000),
         "23 221 particles, none in the first 4 022": (23221, 4022, 23221, 300)}
out = ti.field(float, 23221)
queue = WorkQueue(threads)


def kernels(n: int, lo: int, hi: int, spin: int):
    """The loop over n items, the work in items lo..hi-1, as a plain range-for and from the queue."""

    @ti.func
    def item(i):
        x = 0.0
        if lo <= i < hi:
            for k in range(spin):
                x = ti.sin(x) + 0.5
        out[i] = x

    @ti.kernel
    def plain():
        for i in range(n):
            item(i)

    @ti.kernel
    def queued():
        each_particle(queue, n, item)  # as the solver's particle loops

    return plain, queued


for loop, args in LOOPS.items():
    for name, kernel in zip(("Taichi's range-for", "work queue"), kernels(*args)):
        kernel()
        c0, w0 = os.times(), time.perf_counter()
        for _ in range(20):
            kernel()
        wall, c1 = time.perf_counter() - w0, os.times()
        cpu = (c1.user - c0.user + c1.system - c0.system) / wall
        print(f"{loop}, {name}: {1e3 * wall / 20:.1f} ms a call, CPU {100 * cpu:.0f} % ({threads} threads)")
