"""CSF surface tension (paper eqs. 21–23 after Brackbill, Kothe & Zemach) in the adiabatic scheme:
the discrete curvature, the force compiling away at σ = 0, RT with σ against the theory with σ,
a mode past the cut-off, the gradient with respect to σ, the Laplace drop, the checks."""

import math

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxpic
from jaxpic import theory
from jaxpic.theory import surface_tension as st_theory
from jaxpic.diagnostics import fit_damped_cosine, measure_growth
from jaxpic.forces.csf import curvature
from jaxpic.interp import deposit, stencil
from jaxpic.scenes import capillary_wave, laplace_drop, rayleigh_taylor
from jaxpic.schemes import make_step

# A 32 x 32 Rayleigh–Taylor box (interface 2 cells thick at y = 16, the paper's densities):
# small enough for a test, m = 1 within 1.5 % of its theory at σ = 0.
RT32 = dict(nx=32, ny=32, y_int=16.0, y_size=2.0, pm_top=12.0, dtype="float64")
SIGMA = 1.5  # k_c = (g[ρ]/σ)^{1/2} = 0.557: m = 1 (k = 0.196) and 2 (0.393) grow, m = 4 does not


def test_curvature_of_a_smooth_disc():
    # κ = −∇·n̂ of a tanh disc of radius 12, width 1.5, on the nodes: weighted by |∇ρ| its mean
    # is 1/r of the level sets it sits on (1/R to 1 %: the rim's own spread of 1/r is ±(w/R)²).
    x, y = np.meshgrid(np.arange(48.0), np.arange(49.0), indexing="ij")
    r = np.hypot(x - 24, y - 24)
    rho = 3.0 + 4.5 * (1 - np.tanh((r - 12.0) / 1.5))
    for s in (0, 1, 4):
        k = np.asarray(curvature(jnp.asarray(rho), s))
        w = np.hypot(*np.gradient(rho))
        assert (k * r * w).sum() / w.sum() == pytest.approx(1.0, abs=0.01), s


def test_zero_sigma_compiles_away(small_rt):
    # σ = 0 (the default) builds no CSF: the step's jaxpr is the plain scheme's, operation for
    # operation; σ > 0 adds the force (more operations, and σ, ε, [ρ] as params).
    kw = dict(nx=16, ny=16, y_int=8.0, y_size=2.0, rho1=2.0, rho2=6.0, pm_top=6.0, dtype="float64")
    off = rayleigh_taylor(**kw, sigma=0.0)
    on = rayleigh_taylor(**kw, sigma=0.5)
    assert off.config.csf is None and off.params.csf is None

    def jaxpr(scene):
        return str(jax.make_jaxpr(jaxpic.make_step(scene.config))(scene.state, scene.params))

    assert jaxpr(off) == jaxpr(small_rt)
    assert len(jaxpr(on)) > 1.2 * len(jaxpr(off))


def _growth(scene, n_steps):
    d = jaxpic.simulate(scene, n_steps, save_every=10, progress=False).diagnostics
    return measure_growth(d["t"], d["mode_amplitude"], d["kinetic_energy"])


def test_rt_with_sigma_m1_matches_theory():
    # m = 1 with σ = 1.5 against the exact compressible theory of the same scene with σ
    # (jaxpic.theory.diffuse_compressible(sigma=...)); 5 % as the issue asks (measured: +0.1 %,
    # and −1.4 % at σ = 0).
    scene = rayleigh_taylor(**RT32, sigma=SIGMA, mode=1)
    fit = _growth(scene, 1000)
    assert fit["t_window"][1] > 30
    assert fit["growth_rate"] == pytest.approx(scene.theory["growth_rate"], rel=0.05)
    no_sigma = rayleigh_taylor(**RT32, mode=1).theory["growth_rate"]
    assert scene.theory["growth_rate"] < 0.95 * no_sigma  # σ really lowers the target


@pytest.mark.parametrize("mode", [1, 2])
def test_incompressible_rt_with_sigma_matches_theory(mode):
    # The θ-scheme (issue 8) with CSF in Ũ (eq. 12) against the incompressible diffuse theory
    # with σ: 5 % as the issue asks (measured: m = 1 −1.6 %, m = 2 +4.4 %; at σ = 0, m = 1
    # −3.7 %; the implicit iteration gives m = 1 −1.5 %, not run here for time).
    scene = rayleigh_taylor(**RT32, scheme="incompressible", sigma=SIGMA, mode=mode)
    fit = _growth(scene, 1000)
    assert fit["t_window"][1] > 30
    assert fit["growth_rate"] == pytest.approx(scene.theory["growth_rate"], rel=0.05)


def test_implicit_csf_agrees_with_explicit_at_small_dt():
    # Far below the capillary limit the inner iteration of eq. 23 changes the force by O(θΔt U):
    # the seeded mode after 200 steps agrees with the explicit run to 1 %, and differs (the
    # iteration is really there).
    amps = []
    for iteration in ("explicit", "implicit"):
        scene = rayleigh_taylor(nx=16, ny=16, y_int=8.0, y_size=2.0, rho1=2.0, rho2=6.0,
                                dtype="float64", scheme="incompressible", sigma=0.5,
                                csf_iteration=iteration)
        d = jaxpic.simulate(scene, 200, save_every=200, progress=False).diagnostics
        amps.append(d["mode_amplitude"][-1])
    assert amps[1] == pytest.approx(amps[0], rel=0.01)
    assert amps[1] != amps[0]


def test_incompressible_zero_sigma_compiles_away():
    kw = dict(nx=16, ny=16, y_int=8.0, y_size=2.0, rho1=2.0, rho2=6.0, scheme="incompressible",
              dtype="float64")
    plain, off = rayleigh_taylor(**kw), rayleigh_taylor(**kw, sigma=0.0)
    on = rayleigh_taylor(**kw, sigma=0.5)

    def jaxpr(scene):
        return str(jax.make_jaxpr(make_step(scene.config))(scene.state, scene.params))

    assert off.config.csf is None and jaxpr(off) == jaxpr(plain)
    assert len(jaxpr(on)) > len(jaxpr(off))


@pytest.mark.xfail(strict=True, reason="measured +15 %: on particle-deposited density the CSF "
                   "restoring force of a mode is 70-90 % of its grid value (noise in n̂), see README")
def test_rt_with_sigma_m2_matches_theory():
    # Adiabatic m = 2 with σ = 1.5 (γ² halved by σ in theory): 5 % as the issue asks. It fails
    # today (0.0713 against 0.0621; at σ = 0 the same box gives −3 %; the incompressible scheme
    # passes, above), so it is marked strict xfail:
    # it turns into an error the day the force gets this right.
    scene = rayleigh_taylor(**RT32, sigma=SIGMA, mode=2)
    fit = _growth(scene, 1000)
    assert fit["growth_rate"] == pytest.approx(scene.theory["growth_rate"], rel=0.05)


def test_mode_above_cutoff_does_not_grow():
    # m = 4 (k = 0.785 > k_c = 0.557) is stable with σ = 1.5: its amplitude stays within 10 % of
    # the seed over t = 20 (measured: within 4 %), while without σ it grows 3.5x in the same
    # time. (Later the m = 4 harmonic picks up bulk convection of the layers, up to 0.02 by
    # theory, which σ does not stop: +10 % by t = 25.)
    amps = {}
    for sigma in (0.0, SIGMA):
        scene = rayleigh_taylor(**RT32, sigma=sigma, mode=4)
        d = jaxpic.simulate(scene, 400, save_every=50, progress=False).diagnostics
        amps[sigma] = d["mode_amplitude"] / d["mode_amplitude"][0]
    assert np.max(np.abs(amps[SIGMA] - 1.0)) < 0.10
    assert amps[0.0][-1] > 2.5
    assert 2 * math.pi * 4 / 32 > theory.cutoff_wavenumber(0.05, 3.0, 12.3, SIGMA)


def test_grad_of_growth_wrt_sigma_matches_finite_differences(small_rt):
    # d/dσ of a growth-rate estimate log(A(T)/A(T/2))/(T/2) of the seeded mode over a short
    # scanned run, by jax.grad and by central differences in float64 (h = 1e-6, rtol 1e-4: CIC
    # weights are piecewise smooth, so the differences must stay inside one smooth piece).
    scene = rayleigh_taylor(nx=16, ny=16, y_int=8.0, y_size=2.0, rho1=2.0, rho2=6.0, pm_top=6.0,
                            dtype="float64", sigma=0.3)
    run = jaxpic.trajectory(jaxpic.make_step(scene.config), 20, save_every=10,
                            post_process=lambda s, p: jaxpic.diagnostics.mode_amplitude(s, 1, 16.0))

    def rate(sigma):
        params = eqx.tree_at(lambda p: p.csf.sigma, scene.params, sigma)
        _, amp = run(scene.state, params)
        return jnp.log(amp[1] / amp[0]) / (10 * params.dt)

    s0 = jnp.asarray(0.3)
    rate_and_grad = jax.jit(jax.value_and_grad(rate))  # one compile for the gradient and the probes
    grad = rate_and_grad(s0)[1]
    h = 1e-6
    fd = (rate_and_grad(s0 + h)[0] - rate_and_grad(s0 - h)[0]) / (2 * h)
    assert float(grad) < 0  # tension slows the growth
    np.testing.assert_allclose(grad, fd, rtol=1e-4)


def _total_pressure_jump(scene, state, r_in, r_out):
    grid = scene.config.grid
    rho = np.asarray(deposit(grid, stencil(grid, state.x, scene.config.shape)))
    p = float(scene.params.p0) * (rho / float(scene.params.rho0)) ** float(scene.params.gamma)
    total = p + np.asarray(state.b[0]) ** 2 / (8 * math.pi)
    x, y = (np.asarray(c) for c in grid.node_coordinates())
    r = np.hypot(x - grid.lx / 2, y - grid.ly / 2)
    return total[r < r_in].mean() - total[(r > r_out) & (r < r_out + 4)].mean()


def test_laplace_drop_pressure_jump_and_parasitic_currents():
    # R = 10 cells, w = 1, σ = 1, ν = 0.1: the drop relaxes to the jump the discrete CSF force
    # supports; the total pressure (gas + B_z²/8π) inside r < R − 4 minus that in R + 4 < r <
    # R + 8, averaged over t = 50–100, is σ/R within 3 % (measured +1.9 %; +3.0 % at R = 8, where
    # the rim's own spread of 1/r across its width, ≈ π²w²/12R², adds more), and the rms particle
    # speed (the parasitic currents) stays below 1 % of the capillary velocity (σ/⟨ρ⟩R)^{1/2}
    # (measured 0.3–0.45 %, not growing).
    scene = laplace_drop(nx=56, ny=56, radius=10.0, width=1.0, sigma=1.0, nu=0.1, dtype="float64")
    run = jax.jit(jaxpic.trajectory(jaxpic.make_step(scene.config), 100, save_every=100,
                                    post_process=lambda s, p: jnp.sqrt(jnp.mean(s.v**2) * 2)))
    state, jumps, speeds = scene.state, [], []
    for _ in range(20):
        state, v = run(state, scene.params)
        jumps.append(_total_pressure_jump(scene, state, 10.0 - 4.0, 10.0 + 4.0))
        speeds.append(float(v[-1]))
    jump = np.mean(jumps[10:])
    assert jump == pytest.approx(scene.theory["pressure_jump"], rel=0.03)
    assert max(speeds) < 0.01 * scene.theory["capillary_velocity"]


# The default capillary wave (σ = 5, g = 0, heavy below, m = 1 on 32 x 32, dt = 0.1, seeded with
# the diffuse interface's own mode, ν = 0.02, amplitude 0.02, compensated CSF filter) over two
# periods (2900 steps). Signal: v_y cos(kx) weighted to the interface.
@pytest.fixture(scope="module")
def capillary_run():
    scene = capillary_wave(dtype="float64")
    k = 2 * math.pi / 32
    yi, ys = 16.0, 2.0

    def signal(s, p):
        w = jnp.exp(-(((s.x[:, 1] - yi) / (2 * ys)) ** 2))
        return s.t, jnp.mean(s.v[:, 1] * jnp.cos(k * s.x[:, 0]) * w)

    _, (t, y) = jax.jit(jaxpic.trajectory(jaxpic.make_step(scene.config), 2900, save_every=10,
                                          post_process=signal))(scene.state, scene.params)
    return scene, np.asarray(t), np.asarray(y)


def test_capillary_wave_frequency_matches_theory(capillary_run):
    # The frequency within 3 % of the theory (the tolerance) of this scene: the diffuse
    # interface with σ in the compressible, B_z-held layer (0.46 % below the incompressible
    # one). Two measures over two periods: the fit of one damped cosine (rms misfit < 2 %,
    # measured 0.5 %; ω measured −1.8 %) and the four zero crossings at odd quarter periods
    # (measured 0.1 … 1.6 % late). What is left is the scheme's own: an interfacial gravity wave
    # of the same ω without CSF runs 1.5 % below its compressible theory. With the plain
    # binomial filter (cos^8(kΔ/2) = 0.962 on the mode's curvature) ω is −3.7 %: the 3 % is then
    # missed (benchmarks/capillary_wave.py).
    scene, t, y = capillary_run
    om = scene.theory["frequency_compressible"]
    assert om == pytest.approx(scene.theory["frequency"] * (1 - 0.0046), rel=1e-3)
    fit = fit_damped_cosine(t, y, om)
    assert fit["residual"] < 0.02
    assert fit["frequency"] == pytest.approx(om, rel=0.03)
    idx = np.nonzero(np.signbit(y[:-1]) != np.signbit(y[1:]))[0]
    tz = t[idx] - y[idx] * (t[idx + 1] - t[idx]) / (y[idx + 1] - y[idx])
    assert len(tz) == 4
    np.testing.assert_allclose(tz * om / (0.5 * math.pi), [1, 3, 5, 7], rtol=0.03)


def test_compensated_filter_response():
    # On a mode cos(kx) (uniform in y) s 1-2-1 passes give cos^{2s}(k/2), and the compensating
    # pass multiplies that by 1 + s sin²(k/2) exactly (so the k² term cancels); y is untouched.
    from jaxpic.forces.csf import smooth

    x = np.arange(32)[:, None] * np.ones((1, 17))
    for m in (1, 4, 8):
        k = 2 * math.pi * m / 32
        f = jnp.asarray(np.cos(k * x))
        u = math.sin(k / 2) ** 2
        for s, comp, want in ((4, False, (1 - u) ** 4), (4, True, (1 - u) ** 4 * (1 + 4 * u))):
            np.testing.assert_allclose(smooth(f, s, comp), want * np.cos(k * x), atol=1e-12)
    assert (1 - math.sin(math.pi / 32) ** 2) ** 4 * (1 + 4 * math.sin(math.pi / 32) ** 2) > 0.999


def test_compressible_capillary_wave_tends_to_the_incompressible_one():
    # The compressible ω of the B_z-held layer rises to the incompressible one as the field (and
    # so the fast speed c) grows: (ω/ck)² → 0. Default level: 0.46 % below.
    k = 2 * math.pi / 32
    args = (k, 5.0, 12.3, 3.0, 16.0, 2.0, 32.0)
    inc = st_theory.capillary_wave(*args).frequency
    low, high = (st_theory.capillary_wave_compressible(*args, pm_top=pm, gamma=5 / 3, rho0=7.65,
                                                       p0=7.65 * 0.6) for pm in (1.0, 1e4))
    assert low == pytest.approx(inc * (1 - 0.0046), rel=1e-3)
    assert high == pytest.approx(inc, rel=1e-4) and low < high < inc


@pytest.mark.parametrize("kw,match", [(dict(seed="sharp"), "seed"),
                                      (dict(csf_filter="gauss"), "csf_filter")])
def test_bad_capillary_settings_are_refused(kw, match):
    with pytest.raises(ValueError, match=match):
        capillary_wave(nx=16, ny=16, y_int=8.0, **kw)


@pytest.mark.parametrize("kw,match", [
    (dict(sigma=-1.0), "sigma"),
    (dict(sigma=1.0, epsilon=0.0), "epsilon"),
    (dict(sigma=1.0, csf_iteration="sometimes"), "csf_iteration"),
    (dict(sigma=1.0, csf_iteration="implicit"), "incompressible"),
    (dict(sigma=400.0, dt=0.5, scheme="incompressible", csf_iteration="implicit"), "limit of implicit"),
    (dict(sigma=1.0, csf_smoothing=-1), "csf_smoothing"),
    (dict(sigma=40.0, dt=0.5), "capillary time-step limit"),
])
def test_bad_settings_are_refused(kw, match):
    with pytest.raises(ValueError, match=match):
        rayleigh_taylor(nx=16, ny=16, y_int=8.0, y_size=2.0, **kw)


def test_theory_capillary_wave_is_the_sigma_eigenproblem():
    # ω² = (σk²/[ρ] − g) μ with μ the diffuse factor per unit gravity; a thin interface gives
    # the sharp capillary wave between the same walls (2e-2: the thickness correction at
    # k y_size = 0.04 is 1.4 %).
    k = 2 * math.pi / 32
    wave = st_theory.capillary_wave(k, 5.0, 12.3, 3.0, 16.0, 0.2, 32.0, n=8000)
    assert wave.frequency == pytest.approx(wave.frequency_sharp, rel=2e-2)
    thick = st_theory.capillary_wave(k, 5.0, 12.3, 3.0, 16.0, 2.0, 32.0)
    # ([ρ] of the theory is ρ(Ly) − ρ(0) of the tanh, 2e-7 short of ρ2 − ρ1 at 8 widths)
    assert thick.frequency**2 == pytest.approx((5.0 * k * k / (3.0 - 12.3)) * thick.mu, rel=1e-6)
    assert thick.frequency < thick.frequency_sharp
    assert st_theory.laplace_jump(2.0, 8.0) == 0.25


def test_drop_tension_reads_csf_sigma_on_the_balanced_drop():
    # The CSF drop as built (σ = 1, R = 10, t = 0): B_z holds the jump σ/R against CSF's force, so
    # the force moment (CSF is a grid force) is near zero and drop_tension's σ = R (Δp − S) is σ.
    # Measured: R Δp 0.999, R S −0.026 (the shape function's lean at the rim), σ 1.025; 5 % asked.
    # Without CSF in the moment S would be ≈ Δp and σ ≈ 0.
    from jaxpic import surface_tension

    scene = laplace_drop(nx=40, ny=40, radius=10.0, width=1.0, sigma=1.0, dtype="float64")
    t = surface_tension.drop_tension(scene, scene.state)
    assert abs(t["moment"]["total"]) < 0.05 * 0.1
    assert t["sigma"] == pytest.approx(1.0, rel=0.05)
