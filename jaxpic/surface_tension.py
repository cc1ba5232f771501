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

import functools
import math

import jax
import jax.numpy as jnp
import numpy as np

from .forces import short_range as sr
from .forces.pressure import pressure_density_host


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


def cross_sigma_k(law: str, p, rho_label: float, k: float, n: int = 4000) -> float:
    """σ(k) of the two-fluid term at wavenumber ``k`` (1/cells): the excess unlike-pair energy of
    a sharp label step corrugated as ξ cos kx, per unit of added arc length (k²ξ²/4 per unit x),
    in mean field at uniform density ``rho_label``:

        σ(k) = (4 χ ρ_L²/k²) ∫₀^{r_c} U(r) (1 − cos kr) dr,

    from the step's self-energy (the pairs across the corrugated sheet: the 1D cosine transform
    of U along the interface). It falls from ``cross_sigma`` at k → 0 as the wavelength nears the
    range, σ(k)/σ(0) = 1 − (k²/12) ∫r⁴U/∫r²U + …: 1 − (k r_c)²/56 for ``cubic``, 1 − (k r_c)²/42
    for ``soft`` (``cubic`` at k r_c = 1.18, m = 4 on 32 cells with range 1.5: 0.976)."""
    rc = float(sr.cutoff(law, p))
    r = (np.arange(n) + 0.5) * rc / n
    u, _ = _u_and_du(law, p, jnp.asarray(r, p.r_eq.dtype))
    return 4.0 * float(p.sr_cross) * rho_label**2 * float(np.sum(u * (1.0 - np.cos(k * r))) * rc / n) / k**2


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


def static_sigma(law: str, p, rho_fn, length: float, rho_label: float | None = None) -> dict:
    """The law's static (mean-field) σ of a flat interface with profile ``rho_fn`` over
    ``[0, length]``: (c)'s square-gradient term, plus the label step's unlike-pair energy
    (``cross_sigma`` at ``rho_label``, the density where the labels switch) for two fluids.

    Returns:
        ``{"sigma_static": total, "sigma_static_gradient": κ∫ρ′², "sigma_static_cross": cross}``,
        (particles/cell) c_s² Δ. The scenes' pair-law theory is taken at ``sigma_static``.
    """
    grad = square_gradient_sigma(law, p, rho_fn, length)
    cross = 0.0 if rho_label is None or float(p.sr_cross) == 0 else cross_sigma(law, p, rho_label)
    return {"sigma_static": grad + cross, "sigma_static_gradient": grad, "sigma_static_cross": cross}


def particle_virials(config, params, x, species=None) -> np.ndarray:
    """Σ_q a_pq r_pq F(r_pq) of each particle p ``[n]`` (``sr.pair_virial``; a_pq = 1 + χ for
    unlike labels), over a neighbour list allocated at ``x`` (host side, for diagnostics). The
    pair pressure of a region is P = (ρ/4) ⟨Σ_q a_pq r F⟩_p over its particles (2D virial:
    P = (1/2A) Σ_pairs r F = (N/4A) ⟨Σ_q r F⟩), particles/cell c_s²."""
    from . import neighbors

    spec = config.sr_neighbors
    x = jnp.asarray(x)
    nbrs = neighbors.allocate(spec, x)
    return np.asarray(_virials_fn(config)(params, x, species, nbrs.idx))


_VIRIALS = {}


def _virials_fn(config):
    """The compiled per-particle virial sum of ``particle_virials``, one per configuration."""
    if config not in _VIRIALS:
        from . import neighbors

        spec = config.sr_neighbors
        mask = {"dense": spec.format is neighbors.Format.DENSE, "ordered": spec.format is neighbors.Format.ORDERED}

        def virials(params, x, species, idx):
            n = x.shape[0]
            i, j, valid = sr._pairs(idx, mask["dense"], n)
            jj = jnp.where(valid, j, 0)
            dr = jax.vmap(neighbors.periodic_x(spec.lx))(x[i], x[jj])
            r = jnp.sqrt(jnp.sum(dr * dr, axis=-1))
            vir = jnp.where(valid, sr.pair_virial(config.short_range, jnp.where(valid, r, 1.0), params.sr), 0.0)
            if species is not None:
                vir = vir * sr.pair_weight(params.sr, species[i], species[jj])
            out = jax.ops.segment_sum(vir, jnp.where(valid, i, n), num_segments=n + 1)[:n]
            if mask["ordered"]:  # each pair once: its virial belongs to both ends
                out = out + jax.ops.segment_sum(vir, jnp.where(valid, j, n), num_segments=n + 1)[:n]
            return out

        _VIRIALS[config] = jax.jit(virials)
    return _VIRIALS[config]


def drop_pressure_jump(scene, state, r_in: float | None = None, r_out: float | None = None) -> dict:
    """The Laplace drop's pressure jump, inside minus outside, measured on ``state``.

    The pressure is what holds the fluid: the grid's gas pressure p(ρ) (of ρ filtered as the
    scheme's ``pressure_filter`` says) plus B_z²/8π (node mean
    over the inner disc r < ``r_in`` and the annulus ``r_out`` < r < ``r_out`` + 4, default
    R ∓ 4; centred on the box), **plus the pair (virial) pressure** where a pair law acts:
    P_pair = (1/2A) Σ_pairs a_pq r F(r), taken per particle as (ρ̄/4) ⟨Σ_q a_pq r F⟩ over the
    particles in the disc or annulus, ρ̄ the same nodes' mean deposited density
    (``particle_virials``; per particle, so that a uniform lattice reads the same in both regions
    whatever their edges cut: a sum over pair midpoints in the region was off by 0.7 % of P_pair
    there, a quarter of σ/R). At equilibrium the grid pressure balances the
    pair force density, −∇·Π_pair, so the grid alone jumps by σ/R − ΔP_pair: without the pair
    term a repulsive law's denser drop would read as a negative tension.

    Returns:
        ``{"grid": Δ(p + B_z²/8π), "pair": ΔP_pair (0 without a pair law), "total": their sum}``,
        particles/cell c_s² (against ``scene.theory["pressure_jump"]``).
    """
    from .interp import density

    grid = scene.config.grid
    R = float(scene.settings["radius"])
    r_in = R - 4.0 if r_in is None else r_in
    r_out = R + 4.0 if r_out is None else r_out
    c = np.asarray(scene.equilibrium["centre"], float)
    rho = np.asarray(density(grid, jnp.asarray(state.x), scene.config.shape))
    rho_p = pressure_density_host(rho, scene.config.pressure_filter)  # the step's gas pressure
    pr = scene.params
    total = float(pr.p0) * (rho_p / float(pr.rho0)) ** float(pr.gamma) + np.asarray(state.b[0]) ** 2 / (8 * math.pi)
    x, y = (np.asarray(v) for v in grid.node_coordinates())
    r = np.hypot(x - c[0], y - c[1])
    disc, ring = r < r_in, (r > r_out) & (r < r_out + 4)
    out = {"grid": float(total[disc].mean() - total[ring].mean()), "pair": 0.0}
    if scene.config.has_short_range:
        vir = particle_virials(scene.config, pr, state.x, state.species)
        xp = np.asarray(state.x)
        rp = np.hypot(xp[:, 0] - c[0], xp[:, 1] - c[1])
        p_in = rho[disc].mean() / 4.0 * vir[rp < r_in].mean()
        p_out = rho[ring].mean() / 4.0 * vir[(rp > r_out) & (rp < r_out + 4)].mean()
        out["pair"] = float(p_in - p_out)
    out["total"] = out["grid"] + out["pair"]
    return out


def _drop_window(r, r_in: float, r_out: float):
    """h(r) and h′(r) of the drop's test field Φ = e_r h (h = H/r): H = r²/r_in² in the disc
    r < r_in, 1 out to r_out, 1 − (r² − r_out²)/((r_out + 4)² − r_out²) down to 0 at r_out + 4.
    For an isotropic pressure P, (1/2π) ∫ P ∇·Φ dA is exactly ``drop_pressure_jump``'s
    disc mean minus annulus mean."""
    r = np.asarray(r, np.float64)
    rs = np.where(r > 0, r, 1.0)
    span = (r_out + 4.0) ** 2 - r_out**2
    zones = [r < r_in, r < r_out, r < r_out + 4.0]
    H = np.select(zones, [r**2 / r_in**2, 1.0, 1.0 - (r**2 - r_out**2) / span], 0.0)
    dH = np.select(zones, [2.0 * r / r_in**2, 0.0, -2.0 * r / span], 0.0)
    return H / rs, dH / rs - H / rs**2


def drop_tension(scene, state, r_in: float | None = None, r_out: float | None = None) -> dict:
    """The Laplace drop's σ from its rim's stress anisotropy: the jump less what the forces carry.

    ``drop_pressure_jump`` (plus the kinetic pressure ρ̄⟨|v − v̄|²⟩/2 of the same particle
    sets) equals σ/R only when nothing but the fluid's own stresses holds the drop and it is at
    rest. This takes the radial momentum balance with the test field Φ = e_r h(r), h = 1/r
    between the regions, x/r_in² in the disc and ramped to zero over the annulus
    (``_drop_window``): the moment S = (1/2π) Σ_p Φ(x_p)·F_p of the force each particle feels
    (the gathered grid acceleration, CSF included; the pair force as the scheme applies it) plus
    the kinetic (1/2π) Σ_p v·∇Φ·v. For an isotropic stress each part of S is its Δp, so
    Δp − S = ∫ (Π_rr − Π_θθ)/r dr over the rim, the anisotropy: σ/R of a tension σ. It is a
    property of each snapshot, so a thermostat that removes momentum (which holds part of Δp
    against the balance, S ≠ 0) or a breathing drop does not enter it. The grid has a part too:
    its force reaches the particles through the shape function, whose stencil leans to the
    dense side of the rim, so it is not the gradient of the measured p + B_z²/8π there. That
    part (CSF's σ lives in it) depends on where B_z sits against the particles' rim: on the
    thermal quiet-hex drop R × it is +0.06…+0.14 with B_z advected, −0.09…+0.05 with B_z frozen
    (``benchmarks/drop_jump.py``). The pair and kinetic parts are the fluid's own stresses, the
    quantity of the flat interface's virial route: ``sigma_fluid``.

    Args:
        scene: a ``laplace-drop`` scene; state: its state (``x``, ``v``, ``b``, ``species``).
        r_in, r_out: the regions of ``drop_pressure_jump`` (default R ∓ 4), cells;
            0 < r_in < R < r_out.

    Returns:
        ``{"jump", "moment", "anisotropy"}``, each ``{"grid", "pair", "kinetic", "total"}``
        in particles/cell c_s² (jump: regions' means, inside minus outside; anisotropy = jump −
        moment), ``"sigma"`` = R × the total anisotropy and ``"sigma_fluid"`` = R × its pair and
        kinetic parts, (particles/cell) c_s² Δ.
    """
    from . import neighbors

    config, params, grid = scene.config, scene.params, scene.config.grid
    R = float(scene.settings["radius"])
    r_in = R - 4.0 if r_in is None else r_in
    r_out = R + 4.0 if r_out is None else r_out
    if not 0 < r_in < R < r_out:
        raise ValueError(f"need 0 < r_in < R = {R:g} < r_out; got r_in={r_in!r}, r_out={r_out!r}.")
    c = np.asarray(scene.equilibrium["centre"], float)
    jump = drop_pressure_jump(scene, state, r_in, r_out)
    x = jnp.asarray(state.x)
    nbrs = neighbors.allocate(config.sr_neighbors, x) if config.has_short_range else None
    rho, a = _felt_fn(config)(params, x, jnp.asarray(state.b), state.species, nbrs)
    a = {k: np.asarray(f) for k, f in a.items()}
    xp = np.asarray(x, np.float64)
    d = xp - c
    r = np.hypot(d[:, 0], d[:, 1])
    er = d / np.where(r > 0, r, 1.0)[:, None]
    h, dh = _drop_window(r, r_in, r_out)
    moment = {k: float(np.sum(h * np.sum(f * er, axis=1))) / (2 * math.pi) for k, f in a.items()}
    moment.setdefault("pair", 0.0)
    v = np.asarray(state.v, np.float64)
    v = v - v.mean(axis=0)
    vr = np.sum(v * er, axis=1)
    vt = er[:, 0] * v[:, 1] - er[:, 1] * v[:, 0]
    moment["kinetic"] = float(np.sum(dh * vr**2 + h / np.where(r > 0, r, 1.0) * vt**2)) / (2 * math.pi)
    xn, yn = (np.asarray(q) for q in grid.node_coordinates())
    rn = np.hypot(xn - c[0], yn - c[1])
    rho_n = np.asarray(rho)
    k2 = np.sum(v**2, axis=1)
    disc, ring = r < r_in, (r > r_out) & (r < r_out + 4.0)
    kin = (rho_n[rn < r_in].mean() * k2[disc].mean() - rho_n[(rn > r_out) & (rn < r_out + 4.0)].mean() * k2[ring].mean()) / 2
    jump = {"grid": jump["grid"], "pair": jump["pair"], "kinetic": float(kin)}
    for part in (jump, moment):
        part["total"] = part["grid"] + part["pair"] + part["kinetic"]
    aniso = {k: jump[k] - moment[k] for k in jump}
    return {"jump": jump, "moment": moment, "anisotropy": aniso, "sigma": R * aniso["total"],
            "sigma_fluid": R * (aniso["pair"] + aniso["kinetic"])}


_FELT = {}


def _felt_fn(config):
    """The compiled ``(rho, {"grid": a, "pair": a})`` of ``drop_tension``, one per configuration:
    the node density and each particle's gathered grid acceleration and pair acceleration, as
    the scheme applies them (one compile, where op-by-op dispatch took seconds)."""
    if config not in _FELT:
        from .forces.pressure import PARITY
        from .interp import deposit, gather, stencil
        from .schemes.kernels import grid_acceleration, pair_kick

        def felt(params, x, b, species, nbrs):
            st = stencil(config.grid, x, config.shape)
            rho = deposit(config.grid, st)
            a = {"grid": gather(st, grid_acceleration(config, params, rho, b), PARITY)}
            if config.has_short_range:
                a["pair"] = pair_kick(config, params, x, nbrs, species, st, rho)[0]
            return rho, a

        _FELT[config] = jax.jit(felt)
    return _FELT[config]


def pressure_anisotropy_profile(law: str, p, x, v, lx: float, edges, species=None) -> dict:
    """The running interface's σ integrand, per y bin: ∫_bin (P_N − P_T) dy of particles ``x``,
    ``v`` ``[n, 2]`` (unit mass, the normal along y), from the kinetic tensor and the pair virial.

    For each particle p: kinetic (v_y² − v_x²)/L_x, and pair ½ Σ_q a_pq (r_y F_y − r_x F_x)/L_x
    with F = −U′(r) r̂ (half of each pair to each end, the "atomic stress" split; pairs by
    minimum image in x within the law's cut-off, a_pq = 1 + χ(c_p − c_q)² with ``species``);
    summed over the particles whose y lies in each bin of ``edges``. Summed over all bins the
    pair part equals ``virial_sigma_particles`` of the same particles (no ``y_cut``); summed over
    a slab that holds an interface and ends in bulk fluid it is the mechanical (Kirkwood–Buff)
    σ = ∫ (P_N − P_T) dy, the bulk's own anisotropy (a liquid: 0) counted with it. Host side
    (NumPy, ``scipy.spatial.cKDTree``), for diagnostics of runs. ``v`` may be None (pair only).

    Returns:
        ``{"pair": [nbins], "kinetic": [nbins], "count": [nbins]}``, σ units
        (particles/cell) c_s² Δ per bin; ``count`` the particles in each bin.
    """
    from scipy.spatial import cKDTree

    x = np.asarray(x, np.float64)
    edges = np.asarray(edges, np.float64)
    rc = float(sr.cutoff(law, p))
    y0 = x[:, 1].min()
    pts = np.stack([np.mod(x[:, 0], lx), x[:, 1] - y0], axis=1)
    box = [lx, 4.0 * (np.ptp(x[:, 1]) + rc) + 1.0]  # periodic in x only (y's box wider than the data)
    i, j = cKDTree(pts, boxsize=box).query_pairs(rc, output_type="ndarray").T
    d = x[i] - x[j]
    d[:, 0] -= lx * np.round(d[:, 0] / lx)
    r = np.sqrt(np.sum(d * d, axis=1))
    pad = np.full(-len(r) % 65536 or 0, 0.5 * rc)  # one compile per 65536 pairs, not per length
    du = np.asarray(_du_fn(law)(jnp.asarray(np.concatenate([r, pad])), p))[: len(r)]
    w = -du / r * (d[:, 1] ** 2 - d[:, 0] ** 2)  # r_y F_y − r_x F_x of the pair
    if species is not None:
        c = np.asarray(species, np.float64)
        w = w * (1.0 + float(p.sr_cross) * (c[i] - c[j]) ** 2)
    per = np.zeros(len(x))
    np.add.at(per, i, 0.5 * w)
    np.add.at(per, j, 0.5 * w)
    b = np.digitize(x[:, 1], edges) - 1
    inside = (b >= 0) & (b < len(edges) - 1)
    nb = len(edges) - 1
    pair = np.bincount(b[inside], per[inside], nb) / lx
    kin = np.zeros(nb)
    if v is not None:
        v = np.asarray(v, np.float64)
        kin = np.bincount(b[inside], (v[inside, 1] ** 2 - v[inside, 0] ** 2), nb) / lx
    return {"pair": pair, "kinetic": kin, "count": np.bincount(b[inside], minlength=nb)}


@functools.lru_cache(maxsize=None)
def _du_fn(law):
    """U′(r) of ``law`` on an array of distances, compiled once per law (and array length)."""
    return jax.jit(jax.vmap(jax.grad(lambda s, p: sr.pair_potential(law, s, p)), in_axes=(0, None)))
