"""Neighbour lists for the short-range force, in jax-md's layout, from one of two builders.

The domain is periodic in x and walled in y (``jaxpic.grid``). jax-md's periodic spaces wrap
every axis, so the list is built in a box ``[lx, ly + r_list]`` taller than the domain (y never
reaches the wrapped cells' particles), with a displacement that takes the minimum image in x
only (``periodic_x``). Pairs interact across x = 0 = lx and never across a wall.

The list holds every pair closer than r_list = r_c + skin. Two builders make it
(``NeighborSpec.builder``):

* ``"sorted"`` (the default for the OrderedSparse format): particles sorted by cell, each
  particle's candidates read as contiguous windows of the sorted order, no padded cells and no
  scatter of candidates (``jaxpic.sorted_neighbors``); 9–19× cheaper a rebuild than jax-md's on
  the RT scene late in a run, the same pairs. It is rebuilt when the two largest displacements
  since the last build sum past the skin (d₁ + d₂ > skin): a pair's separation changes by at
  most d_i + d_j, so no pair within r_c is missed, and one fast particle alone may move up to
  the whole skin before the list is rebuilt.
* ``"jax_md"``: ``jax_md.partition.neighbor_list`` (every format), rebuilt inside the jitted,
  scanned step when some particle has moved more than skin/2 since the last build (jax-md's
  ``update`` test).

A full buffer (more neighbours, candidates, or particles per cell than were allocated) sets
the ``error`` flag instead of failing: ``overflowed`` reads it, and the host reallocates with
``allocate`` and reruns (``jaxpic.simulate`` does, chunk by chunk).

The list is an ordinary pytree field of the state (``Neighbors``: the index buffer, the
reference positions of the last build, the error code and a rebuild counter are array leaves),
so it is saved and restored with the rest of the state.

jax-md itself is imported by the functions that build, update or read a list, not by this
module: its package imports its neural-network and rigid-body modules, seconds of start-up
that a scene without a pair force never needs (``tests/test_startup.py`` checks it stays so).
"""

from __future__ import annotations

import dataclasses
import enum
import functools
import importlib
import importlib.util
import sys
from typing import TYPE_CHECKING

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float, Int

from . import sorted_neighbors

if TYPE_CHECKING:
    from jax_md import partition


def _partition():
    """jax-md's ``partition`` module (cell and neighbour lists), imported where a list is first
    made or used. jax-md's package ``__init__`` imports every module it has, and its rigid-body
    and neural-network modules compile arrays eagerly on import: 5–9 s of start-up, for modules
    jaxpic never uses. Where jax-md is not imported yet, its package is entered without running
    that ``__init__`` (``module_from_spec`` sets its ``__path__``), and an attribute it lacks
    (``jax_md.energy``) imports that submodule on first use (PEP 562), so a later
    ``import jax_md`` elsewhere still reaches every module."""
    if "jax_md" not in sys.modules:
        package = importlib.util.module_from_spec(importlib.util.find_spec("jax_md"))
        package.__getattr__ = _jax_md_submodule
        sys.modules["jax_md"] = package
    return importlib.import_module("jax_md.partition")


def _jax_md_submodule(name: str):
    """``jax_md.<name>``, imported on first use; an ``AttributeError`` where jax-md has no such
    module, as a module without the attribute gives (so ``hasattr`` still answers)."""
    try:
        return importlib.import_module(f"jax_md.{name}")
    except ModuleNotFoundError as err:
        if err.name != f"jax_md.{name}":  # a module that exists but lacks a dependency
            raise
        raise AttributeError(f"module 'jax_md' has no attribute {name!r}") from None


class Format(enum.Enum):
    """jax-md's list formats: ``dense`` ``[n, capacity]`` per particle; ``sparse`` ``[2, capacity]``
    pairs, each twice; ``ordered`` ``[2, capacity]`` pairs i > j, each once."""

    DENSE = "dense"
    SPARSE = "sparse"
    ORDERED = "ordered"

    @classmethod
    def parse(cls, value) -> "Format":
        if isinstance(value, cls):
            return value
        try:
            return cls(str(value).lower())
        except ValueError:
            allowed = ", ".join(f.value for f in cls)
            raise ValueError(f"sr_format must be one of {allowed}; got {value!r}.") from None

    @property
    def jax_md(self) -> partition.NeighborListFormat:
        partition = _partition()

        return {Format.DENSE: partition.Dense, Format.SPARSE: partition.Sparse,
                Format.ORDERED: partition.OrderedSparse}[self]


@dataclasses.dataclass(frozen=True)
class NeighborSpec:
    """Static geometry of a neighbour list (hashable: changing it recompiles).

    Args:
        lx, ly: periodic length in x and wall distance in y, cells.
        r_cut: the force's cut-off, cells.
        skin: extra radius; the list is rebuilt when a particle has moved skin/2, cells.
        format: ``Format.DENSE`` (default), ``SPARSE`` or ``ORDERED``.
        builder: ``"sorted"`` (``jaxpic.sorted_neighbors``, OrderedSparse only) or ``"jax_md"``
            (``jax_md.partition.neighbor_list``); ``None`` (default): ``"sorted"`` for the
            OrderedSparse format, ``"jax_md"`` for the others.
    """

    lx: float
    ly: float
    r_cut: float
    skin: float
    format: Format = Format.DENSE
    builder: str | None = None

    def __post_init__(self):
        if not (self.r_cut > 0 and self.skin >= 0):
            raise ValueError(f"need r_cut > 0 and skin >= 0; got r_cut={self.r_cut}, skin={self.skin}.")
        if self.r_cut + self.skin >= 0.5 * self.lx * (1.0 - 1e-4):
            raise ValueError(f"r_cut + skin ({self.r_cut + self.skin:.3g}) must stay below lx/2 "
                             f"({0.5 * self.lx:g}) for the minimum image in x.")
        if self.builder not in (None, *BUILDERS):
            raise ValueError(f"builder must be one of {', '.join(BUILDERS)} (or None); got {self.builder!r}.")
        if self.builder == "sorted" and self.format is not Format.ORDERED:
            raise ValueError(f"the 'sorted' builder makes OrderedSparse lists; got format "
                             f"{self.format.value!r}: use builder='jax_md' or format 'ordered'.")

    @property
    def strategy(self) -> str:
        """The builder in use: ``builder``, or the default for the format."""
        if self.builder is not None:
            return self.builder
        return "sorted" if self.format is Format.ORDERED else "jax_md"

    @property
    def r_list(self) -> float:
        return self.r_cut + self.skin

    @property
    def box(self):
        return np.asarray([self.lx, self.ly + self.r_list], np.float32)  # host array: jax-md's cell list needs one


BUILDERS = ("sorted", "jax_md")


class Neighbors(eqx.Module):
    """A neighbour list in the state.

    Args:
        idx: jax-md's index buffer, ``[n, capacity]`` (dense) or ``[2, capacity]`` (sparse);
            padding entries hold n. The ``"sorted"`` builder's capacity counts candidate
            slots, of which about two thirds hold pairs.
        reference: positions at the last build, ``[n, 2]``, cells.
        error: jax-md's ``PartitionError`` code (bit 0: list overflow, bit 1: cell overflow).
        rebuilds: number of rebuilds since allocation.
        cell_capacity: particles per cell of jax-md's cell list (``None``: no cell list, all
            pairs are candidates, or the ``"sorted"`` builder). Static: changing it recompiles.
    """

    idx: Int[Array, "..."]
    reference: Float[Array, "n 2"]
    error: Array
    rebuilds: Int[Array, ""]
    cell_capacity: int | None = eqx.field(static=True, default=None)

    @property
    def capacity(self) -> int:
        return int(self.idx.shape[-1])


def periodic_x(lx: float):
    """``displacement_fn(a, b) -> a − b`` ``[2]``, minimum image in x (period lx), plain in y."""

    period = jnp.asarray([lx, 0.0])
    inverse = jnp.asarray([1.0 / lx, 0.0])

    def displacement_fn(a, b, **unused):  # jax-md passes t=… to every displacement
        d = a - b
        return d - period.astype(d.dtype) * jnp.round(d * inverse.astype(d.dtype))

    return displacement_fn


def _in_box(spec: NeighborSpec, x):
    """Positions for the cell list: x folded into [0, lx) (a wrap may round to lx exactly)."""
    return jnp.stack([jnp.where(x[:, 0] >= spec.lx, x[:, 0] - spec.lx, x[:, 0]), x[:, 1]], axis=1)


def _fns(spec: NeighborSpec, capacity_multiplier: float = 1.25):
    """jax-md's list functions for ``spec``, made once per spec and float width: its
    ``allocate`` jits functions it defines inside ``neighbor_list``, so fresh ones would recompile
    at every allocation. Keyed on ``jax_enable_x64`` too, since the constants jax-md makes take
    the default float width of the moment they are made (a scene in float64 switches x64 on)."""
    x64 = jax.dtypes.canonicalize_dtype(np.float64) == np.float64
    return _cached_fns(spec, float(capacity_multiplier), x64)


@functools.lru_cache(maxsize=64)
def _cached_fns(spec: NeighborSpec, capacity_multiplier: float, x64: bool):
    # Made eagerly even when first asked inside a jit (``update``), so the cached closures hold
    # concrete constants, never a tracer of the trace that happened to ask first.
    partition = _partition()

    with jax.ensure_compile_time_eval():
        return partition.neighbor_list(periodic_x(spec.lx), spec.box, spec.r_cut,
                                       dr_threshold=spec.skin,
                                       capacity_multiplier=capacity_multiplier,
                                       format=spec.format.jax_md)


def allocate(spec: NeighborSpec, x: Float[Array, "n 2"], *, capacity_multiplier: float = 1.25,
             extra_capacity: int = 0) -> Neighbors:
    """Build a list at ``x`` on the host, sized from the neighbours found there.

    Args:
        capacity_multiplier: room for fluctuations, relative to the maximum found (jax-md's).
        extra_capacity: further neighbours per particle (dense) or particles per cell (jax-md
            sparse); further candidate slots per particle (``"sorted"``).
    """
    if spec.strategy == "sorted":
        idx, error = sorted_neighbors.allocate(spec.lx, spec.ly, spec.r_list, _in_box(spec, x),
                                               capacity_multiplier, extra_capacity)
        return Neighbors(idx=idx, reference=x, error=error.astype(jnp.uint8),
                         rebuilds=jnp.zeros((), jnp.int32), cell_capacity=None)
    with jax.numpy_rank_promotion("allow"):  # jax-md's own code broadcasts by rank
        nl = _fns(spec, capacity_multiplier).allocate(_in_box(spec, x), extra_capacity=extra_capacity)
    return Neighbors(idx=nl.idx, reference=x, error=nl.error.code,
                     rebuilds=jnp.zeros((), jnp.int32), cell_capacity=nl.cell_list_capacity)


def update(spec: NeighborSpec, nbrs: Neighbors, x: Float[Array, "n 2"]) -> Neighbors:
    """The list at ``x``: rebuilt if any particle moved more than skin/2 since the last build,
    else unchanged (pure; jit/scan-safe). A build that does not fit sets ``error``.

    ``"sorted"``: rebuilt when the two largest displacements since the last build sum past the
    skin; ``"jax_md"``: when one displacement passes skin/2."""
    if spec.strategy == "sorted":
        return _update_sorted(spec, nbrs, x)
    partition = _partition()

    fns = _fns(spec)
    cell_size = spec.r_list
    cl_fn = None
    if nbrs.cell_capacity is not None:
        cl_fn = partition.cell_list(spec.box, cell_size)
    nl = partition.NeighborList(nbrs.idx, _in_box(spec, nbrs.reference),
                                partition.PartitionError(nbrs.error), nbrs.cell_capacity,
                                nbrs.capacity, spec.format.jax_md, cell_size, cl_fn, fns.update)
    with jax.numpy_rank_promotion("allow"):  # jax-md's own code broadcasts by rank
        new = fns.update(_in_box(spec, x), nl)
    rebuilt = jnp.any(new.reference_position != nl.reference_position)
    return Neighbors(idx=new.idx, reference=jnp.where(rebuilt, x, nbrs.reference),
                     error=new.error.code, rebuilds=nbrs.rebuilds + rebuilt.astype(jnp.int32),
                     cell_capacity=nbrs.cell_capacity)


def needs_rebuild(spec: NeighborSpec, reference: Float[Array, "n 2"], x: Float[Array, "n 2"]):
    """True (a JAX bool) when some pair may have come within r_c unseen: the two largest
    displacements since ``reference`` sum past the skin (|Δr_ij| ≤ d_i + d_j ≤ d₁ + d₂)."""
    d = jnp.sqrt(jnp.sum(jax.vmap(periodic_x(spec.lx))(x, reference) ** 2, axis=1))
    first = jnp.argmax(d)
    d1 = d[first]
    d2 = jnp.max(jnp.where(jnp.arange(d.shape[0]) == first, 0.0, d))
    return d1 + d2 > spec.skin


def _update_sorted(spec: NeighborSpec, nbrs: Neighbors, x):
    rebuilt = needs_rebuild(spec, nbrs.reference, x)

    def rebuild(_):
        idx, error = sorted_neighbors.build(spec.lx, spec.ly, spec.r_list, _in_box(spec, x),
                                            nbrs.capacity)
        return idx, nbrs.error | error.astype(nbrs.error.dtype)

    idx, error = jax.lax.cond(rebuilt, rebuild, lambda _: (nbrs.idx, nbrs.error), None)
    return Neighbors(idx=idx, reference=jnp.where(rebuilt, x, nbrs.reference), error=error,
                     rebuilds=nbrs.rebuilds + rebuilt.astype(jnp.int32), cell_capacity=None)


def rebuild(spec: NeighborSpec, nbrs: Neighbors, x: Float[Array, "n 2"], alive) -> Neighbors:
    """The list rebuilt at ``x`` over the ``alive`` particles only (``[n]`` bool; the others take
    no pair), its reference ``x``, so that ``update`` keeps it until a particle moves: the
    ``"sorted"`` builder's (``jaxpic.slabs`` builds a device's list each step this way).

    Raises:
        ValueError: the spec's builder is jax-md's, which has no such mask.
    """
    if spec.strategy != "sorted":
        raise ValueError(f"a list over some particles only needs the 'sorted' builder (sr_format "
                         f"'ordered'); this spec's is {spec.strategy!r}.")
    idx, error = sorted_neighbors.build(spec.lx, spec.ly, spec.r_list, _in_box(spec, x),
                                        nbrs.capacity, alive)
    return Neighbors(idx=idx, reference=x, error=nbrs.error | error.astype(nbrs.error.dtype),
                     rebuilds=nbrs.rebuilds + 1, cell_capacity=None)


_OVERFLOW_BITS = 1 | 2  # jax-md's PEC.NEIGHBOR_LIST_OVERFLOW | PEC.CELL_LIST_OVERFLOW


def overflowed(nbrs: Neighbors):
    """True (a JAX bool) when the list or its cell list ran out of room: pairs were dropped."""
    code = nbrs.error.astype(jnp.int32)
    return (code & _OVERFLOW_BITS) != 0


def reallocate(spec: NeighborSpec, nbrs: Neighbors, x: Float[Array, "n 2"]) -> Neighbors:
    """A list at ``x`` with at least 1.5x the capacity of ``nbrs`` (after an overflow)."""
    bigger = allocate(spec, x, capacity_multiplier=1.5)
    if bigger.capacity < nbrs.capacity * 3 // 2:
        extra = nbrs.capacity * 3 // 2 - bigger.capacity
        if spec.format is not Format.DENSE:
            extra = -(-extra // x.shape[0])  # jax-md multiplies it by n for sparse lists
        bigger = allocate(spec, x, capacity_multiplier=1.5, extra_capacity=extra)
    return bigger


def run_reallocating(spec: NeighborSpec, run, x, nbrs: Neighbors, did_overflow, on_reallocate=None):
    """``run(nbrs)`` redone on a larger list until ``did_overflow(out)`` is False: the one
    overflow–reallocate loop (a full buffer silently drops pairs, so a run that overflowed is
    data loss and is redone from its start, jax-md's ``did_buffer_overflow`` pattern).

    Args:
        run: ``run(nbrs) -> out``, a computation from one start on the list ``nbrs``.
        x: the start's positions ``[n, 2]`` (a reallocated list is built there).
        nbrs: the list to try first.
        did_overflow: ``did_overflow(out) -> bool`` (host side).
        on_reallocate: called as ``on_reallocate(old, new)`` before each rerun (a log, a record).

    Returns:
        ``(out, nbrs)``: the result of the first run that did not overflow and its list.
    """
    while True:
        out = run(nbrs)
        if not did_overflow(out):
            return out, nbrs
        bigger = reallocate(spec, nbrs, x)
        if on_reallocate is not None:
            on_reallocate(nbrs, bigger)
        nbrs = bigger


def pair_mask(spec: NeighborSpec, nbrs: Neighbors):
    """Kwargs for ``jaxpic.forces.short_range.neighbor_*`` matching the list's format."""
    return {"dense": spec.format is Format.DENSE, "ordered": spec.format is Format.ORDERED}

