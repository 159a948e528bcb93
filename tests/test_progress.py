"""Progress a log can read: with stderr not a terminal, a run prints plain lines while it runs."""
import re
import subprocess
import sys
import time

import pytest


@pytest.mark.slow
def test_progress_lines_reach_a_log_while_the_run_goes_on(tmp_path):
    log = tmp_path / "run.log"
    with open(log, "w") as fh:
        proc = subprocess.Popen([sys.executable, "-m", "tsph.cli", "run", "dambreak", "--set", "numerics.dp=0.0049",
                                 "--set", "end_time=0.4", "--no-render", "--progress-every", "0.2",
                                 "--out", str(tmp_path / "run")], stdout=fh, stderr=fh, stdin=subprocess.DEVNULL)
        seen_while_running = False
        while proc.poll() is None:
            if "tsph: t = " in log.read_text():
                seen_while_running = True
            time.sleep(0.05)
    text = log.read_text()
    assert proc.returncode == 0, text
    assert seen_while_running, text
    lines = [ln for ln in text.splitlines() if ln.startswith("tsph: t = ")]
    assert len(lines) >= 2 and "M particle-steps/s, ETA" in lines[0] and "\r" not in text
    assert re.match(r"tsph: t = 0\.4\d* / 0\.4 s \(100 %\)", lines[-1])


def _run(tmp_path, name, env):
    out = subprocess.run([sys.executable, "-m", "tsph.cli", "run", "dambreak", "--set", "numerics.dp=0.0049",
                          "--set", "end_time=0.4", "--no-render", "--threads", "1", "--out", str(tmp_path / name)],
                         capture_output=True, text=True, env=env, timeout=600)
    assert out.returncode == 0, out.stderr
    est = re.search(r"estimate: ([\d,]+) particles .*~([\d,]+) steps, ~(.+?) at ([\d.]+) M particle-steps/s \((.+)\)",
                    out.stdout)
    done = re.search(r"ok: ([\d,]+) steps to t = .* in ([\d.]+) s", out.stdout)
    return est, done


@pytest.mark.slow
def test_the_estimate_before_a_run_is_near_what_the_run_takes(tmp_path):
    """Steps from the time step at rest; wall time, on a machine with no earlier run, from a few
    hundred steps of the run itself (taken and undone), then from the rate the previous run
    measured (a cache of its own here): each within 2x of its run's wall time."""
    import os

    env = {**os.environ, "TSPH_CACHE": str(tmp_path / "cache")}
    est, done = _run(tmp_path, "first", env)
    assert "steps of this run" in est.group(5)
    steps, taken = int(done.group(1).replace(",", "")), float(done.group(2))
    assert abs(int(est.group(2).replace(",", "")) / steps - 1) < 0.15
    predicted = int(est.group(1).replace(",", "")) * int(est.group(2).replace(",", "")) / (float(est.group(4)) * 1e6)
    assert 0.5 < predicted / taken < 2.0
    est, done = _run(tmp_path, "second", env)
    assert "measured here" in est.group(5)
    predicted = int(est.group(1).replace(",", "")) * int(est.group(2).replace(",", "")) / (float(est.group(4)) * 1e6)
    assert 0.5 < predicted / float(done.group(2)) < 2.0


def test_a_preview_is_a_rule_on_the_case_the_same_on_every_machine(tmp_path, monkeypatch):
    """The preview's dp and end come from the case alone: a machine's measured rate changes its
    estimate, not what it computes.  dp: a whole number of rows over the depth, never coarser than
    the floor (PREVIEW_ROWS rows, PREVIEW_PER_HEIGHT particles over the wave height); the work
    within PREVIEW_WORK; end_time shortened only at the floor; an edge gauge told its depth."""
    from tsph.case.sections import load_case
    from tsph.estimate import PREVIEW_WORK, preview, preview_floor, record_rate, work

    monkeypatch.setenv("TSPH_CACHE", str(tmp_path))
    for name in ("runup_case2", "composite_beach_C", "dambreak", "synolakis_solitary"):
        case = load_case(name)
        first = preview(case)
        record_rate("cpu", None, 2000, 50e6)  # a machine that measured itself 25x faster than the default
        assert preview(case) == first, name
        tmp_path.joinpath("rates.json").unlink()
        quick = load_case(name, first.sets)
        floor, _ = preview_floor(case)
        assert work(quick) <= 1.05 * PREVIEW_WORK, name
        assert case.numerics.dp <= quick.numerics.dp <= max(floor, case.numerics.dp) * (1 + 1e-9), name
        rows = quick.depth / quick.numerics.dp
        at_floor = quick.numerics.dp >= max(floor, case.numerics.dp) * (1 - 1e-9)
        assert at_floor or abs(rows - round(rows)) < 1e-5, name
        assert quick.end_time == case.end_time or at_floor, name  # shortened only when coarsest
        assert ("shortened" in first.reason) == (quick.end_time < case.end_time), name
        edges = [p for p in quick.output.probes if p.kind == "runup" and p.method == "edge"]
        assert all(p.wet_depth >= quick.numerics.dp for p in edges), name  # a depth it can tell
    assert load_case("runup_case2", preview(load_case("runup_case2")).sets).numerics.dp == pytest.approx(2 / 12)
    assert preview(load_case("dambreak", ["numerics.dp=0.02", "end_time=0.05"])).sets == []  # quick already


def test_a_rates_cache_of_another_format_is_started_again(tmp_path, monkeypatch):
    """An older tsph kept one number per key; a run's end must not fail on it, nor on a file
    that is no JSON object."""
    import json

    from tsph.estimate import _key, _rates_path, measured_rate, record_rate

    monkeypatch.setenv("TSPH_CACHE", str(tmp_path))
    for old in ({_key("cpu", 1): 1.4e6}, [1, 2], "garbage"):
        _rates_path().write_text(json.dumps(old))
        assert measured_rate("cpu", 1, 1000) is None
        record_rate("cpu", 1, 1000, 2.0e6)
        assert measured_rate("cpu", 1, 1000) == 2.0e6
