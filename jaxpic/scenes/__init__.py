"""Initial conditions. Each scene is a function of keyword arguments returning a ``Scene``.

``SCENES`` maps the command-line names to the functions; every keyword of a scene function is a
parameter the command line reaches with ``--set NAME=VALUE``.
"""

from ._scene import Scene as Scene
from .condensed import crystal as crystal
from .condensed import liquid_drop as liquid_drop
from .rayleigh_taylor import rayleigh_taylor as rayleigh_taylor
from .waves import alfven_wave as alfven_wave
from .waves import magnetosonic_wave as magnetosonic_wave
from .waves import sound_wave as sound_wave
from .waves import uniform_gas as uniform_gas

SCENES = {
    "rayleigh-taylor": rayleigh_taylor,
    "uniform-gas": uniform_gas,
    "sound-wave": sound_wave,
    "magnetosonic-wave": magnetosonic_wave,
    "alfven-wave": alfven_wave,
    "crystal": crystal,
    "liquid-drop": liquid_drop,
}
