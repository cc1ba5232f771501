"""The short-range force's scene knobs, checked in one place: every scene with the force takes
``short_range``, ``sr_coupling``, ``sr_amplitude``, ``r_eq``, ``sr_cut``, ``sr_skin`` and
``sr_format`` (all reachable by ``--set``), and gets its config fields, params and neighbour list
from here, and the check of its time step against the pair period (``check_pair_step``)."""

from __future__ import annotations

import dataclasses
import functools
import math

import equinox as eqx
import numpy as np

from .. import neighbors
from ..forces import short_range as sr
from ..schemes.kernels import SR_COUPLINGS

R_EQ_PAPER = math.sqrt(2.0 / 12.3)  # r_eq = sqrt(2/ρ2), ρ2 = 12.3: DESIGN.md's reading of eq. 26


@dataclasses.dataclass(frozen=True)
class ShortRangeSetup:
    """What a scene needs for its force: ``config_fields`` for the scheme, ``params``
    (``ShortRangeParams`` or ``None``) and ``settings`` (for the run file)."""

    config_fields: dict
    params: sr.ShortRangeParams | None
    settings: dict

    @property
    def on(self) -> bool:
        return self.params is not None


def short_range_setup(grid, dtype, *, short_range: str, sr_coupling: str, sr_amplitude: float,
                      r_eq: float, sr_cut: float, sr_skin: float, sr_format: str,
                      sr_cross: float = 0.0) -> ShortRangeSetup:
    """Check the knobs (``ValueError`` naming the bad one) and build the force's pieces.

    The neighbour list's cut-off is the law's cut-off at these params (a fit that lengthens
    r_eq past it must rebuild the config: the step refuses a law longer than its list).
    """
    if short_range != "none":
        sr.check_law(short_range)
    if sr_coupling not in SR_COUPLINGS:
        raise ValueError(f"sr_coupling must be one of {', '.join(SR_COUPLINGS)}; got {sr_coupling!r}.")
    fmt = neighbors.Format.parse(sr_format)
    if not (np.isfinite(sr_skin) and sr_skin >= 0):
        raise ValueError(f"sr_skin must be a finite number >= 0 (cells); got {sr_skin!r}.")
    p = sr.make_short_range_params(dtype, sr_amplitude=sr_amplitude, r_eq=r_eq, sr_cut=sr_cut,
                                   sr_cross=sr_cross)
    settings = dict(short_range=short_range, sr_coupling=sr_coupling, sr_amplitude=sr_amplitude,
                    r_eq=r_eq, sr_cut=sr_cut, sr_skin=sr_skin, sr_format=fmt.value, sr_cross=sr_cross)
    if short_range == "none":
        if sr_cross != 0:
            raise ValueError(f"sr_cross={sr_cross!r} needs a pair law: set short_range too.")
        return ShortRangeSetup({}, None, settings)
    r_cut = float(sr.cutoff(short_range, p))
    spec = neighbors.NeighborSpec(lx=grid.lx, ly=grid.ly, r_cut=r_cut, skin=float(sr_skin), format=fmt)
    fields = dict(short_range=short_range, sr_coupling=sr_coupling, sr_neighbors=spec)
    return ShortRangeSetup(fields, p, settings)


SR_STARTS = ("paper", "balanced", "relaxed")


def row_force_density(config, params, x, species=None, nbrs=None):
    """Row means of the upward short-range force density f_y ``[ny + 1]`` of particles at ``x``
    (as the step applies it: smoothed through the grid for ``sr_coupling="grid"``), particles
    per cell × c_s²/Δ: what the balanced start adds to the magnetohydrostatic balance. Pure JAX
    (``growth.balanced_setup`` differentiates it); ``nbrs`` a list valid at ``x`` (default: one
    allocated here, on the host)."""
    if nbrs is None:  # on the host: allocate, then one compiled evaluation (not op by op)
        return _compiled_rows()(config, params, x, species, neighbors.allocate(config.sr_neighbors, x))
    return _rows(config, params, x, species, nbrs)


def _rows(config, params, x, species, nbrs):
    import jax.numpy as jnp

    from ..interp import deposit, stencil
    from ..schemes.kernels import grid_smoothed, pair_accelerations

    grid = config.grid
    st = stencil(grid, x, config.shape)
    a = pair_accelerations(config, params, x, nbrs, species)
    if config.sr_coupling == "grid":
        a = grid_smoothed(config, st, deposit(grid, st), a)
    f = deposit(grid, st, a[:, 1]).at[:, 0].set(0.0).at[:, -1].set(0.0)  # the walls carry the load
    return jnp.mean(f, axis=0)


@functools.cache
def _compiled_rows():
    """``_rows`` compiled with the config static: one compile per configuration, reused by every
    scene build with that configuration (a fresh closure under ``jax.jit`` recompiled each time)."""
    import jax

    return jax.jit(_rows, static_argnums=0)


def relaxed_positions(config, params, x, b, n_steps: int, damping: float = 0.05, species=None):
    """Positions after ``n_steps`` of the scheme's own step from rest with the velocities damped
    by ``(1 − damping)`` each step: the particles settle toward their local equilibrium (a
    neighbour list that overflows is reallocated and the settling redone)."""
    import jax
    import jax.numpy as jnp

    from ..schemes import PICState

    @jax.jit
    def run(state):
        def body(s, _):
            s = config.step(s, params)
            return dataclasses.replace(s, v=(1.0 - damping) * s.v), None

        return jax.lax.scan(body, state, None, length=n_steps)[0]

    state = PICState(x=x, v=jnp.zeros_like(x), b=b, t=jnp.zeros((), x.dtype),
                     step=jnp.zeros((), jnp.int32), species=species)
    out, _ = neighbors.run_reallocating(
        config.sr_neighbors, lambda nbrs: run(dataclasses.replace(state, neighbors=nbrs)), x,
        neighbors.allocate(config.sr_neighbors, x), lambda out: bool(neighbors.overflowed(out.neighbors)))
    return out.x


def node_force_density(config, params, x, species=None):
    """The short-range force density on the nodes ``[2, nx, ny + 1]`` of particles at ``x`` (as the
    step applies it: smoothed through the grid for ``sr_coupling="grid"``), the wall rows'
    normal component zero (the walls carry it), particles per cell × c_s²/Δ: the 2D field whose
    ring means the Laplace drop's balanced start adds to its balance (``row_force_density`` is
    its row mean of f_y). On the host (a list allocated here)."""
    import jax

    from ..interp import deposit, stencil
    from ..schemes.kernels import grid_smoothed, pair_accelerations

    grid = config.grid

    def nodes(params, x, species, nbrs):
        st = stencil(grid, x, config.shape)
        a = pair_accelerations(config, params, x, nbrs, species)
        if config.sr_coupling == "grid":
            a = grid_smoothed(config, st, deposit(grid, st), a)
        f = deposit(grid, st, a)
        return f.at[1, :, 0].set(0.0).at[1, :, -1].set(0.0)

    return np.asarray(jax.jit(nodes)(params, x, species, neighbors.allocate(config.sr_neighbors, x)),
                      np.float64)


POWER_ITERATIONS = 40


def pair_frequency(config, params, x, species=None, nbrs=None) -> float:
    """ω_max = sqrt(ρ(J)), J = ∂a/∂x the Jacobian of the pair acceleration the scheme kicks with
    (eq. 3, through the grid for ``sr_coupling="grid"``) at the positions ``x`` ``[n, 2]``, by
    ``POWER_ITERATIONS`` power iterations of Jacobian-vector products (unit masses: J = −H, the
    Hessian of the pair energy, whose largest eigenvalue is the stiffest normal mode's ω²).

    The fastest pair oscillation of the start in rad per Δ/c_s: a leapfrog kick of τ is stable
    for ω τ < 2 in the linear regime (``jaxpic.stability.check_pair_time_step`` holds the
    measured limit, in units of this ω). Compiled once per pair law geometry, coupling, particle
    count and list capacity (not per scheme, ``sr_substeps`` or dt). ``nbrs``: a list valid at
    ``x`` (the state's; default: one allocated here, on the host).
    """
    if nbrs is None:
        nbrs = neighbors.allocate(config.sr_neighbors, x)
    key = _PairKick(grid=config.grid, shape=config.shape, short_range=config.short_range,
                    sr_neighbors=config.sr_neighbors, sr_coupling=config.sr_coupling)
    return math.sqrt(float(_spectral_radius(key, params.sr, x, nbrs, species)))


@dataclasses.dataclass(frozen=True)
class _PairKick:
    """The static part of a scheme that its pair kick reads (hashable: the power iteration's
    compile is keyed on it, not on the whole scheme)."""

    grid: object
    shape: object
    short_range: str
    sr_neighbors: neighbors.NeighborSpec
    sr_coupling: str


class _SRParams(eqx.Module):
    sr: sr.ShortRangeParams


def _power_iteration(key, sr_params, x, nbrs, species):
    """|λ|_max of ∂a/∂x by power iteration from a fixed random start."""
    import jax
    import jax.numpy as jnp

    from ..interp import deposit, stencil
    from ..schemes.kernels import grid_smoothed, pair_accelerations

    params = _SRParams(sr_params)

    def kick(x):
        a = pair_accelerations(key, params, x, nbrs, species)
        if key.sr_coupling == "grid":
            st = stencil(key.grid, x, key.shape)
            a = grid_smoothed(key, st, deposit(key.grid, st), a)
        return a

    def power(_, u):
        w = jax.jvp(kick, (x,), (u,))[1]
        return w / jnp.maximum(jnp.linalg.norm(w), jnp.finfo(w.dtype).tiny)

    u0 = jax.random.normal(jax.random.PRNGKey(0), x.shape, x.dtype)
    u = jax.lax.fori_loop(0, POWER_ITERATIONS, power, u0 / jnp.linalg.norm(u0))
    return jnp.linalg.norm(jax.jvp(kick, (x,), (u,))[1])


_spectral_radius = eqx.filter_jit(_power_iteration)


def pair_frequency_bound(config, params, x, species=None) -> float:
    """ω_G ≥ ω_max: a closed-form bound on the stiffest pair frequency at ``x`` ``[n, 2]``, from
    one pass over the pairs within the law's cut-off (found on the host, ``scipy.spatial``).

    The Hessian of the pair energy has blocks H_pq = −K_pq, H_pp = Σ_q K_pq with
    K_pq = w_pq [U″ r̂r̂ᵀ + (U′/r)(1 − r̂r̂ᵀ)] at r = |x_p − x_q| (w_pq the two-fluid factor), and
    ‖K_pq‖ = w_pq max(|U″|, |U′|/r). Its spectral radius is below any induced norm, here the
    block ∞-norm (Gershgorin's bound, in 2 × 2 blocks):

        ω_G² = max_p ( ‖Σ_q K_pq‖ + Σ_q ‖K_pq‖ ),

    unit masses. Tight for a chain's zone-boundary mode; on a hexagonal crystal at zero pressure
    it is (9/6)^½ = 1.22 times the exact ω. For ``sr_coupling="grid"`` it bounds the unsmoothed
    kick: the grid's mass-weighted smoothing is a contraction, so ω_G is an upper bound there
    too (up to the small term from the stencil moving with the particles), and a loose one
    (``benchmarks/results/pair_limit.md`` gives ω_G / ω for the crystal and RT scenes).
    """
    import jax.numpy as jnp
    from scipy.spatial import cKDTree

    law, p = config.short_range, params.sr
    grid = config.grid
    xh = np.asarray(x, np.float64)
    rc = float(sr.cutoff(law, p))
    px = np.mod(xh[:, 0], grid.lx)
    pts = np.stack([np.where(px >= grid.lx, 0.0, px), np.clip(xh[:, 1], 0.0, grid.ly)], axis=1)
    tree = cKDTree(pts, boxsize=[grid.lx, grid.ly + 2.0 * rc + 1.0])  # periodic in x only
    ij = tree.query_pairs(rc, output_type="ndarray")
    if len(ij) == 0:
        return 0.0
    i, j = ij[:, 0], ij[:, 1]
    d = pts[i] - pts[j]
    d[:, 0] -= grid.lx * np.round(d[:, 0] / grid.lx)
    r = np.hypot(d[:, 0], d[:, 1])
    keep = r > 0
    i, j, d, r = i[keep], j[keep], d[keep], r[keep]
    size = 1 << max(int(len(r) - 1).bit_length(), 4)  # padded (r = r_c: no force), few compiles
    rp = np.full(size, rc, np.float64)
    rp[: len(r)] = r
    d1, d2 = (np.asarray(a, np.float64)[: len(r)]
              for a in _derivatives(law, p, jnp.asarray(rp, p.r_eq.dtype)))
    w = np.ones_like(r)
    if species is not None:
        c = np.asarray(species, np.float64)
        w = 1.0 + float(p.sr_cross) * (c[i] - c[j]) ** 2
    along, across = w * d2, w * d1 / r  # K's eigenvalues: U″ along r̂, U′/r across it
    norm = np.maximum(np.abs(along), np.abs(across))
    rr = (d / r[:, None])[:, :, None] * (d / r[:, None])[:, None, :]
    k = along[:, None, None] * rr + across[:, None, None] * (np.eye(2) - rr)
    n = len(xh)
    diag = np.zeros((n, 2, 2))
    np.add.at(diag, i, k)
    np.add.at(diag, j, k)
    off = np.bincount(i, norm, n) + np.bincount(j, norm, n)
    return math.sqrt(float(np.max(np.abs(np.linalg.eigvalsh(diag)).max(axis=1) + off)))


def _derivatives_fn(law, p, r):
    """(U′(r), U″(r)) of one law at distances ``r`` ``[m]``."""
    import jax

    du = jax.grad(lambda s: sr.pair_potential(law, s, p))
    return jax.vmap(lambda s: jax.jvp(du, (s,), (1.0 + 0.0 * s,)))(r)


_derivatives = eqx.filter_jit(_derivatives_fn)


def check_pair_step(config, params, x, dt: float, species=None, force: bool = False,
                    nbrs=None, layered: bool = False) -> dict:
    """The pair period's time-step check of a scene with a pair force, before anything runs.

    First the cheap bound ``pair_frequency_bound`` ω_G ≥ ω: where ω_G Δt/n is inside the
    warning (``WARN_FRACTION`` of ``PAIR_LIMIT``), so is ω Δt/n, and nothing more is done. Else
    ``pair_frequency`` (the power iteration, in whose units the limit was measured) at the loaded
    positions goes to ``jaxpic.stability.check_pair_time_step`` with the scheme's
    ``sr_substeps``. Returns the settings entries (``{}`` without the force):
    ``pair_frequency_bound``, ``pair_step`` (ω τ, or ω_G τ ≥ it where the bound sufficed),
    ``pair_limit``, and ``pair_frequency`` where it was computed. ``nbrs``: the state's list at
    ``x``, if built (saves allocating one for the power iteration). ``layered``: the layered
    Rayleigh–Taylor scene, where ``stability.check_layered_pair_step`` also warns (ω is then
    computed from the lower of its threshold and the warning's)."""
    from ..stability import (LAYERED_PAIR_WARN, PAIR_LIMIT, WARN_FRACTION, check_layered_pair_step,
                             check_pair_time_step)

    if not config.has_short_range:
        return {}
    n = getattr(config, "sr_substeps", 1)
    key = (getattr(config, "NAME", None), getattr(config, "sr_coupling", None))
    screen = WARN_FRACTION * PAIR_LIMIT
    if layered and key in LAYERED_PAIR_WARN:
        screen = min(screen, LAYERED_PAIR_WARN[key][0])
    bound = pair_frequency_bound(config, params, x, species)
    if bound * float(dt) / n <= screen:
        return {"pair_frequency_bound": bound, "pair_step": bound * float(dt) / n,
                "pair_limit": PAIR_LIMIT}
    omega = pair_frequency(config, params, x, species, nbrs)
    checked = check_pair_time_step(dt, omega, n, force)
    if layered:
        check_layered_pair_step(checked["pair_step"], *key)
    return {"pair_frequency_bound": bound, **checked}
