"""A liquid start for the quiet-hex RT scene: does the like pairs' offset go when the lattice melts (issue 16)?

``quiet_hex`` found that in its scene (``quiet_hex.SCENE`` + ``quiet_hex.LAW``: 32 × 32, ρ 4.6188 /
10.392 on commensurate hex lattices, y_size 0.5, g 0.1, TSC, direct coupling, ``cubic`` r_eq 1.0,
A 0.05, χ 2.0, balanced start) the like pairs alone (χ = 0) take +8…+27·1e-4 off γ² at m = 2–4,
where the fluid mean field says −0.2…−1.9, near the elastic-shear estimate of a cold *solid*
(``quiet_hex.shear_estimate``). Here the same scene is melted first.

* **Thermal start** (``thermal_start``): the library's melt (``jaxpic.scenes._liquid.melt``, what
  ``rayleigh_taylor(sr_start="liquid")`` runs; here also for the no-force scene) of the scene's
  loaded, balanced state (seed off): particle velocities drawn Gaussian with temperature T per
  unit mass (⟨v_x²⟩ = ⟨v_y²⟩ = T, c_s² units), the mean of each ``BAND``-cell row band removed;
  then the scene's own step (one compiled scan, gravity on, B_z as loaded and then advected) for
  ``T_EQ`` time units with a velocity-rescaling
  thermostat every ``EVERY`` steps: in each row band the band-mean velocity is removed (no net
  flow, the vertical sound damped) and the rest rescaled to T. B_z and the balance are not rebuilt:
  the equilibration lets the fluid settle to its own balance with the kinetic pressure nT in it.
* **Melting checks** at the end of the equilibration, for each fluid's bulk (|y − 16| > 3, walls
  2 cells off): the Lindemann ratio √⟨Δr²⟩/a (displacement from the loaded lattice site, band drift
  removed, a = 1/j the lattice spacing), its growth over the last half (a liquid's MSD grows, a
  solid's saturates), the global bond-orientational order |⟨ψ6⟩| (six nearest neighbours; 1 for the
  perfect lattice), and the pair distribution g(r) at the lattice's second-shell distance √3 a
  against its value at the mid-point between the first two shells.
* **Seeded runs** (thermostat off): from the equilibrated state of each physics (no force, χ = 0,
  the law) the RT seed of ``rayleigh_taylor(mode=m, amplitude=...)`` — its node field (eqs. 24–25,
  ``seed_nodes``) gathered at the equilibrated positions — is added to the thermal velocities, and
  the state runs ``T_RUN`` units with a snapshot every unit; the same state unseeded is the noise
  reference. a(t) = Σ v_y cos(kx)/N (``direct_swings.cos_series``); rates are one line through
  ln|a| over ``LATE`` (as ``quiet_hex``) and over ``EARLY``, and 10-unit slopes, of the seeded run
  (raw) and of seeded − unseeded (diff: the same thermal noise, so the difference is the seed's
  linear response while the noise is small). Without the thermostat the unseeded runs' noise grows
  (their T rises ×1.5 by t = 20, ×10–25 by t = 45) and the slopes fall from t_mid ≈ 25–30, so the
  late window is biased; the early one (chosen after seeing the slopes) sits at their top.
* Δγ² = γ²(none) − γ²(law / χ = 0) from the diff rates (thermal none as reference, so nT is
  common), against ``quiet_hex``'s cold-start numbers (seed 1e-2), the mean field and σ
  (``pair_sigma_scene`` theory of the scene at y_size 0.5); also against the cold none's rate; the
  mixing across y_int of the unseeded runs (crossed fractions, penetration percentiles).

Units: cells Δ, c_s, Δ/c_s; T in c_s²; γ in c_s/Δ; Δγ² printed in 1e-4.

Usage: ``python benchmarks/liquid_start.py [--cache DIR] [--temps 1e-4 3e-4 1e-3 3e-3]
[--t-prod 3e-4 1e-3] [--modes 2 3 4] [--amplitude 1e-2 3e-2] [--t-eq 10] [--t-run 45] [--rng 1 2]
[--rng-t 3e-4]``; writes
``benchmarks/results/liquid_start.{json,md}``. Runs are cached (``.npz`` per key). On two shared
cores each 7648-particle equilibration (200 steps, thermostat every 10) takes 1–10 s after its
compile and each production run to t = 45 2–40 s; the default set (16 equilibrations, 54 seeded
and 12 unseeded runs: two T × two seeds, and two more thermal draws at T 3e-4, seed 1e-2) about
12 min uncached.
"""

from __future__ import annotations

import argparse
import dataclasses
import hashlib
import json
import math
import pathlib
import sys
import time

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).parent))
import direct_swings as ds  # noqa: E402  (sets jax_enable_x64)
import jax.numpy as jnp  # noqa: E402
import pair_sigma_scene as ps  # noqa: E402
import quiet_hex as qh  # noqa: E402

from jaxpic.scenes import _liquid as liquid  # noqa: E402

OUT = pathlib.Path(__file__).parent / "results"
BAND, EVERY = liquid.MELT_BAND, liquid.MELT_EVERY  # the library's thermostat: 2-cell bands, every 10 steps
T_EQ, T_RUN, LATE, EARLY = 10.0, 45.0, (20.0, 35.0), (15.0, 27.0)
T_TEMP = (0, 10, 20, 30, 45)
PHYS = {"none": dict(law=False), "chi0": dict(law=True, over=dict(sr_cross=0.0)), "law": dict(law=True, over={})}
COLD = {2: dict(d_law=7.3e-4, d_chi0=7.5e-4, g_none=0.1088), 3: dict(d_law=17.3e-4, d_chi0=14.3e-4, g_none=0.1215),
        4: dict(d_law=31.3e-4, d_chi0=21.7e-4, g_none=0.1268)}
# quiet_hex's cold start at seed 1e-2 (results/quiet_hex.md)


def scene(phys, **over):
    from jaxpic.scenes import rayleigh_taylor

    p = PHYS[phys]
    return rayleigh_taylor(**qh.kw(dict(p.get("over", {}), **over), law=p["law"]))


def bands(y):
    """Each particle's thermostat band (the library's: ``jaxpic.scenes._liquid.bands``)."""
    return np.asarray(liquid.bands(jnp.asarray(y), qh.SCENE["ny"])[0])


def thermostat(v, y, T):
    """v with each row band's mean removed and the rest rescaled to temperature T (per component):
    the library's ``jaxpic.scenes._liquid.thermostat``, float64 NumPy."""
    return np.asarray(liquid.thermostat(jnp.asarray(v, jnp.float64), jnp.asarray(y), T, qh.SCENE["ny"]), np.float64)


def psi6(x, lx, sel):
    """|⟨ψ6⟩| over particles ``sel`` (six nearest neighbours, x periodic)."""
    from scipy.spatial import cKDTree

    pad = np.concatenate([x, x + [lx, 0], x - [lx, 0]])
    tree = cKDTree(pad)
    _, idx = tree.query(x[sel], k=7)
    d = pad[idx[:, 1:]] - x[sel][:, None, :]
    ang = np.arctan2(d[..., 1], d[..., 0])
    return float(np.abs(np.mean(np.exp(6j * ang))))


def gofr(x, lx, sel, rho, rmax=1.5, dr=0.02):
    """g(r) of particles ``sel`` against all (x periodic), normalised by the bulk density ``rho``."""
    from scipy.spatial import cKDTree

    pad = np.concatenate([x, x + [lx, 0], x - [lx, 0]])
    tree = cKDTree(pad)
    edges = np.arange(0.0, rmax + dr, dr)
    pairs = tree.query_ball_point(x[sel], rmax)
    r = np.concatenate([np.hypot(*(pad[p] - x[sel][i]).T) for i, p in enumerate(pairs)])
    h, _ = np.histogram(r[r > 1e-9], edges)
    shell = math.pi * (edges[1:] ** 2 - edges[:-1] ** 2)
    return 0.5 * (edges[1:] + edges[:-1]), h / (sel.sum() * rho * shell)


def melt_checks(x0, x, disp, lx, disp_half):
    """Lindemann ratio, its growth, |⟨ψ6⟩| (now and for the loaded lattice) and g(r) contrast per fluid's bulk."""
    out = {}
    y0 = x0[:, 1]
    for name, j, sel in (("light", 2, (y0 > 2) & (y0 < qh.SCENE["y_int"] - 3)),
                         ("heavy", 3, (y0 > qh.SCENE["y_int"] + 3) & (y0 < qh.SCENE["ny"] - 2))):
        a = 1.0 / j
        b = bands(y0)
        d = disp.copy()
        dh = disp_half.copy()
        for i in np.unique(b):  # band drift off
            s = b == i
            d[s] -= d[s].mean(axis=0)
            dh[s] -= dh[s].mean(axis=0)
        msd, msd_h = float(np.mean(np.sum(d[sel] ** 2, axis=1))), float(np.mean(np.sum(dh[sel] ** 2, axis=1)))
        rho = qh.hex_lattice_density(j)
        r, g = gofr(x, lx, sel & (x[:, 1] > 2) & (x[:, 1] < qh.SCENE["ny"] - 2), rho)
        at = lambda rr: float(g[int(np.argmin(np.abs(r - rr)))])  # noqa: E731
        r0, g0 = gofr(x0, lx, sel, rho)
        at0 = lambda rr: float(g0[int(np.argmin(np.abs(r0 - rr)))])  # noqa: E731
        out[name] = dict(a=a, lindemann=math.sqrt(msd) / a, lindemann_half=math.sqrt(msd_h) / a,
                         psi6=psi6(x, lx, sel), psi6_loaded=psi6(x0, lx, sel),
                         g_first=float(np.max(g[(r > 0.5 * a) & (r < 1.3 * a)])),
                         g_sqrt3a=at(math.sqrt(3) * a), g_mid=at(0.5 * (1 + math.sqrt(3)) * a),
                         g_2a=at(2 * a), g_loaded_first=float(np.max(g0[(r0 > 0.5 * a) & (r0 < 1.3 * a)])),
                         g=[[float(u), float(w)] for u, w in zip(r, g)])
    return out


def _file(cache, key):
    return cache / (hashlib.md5(json.dumps(key, sort_keys=True).encode()).hexdigest() + ".npz")


def thermal_start(cache, phys, T, t_eq=None, rng_seed=0):
    """Equilibrated state (x, v, b, t, step, species) of ``phys`` at temperature T, and its checks:
    the library's melt (``jaxpic.scenes._liquid.melt``, what ``sr_start="liquid"`` runs; here also
    for the no-force scene) of the balanced scene."""
    t_eq = T_EQ if t_eq is None else t_eq
    key = dict(kind="eq", phys=phys, T=T, t_eq=t_eq, rng=rng_seed, every=EVERY, band=BAND)
    f = _file(cache, key)
    if f.exists():
        z = dict(np.load(f, allow_pickle=True))
        return z, json.loads(str(z["checks"]))
    sc = scene(phys)
    lx = float(qh.SCENE["nx"])
    x0 = np.asarray(sc.state.x, np.float64)
    t0 = time.time()
    st, rec = liquid.melt(sc.config, sc.params, sc.state, temperature=T, seed=rng_seed,
                          n_blocks=liquid.melt_blocks(t_eq, float(sc.params.dt)), fluid=x0[:, 1] > qh.SCENE["y_int"])
    wall = time.time() - t0
    x = np.asarray(st.x, np.float64)
    temps = rec["temperature"][1:, 0]  # after each block, before its rescale (row 0: the draw)
    checks = dict(phys=phys, T=T, t_eq=t_eq, wall_s=wall, temp_before_rescale=[float(temps[0]), float(temps[len(temps) // 2]), float(temps[-1])],
                  **melt_checks(x0, x, rec["displacement"], lx, rec["displacement_half"]))
    z = dict(x=x, v=np.asarray(st.v, np.float64), b=np.asarray(st.b, np.float64), t=float(st.t), step=int(st.step),
             x0=x0, checks=json.dumps(checks))
    np.savez(f, **z)
    return dict(np.load(f, allow_pickle=True)), checks


def seeded_state(sc, eq, mode, amplitude):
    """``sc``'s state at t = 0 on the equilibrated ``eq`` (x, v, b), with the RT seed of mode
    ``mode`` at ``amplitude`` added to v (0: unseeded) and the neighbour list built at x."""
    import jax.numpy as jnp

    from jaxpic.grid import Grid
    from jaxpic.interp import Shape, gather, stencil
    from jaxpic.scenes.rayleigh_taylor import seed_nodes

    st = sc.state
    x = jnp.asarray(eq["x"], st.x.dtype)
    v = eq["v"].copy()
    if amplitude > 0:
        s = qh.SCENE
        grid = Grid(s["nx"], s["ny"])
        nodes = seed_nodes(grid, mode=mode, amplitude=amplitude, y_int=s["y_int"], y_size=s["y_size"])
        v = v + np.asarray(gather(stencil(grid, x, Shape.parse(sc.settings["shape"])), jnp.asarray(nodes, st.x.dtype),
                                  (1.0, -1.0)), np.float64)
    nb = st.neighbors
    if nb is not None:
        from jaxpic import neighbors as nl

        nb = nl.allocate(sc.config.sr_neighbors, x)
    st = dataclasses.replace(st, x=x, v=jnp.asarray(v, st.v.dtype), b=jnp.asarray(eq["b"], st.v.dtype),
                             t=jnp.asarray(0.0, st.t.dtype), step=jnp.asarray(0, st.step.dtype), neighbors=nb)
    return st


def production(cache, phys, T, mode, amplitude, t_run=T_RUN, t_eq=None, rng_seed=0):
    """t (from the end of the equilibration), x, v snapshots every unit of the thermostat-free run
    from ``phys``'s thermal start at T, seeded with mode ``mode`` at ``amplitude`` (0: unseeded)."""
    import jaxpic

    t_eq = T_EQ if t_eq is None else t_eq
    key = dict(kind="run", phys=phys, T=T, t_eq=t_eq, mode=mode, amp=amplitude, t_run=t_run, every=EVERY,
               **({"rng": rng_seed} if rng_seed else {}))
    f = _file(cache, key)
    if f.exists():
        return dict(np.load(f))
    eq, _ = thermal_start(cache, phys, T, t_eq, rng_seed)
    sc = scene(phys, mode=mode if amplitude > 0 else 2)
    st = seeded_state(sc, eq, mode, amplitude)
    every = int(round(1.0 / float(sc.params.dt)))
    t0 = time.time()
    res = jaxpic.simulate(dataclasses.replace(sc, state=st), every * int(round(t_run)), save_every=every,
                          snapshot_every=every, progress=False)
    sn = res.snapshots
    z = dict(t=np.array([q["t"] for q in sn]), x=np.stack([q["positions"] for q in sn]),
             v=np.stack([q["velocities"] for q in sn]), wall_s=np.array(time.time() - t0))
    np.savez(f, **z)
    return z


def rate(t, a, window=LATE):
    sel = (t >= window[0]) & (t <= window[1])
    return float(np.polyfit(t[sel], np.log(np.abs(a[sel])), 1)[0])


def temperature(r):
    """Temperature (band-mean velocity removed, per component) at each snapshot, c_s²."""
    out = []
    for x, v in zip(r["x"], r["v"]):
        b = bands(x[:, 1])
        w = v.copy()
        for i in np.unique(b):
            s = b == i
            w[s] -= w[s].mean(axis=0)
        out.append(0.5 * float(np.mean(np.sum(w ** 2, axis=1))))
    return np.array(out)


def interface_mix(x0, x):
    """Mixing across y_int: the fraction of light-loaded particles above y_int and of heavy-loaded ones
    below it, and the 99th / 1st percentile of their heights less y_int (cells; loaded: −0.2, +0.1)."""
    yi = qh.SCENE["y_int"]
    lo, hi = x0[:, 1] < yi, x0[:, 1] > yi
    return dict(light_above=float(np.mean(x[lo, 1] > yi)), heavy_below=float(np.mean(x[hi, 1] < yi)),
                light_p99=float(np.percentile(x[lo, 1], 99) - yi), heavy_p1=float(np.percentile(x[hi, 1], 1) - yi))


def seeded(cache, T, modes, amplitude, t_run, rng=0):
    cfg = qh.CFG
    th = {r["m"]: r for r in ps.cached(cache, dict(scan=cfg, n=ps.N_FINE, modes=ps.MODES), lambda: ps.scan_one(cfg))["rows"]}
    base = {w: production(cache, w, T, 2, 0.0, t_run, rng_seed=rng) for w in PHYS}
    temp = {w: [float(temperature(dict(x=base[w]["x"][[i]], v=base[w]["v"][[i]]))[0])
                for i in (int(np.argmin(np.abs(base[w]["t"] - tt))) for tt in T_TEMP)] for w in PHYS}
    x0 = thermal_start(cache, "law", T, rng_seed=rng)[0]["x0"]
    width = {w: {f"t{tt:g}": interface_mix(x0, base[w]["x"][int(np.argmin(np.abs(base[w]["t"] - tt)))]) for tt in (0, 20, 35)}
             for w in PHYS}
    rows = []
    for m in modes:
        raw, diff, noise, sl, early = {}, {}, {}, {}, {}
        for w in PHYS:
            r = production(cache, w, T, m, amplitude, t_run, rng_seed=rng)
            t, a = ds.cos_series(r, m)
            _, a0 = ds.cos_series(base[w], m)
            raw[w], diff[w] = rate(t, a), rate(t, a - a0)
            early[w] = rate(t, a - a0, EARLY)
            noise[w] = dict(a_seed_1=float(abs(a[1] - a0[1])), a_noise_1=float(abs(a0[1])),
                            a_seed_end=float(abs(a[-1] - a0[-1])), a_noise_end=float(abs(a0[-1])))
            sl[w] = ds.slopes(t, a - a0)
            print("run", T, m, w, round(float(r["wall_s"])), raw[w], diff[w], flush=True)
        d_law, d_chi0 = diff["none"] ** 2 - diff["law"] ** 2, diff["none"] ** 2 - diff["chi0"] ** 2
        d_early = {w: early["none"] ** 2 - early[w] ** 2 for w in ("chi0", "law")}
        d_coldref = {w: COLD[m]["g_none"] ** 2 - diff[w] ** 2 for w in PHYS}
        rows.append(dict(m=m, raw=raw, diff=diff, early=early, d_early=d_early, d_coldref=d_coldref, noise=noise, slopes=sl, d_law=d_law, d_chi0=d_chi0,
                         labels=d_law - d_chi0, d_mf=th[m]["d_law"], d_sigma=th[m]["d_sigma"],
                         d_mf_chi0=-{2: 0.2e-4, 3: 0.8e-4, 4: 1.9e-4}[m], cold=COLD[m]))
    return dict(T=T, amplitude=amplitude, rng=rng, temperature_runs=temp, interface=width, rows=rows)


def write_md(res, path):
    e = lambda v: f"{v * 1e4:+.1f}"  # noqa: E731
    L = ["# A liquid start for the quiet-hex RT scene", "",
         "Generated by `python benchmarks/liquid_start.py` (see its docstring). Scene: `quiet_hex`'s (32 × 32, ρ 4.6188 / "
         "10.392 hex, y_size 0.5, g 0.1, TSC, direct, `cubic` r_eq 1.0, A 0.05, χ 2.0 or 0, balanced start), "
         f"equilibrated {res['t_eq']:g} units at temperature T (thermostat: every {EVERY} steps, {BAND:g}-cell row bands, "
         "band mean removed, rescaled to T), then run thermostat-free. Δγ² in 1e-4.", "",
         "**Melting** (end of equilibration; bulk of each fluid; Lindemann √⟨Δr²⟩/a at half and end of the "
         "equilibration; |⟨ψ6⟩| now (loaded); g(r): first peak, at √3 a (hex 2nd shell), at the mid-point "
         "(1+√3)a/2, at 2a; loaded lattice first peak):", "",
         "| physics | T | fluid | Lindemann half, end | ψ6 (loaded) | g first | g √3a | g mid | g 2a | T measured (start, mid, end) | wall s |",
         "|---|---|---|---|---|---|---|---|---|---|---|"]
    for c in res["melt"]:
        for fl in ("light", "heavy"):
            q = c[fl]
            L.append(f"| {c['phys']} | {c['T']:g} | {fl} | {q['lindemann_half']:.3f}, {q['lindemann']:.3f} | {q['psi6']:.3f} "
                     f"({q['psi6_loaded']:.3f}) | {q['g_first']:.2f} | {q['g_sqrt3a']:.2f} | {q['g_mid']:.2f} | {q['g_2a']:.2f} | "
                     + ", ".join(f"{v:.4f}" for v in c["temp_before_rescale"]) + f" | {c['wall_s']:.0f} |")
    for sd in res.get("seeded", []):
        L += ["", f"**Seeded at T = {sd['T']:g}, amplitude {sd['amplitude']:g}, noise seed {sd.get('rng', 0)}** (late: one line through ln|a| over "
              f"t = {LATE[0]:g}–{LATE[1]:g} after the equilibration; raw: the seeded run; diff: seeded − unseeded; "
              "Δγ² from diff; cold: `quiet_hex` seed 1e-2; MF: mean field, χ 2 and χ 0; labels = law − χ = 0; "
              f"T of the unseeded runs at t = {', '.join(f'{u:g}' for u in T_TEMP)}: " + "; ".join(
                  f"{w} " + ", ".join(f"{v:.4f}" for v in tt) for w, tt in sd["temperature_runs"].items()) + "):", "",
              "| m | raw γ: none, χ0, law | diff γ: none, χ0, law | Δγ² χ = 0 (cold; MF) | Δγ² law (cold; MF, σ) | labels (cold; MF) | |a| seed / noise at t = 1 (law) |",
              "|---|---|---|---|---|---|---|"]
        for r in sd["rows"]:
            c, nz = r["cold"], r["noise"]["law"]
            L.append(f"| {r['m']} | " + ", ".join(f"{r['raw'][w]:.4f}" for w in PHYS) + " | "
                     + ", ".join(f"{r['diff'][w]:.4f}" for w in PHYS)
                     + f" | {e(r['d_chi0'])} ({e(c['d_chi0'])}; {e(r['d_mf_chi0'])}) | {e(r['d_law'])} ({e(c['d_law'])}; "
                     f"{e(r['d_mf'])}, {e(r['d_sigma'])}) | {e(r['labels'])} ({e(c['d_law'] - c['d_chi0'])}; "
                     f"{e(r['d_mf'] - r['d_mf_chi0'])}) | {nz['a_seed_1']:.1e} / {nz['a_noise_1']:.1e} |")
        L += ["", "Against the cold start's no-force rate (`quiet_hex`, seed 1e-2: 0.1088, 0.1215, 0.1268) instead of the "
              "thermal none: Δγ² = γ²(cold none) − γ²(thermal, diff) for none, χ = 0, law:", ""]
        for r in sd["rows"]:
            L.append(f"* m = {r['m']}: " + ", ".join(e(r["d_coldref"][w]) for w in PHYS))
        L += ["", f"Early window t = {EARLY[0]:g}–{EARLY[1]:g} (diff): γ none, χ0, law; Δγ² χ = 0, law; labels:", ""]
        for r in sd["rows"]:
            L.append(f"* m = {r['m']}: " + ", ".join(f"{r['early'][w]:.4f}" for w in PHYS) + f"; {e(r['d_early']['chi0'])}, "
                     f"{e(r['d_early']['law'])}; {e(r['d_early']['law'] - r['d_early']['chi0'])}")
        L += ["", "Mixing of the unseeded runs (light-loaded above y_int, heavy-loaded below, fractions; their 99th / 1st "
              "percentile height − y_int, cells) at t = 0, 20, 35 of the run:", ""]
        for w, v in sd["interface"].items():
            L.append(f"* {w}: " + "; ".join(f"t {q[1:]}: {u['light_above']:.3f}, {u['heavy_below']:.3f} "
                                            f"({u['light_p99']:+.2f}, {u['heavy_p1']:+.2f})" for q, u in v.items()))
        L += ["", "10-unit slopes of ln|diff| (t_mid: none / χ = 0 / law):", ""]
        for r in sd["rows"]:
            s = r["slopes"]
            L.append(f"* m = {r['m']}: " + "; ".join(f"{a[0]:.0f}: {a[1]:.4f}/{b[1]:.4f}/{d[1]:.4f}"
                                                   for a, b, d in zip(s["none"], s["chi0"], s["law"])))
    path.write_text("\n".join(L) + "\n")


def main():
    global T_EQ
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cache", type=pathlib.Path, default=pathlib.Path("/tmp/liquid_start"))
    ap.add_argument("--temps", type=float, nargs="*", default=[1e-4, 3e-4, 1e-3, 3e-3])
    ap.add_argument("--melt-phys", nargs="*", default=["chi0", "law"])
    ap.add_argument("--t-prod", type=float, nargs="*", default=[3e-4, 1e-3], help="temperatures for the seeded runs")
    ap.add_argument("--modes", type=int, nargs="*", default=[2, 3, 4])
    ap.add_argument("--amplitude", type=float, nargs="*", default=[1e-2, 3e-2])
    ap.add_argument("--t-eq", type=float, default=T_EQ)
    ap.add_argument("--rng", type=int, nargs="*", default=[1, 2], help="further noise realisations (thermal draws)")
    ap.add_argument("--rng-t", type=float, nargs="*", default=[3e-4], help="... at these T, first amplitude")
    ap.add_argument("--t-run", type=float, default=T_RUN)
    args = ap.parse_args()
    T_EQ = args.t_eq
    args.cache.mkdir(parents=True, exist_ok=True)
    res = dict(t_eq=args.t_eq, melt=[])
    for T in args.temps:
        for w in args.melt_phys + [w for w in PHYS if w not in args.melt_phys and T in args.t_prod]:
            _, c = thermal_start(args.cache, w, T, args.t_eq)
            c = {k: ({a: b for a, b in v.items() if a != "g"} if isinstance(v, dict) else v) for k, v in c.items()}
            res["melt"].append(c)
            print("melt", w, T, {f: (round(c[f]["lindemann"], 3), round(c[f]["psi6"], 3)) for f in ("light", "heavy")},
                  round(c["wall_s"]), flush=True)
    res["seeded"] = [seeded(args.cache, T, args.modes, a, args.t_run) for T in args.t_prod for a in args.amplitude]
    res["seeded"] += [seeded(args.cache, T, args.modes, args.amplitude[0], args.t_run, rng=n) for T in args.rng_t for n in args.rng]
    OUT.mkdir(exist_ok=True)
    (OUT / "liquid_start.json").write_text(json.dumps(res, indent=1))
    write_md(res, OUT / "liquid_start.md")
    print((OUT / "liquid_start.md").read_text())


if __name__ == "__main__":
    main()
