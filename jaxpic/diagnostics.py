"""Diagnostics of a particle state: energies, momentum, mass, mode amplitudes, growth-rate fits.

Every per-state diagnostic is a pure JAX function, so it can sit inside the scanned run and be
differentiated (``jax.grad`` of a growth rate through the simulation). Velocities in the state
are the leapfrog v^{n−1/2}: kinetic energy and momentum refer to t^n − Δt/2.
"""

from __future__ import annotations

import math

import jax.numpy as jnp
import numpy as np

from . import neighbors
from .forces import short_range as sr
from .interp import Shape, deposit, shape_weight, stencil


def kinetic_energy(state):
    """½ Σ_p v_p² (particle mass 1)."""
    return 0.5 * jnp.sum(state.v**2)


def momentum(state):
    """Σ_p v_p, ``[2]``."""
    return jnp.sum(state.v, axis=0)


def mode_amplitude(state, mode: int, lx: float):
    """|Σ_p v_{y,p} e^{−i k x_p}| / N with k = 2π m / L_x: the m-th x-harmonic of v_y, weighted
    by mass over y (a nodeless interface mode adds up; bulk modes with nodes in y cancel)."""
    k = 2.0 * math.pi * mode / lx
    vy = state.v[:, 1]
    c = jnp.sum(vy * jnp.cos(k * state.x[:, 0]))
    s = jnp.sum(vy * jnp.sin(k * state.x[:, 0]))
    return jnp.sqrt(c**2 + s**2) / state.v.shape[0]


def mode_projection(state, mode: int, lx: float):
    """Σ_p v_{y,p} cos(k x_p) / N, k = 2π m / L_x (c_s): the signed amplitude of the RT seed's
    phase (eqs. 24–25: v_y ∝ cos kx), linear in v, so a seeded run's less its unseeded twin's is
    the seed's own part (``mode_amplitude`` is the modulus over both phases)."""
    k = 2.0 * math.pi * mode / lx
    return jnp.mean(state.v[:, 1] * jnp.cos(k * state.x[:, 0]))


def deposited_density_profile(y_particles, y, lx: float, ly: float, shape="tsc"):
    """Row mean of the density the grid deposits, at any heights: ``[len(y)]``, particles/cell.

    ρ(y) = (1/L_x) Σ_p [W(y − y_p) + W(y + y_p) + W(2L_y − y − y_p)], with W the 1-D weight of
    ``shape`` and the mirror images of ``interp.deposit``'s wall folding. At a node row it is
    the x-mean of ``deposit`` there (the density the pressure is computed from); between nodes
    it is the density a node at that height would get. So it is the equilibrium profile the
    grid's pressure sees, continuous in y, where the particles' own (binned) density is a step.

    Args:
        y_particles: particle heights ``[n]``, cells, in [0, ly].
        y: heights ``[m]`` to evaluate at, cells.
        lx, ly: box width and wall separation, cells.
        shape: the deposit's ``interp.Shape`` (or its name).
    """
    shape = Shape.parse(shape)
    yp = jnp.asarray(y_particles)[None, :]
    yy = jnp.asarray(y)[:, None]
    w = shape_weight(yy - yp, shape) + shape_weight(yy + yp, shape) + shape_weight(2 * ly - yy - yp, shape)
    return jnp.sum(w, axis=1) / lx


def short_range_energy(config, params, state):
    """Σ_pairs U_pq(|x_p − x_q|), the pair potential energy (paper Fig. 3), and the list used:
    the state's list brought up to date at ``state.x`` (so no pair within the cut-off is missed)."""
    spec = config.sr_neighbors
    nbrs = neighbors.update(spec, state.neighbors, state.x)
    u = sr.neighbor_energy(config.short_range, params.sr, state.x, nbrs.idx,
                           neighbors.periodic_x(spec.lx), **neighbors.pair_mask(spec, nbrs),
                           species=state.species)
    return u, nbrs


def diagnose(config, params, state, mode: int | None = None) -> dict:
    """All scalar diagnostics of one state (pure; jit- and scan-friendly).

    ``config`` is the scheme: its ``energies`` give ``kinetic_energy`` and its other energy
    terms (the adiabatic schemes: ``thermal_energy`` ∫ p/(γ−1), ``magnetic_energy`` ∫ B²/8π,
    ``potential_energy`` Σ g y_p; the energy-conserving one the terms of its own E, with the
    synchronous v^n and ``relaxation_dissipation``; the θ-scheme no thermal energy but
    ``solver_residual`` max|∇·U| and ``solver_iterations``). Every scheme then gets ``t``,
    ``mass`` (Σ trapezoid-weighted deposited density), ``n_particles``, ``total_energy`` (the sum
    of every ``*_energy`` term, see ``total_energy``), ``momentum_x``, ``momentum_y``, and
    ``mode_amplitude`` if ``mode`` is given. With a short-range force: ``short_range_energy``
    (Σ_pairs U, part of ``total_energy``), ``neighbor_rebuilds`` (builds of the list so far) and
    ``neighbor_overflow`` (1 if the list is full: pairs were dropped). With ``mode``:
    ``mode_amplitude`` and ``mode_projection`` (its signed cos phase, for the twin difference of
    a thermal start).
    """
    grid = config.grid
    w = grid.trapezoid_weights(state.x.dtype)
    rho = deposit(grid, stencil(grid, state.x, config.shape))
    out = {"t": state.t}
    terms = config.energies(params, state)
    out.update({k: v for k, v in terms.items() if k.endswith("_energy")})
    out["mass"] = jnp.sum(w * rho)
    out["n_particles"] = jnp.asarray(state.x.shape[0], state.x.dtype)
    if config.has_short_range:
        out["short_range_energy"], nbrs = short_range_energy(config, params, state)
        out["neighbor_rebuilds"] = nbrs.rebuilds.astype(state.x.dtype)
        out["neighbor_overflow"] = neighbors.overflowed(nbrs).astype(state.x.dtype)
    out["total_energy"] = total_energy(out)
    out.update({k: v for k, v in terms.items() if not k.endswith("_energy")})
    px, py = momentum(state)
    out["momentum_x"], out["momentum_y"] = px, py
    if mode is not None:
        out.update(mode_series(state, mode, grid.lx))
    return out


TWIN_MAX_RESIDUAL = 0.05  # the twin difference's fit bound (one quiet run: measure_growth's 1 %):
# the two runs decorrelate as the liquid's chaos grows their rounding apart, a few per cent of
# noise on 10³ particles (16 × 16 quiet-hex liquid: no window at 1 %, t 0–30 at 5 %)


def thermal_seeded(scene) -> bool:
    """A seeded run from a thermal start (``sr_start="liquid"``): its thermal noise grows at the
    scene's own rates, so one run's mode amplitude is the seed's and the noise's together, and
    the rate is read on the difference from its unseeded twin (``measure_twin_growth``)."""
    return scene.settings.get("sr_start") == "liquid" and float(scene.settings.get("amplitude", 0)) > 0


def measure_twin_growth(t, projection, twin_projection, kinetic_energy):
    """``measure_growth`` of |a − a_twin|, a seeded thermal run's ``mode_projection`` less its
    unseeded twin's (the same melt, ``amplitude=0``): the thermal noise, the same in both, cancels
    while it is linear. Fitted within ``TWIN_MAX_RESIDUAL`` rms."""
    diff = np.abs(np.asarray(projection, float) - np.asarray(twin_projection, float))
    return measure_growth(t, diff, kinetic_energy, max_residual=TWIN_MAX_RESIDUAL)


def mode_series(state, mode, lx: float) -> dict:
    """``mode_amplitude`` and ``mode_projection`` of mode ``mode`` (an int, or a traced number in
    a batched sweep), as ``diagnose`` reports them."""
    return {"mode_amplitude": mode_amplitude(state, mode, lx),
            "mode_projection": mode_projection(state, mode, lx)}


def total_energy(terms: dict):
    """The sum of every ``*_energy`` entry of a diagnostics dict: a scheme or force that adds an
    energy (``short_range_energy``, …) joins the books by its name alone."""
    return sum(v for k, v in terms.items() if k.endswith("_energy") and k != "total_energy")


def fit_exponential(t, y, t_min=None, t_max=None):
    """Growth rate γ of ``y(t) = a e^{γt} + b e^{−γt}`` fitted over ``[t_min, t_max]``.

    The two-exponential model covers both the cosh-like start of a velocity-seeded mode (the
    paper's Fig. 1) and its pure exponential later. For each trial γ the amplitudes (a, b) come
    from a relative-error linear least-squares fit; γ minimises that residual.

    Returns:
        (γ, relative rms residual of the fit).
    """
    from scipy.optimize import minimize_scalar

    t, y = np.asarray(t, float), np.asarray(y, float)
    sel = np.ones_like(t, bool)
    if t_min is not None:
        sel &= t >= t_min
    if t_max is not None:
        sel &= t <= t_max
    t, y = t[sel], y[sel]
    if len(t) < 4 or np.any(~np.isfinite(y)) or np.any(y <= 0):
        raise ValueError("fit_exponential needs >= 4 finite, positive samples in the window.")
    t0 = t[0]

    tau = t - t0

    def residual(gam):  # (a, b) by the 2 x 2 normal equations of the relative misfit
        u, w = np.exp(gam * tau) / y, np.exp(-gam * tau) / y
        uu, uw, ww, u1, w1 = u @ u, u @ w, w @ w, u.sum(), w.sum()
        det = uu * ww - uw * uw
        if not det > 1e-300 * uu * ww:  # γ → 0: the two columns coincide, fit one
            a, b = u1 / uu, 0.0
        else:
            a, b = (ww * u1 - uw * w1) / det, (uu * w1 - uw * u1) / det
        return float(np.sqrt(np.mean((a * u + b * w - 1.0) ** 2)))

    span = max(t[-1] - t0, 1e-12)
    res = minimize_scalar(residual, bounds=(1e-6, 20.0 / span), method="bounded",
                          options={"xatol": 1e-7})
    return float(res.x), float(res.fun)


def fit_frequency(t, y):
    """Angular frequency of a zero-mean oscillating signal from the mean spacing of its zero crossings."""
    t, y = np.asarray(t, float), np.asarray(y, float)
    idx = np.nonzero(np.signbit(y[:-1]) != np.signbit(y[1:]))[0]
    if len(idx) < 3:
        raise ValueError("fit_frequency needs at least three zero crossings; run longer.")
    tc = t[idx] - y[idx] * (t[idx + 1] - t[idx]) / (y[idx + 1] - y[idx])
    half_period = (tc[-1] - tc[0]) / (len(tc) - 1)
    return math.pi / half_period


def fit_damped_cosine(t, y, omega):
    """Least-squares fit of y ≈ a e^{−λt} cos(ωt + φ) + c (scipy ``curve_fit``), started at
    the angular frequency ``omega`` and the signal's first value.

    Returns:
        dict with ``frequency`` ω, ``damping`` λ, ``phase`` φ, and ``residual``: the rms misfit
        over |a| (a clean single mode leaves well under 1 %).
    """
    from scipy.optimize import curve_fit

    t, y = np.asarray(t, float), np.asarray(y, float)
    f = lambda t, a, lam, w, ph, c: a * np.exp(-lam * t) * np.cos(w * t + ph) + c  # noqa: E731
    p, _ = curve_fit(f, t, y, p0=[y[0], 0.0, omega, 0.0, 0.0])
    return {"frequency": float(p[2]), "damping": float(p[1]), "phase": float(p[3]),
            "residual": float(np.std(y - f(t, *p)) / abs(p[0]))}


class NoLinearPhase(ValueError):
    """A series has no exponential phase to measure: it never grows (a stable or unbalanced
    start), or it is nonlinear from the start; the message says which."""


# The starts tried for the exponential phase, as fractions of the series after ``t_min``.
_START_FRACTIONS = tuple(i / 16 for i in range(11))


def _latest_fit(t, a, start, max_residual):
    """``(end, γ, residual)`` of the latest end sample whose two-exponential fit of ``a`` from
    sample ``start`` stays within ``max_residual``, or None. Ends are scanned on ~16 coarse
    points, stopping once saturation has bent the curve far off (residual > 5× the bound after a
    pass), then sample by sample (at most ~8) up to the next coarse point."""
    def fit(end):
        if not np.all(np.isfinite(a[start : end + 1])) or np.any(a[start : end + 1] <= 0):
            return None
        return fit_exponential(t[start : end + 1], a[start : end + 1])

    ends = np.arange(start + 8, len(t))
    if len(ends) == 0:
        return None
    stride = max(1, len(ends) // 16)
    coarse = list(ends[::stride]) + ([ends[-1]] if (len(ends) - 1) % stride else [])
    best, nxt = None, None
    for end in coarse:
        got = fit(end)
        if got is None:
            nxt = end
            break
        if got[1] <= max_residual:
            best = (int(end), *got)
        elif best is not None:
            nxt = end
            if got[1] > 5 * max_residual:
                break
    if best is None:
        return None
    if nxt is not None:
        fine = np.arange(best[0] + 1, nxt)
        for end in fine[:: max(1, len(fine) // 8)]:
            got = fit(end)
            if got is None:
                break
            if got[1] <= max_residual:
                best = (int(end), *got)
    return best


def _local_rate(t, a, i0, i1):
    """Least-squares slope of ln a over samples ``[i0, i1]``: the local growth rate there."""
    return float(np.polyfit(t[i0 : i1 + 1], np.log(a[i0 : i1 + 1]), 1)[0])


def measure_growth(t, mode_amp, kinetic_energy, *, max_residual: float = 0.01, t_min: float = 0.0,
                   min_growth: float = 0.5, settle: float = 0.75):
    """Growth rate of a seeded mode in its exponential phase, the window found from the data.

    The model over a window is ``a e^{γt} + b e^{−γt}`` (``fit_exponential``): it covers the
    cosh-like start of a mode seeded by its velocity (the paper's Fig. 1) and the pure
    exponential after it. Saturation ends a window: from each trial start the window runs to the
    latest saved time at which the fit still has a relative rms residual ≤ ``max_residual``.
    A start that is not the eigenmode (a pair law's balanced start, a label step, a seed of
    other modes) stalls or rings before the mode grows, and no fit from t = 0 reaches far; so
    starts from ``t_min`` to 5/8 of the series are tried, and the window is the one from the
    earliest start over which the amplitude grows by at least ``settle`` times the most that any
    window grows (ln a_end/a_start, in e-folds). An eigenmode-seeded run keeps the window from
    ``t_min``; a stalled one moves past its stall.

    Besides the fitted rate, the local rate (slope of ln a over the window's last 40 %) is
    reported as a second reading, and √KE's rate over the same window (√KE mixes every mode;
    the paper used it).

    Returns:
        dict with ``growth_rate`` (from the mode amplitude, 1/time), ``growth_rate_kinetic``
        (from √KE), ``growth_rate_local``, ``t_window`` ``(t_start, t_end)``, ``residual``,
        ``efolds`` (ln a growth over the window), ``growth_rate_spread`` (the largest change of
        the rate when the window ends 10–40 % earlier or starts 10–40 % of its length later: a
        rough uncertainty), and ``warnings``: a list of plain sentences (a short window, a large
        spread, local and fitted rates apart), empty when the measurement is clean.

    Raises:
        NoLinearPhase: no window grows by ``min_growth`` e-folds (no growth, or nonlinear from
            the start); the message says which.
        ValueError: fewer than 9 samples after ``t_min``.
    """
    t = np.asarray(t, float)
    a = np.asarray(mode_amp, float)
    ke = np.sqrt(np.asarray(kinetic_energy, float))
    first = int(np.searchsorted(t, t_min))
    n = len(t) - first
    if n < 9:
        raise ValueError("measure_growth needs at least 9 saved samples after t_min; run longer.")
    found = []  # (start, end, γ, residual, growth in e-folds)
    for start in sorted({first + round(f * n) for f in _START_FRACTIONS if round(f * n) <= n - 9}):
        fit = _latest_fit(t, a, start, max_residual)
        if fit is None:
            continue
        end, gam, _ = fit
        growth = float(np.log(a[end] / a[start]))
        # the growth must be the e^{γt} term's: a cosh-like window grows at most at γ on average
        if gam >= 0.9 * growth / (t[end] - t[start]):
            found.append((start, *fit, growth))
    best_growth = max((f[4] for f in found), default=-np.inf)
    if best_growth < min_growth:
        finite = a[np.isfinite(a) & (a > 0)]
        grew = np.log(finite.max() / finite[0]) if finite.size else 0.0
        # when the amplitude first comes within 10 % of its largest value
        near = np.flatnonzero(np.isfinite(a[first:]) & (a[first:] >= 0.9 * np.nanmax(a[first:])))
        peak = t[first + int(near[0])] if near.size else t[-1]
        if grew < min_growth:
            why = (f"the mode never grows by e^{min_growth:g} (largest growth {grew:.2f} e-folds): "
                   "no growth in this run: a stable mode, a seed already past the linear range (nonlinear "
                   "from the start), a start that does not settle, or too short a run")
        elif peak - t[first] < 0.25 * (t[-1] - t[first]):
            why = (f"the mode is within 10 % of its peak by t = {peak:.3g}, early in the run, and no "
                   "window grows exponentially: nonlinear from the start (seed amplitude too large?)")
        else:
            why = ("the mode grows, but no window of it is exponential within "
                   f"{max_residual:.0%} rms for {min_growth:g} e-folds (noise or a mixture of modes)")
        raise NoLinearPhase(f"no exponential phase: {why}.")
    start, end, gam, res, growth = next(f for f in found if f[4] >= settle * best_growth)
    gam_ke, _ = fit_exponential(t[start : end + 1], ke[start : end + 1])
    span = end - start
    variants = {(start, max(start + 4, start + round(f * span))) for f in (0.6, 0.7, 0.8, 0.9)}
    variants |= {(min(end - 4, start + round(f * span)), end) for f in (0.1, 0.2, 0.3, 0.4)}
    spread = max(abs(fit_exponential(t[i : j + 1], a[i : j + 1])[0] - gam) for i, j in variants)
    local = _local_rate(t, a, end - max(3, round(0.4 * span)), end)
    warnings = []
    if growth < 1.5:
        warnings.append(f"short linear phase: the mode grows by only {growth:.2f} e-folds in the window")
    if spread > 0.05 * gam:
        warnings.append(f"the rate moves by {spread / gam:.0%} with the window")
    if abs(local / gam - 1.0) > 0.05:
        warnings.append(f"the local rate at the window's end ({local:.4g}) is {local / gam - 1:+.0%} "
                        "off the fitted one: the phase has not settled")
    return {"growth_rate": gam, "growth_rate_kinetic": gam_ke, "growth_rate_local": local,
            "growth_rate_spread": spread, "t_window": (float(t[start]), float(t[end])),
            "residual": res, "efolds": growth, "warnings": warnings}


def velocity_projection(state, mode: int, lx: float, component: int = 0):
    """Σ_p v_{c,p} sin(k x_p) / N, k = 2π m / L_x: the signed amplitude of a standing wave."""
    k = 2.0 * math.pi * mode / lx
    return jnp.mean(state.v[:, component] * jnp.sin(k * state.x[:, 0]))


def fit_standing_wave(t, amplitude, omega0: float) -> dict:
    """|a(t)| ≈ |A cos(ωt + φ)| e^{−λt} fitted by least squares to a standing wave's
    ``mode_amplitude`` (the modulus: it has no sign to cross zero with), from several starts
    about ``omega0`` (the theory's ω).

    Returns:
        ``{"frequency": ω, "damping": λ, "residual": rms misfit / max|a|, "periods": t span · ω/2π}``.
    """
    from scipy.optimize import least_squares

    t, a = np.asarray(t, float), np.asarray(amplitude, float)
    best = None
    for w0 in omega0 * np.array([0.5, 0.7, 1.0, 1.4, 2.0, 2.8]):
        for ph in (0.0, 0.5, 1.0, 1.5):
            r = least_squares(lambda q: np.abs(q[0] * np.cos(q[1] * t + q[2])) * np.exp(-q[3] * t) - a,
                              [a[0], w0, ph, 0.0])
            if best is None or r.cost < best.cost:
                best = r
    w = float(abs(best.x[1]))
    return {"frequency": w, "damping": float(best.x[3]),
            "residual": float(np.sqrt(2 * best.cost / len(t)) / np.max(np.abs(a))),
            "periods": float((t[-1] - t[0]) * w / (2 * math.pi))}
