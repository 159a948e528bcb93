"""Whether this VM's idle vCPUs cost a parallel loop its second thread.

    python docs/results/flume_speed/vcpu_wake.py 2

A gather kernel the size of the flume's force pass (23 221 items, 40 neighbours each, a
Wendland-like term: ~1 ms a call) is timed in blocks of 200 calls, alternately with two
idle-priority spinner processes running (SIGCONT) and stopped (SIGSTOP).  A spinner at
SCHED_IDLE yields to any other thread at once, so it takes no time from the kernel; what it
changes is that neither vCPU halts while Taichi's workers sleep between loops (their pool waits
on a condition variable), so waking a worker needs no wake-up of a halted vCPU by the host.
Printed: each state's median ms a call and busiest threads' CPU use, and the ratio of the
paired blocks.
"""
import os
import signal
import statistics
import subprocess
import sys
import time

import numpy as np
import taichi as ti

threads = int(sys.argv[1]) if len(sys.argv) > 1 else 2
ti.init(arch=ti.cpu, cpu_max_num_threads=threads, log_level=ti.ERROR)
N, K, CALLS, ROUNDS = 23221, 40, 200, 8
a, b = ti.field(float, N), ti.Vector.field(2, float, N)
idx = ti.field(ti.i32, (N, K))
rng = np.random.default_rng(0)
idx.from_numpy(np.clip(np.arange(N)[:, None] + rng.integers(-200, 200, (N, K)), 0, N - 1).astype(np.int32))
b.from_numpy(rng.random((N, 2)).astype(np.float32))


@ti.kernel
def gather():
    for i in range(N):
        total = 0.0
        for k in range(K):
            r = b[i] - b[idx[i, k]]
            q = ti.sqrt(r.dot(r)) + 1e-3
            total += (1 - q) ** 4 * (1 + 4 * q) / q
        a[i] = total


def thread_ticks() -> dict:
    ticks = {}
    for tid in os.listdir("/proc/self/task"):
        stat = open(f"/proc/self/task/{tid}/stat").read().rsplit(")", 1)[1].split()
        ticks[tid] = int(stat[11]) + int(stat[12])
    return ticks


SPIN = "import os\nos.sched_setscheduler(0, os.SCHED_IDLE, os.sched_param(0))\nwhile True:\n    pass\n"
spinners = [subprocess.Popen([sys.executable, "-c", SPIN]) for _ in range(threads)]
gather()
ms, busy = {"stopped": [], "running": []}, {"stopped": [], "running": []}
try:
    for r in range(ROUNDS):
        for state in (("stopped", "running") if r % 2 == 0 else ("running", "stopped")):
            for p in spinners:
                p.send_signal(signal.SIGCONT if state == "running" else signal.SIGSTOP)
            t0, w0 = thread_ticks(), time.perf_counter()
            for _ in range(CALLS):
                gather()
            wall, t1 = time.perf_counter() - w0, thread_ticks()
            per = sorted(((t1[t] - t0.get(t, 0)) / os.sysconf("SC_CLK_TCK") / wall for t in t1), reverse=True)
            ms[state].append(1e3 * wall / CALLS)
            busy[state].append(per[:threads])
finally:
    for p in spinners:
        p.send_signal(signal.SIGCONT)
        p.kill()
for state in ms:
    per_thread = [statistics.median(t[k] for t in busy[state]) for k in range(threads)]
    print(f"spinners {state}: {statistics.median(ms[state]):.3f} ms a call (median of {ROUNDS} blocks of {CALLS}), "
          "busiest threads " + " ".join(f"{100 * v:.0f} %" for v in per_thread))
ratios = [s / r for s, r in zip(ms["stopped"], ms["running"])]
print(f"stopped / running: median {statistics.median(ratios):.2f} (min {min(ratios):.2f}, max {max(ratios):.2f}), "
      f"{threads} threads")
