r"""RT of the compressible scene with a two-fluid pair law taken as a mean-field body force.

The pair law of ``jaxpic.forces.short_range`` (U(r) per unit particle mass, unlike pairs
weighted 1 + χ, ``sr_cross``) is usually put into the RT theory as a surface tension σ
(``diffuse_compressible(..., sigma=...)``).  Here it enters as what it is in mean field: a
nonlocal body force.  With particle (= mass, one per particle) densities n_s, s ∈ {light,
heavy}, and pair weights w_ss' (w_ll = w_hh = 1, w_lh = 1 + χ: the code's
``pair_weight``), each species feels the acceleration ``a_s = −∇Φ_s``,
``Φ_s = Σ_s' w_ss' U * n_s'``, and the fluid the force density ``f = Σ_s n_s a_s``.  The labels
are carried by the one velocity field (particles carry their label), so there is one
displacement ξ and the labels are frozen in: ``n_s = ρ λ_s`` with the heavy fraction
``λ_h = [y > y_label]`` of the loaded particles.

**Equilibrium** (the balanced start, ``sr_start="balanced"``): the total pressure
``P = p(ρ) + B_z²/8π`` carries weight minus pair force, ``P' = −ρ g + f0``, integrated down from
``P(Ly) = p(ρ(Ly)) + pm_top``; the gas is adiabatic, ``p = p0 (ρ/ρ0)^γgas``, and the field the
rest, ``pm = P − p`` (so a pair force that holds part of the weight lowers B_z and with it the
fast speed ``c² = (γgas p + B_z²/4π)/ρ``).  ``f0`` is the pair force density of the
equilibrium densities in mean field (with ``coupling="grid"`` smoothed as the scheme smooths
it, below).

**Perturbation** ``ξ_y = Y(y) cos kx``, ``ξ_x = −X(y) sin kx``, ``D = ∇·ξ = Y' − k X``.  The
fluid part is :func:`~jaxpic.theory.diffuse_compressible`'s (its energy principle, with this
equilibrium's ρc²).  The pair force adds, exactly (``P0' = −ρg + f0`` used where the fluid
part assumed ``−ρg``), per unit volume:

* y: ``Σ_s n_s [Y a_s0' + k X a_s0 + δa_{s,y}]``;   x (on X): ``k f0 Y − Σ_s n_s S_s``,

with ``δa_s`` the change of the acceleration field at a fixed point (not following the
fluid), ``δa_{s,y} = −∂_y δΦ_s`` and
``δa_{s,x} = S_s sin kx``, ``S_s = k δΦ_s``, and ``δΦ_s = Σ_s' w_ss' ∫ U_k(y − y') δn_s'(y') dy'``,
``δn_s = −(n_s Y)' + k n_s X`` (the label step's jump makes the interface's displacement a
delta of δn: the cross term's tension), with the kernel

``U_k(Δ) = ∫ U(√(x² + Δ²)) cos(kx) dx``  (the x-transform of U at height difference Δ).

**Discretization.** The δn form above puts the interface's displacement into one cell as a
delta and converges only to first order there; the solver therefore uses the equivalent
Lagrangian form: the fluid is cut into cells (midpoints, each wholly one fluid: ``y_label``
must be a fine node), and the pair part is the exact second variation of the cells' mean-field
energy under ξ, through the Hessian ∇∇U of the law (cell-averaged chord integrals; see
``_pair_operator``), which contains both the δn-convolution and the ``ξ·∇a0`` terms and is
translation invariant to round-off.  Without the grid filter the pair part is conservative and
the whole operator symmetric: the γ² are real (the second variation of the mean-field pair energy ``½ Σ w ∫∫ n_s U n_s'`` is
``½ δnᵀ U_k δn``).  The bulk like-pair term is a pressure ``½ Û(0) n²`` in the local limit
(``Û(0) = ∫ U d²r``); the cross term's k → 0 limit with a sharp label is ``σ k²`` with
``σ = 2χ ρ_L² ∫ r² U dr`` (``surface_tension.cross_sigma``).

**Grid coupling** (``coupling="grid"``, ``sr_coupling="grid"``): the scheme deposits the
particles' pair accelerations, takes the mass-weighted node mean and gathers it back, so every
particle, light or heavy, feels one smoothed field ``A = G[D(f_raw)/D(n)]`` (D the deposit, G the
gather, both the hat of the ``shape`` in 2D).  In x a cos(kx) perturbation is multiplied by the
hat's transform at each of D and G (CIC: sinc²(k/2) each, Δ = 1 cell); in y the deposit to the
integer nodes and the linear interpolation back are applied as they are, on the fine grid (the
particles smeared in y: the mean field), the wall nodes' normal component zero.  The perturbed
field is ``δA = G[s_k (D δf_raw − A D δn)/D n0]``, and the force on the fluid ``n (ξ·∇A0 + δA)``.
This operator is not symmetric; the γ² come from a dense non-symmetric solve, and the largest
relative imaginary part of the modes reported is returned (``max_imag``).

Units are the code's (``jaxpic.theory``): cells Δ, c_s, Δ/c_s, densities in particles per cell,
U in c_s² per unit particle mass, σ in (particles/cell) c_s² Δ.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

import numpy as np

from ._checks import _check_n, _check_scalar
from .equilibrium import _equilibrium_fine
from .paper import DEFAULT_GAMMA, DEFAULT_PM_TOP, PAPER_G, PAPER_LY
from .profiles import paper_profile

COUPLINGS = ("direct", "grid")
SHAPE_ORDER = {"ngp": 1, "cic": 2, "tsc": 3}  # the hat's transform is sinc^order(k/2)
_GAUSS = np.polynomial.legendre.leggauss(64)


@dataclasses.dataclass(frozen=True, eq=False)
class PairModes:
    """The fastest-growing modes of :func:`pair_mean_field` at one wavenumber.

    Attributes:
        k: wavenumber, 1/cells.
        gamma2: signed γ² of the modes found ``[n_modes]`` (real parts), descending, (c_s/Δ)².
        interface_index: index of the interface mode (the unstable mode whose buoyancy drive
            comes most from the density gradient, as in :class:`RTModes`).
        interface_gamma2: its γ²; interface_gamma: ``sqrt(max(γ², 0))``, c_s/Δ.
        max_imag: the largest |Im γ²|/|γ²| over the modes reported (0 for a symmetric solve).
        y: fine nodes ``[n+1]``, cells; xi_y: the interface mode's Y there (max |Y| = 1 > 0).
        y_mid: midpoints ``[n]``; xi_x: its X there (ξ_x = −X sin kx).
        equilibrium: dict of half-grid arrays ``[2n+1]`` at heights ``z``: ``rho``, ``heavy``
            (heavy fraction), ``p``, ``pm`` (B_z²/8π), ``P``, ``rc2`` (ρc²), ``f0`` (the pair
            force density, upward, particles/cell c_s²/Δ).
    """

    k: float
    gamma2: np.ndarray
    interface_index: int
    interface_gamma2: float
    interface_gamma: float
    max_imag: float
    y: np.ndarray
    xi_y: np.ndarray
    y_mid: np.ndarray
    xi_x: np.ndarray
    equilibrium: dict


def _chord(potential, r_cut, delta, k):
    """Integrals over the chord |s| < √(r_c² − Δ²) at each ``delta`` ``[m]`` of U and its
    derivatives: returns (U_0', H_yy0, H_yyk, H_xx0, H_xxk, H_xyk), with
    ``H = ∇∇U = U'' r̂r̂ + (U'/r)(1 − r̂r̂)`` at (s, Δ), ``*0`` the plain integral over s,
    ``*k`` weighted by cos ks (sin ks for H_xy), U_0' = ∫ U'(r) Δ/r ds."""
    d = np.asarray(delta, float)
    half = np.sqrt(np.maximum(r_cut**2 - d**2, 0.0))
    t, w = _GAUSS
    t = 0.5 * (t + 1.0)
    x = half[:, None] * t**2                            # s = half t²: clustered at s = 0
    wt = half[:, None] * t * w                          # ds = 2 half t dt, dt = dt'/2
    r = np.sqrt(x**2 + d[:, None] ** 2)
    e = 1e-5 * r_cut
    u0 = np.asarray(potential(r), float)
    up = np.asarray(potential(r + e), float)
    um = np.asarray(potential(np.abs(r - e)), float)
    du = (up - um) / (2.0 * e)
    d2u = (up - 2.0 * u0 + um) / (e * e)
    rs = np.where(r > 0, r, 1.0)
    cy, cx = d[:, None] / rs, x / rs
    hyy = d2u * cy**2 + du / rs * cx**2
    hxx = d2u * cx**2 + du / rs * cy**2
    hxy = (d2u - du / rs) * cx * cy
    c, sn = np.cos(k * x), np.sin(k * x)
    tw = 2.0 * wt                                       # ∫ over s in (−half, half): even parts twice
    return (np.sum(tw * du * cy, 1), np.sum(tw * hyy, 1), np.sum(tw * hyy * c, 1),
            np.sum(tw * hxx, 1), np.sum(tw * hxx * c, 1), np.sum(tw * hxy * sn, 1))


def _cell_kernels(potential, r_cut, k, h, n_off):
    """The chord integrals of :func:`_chord` averaged over the separations of two cells of width
    h whose centres are ``j h`` apart (the triangle of width 2h), j = 0 … n_off − 1: ``[6, n_off]``
    (odd ones, U_0' and H_xyk, for Δ = +j h)."""
    t, w = np.polynomial.legendre.leggauss(24)
    t, w = 0.5 * (t + 1.0), 0.5 * w                     # on (0, 1)
    out = np.zeros((6, n_off))
    for side in (-1.0, 1.0):                            # Δ = j h + side · h (1 − tri), weight tri
        tri = 1.0 - t                                   # Λ weight at offset h t from the centre
        dd = (np.arange(n_off)[:, None] + side * t[None, :]) * h
        vals = np.stack(_chord(potential, r_cut, np.abs(dd).ravel(), k)).reshape(6, n_off, -1)
        sgn = np.sign(dd)
        vals[0] *= sgn
        vals[5] *= sgn
        out += np.sum(vals * (w * tri)[None, None, :], -1)
    return out


def _toeplitz(table, n):
    """Matrix T[i, j] = table[|i − j|] (zero beyond the table)."""
    idx = np.abs(np.arange(n)[:, None] - np.arange(n)[None, :])
    full = np.zeros(n)
    full[: min(n, table.size)] = table[:n]
    return full[idx]


def _hat(u, order):
    """The code's interpolation weight of a node at distance u (cells) for NGP/CIC/TSC."""
    a = np.abs(u)
    if order == 1:
        return np.where(a < 0.5, 1.0, np.where(a == 0.5, 0.5, 0.0))
    if order == 2:
        return np.maximum(1.0 - a, 0.0)
    return np.where(a < 0.5, 0.75 - a * a, np.where(a < 1.5, 0.5 * (1.5 - a) ** 2, 0.0))


def pair_mean_field(k: float, g: float = PAPER_G, profile=None, Ly: float = PAPER_LY, *,
                    potential: Callable, r_cut: float, y_label: float | None,
                    cross: float = 0.0, weights: tuple[float, float, float] | None = None,
                    pm_top: float = DEFAULT_PM_TOP, gamma: float = DEFAULT_GAMMA,
                    rho0: float | None = None, p0: float | None = None, n: int = 512,
                    coupling: str = "direct", shape: str = "cic", respond: bool = True,
                    n_modes: int = 6) -> PairModes:
    """RT modes of the balanced scene with a mean-field pair force (module docstring).

    Args:
        k: wavenumber, 1/cells (> 0).
        g: gravity, c_s²/Δ (> 0), along −y.
        profile: callable ρ(y) or :class:`TanhProfile`, particles/cell; default the paper's.
        Ly: wall separation, cells (> 0; an integer for ``coupling="grid"``).
        potential: U(r), NumPy, r in cells ``[...]`` → c_s² per unit particle mass (zero beyond
            ``r_cut``), e.g. the scene's law at its params.
        r_cut: the law's cut-off, cells (> 0).
        y_label: height of the label step, cells (heavy above); ``None``: one fluid (all light).
        cross: χ >= 0, the unlike pairs' excess (``sr_cross``): weights (1, 1, 1 + χ).
        weights: (w_ll, w_hh, w_lh) in place of ``cross`` (any reals: e.g. (0, 0, χ) is the
            cross term alone).
        pm_top, gamma, rho0, p0: as :func:`diffuse_compressible` (the scene's values).
        n: fine-grid intervals (>= 16); with ``coupling="grid"`` a multiple of ``Ly``.
        coupling: ``"direct"`` (each species its own mean-field acceleration) or ``"grid"``
            (the scheme's deposit–gather smoothing, module docstring).
        shape: the grid's interpolation (``"ngp"``, ``"cic"``, ``"tsc"``) for ``"grid"``.
        respond: False keeps the pair force in the equilibrium (the balanced B_z) but drops its
            perturbation: the field's share of the effect alone (a decomposition device).
        n_modes: number of largest-γ² modes to report (1 … 32).

    Returns:
        :class:`PairModes`.

    Raises:
        ValueError: bad input, or a balance that needs B_z² < 0.
    """
    k = _check_scalar("k", k, lo=0.0)
    g = _check_scalar("g", g, lo=0.0)
    Ly = _check_scalar("Ly", Ly, lo=0.0)
    r_cut = _check_scalar("r_cut", r_cut, lo=0.0)
    pm_top = _check_scalar("pm_top", pm_top, lo=0.0, lo_open=False)
    gamma = _check_scalar("gamma", gamma, lo=1.0, lo_open=False)
    n = _check_n(n)
    if not callable(potential):
        raise ValueError(f"potential must be a callable U(r) (got {potential!r})")
    if coupling not in COUPLINGS:
        raise ValueError(f"coupling must be one of {', '.join(COUPLINGS)} (got {coupling!r})")
    if shape not in SHAPE_ORDER:
        raise ValueError(f"shape must be one of {', '.join(SHAPE_ORDER)} (got {shape!r})")
    if not (isinstance(n_modes, (int, np.integer)) and 1 <= n_modes <= 32):
        raise ValueError(f"n_modes must be an integer in [1, 32] (got {n_modes!r})")
    if weights is None:
        cross = _check_scalar("cross", cross, lo=0.0, lo_open=False)
        weights = (1.0, 1.0, 1.0 + cross)
    if len(weights) != 3 or not all(math.isfinite(float(w)) for w in weights):
        raise ValueError(f"weights must be three finite numbers (w_ll, w_hh, w_lh) (got {weights!r})")
    if y_label is not None:
        y_label = _check_scalar("y_label", y_label)
        if not 0.0 < y_label < Ly:
            raise ValueError(f"y_label must lie inside (0, Ly = {Ly:g}) (got {y_label:g})")
    if profile is None:
        profile = paper_profile()
    cells = int(round(Ly))
    if coupling == "grid" and (abs(Ly - cells) > 1e-12 or n % cells):
        raise ValueError(f"coupling='grid' needs an integer Ly (cells) and n a multiple of it "
                         f"(got Ly={Ly:g}, n={n})")
    w = np.array([[weights[0], weights[2]], [weights[2], weights[1]]], float)
    h = Ly / n
    if y_label is not None and abs(y_label / h - round(y_label / h)) > 1e-9:
        raise ValueError(f"y_label = {y_label:g} must lie on a fine node (a multiple of Ly/n = {h:g}): "
                         "each cell is then one fluid")

    # --- equilibrium: the pair force of the cells (midpoints), the balance on the half grid --
    e = _equilibrium_fine(profile, g, Ly, 2 * n, pm_top, gamma, rho0, p0)
    z, rho = e["y"], e["rho"]
    ym = z[1::2]
    heavy_m = np.zeros(n) if y_label is None else (ym > y_label).astype(float)
    ns = np.stack([rho[1::2] * (1.0 - heavy_m), rho[1::2] * heavy_m])     # [2, n] per cell
    n_off = min(n, int(math.ceil(r_cut / h)) + 2)
    ker0 = _cell_kernels(potential, r_cut, 0.0, h, n_off)
    du0 = _toeplitz(ker0[0], n) * np.sign(np.arange(n)[:, None] - np.arange(n)[None, :])
    a_raw = -np.einsum("st,mp,tp->sm", w, h * du0, ns)                       # [2, n]
    grid = None
    if coupling == "grid":
        order = SHAPE_ORDER[shape]
        v = np.arange(cells + 1, dtype=float)
        lam = _hat(v[:, None] - ym[None, :], order)                          # [ny+1, n]
        dn0 = h * lam @ ns.sum(0)
        A_v = h * lam @ np.sum(ns * a_raw, 0) / dn0
        A_v[[0, -1]] = 0.0                                                   # walls carry the load
        A0 = lam.T @ A_v                                                     # gathered, at cells
        dA0 = _dhat(ym[:, None] - v[None, :], order) @ A_v                   # its y-derivative
        grid = (lam, _dhat(v[:, None] - ym[None, :], order), dn0, A_v, A0, dA0, order)
        f0m = ns.sum(0) * A0
    else:
        f0m = np.sum(ns * a_raw, 0)
    # P' = −ρ g + f0 from the top wall: ∫_y^Ly f0 by the cells (midpoint rule)
    above = np.concatenate([np.cumsum((h * f0m)[::-1])[::-1], [0.0]])        # at the nodes
    cum = np.empty(2 * n + 1)
    cum[0::2] = above
    cum[1::2] = above[1:] + 0.5 * h * f0m
    P = e["P"] - cum
    pm = P - e["p"]
    if np.any(pm < -1e-12 * max(float(np.max(np.abs(P))), 1.0)):
        jj = int(np.argmin(pm))
        raise ValueError(f"no balanced equilibrium: B_z²/8π = {pm[jj]:.4g} < 0 at y = {z[jj]:.4g} "
                         f"(raise pm_top above {pm_top - pm[jj]:.4g})")
    pm = np.maximum(pm, 0.0)
    rc2 = gamma * e["p"] + 2.0 * pm
    f0 = np.empty(2 * n + 1)
    f0[1::2] = f0m
    f0[2:-1:2] = 0.5 * (f0m[1:] + f0m[:-1])
    f0[[0, -1]] = f0m[[0, -1]]
    eq = dict(z=z, rho=rho, heavy=np.zeros_like(z) if y_label is None else (z > y_label).astype(float),
              p=e["p"], pm=pm, P=P, rc2=rc2, f0=f0)

    # --- fluid operator: diffuse_compressible's, with this equilibrium's ρc² -----------------
    from .diffuse_compressible import _compressible_operator

    rho_n, rho_m = rho[0::2], rho[1::2]
    c2_n = rc2[0::2] / rho_n
    drive = g * np.diff(rho_m) + h * rho_n[1:-1] * g * g / c2_n[1:-1]
    At, mass = _compressible_operator(k, g, h, rho_n, rho_m, c2_n, rc2[1::2], drive)
    sq = np.sqrt(mass)
    F = (At.toarray() * sq[:, None]) * sq[None, :]                 # back to the unscaled force
    N = 2 * n - 1
    if respond:
        F = F + _pair_operator(k, h, n, ns, a_raw, f0m, w,
                               _cell_kernels(potential, r_cut, k, h, n_off), ker0, grid)

    # --- eigenproblem F u = γ² M u --------------------------------------------------------------
    import scipy.linalg as sla

    S = F / sq[:, None] / sq[None, :]
    if coupling == "direct" or not respond:
        S = 0.5 * (S + S.T)
        lam, vec = sla.eigh(S, subset_by_index=[N - n_modes, N - 1])
        lam, vec, imag = lam[::-1], vec[:, ::-1], 0.0
    else:
        val, vecs = sla.eig(S)
        order_ = np.argsort(-val.real)[:n_modes]
        lam, vec = val.real[order_], vecs[:, order_].real
        imag = float(np.max(np.abs(val.imag[order_]) / np.maximum(np.abs(val.real[order_]), 1e-300)))
    u = vec / sq[:, None]
    xi = np.zeros((n_modes, n + 1))
    xi[:, 1:-1] = u[1::2].T
    X = u[0::2].T
    norm = xi[np.arange(n_modes), np.argmax(np.abs(xi), axis=1)]
    xi, X = xi / norm[:, None], X / norm[:, None]
    w_grad, w_bulk = g * np.diff(rho_m), h * rho_n[1:-1] * g * g / c2_n[1:-1]
    y2 = xi[:, 1:-1] ** 2
    frac = (y2 @ w_grad) / np.where(y2 @ (w_grad + w_bulk) != 0, y2 @ (w_grad + w_bulk), 1.0)
    unstable = lam > 0
    i_int = int(np.argmax(np.where(unstable, frac, -np.inf))) if np.any(unstable) else 0
    return PairModes(k=k, gamma2=lam, interface_index=i_int, interface_gamma2=float(lam[i_int]),
                     interface_gamma=float(math.sqrt(max(lam[i_int], 0.0))), max_imag=imag,
                     y=z[0::2], xi_y=xi[i_int], y_mid=z[1::2], xi_x=X[i_int], equilibrium=eq)


def _dhat(u, order):
    """d/du of :func:`_hat` (the weight's slope; 0 at the kinks' centre)."""
    a, sg = np.abs(u), np.sign(u)
    if order == 1:
        return np.zeros_like(u)
    if order == 2:
        return np.where(a < 1.0, -sg, 0.0)
    return np.where(a < 0.5, -2.0 * u, np.where(a < 1.5, -sg * (1.5 - a), 0.0))


def _pair_operator(k, h, n, ns, a_raw, f0m, w, ker, ker0, grid):
    """The pair force's part of the (unscaled, h-weighted) force matrix ``[N, N]`` in the
    interleaved unknowns u = [X_0, Y_1, X_1, …, Y_{n−1}, X_{n−1}] (N = 2n − 1).

    The cells (midpoints, mass h n_s each) interact through the Hessian ∇∇U of the law: the
    second variation of ``½ Σ w ∫∫ n_s n_s' U(|r − r' + ξ(r) − ξ(r')|)`` for the mode, x-averaged
    (doubled, as :func:`diffuse_compressible`'s W): with P_mm' = h² Σ w_ss' n_s,m n_s',m',

    ``E2 = ½ Σ_mm' P_mm' [H_yy0 Ȳ_m² − H_yyk Ȳ_m Ȳ_m' + H_xx0 X_m² − H_xxk X_m X_m'
    + 2 H_xyk(y_m − y_m') X_m Ȳ_m']``,

    Ȳ the node values averaged to the cells; exact translation invariance (k = 0, Ȳ = 1) and
    symmetric. ``grid``: None, or the scheme's smoothing of the raw forces (module docstring)."""
    N = 2 * n - 1
    m = np.arange(n)
    T = np.zeros((2 * n, N))                            # (X, Ȳ) of the cells from u
    T[m, 2 * m] = 1.0
    T[n + m[1:], 2 * m[1:] - 1] = 0.5                   # Ȳ_m = (Y_m + Y_m+1)/2, Y_0 = Y_n = 0
    T[n + m[:-1], 2 * m[:-1] + 1] = 0.5
    sgn = np.sign(m[:, None] - m[None, :])
    Hyy0, Hxx0 = _toeplitz(ker0[1], n), _toeplitz(ker0[3], n)
    Hyyk, Hxxk = _toeplitz(ker[2], n), _toeplitz(ker[4], n)
    Hxy = _toeplitz(ker[5], n) * sgn
    Pm = h * h * np.einsum("st,sm,tp->mp", w, ns, ns)
    hess = np.zeros((2 * n, 2 * n))                     # of E2 in (X, Ȳ)
    hess[:n, :n] = np.diag(np.sum(Pm * Hxx0, 1)) - Pm * Hxxk
    hess[n:, n:] = np.diag(np.sum(Pm * Hyy0, 1)) - Pm * Hyyk
    hess[:n, n:] = Pm * Hxy
    hess[n:, :n] = (Pm * Hxy).T
    F = np.zeros((N, N))
    j = np.arange(1, n)
    yj = 2 * j - 1
    # k f0 couples X and Y both ways (the pressure's share of the pair force), f0 at the cells
    for cols in (2 * (j - 1), 2 * j):
        F[yj, cols] += 0.5 * k * h * f0m[cols // 2]
        F[cols, yj] += 0.5 * k * h * f0m[cols // 2]
    if grid is None:
        return F - T.T @ hess @ T
    lam, dlam, dn0, A_v, A0, dA0, order = grid
    s_k = np.sinc(k / (2.0 * np.pi)) ** order           # np.sinc(x) = sin πx/(πx): sinc(k/2)^order
    raw = -hess                                         # raw Lagrangian cell forces (conj. X, Ȳ)
    n0 = ns.sum(0)
    a0 = np.sum(ns * a_raw, 0) / np.where(n0 > 0, n0, 1.0)  # mass-mean raw acceleration per cell
    disp_y = h * n0[None, :] * (-dlam)                  # deposit change of a cell moved by Ȳ (Λ' in v − y)
    disp_x = h * n0[None, :] * k * lam                  # ... moved by X (the x-deposit's k)
    dep_n = np.concatenate([disp_x, disp_y], 1)
    dep_fy = lam @ raw[n:] + np.concatenate([disp_x * a0, disp_y * a0], 1)
    dep_fx = lam @ (-raw[:n])                           # sin coefficient of the x-force
    dAy = s_k * (dep_fy - A_v[:, None] * dep_n) / dn0[:, None]
    dAy[[0, -1]] = 0.0
    dAx = s_k * dep_fx / dn0[:, None]
    G = np.zeros((2 * n, 2 * n))
    G[n:] = h * n0[:, None] * s_k * (lam.T @ dAy)
    G[n + m, n + m] += h * n0 * dA0
    G[:n] = -h * n0[:, None] * s_k * (lam.T @ dAx)
    return F + T.T @ G @ T
