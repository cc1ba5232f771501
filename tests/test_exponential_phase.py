"""The growth rate is the exponential phase's rate (``measure_growth``), not a fit of how the start
settles: a start that stalls gives the eigenmode's rate, and a run with no exponential phase
says so instead of printing a number."""

import dataclasses

import numpy as np
import pytest

import jaxpic
from jaxpic.diagnostics import NoLinearPhase, fit_exponential, measure_growth
from jaxpic.scenes import rayleigh_taylor
from jaxpic.schemes.incompressible import initial_state


def _series(t, a):
    return measure_growth(t, a, a**2)  # √KE ∝ a here


def test_a_stall_then_growth_gives_the_growth_rate():
    # A ringing, decaying start (20x the growing mode at t = 0) then e^{0.07 t}: the stall
    # dominates until t ≈ 45. The window moves past it and returns γ to 0.5 %; a two-exponential
    # fit from t = 0 to the same end cannot fit it (rms misfit ≫ 1 %).
    t = np.arange(0.0, 90.0, 0.5)
    a = 0.001 * np.exp(0.07 * t) + 0.02 * np.exp(-t / 6.0) * (1.0 + 0.5 * np.cos(1.1 * t))
    fit = _series(t, a)
    assert fit["growth_rate"] == pytest.approx(0.07, rel=0.005)
    assert fit["t_window"][0] >= 20.0 and fit["efolds"] > 2.0 and fit["warnings"] == []
    assert fit_exponential(t[t <= fit["t_window"][1]], a[t <= fit["t_window"][1]])[1] > 0.05


def test_an_eigenmode_start_keeps_the_window_from_t0():
    # cosh(γt) until it saturates at t = 50: the model is exact, so the window starts at 0; the
    # 1 % residual bound lets the window take in the start of saturation, which lowers the rate
    # by 0.8 % here (measured).
    t = np.arange(0.0, 60.0, 0.5)
    a = np.cosh(0.05 * t) * np.where(t < 50, 1.0, np.exp(-0.02 * (t - 50) ** 2))  # saturates at 50
    fit = _series(t, a)
    assert fit["t_window"][0] == 0.0 and 45.0 <= fit["t_window"][1] <= 52.0
    assert fit["growth_rate"] == pytest.approx(0.05, rel=0.01)


@pytest.mark.parametrize("kind, a_of_t, why", [
    ("no growth", lambda t: 0.01 * (1.0 + 0.05 * np.sin(0.3 * t)), "never grows"),
    ("decay", lambda t: 0.01 * np.exp(-0.03 * t), "never grows"),
    # grows 20x in the first few samples, then sits at saturation: nonlinear from the start
    ("nonlinear", lambda t: 0.05 + 1.0 * np.tanh(t / 3.0) + 0.02 * np.sin(2.0 * t), "nonlinear from the start"),
])
def test_no_exponential_phase_is_reported(kind, a_of_t, why):
    t = np.arange(0.0, 100.0, 0.5)
    with pytest.raises(NoLinearPhase, match=f"no exponential phase: .*{why}"):
        _series(t, a_of_t(t))


@pytest.mark.slow
def test_a_stalled_run_gives_the_eigenmode_seeded_runs_rate():
    # The paper's RT under the θ-scheme (64 x 64, dt = 1; m = 1 theory 0.0477), seeded two ways:
    # by the paper's eigenmode velocity (a cosh start), and off the eigenmode: particles displaced
    # by τ v0 and the velocity reversed, with γτ = 1.3, which is mostly the decaying mode, so
    # the seeded harmonic falls to zero near t = 17 and only then grows (the growing part starts
    # 0.15 of the seed). Measured: 0.0472 and 0.0465 (-1.5 %); the bound is 2 %. A fit
    # from t = 0 (the old measurement) cannot pass the dip.
    scene = rayleigh_taylor(scheme="incompressible", dt=1.0, amplitude=0.01)
    tau = 1.3 / scene.theory["growth_rate"]
    off = dataclasses.replace(scene, state=initial_state(scene.config, scene.state.x + tau * scene.state.v,
                                                         -scene.state.v))
    rates = {}
    for name, s in (("eigen", scene), ("off", off)):
        d = jaxpic.simulate(s, 170, save_every=1, progress=False).diagnostics
        rates[name] = measure_growth(d["t"], d["mode_amplitude"], d["kinetic_energy"])
    eigen, stalled = rates["eigen"], rates["off"]
    assert eigen["t_window"][0] == 0.0 and stalled["t_window"][0] >= 20.0  # past the dip
    assert stalled["growth_rate"] == pytest.approx(eigen["growth_rate"], rel=0.02)
    assert eigen["growth_rate"] == pytest.approx(scene.theory["growth_rate"], rel=0.02)
    assert stalled["efolds"] > 3.0 and not stalled["warnings"]
