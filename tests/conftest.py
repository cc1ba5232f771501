"""Shared test set-up: float64 available, strict rank promotion, small shared scenes."""

import jax
import pytest

jax.config.update("jax_enable_x64", True)
jax.config.update("jax_numpy_rank_promotion", "raise")


@pytest.fixture(scope="session")
def small_rt():
    """A small Rayleigh–Taylor scene (16 x 16 cells, float64) shared by the quick tests."""
    from jaxpic.scenes import rayleigh_taylor

    return rayleigh_taylor(nx=16, ny=16, y_int=8.0, y_size=2.0, rho1=2.0, rho2=6.0, pm_top=6.0,
                           dtype="float64")
