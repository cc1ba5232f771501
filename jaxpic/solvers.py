r"""Projection solvers of the incompressible scheme (paper eqs. 13–15).

The paper's eq. 13 reads ∇·(∇φ + φ ∇ρ/ρ) = ∇·Ũ. Since ∇φ + φ ∇ρ/ρ = ∇(ρφ)/ρ, with
ψ = ρφ (= p θΔt by eq. 14) it is the usual variable-density pressure projection

    ∇·(ρ⁻¹ ∇ψ) = ∇·Ũ,        U = Ũ − ρ⁻¹ ∇ψ                                   (13, 15)

Staggering (the paper's): ψ at the cell centres ``[nx, ny]``, U at the nodes ``[2, nx, ny + 1]``.
The divergence D of a node field at a centre averages the two node differences across the
cell (``divergence``); the gradient at a node is G = −W⁻¹ Dᵀ, W the node's cell volume (1, or
½ on a wall row), so that Σ_centres ψ DU = −Σ_nodes W U·Gψ. The wall is a mirror: the normal
velocity is held at zero on the wall rows (mask M), the slip velocity is free. With
K = M ρ⁻¹ W⁻¹ (a non-negative diagonal on the node components) the projection is

    U = MŨ + K Dᵀψ,   D U = 0   ⇔   A ψ = b,   A = D K Dᵀ,   b = −D M Ũ,

A symmetric positive semi-definite (its null space: the constants), and b orthogonal to the
constants, so it is solvable. Uniform gravity enters only through the walls: M removes the
wall rows' −gθΔt, b is non-zero on the rows next to each wall, and ψ becomes the hydrostatic
pressure. The residual b − Aψ is exactly −D U: a solve to tolerance ``tol`` (max norm) leaves a
discrete divergence below ``tol``, which is what the scheme reports each step.

Solvers (``solve``):

* ``"sor"`` — the paper's successive over-relaxation (Numerical Recipes §19.5). A's stencil
  couples diagonal neighbours (the 2×2 averages), so red–black ordering is not a Gauss–Seidel
  sweep here; four colours (i mod 2, j mod 2) are. Over-relaxation ω is a parameter
  (``IncompressibleParams.omega``; 0 < ω < 2). Needs an even ``nx``.
* ``"cg"`` — conjugate gradients from ``lineax``, preconditioned by the exact inverse of A for
  the row-mean coefficients: an FFT in x (A is diagonal in the periodic direction for a
  y-only density) and one tridiagonal solve in y per wavenumber. For a flat stratification it
  is exact; for a perturbed one it converges in a few iterations.

Both are differentiated implicitly (``lax.custom_linear_solve`` for SOR, ``lineax`` for CG):
the derivative of ψ solves the same system again, it never backpropagates through iterations.

On one device's block of columns (``Grid.ghosts``, ``jaxpic.slabs``) SOR is distributed: k, b
and ψ are the block's, its sweeps update every cell of the block, and after each half sweep
(the colours i even, then i odd, i the column's index in the whole grid) the ghost column next
to the owned ones that it updated is copied from the neighbour (``grid.refreshed``; a cell's
update reads ψ one column each side, of the other parity), so that the owned cells see what
one device's sweep sees; after the last sweep all G ghost columns are. The stopping
test's max|b − Aψ| and ψ's mean are taken over the owned cells of all devices (``pmax``,
``psum``): every device sweeps as often, and the owned ψ is the one-device solve's to rounding
(its mean is summed in another order). CG is not distributed.
"""

from __future__ import annotations

import abc

import equinox as eqx
import jax
import jax.numpy as jnp
import lineax as lx
from jaxtyping import Array, Float

from .forces.pressure import inverse_density
from .grid import Grid, first_column, owned, refreshed



def divergence(u: Float[Array, "2 nx ny1"]) -> Float[Array, "nx ny"]:
    """D U at the cell centres: node differences across each cell, averaged over its two sides."""
    dx = jnp.roll(u[0], -1, axis=0) - u[0]
    dy = u[1][:, 1:] - u[1][:, :-1]
    return 0.5 * (dx[:, :-1] + dx[:, 1:]) + 0.5 * (dy + jnp.roll(dy, -1, axis=0))


def divergence_adjoint(psi: Float[Array, "nx ny"]) -> Float[Array, "2 nx ny1"]:
    """Dᵀ ψ on the nodes (so the gradient is G = −W⁻¹ Dᵀ)."""
    zero = jnp.zeros_like(psi[:, :1])
    ay = 0.5 * (jnp.concatenate([psi, zero], 1) + jnp.concatenate([zero, psi], 1))
    s = 0.5 * (psi + jnp.roll(psi, 1, axis=0))
    return jnp.stack([jnp.roll(ay, 1, axis=0) - ay,
                      jnp.concatenate([zero, s], 1) - jnp.concatenate([s, zero], 1)])


def coefficients(rho: Float[Array, "nx ny1"]) -> Float[Array, "2 nx ny1"]:
    """K = M ρ⁻¹ W⁻¹ on the node components: zero normal velocity on the wall rows, W = ½ there."""
    inv = inverse_density(rho)
    kx = inv.at[:, 0].multiply(2.0).at[:, -1].multiply(2.0)
    ky = inv.at[:, 0].set(0.0).at[:, -1].set(0.0)
    return jnp.stack([kx, ky])


def apply(k: Float[Array, "2 nx ny1"], psi: Float[Array, "nx ny"]) -> Float[Array, "nx ny"]:
    """A ψ = D K Dᵀ ψ."""
    return divergence(k * divergence_adjoint(psi))


def _diagonal(k):
    """diag A: each cell's four nodes contribute (Kx + Ky)/4."""
    s = k[0] + k[1]
    s = s + jnp.roll(s, -1, axis=0)
    return 0.25 * (s[:, :-1] + s[:, 1:])


def _mean_density_inverse(k):
    """z = A(K̄)⁻¹ r with K̄ the row means of K: FFT in x, a tridiagonal solve in y per mode."""
    nx, ny = k.shape[1], k.shape[2] - 1
    kx, ky = k[0].mean(axis=0), k[1].mean(axis=0)  # [ny + 1]
    q = jnp.pi * jnp.arange(nx // 2 + 1, dtype=k.dtype) / nx
    s2, c2 = (4.0 * jnp.sin(q) ** 2)[:, None], (jnp.cos(q) ** 2)[:, None]
    # A_k = 4 sin²(q) a_y diag(Kx) a_yᵀ + cos²(q) δ_y diag(Ky) δ_yᵀ, tridiagonal in y.
    diag = s2 * 0.25 * (kx[None, :-1] + kx[None, 1:]) + c2 * (ky[None, :-1] + ky[None, 1:])
    off = s2 * 0.25 * kx[None, 1:-1] - c2 * ky[None, 1:-1]
    diag = diag.at[0].multiply(1.0 + 1e-6)  # the k = 0 block is singular (constants)
    zero = jnp.zeros_like(off[:, :1])
    dl, du = jnp.concatenate([zero, off], 1), jnp.concatenate([off, zero], 1)

    def inverse(r):
        rh = jnp.fft.rfft(r, axis=0)  # [nx/2 + 1, ny]
        rhs = jnp.stack([rh.real, rh.imag], axis=-1)
        z = jax.lax.linalg.tridiagonal_solve(dl, diag, du, rhs)
        z = jnp.fft.irfft(z[..., 0] + 1j * z[..., 1], n=nx, axis=0).astype(r.dtype)
        return z - z.mean()

    return inverse


def _colours(nx, ny, dtype, grid: Grid | None = None):
    """The four colours (i mod 2, j mod 2) of the centres, in sweep order; i the column's index
    in the whole grid (on a block of columns, ``grid.first_column`` on)."""
    i, j = jnp.meshgrid(jnp.arange(nx), jnp.arange(ny), indexing="ij")
    if _on_block(grid):
        i = i + first_column(grid)
    return [((i % 2 == a) & (j % 2 == c)).astype(dtype) for a in (0, 1) for c in (0, 1)]


def _on_block(grid: Grid | None) -> bool:
    """Whether ``grid`` is one device's block of columns (``Grid.ghosts``)."""
    return grid is not None and grid.ghosts > 0


def _largest(grid: Grid | None, a):
    """max a over the cells (a block's owned cells of every device)."""
    if not _on_block(grid):
        return jnp.max(a)
    return jax.lax.pmax(jnp.max(owned(grid, a)), grid.device_axis)


def _mean(grid: Grid | None, psi):
    """ψ's mean over the cells (a block's owned cells of every device)."""
    if not _on_block(grid):
        return psi.mean()
    own = owned(grid, psi)
    return jax.lax.psum(jnp.sum(own), grid.device_axis) / (own.size * jax.lax.axis_size(grid.device_axis))


def _refreshed(grid: Grid | None, psi, width: int | None = None, left: bool = True, right: bool = True):
    """ψ with a block's ``width`` (default all G) ghost columns on the ``left`` and ``right``
    copied from the neighbours (a whole grid's as it is)."""
    return refreshed(grid, psi, width or grid.ghosts, left, right) if _on_block(grid) else psi


def _sor(k, b, psi0, omega, tol, max_iter, grid: Grid | None = None):
    """Four-colour SOR on A ψ = b until max|b − Aψ| ≤ tol or ``max_iter`` sweeps (on a block
    of columns distributed: module docstring)."""
    inv_diag = 1.0 / _diagonal(k)
    colours = _colours(b.shape[0], b.shape[1], b.dtype, grid)

    # a block's ghost column next to its owned ones each side, i = kw − 1 and (k + 1)w: on
    # slabs of even w the right one is even and the left odd; of odd w both of one parity
    odd = _on_block(grid) and (grid.nx - 2 * grid.ghosts) % 2 == 1

    def sweep(psi):
        for parity, half in enumerate((colours[:2], colours[2:])):  # i even, then i odd
            for c in half:
                psi = psi + (omega * c) * inv_diag * (b - apply(k, psi))
            # the ghost columns this half updated, which the next reads
            psi = _refreshed(grid, psi, 1, left=odd or parity == 1, right=odd or parity == 0)
        return psi

    def cond(c):
        return (c[1] > tol) & (c[2] < max_iter)

    def body(c):
        psi = sweep(c[0])
        return psi, _largest(grid, jnp.abs(b - apply(k, psi))), c[2] + 1

    start = (psi0, _largest(grid, jnp.abs(b - apply(k, psi0))), jnp.asarray(0, jnp.int32))
    psi, _, it = jax.lax.while_loop(cond, body, start)
    psi = _refreshed(grid, psi)  # all the block's ghosts: U = Ũ + K Dᵀψ reads them
    return psi - _mean(grid, psi), it


class AbstractProjectionSolver(eqx.Module):
    """A solver of A ψ = b (``A = D K Dᵀ``): a new one is a subclass with ``solve`` and one
    ``register_solver`` line; ``solver=NAME`` then reaches it. One that runs on a device's
    block of columns (``jaxpic.slabs``) takes the block's ``grid`` too."""

    @abc.abstractmethod
    def solve(self, k, b, psi0, *, tol: float, max_iter: int, omega):
        """``(ψ with zero mean, iterations)``, differentiated implicitly."""


class SOR(AbstractProjectionSolver):
    """The paper's four-colour SOR (needs an even nx), differentiated by
    ``lax.custom_linear_solve``; distributed on a block of columns (``grid``, module docstring)."""

    def solve(self, k, b, psi0, *, tol, max_iter, omega, grid: Grid | None = None):
        matvec = lambda p: apply(k, _refreshed(grid, p))  # noqa: E731

        def sor_solve(_, rhs):
            return _sor(k, rhs, psi0, omega, tol, max_iter, grid)

        return jax.lax.custom_linear_solve(matvec, b, sor_solve, symmetric=True, has_aux=True)


class CG(AbstractProjectionSolver):
    """lineax conjugate gradients, preconditioned by the row-mean inverse (module docstring)."""

    def solve(self, k, b, psi0, *, tol, max_iter, omega):
        matvec = lambda p: apply(k, p)  # noqa: E731
        structure = jax.ShapeDtypeStruct(b.shape, b.dtype)
        op = lx.FunctionLinearOperator(matvec, structure, tags=lx.positive_semidefinite_tag)
        pre = lx.FunctionLinearOperator(_mean_density_inverse(jax.lax.stop_gradient(k)),
                                        structure, tags=lx.positive_semidefinite_tag)
        sol = lx.linear_solve(op, b, lx.CG(rtol=0.0, atol=tol, max_steps=max_iter),
                              options={"preconditioner": pre, "y0": jax.lax.stop_gradient(psi0)},
                              throw=False)
        return sol.value - sol.value.mean(), sol.stats["num_steps"].astype(jnp.int32)


SOLVERS: dict[str, AbstractProjectionSolver] = {}


def register_solver(name: str, solver: AbstractProjectionSolver) -> AbstractProjectionSolver:
    """Make ``solver`` reachable by ``name`` (``solver=NAME``)."""
    SOLVERS[name] = solver
    return solver


register_solver("sor", SOR())
register_solver("cg", CG())


def solve(method: str, k, b, psi0, *, tol: float, max_iter: int, omega=1.0, grid: Grid | None = None):
    """ψ with A ψ = b (``A = D K Dᵀ``), warm-started from ``psi0``.

    Args:
        method: a registered solver's name (``"sor"`` or ``"cg"``).
        k: coefficients ``[2, nx, ny + 1]`` (``coefficients(rho)``).
        b: right-hand side ``[nx, ny]`` (zero mean).
        psi0: initial guess ``[nx, ny]``.
        tol: stop when max|b − Aψ| ≤ tol (the divergence of the projected U).
        max_iter: iteration cap (SOR sweeps, or CG steps).
        omega: SOR over-relaxation (0, 2); ignored by CG.
        grid: a device's block of columns (``Grid.ghosts`` > 0, ``jaxpic.slabs``): k, b and ψ
            are the block's, the solve distributed over ``grid.device_axis`` (SOR only);
            ``None`` or a whole grid: one device's solve.

    Returns:
        (ψ ``[nx, ny]`` with zero mean, max|b − Aψ|, iterations); on a block ψ of the block,
        its ghost columns the neighbours', and the max over every device's owned cells.
    """
    if method not in SOLVERS:
        raise ValueError(f"solver must be one of {', '.join(SOLVERS)}; got {method!r}.")
    if not _on_block(grid):
        psi, it = SOLVERS[method].solve(k, b, psi0, tol=tol, max_iter=max_iter, omega=omega)
        return psi, jnp.max(jnp.abs(b - apply(k, psi))), it
    if not isinstance(SOLVERS[method], SOR):
        raise ValueError(f"on a device's block of columns (jaxpic.slabs) the projection runs with "
                         f"solver='sor', distributed; got solver={method!r}.")
    psi, it = SOLVERS[method].solve(k, b, psi0, tol=tol, max_iter=max_iter, omega=omega, grid=grid)
    return psi, _largest(grid, jnp.abs(b - apply(k, psi))), it
