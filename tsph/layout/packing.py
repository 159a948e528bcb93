"""Particle packing: the water next to a sloped wall relaxed to an even arrangement before t = 0.

Where the water's square lattice meets the rows laid along a slope (`geometry._slope_rows`), the
particles stand unevenly: the SPH sums there are not those of a uniform arrangement, the pressure
gradient is wrong by O(g) near the bed and the water at rest starts a circulation (5-10 % of
sqrt(g H) over a 1:10 beach, decaying over tens of seconds).  Packing moves those particles, and
only those, down the gradient of the kernel's number density until the sum

    S_a = sum_b V_b grad_a W_ab          (V_b = dp^2, over water, walls and the surface's image)

vanishes, which is the zeroth-order consistency that a uniform lattice has; it is the packing
idea of Colagrossi, Bouscasse, Antuono & Marrone (2012, Comput. Phys. Commun. 183, "Particle
packing algorithm for SPH schemes"), there a fictitious constant background pressure with damping,
here its overdamped limit (a gradient step x_a -= lambda h^2 S_a), since only the end state counts.

The free surface is held by mirror images of the water across the still-water level (a flat
surface is a plane of symmetry of the packed state), the walls and the water beyond the band stay
fixed.  No time passes and nothing else changes: the particle count, the water's volume and the
hydrostatic start are those of `build_particles`.
"""
import numpy as np

BAND = 4.0  # [dp] water closer than this to a sloped segment moves
STEP = 0.2  # lambda: the gradient step, x -= lambda h^2 S (stable below ~0.5 for Wendland C2)
MAX_MOVE = 0.05  # [dp] largest move of one particle in one iteration
ITERATIONS = 300


def pairs_within(a: np.ndarray, b: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """All index pairs (i, j) with |a_i - b_j| < radius, by a cell list of side `radius`."""
    if len(a) == 0 or len(b) == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    lo = np.minimum(a.min(axis=0), b.min(axis=0))
    cell_a = np.floor((a - lo) / radius).astype(np.int64) + 1
    cell_b = np.floor((b - lo) / radius).astype(np.int64) + 1
    width = int(max(cell_a[:, 1].max(), cell_b[:, 1].max())) + 2
    key_b = cell_b[:, 0] * width + cell_b[:, 1]
    order = np.argsort(key_b, kind="stable")
    sorted_keys = key_b[order]
    rows_i, rows_j = [], []
    for dx in (-1, 0, 1):
        for dy in (-1, 0, 1):
            key = (cell_a[:, 0] + dx) * width + cell_a[:, 1] + dy
            first = np.searchsorted(sorted_keys, key, "left")
            count = np.searchsorted(sorted_keys, key, "right") - first
            i = np.repeat(np.arange(len(a)), count)
            within = np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count)
            rows_i.append(i)
            rows_j.append(order[np.repeat(first, count) + within])
    i, j = np.concatenate(rows_i), np.concatenate(rows_j)
    close = np.einsum("ij,ij->i", a[i] - b[j], a[i] - b[j]) < radius * radius
    return i[close], j[close]


def pack(fluid: np.ndarray, surface: np.ndarray, solid: np.ndarray, solid_surface: np.ndarray,
         mobile: np.ndarray, h: float, dp: float, iterations: int = ITERATIONS, blocked=None) -> np.ndarray:
    """The water positions with the `mobile` ones packed (see the module's doc).  `surface`,
    `solid_surface`: the still-water level over each water and solid particle (-inf: none).
    Above that level the packing sees the mirror image of what lies below it, water and walls
    alike (the dry walls left out), so the surface and the shoreline's wedge are planes of
    symmetry and no particle is drawn out of the water.  `blocked(xy)`: which positions are
    behind or too near a wall; a move that ends there is not made.  The walls' particles alone
    do not hold a particle in: they are a few rows thick with nothing behind them, so one that
    slips between the rows at a beach's toe (where they meet at an angle, 1.4 dp apart at d/10)
    is pushed on into the empty space below (a metre under the bed at d/10, before this guard)."""
    if not np.any(mobile):
        return fluid
    from ..sph.kernel import dwdr_numpy  # here: importing Taichi waits until the case is valid

    fluid = fluid.copy()
    reach, skin = 2.0 * h, 0.5 * dp
    wet = solid[:, 1] < solid_surface
    walls, wall_level = solid[wet], solid_surface[wet]
    mirror = lambda xy, level: np.column_stack([xy[:, 0], 2.0 * level - xy[:, 1]])  # noqa: E731
    wall_images = mirror(walls, wall_level)[wall_level - walls[:, 1] < reach + skin]
    near_top = np.flatnonzero(surface - fluid[:, 1] < reach + skin)
    moving = np.flatnonzero(mobile & (surface - fluid[:, 1] > dp))  # the top row stays: the wedge's tip
    ceiling = np.maximum(surface[moving] - 0.5 * dp, fluid[moving, 1])  # the top row's height, or the start
    pair_i = pair_j = built = None
    for _ in range(iterations):
        # the images of the moving particles move with them: their indices in `others` are stable
        others = np.concatenate([fluid, mirror(fluid[near_top], surface[near_top]), walls, wall_images])
        x = fluid[moving]
        if built is None or np.max(np.abs(x - built)) > 0.5 * skin:
            built = x.copy()
            pair_i, pair_j = pairs_within(x, others, reach + skin)
        r = x[pair_i] - others[pair_j]
        dist = np.sqrt(np.einsum("ij,ij->i", r, r))
        f = np.where(dist > 0.0, dwdr_numpy(dist, h) / np.maximum(dist, 1e-30), 0.0) * dp * dp
        grad = np.zeros_like(x)  # S_a = sum_b V_b grad_a W_ab
        np.add.at(grad, pair_i, f[:, None] * r)
        step = -STEP * h * h * grad
        length = np.linalg.norm(step, axis=1)
        moved = x + step * np.minimum(1.0, MAX_MOVE * dp / np.maximum(length, 1e-30))[:, None]
        moved[:, 1] = np.minimum(moved[:, 1], ceiling)  # a guard: none rises past the level
        x = moved if blocked is None else np.where(blocked(moved)[:, None], x, moved)
        fluid[moving] = x
    return fluid
