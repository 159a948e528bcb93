"""`python -m tsph.studies.gpu_check`: everything a CUDA machine should measure, in one command
and one folder, in under ten minutes on one GPU:

1. the physics tests with their simulations on the device (`pytest --arch cuda`: conftest) ->
   tests.txt;
2. `tsph bench --report`: the arch comparison with its CUDA row, CPU scaling to 80 000
   particles and CUDA scaling to 4 M -> bench/;
3. run-up case 1 at the paper's resolution, dp = 0.02 m, on the device -> case1_dp0.02/
   (summary.json: wall time, R against Hunt);

and check.json, what each part gave.  Without a CUDA device it says so and stops, unless
`--arch cpu` (the same steps on the CPU; `--quick` sizes them down: docs/results/gpu_check).
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

from ..errors import FolderError
from ..folders import free_folder

PHYSICS_TESTS = ("tests/test_physics.py", "tests/test_forces.py", "tests/test_friction.py", "tests/test_runup.py",
                 "tests/test_wavemaker.py", "tests/test_slopes.py", "tests/test_geometry_grid.py")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m tsph.studies.gpu_check", description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default="renders/gpu_check", help="the folder to write into, new or empty")
    ap.add_argument("--arch", default="cuda", choices=("cuda", "cpu"), help="cpu: check this script on the CPU path")
    ap.add_argument("--quick", action="store_true", help="tiny sizes: one test, a short bench, case 1 for 0.5 s")
    args = ap.parse_args(argv)
    from .report import gpu_present, run_report

    if args.arch == "cuda" and not gpu_present():
        print("gpu_check: no CUDA device here (no driver); nothing was run. On the CPU path: --arch cpu --quick")
        return 2
    try:
        out = free_folder(Path(args.out), given=True)
    except FolderError as err:
        print(f"gpu_check: {err}")
        return 2
    check = {"arch": args.arch, "quick": args.quick, "started": time.strftime("%Y-%m-%d %H:%M:%S")}
    root = Path(__file__).resolve().parents[2]

    # 1. the physics tests on the device
    tests = PHYSICS_TESTS[:1] if args.quick else PHYSICS_TESTS
    select = ["-k", "hydrostatic"] if args.quick else []
    t0 = time.perf_counter()
    run = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", f"--arch={args.arch}",
                          *tests, *select], cwd=root, capture_output=True, text=True)
    (out / "tests.txt").write_text(run.stdout + run.stderr)
    last = (run.stdout.strip().splitlines() or [""])[-1]
    check["tests"] = {"returncode": run.returncode, "result": last, "wall_s": round(time.perf_counter() - t0, 1)}
    print(f"gpu_check: tests on {args.arch}: {last}")

    # 2. the benchmark report, with the CUDA row and scaling where a device is
    t0 = time.perf_counter()
    counts = [10_000] if args.quick else [10_000, 20_000, 40_000, 80_000]
    folder = run_report(particles=5_000 if args.quick else 21_000, steps=20 if args.quick else 300,
                        repeats=1 if args.quick else 5, counts=counts, accuracy_study=False,
                        out=out / "bench", quick=args.quick, log=lambda line: None)
    report = json.loads((folder / "report.json").read_text())
    check["bench"] = {"wall_s": round(time.perf_counter() - t0, 1),
                      "arch": [{k: r[k] for k in ("label", "particles", "msteps_per_s")} for r in report["arch"]],
                      "largest": max(report["scaling"], key=lambda r: r["particles"])["particles"]}

    # 3. run-up case 1 at the paper's resolution on the device
    from ..case.sections import load_case
    from ..simulation import Simulation

    sets = ["numerics.dp=0.2", "end_time=0.5"] if args.quick else ["numerics.dp=0.02"]
    sim = Simulation(load_case("runup_case1", sets), arch=args.arch, threads=None if args.arch == "cuda" else 2,
                     out_dir=out / f"case1_dp{sets[0].split('=')[1]}", render=False)
    result = sim.run()
    r = result.validation.first_runup
    check["case1"] = {"status": result.status, "particles": result.particles.total, "wall_time_s": result.wall_time_s,
                      "particle_steps_per_s": result.particle_steps_per_s,
                      "R": r.R if r else None, "error_hunt": r.error_hunt if r else None}
    (out / "check.json").write_text(json.dumps(check, indent=2) + "\n")
    print(f"gpu_check: case 1 {sets[0]}: {result.status}, {result.particles.total:,} particles, "
          f"{result.wall_time_s:.1f} s; everything in {out}/ (check.json)")
    return 0 if run.returncode == 0 and result.status == "ok" else 1


if __name__ == "__main__":
    sys.exit(main())
