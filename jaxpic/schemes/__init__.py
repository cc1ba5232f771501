"""The particle schemes. Each has a ``*Config`` (static), a ``*Params`` (differentiable) and a
factory ``scheme(config) -> step(state, params) -> state``.

``make_step(config)`` picks the factory from the type of the configuration, so ``simulate``,
the CLI and the file contract serve every scheme alike. A new scheme registers itself here with
one line in ``_FACTORIES``.
"""

from __future__ import annotations

from .adiabatic import AdiabaticConfig, adiabatic
from .incompressible import IncompressibleConfig, incompressible

_FACTORIES = {AdiabaticConfig: adiabatic, IncompressibleConfig: incompressible}


def make_step(config):
    """The pure ``step(state, params) -> state`` of the scheme that ``config`` configures."""
    try:
        factory = _FACTORIES[type(config)]
    except KeyError:
        names = ", ".join(c.__name__ for c in _FACTORIES)
        raise ValueError(f"no scheme is registered for a {type(config).__name__}; known: {names}.") from None
    return factory(config)
