"""``Adiabatic``: the adiabatic MHD particle algorithm (paper §II, steps 1–12, after Brunel et al. 1981).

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

**Sub-cycled pair forces** (``sr_substeps`` = n > 1, r-RESPA): the pair force of step 4 kicks
with τ = Δt/n at x^n, and steps 9 and 12 become n drifts of τ with a pair-force kick of τ
between each two (``kernels.drift_substeps``; the list updated inside that loop); the grid
forces of steps 1–3 still act once per step. x^{n+1/2} (step 10) is the positions at the
loop's midpoint. n = 1 is the step above, to the bit.

Walls: particles reflect (y → −y or 2 n_y − y, v_y → −v_y); the normal acceleration is zero
on the wall rows (the wall carries the load there), which is what lets a stratified fluid sit
still against it.

Only what the configuration asks for is compiled: with no B field and ν-relaxation off,
steps 6, 7, 10 and 11 vanish from the step; without ``csf`` the surface tension does; with
``short_range="none"`` step 4 and the neighbour list vanish (the state carries no list); with
``grid_forces=False`` steps 1–3 vanish (pure short-range dynamics, the crystal scene).

The energy-conserving variant is its own scheme (``EnergyConserving``, ``energy.py``); the
kernels both use live in ``kernels.py``.
"""

from __future__ import annotations

import dataclasses
from typing import ClassVar

import equinox as eqx
import jax.numpy as jnp

from .. import induction
from ..forces.pressure import PARITY as VECTOR_PARITY
from ..interp import deposit, gather, stencil
from .base import register
from .kernels import (drift_substeps, fluid_velocity, grid_acceleration, grid_smoothed,
                      pair_accelerations, pair_kick, reflect_and_wrap, relaxation)
from .particle import (SR_SUBSTEPS_DOC, AbstractParticleScheme, AdiabaticParams, PICState,
                       check_sr_substeps)

__all__ = ["Adiabatic", "AdiabaticParams", "PICState", "fluid_velocity", "grid_acceleration",
           "grid_smoothed", "pair_accelerations", "reflect_and_wrap", "relaxation"]


@register("adiabatic")
class Adiabatic(AbstractParticleScheme):
    """The paper's scheme, steps 1–12 (fields: ``AbstractParticleScheme``; knobs ``nu_order`` and
    ``sr_substeps``).

    Args:
        sr_substeps: n ≥ 1, substeps of the pair force per step (r-RESPA, module docstring);
            1 without a pair force. Static: changing it recompiles.
    """

    sr_substeps: int = eqx.field(static=True, default=1)

    KNOBS: ClassVar[dict] = {**AbstractParticleScheme.KNOBS, "sr_substeps": 1, "pressure_filter": "none"}
    KNOB_DOCS: ClassVar[dict] = {
        **AbstractParticleScheme.KNOB_DOCS, "sr_substeps": SR_SUBSTEPS_DOC,
        "pressure_filter": "``\"none\"`` (the paper's) or ``\"compensated\"``: the gas pressure of "
                           "eq. 1 from ρ filtered at the grid scale (1 − sin⁴(kΔ/2) per axis), which "
                           "stops a pair liquid's self-heating (docs/sweeps-and-fits.md #liquid-heating)"}

    def __check_init__(self):
        check_sr_substeps(self.sr_substeps, self.short_range)

    @classmethod
    def create(cls, setup, dtype, *, nu_order: int = 1, sr_substeps: int = 1,
               pressure_filter: str = "none"):
        """``AbstractParticleScheme.create``, and the pair force sub-cycled ``sr_substeps`` times."""
        check_sr_substeps(sr_substeps, "none" if setup.pairs is None else setup.pairs.settings["short_range"])
        scheme, params = super().create(setup, dtype, nu_order=nu_order, pressure_filter=pressure_filter)
        return dataclasses.replace(scheme, sr_substeps=sr_substeps), params

    def step(self, state: PICState, params: AdiabaticParams) -> PICState:
        """One step ``(x^n, v^{n−1/2}, B^n) -> (x^{n+1}, v^{n+1/2}, B^{n+1})`` (module docstring)."""
        config, grid = self, self.grid
        dt, n = params.dt, self.sr_substeps
        st = stencil(grid, state.x, config.shape, state.mass)
        rho = deposit(grid, st)  # (1)
        if config.grid_forces:
            a_grid = grid_acceleration(config, params, rho, state.b)  # (2)
            a_p = gather(st, a_grid, VECTOR_PARITY)  # (3)
        else:
            a_p = jnp.zeros_like(state.x)
        nbrs = state.neighbors
        if config.has_short_range:  # (4), eq. 3; with n substeps it kicks for τ = Δt/n here
            a_sr, nbrs = pair_kick(config, params, state.x, nbrs, state.species, st, rho)
            a_p = a_p + a_sr / n
        v_n = state.v + 0.5 * dt * a_p  # (5)
        v_new = v_n + 0.5 * dt * a_p  # (8), before relaxation
        b = state.b
        if config.needs_fluid_velocity:
            vf = fluid_velocity(config, st, v_n, rho)  # (6)
            if config.relax:
                v_new = v_new - params.nu * relaxation(config, st, v_n, rho, vf)  # (8)
            if config.field:
                b_half = induction.lax_half_step(b, vf, config.field, dt)  # (7)
        x_new, v_new, nbrs, (x_half, v_half) = drift_substeps(  # (9), (12): n drifts of Δt/n
            config, params, state.x, v_new, nbrs, state.species, dt / n, n, midpoint=True)
        if config.field:
            st_half = stencil(grid, x_half, config.shape, state.mass)
            vf_half = fluid_velocity(config, st_half, v_half)  # (10)
            b = induction.lax_full_step(b, b_half, vf_half, config.field, dt)  # (11)
        return PICState(x=x_new, v=v_new, b=b, t=state.t + dt, step=state.step + 1, neighbors=nbrs,
                        species=state.species, mass=state.mass)
