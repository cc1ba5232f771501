"""The recommended liquid fitted to a target σ, and the fitted law on scenes the fit never saw (issue 16).

The fit (``jaxpic.liquid_tension.fit_liquid``, what ``jaxpic fit rayleigh-taylor --sigma-target S``
runs by default): the quiet-hex law (``cubic`` r_eq 1.0, A 0.05, direct, TSC, float64) melted at
T = 3·10⁻⁴ under the pressure filter, its χ = ``sr_cross`` found so that the flat running
interface of the 32 × 32 scene (hex j = 2 / 3 lattices, ρ 4.6188 / 10.392, g 10⁻⁶) has σ_target by
the virial route (``running_sigma``: 30 units under the melt's thermostat after the 10-unit melt).
It is run from three starts (χ 0.8, 2 and 3) on one thermal draw.

Then route (a) on the fitted law, each a scene or draw the fit did not run:

* ``draw 1``, ``draw 2``: the fit's scene from other thermal draws (``sr_melt_seed``);
* ``48 x 32``, ``64 x 32``: other widths; ``32 x 24``, ``48 x 24``: another height (y_int 12), where
  the hex loader's gap between the two lattices at the interface is another (and, with χ 0 and at
  T = 10⁻³ with χ 2 and 0, whether that is the labels' part or the melt's);
* ``g 0.1``: the RT scene's own gravity (the interface is unstable and roughens from the noise);
* ``j 2 / 4``: another density ratio (the heavy fluid on the j = 4 lattice, ρ 18.475): the same law
  between other fluids, where its σ is not expected to be the target's;
* ``chi 0``: the label-free interface of the fit's scene, the reference of the routes that
  measure the labels' part (the capillary wave, the growth, the drop: they run the law and its
  χ 0 twin; ``thermal_capillary.py``, ``thermal_tension.py --law-chi``, ``drop_jump.py --chi``).

Usage: ``python benchmarks/liquid_fit.py [--sigma-target 0.03] [--cache DIR]``; writes
``benchmarks/results/liquid_fit.{md,json}``; each run cached (``.json`` per key). About 25 runs of
40–90 s on two shared cores.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import pathlib
import sys
import time

import jax

jax.config.update("jax_enable_x64", True)

from jaxpic import liquid_tension as lt  # noqa: E402
from jaxpic.scenes import rayleigh_taylor  # noqa: E402
from jaxpic.scenes.rayleigh_taylor import hex_lattice_density  # noqa: E402

OUT = pathlib.Path(__file__).parent / "results"
STARTS = (2.0, 0.8, 3.0)
CHECKS = {  # name: scene keywords on top of the fit's (unseen: the fit ran none of them)
    "draw 1": dict(sr_melt_seed=1),
    "draw 2": dict(sr_melt_seed=2),
    "48 x 32": dict(nx=48),
    "64 x 32": dict(nx=64),
    "32 x 24": dict(ny=24, y_int=12.0),
    "48 x 24": dict(nx=48, ny=24, y_int=12.0),
    "g 0.1": dict(g=0.1),
    "j 2 / 4": dict(rho2=hex_lattice_density(4)),
}


def measure(cache, over, chi):
    """``running_sigma`` of the recommended liquid at ``chi`` with ``over`` on the fit's scene; cached."""
    key = dict(over=over, chi=chi, v=1)
    f = cache / (hashlib.md5(json.dumps(key, sort_keys=True).encode()).hexdigest() + ".json")
    if f.exists():
        return json.loads(f.read_text())
    t0 = time.time()
    kw = lt.LIQUID_SCENE | lt.LIQUID_LAW | over
    r = lt.running_sigma(rayleigh_taylor(**kw, sr_cross=chi))
    out = {k: r[k] for k in ("sigma", "sigma_err", "pair", "kinetic", "bulk", "temperature", "n_blocks")}
    out |= dict(key, wall_s=time.time() - t0, loadavg=os.getloadavg()[0])
    f.write_text(json.dumps(out))
    print(f"  {over} chi {chi:.5g}: sigma {out['sigma']:+.5f} ± {out['sigma_err']:.5f} ({out['wall_s']:.0f} s)", flush=True)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sigma-target", type=float, default=0.03)
    ap.add_argument("--cache", type=pathlib.Path, default=pathlib.Path("/tmp/liquid_fit"))
    args = ap.parse_args()
    args.cache.mkdir(parents=True, exist_ok=True)
    res = dict(command="python benchmarks/liquid_fit.py " + " ".join(sys.argv[1:]),
               loadavg=" ".join(f"{v:.2f}" for v in os.getloadavg()), sigma_target=args.sigma_target,
               law=lt.LIQUID_LAW, scene=lt.LIQUID_SCENE, fits=[], checks={})
    for start in STARTS:
        r = lt.fit_cross(lambda chi: measure(args.cache, {}, chi), sigma_target=args.sigma_target, start=start)
        res["fits"].append(dict(start=start, fitted=r.fitted, converged=r.converged, history=r.history.tolist(),
                                sigma=r.sigma.tolist(), sigma_err=r.sigma_err.tolist()))
        print(f"start {start}: fitted {r.fitted:.5g} ({len(r.history)} runs)", flush=True)
    chi = res["fits"][0]["fitted"]  # the CLI's start
    res["chi"] = chi
    for name, over in CHECKS.items():
        res["checks"][name] = measure(args.cache, over, chi)
    res["checks"]["chi 0"] = measure(args.cache, {}, 0.0)
    res["checks"]["chi 0, 48 x 24"] = measure(args.cache, CHECKS["48 x 24"], 0.0)
    # the height's effect on a fully melted liquid: T 1e-3, χ 2 and 0, 32 x 32 and 48 x 24
    res["hot"] = {f"{box}, chi {chi:g}": measure(args.cache, over | {"sr_temperature": 1e-3}, chi)
                  for box, over in (("32 x 32", {}), ("48 x 24", CHECKS["48 x 24"])) for chi in (2.0, 0.0)}
    OUT.mkdir(exist_ok=True)
    (OUT / "liquid_fit.json").write_text(json.dumps(res, indent=1))
    write_md(res, OUT / "liquid_fit.md")
    print((OUT / "liquid_fit.md").read_text())


def write_md(res, path):
    st = res["sigma_target"]
    L = ["# The recommended liquid fitted to a σ, and route (a) on scenes the fit never saw", "",
         f"Generated by `{res['command']}` (load average at start {res['loadavg']}; see the script's docstring). "
         "Law: " + ", ".join(f"{k} {v}" for k, v in res["law"].items()) + ". Fit scene: "
         + ", ".join(f"{k} {v:g}" if isinstance(v, float) else f"{k} {v}" for k, v in res["scene"].items())
         + ". σ = the running flat interface's Σ (P_N − P_T) over |y − y_int| ≤ 5 (kinetic + pair), 30 units "
         "after the melt, ± the standard error of 5-unit block means; (particles/cell) c_s² Δ.", "",
         f"**The fit** to σ_target = {st:g} (root find on the measured σ(χ); stop within 3 % or one standard error):", "",
         "| start χ | runs: χ → σ | fitted χ | converged |", "|---|---|---|---|"]
    for f in res["fits"]:
        runs = "; ".join(f"{c:.4g} → {s:.4f} ± {e:.4f}" for c, s, e in zip(f["history"], f["sigma"], f["sigma_err"], strict=True))
        L.append(f"| {f['start']:g} | {runs} | {f['fitted']:.4f} | {f['converged']} |")
    chis = [f["fitted"] for f in res["fits"]]
    L += ["", f"The three starts' fitted χ span {min(chis):.4f}–{max(chis):.4f} ({(max(chis) / min(chis) - 1):.1%}).", "",
          f"**Route (a) on the fitted law** (χ = {res['chi']:.4f}, the start-2 fit) on scenes the fit did not run:", "",
          "| scene | σ | σ/σ_target − 1 | pair, kinetic | bulk light, heavy | T | wall s |", "|---|---|---|---|---|---|---|"]
    for name, r in res["checks"].items():
        L.append(f"| {name} (χ {r['chi']:.4g}) | {r['sigma']:+.4f} ± {r['sigma_err']:.4f} | {r['sigma'] / st - 1:+.1%} | "
                 f"{r['pair']:+.4f}, {r['kinetic']:+.4f} | {r['bulk']['light']:+.4f}, {r['bulk']['heavy']:+.4f} | "
                 f"{r['temperature']:.3g} | {r['wall_s']:.0f} |")
    L += ["", "**Height at T = 10⁻³** (both lattices melted), χ 2 and 0 (not the fitted law; the labels' part in the last column):", "",
          "| scene | σ | labels' part |", "|---|---|---|"]
    for box in ("32 x 32", "48 x 24"):
        a, b = res["hot"][f"{box}, chi 2"], res["hot"][f"{box}, chi 0"]
        L.append(f"| {box} | χ 2 {a['sigma']:+.4f} ± {a['sigma_err']:.4f}, χ 0 {b['sigma']:+.4f} ± {b['sigma_err']:.4f} | "
                 f"{a['sigma'] - b['sigma']:.4f} |")
    c0 = res["checks"]["chi 0"]["sigma"]
    L += ["", f"The labels' part at the fitted χ, the target of the routes that subtract a χ 0 twin: σ_target − σ(χ 0) = "
          f"{st:g} − ({c0:+.4f}) = {st - c0:.4f}."]
    path.write_text("\n".join(L) + "\n")


if __name__ == "__main__":
    main()
