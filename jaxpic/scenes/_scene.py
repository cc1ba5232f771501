"""What every scene returns: the compiled configuration, the parameters and the initial state."""

from __future__ import annotations

import dataclasses
from typing import Any

import jax.numpy as jnp
import numpy as np

from ..interp import Shape
from ..schemes.adiabatic import AdiabaticConfig, AdiabaticParams, PICState
from ..schemes.energy import magnetic_field

DTYPES = {"float32": jnp.float32, "float64": jnp.float64}


@dataclasses.dataclass(frozen=True)
class Scene:
    """A ready-to-run initial condition.

    Attributes:
        name: the scene's name (``"rayleigh-taylor"``, ``"sound-wave"``, …).
        config: static configuration of the scheme (grid, shape, field components).
        params: differentiable parameters (``AdiabaticParams``).
        state: initial ``PICState``.
        settings: every scene argument as used (for files and logs).
        theory: the scene's linear theory. Rayleigh–Taylor: ``growth_rate`` (the interface
            mode of the exact compressible theory, ``jaxpic.theory.diffuse_compressible``),
            ``growth_rate_other`` (the fastest other mode at the same k) and
            ``growth_rate_classical`` (sqrt(A g k)), per unit time. Waves: ``frequency`` (rad per
            unit time; the Alfvén wave adds ``frequency_parallel`` = v_A k).
        equilibrium: gridded row profiles of the initial equilibrium (``y``, ``density``,
            ``pressure``, ``bz``), or ``None``.
        mode: the seeded x-mode number m (k = 2π m / nx), or ``None``.
    """

    name: str
    config: AdiabaticConfig
    params: AdiabaticParams
    state: Any
    settings: dict
    theory: dict
    equilibrium: dict | None = None
    mode: int | None = None


def check_positive(**values):
    for name, value in values.items():
        if not (np.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be a finite number > 0; got {value!r}.")


def check_dtype(dtype: str):
    """The JAX dtype of a scene; ``"float64"`` switches on ``jax_enable_x64`` process-wide."""
    if dtype not in DTYPES:
        raise ValueError(f"dtype must be one of {', '.join(DTYPES)}; got {dtype!r}.")
    if dtype == "float64":
        import jax

        if not jax.config.read("jax_enable_x64"):
            jax.config.update("jax_enable_x64", True)
    return DTYPES[dtype]


def check_nu(nu):
    if not (0.0 <= nu <= 1.0):
        raise ValueError(f"nu must lie in [0, 1] (eq. 6); got {nu!r}.")


def make_params(dtype, *, dt, g, gamma, p0, rho0, nu, sr=None) -> AdiabaticParams:
    check_positive(dt=dt, gamma=gamma, p0=p0, rho0=rho0)
    if not (np.isfinite(g) and g >= 0):
        raise ValueError(f"g must be a finite number >= 0 (gravity points along -y); got {g!r}.")
    check_nu(nu)
    a = lambda v: jnp.asarray(v, dtype)  # noqa: E731
    return AdiabaticParams(dt=a(dt), g=a(g), gamma=a(gamma), p0=a(p0), rho0=a(rho0), nu=a(nu), sr=sr)


def make_config(grid, shape, field, nu, forces="brunel", nu_order=1, **short_range) -> AdiabaticConfig:
    """The scheme's static configuration; ``forces`` is ``"brunel"`` (the paper's) or
    ``"energy"``; ``nu_order`` the order of the ν-relaxation; ``short_range`` holds the
    short-range force's fields (``ShortRangeSetup``)."""
    return AdiabaticConfig(grid=grid, shape=Shape.parse(shape), field=field, relax=nu != 0,
                           nu_order=nu_order, forces=forces, **short_range)


def make_state(config, x, v, b, dtype, flux=None, species=None) -> PICState:
    """The ``PICState`` at t = 0 (without a neighbour list: ``_short_range.with_neighbors``).

    With ``forces="energy"`` and B_z, ``flux`` (φ_p = B_z/ρ per particle, ``[n]``) is the state
    and ``b`` is deposited from it (``b`` is ignored); ν-relaxation starts its dissipation at 0.
    ``species``: the particles' fluid labels for a two-fluid pair law, or ``None``.
    """
    a = lambda q: None if q is None else jnp.asarray(q, dtype)  # noqa: E731
    zero = jnp.zeros((), dtype)
    if config.forces == "energy":
        x, flux = a(x), a(flux) if config.field else None
        b = magnetic_field(config, x, flux) if config.field else None
        return PICState(x=x, v=a(v), b=b, t=zero, step=jnp.zeros((), jnp.int32), flux=flux,
                        dissipated=zero if config.relax else None, grid_shift=zero,
                        species=a(species))
    return PICState(x=a(x), v=a(v), b=a(b), t=zero, step=jnp.zeros((), jnp.int32), species=a(species))
