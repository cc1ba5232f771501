r"""Continuous density, compressible, with a frozen-in B_z: the simulator's own physics.

The equilibrium is :func:`~jaxpic.theory.magnetohydrostatic_equilibrium`; the linear modes
follow from an energy principle (derived in :func:`diffuse_compressible`).  Besides the
interface mode each uniform layer convects (``N² = −g²/c²``, see
:mod:`jaxpic.theory.equilibrium`); the same super-adiabatic drive lifts the interface mode
itself 1–3 % above the incompressible rate for the paper's m = 1…4 (see
:func:`~jaxpic.theory.paper_table`).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ._checks import _check_n, _check_scalar
from .equilibrium import BulkBound, Equilibrium, _equilibrium_fine, bulk_growth_bound
from .paper import DEFAULT_GAMMA, DEFAULT_N, DEFAULT_PM_TOP, PAPER_G, PAPER_LY
from .profiles import paper_profile


@dataclasses.dataclass(frozen=True, eq=False)
class RTModes:
    """The fastest-growing compressible modes at one wavenumber (:func:`diffuse_compressible`).

    Per-mode arrays have shape ``[n_modes]``, sorted by decreasing ``gamma2``.

    Attributes:
        k: wavenumber, 1/cells.
        gamma2: signed γ² of each mode found, (c_s/Δ)².
        gamma: ``sqrt(max(gamma2, 0))``, c_s/Δ.
        nodes: interior sign changes of ξ_y (0 for a nodeless mode).
        interface_fraction: share of the buoyancy drive that comes from the density gradient,
            ``∫ g_eff ρ' ξ_y² / ∫ (g_eff ρ' + ρ g²/c²) ξ_y²`` — near 1 for modes of the
            interface, small for convection of the uniform layers.
        centroid: kinetic-energy-weighted mean height ``∫ y ρ|ξ|² / ∫ ρ|ξ|²``, cells.
        kind: per mode ``"interface"`` (the one below), ``"overtone"`` (another unstable mode
            with ``interface_fraction >= 0.5``: a higher internal mode of the diffuse
            interface, with nodes), ``"bulk"`` (unstable, ``interface_fraction < 0.5``:
            mostly layer convection) or ``"stable"``.
        interface_index: index of the interface mode: the unstable mode of largest
            ``interface_fraction`` (normally the nodeless ground state, index 0).
        interface_gamma: growth rate of the interface mode, c_s/Δ — the simulation's target.
        interface_gamma2: its γ².
        max_other_gamma: the largest growth rate of any other mode found at this k (the
            interface mode's nearest competitor in the seeded harmonic), 0.0 if none.
        bulk_gamma: the few largest growth rates of bulk convection on its own: the same
            equilibrium and operator with the density gradient's buoyancy term removed
            (``g_eff ρ' → 0``), so that only the total-pressure stratification of the layers
            (``N² = −g²/c²``) drives; descending.  It tends to ``max g/c`` of the layer with the
            lower fast speed as ``k → ∞`` and to 0 as ``c → ∞``.
        max_bulk_gamma: ``bulk_gamma[0]``.
        bulk_bound: :class:`BulkBound` ``max g/c`` per layer (the k → ∞ bound).
        y: nodes ``[n+1]``, cells.
        xi_y: interface mode's ξ_y at the nodes ``[n+1]``, max |ξ_y| = 1 and positive there.
        y_mid: midpoints ``[n]``, cells.
        xi_x: interface mode's ``X`` at the midpoints ``[n]``, where ``ξ_x = i X``: for
            ``ξ_y(y) cos(kx)`` the horizontal displacement is ``−X(y) sin(kx)``.
        xi_y_all: ξ_y of every mode found ``[n_modes, n+1]`` (same normalisation).
        equilibrium: the :class:`Equilibrium` on the nodes.
    """

    k: float
    gamma2: np.ndarray
    gamma: np.ndarray
    nodes: np.ndarray
    interface_fraction: np.ndarray
    centroid: np.ndarray
    kind: tuple[str, ...]
    interface_index: int
    interface_gamma: float
    interface_gamma2: float
    max_other_gamma: float
    bulk_gamma: np.ndarray
    max_bulk_gamma: float
    bulk_bound: BulkBound
    y: np.ndarray
    xi_y: np.ndarray
    y_mid: np.ndarray
    xi_x: np.ndarray
    xi_y_all: np.ndarray
    equilibrium: Equilibrium


def _sign_changes(v: np.ndarray) -> int:
    big = v[np.abs(v) > 1e-6 * np.max(np.abs(v))]
    return int(np.count_nonzero(np.diff(np.sign(big)) != 0))


def _compressible_operator(k, g, h, rho_n, rho_m, c2_n, rc2_m, drive_n):
    """Scaled symmetric matrix ``M^{-1/2} (−W) M^{-1/2}`` and the diagonal mass ``M``.

    Unknowns interleaved, ``u = [X_0, ξ_1, X_1, ξ_2, …, ξ_{n−1}, X_{n−1}]`` (N = 2n − 1):
    ``W = ½ Σ_m h ρc²_m E_m² − ½ Σ_j drive_j ξ_j²`` with
    ``E_m = (ξ_{m+1} − ξ_m)/h − k X_m − g (ξ_m + ξ_{m+1})/(2 c²_m)`` (ξ_0 = ξ_n = 0).
    """
    import scipy.sparse as sp  # part of a second of start-up: only where a theory is solved

    n = rho_m.size
    N = 2 * n - 1
    c2_m = rc2_m / rho_m
    m = np.arange(n)
    lo = m >= 1                       # ξ_m is an unknown
    hi = m <= n - 2                   # ξ_{m+1} is an unknown
    rows = np.concatenate([m, m[lo], m[hi]])
    cols = np.concatenate([2 * m, 2 * m[lo] - 1, 2 * m[hi] + 1])
    vals = np.concatenate([np.full(n, -k), -1.0 / h - g / (2.0 * c2_m[lo]),
                           1.0 / h - g / (2.0 * c2_m[hi])])
    E = sp.csr_matrix((vals, (rows, cols)), shape=(n, N))
    S = np.zeros(N)
    S[1::2] = drive_n
    mass = np.empty(N)
    mass[0::2] = h * rho_m
    mass[1::2] = h * rho_n[1:-1]
    A = sp.diags(S) - E.T @ sp.diags(h * rc2_m) @ E
    s = sp.diags(1.0 / np.sqrt(mass))
    At = (s @ A @ s).tocsc()
    return 0.5 * (At + At.T), mass


def _top_eigenpairs(At, mass, bound, n_modes, v0):
    """The ``n_modes`` largest eigenvalues (desc.) of ``At``, all below ``bound``, and u = M^{-½}v."""
    import scipy.sparse.linalg as spla  # part of a second of start-up: only where it is solved

    shift = bound + 1e-3 * abs(bound)
    vals, vecs = spla.eigsh(At, k=n_modes, sigma=shift, which="LM", v0=v0 * np.sqrt(mass),
                            tol=1e-12)
    order = np.argsort(vals)[::-1]
    return vals[order], vecs[:, order] / np.sqrt(mass)[:, None]


def _interface_search(k, g, h, e, w_grad, w_bulk, y_c, Ly, n_modes):
    """The ``n_modes`` largest γ² with ξ_y ``[n_modes, n+1]``, X ``[n_modes, n]`` and the
    drive share from ρ'; ``n_modes`` doubles (to 48) until an interface-like mode is found."""
    rho_n, rho_m = e["rho"][0::2], e["rho"][1::2]
    rc2_m = e["rc2"][1::2]
    c2_n = e["rc2"][0::2] / rho_n
    n = rho_m.size
    N = 2 * n - 1
    yn = np.arange(1, n) * h
    v0 = np.full(N, 0.1)
    v0[1::2] += np.exp(-k * np.abs(yn - y_c)) * np.sin(np.pi * yn / Ly)
    At, mass = _compressible_operator(k, g, h, rho_n, rho_m, c2_n, rc2_m, w_grad + w_bulk)
    bound = float(np.max((w_grad + w_bulk) / mass[1::2]))
    while True:
        lam, u = _top_eigenpairs(At, mass, bound, n_modes, v0)
        xi = np.zeros((n_modes, n + 1))
        xi[:, 1:-1] = u[1::2].T
        norm = xi[np.arange(n_modes), np.argmax(np.abs(xi), axis=1)]
        xi /= norm[:, None]
        X = u[0::2].T / norm[:, None]
        xi2 = xi[:, 1:-1] ** 2
        num, den = xi2 @ w_grad, xi2 @ (w_grad + w_bulk)
        frac = num / np.where(den != 0.0, den, 1.0)
        unstable = lam > 0
        if (np.max(np.where(unstable, frac, -np.inf)) >= 0.5 or not np.all(unstable)
                or n_modes >= min(48, N - 2)):
            return lam, xi, X, frac
        n_modes = min(2 * n_modes, 48, N - 2)


def _bulk_rates(k, g, Ly, n, n_bulk, e, profile, pm_top, gamma):
    """The ``n_bulk`` largest growth rates of bulk convection alone (ρ' drive removed), desc.

    Bulk convection varies on the layer scale, not the interface's: a 4× coarser grid
    (>= 64 intervals) converges it to ~1e-6 at a quarter of the cost.
    """
    if n_bulk == 0:
        return np.zeros(0)
    nb = n // 4 if n // 4 >= 64 else n
    eb = e if nb == n else _equilibrium_fine(profile, g, Ly, 2 * nb, pm_top, gamma,
                                             e["rho0"], e["p0"])
    hb = Ly / nb
    rb_n, rb_m = eb["rho"][0::2], eb["rho"][1::2]
    c2b_n = eb["rc2"][0::2] / rb_n
    wb = hb * rb_n[1:-1] * g * g / c2b_n[1:-1]
    Ab, mass_b = _compressible_operator(k, g, hb, rb_n, rb_m, c2b_n, eb["rc2"][1::2], wb)
    Nb = 2 * nb - 1
    lam_b, _ = _top_eigenpairs(Ab, mass_b, float(np.max(wb / mass_b[1::2])),
                               min(n_bulk, Nb - 2),
                               np.sin(np.pi * np.linspace(0, 1, Nb + 2)[1:-1]) + 0.1)
    return np.sqrt(np.maximum(lam_b, 0.0))


def diffuse_compressible(k: float, g: float = PAPER_G, profile=None, Ly: float = PAPER_LY, *,
                         pm_top: float = DEFAULT_PM_TOP, gamma: float = DEFAULT_GAMMA,
                         rho0: float | None = None, p0: float | None = None,
                         n: int = DEFAULT_N, n_modes: int = 6, n_bulk: int = 3,
                         sigma: float = 0.0) -> RTModes:
    """RT modes of the compressible, magnetically supported equilibrium (the simulator's).

    **Model.**  Equilibrium from :func:`magnetohydrostatic_equilibrium`.  Displacement
    ``ξ(y) e^{ikx+γt}`` in the plane, ``B_z`` frozen in (``B_z/ρ`` conserved, so ``B_z²/8π``
    behaves as a pressure with index 2), gas adiabatic.  With ``∇·ξ = ξ_y' + i k ξ_x`` and
    ``ρc² = γgas p + B_z²/4π``:

    ``δP = −ξ_y P' − ρc² ∇·ξ``,  ``δρ = −ξ_y ρ' − ρ ∇·ξ``,  ``ρ γ² ξ = −∇δP − g δρ ŷ``.

    **Energy principle.**  Put ``ξ_x = i X`` (X real) and ``D = ξ_y' − k X`` (= ∇·ξ).  Then
    ``ρ γ² ξ = −δW/δξ`` with

    ``W = ½∫ [ρc² (D − g ξ_y/c²)² − (g ρ' + ρ g²/c²) ξ_y²] dy``
    ``  = ½∫ [ρc² D² − 2 ρ g D ξ_y − g ρ' ξ_y²] dy``

    (varying X gives ``ργ²X = k ρc² D − k ρ g ξ_y = −k δP``; varying ξ_y, after one
    integration by parts with ``ξ_y = 0`` at the walls, gives ``ργ²ξ_y = (ρc²D)' − ρgξ_y' +
    ρgD``, which is the y-momentum equation once ``P' = −ρg`` is used), and the kinetic norm
    is ``K = ½∫ ρ (X² + ξ_y²) dy``.  So the γ² are the eigenvalues of the symmetric
    generalised problem ``−W = γ² K``.  The first form shows ``γ² ≤ max_y (g ρ'/ρ + g²/c²)``,
    the local Brunt–Väisälä bound, and that a uniform layer has ``N² = −g²/c²``.  As
    ``c → ∞``, ``D → 0`` and this becomes the incompressible problem of
    :func:`diffuse_incompressible_mode`.  Surface tension ``sigma`` adds
    ``½∫ σ k² (ρ'/[ρ]) ξ_y² dy`` to W, i.e. ``g → g_eff = g − σk²/[ρ]`` in the ρ' term only
    (the surface energy of the displaced material layers; equal to linearised CSF in the
    incompressible limit, different from it only by compressive terms).  The tests check the
    eigenvalues against a direct shooting solution of the momentum equations (1e-8).

    **Numerics.**  Staggered grid: ξ_y at the nodes (zero at the walls), X and D at the
    midpoints, ξ_y averaged to the midpoints in ``D − g ξ_y/c²``, ``ρ'`` cell-integrated;
    the mass matrix is diagonal and the stiffness pentadiagonal in the interleaved ordering.
    The ``n_modes`` largest γ² come from shift-invert Lanczos shifted just above the discrete
    Brunt–Väisälä bound, so the negative, acoustic end of the spectrum (~ −c²/h²) is never
    touched.  Second order; at the default n = 2000 the paper's fundamental is converged to
    ~1e-8 relative, and a call (both solves) takes ~50 ms.

    **Which mode is the interface mode.**  Bulk convection and the modes of the interface form
    one spectrum and may hybridise; node counting does not separate them (the top convective
    mode of a layer is nodeless too).  The interface mode is the unstable mode whose buoyancy
    drive comes most from the density gradient: the largest ``interface_fraction`` (see
    :class:`RTModes`).  If that is below 0.5 while every computed mode is unstable,
    ``n_modes`` is doubled (up to 48) and the search repeated.  A value near 0.5 means the
    interface mode is hybridised with a bulk mode of similar γ, and its rate is only
    meaningful as the pair's.  Bulk convection is also solved for on its own
    (``bulk_gamma``), with the interface's buoyancy removed.

    Args:
        k: wavenumber, 1/cells (> 0).
        g: gravity, c_s²/Δ (> 0), pointing −y.
        profile: callable ρ(y) or :class:`TanhProfile`; default :func:`paper_profile`.
        Ly: wall separation, cells (> 0).
        pm_top: magnetic pressure ``B_z²/8π`` at the top wall (>= 0).
        gamma: adiabatic index of the gas (>= 1; 1 is isothermal).
        rho0: reference density of the adiabatic law; default the mean density.
        p0: pressure at ρ0; default ``rho0/gamma`` (sound speed 1 at ρ0).
        n: grid intervals (>= 16).
        n_modes: number of largest-γ² modes of the full problem to compute (1 … 64).
        n_bulk: number of bulk-convection growth rates to compute (0 … 64; 0 skips that
            solve and reports ``max_bulk_gamma = nan``).  They are computed on ``n // 4``
            intervals (when that is >= 64), which converges them to ~1e-6.
        sigma: surface tension (>= 0), material-layer CSF form.

    Returns:
        :class:`RTModes`.

    Raises:
        ValueError: bad input, or no equilibrium with ``pm >= 0`` (see
            :func:`magnetohydrostatic_equilibrium`).
    """
    k = _check_scalar("k", k, lo=0.0)
    g = _check_scalar("g", g, lo=0.0)
    if profile is None:
        profile = paper_profile()
    Ly = _check_scalar("Ly", Ly, lo=0.0)
    pm_top = _check_scalar("pm_top", pm_top, lo=0.0, lo_open=False)
    gamma = _check_scalar("gamma", gamma, lo=1.0, lo_open=False)
    n = _check_n(n)
    for name, val, lo_ in (("n_modes", n_modes, 1), ("n_bulk", n_bulk, 0)):
        if isinstance(val, bool) or not isinstance(val, (int, np.integer)) \
                or not lo_ <= val <= 64:
            raise ValueError(f"{name} must be an integer in [{lo_}, 64] (got {val!r})")
    n_modes = int(min(n_modes, 2 * n - 3))
    sigma = _check_scalar("sigma", sigma, lo=0.0, lo_open=False)

    # Equilibrium on the half grid: even indices are the nodes, odd ones the midpoints.
    e = _equilibrium_fine(profile, g, Ly, 2 * n, pm_top, gamma, rho0, p0)
    h = Ly / n
    rho_n, rho_m = e["rho"][0::2], e["rho"][1::2]          # [n+1], [n]
    c2_n = e["rc2"][0::2] / rho_n
    jump = float(rho_n[-1] - rho_n[0])
    g_eff = g
    if sigma > 0:
        if jump == 0.0:
            raise ValueError("sigma > 0 needs a density jump rho(Ly) != rho(0)")
        g_eff = g - sigma * k * k / jump
    drh = np.diff(rho_m)                                   # ρ' h at interior nodes, [n-1]
    w_grad = g_eff * drh                                   # drive from the density gradient
    w_bulk = h * rho_n[1:-1] * g * g / c2_n[1:-1]          # drive from the stratification
    yn = np.arange(1, n) * h                               # interior nodes
    y_c = float(yn[np.argmax(np.abs(drh))])

    lam, xi, X, frac = _interface_search(k, g, h, e, w_grad, w_bulk, y_c, Ly, n_modes)
    n_modes = lam.size
    y_mid = (np.arange(n) + 0.5) * h
    xi2 = xi[:, 1:-1] ** 2
    ke = xi2 @ (h * rho_n[1:-1]) + (X ** 2) @ (h * rho_m)
    cen = (xi2 @ (h * rho_n[1:-1] * yn) + (X ** 2) @ (h * rho_m * y_mid)) / ke
    nodes = np.array([_sign_changes(xi[i, 1:-1]) for i in range(n_modes)])
    unstable = lam > 0
    i_int = int(np.argmax(np.where(unstable, frac, -np.inf))) if np.any(unstable) else 0
    kind = tuple("interface" if i == i_int else "stable" if not unstable[i]
                 else "overtone" if frac[i] >= 0.5 else "bulk" for i in range(n_modes))
    gam = np.sqrt(np.maximum(lam, 0.0))
    others = [gam[i] for i in range(n_modes) if i != i_int and unstable[i]]
    bulk = _bulk_rates(k, g, Ly, n, n_bulk, e, profile, pm_top, gamma)

    p_n, pm_n = e["p"][0::2], e["pm"][0::2]
    eq = Equilibrium(y=e["y"][0::2], rho=rho_n, p=p_n, pm=pm_n, P=e["P"][0::2],
                     Bz=np.sqrt(8.0 * np.pi * pm_n), c=np.sqrt(c2_n),
                     c_sound=np.sqrt(gamma * p_n / rho_n), v_alfven=np.sqrt(2.0 * pm_n / rho_n),
                     g=g, gamma=gamma, rho0=e["rho0"], p0=e["p0"], pm_top=pm_top, Ly=Ly)
    return RTModes(k=k, gamma2=lam, gamma=gam, nodes=nodes, interface_fraction=frac,
                   centroid=cen, kind=kind, interface_index=i_int,
                   interface_gamma=float(gam[i_int]), interface_gamma2=float(lam[i_int]),
                   max_other_gamma=float(max(others)) if others else 0.0, bulk_gamma=bulk,
                   max_bulk_gamma=float(bulk[0]) if bulk.size else math.nan,
                   bulk_bound=bulk_growth_bound(eq, y_c), y=eq.y, xi_y=xi[i_int].copy(),
                   y_mid=y_mid, xi_x=X[i_int].copy(), xi_y_all=xi, equilibrium=eq)
