"""Pair forces under the incompressible θ-scheme: the grid coupling's A_s enters A_v before the
projection (paper step 2), the direct coupling kicks the particles (eq. 18 + Δt a_s). Checked:
momentum of the direct kick and max|∇·U| after every projection with the force on."""

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxpic
from jaxpic.scenes import rayleigh_taylor

# 16 x 16 RT (ρ 2 / 6) with the purely repulsive soft law at r_eq = 0.7 (about 9 neighbours
# in the heavy fluid, so the force acts everywhere), float64
RT = dict(nx=16, ny=16, y_int=8.0, y_size=2.0, rho1=2.0, rho2=6.0, pm_top=6.0, dtype="float64",
          short_range="soft", r_eq=0.7)


def test_the_direct_pair_kick_keeps_momentum():
    # One step from the same state with the force and with sr_amplitude = 0 (the same compiled
    # step): the particle velocities differ by the pair kicks only, each of which sums to zero
    # (each pair once on the ordered list, Newton's third law), so the pair force adds no
    # x-momentum to the θ-scheme's books (in y the walls reflect particles and take momentum
    # up). Tolerance 1e-12 of Σ|Δv_x|: float64 sums of O(1e3) terms.
    # sr_substeps = 2: at Δt = 0.5 this law's ω Δt = 1.8 is past the pair limit (refused)
    scene = rayleigh_taylor(**RT, scheme="incompressible", sr_coupling="direct", dt=0.5, sr_substeps=2)
    assert scene.config.push == "particle"
    step = jax.jit(scene.config.step)
    off = dataclasses.replace(scene.params, sr=dataclasses.replace(
        scene.params.sr, sr_amplitude=jnp.zeros((), jnp.float64)))
    dv = step(scene.state, scene.params).v - step(scene.state, off).v
    assert float(jnp.max(jnp.abs(dv))) > 1e-3  # the force acts
    np.testing.assert_allclose(jnp.sum(dv[:, 0]), 0.0, atol=1e-12 * float(jnp.sum(jnp.abs(dv[:, 0]))))


@pytest.mark.parametrize("coupling", ["grid", "direct"])
def test_every_projection_is_divergence_free_with_the_force_on(coupling):
    # 40 steps of Δt = 0.5, diagnosed after every step: the solver's residual, max|∇·U| of the
    # projected grid velocity, stays below its tol (1e-6, the default) at every projection.
    # The direct coupling sub-cycled twice (ω Δt = 1.8 is past the pair limit; ω τ = 0.9).
    scene = rayleigh_taylor(**RT, scheme="incompressible", sr_coupling=coupling, dt=0.5,
                            sr_substeps=2 if coupling == "direct" else 1)
    d = jaxpic.simulate(scene, 40, save_every=1, progress=False).diagnostics
    assert np.all(d["solver_residual"][1:] <= scene.config.tol)
    assert np.ptp(d["short_range_energy"]) > 0  # the pairs moved
