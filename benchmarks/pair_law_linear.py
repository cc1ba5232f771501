"""Does the two-fluid pair law answer the seed linearly, and does its tension show in the growth?

Three measurements for issue 16 ("a pair law whose tension is real"), on the scene of
``benchmarks/pair_tension.py`` (ρ 2 → 6 over 2 cells, 32 × 32, g = 0.05, range r_eq = 1.5,
A = 0.05, balanced start, grid coupling, float64, to t = 60). The mode amplitude is the signed
cos(kx)-projection of v_y, Σ_p v_{y,p} cos(k x_p)/N (the seed's phase).

* **The loader against the grid.** The row loader's default 110 particles per row on 32 cells
  (every other one lifted) alias onto m = 4 and 6, so an *unseeded* run grows those modes by
  itself (``pair_tension_twin.py``). With ``n_row`` a multiple of 2 nx (here 128) the loaded
  lattice repeats within every cell and the unseeded run stays uniform in x to round-off.
* **Linearity.** The same run at seeds 0.01 and 0.001: a linear response gives
  10 a(0.001)/a(0.01) = 1 at every t. ``"soft"``'s stiffness U″ jumps to 0 at its cut-off, and
  the ratio leaves 1 from t ≈ 15; ``"cubic"`` (U = ε (1 − r/r_eq)³, C² there) keeps it.
* **The growth against the static σ.** ``cubic`` at χ = 1.2 and 2.4, seed 0.001, commensurate
  loader, modes 1, 2, 3, 4, 6: the exponential-phase rate (``diagnostics.measure_growth``) and its
  10-unit local slopes, against the no-force run and ``theory.diffuse_compressible`` at the law's
  static (mean-field) σ; and the Kirkwood–Buff σ summed over the particles of the unseeded run
  (``surface_tension.virial_sigma_particles``, pairs within 3 cells of the interface) at t = 0,
  20, 40, 60.
* **What the law does to the growth.** The late rate (t ≥ 30) with χ = 0, 1.2, 2.4 against the
  no-force run's: the γ² it takes off, the σ that would explain that in the theory, and the
  label step's mean-field σ(k)/σ(0) (``surface_tension.cross_sigma_k``), which says whether the
  range against the wavelength can explain a σ that falls with k.

Usage: ``python benchmarks/pair_law_linear.py [--cache DIR]``; writes
``benchmarks/results/pair_law_linear.{json,md}``. Runs are cached per key (JSON); about 30 runs of
10–90 s each on two cores.
"""

from __future__ import annotations

import argparse
import json
import math
import pathlib
import sys
import time

import jax.numpy as jnp
import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).parent))
import pair_tension as pt  # noqa: E402  (the scene and its theory)

import jaxpic  # noqa: E402
import jaxpic.diagnostics as dg  # noqa: E402
from jaxpic import surface_tension  # noqa: E402
from jaxpic.forces import short_range as sr  # noqa: E402
from jaxpic.scenes import rayleigh_taylor  # noqa: E402
from jaxpic.theory import TanhProfile  # noqa: E402

OUT = pathlib.Path(__file__).parent / "results"
NX, T_END, N_ROW, MODES, CHIS = 32, 60.0, 128, (1, 2, 3, 4, 6), (0.0, 1.2, 2.4)
LATE = 30.0  # the late rate: the mean of the 10-unit slopes of ln|a| from here on


def cos_amplitude(state, mode, lx):
    """Σ_p v_{y,p} cos(k x_p)/N, signed."""
    k = 2.0 * math.pi * mode / lx
    return jnp.sum(state.v[:, 1] * jnp.cos(k * state.x[:, 0])) / state.v.shape[0]


def law(name, chi):
    return {} if name == "none" else dict(short_range=name, r_eq=1.5, sr_amplitude=0.05, sr_start="balanced",
                                          sr_coupling="grid", sr_cross=chi)


def run(name, chi, mode, amp, n_row, kb=False):
    dg.mode_amplitude = cos_amplitude
    sc = rayleigh_taylor(nx=NX, **pt.SCENE, g=pt.G, mode=mode, amplitude=amp, n_row=n_row, **law(name, chi))
    n = int(round(T_END / float(sc.params.dt)))
    t0 = time.time()
    res = jaxpic.simulate(sc, n, save_every=10, snapshot_every=n // 3 if kb else None, progress=False)
    d = res.diagnostics
    out = dict(t=np.asarray(d["t"]).tolist(), a=np.asarray(d["mode_amplitude"]).tolist(), wall_s=time.time() - t0,
               n_particles=int(sc.state.x.shape[0]))
    if kb:
        snaps = [(0.0, sc.state.x)] + [(float(s["t"]), s["positions"]) for s in res.snapshots]
        out["kb"] = [(t, surface_tension.virial_sigma_particles(name, sc.params.sr, np.asarray(x), sc.config.grid.lx,
                                                                 sc.config.grid.ly, y_cut=3.0, species=sc.state.species,
                                                                 y_mid=pt.SCENE["y_int"])) for t, x in snaps]
    return out


def plan():
    jobs = {"loader:none:default": ("none", 0.0, 4, 0.0, None), "loader:none:128": ("none", 0.0, 4, 0.0, N_ROW),
            "loader:soft:default": ("soft", 1.2, 4, 0.0, None)}
    for name in ("soft", "cubic"):
        for amp in (0.01, 0.001):
            jobs[f"linear:{name}:{amp}"] = (name, 1.2, 4, amp, N_ROW)
    for m in MODES:
        jobs[f"rate:none:0:{m}"] = ("none", 0.0, m, 0.001, N_ROW)
        for chi in CHIS:
            jobs[f"rate:cubic:{chi}:{m}"] = ("cubic", chi, m, 0.001, N_ROW)
    jobs["kb:cubic:2.4"] = ("cubic", 2.4, 2, 0.0, N_ROW, True)
    return jobs


def static_sigma(chi):
    prof = TanhProfile(pt.SCENE["rho1"], pt.SCENE["rho2"], pt.SCENE["y_int"], pt.SCENE["y_size"])
    p = sr.make_short_range_params(jnp.float64, sr_amplitude=0.05, r_eq=1.5, sr_cross=chi)
    rho = lambda y: np.asarray(prof(y))  # noqa: E731
    return (surface_tension.cross_sigma("cubic", p, float(rho(np.asarray(pt.SCENE["y_int"]))))
            + surface_tension.square_gradient_sigma("cubic", p, rho, float(pt.SCENE["ny"])))


def slopes(t, a, window=10.0):
    n = int(round(window / (t[1] - t[0])))
    la = np.log(np.abs(a))
    return [float(np.polyfit(t[i:i + n + 1], la[i:i + n + 1], 1)[0]) for i in range(0, len(t) - n, n)]


def sigma_for(k, gamma):
    """The σ at which the scene's theory grows at ``gamma`` (None where no σ ≥ 0 does)."""
    from scipy.optimize import brentq

    f = lambda s: pt.theory_rate(k, s) - gamma  # noqa: E731
    return float(brentq(f, 0.0, 5.0)) if f(0.0) > 0.0 > f(5.0) else None


def response(t, a, t_none, a_none, k, chi):
    """The late rate γ with the law and without it, the γ² it takes off, the σ that would explain
    it, and the mean-field σ(k) of the label step (``surface_tension.cross_sigma_k``)."""
    late = lambda t, a: float(np.mean(slopes(t[t >= LATE], a[t >= LATE])))  # noqa: E731
    g, g0 = late(t, a), late(t_none, a_none)
    out = dict(late=g, late_none=g0, dgamma2=g0**2 - g**2, sigma_implied=sigma_for(k, g))
    if chi > 0:
        p = sr.make_short_range_params(jnp.float64, sr_amplitude=0.05, r_eq=1.5, sr_cross=chi)
        rho_l = float(TanhProfile(pt.SCENE["rho1"], pt.SCENE["rho2"], pt.SCENE["y_int"], pt.SCENE["y_size"])(
            np.asarray(pt.SCENE["y_int"])))
        out["sigma_k_ratio"] = surface_tension.cross_sigma_k("cubic", p, rho_l, k) / surface_tension.cross_sigma("cubic", p, rho_l)
    return out


def rate(t, a):
    try:
        mg = dg.measure_growth(t, np.abs(a), a**2)
        return dict(rate=mg["growth_rate"], window=mg["t_window"], efolds=mg["efolds"])
    except dg.NoLinearPhase as e:
        return dict(rate=None, why=str(e).split(":")[0])


def assemble(got):
    arr = lambda key: (np.asarray(got[key]["t"]), np.asarray(got[key]["a"]))  # noqa: E731
    loader = {k.split(":", 1)[1]: dict(n_particles=v["n_particles"], a_end=abs(v["a"][-1]), a_max=float(np.max(np.abs(v["a"]))))
              for k, v in got.items() if k.startswith("loader:")}
    linear = {}
    for name in ("soft", "cubic"):
        t, a1 = arr(f"linear:{name}:0.01")
        _, a2 = arr(f"linear:{name}:0.001")
        ratio = 10.0 * a2 / a1
        linear[name] = dict(t=t[::20].tolist(), ratio=ratio[::20].tolist(), worst_t40=float(np.max(np.abs(ratio[t <= 40] - 1))))
    sig = {chi: static_sigma(chi) for chi in CHIS}
    rows = []
    for m in MODES:
        k = 2 * math.pi * m / NX
        t, a0 = arr(f"rate:none:0:{m}")
        row = dict(mode=m, k=k, theory0=pt.theory_rate(k, 0.0), none=rate(t, a0))
        for chi in CHIS:
            t, a = arr(f"rate:cubic:{chi}:{m}")
            row[chi] = dict(rate(t, a), theory=pt.theory_rate(k, max(sig[chi], 0.0)), slopes=slopes(t, a),  # χ = 0: σ < 0
                            **response(t, a, *arr(f"rate:none:0:{m}"), k, chi))
        rows.append(row)
    return dict(static_sigma=sig, loader=loader, linear=linear, rates=rows, kb=sorted({round(t, 6): s for t, s in got["kb:cubic:2.4"]["kb"]}.items()),
                walls={k: v["wall_s"] for k, v in got.items()})


def write_md(res, path):
    f = lambda d: "no phase" if d.get("rate") is None else f"{d['rate']:.4f} ({d['window'][0]:.0f}–{d['window'][1]:.0f})"  # noqa: E731
    sig = res["static_sigma"]
    lo = res["loader"]
    lines = ["# Linear response of the two-fluid pair law, and its tension in the growth", "",
             "Generated by `python benchmarks/pair_law_linear.py` (see its docstring). 32 × 32, ρ 2 → 6, g = 0.05, "
             "range 1.5, A = 0.05, balanced start, grid coupling, float64, t ≤ 60.", "",
             "**The loader against the grid** (unseeded, m = 4 projection; max |a| over t ≤ 60):", "",
             "| run | particles | max |a| | |a| at t = 60 |", "|---|---|---|---|"]
    for k, v in lo.items():
        lines.append(f"| {k} | {v['n_particles']} | {v['a_max']:.2e} | {v['a_end']:.2e} |")
    lines += ["", "**Linearity**: 10 a(seed 0.001)/a(seed 0.01), m = 4, χ = 1.2, n_row = 128:", "",
              "| law | " + " | ".join(f"t = {t:.0f}" for t in res["linear"]["soft"]["t"]) + " | max |ratio − 1|, t ≤ 40 |",
              "|---|" + "---|" * (len(res["linear"]["soft"]["t"]) + 1)]
    for name, v in res["linear"].items():
        lines.append(f"| {name} | " + " | ".join(f"{r:.3f}" for r in v["ratio"]) + f" | {v['worst_t40']:.3f} |")
    lines += ["", "**Growth rates**, `cubic`, seed 0.001, n_row = 128 (window of the exponential phase; theory "
              f"`diffuse_compressible` at the static σ: χ = 1.2 → {sig[1.2]:.3f}, χ = 2.4 → {sig[2.4]:.3f}):", "",
              "| m | k | no force (theory σ = 0) | χ = 1.2 | theory | χ = 2.4 | theory | 10-unit slopes, χ = 2.4 |",
              "|---|---|---|---|---|---|---|---|"]
    for r in res["rates"]:
        lines.append(f"| {r['mode']} | {r['k']:.3f} | {f(r['none'])} ({r['theory0']:.4f}) | {f(r[1.2])} | "
                     f"{r[1.2]['theory']:.4f} | {f(r[2.4])} | {r[2.4]['theory']:.4f} | "
                     + " ".join(f"{s:.3f}" for s in r[2.4]["slopes"]) + " |")
    lines += ["", f"**What the law does to the growth** (late rate: the mean 10-unit slope of ln|a| from t = {LATE:.0f}; "
              "Δγ² = γ²(no force) − γ²(law); σ implied: the σ at which the theory grows at the late rate; "
              "σ(k)/σ(0): the mean-field label step's, `surface_tension.cross_sigma_k`):", "",
              "| m | k | no force | χ = 0 | χ = 1.2: late, Δγ², σ implied | χ = 2.4: late, Δγ², σ implied | σ(k)/σ(0) |",
              "|---|---|---|---|---|---|---|"]
    opt = lambda v: "none" if v is None else f"{v:.3f}"  # noqa: E731
    for r in res["rates"]:
        c = lambda chi: f"{r[chi]['late']:.4f}, {r[chi]['dgamma2']:+.5f}, {opt(r[chi]['sigma_implied'])}"  # noqa: E731
        lines.append(f"| {r['mode']} | {r['k']:.3f} | {r[0.0]['late_none']:.4f} | {r[0.0]['late']:.4f} | {c(1.2)} | {c(2.4)} | "
                     f"{r[2.4]['sigma_k_ratio']:.3f} |")
    lines += ["", "**Kirkwood–Buff σ of the unseeded run's particles** (χ = 2.4, within 3 cells of the interface): "
              + ", ".join(f"t = {t:.0f}: {s:.3f}" for t, s in res["kb"]), ""]
    path.write_text("\n".join(lines))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cache", type=pathlib.Path, default=pathlib.Path("/tmp/pair_law_linear"))
    args = ap.parse_args()
    args.cache.mkdir(parents=True, exist_ok=True)
    got = {}
    for key, job in plan().items():
        f = args.cache / (key.replace(":", "_") + ".json")
        if not f.exists():
            f.write_text(json.dumps(run(*job)))
            print(key, "done", flush=True)
        got[key] = json.loads(f.read_text())
    res = assemble(got)
    OUT.mkdir(exist_ok=True)
    (OUT / "pair_law_linear.json").write_text(json.dumps(res, indent=1, default=str))
    write_md(res, OUT / "pair_law_linear.md")
    print((OUT / "pair_law_linear.md").read_text())


if __name__ == "__main__":
    main()
