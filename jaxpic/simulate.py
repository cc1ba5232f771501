"""Time integration: a pure ``lax.scan`` rollout, and a host driver with chunks, progress bar and
NaN guard.

``trajectory`` is what gradients and ``vmap`` go through: it is a pure function of
``(state, params)``. ``simulate`` runs a scene for a user: the same scan, compiled once per
chunk length, run chunk by chunk so that a progress bar can move and a state that went
non-finite stops the run with the step, the quantity and the likely cause, handing back the run
so far (``NonFiniteError``). It steps ``scene.scheme.step`` and diagnoses with
``diagnostics.diagnose`` (the scheme's own ``energies`` and what every scheme shares); a
neighbour list that overflows in a chunk is reallocated and the chunk redone
(``neighbors.run_reallocating``). What it returns, the run record (``Result``, snapshots,
restarts), is ``jaxpic.record``.
"""

from __future__ import annotations

import dataclasses
import functools
import logging
from collections.abc import Callable

import jax
import jax.numpy as jnp
import numpy as np

from . import neighbors
from .diagnostics import diagnose
from .record import Result as Result
from .record import snapshot as snapshot

log = logging.getLogger("jaxpic")


class NonFiniteError(FloatingPointError):
    """The state became NaN or infinite; the message names the step, the quantity and the likely
    cause (``jaxpic.stability.likely_cause``).

    Attributes:
        step: the first step whose state was non-finite.
        t: its time.
        quantities: the readable names of the fields that went non-finite.
        result: the run up to the last finite chunk (a ``Result``: its diagnostics, its
            snapshots, all finite, and ``state`` the last finite state), for a file that is kept
            and restarted from its last snapshot with a smaller dt. ``None`` (and ``step``,
            ``t``, ``quantities`` too) where a sweep raises it for its members.
    """

    def __init__(self, message: str, *, step: int | None = None, t: float | None = None,
                 quantities: list | None = None, result: Result | None = None):
        super().__init__(message)
        self.step, self.t, self.quantities, self.result = step, t, quantities, result


def trajectory(step_fn: Callable, n_steps: int, *, save_every: int = 1,
               post_process: Callable | None = None, checkpoint: bool = False):
    """A pure rollout ``run(state, params) -> (final_state, outputs)``.

    Args:
        step_fn: ``step(state, params) -> state``.
        n_steps: number of steps (a multiple of ``save_every``).
        save_every: steps between outputs.
        post_process: ``f(state, params) -> pytree`` recorded after every ``save_every`` steps
            (default: nothing recorded).
        checkpoint: rematerialise each block of ``save_every`` steps in the backward pass
            (``jax.checkpoint``), trading compute for memory in long differentiated runs.
    """
    if n_steps % save_every:
        raise ValueError(f"n_steps ({n_steps}) must be a multiple of save_every ({save_every}).")

    def block(state, params):
        return jax.lax.fori_loop(0, save_every, lambda _, s: step_fn(s, params), state)

    if checkpoint:
        block = jax.checkpoint(block)

    def run(state, params):
        def body(s, _):
            s = block(s, params)
            return s, (post_process(s, params) if post_process is not None else None)

        return jax.lax.scan(body, state, None, length=n_steps // save_every)

    return run


def _float_fields(state):
    """``(name, array)`` of the state's top-level floating-point array fields, in field order."""
    out = []
    for f in dataclasses.fields(state):
        value = getattr(state, f.name)
        if isinstance(value, jax.Array) and jnp.issubdtype(value.dtype, jnp.floating) and f.name != "t":
            out.append((f.name, value))
    return out


def quantity_names(scheme, state) -> list[str]:
    """Readable names of the fields the NaN guard watches (bit i of its code is field i), from
    the scheme's ``QUANTITIES``."""
    return [scheme.QUANTITIES.get(name, name) for name, _ in _float_fields(state)]


def _first_nonfinite(step_fn, save_every):
    """One block of steps that also records the first step at which a state field went bad."""

    def block(carry, params):
        def body(_, c):
            s, bad_step, bad_what = c
            s = step_fn(s, params)
            code = sum(jnp.where(jnp.all(jnp.isfinite(value)), 0, 1 << i)
                       for i, (_, value) in enumerate(_float_fields(s)))
            first = (bad_step < 0) & (code > 0)
            return s, jnp.where(first, s.step, bad_step), jnp.where(first, code, bad_what)

        return jax.lax.fori_loop(0, save_every, body, carry)

    return block


@functools.lru_cache(maxsize=32)
def _compiled_blocks(config, mode, save_every):
    """``run(carry, params, n_blocks)``: n_blocks guarded blocks; the diagnostics ``[n_blocks + 1]``
    of the start and after each block.

    The start's are the run's first entry (a later chunk drops them: the chunk before ended
    there). They are computed here, not by a ``diagnose`` compiled on its own: one compile fewer
    before a run's first step (issue 21, item 6), and the same numbers. Cached on the static
    configuration, so repeated ``simulate`` calls of one scene compile once.
    """
    block = _first_nonfinite(config.step, save_every)

    @functools.partial(jax.jit, static_argnums=2)
    def run_blocks(carry, params, n_blocks):
        def body(c, _):
            c = block(c, params)
            return c, diagnose(config, params, c[0], mode)

        # fenced off from the steps, or XLA shares work with them and the numbers move an ulp
        fenced = jax.lax.optimization_barrier
        first = fenced(diagnose(config, *fenced((params, carry[0])), mode))
        carry, out = jax.lax.scan(body, carry, None, length=n_blocks)
        return carry, jax.tree.map(lambda a, b: jnp.concatenate([a[None], b]), first, out)

    return run_blocks


@functools.lru_cache(maxsize=32)
def _compiled_diagnose(config, mode):
    """``diagnose`` of one state, compiled once per configuration (run eagerly, op by op, a
    neighbour-list update alone takes about a second)."""
    return jax.jit(lambda params, state: diagnose(config, params, state, mode))


def chunk_length(n_steps: int, save_every: int, snapshot_every: int | None, chunk: int) -> int:
    """The steps of one compiled chunk: ``chunk`` cut to a multiple of ``save_every`` and, with
    snapshots, to the largest such length that divides ``snapshot_every`` (so every snapshot
    lands on a chunk's end). ``ValueError`` names a bad step count."""
    for name, value in (("n_steps", n_steps), ("save_every", save_every), ("chunk", chunk)):
        if not (isinstance(value, int) and value > 0):
            raise ValueError(f"{name} must be a positive integer; got {value!r}.")
    if snapshot_every is not None and (snapshot_every <= 0 or snapshot_every % save_every):
        raise ValueError(f"snapshot_every must be a positive multiple of save_every ({save_every}); "
                         f"got {snapshot_every!r}.")
    chunk = max(save_every, chunk - chunk % save_every)
    if snapshot_every is not None:
        chunk = max(c for c in range(save_every, chunk + 1, save_every) if snapshot_every % c == 0)
    return chunk


def simulate(scene, n_steps: int, *, save_every: int = 10, snapshot_every: int | None = None,
             chunk: int = 500, progress: bool = True, params=None, start: Result | None = None,
             on_snapshot: Callable[[Result], None] | None = None) -> Result:
    """Run a scene for ``n_steps`` steps with diagnostics every ``save_every`` steps.

    Args:
        scene: a ``jaxpic.scenes.Scene``.
        n_steps: steps to take (> 0). When it is not a multiple of ``save_every`` the last
            diagnostics interval is the remainder, so exactly ``n_steps`` are taken.
        save_every: steps between diagnostics.
        snapshot_every: steps between snapshots (a multiple of ``save_every``); ``None`` keeps
            only the first and last states.
        chunk: steps per compiled chunk (rounded to a multiple of ``save_every``); the progress
            bar and the NaN guard report once per chunk.
        progress: show a tqdm progress bar.
        params: override ``scene.params``.
        start: continue a run: its ``state`` is the start, and its diagnostics and snapshots
            come first in the result (``jaxpic.record.resume`` reads one back from a file). The
            continuation is bit-for-bit the uninterrupted run when ``start`` ends on a snapshot
            of the same ``save_every`` and ``snapshot_every``. A slab run's counters
            (``jaxpic.slabs``) go on with their one-device values.
        on_snapshot: called with the ``Result`` so far after each snapshot (a checkpoint hook).

    Raises:
        NonFiniteError: the state became non-finite; names the first bad step, the quantity and
            the likely cause, and carries the run so far (``NonFiniteError.result``).
    """
    from tqdm.auto import tqdm

    from .stability import likely_cause

    chunk = chunk_length(n_steps, save_every, snapshot_every, chunk)
    params = scene.params if params is None else params
    config, mode = scene.config, scene.mode

    if start is None:  # the first chunk's diagnostics of its start are the run's first entry
        state = scene.state
        series = None
        snaps = [snapshot(config, state)]
    else:
        state = start.state
        series = {k: [np.asarray(v)] for k, v in start.diagnostics.items()}
        snaps = list(start.snapshots)
    fill = {}  # series of the start that this run does not make: a slab run's counters
    if start is not None and "slab_particles" in series:
        from .slabs import one_device_counters

        fill = one_device_counters(int(state.x.shape[0]))
    step0 = int(state.step)
    carry = (state, jnp.asarray(-1, jnp.int32), jnp.asarray(0, jnp.int32))
    done = 0
    reallocations = []
    with tqdm(total=n_steps, desc=scene.name, unit="step", disable=not progress) as bar:
        while done < n_steps:
            n = min(chunk, n_steps - done)
            every = save_every if n >= save_every else n  # the exact remainder, last
            previous = carry
            run_blocks = _compiled_blocks(config, mode, every)
            if not config.has_short_range:
                carry, out = run_blocks(carry, params, n // every)
            else:  # pairs dropped in a chunk: more room, and the chunk redone from its start
                start_carry = carry

                def chunk_on(nbrs, start_carry=start_carry, every=every, n=n):
                    begin = (dataclasses.replace(start_carry[0], neighbors=nbrs),) + start_carry[1:]
                    return run_blocks(begin, params, n // every)

                def note(old, new, s0=int(start_carry[0].step), n=n):
                    reallocations.append((s0, old.capacity, new.capacity))
                    log.warning(f"{scene.name}: the neighbour list overflowed in steps {s0}–{s0 + n}; "
                                f"reallocated (capacity {old.capacity} -> {new.capacity}, cell "
                                f"capacity {old.cell_capacity} -> {new.cell_capacity}) and reran "
                                "the chunk from its start.")

                (carry, out), _ = neighbors.run_reallocating(
                    config.sr_neighbors, chunk_on, start_carry[0].x, start_carry[0].neighbors,
                    lambda result: _overflowed(*result), note)
            out = jax.device_get(out)
            if series is None:
                series = {k: [np.asarray(v[:1])] for k, v in out.items()}
            bad_step, bad_what = int(carry[1]), int(carry[2])
            if bad_step >= 0:
                last = previous[0]  # the chunk's start: the last finite state
                what = [q for i, q in enumerate(quantity_names(config, carry[0])) if bad_what & (1 << i)]
                t_bad = float(last.t) + (bad_step - int(last.step)) * float(params.dt)
                so_far = Result({k: np.concatenate(v) for k, v in series.items()}, snaps, last,
                                reallocations)
                raise NonFiniteError(
                    f"{scene.name}: non-finite at step {bad_step} (t = {t_bad:.4g}) in "
                    f"{', '.join(what)}; likely cause: {likely_cause(scene.settings)}.",
                    step=bad_step, t=t_bad, quantities=what, result=so_far)
            for k, v in out.items():
                series[k].append(np.asarray(v[1:]))
            for k in series.keys() - out.keys():
                series[k].append(np.full(n // every, fill[k], series[k][0].dtype))
            done += n // every * every
            bar.update(n // every * every)
            at_snapshot = snapshot_every is not None and (step0 + done) % snapshot_every == 0
            if at_snapshot or done == n_steps:
                if snaps[-1]["step"] != int(carry[0].step):
                    snaps.append(snapshot(config, carry[0]))
                if on_snapshot is not None and done < n_steps:
                    on_snapshot(Result({k: np.concatenate(v) for k, v in series.items()},
                                       snaps, carry[0]))
    diagnostics = {k: np.concatenate(v) for k, v in series.items()}
    return Result(diagnostics=diagnostics, snapshots=snaps, state=carry[0], reallocations=reallocations)


def _overflowed(carry, out) -> bool:
    """Did the chunk's neighbour list (in the state, or as the diagnostics saw it) overflow?"""
    return bool(neighbors.overflowed(carry[0].neighbors)) or bool(np.any(out.get("neighbor_overflow", 0)))
