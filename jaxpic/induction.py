"""The ideal induction equation ∂B/∂t = ∇×(v×B) and the two-step Lax scheme of eqs. 5 and 9.

With in-plane flow (v_x, v_y) and ∂_z = 0 the components separate:

* ∂_t B_z = −∇·(v B_z): B_z/ρ is carried with the fluid (flux form, central differences);
* ∂_t B_x = ∂_y E, ∂_t B_y = −∂_x E with E = v_x B_y − v_y B_x = (v×B)_z.

Walls are perfect conductors: B_x and B_z even, B_y odd (B_y = 0 on the wall).
"""

from __future__ import annotations

import jax.numpy as jnp

from .grid import EVEN, ODD, ddx, ddy, neighbour_average

PARITY = {"x": EVEN, "y": ODD, "z": EVEN}


def curl_v_cross_b(v, b, components: str):
    """∇×(v×B) for the stored components; ``v`` is ``[2, nx, ny + 1]``, ``b`` ``[c, nx, ny + 1]``."""
    out = [None] * len(components)
    if "z" in components:
        bz = b[components.index("z")]
        out[components.index("z")] = -ddx(v[0] * bz) - ddy(v[1] * bz, ODD)
    if "x" in components:
        ix, iy = components.index("x"), components.index("y")
        e = v[0] * b[iy] - v[1] * b[ix]  # odd at the walls
        out[ix] = ddy(e, ODD)
        out[iy] = -ddx(e)
    return jnp.stack(out)


def lax_average(b, components: str):
    """⟨B⟩ of eq. 5, each component with its own wall parity."""
    return jnp.stack([neighbour_average(b[i], PARITY[c]) for i, c in enumerate(components)])


def lax_half_step(b, v, components: str, dt):
    """B^{n+1/2} = ⟨B^n⟩ + (Δt/2) ∇×(v_f^n × B^n), eq. 5."""
    return lax_average(b, components) + 0.5 * dt * curl_v_cross_b(v, b, components)


def lax_full_step(b, b_half, v_half, components: str, dt):
    """B^{n+1} = B^n + Δt ∇×(v_f^{n+1/2} × B^{n+1/2}), eq. 9."""
    return b + dt * curl_v_cross_b(v_half, b_half, components)
