"""The thermal interface's own σ, by the virial route and by the growth, on liquid_start's scene (issue 16).

``liquid_start`` melted ``quiet_hex``'s scene (32 × 32, ρ 4.6188 / 10.392 hex, y_size 0.5, TSC,
direct, ``cubic`` r_eq 1.0, A 0.05, χ 2.0, balanced start) with a thermostat, and found that the
labels (law − χ = 0) then take off about half the Δγ² of the static σ. Is that the thermal
interface's own smaller σ? Two readings of σ at each T:

* **Virial route** (``virial``): the scene (law χ 2, χ 0, and χ 1 as a check of the labels' term's
  linearity in χ), built at gravity ``g`` (0: the scene's own balance rebuilt without gravity, a
  flat, *stable* interface; 0.1: the RT scene itself, whose interface is unstable and roughens
  from the thermal noise), loaded, given thermal velocities and equilibrated ``T_EQ`` units with
  ``liquid_start``'s thermostat (every 10 steps, 2-cell row bands: band mean removed, rescaled to
  T), then run ``T_AVG`` more units with the thermostat kept on. Every 10 steps (before the
  rescale) ``surface_tension.pressure_anisotropy_profile`` gives the kinetic and pair parts of
  ∫(P_N − P_T) dy in 0.25-cell bins (band-mean velocity removed first, as the thermostat removes
  it); σ is their sum over the slab |y − y_L| ≤ h (y_L: where the light-label fraction crosses
  ½; h = 3, 5, 7 cells), its time average with the error of 5-unit block means
  (std/√n_blocks), and the same sum over bulk slabs of the same width 2h = 6 (light 4.5–10.5,
  heavy 21.5–27.5: the bulk's own anisotropy, which a liquid should not have). The labels' σ is
  σ(law) − σ(χ 0) (errors added in quadrature). Alongside: the interface's width (10–90 % of the
  light-label fraction, cells) over time, and the mean-field σ of the *measured* profiles
  (ρ⁽²⁾ = Σ a_ij ρ_i ρ_j of the two labels' time-averaged densities, the Kirkwood–Buff integral
  of ``surface_tension.virial_sigma_mean_field`` with a diffuse label; the pairs' correlation left
  out), to tell the profile's part from the pair structure's.
* **Growth** (``growth``): ``liquid_start``'s seeded runs (thermostat off after its 10-unit
  equilibration, seed 1e-2, t = 0–45, a(t) the cos(kx) projection of v_y, seeded − unseeded) for
  noise draws 0–4. The window is a rule, not chosen by eye: ``diagnostics.measure_growth`` on the
  no-force run's |a_diff| (its exponential-phase window), and that window used for all three
  physics of the draw and mode (``diagnostics.fit_exponential``'s a e^{γt} + b e^{−γt} over it:
  the velocity seed's cosh-like start is in the model); each run's own ``measure_growth`` rate is
  the second reading, and the common window cut at t = 30 (``T_HEAT``: the unseeded runs' T has
  about tripled by then) the third. The labels' Δγ² = γ²(χ 0) − γ²(law) per draw, mean
  and standard error over draws; σ_growth = Δγ² / S_m with S_m = dΔγ²/dσ of
  ``diffuse_compressible`` for the scene's profile (``pair_sigma_scene.implied_sigma``, the
  secant), and a weighted mean over m.

Units: cells Δ, c_s, Δ/c_s; T in c_s² (per component); σ in (particles/cell) c_s² Δ.

Usage: ``python benchmarks/thermal_tension.py [--cache DIR] [--temps 1e-4 3e-4 1e-3] [--g 1e-6] [--g-check 0.1] [--check-temps 3e-4] [--check-phys law chi0]
[--t-avg 30] [--draws 0 1 2 3 4] [--growth-temps 3e-4 1e-3] [--pressure-filter compensated] [--law-chi X]``; writes
``benchmarks/results/thermal_tension.{json,md}``. Runs cached per key (``.npz``, the growth runs in
``liquid_start``'s cache; ``--cached-only`` uses only the draws already there). On two shared cores
(load ≈ 9) each 40-unit thermostatted virial run of the 7648-particle scene took 27–103 s, and each
growth draw (3 equilibrations, 12 runs to t = 45) about 7 min; the results file's set (11 virial
runs, 10 draws) about 90 min uncached, 4 min cached.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import pathlib
import sys
import time

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).parent))
import direct_swings as ds  # noqa: E402  (sets jax_enable_x64)
import liquid_start as ls  # noqa: E402
import pair_sigma_scene as ps  # noqa: E402
import quiet_hex as qh  # noqa: E402

OUT = pathlib.Path(__file__).parent / "results"
ls.PHYS.setdefault("chi1", dict(law=True, over=dict(sr_cross=1.0)))
T_EQ, T_AVG, BIN, BLOCK, T_HEAT = 10.0, 30.0, 0.25, 5.0, 30.0
LAW_PHYS = "law"  # the labelled physics of the growth route (``--law-chi X``: ``chiX``, the law at χ = X)
HALF = (3.0, 5.0, 7.0)
BULK = {"light": (4.5, 10.5), "heavy": (21.5, 27.5)}
LX, LY, YI = float(qh.SCENE["nx"]), float(qh.SCENE["ny"]), float(qh.SCENE["y_int"])
EDGES = np.arange(0.0, LY + BIN / 2, BIN)


def band_removed(v, y):
    v = np.array(v, np.float64)
    b = ls.bands(y)
    for i in np.unique(b):
        s = b == i
        v[s] -= v[s].mean(axis=0)
    return v


def label_crossing(frac, centres):
    """y where the light-label fraction (1 below, 0 above) falls through ½, and its 10–90 % width."""
    def cross(level):
        i = np.flatnonzero((frac[:-1] >= level) & (frac[1:] < level))
        i = i[np.argmin(np.abs(centres[i] - YI))] if i.size else None
        if i is None:
            return float("nan")
        return float(centres[i] + (frac[i] - level) / (frac[i] - frac[i + 1]) * (centres[i + 1] - centres[i]))
    return cross(0.5), cross(0.1) - cross(0.9)


def virial_run(cache, phys, T, g, t_eq=T_EQ, t_avg=T_AVG, rng_seed=0):
    """Thermostatted run of ``phys`` at T and gravity g: per sample (every ls.EVERY steps) the
    anisotropy profile (pair, kinetic), the two labels' counts per bin; cached."""
    import jax.numpy as jnp

    import jaxpic
    from jaxpic import surface_tension as st

    key = dict(kind="virial", phys=phys, T=T, g=g, t_eq=t_eq, t_avg=t_avg, rng=rng_seed, every=ls.EVERY,
               band=ls.BAND, bin=BIN)
    f = ls._file(cache, key)
    if f.exists():
        return dict(np.load(f))
    sc = ls.scene(phys, g=g)
    st0 = sc.state
    x0 = np.asarray(st0.x, np.float64)
    species = np.asarray(st0.species, np.float64) if st0.species is not None else None
    light = x0[:, 1] < YI  # the loaded light fluid (its label, where the scene has labels)
    rng = np.random.default_rng(rng_seed)
    v = ls.thermostat(rng.normal(0.0, math.sqrt(T), x0.shape), x0[:, 1], T)
    state = dataclasses.replace(st0, v=jnp.asarray(v, st0.v.dtype))
    law, p = sc.config.short_range, sc.params.sr
    dt = float(sc.params.dt)
    n_eq, n_avg = int(round(t_eq / dt)) // ls.EVERY, int(round(t_avg / dt)) // ls.EVERY
    out = {k: [] for k in ("t", "pair", "kin", "n_light", "n_heavy", "temp")}
    t0 = time.time()
    for i in range(n_eq + n_avg):
        res = jaxpic.simulate(dataclasses.replace(sc, state=state), ls.EVERY, save_every=ls.EVERY, progress=False)
        state = res.state
        x = np.asarray(state.x, np.float64)
        vv = np.asarray(state.v, np.float64)
        if i >= n_eq:
            w = band_removed(vv, x[:, 1])
            prof = st.pressure_anisotropy_profile(law, p, x, w, LX, EDGES, species=species)
            out["t"].append(float(state.t))
            out["pair"].append(prof["pair"])
            out["kin"].append(prof["kinetic"])
            out["n_light"].append(np.histogram(x[light, 1], EDGES)[0])
            out["n_heavy"].append(np.histogram(x[~light, 1], EDGES)[0])
            out["temp"].append(0.5 * float(np.mean(np.sum(w**2, axis=1))))
        state = dataclasses.replace(state, v=jnp.asarray(ls.thermostat(vv, x[:, 1], T), state.v.dtype))
    z = {k: np.asarray(v) for k, v in out.items()}
    z["wall_s"] = np.asarray(time.time() - t0)
    np.savez(f, **z)
    return dict(np.load(f))


def blocked(series, t, block=BLOCK):
    """Mean of a sampled series and the standard error of its ``block``-unit block means."""
    nb = int((t[-1] - t[0] + (t[1] - t[0])) // block)
    if nb < 2:
        return float(np.mean(series)), float("nan"), nb
    per = len(series) // nb
    means = np.array([np.mean(series[i * per:(i + 1) * per]) for i in range(nb)])
    return float(np.mean(series)), float(np.std(means, ddof=1) / math.sqrt(nb)), nb


def mean_field_sigma(law_p, rho_l, rho_h, chi, n_r=60, n_theta=48):
    """Kirkwood–Buff σ in mean field of the two labels' measured densities (per bin, particles/cell):
    −½ ∫dy₁ ∫d²r Σ_ij a_ij ρ_i(y₁) ρ_j(y₁ + r_y) U′(r) r (sin²θ − cos²θ), a = 1 + χ unlike, over the
    slab |y₁ − 16| ≤ 7 (bins, nearest-bin interpolation in y₂); (total, unlike pairs' χ part)."""
    import jax
    import jax.numpy as jnp

    from jaxpic.forces import short_range as sr

    law, p = law_p
    rc = float(sr.cutoff(law, p))
    r = (np.arange(n_r) + 0.5) * rc / n_r
    th = (np.arange(n_theta) + 0.5) * 2 * math.pi / n_theta
    du = np.asarray(jax.vmap(jax.grad(lambda s: sr.pair_potential(law, s, p)))(jnp.asarray(r)))
    c = 0.5 * (EDGES[1:] + EDGES[:-1])
    sel = np.abs(c - YI) <= 7.0
    y2 = c[sel][:, None, None] + r[None, :, None] * np.sin(th)[None, None, :]
    j = np.clip(np.round((y2 - c[0]) / BIN).astype(int), 0, len(c) - 1)
    ang = (np.sin(th) ** 2 - np.cos(th) ** 2)[None, None, :] * (du * r * r)[None, :, None]
    dA = (rc / n_r) * (2 * math.pi / n_theta)
    like = rho_l[sel][:, None, None] * rho_l[j] + rho_h[sel][:, None, None] * rho_h[j]
    unlike = rho_l[sel][:, None, None] * rho_h[j] + rho_h[sel][:, None, None] * rho_l[j]
    s_like = -0.5 * float(np.sum(like * ang) * dA * BIN)
    s_unlike = -0.5 * float(np.sum(unlike * ang) * dA * BIN)
    return s_like + (1 + chi) * s_unlike, chi * s_unlike


def virial_summary(cache, phys, T, g, t_avg):
    z = virial_run(cache, phys, T, g, t_avg=t_avg)
    t = z["t"]
    c = 0.5 * (EDGES[1:] + EDGES[:-1])
    area = LX * BIN
    rl, rh = z["n_light"] / area, z["n_heavy"] / area
    frac = rl / np.maximum(rl + rh, 1e-12)
    pos_w = np.array([label_crossing(fr, c) for fr in frac])
    y_l = float(np.nanmean(pos_w[:, 0]))
    tot = z["pair"] + z["kin"]
    out = dict(phys=phys, T=T, g=g, t_avg=t_avg, wall_s=float(z["wall_s"]), temp=float(np.mean(z["temp"])),
               y_label=y_l, n_samples=len(t))
    for h in HALF:
        s = np.abs(c - y_l) <= h
        for part, arr in (("total", tot), ("pair", z["pair"]), ("kin", z["kin"])):
            out[f"sigma_{part}_h{h:g}"] = blocked(arr[:, s].sum(axis=1), t)
    s5 = np.abs(c - y_l) <= 5.0
    out["blocks_h5"] = {f"{b:g}": blocked(tot[:, s5].sum(axis=1), t, b) for b in (1.0, 2.5, 5.0, 10.0)}
    for name, (a, b) in BULK.items():
        s = (c > a) & (c < b)
        out[f"bulk_{name}"] = blocked(tot[:, s].sum(axis=1), t)
    # width over time (5-unit means) and the mean profile
    nb = max(1, int(round(t_avg / BLOCK)))
    per = len(t) // nb
    out["width_t"] = [[float(np.mean(t[i * per:(i + 1) * per])), float(np.nanmean(pos_w[i * per:(i + 1) * per, 1])),
                       float(np.nanmean(pos_w[i * per:(i + 1) * per, 0]))] for i in range(nb)]
    out["profile"] = dict(y=c.tolist(), aniso=tot.mean(axis=0).tolist(), rho_light=rl.mean(axis=0).tolist(),
                          rho_heavy=rh.mean(axis=0).tolist())
    sc = ls.scene(phys, g=g)
    chi = float(sc.params.sr.sr_cross)
    out["sigma_mf_measured"], out["sigma_mf_measured_unlike"] = mean_field_sigma(
        (sc.config.short_range, sc.params.sr), rl.mean(axis=0), rh.mean(axis=0), chi)
    return out


def loaded_sigma(phys, g):
    """The pair part of Σ(P_N − P_T) over |y − 16| ≤ h (h = 3, 5, 7) and the bulk slabs on the
    scene's *loaded* (cold, balanced) lattice, v = 0: the particle sum the thermal runs start from."""
    from jaxpic import surface_tension as st

    sc = ls.scene(phys, g=g)
    s = sc.state
    sp = None if s.species is None else np.asarray(s.species, np.float64)
    pr = st.pressure_anisotropy_profile(sc.config.short_range, sc.params.sr, np.asarray(s.x), None, LX, EDGES, species=sp)
    c = 0.5 * (EDGES[1:] + EDGES[:-1])
    out = {f"h{h:g}": float(pr["pair"][np.abs(c - YI) <= h].sum()) for h in HALF}
    out.update({f"bulk_{k}": float(pr["pair"][(c > a) & (c < b)].sum()) for k, (a, b) in BULK.items()})
    return out


def diff_series(cache, w, T, m, rng):
    r = ls.production(cache, w, T, m, 1e-2, ls.T_RUN, rng_seed=rng)
    r0 = ls.production(cache, w, T, 2, 0.0, ls.T_RUN, rng_seed=rng)
    t, a = ds.cos_series(r, m)
    _, a0 = ds.cos_series(r0, m)
    return t, np.abs(a - a0)


def on_disk(cache, T, m, rng):
    """Whether ``liquid_start.production`` has the seeded (m) and unseeded runs of draw ``rng`` at T
    cached for all three physics (its cache key, rebuilt)."""
    def key(w, mode, amp):
        return dict(kind="run", phys=w, T=T, t_eq=ls.T_EQ, mode=mode, amp=amp, t_run=ls.T_RUN, every=ls.EVERY,
                    **({"rng": rng} if rng else {}))
    return all(ls._file(cache, key(w, md, a)).exists() for w in ("none", "chi0", LAW_PHYS) for md, a in ((m, 1e-2), (2, 0.0)))


def growth_summary(cache, T, draws, modes=(2, 3, 4), cached_only=False):
    from jaxpic.diagnostics import NoLinearPhase, fit_exponential, measure_growth

    cfg = qh.CFG
    rows = []
    for m in modes:
        k = 2 * math.pi * m / LX
        per = []
        for n in draws:
            if cached_only and not on_disk(cache, T, m, n):
                continue
            ser = {w: diff_series(cache, w if w != "law" else LAW_PHYS, T, m, n) for w in ("none", "chi0", "law")}
            t, a_none = ser["none"]
            try:
                mg = measure_growth(t, a_none, a_none**2)
                win = mg["t_window"]
            except NoLinearPhase as e:
                per.append(dict(draw=n, error=str(e)))
                continue
            sel = (t >= win[0]) & (t <= win[1])
            sel30 = sel & (t <= T_HEAT)
            common = {w: float(fit_exponential(t[sel], a[sel])[0]) for w, (t, a) in ser.items()}
            early = {w: float(fit_exponential(t[sel30], a[sel30])[0]) for w, (t, a) in ser.items()}
            own = {}
            for w, (tt, a) in ser.items():
                try:
                    g_ = measure_growth(tt, a, a**2)
                    own[w] = dict(rate=g_["growth_rate"], window=g_["t_window"], warnings=g_["warnings"])
                except NoLinearPhase as e:
                    own[w] = dict(rate=float("nan"), window=None, warnings=[str(e)])
            per.append(dict(draw=n, window=list(win), none_warnings=mg["warnings"], common=common, own=own,
                            labels=common["chi0"] ** 2 - common["law"] ** 2,
                            chi0=common["none"] ** 2 - common["chi0"] ** 2, law=common["none"] ** 2 - common["law"] ** 2,
                            labels_own=own["chi0"]["rate"] ** 2 - own["law"]["rate"] ** 2, early=early,
                            labels_early=early["chi0"] ** 2 - early["law"] ** 2))
        ok = [q for q in per if "labels" in q]

        def stat(key):
            v = np.array([q[key] for q in ok], float)
            v = v[np.isfinite(v)]
            return (float(np.mean(v)), float(np.std(v, ddof=1) / math.sqrt(len(v))) if len(v) > 1 else float("nan"), len(v))

        slope = (ps.dc_gamma2(cfg, k, 0.0) - ps.dc_gamma2(cfg, k, 0.05)) / 0.05  # dΔγ²/dσ at small σ
        sharp = dict(cfg, y_size=0.25)
        slope_sharp = (ps.dc_gamma2(sharp, k, 0.0) - ps.dc_gamma2(sharp, k, 0.05)) / 0.05
        lab = stat("labels")
        rows.append(dict(m=m, draws=per, labels=lab, labels_own=stat("labels_own"), labels_early=stat("labels_early"),
                         chi0=stat("chi0"), law=stat("law"), sigma_early=stat("labels_early")[0] / slope,
                         sigma_early_err=stat("labels_early")[1] / slope,
                         slope=slope, slope_sharp=slope_sharp, slope_incompressible=k**3 / (cfg["rho1"] + cfg["rho2"]),
                         sigma=ps.implied_sigma(cfg, k, lab[0]), sigma_err=lab[1] / slope,
                         sigma_own=stat("labels_own")[0] / slope, sigma_own_err=stat("labels_own")[1] / slope))
    w = np.array([1.0 / r["sigma_err"] ** 2 for r in rows])
    s = np.array([r["sigma"] for r in rows])
    used = sorted({q["draw"] for r in rows for q in r["draws"]})
    return dict(T=T, draws=used, rows=rows, sigma_weighted=float(np.sum(w * s) / np.sum(w)),
                sigma_weighted_err=float(1.0 / math.sqrt(np.sum(w))),
                chi2_per_dof=float(np.sum(w * (s - np.sum(w * s) / np.sum(w)) ** 2) / max(1, len(rows) - 1)))


def fmt(v, d=4):
    return f"{v[0]:+.{d}f} ± {v[1]:.{d}f}"


def write_md(res, path):
    L = ["# The thermal interface's σ: virial route against growth (issue 16)", "",
         f"Generated by `{res['command']}` (load average at start {res['loadavg']}; see the script's docstring). "
         "Scene: liquid_start's (32 × 32, ρ 4.6188 / 10.392 hex, y_size 0.5, TSC, direct, cubic r_eq 1.0, A 0.05), "
         "χ = 2 (law), 0, 1. σ in (particles/cell) c_s² Δ; errors: standard error of 5-unit block means (virial), "
         "of the draws (growth).", "",
         f"**Virial route** (thermostat on, {res['t_avg']:g} units after a {T_EQ:g}-unit equilibration; σ = Σ (P_N − P_T) "
         "over |y − y_L| ≤ h, kinetic + pair; bulk: the same sum over 6-cell slabs of each bulk fluid):", "",
         "| g | T | physics | T meas | y_L | σ h 3 | σ h 5 | σ h 7 | pair h 5 | kin h 5 | bulk light | bulk heavy | MF of measured profile (unlike χ part) | width 10–90 % (first, last 5 units) | wall s |",
         "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for v in res["virial"]:
        L.append(f"| {v['g']:g} | {v['T']:g} | {v['phys']} | {v['temp']:.2e} | {v['y_label']:.2f} | {fmt(v['sigma_total_h3'])} | "
                 f"{fmt(v['sigma_total_h5'])} | {fmt(v['sigma_total_h7'])} | {fmt(v['sigma_pair_h5'])} | {fmt(v['sigma_kin_h5'])} | "
                 f"{fmt(v['bulk_light'])} | {fmt(v['bulk_heavy'])} | {v['sigma_mf_measured']:+.4f} ({v['sigma_mf_measured_unlike']:+.4f}) | "
                 f"{v['width_t'][0][1]:.2f}, {v['width_t'][-1][1]:.2f} | {v['wall_s']:.0f} |")
    L += ["", "Block-length check (σ h 5, s.e. with blocks of 1, 2.5, 5, 10 units): " + "; ".join(
        f"{v['phys']} g {v['g']:g} T {v['T']:g}: " + "/".join(f"{q[1]:.4f}" for q in v["blocks_h5"].values())
        for v in res["virial"] if "blocks_h5" in v) + ".", "",
          "Width over time (10–90 % of the light-label fraction, 5-unit means; 0.2 = inside one 0.25-cell bin, "
          "i.e. sharp at the bins' resolution): " + "; ".join(
        f"{v['phys']} g {v['g']:g} T {v['T']:g}: " + ", ".join(f"{q[1]:.2f}" for q in v["width_t"]) for v in res["virial"]) + "."]
    if res.get("loaded"):
        L += ["", "**Loaded (cold) lattice**, the same particle sum at t = 0, pair part only (v = 0): "
              + "; ".join(f"{w}: h 3/5/7 " + "/".join(f"{q[f'h{h:g}']:+.4f}" for h in HALF)
                          + f", bulk {q['bulk_light']:+.4f}, {q['bulk_heavy']:+.4f}" for w, q in res["loaded"].items())
              + f". Static (mean field, the scene's tanh): cross {res['static']['sigma_static_cross']:.4f}, "
              f"gradient {res['static']['sigma_static_gradient']:+.4f}."]
    L += ["", "**Labels' σ by the virial route** σ(χ) − σ(χ 0), h = 5 (h = 3, 7):", "",
          "| g | T | χ 2 | χ 1 | χ 2 / χ 1 | MF measured χ 2 (unlike) | static cross |", "|---|---|---|---|---|---|---|"]
    for q in res["labels_virial"]:
        L.append(f"| {q['g']:g} | {q['T']:g} | {fmt(q['law'])} ({q['law_h3']:+.4f}, {q['law_h7']:+.4f}) | "
                 f"{fmt(q['chi1']) if q.get('chi1') else '—'} | {q['ratio']:.2f} | {q['mf_unlike']:+.4f} | {res['static']['sigma_static_cross']:.4f} |")
    L += ["", "**Growth** (liquid_start's seeded runs, thermostat off, seed 1e-2; window: measure_growth of the "
          "no-force run's |a_diff|, used for all three; labels' Δγ² = γ²(χ 0) − γ²(law) in 1e-4, mean ± s.e. over draws; "
          "own: each run's measure_growth rate; σ = Δγ²/S, S = dΔγ²/dσ of diffuse_compressible):", ""]
    for gr in res["growth"]:
        L += [f"T = {gr['T']:g}, draws {gr['draws']}: weighted σ_growth = {gr['sigma_weighted']:+.4f} ± "
              f"{gr['sigma_weighted_err']:.4f} (χ²/dof over m {gr['chi2_per_dof']:.2f})", "",
              "| m | windows (none) | Δγ² labels | Δγ² labels (own windows) | Δγ² labels (window cut at t 30) | Δγ² χ 0 vs none | Δγ² law vs none | S (y_size 0.25; sharp incompressible) | σ_growth | σ (own) | σ (t ≤ 30) |",
              "|---|---|---|---|---|---|---|---|---|---|---|"]
        for r in gr["rows"]:
            e = lambda v: f"{v[0] * 1e4:+.2f} ± {v[1] * 1e4:.2f}"  # noqa: E731
            wins = ", ".join(f"{q['window'][0]:.0f}–{q['window'][1]:.0f}" if "window" in q else "none" for q in r["draws"])
            L.append(f"| {r['m']} | {wins} | {e(r['labels'])} | {e(r['labels_own'])} | {e(r['labels_early'])} | {e(r['chi0'])} | {e(r['law'])} | "
                     f"{r['slope']:.4f} ({r['slope_sharp']:.4f}; {r['slope_incompressible']:.4f}) | {r['sigma']:+.4f} ± {r['sigma_err']:.4f} | {r['sigma_own']:+.4f} ± {r['sigma_own_err']:.4f} | "
                     f"{r['sigma_early']:+.4f} ± {r['sigma_early_err']:.4f} |")
        L.append("")
    path.write_text("\n".join(L) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cache", type=pathlib.Path, default=pathlib.Path("/tmp/liquid_start"))
    ap.add_argument("--temps", type=float, nargs="*", default=[1e-4, 3e-4, 1e-3])
    ap.add_argument("--g", type=float, default=1e-6, help="gravity of the virial runs (all temps, all phys)")
    ap.add_argument("--g-check", type=float, default=0.1, help="gravity of the check runs")
    ap.add_argument("--check-temps", type=float, nargs="*", default=[3e-4])
    ap.add_argument("--check-phys", nargs="*", default=["law", "chi0"])
    ap.add_argument("--phys", nargs="*", default=["law", "chi0", "chi1"])
    ap.add_argument("--t-avg", type=float, default=T_AVG)
    ap.add_argument("--draws", type=int, nargs="*", default=[0, 1, 2, 3, 4])
    ap.add_argument("--growth-temps", type=float, nargs="*", default=[3e-4, 1e-3])
    ap.add_argument("--cached-only", action="store_true", help="growth: use only the draws already in the cache")
    ap.add_argument("--only", choices=["virial", "growth"], default=None)
    ap.add_argument("--pressure-filter", default="none",
                    help="the scene's pressure_filter for every run (docs/sweeps-and-fits.md #liquid-heating); "
                         "not 'none': give its own --cache (the keys do not name it), outputs tagged _filtered")
    ap.add_argument("--law-chi", type=float, default=None,
                    help="growth: the labelled runs at this χ (physics 'chiX', cached beside the others) in "
                         "place of the law's χ 2; outputs tagged _chiX")
    args = ap.parse_args()
    if args.law_chi is not None:
        global LAW_PHYS
        LAW_PHYS = f"chi{args.law_chi:g}"
        ls.PHYS[LAW_PHYS] = dict(law=True, over=dict(sr_cross=args.law_chi))
    if args.pressure_filter != "none":
        qh.SCENE["pressure_filter"] = args.pressure_filter  # every scene of qh.kw, so of liquid_start's runs
    args.cache.mkdir(parents=True, exist_ok=True)
    cfg = qh.CFG
    res = dict(command="python benchmarks/thermal_tension.py " + " ".join(sys.argv[1:]),
               loadavg=" ".join(f"{v:.2f}" for v in os.getloadavg()), t_avg=args.t_avg,
               static={k: v for k, v in ps.sigmas(cfg).items()}, virial=[], labels_virial=[], growth=[])
    if args.only != "growth":
        res["loaded"] = {w: loaded_sigma(w, args.g) for w in args.phys}
        combos = [(args.g, T, args.phys) for T in args.temps] + [(args.g_check, T, args.check_phys) for T in args.check_temps]
        for g, T, phys in combos:
            if True:
                got = {}
                for w in phys:
                    got[w] = virial_summary(args.cache, w, T, g, args.t_avg)
                    res["virial"].append(got[w])
                    print("virial", g, T, w, fmt(got[w]["sigma_total_h5"]), round(got[w]["wall_s"]), flush=True)
                if "law" in got and "chi0" in got:
                    d = lambda a, h=5: (a[f"sigma_total_h{h:g}"][0] - got["chi0"][f"sigma_total_h{h:g}"][0],  # noqa: E731
                                        math.hypot(a[f"sigma_total_h{h:g}"][1], got["chi0"][f"sigma_total_h{h:g}"][1]))
                    q = dict(g=g, T=T, law=d(got["law"]), law_h3=d(got["law"], 3)[0], law_h7=d(got["law"], 7)[0],
                             mf_unlike=got["law"]["sigma_mf_measured_unlike"])
                    if "chi1" in got:
                        q["chi1"] = d(got["chi1"])
                        q["ratio"] = q["law"][0] / q["chi1"][0]
                    else:
                        q["ratio"] = float("nan")
                    res["labels_virial"].append(q)
    if args.only != "virial":
        for T in args.growth_temps:
            res["growth"].append(growth_summary(args.cache, T, args.draws, cached_only=args.cached_only))
            print("growth", T, res["growth"][-1]["sigma_weighted"], flush=True)
    OUT.mkdir(exist_ok=True)
    tag = (("" if args.only is None else f"_{args.only}") + ("" if args.pressure_filter == "none" else "_filtered")
           + ("" if args.law_chi is None else f"_chi{args.law_chi:g}"))
    (OUT / f"thermal_tension{tag}.json").write_text(json.dumps(res, indent=1, default=float))
    write_md(res, OUT / f"thermal_tension{tag}.md")
    print((OUT / f"thermal_tension{tag}.md").read_text())


if __name__ == "__main__":
    main()
