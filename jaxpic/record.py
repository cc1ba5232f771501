"""The run record: what ``simulate`` returns (``Result``), one state's host copy (``snapshot``),
the state's leaves by name, and a run continued from the last snapshot of its file (``resume``),
with a smaller dt if it went non-finite (from its last ``sound`` snapshot).

A snapshot stores the state's leaves under ``/snapshots/<step>/state/<name>`` (``x``, ``v``,
``b``, ``t``, ``step``, and whatever a scheme or force adds, e.g. a neighbour list's
``neighbors/idx``). ``resume(path)`` rebuilds the scene from the file's settings (the scene is
deterministic in them), puts the stored leaves into its state, and hands ``simulate`` the
diagnostics and snapshots so far: the continued run is, to the bit, the uninterrupted one.

A neighbour list that ``simulate`` reallocated after an overflow is larger than the rebuilt
scene's: its capacity is the stored ``neighbors/idx``'s shape and its cell-list capacity (static,
so not a leaf) is stored beside it as ``neighbors/cell_capacity``; the restored list takes both,
so the continued run compiles the same step as the uninterrupted one.
"""

from __future__ import annotations

import dataclasses
import json

import jax
import numpy as np

from .interp import density

@dataclasses.dataclass
class Result:
    """What ``simulate`` returns: host-side NumPy arrays.

    Attributes:
        diagnostics: name → ``[n_saved]`` series (the initial state first).
        snapshots: list of dicts (``step``, ``t``, ``positions``, ``velocities``, ``density``,
            ``b``, and ``state``: every leaf of the state by name, for restarts) at the snapshot
            cadence.
        state: the final state (device arrays).
        reallocations: ``(step, old capacity, new capacity)`` of every neighbour-list
            reallocation (a chunk that overflowed the list was rerun from its start).
    """

    diagnostics: dict
    snapshots: list
    state: object
    reallocations: list = dataclasses.field(default_factory=list)


def snapshot(config, state) -> dict:
    """Host copy of one state: every leaf (``state``), particles, gridded density, B, and the
    pressure where the scheme has one (cell centres ``[nx, ny]``, the incompressible scheme's
    p^{n−1+θ})."""
    grid = config.grid
    rho = density(grid, state.x, config.shape)
    leaves = state_arrays(state)
    return {
        "step": int(state.step), "t": float(state.t), "state": leaves,
        "positions": leaves["x"], "velocities": leaves["v"], "density": np.asarray(rho),
        "b": leaves.get("b"), "pressure": leaves.get("pressure"),
    }


def _name(path) -> str:
    return "/".join(str(getattr(k, "name", getattr(k, "key", getattr(k, "idx", k)))) for k in path)


def state_arrays(state) -> dict:
    """``{name: NumPy array}`` of every array leaf of ``state`` (names like ``x``,
    ``neighbors/idx``), and a neighbour list's ``neighbors/cell_capacity``."""
    leaves, _ = jax.tree_util.tree_flatten_with_path(state)
    out = {_name(path): np.asarray(leaf) for path, leaf in leaves}
    nbrs = getattr(state, "neighbors", None)
    if nbrs is not None and nbrs.cell_capacity is not None:
        out["neighbors/cell_capacity"] = np.asarray(nbrs.cell_capacity, np.int64)
    return out


def _stored_list(template, arrays: dict):
    """``template`` with its neighbour list sized as the stored one (after a reallocation)."""
    nbrs = getattr(template, "neighbors", None)
    if nbrs is None or "neighbors/idx" not in arrays:
        return template
    idx = np.asarray(arrays["neighbors/idx"])
    if idx.ndim != nbrs.idx.ndim:  # another list format: let restore_state name the mismatch
        return template
    cell = arrays.get("neighbors/cell_capacity")
    sized = dataclasses.replace(nbrs, idx=jax.numpy.zeros(idx.shape, nbrs.idx.dtype),
                                cell_capacity=nbrs.cell_capacity if cell is None else int(cell))
    return dataclasses.replace(template, neighbors=sized)


def restore_state(template, arrays: dict):
    """``template`` (a state of the same scene) with every leaf replaced by ``arrays[name]``.

    A stored neighbour list keeps its own capacity (see the module docstring).

    Raises:
        ValueError: a leaf is missing, or its shape or dtype differs from the template's.
    """
    leaves, treedef = jax.tree_util.tree_flatten_with_path(_stored_list(template, arrays))
    out = []
    for path, leaf in leaves:
        name = _name(path)
        if name not in arrays:
            raise ValueError(f"the snapshot has no state leaf {name!r} (it has {sorted(arrays)}).")
        value = np.asarray(arrays[name])
        if value.shape != leaf.shape or value.dtype != leaf.dtype:
            raise ValueError(f"state leaf {name!r}: the snapshot holds {value.dtype}{list(value.shape)}, "
                             f"the rebuilt scene expects {leaf.dtype}{list(leaf.shape)}.")
        out.append(jax.numpy.asarray(value))
    return jax.tree_util.tree_unflatten(treedef, out)


def sound(snap: dict, dt: float) -> bool:
    """A snapshot an explicit step can go on from at ``dt``: its full state is stored and no
    particle crosses a cell per step, max |v| Δt < 1 (a run on its way to non-finite fails this
    first: on the paper's RT scene at C = 1.94 the last snapshot before the overflow moved
    particles 17 cells per step, the one before 0.25)."""
    return "state" in snap and float(np.max(np.abs(snap["state"]["v"]))) * dt < 1.0


# What a restart may change: the step alone. Everything else is the file's physics (and a knob
# such as nu_order or shape would change the state's leaves or its meaning).
RESTART_CHANGES = ("dt",)


def resume(path, *, changes: dict | None = None, force: bool = False):
    """Read a run file for a restart.

    Args:
        path: the run file.
        changes: scene settings to change on the way (only ``RESTART_CHANGES``: a smaller ``dt``
            to continue a run that went non-finite). The state is taken as stored: the
            leapfrog's half-step velocity v^{n−1/2} then belongs to the old dt, a one-off error
            of (Δt_old − Δt_new) a/2 in the velocity, small near balance.
        force: rebuild the scene past a refusal of ``jaxpic.stability``.

    Returns:
        ``(scene, start, info)``: the rebuilt scene, a ``simulate.Result`` whose ``state`` is the
        last snapshot's and whose diagnostics and snapshots are the file's up to it, and ``info``
        with the file's ``n_steps`` (the planned end), ``t_end`` (its time), ``save_every``,
        ``snapshot_every``, ``step`` and ``t`` (where the run continues from). A file that went
        non-finite (``status``) continues from its last ``sound`` snapshot at the new dt;
        ``info["skipped"]`` lists the later, runaway ones.

    Raises:
        ValueError: the file has no restartable snapshot, its scene cannot be rebuilt, or
            ``changes`` names a setting a restart cannot change.
    """
    from . import io
    from .scenes import SCENES, scene_parameters

    run = io.read_run(path)
    attrs = run["attrs"]
    name = attrs.get("scene")
    if name not in SCENES:
        raise ValueError(f"{path}: unknown scene {name!r}; cannot restart.")
    if fixed := sorted(set(changes or {}) - set(RESTART_CHANGES)):
        raise ValueError(f"a restart continues the physics of {path}; it may change only "
                         f"{', '.join(RESTART_CHANGES)} (e.g. a smaller dt after a run went "
                         f"non-finite), not {', '.join(fixed)}.")
    full = [i for i, s in enumerate(run["snapshots"]) if "state" in s]
    if not full:
        raise ValueError(f"{path} has no snapshot with a full state (written by jaxpic < 0.2?); "
                         "cannot restart.")
    if str(attrs.get("status", "")).startswith("incomplete: non-finite"):
        dt = float((changes or {}).get("dt", attrs["settings"]["dt"]))
        full = [i for i in full if sound(run["snapshots"][i], dt)] or full[:1]
    for key in ("n_steps", "save_every", "snapshot_every"):
        if key not in attrs:
            raise ValueError(f"{path} does not record {key!r}; cannot restart.")
    fn = SCENES[name]
    allowed = scene_parameters(fn)
    settings = {k: v for k, v in attrs["settings"].items() if k in allowed} | (changes or {})
    if "force" in allowed:
        settings["force"] = force
    scene = fn(**settings)
    if "adapted" in attrs["settings"]:  # what the first build chose, now given explicitly
        scene = dataclasses.replace(scene, settings={**scene.settings,
                                                     "adapted": attrs["settings"]["adapted"]})
    if "law_from" in attrs["settings"]:  # the fitted law it took: its knobs are settings already
        scene = dataclasses.replace(scene, settings={**scene.settings,
                                                     "law_from": attrs["settings"]["law_from"]})
    last = run["snapshots"][full[-1]]
    state = restore_state(scene.state, last["state"])
    t = run["diagnostics"]["t"]
    keep = int(np.searchsorted(t, float(state.t), side="right"))  # diagnostics up to the snapshot
    diagnostics = {k: v[:keep] for k, v in run["diagnostics"].items()}
    start = Result(diagnostics=diagnostics, snapshots=run["snapshots"][: full[-1] + 1], state=state)
    n_steps = int(attrs["n_steps"])
    info = {"n_steps": n_steps, "t_end": float(attrs.get("t_end", n_steps * attrs["settings"]["dt"])),
            "save_every": int(attrs["save_every"]), "snapshot_every": int(attrs["snapshot_every"]),
            "step": last["step"], "t": last["t"], "restarts": json.loads(attrs.get("restarts", "[]")),
            "skipped": [s["step"] for s in run["snapshots"][full[-1] + 1:]]}
    return scene, start, info
