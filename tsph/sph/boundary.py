"""The wall particles' pressure: one object per boundary model (`physics.boundary`).

Fluid and boundary particles share the solver's arrays; a boundary particle's velocity is
prescribed (zero for fixed walls, the paddle's for the piston), and its pressure comes from its
density through the equation of state.  The models differ in where that density comes from:

* `DynamicBoundary` ('dbc', Crespo et al. 2007): evolved by the continuity equation with the
  fluid near it, never below rho0.  It keeps a wall particle's density once the water has left
  (its continuity sum is zero without fluid motion), so a drying slope holds pressure patches
  that pin a thin backwash sheet.
* `RelaxedDynamicBoundary` ('dbc' with `physics.wall_relaxation` > 0): DBC's density relaxed
  toward Adami's value over that many h/c0, so a wall keeps DBC's response to an impact (much
  faster than the relaxation) and loses, within a fraction of a wave period, the pressure of
  water that has left.  The paddle, always under water, keeps pure DBC.
* `AdamiBoundary` ('adami', Adami et al. 2012): the pressure of the fluid around it,
  hydrostatically extrapolated, each step.
* `ModifiedDynamicBoundary` ('mdbc', English et al. 2022): the pressure of the fluid around its
  ghost node (its mirror image across the wall), carried hydrostatically back to it (the
  pressure cloning of DualSPHysics' mDBC2); it holds none once the water has gone.

The solver's force pass and update call a model through compile-time (`ti.static`) attributes
and Taichi functions, so each run compiles exactly the code of its model:

* `walks_walls`: the force pass walks the fluid around each wall particle, with the terms of
  `wall_scheme()` (`tsph.sph.terms`): the continuity sum, and where `wall_pressure`, Adami's
  pressure estimate (`AdamiPressureSums`);
* `after_walk(i, wall, ddt)`: a wall particle's d rho/dt slot after its walk;
* `density(i, new_d, step)`: the density deviation a boundary particle moves to in the update;
* `before_forces(paddle_acc)`: host call before each force pass (mDBC's ghost densities, with the
  paddle's acceleration);
* `slots()`: the per-particle fields the model owns (tsph.sph.state).
"""
import taichi as ti

from .particles import EXCLUDED, FLUID, PISTON, WALL
from . import equations as eq
from .kernel import wendland_f, wendland_w
from .terms import Continuity
from .work import each_particle
from .state import REAL, VEC, PerParticle, allocate

# mDBC's fallbacks to the Shepard density (DualSPHysics' MdbcThreshold and determinant limit):
MDBC_THIN_SUPPORT = 0.1        # sum V W at the ghost node below this: too little fluid for the correction
MDBC_DETERMINANT_LIMIT = 1e-3  # |det A| below this: the corrected interpolation is near-singular
MDBC_CONDITION_LIMIT = 50.0    # dp^2 |A|_inf |A^-1|_inf above this: ill-conditioned


@ti.data_oriented
class AdamiPressureSums:
    """A wall particle's pair term (`tsph.sph.terms`) for Adami et al. (2012), eq. 27: the sums
    (sum_j W_ij, sum_j (P_j + rho_j g.r_ij) W_ij) over its fluid neighbours j, into `wall`."""
    reads = ("pr", "inv_rho")
    adds = ("wall",)

    def __init__(self, fields, kernel_ad: float, gravity):
        self.fields, self.kernel_ad, self.gravity = fields, kernel_ad, gravity

    @ti.func
    def add(self, own, pair, out):
        w_ij = ti.select(pair.fluid, wendland_w(pair.q, self.kernel_ad), 0.0)
        rho_j = 1.0 / self.fields.inv_rho[pair.j]
        p_j = self.fields.pr[pair.j] * rho_j * rho_j
        out.wall += ti.Vector([w_ij, eq.wall_pressure_term(p_j, rho_j, self.gravity, pair.r, w_ij)])
        return out


@ti.func
def _inf_norm(m):
    """Infinity norm (largest absolute row sum) of a 3 x 3 matrix."""
    return ti.max(ti.abs(m[0, 0]) + ti.abs(m[0, 1]) + ti.abs(m[0, 2]),
                  ti.abs(m[1, 0]) + ti.abs(m[1, 1]) + ti.abs(m[1, 2]),
                  ti.abs(m[2, 0]) + ti.abs(m[2, 1]) + ti.abs(m[2, 2]))


@ti.data_oriented
class DynamicBoundary:
    """DBC: the continuity equation with the fluid in reach, never below rho0."""
    walks_walls = True
    wall_pressure = False
    ghost_nodes = False

    def __init__(self, solver):
        self.s = solver

    def slots(self) -> list:
        """The model's part of the particle state (tsph.sph.state)."""
        return []

    def wall_scheme(self) -> list:
        """The terms of a wall particle's pairs with the fluid (`walks_walls`), in the order they add."""
        s = self.s
        return [Continuity(s.mass, fluid_only=True)] + (
            [AdamiPressureSums(s.fields, s.kernel_ad, s.gravity)] if self.wall_pressure else [])

    def before_forces(self, paddle_acc: float = 0.0) -> None:
        pass

    @ti.func
    def drho_of_pressure(self, p):
        """A wall particle's density deviation for pressure p, through the inverse Tait EOS;
        no tension (p < 0 gives rho0)."""
        s = self.s
        return eq.tait_density_deviation(ti.max(p, 0.0), s.rho0, s.b_coef, s.gamma)

    @ti.func
    def adami_drho(self, wall):
        """Adami et al. (2012): P = sum (P_b + rho_b g.r) W / sum W (0 with no fluid in reach),
        from the walk's sums wall = (sum W, sum (P_b + rho_b g.r) W)."""
        p = 0.0
        if wall[0] > 0.0:
            p = wall[1] / wall[0]
        return self.drho_of_pressure(p)

    @ti.func
    def after_walk(self, i, wall, ddt):
        return ddt

    @ti.func
    def density(self, i, new_d, step):
        return ti.max(new_d, 0.0)


@ti.data_oriented
class RelaxedDynamicBoundary(DynamicBoundary):
    """DBC relaxed toward Adami's wall pressure over `relax_time`."""
    wall_pressure = True  # the force pass estimates Adami's value

    def __init__(self, solver, relax_time: float):
        super().__init__(solver)
        self.relax_time = relax_time
        self._slots = allocate(self, solver.n, [PerParticle(
            "drho_adami", REAL, "relaxed DBC: a wall particle's density from the fluid's pressure, this step",
            moved=False, saved=False)])

    def slots(self) -> list:
        return self._slots

    @ti.func
    def after_walk(self, i, wall, ddt):
        self.drho_adami[i] = self.adami_drho(wall)  # what the DBC density relaxes toward (rho0 with no fluid)
        return ddt

    @ti.func
    def density(self, i, new_d, step):
        """The continuity update decays toward Adami's value exactly, d = d_A + (d - d_A)
        exp(-step/tau) (unconditionally stable) on fixed walls; the paddle keeps pure DBC."""
        d = ti.max(new_d, 0.0)
        if self.s.fields.kind[i] == WALL:
            target = self.drho_adami[i]
            d = target + (d - target) * ti.exp(-step / self.relax_time)
        return d


@ti.data_oriented
class AdamiBoundary(DynamicBoundary):
    """Adami et al. (2012): the wall's density from the fluid's pressure, every step."""
    wall_pressure = True

    @ti.func
    def after_walk(self, i, wall, ddt):
        return self.adami_drho(wall)  # the new density, held in the d rho/dt slot

    @ti.func
    def density(self, i, new_d, step):
        return self.s.fields.drho_dt[i]


@ti.data_oriented
class ModifiedDynamicBoundary(DynamicBoundary):
    """mDBC: the wall's density from the fluid around its ghost node, before each force pass."""
    walks_walls = False
    ghost_nodes = True

    def __init__(self, solver, ghost):
        super().__init__(solver)
        self._slots = allocate(self, solver.n, [PerParticle(
            "ghost", VEC, "ghost node - position; constant per particle, but held in the particles' current order")])
        self.ghost.from_numpy(ghost)
        self.paddle_acc = ti.field(float, ())  # this pass's paddle acceleration, for `_ghost_density_of`

    def slots(self) -> list:
        return self._slots

    def before_forces(self, paddle_acc: float = 0.0) -> None:
        self._ghost_density(paddle_acc)

    @ti.func
    def density(self, i, new_d, step):
        return self.s.fields.drho[i]  # set by `_ghost_density` before the force pass

    @ti.func
    def _ghost_pair(self, j, g):
        """Particle j's terms of the ghost node g's sums A and b (zero for a wall particle and
        beyond the support)."""
        s = self.s
        pf = self.s.fields
        x = pf.pos[j] - g
        q = ti.sqrt(x.dot(x)) * s.inv_h
        fluid_j = pf.kind[j] == FLUID
        f = wendland_f(q, s.kernel_fac)  # W and F vanish beyond the support
        u = ti.Vector([wendland_w(q, s.kernel_ad), f * x[0], f * x[1]])
        a = ti.select(fluid_j, s.mass * pf.inv_rho[j], 0.0) * u.outer_product(ti.Vector([1.0, x[0], x[1]]))
        return a, ti.select(fluid_j, s.mass, 0.0) * u  # V_j rho_j = m

    @ti.kernel
    def _ghost_density(self, paddle_acc: float):
        """mDBC (English et al. 2022, with the pressure cloning of DualSPHysics' mDBC2): at
        boundary particle i's ghost node g, the density by the corrected (first-order
        consistent) SPH interpolation over the fluid particles j (x = r_j - g, V_j = m / rho_j,
        F_j = grad W / r):
            [rho_g, ...] = A^-1 b,   A = sum V_j [W, x W; F x, F x x^T],   b = sum V_j rho_j [W; F x]
        and the wall particle takes the ghost's pressure carried back to it along the pressure
        gradient of water moving with the wall, rho0 (g - a_wall): P_i = P(rho_g) + rho0 (g -
        a_wall).(r_i - g) (no tension: P_i >= 0; a_wall: the paddle's acceleration `paddle_acc`
        along x on its particles, up to 0.5 g in composite beach C's record, zero on the walls;
        DualSPHysics' mDBC2 clones with g - a of the motion too).  The ghost density falls back
        to the Shepard value sum V rho W / sum V W where the ghost's support is thin
        (sum V W < MDBC_THIN_SUPPORT: then at least rho0) or A is near-singular or ill-conditioned
        (|det A| < MDBC_DETERMINANT_LIMIT, or dp^2 |A|_inf |A^-1|_inf > MDBC_CONDITION_LIMIT); with
        no fluid around g, P_i = 0."""
        self.paddle_acc[None] = paddle_acc
        each_particle(self.s.queue, self.s.n, self._ghost_density_of)  # the CPU: from the work queue

    @ti.func
    def _ghost_density_of(self, i):
        """`_ghost_density` of particle i (a wall particle; nothing for fluid and excluded ones)."""
        s = self.s
        pf = self.s.fields
        if pf.kind[i] != FLUID and pf.kind[i] != EXCLUDED:
            g = pf.pos[i] + self.ghost[i]
            a = ti.Matrix.zero(float, 3, 3)
            b = ti.Vector.zero(float, 3)
            if ti.static(s.neighbours.use_list):  # the fluid within 2h + skin of the ghost (tsph.sph.grid.NeighbourList)
                for k in range(s.neighbours.ghost_list.count[i]):
                    da, db = self._ghost_pair(s.neighbours.ghost_list.neighbour(i, k), g)
                    a += da
                    b += db
            else:
                cc = s.neighbours.grid.cell_coords(g)
                for dy in ti.static(range(-s.neighbours.grid.reach, s.neighbours.grid.reach + 1)):
                    row = cc[1] + dy
                    if 0 <= row < s.neighbours.grid.ncy:
                        begin, end = s.neighbours.grid.padded_row_range(cc[0], row, s.neighbours.row_pad)
                        for j in range(begin, end):  # branch-free, as the force pass: it vectorises
                            da, db = self._ghost_pair(j, g)
                            a += da
                            b += db
            d = 0.0
            if a[0, 0] > 0.0:
                rho_g = b[0] / a[0, 0]  # Shepard
                if a[0, 0] < MDBC_THIN_SUPPORT:
                    rho_g = ti.max(rho_g, s.rho0)
                elif ti.abs(a.determinant()) >= MDBC_DETERMINANT_LIMIT:
                    inv = a.inverse()
                    if s.dp * s.dp * _inf_norm(a) * _inf_norm(inv) <= MDBC_CONDITION_LIMIT:
                        rho_g = (inv @ b)[0]
                g_rel = s.gravity  # g - a_wall
                if ti.static(s.use_piston):
                    if pf.kind[i] == PISTON:
                        g_rel -= ti.Vector([self.paddle_acc[None], 0.0])
                p = eq.tait_pressure(rho_g - s.rho0, s.rho0, s.b_coef, s.gamma) - \
                    s.rho0 * g_rel.dot(self.ghost[i])  # + rho0 (g - a).(r_i - g)
                d = self.drho_of_pressure(p)
            pf.drho[i] = d
            s.derive(i)


def boundary_for(case, solver, particles):
    """The boundary model the case asks for (`physics.boundary`, `physics.wall_relaxation`)."""
    physics = case.physics
    if physics.boundary == "adami":
        return AdamiBoundary(solver)
    if physics.boundary == "mdbc":
        from ..arch import host_real

        return ModifiedDynamicBoundary(solver, particles.ghost.astype(host_real()))
    relax_time = physics.wall_relaxation * case.h / case.c0  # the case allows it only with dbc
    return RelaxedDynamicBoundary(solver, relax_time) if relax_time > 0.0 else DynamicBoundary(solver)
