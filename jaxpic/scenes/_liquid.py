"""The liquid start: a loaded pair system melted by a band thermostat before it is seeded.

A cold lattice under a pair law is a solid: its shear stiffness stabilises a seeded RT mode that
no fluid theory has (docs/sweeps-and-fits.md #quiet-hex). Melted first, it is a liquid
(#liquid-start). The melt, as ``benchmarks/liquid_start.py`` measured it:

* velocities drawn Gaussian, ⟨v_x²⟩ = ⟨v_y²⟩ = T per unit mass (c_s²), then thermostatted;
* the scene's own step for the melt time, gravity on, B_z advected by the step, not rebuilt (the
  fluid settles to its own balance, the kinetic pressure nT in it);
* every ``MELT_EVERY`` steps the thermostat: in each ``MELT_BAND``-cell row band the band-mean
  velocity is removed (no net flow; the vertical sound is damped) and the rest rescaled to T.

The whole melt is one compiled ``lax.scan`` of thermostat blocks (``melt``).
"""

from __future__ import annotations

import dataclasses
import functools
import math

import jax
import jax.numpy as jnp
import numpy as np

MELT_BAND = 2.0  # cells: height of the thermostat's row bands
MELT_EVERY = 10  # steps between two thermostat actions
MELT_TIME_TOL = 1e-9  # relative: how near a whole number of thermostat blocks the melt time must be


def melt_blocks(melt_time: float, dt: float) -> int:
    """The number of thermostat blocks (``MELT_EVERY`` steps each) in ``melt_time`` (Δ/c_s).

    Raises:
        ValueError: naming ``sr_melt_time``, unless it is finite, ≥ 0 and a whole number of
            blocks of ``MELT_EVERY`` dt (the thermostat acts at the end of each block).
    """
    block = MELT_EVERY * dt
    n = round(melt_time / block) if np.isfinite(melt_time) else -1
    if not (np.isfinite(melt_time) and melt_time >= 0
            and abs(n * block - melt_time) <= MELT_TIME_TOL * max(1.0, melt_time)):
        near = math.floor(melt_time / block) * block if np.isfinite(melt_time) and melt_time > 0 else 0.0
        raise ValueError(f"sr_melt_time must be a finite number >= 0 and a multiple of {MELT_EVERY} dt "
                         f"= {block:g} (the thermostat acts every {MELT_EVERY} steps); got "
                         f"{melt_time!r} (nearest: {near:g} or {near + block:g}).")
    return int(n)


def check_liquid_start(short_range: str, scheme: str, temperature: float, seed) -> None:
    """Refuse, naming the knob, a liquid start this code does not build: it needs a pair law (the
    liquid is the pair system's), the adiabatic scheme (the energy scheme carries its own flux and
    balance; the incompressible one has no B_z to advect), a finite ``sr_temperature`` > 0 and an
    integer ``sr_melt_seed`` >= 0."""
    if short_range == "none":
        raise ValueError("sr_start='liquid' melts the pair system: set short_range to a pair law.")
    if scheme != "adiabatic":
        raise ValueError(f"sr_start='liquid' is built for scheme='adiabatic' (forces='brunel'), as "
                         f"measured; got the {scheme} scheme.")
    if not (isinstance(temperature, (int, float)) and np.isfinite(temperature) and temperature > 0):
        raise ValueError(f"sr_temperature must be a finite number > 0 (c_s², per component); got "
                         f"{temperature!r}.")
    if not (isinstance(seed, (int, np.integer)) and not isinstance(seed, bool) and seed >= 0):
        raise ValueError(f"sr_melt_seed must be an integer >= 0; got {seed!r}.")


def bands(y, ny: float):
    """Each particle's thermostat band ``[n]`` (int): rows of ``MELT_BAND`` cells from y = 0, the
    top band taking what is left of ``ny``; and the number of bands."""
    n_bands = max(1, int(ny / MELT_BAND))
    return jnp.clip(jnp.floor(y / MELT_BAND).astype(jnp.int32), 0, n_bands - 1), n_bands


def _group_means(q, groups, n_groups):
    """Mean of ``q`` ``[n, ...]`` over each group ``[n_groups, ...]`` (0 for an empty group)."""
    count = jax.ops.segment_sum(jnp.ones_like(groups, q.dtype), groups, n_groups)
    total = jax.ops.segment_sum(q, groups, n_groups)
    return total / jnp.maximum(count, 1.0).reshape((-1,) + (1,) * (q.ndim - 1))


def thermostat(v, y, temperature, ny: float):
    """``v`` ``[n, 2]`` with each row band's mean velocity removed and the rest rescaled to
    ``temperature`` T per component, ½⟨|v|²⟩ = T in every band (c_s²; a band at rest is left so)."""
    band, n_bands = bands(y, ny)
    w = v - _group_means(v, band, n_bands)[band]
    t_band = 0.5 * _group_means(jnp.sum(w * w, axis=1), band, n_bands)
    scale = jnp.where(t_band > 0, jnp.sqrt(temperature / jnp.where(t_band > 0, t_band, 1.0)), 1.0)
    return w * scale[band][:, None]


def kinetic_temperature(v, groups=None, n_groups: int = 1):
    """½⟨|v − v̄|²⟩, the temperature per component (c_s²), of all particles (``[]``) or of each
    group ``[n_groups]`` with its own mean v̄."""
    if groups is None:
        w = v - jnp.mean(v, axis=0, keepdims=True)
        return 0.5 * jnp.mean(jnp.sum(w * w, axis=1))
    w = v - _group_means(v, groups, n_groups)[groups]
    return 0.5 * _group_means(jnp.sum(w * w, axis=1), groups, n_groups)


@functools.partial(jax.jit, static_argnums=4)
def _thermal_draw(draw, y, temperature, fluid, ny):
    """The draw thermostatted at heights ``y``, and its temperatures (all, light, heavy) before."""
    temps = jnp.concatenate([kinetic_temperature(draw)[None], kinetic_temperature(draw, fluid, 2)])
    return thermostat(draw, y, temperature, ny), temps


@functools.partial(jax.jit, static_argnums=(0, 5))
def _melt_scan(config, params, state, temperature, fluid, n_blocks):
    """``n_blocks`` thermostat blocks from ``state``: the state after the last one, the
    temperatures (all, light, heavy) before each rescale ``[n_blocks, 3]``, and the unwrapped
    displacement ``[n, 2]`` (cells) at the end and after the first ``n_blocks // 2`` blocks."""
    lx, ny = config.grid.lx, config.grid.ly

    def block(carry, i):
        s, disp, disp_half = carry
        s1 = jax.lax.fori_loop(0, MELT_EVERY, lambda _, q: config.step(q, params), s)
        d = s1.x - s.x
        disp = disp + d.at[:, 0].add(-lx * jnp.round(d[:, 0] / lx))  # x periodic: the shortest step
        disp_half = jnp.where(i == n_blocks // 2 - 1, disp, disp_half)
        temps = jnp.concatenate([kinetic_temperature(s1.v)[None], kinetic_temperature(s1.v, fluid, 2)])
        s1 = dataclasses.replace(s1, v=thermostat(s1.v, s1.x[:, 1], temperature, ny))
        return (s1, disp, disp_half), temps

    zero = jnp.zeros_like(state.x)
    (state, disp, disp_half), temps = jax.lax.scan(block, (state, zero, zero), jnp.arange(n_blocks))
    return state, temps, disp, disp_half


def melt(config, params, state, *, temperature: float, n_blocks: int, seed: int, fluid):
    """The liquid start's melt (module docstring) of ``state``, its velocities replaced first.

    Args:
        config, params, state: the scene's scheme, params and loaded, balanced state (its
            velocities are not used; a neighbour list that overflows is reallocated and the melt
            redone, as ``simulate`` does).
        temperature: T, c_s² per component (> 0).
        n_blocks: thermostat blocks of ``MELT_EVERY`` steps (``melt_blocks``); 0: the thermal
            draw on the loaded positions.
        seed: the seed of the thermal draw, N(0, T) per component from
            ``numpy.random.default_rng(seed)`` in float64 (as ``benchmarks/liquid_start.py``
            drew it), then thermostatted at the loaded positions.
        fluid: each particle's fluid ``[n]`` (int, 0 light, 1 heavy), for the per-fluid record.

    Returns:
        ``(state, record)``: the state after the last rescale (its t and step run on), and
        ``record`` (float64 NumPy): ``temperature`` ``[n_blocks + 1, 3]``, the temperature of all,
        light and heavy particles (``kinetic_temperature``) before each rescale, row 0 the draw's;
        ``displacement`` and ``displacement_half`` ``[n, 2]``, each particle's unwrapped
        displacement (cells) over the melt and over its first ``n_blocks // 2`` blocks.
    """
    from .. import neighbors

    ny = config.grid.ly
    fluid = jnp.asarray(fluid, jnp.int32)
    draw = np.random.default_rng(seed).normal(0.0, math.sqrt(temperature), tuple(state.x.shape))
    t = jnp.asarray(temperature, state.x.dtype)
    v, first = _thermal_draw(jnp.asarray(draw, state.x.dtype), state.x[:, 1], t, fluid, ny)
    first = np.asarray(first, np.float64)
    state = dataclasses.replace(state, v=v)
    if n_blocks == 0:
        zero = np.zeros(tuple(state.x.shape))
        return state, {"temperature": first[None], "displacement": zero, "displacement_half": zero}

    def run(nbrs):
        return _melt_scan(config, params, dataclasses.replace(state, neighbors=nbrs), t, fluid, n_blocks)

    if config.has_short_range:
        out, _ = neighbors.run_reallocating(config.sr_neighbors, run, state.x, state.neighbors,
                                            lambda out: bool(neighbors.overflowed(out[0].neighbors)))
    else:
        out = run(state.neighbors)
    state, temps, disp, disp_half = out
    record = {"temperature": np.concatenate([first[None], np.asarray(temps, np.float64)]),
              "displacement": np.asarray(disp, np.float64),
              "displacement_half": np.asarray(disp_half, np.float64)}
    return state, record
