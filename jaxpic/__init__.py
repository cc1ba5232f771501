"""jaxpic: a differentiable particle-in-cell simulator in JAX for fluid and MHD flow with
short-range forces, after Cable, Tajima & Umegaki (1992).

Everyday API::

    import jaxpic
    scene = jaxpic.scenes.rayleigh_taylor(mode=1)
    step = jaxpic.adiabatic(scene.config)          # pure step(state, params) -> state
    # the θ-scheme: rayleigh_taylor(scheme="incompressible"), jaxpic.incompressible(config)
    result = jaxpic.simulate(scene, 2000)          # chunked scan, progress bar, NaN guard

Domains imported on purpose: ``jaxpic.scenes``, ``jaxpic.theory``, ``jaxpic.io``,
``jaxpic.solvers``, ``jaxpic.sweep``, ``jaxpic.shard``, ``jaxpic.growth``, ``jaxpic.fit``,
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
from .schemes.adiabatic import AdiabaticConfig as AdiabaticConfig
from .schemes.adiabatic import AdiabaticParams as AdiabaticParams
from .schemes.adiabatic import PICState as PICState
from .schemes.adiabatic import adiabatic as adiabatic
from .schemes.incompressible import IncompressibleConfig as IncompressibleConfig
from .schemes.incompressible import IncompressibleParams as IncompressibleParams
from .schemes.incompressible import IncompressibleState as IncompressibleState
from .schemes.incompressible import incompressible as incompressible
from .simulate import NonFiniteError as NonFiniteError
from .simulate import simulate as simulate
from .simulate import trajectory as trajectory
