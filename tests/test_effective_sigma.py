"""The effective surface tension of a pair law: the routes agree where theory says they must."""

import jax.numpy as jnp
import numpy as np
import pytest

from jaxpic import fit, surface_tension, theory
from jaxpic.forces import short_range as sr


@pytest.mark.parametrize("law", ["paper", "poly"])
def test_mean_field_virial_route_reduces_to_square_gradient(law):
    # The paper's profile (tanh width 4) is five times the cut-off (0.81): the gradient expansion
    # of the Kirkwood–Buff integral is then accurate (measured 0.2 %); 1 % allowed.
    p = sr.make_short_range_params(jnp.float64)
    prof = theory.TanhProfile(3.0, 12.3, 32.0, 4.0)
    rho = lambda y: np.asarray(prof(y))  # noqa: E731
    c = surface_tension.square_gradient_sigma(law, p, rho, 64.0)
    b = surface_tension.virial_sigma_mean_field(law, p, rho, 64.0)
    assert c > 0 and b == pytest.approx(c, rel=0.01)
    # and the closed form of the tanh profile: ∫ρ'² dy = Δρ²/(3 w)
    assert c == pytest.approx(surface_tension.kappa(law, p) * 9.3**2 / 12.0, rel=1e-3)


def test_growth_route_recovers_the_sigma_of_its_own_theory(small_rt):
    gam = fit.target_growth_rates(small_rt, [1, 2], 0.05)
    assert surface_tension.sigma_from_growth(small_rt, [1, 2], gam) == pytest.approx(0.05, rel=1e-3)


@pytest.mark.parametrize("law, moment", [("soft", 1.0 / 15.0), ("cubic", 1.0 / 30.0)])
def test_two_fluid_routes_agree_and_the_cross_term_has_its_closed_form(law, moment):
    # Two immiscible fluids (labels switching at y = 8), a purely repulsive law of range 1.5: (b)
    # in mean field with unlike pairs weighted 1 + χ against (c) = κ∫ρ′² + 2χρ(y_L)²∫r²U dr. The
    # profile varies over the range (width 2 against 1.5), so they part a little: measured 1-2 %;
    # 4 % allowed. 2∫r²U dr = ε r_c³/15 for soft, ε r_c³/30 for cubic (Beta integrals), exactly.
    prof = theory.TanhProfile(2.0, 6.0, 8.0, 2.0)
    rho = lambda y: np.asarray(prof(y))  # noqa: E731
    for chi in (0.6, 1.2):
        p = sr.make_short_range_params(jnp.float64, r_eq=1.5, sr_amplitude=0.05, sr_cross=chi)
        cross = surface_tension.cross_sigma(law, p, 4.0)
        assert cross == pytest.approx(chi * 16.0 * float(sr.well_depth(p)) * 1.5**3 * moment, rel=1e-6)
        c = surface_tension.square_gradient_sigma(law, p, rho, 16.0) + cross
        b = surface_tension.virial_sigma_mean_field(law, p, rho, 16.0, y_label=8.0)
        assert c > 0 and b == pytest.approx(c, rel=0.04)
        one_fluid = surface_tension.virial_sigma_mean_field(law, p, rho, 16.0)
        assert one_fluid < 0  # a purely repulsive law alone lowers σ (κ < 0)


def test_cubic_law_is_twice_differentiable_at_its_cut_off_and_soft_is_not():
    # cubic's stiffness U″ goes to 0 at r_c (its response to small displacements is linear);
    # soft's jumps from 2ε/r_c² to 0 there. Just inside the cut-off (r_c − 1e-6) U, U′, U″ of
    # cubic are O(1e-6) or smaller; soft's U″ is 2ε/r_c² to 1e-6.
    import jax

    p = sr.make_short_range_params(jnp.float64, r_eq=1.5, sr_amplitude=0.05)
    eps, r = float(sr.well_depth(p)), jnp.asarray(1.5 - 1e-6)
    for law in ("soft", "cubic"):
        u = lambda s, law=law: sr.pair_potential(law, s, p)  # noqa: E731
        du2 = float(jax.grad(jax.grad(u))(r))
        if law == "cubic":
            assert abs(float(u(r))) < 1e-12 and abs(float(jax.grad(u)(r))) < 1e-10 and abs(du2) < 1e-5 * eps
        else:
            assert du2 == pytest.approx(2.0 * eps / 1.5**2, rel=1e-5)
    assert not sr.pair_law("cubic").cohesive and sr.pair_law("poly").cohesive


def test_particle_virial_route_counts_a_sharp_label_step_like_its_mean_field():
    # A fine square lattice (spacing 0.16, ρ = 39, r_c/a = 9.4) labelled heavy above y = 4: the
    # bulk of a square lattice has no anisotropy (the one-fluid sum is 3e-5 of the two-fluid one,
    # 1e-3 allowed), so the pairs near the label give its cross term alone; against the closed
    # form 2χρ²∫r²U dr the lattice sum is 1.1 % off, a discreteness that shrinks with the
    # spacing (14 % at a = 0.4, 2 % at 0.2-0.25): 3 % allowed.
    a, lx, ly = 0.16, 8.0, 8.0
    g = (np.arange(round(lx / a)) + 0.5) * a
    x = np.stack(np.meshgrid(g, g, indexing="ij"), axis=-1).reshape(-1, 2)
    c = (x[:, 1] > 4.0).astype(float)
    p = sr.make_short_range_params(jnp.float64, r_eq=1.5, sr_amplitude=0.05, sr_cross=1.0)
    kw = dict(y_cut=2.0, y_mid=4.0)
    with_labels = surface_tension.virial_sigma_particles("soft", p, x, lx, ly, species=c, **kw)
    without = surface_tension.virial_sigma_particles("soft", p, x, lx, ly, **kw)
    assert abs(without) < 1e-3 * with_labels
    assert with_labels == pytest.approx(surface_tension.cross_sigma("soft", p, 1.0 / a**2), rel=0.03)


def test_cross_sigma_of_k_is_the_corrugated_steps_energy_by_direct_quadrature():
    # Second route: the unlike-pair energy of the label step y = ξ cos kx itself. A pair at
    # (x, y) below and (x, y) + s above counts for every y in a height max(0, s_y − Δh),
    # Δh = h(x + s_x) − h(x); with s_y = t + Δh that is ∫dx ∫ds_x ∫₀ dt t U(|s|), smooth in t, by
    # midpoint rules (8 points per wavelength, 0.02 cells in s_x and t). Its excess over the flat
    # step at ξ = 0.01, per k²ξ²/4 of x, against the closed form's 1D cosine transform: measured
    # within 2e-5; 1e-3 allowed. The flat step's own energy is cross_sigma (σ(0)), and σ(k) falls
    # as 1 − (k r_c)²/56 for cubic (the next term makes it 0.7 % higher at k r_c = 2.4; 1 % allowed).
    p = sr.make_short_range_params(jnp.float64, r_eq=1.5, sr_amplitude=0.05, sr_cross=2.0)
    rho, rc, h = 2.0, 1.5, 0.02
    sx = (np.arange(-rc / h, rc / h) + 0.5) * h
    t = (np.arange(2 * rc / h) + 0.5) * h

    def energy(k, xi):
        xs = (np.arange(8) + 0.5) * (2 * np.pi / k) / 8
        dh = xi * (np.cos(k * (xs[:, None] + sx[None])) - np.cos(k * xs[:, None]))
        r = np.sqrt(sx[None, :, None] ** 2 + (t[None, None, :] + dh[..., None]) ** 2)
        u = np.where(r < rc, np.asarray(sr.pair_potential("cubic", jnp.asarray(np.minimum(r, rc)), p)), 0.0)
        return float(p.sr_cross) * rho**2 * float(np.mean(np.sum(u * t, axis=(1, 2)))) * h * h

    sigma0 = surface_tension.cross_sigma("cubic", p, rho)
    assert energy(1.0, 0.0) == pytest.approx(sigma0, rel=1e-3)
    for k in (0.4, 0.8, 1.6):
        quad = (energy(k, 0.01) - energy(k, 0.0)) / (k * k * 0.01**2 / 4.0)
        closed = surface_tension.cross_sigma_k("cubic", p, rho, k)
        assert quad == pytest.approx(closed, rel=1e-3)
        assert closed == pytest.approx(sigma0 * (1.0 - (k * rc) ** 2 / 56.0), rel=0.01)
