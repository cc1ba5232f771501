"""jaxpic: a differentiable particle-in-cell simulator in JAX for fluid and MHD flow with
short-range forces, after Cable, Tajima & Umegaki (1992).

Everyday API::

    import jaxpic
    scene = jaxpic.scenes.rayleigh_taylor(mode=1)  # physics, turned into a state by its scheme
    scene.scheme                                   # jaxpic.Adiabatic(grid=…, shape=…, field="z")
    step = scene.scheme.step                       # pure step(state, params) -> state
    # other schemes: rayleigh_taylor(scheme="incompressible") or (forces="energy")
    result = jaxpic.simulate(scene, 2000)          # chunked scan, progress bar, NaN guard
    # a scene past a measured limit raises jaxpic.LimitError (a ValueError); force=True runs it

A scheme is an ``eqx.Module`` subclassing ``jaxpic.AbstractScheme`` (``jaxpic.schemes``); a new
one registers itself with ``@jaxpic.register("name")`` and every particle scene takes it by
``scheme="name"`` (``--set scheme=name``).

Domains imported on purpose: ``jaxpic.scenes``, ``jaxpic.theory``, ``jaxpic.io``,
``jaxpic.schemes``, ``jaxpic.solvers``, ``jaxpic.sweep``, ``jaxpic.shard``, ``jaxpic.growth``, ``jaxpic.fit``,
``jaxpic.surface_tension``.
"""

__version__ = "0.1.0"

from . import diagnostics as diagnostics
from . import io as io
from . import scenes as scenes
from .grid import Grid as Grid
from .interp import Shape as Shape
from .interp import deposit as deposit
from .interp import gather as gather
from .interp import stencil as stencil
from .record import Result as Result
from .schemes import SCHEMES as SCHEMES
from .schemes import AbstractParticleScheme as AbstractParticleScheme
from .schemes import AbstractScheme as AbstractScheme
from .schemes import Adiabatic as Adiabatic
from .schemes import AdiabaticParams as AdiabaticParams
from .schemes import EnergyConserving as EnergyConserving
from .schemes import EnergyState as EnergyState
from .schemes import Incompressible as Incompressible
from .schemes import IncompressibleParams as IncompressibleParams
from .schemes import IncompressibleState as IncompressibleState
from .schemes import PICState as PICState
from .schemes import make_step as make_step
from .schemes import register as register
from .simulate import NonFiniteError as NonFiniteError
from .simulate import simulate as simulate
from .simulate import trajectory as trajectory
from .stability import LimitError as LimitError
