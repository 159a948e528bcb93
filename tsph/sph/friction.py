"""Bed friction, the paper's contribution (docs/method.md).

Bed shear stress from the quadratic law (Kobayashi & Wurjanto 1992; Hu et al.):

    tau = 1/2 rho f |u_t| u_t,     u_t = ((v - v_bed) . t) t   (tangential, relative to the bed)

A particle column of width dp receives the force tau dp l (l = 1 in 2D), opposing u_t.  It is
shared among the fluid particles of the column near the bed, at distance d from the nearest
friction segment (exact point-to-segment distance, so corners and slopes are handled):

* stepped:  equal shares among the column's particles with d < h;
* smoothed: shares w(d/h) / sum_column w, w the Wendland C2 shape (1 - q/2)^4 (2q + 1):
  largest at the bed, decaying, zero beyond the kernel support 2h;
* column: the bed stress of the depth-averaged law, tau = 1/2 rho f |U| U with U the mean
  tangential velocity of the whole column (every fluid particle in its bin along the bed, bins of
  L / ceil(L / dp) <= dp on each segment, at any height), shared equally by all of them, as a depth-averaged
  swash model applies it (Kobayashi & Wurjanto 1992: a = -tau / (rho D)).  Stepped and smoothed
  read u from the particles they slow; with the small artificial viscosity of wave runs those
  particles shear off from the column above them, the more the finer dp is (case 2's uprush,
  0.2-0.4 m deep: u_bed / u_mean 0.60 at d/40, 0.21 at d/100, docs/results/runup_convergence),
  so the stress they read falls with dp.  The column's U does not.  Its sums are integer
  (fixed-point) atomics, so they are the same in any order: runs stay bitwise deterministic.
  Not the paper's: a third method.

The column of particle i is its fluid neighbours within dp/2 of it along the bed; summing the
weights over it in the force pass normalises the shares, so both variants hand each column
the same total force tau dp whatever the particles' spacing (the paper's argument for why both
give the same run-up).  On the initial lattice (d = (k + 1/2) dp) the shares are `weights()`.

Distances are measured from the water, not from the wall line: d above is d - d_low + dp/2,
d_low the distance of the column's lowest particle (so the lowest particle of every column is
at dp/2, as on the lattice).  Flowing water stands off the wall line by what the boundary model
makes of it (DBC: ~1.5-2 dp, beyond the stepped reach h, which then handed almost no force:
the dam-break front at t = 0.2 s moved 0.002 m for stepped against 0.030 m for smoothed at
f = 0.4); measured from the water, both variants hand a column its tau dp at any standoff, while
the column touches the bed: d_low < 2h (the wall particles' kernel reaches it).  A column above
that (a jet over the bed) has no friction.  d_low is the column minimum of the previous step
(the same neighbour walk computes it for the next; it starts at dp/2, the lattice's), so the
force pass stays one walk; a step moves a particle by a small fraction of dp.
The acceleration of one particle is tau dp s / m with m = rho0 dp^2:

    a_f = -k |u_t| u_t,   k = 1/2 (rho/rho0) f s / dp

The force pass computes a_f and the rate k |u_t|; the integrator applies a_f / (1 + k|u_t| dt),
the exact decay of du/dt = -k |u| u over a step, so friction never reverses or accelerates the
tangential flow however large f |u| dt is.  It is left out of the CFL force criterion.
"""
from dataclasses import dataclass

import numpy as np
import taichi as ti

from ..arch import host_real
from .particles import FLUID
from .kernel import alpha_d, w_numpy, wendland_w
from .state import INT, REAL, VEC, PerParticle, allocate
from .limits import FAR

NONE, STEPPED, SMOOTHED, COLUMN = 0, 1, 2, 3
METHOD_IDS = {"none": NONE, "stepped": STEPPED, "smoothed": SMOOTHED, "column": COLUMN}
FIXED_POINT = 2.0**20  # column sums of u_t [m/s] as integers: 1e-6 m/s, far from the i64 range


def _layers(limit: float, dp: float) -> np.ndarray:
    """Distances (k + 1/2) dp of the lattice layers closer to the bed than `limit`."""
    k = np.arange(int(np.ceil(limit / dp)) + 1)
    d = (k + 0.5) * dp
    return d[d < limit]


def shape(q) -> np.ndarray:
    """Wendland C2 shape (1 - q/2)^4 (2q + 1) of the smoothed distribution, zero for q >= 2."""
    return w_numpy(q, 1.0) / alpha_d(1.0)


def stepped_share(h: float, dp: float) -> float:
    return 1.0 / max(len(_layers(h, dp)), 1)


def smoothed_norm(h: float, dp: float) -> float:
    return float(np.sum(shape(_layers(2.0 * h, dp) / h)))


def weights(d, h: float, dp: float, method: str) -> np.ndarray:
    """The share s(d) of a column's friction force taken by a particle at distance d, for a
    column of particles on the lattice layers d = (k + 1/2) dp."""
    d = np.asarray(d, dtype=float)
    if method == "stepped":
        return np.where(d < h, stepped_share(h, dp), 0.0)
    if method == "smoothed":
        return shape(d / h) / smoothed_norm(h, dp)
    return np.zeros_like(d)


@dataclass
class FrictionBeds:
    """The straight segments of all walls with friction.  A wall with method none or f = 0 is
    frictionless and left out, so it costs nothing and cannot shadow a nearby bed that has
    friction (only the nearest friction segment acts on a particle)."""
    a: np.ndarray  # (S, 2) segment starts
    b: np.ndarray  # (S, 2) segment ends
    f: np.ndarray  # (S,) friction coefficient
    method: np.ndarray  # (S,) STEPPED or SMOOTHED
    velocity: np.ndarray  # (S, 2) bed velocity (fixed walls: zero)

    @property
    def n(self) -> int:
        return len(self.f)

    @classmethod
    def from_case(cls, case) -> "FrictionBeds":
        a, b, f, method = [], [], [], []
        for wall in case.geometry.walls:
            name, coef = case.wall_friction(wall)
            if name == "none" or coef == 0.0:
                continue
            pts = np.asarray(wall.points, dtype=float)
            a.extend(pts[:-1])
            b.extend(pts[1:])
            f.extend([coef] * (len(pts) - 1))
            method.extend([METHOD_IDS[name]] * (len(pts) - 1))
        s = len(f)
        return cls(np.array(a, float).reshape(s, 2), np.array(b, float).reshape(s, 2), np.array(f, float),
                   np.array(method, np.int32), np.zeros((s, 2)))


@ti.func
def no_friction():
    """Where a particle stands when no wall has friction: nowhere (compiled out)."""
    return 0.0


@ti.data_oriented
class ColumnWeights:
    """The force pass's friction term (stepped, smoothed; a `tsph.sph.terms` term): the weight
    of fluid neighbour j in the column of fluid particle i over its bed (`FrictionField.
    column_weight`), summed into `column`, and j's distance from the bed, its minimum into `low`
    (FAR outside the column or beyond the support)."""
    reads = ()
    adds = ("column", "low")

    def __init__(self, friction, support2: float):
        self.friction, self.support2 = friction, support2

    @ti.func
    def add(self, own, pair, out):
        w, d_j = self.friction.column_weight(own.bed, -pair.r)
        member = pair.fluid and pair.r2 < self.support2
        out.column = ti.select(member, w, 0.0)
        out.low = ti.select(member, d_j, FAR)
        return out


@ti.data_oriented
class FrictionField:
    """Friction segments on the device and the per-particle friction acceleration and rate."""

    def __init__(self, beds: FrictionBeds, n: int, h: float, dp: float, rho0: float):
        self.n_seg = beds.n
        self.h, self.dp, self.rho0 = h, dp, rho0
        self.seg_a, self.seg_b = ti.Vector.field(2, float, beds.n), ti.Vector.field(2, float, beds.n)
        self.seg_vel = ti.Vector.field(2, float, beds.n)
        self.seg_f, self.seg_method = ti.field(float, beds.n), ti.field(ti.i32, beds.n)
        real = host_real()
        self.seg_a.from_numpy(beds.a.astype(real))
        self.seg_b.from_numpy(beds.b.astype(real))
        self.seg_vel.from_numpy(beds.velocity.astype(real))
        self.seg_f.from_numpy(beds.f.astype(real))
        self.seg_method.from_numpy(beds.method)
        self.use_column = bool(np.any(beds.method == COLUMN))
        self.pair_terms = bool(np.any((beds.method == STEPPED) | (beds.method == SMOOTHED)))  # column weights, d_low
        recomputed = {"moved": False, "saved": False}
        self._slots = allocate(self, n, [
            PerParticle("acc", VEC, "friction: a_f = -k |u_t| u_t [m/s^2]", name="friction_acc", **recomputed),
            PerParticle("rate", REAL, "friction: k |u_t| [1/s]", name="friction_rate", **recomputed),
            # state carried from step to step (it moves with the particle)
            PerParticle("d_low", REAL, "distance of the lowest particle of the particle's column from the bed, "
                                       "from the last force pass [m]", name="friction_d_low"),
            *([PerParticle("bin_of", INT, "column friction: the particle's bin (-1: none), this step",
                          name="friction_bin", **recomputed)]
              if self.use_column else [])])
        self.d_low.fill(0.5 * dp)
        self.contact = 2.0 * h  # a column touches the bed while its lowest particle is closer
        # where a fluid particle stands relative to the beds (`locate`), for its pairs' column sums
        self.Place = ti.types.struct(above=float, tangent=ti.types.vector(2, float), method=ti.i32,
                                     segment=ti.i32, distance=float)
        # column friction: bins along each segment, L / ceil(L / dp) <= dp wide (a column hands
        # them tau dp: case 2's beach, 905 bins, 0.06 % more than tau per metre), their velocity
        # sums and counts
        if self.use_column:
            length = np.linalg.norm(beds.b - beds.a, axis=1)
            nbins = np.maximum(np.ceil(length / dp - 1e-9), 1).astype(np.int32)
            self.seg_bins, self.seg_first = ti.field(ti.i32, beds.n), ti.field(ti.i32, beds.n)
            self.seg_bins.from_numpy(nbins)
            self.seg_first.from_numpy(np.concatenate([[0], np.cumsum(nbins)[:-1]]).astype(np.int32))
            total = int(nbins.sum())
            self.bin_sum, self.bin_count = ti.field(ti.i64, total), ti.field(ti.i32, total)
            self.bin_low = ti.field(ti.i64, total)  # the bin's lowest distance from the bed, fixed-point

    def slots(self) -> list:
        """Friction's part of the particle state (tsph.sph.state)."""
        return self._slots

    def column_term(self, support2: float) -> ColumnWeights:
        """The term the force pass adds to a fluid particle's pairs (`pair_terms` only)."""
        return ColumnWeights(self, support2)

    @ti.func
    def nearest(self, p):
        """Nearest friction segment to p: (distance, unit tangent, segment index, where along it
        the nearest point lies as a fraction of its length, in [0, 1])."""
        best_d2 = FAR
        best_t = ti.Vector([1.0, 0.0])
        best_s = 0
        best_u = 0.0
        for s in range(self.n_seg):
            a = self.seg_a[s]
            ab = self.seg_b[s] - a
            u = ti.min(ti.max((p - a).dot(ab) / ab.dot(ab), 0.0), 1.0)
            r = p - (a + u * ab)
            d2 = r.dot(r)
            if d2 < best_d2:
                best_d2, best_t, best_s, best_u = d2, ab.normalized(), s, u
        return ti.sqrt(best_d2), best_t, best_s, best_u

    @ti.func
    def weight(self, method, d):
        """Unnormalised weight of a particle at distance d from a bed of `method`: stepped 1
        for d < h, smoothed the Wendland shape (zero beyond 2h)."""
        # selects, not branches: the force pass's vectorised pair loop calls this for every candidate
        smoothed = ti.select(method == SMOOTHED, wendland_w(d / self.h, 1.0), 0.0)
        w = ti.select(method == STEPPED, ti.select(d < self.h, 1.0, 0.0), smoothed)
        if ti.static(self.use_column):
            w = ti.select(method == COLUMN, 1.0, w)  # the whole column, at any height
        return w

    @ti.func
    def nowhere(self):
        """The `Place` of a particle no bed acts on (a wall particle's)."""
        return self.Place(above=0.0, tangent=ti.Vector([1.0, 0.0]), method=NONE, segment=0, distance=0.0)

    @ti.func
    def locate(self, i, p):
        """Where fluid particle i at p stands relative to the friction beds (a `Place`): its
        distance from the water's bottom d - d_low + dp/2 (`above`), the nearest bed's unit
        tangent, method and segment, and its distance d from that bed; method NONE when no bed
        is within reach or its column does not touch the bed."""
        d, t, s, _ = self.nearest(p)
        method = self.seg_method[s]
        d_low = self.d_low[i]
        above = d - d_low + 0.5 * self.dp
        lifted = d_low >= self.contact
        if ti.static(self.use_column):  # a column's contact is its bin's (`bin_particle`)
            lifted = lifted and method != COLUMN
        if self.weight(method, above) <= 0.0 or lifted:
            method = NONE
        return self.Place(above=above, tangent=t, method=method, segment=s, distance=d)

    @ti.func
    def column_weight(self, bed, r_ji):
        """Weight of fluid neighbour j (at r_j = r_i + r_ji) in the column of particle i at `bed`
        (its `Place`), and j's distance from the bed (FAR outside the column): j counts when it
        lies within dp/2 of i along the bed; its distance is d_i + r_ji . n (n the bed normal
        into the fluid: exact for a straight bed)."""
        t = bed.tangent
        up = r_ji.dot(ti.Vector([-t[1], t[0]]))
        w = self.weight(bed.method, bed.above + up)
        inside = ti.abs(r_ji.dot(t)) < 0.5 * self.dp
        return ti.select(inside, w, 0.0), ti.select(inside, ti.max(bed.distance + up, 0.0), FAR)

    @ti.func
    def compute(self, i, v, inv_rho, bed, column):
        """Friction acceleration and rate of fluid particle i (velocity v) at `bed` (its `Place`);
        `column` is the sum of the weights of the particles in its column, itself included."""
        method = bed.method
        if method == NONE:
            self.clear(i)
        else:
            d, s = bed.above, bed.segment
            tangent = bed.tangent
            share = 0.0
            if ti.static(self.pair_terms):  # stepped, smoothed: i's weight over its column's
                share = self.weight(method, d) / column
            ut = (v - self.seg_vel[s]).dot(tangent)
            if ti.static(self.use_column):
                if method == COLUMN:  # the column's mean velocity, an equal share each
                    b = self.bin_of[i]
                    count = ti.max(self.bin_count[b], 1)
                    ut = ti.cast(self.bin_sum[b], float) / (FIXED_POINT * count)
                    share = 1.0 / count
                    if ti.cast(self.bin_low[b], float) >= self.contact * FIXED_POINT:
                        share = 0.0  # the column does not touch the bed (a jet over it)
            k = 0.5 * self.seg_f[s] * share / (self.dp * self.rho0 * inv_rho)  # (rho/rho0) f s / (2 dp)
            rate = k * ti.abs(ut)
            self.acc[i] = -rate * ut * tangent
            self.rate[i] = rate

    @ti.kernel
    def clear_bins(self):
        for b in self.bin_sum:
            self.bin_sum[b] = 0
            self.bin_count[b] = 0
            self.bin_low[b] = ti.i64(1 << 62)

    @ti.kernel
    def bin_columns(self, pos: ti.template(), vel: ti.template(), kind: ti.template()):
        for i in range(pos.shape[0]):
            self.bin_particle(i, pos[i], vel[i], kind[i])

    @ti.func
    def bin_particle(self, i, p, v, kind):
        """Column friction, before the force pass (after `clear_bins`): a fluid particle whose
        nearest friction segment has method column, at any height, adds its tangential velocity
        to its bin along that segment, and its distance to the bin's lowest."""
        self.bin_of[i] = -1
        if kind == FLUID:
            d, t, s, u = self.nearest(p)
            if self.seg_method[s] == COLUMN:
                k = ti.min(ti.cast(u * self.seg_bins[s], ti.i32), self.seg_bins[s] - 1)
                b = self.seg_first[s] + k
                self.bin_of[i] = b
                ut = (v - self.seg_vel[s]).dot(t)
                ti.atomic_add(self.bin_sum[b], ti.cast(ti.round(ut * FIXED_POINT), ti.i64))
                ti.atomic_add(self.bin_count[b], 1)
                ti.atomic_min(self.bin_low[b], ti.cast(d * FIXED_POINT, ti.i64))

    @ti.func
    def clear(self, i):
        self.acc[i] = ti.Vector([0.0, 0.0])
        self.rate[i] = 0.0

    @ti.func
    def applied(self, i, step):
        """a_f / (1 + k |u_t| step): the exact quadratic decay over a velocity step `step`."""
        return self.acc[i] / (1.0 + self.rate[i] * step)
