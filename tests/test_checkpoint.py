"""Checkpoints: a run killed (SIGKILL, any moment) or stopped (SIGTERM) and resumed gives results
bitwise identical to a run never stopped; checkpoints are written atomically."""
import json
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from conftest import ROOT
from tsph.case.sections import case_from_dict, case_to_dict, load_case
from tsph.cli import main

SETS = ["numerics.dp=0.0073", "end_time=0.4", "output.interval=0.01"]


def _tsph(*argv):
    return [sys.executable, "-m", "tsph.cli", *argv]


def _run(out, *extra):
    return subprocess.run(_tsph("run", "--quiet", "--no-render", "--threads", "2", "--out", str(out),
                                "--checkpoint-every", "0.05", *[f"--set={s}" for s in SETS], *extra),
                          cwd=ROOT, capture_output=True, text=True)


def _stop_after_checkpoint(out, sig):
    """Start the run, wait for its first checkpoint and a little more, then send `sig`."""
    proc = subprocess.Popen(_tsph("run", "--quiet", "--no-render", "--threads", "2", "--out", str(out),
                                  "--checkpoint-every", "0.05", *[f"--set={s}" for s in SETS]),
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 120
    while not (out / "checkpoint.npz").exists():
        assert proc.poll() is None and time.time() < deadline, "the run ended before its first checkpoint"
        time.sleep(0.05)
    time.sleep(0.5)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=120)
    return proc.returncode, err


def _final(out):
    with np.load(out / "checkpoint.npz") as ck:
        return {k: ck[k] for k in ck.files if not k.startswith(("wall_time", "stage_"))}


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    out = tmp_path_factory.mktemp("whole")
    proc = _run(out)
    assert proc.returncode == 0, proc.stderr
    return out


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM])
def test_a_stopped_run_resumes_bitwise(tmp_path, uninterrupted, sig):
    out = tmp_path / "run"
    code, err = _stop_after_checkpoint(out, sig)
    if sig == signal.SIGTERM:
        assert code == 130 and "checkpoint written, continue with: tsph run --resume" in err
    else:
        assert code == -signal.SIGKILL
    with np.load(out / "checkpoint.npz") as ck:
        stopped_at = float(ck["time"])
    assert 0.0 < stopped_at < 0.4
    resumed = subprocess.run(_tsph("run", "--resume", str(out), "--quiet", "--no-render", "--threads", "2",
                                   "--checkpoint-every", "0.05"), cwd=ROOT, capture_output=True, text=True)
    assert resumed.returncode == 0, resumed.stderr
    a, b = _final(uninterrupted), _final(out)
    assert set(a) == set(b)
    for k in a:
        assert a[k].tobytes() == b[k].tobytes(), k
    for csv in ("front.csv", "backwall_height.csv"):  # rows after the checkpoint were dropped, then redone
        assert (out / csv).read_text() == (uninterrupted / csv).read_text()
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "ok" and summary["steps"] == json.loads((uninterrupted / "summary.json").read_text())["steps"]


def test_checkpoints_are_replaced_atomically(tmp_path, monkeypatch):
    """A failure while writing leaves the previous checkpoint whole."""
    from tsph.simulation import Simulation

    sim = Simulation(load_case("dambreak", SETS), threads=2, out_dir=tmp_path, render=False, checkpoint_every=0.01)
    sim.run(end_time=0.01)
    before = (tmp_path / "checkpoint.npz").read_bytes()

    def broken_savez(fh, **arrays):
        fh.write(b"half a file")
        raise OSError("disk full")

    monkeypatch.setattr(np, "savez", broken_savez)
    with pytest.raises(OSError):
        sim.checkpoint()
    assert (tmp_path / "checkpoint.npz").read_bytes() == before


def test_case_round_trips_through_its_json_and_resume_refuses_nonsense(tmp_path, capsys):
    for name in ("dambreak", "runup_case3"):
        case = load_case(name)
        assert case_from_dict(json.loads(json.dumps(case_to_dict(case)))) == case
    assert main(["run", "--resume", str(tmp_path)]) == 2
    assert "not a run folder with a checkpoint" in capsys.readouterr().err
    assert main(["run", "--resume", str(tmp_path), "--set", "end_time=1"]) == 2
    assert "not a run folder with a checkpoint" in capsys.readouterr().err
    assert main(["run", "--resume", str(tmp_path), "--out", str(tmp_path / "x")]) == 2
    assert "give no case or --out with it" in capsys.readouterr().err


def test_resume_names_what_a_checkpoint_lacks(tmp_path, capsys):
    from tsph.simulation import Simulation

    Simulation(load_case("dambreak", SETS), threads=2, out_dir=tmp_path, render=False,
               checkpoint_every=0.01).run(end_time=0.01)
    with np.load(tmp_path / "checkpoint.npz") as ck:
        kept = {k: ck[k] for k in ck.files if k != "vel"}
    np.savez(tmp_path / "checkpoint.npz", **kept)  # as a checkpoint of another version might be
    assert main(["run", "--resume", str(tmp_path), "--quiet"]) == 2
    assert "its checkpoint lacks 'vel'" in capsys.readouterr().err


@pytest.mark.parametrize("sets", [["physics.boundary=mdbc", "friction.method=column", "friction.f=0.1"],
                                  ["physics.boundary=dbc", "physics.wall_relaxation=1", "numerics.integrator=symplectic",
                                   "friction.method=smoothed", "friction.f=0.1"]])
def test_every_per_particle_field_is_declared_once(sets):
    """tsph.sph.state: each field of n particles that the solver, its integrator, boundary model
    and friction own is in the declared state, under one name (so the reorder cannot miss one)."""
    import taichi as ti

    from tsph.simulation import Simulation

    sim = Simulation(load_case("runup_case2", ["numerics.dp=0.2", *sets]), threads=2, out_dir=False)
    s = sim.solver
    declared = {id(slot.field) for slot in s.state_decl.slots}
    owners = [s.fields, s, s.integrator, s.boundary, s.friction]
    fields = {id(v): f"{type(o).__name__}.{k}" for o in owners for k, v in vars(o).items()
              if isinstance(v, (ti.Field, ti.MatrixField)) and v.shape == (s.n,) and not k.startswith("_")}
    assert len(fields) >= 12  # pos, vel, drho, kind, pid, acc, ... and the owners' own
    assert set(fields) <= declared, [name for key, name in fields.items() if key not in declared]
    assert len(s.state_decl.slots) == len({slot.name for slot in s.state_decl.slots})


@pytest.mark.slow
def test_a_finished_run_extended_to_a_later_end_continues_bitwise(tmp_path, uninterrupted, capsys):
    """A run that finished (its final checkpoint written) continues with --set end_time=<later>
    to the state of the run made to that end at once; the physics cannot be changed on the way."""
    out = tmp_path / "short"
    proc = _run(out, "--set=end_time=0.2")
    assert proc.returncode == 0, proc.stderr
    assert main(["run", "--resume", str(out), "--quiet", "--no-render", "--threads", "2"]) == 2
    assert "already reached its end time (0.2 s); extend it with --set end_time=" in capsys.readouterr().err
    assert main(["run", "--resume", str(out), "--set", "friction.f=0.3"]) == 2
    assert "only end_time, output.snapshot_interval, output.vtu_interval may change" in capsys.readouterr().err
    assert main(["run", "--resume", str(out), "--quiet", "--no-render", "--threads", "2", "--set", "end_time=0.4"]) == 0
    a, b = _final(uninterrupted), _final(out)
    assert int(a["steps"]) == int(b["steps"])
    for k in ("pos", "vel", "drho", "time"):
        assert a[k].tobytes() == b[k].tobytes(), k
    assert json.loads((out / "case.json").read_text())["end_time"] == 0.4


@pytest.mark.slow
def test_a_run_resumed_keeps_its_render_setting_and_a_finished_folder_no_stale_state(tmp_path):
    """Started with --no-render, resumed without a render flag: still no animation; a
    last_good_state.npz left by an earlier failed try goes once the run has finished."""
    out = tmp_path / "short"
    proc = _run(out, "--set=end_time=0.2")
    assert proc.returncode == 0, proc.stderr
    (out / "last_good_state.npz").write_bytes(b"stale")
    resumed = subprocess.run(_tsph("run", "--resume", str(out), "--quiet", "--threads", "2", "--set", "end_time=0.25"),
                             cwd=ROOT, capture_output=True, text=True)
    assert resumed.returncode == 0, resumed.stderr
    assert not (out / "animation.mp4").exists() and "animation:" not in resumed.stdout
    assert not (out / "last_good_state.npz").exists()


@pytest.mark.slow
def test_a_rendered_run_resumed_leaves_one_animation(tmp_path):
    """A run with its animation, stopped at a checkpoint and resumed to its end, leaves one
    animation.mp4 holding every frame (the resumed part joined to the first), no part beside it."""
    import imageio.v2 as imageio

    out = tmp_path / "anim"
    first = subprocess.run(_tsph("run", "dambreak", *[f"--set={s}" for s in SETS], "--set=end_time=0.1", "--quiet",
                                 "--threads", "2", "--out", str(out), "--checkpoint-every", "0.05"),
                           cwd=ROOT, capture_output=True, text=True)
    assert first.returncode == 0, first.stderr
    frames_first = imageio.get_reader(out / "animation.mp4").count_frames()
    resumed = subprocess.run(_tsph("run", "--resume", str(out), "--quiet", "--threads", "2", "--set", "end_time=0.2"),
                             cwd=ROOT, capture_output=True, text=True)
    assert resumed.returncode == 0, resumed.stderr
    assert sorted(p.name for p in out.glob("animation*.mp4")) == ["animation.mp4"]
    assert imageio.get_reader(out / "animation.mp4").count_frames() > frames_first
