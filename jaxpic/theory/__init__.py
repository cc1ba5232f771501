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

Modules, by kind of answer
--------------------------
Each reads top to bottom; every public name is re-exported here (``jaxpic.theory.X``).

* :mod:`~jaxpic.theory.paper` — the paper's numbers and the defaults.
* :mod:`~jaxpic.theory.sharp` — sharp interface between uniform layers, with walls and σ
  (Chandrasekhar): ``γ² = [g k (ρ2 − ρ1) − σ k³] / (ρ1 coth k h1 + ρ2 coth k h2)``.
* :mod:`~jaxpic.theory.profiles` — density profiles (the paper's tanh, a measured table, or any callable).
* :mod:`~jaxpic.theory.diffuse_incompressible` — continuous density, incompressible, walls,
  CSF σ: the growth rate of the incompressible θ-scheme's physics (0.0477 for the paper's m = 1).
* :mod:`~jaxpic.theory.equilibrium` — the magnetohydrostatic balance of the compressible scene.
* :mod:`~jaxpic.theory.diffuse_compressible` — continuous density, compressible, with a
  frozen-in B_z: the adiabatic scheme's physics and its target.
* :mod:`~jaxpic.theory.pair_mean_field` — the same, with a two-fluid pair law as a nonlocal
  mean-field body force (balanced B_z, frozen-in labels, the grid's smoothing), not a σ.
* :mod:`~jaxpic.theory.waves` — the stable side: interfacial gravity and capillary waves.
* :mod:`~jaxpic.theory.surface_tension` — CSF surface tension: the Laplace jump σ/R of a 2D
  drop, capillary(-gravity) waves of the diffuse interface between walls, RT with σ, k_c.
* :mod:`~jaxpic.theory.table` — the paper's table (``python -m jaxpic.theory``).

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

from .paper import (
    PAPER_MEASURED as PAPER_MEASURED,
    PAPER_CLASSICAL as PAPER_CLASSICAL,
    PAPER_RHO1 as PAPER_RHO1,
    PAPER_RHO2 as PAPER_RHO2,
    PAPER_Y_INT as PAPER_Y_INT,
    PAPER_Y_SIZE as PAPER_Y_SIZE,
    PAPER_LX as PAPER_LX,
    PAPER_LY as PAPER_LY,
    PAPER_G as PAPER_G,
    DEFAULT_GAMMA as DEFAULT_GAMMA,
    DEFAULT_PM_TOP as DEFAULT_PM_TOP,
    DEFAULT_N as DEFAULT_N,
)
from .sharp import (
    wavenumber as wavenumber,
    atwood as atwood,
    sharp_gamma2 as sharp_gamma2,
    sharp as sharp,
    cutoff_wavenumber as cutoff_wavenumber,
    fastest_growing_wavenumber as fastest_growing_wavenumber,
)
from .waves import (
    capillary_frequency as capillary_frequency,
    interfacial_wave_frequency as interfacial_wave_frequency,
)
from .profiles import TabulatedProfile as TabulatedProfile, TanhProfile as TanhProfile, paper_profile as paper_profile
from .diffuse_incompressible import (
    short_wave_limit as short_wave_limit,
    IncompressibleMode as IncompressibleMode,
    diffuse_incompressible_mode as diffuse_incompressible_mode,
    diffuse_incompressible as diffuse_incompressible,
)
from .equilibrium import (
    Equilibrium as Equilibrium,
    magnetohydrostatic_equilibrium as magnetohydrostatic_equilibrium,
    BulkBound as BulkBound,
    bulk_growth_bound as bulk_growth_bound,
)
from .diffuse_compressible import RTModes as RTModes, diffuse_compressible as diffuse_compressible
from .pair_mean_field import PairModes as PairModes, pair_mean_field as pair_mean_field
from .table import (
    TableRow as TableRow,
    paper_table as paper_table,
    format_table as format_table,
    main as main,
)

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
    "interfacial_wave_frequency",
    "TanhProfile",
    "TabulatedProfile",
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
    "PairModes",
    "pair_mean_field",
    "TableRow",
    "paper_table",
    "format_table",
    "main",
]
from . import surface_tension as surface_tension
