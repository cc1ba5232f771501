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
* **The same wave in the compressible, B_z-held layer** of the adiabatic scheme
  (``capillary_wave_compressible``): the energy principle of ``theory.diffuse_compressible``
  with σ, solved for the stable interface mode. For the default capillary-wave scene it is
  0.46 % below the incompressible ω ((ω/ck)² = 0.03 with c = 1.24 the fast speed of the heavy
  fluid); for an interfacial *gravity* wave of the same ω the layers' stratification makes it
  1.6 %.
* **RT with σ** of the compressible, magnetically held scene: ``theory.diffuse_compressible``
  with ``sigma`` (see ``rt_growth_rate``).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from .diffuse_compressible import _compressible_operator, diffuse_compressible
from .diffuse_incompressible import diffuse_incompressible_mode
from .equilibrium import _equilibrium_fine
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


@dataclasses.dataclass(frozen=True, eq=False)
class CapillaryWave:
    """One interfacial mode k of the tanh layer between walls, with σ.

    Attributes:
        k: wavenumber, 1/cells.
        gamma2: signed γ², (c_s/Δ)²; < 0 is a wave.
        frequency: ω = (−γ²)^{1/2} (0 if the mode grows), rad per unit time.
        growth_rate: γ = (γ²)^{1/2} (0 if it oscillates).
        mu: γ² per unit effective gravity, 1/cells (the diffuse-interface factor).
        frequency_sharp: ω of a sharp interface between the same walls (0 if it grows).
        y: nodes of the eigenproblem ``[n+1]``, cells.
        xi_y: the mode's vertical displacement at ``y`` ``[n+1]``, max |ξ_y| = 1 (nodeless).
    """

    k: float
    gamma2: float
    frequency: float
    growth_rate: float
    mu: float
    frequency_sharp: float
    y: np.ndarray
    xi_y: np.ndarray


def capillary_wave(k: float, sigma: float, rho1: float, rho2: float, y_int: float,
                   y_size: float, Ly: float, *, g: float = 0.0,
                   n: int = DEFAULT_N) -> CapillaryWave:
    """Capillary(-gravity) mode of ``TanhProfile(rho1, rho2, y_int, y_size)`` between walls at
    0 and ``Ly``, incompressible, with CSF tension σ and gravity g (along −y).

    Compressibility of the scenes' gas + B_z is left out: it lowers ω by 0.46 % for the default
    capillary-wave scene (``capillary_wave_compressible``).
    """
    prof = TanhProfile(rho1, rho2, y_int, y_size)
    mode = diffuse_incompressible_mode(k, g, prof, Ly, n=n, sigma=sigma)
    sharp = sharp_gamma2(k, g, rho1, rho2, y_int, Ly - y_int, sigma)
    g2 = mode.gamma2
    return CapillaryWave(k=k, gamma2=g2, frequency=math.sqrt(max(-g2, 0.0)),
                         growth_rate=math.sqrt(max(g2, 0.0)), mu=mode.mu,
                         frequency_sharp=math.sqrt(max(-sharp, 0.0)), y=mode.y, xi_y=mode.xi_y)


def capillary_wave_compressible(k: float, sigma: float, rho1: float, rho2: float, y_int: float,
                                y_size: float, Ly: float, *, pm_top: float, gamma: float,
                                rho0: float, p0: float, g: float = 0.0,
                                n: int = DEFAULT_N) -> float:
    """ω of the stable interface mode k of the compressible, B_z-held tanh layer between walls,
    with CSF tension σ and gravity g (along −y, >= 0): the adiabatic scheme's own physics.

    The equilibrium is that of the scene: p = p0 (ρ/ρ0)^γ and B_z²/8π = P − p with
    dP/dy = −ρg, its level set so that the least B_z²/8π anywhere is ``pm_top`` (as
    ``jaxpic.scenes.capillary_wave`` builds it). The modes are those of the energy principle of
    ``theory.diffuse_compressible`` with g → g − σk²/[ρ] in the ρ' term (``[ρ]`` = ρ2 − ρ1,
    signed); the interface mode is the eigenvalue −ω² next to the incompressible one (the
    internal modes of the layer lie below ω/2 and the acoustic ones above ck, far off).

    Returns:
        ω, rad per unit time (0 if the mode is not a wave).
    """
    inc = capillary_wave(k, sigma, rho1, rho2, y_int, y_size, Ly, g=g, n=n)
    if inc.frequency == 0.0:
        return 0.0
    prof = TanhProfile(rho1, rho2, y_int, y_size)
    big = 1e9  # any level first: the least B_z²/8π it leaves gives the one that leaves pm_top
    e = _equilibrium_fine(prof, g, Ly, 2 * n, big, gamma, rho0, p0)
    e = _equilibrium_fine(prof, g, Ly, 2 * n, big - float(e["pm"].min()) + pm_top, gamma, rho0, p0)
    h = Ly / n
    rho_n, rho_m = e["rho"][0::2], e["rho"][1::2]
    c2_n = e["rc2"][0::2] / rho_n
    g_eff = g - sigma * k * k / float(rho_n[-1] - rho_n[0])
    drive = g_eff * np.diff(rho_m) + h * rho_n[1:-1] * g * g / c2_n[1:-1]
    At, _ = _compressible_operator(k, g, h, rho_n, rho_m, c2_n, e["rc2"][1::2], drive)
    import scipy.sparse.linalg as spla  # part of a second of start-up: only where it is solved

    shift = -inc.frequency**2
    vals = spla.eigsh(At, k=1, sigma=shift, which="LM", return_eigenvectors=False, tol=1e-12)
    return math.sqrt(max(-float(vals[0]), 0.0))


def rt_growth_rate(k: float, sigma: float, *, g: float, profile, Ly: float, **compressible) -> float:
    """Interface growth rate of the compressible, B_z-held RT scene with CSF tension σ
    (``theory.diffuse_compressible(..., sigma=sigma).interface_gamma``; 0 past the cut-off)."""
    modes = diffuse_compressible(k, g, profile, Ly, sigma=sigma, **compressible)
    return modes.interface_gamma if modes.interface_gamma2 > 0 else 0.0


def sigma_from_frequency(omega: float, k: float, mu: float, jump: float, g: float = 0.0) -> float:
    """The σ a measured ω stands for, from ω² = (σk²/[ρ] − g)μ: σ = [ρ] (ω²/μ + g)/k²
    (``mu`` the diffuse factor of ``capillary_wave``, ``jump`` [ρ] = ρ_top − ρ_bottom, signed)."""
    return jump * (omega**2 / mu + g) / (k * k)
