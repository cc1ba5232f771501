"""What every scene returns, and how a scene's physics becomes a scheme's state.

A scene function describes physics only: the particles it loads, the fields and the equilibrium
that hold them, the fluid labels, the linear theory. ``build`` hands that to the scheme the user
chose (``scheme=…``, ``forces=…`` and the scheme's own knobs, ``--set`` on the command line):
the scheme's ``create`` checks its knobs and makes its params, and its ``init`` makes the state.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import jax.numpy as jnp
import numpy as np

from ..schemes import SCHEMES, AbstractScheme, Physics, Start, scheme_class
from ..schemes.particle import check_nu as check_nu
from ..schemes.particle import check_positive as check_positive

DTYPES = {"float32": jnp.float32, "float64": jnp.float64}
FORCES = ("brunel", "energy")


@dataclasses.dataclass(frozen=True)
class Scene:
    """A ready-to-run initial condition.

    Attributes:
        name: the scene's name (``"rayleigh-taylor"``, ``"sound-wave"``, …).
        scheme: the scheme (an ``AbstractScheme``: its static choices, grid, shape, field
            components); ``config`` is the same object.
        params: its differentiable parameters (``AdiabaticParams``, ``IncompressibleParams``).
        state: the initial state (``PICState``, ``EnergyState``, ``IncompressibleState``).
        settings: every scene argument as used (for files and logs).
        theory: the scene's linear theory. Rayleigh–Taylor: ``growth_rate`` (the interface
            mode of the exact compressible theory, ``jaxpic.theory.diffuse_compressible``),
            ``growth_rate_other`` (the fastest other mode at the same k) and
            ``growth_rate_classical`` (sqrt(A g k)), per unit time, and ``caveats`` (a list of
            sentences) where the scene is outside the theory's assumptions
            (``jaxpic.stability.theory_caveats``). Waves: ``frequency`` (rad per
            unit time; the Alfvén wave adds ``frequency_parallel`` = v_A k).
        equilibrium: gridded row profiles of the initial equilibrium (``y``, ``density``,
            ``pressure``, ``bz``), or ``None``.
        mode: the seeded x-mode number m (k = 2π m / nx), or ``None``.
    """

    name: str
    scheme: AbstractScheme
    params: Any
    state: Any
    settings: dict
    theory: dict
    equilibrium: dict | None = None
    mode: int | None = None

    @property
    def config(self) -> AbstractScheme:
        """The scheme (its static configuration); the name the code has always used."""
        return self.scheme


def check_dtype(dtype: str):
    """The JAX dtype of a scene; ``"float64"`` switches on ``jax_enable_x64`` process-wide."""
    if dtype not in DTYPES:
        raise ValueError(f"dtype must be one of {', '.join(DTYPES)}; got {dtype!r}.")
    if dtype == "float64":
        import jax

        if not jax.config.read("jax_enable_x64"):
            jax.config.update("jax_enable_x64", True)
    return DTYPES[dtype]


def select_scheme(scheme: str = "adiabatic", forces: str = "brunel") -> type:
    """The scheme class a scene's ``scheme`` and ``forces`` name: ``forces="energy"`` is the
    adiabatic scheme's energy-conserving variant (``scheme="energy"``)."""
    if forces not in FORCES:
        raise ValueError(f"forces must be one of {', '.join(FORCES)}; got {forces!r}.")
    if scheme not in SCHEMES:
        raise ValueError(f"scheme must be one of {', '.join(SCHEMES)}; got {scheme!r}.")
    if forces == "energy":
        if scheme not in ("adiabatic", "energy"):
            raise ValueError(f"forces={forces!r} is a variant of the adiabatic scheme; the "
                             f"{scheme} scheme takes its forces its own way.")
        scheme = "energy"
    return scheme_class(scheme)


def scheme_knobs(cls: type, knobs: dict) -> dict:
    """The entries of ``knobs`` that ``cls`` takes. A knob it does not take must keep its default
    (another scheme's knob, set by mistake); unknown names are refused."""
    out = {}
    for name, value in knobs.items():
        if name in cls.KNOBS:
            out[name] = value
            continue
        owners = [n for n, c in SCHEMES.items() if name in c.KNOBS]
        if not owners:
            raise ValueError(f"unknown scheme knob {name!r}; the registered schemes take "
                             f"{', '.join(sorted(all_knobs()))}.")
        default = SCHEMES[owners[0]].KNOBS[name]
        if value != default:
            also = f" (also: {', '.join(owners[1:])})" if owners[1:] else ""
            raise ValueError(f"{name}={value!r} is a knob of the {owners[0]} scheme{also}; the "
                             f"{cls.NAME} scheme does not take it (leave it at {default!r}).")
    return out


def all_knobs() -> dict:
    """Every registered scheme's knobs with their defaults (the first scheme's default wins)."""
    out = {}
    for cls in SCHEMES.values():
        for name, default in cls.KNOBS.items():
            out.setdefault(name, default)
    return out


def knob_docs() -> dict:
    """Knob → its meaning, from the registered schemes' ``KNOB_DOCS``."""
    out = {}
    for cls in SCHEMES.values():
        for name, doc in getattr(cls, "KNOB_DOCS", {}).items():
            out.setdefault(name, f"{doc} ({cls.NAME} scheme)")
    return out


def build(cls: type, physics: Physics, start: Start, knobs: dict):
    """``(scheme, params, state)``: ``cls.create`` on the scene's physics and the knobs it takes,
    then ``scheme.init`` on its start."""
    scheme, params = cls.create(physics, start.dtype, **scheme_knobs(cls, knobs))
    return scheme, params, scheme.init(start, params)


def scheme_settings(cls: type, scheme_name: str, forces: str, knobs: dict) -> dict:
    """The scheme entries of a scene's ``settings``: its name, ``forces``, and the knobs it took
    (with defaults filled in), so that a file rebuilds the same scheme."""
    taken = {**cls.KNOBS, **scheme_knobs(cls, knobs)}
    return {"scheme": scheme_name, "forces": forces, **taken}


def finish(scene: Scene, start: Start) -> Scene:
    """``scene`` with what its scheme's start reported (``start_report``) merged in."""
    report = scene.scheme.start_report(scene.state, start, scene.params)
    if not report:
        return scene
    equilibrium = None if scene.equilibrium is None else {**scene.equilibrium,
                                                          **report.get("equilibrium", {})}
    return dataclasses.replace(scene, equilibrium=equilibrium,
                               settings={**scene.settings, **report.get("settings", {})})


def host(x) -> np.ndarray:
    return np.asarray(x, np.float64)
