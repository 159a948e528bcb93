"""`tsph stress`: a matrix of hard runs, each judged automatically (PASS/FAIL, the failing
quantity, wall time) into renders/stress/<time>/stress.csv.

* a tank at rest for >= 100 000 steps: speed small and not growing, no particle in a wall,
  bed pressure within 2 % of rho0 g H, total energy not growing;
* the dam break and run-up case 4 with one setting at a time pushed to its limit: CFL 0.1 and
  0.4, h/dp 1.0 and 2.0, f64, no density diffusion, coarse and fine dp, friction f = 1 (case 4
  runs 16 s at dp = 0.1 m; its coarse and fine dp are 0.2 and 0.05 m);
* violent runs: the dam break onto a low obstacle, a steep high wave on the 1:3 slope;
* total energy E = sum m (|v|^2 / 2 + g y + e(rho)) of closed runs, e the Tait EOS's elastic
  energy per mass: it must not grow (viscosity and diffusion only take energy out).
Each row also counts the fluid particles the run took out (left the domain or the density band;
a run passes with up to numerics.max_excluded of them).
"""
from __future__ import annotations

import csv
import math
import time
from collections import deque
from contextlib import closing
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..case.sections import case_from_dict, load_case
from ..sph.particles import FLUID
from ..sph.kernel import dwdr_numpy
from ..folders import free_folder, new_folder
from .dispatch import ChildDied, run_jobs, scheduler_client

A = 0.146  # dam-break column width [m]


def elastic_energy(drho: np.ndarray, rho0: float, b: float, gamma: float) -> np.ndarray:
    """Per unit mass, e(rho) = integral_{rho0}^{rho} P / rho'^2 drho' for the Tait EOS
    P = B((rho/rho0)^gamma - 1):  (B/rho0) ((rho/rho0)^(gamma-1) - 1) / (gamma-1) + B (1/rho - 1/rho0)."""
    r = 1.0 + drho.astype(np.float64) / rho0
    return (b / rho0) * (r ** (gamma - 1.0) - 1.0) / (gamma - 1.0) + b * (1.0 / (rho0 * r) - 1.0 / rho0)


def total_energy(snap: dict, mass: float, rho0: float, b: float, gamma: float, g: float) -> dict:
    fluid = snap["kind"] == FLUID
    v = snap["vel"][fluid].astype(np.float64)
    kinetic = 0.5 * mass * float(np.sum(v * v))
    potential = mass * g * float(np.sum(snap["pos"][fluid, 1].astype(np.float64)))
    elastic = mass * float(np.sum(elastic_energy(snap["drho"][fluid], rho0, b, gamma)))
    return {"kinetic": kinetic, "potential": potential, "elastic": elastic, "total": kinetic + potential + elastic}


@dataclass
class Record:
    """What a judged run keeps from each output: time, energy, the fluid's largest and rms speed."""
    t: list = field(default_factory=list)
    energy: list = field(default_factory=list)
    vmax: list = field(default_factory=list)
    vrms: list = field(default_factory=list)
    recent: deque = field(default_factory=lambda: deque(maxlen=50))  # the last snapshots
    notes: list = field(default_factory=list)  # what judges report besides their verdict

    @property
    def last(self) -> dict:
        return self.recent[-1]


def _watch(sim, rec: Record):
    s = sim.solver

    def watcher(t, snap):
        rec.t.append(t)
        rec.energy.append(total_energy(snap, s.mass, s.rho0, s.b_coef, s.gamma, sim.case.physics.gravity))
        fluid = snap["kind"] == FLUID
        speed = np.linalg.norm(snap["vel"][fluid], axis=1)
        rec.vmax.append(float(speed.max()))
        rec.vrms.append(float(np.sqrt(np.mean(speed**2))))
        rec.recent.append(snap)

    return watcher


# ----------------------------------------------------------------------------- judges
def energy_does_not_grow(rec: Record, sim, tol: float = 0.005) -> str | None:
    """E(t) - E(0) <= tol * (the energy scale: E(0) above its resting minimum is not known
    beforehand, so the scale is the potential energy m g H of the water above the bed)."""
    e = np.array([x["total"] for x in rec.energy])
    scale = max(abs(rec.energy[0]["potential"]), 1e-12)
    rise = float(np.max(e - e[0])) / scale
    return None if rise <= tol else f"total energy grew by {100 * rise:.2f} % of m g y (limit {100 * tol:g} %)"


STILL_RMS, STILL_MAX = 0.01, 0.05  # of sqrt(g H): a tank at rest's rms and largest speed over its second half
                                   # (at h/dp 1.7 the square lattice rearranges: rms 0.7 %, largest 3-4 %)


def tank_still(rec: Record, sim) -> str | None:
    """The rms speed below STILL_RMS and the largest below STILL_MAX of sqrt(g H), not growing,
    no particle inside a wall."""
    depth, g, dp = sim.case.depth, sim.case.physics.gravity, sim.case.numerics.dp
    v, rms = np.array(rec.vmax), np.array(rec.vrms)
    half = len(v) // 2
    scale = math.sqrt(g * depth)
    if rms[half:].max() > STILL_RMS * scale:
        return f"rms speed {rms[half:].max():.3g} m/s > {100 * STILL_RMS:g} % of sqrt(g H)"
    if v[half:].max() > STILL_MAX * scale:
        return f"max speed {v[half:].max():.3g} m/s > {100 * STILL_MAX:g} % of sqrt(g H)"
    if v[3 * len(v) // 4:].max() > 1.5 * v[half:3 * len(v) // 4].max() + 1e-6:
        return "speed still growing in the last quarter"
    snap = rec.last
    fluid = snap["kind"] == FLUID
    pos = snap["pos"][fluid]
    x1 = max(p[0] for w in sim.case.geometry.walls for p in w.points)
    if pos[:, 1].min() < 0.25 * dp or pos[:, 0].min() < 0.25 * dp or pos[:, 0].max() > x1 - 0.25 * dp:
        return "a particle penetrated a wall"
    return None


def tank_bed_pressure(rec: Record, sim) -> str | None:
    """The bed pressure a transducer would read: the force the water exerts on the bed's
    boundary particles in the middle half of the tank, per bed length, averaged over the last
    outputs (one carries the residual acoustic oscillation), within 2 % of the weight of the
    water per bed length, rho0 g h with h = N m / (rho0 W).

    Not judged, but reported: the particles' own pressures are ~2-3 % above hydrostatic near
    the bed (the interior profile extrapolated to the bed): the hydrostatic start gives them
    rho up to 1 % above rho0 on a lattice of volume dp^2 = m / rho0, and the momentum equation's
    m / rho^2 then under-weights the pressure gradient by (rho0 / rho)^2; halved at
    c0 = 20 sqrt(g H).  The force on the bed carries the weight exactly all the same."""
    g, dp, rho0 = sim.case.physics.gravity, sim.case.numerics.dp, sim.case.physics.rho0
    x0, x1 = _tank_span(sim)
    mid = (x0 + 0.25 * (x1 - x0), x1 - 0.25 * (x1 - x0))
    p_force = float(np.mean([_bed_force_pressure(s, sim, *mid) for s in rec.recent]))
    n_fluid = int(np.count_nonzero(rec.last["kind"] == FLUID))
    expected = g * n_fluid * sim.solver.mass / (x1 - x0)  # the weight per bed length
    profile = float(np.mean([_profile_bed_pressure(s, sim, expected / (rho0 * g), dp) for s in rec.recent]))
    rec.notes.append(f"bed pressure from the force on the bed {100 * (p_force / expected - 1):+.2f} %, "
                     f"from the particles' pressure profile {100 * (profile / expected - 1):+.2f} %")
    if abs(p_force / expected - 1) > 0.02:
        return (f"bed pressure {p_force:.1f} Pa (force on the bed) is {100 * (p_force / expected - 1):+.1f} % off "
                f"the weight per length {expected:.1f} Pa")
    return None


def _tank_span(sim) -> tuple[float, float]:
    xs = [p[0] for w in sim.case.geometry.walls for p in w.points]
    return min(xs), max(xs)


def _bed_force_pressure(snap: dict, sim, x0: float, x1: float) -> float:
    """Minus the vertical force of the fluid on the bed particles (y < 0) with x0 < x < x1, per
    unit length: the pair forces of the momentum equation, m_a m_b (P_a/rho_a^2 + P_b/rho_b^2)
    grad W (no viscosity at rest), summed over the fluid within 2h."""
    s, h, m = sim.solver, sim.case.h, sim.solver.mass
    pos, kind = snap["pos"].astype(np.float64), snap["kind"]
    pr = s.pressure(snap["drho"]) / (s.rho0 + snap["drho"]) ** 2
    bed = np.nonzero((kind != FLUID) & (pos[:, 1] < 0) & (pos[:, 0] > x0) & (pos[:, 0] < x1))[0]
    fluid = np.nonzero((kind == FLUID) & (pos[:, 1] < 2 * h + 1e-9))[0]
    r = pos[fluid][:, None, :] - pos[bed][None, :, :]  # r_ab, a fluid, b bed
    dist = np.linalg.norm(r, axis=2)
    f = dwdr_numpy(dist, h) / np.maximum(dist, 1e-30)
    on_fluid_y = -(m * m) * (pr[fluid][:, None] + pr[bed][None, :]) * f * r[..., 1]
    return float(on_fluid_y.sum()) / (x1 - x0)  # = minus the force on the bed


def _profile_bed_pressure(snap: dict, sim, depth: float, dp: float) -> float:
    """The particles' interior pressure profile extrapolated linearly to the bed."""
    fluid = snap["kind"] == FLUID
    pos, p = snap["pos"][fluid], sim.solver.pressure(snap["drho"][fluid])
    interior = (pos[:, 1] > 3 * dp) & (pos[:, 1] < depth - 3 * dp)
    return float(np.polyfit(pos[interior, 1], p[interior], 1)[1])


def runup_measured(rec: Record, sim) -> str | None:
    tab = next((p.table() for p in sim.probes if p.spec.kind == "runup"), None)
    if tab is None or not np.isfinite(tab[:, 1]).any():
        return "no run-up measured"
    return None


# ----------------------------------------------------------------------------- the matrix
def tank_case(depth=0.2, width=0.4, dp=0.01, steps=100_000, end_time=None, water_width=None,
              interval=None, **sections) -> dict:
    """A tank of `width` (walls 2 depth + 0.1 high) with water `depth` deep over `water_width`
    from its left wall, for `end_time` or, by default, long enough for at least `steps` steps;
    `sections` update the case's sections (e.g. numerics={"integrator": "symplectic"})."""
    if end_time is None:
        h, c0, cfl = math.sqrt(2.0) * dp, 10.0 * math.sqrt(9.81 * depth), 0.2
        end_time = steps * cfl * h / c0 * 1.02  # the acoustic step bounds dt: at least `steps` steps
    wall = 2 * depth + 0.1
    raw = {"name": "tank", "end_time": end_time, "numerics": {"dp": dp},
           "geometry": {"walls": [{"name": "tank", "points": [[0, wall], [0, 0], [width, 0], [width, wall]]}],
                        "water": [{"box": [0, 0, water_width or width, depth]}]},
           "output": {"interval": interval or end_time / 200}, "render": {"enabled": False}}
    for key, value in sections.items():
        raw.setdefault(key, {}).update(value)
    return raw


OBSTACLE = "geometry.walls.3={name='obstacle', points=[[0.292, 0], [0.292, 0.048], [0.316, 0.048], [0.316, 0]]}"


def matrix(quick: bool = False) -> list[dict]:
    """The runs: name, case (bundled name or a dict), overrides, judges."""
    dam = [f"numerics.dp={A / 40:.10g}"] + (["end_time=0.1"] if quick else [])
    flume = ["numerics.dp=0.1", f"end_time={1.0 if quick else 16.0}", "output.interval=0.05"]
    closed = [energy_does_not_grow]
    runs = [{"name": "tank at rest, 100 000 steps" if not quick else "tank at rest, 8 000 steps",
             "case": tank_case(steps=8_000 if quick else 100_000), "overrides": [], "judges": [tank_still, tank_bed_pressure, energy_does_not_grow]}]
    dam_variants = [("default", []), ("cfl 0.1", ["numerics.cfl=0.1"]), ("cfl 0.4", ["numerics.cfl=0.4"]),
                    ("h/dp 1.0", ["numerics.h_over_dp=1.0"]), ("h/dp 2.0", ["numerics.h_over_dp=2.0"]),
                    ("f64", ["numerics.precision=f64"]), ("no density diffusion", ["physics.density_diffusion=false"]),
                    ("coarse dp a/20", [f"numerics.dp={A / 20:.10g}"]), ("fine dp a/60", [f"numerics.dp={A / 60:.10g}"]),
                    ("friction smoothed f=1", ["friction.method=smoothed", "friction.f=1"]),
                    ("friction stepped f=1", ["friction.method=stepped", "friction.f=1"]),
                    ("onto a low obstacle", [OBSTACLE])]
    flume_variants = [("default", []), ("cfl 0.1", ["numerics.cfl=0.1"]), ("cfl 0.4", ["numerics.cfl=0.4"]),
                      ("h/dp 1.0", ["numerics.h_over_dp=1.0"]), ("h/dp 2.0", ["numerics.h_over_dp=2.0"]),
                      ("f64", ["numerics.precision=f64"]), ("coarse dp 0.2", ["numerics.dp=0.2"]),
                      ("fine dp 0.05", ["numerics.dp=0.05"]),
                      ("no density diffusion", ["physics.density_diffusion=false"]),
                      ("friction smoothed f=1", ["friction.method=smoothed", "friction.f=1"]),
                      ("steep high wave H=1.5 m", ["geometry.walls.0.points=[[-2.6, 0], [6, 0]]",  # room for its stroke
                                                   "wavemaker.wave_height=1.5"])]
    if quick:
        dam_variants, flume_variants = dam_variants[:1] + dam_variants[-1:], flume_variants[:1]
    runs += [{"name": f"dam break, {label}", "case": "dambreak", "overrides": dam + extra, "judges": closed}
             for label, extra in dam_variants]
    runs += [{"name": f"run-up case 4, {label}", "case": "runup_case4", "overrides": flume + extra,
              "judges": [runup_measured]} for label, extra in flume_variants]
    return runs


def _head(run: dict) -> dict:
    """A verdict row's first columns: the run's name and the settings that make it what it is."""
    return {"run": run["name"], "settings": " ".join(run["overrides"][-2:]) or "defaults"}


def judge(run: dict, threads: int | None = None) -> dict:
    """One run to its end (or its failure) and its verdict; never raises."""
    from ..simulation import Simulation

    row = _head(run)
    start = time.perf_counter()
    rec = Record()
    try:
        overrides = [*run["overrides"], "render.enabled=false"]
        case = (case_from_dict(run["case"], overrides) if isinstance(run["case"], dict)
                else load_case(run["case"], overrides))
        sim = Simulation(case, threads=threads, out_dir=False)
        sim.watchers.append(_watch(sim, rec))
        s = sim.run()
        if s.status == "interrupted":  # Ctrl-C / SIGTERM stop the matrix, not just this run
            raise KeyboardInterrupt
        row.update(particles=s.particles.total, steps=s.steps, simulated_s=round(s.simulated_time_s, 4),
                   excluded=s.excluded.count)
        if s.status != "ok":
            failure = s.error
        else:
            failure = "; ".join(f for f in (j(rec, sim) for j in run["judges"]) if f) or None
        e = [x["total"] for x in rec.energy]
        if len(e) > 1 and rec.energy[0]["potential"]:
            row["energy_change_pct_of_mgy"] = round(100 * (e[-1] - e[0]) / abs(rec.energy[0]["potential"]), 4)
    except KeyboardInterrupt:
        raise
    except Exception as err:  # a crash is a failure of the matrix, reported like the others
        failure = f"{type(err).__name__}: {str(err).splitlines()[0] if str(err) else ''}"
    row.update(result="FAIL" if failure else "PASS", failure=failure or "", notes="; ".join(rec.notes),
               wall_time_s=round(time.perf_counter() - start, 1))
    return row


COLUMNS = ("run", "settings", "result", "failure", "particles", "excluded", "steps", "simulated_s",
           "energy_change_pct_of_mgy", "wall_time_s", "notes")


def judge_job(job: tuple[dict, int | None]) -> dict:
    """judge() of one (run, threads), as a job for tsph.studies.dispatch."""
    return judge(*job)


def run_stress(out_root: Path = Path("renders") / "stress", quick: bool = False, threads: int | None = None,
               only: str | None = None, log=print, out: Path | None = None,
               scheduler: str | None = None) -> tuple[Path, list[dict]]:
    """The matrix, in this process one run after another, or each run a task on the Dask
    `scheduler` (default $TSPH_SCHEDULER; `threads` per run, default 1 there); the table
    fills as verdicts come."""
    runs = [run for run in matrix(quick) if not only or only in run["name"]]
    rows = []
    with scheduler_client(scheduler) as client:  # an unreachable one is refused before the folder exists
        folder = free_folder(out, given=True) if out else new_folder(out_root)
        if client:
            verdicts = run_jobs(f"{__name__}:judge_job", [(run, threads or 1) for run in runs], client=client)
        else:
            verdicts = ((i, judge(run, threads)) for i, run in enumerate(runs))
        with open(folder / "stress.csv", "w", newline="") as fh, closing(verdicts):
            writer = csv.DictWriter(fh, fieldnames=COLUMNS)
            writer.writeheader()
            for i, row in verdicts:
                if isinstance(row, ChildDied):  # its process was killed or crashed: a failure like the others
                    row = {**_head(runs[i]), "result": "FAIL", "failure": str(row), "notes": "", "wall_time_s": ""}
                rows.append(row)
                writer.writerow({k: row.get(k, "") for k in COLUMNS})
                fh.flush()  # a long matrix keeps every verdict so far
                took = f"{row['wall_time_s']:7.1f} s" if row["wall_time_s"] != "" else "      - s"
                log(f"{row['result']:4s}  {row['run']:42s} {took}  {row['failure']}"
                    + (f"  ({row['notes']})" if row["notes"] else ""))
    passed = sum(r["result"] == "PASS" for r in rows)
    log(f"tsph stress: {passed} of {len(rows)} passed; table in {folder}/stress.csv")
    return folder, rows
