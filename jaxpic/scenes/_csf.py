"""The surface-tension knobs every scene shares: ``sigma``, ``epsilon``, ``csf_iteration``,
``csf_smoothing``, checked before anything runs, and the capillary time-step limit.

σ = 0 (the default) compiles no CSF at all: the configuration's ``csf`` stays ``None`` and the
step is the one without surface tension, operation for operation (a test reads the jaxpr). A
user who wants d/dσ at σ = 0 builds the configuration with ``with_csf`` and passes σ = 0.
"""

from __future__ import annotations

import dataclasses
import warnings

import jax.numpy as jnp
import numpy as np

from ..forces.csf import ITERATIONS, CSFConfig, CSFParams, capillary_time_step

# Measured limits, as multiples of BKZ's explicit Δt_σ = (⟨ρ⟩Δ³/2πσ)^{1/2}, past which a
# variant is refused (see README "surface tension"): the explicit force is refused past BKZ's own
# limit.
REFUSE_FACTOR = {"explicit": 1.0, "implicit": 4.0}
# The filter before n̂ and κ: s 1-2-1 passes, optionally compensated (``jaxpic.forces.csf``).
CSF_FILTERS = ("binomial", "compensated")
DEFAULT_CSF_RELAX = 0.7


def check_csf(*, sigma: float, epsilon: float, csf_iteration: str, csf_smoothing: int,
              scheme: str = "adiabatic"):
    """Refuse bad surface-tension settings with the parameter's name and what is allowed."""
    if not (np.isfinite(sigma) and sigma >= 0):
        raise ValueError(f"sigma must be a finite number >= 0; got {sigma!r}.")
    if not (np.isfinite(epsilon) and 0 < epsilon < 1):
        raise ValueError(f"epsilon must lie in (0, 1) (the threshold |∇ρ| >= epsilon·[ρ] per "
                         f"cell of eq. 22); got {epsilon!r}.")
    if csf_iteration not in ITERATIONS:
        raise ValueError(f"csf_iteration must be one of {', '.join(ITERATIONS)}; got "
                         f"{csf_iteration!r}.")
    if csf_iteration == "implicit" and scheme == "adiabatic":
        raise ValueError("csf_iteration='implicit' (the inner iteration of eq. 23) needs the "
                         "incompressible scheme; the adiabatic scheme takes 'explicit'.")
    if not (isinstance(csf_smoothing, int) and 0 <= csf_smoothing <= 16):
        raise ValueError(f"csf_smoothing must be an integer in [0, 16]; got {csf_smoothing!r}.")


def check_capillary_time_step(dt: float, mean_density: float, sigma: float,
                              iteration: str) -> float:
    """Refuse ``dt`` past the capillary limit of the CSF variant in use; returns Δt_σ."""
    limit = capillary_time_step(mean_density, sigma)
    factor = REFUSE_FACTOR.get(iteration, 1.0)
    if dt > factor * limit:
        raise ValueError(
            f"dt = {dt:g} exceeds the capillary time-step limit of {iteration} CSF: "
            f"dt < {factor:g} (⟨ρ⟩Δ³/2πσ)^(1/2) = {factor * limit:.4g} (⟨ρ⟩ = {mean_density:.4g}, "
            f"sigma = {sigma:g}). Lower dt or sigma.")
    if dt > 0.8 * factor * limit:
        warnings.warn(f"dt = {dt:g} is within 20 % of the capillary limit {factor * limit:.4g} "
                      f"of {iteration} CSF.", stacklevel=3)
    return limit


def with_csf(config, params, csf_config: CSFConfig, *, sigma, epsilon, jump):
    """``(config, params)`` with the CSF force switched on (σ, ε, [ρ] as params)."""
    dtype = params.dt.dtype
    a = lambda v: jnp.asarray(v, dtype)  # noqa: E731
    return (dataclasses.replace(config, csf=csf_config),
            dataclasses.replace(params, csf=CSFParams(sigma=a(sigma), epsilon=a(epsilon),
                                                      jump=a(abs(jump)))))


def apply_csf(config, params, *, sigma, epsilon, csf_iteration, csf_smoothing, jump,
              mean_density, dt, scheme="adiabatic", csf_filter="binomial"):
    """Check the knobs and the time step; switch CSF on when σ > 0 (``csf_filter``: one of
    ``CSF_FILTERS``, ``"compensated"`` adds the compensating pass after the 1-2-1 passes).

    Returns:
        ``(config, params, theory_extras)``: ``theory_extras`` holds ``capillary_dt_limit``.
    """
    check_csf(sigma=sigma, epsilon=epsilon, csf_iteration=csf_iteration,
              csf_smoothing=csf_smoothing, scheme=scheme)
    if csf_filter not in CSF_FILTERS:
        raise ValueError(f"csf_filter must be one of {', '.join(CSF_FILTERS)}; got {csf_filter!r}.")
    if sigma == 0:
        return config, params, {}
    if jump == 0:
        raise ValueError("sigma > 0 needs two different densities (the jump [ρ] of eq. 22).")
    limit = check_capillary_time_step(dt, mean_density, sigma, csf_iteration)
    config, params = with_csf(config, params, CSFConfig(csf_smoothing, csf_iteration,
                                                        compensate=csf_filter == "compensated"),
                              sigma=sigma, epsilon=epsilon, jump=jump)
    return config, params, {"capillary_dt_limit": limit}


def csf_settings(sigma, epsilon, csf_iteration, csf_smoothing) -> dict:
    return dict(sigma=sigma, epsilon=epsilon, csf_iteration=csf_iteration,
                csf_smoothing=csf_smoothing)


def mean_density_across(rho_a: float, rho_b: float) -> float:
    """⟨ρ⟩ of the capillary limit: the average of the two densities."""
    return 0.5 * (rho_a + rho_b)


def incompressible_with_csf(scene, *, sigma, epsilon, csf_iteration, csf_smoothing):
    """The incompressible RT ``scene`` with CSF switched on (σ > 0) and its theory with σ."""
    from .. import theory

    st = scene.settings
    config, params, extra = apply_csf(
        scene.config, scene.params, sigma=sigma, epsilon=epsilon, csf_iteration=csf_iteration,
        csf_smoothing=csf_smoothing, jump=st["rho2"] - st["rho1"],
        mean_density=mean_density_across(st["rho1"], st["rho2"]), dt=st["dt"],
        scheme="incompressible")
    settings = {**st, **csf_settings(sigma, epsilon, csf_iteration, csf_smoothing)}
    if sigma == 0:
        return dataclasses.replace(scene, settings=settings)
    if csf_iteration == "implicit":
        params = dataclasses.replace(params, csf_relax=jnp.asarray(DEFAULT_CSF_RELAX, params.dt.dtype))
    linear = dict(scene.theory, **extra)
    if "growth_rate" in linear:
        k = 2.0 * np.pi * scene.mode / scene.config.grid.lx
        profile = theory.TanhProfile(st["rho1"], st["rho2"], st["y_int"], st["y_size"])
        linear["growth_rate"] = theory.diffuse_incompressible(k, st["g"], profile,
                                                               scene.config.grid.ly, sigma=sigma)
    return dataclasses.replace(scene, config=config, params=params, theory=linear, settings=settings)
