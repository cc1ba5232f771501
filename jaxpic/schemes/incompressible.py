r"""``Incompressible``: the incompressible θ-scheme (paper §II, steps 1–9, eqs. 11–20).

Particles carry mass (1 each), position and velocity; the grid carries the velocity U, made
divergence-free each step by a variable-density projection (``jaxpic.solvers``). There is no
equation of state and so no sound-speed limit on Δt. One step takes
``(x^n, U_p^{n−θ}, B^n)`` to ``(x^{n+1}, U_p^{n+1−θ}, B^{n+1})``:

1. ρ^n = Σ_p S(x − x_p^n);  U_v^{n−θ} = Σ_p S U_p^{n−θ} / ρ^n (mass-weighted, as the adiabatic
   scheme's fluid velocity), or the state's carried grid velocity (``grid_velocity="carried"``)
2. A_v^n = A_B^n + A_s^n − g ŷ                                                  (eq. 11)
   Gravity is *added* here: the paper's step (2) lists only the magnetic and short-range
   accelerations, and the Rayleigh–Taylor run needs −g ŷ as well. A_s^n = Σ_p S a_sp / ρ is
   the pair force of eq. 3 deposited on the nodes (``sr_coupling="grid"``, the paper's), so the
   projection of step 4 takes its compressive part into the pressure.
3. Ũ_v^n = U_v^{n−θ} + A_v^n θΔt                                               (eq. 12)
4. ∇·(ρ⁻¹∇ψ) = ∇·Ũ, U_v^n = Ũ − ρ⁻¹∇ψ, ψ = ρφ = p^{n+θ} θΔt              (eqs. 13–15)
5. B* = ⟨B^n⟩ + (Δt/2) ∇×(U_v^n × B^n)                                          (eq. 16)
6. U_v^{n+1−θ} = [U_v^n − (1 − θ) U_v^{n−θ}]/θ                                  (eq. 17)
7. U_p^{n+1−θ} = U_p^{n−θ} + Σ_v (U_v^{n+1−θ} − U_v^{n−θ}) S_pv   (FLIP)          (eq. 18)
   blended with the PIC value Σ_v U_v^{n+1−θ} S_pv by ν (ν = 0: the paper's pure FLIP);
   with ``sr_coupling="direct"`` + Δt a_sp, the pair force of eq. 3 on the particle itself
8. B^{n+1} = B^n + Δt ∇×(U_v^{n+1−θ} × B*)                                      (eq. 19)
9. x_p^{n+1} = x_p^n + Δt Σ_v S_pv U_v^{n+1−θ}  (eq. 20 as its Σ_v reads; ``push="particle"``
   uses Δt U_p^{n+1−θ} instead)                                                  (eq. 20)

**The direct coupling** kicks the particles, not the grid, and so moves them with their own
velocity U_p^{n+1−θ} (``push="particle"``): the pair force's sub-cell part lives only there
(pushed with the grid velocity, a particle would never feel it, and its kicks would pile up in
U_p). Its grid-scale part enters U_v^{n−θ} with the next deposit and is projected there: the
grid velocity stays divergence-free with either coupling. With ``sr_substeps`` = n > 1 the
direct pair force is sub-cycled (r-RESPA, ``kernels.drift_substeps``): step 7 kicks with
τ = Δt/n, step 9 is n drifts of τ with a pair kick of τ between each two, the grid step (1–8)
once per step. The grid coupling is projected with the grid forces, once per step, so it takes
n = 1 only.

In step 4 the density of ρ⁻¹∇ψ is smoothed by two (1, 2, 1) passes (``smooth``, the scene knob
``projection_smoothing``; 0 is the paper's): without it the grid's hourglass modes, which the
projection cannot see, grow under gravity (see :func:`smooth`). The passes also take
cos^{2s}(k/2) off a mode's buoyancy; ``projection_filter="compensated"`` adds one compensating
pass in x that keeps it to O(k⁴) (``compensate``; ``benchmarks/projection_filter.py``).

θ ∈ [1/2, 1]: the θ-level velocity U^n = θ U^{n+1−θ} + (1 − θ) U^{n−θ} is the divergence-free
one; θ = 1/2 (the paper's) is time-centred and keeps the energy, θ > 1/2 damps, θ < 1/2 is
unstable. Walls reflect particles; the normal grid velocity is zero on the wall rows.

The state carries the cell-centre pressure p^{n+θ} (the solver's warm start and the
snapshots' ``pressure``) and the last solve's residual max|∇·U^n| and iteration count.
"""

from __future__ import annotations

from typing import ClassVar

import equinox as eqx
import jax.numpy as jnp
from jaxtyping import Array, Float, Int

from .. import induction, neighbors, solvers
from ..forces import lorentz_acceleration
from ..forces import short_range as sr
from ..forces.csf import CSFConfig, CSFParams, csf_acceleration, csf_force
from ..forces.csf import reach as csf_reach
from ..forces.csf import smooth as csf_smooth
from ..forces.pressure import PARITY as VECTOR_PARITY
from ..forces.pressure import inverse_density
from ..grid import ODD, Grid, ddx, ddy
from ..interp import Shape, deposit, gather, stencil
from ..stability import check_precision
from .base import AbstractScheme, Start, register
from .kernels import (FIELD_COMPONENTS, SR_COUPLINGS, drift_substeps, fluid_velocity,
                      node_acceleration, pair_accelerations, reflect_and_wrap, seeded_start,
                      with_neighbors)
from .kernels import wall_normal_zero as _wall_normal_zero
from .particle import SR_SUBSTEPS_DOC, check_nu, check_positive, check_sr_substeps

GRID_VELOCITIES = ("deposited", "carried")
PROJECTION_FILTERS = ("binomial", "compensated")
PUSHES = ("grid", "particle")
DEFAULT_CSF_RELAX = 0.7  # ω of the implicit CSF iteration (eq. 23's last line)


@register("incompressible")
class Incompressible(AbstractScheme):
    """The θ-scheme (module docstring); its static choices: changing any field recompiles the step.

    Args:
        grid: the grid (``Grid(nx, ny)``).
        shape: particle shape function (``Shape.CIC`` by default).
        field: stored components of B (``""``, ``"z"``, ``"xy"``, ``"xyz"``).
        relax: compile the PIC blend of step 7 (needed for ν ≠ 0).
        solver: ``"cg"`` (preconditioned conjugate gradients, lineax) or ``"sor"`` (the paper's).
        tol: solver tolerance on max|∇·U| (1/time units).
        max_iter: solver iteration cap.
        grid_velocity: where U^{n−θ} of eq. 12 comes from: ``"deposited"`` from the particles
            (step 1, the paper's) or ``"carried"``: the previous step's U^{n+1−θ} of eq. 17.
        push: eq. 20's velocity: ``"grid"`` (Σ_v S_pv U_v^{n+1−θ}, as eq. 20's Σ_v reads) or
            ``"particle"`` (U_p^{n+1−θ}).
        smooth: (1, 2, 1) passes on the density of the projection (``smooth``); 0 is the paper's.
        compensate: follow them by the compensating pass in x (``smooth``).
        csf: CSF surface tension (``CSFConfig``; ``iteration`` "explicit" or "implicit", the
            inner iteration of eq. 23 below), or ``None``: not compiled.
        csf_iterations: inner iterations of the implicit CSF (eq. 23).
        short_range: the pair law (``jaxpic.forces.short_range.PAIR_LAWS``) or ``"none"``.
        sr_coupling: ``"grid"`` (A_s of step 2, projected: the paper's) or ``"direct"`` (a
            particle kick of step 7, with ``push="particle"``).
        sr_neighbors: the neighbour list's geometry (``jaxpic.neighbors.NeighborSpec``),
            required with a pair law.
        sr_substeps: n ≥ 1, substeps of the direct pair force per step (r-RESPA).
    """

    grid: Grid = eqx.field(static=True)
    shape: Shape = eqx.field(static=True, default=Shape.CIC)
    field: str = eqx.field(static=True, default="")
    relax: bool = eqx.field(static=True, default=False)
    solver: str = eqx.field(static=True, default="cg")
    tol: float = eqx.field(static=True, default=1e-6)
    max_iter: int = eqx.field(static=True, default=200)
    grid_velocity: str = eqx.field(static=True, default="deposited")
    push: str = eqx.field(static=True, default="grid")
    smooth: int = eqx.field(static=True, default=2)
    compensate: bool = eqx.field(static=True, default=False)
    csf: CSFConfig | None = eqx.field(static=True, default=None)
    csf_iterations: int = eqx.field(static=True, default=3)
    short_range: str = eqx.field(static=True, default="none")
    sr_coupling: str = eqx.field(static=True, default="grid")
    sr_neighbors: neighbors.NeighborSpec | None = eqx.field(static=True, default=None)
    sr_substeps: int = eqx.field(static=True, default=1)

    def __check_init__(self):
        if self.field not in FIELD_COMPONENTS:
            raise ValueError(f"field must be one of {FIELD_COMPONENTS}; got {self.field!r}.")
        if not isinstance(self.shape, Shape):
            raise ValueError(f"shape must be a jaxpic.Shape; got {self.shape!r} (use Shape.parse).")
        if self.solver not in solvers.SOLVERS:
            raise ValueError(f"solver must be one of {', '.join(solvers.SOLVERS)}; got {self.solver!r}.")
        if self.solver == "sor" and self.grid.nx % 2 and not self.grid.ghosts:  # a block: the whole grid's
            raise ValueError(f"the four-colour SOR needs an even nx; got nx = {self.grid.nx}.")
        if not (isinstance(self.tol, float) and self.tol > 0):
            raise ValueError(f"tol must be a float > 0; got {self.tol!r}.")
        if not (isinstance(self.max_iter, int) and self.max_iter >= 1):
            raise ValueError(f"max_iter must be an integer >= 1; got {self.max_iter!r}.")
        if self.push not in PUSHES:
            raise ValueError(f"push must be one of {PUSHES}; got {self.push!r}.")
        if self.grid_velocity not in GRID_VELOCITIES:
            raise ValueError(f"grid_velocity must be one of {GRID_VELOCITIES}; got {self.grid_velocity!r}.")
        if self.sr_coupling not in SR_COUPLINGS:
            raise ValueError(f"sr_coupling must be one of {', '.join(SR_COUPLINGS)}; "
                             f"got {self.sr_coupling!r}.")
        check_sr_substeps(self.sr_substeps, self.short_range)
        if self.short_range != "none":
            sr.check_law(self.short_range)
            if self.sr_neighbors is None:
                raise ValueError("a short-range force needs sr_neighbors (a NeighborSpec).")
            if self.sr_coupling == "direct" and self.push != "particle":
                raise ValueError("sr_coupling='direct' kicks the particles, so they must move with "
                                 "their own velocity: push='particle' (module docstring).")
            if self.sr_coupling == "grid" and self.sr_substeps > 1:
                raise ValueError(f"sr_substeps={self.sr_substeps} sub-cycles a pair force that kicks "
                                 "the particles; under the incompressible scheme the grid coupling "
                                 "is projected with the grid forces, once per step. Use "
                                 "sr_coupling='direct' to sub-cycle it, or sr_substeps=1.")

    KNOBS: ClassVar[dict] = {"theta": 0.5, "solver": "cg", "tol": 1e-6, "max_iter": 200,
                             "omega": 1.9, "grid_velocity": "deposited", "sr_substeps": 1,
                             "projection_smoothing": 2, "projection_filter": "binomial"}
    KNOB_DOCS: ClassVar[dict] = {
        "theta": "θ of eqs. 12 and 17, in [1/2, 1] (the paper's 1/2)",
        "solver": "projection solver, ``\"cg\"`` or ``\"sor\"`` (``jaxpic.solvers.SOLVERS``)",
        "tol": "solver tolerance on max|∇·U|, 1/time, in (0, 1)",
        "max_iter": "solver iteration cap",
        "omega": "SOR over-relaxation ω, in (0, 2) (ignored by CG)",
        "grid_velocity": "U^{n−θ} of eq. 12: ``\"deposited\"`` from the particles or ``\"carried\"``",
        "sr_substeps": SR_SUBSTEPS_DOC + "; with sr_coupling='direct' only",
        "projection_smoothing": "(1, 2, 1) passes on the projection's density, 0–8 (0 is the paper's)",
        "projection_filter": "``\"binomial\"`` (the passes) or ``\"compensated\"`` (then the "
                             "compensating pass in x: the mode's buoyancy kept to O(k⁴))"}
    QUANTITIES: ClassVar[dict] = {"x": "particle positions", "v": "particle velocities",
                                  "b": "magnetic field", "u": "grid velocity",
                                  "pressure": "pressure", "residual": "solver residual"}
    COMPRESSIBLE: ClassVar[bool] = False

    @staticmethod
    def check_knobs(*, theta, solver, tol, max_iter=200, omega=1.9, grid_velocity="deposited",
                    nu=0.0, sr_substeps=1, short_range="none", projection_smoothing=2,
                    projection_filter="binomial"):
        """Refuse bad values of the θ-scheme's knobs, naming the knob and what it allows."""
        if not 0.5 <= theta <= 1.0:
            raise ValueError(f"theta must lie in [0.5, 1] (0.5 is the paper's time-centred choice; "
                             f"< 0.5 is unstable); got {theta!r}.")
        if solver not in solvers.SOLVERS:
            raise ValueError(f"solver must be one of {', '.join(solvers.SOLVERS)}; got {solver!r}.")
        if not (isinstance(tol, float) and 0 < tol < 1):
            raise ValueError(f"tol (max |div U| after the projection) must lie in (0, 1); got {tol!r}.")
        if not (isinstance(max_iter, int) and max_iter >= 1):
            raise ValueError(f"max_iter must be an integer >= 1; got {max_iter!r}.")
        if not 0 < omega < 2:
            raise ValueError(f"omega (SOR over-relaxation) must lie in (0, 2); got {omega!r}.")
        if grid_velocity not in GRID_VELOCITIES:
            raise ValueError(f"grid_velocity must be one of {', '.join(GRID_VELOCITIES)}; "
                             f"got {grid_velocity!r}.")
        if not (isinstance(projection_smoothing, int) and 0 <= projection_smoothing <= 8):
            raise ValueError(f"projection_smoothing must be an integer in [0, 8]; got "
                             f"{projection_smoothing!r}.")
        if projection_filter not in PROJECTION_FILTERS:
            raise ValueError(f"projection_filter must be one of {', '.join(PROJECTION_FILTERS)}; "
                             f"got {projection_filter!r}.")
        check_nu(nu)
        check_sr_substeps(sr_substeps, short_range)

    @classmethod
    def create(cls, setup, dtype, *, theta=0.5, solver="cg", tol=1e-6, max_iter=200, omega=1.9,
               grid_velocity="deposited", sr_substeps=1, projection_smoothing=2,
               projection_filter="binomial"):
        """``(scheme, IncompressibleParams)`` for a scene's ``Physics`` (its ``eos`` is unused:
        the pressure is the projection's); CSF with ``csf_relax`` for the implicit iteration;
        the pair law where the scene has one (the direct coupling with ``push="particle"``)."""
        tol = float(tol)
        pairs = setup.pairs.config_fields if setup.pairs is not None else {}
        cls.check_knobs(theta=theta, solver=solver, tol=tol, max_iter=max_iter, omega=omega,
                        grid_velocity=grid_velocity, nu=setup.nu, sr_substeps=sr_substeps,
                        short_range=pairs.get("short_range", "none"),
                        projection_smoothing=projection_smoothing, projection_filter=projection_filter)
        check_precision(dtype, tol)
        check_positive(dt=setup.dt)
        csf_config = None if setup.csf is None else setup.csf[0]
        push = "particle" if pairs.get("sr_coupling") == "direct" else "grid"
        scheme = cls(grid=setup.grid, shape=Shape.parse(setup.shape), field=setup.field,
                     relax=setup.nu != 0, solver=solver, tol=tol, max_iter=max_iter,
                     grid_velocity=grid_velocity, push=push, csf=csf_config,
                     sr_substeps=sr_substeps, smooth=projection_smoothing,
                     compensate=projection_filter == "compensated", **pairs)
        a = lambda v: jnp.asarray(v, dtype)  # noqa: E731
        csf, csf_relax = None, None
        if setup.csf is not None:
            _, sigma, epsilon, jump = setup.csf
            csf = CSFParams(sigma=a(sigma), epsilon=a(epsilon), jump=a(abs(jump)))
            if csf_config.iteration == "implicit":
                csf_relax = a(DEFAULT_CSF_RELAX)
        params = IncompressibleParams(dt=a(setup.dt), g=a(setup.g), theta=a(theta), nu=a(setup.nu),
                                      omega=a(omega), csf=csf, csf_relax=csf_relax,
                                      sr=None if setup.pairs is None else setup.pairs.params)
        return scheme, params

    @property
    def has_short_range(self) -> bool:
        return self.short_range != "none"

    def init(self, start, params) -> IncompressibleState:
        """A state at rest pressure-wise (p = 0 guess) from the start's particles; with
        ``grid_velocity="carried"`` the grid velocity deposited from them; with a pair law its
        neighbour list (and the fluid labels of a two-fluid law)."""
        grid, dtype = self.grid, start.dtype
        a = lambda q: None if q is None else jnp.asarray(q, dtype)  # noqa: E731
        x = a(start.x)
        if start.v_nodes is not None:
            x, v = seeded_start(grid, self.shape, x, jnp.asarray(start.v_nodes, dtype))
        else:
            v = a(start.v)
        u = None
        if self.grid_velocity == "carried":
            u = _wall_normal_zero(fluid_velocity(self, stencil(grid, x, self.shape), v))
        state = IncompressibleState(x=x, v=v, b=a(start.b), u=u,
                                    pressure=jnp.zeros((grid.nx, grid.ny), dtype),
                                    residual=jnp.zeros((), dtype),
                                    iterations=jnp.zeros((), jnp.int32), t=jnp.zeros((), dtype),
                                    step=jnp.zeros((), jnp.int32), species=a(start.species))
        return with_neighbors(self, state)

    def energies(self, params, state) -> dict:
        """``kinetic_energy``, ``magnetic_energy``, ``potential_energy`` (no thermal energy: no
        equation of state), and the last projection's ``solver_residual`` (max|∇·U|) and
        ``solver_iterations``."""
        from ..forces import magnetic_pressure

        w = self.grid.trapezoid_weights(state.x.dtype)
        return {"kinetic_energy": 0.5 * jnp.sum(state.v**2),
                "magnetic_energy": jnp.sum(w * magnetic_pressure(state.b, self.field)) if self.field
                else jnp.zeros((), state.x.dtype),
                "potential_energy": params.g * jnp.sum(state.x[:, 1]),
                "solver_residual": state.residual,
                "solver_iterations": state.iterations.astype(state.x.dtype)}

    def step(self, state: IncompressibleState, params: IncompressibleParams) -> IncompressibleState:
        """Steps 1–9 of the θ-scheme (module docstring)."""
        config, grid = self, self.grid
        dt, theta = params.dt, params.theta
        st = stencil(grid, state.x, config.shape, state.mass)
        rho = deposit(grid, st)  # (1)
        if config.grid_velocity == "carried":
            u_old = state.u
        else:
            u_old = _wall_normal_zero(fluid_velocity(config, st, state.v, rho))  # (1)
        nbrs, a_s = state.neighbors, None
        if config.has_short_range:  # eq. 3 on the list
            nbrs = neighbors.update(config.sr_neighbors, nbrs, state.x)
            a_sr = pair_accelerations(config, params, state.x, nbrs, state.species)
            if config.sr_coupling == "grid":
                a_s = node_acceleration(config, st, rho, a_sr)  # A_s of eq. 11
        a = grid_acceleration(config, params, rho, state.b, a_s)  # (2)
        if config.csf is not None and config.csf.iteration == "implicit":
            u_tilde = implicit_csf_velocity(config, params, rho, u_old, a)  # (3), eqs. 12, 23
        else:
            u_tilde = _wall_normal_zero(u_old + a * (theta * dt))  # (3), eq. 12
        k = solvers.coefficients(smooth(rho, config.smooth, config.compensate))  # ρ of eqs. 13, 15
        psi0 = state.pressure * (theta * dt)
        psi, residual, iterations = solvers.solve(  # (4), eqs. 13-14
            config.solver, k, -solvers.divergence(u_tilde), psi0,
            tol=config.tol, max_iter=config.max_iter, omega=params.omega, grid=grid)
        u_n = u_tilde + k * solvers.divergence_adjoint(psi)  # eq. 15
        b = state.b
        if config.field:
            b_star = induction.lax_half_step(b, u_n, config.field, dt)  # (5), eq. 16
        u_new = (u_n - (1.0 - theta) * u_old) / theta  # (6), eq. 17
        v_new = state.v + gather(st, u_new - u_old, VECTOR_PARITY)  # (7), eq. 18 (FLIP)
        n = config.sr_substeps
        if config.has_short_range and config.sr_coupling == "direct":
            v_new = v_new + (dt / n) * a_sr  # (7), the direct pair kick (τ = Δt/n)
        if config.relax or config.push == "grid":
            v_grid = gather(st, u_new, VECTOR_PARITY)  # the PIC value
        if config.relax:
            v_new = v_new + params.nu * (v_grid - v_new)
        if config.field:
            b = induction.lax_full_step(b, b_star, u_new, config.field, dt)  # (8), eq. 19
        if config.push == "grid":
            x_new, v_new = reflect_and_wrap(grid, state.x + dt * v_grid, v_new)  # (9), eq. 20
        else:  # (9), eq. 20 with U_p: n drifts of Δt/n, direct pair kicks between them
            x_new, v_new, nbrs, _ = drift_substeps(config, params, state.x, v_new, nbrs,
                                                   state.species, dt / n, n)
        return IncompressibleState(
            x=x_new, v=v_new, b=b, u=u_new if config.grid_velocity == "carried" else None,
            pressure=psi / (theta * dt), residual=residual.astype(rho.dtype),
            iterations=iterations, t=state.t + dt, step=state.step + 1, neighbors=nbrs,
            species=state.species, mass=state.mass)


class IncompressibleParams(eqx.Module):
    """Differentiable parameters (all scalars, code units of paper §III).

    Args:
        dt: time step, Δ/c_s.
        g: gravitational acceleration along −y, c_s²/Δ (negative: gravity along +y).
        theta: θ of eqs. 12 and 17, in [1/2, 1] (the paper's 1/2).
        nu: PIC fraction of the particle update of step 7, in [0, 1] (0: pure FLIP, eq. 18).
        omega: SOR over-relaxation, in (0, 2) (ignored by CG).
        csf: σ, ε, [ρ] of the CSF force (``CSFParams``), or ``None``.
        csf_relax: under-relaxation ω of the implicit CSF iteration (eq. 23's last line), (0, 1].
        sr: the pair law's parameters (``ShortRangeParams``), or ``None`` without the force.
    """

    dt: Float[Array, ""]
    g: Float[Array, ""]
    theta: Float[Array, ""]
    nu: Float[Array, ""]
    omega: Float[Array, ""]
    csf: CSFParams | None = None
    csf_relax: Float[Array, ""] | None = None
    sr: sr.ShortRangeParams | None = None


class IncompressibleState(eqx.Module):
    """The scanned carry of the incompressible scheme.

    Args:
        x: particle positions x^n, ``[n, 2]``, cells.
        v: particle velocities U_p^{n−θ}, ``[n, 2]``, c_s.
        b: magnetic field on the nodes ``[len(field), nx, ny + 1]``, or ``None``.
        u: the grid velocity U_v^{n−θ} ``[2, nx, ny + 1]`` when ``grid_velocity="carried"``,
            else ``None`` (it is then re-deposited from the particles each step).
        pressure: p^{n−1+θ} at the cell centres ``[nx, ny]`` from the last projection.
        residual: max|∇·U| after the last projection (the solver's residual).
        iterations: the last solve's iteration count.
        t: time t^n.
        step: step count n.
        neighbors: the pair force's neighbour list (``jaxpic.neighbors.Neighbors``), or ``None``.
        species: each particle's fluid label ``[n]`` for a two-fluid pair law, or ``None``.
        mass: each slot's mass for the grid ``[n]``, 1 or 0 (``jaxpic.slabs``: halo copies and
            empty slots deposit nothing and gather zero), or ``None``: every particle 1.
    """

    x: Float[Array, "n 2"]
    v: Float[Array, "n 2"]
    b: Float[Array, "c nx ny1"] | None
    u: Float[Array, "2 nx ny1"] | None
    pressure: Float[Array, "nx ny"]
    residual: Float[Array, ""]
    iterations: Int[Array, ""]
    t: Float[Array, ""]
    step: Int[Array, ""]
    neighbors: neighbors.Neighbors | None = None
    species: Float[Array, " n"] | None = None
    mass: Float[Array, " n"] | None = None


def initial_state(config: Incompressible, x, v, b=None, *, dtype=None) -> IncompressibleState:
    """``config.init`` for particles ``x``, ``v`` ``[n, 2]`` (and ``b``) given directly: a state at
    rest pressure-wise (p = 0 guess), in ``dtype`` (default ``x``'s)."""
    return config.init(Start(x=x, v=v, b=b, dtype=x.dtype if dtype is None else dtype), None)


def grid_acceleration(config, params: IncompressibleParams, rho, b, a_s=None):
    """Step 2: A_v on the nodes ``[2, nx, ny + 1]``: Lorentz (eq. 11), gravity, and the pair
    force ``a_s`` deposited on the nodes (A_s of eq. 11, the grid coupling; ``None``: none)."""
    a = jnp.zeros((2,) + config.grid.shape, rho.dtype).at[1].add(-params.g)
    if config.field:
        a = a + lorentz_acceleration(b, config.field, rho)  # A_B, eq. 11
    if a_s is not None:
        a = a + a_s  # A_s, eq. 11
    if config.csf is not None and config.csf.iteration == "explicit":
        a = a + csf_acceleration(config.csf, params.csf, rho)  # A_σ, eq. 22, BKZ form
    return a


def _advected_density(rho, u, tau):
    """ρ − τ ∇·(ρU) on the nodes (continuity over a time τ; x periodic, ρU_y odd at the walls)."""
    return rho - tau * (ddx(rho * u[0]) + ddy(rho * u[1], ODD))


def implicit_csf_velocity(config, params, rho, u_old, a):
    """Ũ of eq. 12 with the CSF force taken at the advanced interface: eq. 23, reconstructed.

    The paper's eq. 23 is garbled in print. What it says (with BKZ): continuity and momentum are
    coupled in an inner iteration m so that the surface force is that of the density at n+θ:

        ρ_m^{n+θ} = ρ^n − θΔt ∇·(ρ^n U*_m)                  (its lines 1–2: R = ∇ρ and R̂ advanced)
        Ũ_{m+1}   = U^{n−θ} + [A_v + σκ(ρ_m^{n+θ})∇ρ_m^{n+θ}/([ρ]ρ^n)] θΔt      (line 3)
        U*_{m+1}  = ω Ũ_{m+1} + (1 − ω) U*_m                    (line 4, under-relaxation)

    starting from U*_0 = U^{n−θ} + A_v θΔt (no tension), for ``config.csf_iterations`` passes.
    Advancing ρ and taking R = ∇ρ, R̂ = R/|R| from it is the same as advancing R and R̂ by lines 1–2
    (dR/dt = −∇U·R for an advected ρ). The paper divides by [ρ]⟨ρ⟩ (BKZ's density-scaled CSF);
    we keep 1/([ρ]ρ) as in the explicit force, so that both variants share one linear theory.
    """
    tau = params.theta * params.dt
    u_star = _wall_normal_zero(u_old + a * tau)
    for _ in range(config.csf_iterations):
        rho_adv = _advected_density(rho, u_star, tau)
        a_s = csf_force(config.csf, params.csf, rho_adv) * inverse_density(rho)[None]
        u_next = _wall_normal_zero(u_old + (a + a_s) * tau)
        u_star = params.csf_relax * u_next + (1.0 - params.csf_relax) * u_star
    return u_star


def grid_velocity_reach(config) -> int:
    """Columns each side of a node that U^n and U^{n+1−θ} (eqs. 15, 17) read of the deposits
    and B, given ψ (the projection's global solve, ``jaxpic.solvers``): the larger of Ũ's, the
    grid acceleration's (one for the Lorentz force, CSF's ``reach`` for the explicit force)
    and, with the implicit CSF, one more and CSF's reach for each of its passes (continuity's
    ∂_x, then the force at the advected density); and ρ⁻¹'s, the smoothing's passes (and the
    compensating one); at least one (Dᵀψ reads the centres either side of a node)."""
    csf = config.csf
    accel = max(1 if config.field else 0,
                csf_reach(csf) if csf is not None and csf.iteration == "explicit" else 0)
    if csf is not None and csf.iteration == "implicit":
        accel += config.csf_iterations * (1 + csf_reach(csf))
    density = config.smooth + (1 if config.compensate and config.smooth else 0)
    return max(accel, density, 1)


def smooth(rho, passes: int, compensate: bool = False):
    """``passes`` times (1, 2, 1)/4 in x and in y (walls mirrored) of the node density, then with
    ``compensate`` one pass of (−s/4, 1 + s/2, −s/4) in x, s = ``passes`` (CSF's filter,
    ``jaxpic.forces.csf.smooth``).

    The node-velocity/centre-pressure projection cannot see the grid's hourglass modes
    (U_y ∝ (−1)^i, U_x ∝ (−1)^j: D of them vanishes), so nothing holds them back; a density
    with grid-scale x-structure in ρ⁻¹∇ψ drives them through the hydrostatic pressure, and they
    grow (measured: a uniform fluid under gravity, KE 0 → 1600 in 270 steps at Δt = 1 with no
    smoothing; 14 with one pass, 1.8 with two). Smoothing the density that enters the
    projection removes that drive at grid scale. The x-passes also take cos^{2s}(k/2) off a mode
    k's buoyancy (0.925 at s = 2 for λ = 16 cells); the compensating pass's 1 + s sin²(k/2)
    cancels its k² term (0.9957 there) and leaves the grid scale at 0.
    """
    return csf_smooth(rho, passes, compensate)
