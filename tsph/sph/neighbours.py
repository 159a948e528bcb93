"""Stage I of the step: who is near whom.  `Neighbours` holds the neighbour grid
(`tsph.sph.grid.NeighbourGrid`) and its named relations - `neighbour_list`: each particle's
neighbours within 2h + skin (the fluid's, or every particle's where the walls walk their own
sums), `ghost_list`: the fluid around each mDBC ghost node - and decides when to rebuild them.

Grid reuse (a Verlet skin on the cells): the cells are (2h + skin) / reach wide and bin the
positions at the last build; the grid is rebuilt once a particle has moved REBUILD_AT * skin
since (two particles then approached by at most 2 REBUILD_AT skin < skin, which the enlarged
cells cover), or one was excluded since (it must leave its cell).  A rebuild gathers every moved
field of the particle state into cell order and derives P/rho^2 and 1/rho.
"""
import taichi as ti

from ..arch import CPU_ARCHS, current_arch
from ..errors import BlowUp
from .particles import EXCLUDED
from .grid import NeighbourGrid, NeighbourList
from .state import like

# The CPU pair loops run over row ranges padded to a multiple of this many candidates: on a
# disordered state (run-up case 1 at t = 30 s) the force pass took 1.5-1.8x its time on the
# starting lattice, likely from the varying trip counts of the vectorised loop and its scalar
# remainder (mispredicted exits: inferred, not counted); padded, the trip counts are regular
ROW_PAD = 16
REBUILD_AT = 0.45  # grid reuse: rebuild once a particle moved this fraction of the skin


@ti.data_oriented
class Neighbours:
    def __init__(self, fields, particles, reach: float, skin: float, dp: float, cells_per_support: int,
                 use_list: bool, boundary, moved: list, derive, queue=None):
        """`fields`: the particles' ParticleFields; `particles`: the host particles (domain,
        fluid count); `moved`: the state's fields the reorder gathers; `derive(i)`: the solver's
        P/rho^2 and 1/rho of particle i; `queue`: the CPU's work queue for the list builds
        (`tsph.sph.work`; None on a GPU)."""
        self.fields, self.n, self.skin = fields, particles.n, skin
        self.derive = derive
        self._moved = moved
        self._moved_tmp = [like(f, self.n) for f in moved]
        self.grid = NeighbourGrid(self.n, particles.domain_lo, particles.domain_hi, reach, cells_per_support,
                                  fields.pos_built, fields.pid, fields.kind)
        self.use_list = use_list
        self.neighbour_list = self.ghost_list = None
        if use_list:
            self.neighbour_list = NeighbourList(self.grid, self.n, reach, dp,
                                                "particles" if boundary.walks_walls else "fluid", queue=queue)
            if boundary.ghost_nodes:
                self.ghost_list = NeighbourList(self.grid, self.n, reach, dp, "ghosts", boundary.ghost,
                                                rows=self.n - particles.n_fluid, queue=queue)  # a row per wall particle
        self.row_pad = ROW_PAD if current_arch() in CPU_ARCHS else 1
        self.rebuild_limit2 = (REBUILD_AT * skin) ** 2
        self.moved2, self.n_excluded = ti.field(float, ()), ti.field(ti.i32, ())
        self.rebuilds = 0
        self.built = False  # False at the start and after a restored state: build before the first step
        self._stale_now = True  # what the last `track` of every particle decided (`tracked`)

    @ti.kernel
    def _reorder(self):
        """Gather all particle data into cell order (two passes: into the buffers, back)."""
        for j in range(self.n):
            i = self.grid.order[j]
            for k in ti.static(range(len(self._moved))):
                self._moved_tmp[k][j] = self._moved[k][i]
        for j in range(self.n):
            for k in ti.static(range(len(self._moved))):
                self._moved[k][j] = self._moved_tmp[k][j]
            self.derive(j)

    @ti.func
    def reset_track(self):
        if ti.static(self.skin > 0):
            self.moved2[None] = 0.0
            self.n_excluded[None] = 0

    @ti.func
    def track(self, i):
        """Grid reuse, at the end of the update of particle i: P/rho^2 and 1/rho for the next
        force pass (the reorder derives them on a rebuild), and what decides the rebuild."""
        if ti.static(self.skin > 0):
            self.derive(i)
            if self.fields.kind[i] == EXCLUDED:
                ti.atomic_add(self.n_excluded[None], 1)
            else:
                d = self.fields.pos[i] - self.fields.pos_built[i]
                ti.atomic_max(self.moved2[None], d.dot(d))

    @ti.func
    def drift(self):
        """The farthest any particle has moved since the build (after an update's `track`)."""
        return ti.sqrt(self.moved2[None])

    @ti.kernel
    def _derive_and_track(self) -> ti.i32:
        """`track` of every particle without an update (the first step, a restored state);
        returns `stale()`."""
        self.reset_track()
        for i in range(self.n):
            self.track(i)
        return self.stale()

    @ti.func
    def stale(self):
        """1 when the grid must be rebuilt (the module's rule), after every particle's `track`:
        the integrator's update returns it (`tracked`), which saves the step a launch."""
        in_bucket = self.grid.cell_start[self.grid.nbuckets] - self.grid.cell_start[self.grid.ncells]
        return ti.select(self.moved2[None] > self.rebuild_limit2 or self.n_excluded[None] != in_bucket, 1, 0)

    def tracked(self, stale: int) -> None:
        """The integrator's update has tracked every particle: `stale` is its `stale()`."""
        self._stale_now = bool(stale)

    def update(self):
        """Stage I: rebuild the grid and reorder the particles when needed (always without a
        skin), else only re-derive P/rho^2 and 1/rho."""
        if self.skin > 0:
            if not self.built:  # the start, or a restored state: the grid of its last build
                self._build()
                self.tracked(self._derive_and_track())
                self.built = True
            if not self._stale_now:
                return
            self.fields.pos_built.copy_from(self.fields.pos)
        self._build()
        self.rebuilds += 1

    def _build(self):
        """Bin, reorder, and list each particle's neighbours (numerics.neighbour_list)."""
        self.grid.build()
        self._reorder()
        for nl in (self.neighbour_list, self.ghost_list):
            if nl is not None:
                largest = nl.build()
                if largest:
                    raise BlowUp(f"a particle has {largest} others within 2h + skin, more than the neighbour list's "
                                 f"{nl.capacity} (twice the lattice's): the particles have clumped")
