r"""Linear theory of CSF surface tension: the Laplace drop, capillary waves between walls, RT with σ.

* **Laplace jump of a 2D drop**: p_in − p_out = σ/R (one principal curvature).
* **Capillary(-gravity) waves of a diffuse interface between walls**: the eigenproblem of
  ``jaxpic.theory.diffuse_incompressible_mode`` with σ. Linearised about a flat interface the
  CSF force σκ∇ρ/[ρ] is −σk² ξ_y ρ'/[ρ] ŷ, a change of gravity to g − σk²/[ρ] ([ρ] = ρ_top −
  ρ_bottom, signed) in the buoyancy term at any thickness. With μ the eigenvalue per unit
  gravity (γ² = g μ without tension; μ < 0 for light over heavy),

      γ²(σ) = (g − σk²/[ρ]) μ,    so a stable layer oscillates at ω² = (σk²/[ρ] − g) μ > 0,

  and heavy over light grows at γ²(σ) = γ²(0)(1 − k²/k_c²), k_c = (g[ρ]/σ)^{1/2}, the sharp
  cut-off for any thickness (``jaxpic.theory.cutoff_wavenumber``). The sharp-interface limit between walls is Chandrasekhar's
  ω² = (σk³ + g k (ρ1 − ρ2)) / (ρ1 coth k h1 + ρ2 coth k h2) (``theory.sharp_gamma2``).
* **RT with σ** of the compressible, magnetically held scene: ``theory.diffuse_compressible``
  with ``sigma`` (see ``rt_growth_rate``).
"""

from __future__ import annotations

import dataclasses
import math

from .diffuse_compressible import diffuse_compressible
from .diffuse_incompressible import diffuse_incompressible_mode
from .paper import DEFAULT_N
from .profiles import TanhProfile
from .sharp import sharp_gamma2


def laplace_jump(sigma: float, radius: float) -> float:
    """p_in − p_out = σ/R of a 2D drop of radius R (cells): (particles/cell) c_s²."""
    if not radius > 0:
        raise ValueError(f"radius must be > 0; got {radius!r}.")
    return sigma / radius


def critical_sigma(k: float, g: float, rho1: float, rho2: float) -> float:
    """The σ = g (ρ2 − ρ1)/k² at which RT mode k stops growing."""
    return g * (rho2 - rho1) / (k * k)


@dataclasses.dataclass(frozen=True)
class CapillaryWave:
    """One interfacial mode k of the tanh layer between walls, with σ.

    Attributes:
        k: wavenumber, 1/cells.
        gamma2: signed γ², (c_s/Δ)²; < 0 is a wave.
        frequency: ω = (−γ²)^{1/2} (0 if the mode grows), rad per unit time.
        growth_rate: γ = (γ²)^{1/2} (0 if it oscillates).
        mu: γ² per unit effective gravity, 1/cells (the diffuse-interface factor).
        frequency_sharp: ω of a sharp interface between the same walls (0 if it grows).
    """

    k: float
    gamma2: float
    frequency: float
    growth_rate: float
    mu: float
    frequency_sharp: float


def capillary_wave(k: float, sigma: float, rho1: float, rho2: float, y_int: float,
                   y_size: float, Ly: float, *, g: float = 0.0,
                   n: int = DEFAULT_N) -> CapillaryWave:
    """Capillary(-gravity) mode of ``TanhProfile(rho1, rho2, y_int, y_size)`` between walls at
    0 and ``Ly``, incompressible, with CSF tension σ and gravity g (along −y).

    Compressibility of the scenes' gas + B_z is left out: it shifts ω by (ω/ck)² ~ 1e-3 for the
    default capillary-wave scene.
    """
    prof = TanhProfile(rho1, rho2, y_int, y_size)
    mode = diffuse_incompressible_mode(k, g, prof, Ly, n=n, sigma=sigma)
    sharp = sharp_gamma2(k, g, rho1, rho2, y_int, Ly - y_int, sigma)
    g2 = mode.gamma2
    return CapillaryWave(k=k, gamma2=g2, frequency=math.sqrt(max(-g2, 0.0)),
                         growth_rate=math.sqrt(max(g2, 0.0)), mu=mode.mu,
                         frequency_sharp=math.sqrt(max(-sharp, 0.0)))


def rt_growth_rate(k: float, sigma: float, *, g: float, profile, Ly: float, **compressible) -> float:
    """Interface growth rate of the compressible, B_z-held RT scene with CSF tension σ
    (``theory.diffuse_compressible(..., sigma=sigma).interface_gamma``; 0 past the cut-off)."""
    modes = diffuse_compressible(k, g, profile, Ly, sigma=sigma, **compressible)
    return modes.interface_gamma if modes.interface_gamma2 > 0 else 0.0
