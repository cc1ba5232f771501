"""The paper's study with and without the short-range force, and the law's equation of state.

Regenerates ``benchmarks/results/short_range_study.{json,md}`` and the figures
``short_range_eos.png`` and ``short_range_rt.png``:

1. The effective equation of state of each law: the virial pressure of the particles on a
   lattice of density ρ, P_sr(ρ) = (ρ/4) Σ_{R≠0} (−|R| U'(|R|)) (2D, per unit area), for the
   square packing of the paper's loader and the hexagonal one, over ρ = 1 … 14 per cell (the
   scene's range is 3 … 12.3), beside the gas pressure p0 (ρ/ρ0)^γ of the RT scene. Where
   d(p + P_sr)/dρ < 0 the particle fluid is unstable by itself (spinodal) and clumps.
2. The Rayleigh–Taylor scene at the paper's settings (64 x 64, ρ 3 / 12.3, g 0.05, Δt 0.05):
   without the force, with eq. 26 (paper's start, balanced start, relaxed start; grid coupling),
   and with a smoother law; √KE and √(KE + ΔPE_sr) against t (the paper's Figs. 1–3), the
   exponential rates fitted over the paper's 110 steps.

Usage: ``python benchmarks/short_range_study.py [--steps 110] [--quick]`` (``--quick``: 32 x 32).
The 2 CPU cores of the machine it ran on were shared with other jobs: timings are not the point.
"""

from __future__ import annotations

import argparse
import json
import math
import pathlib
import time

import jax
import jax.numpy as jnp
import numpy as np

import jaxpic
from jaxpic.diagnostics import fit_exponential
from jaxpic.forces import short_range as sr
from jaxpic.scenes import rayleigh_taylor

OUT = pathlib.Path(__file__).parent / "results"
R_EQ = math.sqrt(2.0 / 12.3)


def lattice(kind: str, rho: float, r_max: float):
    """Lattice vectors R ≠ 0, |R| < r_max, of a square or hexagonal lattice of density rho."""
    if kind == "square":
        a = 1.0 / math.sqrt(rho)
        b1, b2 = np.array([a, 0.0]), np.array([0.0, a])
    else:
        a = math.sqrt(2.0 / (math.sqrt(3.0) * rho))
        b1, b2 = np.array([a, 0.0]), np.array([0.5 * a, 0.5 * math.sqrt(3.0) * a])
    n = int(math.ceil(r_max / (0.5 * a))) + 2
    i, j = np.meshgrid(np.arange(-n, n + 1), np.arange(-n, n + 1), indexing="ij")
    r = i.reshape(-1, 1) * b1 + j.reshape(-1, 1) * b2
    d = np.hypot(r[:, 0], r[:, 1])
    return d[(d > 0) & (d < r_max)]


_VIRIAL = {}


def virial_pressure(law, p, rho, kind, pad=4096):
    """(ρ/4) Σ_R r F(r); r padded with the cut-off (where every law's force is 0) to one shape."""
    rc = float(sr.cutoff(law, p))
    r = lattice(kind, rho, rc)
    r = np.concatenate([r, np.full(pad - len(r), rc)])
    key = (law, float(p.r_eq), float(p.sr_cut))
    if key not in _VIRIAL:
        _VIRIAL[key] = jax.jit(lambda rr: jnp.sum(sr.pair_virial(law, rr, p)))
    return 0.25 * rho * float(_VIRIAL[key](jnp.asarray(r, jnp.float64)))


def eos(laws):
    rhos = np.linspace(1.0, 14.0, 261)
    rho_mean = 7.65  # the RT scene's mean density; p0 = rho_mean/γ, γ = 5/3
    gas = (rho_mean / (5 / 3)) * (rhos / rho_mean) ** (5 / 3)
    out = {"rho": rhos.tolist(), "gas": gas.tolist()}
    for name, (law, p) in laws.items():
        for kind in ("square", "hex"):
            P = np.array([virial_pressure(law, p, r, kind) for r in rhos])
            tot = np.gradient(P + gas, rhos)
            unstable = rhos[tot < 0]
            out[f"{name}/{kind}"] = {"P_sr": P.tolist(),
                                     "unstable_range": [float(unstable.min()), float(unstable.max())]
                                     if len(unstable) else None,
                                     "unstable_in_3_12.3": bool(np.any(tot[(rhos >= 3) & (rhos <= 12.3)] < 0))}
    return out


def run_rt(label, steps, size, **kw):
    t0 = time.time()
    try:
        scene = rayleigh_taylor(**size, **kw)
    except ValueError as err:  # e.g. no magnetohydrostatic balance exists for the relaxed start
        print(f"{label:34s} refused: {err}", flush=True)
        return {"label": label, "settings": kw, "error": str(err)}
    t1 = time.time()
    res = jaxpic.simulate(scene, steps, save_every=2, progress=False)
    d = res.diagnostics
    t = d["t"]
    ke = d["kinetic_energy"]
    pe = d.get("short_range_energy", np.zeros_like(ke))
    fits = {}
    for name, y in (("sqrt_ke", np.sqrt(ke)), ("sqrt_ke_dpe", np.sqrt(np.maximum(ke + pe - pe[0], 1e-300)))):
        try:
            win = t >= 0.4 * t[-1]  # the paper fitted the late, "clearly exponential" part
            fits[name] = fit_exponential(t[win], y[win])[0]
        except ValueError:
            fits[name] = None
    out = {"label": label, "settings": {k: v for k, v in kw.items()}, "t": t.tolist(),
           "kinetic_energy": ke.tolist(), "short_range_energy": pe.tolist(),
           "mode_amplitude": d["mode_amplitude"].tolist(), "rates": fits,
           "growth_rate_theory": scene.theory["growth_rate"],
           "reallocations": res.reallocations, "build_s": t1 - t0, "run_s": time.time() - t1,
           "rebuilds": float(d.get("neighbor_rebuilds", [0])[-1]), "n_particles": int(scene.state.x.shape[0])}
    print(f"{label:34s} sqrtKE rate {fits['sqrt_ke']}, sqrt(KE+dPE) rate {fits['sqrt_ke_dpe']}, "
          f"run {out['run_s']:.0f} s, rebuilds {out['rebuilds']:.0f}, reallocations {len(res.reallocations)}",
          flush=True)
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=110)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--add", help="run only this extra run (label: poly r_eq 0.3) and merge it into the saved results")
    args = ap.parse_args()
    jax.config.update("jax_enable_x64", True)
    OUT.mkdir(exist_ok=True)
    f64 = jnp.float64
    laws = {"paper r_eq=0.403": ("paper", sr.make_short_range_params(f64, r_eq=R_EQ)),
            "poly r_eq=0.403 cut 1.6": ("poly", sr.make_short_range_params(f64, r_eq=R_EQ, sr_cut=1.6)),
            "poly r_eq=0.403 cut 2.5": ("poly", sr.make_short_range_params(f64, r_eq=R_EQ, sr_cut=2.5)),
            "lj r_eq=0.403 cut 2": ("lj", sr.make_short_range_params(f64, r_eq=R_EQ))}
    laws["poly r_eq=0.3 cut 1.6"] = ("poly", sr.make_short_range_params(f64, r_eq=0.3, sr_cut=1.6))
    state_eq = eos(laws)
    size = dict(nx=32, ny=32, y_int=16.0) if args.quick else {}
    if args.add:
        saved = json.loads((OUT / "short_range_study.json").read_text())
        runs = [r for r in saved["rt"] if r["label"] != "poly cut 1.6, r_eq 0.3, balanced"]
        runs.append(run_rt("poly cut 1.6, r_eq 0.3, balanced", args.steps, size, short_range="poly",
                           sr_cut=1.6, r_eq=0.3, sr_start="balanced"))
        (OUT / "short_range_study.json").write_text(json.dumps({"eos": state_eq, "rt": runs}, indent=1))
        figures(state_eq, runs, laws)
        table(state_eq, runs, args)
        return
    runs = [run_rt("no force", args.steps, size),
            run_rt("eq. 26, paper's start", args.steps, size, short_range="paper"),
            run_rt("eq. 26, balanced start", args.steps, size, short_range="paper", sr_start="balanced"),
            run_rt("eq. 26, relaxed start", args.steps, size, short_range="paper", sr_start="relaxed",
                   sr_relax_steps=100),
            run_rt("poly cut 1.6, paper's start", args.steps, size, short_range="poly", sr_cut=1.6),
            run_rt("poly cut 1.6, balanced start", args.steps, size, short_range="poly", sr_cut=1.6,
                   sr_start="balanced"),
            run_rt("poly cut 1.6, r_eq 0.3, balanced", args.steps, size, short_range="poly", sr_cut=1.6,
                   r_eq=0.3, sr_start="balanced")]
    (OUT / "short_range_study.json").write_text(json.dumps({"eos": state_eq, "rt": runs}, indent=1))
    figures(state_eq, runs, laws)
    table(state_eq, runs, args)


def figures(state_eq, runs, laws):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rho = np.array(state_eq["rho"])
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2), constrained_layout=True)
    for i, name in enumerate(laws):
        for kind, style in (("square", "--"), ("hex", "-")):
            P = np.array(state_eq[f"{name}/{kind}"]["P_sr"])
            ax[0].plot(rho, P, style, color=f"C{i}", label=f"{name}, {kind}")
            ax[1].plot(rho, np.gradient(P + np.array(state_eq["gas"]), rho), style, color=f"C{i}")
    ax[0].plot(rho, state_eq["gas"], "k:", label="gas p0 (ρ/ρ0)^γ")
    for a in ax:
        a.axvspan(3, 12.3, color="0.92", zorder=-1)
        a.set_xlabel("ρ [particles per cell]")
    ax[1].axhline(0, color="k", lw=0.8)
    ax[0].set_ylabel("virial pressure P_sr")
    ax[1].set_ylabel("d(p + P_sr)/dρ")
    ax[0].legend(fontsize=7)
    ax[0].set_title("short-range equation of state (lattices)")
    ax[1].set_title("< 0: spinodal, the fluid clumps by itself")
    fig.savefig(OUT / "short_range_eos.png", dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(1, 3, figsize=(15, 4.2), constrained_layout=True)
    for i, r in enumerate(runs):
        if "error" in r:
            continue
        t, ke, pe = np.array(r["t"]), np.array(r["kinetic_energy"]), np.array(r["short_range_energy"])
        ax[0 if r["label"] == "no force" else 1].semilogy(t, np.sqrt(ke), color=f"C{i}", label=r["label"])
        if r["label"] != "no force":
            ax[2].semilogy(t, np.sqrt(np.maximum(ke + pe - pe[0], 1e-12)), color=f"C{i}", label=r["label"])
    ax[0].set_title("Fig. 1: √KE, no short-range force")
    ax[1].set_title("Fig. 2: √KE with the force")
    ax[2].set_title("Fig. 3: √(KE + ΔPE_sr)")
    for a in ax:
        a.set_xlabel("t [Δ/c_s]")
        a.legend(fontsize=7)
    fig.savefig(OUT / "short_range_rt.png", dpi=110)
    plt.close(fig)


def table(state_eq, runs, args):
    lines = ["# The paper's study with and without the short-range force", "",
             f"Generated by `python benchmarks/short_range_study.py --steps {args.steps}"
             f"{' --quick' if args.quick else ''}` (2 shared CPU cores).", "",
             "## Rayleigh–Taylor, rates fitted to the last 60 % of the run", "",
             "| run | particles | √KE rate | √(KE+ΔPE_sr) rate | paper | list rebuilds | reallocations | run s |",
             "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    paper = {"no force": "0.033", "eq. 26, paper's start": "0.074 / 0.65"}
    fmt = lambda v: "—" if v is None else f"{v:.3f}"  # noqa: E731
    for r in runs:
        if "error" in r:
            lines.append(f"| {r['label']} | refused: {r['error']} | | | | | | |")
            continue
        lines.append(f"| {r['label']} | {r['n_particles']} | {fmt(r['rates']['sqrt_ke'])} | "
                     f"{fmt(r['rates']['sqrt_ke_dpe']) if r['label'] != 'no force' else '—'} | "
                     f"{paper.get(r['label'], '')} | {r['rebuilds']:.0f} | {len(r['reallocations'])} | "
                     f"{r['run_s']:.0f} |")
    lines += ["", f"Linear theory (m = 1 interface mode, exact compressible): {runs[0]['growth_rate_theory']:.4f}.",
              "", "## Spinodal ranges of the lattice equation of state (gas pressure of the RT scene included)", "",
              "| law | packing | d(p+P_sr)/dρ < 0 for ρ in | inside 3–12.3? |", "| --- | --- | --- | --- |"]
    for k, v in state_eq.items():
        if "/" in k:
            name, kind = k.split("/")
            rng = "none" if v["unstable_range"] is None else f"{v['unstable_range'][0]:.2f} – {v['unstable_range'][1]:.2f}"
            lines.append(f"| {name} | {kind} | {rng} | {'yes' if v['unstable_in_3_12.3'] else 'no'} |")
    (OUT / "short_range_study.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
