"""The RT scene's hexagonal loader (``loader="hex"``): exact hexagonal lattices per fluid, the
row loader's mass, and a graded interface refused."""

import numpy as np
import pytest

from jaxpic.grid import Grid
from jaxpic.scenes.rayleigh_taylor import hex_loader, row_loader


def _nearest(x, lx):
    d = x[:, None, :] - x[None, :, :]
    d[..., 0] -= lx * np.round(d[..., 0] / lx)  # periodic in x
    r = np.hypot(d[..., 0], d[..., 1])
    np.fill_diagonal(r, np.inf)
    return r


def test_hex_lattices_and_mass():
    grid = Grid(32, 32)
    x, info = hex_loader(grid, 2.0, 6.0, 16.0, 1.0)
    light = x[:, 1] < 16.0
    for sel, name in ((light, "light"), (~light, "heavy")):
        r = _nearest(x[sel], grid.lx)
        a = info[name]["a"]
        near = r.min(axis=1)
        assert np.allclose(near, a, rtol=0, atol=1e-12)
        interior = (x[sel, 1] > x[sel, 1].min() + 0.1) & (x[sel, 1] < x[sel, 1].max() - 0.1)
        assert np.all(np.sum(np.abs(r - a) < 1e-12, axis=1)[interior] == 6)  # six neighbours at a
        assert abs(info[name]["mass_error"]) < 0.02
    rows, _ = row_loader(grid, 2.0, 6.0, 16.0, 1.0, 128)
    assert abs(len(x) / len(rows) - 1) < 0.01  # 4074 against 4096
    assert x[:, 1].min() > 0 and x[:, 1].max() < grid.ly


def test_hex_refuses_graded_interface():
    with pytest.raises(ValueError, match="y_size"):
        hex_loader(Grid(32, 32), 2.0, 6.0, 16.0, 2.0)


def test_scene_refuses_hex_with_wide_tanh():
    from jaxpic.scenes import rayleigh_taylor

    with pytest.raises(ValueError, match="y_size"):
        rayleigh_taylor(nx=32, ny=32, y_int=16.0, y_size=4.0, loader="hex")
    with pytest.raises(ValueError, match="n_row"):
        rayleigh_taylor(nx=32, ny=32, y_int=16.0, y_size=1.0, loader="hex", n_row=128)


def test_hex_commensurate_density_repeats_in_every_cell():
    """At ρ = 2j²/√3 (``hex_lattice_density``) a row holds exactly j·nx particles at a = 1/j, also
    where the old cost alone took 63 for j = 2 (a layer 4 cells high on 32), the lattice density is
    ρ's, the nearest distances are all a, and a row's CIC weights are alike on every node."""
    from jaxpic.scenes.rayleigh_taylor import hex_lattice_density

    grid = Grid(32, 8)
    x, info = hex_loader(grid, hex_lattice_density(2), hex_lattice_density(3), 4.0, 0.5)
    light = x[:, 1] < 4.0
    for sel, name, j in ((light, "light", 2), (~light, "heavy", 3)):
        assert info[name]["n_row"] == j * grid.nx
        assert info[name]["a"] == pytest.approx(1.0 / j, abs=1e-15)
        assert abs(info[name]["density_error"]) < 1e-12
        assert np.allclose(_nearest(x[sel], grid.lx).min(axis=1), 1.0 / j, rtol=0, atol=1e-12)
    nodes = np.arange(grid.nx, dtype=float)  # CIC along x, periodic: every node of a row alike
    for yr in np.unique(x[:, 1]):
        d = np.abs(nodes[:, None] - x[x[:, 1] == yr, 0][None, :])
        w = np.maximum(0.0, 1.0 - np.minimum(d, grid.lx - d)).sum(axis=1)
        assert np.ptp(w) < 1e-12
    # rounded to four decimals (4.6188, 10.392) it is still taken as commensurate
    _, info4 = hex_loader(grid, 4.6188, 10.392, 4.0, 0.5)
    assert (info4["light"]["n_row"], info4["heavy"]["n_row"]) == (64, 96)
