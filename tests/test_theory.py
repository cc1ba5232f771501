"""Tests of jaxpic.theory: the exact linear Rayleigh–Taylor theory (NumPy/SciPy only).

Every tolerance is stated with its reason.  Hand values use the paper's run: ρ1 = 3, ρ2 = 12.3,
g = 0.05, a 64 × 64 box, the tanh interface at y = 32 with y_size = 4.
"""

import math

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp
from scipy.optimize import brentq

from jaxpic import theory as T

G = T.PAPER_G
R1, R2 = T.PAPER_RHO1, T.PAPER_RHO2
LY = T.PAPER_LY
K1 = 2 * np.pi / 64  # m = 1
PROFILE = T.paper_profile()


# ------------------------------------------------------------------------------------------
# 1. Sharp interface
# ------------------------------------------------------------------------------------------


def test_atwood_and_classical_hand_value():
    # Hand values: A = 9.3/15.3 = 0.60784; sqrt(A g k) = sqrt(0.60784 * 0.05 * 0.098175)
    # = 0.054624.  The hand values are rounded to the digits shown, hence the tolerances.
    assert T.atwood(R1, R2) == pytest.approx(0.60784, abs=1e-5)
    assert T.sharp(K1, G, R1, R2) == pytest.approx(0.054624, abs=1e-6)
    # the paper's "classical value" is this number to its printed 2 significant digits
    assert abs(T.sharp(K1, G, R1, R2) - T.PAPER_CLASSICAL) < 1e-3
    # gamma2 and gamma agree; arrays broadcast
    ks = T.wavenumber(np.arange(1, 5))
    np.testing.assert_allclose(T.sharp(ks, G, R1, R2) ** 2, T.sharp_gamma2(ks, G, R1, R2),
                               rtol=1e-14)
    np.testing.assert_allclose(T.sharp(ks, G, R1, R2), np.sqrt(T.atwood(R1, R2) * G * ks),
                               rtol=1e-14)


def _determinant_gamma(k, g, rho1, rho2, h1, h2, sigma):
    """Independent calculation: potential flow in two layers between walls.

    φ1 = a1 cosh k(y + h1) below, φ2 = a2 cosh k(h2 − y) above, interface η (all ∝ e^{ikx+γt}).
    Kinematic conditions at y = 0 for both fluids and the linearised Bernoulli pressure jump
    p1 − p2 = σ k² η give a 3×3 homogeneous system; its determinant vanishes at the growth rate.
    """

    def det(gam):
        m = np.array([
            [k * np.sinh(k * h1), 0.0, -gam],
            [0.0, -k * np.sinh(k * h2), -gam],
            [-rho1 * gam * np.cosh(k * h1), rho2 * gam * np.cosh(k * h2),
             (rho2 - rho1) * g - sigma * k * k],
        ])
        return np.linalg.det(m)

    return brentq(det, 1e-8, 1.0, xtol=1e-15, rtol=1e-14)


@pytest.mark.parametrize("k,h1,h2,sigma", [(K1, 32.0, 32.0, 0.0), (0.3, 5.0, 12.0, 0.0),
                                           (0.2, 3.0, 40.0, 2.0), (0.05, 10.0, 10.0, 10.0)])
def test_sharp_walls_against_determinant(k, h1, h2, sigma):
    # Both are exact; only the root finder's and the determinant's rounding remain (1e-10).
    gam = _determinant_gamma(k, G, R1, R2, h1, h2, sigma)
    assert T.sharp(k, G, R1, R2, h1, h2, sigma) == pytest.approx(gam, rel=1e-10)


def test_walls_slow_growth_and_deep_limit():
    # Walls can only slow the growth (coth > 1); very deep layers recover infinite depth to
    # rounding, since coth(k h) - 1 ~ 2 exp(-2 k h) = 1e-34 here.
    k = 0.2
    deep = T.sharp(k, G, R1, R2, 200.0, 200.0)
    assert deep == pytest.approx(T.sharp(k, G, R1, R2), rel=1e-14)
    assert T.sharp(k, G, R1, R2, 5.0, 5.0) < T.sharp(k, G, R1, R2, 10.0, 10.0) < deep
    # the paper's walls lower m = 1 by only 0.2 % (coth(π) = 1.0037)
    assert T.sharp(K1, G, R1, R2, 32, 32) / T.sharp(K1, G, R1, R2) == pytest.approx(
        1 / math.sqrt(1.0 / math.tanh(math.pi)), rel=1e-12)


def test_capillary_frequency_hand_values():
    # Hand value: σ = 2, k = 0.5, ρ1 = 1, ρ2 = 3, infinite depth: ω² = 2·0.125/4 = 1/16.
    assert T.capillary_frequency(0.5, 2.0, 1.0, 3.0) == pytest.approx(0.25, rel=1e-14)
    # With walls: ω² = σk³/(ρ1 coth k h1 + ρ2 coth k h2), by hand for k h = 1 on both sides.
    w = T.capillary_frequency(0.5, 2.0, 1.0, 3.0, 2.0, 2.0)
    assert w**2 == pytest.approx(0.25 / (4.0 / math.tanh(1.0)), rel=1e-14)
    # It is the oscillation of sharp_gamma2 at g = 0, where sharp() reports no growth.
    assert T.sharp_gamma2(0.5, 0.0, 1.0, 3.0, 2.0, 2.0, 2.0) == pytest.approx(-(w**2),
                                                                           rel=1e-14)
    assert T.sharp(0.5, 0.0, 1.0, 3.0, 2.0, 2.0, 2.0) == 0.0


@pytest.mark.parametrize("h", [math.inf, 8.0])
def test_cutoff_wavenumber(h):
    sigma = 3.0
    kc = T.cutoff_wavenumber(G, R1, R2, sigma)
    assert kc == pytest.approx(math.sqrt(G * (R2 - R1) / sigma), rel=1e-15)
    # γ² vanishes at k_c to rounding (num = g k Δρ − σ k³ with terms ~0.05)
    assert abs(T.sharp_gamma2(kc, G, R1, R2, h, h, sigma)) < 1e-15
    assert T.sharp_gamma2(kc * 0.99, G, R1, R2, h, h, sigma) > 0
    assert T.sharp_gamma2(kc * 1.01, G, R1, R2, h, h, sigma) < 0


@pytest.mark.parametrize("h1,h2", [(math.inf, math.inf), (4.0, 4.0), (2.0, 30.0)])
def test_fastest_growing_is_a_maximum(h1, h2):
    sigma = 3.0
    kmax = T.fastest_growing_wavenumber(G, R1, R2, sigma, h1, h2)
    f = lambda k: T.sharp_gamma2(k, G, R1, R2, h1, h2, sigma)  # noqa: E731
    # a maximum: both neighbours at ±0.1 % lower (the curvature makes the drop ~1e-6 relative,
    # far above rounding)
    assert f(kmax) > f(kmax * 1.001) and f(kmax) > f(kmax * 0.999)
    if math.isinf(h1):
        kc = T.cutoff_wavenumber(G, R1, R2, sigma)
        assert kmax == pytest.approx(kc / math.sqrt(3.0), rel=1e-15)
    else:
        # shallow layers move the maximum to larger k than the deep kc/√3
        assert kmax > T.fastest_growing_wavenumber(G, R1, R2, sigma)


# ------------------------------------------------------------------------------------------
# Errors
# ------------------------------------------------------------------------------------------


def _step(y):
    return np.where(y < 32.0, R1, np.where(y > 32.0, R2, 0.5 * (R1 + R2)))


@pytest.mark.parametrize("call,match", [
    (lambda: T.sharp(0.0, G, R1, R2), "k"),
    (lambda: T.sharp(-1.0, G, R1, R2), "k"),
    (lambda: T.sharp(np.array([0.1, np.nan]), G, R1, R2), "k"),
    (lambda: T.sharp(K1, -0.1, R1, R2), "g"),
    (lambda: T.sharp(K1, G, 0.0, R2), "rho1"),
    (lambda: T.sharp(K1, G, R1, -2.0), "rho2"),
    (lambda: T.sharp(K1, G, R1, R2, h1=0.0), "h1"),
    (lambda: T.sharp(K1, G, R1, R2, h2=-3.0), "h2"),
    (lambda: T.sharp(K1, G, R1, R2, sigma=-1.0), "sigma"),
    (lambda: T.cutoff_wavenumber(G, R1, R2, 0.0), "sigma"),
    (lambda: T.cutoff_wavenumber(G, R2, R1, 1.0), "rho2 > rho1"),
    (lambda: T.fastest_growing_wavenumber(G, R1, R2, 0.0), "sigma"),
    (lambda: T.wavenumber(0), "m"),
    (lambda: T.TanhProfile(y_size=0.0), "y_size"),
    (lambda: T.diffuse_incompressible(K1, G, PROFILE, n=8), "n"),
    (lambda: T.diffuse_incompressible(K1, G, PROFILE, n=100.5), "n"),
    (lambda: T.diffuse_incompressible(K1, G, lambda y: 1.0 - y / 32.0), "density"),
    (lambda: T.diffuse_incompressible(K1, G, lambda y: 5 + np.sin(y / 5)), "monotone"),
    (lambda: T.diffuse_incompressible(K1, G, lambda y: 0 * y + 5.0), "gradient"),
    (lambda: T.diffuse_incompressible(K1, G, "rho"), "profile"),
    (lambda: T.diffuse_compressible(0.0), "k"),
    (lambda: T.diffuse_compressible(K1, pm_top=-1.0), "pm_top"),
    (lambda: T.diffuse_compressible(K1, gamma=0.9), "gamma"),
    (lambda: T.diffuse_compressible(K1, n_modes=0), "n_modes"),
    (lambda: T.diffuse_compressible(K1, n=10), "n"),
    (lambda: T.magnetohydrostatic_equilibrium(PROFILE, p0=0.0), "p0"),
])
def test_bad_input_raises_naming_the_parameter(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_equilibrium_without_support_raises_with_the_needed_pm_top():
    light_on_top = T.TanhProfile(rho1=R2, rho2=R1)
    with pytest.raises(ValueError, match="pm_top must be >= ") as err:
        T.magnetohydrostatic_equilibrium(light_on_top, G, LY, pm_top=0.0)
    need = float(str(err.value).split("pm_top must be >= ")[1].split()[0])
    # the suggested pm_top works (printed to 4 digits, hence the 1e-3 margin)
    eq = T.magnetohydrostatic_equilibrium(light_on_top, G, LY, pm_top=need * 1.001)
    assert eq.pm.min() >= 0.0


# ------------------------------------------------------------------------------------------
# 2. Continuous profile, incompressible
# ------------------------------------------------------------------------------------------


@pytest.mark.parametrize("m", [1, 4])
def test_incompressible_converges_at_second_order(m):
    k = T.wavenumber(m)
    g1, g2, g3, g4 = (T.diffuse_incompressible(k, G, PROFILE, n=n) for n in (250, 500, 1000,
                                                                              2000))
    # Two resolutions agree to 1e-4 (measured ~3e-8 at 1000 vs 2000).
    assert abs(g3 / g4 - 1) < 1e-4
    # The error falls by 4 per halving (second order): ratio of successive differences.
    ratio = (g1 - g2) / (g2 - g3)
    assert 3.5 < ratio < 4.5, ratio


@pytest.mark.parametrize("m", [1, 2, 4])
def test_step_profile_gives_the_sharp_walls_formula(m):
    # A density step at a grid node is the sharp interface with walls 32 cells away; the
    # discretisation error is O((k h)²) — measured 6e-7 (m = 1) to 1e-5 (m = 4) at n = 2000.
    k = T.wavenumber(m)
    got = T.diffuse_incompressible(k, G, _step, n=2000)
    assert got == pytest.approx(T.sharp(k, G, R1, R2, 32.0, 32.0), rel=5e-5)


@pytest.mark.parametrize("m", [1, 2])
def test_thin_tanh_tends_to_sharp_walls(m):
    # y_size = 0.05 on a grid with h = 0.008: the remaining difference is the physical
    # finite-thickness correction, O(k y_size) — measured 0.18 % (m = 1) and 0.35 % (m = 2).
    k = T.wavenumber(m)
    thin = T.TanhProfile(y_size=0.05)
    got = T.diffuse_incompressible(k, G, thin, n=8000)
    assert got == pytest.approx(T.sharp(k, G, R1, R2, 32.0, 32.0), rel=1e-2)
    assert got < T.sharp(k, G, R1, R2, 32.0, 32.0)


def test_growth_falls_with_thickness_and_the_paper_loses_12_percent():
    sizes = [0.25, 0.5, 1.0, 2.0, 4.0, 8.0]
    rates = [T.diffuse_incompressible(K1, G, T.TanhProfile(y_size=s)) for s in sizes]
    assert all(a > b for a, b in zip(rates, rates[1:])), rates
    # DESIGN.md: "about 13 % for m = 1 in the incompressible limit"; computed 12.5 %
    # (0.04768 vs 0.05452).  The band rejects the sharp value and a doubled thickness (22 %).
    drop = 1 - rates[sizes.index(4.0)] / T.sharp(K1, G, R1, R2, 32.0, 32.0)
    assert 0.12 < drop < 0.13, drop
    assert rates[sizes.index(4.0)] == pytest.approx(0.047683, abs=2e-6)


def test_short_waves_approach_but_never_exceed_the_local_bound():
    limit = T.short_wave_limit(G, PROFILE)
    assert limit == pytest.approx(0.0920, abs=1e-4)  # ≈ 0.09 of DESIGN.md
    rates = [T.diffuse_incompressible(k, G, PROFILE) for k in (0.1, 1.0, 3.0, 30.0)]
    assert all(a < b for a, b in zip(rates, rates[1:]))
    assert rates[-1] < limit
    # the approach is ~1/k: at k = 30 within 1 % (measured 0.4 %)
    assert rates[-1] > 0.99 * limit


def test_incompressible_eigenfunction_is_nodeless_and_pinned():
    mode = T.diffuse_incompressible_mode(K1, G, PROFILE)
    assert mode.xi_y[0] == 0.0 and mode.xi_y[-1] == 0.0
    assert np.all(mode.xi_y[1:-1] > 0) and mode.xi_y.max() == 1.0
    # for k Ly ≫ 1 it would peak at the interface; at m = 1 the peak sits within y_size of it
    assert abs(mode.y[np.argmax(mode.xi_y)] - 32.0) < 4.0
    assert mode.gamma2 == pytest.approx(G * mode.mu, rel=1e-15)


def test_diffuse_surface_tension_keeps_the_sharp_cutoff():
    # CSF on a diffuse interface: γ²(σ) = γ²(0) (1 − k²/k_c²) exactly (to rounding, 1e-10),
    # whatever the thickness; so the sharp cut-off holds.  [ρ] is the jump across the box,
    # ρ(64) − ρ(0) = 9.3 tanh 8, which differs from 9.3 by 2e-7.
    sigma = 2.0
    kc = T.cutoff_wavenumber(G, float(PROFILE.rho(0.0)), float(PROFILE.rho(LY)), sigma)
    for k in (0.3 * kc, 0.9 * kc, 1.2 * kc):
        with_s = T.diffuse_incompressible_mode(k, G, PROFILE, sigma=sigma).gamma2
        without = T.diffuse_incompressible_mode(k, G, PROFILE).gamma2
        assert with_s == pytest.approx(without * (1 - (k / kc) ** 2), rel=1e-10)
    assert abs(T.diffuse_incompressible_mode(kc, G, PROFILE, sigma=sigma).gamma2) < 1e-14
    assert T.diffuse_incompressible(1.2 * kc, G, PROFILE, sigma=sigma) == 0.0
    # A thin interface with tension is the sharp result (same 1 % as without tension).
    thin = T.TanhProfile(y_size=0.05)
    k = 0.5 * kc
    assert T.diffuse_incompressible(k, G, thin, n=8000, sigma=sigma) == pytest.approx(
        T.sharp(k, G, R1, R2, 32.0, 32.0, sigma), rel=1e-2)


# ------------------------------------------------------------------------------------------
# 3. Compressible with B_z
# ------------------------------------------------------------------------------------------


@pytest.mark.parametrize("pm_top", [0.0, 10.0])
def test_magnetohydrostatic_equilibrium(pm_top):
    eq = T.magnetohydrostatic_equilibrium(PROFILE, G, LY, n=128, pm_top=pm_top)
    assert eq.rho0 == pytest.approx(0.5 * (R1 + R2), rel=1e-12)  # tanh is odd about 32
    assert eq.p0 == pytest.approx(eq.rho0 / T.DEFAULT_GAMMA, rel=1e-15)
    # sound speed 1 at the mean density (the unit of velocity)
    assert math.sqrt(eq.gamma * eq.p0 / eq.rho0) == pytest.approx(1.0, rel=1e-15)
    np.testing.assert_allclose(eq.p, eq.p0 * (eq.rho / eq.rho0) ** eq.gamma, rtol=1e-14)
    assert eq.pm[-1] == pytest.approx(pm_top, abs=1e-12)
    assert np.all(eq.pm >= 0) and np.all(np.diff(eq.pm) < 0)  # rises downward
    # dP/dy = −ρ g: compare each interval's drop with adaptive quadrature.  3-point Gauss on
    # h = 0.5 against a tanh of width 4 errs by ≤ 7e-11 relative (sixth order; Simpson's rule
    # would give 3e-7); quad is good to 1e-13.
    drops = eq.P[:-1] - eq.P[1:]
    want = [G * quad(PROFILE.rho, a, b, epsabs=0, epsrel=1e-13)[0]
            for a, b in zip(eq.y[:-1], eq.y[1:])]
    np.testing.assert_allclose(drops, want, rtol=1e-9)
    np.testing.assert_allclose(eq.P, eq.p + eq.pm, rtol=1e-14)
    np.testing.assert_allclose(eq.c**2, eq.c_sound**2 + eq.v_alfven**2, rtol=1e-12)
    np.testing.assert_allclose(eq.Bz**2 / (8 * np.pi), eq.pm, rtol=1e-12, atol=1e-14)
    # total weight of the column ≈ 24.5 (DESIGN.md: "about 24")
    assert eq.pm[0] - eq.pm[-1] == pytest.approx(G * 64 * 7.65 + eq.p[-1] - eq.p[0], rel=1e-9)


def _shoot_compressible(lam, k, pm_top, gamma=T.DEFAULT_GAMMA):
    """ξ_y(Ly) from integrating the momentum equations upward with ξ_y(0) = 0.

    Unknowns ξ_y, δP and the equilibrium total pressure P (P' = −ρg), from
        ργ²X = −k δP,  δP = ρ g ξ_y − ρc² D,  D = ξ_y' − k X,
        ργ²ξ_y = −δP' − g δρ,  δρ = −ξ_y ρ' − ρ D.
    Written independently of the module's energy form and grid.
    """
    mass = quad(PROFILE.rho, 0, LY, points=[32.0], epsabs=1e-13)[0]
    rho0 = mass / LY
    p0 = rho0 / gamma
    p_bottom_total = p0 * (PROFILE.rho(LY) / rho0) ** gamma + pm_top + G * mass

    def rhs(y, s):
        xi, dp, P = s
        r, dr = PROFILE.rho(y), PROFILE.drho(y)
        p = p0 * (r / rho0) ** gamma
        rc2 = gamma * p + 2.0 * (P - p)
        D = (r * G * xi - dp) / rc2
        return [D - k * k * dp / (r * lam), -r * lam * xi + G * dr * xi + G * r * D, -r * G]

    sol = solve_ivp(rhs, (0.0, LY), [0.0, 1.0, p_bottom_total], method="DOP853", rtol=1e-11,
                    atol=1e-13)
    return sol.y[0, -1]


@pytest.mark.parametrize("m,pm_top", [(1, 0.0), (4, 0.0), (1, 10.0), (4, 50.0)])
def test_compressible_agrees_with_shooting(m, pm_top):
    # Shooting (DOP853, rtol 1e-11) is exact to ~1e-9; the grid at n = 2000 to ~1e-8
    # (measured 1e-9..1e-8).  1e-6 checks the energy principle and the discretisation.
    k = T.wavenumber(m)
    modes = T.diffuse_compressible(k, G, PROFILE, LY, pm_top=pm_top)
    lam = modes.interface_gamma2
    root = brentq(_shoot_compressible, lam * (1 - 1e-3), lam * (1 + 1e-3), args=(k, pm_top),
                  xtol=1e-16, rtol=1e-13)
    assert lam == pytest.approx(root, rel=1e-6)


def test_compressible_converges_with_resolution():
    k = T.wavenumber(2)
    a = T.diffuse_compressible(k, n=1000)
    b = T.diffuse_compressible(k, n=2000)
    # Two resolutions agree to 1e-4 (measured ≤ 1e-7 for the three largest γ²).
    np.testing.assert_allclose(a.gamma2[:3], b.gamma2[:3], rtol=1e-4)
    assert a.max_bulk_gamma == pytest.approx(b.max_bulk_gamma, rel=1e-4)
    # and they converge at second order
    c = T.diffuse_compressible(k, n=500)
    ratio = (c.interface_gamma2 - a.interface_gamma2) / (a.interface_gamma2 - b.interface_gamma2)
    assert 3.5 < ratio < 4.5, ratio


@pytest.mark.parametrize("m", [1, 4])
def test_compressible_tends_to_incompressible(m):
    k = T.wavenumber(m)
    incompressible = T.diffuse_incompressible(k, G, PROFILE)
    base = T.diffuse_compressible(k, G, PROFILE)
    scale = 1e4
    stiff = T.diffuse_compressible(k, G, PROFILE, pm_top=T.DEFAULT_PM_TOP * scale,
                                   p0=7.65 / T.DEFAULT_GAMMA * scale)
    # The compressible correction is ~2 % at scale 1 (so the test can fail) and falls as 1/c²,
    # i.e. as 1/scale: measured 4e-6 (m = 1) and 3e-6 (m = 4) at 1e4; 2e-5 allows for that.
    assert abs(base.interface_gamma / incompressible - 1) > 5e-3
    assert stiff.interface_gamma == pytest.approx(incompressible, rel=2e-5)
    # and the bulk convection (rate ~ g/c, c up by sqrt(scale) = 100) all but disappears
    assert stiff.max_bulk_gamma < 0.02 * base.max_bulk_gamma


@pytest.mark.parametrize("pm_top", [0.0, 10.0, 50.0])
def test_interface_mode_and_bulk_bounds(pm_top):
    r = T.diffuse_compressible(T.wavenumber(1), pm_top=pm_top)
    eq = r.equilibrium
    i = r.interface_index
    assert i == 0 and r.kind[0] == "interface" and r.nodes[0] == 0
    assert r.interface_fraction[0] > 0.85
    assert abs(r.y[np.argmax(r.xi_y)] - 32.0) < 5.0
    assert r.xi_y[0] == 0.0 and r.xi_y[-1] == 0.0 and r.xi_y.max() == 1.0
    assert r.xi_x.shape == r.y_mid.shape == (r.y.size - 1,)
    # Every γ² is below the local Brunt–Väisälä bound max(g ρ'/ρ + g²/c²) (Rayleigh quotient).
    bv = np.max(G * np.gradient(eq.rho, eq.y) / eq.rho + G**2 / eq.c**2)
    assert np.all(r.gamma2 < bv * 1.001)
    # Bulk convection stays below max g/c of its layer, and below the interface mode here.
    assert 0 < r.max_bulk_gamma < max(r.bulk_bound)
    assert r.max_bulk_gamma < 0.5 * r.interface_gamma
    assert r.bulk_bound.upper > r.bulk_bound.lower  # the upper (denser) layer is slower in c


def test_bulk_convection_approaches_g_over_c_and_falls_with_field():
    short = T.diffuse_compressible(T.wavenumber(128), pm_top=0.0, n_modes=2)
    # k = 12.6: the upper layer's convection reaches 96 % of g/c_top (measured 0.0411/0.0427)
    assert 0.9 * short.bulk_bound.upper < short.max_bulk_gamma < short.bulk_bound.upper
    bulk = [T.diffuse_compressible(T.wavenumber(2), pm_top=pm).max_bulk_gamma
            for pm in (0.0, 5.0, 25.0)]
    assert bulk[0] > bulk[1] > bulk[2]


def test_interface_mode_found_when_bulk_grows_faster():
    # Low contrast (10 over 12.3), weak field, m = 16: the fastest mode is pure convection of the
    # upper layer (nodeless too, so node counting would pick it); the interface mode is next.
    weak = T.TanhProfile(rho1=10.0, rho2=12.3)
    r = T.diffuse_compressible(T.wavenumber(16), profile=weak, pm_top=0.0)
    assert r.kind[0] == "bulk" and r.nodes[0] == 0
    assert r.interface_index == 1 and r.interface_fraction[1] > 0.6
    assert r.interface_gamma < r.gamma[0]
    assert abs(r.y[np.argmax(r.xi_y)] - 32.0) < 4.0
    assert r.centroid[0] > 40.0
    # that top mode is the decoupled bulk convection: the bulk-only solve finds it (0.1 %,
    # the residual coupling through the interface's tails)
    assert r.max_bulk_gamma == pytest.approx(r.gamma[0], rel=1e-3)


# ------------------------------------------------------------------------------------------
# 5. The paper's table
# ------------------------------------------------------------------------------------------


def test_paper_table():
    rows = T.paper_table()
    assert [r.m for r in rows] == [1, 2, 3, 4]
    first = rows[0]
    assert first.sharp == pytest.approx(0.0546, abs=5e-5)
    assert first.sharp_walls == pytest.approx(0.0545, abs=5e-5)
    for r in rows:
        assert r.sharp >= r.sharp_walls > r.diffuse_incompressible
        # "compressibility then moves the m = 1 rate by only a few per cent" (DESIGN.md)
        assert abs(r.diffuse_compressible / r.diffuse_incompressible - 1) < 0.05
        assert r.max_bulk < r.diffuse_compressible
    assert [r.diffuse_compressible for r in rows] == sorted(r.diffuse_compressible for r in rows)
    assert T.PAPER_MEASURED < first.diffuse_compressible < T.PAPER_CLASSICAL
    assert "compr" in T.format_table(rows)


def test_tabulated_profile_converges_to_the_tanh_rate_and_refuses_bad_tables():
    # Tables of the RT scene's thin tanh, linearly interpolated: γ's error must fall at second
    # order with the table's spacing (×4 per halving, ±20 %) and be < 3e-4 at 0.05 cells.
    prof = T.TanhProfile(4.6188, 10.392, 16.0, 0.5)
    kw = dict(pm_top=6.0, n=256, rho0=7.5056, p0=7.5056 / 1.6666666666666667)
    k = 2 * math.pi * 4 / 32
    exact = T.diffuse_compressible(k, 0.1, prof, 32.0, **kw).interface_gamma
    err = []
    for n_table in (321, 641):
        y = np.linspace(0.0, 32.0, n_table)
        err.append(T.diffuse_compressible(k, 0.1, T.TabulatedProfile(y, prof(y)), 32.0, **kw).interface_gamma / exact - 1)
    assert abs(err[1]) < 3e-4
    assert 3.2 < err[0] / err[1] < 4.8
    y = np.linspace(0.0, 32.0, 641)
    with pytest.raises(ValueError, match="strictly increasing"):
        T.TabulatedProfile(y[::-1], prof(y))
    with pytest.raises(ValueError, match="rho must be finite"):
        T.TabulatedProfile(y, -prof(y))
