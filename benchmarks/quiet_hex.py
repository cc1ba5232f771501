"""A quiet hexagonal start: commensurate hex lattices, and the seeded RT rates read against σ (issue 16).

A hexagonal lattice with j particles per cell along a row (a = 1/j cells, rows √3/2 a apart,
density 2j²/√3 particles per cell: ``rayleigh_taylor.hex_lattice_density``) repeats in every cell
along x, so its deposit has no x-ripple; ``hex_loader`` then puts exactly j·nx particles a row.
The scene (``SCENE`` + ``LAWS``): ``rayleigh_taylor`` 32 × 32, float64, ``loader="hex"``, ρ1 = 4.6188
(j = 2, 64 a row) below ρ2 = 10.392 (j = 3, 96 a row), label at y = 16, y_size 0.5 (the theory's
tanh and the seed's profile; the loader's step is sharp), pm_top 6, g 0.1, dt 0.05, ν 0, TSC,
``sr_coupling="direct"``, balanced start; the law ``cubic`` r_eq 1.0, A 0.05, χ 2.0 (``"r_eq 1.0"``,
the chosen one) or r_eq 1.5, A 0.02, χ 1.4 (``"r_eq 1.5"``, the first try: its interface rows and
top wall grow at the particle scale and its law runs have no clean phase).

Parts:

* **Scan** (``pair_sigma_scene.scan_one``: ``pair_mean_field`` with weights (1, 1, 1 + χ),
  direct, n = 256) of ``SCANS``: the mean field's Δγ² at m = 1–4 against
  ``diffuse_compressible`` at the static σ, and σ implied over static.
* **Quiet** (``QUIET``): the deposited density at t = 0 (the x-ripple: per node row, the rms over
  x of ρ less its row mean, over the row mean; its largest over rows) and the unseeded runs' low
  rms of v_y (m 1–16 of A_m = |Σ v_y e^{ikx}|/N, ``direct_swings.low_rms``) at t = 1 and 10, for
  this scene (CIC, TSC; law, no force) and for ``direct_hex``'s incompressible-lattice scene
  (ρ 2/6: 42 and 73 a row).
* **Seeded** (m = 2, 3, 4 at ``--seeds``; no force, χ = 0, law): the cos(kx) projection of v_y
  (``direct_swings.cos_series``), its 10-unit slopes of ln|a|, the late rate (one line through
  ln|a| over ``LATE``), ``diagnostics.measure_growth``'s rate and window, Δγ² = γ²(none) − γ²(law)
  against the mean field and σ, the σ implied over the static σ (``surface_tension.static_sigma``
  as the scene's ``sigma_static``), absolutely and counted from the χ = 0 run over the cross σ.

* **Shear** (``shear_estimate``): the hex lattices' transverse-wave stiffness under the like pairs
  alone (the dynamical matrix's D_yy/q² at q_x → 0, times ρ: a shear modulus μ, particles/cell ·
  c_s²), and the Δγ² = 2k²(μ1 + μ2)/(ρ1 + ρ2) that two incompressible elastic half-spaces would
  take off (an order-of-magnitude reading of the χ = 0 runs' offset, which the fluid mean field
  does not have; the formula is assumed, not derived for this compressible scene).

Units: cells Δ, c_s, Δ/c_s; γ in c_s/Δ; σ in (particles/cell) c_s² Δ.

Usage: ``python benchmarks/quiet_hex.py [--cache DIR] [--seeds 1e-3 1e-2] [--laws "r_eq 1.0" "r_eq 1.5"] [--modes 2 3 4] [--t-end T]``;
writes ``benchmarks/results/quiet_hex.{json,md}``. Runs are cached per key (``.npz``); on two shared
cores each seeded run of the 7648-particle scene to t = 45 takes 2–21 s after its compile, each
mean-field scan about 12 s; the whole script (11 scans, 10 unseeded and 36 seeded runs) about 12 min
uncached.
"""

from __future__ import annotations

import argparse
import json
import math
import pathlib
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).parent))
import direct_swings as ds  # noqa: E402  (sets jax_enable_x64)
import pair_sigma_scene as ps  # noqa: E402

from jaxpic.scenes.rayleigh_taylor import hex_lattice_density  # noqa: E402

OUT = pathlib.Path(__file__).parent / "results"
RHO1, RHO2 = hex_lattice_density(2), hex_lattice_density(3)
SCENE = dict(nx=32, ny=32, y_int=16.0, y_size=0.5, rho1=RHO1, rho2=RHO2, pm_top=6.0, dtype="float64", g=0.1,
             mode=2, amplitude=0.0, dt=0.05, loader="hex", shape="tsc")
LAW15 = dict(short_range="cubic", r_eq=1.5, sr_amplitude=0.02, sr_start="balanced", sr_coupling="direct", sr_cross=1.4)
LAW = dict(LAW15, r_eq=1.0, sr_amplitude=0.05, sr_cross=2.0)
CFG15 = dict(ps.BASE, rho1=RHO1, rho2=RHO2, y_size=0.5, g=0.1, coupling="direct", chi=1.4, A=0.02, r_eq=1.5)  # the scan's
CFG = dict(CFG15, r_eq=1.0, A=0.05, chi=2.0)
LAWS = {"r_eq 1.0": (LAW, CFG), "r_eq 1.5": (LAW15, CFG15)}  # name: (scene law, scan config at y_size 0.5)
SCANS = {"r_eq 1.0, A 0.05, chi 2.0 (chosen)": CFG, "r_eq 1.0, y_size 1": dict(CFG, y_size=1.0),
         "r_eq 1.0, A 0.05, chi 1.4": dict(CFG, chi=1.4), "r_eq 1.0, A 0.1, chi 1.0": dict(CFG, A=0.1, chi=1.0),
         "r_eq 1.0, chi 0 (like pairs alone)": dict(CFG, chi=0.0),
         "r_eq 1.5, A 0.02, chi 1.4 (first try)": CFG15, "r_eq 1.5, chi 0 (like pairs alone)": dict(CFG15, chi=0.0), "r_eq 1.5, A 0.02, chi 1.4, y_size 1": dict(CFG15, y_size=1.0),
         "r_eq 1.5, A 0.05, chi 0.6": dict(CFG15, A=0.05, chi=0.6),
         "r_eq 1.5, A 0.05, chi 0.6, y_size 1": dict(CFG15, A=0.05, chi=0.6, y_size=1.0),
         "rho 1.1547 / 4.6188, r_eq 1.5, A 0.05, chi 2.5, y_size 1": dict(CFG15, rho1=hex_lattice_density(1), rho2=RHO1,
                                                                          chi=2.5, A=0.05, y_size=1.0)}
OLD = dict(ds.SCENE, loader="hex")  # direct_hex's scene: ρ 2 / 6, 42 and 73 a row
OLD.pop("n_row")
OLD_LAW = dict(ds.LAW)
LATE = (20.0, 35.0)


def cached_run(cache, k, t_end):
    """``direct_swings.run`` of ``rayleigh_taylor(**k)`` to ``t_end``, cached per (k, t_end)."""
    import hashlib

    f = cache / (hashlib.md5(json.dumps(dict(k, _t_end=t_end), sort_keys=True).encode()).hexdigest() + ".npz")
    if not f.exists():
        ds.T_END = t_end
        np.savez(f, **ds.run(k))
    return dict(np.load(f))


def kw(over=None, base=None, law=True, lawd=None):
    k = {**(base or SCENE), **((lawd or LAW) if law else {}), **(over or {})}
    return k


def deposit_ripple(k):
    """Max over node rows of rms_x(ρ − row mean)/row mean at t = 0 (rows with mean > 0.5 ρ1), and
    the t = 0 node density's row means' range, for ``rayleigh_taylor(**k)``."""
    from jaxpic.grid import Grid
    from jaxpic.interp import Shape, deposit, stencil
    from jaxpic.scenes import rayleigh_taylor

    sc = rayleigh_taylor(**k)
    grid = Grid(k["nx"], k["ny"])
    rho = np.asarray(deposit(grid, stencil(grid, sc.state.x, Shape.parse(sc.settings["shape"]))), np.float64)
    ax = 0 if rho.shape[0] == k["nx"] else 1  # x axis of the node array
    mean = rho.mean(axis=ax)
    dev = np.sqrt(((rho - np.expand_dims(mean, ax)) ** 2).mean(axis=ax))
    ok = mean > 0.5 * k["rho1"]
    return dict(ripple_max=float(np.max(dev[ok] / mean[ok])), n_particles=int(sc.state.x.shape[0]),
                hex=sc.settings.get("hex"), shape=sc.settings["shape"])


QUIET = {  # name: (knobs, base, law dict or None)
    "quiet tsc law r_eq 1.0": (dict(), None, LAW),
    "quiet tsc chi0 r_eq 1.0": (dict(sr_cross=0.0), None, LAW),
    "quiet cic law r_eq 1.0": (dict(shape="cic"), None, LAW),
    "quiet tsc law r_eq 1.5": (dict(), None, LAW15),
    "quiet tsc chi0 r_eq 1.5": (dict(sr_cross=0.0), None, LAW15),
    "quiet tsc none": (dict(), None, None),
    "quiet cic law r_eq 1.5": (dict(shape="cic"), None, LAW15),
    "quiet cic none": (dict(shape="cic"), None, None),
    "old hex tsc law": (dict(shape="tsc"), OLD, OLD_LAW),
    "old hex cic law": (dict(), OLD, OLD_LAW),
}


def quiet(cache, t_end):
    out = []
    for name, (over, base, law) in QUIET.items():
        k = kw(over, base, law is not None, law)
        dep = deposit_ripple(k)
        r = cached_run(cache, k, t_end)
        s = ds.spectra(r, rho1=k["rho1"], y_int=k["y_int"])
        lo = ds.low_rms(s)
        hi = np.sqrt(np.sum(s["amp"][:, 17:46] ** 2, axis=1))
        t = s["t"]
        at = lambda a, tt: float(a[int(np.argmin(np.abs(t - tt)))])  # noqa: E731
        out.append(dict(case=name, **dep, low=[at(lo, 1), at(lo, t_end)], high=[at(hi, 1), at(hi, t_end)],
                        wall_s=float(r["wall_s"])))
        print(name, out[-1]["ripple_max"], out[-1]["low"], flush=True)
    return out


def rate(t, a, window):
    sel = (t >= window[0]) & (t <= window[1])
    return float(np.polyfit(t[sel], np.log(np.abs(a[sel])), 1)[0])


def seeded(cache, modes, seed, t_end, law_name):
    """The seeded m runs (none, χ = 0, law) of ``LAWS[law_name]``: late rates, ``measure_growth``,
    10-unit slopes, Δγ² and σ implied against the theory of the tanh of y_size 0.5 and of 1."""
    lawd, cfg = LAWS[law_name]
    cfgs = {"ys0.5": cfg, "ys1": dict(cfg, y_size=1.0)}
    th = {n: {r["m"]: r for r in ps.cached(cache, dict(scan=c, n=ps.N_FINE, modes=ps.MODES), lambda c=c: ps.scan_one(c))["rows"]}
          for n, c in cfgs.items()}
    sig = {n: ps.sigmas(c) for n, c in cfgs.items()}
    rows = []
    for m in modes:
        k = 2 * math.pi * m / SCENE["nx"]
        ser = {}
        for w, law, over in (("none", False, {}), ("chi0", True, dict(sr_cross=0.0)), ("law", True, {})):
            kk = kw(dict(over, mode=m, amplitude=seed), law=law, lawd=lawd)
            r = cached_run(cache, kk, t_end)
            ser[w] = ds.cos_series(r, m)
            print("seeded", law_name, m, w, seed, round(float(r["wall_s"])), flush=True)
        late = {w: rate(*v, LATE) for w, v in ser.items()}
        fit = {w: ps.growth(*v) for w, v in ser.items()}
        d_law, d_chi0 = late["none"] ** 2 - late["law"] ** 2, late["none"] ** 2 - late["chi0"] ** 2
        theory = {n: dict(gamma_none=math.sqrt(th[n][m]["gamma2_none"]), d_mf=th[n][m]["d_law"], d_sigma=th[n][m]["d_sigma"],
                          mf_implied_over_static=th[n][m]["sigma_implied"] / sig[n]["sigma_used"],
                          sigma_implied=ps.implied_sigma(c, k, d_law) / sig[n]["sigma_used"],
                          sigma_implied_cross=ps.implied_sigma(c, k, d_law - d_chi0) / sig[n]["sigma_static_cross"])
                  for n, c in cfgs.items()}
        rows.append(dict(m=m, k=k, late=late, fit=fit, slopes={w: ds.slopes(*v) for w, v in ser.items()},
                         d_law=d_law, d_chi0=d_chi0, theory=theory,
                         amp_end={w: float(abs(v[1][-1])) for w, v in ser.items()}))
    return dict(law=law_name, seed=seed, sigma={n: {a: b for a, b in v.items()} for n, v in sig.items()}, rows=rows)


def scene_theory(m, lawd=LAW):
    from jaxpic.scenes import rayleigh_taylor

    sc = rayleigh_taylor(**kw(dict(mode=m, amplitude=1e-3), lawd=lawd))
    return {a: float(b) for a, b in sc.theory.items() if isinstance(b, (int, float))}


def shear_estimate(lawd, modes=(2, 3, 4), qx=0.02):
    """μ = ρ D_yy(q_x)/q_x² of each hex lattice (j = 2, 3) under the like pairs of ``lawd`` (module
    docstring), and 2k²(μ1 + μ2)/(ρ1 + ρ2) per m."""
    import jax
    import jax.numpy as jnp

    from jaxpic.forces import short_range as sr

    p = sr.make_short_range_params(jnp.float64, sr_amplitude=lawd["sr_amplitude"], r_eq=lawd["r_eq"], sr_cross=0.0)
    du = jax.vmap(jax.grad(lambda r: sr.pair_potential(lawd["short_range"], r, p)))
    d2u = jax.vmap(jax.grad(jax.grad(lambda r: sr.pair_potential(lawd["short_range"], r, p))))
    mu = {}
    for j in (2, 3):
        a = 1.0 / j
        dy = 0.5 * math.sqrt(3.0) * a
        nj, ni = int(lawd["r_eq"] / dy) + 2, int(lawd["r_eq"] / a) + 2
        R = np.array([(i * a + (0.5 * a if jj % 2 else 0.0), jj * dy) for jj in range(-nj, nj + 1) for i in range(-ni, ni + 1)])
        r = np.hypot(R[:, 0], R[:, 1])
        sel = (r > 1e-9) & (r < lawd["r_eq"])
        R, r = R[sel], r[sel]
        u1, u2 = np.asarray(du(jnp.asarray(r))), np.asarray(d2u(jnp.asarray(r)))
        nn = R[:, :, None] * R[:, None, :] / r[:, None, None] ** 2
        phi = u2[:, None, None] * nn + (u1 / r)[:, None, None] * (np.eye(2) - nn)
        d = np.einsum("jab,j->ab", phi, 1 - np.cos(qx * R[:, 0]))
        mu[j] = float(hex_lattice_density(j) * d[1, 1] / qx**2)
    return dict(mu_light=mu[2], mu_heavy=mu[3], d_elastic={m: 2 * (2 * math.pi * m / SCENE["nx"]) ** 2 * (mu[2] + mu[3]) / (RHO1 + RHO2)
                                                          for m in modes})


def write_md(res, path):
    e = lambda v: f"{v * 1e4:+.1f}"  # noqa: E731
    L = ["# A quiet hexagonal start", "", "Generated by `python benchmarks/quiet_hex.py` (see its docstring). Scene: 32 × 32, "
         f"ρ {RHO1:.4f} (j = 2) / {RHO2:.4f} (j = 3), hex loader, y_size 0.5, g 0.1, pm_top 6, TSC, `cubic` r_eq 1.0, "
         "A 0.05, χ 2.0 (or r_eq 1.5, A 0.02, χ 1.4), direct, balanced start. Δγ² in 1e-4.", "", "**Scan** (mean field against σ, m = 1–4):", "",
         "| config | σ static | m=1: Δγ² MF, σ; σ_imp/σ | m=2 | m=3 | m=4 | σk²/(gΔρ) at m = 4 |", "|---|---|---|---|---|---|---|"]
    for name, o in res["scan"].items():
        c = o["cfg"]
        L.append(f"| {name} | {o['sigma_used']:.4f} | " + " | ".join(
            f"{e(r['d_law'])}, {e(r['d_sigma'])}; " + (f"{r['sigma_implied'] / o['sigma_used']:.3f}" if o["sigma_used"] > 0 else "–")
            for r in o["rows"])
            + f" | {o['sigma_used'] * o['rows'][-1]['k'] ** 2 / (c['g'] * (c['rho2'] - c['rho1'])):.3f} |")
    L += ["", "**Quiet start** (ripple: max over node rows of rms_x(ρ − row mean)/row mean at t = 0; low / high: rms of "
          f"A_1…A_16 / A_17…A_45 of v_y, c_s, at t = 1 and {res['quiet_t_end']:g}):", "",
          "| case | N | lattices (n a row × rows) | ripple t = 0 | low t = 1, end | high t = 1, end |", "|---|---|---|---|---|---|"]
    for q in res["quiet"]:
        h = q["hex"] or {}
        lat = ", ".join(f"{v['n_row']} × {v['rows']}" for v in h.values())
        L.append(f"| {q['case']} | {q['n_particles']} | {lat} | {q['ripple_max']:.1e} | {q['low'][0]:.1e}, {q['low'][1]:.1e} | "
                 f"{q['high'][0]:.1e}, {q['high'][1]:.1e} |")
    for sd in res.get("seeded", []):
        s = sd["sigma"]["ys0.5"]
        st = res["scene_theory"][sd["law"]]
        L += ["", f"**Seeded, law {sd['law']}, seed {sd['seed']:g}** (static σ {s['sigma_static']:.4f} = cross "
              f"{s['sigma_static_cross']:.4f} + gradient {s['sigma_static_gradient']:.4f} at y_size 0.5, "
              f"{sd['sigma']['ys1']['sigma_static']:.4f} at y_size 1; the scene's `sigma_static` "
              f"{list(st.values())[0]['sigma_static']:.4f}; late: one line through ln|a| over t = {LATE[0]:g}–{LATE[1]:g}; "
              "fit: `measure_growth`, rate (window); theory at y_size 0.5 | 1):", "",
              "| m | late γ: none, χ = 0, law | measure_growth: none, χ = 0, law | theory γ none | Δγ²: law, χ = 0 | "
              "Δγ² theory: MF, σ | σ implied / static: law; MF | (law − χ = 0) / cross σ |", "|---|---|---|---|---|---|---|---|"]
        for r in sd["rows"]:
            lt, T = r["late"], r["theory"]
            fg = lambda f: "none" if f["rate"] is None else f"{f['rate']:.4f} ({f['window'][0]:.0f}–{f['window'][1]:.0f})"  # noqa: E731
            two = lambda f: " \\| ".join(f(T[n]) for n in ("ys0.5", "ys1"))  # noqa: E731
            L.append(f"| {r['m']} | {lt['none']:.4f}, {lt['chi0']:.4f}, {lt['law']:.4f} | "
                     + ", ".join(fg(r["fit"][w]) for w in ("none", "chi0", "law")) + " | "
                     + two(lambda t: f"{t['gamma_none']:.4f}") + f" | {e(r['d_law'])}, {e(r['d_chi0'])} | "
                     + two(lambda t: f"{e(t['d_mf'])}, {e(t['d_sigma'])}") + " | "
                     + two(lambda t: f"{t['sigma_implied']:.2f}; {t['mf_implied_over_static']:.3f}") + " | "
                     + two(lambda t: f"{t['sigma_implied_cross']:.2f}") + " |")
        L += ["", "10-unit slopes of ln|a| (t_mid: none / χ = 0 / law):", ""]
        for r in sd["rows"]:
            sl = r["slopes"]
            L.append(f"* m = {r['m']}: " + "; ".join(
                f"{a[0]:.0f}: {a[1]:.4f}/{b[1]:.4f}/{d[1]:.4f}" for a, b, d in zip(sl["none"], sl["chi0"], sl["law"]))
                + " (|a| at end: " + ", ".join(f"{v:.1e}" for v in r["amp_end"].values()) + ")")
    if "shear" in res:
        L += ["", "**Shear** (μ = ρ D_yy/q² of each lattice under the like pairs; Δγ² = 2k²(μ1 + μ2)/(ρ1 + ρ2), "
              "an assumed elastic-half-space estimate, beside the χ = 0 runs' measured Δγ²):", ""]
        for n, sh in res["shear"].items():
            meas = {}
            for sd in res.get("seeded", []):
                if sd["law"] == n:
                    for r in sd["rows"]:
                        meas.setdefault(r["m"], []).append(f"{e(r['d_chi0'])} at {sd['seed']:g}")
            L.append(f"* {n}: μ light {sh['mu_light']:.4f}, heavy {sh['mu_heavy']:.4f}; " + "; ".join(
                f"m = {m}: {e(v)} (χ = 0 measured " + ", ".join(meas.get(int(m), ["–"])) + ")" for m, v in sh["d_elastic"].items()))
    path.write_text("\n".join(L) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cache", type=pathlib.Path, default=pathlib.Path("/tmp/quiet_hex"))
    ap.add_argument("--seeds", type=float, nargs="*", default=[1e-3, 1e-2])
    ap.add_argument("--modes", type=int, nargs="*", default=[2, 3, 4])
    ap.add_argument("--t-end", type=float, default=45.0)
    ap.add_argument("--quiet-t-end", type=float, default=10.0)
    ap.add_argument("--no-seeded", action="store_true")
    ap.add_argument("--laws", nargs="*", default=list(LAWS), choices=list(LAWS))
    args = ap.parse_args()
    args.cache.mkdir(parents=True, exist_ok=True)
    res = dict(scan={n: ps.cached(args.cache, dict(scan=c, n=ps.N_FINE, modes=ps.MODES), lambda c=c: ps.scan_one(c))
                     for n, c in SCANS.items()})
    res["quiet_t_end"] = args.quiet_t_end
    res["quiet"] = quiet(args.cache, args.quiet_t_end)
    if not args.no_seeded:
        res["seeded"] = [seeded(args.cache, args.modes, s, args.t_end, n) for n in args.laws for s in args.seeds]
        res["scene_theory"] = {n: {m: scene_theory(m, LAWS[n][0]) for m in args.modes} for n in args.laws}
    res["shear"] = {n: shear_estimate(LAWS[n][0], args.modes) for n in args.laws}
    OUT.mkdir(exist_ok=True)
    (OUT / "quiet_hex.json").write_text(json.dumps(res, indent=1))
    write_md(res, OUT / "quiet_hex.md")
    print((OUT / "quiet_hex.md").read_text())


if __name__ == "__main__":
    main()
