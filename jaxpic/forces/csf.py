"""Continuum-surface-force (CSF) surface tension, paper eqs. 21–22 after Brackbill, Kothe & Zemach.

A sharp interface feels F_T = σ κ n̂ δ(x − x_s) (eq. 21). BKZ (J. Comput. Phys. 100, 335, 1992)
spread it over the few cells where the colour function changes; with the density as the colour,

    F = σ κ ∇ρ / [ρ],     κ = −∇·n̂,     n̂ = ∇ρ / |∇ρ|,     applied where |∇ρ| ≥ ε,

a force per unit volume; the acceleration is F/ρ. ∫ ∇ρ/[ρ] dn = 1 across the interface, so the
force integrates to the Laplace jump σκ, and F points into the fluid from which the interface
looks concave (a heavy drop: κ = 1/R > 0, F inward). [ρ] is the size of the density jump
(> 0, whichever fluid is on top: with a signed jump the force would push the interface outward).

The paper prints the surface term of eq. 22 as −σ n̂·∇n̂. That cannot be meant: the normals of
circles and of planes are straight lines, along which n̂ does not change, so n̂·∇n̂ = 0 for
exactly the shapes a Laplace drop and a capillary wave have. Eq. 23 itself writes the
acceleration as −σ R ∇·R̂ / ([ρ]⟨ρ⟩) with R = ∇ρ, R̂ = n̂: that is −σ n̂ (∇·n̂) |∇ρ|/[ρ] up to the
density factor, i.e. BKZ's form above. So we implement BKZ's F = σκ∇ρ/[ρ] and read eq. 22 as
a misprint of −σ n̂ (∇·n̂) |∇ρ|/[ρ]. (Eq. 23's 1/⟨ρ⟩ in place of 1/ρ is BKZ's "density-scaled"
variant; it has the same Laplace jump but a different linear theory, and is not implemented.)

Discretisation on the node grid (``jaxpic.grid``):

* n̂ at the cell centres (i+½, j+½) from the four surrounding nodes (BKZ's compact stencil, with
  centres and vertices swapped): ∂_x ρ = ½ (Δ_x ρ at row j + Δ_x ρ at row j+1), likewise ∂_y;
* κ at the nodes, −∇·n̂ from the four surrounding centres; beyond a wall the centre row is the
  mirror image (n_x even, n_y odd), so a wall is a symmetry line of the interface;
* ∇ρ in F by the same central difference (``ddx``, ``ddy``) the pressure gradient uses: then a
  pressure that jumps like σκ ρ/[ρ] balances F exactly on the grid (Francois et al., J. Comput.
  Phys. 213, 141, 2006: "balanced force"), which keeps parasitic currents to the curvature error.
* optional smoothing of the deposited density by ``smoothing`` passes of the 1-2-1 filter in x
  and y (even parity at the walls) before n̂ and κ, as BKZ smooth the colour function. The
  force's ∇ρ/[ρ] uses the unsmoothed density, so the jump σκ is not spread further.
* the implicit inner iteration of eq. 23 lives in the incompressible scheme
  (``jaxpic.schemes.incompressible.implicit_csf_velocity``).

The threshold ε is in units of the jump per cell: the force acts where |∇ρ| ≥ ε |[ρ]|/Δ.
Cutting the tails of a tanh interface of thickness w (ρ ∝ tanh(y/w)) loses a fraction ≈ w ε of
∫ ∇ρ/[ρ] dn (1 − tanh a ≈ sech²a/2 where sech²a = 2 w ε), so the Laplace jump is low by that
much: the default ε = 5e-3 costs 1 % at w = 2. The mask is taken on the density after
``mask_smoothing`` (4) passes of the filter, so that particle noise in the bulk (|∇ρ| of a few
per cent of ρ per cell) stays below it: CSF acting on that noise is a negative pressure on every
density ripple, and measured, it drove the bulk of a capillary-wave run unstable with an
unsmoothed mask. Where ∇ρ = 0 exactly (a quiet lattice) n̂ is set to 0. The force has zero
derivative with respect to ε almost everywhere (a mask).

Smoothing trades noise for bias: s passes of the 1-2-1 filter multiply the curvature of an
interface mode k by cos^{2s}(kΔ/2) (0.86 for k = 0.39 at s = 4), while on the particles'
deposited density fewer passes leave κ noise-dominated (rms of κr − 1 on a drop's rim 1.1–1.9
at s = 1, 0.13–0.25 at s = 4; ``benchmarks/surface_tension.py``). ``compensate`` adds one
pass of (−s/4, 1 + s/2, −s/4) in x after the s passes (the compensated binomial filter of PIC
codes, e.g. Birdsall & Langdon, Plasma Physics via Computer Simulation, app. C): its response
1 + s sin²(kΔ/2) cancels the k² term of cos^{2s}(kΔ/2), so a mode k along x keeps its
curvature to O(k⁴) (0.9991 for k = 0.196 at s = 4, against 0.962), while the product still falls
monotonically to 0 at the grid scale. It is applied along x only, the direction of the flat
RT / capillary interface: smoothing across a flat interface (in y) does not change its
linearised κ, so y needs no compensation, and sharpening across it (the same pass in y too, at
s = 4, 8 or 10) was measured to drive the capillary wave's bulk unstable. For a drop, whose rim
runs every way, it is anisotropic and not offered by that scene.
"""

from __future__ import annotations

import math

import equinox as eqx
import jax.numpy as jnp
from jaxtyping import Array, Float

from ..grid import EVEN, ODD, ddx, ddy, pad_y
from .pressure import inverse_density

ITERATIONS = ("explicit", "implicit")
DEFAULT_EPSILON = 5e-3


class CSFConfig(eqx.Module):
    """Static choices of the CSF force (changing one recompiles).

    Args:
        smoothing: passes of the 1-2-1 filter on the density before n̂ and κ (>= 0).
        iteration: ``"explicit"`` (the force of the current density) or ``"implicit"`` (the
            paper's inner iteration of eq. 23, incompressible scheme only).
        mask_smoothing: passes on the density whose gradient the ε mask reads.
        compensate: follow the ``smoothing`` passes by the compensating pass in x (module doc).
    """

    smoothing: int = eqx.field(static=True, default=0)
    iteration: str = eqx.field(static=True, default="explicit")
    mask_smoothing: int = eqx.field(static=True, default=4)
    compensate: bool = eqx.field(static=True, default=False)

    def __check_init__(self):
        for name in ("smoothing", "mask_smoothing"):
            n = getattr(self, name)
            if not (isinstance(n, int) and 0 <= n <= 16):
                raise ValueError(f"csf {name} must be an integer in [0, 16]; got {n!r}.")
        if self.iteration not in ITERATIONS:
            raise ValueError(f"csf_iteration must be one of {ITERATIONS}; got {self.iteration!r}.")


class CSFParams(eqx.Module):
    """Differentiable parameters of the CSF force (scalars).

    Args:
        sigma: surface tension σ, (particles/cell) c_s² Δ (a force per unit length).
        epsilon: threshold ε of eq. 22 in units of the density jump per cell (see module doc).
        jump: the density jump [ρ] across the interface, particles per cell (> 0).
    """

    sigma: Float[Array, ""]
    epsilon: Float[Array, ""]
    jump: Float[Array, ""]


def _three_point(rho, side: float, centre: float):
    """One pass of (side, centre, side) in x (periodic), then in y (even mirror at the walls)."""
    rho = side * (jnp.roll(rho, 1, axis=0) + jnp.roll(rho, -1, axis=0)) + centre * rho
    g = pad_y(rho, EVEN)
    return side * (g[:, :-2] + g[:, 2:]) + centre * g[:, 1:-1]


def smooth(rho: Float[Array, "nx ny1"], passes: int,
           compensate: bool = False) -> Float[Array, "nx ny1"]:
    """``passes`` of the 1-2-1 filter in x (periodic) and y (even mirror at the walls); with
    ``compensate`` (and passes > 0), then one pass of (−s/4, 1 + s/2, −s/4) in x, s = ``passes``."""
    for _ in range(passes):
        rho = _three_point(rho, 0.25, 0.5)
    if compensate and passes:
        c = 0.25 * passes
        rho = (1.0 + 2.0 * c) * rho - c * (jnp.roll(rho, 1, axis=0) + jnp.roll(rho, -1, axis=0))
    return rho


def reach(config: CSFConfig) -> int:
    """Columns each side of a node that its CSF force reads of ρ: the filter's passes (and the
    compensating one) then one for n̂ and κ, or the mask's passes then its ∂_x."""
    kappa = config.smoothing + (1 if config.compensate and config.smoothing else 0) + 1
    return max(kappa, config.mask_smoothing + 1)


def _safe_unit(gx, gy):
    """(gx, gy)/|g|, and 0 where g = 0; grad-safe."""
    n2 = gx * gx + gy * gy
    inv = jnp.where(n2 > 0, 1.0 / jnp.sqrt(jnp.where(n2 > 0, n2, 1.0)), 0.0)
    return gx * inv, gy * inv


def cell_normals(rho: Float[Array, "nx ny1"]):
    """n̂ = ∇ρ/|∇ρ| at the cell centres (i+½, j+½): two ``[nx, ny]`` arrays (0 where ∇ρ = 0)."""
    dx = jnp.roll(rho, -1, axis=0) - rho          # ρ_{i+1,j} − ρ_{i,j}, [nx, ny+1]
    dy = rho[:, 1:] - rho[:, :-1]                 # ρ_{i,j+1} − ρ_{i,j}, [nx, ny]
    gx = 0.5 * (dx[:, :-1] + dx[:, 1:])
    gy = 0.5 * (dy + jnp.roll(dy, -1, axis=0))
    return _safe_unit(gx, gy)


def curvature(rho: Float[Array, "nx ny1"], smoothing: int = 0,
              compensate: bool = False) -> Float[Array, "nx ny1"]:
    """κ = −∇·n̂ on the nodes (1/Δ); a heavy drop of radius R has κ ≈ 1/R on its rim.

    Args:
        rho: deposited density ``[nx, ny + 1]``.
        smoothing: 1-2-1 passes applied to ``rho`` first.
        compensate: then the compensating pass (``smooth``).
    """
    return _curvature(smooth(rho, smoothing, compensate))


def _curvature(rho):
    nx_c, ny_c = cell_normals(rho)
    nx_c = _pad_centres(nx_c, EVEN)  # ghost centre rows y = −½ and ny + ½: [nx, ny + 2]
    ny_c = _pad_centres(ny_c, ODD)
    # centre (i+½, j+½) is row i, column j+1 of the padded arrays; node (i, j) sees rows
    # i−1, i and columns j, j+1.
    ax = nx_c - jnp.roll(nx_c, 1, axis=0)         # n_x(i+½) − n_x(i−½) at each centre row
    div_x = 0.5 * (ax[:, :-1] + ax[:, 1:])
    ay = ny_c[:, 1:] - ny_c[:, :-1]               # n_y(j+½) − n_y(j−½), [nx, ny + 1]
    div_y = 0.5 * (ay + jnp.roll(ay, 1, axis=0))
    return -(div_x + div_y)


def _pad_centres(c, parity):
    """Centre rows ``[nx, ny]`` with one mirrored ghost row each side: ``[nx, ny + 2]``."""
    return jnp.concatenate([parity * c[:, :1], c, parity * c[:, -1:]], axis=1)


def csf_force(config: CSFConfig, params: CSFParams, rho: Float[Array, "nx ny1"]):
    """F = σ κ ∇ρ/[ρ] where |∇ρ| ≥ ε|[ρ]|/Δ (eq. 22, BKZ form): ``[2, nx, ny + 1]`` force per
    unit volume, x even and y odd at the walls."""
    kappa = curvature(rho, config.smoothing, config.compensate)
    rho_m = smooth(rho, config.mask_smoothing)
    sx, sy = ddx(rho_m), ddy(rho_m, EVEN)  # the mask sees a smoothed density: less noise
    on = sx * sx + sy * sy >= (params.epsilon * params.jump) ** 2
    gx, gy = ddx(rho), ddy(rho, EVEN)
    scale = jnp.where(on, params.sigma * kappa / params.jump, 0.0)
    return jnp.stack([scale * gx, scale * gy])


def csf_acceleration(config: CSFConfig, params: CSFParams, rho: Float[Array, "nx ny1"]):
    """The CSF acceleration F/ρ on the nodes, ``[2, nx, ny + 1]`` (0 where no particle is)."""
    return csf_force(config, params, rho) * inverse_density(rho)[None]


def capillary_time_step(mean_density: float, sigma: float) -> float:
    """BKZ's explicit limit Δt < (⟨ρ⟩ Δ³ / 2πσ)^{1/2} (Δ = 1), Δ/c_s; ∞ for σ = 0."""
    return math.inf if sigma == 0 else math.sqrt(mean_density / (2.0 * math.pi * sigma))
