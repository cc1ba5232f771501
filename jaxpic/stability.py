"""The limits a scene checks when it is built, before the first step, and what a run that still
went non-finite most likely ran into.

Each check refuses (``LimitError``, a ``ValueError``) where a run is known to break or its
answer to be meaningless, with the parameter, the limit and the fix in the message, and warns
(``LimitWarning``) where the run is useful but its accuracy degrades. ``force=True`` (``--force``
on the command line) runs past a refusal with a loud ``ForcedWarning`` instead. The numbers come
from ``python benchmarks/limits.py`` (``benchmarks/results/limits.md``, ``docs/limits.md``).

**The Courant number** C = c_max Δt/Δ of the fastest wave. The explicit schemes are leapfrog in
time, stable for C < 2 on a uniform background (measured over t = 70: sound and magnetosonic
waves stay finite to C = 1.7 with every shape, and to 1.95 but for the magnetosonic wave with
CIC, non-finite at t = 57). The layered, B_z-held Rayleigh–Taylor scene breaks far
earlier, and how early depends on the scheme and the particle shape: particle noise, the walls and
the nonlinear phase all feed grid-scale modes. Measured on the paper's scene to t = 100 (the
command line's default end), as the largest C that ran finite and the first that did not:

| scheme | shape | measured |
|---|---|---|
| adiabatic | ngp | finite at C = 0.60; non-finite at 0.63 (t = 97), 0.75 (t = 80), 1.49 (t = 13) |
| adiabatic | cic | finite at 1.62; non-finite at 1.68 (t = 95), 1.81 (t = 86), 1.94 (t = 64) |
| adiabatic | tsc | finite at 1.56; non-finite at 1.69 (t = 97), 1.87 (t = 94) |
| energy | tsc | finite to C = 8.1, but with ν = 0.5 of order 3 the mode's rate is −3.7 % at 1.37, −5.9 % (a window 27 long) at 1.47, and no exponential phase from 1.56 on |

Past t = 100 the margin shrinks: CIC at C = 1.49 went non-finite at t = 101, TSC at 1.56 at
t = 117, NGP at 0.52 at t = 126 and even at 0.37 (its default Δt = 0.05) at t = 197, while CIC
and TSC at 1.25–1.29 ran finite to t = 200. So C is refused past ``LAYERED_COURANT`` and warned
about past ``WARN_FRACTION`` of it. The energy scheme with CIC gives no growth on this scene at
any Δt (``docs/energy.md``) and takes TSC's limit.

**The interface and the walls** (Rayleigh–Taylor, CIC, Δt = 0.1, to t = 100): with the
interface's distance d to the nearer wall at least ``max(INTERFACE_CELLS, INTERFACE_THICKNESSES ×
y_size)`` the rate is within 4 % of theory at the bottom wall (−4.0 % at d = 5, y_size = 4) and
within 15 % at the top one; nearer, the mode has no exponential phase (d = 1–3 cells for
y_size = 4, d = 3 for y_size = 1 and 2) or is −31 % off (d = 4, y_size = 4). Below
``INTERFACE_WARN_CELLS`` the error is up to 15 % (warned).

**The θ-scheme's short modes** (RT, float64, Δt 0.5; ``THETA_MODE_MEASURED``): its projection
smooths the density by two (1, 2, 1) passes in x and y (the hourglass modes,
``jaxpic.schemes.incompressible.smooth``), and the x-passes take cos⁴(k/2) off the resolved
buoyancy: −3.2 % at λ = 32 cells, −7.5 % at 16, −15.8 % at 10.7, of which smoothing in y only
leaves −3.8 % and −8.2 % at 16 and 10.7. So it warns below ``THETA_MODE_WARN_CELLS``.

**The mode and the grid** (Rayleigh–Taylor, 64², Δt = 0.1): the measured rate falls below the
continuum theory as the wavelength λ = nx/m shrinks to the grid scale, faster for smoother shapes
(the deposit and the gather each filter it): CIC −6.5 % at λ = 8 cells, −16 % at 4, −24 % at 3,
−28 % at 2.1; TSC −9.8 % at 8, −16 % at 5.8, −20 % at 4.9, −33 % at 4. ``MODE_CELLS`` is the
shortest wavelength refused no longer (the error is at most 20 % there), ``MODE_WARN_CELLS``
where the warning starts. NGP has no clean exponential phase at any m ≥ 8 (its noise) and takes
CIC's bound.

**Particles per cell** (``check_particles``; Rayleigh–Taylor 64², ρ1 = p, ρ2 = 4.1 p and
pm_top = 8 p, the default scene at p = 3 and self-similar in p, so only the particle count
moves; to t = 124): the paper's scheme (CIC) is within 1 % of theory from p = 1 to 64, −33 % at
0.5 and has no exponential phase at 0.25; the θ-scheme is within 1.5 % from 2 to 16, −13 % at 1
and has no exponential phase at 0.5.
The row loader sets the light fluid's rows apart by n_row/(nx ρ1) cells (n_row by default
from the heavy fluid's packing, so it grows as sqrt(2 ρ2)/ρ1), and that, more than the count,
is what breaks first: the paper's scheme is within 1 % for rows up to 2.9 cells apart, −33 %
at 4.1 and has no exponential phase at 5.8 and 9.9, while ρ1 = 0.5 with its rows 2 cells apart
(n_row = nx) is −5.2 %. A row's particles more than a cell apart in x (n_row < nx) went
non-finite (n_row = nx/2, t = 61). So ρ1 is refused below ``LIGHT_PPC``, rows past
``LIGHT_ROWS`` and n_row < nx, and warned about below ``LIGHT_PPC_WARN`` and, for the
θ-scheme, rows past ``LIGHT_ROWS_WARN``. The density ratio (ρ1 = 3, pm_top = 24): no
exponential phase at ρ2/ρ1 = 1.1 with the paper's scheme (the interface mode, growing at 0.016,
is no faster than the compressible layers' own interchange), +4.7 % at 1.5, within 1 % from 2
to 10, −2.8 % at 30 and −4.6 % at 100 with the light rows a cell apart; the θ-scheme (no
interchange) +0.4 % at 1.1, −1.4 % at 4.1, −4.7 % at 30. So the compressible schemes refuse a
ratio below ``RATIO_MIN`` and warn below ``RATIO_WARN_LOW``, and each scheme warns past its
``RATIO_WARN_HIGH``.

**float32** (``check_precision``): the θ-scheme's projection in float32 on the paper's RT scene
(to t = 126) meets tol = 10⁻⁶ (max|∇·U| at most 4.8·10⁻⁷, 23 CG iterations at most), but not
10⁻⁸: the divergence it leaves rises to 7.2·10⁻⁷ as the flow grows, and late in the run the
solve stops at max_iter = 200 (105 s against 8.6 s). So a float32 ``tol`` below
``FLOAT32_TOL`` is warned about. The growth rate itself moves by less than 0.01 % between
float32 and float64 (0.048025 and 0.048023 with the paper's scheme at Δt = 0.1; 0.047015 for
both with the θ-scheme).

**The growth per step of the θ-scheme** (``check_growth_step``; ``benchmarks/stability_map.py``,
RT to t ≥ 100): the θ-scheme has no Courant limit, and inside its N Δt < 2 and one cell per
step a Δt so large that the seeded mode grows by e^(γ Δt) with γ Δt ≈ 0.5 a step leaves the
measured rate no exponential phase, without a word: γ Δt = 0.48 (32², Δt = 8), 0.72 (32²,
Δt = 12), 0.76 (g = 0.2, Δt = 8), 0.85 (g = 1, Δt = 4), while up to γ Δt = 0.46 (y_size = 12,
Δt = 12) every point is within 2.5 % of theory (and a seed ten times smaller, with more e-folds
before saturation, within 1.5 % at 0.57). So γ Δt, γ the scene theory's rate, is refused past
``GROWTH_STEP``.

**The relaxation's damping** (``check_relaxation``; the stability map): eq. 6's relaxation,
v ← v − ν (1 − P)^n v, damps a smooth flow of wave number k at about d = ν (k²/4)^n per step
(``docs/energy.md``), so a mode that grows at γ grows at about γ − d/(2 Δt). On the paper's
scene (CIC, m = 1) ν = 0.5 of order 1 at Δt = 0.1 predicts −12.5 % and measured −13.8 %, with
no warning before (TSC, ν = 0.3: −7.5 % predicted, −12.6 % measured, ``docs/energy.md``); order 3
predicts nothing measurable (measured −0.5 %). So a predicted shift past
``RELAX_WARN`` is warned about, with the number.

**The seed's amplitude** (``check_amplitude``; the stability map, the paper's scene): with the
paper's scheme a seed of amplitude 1 c_s stays within 3.2 % of theory at Δt = 0.1 (it went
non-finite at t = 43 at Δt = 0.2, inside the Courant warning); one of 5 c_s is nonlinear from
the start, has no linear phase, and went non-finite at t = 110 at Δt = 0.1 (C = 0.65) without a
word before (on the 16² scene it stays finite). The energy scheme is within 1.6 % at 0.3 but
−23.6 % at 1 (Δt = 0.1). So a seed past ``SEED_MACH`` of its scheme is warned about.

**The pair period on the layered scene** (``check_layered_pair_step``; the stability map, RT 16²
of ``benchmarks/pair_limit.py``, eq. 26, to t = 60): the paper's scheme with the grid-coupled
pair force went non-finite far inside ``PAIR_LIMIT``: at ω τ = 0.68 (A = 3, Δt = 0.2), 0.88
(A = 3, Δt = 0.26) and 0.93 (r_eq = 0.8, Δt = 0.26), with nothing said; it stayed finite at
0.51 and below. The θ-scheme stayed finite past the limit (ω τ = 1.96 and 3.4). So the paper's
scheme with the grid coupling on that scene is warned about past ``LAYERED_PAIR_WARN``; not
refused, since why it breaks there (the pair period, or the pair pressure's own sound speed,
which the Courant number does not count) is not yet known.

**The direct pair coupling on the layered scene** (``check_direct_lattice``;
``benchmarks/direct_swings.py``): with ``sr_coupling="direct"`` the adiabatic scheme's loaded
pair lattice is unstable at the particle scale (every m = 1–45 grew from round-off at
0.4–0.6 c_s/Δ, with and without labels, at every dt, n_row and shape tried), and the seeded mode
has no clean exponential phase; ν ≥ 0.05 stopped it (and lowered the RT rates by 18–38 %). So it
is warned about (``DIRECT_LATTICE``); the grid coupling did not do it, nor did the
hexagonal loader (``loader="hex"``: every band grew at 0.03–0.11, ``benchmarks/direct_hex.py``).
The θ-scheme's direct coupling (32², ``soft`` A 0.05, r_eq 0.7, Δt 0.5) clumped at the start
(the list reallocated in its first 40 steps) but grew m = 1 at −5.7 % of theory (−3.8 % without
the force) and is not warned.

**A mode near its capillary cut-off** (``check_near_cutoff``; the stability map, paper's
scheme, 64², Δt = 0.1): CSF's σ that holds the seeded mode's theory rate to γ/γ₀ = 0.78 was
+2.7 % off; 0.71, 0.64 and 0.56 were +6.1, +7.0 and +2.4 % (windows under 50 time units long);
0.47 had no exponential phase, with nothing said. So γ/γ₀ below ``CUTOFF_WARN`` is warned about.

**The Courant band on other grids** (the stability map): inside the refusal, between
``WARN_FRACTION`` of the limit and the limit, the paper's scheme went non-finite on 32² (C = 1.49
at t = 80, finite in a second run at 1.49 and at 1.45), on 64² past t = 100 and on 128² at
C = 1.45 and 1.50 (t = 145, 150; C ≤ 1.40 finite to t = 164). So the limit (measured to t = 100
on 64²) stays, and the warning names what the band did (``BAND_MEASURED``).

**The pair period** (``check_pair_time_step``): a pair force is kicked every τ = Δt/n
(``sr_substeps`` = n), and its leapfrog is stable only while ω τ is small enough, ω the
stiffest pair frequency of the start (the spectral radius of the pair force's Jacobian,
``jaxpic.scenes._short_range.pair_frequency``). Linear theory says ω τ < 2; the warm crystal
(``poly``, T = 0.01, 2000 steps; ``benchmarks/pair_limit.py``) stays bounded at ω τ = 1.5
(energy error 61 % of its kinetic energy, 23 % at 1.0) and flies apart at 1.8 and 2.1 (energy
error ~10⁶ of it): nonlinear pairs come closer than the start's. So ω τ is refused past
``PAIR_LIMIT`` = 1.5 and warned about past ``WARN_FRACTION`` of it, and the message names the
``sr_substeps`` that would bring ω τ inside. The scene first takes a cheap upper bound ω_G ≥ ω
(``jaxpic.scenes._short_range.pair_frequency_bound``, Gershgorin's on the pair Hessian, one pass
over the pairs: 1.22–1.27 ω with the direct coupling, 3–4 ω with the grid's on the measured
scenes) and runs the power iteration only where ω_G τ is past the warning; the limit is in units
of the power iteration's ω.
"""

from __future__ import annotations

import math
import warnings

import numpy as np

COURANT_LIMIT = 2.0  # leapfrog on a uniform background
COURANT_WARN = 1.5
# (scheme, shape) -> the largest C measured finite and meaningful on the layered RT scene.
LAYERED_COURANT = {("adiabatic", "ngp"): 0.6, ("adiabatic", "cic"): 1.6, ("adiabatic", "tsc"): 1.55,
                   ("energy", "cic"): 1.4, ("energy", "tsc"): 1.4}
PAST_LAYERED = {"adiabatic": "runs past it went non-finite before t = 100",
                "energy": "runs past it stay finite but their mode has no exponential phase"}
WARN_FRACTION = 0.75
# what the warning band (WARN_FRACTION to 1 of the limit) held on other grids and horizons
BAND_MEASURED = {"adiabatic": "runs in it went non-finite on 32² (C = 1.49 at t = 80), on 64² past "
                              "t = 100 (1.49 at t = 101) and on 128² (1.45 and 1.50 at t = 145 and "
                              "150), while C <= 1.40 on 32² and 128² (to t = 100 and 164) and 1.29 on "
                              "64² (to t = 200) ran finite"}
INTERFACE_CELLS = 4.0
INTERFACE_THICKNESSES = 1.25
INTERFACE_WARN_CELLS = 8.0
MODE_CELLS = {"ngp": 4.0, "cic": 4.0, "tsc": 5.0}
MODE_WARN_CELLS = 10.0
# the θ-scheme's projection smooths its density in x (two (1, 2, 1) passes against the hourglass
# modes), which takes cos⁴(k/2) off the resolved buoyancy: warned below these cells, with what
# was measured (RT, float64, dt 0.5)
THETA_MODE_WARN_CELLS = 20.0
THETA_MODE_MEASURED = ("-3.2 % at 32 cells (64², m = 2), -7.5 % at 16 and -15.8 % at 10.7 (32², "
                       "rho 2/6, m = 2 and 3); without the x-smoothing -3.8 % and -8.2 % at 16 and "
                       "10.7, but then the hourglass modes grow. projection_smoothing=4 with "
                       "projection_filter='compensated' keeps more and holds the hourglass modes "
                       "better: -6.1 % and -12.4 % at 16 and 10.7, against the default's -8.4 % "
                       "and -16.4 % in the same runs (benchmarks/projection_filter.py)")
SUBCELL_INTERFACE = 1.0  # y_size below a cell: the theory's tanh profile is not on the grid
# The light fluid (ρ1 particles per cell: the loader puts ρ particles in a cell of density ρ) and
# its rows (the row loader keeps n_row particles a row, so its rows lie n_row/(nx ρ1) cells apart).
LIGHT_PPC, LIGHT_PPC_WARN = 0.5, 1.0
LIGHT_ROWS = 3.0  # cells between the light fluid's rows: refused past it
LIGHT_ROWS_WARN = {"incompressible": 2.05}
RATIO_MIN, RATIO_WARN_LOW = 1.5, 2.0  # the compressible schemes' (the θ-scheme is +0.4 % at 1.1)
RATIO_WARN_HIGH = {"adiabatic": (30.0, "-2.8 % at 30 and -4.6 % at 100"),
                   "incompressible": (10.0, "-1.4 % at 4.1 and -4.7 % at 30")}
FLOAT32_TOL = 1e-6  # the smallest θ-scheme tol float32 was measured to meet (module docstring)
# the seed's speed over c_s (= 1 at the mean density) past which it is warned about, per scheme,
# and what was measured (the stability map)
SEED_MACH = {"adiabatic": (1.0, "amplitude 1 was within 3.2 % at dt = 0.1 and 5 went non-finite at "
                                "t = 110"),
             "energy": (0.3, "amplitude 0.3 was within 1.6 %, 1 was -23.6 % at dt = 0.1 and 5 had no "
                             "linear phase")}
# the energy scheme's RT, measured off theory below these (check_energy_scene)
ENERGY_MIN_Y_SIZE, ENERGY_MIN_NX, ENERGY_MIN_SEED = 1.0, 64, 0.03
RELAX_WARN = 0.05  # the relaxation's predicted shift of the seeded mode's rate, warned past it
GROWTH_STEP = 0.45  # γ Δt of the θ-scheme's seeded mode: the largest measured meaningful (docstring)
# ω τ past which the paper's scheme with the grid-coupled pair force on the layered RT scene is
# warned about, and what was measured there (the stability map, RT 16², eq. 26)
LAYERED_PAIR_WARN = {("adiabatic", "grid"): (0.55, "non-finite at omega dt/n = 0.68 (t = 23), 0.88 "
                                                   "(t = 16) and 0.93 (t = 11); finite to t = 60 up "
                                                   "to 0.51")}
# the direct-coupled pair force on the layered RT scene: what was measured, per scheme, and the
# relaxation ν (order 1) at and past which it was no longer seen
DIRECT_LATTICE = {"adiabatic": (0.05, "every mode m = 1-45 grew from round-off at 0.4-0.6 c_s/cell "
                                      "(32 x 32, rho 2/6, cubic r_eq 1.5, with and without labels, "
                                      "every dt, n_row and shape tried; benchmarks/direct_swings.py), "
                                      "so the seeded mode's slope swung between 0.03 and 0.18")}
# γ(σ)/γ(0) of the seeded mode under CSF's σ below which its rate is warned about (near its
# cut-off), and what the stability map measured (paper's scheme, 64², dt 0.1; check_near_cutoff)
CUTOFF_WARN = 0.75
CUTOFF_MEASURED = ("sigma = 20 (gamma/gamma_0 = 0.78) was +2.7 % off; 25, 30 and 35 (0.71, 0.64, "
                   "0.56) were +6.1, +7.0 and +2.4 % off over windows under 50 time units; 40 "
                   "(0.47) had no exponential phase")
PAIR_LIMIT = 1.5  # ω τ of the pair force's kicks: the largest measured bounded (module docstring)
FORCE_HINT = "force=True (--force) runs past this refusal"


class LimitError(ValueError):
    """A scene outside a measured limit: the message names the parameter, the limit and the fix."""


class LimitWarning(UserWarning):
    """A scene inside its limits but where accuracy is known to degrade."""


class ForcedWarning(LimitWarning):
    """A refusal that ``force=True`` ran past."""


class AdaptedDefaults(UserWarning):
    """A scene took other defaults than its signature's, for a combination whose own are known
    to be wrong (the scene's settings list them as ``adapted``)."""


def refuse(message: str, force: bool = False) -> None:
    """Raise ``LimitError(message)``; with ``force`` warn loudly (``ForcedWarning``) instead."""
    if not force:
        raise LimitError(f"{message} ({FORCE_HINT}).")
    warnings.warn(f"FORCED past a refusal: {message}. Expect a wrong answer or a non-finite run.",
                  ForcedWarning, stacklevel=3)


def courant_number(c_max: float, dt: float) -> float:
    """C = c_max Δt / Δ (Δ = 1)."""
    return float(c_max) * float(dt)


def courant_limit(scheme=None, layered: bool = False) -> tuple[float, str]:
    """``(limit, what)``: the largest Courant number allowed and what it is the limit of.

    Args:
        scheme: the scene's scheme (its ``NAME`` and ``shape`` pick the measured limit), or
            ``None``.
        layered: the scene is the layered, B_z-held Rayleigh–Taylor layout the limits were
            measured on; elsewhere (and for a scheme they were not measured for) the leapfrog
            limit 2 holds.
    """
    shape = getattr(getattr(scheme, "shape", None), "value", None)
    key = (getattr(scheme, "NAME", None), shape)
    if layered and key in LAYERED_COURANT:
        return LAYERED_COURANT[key], (f"the {key[0]} scheme with shape {shape!r} on this layered "
                                      f"scene ({PAST_LAYERED[key[0]]}; measured)")
    return COURANT_LIMIT, "the leapfrog step"


def check_time_step(dt: float, c_max: float, *, scheme=None, layered: bool = False,
                    force: bool = False) -> dict:
    """Refuse ``dt`` past the Courant limit of ``courant_limit(scheme, layered)``; warn past
    ``WARN_FRACTION`` of it.

    Args:
        dt: the time step, Δ/c_s.
        c_max: the fastest wave speed anywhere in the start, c_s.
        scheme, layered: as for ``courant_limit``.
        force: run past the refusal with a ``ForcedWarning``.

    Returns:
        ``{"courant_number": C, "courant_limit": limit}`` for the scene's settings.
    """
    c = courant_number(c_max, dt)
    limit, what = courant_limit(scheme, layered)
    key = getattr(scheme, "NAME", None) if layered else None
    warn = WARN_FRACTION * limit
    if c > limit:
        refuse(f"dt = {dt:g} gives a Courant number c_max dt = {c:.2f} > {limit:g}, the limit of "
               f"{what}, with the fastest wave c_max = {c_max:.3g} c_s. Use dt <= "
               f"{limit / c_max:.3g}; dt <= {warn / c_max:.3g} is safe", force)
    elif c > warn:
        warnings.warn(f"dt = {dt:g} gives a Courant number {c:.2f} > {warn:.3g}, within "
                      f"{1 - WARN_FRACTION:.0%} of the limit {limit:g} of {what}: "
                      f"{BAND_MEASURED.get(key, 'longer runs at this dt have gone non-finite')}; "
                      f"dt <= {warn / c_max:.3g} is safe.",
                      LimitWarning, stacklevel=3)
    return {"courant_number": c, "courant_limit": limit}


def check_incompressible_time_step(dt: float, buoyancy_frequency: float, v_max: float,
                                   force: bool = False) -> float:
    """The incompressible θ-scheme's limits: it has no sound speed, so no Courant limit on c.

    What remains is explicit: particles carry the density, so the buoyancy (interfacial-wave)
    oscillation is advanced by leapfrog in the particle positions, stable only for N Δt < 2
    with N = sqrt(|g| max ρ'/ρ) the largest buoyancy frequency; and a particle must not cross
    more than a cell per step, |v|_max Δt < 1, for the grid transfer to see it move.

    Returns:
        N Δt.
    """
    nd, vd = float(buoyancy_frequency) * float(dt), float(v_max) * float(dt)
    if nd >= COURANT_LIMIT:
        refuse(f"dt = {dt:g} gives N dt = {nd:.2f} >= {COURANT_LIMIT:g} (buoyancy frequency "
               f"N = {buoyancy_frequency:.3g}): the interfacial wave's leapfrog is unstable. "
               f"Use dt < {COURANT_LIMIT / buoyancy_frequency:.3g}", force)
    if vd >= 1.0:
        refuse(f"dt = {dt:g} moves the fastest particle (|v| = {v_max:.3g}) {vd:.2f} >= 1 cell "
               f"per step; use dt < {1.0 / v_max:.3g}", force)
    return nd


def check_growth_step(dt: float, growth_rate: float, force: bool = False) -> float:
    """Refuse a θ-scheme ``dt`` over which the theory's seeded mode grows by more than
    e^GROWTH_STEP a step, γ Δt > ``GROWTH_STEP`` (module docstring); returns γ Δt.

    Args:
        dt: the time step, Δ/c_s.
        growth_rate: the scene theory's growth rate γ of the seeded mode, 1/time (≤ 0: none).
        force: run past the refusal with a ``ForcedWarning``.
    """
    gd = max(float(growth_rate), 0.0) * float(dt)
    if gd > GROWTH_STEP:
        refuse(f"dt = {dt:g} gives gamma dt = {gd:.2f} > {GROWTH_STEP:g} with the theory's growth "
               f"rate gamma = {growth_rate:.3g} of the seeded mode: it grows by e^{gd:.2f} a step, "
               "and the measured rate had no exponential phase past it (the stability map). Use "
               f"dt <= {GROWTH_STEP / growth_rate:.3g}", force)
    return gd


def check_amplitude(amplitude: float, scheme: str = "adiabatic") -> None:
    """Warn where a compressible scene's seed is faster than its scheme's ``SEED_MACH`` (c_s = 1
    at the mean density; module docstring). A scheme measured in neither takes the adiabatic
    scheme's."""
    most, measured = SEED_MACH.get(scheme, SEED_MACH["adiabatic"])
    if amplitude > most:
        warnings.warn(f"amplitude = {amplitude:g} seeds a flow faster than {most:g} c_s: it is "
                      "nonlinear from the start, with no linear phase to compare with theory (the "
                      f"{scheme} scheme on the paper's scene: {measured}). Use amplitude <= {most:g} "
                      "(the paper's is 0.1).", LimitWarning, stacklevel=3)


def check_energy_scene(scheme: str, y_size: float, nx: int, amplitude: float) -> list[str]:
    """Warn where the energy scheme's Rayleigh–Taylor run was measured off theory with nothing
    refused (the stability map, its adapted TSC and order-3 ν, 64² unless said); returns the
    warnings given. The paper's and the θ-scheme were within 2.2 % at each of these points."""
    if scheme != "energy":
        return []
    said = []
    for bad, text in (
            (y_size < ENERGY_MIN_Y_SIZE, f"y_size = {y_size:g} < {ENERGY_MIN_Y_SIZE:g}: a sub-cell "
             "interface was -44 % at dt = 0.1 and had no exponential phase at 0.2. Use y_size >= 1"),
            (nx < ENERGY_MIN_NX, f"nx = {nx} < {ENERGY_MIN_NX}: on 32² the rate was -8.5 %, -10.5 % and "
             "-8.4 % at dt = 0.1, 0.2 and 0.25 (within 3 % on 64²). Use nx >= 64"),
            (amplitude < ENERGY_MIN_SEED, f"amplitude = {amplitude:g} < {ENERGY_MIN_SEED:g}: a seed of "
             "0.01 was -6.4 % at dt = 0.1 (-4.6 % at 0.2), about as small as the relaxed start's own "
             "residue; 0.1 was within 1 %. Use amplitude >= 0.03")):
        if bad:
            said.append(f"forces='energy': {text} (the stability map).")
            warnings.warn(said[-1], LimitWarning, stacklevel=3)
    return said


def check_relaxation(nu: float, nu_order: int, k: float, dt: float, growth_rate: float) -> float:
    """Warn where the ν-relaxation of order ``nu_order`` is predicted to lower the seeded mode's
    rate by more than ``RELAX_WARN`` (module docstring); returns that predicted fraction.

    Args:
        nu, nu_order: eq. 6's ν and the order n of v ← v − ν (1 − P)^n v.
        k: the seeded mode's wave number, 1/Δ.
        dt: the time step, Δ/c_s.
        growth_rate: the theory's rate γ of the mode, 1/time (≤ 0: nothing to compare).
    """
    if not (nu > 0 and growth_rate > 0):
        return 0.0
    shift = nu * (k * k / 4.0) ** nu_order / float(dt) / (2.0 * growth_rate)
    if shift > RELAX_WARN:
        need = math.ceil(math.log(2.0 * growth_rate * float(dt) * RELAX_WARN / nu) / math.log(k * k / 4.0))
        warnings.warn(f"nu = {nu:g} of order {nu_order} at dt = {dt:g} damps the seeded mode (k = "
                      f"{k:.3g}) by about nu (k^2/4)^n/dt = {2 * shift * growth_rate:.3g} a unit time, "
                      + (f"expect its rate about {shift:.0%} below theory ({growth_rate:.3g}; measured "
                         if shift < 1 else f"which takes {shift * growth_rate:.3g} off a rate of "
                         f"{growth_rate:.3g}: expect no growth at all (measured ")
                      + "-13.8 % where -12.5 % was predicted with CIC, -12.6 % where -7.5 % with TSC). "
                      f"nu_order >= {max(need, nu_order + 1)} or a smaller nu damps it less.",
                      LimitWarning, stacklevel=3)
    return shift


def check_pair_time_step(dt: float, omega: float, substeps: int = 1, force: bool = False) -> dict:
    """Refuse a pair force kicked past ``PAIR_LIMIT``: ω τ > PAIR_LIMIT with τ = Δt/n the kick
    interval (``sr_substeps`` = n) and ω the stiffest pair frequency of the start
    (``jaxpic.scenes._short_range.pair_frequency``); warn past ``WARN_FRACTION`` of it. The
    message gives the ``sr_substeps`` that would be stable, and the one that is safe.

    Returns:
        ``{"pair_frequency": ω, "pair_step": ω τ, "pair_limit": PAIR_LIMIT}`` for the settings.
    """
    tau = float(dt) / substeps
    wt = float(omega) * tau
    warn = WARN_FRACTION * PAIR_LIMIT
    need = math.ceil(omega * dt / PAIR_LIMIT - 1e-9)
    safe = math.ceil(omega * dt / warn - 1e-9)
    what = (f"dt = {dt:g} with sr_substeps = {substeps} kicks the pair force every dt/n = {tau:.3g}, "
            f"so omega dt/n = {wt:.2f} with the stiffest pair frequency omega = {omega:.3g} "
            f"(period {2 * math.pi / omega:.3g})")
    if wt > PAIR_LIMIT:
        refuse(f"{what} > {PAIR_LIMIT:g}, the measured limit of the pair force's leapfrog. Use "
               f"sr_substeps >= {need} (>= {safe} is safe), or dt <= {PAIR_LIMIT * substeps / omega:.3g}",
               force)
    elif wt > warn:
        warnings.warn(f"{what} > {warn:.3g}, within {1 - WARN_FRACTION:.0%} of its measured limit "
                      f"{PAIR_LIMIT:g}: sr_substeps >= {safe} is safe.", LimitWarning, stacklevel=3)
    return {"pair_frequency": float(omega), "pair_step": wt, "pair_limit": PAIR_LIMIT}


def check_layered_pair_step(pair_step: float, scheme: str, coupling: str) -> None:
    """Warn where the layered Rayleigh–Taylor scene's pair force is kicked past
    ``LAYERED_PAIR_WARN`` of its scheme and coupling (ω τ, as ``check_pair_time_step``): far below
    ``PAIR_LIMIT`` the paper's scheme with the grid coupling went non-finite (module docstring)."""
    if (scheme, coupling) not in LAYERED_PAIR_WARN:
        return
    most, measured = LAYERED_PAIR_WARN[scheme, coupling]
    if pair_step > most:
        warnings.warn(f"the pair force's omega dt/n = {pair_step:.2f} > {most:g}: on the layered "
                      f"Rayleigh-Taylor scene the {scheme} scheme with sr_coupling={coupling!r} went "
                      f"{measured}, far inside the pair limit {PAIR_LIMIT:g}. Lower dt by "
                      f"{most / pair_step:.2g}x or raise sr_substeps to >= {math.ceil(pair_step / most)}.",
                      LimitWarning, stacklevel=3)


def check_direct_lattice(scheme: str, coupling: str, nu: float, loader: str = "rows") -> None:
    """Warn where the layered Rayleigh–Taylor scene's pair force is coupled directly to the
    particles (``sr_coupling="direct"``) under a scheme for which ``DIRECT_LATTICE`` records a
    particle-scale instability of the rows loader's lattice, below the ν that stopped it (module
    docstring). The grid coupling, and the hexagonal loader (``loader="hex"``), were not seen to
    do it."""
    if coupling != "direct" or scheme not in DIRECT_LATTICE or loader == "hex":
        return
    nu_min, measured = DIRECT_LATTICE[scheme]
    if nu >= nu_min:
        return
    warnings.warn(f"sr_coupling='direct' under the {scheme} scheme on the layered Rayleigh-Taylor "
                  f"scene: the loaded pair lattice is unstable at the particle scale there ({measured}). "
                  f"Expect no clean exponential phase; use loader='hex' (a sharp step: each fluid on its own "
                  f"hexagonal lattice), sr_coupling='grid', or nu >= {nu_min:g} (which also lowered "
                  "the RT rates by 18-38 %).", LimitWarning, stacklevel=3)


def check_near_cutoff(sigma: float, gamma: float, gamma0: float) -> None:
    """Warn where CSF's σ holds the seeded mode's theory rate ``gamma`` below ``CUTOFF_WARN`` of
    the rate ``gamma0`` without it: near its cut-off σ k² → gΔρ the mode grows little faster than
    the layers' own modes and its measured rate scatters (``CUTOFF_MEASURED``)."""
    if not sigma > 0 or not gamma0 > 0:
        return
    ratio = max(gamma, 0.0) / gamma0
    if ratio < CUTOFF_WARN:
        warnings.warn(f"sigma = {sigma:g} holds the seeded mode to {ratio:.2f} of its rate without "
                      f"tension ({max(gamma, 0.0):.3g} against {gamma0:.3g}), below {CUTOFF_WARN:g}: "
                      f"near its cut-off the measured rate scatters ({CUTOFF_MEASURED}). A smaller "
                      "sigma or a longer wavelength is measured cleanly.", LimitWarning, stacklevel=3)


def check_interface(y_int: float, y_size: float, ny: int, force: bool = False) -> None:
    """Refuse an interface nearer a wall than ``max(INTERFACE_CELLS, INTERFACE_THICKNESSES ×
    y_size)``; warn nearer than ``INTERFACE_WARN_CELLS`` (module docstring)."""
    d = min(y_int, ny - y_int)
    near = max(INTERFACE_CELLS, INTERFACE_THICKNESSES * y_size)
    if d < near:
        thinner = (f", or thin the layer to y_size <= {d / INTERFACE_THICKNESSES:.3g}"
                   if d >= INTERFACE_CELLS else "")
        refuse(f"y_int = {y_int:g} puts the interface {d:g} cells from a wall, nearer than "
               f"max({INTERFACE_CELLS:g} cells, {INTERFACE_THICKNESSES:g} y_size) = {near:g}: the "
               f"mode has no clean exponential phase there (measured). Keep y_int in "
               f"[{near:g}, {ny - near:g}]{thinner}", force)
    elif d < INTERFACE_WARN_CELLS:
        warnings.warn(f"y_int = {y_int:g} puts the interface {d:g} cells from a wall (< "
                      f"{INTERFACE_WARN_CELLS:g}): the measured rate there is up to 15 % below "
                      "theory.", LimitWarning, stacklevel=3)


def check_mode(mode: int, nx: int, shape: str, force: bool = False,
               scheme: str | None = None) -> None:
    """Refuse a mode of wavelength nx/m shorter than ``MODE_CELLS[shape]`` cells; warn below
    ``MODE_WARN_CELLS``, and under the θ-scheme (``scheme="incompressible"``) below
    ``THETA_MODE_WARN_CELLS`` (module docstring)."""
    wavelength = nx / mode
    shortest = MODE_CELLS[shape]
    if wavelength >= shortest and scheme == "incompressible" and wavelength < THETA_MODE_WARN_CELLS:
        warnings.warn(f"mode = {mode} has a wavelength of {wavelength:.3g} cells (< "
                      f"{THETA_MODE_WARN_CELLS:g}): the incompressible scheme's density smoothing "
                      f"(against its hourglass modes) and the grid lower its measured rate "
                      f"({THETA_MODE_MEASURED}).", LimitWarning, stacklevel=3)
        return
    if wavelength < shortest:
        refuse(f"mode = {mode} has a wavelength of {wavelength:.3g} cells on nx = {nx}, shorter "
               f"than the {shortest:g} cells that shape {shape!r} resolves (the measured rate is "
               f"more than 20 % low). Use mode <= {math.floor(nx / shortest)}, or raise nx to "
               f">= {math.ceil(shortest * mode)}", force)
    elif wavelength < MODE_WARN_CELLS:
        warnings.warn(f"mode = {mode} has a wavelength of {wavelength:.3g} cells (< "
                      f"{MODE_WARN_CELLS:g}): the grid lowers its measured rate (CIC −6.5 % at 8 "
                      "cells, −16 % at 4; TSC −10 % at 8, −20 % at 5).", LimitWarning,
                      stacklevel=3)


def _cells(n: float) -> str:
    return f"{n:.3g} cell" + ("" if f"{n:.3g}" == "1" else "s")


def check_particles(rho1: float, rho2: float, nx: int, n_row: int, scheme: str,
                    force: bool = False) -> None:
    """Refuse a light fluid of fewer than ``LIGHT_PPC`` particles per cell, or loaded in rows more
    than ``LIGHT_ROWS`` cells apart, or a density ratio ρ2/ρ1 below ``RATIO_MIN``; warn where
    the measured rate degrades (module docstring). A scheme measured in neither map, the energy
    scheme or one added beside them, loads as the adiabatic one and takes its limits; the
    θ-scheme has no lower ratio limit."""
    scheme = scheme if scheme in RATIO_WARN_HIGH else "adiabatic"
    rows, ratio = n_row / (nx * rho1), rho2 / rho1
    if rho1 < LIGHT_PPC:
        refuse(f"rho1 = {rho1:g} loads {rho1:g} particles per cell in the light fluid, fewer than "
               f"{LIGHT_PPC:g}: no measured rate is meaningful there (no exponential phase at 0.25). "
               f"Raise rho1 to >= {LIGHT_PPC:g} (rho1, rho2 and pm_top times {LIGHT_PPC / rho1:.3g} "
               "keep the physics and its theory)", force)
    even = max(nx, 2 * round(nx * rho1 / 2))  # rows a cell apart, or 1/rho1 with rho1 < 1
    if n_row < nx:
        refuse(f"n_row = {n_row} on nx = {nx} puts a row's particles {nx / n_row:.3g} cells apart, "
               "more than a cell: measured non-finite at t = 61 with 2 cells (rho1 = 0.5). Set "
               f"n_row >= {nx}", force)
    if rows > LIGHT_ROWS:
        refuse(f"n_row = {n_row} particles a row on nx = {nx} puts the light fluid's rows "
               f"{rows:.3g} cells apart (n_row/(nx rho1)), more than {LIGHT_ROWS:g}: the measured "
               "rate is -33 % at 4.1 cells and has no exponential phase at 5.8 and 9.9 (within 1 % "
               f"up to 2.9). Set n_row <= {2 * math.floor(LIGHT_ROWS * nx * rho1 / 2)} (n_row = "
               f"{even} puts them {_cells(even / (nx * rho1))} apart), or raise rho1", force)
    elif scheme in LIGHT_ROWS_WARN and rows > LIGHT_ROWS_WARN[scheme]:
        warnings.warn(f"n_row = {n_row} puts the light fluid's rows {rows:.3g} cells apart (> "
                      f"{LIGHT_ROWS_WARN[scheme]:g}): the {scheme} scheme's measured rate is -13 % "
                      f"at 2.9 cells (rho1 = 1), -1.5 % at 2; n_row = {even} puts them {_cells(even / (nx * rho1))} apart.",
                      LimitWarning, stacklevel=3)
    if rho1 < LIGHT_PPC_WARN:
        warnings.warn(f"rho1 = {rho1:g} loads {rho1:g} particles per cell in the light fluid (< "
                      f"{LIGHT_PPC_WARN:g}): the measured rate is -5 % at 0.5 (rows 2 cells apart), "
                      "within 1 % from 1 to 64.", LimitWarning, stacklevel=3)
    if ratio < RATIO_MIN and scheme != "incompressible":
        refuse(f"rho2/rho1 = {ratio:.3g} is below {RATIO_MIN:g}: the interface mode, this slow, has "
               "no exponential phase of its own (measured at 1.1; +4.7 % at 1.5). Raise rho2 to "
               f">= {RATIO_MIN * rho1:.3g}", force)
    elif ratio < RATIO_WARN_LOW and scheme != "incompressible":
        warnings.warn(f"rho2/rho1 = {ratio:.3g} (< {RATIO_WARN_LOW:g}): the measured rate is +4.7 % "
                      "at 1.5, +0.8 % at 2.", LimitWarning, stacklevel=3)
    elif ratio > RATIO_WARN_HIGH[scheme][0]:
        most, measured = RATIO_WARN_HIGH[scheme]
        warnings.warn(f"rho2/rho1 = {ratio:.3g} (> {most:g}): the {scheme} scheme's measured rate is "
                      f"{measured} (with the light rows a cell apart).", LimitWarning, stacklevel=3)


def check_precision(dtype, tol: float) -> None:
    """Warn where the θ-scheme's projection is asked for a divergence ``tol`` below what float32
    reaches, ``FLOAT32_TOL`` (module docstring)."""
    if np.dtype(dtype) == np.float32 and tol < FLOAT32_TOL:
        warnings.warn(f"tol = {tol:g} with dtype float32: float32 cannot reach it. Measured on the "
                      "paper's RT scene to t = 126, max|div U| rises to 7e-7 as the flow grows, and "
                      "at tol = 1e-8 the solve runs to max_iter = 200 every step late in the run (12 "
                      "times the wall time of tol = 1e-6) without meeting it. Use dtype='float64' "
                      f"for this tol, or tol >= {FLOAT32_TOL:g}; the growth rate moves by less than "
                      "0.01 % between float32 and float64.", LimitWarning, stacklevel=3)


def theory_caveats(y_size: float, mode: int, nx: int, shape: str) -> list[str]:
    """Where the Rayleigh–Taylor scene's linear theory is outside its own assumptions on this grid,
    one plain sentence each (the scene's ``theory["caveats"]``; empty inside them): the theory is
    the continuum's, of a resolved tanh profile, while the particles deposit through ``shape``."""
    out = []
    if y_size < SUBCELL_INTERFACE:
        out.append(f"y_size = {y_size:g} is thinner than a cell: the grid resolves no tanh profile "
                   f"this thin, the deposit spreads it over the shape's width ({shape!r}), so the "
                   "theory's profile is sharper than the simulated one and its rate an upper bound")
    wavelength = nx / mode
    if wavelength < MODE_WARN_CELLS:
        out.append(f"mode = {mode} has a wavelength of {wavelength:.3g} cells (< {MODE_WARN_CELLS:g}): "
                   "the continuum theory does not see the deposit's and the gather's filtering, "
                   "measured to lower the rate (CIC -6.5 % at 8 cells, -16 % at 4; TSC -10 % at 8, "
                   "-20 % at 5)")
    return out


def likely_cause(settings: dict) -> str:
    """The likely cause of a non-finite run of a scene with these ``settings``, from the limits
    above: a Courant number past (or near) its limit, a pair force, NGP's noise."""
    c, limit = settings.get("courant_number"), settings.get("courant_limit")
    shape = settings.get("shape")
    if c is not None and c > limit:
        return (f"the Courant number c_max dt = {c:.2f} is past its limit {limit:g} (the run was "
                "forced past the refusal)")
    pair, pair_limit = settings.get("pair_step"), settings.get("pair_limit")
    if pair is not None and pair > pair_limit:
        return (f"the pair force's omega dt/n = {pair:.2f} is past its limit {pair_limit:g} (the "
                "run was forced past the refusal)")
    if settings.get("short_range", "none") != "none":
        return (f"the pair force short_range={settings['short_range']!r} (sr_amplitude = "
                f"{settings.get('sr_amplitude')}, r_eq = {settings.get('r_eq')}): a stiff pair "
                "oscillates faster than the step resolves; lower dt or sr_amplitude, or raise "
                "sr_substeps")
    if c is not None and c > WARN_FRACTION * limit:
        return (f"the Courant number c_max dt = {c:.2f} is within {1 - WARN_FRACTION:.0%} of its "
                f"limit {limit:g}, where long runs have gone non-finite")
    if shape == "ngp":
        return ("NGP's particle noise heats the flow: on the paper's RT scene NGP went "
                "non-finite by t = 197 even at dt = 0.05; use shape 'cic' or 'tsc'")
    where = "" if c is None else f" (Courant number {c:.2f}, limit {limit:g})"
    return f"no known limit was passed{where}: check the parameters"


def retry_dt(settings: dict) -> float:
    """A dt to retry a non-finite run with: half its own, and no more than ``WARN_FRACTION`` of
    its Courant limit, its pair limit and its growth-step limit (when the scene recorded them), so
    that a restart is not refused again; rounded down to 3 significant digits."""
    dt = settings["dt"] / 2
    for number, limit in (("courant_number", "courant_limit"), ("pair_step", "pair_limit"),
                          ("growth_step", "growth_limit")):
        if settings.get(number):  # recorded, and not 0 (a mode that does not grow)
            dt = min(dt, WARN_FRACTION * settings[limit] * settings["dt"] / settings[number])
    scale = 10.0 ** (math.floor(math.log10(dt)) - 2)
    return float(f"{math.floor(dt / scale + 1e-9) * scale:.3g}")
