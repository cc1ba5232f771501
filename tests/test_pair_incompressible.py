"""Pair forces under the incompressible θ-scheme: the grid coupling's A_s enters A_v before the
projection (paper step 2), the direct coupling kicks the particles (eq. 18 + Δt a_s),
sub-cycled with ``sr_substeps``. Checked: momentum of the direct kick, max|∇·U| after every
projection with the force on, and a restart to the bit (the list and labels in the state).

Sizes: an 8 x 12 RT box (~400 particles), 10 steps. Every run is ``simulate`` with one step per
diagnostic and per snapshot, so that one static config compiles once for all of them. The
issue's growth check (RT within 5 % of the σ = 0 theory, with the projection's pair pressure
checked in the same scene) needs a 64 x 32 box, 35 steps of Δt = 2 (slow, about 40 s of CPU)."""

import dataclasses
import warnings

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxpic
from jaxpic import io
from jaxpic.record import resume
from jaxpic.scenes import rayleigh_taylor
from jaxpic.stability import LimitWarning

# 8 x 12 RT (ρ 2 / 6) with the purely repulsive soft law at r_eq = 0.7 (about 9 neighbours
# in the heavy fluid, so the force acts everywhere), float64; the 8-cell mode is warned about
RT = dict(nx=8, ny=12, y_int=6.0, y_size=2.0, rho1=2.0, rho2=6.0, pm_top=6.0, dtype="float64",
          short_range="soft", r_eq=0.7, scheme="incompressible")
# the direct coupling at Δt = 0.5 sub-cycled twice (ω Δt = 1.8 would be past the pair limit,
# ω τ = 0.9); the grid coupling (projected once per step, n = 1) at Δt = 0.25
COUPLINGS = {"direct": dict(sr_coupling="direct", dt=0.5, sr_substeps=2),
             "grid": dict(sr_coupling="grid", dt=0.25)}
SIM = dict(save_every=1, snapshot_every=1, progress=False)  # one compiled block of one step
STEPS = 10
# one worker for the file (--dist loadgroup): its module fixtures and compiles built once
pytestmark = pytest.mark.xdist_group("pair_incompressible")


def _scene(coupling):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", LimitWarning)
        return rayleigh_taylor(**RT, **COUPLINGS[coupling])


@pytest.fixture(scope="module")
def scenes():
    return {}


def scene_of(scenes, coupling):
    if coupling not in scenes:
        scenes[coupling] = _scene(coupling)
    return scenes[coupling]


@pytest.fixture(scope="module")
def direct_run(scenes):
    return jaxpic.simulate(scene_of(scenes, "direct"), STEPS, **SIM)


def test_the_direct_pair_kick_keeps_momentum(scenes):
    # One step from the same state with the force and with sr_amplitude = 0 (the same compiled
    # step): the particle velocities differ by the pair kicks only (two per step, n = 2), each
    # of which sums to zero (each pair once on the ordered list, Newton's third law), so the
    # pair force adds no x-momentum to the θ-scheme's books (in y the walls reflect particles
    # and take momentum up). Tolerance 1e-12 of Σ|Δv_x|: float64 sums of O(1e3) terms.
    scene = scene_of(scenes, "direct")
    assert scene.config.push == "particle" and scene.config.sr_substeps == 2
    off = dataclasses.replace(scene.params, sr=dataclasses.replace(
        scene.params.sr, sr_amplitude=jnp.zeros((), jnp.float64)))
    dv = (jaxpic.simulate(scene, 1, **SIM).state.v
          - jaxpic.simulate(scene, 1, params=off, **SIM).state.v)
    assert float(jnp.max(jnp.abs(dv))) > 1e-3  # the force acts
    np.testing.assert_allclose(jnp.sum(dv[:, 0]), 0.0, atol=1e-12 * float(jnp.sum(jnp.abs(dv[:, 0]))))


def _residual(config, params, state):
    return state.residual


def test_every_projection_is_divergence_free_with_the_direct_force_on(direct_run):
    # 10 steps of Δt = 0.5, diagnosed after every step: the solver's residual, max|∇·U| of the
    # projected grid velocity, stays below its tol (1e-6, the default) at every projection.
    d = direct_run.diagnostics
    assert np.all(d["solver_residual"][1:] <= 1e-6)
    assert np.ptp(d["short_range_energy"]) > 0  # the pairs moved


def test_the_grid_coupling_is_projected_divergence_free(scenes, run_steps):
    # The grid coupling's A_s enters A_v before the projection: 10 steps of Δt = 0.25 with the
    # force and with sr_amplitude = 0 (one compile): the residual max|∇·U| below tol (1e-6) at
    # every projection, and the force moves the particles (final positions differ by > 1e-3).
    scene = scene_of(scenes, "grid")
    off = dataclasses.replace(scene.params, sr=dataclasses.replace(
        scene.params.sr, sr_amplitude=jnp.zeros((), jnp.float64)))
    on, residual = run_steps(scene.config, scene.state, scene.params, STEPS, _residual)
    without, _ = run_steps(scene.config, scene.state, off, STEPS, _residual)
    assert np.all(np.asarray(residual) <= scene.config.tol)
    assert float(jnp.max(jnp.abs(on.x - without.x))) > 1e-3


def test_a_sub_cycled_theta_run_restarts_to_the_bit(scenes, direct_run, tmp_path):
    # The θ-scheme's state carries the pair force's list (idx, reference positions, rebuild
    # count): a run stopped at step 5, written and resumed from its file (jaxpic.record.resume,
    # the CLI's --restart) continues as the uninterrupted run does, every diagnostic and the
    # final state's every leaf equal (np.array_equal), the list rebuilt after the restart.
    scene = scene_of(scenes, "direct")
    part = jaxpic.simulate(scene, STEPS // 2, **SIM)
    path = io.write_run(tmp_path / "part.h5", scene, part,
                        {"n_steps": STEPS, "save_every": 1, "snapshot_every": 1})
    again, start, info = resume(path)
    assert again.config == scene.config and info["step"] == STEPS // 2
    cont = jaxpic.simulate(again, STEPS - STEPS // 2, start=start, **SIM)
    rebuilds = direct_run.diagnostics["neighbor_rebuilds"]
    assert rebuilds[-1] > rebuilds[STEPS // 2]  # the list was rebuilt after the restart
    for key, value in direct_run.diagnostics.items():
        assert np.array_equal(value, cont.diagnostics[key]), key
    for a, b in zip(jax.tree_util.tree_leaves(direct_run.state), jax.tree_util.tree_leaves(cont.state),
                    strict=True):
        assert np.array_equal(np.asarray(a), np.asarray(b))


# The growth check: RT with a one-fluid repulsive law at dt >= 0.5 within 5 % of the
# incompressible theory at σ = 0 (a one-fluid law has no static σ). The scene that affords it:
# 64 x 32 (the paper's m = 1 wavelength of 64 cells, whose grid deficit is 1-2 %: on 32 x 32
# the run without the force is already -3.8 % and with it -5.0 % at dt = 1), the paper's
# densities, float32, dt = 2 (the grid coupling's ω Δt = 0.94, inside the pair limit 1.5;
# tol 1e-5, the float32 tolerance at dt >= 2), to t = 70 (35 steps; the window ends at t ≈ 66).
RT_GROWTH = dict(nx=64, ny=32, y_int=16.0, dt=2.0, tol=1e-5, scheme="incompressible",
                 short_range="soft", sr_amplitude=0.05, r_eq=0.7)


@pytest.mark.slow
def test_rayleigh_taylor_with_a_one_fluid_pair_law_grows_at_the_sigma_zero_rate():
    # Two checks on one compiled step (every run one step per chunk):
    # (1) the projection carries the pair force: after one step, the row-mean pressure with the
    #     law minus that with A = 0 (the projection is linear in Ũ, so the difference is the
    #     projected A_s θΔt alone) equals the row sums of the deposited pair force density
    #     Σ_q S a_q of the loaded particles, the hydrostatic balance of A_s; compared across
    #     the interface (cell rows 8 and 24, bulk light and bulk heavy, -0.42 ρ̄ c_s²). Measured
    #     to 0.1 %; tolerance 2 % (the row means neglect the loaded lattice's x-structure, and
    #     tol 1e-5 is absolute). A force dropped from the projection, doubled, or added after
    #     it fails here: the growth alone would not see the first two (A = 0 and A = 0.1 move
    #     the rate by about ±1.2 % on 32 x 32).
    # (2) m = 1 grows within 5 % of the σ = 0 theory (0.0449): measured -2.2 % (0.0439).
    # About 40 s of CPU on two shared cores; the list is allocated with twice the room up
    # front, which the roll-up's clumping needs (an overflow would recompile the step).
    from jaxpic import neighbors
    from jaxpic.diagnostics import measure_growth
    from jaxpic.interp import deposit, stencil
    from jaxpic.schemes.kernels import pair_accelerations

    scene = rayleigh_taylor(**RT_GROWTH)
    config, state = scene.config, scene.state
    scene = dataclasses.replace(scene, state=dataclasses.replace(
        state, neighbors=neighbors.allocate(config.sr_neighbors, state.x, capacity_multiplier=2.0)))
    off = dataclasses.replace(scene.params, sr=dataclasses.replace(
        scene.params.sr, sr_amplitude=jnp.zeros_like(scene.params.sr.sr_amplitude)))

    def run(n, params=None):
        return jaxpic.simulate(scene, n, save_every=1, chunk=1, params=params, progress=False)

    dp = np.mean(np.asarray(run(1).state.pressure, float) - np.asarray(run(1, off).state.pressure, float),
                 axis=0)  # [ny], cell centres
    a = jax.jit(pair_accelerations, static_argnums=0)(config, scene.params, state.x,
                                                      scene.state.neighbors, state.species)
    f = np.mean(np.asarray(deposit(config.grid, stencil(config.grid, state.x, config.shape), a[:, 1]),
                           float), axis=0)  # [ny + 1], nodes
    lo, hi = 8, 24
    predicted = float(np.sum(f[lo + 1:hi + 1]))  # p_{j+1/2} - p_{j-1/2} = f_j, node by node
    assert abs(predicted) > 0.3  # the law's pressure is there to be found
    assert dp[hi] - dp[lo] == pytest.approx(predicted, rel=0.02)

    result = run(35)
    assert not result.reallocations
    d = result.diagnostics
    fit = measure_growth(d["t"], d["mode_amplitude"], d["kinetic_energy"])
    assert fit["t_window"][1] > 50 and fit["efolds"] > 1.5  # a settled exponential phase
    assert fit["growth_rate"] == pytest.approx(scene.theory["growth_rate"], rel=0.05)
