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
        if solver.use_friction:  # each fluid particle's bed, for both sides of its pairs
            self.place = solver.friction.Place.field(shape=solver.n)
        self.pair_once = solver.neighbours.pair_once
        if self.pair_once:  # what a particle's partners gave it in this pass: zero between passes
            members = dict(acc=VEC2, ddt=float)  # only what this run's terms add
            if solver.pair_friction:
                members.update(column=float, low_bits=solver.real_bits)
            if solver.boundary.wall_pressure:
                members.update(wall=VEC2)
            if solver.use_shifting:
                members.update(grad_c=VEC2, div_r=float)
            self.Shares = ti.types.struct(**members)
            self.shares = self.Shares.field(shape=solver.n)
            self._clear_shares()

    @ti.kernel
    def _clear_shares(self):
        for i in range(self.s.n):
            self.shares[i] = self._zero_shares()

    @ti.func
    def _nothing(self):
        """A pair's contribution before its terms add: zero, the lowest column distance at FAR."""
        return self.Contribution(acc=ti.Vector([0.0, 0.0]), ddt=0.0, neg_mu=0.0, column=0.0, low=FAR,
                                 wall=ti.Vector([0.0, 0.0]), grad_c=ti.Vector([0.0, 0.0]), div_r=0.0)

    @ti.func
    def _fluid_terms(self, own, pair):
        """Fluid particle i's contribution from its pair with j (any kind): its scheme's terms.
        The pair j == i contributes zero but to bed friction's column (r_ij = v_ij = 0)."""
        out = self._nothing()
        for term in ti.static(self.fluid_terms):
            out = term.add(own, pair, out)
        return out

    @ti.func
    def _wall_terms(self, own, pair):
        """Boundary particle i's contribution from its pair with j (DBC: it interacts with fluid only)."""
        out = self._nothing()
        for term in ti.static(self.wall_terms):
            out = term.add(own, pair, out)
        return out

    @ti.func
    def _accumulate(self, sums, out):
        """A pair's contribution added to a particle's sums.  The largest approach rate
        -mu_ij >= 0 and the lowest column distance are reduced as the integer maximum and minimum
        of their bits (monotonic for non-negative floats): a float maximum does not vectorise
        without the no-NaN flag Taichi leaves off."""
        s = self.s
        sums.acc += out.acc
        sums.ddt += out.ddt
        sums.mu_bits = ti.max(sums.mu_bits, ti.bit_cast(out.neg_mu, s.real_bits))
        if ti.static(s.pair_friction):
            sums.column += out.column
            sums.low_bits = ti.min(sums.low_bits, ti.bit_cast(out.low, s.real_bits))
        if ti.static(s.boundary.wall_pressure):
            sums.wall += out.wall
        if ti.static(s.use_shifting):
            sums.grad_c += out.grad_c
            sums.div_r += out.div_r
        return sums

    @ti.func
    def _fluid_pair(self, own, pair, sums):
        return self._accumulate(sums, self._fluid_terms(own, pair))

    @ti.func
    def _wall_pair(self, own, pair, sums):
        return self._accumulate(sums, self._wall_terms(own, pair))

    @ti.func
    def _own(self, i):
        """What particle i brings to its pairs (its bed: `place`, set by the pass's first loop)."""
        s, pf = self.s, self.s.fields
        bed = s.friction_nowhere()
        if ti.static(s.use_friction):
            bed = self.place[i]
        return self.Own(p=pf.pos[i], v=pf.vel[i], pr=pf.pr[i], irho=pf.inv_rho[i], diff=s.integrator.diffused[i],
                        bed=bed)

    @ti.func
    def _locate_beds(self):
        """Each fluid particle's `Place` over the friction beds, for both sides of its pairs."""
        s, pf = self.s, self.s.fields
        if ti.static(s.use_friction):
            for i in range(s.n):
                place = s.friction_nowhere()
                if pf.kind[i] == FLUID:
                    place = s.friction.locate(i, pf.pos[i])
                self.place[i] = place

    @ti.func
    def _store(self, i, fluid_i, acc_sum, ddt, wall, column, low_bits, grad_c, div_r):
        """Particle i's sums over its pairs into the solver's fields: d rho/dt (a wall's after the
        boundary model's walk), dv/dt with gravity (walls do not move), shifting's and bed
        friction's parts; returns |a|^2 for the time step."""
        s, pf = self.s, self.s.fields
        if ti.static(s.boundary.wall_pressure):
            if not fluid_i:
                ddt = s.boundary.after_walk(i, wall, ddt)
        pf.drho_dt[i] = ddt
        acc = acc_sum + s.gravity if fluid_i else ti.Vector([0.0, 0.0])
        pf.acc[i] = acc
        if ti.static(s.use_shifting):
            s.shifting.store(i, fluid_i, grad_c, div_r)
        if ti.static(s.use_friction):
            if fluid_i:
                s.friction.compute(i, pf.vel[i], pf.inv_rho[i], self.place[i], column)
                if ti.static(s.pair_friction):
                    s.friction.d_low[i] = ti.bit_cast(low_bits, float)  # for the next step
            else:
                s.friction.clear(i)
        return acc.dot(acc)

    @ti.kernel
    def forces(self, take_time_step: ti.i32) -> float:
        """Stage II: d rho/dt and dv/dt of every particle, by the pair-once pass (`pair_once`,
        the CPU's default) or the gather pass; with `take_time_step`, the step's dt from the
        pass's maxima, in the same launch (a kernel of its own cost a launch a step)."""
        self._locate_beds()
        if ti.static(self.pair_once):
            self._pair_once_pass()
        else:
            self._gather_pass()
        dt = 0.0
        if take_time_step:
            dt = self.s.time_step()
        return dt

    @ti.func
    def _gather_pass(self):
        """One neighbour walk per particle summing its side of each of its pairs, with
        branch-free pair code (every term exactly zero beyond 2h), over i's neighbour list
        (~30 candidates per fluid particle, 3.7x the row ranges on an AMD EPYC Zen 1,
        docs/results/neighbour_list) or every candidate of the 2 reach + 1 row ranges around i
        (~80; each one contiguous range of the cell-ordered particles, which LLVM vectorised on
        the AVX-512 machines: 8 f32 lanes, 3.1x the same loop unvectorised, 1.6-1.9x a pass that
        filtered the true neighbours into batches every step).  Each pair is evaluated twice,
        once from each side; a GPU's thread per particle needs no scatter."""
        s = self.s
        if ti.static(s.use_queue):  # the CPU: chunks of particles from a queue (tsph.sph.work)
            s.queue.reset()
            for _ in range(s.queue.workers):
                acc2, mu_bits = 0.0, ti.cast(0, s.real_bits)
                while True:
                    u = s.queue.claim(ti.static(particle_units(s.n)))
                    if u < 0:
                        break
                    begin, end = particle_range(u, s.n)
                    for i in range(begin, end):
                        a2, mu = self._gather(i)
                        acc2, mu_bits = ti.max(acc2, a2), ti.max(mu_bits, mu)
                self._raise_maxima(acc2, mu_bits)
        else:
            for i in range(s.n):
                acc2, mu_bits = self._gather(i)
                self._raise_maxima(acc2, mu_bits)

    @ti.func
    def _raise_maxima(self, acc2, mu_bits):
        """The time step's maxima raised to |a|^2 and the approach rate of `mu_bits`.  On 0-D
        fields in a loop's own body Taichi makes these thread-local reductions (on elements of a
        1-D field they stayed global compare-and-swap loops: ~40 % of the pass)."""
        ti.atomic_max(self.s.max_acc2[None], acc2)
        ti.atomic_max(self.s.max_mu[None], ti.bit_cast(mu_bits, float))

    @ti.func
    def _gather(self, i):
        """Particle i's walk over its candidates, its sums stored; returns (|a|^2, the bits of
        its largest approach rate)."""
        s = self.s
        pf = self.s.fields
        fluid_i = pf.kind[i] == FLUID
        own = self._own(i)
        # wall: Adami's sums; mu_bits: bits of the largest -mu_ij; column, low_bits: friction's
        # sum of the weights of i's column over the bed and the bits of its lowest distance
        sums = self._no_shares()
        if ti.static(s.neighbours.use_list):  # the neighbours within 2h + skin (tsph.sph.grid.NeighbourList)
            nl = s.neighbours.neighbour_list
            if fluid_i:
                for k in range(nl.count[i]):
                    sums = self._fluid_pair(own, self.pairs.of(own, nl.neighbour(i, k)), sums)
            else:  # a wall's list is empty unless it walks and has fluid in reach
                for k in range(nl.count[i]):
                    sums = self._wall_pair(own, self.pairs.of(own, nl.neighbour(i, k)), sums)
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
                            sums = self._fluid_pair(own, self.pairs.of(own, j), sums)
                    elif wall_active:
                        for j in range(begin, end):
                            sums = self._wall_pair(own, self.pairs.of(own, j), sums)
        acc2 = self._store(i, fluid_i, sums.acc, sums.ddt, sums.wall, sums.column, sums.low_bits, sums.grad_c,
                           sums.div_r)
        return acc2, sums.mu_bits

    @ti.func
    def _pair_once_pass(self):
        """Each pair evaluated once and both particles given their share (`terms` are
        antisymmetric or symmetric in i and j up to the partner's own values; `PairGeometry.
        mirror`), over the pairs' owners' lists (`tsph.sph.grid.NeighbourList`, "pairs").  A pair
        lies within one strip of the grid or across two beside each other, so the even strips'
        owners, each strip in its own task, touch disjoint particles (their strip and the next),
        then the odd strips' do: no two tasks add into one particle's `shares`, and each particle
        takes its shares in one order whatever the thread count (bitwise the same results).  A
        last loop stores every particle's sums and clears its shares.  The strips are uneven (the
        water fills half the flume): threads take them from a queue."""
        s, g = self.s, self.s.neighbours.grid
        for parity in ti.static(range(2)):  # the even strips, then the odd: from a queue (tsph.sph.work)
            s.queue.reset()
            for _ in range(s.queue.workers):
                mu_bits = ti.cast(0, s.real_bits)
                while True:
                    k = s.queue.claim((g.nstrips + 1 - parity) // 2)
                    if k < 0:
                        break
                    mu_bits = ti.max(mu_bits, self._strip(2 * k + parity))
                self._raise_maxima(0.0, mu_bits)
        for i in range(s.n):
            sh, t = self.shares[i], self._no_shares()  # t: the Sums the pass's members are copied into
            self.shares[i] = self._zero_shares()
            low_bits = t.low_bits
            if ti.static(s.pair_friction):
                low_bits = sh.low_bits
            t = self._add_shares(t, sh, low_bits)
            acc2 = self._store(i, s.fields.kind[i] == FLUID, t.acc, t.ddt, t.wall, t.column, t.low_bits, t.grad_c,
                               t.div_r)
            self._raise_maxima(acc2, ti.cast(0, s.real_bits))

    @ti.func
    def _strip(self, strip):
        """The pairs owned in one strip; returns the bits of their largest approach rate."""
        s, g = self.s, self.s.neighbours.grid
        mu_bits = ti.cast(0, s.real_bits)
        for row in range(g.ncy):
            begin, end = g.strip_row_range(strip, row)
            for a in range(begin, end):
                mu_bits = ti.max(mu_bits, self._owned_pairs(a))
        return mu_bits

    @ti.func
    def _zero_shares(self):
        """A particle's shares before its partners add theirs (`Shares`: this run's members)."""
        s = self.s
        z = self.Shares(acc=ti.Vector([0.0, 0.0]), ddt=0.0)
        if ti.static(s.pair_friction):
            z.column, z.low_bits = 0.0, ti.bit_cast(ti.cast(FAR, float), s.real_bits)
        if ti.static(s.boundary.wall_pressure):
            z.wall = ti.Vector([0.0, 0.0])
        if ti.static(s.use_shifting):
            z.grad_c, z.div_r = ti.Vector([0.0, 0.0]), 0.0
        return z

    @ti.func
    def _no_shares(self):
        return self.Sums(acc=ti.Vector([0.0, 0.0]), ddt=0.0, mu_bits=ti.cast(0, self.s.real_bits), column=0.0,
                         low_bits=ti.bit_cast(ti.cast(FAR, float), self.s.real_bits), wall=ti.Vector([0.0, 0.0]),
                         grad_c=ti.Vector([0.0, 0.0]), div_r=0.0)

    @ti.func
    def _owned_pairs(self, a):
        """The pairs particle a owns: its share summed here, its partner's added to `shares`;
        returns the bits of the largest approach rate of either side."""
        s, pf = self.s, self.s.fields
        nl = s.neighbours.neighbour_list
        own_a, fluid_a = self._own(a), pf.kind[a] == FLUID
        mine = self._no_shares()
        if fluid_a:
            # the pair of a with itself, as a fluid particle's list has it (bed friction counts it)
            mine = self._fluid_pair(own_a, self.pairs.between(own_a, a, own_a.p, own_a.v, True), mine)
            for k in range(nl.count[a]):
                b = nl.neighbour(a, k)
                own_b, fluid_b = self._own(b), pf.kind[b] == FLUID  # b's values read before its shares are written
                pair = self.pairs.between(own_a, b, own_b.p, own_b.v, fluid_b)
                mine = self._fluid_pair(own_a, pair, mine)
                if fluid_b:
                    mine.mu_bits = self._share(b, self._fluid_terms(own_b, self.pairs.mirror(pair, a, True)),
                                               mine.mu_bits)
                elif ti.static(s.boundary.walks_walls):
                    self._share(b, self._wall_terms(own_b, self.pairs.mirror(pair, a, True)), mine.mu_bits)
        else:  # a wall owns pairs with fluid only
            for k in range(nl.count[a]):
                b = nl.neighbour(a, k)
                own_b = self._own(b)
                pair = self.pairs.between(own_a, b, own_b.p, own_b.v, True)
                if ti.static(s.boundary.walks_walls):
                    mine = self._wall_pair(own_a, pair, mine)
                mine.mu_bits = self._share(b, self._fluid_terms(own_b, self.pairs.mirror(pair, a, False)),
                                           mine.mu_bits)
        self.shares[a] = self._add_shares(self.shares[a], mine, mine.low_bits)
        return mine.mu_bits

    @ti.func
    def _share(self, b, out, mu_bits):
        """Partner b's contribution `out` added to its shares (a plain read and write: no other
        task touches b, `_pair_once_pass`); returns mu_bits raised by its approach rate."""
        self.shares[b] = self._add_shares(self.shares[b], out, ti.bit_cast(out.low, self.s.real_bits))
        return ti.max(mu_bits, ti.bit_cast(out.neg_mu, self.s.real_bits))

    @ti.func
    def _add_shares(self, total, more, more_low_bits):
        """`total` (a Sums) with the members of `more` (a Sums or a Contribution) added that this
        run has; the lowest column distance as bits, `more_low_bits`."""
        s = self.s
        total.acc += more.acc
        total.ddt += more.ddt
        if ti.static(s.pair_friction):
            total.column += more.column
            total.low_bits = ti.min(total.low_bits, more_low_bits)
        if ti.static(s.boundary.wall_pressure):
            total.wall += more.wall
        if ti.static(s.use_shifting):
            total.grad_c += more.grad_c
            total.div_r += more.div_r
        return total

    def pair_counts(self) -> dict:
        """Per fluid particle, the mean number of candidates the force pass evaluates (list: its
        neighbours within 2h + skin; pair once: the pairs listed, each evaluated once for both
        particles; rows: the padded row ranges) and of true neighbours (r < 2h, itself
        included): the pair work that gives exact zeros is their difference."""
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
            fluid_i = pf.kind[i] == FLUID
            p_i, evaluated, near = pf.pos[i], 0, 0
            if ti.static(self.pair_once):  # each listed pair within 2h is a neighbour of its fluid sides
                nl = s.neighbours.neighbour_list
                evaluated = nl.count[i]
                near = ti.cast(fluid_i, ti.i32)  # itself
                for k in range(evaluated):
                    j = nl.neighbour(i, k)
                    r = p_i - pf.pos[j]
                    sides = ti.cast(fluid_i, ti.i32) + ti.cast(pf.kind[j] == FLUID, ti.i32)
                    near += sides * ti.cast(r.dot(r) < s.support2, ti.i32)
            elif fluid_i:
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
            ti.atomic_add(self.pair_totals[2], ti.cast(fluid_i, ti.i32))
