r"""Interfacial waves: the stable side of the Rayleigh–Taylor dispersion relation.

Where the light fluid lies on top (or, equivalently, gravity is reversed under the paper's
heavy-on-top profile) ``γ² < 0`` and the interface oscillates at ``ω = sqrt(−γ²)``.

* :func:`capillary_frequency`: a sharp interface with surface tension and no gravity,
  ``ω² = σ k³/(ρ1 coth k h1 + ρ2 coth k h2)``.
* :func:`interfacial_wave_frequency`: the fundamental interfacial gravity wave of a diffuse,
  stably stratified incompressible profile between walls (the eigenproblem of
  :mod:`jaxpic.theory.diffuse_incompressible` with ``γ² < 0``).  Reversing gravity flips the
  sign of the problem's left-hand side, so the wave frequency under reversed gravity equals the
  Rayleigh–Taylor growth rate of the same profile exactly (0.0477 for the paper's m = 1).
"""

from __future__ import annotations

import math

import numpy as np

from ._checks import _scalar_or_array
from .diffuse_incompressible import diffuse_incompressible_mode
from .paper import PAPER_LY
from .sharp import sharp_gamma2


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


def interfacial_wave_frequency(k: float, g: float, profile, Ly: float = PAPER_LY, *,
                               n: int = 2000, reversed_gravity: bool = False) -> float:
    """Angular frequency of the fundamental interfacial gravity wave of a diffuse profile.

    ``ω = sqrt(−γ²)`` of :func:`~jaxpic.theory.diffuse_incompressible_mode`, the nodeless
    (fastest) internal wave of a stably stratified incompressible fluid between rigid walls.

    Args:
        k: wavenumber, 1/cells (> 0).
        g: gravity, c_s²/Δ (>= 0).
        profile: callable ρ(y) or :class:`~jaxpic.theory.TanhProfile`, monotone.
        Ly: height between the walls, cells (> 0).
        n: grid intervals (>= 16).
        reversed_gravity: False: gravity points −y and the profile must decrease upward
            (light on top).  True: gravity points +y and the profile must increase upward
            (the paper's heavy-on-top profile turned stable by reversing g).

    Returns:
        ω in c_s/Δ.

    Raises:
        ValueError: if the profile is unstable (γ² > 0) in the gravity given.
    """
    mode = diffuse_incompressible_mode(k, g, profile, Ly, n=n)
    gamma2 = -mode.gamma2 if reversed_gravity else mode.gamma2
    if gamma2 > 0:
        raise ValueError(
            "interfacial_wave_frequency: the profile is unstable under this gravity "
            f"(gamma2 = {gamma2:.4g} > 0); light fluid must lie on top "
            f"(reversed_gravity={reversed_gravity})")
    return math.sqrt(-gamma2)
