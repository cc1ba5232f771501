r"""Sharp interface between two uniform incompressible layers (Chandrasekhar 1961, ch. X).

Two layers of depths ``h1`` (below) and ``h2`` (above) with surface tension ``σ``,

``γ² = [g k (ρ2 − ρ1) − σ k³] / (ρ1 coth k h1 + ρ2 coth k h2)``.

Infinite depths give Chandrasekhar's ``γ² = A g k − σ k³/(ρ1 + ρ2)`` with the Atwood number
``A = (ρ2 − ρ1)/(ρ2 + ρ1)``; for the paper (A = 0.608, k = 2π/64, g = 0.05) that is the
"classical value" 0.054 the paper quotes (:data:`~jaxpic.theory.PAPER_CLASSICAL`).
``γ² < 0`` is an interfacial wave (see :mod:`jaxpic.theory.waves`).
"""

from __future__ import annotations

import math

import numpy as np

from ._checks import _check_k, _check_scalar, _coth, _scalar_or_array
from .paper import PAPER_LX


def wavenumber(m, Lx: float = PAPER_LX):
    """Wavenumber ``k = 2π m / Lx`` of the m-th x-harmonic of a box of period ``Lx``.

    Args:
        m: mode number(s), > 0 (scalar or array).
        Lx: periodic length, cells (> 0).

    Returns:
        k in 1/cells (float, or array shaped like ``m``).
    """
    Lx = _check_scalar("Lx", Lx, lo=0.0)
    m_arr = np.asarray(m, dtype=float)
    if not np.all(np.isfinite(m_arr)) or np.any(m_arr <= 0):
        raise ValueError(f"m (mode number) must be > 0 (got {m!r})")
    return _scalar_or_array(2.0 * np.pi * m_arr / Lx)


def atwood(rho1: float, rho2: float) -> float:
    """Atwood number ``A = (ρ2 − ρ1)/(ρ2 + ρ1)``; positive when the heavy fluid is on top.

    Args:
        rho1: density of the lower fluid, particles/cell (> 0).
        rho2: density of the upper fluid, particles/cell (> 0).

    Returns:
        A, dimensionless, in (−1, 1).  The paper's 3 and 12.3 give 0.608.
    """
    rho1 = _check_scalar("rho1", rho1, lo=0.0)
    rho2 = _check_scalar("rho2", rho2, lo=0.0)
    return (rho2 - rho1) / (rho2 + rho1)


def _check_sharp_args(g, rho1, rho2, h1, h2, sigma):
    g = _check_scalar("g", g, lo=0.0, lo_open=False)
    rho1 = _check_scalar("rho1", rho1, lo=0.0)
    rho2 = _check_scalar("rho2", rho2, lo=0.0)
    h1 = _check_scalar("h1", h1, lo=0.0, allow_inf=True)
    h2 = _check_scalar("h2", h2, lo=0.0, allow_inf=True)
    sigma = _check_scalar("sigma", sigma, lo=0.0, lo_open=False)
    return g, rho1, rho2, h1, h2, sigma


def sharp_gamma2(k, g: float, rho1: float, rho2: float, h1: float = math.inf,
                 h2: float = math.inf, sigma: float = 0.0):
    """Signed ``γ²`` of a sharp interface between two uniform incompressible layers.

    ``γ² = [g k (ρ2 − ρ1) − σ k³] / (ρ1 coth k h1 + ρ2 coth k h2)``

    (Chandrasekhar 1961, ch. X; rigid walls at depth ``h1`` below and ``h2`` above
    the interface, ``w = 0`` there; ``coth → 1`` for infinite depth).  ``γ² > 0``: growth at
    rate ``γ``; ``γ² < 0``: an interfacial gravity–capillary wave of angular frequency
    ``sqrt(−γ²)``.

    Surface tension here is that of a mathematically sharp interface.  For a diffuse interface
    of thickness ``d`` it is the thin-interface limit ``k d ≪ 1``: in the CSF model the diffuse
    result is ``γ²_diffuse(σ) = γ²_diffuse(0) (1 − k²/k_c²)``, so the relative error of this
    formula at any ``σ`` equals the thickness error at ``σ = 0`` (12.5 % in γ for the
    paper's m = 1, k d = 0.39, and larger at higher m; use :func:`diffuse_incompressible` with
    ``sigma`` for the exact value), while the cut-off ``k_c`` is exact for any thickness.

    Args:
        k: wavenumber, 1/cells (> 0; scalar or array).
        g: gravitational acceleration, c_s²/Δ (>= 0), pointing −y.
        rho1: density of the lower fluid, particles/cell (> 0).
        rho2: density of the upper fluid, particles/cell (> 0).
        h1: depth of the lower layer (interface to bottom wall), cells (> 0 or inf).
        h2: depth of the upper layer (interface to top wall), cells (> 0 or inf).
        sigma: surface tension, (particles/cell)·c_s²·Δ (>= 0).

    Returns:
        γ² in (c_s/Δ)², float or array shaped like ``k``.
    """
    k = _check_k(k)
    g, rho1, rho2, h1, h2, sigma = _check_sharp_args(g, rho1, rho2, h1, h2, sigma)
    num = g * k * (rho2 - rho1) - sigma * k**3
    den = rho1 * _coth(k * h1) + rho2 * _coth(k * h2)
    return _scalar_or_array(num / den)


def sharp(k, g: float, rho1: float, rho2: float, h1: float = math.inf, h2: float = math.inf,
          sigma: float = 0.0):
    """Growth rate ``γ = sqrt(max(γ², 0))`` of a sharp interface (see :func:`sharp_gamma2`).

    Zero for a stable wavenumber (use :func:`sharp_gamma2` for the signed ``γ²``, or
    :func:`capillary_frequency`).  For the paper's m = 1 (ρ1 = 3, ρ2 = 12.3, g = 0.05,
    k = 2π/64, infinite depth) it is ``sqrt(A g k) = 0.0546``; with the walls at 32 cells from
    the interface, 0.0545.  The sharp σ result is only the thin-interface limit (k d ≪ 1): see
    :func:`sharp_gamma2`.

    Args:
        k: wavenumber, 1/cells (> 0; scalar or array).
        g: gravitational acceleration, c_s²/Δ (>= 0).
        rho1: lower density, particles/cell (> 0).
        rho2: upper density, particles/cell (> 0).
        h1: lower depth, cells (> 0 or inf).
        h2: upper depth, cells (> 0 or inf).
        sigma: surface tension (>= 0).

    Returns:
        γ in c_s/Δ (>= 0), float or array shaped like ``k``.
    """
    g2 = sharp_gamma2(k, g, rho1, rho2, h1, h2, sigma)
    return _scalar_or_array(np.sqrt(np.maximum(g2, 0.0)))


def cutoff_wavenumber(g: float, rho1: float, rho2: float, sigma: float) -> float:
    """Surface-tension cut-off ``k_c = sqrt(g (ρ2 − ρ1)/σ)``: ``γ² = 0`` there, stable above.

    Independent of the depths (the numerator of :func:`sharp_gamma2` vanishes) and, in the CSF
    model, of the interface thickness (see the module docstring, item 4).

    Args:
        g: gravity, c_s²/Δ (> 0).
        rho1: lower density (> 0); must be < rho2.
        rho2: upper density (> 0).
        sigma: surface tension (> 0).

    Returns:
        k_c in 1/cells.
    """
    g = _check_scalar("g", g, lo=0.0)
    rho1 = _check_scalar("rho1", rho1, lo=0.0)
    rho2 = _check_scalar("rho2", rho2, lo=0.0)
    sigma = _check_scalar("sigma", sigma, lo=0.0)
    if rho2 <= rho1:
        raise ValueError(
            f"cutoff_wavenumber needs rho2 > rho1 (heavy fluid on top); got rho1={rho1:g}, "
            f"rho2={rho2:g}: every wavenumber is stable")
    return math.sqrt(g * (rho2 - rho1) / sigma)


def fastest_growing_wavenumber(g: float, rho1: float, rho2: float, sigma: float,
                               h1: float = math.inf, h2: float = math.inf) -> float:
    """Wavenumber of the largest sharp-interface growth rate with surface tension.

    Infinite depths: ``k_max = sqrt(g (ρ2 − ρ1)/(3σ)) = k_c/√3`` (Chandrasekhar 1961, ch. X).  With a
    finite depth the maximum of :func:`sharp_gamma2` over ``(0, k_c)`` is found numerically
    (bounded Brent, relative accuracy ~1e-10).  Without tension there is no maximum (γ grows
    with k), hence ``sigma > 0`` is required.

    Args:
        g: gravity (> 0).
        rho1: lower density (> 0), < rho2.
        rho2: upper density (> 0).
        sigma: surface tension (> 0).
        h1: lower depth, cells (> 0 or inf).
        h2: upper depth, cells (> 0 or inf).

    Returns:
        k_max in 1/cells.
    """
    kc = cutoff_wavenumber(g, rho1, rho2, sigma)
    h1 = _check_scalar("h1", h1, lo=0.0, allow_inf=True)
    h2 = _check_scalar("h2", h2, lo=0.0, allow_inf=True)
    if math.isinf(h1) and math.isinf(h2):
        return kc / math.sqrt(3.0)

    import scipy.optimize  # half a second of start-up: only where it is used

    def neg(k):
        return -sharp_gamma2(k, g, rho1, rho2, h1, h2, sigma)

    res = scipy.optimize.minimize_scalar(neg, bounds=(1e-9 * kc, kc), method="bounded",
                                         options={"xatol": 1e-12 * kc, "maxiter": 500})
    return float(res.x)
