r"""Magnetohydrostatic equilibrium of the compressible scene, and its bulk-convection bound.

Both fluids obey one adiabatic law ``p = p0 (ρ/ρ0)^γgas``, so gas pressure alone cannot carry
the heavy fluid; the magnetic pressure ``pm = B_z²/8π`` does: ``d/dy (p + pm) = −ρ g``.  With
the flow in the plane and ``B = B_z ẑ``, ``B_z/ρ`` is carried by the fluid, so ``B_z`` is a
second pressure with adiabatic index 2 and the fast speed is ``c² = (γgas p + B_z²/4π)/ρ``.
Each *uniform* layer is uniform in density but stratified in total pressure, i.e.
super-adiabatic, with Brunt–Väisälä frequency ``N² = −g²/c²``: it convects at rates up to
``g/c`` at short wavelengths (:func:`bulk_growth_bound`).
"""

from __future__ import annotations

import dataclasses
import math
from typing import NamedTuple

import numpy as np

from ._checks import _check_n, _check_scalar
from .paper import DEFAULT_GAMMA, DEFAULT_PM_TOP, PAPER_G, PAPER_LY
from .profiles import _eval_rho, paper_profile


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
