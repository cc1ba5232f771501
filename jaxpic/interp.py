"""Particle ⇄ grid interpolation: the shape function S_pv of the paper's steps (1), (3), (6), (10).

Three shapes (Hockney & Eastwood ch. 5): ``ngp`` (nearest grid point, order 0), ``cic``
(cloud in cell, linear) and ``tsc`` (triangular shaped cloud, quadratic). A particle's
stencil (node indices and weights) is computed once per position and reused by every
deposit and gather at that position.

``deposit`` scatters particle values onto nodes with ``jax.ops.segment_sum``; near a wall
the part of the stencil beyond it is folded back onto its mirror node (and the wall row, which
owns half a cell, is doubled), so the deposited density of a uniform gas is uniform up to the
wall and ``Σ trapezoid_weights · ρ = N`` exactly. ``gather`` reads node values at the same
stencil, with the field's wall parity for the ghost nodes. Deposit and gather use the same
weights, which is what makes the pressure force conserve momentum.
"""

from __future__ import annotations

import enum
import functools

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float, Int

from .grid import EVEN, Grid, summed


class Shape(enum.Enum):
    """Particle shape function; its value is the stencil width per axis."""

    NGP = "ngp"
    CIC = "cic"
    TSC = "tsc"

    @classmethod
    def parse(cls, value) -> "Shape":
        if isinstance(value, cls):
            return value
        try:
            return cls(str(value).lower())
        except ValueError:
            allowed = ", ".join(s.value for s in cls)
            raise ValueError(f"shape must be one of {allowed}; got {value!r}.") from None

    @property
    def width(self) -> int:
        return {Shape.NGP: 1, Shape.CIC: 2, Shape.TSC: 3}[self]


def shape_weight(d, shape: Shape):
    """W(d): the 1-D weight that a particle gives a node at distance ``d`` (cells, an array of
    any shape), for ``shape``: NGP 1 for |d| < 1/2; CIC 1 − |d| for |d| < 1; TSC 3/4 − d² for
    |d| ≤ 1/2 and (3/2 − |d|)²/2 for |d| < 3/2; 0 beyond. ``_weights_1d`` samples it at a
    particle's stencil nodes, piece by piece (so its derivative is that of each piece, also for
    a particle on a node)."""
    a = jnp.abs(d)
    if shape is Shape.NGP:
        return jnp.where(a < 0.5, 1.0, 0.0)
    if shape is Shape.CIC:
        return jnp.maximum(1.0 - a, 0.0)
    return jnp.where(a <= 0.5, 0.75 - a * a, jnp.where(a < 1.5, 0.5 * (1.5 - a) ** 2, 0.0))


def _weights_1d(x: Float[Array, " n"], shape: Shape):
    """First node index ``[n]`` and weights ``[n, width]`` along one axis."""
    if shape is Shape.NGP:
        base = jnp.floor(x + 0.5)
        w = jnp.ones_like(x)[:, None]
    elif shape is Shape.CIC:
        base = jnp.floor(x)
        f = x - base
        w = jnp.stack([1.0 - f, f], axis=-1)
    else:
        centre = jnp.floor(x + 0.5)
        d = x - centre
        w = jnp.stack([0.5 * (0.5 - d) ** 2, 0.75 - d**2, 0.5 * (0.5 + d) ** 2], axis=-1)
        base = centre - 1.0
    return base.astype(jnp.int32), w


class Stencil(eqx.Module):
    """Where each particle's shape function lands: ``[n, width²]`` node ids, weights and ghost flags."""

    index: Int[Array, "n s"]
    weight: Float[Array, "n s"]
    ghost: jax.Array  # bool [n, s]: node lies beyond a wall (value read through the mirror)


def stencil(grid: Grid, positions: Float[Array, "n 2"], shape: Shape, mass=None) -> Stencil:
    """Stencil of every particle at ``positions`` ``[n, 2]`` (cells; y inside ``[0, ny]``).

    ``mass``: each particle's mass ``[n]`` (1 a particle; 0 a slot that deposits nothing and
    gathers zero, ``jaxpic.slabs``'s halo copies and empty slots), or ``None``: all 1."""
    bx, wx = _weights_1d(positions[:, 0], shape)
    by, wy = _weights_1d(positions[:, 1], shape)
    offsets = jnp.arange(shape.width, dtype=jnp.int32)
    ix = jnp.mod(bx[:, None] + offsets[None, :], grid.nx)
    jy = by[:, None] + offsets[None, :]
    ghost_y = (jy < 0) | (jy > grid.ny)
    jy = jnp.where(jy < 0, -jy, jnp.where(jy > grid.ny, 2 * grid.ny - jy, jy))
    index = (ix[:, :, None] * (grid.ny + 1) + jy[:, None, :]).reshape(len(positions), -1)
    weight = (wx[:, :, None] * wy[:, None, :]).reshape(len(positions), -1)
    if mass is not None:
        weight = weight * mass[:, None]
    ghost = jnp.broadcast_to(ghost_y[:, None, :], (len(positions), shape.width, shape.width))
    return Stencil(index=index, weight=weight, ghost=ghost.reshape(len(positions), -1))


def deposit(grid: Grid, st: Stencil, values: Float[Array, "n *k"] | None = None):
    """Σ_p S_pv q_p on the nodes (the sum of steps 1 and 6).

    Args:
        values: per-particle quantity ``[n]`` or ``[n, k]``; ``None`` deposits 1 (the density,
            particles per cell).

    Returns:
        ``[nx, ny + 1]`` or ``[k, nx, ny + 1]`` node densities of ``values`` per unit area.
    """
    if values is not None and values.ndim == 2:  # k one-column scatters beat one k-column one
        out = jnp.stack([_scatter(grid, st, values[:, i]) for i in range(values.shape[1])])
    else:
        out = _scatter(grid, st, values)
    if grid.device_axis is not None:  # each device holds some of the particles: sum them (all k at once)
        out = summed(grid, out)
    return out.at[..., 0].multiply(2.0).at[..., -1].multiply(2.0)  # the wall row owns half a cell


def _scatter(grid: Grid, st: Stencil, values):
    """Σ_p S_pv q_p of one quantity ``[n]`` (or 1) on the nodes ``[nx, ny + 1]``, the wall rows
    not yet doubled."""
    data = st.weight if values is None else st.weight * values[:, None]
    out = jax.ops.segment_sum(data.reshape(-1), st.index.reshape(-1),
                              num_segments=grid.nx * (grid.ny + 1))
    return out.reshape(grid.nx, grid.ny + 1)


def gather(st: Stencil, field, parity=EVEN):
    """Σ_v S_pv f_v at each particle (step 3).

    Args:
        field: node values ``[nx, ny + 1]``, or ``[k, nx, ny + 1]`` for k fields at once.
        parity: the field's wall parity (``EVEN`` or ``ODD``), or a sequence of k parities.

    Returns:
        ``[n]`` (or ``[n, k]``) values at the particles.
    """
    if field.ndim == 2:
        return gather(st, field[None], (parity,))[:, 0]
    signs = np.asarray(parity, dtype=float).reshape(-1)
    vals = field.reshape(field.shape[0], -1)[:, st.index]  # [k, n, s]
    if np.any(signs != EVEN):
        sign = jnp.asarray(signs, field.dtype)[:, None, None]
        vals = jnp.where(st.ghost[None], sign * vals, vals)
    return jnp.einsum("ns,kns->nk", st.weight, vals)


@functools.partial(jax.jit, static_argnums=(0, 2))
def density(grid: Grid, positions: Float[Array, "n 2"], shape: Shape):
    """``deposit(grid, stencil(grid, positions, shape))``, the density ``[nx, ny + 1]`` of unit
    particles (particles per cell), as one compiled call per grid, shape and particle count.

    For a scene's build: run eagerly, its stencil and deposit are about forty small operations,
    each compiled on its own in a new process (issue 21, item 6). The values are the eager ones."""
    return deposit(grid, stencil(grid, positions, shape))
