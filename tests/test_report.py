"""`tsph bench --report` end to end on tiny sizes (correctness only: no timing assertions)."""
import csv
import json

import pytest

from tsph.studies.plots import pareto_front
from tsph.studies.report import FEATURES, run_report


@pytest.mark.slow
def test_report_runs_every_section_and_writes_its_files(tmp_path):
    lines = []
    folder = run_report(tmp_path, particles=1500, steps=5, repeats=1, counts=(1000, 2000), accuracy_study=True,
                        quick=True, log=lines.append)
    report = json.loads((folder / "report.json").read_text())
    arch = list(csv.DictReader(open(folder / "arch.csv")))
    assert arch[0]["label"] == "cpu, 1 thread" and float(arch[0]["speedup_vs_1_thread"]) == 1.0
    assert all(float(r["msteps_per_s"]) > 0 for r in arch)
    pct = sum(float(arch[0][f"{k}_pct"]) for k in ("neighbours", "forces", "update", "other"))
    assert abs(pct - 100.0) < 1e-3
    sizes = [r["particles"] for r in report["scaling"]]  # the lattice lays about the count asked for
    assert len(sizes) == 2 and all(abs(n / want - 1) < 0.25 for n, want in zip(sizes, (1000, 2000))), sizes
    assert len(report["features"]) == len(FEATURES) and all(r["msteps_per_s"] > 0 for r in report["features"])
    assert report["render"]["frames"] > 0 and len(report["render"]["wall_with_render_s"]) == 1
    assert [r["status"] for r in report["accuracy"]] == ["ok", "ok"]
    assert all(r["error"] is not None for r in report["accuracy"])
    for name in ("arch.png", "scaling.png", "pareto.png", "features.csv", "scaling.csv", "accuracy.csv"):
        assert (folder / name).is_file(), name
    assert any("render overhead" in line for line in lines)


def test_pareto_front_keeps_only_undominated_points():
    pts = [(10, 0.3), (20, 0.2), (15, 0.35), (40, 0.25), (80, 0.1)]
    assert pareto_front(pts) == [(10, 0.3), (20, 0.2), (80, 0.1)]


def test_gpu_check_says_when_there_is_no_device_and_runs_nothing(tmp_path, capsys):
    """Without a CUDA driver the GPU check stops at once with one line and writes nothing (its
    CPU path, `--arch cpu --quick`, runs every step: docs/results/gpu_check)."""
    from tsph.studies import gpu_check
    from tsph.studies.report import gpu_present

    if gpu_present():
        pytest.skip("a CUDA device is here: run python -m tsph.studies.gpu_check itself")
    assert gpu_check.main(["--out", str(tmp_path / "g")]) == 2
    assert "no CUDA device here" in capsys.readouterr().out and not (tmp_path / "g").exists()
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "x").write_text("x")
    assert gpu_check.main(["--arch", "cpu", "--out", str(tmp_path / "full")]) == 2
    assert "not empty" in capsys.readouterr().out
