"""``theory.pair_mean_field``: the pair law as a mean-field body force in the RT eigenproblem.

Checked in the limits where the answer is known (each solve a second or less):

* a vanishing law (A = 1e-9) gives :func:`diffuse_compressible`'s γ² (both couplings);
* the cross term alone, weak (first order) and at a long wave, gives the first-order γ² shift of
  the mean-field tension σ(k) (``surface_tension.cross_sigma_k``) put at the label:
  Δγ² = σ(k) k² Y(y_L)² / ∫ρ(X² + Y²) over ``diffuse_compressible``'s mode, independent of the
  range at fixed σ;
* the label step is resolved: γ² converges in n (a first-order error at the step was the bug
  this guards against: the δn form put the interface's delta into one cell);
* bad input raises ``ValueError``.
"""

import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxpic import surface_tension
from jaxpic.forces import short_range as sr
from jaxpic.theory import TanhProfile, diffuse_compressible, pair_mean_field

PROFILE = TanhProfile(2.0, 6.0, 16.0, 2.0)  # the pair_law_linear scene's
LY, G, PM_TOP = 32.0, 0.05, 6.0


def law(amplitude, r_eq, chi=0.0):
    p = sr.make_short_range_params(jnp.float64, sr_amplitude=amplitude, r_eq=r_eq, sr_cross=chi)
    f = jax.jit(lambda r: sr.pair_potential("cubic", r, p))
    return p, (lambda r: np.asarray(f(jnp.asarray(r, jnp.float64))))


@pytest.mark.parametrize("coupling", ["direct", "grid"])
@pytest.mark.parametrize("mode", [1, 4])
def test_vanishing_law_is_diffuse_compressible(coupling, mode):
    """A = 1e-9: the fluid part alone. The two solvers share the operator but not the grid
    (n = 128 here, 2000 there): 1e-4 relative covers the second-order difference (7e-7
    measured at n = 256) and would catch any stray pair or field term (the law's own effect here is ~1e-9)."""
    k = 2 * math.pi * mode / LY
    _, pot = law(1e-9, 1.5)
    ref = diffuse_compressible(k, G, PROFILE, LY, pm_top=PM_TOP).interface_gamma2
    got = pair_mean_field(k, G, PROFILE, LY, potential=pot, r_cut=1.5, y_label=16.0, cross=1.2,
                          pm_top=PM_TOP, n=128, coupling=coupling)
    assert got.interface_gamma2 == pytest.approx(ref, rel=1e-4)
    assert got.max_imag < 1e-6


@pytest.mark.parametrize("r_cut, n", [(1.5, 128), (0.75, 256)])
def test_cross_term_is_the_mean_field_tension_at_long_waves(r_cut, n):
    """Weights (0, 0, χ = 0.1), m = 1, σ held fixed while the range halves (A ∝ r_c⁻⁴): the
    γ² shift is σ(k)'s first-order one at the label within 10 % (measured 0.937 at both ranges:
    the rest is not the range), and it is far from zero (a cross term that did nothing fails)."""
    chi, k = 0.1, 2 * math.pi / LY
    p, pot = law(0.05 * (1.5 / r_cut) ** 4, r_cut, chi)
    ref = diffuse_compressible(k, G, PROFILE, LY, pm_top=PM_TOP)
    got = pair_mean_field(k, G, PROFILE, LY, potential=pot, r_cut=r_cut, y_label=16.0,
                          weights=(0.0, 0.0, chi), pm_top=PM_TOP, n=n)
    e = ref.equilibrium
    h = LY / (len(ref.y) - 1)
    norm = h * (np.sum(e.rho * ref.xi_y**2) + np.sum(np.interp(ref.y_mid, e.y, e.rho) * ref.xi_x**2))
    sigma_k = surface_tension.cross_sigma_k("cubic", p, float(PROFILE(16.0)), k)
    predicted = sigma_k * k * k * np.interp(16.0, ref.y, ref.xi_y) ** 2 / norm
    assert ref.interface_gamma2 - got.interface_gamma2 == pytest.approx(predicted, rel=0.1)


def test_label_step_converges_in_n():
    """The scene's law (χ = 1.2, direct), m = 1: the cross term's Δγ² (~8e-5) at n = 128 and 256
    agrees to 3 % (measured 1.7 %; the old δn form moved by a factor 2 per doubling)."""
    k = 2 * math.pi / LY
    _, pot = law(0.05, 1.5)
    ref = diffuse_compressible(k, G, PROFILE, LY, pm_top=PM_TOP).interface_gamma2
    d = [ref - pair_mean_field(k, G, PROFILE, LY, potential=pot, r_cut=1.5, y_label=16.0,
                               weights=(0.0, 0.0, 1.2), pm_top=PM_TOP, n=n).interface_gamma2
         for n in (128, 256)]
    assert d[0] > 1e-5
    assert d[0] == pytest.approx(d[1], rel=0.03)


def test_bad_input():
    _, pot = law(0.05, 1.5)
    k = 2 * math.pi / LY
    kw = dict(potential=pot, r_cut=1.5, pm_top=PM_TOP, n=128)
    with pytest.raises(ValueError, match="fine node"):
        pair_mean_field(k, G, PROFILE, LY, y_label=16.1, **kw)
    with pytest.raises(ValueError, match="coupling"):
        pair_mean_field(k, G, PROFILE, LY, y_label=16.0, coupling="fft", **kw)
    with pytest.raises(ValueError, match="multiple"):
        pair_mean_field(k, G, PROFILE, LY, y_label=16.0, coupling="grid", **(kw | {"n": 100}))
    with pytest.raises(ValueError, match="potential"):
        pair_mean_field(k, G, PROFILE, LY, y_label=16.0, **(kw | {"potential": 1.0}))
    with pytest.raises(ValueError, match="weights"):
        pair_mean_field(k, G, PROFILE, LY, y_label=16.0, weights=(1.0, 1.0), **kw)
