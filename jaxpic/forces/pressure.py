"""Adiabatic equation of state and the pressure acceleration, paper eq. 1."""

from __future__ import annotations

import jax.numpy as jnp

from ..grid import EVEN, ODD, ddx, ddy


def adiabatic_pressure(rho, p0, rho0, gamma):
    """p = p0 (ρ/ρ0)^γ (eq. 1), node-wise; ρ in particles per cell, p in units of ρ̄ c_s²."""
    return p0 * (jnp.maximum(rho, 0.0) / rho0) ** gamma


def pressure_acceleration(p, rho):
    """F_pr = −∇p/ρ (eq. 1) at the nodes: ``[2, nx, ny + 1]`` (x even, y odd at the walls)."""
    inv = inverse_density(rho)
    return jnp.stack([-ddx(p) * inv, -ddy(p, EVEN) * inv])


def inverse_density(rho):
    """1/ρ, and 0 on nodes no particle reaches (so they get no acceleration); grad-safe."""
    return jnp.where(rho > 0, 1.0 / jnp.where(rho > 0, rho, 1.0), 0.0)


PARITY = (EVEN, ODD)  # wall parities of an in-plane vector (x, y)
