"""forces="energy": every force is −∂E/∂x_p of one discrete energy (jaxpic.schemes.energy).

Tolerances, and why:
* gradient: central differences of E in float64 with h = 1e-6 cells; TSC's E is C¹ and smooth
  inside a cell, so the difference error is O(h² E''') ~ 1e-10 relative; 1e-6 leaves room for
  round-off (E ~ 1e4, so each difference loses ~1e-16 · 1e4 / 1e-6 = 1e-6 absolute).
* energy: leapfrog on a C¹ energy keeps |ΔE| bounded and O(Δt²): halving Δt must divide the
  largest |ΔE| by 4 (accepted 3–5.5); the bounds on |ΔE|/ΔKE are about twice the measured values.
* waves: 2 %, as for the paper's scheme (the measured errors are −0.1 % CIC, −0.5 % TSC).
"""

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxpic
from jaxpic.diagnostics import diagnose, fit_frequency, velocity_projection
from jaxpic.schemes import energy
from jaxpic.scenes import alfven_wave, magnetosonic_wave, rayleigh_taylor, sound_wave, uniform_gas


def books(scene, t_end, save_dt=0.5):
    """Diagnostics every ``save_dt`` up to ``t_end``, the initial state first (NumPy)."""
    dt = float(scene.params.dt)
    se = max(1, round(save_dt / dt))
    n = se * round(t_end / dt / se)
    run = jax.jit(jaxpic.trajectory(jaxpic.adiabatic(scene.config), n, save_every=se,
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
    a, _ = energy.acceleration(scene.config, params, x, flux, x0)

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


def test_noisy_gas_energy_error_is_small_and_falls_as_dt_squared(noisy_gas):
    de1, r1 = energy_error(noisy_gas["energy", 0.1])
    de2, r2 = energy_error(noisy_gas["energy", 0.05])
    _, r_paper = energy_error(noisy_gas["brunel", 0.1])
    assert r1 < 6e-3 and r2 < 1.5e-3  # measured 0.28 % and 0.07 % of the KE the noise makes
    assert 3.0 < de1 / de2 < 5.5  # O(dt²): measured 4.0
    assert r_paper > 0.3  # the paper's scheme: measured 47 %, independent of dt


def test_x_momentum_is_conserved_to_round_off_by_both_schemes(noisy_gas):
    # The energy scheme's grid follows the centre of mass, so E is invariant under every x shift
    # and Σ a_x = 0 (module docstring). Round-off: each of ~10⁴ particle kicks per step adds
    # ~1e-16 relative; bounded at 1e-10 of the momentum scale N v_rms over 200 steps.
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


@pytest.mark.parametrize("make", [sound_wave, magnetosonic_wave])
@pytest.mark.parametrize("shape", ["cic", "tsc"])
def test_wave_frequency_within_two_percent(make, shape):
    scene = make(dtype="float64", shape=shape, forces="energy")
    probe = lambda s, p: velocity_projection(s, scene.mode, scene.config.grid.lx, 0)  # noqa: E731
    n = 1400 if make is sound_wave else 1000
    run = jax.jit(jaxpic.trajectory(jaxpic.adiabatic(scene.config), n, save_every=2,
                                    post_process=probe))
    _, y = run(scene.state, scene.params)
    dt = float(scene.params.dt)
    t = (np.arange(len(y)) + 1) * 2 * dt - 0.5 * dt
    assert fit_frequency(t, np.asarray(y)) == pytest.approx(scene.theory["frequency"], rel=0.02)


def test_rayleigh_taylor_books_balance_and_error_falls_as_dt_squared():
    # The small RT scene (16 x 16) under the energy scheme, its relaxed start, to t = 10.
    kw = dict(nx=16, ny=16, y_int=8.0, y_size=2.0, rho1=2.0, rho2=6.0, pm_top=6.0,
              dtype="float64", shape="tsc", amplitude=0.02)
    scene = rayleigh_taylor(forces="energy", dt=0.1, **kw)
    half = dataclasses.replace(scene, params=eqx_replace(scene.params, dt=0.05))  # same start
    runs = {0.1: books(scene, 10.0), 0.05: books(half, 10.0)}
    (de1, r1), (de2, r2) = energy_error(runs[0.1]), energy_error(runs[0.05])
    assert r1 < 2e-3 and r2 < 5e-4  # measured 0.08 % and 0.02 %
    assert 3.0 < de1 / de2 < 5.5
    paper = books(rayleigh_taylor(forces="brunel", dt=0.1, **kw), 10.0)
    assert energy_error(paper)[1] > 0.5  # the paper's scheme on the same scene


def test_scenes_refuse_what_the_energy_scheme_cannot_do():
    with pytest.raises(ValueError, match="in-plane B needs the paper's induction step"):
        alfven_wave(forces="energy")
    with pytest.raises(ValueError, match="NGP"):
        sound_wave(shape="ngp", forces="energy")
    with pytest.raises(ValueError, match="forces must be one of brunel, energy"):
        sound_wave(forces="exact")


def test_only_the_energy_terms_are_compiled():
    # No induction step: a B_z scene's state carries the per-particle flux, and its step
    # scatters three times (density and flux for E, the field at x^{n+1} for the books).
    hydro = sound_wave(nx=8, ny=4, ppc_side=2, forces="energy")
    mhd = magnetosonic_wave(nx=8, ny=4, ppc_side=2, forces="energy")
    assert hydro.state.flux is None and mhd.state.flux.shape == (8 * 4 * 4,)
    assert hydro.state.dissipated is None

    def n_scatters(scene):
        jaxpr = jax.make_jaxpr(jaxpic.adiabatic(scene.config))(scene.state, scene.params)
        return str(jaxpr).count("scatter-add") + str(jaxpr).count("scatter_add")

    assert n_scatters(hydro) == 1 and n_scatters(mhd) == 3


def test_cli_runs_the_energy_scheme_and_refuses_in_plane_b(tmp_path, capsys):
    from jaxpic import cli, io

    out = tmp_path / "gas.h5"
    assert cli.main(["run", "uniform-gas", "--set", "forces=energy", "--set", "nu=0.1",
                     "--set", "load=random", "--set", "dtype=float64", "--steps", "40",
                     "--out", str(out), "--no-progress"]) == 0
    run = io.read_run(out)
    assert run["attrs"]["config"]["forces"] == "energy"
    d = run["diagnostics"]
    assert d["relaxation_dissipation"][-1] > 0 and d["relaxation_dissipation"][0] == 0
    assert cli.main(["run", "alfven-wave", "--set", "forces=energy", "--no-progress"]) == 2
    assert "in-plane B needs the paper's induction step" in capsys.readouterr().err
