"""One run too large for one device: the particle axis of a single run sharded over devices.

The particle arrays ``x``, ``v`` ``[n, 2]`` are split along n over a 1-D device mesh (axis
``"particles"``); the grid fields (B, and every deposited density or momentum) are replicated.
Nothing else changes: the same jitted ``trajectory`` of the same step runs, and XLA's SPMD
partitioner inserts the communication. A deposit (``segment_sum``, a scatter-add onto the
replicated grid) becomes a local scatter of each device's particles followed by an all-reduce
of the ``[nx, ny + 1]`` grid; a gather reads the replicated grid locally; particle pushes are
local. Per step that is a few grid-sized all-reduces, independent of the particle count, so
this pays when the particles, not the grid, fill a device. Sums are reordered across devices,
so the result equals the unsharded run to rounding, not bit for bit.

The grid-only schemes (pressure, Lorentz, gravity; no pair force) work as they are. A
neighbour-list short-range force cannot: its pairs cross the shards. ``jaxpic.slabs`` runs that
case by decomposing the domain in space instead (each device owns a slab of x and its
particles in padded buffers, ``shard_map`` with ``ppermute`` exchanges the halo particles within
the cut-off plus skin and migrates the particles that leave a slab).
"""

from __future__ import annotations

import jax
import numpy as np
from jax.sharding import Mesh, NamedSharding, PartitionSpec

from .diagnostics import diagnose
from .simulate import trajectory

PARTICLE_FIELDS = ("x", "v")


def particle_mesh(devices=None) -> Mesh:
    """A 1-D mesh over ``devices`` (default: all) with the axis ``"particles"``."""
    devices = jax.devices() if devices is None else list(devices)
    return Mesh(np.asarray(devices), ("particles",))


def shard_state(state, mesh: Mesh):
    """The state with its particle fields split along the particle axis and every other field
    replicated.

    Raises:
        ValueError: the particle count does not divide the number of devices.
    """
    n, n_dev = state.x.shape[0], mesh.size
    if n % n_dev:
        raise ValueError(f"the particle count ({n}) must be a multiple of the number of devices "
                         f"({n_dev}) to shard the particle axis; change n_row or the densities.")
    split = NamedSharding(mesh, PartitionSpec("particles", None))
    whole = NamedSharding(mesh, PartitionSpec())

    def put(path, leaf):  # path[0] names the state's field (x, v, b, t, …)
        return jax.device_put(leaf, split if path[0].name in PARTICLE_FIELDS else whole)

    return jax.tree_util.tree_map_with_path(put, state)


def run_sharded(scene, n_steps: int, *, save_every: int = 10, devices=None):
    """Run ``scene`` for ``n_steps`` with its particles sharded over ``devices``.

    Returns:
        (final state, diagnostics ``{name: [n_steps // save_every]}`` after each block), device
        arrays; the final particle arrays stay sharded.
    """
    from .schemes import make_step

    mesh = particle_mesh(devices)
    config, mode = scene.config, scene.mode
    run = trajectory(make_step(config), n_steps, save_every=save_every,
                     post_process=lambda s, p: diagnose(config, p, s, mode))
    params = jax.device_put(scene.params, NamedSharding(mesh, PartitionSpec()))
    return jax.jit(run)(shard_state(scene.state, mesh), params)
