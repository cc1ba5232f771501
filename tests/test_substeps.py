"""``sr_substeps``: the pair force sub-cycled inside a step (r-RESPA), and the pair period's
time-step limit (``jaxpic.stability.check_pair_time_step``).

n = 1 is the plain step to the bit; at fixed Δt the crystal's energy error falls as (Δt/n)²;
with the grid forces on, the sub-cycled run moves toward the small-Δt run; the limit is refused
just outside and warned about just inside, and the n its message names keeps a stiff crystal
that blows up at n = 1 bounded."""

import dataclasses
import math
import warnings

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxpic
from jaxpic import induction, neighbors
from jaxpic.forces.pressure import PARITY
from jaxpic.interp import deposit, gather, stencil
from jaxpic.scenes import crystal, rayleigh_taylor
from jaxpic.schemes.kernels import (fluid_velocity, grid_acceleration, grid_smoothed,
                                    pair_accelerations, reflect_and_wrap)
from jaxpic.stability import PAIR_LIMIT, WARN_FRACTION, LimitError, LimitWarning

# 16 x 16 RT with a soft law long enough (r_eq = 0.7) to have ~9 neighbours in the heavy fluid
RT = dict(nx=16, ny=16, y_int=8.0, y_size=2.0, rho1=2.0, rho2=6.0, pm_top=6.0, dtype="float64",
          short_range="soft", r_eq=0.7)


def plain_step(config, state, params):
    """The adiabatic step as it stood before ``sr_substeps`` (steps 1–12, one pair kick, two
    half drifts): the reference that n = 1 must equal bit for bit."""
    grid, dt = config.grid, params.dt
    st = stencil(grid, state.x, config.shape)
    rho = deposit(grid, st)
    a_p = gather(st, grid_acceleration(config, params, rho, state.b), PARITY)
    nbrs = neighbors.update(config.sr_neighbors, state.neighbors, state.x)
    a_sr = pair_accelerations(config, params, state.x, nbrs, state.species)
    if config.sr_coupling == "grid":
        a_sr = grid_smoothed(config, st, rho, a_sr)
    a_p = a_p + a_sr
    v_n = state.v + 0.5 * dt * a_p
    v_new = v_n + 0.5 * dt * a_p
    vf = fluid_velocity(config, st, v_n, rho)
    b_half = induction.lax_half_step(state.b, vf, config.field, dt)
    x_half, v_new = reflect_and_wrap(grid, state.x + 0.5 * dt * v_new, v_new)
    vf_half = fluid_velocity(config, stencil(grid, x_half, config.shape), v_new)
    b = induction.lax_full_step(state.b, b_half, vf_half, config.field, dt)
    x_new, v_new = reflect_and_wrap(grid, x_half + 0.5 * dt * v_new, v_new)
    return dataclasses.replace(state, x=x_new, v=v_new, b=b, t=state.t + dt, step=state.step + 1,
                               neighbors=nbrs)


def test_one_substep_is_the_plain_step_to_the_bit():
    # 200 steps of RT with the field, the grid coupling (the pair force smoothed through the
    # grid) and the list rebuilt along the way: every leaf of the final state equal, bit for bit
    # (np.array_equal, no tolerance: n = 1 must compile to the same arithmetic). The direct
    # coupling was checked the same way on a 32 x 32 run through the CLI (docs/short-range.md).
    scene = rayleigh_taylor(**RT, sr_coupling="grid", dt=0.1)
    assert scene.config.sr_substeps == 1

    def run(step):
        return jax.jit(lambda s, p: jax.lax.scan(lambda c, _: (step(c, p), None), s, None,
                                                 length=200)[0])(scene.state, scene.params)

    new = run(scene.config.step)
    ref = run(lambda s, p: plain_step(scene.config, s, p))
    assert int(new.neighbors.rebuilds) > 0  # the list was rebuilt inside the run
    for a, b in zip(jax.tree_util.tree_leaves(new), jax.tree_util.tree_leaves(ref), strict=True):
        assert np.array_equal(np.asarray(a), np.asarray(b))


@pytest.fixture(scope="module")
def small_warm_crystal():
    return dict(nx=4, ny=6, n_rows=6, temperature=0.01, dtype="float64")


def _energy_error(scene, steps):
    d = jaxpic.simulate(scene, steps, save_every=10, progress=False).diagnostics
    return float(np.max(np.abs(d["total_energy"] - d["total_energy"][0]))), float(d["kinetic_energy"][0])


def test_crystal_energy_error_falls_with_the_substep(small_warm_crystal):
    # Pure pair dynamics: n substeps of Δt/n are leapfrog at Δt/n, so at fixed Δt = 0.04
    # (ω Δt = 0.70 on this crystal) the energy error falls with n. The diagnosed kinetic energy
    # is that of the half-step velocity v^{n−1/2}, whose offset from the synchronous one is
    # O(τ), so over 1000 steps the error falls between τ and τ²: measured 2.7x (n 1 → 2) and
    # 2.5x (2 → 4); bounds 2–5 (first order would be 2, second 4).
    errors = [_energy_error(crystal(**small_warm_crystal, dt=0.04, sr_substeps=n), 1000)[0]
              for n in (1, 2, 4)]
    assert 2.0 < errors[0] / errors[1] < 5.0, errors
    assert 2.0 < errors[1] / errors[2] < 5.0, errors


def test_substeps_move_toward_the_small_dt_run():
    # RT with the grid forces on and a stiff direct pair force (A = 20): 40 steps of Δt = 0.05
    # with n = 1, 2, 4 against 320 steps of Δt/8 (n = 1). The sub-cycled pair force removes
    # the fast part of the error; the grid forces' O(Δt²) part stays, so the error must fall
    # with n but need not fall as n². Bounds: n = 2 at least 1.5x and n = 4 at least 2x closer
    # than n = 1 (measured: see the assertion message).
    kw = dict(RT, sr_coupling="direct", sr_amplitude=20.0, dt=0.05)
    ref = rayleigh_taylor(**{**kw, "dt": 0.05 / 8})
    x_ref = jaxpic.simulate(ref, 320, save_every=320, progress=False).state.x
    errors = []
    for n in (1, 2, 4):
        x = jaxpic.simulate(rayleigh_taylor(**kw, sr_substeps=n), 40, save_every=40,
                            progress=False).state.x
        errors.append(float(jnp.max(jnp.abs(x - x_ref))))
    assert errors[0] > 1.5 * errors[1] and errors[0] > 2.0 * errors[2], errors


def test_the_pair_limit_is_refused_outside_and_warned_inside(small_warm_crystal):
    # ω of this crystal is its Hessian's fastest mode (power iteration: checked against the
    # exact eigenvalue to 1 %); dt just past PAIR_LIMIT / ω is refused before anything runs,
    # with the limit and the sr_substeps that would do in the message; just inside it warns
    # (past WARN_FRACTION of the limit); the n it names runs.
    base = crystal(**small_warm_crystal)
    omega = base.settings["pair_frequency"]
    cfg, p, s = base.config, base.params, base.state
    n = s.x.shape[0]
    from jaxpic.forces import short_range as sr

    disp = neighbors.periodic_x(cfg.grid.lx)
    h = jax.hessian(lambda y: sr.brute_force_energy(cfg.short_range, p.sr, y.reshape(n, 2), disp))(
        s.x.reshape(-1))
    assert omega == pytest.approx(math.sqrt(float(np.linalg.eigvalsh(np.asarray(h))[-1])), rel=1e-2)

    dt_limit = PAIR_LIMIT / omega
    with pytest.raises(LimitError, match=rf"> {PAIR_LIMIT:g}.*sr_substeps >= 2"):
        crystal(**small_warm_crystal, dt=1.02 * dt_limit)
    with pytest.warns(LimitWarning, match="sr_substeps >= 2 is safe"):
        crystal(**small_warm_crystal, dt=0.98 * dt_limit)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        crystal(**small_warm_crystal, dt=0.98 * WARN_FRACTION * dt_limit)
        crystal(**small_warm_crystal, dt=1.02 * dt_limit, sr_substeps=2)


def test_a_stiff_crystal_that_blows_up_at_one_substep_is_bounded_at_the_named_n(small_warm_crystal):
    # Forced past the refusal at ω Δt = 1.4 × PAIR_LIMIT = 2.1 the crystal flies apart (its
    # energy error was 7.8e5 of its kinetic energy over 2000 steps, benchmarks/pair_limit.py;
    # bound: > 100x over 500 steps); at the n the refusal names as safe (ω τ <= 1.125) it stays
    # bounded (0.23 at ω τ = 1.0 over 2000 steps; bound: below its kinetic energy).
    dt = 1.4 * PAIR_LIMIT / crystal(**small_warm_crystal).settings["pair_frequency"]
    with pytest.raises(LimitError) as refused:
        crystal(**small_warm_crystal, dt=dt)
    safe = int(str(refused.value).split("(>= ")[1].split()[0])
    with pytest.warns(jaxpic.stability.ForcedWarning):
        forced = crystal(**small_warm_crystal, dt=dt, force=True)
    err, ke = _energy_error(forced, 500)
    assert err > 100 * ke, (err, ke)
    err, ke = _energy_error(crystal(**small_warm_crystal, dt=dt, sr_substeps=safe), 500)
    assert err < ke, (err, ke, safe)


def test_sr_substeps_is_refused_where_it_does_not_apply():
    with pytest.raises(ValueError, match="sr_substeps must be an integer >= 1"):
        rayleigh_taylor(**RT, sr_substeps=0)
    with pytest.raises(ValueError, match="set short_range too"):
        rayleigh_taylor(nx=16, ny=16, y_int=8.0, y_size=2.0, rho1=2.0, rho2=6.0, pm_top=6.0,
                        sr_substeps=2)
    with pytest.raises(ValueError, match="sr_substeps=2 is a knob of the adiabatic scheme"):
        rayleigh_taylor(**RT, sr_coupling="direct", forces="energy", sr_substeps=2)
    with pytest.raises(ValueError, match="sr_coupling='direct' to sub-cycle"):
        rayleigh_taylor(**RT, scheme="incompressible", dt=0.5, sr_substeps=2)
