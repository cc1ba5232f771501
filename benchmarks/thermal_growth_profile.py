"""Route (d) on the running interface's own equilibrium: the theory's slope on the profile the grid sees (issue 16).

``thermal_tension`` turns the labels' Δγ² of ``liquid_start``'s seeded thermal runs into σ through
S_m = dΔγ²/dσ of ``diffuse_compressible`` on the scene's *nominal* tanh (y_size 0.5). The grid does
not see that tanh: it sees the particles' density deposited through TSC. Here the theory is built
on what the grid sees, read from ``liquid_start``'s cache (no new runs):

* **Measured equilibrium** (per T and physics none / χ = 0 / law, five thermal draws, the unseeded
  thermostat-free runs at t = ``TIMES``, every unit; t = 0 is the equilibrated state): the row mean
  of the deposited density ρ_dep(y) (``diagnostics.deposited_density_profile``, the scheme's TSC,
  continuous in y, equal to ``interp.deposit``'s row means at the nodes); the two labels'
  particle-binned densities (0.25-cell bins; light = loaded below y_int); the kinetic temperature
  per 1-cell bin (2-cell band means removed, as ``liquid_start``); B_z²/8π at the nodes (the
  equilibrated states; the runs store no B); and the pair pressure Π = (ρ/4)⟨Σ_q a r F⟩ of each
  bulk (``surface_tension.particle_virials``, equilibrated states).
* **Theory on it** (chosen before computing σ; the reasons are in docs/sweeps-and-fits.md
  #growth-profile): ``diffuse_compressible`` with ``profile = TabulatedProfile`` of ρ_dep (0.05-cell
  table), the scene's own EOS (γ 5/3, ρ0 = the nominal mean 7.5056, p0 = ρ0/γ), g 0.1, L_y 32,
  n = 256, and ``pm_top`` such that the theory's B_z²/8π is the measured one plus Π over the heavy
  bulk (rows 20–28): the pair pressure enters the balance as the extra pressure it is, and its
  compressibility through the theory's index-2 B_z term (Π ∝ ρ^2 in mean field; measured index
  below). nT (≤ 0.01) is left out. (i) γ at σ = 0 of each physics' profile against its measured
  rate (``thermal_tension``'s common-window rates, mean over draws). (ii) S_m two ways: **A** the
  secant of ``diffuse_compressible`` at σ 0 → 0.05 on the law's profile (σ spread over ρ_dep'/[ρ],
  the brief's recipe); **B** first order in σ, S = k² Σ_j w_j ξ_j² / Σ ρ|ξ|² on the law's σ = 0
  eigenmode, with w the labels' measured tension density (``thermal_tension``'s virial profiles,
  law − χ 0 at g 10⁻⁶, shifted to the label crossing of these runs): where the direct pair force
  puts the tension. (iii) σ = (Δγ²_labels + γ0²(law profile) − γ0²(χ 0 profile)) / S per draw
  (the two profiles' own σ = 0 difference removed), mean ± s.e. over the draws, weighted over m.
  The reading fixed before any σ was computed: slope B with the profile correction (the labels'
  force is a direct pair force, so its tension sits at the label interface, not on the grid's
  smoothed ρ'); A, and both without the correction, are shown beside it.

Units: cells Δ, c_s, Δ/c_s; ρ particles/cell; T and pressures c_s² (per unit mass) and
(particles/cell) c_s²; γ in c_s/Δ; σ in (particles/cell) c_s² Δ.

Usage: ``python benchmarks/thermal_growth_profile.py [--cache /tmp/liquid_start] [--pressure-filter
compensated] [--law-chi X]``; writes ``benchmarks/results/thermal_growth_profile{,_filtered}{,_chiX}.{md,json,png}``. Needs the cache that
``python benchmarks/thermal_tension.py --only growth`` (via ``liquid_start.production``) fills, and
``benchmarks/results/thermal_tension.json``. About 25 min on two shared cores (load 5–7), nearly all of
it in the 1140 deposited profiles (t = 0–37 of 30 runs).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import pathlib
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).parent))
import direct_swings as ds  # noqa: E402,F401  (sets jax_enable_x64)
import liquid_start as ls  # noqa: E402
import pair_sigma_scene as ps  # noqa: E402
import quiet_hex as qh  # noqa: E402

from jaxpic.diagnostics import deposited_density_profile  # noqa: E402
from jaxpic.theory import TabulatedProfile, TanhProfile, diffuse_compressible  # noqa: E402

OUT = pathlib.Path(__file__).parent / "results"
TEMPS, PHYS, DRAWS, MODES = (3e-4, 1e-3), ("none", "chi0", "law"), (0, 1, 2, 3, 4), (2, 3, 4)
LAW_SOURCE = "law"  # the cached physics read as "law" (``--law-chi X``: ``chiX``, thermal_tension's)
TIMES = tuple(range(0, 21))  # unseeded snapshots averaged (every unit; the growth windows start at 0)
CORR_TIMES = tuple(range(0, 36, 5))  # the draws' mean profile's instantaneous correction, for its drift
T_ALL = 37  # the latest end of thermal_tension's fit windows: ρ_dep(t) kept to here, for the window-weighted variant
LX, LY, YI, G = float(qh.SCENE["nx"]), float(qh.SCENE["ny"]), float(qh.SCENE["y_int"]), float(qh.SCENE["g"])
Y_FINE = np.linspace(0.0, LY, 641)  # 0.05-cell table of ρ_dep
NODE = 20  # Y_FINE[::NODE] are the grid nodes
LABEL_EDGES = np.arange(0.0, LY + 0.125, 0.25)
T_EDGES = np.arange(0.0, LY + 0.5, 1.0)
BULK = {"light": (4.0, 12.0), "heavy": (20.0, 28.0)}
HEAVY_ROWS = np.arange(20, 29)
N, SIGMA_SECANT = ps.N_FINE, 0.05
RHO0 = ps.fluid_kw(qh.CFG)["rho0"]
GAMMA = ps.GAMMA
CACHE_HINT = ("python benchmarks/liquid_start.py && python benchmarks/thermal_tension.py --only growth "
              "(liquid_start's equilibrated states and unseeded runs, draws 0–4 at T 3e-4 and 1e-3)")


def _source(phys):
    return LAW_SOURCE if phys == "law" else phys


def _run_key(phys, T, rng):
    return dict(kind="run", phys=_source(phys), T=T, t_eq=ls.T_EQ, mode=2, amp=0.0, t_run=ls.T_RUN, every=ls.EVERY,
                **({"rng": rng} if rng else {}))


def _eq_key(phys, T, rng):
    return dict(kind="eq", phys=_source(phys), T=T, t_eq=ls.T_EQ, rng=rng, every=ls.EVERY, band=ls.BAND)


def need(cache, temps, tension):
    """Fail with the cache and the command that fills it if any needed run is absent."""
    missing = [f for T in temps for w in PHYS for n in DRAWS
               for f in (ls._file(cache, _run_key(w, T, n)), ls._file(cache, _eq_key(w, T, n))) if not f.exists()]
    if missing:
        raise SystemExit(f"{len(missing)} cached runs missing from {cache} (first: {missing[0].name}); "
                         f"fill it with: {CACHE_HINT}")
    if not (OUT / tension).exists():
        raise SystemExit(f"{OUT / tension} missing; write it with: python benchmarks/thermal_tension.py")


def temperature_profile(x, v):
    """½⟨|v − band mean|²⟩ per 1-cell bin (2-cell row bands' means removed), c_s²."""
    w = np.array(v, np.float64)
    b = ls.bands(x[:, 1])
    for i in np.unique(b):
        s = b == i
        w[s] -= w[s].mean(axis=0)
    e = 0.5 * np.sum(w**2, axis=1)
    n = np.histogram(x[:, 1], T_EDGES)[0]
    return np.histogram(x[:, 1], T_EDGES, weights=e)[0] / np.maximum(n, 1)


def pair_pressure(phys, x):
    """Π of each bulk: (ρ/4) ⟨Σ_q a_pq r F⟩ over its particles, (particles/cell) c_s²."""
    from jaxpic import surface_tension as st

    if phys == "none":
        return {k: 0.0 for k in BULK}
    sc = ls.scene(_source(phys))
    sp = None if sc.state.species is None else np.asarray(sc.state.species)
    vir = st.particle_virials(sc.config, sc.params, x, sp)
    out = {}
    for k, (a, b) in BULK.items():
        s = (x[:, 1] > a) & (x[:, 1] < b)
        out[k] = float(s.sum() / (LX * (b - a)) / 4.0 * vir[s].mean())
    return out


def measure(cache, T, phys):
    """The x- and time-averaged equilibrium of ``phys`` at T (module docstring), per draw and mean."""
    per = []
    for n in DRAWS:
        r = dict(np.load(ls._file(cache, _run_key(phys, T, n))))
        eq = dict(np.load(ls._file(cache, _eq_key(phys, T, n)), allow_pickle=True))
        light = eq["x0"][:, 1] < YI
        idx = [int(np.argmin(np.abs(r["t"] - t))) for t in TIMES]
        rho_t = np.array([np.asarray(deposited_density_profile(x[:, 1], Y_FINE, LX, LY, "tsc")) for x in r["x"][: T_ALL + 1]])
        rho = rho_t[idx]
        lab = np.array([[np.histogram(r["x"][i][sel, 1], LABEL_EDGES)[0] / (LX * 0.25) for sel in (light, ~light)]
                        for i in idx])
        temp = np.array([temperature_profile(r["x"][i], r["v"][i]) for i in idx])
        pm = (eq["b"][0] ** 2 / (8 * math.pi)).mean(axis=0)
        per.append(dict(rho_t=rho_t, rho=rho.mean(axis=0), rho_early=rho[:6].mean(axis=0), rho_late=rho[-6:].mean(axis=0),
                        labels=lab.mean(axis=0), temp=temp.mean(axis=0), pm=pm, pair=pair_pressure(phys, eq["x"])))
    mean = {k: np.mean([q[k] for q in per], axis=0) for k in ("rho", "rho_early", "rho_late", "labels", "temp", "pm")}
    mean["pair"] = {k: float(np.mean([q["pair"][k] for q in per])) for k in BULK}
    return per, mean


def shape_numbers(rho):
    """Centre (ρ at the mean of the bulks), 10–90 % rise and the equivalent tanh y_size (ΔΡ/2 max ρ') of a profile on Y_FINE."""
    lo = rho[(Y_FINE > 8) & (Y_FINE < 12)].mean()
    hi = rho[(Y_FINE > 20) & (Y_FINE < 24)].mean()
    f = (rho - lo) / (hi - lo)
    win = (Y_FINE > 12) & (Y_FINE < 20)
    cross = lambda q: float(np.interp(q, np.maximum.accumulate(f[win]), Y_FINE[win]))  # noqa: E731
    return dict(centre=cross(0.5), rise_10_90=cross(0.9) - cross(0.1),
                y_size_equiv=float((hi - lo) / (2 * np.max(np.gradient(rho, Y_FINE)))), rho_lo=float(lo), rho_hi=float(hi))


def smoothed(rho):
    """ρ_dep convolved once more with the TSC kernel (the gather's view of node fields), walls mirrored."""
    h = Y_FINE[1] - Y_FINE[0]
    d = np.arange(-1.5, 1.5 + h / 2, h)
    from jaxpic.interp import Shape, shape_weight

    w = np.array(shape_weight(d, Shape.TSC))
    w = w / w.sum()
    m = len(d) // 2
    ext = np.concatenate([rho[m:0:-1], rho, rho[-2:-m - 2:-1]])
    return np.convolve(ext, w, mode="valid")


def theory_kw(pm_top):
    return dict(pm_top=pm_top, gamma=GAMMA, rho0=RHO0, p0=RHO0 / GAMMA, n=N)


def match_pm_top(rho, pm_meas, pair):
    """pm_top at which the theory's B_z²/8π on ``rho`` equals the measured one plus the pair pressure Π
    over the heavy bulk's rows (least squares; the theory's pm is pm_top + a fixed profile)."""
    from jaxpic.theory import magnetohydrostatic_equilibrium

    e = magnetohydrostatic_equilibrium(TabulatedProfile(Y_FINE, rho), G, LY, n=int(LY), **{k: v for k, v in theory_kw(0.0).items() if k != "n"})
    target = pm_meas[HEAVY_ROWS] + pair["heavy"]
    pm_top = float(np.mean(target - e.pm[HEAVY_ROWS]))
    e = magnetohydrostatic_equilibrium(TabulatedProfile(Y_FINE, rho), G, LY, n=int(LY), **{k: v for k, v in theory_kw(pm_top).items() if k != "n"})
    return pm_top, e


def modes(rho, k, pm_top, sigma=0.0, nodes=False):
    """``diffuse_compressible`` on the table ``rho`` (on Y_FINE), or (``nodes``) on its node values alone,
    linearly interpolated: the density as the grid holds it."""
    prof = TabulatedProfile(Y_FINE[::NODE], rho[::NODE]) if nodes else TabulatedProfile(Y_FINE, rho)
    return diffuse_compressible(k, G, prof, LY, sigma=sigma, **theory_kw(pm_top))


def first_order_slope(md, weight_cdf):
    """S = dΔγ²/dσ = k² Σ_j w_j ξ_j² / Σ ρ|ξ|², first order in σ on the σ = 0 mode ``md``: a tension
    density s = σ w adds ½k²∫ s ξ_y² to the energy; w_j is its share in node j's cell, from its
    cumulative share ``weight_cdf(y)`` below y. With w = ρ'/[ρ] it is ``diffuse_compressible``'s own σ."""
    y, xi, X = md.y, md.xi_y, md.xi_x
    h = y[1] - y[0]
    rho_n = md.equilibrium.rho
    rho_m = np.interp(md.y_mid, y, rho_n)
    w = weight_cdf(y[1:-1] + h / 2) - weight_cdf(y[1:-1] - h / 2)
    ke = h * (np.sum(rho_n[1:-1] * xi[1:-1] ** 2) + np.sum(rho_m * X**2))
    return md.k**2 * float(np.sum(w * xi[1:-1] ** 2)) / ke


def tension_weight(virial, T, y_label_runs):
    """Cumulative share of the labels' tension below y (the virial profiles law − χ 0 at g 1e-6 and T,
    summed over |y − y_L| ≤ 5, shifted so that their y_L sits at the runs' label crossing)."""
    got = {("law" if v["phys"] == LAW_SOURCE else v["phys"]): v for v in virial if v["T"] == T and v["g"] == 1e-6}
    y = np.asarray(got["law"]["profile"]["y"])
    s = np.asarray(got["law"]["profile"]["aniso"]) - np.asarray(got["chi0"]["profile"]["aniso"])
    y_l = got["law"]["y_label"]
    keep = np.abs(y - y_l) <= 5.0
    s = np.where(keep, s, 0.0)
    edges = np.concatenate([y - 0.125, [y[-1] + 0.125]]) + (y_label_runs - y_l)
    cdf = np.concatenate([[0.0], np.cumsum(s)]) / s.sum()
    return (lambda q: np.interp(q, edges, cdf)), dict(y=(y + y_label_runs - y_l).tolist(), s=s.tolist(), sigma=float(s.sum()))


def label_crossing(lab):
    c = 0.5 * (LABEL_EDGES[1:] + LABEL_EDGES[:-1])
    f = lab[0] / np.maximum(lab[0] + lab[1], 1e-12)
    sel = (c > YI - 3) & (c < YI + 3)
    return float(np.interp(0.5, f[sel][::-1], c[sel][::-1]))


def window_profile(rho_t, window):
    """ρ_dep(t) averaged with the weight (t − t0)(t1 − t) of a least-squares slope of ln a over the fit
    window [t0, t1]: the profile whose σ = 0 rate that slope reads, to first order in its drift."""
    t = np.arange(len(rho_t), dtype=float)
    w = np.clip((t - window[0]) * (window[1] - t), 0.0, None)
    return np.sum(w[:, None] * rho_t, axis=0) / np.sum(w)


def se(v):
    v = np.asarray(v, float)
    return float(np.std(v, ddof=1) / math.sqrt(len(v)))


def weighted(rows, key):
    v = np.array([r[key][0] for r in rows])
    e = np.array([r[key][1] for r in rows])
    w = 1 / e**2
    mu = float(np.sum(w * v) / np.sum(w))
    return dict(mean=mu, err=float(1 / math.sqrt(np.sum(w))), chi2_dof=float(np.sum(w * (v - mu) ** 2) / (len(v) - 1)))


def analyse(cache, T, tension, growth):
    meas = {w: measure(cache, T, w) for w in PHYS}
    mean = {w: meas[w][1] for w in PHYS}
    pm_top, eqs = {}, {}
    for w in PHYS:
        pm_top[w], eqs[w] = match_pm_top(mean[w]["rho"], mean[w]["pm"], mean[w]["pair"])
    y_lab = label_crossing(mean["law"]["labels"])
    cdf, s_prof = tension_weight(tension, T, y_lab)
    rates = {r["m"]: r for r in growth["rows"]}
    pl = mean["law"]["pair"]
    index = math.log(pl["heavy"] / pl["light"]) / math.log(qh.RHO2 / qh.RHO1)  # Π ∝ ρ^index between the bulks
    dk = 2.0 * pl["heavy"]  # the c² test: the heavy bulk's whole K_Π ≈ 2Π counted twice, everywhere
    law = mean["law"]["rho"]
    jump = law[-1] - law[0]
    rows = []
    for m in MODES:
        k = 2 * math.pi * m / LX
        g0 = {w: modes(mean[w]["rho"], k, pm_top[w]).interface_gamma for w in PHYS}
        g0_nodes = {w: modes(mean[w]["rho"], k, pm_top[w], nodes=True).interface_gamma for w in PHYS}
        g0_smooth = {w: modes(smoothed(mean[w]["rho"]), k, pm_top[w]).interface_gamma for w in PHYS}
        nominal = diffuse_compressible(k, G, TanhProfile(qh.RHO1, qh.RHO2, YI, 0.5), LY, **theory_kw(qh.SCENE["pm_top"]))
        md = modes(law, k, pm_top["law"])
        md_nodes = modes(law, k, pm_top["law"], nodes=True)
        c2 = modes(law, k, pm_top["law"] + 0.5 * dk)  # rc2 = γp + 2pm raised by dk everywhere
        slope = dict(nominal=rates[m]["slope"],
                     A=(md.interface_gamma2 - modes(law, k, pm_top["law"], SIGMA_SECANT).interface_gamma2) / SIGMA_SECANT,
                     A_first_order=first_order_slope(md, lambda q: (np.interp(q, Y_FINE, law) - law[0]) / jump),
                     B=first_order_slope(md, cdf), B_nodes=first_order_slope(md_nodes, cdf), B_c2=first_order_slope(c2, cdf))
        draws = []
        for q in rates[m]["draws"]:
            n = q["draw"]
            corr = {v: modes(meas["law"][0][n]["rho"], k, pm_top["law"], nodes=v).interface_gamma2
                    - modes(meas["chi0"][0][n]["rho"], k, pm_top["chi0"], nodes=v).interface_gamma2 for v in (False, True)}
            win = (q["window"][0], min(q["window"][1], T_ALL))
            corr_w = (modes(window_profile(meas["law"][0][n]["rho_t"], win), k, pm_top["law"]).interface_gamma2
                      - modes(window_profile(meas["chi0"][0][n]["rho_t"], win), k, pm_top["chi0"]).interface_gamma2)
            draws.append(dict(draw=n, window=list(win), labels=q["labels"], profile_corr=corr[False],
                              profile_corr_nodes=corr[True], profile_corr_window=corr_w, measured=q["common"]))
        lab = np.array([d["labels"] for d in draws])
        corr = np.array([d["profile_corr"] for d in draws])
        corr_nodes = np.array([d["profile_corr_nodes"] for d in draws])
        corr_window = np.array([d["profile_corr_window"] for d in draws])
        rt = {w: np.mean([q["rho_t"] for q in meas[w][0]], axis=0) for w in ("chi0", "law")}
        corr_t = [[t, modes(rt["law"][t], k, pm_top["law"]).interface_gamma2 - modes(rt["chi0"][t], k, pm_top["chi0"]).interface_gamma2]
                  for t in CORR_TIMES]
        meas_g = {w: (float(np.mean([d["measured"][w] for d in draws])), se([d["measured"][w] for d in draws])) for w in PHYS}
        scale = meas_g["chi0"][0] ** 2 / g0["chi0"] ** 2  # the theory's σ = 0 γ² against the measured one
        out = dict(m=m, k=k, gamma0=g0, gamma0_nodes=g0_nodes, gamma0_smoothed=g0_smooth, gamma0_nominal=nominal.interface_gamma,
                   gamma0_c2=c2.interface_gamma, gamma_measured=meas_g, slope=slope, labels=(float(lab.mean()), se(lab)),
                   profile_corr=(float(corr.mean()), se(corr)), profile_corr_nodes=(float(corr_nodes.mean()), se(corr_nodes)),
                   profile_corr_window=(float(corr_window.mean()), se(corr_window)), corr_t=corr_t,
                   gamma2_scale=scale, draws=draws)
        for tag, num, sl in (("nominal_uncorrected", lab, slope["nominal"]), ("A_uncorrected", lab, slope["A"]),
                             ("B_uncorrected", lab, slope["B"]), ("A", lab + corr, slope["A"]), ("B", lab + corr, slope["B"]),
                             ("B_nodes", lab + corr_nodes, slope["B_nodes"]), ("B_scaled", lab + scale * corr, slope["B"]),
                             ("B_window", lab + corr_window, slope["B"])):
            out[f"sigma_{tag}"] = (float(num.mean() / sl), se(num) / sl)
        rows.append(out)
    summary = {tag: weighted(rows, f"sigma_{tag}") for tag in
               ("nominal_uncorrected", "A_uncorrected", "B_uncorrected", "A", "B", "B_nodes", "B_scaled", "B_window")}
    prof = {}
    for w in PHYS:
        q = mean[w]
        step = np.where(eqs[w].y > y_lab, q["pair"]["heavy"], q["pair"]["light"])
        prof[w] = dict(shape=shape_numbers(q["rho"]), shape_early=shape_numbers(q["rho_early"]),
                       shape_late=shape_numbers(q["rho_late"]), shape_smoothed=shape_numbers(smoothed(q["rho"])),
                       pm_top=pm_top[w], pair=q["pair"],
                       pm_residual_rms=float(np.sqrt(np.mean((eqs[w].pm - q["pm"] - step)[1:-1] ** 2))),
                       rho=q["rho"].tolist(), labels=q["labels"].tolist(), temp=q["temp"].tolist(),
                       pm=q["pm"].tolist(), pm_theory=eqs[w].pm.tolist(),
                       rise_t=[shape_numbers(u)["rise_10_90"] for u in np.mean([d["rho_t"] for d in meas[w][0]], axis=0)])
    xi = modes(law, 2 * math.pi * 4 / LX, pm_top["law"])
    return dict(T=T, y_label=y_lab, pair_index=index, dK_test=dk, profiles=prof, tension=s_prof, rows=rows,
                summary=summary, mode4=dict(y=xi.y.tolist(), xi_y=xi.xi_y.tolist()))


def plot(res, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(2, 3, figsize=(16, 8))
    r = res[0]
    tanh = TanhProfile(qh.RHO1, qh.RHO2, YI, 0.5)
    a = ax[0, 0]
    for w, c in zip(PHYS, ("0.5", "C0", "C3")):
        a.plot(Y_FINE, r["profiles"][w]["rho"], color=c, label=f"deposited ρ, {w}")
        a.plot(Y_FINE[::NODE], np.asarray(r["profiles"][w]["rho"])[::NODE], "o", color=c, ms=3)
    a.plot(Y_FINE, tanh(Y_FINE), "k--", label="nominal tanh, y_size 0.5")
    cen = 0.5 * (LABEL_EDGES[1:] + LABEL_EDGES[:-1])
    lab = np.asarray(r["profiles"]["law"]["labels"])
    a.step(cen, lab[0], where="mid", color="C2", lw=0.8, label="law: light label, binned 0.25")
    a.step(cen, lab[1], where="mid", color="C1", lw=0.8, label="law: heavy label")
    a.set(xlim=(12, 20), xlabel="y (cells)", ylabel="ρ (particles/cell)", title=f"density, T = {r['T']:g} (dots: grid nodes)")
    a.legend(fontsize=7)
    a = ax[0, 1]
    y = np.arange(int(LY) + 1)
    for w, c in zip(PHYS, ("0.5", "C0", "C3")):
        q = r["profiles"][w]
        a.plot(y, q["pm"], color=c, label=f"measured B_z²/8π, {w}")
        step = np.where(y > r["y_label"], q["pair"]["heavy"], q["pair"]["light"])
        a.plot(y, np.asarray(q["pm_theory"]) - step, "--", color=c, label=f"theory pm − Π, {w}")
    a.set(xlabel="y (cells)", ylabel="(particles/cell) c_s²", title="magnetic pressure: grid vs theory on ρ_dep")
    a.legend(fontsize=7)
    a = ax[1, 0]
    tc = 0.5 * (T_EDGES[1:] + T_EDGES[:-1])
    for q, ls_ in zip(res, ("-", "--")):
        for w, c in zip(PHYS, ("0.5", "C0", "C3")):
            a.plot(tc, np.asarray(q["profiles"][w]["temp"]) / q["T"], ls_, color=c, label=f"{w}, T = {q['T']:g}")
    a.set(xlabel="y (cells)", ylabel="kinetic T / T set", title="temperature, t = 0–20 of the unseeded runs")
    a.legend(fontsize=7, ncol=2)
    a = ax[1, 1]
    law = np.asarray(r["profiles"]["law"]["rho"])
    a.plot(Y_FINE, np.gradient(law, Y_FINE) / (law[-1] - law[0]), "C3", label="ρ_dep′/[ρ], law (slope A)")
    a.plot(Y_FINE, tanh.drho(Y_FINE) / (qh.RHO2 - qh.RHO1), "k--", label="nominal ρ′/[ρ]")
    t = r["tension"]
    a.step(t["y"], np.asarray(t["s"]) / t["sigma"] / 0.25, where="mid", color="C2", label="labels' tension density s/σ (slope B)")
    m4 = r["mode4"]
    a.plot(m4["y"], np.asarray(m4["xi_y"]) ** 2, "C0", label="ξ_y² of m = 4 (law, σ = 0)")
    a.set(xlim=(12, 20), xlabel="y (cells)", ylabel="1/cell", title="where σ acts, and the mode")
    a.legend(fontsize=7)
    a = ax[0, 2]
    for q, ls_ in zip(res, ("-", "--")):
        for w, c in zip(PHYS, ("0.5", "C0", "C3")):
            a.plot(range(T_ALL + 1), q["profiles"][w]["rise_t"], ls_, color=c, label=f"{w}, T = {q['T']:g}")
    a.axvspan(TIMES[0], TIMES[-1], color="0.9")
    a.set(xlabel="t (c_s/Δ units after the equilibration)", ylabel="10–90 % rise of ρ_dep (cells)",
          title="the deposited step over the growth window (grey: averaged)")
    a.legend(fontsize=7, ncol=2)
    a = ax[1, 2]
    a.axhline(0.0, color="0.7", lw=0.5)
    for q, ls_ in zip(res, ("-", "--")):
        for row, c in zip(q["rows"], ("C0", "C1", "C3")):
            t, v = np.asarray(row["corr_t"]).T
            a.plot(t, v * 1e4, ls_ + "o", color=c, ms=3, label=f"m = {row['m']}, T = {q['T']:g}")
    a.set(xlabel="t", ylabel="γ0²(law ρ_dep) − γ0²(χ 0 ρ_dep) (1e-4)", title="the σ = 0 profile correction, instantaneous")
    a.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=100)


def write_md(res, path):
    e4 = lambda v: f"{v[0] * 1e4:+.2f} ± {v[1] * 1e4:.2f}"  # noqa: E731
    pm = lambda v: f"{v[0]:.4f} ± {v[1]:.4f}"  # noqa: E731
    L = ["# Route (d) on the measured equilibrium (issue 16)", "",
         f"Generated by `{res['command']}` (load average at start {res['loadavg']}; see the script's docstring). "
         f"Equilibrium: x- and time-averaged over t = {TIMES[0]}–{TIMES[-1]} of the five unseeded thermostat-free runs "
         "of each physics (liquid_start's cache). Theory: `diffuse_compressible` on `TabulatedProfile` of the "
         f"TSC-deposited density, n = {N}, γ 5/3, ρ0 {RHO0:.4f}, p0 ρ0/γ, g {G:g}, pm_top matched to the measured "
         "B_z²/8π plus the pair pressure over rows 20–28.", ""]
    for r in res["temps"]:
        L += [f"## T = {r['T']:g}", "",
              f"**Profiles** (label crossing of the law's particles y_L = {r['y_label']:.2f}; pair pressure "
              f"index between the bulks {r['pair_index']:.3f}):", "",
              "| physics | centre | 10–90 % rise (t 0–5, 15–20) | tanh-equivalent y_size | TSC-smoothed again: rise | pair Π light, heavy | pm_top | rms(pm_theory − Π − pm_measured) |",
              "|---|---|---|---|---|---|---|---|"]
        for w, q in r["profiles"].items():
            L.append(f"| {w} | {q['shape']['centre']:.3f} | {q['shape']['rise_10_90']:.2f} ({q['shape_early']['rise_10_90']:.2f}, "
                     f"{q['shape_late']['rise_10_90']:.2f}) | {q['shape']['y_size_equiv']:.2f} | {q['shape_smoothed']['rise_10_90']:.2f} | "
                     f"{q['pair']['light']:.3f}, {q['pair']['heavy']:.3f} | {q['pm_top']:.3f} | {q['pm_residual_rms']:.3f} |")
        L += ["", "Nominal tanh (y_size 0.5): centre 16, rise 1.10, y_size 0.5.", "",
              "**σ = 0 rates** (theory on each physics' own profile: continuous ρ_dep; its node values alone; smoothed "
              "once more; the nominal tanh; c² test: ρc² + 2Π_heavy everywhere, law) against the measured rates "
              "(thermal_tension's common windows, mean ± s.e. over the draws):", "",
              "| m | none: measured; theory ρ_dep, nodes, smoothed | χ 0: measured; theory ρ_dep, nodes, smoothed | law: measured; theory ρ_dep | nominal | c² test |",
              "|---|---|---|---|---|---|"]
        for q in r["rows"]:
            g, gm = q["gamma0"], q["gamma_measured"]
            L.append(f"| {q['m']} | {pm(gm['none'])}; {g['none']:.4f}, {q['gamma0_nodes']['none']:.4f}, {q['gamma0_smoothed']['none']:.4f} | "
                     f"{pm(gm['chi0'])}; {g['chi0']:.4f}, {q['gamma0_nodes']['chi0']:.4f}, {q['gamma0_smoothed']['chi0']:.4f} | "
                     f"{pm(gm['law'])}; {g['law']:.4f} | {q['gamma0_nominal']:.4f} | {q['gamma0_c2']:.4f} |")
        L += ["", "**Slopes and σ** (S in (c_s/Δ)² per σ unit; Δγ² in 1e-4; profile correction "
              "γ0²(law profile) − γ0²(χ 0 profile) per draw, continuous and node-sampled; σ = (Δγ² + corr)/S, "
              "mean ± s.e. over the draws):", "",
              "| m | S nominal | S A (secant; first order) | S B (nodes; c² test) | Δγ² labels | corr (nodes; window-weighted) | σ nominal, uncorrected | σ B uncorrected | σ A | **σ B** | σ B nodes | σ B, corr × γ²meas/γ²theory | σ B, window-weighted corr |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
        for q in r["rows"]:
            s = q["slope"]
            L.append(f"| {q['m']} | {s['nominal']:.5f} | {s['A']:.5f}; {s['A_first_order']:.5f} | {s['B']:.5f} ({s['B_nodes']:.5f}; {s['B_c2']:.5f}) | "
                     f"{e4(q['labels'])} | {e4(q['profile_corr'])} ({e4(q['profile_corr_nodes'])}; {e4(q['profile_corr_window'])}) | {pm(q['sigma_nominal_uncorrected'])} | "
                     f"{pm(q['sigma_B_uncorrected'])} | {pm(q['sigma_A'])} | **{pm(q['sigma_B'])}** | {pm(q['sigma_B_nodes'])} | "
                     f"{pm(q['sigma_B_scaled'])} (×{q['gamma2_scale']:.2f}) | {pm(q['sigma_B_window'])} |")
        L += ["", "Instantaneous correction of the draws' mean profiles, γ0²(law) − γ0²(χ 0) in 1e-4 at t = "
              + ", ".join(str(t) for t in CORR_TIMES) + ": " + "; ".join(
                  f"m = {q['m']}: " + ", ".join(f"{c * 1e4:+.2f}" for _, c in q["corr_t"]) for q in r["rows"])
              + ". 10–90 % rise of the mean ρ_dep at t = 0, 10, 20, 30: " + "; ".join(
                  f"{w} " + ", ".join(f"{p_['rise_t'][t]:.2f}" for t in (0, 10, 20, 30)) for w, p_ in r["profiles"].items()) + "."]
        L += ["", "Weighted over m (χ²/dof): " + "; ".join(f"{k} {v['mean']:.4f} ± {v['err']:.4f} ({v['chi2_dof']:.2f})"
                                                         for k, v in r["summary"].items()) + ".", ""]
    path.write_text("\n".join(L) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cache", type=pathlib.Path, default=pathlib.Path("/tmp/liquid_start"))
    ap.add_argument("--pressure-filter", default="none",
                    help="the scene's pressure_filter of the cached runs (thermal_tension's --pressure-filter and its "
                         "cache): reads thermal_tension_filtered.json, the temperatures it has growth for, and "
                         "writes thermal_growth_profile_filtered.*")
    ap.add_argument("--law-chi", type=float, default=None,
                    help="read the law at this χ (thermal_tension's --law-chi runs: its _virial and _growth "
                         "results files) in place of χ 2; outputs tagged _chiX")
    args = ap.parse_args()
    tag = "" if args.pressure_filter == "none" else "_filtered"
    if tag:
        qh.SCENE["pressure_filter"] = args.pressure_filter  # the scenes of ls.scene (bulk pair pressures)
    if args.law_chi is None:
        tt = json.loads((OUT / f"thermal_tension{tag}.json").read_text()) if (OUT / f"thermal_tension{tag}.json").exists() else None
    else:
        global LAW_SOURCE
        LAW_SOURCE = f"chi{args.law_chi:g}"
        ls.PHYS[LAW_SOURCE] = dict(law=True, over=dict(sr_cross=args.law_chi))
        parts = [json.loads((OUT / f"thermal_tension_{only}{tag}_{LAW_SOURCE}.json").read_text()) for only in ("virial", "growth")]
        tt = dict(virial=parts[0]["virial"], growth=parts[1]["growth"])
        tag += f"_{LAW_SOURCE}"
    temps = TEMPS if not tag or tt is None else tuple(g["T"] for g in tt["growth"])
    need(args.cache, temps, f"thermal_tension{tag}.json" if args.law_chi is None else f"thermal_tension_growth{tag.replace('_' + LAW_SOURCE, '')}_{LAW_SOURCE}.json")
    res = dict(command="python benchmarks/thermal_growth_profile.py " + " ".join(sys.argv[1:]),
               loadavg=" ".join(f"{v:.2f}" for v in os.getloadavg()), temps=[])
    for T in temps:
        growth = next(g for g in tt["growth"] if g["T"] == T)
        res["temps"].append(analyse(args.cache, T, tt["virial"], growth))
        print("T", T, {k: round(v["mean"], 4) for k, v in res["temps"][-1]["summary"].items()}, flush=True)
    (OUT / f"thermal_growth_profile{tag}.json").write_text(json.dumps(res, indent=1, default=float))
    write_md(res, OUT / f"thermal_growth_profile{tag}.md")
    plot(res["temps"], OUT / f"thermal_growth_profile{tag}.png")
    print((OUT / f"thermal_growth_profile{tag}.md").read_text())


if __name__ == "__main__":
    main()
