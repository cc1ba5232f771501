"""The σ = 0 miss of route (d): how much of it is the grid's filtering (issue 16).

On the quiet-hex scene the grid-only growth rates sit 5–19 % under ``diffuse_compressible`` on the
deposited profile (docs/sweeps-and-fits.md #growth-profile). This separates the shape function's
filtering from the sharp loaded step, on cold, grid-only (no pair force) runs seeded by the
scene's own velocity field (eqs. 24–25, ``seed_nodes``; not an eigenmode):

* **Profiles** (``PROFILES``): ``hex``, quiet-hex's sharp step (``loader="hex"``, y_size 0.5 for
  the seed); ``rows-sharp``, the same step from the rows loader (y_size 0.5, n_row 128); ``tanh``,
  a resolved tanh of y_size 2 from the rows loader (n_row 128, a multiple of 2 nx, so the deposit
  has no x-ripple). All at quiet-hex's nx = ny = 32, y_int 16, ρ 4.6188 | 10.392, g 0.1,
  pm_top 6, dt 0.05, float64, ν 0, seed amplitude 1e-3 c_s.
* **Shapes**: CIC and TSC.
* **Resolution** (``RES``): 1, and 2 = the same continuum scene on cells half as large: every
  length ×2 in cells (nx = ny = 64, y_int 32, y_size ×2, n_row ×2), g/2 (g is in c_s²/Δ), times ×2
  (t_end 90; dt stays 0.05, so the Courant number is the same). Densities per cell and pm_top are
  kept: the fluid equations are homogeneous of degree one in ρ and p, so only the particles per
  physical area change (×4). The same m is then the same physical k at half the kΔ.
* **Modes**: m = 1, 2, 3, 4, 6 at resolution 1; m = 2, 3, 4, 8 at 2 (kΔ of 2, 4, 8 equal that of
  m = 1, 2, 4 at 1), hex and tanh only.

Per run: the theory on *that run's own* t = 0 deposited profile (``TabulatedProfile`` of
``diagnostics.deposited_density_profile`` with the run's shape, 0.05-cell table; the scene's EOS,
γ 5/3, ρ0 = the nominal mean, p0 = ρ0/γ; pm_top 6; default n), the nominal tanh's (the scene's
``growth_rate``), and the measured rate of the mode amplitude a = |Σ v_y e^{ikx}|/N two ways:
``diagnostics.measure_growth`` (its window), and "late", one line through ln a over ``LATE`` × res
(quiet_hex's window; the 10 × res-unit slopes are flat there, ±0.001 at m ≤ 4, and CIC's rise
by 1–10 % after t ≈ 45 × res, which ``measure_growth``'s windows take in). The 10 × res-unit slopes of ln a are
printed, and ln a is drawn in the figure's raw panel. The late ratio measured/theory is set against

* the analytic filter: if deposit and gather each multiply the perturbed force by
  S(k) = sinc^p(kΔ/2) (p = 2 CIC, 3 TSC; sinc x = sin x / x), γ → S γ;
* the limits' measured mode-against-grid factor at the same λ and shape (``limits.json``'s mode
  section: 64², the paper's smooth y_size 4 scene, CIC and TSC);
* the theory on the deposited profile's node values alone (linearly interpolated): the density
  as the grid holds it in y; and the "grid view", the same on ρ_dep smoothed once more by the
  run's shape in y (the gather's view; ``thermal_growth_profile``'s two width variants together,
  tried after the 32² hex and tanh results at m = 2–4 were seen).

**Route (d)** (``route_d``): ``thermal_growth_profile``'s σ (slope B + profile correction, per draw)
recomputed with its slope scaled by a factor F_m on γ², F = 1, the thermal χ = 0 runs' own
γ²meas/γ²theory, the cold hex TSC runs' late ratio² from here, and S².

Units: cells Δ, c_s, Δ/c_s; γ in c_s/Δ; ρ in particles/cell; k in 1/Δ.

Usage: ``python benchmarks/sigma0_filter.py [--cache /tmp/sigma0_filter] [--quick]``; writes
``benchmarks/results/sigma0_filter.{md,json,png}`` (``--quick``: m = 2 at resolution 1 only, to
``results/quick/``); needs ``results/limits.json`` and ``results/thermal_growth_profile.json``.
Runs are cached per key (``.npz``). On one core each 32² run (≈7650 particles, 1200 steps) took
1–12 s, each 64² run (≈30600 particles, 2400 steps) 12–29 s, each theory call 1–3 s: the whole
set (46 runs) about 10 min uncached, 3 min cached.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import os
import pathlib
import sys
import time
import warnings

import jax
import numpy as np

jax.config.update("jax_enable_x64", True)

from jaxpic.scenes.rayleigh_taylor import hex_lattice_density  # noqa: E402

OUT = pathlib.Path(__file__).parent / "results"
RHO1, RHO2 = hex_lattice_density(2), hex_lattice_density(3)
BASE = dict(nx=32, ny=32, y_int=16.0, rho1=RHO1, rho2=RHO2, pm_top=6.0, g=0.1, dt=0.05, dtype="float64",
            amplitude=1e-3)
PROFILES = {"hex": dict(loader="hex", y_size=0.5), "rows-sharp": dict(loader="rows", y_size=0.5, n_row=128),
            "tanh": dict(loader="rows", y_size=2.0, n_row=128)}
SHAPES = ("cic", "tsc")
RES = {1: (1, 2, 3, 4, 6), 2: (2, 3, 4, 8)}  # resolution: modes
RES_PROFILES = {1: tuple(PROFILES), 2: ("hex", "tanh")}
T_END, SAVE_EVERY = 60.0, 10  # at resolution 1; both ×res
LATE = (20.0, 35.0)  # quiet_hex's late window at resolution 1, ×res
GAMMA = 5.0 / 3.0
TABLE_STEP = 0.05  # cells, the deposited profile's table


def scene_kw(profile, shape, res, m):
    """``rayleigh_taylor`` knobs of one run: ``BASE`` and ``PROFILES[profile]`` with every length ×res
    and g/res."""
    kw = dict(BASE, **PROFILES[profile], shape=shape, mode=m)
    for k in ("nx", "ny"):
        kw[k] = BASE[k] * res
    kw["y_int"] *= res
    kw["y_size"] *= res
    kw["g"] /= res
    if "n_row" in kw:
        kw["n_row"] *= res
    return kw


def sinc(x):
    return np.sinc(np.asarray(x) / np.pi)


def filter_factor(k, shape):
    """S(k) = sinc^p(kΔ/2), p = 2 (CIC) or 3 (TSC): one deposit's (or gather's) factor."""
    return float(sinc(0.5 * k) ** {"cic": 2, "tsc": 3}[shape])


def run(kw, res):
    """One seeded run of ``rayleigh_taylor(**kw)`` to T_END·res: the diagnostics, the t = 0 deposited
    profile, the theories and the wall time."""
    import jaxpic
    from jaxpic.diagnostics import deposited_density_profile
    from jaxpic.scenes import rayleigh_taylor
    from jaxpic.theory import TabulatedProfile, diffuse_compressible

    with warnings.catch_warnings(record=True) as caught:  # check_mode's short-λ caveat: the point here
        warnings.simplefilter("always")
        sc = rayleigh_taylor(**kw)
    n = int(round(T_END * res / kw["dt"]))
    t0 = time.perf_counter()
    d = jaxpic.simulate(sc, n, save_every=SAVE_EVERY * res, progress=False).diagnostics
    wall = time.perf_counter() - t0
    lx, ly = float(kw["nx"]), float(kw["ny"])
    y = np.linspace(0.0, ly, int(round(ly / TABLE_STEP)) + 1)
    rho = np.asarray(deposited_density_profile(np.asarray(sc.state.x)[:, 1], y, lx, ly, kw["shape"]), np.float64)
    rho0 = 0.5 * (RHO1 + RHO2)  # the scene's EOS ρ0: the nominal mean (y_int = ny/2)
    k = 2 * math.pi * kw["mode"] / lx
    th = diffuse_compressible(k, kw["g"], TabulatedProfile(y, rho), ly, pm_top=kw["pm_top"], gamma=GAMMA,
                              rho0=rho0, p0=rho0 / GAMMA)
    return dict(t=np.asarray(d["t"]), a=np.asarray(d["mode_amplitude"]), ke=np.asarray(d["kinetic_energy"]),
                y=y, rho=rho, theory_dep=np.array(th.interface_gamma), theory_nominal=np.array(sc.theory["growth_rate"]),
                n_particles=np.array(sc.settings["n_particles"]), wall_s=np.array(wall),
                caught=np.array([str(w.message)[:80] for w in caught]))


def cached(cache, kw, res):
    f = cache / (hashlib.md5(json.dumps(dict(kw, _t=T_END * res, _save=SAVE_EVERY * res), sort_keys=True).encode())
                 .hexdigest() + ".npz")
    if not f.exists():
        np.savez(f, **run(kw, res))
    return dict(np.load(f))


def slopes(t, a, window):
    """Least-squares slopes of ln a over ``window``-long windows every window/2: [(t_mid, slope)]."""
    dt = t[1] - t[0]
    n, s = int(round(window / dt)), int(round(0.5 * window / dt))
    la = np.log(np.abs(a))
    return [(float(t[i + n // 2]), float(np.polyfit(t[i:i + n + 1], la[i:i + n + 1], 1)[0])) for i in range(0, len(t) - n, s)]


def rise(y, rho):
    """10–90 % rise of a profile between its bulks (the quarter heights), cells."""
    ly = y[-1]
    lo = rho[(y > 0.25 * ly - 2) & (y < 0.25 * ly + 2)].mean()
    hi = rho[(y > 0.75 * ly - 2) & (y < 0.75 * ly + 2)].mean()
    f = np.maximum.accumulate((rho - lo) / (hi - lo))
    mid = (y > 0.25 * ly) & (y < 0.75 * ly)
    return float(np.interp(0.9, f[mid], y[mid]) - np.interp(0.1, f[mid], y[mid]))


def smoothed(y, rho, shape):
    """ρ_dep convolved once more with the run's 1-D shape kernel in y (the gather's view of node
    fields), walls mirrored; ``y`` evenly spaced."""
    from jaxpic.interp import Shape, shape_weight

    h = y[1] - y[0]
    half = {"cic": 1.0, "tsc": 1.5}[shape]
    d = np.arange(-half, half + h / 2, h)
    w = np.array(shape_weight(d, Shape.parse(shape)))
    w = w / w.sum()
    m = len(d) // 2
    ext = np.concatenate([rho[m:0:-1], rho, rho[-2:-m - 2:-1]])
    return np.convolve(ext, w, mode="valid")


def theory_nodes(kw, y, rho):
    """``diffuse_compressible`` on the node values of ``rho`` alone, linearly interpolated: the density
    as the grid holds it (``thermal_growth_profile``'s "nodes" variant)."""
    from jaxpic.theory import TabulatedProfile, diffuse_compressible

    node = int(round(1.0 / TABLE_STEP))
    rho0 = 0.5 * (RHO1 + RHO2)
    k = 2 * math.pi * kw["mode"] / kw["nx"]
    return float(diffuse_compressible(k, kw["g"], TabulatedProfile(y[::node], rho[::node]), float(kw["ny"]),
                                      pm_top=kw["pm_top"], gamma=GAMMA, rho0=rho0, p0=rho0 / GAMMA).interface_gamma)


def stability_map_factor(shape, wavelength):
    """limits.json's measured rate/theory at this shape and λ (64², y_size 4), or None."""
    rows = json.loads((OUT / "limits.json").read_text())["mode"]
    got = [r for r in rows if r["shape"] == shape and abs(r["wavelength"] - wavelength) < 1e-6 and r.get("rate")]
    return (got[0]["rate"] / got[0]["theory"]) if got else None


def analyse(cache, plan):
    from jaxpic.diagnostics import NoLinearPhase, measure_growth

    rows = []
    for res, modes in plan.items():
        for profile in RES_PROFILES[res]:
            for shape in SHAPES:
                for m in modes:
                    kw = scene_kw(profile, shape, res, m)
                    r = cached(cache, kw, res)
                    k = 2 * math.pi * m / kw["nx"]
                    row = dict(res=res, profile=profile, shape=shape, m=m, k=k, wavelength=kw["nx"] / m,
                               theory_dep=float(r["theory_dep"]), theory_nominal=float(r["theory_nominal"]),
                               rise=rise(r["y"], r["rho"]), n_particles=int(r["n_particles"]), wall_s=float(r["wall_s"]),
                               slopes=slopes(r["t"], r["a"], 10.0 * res),
                               filter=filter_factor(k, shape), map=stability_map_factor(shape, kw["nx"] / m))
                    sel = (r["t"] >= LATE[0] * res) & (r["t"] <= LATE[1] * res)
                    row["late"] = float(np.polyfit(r["t"][sel], np.log(np.abs(r["a"][sel])), 1)[0])
                    row["ratio_late"] = row["late"] / row["theory_dep"]
                    row["theory_nodes"] = theory_nodes(kw, r["y"], r["rho"])
                    row["ratio_late_nodes"] = row["late"] / row["theory_nodes"]
                    row["theory_grid"] = theory_nodes(kw, r["y"], smoothed(r["y"], r["rho"], shape))
                    row["ratio_late_grid"] = row["late"] / row["theory_grid"]
                    try:
                        f = measure_growth(r["t"], r["a"], r["ke"])
                        row.update(rate=f["growth_rate"], window=list(f["t_window"]),
                                   spread=f["growth_rate_spread"], efolds=f["efolds"], warnings=f["warnings"])
                        row["ratio"] = row["rate"] / row["theory_dep"]
                    except NoLinearPhase as e:
                        row.update(rate=None, why=str(e))
                    rows.append(row)
                    print(res, profile, shape, m, {q: row.get(q) for q in ("rate", "late", "theory_dep", "ratio_late", "filter", "window")},
                          round(row["wall_s"], 1), flush=True)
    return rows


def _weighted(v, e):
    w = 1 / np.asarray(e) ** 2
    mu = float(np.sum(w * np.asarray(v)) / np.sum(w))
    return dict(mean=mu, err=float(1 / math.sqrt(np.sum(w))),
                chi2_dof=float(np.sum(w * (np.asarray(v) - mu) ** 2) / (len(v) - 1)))


def route_d(rows):
    """Route (d)'s σ (``thermal_growth_profile``'s reading B + correction) with its slope S_m scaled by a
    factor F_m on γ²: σ = (Δγ²_labels / F + corr) / S_B per draw (measured Δγ² = F × theory's, and
    the theory's own correction unscaled), mean ± s.e. over the draws, weighted over m. F: 1 (as
    published), the thermal χ = 0 runs' γ²meas/γ²theory (``gamma2_scale``), the cold hex TSC runs'
    late ratio² here, and the analytic S²."""
    tgp = json.loads((OUT / "thermal_growth_profile.json").read_text())
    cold = {r["m"]: r["ratio_late"] ** 2 for r in rows if (r["res"], r["profile"], r["shape"]) == (1, "hex", "tsc")}
    out = []
    for temp in tgp["temps"]:
        per = {}
        for q in temp["rows"]:
            m = q["m"]
            factors = dict(none=1.0, thermal_chi0=q["gamma2_scale"], cold=cold.get(m), filter=filter_factor(q["k"], "tsc") ** 2)
            lab = np.array([d["labels"] for d in q["draws"]])
            corr = np.array([d["profile_corr"] for d in q["draws"]])
            for name, f in factors.items():
                if f is None:
                    continue
                sig = (lab / f + corr) / q["slope"]["B"]
                per.setdefault(name, []).append(dict(m=m, F=f, sigma=float(sig.mean()),
                                                     err=float(sig.std(ddof=1) / math.sqrt(len(sig)))))
        out.append(dict(T=temp["T"], per_m=per, weighted={n: _weighted([v["sigma"] for v in p], [v["err"] for v in p])
                                                          for n, p in per.items() if len(p) > 1}))
    return out


def plot(rows, series, path):
    """(a) late ratio against kΔ at resolution 1, with S and limits.json's factor; (b), (c) the late
    ratio over S against kΔ and against the physical k (k × res), both resolutions (a grid effect
    collapses in (b), a continuum one in (c)), and the hex runs' over the grid-view theory; (d) raw
    ln a at m = 4."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 4, figsize=(21, 5))
    kk = np.linspace(0.01, 1.3, 200)
    marks = {"hex": "o", "rows-sharp": "s", "tanh": "^"}
    cols = {"cic": "C0", "tsc": "C3"}
    a = ax[0]
    for shape, c in cols.items():
        a.plot(kk, sinc(0.5 * kk) ** {"cic": 2, "tsc": 3}[shape], "-", color=c, lw=0.8, label=f"S = sinc^p(kΔ/2), {shape}")
        for prof, mk in marks.items():
            sel = [r for r in rows if r["shape"] == shape and r["profile"] == prof and r["res"] == 1]
            a.plot([r["k"] for r in sel], [r["ratio_late"] for r in sel], mk + "--", color=c, ms=5, lw=0.6, label=f"{prof}, {shape}")
        mp = sorted({(r["k"], r["map"]) for r in rows if r["shape"] == shape and r["map"]})
        a.plot(*zip(*mp), "x", color=c, ms=9, mew=2, label=f"limits.json mode factor (64², y_size 4), {shape}")
    a.set(xlabel="kΔ", ylabel="γ late / γ theory on ρ_dep", ylim=(0.72, 1.03), title="32²: measured / theory")
    a.legend(fontsize=6)
    for a, x_of, name in ((ax[1], lambda r: r["k"], "kΔ (the grid's)"), (ax[2], lambda r: r["k"] * r["res"], "k × res (the physical k, 1/Δ of 32²)")):
        a.axhline(1.0, color="0.7", lw=0.5)
        for shape, c in cols.items():
            for prof in ("hex", "tanh"):
                for res_, fill in ((1, c), (2, "none")):
                    sel = [r for r in rows if (r["shape"], r["profile"], r["res"]) == (shape, prof, res_)]
                    a.plot([x_of(r) for r in sel], [r["ratio_late"] / r["filter"] for r in sel], marks[prof] + ("-" if res_ == 1 else ":"),
                           color=c, mfc=fill, ms=6, lw=0.7, label=f"{prof}, {shape}, res {res_}")
            for res_, mk in ((1, "P"), (2, "+")):
                sel = [r for r in rows if (r["shape"], r["profile"], r["res"]) == (shape, "hex", res_)]
                a.plot([x_of(r) for r in sel], [r["ratio_late_grid"] / r["filter"] for r in sel], mk, color=c, ms=7,
                       label=f"hex, {shape}, res {res_}, over the grid-view theory")
        a.set(xlabel=name, ylabel="(γ late / γ theory) / S", ylim=(0.85, 1.04), title=f"ratio over S against {name.split(' (')[0]}")
        a.legend(fontsize=6)
    a = ax[3]
    for (res_, prof, shape, m), (t, la) in series.items():
        if m == 4 and prof != "rows-sharp":
            a.plot(t / res_, la, ("-" if prof == "hex" else "--"), color=cols[shape], lw=1.5 if res_ == 1 else 0.7,
                   label=f"{prof}, {shape}, res {res_}")
    a.axvspan(*LATE, color="0.9")
    a.set(xlabel="t / res (the physical time; grey: the late window)", ylabel="ln a", title="raw ln a, m = 4 (res 2: the same physical k)")
    a.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=90)


def write_md(res, path):
    rows = res["rows"]
    L = ["# The σ = 0 miss: the grid's filter (issue 16)", "",
         f"Generated by `{res['command']}` (load average at start {res['loadavg']}; see the script's docstring). "
         "Cold, grid-only runs seeded at 1e-3 c_s; ratio = `measure_growth` rate / `diffuse_compressible` on the run's own "
         f"t = 0 deposited profile; late = one line through ln|a| over t = {LATE[0]:g}–{LATE[1]:g} × res, same theory; "
         "S = sinc^p(kΔ/2); "
         "map = `limits.json`'s measured/theory at the same λ and shape (64², y_size 4); nodes: the theory on the "
         "deposited profile's node values alone, linearly interpolated; grid view: the same on ρ_dep smoothed once more by the "
         "run's shape in y (the gather's view).", "",
         "| res | profile | shape | m | kΔ | λ (cells) | rise ρ_dep | theory: ρ_dep, nominal, nodes, grid view | `measure_growth` (window) | late | ratio: fit; late; late/nodes; late/grid view | S | map | 10-unit slopes × res (t_mid: slope) |",
         "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        mp = "–" if r["map"] is None else f"{r['map']:.3f}"
        sl = ", ".join(f"{t:.0f}: {s:.4f}" for t, s in r["slopes"][:: max(1, len(r["slopes"]) // 6)])
        if r.get("rate") is None:
            meas = f"no phase ({r['why'][:60]})"
            rat = "–"
        else:
            meas = f"{r['rate']:.4f} ({r['window'][0]:.0f}–{r['window'][1]:.0f})" + (" ⚠" if r["warnings"] else "")
            rat = f"{r['ratio']:.3f}"
        L.append(f"| {r['res']} | {r['profile']} | {r['shape']} | {r['m']} | {r['k']:.3f} | {r['wavelength']:.3g} | {r['rise']:.2f} | "
                 f"{r['theory_dep']:.4f}, {r['theory_nominal']:.4f}, {r['theory_nodes']:.4f}, {r['theory_grid']:.4f} | {meas} | "
                 f"{r['late']:.4f} | {rat}; {r['ratio_late']:.3f}; {r['ratio_late_nodes']:.3f}; {r['ratio_late_grid']:.3f} | "
                 f"{r['filter']:.3f} | {mp} | {sl} |")
    warn = [f"res {r['res']} {r['profile']} {r['shape']} m {r['m']}: " + "; ".join(r["warnings"]) for r in rows if r.get("warnings")]
    if warn:
        L += ["", "`measure_growth` warnings (⚠): " + " | ".join(warn) + "."]
    ms = sorted({r["m"] for r in rows})
    for key, what in (("ratio_late", "the theory on ρ_dep: 1 where the analytic filter is the whole miss"),
                      ("ratio_late_grid", "the grid-view theory")):
        L += ["", f"**Late ratio over S**, against {what}:", "",
              "| res | profile | shape | " + " | ".join(f"m = {m}" for m in ms) + " |", "|---|---|---|" + "---|" * len(ms)]
        for run in sorted({(r["res"], r["profile"], r["shape"]) for r in rows}):
            got = {r["m"]: r for r in rows if (r["res"], r["profile"], r["shape"]) == run}
            L.append(f"| {run[0]} | {run[1]} | {run[2]} | " + " | ".join(
                f"{got[m][key] / got[m]['filter']:.3f}" if m in got else "–" for m in ms) + " |")
    for temp in res.get("route_d", []):
        if temp is res["route_d"][0]:
            L += ["", "**Route (d)'s σ with its slope scaled by F_m on γ²** (thermal_growth_profile's B + correction, "
                  "σ = (Δγ²/F + corr)/S_B per draw; mean ± s.e. over the five draws; F per m in brackets):", "",
                  "| T | F | m = 2 | m = 3 | m = 4 | weighted (χ²/dof) |", "|---|---|---|---|---|---|"]
        for name, per in temp["per_m"].items():
            w = temp["weighted"][name]
            L.append(f"| {temp['T']:g} | {name} | " + " | ".join(f"{v['sigma']:.4f} ± {v['err']:.4f} (×{v['F']:.3f})" for v in per)
                     + f" | {w['mean']:.4f} ± {w['err']:.4f} ({w['chi2_dof']:.2f}) |")
    path.write_text("\n".join(L) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cache", type=pathlib.Path, default=pathlib.Path("/tmp/sigma0_filter"))
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    args.cache.mkdir(parents=True, exist_ok=True)
    plan = {1: (2,)} if args.quick else RES
    out = OUT / "quick" if args.quick else OUT
    out.mkdir(exist_ok=True)
    res = dict(command="python benchmarks/sigma0_filter.py " + " ".join(sys.argv[1:]),
               loadavg=" ".join(f"{v:.2f}" for v in os.getloadavg()))
    res["rows"] = analyse(args.cache, plan)
    if not args.quick:
        res["route_d"] = route_d(res["rows"])
    series = {}
    for r in res["rows"]:
        c = cached(args.cache, scene_kw(r["profile"], r["shape"], r["res"], r["m"]), r["res"])
        series[(r["res"], r["profile"], r["shape"], r["m"])] = (c["t"], np.log(np.abs(c["a"])))
    (out / "sigma0_filter.json").write_text(json.dumps(res, indent=1, default=float))
    write_md(res, out / "sigma0_filter.md")
    plot(res["rows"], series, out / "sigma0_filter.png")
    print((out / "sigma0_filter.md").read_text())


if __name__ == "__main__":
    main()
