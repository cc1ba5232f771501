"""The energy-conserving variant of the adiabatic scheme: every force is −∂E/∂x_p of one energy.

The paper's scheme (after Brunel et al.) computes −∇p/ρ and the Lorentz force on the grid and
gathers them: gather and deposit are adjoint, so momentum is conserved, but the force is not
the gradient of any energy of the particle positions, so the energy books do not balance. Here
one discrete energy of the positions is written down,

    E(x) = Σ_v w_v e(ρ_v) + Σ_v w_v B_v²/8π + g Σ_p y_p + E_sr(x),
    ρ_v = Σ_p S(x_v − x_p),   B_v = Σ_p φ_p S(x_v − x_p),   e(ρ) = p(ρ)/(γ − 1),
    E_sr(x) = Σ_pairs U_pq(|x_p − x_q|)   (the short-range pair energy, when the scene has one),

(w_v the trapezoid cell areas, S the particle shape, the deposits folded at the walls exactly as
the paper's scheme does) and every acceleration is a_p = −∂E/∂x_p, taken by ``jax.grad`` for
the grid terms; the pair forces are −∂E_sr/∂x_p already (``forces.short_range``, on the
neighbour list), so they join unsmoothed (``sr_coupling="direct"``): the paper's smoothing of
step 4 through the grid is not the gradient of any energy. In the
continuum this is −∇h − (φ_p/4π)∇B with h = e'(ρ) the enthalpy per particle, i.e.
−∇(p + B²/8π)/ρ for φ = B/ρ: the same physics. With in-plane flow and B = B_z ẑ the field is
frozen in, B_z/ρ is constant along each fluid element, so each particle carries its flux
φ_p = B_z/ρ from the load and B_z is deposited like the density; no induction step is needed.
In-plane B is not frozen in this way (the paper's Lax induction of eqs. 5 and 9 is required), so
this variant refuses ``field`` ``"xy"``/``"xyz"``.

The grid moves with the centre of mass along x: the deposits use x_p − X, with the grid's offset
X = ``PICState.grid_shift`` (zero at t = 0) moved on by Δt times the mean particle x-velocity,
so X(x) = (1/N) Σ_q (x_q − x_q(0)) is a function of the positions. E is then invariant under
every shift along x (a fixed grid makes it invariant under whole-cell shifts only, and its
Σ_p a_x is the grid's aliasing: the classic trade of PIC, Lewis 1970, Birdsall & Langdon §10),
and its exact gradient (``acceleration``) has Σ_p a_x = 0: x-momentum is conserved to round-off
as well as energy. With no net momentum, as in every scene here, X stays at round-off.

One step is leapfrog (kick–drift–kick with the two kicks merged), symplectic on E:

    v^n     = v^{n−1/2} + (Δt/2) a(x^n)
    v^n    ← v^n − ν (1 − P)^n v^n               (eq. 6 of order n, only with ν-relaxation on)
    v^{n+1/2} = v^n + (Δt/2) a(x^n)
    x^{n+1} = x^n + Δt v^{n+1/2}                  (reflected at the walls, wrapped in x)
    X^{n+1} = X^n + Δt ⟨v_x^{n+1/2}⟩

so H^n = ½ Σ |v^n|² + E(x^n) (with v^n the synchronous velocity) has an error that is bounded
and O(Δt²) where E is smooth, with no secular drift. ``books`` returns exactly those terms.

What it gives up and what it needs:

* **NGP has no gradient**: its weights are piecewise constant, so −∂E/∂x vanishes almost
  everywhere; ``forces="energy"`` needs CIC (force piecewise constant, jumping at cell edges) or
  TSC (force continuous). TSC is the smooth choice for energy conservation.
* **ν-relaxation breaks conservation by design**: the kinetic energy it removes at each step is
  summed into ``state.dissipated`` and reported as ``relaxation_dissipation``, so that
  ``total_energy + relaxation_dissipation`` is the conserved quantity. Per-particle fluxes can
  interpenetrate where a fluid cannot (a grid-scale interchange, rate² ≈ φ′B′/4π where the flux
  falls upward, as in the Rayleigh–Taylor scene); relaxation of order n ≥ 2 (``nu_order``)
  removes that noise while sparing the smooth modes.
"""

from __future__ import annotations

import math

import jax
import jax.numpy as jnp

from .. import neighbors
from ..interp import deposit, stencil
from .adiabatic import (AdiabaticConfig, AdiabaticParams, PICState, pair_accelerations,
                        reflect_and_wrap, relaxation)


def internal_energy(rho, params: AdiabaticParams):
    """e(ρ) = p(ρ)/(γ − 1) = p0 (ρ/ρ0)^γ/(γ − 1): internal energy per unit area, node-wise."""
    return params.p0 * (jnp.maximum(rho, 0.0) / params.rho0) ** params.gamma / (params.gamma - 1.0)


def grid_positions(x, shift):
    """Positions relative to the grid, which sits shifted by X = ``shift`` cells along x."""
    return x if shift is None else jnp.concatenate([x[:, :1] - shift, x[:, 1:]], axis=1)


def energy_terms(config: AdiabaticConfig, params: AdiabaticParams, x, flux=None, shift=None) -> dict:
    """The terms of E(x) as a dict of scalars, named as ``diagnose`` names its energies.

    Args:
        x: particle positions ``[n, 2]``, cells (y inside ``[0, ny]``).
        flux: per-particle magnetic flux φ_p = B_z/ρ ``[n]`` (Gaussian units × cell area per
            particle), or ``None`` for a hydrodynamic scene.
        shift: the grid's offset X along x, cells (``PICState.grid_shift``; ``None``: 0).

    Returns:
        ``thermal_energy`` (Σ w e(ρ)), ``potential_energy`` (g Σ y_p) and, with B_z,
        ``magnetic_energy`` (Σ w B_z²/8π of the deposited field); code units of paper §III.
    """
    grid = config.grid
    st = stencil(grid, grid_positions(x, shift), config.shape)
    w = grid.trapezoid_weights(x.dtype)
    terms = {
        "thermal_energy": jnp.sum(w * internal_energy(deposit(grid, st), params)),
        "potential_energy": params.g * jnp.sum(x[:, 1]),
    }
    if config.field:
        terms["magnetic_energy"] = jnp.sum(w * deposit(grid, st, flux) ** 2) / (8.0 * math.pi)
    return terms


def _energy_and_terms(x, config, params, flux, shift):
    terms = energy_terms(config, params, x, flux, shift)
    return sum(terms.values()), terms


def acceleration(config: AdiabaticConfig, params: AdiabaticParams, x, flux=None, shift=None):
    """a_p = −dE/dx_p ``[n, 2]`` (particle mass 1), and the terms of E at ``x``.

    The grid moves with the centre of mass, X(x) = X_0 + (1/N) Σ_q (x_q − x_q(0)) along x, so E
    depends on x only through x_p − X in x: E is invariant under every shift along x, not only
    whole cells. The total derivative is dE/dx_p = ∂E/∂x_p + (1/N) ∂E/∂X with ∂E/∂X =
    −Σ_q ∂E/∂x_q, i.e. the partial gradient with its mean over the particles removed along x.
    So Σ_p a_x = 0 exactly (Noether: x-momentum is conserved to round-off).
    """
    grad, terms = jax.grad(_energy_and_terms, has_aux=True)(x, config, params, flux, shift)
    grad = jnp.concatenate([grad[:, :1] - jnp.mean(grad[:, 0]), grad[:, 1:]], axis=1)
    return -grad, terms


def total_acceleration(config: AdiabaticConfig, params: AdiabaticParams, x, flux=None, shift=None,
                       nbrs=None, species=None):
    """−dE/dx_p ``[n, 2]`` of the whole E, and the grid terms of E: the grid part as in
    ``acceleration`` and, with a short-range force, the pair forces −∂E_sr/∂x_p on the list
    ``nbrs`` (valid at ``x``; ``species`` the two-fluid labels or ``None``). The pair forces sum
    to zero (Newton's third law), so Σ_p a_x = 0 still holds."""
    a, terms = acceleration(config, params, x, flux, shift)
    if config.has_short_range:
        a = a + pair_accelerations(config, params, x, nbrs, species)
    return a, terms


def magnetic_field(config: AdiabaticConfig, x, flux, shift=None):
    """B_z on the nodes deposited from the particle fluxes: ``[1, nx, ny + 1]``."""
    return deposit(config.grid, stencil(config.grid, grid_positions(x, shift), config.shape), flux)[None]


def energy_conserving(config: AdiabaticConfig):
    """The pure step ``step(state, params) -> state`` of the energy-conserving variant.

    The state is a ``PICState`` whose ``flux`` holds φ_p (B_z scenes), whose ``b`` is the field
    deposited from it at x^n (kept for diagnostics, snapshots and files), whose ``grid_shift`` is
    the grid's offset X (moved on with the mean particle velocity), and whose ``dissipated``
    holds the kinetic energy removed so far by ν-relaxation (when compiled).
    """
    grid = config.grid

    def step_fn(state: PICState, params: AdiabaticParams) -> PICState:
        dt = params.dt
        nbrs = state.neighbors
        if config.has_short_range:
            nbrs = neighbors.update(config.sr_neighbors, nbrs, state.x)
        a, _ = total_acceleration(config, params, state.x, state.flux, state.grid_shift, nbrs,
                                  state.species)
        v_n = state.v + 0.5 * dt * a  # synchronous v^n
        dissipated = state.dissipated
        if config.relax:  # eq. 6 (of order config.nu_order), at t^n, on the synchronous velocity
            st = stencil(grid, grid_positions(state.x, state.grid_shift), config.shape)
            relaxed = v_n - params.nu * relaxation(config, st, v_n, deposit(grid, st))
            dissipated = dissipated + 0.5 * jnp.sum(v_n**2 - relaxed**2)
            v_n = relaxed
        v_new = v_n + 0.5 * dt * a
        x_new, v_new = reflect_and_wrap(grid, state.x + dt * v_new, v_new)
        shift = state.grid_shift + dt * jnp.mean(v_new[:, 0])  # X follows the centre of mass
        b = magnetic_field(config, x_new, state.flux, shift) if config.field else None
        return PICState(x=x_new, v=v_new, b=b, t=state.t + dt, step=state.step + 1,
                        flux=state.flux, dissipated=dissipated, grid_shift=shift, neighbors=nbrs,
                        species=state.species)

    return step_fn


def books(config: AdiabaticConfig, params: AdiabaticParams, state: PICState) -> dict:
    """The energy the scheme conserves, term by term, at t^n.

    ``kinetic_energy`` is ½ Σ |v^n|² with the synchronous v^n = v^{n−1/2} + (Δt/2) a(x^n) (the
    leapfrog invariant; the half-step ½ Σ |v^{n−1/2}|² differs from it by O(Δt)); the other
    ``*_energy`` terms are those of ``energy_terms`` (``diagnose`` adds E_sr as
    ``short_range_energy``, the same for both schemes); with ν-relaxation compiled,
    ``relaxation_dissipation`` is the kinetic energy it has removed since t = 0.
    """
    nbrs = (neighbors.update(config.sr_neighbors, state.neighbors, state.x)
            if config.has_short_range else None)
    a, terms = total_acceleration(config, params, state.x, state.flux, state.grid_shift, nbrs,
                                  state.species)
    out = {"kinetic_energy": 0.5 * jnp.sum((state.v + 0.5 * params.dt * a) ** 2), **terms}
    if not config.field:
        out["magnetic_energy"] = jnp.zeros((), state.x.dtype)
    if config.relax:
        out["relaxation_dissipation"] = state.dissipated
    return out
