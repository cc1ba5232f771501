"""The seeded mode's linear response, measured against an unseeded twin; and the law without like pairs.

Two cause measurements for issue 16 ("a pair law whose tension is real"), beside
``benchmarks/pair_tension.py`` (same scene: ρ 2 → 6 over 2 cells, 32 × 32, g = 0.05, seed
velocity 0.01, ``soft`` r_c = 1.5 Δ, A = 0.05, χ = 1.2, balanced start, grid coupling, float64):

* **The unseeded twin.** The row loader's lattice is not commensurate with the grid (110
  particles per row on 32 cells, every other one lifted): its harmonics alias onto low x-modes
  (55·4 = 220 = 7·32 − 4: the fourth harmonic of the lift lands on m = 4), so a scene with *no*
  seed grows an m = 4 or m = 6 component by itself, from t ≈ 0. Each run here is paired with its
  twin at ``amplitude = 0``; the linear response to the seed is the difference of their
  cos(kx)-projections of v_y (the seed's phase), Σ_p v_{y,p} cos(k x_p)/N. The tables give the
  twin's |a| against the seeded run's, and the rate of the difference (``measure_growth`` on it:
  the exponential phase, not the start).
* **No like pairs.** The README's law acts between like pairs too (U_pq = (1 + χ (c_p − c_q)²)
  U): it stiffens the fluid's equation of state and gives each fluid a lattice. Here the like
  pairs' weight is set to 0 (U_pq = χ (c_p − c_q)² U: only the immiscibility is left) by
  replacing ``short_range.pair_weight`` in this process; its static σ is the unlike pairs'
  mean-field energy, ``surface_tension.cross_sigma``.

For each law: RT modes 1, 2, 3, 4, 6 against ``theory.diffuse_compressible`` at σ = 0 and at the
static σ; and the capillary wave (the same scene at g = 10⁻⁶, the pair force alone, no CSF), its
|linear response| fitted by |A cos(ωt + φ)| e^{−λt} over t ≤ 60, read as σ through the diffuse
capillary theory (``theory.surface_tension.capillary_wave``, ω² ∝ σ).

Usage: ``python benchmarks/pair_tension_twin.py [--cache DIR] [--assemble]``; writes
``benchmarks/results/pair_tension_twin.{json,md}``. Runs are cached per key (JSON); each law runs
in its own process (``--law``), since the like-pair weight is patched before anything compiles.
"""

from __future__ import annotations

import argparse
import json
import math
import pathlib
import subprocess
import sys
import time

import jax.numpy as jnp
import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).parent))
import pair_tension as pt  # noqa: E402  (the scene, law and theory of the main study)

import jaxpic  # noqa: E402
import jaxpic.diagnostics as dg  # noqa: E402
from jaxpic import surface_tension  # noqa: E402
from jaxpic.forces import short_range as sr  # noqa: E402
from jaxpic.scenes import rayleigh_taylor  # noqa: E402
from jaxpic.theory import TanhProfile  # noqa: E402

OUT = pathlib.Path(__file__).parent / "results"
NX, T_END, MODES, CAP_MODES = 32, 60.0, (1, 2, 3, 4, 6), (1, 2, 4)
LAWS = {"none": None, "soft": 1.0, "unlike-only": 0.0}  # name: like pairs' weight
_WEIGHT = sr.pair_weight


def cos_amplitude(state, mode, lx):
    """Σ_p v_{y,p} cos(k x_p)/N: the seed's phase of the m-th harmonic, signed (so twins subtract)."""
    k = 2.0 * math.pi * mode / lx
    return jnp.sum(state.v[:, 1] * jnp.cos(k * state.x[:, 0])) / state.v.shape[0]


def run(law, mode, g, amp):
    like = LAWS[law]
    sr.pair_weight = _WEIGHT if like in (None, 1.0) else (lambda p, ci, cj: like + p.sr_cross * (ci - cj) ** 2)
    dg.mode_amplitude = cos_amplitude
    kw = {} if like is None else dict(pt.SOFT, sr_coupling="grid", sr_cross=pt.CHI)
    sc = rayleigh_taylor(nx=NX, **pt.SCENE, g=g, mode=mode, amplitude=amp, **kw)
    n = int(round(T_END / float(sc.params.dt)))
    t0 = time.time()
    res = jaxpic.simulate(sc, n, save_every=10, progress=False)
    d = res.diagnostics
    return dict(t=np.asarray(d["t"]).tolist(), a=np.asarray(d["mode_amplitude"]).tolist(), wall_s=time.time() - t0)


def plan():
    jobs = {}
    for law in LAWS:
        for m in MODES:
            for amp in (pt.AMP, 0.0):
                jobs[f"rt:{law}:{m}:{amp}"] = (law, m, pt.G, amp)
        if law != "none":
            for m in CAP_MODES:
                for amp in (pt.AMP, 0.0):
                    jobs[f"cap:{law}:{m}:{amp}"] = (law, m, 1e-6, amp)
    return jobs


def static_sigma():
    prof = TanhProfile(pt.SCENE["rho1"], pt.SCENE["rho2"], pt.SCENE["y_int"], pt.SCENE["y_size"])
    p = sr.make_short_range_params(jnp.float64, sr_amplitude=pt.SOFT["sr_amplitude"], r_eq=pt.SOFT["r_eq"],
                                   sr_cross=pt.CHI)
    rho = lambda y: np.asarray(prof(y))  # noqa: E731
    cross = surface_tension.cross_sigma("soft", p, float(rho(np.asarray(pt.SCENE["y_int"]))))
    return {"soft": cross + surface_tension.square_gradient_sigma("soft", p, rho, float(pt.SCENE["ny"])),
            "unlike-only": cross}


def slopes(t, y, window=10.0):
    n = int(round(window / (t[1] - t[0])))
    la = np.log(np.abs(y))
    return [float(np.polyfit(t[i:i + n + 1], la[i:i + n + 1], 1)[0]) for i in range(0, len(t) - n, n)]


def assemble(got):
    sig = static_sigma()
    rows, caps = [], []
    for law in LAWS:
        for m in MODES:
            s, b = got[f"rt:{law}:{m}:{pt.AMP}"], got[f"rt:{law}:{m}:0.0"]
            t = np.asarray(s["t"])
            lin = np.asarray(s["a"]) - np.asarray(b["a"])
            k = 2 * math.pi * m / NX
            row = dict(law=law, mode=m, k=k, theory0=pt.theory_rate(k, 0.0),
                       theory_static=pt.theory_rate(k, sig[law]) if law in sig else None,
                       twin_over_seeded=[float(abs(b["a"][i]) / abs(s["a"][i])) for i in (len(t) // 6, len(t) // 2, -1)],
                       slopes=slopes(t, lin))
            for key, y in (("raw", np.asarray(s["a"])), ("linear", lin)):
                try:
                    mg = dg.measure_growth(t, np.abs(y), y**2)
                    row[key] = dict(rate=mg["growth_rate"], local=mg["growth_rate_local"], window=mg["t_window"],
                                    efolds=mg["efolds"], warnings=mg["warnings"])
                except dg.NoLinearPhase as e:
                    row[key] = dict(rate=None, why=str(e))
            rows.append(row)
        if law == "none":
            continue
        for m in CAP_MODES:
            s, b = got[f"cap:{law}:{m}:{pt.AMP}"], got[f"cap:{law}:{m}:0.0"]
            t = np.asarray(s["t"])
            lin = np.abs(np.asarray(s["a"]) - np.asarray(b["a"]))
            k = 2 * math.pi * m / NX
            w, lam, mis = pt.fit_standing(t, lin, 0.05)
            caps.append(dict(law=law, mode=m, k=k, omega=w, damping=lam, misfit=mis,
                             sigma=pt.sigma_from_frequency(w, k, float(pt.SCENE["ny"])),
                             lnabs=np.log(lin[::len(t) // 12]).tolist()))
    return dict(static_sigma=sig, rt=rows, capillary=caps)


def write_md(res, path):
    sig = res["static_sigma"]
    f = lambda v: "—" if v is None else f"{v:.4f}"  # noqa: E731
    lines = ["# The seeded mode against its unseeded twin; the law without like pairs", "",
             "Generated by `python benchmarks/pair_tension_twin.py` (see its docstring). Scene of "
             "`pair_tension.py`, 32 × 32, seed 0.01, t ≤ 60, float64. Static σ (mean field): "
             + ", ".join(f"{k} {v:.3f}" for k, v in sig.items()) + ".", "",
             "| law | m | twin/seeded at t=10, 30, 60 | rate raw | rate twin-subtracted (window) | theory σ=0 | theory static σ | 10-unit slopes of the difference |",
             "|---|---|---|---|---|---|---|---|"]
    for r in res["rt"]:
        lin = r["linear"]
        win = f" ({lin['window'][0]:.0f}–{lin['window'][1]:.0f})" if lin.get("rate") is not None else ""
        lines.append(f"| {r['law']} | {r['mode']} | {' / '.join(f'{x:.2f}' for x in r['twin_over_seeded'])} | "
                     f"{f(r['raw'].get('rate'))} | {f(lin.get('rate'))}{win} | {r['theory0']:.4f} | "
                     f"{f(r['theory_static'])} | {' '.join(f'{x:.3f}' for x in r['slopes'])} |")
    lines += ["", "Capillary wave (g = 10⁻⁶), twin-subtracted, |A cos(ωt + φ)| e^{−λt} over t ≤ 60:", "",
              "| law | m | ω | λ | misfit | σ from ω | ln|a| every 5 time units |", "|---|---|---|---|---|---|---|"]
    for c in res["capillary"]:
        lines.append(f"| {c['law']} | {c['mode']} | {c['omega']:.4f} | {c['damping']:.4f} | {c['misfit']:.2f} | "
                     f"{c['sigma']:.3f} | {' '.join(f'{x:.1f}' for x in c['lnabs'])} |")
    path.write_text("\n".join(lines) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cache", type=pathlib.Path, default=pathlib.Path("/tmp/pair_tension_twin"))
    ap.add_argument("--assemble", action="store_true", help="only assemble the cached runs")
    ap.add_argument("--law", choices=list(LAWS), help="run only this law's jobs (one process per law)")
    args = ap.parse_args()
    args.cache.mkdir(parents=True, exist_ok=True)
    if args.law is None and not args.assemble:
        for law in LAWS:
            subprocess.run([sys.executable, __file__, "--cache", str(args.cache), "--law", law], check=True)
    got = {}
    for key, job in plan().items():
        f = args.cache / (key.replace(":", "_") + ".json")
        if args.law is not None:
            if job[0] == args.law and not f.exists():
                f.write_text(json.dumps(run(*job)))
                print(key, "done", flush=True)
            continue
        if not f.exists():
            raise SystemExit(f"missing run {key} in {args.cache}")
        got[key] = json.loads(f.read_text())
    if args.law is not None:
        return
    res = assemble(got)
    OUT.mkdir(exist_ok=True)
    (OUT / "pair_tension_twin.json").write_text(json.dumps(res, indent=1))
    write_md(res, OUT / "pair_tension_twin.md")
    print((OUT / "pair_tension_twin.md").read_text())


if __name__ == "__main__":
    main()
