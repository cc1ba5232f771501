"""Density profiles ρ(y) for the diffuse theories: the paper's tanh, a measured table, or any callable."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np

from ._checks import _check_scalar
from .paper import PAPER_RHO1, PAPER_RHO2, PAPER_Y_INT, PAPER_Y_SIZE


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


@dataclasses.dataclass(frozen=True, eq=False)
class TabulatedProfile:
    """A measured density profile: ρ(y) linearly interpolated between tabulated heights.

    For the diffuse solvers on an equilibrium read off a run (e.g. the row mean of the density
    the grid deposits, :func:`jaxpic.diagnostics.deposited_density_profile`, on a fine table of
    heights) in place of the nominal :class:`TanhProfile`.  Outside the table ρ is held at its
    end values.

    Attributes:
        y: heights ``[n]``, cells, strictly increasing, n >= 2.
        rho: densities ``[n]`` at ``y``, particles/cell, finite and > 0.
    """

    y: np.ndarray
    rho: np.ndarray

    def __post_init__(self):
        y = np.asarray(self.y, dtype=float)
        rho = np.asarray(self.rho, dtype=float)
        if y.ndim != 1 or y.size < 2 or rho.shape != y.shape:
            raise ValueError(f"y and rho must be 1-D arrays of one length >= 2 (got shapes "
                             f"{y.shape} and {rho.shape})")
        if not np.all(np.diff(y) > 0):
            raise ValueError("y must be strictly increasing")
        if not np.all(np.isfinite(rho) & (rho > 0)):
            raise ValueError(f"rho must be finite and > 0 (min {np.nanmin(rho):g})")
        object.__setattr__(self, "y", y)
        object.__setattr__(self, "rho", rho)

    def __call__(self, y):
        """Density at height ``y`` (cells), particles/cell."""
        return np.interp(np.asarray(y, dtype=float), self.y, self.rho)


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
