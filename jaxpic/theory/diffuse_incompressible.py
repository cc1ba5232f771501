r"""Continuous density, incompressible, between rigid walls (Chandrasekhar 1961, ch. X).

The vertical velocity amplitude ``w(y)`` obeys

``d/dy(ρ dw/dy) − k² ρ w = −(g k²/γ²) (dρ/dy) w``,   ``w(0) = w(Ly) = 0``,

i.e. the symmetric generalised eigenproblem ``g k² ρ' w = γ² (k² ρ w − (ρ w')')`` whose
right-hand operator is positive definite.  The growth rate falls below the sharp value as the
interface thickens (12.5 % for the paper's m = 1) and, at short wavelengths, tends to
``sqrt(g · max ρ'/ρ)`` (:func:`short_wave_limit`) instead of growing without bound.

Surface tension in the continuum-surface-force form of Brackbill, Kothe & Zemach (1992), the
paper's eqs. 21–23, ``F = σ κ ∇ρ/[ρ]``, linearised about a flat interface (curvature zero):
``κ = −k² ξ_y`` on each level set and the force is ``−σ k² ξ_y ρ'/[ρ] ŷ``, exactly a reduction
of ``g`` in the buoyancy term to ``g − σ k²/[ρ]``.  Hence, for any interface thickness,
``γ²(σ) = γ²(0) (1 − k²/k_c²)`` with the *sharp* cut-off ``k_c = sqrt(g[ρ]/σ)``.

Numerics: second-order finite differences on ``n`` uniform intervals of ``[0, Ly]``, the few
largest ``γ²`` by sparse shift-invert Lanczos (``scipy.sparse.linalg.eigsh``) shifted just
above a rigorous bound of the spectrum.  The density gradient enters cell-integrated,
``ρ'(y_j) h → ρ(y_j + h/2) − ρ(y_j − h/2)``, so the total density jump is exact on any grid and
a very thin (even a step) profile still gives the sharp-interface answer.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ._checks import _check_n, _check_scalar
from .paper import DEFAULT_N, PAPER_LY
from .profiles import _eval_rho


def short_wave_limit(g: float, profile, Ly: float = PAPER_LY, n: int = DEFAULT_N) -> float:
    """Short-wavelength limit ``sqrt(g · max ρ'/ρ)`` of the incompressible diffuse growth rate.

    It bounds :func:`diffuse_incompressible` from above at every ``k`` (Rayleigh quotient) and
    is approached as ``k → ∞``; 0.092 for the paper's profile (ρ'/ρ peaks below the centre).  ``ρ'/ρ`` is taken as the
    cell-integrated gradient on ``n`` intervals, as in the solvers.

    Args:
        g: gravity (> 0).
        profile: callable ρ(y) or :class:`TanhProfile`.
        Ly: box height, cells (> 0).
        n: grid intervals (>= 16).

    Returns:
        growth rate in c_s/Δ.
    """
    g = _check_scalar("g", g, lo=0.0)
    Ly = _check_scalar("Ly", Ly, lo=0.0)
    n = _check_n(n)
    h = Ly / n
    y = np.linspace(0.0, Ly, 2 * n + 1)
    r = _eval_rho(profile, y)
    dr = (r[3::2] - r[1:-2:2]) / h      # nodes 1..n-1
    return math.sqrt(g * max(float(np.max(dr / r[2:-1:2])), 0.0))


# ----------------------------------------------------------------------------------------------
# 2. Continuous profile, incompressible
# ----------------------------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True, eq=False)
class IncompressibleMode:
    """Fundamental interface mode of the incompressible diffuse problem.

    Attributes:
        k: wavenumber, 1/cells.
        gamma2: signed γ², (c_s/Δ)² (negative: oscillation at ``sqrt(−gamma2)``).
        gamma: growth rate ``sqrt(max(gamma2, 0))``, c_s/Δ.
        mu: the eigenvalue at unit drive, ``gamma2 = (g − σk²/[ρ]) · mu``, 1/cells.
        y: grid nodes ``[n+1]``, cells.
        xi_y: vertical displacement (∝ w) at the nodes ``[n+1]``, zero at the walls,
            normalised to max |xi_y| = 1 and positive there (no interior sign change).
    """

    k: float
    gamma2: float
    gamma: float
    mu: float
    y: np.ndarray
    xi_y: np.ndarray


def diffuse_incompressible_mode(k: float, g: float, profile, Ly: float = PAPER_LY, *,
                                n: int = DEFAULT_N, sigma: float = 0.0) -> IncompressibleMode:
    """Fundamental RT mode of a continuous, monotone density profile between rigid walls.

    Solves Chandrasekhar's (1961, ch. X) eigenproblem

    ``(g − σ k²/[ρ]) k² ρ' w = γ² (k² ρ w − (ρ w')')``,  ``w(0) = w(Ly) = 0``,

    where ``[ρ] = ρ(Ly) − ρ(0)`` and the σ term is the linearised CSF surface tension (module
    docstring, item 4).  The right-hand operator is positive definite and the left-hand one has
    the sign of ``ρ'``, so for a monotone profile the eigenvalue ``μ`` at unit drive of the
    nodeless ground state is the largest in magnitude; ``γ² = (g − σk²/[ρ]) μ`` (growth if
    positive, the fundamental interfacial wave if negative).

    Discretisation: ``w`` at the nodes ``y_j = j Ly/n``; ``(ρ w')'`` by the conservative
    three-point stencil with ``ρ`` at the midpoints; ``ρ' h`` cell-integrated; second order.
    Solved by shift-invert Lanczos just above the bound ``|μ| ≤ max |ρ'|/ρ``.

    Args:
        k: wavenumber, 1/cells (> 0).
        g: gravity, c_s²/Δ (>= 0), pointing −y.
        profile: callable ρ(y) (particles/cell, > 0, monotone on [0, Ly]) or
            :class:`TanhProfile`.
        Ly: height between the walls, cells (> 0).
        n: number of grid intervals (>= 16); the default converges the paper's m = 1 rate to
            ~1e-7 relative (second order).
        sigma: CSF surface tension (>= 0).

    Returns:
        :class:`IncompressibleMode`.

    Raises:
        ValueError: bad input, a non-monotone profile, or a profile without density contrast.
    """
    if np.ndim(k) != 0:
        raise ValueError("k must be a scalar here (loop over wavenumbers)")
    k = _check_scalar("k", k, lo=0.0)
    g = _check_scalar("g", g, lo=0.0, lo_open=False)
    Ly = _check_scalar("Ly", Ly, lo=0.0)
    n = _check_n(n)
    sigma = _check_scalar("sigma", sigma, lo=0.0, lo_open=False)

    h = Ly / n
    yh = np.linspace(0.0, Ly, 2 * n + 1)       # nodes and midpoints
    r = _eval_rho(profile, yh)
    r_node = r[0::2]                           # [n+1]
    r_mid = r[1::2]                            # [n]
    jump = float(r[-1] - r[0])
    dr = np.diff(r_mid)                        # ρ' h at interior nodes, [n-1]
    if np.all(dr == 0.0):
        raise ValueError("profile has no density gradient on [0, Ly]: nothing to be unstable")
    if not (np.all(dr >= 0.0) or np.all(dr <= 0.0)):
        raise ValueError("profile must be monotone on [0, Ly] for diffuse_incompressible "
                         "(its fundamental mode is then well defined); use "
                         "diffuse_compressible for a general profile")
    sign = 1.0 if dr.sum() > 0 else -1.0

    import scipy.sparse as sp  # part of a second of start-up: only where a theory is solved
    import scipy.sparse.linalg as spla

    # B = k² ρ h (diagonal) + (ρ w')' stencil / h, on interior nodes 1..n-1.
    diag_b = k * k * r_node[1:-1] * h + (r_mid[:-1] + r_mid[1:]) / h
    off_b = -r_mid[1:-1] / h
    B = sp.diags([off_b, diag_b, off_b], [-1, 0, 1], format="csc")
    a = k * k * dr
    A = sp.diags(a, 0, format="csc")
    bound = float(np.max(np.abs(dr) / (h * r_node[1:-1])))
    shift = sign * bound * (1.0 + 1e-3)
    y_in = yh[2:-1:2]                          # interior nodes
    y_c = y_in[np.argmax(np.abs(dr))]
    v0 = np.exp(-k * np.abs(y_in - y_c)) * np.sin(np.pi * y_in / Ly)
    vals, vecs = spla.eigsh(A, k=1, M=B, sigma=shift, which="LM", v0=v0, tol=1e-13)
    mu = float(vals[0])
    w = np.zeros(n + 1)
    w[1:-1] = vecs[:, 0]
    w /= w[np.argmax(np.abs(w))]
    g_eff = g - (sigma * k * k / jump if sigma > 0 else 0.0)
    gamma2 = g_eff * mu
    return IncompressibleMode(k=k, gamma2=gamma2, gamma=math.sqrt(max(gamma2, 0.0)), mu=mu,
                              y=yh[0::2].copy(), xi_y=w)


def diffuse_incompressible(k: float, g: float, profile, Ly: float = PAPER_LY, *,
                           n: int = DEFAULT_N, sigma: float = 0.0) -> float:
    """Growth rate ``γ = sqrt(max(γ², 0))`` of :func:`diffuse_incompressible_mode`.

    For the paper (m = 1, tanh thickness 4, walls at 0 and 64): 0.0477, 12.5 % below the
    sharp interface with the same walls (0.0545); m = 4: 0.0719, 34 % below.

    Args:
        k: wavenumber, 1/cells (> 0).
        g: gravity (>= 0).
        profile: callable ρ(y) or :class:`TanhProfile` (monotone).
        Ly: wall separation, cells (> 0).
        n: grid intervals (>= 16).
        sigma: CSF surface tension (>= 0).

    Returns:
        γ in c_s/Δ.
    """
    return diffuse_incompressible_mode(k, g, profile, Ly, n=n, sigma=sigma).gamma
