"""The quiet start of a stratified scene under ``forces="energy"`` (``jaxpic.schemes.energy``).

The paper's scheme is balanced on the grid: B_z is built node by node so that the gridded
−∇(p + B_z²/8π)/ρ − g vanishes. Under the energy scheme the force is −∂E/∂x_p on each
particle, and on the paper's row loader it is far from zero: in the light fluid the rows lie
0.83 cells apart, each at its own place in its cell, and every row feels the node-to-node
differences of enthalpy and field of its own cell. On the paper's scene that residual is up to
67 g (CIC) and 13 g (TSC) before relaxation. The start is therefore built for the discrete force:

1. each particle carries the flux of the grid balance at its height, φ_p = (B̄_z/ρ̄)(y_p), from
   the row profiles the paper's balance gives (``magnetohydrostatic_bz``);
2. the positions are relaxed towards ∂E/∂x_p = 0 by damped leapfrog ("dynamic relaxation":
   v ← d (v + Δt a), d = ``DAMPING``) for ``STEPS`` steps at a Courant number ``COURANT`` of
   the fastest wave. Each step removes 1 − d² of the kinetic energy; the slow Rayleigh–Taylor
   mode (γ² ≈ 0.002) is overdamped and grows by less than 1 % meanwhile.

The relaxation is stopped after a fixed number of steps, not run to convergence: a particle that
reaches a wall under damping is caught in the cusp of the mirror-symmetric energy there (zero
pressure force on the wall, gravity pressing it down: the wall carries it) and, run long enough,
the bottom rows slowly settle onto the wall. ``residual`` measures what is left.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from .. import neighbors
from ..schemes.adiabatic import reflect_and_wrap
from ..schemes.energy import total_acceleration

STEPS = 600
DAMPING = 0.9
COURANT = 0.5


def relax(config, params, x, flux, c_max: float, steps: int = STEPS, species=None):
    """Positions ``[n, 2]`` relaxed towards the discrete equilibrium −∂E/∂x_p = 0.

    Args:
        config, params: the scene's ``AdiabaticConfig`` (``forces="energy"``) and parameters.
        x: loaded positions ``[n, 2]``; flux: φ_p ``[n]`` or ``None``.
        c_max: the fastest wave speed (c_s), which sets the relaxation step Δt = COURANT / c_max.
        species: the two-fluid labels of a short-range law, or ``None``. With a short-range force
            its pair energy is part of E, on a neighbour list kept up to date as the particles
            move (after an overflow the relaxation is redone on a larger list: no pair is missed).
    """
    dt = jnp.asarray(COURANT / c_max, x.dtype)
    spec = config.sr_neighbors
    nbrs0 = neighbors.allocate(spec, x) if config.has_short_range else None

    @jax.jit
    def run(x, nbrs):
        def body(_, c):
            x, v, nbrs = c
            if config.has_short_range:
                nbrs = neighbors.update(spec, nbrs, x)
            a, _ = total_acceleration(config, params, x, flux, None, nbrs, species)
            v = DAMPING * (v + dt * a)
            x, v = reflect_and_wrap(config.grid, x + dt * v, v)
            return x, v, nbrs

        x, _, nbrs = jax.lax.fori_loop(0, steps, body, (x, jnp.zeros_like(x), nbrs))
        return x, nbrs

    while True:
        out, nbrs = run(x, nbrs0)
        if nbrs is None or not bool(neighbors.overflowed(nbrs)):
            return out
        nbrs0 = neighbors.reallocate(spec, nbrs0, x)


def residual(config, params, x, flux, species=None) -> dict:
    """The acceleration left at rest, in units of g: ``max`` and ``rms`` of |a_p| over all
    particles, ``max_x`` of |a_x|, and ``row_rms`` ``[ny + 1]``: rms |a_p| of the particles whose
    nearest node row is j (NaN where none is)."""
    nbrs = neighbors.allocate(config.sr_neighbors, x) if config.has_short_range else None
    a, _ = jax.jit(total_acceleration, static_argnums=0)(config, params, x, flux, None, nbrs, species)
    a = np.asarray(a, np.float64) / float(params.g)
    mag = np.hypot(a[:, 0], a[:, 1])
    row = np.rint(np.asarray(x[:, 1])).astype(int)
    count = np.bincount(row, minlength=config.grid.ny + 1)
    sq = np.bincount(row, mag**2, minlength=config.grid.ny + 1)
    with np.errstate(invalid="ignore", divide="ignore"):
        row_rms = np.sqrt(sq / count)
    return {"max": float(mag.max()), "rms": float(np.sqrt(np.mean(mag**2))),
            "max_x": float(np.abs(a[:, 0]).max()), "row_rms": row_rms}
