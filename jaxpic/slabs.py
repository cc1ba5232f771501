"""One run across devices: the domain cut into slabs along x, each device owning the particles of
its slab (``shard_map`` over a 1-D mesh, axis ``"slabs"``), the pair force included.

Device k of N owns x ∈ [k w, (k + 1) w), w = L_x/N, and holds its particles in fixed-capacity
buffers of ``Capacity.particles`` slots; a slot's id is the particle's index in the one-device
state, −1 where the slot is empty. With a pair force, one step on device k:

1. Rebuild, only when some pair may have come within r_c unseen (the two largest displacements
   since the last rebuild, over own and halo particles of every device, sum past the skin:
   ``neighbors.needs_rebuild``'s test made global). Every device then at once: (a) migrates the
   own particles that left its slab to the neighbour they entered (``lax.ppermute``, at most
   ``Capacity.migration`` a side) into free slots there; (b) picks as its halo the own
   particles within h = r_c + skin of either edge (at most ``Capacity.halo`` a side); (c)
   rebuilds its neighbour list over own and halo particles, empty slots excluded
   (``neighbors.rebuild``). Between rebuilds the slots stay put: a particle may stray past its
   slab edge by less than the skin, which the halo's width h covers.
2. Halo. The picked particles' current positions and fluid labels go to the neighbours
   (``ppermute``), every step.
3. Step. The scheme's own ``step`` runs on the buffer [own | halo from the left | halo from the
   right] with ``PICState.mass`` 1 on own particles and 0 on halo copies and empty slots, and
   with the list valid at its positions (the step keeps it; a step that rebuilt it would be a
   bug, and raises). The forces on the halo copies are discarded with them.

Without a pair force there is no halo and no list, and migration runs every step.

The grid. Every scheme on N > 1 devices owns grid columns: nx must be a multiple of N, and
device k holds the w = nx/N columns of B of its slab (the carry's B split along x; the
θ-scheme's cell-centre pressure and carried grid velocity alike: ``COLUMNS``). It steps on a
block of w + 2G columns, its own and G ghost columns a side
(``ghost_columns``: enough for the step's x-stencils between a deposit and a gather, and for
own particles straying past the edge by the skin and one cell of drift), on a ``Grid`` of
those columns (``Grid.ghosts``), with the positions translated into the block's frame (column
0 at x = 0; the pair force's minimum image keeps the global L_x) and back. At the step's start
the ghost columns of B are copied from the neighbours (``grid.with_ghosts``, two
``ppermute`` calls); each deposit is made on the block, its ghost strips added into the
neighbours' columns they copy and the ghosts then refreshed (``grid.summed``, four
``ppermute`` calls of G columns), so that every node of the block holds the total, and the
roll-based grid operations run unchanged on it (what wraps around the block stays in its outer
ghost columns). Only the owned columns of the new B are kept. The θ-scheme's projection is a
global solve, made on the blocks: a distributed four-colour SOR (``jaxpic.solvers``: ψ's
ghost columns refreshed from the neighbours after each half sweep, the colours by the global
column, the stopping test's max|∇·U| a ``pmax`` over the owned cells, so that every device
sweeps as often as one device would); its G covers, besides, the smoothing of the
projection's density and the grid forces' reach into U (``gathered_reach``). The energy
scheme's E is on each device its part over its own nodes and particles
(``energy.energy_terms``): ``jax.grad`` of it, back through each ``ppermute``'s transpose,
gives every device ∂E/∂x of the whole E at its own particles, with no ``psum`` differentiated
through; its means over all particles (the grid's offset, the x-gradient's mean, the
relaxation's dissipation) are ``psum``s outside the gradient, and each particle's flux
travels with it. An own particle outside the block's exact window at a step's start or end is an error (dt far too large). Slabs narrower
than G are refused. One device (N = 1) holds the whole grid and exchanges nothing.

A full buffer (particles, halo, migration or the neighbour list) sets a flag instead of
dropping anything; the host then enlarges what overflowed and reruns the chunk from its start,
as ``jaxpic.simulate`` does for the list. A particle that crosses more than one slab in a step
is an error (dt far too large). Between chunks the state is the ordinary one-device
``PICState`` (particles in id order), so diagnostics, snapshots and restarts are the ones
``simulate`` makes; diagnostics are taken on that state, gathered from the devices, every
``save_every`` steps.

The same code runs on one host's devices (on a CPU, ``XLA_FLAGS=
--xla_force_host_platform_device_count=N``) or on the devices of several ``jax.distributed``
processes. The paper's scheme (``"adiabatic"``), its energy-conserving variant (``"energy"``,
B_z only, the pair force direct) and the θ-scheme (``"incompressible"``) run this way
(``SCHEMES``), with one pair-force kick per step (``sr_substeps`` = 1) and the ``"sorted"``
list builder (``sr_format="ordered"``). The θ-scheme runs with ``solver="sor"`` (lineax's CG
does not trace inside ``shard_map``, and its FFT preconditioner is global in x). Each equals
the one-device run to rounding (``tests/test_slabs.py``).
"""

from __future__ import annotations

import dataclasses
import logging
import math

import jax
import jax.numpy as jnp
import numpy as np
from jax.sharding import Mesh, NamedSharding, PartitionSpec

from . import neighbors
from .diagnostics import diagnose
from .grid import Grid, from_neighbour, owned, with_ghosts
from .record import Result, snapshot
from .schemes.adiabatic import Adiabatic
from .schemes.energy import EnergyConserving, EnergyState
from .schemes.incompressible import Incompressible, IncompressibleState, grid_velocity_reach
from .schemes.kernels import grid_acceleration_reach
from .schemes.particle import PICState

log = logging.getLogger("jaxpic")

AXIS = "slabs"
# the schemes the slabs run, and their states: their particle operations are local (the energy
# scheme's means over all particles are psums outside its gradient)
SCHEMES = {Adiabatic: PICState, Incompressible: IncompressibleState, EnergyConserving: EnergyState}
PER_PARTICLE = ("x", "v", "species", "flux")  # a state's fields split over the slabs (the labels
# after x and v travel with a particle when it migrates and in the halo); the others but
# the list and the slot masses (t, the step, the θ-scheme's residual …) are replicated, but
# for the grid fields on owned columns, split along their x axis
# flag bits, OR-ed over a chunk's steps and devices
PARTICLES, HALO, MIGRATION, PAIRS, JUMPED, REBUILT, STRAYED = 1, 2, 4, 8, 16, 32, 64
# the grid fields on owned columns, and their x axis: B [c, nx, ny + 1], the θ-scheme's carried
# grid velocity U [2, nx, ny + 1] and its cell-centre pressure [nx, ny]
COLUMNS = {"b": 1, "u": 1, "pressure": 0}
STRAY = 1.0  # cells a particle may move in one step: the ghost columns' margin for the drift


def gathered_reach(scheme) -> int:
    """r, the columns each side of a node that the grid field a step gathers at its particles
    reads of the deposits and B: the grid acceleration's (``kernels.grid_acceleration_reach``)
    or, for the θ-scheme, its grid velocity's (``incompressible.grid_velocity_reach``: the
    projection's ψ is solved on the owned centres and its ghosts copied, so it is exact on the
    whole block)."""
    if isinstance(scheme, Incompressible):
        return grid_velocity_reach(scheme)
    return grid_acceleration_reach(scheme)


def ghost_columns(scheme) -> int:
    """G, the ghost columns each side of a device's block on owned columns (``Slabs``): enough
    that the step is exact on the owned columns.

    Every deposit is summed into the whole block (``grid.summed``), so what the ghosts must
    cover is what the step reads between a deposit and a gather: the gathered field reads r
    columns each side of a node (``gathered_reach``: 1, CSF's filter passes, or the θ-scheme's
    smoothing of the projection's density), and it is gathered at own particles up to s cells
    past the slab's edges (s = ``STRAY``, and the skin with a pair force: between rebuilds an
    own particle strays by less, without one migration puts it back every step), whose shape
    reaches W/2 further (W the shape's width): G > s + r + W/2. The induction's two half steps
    read two columns each side of the velocity's exact ones: G ≥ 2 (the adiabatic and energy
    schemes', exact on the whole block), G ≥ r + 2 (the θ-scheme's U). The energy scheme's
    force, ∂E/∂x_p, reads only the nodes of p's shape (r = 1 is a margin), and its B_z is a
    deposit. The θ-scheme's solve reads the right-hand side and K one node past the owned
    centres: G > r covers it."""
    s = STRAY + (scheme.sr_neighbors.skin if scheme.has_short_range else 0.0)
    r = gathered_reach(scheme)
    g = math.floor(s + r + scheme.shape.width / 2) + 1
    induction = 2 + (r if isinstance(scheme, Incompressible) else 0)
    return max(g, induction if scheme.field else 0)


@dataclasses.dataclass(frozen=True)
class Capacity:
    """Buffer sizes per device (static: a change recompiles).

    Args:
        particles: slots for the device's own particles.
        halo: halo copies received from each neighbour per step.
        migration: particles sent to each neighbour per step.
        pairs: candidate slots of the device's neighbour list (0 without a pair force).
    """

    particles: int
    halo: int
    migration: int
    pairs: int = 0

    def grown(self, flags: int) -> "Capacity":
        """Twice the room of each buffer that overflowed (``flags``), 1.5× for the list."""
        return Capacity(particles=self.particles * (2 if flags & PARTICLES else 1),
                        halo=self.halo * (2 if flags & HALO else 1),
                        migration=self.migration * (2 if flags & MIGRATION else 1),
                        pairs=self.pairs * 3 // 2 + 1 if flags & PAIRS else self.pairs)


class Slabs:
    """The slab decomposition of one scene's scheme over ``n_devices`` (static geometry).

    On more than one device every scheme owns grid columns: device k holds the w = nx/N
    columns of its slab of B (and of the θ-scheme's pressure and carried U), and steps on its
    block of w + 2G columns (G = ``ghost_columns``), the ghosts exchanged with the neighbours
    (``grid.with_ghosts``, ``grid.summed``; the θ-scheme's projection a distributed SOR). One
    device: the whole grid, no exchange.

    Raises:
        ValueError: a scheme not in ``SCHEMES``, the θ-scheme with ``solver="cg"``,
            ``sr_substeps`` > 1, a pair force on jax-md's list builder, slabs narrower than
            two halo widths, nx not a multiple of the devices or slabs of fewer columns than G.
    """

    def __init__(self, scheme, n_devices: int):
        if type(scheme) not in SCHEMES:
            raise ValueError(f"slabs run the schemes {', '.join(repr(c.NAME) for c in SCHEMES)}; "
                             f"got scheme {getattr(scheme, 'NAME', type(scheme).__name__)!r}.")
        if getattr(scheme, "solver", None) == "cg":
            raise ValueError("slabs run the θ-scheme with solver='sor': lineax's conjugate "
                             "gradients cannot be traced inside shard_map (its closure conversion "
                             "loses the mesh axis); set solver='sor'.")
        if getattr(scheme, "sr_substeps", 1) != 1:
            raise ValueError(f"slabs kick with the pair force once per step; got sr_substeps="
                             f"{scheme.sr_substeps} (the halo copies would need forces of their own).")
        grid = scheme.grid
        self.n = int(n_devices)
        self.width = grid.lx / self.n
        self.pairs = scheme.has_short_range
        self.spec = scheme.sr_neighbors if self.pairs else None
        if self.pairs and self.spec.strategy != "sorted":
            raise ValueError("slabs build their lists with the 'sorted' builder: set "
                             f"sr_format='ordered' (got {self.spec.format.value!r}).")
        self.reach = self.spec.r_list if self.pairs else 0.0  # the halo's width h
        if self.n > 1 and self.pairs and self.width <= 2.0 * self.reach:
            raise ValueError(f"{self.n} slabs of nx={grid.nx} are {self.width:g} cells wide, not "
                             f"more than twice the halo (r_cut + skin = {self.reach:g}): use fewer "
                             "devices or a wider grid.")
        self.scheme = scheme
        self.ghosts = ghost_columns(scheme) if self.n > 1 else 0
        if self.ghosts:  # owned columns: a block of the slab's w and G ghosts a side
            w = grid.nx // self.n
            if grid.nx % self.n:
                raise ValueError(f"slabs own whole grid columns: nx={grid.nx} must be a multiple "
                                 f"of the {self.n} devices.")
            if w < self.ghosts:
                raise ValueError(f"{self.n} slabs of nx={grid.nx} are {w} columns wide, fewer than "
                                 f"the {self.ghosts} ghost columns a side that this scheme's step "
                                 "reads (jaxpic.slabs.ghost_columns): use fewer devices or a wider grid.")
            local = Grid(w + 2 * self.ghosts, grid.ny, device_axis=AXIS, ghosts=self.ghosts)
            r, half = gathered_reach(scheme), scheme.shape.width / 2
            self.window = (r + half - 1.0, local.nx - r - half)  # where an own particle's gather is exact
        else:
            local = grid
        self.local = dataclasses.replace(scheme, grid=local)
        self.state_class = SCHEMES[type(scheme)]
        fields = tuple(f.name for f in dataclasses.fields(self.state_class))
        self.labels = tuple(name for name in PER_PARTICLE[2:] if name in fields)  # species, flux
        # the state's fields not per particle: B, t, the step count, and a scheme's own grid
        # state (the θ-scheme's pressure, grid velocity, solver residual and iteration count);
        # every device holds them whole but the grid fields on owned columns (``columns``),
        # split along x
        grid_state = tuple(name for name in fields if name not in PER_PARTICLE + ("neighbors", "mass"))
        self.columns = tuple(name for name in COLUMNS if name in grid_state) if self.ghosts else ()
        self.replicated = tuple(name for name in grid_state if name not in self.columns)

    # -- host side: the one-device state <-> the devices' buffers ---------------------------

    def owner(self, x):
        """The slab (device) that owns each position ``[n, 2]``."""
        return jnp.clip(jnp.floor(x[:, 0] / self.width).astype(jnp.int32), 0, self.n - 1)

    def park(self, k):
        """Where an empty slot of device ``k`` sits: its slab's centre (it carries no mass)."""
        return jnp.stack([(k + 0.5) * self.width, 0.5 * self.scheme.grid.ly])

    def capacity(self, state) -> Capacity:
        """First buffer sizes for ``state``: 1.25× the fullest slab's particles, 1.5× the most
        within a halo width of an edge, a migration of 1% of a slab per step, and 1.5× the
        list's candidates per particle over own and halo particles."""
        x = np.asarray(state.x)
        k = np.asarray(self.owner(x))
        per = np.bincount(k, minlength=self.n)
        left = x[:, 0] - k * self.width
        edge = max(np.bincount(k[left < self.reach], minlength=self.n).max(),
                   np.bincount(k[left >= self.width - self.reach], minlength=self.n).max())
        particles = int(1.25 * per.max()) + 16
        halo = int(1.5 * edge) + 16
        pairs = 0
        if self.pairs:
            per_particle = neighbors.allocate(self.spec, state.x, capacity_multiplier=1.0).capacity / len(x)
            pairs = int(1.5 * per_particle * (per.max() + 2 * edge)) + 64
        return Capacity(particles=particles, halo=halo, migration=16 + particles // 100, pairs=pairs)

    def pack(self, state, cap: Capacity, mesh: Mesh) -> dict:
        """The devices' buffers of a one-device ``state``, sharded over ``mesh``."""
        x, v = np.asarray(state.x), np.asarray(state.v)
        k = np.asarray(self.owner(x))
        c = cap.particles
        ids = np.full(self.n * c, -1, np.int32)
        bx = np.zeros((self.n * c, 2), x.dtype)  # empty slots parked at their slab's centre
        bx[:, 0], bx[:, 1] = np.repeat((np.arange(self.n) + 0.5) * self.width, c), 0.5 * self.scheme.grid.ly
        bv = np.zeros((self.n * c, 2), v.dtype)
        labels = {name: None if getattr(state, name) is None else np.zeros(self.n * c, x.dtype)
                  for name in self.labels}
        for d in range(self.n):
            mine = np.flatnonzero(k == d)
            if len(mine) > c:
                raise ValueError(f"slab {d} holds {len(mine)} particles, more than its {c} slots.")
            slots = d * c + np.arange(len(mine))
            ids[slots], bx[slots], bv[slots] = mine, x[mine], v[mine]
            for name, a in labels.items():
                if a is not None:
                    a[slots] = np.asarray(getattr(state, name))[mine]
        carry = {"x": bx, "v": bv, **labels, "ids": ids, "flags": np.zeros(self.n, np.int32),
                 **{name: None if getattr(state, name) is None else np.asarray(getattr(state, name))
                    for name in self.replicated + self.columns}}
        if self.pairs:  # no halo picked and no list yet: the reference far off forces a rebuild
            n_local = c + (2 * cap.halo if self.n > 1 else 0)
            carry |= {"send_left": np.full(self.n * cap.halo, c, np.int32),
                      "send_right": np.full(self.n * cap.halo, c, np.int32),
                      "reference": np.full((self.n * n_local, 2), 1e6, x.dtype),
                      "idx": np.full((2 * self.n, cap.pairs), n_local, np.int32),
                      "rebuilds": np.zeros(self.n, np.int32)}
        specs = self.specs(carry)
        return {name: None if a is None else jax.device_put(a, NamedSharding(mesh, specs[name]))
                for name, a in carry.items()}

    def specs(self, carry: dict) -> dict:
        """Each buffer's ``PartitionSpec``: split over the slabs, the grid fields on owned
        columns along their x axis (``COLUMNS``), the replicated fields whole."""
        return {name: PartitionSpec() if name in self.replicated else
                PartitionSpec(*(None,) * COLUMNS[name], AXIS) if name in self.columns else
                PartitionSpec(AXIS) for name in carry}

    def gathered(self, carry, n_particles: int, nbrs=None):
        """The one-device state of the buffers: live slots in id order (jit-safe)."""
        ids = carry["ids"]
        order = jnp.argsort(jnp.where(ids >= 0, ids, jnp.iinfo(jnp.int32).max))[:n_particles]
        labels = {name: None if carry[name] is None else carry[name][order] for name in self.labels}
        return self.state_class(x=carry["x"][order], v=carry["v"][order], neighbors=nbrs, **labels,
                                **{name: carry[name] for name in self.replicated + self.columns})

    # -- device side: one step on one slab --------------------------------------------------

    def _send(self, arrays: dict, mask, size: int, to: int):
        """The ``mask``-ed rows of ``arrays`` (at most ``size``, ids −1 beyond) sent ``to`` = ±1
        slab along x; ``(received, overflowed)``."""
        idx = jnp.nonzero(mask, size=size, fill_value=mask.shape[0])[0]
        out = {name: None if a is None else jnp.take(a, idx, axis=0, mode="fill",
                                                     fill_value=-1 if name == "ids" else 0)
               for name, a in arrays.items()}
        return jax.tree_util.tree_map(lambda a: from_neighbour(a, AXIS, to), out), jnp.sum(mask) > size

    def step(self, c: dict, params, cap: Capacity) -> dict:
        """One step of device ``lax.axis_index("slabs")``'s buffers ``c`` (inside ``shard_map``)."""
        k = jax.lax.axis_index(AXIS)
        if not self.pairs:
            c = self._migrate(c, k, cap) if self.n > 1 else c
            x, v, mass, nbrs = c["x"], c["v"], (c["ids"] >= 0).astype(c["x"].dtype), None
            labels = {name: c[name] for name in self.labels}
        else:
            halo = self._forward(c, cap)  # positions of the halo picked at the last rebuild
            x = jnp.concatenate([c["x"], halo["x"]]) if self.n > 1 else c["x"]
            c, halo = jax.lax.cond(self._moved_past_skin(c, x, halo),
                                   lambda c: self._rebuild(c, k, cap), lambda c: (c, halo), c)
            own = c["ids"] >= 0
            x, v, mass = c["x"], c["v"], own.astype(c["x"].dtype)
            labels = {name: c[name] for name in self.labels}
            if self.n > 1:
                x = jnp.concatenate([x, halo["x"]])
                v = jnp.concatenate([v, jnp.zeros_like(halo["x"])])
                labels = {name: None if a is None else jnp.concatenate([a, halo[name]])
                          for name, a in labels.items()}
                mass = jnp.concatenate([mass, jnp.zeros(2 * cap.halo, x.dtype)])
        n_own, lx = cap.particles, self.scheme.grid.lx
        if self.ghosts:  # in the block's frame (its column 0 at x = 0): a translation, mod L
            x0 = (k * (self.scheme.grid.nx // self.n) - self.ghosts).astype(x.dtype)
            x = x.at[:, 0].set(jnp.mod(x[:, 0] - x0, lx))
        if self.pairs:
            # the list as the step should see it: built over own and halo particles, and valid
            # at x (its reference), so that the step's own update keeps it
            nbrs = neighbors.Neighbors(idx=c["idx"], reference=x, error=jnp.zeros((), jnp.uint8),
                                       rebuilds=jnp.zeros((), jnp.int32))
        grid_state = {name: c[name] for name in self.replicated}
        for name in self.columns:  # owned columns: the block's, the ghosts from the neighbours
            grid_state[name] = None if c[name] is None else with_ghosts(self.local.grid, c[name])
        state = self.state_class(x=x, v=v, neighbors=nbrs, mass=mass, **labels, **grid_state)
        new = self.local.step(state, params)  # the scheme's own step
        x_new = new.x[:n_own]
        flags = c["flags"]
        if self.pairs:
            flags = flags | jnp.where(new.neighbors.rebuilds > 0, REBUILT, 0)
        if self.ghosts:  # an own particle outside the window, at the step's start or end
            lo, hi = self.window
            outside = lambda x: (c["ids"] >= 0) & ((x[:, 0] < lo) | (x[:, 0] >= hi))  # noqa: E731
            flags = flags | jnp.where(jnp.any(outside(x[:n_own]) | outside(x_new)), STRAYED, 0)
            x_new = x_new.at[:, 0].set(jnp.mod(x_new[:, 0] + x0, lx))
        out = {**c, "x": x_new, "v": new.v[:n_own], "flags": flags,
               **{name: getattr(new, name) for name in self.replicated}}
        for name in self.columns:  # only the owned columns of the new fields
            out[name] = None if c[name] is None else owned(self.local.grid, getattr(new, name))
        return out

    def _forward(self, c: dict, cap: Capacity) -> dict:
        """The halo copies from both neighbours, ``[2 halo]`` (left's first): the positions and
        labels now of the slots each picked at the last rebuild (``send_left``, ``send_right``)."""
        if self.n == 1:
            return {}
        part = {"x": c["x"], "ids": c["ids"], **{name: c[name] for name in self.labels}}
        take = lambda idx: {name: None if a is None else jnp.take(a, idx, axis=0, mode="fill",  # noqa: E731
                                                                   fill_value=-1 if name == "ids" else 0)
                            for name, a in part.items()}
        shift = lambda tree, to: jax.tree_util.tree_map(lambda a: from_neighbour(a, AXIS, to), tree)  # noqa: E731
        from_right, from_left = shift(take(c["send_left"]), -1), shift(take(c["send_right"]), +1)
        return jax.tree_util.tree_map(lambda a, b: jnp.concatenate([a, b]), from_left, from_right)

    def _moved_past_skin(self, c: dict, x, halo: dict):
        """True on every device when some pair may have come within r_c since the last rebuild:
        the two largest displacements of own and halo particles, over all devices, sum past the
        skin (``neighbors.needs_rebuild``'s test, made global)."""
        present = c["ids"] >= 0
        if self.n > 1:
            present = jnp.concatenate([present, halo["ids"] >= 0])
        d = jnp.sqrt(jnp.sum(jax.vmap(neighbors.periodic_x(self.spec.lx))(x, c["reference"]) ** 2, axis=1))
        d = jnp.where(present, d, 0.0)
        top = jax.lax.top_k(d, 2)[0]
        top = jax.lax.top_k(jax.lax.all_gather(top, AXIS).reshape(-1), 2)[0]
        return top[0] + top[1] > self.spec.skin

    def _rebuild(self, c: dict, k, cap: Capacity):
        """Migrate, pick the halo (own particles within r_c + skin of each edge) and rebuild the
        list over own and halo particles: the slots change only here. ``(c, halo)``, the halo
        as ``_forward`` gives it."""
        if self.n > 1:
            c = self._migrate(c, k, cap)
        own, x = c["ids"] >= 0, c["x"]
        x0 = k * self.width
        flags = c["flags"]
        if self.n > 1:
            near_left = own & (x[:, 0] < x0 + self.reach)
            near_right = own & (x[:, 0] >= x0 + self.width - self.reach)
            pick = lambda near: jnp.nonzero(near, size=cap.halo,  # noqa: E731
                                            fill_value=cap.particles)[0].astype(jnp.int32)
            c["send_left"], c["send_right"] = pick(near_left), pick(near_right)
            flags = flags | jnp.where((jnp.sum(near_left) > cap.halo) | (jnp.sum(near_right) > cap.halo),
                                      HALO, 0)
        halo = self._forward(c, cap)
        if self.n > 1:
            x = jnp.concatenate([x, halo["x"]])
            own = jnp.concatenate([own, halo["ids"] >= 0])
        empty = neighbors.Neighbors(idx=c["idx"], reference=x, error=jnp.zeros((), jnp.uint8),
                                    rebuilds=jnp.zeros((), jnp.int32))
        nbrs = neighbors.rebuild(self.spec, empty, x, own)
        flags = flags | jnp.where(neighbors.overflowed(nbrs), PAIRS, 0)
        return {**c, "idx": nbrs.idx, "reference": x, "flags": flags, "rebuilds": c["rebuilds"] + 1}, halo

    def _migrate(self, c: dict, k, cap: Capacity) -> dict:
        """Own particles outside the slab to the neighbour they entered, into its free slots."""
        own = c["ids"] >= 0
        where = self.owner(c["x"])
        left, right = (k - 1) % self.n, (k + 1) % self.n
        go_left = own & (where != k) & (where == left)
        go_right = own & (where != k) & (where == right) & ~go_left
        flags = c["flags"] | jnp.where(jnp.any(own & (where != k) & ~go_left & ~go_right), JUMPED, 0)
        part = {"x": c["x"], "v": c["v"], "ids": c["ids"], **{name: c[name] for name in self.labels}}
        from_right, full_l = self._send(part, go_left, cap.migration, -1)
        from_left, full_r = self._send(part, go_right, cap.migration, +1)
        flags = flags | jnp.where(full_l | full_r, MIGRATION, 0)
        ids = jnp.where(go_left | go_right, -1, c["ids"])
        incoming = jax.tree_util.tree_map(lambda a, b: jnp.concatenate([a, b]), from_left, from_right)
        arriving = incoming["ids"] >= 0
        free = jnp.nonzero(ids < 0, size=2 * cap.migration, fill_value=cap.particles)[0]
        rank = jnp.cumsum(arriving) - 1
        target = jnp.where(arriving, free[jnp.clip(rank, 0, 2 * cap.migration - 1)], cap.particles)
        flags = flags | jnp.where(jnp.sum(arriving) > jnp.sum(ids < 0), PARTICLES, 0)
        out = {**c, "ids": ids.at[target].set(incoming["ids"], mode="drop"), "flags": flags}
        for name in ("x", "v") + self.labels:
            if c[name] is not None:
                out[name] = c[name].at[target].set(incoming[name], mode="drop")
        gone = out["ids"] < 0  # empty slots sit still at the slab's centre
        out["x"] = jnp.where(gone[:, None], self.park(k).astype(out["x"].dtype), out["x"])
        out["v"] = jnp.where(gone[:, None], 0.0, out["v"])
        return out

    # -- a compiled chunk -------------------------------------------------------------------

    def chunk(self, mesh: Mesh, cap: Capacity, every: int, n_blocks: int, n_particles: int, mode,
              carry: dict):
        """``run(carry, params, nbrs) -> (flags, state, diagnostics)``: ``n_blocks`` blocks of
        ``every`` steps from the buffers ``carry``, ``diagnose`` of the gathered state after each
        (``nbrs``: its list, or ``None``); the flags OR-ed over steps and devices, and the
        one-device state at the end. Its outputs are replicated, so every process of a
        ``jax.distributed`` run can read them. ``carry``: buffers of the layout it will take
        (``pack``'s)."""
        whole = PartitionSpec()
        specs = self.specs(carry)

        def block(carry, params):
            return jax.lax.fori_loop(0, every, lambda _, c: self.step(c, params, cap), carry)

        blocks = jax.shard_map(block, mesh=mesh, in_specs=(specs, whole), out_specs=specs,
                               check_vma=False)

        def run(carry, params, nbrs):
            def body(c, _):
                c = blocks(c, params)
                state = self.gathered(c, n_particles, nbrs)
                ids = jnp.sort(c["ids"])[-n_particles:]
                out = diagnose(self.scheme, params, state, mode)
                out["slab_particles"] = jnp.sum(c["ids"] >= 0)  # migration keeps every particle:
                out["slab_id_mismatch"] = jnp.sum(ids != jnp.arange(n_particles))  # N, and 0
                if self.pairs:  # every device rebuilds at once
                    out["slab_rebuilds"] = jnp.max(c["rebuilds"])
                return c, out

            carry, out = jax.lax.scan(body, carry, None, length=n_blocks)
            bits = jnp.asarray([PARTICLES, HALO, MIGRATION, PAIRS, JUMPED, REBUILT, STRAYED], jnp.int32)  # an OR
            raised = jnp.max(((carry["flags"][:, None] & bits) != 0).astype(jnp.int32), axis=0)
            flags = jnp.sum(bits * raised)  # across devices, as max (XLA-CPU has no OR reduce)
            return flags, self.gathered(carry, n_particles), out

        return jax.jit(run, out_shardings=NamedSharding(mesh, PartitionSpec()))


def one_device_counters(n_particles: int) -> dict:
    """The slab counters' values over a stretch of a run made on one device (a slab run's
    restart from a one-device file, or the reverse): every particle kept (N, no id missing) and
    no slab list rebuilt."""
    return {"slab_particles": n_particles, "slab_id_mismatch": 0, "slab_rebuilds": 0}


def slab_mesh(devices=None) -> Mesh:
    """A 1-D mesh over ``devices`` (default: all, of every process) with the axis ``"slabs"``."""
    devices = jax.devices() if devices is None else list(devices)
    return Mesh(np.asarray(devices), (AXIS,))


def run_slabs(scene, n_steps: int, *, save_every: int = 10, snapshot_every: int | None = None,
              chunk: int = 200, devices=None, capacity: Capacity | None = None,
              start: Result | None = None, on_snapshot=None) -> Result:
    """Run ``scene`` for ``n_steps`` with its domain in slabs along x over ``devices``: what
    ``jaxpic.simulate.simulate`` does on one device (its arguments, its ``Result``).

    Args:
        save_every: steps between diagnostics (the last interval is the remainder).
        snapshot_every: steps between snapshots (a multiple of ``save_every``); ``None`` keeps
            the first and last states.
        chunk: steps per compiled chunk (a multiple of ``save_every``): buffers that overflow in
            a chunk are enlarged and the chunk rerun from its start.
        devices: the mesh's devices (default ``jax.devices()``).
        capacity: first buffer sizes (default ``Slabs.capacity`` of the start state).
        start: continue this run (``Result``, e.g. ``jaxpic.record.resume``).
        on_snapshot: called with the ``Result`` so far after each snapshot (a checkpoint hook).

    Returns:
        a ``Result``: diagnostics (the initial state first; ``slab_particles`` and
        ``slab_id_mismatch`` added, N and 0 where migration kept every particle, and with a pair
        force ``slab_rebuilds``, the devices' list rebuilds since the chunk began, the first
        step of a chunk always being one; ``neighbor_rebuilds`` counts the diagnostics' own
        list), snapshots,
        the final one-device ``state``, and each reallocation as ``(step, old Capacity, new
        Capacity)``.

    Raises:
        ValueError: a scheme or geometry the slabs cannot run (``Slabs``), or bad step counts.
        NonFiniteError: the state became non-finite (found at a chunk's end; the step named is
            that chunk's last), or a particle crossed more than one slab in a step (or, on owned
            grid columns, left its block's exact window: ``ghost_columns``).
    """
    from .simulate import NonFiniteError, _compiled_diagnose, chunk_length

    chunk = chunk_length(n_steps, save_every, snapshot_every, chunk)
    mesh = slab_mesh(devices)
    slabs = Slabs(scene.config, mesh.size)
    config, params, mode = scene.config, scene.params, scene.mode
    state = scene.state if start is None else start.state
    n_particles = int(state.x.shape[0])
    if start is None:
        diag = jax.device_get(_compiled_diagnose(config, mode)(params, state))
        series = {k: [np.asarray(v)[None]] for k, v in diag.items()}
        series["slab_particles"] = [np.asarray([n_particles])]
        series["slab_id_mismatch"] = [np.asarray([0])]
        if slabs.pairs:
            series["slab_rebuilds"] = [np.asarray([0])]
        snaps = [snapshot(config, state)]
    else:
        series = {k: [np.asarray(v)] for k, v in start.diagnostics.items()}
        saved = len(start.diagnostics["t"])  # a one-device run's file has no slab counters
        for name, before in one_device_counters(n_particles).items():
            if name not in series and (name != "slab_rebuilds" or slabs.pairs):
                series[name] = [np.full(saved, before)]
        snaps = list(start.snapshots)
    so_far = lambda: {k: np.concatenate(v) for k, v in series.items()}  # noqa: E731
    cap = slabs.capacity(state) if capacity is None else capacity
    reallocations, compiled, done, step0 = [], {}, 0, int(state.step)
    while done < n_steps:
        n = min(chunk, n_steps - done)
        every = save_every if n >= save_every else n  # the exact remainder, last
        s0 = int(state.step)
        nbrs = neighbors.allocate(slabs.spec, state.x) if slabs.pairs else None
        while True:
            key = (cap, every, n // every)
            carry = slabs.pack(state, cap, mesh)
            if key not in compiled:
                compiled[key] = slabs.chunk(mesh, cap, every, n // every, n_particles, mode, carry)
            flags, end, out = compiled[key](carry, params, nbrs)
            flags = int(flags)
            if flags & REBUILT:
                raise RuntimeError("the scheme's step rebuilt a slab's neighbour list (it must keep "
                                   "the one it is given): a bug in jaxpic.slabs.")
            list_full = slabs.pairs and bool(np.any(np.asarray(out["neighbor_overflow"])))
            if flags & (JUMPED | STRAYED):
                what = ("crossed more than one slab" if flags & JUMPED else
                        f"moved past its slab's ghost columns ({slabs.ghosts} a side)")
                raise NonFiniteError(f"{scene.name}: a particle {what} in a step in steps "
                                     f"{s0}–{s0 + n}: dt is far too large.",
                                     step=s0, quantities=["slab migration"],
                                     result=Result(so_far(), snaps, state, reallocations))
            if not (flags or list_full):
                break
            if list_full:  # the diagnostics' list
                nbrs = neighbors.reallocate(slabs.spec, nbrs, state.x)
            new = cap.grown(flags)
            log.warning(f"{scene.name}: slab buffers overflowed in steps {s0}–{s0 + n} ({cap} -> "
                        f"{new}); reallocated and reran the chunk from its start.")
            reallocations.append((s0, cap, new))
            cap = new
        if not all(bool(jnp.all(jnp.isfinite(a))) for a in (end.x, end.v)):
            raise NonFiniteError(f"{scene.name}: non-finite by step {s0 + n} (in steps {s0}–{s0 + n}).",
                                 step=s0 + n, quantities=["positions or velocities"],
                                 result=Result(so_far(), snaps, state, reallocations))
        state = end
        if slabs.pairs:
            state = dataclasses.replace(state, neighbors=neighbors.allocate(slabs.spec, state.x))
        for k, v in jax.device_get(out).items():
            series[k].append(np.asarray(v))
        done += n // every * every
        at_snapshot = snapshot_every is not None and (step0 + done) % snapshot_every == 0
        if at_snapshot or done == n_steps:
            snaps.append(snapshot(config, state))
            if on_snapshot is not None and done < n_steps:
                on_snapshot(Result(so_far(), snaps, state, reallocations))
    return Result(diagnostics=so_far(), snapshots=snaps, state=state, reallocations=reallocations)


__all__ = ["AXIS", "Capacity", "Slabs", "gathered_reach", "ghost_columns", "one_device_counters", "run_slabs", "slab_mesh"]
