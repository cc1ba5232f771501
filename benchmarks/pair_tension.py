"""Does a two-fluid pair law's surface tension show in the RT growth? Causes, and σ by every route.

The law (README "Short-range forces"): ``soft`` (purely repulsive, r_c = 1.5 Δ, A = 0.05), unlike
pairs (1 + χ) times, χ = ``sr_cross`` = 1.2, balanced start, on the two-fluid scene ρ 2 → 6 over
2 cells, g = 0.05. Couplings tried: ``grid`` (the paper's deposit and gather), ``direct``, and
``forces=energy`` (direct, its pair energy in E; ν = 0.5, ``nu_order`` = 3), and the direct
coupling from the relaxed start (``sr_start=relaxed``: the interface settled by the law itself,
400 damped steps). Routes to σ:

* **static**: (b) the Kirkwood–Buff virial sum over the loaded particles (pairs within 3 cells of
  the label, ``surface_tension.virial_sigma_particles``) and (c) square gradient + the label
  step's unlike-pair energy; and **σ(k) of the force the particles feel**: the loaded particles
  displaced by ε sin(kx) φ(y) (φ = 1 within 3 cells of the interface, a cosine taper over the
  next 4), the step's pair acceleration evaluated (grid: deposited and gathered back; direct: the
  list's), its net normal force projected on sin(kx): −(2/L_x) Σ_p a_y sin(k x_p) = σ(k) k² ε
  (central difference in ±ε; the χ = 0 law's response, the loaded lattice's own row imbalance
  moved with it, subtracted);
* **capillary wave**: the same scene at g = 10⁻⁶ (no gravity to speak of, the pair force alone,
  no CSF), seeded with the interface mode; |a(t)| fitted by |A cos(ωt + φ)| e^{−λt}; σ_cap the σ
  whose diffuse-interface theory (``theory.surface_tension.capillary_wave``) gives that ω;
* **RT growth**: the seeded mode's raw ln|a(t)| (``mode_amplitude``); its rate is the plateau of
  the local slope over sliding 10-time-unit windows (``local_rates``; never a fit from t = 0),
  set against the no-force run's (same scheme) and read as σ per mode through the exact linear
  result for an effective gravity, γ²(σ) = γ²(0)(1 − σk²/(g[ρ])) (DESIGN.md, "CSF in linear
  theory"): σ_m = (1 − (γ_law/γ_noforce)²) g[ρ]/k². A mode that does not grow but oscillates
  is read by its frequency instead, −ω² = γ²(σ): σ = (1 + ω²/γ(0)²) g[ρ]/k². ``theory`` is the
  interface γ of ``theory.diffuse_compressible`` at the static σ (``fit.target_growth_rates``'s).

The seeded mode is the RT scene's (eqs. 24–25) at velocity amplitude 0.01, not the 0.1 of the
earlier studies: at 0.1 the interface leaves the linear regime before the slope settles (one
run at 0.1, ``grid-amp0.1``, records what happens then).

Cause measurements on the running interface (m = 2, 32 × 32, snapshots every 4 time units): the
label width (10→90 % of the label fraction across the interface, each x bin's interface height
removed), the fraction of particles on the wrong side, the unlike pairs' excess energy per unit
length, and the Kirkwood–Buff sum over the pairs within 3 cells of the running interface; at the
seed amplitude 0.1 of the earlier studies and at 0.01.

Usage: ``python benchmarks/pair_tension.py [--small] [--only KEY_PREFIX] [--assemble]``. Each run
is cached (JSON per run, ``--cache``, default a temporary folder), so runs may be split over
processes; ``--assemble`` writes ``benchmarks/results/pair_tension.{json,md,png}`` from the cache.
``--small`` (or ``--quick``) runs only the 16 × 32 scene, modes 1–2, t ≤ 40, and writes to
``benchmarks/results/quick/`` (git-ignored).
"""

from __future__ import annotations

import argparse
import functools
import json
import math
import pathlib
import tempfile
import time

import jax
import jax.numpy as jnp
import numpy as np

import jaxpic
from jaxpic import neighbors, surface_tension
from jaxpic.forces import short_range as sr
from jaxpic.interp import deposit, stencil
from jaxpic.scenes import rayleigh_taylor
from jaxpic.schemes.adiabatic import grid_smoothed, pair_accelerations
from jaxpic.theory import TanhProfile
from jaxpic.theory import surface_tension as st_theory

OUT = pathlib.Path(__file__).parent / "results"
SCENE = dict(ny=32, y_int=16.0, y_size=2.0, rho1=2.0, rho2=6.0, pm_top=6.0, dtype="float64")
G, JUMP = 0.05, 4.0
SOFT = dict(short_range="soft", r_eq=1.5, sr_amplitude=0.05, sr_start="balanced")
CHI = 1.2
ENERGY = dict(forces="energy", shape="cic", nu=0.5, nu_order=3)  # CIC: as measured, before RT took TSC
LAWS = {  # name: (law kwargs, the no-force reference's kwargs)
    "grid": (dict(SOFT, sr_coupling="grid", sr_cross=CHI), {}),
    "direct": (dict(SOFT, sr_coupling="direct", sr_cross=CHI), {}),
    "energy": (dict(SOFT, sr_coupling="direct", sr_cross=CHI, **ENERGY), dict(ENERGY)),
    # the interface first settled by the law itself (400 damped steps, then B_z rebuilt)
    "direct-relaxed": (dict(SOFT, sr_coupling="direct", sr_cross=CHI, sr_start="relaxed"), {}),
}
CAP_FIT_T = 40.0  # the capillary wave's fit window: later, other modes swamp it (measured)
AMP = 0.01  # seed velocity: the interface stays linear (k h < 0.2) to t = 40 at m = 2


def local_rates(t, a, window=10.0):
    """Sliding least-squares slopes of ln|a| over ``window`` time units: (centres, slopes)."""
    t, la = np.asarray(t), np.log(np.abs(np.asarray(a)))
    n = max(2, int(round(window / (t[1] - t[0]))))
    c, s = [], []
    for i in range(len(t) - n):
        c.append(t[i] + 0.5 * window)
        s.append(np.polyfit(t[i:i + n + 1], la[i:i + n + 1], 1)[0])
    return np.asarray(c), np.asarray(s)


def plateau(t, a, t_min=10.0, window=10.0, band=0.03):
    """The exponential phase's rate: the slopes after ``t_min`` (the start's transient; running
    median over 5 time units) that lie
    within ``band`` (relative) of their largest, averaged, with the span they cover. A span
    under one window means the slope never settled (``settled`` False). A mode grows when ln|a|
    rises by more than 1 after ``t_min`` with three quarters of its slopes positive; one that
    does not (a wave: |a| passes through zeros) gets ``rate`` None."""
    c, s = local_rates(t, a, window)
    keep = c >= t_min + 0.5 * window
    c, s = c[keep], s[keep]
    la = np.log(np.abs(np.asarray(a)))[np.asarray(t) >= t_min]
    if not (la[-1] - la[0] > 1.0 and np.mean(s > 0) >= 0.75):
        return dict(rate=None, span=(float(c[0]), float(c[-1])), settled=False, grows=False)
    from scipy.ndimage import median_filter

    s = median_filter(s, size=11, mode="nearest")  # 5 time units: a noise spike is no plateau
    top = float(np.max(s))
    near = s >= (1.0 - band) * top
    return dict(rate=float(np.mean(s[near])), span=(float(c[near].min()), float(c[near].max())),
                settled=bool(c[near].max() - c[near].min() >= window), grows=True)


def sigma_per_mode(rate, rate0, k):
    """σ from γ²(σ)/γ²(0) = 1 − σk²/(g[ρ]) with γ(0) the no-force run's rate."""
    return (1.0 - (rate / rate0) ** 2) * G * JUMP / k**2


def sigma_from_oscillation(omega, rate0, k):
    """σ of a mode that oscillates instead: −ω² = γ²(σ), so σ = (1 + ω²/γ(0)²) g[ρ]/k²."""
    return (1.0 + (omega / rate0) ** 2) * G * JUMP / k**2


@functools.lru_cache(maxsize=None)
def theory_rate(k, sigma):
    """``jaxpic.fit.target_growth_rates`` of the scene (its profile, walls, field and equation of
    state) without building it: the interface γ of ``theory.diffuse_compressible`` with σ."""
    from jaxpic import theory
    from jaxpic.scenes.rayleigh_taylor import _cumulative_mass

    ly = float(SCENE["ny"])
    rho0 = _cumulative_mass(ly, SCENE["rho1"], SCENE["rho2"], SCENE["y_int"], SCENE["y_size"]) / ly
    gamma = 5.0 / 3.0
    prof = TanhProfile(SCENE["rho1"], SCENE["rho2"], SCENE["y_int"], SCENE["y_size"])
    modes = theory.diffuse_compressible(k, G, prof, ly, pm_top=SCENE["pm_top"], gamma=gamma, rho0=rho0,
                                        p0=rho0 / gamma, sigma=sigma)
    return float(modes.interface_gamma) if modes.interface_gamma2 > 0 else 0.0


# --- cause measurements -------------------------------------------------------------------------

def _accel_fn(config):
    @jax.jit
    def f(params, x, species, nbrs):
        a = pair_accelerations(config, params, x, nbrs, species)
        if config.sr_coupling == "grid":
            st = stencil(config.grid, x, config.shape)
            a = grid_smoothed(config, st, deposit(config.grid, st), a)
        return a
    return f


def _taper(y, yc, half=3.0, taper=4.0):
    d = np.abs(y - yc)
    return np.where(d < half, 1.0, np.where(d < half + taper, 0.5 * (1 + np.cos(np.pi * (d - half) / taper)), 0.0))


def static_sigma_k(coupling, nx=32, modes=(1, 2, 3, 4, 6, 8), eps=0.25):
    """σ(k) of the pair force the particles feel (see the module docstring), χ and χ = 0."""
    out = {}
    for chi in (0.0, CHI):
        sc = rayleigh_taylor(nx=nx, **SCENE, **dict(SOFT, sr_start="paper", sr_coupling=coupling, sr_cross=chi))
        cfg, prm, f = sc.config, sc.params, _accel_fn(sc.config)
        x0, sp, lx = np.asarray(sc.state.x), sc.state.species, sc.config.grid.lx
        vals = []
        for m in modes:
            k = 2 * math.pi * m / lx
            F = []
            for e in (eps, -eps):
                x = x0.copy()
                x[:, 1] += e * np.sin(k * x[:, 0]) * _taper(x[:, 1], SCENE["y_int"])
                xj = jnp.asarray(x)
                a = np.asarray(f(prm, xj, sp, neighbors.allocate(cfg.sr_neighbors, xj)))
                F.append(2.0 / lx * np.sum(a[:, 1] * np.sin(k * x[:, 0])))
            vals.append(-(F[0] - F[1]) / (2 * eps) / k**2)
        out[chi] = vals
    ks = [2 * math.pi * m / nx for m in modes]
    return dict(modes=list(modes), k=ks, sigma_chi0=out[0.0], sigma_chi=out[CHI],
                sigma_cross=[a - b for a, b in zip(out[CHI], out[0.0], strict=True)])


def static_routes(nx=32):
    """(b) particles and mean field, (c), on the loaded scene (one law: the routes do not see the
    coupling)."""
    sc = rayleigh_taylor(nx=nx, **SCENE, **dict(SOFT, sr_start="paper", sr_coupling="direct", sr_cross=CHI))
    p, law = sc.params.sr, SOFT["short_range"]
    prof = TanhProfile(SCENE["rho1"], SCENE["rho2"], SCENE["y_int"], SCENE["y_size"])
    rho = lambda y: np.asarray(prof(y))  # noqa: E731
    ly, lx = sc.config.grid.ly, sc.config.grid.lx
    return dict(
        b_particles=surface_tension.virial_sigma_particles(law, p, sc.state.x, lx, ly, y_cut=3.0,
                                                           species=sc.state.species, y_mid=SCENE["y_int"]),
        b_mean_field=surface_tension.virial_sigma_mean_field(law, p, rho, ly, y_label=SCENE["y_int"]),
        c=surface_tension.square_gradient_sigma(law, p, rho, ly)
        + surface_tension.cross_sigma(law, p, float(rho(np.asarray(SCENE["y_int"])))))


def interface_stats(x, c, lx, p, y_int, k):
    """Label width, wrong-side fraction, unlike-pair energy per length, running KB sum."""
    from scipy.spatial import cKDTree

    nb = 16
    xb = (x[:, 0] // (lx / nb)).astype(int) % nb
    h = np.full(nb, y_int)
    for b in range(nb):  # the height that misclassifies fewest labels in this x bin
        sel = xb == b
        ys, cs = x[sel, 1], c[sel]
        cand = np.sort(ys[np.abs(ys - y_int) < 8])
        if len(cand):
            h[b] = cand[int(np.argmin([np.sum((ys > yy) != (cs > 0.5)) for yy in cand]))]
    xc = (np.arange(nb) + 0.5) * lx / nb
    h_mode = float(np.abs(2 / nb * np.sum(h * np.exp(-1j * k * xc))))
    dy = x[:, 1] - np.interp(x[:, 0], np.r_[xc - lx, xc, xc + lx], np.r_[h, h, h])
    edges = np.arange(-6, 6.01, 0.25)
    frac = np.array([c[(dy >= lo) & (dy < lo + 0.25)].mean() if np.any((dy >= lo) & (dy < lo + 0.25)) else np.nan
                     for lo in edges[:-1]])
    yc, ok = edges[:-1] + 0.125, np.isfinite(frac)
    width = float(np.interp(0.9, frac[ok], yc[ok]) - np.interp(0.1, frac[ok], yc[ok]))
    wrong = float(np.mean(((dy > 0) != (c > 0.5))[np.abs(dy) < 6]))
    rc = float(sr.cutoff("soft", p))
    pr = cKDTree(np.c_[x[:, 0] % lx, x[:, 1]], boxsize=[lx, 1e6]).query_pairs(rc, output_type="ndarray")
    i, j = pr[:, 0], pr[:, 1]
    d = x[i] - x[j]
    d[:, 0] -= lx * np.round(d[:, 0] / lx)
    r = np.hypot(d[:, 0], d[:, 1])
    u = np.asarray(sr.pair_potential("soft", jnp.asarray(r), p))
    du = np.asarray(jax.vmap(jax.grad(lambda s: sr.pair_potential("soft", s, p)))(jnp.asarray(r)))
    unlike = c[i] != c[j]
    near = np.abs(0.5 * (dy[i] + dy[j])) <= 3.0
    kb = -np.sum(((1 + float(p.sr_cross) * unlike) * du / r * (d[:, 1] ** 2 - d[:, 0] ** 2))[near]) / lx
    return dict(width=width, wrong=wrong, e_unlike=float(p.sr_cross) * float(np.sum(u[unlike])) / lx,
                sigma_kb=float(kb), h_mode=h_mode)


# --- runs ---------------------------------------------------------------------------------------

def rt_run(kw, nx, mode, t_end, amp=AMP, g=G, stats=False):
    sc = rayleigh_taylor(nx=nx, **SCENE, g=g, mode=mode, amplitude=amp, **kw)
    dt = float(sc.params.dt)
    n = int(round(t_end / dt))
    snap = int(round(4.0 / dt)) if stats else None
    t0 = time.time()
    res = jaxpic.simulate(sc, n, save_every=10, snapshot_every=snap, progress=False)
    wall = time.time() - t0
    d = res.diagnostics
    out = dict(t=d["t"].tolist(), a=d["mode_amplitude"].tolist(), wall_s=wall, n_particles=int(sc.state.x.shape[0]),
               steps=n, theory_sigma0=float(sc.theory["growth_rate"]), reallocations=len(res.reallocations))
    if sc.state.species is not None:  # the start's interface (the relaxed start's differs)
        k = 2 * math.pi * mode / sc.config.grid.lx
        out["start"] = interface_stats(np.asarray(sc.state.x), np.asarray(sc.state.species), sc.config.grid.lx,
                                       sc.params.sr, SCENE["y_int"], k)
        out["start"]["b_particles"] = surface_tension.virial_sigma_particles(
            "soft", sc.params.sr, sc.state.x, sc.config.grid.lx, sc.config.grid.ly, y_cut=3.0,
            species=sc.state.species, y_mid=SCENE["y_int"])
    if stats and sc.state.species is not None:
        k = 2 * math.pi * mode / sc.config.grid.lx
        out["stats"] = [dict(t=float(s["t"]), **interface_stats(np.asarray(s["positions"]), np.asarray(s["state"]["species"]),
                                                               sc.config.grid.lx, sc.params.sr, SCENE["y_int"], k))
                        for s in res.snapshots]
    return out


def fit_standing(t, a, omega0):
    """|a(t)| ≈ |A cos(ωt + φ)| e^{−λt}: (ω, λ) by least squares from ``omega0``."""
    from scipy.optimize import least_squares

    t, a = np.asarray(t), np.asarray(a)
    best = None
    for w0 in omega0 * np.array([0.5, 0.7, 1.0, 1.4, 2.0, 2.8]):
        for ph in (0.0, 0.5, 1.0):
            r = least_squares(lambda q: np.abs(q[0] * np.cos(q[1] * t + q[2])) * np.exp(-q[3] * t) - a,
                              [a[0], w0, ph, 0.0])
            if best is None or r.cost < best.cost:
                best = r
    return float(abs(best.x[1])), float(best.x[3]), float(np.sqrt(2 * best.cost / len(t)) / np.max(a))


def sigma_from_frequency(omega, k, ly):
    """σ whose diffuse capillary wave (g = 0) has frequency ω: ω² ∝ σ at fixed profile."""
    ref = st_theory.capillary_wave(k, 1.0, SCENE["rho1"], SCENE["rho2"], SCENE["y_int"], SCENE["y_size"], ly).frequency
    return (omega / ref) ** 2


def plan(small):
    sizes = {16: (1, 2)} if small else {16: (1, 2, 3), 32: (1, 2, 3, 4, 6)}
    t_end = 40.0 if small else 60.0
    jobs = {}
    for nx, modes in sizes.items():
        for m in modes:
            jobs[f"rt:none:{nx}:{m}"] = lambda nx=nx, m=m: rt_run({}, nx, m, t_end)
            jobs[f"rt:grid:{nx}:{m}"] = lambda nx=nx, m=m: rt_run(LAWS["grid"][0], nx, m, t_end, stats=(m == 2))
            jobs[f"rt:direct:{nx}:{m}"] = lambda nx=nx, m=m: rt_run(LAWS["direct"][0], nx, m, t_end)
            if nx == 16:
                jobs[f"rt:energy:{nx}:{m}"] = lambda nx=nx, m=m: rt_run(LAWS["energy"][0], nx, m, t_end)
                jobs[f"rt:energy-none:{nx}:{m}"] = lambda nx=nx, m=m: rt_run(LAWS["energy"][1], nx, m, t_end)
    if not small:
        for m in (3, 2):
            jobs[f"rt:direct-relaxed:32:{m}"] = lambda m=m: rt_run(LAWS["direct-relaxed"][0], 32, m, t_end, stats=(m == 3))
        jobs["rt:grid-amp0.1:32:2"] = lambda: rt_run(LAWS["grid"][0], 32, 2, 40.0, amp=0.1, stats=True)
    for law in ("grid", "direct"):
        jobs[f"cap:{law}:16:2"] = lambda law=law: rt_run(LAWS[law][0], 16, 2, 40.0 if small else 70.0, amp=0.01, g=1e-6)
    jobs["static:routes"] = lambda: static_routes()
    for c in ("grid", "direct"):
        jobs[f"static:k:{c}"] = lambda c=c: static_sigma_k(c)
    return jobs


def run_jobs(small, cache, only):
    cache.mkdir(parents=True, exist_ok=True)
    for key, job in plan(small).items():
        if only and not any(key.startswith(o) for o in only):
            continue
        f = cache / (key.replace(":", "_") + ".json")
        if f.exists():
            continue
        t0 = time.time()
        out = job()
        f.write_text(json.dumps(out))
        print(f"{key}: {time.time() - t0:.0f} s", flush=True)


def assemble(small, cache):
    got = {}
    for key in plan(small):
        f = cache / (key.replace(":", "_") + ".json")
        if f.exists():
            got[key] = json.loads(f.read_text())
    res = dict(scene=SCENE, g=G, law=SOFT, chi=CHI, amplitude=AMP, laws={k: v[0] for k, v in LAWS.items()},
               static=dict(routes=got.get("static:routes"), k_grid=got.get("static:k:grid"),
                           k_direct=got.get("static:k:direct")), rt={}, capillary={}, causes={}, cost={})
    sig_static = got["static:routes"]["b_particles"] if "static:routes" in got else None
    for key, r in got.items():
        kind, law, nx, m = (key.split(":") + [None] * 4)[:4]
        if kind == "rt":
            p = plateau(r["t"], r["a"])
            row = dict(rate=p["rate"], span=p["span"], settled=p["settled"], grows=p["grows"],
                       theory_sigma0=r["theory_sigma0"], wall_s=r["wall_s"], n_particles=r["n_particles"],
                       ns_per_particle_step=1e9 * r["wall_s"] / (r["n_particles"] * r["steps"]),
                       reallocations=r["reallocations"])
            ref = {"energy": "energy-none", "none": None, "energy-none": None}.get(law, "none")
            r0 = got.get(f"rt:{ref}:{nx}:{m}") if ref else None
            k = 2 * math.pi * int(m) / int(nx)
            if r0 is not None:
                p0 = plateau(r0["t"], r0["a"])
                row["rate_noforce"] = p0["rate"]
                if p["grows"] and p0["grows"]:
                    row["sigma_growth"] = sigma_per_mode(p["rate"], p0["rate"], k)
                elif p0["grows"]:  # a wave: its frequency is the route
                    omega, lam, misfit = fit_standing(r["t"], r["a"], 0.12)
                    row.update(omega=omega, omega_damping=lam, omega_misfit=misfit,
                               sigma_growth=sigma_from_oscillation(omega, p0["rate"], k))
            if "start" in r:
                row["start"] = r["start"]
            res["rt"][key] = row
            if "stats" in r:
                res["causes"][key] = r["stats"]
        elif kind == "cap":
            k = 2 * math.pi * int(m) / int(nx)
            w0 = st_theory.capillary_wave(k, sig_static or 0.2, SCENE["rho1"], SCENE["rho2"], SCENE["y_int"],
                                          SCENE["y_size"], SCENE["ny"]).frequency
            t, sel = np.asarray(r["t"]), np.asarray(r["t"]) <= CAP_FIT_T  # before noise swamps the wave
            omega, lam, misfit = fit_standing(t[sel], np.asarray(r["a"])[sel], w0)
            res["capillary"][key] = dict(omega=omega, damping=lam, misfit=misfit, omega_theory_static=w0,
                                         sigma_cap=sigma_from_frequency(omega, k, SCENE["ny"]), k=k)
    if sig_static is not None:
        for key, row in res["rt"].items():
            _, law, nx, m = key.split(":")
            if law not in ("none", "energy-none"):
                row["theory_static_sigma"] = theory_rate(round(2 * math.pi * int(m) / int(nx), 12), sig_static)
    out = OUT / "quick" if small else OUT  # quick runs never overwrite the real tables
    out.mkdir(parents=True, exist_ok=True)
    name = "pair_tension"
    (out / f"{name}.json").write_text(json.dumps(res, indent=1))
    write_md(res, out / f"{name}.md")
    figure(res, got, out / f"{name}.png")
    return res


def write_md(res, path):
    L = ["# Pair-law surface tension by every route", "",
         "Generated by `python benchmarks/pair_tension.py` (soft, r_c 1.5, A 0.05, χ 1.2, balanced start, "
         f"ρ 2 → 6 over 2 cells, g 0.05, seed amplitude {res['amplitude']}, float64).", ""]
    s = res["static"]
    if s["routes"]:
        L += [f"Static: (b) particles {s['routes']['b_particles']:.3f}, (b) mean field {s['routes']['b_mean_field']:.3f}, "
              f"(c) {s['routes']['c']:.3f}.", ""]
    for c in ("grid", "direct"):
        v = s.get(f"k_{c}")
        if v:
            L += [f"σ(k) of the force felt, {c}: " + ", ".join(
                f"m={m} (k={k:.2f}) {a:.3f}" for m, k, a in zip(v["modes"], v["k"], v["sigma_cross"], strict=True))
                + " (χ − χ=0)", ""]
    L += ["| run | rate | no force | plateau span | settled | σ from growth | theory at static σ | ns/particle-step |",
          "|---|---|---|---|---|---|---|---|"]
    for key, r in sorted(res["rt"].items()):
        sg = r.get("sigma_growth")
        rate = "no growth, ω = %.4f" % r["omega"] if r["rate"] is None and "omega" in r else (
            "no growth" if r["rate"] is None else f"{r['rate']:.4f}")
        L.append(f"| {key} | {rate} | {r.get('rate_noforce') or float('nan'):.4f} | "
                 f"{r['span'][0]:.0f}–{r['span'][1]:.0f} | {r['settled']} | {'' if sg is None else f'{sg:.3f}'} | "
                 f"{r.get('theory_static_sigma', float('nan')):.4f} | {r['ns_per_particle_step']:.0f} |")
    L += ["", f"Capillary wave fitted over t ≤ {CAP_FIT_T:g}.", "", "| capillary run | ω | ω theory at static σ | σ from ω | damping | misfit |", "|---|---|---|---|---|---|"]
    for key, r in sorted(res["capillary"].items()):
        L.append(f"| {key} | {r['omega']:.4f} | {r['omega_theory_static']:.4f} | {r['sigma_cap']:.3f} | "
                 f"{r['damping']:.4f} | {r['misfit']:.2f} |")
    for key, st in res["causes"].items():
        L += ["", f"Running interface, {key}:", "", "| t | label width | wrong side | unlike energy | KB σ | h_mode |",
              "|---|---|---|---|---|---|"]
        L += [f"| {q['t']:.0f} | {q['width']:.2f} | {q['wrong']:.4f} | {q['e_unlike']:.3f} | {q['sigma_kb']:.3f} | "
              f"{q['h_mode']:.3f} |" for q in st]
    path.write_text("\n".join(L) + "\n")


def figure(res, got, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 3, figsize=(15, 4.5), constrained_layout=True)
    for i, (law, ref) in enumerate((("grid", "none"), ("direct-relaxed", "none"))):
        for m, col in ((1, "C0"), (2, "C1"), (3, "C4"), (4, "C2"), (6, "C3")):
            for lw, key, ls in ((1.5, f"rt:{law}:32:{m}", "-"), (1.0, f"rt:{ref}:32:{m}", ":")):
                if key in got:
                    ax[i].plot(got[key]["t"], np.log(got[key]["a"]), col + ls, lw=lw,
                               label=f"m={m} {'force' if ls == '-' else 'no force'}")
        ax[i].set_title(f"32 × 32, {law} coupling: ln|a(t)|")
        ax[i].set_xlabel("t")
        ax[i].legend(fontsize=7)
    for c, mk in (("grid", "o-"), ("direct", "s-")):
        v = res["static"].get(f"k_{c}")
        if v:
            ax[2].plot(v["k"], v["sigma_cross"], mk, label=f"σ(k) static, {c}")
    for key, r in res["rt"].items():
        if r.get("sigma_growth") is not None and key.split(":")[1] not in ("none", "energy-none"):
            law, nx, m = key.split(":")[1:]
            ax[2].plot(2 * math.pi * int(m) / int(nx), r["sigma_growth"],
                       {"grid": "C0", "direct": "C1", "energy": "C2"}.get(law, "C3") + ("^" if nx == "32" else "v"),
                       mfc="none", ms=8)
    if res["static"]["routes"]:
        ax[2].axhline(res["static"]["routes"]["b_particles"], color="k", ls="--", lw=0.8, label="(b) particles")
    ax[2].set_ylim(-0.3, 1.2)
    ax[2].set_xlabel("k")
    ax[2].set_ylabel("σ")
    ax[2].set_title("σ(k): static response (lines), growth (open: ▲ 32, ▼ 16 wide)")
    ax[2].legend(fontsize=7)
    fig.savefig(path, dpi=110)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--small", "--quick", action="store_true", help="16 x 32 only, modes 1-2, t <= 40; writes results/quick/")
    ap.add_argument("--only", nargs="*", default=None, help="run only the jobs whose key starts so")
    ap.add_argument("--assemble", action="store_true", help="only write the results from the cache")
    ap.add_argument("--cache", type=pathlib.Path, default=pathlib.Path(tempfile.gettempdir()) / "jaxpic_pair_tension")
    a = ap.parse_args()
    cache = a.cache / ("small" if a.small else "full")
    if not a.assemble:
        run_jobs(a.small, cache, a.only)
    assemble(a.small, cache)


if __name__ == "__main__":
    main()
