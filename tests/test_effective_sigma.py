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
