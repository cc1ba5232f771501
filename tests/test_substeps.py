"""``sr_substeps``: the pair force sub-cycled inside a step (r-RESPA), and the pair period's
time-step limit (``jaxpic.stability.check_pair_time_step``).

n = 1 is the plain step to the bit; at fixed Δt the crystal's energy error falls as (Δt/n)²;
with the grid forces on, the sub-cycled run moves toward the small-Δt run; the limit is refused
just outside and warned about just inside, the cheap bound that screens it lies above the exact
ω by its stated factor, and the n its message names keeps a stiff crystal that blows up at
n = 1 bounded.

Sizes: an 8 x 12 RT box (~400 particles) and a 60-particle crystal; every run goes through the
session's ``run_steps`` so that tests with one static config compile it once."""

import dataclasses
import math
import warnings

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxpic
from jaxpic import induction, neighbors
from jaxpic.forces import short_range as sr
from jaxpic.forces.pressure import PARITY
from jaxpic.interp import deposit, gather, stencil
from jaxpic.scenes import crystal, rayleigh_taylor
from jaxpic.scenes._short_range import pair_frequency, pair_frequency_bound
from jaxpic.schemes.kernels import (fluid_velocity, grid_acceleration, grid_smoothed,
                                    pair_accelerations, pair_kick, reflect_and_wrap)
from jaxpic.stability import PAIR_LIMIT, WARN_FRACTION, LimitError, LimitWarning

# 8 x 12 RT (ρ 2 / 6) with a soft law long enough (r_eq = 0.7) to have ~9 neighbours in the
# heavy fluid; the mode's 8 cells are warned about (LimitWarning), not refused
RT = dict(nx=8, ny=12, y_int=6.0, y_size=2.0, rho1=2.0, rho2=6.0, pm_top=6.0, dtype="float64",
          short_range="soft", r_eq=0.7)
# the small warm crystal: 60 particles, poly, T = 0.01 (benchmarks/pair_limit.py's)
CRYSTAL = dict(nx=4, ny=6, n_rows=6, temperature=0.01, dtype="float64")
# one worker for the file (--dist loadgroup): the crystal's and RT's compiles shared by its tests
pytestmark = pytest.mark.xdist_group("substeps")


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


def rt(**kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", LimitWarning)  # the 8-cell mode
        return rayleigh_taylor(**{**RT, **kw})


# the stiff direct law of the runs below (A = 20: ω Δt = 0.8 at Δt = 0.05), skin 0.02 so that
# the list is rebuilt along 40 steps; one static config for the bit test and the n = 1 runs
STIFF = dict(sr_coupling="direct", sr_amplitude=20.0, sr_skin=0.02)


def test_one_substep_is_the_plain_step_to_the_bit(run_steps):
    # 40 steps of RT with the field and the stiff direct pair force, the list rebuilt along the
    # way: every leaf of the final state equal, bit for bit (np.array_equal, no tolerance:
    # n = 1 must compile to the same arithmetic). The grid coupling was checked the same way on
    # 200-step 32 x 32 runs (docs/short-range.md).
    scene = rt(**STIFF, dt=0.05)
    assert scene.config.sr_substeps == 1 and scene.config.field
    new, _ = run_steps(scene.config, scene.state, scene.params, 40)
    ref = jax.jit(lambda s, p: jax.lax.scan(lambda c, _: (plain_step(scene.config, c, p), None), s,
                                            None, length=40)[0])(scene.state, scene.params)
    assert int(new.neighbors.rebuilds) > 0  # the list was rebuilt inside the run
    for a, b in zip(jax.tree_util.tree_leaves(new), jax.tree_util.tree_leaves(ref), strict=True):
        assert np.array_equal(np.asarray(a), np.asarray(b))


def _sync_energy(config, params, state):
    """The total energy with the synchronous velocity v + (τ/2) a(x) (``state.v`` is that of the
    last drift, half a substep τ = Δt/n behind ``x``), and whether the list overflowed."""
    a, nbrs = pair_kick(config, params, state.x, state.neighbors, state.species)  # list at x
    v = state.v + 0.5 * (params.dt / config.sr_substeps) * a
    spec = config.sr_neighbors
    u = sr.neighbor_energy(config.short_range, params.sr, state.x, nbrs.idx,
                           neighbors.periodic_x(spec.lx), **neighbors.pair_mask(spec, nbrs))
    return 0.5 * jnp.sum(v**2) + u, neighbors.overflowed(nbrs)


BLOCK = 250  # steps per compiled block of the crystal runs (one compile per sr_substeps)


def _energy_error(run_steps, scene, blocks=1):
    """(max|E − E_1| over ``blocks`` × BLOCK steps, KE_0, list overflowed), E synchronous and
    measured from the first step's (no separate compile for the start's)."""
    state, energies, over = scene.state, [], False
    for _ in range(blocks):
        state, (e, o) = run_steps(scene.config, state, scene.params, BLOCK, _sync_energy)
        energies.append(np.asarray(e))
        over = over or bool(np.any(o))
    e = np.concatenate(energies)
    err = float(np.max(np.abs(e - e[0]))) if np.all(np.isfinite(e)) else math.inf
    return err, 0.5 * float(jnp.sum(scene.state.v ** 2)), over


def test_crystal_energy_error_falls_as_the_substep_squared(run_steps):
    # Pure pair dynamics: n substeps of Δt/n are leapfrog at τ = Δt/n, so at fixed Δt = 0.04
    # (ω Δt = 0.70 on this crystal) the energy error, taken with the synchronous velocity
    # (state.v lags x by τ/2, an O(τ) offset of the kinetic energy), falls as τ²: 4x from n = 1
    # to 2. Over 250 steps (~28 periods of the fastest mode). Bounds 3–5.3 (orders 1.6–2.4;
    # first order would give 2); measured 4.13 (n 1 → 2) and 4.03 (2 → 4, not run here).
    errors = []
    for n in (1, 2):
        err, _, over = _energy_error(run_steps, crystal(**CRYSTAL, dt=0.04, sr_substeps=n))
        assert not over
        errors.append(err)
    assert 3.0 < errors[0] / errors[1] < 5.3, errors


def test_substeps_move_toward_the_small_dt_run(run_steps):
    # RT with the grid forces on and the stiff direct pair force (A = 20, ω Δt = 0.8 at n = 1):
    # 40 steps of Δt = 0.05 with n = 1 and n = 4 against 320 steps of Δt/8 (n = 1, the same
    # compiled block 8 times). The sub-cycled pair force removes the fast part of the error; the
    # grid forces' O(Δt²) part stays, so the error must fall with n but need not fall as n².
    # Bound: n = 4 at least 2x closer than n = 1 in max|Δx| (minimum image in x; measured 0.71
    # at n = 1, 0.54 at n = 2, 0.20 at n = 4 cells: 3.5x; rms 0.11, 0.10, 0.029).
    kw = dict(STIFF, dt=0.05)
    ref = rt(**{**kw, "dt": 0.05 / 8})
    state = ref.state
    for _ in range(8):
        state, _ = run_steps(ref.config, state, ref.params, 40)
    errors = []
    for n in (1, 4):
        scene = rt(**kw, sr_substeps=n)
        x, _ = run_steps(scene.config, scene.state, scene.params, 40)
        assert not bool(neighbors.overflowed(x.neighbors))
        d = x.x - state.x
        d = d.at[:, 0].add(-scene.config.grid.lx * jnp.round(d[:, 0] / scene.config.grid.lx))
        errors.append(float(jnp.max(jnp.abs(d))))  # minimum image in x
    assert errors[0] > 2.0 * errors[1], errors


def test_the_pair_limit_is_refused_outside_and_warned_inside():
    # ω of this crystal is its Hessian's fastest mode (power iteration, checked here against the
    # exact eigenvalue to 1 %); the bound that screens the check lies above it, within its
    # stated factor 1.3 (1.22 for a perfect hexagonal crystal at zero pressure, 1.25 measured
    # here). dt just past PAIR_LIMIT / ω is refused before anything runs, with the limit and
    # the sr_substeps that would do in the message; just inside it warns (past WARN_FRACTION of
    # the limit); the n it names runs; far inside only the bound is computed.
    base = crystal(**CRYSTAL)
    cfg, p, s = base.config, base.params, base.state
    assert "pair_frequency" not in base.settings  # screened by the bound: ω_G Δt = 0.44
    omega = pair_frequency(cfg, p, s.x, nbrs=s.neighbors)
    bound = pair_frequency_bound(cfg, p, s.x)
    assert base.settings["pair_frequency_bound"] == bound
    n = s.x.shape[0]
    disp = neighbors.periodic_x(cfg.grid.lx)
    h = jax.jit(jax.hessian(lambda y: sr.brute_force_energy(cfg.short_range, p.sr, y.reshape(n, 2),
                                                            disp)))(s.x.reshape(-1))
    exact = math.sqrt(float(np.linalg.eigvalsh(np.asarray(h))[-1]))
    assert omega == pytest.approx(exact, rel=1e-2)
    assert exact <= bound <= 1.3 * exact

    dt_limit = PAIR_LIMIT / omega
    with pytest.raises(LimitError, match=rf"> {PAIR_LIMIT:g}.*sr_substeps >= 2"):
        crystal(**CRYSTAL, dt=1.02 * dt_limit)
    with pytest.warns(LimitWarning, match="sr_substeps >= 2 is safe"):
        crystal(**CRYSTAL, dt=0.98 * dt_limit)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        inside = crystal(**CRYSTAL, dt=0.98 * WARN_FRACTION * dt_limit)
        assert inside.settings["pair_frequency"] == pytest.approx(omega, rel=1e-12)  # not screened
        crystal(**CRYSTAL, dt=1.02 * dt_limit, sr_substeps=2)


def test_a_stiff_crystal_that_blows_up_at_one_substep_is_bounded_at_the_named_n(run_steps):
    # Forced past the refusal at ω Δt = 1.4 × PAIR_LIMIT = 2.1 the crystal flies apart (its
    # energy error was 7.8e5 of its kinetic energy over 2000 steps, benchmarks/pair_limit.py;
    # bound: > 100x over 500 steps, or non-finite); at the n the refusal names as safe
    # (ω τ <= 1.125) it stays bounded (0.23 at ω τ = 1.0 over 2000 steps; bound: below its
    # kinetic energy over 500 steps, synchronous energy).
    base = crystal(**CRYSTAL)
    dt = 1.4 * PAIR_LIMIT / pair_frequency(base.config, base.params, base.state.x,
                                           nbrs=base.state.neighbors)
    with pytest.raises(LimitError) as refused:
        crystal(**CRYSTAL, dt=dt)
    safe = int(str(refused.value).split("(>= ")[1].split()[0])
    assert safe == 2
    with pytest.warns(jaxpic.stability.ForcedWarning):
        forced = crystal(**CRYSTAL, dt=dt, force=True)
    err, ke, _ = _energy_error(run_steps, forced, blocks=2)
    assert err > 100 * ke, (err, ke)
    err, ke, over = _energy_error(run_steps, crystal(**CRYSTAL, dt=dt, sr_substeps=safe), blocks=2)
    assert err < ke and not over, (err, ke, safe)


def test_sr_substeps_is_refused_where_it_does_not_apply():
    with pytest.raises(ValueError, match="sr_substeps must be an integer >= 1"):
        rt(sr_substeps=0)
    with pytest.raises(ValueError, match="set short_range too"):
        rt(short_range="none", sr_substeps=2)
    with pytest.raises(ValueError, match="sr_substeps=2 is a knob of the adiabatic scheme"):
        rt(sr_coupling="direct", forces="energy", sr_substeps=2)
    with pytest.raises(ValueError, match="sr_coupling='direct' to sub-cycle"):
        rt(scheme="incompressible", dt=0.5, sr_substeps=2)


def test_the_gradient_through_a_sub_cycled_run_matches_central_differences():
    # d(KE after 10 steps)/d(sr_amplitude) through RT with the field and the stiff direct law
    # sub-cycled twice (the r-RESPA inner loop inside the scanned step, the list updated in
    # it), float64, central differences with h = 1e-6 of A = 20 (truncation ~h² ~ 1e-12, no
    # rebuild is crossed: the skin is the default 0.3): agreement to 1e-6 relative.
    scene = rt(sr_coupling="direct", sr_amplitude=20.0, dt=0.05, sr_substeps=2)
    run = jaxpic.trajectory(jaxpic.make_step(scene.config), 10, save_every=10)

    def ke(amplitude):
        p = dataclasses.replace(scene.params, sr=dataclasses.replace(scene.params.sr, sr_amplitude=amplitude))
        return 0.5 * jnp.sum(run(scene.state, p)[0].v ** 2)

    a0, h = scene.params.sr.sr_amplitude, 1e-6
    vg = jax.jit(jax.value_and_grad(ke))  # one compile: its values give the differences too
    grad = float(vg(a0)[1])
    fd = float((vg(a0 + h)[0] - vg(a0 - h)[0]) / (2 * h))
    assert grad != 0.0
    np.testing.assert_allclose(grad, fd, rtol=1e-6)
