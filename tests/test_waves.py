"""Linear waves on a uniform background against their continuum frequencies (float64, CIC).

Resolutions and tolerances: 32 cells per wavelength, 4x4 (2x2 for Alfvén) particles per cell.
The scheme's own dispersion at this resolution is sin(kΔ)/(kΔ) times the CIC smoothing, about
−0.6 % for sound and magnetosonic waves and −1 % for the Alfvén wave, so 2 % is a real bound.
"""

import jax
import numpy as np
import pytest

import jaxpic
from jaxpic.diagnostics import fit_frequency, velocity_projection
from jaxpic.scenes import alfven_wave, magnetosonic_wave, sound_wave


def measured_frequency(scene, component, n_steps, save_every=2):
    probe = lambda s, p: velocity_projection(s, scene.mode, scene.config.grid.lx, component)  # noqa: E731
    run = jax.jit(jaxpic.trajectory(jaxpic.make_step(scene.config), n_steps, save_every=save_every,
                                    post_process=probe))
    _, y = run(scene.state, scene.params)
    dt = float(scene.params.dt)
    t = (np.arange(len(y)) + 1) * save_every * dt - 0.5 * dt  # velocities are at half steps
    return fit_frequency(t, np.asarray(y))


@pytest.mark.parametrize("make, component, n_steps", [
    (sound_wave, 0, 1400),          # c_s k, two periods
    (magnetosonic_wave, 0, 1000),   # sqrt(c_s² + v_A²) k with v_A = 1
    (alfven_wave, 1, 700),          # v_A k with v_A = 2 (exact in-plane fast branch, see scene)
])
def test_wave_frequency_within_two_percent(make, component, n_steps):
    scene = make(dtype="float64")
    omega = measured_frequency(scene, component, n_steps)
    assert omega == pytest.approx(scene.theory["frequency"], rel=0.02)


def test_alfven_theory_tends_to_va_k():
    # The wall-compatible mode sin(πy/ny) has k_y = π/ny: its fast-branch frequency exceeds
    # v_A k_x by O((k_y/k_x)²), 4 % at ny = 2 nx and 1 % at ny = 4 nx.
    ratios = [alfven_wave(ny=ny).theory for ny in (64, 128)]
    ratios = [th["frequency"] / th["frequency_parallel"] for th in ratios]
    assert 1.03 < ratios[0] < 1.05 and 1.005 < ratios[1] < 1.015
