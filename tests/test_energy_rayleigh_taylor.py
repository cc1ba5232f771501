"""forces="energy" on the paper's Rayleigh–Taylor scene (64², the issue's case): growth and
momentum with the scene's defaults for it, TSC and the order-3 ν-relaxation (ν = 0.5).

Tolerances, and why:
* growth: 5 % of the compressible theory, the issue's bound (measured −0.4 % for m = 1 over
  t = 0–60 and −1.6 % for m = 2 over 0–54, with ν = 0.5 of order 3, TSC, dt = 0.1, float32);
* x-momentum: float32 sums of 3e4 velocities, bounded at 1e-5 of Σ|v|.
"""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxpic
from jaxpic.diagnostics import measure_growth, mode_amplitude
from jaxpic.scenes import rayleigh_taylor

# The paper's 31,500 particles, twice 600 relaxation + 600 steps: slow, and one unit for the
# xdist workers, so the module fixture is built once (split, it was built on both).
pytestmark = [pytest.mark.slow, pytest.mark.xdist_group("relaxed_rt")]


@pytest.fixture(scope="module")
def relaxed_rt():
    """The paper's RT scene under forces=energy with the defaults it adapts (TSC, ν = 0.5 of
    order 3; dt = 0.1, float32), seeded in m = 1 and in m = 2, to t = 60: one compiled rollout
    for both."""
    out = {}
    run = None
    for m in (1, 2):
        with pytest.warns(UserWarning, match="takes shape='tsc', nu=0.5, nu_order=3"):
            scene = rayleigh_taylor(forces="energy", dt=0.1, mode=m)
        assert scene.settings["adapted"] == "shape='tsc', nu=0.5, nu_order=3"
        assert scene.config.shape.value == "tsc" and scene.config.nu_order == 3
        lx = scene.config.grid.lx
        if run is None:
            probe = lambda s, p: (mode_amplitude(s, 1, lx), mode_amplitude(s, 2, lx),  # noqa: E731
                                  0.5 * jnp.sum(s.v**2), jnp.sum(s.v[:, 0]), jnp.sum(jnp.abs(s.v)))
            run = jax.jit(jaxpic.trajectory(jaxpic.make_step(scene.config), 600, save_every=10,
                                            post_process=probe))
        _, series = run(scene.state, scene.params)
        amp, ke, px, scale = (np.asarray(series[m - 1], float), np.asarray(series[2], float),
                              np.asarray(series[3], float), np.asarray(series[4], float))
        a0 = float(mode_amplitude(scene.state, m, lx))
        out[m] = dict(scene=scene, t=np.arange(61.0), amp=np.concatenate([[a0], amp]),
                      ke=np.concatenate([[float(0.5 * jnp.sum(scene.state.v**2))], ke]),
                      px=px, scale=scale, px0=float(jnp.sum(scene.state.v[:, 0])))
    return out


@pytest.mark.parametrize("m", [1, 2])
def test_rayleigh_taylor_growth_within_five_percent_with_order_three_relaxation(relaxed_rt, m):
    r = relaxed_rt[m]
    fit = measure_growth(r["t"], r["amp"], r["ke"])
    assert fit["t_window"][1] >= 40  # a clean linear phase, not a short fit
    assert fit["growth_rate"] == pytest.approx(r["scene"].theory["growth_rate"], rel=0.05)


def test_rayleigh_taylor_x_momentum_stays_at_round_off(relaxed_rt):
    # Walls, gravity and relaxation, and still Σ v_x = 0: float32 sums of 3e4 velocities.
    for r in relaxed_rt.values():
        assert np.max(np.abs(r["px"] - r["px0"])) < 1e-5 * np.max(r["scale"])
