"""forces="energy" on the paper's Rayleigh–Taylor scene (64², the issue's case): growth and
momentum with the scene's defaults for it, TSC and the order-3 ν-relaxation (ν = 0.5).

Tolerances, and why:
* growth: 5 % of the compressible theory, the issue's bound (measured −0.4 % for m = 1 over
  t = 0–60, with ν = 0.5 of order 3, TSC, dt = 0.1, float32). m = 2 (−1.6 % over 0–54, float32
  and float64) is docs/energy.md's table: a second scene build and run of 31,500 particles,
  18 CPU seconds, that the suite leaves out;
* x-momentum: float32 sums of 3e4 velocities, bounded at 1e-5 of Σ|v|.
"""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxpic
from jaxpic.diagnostics import measure_growth, mode_amplitude
from jaxpic.scenes import rayleigh_taylor

# The paper's 31,500 particles, 600 relaxation + 600 steps: slow, and one unit for the xdist
# workers, so the module fixture is built once (split, it was built on both).
pytestmark = [pytest.mark.slow, pytest.mark.xdist_group("relaxed_rt")]


@pytest.fixture(scope="module")
def relaxed_rt():
    """The paper's RT scene under forces=energy with the defaults it adapts (TSC, ν = 0.5 of
    order 3; dt = 0.1, float32), seeded in m = 1, to t = 60."""
    with pytest.warns(UserWarning, match="takes shape='tsc', nu=0.5, nu_order=3"):
        scene = rayleigh_taylor(forces="energy", dt=0.1, mode=1)
    assert scene.settings["adapted"] == "shape='tsc', nu=0.5, nu_order=3"
    assert scene.config.shape.value == "tsc" and scene.config.nu_order == 3
    lx = scene.config.grid.lx
    probe = lambda s, p: (mode_amplitude(s, 1, lx), 0.5 * jnp.sum(s.v**2),  # noqa: E731
                          jnp.sum(s.v[:, 0]), jnp.sum(jnp.abs(s.v)))
    run = jax.jit(jaxpic.trajectory(jaxpic.make_step(scene.config), 600, save_every=10,
                                    post_process=probe))
    _, (amp, ke, px, scale) = run(scene.state, scene.params)
    v0 = scene.state.v
    return dict(scene=scene, t=np.arange(61.0),
                amp=np.concatenate([[float(mode_amplitude(scene.state, 1, lx))], np.asarray(amp, float)]),
                ke=np.concatenate([[float(0.5 * jnp.sum(v0**2))], np.asarray(ke, float)]),
                px=np.asarray(px, float), scale=np.asarray(scale, float), px0=float(jnp.sum(v0[:, 0])))


def test_rayleigh_taylor_growth_within_five_percent_with_order_three_relaxation(relaxed_rt):
    r = relaxed_rt
    fit = measure_growth(r["t"], r["amp"], r["ke"])
    assert fit["t_window"][1] >= 40  # a clean linear phase, not a short fit
    assert fit["growth_rate"] == pytest.approx(r["scene"].theory["growth_rate"], rel=0.05)


def test_rayleigh_taylor_x_momentum_stays_at_round_off(relaxed_rt):
    # Walls, gravity and relaxation, and still Σ v_x = 0: float32 sums of 3e4 velocities.
    r = relaxed_rt
    assert np.max(np.abs(r["px"] - r["px0"])) < 1e-5 * np.max(r["scale"])
