r"""Exact linear theory of the Rayleigh–Taylor (RT) instability for jaxpic's scenes.

This module is the yardstick the simulations are judged against.  It is plain NumPy/SciPy
(no JAX): every function returns ordinary floats or arrays in milliseconds to about a second.

Geometry and units
------------------
Two dimensions, ``x`` periodic with period ``Lx``, rigid walls at ``y = 0`` and ``y = Ly``,
gravity ``-g ŷ`` with ``g > 0``, the heavy fluid (density ``rho2``) on top of the light one
(``rho1``).  Units are the simulator's (Cable, Tajima & Umegaki 1992, §III): lengths in grid
cells Δ, densities in particles per cell, velocities in the sound speed ``c_s`` at the mean
density, times in Δ/c_s.  A perturbation ``∝ exp(i k x + γ t)`` has wavenumber
``k = 2π m / Lx`` (:func:`wavenumber`); ``γ² > 0`` is growth at rate ``γ``, ``γ² < 0`` is an
oscillation at angular frequency ``ω = sqrt(-γ²)``.  Throughout, functions named ``*_gamma2``
return the signed ``γ²`` and the others return the growth rate ``γ = sqrt(max(γ², 0))`` (zero
for a stable mode, never NaN).

The four levels of theory
-------------------------
1. **Sharp interface** (Chandrasekhar 1961, *Hydrodynamic and Hydromagnetic Stability*,
   ch. X): two uniform incompressible layers of depths ``h1`` (below) and ``h2``
   (above) with surface tension ``σ``,

   ``γ² = [g k (ρ2 − ρ1) − σ k³] / (ρ1 coth k h1 + ρ2 coth k h2)``.

   Infinite depths give Chandrasekhar's ``γ² = A g k − σ k³/(ρ1 + ρ2)`` with the Atwood number
   ``A = (ρ2 − ρ1)/(ρ2 + ρ1)``; for the paper (A = 0.608, k = 2π/64, g = 0.05) that is the
   "classical value" 0.054 the paper quotes (:data:`PAPER_CLASSICAL`).
   See :func:`sharp`, :func:`sharp_gamma2`, :func:`cutoff_wavenumber`,
   :func:`fastest_growing_wavenumber`, :func:`capillary_frequency`.

2. **Continuous density, incompressible** (Chandrasekhar ch. X): the vertical
   velocity amplitude ``w(y)`` obeys

   ``d/dy(ρ dw/dy) − k² ρ w = −(g k²/γ²) (dρ/dy) w``,   ``w(0) = w(Ly) = 0``,

   i.e. the symmetric generalised eigenproblem ``g k² ρ' w = γ² (k² ρ w − (ρ w')')`` whose
   right-hand operator is positive definite.  The growth rate falls below the sharp value as the
   interface thickens (12.5 % for the paper's m = 1) and, at short wavelengths, tends to
   ``sqrt(g · max ρ'/ρ)`` (:func:`short_wave_limit`) instead of growing without bound.
   See :func:`diffuse_incompressible`, :func:`diffuse_incompressible_mode`.

3. **Continuous density, compressible, with a frozen-in B_z** — the simulator's own physics and
   the real target.  Both fluids obey one adiabatic law ``p = p0 (ρ/ρ0)^γgas``, so gas pressure
   alone cannot carry the heavy fluid; the magnetic pressure ``pm = B_z²/8π`` does
   (:func:`magnetohydrostatic_equilibrium`): ``d/dy (p + pm) = −ρ g``.  With the flow in the
   plane and ``B = B_z ẑ``, ``B_z/ρ`` is carried by the fluid, so ``B_z`` is a second pressure
   with adiabatic index 2 and the fast speed is ``c² = (γgas p + B_z²/4π)/ρ``.  The linear
   modes follow from an energy principle (derived in :func:`diffuse_compressible`).  Besides the
   interface mode, each *uniform* layer is unstable on its own: it is uniform in density but
   stratified in total pressure, i.e. super-adiabatic, with Brunt–Väisälä frequency
   ``N² = −(g ρ'/ρ + g²/c²) = −g²/c²``, so it convects at rates up to ``g/c`` at short wavelengths
   (:func:`bulk_growth_bound`).  A weak field (low ``pm_top``, the one free constant of the
   balance) lets this bulk growth rival the interface mode; a strong one raises ``c``.
   The same super-adiabatic drive lifts the interface mode itself 1–3 % above the
   incompressible rate for the paper's m = 1…4 (see :func:`paper_table`).
   See :func:`diffuse_compressible` and its result :class:`RTModes`.

4. **Surface tension on a diffuse interface** in the continuum-surface-force (CSF) form of
   Brackbill, Kothe & Zemach (1992), the paper's eqs. 21–23, ``F = σ κ ∇ρ/[ρ]``.  Linearised
   about a flat interface (curvature zero), ``κ = −k² ξ_y`` on each level set and the force is
   ``−σ k² ξ_y ρ'/[ρ] ŷ``: exactly a reduction of ``g`` in the buoyancy term to
   ``g − σ k²/[ρ]``.  Hence, for any interface thickness, the CSF growth rate obeys
   ``γ²(σ) = γ²(0) (1 − k²/k_c²)`` with the *sharp* cut-off ``k_c = sqrt(g[ρ]/σ)``: the diffuse
   interface changes the growth below cut-off by the same factor as without tension, and it
   does not move the cut-off.  Every diffuse solver here takes ``sigma``.

Numerics
--------
Items 2 and 3 are discretised with second-order finite differences on ``n`` uniform intervals
of ``[0, Ly]`` and solved for the few largest ``γ²`` by sparse shift-invert Lanczos
(``scipy.sparse.linalg.eigsh``), shifted just above a rigorous upper bound of the spectrum.
The density gradient enters cell-integrated, ``ρ'(y_j) h → ρ(y_j + h/2) − ρ(y_j − h/2)``, so
the total density jump is exact on any grid and a very thin (even a step) profile still gives
the sharp-interface answer.  Only ``ρ(y)`` is needed, as a callable; :class:`TanhProfile` is the
paper's profile.  At the default resolution two grids agree to better than 1e-5 relative.

References
----------
* S. Chandrasekhar, *Hydrodynamic and Hydromagnetic Stability* (Oxford, 1961), ch. X
  (the Rayleigh–Taylor instability: the perturbation equations of a continuously stratified
  incompressible fluid, two uniform fluids with and without surface tension, and rigid
  boundaries through ``w = 0``).  Section numbers are not quoted here, to avoid misquoting.
* J. U. Brackbill, D. B. Kothe & C. Zemach, *J. Comput. Phys.* 100, 335 (1992) — CSF.
* S. Cable, T. Tajima & K. Umegaki (1992) — the paper this project implements
  (``/work/shared/paper``); its measured m = 1 rate is :data:`PAPER_MEASURED`.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Iterable, Sequence
from typing import NamedTuple

import numpy as np
import scipy.optimize
import scipy.sparse as sp
import scipy.sparse.linalg as spla

__all__ = [
    "PAPER_MEASURED",
    "PAPER_CLASSICAL",
    "PAPER_RHO1",
    "PAPER_RHO2",
    "PAPER_Y_INT",
    "PAPER_Y_SIZE",
    "PAPER_LX",
    "PAPER_LY",
    "PAPER_G",
    "DEFAULT_GAMMA",
    "DEFAULT_PM_TOP",
    "DEFAULT_N",
    "wavenumber",
    "atwood",
    "sharp_gamma2",
    "sharp",
    "cutoff_wavenumber",
    "fastest_growing_wavenumber",
    "capillary_frequency",
    "TanhProfile",
    "paper_profile",
    "short_wave_limit",
    "IncompressibleMode",
    "diffuse_incompressible_mode",
    "diffuse_incompressible",
    "Equilibrium",
    "magnetohydrostatic_equilibrium",
    "BulkBound",
    "bulk_growth_bound",
    "RTModes",
    "diffuse_compressible",
    "TableRow",
    "paper_table",
    "format_table",
    "main",
]

# ----------------------------------------------------------------------------------------------
# The paper's numbers (Cable, Tajima & Umegaki 1992, §III)
# ----------------------------------------------------------------------------------------------

PAPER_MEASURED = 0.033
"""The paper's measured m = 1 growth rate, from √KE, in units of c_s/Δ."""
PAPER_CLASSICAL = 0.054
"""The paper's "classical value": sqrt(A g k) for the sharp interface, infinite depth, m = 1."""
PAPER_RHO1 = 3.0
"""Density of the light (lower) fluid, particles per cell."""
PAPER_RHO2 = 12.3
"""Density of the heavy (upper) fluid, particles per cell."""
PAPER_Y_INT = 32.0
"""Centre of the interface, cells."""
PAPER_Y_SIZE = 4.0
"""Thickness parameter of the tanh interface, cells."""
PAPER_LX = 64.0
"""Periodic length in x, cells."""
PAPER_LY = 64.0
"""Height between the walls, cells."""
PAPER_G = 0.05
"""Gravitational acceleration (pointing −y), c_s²/Δ."""

DEFAULT_GAMMA = 5.0 / 3.0
"""Default adiabatic index of the gas (the paper does not give one)."""
DEFAULT_PM_TOP = 24.0
"""Default magnetic pressure B_z²/8π at the top wall (units ρ̄ c_s² with c_s = 1 at ρ̄), the
same default as the Rayleigh–Taylor scene's.

About the weight of the whole column (g ∫ρ dy = 24.5). With the paper's profile (γgas = 5/3)
the fast speed then lies in 2.30–6.24 c_s, and bulk convection grows at most at
max g/c = 0.022 (its k → ∞ bound; 0.015 at m = 1), against 0.048 for the m = 1 interface mode
(see :func:`paper_table`). pm_top = 0 lets the bulk reach 0.043, close to the interface rate;
pm_top = 10 gives 0.029 with c in 1.73–5.44."""
DEFAULT_N = 2000
"""Default number of grid intervals on [0, Ly] for the diffuse solvers."""

_MIN_N = 16

# ----------------------------------------------------------------------------------------------
# Input checking
# ----------------------------------------------------------------------------------------------


def _check_scalar(name: str, value, *, lo: float | None = None, lo_open: bool = True,
                  allow_inf: bool = False) -> float:
    """Return ``value`` as a float, or raise a ValueError naming ``name`` and the range."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a real number (got {value!r})") from None
    if math.isnan(v) or (math.isinf(v) and not allow_inf):
        raise ValueError(f"{name} must be finite (got {v})")
    if lo is not None:
        bad = v <= lo if lo_open else v < lo
        if bad:
            rng = f"> {lo:g}" if lo_open else f">= {lo:g}"
            extra = " or inf" if allow_inf else ""
            raise ValueError(f"{name} must be {rng}{extra} (got {v:g})")
    return v


def _check_k(k):
    """k may be a scalar or an array; every entry finite and > 0."""
    arr = np.asarray(k, dtype=float)
    if arr.size == 0:
        raise ValueError("k must not be empty")
    if not np.all(np.isfinite(arr)) or np.any(arr <= 0):
        raise ValueError(f"k (wavenumber, 1/cells) must be finite and > 0 (got {k!r})")
    return arr


def _check_n(n) -> int:
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)):
        raise ValueError(f"n (number of grid intervals) must be an integer (got {n!r})")
    if n < _MIN_N:
        raise ValueError(f"n (number of grid intervals) must be >= {_MIN_N} (got {n})")
    return int(n)


def _scalar_or_array(x):
    x = np.asarray(x, dtype=float)
    return float(x) if x.ndim == 0 else x


def _coth(x):
    # coth(inf) = 1 exactly: tanh(inf) = 1.
    return 1.0 / np.tanh(x)


# ----------------------------------------------------------------------------------------------
# 1. Sharp interface
# ----------------------------------------------------------------------------------------------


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

    def neg(k):
        return -sharp_gamma2(k, g, rho1, rho2, h1, h2, sigma)

    res = scipy.optimize.minimize_scalar(neg, bounds=(1e-9 * kc, kc), method="bounded",
                                         options={"xatol": 1e-12 * kc, "maxiter": 500})
    return float(res.x)


def capillary_frequency(k, sigma: float, rho1: float, rho2: float, h1: float = math.inf,
                        h2: float = math.inf):
    """Angular frequency of a capillary wave on a sharp interface without gravity.

    ``ω² = σ k³ / (ρ1 coth k h1 + ρ2 coth k h2)``; infinite depth gives ``σ k³/(ρ1 + ρ2)``,
    the CSF test of Brackbill, Kothe & Zemach (1992).  Equal to ``sqrt(−sharp_gamma2)`` at
    ``g = 0``.

    Args:
        k: wavenumber, 1/cells (> 0; scalar or array).
        sigma: surface tension (>= 0).
        rho1: lower density (> 0).
        rho2: upper density (> 0).
        h1: lower depth, cells (> 0 or inf).
        h2: upper depth, cells (> 0 or inf).

    Returns:
        ω in c_s/Δ (float or array shaped like ``k``).
    """
    g2 = sharp_gamma2(k, 0.0, rho1, rho2, h1, h2, sigma)
    return _scalar_or_array(np.sqrt(-np.asarray(g2)))


# ----------------------------------------------------------------------------------------------
# Density profiles
# ----------------------------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class TanhProfile:
    """The paper's density profile (Cable, Tajima & Umegaki 1992, §III):

    ``ρ(y) = (ρ1 + ρ2)/2 + (ρ2 − ρ1)/2 · tanh((y − y_int)/y_size)``.

    Any callable ``rho(y) -> array`` with positive values may be used in its place by the
    diffuse solvers; they use only ``rho``.  ``drho`` is the exact derivative, for callers that
    need it (e.g. shooting checks, the scene's quiet start).

    Attributes:
        rho1: density far below the interface, particles/cell (> 0).
        rho2: density far above, particles/cell (> 0).
        y_int: interface centre, cells.
        y_size: thickness parameter, cells (> 0); ``ρ'`` peaks at ``(ρ2−ρ1)/(2 y_size)``.
    """

    rho1: float = PAPER_RHO1
    rho2: float = PAPER_RHO2
    y_int: float = PAPER_Y_INT
    y_size: float = PAPER_Y_SIZE

    def __post_init__(self):
        for name in ("rho1", "rho2", "y_size"):
            object.__setattr__(self, name, _check_scalar(name, getattr(self, name), lo=0.0))
        object.__setattr__(self, "y_int", _check_scalar("y_int", self.y_int))

    def rho(self, y):
        """Density at height ``y`` (cells), particles/cell."""
        y = np.asarray(y, dtype=float)
        return 0.5 * (self.rho1 + self.rho2) + 0.5 * (self.rho2 - self.rho1) * np.tanh(
            (y - self.y_int) / self.y_size)

    def drho(self, y):
        """``dρ/dy`` at height ``y``, particles/cell²."""
        y = np.asarray(y, dtype=float)
        s = 1.0 / np.cosh((y - self.y_int) / self.y_size)
        return 0.5 * (self.rho2 - self.rho1) / self.y_size * s * s

    def __call__(self, y):
        return self.rho(y)


def paper_profile() -> TanhProfile:
    """The paper's profile: ρ1 = 3, ρ2 = 12.3, y_int = 32, y_size = 4 (box 64 × 64)."""
    return TanhProfile(PAPER_RHO1, PAPER_RHO2, PAPER_Y_INT, PAPER_Y_SIZE)


def _rho_fn(profile) -> Callable:
    if hasattr(profile, "rho") and callable(profile.rho):
        return profile.rho
    if callable(profile):
        return profile
    raise ValueError(
        f"profile must be a callable rho(y) or an object with a .rho(y) method, such as "
        f"TanhProfile (got {profile!r})")


def _eval_rho(profile, y: np.ndarray, name: str = "profile") -> np.ndarray:
    rho = np.asarray(_rho_fn(profile)(y), dtype=float)
    if rho.shape != y.shape:
        rho = np.broadcast_to(rho, y.shape).astype(float)
    if not np.all(np.isfinite(rho)) or np.any(rho <= 0):
        bad = y[~(np.isfinite(rho) & (rho > 0))][0]
        raise ValueError(f"{name} density must be finite and > 0 on [0, Ly]; "
                         f"rho({bad:g}) = {float(np.asarray(_rho_fn(profile)(bad))):g}")
    return rho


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


# ----------------------------------------------------------------------------------------------
# 3. Compressible with B_z: equilibrium
# ----------------------------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True, eq=False)
class Equilibrium:
    """Magnetohydrostatic equilibrium ``d/dy (p + B_z²/8π) = −ρ g`` on the nodes ``y``.

    All arrays have shape ``[n+1]`` (nodes ``y_j = j Ly/n``, walls included).  Units: density
    particles/cell, pressures ρ̄ c_s² (c_s = 1 at the mean density ρ0 with the default p0),
    speeds c_s, B_z Gaussian (``pm = B_z²/8π``).

    Attributes:
        y: heights, cells.
        rho: density ρ(y).
        p: gas pressure ``p0 (ρ/ρ0)^gamma``.
        pm: magnetic pressure ``B_z²/8π`` (>= 0).
        P: total pressure ``p + pm``; ``P(Ly) = p(Ly) + pm_top``.
        Bz: ``sqrt(8π pm)``.
        c: fast (magnetosonic) speed ``sqrt((gamma p + B_z²/4π)/ρ)``.
        c_sound: ``sqrt(gamma p/ρ)``.
        v_alfven: ``B_z/sqrt(4πρ) = sqrt(2 pm/ρ)``.
        g, gamma, rho0, p0, pm_top, Ly: the scalars it was built from.
    """

    y: np.ndarray
    rho: np.ndarray
    p: np.ndarray
    pm: np.ndarray
    P: np.ndarray
    Bz: np.ndarray
    c: np.ndarray
    c_sound: np.ndarray
    v_alfven: np.ndarray
    g: float
    gamma: float
    rho0: float
    p0: float
    pm_top: float
    Ly: float


def _equilibrium_fine(profile, g, Ly, n_fine, pm_top, gamma, rho0, p0):
    """Equilibrium on the nodes of ``n_fine`` intervals; ∫ρ by 3-point Gauss per interval."""
    hf = Ly / n_fine
    y = np.linspace(0.0, Ly, n_fine + 1)
    rho = _eval_rho(profile, y)
    mid = 0.5 * (y[:-1] + y[1:])
    x = math.sqrt(0.6) * 0.5 * hf
    seg = hf / 18.0 * (5.0 * _eval_rho(profile, mid - x) + 8.0 * _eval_rho(profile, mid)
                       + 5.0 * _eval_rho(profile, mid + x))    # ∫ρ over each interval
    if rho0 is None:
        rho0 = float(seg.sum() / Ly)
    rho0 = _check_scalar("rho0", rho0, lo=0.0)
    if p0 is None:
        p0 = rho0 / gamma
    p0 = _check_scalar("p0", p0, lo=0.0)
    above = np.concatenate([np.cumsum(seg[::-1])[::-1], [0.0]])   # ∫_y^Ly ρ dy'
    p = p0 * (rho / rho0) ** gamma
    P = p[-1] + pm_top + g * above
    pm = P - p
    tol = 1e-12 * max(float(np.max(np.abs(P))), 1.0)
    if np.any(pm < -tol):
        j = int(np.argmin(pm))
        need = pm_top - float(pm[j])
        raise ValueError(
            f"no magnetohydrostatic equilibrium: the magnetic pressure B_z²/8π would be "
            f"{float(pm[j]):.4g} < 0 at y = {float(y[j]):.4g}; pm_top must be >= {need:.4g} "
            f"for this profile (got pm_top={pm_top:g})")
    pm = np.maximum(pm, 0.0)
    rc2 = gamma * p + 2.0 * pm
    return dict(y=y, rho=rho, p=p, pm=pm, P=P, rc2=rc2, rho0=rho0, p0=p0)


def magnetohydrostatic_equilibrium(profile=None, g: float = PAPER_G, Ly: float = PAPER_LY, *,
                                   n: int = 128, pm_top: float = DEFAULT_PM_TOP,
                                   gamma: float = DEFAULT_GAMMA, rho0: float | None = None,
                                   p0: float | None = None) -> Equilibrium:
    """Gas + magnetic pressure balance that holds the heavy fluid up (the scene's start).

    * gas: ``p(y) = p0 (ρ/ρ0)^gamma`` with, by default, ``ρ0`` = the mean of ρ over [0, Ly]
      (7.65 for the paper) and ``p0 = ρ0/gamma`` so the sound speed at ρ0 is 1;
    * total pressure ``P = p + B_z²/8π`` with ``dP/dy = −ρ g`` and the one free constant
      ``pm_top = B_z(Ly)²/8π``:  ``P(y) = p(ρ(Ly)) + pm_top + g ∫_y^Ly ρ dy'``;
    * ``pm = P − p`` must be >= 0 everywhere (else ValueError with the ``pm_top`` needed).
      For a heavy-on-top profile pm rises monotonically downward, so any ``pm_top >= 0`` works.

    The mass integral is by 3-point Gauss–Legendre quadrature per interval (sixth order; ≤ 1e-10
    relative per interval for the paper's profile at n = 128).  For values at the cell
    centres of an ``N``-cell grid call with ``n = 2 N`` and take ``[1::2]``.

    Args:
        profile: callable ρ(y) or :class:`TanhProfile` (particles/cell, > 0); default
            :func:`paper_profile`.
        g: gravity, c_s²/Δ (>= 0), pointing −y.
        Ly: wall separation, cells (> 0).
        n: number of intervals (>= 16); the nodes are ``j Ly/n``, j = 0…n.
        pm_top: magnetic pressure at the top wall (>= 0), ρ̄ c_s².
        gamma: adiabatic index of the gas (>= 1; 1 is isothermal).
        rho0: reference density of the adiabatic law (> 0); default the mean density.
        p0: pressure at ρ0 (> 0); default ``rho0/gamma``.

    Returns:
        :class:`Equilibrium` with arrays of shape ``[n+1]``.
    """
    g = _check_scalar("g", g, lo=0.0, lo_open=False)
    Ly = _check_scalar("Ly", Ly, lo=0.0)
    n = _check_n(n)
    pm_top = _check_scalar("pm_top", pm_top, lo=0.0, lo_open=False)
    gamma = _check_scalar("gamma", gamma, lo=1.0, lo_open=False)
    if profile is None:
        profile = paper_profile()
    e = _equilibrium_fine(profile, g, Ly, n, pm_top, gamma, rho0, p0)
    rho, p, pm, rc2 = e["rho"], e["p"], e["pm"], e["rc2"]
    return Equilibrium(y=e["y"], rho=rho, p=p, pm=pm, P=e["P"], Bz=np.sqrt(8.0 * np.pi * pm),
                       c=np.sqrt(rc2 / rho), c_sound=np.sqrt(gamma * p / rho),
                       v_alfven=np.sqrt(2.0 * pm / rho), g=g, gamma=gamma, rho0=e["rho0"],
                       p0=e["p0"], pm_top=pm_top, Ly=Ly)


class BulkBound(NamedTuple):
    """Upper bounds ``max g/c`` of the bulk (convective) growth rate in each layer, c_s/Δ."""

    lower: float
    upper: float


def bulk_growth_bound(eq: Equilibrium, y_split: float | None = None) -> BulkBound:
    """Largest convective growth rate ``g/c`` a uniform-density layer can reach (k → ∞).

    A uniform layer stratified only in total pressure has ``N² = −g²/c²`` (module docstring,
    item 3), so its modes grow at most at ``max g/c`` over the layer (Rayleigh quotient),
    approached only at short wavelengths: at finite k the walls and the interface lower it
    (for the paper's upper layer at m = 1 to about half; see :attr:`RTModes.bulk_gamma`).

    Args:
        eq: an :class:`Equilibrium`.
        y_split: height separating the two layers, cells; default where |ρ'| peaks.

    Returns:
        :class:`BulkBound` ``(lower, upper)``; ``max(bound)`` is the global one.
    """
    y, rho = eq.y, eq.rho
    if y_split is None:
        y_split = float(y[np.argmax(np.abs(np.gradient(rho, y)))])
    y_split = _check_scalar("y_split", y_split)
    gc = eq.g / eq.c
    lo, up = y <= y_split, y >= y_split
    return BulkBound(lower=float(gc[lo].max()) if lo.any() else 0.0,
                     upper=float(gc[up].max()) if up.any() else 0.0)


# ----------------------------------------------------------------------------------------------
# 3. Compressible with B_z: eigenmodes
# ----------------------------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True, eq=False)
class RTModes:
    """The fastest-growing compressible modes at one wavenumber (:func:`diffuse_compressible`).

    Per-mode arrays have shape ``[n_modes]``, sorted by decreasing ``gamma2``.

    Attributes:
        k: wavenumber, 1/cells.
        gamma2: signed γ² of each mode found, (c_s/Δ)².
        gamma: ``sqrt(max(gamma2, 0))``, c_s/Δ.
        nodes: interior sign changes of ξ_y (0 for a nodeless mode).
        interface_fraction: share of the buoyancy drive that comes from the density gradient,
            ``∫ g_eff ρ' ξ_y² / ∫ (g_eff ρ' + ρ g²/c²) ξ_y²`` — near 1 for modes of the
            interface, small for convection of the uniform layers.
        centroid: kinetic-energy-weighted mean height ``∫ y ρ|ξ|² / ∫ ρ|ξ|²``, cells.
        kind: per mode ``"interface"`` (the one below), ``"overtone"`` (another unstable mode
            with ``interface_fraction >= 0.5``: a higher internal mode of the diffuse
            interface, with nodes), ``"bulk"`` (unstable, ``interface_fraction < 0.5``:
            mostly layer convection) or ``"stable"``.
        interface_index: index of the interface mode: the unstable mode of largest
            ``interface_fraction`` (normally the nodeless ground state, index 0).
        interface_gamma: growth rate of the interface mode, c_s/Δ — the simulation's target.
        interface_gamma2: its γ².
        max_other_gamma: the largest growth rate of any other mode found at this k (the
            interface mode's nearest competitor in the seeded harmonic), 0.0 if none.
        bulk_gamma: the few largest growth rates of bulk convection on its own: the same
            equilibrium and operator with the density gradient's buoyancy term removed
            (``g_eff ρ' → 0``), so that only the total-pressure stratification of the layers
            (``N² = −g²/c²``) drives; descending.  It tends to ``max g/c`` of the layer with the
            lower fast speed as ``k → ∞`` and to 0 as ``c → ∞``.
        max_bulk_gamma: ``bulk_gamma[0]``.
        bulk_bound: :class:`BulkBound` ``max g/c`` per layer (the k → ∞ bound).
        y: nodes ``[n+1]``, cells.
        xi_y: interface mode's ξ_y at the nodes ``[n+1]``, max |ξ_y| = 1 and positive there.
        y_mid: midpoints ``[n]``, cells.
        xi_x: interface mode's ``X`` at the midpoints ``[n]``, where ``ξ_x = i X``: for
            ``ξ_y(y) cos(kx)`` the horizontal displacement is ``−X(y) sin(kx)``.
        xi_y_all: ξ_y of every mode found ``[n_modes, n+1]`` (same normalisation).
        equilibrium: the :class:`Equilibrium` on the nodes.
    """

    k: float
    gamma2: np.ndarray
    gamma: np.ndarray
    nodes: np.ndarray
    interface_fraction: np.ndarray
    centroid: np.ndarray
    kind: tuple[str, ...]
    interface_index: int
    interface_gamma: float
    interface_gamma2: float
    max_other_gamma: float
    bulk_gamma: np.ndarray
    max_bulk_gamma: float
    bulk_bound: BulkBound
    y: np.ndarray
    xi_y: np.ndarray
    y_mid: np.ndarray
    xi_x: np.ndarray
    xi_y_all: np.ndarray
    equilibrium: Equilibrium


def _sign_changes(v: np.ndarray) -> int:
    big = v[np.abs(v) > 1e-6 * np.max(np.abs(v))]
    return int(np.count_nonzero(np.diff(np.sign(big)) != 0))


def _compressible_operator(k, g, h, rho_n, rho_m, c2_n, rc2_m, drive_n):
    """Scaled symmetric matrix ``M^{-1/2} (−W) M^{-1/2}`` and the diagonal mass ``M``.

    Unknowns interleaved, ``u = [X_0, ξ_1, X_1, ξ_2, …, ξ_{n−1}, X_{n−1}]`` (N = 2n − 1):
    ``W = ½ Σ_m h ρc²_m E_m² − ½ Σ_j drive_j ξ_j²`` with
    ``E_m = (ξ_{m+1} − ξ_m)/h − k X_m − g (ξ_m + ξ_{m+1})/(2 c²_m)`` (ξ_0 = ξ_n = 0).
    """
    n = rho_m.size
    N = 2 * n - 1
    c2_m = rc2_m / rho_m
    m = np.arange(n)
    lo = m >= 1                       # ξ_m is an unknown
    hi = m <= n - 2                   # ξ_{m+1} is an unknown
    rows = np.concatenate([m, m[lo], m[hi]])
    cols = np.concatenate([2 * m, 2 * m[lo] - 1, 2 * m[hi] + 1])
    vals = np.concatenate([np.full(n, -k), -1.0 / h - g / (2.0 * c2_m[lo]),
                           1.0 / h - g / (2.0 * c2_m[hi])])
    E = sp.csr_matrix((vals, (rows, cols)), shape=(n, N))
    S = np.zeros(N)
    S[1::2] = drive_n
    mass = np.empty(N)
    mass[0::2] = h * rho_m
    mass[1::2] = h * rho_n[1:-1]
    A = sp.diags(S) - E.T @ sp.diags(h * rc2_m) @ E
    s = sp.diags(1.0 / np.sqrt(mass))
    At = (s @ A @ s).tocsc()
    return 0.5 * (At + At.T), mass


def _top_eigenpairs(At, mass, bound, n_modes, v0):
    """The ``n_modes`` largest eigenvalues (desc.) of ``At``, all below ``bound``, and u = M^{-½}v."""
    shift = bound + 1e-3 * abs(bound)
    vals, vecs = spla.eigsh(At, k=n_modes, sigma=shift, which="LM", v0=v0 * np.sqrt(mass),
                            tol=1e-12)
    order = np.argsort(vals)[::-1]
    return vals[order], vecs[:, order] / np.sqrt(mass)[:, None]


def diffuse_compressible(k: float, g: float = PAPER_G, profile=None, Ly: float = PAPER_LY, *,
                         pm_top: float = DEFAULT_PM_TOP, gamma: float = DEFAULT_GAMMA,
                         rho0: float | None = None, p0: float | None = None,
                         n: int = DEFAULT_N, n_modes: int = 6, n_bulk: int = 3,
                         sigma: float = 0.0) -> RTModes:
    """RT modes of the compressible, magnetically supported equilibrium (the simulator's).

    **Model.**  Equilibrium from :func:`magnetohydrostatic_equilibrium`.  Displacement
    ``ξ(y) e^{ikx+γt}`` in the plane, ``B_z`` frozen in (``B_z/ρ`` conserved, so ``B_z²/8π``
    behaves as a pressure with index 2), gas adiabatic.  With ``∇·ξ = ξ_y' + i k ξ_x`` and
    ``ρc² = γgas p + B_z²/4π``:

    ``δP = −ξ_y P' − ρc² ∇·ξ``,  ``δρ = −ξ_y ρ' − ρ ∇·ξ``,  ``ρ γ² ξ = −∇δP − g δρ ŷ``.

    **Energy principle.**  Put ``ξ_x = i X`` (X real) and ``D = ξ_y' − k X`` (= ∇·ξ).  Then
    ``ρ γ² ξ = −δW/δξ`` with

    ``W = ½∫ [ρc² (D − g ξ_y/c²)² − (g ρ' + ρ g²/c²) ξ_y²] dy``
    ``  = ½∫ [ρc² D² − 2 ρ g D ξ_y − g ρ' ξ_y²] dy``

    (varying X gives ``ργ²X = k ρc² D − k ρ g ξ_y = −k δP``; varying ξ_y, after one
    integration by parts with ``ξ_y = 0`` at the walls, gives ``ργ²ξ_y = (ρc²D)' − ρgξ_y' +
    ρgD``, which is the y-momentum equation once ``P' = −ρg`` is used), and the kinetic norm
    is ``K = ½∫ ρ (X² + ξ_y²) dy``.  So the γ² are the eigenvalues of the symmetric
    generalised problem ``−W = γ² K``.  The first form shows ``γ² ≤ max_y (g ρ'/ρ + g²/c²)``,
    the local Brunt–Väisälä bound, and that a uniform layer has ``N² = −g²/c²``.  As
    ``c → ∞``, ``D → 0`` and this becomes the incompressible problem of
    :func:`diffuse_incompressible_mode`.  Surface tension ``sigma`` adds
    ``½∫ σ k² (ρ'/[ρ]) ξ_y² dy`` to W, i.e. ``g → g_eff = g − σk²/[ρ]`` in the ρ' term only
    (the surface energy of the displaced material layers; equal to linearised CSF in the
    incompressible limit, different from it only by compressive terms).  The tests check the
    eigenvalues against a direct shooting solution of the momentum equations (1e-8).

    **Numerics.**  Staggered grid: ξ_y at the nodes (zero at the walls), X and D at the
    midpoints, ξ_y averaged to the midpoints in ``D − g ξ_y/c²``, ``ρ'`` cell-integrated;
    the mass matrix is diagonal and the stiffness pentadiagonal in the interleaved ordering.
    The ``n_modes`` largest γ² come from shift-invert Lanczos shifted just above the discrete
    Brunt–Väisälä bound, so the negative, acoustic end of the spectrum (~ −c²/h²) is never
    touched.  Second order; at the default n = 2000 the paper's fundamental is converged to
    ~1e-8 relative, and a call (both solves) takes ~50 ms.

    **Which mode is the interface mode.**  Bulk convection and the modes of the interface form
    one spectrum and may hybridise; node counting does not separate them (the top convective
    mode of a layer is nodeless too).  The interface mode is the unstable mode whose buoyancy
    drive comes most from the density gradient: the largest ``interface_fraction`` (see
    :class:`RTModes`).  If that is below 0.5 while every computed mode is unstable,
    ``n_modes`` is doubled (up to 48) and the search repeated.  A value near 0.5 means the
    interface mode is hybridised with a bulk mode of similar γ, and its rate is only
    meaningful as the pair's.  Bulk convection is also solved for on its own
    (``bulk_gamma``), with the interface's buoyancy removed.

    Args:
        k: wavenumber, 1/cells (> 0).
        g: gravity, c_s²/Δ (> 0), pointing −y.
        profile: callable ρ(y) or :class:`TanhProfile`; default :func:`paper_profile`.
        Ly: wall separation, cells (> 0).
        pm_top: magnetic pressure ``B_z²/8π`` at the top wall (>= 0).
        gamma: adiabatic index of the gas (>= 1; 1 is isothermal).
        rho0: reference density of the adiabatic law; default the mean density.
        p0: pressure at ρ0; default ``rho0/gamma`` (sound speed 1 at ρ0).
        n: grid intervals (>= 16).
        n_modes: number of largest-γ² modes of the full problem to compute (1 … 64).
        n_bulk: number of bulk-convection growth rates to compute (0 … 64; 0 skips that
            solve and reports ``max_bulk_gamma = nan``).  They are computed on ``n // 4``
            intervals (when that is >= 64), which converges them to ~1e-6.
        sigma: surface tension (>= 0), material-layer CSF form.

    Returns:
        :class:`RTModes`.

    Raises:
        ValueError: bad input, or no equilibrium with ``pm >= 0`` (see
            :func:`magnetohydrostatic_equilibrium`).
    """
    k = _check_scalar("k", k, lo=0.0)
    g = _check_scalar("g", g, lo=0.0)
    if profile is None:
        profile = paper_profile()
    Ly = _check_scalar("Ly", Ly, lo=0.0)
    pm_top = _check_scalar("pm_top", pm_top, lo=0.0, lo_open=False)
    gamma = _check_scalar("gamma", gamma, lo=1.0, lo_open=False)
    n = _check_n(n)
    for name, val, lo_ in (("n_modes", n_modes, 1), ("n_bulk", n_bulk, 0)):
        if isinstance(val, bool) or not isinstance(val, (int, np.integer)) \
                or not lo_ <= val <= 64:
            raise ValueError(f"{name} must be an integer in [{lo_}, 64] (got {val!r})")
    N = 2 * n - 1
    n_modes = int(min(n_modes, N - 2))
    sigma = _check_scalar("sigma", sigma, lo=0.0, lo_open=False)

    # Equilibrium on the half grid: even indices are the nodes, odd ones the midpoints.
    e = _equilibrium_fine(profile, g, Ly, 2 * n, pm_top, gamma, rho0, p0)
    h = Ly / n
    rho_n, rho_m = e["rho"][0::2], e["rho"][1::2]          # [n+1], [n]
    rc2_n, rc2_m = e["rc2"][0::2], e["rc2"][1::2]
    c2_n = rc2_n / rho_n
    jump = float(rho_n[-1] - rho_n[0])
    g_eff = g
    if sigma > 0:
        if jump == 0.0:
            raise ValueError("sigma > 0 needs a density jump rho(Ly) != rho(0)")
        g_eff = g - sigma * k * k / jump
    drh = np.diff(rho_m)                                   # ρ' h at interior nodes, [n-1]
    w_grad = g_eff * drh                                   # drive from the density gradient
    w_bulk = h * rho_n[1:-1] * g * g / c2_n[1:-1]          # drive from the stratification

    yn = np.arange(1, n) * h                               # interior nodes
    y_mid = (np.arange(n) + 0.5) * h
    y_c = float(yn[np.argmax(np.abs(drh))])
    v0 = np.full(N, 0.1)
    v0[1::2] += np.exp(-k * np.abs(yn - y_c)) * np.sin(np.pi * yn / Ly)

    At, mass = _compressible_operator(k, g, h, rho_n, rho_m, c2_n, rc2_m, w_grad + w_bulk)
    bound = float(np.max((w_grad + w_bulk) / mass[1::2]))
    while True:
        lam, u = _top_eigenpairs(At, mass, bound, n_modes, v0)
        xi = np.zeros((n_modes, n + 1))
        xi[:, 1:-1] = u[1::2].T
        X = u[0::2].T
        norm = xi[np.arange(n_modes), np.argmax(np.abs(xi), axis=1)]
        xi /= norm[:, None]
        X = X / norm[:, None]
        xi2 = xi[:, 1:-1] ** 2
        num, den = xi2 @ w_grad, xi2 @ (w_grad + w_bulk)
        frac = num / np.where(den != 0.0, den, 1.0)
        unstable = lam > 0
        cand = np.where(unstable, frac, -np.inf)
        if np.max(cand) >= 0.5 or not np.all(unstable) or n_modes >= min(48, N - 2):
            break
        n_modes = min(2 * n_modes, 48, N - 2)

    ke = xi2 @ (h * rho_n[1:-1]) + (X ** 2) @ (h * rho_m)
    cen = (xi2 @ (h * rho_n[1:-1] * yn) + (X ** 2) @ (h * rho_m * y_mid)) / ke
    nodes = np.array([_sign_changes(xi[i, 1:-1]) for i in range(n_modes)])
    i_int = int(np.argmax(cand)) if np.any(unstable) else 0
    kind = tuple("interface" if i == i_int else "stable" if not unstable[i]
                 else "overtone" if frac[i] >= 0.5 else "bulk" for i in range(n_modes))
    gam = np.sqrt(np.maximum(lam, 0.0))
    others = [gam[i] for i in range(n_modes) if i != i_int and unstable[i]]

    if n_bulk > 0:
        # Bulk convection varies on the layer scale, not the interface's: a 4× coarser grid
        # (>= 64 intervals) converges it to ~1e-6 at a quarter of the cost.
        nb = n // 4 if n // 4 >= 64 else n
        eb = e if nb == n else _equilibrium_fine(profile, g, Ly, 2 * nb, pm_top, gamma,
                                                 e["rho0"], e["p0"])
        hb = Ly / nb
        rb_n, rb_m = eb["rho"][0::2], eb["rho"][1::2]
        c2b_n = eb["rc2"][0::2] / rb_n
        wb = hb * rb_n[1:-1] * g * g / c2b_n[1:-1]
        Ab, mass_b = _compressible_operator(k, g, hb, rb_n, rb_m, c2b_n, eb["rc2"][1::2], wb)
        Nb = 2 * nb - 1
        lam_b, _ = _top_eigenpairs(Ab, mass_b, float(np.max(wb / mass_b[1::2])),
                                   min(n_bulk, Nb - 2),
                                   np.sin(np.pi * np.linspace(0, 1, Nb + 2)[1:-1]) + 0.1)
        bulk = np.sqrt(np.maximum(lam_b, 0.0))
        max_bulk = float(bulk[0])
    else:
        bulk, max_bulk = np.zeros(0), math.nan

    p_n, pm_n = e["p"][0::2], e["pm"][0::2]
    eq = Equilibrium(y=e["y"][0::2], rho=rho_n, p=p_n, pm=pm_n, P=e["P"][0::2],
                     Bz=np.sqrt(8.0 * np.pi * pm_n), c=np.sqrt(c2_n),
                     c_sound=np.sqrt(gamma * p_n / rho_n), v_alfven=np.sqrt(2.0 * pm_n / rho_n),
                     g=g, gamma=gamma, rho0=e["rho0"], p0=e["p0"], pm_top=pm_top, Ly=Ly)
    return RTModes(k=k, gamma2=lam, gamma=gam, nodes=nodes, interface_fraction=frac,
                   centroid=cen, kind=kind, interface_index=i_int,
                   interface_gamma=float(gam[i_int]), interface_gamma2=float(lam[i_int]),
                   max_other_gamma=float(max(others)) if others else 0.0, bulk_gamma=bulk,
                   max_bulk_gamma=max_bulk, bulk_bound=bulk_growth_bound(eq, y_c), y=eq.y,
                   xi_y=xi[i_int].copy(), y_mid=y_mid, xi_x=X[i_int].copy(), xi_y_all=xi,
                   equilibrium=eq)


# ----------------------------------------------------------------------------------------------
# 5. The paper's table
# ----------------------------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class TableRow:
    """One wavenumber of :func:`paper_table`; rates in c_s/Δ, k in 1/cells.

    Attributes:
        m: mode number; ``k = 2π m/Lx``.
        k: wavenumber.
        sharp: sharp interface, infinite depth, ``sqrt(A g k)``.
        sharp_walls: sharp interface, walls at ``y_int`` below and ``Ly − y_int`` above.
        diffuse_incompressible: tanh profile, incompressible, walls.
        diffuse_compressible: tanh profile, compressible with B_z: the interface mode.
        interface_fraction: the interface mode's share of drive from ρ' (near 1: clean).
        max_other: fastest other compressible mode at this k (overtone or bulk).
        max_bulk: largest growth rate of bulk convection alone at this k
            (:attr:`RTModes.max_bulk_gamma`).
        bulk_bound: ``max g/c`` over the whole box (bulk convection at k → ∞).
    """

    m: int
    k: float
    sharp: float
    sharp_walls: float
    diffuse_incompressible: float
    diffuse_compressible: float
    interface_fraction: float
    max_other: float
    max_bulk: float
    bulk_bound: float


def paper_table(modes: Iterable[int] = (1, 2, 3, 4), pm_top: float = DEFAULT_PM_TOP,
                gamma: float = DEFAULT_GAMMA, *, n: int = DEFAULT_N,
                profile: TanhProfile | None = None, g: float = PAPER_G, Lx: float = PAPER_LX,
                Ly: float = PAPER_LY) -> list[TableRow]:
    """Growth rates of the paper's RT run, from the classical estimate to the exact target.

    Compare the m = 1 entries with :data:`PAPER_MEASURED` (0.033) and :data:`PAPER_CLASSICAL`
    (0.054).

    Args:
        modes: mode numbers m (> 0).
        pm_top: magnetic pressure at the top wall (>= 0).
        gamma: adiabatic index of the gas (>= 1; 1 is isothermal).
        n: grid intervals for the diffuse solvers.
        profile: the density profile; default :func:`paper_profile`.
        g: gravity.
        Lx: periodic length, cells.
        Ly: wall separation, cells.

    Returns:
        one :class:`TableRow` per mode.
    """
    prof = paper_profile() if profile is None else profile
    rows = []
    for m in modes:
        k = wavenumber(m, Lx)
        modes_c = diffuse_compressible(k, g, prof, Ly, pm_top=pm_top, gamma=gamma, n=n)
        rows.append(TableRow(
            m=int(m), k=k,
            sharp=sharp(k, g, prof.rho1, prof.rho2),
            sharp_walls=sharp(k, g, prof.rho1, prof.rho2, prof.y_int, Ly - prof.y_int),
            diffuse_incompressible=diffuse_incompressible(k, g, prof, Ly, n=n),
            diffuse_compressible=modes_c.interface_gamma,
            interface_fraction=float(modes_c.interface_fraction[modes_c.interface_index]),
            max_other=modes_c.max_other_gamma,
            max_bulk=modes_c.max_bulk_gamma,
            bulk_bound=max(modes_c.bulk_bound)))
    return rows


def format_table(rows: Sequence[TableRow]) -> str:
    """The rows of :func:`paper_table` as a fixed-width text table."""
    head = (f"{'m':>2} {'k':>7} {'sharp':>7} {'walls':>7} {'incomp':>7} {'compr':>7} "
            f"{'frac':>5} {'next':>7} {'bulk':>7} {'g/c max':>7}")
    lines = [head, "-" * len(head)]
    for r in rows:
        lines.append(f"{r.m:>2} {r.k:7.4f} {r.sharp:7.4f} {r.sharp_walls:7.4f} "
                     f"{r.diffuse_incompressible:7.4f} {r.diffuse_compressible:7.4f} "
                     f"{r.interface_fraction:5.2f} {r.max_other:7.4f} {r.max_bulk:7.4f} "
                     f"{r.bulk_bound:7.4f}")
    return "\n".join(lines)


def main(pm_tops: Sequence[float] = (0.0, 5.0, 10.0, 25.0, 50.0),
         gamma: float = DEFAULT_GAMMA) -> None:
    """Print :func:`paper_table` for several ``pm_top`` with the fast-speed range of each."""
    prof = paper_profile()
    print(f"Paper: measured {PAPER_MEASURED}, classical {PAPER_CLASSICAL} (m = 1); "
          f"gamma_gas = {gamma:.4g}, short-wave limit sqrt(g max rho'/rho) = "
          f"{short_wave_limit(PAPER_G, prof):.4f}")
    print("Columns: sharp = sqrt(A g k); walls = sharp with walls; incomp = tanh profile, "
          "incompressible;\n  compr = tanh, compressible with B_z (interface mode); frac = its "
          "drive share from rho';\n  next = fastest other mode at this k; bulk = layer "
          "convection alone; g/c max = bulk bound (k -> inf).")
    for pm in pm_tops:
        eq = magnetohydrostatic_equilibrium(prof, PAPER_G, PAPER_LY, n=640, pm_top=pm,
                                            gamma=gamma)
        t0 = time.perf_counter()
        rows = paper_table(pm_top=pm, gamma=gamma)
        dt = time.perf_counter() - t0
        print(f"\npm_top = {pm:g}: fast speed c in [{eq.c.min():.3f}, {eq.c.max():.3f}], "
              f"pm in [{eq.pm.min():.2f}, {eq.pm.max():.2f}]  ({dt:.2f} s)")
        print(format_table(rows))


if __name__ == "__main__":
    main()
