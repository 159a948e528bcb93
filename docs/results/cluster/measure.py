"""A sweep through a Dask scheduler and two worker processes against the local pool, on the same
runs, and the fault test: a worker killed mid-run.  As the README's cluster section, on one
machine (the scheduler and the workers are separate processes started from the command line):

    python3 docs/results/cluster/measure.py [--repeats 2] [--out renders/cluster]

Writes sweeps.csv (one row per sweep: where, repeat, wall time) and fault.csv beside this file.
"""
from __future__ import annotations

import argparse
import csv
import os
import platform
import signal
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).parent
RUNS = ["dambreak", "--param", "friction.f", "--values", "0,0.1,0.2,0.4", "--set", "friction.method=column",
        "--set", "end_time=0.1", "--threads", "1"]
PORT = 8799


def sweep(out: Path, *extra: str) -> float:
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "tsph.cli", "sweep", *RUNS, "--out", str(out), *extra], check=True,
                   stdout=subprocess.DEVNULL)
    return time.perf_counter() - start


def start_cluster(log: Path) -> list[subprocess.Popen]:
    """`dask scheduler` and two `dask worker --nthreads 1` processes, as on two machines."""
    fh = open(log, "a")
    procs = [subprocess.Popen(["dask", "scheduler", "--port", str(PORT), "--dashboard-address", ":0"],
                              stdout=fh, stderr=fh)]
    time.sleep(3)
    procs += [subprocess.Popen(["dask", "worker", f"tcp://127.0.0.1:{PORT}", "--nthreads", "1", "--name", f"w{k}"],
                               stdout=fh, stderr=fh) for k in range(2)]
    time.sleep(5)
    return procs


def worker_pids() -> list[int]:
    """The worker processes (the nanny's children running tasks) that have a tsph child now."""
    out = subprocess.run(["ps", "-eo", "pid,ppid,args"], capture_output=True, text=True).stdout.splitlines()
    rows = [ln.split(None, 2) for ln in out[1:]]
    return sorted({int(ppid) for pid, ppid, args in rows if "tsph.studies.dispatch" in args})


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--out", type=Path, default=Path("renders/cluster"))
    args = ap.parse_args()
    root = args.out / time.strftime("%Y%m%d-%H%M%S")
    root.mkdir(parents=True)
    procs = start_cluster(root / "cluster.log")
    address = f"tcp://127.0.0.1:{PORT}"
    rows = []
    try:
        for k in range(args.repeats):  # interleaved, so both see the same machine
            rows.append({"where": "local pool, 2 workers", "repeat": k,
                         "wall_s": round(sweep(root / f"local-{k}", "--workers", "2"), 1)})
            rows.append({"where": "dask scheduler, 2 worker processes", "repeat": k,
                         "wall_s": round(sweep(root / f"dask-{k}", "--scheduler", address), 1)})
            print(rows[-2], rows[-1], flush=True)
        # the fault: once the runs have checkpointed, one worker process is killed (SIGKILL)
        fault = root / "fault"
        start = time.perf_counter()
        client = subprocess.Popen([sys.executable, "-m", "tsph.cli", "sweep", *RUNS, "--out", str(fault),
                                   "--scheduler", address, "--checkpoint-every", "0.05"],
                                  stdout=subprocess.PIPE, text=True)
        while not list((fault / ".partial").glob("*/checkpoint.npz")):
            time.sleep(0.1)
        victims = worker_pids()
        os.kill(victims[0], signal.SIGKILL)
        killed_at = time.perf_counter() - start
        lines = client.communicate()[0].splitlines()
        fault_rows = list(csv.DictReader(open(fault / "sweep.csv")))
        with open(HERE / "fault.csv", "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["value", "status", "attempts", "front_rms_no_shift", "same_as_local"])
            local = {r["value"]: r for r in csv.DictReader(open(root / "local-0" / "sweep.csv"))}
            for r in fault_rows:
                same = all((fault / Path(r["run_dir"]).name / p).read_bytes() ==
                           (root / "local-0" / Path(r["run_dir"]).name / p).read_bytes()
                           for p in ("front.csv", "backwall_height.csv"))
                w.writerow([r["value"], r["status"], r["attempts"], r["front_rms_no_shift"],
                            "yes" if same and r["front_rms_no_shift"] == local[r["value"]]["front_rms_no_shift"]
                            else "no"])
        print(f"killed worker pid {victims[0]} at {killed_at:.1f} s; sweep rc {client.returncode}")
        print("\n".join(ln for ln in lines if "done" in ln))
    finally:
        for p in procs[::-1]:
            p.send_signal(signal.SIGINT)
        for p in procs:
            p.wait(timeout=30)
    with open(HERE / "sweeps.csv", "w", newline="") as fh:
        fh.write(f"# {' '.join(RUNS)}; {platform.node()} ({os.cpu_count()} cores), "
                 f"{time.strftime('%Y-%m-%d')}\n")
        w = csv.DictWriter(fh, fieldnames=["where", "repeat", "wall_s"])
        w.writeheader()
        w.writerows(rows)


if __name__ == "__main__":
    main()
