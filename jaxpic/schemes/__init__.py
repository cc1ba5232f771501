"""The particle schemes: one interface (``AbstractScheme``), one file per scheme.

A scheme is an ``eqx.Module`` whose static fields are its compiled choices and whose methods are
``create`` (scheme and params from a scene's physics and the scheme's knobs), ``init`` (the state
at t = 0), ``step(state, params) -> state`` and ``energies`` (its own diagnostics); ``base.py``
documents the contract. The schemes registered here:

* ``"adiabatic"`` — ``Adiabatic``, the paper's Brunel scheme (``adiabatic.py``);
* ``"energy"`` — ``EnergyConserving``, every force −∂E/∂x_p (``energy.py``; ``forces=energy``);
* ``"incompressible"`` — ``Incompressible``, the θ-scheme (``incompressible.py``).

Kernels the particle schemes share live in ``kernels.py``; the fields, params and state of the
adiabatic family in ``particle.py``. A new scheme is one file and one ``@register("name")``.
"""

from __future__ import annotations

from .adiabatic import Adiabatic as Adiabatic
from .base import SCHEMES as SCHEMES
from .base import AbstractScheme as AbstractScheme
from .base import Physics as Physics
from .base import Start as Start
from .base import make_step as make_step
from .base import register as register
from .base import scheme_class as scheme_class
from .energy import EnergyConserving as EnergyConserving
from .energy import EnergyState as EnergyState
from .incompressible import Incompressible as Incompressible
from .incompressible import IncompressibleParams as IncompressibleParams
from .incompressible import IncompressibleState as IncompressibleState
from .particle import AbstractParticleScheme as AbstractParticleScheme
from .particle import AdiabaticParams as AdiabaticParams
from .particle import PICState as PICState
