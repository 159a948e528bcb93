"""Where a study's independent runs execute: `run_jobs` hands each job to a fresh Python process
and yields the results as they finish.

* Locally (the default): `workers` threads on this machine, each starting one child process per
  job (no service to run).  On Ctrl-C each running child gets one SIGTERM: it checkpoints and stops.
* On a Dask distributed scheduler (`--scheduler ADDRESS`, or the TSPH_SCHEDULER variable): each
  job is a task; the worker that takes it starts the same child process.  `dask scheduler` and
  `dask worker` run on any machines (dask-jobqueue starts workers on SLURM / PBS).  A worker lost
  mid-run (killed, machine gone) costs that run only: Dask hands the task to another worker.
  `distributed` is imported only here, only when a scheduler is named (`pip install "tsph[cluster]"`).

Why a fresh process per job on both paths: Taichi owns one runtime per process and compiles the
kernels from the source files it loaded, so a process kept from an earlier run would carry its
runtime (arch, threads, precision) and its code into the next.  The child exits by itself when
the process that started it dies (`_exit_with_parent`), so a lost worker leaves no run behind.

A job function never raises for a bad run (it returns an error row); `run_jobs` yields a
`ChildDied` in place of a result when the child process ended without one (killed, out of
memory, a crash in native code): the caller's error row.
"""
from __future__ import annotations

import importlib
import os
import pickle
import signal
import subprocess
import sys
import tempfile
import threading
import time
import uuid
from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Iterator

from ..errors import SchedulerError

SCHEDULER_ENV = "TSPH_SCHEDULER"
CONNECT_TIMEOUT_S = 10


class ChildDied(Exception):
    """The job's process ended without a result."""


@contextmanager
def scheduler_client(given: str | None) -> Iterator:
    """The Dask client of the scheduler a study uses (`given`, else $TSPH_SCHEDULER), closed on
    leaving; None when there is none and the study runs on this machine.  An unreachable or
    malformed address is refused here, so call it before anything is written."""
    address = given or os.environ.get(SCHEDULER_ENV) or None
    client = connect(address) if address else None
    try:
        yield client
    finally:
        if client is not None:
            client.close()


def connect(address: str):
    """A Dask client on `address`, or one line saying why not (before anything is written)."""
    try:
        from distributed import Client
        from distributed.comm import resolve_address
    except ImportError:
        raise SchedulerError(f"--scheduler {address}: needs the 'distributed' package: "
                        'pip install "tsph[cluster]"') from None
    try:
        resolve_address(address)  # a malformed address or unknown host, before a client exists
    except (OSError, ValueError) as err:
        raise SchedulerError(f"--scheduler {address}: not an address of this network ({_first_line(err)}); "
                        "e.g. tcp://head:8786") from None
    try:
        return Client(address, timeout=f"{CONNECT_TIMEOUT_S}s", set_as_default=False)
    except (OSError, TimeoutError, ValueError, TypeError) as err:
        raise SchedulerError(f"--scheduler {address}: no Dask scheduler answers there ({_first_line(err)})") from None


def _first_line(err: BaseException) -> str:
    return str(err).splitlines()[0] if str(err) else type(err).__name__


# ------------------------------------------------------------------ one job in a fresh process
_CHILDREN: dict[str, set[subprocess.Popen]] = {}  # this process's running children, by study token
_STOPPED: set[str] = set()  # studies stopped in this process
_LOCK = threading.Lock()


def in_fresh_process(target: str, job: Any, token: str, label: str = "") -> Any:
    """`target(job)` ("package.module:function") in a new Python process; its return value, or a
    ChildDied (returned, not raised, so that Dask never retries a run that failed by itself).
    The child's own lines on stderr (`tsph: ...`: its progress) are passed on to this process's
    stderr as they come, prefixed with `label` (on a Dask worker: the worker's log)."""
    with tempfile.TemporaryDirectory(prefix="tsph-job-") as tmp:
        given, result = Path(tmp) / "job.pickle", Path(tmp) / "result.pickle"
        given.write_bytes(pickle.dumps((target, job)))
        with _LOCK:  # a study stopped meanwhile starts nothing more (its cancel may come first)
            if token in _STOPPED:
                return ChildDied("stopped before it started")
            proc = subprocess.Popen([sys.executable, "-m", __name__, str(given), str(result), str(os.getpid())],
                                    stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                    start_new_session=True)  # a terminal's Ctrl-C reaches it once, from here
            _CHILDREN.setdefault(token, set()).add(proc)
        lines = []
        try:
            for raw in proc.stderr:
                line = raw.decode(errors="replace").rstrip()
                lines.append(line)
                if line.startswith("tsph: "):
                    print(f"tsph: [{label}] {line[6:]}" if label else line, file=sys.stderr, flush=True)
            proc.wait()
        finally:
            with _LOCK:
                _CHILDREN[token].discard(proc)
                if not _CHILDREN[token]:
                    del _CHILDREN[token]
        if result.is_file():
            return pickle.loads(result.read_bytes())
        lines = [ln for ln in lines if ln.strip()]
        how = (f"killed by signal {-proc.returncode}" if proc.returncode < 0 else f"exit code {proc.returncode}")
        return ChildDied(f"its process ended without a result ({how})" + (f": {lines[-1]}" if lines else ""))


def stop_children(token: str, sig: int = signal.SIGTERM) -> int:
    """Ask this process's children of study `token` to stop (a run checkpoints on SIGTERM) and
    start no more; how many were running."""
    with _LOCK:
        _STOPPED.add(token)
        procs = list(_CHILDREN.get(token, ()))
    for proc in procs:
        try:
            proc.send_signal(sig)
        except OSError:
            pass
    return len(procs)


def _exit_with_parent(parent: int) -> None:
    """A daemon thread that ends this process once `parent` is gone (it is then re-parented)."""
    def watch():
        while os.getppid() == parent:
            time.sleep(0.5)
        os._exit(3)

    threading.Thread(target=watch, daemon=True, name="tsph-parent-watch").start()


def _child_main(given: str, result: str, parent: str) -> None:
    _exit_with_parent(int(parent))
    target, job = pickle.loads(Path(given).read_bytes())
    module, name = target.split(":")
    value = getattr(importlib.import_module(module), name)(job)
    partial = Path(result + ".partial")
    partial.write_bytes(pickle.dumps(value))
    os.replace(partial, result)  # the result is there whole or not at all


# ------------------------------------------------------------------ many jobs
def run_jobs(target: str, jobs: list, workers: int = 1, names: list[str] | None = None,
             client=None) -> Iterator[tuple[int, Any]]:
    """(index, result) for every job as it finishes: each a task of the Dask `client`
    (scheduler_client), or with none `workers` local child processes at a time.  Use it as
    `with contextlib.closing(run_jobs(...)) as results:` - closing it early (an exception in the
    caller, Ctrl-C) cancels the jobs not started and stops the running ones."""
    token = uuid.uuid4().hex[:12]
    if client is not None:
        yield from _on_dask(target, jobs, client, token, names)
        return
    pool = ThreadPoolExecutor(max(1, workers), thread_name_prefix="tsph-job")
    futures = {pool.submit(in_fresh_process, target, job, token, names[i] if names else ""): i
               for i, job in enumerate(jobs)}
    try:
        pending = set(futures)
        while pending:
            done, pending = wait(pending, timeout=0.5, return_when=FIRST_COMPLETED)
            for fut in done:
                yield futures[fut], fut.result()
    finally:
        for fut in futures:
            fut.cancel()
        stop_children(token)
        pool.shutdown(wait=True)


def _on_dask(target: str, jobs: list, client, token: str, names) -> Iterator[tuple[int, Any]]:
    from distributed import as_completed

    futures = []
    try:
        for i, job in enumerate(jobs):
            key = f"tsph-{(names[i] if names else i)}-{token}"
            futures.append(client.submit(in_fresh_process, target, job, token, names[i] if names else "", key=key,
                                         pure=False))
        index = {fut.key: i for i, fut in enumerate(futures)}
        for fut in as_completed(futures, loop=client.loop):
            yield index[fut.key], fut.result()
    finally:
        unfinished = [f for f in futures if not f.done()]
        if unfinished:
            client.cancel(unfinished)
            try:  # a cancelled task's thread keeps waiting on its child: stop the children themselves
                client.run(stop_children, token)
            except Exception:  # a worker gone meanwhile has no children left to stop
                pass


if __name__ == "__main__":
    _child_main(*sys.argv[1:4])
