"""The Rayleigh–Taylor scene under the incompressible θ-scheme (``scheme="incompressible"``).

The same particles and seed as the adiabatic scene (the paper's row loader, eqs. 24–25), but
no equation of state and no B_z: with in-plane incompressible flow B_z is carried unchanged by
each fluid element, so its pressure is just part of the pressure the projection finds, and the
heavy fluid is held up by that pressure alone. The reference is therefore the diffuse
*incompressible* theory of the scene's profile (``jaxpic.theory.diffuse_incompressible``,
0.0477 for the paper's m = 1), and ``pm_top``, ``gamma`` are not used. ``g < 0`` (gravity along
+y) is allowed here: the same profile is then stably stratified and the seeded mode is an
interfacial gravity wave at ``jaxpic.theory.interfacial_wave_frequency``.
"""

from __future__ import annotations

import math

import jax.numpy as jnp
import numpy as np

from .. import solvers, theory
from ..interp import Shape
from ..schemes.incompressible import GRID_VELOCITIES, IncompressibleConfig, IncompressibleParams, initial_state
from ..stability import check_incompressible_time_step
from ._scene import DTYPES, Scene, check_nu, check_positive


def check_knobs(*, theta, solver, tol, max_iter=200, omega=1.9, grid_velocity="deposited", nu=0.0):
    """Refuse bad values of the θ-scheme's knobs, naming the knob and what it allows."""
    if not 0.5 <= theta <= 1.0:
        raise ValueError(f"theta must lie in [0.5, 1] (0.5 is the paper's time-centred choice; "
                         f"< 0.5 is unstable); got {theta!r}.")
    if solver not in solvers.SOLVERS:
        raise ValueError(f"solver must be one of {', '.join(solvers.SOLVERS)}; got {solver!r}.")
    if not (isinstance(tol, float) and 0 < tol < 1):
        raise ValueError(f"tol (max |div U| after the projection) must lie in (0, 1); got {tol!r}.")
    if not (isinstance(max_iter, int) and max_iter >= 1):
        raise ValueError(f"max_iter must be an integer >= 1; got {max_iter!r}.")
    if not 0 < omega < 2:
        raise ValueError(f"omega (SOR over-relaxation) must lie in (0, 2); got {omega!r}.")
    if grid_velocity not in GRID_VELOCITIES:
        raise ValueError(f"grid_velocity must be one of {', '.join(GRID_VELOCITIES)}; got {grid_velocity!r}.")
    check_nu(nu)


def incompressible_scene(grid, x, v, dtype, *, rho1, rho2, y_int, y_size, g, dt, nu, mode, amplitude,
                         shape, n_row, theta, solver, tol, max_iter, omega, grid_velocity) -> Scene:
    """The incompressible RT scene from the loaded particles ``x`` and seeded velocities ``v``."""
    tol = float(tol)
    check_knobs(theta=theta, solver=solver, tol=tol, max_iter=max_iter, omega=omega,
                grid_velocity=grid_velocity, nu=nu)
    if not (np.isfinite(g) and g != 0):
        raise ValueError(f"g must be a finite non-zero number (< 0: gravity along +y); got {g!r}.")
    check_positive(dt=dt)
    profile = theory.TanhProfile(rho1, rho2, y_int, y_size)
    check_incompressible_time_step(dt, theory.short_wave_limit(abs(g), profile, grid.ly),
                                   float(jnp.max(jnp.abs(v))))
    config = IncompressibleConfig(grid=grid, shape=Shape.parse(shape), relax=nu != 0, solver=solver,
                                  tol=tol, max_iter=max_iter, grid_velocity=grid_velocity)
    a = lambda val: jnp.asarray(val, DTYPES[dtype])  # noqa: E731
    params = IncompressibleParams(dt=a(dt), g=a(g), theta=a(theta), nu=a(nu), omega=a(omega))
    state = initial_state(config, x, v)

    k = 2.0 * math.pi * mode / grid.lx
    linear = {"growth_rate_classical": theory.sharp(k, abs(g), rho1, rho2)}
    if g > 0:
        linear["growth_rate"] = theory.diffuse_incompressible(k, g, profile, grid.ly)
    else:
        linear["frequency"] = theory.interfacial_wave_frequency(k, -g, profile, grid.ly, reversed_gravity=True)
    y = np.arange(grid.ny + 1, dtype=float)
    equilibrium = {"y": y, "density": profile.rho(y)}
    settings = dict(nx=grid.nx, ny=grid.ny, rho1=rho1, rho2=rho2, y_int=y_int, y_size=y_size, g=g,
                    dt=dt, nu=nu, mode=mode, amplitude=amplitude, shape=config.shape.value, dtype=dtype,
                    n_row=n_row, n_particles=int(x.shape[0]), scheme="incompressible", theta=theta,
                    solver=solver, tol=tol, max_iter=max_iter, omega=omega, grid_velocity=grid_velocity)
    return Scene("rayleigh-taylor", config, params, state, settings, linear, equilibrium, mode)
