"""Shape functions: mass is never lost at the walls, constants and linear fields are exact."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxpic import Grid, Shape, deposit, gather, stencil
from jaxpic.grid import EVEN, ODD

GRID = Grid(8, 6)


def random_positions(n, seed=0):
    x = jax.random.uniform(jax.random.PRNGKey(seed), (n, 2), dtype=jnp.float64)
    return x * jnp.array([[GRID.lx, GRID.ly]])


@pytest.mark.parametrize("shape", list(Shape))
def test_deposit_keeps_every_particle_mass(shape):
    # Including particles right at and next to both walls: Σ trapezoid ρ = N to round-off.
    x = jnp.concatenate([random_positions(500), jnp.array([[0.3, 0.0], [1.7, 6.0], [2.0, 0.01],
                                                            [7.99, 5.99]])])
    rho = deposit(GRID, stencil(GRID, x, shape))
    mass = jnp.sum(GRID.trapezoid_weights(rho.dtype) * rho)
    np.testing.assert_allclose(mass, len(x), rtol=1e-13)


@pytest.mark.parametrize("shape", [Shape.CIC, Shape.TSC])
def test_lattice_deposits_uniform_density_up_to_the_walls(shape):
    # A square lattice of 4 x 4 per cell is a uniform gas: 16 per cell on every node, walls too
    # (the mirror fold makes the wall row whole). CIC exact; TSC to its quadrature error.
    s = 4
    xs = (np.arange(GRID.nx * s) + 0.5) / s
    ys = (np.arange(GRID.ny * s) + 0.5) / s
    x = jnp.asarray(np.stack(np.meshgrid(xs, ys, indexing="ij"), -1).reshape(-1, 2))
    rho = deposit(GRID, stencil(GRID, x, shape))
    tol = 1e-12 if shape is Shape.CIC else 2e-3
    np.testing.assert_allclose(rho, 16.0, rtol=tol)


@pytest.mark.parametrize("shape", [Shape.CIC, Shape.TSC])
def test_gather_reproduces_linear_field_and_parity(shape):
    x = random_positions(300, seed=1)
    xn, yn = GRID.node_coordinates()
    st = stencil(GRID, x, shape)
    # a field linear in x would not be periodic: use a linear-in-y even-compatible check inside,
    # and an odd field sin(pi y / ly) near the walls (its mirror ghosts are exact).
    f_odd = jnp.sin(jnp.pi * yn / GRID.ly)
    got = gather(st, f_odd, ODD)
    want = jnp.sin(jnp.pi * x[:, 1] / GRID.ly)
    assert float(jnp.max(jnp.abs(got - want))) < 0.05  # second-order interpolation error, h = 1
    inner = (x[:, 1] > 1.5) & (x[:, 1] < GRID.ly - 1.5)
    np.testing.assert_allclose(gather(st, 2.0 + 0.5 * yn, EVEN)[inner], 2.0 + 0.5 * x[inner, 1],
                               rtol=1e-12)


def test_deposit_and_gather_are_adjoint():
    # Σ_p gather(f)_p = Σ_v w_v f_v ρ_v / ρ_v ... precisely: Σ_p Σ_v S_pv f_v = Σ_v f_v (trap · ρ)_v.
    x = random_positions(400, seed=2)
    st = stencil(GRID, x, Shape.TSC)
    f = jax.random.normal(jax.random.PRNGKey(3), GRID.shape, dtype=jnp.float64)
    lhs = jnp.sum(gather(st, f, EVEN))
    rhs = jnp.sum(GRID.trapezoid_weights(f.dtype) * f * deposit(GRID, st))
    np.testing.assert_allclose(lhs, rhs, rtol=1e-12)



def test_deposited_density_profile_is_the_deposit_between_nodes():
    # At the nodes it is deposit's row mean (wall folding included); its integral over [0, ly]
    # is N / lx, since the mirror images fold back exactly what the walls cut off.
    from jaxpic.diagnostics import deposited_density_profile

    x = np.asarray(jnp.concatenate([random_positions(400, seed=3), jnp.array([[1.0, 0.05], [2.0, 5.9]])]))
    y = np.linspace(0.0, GRID.ly, 1201)
    rows = np.asarray(deposit(GRID, stencil(GRID, jnp.asarray(x), Shape.TSC))).mean(axis=0)
    prof = np.asarray(deposited_density_profile(x[:, 1], y, GRID.lx, GRID.ly, "tsc"))
    np.testing.assert_allclose(prof[::200], rows, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(np.trapezoid(prof, y), len(x) / GRID.lx, rtol=1e-5)


@pytest.mark.parametrize("shape", list(Shape))
def test_stencil_weights_are_the_shape_function_at_the_nodes(shape):
    # interp.shape_weight is the W(d) that the stencil samples piece by piece: away from the
    # walls (no folding) each weight is W(x − i) W(y − j) of its node (i, j), to round-off.
    from jaxpic.interp import shape_weight

    x = random_positions(300, seed=4) * jnp.array([[1.0, 0.5]]) + jnp.array([[0.0, 1.5]])
    st = stencil(GRID, x, shape)
    i, j = st.index // (GRID.ny + 1), st.index % (GRID.ny + 1)
    dx = (x[:, :1] - i + GRID.lx / 2) % GRID.lx - GRID.lx / 2  # periodic in x
    w = shape_weight(dx, shape) * shape_weight(x[:, 1:] - j, shape)
    np.testing.assert_allclose(st.weight, w, atol=1e-14)
