"""Fitting params by gradient so that simulated growth rates match a surface-tension theory.

The target: the growth rates γ_σ(k_m), m = 1…M, of ``jaxpic.theory.diffuse_compressible`` with
surface tension σ_target for the scene's own profile, equilibrium and equation of state. The
model: the simulated rate of each mode (``jaxpic.growth``), all modes and loading seeds in one
batch sharded over the devices (``jax.shard_map``, one member stream per CPU core as in
``jaxpic.sweep``; ``jax.vmap`` or ``lax.map`` on each device). The residuals:
r_m = ⟨γ_m⟩_seeds / γ_σ,m − 1; the loss: their mean square. The fitted params move in log space
(they are positive scales: the unlike excess χ of two immiscible fluids, amplitude, range,
gravity), by one of two optimisers:

- ``"gauss-newton"`` (default): Levenberg–Marquardt on the Jacobian of the residuals, taken in
  forward mode (one tangent per param, no backward pass): quadratic convergence, a few steps
  for the handful of params a law has;
- ``"sgd"``: optax gradient steps on the reverse-mode gradient of the loss (one backward pass
  for any number of params), many more steps.

The law whose tension a fit can set without making the fluids clump is the purely repulsive
``"soft"`` with χ = ``sr_cross`` > 0 (``jaxpic.forces.short_range``); its start counts the pair
force in the balance, and so does every derivative run (``growth.balanced_setup``).

What keeps the gradient usable through particle dynamics:

- a fixed window inside the exponential phase, found once from a forward run of the scene at
  its own params (``growth.linear_window`` for every mode; their overlap is kept): it starts past
  the stall of a start that is not the eigenmode (a pair law's balanced start does stall), so the
  fit matches the growth rate and not how the start settles, and it ends before saturation,
  where the dynamics are chaotic and gradients explode; runs must be long enough to reach it;
- loading seeds: the whole loaded lattice shifted by a sub-cell offset in x (B_z rebuilt for
  it), which changes the grid aliasing and the noise seeded into other modes but not the
  physics; averaging γ over seeds averages that noise out of the loss;
- ``jax.checkpoint`` per block (reverse mode), float64 (the scene's ``dtype``), steps bounded in
  log space, and a step that does not lower the loss undone.

The fitted names are leaves of the scene's params (``"g"``, ``"sr_amplitude"``, …), found by
attribute name anywhere in the params pytree.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Callable, Sequence

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from . import growth, sweep, theory
from .diagnostics import NoLinearPhase


def target_growth_rates(scene, modes: Sequence[int], sigma: float) -> np.ndarray:
    """γ of the interface mode, ``[M]``, of ``theory.diffuse_compressible`` with surface tension
    ``sigma`` for an RT scene's profile, walls, field level and equation of state."""
    s, p = scene.settings, scene.params
    profile = theory.TanhProfile(s["rho1"], s["rho2"], s["y_int"], s["y_size"])
    out = []
    for m in modes:
        k = 2.0 * math.pi * m / scene.config.grid.lx
        modes_ = theory.diffuse_compressible(k, float(p.g), profile, scene.config.grid.ly,
                                             pm_top=s["pm_top"], gamma=float(p.gamma),
                                             rho0=float(p.rho0), p0=float(p.p0), sigma=sigma)
        out.append(modes_.interface_gamma)
    return np.asarray(out)


def default_n_steps(scene, modes: Sequence[int], save_every: int = 10, efolds: float = 5.0) -> int:
    """Steps for ``efolds`` e-folds of the slowest of ``modes`` in the scene's theory without
    tension (a multiple of ``save_every``): time for a stalled start to settle and for the
    exponential phase to run into saturation."""
    slowest = float(np.min(target_growth_rates(scene, modes, 0.0)))
    if not slowest > 0:
        raise ValueError(f"modes {list(modes)} do not grow in this scene's theory; nothing to fit.")
    blocks = math.ceil(efolds / slowest / float(scene.params.dt) / save_every)
    return save_every * blocks


def _where(params, name: str):
    """The selector ``p -> p.<...>.name`` of the one leaf of ``params`` called ``name``."""
    paths = [path for path, _ in jax.tree_util.tree_flatten_with_path(params)[0]
             if getattr(path[-1], "name", None) == name]
    if len(paths) != 1:
        known = sorted({getattr(pth[-1], "name", "?") for pth, _ in jax.tree_util.tree_flatten_with_path(params)[0]})
        raise ValueError(f"cannot fit {name!r}: the scene's params have {len(paths)} leaves of that "
                         f"name; known: {', '.join(known)}.")

    def select(p):
        for key in paths[0]:
            p = getattr(p, key.name)
        return p

    return select


def with_values(params, values: dict):
    """``params`` with the named leaves replaced (``{"g": 0.04}``), dtypes kept."""
    for name, value in values.items():
        sel = _where(params, name)
        params = eqx.tree_at(sel, params, jnp.asarray(value, sel(params).dtype))
    return params


def shifted_state(state, delta: float, lx: float):
    """A loading seed: every particle moved by ``delta`` cells in x (periodic). B_z must be
    rebuilt for it (``growth.balanced_setup`` does, from the particles)."""
    return eqx.tree_at(lambda s: s.x, state, state.x.at[:, 0].set(jnp.mod(state.x[:, 0] + delta, lx)))


def seeded_scenes(scenes, seeds: Sequence[float]) -> list:
    """The fit's members: each scene (one a mode) at each loading seed (``shifted_state``),
    mode-major, seeds inner."""
    return [dataclasses.replace(s, state=shifted_state(s.state, d, s.config.grid.lx))
            for s in scenes for d in seeds]


def derivative_inputs(members, target) -> tuple:
    """``(params, states, modes, target)`` of ``_derivative`` for ``seeded_scenes`` members
    (their params are shared: the first member's) and the target rates ``[M]``."""
    dtype = members[0].params.dt.dtype
    return (members[0].params, jax.tree.map(lambda *xs: jnp.stack(xs), *[s.state for s in members]),
            jnp.asarray([s.mode for s in members], dtype), jnp.asarray(target, dtype))


@dataclasses.dataclass
class FitResult:
    """What ``fit`` returns.

    Attributes:
        names: the fitted params' names; ``method``: the optimiser used.
        start, fitted: ``{name: value}`` at the start and at the end.
        loss: loss history of the accepted steps, at most ``n_iter + 1`` entries, falling (the
            last entry at the fitted params; a step that raised the loss was undone).
        history: ``{name: [len(loss)]}`` param values along the way.
        modes: ``[M]`` mode numbers; ``k``: ``[M]`` wavenumbers, 1/cells.
        gamma_target: ``[M]`` γ_σ of the theory; ``gamma_start``, ``gamma_fitted``: ``[M]``
            simulated (seed-averaged) rates at the start and at the fitted params;
        gamma_seed_spread: ``[M]`` standard deviation of the fitted rate over the seeds.
        window: saved-sample indices of the linear-phase window; ``t_window`` its times.
        sigma_target: the target surface tension.
    """

    names: list
    method: str
    start: dict
    fitted: dict
    loss: np.ndarray
    history: dict
    modes: np.ndarray
    k: np.ndarray
    gamma_target: np.ndarray
    gamma_start: np.ndarray
    gamma_fitted: np.ndarray
    gamma_seed_spread: np.ndarray
    window: tuple
    t_window: tuple
    sigma_target: float


METHODS = ("gauss-newton", "sgd")


@functools.lru_cache(maxsize=8)
def _derivative(config, pm_top: float, sr_start: str, n_steps: int, save_every: int,
                window: tuple, names: tuple, n_modes: int, method: str, batching: str = "auto", mesh=None):
    """The fit's compiled derivative, for members stacked mode-major (seeds inner), as a function
    of ``(log_values, params, states, modes, target)``:

    - ``"gauss-newton"``: the Jacobian of the residuals r_m = ⟨γ_m⟩_seeds/γ_σ,m − 1 by forward
      mode, ``({name: [M]}, (r [M], γ [M, S]))``: one tangent per fitted param, each about twice
      a forward run, no memory for a backward pass;
    - ``"sgd"``: ``((loss, γ [M, S]), {name: dloss})`` by reverse mode (checkpointed per block),
      loss = mean r², one backward pass whatever the number of params.

    The members are sharded over ``mesh``'s devices (``sweep.over_members``: params replicated,
    the member count padded with copies of the last member, whose rates are dropped before the
    mean), side by side or one after another on each device (``sweep.choose_batching``; members
    with a neighbour list run one after another: under ``vmap`` the list's rebuild-or-not
    ``cond`` becomes a select that rebuilds every step). Cached on the static setup, so a second
    start (or a new target) reuses the compiled derivative."""
    from .scenes import Scene

    stub = Scene("fit", config, None, None, {"pm_top": pm_top, "sr_start": sr_start}, {})
    rate = growth.make_growth_rate(config, n_steps, save_every=save_every, window=window,
                                   setup=growth.balanced_setup(stub))
    n_devices = 1 if mesh is None else mesh.size
    rates = sweep.over_members(lambda params, member: rate(params, *member),
                               sweep.choose_batching(batching, config, mesh), mesh)

    def residuals(log_values, params, states, modes, target):
        for name in names:
            params = eqx.tree_at(_where(params, name), params, jnp.exp(log_values[name]))
        gam = rates(params, sweep.padded((states, modes), n_devices))[:modes.shape[0]]
        gam = gam.reshape(n_modes, -1)
        r = gam.mean(axis=1) / target - 1.0
        return r, (r, gam)

    if method == "gauss-newton":
        return jax.jit(jax.jacfwd(residuals, has_aux=True))

    def loss(*args):
        r, (_, gam) = residuals(*args)
        return jnp.mean(r**2), gam

    return jax.jit(jax.value_and_grad(loss, has_aux=True))


def fit(scene_fn: Callable, names: Sequence[str], *, sigma_target: float, modes: Sequence[int] = (1, 2, 3),
        base: dict | None = None, start: dict | None = None, n_steps: int | None = None, save_every: int = 10,
        seeds: Sequence[float] = (0.0,), n_iter: int = 20, method: str = "gauss-newton",
        learning_rate: float = 1.5, clip: float = 1.0, window: tuple | None = None,
        tol: float = 1e-8, progress: Callable | None = None, devices=None,
        batching: str = "auto") -> FitResult:
    """Fit ``names`` so that the simulated growth rates of ``modes`` match γ_σ_target.

    Args:
        scene_fn: an RT-like scene function (``jaxpic.scenes.rayleigh_taylor``).
        names: params to fit (leaves of the scene's params, by name).
        sigma_target: the target surface tension, (particles/cell) c_s² Δ (>= 0).
        modes: mode numbers m (k = 2π m / nx).
        base: scene keyword arguments (``dtype="float64"`` advised).
        start: starting values ``{name: value}``; default the scene's.
        n_steps: steps of each run, long enough to pass the start's transient and reach the
            exponential phase; default ``default_n_steps`` (5 e-folds of the slowest mode
            without tension).
        save_every: steps between samples (and checkpointed blocks).
        seeds: sub-cell x offsets of the loaded lattice (loading seeds), cells.
        n_iter: steps (each one derivative run; undone steps count).
        method: ``"gauss-newton"`` (default; Levenberg–Marquardt on the forward-mode Jacobian
            of the per-mode residuals: a few steps, for a handful of params) or ``"sgd"``
            (optax gradient steps on the reverse-mode gradient of the loss: one backward pass for
            any number of params, many more steps).
        learning_rate: ``"sgd"``: the largest step on log(param) per unit gradient of the loss.
        clip: the longest step in log(param) space (a factor e^clip at most per step; for
            ``"sgd"`` the global-norm clip of the gradient).
        window: saved-sample window ``(i0, i1)``; default the exponential phase of a forward run
            of the scene at its own params (not the start values, so every start fits the same
            window), shared by the modes.
        tol: stop when the loss falls below this.
        progress: ``f(iteration, loss, values)`` called each iteration, or None.
        devices: devices to shard the members (modes × seeds) over (default ``jax.devices()``;
            on a CPU, ``jaxpic.sweep.use_every_core`` makes one per core).
        batching: ``"auto"``, ``"vmap"`` or ``"map"``: the members of each device side by side
            or one after another (``sweep.choose_batching``).

    Raises:
        ValueError: bad names, values or modes (before anything runs).
    """
    base = dict(base or {})
    if method not in METHODS:
        raise ValueError(f"method must be one of {', '.join(METHODS)}; got {method!r}.")
    mesh = sweep.batch_sharding(devices).mesh
    sweep.choose_batching(batching, None, mesh)  # refused before anything runs
    if not (np.isfinite(sigma_target) and sigma_target >= 0):
        raise ValueError(f"sigma_target must be a finite number >= 0; got {sigma_target!r}.")
    if not modes:
        raise ValueError("modes must name at least one mode.")
    members = [{"mode": int(m)} for m in modes]
    scenes0 = sweep.build_scenes(scene_fn, members, base)
    for name in names:
        _where(scenes0[0].params, name)
    if "sr_cross" in names and getattr(scenes0[0].state, "species", None) is None:
        raise ValueError("cannot fit 'sr_cross': the scene's particles carry no fluid labels; "
                         "build it with sr_cross > 0 (base={'sr_cross': ...}).")
    start = {n: float(_where(scenes0[0].params, n)(scenes0[0].params)) for n in names} | (start or {})
    for name, value in start.items():
        if not (np.isfinite(value) and value > 0):
            raise ValueError(f"start value of {name} must be a finite number > 0; got {value!r}.")
    lx = scenes0[0].config.grid.lx
    if n_steps is None:
        n_steps = default_n_steps(scenes0[0], modes, save_every)
    scenes = seeded_scenes(scenes0, seeds)
    target = target_growth_rates(scenes0[0], modes, sigma_target)
    if window is None:  # the linear phase of the scene's own params, the shortest over the modes
        setup = growth.balanced_setup(scenes[0])
        fwd = [dataclasses.replace(s, state=setup(s.params, s.state)) for s in scenes]
        ok, series = sweep.run_group(fwd, n_steps, save_every=save_every, devices=devices)
        if not ok.all():
            raise ValueError("the forward run at the scene's params went non-finite or overflowed its "
                             "neighbour list; the gradient runs would drop pairs silently.")
        windows = []
        for i, s in enumerate(fwd):
            try:
                windows.append(growth.linear_window({k: v[i] for k, v in series.items()}))
            except NoLinearPhase as err:
                raise ValueError(f"mode {s.mode}: {err} The fit needs runs that reach the exponential "
                                 f"phase: raise n_steps (now {n_steps}, t = {n_steps * float(s.params.dt):g}).") from None
        window = (max(w[0] for w in windows), min(w[1] for w in windows))
        if window[1] - window[0] < 3:
            raise ValueError(f"the modes' exponential phases {windows} (saved samples) share fewer than 4 "
                             f"samples; fit the modes separately or raise n_steps (now {n_steps}).")
    scenes = [dataclasses.replace(s, params=with_values(s.params, start)) for s in scenes]
    derivative = _derivative(scenes[0].config, float(scenes[0].settings["pm_top"]),
                             scenes[0].settings.get("sr_start", "paper"), n_steps, save_every,
                             tuple(window), tuple(names), len(modes), method, batching, mesh)
    data = derivative_inputs(scenes, target)
    dtype = data[0].dt.dtype
    u = {n: jnp.asarray(math.log(v), dtype) for n, v in start.items() if n in names}
    steps = _levenberg_marquardt if method == "gauss-newton" else _gradient_steps
    losses, history, gam_start, gam = [], {n: [] for n in names}, None, None
    for it, (loss, u, gam, accepted) in enumerate(steps(derivative, u, data, names, n_iter, tol,
                                                        learning_rate, clip)):
        if accepted:
            losses.append(loss)
            for n in names:
                history[n].append(math.exp(float(u[n])))
            if gam_start is None:
                gam_start = np.asarray(gam)
        if progress is not None:
            progress(it, loss, {n: history[n][-1] for n in names})
    gam = np.asarray(gam)
    dt = float(scenes[0].params.dt)
    return FitResult(
        names=list(names), method=method, start={n: start[n] for n in names},
        fitted={n: history[n][-1] for n in names}, loss=np.asarray(losses),
        history={n: np.asarray(v) for n, v in history.items()}, modes=np.asarray(modes),
        k=2.0 * math.pi * np.asarray(modes) / lx, gamma_target=target,
        gamma_start=gam_start.mean(axis=1), gamma_fitted=gam.mean(axis=1),
        gamma_seed_spread=gam.std(axis=1), window=tuple(window),
        t_window=(window[0] * save_every * dt, window[1] * save_every * dt), sigma_target=float(sigma_target))


def _levenberg_marquardt(derivative, u, data, names, n_iter, tol, learning_rate, clip):
    """Levenberg–Marquardt in log(param) space on the per-mode residuals: yields ``(loss, u, γ,
    accepted)`` per derivative run, ``u`` the best point so far. A step that does not lower the
    loss is undone and the damping λ raised 4×; an accepted one lowers it 3×."""
    del learning_rate
    lam = 1e-3

    def at(u):
        jac, (r, gam) = derivative(u, *data)
        return np.stack([np.asarray(jac[n]) for n in names], axis=1), np.asarray(r), gam

    J, r, gam = at(u)
    best = (float(np.mean(r**2)), u, J, r, gam)
    yield best[0], u, gam, True
    for _ in range(n_iter):
        loss, u, J, r, gam = best
        if loss < tol:
            return
        a = J.T @ J
        step = -np.linalg.solve(a + lam * np.diag(np.diag(a)) + 1e-12 * np.eye(len(names)), J.T @ r)
        step *= min(1.0, clip / max(float(np.linalg.norm(step)), 1e-300))
        trial = {n: jnp.asarray(u[n] + step[i], u[n].dtype) for i, n in enumerate(names)}
        J_t, r_t, gam_t = at(trial)
        loss_t = float(np.mean(r_t**2))
        if loss_t < loss:  # NaN compares False: undone like an overshoot
            best, lam = (loss_t, trial, J_t, r_t, gam_t), max(lam / 3.0, 1e-9)
            yield loss_t, trial, gam_t, True
        else:
            lam *= 4.0
            yield loss, u, gam, False


def _gradient_steps(derivative, u, data, names, n_iter, tol, learning_rate, clip):
    """Optax gradient steps in log space (clipped to a global norm), same yields as above.

    Plain steps: the loss is a dimensionless mean square, so a step of ~1 is close to
    Gauss–Newton's for a rate ∝ a power of the params; Adam's fixed-size steps circle the minimum
    of so smooth a problem instead of settling. A rate can steepen several times over as a mode
    nears its cut-off, where a fixed step overshoots: a step that does not lower the loss is
    undone and the step size halved; each accepted step lets it grow back by 1.25, up to
    ``learning_rate``."""
    import optax

    clipper, lr = optax.clip_by_global_norm(clip), learning_rate
    (loss, gam), grads = derivative(u, *data)
    best = (float(loss), u, gam, grads)
    yield best[0], u, gam, True
    for _ in range(n_iter):
        loss, u, gam, grads = best
        if loss < tol:
            return
        clipped, _ = clipper.update(grads, clipper.init(u))
        trial = optax.apply_updates(u, jax.tree.map(lambda g: -lr * g, clipped))
        (loss_t, gam_t), grads_t = derivative(trial, *data)
        if float(loss_t) < loss:
            best, lr = (float(loss_t), trial, gam_t, grads_t), min(1.25 * lr, learning_rate)
            yield float(loss_t), trial, gam_t, True
        else:
            lr *= 0.5
            yield loss, u, gam, False


# --- A fitted law carried to another scene ------------------------------------------------------

# The knobs that make the pair law itself (the force every pair feels): a scene that lacks one the
# fit set is refused. The start's and the list's knobs (sr_start, sr_relax_steps, sr_skin,
# sr_format) go along where the scene takes them and are left out, and named, where it does not.
LAW_KNOBS = ("short_range", "r_eq", "sr_amplitude", "sr_cut", "sr_cross", "sr_coupling")
# not the law's, but what its measured σ depends on (the particles' shape and the pressure the
# grid computes: docs/sweeps-and-fits.md #liquid-heating): carried where the fit set them and the
# scene takes them, skipped where it does not
COUPLING_KNOBS = ("shape", "pressure_filter")


def _is_law_knob(name: str) -> bool:
    return name in ("short_range", "r_eq") or name.startswith("sr_")


@dataclasses.dataclass(frozen=True)
class LawFrom:
    """What ``law_from_file`` read: ``knobs`` to pass to the scene (``{"short_range": "soft",
    "sr_cross": 0.826, …}``), ``fitted`` (the fitted names among them), ``skipped`` (start, list or
    coupling knobs the scene does not take, left out), ``ignored`` (fitted params that are not the
    law's, e.g. ``g``, not applied), the fit's ``path``, ``scene`` and ``sigma_target``."""

    path: str
    knobs: dict
    fitted: tuple
    skipped: tuple
    ignored: tuple
    scene: str | None
    sigma_target: float | None

    def describe(self) -> str:
        """One line: which law, from where."""
        law = ", ".join(f"{k} = {v:.6g}" if isinstance(v, float) else f"{k} = {v}"
                        for k, v in self.knobs.items())
        src = f"{self.path} (fit of {self.scene or '?'}" + (
            f" to sigma = {self.sigma_target:g})" if self.sigma_target is not None else ")")
        line = f"law from {src}: {law}; fitted: {', '.join(self.fitted) or 'none'}"
        if self.skipped:
            line += f"; not taken by this scene: {', '.join(self.skipped)}"
        if self.ignored:
            line += f"; fitted but not the law's, not applied: {', '.join(self.ignored)}"
        return line

    def record(self) -> dict:
        """The run file's ``settings["law_from"]``: the file (absolute path) and the knobs applied."""
        import os

        return {"path": os.path.abspath(self.path), "knobs": dict(self.knobs),
                "fitted": list(self.fitted)}


def law_from_file(path, scene=None) -> LawFrom:
    """Read the pair law of a fit file (``jaxpic fit``'s ``--out``; ``io.write_fit``): the fit's
    scene defaults for the law's knobs, then its ``settings`` (the ``--set`` knobs of the fit),
    then the fitted values on top.

    Args:
        path: the fit file.
        scene: a scene function or its command-line name (``"capillary-wave"``), or ``None``
            (every law knob, unchecked). With a scene, only the knobs it takes are returned, and a
            law knob it does not take is refused.

    Raises:
        ValueError: naming the file (and the scene and knob): not a readable HDF5 file, not a
            fit (``kind`` is not ``"fit"``), a fit without a pair law (``law`` none: g fitted as a
            stand-in), or a scene without a knob the law needs.
    """
    import json
    import os

    import h5py

    from . import io
    from .scenes import SCENES, scene_parameters

    path = os.fspath(path)
    try:
        with h5py.File(path, "r") as f:
            kind = f.attrs.get("kind")
    except OSError as err:
        raise ValueError(f"--law-from {path!r}: not a readable HDF5 file ({err}).") from None
    if kind != "fit":
        raise ValueError(f"--law-from {path!r} is not a fit file (kind = {kind!r}; a run or sweep "
                         "file has no fitted law): give the --out of `jaxpic fit`.")
    data = io.read_fit(path)
    attrs = data["attrs"]
    settings = json.loads(attrs.get("settings", "{}"))
    law = str(attrs.get("law", settings.get("short_range", "none")))
    if law == "none":
        raise ValueError(f"--law-from {path!r}: the fit has no pair law (law none: it fitted "
                         f"{', '.join(attrs['names'])} as a stand-in); fit with --law soft.")
    fit_scene = attrs.get("scene")
    defaults = {}
    if fit_scene in SCENES:  # what the fit's scene used for a knob nobody set
        defaults = {k: v for k, v in scene_parameters(SCENES[fit_scene]).items()
                    if k in LAW_KNOBS + ("sr_start",)}
    fitted = {n: v for n, v in data["fitted"].items() if _is_law_knob(n)}
    knobs = (defaults | {k: v for k, v in settings.items() if _is_law_knob(k) or k in COUPLING_KNOBS}
             | {"short_range": law} | fitted)
    ignored = tuple(n for n in data["fitted"] if n not in fitted)
    skipped = ()
    scene_name = fit_scene
    if scene is not None:
        name = scene if isinstance(scene, str) else next(
            (k for k, v in SCENES.items() if v is scene), getattr(scene, "__name__", "?"))
        fn = SCENES[scene] if isinstance(scene, str) else scene
        allowed = scene_parameters(fn)
        if "short_range" not in allowed:
            raise ValueError(f"--law-from {path!r}: scene {name} takes no pair law (no "
                             f"'short_range' knob); scenes with one: "
                             f"{', '.join(k for k, v in SCENES.items() if 'short_range' in scene_parameters(v))}.")
        needed = set(fitted) | {k for k in settings if k in LAW_KNOBS} | {"short_range"}
        for k in sorted(needed):
            if k not in allowed and not (k == "sr_cross" and float(knobs[k]) == 0.0):
                raise ValueError(f"--law-from {path!r}: scene {name} has no knob {k!r}, which "
                                 f"the fitted law sets ({k} = {knobs[k]!r}).")
        skipped = tuple(k for k in knobs if k not in allowed)
        knobs = {k: (float(v) if isinstance(allowed[k], float) and isinstance(v, int)
                     and not isinstance(v, bool) else v)
                 for k, v in knobs.items() if k in allowed}
    sigma = attrs.get("sigma_target")
    return LawFrom(path=path, knobs=knobs, fitted=tuple(fitted), skipped=skipped, ignored=ignored,
                   scene=None if scene_name is None else str(scene_name),
                   sigma_target=None if sigma is None else float(sigma))


def law_from(path, scene=None) -> dict:
    """The fitted pair law of a fit file as scene keyword arguments, e.g.
    ``rayleigh_taylor(nx=32, **fit.law_from("runs/fit.h5", rayleigh_taylor))``; your own
    keywords after it override it. See ``law_from_file`` (arguments, refusals)."""
    return dict(law_from_file(path, scene).knobs)
