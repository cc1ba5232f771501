"""Does the pair law's mean field explain what it does to the RT growth? (issue 16)

The scene of ``benchmarks/pair_law_linear.py`` (32 × 32, ρ 2 → 6 over a tanh of 2 cells,
g = 0.05, ``cubic`` with r_eq 1.5 and A = 0.05, balanced start, grid coupling, CIC) against
``jaxpic.theory.pair_mean_field``: the law as a nonlocal mean-field body force on two frozen-in
fluids (labels switching at y = 16), with the balanced B_z, adiabatic gas, walls, and the
scheme's deposit–gather smoothing of the pair force. For m = 1, 2, 3, 4, 6 and χ = 0, 1.2, 2.4:

* Δγ² = γ²(no force) − γ²(law), theory (grid coupling; the direct coupling beside it) against
  the measured late rates (t ≥ 30) of ``benchmarks/results/pair_law_linear.json``;
* the decomposition of the theory's Δγ² (grid coupling), in sequence: (c) the balanced field
  alone (the like law's equilibrium, its perturbation dropped: ``respond=False``), (a) the
  like-pair law's response (weights 1, 1, 1), (b) the cross term (the rest), and, for (b), the
  sharp-interface tension σk³/(ρ1 + ρ2) and ``diffuse_compressible`` at the cross σ;
* (d) a lattice term the mean field cannot have: the transverse stiffness D_yy(k) of the loaded
  lattice (the particles displaced by ε cos(kx) ŷ, uniform in y; the pair acceleration's
  cos(kx) projection over bulk rows, light y ∈ [3, 12], heavy y ∈ [20, 29]; the mean field's
  is exactly 0) and the Δγ² it would give to first order, s_k² ∫ρ D_yy Y² / ∫ρ(X² + Y²) over
  the theory's mode (s_k² the grid's x-filter).

Usage: ``python benchmarks/pair_linear_theory.py [--n 256]``; writes
``benchmarks/results/pair_linear_theory.{json,md}``. About two minutes on one core.
"""

from __future__ import annotations

import argparse
import json
import math
import pathlib
import sys

import jax
import jax.numpy as jnp
import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).parent))
import pair_tension as pt  # noqa: E402  (the scene)

jax.config.update("jax_enable_x64", True)

from jaxpic import surface_tension  # noqa: E402
from jaxpic.forces import short_range as sr  # noqa: E402
from jaxpic.grid import Grid  # noqa: E402
from jaxpic.scenes.rayleigh_taylor import _cumulative_mass, row_loader  # noqa: E402
from jaxpic.theory import TanhProfile, diffuse_compressible  # noqa: E402
from jaxpic.theory.pair_mean_field import pair_mean_field  # noqa: E402

OUT = pathlib.Path(__file__).parent / "results"
NX, MODES, CHIS, LAW, R_EQ, AMP, N_ROW = 32, (1, 2, 3, 4, 6), (0.0, 1.2, 2.4), "cubic", 1.5, 0.05, 128
S = pt.SCENE
LY, GAMMA = float(S["ny"]), 5.0 / 3.0
RHO0 = _cumulative_mass(LY, S["rho1"], S["rho2"], S["y_int"], S["y_size"]) / LY
PROFILE = TanhProfile(S["rho1"], S["rho2"], S["y_int"], S["y_size"])
KW = dict(pm_top=S["pm_top"], gamma=GAMMA, rho0=RHO0, p0=RHO0 / GAMMA)


def params(chi=0.0):
    return sr.make_short_range_params(jnp.float64, sr_amplitude=AMP, r_eq=R_EQ, sr_cross=chi)


def potential():
    f = jax.jit(lambda r: sr.pair_potential(LAW, r, params()))
    return lambda r: np.asarray(f(jnp.asarray(r, jnp.float64)))


def solve(k, weights, n, **kw):
    return pair_mean_field(k, pt.G, PROFILE, LY, potential=POT, r_cut=R_EQ, y_label=S["y_int"],
                           weights=weights, n=n, **KW, **kw)


def lattice_stiffness(k, eps=1e-4):
    """D_yy(k) of the loaded lattice (direct pair sum, like pairs: bulk rows only), light and
    heavy: −(2/N) Σ a_y cos(k x_p)/ε over the bulk particles, central difference in ±ε."""
    from scipy.spatial import cKDTree

    x0, _ = row_loader(Grid(NX, S["ny"]), S["rho1"], S["rho2"], S["y_int"], S["y_size"], N_ROW)
    du = jax.jit(jax.vmap(jax.grad(lambda r: sr.pair_potential(LAW, r, params()))))

    def acc(x):
        pts = np.stack([np.mod(x[:, 0], NX), x[:, 1]], 1)
        tree = cKDTree(pts, boxsize=[NX, 10 * LY])
        ij = tree.query_pairs(R_EQ, output_type="ndarray")
        d = pts[ij[:, 0]] - pts[ij[:, 1]]
        d[:, 0] -= NX * np.round(d[:, 0] / NX)
        r = np.hypot(d[:, 0], d[:, 1])
        f = -np.asarray(du(jnp.asarray(r)))[:, None] * d / r[:, None]   # on i from j
        a = np.zeros_like(x)
        np.add.at(a, ij[:, 0], f)
        np.add.at(a, ij[:, 1], -f)
        return a

    out = {}
    for name, (lo, hi) in (("light", (3.0, 12.0)), ("heavy", (20.0, 29.0))):
        sel = (x0[:, 1] > lo) & (x0[:, 1] < hi)
        c = np.cos(k * x0[:, 0])
        proj = []
        for e in (eps, -eps):
            x = x0.copy()
            x[:, 1] += e * c
            proj.append(np.sum(acc(x)[sel, 1] * c[sel]) * 2.0 / sel.sum())
        out[name] = -(proj[0] - proj[1]) / (2 * eps)
    return out


def elastic_dgamma2(mode, k, dyy):
    """First-order Δγ² of an on-site transverse stiffness D_yy (light below the label, heavy
    above) times the grid's s_k² on the theory's mode: ∫ρ D Y² / ∫ρ(X² + Y²)."""
    y, ym = mode.y, mode.y_mid
    rho_n = np.interp(y, mode.equilibrium["z"], mode.equilibrium["rho"])
    rho_m = np.interp(ym, mode.equilibrium["z"], mode.equilibrium["rho"])
    d = np.where(y > S["y_int"], dyy["heavy"], dyy["light"])
    s_k2 = np.sinc(k / (2 * np.pi)) ** 4
    return float(s_k2 * np.sum(rho_n * d * mode.xi_y**2) / (np.sum(rho_n * mode.xi_y**2) + np.sum(rho_m * mode.xi_x**2)))


def main():
    global POT
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=256, help="fine-grid intervals (a multiple of 32)")
    args = ap.parse_args()
    POT = potential()
    meas = {r["mode"]: r for r in json.loads((OUT / "pair_law_linear.json").read_text())["rates"]}
    rho_l = float(PROFILE(np.asarray(S["y_int"])))
    rows = []
    for m in MODES:
        k = 2 * math.pi * m / NX
        g_none = solve(k, (0.0, 0.0, 0.0), args.n).interface_gamma2
        eq_like = solve(k, (1.0, 1.0, 1.0), args.n, coupling="grid", respond=False).interface_gamma2
        like = solve(k, (1.0, 1.0, 1.0), args.n, coupling="grid")
        dyy = lattice_stiffness(k)
        row = dict(mode=m, k=k, gamma2_none=g_none, lattice_dyy=dyy,
                   elastic=elastic_dgamma2(like, k, dyy), parts={})
        for chi in CHIS:
            w = (1.0, 1.0, 1.0 + chi)
            grid = solve(k, w, args.n, coupling="grid")
            direct = solve(k, w, args.n, coupling="direct")
            eq = solve(k, w, args.n, coupling="grid", respond=False).interface_gamma2
            mr = meas[m][str(chi)]
            sig = surface_tension.cross_sigma(LAW, params(chi), rho_l) if chi > 0 else 0.0
            row["parts"][chi] = dict(
                theory=g_none - grid.interface_gamma2, direct=g_none - direct.interface_gamma2,
                measured=mr["late_none"] ** 2 - mr["late"] ** 2, late=mr["late"], late_none=mr["late_none"],
                gamma_theory=grid.interface_gamma, gamma_none_theory=math.sqrt(max(g_none, 0.0)),
                max_imag=grid.max_imag, field=g_none - eq, field_like=g_none - eq_like,
                like=eq_like - like.interface_gamma2, cross=like.interface_gamma2 - grid.interface_gamma2,
                sigma_cross=sig, sharp=sig * k**3 / (S["rho1"] + S["rho2"]),
                sigma_theory=g_none - diffuse_compressible(k, pt.G, PROFILE, LY, sigma=sig, **KW).interface_gamma2
                if chi > 0 else 0.0)
            print(m, chi, {kk: round(v, 7) for kk, v in row["parts"][chi].items() if isinstance(v, float)}, flush=True)
        rows.append(row)
    # convergence: the χ = 1.2 grid theory at twice the resolution
    conv = {m: solve(2 * math.pi * m / NX, (1.0, 1.0, 2.2), 2 * args.n, coupling="grid").interface_gamma2
            - solve(2 * math.pi * m / NX, (1.0, 1.0, 2.2), args.n, coupling="grid").interface_gamma2 for m in (1, 4)}
    res = dict(n=args.n, rows=rows, convergence_dgamma2_2n_minus_n=conv)
    (OUT / "pair_linear_theory.json").write_text(json.dumps(res, indent=1))
    write_md(res, OUT / "pair_linear_theory.md")
    print((OUT / "pair_linear_theory.md").read_text())


def write_md(res, path):
    e = lambda v: f"{v * 1e4:+.1f}"  # noqa: E731  (units of 1e-4)
    L = ["# The pair law as a mean-field body force: theory against the measured growth", "",
         f"Generated by `python benchmarks/pair_linear_theory.py` (see its docstring); theory "
         f"`jaxpic.theory.pair_mean_field` on {res['n']} intervals. Scene of `pair_law_linear.py`: 32 × 32, "
         "ρ 2 → 6 (tanh, 2 cells), g = 0.05, `cubic` r_eq 1.5, A = 0.05, balanced start, grid coupling. "
         "Δγ² = γ²(no force) − γ²(law) in units of 1e-4; measured: the late rates (t ≥ 30) of "
         "`pair_law_linear.json`.", "",
         "**Theory against measurement** (grid: the scheme's smoothing; direct: without it):", "",
         "| m | k | χ = 0: measured, grid, direct | χ = 1.2: measured, grid, direct | χ = 2.4: measured, grid, direct | "
         "χ=1.2 − χ=0: measured, grid |", "|---|---|---|---|---|---|"]
    for r in res["rows"]:
        p = r["parts"]
        c = lambda chi: f"{e(p[chi]['measured'])}, {e(p[chi]['theory'])}, {e(p[chi]['direct'])}"  # noqa: E731
        L.append(f"| {r['mode']} | {r['k']:.3f} | {c(0.0)} | {c(1.2)} | {c(2.4)} | "
                 f"{e(p[1.2]['measured'] - p[0.0]['measured'])}, {e(p[1.2]['theory'] - p[0.0]['theory'])} |")
    L += ["", "**The theory's Δγ², decomposed** (grid coupling; (c) the balanced field of the like law with its "
          "response dropped, (a) the like law's response, (b) the cross term; (c)+(a)+(b) = the theory's "
          "Δγ²; beside (b) the tension σ_cross k³/(ρ1+ρ2) of a sharp interface and `diffuse_compressible` at "
          "σ_cross; (d) the lattice's transverse stiffness D_yy(k), light/heavy, and its first-order Δγ²):", "",
          "| m | (c) field | (a) like | (b) χ=1.2 | sharp σk³ | diffuse σ | (b) χ=2.4 | sharp σk³ | diffuse σ | "
          "D_yy light, heavy | (d) Δγ² |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in res["rows"]:
        p = r["parts"]
        L.append(f"| {r['mode']} | {e(p[0.0]['field_like'])} | {e(p[0.0]['like'])} | {e(p[1.2]['cross'] - p[0.0]['cross'])} | "
                 f"{e(p[1.2]['sharp'])} | {e(p[1.2]['sigma_theory'])} | {e(p[2.4]['cross'] - p[0.0]['cross'])} | "
                 f"{e(p[2.4]['sharp'])} | {e(p[2.4]['sigma_theory'])} | "
                 f"{r['lattice_dyy']['light']:.2e}, {r['lattice_dyy']['heavy']:.2e} | {e(r['elastic'])} |")
    cv = res["convergence_dgamma2_2n_minus_n"]
    L += ["", "Resolution: γ²(2n) − γ²(n) of the χ = 1.2 grid theory: "
          + ", ".join(f"m = {m}: {v:+.1e}" for m, v in cv.items())
          + f"; largest |Im γ²|/γ² of a grid solve: {max(r['parts'][c]['max_imag'] for r in res['rows'] for c in CHIS):.1e}.", ""]
    path.write_text("\n".join(L))


if __name__ == "__main__":
    main()
