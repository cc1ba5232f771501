"""Parameter sweeps: many runs of one scene as one vmapped, device-sharded computation.

A *member* of a sweep is a set of scene keyword arguments (``{"g": 0.03, "mode": 2}``). Every
member's scene is built first, so a bad value anywhere is refused (``ValueError`` naming the
parameter) before anything runs. Members whose static configuration and state shapes agree
(same grid, shape function, field, particle count …) form one *group*: their states and params
are stacked along a leading batch axis and run by ``jax.vmap`` of the scanned trajectory
(``jaxpic.trajectory`` + ``schemes.make_step`` + ``diagnostics.diagnose``). The seeded mode m
is data, not configuration, so members that differ only in ``mode`` share one batch.

The batch axis is sharded over every device JAX sees (``jax.sharding.NamedSharding`` on a 1-D
mesh): one CPU, one GPU, or many. A batch that does not divide the device count is padded with
copies of its last member, whose results are dropped. Members do not talk to each other: each
device runs its own shard (``jax.shard_map``, ``over_members``), with no communication at all.

Several hosts: call ``jax.distributed.initialize()`` on every host before anything else (same
script, same arguments on each; see the JAX docs on multi-process). ``jax.devices()`` then lists
every host's devices, the mesh spans them all, each host builds the same members, feeds only
its own shards (``jax.make_array_from_callback``) and the results are gathered back to every
host (``multihost_utils.process_allgather``). The single-host path is the same code.

Runs that go non-finite are not stopped mid-batch (one member must not kill the others): their
diagnostics hold NaN, ``SweepResult.finite`` marks them, and ``throw=True`` (the default)
raises ``NonFiniteError`` naming them after the batch. A member whose neighbour list overflowed
(pairs dropped) is marked the same way, with a ``neighbor_overflow`` series saying when: a batch
cannot reallocate one member's list alone (capacities are shapes), so rerun it with a larger
``sr_skin``/capacity or on its own with ``jaxpic.simulate``, which reallocates.
"""

from __future__ import annotations

import dataclasses
import functools
import itertools
import os
from collections.abc import Callable, Sequence

import jax
import jax.numpy as jnp
import numpy as np

from . import neighbors
from .diagnostics import diagnose, measure_growth, measure_twin_growth, mode_series, thermal_seeded
from .simulate import NonFiniteError, trajectory


def grid(**values: Sequence) -> list[dict]:
    """The Cartesian product of the given value lists: ``grid(g=[.03, .05], mode=[1, 2])`` →
    four members, the last name varying fastest."""
    names = list(values)
    return [dict(zip(names, combo, strict=True)) for combo in itertools.product(*values.values())]


def build_scenes(scene_fn: Callable, members: Sequence[dict], base: dict | None = None) -> list:
    """Every member's scene, ``scene_fn(**base, **member)``; a bad member raises ``ValueError``
    saying which member (its index and values) and, from the scene, which parameter."""
    if not members:
        raise ValueError("a sweep needs at least one member.")
    scenes = []
    for i, member in enumerate(members):
        try:
            scenes.append(scene_fn(**{**(base or {}), **member}))
        except ValueError as err:
            raise ValueError(f"sweep member {i} ({_describe(member)}): {err}") from None
    return scenes


def _describe(member: dict) -> str:
    return ", ".join(f"{k}={v!r}" for k, v in member.items()) or "the base scene"


def group_key(scene):
    """What must agree for two scenes to share one vmapped batch: the static configuration,
    the state's tree structure and every leaf's shape and dtype, and whether a mode is seeded."""
    leaves, tree = jax.tree.flatten((scene.state, scene.params))
    return (scene.config, tree, tuple((x.shape, x.dtype) for x in leaves), scene.mode is None)


def group_scenes(scenes, steps=None) -> list[list[int]]:
    """Member indices grouped by ``group_key`` (and step count, if given), in order of first
    appearance."""
    groups: dict = {}
    for i, s in enumerate(scenes):
        groups.setdefault((group_key(s), None if steps is None else steps[i]), []).append(i)
    return list(groups.values())


def member_diagnostics(config, params, state, mode):
    """``diagnose`` plus the series of mode ``mode`` (a traced scalar, so it can be batched)."""
    out = diagnose(config, params, state, None)
    if mode is not None:
        out.update(mode_series(state, mode, config.grid.lx))
    return out


BATCHING = ("auto", "vmap", "map")


def choose_batching(batching: str, config, mesh) -> str:
    """``"vmap"`` or ``"map"`` for ``batching`` (one of ``BATCHING``) of members of ``config``
    on ``mesh``. ``"auto"``: ``"map"`` for a scene with a neighbour list, whose rebuild-or-not
    ``cond`` ``vmap`` turns into a select that rebuilds the list at every step (measured in a
    fit: 4.5 s against 0.9 s per gradient), and on several CPU devices, one member stream per
    core (B = 8 of the paper's scene on two cores: 1.77× the serial runs, against 1.40× with
    ``vmap``; ``benchmarks/results/sweep.md``), else ``"vmap"`` (one device, or accelerators)."""
    if batching not in BATCHING:
        raise ValueError(f"batching must be one of {', '.join(BATCHING)}; got {batching!r}.")
    if batching != "auto":
        return batching
    one_stream_per_core = mesh.size > 1 and mesh.devices.flat[0].platform == "cpu"
    return "map" if one_stream_per_core or getattr(config, "has_short_range", False) else "vmap"


def padded(members, n_devices: int):
    """``members`` (a pytree with a leading member axis of B) with copies of its last member
    appended up to a multiple of ``n_devices``, so that the axis shards evenly; the padding's
    results are to be dropped (those past B). NumPy or JAX leaves (a gather: a padded copy's
    cotangent flows back to the member it copies, zero once its results are dropped)."""
    b = jax.tree.leaves(members)[0].shape[0]
    idx = np.minimum(np.arange(b + -b % n_devices), b - 1)
    return jax.tree.map(lambda x: x[idx], members)


def over_members(one: Callable, batching: str, mesh=None) -> Callable:
    """``one(shared, member) -> out`` made ``f(shared, members) -> outs`` over the leading axis
    of ``members``: side by side (``batching="vmap"``) or one after another (``"map"``,
    ``jax.lax.map``: the memory of one member). On a ``mesh`` of several devices each device
    runs its own shard of the members only (``jax.shard_map`` over the ``"batch"`` axis,
    ``shared`` replicated); a ``lax.map`` left to the SPMD partitioner would run every member on
    every device. The member count must then divide ``mesh.size`` (``padded``). Differentiable
    in forward and reverse mode, as ``one`` is."""

    def batched(shared, members):
        if batching == "map":
            return jax.lax.map(lambda m: one(shared, m), members)
        return jax.vmap(one, in_axes=(None, 0))(shared, members)

    if mesh is None or mesh.size == 1:
        return batched
    spec = jax.sharding.PartitionSpec
    return jax.shard_map(batched, mesh=mesh, in_specs=(spec(), spec("batch")), out_specs=spec("batch"),
                         check_vma=False)


@functools.lru_cache(maxsize=16)
def _batched_run(config, n_steps: int, save_every: int, seeded: bool, batching: str = "vmap", mesh=None):
    """jit of ``over_members(run)`` for one static configuration: ``(states, params, modes) →
    (finite [B], diagnostics {name: [B, n_steps/save_every + 1]})``, the initial state first,
    the members side by side (``"vmap"``) or one after another on each device of ``mesh``
    (``"map"``): the same results (``benchmarks/results/sweep.md`` compares the two speeds)."""
    from .schemes import make_step

    def diag(s, p, m):
        return member_diagnostics(config, p, s, m if seeded else None)

    def one(_, member):
        state, params, mode = member
        run = trajectory(make_step(config), n_steps, save_every=save_every,
                         post_process=lambda s, p: diag(s, p, mode))
        final, series = run(state, params)
        first = diag(state, params, mode)
        series = jax.tree.map(lambda a, b: jnp.concatenate([a[None], b]), first, series)
        finite = jnp.all(jnp.stack([jnp.all(jnp.isfinite(x)) for x in jax.tree.leaves(final)
                                    if jnp.issubdtype(x.dtype, jnp.floating)]))
        if "neighbor_overflow" in series:  # the list dropped pairs somewhere in the run
            finite = finite & ~(jnp.any(series["neighbor_overflow"] > 0) | neighbors.overflowed(final.neighbors))
        return finite, series

    run = over_members(one, batching, mesh)
    return jax.jit(lambda *members: run((), members))


def cpu_cores() -> int:
    """The CPU cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def use_every_core(n: int | None = None) -> int:
    """Make JAX's CPU backend ``n`` host devices (default ``cpu_cores()``), so that a sweep's
    batch, sharded over ``jax.devices()``, runs one member stream per core: XLA runs one CPU
    device's PIC step, whose deposits are scatters, on about one core. A no-op where the user
    chose already (``XLA_FLAGS=--xla_force_host_platform_device_count``, or
    ``jax_num_cpu_devices`` set). It must run before the first JAX operation; later, it warns
    and changes nothing. On a GPU or TPU ``jax.devices()`` lists the accelerators either way.
    Returns the number of devices a sweep will shard over."""
    import warnings

    n = cpu_cores() if n is None else n
    if not (isinstance(n, int) and n >= 1):
        raise ValueError(f"devices must be an integer >= 1; got {n!r}.")
    chosen = ("xla_force_host_platform_device_count" in os.environ.get("XLA_FLAGS", "")
              or jax.config.jax_num_cpu_devices != -1)
    if not chosen and n > 1:
        try:
            jax.config.update("jax_num_cpu_devices", n)
        except RuntimeError:
            warnings.warn(f"JAX has run already in this process: the sweep keeps its "
                          f"{len(jax.devices())} device(s) instead of {n} (call "
                          "jaxpic.sweep.use_every_core() before any JAX operation).", stacklevel=2)
    return len(jax.devices())


def batch_sharding(devices=None):
    """``NamedSharding`` that splits a leading batch axis over ``devices`` (default: all)."""
    devices = jax.devices() if devices is None else list(devices)
    mesh = jax.sharding.Mesh(np.asarray(devices), ("batch",))
    return jax.sharding.NamedSharding(mesh, jax.sharding.PartitionSpec("batch"))


def _put(host: np.ndarray, sharding):
    """A global array from identical host data on every process (each feeds its own shards)."""
    return jax.make_array_from_callback(host.shape, sharding, lambda idx: host[idx])


def _gather(tree):
    if jax.process_count() > 1:
        from jax.experimental import multihost_utils

        return multihost_utils.process_allgather(tree, tiled=True)
    return jax.device_get(tree)


def run_group(scenes, n_steps: int, *, save_every: int = 10, devices=None, batching: str = "auto"):
    """Run scenes of one group (equal ``group_key``) as one batch sharded over ``devices``.

    ``batching``: ``"vmap"`` (members side by side), ``"map"`` (one after another on each
    device; see ``over_members``) or ``"auto"`` (default; see ``choose_batching``): ``"map"``
    for a scene with a neighbour list and on several CPU devices, else ``"vmap"``.

    Returns:
        (finite ``[B]`` bool, diagnostics ``{name: [B, n_steps // save_every + 1]}``) as NumPy.
    """
    if len({group_key(s) for s in scenes}) != 1:
        raise ValueError("run_group needs scenes with one static configuration and state shape; "
                         "use sweep(), which groups them.")
    if n_steps <= 0 or n_steps % save_every:
        raise ValueError(f"n_steps ({n_steps}) must be a positive multiple of save_every ({save_every}).")
    sharding = batch_sharding(devices)
    batching = choose_batching(batching, scenes[0].config, sharding.mesh)
    b = len(scenes)
    seeded = scenes[0].mode is not None
    dtype = scenes[0].state.x.dtype
    batch = [(s.state, s.params, np.asarray(s.mode if seeded else 0, dtype)) for s in scenes]
    stacked = padded(jax.tree.map(lambda *xs: np.stack([np.asarray(x) for x in xs]), *batch),
                     sharding.mesh.size)
    stacked = jax.tree.map(lambda x: _put(x, sharding), stacked)
    run = _batched_run(scenes[0].config, n_steps, save_every, seeded, batching, sharding.mesh)
    finite, series = _gather(run(*stacked))
    return np.asarray(finite)[:b], {k: np.asarray(v)[:b] for k, v in series.items()}


@dataclasses.dataclass
class SweepResult:
    """What ``sweep`` returns (host-side NumPy).

    Attributes:
        members: the varied keyword arguments of each member, ``[B]`` dicts.
        scenes: each member's scene.
        diagnostics: each member's series, ``[B]`` dicts name → ``[n_saved]``.
        finite: ``[B]`` bool, False where a member's state went non-finite or its neighbour
            list overflowed.
        growth: each member's ``measure_growth`` result, or ``None`` (no seeded mode, not
            finite, or no linear window found).
        groups: member indices of each vmapped batch.
    """

    members: list
    scenes: list
    diagnostics: list
    finite: np.ndarray
    growth: list
    groups: list

    def values(self, name: str) -> np.ndarray:
        """``[B]`` values of a scene setting (varied or not) over the members."""
        return np.asarray([s.settings[name] for s in self.scenes])

    def growth_rates(self) -> dict:
        """``growth_rate``, ``growth_rate_theory``, ``growth_rate_spread``, ``[B]`` each (NaN
        where not measured)."""
        nan = float("nan")
        return {
            "growth_rate": np.asarray([g["growth_rate"] if g else nan for g in self.growth]),
            "growth_rate_theory": np.asarray([s.theory.get("growth_rate", nan) for s in self.scenes]),
            "growth_rate_spread": np.asarray([g["growth_rate_spread"] if g else nan for g in self.growth]),
        }


def sweep(scene_fn: Callable, members: Sequence[dict], n_steps, *, base: dict | None = None,
          save_every: int = 10, devices=None, throw: bool = True, measure: bool = True,
          batching: str = "auto") -> SweepResult:
    """Run every member of a sweep, vmapped per group and sharded over the devices.

    Args:
        scene_fn: a scene function (``jaxpic.scenes.rayleigh_taylor`` …).
        members: keyword arguments of each member (``grid(...)`` makes a product).
        n_steps: steps per member (a multiple of ``save_every``): one int, or ``f(scene) -> int``
            (e.g. a fixed end time when ``dt`` varies; members with different step counts run
            in different batches).
        base: keyword arguments shared by all members (a member's own win).
        save_every: steps between diagnostics.
        devices: devices to shard the batch over (default ``jax.devices()``).
        throw: raise ``NonFiniteError`` after the run if any member went non-finite.
        measure: fit each seeded member's growth rate (``diagnostics.measure_growth``). A
            member from a thermal start (``sr_start="liquid"``) gets its unseeded twin
            (``amplitude=0``, the same melt) run in its batch, and its rate is that of the
            difference (``diagnostics.measure_twin_growth``; the twin's series is the member's
            ``twin_mode_projection``; a member is finite only if its twin is).
        batching: ``"auto"``, ``"vmap"`` or ``"map"`` (see ``run_group``).

    Raises:
        ValueError: a member's scene refuses its values (before anything runs).
        NonFiniteError: with ``throw``, naming the members that went non-finite.
    """
    scenes = build_scenes(scene_fn, members, base)
    steps = [n_steps(s) if callable(n_steps) else n_steps for s in scenes]
    for i, n in enumerate(steps):
        if not (isinstance(n, int) and n > 0 and n % save_every == 0):
            raise ValueError(f"sweep member {i} ({_describe(members[i])}): n_steps must be a "
                             f"positive multiple of save_every ({save_every}); got {n!r}.")
    # a thermal start's rate is read on its unseeded twin (amplitude 0, the same melt), run in the
    # member's own batch: twin_of[i] is the index of member i's twin among the scenes
    n_members = len(scenes)
    thermal = [i for i, s in enumerate(scenes) if measure and thermal_seeded(s)]
    twin_of = {i: n_members + j for j, i in enumerate(thermal)}
    if thermal:
        scenes = scenes + build_scenes(scene_fn, [{**members[i], "amplitude": 0.0} for i in thermal], base)
        steps = steps + [steps[i] for i in thermal]
    groups = group_scenes(scenes, steps)
    diagnostics: list = [None] * len(scenes)
    finite = np.zeros(len(scenes), bool)
    for idx in groups:
        ok, series = run_group([scenes[i] for i in idx], steps[idx[0]], save_every=save_every,
                               devices=devices, batching=batching)
        for j, i in enumerate(idx):
            finite[i] = ok[j]
            diagnostics[i] = {k: v[j] for k, v in series.items()}
    for i, j in twin_of.items():
        diagnostics[i]["twin_mode_projection"] = diagnostics[j]["mode_projection"]
        finite[i] &= finite[j]
    scenes, diagnostics, finite = scenes[:n_members], diagnostics[:n_members], finite[:n_members]
    if throw and not finite.all():
        bad = "; ".join(f"member {i} ({_describe(members[i])})" for i in np.flatnonzero(~finite))
        raise NonFiniteError(f"the state went non-finite (or its neighbour list overflowed) in {bad}. "
                             "Try a smaller dt, or throw=False to keep the other members.")
    growth = []
    for i, (d, ok) in enumerate(zip(diagnostics, finite, strict=True)):
        fit = None
        if measure and ok and "mode_amplitude" in d:
            try:
                fit = (measure_twin_growth(d["t"], d["mode_projection"], d["twin_mode_projection"],
                                           d["kinetic_energy"]) if i in twin_of
                       else measure_growth(d["t"], d["mode_amplitude"], d["kinetic_energy"]))
            except ValueError:
                fit = None
        growth.append(fit)
    return SweepResult(list(members), scenes, diagnostics, finite, growth,
                       [[i for i in g if i < n_members] for g in groups])
