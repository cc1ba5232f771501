"""Grid geometry, wall parities and finite differences.

The domain is ``[0, nx) x [0, ny]`` in units of the grid spacing Δ = 1 (paper §III).
x is periodic: nodes at ``x_i = i`` for ``i = 0 … nx-1``. y is bounded by rigid,
reflecting, perfectly conducting walls at ``y = 0`` and ``y = ny``: nodes at ``y_j = j``
for ``j = 0 … ny``, so the two wall rows are nodes too. Fields are arrays of shape
``[nx, ny + 1]``.

A wall acts as a mirror. Every field has a parity under ``y -> -y`` (and ``y -> 2 ny - y``):
*even* fields (density, pressure, v_x, B_x, B_z) have a ghost row equal to the row one
inside the wall; *odd* fields (v_y, a_y, B_y) change sign, and vanish on the wall. Finite
differences, the Lax average of eq. 5 and the particle shape functions all use these ghosts,
so deposits near a wall fold back and nothing crosses it.
"""

from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp
from jaxtyping import Array, Float

EVEN = 1.0
ODD = -1.0


@dataclasses.dataclass(frozen=True)
class Grid:
    """Static grid geometry (hashable: changing it recompiles).

    Args:
        nx: number of periodic cells (and nodes) in x.
        ny: number of cells between the walls; there are ``ny + 1`` node rows.
        device_axis: the name of the ``shard_map`` mesh axis of ``jaxpic.slabs`` (each device
            deposits its own particles on its block, and the nodes hold the total, ``summed``);
            ``None`` (default): the whole grid, one device holding every particle.
        ghosts: G, the ghost columns a side of a device's block (> 0 with a ``device_axis``, 0
            without): the block is the ``nx − 2G`` columns of the device's slab with G columns
            each side, copies of the neighbours' edge columns (``with_ghosts``); x positions
            are then the block's, column 0 at x = 0.
    """

    nx: int
    ny: int
    device_axis: str | None = None
    ghosts: int = 0

    def __post_init__(self):
        for name in ("nx", "ny"):
            n = getattr(self, name)
            if not isinstance(n, int) or isinstance(n, bool) or n < 4:
                raise ValueError(f"Grid.{name} must be an integer >= 4, got {n!r}.")
        g = self.ghosts
        if not isinstance(g, int) or isinstance(g, bool) or g < 0 or bool(g) != (self.device_axis is not None):
            raise ValueError(f"Grid.ghosts must be an integer, > 0 with a device_axis and 0 without; got "
                             f"{g!r} (device_axis {self.device_axis!r}).")
        if 3 * g > self.nx:
            raise ValueError(f"Grid.ghosts={g} a side needs a block of nx >= {3 * g} columns (no "
                             f"fewer owned columns than ghosts); got nx={self.nx}.")

    @property
    def shape(self) -> tuple[int, int]:
        """Node-array shape ``(nx, ny + 1)``."""
        return (self.nx, self.ny + 1)

    @property
    def lx(self) -> float:
        """Periodic length in x (cells)."""
        return float(self.nx)

    @property
    def ly(self) -> float:
        """Distance between the walls (cells)."""
        return float(self.ny)

    def trapezoid_weights(self, dtype=jnp.float32) -> Float[Array, "nx ny1"]:
        """Cell volume owned by each node: 1 inside, 1/2 on the wall rows."""
        w = jnp.ones(self.shape, dtype)
        return w.at[:, 0].set(0.5).at[:, -1].set(0.5)

    def node_coordinates(self):
        """``(x, y)`` node coordinates, each ``[nx, ny + 1]``."""
        x = jnp.arange(self.nx, dtype=float)
        y = jnp.arange(self.ny + 1, dtype=float)
        return jnp.meshgrid(x, y, indexing="ij")


def from_neighbour(a, axis_name: str, to: int):
    """``a`` of each device along ``axis_name`` sent to the device ``to`` = ±1 further on (periodic)."""
    n = jax.lax.axis_size(axis_name)
    return jax.lax.ppermute(a, axis_name, [(i, (i + to) % n) for i in range(n)])


def first_column(grid: Grid):
    """The index in the whole grid of a block's column 0 (``Grid.ghosts``: G columns left of
    its device's slab, the slabs ``nx − 2G`` columns wide); 0 on a whole grid."""
    if not grid.ghosts:
        return 0
    return jax.lax.axis_index(grid.device_axis) * (grid.nx - 2 * grid.ghosts) - grid.ghosts


def with_ghosts(grid: Grid, own: Float[Array, "*k w ny1"]) -> Float[Array, "*k nx ny1"]:
    """A device's owned columns ``[..., nx − 2G, ny + 1]`` padded to its block: G ghost columns
    each side, the left neighbour's last G owned columns and the right neighbour's first G."""
    g = grid.ghosts
    if not g:
        return own
    left = from_neighbour(own[..., -g:, :], grid.device_axis, +1)
    right = from_neighbour(own[..., :g, :], grid.device_axis, -1)
    return jnp.concatenate([left, own, right], axis=-2)


def refreshed(grid: Grid, f: Float[Array, "*k nx ny1"], width: int, left: bool = True,
              right: bool = True) -> Float[Array, "*k nx ny1"]:
    """A block ``f`` with its ``width`` ghost columns next to the owned ones on the ``left``
    and ``right`` copied from the neighbours' owned columns (``with_ghosts`` of them, ``width``
    = G); the others as they are."""
    g, n, axis = grid.ghosts, grid.nx, grid.device_axis
    if left:
        f = f.at[..., g - width : g, :].set(from_neighbour(f[..., n - g - width : n - g, :], axis, +1))
    if right:
        f = f.at[..., n - g : n - g + width, :].set(from_neighbour(f[..., g : g + width, :], axis, -1))
    return f


def owned(grid: Grid, f: Float[Array, "*k nx ny1"]) -> Float[Array, "*k w ny1"]:
    """The columns of a block that its device owns (all of a whole grid)."""
    return f[..., grid.ghosts : grid.nx - grid.ghosts, :]


def summed(grid: Grid, f: Float[Array, "*k nx ny1"]) -> Float[Array, "*k nx ny1"]:
    """The total over the devices of ``grid.device_axis`` of each one's deposit ``f`` on its
    block: each ghost strip added to the neighbour's columns it copies, then the ghosts
    refreshed from the totals (``with_ghosts``). Exact on the whole block where every device's
    deposits lie inside its own block and G ≤ its owned columns."""
    g = grid.ghosts
    from_left = from_neighbour(f[..., -g:, :], grid.device_axis, +1)  # its right ghosts: my first g
    from_right = from_neighbour(f[..., :g, :], grid.device_axis, -1)  # its left ghosts: my last g
    own = owned(grid, f)
    return with_ghosts(grid, own.at[..., :g, :].add(from_left).at[..., -g:, :].add(from_right))


def pad_y(f: Float[Array, "nx ny1"], parity: float, width: int = 1):
    """Ghost rows beyond each wall, mirrored with the given parity: ``[nx, ny + 1 + 2 width]``."""
    lo = parity * f[:, width:0:-1]
    hi = parity * f[:, -2 : -2 - width : -1]
    return jnp.concatenate([lo, f, hi], axis=1)


def ddx(f: Float[Array, "nx ny1"]) -> Float[Array, "nx ny1"]:
    """Central difference ∂f/∂x, periodic."""
    return 0.5 * (jnp.roll(f, -1, axis=0) - jnp.roll(f, 1, axis=0))


def ddy(f: Float[Array, "nx ny1"], parity: float) -> Float[Array, "nx ny1"]:
    """Central difference ∂f/∂y with mirror ghosts; the result has the opposite parity."""
    g = pad_y(f, parity)
    return 0.5 * (g[:, 2:] - g[:, :-2])


def neighbour_average(f: Float[Array, "nx ny1"], parity: float) -> Float[Array, "nx ny1"]:
    """⟨f⟩_{i,j} = (f_{i+1,j} + f_{i-1,j} + f_{i,j+1} + f_{i,j-1}) / 4, the Lax average of eq. 5."""
    g = pad_y(f, parity)
    return 0.25 * (jnp.roll(f, -1, axis=0) + jnp.roll(f, 1, axis=0) + g[:, 2:] + g[:, :-2])
