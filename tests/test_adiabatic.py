"""The adiabatic scheme: rest, conservation, purity (jit / grad / vmap), the NaN guard, and that
only the physics a scene needs is compiled."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxpic
from jaxpic.diagnostics import diagnose
from jaxpic.scenes import magnetosonic_wave, sound_wave, uniform_gas


def run_diagnostics(scene, n_steps, save_every=10, params=None):
    params = scene.params if params is None else params
    run = jax.jit(jaxpic.trajectory(jaxpic.make_step(scene.config), n_steps, save_every=save_every,
                                    post_process=lambda s, p: diagnose(scene.config, p, s)))
    return run(scene.state, params)


def test_lattice_gas_stays_exactly_at_rest():
    scene = uniform_gas(dtype="float64")
    final, d = run_diagnostics(scene, 300)
    assert float(jnp.max(d["kinetic_energy"])) < 1e-20  # a perfect lattice feels no force at all
    np.testing.assert_allclose(final.x, scene.state.x, rtol=0, atol=1e-12)


def test_noisy_gas_does_not_heat_and_loses_nothing():
    # Random positions: pressure noise sets the gas moving; with the ν-relaxation of eq. 6 on
    # (ν = 0.1) it must settle at or below that noise level, never heat. (With ν = 0 a noisy
    # gas heats steadily, KE ∝ t: the multi-streaming the paper's ν is there to prevent; the
    # quiet-start scenes run at ν = 0.) It must keep every particle inside, and its mass.
    scene = uniform_gas(load="random", ppc_side=3, dtype="float64", nu=0.1)
    final, d = run_diagnostics(scene, 600)
    ke = np.asarray(d["kinetic_energy"])
    n = len(ke) // 3
    middle, last = ke[n : 2 * n].mean(), ke[2 * n :].mean()
    assert last < 1.3 * middle, (middle, last)  # fluctuations of a few per cent; a drift fails
    assert np.all(np.asarray(d["n_particles"]) == scene.state.x.shape[0])
    np.testing.assert_allclose(d["mass"], scene.state.x.shape[0], rtol=1e-12)
    x = np.asarray(final.x)
    assert np.all((x[:, 0] >= 0) & (x[:, 0] <= 16) & (x[:, 1] >= 0) & (x[:, 1] <= 16))


def test_x_momentum_is_conserved_to_round_off(small_rt):
    # No net x-force acts in the RT scene: pressure, magnetic pressure and the ν-relaxation all
    # conserve Σ v_x exactly (deposit and gather share weights; x is periodic). Kick the
    # particles with random velocities so that a non-conserving term would show.
    key = jax.random.PRNGKey(0)
    kick = 0.05 * jax.random.normal(key, small_rt.state.v.shape, dtype=jnp.float64)
    state = jaxpic.PICState(x=small_rt.state.x, v=small_rt.state.v + kick, b=small_rt.state.b,
                            t=small_rt.state.t, step=small_rt.state.step)
    scene = jaxpic.scenes.Scene(small_rt.name, jaxpic.Adiabatic(
        grid=small_rt.config.grid, shape=small_rt.config.shape, field="z", relax=True),
        small_rt.params, state, small_rt.settings, small_rt.theory)
    params = eqx_replace(small_rt.params, nu=0.3)
    _, d = run_diagnostics(scene, 200, params=params)
    px = np.asarray(d["momentum_x"])
    p0 = float(jnp.sum(state.v[:, 0]))
    scale = float(jnp.sum(jnp.abs(state.v[:, 0])))
    assert np.max(np.abs(px - p0)) < 1e-11 * scale


def eqx_replace(params, **kw):
    import equinox as eqx

    names = list(kw)
    return eqx.tree_at(lambda p: [getattr(p, n) for n in names], params,
                       [jnp.asarray(v, params.dt.dtype) for v in kw.values()])


def test_step_is_pure_grad_matches_finite_differences(small_rt):
    # jax.grad of a scalar of a short scanned run with respect to g, against central
    # differences in float64. CIC weights are only piecewise smooth (kinks where a particle
    # crosses a cell edge), so the difference step is small, 1e-7, and rtol 1e-5.
    step = jaxpic.make_step(small_rt.config)
    run = jaxpic.trajectory(step, 20, save_every=20)

    def loss(g):
        params = eqx_replace(small_rt.params, g=g)
        final, _ = run(small_rt.state, params)
        return jnp.sum(final.v[:, 1] ** 2)

    g0 = float(small_rt.params.g)
    grad = jax.jit(jax.grad(loss))(jnp.asarray(g0))
    h = 1e-7
    fd = (loss(jnp.asarray(g0 + h)) - loss(jnp.asarray(g0 - h))) / (2 * h)
    np.testing.assert_allclose(grad, fd, rtol=1e-5)


def test_vmap_over_g_matches_separate_runs(small_rt):
    step = jaxpic.make_step(small_rt.config)
    run = jaxpic.trajectory(step, 10, save_every=10)
    gs = jnp.array([0.0, 0.05, 0.1])

    def final_vy(g):
        final, _ = run(small_rt.state, eqx_replace(small_rt.params, g=g))
        return jnp.sum(final.v[:, 1])

    batched = jax.jit(jax.vmap(final_vy))(gs)
    single = jnp.stack([final_vy(g) for g in gs])
    np.testing.assert_allclose(batched, single, rtol=1e-10, atol=1e-12)
    assert len(set(np.round(np.asarray(batched), 8))) == 3  # g really changes the run


def test_non_finite_run_stops_with_step_and_quantity():
    scene = sound_wave(nx=8, ny=4, ppc_side=2, amplitude=0.01, dtype="float64")
    bad = eqx_replace(scene.params, dt=float("inf"))
    scene = jaxpic.scenes.Scene(scene.name, scene.config, bad, scene.state, scene.settings, {})
    with pytest.raises(jaxpic.NonFiniteError, match=r"step 1 .*particle positions"):
        jaxpic.simulate(scene, 20, save_every=10, progress=False)


def test_only_required_physics_is_compiled():
    # A hydrodynamic scene carries no B and scatters once per step (density); a B_z scene
    # also deposits the fluid velocity for the induction equation: momentum at step 6 (2
    # scatters) and density and momentum at the half-step positions of step 10 (3 scatters).
    hydro = sound_wave(nx=8, ny=4, ppc_side=2)
    mhd = magnetosonic_wave(nx=8, ny=4, ppc_side=2)
    assert hydro.state.b is None and mhd.state.b.shape == (1, 8, 5)

    def n_scatters(scene):
        jaxpr = jax.make_jaxpr(jaxpic.make_step(scene.config))(scene.state, scene.params)
        return str(jaxpr).count("scatter-add") + str(jaxpr).count("scatter_add")

    assert n_scatters(hydro) == 1
    assert n_scatters(mhd) == 6


def test_full_field_with_zero_in_plane_part_matches_bz_only():
    # "xyz" stores all three components; with B_x = B_y = 0 it must reproduce the B_z-only
    # scheme step for step (the in-plane terms vanish identically).
    scene = magnetosonic_wave(nx=8, ny=4, ppc_side=2, dtype="float64")
    full_b = jnp.concatenate([jnp.zeros((2,) + scene.state.b.shape[1:]), scene.state.b])
    full = jaxpic.Adiabatic(grid=scene.config.grid, shape=scene.config.shape, field="xyz")
    state_full = jaxpic.PICState(x=scene.state.x, v=scene.state.v, b=full_b, t=scene.state.t,
                                 step=scene.state.step)
    a, _ = jaxpic.trajectory(jaxpic.make_step(scene.config), 50)(scene.state, scene.params)
    b, _ = jaxpic.trajectory(jaxpic.make_step(full), 50)(state_full, scene.params)
    np.testing.assert_allclose(b.x, a.x, rtol=0, atol=1e-13)
    np.testing.assert_allclose(b.b[2], a.b[0], rtol=1e-13)
    assert float(jnp.max(jnp.abs(b.b[:2]))) == 0.0
