"""Time-step limits of the explicit schemes, checked when a scene is built.

The adiabatic scheme is leapfrog in time with central differences in space, so a wave of the
fastest speed c_max is stable only for Courant numbers C = c_max Δt/Δ below 2. Measured on the
paper's Rayleigh–Taylor scene (CIC, c_max = 6.5 at the bottom wall): C = 1.3 (Δt = 0.2) runs
and keeps the growth rate within 1 %, C = 1.9 (Δt = 0.3) goes non-finite at t ≈ 65 and
C = 2.6 (Δt = 0.4) at t ≈ 7. So C ≥ 2 is refused and C > 1.5 warned about.
"""

from __future__ import annotations

import warnings

COURANT_LIMIT = 2.0
COURANT_WARN = 1.5


def courant_number(c_max: float, dt: float) -> float:
    """C = c_max Δt / Δ (Δ = 1)."""
    return float(c_max) * float(dt)


def check_time_step(dt: float, c_max: float) -> float:
    """Refuse ``dt`` when the fastest wave (speed ``c_max``, c_s) makes C ≥ 2; warn above 1.5.

    Returns:
        the Courant number.
    """
    c = courant_number(c_max, dt)
    if c >= COURANT_LIMIT:
        raise ValueError(
            f"dt = {dt:g} gives a Courant number c_max dt = {c:.2f} >= {COURANT_LIMIT:g} "
            f"(fastest wave c_max = {c_max:.3g} c_s): the leapfrog step is unstable. "
            f"Use dt < {COURANT_LIMIT / c_max:.3g}; dt <= {COURANT_WARN / c_max:.3g} is safe."
        )
    if c > COURANT_WARN:
        warnings.warn(f"dt = {dt:g} gives a Courant number {c:.2f} > {COURANT_WARN:g} "
                      f"(c_max = {c_max:.3g}): runs at this dt have gone non-finite; "
                      f"dt <= {COURANT_WARN / c_max:.3g} is safe.", stacklevel=3)
    return c
