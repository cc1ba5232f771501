"""Input checks shared by the theory modules: each raises a ValueError naming the argument."""

from __future__ import annotations

import math

import numpy as np

_MIN_N = 16
"""Fewest grid intervals the diffuse solvers accept."""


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
