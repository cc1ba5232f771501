"""A scene and law whose RT growth shows the pair law's σ, and where that stops (issue 16).

Two parts.

* **Scan** (``jaxpic.theory.pair_mean_field``, about 5–60 s per configuration): for each
  configuration (density profile ρ1 → ρ2 over a tanh of ``y_size`` cells at y = 16 of 32, the
  ``cubic`` law's range r_eq and amplitude A, the cross excess χ, gravity g, the coupling, like +
  cross pair weights (1, 1, 1 + χ, what the scheme does) or the cross term alone (0, 0, χ)), and
  m = 1–4 on 32 cells: the law's Δγ² = γ²(no force) − γ²(law) in mean field, against the same
  Δγ² of ``diffuse_compressible`` at the law's static σ (the scene's ``sigma_static``:
  ``surface_tension.static_sigma``, the label step's cross σ at ρ(y_label) plus the like pairs'
  square-gradient σ; the cross σ alone for cross-only weights), and the σ at which
  ``diffuse_compressible`` has the mean field's γ² ("σ implied"), over the static σ. Both γ² of a
  Δγ² come from one solver at one resolution (n = 256 fine intervals), so the discretisation
  cancels.
* **Runs** of the chosen scene (``rayleigh_taylor``, 32 × 32, float64, ``cubic``, balanced start,
  ``n_row`` = 128 = 4 nx so the loaded lattice repeats in every cell and seeds no mode of its own),
  modes 2, 3, 4 by default (``--modes``), each beside the run without the force and the run at χ = 0: the seeded
  mode's signed cos(kx) projection of v_y (``pair_law_linear.cos_amplitude``), its exponential-phase
  rate (``diagnostics.measure_growth``) and 10-unit slopes of ln|a|; the late rate (mean slope over
  the settled window ``LATE``); measured Δγ² against the mean field and σ theory, and the σ implied
  by each mode's rate (the σ at which ``diffuse_compressible`` of the scene grows at that rate),
  absolutely and counted from the χ = 0 run (which carries the like pairs' k-independent offset).

Units: cells Δ, c_s, Δ/c_s; γ in c_s/Δ; σ in (particles/cell) c_s² Δ.

Usage: ``python benchmarks/pair_sigma_scene.py [--cache DIR] [--scan-only] [--modes 2 3 4]``; writes
``benchmarks/results/pair_sigma_scene.{json,md}``. Scan and runs are cached per key (JSON); uncached,
the scan takes about 10 minutes and the 18 runs (two scenes, three modes, none / χ = 0 / law)
about 5 on two shared cores.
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
import jax.numpy as jnp
import numpy as np

jax.config.update("jax_enable_x64", True)
sys.path.insert(0, str(pathlib.Path(__file__).parent))

from jaxpic import surface_tension as st  # noqa: E402
from jaxpic.forces import short_range as sr  # noqa: E402
from jaxpic.scenes.rayleigh_taylor import _cumulative_mass  # noqa: E402
from jaxpic.theory import TanhProfile, diffuse_compressible  # noqa: E402
from jaxpic.theory.pair_mean_field import pair_mean_field  # noqa: E402

OUT = pathlib.Path(__file__).parent / "results"
NX = LY = 32
Y_INT, PM_TOP, GAMMA, N_FINE, N_ROW = 16.0, 6.0, 5.0 / 3.0, 256, 128
BASE = dict(rho1=2.0, rho2=6.0, y_size=2.0, g=0.05, r_eq=1.5, A=0.05, chi=1.2, coupling="grid", kind="like+cross")
# the scan: one knob at a time from BASE (the old scene), then the combinations that the first
# passes pointed to (the weak limit, the strength against g Δρ, like + cross and the grid)
SCAN = ([dict(coupling="direct", kind="cross", y_size=ys, r_eq=r) for ys in (0.5, 1.0, 2.0) for r in (0.75, 1.0, 1.5, 2.0)]
        + [dict(coupling="direct", kind="cross", y_size=ys, A=0.01) for ys in (0.5, 1.0)]
        + [dict(coupling="direct", kind="cross", y_size=ys, r_eq=1.0, chi=6.0) for ys in (0.5, 1.0)]
        + [dict(coupling="direct", kind="cross", y_size=1.0, g=0.1, A=a) for a in (0.025, 0.05)]
        + [dict(coupling=c, y_size=ys, A=0.02) for ys in (1.0, 0.5) for c in ("direct", "grid")]
        + [dict(coupling=c, y_size=ys, g=0.1) for ys in (1.0, 0.5) for c in ("direct", "grid")]
        + [dict(coupling="grid")])
MODES = (1, 2, 3, 4)
SEED, T_END, LATE = 1e-3, 50.0, (20.0, 40.0)  # velocity seed, c_s; run length; settled window


def profile(c):
    return TanhProfile(c["rho1"], c["rho2"], Y_INT, c["y_size"])


def fluid_kw(c):
    rho0 = _cumulative_mass(float(LY), c["rho1"], c["rho2"], Y_INT, c["y_size"]) / LY
    return dict(pm_top=PM_TOP, gamma=GAMMA, rho0=rho0, p0=rho0 / GAMMA)


def law_params(c, chi=None):
    return sr.make_short_range_params(jnp.float64, sr_amplitude=c["A"], r_eq=c["r_eq"],
                                      sr_cross=c["chi"] if chi is None else chi)


def sigmas(c):
    """The law's static σ (``surface_tension.static_sigma`` of the profile, label at Y_INT) and
    the one the scan compares with (the cross σ alone for cross-only weights)."""
    prof = profile(c)
    s = st.static_sigma("cubic", law_params(c), lambda y: np.asarray(prof(y)), float(LY),
                        rho_label=float(prof(np.asarray(Y_INT))))
    s["sigma_used"] = s["sigma_static_cross"] if c["kind"] == "cross" else max(s["sigma_static"], 0.0)
    return s


def dc_gamma2(c, k, sigma, n=N_FINE):
    return diffuse_compressible(k, c["g"], profile(c), float(LY), sigma=sigma, n=n, **fluid_kw(c)).interface_gamma2


def implied_sigma(c, k, dgamma2, n=N_FINE):
    """The σ at which ``diffuse_compressible`` takes ``dgamma2`` off its σ = 0 γ² (secant from the
    slope at σ = 0.05, two corrections; Δγ² is close to linear in σ below the cut-off)."""
    d0 = dc_gamma2(c, k, 0.0, n)
    slope = (d0 - dc_gamma2(c, k, 0.05, n)) / 0.05
    s = dgamma2 / slope
    for _ in range(2):
        if s <= 0:
            break
        s -= ((d0 - dc_gamma2(c, k, s, n)) - dgamma2) / slope
    return float(s)


def scan_one(c):
    """Mean-field Δγ² against σ theory for m in MODES (module docstring)."""
    prof, kw = profile(c), fluid_kw(c)
    p = law_params(c)
    f = jax.jit(lambda r: sr.pair_potential("cubic", r, p))
    pot = lambda r: np.asarray(f(jnp.asarray(r, jnp.float64)))  # noqa: E731
    s = sigmas(c)
    w = (0.0, 0.0, c["chi"]) if c["kind"] == "cross" else (1.0, 1.0, 1.0 + c["chi"])
    rows = []
    for m in MODES:
        k = 2 * math.pi * m / NX
        solve = lambda wts, cp: pair_mean_field(k, c["g"], prof, float(LY), potential=pot, r_cut=c["r_eq"],  # noqa: E731
                                                y_label=Y_INT, weights=wts, n=N_FINE, coupling=cp, **kw)
        g_none = solve((0.0, 0.0, 0.0), "direct").interface_gamma2
        mf = solve(w, c["coupling"])
        d_law = g_none - mf.interface_gamma2
        d_sig = dc_gamma2(c, k, 0.0) - dc_gamma2(c, k, s["sigma_used"])
        rows.append(dict(m=m, k=k, gamma2_none=g_none, gamma2_law=mf.interface_gamma2, d_law=d_law, d_sigma=d_sig,
                         sigma_implied=implied_sigma(c, k, d_law), max_imag=mf.max_imag))
    return dict(cfg=c, **s, rows=rows)


def cached(cache, key, fn):
    f = cache / (hashlib.md5(json.dumps(key, sort_keys=True).encode()).hexdigest() + ".json")
    if not f.exists():
        t0 = time.time()
        out = fn()
        out["wall_s"] = time.time() - t0
        f.write_text(json.dumps(out))
    return json.loads(f.read_text())


# --- runs ------------------------------------------------------------------------------------
def run(c, mode, chi, with_law=True):
    """One RT run of scene ``c`` (``chi`` in place of its χ; ``with_law=False``: no pair force):
    t, the signed cos(kx) projection of v_y, the scene's theory numbers."""
    import jaxpic
    import jaxpic.diagnostics as dg
    from jaxpic.scenes import rayleigh_taylor
    from pair_law_linear import cos_amplitude

    dg.mode_amplitude = cos_amplitude
    law = dict(short_range="cubic", r_eq=c["r_eq"], sr_amplitude=c["A"], sr_start="balanced",
               sr_coupling=c["coupling"], sr_cross=chi) if with_law else {}
    sc = rayleigh_taylor(nx=NX, ny=LY, y_int=Y_INT, y_size=c["y_size"], rho1=c["rho1"], rho2=c["rho2"],
                         pm_top=PM_TOP, dtype="float64", g=c["g"], mode=mode, amplitude=SEED, n_row=N_ROW, **law)
    n = int(round(T_END / float(sc.params.dt)))
    res = jaxpic.simulate(sc, n, save_every=10, progress=False)
    d = res.diagnostics
    th = {k: float(v) for k, v in sc.theory.items() if isinstance(v, (int, float))}
    return dict(t=np.asarray(d["t"]).tolist(), a=np.asarray(d["mode_amplitude"]).tolist(),
                n_particles=int(sc.state.x.shape[0]), theory=th)


def slopes(t, a, window=10.0, step=5.0):
    """10-unit least-squares slopes of ln|a|, every 5 units: [(t_mid, slope)]."""
    dt = t[1] - t[0]
    n, s = int(round(window / dt)), int(round(step / dt))
    la = np.log(np.abs(a))
    return [(float(t[i + n // 2]), float(np.polyfit(t[i:i + n + 1], la[i:i + n + 1], 1)[0])) for i in range(0, len(t) - n, s)]


def late_rate(t, a):
    """The slope of ln|a| over LATE (one least-squares line)."""
    sel = (t >= LATE[0]) & (t <= LATE[1])
    return float(np.polyfit(t[sel], np.log(np.abs(a[sel])), 1)[0])


def growth(t, a):
    import jaxpic.diagnostics as dg

    try:
        mg = dg.measure_growth(t, np.abs(a), a**2)
        return dict(rate=mg["growth_rate"], window=list(mg["t_window"]), efolds=mg["efolds"])
    except dg.NoLinearPhase as e:
        return dict(rate=None, why=str(e).split(":")[0])


def assemble_runs(c, got, theory_row):
    rows = []
    s = sigmas(c)
    s0 = sigmas(dict(c, chi=0.0))
    for m in sorted({int(k.split(":")[1]) for k in got}):
        k = 2 * math.pi * m / NX
        tr = {r["m"]: r for r in theory_row}[m]
        series = {w: (np.asarray(got[f"{w}:{m}"]["t"]), np.asarray(got[f"{w}:{m}"]["a"])) for w in ("none", "chi0", "law")}
        late = {w: late_rate(*v) for w, v in series.items()}
        d_law, d_chi0 = late["none"] ** 2 - late["law"] ** 2, late["none"] ** 2 - late["chi0"] ** 2
        rows.append(dict(
            m=m, k=k, late=late, fit={w: growth(*v) for w, v in series.items()},
            slopes={w: slopes(*v) for w, v in series.items()},
            gamma_theory_none=math.sqrt(max(tr["gamma2_none"], 0.0)), gamma_theory_mf=math.sqrt(max(tr["gamma2_law"], 0.0)),
            gamma_theory_sigma=math.sqrt(max(dc_gamma2(c, k, s["sigma_used"]), 0.0)),
            d_measured=d_law, d_measured_chi0=d_chi0, d_mf=tr["d_law"], d_sigma=tr["d_sigma"],
            sigma_implied=implied_sigma(c, k, d_law), sigma_implied_cross=implied_sigma(c, k, d_law - d_chi0),
            scene_theory=got[f"law:{m}"]["theory"]))
    return dict(sigma_static=s, sigma_static_chi0=s0, rows=rows)


def write_md(res, path):
    e = lambda v: f"{v * 1e4:+.1f}"  # noqa: E731
    L = ["# A scene where the pair law's growth shows its σ", "",
         "Generated by `python benchmarks/pair_sigma_scene.py` (see its docstring). Δγ² = γ²(no force) − γ²(law) "
         "in units of 1e-4; σ implied: the σ at which `diffuse_compressible` takes that Δγ² off, over the static σ "
         f"(`surface_tension.static_sigma`; the cross σ alone for cross-only weights). Mean field: n = {N_FINE}, "
         "32 × 32, label at y = 16.", "",
         "**Scan** (mean field against σ theory, m = 1–4):", "",
         "| weights | coupling | y_size | r_eq | A | χ | g | σ static | m=1: Δγ² MF, σ; σ_imp/σ | m=2 | m=3 | m=4 |",
         "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for o in res["scan"]:
        c = o["cfg"]
        cell = lambda r: f"{e(r['d_law'])}, {e(r['d_sigma'])}; {r['sigma_implied'] / o['sigma_used']:.2f}" + (  # noqa: E731
            f" (Im {r['max_imag']:.0e})" if r["max_imag"] > 1e-3 else "")
        L.append(f"| {c['kind']} | {c['coupling']} | {c['y_size']:g} | {c['r_eq']:g} | {c['A']:g} | {c['chi']:g} | {c['g']:g} | "
                 f"{o['sigma_used']:.4f} | " + " | ".join(cell(r) for r in o["rows"]) + " |")
    for name, rr in res.get("runs", {}).items():
        c, s = rr["cfg"], rr["sigma_static"]
        L += ["", f"**Runs: {name}** ({json.dumps(c)}; seed {SEED:g}, t ≤ {T_END:g}, n_row {N_ROW}; static σ "
              f"{s['sigma_static']:.4f} = cross {s['sigma_static_cross']:.4f} + gradient {s['sigma_static_gradient']:.4f}; "
              f"late rate: one line through ln|a| over t = {LATE[0]:g}–{LATE[1]:g}):", "",
              "| m | k | late γ: none, χ = 0, law | theory γ: none, mean field, σ | Δγ²: measured, χ = 0, mean field, σ | "
              "σ implied / static: law, law − χ=0 | measure_growth: law (window) |", "|---|---|---|---|---|---|---|"]
        for r in rr["rows"]:
            lt, fg = r["late"], r["fit"]["law"]
            fit = "no phase" if fg["rate"] is None else f"{fg['rate']:.4f} ({fg['window'][0]:.0f}–{fg['window'][1]:.0f})"
            L.append(f"| {r['m']} | {r['k']:.3f} | {lt['none']:.4f}, {lt['chi0']:.4f}, {lt['law']:.4f} | "
                     f"{r['gamma_theory_none']:.4f}, {r['gamma_theory_mf']:.4f}, {r['gamma_theory_sigma']:.4f} | "
                     f"{e(r['d_measured'])}, {e(r['d_measured_chi0'])}, {e(r['d_mf'])}, {e(r['d_sigma'])} | "
                     f"{r['sigma_implied'] / s['sigma_used']:.2f}, {r['sigma_implied_cross'] / s['sigma_static_cross']:.2f} | {fit} |")
        L += ["", "10-unit slopes of ln|a| (t_mid: none / χ = 0 / law):", ""]
        for r in rr["rows"]:
            sl = r["slopes"]
            L.append(f"* m = {r['m']}: " + "; ".join(
                f"{a[0]:.0f}: {a[1]:.3f}/{b[1]:.3f}/{d[1]:.3f}" for a, b, d in zip(sl["none"], sl["chi0"], sl["law"])))
    path.write_text("\n".join(L) + "\n")


RUN_CFGS = {}  # name: scene config, filled in main() from --run (a key of CHOICES)
CHOICES = {
    "g0.1-ys1-direct": dict(BASE, g=0.1, y_size=1.0, coupling="direct"),
    "g0.1-ys1-grid": dict(BASE, g=0.1, y_size=1.0, coupling="grid"),
}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cache", type=pathlib.Path, default=pathlib.Path("/tmp/pair_sigma_scene"))
    ap.add_argument("--scan-only", action="store_true")
    ap.add_argument("--run", nargs="*", default=list(CHOICES), choices=list(CHOICES))
    ap.add_argument("--modes", type=int, nargs="*", default=[2, 3, 4])
    args = ap.parse_args()
    args.cache.mkdir(parents=True, exist_ok=True)
    res = {"scan": []}
    for d in SCAN:
        c = dict(BASE, **d)
        o = cached(args.cache, dict(scan=c, n=N_FINE, modes=MODES), lambda: scan_one(c))
        res["scan"].append(o)
        print(c, [round(r["sigma_implied"] / o["sigma_used"], 3) for r in o["rows"]], flush=True)
    if not args.scan_only:
        res["runs"] = {}
        for name in args.run:
            c = CHOICES[name]
            th = cached(args.cache, dict(scan=c, n=N_FINE, modes=MODES), lambda: scan_one(c))["rows"]
            got = {}
            for m in args.modes:
                for w, chi, law in (("none", 0.0, False), ("chi0", 0.0, True), ("law", c["chi"], True)):
                    key = dict(run=c, mode=m, chi=chi, law=law, seed=SEED, t_end=T_END, n_row=N_ROW)
                    got[f"{w}:{m}"] = cached(args.cache, key, lambda: run(c, m, chi, law))
                    print(name, w, m, "wall", round(got[f"{w}:{m}"]["wall_s"]), flush=True)
            res["runs"][name] = dict(cfg=c, **assemble_runs(c, got, th))
    OUT.mkdir(exist_ok=True)
    (OUT / "pair_sigma_scene.json").write_text(json.dumps(res, indent=1))
    write_md(res, OUT / "pair_sigma_scene.md")
    print((OUT / "pair_sigma_scene.md").read_text())


if __name__ == "__main__":
    main()
