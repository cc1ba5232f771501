"""A pair liquid's surface tension on its running interface, and a fit of its χ to a target σ.

The labels of two immiscible pair fluids (``sr_cross`` χ > 0) give a tension only once the
loaded lattices have melted (docs/sweeps-and-fits.md #liquid-start): a cold lattice is a solid.
The melted interface's σ is its own, about 0.4 of the cold mean field's (#thermal-tension), so
it is measured, not computed:

**σ on the running interface** (``running_sigma``, route (a) of issue 16). A flat interface of
the Rayleigh–Taylor scene at the liquid start (``sr_start="liquid"``, seed amplitude 0),
continued under the melt's own thermostat (every ``MELT_EVERY`` steps each ``MELT_BAND``-cell
row band's mean velocity removed and the rest rescaled to T). At the end of each thermostat
block, before the rescale, the mechanical route sums

    σ = Σ_{|y_p − y_int| ≤ h} [(v_y² − v_x²) + ½ Σ_q a_pq (r_y F_y − r_x F_x)] / L_x,

(``surface_tension.pressure_anisotropy_profile``; band means removed from v as the thermostat
removes them). The grid's gas and magnetic pressures are isotropic and drop out of P_N − P_T.
The result is the time mean, with the standard error of ``block``-unit block means. On the
quiet-hex law's 32 × 32 scene at T = 3·10⁻⁴ this is ``benchmarks/thermal_tension.py``'s
reading (σ(χ 2) 0.038, σ(χ 0) −0.008, the labels' difference 0.046 ± 0.0015 with the pressure
filter); there h = 3, 5 and 7 agree to 0.002.

**The fit** (``fit_cross``). σ(χ) is monotone in χ (the unlike pairs' excess repulsion across
the label step), but it is an ensemble average of a chaotic liquid: two runs a rounding apart
decorrelate within ~30 units, so a gradient taken through one run is not the ensemble's. The fit
is therefore a root find on the measured σ(χ) (secant steps in χ, bracketed once the target is
crossed), each evaluation one thermostatted run from the same thermal draw, stopped when the
measured σ is within ``rtol`` of the target or within its standard error. The growth,
the capillary wave and the drop then check the fitted law (``benchmarks/liquid_fit.py``,
``benchmarks/liquid_routes.py``): its σ holds on other widths, thermal draws and g, not on other
layer heights (the hex loader's gap between the lattices at the interface follows the height, and
this liquid keeps it) or other fluids (docs/sweeps-and-fits.md #liquid-fit).

Units: cells Δ, c_s, Δ/c_s; T in c_s² per component; σ in (particles/cell) c_s² Δ.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Callable

import jax
import jax.numpy as jnp
import numpy as np

from .scenes._liquid import MELT_EVERY, _group_means, bands, thermostat
from .surface_tension import pressure_anisotropy_profile

# The recommended liquid (docs/sweeps-and-fits.md #liquid-fit): the quiet-hex law melted at
# T = 3·10⁻⁴ under the pressure filter, and the scene its σ was measured on by four routes: two
# hexagonal lattices (j = 2, 3) in a sharp step at mid-height, 32 × 32, flat (g ≈ 0, no seed).
LIQUID_LAW = {"short_range": "cubic", "r_eq": 1.0, "sr_amplitude": 0.05, "sr_coupling": "direct",
              "sr_start": "liquid", "sr_temperature": 3e-4, "sr_melt_time": 10.0,
              "pressure_filter": "compensated", "shape": "tsc"}
LIQUID_SCENE = {"nx": 32, "ny": 32, "y_int": 16.0, "y_size": 0.5, "rho1": 4.618802153517007,
                "rho2": 10.392304845413264, "pm_top": 6.0, "dtype": "float64", "loader": "hex",
                "dt": 0.05, "g": 1e-6, "amplitude": 0.0}
CHI_START = 2.0  # the quiet-hex law's χ: σ 0.038 by this route (labels' part 0.047)

BIN = 0.25  # cells: the anisotropy profile's y bins
HALF_WIDTH = 5.0  # cells: the slab |y − y_int| ≤ h summed for σ (ends in bulk liquid on both sides)
BLOCK = 5.0  # Δ/c_s: the block means' length for the standard error
T_AVG = 30.0  # Δ/c_s: the averaging time after the liquid start's melt


@functools.partial(jax.jit, static_argnums=(0, 4))
def _thermostat_samples(config, params, state, temperature, n_blocks):
    """``n_blocks`` of the melt's thermostat blocks from ``state``: the state after the last one,
    and at each block's end, before its rescale, the positions and the band-mean-removed
    velocities ``[n_blocks, n, 2]``."""
    ny = config.grid.ly

    def block(s, _):
        s = jax.lax.fori_loop(0, MELT_EVERY, lambda _, q: config.step(q, params), s)
        band, n_bands = bands(s.x[:, 1], ny)
        w = s.v - _group_means(s.v, band, n_bands)[band]
        sample = (s.x, w)
        return dataclasses.replace(s, v=thermostat(s.v, s.x[:, 1], temperature, ny)), sample

    return jax.lax.scan(block, state, None, length=n_blocks)


def _block_error(series, dt_sample: float, block: float) -> tuple[float, int]:
    """Standard error of the mean of ``series`` from its ``block``-unit block means (nan with
    fewer than two blocks), and the number of blocks."""
    per = max(1, int(round(block / dt_sample)))
    n = len(series) // per
    if n < 2:
        return float("nan"), n
    means = np.asarray(series[: n * per]).reshape(n, per).mean(axis=1)
    return float(np.std(means, ddof=1) / math.sqrt(n)), n


def running_sigma(scene, *, t_avg: float = T_AVG, half_width: float = HALF_WIDTH,
                  block: float = BLOCK) -> dict:
    """σ of the scene's flat running interface by the mechanical route (module docstring).

    Args:
        scene: a Rayleigh–Taylor scene built with ``sr_start="liquid"``, a pair law and
            ``amplitude=0`` (a flat interface; build it at small g, e.g. 10⁻⁶, for a stable one).
        t_avg: averaging time after the melt, Δ/c_s (a whole number of thermostat blocks of
            ``MELT_EVERY`` dt is used).
        half_width: h, cells: the slab |y − y_int| ≤ h summed; it must reach the bulk liquid on
            both sides and stay inside the walls.
        block: the block length of the standard error, Δ/c_s.

    Returns:
        ``{"sigma", "sigma_err", "pair", "kinetic", "bulk", "temperature", "n_blocks", "t",
        "series", "t_avg", "half_width"}``: σ (kinetic + pair) and its standard error, the pair
        and kinetic parts, the same sum over one bulk slab of each fluid (2h wide, a liquid's
        own anisotropy, ≈ 0), the mean temperature before the rescales (c_s²), and σ(t) of each
        sample.

    Raises:
        ValueError: naming the knob: not a liquid start, a seeded scene, a slab that does not fit
            between the walls, or t_avg shorter than two blocks.
    """
    from . import neighbors

    s = scene.settings
    if s.get("sr_start") != "liquid" or scene.config.short_range == "none":
        raise ValueError("running_sigma measures a melted pair liquid: build the scene with a pair "
                         f"law and sr_start='liquid' (got sr_start={s.get('sr_start')!r}, "
                         f"short_range={scene.config.short_range!r}).")
    if float(s.get("amplitude", 0.0)) != 0.0:
        raise ValueError(f"running_sigma needs a flat interface: build the scene with amplitude=0 "
                         f"(got {s['amplitude']!r}).")
    y_int, ly = float(s["y_int"]), float(scene.config.grid.ly)
    if not (half_width > 0 and y_int - 2 * half_width >= 0 and y_int + 2 * half_width <= ly):
        raise ValueError(f"half_width must be > 0 with the slab and a bulk slab of each fluid "
                         f"(|y - y_int| <= 2 half_width) inside the walls 0 … {ly:g} about y_int "
                         f"= {y_int:g}; got {half_width!r}.")
    dt = float(scene.params.dt)
    dt_sample = MELT_EVERY * dt
    n_blocks = int(round(t_avg / dt_sample))
    if not (np.isfinite(t_avg) and n_blocks * dt_sample >= 2 * block):
        raise ValueError(f"t_avg must be at least two blocks of {block:g} (block); got {t_avg!r}.")
    config, params, state = scene.config, scene.params, scene.state
    temperature = jnp.asarray(float(s["sr_temperature"]), state.x.dtype)

    def run(nbrs):
        return _thermostat_samples(config, params, dataclasses.replace(state, neighbors=nbrs),
                                   temperature, n_blocks)

    (_, (xs, ws)), _ = neighbors.run_reallocating(
        config.sr_neighbors, run, state.x, state.neighbors,
        lambda out: bool(neighbors.overflowed(out[0].neighbors)))
    xs, ws = np.asarray(xs, np.float64), np.asarray(ws, np.float64)
    lx = float(config.grid.lx)
    edges = np.arange(0.0, ly + BIN / 2, BIN)
    centres = 0.5 * (edges[1:] + edges[:-1])
    slab = np.abs(centres - y_int) <= half_width
    bulk = {"light": np.abs(centres - (y_int - 1.5 * half_width)) <= 0.5 * half_width,
            "heavy": np.abs(centres - (y_int + 1.5 * half_width)) <= 0.5 * half_width}
    species = None if state.species is None else np.asarray(state.species, np.float64)
    pair, kin, bulks, temps = [], [], {k: [] for k in bulk}, []
    for x, w in zip(xs, ws, strict=True):
        prof = pressure_anisotropy_profile(config.short_range, params.sr, x, w, lx, edges, species=species)
        pair.append(prof["pair"][slab].sum())
        kin.append(prof["kinetic"][slab].sum())
        tot = prof["pair"] + prof["kinetic"]
        for k, sel in bulk.items():
            bulks[k].append(tot[sel].sum())
        temps.append(0.5 * np.mean(np.sum(w * w, axis=1)))
    series = np.asarray(pair) + np.asarray(kin)
    err, nb = _block_error(series, dt_sample, block)
    return {"sigma": float(series.mean()), "sigma_err": err, "pair": float(np.mean(pair)),
            "kinetic": float(np.mean(kin)), "bulk": {k: float(np.mean(v)) for k, v in bulks.items()},
            "temperature": float(np.mean(temps)), "n_blocks": nb,
            "t": float(state.t) + dt_sample * np.arange(1, n_blocks + 1), "series": series,
            "t_avg": n_blocks * dt_sample, "half_width": float(half_width)}


@dataclasses.dataclass(frozen=True)
class CrossFit:
    """What ``fit_cross`` returns: ``fitted`` χ, the ``history`` of χ tried and of the measured
    ``sigma`` and ``sigma_err`` at each, ``start``, ``sigma_target``, ``converged`` (within
    ``rtol`` or one standard error of the target) and the mean ``temperature`` of the runs."""

    name: str
    start: float
    fitted: float
    history: np.ndarray
    sigma: np.ndarray
    sigma_err: np.ndarray
    sigma_target: float
    converged: bool
    temperature: float


def fit_cross(measure: Callable[[float], dict], *, sigma_target: float, start: float,
              rtol: float = 0.03, max_evals: int = 8, chi_max: float = 50.0,
              progress: Callable | None = None, name: str = "sr_cross") -> CrossFit:
    """χ such that the measured σ(χ) is ``sigma_target``, from ``start``: χ doubled or halved
    until the target is crossed, or secant steps through the last two runs (each at most a
    factor 4); once bracketed, the linear interpolation between the nearest runs either side.

    Args:
        measure: ``χ -> running_sigma(...)``-like dict with ``"sigma"``, ``"sigma_err"`` and
            ``"temperature"`` (one thermostatted run of the scene at that χ).
        sigma_target: the target σ, (particles/cell) c_s² Δ (> 0).
        start: the first χ, in (0, chi_max).
        rtol: stop when |σ/σ_target − 1| ≤ rtol, or when |σ − σ_target| is within the run's
            standard error (the noise floor: a closer χ cannot be told apart).
        max_evals: runs at most (the closest then is ``fitted``, ``converged`` False).
        chi_max: the largest χ tried.
        progress: ``f(i, chi, result)`` after each run, or None.

    Raises:
        ValueError: naming the argument: a bad target or start, or a target above σ(chi_max)
            (out of the law's reach at this amplitude).
    """
    if not (np.isfinite(sigma_target) and sigma_target > 0):
        raise ValueError(f"sigma_target must be a finite number > 0; got {sigma_target!r}.")
    if not (np.isfinite(start) and 0 < start < chi_max):
        raise ValueError(f"the start value of {name} must be in (0, {chi_max:g}); got {start!r}.")
    xs, results = [], []

    def miss(i):
        return results[i]["sigma"] - sigma_target

    def done(i):
        err = results[i]["sigma_err"]
        return abs(miss(i)) <= max(rtol * sigma_target, err if np.isfinite(err) else 0.0)

    def at(chi):
        xs.append(float(chi))
        results.append(measure(float(chi)))
        if progress is not None:
            progress(len(xs) - 1, float(chi), results[-1])

    at(start)
    while not done(-1) and len(xs) < max_evals:
        below = [i for i in range(len(xs)) if miss(i) < 0]
        above = [i for i in range(len(xs)) if miss(i) > 0]
        if below and above:  # bracketed: interpolate between the nearest either side
            i0 = max(below, key=lambda i: xs[i])
            i1 = min(above, key=lambda i: xs[i])
            chi = xs[i0] - miss(i0) * (xs[i1] - xs[i0]) / (miss(i1) - miss(i0))
        else:
            x1 = xs[-1]
            slope = (miss(-1) - miss(-2)) / (x1 - xs[-2]) if len(xs) >= 2 and x1 != xs[-2] else 0.0
            step = -miss(-1) / slope if slope > 0 else (x1 if miss(-1) < 0 else -0.5 * x1)
            chi = min(max(x1 + step, 0.25 * x1), 4.0 * x1)
            if chi > chi_max:
                if x1 >= chi_max:
                    raise ValueError(f"sigma_target {sigma_target:g} is out of this law's reach: "
                                     f"σ({name} = {x1:g}) = {results[-1]['sigma']:.4g}; raise "
                                     "sr_amplitude.")
                chi = chi_max
        at(chi)
    last = len(xs) - 1
    best = last if done(last) else min(range(len(xs)), key=lambda i: abs(miss(i)))
    return CrossFit(name=name, start=float(start), fitted=xs[best], history=np.asarray(xs),
                    sigma=np.asarray([r["sigma"] for r in results]),
                    sigma_err=np.asarray([r["sigma_err"] for r in results]),
                    sigma_target=float(sigma_target), converged=bool(done(best)),
                    temperature=float(np.mean([r["temperature"] for r in results])))


def fit_liquid(scene_fn: Callable, *, sigma_target: float, base: dict | None = None,
               start: float | None = None, t_avg: float = T_AVG, half_width: float = HALF_WIDTH,
               rtol: float = 0.03, max_evals: int = 8, progress: Callable | None = None) -> CrossFit:
    """Fit the liquid's ``sr_cross`` χ so that its running interface's σ is ``sigma_target``.

    Args:
        scene_fn: ``jaxpic.scenes.rayleigh_taylor``.
        sigma_target: the target σ, (particles/cell) c_s² Δ.
        base: scene keyword arguments on top of ``LIQUID_SCENE | LIQUID_LAW`` (the recommended
            liquid on its flat scene); ``amplitude`` must stay 0.
        start: the first χ (default ``base["sr_cross"]`` or ``CHI_START``).
        t_avg, half_width: ``running_sigma``'s; rtol, max_evals, progress: ``fit_cross``'s.

    Every run melts the same thermal draw (``sr_melt_seed``), so the runs differ by χ alone.
    """
    kw = LIQUID_SCENE | LIQUID_LAW | dict(base or {})
    chi0 = float(start if start is not None else kw.get("sr_cross", CHI_START))
    kw.pop("sr_cross", None)

    def measure(chi):
        return running_sigma(scene_fn(**kw, sr_cross=chi), t_avg=t_avg, half_width=half_width)

    return fit_cross(measure, sigma_target=sigma_target, start=chi0, rtol=rtol, max_evals=max_evals,
                     progress=progress)
