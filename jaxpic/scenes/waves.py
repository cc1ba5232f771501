"""Validation scenes on a uniform background: gas at rest, sound, fast magnetosonic and Alfvén waves.

All load particles on a quiet square lattice of ``ppc_side²`` particles per cell (or at random,
for the uniform gas), with ρ0 = ppc and p0 = ρ0 c_s²/γ, c_s = 1. The waves are standing waves
seeded by a velocity ``amplitude · sin(k x)`` with k = 2π m/nx; their ``theory["frequency"]`` is
the continuum ω (rad per unit time):

* sound: ω = c_s k;
* fast magnetosonic across a uniform B_z: ω = (c_s² + v_A²)^{1/2} k;
* Alfvén along a uniform B_x: the in-plane transverse wave. Walls at y = 0, ny force v_y = 0
  there, so it is seeded as sin(kx) sin(πy/ny); its exact frequency is the fast branch of the
  magnetosonic dispersion at (k, π/ny), which tends to v_A k as ny grows (``theory`` gives both).
  Under the incompressible θ-scheme (``scheme="incompressible"``) the seed is made divergence-free
  (the stream function cos(kx) sin(πy/ny)/k) and the frequency is v_A k exactly, for any k_y:
  the test of the scheme's Lorentz force and induction (eqs. 11, 16, 19).
"""

from __future__ import annotations

import math

import jax
import jax.numpy as jnp
import numpy as np

from ..grid import Grid
from ..schemes import Physics, Start
from ..stability import check_time_step
from ._scene import Scene, check_dtype, check_positive, scheme_knobs, scheme_settings, select_scheme


def lattice(grid: Grid, ppc_side: int):
    """Square lattice, ``ppc_side`` particles per cell along each axis: ``[nx ny ppc_side², 2]``."""
    if not (isinstance(ppc_side, int) and ppc_side >= 1):
        raise ValueError(f"ppc_side must be an integer >= 1; got {ppc_side!r}.")
    xs = (np.arange(grid.nx * ppc_side) + 0.5) / ppc_side
    ys = (np.arange(grid.ny * ppc_side) + 0.5) / ppc_side
    x, y = np.meshgrid(xs, ys, indexing="ij")
    return np.stack([x.reshape(-1), y.reshape(-1)], axis=1)


def _common(nx, ny, ppc_side, dt, gamma, nu, shape, dtype, field, forces, v_a=0.0, nu_order=1,
            force=False):
    dtype_ = check_dtype(dtype)
    cls = select_scheme("adiabatic", forces)
    check_positive(gamma=gamma)
    courant = check_time_step(dt, math.sqrt(1.0 + v_a**2), force=force)  # c_s = 1
    grid = Grid(nx, ny)
    rho0 = float(ppc_side**2)
    physics = Physics(grid=grid, shape=shape, field=field, dt=dt, g=0.0, nu=nu,
                      eos=(gamma, rho0 / gamma, rho0))
    config, params = cls.create(physics, dtype_, **scheme_knobs(cls, {"nu_order": nu_order}))
    return grid, config, params, dtype_, rho0, courant | {"force": force}


def uniform_gas(*, nx: int = 16, ny: int = 16, ppc_side: int = 3, load: str = "lattice",
                seed: int = 0, dt: float = 0.05, gamma: float = 5.0 / 3.0, nu: float = 0.0,
                nu_order: int = 1, shape: str = "cic", dtype: str = "float32",
                forces: str = "brunel", force: bool = False) -> Scene:
    """A uniform gas at rest (``load="lattice"``: exactly quiet; ``"random"``: Poisson noise).

    Args:
        nx, ny: grid cells in x (periodic) and y (walls at 0 and ny).
        ppc_side: particles per cell along each axis (ρ0 = ppc_side² particles per cell).
        load: ``"lattice"`` (exactly quiet) or ``"random"`` (uniform random positions).
        seed: random seed of the ``"random"`` load.
        dt: time step, Δ/c_s.
        gamma: adiabatic index of the gas.
        nu: ν of eq. 6 (relaxation toward the fluid velocity per step), in [0, 1].
        nu_order: order n of that relaxation, v ← v − ν (1 − P)^n v (1: eq. 6 as printed;
            ``jaxpic.schemes.kernels.relaxation``).
        shape: particle shape, ``"ngp"``, ``"cic"`` or ``"tsc"``.
        dtype: ``"float32"`` or ``"float64"`` (float64 switches on ``jax_enable_x64``).
        forces: ``"brunel"`` (the paper's scheme) or ``"energy"`` (every force −∂E/∂x_p,
            ``jaxpic.schemes.energy``).
        force: run past the Courant refusal (``jaxpic.stability``) with a loud warning.
    """
    grid, config, params, dtype_, rho0, limits = _common(nx, ny, ppc_side, dt, gamma, nu, shape,
                                                         dtype, "", forces, nu_order=nu_order,
                                                         force=force)
    if load == "lattice":
        x = lattice(grid, ppc_side)
    elif load == "random":
        n = nx * ny * ppc_side**2
        x = np.asarray(jax.random.uniform(jax.random.PRNGKey(seed), (n, 2), minval=0.0,
                                          maxval=1.0, dtype=jnp.float64 if dtype == "float64"
                                          else jnp.float32)) * np.array([grid.lx, grid.ly])
    else:
        raise ValueError(f"load must be 'lattice' or 'random'; got {load!r}.")
    state = config.init(Start(x=x, v=np.zeros_like(x), dtype=dtype_), params)
    settings = dict(nx=nx, ny=ny, ppc_side=ppc_side, load=load, seed=seed, dt=dt, gamma=gamma,
                    nu=nu, nu_order=nu_order, shape=config.shape.value, dtype=dtype, forces=forces,
                    n_particles=len(x), **limits)
    return Scene("uniform-gas", config, params, state, settings, {})


def _check_seed(amplitude, mode, nx):
    check_positive(amplitude=amplitude)
    if not (isinstance(mode, int) and 1 <= mode <= nx // 2):
        raise ValueError(f"mode must be an integer in [1, nx/2 = {nx // 2}]; got {mode!r}.")


def _wave(name, *, nx, ny, ppc_side, mode, amplitude, dt, gamma, nu, shape, dtype, field, v_a,
          forces, nu_order=1, force=False):
    _check_seed(amplitude, mode, nx)
    grid, config, params, dtype_, rho0, limits = _common(nx, ny, ppc_side, dt, gamma, nu, shape,
                                                         dtype, field, forces, v_a, nu_order, force)
    x = lattice(grid, ppc_side)
    k = 2.0 * math.pi * mode / grid.lx
    v = np.zeros_like(x)
    b0 = math.sqrt(4.0 * math.pi * rho0) * v_a  # v_A² = B²/4πρ
    if field == "xy":  # Alfvén: transverse velocity, B along x
        v[:, 1] = amplitude * np.sin(k * x[:, 0]) * np.sin(math.pi * x[:, 1] / grid.ly)
        b = np.zeros((2,) + grid.shape)
        b[0] = b0
    else:
        v[:, 0] = amplitude * np.sin(k * x[:, 0])
        b = None if field == "" else np.full((1,) + grid.shape, b0)
    flux = np.full(len(x), b0 / rho0) if field == "z" else None  # φ = B_z/ρ, frozen in
    state = config.init(Start(x=x, v=v, b=b, flux=flux, dtype=dtype_), params)
    c_s = math.sqrt(gamma * float(params.p0) / rho0)
    if field == "xy":
        ky = math.pi / grid.ly
        k2, c2, a2 = k**2 + ky**2, c_s**2, v_a**2
        fast2 = 0.5 * k2 * (c2 + a2) * (1 + math.sqrt(1 - 4 * k**2 * c2 * a2 / (k2 * (c2 + a2) ** 2)))
        theory = {"frequency": math.sqrt(fast2), "frequency_parallel": v_a * k}
    else:
        theory = {"frequency": math.sqrt(c_s**2 + v_a**2) * k}
    settings = dict(nx=nx, ny=ny, ppc_side=ppc_side, mode=mode, amplitude=amplitude, dt=dt,
                    gamma=gamma, nu=nu, nu_order=nu_order, shape=config.shape.value, dtype=dtype,
                    v_a=v_a, forces=forces, n_particles=len(x), **limits)
    return Scene(name, config, params, state, settings, theory, None, mode)


def sound_wave(*, nx: int = 32, ny: int = 4, ppc_side: int = 4, mode: int = 1,
               amplitude: float = 0.01, dt: float = 0.05, gamma: float = 5.0 / 3.0,
               nu: float = 0.0, nu_order: int = 1, shape: str = "cic", dtype: str = "float32",
               forces: str = "brunel", force: bool = False) -> Scene:
    """Standing sound wave v_x = A sin(kx): ω = c_s k.

    Args:
        nx, ny: grid cells in x (periodic) and y (walls at 0 and ny).
        ppc_side: particles per cell along each axis (ρ0 = ppc_side² particles per cell).
        mode: seeded mode m, k = 2π m / nx.
        amplitude: velocity amplitude of the seed, c_s.
        dt: time step, Δ/c_s.
        gamma: adiabatic index of the gas.
        nu: ν of eq. 6 (relaxation toward the fluid velocity per step), in [0, 1].
        nu_order: order n of that relaxation, v ← v − ν (1 − P)^n v (1: eq. 6 as printed;
            ``jaxpic.schemes.kernels.relaxation``).
        shape: particle shape, ``"ngp"``, ``"cic"`` or ``"tsc"``.
        dtype: ``"float32"`` or ``"float64"`` (float64 switches on ``jax_enable_x64``).
        forces: ``"brunel"`` (the paper's scheme) or ``"energy"`` (every force −∂E/∂x_p,
            ``jaxpic.schemes.energy``).
        force: run past the Courant refusal (``jaxpic.stability``) with a loud warning.
    """
    return _wave("sound-wave", nx=nx, ny=ny, ppc_side=ppc_side, mode=mode, amplitude=amplitude,
                 dt=dt, gamma=gamma, nu=nu, shape=shape, dtype=dtype, field="", v_a=0.0,
                 forces=forces, nu_order=nu_order, force=force)


def magnetosonic_wave(*, nx: int = 32, ny: int = 4, ppc_side: int = 4, mode: int = 1,
                      amplitude: float = 0.01, v_a: float = 1.0, dt: float = 0.05,
                      gamma: float = 5.0 / 3.0, nu: float = 0.0, nu_order: int = 1,
                      shape: str = "cic", dtype: str = "float32", forces: str = "brunel",
                      force: bool = False) -> Scene:
    """Fast magnetosonic wave across a uniform B_z (Alfvén speed ``v_a``): ω = (c_s² + v_A²)^{1/2} k.

    Args:
        nx, ny: grid cells in x (periodic) and y (walls at 0 and ny).
        ppc_side: particles per cell along each axis (ρ0 = ppc_side² particles per cell).
        mode: seeded mode m, k = 2π m / nx.
        amplitude: velocity amplitude of the seed, c_s.
        v_a: Alfvén speed of the uniform field, c_s.
        dt: time step, Δ/c_s.
        gamma: adiabatic index of the gas.
        nu: ν of eq. 6 (relaxation toward the fluid velocity per step), in [0, 1].
        nu_order: order n of that relaxation, v ← v − ν (1 − P)^n v (1: eq. 6 as printed;
            ``jaxpic.schemes.kernels.relaxation``).
        shape: particle shape, ``"ngp"``, ``"cic"`` or ``"tsc"``.
        dtype: ``"float32"`` or ``"float64"`` (float64 switches on ``jax_enable_x64``).
        forces: ``"brunel"`` (the paper's scheme) or ``"energy"`` (every force −∂E/∂x_p,
            ``jaxpic.schemes.energy``: each particle carries the flux B_z/ρ and B_z is
            deposited from it).
        force: run past the Courant refusal (``jaxpic.stability``) with a loud warning.
    """
    check_positive(v_a=v_a)
    return _wave("magnetosonic-wave", nx=nx, ny=ny, ppc_side=ppc_side, mode=mode,
                 amplitude=amplitude, dt=dt, gamma=gamma, nu=nu, shape=shape, dtype=dtype,
                 field="z", v_a=v_a, forces=forces, nu_order=nu_order, force=force)


def alfven_wave(*, nx: int = 32, ny: int = 64, ppc_side: int = 2, mode: int = 1,
                amplitude: float = 0.01, v_a: float = 2.0, dt: float = 0.05,
                gamma: float = 5.0 / 3.0, nu: float = 0.0, shape: str = "cic",
                dtype: str = "float32", scheme: str = "adiabatic", forces: str = "brunel",
                force: bool = False, **knobs) -> Scene:
    """In-plane Alfvén wave along a uniform B_x (see the module docstring for the walls).

    Args:
        nx, ny: grid cells in x (periodic) and y (walls at 0 and ny).
        ppc_side: particles per cell along each axis (ρ0 = ppc_side² particles per cell).
        mode: seeded mode m, k = 2π m / nx.
        amplitude: velocity amplitude of the seed, c_s.
        v_a: Alfvén speed of the uniform field, c_s.
        dt: time step, Δ/c_s.
        gamma: adiabatic index of the gas.
        nu: ν of eq. 6 (relaxation toward the fluid velocity per step), in [0, 1].
        shape: particle shape, ``"ngp"``, ``"cic"`` or ``"tsc"``.
        dtype: ``"float32"`` or ``"float64"`` (float64 switches on ``jax_enable_x64``).
        scheme: a registered scheme: ``"adiabatic"`` (paper steps 1–12) or ``"incompressible"``
            (the θ-scheme; its wave is exactly v_A k; ``gamma`` is then unused).
        forces: only ``"brunel"``: ``"energy"`` is refused, in-plane B is not frozen into the
            particles as a scalar flux and needs the paper's induction step (eqs. 5, 9).
        force: run past the Courant refusal (``jaxpic.stability``) with a loud warning.
        knobs: the chosen scheme's own knobs (``theta``, ``solver``, ``tol``, … of the
            incompressible scheme; ``nu_order`` of the adiabatic one).
    """
    check_positive(v_a=v_a)
    cls = select_scheme(scheme, forces)
    if not cls.COMPRESSIBLE:
        return _incompressible_alfven(cls, scheme, knobs, nx=nx, ny=ny, ppc_side=ppc_side, mode=mode,
                                      amplitude=amplitude, v_a=v_a, dt=dt, nu=nu, shape=shape,
                                      dtype=dtype, force=force)
    nu_order = scheme_knobs(cls, knobs).get("nu_order", 1)
    return _wave("alfven-wave", nx=nx, ny=ny, ppc_side=ppc_side, mode=mode, amplitude=amplitude,
                 dt=dt, gamma=gamma, nu=nu, shape=shape, dtype=dtype, field="xy", v_a=v_a,
                 forces=forces, nu_order=nu_order, force=force)


def _incompressible_alfven(cls, scheme, knobs, *, nx, ny, ppc_side, mode, amplitude, v_a, dt, nu,
                           shape, dtype, force):
    """The Alfvén wave under the θ-scheme: v = ∇×(ψ ẑ), ψ = (A/k) cos(kx) sin(πy/ny)."""
    _check_seed(amplitude, mode, nx)
    dtype_ = check_dtype(dtype)
    knobs = scheme_knobs(cls, knobs)
    grid = Grid(nx, ny)
    physics = Physics(grid=grid, shape=shape, field="xy", dt=dt, g=0.0, nu=nu)
    config, params = cls.create(physics, dtype_, **knobs)
    # the explicit induction (eqs. 16, 19) carries the Alfvén wave
    limits = check_time_step(dt, v_a, force=force) | {"force": force}
    rho0 = float(ppc_side**2)
    x = lattice(grid, ppc_side)
    k, ky = 2.0 * math.pi * mode / grid.lx, math.pi / grid.ly
    v = np.zeros_like(x)
    v[:, 0] = amplitude * (ky / k) * np.cos(k * x[:, 0]) * np.cos(ky * x[:, 1])  # ∂ψ/∂y
    v[:, 1] = amplitude * np.sin(k * x[:, 0]) * np.sin(ky * x[:, 1])  # −∂ψ/∂x
    b = np.zeros((2,) + grid.shape)
    b[0] = math.sqrt(4.0 * math.pi * rho0) * v_a  # v_A² = B²/4πρ
    state = config.init(Start(x=x, v=v, b=b, dtype=dtype_), params)
    theory = {"frequency": v_a * k, "frequency_parallel": v_a * k}
    settings = dict(nx=nx, ny=ny, ppc_side=ppc_side, mode=mode, amplitude=amplitude, dt=dt, nu=nu,
                    shape=config.shape.value, dtype=dtype, v_a=v_a,
                    **scheme_settings(cls, scheme, "brunel", knobs), n_particles=len(x), **limits)
    return Scene("alfven-wave", config, params, state, settings, theory, None, mode)
