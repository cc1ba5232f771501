"""A differentiable growth rate: params → scanned run → two-exponential fit of the seeded mode.

``diagnostics.measure_growth`` fits ``y(t) = a e^{γt} + b e^{−γt}`` on the host with SciPy;
here the same model is written in JAX so that ``jax.grad`` reaches every float param through
the fit and the simulation:

- for a trial γ the amplitudes (a, b) solve the relative-error linear least squares
  ``min ‖(a e^{γτ} + b e^{−γτ})/y − 1‖²`` (2 × 2 normal equations), leaving the residual R(γ);
- γ* minimises R: a coarse log-spaced scan (no gradient) brackets it and Newton steps on
  R′(γ) = 0 polish it; the derivative of γ* follows from the implicit function theorem
  (``jax.lax.custom_root``: dγ*/dθ = −∂_θR′ / ∂_γR′), not from unrolling the iterations.

The window is static (saved-sample indices): choose it inside the exponential phase once, from
a forward run (``linear_window``: ``measure_growth``'s window, which starts past a stalled or
ringing start and ends before saturation), and keep it while params move. ``jax.checkpoint``
per block of ``save_every`` steps (``trajectory(checkpoint=True)``) keeps the backward pass at one saved state per block plus one block's residuals.

The RT scene's start is in magnetohydrostatic balance for its own g, p0, ρ0, γ: a gradient with
respect to those must move the balance too. ``balanced_setup`` rebuilds B_z from params in JAX
(the scene's own discrete balance), so ``d γ / d g`` is that of a quiet start at every g.
"""

from __future__ import annotations

import math

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from . import neighbors
from .balance import total_pressure_rows
from .diagnostics import measure_growth, mode_amplitude
from .forces.pressure import pressure_density
from .interp import deposit, stencil
from .simulate import trajectory


def _residual(gam, tau, y):
    """Relative rms residual² of the best ``a e^{γτ} + b e^{−γτ}`` fit to ``y`` (both ``[n]``)."""
    basis = jnp.stack([jnp.exp(gam * tau), jnp.exp(-gam * tau)], axis=1) / y[:, None]
    coef = jnp.linalg.solve(basis.T @ basis, basis.T @ jnp.ones_like(y))
    return jnp.mean((basis @ coef - 1.0) ** 2)


def fit_growth(t, y, *, n_scan: int = 200, n_newton: int = 12):
    """γ of ``y(t) = a e^{γt} + b e^{−γt}`` (the ``measure_growth`` model), differentiable in
    ``t`` and ``y``.

    Args:
        t: sample times ``[n]`` (n >= 4), increasing.
        y: positive samples ``[n]``.
        n_scan: log-spaced trial rates in ``[1e-6, 20 / span]`` (SciPy's bounds in
            ``fit_exponential``) that bracket the minimum.
        n_newton: Newton steps on R′(γ) = 0 from the best trial.

    Returns:
        γ, a scalar (1 / time units of ``t``).
    """
    tau = t - t[0]
    span = jax.lax.stop_gradient(tau[-1])
    trial = jnp.exp(jnp.linspace(math.log(1e-6), 0.0, n_scan)) * (20.0 / span)
    y0 = jax.lax.stop_gradient(y)
    guess = trial[jnp.argmin(jax.vmap(lambda g: _residual(g, tau, y0))(trial))]

    def d_residual(gam):
        return jax.grad(_residual)(gam, tau, y)

    def newton(f, g0):
        df = jax.grad(f)

        def body(_, g):
            step = f(g) / df(g)
            # a Newton step never leaves the trial bracket around the scan's best point
            return jnp.clip(g - step, 0.5 * g, 2.0 * g)

        return jax.lax.fori_loop(0, n_newton, body, g0)

    return jax.lax.custom_root(d_residual, jax.lax.stop_gradient(guess), newton,
                               lambda g, r: r / g(1.0))


def balanced_setup(scene):
    """``setup(params, state) -> state``: the state with B_z rebuilt in JAX for ``params`` (g, p0,
    ρ0, γ) by the RT scene's own discrete balance (P_{j+1} − P_{j−1})/2 = −g ρ̄_j + f̄_j from the
    deposited density, top-wall magnetic pressure ``scene.settings["pm_top"]``; so the start stays
    quiet as those params move. f̄_j, the row-mean short-range force density, is counted where
    the scene's start counts it (``sr_start`` ``"balanced"`` or ``"relaxed"``), so the balance
    also follows the pair law's params; with ``sr_start="paper"`` it is left out, as there. At
    the scene's own params it returns the scene's B_z.
    """
    from .scenes._short_range import row_force_density

    config = scene.config
    if config.field != "z" or "pm_top" not in scene.settings:
        raise ValueError("balanced_setup needs a B_z-supported scene (rayleigh-taylor).")
    if scene.settings.get("sr_start") == "liquid":
        raise ValueError("sr_start='liquid' starts from the melt's advected B_z, which a rebuilt "
                         "balance would replace: fit or differentiate from sr_start='balanced'.")
    pm_top = scene.settings["pm_top"]
    with_pairs = config.has_short_range and scene.settings.get("sr_start") in ("balanced", "relaxed")
    grid = config.grid

    def setup(params, state):
        rho = deposit(grid, stencil(grid, state.x, config.shape))
        p = params.p0 * (pressure_density(rho, config.pressure_filter) / params.rho0) ** params.gamma
        load = params.g * rho.mean(axis=0)
        if with_pairs:
            nbrs = neighbors.update(config.sr_neighbors, state.neighbors, state.x)
            load = load - row_force_density(config, params, state.x, state.species, nbrs)
        ny = rho.shape[1] - 1
        P = total_pressure_rows(p[:, ny].mean() + pm_top, load)  # the scene's own balance
        bz = jnp.sqrt(8.0 * math.pi * jnp.maximum(P[None, :] - p, 0.0))
        return eqx.tree_at(lambda s: s.b, state, bz[None].astype(state.b.dtype))

    return setup


def linear_window(result_diagnostics, **kwargs):
    """Saved-sample indices ``(i0, i1)`` (inclusive) of the exponential phase of a forward run,
    from ``measure_growth`` (past a stalled start, up to saturation; ``kwargs`` pass through).

    Raises:
        diagnostics.NoLinearPhase: the run has none (too short to pass the start's transient,
            or no growth)."""
    d = result_diagnostics
    fit = measure_growth(d["t"], d["mode_amplitude"], d["kinetic_energy"], **kwargs)
    t = np.asarray(d["t"])
    return int(np.searchsorted(t, fit["t_window"][0] - 1e-9)), int(np.searchsorted(t, fit["t_window"][1] - 1e-9))


def make_growth_rate(config, n_steps: int, *, save_every: int = 10, window: tuple[int, int] | None = None,
                     checkpoint: bool = True, setup=None):
    """``rate(params, state, mode) -> γ``: run ``n_steps`` and fit the seeded mode's growth.

    Args:
        config: the scene's static configuration.
        n_steps: steps of the run (a multiple of ``save_every``).
        save_every: steps between mode-amplitude samples (and checkpointed blocks).
        window: saved-sample indices ``(i0, i1)``, inclusive, sample 0 being the initial state;
            default all ``n_steps // save_every + 1`` samples.
        checkpoint: rematerialise each block in the backward pass (memory ∝ n_steps/save_every
            states instead of every step's residuals).
        setup: ``f(params, state) -> state`` applied first (e.g. ``balanced_setup(scene)``), or None.

    ``mode`` may be a traced scalar, so ``jax.vmap`` runs several modes (and their states) at once.
    """
    n_saved = n_steps // save_every + 1
    i0, i1 = (0, n_saved - 1) if window is None else window
    if not 0 <= i0 < i1 - 2 < n_saved - 2:
        raise ValueError(f"window {window} must hold >= 4 of the {n_saved} saved samples.")
    step, lx = config.step, config.grid.lx

    def rate(params, state, mode):
        if setup is not None:
            state = setup(params, state)
        amp = lambda s, p: mode_amplitude(s, mode, lx)  # noqa: E731
        run = trajectory(step, i1 * save_every, save_every=save_every, post_process=amp,
                         checkpoint=checkpoint)  # only as far as the window's end
        _, series = run(state, params)
        y = jnp.concatenate([amp(state, params)[None], series])[i0:]
        t = params.dt * save_every * jnp.arange(i0, i1 + 1, dtype=y.dtype)
        return fit_growth(t, y)

    return rate
