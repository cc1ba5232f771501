"""The surface-tension knobs every scene shares: ``sigma``, ``epsilon``, ``csf_iteration``,
``csf_smoothing``, checked before anything runs, and the capillary time-step limit.

σ = 0 (the default) compiles no CSF at all: the scheme's ``csf`` stays ``None`` and the step is
the one without surface tension, operation for operation (a test reads the jaxpr). A user who
wants d/dσ at σ = 0 builds the scheme with a ``CSFConfig`` and passes σ = 0 in its params.

``csf_physics`` returns the force as the scene's ``Physics.csf``; the scheme turns it into its
config and params (and refuses a variant it does not have: the implicit inner iteration of
eq. 23 is the incompressible scheme's).
"""

from __future__ import annotations

import warnings

import numpy as np

from ..forces.csf import ITERATIONS, CSFConfig, capillary_time_step
from ..stability import LimitWarning, refuse

# Measured limits, as multiples of BKZ's explicit Δt_σ = (⟨ρ⟩Δ³/2πσ)^{1/2}, past which a
# variant is refused (see README "surface tension"): the explicit force is refused past BKZ's own
# limit.
REFUSE_FACTOR = {"explicit": 1.0, "implicit": 4.0}
# The filter before n̂ and κ: s 1-2-1 passes, optionally compensated (``jaxpic.forces.csf``).
CSF_FILTERS = ("binomial", "compensated")


def check_csf(*, sigma: float, epsilon: float, csf_iteration: str, csf_smoothing: int):
    """Refuse bad surface-tension settings with the parameter's name and what is allowed."""
    if not (np.isfinite(sigma) and sigma >= 0):
        raise ValueError(f"sigma must be a finite number >= 0; got {sigma!r}.")
    if not (np.isfinite(epsilon) and 0 < epsilon < 1):
        raise ValueError(f"epsilon must lie in (0, 1) (the threshold |∇ρ| >= epsilon·[ρ] per "
                         f"cell of eq. 22); got {epsilon!r}.")
    if csf_iteration not in ITERATIONS:
        raise ValueError(f"csf_iteration must be one of {', '.join(ITERATIONS)}; got "
                         f"{csf_iteration!r}.")
    if not (isinstance(csf_smoothing, int) and 0 <= csf_smoothing <= 16):
        raise ValueError(f"csf_smoothing must be an integer in [0, 16]; got {csf_smoothing!r}.")


def check_capillary_time_step(dt: float, mean_density: float, sigma: float,
                              iteration: str, force: bool = False) -> float:
    """Refuse ``dt`` past the capillary limit of the CSF variant in use (``force``: warn
    loudly instead, ``jaxpic.stability.refuse``); returns Δt_σ."""
    limit = capillary_time_step(mean_density, sigma)
    factor = REFUSE_FACTOR.get(iteration, 1.0)
    if dt > factor * limit:
        refuse(f"dt = {dt:g} exceeds the capillary time-step limit of {iteration} CSF: "
               f"dt < {factor:g} (⟨ρ⟩Δ³/2πσ)^(1/2) = {factor * limit:.4g} (⟨ρ⟩ = "
               f"{mean_density:.4g}, sigma = {sigma:g}). Lower dt or sigma", force)
    elif dt > 0.8 * factor * limit:
        warnings.warn(f"dt = {dt:g} is within 20 % of the capillary limit {factor * limit:.4g} "
                      f"of {iteration} CSF.", LimitWarning, stacklevel=3)
    return limit


def csf_physics(*, sigma, epsilon, csf_iteration, csf_smoothing, jump, mean_density, dt,
                csf_filter="binomial", force=False):
    """Check the knobs and the time step; the CSF force when σ > 0 (``csf_filter``: one of
    ``CSF_FILTERS``, ``"compensated"`` adds the compensating pass after the 1-2-1 passes).

    Returns:
        ``(csf, theory_extras)``: ``csf`` is ``(CSFConfig, sigma, epsilon, jump)`` for
        ``Physics.csf``, or ``None`` at σ = 0; ``theory_extras`` holds ``capillary_dt_limit``.
    """
    check_csf(sigma=sigma, epsilon=epsilon, csf_iteration=csf_iteration, csf_smoothing=csf_smoothing)
    if csf_filter not in CSF_FILTERS:
        raise ValueError(f"csf_filter must be one of {', '.join(CSF_FILTERS)}; got {csf_filter!r}.")
    if sigma == 0:
        return None, {}
    if jump == 0:
        raise ValueError("sigma > 0 needs two different densities (the jump [ρ] of eq. 22).")
    limit = check_capillary_time_step(dt, mean_density, sigma, csf_iteration, force)
    config = CSFConfig(csf_smoothing, csf_iteration, compensate=csf_filter == "compensated")
    return (config, sigma, epsilon, jump), {"capillary_dt_limit": limit}


def csf_settings(sigma, epsilon, csf_iteration, csf_smoothing) -> dict:
    return dict(sigma=sigma, epsilon=epsilon, csf_iteration=csf_iteration,
                csf_smoothing=csf_smoothing)


def mean_density_across(rho_a: float, rho_b: float) -> float:
    """⟨ρ⟩ of the capillary limit: the average of the two densities."""
    return 0.5 * (rho_a + rho_b)
