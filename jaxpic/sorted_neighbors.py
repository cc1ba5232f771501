"""A neighbour list built from particles sorted by cell: contiguous windows of the sorted order.

jax-md's cell list (``partition.cell_list``) keeps each cell in a padded slot of ``cell_capacity``
entries, so its candidates are ``9 × cell_capacity`` per particle (4.3M for the 31k-particle RT
scene late in a run, seven times the pairs), and its pruning compacts them with scatters, which
XLA on a CPU runs one element at a time: 100–140 ms a rebuild. This builder makes the same
OrderedSparse list (``[2, capacity]`` pairs, each once; padding n) with no padded cells:

1. Hash. Bands of height h = r/3 in y (r = r_list), columns of width ≥ r/4 in x; the hash is
   ``band × n_columns + column``, and one sort of the packed ``uint32`` keys hash × n + index
   sorts the particles by it (an ``argsort`` of the hashes where the keys do not fit 32 bits).
   A cell's particles are then a contiguous run of the sorted order, and a band's cells are
   consecutive runs: the particles of a band with x in a range of columns are one window
   ``[cell_start[first], cell_start[last + 1])``.
2. Windows. Particle a (in sorted order) looks ahead of itself in its own band (to the column
   of x + r) and at the three bands above (columns covering x ± √(r² − dy²), dy the gap to the
   band's lower edge), each with its wrapped part across x = 0 = lx: eight windows, many empty.
   Every pair closer than r lies in exactly one window of one of its particles.
3. Layout. The windows' lengths are summed per particle; an exclusive ``cumsum`` gives each
   particle's first slot, and a scatter of n marks plus a ``cumsum`` over the capacity tells
   each slot its particle (n elements scattered, against jax-md's 9 n cell_capacity).
4. Mask. A slot whose pair is farther than r holds padding (n): the list is not compacted, so
   its capacity counts candidate slots (1.39 × the pairs on the late RT state), not pairs;
   compacting them would take a scatter of every slot, the cost this builder avoids.

A list with more candidates than slots sets ``NEIGHBOR_LIST_OVERFLOW`` (bit 0) of ``error``, the
same flag as jax-md's, and the host reallocates (``jaxpic.neighbors.run_reallocating``): no pair
is dropped unseen. Geometry as ``jaxpic.neighbors``: x periodic (lx), y walled (positions in
[0, ly]). Lengths in cells.
"""

from __future__ import annotations

import math

import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float, Int

BANDS_ABOVE = 3  # bands of height r/3: a pair closer than r is at most three bands apart
# (late RT state: 1.52 candidates per pair with two bands, 1.39 with three, 1.32 with three and
# columns of r/6, which needs more cells than a one-key sort can index)
COLUMNS_PER_R = 4  # columns of width >= r/4: a window's x-range overshoots by < one column
NEIGHBOR_LIST_OVERFLOW = 1  # jax-md's PartitionErrorCode bit for a full list


def _cumsum(v):
    """Inclusive cumulative sum of a 1-D array: ``lax.associative_scan``, three times faster on
    XLA-CPU than ``jnp.cumsum`` for the list's few hundred thousand slots."""
    return jax.lax.associative_scan(jnp.add, v)


def _grid(lx: float, ly: float, r_list: float):
    """Static binning ``(r, h, n_bands, n_columns, column_width)`` for lists of reach ``r_list``.
    ``r`` is r_list widened by a round-off margin (the windows must cover r_list; the distance
    test decides membership exactly)."""
    r = r_list * (1.0 + 1e-5) + 1e-4
    if not (0 < r < 0.5 * lx and ly > 0):
        raise ValueError(f"the sorted list needs 0 < r_list < lx/2 and ly > 0; got r_list={r_list}, "
                         f"lx={lx}, ly={ly}.")
    h = r / BANDS_ABOVE
    n_bands = int(math.ceil(ly / h)) + 1
    n_columns = max(1, int(lx // (r / COLUMNS_PER_R)))
    return r, h, n_bands, n_columns, lx / n_columns


def _windows(lx: float, ly: float, r_list: float, xs: Float[Array, "n 2"], band, column, start):
    """Each sorted particle's windows, ``(first, length)`` ``[n, 2 + 2 BANDS_ABOVE]`` into the
    sorted order."""
    r, h, n_bands, n_columns, cw = _grid(lx, ly, r_list)
    n = xs.shape[0]
    x, y = xs[:, 0], xs[:, 1]
    first, length = [], []

    def window(b, c0, c1, ok):
        """Columns c0..c1 (inclusive, within [0, n_columns)) of band b, where ``ok``."""
        ok = ok & (b < n_bands) & (c1 >= c0)
        base = jnp.minimum(b, n_bands - 1) * n_columns
        lo = start[base + jnp.clip(c0, 0, n_columns - 1)]
        hi = start[base + jnp.clip(c1, 0, n_columns - 1) + 1]
        return lo, jnp.where(ok, hi - lo, 0)

    col = lambda v: jnp.floor(v / cw).astype(jnp.int32)  # noqa: E731
    # own band, ahead of the particle: sorted positions after a, up to the column of x + r
    hi_col = col(x + r)
    end = start[band * n_columns + jnp.minimum(hi_col, n_columns - 1) + 1]
    a = jnp.arange(n, dtype=jnp.int32)
    first.append(a + 1)
    length.append(jnp.maximum(end - a - 1, 0))
    lo, ln = window(band, jnp.zeros_like(hi_col), hi_col - n_columns, hi_col >= n_columns)
    first.append(lo)
    length.append(ln)
    for k in range(1, BANDS_ABOVE + 1):  # the bands above: the circle's chord at their edge
        b = band + k
        dy = jnp.maximum(b.astype(xs.dtype) * h - y, 0.0)
        half = jnp.sqrt(jnp.maximum(r * r - dy * dy, 0.0))
        near = dy < r
        c0, c1 = col(x - half), col(x + half)
        lo, ln = window(b, jnp.maximum(c0, 0), jnp.minimum(c1, n_columns - 1), near)
        first.append(lo)
        length.append(ln)
        wrap_lo = jnp.where(c0 < 0, c0 + n_columns, 0)  # the part across x = 0 or x = lx
        wrap_hi = jnp.where(c0 < 0, n_columns - 1, c1 - n_columns)
        lo, ln = window(b, wrap_lo, wrap_hi, near & ((c0 < 0) | (c1 >= n_columns)))
        first.append(lo)
        length.append(ln)
    return jnp.stack(first, axis=1), jnp.stack(length, axis=1)


def _sorted(lx: float, ly: float, r_list: float, x: Float[Array, "n 2"], alive=None):
    """``(perm, xs, band, column, start)``: the sort by cell and each cell's first position.
    Particles not ``alive`` go to a cell past the last (after every live one in the order),
    which no window reaches."""
    _, h, n_bands, n_columns, cw = _grid(lx, ly, r_list)
    band = jnp.clip(jnp.floor(x[:, 1] / h).astype(jnp.int32), 0, n_bands - 1)
    column = jnp.clip(jnp.floor(x[:, 0] / cw).astype(jnp.int32), 0, n_columns - 1)
    cell = band * n_columns + column
    n_cells = n_bands * n_columns
    if alive is not None:
        cell = jnp.where(alive, cell, n_cells)
        n_cells += 1
    n = x.shape[0]
    if n_cells * n < 2**32:  # one key sort: XLA sorts a single uint32 key far
        # faster than a (key, index) pair, which is what argsort sorts
        key = cell.astype(jnp.uint32) * jnp.uint32(n) + jnp.arange(n, dtype=jnp.uint32)
        perm = (jnp.sort(key) % jnp.uint32(n)).astype(jnp.int32)
    else:
        perm = jnp.argsort(cell, stable=False).astype(jnp.int32)
    counts = jnp.zeros(n_cells, jnp.int32).at[cell].add(1)
    start = jnp.concatenate([jnp.zeros(1, jnp.int32), jnp.cumsum(counts, dtype=jnp.int32)])
    return perm, x[perm], band[perm], column[perm], start


def build(lx: float, ly: float, r_list: float, x: Float[Array, "n 2"], capacity: int, alive=None):
    """The OrderedSparse list of pairs closer than ``r_list`` at ``x`` ``[n, 2]`` (x in [0, lx)).

    Args:
        lx, ly: periodic length in x and wall distance in y, cells.
        r_list: the list's reach r_c + skin, cells (below lx/2).
        x: positions ``[n, 2]``, cells.
        capacity: candidate slots (static).
        alive: ``[n]`` bool, the particles that take part (the others have no pairs:
            ``jaxpic.slabs``'s empty slots), or ``None``: all.

    Returns:
        ``(idx, error)``: ``idx`` ``[2, capacity]`` int32, each pair once as (i, j), padding n;
        ``error`` int32, ``NEIGHBOR_LIST_OVERFLOW`` where the candidates did not fit.
    """
    return _build(lx, ly, r_list, x, capacity, alive=alive)


def _build(lx, ly, r_list, x, capacity, count=False, alive=None):
    n = x.shape[0]
    perm, xs, band, column, start = _sorted(lx, ly, r_list, x, alive)
    first, length = _windows(lx, ly, r_list, xs, band, column, start)
    if alive is not None:  # a dead particle looks nowhere (and no live one's window reaches it)
        length = jnp.where(alive[perm][:, None], length, 0)
    per = jnp.sum(length, axis=1)
    ends = jnp.cumsum(per, dtype=jnp.int32)
    total = ends[-1]
    offset = ends - per
    marks = jnp.zeros(capacity, jnp.int32).at[offset].add(1, mode="drop")
    a = _cumsum(marks) - 1  # the sorted particle owning each slot
    slot = jnp.arange(capacity, dtype=jnp.int32)
    k = slot - offset[a]
    window_ends = jnp.cumsum(length, axis=1, dtype=jnp.int32)
    base = first - (window_ends - length)  # sorted position = base + k within a window
    ends_a = window_ends[a]  # [capacity, windows]
    w = jnp.minimum(jnp.sum(k[:, None] >= ends_a, axis=1, dtype=jnp.int32), ends_a.shape[1] - 1)
    into = jnp.clip(jnp.take_along_axis(base[a], w[:, None], 1)[:, 0] + k, 0, n - 1)
    xa, xb = xs[a], xs[into]
    dx = xa[:, 0] - xb[:, 0]
    dx = dx - lx * jnp.round(dx / lx)
    dy = xa[:, 1] - xb[:, 1]
    close = (slot < total) & (dx * dx + dy * dy < r_list * r_list)
    idx = jnp.stack([jnp.where(close, perm[a], n), jnp.where(close, perm[into], n)])
    error = jnp.where(total > capacity, NEIGHBOR_LIST_OVERFLOW, 0).astype(jnp.int32)
    return (idx, error, total) if count else (idx, error)


GUESS_PER_PARTICLE = 24  # candidate slots per particle of the first, host-side build


def allocate(lx: float, ly: float, r_list: float, x: Float[Array, "n 2"],
             capacity_multiplier: float, extra_per_particle: int = 0):
    """``(idx, error)`` of a list at ``x`` (in the box) sized from the candidates found there:
    ``capacity_multiplier`` × their number, plus ``extra_per_particle`` × n slots (host side).

    Built once at a generous capacity (``GUESS_PER_PARTICLE`` per particle, or the count where
    more) and cut to size: a slot's content does not depend on the capacity, so the cut list is
    the one ``build`` makes at its own capacity, and one compiled build serves every
    allocation and reallocation of a given n."""
    n = int(np.shape(x)[0])
    guess = GUESS_PER_PARTICLE * n
    while True:
        idx, _, total = _build_counting(lx, ly, r_list, x, guess)
        total = int(total)
        capacity = max(1, int(total * capacity_multiplier) + extra_per_particle * n)
        if capacity <= guess and total <= guess:
            return idx[:, :capacity], jnp.asarray(NEIGHBOR_LIST_OVERFLOW if total > capacity else 0,
                                                  jnp.int32)
        guess = max(capacity, total)


_build_counting = jax.jit(lambda *a: _build(*a, count=True), static_argnums=(0, 1, 2, 4))
