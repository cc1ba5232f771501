"""Route (d) calibrated in the liquid itself: the growth's response to a *known* σ (issue 16).

``thermal_tension`` reads the labels' σ from the RT growth through the theory's slope
S_m = dΔγ²/dσ of ``diffuse_compressible`` for the scene's profile (y_size 0.5). But the liquid's
σ = 0 rates are far under that theory (m = 4: 0.124 measured without the labels, 0.151 in
theory), and S_m moves by 15–30 % with the profile's width, so the conversion is a large
unknown. An outsider measures the slope instead: in the *same* thermal liquid (``liquid_start``'s
χ = 0 state, same draws, same seed, same window rule), add CSF surface tension of a known σ_cal
(``jaxpic.forces.csf``, validated against theory on its own) and measure its Δγ²:

    S_m(measured) = [γ²(χ 0) − γ²(χ 0 + CSF σ_cal)] / σ_cal,    σ_labels = Δγ²_labels / S_m(measured),

where Δγ²_labels = γ²(χ 0) − γ²(law) is ``thermal_tension``'s, draw by draw. The CSF acts only in
the production run (the equilibrated state is χ = 0's). Rates as ``thermal_tension``: a = the
cos(kx) projection of v_y, seeded − unseeded of the same draw and physics, fitted with
``fit_exponential`` over the window ``measure_growth`` finds on the no-force run's series.
Errors: standard errors over the draws of the per-draw ratio pieces, propagated.

Usage: ``python benchmarks/thermal_growth_calibration.py [--cache /tmp/liquid_start] [--sigma-cal 0.05]
[--temps 3e-4 1e-3] [--draws 0 1 2 3 4]``; writes ``benchmarks/results/thermal_growth_calibration.{md,json}``.
Each new run (CSF, 7648 particles, t = 45) is cached in ``liquid_start``'s cache.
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
import thermal_tension as tt  # noqa: E402

OUT = pathlib.Path(__file__).parent / "results"
MODES = (2, 3, 4)


def csf_production(cache, T, mode, amplitude, sigma, rng_seed, phys="chi0", csf_filter=None):
    """``liquid_start.production`` of ``phys`` (χ = 0, or ``none``: no pair force) from its own
    thermal start, run with CSF σ added."""
    import jaxpic

    mode = mode if amplitude > 0 else 2  # the unseeded run serves every mode
    key = dict(kind="run_csf", phys=phys, sigma=sigma, T=T, t_eq=ls.T_EQ, mode=mode, amp=amplitude,
               t_run=ls.T_RUN, every=ls.EVERY, rng=rng_seed, **({"csf_filter": csf_filter} if csf_filter else {}))
    f = ls._file(cache, key)
    if f.exists():
        return dict(np.load(f))
    eq, _ = ls.thermal_start(cache, phys, T, ls.T_EQ, rng_seed)
    sc = ls.scene(phys, mode=mode, sigma=sigma)
    if csf_filter:  # the RT scene takes no csf_filter knob: set the compiled CSF's own choice
        csf = dataclasses.replace(sc.scheme.csf, compensate=csf_filter == "compensated")
        sc = dataclasses.replace(sc, scheme=dataclasses.replace(sc.scheme, csf=csf))
    st = ls.seeded_state(sc, eq, mode, amplitude)
    every = int(round(1.0 / float(sc.params.dt)))
    t0 = time.time()
    res = jaxpic.simulate(dataclasses.replace(sc, state=st), every * int(round(ls.T_RUN)), save_every=every,
                          snapshot_every=every, progress=False)
    sn = res.snapshots
    z = dict(t=np.array([q["t"] for q in sn]), x=np.stack([q["positions"] for q in sn]),
             v=np.stack([q["velocities"] for q in sn]), wall_s=np.array(time.time() - t0),
             theory_rate=np.array(float(sc.theory["growth_rate"])))
    np.savez(f, **z)
    return z


def csf_series(cache, T, m, sigma, rng, phys="chi0", csf_filter=None):
    r = csf_production(cache, T, m, 1e-2, sigma, rng, phys, csf_filter)
    r0 = csf_production(cache, T, m, 0.0, sigma, rng, phys, csf_filter)
    t, a = ds.cos_series(r, m)
    _, a0 = ds.cos_series(r0, m)
    return t, np.abs(a - a0), float(r["theory_rate"])


def mean_err(v):
    v = np.asarray(v, float)
    return float(np.mean(v)), float(np.std(v, ddof=1) / math.sqrt(len(v)))


def calibrate(cache, T, draws, sigma, control=False, csf_filter=None):
    from jaxpic.diagnostics import fit_exponential, measure_growth

    cfg = qh.CFG
    rows = []
    for m in MODES:
        k = 2 * math.pi * m / tt.LX
        per = []
        for n in draws:
            ser = {w: tt.diff_series(cache, w, T, m, n) for w in ("none", "chi0", "law")}
            t, a_none = ser["none"]
            win = measure_growth(t, a_none, a_none**2)["t_window"]
            tc, ac, theory_csf = csf_series(cache, T, m, sigma, n, csf_filter=csf_filter)
            ser["csf"] = (tc, ac)
            if control:  # the same σ_cal on the grid-only fluid (no pair force) of the same draw
                tn, an, _ = csf_series(cache, T, m, sigma, n, phys="none", csf_filter=csf_filter)
                ser["none_csf"] = (tn, an)
            sel = (t >= win[0]) & (t <= win[1])
            g = {w: float(fit_exponential(tw[sel], a[sel])[0]) for w, (tw, a) in ser.items()}
            per.append(dict(draw=n, window=list(win), rates=g, d_cal=g["chi0"] ** 2 - g["csf"] ** 2,
                            d_labels=g["chi0"] ** 2 - g["law"] ** 2,
                            **({"d_none": g["none"] ** 2 - g["none_csf"] ** 2} if control else {})))
        d_cal, d_lab = mean_err([q["d_cal"] for q in per]), mean_err([q["d_labels"] for q in per])
        s_meas = d_cal[0] / sigma
        s_theory = (ps.dc_gamma2(cfg, k, 0.0) - ps.dc_gamma2(cfg, k, sigma)) / sigma
        sig = d_lab[0] / s_meas
        sig_err = abs(sig) * math.hypot(d_lab[1] / d_lab[0] if d_lab[0] else 0.0, d_cal[1] / d_cal[0])
        # the same ratio draw by draw (the two Δγ² share each draw's χ = 0 run)
        ratio = mean_err([sigma * q["d_labels"] / q["d_cal"] for q in per])
        rows.append(dict(m=m, draws=per, d_cal=d_cal, d_labels=d_lab, slope_measured=s_meas, slope_theory=s_theory,
                         slope_ratio=s_meas / s_theory, sigma_labels=sig, sigma_labels_err=sig_err,
                         sigma_labels_per_draw=ratio, sigma_theory_slope=d_lab[0] / s_theory,
                         csf_theory_rate=theory_csf, csf_rate=mean_err([q["rates"]["csf"] for q in per]),
                         chi0_rate=mean_err([q["rates"]["chi0"] for q in per]),
                         none_rate=mean_err([q["rates"]["none"] for q in per]),
                         **({"d_none": mean_err([q["d_none"] for q in per]),
                             "none_csf_rate": mean_err([q["rates"]["none_csf"] for q in per])} if control else {})))
    w = np.array([1.0 / r["sigma_labels_per_draw"][1] ** 2 for r in rows])
    s = np.array([r["sigma_labels_per_draw"][0] for r in rows])
    return dict(T=T, sigma_cal=sigma, csf_filter=csf_filter or "scene default (binomial)", draws=list(draws), rows=rows, sigma_weighted=float(np.sum(w * s) / np.sum(w)),
                sigma_weighted_err=float(1.0 / math.sqrt(np.sum(w))))


def write_md(res, path, command):
    lines = ["# Route (d) calibrated by a known CSF σ in the same liquid", "",
             f"Generated by `{command}` (load average {os.getloadavg()[0]:.1f} at its end).", "",
             "Δγ² in 10⁻⁴ (c_s/Δ)²; slopes S = Δγ²/σ; σ in (particles/cell) c_s² Δ. Mean ± standard error over the draws.", "",
             "| T | m | Δγ² CSF σ_cal | Δγ² labels | S measured | S theory (y_size 0.5) | ratio | σ_labels (measured S) | σ_labels per draw | σ_labels (theory S) |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in res:
        for q in r["rows"]:
            lines.append(f"| {r['T']:g} | {q['m']} | {q['d_cal'][0] * 1e4:+.2f} ± {q['d_cal'][1] * 1e4:.2f} | "
                         f"{q['d_labels'][0] * 1e4:+.2f} ± {q['d_labels'][1] * 1e4:.2f} | {q['slope_measured']:.4f} | "
                         f"{q['slope_theory']:.4f} | {q['slope_ratio']:.2f} | {q['sigma_labels']:.4f} ± {q['sigma_labels_err']:.4f} | "
                         f"{q['sigma_labels_per_draw'][0]:.4f} ± {q['sigma_labels_per_draw'][1]:.4f} | {q['sigma_theory_slope']:.4f} |")
    lines += [""] + [f"T = {r['T']:g}, σ_cal = {r['sigma_cal']:g}, CSF filter {r['csf_filter']}: weighted σ_labels (per-draw ratios) "
                     f"{r['sigma_weighted']:.4f} ± {r['sigma_weighted_err']:.4f}" for r in res]
    lines += ["", "Rates (mean over draws): without the pair force (none), χ 0, each with CSF σ_cal, and the "
              "scene's theory with σ_cal; S none: the grid-only fluid's measured slope, the control:", "",
              "| T | m | γ none | γ none + CSF | S none | γ χ 0 | γ χ 0 + CSF | theory with σ_cal |", "|---|---|---|---|---|---|---|---|"]
    for r in res:
        for q in r["rows"]:
            none = (f"{q['none_csf_rate'][0]:.4f} | {q['d_none'][0] / r['sigma_cal']:.4f} ± {q['d_none'][1] / r['sigma_cal']:.4f}"
                    if "d_none" in q else "— | —")
            lines.append(f"| {r['T']:g} | {q['m']} | {q['none_rate'][0]:.4f} | {none} | {q['chi0_rate'][0]:.4f} | "
                         f"{q['csf_rate'][0]:.4f} | {q['csf_theory_rate']:.4f} |")
    path.with_suffix(".md").write_text("\n".join(lines) + "\n")
    path.with_suffix(".json").write_text(json.dumps(dict(command=command, results=res), indent=1))
    print("\n".join(lines))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cache", type=pathlib.Path, default=pathlib.Path("/tmp/liquid_start"))
    ap.add_argument("--sigma-cal", type=float, default=0.05)
    ap.add_argument("--temps", type=float, nargs="*", default=[3e-4, 1e-3])
    ap.add_argument("--draws", type=int, nargs="*", default=[0, 1, 2, 3, 4])
    ap.add_argument("--csf-filter", choices=("binomial", "compensated"), default=None,
                    help="CSF's filter in the calibration runs (default: the RT scene's, binomial)")
    ap.add_argument("--out", default="thermal_growth_calibration")
    ap.add_argument("--control", nargs="*", type=float, default=[3e-4],
                    help="temperatures at which to run the grid-only control (CSF on the fluid without the pair force)")
    args = ap.parse_args()
    args.cache.mkdir(parents=True, exist_ok=True)
    command = "python benchmarks/thermal_growth_calibration.py " + " ".join(sys.argv[1:])
    res = [calibrate(args.cache, T, args.draws, args.sigma_cal, control=T in args.control, csf_filter=args.csf_filter)
           for T in args.temps]
    write_md(res, OUT / args.out, command.strip())


if __name__ == "__main__":
    main()
