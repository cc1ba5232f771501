"""One σ by four routes for the recommended liquid, at χ 2 and at the χ fitted to σ_target (issue 16, item 3).

Collects the runs of the benchmarks that measured each route under the pressure filter (no new
runs). Every route reads the **labels' part** σ(χ) − σ(χ 0), the tension the labels add to the
label-free interface of the same two liquids, because the routes that read it from motion
measure against a χ 0 twin (their σ = 0 response is the grid's: docs #sigma0-filter):

* (a) the virial route on the flat running interface (``running_sigma``; ``liquid_fit.json`` for
  the fitted χ, ``thermal_tension_filtered.json`` for χ 2);
* (b) the Laplace drop, R × the anisotropy of the fluid's own stresses across the rim (pair +
  kinetic, ``drop_tension``'s ``sigma_fluid``; ``drop_jump_filtered.json``), R 6 and 10, wide
  regions (standard in the table), weighted over the radii;
* (c) the capillary wave, ω0² of h and of V at k 0.393 and 0.785 (``thermal_capillary``), mean
  of the four and their spread;
* (d) the RT growth of m = 2–4 (five draws; ``thermal_tension.py --only growth``), through the
  nominal theory slope, weighted over m, and on the measured equilibrium
  (``thermal_growth_profile_filtered{,_chiX}.json``, slope B with the profile correction, the
  reading fixed before its σ was computed).

Usage: ``python benchmarks/liquid_routes.py [--chi X]``; writes ``benchmarks/results/liquid_routes.{md,json}``.
"""

from __future__ import annotations

import argparse
import json
import math
import pathlib

import numpy as np

OUT = pathlib.Path(__file__).parent / "results"


def load(name):
    return json.loads((OUT / name).read_text())


def weighted(pairs):
    v = np.array([p[0] for p in pairs])
    w = np.array([1.0 / p[1] ** 2 for p in pairs])
    return float(np.sum(w * v) / np.sum(w)), float(1.0 / math.sqrt(np.sum(w)))


def drop_route(chi):
    """R (A_pair + A_kin)(χ) − (same)(χ 0) of the `local` runs at R 6 and 10, per region choice."""
    runs = load("drop_jump_filtered.json")["runs"]
    out = {}
    for reg in ("wide", "standard"):
        per = []
        for R in (6.0, 10.0):
            by = {r["chi"]: r for r in runs if r["R"] == R and r["mode"] == "local" and not r["frozen"]}
            if 0.0 not in by or not any(abs(c - chi) < 1e-9 for c in by):
                continue
            lab = by[next(c for c in by if abs(c - chi) < 1e-9)]["balance"][reg]
            ref = by[0.0]["balance"][reg]
            s = R * sum(lab[f"A_{k}_snap"][0] - ref[f"A_{k}_snap"][0] for k in ("pair", "kin"))
            e = R * math.sqrt(sum(lab[f"A_{k}_snap"][1] ** 2 + ref[f"A_{k}_snap"][1] ** 2 for k in ("pair", "kin")))
            per.append((s, e, R))
        if per:
            out[reg] = dict(per_radius=per, weighted=weighted([(s, e) for s, e, _ in per]))
    return out


def capillary_route(name, chi):
    rows = [q for q in load(name)["labels"] if abs(q.get("chi", 2.0) - chi) < 1e-9]
    vals = [q["sigma"] for q in rows]
    return dict(rows=[dict(nx=q["nx"], signal=q["signal"], sigma=q["sigma"], err_draws=q["err_draws"]) for q in rows],
                mean=float(np.mean(vals)), spread=float(np.std(vals, ddof=1)) if len(vals) > 1 else float("nan"))


def growth_route(name):
    g = load(name)["growth"][0]
    return dict(weighted=(g["sigma_weighted"], g["sigma_weighted_err"]), chi2=g["chi2_per_dof"],
                per_m=[(r["m"], r["sigma"], r["sigma_err"]) for r in g["rows"]], draws=g["draws"])


def collect(chi):
    tag = f"{chi:g}"
    law = {}
    if chi == 2.0:
        tt = load("thermal_tension_filtered.json")
        a = tt["labels_virial"][0]["law"]
        law["a"] = dict(what="virial, flat running interface (32 x 32)", sigma=a[0], err=a[1])
        d = growth_route("thermal_tension_filtered.json")
        prof = load("thermal_growth_profile_filtered.json")["temps"][0]["summary"]["B"]
        law["d_profile"] = dict(what="RT growth m 2-4, measured-equilibrium slope", sigma=prof["mean"], err=prof["err"])
        cap = capillary_route("thermal_capillary_filtered.json", 2.0)
    else:
        lf = load("liquid_fit.json")
        a = lf["fits"][0]
        i = int(np.argmin(np.abs(np.array(a["history"]) - chi)))
        c0 = lf["checks"]["chi 0"]
        law["a"] = dict(what="virial, flat running interface (32 x 32)", sigma=a["sigma"][i] - c0["sigma"],
                        err=math.hypot(a["sigma_err"][i], c0["sigma_err"]))
        d = growth_route(f"thermal_tension_growth_filtered_chi{tag}.json")
        prof = load(f"thermal_growth_profile_filtered_chi{tag}.json")["temps"][0]["summary"]["B"]
        law["d_profile"] = dict(what="RT growth m 2-4, measured-equilibrium slope", sigma=prof["mean"], err=prof["err"])
        cap = capillary_route(f"thermal_capillary_filtered_chi{tag}.json", chi)
    law["d"] = dict(what="RT growth m 2-4, nominal theory slope", sigma=d["weighted"][0], err=d["weighted"][1],
                    per_m=d["per_m"])
    law["c"] = dict(what="capillary wave, h and V at k 0.39 and 0.79", sigma=cap["mean"], err=cap["spread"], rows=cap["rows"])
    drop = drop_route(chi)
    if "wide" in drop:
        law["b"] = dict(what="Laplace drop R 6 and 10, fluid stresses (wide)", sigma=drop["wide"]["weighted"][0],
                        err=drop["wide"]["weighted"][1], per_radius=drop["wide"]["per_radius"],
                        standard=drop.get("standard"))
    return law


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--chi", type=float, default=None, help="the fitted χ (default: liquid_fit.json's)")
    args = ap.parse_args()
    lf = load("liquid_fit.json")
    chi = args.chi if args.chi is not None else lf["chi"]
    target = lf["sigma_target"] - lf["checks"]["chi 0"]["sigma"]
    res = dict(command="python benchmarks/liquid_routes.py", chi=chi, sigma_target=lf["sigma_target"],
               sigma_chi0=lf["checks"]["chi 0"]["sigma"], labels_target=target,
               laws={"2": collect(2.0), "fitted": collect(chi)})
    order = ("a", "b", "c", "d", "d_profile")
    res["rows"] = [dict(route=k[0], what=v["what"], sigma=v["sigma"], err=v["err"])
                   for k in order for k2, v in res["laws"]["fitted"].items() if k2 == k]
    (OUT / "liquid_routes.json").write_text(json.dumps(res, indent=1))
    L = ["# One σ, four routes: the recommended liquid at χ 2 and at its fitted χ", "",
         f"Generated by `{res['command']}` from the benchmarks' results (see its docstring). The labels' part "
         "σ(χ) − σ(χ 0) in (particles/cell) c_s² Δ, T 3·10⁻⁴, pressure filter on. The fit: χ = "
         f"{chi:.4f} for σ_target {res['sigma_target']:g} by route (a) on the total; with σ(χ 0) = "
         f"{res['sigma_chi0']:+.4f} the labels' target is {target:.4f}.", "",
         "| route | what | χ 2 | vs (a) | fitted χ | vs its target |", "|---|---|---|---|---|---|"]
    l2, lf_ = res["laws"]["2"], res["laws"]["fitted"]
    for k in order:
        if k not in l2 and k not in lf_:
            continue
        cell = lambda law, ref: (f"{law[k]['sigma']:.4f} ± {law[k]['err']:.4f}", f"{law[k]['sigma'] / ref - 1:+.1%}") if k in law else ("—", "—")  # noqa: E731
        c2 = cell(l2, l2["a"]["sigma"])
        cf = cell(lf_, target)
        what = (l2.get(k) or lf_.get(k))["what"]
        L.append(f"| ({k[0]}) | {what} | {c2[0]} | {c2[1]} | {cf[0]} | {cf[1]} |")
    L += ["", "Per m (route (d), nominal slope) and per signal (route (c)), fitted χ:", ""]
    L.append("* (d): " + "; ".join(f"m {m}: {s:.4f} ± {e:.4f}" for m, s, e in lf_["d"]["per_m"]))
    L.append("* (c): " + "; ".join(f"nx {q['nx']} {q['signal']}: {q['sigma']:.4f}" for q in lf_["c"]["rows"]))
    if "b" in lf_:
        L.append("* (b): " + "; ".join(f"R {R:g}: {s:.4f} ± {e:.4f}" for s, e, R in lf_["b"]["per_radius"])
                 + (" (standard regions: " + "; ".join(f"R {R:g}: {s:.4f} ± {e:.4f}" for s, e, R in lf_["b"]["standard"]["per_radius"]) + ")"
                    if lf_["b"].get("standard") else ""))
    (OUT / "liquid_routes.md").write_text("\n".join(L) + "\n")
    print((OUT / "liquid_routes.md").read_text())


if __name__ == "__main__":
    main()
