"""The surface-tension scenes with a pair law in place of CSF (issue 16 item 3): the law's knobs
reach ``laplace-drop`` and ``capillary-wave`` through ``short_range_setup``, the two fluids are
labelled, CSF's σ defaults to 0, the theory is taken at the law's static σ, and the drop's
pressure jump counts the pair (virial) pressure."""

import math
import types

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxpic import surface_tension
from jaxpic.forces import short_range as sr
from jaxpic.scenes import capillary_wave, laplace_drop
from jaxpic.scenes.rayleigh_taylor import tanh_density
from jaxpic.scenes.surface_tension import drop_density
from jaxpic.theory import surface_tension as st_theory

# the README's law: two-fluid soft of range 1.5, A = 0.05, χ = 1.2, through the grid
LAW = dict(short_range="soft", r_eq=1.5, sr_amplitude=0.05, sr_cross=1.2, sr_coupling="grid", dtype="float64")


def _static(rho_fn, length, rho_label):
    p = sr.make_short_range_params(jnp.float64, sr_amplitude=0.05, r_eq=1.5, sr_cross=1.2)
    return (surface_tension.cross_sigma("soft", p, rho_label)
            + surface_tension.square_gradient_sigma("soft", p, rho_fn, length))


def test_capillary_wave_takes_the_pair_law_its_labels_and_its_static_sigma():
    scene = capillary_wave(nx=16, ny=16, y_int=8.0, rho1=6.0, rho2=2.0, y_size=2.0, pm_top=6.0, **LAW)
    assert scene.settings["sigma"] == 0.0 and scene.config.csf is None  # the pair law alone
    assert scene.settings["short_range"] == "soft" and float(scene.params.sr.sr_cross) == 1.2
    upper = np.asarray(scene.state.x[:, 1]) > 8.0  # label 1: the upper fluid (as loaded: at rest here)
    np.testing.assert_array_equal(np.asarray(scene.state.species), upper)
    sigma = _static(lambda y: tanh_density(y, 6.0, 2.0, 8.0, 2.0), 16.0, 4.0)
    assert scene.theory["sigma_static"] == pytest.approx(sigma, rel=1e-12)
    assert scene.theory["sigma"] == scene.theory["sigma_static"] and 0.15 < sigma < 0.25
    k = 2 * math.pi / 16
    wave = st_theory.capillary_wave(k, sigma, 6.0, 2.0, 8.0, 2.0, 16.0)
    assert scene.theory["frequency"] == pytest.approx(wave.frequency, rel=1e-9)
    omega = scene.theory["frequency"]  # and ω reads back as that σ
    jump = scene.theory["density_jump"]  # the profile's between the walls: −4 to 7e-4
    assert jump == pytest.approx(-4.0, rel=1e-3)
    assert st_theory.sigma_from_frequency(omega, k, scene.theory["mu"], jump) == pytest.approx(sigma, rel=1e-9)
    with pytest.raises(ValueError, match="sr_start must be one of"):
        capillary_wave(nx=16, ny=16, y_int=8.0, sr_start="hot", **LAW)
    with pytest.raises(ValueError, match="sr_cross=.*needs a pair law"):
        capillary_wave(nx=16, ny=16, y_int=8.0, sr_cross=0.5)


def test_laplace_drop_with_the_pair_law_counts_the_pair_pressure():
    # paper start, CSF off: B_z makes the grid's p + B_z²/8π uniform, so the jump the diagnostic
    # reads is the pair (virial) pressure's alone: inside (ρ = 6) minus outside (ρ = 2), which
    # for the soft law's many neighbours (range 1.5, 14–42 per particle) is the mean field's
    # (ρ_in² − ρ_out²)/4 ∫ r F 2πr dr within 5 % (the loaded rings and lattice are not a fluid).
    scene = laplace_drop(nx=40, ny=40, radius=8.0, width=1.0, rho_in=6.0, rho_out=2, **LAW)
    assert scene.settings["sigma"] == 0.0 and scene.config.csf is None
    x = np.asarray(scene.state.x)
    inside = np.hypot(x[:, 0] - 20.0, x[:, 1] - 20.0) < 8.0
    np.testing.assert_array_equal(np.asarray(scene.state.species), inside)  # label 1: the drop
    sigma = _static(lambda r: drop_density(r, 6.0, 2.0, 8.0, 1.0), 20.0, 4.0)
    assert scene.theory["sigma_static"] == pytest.approx(sigma, rel=1e-12)
    assert scene.theory["pressure_jump"] == pytest.approx(sigma / 8.0, rel=1e-12)

    jump = surface_tension.drop_pressure_jump(scene, scene.state)
    r = (np.arange(4000) + 0.5) * 1.5 / 4000
    rF = np.asarray(sr.pair_virial("soft", jnp.asarray(r), scene.params.sr))
    mean_field = (36.0 - 4.0) / 4 * float(np.sum(rF * 2 * math.pi * r) * 1.5 / 4000)
    assert abs(jump["grid"]) < 1e-3 * mean_field
    assert jump["pair"] == pytest.approx(mean_field, rel=0.05)
    assert jump["total"] == pytest.approx(jump["grid"] + jump["pair"], rel=1e-12)

    # one uniform lattice (ρ = 4 everywhere, still labelled in and out) has no jump at all
    from jaxpic.scenes.surface_tension import _lattice

    lat = jnp.asarray(_lattice(scene.config.grid, 4), jnp.float64)
    labels = jnp.asarray(np.hypot(lat[:, 0] - 20.0, lat[:, 1] - 20.0) < 8.0, jnp.float64)
    flat = types.SimpleNamespace(x=lat, species=labels, b=jnp.ones_like(scene.state.b))
    uniform = surface_tension.drop_pressure_jump(scene, flat)
    assert abs(uniform["total"]) < 1e-3 * mean_field and abs(uniform["pair"]) < 1e-3 * mean_field


# A heavy drop (ρ 9 in 4, R = 4, rim 0.5) of the repulsive cubic law, direct, TSC, balanced start:
# the scene of drop_tension's checks (benchmarks/drop_jump.py runs it large and thermal).
CUBIC = dict(short_range="cubic", r_eq=1.0, sr_amplitude=0.05, sr_coupling="direct", sr_start="balanced",
             shape="tsc", dtype="float64")


def test_drop_tension_moment_is_the_kick_the_scheme_gives():
    # The force moment (1/2π) Σ_p Φ(x_p)·F_p must be what one step of the scheme does to Σ Φ·v
    # (ν = 0: v^{n+1/2} − v^{n−1/2} = Δt F(x^n)), to rounding (1e-10 relative): a wrong parity,
    # pair weight or coupling in the moment would show here. The kinetic moment Σ v·∇Φ·v must be
    # d/dt Σ Φ(x + v t)·v at t = 0 (central difference over ±1e-5: error ~1e-10, 1e-6 asked).
    import jaxpic

    scene = laplace_drop(nx=20, ny=20, radius=4.0, width=0.5, rho_in=9.0, rho_out=4, **CUBIC)
    rng = np.random.default_rng(1)
    v0 = jnp.asarray(rng.normal(0.0, 0.03, scene.state.x.shape))
    start = types.SimpleNamespace(**{k: getattr(scene.state, k) for k in ("x", "b", "species", "neighbors")}, v=v0)
    t = surface_tension.drop_tension(scene, start, 2.0, 6.0)
    after = jax.jit(jaxpic.make_step(scene.config))(scene.state.__class__(**{**vars(start)}, t=scene.state.t,
                                                                 step=scene.state.step), scene.params)

    def phi_dot_v(x, v):
        d = x - np.asarray(scene.equilibrium["centre"])
        r = np.hypot(d[:, 0], d[:, 1])
        h, _ = surface_tension._drop_window(r, 2.0, 6.0)
        return float(np.sum(h / r * np.sum(d * v, axis=1))) / (2 * math.pi)

    x0, dv = np.asarray(start.x), np.asarray(after.v) - np.asarray(v0)
    kick = phi_dot_v(x0, dv) / float(scene.params.dt)
    assert kick == pytest.approx(t["moment"]["grid"] + t["moment"]["pair"], rel=1e-10)
    u = np.asarray(v0) - np.asarray(v0).mean(axis=0)
    eps = 1e-5
    streaming = (phi_dot_v(x0 + eps * u, u) - phi_dot_v(x0 - eps * u, u)) / (2 * eps)
    assert t["moment"]["kinetic"] == pytest.approx(streaming, rel=1e-6)
    assert t["sigma"] == pytest.approx(4.0 * (t["jump"]["total"] - t["moment"]["total"]), rel=1e-12)
    with pytest.raises(ValueError, match="r_in"):
        surface_tension.drop_tension(scene, start, 5.0, 6.0)


def test_drop_tension_reads_the_labels_cross_sigma_on_the_loaded_drop():
    # On the loaded drop, χ 2 and χ 0 have the same positions, so R (A_pair(χ 2) − A_pair(χ 0)) is
    # the unlike pairs' anisotropy across the label circle: the static cross term 2χρ_L²∫r²U dr
    # (``cross_sigma`` at ρ(R)). Measured 0.0893 against 0.0897 (R 4; 0.0930 at R 8); 5 % asked,
    # the loaded lattice's discreteness (the flat interface's loaded lattice reads 3 % under).
    # The χ 0 part alone is not the static gradient term: the square lattice with rings has a
    # radial anisotropy of its own (R A_pair +0.023 against −0.006), which the difference removes.
    got = {}
    for chi in (2.0, 0.0):
        scene = laplace_drop(nx=20, ny=20, radius=4.0, width=0.5, rho_in=9.0, rho_out=4, sr_cross=chi, **CUBIC)
        got[chi] = surface_tension.drop_tension(scene, scene.state, 2.0, 6.0)
        if chi:
            cross = scene.theory["sigma_static_cross"]
    labels = got[2.0]["sigma_fluid"] - got[0.0]["sigma_fluid"]
    assert labels == pytest.approx(cross, rel=0.05)
    assert got[0.0]["anisotropy"]["kinetic"] == 0.0  # at rest
