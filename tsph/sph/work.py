"""Dynamic scheduling for the CPU's parallel loops whose work is uneven along their index.

Taichi 1.7.4 cuts a CPU range-for into chunks of at least 512 items, whatever `ti.loop_config`
asks, and shares them out by count, not by work (docs/results/flume_speed/chunks.py, on two
threads: a loop of 406 items ran on one thread, 100 % CPU, 1.6-1.7x slower than from the queue;
one of 23 221 items with no work in the first 4 022, as the flume's wall particles sit together
in the cell order's bottom rows, 162-165 % against the queue's 196-198 %, 1.2x slower).

A `WorkQueue` loop runs `workers` items (one 512-item chunk a thread), each taking the next unit
of work (a chunk of particles) from a shared counter until none is left, so a thread
that finishes early takes more.  Which thread does which unit changes from run to run; what each
unit computes, and the order in which it sums, does not, so which thread took a unit leaves no
trace in the results (bitwise the same as the plain loop's).

    queue.reset()
    for _ in range(queue.workers):
        while True:
            u = queue.claim(units)
            if u < 0:
                break
            ...  # unit u: the particles particle_range(u, n)

`reset` before the loop (a serial statement of the kernel), `claim` in it; a maximum reduced over
the loop is best kept per item and reduced once an item (Taichi makes a thread-local reduction of
an atomic only in the loop's own body).  `each_particle(queue, n, body)` is that loop for a
body that reduces nothing, and the plain parallel loop where there is no queue (a GPU).
"""
import taichi as ti

TAICHI_CHUNK = 512  # the fewest items Taichi 1.7.4 gives one task of a CPU range-for
PARTICLE_CHUNK = 64  # particles a unit of a particle loop (23 219 particles: 363 units)


@ti.data_oriented
class WorkQueue:
    """A shared counter of work units for a loop of `workers` items (the module's pattern)."""

    def __init__(self, threads: int):
        self.workers = TAICHI_CHUNK * max(int(threads), 1)
        self.cursor = ti.field(ti.i32, ())

    @ti.func
    def reset(self):
        self.cursor[None] = 0

    @ti.func
    def claim(self, units):
        """The next of `units` units of work, or -1 when all are taken (a plain read first, so
        the idle items cost a load, not an atomic on the shared counter)."""
        u = -1
        if self.cursor[None] < units:
            u = ti.atomic_add(self.cursor[None], 1)
        return ti.select(u < units, u, -1)


@ti.func
def particle_range(u, n):
    """The particles [begin, end) of unit u of a loop over n particles."""
    return u * PARTICLE_CHUNK, ti.min((u + 1) * PARTICLE_CHUNK, n)


def particle_units(n: int) -> int:
    """Units of a loop over n particles."""
    return (n + PARTICLE_CHUNK - 1) // PARTICLE_CHUNK


def _no_queue(queue) -> bool:
    return queue is None  # (Taichi's scope has no `is`)


@ti.func
def each_particle(queue: ti.template(), n: ti.template(), body: ti.template()):
    """body(i) for every particle i < n: in chunks from `queue`, or, where it is None (a GPU),
    as one parallel loop.  A kernel's top-level statement (its loop is the parallel one)."""
    if ti.static(_no_queue(queue)):
        for i in range(n):
            body(i)
    else:
        queue.reset()
        for _ in range(queue.workers):
            while True:
                u = queue.claim(ti.static(particle_units(n)))
                if u < 0:
                    break
                begin, end = particle_range(u, n)
                for i in range(begin, end):
                    body(i)
