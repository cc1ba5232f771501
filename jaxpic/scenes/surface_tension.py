"""Surface-tension scenes: a static Laplace drop and a capillary wave (CSF, paper eqs. 21–23).

Both fluids obey the one adiabatic law p = p0 (ρ/ρ0)^γ of the adiabatic scheme, so two fluids of
different density do not balance by gas pressure alone; as in the paper's Rayleigh–Taylor run,
a frozen-in B_z carries the difference. Its magnetic pressure B_z²/8π is built from the deposited
density so that the total pressure P = p + B_z²/8π is the scene's equilibrium on the grid:

* **laplace-drop**: a heavy disc of radius R at the box centre, ρ(r) = ρ_out + (ρ_in − ρ_out)
  (1 − tanh((r − R)/w))/2: a quiet lattice of ρ_out plus the excess on rings (``drop_loader``).
  P = P_out + (σ/R)(ρ − ρ_out)/(ρ_in − ρ_out): the Laplace jump σ/R spread like the density,
  whose discrete gradient is that of the CSF force with κ = 1/R (the same central difference),
  so what moves is the curvature error of the discrete CSF: the parasitic currents.
* **capillary-wave**: the Rayleigh–Taylor layout (``rho1`` below, ``rho2`` above, tanh interface
  at ``y_int`` of thickness ``y_size``, walls at 0 and ny), with g = 0 by default, seeded with
  the mode of the diffuse interface itself (``seed="eigenmode"``, the default) or with the RT
  velocity eigenmode of eqs. 24–25 (``seed="paper"``). The interface oscillates at the
  frequency of the diffuse-interface theory with σ (``jaxpic.theory``; the compressible one
  of the scene's layer is 0.46 % lower).
"""

from __future__ import annotations

import math

import jax.numpy as jnp
import numpy as np

from .. import surface_tension as pair_tension
from ..theory import surface_tension as st_theory
from ..grid import Grid
from ..forces.pressure import pressure_density_host
from ..interp import density
from ..schemes import Physics, Start
from ..stability import check_time_step
from ._csf import csf_physics, csf_settings, mean_density_across
from ._scene import Scene, check_dtype, check_positive, select_scheme
from ._short_range import (R_EQ_PAPER, SR_STARTS, node_force_density, relaxed_positions,
                           row_force_density, short_range_setup)
from .rayleigh_taylor import _cumulative_mass, magnetohydrostatic_bz, perturbation, row_loader, tanh_density

DEFAULT_EPSILON = 5e-3
SEEDS = ("paper", "eigenmode")
DROP_STARTS = ("paper", "balanced")  # a drop's B_z cannot be rebuilt after a relaxation by rows


def _sigma(sigma, default: float, pairs) -> float:
    """CSF's σ: ``default`` when unset, but 0 with a pair law (the scene then measures the pair
    law's own tension); a σ > 0 given together with a pair law is both, on purpose."""
    if sigma is None:
        return 0.0 if pairs.on else default
    return sigma


def _pair_theory(short_range, pairs, rho_fn, length, rho_label) -> dict:
    """The law's static σ (``jaxpic.surface_tension.static_sigma``) for the scene's theory, or {}."""
    if not pairs.on:
        return {}
    return pair_tension.static_sigma(short_range, pairs.params, rho_fn, length, rho_label)


def ring_pressure(config, params, x, species, centre, grid: Grid) -> np.ndarray:
    """The node pressure ``[nx, ny + 1]`` (zero at the centre) whose gradient balances the ring
    means of the pair force density of particles at ``x`` about ``centre``, P(r) = ∫₀^r ⟨f_r⟩ dr'
    (bins of 0.5 cells out to a law's range plus a cell inside the walls, flat beyond), plus,
    in the rows within that distance of a wall, the row means of f_y integrated from the
    interior (the outer fluid's wall layers): the drop's ``sr_start="balanced"``."""
    f = node_force_density(config, params, x, species)
    xn, yn = (np.asarray(c, np.float64) for c in grid.node_coordinates())
    dx, dy = xn - centre[0], yn - centre[1]
    r = np.hypot(dx, dy)
    fr = (f[0] * dx + f[1] * dy) / np.where(r > 0, r, 1.0)
    reach = float(config.sr_neighbors.r_cut) + 1.0
    r_max = 0.5 * min(grid.lx, grid.ly) - reach
    edges = np.arange(0.0, r_max + 0.25, 0.5)
    k = np.digitize(r.ravel(), edges) - 1
    ok = (k >= 0) & (k < len(edges) - 1)
    count = np.bincount(k[ok], minlength=len(edges) - 1)
    mean = np.bincount(k[ok], fr.ravel()[ok], minlength=len(edges) - 1) / np.maximum(count, 1)
    ring = np.concatenate([[0.0], np.cumsum(mean * np.diff(edges))])  # P at the edges
    P = np.interp(r, edges, ring)
    fy = f[1].mean(axis=0)
    y = np.arange(grid.ny + 1, dtype=float)
    wall = np.zeros_like(y)
    lo, hi = y <= reach, y >= grid.ly - reach
    cum = np.concatenate([[0.0], np.cumsum(0.5 * (fy[1:] + fy[:-1]))])  # ∫_0^y f_y
    ya, yb = int(np.max(np.nonzero(lo)[0])), int(np.min(np.nonzero(hi)[0]))
    wall[lo] = cum[lo] - cum[ya]
    wall[hi] = cum[hi] - cum[yb]
    return P + wall[None, :]


def eigenmode_velocity(x, y, *, k, amplitude, y_mode, xi_y):
    """The divergence-free velocity of an interface mode with vertical shape ξ_y(y):
    v_y = A ξ_y(y) cos(kx), v_x = −A ξ_y'(y) sin(kx)/k.

    Args:
        x, y: node coordinates (any equal shapes), cells.
        k: wavenumber, 1/cells.
        amplitude: A, c_s.
        y_mode, xi_y: the mode on its own grid ``[m]`` (``jaxpic.theory.surface_tension``).

    Returns:
        ``(vx, vy)`` of the shape of ``x``.
    """
    w = np.interp(y, y_mode, xi_y)
    dw = np.interp(y, y_mode, np.gradient(xi_y, y_mode))
    return -amplitude * np.sin(k * x) * dw / k, amplitude * np.cos(k * x) * w


def drop_density(r, rho_in, rho_out, radius, width):
    """ρ(r) of the drop, particles per cell."""
    return rho_out + 0.5 * (rho_in - rho_out) * (1.0 - np.tanh((r - radius) / width))


def _lattice(grid: Grid, ppc: int):
    """A lattice of ``ppc`` particles per cell, (sx, sy) per cell with sx·sy = ppc as square as
    possible; its CIC/TSC deposit is exactly uniform (the quiet background of the drop)."""
    sy = max(d for d in range(1, int(math.isqrt(ppc)) + 1) if ppc % d == 0)
    sx = ppc // sy
    xs = (np.arange(grid.nx * sx) + 0.5) / sx
    ys = (np.arange(grid.ny * sy) + 0.5) / sy
    x, y = np.meshgrid(xs, ys, indexing="ij")
    return np.stack([x.reshape(-1), y.reshape(-1)], axis=1)


def drop_loader(grid: Grid, rho_in, rho_out, radius, width, centre):
    """A quiet drop: a uniform lattice of ``rho_out`` (an integer) everywhere, plus the excess
    ρ − ρ_out on concentric rings (the paper's row loader in polar form).

    The rings are 1/sqrt(ρ_in) apart; each carries round(∫(ρ − ρ_out) dA) of its annulus at its
    mass-weighted radius, alternate rings turned by half a spacing, out to where the annuli
    hold no particle. The excess vanishes far from the rim, so nothing is clipped at the box
    edges and the outer fluid is exactly uniform on the grid.

    Returns:
        positions ``[n, 2]`` (float64 NumPy).
    """
    excess = lambda r: drop_density(r, rho_in, rho_out, radius, width) - rho_out  # noqa: E731
    dr = 1.0 / math.sqrt(max(rho_in, rho_out))
    pts, i, a = [], 0, 0.0
    while a < radius or excess(a) * 2.0 * math.pi * a * dr >= 0.5:
        r = np.linspace(a, a + dr, 33)
        dm = excess(r) * 2.0 * math.pi * r
        mass = np.trapezoid(dm, r)
        n = round(mass)
        if n > 0:
            ring = np.trapezoid(dm * r, r) / mass
            phi = (np.arange(n) + 0.5 * (i % 2)) * 2.0 * math.pi / n
            pts.append(np.stack([centre[0] + ring * np.cos(phi), centre[1] + ring * np.sin(phi)], 1))
        i, a = i + 1, a + dr
    return np.concatenate([_lattice(grid, int(rho_out))] + pts)


def laplace_drop(
    *,
    nx: int = 48,
    ny: int = 48,
    radius: float = 12.0,
    width: float = 1.0,
    rho_in: float = 12.0,
    rho_out: int = 4,
    sigma: float | None = None,
    epsilon: float = DEFAULT_EPSILON,
    csf_iteration: str = "explicit",
    csf_smoothing: int = 4,
    short_range: str = "none",
    sr_coupling: str = "grid",
    sr_amplitude: float = 1.0,
    r_eq: float = R_EQ_PAPER,
    sr_cut: float = 2.0,
    sr_skin: float = 0.3,
    sr_format: str = "ordered",
    sr_start: str = "paper",
    sr_cross: float = 0.0,
    pm_min: float = 1.0,
    dt: float = 0.05,
    gamma: float = 5.0 / 3.0,
    nu: float = 0.0,
    shape: str = "cic",
    dtype: str = "float32",
    force: bool = False,
    pressure_filter: str = "none",
) -> Scene:
    """A static heavy drop at the box centre: the Laplace pressure test of CSF, or of a pair law.

    Args:
        nx, ny: grid cells (x periodic, walls at y = 0 and ny).
        radius: drop radius R (where ρ is halfway), cells.
        width: tanh thickness w of the rim, cells.
        rho_in, rho_out: densities inside and outside, particles per cell; ``rho_out`` is an
            integer (the outer fluid is a quiet lattice) and ``rho_in`` > ``rho_out``.
        sigma: CSF surface tension σ, (particles/cell) c_s² Δ; default 1, but 0 with a pair law
            (``short_range`` set: the drop is then held by the pair force alone); a σ > 0 given
            with a pair law adds CSF to it.
        epsilon: threshold of eq. 22 in units of the jump per cell (``jaxpic.forces.csf``).
        csf_iteration: ``"explicit"`` (the adiabatic scheme has no inner iteration).
        csf_smoothing: 1-2-1 passes on the density before n̂ and κ.
        short_range, sr_coupling, sr_amplitude, r_eq, sr_cut, sr_skin, sr_format, sr_cross: the
            pair law, as for ``rayleigh_taylor`` (same defaults and checks); with ``sr_cross`` χ > 0
            the particles inside r < R are labelled 1, those outside 0, and unlike pairs count
            1 + χ times.
        sr_start: ``"paper"`` (B_z holds the gas and CSF only) or ``"balanced"`` (B_z also
            balances the ring means of the loaded particles' pair force density about the
            centre, and the row means in the outer fluid's wall layers: ``ring_pressure``).
        pm_min: the smallest magnetic pressure B_z²/8π anywhere (sets the field level).
        dt, gamma, nu, shape, dtype, force: as for ``rayleigh_taylor``.
        pressure_filter: ``"none"`` (the paper's) or ``"compensated"``: the adiabatic scheme's
            gas pressure from ρ filtered at the grid scale (``jaxpic.forces.pressure.pressure_density``;
            a pair liquid's self-heating, docs/sweeps-and-fits.md #liquid-heating); B_z
            balances the filtered pressure.

    The theory holds ``pressure_jump`` σ/R and ``capillary_velocity`` (σ/(⟨ρ⟩R))^{1/2}, the scale
    of parasitic currents, at ``sigma`` = CSF's σ plus, with a pair law, its static σ
    (``sigma_static`` = ``sigma_static_gradient`` + ``sigma_static_cross``,
    ``jaxpic.surface_tension.static_sigma`` on the radial profile, flat-interface form, labels
    switching at ρ(R)). Measure the jump with ``jaxpic.surface_tension.drop_pressure_jump``: it
    counts the pair (virial) pressure as well as the grid's p + B_z²/8π.
    """
    dt_ = check_dtype(dtype)
    check_positive(radius=radius, width=width, rho_in=rho_in, rho_out=rho_out, gamma=gamma)
    if not (isinstance(rho_out, int) and rho_out >= 1):
        raise ValueError(f"rho_out must be an integer >= 1 (a quiet lattice); got {rho_out!r}.")
    if not rho_in > rho_out:
        raise ValueError(f"rho_in must exceed rho_out (a heavy drop); got {rho_in!r} <= {rho_out!r}.")
    if not radius + 3 * width < 0.5 * min(nx, ny):
        raise ValueError(f"radius + 3 width must stay inside the box (< {0.5 * min(nx, ny):g}); "
                         f"got radius={radius!r}, width={width!r}.")
    if not (np.isfinite(pm_min) and pm_min >= 0):
        raise ValueError(f"pm_min must be a finite number >= 0; got {pm_min!r}.")
    if sr_start not in DROP_STARTS:
        raise ValueError(f"sr_start must be one of {', '.join(DROP_STARTS)} for the drop; got {sr_start!r}.")
    grid = Grid(nx, ny)
    pairs = short_range_setup(grid, dt_, short_range=short_range, sr_coupling=sr_coupling,
                              sr_amplitude=sr_amplitude, r_eq=r_eq, sr_cut=sr_cut, sr_skin=sr_skin,
                              sr_format=sr_format, sr_cross=sr_cross)
    sigma = _sigma(sigma, 1.0, pairs)
    centre = (0.5 * grid.lx, 0.5 * grid.ly)
    x0 = drop_loader(grid, rho_in, rho_out, radius, width, centre)
    inside = np.hypot(x0[:, 0] - centre[0], x0[:, 1] - centre[1]) < radius
    species = jnp.asarray(inside, dt_) if sr_cross > 0 else None  # the fluid's label: 1 inside
    rho_mean = len(x0) / (grid.lx * grid.ly)
    csf, extra = csf_physics(sigma=sigma, epsilon=epsilon, csf_iteration=csf_iteration,
                             csf_smoothing=csf_smoothing, jump=rho_in - rho_out,
                             mean_density=mean_density_across(rho_in, rho_out), dt=dt, force=force)
    physics = Physics(grid=grid, shape=shape, field="z", dt=dt, g=0.0, nu=nu,
                      eos=(gamma, rho_mean / gamma, rho_mean), csf=csf, pairs=pairs if pairs.on else None)
    config, params = select_scheme().create(physics, dt_, pressure_filter=pressure_filter)
    x = jnp.asarray(x0, dt_)
    rho = np.asarray(density(grid, x, config.shape), np.float64)
    p = (rho_mean / gamma) * (pressure_density_host(rho, pressure_filter) / rho_mean) ** gamma
    jump = sigma / radius
    P = jump * (rho - rho_out) / (rho_in - rho_out)  # + P_out below
    if pairs.on and sr_start == "balanced":
        P = P + ring_pressure(config, params, x, species, centre, grid)
    pm = P - p
    pm += pm_min - pm.min()
    bz = np.sqrt(8.0 * math.pi * pm)
    fast = np.sqrt((gamma * p + bz**2 / (4.0 * math.pi)) / np.where(rho > 0, rho, np.inf))
    limits = check_time_step(dt, float(fast.max()), force=force) | {"force": force}
    state = config.init(Start(x=x, v=jnp.zeros_like(x), b=bz[None], species=species, dtype=dt_), params)
    static = _pair_theory(short_range, pairs, lambda r: drop_density(r, rho_in, rho_out, radius, width),
                          0.5 * min(grid.lx, grid.ly), 0.5 * (rho_in + rho_out))
    sigma_total = sigma + static.get("sigma_static", 0.0)
    theory = {"pressure_jump": st_theory.laplace_jump(sigma_total, radius), "sigma": sigma_total,
              "capillary_velocity": math.sqrt(abs(sigma_total) / (mean_density_across(rho_in, rho_out) * radius)),
              **static, **extra}
    settings = dict(nx=nx, ny=ny, radius=radius, width=width, rho_in=rho_in, rho_out=rho_out,
                    **csf_settings(sigma, epsilon, csf_iteration, csf_smoothing),
                    **pairs.settings, sr_start=sr_start, pm_min=pm_min,
                    dt=dt, gamma=gamma, nu=nu, shape=config.shape.value, dtype=dtype,
                    pressure_filter=pressure_filter, n_particles=len(x0), **limits)
    equilibrium = {"density": rho, "pressure": p, "bz": bz, "total_pressure": p + pm,
                   "centre": np.asarray(centre)}
    return Scene("laplace-drop", config, params, state, settings, theory, equilibrium)


def capillary_wave(
    *,
    nx: int = 32,
    ny: int = 32,
    rho1: float = 12.3,
    rho2: float = 3.0,
    y_int: float = 16.0,
    y_size: float = 2.0,
    g: float = 0.0,
    sigma: float | None = None,
    epsilon: float = DEFAULT_EPSILON,
    csf_iteration: str = "explicit",
    csf_smoothing: int = 4,
    csf_filter: str = "compensated",
    short_range: str = "none",
    sr_coupling: str = "grid",
    sr_amplitude: float = 1.0,
    r_eq: float = R_EQ_PAPER,
    sr_cut: float = 2.0,
    sr_skin: float = 0.3,
    sr_format: str = "ordered",
    sr_start: str = "paper",
    sr_relax_steps: int = 400,
    sr_cross: float = 0.0,
    mode: int = 1,
    amplitude: float = 0.02,
    seed: str = "eigenmode",
    pm_top: float = 1.0,
    dt: float = 0.1,
    gamma: float = 5.0 / 3.0,
    nu: float = 0.02,
    shape: str = "cic",
    dtype: str = "float32",
    n_row: int | None = None,
    force: bool = False,
) -> Scene:
    """A standing capillary(-gravity) wave on the RT layout.

    The defaults are those measured to keep the wave clean over two periods and within 3 % of
    its frequency (README "surface tension"): the diffuse mode as seed, ν = 0.02 (at ν = 0 a
    noise at ω ≈ 0.3, there without CSF too, swamps the wave within half a period), the
    compensated filter (the plain one lowers ω by 1.9 %).

    Args:
        nx, ny, rho1, rho2, y_int, y_size, mode, amplitude, dt, gamma, nu, shape, dtype, n_row, force:
            as for ``rayleigh_taylor`` (``rho1`` below, ``rho2`` above; either may be heavier:
            heavy on top with g > 0 is RT with surface tension; ``nu`` defaults to 0.02 here).
        g: gravity along −y (default 0: a pure capillary wave).
        sigma, epsilon, csf_iteration, csf_smoothing: the CSF force (see ``laplace_drop``; σ
            defaults to 5, but to 0 with a pair law).
        short_range, sr_coupling, sr_amplitude, r_eq, sr_cut, sr_skin, sr_format, sr_start, sr_relax_steps, sr_cross:
            the pair law and its start, as for ``rayleigh_taylor`` (same defaults and checks; its
            ``sr_start="liquid"`` is RT's alone); with ``sr_cross`` χ > 0 the particles loaded above ``y_int`` are labelled 1 (upper
            fluid), those below 0.
        csf_filter: ``"binomial"`` (the ``csf_smoothing`` 1-2-1 passes, which take the mode's
            curvature down by cos^{2s}(kΔ/2), 0.962 for m = 1 here) or ``"compensated"`` (one
            more pass in x that restores it to O(k⁴), 0.9991; ``jaxpic.forces.csf``).
        seed: ``"paper"`` (eqs. 24–25: the sharp interface's RT mode bridged across the layer)
            or ``"eigenmode"`` (the diffuse-interface mode of the theory, v_y = A ξ_y cos kx).
            The paper's seed puts 11 % of its kinetic energy into the slower internal modes of
            the diffuse layer (ω = 0.018, 0.012, ... for the default scene), which beat with the
            wave (a fitted ω +0.4 %, twice the misfit); the eigenmode excites the one mode.
        pm_top: magnetic pressure at the top wall above the least that keeps B_z² >= 0.

    The theory holds ``sigma``, the σ it is computed at: CSF's plus, with a pair law, the law's
    static σ (``sigma_static`` = ``sigma_static_gradient`` + ``sigma_static_cross``,
    ``jaxpic.surface_tension.static_sigma`` on the tanh profile, labels switching at its
    midpoint density; 0 where that is negative: a repulsive law's like pairs alone), ``mu`` and
    ``density_jump`` (ω² = (σk²/[ρ] − g)μ, [ρ] between the walls: how ω reads as σ), ``frequency``
    (rad per unit time) of the diffuse interface between walls
    with σ (``jaxpic.theory.surface_tension.capillary_wave``, incompressible; 0 if the mode
    grows), ``frequency_compressible`` (the same mode of this scene's compressible, B_z-held
    layer: ``capillary_wave_compressible``, 0.46 % lower by default), ``frequency_sharp``
    (sharp interface, same walls) and, only if the mode is unstable, ``growth_rate``.
    """
    dt_ = check_dtype(dtype)
    check_positive(rho1=rho1, rho2=rho2, y_size=y_size, gamma=gamma, amplitude=amplitude)
    if rho1 == rho2:
        raise ValueError(f"rho1 and rho2 must differ; got {rho1!r} for both.")
    if not 0 < y_int < ny:
        raise ValueError(f"y_int must lie inside (0, ny={ny}); got {y_int!r}.")
    if not (isinstance(mode, int) and 1 <= mode <= nx // 2):
        raise ValueError(f"mode must be an integer in [1, nx/2 = {nx // 2}]; got {mode!r}.")
    if not (np.isfinite(g) and g >= 0):
        raise ValueError(f"g must be a finite number >= 0 (gravity points along -y); got {g!r}.")
    if not (np.isfinite(pm_top) and pm_top >= 0):
        raise ValueError(f"pm_top must be a finite number >= 0; got {pm_top!r}.")
    if seed not in SEEDS:
        raise ValueError(f"seed must be one of {', '.join(SEEDS)}; got {seed!r}.")
    if sr_start not in SR_STARTS:
        raise ValueError(f"sr_start must be one of {', '.join(SR_STARTS)}; got {sr_start!r}.")
    if not (isinstance(sr_relax_steps, int) and sr_relax_steps >= 1):
        raise ValueError(f"sr_relax_steps must be an integer >= 1; got {sr_relax_steps!r}.")
    grid = Grid(nx, ny)
    pairs = short_range_setup(grid, dt_, short_range=short_range, sr_coupling=sr_coupling,
                              sr_amplitude=sr_amplitude, r_eq=r_eq, sr_cut=sr_cut, sr_skin=sr_skin,
                              sr_format=sr_format, sr_cross=sr_cross)
    sigma = _sigma(sigma, 5.0, pairs)
    static = _pair_theory(short_range, pairs, lambda y: tanh_density(y, rho1, rho2, y_int, y_size),
                          grid.ly, 0.5 * (rho1 + rho2))
    sigma_total = max(sigma + static.get("sigma_static", 0.0), 0.0)  # (like pairs alone: κ < 0)
    k = 2.0 * math.pi * mode / grid.lx
    wave = st_theory.capillary_wave(k, sigma_total, rho1, rho2, y_int, y_size, grid.ly, g=g)
    if n_row is None:  # square packing of the lighter fluid: rows < 1 cell apart in both
        n_row = 2 * max(1, round(grid.lx * math.sqrt(2.0 * min(rho1, rho2)) / 2))
    x0, n_row = row_loader(grid, rho1, rho2, y_int, y_size, n_row)
    species = jnp.asarray(x0[:, 1] > y_int, dt_) if sr_cross > 0 else None  # 1: the upper fluid
    rho_mean = _cumulative_mass(grid.ly, rho1, rho2, y_int, y_size) / grid.ly
    csf, extra = csf_physics(sigma=sigma, epsilon=epsilon, csf_iteration=csf_iteration,
                             csf_smoothing=csf_smoothing, jump=rho2 - rho1,
                             mean_density=mean_density_across(rho1, rho2), dt=dt,
                             csf_filter=csf_filter, force=force)
    physics = Physics(grid=grid, shape=shape, field="z", dt=dt, g=g, nu=nu,
                      eos=(gamma, rho_mean / gamma, rho_mean), csf=csf, pairs=pairs if pairs.on else None)
    config, params = select_scheme().create(physics, dt_)
    x = jnp.asarray(x0, dt_)

    def balance(x, force_rows=None):  # B_z at the least level that keeps B_z² >= 0, plus pm_top
        rho = np.asarray(density(grid, x, config.shape), np.float64)
        p = (rho_mean / gamma) * (rho / rho_mean) ** gamma
        bz0, _ = magnetohydrostatic_bz(rho, p, g, 1e9, force_rows)  # any level: find the least one
        need = 1e9 - (bz0**2 / (8.0 * math.pi)).min()
        return (rho, p, *magnetohydrostatic_bz(rho, p, g, need + pm_top, force_rows))

    rho, p, bz, P = balance(x)
    if pairs.on and sr_start == "relaxed":  # as rayleigh_taylor: settle, then rebuild B_z
        x = relaxed_positions(config, params, x, jnp.asarray(bz[None], dt_), sr_relax_steps, species=species)
    if pairs.on and sr_start in ("balanced", "relaxed"):
        rho, p, bz, P = balance(x, np.asarray(row_force_density(config, params, x, species), np.float64))
    fast = np.sqrt((gamma * p + bz**2 / (4.0 * math.pi)) / np.where(rho > 0, rho, np.inf))
    limits = check_time_step(dt, float(fast.max()), force=force) | {"force": force}

    xn, yn = np.meshgrid(np.arange(nx), np.arange(ny + 1), indexing="ij")
    if seed == "paper":
        vx, vy = perturbation(xn, yn, mode=mode, amplitude=amplitude, y_int=y_int, y_size=y_size,
                              lx=grid.lx, ly=grid.ly)
    else:
        vx, vy = eigenmode_velocity(xn, yn, k=k, amplitude=amplitude, y_mode=wave.y, xi_y=wave.xi_y)
    vy[:, 0] = vy[:, -1] = 0.0
    state = config.init(Start(x=x, v_nodes=np.stack([vx, vy]), b=bz[None], species=species, dtype=dt_),
                        params)
    compressible = st_theory.capillary_wave_compressible(
        k, sigma_total, rho1, rho2, y_int, y_size, grid.ly, pm_top=pm_top, gamma=gamma, rho0=rho_mean,
        p0=rho_mean / gamma, g=g)
    theory = {"frequency": wave.frequency, "frequency_compressible": compressible,
              "frequency_sharp": wave.frequency_sharp, "sigma": sigma_total, "mu": wave.mu,
              "density_jump": float(np.diff(tanh_density(np.array([0.0, grid.ly]), rho1, rho2, y_int, y_size))[0]),
              **static, **extra}
    if wave.growth_rate > 0:  # heavy on top with g > σk²/[ρ]: RT with tension
        theory |= {"growth_rate": wave.growth_rate, "growth_rate_classical": math.sqrt(
            max(st_theory.sharp_gamma2(k, g, rho1, rho2, y_int, grid.ly - y_int, sigma_total), 0.0))}
    settings = dict(nx=nx, ny=ny, rho1=rho1, rho2=rho2, y_int=y_int, y_size=y_size, g=g,
                    **csf_settings(sigma, epsilon, csf_iteration, csf_smoothing),
                    csf_filter=csf_filter, **pairs.settings, sr_start=sr_start,
                    sr_relax_steps=sr_relax_steps, mode=mode, amplitude=amplitude, seed=seed,
                    pm_top=pm_top, dt=dt, gamma=gamma, nu=nu,
                    shape=config.shape.value, dtype=dtype, n_row=n_row, n_particles=len(x0),
                    **limits)
    equilibrium = {"y": np.arange(ny + 1, dtype=float), "density": rho.mean(axis=0),
                   "pressure": p.mean(axis=0), "bz": bz.mean(axis=0), "total_pressure": P}
    return Scene("capillary-wave", config, params, state, settings, theory, equilibrium, mode)
