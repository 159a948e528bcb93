"""Physics checks on short real runs: a tank at rest and the dam break."""
import subprocess
import sys

import numpy as np
import pytest

from tsph.studies import stress
from tsph.case.sections import case_from_dict, load_case
from tsph.sph.particles import FLUID
from tsph.simulation import Simulation

from conftest import ROOT, tank_case


@pytest.mark.parametrize("boundary", [{"boundary": "dbc"}, {"boundary": "adami"},
                                      {"boundary": "dbc", "wall_relaxation": 100.0}, {"boundary": "mdbc"}],
                         ids=["dbc", "adami", "dbc-relaxed", "mdbc"])
def test_hydrostatic_tank_stays_at_rest_with_hydrostatic_pressure(boundary):
    H, W, dp = 0.2, 0.4, 0.01
    raw = tank_case(width=W, depth=H, dp=dp, end_time=1.5, physics=boundary)
    sim = Simulation(case_from_dict(raw), threads=2, out_dir=False)
    vmax, rms, bed = [], [], []
    for k in range(15):
        summary = sim.run(end_time=0.1 * (k + 1))
        assert summary.status == "ok"
        snap = sim.solver.snapshot()
        speed = np.linalg.norm(snap["vel"][snap["kind"] == FLUID], axis=1)
        vmax.append(speed.max())
        rms.append(np.sqrt(np.mean(speed**2)))
        bed.append(stress._bed_force_pressure(snap, sim, 0.25 * W, 0.75 * W))
    fluid = snap["kind"] == FLUID
    pos, p = snap["pos"][fluid], sim.solver.pressure(snap["drho"][fluid])
    # no particle inside a wall
    assert pos[:, 1].min() > 0.25 * dp and pos[:, 0].min() > 0.25 * dp and pos[:, 0].max() < W - 0.25 * dp
    # the bed pressure, as the force of the water on the middle half of the bed per length
    # (averaged over the residual +/-2 % acoustic oscillation), is rho0 g H, the weight per
    # length; the particles' own pressure profile extrapolated to the bed is within 3 % (2-3 %
    # high: see tsph.studies.stress.tank_bed_pressure)
    assert np.mean(bed[5:]) == pytest.approx(1000.0 * 9.81 * H, rel=0.01)
    interior = (pos[:, 1] > 3 * dp) & (pos[:, 1] < H - 3 * dp)
    slope, p_bed = np.polyfit(pos[interior, 1], p[interior], 1)
    assert p_bed == pytest.approx(1000.0 * 9.81 * H, rel=0.03)
    # still: speeds small and not growing.  At h/dp = 1.7 the square lattice is not the kernel's
    # equilibrium: it rearranges over the first seconds (rms 0.7 % of sqrt(g H) at 1 s, decaying
    # to 0.25 % by 4 s; the largest 3 %; at sqrt 2 and 2.0 both ten times less: docs/limitations.md)
    assert max(vmax[5:]) < 0.04 * np.sqrt(9.81 * H)
    assert max(rms[5:]) < 0.01 * np.sqrt(9.81 * H)
    assert max(vmax[10:]) < 1.5 * max(vmax[5:10])


@pytest.mark.parametrize("relaxation", [0.0, 10.0])
def test_a_dry_wall_keeps_its_pressure_under_dbc_and_loses_it_when_relaxed(relaxation):
    """The tank's side walls above the water have no fluid in reach: a pressure put on them
    stays under pure DBC (its continuity sum is zero) and decays as exp(-t / tau),
    tau = wall_relaxation h / c0, toward Adami's value (zero: no fluid) when relaxed."""
    depth, dp = 0.1, 0.01
    raw = tank_case(width=0.2, depth=depth, dp=dp, end_time=0.03, physics={"wall_relaxation": relaxation})
    sim = Simulation(case_from_dict(raw), threads=2, out_dir=False)
    solver = sim.solver
    kind = solver.fields.kind.to_numpy()  # still in id order before the first step
    dry = (kind != FLUID) & (solver.fields.pos.to_numpy()[:, 1] > depth + 4 * solver.h)
    drho = solver.fields.drho.to_numpy()
    drho[dry] = 10.0  # kg/m^3, ~2 kPa
    solver.fields.drho.from_numpy(drho)
    solver.integrator.drho_prev.from_numpy(drho)
    assert sim.run().status == "ok"
    after = solver.snapshot()["drho"][dry]
    if relaxation == 0.0:
        assert np.all(after == 10.0)
    else:
        tau = relaxation * solver.h / solver.c0
        assert after == pytest.approx(10.0 * np.exp(-solver.time / tau), rel=0.05)
        assert solver.time / tau > 1.5  # a real decay, not a few per cent


def test_mdbc_wall_pressure_is_the_ghost_nodes_carried_hydrostatically():
    """mDBC: the interpolation at a ghost node is first-order consistent, so for fluid
    densities linear in position (in x and y, of hydrostatic size) it returns the field's value
    at the ghost although the ghost's support is cut by the bed; the bed particle below then
    takes that pressure plus rho0 g (y_ghost - y)."""
    depth, dp = 0.1, 0.01
    sim = Simulation(case_from_dict(tank_case(width=0.2, depth=depth, dp=dp, physics={"boundary": "mdbc"})),
                     threads=2, out_dir=False)
    solver = sim.solver
    pos, kind = solver.fields.pos.to_numpy().astype(float), solver.fields.kind.to_numpy()
    field = lambda xy: 1.0 + 8.0 * (depth - xy[:, 1]) + 3.0 * xy[:, 0]  # noqa: E731  drho [kg/m^3]
    drho = np.where(kind == FLUID, field(pos), 0.0)
    solver.fields.drho.from_numpy(drho.astype(solver.fields.drho.to_numpy().dtype))
    solver.neighbours.update()  # grid, cell order, P/rho^2 and 1/rho of the fluid
    solver.boundary.before_forces()  # the ghost nodes' densities
    snap = solver.snapshot()
    bed = (snap["kind"] != FLUID) & (snap["pos"][:, 1] < 0) & (snap["pos"][:, 0] > 0.05) & (snap["pos"][:, 0] < 0.15)
    assert bed.sum() == 30
    wall = snap["pos"][bed].astype(float)
    ghost = wall * [1.0, -1.0]  # mirrored across the bed y = 0
    expected = solver.pressure(field(ghost)) + 1000.0 * 9.81 * (ghost[:, 1] - wall[:, 1])
    assert solver.pressure(snap["drho"][bed].astype(float)) == pytest.approx(expected, rel=2e-3, abs=1.0)
    # the ghosts' densities vary (by 0.27 kg/m^3 in x, 0.16 in y): not a constant passed through
    assert np.ptp(field(ghost)) > 0.3


@pytest.fixture(scope="module")
def coarse_dambreak():
    case = load_case("dambreak", ["numerics.dp=0.0073", "end_time=0.35"])  # a/20: 800 fluid
    sim = Simulation(case, threads=2, out_dir=False)
    n_fluid = sim.particles.n_fluid
    summary = sim.run()
    return sim, summary, n_fluid


def test_dambreak_front_follows_martin_moyce(coarse_dambreak):
    sim, summary, _ = coarse_dambreak
    assert summary.status == "ok"
    fe = summary.validation.front_error
    assert fe.no_shift.points >= 10 and fe.gate_shift.points >= 10
    # agreed band: DualSPHysics leads these data by ~0.26 a RMS without a shift
    assert fe.no_shift.rms_Z < 0.4
    assert fe.gate_shift.rms_Z < 0.15
    front = sim.probes[0].table()
    before_wall = front[front[:, 1] < 0.584 - 0.01]
    assert np.all(np.diff(before_wall[:, 1]) > -1e-3)  # the surge only advances


def test_dambreak_conserves_mass_and_keeps_water_in_the_tank(coarse_dambreak):
    sim, _, n_fluid = coarse_dambreak
    snap = sim.solver.snapshot()
    fluid = snap["kind"] == FLUID
    pos = snap["pos"][fluid]
    inside = (pos[:, 0] > 0) & (pos[:, 0] < 0.584) & (pos[:, 1] > 0)
    assert fluid.sum() == n_fluid and inside.all()
    assert fluid.sum() * sim.particles.mass == pytest.approx(1000.0 * 0.146 * 0.292, rel=1e-12)


RUN_SNIPPET = """
import sys, numpy as np
from tsph import load_case
from tsph.simulation import Simulation
sim = Simulation(load_case("dambreak", ["numerics.dp=0.0073", "end_time=0.05"]), threads=int(sys.argv[1]), out_dir=False)
sim.run()
snap = sim.solver.snapshot()
np.savez(sys.argv[2], pos=snap["pos"], vel=snap["vel"], drho=snap["drho"], steps=sim.solver.steps)
"""


def test_results_bitwise_identical_across_runs_and_within_rounding_across_thread_counts(tmp_path):
    """Two runs on two threads are bitwise the same on any CPU.  One thread and two are bitwise
    the same on some CPUs and agree to float32 rounding on others (the AVX-512 VMs, a Zen 3): with
    fast math (tsph.arch) a few particles' values round one float32 step apart depending on how
    the threads split a loop (docs/design.md, stage I).  Measured there: 5e-8 of the largest value
    in pos, 6e-6 in drho; the bound is 1e-4 of it."""
    outs = []
    for threads, tag in ((1, "a"), (2, "b"), (2, "c")):
        path = tmp_path / f"{tag}.npz"
        subprocess.run([sys.executable, "-c", RUN_SNIPPET, str(threads), str(path)], check=True, cwd=ROOT,
                       capture_output=True)
        outs.append(np.load(path))
    one, two, again = outs
    for other in (two, again):
        assert int(other["steps"]) == int(one["steps"])
    for key in ("pos", "vel", "drho"):
        assert np.array_equal(two[key], again[key]), key
        scale = np.abs(one[key]).max()
        assert np.abs(one[key] - two[key]).max() <= 1e-4 * scale, key


@pytest.mark.parametrize("overrides", [["numerics.integrator=symplectic"], ["numerics.precision=f64"],
                                       ["numerics.cells_per_support=1"], ["numerics.neighbour_skin=0"],
                                       ["numerics.neighbour_list=false"]])
def test_symplectic_f64_and_grid_variants_give_the_same_front(overrides, coarse_dambreak):
    _, reference, _ = coarse_dambreak
    case = load_case("dambreak", ["numerics.dp=0.0073", "end_time=0.35"] + overrides)
    summary = Simulation(case, threads=2, out_dir=False).run()
    assert summary.status == "ok"
    assert summary.precision == case.numerics.precision and summary.integrator == case.numerics.integrator
    a = summary.validation.front_error.gate_shift.rms_Z
    b = reference.validation.front_error.gate_shift.rms_Z
    assert abs(a - b) < 0.05


def test_grid_reuse_rebuilds_rarely_and_follows_a_grid_rebuilt_every_step():
    """The skin's cells hold every pair within 2h until the rebuild: same physics to f32
    rounding (the neighbour sums run in another order), with a fraction of the rebuilds."""
    snaps, rebuilds = [], []
    for skin in (0.0, 0.2):
        sim = Simulation(load_case("dambreak", ["numerics.dp=0.0073", f"numerics.neighbour_skin={skin}"]),
                         threads=2, out_dir=False)
        for _ in range(400):
            sim.solver.step()
        snaps.append(sim.solver.snapshot())
        rebuilds.append(sim.solver.neighbours.rebuilds)
    assert rebuilds[0] == 400 and rebuilds[1] < 40
    assert np.abs(snaps[0]["pos"] - snaps[1]["pos"]).max() < 1e-5  # dp = 7.3e-3
    assert np.abs(snaps[0]["drho"] - snaps[1]["drho"]).max() < 0.05  # kg/m^3, of rho0 = 1000


def test_shifting_leaves_still_water_still():
    """delta r = -A h |u| dt grad C moves a particle only as fast as it moves: in a tank at rest
    (its start-up noise |u| ~ 1 % of sqrt(g d)) no particle is shifted more than 0.25 dp from where
    the unshifted run has it after 0.3 s, and the water is as much at rest as unshifted."""
    ends = []
    for shifting in ("none", "fickian", "fickian_surface"):
        raw = tank_case(width=0.3, depth=0.15, dp=0.01, end_time=0.3, physics={"boundary": "mdbc"})
        raw["numerics"]["shifting"] = shifting
        sim = Simulation(case_from_dict(raw), threads=1, out_dir=False)
        assert sim.run().status == "ok"
        ends.append(sim.solver.snapshot())  # each run on its own Taichi runtime: read it before the next
    moved = [float(np.abs(e["pos"] - ends[0]["pos"]).max()) for e in ends[1:]]
    assert max(moved) < 0.25 * 0.01, moved
    fluid = ends[0]["kind"] == FLUID
    still = [float(np.linalg.norm(e["vel"][fluid], axis=1).max()) for e in ends]
    assert max(still[1:]) < 1.2 * still[0] + 1e-3, still
