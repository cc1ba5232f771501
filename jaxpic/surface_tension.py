"""The effective surface tension of a short-range pair law, three independent ways.

(a) **Growth rates.** The σ whose linear theory (``jaxpic.theory.diffuse_compressible`` with
    ``sigma``) best explains the law's measured RT growth rates γ(k_m) (least squares in
    γ/γ_σ − 1 over σ ≥ 0): ``sigma_from_growth``.
(b) **Mechanical (virial) route.** σ = ∫ (P_N − P_T) dy across a flat interface, P the pair
    (virial) pressure tensor. For pair forces, integrating over y gives the Kirkwood–Buff form

        σ = −½ ∫ dy₁ ∫ d²r ρ⁽²⁾(y₁, y₁ + r_y; r) (U′(r)/r) (r_y² − r_x²).

    ``virial_sigma_mean_field`` evaluates it with ρ⁽²⁾ = ρ(y₁) ρ(y₁ + r_y) (the mean-field,
    Fowler closure) on a given profile; ``virial_sigma_particles`` evaluates it on actual particle
    positions (ρ⁽²⁾ what the particles are: the loaded lattice or a relaxed state), pairs by
    minimum image in x, per unit length of the interface.
(c) **Square gradient** (van der Waals, Korteweg): expanding ρ(y₁ + r_y) to second order in (b)
    gives σ = κ ∫ ρ′² dy with κ = −(1/2d) ∫ r² U(r) dᵈr = −(π/2) ∫ r³ U(r) dr in 2D;
    ``square_gradient_sigma``.

**Two immiscible fluids** (``sr_cross`` χ > 0, particles labelled by their fluid, the label
switching at y_L): the pair density splits as Σ_ij a_ij ρ_i ρ_j, a_ij = 1 + χ[i ≠ j], and each
route gains a cross term. In (b) it is χ times the Kirkwood–Buff integral over unlike pairs only
(``y_label``); in (c) the label is a step, not a gradient, so its term is the excess energy of
the unlike pairs across it, at the local density: χ ρ(y_L)² ∫_{r_y > 0} r_y U d²r =
2 χ ρ(y_L)² ∫₀^{r_c} r² U dr (``cross_sigma``). For a density flat over the law's range the two
are equal (the mechanical and the energy route of a sharp interface); they part as ρ varies
across r_c. A purely repulsive law has κ < 0: its one-fluid term lowers σ (a smoothed pressure
resists long waves more than short ones), and its cross term raises it.

Why they disagree: (c) is (b)'s leading gradient term, exact only when the profile is much wider
than the law's range (the tanh width 4 Δ against a cut-off 0.8 Δ: close; the small test scene's
width 2: less so). (b) in mean field ignores the pair structure ρ⁽²⁾ ≠ ρρ: particles are on a
lattice with spacing comparable to r_eq, so the real ρ⁽²⁾ is anything but smooth, and a lattice
has a bulk anisotropy of its own (the light fluid's rows are not square), which the particle sum
counts as "interface". (a) sees none of this directly: it measures what the whole dynamics does
to the growth, including the law's contribution to the bulk equation of state (P_sr(ρ) changes
the sound speed and can make the fluid clump, which is not surface tension at all) and the grid
smoothing of step 4. Units: σ in (particles/cell) c_s² Δ, the theory's.
"""

from __future__ import annotations

import math

import jax
import jax.numpy as jnp
import numpy as np

from .forces import short_range as sr


def _u_and_du(law: str, p, r):
    """U and U′ at ``r``. For ``"lj"`` only the attractive part (the WCA split: U(r_min) inside
    the minimum r_min, U beyond), as in van der Waals' a: with a hard core, ρ⁽²⁾ = ρρ is not a
    closure at all (the mean-field integrals diverge); the soft laws are used whole."""
    u = np.asarray(jax.vmap(lambda s: sr.pair_potential(law, s, p))(r))
    du = np.asarray(jax.vmap(jax.grad(lambda s: sr.pair_potential(law, s, p)))(r))
    if law == "lj":
        r_min = sr.equilibrium_distance(law, p)
        u_min = float(sr.pair_potential(law, jnp.asarray(r_min, p.r_eq.dtype), p))
        inside = np.asarray(r) < r_min
        u, du = np.where(inside, u_min, u), np.where(inside, 0.0, du)
    return u, du


def kappa(law: str, p, n: int = 4000) -> float:
    """κ = −(π/2) ∫₀^{r_c} r³ U(r) dr, the square-gradient coefficient of the law (2D; "lj": its
    attractive part),
    (particles/cell)⁻¹ c_s² Δ⁴ per unit mass; midpoint rule on ``n`` intervals."""
    rc = float(sr.cutoff(law, p))
    r = (np.arange(n) + 0.5) * rc / n
    u, _ = _u_and_du(law, p, jnp.asarray(r, p.r_eq.dtype))  # (lj: attractive part)
    return -0.5 * math.pi * float(np.sum(r**3 * u) * rc / n)


def square_gradient_sigma(law: str, p, rho_fn, ly: float, n: int = 4000) -> float:
    """(c): σ = κ ∫₀^{ly} ρ′(y)² dy for the profile ``rho_fn(y)`` (NumPy, particles per cell)."""
    y = np.linspace(0.0, ly, n + 1)
    drho = np.gradient(rho_fn(y), y)
    return kappa(law, p) * float(np.trapezoid(drho**2, y))


def virial_sigma_mean_field(law: str, p, rho_fn, ly: float, *, y_label: float | None = None,
                            n_y: int = 800, n_r: int = 100, n_theta: int = 64) -> float:
    """(b) with ρ⁽²⁾ = ρ(y₁) ρ(y₁ + r_y): σ = −½ ∫dy₁ ρ(y₁) ∫ r dr dθ ρ(y₁ + r sinθ) U′(r) r
    (sin²θ − cos²θ), y₁ over the walls' interval and ρ continued flat beyond them, so that the
    fluid–wall edges (liquid–vacuum interfaces of their own) do not count (midpoint rules).
    With ``y_label`` (two fluids, labels switching there) unlike pairs count 1 + χ times."""
    rc = float(sr.cutoff(law, p))
    r = (np.arange(n_r) + 0.5) * rc / n_r
    th = (np.arange(n_theta) + 0.5) * 2.0 * math.pi / n_theta
    _, du = _u_and_du(law, p, jnp.asarray(r, p.r_eq.dtype))
    y1 = (np.arange(n_y) + 0.5) * ly / n_y
    y2 = y1[:, None, None] + r[None, :, None] * np.sin(th)[None, None, :]
    rho2 = rho_fn(np.clip(y2, 0.0, ly))
    if y_label is not None:  # a_ij: 1 + χ where y₁ and y₂ lie on opposite sides of the label
        rho2 = rho2 * (1.0 + float(p.sr_cross) * ((y1[:, None, None] > y_label) != (y2 > y_label)))
    ang = (np.sin(th) ** 2 - np.cos(th) ** 2)[None, None, :]
    inner = np.sum(rho2 * ang * (du * r * r)[None, :, None], axis=(1, 2)) * (rc / n_r) * (2 * math.pi / n_theta)
    return -0.5 * float(np.sum(rho_fn(y1) * inner) * ly / n_y)


def cross_sigma(law: str, p, rho_label: float, n: int = 4000) -> float:
    """(c)'s two-fluid term: 2 χ ρ_L² ∫₀^{r_c} r² U(r) dr, the excess energy per unit length of
    the unlike pairs across a sharp label step at local density ``rho_label`` (particles/cell)."""
    rc = float(sr.cutoff(law, p))
    r = (np.arange(n) + 0.5) * rc / n
    u, _ = _u_and_du(law, p, jnp.asarray(r, p.r_eq.dtype))
    return 2.0 * float(p.sr_cross) * rho_label**2 * float(np.sum(r**2 * u) * rc / n)


def virial_sigma_particles(law: str, p, x, lx: float, ly: float, y_cut: float | None = None,
                           species=None, y_mid: float | None = None) -> float:
    """(b) on particles: −(1/2 L_x) Σ_{p≠q} a_pq (U′(r)/r)(r_y² − r_x²) (ordered pairs, each unordered
    one twice, as in the ρ⁽²⁾ of the mean-field integral), each pair by minimum
    image in x (all pairs: for scenes of a few thousand particles); a_pq = 1 + χ(c_p − c_q)² with
    ``species`` c (two fluids), else 1. With ``y_cut``, only pairs whose midpoint lies within
    ``y_cut`` of the interface at ``y_mid`` (default ly/2) count, so the bulk anisotropy of the
    lattice far from it is left out."""
    x = jnp.asarray(x)
    d = x[:, None, :] - x[None, :, :]
    d = d.at[..., 0].set(d[..., 0] - lx * jnp.round(d[..., 0] / lx))
    r2 = jnp.sum(d * d, axis=-1)
    off = ~jnp.eye(x.shape[0], dtype=bool)
    r = jnp.sqrt(jnp.where(off, r2, 1.0))
    du = jax.vmap(jax.grad(lambda s: sr.pair_potential(law, s, p)))(r.reshape(-1)).reshape(r.shape)
    w = jnp.where(off, du / r * (d[..., 1] ** 2 - d[..., 0] ** 2), 0.0)
    if species is not None:
        c = jnp.asarray(species)
        w = w * sr.pair_weight(p, c[:, None], c[None, :])
    if y_cut is not None:
        mid = 0.5 * (x[:, None, 1] + x[None, :, 1])
        w = jnp.where(jnp.abs(mid - (0.5 * ly if y_mid is None else y_mid)) <= y_cut, w, 0.0)
    return float(-0.5 * jnp.sum(w) / lx)  # ordered pairs, as ρ⁽²⁾ counts them: KB's ½ is this 0.5


def sigma_from_growth(scene, modes, measured, *, sigma_max: float | None = None) -> float:
    """(a): the σ ≥ 0 minimising Σ_m (γ_measured(m)/γ_σ(m) − 1)² with γ_σ of
    ``jaxpic.fit.target_growth_rates`` for the scene (bounded scalar search)."""
    from scipy.optimize import minimize_scalar

    from .fit import target_growth_rates

    measured = np.asarray(measured, float)
    rho = scene.settings
    jump = rho["rho2"] - rho["rho1"]
    k_max = 2.0 * math.pi * max(modes) / scene.config.grid.lx
    if sigma_max is None:  # just below the cut-off of the largest k (g_eff = 0 there)
        sigma_max = 0.999 * float(scene.params.g) * jump / k_max**2

    def loss(sigma):
        return float(np.sum((measured / target_growth_rates(scene, modes, sigma) - 1.0) ** 2))

    res = minimize_scalar(loss, bounds=(0.0, sigma_max), method="bounded", options={"xatol": 1e-5})
    return float(res.x) if loss(res.x) <= loss(0.0) else 0.0
