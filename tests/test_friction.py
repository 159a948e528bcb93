"""Bed friction: the law, the two distributions, their totals, stability and the dam break."""
import math

import numpy as np
import pytest
import taichi as ti

from tsph.case.sections import Numerics, case_from_dict, load_case
from tsph.sph.particles import FLUID
from tsph.simulation import Simulation
from tsph.sph.friction import METHOD_IDS, FrictionBeds, FrictionField, weights

from conftest import tank_case


@pytest.mark.parametrize("h_over_dp", [1.0, 1.2, math.sqrt(2), 2.0])
def test_weights_shape_support_and_column_sum(h_over_dp):
    dp = 0.01
    h = h_over_dp * dp
    d = np.linspace(0.0, 3.0 * h, 400)
    smooth, step = weights(d, h, dp, "smoothed"), weights(d, h, dp, "stepped")
    assert np.all(np.diff(smooth) <= 0) and smooth[0] > 0
    assert np.all(smooth[d >= 2 * h] == 0) and np.all(smooth[d < 1.9 * h] > 0)
    inside = d < h
    assert np.all(step[inside] == step[0]) and np.all(step[~inside] == 0)
    layers = (np.arange(10) + 0.5) * dp  # a column of particles on the lattice
    assert weights(layers, h, dp, "stepped").sum() == pytest.approx(1.0, rel=1e-12)
    assert weights(layers, h, dp, "smoothed").sum() == pytest.approx(1.0, rel=1e-12)


def uniform_layer(method, f=0.1, speed=0.5, depth=0.06, width=0.4, dp=0.01, integrator="verlet", jitter=0.0,
                  standoff=0.5, boundary="dbc", h_over_dp=None):
    """A still-water layer over a friction bed, every particle given speed U along the bed
    (and, with `jitter`, moved randomly by up to jitter * dp; its lowest row `standoff` dp off
    the bed line instead of the lattice's 1/2), after two force passes (the first finds each
    column's lowest particle, as every step does for the next)."""
    numerics = {"integrator": integrator, **({"h_over_dp": h_over_dp} if h_over_dp else {})}
    raw = tank_case(width=width, depth=depth, dp=dp, end_time=1.0, numerics=numerics, physics={"boundary": boundary})
    raw["geometry"]["walls"] = [
        {"name": "left", "points": [[0, 0.3], [0, 0]], "friction": {"method": "none"}},
        {"name": "bed", "points": [[0, 0], [width, 0]], "friction": {"method": method, "f": f}},
        {"name": "right", "points": [[width, 0], [width, 0.3]], "friction": {"method": "none"}},
    ]
    sim = Simulation(case_from_dict(raw), threads=2, out_dir=False)
    s = sim.solver
    vel = s.fields.vel.to_numpy()
    vel[s.fields.kind.to_numpy() == FLUID] = (speed, 0.0)
    s.fields.vel.from_numpy(vel)
    pos = s.fields.pos.to_numpy()
    fluid = s.fields.kind.to_numpy() == FLUID
    pos[fluid, 1] += (standoff - 0.5) * dp
    if jitter:
        pos[fluid] += np.random.default_rng(3).uniform(-jitter * dp, jitter * dp, size=(fluid.sum(), 2))
    s.fields.pos.from_numpy(pos)
    if hasattr(s.integrator, "vel_prev"):  # Verlet
        s.integrator.vel_prev.copy_from(s.fields.vel)
    s.neighbours.update()
    s.compute_forces()
    s.compute_forces()
    return sim


@pytest.mark.parametrize("method", ["stepped", "smoothed", "column"])
def test_uniform_flow_total_friction_is_tau_times_bed_length(method):
    f, U, width, dp = 0.1, 0.5, 0.4, 0.01
    sim = uniform_layer(method, f, U, width=width, dp=dp)
    s = sim.solver
    fluid = s.fields.kind.to_numpy() == FLUID
    a = s.friction.acc.to_numpy()[fluid]
    rho = 1000.0 + s.fields.drho.to_numpy()[fluid]
    y = s.fields.pos.to_numpy()[fluid, 1]
    total = np.sum(s.mass * a, axis=0)
    rho_bed = rho[y < dp].mean()  # the bottom layer's density (hydrostatic, ~1 % above rho0)
    tau = 0.5 * rho_bed * f * U * U
    assert total[1] == 0.0  # purely tangential on a flat bed
    assert -total[0] == pytest.approx(tau * width * 1.0, rel=0.01)


@pytest.mark.parametrize("jitter", [0.0, 0.3])
def test_both_variants_give_the_same_total_force(jitter):
    """On the lattice and with particles displaced by up to 0.3 dp: the shares are normalised
    over each particle's column, so the total stays tau L (within 1 %, 5 % when disordered)."""
    totals = [np.sum(uniform_layer(m, jitter=jitter).solver.friction.acc.to_numpy()[:, 0]) for m in ("stepped", "smoothed")]
    assert totals[0] == pytest.approx(totals[1], rel=0.01 if jitter == 0 else 0.05)
    expected = -0.5 * 1000.0 * 0.1 * 0.5**2 * 0.4 / (1000.0 * 0.01**2)  # -tau L / m, rho ~ rho0
    assert totals[1] == pytest.approx(expected, rel=0.02 if jitter == 0 else 0.05)


@pytest.mark.parametrize("boundary", ["dbc", "mdbc"])
@pytest.mark.parametrize("standoff", [0.5, 1.0, 1.5, 2.0])
def test_friction_reaches_water_standing_off_the_bed(standoff, boundary):
    """Flowing water stands off the wall line by what the boundary model makes of it (DBC
    ~1.5-2 dp, beyond the stepped reach h = 1.41 dp measured from the line): measured from the
    column's lowest particle, both variants still hand the bed tau L (within 2 %)."""
    expected = -0.5 * 1000.0 * 0.1 * 0.5**2 * 0.4 / (1000.0 * 0.01**2)  # -tau L / m, rho ~ rho0
    for method in ("stepped", "smoothed"):
        s = uniform_layer(method, standoff=standoff, boundary=boundary).solver
        total = np.sum(s.friction.acc.to_numpy()[:, 0])
        assert total == pytest.approx(expected, rel=0.02), method


def test_a_column_off_the_bed_has_no_friction():
    """Water more than 2h above the bed (a jet flying over it) is not braked by it."""
    s = uniform_layer("smoothed", standoff=2.2 * Numerics(dp=1.0).h_over_dp + 0.1).solver
    assert np.all(s.friction.acc.to_numpy() == 0.0)


def test_zero_f_is_frictionless_and_bitwise_identical_to_no_friction():
    case = load_case("dambreak", ["numerics.dp=0.0073", "end_time=0.1", "friction.method=stepped", "friction.f=0"])
    assert FrictionBeds.from_case(case).n == 0
    runs = []
    for extra in (["friction.method=stepped", "friction.f=0"], ["friction.method=none"]):
        sim = Simulation(load_case("dambreak", ["numerics.dp=0.0073", "end_time=0.1"] + extra), threads=2, out_dir=False)
        sim.run()
        runs.append(sim.solver.snapshot())
    for key in ("pos", "vel", "drho"):
        assert np.array_equal(runs[0][key], runs[1][key])


@pytest.mark.parametrize("integrator", ["verlet", "symplectic"])
def test_friction_never_reverses_or_accelerates_the_flow(integrator):
    U = 40.0  # at h/dp = sqrt 2, where f = 10 (the largest allowed) makes the step stiff: k |u| dt > 1
    s = uniform_layer("stepped", f=10.0, speed=U, integrator=integrator, h_over_dp=1.4142).solver
    stiffest = 0.0
    for step in range(4):  # Verlet: the Euler first step, then leapfrog steps (v+ = v- + 2 dt a)
        dt = s.step()
        stiffest = max(stiffest, float(s.friction.rate.to_numpy().max()) * dt * (2 if step and hasattr(s.integrator, 'vel_prev') else 1))
        snap = s.snapshot()
        fluid = snap["kind"] == FLUID
        x, y = snap["pos"][fluid, 0], snap["pos"][fluid, 1]
        mid = (x > 0.15) & (x < 0.25)  # away from the side walls' pressure
        u = snap["vel"][fluid, 0][mid]
        assert np.all(u >= 0.0) and np.all(u <= U * (1 + 1e-5)), step
    assert u[y[mid] < 0.01].max() < 0.8 * U  # the bed layer was strongly braked ...
    assert stiffest > (1.0 if integrator == "verlet" else 0.5)  # ... by steps where k|u| dt is large
    # (k |u| step > 1: an explicit velocity update would have reversed the bed layer)


def test_sloped_bed_friction_follows_the_slope_tangent():
    ti.init(arch=ti.cpu, default_fp=ti.f64, log_level=ti.WARN)
    slope = [[0.0, 0.0], [1.0, 0.5]]
    beds = FrictionBeds(np.array([slope[0]]), np.array([slope[1]]), np.array([0.2]),
                        np.array([METHOD_IDS["smoothed"]], np.int32), np.zeros((1, 2)))
    dp, h = 0.01, 0.014142
    fr = FrictionField(beds, 3, h, dp, 1000.0)
    t = np.array([2.0, 1.0]) / np.sqrt(5.0)
    n = np.array([-1.0, 2.0]) / np.sqrt(5.0)
    p = np.array([0.4, 0.2]) + 0.5 * dp * n  # half a particle above the slope
    vels = np.array([1.0 * t, -0.7 * t, 0.3 * n])  # along, against, normal to the slope
    pos_f, vel_f = ti.Vector.field(2, ti.f64, 3), ti.Vector.field(2, ti.f64, 3)
    pos_f.from_numpy(np.tile(p, (3, 1)))
    vel_f.from_numpy(vels)

    @ti.kernel
    def run():
        for i in range(3):  # a lone particle: its column is itself, its share 1
            bed = fr.locate(i, pos_f[i])
            fr.compute(i, vel_f[i], 1.0 / 1000.0, bed, fr.weight(METHOD_IDS["smoothed"], bed.above))
            tangents[i] = bed.tangent

    tangents = ti.Vector.field(2, ti.f64, 3)
    run()
    np.testing.assert_allclose(tangents.to_numpy(), np.tile(t, (3, 1)), rtol=1e-12)
    a = fr.acc.to_numpy()
    k = 0.5 * 0.2 * 1.0 / dp
    np.testing.assert_allclose(a[0], -k * 1.0 * 1.0 * t, rtol=1e-9)
    np.testing.assert_allclose(a[1], +k * 0.7 * 0.7 * t, rtol=1e-9)
    np.testing.assert_allclose(a[2], 0.0, atol=1e-12)


def test_dambreak_front_slows_monotonically_as_f_grows():
    fronts = []
    for f in (0.0, 0.1, 0.5):
        case = load_case("dambreak", ["numerics.dp=0.0073", "end_time=0.2", "friction.method=smoothed", f"friction.f={f}"])
        sim = Simulation(case, threads=2, out_dir=False)
        sim.run()
        fronts.append(sim.probes[0].table()[-1, 1])
    assert fronts[0] > fronts[1] > fronts[2]


def test_a_friction_run_restored_from_its_state_continues_bitwise():
    """The column's lowest distance carries from step to step, so a checkpoint holds it."""
    sets = ["numerics.dp=0.0073", "end_time=0.2", "friction.method=stepped", "friction.f=0.4"]
    first = Simulation(load_case("dambreak", sets), threads=2, out_dir=False)
    for _ in range(300):
        first.solver.step()
    state = first.solver.state()
    assert "friction_d_low" in state
    for _ in range(200):
        first.solver.step()
    a = first.solver.snapshot()  # before the next Simulation re-initialises Taichi
    again = Simulation(load_case("dambreak", sets), threads=2, out_dir=False)
    again.solver.load_state(state)
    for _ in range(200):
        again.solver.step()
    b = again.solver.snapshot()
    for key in ("pos", "vel", "drho"):
        assert a[key].tobytes() == b[key].tobytes(), key


def test_column_friction_slows_the_whole_column_by_its_mean_velocity():
    """Column friction: tau from the column's mean tangential velocity, shared equally by all its
    particles (a depth-averaged law), so a sheared layer feels the stress of its mean flow."""
    f, dp, width = 0.1, 0.01, 0.4
    sim = uniform_layer("column", f, 0.5, depth=0.06, width=width, dp=dp)
    s = sim.solver
    kind, pos = s.fields.kind.to_numpy(), s.fields.pos.to_numpy()
    fluid = kind == FLUID
    vel = s.fields.vel.to_numpy()
    vel[fluid, 0] = 0.2 + 10.0 * pos[fluid, 1]  # sheared: 0.25 m/s at the bed to 0.8 m/s at the top
    s.fields.vel.from_numpy(vel)
    s.compute_forces()
    a = s.friction.acc.to_numpy()[fluid]
    x, u = pos[fluid, 0], vel[fluid, 0]
    middle = (x > 0.1) & (x < 0.3)
    column = middle & (np.abs(x - x[middle][0]) < 0.5 * dp)
    assert column.sum() == 6  # the lattice column: one bin
    rho = 1000.0 + s.fields.drho.to_numpy()[fluid]
    U = u[column].mean()
    expected = -0.5 * (rho[column] / 1000.0) * f * U * abs(U) / (column.sum() * dp)
    assert a[column, 0] == pytest.approx(expected, rel=1e-4)
    total = np.sum(s.mass * a[middle, 0])  # tau of each column's mean over the middle 0.2 m
    assert -total == pytest.approx(0.5 * 1000.0 * f * U * U * 0.2, rel=0.03)
