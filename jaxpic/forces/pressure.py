"""Adiabatic equation of state and the pressure acceleration, paper eq. 1."""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from ..grid import EVEN, ODD, ddx, ddy, pad_y

PRESSURE_FILTERS = ("none", "compensated")
FILTER_REACH = {"none": 0, "compensated": 2}  # columns each side a filtered node reads


def adiabatic_pressure(rho, p0, rho0, gamma):
    """p = p0 (ρ/ρ0)^γ (eq. 1), node-wise; ρ in particles per cell, p in units of ρ̄ c_s²."""
    return p0 * (jnp.maximum(rho, 0.0) / rho0) ** gamma


def pressure_density(rho, kind: str):
    """ρ as the gas pressure of eq. 1 sees it: ``rho`` itself (``"none"``, the paper's), or
    ``"compensated"``: a binomial pass (¼, ½, ¼) and its compensation (−¼, 3/2, −¼) along x
    (periodic) and along y (mirror ghosts, even), which passes a wave of kΔ as
    (1 − sin⁴(kΔ/2)) per axis: 0.993 at kΔ = 0.59 (m = 3 on 32 cells), 0.979 at 0.79, 0 at the
    grid scale (kΔ = π). The grid-scale part of ρ it removes is what a pair liquid's short-range
    order aliases onto; the unfiltered pressure feeds it back and heats the liquid
    (docs/sweeps-and-fits.md #liquid-heating). The x passes keep each row's sum; the y passes
    mix neighbouring rows, so a scene builds its balance from this filtered pressure itself."""
    if kind == "none":
        return rho
    for c in (0.25, -0.25):
        rho = c * (jnp.roll(rho, 1, axis=0) + jnp.roll(rho, -1, axis=0)) + (1.0 - 2.0 * c) * rho
        g = pad_y(rho, EVEN)
        rho = c * (g[:, 2:] + g[:, :-2]) + (1.0 - 2.0 * c) * rho
    return rho


def pressure_density_host(rho, kind: str) -> np.ndarray:
    """``pressure_density`` of a host array, in float64 whatever the process's
    ``jax_enable_x64`` (a scene's balance at build)."""
    with jax.enable_x64(True):
        return np.asarray(pressure_density(jnp.asarray(rho, jnp.float64), kind))


def pressure_acceleration(p, rho):
    """F_pr = −∇p/ρ (eq. 1) at the nodes: ``[2, nx, ny + 1]`` (x even, y odd at the walls)."""
    inv = inverse_density(rho)
    return jnp.stack([-ddx(p) * inv, -ddy(p, EVEN) * inv])


def inverse_density(rho):
    """1/ρ, and 0 on nodes no particle reaches (so they get no acceleration); grad-safe."""
    return jnp.where(rho > 0, 1.0 / jnp.where(rho > 0, rho, 1.0), 0.0)


PARITY = (EVEN, ODD)  # wall parities of an in-plane vector (x, y)
