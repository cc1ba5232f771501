"""Does a hexagonal start remove the direct coupling's particle-scale instability? (issue 16)

The scene is ``direct_swings``'s (``pair_sigma_scene``'s ``g0.1-ys1-direct``: ``rayleigh_taylor``
32 × 32, float64, ρ 2 → 6 at y = 16, y_size 1, g = 0.1, ``cubic`` r_eq 1.5, A 0.05, χ 1.2,
``sr_coupling="direct"``, balanced start, dt 0.05, ν 0, CIC) with ``loader="hex"`` in place of the
row loader: each fluid on its own exact hexagonal lattice (``rayleigh_taylor.hex_loader``; light
42 a row, 24 rows; heavy 73 a row, 42 rows; 4074 particles against the rows loader's 4096).

Unseeded (``CASES``, to t = 50, snapshots every time unit; hex loader with CIC, the relaxed
start, TSC) it measures with ``direct_swings``'s machinery: the v_y spectrum
A_m = |Σ v_y e^{ik_m x}|/N (m = 0…64), its low (m 1–16) and particle-scale (m 17–45) rms, their
slopes of ln over t = 30–50 and over 10-unit windows, and the low-mode rms per 2-cell row band
(walls, bulk, interface) and its t = 30–50 slope; beside the rows loader's cached runs (``direct``,
``direct-chi0``, ``none`` of ``direct_swings``). ``lattice_modes`` gives the hex lattices'
harmonic modes under the like pairs alone.

Seeded (``--seeded``): ``pair_sigma_scene``'s m = 2, 3, 4 runs at each seed of ``--seeds``
(default 10⁻³ and 10⁻²) with the hex loader on all three runs (no force, χ = 0, law), per shape
(``--shapes``, CIC and TSC), beside ``pair_sigma_scene``'s rows-loader runs (CIC, seed 10⁻³, from
its cache). The hex start is not quiet (its lattices do not repeat in every cell), so each seeded
run's cos(kx) projection of v_y is also taken less that of the unseeded run of the same physics
("minus noise"; the two differ only in the seed, so this leaves the seed's linear response). From
each: rates (one line through ln|a| over t = 20–40 and 15–25), 10-unit slopes, Δγ² =
γ²(none) − γ²(law) against the mean field (``pair_mean_field``) and σ (``diffuse_compressible`` at
the static σ) of the tanh of y_size 1 (``pair_sigma_scene``'s scan) and of y_size ``SHARP``, and
the σ implied over the static σ.

Units: cells Δ, c_s, Δ/c_s; γ in c_s/Δ; σ in (particles/cell) c_s² Δ.

Usage: ``python benchmarks/direct_hex.py [--cache DIR] [--ps-cache DIR] [--seeded] [--seeds S ...]``;
writes ``benchmarks/results/direct_hex.{json,md}``. Runs are cached per key (``.npz``, shared
with ``direct_swings``'s cache); each run takes 5–40 s on two shared cores: the unseeded cases
about 3 min, the 36 seeded hex runs about 10 min uncached, the sharp scan about 1 min.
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

OUT = pathlib.Path(__file__).parent / "results"
HEX = dict(loader="hex")
CASES = {  # name: knobs over direct_swings' SCENE + LAW, loader hex and n_row unset
    "hex-direct": {},
    "hex-direct-chi0": dict(sr_cross=0.0),
    "hex-none": dict(short_range="none"),
    "hex-direct-relaxed": dict(sr_start="relaxed"),
    "hex-direct-chi0-relaxed": dict(sr_start="relaxed", sr_cross=0.0),
    "hex-direct-relaxed2000": dict(sr_start="relaxed", sr_relax_steps=2000),
    "hex-direct-tsc": dict(shape="tsc"),
    "hex-direct-chi0-tsc": dict(shape="tsc", sr_cross=0.0),
    "hex-none-tsc": dict(short_range="none", shape="tsc"),
}
ROWS = {"rows-direct": "direct", "rows-direct-chi0": "direct-chi0", "rows-none": "none"}  # direct_swings' cases
SHARP = 0.25  # cells: the sharper tanh whose theory stands beside y_size 1's for the hex step
BANDS = {"wall y 0-2": [0], "bulk light y 4-12": [2, 3, 4, 5], "interface y 14-18": [7, 8],
         "bulk heavy y 20-28": [10, 11, 12, 13], "wall y 30-32": [15]}


def hex_kw(over=None, base=None):
    """``direct_swings``' scene with the hex loader (n_row unset); ``over`` on top."""
    k = {**(base or {**ds.SCENE, **ds.LAW}), **HEX, **(over or {})}
    k.pop("n_row", None)
    if k.get("short_range") == "none":
        k = {a: b for a, b in k.items() if a not in ds.LAW}
    return k


def summary(name, kw, r, s):
    t, A = s["t"], s["amp"]
    lo, hi = ds.low_rms(s), np.sqrt(np.sum(A[:, 17:46] ** 2, axis=1))
    late = (t >= 30) & (t <= 50)
    rate = lambda a: float(np.polyfit(t[late], np.log(np.maximum(a[late], 1e-300)), 1)[0])  # noqa: E731
    band = [rate(b) for b in s["band_low"].T]
    at = lambda a, tt: float(a[int(np.argmin(np.abs(t - tt)))])  # noqa: E731
    return dict(case=name, kw=kw, n_particles=int(r["x"].shape[1]), wall_s=float(r["wall_s"]),
                low=[at(lo, tt) for tt in (1, 10, 30, 50)], high=[at(hi, tt) for tt in (1, 10, 30, 50)],
                low_rate_30_50=rate(lo), high_rate_30_50=rate(hi), peak_m_50=int(np.argmax(A[-1, 1:]) + 1),
                band_rate_30_50=band, band_groups={g: float(np.mean([band[b] for b in bs])) for g, bs in BANDS.items()},
                slopes_low=ds.slopes(t, lo), slopes_high=ds.slopes(t, hi))


def lattices():
    from jaxpic.grid import Grid
    from jaxpic.scenes.rayleigh_taylor import hex_loader

    _, info = hex_loader(Grid(ds.NX, ds.LY), ds.SCENE["rho1"], ds.SCENE["rho2"], ds.SCENE["y_int"], ds.SCENE["y_size"])
    return [dict(name=f"hex {f}", **info[f], **ds.lattice_modes(info[f]["a"], info[f]["dy"], 0.5 * info[f]["a"]))
            for f in ("light", "heavy")]


WINDOWS = {"late": (20.0, 40.0), "early": (15.0, 25.0)}  # t ranges of one least-squares line through ln|a|


def rate(t, a, window):
    sel = (t >= window[0]) & (t <= window[1])
    return float(np.polyfit(t[sel], np.log(np.abs(a[sel])), 1)[0])


def seeded_kw(mode, which, seed, shape):
    over = dict(mode=mode, amplitude=seed, **({"sr_cross": 0.0} if which == "chi0" else {}),
                **({"shape": shape} if shape != "cic" else {}))
    return hex_kw(over, base={**ds.SCENE, **({} if which == "none" else ds.LAW)})


def seeded(cache, ps_cache, modes, seed, shapes):
    """The seeded m runs (none, χ = 0, law) with the hex loader per shape: the cos(kx) projection
    of v_y raw and minus the unseeded run of the same physics (the start's own noise, which the
    seed only adds to while both are linear), its rates over ``WINDOWS`` and 10-unit slopes,
    Δγ² and the σ implied against the theory of the tanh of y_size 1 and of y_size ``SHARP``;
    beside ``pair_sigma_scene``'s rows-loader runs (CIC, seed 1e-3, from its cache)."""
    import pair_sigma_scene as ps

    cfg = {"ys1": ps.CHOICES["g0.1-ys1-direct"]}
    cfg["sharp"] = dict(cfg["ys1"], y_size=SHARP)
    theory = {n: {r["m"]: r for r in ps.cached(ps_cache, dict(scan=c, n=ps.N_FINE, modes=ps.MODES),
                                                lambda c=c: ps.scan_one(c))["rows"]} for n, c in cfg.items()}
    sig = {n: ps.sigmas(c) for n, c in cfg.items()}

    def deltas(late, k):
        d_law, d_chi0 = late["none"] ** 2 - late["law"] ** 2, late["none"] ** 2 - late["chi0"] ** 2
        return dict(late=late, d_law=d_law, d_chi0=d_chi0, **{
            f"sigma_implied_{n}": ps.implied_sigma(c, k, d_law) / sig[n]["sigma_used"] for n, c in cfg.items()},
            sigma_implied_cross_ys1=ps.implied_sigma(cfg["ys1"], k, d_law - d_chi0) / sig["ys1"]["sigma_static_cross"])

    rows = []
    for m in modes:
        k = 2 * math.pi * m / ds.NX
        row = dict(m=m, theory={n: dict(d_mf=th[m]["d_law"], d_sigma=th[m]["d_sigma"], gamma_none=math.sqrt(th[m]["gamma2_none"]))
                                for n, th in theory.items()}, runs={})
        base = {}
        for w, chi, law in (("none", 0.0, False), ("chi0", 0.0, True), ("law", cfg["ys1"]["chi"], True)):
            key = dict(run=cfg["ys1"], mode=m, chi=chi, law=law, seed=ps.SEED, t_end=ps.T_END, n_row=ps.N_ROW)
            g = ps.cached(ps_cache, key, lambda: ps.run(cfg["ys1"], m, chi, law))
            base[w] = (np.asarray(g["t"]), np.asarray(g["a"]))
        row["runs"]["rows cic"] = dict(raw={wn: deltas({w: rate(*v, win) for w, v in base.items()}, k) for wn, win in WINDOWS.items()},
                                       slopes={w: ds.slopes(*v) for w, v in base.items()})
        for shape in shapes:
            ser, noise = {}, {}
            for w in ("none", "chi0", "law"):
                ser[w] = ds.cos_series(ds.cached_run(cache, seeded_kw(m, w, seed, shape)), m)
                t0, a0 = ds.cos_series(ds.cached_run(cache, seeded_kw(2, w, 0.0, shape)), m)  # amplitude 0: m only names it
                noise[w] = (ser[w][0], ser[w][1] - a0)
            out = {}
            for kind, ss in (("raw", ser), ("minus noise", noise)):
                out[kind] = {wn: deltas({w: rate(*v, win) for w, v in ss.items()}, k) for wn, win in WINDOWS.items()}
                out[kind + " slopes"] = {w: ds.slopes(*v) for w, v in ss.items()}
            out["noise_over_seeded_t1_10_20"] = {w: [float(abs(ser[w][1][i] - noise[w][1][i]) / abs(ser[w][1][i])) for i in (1, 10, 20)]
                                                  for w in ser}
            row["runs"][f"hex {shape}"] = out
        rows.append(row)
    return dict(seed=seed, shapes=shapes, sigma_static={n: s["sigma_static"] for n, s in sig.items()},
                sigma_static_cross_ys1=sig["ys1"]["sigma_static_cross"], rows=rows)


def write_md(res, path):
    L = ["# A hexagonal start for the direct coupling", "",
         "Generated by `python benchmarks/direct_hex.py` (see its docstring). Scene: `direct_swings`' (32 × 32, ρ 2 → 6, "
         "y_size 1, g 0.1, `cubic` r_eq 1.5, A 0.05, χ 1.2, direct, balanced start, dt 0.05, ν 0), unseeded to t = 50. "
         "low / high: rms of A_1…A_16 / A_17…A_45 (c_s); rates: slopes of ln over t = 30–50 (c_s/Δ).", "",
         "| case | N | low at t = 1, 10, 30, 50 | high at t = 1, 10, 30, 50 | rate 30–50: low, high | peak m at 50 | "
         "band rate 30–50: " + ", ".join(BANDS) + " |", "|---|---|---|---|---|---|---|"]
    for u in res["unseeded"]:
        L.append(f"| {u['case']} | {u['n_particles']} | " + ", ".join(f"{v:.1e}" for v in u["low"]) + " | "
                 + ", ".join(f"{v:.1e}" for v in u["high"]) + f" | {u['low_rate_30_50']:.3f}, {u['high_rate_30_50']:.3f} | "
                 f"{u['peak_m_50']} | " + ", ".join(f"{v:.2f}" for v in u["band_groups"].values()) + " |")
    L += ["", "Per 2-cell band (y = 0 → 32), rate of the low rms over t = 30–50:", ""]
    for u in res["unseeded"]:
        L.append(f"* {u['case']}: " + " ".join(f"{v:.2f}" for v in u["band_rate_30_50"]))
    L += ["", "10-unit slopes of ln(low) | ln(high) (t_mid: slope):", ""]
    for u in res["unseeded"]:
        L.append(f"* {u['case']}: " + "; ".join(f"{a:.0f}: {b:.2f}" for a, b in u["slopes_low"]) + " | "
                 + "; ".join(f"{a:.0f}: {b:.2f}" for a, b in u["slopes_high"]))
    L += ["", "**The hex lattices** (a: spacing, dy = √3/2 a; errors relative to the profile's ρ and ρ L per column; "
          "gap: wall and interface gap over half a row) and their harmonic modes under the like pairs alone "
          "(growth √(−ω²), c_s/Δ, or the least ω²):", "",
          "| lattice | n a row × rows | a, dy | density err, mass err | gap / half row | neighbours in r_eq | "
          + " | ".join(f"m={q['m']}" for q in res["lattice"][0]["modes"]) + " |", "|---|---|---|---|---|---|" + "---|" * len(res["lattice"][0]["modes"])]
    for la in res["lattice"]:
        L.append(f"| {la['name']} | {la['n_row']} × {la['rows']} | {la['a']:.4f}, {la['dy']:.4f} | {la['density_error']:+.2%}, "
                 f"{la['mass_error']:+.2%} | {la['gap_over_half_row']:.3f} | {la['neighbours']} | "
                 + " | ".join(f"{q['rate']:.3f}" if q["rate"] > 0 else f"ω² {q['omega2']:+.4f}" for q in la["modes"]) + " |")
    for sd in res.get("seeded", []):
        ss = sd["sigma_static"]
        th = " ".join(f"m = {r['m']}: {r['theory']['ys1']['gamma_none']:.4f}, {r['theory']['sharp']['gamma_none']:.4f};" for r in sd["rows"])
        L += ["", f"**Seeded runs** (hex: seed {sd['seed']:g}, the hex loader on all three runs, CIC or TSC; rows: "
              "`pair_sigma_scene`'s runs, n_row 128, CIC, seed 1e-3. 'minus noise': the seeded run's cos(kx) projection "
              "less that of the unseeded run of the same physics. Rates: one line through ln|a| over t = 20–40 (late) "
              f"and 15–25 (early). Δγ² in 1e-4. Static σ {ss['ys1']:.4f} (y_size 1), {ss['sharp']:.4f} (y_size {SHARP}), "
              f"cross σ {sd['sigma_static_cross_ys1']:.4f} (y_size 1). Theory γ without the force, y_size 1 and {SHARP}: {th}):", "",
              "| m | run | series | window | γ: none, χ = 0, law | Δγ² measured: law, χ = 0 | Δγ² theory y_size 1: mean field, σ | "
              f"Δγ² theory y_size {SHARP}: mean field, σ | σ implied / static: y_size 1, y_size {SHARP}; law − χ = 0 over cross σ |",
              "|---|---|---|---|---|---|---|---|---|"]
        for r in sd["rows"]:
            t1, t2 = r["theory"]["ys1"], r["theory"]["sharp"]
            for run, o in r["runs"].items():
                for kind in ("raw", "minus noise"):
                    if kind not in o:
                        continue
                    for wn, d in o[kind].items():
                        lt = d["late"]
                        L.append(f"| {r['m']} | {run} | {kind} | {wn} | {lt['none']:.4f}, {lt['chi0']:.4f}, {lt['law']:.4f} | "
                                 f"{d['d_law'] * 1e4:+.1f}, {d['d_chi0'] * 1e4:+.1f} | {t1['d_mf'] * 1e4:+.1f}, {t1['d_sigma'] * 1e4:+.1f} | "
                                 f"{t2['d_mf'] * 1e4:+.1f}, {t2['d_sigma'] * 1e4:+.1f} | {d['sigma_implied_ys1']:.2f}, "
                                 f"{d['sigma_implied_sharp']:.2f}; {d['sigma_implied_cross_ys1']:.2f} |")
        L += ["", "10-unit slopes of ln|a| (t_mid: none / χ = 0 / law); noise over seeded: |unseeded projection| / |seeded| "
              "at t = 1, 10, 20:", ""]
        for r in sd["rows"]:
            for run, o in r["runs"].items():
                for kind in ("slopes", "raw slopes", "minus noise slopes"):
                    if kind not in o:
                        continue
                    sl = o[kind]
                    L.append(f"* m = {r['m']}, {run}, {kind}: " + "; ".join(
                        f"{a[0]:.0f}: {a[1]:.3f}/{b[1]:.3f}/{d[1]:.3f}" for a, b, d in zip(sl["none"], sl["chi0"], sl["law"])))
                if "noise_over_seeded_t1_10_20" in o:
                    L.append(f"* m = {r['m']}, {run}, noise over seeded: " + "; ".join(
                        f"{w} " + ", ".join(f"{v:.2f}" for v in q) for w, q in o["noise_over_seeded_t1_10_20"].items()))
    path.write_text("\n".join(L) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cache", type=pathlib.Path, default=pathlib.Path("/tmp/direct_swings/cache"))
    ap.add_argument("--ps-cache", type=pathlib.Path, default=pathlib.Path("/tmp/pair_sigma_scene"))
    ap.add_argument("--seeded", action="store_true")
    ap.add_argument("--seeds", type=float, nargs="*", default=[1e-3, 1e-2])
    ap.add_argument("--modes", type=int, nargs="*", default=[2, 3, 4])
    ap.add_argument("--shapes", nargs="*", default=["cic", "tsc"], choices=["cic", "tsc"])
    args = ap.parse_args()
    args.cache.mkdir(parents=True, exist_ok=True)
    args.ps_cache.mkdir(parents=True, exist_ok=True)
    res = dict(unseeded=[], lattice=lattices())
    runs = {**{n: hex_kw(o) for n, o in CASES.items()}, **{n: ds.scene_kw(c) for n, c in ROWS.items()}}
    for name, kw in runs.items():
        r = ds.cached_run(args.cache, kw)
        res["unseeded"].append(summary(name, kw, r, ds.spectra(r)))
        print(name, round(res["unseeded"][-1]["low_rate_30_50"], 3), flush=True)
    if args.seeded:
        res["seeded"] = [seeded(args.cache, args.ps_cache, args.modes, seed, args.shapes) for seed in args.seeds]
    OUT.mkdir(exist_ok=True)
    (OUT / "direct_hex.json").write_text(json.dumps(res, indent=1))
    write_md(res, OUT / "direct_hex.md")
    print((OUT / "direct_hex.md").read_text())


if __name__ == "__main__":
    main()
