"""The differentiable growth rate: the same fit as measure_growth, gradients that match central
finite differences in float64 through the run, a balanced start rebuilt from params."""

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxpic import growth
from jaxpic.scenes import rayleigh_taylor
from jaxpic.diagnostics import fit_exponential


def test_fit_matches_the_scipy_fit_and_differentiates():
    # A cosh-like start turning exponential, with 1 % multiplicative ripple: the JAX fit and
    # SciPy's bounded search (xatol 1e-7) agree to 1e-6 relative.
    t = np.linspace(0.0, 30.0, 31)
    y = (0.7 * np.exp(0.08 * t) + 0.3 * np.exp(-0.08 * t)) * (1 + 0.01 * np.sin(1.7 * t))
    ref, _ = fit_exponential(t, y)
    fit = jax.jit(growth.fit_growth)
    got = float(fit(jnp.asarray(t), jnp.asarray(y)))
    assert got == pytest.approx(ref, rel=1e-6)
    # implicit differentiation of the minimiser: dγ/dy_i against central differences
    grad = np.asarray(jax.jit(jax.grad(fit, argnums=1))(jnp.asarray(t), jnp.asarray(y)))
    for i in (0, 15, 30):
        h = 1e-6 * y[i]
        up, dn = y.copy(), y.copy()
        up[i] += h
        dn[i] -= h
        fd = (float(fit(jnp.asarray(t), jnp.asarray(up))) - float(fit(jnp.asarray(t), jnp.asarray(dn)))) / (2 * h)
        assert grad[i] == pytest.approx(fd, rel=1e-5, abs=1e-9)


def test_balanced_setup_rebuilds_the_scenes_field(small_rt):
    b = growth.balanced_setup(small_rt)(small_rt.params, small_rt.state).b
    np.testing.assert_allclose(np.asarray(b), np.asarray(small_rt.state.b), rtol=1e-13, atol=1e-13)


def test_balanced_setup_counts_the_pair_force_where_the_scene_does():
    # Two fluids with the pair force in the balance (sr_start="balanced"): the JAX rebuild gives
    # the scene's B_z; with twice the unlike excess it gives another one (the balance follows χ).
    s = rayleigh_taylor(nx=16, ny=16, y_int=8.0, y_size=2.0, rho1=2.0, rho2=6.0, pm_top=6.0,
                        dtype="float64", short_range="soft", sr_coupling="grid", sr_start="balanced",
                        r_eq=1.5, sr_amplitude=0.05, sr_cross=0.6)
    setup = growth.balanced_setup(s)
    np.testing.assert_allclose(np.asarray(setup(s.params, s.state).b), np.asarray(s.state.b), rtol=1e-13, atol=1e-13)
    more = eqx.tree_at(lambda p: p.sr.sr_cross, s.params, jnp.asarray(1.2))
    assert float(jnp.max(jnp.abs(setup(more, s.state).b - s.state.b))) > 1e-3


def test_window_must_hold_four_samples(small_rt):
    with pytest.raises(ValueError, match="must hold >= 4"):
        growth.make_growth_rate(small_rt.config, 100, save_every=10, window=(5, 7))


@pytest.mark.slow
def test_growth_rate_gradient_matches_central_differences(small_rt):
    # γ of mode 1 over 400 steps (t = 20, the linear phase of the small scene), with the
    # balance rebuilt from params; every float param of the run at once. The CIC stencil and the
    # wall reflections make γ piecewise smooth: central differences converge to the gradient only
    # as h → 0 (dt: 3 % off at h = 1e-3 dt, 3e-6 at 1e-6 dt), so h = 1e-6 × value, tolerance 1e-4.
    s = small_rt
    rate = growth.make_growth_rate(s.config, 400, save_every=10, setup=growth.balanced_setup(s))
    one = jnp.asarray(1.0)
    value = jax.jit(lambda p: rate(p, s.state, one))
    grad = jax.jit(jax.grad(lambda p: rate(p, s.state, one)))(s.params)
    assert float(value(s.params)) == pytest.approx(s.theory["growth_rate"], rel=0.02)
    for name in ("g", "dt", "gamma", "p0", "rho0"):
        v0 = float(getattr(s.params, name))
        h = 1e-6 * v0
        # the leaf's own dtype, not a weak-typed scalar: one compiled ``value`` for every probe
        at = lambda v, name=name: eqx.tree_at(lambda p: getattr(p, name), s.params,  # noqa: E731
                                              jnp.asarray(v, getattr(s.params, name).dtype))
        fd = (float(value(at(v0 + h))) - float(value(at(v0 - h)))) / (2 * h)
        assert float(getattr(grad, name)) == pytest.approx(fd, rel=1e-4), name
    assert float(grad.g) == pytest.approx(float(value(s.params)) / (2 * 0.05), rel=0.1)  # γ ∝ √g
