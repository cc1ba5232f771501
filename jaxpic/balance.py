"""The magnetohydrostatic balance of a stratified scene, written once (in JAX).

A fluid held up against gravity by a frozen-in B_z obeys d/dy (p + B_z²/8π) = −ρ g + f, f an
extra upward force density (a pair law's row-mean force). On the node rows j = 0 … ny, with the
row means ρ̄_j and the scheme's central difference, the total pressure P_j satisfies

    (P_{j+1} − P_{j−1}) / 2 = −(g ρ̄_j − f̄_j),

integrated down from the top wall (P_ny given) with the first step by the trapezoid rule.
``total_pressure_rows`` is that recurrence; ``scenes.rayleigh_taylor.magnetohydrostatic_bz``
(NumPy, float64, at scene build) and ``growth.balanced_setup`` (JAX, differentiable in the
params) both call it.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np


def total_pressure_rows(top, load):
    """P_j ``[ny + 1]`` from the top wall's ``top`` = P_ny and the row load ``[ny + 1]``
    g ρ̄_j − f̄_j (force per unit area per row): P_{ny−1} = P_ny + (load_ny + load_{ny−1})/2,
    then P_{j−1} = P_{j+1} + 2 load_j. Pure JAX (differentiable, jit-able)."""
    ny = load.shape[0] - 1
    below = top + 0.5 * (load[ny] + load[ny - 1])  # trapezoid first step

    def down(carry, j):  # P_{j−1} = P_{j+1} + 2 (g ρ̄_j − f̄_j)
        p_above, p_here = carry
        p_below = p_above + 2.0 * load[j]
        return (p_here, p_below), p_below

    _, rest = jax.lax.scan(down, (top, below), jnp.arange(ny - 1, 0, -1))
    return jnp.concatenate([rest[::-1], jnp.stack([below, top])])


def total_pressure_rows_host(top: float, load) -> np.ndarray:
    """``total_pressure_rows`` for host float64 values (a scene's build), in float64 whatever
    the process's ``jax_enable_x64``."""
    with jax.enable_x64(True):
        return np.asarray(_total_pressure_rows_jit(jnp.asarray(top, jnp.float64),
                                                   jnp.asarray(load, jnp.float64)))


_total_pressure_rows_jit = jax.jit(total_pressure_rows)  # compiled once per row count, not per scene
