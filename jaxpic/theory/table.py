"""The paper's table: growth rates of its RT run from the classical estimate to the exact target.

``python -m jaxpic.theory`` prints it (:func:`main`).
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Iterable, Sequence

from .diffuse_compressible import diffuse_compressible
from .diffuse_incompressible import diffuse_incompressible, short_wave_limit
from .equilibrium import magnetohydrostatic_equilibrium
from .paper import (DEFAULT_GAMMA, DEFAULT_N, DEFAULT_PM_TOP, PAPER_CLASSICAL, PAPER_G, PAPER_LX,
                    PAPER_LY, PAPER_MEASURED)
from .profiles import TanhProfile, paper_profile
from .sharp import sharp, wavenumber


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
