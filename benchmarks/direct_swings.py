"""What grows in the direct-coupled labelled RT runs of ``pair_sigma_scene`` (issue 16).

The scene is ``pair_sigma_scene``'s ``g0.1-ys1-direct``: ``rayleigh_taylor`` 32 × 32, float64,
ρ 2 → 6 over a tanh of 1 cell at y = 16, g = 0.1, ``cubic`` pair law with r_eq = 1.5 and
A = 0.05, two-fluid labels with χ = 1.2, ``sr_start="balanced"``, ``n_row`` = 128, dt = 0.05,
ν = 0, CIC. Each case (``CASES``) changes one or two knobs (coupling, χ, dt, n_row, ν, the start,
the shape) and runs unseeded to t = 50 with snapshots every time unit.

From the snapshots it measures

* the v_y spectrum over all particles, A_m(t) = |Σ_p v_{y,p} e^{i k_m x_p}| / N for
  m = 0…64 (k_m = 2π m / 32; 64 is the loaded lattice's Nyquist at n_row = 128), c_s;
* where it lives: the rms v_y per 2-cell row band, split into low modes (m = 1–16) and the rest,
  c_s;
* the label interface's height spectrum, ĥ_m = |Σ_light e^{i k_m x_p}| / (ρ1 L_x), cells (the
  light fluid's column count over its density; m ≥ 1 only);
* e-folding rates: least-squares slopes of ln A_m over 10-unit windows and over t = 30–50, c_s/Δ;
* the harmonic modes of each case's loaded bulk lattices under the like pairs alone
  (``lattice_modes``), and in a seeded run how much of the seed sits on its particle-scale
  multiples (``alias_track``).

Seeded cases (``--seeded``) rerun ``pair_sigma_scene``'s m = 2, 3, 4 runs with a remedy, beside
no force and χ = 0, and report the late rates (t = 20–40) and the σ implied per mode against the
static σ with ``pair_sigma_scene``'s own functions.

Units: cells Δ, c_s, Δ/c_s. Usage: ``python benchmarks/direct_swings.py [--cache DIR]
[--cases NAME ...] [--seeded]``; writes ``benchmarks/results/direct_swings.{json,md}`` and
``direct_swings.png``. Runs are cached (``.npz`` per run, ≈7 MB); each 32 × 32 run to t = 50 takes
10–50 s on two shared cores, all of them about 10 min uncached.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import pathlib
import sys
import time

import jax
import numpy as np

jax.config.update("jax_enable_x64", True)
sys.path.insert(0, str(pathlib.Path(__file__).parent))

OUT = pathlib.Path(__file__).parent / "results"
NX = LY = 32
T_END, M_MAX, BAND = 50.0, 64, 2.0
SCENE = dict(nx=NX, ny=LY, y_int=16.0, y_size=1.0, rho1=2.0, rho2=6.0, pm_top=6.0, dtype="float64", g=0.1,
             mode=2, amplitude=0.0, n_row=128, dt=0.05)
LAW = dict(short_range="cubic", r_eq=1.5, sr_amplitude=0.05, sr_start="balanced", sr_coupling="direct", sr_cross=1.2)
CASES = {
    "direct": {},
    "direct-chi0": dict(sr_cross=0.0),
    "grid": dict(sr_coupling="grid"),
    "none": dict(short_range="none"),
    "direct-dt0.025": dict(dt=0.025),
    "direct-nrow64": dict(n_row=64),
    "direct-nrow192": dict(n_row=192),
    "direct-nrow96": dict(n_row=96),
    "direct-chi0-nrow96": dict(n_row=96, sr_cross=0.0),
    "direct-nrow96-relaxed": dict(n_row=96, sr_start="relaxed"),
    "direct-tsc": dict(shape="tsc"),
    "direct-nrow96-tsc": dict(n_row=96, shape="tsc"),
    "direct-nu0.02": dict(nu=0.02),
    "direct-nu0.05": dict(nu=0.05),
    "direct-paper-start": dict(sr_start="paper"),
    "direct-relaxed": dict(sr_start="relaxed"),
    "grid-chi0": dict(sr_coupling="grid", sr_cross=0.0),
}


def scene_kw(case):
    kw = {**SCENE, **LAW, **CASES[case]} if isinstance(case, str) else dict(case)
    if kw.get("short_range") == "none":
        kw = {k: v for k, v in kw.items() if k not in LAW}
    return kw


def run(kw):
    """One run of ``rayleigh_taylor(**kw)`` to T_END: snapshot t, x, v, species every time unit."""
    import jaxpic
    from jaxpic.scenes import rayleigh_taylor

    sc = rayleigh_taylor(**kw)
    dt = float(sc.params.dt)
    every = int(round(1.0 / dt))
    n = every * int(round(T_END))
    t0 = time.time()
    res = jaxpic.simulate(sc, n, save_every=every, snapshot_every=every, progress=False)
    sn = res.snapshots
    sp = sn[0]["state"].get("species")
    return dict(t=np.array([s["t"] for s in sn]), x=np.stack([s["positions"] for s in sn]),
                v=np.stack([s["velocities"] for s in sn]),
                species=np.zeros(sn[0]["positions"].shape[0]) if sp is None else np.asarray(sp),
                wall_s=np.array(time.time() - t0))


def cached_run(cache, kw):
    f = cache / (hashlib.md5(json.dumps(kw, sort_keys=True).encode()).hexdigest() + ".npz")
    if not f.exists():
        np.savez(f, **run(kw))
    return dict(np.load(f))


def spectra(r, rho1=SCENE["rho1"], y_int=SCENE["y_int"]):
    """A_m(t) of v_y (m = 0…M_MAX), c_s; rms v_y per BAND-cell row band, low (m 1–16) and high
    (m > 16 and the rest) parts, c_s; ĥ_m(t) of the label interface (m 1–16), cells."""
    x, v, t = r["x"], r["v"], r["t"]
    n = x.shape[1]
    m = np.arange(M_MAX + 1)
    ph = np.exp(1j * 2 * np.pi * m[None, None, :] * x[:, :, 0, None] / NX)  # [t, p, m]
    vy = v[:, :, 1]
    amp = np.abs(np.einsum("tp,tpm->tm", vy, ph)) / n
    light = (r["species"] == 0) if r["species"].any() else (r["x"][0, :, 1] < y_int)
    h = np.abs(np.einsum("tp,tpm->tm", light[None, :].astype(float), ph[:, :, :17])) / (rho1 * NX)
    nb = int(LY / BAND)
    band = np.clip((x[:, :, 1] // BAND).astype(int), 0, nb - 1)
    low = np.zeros((len(t), nb)); tot = np.zeros((len(t), nb))
    for b in range(nb):
        sel = band == b
        for it in range(len(t)):
            s = sel[it]
            if s.sum() < 4:
                continue
            xs, vs = x[it, s, 0], vy[it, s]
            ms = np.arange(1, 17)
            c = np.exp(1j * 2 * np.pi * ms[:, None] * xs[None, :] / NX) @ vs / s.sum()
            low[it, b] = math.sqrt(2 * np.sum(np.abs(c) ** 2))
            tot[it, b] = math.sqrt(np.mean(vs ** 2))
    return dict(t=t, amp=amp, h=h, band_low=low, band_rms=tot)


def slopes(t, a, window=10.0, step=5.0):
    """10-unit least-squares slopes of ln a, every 5 units: [(t_mid, slope)], c_s/Δ."""
    dt = t[1] - t[0]
    n, s = int(round(window / dt)), int(round(step / dt))
    la = np.log(np.maximum(np.abs(a), 1e-300))
    return [(float(t[i + n // 2]), float(np.polyfit(t[i:i + n + 1], la[i:i + n + 1], 1)[0])) for i in range(0, len(t) - n, s)]


def low_rms(s):
    """rms over m = 1–16 of A_m(t), c_s."""
    return np.sqrt(np.sum(s["amp"][:, 1:17] ** 2, axis=1))


def bulk_lattice(x0, y):
    """(x spacing, row spacing, x offset of the next row), cells, of the loaded row nearest y."""
    ys = np.unique(np.round(x0[:, 1], 9))
    i = int(np.argmin(np.abs(ys - y)))
    r0, r1 = np.sort(x0[np.abs(x0[:, 1] - ys[i]) < 1e-9, 0]), np.sort(x0[np.abs(x0[:, 1] - ys[i + 1]) < 1e-9, 0])
    ax = float(np.median(np.diff(r0)))
    return ax, float(ys[i + 1] - ys[i]), float((r1[0] - r0[0]) % ax)


def lattice_modes(ax, dy, off, law=LAW, modes=(1, 2, 4, 8, 16, 24, 32, 40, 48), n_qy=41):
    """Harmonic modes of an infinite staggered lattice (x spacing ``ax``, rows ``dy`` apart, every
    other row shifted by ``off``; cells) under the like-pair law alone (no grid forces, mass 1):
    for each m, the least ω² over q_y (c_s²/Δ²) and the growth rate √(−ω²) where it is negative
    (c_s/Δ). The dynamical matrix is Σ_j Φ(R_j)(1 − cos q·R_j), Φ = U″ r̂r̂ + U′/r (1 − r̂r̂)."""
    import jax.numpy as jnp
    from jaxpic.forces import short_range as sr

    p = sr.make_short_range_params(jnp.float64, sr_amplitude=law["sr_amplitude"], r_eq=law["r_eq"], sr_cross=0.0)
    du = jax.vmap(jax.grad(lambda r: sr.pair_potential(law["short_range"], r, p)))
    d2u = jax.vmap(jax.grad(jax.grad(lambda r: sr.pair_potential(law["short_range"], r, p))))
    nj, ni = int(law["r_eq"] / dy) + 2, int(law["r_eq"] / ax) + 2
    R = np.array([(i * ax + (off if j % 2 else 0.0), j * dy) for j in range(-nj, nj + 1) for i in range(-ni, ni + 1)])
    r = np.hypot(R[:, 0], R[:, 1])
    R, r = R[(r > 1e-9) & (r < law["r_eq"])], r[(r > 1e-9) & (r < law["r_eq"])]
    u1, u2 = np.asarray(du(jnp.asarray(r))), np.asarray(d2u(jnp.asarray(r)))
    nn = R[:, :, None] * R[:, None, :] / r[:, None, None] ** 2
    phi = u2[:, None, None] * nn + (u1 / r)[:, None, None] * (np.eye(2) - nn)
    out = []
    for m in modes:
        qx = 2 * np.pi * m / NX
        w = min((np.linalg.eigvalsh(np.einsum("jab,j->ab", phi, 1 - np.cos(qx * R[:, 0] + qy * R[:, 1])))[0], qy)
                for qy in np.linspace(0.0, np.pi / dy, n_qy))
        out.append(dict(m=m, omega2=float(w[0]), qy=float(w[1]), rate=math.sqrt(max(-w[0], 0.0))))
    return dict(neighbours=int(len(r)), modes=out)


def unseeded_summary(case, r, s):
    t, A = s["t"], s["amp"]
    lo = low_rms(s)
    late = (t >= 30) & (t <= 50)
    early = t >= 5
    it = -1
    x0 = r["x"][0]
    zig = scene_kw(case)["n_row"] // 2  # every other particle of a row lifted: that sub-lattice's mode
    cand = [m for m in range(1, M_MAX + 1) if m != zig]
    mpk = cand[int(np.argmax(A[it, cand]))]
    return dict(case=case, kw={k: v for k, v in scene_kw(case).items() if not isinstance(v, (list, dict))},
                n_particles=int(x0.shape[0]), wall_s=float(r["wall_s"]),
                low_rms_10=float(lo[np.argmin(np.abs(t - 10))]), low_rms_50=float(lo[it]),
                low_rate_30_50=float(np.polyfit(t[late], np.log(lo[late]), 1)[0]),
                peak_m_50=mpk, peak_A_50=float(A[it, mpk]),
                A0_rms=float(np.sqrt(np.mean(A[early, 0] ** 2))), zig=zig, Azig_rms=float(np.sqrt(np.mean(A[early, zig] ** 2))) if zig <= M_MAX else None,
                band_low_50=s["band_low"][it].tolist(),
                band_rate_30_50=[float(np.polyfit(t[late], np.log(np.maximum(b[late], 1e-300)), 1)[0]) for b in s["band_low"].T], band_rms_2=s["band_rms"][np.argmin(np.abs(t - 2))].tolist(),
                light=bulk_lattice(x0, 8.0), heavy=bulk_lattice(x0, 24.0),
                slopes_low=slopes(t, lo), h_rms_50=float(np.sqrt(np.sum(s["h"][it, 1:] ** 2))))


# --- seeded runs with a remedy -----------------------------------------------------------------
REMEDY = dict(nu=0.05)  # set from the unseeded cases: the smallest ν tried that stops the growth


def seeded_kw(mode, which, remedy):
    """``pair_sigma_scene``'s run of ``g0.1-ys1-direct`` (seed 1e-3) with ``remedy`` on top; the
    no-force run takes the remedy too (ν acts on every particle)."""
    kw = dict(SCENE, **LAW, mode=mode, amplitude=1e-3, **remedy)
    if which == "none":
        kw = {k: v for k, v in kw.items() if k not in LAW}
    elif which == "chi0":
        kw["sr_cross"] = 0.0
    return kw


def cos_series(r, mode):
    """t, Σ_p v_y cos(k x_p)/N (``pair_law_linear.cos_amplitude`` on the snapshots), c_s."""
    k = 2 * np.pi * mode / NX
    return r["t"], np.sum(r["v"][:, :, 1] * np.cos(k * r["x"][:, :, 0]), axis=1) / r["x"].shape[1]


def seeded(cache, ps_cache, modes, remedy):
    """Late rates (t = 20–40), Δγ² and σ implied of the seeded m runs, with ``remedy`` and without
    (the latter read from ``pair_sigma_scene``'s cache, or run there)."""
    import pair_sigma_scene as ps

    c = ps.CHOICES["g0.1-ys1-direct"]
    th = {r["m"]: r for r in ps.cached(ps_cache, dict(scan=c, n=ps.N_FINE, modes=ps.MODES), lambda: ps.scan_one(c))["rows"]}
    s = ps.sigmas(c)
    rows = []
    for m in modes:
        k = 2 * math.pi * m / NX
        row = dict(m=m, k=k, gamma_theory_none=math.sqrt(th[m]["gamma2_none"]), gamma_theory_mf=math.sqrt(th[m]["gamma2_law"]),
                   gamma_theory_sigma=math.sqrt(ps.dc_gamma2(c, k, s["sigma_used"])), d_mf=th[m]["d_law"], d_sigma=th[m]["d_sigma"])
        for tag, rem in (("base", None), ("remedy", remedy)):
            ser = {}
            for w, chi, law in (("none", 0.0, False), ("chi0", 0.0, True), ("law", c["chi"], True)):
                if rem is None:
                    key = dict(run=c, mode=m, chi=chi, law=law, seed=ps.SEED, t_end=ps.T_END, n_row=ps.N_ROW)
                    g = ps.cached(ps_cache, key, lambda: ps.run(c, m, chi, law))
                    ser[w] = (np.asarray(g["t"]), np.asarray(g["a"]))
                else:
                    ser[w] = cos_series(cached_run(cache, seeded_kw(m, w, rem)), m)
            late = {w: ps.late_rate(*v) for w, v in ser.items()}
            d_law, d_chi0 = late["none"] ** 2 - late["law"] ** 2, late["none"] ** 2 - late["chi0"] ** 2
            row[tag] = dict(late=late, d_law=d_law, d_chi0=d_chi0,
                            sigma_implied=ps.implied_sigma(c, k, d_law) / s["sigma_used"],
                            sigma_implied_cross=ps.implied_sigma(c, k, d_law - d_chi0) / s["sigma_static_cross"],
                            slopes={w: slopes(*v) for w, v in ser.items()},
                            series={w: [v[0][::2].tolist(), v[1][::2].tolist()] for w, v in ser.items()})
        rows.append(row)
    return dict(sigma_static=s, remedy=remedy, rows=rows)


def alias_track(r, mode, remedy, times=(0, 5, 10, 15, 20, 25, 30)):
    """In a seeded run, at ``times``: A at the seeded m and at 2m; the largest A over the
    particle-scale multiples of m (17 ≤ m′ < n_row/2, the seed's partners on the loaded lattice),
    and over the m′ ≥ 1 that are not multiples of m (with those m′); c_s."""
    s = spectra(r)
    zig = SCENE["n_row"] // 2
    part = [m for m in range(17, min(zig, M_MAX + 1)) if m % mode == 0]
    rest = [m for m in range(1, M_MAX + 1) if m % mode]
    out = []
    for tt in times:
        it = int(np.argmin(np.abs(s["t"] - tt)))
        a = s["amp"][it]
        jp, jr = part[int(np.argmax(a[part]))], rest[int(np.argmax(a[rest]))]
        out.append(dict(t=float(s["t"][it]), a_seeded=float(a[mode]), a_harm=float(a[2 * mode]),
                        a_part=float(a[jp]), m_part=jp, a_rest=float(a[jr]), m_rest=jr))
    return dict(mode=mode, remedy=remedy, rows=out)


def figure(spec, sd, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    show = [c for c in ("direct", "direct-chi0", "grid", "direct-relaxed", "direct-nu0.05") if c in spec]
    fig, axs = plt.subplots(1, len(show) + 1, figsize=(3.2 * (len(show) + 1), 3.2), constrained_layout=True)
    for ax, c in zip(axs, show):
        s = spec[c]
        im = ax.pcolormesh(np.arange(1, M_MAX + 1), s["t"], np.log10(s["amp"][:, 1:] + 1e-20), vmin=-17, vmax=-2, shading="nearest")
        ax.set(title=c, xlabel="m", ylabel="t (Δ/c_s)")
    fig.colorbar(im, ax=axs[len(show) - 1], label="log10 A_m (c_s)")
    ax = axs[-1]
    if sd:
        for i, row in enumerate(sd["rows"]):
            for tag, ls in (("base", ":"), ("remedy", "-")):
                t, a = row[tag]["series"]["law"]
                ax.semilogy(t, np.abs(a), ls, color=f"C{i}", label=f"m={row['m']}" if tag == "remedy" else None)
        ax.set(title=f"seeded law |a|: ν 0 dotted, {sd['remedy'].get('nu')} solid", xlabel="t (Δ/c_s)")
        ax.legend(fontsize=6)
    fig.savefig(path, dpi=110)


def write_md(res, path):
    L = ["# What grows in the direct-coupled labelled RT runs", "",
         "Generated by `python benchmarks/direct_swings.py` (see its docstring). Scene: `pair_sigma_scene`'s "
         "g0.1-ys1-direct (32 × 32, ρ 2 → 6, y_size 1, g 0.1, `cubic` r_eq 1.5, A 0.05, χ 1.2, balanced start, "
         "n_row 128, dt 0.05, ν 0), unseeded, one knob changed per case. A_m: |Σ v_y e^{ik_m x}|/N (c_s); "
         "low: rms of A_1…A_16; rate: slope of ln(low) over t = 30–50 (c_s/Δ); peak m: the largest A_m at t = 50 "
         "but the zigzag's; A0, A_zig: rms over t = 5–50 of the row-mean v_y and of A at m = n_row/2, the mode that moves "
         "the loader's lifted and unlifted particles oppositely (the start's imbalance).", "",
         "| case | N | light lattice (dx, dy) | low at t = 10, 50 | rate 30–50 | peak m at 50 (A) | A0, A_zig rms | "
         "log10 low per 2-cell band at t = 50 (y = 0 → 32) | its rate over t = 30–50, bands 0, 4, 7, 8, 12, 15 (y 0–2, 8–10, 14–16, 16–18, 24–26, 30–32) |", "|---|---|---|---|---|---|---|---|---|"]
    for u in res["unseeded"]:
        bl = " ".join(f"{math.log10(b) if b > 0 else -99:.0f}" for b in u["band_low_50"])
        L.append(f"| {u['case']} | {u['n_particles']} | {u['light'][0]:.2f}, {u['light'][1]:.2f} | {u['low_rms_10']:.1e}, "
                 f"{u['low_rms_50']:.1e} | {u['low_rate_30_50']:.3f} | {u['peak_m_50']} ({u['peak_A_50']:.1e}) | "
                 f"{u['A0_rms']:.1e}, " + ("–" if u["Azig_rms"] is None else f"{u['Azig_rms']:.1e}") + f" (m {u['zig']}) | {bl} | "
                 + ", ".join(f"{u['band_rate_30_50'][b]:.2f}" for b in (0, 4, 7, 8, 12, 15)) + " |")
    L += ["", "10-unit slopes of ln(low) (t_mid: slope):", ""]
    for u in res["unseeded"]:
        L.append(f"* {u['case']}: " + "; ".join(f"{a:.0f}: {b:.2f}" for a, b in u["slopes_low"]))
    L += ["", "**Harmonic modes of the loaded bulk lattices under the like-pair law alone** (no grid forces; "
          "least ω² over q_y, growth √(−ω²) in c_s/Δ):", "", "| lattice (dx, dy, offset) | neighbours in r_eq | "
          + " | ".join(f"m={q['m']}" for q in res["lattice"][0]["modes"]) + " |", "|---|---|" + "---|" * len(res["lattice"][0]["modes"])]
    for la in res["lattice"]:
        L.append(f"| {la['name']} ({la['ax']:.2f}, {la['dy']:.3f}, {la['off']:.2f}) | {la['neighbours']} | "
                 + " | ".join(f"{q['rate']:.3f}" if q["rate"] > 0 else f"ω² {q['omega2']:+.4f}" for q in la["modes"]) + " |")
    for al in res.get("alias", []):
        L += ["", f"**Seeded m = {al['mode']}, law, {json.dumps(al['remedy']) if al['remedy'] else 'no ν'}** (seed 1e-3): "
              "t: A at the seeded m, at 2m; the largest A over its particle-scale multiples (17 ≤ m′ < 64), over the m′ "
              "that are not its multiples (at that m′):", "",
              "; ".join(f"{o['t']:.0f}: {o['a_seeded']:.1e}, {o['a_harm']:.1e}, {o['a_part']:.1e} (m {o['m_part']}), "
                        f"{o['a_rest']:.1e} (m {o['m_rest']})" for o in al["rows"])]
    sd = res.get("seeded")
    if sd:
        s = sd["sigma_static"]
        L += ["", f"**Seeded runs** (seed 1e-3; without and with {json.dumps(sd['remedy'])} on all three runs; "
              f"late rate: one line through ln|a| over t = 20–40; static σ {s['sigma_static']:.4f}; Δγ² in 1e-4):", "",
              "| m | ν | late γ: none, χ = 0, law | theory γ: none, mean field, σ | Δγ²: law, χ = 0; mean field, σ | "
              "σ implied / static: law, law − χ = 0 |", "|---|---|---|---|---|---|"]
        for r in sd["rows"]:
            for tag in ("base", "remedy"):
                o = r[tag]
                lt = o["late"]
                L.append(f"| {r['m']} | {0 if tag == 'base' else sd['remedy'].get('nu', '')} | {lt['none']:.4f}, {lt['chi0']:.4f}, "
                         f"{lt['law']:.4f} | {r['gamma_theory_none']:.4f}, {r['gamma_theory_mf']:.4f}, {r['gamma_theory_sigma']:.4f} | "
                         f"{o['d_law'] * 1e4:+.1f}, {o['d_chi0'] * 1e4:+.1f}; {r['d_mf'] * 1e4:+.1f}, {r['d_sigma'] * 1e4:+.1f} | "
                         f"{o['sigma_implied']:.2f}, {o['sigma_implied_cross']:.2f} |")
        L += ["", "10-unit slopes of ln|a| (t_mid: none / χ = 0 / law):", ""]
        for r in sd["rows"]:
            for tag in ("base", "remedy"):
                sl = r[tag]["slopes"]
                L.append(f"* m = {r['m']}, {tag}: " + "; ".join(
                    f"{a[0]:.0f}: {a[1]:.3f}/{b[1]:.3f}/{d[1]:.3f}" for a, b, d in zip(sl["none"], sl["chi0"], sl["law"])))
    path.write_text("\n".join(L) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cache", type=pathlib.Path, default=pathlib.Path("/tmp/direct_swings/cache"))
    ap.add_argument("--ps-cache", type=pathlib.Path, default=pathlib.Path("/tmp/pair_sigma_scene"),
                    help="pair_sigma_scene's cache (its scan and its seeded runs)")
    ap.add_argument("--cases", nargs="*", default=list(CASES), choices=list(CASES))
    ap.add_argument("--seeded", action="store_true")
    ap.add_argument("--modes", type=int, nargs="*", default=[2, 3, 4])
    args = ap.parse_args()
    args.cache.mkdir(parents=True, exist_ok=True)
    args.ps_cache.mkdir(parents=True, exist_ok=True)
    res, spec = dict(unseeded=[], lattice=[]), {}
    for case in args.cases:
        r = cached_run(args.cache, scene_kw(case))
        spec[case] = spectra(r)
        res["unseeded"].append(unseeded_summary(case, r, spec[case]))
        print(case, round(res["unseeded"][-1]["low_rate_30_50"], 3), flush=True)
    seen = set()
    for u in res["unseeded"]:
        for name in ("light", "heavy"):
            geo = tuple(round(v, 4) for v in u[name])
            if geo not in seen:
                seen.add(geo)
                res["lattice"].append(dict(name=f"{name} ({u['case']})", ax=geo[0], dy=geo[1], off=geo[2], **lattice_modes(*geo)))
    if args.seeded:
        res["seeded"] = seeded(args.cache, args.ps_cache, args.modes, REMEDY)
        res["alias"] = [alias_track(cached_run(args.cache, seeded_kw(2, "law", rem)), 2, rem) for rem in ({}, REMEDY)]
    OUT.mkdir(exist_ok=True)
    (OUT / "direct_swings.json").write_text(json.dumps(res, indent=1))
    write_md(res, OUT / "direct_swings.md")
    figure(spec, res.get("seeded"), OUT / "direct_swings.png")
    print((OUT / "direct_swings.md").read_text())


if __name__ == "__main__":
    main()
