"""The blow-up guard, and the command line as a user meets it."""
import csv
import json
import subprocess
import sys

import numpy as np
import pytest

from tsph.cli import main
from tsph.sph.particles import EXCLUDED, FLUID
from tsph.result import FrontError, RunResult, Validation
from tsph.errors import BlowUp
from tsph.observe.guard import check_state
from tsph.simulation import Simulation
from tsph import load_case

from conftest import ROOT

SMALL = ["numerics.dp=0.0073", "end_time=0.02", "output.interval=0.005"]


def snap(n=4):
    return {"pos": np.full((n, 2), 0.5), "vel": np.zeros((n, 2)), "drho": np.zeros(n), "kind": np.zeros(n, int)}


def test_check_state_names_what_and_where():
    s = snap()
    check_state(s, 1000.0, 0.1, (0, 0), (1, 1))
    s["vel"][2, 1] = np.nan
    with pytest.raises(BlowUp, match=r"non-finite state in 1 particles, first: fluid particle 2 at \(0.5, 0.5\)"):
        check_state(s, 1000.0, 0.1, (0, 0), (1, 1))
    s = snap()
    s["drho"][1] = 150.0
    with pytest.raises(BlowUp, match=r"density rho/rho0 = 1.1500 outside 1 \+/- 0.1 for fluid particle 1"):
        check_state(s, 1000.0, 0.1, (0, 0), (1, 1))
    s = snap()
    s["pos"][3] = (2.0, 0.5)  # outside, but the solver did not take it out
    with pytest.raises(BlowUp, match=r"1 particles outside the domain, first: fluid particle 3 at \(2, 0.5\)"):
        check_state(s, 1000.0, 0.1, (0, 0), (1, 1))
    s["kind"][3] = EXCLUDED  # taken out: counted, and fatal only beyond the allowed fraction
    s["drho"][3] = 900.0  # an excluded particle's density is no longer checked
    assert check_state(s, 1000.0, 0.1, (0, 0), (1, 1), max_excluded=0.25) == 1
    with pytest.raises(BlowUp, match=r"1 fluid particles \(25 %\) left the domain or the density band, more than "
                                     r"numerics.max_excluded = 0.2 allows; first: excluded fluid particle 3"):
        check_state(s, 1000.0, 0.1, (0, 0), (1, 1), max_excluded=0.2)


def test_particles_leaving_the_domain_are_taken_out_and_counted(tmp_path):
    """A dam break whose domain ends inside the tank: the surge runs out of the right side.  The
    particles that leave are excluded (out of the grid, at rest), counted with when and where,
    and the run goes on; the rest of the water is untouched by them."""
    over = SMALL[:1] + ["end_time=0.3", "output.interval=0.01", "domain.max=[0.35, 0.6]", "domain.min=[-0.02, -0.02]",
                        "numerics.max_excluded=0.5"]
    sim = Simulation(load_case("dambreak", over), threads=2, out_dir=tmp_path / "run", render=False)
    summary = sim.run()
    assert summary.status == "ok", summary.error
    out = summary.excluded
    assert out.count > 10 and out.first[0]["x"] > 0.35 and 0.15 < out.first[0]["t"] < 0.3
    snap = sim.solver.snapshot()
    gone = snap["kind"] == EXCLUDED
    assert gone.sum() == out.count and np.all(snap["vel"][gone] == 0.0)
    inside = snap["kind"] == FLUID
    assert np.all(snap["pos"][inside, 0] <= 0.35)
    # the grid keeps them after every cell: no cell's range reaches them (from the next step's
    # stage I on: one taken out in the run's last step is binned there)
    sim.solver.neighbours.update()
    start = sim.solver.neighbours.grid.cell_start.to_numpy()
    assert start[sim.solver.neighbours.grid.ncells] == sim.solver.n - out.count
    # a fluid particle whose density leaves the band is taken out the same way
    sim = Simulation(load_case("dambreak", SMALL), threads=2, out_dir=False)
    sim.run(end_time=0.005)
    drho = sim.solver.fields.drho.to_numpy()
    drho[np.argmax(sim.solver.fields.kind.to_numpy() == FLUID)] = -0.5 * sim.solver.rho0
    sim.solver.fields.drho.from_numpy(drho)
    summary = sim.run()
    assert summary.status == "ok" and summary.excluded.count == 1
    # too many leaving stops the run, naming the limit
    sim = Simulation(load_case("dambreak", over[:-1] + ["numerics.max_excluded=0.001"]), threads=2, out_dir=False)
    assert sim.run().status == "failed" and "numerics.max_excluded = 0.001 allows" in sim.error


def test_blow_up_stops_cleanly_and_keeps_outputs(tmp_path):
    sim = Simulation(load_case("dambreak", SMALL), threads=2, out_dir=tmp_path / "run")
    sim.run(end_time=0.01)
    vel = sim.solver.fields.vel.to_numpy()
    vel[7] = np.nan  # poison one particle
    sim.solver.fields.vel.from_numpy(vel)
    summary = sim.run()
    assert summary.status == "failed"
    assert "blow-up at step" in summary.error and "non-finite" in summary.error
    out = tmp_path / "run"
    saved = json.loads((out / "summary.json").read_text())
    assert saved["status"] == "failed" and saved["steps"] == summary.steps
    good = np.load(out / "last_good_state.npz")
    assert np.isfinite(good["vel"]).all() and float(good["t"]) >= 0.01 - 1e-9
    rows = (out / "front.csv").read_text().splitlines()
    assert rows[0].startswith("# surge_front 'front' on the bed") and rows[1] == "t [s],x_front [m]"
    assert len(rows) >= 4  # everything measured before the failure


def test_the_summary_json_reads_back_as_the_run_result(tmp_path):
    """summary.json is the RunResult's to_dict(); from_dict gives the same record back, with
    typed blocks, and the measuring code cannot write a key the record does not declare."""
    summary = Simulation(load_case("dambreak", SMALL), threads=2, out_dir=tmp_path / "run", render=False).run()
    saved = json.loads((tmp_path / "run" / "summary.json").read_text())
    back = RunResult.from_dict(saved)
    assert back == summary and back.to_dict() == saved
    assert isinstance(back.validation.front_error, FrontError) and back.validation.front_error.gate_shift.shift_T > 0
    assert back.particles.fluid == 800 and back.absorber is None and "absorber" not in saved
    assert summary.out_dir == str(tmp_path / "run")
    with pytest.raises(KeyError, match="new_key"):
        Validation.from_dict({"runup": {"g": {"R": 1.0, "new_key": 2.0}}}, strict=True)
    assert Validation.from_dict({"runup": {"g": {"R": 1.0, "new_key": 2.0}}}).runup["g"].R == 1.0


def test_run_writes_summary_and_probes(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["run", "dambreak", "--quiet", "--threads", "2", "--out", str(out)] + [f"--set={s}" for s in SMALL]) == 0
    text = capsys.readouterr().out
    assert "surge front vs Martin & Moyce" in text and str(out) in text
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "ok" and s["arch"] == "x64" and s["cpu_threads"] == 2
    assert s["particles"]["fluid"] == 800 and s["steps"] > 0 and s["particle_steps_per_s"] > 0
    assert set(s["time_per_stage_s"]) == {"neighbours", "forces", "update", "other"}
    front = np.loadtxt(out / "front.csv", delimiter=",", skiprows=2)
    height = np.loadtxt(out / "backwall_height.csv", delimiter=",", skiprows=2)
    assert front[0, 1] == pytest.approx(0.146, abs=1e-6)  # Z(0) = 1
    assert height[0, 1] == pytest.approx(0.292, abs=1e-6)
    assert front[-1, 0] >= 0.02 - 1e-9


def test_cases_lists_the_dam_break(capsys):
    assert main(["cases"]) == 0
    assert "dambreak" in capsys.readouterr().out


@pytest.mark.parametrize("argv, expected", [
    (["run", "--set", "numerics.dp=0"], "tsph: error: numerics.dp = 0: must be in [1e-05, 10]"),
    (["run", "nonexistent"], "tsph: error: case 'nonexistent': no such file or bundled case"),
    (["run", "--arch", "cuda", "--set", "end_time=0.01"], "tsph: error: --arch cuda: no CUDA device available"),
    (["bench", "--particles", "5"], "tsph: error: --particles 5: must be >= 100"),
    (["bench", "--spinup", "-1"], "tsph: error: --spinup -1: must be >= 0"),
    (["bench", "--only", "flume", "--spinup", "1"],
     "tsph: error: --spinup: times the dambreak scene, which --only flume leaves out"),
    (["bench", "--against", "no-such-revision"], "tsph: error: --against no-such-revision: not a revision of"),
    (["bench", "--report", "--against", "HEAD"],
     "tsph: error: --against: compares the plain bench's rates, not --report's"),
])
def test_bad_input_exits_2_with_one_line(argv, expected, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(expected) and "\n" not in err and "Traceback" not in err


def test_console_script_reports_bad_input_without_traceback():
    proc = subprocess.run([sys.executable, "-m", "tsph.cli", "run", "--set", "physics.gamma=x"],
                          cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines()[-1] == "tsph: error: physics.gamma = 'x': must be a number"
    assert "Traceback" not in proc.stderr


def test_bench_prints_rate_and_stage_split(capsys):
    assert main(["bench", "--only", "dambreak", "--particles", "2000", "--steps", "20", "--repeats", "3",
                 "--threads", "2"]) == 0
    text = capsys.readouterr().out
    assert "particle-steps/s: median" in text and "forces" in text and "neighbours" in text
    assert "CPU use:" in text and "runup_case2" not in text


def test_bench_spinup_times_a_developed_flow(tmp_path, capsys):
    out = tmp_path / "bench.json"
    assert main(["bench", "--only", "dambreak", "--particles", "2000", "--steps", "10", "--repeats", "1",
                 "--threads", "2", "--spinup", "0.01", "--json", str(out)]) == 0
    r = json.loads(out.read_text())
    assert r["dambreak"]["from_time_s"] >= 0.01 and "from t = 0.01" in capsys.readouterr().out


def test_bench_times_the_runup_flume_with_its_rebuilds(tmp_path, capsys):
    """The flume coarsened (dp = 0.2 m: ~1,500 particles) so the test is quick; the bench itself
    times the case as bundled."""
    out = tmp_path / "bench.json"
    assert main(["bench", "--only", "flume", "--flume-spinup", "0.5", "--steps", "40", "--repeats", "2",
                 "--threads", "2", "--set", "numerics.dp=0.2", "--json", str(out)]) == 0
    r = json.loads(out.read_text())["flume"]
    text = capsys.readouterr().out
    assert r["case"] == "runup_case2" and r["from_time_s"] >= 0.5 and 0.0 <= r["rebuilds_per_step"] <= 1.0
    assert "tsph bench: runup_case2" in text and "neighbour rebuilds" in text and r["cpu_use_median"] > 0.0


@pytest.mark.slow
def test_bench_against_a_revision_times_both_in_turn(tmp_path, capsys):
    """This checkout against its own HEAD, one round: both sides timed in processes of their
    own, from the code each imports (the bench asserts which), and their ratio printed."""
    out = tmp_path / "against.json"
    assert main(["bench", "--only", "dambreak", "--particles", "1500", "--steps", "10", "--repeats", "1",
                 "--threads", "2", "--against", "HEAD", "--json", str(out)]) == 0
    r = json.loads(out.read_text())
    row = r["scenes"]["dambreak"]
    assert r["rounds"] == 1 and len(r["commit"]) == 40
    assert row["ratio"][0] == pytest.approx(row["this"][0] / row["rev"][0]) and row["rev"][0] > 0
    assert "speed ratio median" in capsys.readouterr().out


def test_a_run_can_be_continued_and_keeps_writing_its_csv(tmp_path):
    sim = Simulation(load_case("dambreak", SMALL), threads=2, out_dir=tmp_path)
    sim.run(end_time=0.01)
    sim.run()
    rows = np.loadtxt(tmp_path / "front.csv", delimiter=",", skiprows=2)
    assert len(rows) == len(sim.probes[0].rows) >= 5 and np.all(np.diff(rows[:, 0]) > 0)
    assert rows[-1, 0] >= 0.02 - 1e-9


def test_sweep_runs_values_in_parallel_and_tabulates(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    argv = ["sweep", "dambreak", "--param", "friction.f", "--values", "0,0.5", "--workers", "2",
            "--set", "friction.method=smoothed"] + [f"--set={s}" for s in SMALL] + ["--set", "end_time=0.1"]
    assert main(argv) == 0
    rows = list(__import__("csv").DictReader(open(next(tmp_path.glob("renders/sweep/*/sweep.csv")))))
    assert [r["value"] for r in rows] == ["0", "0.5"] and all(r["status"] == "ok" for r in rows)
    assert [r["plot_errors"] for r in rows] == ["", ""]  # each run's plots drawn, or their errors in the table
    assert float(rows[1]["front_rms_no_shift"]) < float(rows[0]["front_rms_no_shift"])  # friction: slower front
    assert all((tmp_path / r["run_dir"] / "summary.json").is_file() for r in rows)
    out = capsys.readouterr().out
    assert "2 of 2 runs to make" in out and "sweep 2/2 done: dambreak friction.f=" in out and "sweep table in" in out
    # a second sweep takes identical runs from the first (even interrupted): method none (any f)
    # is its smoothed f = 0 run, smoothed f = 0.5 the same run; only method = stepped runs anew
    first = next(tmp_path.glob("renders/sweep/*"))
    (first / "sweep.json").unlink()  # as if the first sweep had been stopped after its runs
    argv = ["sweep", "dambreak", "--param", "friction.method", "--values", "none,smoothed,stepped", "--workers", "1",
            "--set", "friction.f=0.5", "--reuse", str(first.relative_to(tmp_path))] + [f"--set={s}" for s in SMALL] + ["--set", "end_time=0.1"]
    assert main(argv) == 0
    second = max(tmp_path.glob("renders/sweep/*"))
    again = list(__import__("csv").DictReader(open(second / "sweep.csv")))
    assert [r["reused"] for r in again] == ["yes", "yes", ""]
    assert again[0]["run_dir"] == rows[0]["run_dir"] and again[1]["run_dir"] == rows[1]["run_dir"]
    assert again[1]["front_rms_no_shift"] == rows[1]["front_rms_no_shift"]


def test_sweep_validates_every_value_before_running(capsys):
    assert main(["sweep", "dambreak", "--param", "friction.f", "--values", "0.1,-2"]) == 2
    assert "friction.f = -2: must be in [0, 10]" in capsys.readouterr().err
    assert main(["sweep", "dambreak", "--param", "friction.f", "--values", "0.1,0.2,0.1"]) == 2
    assert "--values: '0.1' is given twice" in capsys.readouterr().err


def test_version_and_a_help_text_for_every_option(capsys):
    import argparse

    from tsph import __version__
    from tsph.cli import _parser

    with pytest.raises(SystemExit) as stop:
        main(["--version"])
    assert stop.value.code == 0 and capsys.readouterr().out.strip() == f"tsph {__version__}"
    subs = next(a for a in _parser()._actions if isinstance(a, argparse._SubParsersAction)).choices
    bare = [(name, a.dest) for name, sub in subs.items() for a in sub._actions if not a.help]
    assert not bare and {"run", "sweep", "compare", "reanalyse", "export", "bench", "stress", "cases"} <= set(subs)


@pytest.mark.parametrize("command", [["sweep", "dambreak", "--param", "friction.f", "--values", "0"],
                                     ["compare", "dambreak"], ["stress", "--quick"], ["bench", "--report"]])
def test_every_writing_command_takes_out_and_never_writes_over_files(command, tmp_path, capsys):
    used = tmp_path / "used"
    used.mkdir()
    (used / "earlier.csv").write_text("kept")
    assert main([*command, "--out", str(used)]) == 2
    err = capsys.readouterr().err.strip()
    assert "the folder is not empty" in err and "\n" not in err
    assert [p.name for p in used.iterdir()] == ["earlier.csv"]


def test_sweep_threads_are_checked(capsys):
    assert main(["sweep", "dambreak", "--param", "friction.f", "--values", "0", "--threads", "0"]) == 2
    assert "--threads 0: must be >= 1" in capsys.readouterr().err


def test_a_study_plan_runs_its_sweeps_and_a_second_run_of_it_reuses_them(tmp_path, monkeypatch, capsys):
    """Two blocks (one with a case's own overrides) into one folder, each a sweep; the plan run
    again with --reuse makes nothing anew; a bad block is one line naming it, before any run."""
    monkeypatch.chdir(tmp_path)
    small = ", ".join(f'"{s}"' for s in SMALL + ["end_time=0.05"])
    plan = tmp_path / "plan.toml"
    plan.write_text(f'''description = "two blocks"
[[sweep]]
name = "f"
cases = ["dambreak"]
param = "friction.f"
values = [0, 0.5]
set = ["friction.method=smoothed", {small}]
[[sweep]]
name = "alpha"
cases = ["dambreak"]
param = "physics.alpha"
values = [0.05]
set = [{small}]
[sweep.per_case]
dambreak = ["end_time=0.04"]
''')
    assert main(["study", str(plan), "--out", "first", "--workers", "2"]) == 0
    rows = list(csv.DictReader(open(tmp_path / "first" / "f" / "sweep.csv")))
    assert [(r["value"], r["status"]) for r in rows] == [("0", "ok"), ("0.5", "ok")]
    alpha = list(csv.DictReader(open(tmp_path / "first" / "alpha" / "dambreak" / "sweep.csv")))
    assert [(r["value"], r["status"]) for r in alpha] == [("0.05", "ok")]
    assert json.loads((tmp_path / alpha[0]["run_dir"] / "summary.json").read_text())["simulated_time_s"] < 0.045
    assert (tmp_path / "first" / "plan.toml").read_text() == plan.read_text()
    capsys.readouterr()
    assert main(["study", str(plan), "--out", "again", "--reuse", "first"]) == 0
    assert "0 of 2 runs to make" in capsys.readouterr().out
    plan.write_text(plan.read_text().replace('values = [0.05]', 'values = [-1]'))
    assert main(["study", str(plan), "--out", "bad"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("tsph: error: ") and "sweep[1]: dambreak with physics.alpha=-1" in err and "\n" not in err.strip()
    assert not (tmp_path / "bad").exists()
