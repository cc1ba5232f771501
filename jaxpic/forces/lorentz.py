"""Lorentz acceleration F_B = (∇×B)×B / 4πρ, paper eq. 2 (Gaussian units).

B lives on the nodes as the components a scene needs (``"z"``, ``"xy"`` or ``"xyz"``). The
B_z part is written as −∇(B_z²/8π)/ρ, the same force in conservative form: its discrete
gradient is the one the magnetohydrostatic balance of the Rayleigh–Taylor scene is built with,
so that balance holds exactly on the grid. The in-plane part uses J_z = ∂_x B_y − ∂_y B_x:
F = J_z ẑ × B_⊥ / 4πρ = J_z (−B_y, B_x) / 4πρ.
"""

from __future__ import annotations

import math

import jax.numpy as jnp

from ..grid import EVEN, ddx, ddy
from .pressure import inverse_density


def magnetic_pressure(b, components: str):
    """B²/8π on the nodes ``[nx, ny + 1]``."""
    return sum(b[i] ** 2 for i in range(len(components))) / (8.0 * math.pi)


def lorentz_acceleration(b, components: str, rho):
    """``[2, nx, ny + 1]`` acceleration of the field ``b`` ``[len(components), nx, ny + 1]``."""
    inv = inverse_density(rho)
    ax = jnp.zeros_like(rho)
    ay = jnp.zeros_like(rho)
    if "z" in components:
        pz = b[components.index("z")] ** 2 / (8.0 * math.pi)
        ax = ax - ddx(pz)
        ay = ay - ddy(pz, EVEN)
    if "x" in components:
        bx, by = b[components.index("x")], b[components.index("y")]
        jz = ddx(by) - ddy(bx, EVEN)  # even at the walls
        ax = ax - jz * by / (4.0 * math.pi)
        ay = ay + jz * bx / (4.0 * math.pi)
    return jnp.stack([ax * inv, ay * inv])
