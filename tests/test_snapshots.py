"""Snapshots of a run, and measuring its probes again on them (tsph reanalyse)."""
import csv
import json

import numpy as np
import pytest

from tsph.cli import main
from tsph.sph.eos import tait_b
from tsph.analysis.reanalysis import reanalyse
from tsph.observe.snapshots import snapshot_files

SMALL = ["numerics.dp=0.0073", "end_time=0.06", "output.interval=0.01", "output.snapshot_interval=0.02"]


def _rows(path):
    return [[float(v) for v in row] for row in list(csv.reader(open(path)))[2:]]  # after the note and the header


def test_reanalysis_reproduces_the_live_probes_and_takes_new_settings(tmp_path, capsys):
    run = tmp_path / "run"
    assert main(["run", "dambreak", "--quiet", "--no-render", "--threads", "2", "--out", str(run)]
                + [f"--set={s}" for s in SMALL]) == 0
    files = snapshot_files(run)
    assert len(files) == 4  # t = 0, 0.02, 0.04, 0.06: every second output
    with np.load(files[1]) as snap:
        assert snap["pos"].dtype == np.float32 and float(snap["t"]) == pytest.approx(0.02, abs=0.005)
        # the pressure column is the Tait equation of the density deviation (tsph.sph.eos), as documented
        rho0, c0, gamma = 1000.0, 10 * (9.81 * 0.292) ** 0.5, 7.0  # dambreak: c0 = 10 sqrt(g H)
        tait = tait_b(c0, rho0, gamma) * ((1 + snap["drho"].astype(np.float64) / rho0) ** gamma - 1)
        assert np.abs(snap["p"]).max() > 100.0 and snap["p"] == pytest.approx(tait, rel=2e-3, abs=0.5)
    summary = reanalyse(run)
    live = {round(r[0], 9): r[1] for r in _rows(run / "front.csv")}
    again = _rows(run / "reanalysis" / "front.csv")
    assert len(again) == 4
    for t, x in again:  # the same gauge on the same particles (stored in f32)
        assert x == pytest.approx(live[round(t, 9)], abs=1e-5)
    assert summary.validation.front_error.gate_shift.points >= 0
    # a changed probe setting, into another folder; bad input is one line
    reanalyse(run, ["output.probes.0.layer=1.0"], tmp_path / "thin")
    assert (tmp_path / "thin" / "summary.json").is_file()
    resolved = json.loads((tmp_path / "thin" / "case.json").read_text())  # what was measured, override in
    assert resolved["output"]["probes"][0]["layer"] == 1.0
    # nothing measured is overwritten: a second reanalysis gets a folder of its own, a used --out is refused
    first = (run / "reanalysis" / "front.csv").read_text()
    assert reanalyse(run).out_dir == str(run / "reanalysis-2") and (run / "reanalysis" / "front.csv").read_text() == first
    assert main(["reanalyse", str(run), "--out", str(tmp_path / "plots")]) == 0  # the command draws the plots
    assert (tmp_path / "plots" / "front.png").is_file() and "front.png" in capsys.readouterr().out
    assert main(["reanalyse", str(run), "--out", str(tmp_path / "thin")]) == 2
    assert "the folder is not empty" in capsys.readouterr().err
    assert main(["reanalyse", str(tmp_path)]) == 2
    assert "not a run folder" in capsys.readouterr().err


def test_a_sweep_is_measured_again_run_by_run(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    argv = ["sweep", "dambreak", "--param", "friction.f", "--values", "0,0.5", "--workers", "2",
            "--set", "friction.method=smoothed"] + [f"--set={s}" for s in SMALL]
    assert main(argv) == 0
    first = next(tmp_path.glob("renders/sweep/*"))
    # a second sweep reuses both runs of the first and adds one: its reanalysis measures all three
    assert main([*argv[:5], "0,0.5,1", *argv[6:], "--reuse", str(first.relative_to(tmp_path))]) == 0
    folder = max(tmp_path.glob("renders/sweep/*"))
    assert main(["reanalyse", str(folder), "--set", "output.probes.0.layer=2.0"]) == 0
    rows = list(csv.DictReader(open(folder / "reanalysis" / "sweep.csv")))
    assert [r["value"] for r in rows] == ["0", "0.5", "1"] and all(r["front_rms_no_shift"] for r in rows)
    assert [r["reused"] for r in rows] == ["yes", "yes", ""]
    info = json.loads((folder / "reanalysis" / "sweep.json").read_text())
    assert info["reanalysis_overrides"] == ["output.probes.0.layer=2.0"]
    assert "sweep measured again" in capsys.readouterr().out
