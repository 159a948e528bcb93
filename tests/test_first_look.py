"""The README's first look, run as a new user runs it: a fresh HOME with no cache and no earlier
run, in an empty folder.  `tsph run runup_case2 --preview` ends with exit 0, a run-up in its
summary and the outputs the README lists; `tsph validate dambreak --quick` ends with exit 0; every
other command of the first-look block is at least parsed (its sub-command's --help)."""
import contextlib
import io
import json
import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def _first_look_commands() -> list[str]:
    text = (ROOT / "README.md").read_text()
    block = text.split("## A first look, then the main job", 1)[1].split("```bash", 1)[1].split("```", 1)[0]
    block = block.replace("\\\n", " ")
    return [line.split("#", 1)[0].strip() for line in block.splitlines() if line.strip().startswith("tsph ")]


def _tsph(args: list[str], home: Path, timeout: float = 600) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k not in ("TSPH_CACHE",)}
    env.update(HOME=str(home), XDG_CACHE_HOME=str(home / ".cache"))
    return subprocess.run([sys.executable, "-m", "tsph.cli", *args], cwd=home, env=env, capture_output=True,
                          text=True, timeout=timeout)


@pytest.mark.slow
def test_the_readme_first_look_runs_on_a_fresh_machine(tmp_path):
    commands = _first_look_commands()
    assert commands[0] == "tsph run runup_case2 --preview"
    out = _tsph(shlex.split(commands[0])[1:] + ["--threads", "2"], tmp_path)
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]
    assert "steps of this run" in out.stdout  # no earlier run: the estimate measured on the case itself
    assert "taken out" not in out.stderr, out.stderr  # the walls held
    folder = Path(re.search(r"outputs in (\S+)/:", out.stdout).group(1))
    folder = folder if folder.is_absolute() else tmp_path / folder
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["status"] == "ok"
    assert re.search(r"run-up runup: R = \d\.\d+ m", out.stdout)
    for name in ("summary.json", "runup.csv", "gauge_2d.csv", "runup.png", "wave_gauges.png", "animation.mp4",
                 "poster.png"):
        assert (folder / name).is_file(), name
    from tsph.cli import main

    for command in commands[1:]:  # the rest of the block: its sub-command parsed (in this process)
        out = io.StringIO()
        with contextlib.redirect_stdout(out), pytest.raises(SystemExit) as done:
            main([shlex.split(command)[1], "--help"])
        assert done.value.code == 0 and "usage:" in out.getvalue(), command


@pytest.mark.slow
def test_validate_quick_runs_on_a_fresh_machine(tmp_path):
    out = _tsph(["validate", "dambreak", "--quick"], tmp_path)
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]
