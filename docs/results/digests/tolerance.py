"""How far the digest runs' observables move (tests/test_digests.py), in units of the tolerance
the any-machine check allows: under f64 instead of f32 (every bit changes, the result does not)
and under alpha 0.01 -> 0.012 (a meant change of result).

    python docs/results/digests/tolerance.py > docs/results/digests/tolerance.csv
"""
import csv
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT))

import test_digests as td  # noqa: E402
from tsph.case.sections import load_case  # noqa: E402
from tsph.simulation import Simulation  # noqa: E402

recorded = json.loads(td.DIGESTS.read_text())["observables"]
out = csv.writer(sys.stdout)
out.writerow(["run", "change", "worst_observable", "times_tolerance", "value", "recorded"])
for change in ("numerics.precision=f64", "physics.alpha=0.012"):
    for name in sorted(td.RUNS):
        case_name, sets = td.RUNS[name]
        sim = Simulation(load_case(case_name, [*sets, change]), threads=2, out_dir=False)
        sim.run()
        got, golden = td.observables(sim), recorded[name]
        scaled = {k: abs(got[k] - v) / max(td.GOLDEN_RTOL * abs(v), td.GOLDEN_FLOOR) for k, v in golden.items()}
        worst = max(scaled, key=scaled.get)
        out.writerow([name, change, worst, f"{scaled[worst]:.3f}", f"{got[worst]:.7g}", f"{golden[worst]:.7g}"])
        sys.stdout.flush()
