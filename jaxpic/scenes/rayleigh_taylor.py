"""The paper's Rayleigh–Taylor run (§III): heavy fluid on light, held up by an inhomogeneous B_z.

Density ρ(y) = (ρ1+ρ2)/2 + (ρ2−ρ1)/2 tanh((y − y_int)/y_size), ρ1 = 3 below, ρ2 = 12.3 above,
gravity −g ŷ, x periodic, walls at y = 0 and y = ny. Both fluids obey p = p0 (ρ/ρ0)^γ, so gas
pressure alone cannot hold the heavy fluid up: the magnetic pressure B_z²/8π does, from the
balance d/dy (p + B_z²/8π) = −ρ g. That balance is built here from the density *as the code
deposits it*, with the same central difference the scheme uses, so the start is quiet.

The balance leaves one constant free, the magnetic pressure at the top wall ``pm_top``. It sets
the fast speed c² = (γ p + B_z²/4π)/ρ, and so the bulk interchange instability of each uniform
but pressure-stratified layer (N² = −g²/c², growth up to g/c at short wavelength, seeded by
particle noise). The default ``pm_top = 24`` (``jaxpic.theory.DEFAULT_PM_TOP``, about the
weight of the whole column, g ∫ρ dy = 24.5) raises the slowest fast speed, at the top of the
heavy layer, from 1.17 c_s (a field vanishing at the top wall) to 2.30 c_s. That caps the bulk
growth at max g/c = 0.022 at any wavelength (0.015 at m = 1), well below the m = 1 interface
rate 0.048, while the fastest speed (6.2 c_s) stays far inside the CFL limit at Δt = 0.05.
"""

from __future__ import annotations

import dataclasses
import math
import warnings

import jax.numpy as jnp
import numpy as np

from .. import theory
from ..balance import total_pressure_rows_host
from ..forces.pressure import pressure_density_host
from ..grid import Grid
from ..interp import Shape, density
from ..schemes import Physics, Start
from ..stability import (GROWTH_STEP, AdaptedDefaults, LimitWarning, check_amplitude,
                         check_direct_lattice, check_energy_scene, check_growth_step,
                         check_incompressible_time_step, check_interface, check_mode,
                         check_near_cutoff, check_particles, check_relaxation, check_time_step,
                         theory_caveats)
from ._csf import csf_physics, csf_settings, mean_density_across
from ._liquid import MELT_BAND, MELT_EVERY, check_liquid_start, melt, melt_blocks
from ._scene import Scene, check_dtype, check_positive, finish, scheme_knobs, scheme_settings, select_scheme
from ._short_range import (R_EQ_PAPER, SR_STARTS, check_pair_step, relaxed_positions,
                           row_force_density, short_range_setup)


def tanh_density(y, rho1, rho2, y_int, y_size):
    """The paper's density profile, particles per cell."""
    return 0.5 * (rho1 + rho2) + 0.5 * (rho2 - rho1) * np.tanh((y - y_int) / y_size)


def _cumulative_mass(y, rho1, rho2, y_int, y_size):
    """∫_0^y ρ dy' (particles per unit x length), analytic for the tanh profile."""
    lc = lambda s: np.logaddexp(s, -s) - math.log(2.0)  # log cosh, overflow-free  # noqa: E731
    return 0.5 * (rho1 + rho2) * y + 0.5 * (rho2 - rho1) * y_size * (
        lc((y - y_int) / y_size) - lc(-y_int / y_size)
    )


def row_loader(grid: Grid, rho1, rho2, y_int, y_size, n_row=None):
    """The paper's quiet start: rows of constant x spacing, row spacing ∝ 1/ρ, alternate
    particles lifted half a row.

    Rows are placed by the cumulative mass, so each row carries the same number of particles:
    base rows at mass coordinate (r + 1/4), lifted particles at (r + 3/4) row masses. The x
    spacing defaults to the dense region's square packing, s_x = 1/sqrt(2 ρ2) (lifted and
    unlifted particles then form a square lattice of side 1/sqrt(ρ2) there, as the paper says).

    Returns:
        positions ``[n, 2]`` (float64 NumPy), and the number of particles per row.
    """
    if n_row is None:
        n_row = 2 * max(1, round(grid.lx * math.sqrt(2.0 * rho2) / 2))
    if n_row < 2 or n_row % 2:
        raise ValueError(f"n_row must be an even integer >= 2; got {n_row!r}.")
    s_x = grid.lx / n_row
    total = _cumulative_mass(grid.ly, rho1, rho2, y_int, y_size)
    n_rows = max(1, round(total * s_x))
    y_fine = np.linspace(0.0, grid.ly, 200_001)
    m_fine = _cumulative_mass(y_fine, rho1, rho2, y_int, y_size) / total * n_rows
    lift = np.arange(n_row) % 2
    m = np.arange(n_rows)[:, None] + 0.25 + 0.5 * lift[None, :]
    y = np.interp(m, m_fine, y_fine)
    x = np.broadcast_to((np.arange(n_row) + 0.5) * s_x, y.shape)
    return np.stack([x.reshape(-1), y.reshape(-1)], axis=1), n_row


HEX_Y_SIZE_MAX = 1.0  # cells: the widest tanh the hexagonal loader takes for a sharp step
HEX_EXACT_TOL = 1e-3  # particles a row: how near an integer lx·√(√3/2 ρ) must be to be taken as n


def _hex_block(lx, height, rho):
    """One fluid's hexagonal lattice for a layer ``height`` cells high: ``(n, rows, a)``.

    The row closes on ``lx`` (``n`` particles, spacing a = lx/n) and the rows lie exactly
    √3/2 a apart, so the lattice is exactly hexagonal at the density 2/(√3 a²). ``n`` and
    ``rows`` minimise |ln(n·rows/(ρ·lx·height))| + |ln(rows·√3/2·a/height)|: the layer's
    particle count against the profile's mass, and the block's height against the layer's.

    Where ρ is a lattice density of ``lx``, i.e. lx·√(√3/2 ρ) lies within ``HEX_EXACT_TOL`` of an
    integer n0 (``hex_lattice_density``), ``n`` is n0 itself and only ``rows`` is chosen (the
    nearest to the layer's height): the lattice then has ρ's density, and with n0 a multiple of
    the cells along x it repeats in every cell. The cost above alone can pull such an n off by
    one (j = 2 on 32 cells in a layer 8 cells high: 63 a row, not 64).
    """
    def cost(n):
        h = 0.5 * math.sqrt(3.0) * lx / n
        rows = max(1, round(height / h))
        return abs(math.log(n * rows / (rho * lx * height))) + abs(math.log(rows * h / height)), n, rows

    n0 = lx * math.sqrt(0.5 * math.sqrt(3.0) * rho)  # lx / a at the exact density
    if round(n0) >= 1 and abs(n0 - round(n0)) < HEX_EXACT_TOL:
        n = int(round(n0))
        return n, max(1, round(height / (0.5 * math.sqrt(3.0) * lx / n))), lx / n
    _, n, rows = min(cost(n) for n in range(max(1, math.floor(n0) - 3), math.ceil(n0) + 4))
    return n, rows, lx / n


def hex_lattice_density(j):
    """Particles per cell of the hexagonal lattice with ``j`` particles per cell along a row
    (a = 1/j cells, rows √3/2 a apart): 2 j²/√3; j = 1, 2, 3 → 1.1547, 4.6188, 10.392. With
    integer j the lattice repeats in every cell along x, so its deposit has no x-ripple."""
    return 2.0 * j * j / math.sqrt(3.0)


def hex_loader(grid: Grid, rho1, rho2, y_int, y_size):
    """Each fluid on its own hexagonal lattice at its own density, for a sharp step at ``y_int``.

    The light fluid fills [0, y_int], the heavy one [y_int, ly]. In each layer (height L cells,
    density ρ particles per cell, unit particle mass as everywhere in the scene) the rows hold
    ``n`` particles at a = lx/n cells (periodic: the row closes on lx), lie √3/2 a apart and every
    other row is shifted by a/2, so every particle has six nearest neighbours at a: an exact
    hexagonal lattice at the density 2/(√3 a²). ``n`` and the row count are chosen by
    ``_hex_block``. The block of rows is centred in its layer, so the gaps to the wall and to the
    interface are equal, (L − (rows − 1)·√3/2 a)/2 cells: half a row where rows·√3/2 a = L.
    Since n and rows are integers, neither the lattice density nor the layer's mass per column
    (n·rows/lx against ρ L) is exactly the profile's; ``info`` says by how much.

    Only a sharp step is loaded: ``y_size`` (cells) above ``HEX_Y_SIZE_MAX`` is refused.

    Returns:
        positions ``[n, 2]`` (float64 NumPy, light fluid first), and ``info``: per fluid
        (``"light"``, ``"heavy"``) n per row, rows, a and row spacing (cells), lattice density
        and mass per column against the profile's (relative), the wall and interface gaps over
        half a row spacing.
    """
    if not y_size <= HEX_Y_SIZE_MAX:
        raise ValueError(f"loader='hex' loads a sharp density step: y_size must be <= "
                         f"{HEX_Y_SIZE_MAX:g} cell; got y_size={y_size!r}. Use loader='rows' for a "
                         "graded interface.")
    lx = grid.lx
    parts, info = [], {}
    for name, rho, y0, height in (("light", rho1, 0.0, y_int), ("heavy", rho2, y_int, grid.ly - y_int)):
        n, rows, a = _hex_block(lx, height, rho)
        h = 0.5 * math.sqrt(3.0) * a
        gap = 0.5 * (height - (rows - 1) * h)
        i, j = np.meshgrid(np.arange(n), np.arange(rows), indexing="xy")
        x = (i + 0.5 + 0.5 * (j % 2)) * a
        y = y0 + gap + j * h
        parts.append(np.stack([x.reshape(-1), y.reshape(-1)], axis=1))
        info[name] = dict(n_row=n, rows=rows, a=a, dy=h,
                          density_error=2.0 / (math.sqrt(3.0) * a * a) / rho - 1.0,
                          mass_error=n * rows / (rho * lx * height) - 1.0, gap_over_half_row=gap / (0.5 * h))
    return np.concatenate(parts), info


LOADERS = ("rows", "hex")
RT_STARTS = SR_STARTS + ("liquid",)  # the liquid start: the balanced one melted (``_liquid``)
LIQUID_SIGMA_CAVEAT = (
    "sr_start='liquid': the theory's pair σ (sigma_static, growth_rate_pair_sigma) is the cold "
    "profile's mean field; the running thermal interface's own σ measured about 0.4 of it for "
    "the quiet-hex law (the labels' σ 0.039–0.055 by the virial, growth and capillary-wave routes "
    "at T = 3e-4 and 1e-3, against their static 0.1195: docs/sweeps-and-fits.md #thermal-tension, "
    "#thermal-capillary); measure it with liquid_tension.running_sigma on the flat interface, or "
    "set χ for a target σ with jaxpic fit (docs #liquid-fit). Its thermal noise grows as well: the "
    "growth is read on the seeded run less "
    "its unseeded twin (amplitude=0, same sr_melt_seed), as jaxpic run and sweep do "
    "(diagnostics.measure_twin_growth)")
LIQUID_HEATING_CAVEAT = (
    "sr_start='liquid' with pressure_filter='none': the pair liquid heats itself through the grid "
    "(its short-range order aliased onto the gas pressure: T ×50–170 in 90 units at g ≈ 0 with "
    "TSC, more with CIC; docs/sweeps-and-fits.md #liquid-heating); for a long run at rest set "
    "pressure_filter='compensated' with shape='tsc'")


def perturbation(x, y, *, mode, amplitude, y_int, y_size, lx, ly):
    """Fluid velocity of eqs. 24–25 (an incompressible RT eigenmode of sharp-interface shape).

    The lower branch of v_fy is taken as +A cos(kx) sinh(ky)/sinh(k y_int): with v_x as printed
    in eq. 24 this is what makes the flow divergence-free and v_y continuous (eq. 25 prints a
    minus sign). Inside the layer v_y = cos(kx) q(y), with q the cubic Hermite bridge matching
    v_y and ∂_y v_y at both edges, and v_x = −sin(kx) q′(y)/k (so ∇·v = 0; this is eq. 24's p).
    """
    k = 2.0 * math.pi * mode / lx
    lo, hi = y_int - 0.5 * y_size, y_int + 0.5 * y_size
    s_lo, s_hi = math.sinh(k * y_int), math.sinh(k * (ly - y_int))

    def lower(yy):
        return amplitude * np.sinh(k * yy) / s_lo, amplitude * k * np.cosh(k * yy) / s_lo

    def upper(yy):
        return amplitude * np.sinh(k * (ly - yy)) / s_hi, -amplitude * k * np.cosh(k * (ly - yy)) / s_hi

    (q0, d0), (q1, d1) = lower(lo), upper(hi)
    h = hi - lo
    s = np.clip((y - lo) / h, 0.0, 1.0)
    h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
    q = h00 * q0 + h10 * h * d0 + h01 * q1 + h11 * h * d1
    dq = ((6 * s**2 - 6 * s) * q0 + (3 * s**2 - 4 * s + 1) * h * d0 + (-6 * s**2 + 6 * s) * q1
          + (3 * s**2 - 2 * s) * h * d1) / h
    (ql, dl), (qu, du) = lower(y), upper(y)
    qy = np.where(y < lo, ql, np.where(y > hi, qu, q))
    dqy = np.where(y < lo, dl, np.where(y > hi, du, dq))
    return -np.sin(k * x) * dqy / k, np.cos(k * x) * qy


def seed_nodes(grid: Grid, *, mode, amplitude, y_int, y_size):
    """The node velocity field ``[2, nx, ny + 1]`` (float64 NumPy) of eqs. 24–25, v_y = 0 on the
    wall rows."""
    xn, yn = np.meshgrid(np.arange(grid.nx), np.arange(grid.ny + 1), indexing="ij")
    vx, vy = perturbation(xn, yn, mode=mode, amplitude=amplitude, y_int=y_int, y_size=y_size,
                          lx=grid.lx, ly=grid.ly)
    vy[:, 0] = vy[:, -1] = 0.0
    return np.stack([vx, vy])


def magnetohydrostatic_bz(rho, p, g, pm_top, force_rows=None):
    """B_z on the nodes from the discrete balance (P_{j+1} − P_{j−1})/2 = −g ρ̄_j + f̄_j.

    ``rho`` and ``p`` are node arrays ``[nx, ny + 1]``; ρ̄ is the row average. ``force_rows``
    ``[ny + 1]`` is an extra upward force density per row f̄_j (the balanced start's row-mean
    short-range force), zero by default. P_j is integrated down from the top wall,
    P_ny = p̄_ny + pm_top, with the first step by the trapezoid rule. B_z²/8π = P_j − p_ij node
    by node, so the total pressure is exactly uniform along x.

    Returns:
        (B_z ``[nx, ny + 1]``, total pressure rows P ``[ny + 1]``).
    """
    rho_row = rho.mean(axis=0)
    ny = rho.shape[1] - 1
    load = g * rho_row - (0.0 if force_rows is None else np.asarray(force_rows))
    P = total_pressure_rows_host(p[:, ny].mean() + pm_top, load)
    pm = P[None, :] - p
    if np.min(pm) < 0:
        raise ValueError(
            f"pm_top = {pm_top!r} leaves a negative magnetic pressure (min {np.min(pm):.3g}): "
            "raise pm_top so that B_z² >= 0 everywhere."
        )
    return np.sqrt(8.0 * math.pi * pm), P


# forces="energy" on this scene (docs/energy.md): with CIC the start cannot balance and the
# mode never grows cleanly; with TSC and no relaxation it grows 40 % slow (the interchange of
# particles that carry their own flux); TSC with ν = 0.5 of order 3 gives −1.3 % (m = 1).
ENERGY_DEFAULTS = {"shape": "tsc", "nu": 0.5, "nu_order": 3}


def scheme_defaults(cls, shape, nu, knobs):
    """``(shape, nu, knobs, adapted)``: CIC and ν = 0 where unset, but for the energy scheme
    ``ENERGY_DEFAULTS`` (warned about, and listed in ``adapted``); an energy run with CIC or
    without relaxation set on purpose is warned about."""
    if getattr(cls, "FORCES", None) != "energy":
        return "cic" if shape is None else shape, 0.0 if nu is None else nu, knobs, ""
    given = {"shape": shape, "nu": nu, "nu_order": knobs.get("nu_order")}
    taken = {k: v for k, v in ENERGY_DEFAULTS.items() if given[k] is None}
    chosen = given | taken
    adapted = ", ".join(f"{k}={v!r}" for k, v in taken.items())
    if adapted:
        warnings.warn(f"forces='energy' on rayleigh-taylor takes {adapted} (unset): with CIC its "
                      "start cannot balance and without relaxation the mode grows 40 % slow "
                      "(docs/energy.md); set them to override.", AdaptedDefaults, stacklevel=3)
    if chosen["shape"] != "tsc" or chosen["nu"] == 0:
        warnings.warn(f"forces='energy' with shape={chosen['shape']!r}, nu={chosen['nu']!r} on "
                      "rayleigh-taylor: measured, CIC gives no growth and no relaxation a rate "
                      "40 % below theory; shape='tsc', nu=0.5, nu_order=3 is within 2 %.",
                      LimitWarning, stacklevel=3)
    return chosen["shape"], chosen["nu"], knobs | {"nu_order": chosen["nu_order"]}, adapted


def liquid_start(config, params, state, start, *, fluid, temperature, n_blocks, seed):
    """The liquid start (``_liquid.melt``) of the balanced ``state`` built from ``start``: the
    melted positions, B_z and velocities, the seed of ``start.v_nodes`` gathered at the melted
    positions and added, t and step 0, a fresh neighbour list. Returns ``(state, start, settings)``:
    the start it was built from and what the settings record of the melt: T, melt time, steps,
    seed, the thermostat's band and period, the temperature before the last rescale of all
    particles (their mean removed) and of each fluid (its own mean removed), c_s², and each
    fluid's rms displacement from its loaded site (cells)."""
    melted, record = melt(config, params, state, temperature=temperature, n_blocks=n_blocks,
                          seed=seed, fluid=fluid)
    start = dataclasses.replace(start, x=melted.x, b=melted.b)
    seeded = config.init(start, params)  # the seed gathered at the melted positions
    state = dataclasses.replace(seeded, v=seeded.v + melted.v)
    last = record["temperature"][-1]
    msd = np.sum(record["displacement"] ** 2, axis=1)
    settings = {"sr_temperature": temperature, "sr_melt_time": n_blocks * MELT_EVERY * float(params.dt),
                "sr_melt_steps": n_blocks * MELT_EVERY, "sr_melt_seed": seed,
                "sr_melt_band": MELT_BAND, "sr_melt_every": MELT_EVERY,
                "sr_melt_temperature": {"all": float(last[0]), "light": float(last[1]),
                                        "heavy": float(last[2])},
                "sr_melt_rms_displacement": {"light": float(np.sqrt(np.mean(msd[~fluid]))),
                                             "heavy": float(np.sqrt(np.mean(msd[fluid])))}}
    return state, start, settings


def _pair_sigma_theory(short_range, params, profile, ly, y_int, rate_at) -> dict:
    """Two immiscible fluids: the law's static σ (``surface_tension.static_sigma``, its parts) and
    ``growth_rate_pair_sigma``, the scheme's theory ``rate_at(σ_extra)`` with that σ added (a
    negative static σ, a repulsive law's square gradient alone, counts as 0)."""
    from ..surface_tension import static_sigma

    static = static_sigma(short_range, params.sr, lambda y: np.asarray(profile(y)), ly,
                          rho_label=float(profile(np.asarray(y_int))))
    return static | {"growth_rate_pair_sigma": rate_at(max(static["sigma_static"], 0.0))}


def rayleigh_taylor(
    *,
    nx: int = 64,
    ny: int = 64,
    rho1: float = 3.0,
    rho2: float = 12.3,
    y_int: float = 32.0,
    y_size: float = 4.0,
    g: float = 0.05,
    dt: float = 0.05,
    gamma: float = 5.0 / 3.0,
    nu: float | None = None,
    mode: int = 1,
    amplitude: float = 0.1,
    pm_top: float = theory.DEFAULT_PM_TOP,
    shape: str | None = None,
    dtype: str = "float32",
    n_row: int | None = None,
    loader: str = "rows",
    sigma: float = 0.0,
    epsilon: float = 5e-3,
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
    sr_relax_steps: int = 400,
    sr_temperature: float = 3e-4,
    sr_melt_time: float = 10.0,
    sr_melt_seed: int = 0,
    sr_cross: float = 0.0,
    scheme: str = "adiabatic",
    forces: str = "brunel",
    force: bool = False,
    **knobs,
) -> Scene:
    """The paper's Rayleigh–Taylor scene (defaults: the paper's run).

    Args:
        nx, ny: grid cells in x (periodic) and y (walls at 0 and ny).
        rho1, rho2: densities below and above the interface, particles per cell (ρ2 > ρ1).
        y_int, y_size: interface centre and thickness, cells; the interface must lie at least
            max(4, 1.25 y_size) cells from either wall (``jaxpic.stability.check_interface``).
        g: gravity (along −y), c_s²/Δ.
        dt: time step, Δ/c_s.
        gamma: adiabatic index (the paper does not give it).
        nu: ν of eq. 6, in [0, 1] (default 0; 0.5 with ``forces="energy"``).
        mode: seeded mode m, k = 2π m / nx; its wavelength nx/m must span at least 4 cells
            (5 with TSC; ``jaxpic.stability.check_mode``).
        amplitude: velocity amplitude of eqs. 24–25 (the paper's 0.1), c_s.
        pm_top: magnetic pressure B_z²/8π at the top wall, units of ρ̄ c_s² (see module doc).
        shape: ``"ngp"``, ``"cic"`` or ``"tsc"`` (default ``"cic"``; ``"tsc"`` with
            ``forces="energy"``).
        dtype: ``"float32"`` or ``"float64"`` (float64 switches on ``jax_enable_x64`` for the
            process).
        n_row: particles per row (even); default from the dense square packing. A multiple of
            2 ``nx`` makes the loaded lattice repeat within every cell, so it seeds no x-mode of
            its own (the default aliases onto low modes: ``benchmarks/pair_law_linear.py``).
            Rows loader only.
        loader: ``"rows"`` (the paper's quiet start, ``row_loader``) or ``"hex"`` (each fluid on
            its own exact hexagonal lattice, ``hex_loader``: a sharp step, y_size <= 1 cell, and
            n_row unset; its lattices are recorded in the settings as ``hex``).
        sigma, epsilon, csf_iteration, csf_smoothing: CSF surface tension (``jaxpic.forces.csf``;
            σ = 0 compiles none). With σ > 0 the theory is that of the same scene with σ.
        short_range: pair law of step 4: ``"none"``, ``"paper"`` (eq. 26), ``"lj"``, ``"poly"``,
            ``"soft"`` or ``"cubic"`` (purely repulsive; ``jaxpic.forces.short_range``).
        sr_coupling: ``"grid"`` (the paper's: deposit and gather back) or ``"direct"``.
        sr_amplitude: A of eq. 26 (the paper's 1), c_s²/Δ; every law's well depth is 2 A r_eq/π.
        r_eq: pair equilibrium distance, cells (default sqrt(2/12.3) = 0.403, DESIGN.md's reading;
            the range of ``"soft"`` and ``"cubic"``).
        sr_cut: cut-off of ``"lj"`` and ``"poly"``, units of r_eq (eq. 26's is 2).
        sr_skin: neighbour-list skin, cells (rebuilt when a particle moved sr_skin/2).
        sr_format: neighbour-list format, ``"ordered"`` (default: each pair once, the fastest
            measured, ``benchmarks/short_range_speed.py``), ``"dense"`` or ``"sparse"``.
        sr_start: with the force on, ``"paper"`` (the row loader as is), ``"balanced"`` (B_z also
            balances the row-mean short-range force of the loaded particles), ``"relaxed"``
            (particles first settled by damped dynamics, ``sr_relax_steps`` steps, then B_z
            rebuilt from their density) or ``"liquid"`` (the balanced start melted: thermal
            velocities at ``sr_temperature``, the scene's own step for ``sr_melt_time`` with a
            band thermostat, then the seed added at the melted positions; ``jaxpic.scenes._liquid``;
            adiabatic scheme only).
        sr_relax_steps: damped steps of the relaxed start.
        sr_temperature: the liquid start's T, per component, c_s² (the measured liquid of
            docs/sweeps-and-fits.md #liquid-start: 3e-4).
        sr_melt_time: the liquid start's melt, Δ/c_s: a multiple of 10 dt (the thermostat acts
            every 10 steps); 0 puts the thermal velocities on the loaded lattice.
        sr_melt_seed: seed of the liquid start's thermal draw (``numpy.random.default_rng``); the
            same seed and ``amplitude=0`` give the unseeded twin of the same melt.
        sr_cross: χ ≥ 0, the excess of an unlike pair's potential: with χ > 0 each particle is
            labelled with its fluid (heavy if loaded above y_int) and U_pq = (1 + χ[c_p ≠ c_q]) U,
            so the two fluids are immiscible and their interface has a surface tension
            (``jaxpic.surface_tension``); χ = 0 compiles no labels.
        scheme: a registered scheme (``jaxpic.schemes.SCHEMES``): ``"adiabatic"`` (paper steps
            1–12), ``"energy"`` or ``"incompressible"`` (the θ-scheme of eqs. 11–20: no equation
            of state, no B_z, the diffuse incompressible theory; ``gamma`` and ``pm_top`` unused,
            ``g < 0`` allowed: an interfacial gravity wave).
        forces: ``"brunel"`` (the paper's scheme) or ``"energy"`` (``scheme="energy"``: every
            force −∂E/∂x_p, ``jaxpic.schemes.energy``; a short-range force joins E with
            ``sr_coupling="direct"``; its quiet start relaxes the loaded positions to its own
            discrete balance). Its defaults differ (``ENERGY_DEFAULTS``: TSC and ν = 0.5 of order
            3 where they are not set; the scene says so and records ``adapted``).
        force: run past a refusal of ``jaxpic.stability`` (a Courant number, the θ-scheme's
            or CSF's time step, the pair period's, an interface too near a wall, a mode too
            short for the grid) with a loud warning.
        knobs: the chosen scheme's own knobs (``--help-set`` lists them): ``nu_order`` (adiabatic
            and energy), ``sr_substeps`` (adiabatic and incompressible), ``theta``, ``solver``,
            ``tol``, ``max_iter``, ``omega``, ``grid_velocity`` (incompressible). Another
            scheme's knob must keep its default.

    The equation of state uses ρ0 = ρ̄ (the mean density) and p0 = ρ̄/γ, so c_s = 1 at ρ̄.
    """
    cls = select_scheme(scheme, forces)
    dt_ = check_dtype(dtype)
    check_positive(rho1=rho1, rho2=rho2, y_size=y_size, gamma=gamma)
    if not (np.isfinite(amplitude) and amplitude >= 0):
        raise ValueError(f"amplitude must be a finite number >= 0; got {amplitude!r}.")
    if not rho2 > rho1:
        raise ValueError(f"rho2 must exceed rho1 (heavy fluid on top); got rho1={rho1}, rho2={rho2}.")
    if not 0 < y_int < ny:
        raise ValueError(f"y_int must lie inside (0, ny={ny}); got {y_int!r}.")
    if not (isinstance(mode, int) and 1 <= mode <= nx // 2):
        raise ValueError(f"mode must be an integer in [1, nx/2 = {nx // 2}]; got {mode!r}.")
    if not pm_top >= 0:
        raise ValueError(f"pm_top must be >= 0; got {pm_top!r}.")
    if sr_start not in RT_STARTS:
        raise ValueError(f"sr_start must be one of {', '.join(RT_STARTS)}; got {sr_start!r}.")
    if not (isinstance(sr_relax_steps, int) and sr_relax_steps >= 1):
        raise ValueError(f"sr_relax_steps must be an integer >= 1; got {sr_relax_steps!r}.")
    if sr_start == "liquid":
        check_liquid_start(short_range, cls.NAME, sr_temperature, sr_melt_seed)
        n_melt = melt_blocks(sr_melt_time, dt)
    knobs = scheme_knobs(cls, knobs)
    shape, nu, knobs, adapted = scheme_defaults(cls, shape, nu, knobs)
    if forces == "energy" and short_range != "none" and sr_start == "relaxed":
        raise ValueError("sr_start='relaxed' settles the particles under the paper's forces; "
                         "forces='energy' relaxes its start under its own E already: use "
                         "sr_start='paper' or 'balanced'.")
    grid = Grid(nx, ny)
    pairs = short_range_setup(grid, dt_, short_range=short_range, sr_coupling=sr_coupling,
                              sr_amplitude=sr_amplitude, r_eq=r_eq, sr_cut=sr_cut, sr_skin=sr_skin,
                              sr_format=sr_format, sr_cross=sr_cross)
    if pairs.on:
        check_direct_lattice(cls.NAME, pairs.settings["sr_coupling"], nu, loader)
    check_interface(y_int, y_size, ny, force)
    check_mode(mode, nx, Shape.parse(shape).value, force, cls.NAME)
    if loader not in LOADERS:
        raise ValueError(f"loader must be one of {', '.join(LOADERS)}; got {loader!r}.")
    hex_info = {}
    if loader == "hex":
        if n_row is not None:
            raise ValueError(f"n_row sets the rows loader's particles per row; loader='hex' picks each "
                             f"fluid's own: leave n_row unset (got n_row={n_row!r}).")
        x0, info = hex_loader(grid, rho1, rho2, y_int, y_size)
        n_row = info["light"]["n_row"]  # the light fluid's, for check_particles
        hex_info = {"loader": "hex", "hex": info}
    else:
        x0, n_row = row_loader(grid, rho1, rho2, y_int, y_size, n_row)
    check_particles(rho1, rho2, nx, n_row, cls.NAME, force)
    species = jnp.asarray(x0[:, 1] > y_int, dt_) if sr_cross > 0 else None  # the fluid's label
    csf, csf_extra = csf_physics(sigma=sigma, epsilon=epsilon, csf_iteration=csf_iteration,
                                 csf_smoothing=csf_smoothing, jump=rho2 - rho1,
                                 mean_density=mean_density_across(rho1, rho2), dt=dt, force=force)
    v_nodes = seed_nodes(grid, mode=mode, amplitude=amplitude, y_int=y_int, y_size=y_size)
    profile = theory.TanhProfile(rho1, rho2, y_int, y_size)
    k = 2.0 * math.pi * mode / grid.lx
    caveats = theory_caveats(y_size, mode, nx, Shape.parse(shape).value)
    if sr_start == "liquid":
        caveats.append(LIQUID_SIGMA_CAVEAT)
        if knobs.get("pressure_filter", "none") == "none":
            caveats.append(LIQUID_HEATING_CAVEAT)
    caveats = {"caveats": caveats} if caveats else {}
    settings = dict(nx=nx, ny=ny, rho1=rho1, rho2=rho2, y_int=y_int, y_size=y_size, g=g, dt=dt,
                    gamma=gamma, nu=nu, mode=mode, amplitude=amplitude, pm_top=pm_top,
                    dtype=dtype, n_row=n_row, n_particles=len(x0), **hex_info,
                    **csf_settings(sigma, epsilon, csf_iteration, csf_smoothing),
                    **pairs.settings, sr_start=sr_start, sr_relax_steps=sr_relax_steps,
                    **scheme_settings(cls, scheme, forces, knobs), force=force,
                    **({"adapted": adapted} if adapted else {}))
    x = jnp.asarray(x0, dt_)

    if not cls.COMPRESSIBLE:  # the pressure is the projection's: no B_z, the incompressible theory
        if not (np.isfinite(g) and g != 0):
            raise ValueError(f"g must be a finite non-zero number (< 0: gravity along +y); got {g!r}.")
        if pairs.on and sr_start != "paper":
            raise ValueError(f"sr_start={sr_start!r} builds a B_z that balances the pair force; the "
                             f"{scheme} scheme has no B_z, its projection's pressure balances the "
                             "pair force itself: use sr_start='paper'.")
        physics = Physics(grid=grid, shape=shape, field="", dt=dt, g=g, nu=nu, csf=csf,
                          pairs=pairs if pairs.on else None)
        config, params = cls.create(physics, dt_, **knobs)
        start = Start(x=x, v_nodes=v_nodes, species=species, dtype=dt_)
        state = config.init(start, params)
        settings |= check_pair_step(config, params, state.x, dt, state.species, force, state.neighbors)
        check_incompressible_time_step(dt, theory.short_wave_limit(abs(g), profile, grid.ly),
                                       float(jnp.max(jnp.abs(state.v))), force)
        linear = {"growth_rate_classical": theory.sharp(k, abs(g), rho1, rho2), **csf_extra, **caveats}
        if g > 0:
            linear["growth_rate"] = theory.diffuse_incompressible(k, g, profile, grid.ly, sigma=sigma)
            if sigma > 0:
                check_near_cutoff(sigma, linear["growth_rate"],
                                  theory.diffuse_incompressible(k, g, profile, grid.ly))
            settings |= {"growth_step": check_growth_step(dt, linear["growth_rate"], force),
                         "growth_limit": GROWTH_STEP}
            if pairs.on and sr_cross > 0:
                linear |= _pair_sigma_theory(short_range, params, profile, grid.ly, y_int, lambda s: (
                    theory.diffuse_incompressible(k, g, profile, grid.ly, sigma=sigma + s)))
        else:
            linear["frequency"] = theory.interfacial_wave_frequency(k, -g, profile, grid.ly,
                                                                    reversed_gravity=True)
        y = np.arange(grid.ny + 1, dtype=float)
        settings["shape"] = config.shape.value
        return Scene("rayleigh-taylor", config, params, state, settings, linear,
                     {"y": y, "density": profile.rho(y)}, mode)

    rho_mean = _cumulative_mass(grid.ly, rho1, rho2, y_int, y_size) / grid.ly
    physics = Physics(grid=grid, shape=shape, field="z", dt=dt, g=g, nu=nu,
                      eos=(gamma, rho_mean / gamma, rho_mean), csf=csf,
                      pairs=pairs if pairs.on else None)
    config, params = cls.create(physics, dt_, **knobs)

    def balance(x, force_rows=None):
        rho = np.asarray(density(grid, x, config.shape), np.float64)
        rho_p = pressure_density_host(rho, config.pressure_filter)  # the step's p (eq. 1)
        p = (rho_mean / gamma) * (rho_p / rho_mean) ** gamma
        return rho, p, magnetohydrostatic_bz(rho, p, g, pm_top, force_rows)

    rho, p, (bz, P) = balance(x)
    if pairs.on and sr_start == "relaxed":
        x = relaxed_positions(config, params, x, jnp.asarray(bz[None], dt_), sr_relax_steps,
                              species=species)
        rho, p, (bz, P) = balance(x)
    if pairs.on and sr_start in ("balanced", "relaxed", "liquid"):
        rho, p, (bz, P) = balance(x, np.asarray(row_force_density(config, params, x, species), np.float64))
    fast = np.sqrt((gamma * p + bz**2 / (4.0 * math.pi)) / np.where(rho > 0, rho, np.inf))
    settings |= check_time_step(dt, float(fast.max()), scheme=config, layered=True, force=force)

    start = Start(x=x, v_nodes=v_nodes, b=bz[None], species=species, dtype=dt_,
                  stratified={"x0": x0, "rho": rho, "c_max": float(fast.max()), "rho0": rho_mean,
                              "gamma": gamma})
    state = config.init(start, params)
    settings |= check_pair_step(config, params, state.x, dt, state.species, force, state.neighbors,
                                layered=True)
    if sr_start == "liquid":
        state, start, melted = liquid_start(config, params, state, start, fluid=x0[:, 1] > y_int,
                                            temperature=sr_temperature, n_blocks=n_melt,
                                            seed=sr_melt_seed)
        settings |= melted
    modes = theory.diffuse_compressible(k, g, profile, grid.ly, pm_top=pm_top, gamma=gamma,
                                        rho0=rho_mean, p0=rho_mean / gamma, sigma=sigma)
    check_relaxation(nu, knobs.get("nu_order", 1), k, dt, modes.interface_gamma)
    if sigma > 0:
        check_near_cutoff(sigma, modes.interface_gamma, theory.diffuse_compressible(
            k, g, profile, grid.ly, pm_top=pm_top, gamma=gamma, rho0=rho_mean,
            p0=rho_mean / gamma).interface_gamma)
    check_amplitude(amplitude, cls.NAME)
    check_energy_scene(cls.NAME, y_size, nx, amplitude)
    linear = {"growth_rate": modes.interface_gamma, "growth_rate_other": modes.max_other_gamma,
              "growth_rate_classical": theory.sharp(k, g, rho1, rho2, sigma=sigma), **csf_extra,
              **caveats}
    if pairs.on and sr_cross > 0:
        linear |= _pair_sigma_theory(short_range, params, profile, grid.ly, y_int, lambda s: (
            theory.diffuse_compressible(k, g, profile, grid.ly, pm_top=pm_top, gamma=gamma, rho0=rho_mean,
                                        p0=rho_mean / gamma, sigma=sigma + s).interface_gamma))
    equilibrium = {
        "y": np.arange(ny + 1, dtype=float),
        "density": rho.mean(axis=0),
        "pressure": p.mean(axis=0),
        "bz": bz.mean(axis=0),
        "total_pressure": P,
    }
    settings["shape"] = config.shape.value
    scene = Scene("rayleigh-taylor", config, params, state, settings, linear, equilibrium, mode)
    return finish(scene, start)
