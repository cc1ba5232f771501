"""Pure short-range dynamics: a hexagonal crystal and a liquid drop (no gas pressure, no gravity,
no field: ``grid_forces=False``, the pair force acts directly).

* ``crystal`` — a slab of hexagonal rows, periodic in x, free surfaces above and below, at the
  zero-pressure spacing a* of the law's infinite lattice (default law ``"poly"`` with
  ``sr_cut`` = 1.6, first shell only, a* = r_eq: every particle force-free; eq. 26 has no such
  spacing, its lattice energy falls without bound under compression, give ``spacing``) (the x period rounds it to a whole
  number of particles per row; the strain is in ``settings``). Every bulk particle is force-free
  by symmetry; the surface rows are too when only the first shell lies inside the cut-off and a*
  is the pair's r_eq (``"poly"``/``"lj"`` with ``sr_cut`` < √3); with eq. 26 (cut-off 2 r_eq >
  √3 a*) the surface rows feel the second shell and relax.
* ``liquid_drop`` — a disc of hexagonal lattice at the pair's r_eq with random thermal velocities, held together by
  the attractive tail of its law (default ``"poly"``, ``sr_cut`` = 1.6).

``theory`` gives the harmonic frequencies: ``pair_frequency`` √(2 U''(r_eq)) (two particles),
``einstein_frequency`` √(Σ_R (U''(R) + U'(R)/R)/2) (one particle in the frozen lattice, the
trace of its 2×2 force-constant matrix over 2), and the matching periods, in Δ/c_s.
"""

from __future__ import annotations

import math

import jax
import jax.numpy as jnp
import numpy as np

from ..forces import short_range as sr
from ..grid import Grid
from ..schemes import Physics, Start
from ._scene import Scene, check_dtype, check_positive, select_scheme
from ._short_range import R_EQ_PAPER, check_pair_step, short_range_setup


def _lattice_vectors(a: float, r_max: float):
    """All hexagonal-lattice vectors R ≠ 0 of spacing ``a`` with |R| < r_max: ``[m, 2]``."""
    n = int(math.ceil(r_max / a)) + 2
    i, j = np.meshgrid(np.arange(-n, n + 1), np.arange(-n, n + 1), indexing="ij")
    r = np.stack([a * (i + 0.5 * j), a * (math.sqrt(3.0) / 2.0) * j], -1).reshape(-1, 2)
    d = np.hypot(r[:, 0], r[:, 1])
    return r[(d > 0) & (d < r_max)]


def lattice_energy(law: str, p: sr.ShortRangeParams, a: float) -> float:
    """Potential energy per particle of the infinite hexagonal lattice of spacing ``a``."""
    rc = float(sr.cutoff(law, p))
    r = np.hypot(*_lattice_vectors(a, rc).T)
    return 0.5 * float(jnp.sum(sr.pair_potential(law, jnp.asarray(r, p.r_eq.dtype), p)))


def zero_pressure_spacing(law: str, p: sr.ShortRangeParams) -> float:
    """a* minimising ``lattice_energy``: the crystal's equilibrium spacing at zero pressure, Δ."""
    from scipy.optimize import minimize_scalar

    r_eq = float(p.r_eq)
    lo, hi = 0.6 * r_eq, 1.3 * r_eq
    res = minimize_scalar(lambda a: lattice_energy(law, p, a), bounds=(lo, hi),
                          method="bounded", options={"xatol": 1e-10 * r_eq})
    if min(res.x - lo, hi - res.x) < 1e-3 * r_eq:
        raise ValueError(f"the {law!r} law has no zero-pressure hexagonal lattice between "
                         f"{lo:.3g} and {hi:.3g}: its lattice energy keeps falling under compression "
                         "(eq. 26 has U <= 0 everywhere, a catastrophic potential); give the spacing.")
    return float(res.x)


def harmonic_frequencies(law: str, p: sr.ShortRangeParams, a: float) -> dict:
    """``pair_frequency`` and ``einstein_frequency`` (rad per Δ/c_s) and their periods."""
    d1 = jax.vmap(jax.grad(lambda r: sr.pair_potential(law, r, p)))
    d2 = jax.vmap(jax.grad(jax.grad(lambda r: sr.pair_potential(law, r, p))))
    r_eq = sr.equilibrium_distance(law, p)
    w_pair = math.sqrt(2.0 * float(d2(jnp.asarray([r_eq], p.r_eq.dtype))[0]))
    rs = jnp.asarray(np.hypot(*_lattice_vectors(a, float(sr.cutoff(law, p))).T), p.r_eq.dtype)
    trace = float(jnp.sum(d2(rs) + d1(rs) / rs))
    w_e = math.sqrt(max(trace, 0.0) / 2.0)
    return {"pair_frequency": w_pair, "pair_period": 2 * math.pi / w_pair,
            "einstein_frequency": w_e, "einstein_period": 2 * math.pi / w_e if w_e > 0 else math.inf}


def _hex_rows(n_col: int, n_rows: int, a: float, y0: float):
    """``n_rows`` rows of ``n_col`` particles at spacing ``a``, odd rows shifted by a/2: ``[n, 2]``."""
    i, j = np.meshgrid(np.arange(n_col), np.arange(n_rows), indexing="ij")
    x = a * (i + 0.5 + 0.5 * (j % 2))
    y = y0 + a * (math.sqrt(3.0) / 2.0) * j
    return np.stack([x.reshape(-1), y.reshape(-1)], axis=1)


def _thermal(n, temperature, seed, dtype):
    """Gaussian velocities of variance ``temperature`` per component, zero total momentum."""
    if temperature == 0:
        return np.zeros((n, 2))
    v = np.asarray(jax.random.normal(jax.random.PRNGKey(seed), (n, 2), jnp.float64 if dtype == "float64"
                                     else jnp.float32), np.float64) * math.sqrt(temperature)
    return v - v.mean(axis=0)


def _pure_short_range(name, grid, pairs, dt, dtype_):
    check_positive(dt=dt)
    if not pairs.on:
        raise ValueError(f"{name} is pure short-range dynamics: short_range must be one of "
                         f"{', '.join(sr.LAWS)}; got 'none'.")
    if not sr.pair_law(pairs.settings["short_range"]).cohesive:
        raise ValueError(f"{name} needs a law with cohesion (an attractive well): "
                         f"{pairs.settings['short_range']!r} is purely "
                         "repulsive, its particles fly apart; use 'poly', 'lj' or 'paper'.")
    # gamma, p0, rho0 are unused without grid forces; g = 0
    return Physics(grid=grid, shape="cic", field="", dt=dt, g=0.0, nu=0.0,
                   eos=(5.0 / 3.0, 1.0, 1.0), pairs=pairs, grid_forces=False)


def _scheme(physics, x, v, dtype_, sr_substeps, force):
    """The adiabatic scheme (pure pair dynamics: no gas, no field), its params and state, and
    the pair period's check of the time step (its settings entries)."""
    config, params = select_scheme().create(physics, dtype_, sr_substeps=sr_substeps)
    state = config.init(Start(x=x, v=v, dtype=dtype_), params)
    checked = check_pair_step(config, params, state.x, physics.dt, force=force, nbrs=state.neighbors)
    return config, params, state, checked


def crystal(*, nx: int = 8, ny: int = 8, n_rows: int = 12, short_range: str = "poly",
            sr_amplitude: float = 1.0, r_eq: float = 0.4, sr_cut: float = 1.6,
            spacing: float = 0.0,
            sr_skin: float = 0.2, sr_format: str = "ordered", sr_coupling: str = "direct",
            temperature: float = 0.0, seed: int = 0, dt: float = 0.02, sr_substeps: int = 1,
            dtype: str = "float32", force: bool = False) -> Scene:
    """A hexagonal crystal slab at the law's zero-pressure spacing (see the module docstring).

    Args:
        nx, ny: grid cells (x periodic; the slab sits centred between the walls at 0 and ny).
        n_rows: rows of the slab.
        spacing: lattice spacing, cells; 0 (default) takes the law's zero-pressure spacing
            (eq. 26 has none: give it, e.g. ``spacing=r_eq``).
        short_range, sr_amplitude, r_eq, sr_cut, sr_skin, sr_format, sr_coupling: the pair law
            and its list (as in ``rayleigh_taylor``; the coupling defaults to ``"direct"``; r_eq
            defaults to 0.4 so that a whole number of spacings fills nx: no strain).
        temperature: variance of the initial random velocities per component, c_s² (0: at rest).
        seed: random seed of the velocities.
        dt: time step, Δ/c_s (the default crystal's fastest mode has a period of about 0.35).
        sr_substeps: n ≥ 1, pair-force substeps of dt/n per step (with no grid forces, n steps
            of dt/n); dt/n must lie inside the pair period's limit (``jaxpic.stability``).
        dtype: ``"float32"`` or ``"float64"``.
        force: run past the pair period's refusal with a loud warning.
    """
    dtype_ = check_dtype(dtype)
    grid = Grid(nx, ny)
    pairs = short_range_setup(grid, dtype_, short_range=short_range, sr_coupling=sr_coupling,
                              sr_amplitude=sr_amplitude, r_eq=r_eq, sr_cut=sr_cut, sr_skin=sr_skin,
                              sr_format=sr_format)
    physics = _pure_short_range("crystal", grid, pairs, dt, dtype_)
    if not (isinstance(n_rows, int) and n_rows >= 2):
        raise ValueError(f"n_rows must be an integer >= 2; got {n_rows!r}.")
    if not (np.isfinite(temperature) and temperature >= 0):
        raise ValueError(f"temperature must be a finite number >= 0; got {temperature!r}.")
    if not (np.isfinite(spacing) and spacing >= 0):
        raise ValueError(f"spacing must be a finite number >= 0 (0: the law's own); got {spacing!r}.")
    a_star = spacing if spacing > 0 else zero_pressure_spacing(short_range, pairs.params)
    n_col = max(3, round(grid.lx / a_star))
    a = grid.lx / n_col
    height = a * (math.sqrt(3.0) / 2.0) * (n_rows - 1)
    if height + 2 * float(sr.cutoff(short_range, pairs.params)) > grid.ly:
        raise ValueError(f"n_rows = {n_rows} rows (height {height:.3g}) do not fit between the walls "
                         f"(ny = {ny}) with a cut-off to spare: lower n_rows or raise ny.")
    x = _hex_rows(n_col, n_rows, a, 0.5 * (grid.ly - height))
    config, params, state, checked = _scheme(physics, x, _thermal(len(x), temperature, seed, dtype),
                                             dtype_, sr_substeps, force)
    theory = {"lattice_spacing": a, "zero_pressure_spacing": a_star,
              **harmonic_frequencies(short_range, pairs.params, a)}
    settings = dict(nx=nx, ny=ny, n_rows=n_rows, spacing=spacing, **pairs.settings, temperature=temperature, seed=seed,
                    dt=dt, sr_substeps=sr_substeps, dtype=dtype, n_col=n_col, lattice_spacing=a,
                    strain=a / a_star - 1.0, n_particles=len(x), force=force, **checked)
    return Scene("crystal", config, params, state, settings, theory)


def liquid_drop(*, nx: int = 16, ny: int = 16, radius: float = 3.0, short_range: str = "poly",
                sr_amplitude: float = 1.0, r_eq: float = R_EQ_PAPER, sr_cut: float = 1.6,
                sr_skin: float = 0.2, sr_format: str = "ordered", sr_coupling: str = "direct",
                temperature: float = 0.02, seed: int = 0, dt: float = 0.02, sr_substeps: int = 1,
                dtype: str = "float32", force: bool = False) -> Scene:
    """A drop: a disc of the law's hexagonal lattice, thermal velocities, held by cohesion alone.

    Args:
        nx, ny: grid cells; the drop sits at the centre.
        radius: drop radius, cells.
        short_range, sr_amplitude, r_eq, sr_cut, sr_skin, sr_format, sr_coupling: the pair law
            and its list, as in ``crystal`` (default ``"poly"`` with sr_cut 1.6: attraction from
            r_eq to 1.6 r_eq, and ∫U d²r > 0, so the drop is a liquid rather than a collapsing
            clump; at sr_cut ≥ 2 ∫U ≤ 0 and, like eq. 26, the law is catastrophic).
        temperature: variance of the random velocities per component, c_s² (the default 0.02 is
            about 1/14 of the well depth 2 A r_eq/π = 0.257: a liquid that does not boil).
        seed, dt, sr_substeps, dtype, force: as in ``crystal``.
    """
    dtype_ = check_dtype(dtype)
    grid = Grid(nx, ny)
    pairs = short_range_setup(grid, dtype_, short_range=short_range, sr_coupling=sr_coupling,
                              sr_amplitude=sr_amplitude, r_eq=r_eq, sr_cut=sr_cut, sr_skin=sr_skin,
                              sr_format=sr_format)
    physics = _pure_short_range("liquid-drop", grid, pairs, dt, dtype_)
    check_positive(radius=radius)
    if not (np.isfinite(temperature) and temperature >= 0):
        raise ValueError(f"temperature must be a finite number >= 0; got {temperature!r}.")
    if 2 * radius + 2 > min(nx, ny):
        raise ValueError(f"radius = {radius} does not fit the {nx} x {ny} box with a cell to spare.")
    a = sr.equilibrium_distance(short_range, pairs.params)  # a liquid: packed at the pair's r_eq
    n = int(math.ceil(2 * radius / a)) + 2
    x = _hex_rows(2 * n, 2 * n, a, 0.0)
    x = x - x.mean(axis=0)
    x = x[np.hypot(x[:, 0], x[:, 1]) <= radius] + np.array([0.5 * grid.lx, 0.5 * grid.ly])
    config, params, state, checked = _scheme(physics, x, _thermal(len(x), temperature, seed, dtype),
                                             dtype_, sr_substeps, force)
    theory = {"lattice_spacing": a, **harmonic_frequencies(short_range, pairs.params, a)}
    settings = dict(nx=nx, ny=ny, radius=radius, **pairs.settings, temperature=temperature, seed=seed,
                    dt=dt, sr_substeps=sr_substeps, dtype=dtype, lattice_spacing=a,
                    n_particles=len(x), force=force, **checked)
    return Scene("liquid-drop", config, params, state, settings, theory)
