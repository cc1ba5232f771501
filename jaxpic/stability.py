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


def check_incompressible_time_step(dt: float, buoyancy_frequency: float, v_max: float) -> float:
    """The incompressible θ-scheme's limits: it has no sound speed, so no Courant limit on c.

    What remains is explicit: particles carry the density, so the buoyancy (interfacial-wave)
    oscillation is advanced by leapfrog in the particle positions, stable only for N Δt < 2
    with N = sqrt(|g| max ρ'/ρ) the largest buoyancy frequency; and a particle must not cross
    more than a cell per step, |v|_max Δt < 1, for the grid transfer to see it move.

    Returns:
        N Δt.
    """
    nd, vd = float(buoyancy_frequency) * float(dt), float(v_max) * float(dt)
    if nd >= COURANT_LIMIT:
        raise ValueError(
            f"dt = {dt:g} gives N dt = {nd:.2f} >= {COURANT_LIMIT:g} (buoyancy frequency "
            f"N = {buoyancy_frequency:.3g}): the interfacial wave's leapfrog is unstable. "
            f"Use dt < {COURANT_LIMIT / buoyancy_frequency:.3g}.")
    if vd >= 1.0:
        raise ValueError(f"dt = {dt:g} moves the fastest particle (|v| = {v_max:.3g}) "
                         f"{vd:.2f} >= 1 cell per step; use dt < {1.0 / v_max:.3g}.")
    return nd
