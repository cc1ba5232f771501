"""forces="energy": every force is −∂E/∂x_p of one discrete energy (jaxpic.schemes.energy).

Tolerances, and why:
* gradient: central differences of E in float64 with h = 1e-6 cells; TSC's E is C¹ and smooth
  inside a cell, so the difference error is O(h² E''') ~ 1e-10 relative; 1e-6 leaves room for
  round-off (E ~ 1e4, so each difference loses ~1e-16 · 1e4 / 1e-6 = 1e-6 absolute).
* energy: leapfrog on a C¹ energy keeps |ΔE| bounded and O(Δt²): halving Δt must divide the
  largest |ΔE| by 4 (accepted 3–5.5); the bounds on |ΔE|/ΔKE are about twice the measured values.
* waves: 2 %, as for the paper's scheme (the measured errors are −0.1 % CIC, −0.5 % TSC).
* Rayleigh–Taylor growth: ``test_energy_rayleigh_taylor.py``.
"""

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxpic
from jaxpic.diagnostics import diagnose, fit_frequency, velocity_projection
from jaxpic.interp import deposit, stencil
from jaxpic.schemes import energy
from jaxpic.schemes.adiabatic import relaxation
from jaxpic.scenes import alfven_wave, magnetosonic_wave, rayleigh_taylor, sound_wave, uniform_gas


def books(scene, t_end, save_dt=0.5):
    """Diagnostics every ``save_dt`` up to ``t_end``, the initial state first (NumPy)."""
    dt = float(scene.params.dt)
    se = max(1, round(save_dt / dt))
    n = se * round(t_end / dt / se)
    run = jax.jit(jaxpic.trajectory(jaxpic.make_step(scene.config), n, save_every=se,
                                    post_process=lambda s, p: diagnose(scene.config, p, s, scene.mode)))
    _, d = run(scene.state, scene.params)
    d0 = diagnose(scene.config, scene.params, scene.state, scene.mode)
    return {k: np.concatenate([[float(d0[k])], np.asarray(v)]) for k, v in d.items()}


def energy_error(d):
    """(max |ΔE|, max |ΔE| / max ΔKE) of a diagnostics series, E the scheme's total."""
    e = d["total_energy"] + d.get("relaxation_dissipation", 0.0)
    de = float(np.max(np.abs(e - e[0])))
    return de, de / float(np.max(d["kinetic_energy"] - d["kinetic_energy"][0]))


@pytest.fixture(scope="module")
def noisy_gas():
    """A randomly loaded gas (16 x 16 cells, 9 per cell, TSC, float64) to t = 10, both schemes."""
    out = {}
    for forces, dt in (("energy", 0.1), ("energy", 0.05), ("brunel", 0.1)):
        scene = uniform_gas(load="random", dtype="float64", shape="tsc", dt=dt, forces=forces)
        out[forces, dt] = books(scene, 10.0)
    return out


def test_forces_equal_a_finite_difference_gradient_of_the_energy():
    scene = magnetosonic_wave(nx=8, ny=4, ppc_side=2, dtype="float64", shape="tsc", forces="energy")
    key = jax.random.PRNGKey(1)
    x = scene.state.x + 0.3 * jax.random.uniform(key, scene.state.x.shape, dtype=jnp.float64)
    x = x.at[:, 1].set(jnp.clip(x[:, 1], 0.0, 4.0))
    flux = scene.state.flux * (1.0 + 0.2 * jax.random.normal(key, scene.state.flux.shape))
    params = eqx_replace(scene.params, g=0.05)  # gravity joins E too
    x0 = jnp.asarray(0.37, jnp.float64)  # the grid's offset X at x; it follows the mean x
    # compiled (static config), not op by op: the same function, one compile instead of hundreds
    a, _ = jax.jit(energy.acceleration, static_argnums=0)(scene.config, params, x, flux, x0)

    def e(xx):  # E(x) with X(x) = X_0 + mean(x − x_ref) along x, as the scheme defines it
        shift = x0 + jnp.mean(xx[:, 0] - x[:, 0])
        return sum(energy.energy_terms(scene.config, params, xx, flux, shift).values())

    e = jax.jit(e)

    h = 1e-6
    for p, c in [(0, 0), (3, 1), (17, 0), (40, 1), (63, 1)]:
        fd = (float(e(x.at[p, c].add(h))) - float(e(x.at[p, c].add(-h)))) / (2 * h)
        assert float(-a[p, c]) == pytest.approx(fd, rel=1e-6, abs=1e-6)


def eqx_replace(params, **kw):
    import equinox as eqx

    names = list(kw)
    return eqx.tree_at(lambda p: [getattr(p, n) for n in names], params,
                       [jnp.asarray(v, params.dt.dtype) for v in kw.values()])


@pytest.mark.xdist_group("noisy_gas")  # its module fixture built once
def test_noisy_gas_energy_error_is_small_and_falls_as_dt_squared(noisy_gas):
    de1, r1 = energy_error(noisy_gas["energy", 0.1])
    de2, r2 = energy_error(noisy_gas["energy", 0.05])
    _, r_paper = energy_error(noisy_gas["brunel", 0.1])
    assert r1 < 6e-3 and r2 < 1.5e-3  # measured 0.28 % and 0.07 % of the KE the noise makes
    assert 3.0 < de1 / de2 < 5.5  # O(dt²): measured 4.0
    assert r_paper > 0.3  # the paper's scheme: measured 47 %, independent of dt


@pytest.mark.xdist_group("noisy_gas")  # its module fixture built once
def test_x_momentum_is_conserved_to_round_off_by_both_schemes(noisy_gas):
    # The energy scheme's grid follows the centre of mass, so E is invariant under every x shift
    # and Σ a_x = 0 (module docstring). Round-off: each of ~10⁴ particle kicks per step adds
    # ~1e-16 relative; bounded at 1e-10 of the momentum scale N v_rms over 100 steps.
    for run in (noisy_gas["energy", 0.1], noisy_gas["brunel", 0.1]):
        px = run["momentum_x"]
        scale = np.sqrt(2 * run["kinetic_energy"].max() * 16 * 16 * 9)  # N v_rms of the noise
        assert np.max(np.abs(px - px[0])) < 1e-10 * scale


def test_lattice_gas_stays_at_rest_and_relaxation_dissipation_closes_the_books():
    lattice = books(uniform_gas(dtype="float64", shape="cic", forces="energy"), 5.0)
    assert np.max(lattice["kinetic_energy"]) < 1e-20  # a perfect lattice feels no force
    # ν-relaxation (eq. 6) removes kinetic energy by design; the books report it, and
    # total_energy + relaxation_dissipation is conserved like the ν = 0 total.
    d = books(uniform_gas(load="random", dtype="float64", shape="tsc", dt=0.05, nu=0.1,
                          forces="energy"), 10.0)
    loss = d["relaxation_dissipation"]
    assert loss[-1] > 0.5 * np.max(d["kinetic_energy"]) and np.all(np.diff(loss) >= 0)
    _, ratio = energy_error(d)
    assert ratio < 3e-3


def test_relaxation_of_every_order_keeps_momentum_never_adds_energy_and_spares_smooth_flow():
    # v ← v − ν (1 − P)^n v: P is the mass-weighted projection Gᵀρ⁻¹G (docstring of
    # jaxpic.schemes.adiabatic.relaxation), so Σ v_x is kept to round-off and ½Σv² never rises
    # (random velocities on a random load, ν = 1, the strongest allowed).
    gas = uniform_gas(load="random", dtype="float64", shape="tsc", nu=1.0)
    st = stencil(gas.config.grid, gas.state.x, gas.config.shape)
    rho = deposit(gas.config.grid, st)
    v = jax.random.normal(jax.random.PRNGKey(3), gas.state.x.shape, jnp.float64)
    for n in (1, 2, 3):
        relaxed = v - relaxation(dataclasses.replace(gas.config, nu_order=n), st, v, rho)
        assert abs(float(jnp.sum(relaxed[:, 0] - v[:, 0]))) < 1e-10 * float(jnp.sum(jnp.abs(v)))
        assert float(jnp.sum(relaxed**2)) <= float(jnp.sum(v**2))
    # A smooth flow v_x = sin(kx) on a lattice (m = 1 of 32 cells): eq. 6 removes 1 − P, the
    # TSC deposit-and-gather transfer 1 − sinc⁶(k/2) ≈ k²/4 = 0.96 %; order 2 removes its square
    # (measured 1.03e-4 against 0.92e-4) and order 3 less again (4.5e-5: a floor from the
    # lattice next to the walls). Bounds: 1 % on the first, 1.25 (k²/4)² on the others.
    lattice = uniform_gas(nx=32, ny=8, ppc_side=4, dtype="float64", shape="tsc", nu=1.0)
    st = stencil(lattice.config.grid, lattice.state.x, lattice.config.shape)
    rho = deposit(lattice.config.grid, st)
    k = 2 * np.pi / lattice.config.grid.lx
    smooth = jnp.zeros_like(lattice.state.x).at[:, 0].set(jnp.sin(k * lattice.state.x[:, 0]))
    kept = [float(jnp.linalg.norm(relaxation(dataclasses.replace(lattice.config, nu_order=n), st,
                                             smooth, rho)) / jnp.linalg.norm(smooth))
            for n in (1, 2, 3)]
    assert kept[0] == pytest.approx(1 - np.sinc(k / (2 * np.pi)) ** 6, rel=0.01)
    assert kept[1] < 1.25 * (k**2 / 4) ** 2 and kept[2] < kept[1]


@pytest.mark.parametrize("make", [sound_wave, magnetosonic_wave])
@pytest.mark.parametrize("shape", ["cic", "tsc"])
def test_wave_frequency_within_two_percent(make, shape):
    scene = make(dtype="float64", shape=shape, forces="energy")
    probe = lambda s, p: velocity_projection(s, scene.mode, scene.config.grid.lx, 0)  # noqa: E731
    n = 1400 if make is sound_wave else 1000
    run = jax.jit(jaxpic.trajectory(jaxpic.make_step(scene.config), n, save_every=2,
                                    post_process=probe))
    _, y = run(scene.state, scene.params)
    dt = float(scene.params.dt)
    t = (np.arange(len(y)) + 1) * 2 * dt - 0.5 * dt
    assert fit_frequency(t, np.asarray(y)) == pytest.approx(scene.theory["frequency"], rel=0.02)


@pytest.mark.slow
def test_rayleigh_taylor_books_balance_and_error_falls_as_dt_squared():
    # The small RT scene (16 x 16) under the energy scheme, its relaxed start, to t = 10.
    kw = dict(nx=16, ny=16, y_int=8.0, y_size=2.0, rho1=2.0, rho2=6.0, pm_top=6.0,
              dtype="float64", shape="tsc", nu=0.0, amplitude=0.02)  # no relaxation: exact books
    scene = rayleigh_taylor(forces="energy", dt=0.1, **kw)
    half = dataclasses.replace(scene, params=eqx_replace(scene.params, dt=0.05))  # same start
    runs = {0.1: books(scene, 10.0), 0.05: books(half, 10.0)}
    (de1, r1), (de2, r2) = energy_error(runs[0.1]), energy_error(runs[0.05])
    assert r1 < 2e-3 and r2 < 5e-4  # measured 0.08 % and 0.02 %
    assert 3.0 < de1 / de2 < 5.5
    paper = books(rayleigh_taylor(forces="brunel", dt=0.1, **kw), 10.0)
    assert energy_error(paper)[1] > 0.5  # the paper's scheme on the same scene


@pytest.mark.slow
def test_short_range_energy_joins_e_as_the_exact_gradient_and_keeps_momentum():
    # A two-fluid soft law (χ = 0.5) on a small RT scene (8 × 16), coupled directly: the pair forces are
    # −∂E_sr/∂x_p, so the whole force must equal a central difference of E + E_sr (the same
    # tolerance as above; E_sr by all pairs), Σ a_x = 0 must still hold, and the books, E_sr
    # included, must balance: measured |ΔE|/ΔKE = 1.5e-4 to t = 10 (bound 1e-3; the paper's
    # scheme with the same force gives 53, not run here). The Δt² law is not asked here:
    # the pair energy has no mirror images at the walls, so a bounce of a particle that feels a
    # pair force changes E by O(δ ∂E_sr/∂y) (README).
    from jaxpic import neighbors
    from jaxpic.forces import short_range as sr

    kw = dict(nx=8, ny=16, y_int=8.0, y_size=2.0, rho1=2.0, rho2=6.0, pm_top=6.0, dtype="float64",
              shape="tsc", amplitude=0.02, short_range="soft", sr_coupling="direct", r_eq=1.0,
              sr_amplitude=0.05, sr_cross=0.5, sr_start="balanced", dt=0.1, nu=0.0)
    scene = rayleigh_taylor(forces="energy", **kw)
    config, params, state = scene.config, scene.params, scene.state
    x = state.x + 0.05 * jax.random.uniform(jax.random.PRNGKey(0), state.x.shape, jnp.float64)
    x = x.at[:, 1].set(jnp.clip(x[:, 1], 0.0, 16.0))
    x0 = jnp.asarray(0.2, jnp.float64)
    a, _ = jax.jit(energy.total_acceleration, static_argnums=0)(
        config, params, x, state.flux, x0, neighbors.allocate(config.sr_neighbors, x), state.species)
    assert abs(float(jnp.sum(a[:, 0]))) < 1e-12 * float(jnp.sum(jnp.abs(a[:, 0])))

    def e(xx):
        shift = x0 + jnp.mean(xx[:, 0] - x[:, 0])
        grid_terms = sum(energy.energy_terms(config, params, xx, state.flux, shift).values())
        return grid_terms + sr.brute_force_energy(config.short_range, params.sr, xx,
                                                  neighbors.periodic_x(8.0), state.species)

    e = jax.jit(e)
    h = 1e-6
    for p, c in [(0, 0), (5, 1), (100, 0), (300, 1), (len(x) - 1, 0)]:
        fd = (float(e(x.at[p, c].add(h))) - float(e(x.at[p, c].add(-h)))) / (2 * h)
        assert float(-a[p, c]) == pytest.approx(fd, rel=1e-6, abs=1e-6)

    d = books(scene, 10.0)
    assert np.ptp(d["short_range_energy"]) > 0  # the pair energy moves, and is in the books
    assert energy_error(d)[1] < 1e-3
    scale = np.sqrt(2 * d["kinetic_energy"].max() * len(x))
    assert np.max(np.abs(d["momentum_x"] - d["momentum_x"][0])) < 1e-10 * scale
    with pytest.raises(ValueError, match="sr_coupling='direct' only"):
        rayleigh_taylor(forces="energy", **{**kw, "sr_coupling": "grid"})


def test_scenes_refuse_what_the_energy_scheme_cannot_do():
    with pytest.raises(ValueError, match="in-plane B needs the paper's induction step"):
        alfven_wave(forces="energy")
    with pytest.raises(ValueError, match="NGP"):
        sound_wave(shape="ngp", forces="energy")
    with pytest.raises(ValueError, match="forces must be one of brunel, energy"):
        sound_wave(forces="exact")
    with pytest.raises(ValueError, match="nu_order must be an integer >= 1; got 0"):
        sound_wave(nu=0.1, nu_order=0)
    with pytest.raises(ValueError, match="nu_order=2 is a knob of the adiabatic scheme"):
        rayleigh_taylor(nx=16, ny=16, y_int=8.0, scheme="incompressible", nu_order=2)


def test_only_the_energy_terms_are_compiled():
    # No induction step: a B_z scene's state carries the per-particle flux, and its step
    # scatters three times (density and flux for E, the field at x^{n+1} for the books).
    hydro = sound_wave(nx=8, ny=4, ppc_side=2, forces="energy")
    mhd = magnetosonic_wave(nx=8, ny=4, ppc_side=2, forces="energy")
    assert hydro.state.flux is None and mhd.state.flux.shape == (8 * 4 * 4,)
    assert hydro.state.dissipated is None

    def n_scatters(scene):
        jaxpr = jax.make_jaxpr(jaxpic.make_step(scene.config))(scene.state, scene.params)
        return str(jaxpr).count("scatter-add") + str(jaxpr).count("scatter_add")

    assert n_scatters(hydro) == 1 and n_scatters(mhd) == 3


def test_cli_runs_the_energy_scheme_and_refuses_in_plane_b(tmp_path, capsys):
    from jaxpic import cli, io

    out = tmp_path / "gas.h5"
    assert cli.main(["run", "uniform-gas", "--set", "forces=energy", "--set", "nu=0.1",
                     "--set", "load=random", "--set", "dtype=float64", "--steps", "40",
                     "--out", str(out), "--no-progress", "--no-figure"]) == 0
    run = io.read_run(out)
    assert run["attrs"]["config"]["forces"] == "energy"
    d = run["diagnostics"]
    assert d["relaxation_dissipation"][-1] > 0 and d["relaxation_dissipation"][0] == 0
    assert cli.main(["run", "alfven-wave", "--set", "forces=energy", "--no-progress"]) == 2
    assert "in-plane B needs the paper's induction step" in capsys.readouterr().err
