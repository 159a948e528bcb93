"""The force pass against a brute-force NumPy evaluation (float64, every pair) of the same
equations (docs/method.md): continuity with delta-SPH diffusion, momentum with artificial
viscosity, DBC and Adami walls, the largest approach rate for the time step.  The solver's pass
walks only the grid's candidates with vectorised, branch-free pair code; this checks it against
the equations written out plainly, on a disordered, moving state."""
import numpy as np
import pytest

from tsph.case.sections import case_from_dict
from tsph.sph.particles import FLUID
from tsph.sph.boundary import AdamiBoundary
from tsph.simulation import Simulation
from tsph.sph.kernel import alpha_d

from conftest import tank_case


def disordered_state(physics):
    """A tank with its water displaced by up to 0.3 dp, moving at up to 0.5 m/s, densities
    perturbed by up to 2 kg/m^3; the solver's grid built on it."""
    raw = tank_case(width=0.2, depth=0.1, dp=0.01, physics={"alpha": 0.1, **physics})
    sim = Simulation(case_from_dict(raw), threads=2, out_dir=False)
    s = sim.solver
    rng = np.random.default_rng(7)
    fluid = s.fields.kind.to_numpy() == FLUID
    real = s.fields.pos.to_numpy().dtype
    pos, vel, drho = s.fields.pos.to_numpy(), s.fields.vel.to_numpy(), s.fields.drho.to_numpy()
    pos[fluid] += rng.uniform(-0.3, 0.3, (fluid.sum(), 2)) * s.dp
    vel[fluid] = rng.uniform(-0.5, 0.5, (fluid.sum(), 2))
    drho[fluid] += rng.uniform(-2.0, 2.0, fluid.sum())
    for field, value in ((s.fields.pos, pos), (s.fields.vel, vel), (s.fields.drho, drho), (s.integrator.vel_prev, vel), (s.integrator.drho_prev, drho)):
        field.from_numpy(value.astype(real))
    if s.skin > 0:
        s.fields.pos_built.copy_from(s.fields.pos)
    s.neighbours.update()
    return s


def reference(s):
    """d rho/dt, dv/dt and max -mu_ab over all pairs within 2h, in float64."""
    pos, vel = s.fields.pos.to_numpy().astype(float), s.fields.vel.to_numpy().astype(float)
    drho = s.fields.drho.to_numpy().astype(float)
    fluid = s.fields.kind.to_numpy() == FLUID
    h, m, c0, rho0, gamma = s.h, s.mass, s.c0, s.rho0, s.gamma
    rho = rho0 + drho
    p = c0**2 * rho0 / gamma * ((rho / rho0) ** gamma - 1.0)  # Tait
    r = pos[:, None, :] - pos[None, :, :]  # r_ab
    v = vel[:, None, :] - vel[None, :, :]
    dist = np.sqrt((r**2).sum(-1))
    q = dist / h
    near = (q < 2.0) & (dist > 0)
    F = np.where(near, -5.0 * alpha_d(h) / h**2 * np.clip(1 - q / 2, 0, None) ** 3, 0.0)  # grad W / r
    W = np.where(q < 2.0, alpha_d(h) * np.clip(1 - q / 2, 0, None) ** 4 * (2 * q + 1), 0.0)
    vr = (v * r).sum(-1)
    pair = fluid[:, None] | fluid[None, :]  # DBC: walls see fluid only
    ddt = (pair * m * F * vr).sum(1)
    g = np.array([0.0, -9.81])
    both = fluid[:, None] & fluid[None, :]
    hydro = rho0 * (r @ g) / c0**2
    ddt += fluid * (both * 0.2 * h * c0 * ((drho[:, None] - drho[None, :]) - hydro) * F * m / rho[None, :]).sum(1)
    mu = np.where(near, np.minimum(h * vr / (dist**2 + 0.01 * h * h), 0.0), 0.0)
    visc = -s.alpha * c0 * mu * (1 / rho[:, None] + 1 / rho[None, :]) / 2
    if not s.wall_viscosity:
        visc = np.where(fluid[None, :], visc, 0.0)
    coef = -m * (p[:, None] / rho[:, None] ** 2 + p[None, :] / rho[None, :] ** 2 + visc) * F
    acc = np.where(fluid[:, None], (coef[..., None] * r).sum(1) + g, 0.0)
    max_mu = (-mu[fluid]).max()
    # Adami et al. (2012): a wall's pressure from its fluid neighbours, hydrostatically carried
    wf = W * fluid[None, :]
    wall_p = (wf * (p[None, :] + rho[None, :] * (r @ g))).sum(1) / np.where(wf.sum(1) > 0, wf.sum(1), 1.0)
    wall_drho = rho0 * ((1 + np.maximum(wall_p, 0) * gamma / (c0**2 * rho0)) ** (1 / gamma) - 1)
    return ddt, acc, max_mu, wall_drho


@pytest.mark.parametrize("physics", [{}, {"wall_viscosity": False}, {"boundary": "adami"}],
                         ids=["dbc", "dbc-no-wall-viscosity", "adami"])
def test_force_pass_matches_brute_force_pairs(physics):
    s = disordered_state(physics)
    s.force_pass.forces(0)
    ddt, acc, max_mu, wall_drho = reference(s)
    fluid = s.fields.kind.to_numpy() == FLUID
    got_ddt, got_acc = s.fields.drho_dt.to_numpy(), s.fields.acc.to_numpy()
    assert np.abs(ddt[fluid]).max() > 10.0 and np.abs(acc[fluid] - [0, -9.81]).max() > 10.0  # a real test
    assert got_ddt[fluid] == pytest.approx(ddt[fluid], abs=1e-4 * np.abs(ddt[fluid]).max())
    assert got_acc == pytest.approx(acc, abs=1e-4 * np.abs(acc).max())
    assert s.max_mu[None] == pytest.approx(max_mu, rel=1e-4)
    walls = ~fluid
    if isinstance(s.boundary, AdamiBoundary):  # the force pass holds the wall's new density in drho_dt
        wet = wall_drho[walls] > 0
        assert wet.sum() > 20
        assert got_ddt[walls] == pytest.approx(wall_drho[walls], abs=1e-3 * wall_drho[walls].max())
    else:
        assert np.abs(ddt[walls]).max() > 1.0
        assert got_ddt[walls] == pytest.approx(ddt[walls], abs=1e-4 * np.abs(ddt[walls]).max())


def _term_classes():
    from tsph.sph import boundary, friction, terms

    return [c for m in (terms, boundary, friction) for c in vars(m).values()
            if isinstance(c, type) and c.__module__ == m.__name__ and hasattr(c, "adds")]


def test_each_term_declares_what_it_reads_of_its_neighbour_and_what_it_adds():
    """A term's `adds` are the members of the contribution its `add` writes, and its `reads` the
    fields it reads at the neighbour (`...[pair.j]`), in any of its methods: the declarations a
    reader (and the force pass's composition) trusts are the code's."""
    import ast
    import inspect
    import textwrap

    classes = _term_classes()
    assert {c.__name__ for c in classes} >= {"Continuity", "Momentum", "DensityDiffusion", "ColumnWeights",
                                             "AdamiPressureSums"}
    for cls in classes:
        tree = ast.parse(textwrap.dedent(inspect.getsource(cls)))
        written = {t.attr for node in ast.walk(tree) if isinstance(node, (ast.Assign, ast.AugAssign))
                   for target in (node.targets if isinstance(node, ast.Assign) else [node.target])
                   for t in ([*target.elts] if isinstance(target, ast.Tuple) else [target])
                   if isinstance(t, ast.Attribute) and isinstance(t.value, ast.Name) and t.value.id == "out"}
        read = {node.value.attr for node in ast.walk(tree) if isinstance(node, ast.Subscript)
                and ast.unparse(node.slice) == "pair.j" and isinstance(node.value, ast.Attribute)}
        assert written == set(cls.adds), cls.__name__
        assert read == set(vars(cls).get("reads", ())), cls.__name__
