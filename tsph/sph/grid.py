"""Neighbour search: a uniform grid of square cells of width R / `reach` (the search radius
R = 2h + skin spans `reach` cells), scanned over the (2 reach + 1)^2 cells around a
particle's own.  The solver bins the particles' positions at the last build (its skin lets
the grid serve until a particle has moved a fraction of the skin).

`build()` is one kernel launch of five passes:
  1-2. bin every particle into its cell and count (integer atomics: exact);
  3. exclusive prefix scan of the counts -> `cell_start` (a portable blocked scan:
     blocks in parallel, block sums serially, block offsets in parallel);
  4. scatter particle indices into their cell's slots (the counts, re-zeroed, serve as atomic
     cursors: racy order);
  5. sort each cell's slots by persistent particle id, so the order, and with it every float
     sum in the force pass, is the same for any run and thread count (bitwise determinism),
     and flag the cells that hold fluid (boundary particles far from fluid skip the force pass);
  6. (done by the solver) gather particle data into the new order.

Particles taken out of the simulation (kind EXCLUDED: they left the domain or the density
band) go to one extra bucket after the last cell: they sit at the end of the order, where no
cell's row range reaches them, in racy order (no physics reads them; outputs are in id order).

Cells are numbered row-major (c = cy * ncx + cx), so after reordering the 2 reach + 1
x-adjacent cells of a row form one contiguous index range: `row_range` returns it.  With the
search radius R = 2h + skin, cells of R/2 (reach 2) scan 6.25 R^2 of candidates for the
pi R^2 of the disc, cells of R (reach 1) 9 R^2: about 30 % fewer distance tests.
"""
import math

import taichi as ti

from .particles import EXCLUDED, FLUID, list_capacity
from .work import each_particle

SCAN_BLOCK = 512


@ti.data_oriented
class NeighbourGrid:
    def __init__(self, n: int, lo: tuple[float, float], hi: tuple[float, float], support: float, reach: int,
                 pos, pid, kind):
        self.n = n
        self.reach = reach
        self.cell = float(support) / reach
        self.inv_cell = 1.0 / self.cell
        self.lo = ti.Vector([float(lo[0]), float(lo[1])])
        self.ncx = max(1, math.ceil((hi[0] - lo[0]) / self.cell))
        self.ncy = max(1, math.ceil((hi[1] - lo[1]) / self.cell))
        self.ncells = self.ncx * self.ncy
        self.nbuckets = self.ncells + 1  # the cells, then the excluded particles
        self.nblocks = (self.nbuckets + SCAN_BLOCK - 1) // SCAN_BLOCK
        self.pos, self.pid, self.kind = pos, pid, kind
        self.count = ti.field(ti.i32, self.nbuckets)
        self.cell_start = ti.field(ti.i32, self.nbuckets + 1)
        self.block_sum = ti.field(ti.i32, self.nblocks)
        self.order = ti.field(ti.i32, n)  # order[new index] = old index
        self.has_fluid = ti.field(ti.i32, self.nbuckets)  # 1 where a cell holds a fluid particle

    @ti.func
    def cell_coords(self, p):
        """Integer cell of position p, clamped into the grid (a fluid particle that left the
        domain is excluded by the solver's update, before the next build)."""
        c = ti.cast(ti.floor((p - self.lo) * self.inv_cell), ti.i32)
        return ti.Vector([ti.min(ti.max(c[0], 0), self.ncx - 1), ti.min(ti.max(c[1], 0), self.ncy - 1)])

    @ti.func
    def bucket(self, i):
        """The cell of particle i, or the excluded particles' bucket after the last cell."""
        cc = self.cell_coords(self.pos[i])
        return ti.select(self.kind[i] == EXCLUDED, self.ncells, cc[1] * self.ncx + cc[0])

    @ti.func
    def row_range(self, cx, row):
        """Index range [begin, end) of cells cx-reach..cx+reach of grid row `row` (clamped)."""
        base = row * self.ncx
        return (self.cell_start[base + ti.max(cx - self.reach, 0)],
                self.cell_start[base + ti.min(cx + self.reach, self.ncx - 1) + 1])

    @ti.func
    def columns_range(self, row, x_lo, x_hi):
        """Index range [begin, end) of grid row `row`'s cells that overlap x_lo <= x <= x_hi,
        one more cell on each side for the floats' rounding (clamped)."""
        lo = self.cell_coords(ti.Vector([x_lo, self.lo[1]]))[0]
        hi = self.cell_coords(ti.Vector([x_hi, self.lo[1]]))[0]
        base = row * self.ncx
        return self.cell_start[base + ti.max(lo - 1, 0)], self.cell_start[base + ti.min(hi + 1, self.ncx - 1) + 1]

    @ti.func
    def padded_row_range(self, cx, row, pad: ti.template()):
        """`row_range` lengthened to a multiple of `pad` (where the grid row holds that many)
        with particles of the same grid row's other cells.  Those were binned more than
        R = 2h + skin (reach cells) from any point of cell cx, and the drift the grid allows
        (under half the skin each) keeps them beyond 2h, so a pair loop whose every term
        vanishes beyond 2h sums the same, while its vectorised loop runs regular trip counts and
        no scalar remainder."""
        begin, end = self.row_range(cx, row)
        if ti.static(pad > 1):
            first, last = self.cell_start[row * self.ncx], self.cell_start[(row + 1) * self.ncx]
            padded = (end - begin + pad - 1) // pad * pad
            end = ti.min(begin + padded, last)
            begin = ti.max(end - padded, first)
        return begin, end

    @ti.func
    def fluid_near(self, cc):
        """Whether any of the scanned cells around cell cc holds a fluid particle."""
        found = 0
        for dy in ti.static(range(-self.reach, self.reach + 1)):
            for dx in ti.static(range(-self.reach, self.reach + 1)):
                x, y = cc[0] + dx, cc[1] + dy
                if 0 <= x < self.ncx and 0 <= y < self.ncy:
                    found |= self.has_fluid[y * self.ncx + x]
        return found != 0

    @ti.kernel
    def build(self):
        # 1-2. count particles per cell (`count` is all zero on entry: the scan re-zeroes it)
        for i in range(self.n):
            ti.atomic_add(self.count[self.bucket(i)], 1)
        # 3. exclusive scan: per-block sums, serial scan of the block sums, per-block offsets
        for b in range(self.nblocks):
            s = 0
            for c in range(b * SCAN_BLOCK, ti.min((b + 1) * SCAN_BLOCK, self.nbuckets)):
                s += self.count[c]
            self.block_sum[b] = s
        for _ in range(1):
            acc = 0
            for b in range(self.nblocks):
                s = self.block_sum[b]
                self.block_sum[b] = acc
                acc += s
            self.cell_start[self.nbuckets] = acc
        for b in range(self.nblocks):
            acc = self.block_sum[b]
            for c in range(b * SCAN_BLOCK, ti.min((b + 1) * SCAN_BLOCK, self.nbuckets)):
                self.cell_start[c] = acc
                acc += self.count[c]
                self.count[c] = 0  # becomes the per-cell fill cursor of the scatter
        # 4. scatter (slot order within a cell is racy) ...
        for i in range(self.n):
            c = self.bucket(i)
            self.order[self.cell_start[c] + ti.atomic_add(self.count[c], 1)] = i
        # 5. ... so sort each cell by persistent id (insertion sort: cells hold a few particles);
        # flag cells holding fluid, and re-zero the counts for the next build
        for c in range(self.nbuckets):
            begin, end = self.cell_start[c], self.cell_start[c + 1]
            self.count[c] = 0
            fluid = 0
            for k in range(begin, end):
                fluid |= ti.cast(self.kind[self.order[k]] == FLUID, ti.i32)
            self.has_fluid[c] = fluid
            # the excluded bucket stays unsorted: its particles take part in no sum, and with up
            # to max_excluded of a million particles in one bucket the sort would be O(k^2)
            for k in range(begin + 1, ti.select(c < self.ncells, end, begin)):
                item = self.order[k]
                key = self.pid[item]
                m = k - 1
                while m >= begin and self.pid[self.order[m]] > key:
                    self.order[m + 1] = self.order[m]
                    m -= 1
                self.order[m + 1] = item


@ti.data_oriented
class NeighbourList:
    """Each particle's neighbours within the grid's search radius R = 2h + skin, as a compact
    list of indices (in the grid's cell order), built right after the grid and its reorder and
    serving while the grid does: a pair closer than 2h at any step until the next rebuild was
    closer than R at the build (the grid's rebuild rule, `tsph.sph.neighbours`), so the pair
    loops that read the list sum every term the row ranges' candidates give that is not an
    exact zero.  Who lists what (`who`):

    * "particles": a fluid particle every particle in reach (itself too), a wall particle the
      fluid in reach (its pair terms vanish for any other): the force pass of DBC and Adami;
    * "fluid": as "particles", but walls list none (mDBC walls take their density from their
      ghost nodes);
    * "ghosts": a wall particle the fluid within R of its ghost node, pos + `offset` (the
      ghost moves with its particle, so the rebuild rule holds for it too): mDBC's ghost walk.

    An excluded particle lists none.  The order is the row ranges' (rows bottom up, each in
    cell order), so the sums are the same for any thread count and run.  A row holds twice the
    lattice's count in the disc of radius R (its last column a spare the branch-free build
    writes into); more than the capacity, one less, means the particles have clumped,
    which `build` reports as its largest count (0: none over).

    A list is one contiguous row of `index`, read through `neighbour(i, k)`.  The particles'
    lists have a row per particle (row i).  The ghosts' have a row per wall particle only
    (`rows`, the walls' count, which no step changes): each build hands the walking walls their
    rows in a racy order through an atomic counter and notes them in `row_of` (4 B a particle
    where a row is 4 capacity B); a row's content does not depend on which row it is, so the
    sums stay the same."""

    def __init__(self, grid: NeighbourGrid, n: int, radius: float, dp: float, who: str = "particles",
                 offset=None, rows: int | None = None, queue=None):
        self.grid, self.n, self.who, self.offset, self.queue = grid, n, who, offset, queue
        self.radius2 = float(radius) ** 2
        columns = list_capacity(radius, dp)
        self.capacity = columns - 1  # the last column is `build`'s spare
        self.compact = who == "ghosts"
        self.rows = max(int(rows if self.compact else n), 1)
        self.count = ti.field(ti.i32, n)
        self.index = ti.field(ti.i32, (self.rows, columns))
        if self.compact:
            self.row_of = ti.field(ti.i32, n)  # a walking wall's row of `index`
            self.next_row = ti.field(ti.i32, ())
        self.largest = ti.field(ti.i32, ())

    @ti.func
    def neighbour(self, i, k):
        """The k-th entry (k < count[i]) of particle i's list (the particles' lists: row i)."""
        if ti.static(self.compact):
            return self.index[self.row_of[i], k]
        else:
            return self.index[i, k]

    @ti.kernel
    def build(self) -> ti.i32:
        """Fill every particle's list from the grid's row ranges; returns the largest count
        beyond the capacity (0: all fitted).  On a CPU the particles come in chunks from the
        solver's work queue (`tsph.sph.work`): walls list little or nothing, and they sit
        together in the cell order."""
        self.largest[None] = 0
        if ti.static(self.compact):
            self.next_row[None] = 0
        each_particle(self.queue, self.n, self._list)
        return self.largest[None]

    @ti.func
    def _list(self, i):
        """Particle i's list."""
        g = self.grid
        fluid_i = g.kind[i] == FLUID
        walks = fluid_i
        centre = g.pos[i]
        if ti.static(self.who == "particles"):
            walks = g.kind[i] != EXCLUDED
        if ti.static(self.who == "ghosts"):
            walks = not fluid_i and g.kind[i] != EXCLUDED
            centre += self.offset[i]
        found = 0
        if walks:
            if ti.static(self.compact):  # a row of its own: walls never change, so rows suffice
                self.row_of[i] = ti.min(ti.atomic_add(self.next_row[None], 1), self.rows - 1)
            cc = g.cell_coords(centre)
            for dy in ti.static(range(-g.reach, g.reach + 1)):
                row = cc[1] + dy
                if 0 <= row < g.ncy:
                    begin, end = g.row_range(cc[0], row)
                    for j in range(begin, end):
                        # branch-free: j is written at the next free slot whether it is in
                        # reach or not, and the count moves on only if it is (a slot is
                        # overwritten by the next candidate; the spare column past the
                        # capacity takes what overflows), so no branch mispredicts on the
                        # distance test, true for about half the candidates
                        r = centre - g.pos[j]
                        listed = r.dot(r) < self.radius2 and (fluid_i or g.kind[j] == FLUID)
                        slot = ti.min(found, self.capacity)
                        if ti.static(self.compact):
                            self.index[self.row_of[i], slot] = j
                        else:
                            self.index[i, slot] = j
                        found += ti.cast(listed, ti.i32)
        self.count[i] = ti.min(found, self.capacity)
        if found > self.capacity:
            ti.atomic_max(self.largest[None], found)
