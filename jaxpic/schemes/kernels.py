"""Kernels the particle schemes share: walls, fluid velocity, ν-relaxation, pair forces, and the
drifts of a step with the pair force sub-cycled between them (r-RESPA).

Neutral ground: every scheme file imports from here, none from another scheme. Each kernel
takes the scheme (for its grid, shape, field components and pair law) and plain arrays.
"""

from __future__ import annotations

import functools

import equinox as eqx
import jax
import jax.numpy as jnp

from .. import neighbors
from ..forces import adiabatic_pressure, lorentz_acceleration, pressure_acceleration
from ..forces import short_range as sr
from ..forces.csf import csf_acceleration
from ..forces.csf import reach as csf_reach
from ..forces.pressure import PARITY as VECTOR_PARITY
from ..forces.pressure import FILTER_REACH, inverse_density, pressure_density
from ..grid import Grid
from ..interp import Stencil, deposit, gather, stencil

FIELD_COMPONENTS = ("", "z", "xy", "xyz")
SR_COUPLINGS = ("grid", "direct")


def reflect_and_wrap(grid: Grid, x, v):
    """Periodic wrap in x, specular reflection at the walls y = 0 and y = ny."""
    y = x[:, 1]
    below, above = y < 0, y > grid.ly
    y = jnp.where(below, -y, jnp.where(above, 2 * grid.ly - y, y))
    vy = jnp.where(below | above, -v[:, 1], v[:, 1])
    return jnp.stack([jnp.mod(x[:, 0], grid.lx), y], axis=1), jnp.stack([v[:, 0], vy], axis=1)


@functools.partial(jax.jit, static_argnums=(0, 1))
def seeded_start(grid: Grid, shape, x, v_nodes):
    """``(x, v)`` at the start: the node velocities ``v_nodes`` ``[2, nx, ny + 1]`` gathered at
    ``x`` ``[n, 2]`` with ``shape``, then ``reflect_and_wrap``; one compiled call per grid, shape
    and particle count (eagerly, some twenty small operations each compiled in a new process)."""
    v = gather(stencil(grid, x, shape), v_nodes, VECTOR_PARITY)
    return reflect_and_wrap(grid, x, v)


def grid_acceleration(config, params, rho, b):
    """Steps 1–2 of the adiabatic scheme: the fluid acceleration ``[2, nx, ny + 1]`` on the
    nodes, −∇p/ρ + (∇×B)×B/4πρ − g ŷ [+ CSF], the normal component zero on the wall rows (the
    walls carry the load there); p from ρ filtered as ``config.pressure_filter`` says."""
    p = adiabatic_pressure(pressure_density(rho, config.pressure_filter), params.p0, params.rho0,
                           params.gamma)
    a = pressure_acceleration(p, rho)
    if config.field:
        a = a + lorentz_acceleration(b, config.field, rho)
    if config.csf is not None:
        a = a + csf_acceleration(config.csf, params.csf, rho)  # eq. 22, BKZ form
    ay = (a[1] - params.g).at[:, 0].set(0.0).at[:, -1].set(0.0)  # the walls carry the load
    return jnp.stack([a[0], ay])


def grid_acceleration_reach(config) -> int:
    """Columns each side of a node that ``grid_acceleration`` reads of ρ and B: one (the ∂_x of
    p, B_z² and B_y), three with the pressure filter (its two passes, then ∂_x), or the CSF
    force's (``jaxpic.forces.csf.reach``); 0 without grid forces."""
    if not config.grid_forces:
        return 0
    pressure = 1 + FILTER_REACH[config.pressure_filter]
    return pressure if config.csf is None else max(pressure, csf_reach(config.csf))


def fluid_velocity(config, st: Stencil, v, rho=None):
    """v_f = Σ_p S v_p / Σ_p S (steps 6, 10): ``[2, nx, ny + 1]``, zero where no particle is."""
    grid = config.grid
    if rho is None:
        dep = deposit(grid, st, jnp.concatenate([jnp.ones_like(v[:, :1]), v], axis=1))
        rho, mom = dep[0], dep[1:]
    else:
        mom = deposit(grid, st, v)
    return mom * inverse_density(rho)[None]


def relaxation(config, st: Stencil, v, rho, vf=None):
    """(1 − P)^n v ``[n, 2]``: the part of the particle velocities that ν-relaxation removes
    (eq. 6: v ← v − ν (1 − P)^n v), n = ``config.nu_order``.

    P v = v_f(x_p) is the fluid velocity (steps 6, 10) gathered back to the particles:
    P = G ρ⁻¹ Gᵀ with G the gather and Gᵀ the deposit, a symmetric mass-weighted smoother whose
    rows sum to 1, so its eigenvalues lie in [0, 1] and Σ_p (P v)_p = Σ_p v_p along x: every order
    conserves momentum and never adds kinetic energy. On a smooth flow of wave number k,
    1 − P ≈ k²/4 (TSC: deposit and gather each smooth by k²/8; CIC k²/6), so eq. 6 damps it at
    ν k²/4 per step and order n at ν (k²/4)^n, while noise and grid-scale motion (1 − P ≈ 1) go
    at ν either way.

    Args:
        rho: the density deposited on ``st`` (``[nx, ny + 1]``); vf: the fluid velocity of ``v``
            if already deposited (``[2, nx, ny + 1]``), else ``None``.
    """
    project = lambda u, f: gather(st, fluid_velocity(config, st, u, rho) if f is None else f,  # noqa: E731
                                  VECTOR_PARITY)
    d = v - project(v, vf)
    for _ in range(config.nu_order - 1):
        d = d - project(d, None)
    return d


def pair_accelerations(config, params, x, nbrs, species=None):
    """Σ_q F_s(x_p − x_q) (eq. 3) over the list ``nbrs`` (valid at ``x``): ``[n, 2]``; ``species``
    the particles' fluid labels for a two-fluid law (``PICState.species``), or ``None``.

    Refuses (``eqx.error_if``) a law whose cut-off exceeds the list's: pairs would be missed.
    """
    spec = config.sr_neighbors
    a = sr.neighbor_accelerations(config.short_range, params.sr, x, nbrs.idx,
                                  neighbors.periodic_x(spec.lx), **neighbors.pair_mask(spec, nbrs),
                                  species=species)
    too_long = sr.cutoff(config.short_range, params.sr) > spec.r_cut
    return eqx.error_if(a, too_long, "the pair law's cut-off exceeds the neighbour list's r_cut: "
                        "rebuild the scene's config with a larger sr_neighbors.r_cut.")


def node_acceleration(config, st: Stencil, rho, a_p):
    """Σ_q S a_q / ρ ``[2, nx, ny + 1]``: the mass-weighted node mean of particle accelerations
    ``a_p`` ``[n, 2]``, normal component zero on the walls (the θ-scheme's A_s of its step 2)."""
    return wall_normal_zero(deposit(config.grid, st, a_p) * inverse_density(rho)[None])


def grid_smoothed(config, st: Stencil, rho, a_p):
    """The paper's anti-aliasing of step 4: Σ_v S (Σ_q S a_q / ρ), the mass-weighted node mean of
    the particle accelerations gathered back (normal component zero on the walls)."""
    return gather(st, node_acceleration(config, st, rho, a_p), VECTOR_PARITY)


def pair_kick(config, params, x, nbrs, species=None, st: Stencil | None = None, rho=None):
    """``(a, nbrs)``: the pair acceleration a particle is kicked with at ``x`` ``[n, 2]`` (eq. 3;
    smoothed through the grid for ``sr_coupling="grid"``, step 4), and the list brought up to
    date at ``x`` (rebuilt only if a particle moved half the skin). ``st``, ``rho``: the stencil
    and density at ``x`` if the caller has them (else deposited here, for the grid coupling)."""
    nbrs = neighbors.update(config.sr_neighbors, nbrs, x)
    a = pair_accelerations(config, params, x, nbrs, species)
    if config.sr_coupling == "grid":
        if st is None:
            st = stencil(config.grid, x, config.shape)
            rho = deposit(config.grid, st)
        a = grid_smoothed(config, st, rho, a)
    return a, nbrs


def drift_substeps(config, params, x, v, nbrs, species, tau, n: int, *, midpoint: bool = False):
    """The drifts of one step of Δt = n τ, with the pair force sub-cycled between them: the inner
    loop of r-RESPA (Tuckerman, Berne & Martyna 1992, impulse splitting) in leapfrog form.

    RESPA's step is K_slow(Δt/2) [K_fast(τ/2) D(τ) K_fast(τ/2)]^n K_slow(Δt/2): slow (grid)
    half-kicks around n velocity-Verlet substeps of the fast pair force. Carried as leapfrog,
    with ``v`` the velocity of a step's last drift, the kicks that meet at a step's start merge
    into one (the scheme's own step: slow Δt, fast τ, at x^n), and those between substeps into
    K_fast(τ); what is left is this loop, D(τ) [K_fast(τ) D(τ)]^{n−1}, the list updated before
    each kick. With n = 1 it is one drift of Δt: the scheme's step as it was.

    Args:
        x, v: positions at t^n and the velocity after the step's merged kick ``[n, 2]``.
        nbrs: the neighbour list (valid at ``x``), or ``None`` without a pair force (n = 1).
        tau: the substep Δt/n.
        n: substeps (``sr_substeps``), a Python int.
        midpoint: also return ``(x, v)`` at t^{n+1/2} (the adiabatic scheme's steps 9–10:
            ``x^{n+1/2}`` and the velocity there), else ``None``. The drift across the midpoint
            is split in two halves (n odd), or the kick on it in two (n even).

    Returns:
        ``(x, v, nbrs, half)``: positions and velocity after the last drift (walls reflected,
        x wrapped after each drift), the list, and the midpoint's ``(x, v)`` or ``None``.
    """
    grid = config.grid

    def drift(x, v, h):
        return reflect_and_wrap(grid, x + h * v, v)

    def kick(x, v, nbrs):
        a, nbrs = pair_kick(config, params, x, nbrs, species)
        return v + tau * a, nbrs

    def drift_kick(carry, _):
        x, v, nbrs = carry
        x, v = drift(x, v, tau)
        return (x, *kick(x, v, nbrs)), None

    def kick_drift(carry, _):
        x, v, nbrs = carry
        v, nbrs = kick(x, v, nbrs)
        return (*drift(x, v, tau), nbrs), None

    def repeat(body, carry, m):
        return jax.lax.scan(body, carry, None, length=m)[0] if m > 0 else carry

    if not midpoint:
        x, v, nbrs = repeat(drift_kick, (x, v, nbrs), n - 1)
        return (*drift(x, v, tau), nbrs, None)
    m = n // 2
    if n % 2:  # D(τ) [K D]^(m−1) K, then D(τ) split at the midpoint, then [K D]^m
        x, v, nbrs = repeat(drift_kick, (x, v, nbrs), m)
        half = drift(x, v, 0.5 * tau)
        x, v = drift(*half, 0.5 * tau)
    else:  # [D K]^(m−1) D, the kick on the midpoint (half of it there), D, [K D]^(m−1)
        x, v, nbrs = repeat(drift_kick, (x, v, nbrs), m - 1)
        x, v = drift(x, v, tau)
        a, nbrs = pair_kick(config, params, x, nbrs, species)
        half = (x, v + 0.5 * tau * a)
        x, v = drift(x, v + tau * a, tau)
        m -= 1
    x, v, nbrs = repeat(kick_drift, (x, v, nbrs), m)
    return x, v, nbrs, half


def with_neighbors(config, state):
    """``state`` with a neighbour list allocated at its positions, if the scheme has a pair force."""
    if not config.has_short_range:
        return state
    return eqx.tree_at(lambda s: s.neighbors, state, neighbors.allocate(config.sr_neighbors, state.x),
                       is_leaf=lambda n: n is None)


def wall_normal_zero(u):
    """A node vector field ``[2, nx, ny + 1]`` with its normal component zero on the wall rows."""
    return u.at[1, :, 0].set(0.0).at[1, :, -1].set(0.0)
