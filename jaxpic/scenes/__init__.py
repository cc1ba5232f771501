"""Initial conditions. Each scene is a function of keyword arguments returning a ``Scene``.

A scene describes physics only (particles, fields, equilibrium, labels, theory); the scheme the
user picks (``scheme=…``, ``forces=…``) turns it into a state (``_scene.build``). ``SCENES`` maps
the command-line names to the functions; every keyword of a scene function is a parameter the
command line reaches with ``--set NAME=VALUE``, and a scene that takes ``**knobs`` also takes
every registered scheme's knobs (``scene_parameters``).
"""

import inspect
import re

from ._scene import Scene as Scene
from ._scene import all_knobs, knob_docs
from ._short_range import ShortRangeSetup as ShortRangeSetup
from .condensed import crystal as crystal
from .condensed import liquid_drop as liquid_drop
from .rayleigh_taylor import rayleigh_taylor as rayleigh_taylor
from .surface_tension import capillary_wave as capillary_wave
from .surface_tension import laplace_drop as laplace_drop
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
    "capillary-wave": capillary_wave,
    "laplace-drop": laplace_drop,
    "crystal": crystal,
    "liquid-drop": liquid_drop,
}


def scene_parameters(fn) -> dict:
    """Keyword name → default of a scene function; a scene that takes ``**knobs`` adds every
    registered scheme's knobs (``jaxpic.schemes.SCHEMES``), so a new scheme's knobs reach the
    command line with no change here."""
    params = inspect.signature(fn).parameters
    out = {n: p.default for n, p in params.items() if p.kind is inspect.Parameter.KEYWORD_ONLY}
    if any(p.kind is inspect.Parameter.VAR_KEYWORD for p in params.values()):
        out |= {k: v for k, v in all_knobs().items() if k not in out}
    return out


def describe_parameters(fn) -> dict:
    """Keyword name → its meaning and unit, read from the ``Args:`` section of the docstring.

    An entry may name several keywords (``nx, ny: grid cells …``); continuation lines are
    joined. Keywords the docstring does not describe are absent.
    """
    doc = inspect.getdoc(fn) or ""
    knobs = knob_docs() if any(p.kind is inspect.Parameter.VAR_KEYWORD
                               for p in inspect.signature(fn).parameters.values()) else {}
    m = re.search(r"^Args:\n(.*?)(?:\n\S|\Z)", doc, flags=re.S | re.M)
    if not m:
        return dict(knobs)
    out, names = dict(knobs), []
    for line in m.group(1).splitlines():
        entry = re.match(r"^ {4}([a-z_0-9, ]+):\s*(.*)$", line)
        if entry:
            names = [n.strip() for n in entry.group(1).split(",")]
            for n in names:
                out[n] = entry.group(2).strip()
        elif line.strip() and names:
            for n in names:
                out[n] += " " + line.strip()
    return out
