"""Studies on a Dask distributed scheduler (tsph.studies.dispatch): a real LocalCluster of two
worker processes with one thread each, against the local pool."""
import _thread
import csv
import json
import logging
import os
import signal
import threading
import time
from pathlib import Path

import pytest

distributed = pytest.importorskip("distributed")

from tsph.cli import main  # noqa: E402
from tsph.studies import dispatch  # noqa: E402
from tsph.studies.stress import run_stress  # noqa: E402
from tsph.studies.sweep import PARTIAL, run_sweep  # noqa: E402

SMALL = ("friction.method=smoothed", "numerics.dp=0.0073", "end_time=0.1", "output.interval=0.005")
VALUES = ["0", "0.5"]
TIMING = {"wall_time_s", "particle_steps_per_s", "run_dir", "attempts"}  # what may differ between two sweeps


@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                  silence_logs=logging.CRITICAL) as c, distributed.Client(c) as client:
        yield c, client


@pytest.fixture(scope="module")
def local_sweep(tmp_path_factory):
    return run_sweep(["dambreak"], "friction.f", VALUES, SMALL, workers=2, threads=1,
                     out=tmp_path_factory.mktemp("pool") / "sweep", report=lambda line: None)


def rows(folder: Path) -> list[dict]:
    return list(csv.DictReader(open(folder / "sweep.csv")))


def same_results(a: Path, b: Path) -> None:
    """Two sweeps computed the same: the table's values, and each run's probe records and
    validation bitwise."""
    ra, rb = rows(a), rows(b)
    assert [{k: v for k, v in r.items() if k not in TIMING} for r in ra] == \
           [{k: v for k, v in r.items() if k not in TIMING} for r in rb]
    for r in ra:
        name = Path(r["run_dir"]).name
        for probe in ("front.csv", "backwall_height.csv"):
            assert (a / name / probe).read_bytes() == (b / name / probe).read_bytes(), (name, probe)
        va, vb = (json.loads((f / name / "summary.json").read_text())["validation"] for f in (a, b))
        assert va == vb


def test_a_sweep_through_a_scheduler_gives_the_local_pools_results_bitwise(cluster, local_sweep, tmp_path, capsys):
    c, _ = cluster
    argv = ["sweep", "dambreak", "--param", "friction.f", "--values", ",".join(VALUES), "--scheduler",
            c.scheduler_address, "--out", str(tmp_path / "dask")] + [f"--set={s}" for s in SMALL]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert f"2 of 2 runs to make on the Dask scheduler {c.scheduler_address}" in out and "sweep 2/2 done" in out
    assert all(r["status"] == "ok" and r["attempts"] == "1" for r in rows(tmp_path / "dask"))
    same_results(local_sweep, tmp_path / "dask")
    assert not (tmp_path / "dask" / PARTIAL).exists()
    assert json.loads((tmp_path / "dask" / "sweep.json").read_text())["scheduler"] == c.scheduler_address


@pytest.mark.slow
def test_a_worker_killed_mid_run_costs_only_a_retry_from_its_checkpoint(cluster, local_sweep, tmp_path):
    c, client = cluster
    folder = tmp_path / "killed"
    staged = folder / PARTIAL / "dambreak_friction.f=0.5" / "checkpoint.npz"
    killed = []

    def kill_when_checkpointed():
        deadline = time.time() + 120
        while not staged.exists() and time.time() < deadline:
            time.sleep(0.05)
        pids = client.run(os.getpid)
        children = client.run(lambda: [p.pid for procs in dispatch._CHILDREN.values() for p in procs])
        for worker, keys in client.processing().items():
            if any("f=0.5" in str(k) for k in keys):
                os.kill(pids[worker], signal.SIGKILL)  # the machine is lost: no chance to clean up
                killed.append(children[worker])

    killer = threading.Thread(target=kill_when_checkpointed)
    killer.start()
    lines = []
    run_sweep(["dambreak"], "friction.f", VALUES, SMALL, scheduler=c.scheduler_address, out=folder,
              checkpoint_every=0.02, report=lines.append)
    killer.join()
    assert killed, "the run finished before its worker could be killed"
    for pid in killed[0]:  # the lost worker's child noticed and exited: no orphan goes on writing
        with pytest.raises(ProcessLookupError):
            os.kill(pid, 0)
    got = {r["value"]: r for r in rows(folder)}
    assert [r["status"] for r in got.values()] == ["ok", "ok"]
    assert got["0.5"]["attempts"] == "2" and got["0"]["attempts"] == "1"
    assert any("friction.f=0.5: ok" in ln and "try 2" in ln for ln in lines)
    same_results(local_sweep, folder)  # continued from its checkpoint: bitwise the run never stopped
    assert not (folder / PARTIAL).exists()


@pytest.mark.parametrize("where", ["local", "dask"])
def test_ctrl_c_stops_the_runs_in_flight_and_keeps_the_finished(where, cluster, tmp_path):
    c, client = cluster
    folder = tmp_path / where
    # a shell's background job inherits SIGINT ignored, and then Python installs no Ctrl-C handler
    # and interrupt_main() does nothing: give the test the handler an interactive run has
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        _ctrl_c_a_sweep(where, client, c, folder)
    finally:
        signal.signal(signal.SIGINT, previous)


def _ctrl_c_a_sweep(where, client, c, folder):

    def report(line):
        if "1/2 done" in line:
            _thread.interrupt_main()  # as Ctrl-C on the client

    start = time.time()
    with pytest.raises(KeyboardInterrupt):
        run_sweep(["dambreak"], "end_time", ["0.01", "20"], SMALL[:-2], workers=2, threads=1, out=folder,
                  scheduler=c.scheduler_address if where == "dask" else None, checkpoint_every=0.005, report=report)
    assert time.time() - start < 120  # the 20 s run (hours here) was stopped
    got = {r["value"]: r["status"] for r in rows(folder)}
    assert got == {"0.01": "ok", "20": "stopped"}
    assert (folder / "dambreak_end_time=0.01" / "summary.json").is_file()
    assert not (folder / "dambreak_end_time=20").exists()  # a stopped run is not passed off as one
    if where == "local":  # its child stopped at a step boundary and left a checkpoint to continue from
        assert (folder / PARTIAL / "dambreak_end_time=20" / "checkpoint.npz").is_file()
    deadline = time.time() + 30
    while running_children(where, client) and time.time() < deadline:
        time.sleep(0.2)
    assert not running_children(where, client)  # no run goes on behind the user's back


def running_children(where: str, client) -> int:
    count = lambda: sum(len(v) for v in dispatch._CHILDREN.values())  # noqa: E731
    return count() if where == "local" else sum(client.run(count).values())


def test_the_stress_matrix_runs_on_a_scheduler(cluster, tmp_path):
    c, _ = cluster
    folder, got = run_stress(quick=True, only="obstacle", out=tmp_path / "stress", scheduler=c.scheduler_address,
                             log=lambda line: None)
    assert [r["result"] for r in got] == ["PASS"] and got[0]["steps"] > 0
    assert "onto a low obstacle" in (folder / "stress.csv").read_text()


@pytest.mark.parametrize("address", ["tcp://127.0.0.1:9", "nonsense::"])
def test_an_unreachable_scheduler_is_one_line_and_writes_nothing(address, tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(dispatch, "CONNECT_TIMEOUT_S", 2)
    monkeypatch.setenv(dispatch.SCHEDULER_ENV, address)  # the variable is the option's default
    assert main(["sweep", "dambreak", "--param", "friction.f", "--values", "0", "--out", str(tmp_path / "s")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"tsph: error: --scheduler {address}: ") and "\n" not in err
    assert not (tmp_path / "s").exists()


def test_the_accuracy_study_runs_on_a_scheduler(cluster):
    from tsph.studies.report import accuracy

    _, client = cluster
    rows = accuracy(1, quick=True, client=client)  # (that a task computes what the local pool does: the sweep test)
    assert [r["label"] for r in rows] == ["dam break a/20", "dam break a/20, f64"]
    assert all(r["status"] == "ok" and 0 < r["error"] < 1 and r["host"] and r["threads"] == 1 for r in rows)
