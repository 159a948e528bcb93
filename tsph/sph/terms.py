"""Stage II's physics, one object per term of the WCSPH equations (docs/method.md), composed by
the force pass at compile time as PySPH composes its `Equation`s in a scheme.

The force pass walks particle i's candidates j.  For each pair it builds a `Pair` (j, r_ij,
r^2, q = r/h, F_ij, v_ij, whether j is fluid) and hands it, with i's own values (`Own`), to each
term of i's scheme in turn; a term adds what it computes to the pair's `Contribution`, which the
force pass then sums over i's candidates.  Every term is branch-free (exactly zero beyond the
support, selects instead of branches), so the pair loop vectorises.  A term says what it reads
of neighbour j (`reads`, fields of `tsph.sph.state.ParticleFields` or of the part named) and
which of the contribution's members it writes (`adds`); `tests/test_forces.py` checks the
declarations against the code.  Which terms a run has is decided once, from its case
(`fluid_scheme`; a boundary model's own terms are in `tsph.sph.boundary`, bed friction's in
`tsph.sph.friction`), so a term a scene does not use is not compiled.

The order of a scheme is the order of the arithmetic: terms that add to the same member add in
the order listed.
"""
import taichi as ti

from . import equations as eq
from .kernel import wendland_f
from .particles import FLUID

VEC2 = ti.types.vector(2, float)


def pair_types(bed_type):
    """The structs of the pair walk, made after `ti.init` (their floats are the run's precision):
    (Own, Pair, Contribution).  `bed_type`: the friction `Place` of i (a float where no wall has
    friction)."""
    own = ti.types.struct(p=VEC2, v=VEC2, pr=float, irho=float, diff=float, bed=bed_type)
    pair = ti.types.struct(j=ti.i32, r=VEC2, r2=float, q=float, f=float, v=VEC2, fluid=ti.i32)
    contribution = ti.types.struct(acc=VEC2, ddt=float, neg_mu=float, column=float, low=float, wall=VEC2,
                                   grad_c=VEC2, div_r=float)
    return own, pair, contribution


@ti.data_oriented
class PairGeometry:
    """What every term of a pair shares: r_ij, r^2, q = |r_ij| / h, F_ij (kernel.wendland_f),
    v_ij and whether j is fluid."""

    def __init__(self, fields, h: float, kernel_fac: float, pair_type):
        self.fields, self.inv_h, self.kernel_fac, self.Pair = fields, 1.0 / h, kernel_fac, pair_type

    @ti.func
    def of(self, own, j):
        r_ij = own.p - self.fields.pos[j]
        r2 = r_ij.dot(r_ij)
        q = ti.sqrt(r2) * self.inv_h
        return self.Pair(j=j, r=r_ij, r2=r2, q=q, f=wendland_f(q, self.kernel_fac), v=own.v - self.fields.vel[j],
                         fluid=ti.cast(self.fields.kind[j] == FLUID, ti.i32))


@ti.data_oriented
class Continuity:
    """d rho_i/dt += m_j v_ij . grad_i W_ij (`equations.continuity`), over every candidate, or
    over the fluid only (a wall particle's density, DBC)."""
    reads = ()
    adds = ("ddt",)

    def __init__(self, mass: float, fluid_only: bool = False):
        self.mass, self.fluid_only = mass, fluid_only

    @ti.func
    def add(self, own, pair, out):
        ddt = eq.continuity(self.mass, pair.f, pair.v, pair.r)
        if ti.static(self.fluid_only):
            ddt = ti.select(pair.fluid, ddt, 0.0)
        out.ddt += ddt
        return out


@ti.data_oriented
class MonaghanViscosity:
    """Monaghan (1992) artificial viscosity Pi_ij (`equations.artificial_viscosity`) and the
    approach rate -mu_ij >= 0 that bounds the time step (zero beyond the support); with
    `on_walls` False, Pi_ij is zero against wall particles (mu_ij still bounds the step)."""
    reads = ("inv_rho",)

    def __init__(self, fields, alpha: float, c0: float, h: float, support2: float, on_walls: bool):
        self.fields, self.alpha, self.c0, self.h = fields, alpha, c0, h
        self.eta2, self.support2, self.on_walls = 0.01 * h * h, support2, on_walls

    @ti.func
    def pi(self, own, pair):
        """(Pi_ij, -mu_ij masked to the support)."""
        mu = eq.monaghan_mu(self.h, pair.v.dot(pair.r), pair.r2, self.eta2)
        neg_mu = ti.select(pair.r2 < self.support2, -mu, 0.0)
        visc = eq.artificial_viscosity(self.alpha, self.c0, mu, 0.5 * (own.irho + self.fields.inv_rho[pair.j]))
        if ti.static(not self.on_walls):
            visc = ti.select(pair.fluid, visc, 0.0)
        return visc, neg_mu


@ti.data_oriented
class Momentum:
    """dv_i/dt += -m_j (P_i/rho_i^2 + P_j/rho_j^2 + Pi_ij) grad_i W_ij (`equations.momentum`),
    with the artificial viscosity Pi_ij of `viscosity` (None: none, and no approach rate)."""
    reads = ("pr",)
    adds = ("acc", "neg_mu")

    def __init__(self, fields, mass: float, viscosity: MonaghanViscosity | None):
        self.fields, self.mass, self.viscosity = fields, mass, viscosity
        self.viscous = viscosity is not None
        if self.viscous:
            self.reads = self.reads + viscosity.reads

    @ti.func
    def add(self, own, pair, out):
        visc = 0.0
        if ti.static(self.viscous):
            visc, out.neg_mu = self.viscosity.pi(own, pair)
        out.acc += eq.momentum(self.mass, own.pr, self.fields.pr[pair.j], visc, pair.f, pair.r)
        return out


@ti.data_oriented
class DensityDiffusion:
    """delta-SPH with the hydrostatic correction of Fourtakas et al. (2019)
    (`equations.density_diffusion`), between fluid particles only; `diffused` is the density
    deviation the integrator diffuses (Verlet: the previous step's)."""
    reads = ("inv_rho", "diffused")
    adds = ("ddt",)

    def __init__(self, fields, diffused, mass: float, coef: float, hydro_coef: float, gravity):
        self.fields, self.diffused, self.mass = fields, diffused, mass
        self.coef, self.hydro_coef, self.gravity = coef, hydro_coef, gravity

    @ti.func
    def add(self, own, pair, out):
        d = eq.density_diffusion(self.coef, own.diff, self.diffused[pair.j], self.hydro_coef * self.gravity.dot(pair.r),
                                 pair.f, self.mass * self.fields.inv_rho[pair.j])
        out.ddt += ti.select(pair.fluid, d, 0.0)
        return out


@ti.data_oriented
class ShiftingSums:
    """What particle shifting (`tsph.sph.shifting`) needs of a fluid particle's pairs: the
    concentration gradient sum_b V_b grad_a W_ab and the divergence of position
    -sum_b V_b r_ab . grad_a W_ab (`equations.concentration_gradient`, `position_divergence`),
    over every neighbour, walls included (a particle by the bed has its full support)."""
    reads = ("inv_rho",)
    adds = ("grad_c", "div_r")

    def __init__(self, fields, mass: float):
        self.fields, self.mass = fields, mass

    @ti.func
    def add(self, own, pair, out):
        volume = self.mass * self.fields.inv_rho[pair.j]
        out.grad_c += eq.concentration_gradient(volume, pair.f, pair.r)
        out.div_r += eq.position_divergence(volume, pair.f, pair.r2)
        return out


def fluid_scheme(solver) -> list:
    """The terms of a fluid particle's pairs for this run, in the order they add."""
    s = solver
    viscosity = (MonaghanViscosity(s.fields, s.alpha, s.c0, s.h, s.support2, s.wall_viscosity)
                 if s.use_viscosity else None)
    terms = [Continuity(s.mass), Momentum(s.fields, s.mass, viscosity)]
    if s.use_diffusion:
        terms.append(DensityDiffusion(s.fields, s.integrator.diffused, s.mass, s.diffusion_coef, s.hydro_coef,
                                      s.gravity))
    if s.pair_friction:
        terms.append(s.friction.column_term(s.support2))
    if s.use_shifting:
        terms.append(ShiftingSums(s.fields, s.mass))
    return terms

