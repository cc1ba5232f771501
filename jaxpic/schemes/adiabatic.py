"""The adiabatic MHD particle algorithm (paper §II, steps 1–12, after Brunel et al. 1981).

Particles carry mass (1 each) and momentum; density, pressure and the Lorentz force live on the
grid. One step takes ``(x^n, v^{n−1/2}, B^n)`` to ``(x^{n+1}, v^{n+1/2}, B^{n+1})``:

1. ρ^n = Σ_p S(x − x_p^n)
2. F^n = −∇p^n/ρ^n + (∇×B^n)×B^n/4πρ^n − g ŷ [+ σκ∇ρ^n/[ρ]ρ^n] on the nodes   (eqs. 1, 2, 22)
3. F_p^n = Σ_v S F^n                                                          (gather)
4. F_sp^n = Σ_q F_s(x_p^n − x_q^n) over the neighbour list (eq. 3), either deposited to the grid
   and gathered back (``sr_coupling="grid"``, the paper's anti-aliasing low-pass:
   F_sp ← Σ_v S (Σ_q S F_sq / ρ)) or added directly (``"direct"``)
5. v_p^n = v_p^{n−1/2} + (Δt/2) F_p^n                                          (eq. 4)
6. v_f^n = Σ_p S v_p^n / ρ^n                                                   (mass-weighted)
7. B^{n+1/2} = ⟨B^n⟩ + (Δt/2) ∇×(v_f^n × B^n)                                  (eq. 5)
8. v_p^{n+1/2} = v_p^n + (Δt/2) F_p^n + ν (v_f^n(x_p) − v_p^n)                  (eq. 6)
9. x^{n+1/2} = x^n + v^{n+1/2} Δt/2                                            (eq. 7)
10. v_f^{n+1/2} from (x^{n+1/2}, v^{n+1/2})                                    (eq. 8)
11. B^{n+1} = B^n + Δt ∇×(v_f^{n+1/2} × B^{n+1/2})                             (eq. 9)
12. x^{n+1} = x^{n+1/2} + v^{n+1/2} Δt/2                                       (eq. 10)

Walls: particles reflect (y → −y or 2 n_y − y, v_y → −v_y); the normal acceleration is zero
on the wall rows (the wall carries the load there), which is what lets a stratified fluid sit
still against it.

Only what the configuration asks for is compiled: with no B field and ν-relaxation off,
steps 6, 7, 10 and 11 vanish from the step; without ``csf`` the surface tension does; with
``short_range="none"`` step 4 and the neighbour list vanish (the state carries no list); with
``grid_forces=False`` steps 1–3 vanish (pure short-range dynamics, the crystal scene).
"""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp
from jaxtyping import Array, Float, Int

from .. import induction, neighbors
from ..forces import short_range as sr
from ..forces import adiabatic_pressure, lorentz_acceleration, pressure_acceleration
from ..forces.csf import CSFConfig, CSFParams, csf_acceleration
from ..forces.pressure import PARITY as VECTOR_PARITY
from ..forces.pressure import inverse_density
from ..grid import Grid
from ..interp import Shape, Stencil, deposit, gather, stencil

FIELD_COMPONENTS = ("", "z", "xy", "xyz")
FORCES = ("brunel", "energy")
SR_COUPLINGS = ("grid", "direct")


class AdiabaticConfig(eqx.Module):
    """Static choices of the adiabatic scheme: changing any field recompiles the step.

    Args:
        grid: the grid (``Grid(nx, ny)``).
        shape: particle shape function, ``Shape.CIC`` by default (``"ngp"``, ``"cic"``, ``"tsc"``).
        field: which components of B the scene stores and advances: ``""`` (hydrodynamics),
            ``"z"``, ``"xy"`` or ``"xyz"``.
        relax: compile the ν-relaxation of eq. 6 (needed for ν ≠ 0; when off, ν is ignored).
        nu_order: n ≥ 1, the order of that relaxation, v ← v − ν (1 − P)^n v with P v the fluid
            velocity gathered back to the particles (``relaxation``): n = 1 is eq. 6 as printed;
            larger n spares smooth flow (damping ∝ k^{2n}) and still removes the particle noise.
        forces: ``"brunel"`` (the paper's steps 1–12, below) or ``"energy"``: every force
            −∂E/∂x_p of one discrete energy (``jaxpic.schemes.energy``; CIC or TSC, no in-plane B).
        csf: CSF surface tension (``jaxpic.forces.csf.CSFConfig``), or ``None``: not compiled.
        short_range: the pair law of step 4, ``"none"`` or one of
            ``jaxpic.forces.short_range.LAWS`` (``"paper"``, ``"lj"``, ``"poly"``, ``"soft"``).
        sr_coupling: ``"grid"`` (deposit and gather back, the paper's) or ``"direct"``.
        sr_neighbors: the neighbour list's geometry (``jaxpic.neighbors.NeighborSpec``; its
            ``r_cut`` must cover the law's cut-off), required when the force is on.
        grid_forces: compile steps 1–3 (pressure, Lorentz force, gravity); off for pure
            short-range dynamics.
    """

    grid: Grid = eqx.field(static=True)
    shape: Shape = eqx.field(static=True, default=Shape.CIC)
    field: str = eqx.field(static=True, default="")
    relax: bool = eqx.field(static=True, default=False)
    nu_order: int = eqx.field(static=True, default=1)
    forces: str = eqx.field(static=True, default="brunel")
    csf: CSFConfig | None = eqx.field(static=True, default=None)
    short_range: str = eqx.field(static=True, default="none")
    sr_coupling: str = eqx.field(static=True, default="grid")
    sr_neighbors: neighbors.NeighborSpec | None = eqx.field(static=True, default=None)
    grid_forces: bool = eqx.field(static=True, default=True)

    def __check_init__(self):
        if self.field not in FIELD_COMPONENTS:
            raise ValueError(f"field must be one of {FIELD_COMPONENTS}; got {self.field!r}.")
        if not isinstance(self.shape, Shape):
            raise ValueError(f"shape must be a jaxpic.Shape; got {self.shape!r} (use Shape.parse).")
        if not (isinstance(self.nu_order, int) and not isinstance(self.nu_order, bool)
                and self.nu_order >= 1):
            raise ValueError(f"nu_order must be an integer >= 1; got {self.nu_order!r}.")
        if self.forces not in FORCES:
            raise ValueError(f"forces must be one of {', '.join(FORCES)}; got {self.forces!r}.")
        if self.forces == "energy" and self.field not in ("", "z"):
            raise ValueError(
                f"forces='energy' cannot evolve in-plane B (field={self.field!r}): only B_z is frozen "
                "into the particles as a flux B_z/rho; in-plane B needs the paper's induction step "
                "(eqs. 5, 9), so use forces='brunel'.")
        if self.forces == "energy" and self.shape is Shape.NGP:
            raise ValueError("forces='energy' needs shape 'cic' or 'tsc': NGP weights are piecewise "
                             "constant, so the gradient of the energy (the force) vanishes.")
        if self.forces == "energy" and self.csf is not None:
            raise ValueError("forces='energy' does not take CSF (sigma > 0): BKZ's force is not the "
                             "gradient of an energy of the particles; use forces='brunel'.")
        if self.forces == "energy" and self.short_range != "none" and self.sr_coupling != "direct":
            raise ValueError("forces='energy' takes the short-range force with sr_coupling='direct' "
                             "only: the paper's smoothing through the grid (step 4) is not the "
                             "gradient of the pair energy; use forces='brunel' for it.")
        if self.csf is not None and self.csf.iteration != "explicit":
            raise ValueError("csf_iteration='implicit' (the inner iteration of eq. 23) belongs to "
                             "the incompressible scheme; the adiabatic scheme takes 'explicit'.")
        if self.short_range != "none":
            sr.check_law(self.short_range)
            if self.sr_neighbors is None:
                raise ValueError("a short-range force needs sr_neighbors (a NeighborSpec).")
        if self.sr_coupling not in SR_COUPLINGS:
            raise ValueError(f"sr_coupling must be one of {', '.join(SR_COUPLINGS)}; "
                             f"got {self.sr_coupling!r}.")
        if self.field and not self.grid_forces:
            raise ValueError("a magnetic field needs grid_forces=True.")

    @property
    def needs_fluid_velocity(self) -> bool:
        return bool(self.field) or self.relax

    @property
    def has_short_range(self) -> bool:
        return self.short_range != "none"


class AdiabaticParams(eqx.Module):
    """Differentiable parameters (all scalars, code units of paper §III).

    Args:
        dt: time step, units of Δ/c_s.
        g: gravitational acceleration (pointing −y), units of c_s²/Δ.
        gamma: adiabatic index of the gas.
        p0: pressure at the reference density, units of (particles/cell) c_s².
        rho0: reference density of the equation of state, particles per cell.
        nu: relaxation of particle toward fluid velocity per step, eq. 6, in [0, 1].
        csf: σ, ε and [ρ] of the CSF force (``CSFParams``), or ``None`` where it is not compiled.
        sr: the pair law's parameters (``ShortRangeParams``), or ``None`` without the force.
    """

    dt: Float[Array, ""]
    g: Float[Array, ""]
    gamma: Float[Array, ""]
    p0: Float[Array, ""]
    rho0: Float[Array, ""]
    nu: Float[Array, ""]
    csf: CSFParams | None = None
    sr: sr.ShortRangeParams | None = None


class PICState(eqx.Module):
    """The scanned carry of the particle schemes.

    Args:
        x: particle positions at t^n, ``[n, 2]``, cells.
        v: particle velocities at t^{n−1/2}, ``[n, 2]``, c_s.
        b: magnetic field on the nodes, ``[len(field), nx, ny + 1]`` (Gaussian units, B²/8π is a
            pressure in code units), or ``None`` for a hydrodynamic scene.
        t: time t^n, Δ/c_s.
        step: step count n.
        flux: ``forces="energy"`` with B_z only: each particle's frozen-in flux φ_p = B_z/ρ
            ``[n]`` (``b`` is then deposited from it); else ``None``.
        dissipated: ``forces="energy"`` with ν-relaxation: kinetic energy removed by eq. 6 since
            t = 0 (a scalar); else ``None``.
        grid_shift: ``forces="energy"``: the grid's offset X along x, cells, which follows the
            centre of mass (``jaxpic.schemes.energy``; a scalar); else ``None``.
        neighbors: the short-range force's neighbour list (``jaxpic.neighbors.Neighbors``), or
            ``None`` when the scene has no short-range force.
        species: each particle's fluid, 0 (light) or 1 (heavy) ``[n]``, for a two-fluid pair law
            (χ = ``sr_cross`` > 0); else ``None``.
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


def reflect_and_wrap(grid: Grid, x, v):
    """Periodic wrap in x, specular reflection at the walls y = 0 and y = ny."""
    y = x[:, 1]
    below, above = y < 0, y > grid.ly
    y = jnp.where(below, -y, jnp.where(above, 2 * grid.ly - y, y))
    vy = jnp.where(below | above, -v[:, 1], v[:, 1])
    return jnp.stack([jnp.mod(x[:, 0], grid.lx), y], axis=1), jnp.stack([v[:, 0], vy], axis=1)


def grid_acceleration(config: AdiabaticConfig, params: AdiabaticParams, rho, b):
    """Steps 1–2: the fluid acceleration ``[2, nx, ny + 1]`` on the nodes, gravity included."""
    p = adiabatic_pressure(rho, params.p0, params.rho0, params.gamma)
    a = pressure_acceleration(p, rho)
    if config.field:
        a = a + lorentz_acceleration(b, config.field, rho)
    if config.csf is not None:
        a = a + csf_acceleration(config.csf, params.csf, rho)  # eq. 22, BKZ form
    ay = (a[1] - params.g).at[:, 0].set(0.0).at[:, -1].set(0.0)  # the walls carry the load
    return jnp.stack([a[0], ay])


def fluid_velocity(config: AdiabaticConfig, st: Stencil, v, rho=None):
    """v_f = Σ_p S v_p / Σ_p S (steps 6, 10): ``[2, nx, ny + 1]``, zero where no particle is."""
    grid = config.grid
    if rho is None:
        dep = deposit(grid, st, jnp.concatenate([jnp.ones_like(v[:, :1]), v], axis=1))
        rho, mom = dep[0], dep[1:]
    else:
        mom = deposit(grid, st, v)
    return mom * inverse_density(rho)[None]


def relaxation(config: AdiabaticConfig, st: Stencil, v, rho, vf=None):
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


def pair_accelerations(config: AdiabaticConfig, params: AdiabaticParams, x, nbrs, species=None):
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


def grid_smoothed(config: AdiabaticConfig, st: Stencil, rho, a_p):
    """The paper's anti-aliasing of step 4: Σ_v S (Σ_q S a_q / ρ), the mass-weighted node mean of
    the particle accelerations gathered back (normal component zero on the walls)."""
    a_nodes = deposit(config.grid, st, a_p) * inverse_density(rho)[None]
    a_nodes = a_nodes.at[1, :, 0].set(0.0).at[1, :, -1].set(0.0)
    return gather(st, a_nodes, VECTOR_PARITY)


def adiabatic(config: AdiabaticConfig):
    """The pure step function ``step(state, params) -> state`` of the adiabatic scheme
    (``config.forces == "energy"``: its energy-conserving variant, ``schemes/energy.py``)."""
    if config.forces == "energy":
        from .energy import energy_conserving  # imports this module

        return energy_conserving(config)
    grid = config.grid

    def step_fn(state: PICState, params: AdiabaticParams) -> PICState:
        dt = params.dt
        st = stencil(grid, state.x, config.shape)
        rho = deposit(grid, st)  # (1)
        if config.grid_forces:
            a_grid = grid_acceleration(config, params, rho, state.b)  # (2)
            a_p = gather(st, a_grid, VECTOR_PARITY)  # (3)
        else:
            a_p = jnp.zeros_like(state.x)
        nbrs = state.neighbors
        if config.has_short_range:  # (4), eq. 3
            nbrs = neighbors.update(config.sr_neighbors, nbrs, state.x)
            a_sr = pair_accelerations(config, params, state.x, nbrs, state.species)
            if config.sr_coupling == "grid":
                a_sr = grid_smoothed(config, st, rho, a_sr)
            a_p = a_p + a_sr
        v_n = state.v + 0.5 * dt * a_p  # (5)
        v_new = v_n + 0.5 * dt * a_p  # (8), before relaxation
        b = state.b
        if config.needs_fluid_velocity:
            vf = fluid_velocity(config, st, v_n, rho)  # (6)
            if config.relax:
                v_new = v_new - params.nu * relaxation(config, st, v_n, rho, vf)  # (8)
            if config.field:
                b_half = induction.lax_half_step(b, vf, config.field, dt)  # (7)
        x_half, v_new = reflect_and_wrap(grid, state.x + 0.5 * dt * v_new, v_new)  # (9)
        if config.field:
            st_half = stencil(grid, x_half, config.shape)
            vf_half = fluid_velocity(config, st_half, v_new)  # (10)
            b = induction.lax_full_step(b, b_half, vf_half, config.field, dt)  # (11)
        x_new, v_new = reflect_and_wrap(grid, x_half + 0.5 * dt * v_new, v_new)  # (12)
        return PICState(x=x_new, v=v_new, b=b, t=state.t + dt, step=state.step + 1, neighbors=nbrs,
                        species=state.species)

    return step_fn
