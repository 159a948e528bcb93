"""What two threads give on this machine without SPH: a compute-only kernel of a force pass's
length and a short gather kernel, 23 219 items each, with each thread's CPU use.

    python docs/results/flume_speed/compute_only.py 2
"""
import os
import sys
import time

import numpy as np
import taichi as ti

N = 23219  # the main job's particles

ti.init(arch=ti.cpu, cpu_max_num_threads=int(sys.argv[1]) if len(sys.argv) > 1 else 2)
out = ti.field(float, N)
src = ti.field(float, N)
index = ti.field(ti.i32, (N, 64))
near = np.arange(N)[:, None] + np.random.default_rng(0).integers(-300, 300, (N, 64))
index.from_numpy(np.clip(near, 0, N - 1).astype(np.int32))


@ti.kernel
def compute(m: ti.i32):
    for i in range(N):
        s = 0.0
        for k in range(m):
            s += ti.sin(s + i * 0.001 + k)
        out[i] = s


@ti.kernel
def gather():
    for i in range(N):
        s = 0.0
        for k in range(30):
            s += ti.sqrt(src[index[i, k]] + 1.0) * 0.5
        out[i] = s


def _thread_ticks() -> dict[str, int]:
    ticks = {}
    for tid in os.listdir("/proc/self/task"):
        stat = open(f"/proc/self/task/{tid}/stat").read().rsplit(")", 1)[1].split()
        ticks[tid] = int(stat[11]) + int(stat[12])
    return ticks


for name, fn in (("compute m=6", lambda: compute(6)), ("compute m=12", lambda: compute(12)), ("gather", gather)):
    fn()
    before, w0 = _thread_ticks(), time.perf_counter()
    for _ in range(300):
        fn()
    wall, after = time.perf_counter() - w0, _thread_ticks()
    busy = sorted(((after[t] - before.get(t, 0)) / os.sysconf("SC_CLK_TCK") / wall for t in after), reverse=True)
    print(f"{name}: {1e3 * wall / 300:.3f} ms/call, busiest threads " + " ".join(f"{100 * b:.0f} %" for b in busy[:3]))
