"""``EnergyConserving``: the variant of the adiabatic scheme in which every force is −∂E/∂x_p of
one energy (``--set forces=energy``, or ``scheme=energy``).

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
X = ``EnergyState.grid_shift`` (zero at t = 0) moved on by Δt times the mean particle x-velocity,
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

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float, Int

from .. import neighbors
from ..grid import owned
from ..interp import Shape, deposit, stencil
from .base import register
from .kernels import pair_accelerations, reflect_and_wrap, relaxation, with_neighbors
from .particle import AbstractParticleScheme, AdiabaticParams

# The quiet start of a stratified scene (``relax``): damped leapfrog for STEPS steps at a
# Courant number COURANT of the fastest wave, velocities damped by DAMPING each step.
STEPS = 600
DAMPING = 0.9
COURANT = 0.5


class EnergyState(eqx.Module):
    """The scanned carry of the energy-conserving scheme.

    Args:
        x: particle positions at t^n, ``[n, 2]``, cells.
        v: particle velocities at t^{n−1/2}, ``[n, 2]``, c_s.
        b: B_z deposited from the fluxes at x^n ``[1, nx, ny + 1]`` (kept for diagnostics,
            snapshots and files), or ``None`` for a hydrodynamic scene.
        t: time t^n, Δ/c_s.
        step: step count n.
        flux: with B_z, each particle's frozen-in flux φ_p = B_z/ρ ``[n]``; else ``None``.
        dissipated: with ν-relaxation, the kinetic energy removed by eq. 6 since t = 0 (a
            scalar); else ``None``.
        grid_shift: the grid's offset X along x, cells, which follows the centre of mass (a
            scalar).
        neighbors: the short-range force's neighbour list, or ``None``.
        species: each particle's fluid label ``[n]`` for a two-fluid pair law, or ``None``.
        mass: each slot's mass ``[n]``, 1 or 0 (``jaxpic.slabs``: halo copies and empty slots
            carry no energy), or ``None``: every particle 1.
    """

    x: Float[Array, "n 2"]
    v: Float[Array, "n 2"]
    b: Float[Array, "c nx ny1"] | None
    t: Float[Array, ""]
    step: Int[Array, ""]
    flux: Float[Array, " n"] | None = None
    dissipated: Float[Array, ""] | None = None
    grid_shift: Float[Array, ""] | None = None
    neighbors: neighbors.Neighbors | None = None
    species: Float[Array, " n"] | None = None
    mass: Float[Array, " n"] | None = None


def internal_energy(rho, params: AdiabaticParams):
    """e(ρ) = p(ρ)/(γ − 1) = p0 (ρ/ρ0)^γ/(γ − 1): internal energy per unit area, node-wise."""
    return params.p0 * (jnp.maximum(rho, 0.0) / params.rho0) ** params.gamma / (params.gamma - 1.0)


def grid_positions(x, shift):
    """Positions relative to the grid, which sits shifted by X = ``shift`` cells along x."""
    return x if shift is None else jnp.concatenate([x[:, :1] - shift, x[:, 1:]], axis=1)


def particle_sum(grid, a, mass=None):
    """Σ of ``a`` ``[n, …]`` over every particle (and its other axes): with ``mass``, over the
    slots of mass 1, on ``jaxpic.slabs``' devices (``grid.device_axis``) summed over them (a
    ``psum``, never differentiated through)."""
    if mass is None:
        return jnp.sum(a)
    total = jnp.sum(a * mass.reshape(mass.shape + (1,) * (a.ndim - 1)))
    return total if grid.device_axis is None else jax.lax.psum(total, grid.device_axis)


def particle_mean(grid, a, mass=None):
    """The mean of ``a`` ``[n]`` over every particle (``particle_sum``)."""
    if mass is None:
        return jnp.mean(a)
    return particle_sum(grid, a, mass) / particle_sum(grid, mass, mass)


def energy_terms(config, params: AdiabaticParams, x, flux=None, shift=None, mass=None) -> dict:
    """The terms of E(x) as a dict of scalars, named as ``diagnose`` names its energies.

    Args:
        x: particle positions ``[n, 2]``, cells (y inside ``[0, ny]``).
        flux: per-particle magnetic flux φ_p = B_z/ρ ``[n]`` (Gaussian units × cell area per
            particle), or ``None`` for a hydrodynamic scene.
        shift: the grid's offset X along x, cells (``EnergyState.grid_shift``; ``None``: 0).
        mass: each slot's mass ``[n]`` (``EnergyState.mass``), or ``None``: every particle 1.

    Returns:
        ``thermal_energy`` (Σ w e(ρ)), ``potential_energy`` (g Σ y_p) and, with B_z,
        ``magnetic_energy`` (Σ w B_z²/8π of the deposited field); code units of paper §III.
        On a device's block of columns (``Grid.ghosts``, ``jaxpic.slabs``) they are its part of
        E: its own nodes and its own particles, so that the parts sum to E with each node
        counted once; the deposits are the totals (``grid.summed``, no ``psum``), and
        ``jax.grad`` of a part, through the transposes of the ghost exchanges, hands each device
        the derivative of the whole E by its own positions.
    """
    grid = config.grid
    st = stencil(grid, grid_positions(x, shift), config.shape, mass)
    node_sum = lambda f: jnp.sum(owned(grid, w * f))  # noqa: E731
    w = grid.trapezoid_weights(x.dtype)
    y = x[:, 1] if mass is None else mass * x[:, 1]
    terms = {
        "thermal_energy": node_sum(internal_energy(deposit(grid, st), params)),
        "potential_energy": params.g * jnp.sum(y),
    }
    if config.field:
        terms["magnetic_energy"] = node_sum(deposit(grid, st, flux) ** 2) / (8.0 * math.pi)
    return terms


def _energy_and_terms(x, config, params, flux, shift, mass):
    terms = energy_terms(config, params, x, flux, shift, mass)
    return sum(terms.values()), terms


def acceleration(config, params: AdiabaticParams, x, flux=None, shift=None, mass=None):
    """a_p = −dE/dx_p ``[n, 2]`` (particle mass 1), and the terms of E at ``x``.

    The grid moves with the centre of mass, X(x) = X_0 + (1/N) Σ_q (x_q − x_q(0)) along x, so E
    depends on x only through x_p − X in x: E is invariant under every shift along x, not only
    whole cells. The total derivative is dE/dx_p = ∂E/∂x_p + (1/N) ∂E/∂X with ∂E/∂X =
    −Σ_q ∂E/∂x_q, i.e. the partial gradient with its mean over the particles removed along x.
    So Σ_p a_x = 0 exactly (Noether: x-momentum is conserved to round-off). With ``mass`` the
    mean is over the slots of mass 1 (on slabs, of every device: ``particle_mean``).
    """
    grad, terms = jax.grad(_energy_and_terms, has_aux=True)(x, config, params, flux, shift, mass)
    mean = particle_mean(config.grid, grad[:, 0], mass)
    grad = jnp.concatenate([grad[:, :1] - mean, grad[:, 1:]], axis=1)
    return -grad, terms


def total_acceleration(config, params: AdiabaticParams, x, flux=None, shift=None,
                       nbrs=None, species=None, mass=None):
    """−dE/dx_p ``[n, 2]`` of the whole E, and the grid terms of E: the grid part as in
    ``acceleration`` and, with a short-range force, the pair forces −∂E_sr/∂x_p on the list
    ``nbrs`` (valid at ``x``; ``species`` the two-fluid labels or ``None``). The pair forces sum
    to zero (Newton's third law), so Σ_p a_x = 0 still holds."""
    a, terms = acceleration(config, params, x, flux, shift, mass)
    if config.has_short_range:
        a = a + pair_accelerations(config, params, x, nbrs, species)
    return a, terms


def magnetic_field(config, x, flux, shift=None, mass=None):
    """B_z on the nodes deposited from the particle fluxes: ``[1, nx, ny + 1]``."""
    st = stencil(config.grid, grid_positions(x, shift), config.shape, mass)
    return deposit(config.grid, st, flux)[None]


def books(config, params: AdiabaticParams, state: EnergyState) -> dict:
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


def relax(config, params, x, flux, c_max: float, steps: int = STEPS, species=None):
    """Positions ``[n, 2]`` relaxed towards the discrete equilibrium −∂E/∂x_p = 0.

    The paper's scheme is balanced on the grid: B_z is built node by node so that the gridded
    −∇(p + B_z²/8π)/ρ − g vanishes. Under this scheme the force is −∂E/∂x_p on each particle,
    and on the paper's row loader it is far from zero (up to 67 g with CIC, 13 g with TSC on the
    paper's scene: every row feels the node-to-node differences of its own cell). So each
    particle first carries the flux of the grid balance at its height, and the positions are
    relaxed by damped leapfrog ("dynamic relaxation": v ← d (v + Δt a), d = ``DAMPING``) for
    ``STEPS`` steps at a Courant number ``COURANT`` of the fastest wave. Each step removes
    1 − d² of the kinetic energy; the slow Rayleigh–Taylor mode (γ² ≈ 0.002) is overdamped.

    It is stopped after a fixed number of steps, not run to convergence: a particle that reaches
    a wall under damping is caught in the cusp of the mirror-symmetric energy there and, run long
    enough, the bottom rows slowly settle onto the wall. ``residual`` measures what is left.

    Args:
        config, params: the ``EnergyConserving`` scheme and its parameters.
        x: loaded positions ``[n, 2]``; flux: φ_p ``[n]`` or ``None``.
        c_max: the fastest wave speed (c_s), which sets the relaxation step Δt = COURANT / c_max.
        species: the two-fluid labels of a short-range law, or ``None``. With a short-range force
            its pair energy is part of E, on a neighbour list kept up to date as the particles
            move (after an overflow the relaxation is redone on a larger list: no pair is missed).
    """
    dt = jnp.asarray(COURANT / c_max, x.dtype)
    spec = config.sr_neighbors

    @jax.jit
    def run(x, nbrs):
        def body(_, c):
            x, v, nbrs = c
            if config.has_short_range:
                nbrs = neighbors.update(spec, nbrs, x)
            a, _ = total_acceleration(config, params, x, flux, None, nbrs, species)
            v = DAMPING * (v + dt * a)
            x, v = reflect_and_wrap(config.grid, x + dt * v, v)
            return x, v, nbrs

        x, _, nbrs = jax.lax.fori_loop(0, steps, body, (x, jnp.zeros_like(x), nbrs))
        return x, nbrs

    if not config.has_short_range:
        return run(x, None)[0]
    (out, _), _ = neighbors.run_reallocating(spec, lambda nbrs: run(x, nbrs), x,
                                             neighbors.allocate(spec, x),
                                             lambda out: bool(neighbors.overflowed(out[1])))
    return out


def residual(config, params, x, flux, species=None) -> dict:
    """The acceleration left at rest, in units of g: ``max`` and ``rms`` of |a_p| over all
    particles, ``max_x`` of |a_x|, and ``row_rms`` ``[ny + 1]``: rms |a_p| of the particles whose
    nearest node row is j (NaN where none is)."""
    nbrs = neighbors.allocate(config.sr_neighbors, x) if config.has_short_range else None
    a, _ = jax.jit(total_acceleration, static_argnums=0)(config, params, x, flux, None, nbrs, species)
    a = np.asarray(a, np.float64) / float(params.g)
    mag = np.hypot(a[:, 0], a[:, 1])
    row = np.rint(np.asarray(x[:, 1])).astype(int)
    count = np.bincount(row, minlength=config.grid.ny + 1)
    sq = np.bincount(row, mag**2, minlength=config.grid.ny + 1)
    with np.errstate(invalid="ignore", divide="ignore"):
        row_rms = np.sqrt(sq / count)
    return {"max": float(mag.max()), "rms": float(np.sqrt(np.mean(mag**2))),
            "max_x": float(np.abs(a[:, 0]).max()), "row_rms": row_rms}


@register("energy")
class EnergyConserving(AbstractParticleScheme):
    """Every force −∂E/∂x_p of one discrete energy (module docstring); CIC or TSC, B_z only, no
    CSF, pair forces coupled directly. Fields: ``AbstractParticleScheme``; knob ``nu_order``."""

    FORCES = "energy"
    QUANTITIES = {"x": "particle positions", "v": "particle velocities", "b": "magnetic field",
                  "flux": "particle fluxes", "dissipated": "relaxation dissipation"}

    def __check_init__(self):
        if self.field not in ("", "z"):
            raise ValueError(
                f"forces='energy' cannot evolve in-plane B (field={self.field!r}): only B_z is frozen "
                "into the particles as a flux B_z/rho; in-plane B needs the paper's induction step "
                "(eqs. 5, 9), so use forces='brunel'.")
        if self.shape is Shape.NGP:
            raise ValueError("forces='energy' needs shape 'cic' or 'tsc': NGP weights are piecewise "
                             "constant, so the gradient of the energy (the force) vanishes.")
        if self.csf is not None:
            raise ValueError("forces='energy' does not take CSF (sigma > 0): BKZ's force is not the "
                             "gradient of an energy of the particles; use forces='brunel'.")
        if self.short_range != "none" and self.sr_coupling != "direct":
            raise ValueError("forces='energy' takes the short-range force with sr_coupling='direct' "
                             "only: the paper's smoothing through the grid (step 4) is not the "
                             "gradient of the pair energy; use forces='brunel' for it.")

    def init(self, start, params) -> EnergyState:
        """The state at t = 0: each particle carries its flux φ_p = B_z/ρ (``start.flux``, or
        for a stratified scene the grid balance's B̄_z/ρ̄ at its height, the positions then relaxed
        to −∂E/∂x_p = 0 by ``relax``), B_z deposited from it; ν-relaxation's books start at 0."""
        dtype = start.dtype
        a = lambda q: None if q is None else jnp.asarray(q, dtype)  # noqa: E731
        zero = jnp.zeros((), dtype)
        x, flux, species = a(start.x), None, a(start.species)
        strat = start.stratified
        if self.field and start.flux is not None:
            flux = a(start.flux)
        elif self.field:
            if strat is None:
                raise ValueError("the energy scheme needs each particle's flux B_z/rho: give the "
                                 "scene's Start a flux or its stratified balance.")
            phi_rows = np.asarray(start.b)[0].mean(axis=0) / strat["rho"].mean(axis=0)
            flux = jnp.asarray(np.interp(strat["x0"][:, 1], np.arange(self.grid.ny + 1.0), phi_rows),
                               dtype)
        if strat is not None:  # relax to −∂E/∂x = 0
            x = relax(self, params, x, flux, strat["c_max"], species=species)
        x, v = self.start_velocities(start, x)
        b = magnetic_field(self, x, flux) if self.field else None
        state = EnergyState(x=x, v=a(v), b=b, t=zero, step=jnp.zeros((), jnp.int32), flux=flux,
                            dissipated=zero if self.relax else None, grid_shift=zero,
                            species=species)
        return with_neighbors(self, state)

    def start_report(self, state, start, params) -> dict:
        """A stratified start's residual acceleration (``residual``) and its equilibrium as the
        relaxed particles deposit it."""
        strat = start.stratified
        if strat is None:
            return {}
        res = residual(self, params, state.x, state.flux, state.species)
        st = stencil(self.grid, state.x, self.shape)
        rho_mean, gamma = strat["rho0"], strat["gamma"]
        rho = np.asarray(deposit(self.grid, st), np.float64)
        p = (rho_mean / gamma) * (rho / rho_mean) ** gamma
        equilibrium = {"density": rho.mean(axis=0), "pressure": p.mean(axis=0)}
        if self.field:
            bz = np.asarray(deposit(self.grid, st, state.flux), np.float64)
            equilibrium |= {"bz": bz.mean(axis=0),
                            "total_pressure": (p + bz**2 / (8.0 * math.pi)).mean(axis=0)}
        equilibrium["residual_acceleration"] = res["row_rms"]
        return {"equilibrium": equilibrium,
                "settings": {"residual_acceleration_max": res["max"],
                             "residual_acceleration_rms": res["rms"]}}

    def step(self, state: EnergyState, params: AdiabaticParams) -> EnergyState:
        """Leapfrog on E (module docstring): kick, ν-relaxation at t^n, kick, drift, X moves on."""
        config, grid = self, self.grid
        dt = params.dt
        nbrs = state.neighbors
        if config.has_short_range:
            nbrs = neighbors.update(config.sr_neighbors, nbrs, state.x)
        mass = state.mass
        a, _ = total_acceleration(config, params, state.x, state.flux, state.grid_shift, nbrs,
                                  state.species, mass)
        v_n = state.v + 0.5 * dt * a  # synchronous v^n
        dissipated = state.dissipated
        if config.relax:  # eq. 6 (of order config.nu_order), at t^n, on the synchronous velocity
            st = stencil(grid, grid_positions(state.x, state.grid_shift), config.shape, mass)
            relaxed = v_n - params.nu * relaxation(config, st, v_n, deposit(grid, st))
            dissipated = dissipated + 0.5 * particle_sum(grid, v_n**2 - relaxed**2, mass)
            v_n = relaxed
        v_new = v_n + 0.5 * dt * a
        x_new, v_new = reflect_and_wrap(grid, state.x + dt * v_new, v_new)
        # X follows the centre of mass
        shift = state.grid_shift + dt * particle_mean(grid, v_new[:, 0], mass)
        b = magnetic_field(config, x_new, state.flux, shift, mass) if config.field else None
        return EnergyState(x=x_new, v=v_new, b=b, t=state.t + dt, step=state.step + 1,
                           flux=state.flux, dissipated=dissipated, grid_shift=shift, neighbors=nbrs,
                           species=state.species, mass=mass)

    def energies(self, params, state) -> dict:
        """The terms of E (``books``): the kinetic energy of the synchronous v^n."""
        return books(self, params, state)
