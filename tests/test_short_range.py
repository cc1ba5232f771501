"""Short-range pair forces on jax-md neighbour lists (step 4): the list against all pairs, the
boundaries, overflow, conservation, the crystal, the drop, and gradients of the force law."""

import dataclasses
import logging
import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxpic
from jaxpic import neighbors as nb
from jaxpic.forces import short_range as sr
from jaxpic.scenes import crystal, liquid_drop, rayleigh_taylor
from jaxpic.schemes.adiabatic import grid_smoothed, pair_accelerations

ROUND_OFF = 1e-12  # float64 sums of O(100) terms of size O(1)
LX, LY = 6.0, 5.0


@pytest.fixture(scope="module")
def crowded():
    """300 random particles, a third of them within 0.3 cells of an x boundary or a wall."""
    key = jax.random.PRNGKey(3)
    x = jax.random.uniform(key, (300, 2), jnp.float64) * jnp.array([[LX, LY]])
    edge = jax.random.uniform(jax.random.PRNGKey(4), (25,), jnp.float64) * 0.3
    x = x.at[:25, 0].set(edge).at[25:50, 0].set(LX - edge).at[50:75, 1].set(edge).at[75:100, 1].set(LY - edge)
    return x, sr.make_short_range_params(jnp.float64)


@pytest.fixture(scope="module")
def all_pairs(crowded):
    """Each law's all-pairs accelerations and energy on ``crowded``, made once for the formats."""
    x, p = crowded
    disp = nb.periodic_x(LX)
    return {law: jax.jit(lambda x, law=law: (sr.brute_force_accelerations(law, p, x, disp),
                                             sr.brute_force_energy(law, p, x, disp)))(x)
            for law in sr.LAWS}


@pytest.mark.xdist_group("all_pairs")  # one worker builds the fixture, for the three formats
@pytest.mark.parametrize("fmt", list(nb.Format))
def test_neighbor_forces_equal_all_pairs(crowded, all_pairs, fmt):
    x, p = crowded
    disp = nb.periodic_x(LX)
    for law in sr.LAWS:
        spec = nb.NeighborSpec(lx=LX, ly=LY, r_cut=float(sr.cutoff(law, p)), skin=0.2, format=fmt)
        nbrs = nb.allocate(spec, x)
        assert not nb.overflowed(nbrs)
        mask = nb.pair_mask(spec, nbrs)
        # one compile per law and format, not one per eager op
        a, e = jax.jit(lambda x, idx: (sr.neighbor_accelerations(law, p, x, idx, disp, **mask),
                                       sr.neighbor_energy(law, p, x, idx, disp, **mask)))(x, nbrs.idx)
        ref, ref_e = all_pairs[law]
        scale = float(jnp.max(jnp.abs(ref)))
        np.testing.assert_allclose(a, ref, rtol=0, atol=ROUND_OFF * scale)
        np.testing.assert_allclose(e, ref_e, rtol=ROUND_OFF)


def test_two_fluid_weights_on_the_list_equal_all_pairs_and_keep_newtons_third_law(crowded):
    # U_pq = (1 + χ (c_p − c_q)²) U: the list sum with labels equals the all-pairs one, unlike
    # pairs count (1 + χ) times (χ = 0 gives the one-fluid forces back), and Σ a = 0 still.
    x, p = crowded
    p2 = sr.make_short_range_params(jnp.float64, sr_cross=1.5)
    c = (jnp.arange(x.shape[0]) % 3 == 0).astype(jnp.float64)
    disp = nb.periodic_x(LX)
    spec = nb.NeighborSpec(lx=LX, ly=LY, r_cut=float(sr.cutoff("soft", p2)), skin=0.2)
    nbrs = nb.allocate(spec, x)
    a = sr.neighbor_accelerations("soft", p2, x, nbrs.idx, disp, **nb.pair_mask(spec, nbrs), species=c)
    ref = sr.brute_force_accelerations("soft", p2, x, disp, species=c)
    scale = float(jnp.max(jnp.abs(ref)))
    np.testing.assert_allclose(a, ref, rtol=0, atol=ROUND_OFF * scale)
    np.testing.assert_allclose(jnp.sum(a, axis=0), 0.0, atol=ROUND_OFF * float(jnp.sum(jnp.abs(a))))
    one = sr.brute_force_accelerations("soft", p, x, disp)
    assert float(jnp.max(jnp.abs(ref - one))) > 0.1 * scale  # the labels do change the forces
    np.testing.assert_allclose(sr.brute_force_accelerations("soft", p, x, disp, species=c), one, atol=0)
    e = sr.neighbor_energy("soft", p2, x, nbrs.idx, disp, **nb.pair_mask(spec, nbrs), species=c)
    same = c[:, None] == c[None, :]
    dr = jax.vmap(jax.vmap(disp, (None, 0)), (0, None))(x, x)
    u = jnp.where(jnp.eye(x.shape[0], dtype=bool), 0.0, sr.pair_energy("soft", dr, p))
    np.testing.assert_allclose(e, 0.5 * float(jnp.sum(jnp.where(same, u, 2.5 * u))), rtol=ROUND_OFF)


def test_pairs_meet_across_x_never_across_the_walls():
    p = sr.make_short_range_params(jnp.float64)
    spec = nb.NeighborSpec(lx=LX, ly=LY, r_cut=float(sr.cutoff("paper", p)), skin=0.1)
    # a pair 0.5 apart across x = 0 = LX; a pair 0.5 apart "across" the walls (really LY − 0.5)
    x = jnp.array([[0.2, 2.0], [LX - 0.3, 2.0], [3.0, 0.2], [3.0, LY - 0.3]])
    a = sr.neighbor_accelerations("paper", p, x, nb.allocate(spec, x).idx, nb.periodic_x(LX), dense=True)
    f = float(np.sin(np.pi * 0.5 / float(p.r_eq)))  # eq. 26 at r = 0.5 (attractive: f < 0)
    np.testing.assert_allclose(a[0], [f, 0.0], atol=1e-12)  # pulled toward x = LX − 0.3, across x = 0
    np.testing.assert_allclose(a[2:], 0.0, atol=0)


def test_overflow_is_flagged_and_reallocation_restores_every_pair(crowded):
    x, p = crowded
    spec = nb.NeighborSpec(lx=LX, ly=LY, r_cut=float(sr.cutoff("paper", p)), skin=0.2)
    nbrs = nb.allocate(spec, x)
    squeezed = x.at[:, 0].multiply(0.4)  # 2.5x the density: more neighbours than allocated
    full = nb.update(spec, nbrs, squeezed)
    assert bool(nb.overflowed(full))
    bigger = nb.reallocate(spec, full, squeezed)
    assert not nb.overflowed(bigger) and bigger.capacity > nbrs.capacity
    disp = nb.periodic_x(LX)
    a = sr.neighbor_accelerations("paper", p, squeezed, bigger.idx, disp, dense=True)
    ref = sr.brute_force_accelerations("paper", p, squeezed, disp)
    np.testing.assert_allclose(a, ref, rtol=0, atol=ROUND_OFF * float(jnp.max(jnp.abs(ref))))


@pytest.fixture(scope="module")
def warm_drop():
    return liquid_drop(nx=10, ny=10, radius=2.0, temperature=0.05, dtype="float64")


def test_no_pair_is_missed_over_many_steps_with_the_skin(warm_drop):
    # 400 steps of a warm drop: the list is rebuilt only when a particle moved skin/2; at every
    # step the list's forces must equal all pairs'.
    scene = warm_drop
    cfg, p = scene.config, scene.params
    step = jaxpic.make_step(cfg)
    disp = nb.periodic_x(cfg.grid.lx)

    def body(s, _):
        s = step(s, p)
        ref = sr.brute_force_accelerations(cfg.short_range, p.sr, s.x, disp)
        a = pair_accelerations(cfg, p, s.x, nb.update(cfg.sr_neighbors, s.neighbors, s.x))
        return s, jnp.max(jnp.abs(a - ref)) / jnp.max(jnp.abs(ref))

    final, err = jax.jit(lambda s: jax.lax.scan(body, s, None, length=400))(scene.state)
    assert float(jnp.max(err)) < ROUND_OFF
    assert 2 <= int(final.neighbors.rebuilds) < 400  # the skin saves rebuilds, and they happen
    assert not nb.overflowed(final.neighbors)


def test_simulate_reruns_an_overflowed_chunk(warm_drop, caplog):
    # Start with a list sized for a sparser drop: the first rebuild overflows; simulate must
    # reallocate, rerun the chunk, say so, and end where a run with room to spare ends.
    scene = warm_drop
    spec = scene.config.sr_neighbors
    centre = jnp.array([[5.0, 5.0]])
    sparse = nb.allocate(spec, centre + 2.0 * (scene.state.x - centre), capacity_multiplier=1.0)
    small = dataclasses.replace(scene.state, neighbors=sparse)
    with caplog.at_level(logging.WARNING, logger="jaxpic"):
        r = jaxpic.simulate(dataclasses.replace(scene, state=small), 100, save_every=50, progress=False)
    assert r.reallocations and "overflowed" in caplog.text
    ref = jaxpic.simulate(scene, 100, save_every=50, progress=False)
    # lists of other capacities sum the same pairs in other reduction trees: round-off (1e-16)
    # grown by 100 steps of a warm liquid's chaos, measured ~1e-12
    np.testing.assert_allclose(r.state.x, ref.state.x, rtol=0, atol=1e-9)


def test_no_neighbor_list_without_the_force(small_rt):
    assert small_rt.state.neighbors is None
    names = [jax.tree_util.keystr(k) for k, _ in jax.tree_util.tree_flatten_with_path(small_rt.state)[0]]
    assert not any("neighbors" in n for n in names)
    on = rayleigh_taylor(nx=16, ny=16, y_int=8.0, y_size=2.0, rho1=2.0, rho2=6.0, pm_top=6.0,
                         dtype="float64", short_range="paper")
    names = [jax.tree_util.keystr(k) for k, _ in jax.tree_util.tree_flatten_with_path(on.state)[0]]
    assert any("neighbors" in n and "idx" in n for n in names)
    assert "short_range_energy" in jaxpic.diagnostics.diagnose(on.config, on.params, on.state)


@pytest.mark.parametrize("bad", [dict(short_range="morse"), dict(sr_coupling="both"),
                                 dict(r_eq=-1.0), dict(sr_format="csr"), dict(sr_start="hot"),
                                 dict(sr_skin=-0.1), dict(sr_amplitude=float("nan"))])
def test_bad_knobs_are_refused(bad):
    name = next(iter(bad))
    with pytest.raises(ValueError, match=name):
        rayleigh_taylor(nx=16, ny=16, y_int=8.0, rho1=2.0, rho2=6.0, pm_top=6.0,
                        **{"short_range": "paper", **bad})


def test_soft_law_is_repulsive_with_a_rising_pressure():
    # "soft" is the law without a spinodal: U ≥ 0 and F = −U' ≥ 0 below r_eq, both 0 beyond,
    # and the virial pressure of its hexagonal lattice never falls as ρ rises over the RT scene's
    # 1–14 per cell (any attraction would give a falling stretch). The scenes that need cohesion
    # refuse it.
    p = sr.make_short_range_params(jnp.float64)
    r_eq = float(p.r_eq)
    r = jnp.linspace(0.0, 1.5 * r_eq, 301)
    u = sr.pair_potential("soft", r, p)
    f = -jax.vmap(jax.grad(lambda s: sr.pair_potential("soft", s, p)))(r)
    inside = np.asarray(r) < r_eq
    assert float(u[0]) == pytest.approx(float(sr.well_depth(p)), rel=1e-12)
    assert np.all(np.asarray(u)[inside] > 0) and np.all(np.asarray(f)[inside] > 0)
    assert np.all(np.asarray(u)[~inside] == 0) and np.all(np.asarray(f)[~inside] == 0)

    def hex_pressure(rho):  # (ρ/4) Σ_R r F(r) over the lattice vectors of density rho
        a = math.sqrt(2.0 / (math.sqrt(3.0) * rho))
        i, j = np.meshgrid(np.arange(-4, 5), np.arange(-4, 5), indexing="ij")
        d = np.hypot(a * (i + 0.5 * j), a * (math.sqrt(3.0) / 2) * j).ravel()
        d = jnp.asarray(d[d > 0])
        return 0.25 * rho * float(jnp.sum(sr.pair_virial("soft", d, p)))

    pressures = np.array([hex_pressure(rho) for rho in np.linspace(1.0, 14.0, 66)])
    assert np.all(np.diff(pressures) >= -1e-12) and pressures[-1] > 1.0
    for scene in (crystal, liquid_drop):
        with pytest.raises(ValueError, match="cohesion"):
            scene(short_range="soft")


def test_both_couplings_conserve_momentum(warm_drop, small_rt):
    # direct: Newton's third law, pair by pair; grid: deposit and gather share weights, so the
    # node-mean of step 4 keeps Σ a exactly in x, and in y for particles whose stencils do not
    # reach a wall (at a wall the odd y parity hands momentum to the wall).
    cfg, p = warm_drop.config, warm_drop.params
    x = warm_drop.state.x + 0.05 * jax.random.normal(jax.random.PRNGKey(5), warm_drop.state.x.shape, jnp.float64)
    s = dataclasses.replace(warm_drop.state, x=x, neighbors=nb.allocate(cfg.sr_neighbors, x))
    a = pair_accelerations(cfg, p, s.x, s.neighbors)
    np.testing.assert_allclose(jnp.sum(a, axis=0), 0.0, atol=ROUND_OFF * float(jnp.sum(jnp.abs(a))))
    st = jaxpic.stencil(cfg.grid, s.x, cfg.shape)
    smooth = grid_smoothed(cfg, st, jaxpic.deposit(cfg.grid, st), a)
    np.testing.assert_allclose(jnp.sum(smooth, axis=0), 0.0, atol=ROUND_OFF * float(jnp.sum(jnp.abs(a))))
    assert float(jnp.max(jnp.abs(smooth - a))) > 1e-3  # the smoothing does change the forces


@pytest.fixture(scope="module")
def small_crystal():
    return crystal(nx=4, ny=6, n_rows=6, dtype="float64")


def test_crystal_is_force_free(small_crystal):
    s, cfg, p = small_crystal.state, small_crystal.config, small_crystal.params
    a = pair_accelerations(cfg, p, s.x, s.neighbors)
    assert float(jnp.max(jnp.abs(a))) < ROUND_OFF
    # eq. 26 at a spacing of its own: the bulk is force-free by symmetry, the surfaces are not
    c = crystal(nx=4, ny=6, n_rows=8, short_range="paper", spacing=0.4, dtype="float64")
    a = pair_accelerations(c.config, c.params, c.state.x, c.state.neighbors)
    y = np.asarray(c.state.x[:, 1])
    rows = np.unique(np.round(y, 9))
    bulk = (y > rows[1] + 1e-6) & (y < rows[-2] - 1e-6)
    assert float(jnp.max(jnp.abs(a[bulk]))) < ROUND_OFF
    assert float(jnp.max(jnp.abs(a))) > 0.1


def _energy_error(scene, dt, n_steps):
    """max |E − E0| over the run, E = ½Σ v^n² + Σ U with the synchronous v^n of the leapfrog."""
    cfg = scene.config
    p = dataclasses.replace(scene.params, dt=jnp.asarray(dt))
    step = jaxpic.make_step(cfg)

    def energy(s):
        nbrs = nb.update(cfg.sr_neighbors, s.neighbors, s.x)
        a = pair_accelerations(cfg, p, s.x, nbrs)
        u = sr.neighbor_energy(cfg.short_range, p.sr, s.x, nbrs.idx, nb.periodic_x(cfg.grid.lx),
                               **nb.pair_mask(cfg.sr_neighbors, nbrs))
        return 0.5 * jnp.sum((s.v + 0.5 * dt * a) ** 2) + u

    def body(s, _):
        s = step(s, p)
        return s, energy(s)

    _, e = jax.jit(lambda s: jax.lax.scan(body, s, None, length=n_steps))(scene.state)
    return float(jnp.max(jnp.abs(e - energy(scene.state)))), float(0.5 * jnp.sum(scene.state.v**2))


def test_crystal_conserves_energy_to_second_order_in_dt():
    # 10^4 leapfrog steps of a warm crystal (kinetic energy per particle 0.01, 1/25 of the well
    # depth) at dt = 0.01 (1/35 of its fastest period, 0.36): the energy error stays bounded,
    # below 5e-3 of the kinetic energy (measured 3.0e-3), and falls by ~4 when dt halves
    # (measured 4.01: second order).
    scene = crystal(nx=4, ny=6, n_rows=6, temperature=0.01, dtype="float64")
    err1, ke = _energy_error(scene, 0.01, 10_000)
    err2, _ = _energy_error(scene, 0.005, 10_000)
    assert err1 < 5e-3 * ke, (err1, ke)
    assert 3.0 < err1 / err2 < 5.0, (err1, err2)


def test_crystal_small_oscillation_matches_its_harmonic_frequency(small_crystal):
    # Seed the crystal's fastest normal mode (Hessian of the all-pairs energy) with a tiny
    # displacement; its measured frequency must equal leapfrog's (2/dt) asin(ω dt/2) at
    # ω = √λ_max within 0.2 % (the zero-crossing fit over ~10 periods).
    scene = small_crystal
    cfg, p, s = scene.config, scene.params, scene.state
    disp = nb.periodic_x(cfg.grid.lx)
    n = s.x.shape[0]
    h = jax.hessian(lambda y: sr.brute_force_energy(cfg.short_range, p.sr, y.reshape(n, 2), disp))(s.x.reshape(-1))
    lam, vec = np.linalg.eigh(np.asarray(h))
    omega = float(np.sqrt(lam[-1]))
    mode = jnp.asarray(vec[:, -1].reshape(n, 2))
    start = dataclasses.replace(s, x=s.x + 1e-5 * mode)
    step = jaxpic.make_step(cfg)

    def body(st, _):
        st = step(st, p)
        return st, jnp.sum((st.x - s.x) * mode)

    _, q = jax.jit(lambda st: jax.lax.scan(body, st, None, length=400))(start)
    dt = float(p.dt)
    t = dt * np.arange(1, 401)
    measured = jaxpic.diagnostics.fit_frequency(t, np.asarray(q))
    leapfrog = 2.0 / dt * np.arcsin(0.5 * omega * dt)
    assert abs(measured / leapfrog - 1) < 2e-3, (measured, leapfrog, omega)
    # the fastest lattice mode is faster than a lone pair's √(2U''(r_eq))
    assert omega > scene.theory["pair_frequency"]


def test_liquid_drop_holds_together():
    # 2000 steps (t = 40, several sound crossings of the drop): no particle leaves, none boils off
    # farther than a cut-off beyond the starting radius, and the radius of gyration stays within 15 %.
    scene = liquid_drop(nx=10, ny=10, radius=2.0, dtype="float32")
    r = jaxpic.simulate(scene, 2000, save_every=100, progress=False)
    x = np.asarray(r.state.x, float)
    c = x.mean(axis=0)
    d = np.hypot(*(x - c).T)
    d0 = np.hypot(*(np.asarray(scene.state.x, float) - c).T)
    assert x.shape[0] == scene.state.x.shape[0] and np.all(r.diagnostics["n_particles"] == x.shape[0])
    assert d.max() < 2.0 + float(sr.cutoff("poly", scene.params.sr))
    assert abs(np.sqrt((d**2).mean()) / np.sqrt((d0**2).mean()) - 1) < 0.15


def test_gradients_of_the_law_match_finite_differences(warm_drop):
    # d(final kinetic energy of a 40-step run)/d(sr_amplitude, r_eq), float64, central
    # differences with h = 1e-5 (truncation ~h² ~ 1e-10): agreement to 1e-6 relative.
    scene = warm_drop
    spec = scene.config.sr_neighbors
    cfg = dataclasses.replace(scene.config, sr_neighbors=dataclasses.replace(spec, r_cut=spec.r_cut * 1.01))
    state = dataclasses.replace(scene.state, neighbors=nb.allocate(cfg.sr_neighbors, scene.state.x))
    run = jaxpic.trajectory(jaxpic.make_step(cfg), 40, save_every=40)

    def ke(amplitude, r_eq):
        p = dataclasses.replace(scene.params, sr=dataclasses.replace(scene.params.sr, sr_amplitude=amplitude, r_eq=r_eq))
        return 0.5 * jnp.sum(run(state, p)[0].v ** 2)

    a0, r0 = scene.params.sr.sr_amplitude, scene.params.sr.r_eq
    grads = jax.jit(jax.grad(ke, argnums=(0, 1)))(a0, r0)
    f = jax.jit(ke)
    h = 1e-5
    fd = ((f(a0 + h, r0) - f(a0 - h, r0)) / (2 * h), (f(a0, r0 + h) - f(a0, r0 - h)) / (2 * h))
    for g, d in zip(grads, fd):
        np.testing.assert_allclose(float(g), float(d), rtol=1e-6)


def test_two_fluid_knob_is_checked_and_labels_only_where_asked():
    with pytest.raises(ValueError, match="sr_cross=1.0 needs a pair law"):
        rayleigh_taylor(nx=8, ny=8, y_int=4.0, sr_cross=1.0)
    with pytest.raises(ValueError, match="sr_cross must be a finite number >= 0"):
        rayleigh_taylor(nx=8, ny=8, y_int=4.0, short_range="soft", sr_cross=-1.0)
    s = rayleigh_taylor(nx=8, ny=8, y_int=4.0, y_size=2.0, rho1=2.0, rho2=6.0, pm_top=6.0,
                        short_range="soft", sr_cross=0.5)
    np.testing.assert_array_equal(np.asarray(s.state.species), np.asarray(s.state.x[:, 1] > 4.0))
    assert rayleigh_taylor(nx=8, ny=8, y_int=4.0, y_size=2.0, rho1=2.0, rho2=6.0, pm_top=6.0,
                           short_range="soft").state.species is None
    # two fluids: the theory also at the law's static σ, which slows the mode as CSF's σ would
    from jaxpic import theory
    from jaxpic.surface_tension import static_sigma

    prof = theory.TanhProfile(2.0, 6.0, 4.0, 2.0)
    want = static_sigma("soft", s.params.sr, lambda y: np.asarray(prof(y)), 8.0, rho_label=float(prof(np.asarray(4.0))))
    assert s.theory["sigma_static"] == pytest.approx(want["sigma_static"], rel=1e-12) and want["sigma_static"] > 0
    from jaxpic.scenes.rayleigh_taylor import _cumulative_mass

    rho0 = _cumulative_mass(8.0, 2.0, 6.0, 4.0, 2.0) / 8.0
    csf = theory.diffuse_compressible(2.0 * np.pi / 8.0, 0.05, prof, 8.0, pm_top=6.0, gamma=5.0 / 3.0, rho0=rho0,
                                      p0=rho0 / (5.0 / 3.0), sigma=want["sigma_static"])
    assert s.theory["growth_rate_pair_sigma"] == pytest.approx(csf.interface_gamma, rel=1e-9)
    assert s.theory["growth_rate_pair_sigma"] < s.theory["growth_rate"]
    # the θ-scheme: the same static σ, and its theory is the incompressible one at that σ
    t = rayleigh_taylor(nx=8, ny=8, y_int=4.0, y_size=2.0, rho1=2.0, rho2=6.0, short_range="soft", sr_cross=0.5,
                        scheme="incompressible", dt=0.25)
    assert t.theory["sigma_static"] == pytest.approx(want["sigma_static"], rel=1e-12)
    assert t.theory["growth_rate_pair_sigma"] == pytest.approx(
        theory.diffuse_incompressible(2.0 * np.pi / 8.0, 0.05, prof, 8.0, sigma=want["sigma_static"]), rel=1e-9)
    assert t.theory["growth_rate_pair_sigma"] < t.theory["growth_rate"]
