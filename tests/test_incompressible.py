"""The incompressible θ-scheme (paper eqs. 11–20): projection, solvers, waves, RT growth, energy,
gradients. Every tolerance says why."""

import functools
import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxpic
from jaxpic import cli, io, solvers, theory
from jaxpic.diagnostics import diagnose, fit_frequency, measure_growth
from jaxpic.scenes import rayleigh_taylor
from jaxpic.schemes import make_step
from jaxpic.simulate import trajectory

TOL = 1e-9


@functools.partial(jax.jit, static_argnums=(0, 3, 4))
def _solve(method, k, b, tol, max_iter):
    return solvers.solve(method, k, b, jnp.zeros(b.shape, b.dtype), tol=tol, max_iter=max_iter,
                         omega=1.8)


def _density(nx, ny, noise, key=0):
    y = jnp.arange(ny + 1.0)
    rho = 7.65 + 4.65 * jnp.tanh((y - ny / 2) / 4.0)
    return rho[None, :] * (1.0 + noise * jax.random.normal(jax.random.PRNGKey(key), (nx, ny + 1)))


def test_divergence_adjoint_is_the_transpose():
    # D and Dᵀ are written by hand; the projection's symmetry rests on this (float64 rounding).
    psi = jax.random.normal(jax.random.PRNGKey(1), (8, 6))
    dt = jax.linear_transpose(solvers.divergence, jnp.zeros((2, 8, 7)))(psi)[0]
    np.testing.assert_allclose(solvers.divergence_adjoint(psi), dt, atol=1e-14)


@pytest.fixture(scope="module")
def projections():
    """Ũ random (normal component zero on the walls), ρ stratified with 5 % noise, 16 x 16."""
    nx, ny = 16, 16
    k = solvers.coefficients(_density(nx, ny, 0.05))
    u = jax.random.normal(jax.random.PRNGKey(2), (2, nx, ny + 1))
    u = u.at[1, :, 0].set(0.0).at[1, :, -1].set(0.0)
    out = {}
    for method in solvers.SOLVERS:
        psi, res, it = _solve(method, k, -solvers.divergence(u), TOL, 20_000)
        out[method] = (u + k * solvers.divergence_adjoint(psi), float(res), int(it))
    return out


@pytest.mark.parametrize("method", solvers.SOLVERS)
def test_projected_velocity_is_divergence_free_to_the_tolerance(projections, method):
    u, res, it = projections[method]
    assert res <= TOL and it < 20_000  # converged, not stopped by the cap
    # the reported residual is the divergence itself (b − Aψ = −D U), up to rounding
    assert float(jnp.max(jnp.abs(solvers.divergence(u)))) <= TOL * (1 + 1e-3)


def test_sor_and_cg_give_the_same_velocity(projections):
    # Both stop at max|D U| <= 1e-9; the velocities then differ by the solve error times the
    # conditioning (ψ error ≈ residual/λ_min, λ_min ≈ 1e-3 here): 1e-5 bounds it with margin.
    u_sor, u_cg = projections["sor"][0], projections["cg"][0]
    assert float(jnp.max(jnp.abs(u_sor - u_cg))) < 1e-5
    assert projections["cg"][2] < projections["sor"][2] / 10  # the preconditioner earns its keep


def test_hydrostatic_projection_is_exact():
    # A row-uniform stratification at rest: Ũ = −g θΔt ŷ; the projection must return U = 0 and
    # ψ = p θΔt with ∂ψ/∂y = −ρ g θΔt (discretely, at the node rows between the walls).
    nx, ny, g_dt = 16, 16, 0.05 * 0.25
    rho = _density(nx, ny, 0.0)
    k = solvers.coefficients(rho)
    u = jnp.zeros((2, nx, ny + 1)).at[1].set(-g_dt).at[1, :, 0].set(0.0).at[1, :, -1].set(0.0)
    psi, res, _ = _solve("cg", k, -solvers.divergence(u), 1e-12, 20_000)
    un = u + k * solvers.divergence_adjoint(psi)
    assert float(jnp.max(jnp.abs(un))) < 1e-10
    np.testing.assert_allclose(np.diff(psi[0]), -g_dt * rho[0, 1:-1], rtol=1e-9)


def test_scene_knobs_are_checked_before_running():
    for kw, words in ((dict(theta=0.4), "theta must lie in [0.5, 1]"),
                      (dict(solver="gauss"), "solver must be one of sor, cg"),
                      (dict(tol=-1.0), "tol"), (dict(omega=2.0), "omega"),
                      (dict(dt=30.0), "N dt"), (dict(projection_filter="gauss"), "projection_filter"),
                      (dict(projection_smoothing=9), "projection_smoothing")):
        with pytest.raises(ValueError, match=words.replace("[", r"\[").replace("]", r"\]")):
            rayleigh_taylor(scheme="incompressible", **kw)
    with pytest.raises(ValueError, match="scheme must be one of"):
        rayleigh_taylor(scheme="implicit")
    # no sound-speed limit: dt = 2 is 40x the adiabatic scheme's and is accepted
    scene = rayleigh_taylor(scheme="incompressible", dt=2.0)
    assert float(scene.params.dt) == 2.0 and scene.theory["growth_rate"] == pytest.approx(0.0477, abs=1e-4)


def test_the_compensated_projection_filter_keeps_a_modes_buoyancy_and_removes_the_grid_scale():
    # A density mode cos(kx) through s (1, 2, 1) passes keeps (1 − q)^s, q = sin²(k/2); the
    # compensating pass multiplies that by 1 + s q: flat to O(k⁴), and still 0 at the grid scale
    # (k = π). Exact linear filters on a y-uniform field (the y passes leave it alone): 1e-12.
    from jaxpic.schemes.incompressible import smooth

    x = jnp.arange(32.0)[:, None] * jnp.ones((1, 17))
    for m in (2, 3, 16):
        k = 2 * math.pi * m / 32
        q = math.sin(k / 2) ** 2
        rho = 3.0 + jnp.cos(k * x)
        for s in (2, 3, 4):
            for compensate, response in ((False, (1 - q) ** s), (True, (1 - q) ** s * (1 + s * q))):
                out = smooth(rho, s, compensate) - 3.0
                assert np.max(np.abs(out - response * jnp.cos(k * x))) < 1e-12, (m, s, compensate)
    k = 2 * math.pi * 2 / 32  # λ = 16 cells: the binomial pair keeps 0.925, compensated 0.9957
    q = math.sin(k / 2) ** 2
    assert (1 - q) ** 2 < 0.93 and (1 - q) ** 2 * (1 + 2 * q) > 0.995


@functools.lru_cache(maxsize=4)
def _signed_mode_run(config, mode, n_steps):
    k = 2 * math.pi * mode / config.grid.lx

    def post(s, p):
        return jnp.mean(s.v[:, 1] * jnp.cos(k * s.x[:, 0])), jnp.max(jnp.abs(s.v))

    return jax.jit(trajectory(make_step(config), n_steps, post_process=post))


def _signed_mode(scene, n_steps):
    """Σ_p v_y cos(kx) / N and max |v| after each step (the seeded standing wave, signed)."""
    return _signed_mode_run(scene.config, scene.mode, n_steps)(scene.state, scene.params)[1]


def test_fluid_at_rest_stays_at_rest():
    # The paper's profile with gravity reversed (stable) and no seed, dt = 1 (the wave test's
    # compiled run): the loader's ~2 % x-ripple of the deposited density drives flow, and pure
    # FLIP never damps the particles' sub-grid velocities, so the fastest particle's speed creeps
    # up. Measured max |v|: 0.018 c_s after 150 steps (1 % of the free-fall speed
    # sqrt(g Ly) = 1.8; 0.44 on a 32 x 32 box without the density smoothing), 0.065 after
    # 300. Bounds: 0.03 and 0.1.
    scene = rayleigh_taylor(scheme="incompressible", g=-0.05, amplitude=0.0, dt=1.0)
    _, vmax = _signed_mode(scene, 300)
    assert float(vmax[149]) < 0.03 and float(vmax[-1]) < 0.1


def test_stable_interface_oscillates_at_the_interfacial_wave_frequency():
    # Gravity reversed under the paper's profile (64 x 64): an interfacial gravity wave whose
    # frequency equals the RT growth rate of the same profile, 0.0477 (jaxpic.theory.waves).
    # Measured: -0.7 % over 300 steps of dt = 1 (2.3 periods, 4 zero crossings); 3 % required.
    scene = rayleigh_taylor(scheme="incompressible", g=-0.05, amplitude=0.01, dt=1.0)
    amp, _ = _signed_mode(scene, 300)
    t = np.arange(1, 301) - 0.5  # v is U_p^{n+1/2}
    omega = fit_frequency(t, np.asarray(amp))
    assert scene.theory["frequency"] == pytest.approx(0.04768, abs=1e-4)
    assert omega == pytest.approx(scene.theory["frequency"], rel=0.03)


def test_alfven_wave_runs_at_va_k_under_the_projection():
    # The B path of the θ-scheme (Lorentz force of eq. 11, induction of eqs. 16 and 19): a
    # standing Alfvén wave along a uniform B_x, seeded divergence-free (32 x 32, 2 x 2 per cell,
    # v_A = 2, float64, dt = 0.2, two periods). Incompressible MHD gives ω = v_A k_x for any k_y;
    # the compressible fast branch of the same wall mode (k_y = π/32) would be 12 % higher, so
    # 2 % tells the two apart. Measured: −0.9 % (the grid's dispersion, as in the adiabatic test).
    from jaxpic.diagnostics import velocity_projection
    from jaxpic.scenes import alfven_wave

    scene = alfven_wave(scheme="incompressible", ny=32, dt=0.2, dtype="float64")
    probe = lambda s, p: velocity_projection(s, scene.mode, scene.config.grid.lx, 1)  # noqa: E731
    _, y = jax.jit(trajectory(make_step(scene.config), 160, post_process=probe))(scene.state, scene.params)
    omega = fit_frequency(np.arange(1, 161) * 0.2 - 0.1, np.asarray(y))  # v is U_p^{n+1/2}
    assert scene.theory["frequency"] == pytest.approx(2.0 * 2 * math.pi / 32, rel=1e-12)
    assert omega == pytest.approx(scene.theory["frequency"], rel=0.02)
    with pytest.raises(ValueError, match="theta must lie"):
        alfven_wave(scheme="incompressible", theta=0.3)
    with pytest.raises(ValueError, match="scheme must be"):
        alfven_wave(scheme="implicit")


def test_interfacial_wave_theory_is_the_reversed_growth_rate():
    k, prof = theory.wavenumber(1), theory.paper_profile()
    w = theory.interfacial_wave_frequency(k, 0.05, prof, reversed_gravity=True)
    assert w == pytest.approx(theory.diffuse_incompressible(k, 0.05, prof), rel=1e-12)
    light_on_top = theory.TanhProfile(12.3, 3.0)  # ρ falls with height under ordinary gravity
    assert theory.interfacial_wave_frequency(k, 0.05, light_on_top) == pytest.approx(w, rel=1e-6)
    with pytest.raises(ValueError, match="unstable"):
        theory.interfacial_wave_frequency(k, 0.05, prof)


@pytest.mark.slow
@pytest.mark.parametrize("dt, rel", [(0.5, 0.05), (1.0, 0.10)])
@pytest.mark.parametrize("mode", [1, 2])
def test_rayleigh_taylor_growth_matches_the_incompressible_theory(mode, dt, rel):
    # The paper's run (64 x 64, ≈31,500 particles) under the θ-scheme, judged against the
    # diffuse incompressible theory of its profile (m = 1: 0.0477). Measured (float32, CG):
    # m = 1: -1.3 % at dt = 0.5 and 1; m = 2: -3.2 % at both (the m = 2 theory is 0.0605).
    scene = rayleigh_taylor(scheme="incompressible", mode=mode, dt=dt)
    result = jaxpic.simulate(scene, round(100 / dt), save_every=1, progress=False)
    d = result.diagnostics
    fit = measure_growth(d["t"], d["mode_amplitude"], d["kinetic_energy"])
    assert fit["t_window"][1] > 30
    assert fit["growth_rate"] == pytest.approx(scene.theory["growth_rate"], rel=rel)
    assert np.max(d["solver_residual"][d["t"] <= fit["t_window"][1]]) <= 1e-5


@pytest.mark.slow
def test_energy_is_conserved_in_the_linear_phase():
    # KE + PE over 500 steps (dt = 0.2, t = 100) of the paper's run seeded at 0.01, all inside
    # the linear phase (the mode grows ~100x). The paper's code "lost a substantial part of its
    # kinetic energy" in 500 steps. Measured (float32 and float64 alike): max |Δ(KE + PE)| = 10.8
    # = 1.9 % of the kinetic energy gained (558); bound 3 % (a lost "substantial part" would be
    # tens of per cent). float32, saved every step: the growth tests' compiled run.
    scene = rayleigh_taylor(scheme="incompressible", dt=0.2, amplitude=0.01)
    result = jaxpic.simulate(scene, 500, save_every=1, progress=False)
    d = result.diagnostics
    gained = d["kinetic_energy"][-1] - d["kinetic_energy"][0]
    drift = np.max(np.abs(d["total_energy"] - d["total_energy"][0]))
    assert gained > 10 * d["kinetic_energy"][0]  # the instability did grow
    assert drift < 0.03 * gained
    assert "thermal_energy" not in d  # no adiabatic gas in this scheme


def test_gradient_wrt_gravity_matches_finite_differences():
    # d(KE after 6 steps)/dg through the CG projection (lineax's implicit differentiation),
    # float64, on a 16 x 16 box (SOR's, by lax.custom_linear_solve, was checked the same way
    # when written; it costs a minute of compile here). Central differences with h = 1e-5 g have error ~h² ≈ 1e-10 relative; the
    # solve tolerance 1e-12 adds ~1e-8; 1e-5 relative bounds both.
    scene = rayleigh_taylor(scheme="incompressible", nx=16, ny=16, y_int=8.0, y_size=2.0,
                            rho1=2.0, rho2=6.0, dt=0.5, dtype="float64", tol=1e-12,
                            max_iter=5000)
    run = trajectory(make_step(scene.config), 6)

    @jax.jit
    def loss(g):
        params = scene.params.__class__(**{**vars(scene.params), "g": g})
        return diagnose(scene.config, params, run(scene.state, params)[0])["kinetic_energy"]

    g0 = scene.params.g
    grad = float(jax.grad(loss)(g0))
    h = 1e-5 * float(g0)
    fd = (float(loss(g0 + h)) - float(loss(g0 - h))) / (2 * h)
    assert grad == pytest.approx(fd, rel=1e-5)


def test_cli_run_writes_pressure_and_solver_diagnostics(tmp_path):
    out = tmp_path / "rt.h5"
    args = ["run", "rayleigh-taylor", "--out", str(out), "--steps", "40", "--no-progress",
            "--snapshot-every", "20", "--set", "scheme=incompressible", "--set", "dt=0.5"]
    for item in ("nx=16", "ny=16", "y_int=8", "y_size=2", "rho1=2", "rho2=6", "solver=sor"):
        args += ["--set", item]
    assert cli.main(args) == 0
    assert (tmp_path / "rt.png").stat().st_size > 10_000
    run = io.read_run(out)
    d = run["diagnostics"]
    assert d["solver_iterations"].shape == (5,) and np.all(d["solver_iterations"][1:] >= 1)
    assert np.all(d["solver_residual"][1:] <= 1e-6)
    assert [s["pressure"].shape for s in run["snapshots"]] == [(16, 16)] * 3
    p = run["snapshots"][-1]["pressure"].mean(axis=0)
    assert np.all(np.diff(p) < 0)  # hydrostatic: the pressure falls with height
    assert run["attrs"]["config"]["solver"] == "sor" and run["attrs"]["settings"]["scheme"] == "incompressible"
