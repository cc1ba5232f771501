"""What the particle schemes on an adiabatic gas share: their static fields and checks, their
params, their state, and how they are built from a scene (``AbstractParticleScheme``).

``Adiabatic`` (the paper's), ``EnergyConserving`` and any new scheme of this family subclass
``AbstractParticleScheme`` and write their own ``step`` (and, where their state or books
differ, ``init`` and ``energies``).
"""

from __future__ import annotations

import abc
from typing import ClassVar

import equinox as eqx
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float, Int

from .. import neighbors
from ..forces import adiabatic_pressure, magnetic_pressure
from ..forces import short_range as sr
from ..forces.csf import CSFConfig, CSFParams
from ..forces.pressure import PRESSURE_FILTERS, pressure_density
from ..grid import Grid
from ..interp import Shape, deposit, stencil
from .base import AbstractScheme
from .kernels import FIELD_COMPONENTS, SR_COUPLINGS, seeded_start, with_neighbors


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
    """The scanned carry of the adiabatic scheme (and of a scheme that keeps its state).

    Args:
        x: particle positions at t^n, ``[n, 2]``, cells.
        v: particle velocities at t^{n−1/2}, ``[n, 2]``, c_s.
        b: magnetic field on the nodes, ``[len(field), nx, ny + 1]`` (Gaussian units, B²/8π is a
            pressure in code units), or ``None`` for a hydrodynamic scene.
        t: time t^n, Δ/c_s.
        step: step count n.
        neighbors: the short-range force's neighbour list (``jaxpic.neighbors.Neighbors``), or
            ``None`` when the scene has no short-range force.
        species: each particle's fluid, 0 (light) or 1 (heavy) ``[n]``, for a two-fluid pair law
            (χ = ``sr_cross`` > 0); else ``None``.
        mass: each slot's mass for the grid ``[n]``, 1 or 0 (``jaxpic.slabs``: halo copies of a
            neighbour's particles and empty slots deposit nothing), or ``None``: every particle 1.
    """

    x: Float[Array, "n 2"]
    v: Float[Array, "n 2"]
    b: Float[Array, "c nx ny1"] | None
    t: Float[Array, ""]
    step: Int[Array, ""]
    neighbors: neighbors.Neighbors | None = None
    species: Float[Array, " n"] | None = None
    mass: Float[Array, " n"] | None = None


def check_positive(**values):
    for name, value in values.items():
        if not (np.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be a finite number > 0; got {value!r}.")


def check_nu(nu):
    if not (0.0 <= nu <= 1.0):
        raise ValueError(f"nu must lie in [0, 1] (eq. 6); got {nu!r}.")


SR_SUBSTEPS_DOC = ("n >= 1: substeps of the pair force per step, each of dt/n (r-RESPA: the grid "
                   "forces kick once per step, the pair force n times; 1 is the plain step)")


def check_sr_substeps(sr_substeps, short_range: str) -> None:
    """Refuse ``sr_substeps`` that is not an integer >= 1, or > 1 without a pair force."""
    if not (isinstance(sr_substeps, int) and not isinstance(sr_substeps, bool) and sr_substeps >= 1):
        raise ValueError(f"sr_substeps must be an integer >= 1 (substeps of the pair force per "
                         f"step); got {sr_substeps!r}.")
    if sr_substeps > 1 and short_range == "none":
        raise ValueError(f"sr_substeps={sr_substeps} sub-cycles the pair force, and there is none: "
                         "set short_range too, or leave sr_substeps at 1.")


class AbstractParticleScheme(AbstractScheme):
    """Static choices of a particle scheme on an adiabatic gas: changing any field recompiles.

    Args:
        grid: the grid (``Grid(nx, ny)``).
        shape: particle shape function, ``Shape.CIC`` by default (``"ngp"``, ``"cic"``, ``"tsc"``).
        field: which components of B the scene stores and advances: ``""`` (hydrodynamics),
            ``"z"``, ``"xy"`` or ``"xyz"``.
        relax: compile the ν-relaxation of eq. 6 (needed for ν ≠ 0; when off, ν is ignored).
        nu_order: n ≥ 1, the order of that relaxation, v ← v − ν (1 − P)^n v with P v the fluid
            velocity gathered back to the particles (``kernels.relaxation``): n = 1 is eq. 6 as
            printed; larger n spares smooth flow (damping ∝ k^{2n}) and still removes the noise.
        csf: CSF surface tension (``jaxpic.forces.csf.CSFConfig``), or ``None``: not compiled.
        short_range: the pair law of step 4, ``"none"`` or a registered law
            (``jaxpic.forces.short_range.PAIR_LAWS``: ``"paper"``, ``"lj"``, ``"poly"``, ``"soft"``, ``"cubic"``).
        sr_coupling: ``"grid"`` (deposit and gather back, the paper's) or ``"direct"``.
        sr_neighbors: the neighbour list's geometry (``jaxpic.neighbors.NeighborSpec``; its
            ``r_cut`` must cover the law's cut-off), required when the force is on.
        grid_forces: compile steps 1–3 (pressure, Lorentz force, gravity); off for pure
            short-range dynamics.
        pressure_filter: ``"none"`` (the paper's) or ``"compensated"``: the density that the gas
            pressure of eq. 1 is taken from, filtered at the grid scale
            (``jaxpic.forces.pressure.pressure_density``).
    """

    grid: Grid = eqx.field(static=True)
    shape: Shape = eqx.field(static=True, default=Shape.CIC)
    field: str = eqx.field(static=True, default="")
    relax: bool = eqx.field(static=True, default=False)
    nu_order: int = eqx.field(static=True, default=1)
    csf: CSFConfig | None = eqx.field(static=True, default=None)
    short_range: str = eqx.field(static=True, default="none")
    sr_coupling: str = eqx.field(static=True, default="grid")
    sr_neighbors: neighbors.NeighborSpec | None = eqx.field(static=True, default=None)
    grid_forces: bool = eqx.field(static=True, default=True)
    pressure_filter: str = eqx.field(static=True, default="none")

    KNOBS: ClassVar[dict] = {"nu_order": 1}
    KNOB_DOCS: ClassVar[dict] = {
        "nu_order": "order n of the ν-relaxation, v ← v − ν (1 − P)^n v with P v the fluid "
                    "velocity gathered back (1: eq. 6 as printed; ``kernels.relaxation``); order 3 "
                    "with ν = 0.5 is what the energy scheme's RT needs"}
    FORCES: ClassVar[str] = "brunel"

    def __check_init__(self):
        if self.field not in FIELD_COMPONENTS:
            raise ValueError(f"field must be one of {FIELD_COMPONENTS}; got {self.field!r}.")
        if not isinstance(self.shape, Shape):
            raise ValueError(f"shape must be a jaxpic.Shape; got {self.shape!r} (use Shape.parse).")
        if not (isinstance(self.nu_order, int) and not isinstance(self.nu_order, bool)
                and self.nu_order >= 1):
            raise ValueError(f"nu_order must be an integer >= 1; got {self.nu_order!r}.")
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
        if self.pressure_filter not in PRESSURE_FILTERS:
            raise ValueError(f"pressure_filter must be one of {', '.join(PRESSURE_FILTERS)}; got "
                             f"{self.pressure_filter!r}.")

    @property
    def needs_fluid_velocity(self) -> bool:
        return bool(self.field) or self.relax

    @property
    def has_short_range(self) -> bool:
        return self.short_range != "none"

    def describe(self) -> dict:
        return {"scheme": self.NAME, "forces": self.FORCES}

    @classmethod
    def create(cls, setup, dtype, *, nu_order: int = 1, pressure_filter: str = "none"):
        """``(scheme, AdiabaticParams)`` for a scene's ``Physics``: ν-relaxation compiled where
        ν ≠ 0, CSF and the pair law where the scene has them."""
        eos = setup.eos if setup.eos is not None else (5.0 / 3.0, 1.0, 1.0)  # unused without grid forces
        gamma, p0, rho0 = eos
        check_positive(dt=setup.dt, gamma=gamma, p0=p0, rho0=rho0)
        if not (np.isfinite(setup.g) and setup.g >= 0):
            raise ValueError(f"g must be a finite number >= 0 (gravity points along -y); got {setup.g!r}.")
        check_nu(setup.nu)
        pairs = setup.pairs.config_fields if setup.pairs is not None else {}
        csf_config = None if setup.csf is None else setup.csf[0]
        scheme = cls(grid=setup.grid, shape=Shape.parse(setup.shape), field=setup.field,
                     relax=setup.nu != 0, nu_order=nu_order, csf=csf_config,
                     grid_forces=setup.grid_forces, pressure_filter=pressure_filter, **pairs)
        a = lambda v: jnp.asarray(v, dtype)  # noqa: E731
        csf = None
        if setup.csf is not None:
            _, sigma, epsilon, jump = setup.csf
            csf = CSFParams(sigma=a(sigma), epsilon=a(epsilon), jump=a(abs(jump)))
        params = AdiabaticParams(dt=a(setup.dt), g=a(setup.g), gamma=a(gamma), p0=a(p0), rho0=a(rho0),
                                 nu=a(setup.nu), csf=csf,
                                 sr=None if setup.pairs is None else setup.pairs.params)
        return scheme, params

    def start_velocities(self, start, x):
        """``(x, v)`` at the start: ``start.v``, or ``start.v_nodes`` gathered at ``x`` (walls
        reflected, x wrapped)."""
        if start.v_nodes is None:
            return x, start.v
        return seeded_start(self.grid, self.shape, x, jnp.asarray(start.v_nodes, start.dtype))

    def init(self, start, params) -> PICState:
        """The ``PICState`` at t = 0, with a neighbour list where the scheme has a pair force."""
        a = lambda q: None if q is None else jnp.asarray(q, start.dtype)  # noqa: E731
        x, v = self.start_velocities(start, a(start.x))
        state = PICState(x=a(x), v=a(v), b=a(start.b), t=jnp.zeros((), start.dtype),
                         step=jnp.zeros((), jnp.int32), species=a(start.species))
        return with_neighbors(self, state)

    def energies(self, params, state) -> dict:
        """``kinetic_energy`` ½ Σ v² (of v^{n−1/2}), ``thermal_energy`` ∫ p/(γ − 1) (0 without
        grid forces: no gas pressure acts), ``magnetic_energy`` ∫ B²/8π, ``potential_energy``
        g Σ y_p."""
        grid = self.grid
        w = grid.trapezoid_weights(state.x.dtype)
        rho = deposit(grid, stencil(grid, state.x, self.shape))
        out = {"kinetic_energy": 0.5 * jnp.sum(state.v**2)}
        p = adiabatic_pressure(pressure_density(rho, self.pressure_filter), params.p0, params.rho0,
                               params.gamma)
        out["thermal_energy"] = (jnp.sum(w * p) / (params.gamma - 1.0) if self.grid_forces
                                 else jnp.zeros((), state.x.dtype))
        out["magnetic_energy"] = (jnp.sum(w * magnetic_pressure(state.b, self.field)) if self.field
                                  else jnp.zeros((), state.x.dtype))
        out["potential_energy"] = params.g * jnp.sum(state.x[:, 1])
        return out

    @abc.abstractmethod
    def step(self, state, params):
        """One step of the scheme."""
