"""Stage II of the step: the force pass, one fused neighbour walk per particle computing d rho/dt
and dv/dt together (with the wall particles' continuity or Adami sums and the bed friction's
column weights), over each particle's neighbour list (`tsph.sph.grid.NeighbourList`) or every
candidate of the padded row ranges around it (numerics.neighbour_list = false).  `ForcePass`
is one part of `tsph.sph.solver.Solver`; it reads the solver's fields and writes its d rho/dt,
dv/dt and the time step's maxima."""
import taichi as ti

from .particles import EXCLUDED, FLUID
from . import equations as eq
from .kernel import wendland_f, wendland_w
from .limits import FAR


@ti.data_oriented
class ForcePass:
    """Stage II's neighbour walk over the solver's fields, with its boundary model, friction
    and integrator (the density it diffuses); `forces` is the kernel the step calls."""

    def __init__(self, solver):
        self.s = solver
        self.pair_totals = ti.field(ti.i64, 3)  # pair_counts: candidates, neighbours, fluid particles

    @ti.func
    def _fluid_pair(self, j, p_i, v_i, diff_i, pr_i, irho_i, bed_i):
        """Fluid particle i and candidate j of any kind, without a branch (so the pair loop
        vectorises): (dv/dt, d rho/dt, -mu_ij, friction column weight of j and its distance
        from the bed, FAR outside i's column).  Beyond the
        support (r >= 2h) F_ij = 0 makes every term exactly zero; -mu_ij and the column weight
        are masked to it.  The pair j == i contributes zero (r_ij = v_ij = 0)."""
        s = self.s
        pf = self.s.fields
        r_ij = p_i - pf.pos[j]
        r2 = r_ij.dot(r_ij)
        f_ij = wendland_f(ti.sqrt(r2) * s.inv_h, s.kernel_fac)
        v_ij = v_i - pf.vel[j]
        fluid_j = pf.kind[j] == FLUID
        ddt = eq.continuity(s.mass, f_ij, v_ij, r_ij)
        visc = 0.0
        neg_mu = 0.0
        if ti.static(s.use_viscosity):
            mu = eq.monaghan_mu(s.h, v_ij.dot(r_ij), r2, s.eta2)
            neg_mu = ti.select(r2 < s.support2, -mu, 0.0)
            visc = eq.artificial_viscosity(s.alpha, s.c0, mu, 0.5 * (irho_i + pf.inv_rho[j]))
            if ti.static(not s.wall_viscosity):  # mu still bounds the time step
                visc = ti.select(fluid_j, visc, 0.0)
        acc = eq.momentum(s.mass, pr_i, pf.pr[j], visc, f_ij, r_ij)
        if ti.static(s.use_diffusion):  # fluid-fluid only (Fourtakas et al. 2019)
            ddt += ti.select(fluid_j, eq.density_diffusion(
                s.diffusion_coef, diff_i, s.integrator.diffused[j], s.hydro_coef * s.gravity.dot(r_ij),
                f_ij, s.mass * pf.inv_rho[j]), 0.0)
        column = 0.0
        low = FAR
        if ti.static(s.pair_friction):
            w, d_j = s.friction.column_weight(bed_i, -r_ij)
            member = fluid_j and r2 < s.support2
            column = ti.select(member, w, 0.0)
            low = ti.select(member, d_j, FAR)
        return acc, ddt, neg_mu, column, low

    @ti.func
    def _add_fluid_pair(self, j, p_i, v_i, diff_i, pr_i, irho_i, bed, acc, ddt, mu_bits, column, low_bits):
        """Fluid particle i's sums with candidate j added (the same for the list and the row ranges)."""
        s = self.s
        a, d, m, c, low = self._fluid_pair(j, p_i, v_i, diff_i, pr_i, irho_i, bed)
        acc += a
        ddt += d
        mu_bits = ti.max(mu_bits, ti.bit_cast(m, s.real_bits))
        if ti.static(s.pair_friction):  # a minimum of non-negative floats, as mu's maximum
            column += c
            low_bits = ti.min(low_bits, ti.bit_cast(low, s.real_bits))
        return acc, ddt, mu_bits, column, low_bits

    @ti.func
    def _wall_pair(self, j, p_i, v_i):
        """Boundary particle i (DBC: it interacts with fluid only) and candidate j, without a
        branch: (d rho/dt, (W_ij, Adami pressure term)), zero beyond the support."""
        s = self.s
        pf = self.s.fields
        r_ij = p_i - pf.pos[j]
        r2 = r_ij.dot(r_ij)
        q = ti.sqrt(r2) * s.inv_h
        fluid_j = pf.kind[j] == FLUID
        ddt = ti.select(fluid_j, eq.continuity(s.mass, wendland_f(q, s.kernel_fac), v_i - pf.vel[j], r_ij), 0.0)
        wall = ti.Vector([0.0, 0.0])
        if ti.static(s.boundary.wall_pressure):
            w_ij = ti.select(fluid_j, wendland_w(q, s.kernel_ad), 0.0)
            rho_j = 1.0 / pf.inv_rho[j]
            wall = ti.Vector([w_ij, eq.wall_pressure_term(pf.pr[j] * rho_j * rho_j, rho_j, s.gravity, r_ij, w_ij)])
        return ddt, wall

    @ti.kernel
    def forces(self):
        """One neighbour walk per particle computing d rho/dt and dv/dt together, with
        branch-free pair code (every term exactly zero beyond 2h), over i's neighbour list
        (default: ~30 candidates per fluid particle, 3.7x the row ranges on an AMD EPYC Zen 1,
        docs/results/neighbour_list) or every candidate of the 2 reach + 1 row ranges around i
        (~80; each one contiguous range of the cell-ordered particles, which LLVM vectorised on
        the AVX-512 machines: 8 f32 lanes, 3.1x the same loop unvectorised, 1.6-1.9x a pass that
        filtered the true neighbours into batches every step).  The largest approach rate
        -mu_ij >= 0 is reduced as the integer maximum of its bits (monotonic for non-negative
        floats): a float maximum does not vectorise without the no-NaN flag Taichi leaves off."""
        s = self.s
        pf = self.s.fields
        for i in range(s.n):
            p_i, v_i, pr_i, irho_i = pf.pos[i], pf.vel[i], pf.pr[i], pf.inv_rho[i]
            diff_i = s.integrator.diffused[i]
            fluid_i = pf.kind[i] == FLUID
            acc = ti.Vector([0.0, 0.0])
            ddt = 0.0
            mu_bits = ti.cast(0, s.real_bits)  # bits of the largest -mu_ij (approach rate)
            column = 0.0  # friction: sum of the weights of i's column over the bed
            low_bits = ti.bit_cast(ti.cast(FAR, float), s.real_bits)  # ... bits of its lowest distance
            wall = ti.Vector([0.0, 0.0])  # Adami: sum W, sum (P + rho g.r) W over the fluid
            bed = s.friction_nowhere()  # friction: where i stands (a `FrictionField.Place`)
            if ti.static(s.use_friction):
                if fluid_i:
                    bed = s.friction.locate(i, p_i)
            if ti.static(s.neighbours.use_list):  # the neighbours within 2h + skin (tsph.sph.grid.NeighbourList)
                nl = s.neighbours.neighbour_list
                if fluid_i:
                    for k in range(nl.count[i]):
                        acc, ddt, mu_bits, column, low_bits = self._add_fluid_pair(
                            nl.neighbour(i, k), p_i, v_i, diff_i, pr_i, irho_i, bed, acc, ddt, mu_bits, column, low_bits)
                else:  # a wall's list is empty unless it walks and has fluid in reach
                    for k in range(nl.count[i]):
                        d, w = self._wall_pair(nl.neighbour(i, k), p_i, v_i)
                        ddt += d
                        wall += w
            else:
                cc = s.neighbours.grid.cell_coords(pf.pos_built[i])  # the cell i was binned into
                # a boundary particle with no fluid in reach has nothing to compute (DBC), nor has
                # an excluded particle; mDBC walls take their density from their ghost nodes
                wall_active = False
                if ti.static(s.boundary.walks_walls):
                    wall_active = not fluid_i and pf.kind[i] != EXCLUDED and s.neighbours.grid.fluid_near(cc)
                for dy in ti.static(range(-s.neighbours.grid.reach, s.neighbours.grid.reach + 1)):
                    row = cc[1] + dy
                    if 0 <= row < s.neighbours.grid.ncy:
                        begin, end = s.neighbours.grid.padded_row_range(cc[0], row, s.neighbours.row_pad)
                        if fluid_i:
                            for j in range(begin, end):
                                acc, ddt, mu_bits, column, low_bits = self._add_fluid_pair(
                                    j, p_i, v_i, diff_i, pr_i, irho_i, bed, acc, ddt, mu_bits, column, low_bits)
                        elif wall_active:
                            for j in range(begin, end):
                                d, w = self._wall_pair(j, p_i, v_i)
                                ddt += d
                                wall += w
            if ti.static(s.boundary.wall_pressure):
                if not fluid_i:
                    ddt = s.boundary.after_walk(i, wall, ddt)
            pf.drho_dt[i] = ddt
            acc = acc + s.gravity if fluid_i else ti.Vector([0.0, 0.0])  # walls do not move
            pf.acc[i] = acc
            if ti.static(s.use_friction):
                if fluid_i:
                    s.friction.compute(i, v_i, irho_i, bed, column)
                    if ti.static(s.pair_friction):
                        s.friction.d_low[i] = ti.bit_cast(low_bits, float)  # for the next step
                else:
                    s.friction.clear(i)
            # on 0-D fields Taichi turns these into thread-local reductions (on elements of a
            # 1-D field they stayed global compare-and-swap loops: ~40 % of this pass)
            ti.atomic_max(s.max_acc2[None], acc.dot(acc))
            ti.atomic_max(s.max_mu[None], ti.bit_cast(mu_bits, float))

    def pair_counts(self) -> dict:
        """Per fluid particle, the mean number of candidates the force pass evaluates (list: its
        neighbours within 2h + skin; rows: the padded row ranges) and of true neighbours (r < 2h,
        itself included): the pair work that gives exact zeros is their difference."""
        self._count_pairs()
        fluid = max(int(self.pair_totals[2]), 1)
        return {"candidates": self.pair_totals[0] / fluid, "neighbours": self.pair_totals[1] / fluid}

    @ti.kernel
    def _count_pairs(self):
        s = self.s
        pf = self.s.fields
        for k in ti.static(range(3)):
            self.pair_totals[k] = 0
        for i in range(s.n):
            if pf.kind[i] == FLUID:
                p_i, evaluated, near = pf.pos[i], 0, 0
                if ti.static(s.neighbours.use_list):
                    evaluated = s.neighbours.neighbour_list.count[i]
                    for k in range(evaluated):
                        r = p_i - pf.pos[s.neighbours.neighbour_list.neighbour(i, k)]
                        near += ti.cast(r.dot(r) < s.support2, ti.i32)
                else:
                    cc = s.neighbours.grid.cell_coords(pf.pos_built[i])
                    for dy in ti.static(range(-s.neighbours.grid.reach, s.neighbours.grid.reach + 1)):
                        row = cc[1] + dy
                        if 0 <= row < s.neighbours.grid.ncy:
                            begin, end = s.neighbours.grid.padded_row_range(cc[0], row, s.neighbours.row_pad)
                            evaluated += end - begin
                            for j in range(begin, end):
                                r = p_i - pf.pos[j]
                                near += ti.cast(r.dot(r) < s.support2, ti.i32)
                ti.atomic_add(self.pair_totals[0], evaluated)
                ti.atomic_add(self.pair_totals[1], near)
                ti.atomic_add(self.pair_totals[2], 1)
