"""Fluid accelerations on the grid: the pressure of eq. 1 and the Lorentz force of eq. 2."""

from .lorentz import lorentz_acceleration as lorentz_acceleration
from .lorentz import magnetic_pressure as magnetic_pressure
from .pressure import adiabatic_pressure as adiabatic_pressure
from .pressure import pressure_acceleration as pressure_acceleration
