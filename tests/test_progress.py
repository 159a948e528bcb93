"""Progress a log can read: with stderr not a terminal, a run prints plain lines while it runs."""
import re
import subprocess
import sys
import time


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
