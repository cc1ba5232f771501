"""``surface_tension.pressure_anisotropy_profile``: the per-bin ∫(P_N − P_T) dy of particles."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxpic import surface_tension
from jaxpic.forces import short_range as sr

jax.config.update("jax_enable_x64", True)


def test_profile_sums_to_the_all_pairs_virial_and_counts_the_kinetic_tensor():
    # 300 random particles with random labels in a 6 × 5 box (x periodic): the pair part summed
    # over bins covering every particle is the all-pairs sum of virial_sigma_particles (the same
    # pairs, each split half to each end): equal to rounding (1e-10 allowed). Kinetic: v_y² − v_x²
    # over L_x in each particle's bin, exactly.
    rng = np.random.default_rng(3)
    lx = 6.0
    x = rng.uniform([0.0, 0.0], [lx, 5.0], (300, 2))
    c = rng.integers(0, 2, 300).astype(float)
    v = rng.normal(size=(300, 2))
    p = sr.make_short_range_params(jnp.float64, r_eq=1.0, sr_amplitude=0.05, sr_cross=2.0)
    edges = np.linspace(0.0, 5.0, 11)
    prof = surface_tension.pressure_anisotropy_profile("cubic", p, x, v, lx, edges, species=c)
    ref = surface_tension.virial_sigma_particles("cubic", p, x, lx, 5.0, species=c)
    assert abs(ref) > 1e-3
    assert prof["pair"].sum() == pytest.approx(ref, rel=1e-10)
    assert prof["count"].sum() == 300
    b = np.digitize(x[:, 1], edges) - 1
    assert prof["kinetic"][4] == pytest.approx(np.sum((v[:, 1] ** 2 - v[:, 0] ** 2)[b == 4]) / lx, rel=1e-12)


def test_a_labelled_square_lattice_reads_the_label_steps_cross_sigma_and_zero_in_bulk():
    # The fine square lattice of test_effective_sigma (spacing 0.16, ρ = 39, soft r_eq 1.5, χ 1)
    # labelled heavy above y = 4. Slab 1.6-6.4 (every particle in it has its whole neighbourhood,
    # r_c = 1.5): the closed form 2χρ²∫r²U dr within 3 % (the lattice sum is 1.1 % off it, a
    # discreteness); a slab of the same lattice without labels reads < 1e-3 of it (square-lattice
    # bulk: no anisotropy); a single, vertical pair (repulsive: U′ < 0) reads −U′(r) r / L_x > 0.
    a, lx = 0.16, 8.0
    g = (np.arange(round(lx / a)) + 0.5) * a
    x = np.stack(np.meshgrid(g, g, indexing="ij"), axis=-1).reshape(-1, 2)
    c = (x[:, 1] > 4.0).astype(float)
    p = sr.make_short_range_params(jnp.float64, r_eq=1.5, sr_amplitude=0.05, sr_cross=1.0)
    edges = np.array([1.6, 4.0, 6.4])
    lab = surface_tension.pressure_anisotropy_profile("soft", p, x, None, lx, edges, species=c)["pair"].sum()
    bare = surface_tension.pressure_anisotropy_profile("soft", p, x, None, lx, edges)["pair"].sum()
    assert lab == pytest.approx(surface_tension.cross_sigma("soft", p, 1.0 / a**2), rel=0.03)
    assert abs(bare) < 1e-3 * lab
    pair = np.array([[1.0, 2.0], [1.0, 2.7]])
    du = float(jax.grad(lambda s: sr.pair_potential("soft", s, p))(jnp.asarray(0.7)))
    one = surface_tension.pressure_anisotropy_profile("soft", p, pair, None, lx, [0.0, 5.0])["pair"].sum()
    assert du < 0 and one == pytest.approx(-du * 0.7 / lx, rel=1e-12)
