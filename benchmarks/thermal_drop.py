"""Route (b) on the thermal liquid: a Laplace drop held by the quiet-hex law alone (issue 16).

The law is ``quiet_hex.LAW`` (``cubic`` r_eq 1.0, A 0.05, χ 2 or 0, direct coupling, balanced
start), TSC, float64, dt 0.05, on ``scenes.laplace_drop``. The drop is the heavy fluid: the scene
takes only ρ_in > ρ_out (a heavy drop in a light matrix), and the light matrix is the cheaper fluid
to fill the box with. The densities are the RT scene's, each on its own hexagonal lattice
(``hex_drop_loader``, patched in place of the scene's square-lattice-plus-rings loader): ρ_out =
4.6188 (j = 2, a = 1/2) everywhere r > R, ρ_in = 10.392 (j = 3, a = 1/3) in r < R, both lattices
centred on the box (x periodic, walls at y = 0 and ny). The scene's own B_z then balances the grid
gas pressure plus the ring means of the loaded pair force density (``sr_start="balanced"``); the
``rho_out`` passed to the scene (5) is a placeholder for its integer check (with σ_CSF = 0 it only
enters the scene's theory, not used here). Label = fluid (1 in the drop) with χ 2; χ 0 has no
labels (the scene's ``species`` is None) and is the reference.

* **Melt**: Gaussian velocities at temperature T per component (c_s²), then ``T_EQ`` units of the
  scene's own step with a velocity-rescaling thermostat every ``EVERY`` steps: the mean velocity of
  each ``PATCH``-cell square removed, then the global mean, and the rest rescaled to T in each
  ``HOT``-cell square. The squares are the 2D analogue of liquid_start's row bands. Earlier tries
  (R 6 and 10, T 3·10⁻⁴): with the global mean alone removed the drop breathes, ρ_in swinging
  10.16–10.60 with a period of about 10 units and Δ(p + B_z²/8π) by ±0.4, 50 times σ/R;
  removing the 2-cell rings' mean radial and azimuthal velocity left a ±0.15 swing of period ≈ 6
  at R 6; the 2-cell squares' means with one global rescale left ±0.1–0.2 at R 6 (its disc
  r < 2 holds 12 nodes) and ±0.02 at R 10, and over 50 units the drop heated to 4 T while the
  matrix cooled to 0.7 T, Δp_kin rising with it (0.0016 → 0.012): hence the local rescale.
* **Average**: ``T_AVG`` more units with the thermostat kept on; every ``EVERY`` steps (before the
  rescale) ``surface_tension.drop_pressure_jump`` (disc r < R − 4 against annulus R + 4 < r < R + 8,
  box centre) gives Δ(p + B_z²/8π) and the pair virial ΔP_pair, and here the kinetic pressure
  ρ̄⟨|v|²⟩/2 of the same particle sets (global mean removed), ΔP_kin, is added: the thermal
  liquid's nT is part of what holds it. Δp_total = grid + pair + kin; its mean and the error of
  ``BLOCK``-unit block means (std/√n_blocks). σ_b = R Δp_total; the labels' σ_b = R (Δp(χ 2) −
  Δp(χ 0)).
* **Shape**: from the particles' identity (loaded inside r < R), per snapshot: the drop's centre
  (mean of the inside-loaded particles), its radius R_½ where the inside-loaded fraction of the
  particles in 0.25-cell rings about that centre crosses ½, and the 10–90 % width of that fraction;
  and the rms of the rim radius over angle (16 sectors) as a roundness check.

Units: cells Δ, c_s, Δ/c_s; pressure (particles/cell) c_s²; σ (particles/cell) c_s² Δ.

Usage: ``python benchmarks/thermal_drop.py [--radii 6 10] [--temps 3e-4] [--chis 2 0] [--t-eq 10]
[--t-avg 20] [--cache DIR] [--pressure-filter compensated]``; writes
``benchmarks/results/thermal_drop.{md,json}`` (``thermal_drop_filtered.*`` with the filter). Runs are cached
(``.npz`` per key). Box: 4R + 16 cells square.
"""

from __future__ import annotations

import argparse
import dataclasses
import hashlib
import json
import math
import os
import pathlib
import sys
import time

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).parent))
import direct_swings  # noqa: E402,F401  (sets jax_enable_x64)
import quiet_hex as qh  # noqa: E402

OUT = pathlib.Path(__file__).parent / "results"
EVERY, T_EQ, T_AVG, BLOCK, PATCH, HOT = 10, 25.0, 50.0, 10.0, 2.0, 4.0
RHO_IN, RHO_OUT = qh.hex_lattice_density(3), qh.hex_lattice_density(2)
ROUTES = {"a (virial, running flat interface)": {3e-4: (0.0456, 0.0014), 1e-3: (0.0492, 0.0030)},
          "d (RT growth, m 2-4)": {3e-4: (0.0545, 0.0039), 1e-3: (0.0392, 0.0061)}}  # thermal_tension.md
STATIC = 0.1195  # the labels' static (cold mean-field) σ, thermal_tension.md


def hex_points(lx, ly, j, centre):
    """A hexagonal lattice of spacing a = 1/j cells over [0, lx) × (0, ly), rows √3/2 a apart, with
    a site at ``centre`` (x periodic: lx·j sites a row)."""
    a = 1.0 / j
    h = 0.5 * math.sqrt(3.0) * a
    k0 = math.floor(centre[1] / h)
    ks = np.arange(-k0, math.floor((ly - centre[1]) / h) + 1)
    ys = centre[1] + ks * h
    keep = (ys > 0.25 * h) & (ys < ly - 0.25 * h)
    ks, ys = ks[keep], ys[keep]
    n = int(round(lx * j))
    pts = [np.stack([np.mod(centre[0] + (np.arange(n) + 0.5 * (k % 2)) * a, lx), np.full(n, y)], 1)
           for k, y in zip(ks, ys)]
    return np.concatenate(pts)


def hex_drop_loader(grid, rho_in, rho_out, radius, width, centre):
    """``drop_loader``'s replacement: ρ 10.392 hex (j = 3) in r < R, 4.6188 hex (j = 2) outside."""
    inner = hex_points(grid.lx, grid.ly, 3, centre)
    outer = hex_points(grid.lx, grid.ly, 2, centre)
    ri = np.hypot(inner[:, 0] - centre[0], inner[:, 1] - centre[1])
    ro = np.hypot(outer[:, 0] - centre[0], outer[:, 1] - centre[1])
    return np.concatenate([outer[ro >= radius], inner[ri < radius]])


PRESSURE_FILTER = "none"  # the scene's pressure_filter (``--pressure-filter``; docs/sweeps-and-fits.md #liquid-heating)


def scene(radius, chi, dtype="float64"):
    from jaxpic.scenes import surface_tension as sts

    n = int(4 * radius + 16)
    law = dict(qh.LAW, sr_cross=chi)
    old = sts.drop_loader
    sts.drop_loader = hex_drop_loader
    try:
        return sts.laplace_drop(nx=n, ny=n, radius=float(radius), width=0.5, rho_in=RHO_IN, rho_out=5,
                                shape="tsc", dtype=dtype, dt=0.05, pressure_filter=PRESSURE_FILTER, **law)
    finally:
        sts.drop_loader = old


def thermostat(v, T, x=None, centre=None):
    """v with the mean velocity of each ``PATCH`` × ``PATCH``-cell square removed (every collective
    flow longer than a patch: the drop's breathing, the box's sound; the 2D analogue of
    liquid_start's row bands), then the global mean removed and the rest rescaled to temperature T
    (per component) in each ``HOT`` × ``HOT``-cell square (so that neither fluid runs hot: rescaled
    globally, the drop heated to 4 T and the matrix cooled to 0.7 T in 50 units). ``centre`` is
    unused (kept for the call)."""
    v = np.array(v, np.float64)
    if x is None:
        v -= v.mean(axis=0)
        return v * math.sqrt(T / (0.5 * np.mean(np.sum(v**2, axis=1))))

    def groups(size):
        k = np.floor(x[:, 0] / size).astype(int) * 100000 + np.floor(x[:, 1] / size).astype(int)
        return np.unique(k, return_inverse=True)[1]

    k = groups(PATCH)
    cnt = np.bincount(k)
    for c in range(2):
        v[:, c] -= (np.bincount(k, v[:, c]) / cnt)[k]
    v -= v.mean(axis=0)
    k = groups(HOT)
    t_now = 0.5 * np.bincount(k, np.sum(v**2, axis=1)) / np.bincount(k)
    return v * np.sqrt(T / np.where(t_now > 0, t_now, T))[k][:, None]


def shape(x, inside, centre_box, lx):
    """Centre, R_½, 10–90 % width of the inside-loaded fraction, and rim rms over 16 sectors."""
    c = x[inside].mean(axis=0)
    d = x - c
    d[:, 0] -= lx * np.round(d[:, 0] / lx)
    r = np.hypot(d[:, 0], d[:, 1])
    edges = np.arange(0.0, 0.5 * lx - 1.0, 0.25)
    k = np.digitize(r, edges) - 1
    ok = (k >= 0) & (k < len(edges) - 1)
    cnt = np.bincount(k[ok], minlength=len(edges) - 1)
    frac = np.bincount(k[ok], inside[ok].astype(float), minlength=len(edges) - 1) / np.maximum(cnt, 1)
    rc = 0.5 * (edges[1:] + edges[:-1])

    def cross(level):  # last crossing going outwards from 1 to 0
        i = np.nonzero(frac >= level)[0]
        i = i[i < len(frac) - 1]
        if len(i) == 0:
            return float("nan")
        i = i.max()
        f0, f1 = frac[i], frac[i + 1]
        return float(rc[i] + (f0 - level) / (f0 - f1) * (rc[i + 1] - rc[i])) if f0 != f1 else float(rc[i])

    r_half = cross(0.5)
    ang = np.arctan2(d[:, 1], d[:, 0])
    sec = ((ang + math.pi) / (2 * math.pi) * 16).astype(int) % 16
    rim = []
    for s in range(16):  # per sector: the inside-loaded particles' outermost 5 % radius
        sel = inside & (sec == s)
        rim.append(np.percentile(r[sel], 95) if sel.any() else np.nan)
    rim = np.array(rim)
    return dict(cx=float(c[0] - centre_box[0]), cy=float(c[1] - centre_box[1]), r_half=r_half,
                width=cross(0.1) - cross(0.9), rim_rms=float(np.nanstd(rim)), rim_mean=float(np.nanmean(rim)))


def _file(cache, key):
    return cache / (hashlib.md5(json.dumps(key, sort_keys=True).encode()).hexdigest() + ".npz")


def measure(sc, st, vv, inside):
    """Δp parts (grid, pair, kin, total) for the standard regions (disc r < R − 4, annulus
    R + 4 … R + 8) and, suffixed ``_w``, the wide ones (r < R − 2; R + 2 … R + 6)."""
    import jax.numpy as jnp

    from jaxpic import surface_tension as surf
    from jaxpic.interp import deposit, stencil

    R = float(sc.settings["radius"])
    c = np.asarray(sc.equilibrium["centre"], float)
    x = np.asarray(st.x, np.float64)
    rp = np.hypot(x[:, 0] - c[0], x[:, 1] - c[1])
    grid = sc.config.grid
    xn, yn = (np.asarray(q) for q in grid.node_coordinates())
    rn = np.hypot(xn - c[0], yn - c[1])
    rho = np.asarray(deposit(grid, stencil(grid, jnp.asarray(st.x), sc.config.shape)))
    k2 = np.sum(vv**2, axis=1)
    out = {}
    for suf, gap in (("", 4.0), ("_w", 2.0)):
        j = surf.drop_pressure_jump(sc, st, r_in=R - gap, r_out=R + gap)
        disc, ring = rn < R - gap, (rn > R + gap) & (rn < R + gap + 4)
        pin, pout = rp < R - gap, (rp > R + gap) & (rp < R + gap + 4)
        kin = rho[disc].mean() / 2 * k2[pin].mean() - rho[ring].mean() / 2 * k2[pout].mean()
        out |= {f"grid{suf}": j["grid"], f"pair{suf}": j["pair"], f"kin{suf}": float(kin),
                f"total{suf}": j["total"] + float(kin), f"rho_in{suf}": float(rho[disc].mean()),
                f"rho_out{suf}": float(rho[ring].mean()), f"T_in{suf}": float(0.5 * k2[pin].mean()),
                f"T_out{suf}": float(0.5 * k2[pout].mean())}
    return out


def run(cache, radius, chi, T, t_eq, t_avg, rng_seed=0):
    import jax.numpy as jnp

    import jaxpic

    key = dict(kind="drop", R=radius, chi=chi, T=T, t_eq=t_eq, t_avg=t_avg, rng=rng_seed, every=EVERY, v=6)
    if PRESSURE_FILTER != "none":
        key["pressure_filter"] = PRESSURE_FILTER
    f = _file(cache, key)
    if f.exists():
        z = np.load(f, allow_pickle=True)
        return json.loads(str(z["res"]))
    sc = scene(radius, chi)
    st = sc.state
    c = np.asarray(sc.equilibrium["centre"], float)
    x0 = np.asarray(st.x, np.float64)
    lx = float(sc.config.grid.lx)
    inside = np.hypot(x0[:, 0] - c[0], x0[:, 1] - c[1]) < radius
    rng = np.random.default_rng(rng_seed)
    st = dataclasses.replace(st, v=jnp.asarray(thermostat(rng.normal(0, math.sqrt(T), x0.shape), T, x0, c), st.v.dtype))
    dt = float(sc.params.dt)
    n_eq, n_avg = int(round(t_eq / dt)) // EVERY, int(round(t_avg / dt)) // EVERY
    series, shapes, temps = [], [], []
    cold = measure(sc, sc.state, np.zeros_like(x0), inside)
    t0 = time.time()
    for i in range(n_eq + n_avg):
        res = jaxpic.simulate(dataclasses.replace(sc, state=st), EVERY, save_every=EVERY, progress=False)
        st = res.state
        vv = np.asarray(st.v, np.float64)
        vv = vv - vv.mean(axis=0)
        temps.append(0.5 * float(np.mean(np.sum(vv**2, axis=1))))
        x = np.asarray(st.x, np.float64)
        if i % 4 == 3 or i >= n_eq:
            shapes.append(dict(t=float(st.t), **shape(x, inside, c, lx)))
        if i >= n_eq:
            series.append(dict(t=float(st.t), **measure(sc, st, vv, inside)))
        st = dataclasses.replace(st, v=jnp.asarray(thermostat(vv, T, x, c), st.v.dtype))
        if i % 20 == 19:
            print(f"  R {radius} chi {chi} T {T:g} step {i + 1}/{n_eq + n_avg} {time.time() - t0:.0f}s "
                  f"T_now {temps[-1]:.2e}" + (f" dp {series[-1]['total']:+.5f}" if series else ""), flush=True)
    out = dict(R=radius, chi=chi, T=T, t_eq=t_eq, t_avg=t_avg, n_particles=len(x0), n_inside=int(inside.sum()),
               box=int(4 * radius + 16), wall_s=time.time() - t0, cold=cold, series=series, shapes=shapes,
               temps=temps)
    np.savez(f, res=json.dumps(out))
    return out


def block_stats(t, y, block=BLOCK):
    t, y = np.asarray(t), np.asarray(y)
    b = np.floor((t - t[0]) / block + 1e-9).astype(int)
    means = np.array([y[b == i].mean() for i in np.unique(b) if (b == i).sum() >= 0.8 * (b == b[0]).sum()])
    return float(y.mean()), float(means.std(ddof=1) / math.sqrt(len(means))) if len(means) > 1 else float("nan"), len(means)


def summarise(r):
    t = [s["t"] for s in r["series"]]
    keys = [k + suf for suf in ("", "_w") for k in ("grid", "pair", "kin", "total", "rho_in", "rho_out", "T_in", "T_out")]
    out = {k: block_stats(t, [s[k] for s in r["series"]]) for k in keys}
    half = len(t) // 2
    out["halves"] = {k: [float(np.mean([s[k] for s in r["series"][:half]])), float(np.mean([s[k] for s in r["series"][half:]]))]
                     for k in ("total", "total_w")}
    sh = r["shapes"]
    tail = [s for s in sh if s["t"] >= sh[-1]["t"] - r["t_avg"]]
    out["shape"] = dict(first=sh[0], last=sh[-1], r_half_mean=float(np.mean([s["r_half"] for s in tail])),
                        width_mean=float(np.mean([s["width"] for s in tail])),
                        rim_rms_mean=float(np.mean([s["rim_rms"] for s in tail])),
                        drift_max=float(max(math.hypot(s["cx"], s["cy"]) for s in sh)))
    out["T_measured"] = float(np.mean(r["temps"][len(r["temps"]) // 2:]))
    return out


def write_md(res, path):
    L = ["# Route (b) on the thermal liquid: the quiet-hex law's Laplace drop", "",
         f"Generated by `{res['command']}` (load average at start {res['loadavg']}; see the script's docstring). "
         "Heavy drop ρ 10.392 (hex j = 3) of radius R in ρ 4.6188 (hex j = 2), box 4R + 16, TSC, direct, `cubic` r_eq 1.0, "
         f"A 0.05, χ 2 (labels = fluid) or 0, balanced start, dt 0.05; melted {res['t_eq']:g} units and averaged "
         f"{res['t_avg']:g} more with the thermostat on (every {EVERY} steps: {PATCH:g}-cell squares' mean "
         f"velocity off, then the global mean, rescaled to T in {HOT:g}-cell squares). Δp = inside − outside, standard regions (r < R − 4 against "
         "R + 4 < r < R + 8) and wide ones (r < R − 2 against R + 2 < r < R + 6); Δp_total = grid (p + B_z²/8π) + pair "
         f"(virial) + kinetic (ρ̄⟨|v|²⟩/2); errors: {BLOCK:g}-unit block means (std/√n). Pressures in 1e-3.", "",
         "| T | R | χ | N | Δp grid | Δp pair | Δp kin | Δp total | halves | Δp total, wide | halves | cold loaded total | "
         "ρ̄ in, out | T in, out | wall s |",
         "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    f = lambda m: f"{m[0] * 1e3:+.2f} ± {m[1] * 1e3:.2f}"  # noqa: E731
    for r in res["runs"]:
        s = r["summary"]
        h = s["halves"]
        L.append(f"| {r['T']:g} | {r['R']:g} | {r['chi']:g} | {r['n_particles']} | {f(s['grid'])} | {f(s['pair'])} | "
                 f"{f(s['kin'])} | {f(s['total'])} | {h['total'][0] * 1e3:+.1f}, {h['total'][1] * 1e3:+.1f} | "
                 f"{f(s['total_w'])} | {h['total_w'][0] * 1e3:+.1f}, {h['total_w'][1] * 1e3:+.1f} | "
                 f"{r['cold']['total'] * 1e3:+.2f} | {s['rho_in'][0]:.3f}, {s['rho_out'][0]:.3f} | "
                 f"{s['T_in'][0]:.2e}, {s['T_out'][0]:.2e} | {r['wall_s']:.0f} |")
    L += ["", "**The drop's shape** (from particle identity; R_½ and 10–90 % width of the inside-loaded fraction in "
          "0.25-cell rings about the drop's centre; rim rms: over 16 sectors of the inside-loaded particles' 95th-percentile "
          "radius; first shape at t = 2, last at the end; means over the averaging window):", "",
          "| T | R | χ | R_½ first → last (mean) | width first → last (mean) | rim rms (mean) | max centre drift |",
          "|---|---|---|---|---|---|---|"]
    for r in res["runs"]:
        s = r["summary"]["shape"]
        L.append(f"| {r['T']:g} | {r['R']:g} | {r['chi']:g} | {s['first']['r_half']:.2f} → {s['last']['r_half']:.2f} "
                 f"({s['r_half_mean']:.2f}) | {s['first']['width']:.2f} → {s['last']['width']:.2f} ({s['width_mean']:.2f}) | "
                 f"{s['rim_rms_mean']:.2f} | {s['drift_max']:.2f} |")
    L += ["", "**σ_b = R Δp** (total: χ 2; χ 0; labels: R (Δp(χ 2) − Δp(χ 0))) for each region choice, against routes (a) "
          f"and (d) (`thermal_tension.md`) and the static {STATIC}:", "",
          "| T | R | regions | σ_b total | σ_b χ 0 | σ_b labels | route (a) | route (d) |", "|---|---|---|---|---|---|---|---|"]
    for row in res["sigma"]:
        a, d = ROUTES["a (virial, running flat interface)"].get(row["T"]), ROUTES["d (RT growth, m 2-4)"].get(row["T"])
        L.append(f"| {row['T']:g} | {row['R']:g} | {row['regions']} | {row['total'][0]:+.4f} ± {row['total'][1]:.4f} | "
                 f"{row['chi0'][0]:+.4f} ± {row['chi0'][1]:.4f} | {row['labels'][0]:+.4f} ± {row['labels'][1]:.4f} | "
                 + (f"{a[0]:.4f} ± {a[1]:.4f}" if a else "—") + " | " + (f"{d[0]:.4f} ± {d[1]:.4f}" if d else "—") + " |")
    L += ["", "Weighted means over the radii of the labels' σ_b (1/err² weights):", ""]
    for T in sorted({row["T"] for row in res["sigma"]}):
        for reg in ("standard", "wide"):
            rows = [row["labels"] for row in res["sigma"] if row["T"] == T and row["regions"] == reg]
            if rows:
                w = np.array([1 / e**2 for _, e in rows])
                m = float(np.sum(w * np.array([v for v, _ in rows])) / w.sum())
                L.append(f"* T {T:g}, {reg}: {m:+.4f} ± {1 / math.sqrt(w.sum()):.4f}")
    if res.get("fits"):
        L += ["", "**Two radii**: Δp = σ/R + c through the two radii (c: an offset not ∝ 1/R, e.g. an estimator bias):", "",
              "| T | regions | χ | σ | c (1e-3) |", "|---|---|---|---|---|"]
        for q in res["fits"]:
            L.append(f"| {q['T']:g} | {q['regions']} | {q['which']} | {q['sigma'][0]:+.4f} ± {q['sigma'][1]:.4f} | "
                     f"{q['c'][0] * 1e3:+.2f} ± {q['c'][1] * 1e3:.2f} |")
    path.write_text("\n".join(L) + "\n")


def two_radius_fit(p1, p2, R1, R2):
    """σ, c of Δp = σ/R + c through (R1, p1), (R2, p2) (each (mean, err)), errors propagated."""
    u1, u2 = 1 / R1, 1 / R2
    sig = (p1[0] - p2[0]) / (u1 - u2)
    c = p1[0] - sig * u1
    es = math.hypot(p1[1], p2[1]) / abs(u1 - u2)
    ec = math.hypot(p1[1] * u2, p2[1] * u1) / abs(u1 - u2)
    return (sig, es), (c, ec)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cache", type=pathlib.Path, default=pathlib.Path("/tmp/thermal_drop"))
    ap.add_argument("--radii", type=float, nargs="*", default=[6.0, 10.0])
    ap.add_argument("--temps", type=float, nargs="*", default=[3e-4])
    ap.add_argument("--chis", type=float, nargs="*", default=[2.0, 0.0])
    ap.add_argument("--t-eq", type=float, default=T_EQ)
    ap.add_argument("--t-avg", type=float, default=T_AVG)
    ap.add_argument("--pressure-filter", default="none", help="the scene's pressure_filter (outputs tagged _filtered)")
    args = ap.parse_args()
    global PRESSURE_FILTER
    PRESSURE_FILTER = args.pressure_filter
    tag = "" if PRESSURE_FILTER == "none" else "_filtered"
    args.cache.mkdir(parents=True, exist_ok=True)
    res = dict(command="python benchmarks/thermal_drop.py " + " ".join(sys.argv[1:]),
               loadavg=" ".join(f"{v:.2f}" for v in os.getloadavg()), t_eq=args.t_eq, t_avg=args.t_avg, runs=[], sigma=[], fits=[])
    for T in args.temps:
        for R in args.radii:
            for chi in args.chis:
                r = run(args.cache, R, chi, T, args.t_eq, args.t_avg)
                r["summary"] = summarise(r)
                print("done", T, R, chi, r["summary"]["total"], round(r["wall_s"]), flush=True)
                res["runs"].append({k: v for k, v in r.items() if k not in ("series", "temps", "shapes")}
                                   | dict(series=[{k: round(q[k], 6) for k in ("t", "total", "total_w")} for q in r["series"]],
                                          shapes=r["shapes"][::4]))
            by = {r["chi"]: r for r in res["runs"] if r["T"] == T and r["R"] == R}
            if 2.0 in by and 0.0 in by:
                for reg, key in (("standard", "total"), ("wide", "total_w")):
                    a, b = by[2.0]["summary"][key], by[0.0]["summary"][key]
                    res["sigma"].append(dict(T=T, R=R, regions=reg, total=(R * a[0], R * a[1]), chi0=(R * b[0], R * b[1]),
                                             labels=(R * (a[0] - b[0]), R * math.hypot(a[1], b[1]))))
        if len(args.radii) == 2:
            R1, R2 = args.radii
            for reg, key in (("standard", "total"), ("wide", "total_w")):
                got = {(r["R"], r["chi"]): r["summary"][key] for r in res["runs"] if r["T"] == T}
                for which, pick in (("2", lambda R: got.get((R, 2.0))), ("0", lambda R: got.get((R, 0.0))),
                                    ("labels", lambda R: (got[(R, 2.0)][0] - got[(R, 0.0)][0],
                                                          math.hypot(got[(R, 2.0)][1], got[(R, 0.0)][1]))
                                     if (R, 2.0) in got and (R, 0.0) in got else None)):
                    p1, p2 = pick(R1), pick(R2)
                    if p1 is not None and p2 is not None:
                        sg, c = two_radius_fit(p1, p2, R1, R2)
                        res["fits"].append(dict(T=T, regions=reg, which=which, sigma=sg, c=c))
    OUT.mkdir(exist_ok=True)
    (OUT / f"thermal_drop{tag}.json").write_text(json.dumps(res, indent=1))
    write_md(res, OUT / f"thermal_drop{tag}.md")
    print((OUT / f"thermal_drop{tag}.md").read_text())


if __name__ == "__main__":
    main()
