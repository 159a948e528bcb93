"""Stage II of the step: the force pass, one neighbour walk per particle computing d rho/dt and
dv/dt together, over each particle's neighbour list (`tsph.sph.grid.NeighbourList`) or every
candidate of the padded row ranges around it (numerics.neighbour_list = false).  What a pair
contributes is the physics terms' (`tsph.sph.terms`): the fluid's scheme, and the boundary
model's wall scheme (`tsph.sph.boundary`), composed at compile time; the pass sums their
contributions and hands the sums to the boundary model and bed friction.  `ForcePass` is one
part of `tsph.sph.solver.Solver`; it writes the solver's d rho/dt, dv/dt and the time step's
maxima."""
import taichi as ti

from .particles import EXCLUDED, FLUID
from .limits import FAR
from .terms import VEC2, PairGeometry, fluid_scheme, pair_types
from .work import particle_range, particle_units


@ti.data_oriented
class ForcePass:
    """Stage II's neighbour walk over the solver's fields with the run's terms; `forces` is the
    kernel the step calls."""

    def __init__(self, solver):
        self.s = solver
        self.Own, self.Pair, self.Contribution = pair_types(solver.friction.Place if solver.use_friction else float)
        self.Sums = ti.types.struct(acc=VEC2, ddt=float, mu_bits=solver.real_bits, column=float,
                                    low_bits=solver.real_bits, wall=VEC2, grad_c=VEC2, div_r=float)
        self.pairs = PairGeometry(solver.fields, solver.h, solver.kernel_fac, self.Pair)
        self.fluid_terms = fluid_scheme(solver)
        self.wall_terms = solver.boundary.wall_scheme() if solver.boundary.walks_walls else []
        self.pair_totals = ti.field(ti.i64, 3)  # pair_counts: candidates, neighbours, fluid particles

    @ti.func
    def _nothing(self):
        """A pair's contribution before its terms add: zero, the lowest column distance at FAR."""
        return self.Contribution(acc=ti.Vector([0.0, 0.0]), ddt=0.0, neg_mu=0.0, column=0.0, low=FAR,
                                 wall=ti.Vector([0.0, 0.0]), grad_c=ti.Vector([0.0, 0.0]), div_r=0.0)

    @ti.func
    def _fluid_pair(self, own, j, sums):
        """Fluid particle i's sums with candidate j (any kind) added: its scheme's contributions.
        The largest approach rate -mu_ij >= 0 and the lowest column distance are reduced as the
        integer maximum and minimum of their bits (monotonic for non-negative floats): a float
        maximum does not vectorise without the no-NaN flag Taichi leaves off.  The pair j == i
        contributes zero (r_ij = v_ij = 0)."""
        pair, out = self.pairs.of(own, j), self._nothing()
        for term in ti.static(self.fluid_terms):
            out = term.add(own, pair, out)
        sums.acc += out.acc
        sums.ddt += out.ddt
        sums.mu_bits = ti.max(sums.mu_bits, ti.bit_cast(out.neg_mu, self.s.real_bits))
        if ti.static(self.s.pair_friction):
            sums.column += out.column
            sums.low_bits = ti.min(sums.low_bits, ti.bit_cast(out.low, self.s.real_bits))
        if ti.static(self.s.use_shifting):
            sums.grad_c += out.grad_c
            sums.div_r += out.div_r
        return sums

    @ti.func
    def _wall_pair(self, own, j, sums):
        """Boundary particle i's sums with candidate j added (DBC: it interacts with fluid only)."""
        pair, out = self.pairs.of(own, j), self._nothing()
        for term in ti.static(self.wall_terms):
            out = term.add(own, pair, out)
        sums.ddt += out.ddt
        if ti.static(self.s.boundary.wall_pressure):
            sums.wall += out.wall
        return sums

    @ti.kernel
    def forces(self, take_time_step: ti.i32) -> float:
        """One neighbour walk per particle computing d rho/dt and dv/dt together, with
        branch-free pair code (every term exactly zero beyond 2h), over i's neighbour list
        (default: ~30 candidates per fluid particle, 3.7x the row ranges on an AMD EPYC Zen 1,
        docs/results/neighbour_list) or every candidate of the 2 reach + 1 row ranges around i
        (~80; each one contiguous range of the cell-ordered particles, which LLVM vectorised on
        the AVX-512 machines: 8 f32 lanes, 3.1x the same loop unvectorised, 1.6-1.9x a pass that
        filtered the true neighbours into batches every step)."""
        s = self.s
        if ti.static(s.use_queue):  # the CPU: chunks of particles from the work queue (tsph.sph.work)
            s.queue.reset()
            for _ in range(s.queue.workers):
                acc2, mu_bits = 0.0, ti.cast(0, s.real_bits)
                while True:
                    u = s.queue.claim(ti.static(particle_units(s.n)))
                    if u < 0:
                        break
                    begin, end = particle_range(u, s.n)
                    for i in range(begin, end):
                        a2, mu = self._walk(i)
                        acc2, mu_bits = ti.max(acc2, a2), ti.max(mu_bits, mu)
                self._raise_maxima(acc2, mu_bits)
        else:
            for i in range(s.n):
                acc2, mu_bits = self._walk(i)
                self._raise_maxima(acc2, mu_bits)
        # the time step from the maxima, in this launch (a kernel of its own cost a launch a step)
        dt = 0.0
        if take_time_step:
            dt = s.time_step()
        return dt

    @ti.func
    def _raise_maxima(self, acc2, mu_bits):
        """The time step's maxima raised to |a|^2 and the approach rate whose bits are `mu_bits`.
        On 0-D fields in a loop's own body Taichi makes these thread-local reductions (on
        elements of a 1-D field they stayed global compare-and-swap loops: ~40 % of the pass)."""
        ti.atomic_max(self.s.max_acc2[None], acc2)
        ti.atomic_max(self.s.max_mu[None], ti.bit_cast(mu_bits, float))

    @ti.func
    def _walk(self, i):
        """Particle i's walk over its candidates, its sums stored; returns |a_i|^2 and the bits
        of its largest approach rate -mu_ij."""
        s = self.s
        pf = self.s.fields
        fluid_i = pf.kind[i] == FLUID
        own = self.Own(p=pf.pos[i], v=pf.vel[i], pr=pf.pr[i], irho=pf.inv_rho[i], diff=s.integrator.diffused[i],
                       bed=s.friction_nowhere())  # bed: where i stands (friction's `Place`)
        if ti.static(s.use_friction):
            if fluid_i:
                own.bed = s.friction.locate(i, own.p)
        # wall: Adami's sums; mu_bits: bits of the largest -mu_ij; column, low_bits: friction's
        # sum of the weights of i's column over the bed and the bits of its lowest distance
        sums = self.Sums(acc=ti.Vector([0.0, 0.0]), ddt=0.0, mu_bits=ti.cast(0, s.real_bits), column=0.0,
                         low_bits=ti.bit_cast(ti.cast(FAR, float), s.real_bits), wall=ti.Vector([0.0, 0.0]),
                         grad_c=ti.Vector([0.0, 0.0]), div_r=0.0)
        if ti.static(s.neighbours.use_list):  # the neighbours within 2h + skin (tsph.sph.grid.NeighbourList)
            nl = s.neighbours.neighbour_list
            if fluid_i:
                for k in range(nl.count[i]):
                    sums = self._fluid_pair(own, nl.neighbour(i, k), sums)
            else:  # a wall's list is empty unless it walks and has fluid in reach
                for k in range(nl.count[i]):
                    sums = self._wall_pair(own, nl.neighbour(i, k), sums)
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
                            sums = self._fluid_pair(own, j, sums)
                    elif wall_active:
                        for j in range(begin, end):
                            sums = self._wall_pair(own, j, sums)
        ddt = sums.ddt
        if ti.static(s.boundary.wall_pressure):
            if not fluid_i:
                ddt = s.boundary.after_walk(i, sums.wall, ddt)
        pf.drho_dt[i] = ddt
        acc = sums.acc + s.gravity if fluid_i else ti.Vector([0.0, 0.0])  # walls do not move
        pf.acc[i] = acc
        if ti.static(s.use_shifting):
            s.shifting.store(i, fluid_i, sums.grad_c, sums.div_r)
        if ti.static(s.use_friction):
            if fluid_i:
                s.friction.compute(i, own.v, own.irho, own.bed, sums.column)
                if ti.static(s.pair_friction):
                    s.friction.d_low[i] = ti.bit_cast(sums.low_bits, float)  # for the next step
            else:
                s.friction.clear(i)
        return acc.dot(acc), sums.mu_bits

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
