"""The scheme interface: one abstract ``eqx.Module`` that every particle scheme subclasses.

A scheme is the static half of a run (diffrax's ``AbstractSolver`` plays the same part): its
fields are the Python-level choices that change the compiled step (grid, shape, which field
components, solver, …; all ``static``), and its methods are pure functions of a state and a
params pytree:

* ``create(setup, dtype, **knobs) -> (scheme, params)``: the scheme and its differentiable
  params for a scene's physics (``jaxpic.schemes.Physics``) and the scheme's own knobs, each
  knob checked with an error that names it (``KNOBS`` lists them with their defaults);
* ``init(start, params) -> state``: the state at t = 0 from a scene's particles and fields
  (``jaxpic.schemes.Start``);
* ``step(state, params) -> state``: one time step, pure and jit-able;
* ``energies(params, state) -> dict``: the scheme's own energy terms, named ``*_energy`` (and
  any other scalar it reports); ``jaxpic.diagnostics.diagnose`` adds what every scheme shares;
* ``QUANTITIES``: the readable name of each floating-point state field (the NaN guard's
  message).

Subclasses are final: ``Adiabatic`` (the paper's Brunel scheme), ``EnergyConserving`` and
``Incompressible``, one file each. A new scheme is one file that subclasses
``AbstractScheme`` (or ``AbstractParticleScheme``, which supplies ``create``, ``init`` and
``energies`` for a scheme on the adiabatic scheme's state) and registers itself by name with
``register``; ``--set scheme=NAME`` then reaches it from every scene that loads particles
(``tests/test_extending.py`` is the worked example, ``docs/extending.md`` walks through it).
"""

from __future__ import annotations

import abc
import dataclasses
from typing import Any, ClassVar

import equinox as eqx

SCHEMES: dict[str, type] = {}


def register(name: str):
    """Class decorator: make a scheme reachable by ``name`` (``--set scheme=NAME``)."""

    def add(cls):
        if not (isinstance(cls, type) and issubclass(cls, AbstractScheme)):
            raise TypeError(f"register({name!r}) takes an AbstractScheme subclass; got {cls!r}.")
        SCHEMES[name] = cls
        cls.NAME = name
        return cls

    return add


def scheme_class(name: str) -> type:
    """The scheme registered as ``name``; a ``ValueError`` lists the known names."""
    try:
        return SCHEMES[name]
    except KeyError:
        raise ValueError(f"scheme must be one of {', '.join(SCHEMES)}; got {name!r}.") from None


class AbstractScheme(eqx.Module):
    """A particle scheme: static choices as fields, ``init``/``step``/``energies`` as methods.

    Class attributes a subclass sets:
        NAME: its registered name (set by ``register``).
        KNOBS: ``{knob: default}`` of the scene keywords it takes beyond the physics (e.g.
            ``theta``); a scene passes them to ``create``. KNOB_DOCS: ``{knob: meaning}``
            (``--help-set`` prints it).
        QUANTITIES: ``{state field: readable name}`` for the NaN guard.
        COMPRESSIBLE: the scheme has an equation of state (a scene then builds the
            magnetohydrostatic B_z that holds a stratified fluid up, and the compressible
            linear theory); ``False``: the pressure is the projection's (no B_z balance).
    """

    NAME: ClassVar[str] = ""
    KNOBS: ClassVar[dict[str, Any]] = {}
    KNOB_DOCS: ClassVar[dict[str, str]] = {}
    QUANTITIES: ClassVar[dict[str, str]] = {"x": "particle positions", "v": "particle velocities",
                                            "b": "magnetic field"}
    COMPRESSIBLE: ClassVar[bool] = True

    @classmethod
    @abc.abstractmethod
    def create(cls, setup, dtype, **knobs):
        """``(scheme, params)`` for a scene's ``Physics`` ``setup`` and this scheme's knobs."""

    @abc.abstractmethod
    def init(self, start, params):
        """The state at t = 0 from a scene's ``Start`` (particles, fields, labels)."""

    @abc.abstractmethod
    def step(self, state, params):
        """One step ``state -> state`` (pure; jit-, vmap- and grad-able)."""

    @abc.abstractmethod
    def energies(self, params, state) -> dict:
        """The scheme's own scalar diagnostics at ``state``: ``kinetic_energy`` and every other
        ``*_energy`` term of its books (summed into ``total_energy``), and any extra scalars."""

    @property
    def has_short_range(self) -> bool:
        """The state carries a neighbour list (a pair force acts); ``False`` unless a scheme says."""
        return False

    def describe(self) -> dict:
        """Extra entries of the file's ``config`` attribute (beyond the fields)."""
        return {"scheme": self.NAME}

    def start_report(self, state, start, params) -> dict:
        """What the start left behind, for the scene's record: ``{"equilibrium": {...},
        "settings": {...}}`` entries that replace the scene's (default: nothing)."""
        return {}


def make_step(scheme):
    """The pure ``step(state, params) -> state`` of ``scheme`` (its bound ``step``)."""
    if not isinstance(scheme, AbstractScheme):
        raise ValueError(f"make_step takes a scheme (an AbstractScheme); got a {type(scheme).__name__}.")
    return scheme.step


@dataclasses.dataclass(frozen=True)
class Physics:
    """What a scene says about its physics, for a scheme's ``create`` (host values, no arrays).

    Args:
        grid: the grid.
        shape: particle shape (``"ngp"``, ``"cic"``, ``"tsc"`` or a ``Shape``).
        field: the B components the scene stores (``""``, ``"z"``, ``"xy"``, ``"xyz"``).
        dt: time step, Δ/c_s.
        g: gravity along −y, c_s²/Δ.
        nu: ν, relaxation toward the fluid velocity per step (eq. 6), in [0, 1].
        eos: ``(gamma, p0, rho0)`` of the adiabatic law p = p0 (ρ/ρ0)^γ, or ``None`` (a scene
            that needs no equation of state).
        csf: ``(CSFConfig, sigma, epsilon, jump)`` of CSF surface tension, or ``None``.
        pairs: the short-range force (``jaxpic.scenes.ShortRangeSetup``), or ``None``.
        grid_forces: pressure, Lorentz force and gravity act (``False``: pure pair dynamics).
    """

    grid: Any
    shape: Any
    field: str
    dt: float
    g: float
    nu: float = 0.0
    eos: tuple | None = None
    csf: tuple | None = None
    pairs: Any = None
    grid_forces: bool = True


@dataclasses.dataclass(frozen=True)
class Start:
    """A scene's particles and fields at t = 0, for a scheme's ``init``.

    Args:
        x: positions ``[n, 2]``, cells.
        v: velocities ``[n, 2]``, c_s; or ``None`` with ``v_nodes``.
        v_nodes: a node velocity field ``[2, nx, ny + 1]`` (host array), gathered to wherever the
            scheme's start puts the particles (an energy-relaxed start moves them first).
        b: the magnetic field on the nodes ``[len(field), nx, ny + 1]``, or ``None``.
        species: each particle's fluid label ``[n]`` (two-fluid pair law), or ``None``.
        flux: per-particle frozen-in flux B_z/ρ ``[n]`` where the scene knows it, or ``None``.
        stratified: for a stratified B_z-held scene, host data of its balance: ``x0`` (the
            loaded positions, float64), ``rho`` (their deposited density), ``c_max`` (the
            fastest wave), ``rho0``, ``gamma``; ``None`` elsewhere.
        dtype: the JAX dtype of the state.
    """

    x: Any
    v: Any = None
    v_nodes: Any = None
    b: Any = None
    species: Any = None
    flux: Any = None
    stratified: dict | None = None
    dtype: Any = None
