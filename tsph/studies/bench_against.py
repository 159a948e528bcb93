"""`tsph bench --against REV`: this checkout's solver and another revision's timed in turn on
one machine, so that a speed claim carries its own baseline.

A rate is the machine's at that hour (the VMs here read the same benchmark 2.9 M and 8.4 M
particle-steps/s minutes apart), so a ratio is only worth what its two runs share: each round
runs the bench once in a fresh process for this checkout, then once for REV (the revision
extracted with `git archive` into a temporary folder, imported from there), and the ratio is
taken round by round; the median ratio over the rounds is the claim, the min and max its
spread.  Both run the same flags, so REV must know them.
"""
from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from ..errors import CaseError


def repository_root() -> Path:
    """The git checkout this `tsph` is imported from (its package folder the checkout's `tsph/`)."""
    package = Path(__file__).resolve().parents[1]
    top = subprocess.run(["git", "-C", str(package), "rev-parse", "--show-toplevel"], capture_output=True, text=True)
    root = Path(top.stdout.strip()).resolve() if top.returncode == 0 else None
    if root is None or root / "tsph" != package:
        raise CaseError(f"--against: tsph is imported from {package}, not from a git checkout's tsph/ "
                        "(install it from a clone: pip install -e .)")
    return root


def extract(root: Path, rev: str, into: Path) -> str:
    """Revision `rev` of the checkout at `root` written into `into`; returns its commit."""
    found = subprocess.run(["git", "-C", str(root), "rev-parse", "--verify", "--quiet", f"{rev}^{{commit}}"],
                           capture_output=True, text=True)
    if found.returncode != 0:
        raise CaseError(f"--against {rev}: not a revision of {root}")
    commit = found.stdout.strip()
    archive = subprocess.run(["git", "-C", str(root), "archive", commit], capture_output=True, check=True).stdout
    subprocess.run(["tar", "-x", "-C", str(into)], input=archive, check=True)
    return commit


def _bench_once(source: Path, flags: list[str], out: Path) -> dict:
    """One `tsph bench` of the code under `source` in a process of its own; its JSON result."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(source), os.environ.get("PYTHONPATH", "")])}
    code = ("import sys, tsph; from pathlib import Path; "
            f"assert Path(tsph.__file__).resolve().is_relative_to({str(source.resolve())!r}), tsph.__file__; "
            "from tsph.cli import main; sys.exit(main(sys.argv[1:]))")
    # run from `source`: `python -c` puts the working folder first on the path, before PYTHONPATH
    done = subprocess.run([sys.executable, "-c", code, "bench", *flags, "--repeats", "1", "--json", str(out)],
                          env=env, cwd=source, capture_output=True, text=True)
    if done.returncode != 0:
        last = (done.stderr.strip().splitlines() or ["(no output)"])[-1]
        raise CaseError(f"--against: the bench of {source} failed: {last}")
    return json.loads(out.read_text())


def run_against(rev: str, flags: list[str], rounds: int) -> dict:
    """`rounds` rounds of this checkout's bench then REV's with `flags`; per scene the rates of
    each round and the ratios this / REV."""
    root = repository_root()
    with tempfile.TemporaryDirectory(prefix="tsph-against-") as tmp:
        tmp = Path(tmp)
        theirs = tmp / "rev"
        theirs.mkdir()
        commit = extract(root, rev, theirs)
        rows: dict[str, dict[str, list[float]]] = {}
        for k in range(rounds):
            rates = {}
            for side, source in (("this", root), ("rev", theirs)):
                result = _bench_once(source, flags, tmp / f"{side}-{k}.json")
                for scene, r in result.items():
                    rates.setdefault(scene, {})[side] = r["particle_steps_per_s"]["median"]
            for scene, pair in rates.items():
                row = rows.setdefault(scene, {"this": [], "rev": [], "ratio": []})
                row["this"].append(pair["this"])
                row["rev"].append(pair["rev"])
                row["ratio"].append(pair["this"] / pair["rev"])
                print(f"  round {k + 1}/{rounds}, {scene}: this {pair['this'] / 1e6:.2f} M, {rev} "
                      f"{pair['rev'] / 1e6:.2f} M particle-steps/s, ratio {pair['this'] / pair['rev']:.3f}", flush=True)
    return {"against": rev, "commit": commit, "rounds": rounds, "scenes": rows}


def format_against(r: dict) -> str:
    lines = [f"tsph bench --against {r['against']} ({r['commit'][:12]}): this checkout / it, "
             f"{r['rounds']} rounds, each side in turn in a fresh process"]
    for scene, row in r["scenes"].items():
        ratio = row["ratio"]
        lines.append(f"  {scene}: speed ratio median {statistics.median(ratio):.3f} (min {min(ratio):.3f}, "
                     f"max {max(ratio):.3f}); this {statistics.median(row['this']) / 1e6:.2f} M, it "
                     f"{statistics.median(row['rev']) / 1e6:.2f} M particle-steps/s (medians)")
    return "\n".join(lines)
