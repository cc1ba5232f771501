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
        device_axis: the name of a ``shard_map`` mesh axis over which every deposit is summed
            (``jaxpic.slabs``: each device deposits its own particles, the nodes hold the
            total); ``None`` (default): one device holds every particle.
    """

    nx: int
    ny: int
    device_axis: str | None = None

    def __post_init__(self):
        for name in ("nx", "ny"):
            n = getattr(self, name)
            if not isinstance(n, int) or isinstance(n, bool) or n < 4:
                raise ValueError(f"Grid.{name} must be an integer >= 4, got {n!r}.")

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
