"""The gas pressure's grid-scale filter (``pressure_filter="compensated"``): its transfer
function, the balance it is built into, and where it is refused."""

import numpy as np
import pytest

from jaxpic.forces.pressure import pressure_density
from jaxpic.interp import deposit, stencil
from jaxpic.scenes import rayleigh_taylor
from jaxpic.schemes.adiabatic import grid_acceleration


def test_filter_passes_each_wave_as_one_minus_sin4():
    # one binomial pass and its compensation per axis: a cos(kx) comes out × (1 − sin⁴(k/2)),
    # exactly (linear algebra, round-off); along y the even mirror ghosts keep cos(πjy/ny) an
    # eigenfunction up to the walls. The grid scale is removed, long waves kept.
    nx, ny = 32, 32
    x, y = np.meshgrid(np.arange(nx, dtype=float), np.arange(ny + 1, dtype=float), indexing="ij")
    for m in (1, 3, 4, 8, 16):
        k = 2 * np.pi * m / nx
        out = np.asarray(pressure_density(np.cos(k * x), "compensated"))
        np.testing.assert_allclose(out, (1 - np.sin(k / 2) ** 4) * np.cos(k * x), atol=1e-13)
    for j in (1, 4, 31, 32):
        k = np.pi * j / ny
        out = np.asarray(pressure_density(np.cos(k * y), "compensated"))
        np.testing.assert_allclose(out, (1 - np.sin(k / 2) ** 4) * np.cos(k * y), atol=1e-13)
    rho = np.random.default_rng(0).uniform(1, 2, (nx, ny + 1))
    assert pressure_density(rho, "none") is rho  # the paper's pressure: ρ itself, bit for bit


def test_filtered_start_is_balanced_by_its_own_pressure():
    # the scene builds B_z from the filtered pressure the step uses: the start is as quiet as the
    # unfiltered one (x-force and row-mean y-force ~1e-14 g, measured); B_z from the unfiltered
    # pressure under the filtered step leaves 0.37 g at the interface (measured), which fails.
    kw = dict(nx=16, ny=16, y_int=8, y_size=2, amplitude=1e-9, dtype="float64")
    scene = rayleigh_taylor(**kw, pressure_filter="compensated")
    assert scene.settings["pressure_filter"] == "compensated"
    grid = scene.config.grid
    rho = deposit(grid, stencil(grid, scene.state.x, scene.config.shape))
    a = np.asarray(grid_acceleration(scene.config, scene.params, rho, scene.state.b))
    g = float(scene.params.g)
    assert np.max(np.abs(a[0])) < 1e-10 * g
    assert np.max(np.abs(a[1].mean(axis=0))) < 1e-10 * g


def test_bad_filter_and_other_schemes_are_refused():
    with pytest.raises(ValueError, match="pressure_filter must be one of none, compensated"):
        rayleigh_taylor(nx=16, ny=16, y_int=8, y_size=2, pressure_filter="gauss")
    with pytest.raises(ValueError, match="pressure_filter='compensated' is a knob of the adiabatic"):
        rayleigh_taylor(nx=16, ny=16, y_int=8, y_size=2, forces="energy", pressure_filter="compensated")
